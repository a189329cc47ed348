"""Scaffold design optimisation with optuna: minimise contraction under porosity and stiffness constraints."""

from pcslab.studies.optimize.config import OptimizeConfig, OptimizeSettings
from pcslab.studies.optimize.run import optimize

__all__ = ["OptimizeConfig", "OptimizeSettings", "optimize"]
