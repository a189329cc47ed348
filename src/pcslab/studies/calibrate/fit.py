"""Weighted least squares of the model's observables against a measured set, and what the data determine.

Residuals are linear, ``(model - measured) / sd``, one per scaffold and fitted observable
measured on it, so ``chi2`` is their sum of squares. ``sd`` is the measured SD, and (with
``propagate_density_sd``) the measured relative density's SD carried through the model, "effective
variance" (Orear 1982, Am. J. Phys. 50, 912): ``sd^2 = sd_y^2 + (s y sd_rho / rho)^2`` with
``s = d ln y / d ln rho`` of the model (a 2 % central difference) and ``y`` the measured mean, so
the weights do not move with the parameters. ``s`` is taken at the start, then once more at the
first optimum, from which the fit is repeated.

Bounded trust-region least squares (``scipy.optimize.least_squares``, ``trf``). The Jacobian's Es
column is exact (E*, sigma_el proportional to Es, eps_el independent of it), the node-area ratio's
a forward difference. Uncertainties from the Jacobian ``J`` at the optimum: ``cov = (J^T J)^-1``
(the measured SDs as they are), inflated by the Birge ratio ``sqrt(chi2 / dof)`` when that exceeds
1 (the data scatter about the model more than their SDs say). The singular values of ``J`` with
its columns scaled by the parameters (relative sensitivities) give the condition number and the
least-determined combination. A parameter is *determined* when its SD is below
``determined_rsd`` of its value and it is not at a bound.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from pcslab.studies.calibrate.config import CalibrationConfig
from pcslab.studies.calibrate.measurements import OBSERVABLES, MeasuredSet, comparison_row
from pcslab.studies.calibrate.observables import SCALES_WITH_MODULUS, ModelObservables

log = logging.getLogger(__name__)

#: relative step of the forward difference in the node-area ratio
RATIO_STEP = 1e-4
#: relative step of the central difference in the relative density (its sensitivity)
DENSITY_STEP = 0.02
#: singular values below this fraction of the largest are no information at all
RANK_TOL = 1e-10
#: correlations beyond this say "the data fix a combination"
STRONG_CORRELATION = 0.9


@dataclass
class FitResult:
    """The optimum, its uncertainties and the residuals (see the module's docstring)."""

    names: list
    values: dict
    held: dict
    sd: dict
    relative_sd: dict
    determined: dict
    statements: dict
    at_bound: dict
    correlation: np.ndarray
    singular_values: np.ndarray
    condition_number: float
    weakest: dict
    chi2: float
    dof: int
    birge_ratio: float
    sd_inflation: float
    rows: list
    density_sensitivity: dict
    success: bool
    message: str
    evaluations: int
    starts: list = field(default_factory=list)

    def parameter_summary(self, cfg: CalibrationConfig) -> dict:
        out = {}
        for name in self.names:
            out[name] = {
                "value": self.values[name],
                "sd": self.sd[name],
                "relative_sd": self.relative_sd[name],
                "determined": self.determined[name],
                "statement": self.statements[name],
                "at_bound": self.at_bound[name],
                "start": getattr(cfg, name),
                "bounds": list(cfg.bounds(name)),
            }
        return out


def _entries(measured: MeasuredSet, fit: list) -> list:
    """``(scaffold index, observable)`` of every residual, scaffold by scaffold."""
    return [(i, obs) for i, s in enumerate(measured.scaffolds) for obs in fit if obs in s.values]


def density_sensitivity(model: ModelObservables, params: dict) -> dict:
    """``(scaffold index, observable) -> d ln y / d ln rho`` of the model at ``params`` (central
    difference, :data:`DENSITY_STEP`); E* and sigma_el scale with Es, so Es drops out."""
    out = {}
    for i in range(len(model.scaffolds)):
        up = model.scaffold(i, 1.0, params["node_area_ratio"], 1.0 + DENSITY_STEP)
        down = model.scaffold(i, 1.0, params["node_area_ratio"], 1.0 - DENSITY_STEP)
        for obs, (key, _, _) in OBSERVABLES.items():
            if key in up:
                out[(i, obs)] = float(np.log(up[key] / down[key]) / np.log((1 + DENSITY_STEP) / (1 - DENSITY_STEP)))
    return out


def effective_sd(measured: MeasuredSet, entries: list, sensitivity: dict | None) -> np.ndarray:
    """Each residual's SD: the measured one, with the density's carried through ``sensitivity``."""
    sd = []
    for i, obs in entries:
        s = measured.scaffolds[i]
        mean, sd_y = s.values[obs]
        extra = 0.0
        if sensitivity is not None and s.relative_density_sd > 0:
            extra = sensitivity[(i, obs)] * mean * s.relative_density_sd / s.relative_density
        sd.append(float(np.hypot(sd_y, extra)))
    return np.array(sd)


def fit(cfg: CalibrationConfig, measured: MeasuredSet, model: ModelObservables, progress=None) -> FitResult:
    """Fit ``cfg.parameters`` so that ``model``'s ``cfg.fit`` observables match ``measured``."""
    from scipy.optimize import least_squares

    from pcslab.errors import InputError

    entries = _entries(measured, cfg.fit)
    if not entries:
        raise InputError(f"none of the observables fitted ({', '.join(cfg.fit)}) is measured in {measured.source}")
    names = list(cfg.parameters)
    held = {p: getattr(cfg, p) for p in ("strut_modulus_mpa", "node_area_ratio") if p not in names}
    lo = np.array([cfg.bounds(p)[0] for p in names])
    hi = np.array([cfg.bounds(p)[1] for p in names])
    means = np.array([measured.scaffolds[i].values[obs][0] for i, obs in entries])
    keys = [OBSERVABLES[obs][0] for _, obs in entries]
    count = {"n": 0}

    def params_of(x) -> dict:
        return {**held, **dict(zip(names, map(float, x)))}

    def predict(p: dict) -> np.ndarray:
        obs = model(p["strut_modulus_mpa"], p["node_area_ratio"])
        return np.array([obs[i][k] for (i, _), k in zip(entries, keys)])

    def residuals(x, sd):
        count["n"] += 1
        r = (predict(params_of(x)) - means) / sd
        message = (
            f"evaluation {count['n']}: "
            + ", ".join(f"{n} {v:.6g}" for n, v in zip(names, x))
            + f": chi2 {float(r @ r):.5g}"
        )
        (progress or log.info)(message)
        return r

    def jacobian(x, sd):
        p = params_of(x)
        base = predict(p)
        J = np.empty((len(entries), len(names)))
        for j, name in enumerate(names):
            if name == "strut_modulus_mpa":  # exact: E*, sigma_el ~ Es; eps_el independent of it
                J[:, j] = [b / p[name] if k in SCALES_WITH_MODULUS else 0.0 for b, k in zip(base, keys)]
            else:
                h = RATIO_STEP * max(abs(p[name]), 1.0)
                h = h if p[name] + h <= hi[j] else -h
                J[:, j] = (predict({**p, name: p[name] + h}) - base) / h
        return J / sd[:, None]

    x = np.array([getattr(cfg, p) for p in names], float)
    starts, sensitivity, result = [x.copy()], None, None
    passes = 2 if cfg.propagate_density_sd else 1
    for k in range(passes):
        if cfg.propagate_density_sd:
            sensitivity = density_sensitivity(model, params_of(x))
        sd = effective_sd(measured, entries, sensitivity)
        budget = max(1, cfg.max_evaluations - count["n"])
        result = least_squares(
            residuals,
            x,
            jac=jacobian,
            bounds=(lo, hi),
            args=(sd,),
            method="trf",
            x_scale="jac",
            xtol=1e-6,
            ftol=1e-8,
            gtol=1e-8,
            max_nfev=budget,
        )
        x = result.x
        if k + 1 < passes:
            starts.append(x.copy())
    J = jacobian(x, sd)
    r = residuals(x, sd)
    return _uncertainty(
        cfg, names, held, x, lo, hi, J, r, sd, entries, measured, model, sensitivity, result, count["n"], starts
    )


def _uncertainty(
    cfg, names, held, x, lo, hi, J, r, sd, entries, measured, model, sensitivity, result, evaluations, starts
) -> FitResult:
    chi2 = float(r @ r)
    dof = len(r) - len(names)
    birge = float(np.sqrt(chi2 / dof)) if dof > 0 else float("nan")
    inflation = max(1.0, birge) if dof > 0 else 1.0
    Js = J * x[None, :]  # relative sensitivities: d residual / d ln p
    _U, S, Vt = np.linalg.svd(Js, full_matrices=False)
    smax = S.max() if S.size else 0.0
    informative = S > RANK_TOL * smax if smax > 0 else np.zeros_like(S, bool)
    cov_rel = np.full((len(names), len(names)), np.inf)
    if informative.all():
        cov_rel = (Vt.T / S**2) @ Vt
    sd_rel = np.sqrt(np.diag(cov_rel)) * inflation
    with np.errstate(invalid="ignore", divide="ignore"):
        correlation = cov_rel / np.sqrt(np.outer(np.diag(cov_rel), np.diag(cov_rel)))
    if not informative.all():
        correlation = np.full_like(cov_rel, np.nan)
    condition = float(smax / S.min()) if S.size and S.min() > 0 else float("inf")
    weakest = {n: float(v) for n, v in zip(names, Vt[-1])} if S.size else {}
    at_bound = {
        n: bool(np.isclose(v, lo[j], rtol=1e-6) or np.isclose(v, hi[j], rtol=1e-6))
        for j, (n, v) in enumerate(zip(names, x))
    }
    values = {n: float(v) for n, v in zip(names, x)}
    sd_abs = {n: float(sd_rel[j] * abs(x[j])) for j, n in enumerate(names)}
    rsd = {n: float(sd_rel[j]) for j, n in enumerate(names)}
    determined, statements = {}, {}
    for j, n in enumerate(names):
        determined[n], statements[n] = _verdict(
            cfg, j, n, names, values, sd_abs, rsd, at_bound, correlation, informative.all(), lo, hi
        )
    rows = _rows(cfg, entries, measured, model, values, held, sd, sensitivity)
    return FitResult(
        names=names,
        values=values,
        held=held,
        sd=sd_abs,
        relative_sd=rsd,
        determined=determined,
        statements=statements,
        at_bound=at_bound,
        correlation=correlation,
        singular_values=S,
        condition_number=condition,
        weakest=weakest,
        chi2=chi2,
        dof=dof,
        birge_ratio=birge,
        sd_inflation=inflation,
        rows=rows,
        density_sensitivity={
            f"{measured.scaffolds[i].pore_size_um:g} um {o}": v for (i, o), v in (sensitivity or {}).items()
        },
        success=bool(result.success),
        message=str(result.message),
        evaluations=evaluations,
        starts=[dict(zip(names, map(float, s))) for s in starts],
    )


def _verdict(cfg, j, name, names, values, sd, rsd, at_bound, correlation, full_rank, lo, hi) -> tuple[bool, str]:
    """Whether ``name`` is determined, and the plain statement why (not)."""
    threshold = cfg.determined_rsd
    modulus_only = not any(o == "buckling_strain" for o in cfg.fit)
    both = {"strut_modulus_mpa", "node_area_ratio"} <= set(names)
    why_product = (
        " Every observable fitted is proportional to Es, so Es and the node-area ratio enter only as "
        "their product Es f(r): the data fix that product, not each."
        if modulus_only and both
        else ""
    )
    if at_bound[name]:
        bound = lo[j] if np.isclose(values[name], lo[j], rtol=1e-6) else hi[j]
        return False, (
            f"not determined: at its bound {bound:g}; the data push it beyond the range searched, so its "
            "SD means nothing." + why_product
        )
    if not full_rank or not np.isfinite(rsd[name]):
        return False, f"not determined: the observables fitted do not constrain it separately.{why_product}"
    text = f"{values[name]:.4g} +- {sd[name]:.2g} (relative SD {rsd[name]:.3g}"
    if rsd[name] <= threshold:
        return True, f"determined: {text} <= {threshold:g})."
    partners = [
        (names[k], correlation[j, k])
        for k in range(len(names))
        if k != j and abs(correlation[j, k]) >= STRONG_CORRELATION
    ]
    tied = "".join(
        f" Correlation {c:+.3f} with {other}: the data fix a combination of the two, not each." for other, c in partners
    )
    return False, f"not determined: {text} > {threshold:g}).{tied}{why_product}"


def _rows(cfg, entries, measured, model, values, held, sd, sensitivity) -> list:
    """Every measured observable of every scaffold against the model at the optimum: fitted ones
    with their residuals, the rest (buckling stress or strain not fitted) reported beside them."""
    params = {**held, **values}
    fitted_sd = {e: s for e, s in zip(entries, sd)}
    rows = []
    for i, s in enumerate(measured.scaffolds):
        o = model.scaffold(i, params["strut_modulus_mpa"], params["node_area_ratio"])
        for obs in s.values:
            key = OBSERVABLES[obs][0]
            if key not in o:
                continue  # the plateau: only the crush has one
            if (i, obs) in fitted_sd:
                sd_eff = fitted_sd[(i, obs)]
            else:
                sd_eff = float(effective_sd(measured, [(i, obs)], sensitivity)[0])
            rows.append(comparison_row(s, obs, o[key], sd_eff, obs in cfg.fit, f"{cfg.specimen} (linear)"))
    return rows
