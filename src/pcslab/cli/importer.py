"""``pcslab import``: a strut graph from a CSV pair, a VTK file or a 3-D binary image, as a lattice."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = (
    "Import a strut graph (nodes and struts CSV, VTU/VTK lines and polylines, or a 3-D binary TIFF/.npy image, "
    "skeletonised); write nodes.csv, struts.csv, lattice.vtu and summary.json for --lattice-file."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from pcslab.geometry.importers import FORMATS

    parser.add_argument(
        "file",
        metavar="FILE",
        help="a nodes CSV (its struts CSV found by name beside it) or their "
        "directory, a .vtu/.vtk, or a .tif/.tiff/.npy binary image (axes z, y, x)",
    )
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--format", choices=FORMATS, default=None, help="the file's format [default: from its suffix]")
    parser.add_argument("--voxel-size-um", type=float, default=None, help="image: edge of a voxel, um")
    parser.add_argument(
        "--keep-polyline-points",
        action="store_true",
        help="VTK: keep the points inside polylines "
        "as vertices (each segment a strut) instead of one straight strut per run",
    )


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pcslab.cli.written import results_line
    from pcslab.geometry.importers import read_lattice, write_lattice

    lat = read_lattice(args.file, args.format, args.voxel_size_um, keep_polyline_points=args.keep_polyline_points)
    out = Path(args.out)
    files = write_lattice(lat, out)
    dropped = {k: v for k, v in lat.facts.get("dropped", {}).items() if v}
    lengths = lat.strut_lengths_um
    console = Console()
    console.print(
        f"[bold]imported[/] {lat.facts.get('format')} lattice: {lat.n_vertices} vertices, {lat.n_struts} "
        f"struts, {lengths.min():.4g}-{lengths.max():.4g} um long (mean {lengths.mean():.4g})"
        + (
            ""
            if lat.strut_diameters_um is None
            else f", {lat.strut_diameters_um.min():.4g}-{lat.strut_diameters_um.max():.4g} um thick "
            f"(mean {lat.strut_diameters_um.mean():.4g})"
        )
    )
    console.print(
        "dropped or merged: "
        + (", ".join(f"{k.replace('_', ' ')} {v}" for k, v in dropped.items()) if dropped else "nothing")
    )
    console.print(results_line(out, files))
    console.print(f"use it with --lattice-file {out}")
    return 0
