"""Benchmark: time and peak memory of a linear compression against specimen size, per solver.

Kelvin Ps = 110 um, t = 2.95 um, Es = 5.28 MPa, one element per strut, the full ``n^3``
specimen between rough plates, 10 strain levels (``pcslab compress --specimen full --solver S``).
Every (solver, size) runs in a fresh process, so its peak resident memory is its own. A solver
is run up to ``--max-cells``, and a size is skipped where :mod:`pcslab.sizing` predicts more
memory than is free. Time and memory are fitted as ``c N^p`` in the solved unknowns N, and
extrapolated to the 1/8 Harley disc at Ps = 110 um (``--extrapolate-unknowns``, about 7 M).

``--solvers`` takes any registered backend (``direct``, ``pardiso``, ``cholmod``, ``splu``,
``amg``, and ``petsc`` once that backend is registered; for its 2-rank rows run the one-case mode,
``--one petsc N``, under ``mpiexec -n 2`` and add them with ``--rows-json``). The last line printed
is one JSON object of the figures (seconds as ``*_s``).

    python benchmarks/scale.py [--solvers direct amg] [--cells 10 14 20 24 30] [--max-cells 30]
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import argparse
import json
import os
import subprocess
import time

import numpy as np
from _report import peak_rss_mb, report

HARLEY_EIGHTH_UNKNOWNS = 7.0e6


def one_case(solver: str, cells: int) -> dict:
    """Build and compress one specimen; its timings, unknowns, answer and peak memory."""
    from pcslab.scaffold import ScaffoldConfig, build_model
    from pcslab.studies.compression import compression

    t0 = time.perf_counter()
    cfg = ScaffoldConfig(
        cell="kelvin", pore_size_um=110.0, strut_thickness_um=2.95, strut_modulus_mpa=5.28, cells=(cells,) * 3
    )
    model = build_model(cfg)
    t1 = time.perf_counter()
    r = compression(model, "full", "rough", 0.05, steps=10, solver=solver)
    t2 = time.perf_counter()
    rep = r.solver_report or {}
    return {
        "solver": solver,
        "cells": cells,
        "dofs": int(r.model.n_dofs),
        "E_star_Pa": r.E_star_Pa,
        "build_s": t1 - t0,
        "compression_s": t2 - t1,
        "total_s": t2 - t0,
        "peak_MB": peak_rss_mb(),
        **{k: v for k, v in rep.items() if k != "solver_tolerance"},
    }


def fit(rows: list[dict], key: str) -> tuple[float, float]:
    """``(c, p)`` of ``key ~ c N^p`` over ``rows`` (N: the model dofs, 6 per node; two or more rows)."""
    N = np.array([r["dofs"] for r in rows], float)
    y = np.array([r[key] for r in rows], float)
    p, logc = np.polyfit(np.log(N), np.log(y), 1)
    return float(np.exp(logc)), float(p)


def run_subprocess(solver: str, cells: int, timeout: float) -> dict | None:
    cmd = [sys.executable, __file__, "--one", solver, str(cells)]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=os.environ.copy(), check=False)
    except subprocess.TimeoutExpired:
        print(f"{solver} {cells}^3: over {timeout:.0f} s, stopped", flush=True)
        return None
    if out.returncode != 0:
        print(f"{solver} {cells}^3 failed: {out.stderr.strip().splitlines()[-1:]}", flush=True)
        return None
    return json.loads(out.stdout.strip().splitlines()[-1])


def predicted_fits(solver: str, cells: int) -> bool:
    from pcslab.memory import available_memory_bytes
    from pcslab.sizing import estimate

    est = estimate("kelvin", cells, 1, solve="linear", solver="amg" if solver == "amg" else "direct")
    return est.peak_bytes < available_memory_bytes()


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--solvers", nargs="+", default=["direct", "amg"])
    parser.add_argument("--cells", type=int, nargs="+", default=[10, 14, 20, 24, 30])
    parser.add_argument("--max-cells", type=int, default=30, help="largest specimen (cells per side) per solver")
    parser.add_argument("--timeout", type=float, default=1800.0, help="seconds allowed per case")
    parser.add_argument("--extrapolate-unknowns", type=float, default=HARLEY_EIGHTH_UNKNOWNS)
    parser.add_argument("--rows-json", help="add rows measured elsewhere (e.g. PETSc under mpiexec), a JSON list")
    parser.add_argument("--one", nargs=2, metavar=("SOLVER", "CELLS"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        row = one_case(args.one[0], int(args.one[1]))
        print(json.dumps(row))
        return row

    rows = json.loads(Path(args.rows_json).read_text()) if args.rows_json else []
    for solver in args.solvers:
        for cells in sorted(c for c in args.cells if c <= args.max_cells):
            if not predicted_fits(solver, cells):
                print(f"{solver} {cells}^3: predicted not to fit in memory, skipped", flush=True)
                continue
            row = run_subprocess(solver, cells, args.timeout)
            if row is None:
                break
            rows.append(row)
            print(json.dumps(row), flush=True)
    out: dict = {"rows": rows}
    for solver in sorted({r["solver"] for r in rows}):
        mine = [r for r in rows if r["solver"] == solver]
        if len(mine) < 2:
            continue
        for key, unit in (("total_s", "s"), ("peak_MB", "MB")):
            c, p = fit(mine, key)
            out[f"{solver}_{key}_exponent"] = p
            out[f"{solver}_{key.removesuffix('_s').removesuffix('_MB')}_at_extrapolated_{unit}"] = (
                c * args.extrapolate_unknowns**p
            )
    out["extrapolated_unknowns"] = args.extrapolate_unknowns
    return report(out)


if __name__ == "__main__":
    main()
