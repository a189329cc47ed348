"""Suggestions that an interrupted optimisation makes again exactly.

A trial is asked in several storage writes: the trial, then one parameter at a time. A process
killed in between leaves a RUNNING trial with some parameters or none. To complete it as the
uninterrupted run would have, every random choice must depend only on what is recorded:

- each trial's sampler is fresh, seeded by ``(seed, trial number)``;
- relative (model-based) sampling draws all parameters at once, from the finished trials;
- independent sampling (TPE's start-up trials, NSGA-II's first generation, random search) draws
  each parameter from its own stream, seeded by ``(seed, trial number, parameter name)``, so a
  parameter's value does not depend on which others were stored before the process died.

Completing a trial is then the ordinary suggestion of every parameter: those stored come back
from the storage, the missing ones are drawn as they would have been.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np


def _seed(*parts) -> int:
    text = "/".join(str(p) for p in parts)
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "little")


def _inner_sampler(kind: str, seed: int):
    import optuna

    # constraints reach the samplers through Trial.set_constraint (optuna >= 5)
    if kind == "tpe":
        return optuna.samplers.TPESampler(seed=seed, multivariate=True)
    if kind == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed)
    return optuna.samplers.RandomSampler(seed=seed)


def trial_sampler(settings, number: int):
    """The sampler that suggests trial ``number``: seeded by ``(seed, number)``, independent
    draws by parameter name as well."""
    import optuna

    kind = settings.sampler
    if kind == "auto":
        kind = "nsga2" if len(settings.objectives) > 1 else "tpe"
    seed = int(np.random.SeedSequence([settings.seed, number]).generate_state(1, dtype=np.uint32)[0])
    inner = _inner_sampler(kind, seed)

    class PerParameterSeeds(optuna.samplers.BaseSampler):
        """``inner``, with every independent draw from a stream of its own parameter."""

        def infer_relative_search_space(self, study, trial):
            return inner.infer_relative_search_space(study, trial)

        def sample_relative(self, study, trial, search_space):
            return inner.sample_relative(study, trial, search_space)

        def sample_independent(self, study, trial, param_name, param_distribution):
            own = optuna.samplers.RandomSampler(seed=_seed(settings.seed, number, param_name))
            return own.sample_independent(study, trial, param_name, param_distribution)

        def before_trial(self, study, trial):
            inner.before_trial(study, trial)

        def after_trial(self, study, trial, state, values):
            inner.after_trial(study, trial, state, values)

        def reseed_rng(self):
            inner.reseed_rng()

    return PerParameterSeeds()


def distributions(cfg):
    """optuna distributions of the design variables (integer keys stay integers)."""
    from optuna.distributions import FloatDistribution, IntDistribution

    from pcslab.studies.optimize.config import numeric_type

    out = {}
    for key, (lo, hi) in cfg.optimize.variables.items():
        if numeric_type(key) is int:  # None: a latent variable, read by derived keys
            out[key] = IntDistribution(math.ceil(lo), math.floor(hi))
        else:
            out[key] = FloatDistribution(float(lo), float(hi))
    return out


def suggest(trial, dists: dict) -> dict:
    """Every parameter of ``trial``: stored ones as stored, missing ones drawn."""
    from optuna.distributions import IntDistribution

    params = {}
    for name, d in dists.items():
        if isinstance(d, IntDistribution):
            params[name] = trial.suggest_int(name, d.low, d.high, step=d.step, log=d.log)
        else:
            params[name] = trial.suggest_float(name, d.low, d.high, step=d.step, log=d.log)
    return params


def ask(study, settings, dists: dict):
    """A new trial with all its parameters: ``(number, params)``."""
    number = len(study.get_trials(deepcopy=False))
    study.sampler = trial_sampler(settings, number)
    trial = study.ask()
    return trial.number, suggest(trial, dists)


def complete(study, settings, dists: dict, frozen) -> tuple[int, dict]:
    """A trial left RUNNING by an interrupted run, with the parameters it had or would have had."""
    import optuna

    study.sampler = trial_sampler(settings, frozen.number)
    trial = optuna.trial.Trial(study, frozen._trial_id)
    return frozen.number, suggest(trial, dists)
