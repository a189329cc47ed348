"""Benchmark: CG + GAMG (``--solver petsc``) on a Kelvin block, its near-null space and smoothers.

Kelvin Ps = 110 um, t = 2.95 um, Es = 5.28 MPa (the ``pcslab compress`` defaults otherwise: one
element per strut, Timoshenko), the full specimen between rough plates, one strain level. For
each variant: assembly, GAMG setup and one solve (CG iterations), and the displacement against
the first variant's. Run it serially or under ``mpiexec -n N`` (rank 0 prints). The last line
printed is one JSON object of the figures.

    python benchmarks/petsc_gamg.py [--cells 10] [--variants rigid+sor,none]
    mpiexec -n 2 .venv/bin/python benchmarks/petsc_gamg.py --cells 16
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import argparse
import time

import numpy as np
from _report import report

CHEBYSHEV_JACOBI = {"mg_levels_ksp_type": "chebyshev", "mg_levels_pc_type": "jacobi"}  # GAMG's own default
#: name -> (near-null space, level smoother options)
VARIANTS = {
    "none": ("none", CHEBYSHEV_JACOBI),
    "rigid": ("coordinates", CHEBYSHEV_JACOBI),
    "rigid+pbjacobi": ("coordinates", {"mg_levels_ksp_type": "chebyshev", "mg_levels_pc_type": "pbjacobi"}),
    "rigid+cheb-sor": ("coordinates", {"mg_levels_ksp_type": "chebyshev", "mg_levels_pc_type": "sor"}),
    "rigid+sor": ("coordinates", {"mg_levels_ksp_type": "richardson", "mg_levels_pc_type": "sor"}),
    "modes+sor": ("modes", {"mg_levels_ksp_type": "richardson", "mg_levels_pc_type": "sor"}),
}


def run(cells: int, names: list[str]) -> dict:
    from pcslab.fem.distributed import DistributedSystem
    from pcslab.fem.linalg.petsc import PREFIX, petsc
    from pcslab.scaffold import build_model
    from pcslab.studies.compression import CompressionConfig
    from pcslab.studies.specimens import full_specimen, plate_supports

    PETSc = petsc()
    cfg = CompressionConfig(
        cell="kelvin", pore_size_um=110, strut_thickness_um=2.95, strut_modulus_mpa=5.28, cells=cells
    )
    t0 = time.perf_counter()
    spec = full_specimen(build_model(cfg), "y")
    bc = plate_supports(spec, "rough", 0.01 * spec.height_um)
    out = {"cells": cells, "ranks": PETSc.COMM_WORLD.getSize(), "build_s": time.perf_counter() - t0}
    reference = None
    options = PETSc.Options(PREFIX)
    for name in names:  # over a handful of variants
        near_null, smoother = VARIANTS[name]
        for k, v in smoother.items():
            options[k] = v
        PETSc.COMM_WORLD.barrier()
        t1 = time.perf_counter()
        system = DistributedSystem(spec.model, bc, near_null=near_null)
        t2 = time.perf_counter()
        u = system.solve().u
        t3 = time.perf_counter()
        reference = u if reference is None else reference
        s = system.solver_summary()
        out["unknowns"] = system.n_free
        out[name] = {
            "iterations": s["solver_iterations"],
            "levels": s["gamg_levels"],
            "assembly_s": round(system.timings["assembly_s"], 3),
            "setup_s": round(system.timings["factor_s"], 3),
            "solve_s": round(t3 - t2, 3),
            "total_s": round(t3 - t1, 3),
            "difference": float(np.abs(u - reference).max() / np.abs(reference).max()),
        }
        if PETSc.COMM_WORLD.getRank() == 0:
            print(name, out[name], flush=True)
    return out


def main(argv=None) -> dict | None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=10)
    parser.add_argument("--variants", default=",".join(VARIANTS))
    args = parser.parse_args(argv)
    out = run(args.cells, args.variants.split(","))
    from pcslab import mpi

    return report(out) if mpi.is_root() else None


if __name__ == "__main__":
    main()
