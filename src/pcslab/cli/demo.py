"""``pcslab demo``: the main job on built-in defaults: the thesis' nominal cell-matrix case."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "Run the main job on built-in defaults: the nominal cell-matrix simulation (thesis Table 2.6)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="results/demo", help="output directory [default: results/demo]")


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pcslab.cli.cells import print_summary, simulate
    from pcslab.studies.cells import CellsConfig

    out = Path(args.out)
    console = Console()
    cfg = CellsConfig()  # Table 2.6: Es 5 MPa, F_c 25 nN, C_n 1000, t 3 um, r 400 um, Ps 150 um, 7 cells
    console.print(
        "pcslab demo: the nominal cell-matrix case of the thesis (Table 2.6): Kelvin cells Ps = 150 um, "
        "t = 3 um, 7 x 7 x 7 cells, Es = 5 MPa; 1000 cells of 25 nN in a sphere of r = 400 um; "
        "faces normal to z fixed"
    )
    summary = simulate(cfg, out, console=console)
    print_summary(summary, out.resolve(), console, title="Nominal cell-matrix simulation (thesis Table 2.6)")
    return 0
