"""Imported strut graphs (issue 15, item 5): CSV tables, VTK polylines and 3-D binary images.

:func:`read_lattice` reads any of them into a :class:`~pcslab.geometry.lattice.Lattice` of cell
``"imported"``: no period, its box the vertices' bounds (an image's own box), its nominal pore
size that of the Kelvin cell of the same mean strut length (``2 sqrt(2) l``, the length Eq. 1.3
and the comparisons read), per-strut diameters where the file has them, and in its ``facts``
the source and what the import merged or dropped (:func:`~.graph.clean_graph`).

- ``csv``: a nodes table and a struts table (:mod:`.tables`);
- ``vtu``: line and polyline cells of a ``.vtu`` (or line cells of a legacy ``.vtk``) (:mod:`.polylines`);
- ``image``: a TIFF stack or ``.npy`` array with a voxel size, skeletonised (:mod:`.image`).

:func:`write_lattice` writes the tables, a VTU and a JSON summary into a directory, which
``lattice_file`` (``--lattice-file``) then reads in every scaffold config (:mod:`.config`).

Per-strut diameters are stored on the lattice (``strut_diameters_um``), written, reported (their
mean, SD and range in every summary), and their mean is the default ``strut_thickness_um``; the
beam model still gives every strut one section (the config's thickness).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pcslab.errors import InputError
from pcslab.geometry.importers.graph import IMPORTED, clean_graph
from pcslab.geometry.importers.image import IMAGE_SUFFIXES, image_lattice, read_image, voxelise
from pcslab.geometry.importers.polylines import read_polylines, write_polylines
from pcslab.geometry.importers.tables import NODES_NAME, STRUTS_NAME, read_tables, struts_path_for, write_tables

FORMATS = ("csv", "vtu", "image")
VTK_SUFFIXES = (".vtu", ".vtk")
SUMMARY_NAME, VTU_NAME = "summary.json", "lattice.vtu"

__all__ = [
    "FORMATS",
    "IMPORTED",
    "clean_graph",
    "format_of",
    "image_lattice",
    "import_summary",
    "read_image",
    "read_lattice",
    "voxelise",
    "write_lattice",
]


def format_of(path: str | Path) -> str:
    """``csv``, ``vtu`` or ``image``, from the file's suffix (a directory: ``csv``)."""
    p = Path(path)
    suffix = p.suffix.lower()
    if p.is_dir() or suffix == ".csv":
        return "csv"
    if suffix in VTK_SUFFIXES:
        return "vtu"
    if suffix in IMAGE_SUFFIXES:
        return "image"
    raise InputError(
        f"cannot tell the format of {str(p)!r} from its suffix {suffix!r}: give a nodes CSV (or the "
        f"directory of {NODES_NAME} and {STRUTS_NAME}), a .vtu/.vtk, or a .tif/.tiff/.npy image, or "
        f"name the format ({', '.join(FORMATS)})"
    )


def csv_paths(path: str | Path) -> tuple[Path, Path]:
    """The nodes and struts tables of ``path``: a directory's ``nodes.csv`` and ``struts.csv``, or a
    nodes table and the struts table its name gives (:func:`~.tables.struts_path_for`)."""
    p = Path(path)
    if p.is_dir():
        return p / NODES_NAME, p / STRUTS_NAME
    if not p.exists():
        raise InputError(f"nodes table {str(p)!r} does not exist")
    return p, struts_path_for(p)


def read_lattice(
    path: str | Path, format: str | None = None, voxel_size_um: float | None = None, keep_polyline_points: bool = False
):
    """The lattice of a strut-graph file (module docstring); ``format`` defaults to the suffix's.

    ``voxel_size_um`` (um per voxel edge) is needed by images and refused for the other formats;
    ``keep_polyline_points`` keeps the points inside VTK polylines as vertices (default: collapsed).
    """
    p = Path(path)
    fmt = format_of(p) if format is None else format
    if fmt not in FORMATS:
        raise InputError(f"unknown format {fmt!r}; choose one of {FORMATS}")
    if fmt == "image":
        if keep_polyline_points:
            raise InputError(f"keeping polyline points is for VTK files; {str(p)!r} is read as an image")
        if voxel_size_um is None:
            raise InputError(f"image {str(p)!r} needs the voxel size (--voxel-size-um, um per voxel edge)")
        return image_lattice(read_image(p), voxel_size_um, name=f"image {str(p)!r}", source=str(p))
    if voxel_size_um is not None:
        raise InputError(f"the voxel size ({voxel_size_um} um) is for images; {str(p)!r} is read as {fmt}")
    if keep_polyline_points and fmt != "vtu":
        raise InputError(f"keeping polyline points is for VTK files; {str(p)!r} is read as {fmt}")
    if fmt == "csv":
        nodes, struts = csv_paths(p)
        vertices, edges, diameters, _ = read_tables(nodes, struts)
        return clean_graph(
            vertices,
            edges,
            diameters,
            what=f"struts table {str(struts)!r}",
            facts={"format": "csv", "source": str(nodes), "struts_source": str(struts)},
        )
    vertices, edges, diameters, facts = read_polylines(p, keep_polyline_points)
    dropped = {k: facts.pop(k) for k in ("points_collapsed", "closed_loops_dropped", "segments_dropped_repeated_point")}
    return clean_graph(
        vertices,
        edges,
        diameters,
        what=f"VTK file {str(p)!r}",
        dropped=dropped,
        facts={"format": "vtu", "source": str(p), **facts},
    )


def _stats(values: np.ndarray) -> dict:
    v = np.asarray(values, float)
    return {
        "min": float(v.min()),
        "mean": float(v.mean()),
        "median": float(np.median(v)),
        "max": float(v.max()),
        "sd": float(v.std()),
    }


def import_summary(lat) -> dict:
    """Counts, strut length and thickness statistics and what was dropped, for ``summary.json``."""
    degree = np.bincount(lat.struts.ravel(), minlength=lat.n_vertices)
    out = {
        "cell": lat.cell,
        "vertices": lat.n_vertices,
        "struts": lat.n_struts,
        "vertex_degrees": {str(k): int(n) for k, n in enumerate(np.bincount(degree)) if n},
        "box_um": lat.box_um.tolist(),
        "size_um": lat.size_um.tolist(),
        "pore_size_um": lat.pore_size_um,
        "pore_size_definition": "Kelvin cell of the same mean strut length",
        "strut_length_um": _stats(lat.strut_lengths_um),
        "strut_diameter_um": None if lat.strut_diameters_um is None else _stats(lat.strut_diameters_um),
    }
    return {**out, **lat.facts}


def write_lattice(lat, out: str | Path) -> list[Path]:
    """``nodes.csv``, ``struts.csv``, ``lattice.vtu`` and ``summary.json`` of ``lat`` in ``out``."""
    from pcslab.io.files import write_json

    out = Path(out)
    files = [*write_tables(lat, out), write_polylines(lat, out / VTU_NAME)]
    files.append(write_json(out / SUMMARY_NAME, import_summary(lat)))
    return files


from pcslab.geometry.importers import config as _config  # noqa: F401  registers cell "imported"
