"""``pcslab report DIR``: rebuild a results folder's report.html from the files in it."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "Rebuild DIR/report.html (one self-contained page: summary, figures, tables) from a results folder."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dir", help="a results folder written by a pcslab command (its --out)")


def run(args: argparse.Namespace) -> int:
    from pcslab.errors import InputError
    from pcslab.io.outdir import OWNER_NAME
    from pcslab.io.report import SUMMARY_NAMES, write_report

    if not args.dir.strip():
        raise InputError("the directory is empty; give the --out folder of a pcslab run")
    folder = Path(args.dir)
    if not folder.is_dir():
        raise InputError(f"{str(folder)!r} is not a directory; give the --out folder of a pcslab run")
    if not (folder / OWNER_NAME).is_file() and not any((folder / n).is_file() for n in SUMMARY_NAMES):
        raise InputError(f"{str(folder)!r} holds no pcslab results (no {OWNER_NAME} or {SUMMARY_NAMES[0]})")
    print(f"report: {write_report(folder)}")
    return 0
