"""``pcslab lattice``: build a scaffold lattice and its beam mesh; write summary, VTU and picture."""

from __future__ import annotations

import argparse
from pathlib import Path

from pcslab.io.config import add_config_arguments, config_from_args
from pcslab.scaffold import ScaffoldConfig

HELP = (
    "Build a scaffold lattice and mesh; write summary.json, lattice.vtu and lattice.png (and pore_sizes.png, "
    "the pore-size histogram, for a Laguerre foam)."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", nargs="?", help="TOML config (flags override its keys)")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG picture")
    add_config_arguments(parser, ScaffoldConfig, "scaffold")


def lattice_summary(cfg: ScaffoldConfig, mesh) -> dict:
    from pcslab.geometry.density import density_summary
    from pcslab.thickness import strut_thickness, thickness_summary

    lat = mesh.lattice
    out = {
        **lat.summary(),
        **mesh.summary(),
        **density_summary(lat, strut_thickness(cfg, lat)),
        **thickness_summary(cfg, lat),
    }
    out["config"] = cfg.model_dump()
    return out


def export(cfg: ScaffoldConfig, out: Path, plot: bool = True) -> dict:
    from pcslab.io.files import write_json
    from pcslab.io.plots import plot_lattice, plot_pore_sizes
    from pcslab.io.vtu import write_vtu
    from pcslab.model.model import check_graded_divisions
    from pcslab.scaffold import build_mesh

    mesh = build_mesh(cfg)
    check_graded_divisions(mesh, cfg.node_area_ratio)  # as a model of it would
    summary = lattice_summary(cfg, mesh)
    files = [write_json(out / "summary.json", summary), write_vtu(out / "lattice.vtu", mesh)]
    if plot:
        c = summary["cells"]
        files.append(
            plot_lattice(
                out / "lattice.png",
                mesh,
                title=f"{cfg.cell} lattice, Ps = {summary['pore_size_um']:.4g} um, {c[0]}x{c[1]}x{c[2]} cells",
            )
        )
        if "pore_diameter_histogram" in summary:
            files.append(
                plot_pore_sizes(
                    out / "pore_sizes.png",
                    summary,
                    title=f"{cfg.cell} foam of {summary['seeds']} cells: equivalent pore diameters",
                )
            )
    return {**summary, "files": files}


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pcslab.cli.written import results_line

    cfg = config_from_args(ScaffoldConfig, args, section="scaffold")
    out = Path(args.out)
    summary = export(cfg, out, plot=not args.no_plot)
    console = Console()
    console.print(
        f"[bold]{summary['cell']}[/] lattice: {summary['vertices']} vertices, {summary['struts']} struts, "
        f"{summary['nodes']} nodes, {summary['elements']} elements; "
        f"porosity {summary['porosity_percent']:.3f} % (Eq. 1.3: {summary['porosity_percent_eq13']:.3f} %)"
    )
    if "pore_diameter_mean_um" in summary:
        console.print(
            f"pore diameters: mean {summary['pore_diameter_mean_um']:.4g} um, SD "
            f"{summary['pore_diameter_sd_um']:.3g} um, skewness {summary['pore_diameter_skewness']:.2f} "
            f"(target {summary['pore_size_distribution']}: {summary['pore_size_mean_um']:.4g} um, "
            f"{summary['pore_size_sd_um']:.3g} um, {summary['pore_size_skewness']:.2f})"
        )
    console.print(results_line(out, summary["files"]))
    return 0
