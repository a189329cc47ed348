"""A nominal 14-day culture of a free-floating scaffold, and how its contraction depends on the
seeding density, the strut modulus, the pore size and the remodelling law (issue: contraction
over days; docs/validation.md, "Culture over days").

Every case is the nominal culture of ``pcslab culture`` (the thesis' nominal scaffold and cells,
Table 2.6, free floating; the culture defaults of :mod:`pcslab.studies.culture.config`) with one
key changed:

* seeding density: 500, 1,000 (nominal) and 2,000 cells;
* strut modulus Es and 2 Es (a stiffer crosslinking);
* pore size 96 and 150 um (nominal) at the nominal strut thickness;
* remodelling: deadband (nominal, tau 24 h), deadband with tau 12 h and 48 h, maxwell (tau 24 h);
* linear against corotational, on a 3^3 scaffold with 80 cells seeded uniformly (the nominal's
  cells per volume).

Each case runs in ``OUT/cases/NAME`` with its checkpoints, so a rerun resumes where it stopped;
``OUT/culture_study.csv`` gets a row per finished case (volume and diameter contraction at days
1, 3, 5, 7 and 14, each the mean over half a day about it; cells at the end; the day the linear
analysis leaves its range: the table of docs/validation.md), ``OUT/culture_study.png`` the
curves. The last line printed is a JSON object.

    python examples/culture_study.py --out results/culture_study   # about 25 minutes
    python examples/culture_study.py --out results/quick --days 2  # the same cases, 2 days
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

CASES = {
    "nominal": {},
    "cells_500": {"cell_count": 500},
    "cells_2000": {"cell_count": 2000},
    "stiffer_struts_2Es": {"strut_modulus_mpa": "2x"},
    "pore_size_96": {"pore_size_um": 96.0},
    "deadband_tau_12h": {"tau_h": 12.0},
    "deadband_tau_48h": {"tau_h": 48.0},
    "maxwell_tau_24h": {"remodelling": "maxwell"},
    # linear against corotational, on a 3^3 scaffold with the nominal's cells per volume, seeded
    # uniformly (the nominal scaffold's corotational culture takes hours: docs/benchmarks.md)
    "small_linear": {"cells": 3, "cell_count": 80, "seeding": "uniform"},
    "small_corotational": {"cells": 3, "cell_count": 80, "seeding": "uniform", "formulation": "corotational"},
}
REPORT_DAYS = (1.0, 3.0, 5.0, 7.0, 14.0)


def case_config(name: str, days: float):
    from pcslab.studies.culture import CultureConfig

    keys = dict(CASES[name])
    if keys.get("strut_modulus_mpa") == "2x":
        keys["strut_modulus_mpa"] = 2 * CultureConfig().strut_modulus_mpa
    return CultureConfig(days=days, **keys)


def run_case(name: str, out: Path, days: float) -> dict:
    from pcslab.studies.culture import Culture, run_culture
    from pcslab.studies.culture.output import write_culture_outputs

    cfg = case_config(name, days)
    t0 = time.perf_counter()
    result = run_culture(Culture(cfg), out=out / "cases" / name)
    write_culture_outputs(out / "cases" / name, result, cfg.model_dump(), plot=True)
    s, series = result.summary, result.series
    row = {"case": name, **{k: v for k, v in CASES[name].items()}, "wall_s": time.perf_counter() - t0}
    for day in REPORT_DAYS:
        if day <= days + 1e-9:  # the mean over half a day about it (the last half day at the end)
            near = series[(series["time_d"] > day - 0.25) & (series["time_d"] <= day + 0.25)]
            for key in ("percent_volume_contraction", "percent_diameter_contraction"):
                row[f"{key}_day_{day:g}"] = float(near[key].mean())
    row["percent_diameter_contraction_end"] = s["final_percent_diameter_contraction"]
    row["percent_volume_contraction_end"] = s["final_percent_volume_contraction"]
    row["cells_end"] = s["final_cells"]
    row["linear_valid_until_day"] = s.get("linear_invalid_from_day", days)
    return row


def plot(out: Path, names) -> Path:
    import pandas as pd

    from pcslab.io.plots import _pyplot, save_figure

    plt = _pyplot()
    groups = {
        "seeding density": ["cells_500", "nominal", "cells_2000"],
        "strut modulus and pore size": ["nominal", "stiffer_struts_2Es", "pore_size_96"],
        "remodelling": ["nominal", "deadband_tau_12h", "deadband_tau_48h", "maxwell_tau_24h"],
        "formulation (3^3 scaffold)": ["small_linear", "small_corotational"],
    }
    fig, axes = plt.subplots(1, 4, figsize=(18, 4), sharey=True)
    for ax, (title, members) in zip(axes, groups.items()):
        for name in members:
            path = out / "cases" / name / "culture.parquet"
            if name in names and path.exists():
                s = pd.read_parquet(path)
                ax.plot(s["time_d"], s["percent_diameter_contraction"].rolling(8, min_periods=1).mean(), label=name)
        ax.set_title(title)
        ax.set_xlabel("time (days)")
        if ax.lines:
            ax.legend()
    axes[0].set_ylabel("diameter contraction (%), 2 h running mean")
    fig.tight_layout()
    return save_figure(fig, out / "culture_study.png")


def main(argv=None) -> dict:
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
    from _report import ResumableRows

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--days", type=float, default=14.0)
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = ResumableRows(out / "culture_study.csv", ("case",))
    for name in args.cases:
        if (name,) not in rows:
            rows.add(run_case(name, out, args.days))
            print(json.dumps(rows.table.iloc[-1].to_dict(), default=str))
    plot(out, args.cases)
    summary = {row["case"]: row["percent_diameter_contraction_end"] for row in rows.table.to_dict("records")}
    print(json.dumps(summary))
    return summary


if __name__ == "__main__":
    main()
