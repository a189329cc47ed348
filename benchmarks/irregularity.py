"""How irregularity changes a foam: periodic Voronoi foams of regularity A = 1 (Kelvin), 0.8, 0.6,
0.4, 0.2 at one relative density, several seeds each.

Chosen before looking: Ps 110 um Kelvin-sized cells, relative density 0.00479 (that of the Kelvin
lattice with t = 2.95 um; t from each foam's own periodic strut volume), Es 5.28 MPa, nu 0.3,
Timoshenko struts, edges under 1 % of the mean collapsed (the default). Per foam:

* periodic homogenisation of a 10^3-cell foam (2,000 seeds): the three Young's moduli, Poisson's
  ratios and shear moduli (their means over the axes) and the bulk modulus;
* the first bifurcation strain of a 4^3-cell full specimen between rough plates (linear buckling,
  two elements per strut): the strain at which the first strut buckles, which the longest struts
  decide (it is not the macroscopic buckling point of a stress-strain curve);
* the macroscopic buckling point of the same specimen: a corotational crush (linear-elastic
  struts, no imperfection beyond the foam's own irregularity, the viscous stabilisation of
  ``pcslab compress`` where a static step fails) to ``--crush-strain`` (0.3), the
  buckling point where the initial line meets the plateau line fitted over 0.2-0.3 (thesis Fig.
  1.2B, :mod:`pcslab.studies.curves`), and the plateau modulus; ``--crush-strain 0`` skips it;
* the nominal cell study on a 7^3-cell foam (Ps 150 um as thesis Table 2.6, t from the same
  density, 1,000 cells of 25 nN in a 400 um sphere, fixed z faces, one placement).

Rows go to ``OUT/irregularity.csv`` as each foam is done (atomically; a rerun skips what is
there); ``OUT/irregularity_summary.csv`` holds mean and SD per A, ``OUT/irregularity.png`` the
plot. The last line printed is a JSON object of the figures.

    python benchmarks/irregularity.py --seeds 5 --out results/irregularity   # about 30 minutes
    python benchmarks/irregularity.py --seeds 10 --crush-strain 0   # no crush: about 5 minutes
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import argparse
import json
import time

from _report import ResumableRows, mean_sd

REGULARITIES = (1.0, 0.8, 0.6, 0.4, 0.2)
RHO, ES, NU = 0.00479, 5.28, 0.3
COLUMNS = (
    "E_mean_Pa",
    "nu_mean",
    "G_mean_Pa",
    "K_Pa",
    "first_bifurcation_strain",
    "buckling_strain",
    "buckling_stress_Pa",
    "plateau_modulus_Pa",
    "k_ce_median_N_per_m",
    "percent_area_contraction",
)
#: nominal strain of the corotational crush of the 4^3 specimen (its plateau fitted from 0.2 on)
CRUSH_STRAIN = 0.3


def foam(pore_size_um: float, cells: int, regularity: float, seed: int):
    from pcslab.geometry.density import thickness_for_relative_density
    from pcslab.geometry.voronoi import voronoi_lattice

    lattice = voronoi_lattice(pore_size_um, cells, regularity, seed=seed)
    return lattice, thickness_for_relative_density(lattice, RHO, "periodic")


def case(regularity: float, seed: int, crush_strain: float = CRUSH_STRAIN) -> dict:
    import numpy as np

    import pcslab as pl
    from pcslab.studies.cells.config import CellsConfig
    from pcslab.studies.cells.study import CellStudy
    from pcslab.studies.compression import DEFAULT_STABILISATION
    from pcslab.studies.crush import crush, first_bifurcation
    from pcslab.studies.periodic import PeriodicCell
    from pcslab.studies.specimens import full_specimen

    t0 = time.perf_counter()
    lattice, t = foam(110.0, 10, regularity, seed)
    c = PeriodicCell(
        pl.Model(pl.mesh_lattice(lattice, 1), pl.CircularSection(t), pl.LinearElastic(ES, NU))
    ).elastic_constants()
    row = {
        "regularity": regularity,
        "seed": seed,
        "strut_thickness_um": t,
        "E_mean_Pa": float(np.mean([c[f"E_{a}_Pa"] for a in "xyz"])),
        "nu_mean": float(np.mean([c[k] for k in c if k.startswith("nu_")])),
        "G_mean_Pa": float(np.mean([c[f"G_{k}_Pa"] for k in ("yz", "xz", "xy")])),
        "K_Pa": c["K_Pa"],
        "E_spread": float(np.ptp([c[f"E_{a}_Pa"] for a in "xyz"]) / np.mean([c[f"E_{a}_Pa"] for a in "xyz"])),
    }
    small, t_small = foam(110.0, 4, regularity, seed)
    spec = full_specimen(pl.Model(pl.mesh_lattice(small, 2), pl.CircularSection(t_small), pl.LinearElastic(ES, NU)))
    lam = first_bifurcation(spec, "rough", 0.01 * spec.height_um)
    row["first_bifurcation_strain"] = 0.01 * lam if lam else float("nan")
    row["longest_strut_over_mean"] = float(small.strut_lengths_um.max() / small.strut_lengths_um.mean())
    if crush_strain > 0:  # the macroscopic buckling point: where the initial and plateau lines meet
        curve = crush(
            spec, "rough", crush_strain, steps=round(100 * crush_strain), stabilisation=DEFAULT_STABILISATION
        )  # as pcslab compress carries snap-throughs
        lm = curve.landmarks
        row.update(
            {
                "crush_E_star_Pa": curve.E_star_Pa,
                "buckling_strain": lm["buckling_strain"],
                "buckling_stress_Pa": lm["buckling_stress_Pa"],
                "plateau_modulus_Pa": lm["plateau_modulus_Pa"],
                "crush_strain_reached": float(curve.strain[-1]),
            }
        )
    _cells_lattice, t_cells = foam(150.0, 7, regularity, seed)
    cfg = CellsConfig(
        cell="voronoi",
        regularity=regularity,
        pore_size_um=150.0,
        strut_thickness_um=t_cells,
        cells=7,
        strut_modulus_mpa=ES,
        poisson_ratio=NU,
        cell_count=1000,
        cell_force_nn=25.0,
        cell_space_radius_um=400.0,
        max_separation_um=100.0,
        supports="fixed-z-faces",
        seed=seed,
    )
    summary = CellStudy(cfg).run(seeds=(seed,))[0].summary
    row.update(
        {
            "k_ce_median_N_per_m": summary["k_ce_median_N_per_m"],
            "percent_area_contraction": summary["percent_area_contraction"],
            "elapsed_s": time.perf_counter() - t0,
        }
    )
    return row


def plot(summary, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = summary[summary.regularity == 1.0].iloc[0]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for column in (
        "E_mean_Pa",
        "G_mean_Pa",
        "K_Pa",
        "first_bifurcation_strain",
        "buckling_strain",
        "buckling_stress_Pa",
    ):
        if f"{column}_mean" not in summary:
            continue
        axes[0].errorbar(
            summary.regularity,
            summary[f"{column}_mean"] / base[f"{column}_mean"],
            yerr=summary[f"{column}_sd"] / base[f"{column}_mean"],
            marker="o",
            capsize=3,
            label=column,
        )
    for column in ("k_ce_median_N_per_m", "percent_area_contraction"):
        axes[1].errorbar(
            summary.regularity,
            summary[f"{column}_mean"] / base[f"{column}_mean"],
            yerr=summary[f"{column}_sd"] / base[f"{column}_mean"],
            marker="s",
            capsize=3,
            label=column,
        )
    for ax in axes:
        ax.invert_xaxis()
        ax.set_xlabel("regularity A (1: Kelvin)")
        ax.set_ylabel("over the Kelvin value")
        ax.axhline(1.0, color="0.7", lw=0.8)
        ax.legend(fontsize=7)
    fig.suptitle(f"Periodic Voronoi foams at relative density {RHO}: mean +- SD over seeds")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> dict:
    from pcslab.io.tables import write_table

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--regularities", type=float, nargs="+", default=list(REGULARITIES))
    parser.add_argument("--seeds", type=int, default=10, help="foams per regularity (A = 1 needs one)")
    parser.add_argument("--crush-strain", type=float, default=CRUSH_STRAIN, help="0: no corotational crush")
    parser.add_argument("--out", type=Path, default=Path("results/irregularity"))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = ResumableRows(args.out / "irregularity.csv", ("regularity", "seed"))
    for a in args.regularities:
        for seed in range(1 if a == 1.0 else args.seeds):
            if (a, seed) in rows:
                continue
            row = case(a, seed, args.crush_strain)
            rows.add(row)
            print(
                f"A {a:g} seed {seed}: E {row['E_mean_Pa']:.4g} Pa, nu {row['nu_mean']:.3f}, G "
                f"{row['G_mean_Pa']:.4g} Pa, K {row['K_Pa']:.4g} Pa, first bifurcation "
                f"{row['first_bifurcation_strain']:.3g}, buckling point {row.get('buckling_strain', float('nan')):.3g} "
                f"at {row.get('buckling_stress_Pa', float('nan')):.3g} Pa, k_ce {row['k_ce_median_N_per_m']:.3g} N/m "
                f"({row['elapsed_s']:.0f} s)",
                flush=True,
            )
    done = rows.table
    summary = mean_sd(done, "regularity", COLUMNS).sort_values("regularity", ascending=False)
    write_table(summary, args.out / "irregularity_summary.csv", parquet=False)
    if 1.0 in set(summary.regularity):
        plot(summary, args.out / "irregularity.png")
    print(summary.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    figures = {
        "foams": len(done),
        "elapsed_s": float(done.elapsed_s.sum()),
        **{
            f"{c}_A{a:g}": float(v)
            for a, row in summary.set_index("regularity").iterrows()
            for c, v in row.items()
            if c.endswith("_mean")
        },
    }
    print(json.dumps(figures))
    return figures


if __name__ == "__main__":
    main()
