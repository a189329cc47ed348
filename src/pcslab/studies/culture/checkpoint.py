"""A culture's checkpoint: its whole state after a cycle, in one file written atomically.

``DIR/.culture-checkpoint.npz`` holds the cells, the scaffold's rest geometry and displacements (nodal rotations too, in
large displacements), the
random generator's state, the time series so far and the config it belongs to. A run started
again in ``DIR`` with the same config goes on from it (a checkpoint of a version before a key
was added counts as the same config at that key's default); with another config it is refused
(the results would mix two cultures).
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from pcslab.errors import InputError

CHECKPOINT_NAME = ".culture-checkpoint.npz"


def _config_text(cfg) -> str:
    return json.dumps(cfg.model_dump(mode="json"), sort_keys=True)


def _same_config(stored: str, cfg) -> bool:
    """Whether a checkpoint's config (its JSON text) is ``cfg``, read as this version reads it
    (:func:`~pcslab.configmodel.read_as_now`: one written before a key was added resumes)."""
    from pcslab.configmodel import same_as_now

    return stored == _config_text(cfg) or same_as_now(cfg, json.loads(stored), _config_text)


def save(out: Path, state, cfg) -> Path:
    from pcslab.io.files import atomic_write_bytes

    meta = {
        "step": state.step,
        "rng": state.rng.bit_generator.state,
        "rows": state.rows,
        "snapshots": state.snapshots,
        "timings": state.timings,
        "config": _config_text(cfg),
    }
    arrays = {f"cells_{k}": v for k, v in state.population.arrays().items()}
    arrays.update({f"mechanics_{k}": v for k, v in state.mechanics.items()})
    buffer = io.BytesIO()
    np.savez(buffer, u=state.u, meta=np.array(json.dumps(meta)), **arrays)
    return atomic_write_bytes(Path(out) / CHECKPOINT_NAME, buffer.getvalue())


def load(out: Path, cfg):
    """The state saved in ``out``, or None if there is none; refused if it is another config's, or
    not a checkpoint."""
    path = Path(out) / CHECKPOINT_NAME
    if not path.is_file():
        return None
    try:
        return _read(path, cfg)
    except InputError:
        raise
    except Exception as e:  # noqa: BLE001 - a truncated or foreign file: zipfile, numpy, json, KeyError ...
        raise InputError(
            f"{str(path)!r} is not a culture checkpoint pcslab can read ({type(e).__name__}: {e}); remove it to "
            "start the culture afresh in this --out, or choose another --out"
        ) from None


def _read(path: Path, cfg):
    from pcslab.studies.culture.population import Population
    from pcslab.studies.culture.run import CultureState

    out = path.parent
    with np.load(path) as data:
        meta = json.loads(str(data["meta"]))
        if not _same_config(meta["config"], cfg):
            raise InputError(
                f"{str(out)!r} holds a checkpoint of a culture with another config; run the same "
                "config to resume it, or choose another --out"
            )
        cells = {k[len("cells_") :]: data[k] for k in data.files if k.startswith("cells_")}
        mechanics = {k[len("mechanics_") :]: np.array(data[k]) for k in data.files if k.startswith("mechanics_")}
        rng = np.random.default_rng()
        rng.bit_generator.state = meta["rng"]
        return CultureState(
            step=int(meta["step"]),
            population=Population.from_arrays(cells),
            mechanics=mechanics,
            u=np.array(data["u"]),
            rng=rng,
            rows=meta["rows"],
            snapshots=[tuple(s) for s in meta["snapshots"]],
            timings=meta["timings"],
        )
