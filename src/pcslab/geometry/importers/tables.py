"""Strut graphs as two CSV tables: nodes and struts.

The nodes table has the columns ``id, x_um, y_um, z_um`` (``id``: any distinct integers); the
struts table ``node_a, node_b`` (node ids) and optionally ``diameter_um``. Other columns are
ignored, so that a table written here (``struts.csv`` has ``length_um`` too) reads back. The
struts table of ``DIR/NAME.csv`` is ``DIR/NAME'.csv`` with the last ``nodes`` of NAME replaced
by ``struts`` (``nodes.csv`` -> ``struts.csv``, ``foam_nodes.csv`` -> ``foam_struts.csv``).
Errors name the file and its line (the header is line 1).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from pcslab.errors import InputError

NODE_COLUMNS = ("id", "x_um", "y_um", "z_um")
STRUT_COLUMNS = ("node_a", "node_b")
DIAMETER_COLUMN = "diameter_um"
NODES_NAME, STRUTS_NAME = "nodes.csv", "struts.csv"


def struts_path_for(nodes_path: str | Path) -> Path:
    """The struts table beside the nodes table ``nodes_path`` (see the module's docstring)."""
    p = Path(nodes_path)
    stem = p.name
    at = stem.rfind("nodes")
    if at < 0:
        raise InputError(
            f"nodes table {str(p)!r}: its name has no 'nodes' to find the struts table by "
            f"(name them NAME_nodes.csv and NAME_struts.csv, or give their directory)"
        )
    return p.with_name(stem[:at] + "struts" + stem[at + len("nodes") :])


def _lines(rows: np.ndarray) -> str:
    lines = (np.asarray(rows) + 2).tolist()
    return f"line{'s' if len(lines) > 1 else ''} {', '.join(map(str, lines[:10]))}{' ...' if len(lines) > 10 else ''}"


def _read_table(path: Path, what: str, columns: tuple, optional: tuple = ()) -> dict:
    """The named columns of the CSV ``path`` as float arrays, every value finite."""
    import pandas as pd

    from pcslab.io.config import read_user_file

    name = f"{what} {str(path)!r}"
    try:
        text = read_user_file(path, what).decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"{name} is not a text (UTF-8) CSV file") from None
    if not text.strip():
        raise InputError(f"{name} is empty: it needs a header line {','.join(columns)}")
    try:
        frame = pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False, skipinitialspace=True)
    except (pd.errors.ParserError, ValueError) as e:
        raise InputError(f"{name} is not a valid CSV table: {str(e).strip()}") from None
    header = [str(h).strip() for h in frame.columns]
    frame.columns = header
    twice = sorted({h for h in header if header.count(h) > 1})
    if twice:
        raise InputError(f"{name}: the header names {', '.join(twice)} more than once")
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError(
            f"{name} lacks the column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
            f"(it needs {', '.join(columns)}; its header is {','.join(header)})"
        )
    if frame.empty:
        raise InputError(f"{name} has no rows")
    out = {}
    for column in [*columns, *(c for c in optional if c in header)]:
        raw = frame[column].str.strip()
        values = pd.to_numeric(raw, errors="coerce").to_numpy(float)
        bad = np.flatnonzero(~np.isfinite(values))
        if len(bad):
            raise InputError(f"{name}: {_lines(bad)}, column {column}: {raw.iloc[bad[0]]!r} is not a finite number")
        out[column] = values
    return out


#: node ids beyond this are not whole numbers a float holds exactly (2^53)
LARGEST_ID = 2**53


def _ids(values: np.ndarray, name: str, column: str) -> np.ndarray:
    bad = np.flatnonzero(values != np.round(values))
    if len(bad):
        raise InputError(f"{name}: {_lines(bad)}, column {column}: {values[bad[0]].item()!r} is not a whole number")
    huge = np.flatnonzero(np.abs(values) > LARGEST_ID)
    if len(huge):
        raise InputError(
            f"{name}: {_lines(huge)}, column {column}: {values[huge[0]].item()!r} is beyond the ids pcslab reads "
            f"exactly (+-2^53); number the nodes from 0"
        )
    return values.astype(np.int64)


def read_tables(nodes_path: str | Path, struts_path: str | Path | None = None):
    """``(vertices (n, 3) um, struts (m, 2) row indices, diameters (m,) um or None, ids (n,))``
    from the two tables; a node id given twice, a strut naming an unknown node or joining a node
    to itself, or a diameter that is not positive, is refused with its line."""
    nodes_path = Path(nodes_path)
    struts_path = struts_path_for(nodes_path) if struts_path is None else Path(struts_path)
    nodes = _read_table(nodes_path, "nodes table", NODE_COLUMNS)
    struts = _read_table(struts_path, "struts table", STRUT_COLUMNS, (DIAMETER_COLUMN,))
    n_name, s_name = f"nodes table {str(nodes_path)!r}", f"struts table {str(struts_path)!r}"
    ids = _ids(nodes["id"], n_name, "id")
    order = np.argsort(ids, kind="stable")
    sorted_ids = ids[order]
    twice = np.flatnonzero(sorted_ids[1:] == sorted_ids[:-1])
    if len(twice):
        rows = np.sort(order[[twice[0], twice[0] + 1]])
        raise InputError(f"{n_name}: {_lines(rows)}: node id {sorted_ids[twice[0]]} is given twice")
    ends = np.column_stack([_ids(struts[c], s_name, c) for c in STRUT_COLUMNS])
    at = np.clip(np.searchsorted(sorted_ids, ends), 0, len(ids) - 1)
    unknown = sorted_ids[at] != ends
    if unknown.any():
        row, col = np.argwhere(unknown)[0]
        raise InputError(
            f"{s_name}: {_lines(np.flatnonzero(unknown.any(axis=1)))}: node {ends[row, col]} "
            f"({STRUT_COLUMNS[col]}) is not in the nodes table"
        )
    loop = np.flatnonzero(ends[:, 0] == ends[:, 1])
    if len(loop):
        raise InputError(f"{s_name}: {_lines(loop)}: a strut joins node {ends[loop[0], 0]} to itself")
    d = struts.get(DIAMETER_COLUMN)
    if d is not None and np.any(d <= 0):
        bad = np.flatnonzero(d <= 0)
        raise InputError(f"{s_name}: {_lines(bad)}: {DIAMETER_COLUMN} {d[bad[0]].item()!r} must be positive")
    vertices = np.column_stack([nodes[c] for c in NODE_COLUMNS[1:]])
    return vertices, order[at], d, ids


def write_tables(lattice, out: str | Path, prefix: str = "") -> tuple[Path, Path]:
    """``PREFIXnodes.csv`` and ``PREFIXstruts.csv`` of ``lattice`` in ``out`` (ids 0..n-1; struts
    with ``length_um`` and, where the lattice has them, ``diameter_um``), written atomically with
    every digit a float needs to read back exactly."""
    import pandas as pd

    from pcslab.io.files import atomic_write_bytes

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    v, s = lattice.vertices, lattice.struts
    nodes = pd.DataFrame({"id": np.arange(len(v)), "x_um": v[:, 0], "y_um": v[:, 1], "z_um": v[:, 2]})
    struts = pd.DataFrame({"node_a": s[:, 0], "node_b": s[:, 1]})
    if lattice.strut_diameters_um is not None:
        struts[DIAMETER_COLUMN] = lattice.strut_diameters_um
    struts["length_um"] = lattice.strut_lengths_um
    paths = out / f"{prefix}{NODES_NAME}", out / f"{prefix}{STRUTS_NAME}"
    for frame, path in zip((nodes, struts), paths):
        atomic_write_bytes(path, frame.to_csv(index=False, float_format="%.17g").encode())
    return paths
