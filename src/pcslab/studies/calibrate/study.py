"""A calibration end to end: the fit, the section prefactor it rests on, and one crush per scaffold at the fit.

Fitted (in the loop, linear and fast): ``cfg.fit`` of E*, sigma_el, eps_el by ``cfg.specimen``'s
route (:mod:`~pcslab.studies.calibrate.observables`). Reported only: the measured observables not
fitted, and, with ``crush``, a corotational crush of each scaffold's 1/8 corner at the fitted
parameters (:func:`pcslab.studies.compression.compression`): the curve's E*, collapse-plateau
modulus and buckling point where the two lines meet (thesis Fig. 1.2B, Harley's definition),
beside the perfect corner's first bifurcation. A crush takes half a minute or more per scaffold,
so it is not inside the loop.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

from pcslab.studies.calibrate.config import CalibrationConfig
from pcslab.studies.calibrate.fit import FitResult, fit
from pcslab.studies.calibrate.measurements import (
    OBSERVABLES,
    MeasuredSet,
    comparison_row,
    harley_2007a,
    read_measurements,
)
from pcslab.studies.calibrate.observables import ModelObservables, scaffold_model

log = logging.getLogger(__name__)

#: Zhu, Knott & Mills (1997), Kelvin foam along [001], dilute limit, Euler-Bernoulli: E* / (Es rho^2)
#: for round struts and for Plateau-border struts (docs/validation.md, "The dilute limit")
ZKM_PREFACTORS = {"round struts": 0.600, "Plateau-border struts": 1.009}
#: what the loop does not model, and why (issue #15 item 8)
NOT_MODELLED = (
    "Harley's discs (20 mm across, 3.4 mm thick) between plates with friction: a whole disc with "
    "Coulomb plates takes hours per evaluation here (docs/benchmarks.md, 'Plate friction'), so the loop "
    "uses the infinite lattice (specimen periodic) or a small cube (specimen full/eighth), and the fitted "
    "Es absorbs what the plates add (at Es 5.28 MPa, discs between Coulomb plates of mu 0.3-0.5 are "
    "1.7-3.5x stiffer than the infinite lattice, bonded ones about 4.7x: docs/validation.md, 'Harley's "
    "discs')"
)


@dataclass
class Calibration:
    cfg: CalibrationConfig
    measured: MeasuredSet
    result: FitResult
    prefactor: dict
    crush_rows: list = field(default_factory=list)
    crushes: list = field(default_factory=list)
    buckling_check: list = field(default_factory=list)
    profile: object | None = None  # foams: the RegularityProfile the fit comes from
    elapsed_s: float = 0.0
    solves: int = 0
    solve_s: float = 0.0

    @property
    def parameters(self) -> dict:
        return {**self.result.held, **self.result.values}


def measured_set(cfg: CalibrationConfig) -> MeasuredSet:
    return read_measurements(cfg.measurements) if cfg.measurements else harley_2007a()


def prefactor(cfg: CalibrationConfig, measured: MeasuredSet, model: ModelObservables, params: dict) -> dict:
    """``E* / (Es rho^2)`` of the model at the fit and with uniform struts (r = 1), per scaffold,
    and the statement of what the fitted Es rests on."""
    r = params["node_area_ratio"]
    at_fit, uniform = {}, {}
    for i, s in enumerate(measured.scaffolds):
        rho2 = s.relative_density**2
        at_fit[f"{s.pore_size_um:g}"] = model.scaffold(i, 1.0, r)["E_star_Pa"] / 1e6 / rho2
        uniform[f"{s.pore_size_um:g}"] = model.scaffold(i, 1.0, 1.0)["E_star_Pa"] / 1e6 / rho2
    c_fit, c_uniform = (sum(d.values()) / len(d) for d in (at_fit, uniform))
    zkm = ", ".join(f"{v:.3f} with {k}" for k, v in ZKM_PREFACTORS.items())
    statement = (
        f"E* of this model is C Es rho^2 with C = {c_fit:.3f} at the fit (node-area ratio {r:.3g}; "
        f"{c_uniform:.3f} with uniform round struts; Zhu, Knott & Mills 1997, Euler-Bernoulli dilute limit: "
        f"{zkm}). The fitted Es rests on it: with a section of prefactor C', the same E* needs Es C / C'. "
        f"It also stands in for the plates: {NOT_MODELLED}."
    )
    return {
        "section": f"solid circular struts (I = pi t^4 / 64), {cfg.beam}, area graded parabolically from "
        "mid-span to the nodes by the node-area ratio at the uniform strut's volume",
        "cell": cfg.cell,
        "E_star_over_Es_rho2_at_fit": at_fit,
        "E_star_over_Es_rho2_uniform_struts": uniform,
        "mean_at_fit": c_fit,
        "mean_uniform_struts": c_uniform,
        "zhu_knott_mills_1997": ZKM_PREFACTORS,
        "statement": statement,
    }


def buckling_check(cfg: CalibrationConfig, measured: MeasuredSet, params: dict) -> list:
    """The periodic route's buckling at the fit again, over the wider ``grid`` of wave vectors
    (:func:`~pcslab.studies.periodic_buckling.wave_vectors`): whether the loop's few waves found
    the first bifurcation."""
    from pcslab.studies.periodic_buckling import periodic_buckling

    out = []
    for s in measured.scaffolds:
        model = scaffold_model(
            cfg, s.pore_size_um, s.relative_density, params["strut_modulus_mpa"], params["node_area_ratio"]
        )
        fit_scan, grid = periodic_buckling(model, cfg.axis, "fit"), periodic_buckling(model, cfg.axis, "grid")
        out.append(
            {
                "pore_size_um": s.pore_size_um,
                "buckling_strain_fit_waves": fit_scan.strain,
                "critical_wave_vector_fit_waves": list(fit_scan.wave_vector),
                "buckling_strain_grid": grid.strain,
                "critical_wave_vector_grid": list(grid.wave_vector),
                "grid_lower_by": 1.0 - grid.strain / fit_scan.strain,
            }
        )
    return out


def crush_at_fit(cfg: CalibrationConfig, measured: MeasuredSet, params: dict, progress=None) -> tuple[list, list]:
    """One corotational crush of each scaffold's 1/8 corner at ``params``: rows against the
    measured values (reported, not fitted) and a record of each run."""
    from pcslab.studies.compression import compression

    source = (
        f"crush: 1/8 corner of {cfg.crush_cells}^3 cells, corotational, rough plates, imperfection "
        f"{cfg.crush_imperfection_um:g} um (seed {cfg.seed})"
    )
    rows, runs = [], []
    for s in measured.scaffolds:
        t0 = time.perf_counter()
        model = scaffold_model(
            cfg,
            s.pore_size_um,
            s.relative_density,
            params["strut_modulus_mpa"],
            params["node_area_ratio"],
            cells=cfg.crush_cells,
        )
        c = compression(
            model,
            "eighth",
            "rough",
            cfg.crush_strain,
            formulation="corotational",
            steps=cfg.crush_steps,
            imperfection_um=cfg.crush_imperfection_um,
            seed=cfg.seed,
            axis=cfg.axis,
        )
        lm = {"E_star_Pa": c.E_star_Pa, **c.landmarks}
        run = {
            "pore_size_um": s.pore_size_um,
            "E_star_Pa": c.E_star_Pa,
            "plateau_modulus_Pa": lm.get("plateau_modulus_Pa"),
            "plateau_r2": lm.get("plateau_r2"),
            "buckling_strain": lm.get("buckling_strain"),
            "buckling_stress_Pa": lm.get("buckling_stress_Pa"),
            "first_bifurcation_strain": c.bifurcation_strain,
            "strain_reached": float(c.strain[-1]),
            "success": c.success,
            "message": c.message,
            "elapsed_s": time.perf_counter() - t0,
        }
        runs.append(run)
        message = (
            f"crush Ps {s.pore_size_um:g} um: E* {c.E_star_Pa:.4g} Pa, plateau {run['plateau_modulus_Pa']:.4g} "
            f"Pa, buckling at {run['buckling_strain']:.3g} ({run['elapsed_s']:.0f} s; {c.message})"
        )
        (progress or log.info)(message)
        for obs, (_mean, sd) in s.values.items():
            value = lm.get(OBSERVABLES[obs][0])
            if value is None:
                continue
            rows.append(comparison_row(s, obs, value, sd, False, source))
    return rows, runs


def calibrate(cfg: CalibrationConfig, measured: MeasuredSet | None = None, progress=None) -> Calibration:
    """Fit ``cfg.parameters`` to ``measured`` (default: ``cfg.measurements``, else Harley 2007a)."""
    t0 = time.perf_counter()
    measured = measured_set(cfg) if measured is None else measured
    if cfg.foams_modelled:
        return _calibrate_foams(cfg, measured, progress, t0)
    model = ModelObservables(cfg, measured.scaffolds, progress)
    result = fit(cfg, measured, model, progress)
    params = {**result.held, **result.values}
    pre = prefactor(cfg, measured, model, params)
    check = buckling_check(cfg, measured, params) if cfg.specimen == "periodic" else []
    rows, runs = crush_at_fit(cfg, measured, params, progress) if cfg.crush else ([], [])
    return Calibration(
        cfg=cfg,
        measured=measured,
        result=result,
        prefactor=pre,
        crush_rows=rows,
        crushes=runs,
        buckling_check=check,
        elapsed_s=time.perf_counter() - t0,
        solves=model.solves,
        solve_s=model.solve_s,
    )


def _calibrate_foams(cfg: CalibrationConfig, measured: MeasuredSet, progress, t0: float) -> Calibration:
    """The foam route: the profile over regularity (:mod:`pcslab.studies.calibrate.regularity`),
    its crushes giving the buckling point in the loop and the plateau reported beside it."""
    from pcslab.studies.calibrate.regularity import ProfilePoint, fit_regularity, mixed_point

    result, prof, plateau_rows = fit_regularity(cfg, measured, progress)
    point: ProfilePoint = mixed_point(prof, prof.best)
    rho2 = {f"{s.pore_size_um:g}": s.relative_density**2 for s in measured.scaffolds}
    at_fit = {k: point.E_star_Pa[i] / 1e6 / v for i, (k, v) in enumerate(rho2.items())}
    c_fit = sum(at_fit.values()) / len(at_fit)
    zkm = ", ".join(f"{v:.3f} with {k}" for k, v in ZKM_PREFACTORS.items())
    pre = {
        "section": "solid circular struts (I = pi t^4 / 64) of periodic Voronoi foams, "
        f"{cfg.beam}, node-area ratio {cfg.node_area_ratio:g}",
        "cell": f"voronoi, regularity {prof.best:.3g}",
        "E_star_over_Es_rho2_at_fit": at_fit,
        "mean_at_fit": c_fit,
        "zhu_knott_mills_1997": ZKM_PREFACTORS,
        "statement": (
            f"E* of this model is C Es rho^2 with C = {c_fit:.3f} at the fit (foams of regularity {prof.best:.3g}, "
            f"the mean of the three Young's moduli; Zhu, Knott & Mills 1997, Kelvin, Euler-Bernoulli dilute limit: "
            f"{zkm}). The fitted Es rests on it: with a section of prefactor C', the same E* needs Es C / C'. "
            f"It also stands in for the plates: {NOT_MODELLED}."
        ),
    }
    crushes = [c for p in prof.points for c in p.crushes]
    return Calibration(
        cfg=cfg,
        measured=measured,
        result=result,
        prefactor=pre,
        crush_rows=plateau_rows if cfg.crush else [],
        crushes=crushes,
        elapsed_s=time.perf_counter() - t0,
        solves=sum(len(p.crushes) for p in prof.points) * (1 + 3 * len(measured.scaffolds)),
        solve_s=sum(c["elapsed_s"] for c in crushes),
        profile=prof,
    )
