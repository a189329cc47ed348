"""Optimise a scaffold design with optuna, trials evaluated in parallel batches.

The study lives in a real database (SQLite in DIR by default, any optuna storage URL with
``storage=``), so an interrupted optimisation resumes with the same command: trials that were
running when it stopped are evaluated again *as the same trials*, and every suggestion is seeded by
``(seed, trial number)``, so the trial history is the one an uninterrupted run would have made
(with the same number of workers, which sets the batch size); a trial interrupted while it was
being asked gets the parameters it would have had (:mod:`~pcslab.studies.optimize.sampling`).
"""

from __future__ import annotations

import logging
import math
import time
import warnings
from pathlib import Path

import numpy as np

from pcslab.errors import InputError
from pcslab.studies.optimize.config import OptimizeConfig
from pcslab.studies.optimize.derived import derive
from pcslab.studies.optimize.evaluate import common_placements, design_config, evaluate_design
from pcslab.studies.optimize.sampling import ask, complete, distributions

log = logging.getLogger(__name__)

STUDY_NAME = "pcslab"


def _objective_values(settings, mean: dict) -> list[float]:
    out = []
    for key, kind in settings.objectives:
        v = mean.get(key, float("nan"))
        if kind == "target":
            t = settings.targets[key]
            v = abs(math.log10(v / t)) if v > 0 and t > 0 else float("inf")
        out.append(float(v))
    return out


def _constraint_values(settings, mean: dict) -> list[float]:
    """optuna's convention: <= 0 is feasible. A missing value counts as violated."""
    out = []
    for key, bound in settings.constraints.items():
        v = mean.get(key, float("nan"))
        if bound.min is not None:
            out.append(bound.min - v if np.isfinite(v) else 1.0)
        if bound.max is not None:
            out.append(v - bound.max if np.isfinite(v) else 1.0)
    return out


def storage_url(out: Path, storage: str | None = None) -> str:
    """The study's optuna storage: ``storage`` if given, else ``OUT/study.db`` (SQLite)."""
    return storage or f"sqlite:///{(Path(out) / 'study.db').resolve()}"


def hide_password(text: str) -> str:
    """``text`` with the passwords of the URLs in it (``scheme://user:password@host``) shown as ***."""
    import re

    return re.sub(r"(://[^:/@\s]+):[^@\s]*@", r"\1:***@", text)


def _same_as_now(dumped, cfg) -> bool:
    """Whether a study's stored config, read as this version reads it (a key added since at its
    default), is ``cfg``'s study."""
    from pcslab.configmodel import same_as_now

    return same_as_now(cfg, dumped, lambda c: c.fingerprint())


def open_study(cfg: OptimizeConfig, out: Path, storage: str | None = None):
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    url = storage_url(out, storage)
    directions = ["maximize" if kind == "max" else "minimize" for _, kind in cfg.optimize.objectives]
    try:
        study = optuna.create_study(study_name=STUDY_NAME, storage=url, directions=directions, load_if_exists=True)
    except Exception as e:  # noqa: BLE001 - sqlalchemy's many errors for a bad URL, driver or server, in one message
        text = f"cannot open the optuna storage {url!r}: {type(e).__name__}: {e}".split("\n")[0]
        raise InputError(hide_password(text)) from None
    stored = study.user_attrs.get("fingerprint")
    if stored is None:
        study.set_user_attr("fingerprint", cfg.fingerprint())
        study.set_user_attr("config", cfg.model_dump(mode="json"))
    elif stored != cfg.fingerprint() and not _same_as_now(study.user_attrs.get("config"), cfg):
        raise InputError(
            f"the study in {hide_password(url)} was made with another config (fingerprint {stored}, this one "
            f"{cfg.fingerprint()}); choose another --out or --storage"
        )
    return study


def run_optimization(
    cfg: OptimizeConfig,
    out: str | Path,
    storage: str | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    progress=None,
):
    """Run (or resume) the optimisation to ``cfg.optimize.trials`` finished trials."""
    import optuna
    from optuna.trial import TrialState

    from pcslab.studies.sweep.engine import _dask_executor, _local_executor

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    s = cfg.optimize
    study = open_study(cfg, out, storage)
    placements = common_placements(cfg.base, s.replicates, s.seed)
    base = cfg.base.model_dump()
    dists = distributions(cfg)
    executor, completed = _dask_executor(scheduler) if scheduler else _local_executor(max(1, workers))
    batch_size = max(1, workers if not scheduler else workers or 2)
    t0 = time.perf_counter()

    def task_for(params):
        return {"config": design_config(base, params, s.scaffold_size_um, s.derived), "placements": placements}

    def finish(number, params, result):
        # the Trial by number: also for trials left running by an interrupted run
        trial = optuna.trial.Trial(
            study, study._storage.get_trial_id_from_study_id_trial_number(study._study_id, number)
        )
        derived = derive(s.derived, params, base)
        for key, value in derived.items():  # reported, and constrainable like any result
            trial.set_user_attr(key, value)
        mean = {**derived, **result.get("mean", {})}
        constraints = _constraint_values(s, mean)
        with warnings.catch_warnings():  # a resumed trial sets its (identical) constraints again
            warnings.filterwarnings("ignore", message="The constraint value is ignored")
            for i, c in enumerate(constraints):
                trial.set_constraint(f"c{i}", c)
        trial.set_user_attr("constraints", constraints)
        trial.set_user_attr("feasible", bool(all(c <= 0 for c in constraints)))
        for key in (
            "percent_area_contraction",
            "k_ce_median_N_per_m",
            "k_ce_geomean_N_per_m",
            "k_ce_abs_mean_N_per_m",
            "porosity_percent",
            "porosity_percent_eq13",
            "relative_density",
        ):
            if key in mean:
                trial.set_user_attr(key, mean[key])
        if result.get("ok"):
            trial.set_user_attr("dropped_cells", result.get("dropped_cells", 0))
            study.tell(number, _objective_values(s, mean))
        else:
            trial.set_user_attr("error", result["error"])
            study.tell(number, state=TrialState.FAIL)

    def run_batch(items):
        futures = {executor.submit(evaluate_design, task_for(p)): (n, p) for n, p in items}
        results = {}
        for fut in completed(list(futures)):
            n, p = futures[fut]
            results[n] = (p, fut.result())
        for n in sorted(results):  # tell in trial order: the history does not depend on timing
            finish(n, *results[n])

    try:
        # trials that were running when an earlier run stopped: the same trials, completed with the
        # parameters they had or would have had (sampling.py), evaluated again
        stale = [complete(study, s, dists, t) for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))]
        if stale:
            log.info("resuming %d interrupted trials", len(stale))
            run_batch(stale)
        while True:
            done = len(
                study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.FAIL, TrialState.PRUNED))
            )
            if progress:
                progress(done, s.trials)
            if done >= s.trials:
                break
            run_batch([ask(study, s, dists) for _ in range(min(batch_size, s.trials - done))])
    finally:
        executor.shutdown()
    return study, time.perf_counter() - t0
