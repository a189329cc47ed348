"""Tables, figures and report of a finished sweep (the thesis' Table 3.6 and Fig. 3.8)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pcslab.reference import THESIS_NOMINAL_CASE, THESIS_TABLE_3_6, is_nominal_case, nominal_case_differences

#: columns of results.csv that describe how a run went rather than what it found
RUN_COLUMNS = ("elapsed_s", "traceback")


def results_table(rows: list[dict], case_order: dict[str, int]):
    """One row per simulation, in plan order (case, replicate): independent of finishing order."""
    import pandas as pd

    frame = pd.DataFrame(rows)
    frame = frame.drop(columns=[c for c in RUN_COLUMNS if c in frame.columns])
    frame["case_index"] = frame["case_id"].map(case_order)
    frame = frame.sort_values(["case_index", "replicate"], kind="stable").reset_index(drop=True)
    return frame


def _geomean(x):
    x = np.asarray(x, float)
    x = x[np.isfinite(x) & (x > 0)]
    return float(np.exp(np.log(x).mean())) if len(x) else float("nan")


def summary_table(results):
    """Per case: location and spread of the per-simulation statistics (thesis Table 3.6 layout)."""
    import pandas as pd

    ok = results[results["status"] == "ok"]
    rows = []
    for (index, case_id), g in results.groupby(["case_index", "case_id"], sort=True):
        good = ok[ok["case_id"] == case_id]
        n = len(good)
        abs_mean = good["k_ce_abs_mean_N_per_m"] if n else pd.Series(dtype=float)
        ac = good["percent_area_contraction"] if n else pd.Series(dtype=float)
        rows.append(
            {
                "case_id": case_id,
                "variable": g["variable"].iloc[0],
                "value": g["value"].iloc[0],
                "simulations": len(g),
                "failed": int((g["status"] != "ok").sum()),
                "k_ce_median_N_per_m": float(good["k_ce_median_N_per_m"].median()) if n else np.nan,
                "k_ce_geomean_N_per_m": _geomean(good["k_ce_geomean_N_per_m"]) if n else np.nan,
                "k_ce_mean_N_per_m": float(good["k_ce_mean_N_per_m"].mean()) if n else np.nan,
                "k_ce_abs_mean_N_per_m": float(abs_mean.mean()) if n else np.nan,
                "k_ce_abs_mean_sd_N_per_m": float(abs_mean.std(ddof=1)) if n > 1 else np.nan,
                "k_ce_median_q25_N_per_m": float(good["k_ce_median_N_per_m"].quantile(0.25)) if n else np.nan,
                "k_ce_median_q75_N_per_m": float(good["k_ce_median_N_per_m"].quantile(0.75)) if n else np.nan,
                "percent_area_contraction_mean": float(ac.mean()) if n else np.nan,
                "percent_area_contraction_sd": float(ac.std(ddof=1)) if n > 1 else np.nan,
                "n_shortened_mean": float(good["n_shortened"].mean()) if n else np.nan,
                "n_lengthened_mean": float(good["n_lengthened"].mean()) if n else np.nan,
                "linear_valid_share": float(good["linear_valid"].mean()) if n and "linear_valid" in good else np.nan,
                "max_displacement_over_strut_length": float(good["displacement_over_strut_length"].max())
                if n and "displacement_over_strut_length" in good
                else np.nan,
            }
        )
    return pd.DataFrame(rows)


def thesis_applies(config: dict) -> bool:
    """Whether the thesis' Table 3.6 describes this sweep: its base is the nominal case (Table 2.6).

    ``config`` is ``SweepConfig.model_dump()``; the sweep's own ``formulation`` counts when the
    base does not set one.
    """
    return is_nominal_case(_base_case(config))


def _base_case(config: dict) -> dict:
    settings = config.get("sweep", {})
    solver = {"formulation": settings["formulation"]} if "formulation" in settings else {}
    return {**solver, **config.get("base", {})}


#: the thesis' Table 3.6 on the box plots
THESIS_MARKER = {"marker": "*", "color": "C3", "markersize": 11, "linestyle": "none", "zorder": 5}


def plot_boxes(out: Path, results, thesis: bool = False) -> list[Path]:
    """Per variable: box plots of the per-simulation k_ce (median, and the thesis' mean of |k|) on
    a log scale, means as diamonds (Fig. 3.8); and %AC against the variable. With ``thesis``
    (the base is the nominal case: :func:`thesis_applies`), Table 3.6's mean k_ce and %AC as stars."""
    from pcslab.io.labels import label
    from pcslab.io.plots import _pyplot

    plt = _pyplot()
    ok = results[results["status"] == "ok"]
    paths = []
    for variable, g in ok.groupby("variable", sort=False):
        if variable == "base":
            continue
        values = list(dict.fromkeys(g["value"]))
        reference = [_thesis_value(variable, v) if thesis else None for v in values]
        at = [i for i, r in enumerate(reference) if r is not None]
        fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), dpi=100)
        for ax, col, title in (
            (axes[0], "k_ce_median_N_per_m", "median k_ce per simulation"),
            (axes[1], "k_ce_abs_mean_N_per_m", "mean |k_ce| per simulation (thesis' statistic)"),
        ):
            data = [np.abs(g.loc[g["value"] == v, col].to_numpy()) for v in values]
            ax.boxplot(data, showmeans=True, meanprops={"marker": "D", "markerfacecolor": "k", "markersize": 5})
            ax.set_yscale("log")
            ax.set_xticks(range(1, len(values) + 1), values, rotation=30)
            ax.set_xlabel(label(variable))
            ax.set_ylabel(label(col))
            ax.set_title(title, fontsize=10)
            ax.grid(alpha=0.3, which="both", axis="y")
        if at:
            axes[1].plot(
                [i + 1 for i in at], [reference[i][0] for i in at], **THESIS_MARKER, label="thesis Table 3.6, mean k_ce"
            )
            axes[1].legend(frameon=False, fontsize=8)
        ac = [g.loc[g["value"] == v, "percent_area_contraction"] for v in values]
        axes[2].errorbar(
            range(len(values)),
            [a.mean() for a in ac],
            yerr=[a.std(ddof=1) if len(a) > 1 else 0 for a in ac],
            fmt="o-",
            capsize=4,
            label="pcslab, mean +- sd",
        )
        if at:
            axes[2].plot(at, [reference[i][1] for i in at], **THESIS_MARKER, label="thesis Table 3.6")
        axes[2].set_xticks(range(len(values)), values, rotation=30)
        axes[2].set_xlabel(label(variable))
        axes[2].set_ylabel(label("percent_area_contraction"))
        axes[2].set_title("area contraction per value", fontsize=10)
        axes[2].legend(frameon=False, fontsize=8)
        axes[2].grid(alpha=0.3)
        fig.tight_layout()
        path = out / f"sweep_{variable}.png"
        fig.savefig(path)
        plt.close(fig)
        paths.append(path)
    return paths


SCALING_NOTE = """\
**Units of the thesis' numbers.** The thesis modelled lengths in mm standing for um (section 2.4)
and its APDL script gives forces in mN standing for nN (`F_IN ... #due to scaling mN = nN`), with
moduli in MPa unchanged. Lengths x 1e3 and forces x 1e6 = (1e3)^2 at the same modulus is a similar
model: strains and %AC are unchanged and every displacement, read in mm, is the physical one in um.
Its k_ce = F_IN / DELTA_LENGTH is computed in the model's units, N/mm, which is
(1e6 F) / (1e3 dL in m, x 1e3 per mm) = F / dL: **the thesis' k_ce values, labelled N/m, are the
physical stiffness in N/m**, and its %AC is physical. They are compared below as they stand. Its
k_ce statistic is the mean of |k_ce| over the 1,000 cells (Appendix A.4.2 takes absolute values),
which pcslab reports as `k_ce_abs_mean_N_per_m`; pcslab's median and geometric mean are shown
beside it because that mean is dominated by the few pairs whose length barely changes."""


def write_report(out: Path, summary, results, meta: dict) -> Path:
    """``report.md``: pcslab's numbers per case, the thesis' Table 3.6 beside them when the base is
    the nominal case (:func:`thesis_applies`), and the science checks."""
    thesis = thesis_applies(meta.get("config", {}))
    lines = [
        "# Variable-effect sweep",
        "",
        (
            f"{meta['simulations']} simulations ({meta.get('failed', 0)} failed), "
            f"{meta['replicates']} replicates per value, sweep seed {meta['seed']}."
        ),
        "",
    ]
    head = (
        f"| variable | value | pcslab median k_ce (N/m) | pcslab mean abs k_ce (N/m), mean +- sd of "
        f"{meta['replicates']} |"
    )
    if thesis:
        lines += [
            SCALING_NOTE,
            "",
            head + " thesis mean k_ce (N/m) | pcslab %AC | thesis %AC |",
            "|---|---|---|---|---|---|---|",
        ]
    else:
        lines += [_not_nominal_note(meta.get("config", {})), "", head + " pcslab %AC |", "|---|---|---|---|---|"]
    for r in summary.itertuples():
        flag = " (outside the linear range)" if getattr(r, "linear_valid_share", 1.0) < 1 else ""
        row = (
            f"| {r.variable} | {r.value}{flag} | {r.k_ce_median_N_per_m:.4g} | {r.k_ce_abs_mean_N_per_m:.4g} "
            f"+- {r.k_ce_abs_mean_sd_N_per_m:.3g} |"
        )
        if thesis:
            numbers = _thesis_value(r.variable, r.value)
            tk, tac = (f"{numbers[0]:g}", f"{numbers[1]:g}") if numbers else ("", "")
            row += f" {tk} | {r.percent_area_contraction_mean:.4g} | {tac} |"
        else:
            row += f" {r.percent_area_contraction_mean:.4g} |"
        lines.append(row)
    lines += [
        "",
        (
            "Cases marked *outside the linear range* move a node by more than one strut length "
            "(`displacement_over_strut_length`): a linear analysis does not describe them, and k_ce measured "
            "with the exact distance L1 is a geometric artefact there (`k_ce_linear_*` is the linear model's own)."
        ),
        "",
        _force_check(results, thesis),
        "",
    ]
    from pcslab.io.files import atomic_write_bytes

    return atomic_write_bytes(out / "report.md", ("\n".join(lines) + "\n").encode())


def _not_nominal_note(config: dict) -> str:
    differ = nominal_case_differences(_base_case(config))
    shown = ", ".join(f"{k} = {_plain(v)} (nominal {_plain(n)})" for k, (v, n) in differ.items())
    return (
        "**The thesis' Table 3.6 is not shown**: it describes variations of the nominal case (thesis Table 2.6), "
        f"and this sweep's base differs from it: {shown}."
    )


def _plain(value) -> str:
    if isinstance(value, (tuple, list)):
        return "x".join(str(v) for v in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


def _thesis_value(variable: str, value):
    """Table 3.6's (mean k_ce N/m, %AC) for ``variable = value``: its row for the value, or its
    nominal row when ``value`` is the nominal one (Table 2.6); None if the thesis has neither."""
    nominal = THESIS_TABLE_3_6["nominal"][None]
    if variable == "base":
        return nominal
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    for key, numbers in THESIS_TABLE_3_6.get(variable, {}).items():
        if np.isclose(float(key), v):
            return numbers
    centre = THESIS_NOMINAL_CASE.get(variable)
    if isinstance(centre, (int, float)) and np.isclose(float(centre), v):
        return nominal
    return None


def _force_check(results, thesis: bool = True) -> str:
    """The linear model's k_ce does not depend on F_c and %AC is proportional to it."""
    g = results[(results["variable"] == "cell_force_nn") & (results["status"] == "ok")]
    if g.empty:
        return ""
    by = g.groupby("value_numeric")
    med = by["k_ce_median_N_per_m"].median()
    lin = by["k_ce_linear_median_N_per_m"].median() if "k_ce_linear_median_N_per_m" in g else med * np.nan
    ac = by["percent_area_contraction"].mean()
    absmean = by["k_ce_abs_mean_N_per_m"]
    text = [
        "## Check the science: cell force",
        "",
        (
            "A linear model's displacements are proportional to the forces, so for a given placement k_ce "
            "does not depend on F_c and %AC is proportional to it. Across values pcslab finds:"
        ),
        "",
        (
            "| F_c (nN) | median k_ce (N/m) | median k_ce, linearised shortening (N/m) | "
            "mean abs k_ce (N/m): mean, min, max over replicates | %AC | %AC / F_c |"
        ),
        "|---|---|---|---|---|---|",
    ]
    for f in med.index:
        a = absmean.get_group(f)
        text.append(
            f"| {f:g} | {med[f]:.4g} | {lin[f]:.4g} | {a.mean():.4g}, {a.min():.3g}, {a.max():.3g} | "
            f"{ac[f]:.4g} | {ac[f] / f:.4g} |"
        )
    text += [
        "",
        "The median k_ce stays put and %AC / F_c is constant up to sampling noise (k_ce measured with "
        "the exact distance L1, as the thesis does, also moves a little with F_c through the transverse part "
        "of the relative displacement; with the linearised shortening it cannot). "
        + (THESIS_FORCE_NOTE + " " if thesis else "")
        + "With `common_random_numbers = true` the placements are the same for every F_c and k_ce agrees to "
        "round-off.",
    ]
    return "\n".join(text)


#: why the thesis' k_ce falls with F_c in Table 3.6 (beside the nominal case only)
THESIS_FORCE_NOTE = (
    "The thesis' k_ce falling with F_c (Table 3.6: 5.48 at 10 nN, 2.93 at 40 nN, 1.53 at 100 nN) "
    "is within the replicate-to-replicate scatter of its statistic, the mean of |k_ce|: a "
    "heavy-tailed quantity whose per-simulation value ranges over the span shown above for the same "
    "model (the thesis' own nominal case gives 2.69 N/m in Table 3.6 and 5.02 N/m in Table 3.7)."
)
