"""Benchmark: the nominal cell-matrix simulation (thesis Table 2.6) end to end in one process.

Geometry, mesh, supports, assembly, factorisation, placement of 1,000 cells, solve and
post-processing; then further random replicates on the same scaffold (factorisation reused).
The thesis' figure: about 100 simulations per hour with ANSYS on a 6-core laptop (36 s each).
Last line: one JSON object of the figures (seconds as ``*_s``).

    python benchmarks/cells.py [--replicates 20]
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import argparse
import statistics
import time

from _report import report


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--replicates", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=3, help="repeats of the first simulation (median)")
    args = parser.parse_args(argv)

    t_import = time.perf_counter()
    from pcslab.studies.cells import CellsConfig, CellStudy

    import_s = time.perf_counter() - t_import
    CellStudy(CellsConfig(cells=2, cell_space_radius_um=100, cell_count=10)).run([0])  # warm up lazy imports

    totals, parts = [], []
    for r in range(args.repeat):
        t0 = time.perf_counter()
        study = CellStudy(CellsConfig())
        result = study.run([r])[0]
        totals.append(time.perf_counter() - t0)
        parts.append(
            {**study.timings, **{k: v for k, v in result.summary["timings"].items() if k not in study.timings}}
        )
    t1 = time.perf_counter()
    results = study.run(range(100, 100 + args.replicates))
    replicate_s = (time.perf_counter() - t1) / args.replicates
    out = {
        "nodes": study.mesh.n_nodes,
        "dofs": study.model.n_dofs,
        "factorised_dofs": study.solver.system.n_free,
        "cells": 1000,
        "import_s": import_s,
        "total_s": statistics.median(totals),
        "replicate_s": replicate_s,
        **{k: statistics.median(p[k] for p in parts) for k in parts[0]},
        "simulations_per_hour": 3600 / replicate_s,
        "k_ce_median_N_per_m": statistics.median(r.summary["k_ce_median_N_per_m"] for r in results),
        "percent_area_contraction_mean": statistics.mean(r.summary["percent_area_contraction"] for r in results),
    }
    return report(out)


if __name__ == "__main__":
    main()
