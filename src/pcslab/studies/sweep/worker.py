"""What a worker runs: a chunk of one case's replicates, on a cached scaffold.

Workers keep the last few scaffolds (with their factorisations) in memory, so the chunks of one
scaffold that land on the same worker are factorised once. Every simulation becomes one row;
a failure becomes a row with its error.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import time
import traceback
from collections import OrderedDict

#: scaffolds (with their factorisations) kept per worker process
CACHE_SIZE = 2
_CACHE: OrderedDict = OrderedDict()

#: summary keys that are not per-simulation results (they describe the run, not the science)
SKIPPED_KEYS = ("timings", "config")


def _study(cfg):
    from pcslab.studies.cells import CellStudy
    from pcslab.studies.sweep.plan import scaffold_key

    key = scaffold_key(cfg)  # formulation and material included
    if key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key].for_cells(cfg)
    study = CellStudy(cfg)
    _CACHE[key] = study
    while len(_CACHE) > CACHE_SIZE:
        _CACHE.popitem(last=False)
    return study


def flat_inputs(cfg) -> dict:
    out = {}
    for k, v in cfg.model_dump().items():
        if isinstance(v, (list, tuple, dict)) or v is None:
            out[k] = None if v is None else str(list(v) if isinstance(v, tuple) else v)
        else:
            out[k] = v
    return out


def flat_outputs(summary: dict) -> dict:
    out = {}
    for k, v in summary.items():
        if k in SKIPPED_KEYS:
            continue
        if k == "size_change_um":
            out.update({f"size_change_{a}_um": float(x) for a, x in zip("xyz", v)})
        elif isinstance(v, (list, tuple)):
            out[k] = str(list(v))
        else:
            out[k] = v
    return out


def run_task(task: dict) -> list[dict]:
    """Run ``task`` (case id, variable, value, config, [(replicate, seed), ...])."""
    os.environ.setdefault("MKL_NUM_THREADS", "1")  # one thread per worker process: no oversubscription
    if multiprocessing.parent_process() is not None:  # a worker process: nor the element kernel's
        os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # (in-process, numba's threads may be running)
    from pcslab.studies.cells import CellsConfig

    cfg = CellsConfig(**task["config"])
    head = {
        "case_id": task["case_id"],
        "case_index": task["case_index"],
        "variable": task["variable"],
        "value": task["value_label"],
        "value_numeric": task["value_numeric"],
    }
    inputs = flat_inputs(cfg)
    rows = []
    try:
        study = _study(cfg)
        error = None
    except Exception as e:  # noqa: BLE001 - the whole case fails: record it for each replicate
        study, error = None, f"{type(e).__name__}: {e}"
    for replicate, seed in task["replicates"]:
        t0 = time.perf_counter()
        row = {**head, "replicate": replicate, "seed": seed}
        if study is None:
            rows.append({**row, "status": "failed", "error": error, **inputs})
            continue
        try:
            result = study.run([seed])[0]
            rows.append({**row, "status": "ok", "error": "", **inputs, **flat_outputs(result.summary)})
        except Exception as e:  # noqa: BLE001 - a failed replicate is recorded as failed; the sweep goes on
            rows.append(
                {
                    **row,
                    "status": "failed",
                    "error": f"{type(e).__name__}: {e}",
                    **inputs,
                    "traceback": traceback.format_exc(limit=3),
                }
            )
        rows[-1]["seed"] = seed  # the simulation's seed, not the config's
        rows[-1]["elapsed_s"] = time.perf_counter() - t0
    return rows


def numeric(value):
    try:
        v = float(value)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None
