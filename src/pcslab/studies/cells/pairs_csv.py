"""Reading a CSV of cell attachment coordinates, refusing what would silently go wrong.

Columns ``ax_um ay_um az_um bx_um by_um bz_um`` (and an optional ``force_nN``; any others are
ignored, so a run's ``cells.csv`` reads back). Errors name the file's line (the header is line 1).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pandas as pd

from pcslab.errors import InputError

CSV_COLUMNS = ("ax_um", "ay_um", "az_um", "bx_um", "by_um", "bz_um")


def _lines(lines: np.ndarray) -> str:
    lines = np.asarray(lines).tolist()
    return f"line{'s' if len(lines) > 1 else ''} {', '.join(map(str, lines[:10]))}{' ...' if len(lines) > 10 else ''}"


def read_pairs_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray]:
    """``(xa (n, 3), xb (n, 3), force_nN (n,) or None, line (n,))`` from ``path``, every value
    finite; ``line``: each cell's line in the file, for messages."""
    from pcslab.io.config import read_user_file

    p = Path(path)
    name = f"pairs_csv {str(p)!r}"
    try:
        text = read_user_file(p, "pairs_csv").decode("utf-8-sig")  # a spreadsheet's byte-order mark is not data
    except UnicodeDecodeError:
        raise InputError(f"{name} is not a text (UTF-8) CSV file") from None
    try:  # each record with the file's line it starts on, for the messages (blank lines and quoted
        # fields over several lines counted)
        reader, numbered, start = csv.reader(io.StringIO(text, newline="")), [], 1
        for record in reader:
            if record:
                numbered.append((start, record))
            start = reader.line_num + 1
    except csv.Error as e:
        raise InputError(f"{name} is not a CSV table pcslab can read: {e}") from None
    rows = [r for _, r in numbered]
    if not rows:
        raise InputError(f"{name} is empty: it needs a header line {','.join(CSV_COLUMNS)} and one row per cell")
    header, body = [h.strip() for h in rows[0]], rows[1:]
    line = np.array([i for i, _ in numbered[1:]], dtype=int)  # each body row's line in the file
    twice = sorted({h for h in header if header.count(h) > 1})
    if twice:
        raise InputError(f"{name}: the header names {', '.join(twice)} more than once")
    missing = [c for c in CSV_COLUMNS if c not in header]
    if missing:
        raise InputError(f"{name} lacks the columns {missing}")
    if not body:
        raise InputError(f"{name} has no rows")
    widths = np.array([len(r) for r in body])
    ragged = np.flatnonzero(widths != len(header))
    if len(ragged):
        raise InputError(
            f"{name}: {_lines(line[ragged])}: {widths[ragged[0]]} fields where the header has {len(header)}"
        )
    wanted = [*CSV_COLUMNS, *(["force_nN"] if "force_nN" in header else [])]
    text = np.char.strip(np.array(body, dtype=str)[:, [header.index(c) for c in wanted]])  # rectangular: checked
    values = np.column_stack(
        [pd.to_numeric(pd.Series(text[:, j]), errors="coerce").to_numpy(float) for j in range(len(wanted))]
    )
    for j, column in enumerate(wanted):
        bad = np.flatnonzero(~np.isfinite(values[:, j]))
        if len(bad):
            raise InputError(
                f"{name}: {_lines(line[bad])}, column {column}: {str(text[bad[0], j])!r} is not a finite number"
            )
    force = values[:, 6] if len(wanted) > 6 else None
    if force is not None and np.any(force <= 0):
        bad = np.flatnonzero(force <= 0)
        raise InputError(f"{name}: {_lines(line[bad])}: force_nN must be positive, got {force[bad[0]]:g}")
    return values[:, :3], values[:, 3:6], force, line
