"""Benchmark: the thesis' Kelvin Ps = 110 um corner model compressed to 80 % strain (corotational).

1/8 corner of 10 x 10 x 10 cells (t = 2.95 um, Es = 5.28 MPa, nu = 0.3), rough plate, struts in
``--divisions`` elements, a random vertex imperfection of 0.5 um (``--seed``, default 1), 80 initial steps,
viscous stabilisation ``--stabilisation`` (beta) where a static step fails, nodes kept from
passing the plate (penalty contact; ``--no-plate-contact``: struts pass through it), and strut-strut
contact past 0.5 strain (``--contact``/``--no-contact`` to choose; its pairs, penetration, closest
approach, densification onset and share of the run time are reported).
Last line: one JSON object (seconds as ``*_s``).

``--seeds 0 1 2 3 4``: the robustness mode. The same crush once per imperfection seed, each
seed's strain reached, time, steps and landmarks printed as it finishes (and, with ``--out DIR``,
written to ``DIR/crush_seeds.csv`` as it goes; a rerun skips the seeds there); the JSON line then
holds every seed and the worst case.

    python benchmarks/crush.py [--cells 10] [--divisions 2] [--strain 0.8] [--material neo-hookean]
                               [--no-plate-contact] [--no-contact] [--seeds 0 1 2 3 4 [--out DIR]]
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))


def crush_once(args, seed: int) -> dict:
    """One crush of the corner model with imperfection seed ``seed``: its figures."""
    import pcslab as pl
    from pcslab.studies.compression import compression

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
        seed=seed,
        stabilisation=args.stabilisation,
        plate_contact=args.plate_contact,
        contact=args.contact,
        contact_penalty_factor=args.contact_penalty_factor,
    )
    return {
        "seed": seed,
        "cell": args.cell,
        "material": args.material,
        "pore_size_um": args.pore_size_um,
        "cells": args.cells,
        "divisions": args.divisions,
        "dofs": r.model.n_dofs,
        "total_s": time.perf_counter() - t0,
        "steps": r.steps,
        "newton_iterations": r.newton_iterations,
        "max_strain_reached": float(r.strain[-1]),
        "success": r.success,
        "message": r.message,
        "stabilisation": args.stabilisation,
        "stabilised_steps": r.stabilised_steps,
        "raised_stabilisation_steps": r.raised_stabilisation_steps,
        "stabilisation_energy_ratio": r.stabilisation_energy_ratio,
        "end_out_of_balance": r.end_out_of_balance,
        "bifurcation_strain": r.bifurcation_strain,
        "plate_contact": args.plate_contact,
        "nodes": r.model.n_nodes,
        "plate_contact_nodes": r.plate_contact_nodes,
        "max_plate_penetration_um": r.max_plate_penetration_um,
        "first_contact_strain": r.first_contact_strain,
        "final_stress_Pa": float(r.stress_Pa[-1]),
        "E_star_Pa": r.E_star_Pa,
        **{k: v for k, v in r.landmarks.items() if k != "plateau_range"},
        **{k: v for k, v in (r.strut_contact or {}).items() if k != "curve"},
    }


#: the arguments that make a run what it is (with the seed, the key of a row of crush_seeds.csv)
RUN_SETTINGS = (
    "cells",
    "divisions",
    "strain",
    "steps",
    "pore_size_um",
    "strut_thickness_um",
    "cell",
    "stabilisation",
    "material",
    "plate_contact",
    "contact",
    "contact_penalty_factor",
)


def seeds_mode(args) -> dict:
    """The crush for every seed of ``args.seeds``; the rows, and the worst strain and time."""
    from _report import ResumableRows

    # a case is a seed under these settings: a rerun with other settings into the same DIR adds rows
    settings = {k: getattr(args, k) for k in RUN_SETTINGS}
    rows = ResumableRows(Path(args.out) / "crush_seeds.csv", ("seed", *RUN_SETTINGS)) if args.out else None
    if rows is not None:
        Path(args.out).mkdir(parents=True, exist_ok=True)
    done = []
    for seed in args.seeds:
        case = (seed, *settings.values())
        if rows is not None and case in rows:
            same = rows.table[(rows.table[["seed", *RUN_SETTINGS]] == list(case)).all(axis=1)]
            done.append(same.iloc[0].to_dict())
            print(f"seed {seed}: already in {rows.csv}", flush=True)
            continue
        row = {**crush_once(args, seed), **settings}
        done.append(row)
        if rows is not None:
            rows.add(row)
        print(
            f"seed {seed}: strain {row['max_strain_reached']:.3f} in {row['total_s']:.0f} s, {row['steps']} steps "
            f"({row['stabilised_steps']} stabilised), {row['newton_iterations']} iterations; E* {row['E_star_Pa']:.4g} "
            f"Pa, buckling at {row['buckling_strain']:.3g}, plateau {row['plateau_modulus_Pa']:.4g} Pa; {row['message']}",
            flush=True,
        )
    return {
        "material": args.material,
        "cells": args.cells,
        "divisions": args.divisions,
        "strain": args.strain,
        "seeds": list(args.seeds),
        "strain_reached": {str(int(r["seed"])): float(r["max_strain_reached"]) for r in done},
        "time_s": {str(int(r["seed"])): float(r["total_s"]) for r in done},
        "all_reached": bool(all(float(r["max_strain_reached"]) >= args.strain - 1e-9 for r in done)),
        "min_strain_reached": float(min(r["max_strain_reached"] for r in done)),
        "max_total_s": float(max(r["total_s"] for r in done)),
        "machine": f"{platform.machine()}, python {platform.python_version()}",
    }


def main(argv=None) -> dict:
    from pcslab.memory import keep_freed_memory

    keep_freed_memory()  # as the command line: where PCSLAB_KEEP_FREED_MEMORY=1 asks (pcslab.memory)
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
    parser.add_argument(
        "--contact",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="strut-strut contact (default: on past 0.5 strain)",
    )
    parser.add_argument("--contact-penalty-factor", type=float, default=None, help="default 1e3 (x E A / L)")
    parser.add_argument("--seed", type=int, default=1, help="imperfection seed of the single run")
    parser.add_argument("--seeds", type=int, nargs="+", help="the robustness mode: one crush per seed")
    parser.add_argument("--out", help="seeds mode: write crush_seeds.csv here as each seed is done")
    args = parser.parse_args(argv)
    if args.seeds:
        out = seeds_mode(args)
    else:
        out = {**crush_once(args, args.seed), "machine": f"{platform.machine()}, python {platform.python_version()}"}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
