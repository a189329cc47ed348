"""Strut graphs as VTK files of line and polyline cells (meshio).

Points become vertices; each line cell, and each segment of a polyline cell, a strut. A point
that lies only inside polylines (never a cell's end, never in a line cell) and joins two segments
is collapsed: its run of segments becomes one straight strut between the vertices at its ends, so
that a strut is a beam between two nodes, as in every other lattice (the summary reports how many
points were collapsed). So are the strut-interior nodes of a pcslab mesh VTU (point data
``is_vertex`` 0). Per-strut diameters are read from the cell data ``diameter_um`` where present
(a collapsed run: the length-weighted mean of its segments).

meshio reads line cells of every VTK format it knows, but skips polylines (VTK type 4). For
``.vtu`` the cells are taken from the file's own connectivity, offsets and types arrays, decoded
by meshio's VTU reader, so polylines are read too; a legacy ``.vtk`` file with polylines is
refused (its struts would be lost), as is one with no line cell.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np

from pcslab.errors import InputError

VTK_LINE, VTK_POLY_LINE = 3, 4
DIAMETER = "diameter_um"


def _quiet_read(path: Path, reader):
    """``reader(path)`` with meshio's warnings (printed to stderr) caught; and their text."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            result = reader(path)
        # meshio raises ReadError, KeyError, ValueError, ... on a broken file, and for some headers
        # prints its reason and exits (SystemExit)
        except (Exception, SystemExit) as e:  # noqa: BLE001
            parts = ("" if isinstance(e, SystemExit) else str(e), out.getvalue(), err.getvalue())
            said = " ".join(" ".join(parts).split())
            reason = said or "no reason given (is it a VTK file?)"
            kind = "" if isinstance(e, SystemExit) else f"{type(e).__name__}: "
            raise InputError(f"VTK file {str(path)!r} cannot be read: {kind}{reason}") from None
    return result, err.getvalue()


def _vtu_cells(path: Path):
    """``(points, connectivity, offsets, types, cell_data, point_data)`` of a VTU file: the raw
    cell arrays of every piece, decoded by meshio's reader."""
    from xml.etree import ElementTree as ET

    from meshio.vtu import _vtu

    reader, _ = _quiet_read(path, _vtu.VtuReader)
    try:
        root = ET.parse(str(path)).getroot()
    except ET.ParseError:  # raw binary appended data: meshio's own parser
        root = _vtu._parse_raw_binary(str(path))
    conn, offs, types, cdata = [], [], [], {}
    shift, base = 0, 0
    for piece in root.iter("Piece"):
        cells, data = piece.find("Cells"), piece.find("CellData")
        if cells is None:
            raise InputError(f"VTK file {str(path)!r} has a piece with no cells")
        arrays = {a.attrib.get("Name"): reader.read_data(a) for a in cells}
        c, o = arrays["connectivity"].astype(np.int64).ravel(), arrays["offsets"].astype(np.int64).ravel()
        conn.append(c + shift)
        offs.append(o + base)
        types.append(arrays["types"].astype(np.int64).ravel())
        for a in data if data is not None else []:
            cdata.setdefault(a.attrib.get("Name"), []).append(np.asarray(reader.read_data(a)))
        shift += int(piece.attrib["NumberOfPoints"])
        base += len(c)
    cell_data = {k: np.concatenate(v) for k, v in cdata.items() if len(v) == len(types)}  # in every piece
    return (
        reader.points,
        np.concatenate(conn),
        np.concatenate(offs),
        np.concatenate(types),
        cell_data,
        reader.point_data or {},
    )


def _segments(conn, offs, types, cell_values: np.ndarray | None, path: Path):
    """Struts ``(m, 2)`` point indices, each one's cell value, and which points are a cell's
    end (or in a line cell), from the line and polyline cells."""
    starts = np.concatenate([[0], offs[:-1]])
    sizes = offs - starts
    line = (types == VTK_LINE) & (sizes == 2)
    poly = (types == VTK_POLY_LINE) & (sizes >= 2)
    if not (line.any() or poly.any()):
        found = sorted(set(types.tolist()))
        raise InputError(f"VTK file {str(path)!r} has no line or polyline cells (VTK cell types {found})")
    cells = np.flatnonzero(line | poly)
    n_seg = sizes[cells] - 1
    cell_of = np.repeat(cells, n_seg)
    local = np.arange(n_seg.sum()) - np.repeat(np.cumsum(n_seg) - n_seg, n_seg)
    first = starts[cell_of] + local
    seg = np.column_stack([conn[first], conn[first + 1]])
    loop = np.flatnonzero(line[cell_of] & (seg[:, 0] == seg[:, 1]))
    if len(loop):
        raise InputError(
            f"VTK file {str(path)!r}: line cell {int(cell_of[loop[0]])} joins point {int(seg[loop[0], 0])} to itself"
        )
    end = np.zeros(int(conn.max()) + 1 if len(conn) else 0, bool)
    end[conn[starts[cells]]] = True
    end[conn[offs[cells] - 1]] = True
    end[seg[line[cell_of]].ravel()] = True
    values = None if cell_values is None else np.asarray(cell_values, float).reshape(len(types), -1)[cell_of, 0]
    return seg, values, end, int(poly.sum())


def read_polylines(path: str | Path, keep_polyline_points: bool = False):
    """``(vertices, struts, diameters or None, facts)`` of the line and polyline cells of a VTK
    file (``.vtu`` through its raw cell arrays; other formats as meshio reads them); points inside
    polylines kept as vertices with ``keep_polyline_points``, else collapsed (module docstring)."""
    from pcslab.geometry.importers.graph import collapse_chains

    p = Path(path)
    if not p.is_file():
        raise InputError(
            f"VTK file {str(p)!r} does not exist" if not p.exists() else f"VTK file {str(p)!r} is not a file"
        )
    if p.suffix.lower() == ".vtu":
        points, conn, offs, types, cell_data, point_data = _vtu_cells(p)
    else:
        import meshio

        mesh, warnings = _quiet_read(p, meshio.read)
        if f"type {VTK_POLY_LINE})" in warnings:
            raise InputError(
                f"VTK file {str(p)!r} holds polylines, which meshio does not read from this format: "
                "convert it to .vtu (ParaView: Save Data) or to line cells"
            )
        lines = [b.data for b in mesh.cells if b.type == "line"]
        if not lines:
            raise InputError(f"VTK file {str(p)!r} has no line cells (found {[b.type for b in mesh.cells]})")
        blocks = [i for i, b in enumerate(mesh.cells) if b.type == "line"]
        conn = np.concatenate(lines).astype(np.int64).ravel()
        offs = 2 * np.arange(1, len(conn) // 2 + 1)
        types = np.full(len(offs), VTK_LINE)
        cell_data = {
            k: np.concatenate([np.asarray(v[i]).reshape(len(mesh.cells[i].data), -1) for i in blocks])
            for k, v in mesh.cell_data.items()
        }
        points, point_data = mesh.points, mesh.point_data or {}
    points = np.asarray(points, float)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise InputError(f"VTK file {str(p)!r}: points of shape {points.shape}, not (n, 3)")
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    if not np.all(np.isfinite(points)):
        raise InputError(f"VTK file {str(p)!r}: point {int(np.argwhere(~np.isfinite(points))[0, 0])} is not finite")
    d_cells = cell_data.get(DIAMETER)
    seg, d, end, n_poly = _segments(conn, offs, types, d_cells, p)
    if seg.max() >= len(points):
        raise InputError(f"VTK file {str(p)!r}: a cell names point {int(seg.max())} of {len(points)}")
    if d is not None and not np.all(np.isfinite(d) & (d > 0)):
        raise InputError(f"VTK file {str(p)!r}: cell data {DIAMETER} must be positive and finite")
    zero = seg[:, 0] == seg[:, 1]  # a polyline repeating a point
    seg, d = seg[~zero], (None if d is None else d[~zero])
    collapsible = np.zeros(len(points), bool)
    if not keep_polyline_points:
        end = np.pad(end, (0, len(points) - len(end)))
        collapsible = ~end
    if "is_vertex" in point_data:  # a pcslab mesh: strut-interior nodes
        collapsible |= np.asarray(point_data["is_vertex"]).ravel() == 0
    vertices, struts, d, counts = collapse_chains(points, seg, collapsible, d)
    facts = {"line_cells": int((types == VTK_LINE).sum()), "polyline_cells": n_poly, **counts}
    return vertices, struts, d, {**facts, "segments_dropped_repeated_point": int(zero.sum())}


def write_polylines(lattice, path: str | Path) -> Path:
    """``lattice`` as a VTU of line cells (one per strut), with cell data ``strut_length_um`` and
    ``diameter_um`` (where the lattice has them) and point data ``degree``; written atomically."""
    import meshio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    cdata = {"strut_length_um": [np.asarray(lattice.strut_lengths_um, float)]}
    if lattice.strut_diameters_um is not None:
        cdata[DIAMETER] = [np.asarray(lattice.strut_diameters_um, float)]
    degree = np.bincount(lattice.struts.ravel(), minlength=lattice.n_vertices)
    mesh = meshio.Mesh(
        points=np.asarray(lattice.vertices, float),
        cells=[("line", np.asarray(lattice.struts))],
        point_data={"degree": degree.astype(np.int32)},
        cell_data=cdata,
    )
    tmp = path.with_name(f".{path.stem}.tmp.vtu")
    mesh.write(tmp, file_format="vtu")
    tmp.replace(path)
    return path
