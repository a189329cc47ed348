"""Benchmark: the AMG settings on the linear compression system of a full Kelvin specimen.

Kelvin Ps = 110 um, t = 2.95 um, Es = 5.28 MPa, one element per strut, rough plates, the full
``cells^3`` specimen (the system ``pcslab compress --solver amg`` solves). The system is built
once per size and factorised by PARDISO (the reference); then every variant of
:class:`~pcslab.fem.linalg.multigrid.MultigridSettings` is set up and solved ``--repeat`` times
(best wall and CPU time kept: the machine is shared). ``baseline`` is pyamg's own solver with its
defaults on the per-dof matrix, as before the tuning. The last line is one JSON object.

    python benchmarks/amg_tuning.py [--cells 10 20] [--variants default radius1 ...] [--repeat 2]
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import argparse
import time
from dataclasses import replace

import numpy as np
from _report import report

from pcslab.fem.linalg.multigrid import MultigridSettings

DEFAULT = MultigridSettings()
VARIANTS = {
    "default": DEFAULT,
    "double": replace(DEFAULT, single_precision=False),
    "radius1": replace(DEFAULT, aggregate_radius=1),
    "radius1_diagonal": replace(DEFAULT, aggregate_radius=1, jacobi_weighting="diagonal"),
    "radius1_energy": replace(DEFAULT, aggregate_radius=1, prolongation="energy"),
    "radius1_theta0.05": replace(DEFAULT, aggregate_radius=1, strength_theta=0.05),
    "radius3": replace(DEFAULT, aggregate_radius=3),
    "sweeps2": replace(DEFAULT, sweeps=2),
    "unsmoothed": replace(DEFAULT, prolongation="none"),
    "improve4": replace(DEFAULT, improve_candidates=4),
    "max_coarse1000": replace(DEFAULT, max_coarse=1000),
}


def compression_system(cells: int):
    """The reduced full-specimen system (PARDISO-factorised) and its timings."""
    from pcslab.fem.linear import LinearSystem
    from pcslab.scaffold import ScaffoldConfig, build_model
    from pcslab.studies.specimens import full_specimen, plate_supports

    cfg = ScaffoldConfig(
        cell="kelvin", pore_size_um=110.0, strut_thickness_um=2.95, strut_modulus_mpa=5.28, cells=(cells,) * 3
    )
    spec = full_specimen(build_model(cfg), "y")
    t0 = time.perf_counter()
    system = LinearSystem(spec.model, plate_supports(spec, "rough", 0.05 * spec.height_um), backend="pardiso")
    rhs = -(system.K_fp @ system.fixed_values)
    t1 = time.perf_counter()
    x = system.factor.solve(rhs)
    return system, rhs, x, {"pardiso_total_s": time.perf_counter() - t0, "pardiso_solve_s": time.perf_counter() - t1}


def baseline(system, rhs):
    """pyamg's own smoothed aggregation and CG on the per-dof matrix (the settings before)."""
    import pyamg
    import scipy.sparse as sp

    K = system.K_ff
    s = 1.0 / np.sqrt(K.diagonal())
    A = (sp.diags(s) @ K @ sp.diags(s)).tocsr()
    near = system._near_null("amg")
    t0 = time.perf_counter()
    ml = pyamg.smoothed_aggregation_solver(
        A, B=near.modes / s[:, None], symmetry="symmetric", strength="symmetric", max_coarse=500
    )
    t1 = time.perf_counter()
    history: list[float] = []
    y = ml.solve(s * rhs, tol=1e-10, accel="cg", maxiter=2000, residuals=history)
    return s * y, {
        "operator_complexity": ml.operator_complexity(),
        "levels": len(ml.levels),
        "iterations": len(history) - 1,
        "setup_s": t1 - t0,
        "solve_s": time.perf_counter() - t1,
    }


def variant(system, rhs, settings):
    from pcslab.fem.linalg.amg import AMGSolver

    t0, c0 = time.perf_counter(), time.process_time()
    solver = AMGSolver(system.K_ff, system._near_null("amg"), settings=settings)
    t1, c1 = time.perf_counter(), time.process_time()
    y = solver.solve(rhs)
    t2, c2 = time.perf_counter(), time.process_time()
    return y, {
        "operator_complexity": solver.cycle.operator_complexity,
        "levels": len(solver.cycle.sizes),
        "iterations": solver.iterations[-1],
        "setup_s": t1 - t0,
        "solve_s": t2 - t1,
        "setup_cpu_s": c1 - c0,
        "solve_cpu_s": c2 - c1,
        "hierarchy_MB": solver.cycle.nbytes / 1e6,
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, nargs="+", default=[10, 20])
    parser.add_argument("--variants", nargs="+", default=["baseline", *VARIANTS], choices=["baseline", *VARIANTS])
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args(argv)
    out: dict = {}
    for cells in args.cells:
        system, rhs, x, direct = compression_system(cells)
        out[f"{cells}_unknowns"] = system.n_free
        out.update({f"{cells}_{k}": v for k, v in direct.items()})
        for name in args.variants:
            best: dict = {}
            for _ in range(1 if name == "baseline" else args.repeat):
                y, figures = baseline(system, rhs) if name == "baseline" else variant(system, rhs, VARIANTS[name])
                for k, v in figures.items():
                    best[k] = min(best.get(k, np.inf), v) if k.endswith("_s") else v
            best["max_displacement_error"] = float(np.abs(y - x).max() / np.abs(x).max())
            best["total_s"] = best["setup_s"] + best["solve_s"]
            print(cells, name, {k: round(v, 4) if isinstance(v, float) else v for k, v in best.items()}, flush=True)
            out.update({f"{cells}_{name}_{k}": v for k, v in best.items()})
    return report(out)


if __name__ == "__main__":
    main()
