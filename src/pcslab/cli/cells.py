"""``pcslab cells``: contractile cells in a scaffold; k_ce per cell and the scaffold's contraction."""

from __future__ import annotations

import argparse
from pathlib import Path

from pcslab.errors import EXIT_INVALID, NotConvergedError
from pcslab.io.config import add_config_arguments, config_from_args

HELP = "Cell-matrix simulation: cells as pairs of contractile forces; k_ce per cell and %AC."

#: rows of the printed summary table
SUMMARY_ROWS = (
    (
        "cells (shortened / lengthened)",
        lambda s: (
            f"{s['n_cells']} ({s['n_shortened']} / {s['n_lengthened']})"
            + (f", {s['n_pinned']} pinned" if s.get("n_pinned") else "")
        ),
    ),
    ("k_ce median (N/m)", lambda s: f"{s['k_ce_median_N_per_m']:.4g}"),
    ("k_ce geometric mean of |k| (N/m)", lambda s: f"{s['k_ce_geomean_N_per_m']:.4g}"),
    ("k_ce mean, signed (N/m)", lambda s: f"{s['k_ce_mean_N_per_m']:.4g}"),
    ("k_ce mean of |k|, thesis' A.4.2 (N/m)", lambda s: f"{s['k_ce_abs_mean_N_per_m']:.4g}"),
    ("k_ce interquartile range (N/m)", lambda s: f"{s['k_ce_q25_N_per_m']:.4g} .. {s['k_ce_q75_N_per_m']:.4g}"),
    ("area contraction %AC", lambda s: f"{s['percent_area_contraction']:.5f} %"),
    ("volume contraction", lambda s: f"{s['percent_volume_contraction']:.5f} %"),
    ("max displacement (um)", lambda s: f"{s['max_displacement_um']:.4g}"),
    ("porosity, exact / Eq. 1.3", lambda s: f"{s['porosity_percent']:.3f} % / {s['porosity_percent_eq13']:.3f} %"),
    ("physically valid", lambda s: "yes" if s["valid"] else "[bold red]NO[/] (see below)"),
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from pcslab.studies.cells import CellsConfig

    parser.add_argument("config", nargs="?", help="TOML config (flags override its keys)")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG picture")
    add_config_arguments(parser, CellsConfig, "cells")


def simulate(cfg, out: Path, plot: bool = True, console=None) -> dict:
    """Build, solve and write one simulation, showing progress on ``console`` (rich)."""
    from pcslab.io.progress import progress as shown
    from pcslab.studies.cells import CellStudy
    from pcslab.studies.cells.output import write_cell_outputs

    with shown("cells", total=3, unit="stages", transient=True) as update:
        update(0, note="building the scaffold and factorising")
        study = CellStudy(cfg)
        update(1, note=f"placing {cfg.cell_count} cells and solving")
        result = study.run([cfg.seed])[0]
        update(2, note="writing results")
        summary = write_cell_outputs(out, study, result, cfg.model_dump(), plot=plot)
        update(3)
    return summary


def print_summary(summary: dict, out: Path, console, title: str = "Cell-matrix simulation") -> None:
    from rich.table import Table

    from pcslab.cli.written import results_line

    table = Table(title=title)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for label, fmt in SUMMARY_ROWS:
        table.add_row(label, fmt(summary))
    console.print(table)
    console.print(results_line(out, summary["files"]))


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pcslab.cli.written import print_strut_contact_warning
    from pcslab.studies.cells import CellsConfig

    cfg = config_from_args(CellsConfig, args, section="cells")
    out = Path(args.out)
    console = Console()
    try:
        summary = simulate(cfg, out, plot=not args.no_plot, console=console)
    except NotConvergedError as e:  # said, with what to change, in the summary too
        from pcslab.io.files import write_json

        summary = {"success": False, "message": str(e), "config": cfg.model_dump(mode="json")}
        path = write_json(out / "summary.json", summary)
        console.print(f"[bold red]STOPPED[/]: {e}; the summary is in {path}")
        return EXIT_INVALID
    print_summary(summary, out, console)
    if "buckled_struts" in summary:
        console.print(f"buckled struts: {summary['buckled_struts']}")
    print_strut_contact_warning(console, summary)
    if not summary["valid"]:
        hint = (
            "use --formulation corotational, fewer or weaker cells, or stiffer struts"
            if summary["formulation"] == "linear"
            else "use fewer or weaker cells, or stiffer struts"
        )
        console.print(f"[bold red]INVALID RESULT[/]: {summary['invalid_reason']}; {hint}")
        return EXIT_INVALID
    return 0
