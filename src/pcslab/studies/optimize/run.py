"""``optimize()``: run or resume an optimisation and write its outputs."""

from __future__ import annotations

from pathlib import Path

from pcslab.studies.optimize.config import OptimizeConfig
from pcslab.studies.optimize.engine import run_optimization
from pcslab.studies.optimize.report import write_outputs


def optimize(
    cfg: OptimizeConfig,
    out: str | Path,
    storage: str | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    progress=None,
) -> dict:
    """Optimise ``cfg`` into ``out``: trials.csv, candidates.csv, best.json, history/importance/Pareto plots."""
    study, elapsed = run_optimization(
        cfg, out, storage=storage, workers=workers, scheduler=scheduler, progress=progress
    )
    return write_outputs(Path(out), study, cfg, elapsed)
