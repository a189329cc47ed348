"""Tables as CSV and Parquet, written atomically."""

from __future__ import annotations

import io
from pathlib import Path

from pcslab.io.files import atomic_write_bytes


def write_table(frame, path_csv: str | Path, parquet: bool = True) -> Path:
    """Write a pandas DataFrame as CSV (and Parquet beside it); both atomically."""
    path_csv = Path(path_csv)
    atomic_write_bytes(path_csv, frame.to_csv(index=False).encode())
    if parquet:
        buf = io.BytesIO()
        frame.to_parquet(buf, index=False)
        atomic_write_bytes(path_csv.with_suffix(".parquet"), buf.getvalue())
    return path_csv
