"""Results written as they finish, atomically, one file per simulation; resumable without duplicates.

``DIR/rows/<case>-<replicate>.json`` appears by an atomic rename once a simulation is done (or
has failed), so a sweep killed at any moment, even by ``kill -9``, leaves only whole rows behind;
a restart reads them and runs the rest. The final tables are rebuilt from the rows in plan order,
so they do not depend on the order in which the simulations finished.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from pcslab.errors import InputError
from pcslab.io.files import atomic_write_bytes, write_json


def row_name(case_id: str, replicate: int) -> str:
    digest = hashlib.sha1(case_id.encode()).hexdigest()[:12]
    return f"{digest}-{replicate:05d}.json"


class ResultStore:
    """The rows of sweep ``cfg`` in ``out``; ``sweep.json`` holds its fingerprint and config. A
    store of another sweep is refused; one an earlier version wrote before a key was added is the
    same sweep where its config, read as this version reads it, has the same fingerprint."""

    def __init__(self, out: str | Path, cfg):
        from pcslab.configmodel import same_as_now

        self.out = Path(out)
        self.rows_dir = self.out / "rows"
        self.rows_dir.mkdir(parents=True, exist_ok=True)
        meta = self.out / "sweep.json"
        fingerprint = cfg.fingerprint()
        if meta.exists():
            try:
                previous = json.loads(meta.read_text())
            except (ValueError, OSError) as e:
                raise InputError(
                    f"{meta} cannot be read ({e}): is {self.out} a sweep's? choose another --out"
                ) from None
            stored = previous if isinstance(previous, dict) else {}
            same = same_as_now(cfg, stored.get("config"), lambda c: c.fingerprint())
            if stored.get("fingerprint") != fingerprint and not same:
                raise InputError(
                    f"{self.out} holds the results of a different sweep (fingerprint {stored.get('fingerprint')}, "
                    f"this config {fingerprint}); choose another --out"
                )
        else:
            write_json(meta, {"fingerprint": fingerprint, "config": cfg.model_dump(mode="json")})

    def done(self, retry_failed: bool = False) -> set[tuple[str, int]]:
        keys = set()
        for row in self.rows():
            if retry_failed and row.get("status") != "ok":
                continue
            keys.add((row["case_id"], int(row["replicate"])))
        return keys

    def write(self, row: dict) -> None:
        text = json.dumps(row, default=_plain, allow_nan=True)
        atomic_write_bytes(self.rows_dir / row_name(row["case_id"], int(row["replicate"])), text.encode())

    def rows(self) -> list[dict]:
        """Every row written, in file order; a file that is not one (unreadable, not a row of a
        simulation) is passed over: its simulation, if any, runs again and rewrites it."""
        out = []
        for path in sorted(self.rows_dir.glob("*.json")):
            try:
                row = json.loads(path.read_text())
            except (ValueError, OSError):
                continue
            if isinstance(row, dict) and "case_id" in row and isinstance(row.get("replicate"), int):
                out.append(row)
        return out


def _plain(obj):
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)
