"""Outputs of an optimisation: trials.csv, candidates.csv, best.json and figures."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from pcslab.io.files import write_json
from pcslab.io.tables import write_table

log = logging.getLogger(__name__)

CANDIDATE_COLUMNS = (
    "strut_thickness_um",
    "strut_modulus_mpa",
    "pore_size_um",
    "percent_area_contraction",
    "porosity_percent_eq13",
    "porosity_percent",
    "k_ce_median_N_per_m",
    "k_ce_geomean_N_per_m",
    "k_ce_abs_mean_N_per_m",
)


def trials_table(study, cfg):
    """Every trial: number, state, parameters, objectives, constraint values, feasibility, results."""
    import pandas as pd

    rows = []
    names = [
        f"objective_{k}" if kind != "target" else f"objective_log10_distance_{k}" for k, kind in cfg.optimize.objectives
    ]
    for t in study.get_trials(deepcopy=False):
        row = {"number": t.number, "state": t.state.name, **t.params}
        values = t.values or [np.nan] * len(names)
        row.update(dict(zip(names, values)))
        for key, value in t.user_attrs.items():
            row[key] = str(value) if isinstance(value, (list, dict)) else value
        rows.append(row)
    frame = pd.DataFrame(rows)
    if "feasible" not in frame:
        frame["feasible"] = False
    frame["feasible"] = frame["feasible"].fillna(False).astype(bool) & (frame["state"] == "COMPLETE")
    return frame.sort_values("number").reset_index(drop=True), names


def write_outputs(out: Path, study, cfg, elapsed_s: float) -> dict:
    """trials.csv, candidates.csv, best.json and the figures; returns best.json's content with the
    ``files`` written (not in best.json)."""
    out = Path(out)
    trials, names = trials_table(study, cfg)
    write_table(trials, out / "trials.csv", parquet=False)
    feasible = trials[trials["feasible"]]
    single = len(names) == 1
    if single:
        ranked = feasible.sort_values(names[0])
    else:  # the Pareto front of the feasible trials
        ranked = feasible.iloc[_pareto(feasible[names].to_numpy(), cfg)]
    # the base design's values for the parameters that are not design variables
    base = cfg.base.model_dump()
    cand = ranked.head(cfg.optimize.candidates).copy()
    for col in CANDIDATE_COLUMNS:
        if col not in cand:
            cand[col] = base.get(col, np.nan)
    columns = ["number", *[c for c in CANDIDATE_COLUMNS], *names]
    write_table(cand[[c for c in columns if c in cand]], out / "candidates.csv", parquet=False)
    best = {}
    if len(ranked):
        top = ranked.iloc[0]
        params = {k: float(top[k]) for k in cfg.optimize.variables}
        best = {
            "params": params,
            "trial": int(top["number"]),
            "feasible": True,
            "derived": {k: float(top[k]) for k in cfg.optimize.derived if k in top},
            **{
                k: float(top[k])
                for k in (
                    "percent_area_contraction",
                    "porosity_percent",
                    "porosity_percent_eq13",
                    "k_ce_median_N_per_m",
                    "k_ce_geomean_N_per_m",
                )
                if k in top
            },
            "objectives": {n: float(top[n]) for n in names},
        }
        if not single:
            best["pareto_front"] = [
                {
                    "trial": int(r["number"]),
                    **{k: float(r[k]) for k in cfg.optimize.variables},
                    **{n: float(r[n]) for n in names},
                }
                for _, r in ranked.iterrows()
            ]
    else:
        best = {"params": None, "feasible": False, "reason": "no feasible trial"}
    errors = trials.loc[trials["state"] == "FAIL", "error"] if "error" in trials else []
    summary = {
        **best,
        "first_error": str(errors.iloc[0]) if len(errors) else "",
        "trials": len(trials),
        "complete": int((trials["state"] == "COMPLETE").sum()),
        "failed": int((trials["state"] == "FAIL").sum()),
        "feasible_trials": len(feasible),
        "elapsed_s": elapsed_s,
    }
    files = [out / "trials.csv", out / "candidates.csv", write_json(out / "best.json", summary)]
    files += _plots(out, study, trials, names, cfg)
    return {**summary, "files": files}


def _pareto(values: np.ndarray, cfg) -> np.ndarray:
    signs = np.array([-1.0 if kind == "max" else 1.0 for _, kind in cfg.optimize.objectives])
    v = values * signs
    keep = np.ones(len(v), dtype=bool)
    for i in range(len(v)):
        dominated = np.all(v <= v[i], axis=1) & np.any(v < v[i], axis=1)
        keep[i] = not dominated.any()
    order = np.argsort(v[keep, 0])
    return np.flatnonzero(keep)[order]


def best_so_far(values, feasible, maximize: bool = False) -> np.ndarray:
    """The best feasible value among the trials up to each one: NaN before the first feasible
    trial, then carried across infeasible ones (no gaps in the line)."""
    v = np.where(np.asarray(feasible, bool), np.asarray(values, float), np.nan)
    sign = -1.0 if maximize else 1.0
    return sign * np.fmin.accumulate(sign * v)  # fmin ignores NaN, so an infeasible trial keeps the best


def _plots(out: Path, study, trials, names, cfg) -> list[Path]:
    """history.png, importance.png (several variables) and pareto.png (several objectives), as
    far as the trials allow; returns those written."""
    from pcslab.io.labels import label, unit, words
    from pcslab.io.plots import _pyplot

    plt = _pyplot()
    written = []
    ok = trials[trials["state"] == "COMPLETE"]
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=110)
    y = names[0]
    feas = ok["feasible"]
    ax.scatter(ok.loc[feas, "number"], ok.loc[feas, y], s=14, label="feasible")
    ax.scatter(ok.loc[~feas, "number"], ok.loc[~feas, y], s=14, marker="x", color="grey", label="infeasible")
    if feas.any():
        best = best_so_far(ok[y], feas, maximize=cfg.optimize.objectives[0][1] == "max")
        ax.step(ok["number"], best, where="post", color="k", lw=1.2, label="best feasible so far")
    ax.set_xlabel(label("trial"))
    ax.set_ylabel(label(y))
    ax.set_yscale("log" if (ok[y] > 0).all() and len(ok) else "linear")
    ax.legend(frameon=False)
    ax.grid(alpha=0.3)
    fig.savefig(out / "history.png", bbox_inches="tight")
    plt.close(fig)
    written.append(out / "history.png")

    if len(cfg.optimize.variables) > 1 and len(ok) >= 4:
        try:
            import warnings

            import optuna

            sign = -1.0 if cfg.optimize.objectives[0][1] == "max" else 1.0  # PED-ANOVA ranks low targets
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # its reminder of exactly that
                imp = optuna.importance.get_param_importances(
                    study,
                    evaluator=optuna.importance.PedAnovaImportanceEvaluator(),
                    target=lambda t: sign * t.values[0],
                )
            fig, ax = plt.subplots(figsize=(5.6, 3.2), dpi=110)
            ax.barh([label(k) for k in imp], list(imp.values()))
            ax.set_xlabel(f"{words('importance')} for {words(y)} ({unit('importance')})")
            fig.savefig(out / "importance.png", bbox_inches="tight")
            plt.close(fig)
            written.append(out / "importance.png")
        except Exception as e:  # noqa: BLE001 - importance needs enough distinct trials; not worth failing the run
            log.warning("parameter importance not computed: %s", e)

    if len(names) > 1 and len(ok):
        fig, ax = plt.subplots(figsize=(5.6, 4.4), dpi=110)
        ax.scatter(ok[names[0]], ok[names[1]], s=12, c=np.where(ok["feasible"], "C0", "lightgrey"))
        front = ok[ok["feasible"]]
        if len(front):
            idx = _pareto(front[names].to_numpy(), cfg)
            ax.plot(front.iloc[idx][names[0]], front.iloc[idx][names[1]], "o-", color="C3", label="Pareto front")
            ax.legend(frameon=False)
        ax.set_xlabel(label(names[0]))
        ax.set_ylabel(label(names[1]))
        fig.savefig(out / "pareto.png", bbox_inches="tight")
        plt.close(fig)
        written.append(out / "pareto.png")
    return written
