"""Benchmark: the thesis' Kelvin Ps = 110 um corner model compressed to 80 % strain (corotational).

1/8 corner of 10 x 10 x 10 cells (t = 2.95 um, Es = 5.28 MPa, nu = 0.3), rough plate, struts in
``--divisions`` elements, a random vertex imperfection of 0.5 um (seed 1), 80 initial steps,
viscous stabilisation ``--stabilisation`` (beta) where a static step fails, nodes kept from
passing the plate (penalty contact; ``--no-plate-contact``: struts pass through it).
Last line: one JSON object (seconds as ``*_s``).

    python benchmarks/crush.py [--cells 10] [--divisions 2] [--strain 0.8] [--material neo-hookean]
                               [--no-plate-contact]
"""

from __future__ import annotations

import argparse
import json
import platform
import time


def main(argv=None) -> dict:
    import pcslab as pl
    from pcslab.studies.compression import compression

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=10)
    parser.add_argument("--divisions", type=int, default=2)
    parser.add_argument("--strain", type=float, default=0.8)
    parser.add_argument("--steps", type=int, default=80)
    parser.add_argument("--pore-size-um", type=float, default=110.0)
    parser.add_argument("--strut-thickness-um", type=float, default=2.95)
    parser.add_argument("--cell", default="kelvin")
    parser.add_argument("--stabilisation", type=float, default=1e-3)
    parser.add_argument("--material", default="linear-elastic", choices=["linear-elastic", "neo-hookean"])
    parser.add_argument("--plate-contact", action=argparse.BooleanOptionalAction, default=True)
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    model = pl.Model(
        pl.mesh_lattice(pl.lattice(args.cell, args.pore_size_um, args.cells), args.divisions),
        pl.CircularSection(args.strut_thickness_um),
        pl.LinearElastic(5.28, 0.3),
    )
    r = compression(
        model,
        "eighth",
        "rough",
        strain=args.strain,
        steps=args.steps,
        formulation="corotational",
        material=args.material,
        imperfection_um=0.5,
        seed=1,
        stabilisation=args.stabilisation,
        plate_contact=args.plate_contact,
    )
    total = time.perf_counter() - t0
    out = {
        "cell": args.cell,
        "material": args.material,
        "pore_size_um": args.pore_size_um,
        "cells": args.cells,
        "divisions": args.divisions,
        "dofs": r.model.n_dofs,
        "total_s": total,
        "steps": r.steps,
        "newton_iterations": r.newton_iterations,
        "max_strain_reached": float(r.strain[-1]),
        "success": r.success,
        "message": r.message,
        "stabilisation": args.stabilisation,
        "stabilised_steps": r.stabilised_steps,
        "stabilisation_energy_ratio": r.stabilisation_energy_ratio,
        "bifurcation_strain": r.bifurcation_strain,
        "plate_contact": args.plate_contact,
        "nodes": r.model.n_nodes,
        "plate_contact_nodes": r.plate_contact_nodes,
        "max_plate_penetration_um": r.max_plate_penetration_um,
        "first_contact_strain": r.first_contact_strain,
        "final_stress_Pa": float(r.stress_Pa[-1]),
        "E_star_Pa": r.E_star_Pa,
        **{k: v for k, v in r.landmarks.items() if k != "plateau_range"},
        "machine": f"{platform.machine()}, python {platform.python_version()}",
    }
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
