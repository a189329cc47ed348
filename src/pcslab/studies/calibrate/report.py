"""What a calibration writes: the table of measured against model, the summary, the figure."""

from __future__ import annotations

import numpy as np

from pcslab.studies.calibrate.measurements import OBSERVABLES
from pcslab.studies.calibrate.study import NOT_MODELLED, Calibration

#: the observable's key in pcslab.io.labels (one label per quantity in every figure)
LABEL_KEYS = {obs: columns[0] for obs, columns in OBSERVABLES.items()}


def calibration_frame(cal: Calibration):
    """One row per scaffold, observable and model source: measured, SD, model, residual."""
    import pandas as pd

    return pd.DataFrame(cal.result.rows + cal.crush_rows)


def buckling_description(cfg) -> str:
    if cfg.foams_modelled:
        return (
            f"macroscopic buckling point of a corotational crush of a {cfg.crush_cells}^3 full foam specimen between "
            f"rough plates to {cfg.regularity_crush_strain:g}: where the initial line meets the plateau line "
            "fitted from 0.2 on (thesis Fig. 1.2B), one crush per foam at the set's mean relative density; "
            "sigma_el = E* eps_el"
        )
    if cfg.specimen == "periodic":
        return (
            "first bifurcation of the perfect infinite lattice under uniaxial stress, linearised prebuckling, the "
            "smallest over Bloch waves (the zero wave, the long-wave limit, zone-boundary points: "
            "pcslab.studies.periodic_buckling); sigma_el = E* eps_el"
        )
    return (
        f"first bifurcation of the perfect {cfg.specimen} cube of {cfg.specimen_cells}^3 cells between {cfg.plate} "
        "plates, linear buckling analysis; sigma_el = E* eps_el"
    )


def summary(cal: Calibration) -> dict:
    """``summary.json``: the fitted parameters with their SDs and verdicts, residuals, chi2, what was
    fitted and reported, the prefactor relied on, software version and seed."""
    from pcslab import __version__

    cfg, r = cal.cfg, cal.result
    measured = sorted({row["observable"] for row in r.rows + cal.crush_rows})
    return {
        "software": {"pcslab": __version__},
        "measured_set": cal.measured.source,
        "scaffolds": cal.measured.table(),
        "parameters": r.parameter_summary(cfg),
        "held": r.held,
        "fitted_observables": list(cfg.fit),
        "reported_observables": [o for o in measured if o not in cfg.fit],
        "model": {
            "cell": cfg.cell,
            "specimen": cfg.specimen,
            "divisions": cfg.divisions,
            "beam": cfg.beam,
            "poisson_ratio": cfg.poisson_ratio,
            "axis": cfg.axis,
            "strut_thickness": "from the measured relative density, periodic definition "
            "(pcslab.geometry.density.thickness_for_relative_density)",
            "E_star": "periodic homogenisation (pcslab.studies.periodic)"
            + (
                f" of {cfg.foam_cells}^3-cell Voronoi foams, the mean of the three Young's moduli, {cfg.foams} "
                "foams per regularity"
                if cfg.foams_modelled
                else ""
            )
            if cfg.specimen == "periodic"
            else f"linear compression of the {cfg.specimen} cube of {cfg.specimen_cells}^3 cells, {cfg.plate} plates",
            "buckling": buckling_description(cfg),
            "pore_size": "the measured pore size is the cell width Ps, as the thesis models it; at a given "
            "relative density the model's E* / Es and eps_el do not depend on it",
        },
        "not_modelled": NOT_MODELLED,
        "prefactor": cal.prefactor,
        "residuals": {
            "rows": r.rows,
            "chi2": r.chi2,
            "dof": r.dof,
            "reduced_chi2": r.chi2 / r.dof if r.dof > 0 else None,
            "birge_ratio": r.birge_ratio,
            "sd_inflation": r.sd_inflation,
            "weights": "residual = (model - measured) / sd, linear; sd = measured SD"
            + (
                " with the relative density's SD carried through the model (effective variance)"
                if cfg.propagate_density_sd
                else ""
            )
            + (", and the model's foam-to-foam standard error" if cal.profile is not None else ""),
        },
        "density_sensitivity_dlny_dlnrho": r.density_sensitivity,
        "identifiability": {
            "singular_values_relative": r.singular_values,
            "condition_number": r.condition_number,
            "correlation": {a: {b: r.correlation[i, j] for j, b in enumerate(r.names)} for i, a in enumerate(r.names)},
            "least_determined_direction_dlnp": r.weakest,
            "determined_rsd": cfg.determined_rsd,
            "sd": (
                "regularity: where the profile's parabola rises by 1 in deviance (chi2 + sum ln sd^2); Es: "
                "sqrt(2 / D'') at fixed A, plus dEs/dA times A's SD; both times max(1, Birge ratio) when dof > 0"
                if cal.profile is not None
                else "sqrt(diag((J^T J)^-1)), J the Jacobian of the weighted residuals at the optimum, "
                "times max(1, Birge ratio) when dof > 0"
            ),
        },
        "buckling_check": cal.buckling_check or None,
        "crush": {"runs": cal.crushes, "rows": cal.crush_rows} if cfg.crush or cal.crushes else None,
        "regularity_profile": profile_table(cal) if cal.profile is not None else None,
        "success": r.success,
        "message": r.message,
        "starts": r.starts,
        "evaluations": r.evaluations,
        "model_solves": cal.solves,
        "model_solve_s": cal.solve_s,
        "elapsed_s": cal.elapsed_s,
        "seed": cfg.seed,
        "config": cfg.model_dump(),
    }


def profile_table(cal: Calibration) -> list[dict]:
    """One row per regularity of the profile: the best Es, deviance, chi2 and the model's observables at Es = 1 MPa."""
    rows = []
    for p in cal.profile.points:
        row = {
            "regularity": p.regularity,
            "strut_modulus_mpa": p.strut_modulus_mpa,
            "strut_modulus_sd_mpa": p.strut_modulus_sd_mpa,
            "deviance": p.deviance,
            "chi2": p.chi2,
            "buckling_strain": p.buckling_strain,
            "buckling_strain_se": p.buckling_strain_se,
            "plateau_modulus_per_MPa_Pa": p.plateau_modulus_Pa,
            "foams": len(p.crushes),
        }
        for s, E, se in zip(cal.measured.scaffolds, p.E_star_Pa, p.E_star_se_Pa):
            row[f"E_star_per_MPa_Pa_{s.pore_size_um:g}um"] = float(E)
            row[f"E_star_se_per_MPa_Pa_{s.pore_size_um:g}um"] = float(se)
        rows.append(row)
    return rows


def plot_profile(path, cal: Calibration):
    """The deviance and the best Es against the regularity A, with the fitted A and its SD."""
    from pcslab.io.plots import _pyplot, save_figure

    table = sorted(profile_table(cal), key=lambda row: row["regularity"])
    a = [row["regularity"] for row in table]
    plt = _pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(8, 3.4), dpi=110)
    left.plot(a, [row["deviance"] for row in table], "o-", color="tab:blue", label="deviance")
    left.plot(a, [row["chi2"] for row in table], "s--", color="tab:gray", mfc="white", label="chi2")
    left.set_ylabel("chi2 + sum ln sd^2 (Es at its best for each A)")
    left.legend(frameon=False, fontsize=7)
    right.errorbar(
        a,
        [row["strut_modulus_mpa"] for row in table],
        yerr=[row["strut_modulus_sd_mpa"] for row in table],
        fmt="s-",
        color="tab:orange",
        capsize=3,
    )
    right.set_ylabel("Es at its best, MPa")
    best, sd = cal.profile.best, cal.profile.best_sd
    for ax in (left, right):
        ax.axvline(best, color="k", lw=0.8)
        if np.isfinite(sd):
            ax.axvspan(best - sd, best + sd, color="k", alpha=0.08)
        ax.set_xlabel("regularity A")
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"Profile over the regularity: A {best:.3g}" + (f" +- {sd:.2g}" if np.isfinite(sd) else ""), fontsize=9
    )
    fig.tight_layout()
    return save_figure(fig, path)


def plot_calibration(path, cal: Calibration):
    """Model against measured per pore size, one panel per observable: the measured mean +- SD,
    the fit's model (filled where fitted) and, if run, the crush at the fit."""
    from pcslab.io.labels import label
    from pcslab.io.plots import _pyplot, save_figure

    rows = cal.result.rows + cal.crush_rows
    observables = [o for o in OBSERVABLES if any(row["observable"] == o for row in rows)]
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(observables), figsize=(3.6 * len(observables), 3.6), dpi=110, squeeze=False)
    for ax, obs in zip(axes[0], observables):
        mine = [row for row in rows if row["observable"] == obs]
        meas = {row["pore_size_um"]: (row["measured"], row["measured_sd"]) for row in mine}
        ps = np.array(sorted(meas))
        ax.errorbar(
            ps, [meas[p][0] for p in ps], yerr=[meas[p][1] for p in ps], fmt="ko", capsize=3, label="measured +- SD"
        )
        sources = (
            ((("Voronoi foams",), "s", "tab:blue"), (("crush",), "^", "tab:orange"))
            if cal.profile is not None
            else (((f"{cal.cfg.specimen} (linear)",), "s", "tab:blue"), (("crush",), "^", "tab:orange"))
        )
        for source, marker, colour in sources:
            pts = sorted(
                (row["pore_size_um"], row["model"], row["fitted"])
                for row in mine
                if row["model_source"].startswith(source)
            )
            if not pts:
                continue
            x, y, fitted = zip(*pts)
            name = "model, fitted" if any(fitted) else "model, reported"
            name = "crush at the fit" if source == ("crush",) else name
            ax.plot(x, y, marker=marker, ls="-", color=colour, mfc=colour if any(fitted) else "white", label=name)
        ax.set_xlabel(label("pore_size_um"))
        ax.set_ylabel(label(LABEL_KEYS[obs]))
        ax.grid(alpha=0.3)
        ax.legend(frameon=False, fontsize=7)
    short = {"strut_modulus_mpa": ("Es", " MPa"), "node_area_ratio": ("node-area ratio", ""), "regularity": ("A", "")}
    r = cal.result
    params = ", ".join(
        f"{short[k][0]} {v:.3g}" + (f" +- {r.sd[k]:.2g}" if k in r.sd else " (held)") + short[k][1]
        for k, v in cal.parameters.items()
    )
    fig.suptitle(
        f"Calibration to {cal.measured.source.split(' (')[0]}: {params}; chi2 {cal.result.chi2:.3g}", fontsize=9
    )
    fig.tight_layout()
    return save_figure(fig, path)
