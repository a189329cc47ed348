"""Run a sweep: in this process, on local worker processes (default), or on a Dask cluster.

Work is cut into chunks of one case's replicates, grouped so that chunks sharing a scaffold are
submitted together (a worker then factorises it once). Rows are written as chunks come back.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from pcslab.studies.sweep.plan import SweepConfig, build_cases, scaffold_key, simulation_seed
from pcslab.studies.sweep.store import ResultStore
from pcslab.studies.sweep.worker import numeric, run_task

log = logging.getLogger(__name__)

#: replicates per task: small enough to write rows often, large enough to amortise scheduling
CHUNK = 5


def plan_tasks(cfg: SweepConfig, done: set, chunk: int = CHUNK) -> list[dict]:
    cases = build_cases(cfg.base, cfg.sweep)
    s = cfg.sweep
    tasks = []
    for case in sorted(cases, key=lambda c: (scaffold_key(c.config), c.index)):
        todo = [
            (r, simulation_seed(s.seed, case, r, s.common_random_numbers))
            for r in range(s.replicates)
            if (case.case_id, r) not in done
        ]
        for i in range(0, len(todo), chunk):
            tasks.append(
                {
                    "case_id": case.case_id,
                    "case_index": case.index,
                    "variable": case.variable,
                    "value_label": "" if case.value is None else str(case.value),
                    "value_numeric": numeric(case.value),
                    "config": case.config.model_dump(),
                    "replicates": todo[i : i + chunk],
                }
            )
    return tasks


class _LazyFuture:
    """A task run in this process when its result is asked for, so rows are written as they come."""

    def __init__(self, fn, args):
        self.fn, self.args = fn, args

    def result(self):
        return self.fn(*self.args)


class SerialExecutor:
    """Runs tasks in this process, one by one (``workers = 1``), each when its result is read."""

    def submit(self, fn, *args):
        return _LazyFuture(fn, args)

    def shutdown(self):
        pass


def _in_order(futures):
    return iter(futures)


#: seconds to wait for a Dask scheduler before giving up
SCHEDULER_TIMEOUT_S = 10

#: seconds between a worker's checks that the run that started it is still alive
PARENT_POLL_S = 1.0


def _exit_with_parent(parent_pid: int) -> None:
    """Worker initialiser: end this worker when the run that started it has died (``kill -9``
    leaves the pool's workers and their memory behind otherwise; they are then re-parented)."""
    import threading

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="pcslab-parent-watch", daemon=True).start()


def _local_executor(workers: int):
    if workers <= 1:
        return SerialExecutor(), _in_order
    ctx = multiprocessing.get_context("spawn")  # no fork after MKL / OpenMP threads exist
    pool = ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_exit_with_parent, initargs=(os.getpid(),)
    )
    return pool, as_completed


def _dask_executor(scheduler: str):
    from urllib.parse import urlsplit

    from distributed import Client
    from distributed import as_completed as dask_as_completed

    from pcslab.errors import InputError

    if "://" not in scheduler:
        raise InputError(f"--scheduler {scheduler!r} is not an address; give one like tcp://HOST:8786")
    try:
        port = urlsplit(scheduler).port
    except ValueError:
        port = -1
    if port is not None and not 0 < port < 65536:
        raise InputError(f"--scheduler {scheduler!r}: the port must lie in 1..65535")
    try:
        client = Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT_S}s")
    except (OSError, TimeoutError, ValueError, TypeError) as e:
        raise InputError(f"cannot reach the Dask scheduler at {scheduler}: {e}") from None

    class DaskExecutor:
        def submit(self, fn, *args):
            return client.submit(fn, *args, pure=False)

        def shutdown(self):
            client.close()

    return DaskExecutor(), dask_as_completed


def require_cases_fit(cfg: SweepConfig) -> None:
    """Refuse the sweep before it starts if one of its scaffolds would not fit in memory."""
    from pcslab.sizing import require_config_fits

    seen = set()
    for case in build_cases(cfg.base, cfg.sweep):
        key = scaffold_key(case.config)
        if key not in seen:
            seen.add(key)
            c = case.config
            require_config_fits(
                c, solve=c.formulation, extra_solved_nodes=2 * c.cell_count, what=f"sweep case {case.case_id!r}"
            )


def run_sweep(
    cfg: SweepConfig,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    retry_failed: bool = False,
    progress=None,
    chunk: int = CHUNK,
) -> dict:
    """Run (or resume) the sweep into ``out``; returns counts and timings.

    ``progress(done, total)`` is called as rows arrive.
    """
    require_cases_fit(cfg)
    store = ResultStore(out, cfg)
    done = store.done(retry_failed)
    tasks = plan_tasks(cfg, done, chunk)
    total = len(build_cases(cfg.base, cfg.sweep)) * cfg.sweep.replicates
    already = total - sum(len(t["replicates"]) for t in tasks)
    t0 = time.perf_counter()
    if scheduler:
        executor, completed = _dask_executor(scheduler)
    else:
        executor, completed = _local_executor(workers or os.cpu_count() or 1)
    finished = already
    failed = 0
    if progress:
        progress(finished, total)
    try:
        futures = [executor.submit(run_task, t) for t in tasks]
        for fut in completed(futures):
            for row in fut.result():
                store.write(row)
                finished += 1
                failed += row["status"] != "ok"
            if progress:
                progress(finished, total)
    finally:
        executor.shutdown()
    elapsed = time.perf_counter() - t0
    ran = finished - already
    return {
        "simulations": total,
        "ran": ran,
        "resumed_from": already,
        "failed_now": failed,
        "total_s": elapsed,
        "simulations_per_s": ran / elapsed if elapsed > 0 else float("nan"),
    }
