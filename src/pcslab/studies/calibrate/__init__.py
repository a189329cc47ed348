"""``pcslab calibrate``: fit model parameters (Es, node thickening) to a measured set, with uncertainties.

:mod:`.measurements` (the measured set: Harley 2007a built in, or a CSV), :mod:`.config` (its keys),
:mod:`.observables` (the model's E*, sigma_el, eps_el per scaffold), :mod:`.fit` (weighted least
squares and what the data determine), :mod:`.study` (the run: fit, prefactor, crush at the fit),
:mod:`.report` (table, summary, figure).
"""

from pcslab.studies.calibrate.config import CalibrationConfig
from pcslab.studies.calibrate.measurements import MeasuredScaffold, MeasuredSet, harley_2007a, read_measurements
from pcslab.studies.calibrate.study import Calibration, calibrate

__all__ = [
    "Calibration",
    "CalibrationConfig",
    "MeasuredScaffold",
    "MeasuredSet",
    "calibrate",
    "harley_2007a",
    "read_measurements",
]
