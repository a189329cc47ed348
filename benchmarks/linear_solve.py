"""Benchmark: the linear solver on the nominal Kelvin scaffold, every strut in 10 elements.

Kelvin lattice Ps = 150 um, t = 3 um, 7 x 7 x 7 cells (84,084 nodes, 504,504 dofs); faces
z = 0 and z = max fixed; a lateral load on the top face, then 20 further load cases of 2,000
random point forces (like cells) reusing the factorisation. Reports the median of ``--repeat``
runs. The last line printed is one JSON object of the figures (seconds as ``*_s``).

    python benchmarks/linear_solve.py [--cells 10] [--backend cholmod|splu] [--no-condense]
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import argparse
import statistics
import time

import numpy as np
from _report import report


def run_once(cells: int, divisions: int, backend: str, condense: bool, extra: int, seed: int) -> dict:
    import pcslab as pl

    t0 = time.perf_counter()
    lattice = pl.kelvin_lattice(pore_size_um=150.0, cells=cells)
    mesh = pl.mesh_lattice(lattice, divisions=divisions)
    model = pl.Model(mesh, pl.CircularSection(3.0), pl.LinearElastic(E_MPa=5.0, nu=0.3))
    bc = pl.Constraints().fix(pl.face(mesh, "z_min")).fix(pl.face(mesh, "z_max"))
    t1 = time.perf_counter()
    system = pl.LinearSystem(model, bc, backend=backend, condense=condense)
    t2 = time.perf_counter()
    f = pl.Loads().force(pl.face(mesh, "y_max"), fx=1e-3).vector(model.n_dofs)
    u, _ = system.solve_many(f)
    t3 = time.perf_counter()

    rng = np.random.default_rng(seed)
    F = np.zeros((model.n_dofs, extra))
    for j in range(extra):
        nodes = rng.choice(mesh.n_nodes, size=2000, replace=False)
        F[(6 * nodes[:, None] + np.arange(3)).ravel(), j] = rng.normal(size=6000) * 0.025
    t4 = time.perf_counter()
    system.solve_many(F)
    t5 = time.perf_counter()
    return {
        "nodes": mesh.n_nodes,
        "dofs": model.n_dofs,
        "reduced_dofs": system.n_free,
        "nonzeros": int(system.K_ff.nnz),
        "backend": system.factor.name,
        "condense": condense,
        "geometry_mesh_s": t1 - t0,
        "assembly_s": system.timings["assembly_s"] + system.timings["check_s"],
        "factor_s": system.timings["factor_s"],
        "solve_s": t3 - t2,
        "extra_rhs_s": (t5 - t4) / extra,
        "total_s": t3 - t0,
        "max_displacement_um": float(np.abs(u).max()),
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=7)
    parser.add_argument("--divisions", type=int, default=10)
    parser.add_argument("--backend", default="auto", choices=["auto", "pardiso", "cholmod", "splu"])
    parser.add_argument("--no-condense", action="store_true", help="solve the fully meshed system")
    parser.add_argument("--extra", type=int, default=20, help="extra right-hand sides")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)

    runs = [
        run_once(args.cells, args.divisions, args.backend, not args.no_condense, args.extra, seed=r)
        for r in range(args.repeat)
    ]
    out = {k: (statistics.median(r[k] for r in runs) if k.endswith("_s") else runs[0][k]) for k in runs[0]}
    out.update(cells=args.cells, divisions=args.divisions, repeat=args.repeat)
    return report(out)


if __name__ == "__main__":
    main()
