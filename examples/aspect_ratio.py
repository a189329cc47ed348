"""The thesis' second open question: what strut orientation (the Kelvin cell's aspect ratio) does.

The thesis suggested that the cubic cells' higher E* came from their struts' alignment with the
load (Fig. 4.2, Appendix A.3). Here Kelvin cells of aspect ratio AR = W / H from 0.5 to 2 (W = D =
Ps = 110 um, H = Ps / AR, all 36 struts of equal length, Appendix A.2.2) are homogenised
periodically at one relative density (that of Ps 110 um, t 2.95 um at AR 1, 0.00479; t from the
``periodic`` definition), giving the whole orthotropic stiffness: E_x, E_y, E_z, the Poisson's
ratios and the shear moduli (``PeriodicCell.elastic_constants``). y is the cell's height axis:
AR < 1 elongates the cells along y, AR > 1 flattens them. Beside them, the nominal cell study's k_ce
median (1,000 cells of 25 nN in a 400 um sphere, fixed z faces; a lattice at least 1 mm along every
axis; seed 1).

Checks: AR = 1 has cubic symmetry (E_x = E_y = E_z) and its E* is Zhu, Knott & Mills' (1997) closed
form for Euler-Bernoulli struts; the compliance is symmetric (Maxwell-Betti: nu_ij / E_i = nu_ji /
E_j).

Writes ``OUT/aspect_ratio.csv``, ``OUT/aspect_ratio.png`` and ``OUT/summary.json``; the last line
printed is a JSON object.

    python examples/aspect_ratio.py --out results/aspect_ratio   # about a minute
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

ES, NU = 5.28, 0.3
PORE_SIZE_UM, REFERENCE_THICKNESS_UM = 110.0, 2.95
ASPECT_RATIOS = (0.5, 0.667, 0.8, 1.0, 1.25, 1.5, 2.0)


def case(
    aspect_ratio: float,
    rho: float,
    beam: str = "euler-bernoulli",
    cell_lattice_um: float = 1000.0,
    cell_count: int = 1000,
) -> dict:
    import pcslab as pl
    from pcslab.geometry.density import thickness_for_relative_density
    from pcslab.studies.cells.config import CellsConfig
    from pcslab.studies.cells.study import CellStudy
    from pcslab.studies.periodic import PeriodicCell

    t0 = time.perf_counter()
    period = pl.kelvin_lattice(PORE_SIZE_UM, 1, aspect_ratio=aspect_ratio)
    t = thickness_for_relative_density(period, rho, "periodic")
    model = pl.Model(pl.mesh_lattice(period, 1), pl.CircularSection(t), pl.LinearElastic(ES, NU), beam=beam)
    row = {
        "aspect_ratio": aspect_ratio,
        "relative_density": rho,
        "strut_thickness_um": t,
        "strut_length_um": period.strut_length_um,
        **PeriodicCell(model).elastic_constants(),
    }
    pitch = period.size_um
    counts = [math.ceil(cell_lattice_um / p) for p in pitch]
    cfg = CellsConfig(
        cell="kelvin",
        pore_size_um=PORE_SIZE_UM,
        aspect_ratio=aspect_ratio,
        strut_thickness_um=t,
        cells=counts,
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
    cells = CellStudy(cfg).run(seeds=(1,))[0].summary
    row.update(
        {
            "k_ce_median_N_per_m": cells["k_ce_median_N_per_m"],
            "percent_area_contraction": cells["percent_area_contraction"],
            "elapsed_s": time.perf_counter() - t0,
        }
    )
    return row


def plot(table, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for column, label in (("E_x_Pa", "E_x = E_z"), ("E_y_Pa", "E_y (height axis)")):
        axes[0].plot(table.aspect_ratio, table[column], "o-", label=label)
    axes[0].set_ylabel("Young's modulus (Pa)")
    axes[0].set_yscale("log")
    for column in ("G_xz_Pa", "G_xy_Pa"):
        axes[1].plot(table.aspect_ratio, table[column], "o-", label=column[:4].replace("_", " "))
    axes[1].set_ylabel("shear modulus (Pa)")
    axes[2].plot(table.aspect_ratio, table.k_ce_median_N_per_m, "o-")
    axes[2].set_ylabel("k_ce median (N/m)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel("aspect ratio W / H")
        ax.axvline(1.0, color="0.7", lw=0.8)
    axes[0].legend(fontsize=8)
    axes[1].legend(fontsize=8)
    fig.suptitle(f"Kelvin cells of aspect ratio W/H at relative density {table.relative_density.iloc[0]:.4g}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> dict:
    import pandas as pd

    import pcslab as pl
    from pcslab.geometry.density import periodic_relative_density
    from pcslab.io.tables import write_table
    from pcslab.reference import kelvin_periodic_modulus_Pa

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--aspect-ratios", type=float, nargs="+", default=list(ASPECT_RATIOS))
    parser.add_argument("--cell-count", type=int, default=1000, help="cells of the cell study")
    parser.add_argument("--cell-lattice-um", type=float, default=1000.0, help="smallest extent of the cell study")
    parser.add_argument("--out", type=Path, default=Path("results/aspect_ratio"))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    rho = periodic_relative_density(pl.kelvin_lattice(PORE_SIZE_UM, 1), REFERENCE_THICKNESS_UM)
    rows = []
    for ar in args.aspect_ratios:
        rows.append(case(ar, rho, cell_lattice_um=args.cell_lattice_um, cell_count=args.cell_count))
        r = rows[-1]
        print(
            f"AR {ar:g}: t {r['strut_thickness_um']:.3f} um, E_x {r['E_x_Pa']:.4g}, E_y {r['E_y_Pa']:.4g}, "
            f"E_z {r['E_z_Pa']:.4g} Pa, k_ce {r['k_ce_median_N_per_m']:.3g} N/m ({r['elapsed_s']:.0f} s)",
            flush=True,
        )
    table = pd.DataFrame(rows)
    write_table(table, args.out / "aspect_ratio.csv", parquet=False)
    plot(table, args.out / "aspect_ratio.png")
    figures = {"relative_density": rho, "elapsed_s": float(table.elapsed_s.sum())}
    if 1.0 in args.aspect_ratios:
        one = table[table.aspect_ratio == 1.0].iloc[0]
        closed = kelvin_periodic_modulus_Pa(ES, one.strut_thickness_um, one.strut_length_um)
        figures.update(
            {
                "ar1_cubic_symmetry": float(max(abs(one.E_x_Pa / one.E_y_Pa - 1), abs(one.E_z_Pa / one.E_y_Pa - 1))),
                "ar1_vs_zhu_knott_mills": float(one.E_y_Pa / closed - 1),
            }
        )
    figures["max_betti_asymmetry"] = float(
        max(
            (table.nu_xy / table.E_x_Pa - table.nu_yx / table.E_y_Pa).abs().max()
            / (table.nu_yx / table.E_y_Pa).abs().min(),
            0.0,
        )
    )
    (args.out / "summary.json").write_text(json.dumps(figures, indent=2) + "\n")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print(json.dumps(figures))
    return figures


if __name__ == "__main__":
    main()
