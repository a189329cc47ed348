"""Variable-effect studies: replicated parameter sweeps, locally or on a Dask cluster."""

from pcslab.studies.sweep.plan import SweepConfig, SweepSettings, build_cases
from pcslab.studies.sweep.run import sweep

__all__ = ["SweepConfig", "SweepSettings", "build_cases", "sweep"]
