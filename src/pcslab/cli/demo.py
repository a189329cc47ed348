"""``pcslab demo``: the main job on built-in defaults (the thesis' nominal scaffold, Table 2.6)."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "Run the main job on built-in defaults: the nominal scaffold of the thesis (Table 2.6)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="results/demo", help="output directory [default: results/demo]")


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from pcslab.cli.lattice import export
    from pcslab.scaffold import ScaffoldConfig

    out = Path(args.out)
    cfg = ScaffoldConfig(divisions=1, fine_zone="box", fine_divisions=10)
    summary = export(cfg, out)
    table = Table(title="Nominal scaffold (thesis Table 2.6)")
    table.add_column("quantity"), table.add_column("value", justify="right")
    for key in ("cell", "pore_size_um", "strut_thickness_um", "cells", "vertices", "struts", "nodes", "elements",
                "strut_length_um", "relative_density", "relative_density_eq13", "porosity_percent",
                "porosity_percent_eq13"):
        v = summary[key]
        table.add_row(key, f"{v:.6g}" if isinstance(v, float) else str(v))
    console = Console()
    console.print(table)
    console.print(f"results in {out.resolve()}/ (summary.json, lattice.vtu, lattice.png)")
    return 0
