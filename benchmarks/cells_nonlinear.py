"""Benchmark: cells that buckle struts, linear against corotational, on the same placements.

The nominal case (thesis Table 2.6: 1,000 cells of 25 nN in a 400 um sphere of a 7^3 Kelvin
Ps = 150 um scaffold) and, with ``--cases``, F_c = 100 nN and C_n = 4,000 (seed 0 each). For each:
the corotational wall time, load steps and Newton iterations, struts buckled, and k_ce / %AC
both ways. Last line: one JSON object (seconds as ``*_s``).

    python benchmarks/cells_nonlinear.py [--cases nominal force_100 count_4000 force_100_count_4000] [--contact]
        [--stabilisation BETA]
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import argparse
import time

from _report import report

CASES = {
    "nominal": {},
    "force_100": {"cell_force_nn": 100.0},
    "count_4000": {"cell_count": 4000},
    "force_100_count_4000": {"cell_force_nn": 100.0, "cell_count": 4000},
}
KEYS = (
    "k_ce_median_N_per_m",
    "k_ce_geomean_N_per_m",
    "k_ce_q25_N_per_m",
    "k_ce_q75_N_per_m",
    "n_lengthened",
    "percent_area_contraction",
    "max_displacement_um",
)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="+", default=["nominal"], choices=list(CASES))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--contact", action="store_true", help="strut-strut contact in the corotational runs (pcslab.fem.strut_contact)"
    )
    parser.add_argument(
        "--stabilisation",
        type=float,
        default=None,
        help="viscous stabilisation beta of the corotational runs (the cells' default: 1e-3)",
    )
    args = parser.parse_args(argv)
    from pcslab.studies.cells import CellsConfig, CellStudy

    out = {}
    for name in args.cases:
        cfg = CellsConfig(**CASES[name])
        linear = CellStudy(cfg).run([args.seed])[0].summary
        t0 = time.perf_counter()
        folded = CellsConfig(
            **CASES[name], formulation="corotational", contact=args.contact, stabilisation=args.stabilisation
        )
        nonlinear = CellStudy(folded).run([args.seed])[0].summary
        out[f"{name}_corotational_s"] = time.perf_counter() - t0
        for key in (
            "load_steps",
            "newton_iterations",
            "stabilised_steps",
            "stabilisation_energy_ratio",
            "end_out_of_balance",
            "buckled_struts",
        ):
            out[f"{name}_{key}"] = nonlinear[key]
        for key in ("strut_contact_pairs", "closest_strut_axes_over_diameter", "strut_contact_s"):
            if key in nonlinear:
                out[f"{name}_{key}"] = nonlinear[key]
        for key in KEYS:
            out[f"{name}_{key}_linear"] = linear[key]
            out[f"{name}_{key}_corotational"] = nonlinear[key]
    out["dofs"] = nonlinear.get("nodes", 0) * 6
    return report(out)


if __name__ == "__main__":
    main()
