"""The thesis' first open question: cubic against Kelvin cells at equal relative density.

The thesis compared the two lattices at equal Ps and t, which gives the cubic lattice about a third
of the Kelvin lattice's strut volume (periodic densities 2.36 and 6.66 (t / Ps)^2), and suggested
comparing them "keeping the relative density of the two scaffolds constant". Here t is chosen for
each cell so that the infinite lattice's exact relative density is rho (``periodic`` definition),
and for rho = 0.003, 0.006, 0.012 and Ps = 96, 110 um (Es 5.28 MPa, nu 0.3, Timoshenko struts):

* E* (linear) of the infinite lattice by periodic homogenisation; for the cubic lattice checked
  against the spring model, Eq. 2.6-2.9 with infinitely many cells: E* = Es A / Ps^2 (exact);
* buckling strain and stress and the plateau modulus (pcslab.studies.curves) of the 1/8 corner of
  an 8^3 specimen (a 4^3 corner), corotational, rough plates, 0.5 um imperfection (seed 1), to 0.5;
* the nominal cell study's k_ce median and %AC (1,000 cells of 25 nN in a 400 um sphere, fixed
  z faces, thesis Table 2.6; a lattice of at least 1 mm; seed 1).

Writes ``OUT/equal_density.csv`` (a row per case, appended as it goes: a rerun skips what is
there), ``OUT/equal_density.png`` and ``OUT/summary.json``; the last line printed is a JSON object.

    python examples/equal_density.py --out results/equal_density   # about 3 minutes
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

ES, NU = 5.28, 0.3
DENSITIES = (0.003, 0.006, 0.012)
PORE_SIZES_UM = (96.0, 110.0)
CELLS = ("kelvin", "cubic")


def case(
    cell: str,
    pore_size_um: float,
    rho: float,
    corner_cells: int = 8,
    cell_lattice_um: float = 1000.0,
    cell_count: int = 1000,
) -> dict:
    """One lattice at one density: its E*, compression landmarks and the nominal cell study."""
    import pcslab as pl
    from pcslab.geometry.density import periodic_relative_density, thickness_for_relative_density
    from pcslab.reference import cubic_periodic_modulus_Pa
    from pcslab.studies.cells.config import CellsConfig
    from pcslab.studies.cells.study import CellStudy
    from pcslab.studies.compression import compression
    from pcslab.studies.periodic import periodic_properties

    t0 = time.perf_counter()
    period = pl.lattice(cell, pore_size_um, 1)
    t = thickness_for_relative_density(period, rho, "periodic")
    row = {
        "cell": cell,
        "pore_size_um": pore_size_um,
        "relative_density": rho,
        "strut_thickness_um": t,
        "relative_density_check": periodic_relative_density(period, t),
    }
    model = pl.Model(pl.mesh_lattice(period, 1), pl.CircularSection(t), pl.LinearElastic(ES, NU))
    row["E_star_periodic_Pa"] = periodic_properties(model).E_star_Pa
    if cell == "cubic":  # the spring model (Eq. 2.6-2.9) of the infinite lattice, the independent check
        row["E_star_spring_Pa"] = cubic_periodic_modulus_Pa(ES, t, pore_size_um)
    corner = pl.Model(
        pl.mesh_lattice(pl.lattice(cell, pore_size_um, corner_cells), 2),
        pl.CircularSection(t),
        pl.LinearElastic(ES, NU),
    )
    crushed = compression(
        corner,
        "eighth",
        "rough",
        strain=0.5,
        steps=40,
        formulation="corotational",
        imperfection_um=0.5,
        seed=1,
        stabilisation=1e-3,
    )
    row.update(
        {
            "E_star_corner_Pa": crushed.E_star_Pa,
            "buckling_strain": crushed.landmarks["buckling_strain"],
            "buckling_stress_Pa": crushed.landmarks["buckling_stress_Pa"],
            "plateau_modulus_Pa": crushed.landmarks["plateau_modulus_Pa"],
            "crush_reached_strain": float(crushed.strain[-1]),
        }
    )
    cells = math.ceil(cell_lattice_um / pore_size_um)
    cfg = CellsConfig(
        cell=cell,
        pore_size_um=pore_size_um,
        strut_thickness_um=t,
        cells=cells,
        strut_modulus_mpa=ES,
        poisson_ratio=NU,
        cell_count=cell_count,
        cell_force_nn=25.0,
        cell_space_radius_um=400.0,
        max_separation_um=100.0,
        supports="fixed-z-faces",
        divisions=1,
        fine_zone="auto",
        fine_divisions=10,
        seed=1,
    )
    result = CellStudy(cfg).run(seeds=(1,))[0].summary
    row.update(
        {
            "cells_per_axis": cells,
            "k_ce_median_N_per_m": result["k_ce_median_N_per_m"],
            "percent_area_contraction": result["percent_area_contraction"],
            "elapsed_s": time.perf_counter() - t0,
        }
    )
    return row


def plot(table, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [
        ("E_star_periodic_Pa", "E* (Pa), infinite lattice"),
        ("buckling_stress_Pa", "buckling stress (Pa)"),
        ("plateau_modulus_Pa", "plateau modulus (Pa)"),
        ("k_ce_median_N_per_m", "k_ce median (N/m)"),
    ]
    fig, axes = plt.subplots(1, len(panels), figsize=(4 * len(panels), 3.4))
    for ax, (column, label) in zip(axes, panels):
        for (cell, ps), group in table.groupby(["cell", "pore_size_um"]):
            ax.plot(
                group["relative_density"],
                group[column],
                "o-" if cell == "kelvin" else "s--",
                label=f"{cell}, Ps {ps:g} um",
            )
        ax.set_xscale("log")
        ax.set_xlabel("relative density")
        ax.set_ylabel(label)
    axes[0].set_yscale("log")
    axes[0].legend(fontsize=7)
    fig.suptitle("Cubic and Kelvin cells at equal relative density")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> dict:
    import pandas as pd

    from pcslab.io.tables import write_table

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--densities", type=float, nargs="+", default=list(DENSITIES))
    parser.add_argument("--pore-sizes-um", type=float, nargs="+", default=list(PORE_SIZES_UM))
    parser.add_argument("--corner-cells", type=int, default=8, help="cells per axis of the compressed specimen")
    parser.add_argument("--cell-count", type=int, default=1000, help="cells of the cell study")
    parser.add_argument("--cell-lattice-um", type=float, default=1000.0, help="smallest lattice of the cell study")
    parser.add_argument("--out", type=Path, default=Path("results/equal_density"))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    csv = args.out / "equal_density.csv"
    done = pd.read_csv(csv) if csv.exists() else pd.DataFrame(columns=["cell", "pore_size_um", "relative_density"])
    have = {(r.cell, float(r.pore_size_um), float(r.relative_density)) for r in done.itertuples()}
    for ps in args.pore_sizes_um:
        for rho in args.densities:
            for cell in CELLS:
                if (cell, ps, rho) in have:
                    continue
                row = case(cell, ps, rho, args.corner_cells, args.cell_lattice_um, args.cell_count)
                done = pd.concat([done, pd.DataFrame([row])], ignore_index=True) if len(done) else pd.DataFrame([row])
                write_table(done, csv, parquet=False)  # atomically, after every case
                print(
                    f"{cell} Ps {ps:g} rho {rho:g}: t {row['strut_thickness_um']:.3f} um, E* "
                    f"{row['E_star_periodic_Pa']:.4g} Pa, buckling {row['buckling_strain']:.3g} at "
                    f"{row['buckling_stress_Pa']:.3g} Pa, k_ce {row['k_ce_median_N_per_m']:.3g} N/m "
                    f"({row['elapsed_s']:.0f} s)",
                    flush=True,
                )
    table = pd.read_csv(csv)
    plot(table, args.out / "equal_density.png")
    cubic = table[table.cell == "cubic"]
    wide = table.pivot_table(
        index=["pore_size_um", "relative_density"],
        columns="cell",
        values=["E_star_periodic_Pa", "buckling_stress_Pa", "k_ce_median_N_per_m"],
    )
    figures = {
        "cases": len(table),
        "cubic_spring_max_rel_error": float((cubic.E_star_periodic_Pa / cubic.E_star_spring_Pa - 1).abs().max()),
        "E_cubic_over_kelvin": [
            float(v) for v in (wide["E_star_periodic_Pa"]["cubic"] / wide["E_star_periodic_Pa"]["kelvin"])
        ],
        "k_ce_cubic_over_kelvin": [
            float(v) for v in (wide["k_ce_median_N_per_m"]["cubic"] / wide["k_ce_median_N_per_m"]["kelvin"])
        ],
        "elapsed_s": float(table.elapsed_s.sum()),
    }
    (args.out / "summary.json").write_text(json.dumps(figures, indent=2) + "\n")
    print(table.drop(columns=["relative_density_check"]).to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print(json.dumps(figures))
    return figures


if __name__ == "__main__":
    main()
