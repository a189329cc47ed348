"""Benchmark: linear compression of the full Kelvin specimen, 10 x 10 x 10 cells, 10 elements per strut.

Ps = 110 um, t = 2.95 um, Es = 5.28 MPa (thesis Table 2.4), rough plates, 10 strain steps to 0.05;
also its 1/8 corner. Last line: one JSON object of the figures (seconds as ``*_s``).

    python benchmarks/compression.py [--cells 10] [--divisions 10]
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import argparse
import time

from _report import report


def main(argv=None) -> dict:
    import pcslab as pl
    from pcslab.studies.compression import compression

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=10)
    parser.add_argument("--divisions", type=int, default=10)
    args = parser.parse_args(argv)
    out = {"cells": args.cells, "divisions": args.divisions}
    t0 = time.perf_counter()
    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(110.0, args.cells), args.divisions),
        pl.CircularSection(2.95),
        pl.LinearElastic(5.28, 0.3),
    )
    out["nodes"], out["dofs"] = model.n_nodes, model.n_dofs
    t1 = time.perf_counter()
    full = compression(model, "full", "rough", strain=0.05, steps=10)
    t2 = time.perf_counter()
    eighth = compression(model, "eighth", "rough", strain=0.05, steps=10)
    t3 = time.perf_counter()
    out.update(
        model_s=t1 - t0,
        full_s=t2 - t1,
        eighth_s=t3 - t2,
        total_s=t3 - t0,
        E_star_full_Pa=full.E_star_Pa,
        E_star_eighth_Pa=eighth.E_star_Pa,
    )
    return report(out)


if __name__ == "__main__":
    main()
