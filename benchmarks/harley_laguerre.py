"""Laguerre foams at Harley et al.'s four pore sizes: what a spread of pore sizes does to E*, nu, G
and K, against the uniform Kelvin lattice and the measured E* (thesis Table 1.1).

Chosen before looking: the mean equivalent pore diameter is Harley's mean pore size (96, 110, 121,
151 um), lognormal, with coefficients of variation 0.1, 0.2 and 0.3 of the diameter (the thesis'
Table 1.1 gives no spread of pore size). The relative
density is Harley's mean at each size, the strut thickness from each foam's own periodic strut
volume; Es 5.28 MPa (Harley's AFM value), nu 0.3, round uniform Timoshenko struts; foams of
10 x 10 x 10 Kelvin-sized cells (about 2,000 seeds), 5 seeds each; CV 0 is the Kelvin lattice
itself (one period). Per foam, periodic homogenisation: the three Young's moduli, Poisson's
ratios and shear moduli (means over the axes) and the bulk modulus, with the achieved pore-size
moments and the coefficient of variation of the cell volumes (the measure of Materials 2022,
15:6818, which found E falling 25-30 % and nu 10-25 % as that CV goes from 0.5 to 2.1).

Rows go to ``OUT/harley_laguerre.csv`` as each foam is done (atomically; a rerun skips what is
there), ``OUT/harley_laguerre_summary.csv`` holds mean and SD per size and CV, and
``OUT/harley_laguerre.png`` the plot. The last line printed is a JSON object of the figures.

    python benchmarks/harley_laguerre.py --out results/harley_laguerre   # about 5 minutes
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import argparse
import json
import time

from _report import ResumableRows, mean_sd

CVS = (0.0, 0.1, 0.2, 0.3)
ES, NU, CELLS = 5.28, 0.3, 10
COLUMNS = ("E_mean_Pa", "nu_mean", "G_mean_Pa", "K_Pa", "pore_diameter_cv", "pore_volume_cv")


def foam(pore_size_um: float, cv: float, seed: int):
    """The lattice (a Laguerre foam, or the Kelvin period for ``cv = 0``) and its pore-size figures."""
    import numpy as np

    from pcslab.geometry.laguerre import laguerre_foam
    from pcslab.geometry.lattice import kelvin_lattice
    from pcslab.geometry.voronoi import foam_lattice

    if cv == 0.0:
        return kelvin_lattice(pore_size_um, 1), {"pore_diameter_cv": 0.0, "pore_volume_cv": 0.0}
    lag = laguerre_foam(pore_size_um, cv * pore_size_um, "lognormal", CELLS, seed)
    d = lag.pore_diameters_um
    figures = {
        "pore_diameter_cv": float(d.std(ddof=1) / d.mean()),
        "pore_volume_cv": float((d**3).std(ddof=1) / (d**3).mean()),
        "seeds": len(lag.foam.seeds),
    }
    lattice = foam_lattice(lag.foam, "laguerre", lag.mean_um, {"seeds": len(lag.foam.seeds), **lag.facts()}, seed)
    return lattice, figures | {"pore_diameter_mean_um": float(np.mean(d))}


def case(pore_size_um: int, cv: float, seed: int) -> dict:
    import numpy as np

    import pcslab as pl
    from pcslab.geometry.density import thickness_for_relative_density
    from pcslab.reference import HARLEY_2007A
    from pcslab.studies.periodic import PeriodicCell

    t0 = time.perf_counter()
    rho = HARLEY_2007A[pore_size_um]["relative_density"][0]
    lattice, figures = foam(float(pore_size_um), cv, seed)
    t = thickness_for_relative_density(lattice, rho, "periodic")
    c = PeriodicCell(
        pl.Model(pl.mesh_lattice(lattice, 1), pl.CircularSection(t), pl.LinearElastic(ES, NU))
    ).elastic_constants()
    return {
        "pore_size_um": pore_size_um,
        "cv": cv,
        "seed": seed,
        "relative_density": rho,
        "strut_thickness_um": t,
        **figures,
        "E_mean_Pa": float(np.mean([c[f"E_{a}_Pa"] for a in "xyz"])),
        "nu_mean": float(np.mean([c[k] for k in c if k.startswith("nu_")])),
        "G_mean_Pa": float(np.mean([c[f"G_{k}_Pa"] for k in ("yz", "xz", "xy")])),
        "K_Pa": c["K_Pa"],
        "measured_E_star_Pa": HARLEY_2007A[pore_size_um]["E_star_Pa"][0],
        "elapsed_s": time.perf_counter() - t0,
    }


def plot(summary, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for size, rows in summary.groupby("pore_size_um"):
        base = rows[rows.cv == 0.0].iloc[0]
        axes[0].errorbar(
            rows.cv,
            rows.E_mean_Pa_mean,
            yerr=rows.E_mean_Pa_sd,
            marker="o",
            capsize=3,
            label=f"{size} um (measured {base.measured_E_star_Pa_mean:.0f} Pa)",
        )
        axes[1].errorbar(
            rows.cv,
            rows.nu_mean_mean / base.nu_mean_mean,
            yerr=rows.nu_mean_sd / base.nu_mean_mean,
            marker="s",
            capsize=3,
            label=f"{size} um: nu",
        )
        axes[1].errorbar(
            rows.cv,
            rows.K_Pa_mean / base.K_Pa_mean,
            yerr=rows.K_Pa_sd / base.K_Pa_mean,
            marker="^",
            ls="--",
            capsize=3,
            label=f"{size} um: K",
        )
    axes[0].set_ylabel("E (mean over axes), Pa")
    axes[1].set_ylabel("over the Kelvin lattice's")
    for ax in axes:
        ax.set_xlabel("coefficient of variation of the pore diameter (0: Kelvin)")
        ax.legend(fontsize=7)
    fig.suptitle("Laguerre foams at Harley et al.'s pore sizes and densities: mean +- SD over seeds")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> dict:
    from pcslab.io.tables import write_table
    from pcslab.reference import HARLEY_2007A

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pore-sizes-um", type=int, nargs="+", default=sorted(HARLEY_2007A))
    parser.add_argument("--cvs", type=float, nargs="+", default=list(CVS))
    parser.add_argument("--seeds", type=int, default=5, help="foams per size and CV (CV 0 needs one)")
    parser.add_argument("--out", type=Path, default=Path("results/harley_laguerre"))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = ResumableRows(args.out / "harley_laguerre.csv", ("pore_size_um", "cv", "seed"))
    for size in args.pore_sizes_um:
        for cv in args.cvs:
            for seed in range(1 if cv == 0.0 else args.seeds):
                if (size, cv, seed) in rows:
                    continue
                row = case(size, cv, seed)
                rows.add(row)
                print(
                    f"{size} um, CV {cv:g}, seed {seed}: E {row['E_mean_Pa']:.4g} Pa, nu {row['nu_mean']:.3f}, "
                    f"G {row['G_mean_Pa']:.4g} Pa, K {row['K_Pa']:.4g} Pa, achieved CV "
                    f"{row['pore_diameter_cv']:.3f} (volumes {row['pore_volume_cv']:.3f}) "
                    f"({row['elapsed_s']:.1f} s)",
                    flush=True,
                )
    done = rows.table
    summary = mean_sd(done, ["pore_size_um", "cv"], [*COLUMNS, "measured_E_star_Pa"])
    write_table(summary, args.out / "harley_laguerre_summary.csv", parquet=False)
    if (summary.cv == 0.0).any():
        plot(summary, args.out / "harley_laguerre.png")
    print(
        summary[
            [
                "pore_size_um",
                "cv",
                "E_mean_Pa_mean",
                "E_mean_Pa_sd",
                "nu_mean_mean",
                "K_Pa_mean",
                "pore_volume_cv_mean",
                "measured_E_star_Pa_mean",
            ]
        ].to_string(index=False, float_format=lambda v: f"{v:.4g}")
    )
    figures = {
        "foams": len(done),
        "elapsed_s": float(done.elapsed_s.sum()),
        **{f"E_mean_Pa_{int(r.pore_size_um)}um_cv{r.cv:g}": float(r.E_mean_Pa_mean) for r in summary.itertuples()},
        **{f"nu_mean_{int(r.pore_size_um)}um_cv{r.cv:g}": float(r.nu_mean_mean) for r in summary.itertuples()},
    }
    print(json.dumps(figures))
    return figures


if __name__ == "__main__":
    main()
