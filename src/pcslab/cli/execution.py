"""The flags that say where a study runs (``--workers``, ``--scheduler``, ``--storage``), checked
once for every study command."""

from __future__ import annotations

import os

from pcslab.errors import InputError

#: local worker processes beyond this many per core only cost memory (each holds its scaffolds)
WORKERS_PER_CORE = 8


def check_execution(args, workers_mean_batch: bool = False) -> None:
    """Refuse empty addresses, worker counts below 1 or far beyond the cores, and ``--workers``
    with ``--scheduler`` where the cluster decides instead (``workers_mean_batch``: they set the
    batch size, as in an optimisation)."""
    workers = getattr(args, "workers", None)
    cores = os.cpu_count() or 1
    if workers is not None:
        if workers < 1:
            raise InputError(f"--workers must be at least 1, got {workers}")
        if workers > WORKERS_PER_CORE * cores:
            raise InputError(
                f"--workers {workers} is more than {WORKERS_PER_CORE} per core on this {cores}-core "
                "machine; use a Dask cluster (--scheduler) for more"
            )
    for flag in ("scheduler", "storage"):
        value = getattr(args, flag, None)
        if value is not None and not value.strip():
            raise InputError(f"--{flag} is empty; give an address or leave the flag out")
    scheduler = getattr(args, "scheduler", None)
    if scheduler and workers is not None and not workers_mean_batch:
        raise InputError(
            "--workers sets local processes; with --scheduler the cluster's workers run the "
            "simulations: give one of the two"
        )
