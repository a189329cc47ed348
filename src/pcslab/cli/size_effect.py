"""``pcslab size-effect``: E* against cells per side for rough and frictionless plates."""

from __future__ import annotations

import argparse
from pathlib import Path

from pcslab.io.config import add_config_arguments, config_from_args

HELP = "Size effect: E* of compressed specimens against cells per side, converging to the periodic value."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", nargs="?", help="TOML config (flags override its keys)")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--sizes", type=int, nargs="+", default=list(range(2, 13)), help="cells per side [2..12]")
    parser.add_argument("--axis", default="y", choices=["x", "y", "z"], help="loading direction [y]")
    from pcslab.studies.size_effect import SizeEffectConfig

    add_config_arguments(parser, SizeEffectConfig, "scaffold")


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pcslab.cli.written import results_line
    from pcslab.io.files import write_json
    from pcslab.io.tables import table_paths, write_table
    from pcslab.scaffold import build_lattice
    from pcslab.studies.size_effect import SizeEffectConfig, plot_size_effect, size_effect
    from pcslab.thickness import thickness_summary

    cfg = config_from_args(SizeEffectConfig, args, section="scaffold")
    from pcslab.errors import InputError
    from pcslab.sizing import require_config_fits

    small = [n for n in args.sizes if n < 2]
    if small:
        raise InputError(
            f"--sizes {small[0]} is too small: a specimen of fewer than 2 cells per side leaves a "
            "rigid-body mode free under frictionless plates; give 2 or more"
        )
    twice = sorted({n for n in args.sizes if args.sizes.count(n) > 1})
    if twice:
        raise InputError(f"--sizes lists {twice[0]} more than once")
    biggest = max(args.sizes)
    require_config_fits(cfg, solve="linear", cells=biggest, what=f"the {biggest}-cell specimen", hint="smaller --sizes")
    out = Path(args.out)
    from pcslab.io.progress import progress as shown

    total = 2 * len(args.sizes)
    with shown("size effect", total=total, unit="specimens") as update:
        count = iter(range(1, total + 1))
        frame, periodic = size_effect(cfg, args.sizes, axis=args.axis, progress=lambda: update(next(count)))
    write_table(frame, out / "size_effect.csv")
    files = table_paths(out / "size_effect.csv")
    thickness = thickness_summary(cfg, build_lattice(cfg.model_copy(update={"cells": (1, 1, 1)})))
    title = f"{cfg.cell} Ps = {cfg.pore_size_um:.4g} um, t = {thickness['strut_thickness_um']:.4g} um"
    files.append(plot_size_effect(out / "size_effect.png", frame, periodic, title=title))
    summary = {
        "periodic_E_star_Pa": periodic,
        **thickness,
        "rows": frame.to_dict(orient="records"),
        "config": cfg.model_dump(),
    }
    files.append(write_json(out / "summary.json", summary))
    console = Console()
    console.print(frame.to_string(index=False))
    console.print(f"periodic E* = {periodic:.5g} Pa")
    console.print(results_line(out, files))
    return 0
