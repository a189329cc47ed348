"""Regularity as a calibration parameter: a profile of the deviance over the foam regularity A.

An irregular foam's observables are random (one foam per seed), and a foam of regularity A is not
a smooth function of A (random sequential addition places other seeds when A moves), so a
gradient fit has nothing to differentiate. The fit is a profile instead:

* on a grid of A (``regularity_grid``), ``foams`` periodic Voronoi foams per A, seeds ``seed`` to
  ``seed + foams - 1`` (the same seeds at every A: common random numbers);
* per foam and scaffold, E* / Es from periodic homogenisation of a ``foam_cells``^3 foam at the
  scaffold's relative density (the mean of the three Young's moduli: the foam is statistically
  isotropic), and its density slope d ln E* / d ln rho (central difference) for the effective SD;
* per foam, the macroscopic buckling point and the plateau from one corotational crush of a
  ``crush_cells``^3 full foam specimen between rough plates (linear-elastic struts, no
  imperfection beyond the foam's own, the viscous stabilisation of ``pcslab compress``: as
  ``benchmarks/irregularity.py``), at the measured set's mean relative density. One crush
  serves every scaffold: the strain response does not depend on Es, and in the bending-dominated
  limit not on rho either (E* and sigma_el both ~ Es rho^2, Gibson & Ashby 1997 ch. 5); Harley's
  densities span 0.0058-0.0062;
* the model's value is the mean over foams, and its standard error is added to each residual's SD;
* the objective is the Gaussian deviance ``-2 ln L = chi2 + sum(ln sd^2)`` (up to a constant): the
  SDs carry the model's standard error, which differs between A (zero at A = 1, one foam) and
  grows with Es, so chi2 alone would reward the points with more scatter;
* at each A, Es minimises the deviance (bounded Brent in ln Es from the weighted least squares
  ``sum(w m y) / sum(w m^2)``, m the model at Es = 1 MPa, which is the answer when the model has
  no scatter), its SD at fixed A from the deviance's curvature ``sqrt(2 / D'')``;
* the fitted A is the minimum of the parabola through the lowest grid point and its neighbours,
  its SD where the parabola rises by 1 (the profile-likelihood interval, Pawitan 2001 ch. 2),
  times the Birge ratio when that exceeds 1. At an end of the grid, A is not determined.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np

from pcslab.studies.calibrate.config import CalibrationConfig
from pcslab.studies.calibrate.measurements import OBSERVABLES, MeasuredSet, comparison_row

log = logging.getLogger(__name__)

#: the modulus the foams are solved at; observables in Pa scale from it
REFERENCE_MODULUS_MPA = 1.0
#: relative step of the central difference in the relative density
DENSITY_STEP = 0.02


@dataclass
class ProfilePoint:
    """One A of the profile: the model's observables per scaffold at Es = 1 MPa (mean over foams and
    their standard error), the best Es, its deviance and chi2."""

    regularity: float
    E_star_Pa: np.ndarray
    E_star_se_Pa: np.ndarray
    E_star_density_slope: np.ndarray
    buckling_strain: float
    buckling_strain_se: float
    plateau_modulus_Pa: float
    plateau_modulus_se_Pa: float
    crushes: list = field(default_factory=list)
    strut_modulus_mpa: float = float("nan")
    strut_modulus_sd_mpa: float = float("nan")
    chi2: float = float("nan")
    deviance: float = float("nan")

    def observables(self, i: int, strut_modulus_mpa: float) -> dict:
        """Scaffold ``i``'s observables at ``strut_modulus_mpa`` (keys of :data:`OBSERVABLES`)."""
        scale = strut_modulus_mpa / REFERENCE_MODULUS_MPA
        E = self.E_star_Pa[i] * scale
        return {
            "E_star_Pa": E,
            "buckling_strain": self.buckling_strain,
            "buckling_stress_Pa": E * self.buckling_strain,
            "plateau_modulus_Pa": self.plateau_modulus_Pa * scale,
        }

    def standard_errors(self, i: int, strut_modulus_mpa: float) -> dict:
        """The foam-to-foam standard error of each observable (same keys)."""
        scale = strut_modulus_mpa / REFERENCE_MODULUS_MPA
        E, eps = self.E_star_Pa[i] * scale, self.buckling_strain
        return {
            "E_star_Pa": self.E_star_se_Pa[i] * scale,
            "buckling_strain": self.buckling_strain_se,
            "buckling_stress_Pa": float(np.hypot(self.E_star_se_Pa[i] * scale * eps, E * self.buckling_strain_se)),
            "plateau_modulus_Pa": self.plateau_modulus_se_Pa * scale,
        }

    def density_slope(self, i: int, key: str) -> float:
        """d ln y / d ln rho of observable ``key`` (the buckling strain: 0, see the module's docstring)."""
        return {"E_star_Pa": self.E_star_density_slope[i], "buckling_stress_Pa": self.E_star_density_slope[i]}.get(
            key, 0.0
        )


def _standard_error(values) -> float:
    v = np.asarray(values, float)
    return float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else 0.0


def foam_model(
    cfg: CalibrationConfig,
    pore_size_um: float,
    relative_density: float,
    regularity: float,
    seed: int,
    cells: int,
    divisions: int,
):
    """A periodic Voronoi foam of ``cells``^3 Kelvin-sized cells, struts as thick as
    ``relative_density`` needs (periodic definition), at Es = 1 MPa."""
    import pcslab as pl
    from pcslab.geometry.density import thickness_for_relative_density
    from pcslab.geometry.voronoi import voronoi_lattice

    lat = voronoi_lattice(pore_size_um, cells, regularity, seed=seed)
    t = thickness_for_relative_density(lat, relative_density, "periodic")
    return pl.Model(
        pl.mesh_lattice(lat, divisions),
        pl.CircularSection(t),
        pl.LinearElastic(REFERENCE_MODULUS_MPA, cfg.poisson_ratio),
        beam=cfg.beam,
        node_area_ratio=cfg.node_area_ratio,
    )


def homogenised_modulus(model) -> float:
    """The mean of the three Young's moduli of the periodic foam, Pa."""
    from pcslab.studies.periodic import PeriodicCell

    c = PeriodicCell(model).elastic_constants()
    return float(np.mean([c[f"E_{a}_Pa"] for a in "xyz"]))


def element_divisions(cfg: CalibrationConfig, crush: bool) -> int:
    """Elements per strut: uniform struts are exact with one element in a linear analysis and need
    two to buckle in a crush; graded struts take ``cfg.divisions``."""
    if cfg.node_area_ratio != 1.0:
        return cfg.divisions
    return 2 if crush else 1


def foam_crush(cfg: CalibrationConfig, measured: MeasuredSet, regularity: float, seed: int) -> dict:
    """The buckling point and plateau of one foam specimen (see the module's docstring)."""
    from pcslab.studies.compression import DEFAULT_STABILISATION
    from pcslab.studies.crush import crush
    from pcslab.studies.specimens import full_specimen

    rho = float(np.mean([s.relative_density for s in measured.scaffolds]))
    pore = float(np.mean([s.pore_size_um for s in measured.scaffolds]))
    model = foam_model(cfg, pore, rho, regularity, seed, cfg.crush_cells, element_divisions(cfg, crush=True))
    t0 = time.perf_counter()
    curve = crush(
        full_specimen(model, cfg.axis),
        "rough",
        cfg.regularity_crush_strain,
        steps=max(10, round(100 * cfg.regularity_crush_strain)),
        stabilisation=DEFAULT_STABILISATION,
    )
    lm = curve.landmarks
    return {
        "regularity": regularity,
        "seed": seed,
        "relative_density": rho,
        "E_star_Pa": curve.E_star_Pa,
        "buckling_strain": lm["buckling_strain"],
        "buckling_stress_Pa": lm["buckling_stress_Pa"],
        "plateau_modulus_Pa": lm["plateau_modulus_Pa"],
        "strain_reached": float(curve.strain[-1]),
        "success": curve.success,
        "message": curve.message,
        "elapsed_s": time.perf_counter() - t0,
    }


def profile_point(cfg: CalibrationConfig, measured: MeasuredSet, regularity: float, progress=None) -> ProfilePoint:
    """The model's observables at regularity ``regularity``, over ``cfg.foams`` foams."""
    from pcslab.errors import ModelError

    say = progress or log.info
    foams = 1 if regularity == 1.0 else cfg.foams  # A = 1 is the Kelvin lattice whatever the seed
    seeds = range(cfg.seed, cfg.seed + foams)
    n = len(measured.scaffolds)
    E = np.empty((foams, n))
    slope = np.empty((foams, n))
    crushes = []
    divisions = element_divisions(cfg, crush=False)
    for k, seed in enumerate(seeds):
        t0 = time.perf_counter()
        for i, s in enumerate(measured.scaffolds):
            rho = s.relative_density
            E[k, i] = homogenised_modulus(
                foam_model(cfg, s.pore_size_um, rho, regularity, seed, cfg.foam_cells, divisions)
            )
            up, down = (
                homogenised_modulus(
                    foam_model(cfg, s.pore_size_um, rho * f, regularity, seed, cfg.foam_cells, divisions)
                )
                for f in (1 + DENSITY_STEP, 1 - DENSITY_STEP)
            )
            slope[k, i] = np.log(up / down) / np.log((1 + DENSITY_STEP) / (1 - DENSITY_STEP))
        say(
            f"A {regularity:g}, foam {seed}: E*/Es {', '.join(f'{v:.4g}' for v in E[k])} Pa/MPa "
            f"({time.perf_counter() - t0:.1f} s); crushing"
        )
        c = foam_crush(cfg, measured, regularity, seed)
        crushes.append(c)
        say(
            f"A {regularity:g}, foam {seed}: buckling at {c['buckling_strain']:.3g}, plateau "
            f"{c['plateau_modulus_Pa']:.3g} Pa/MPa, reached {c['strain_reached']:.3g} ({c['elapsed_s']:.0f} s)"
        )
    buckled = [c for c in crushes if np.isfinite(c["buckling_strain"])]
    if not buckled:
        reached = ", ".join(f"{c['strain_reached']:.3g}" for c in crushes)
        raise ModelError(
            f"no crush at regularity {regularity:g} gave a buckling point (strains reached: {reached}; "
            f"first message: {crushes[0]['message']}); "
            "give a larger regularity_crush_strain (the plateau line is fitted from 0.2 on) or more crush_cells"
        )
    eps = [c["buckling_strain"] for c in buckled]
    plateau = [c["plateau_modulus_Pa"] for c in buckled]
    return ProfilePoint(
        regularity=regularity,
        E_star_Pa=E.mean(axis=0),
        E_star_se_Pa=np.array([_standard_error(E[:, i]) for i in range(n)]),
        E_star_density_slope=slope.mean(axis=0),
        buckling_strain=float(np.mean(eps)),
        buckling_strain_se=_standard_error(eps),
        plateau_modulus_Pa=float(np.mean(plateau)),
        plateau_modulus_se_Pa=_standard_error(plateau),
        crushes=crushes,
    )


def residual_sd(cfg: CalibrationConfig, measured: MeasuredSet, point: ProfilePoint, entries, strut_modulus_mpa):
    """Each residual's SD: measured, the density's carried through the model (when
    ``propagate_density_sd``), and the model's foam-to-foam standard error, in quadrature."""
    sd = []
    for i, obs in entries:
        s = measured.scaffolds[i]
        key = OBSERVABLES[obs][0]
        mean, sd_y = s.values[obs]
        density = 0.0
        if cfg.propagate_density_sd and s.relative_density_sd > 0:
            density = point.density_slope(i, key) * mean * s.relative_density_sd / s.relative_density
        sd.append(float(np.sqrt(sd_y**2 + density**2 + point.standard_errors(i, strut_modulus_mpa)[key] ** 2)))
    return np.array(sd)


def deviance(cfg: CalibrationConfig, measured: MeasuredSet, point: ProfilePoint, entries, strut_modulus_mpa: float):
    """``-2 ln L`` of the Gaussian residuals up to a constant, ``chi2 + sum(ln sd^2)``, and chi2, the
    residuals and their SDs. The log term matters because the SDs carry the model's standard error,
    which changes with A (zero at A = 1, one foam) and with Es: chi2 alone would reward scatter."""
    keys = [OBSERVABLES[obs][0] for _, obs in entries]
    means = np.array([measured.scaffolds[i].values[obs][0] for i, obs in entries])
    model = np.array([point.observables(i, strut_modulus_mpa)[k] for (i, _), k in zip(entries, keys)])
    sd = residual_sd(cfg, measured, point, entries, strut_modulus_mpa)
    r = (model - means) / sd
    chi2 = float(r @ r)
    return chi2 + float(np.sum(np.log(sd**2))), chi2, r, sd


def best_modulus(cfg: CalibrationConfig, measured: MeasuredSet, point: ProfilePoint, entries):
    """The Es of least deviance at this A (bounded Brent in ln Es, from the weighted least squares
    ``sum(w m y) / sum(w m^2)``, which it is when the model has no scatter), its SD at fixed A from
    the deviance's curvature, ``sqrt(2 / D'')``, and the deviance, chi2, residuals and SDs there."""
    from scipy.optimize import minimize_scalar

    keys = [OBSERVABLES[obs][0] for _, obs in entries]
    scales = np.array([k in ("E_star_Pa", "buckling_stress_Pa") for k in keys])
    if "strut_modulus_mpa" not in cfg.parameters or not scales.any():
        es = cfg.strut_modulus_mpa
        return (es, float("nan"), *deviance(cfg, measured, point, entries, es))
    lo, hi = cfg.strut_modulus_bounds_mpa
    means = np.array([measured.scaffolds[i].values[obs][0] for i, obs in entries])
    unit = np.array([point.observables(i, REFERENCE_MODULUS_MPA)[k] for (i, _), k in zip(entries, keys)])
    w = 1.0 / residual_sd(cfg, measured, point, entries, cfg.strut_modulus_mpa) ** 2
    m = unit[scales]
    start = float(np.clip(np.sum(w[scales] * m * means[scales]) / np.sum(w[scales] * m**2), lo, hi))
    found = minimize_scalar(
        lambda x: deviance(cfg, measured, point, entries, float(np.exp(x)))[0],
        bracket=(np.log(start) - 0.05, np.log(start) + 0.05),
        method="brent",
        options={"xtol": 1e-12},
    )
    es = float(np.clip(np.exp(found.x), lo, hi))
    h = 1e-4 * es
    d0, dp, dm = (deviance(cfg, measured, point, entries, e)[0] for e in (es, es + h, es - h))
    curvature = (dp - 2 * d0 + dm) / h**2
    es_sd = float(np.sqrt(2.0 / curvature)) if curvature > 0 else float("inf")
    return (es, es_sd, *deviance(cfg, measured, point, entries, es))


@dataclass
class RegularityProfile:
    points: list
    best: float
    best_sd: float
    at_bound: bool
    curvature: float
    entries: list


def parabola_minimum(a: np.ndarray, dev: np.ndarray) -> tuple[float, float, bool]:
    """The minimum of the deviance over A by a parabola through the lowest grid point and its
    neighbours; its half-width where it rises by 1; whether the minimum is at an end of the grid."""
    order = np.argsort(a)
    a, chi2 = a[order], dev[order]
    k = int(np.argmin(chi2))
    if k in (0, len(a) - 1) or len(a) < 3:
        return float(a[k]), float("inf"), True
    x, y = a[k - 1 : k + 2], chi2[k - 1 : k + 2]
    c2, c1, _c0 = np.polyfit(x, y, 2)
    if c2 <= 0:
        return float(a[k]), float("inf"), False
    best = float(np.clip(-c1 / (2 * c2), x[0], x[2]))
    return best, float(1.0 / np.sqrt(c2)), False


def interpolate(points: list, regularity: float):
    """The two grid points around ``regularity`` and the weight of the upper one."""
    ordered = sorted(points, key=lambda p: p.regularity)
    a = np.array([p.regularity for p in ordered])
    j = int(np.clip(np.searchsorted(a, regularity), 1, len(a) - 1)) if len(a) > 1 else 0
    if len(a) == 1:
        return ordered[0], ordered[0], 0.0
    lower, upper = ordered[j - 1], ordered[j]
    weight = (regularity - lower.regularity) / (upper.regularity - lower.regularity)
    return lower, upper, float(np.clip(weight, 0.0, 1.0))


def profile(cfg: CalibrationConfig, measured: MeasuredSet, entries, progress=None) -> RegularityProfile:
    """The deviance over the grid of A (the held regularity alone when it is not fitted)."""
    grid = cfg.regularity_grid if "regularity" in cfg.parameters else [cfg.regularity]
    points = []
    for a in grid:
        p = profile_point(cfg, measured, a, progress)
        p.strut_modulus_mpa, p.strut_modulus_sd_mpa, p.deviance, p.chi2, _r, _sd = best_modulus(
            cfg, measured, p, entries
        )
        (progress or log.info)(
            f"A {a:g}: Es {p.strut_modulus_mpa:.4g} MPa, deviance {p.deviance:.4g} (chi2 {p.chi2:.4g})"
        )
        points.append(p)
    a = np.array([p.regularity for p in points])
    dev = np.array([p.deviance for p in points])
    if len(points) == 1:
        return RegularityProfile(points, float(a[0]), float("nan"), False, float("nan"), entries)
    best, half_width, at_bound = parabola_minimum(a, dev)
    return RegularityProfile(points, best, half_width, at_bound, 1.0 / half_width**2, entries)


def mixed_point(prof: RegularityProfile, regularity: float) -> ProfilePoint:
    """The profile's observables linearly interpolated in A to ``regularity``."""
    lower, upper, w = interpolate(prof.points, regularity)

    def mix(a, b):
        return (1 - w) * np.asarray(a, float) + w * np.asarray(b, float)

    return ProfilePoint(
        regularity=regularity,
        E_star_Pa=mix(lower.E_star_Pa, upper.E_star_Pa),
        E_star_se_Pa=mix(lower.E_star_se_Pa, upper.E_star_se_Pa),
        E_star_density_slope=mix(lower.E_star_density_slope, upper.E_star_density_slope),
        buckling_strain=float(mix(lower.buckling_strain, upper.buckling_strain)),
        buckling_strain_se=float(mix(lower.buckling_strain_se, upper.buckling_strain_se)),
        plateau_modulus_Pa=float(mix(lower.plateau_modulus_Pa, upper.plateau_modulus_Pa)),
        plateau_modulus_se_Pa=float(mix(lower.plateau_modulus_se_Pa, upper.plateau_modulus_se_Pa)),
    )


def modulus_slope(prof: RegularityProfile, regularity: float) -> float:
    """d Es / d A of the profile's closed-form Es around ``regularity`` (the grid's neighbours)."""
    lower, upper, _w = interpolate(prof.points, regularity)
    if upper.regularity == lower.regularity:
        return 0.0
    return (upper.strut_modulus_mpa - lower.strut_modulus_mpa) / (upper.regularity - lower.regularity)


def profile_rows(cfg: CalibrationConfig, measured: MeasuredSet, point: ProfilePoint, strut_modulus_mpa: float) -> list:
    """Every measured observable of every scaffold against the foam model at the fit; the plateau
    (never fitted) is reported beside them."""
    rows = []
    for i, s in enumerate(measured.scaffolds):
        model = point.observables(i, strut_modulus_mpa)
        for obs in s.values:
            key = OBSERVABLES[obs][0]
            sd = float(residual_sd(cfg, measured, point, [(i, obs)], strut_modulus_mpa)[0])
            source = f"Voronoi foams, A {point.regularity:.3g} ({cfg.foams} per A; " + (
                "periodic homogenisation)" if key == "E_star_Pa" else "crush)"
            )
            rows.append(comparison_row(s, obs, model[key], sd, obs in cfg.fit, source))
    return rows


def fit_regularity(cfg: CalibrationConfig, measured: MeasuredSet, progress=None):
    """The profile fit (module docstring): a :class:`~pcslab.studies.calibrate.fit.FitResult` and
    the :class:`RegularityProfile` it comes from."""
    from pcslab.errors import InputError
    from pcslab.studies.calibrate.fit import FitResult, _verdict

    entries = [(i, obs) for i, s in enumerate(measured.scaffolds) for obs in cfg.fit if obs in s.values]
    if not entries:
        raise InputError(f"none of the observables fitted ({', '.join(cfg.fit)}) is measured in {measured.source}")
    prof = profile(cfg, measured, entries, progress)
    names = list(cfg.parameters)
    held = {p: getattr(cfg, p) for p in ("strut_modulus_mpa", "node_area_ratio", "regularity") if p not in names}
    point = mixed_point(prof, prof.best)
    es, es_sd_at_a, _deviance, chi2, r, _sd = best_modulus(cfg, measured, point, entries)
    dof = len(r) - len(names)
    birge = float(np.sqrt(chi2 / dof)) if dof > 0 else float("nan")
    inflation = max(1.0, birge) if dof > 0 else 1.0
    values, sd = {}, {}
    slope = modulus_slope(prof, prof.best)
    if "strut_modulus_mpa" in names:
        values["strut_modulus_mpa"] = es
    if "regularity" in names:
        values["regularity"] = prof.best
    # covariance of (Es, A): A's from the profile's curvature, Es's at fixed A plus what A's carries
    # A is known when the profile's minimum is inside the grid; at an end (or a flat profile) it is
    # not, and Es is then given at that A (its SD at fixed A)
    a_known = "regularity" in names and np.isfinite(prof.best_sd) and not prof.at_bound
    var_a = prof.best_sd**2 if a_known else 0.0
    cov = {
        ("strut_modulus_mpa", "strut_modulus_mpa"): es_sd_at_a**2 + slope**2 * var_a,
        ("regularity", "regularity"): var_a,
        ("strut_modulus_mpa", "regularity"): slope * var_a,
    }
    known = [n for n in names if n != "regularity" or a_known]
    C = np.array([[cov.get((a, b), cov.get((b, a))) for b in known] for a in known]) * inflation**2
    x = np.array([values[n] for n in known])
    correlation = np.full((len(names), len(names)), np.nan)
    singular, condition, weakest = np.full(len(names), np.nan), float("inf"), {}
    finite = bool(len(known)) and bool(np.all(np.isfinite(C)))
    if finite:
        index = [names.index(n) for n in known]
        with np.errstate(invalid="ignore", divide="ignore"):
            correlation[np.ix_(index, index)] = C / np.sqrt(np.outer(np.diag(C), np.diag(C)))
        eig, vec = np.linalg.eigh(C / np.outer(x, x))  # relative covariance
        singular = np.sort(1.0 / np.sqrt(np.maximum(eig, 1e-300)))[::-1]
        condition = float(singular[0] / singular[-1]) if len(known) == len(names) else float("inf")
        weakest = {n: float(v) for n, v in zip(known, vec[:, -1])}
    for n in names:
        sd[n] = float(np.sqrt(C[known.index(n), known.index(n)])) if n in known else float("inf")
    rsd = {n: sd[n] / abs(values[n]) for n in names}
    grid = [p.regularity for p in prof.points]
    lo = np.array([cfg.strut_modulus_bounds_mpa[0] if n == "strut_modulus_mpa" else min(grid) for n in names])
    hi = np.array([cfg.strut_modulus_bounds_mpa[1] if n == "strut_modulus_mpa" else max(grid) for n in names])
    at_bound = {
        n: bool(prof.at_bound) if n == "regularity" else bool(np.isclose(es, lo[j]) or np.isclose(es, hi[j]))
        for j, n in enumerate(names)
    }
    determined, statements = {}, {}
    for j, n in enumerate(names):
        determined[n], statements[n] = _verdict(
            cfg, j, n, names, values, sd, rsd, at_bound, correlation, finite, lo, hi
        )
    if "regularity" in names and prof.at_bound and prof.best == 1.0:
        statements["regularity"] = (
            "not determined: the most regular end of the grid, A = 1 (the Kelvin lattice), has the lowest "
            "deviance; the data prefer the most regular foams, and A cannot exceed 1, so no interval is given."
        )
    if "regularity" in names and not a_known and "strut_modulus_mpa" in names:
        statements["strut_modulus_mpa"] += f" This is at A = {prof.best:g}, its SD at that A (A is not determined)."
    if "regularity" in names and not at_bound["regularity"]:
        statements["regularity"] += (
            f" From the profile over A = {', '.join(f'{a:g}' for a in grid)}: the parabola through the lowest "
            "point and its neighbours, SD where the deviance (chi2 + sum ln sd^2) rises by 1"
            + (f", times the Birge ratio {birge:.3g}" if inflation > 1 else "")
            + "."
        )
    rows = profile_rows(cfg, measured, point, es)
    result = FitResult(
        names=names,
        values=values,
        held=held,
        sd=sd,
        relative_sd=rsd,
        determined=determined,
        statements=statements,
        at_bound=at_bound,
        correlation=correlation,
        singular_values=singular,
        condition_number=condition,
        weakest=weakest,
        chi2=chi2,
        dof=dof,
        birge_ratio=birge,
        sd_inflation=inflation,
        rows=[row for row in rows if row["observable"] != "plateau_modulus"],
        density_sensitivity={
            f"{measured.scaffolds[i].pore_size_um:g} um {obs}": point.density_slope(i, OBSERVABLES[obs][0])
            for i, obs in entries
        },
        success=True,
        message=(
            f"profile over {len(grid)} regularities, {cfg.foams} foams each"
            + ("; the lowest deviance is at an end of the grid" if prof.at_bound else "")
        ),
        evaluations=len(grid) * cfg.foams,
    )
    plateau_rows = [row for row in rows if row["observable"] == "plateau_modulus"]
    return result, prof, plateau_rows
