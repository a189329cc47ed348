"""Refinement zones: where struts get more elements (thesis Appendix A.5: the cell space)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pcslab.errors import InputError, positive_number
from pcslab.geometry.select import box_mask, sphere_mask


def _point(name: str, value) -> tuple[float, float, float]:
    try:
        p = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        p = np.zeros(0)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise InputError(f"{name} must be 3 finite coordinates (um), got {value!r}")
    return tuple(float(x) for x in p)


@dataclass(frozen=True)
class SphereZone:
    """Refinement zone: a sphere of ``center_um`` and ``radius_um``."""

    center_um: tuple[float, float, float]
    radius_um: float

    def __post_init__(self):
        object.__setattr__(self, "center_um", _point("center_um", self.center_um))
        object.__setattr__(self, "radius_um", positive_number("a sphere zone's radius_um", self.radius_um, "um"))

    def contains(self, points: np.ndarray) -> np.ndarray:
        return sphere_mask(points, self.center_um, self.radius_um)


@dataclass(frozen=True)
class BoxZone:
    """Refinement zone: the box ``[lower_um, upper_um]`` (thesis Appendix A.5 uses 100..950 um)."""

    lower_um: tuple[float, float, float]
    upper_um: tuple[float, float, float]

    def __post_init__(self):
        lo, hi = _point("lower_um", self.lower_um), _point("upper_um", self.upper_um)
        if not all(a <= b for a, b in zip(lo, hi, strict=True)):
            raise InputError(f"a box zone's lower_um {list(lo)} must lie below its upper_um {list(hi)} on every axis")
        object.__setattr__(self, "lower_um", lo)
        object.__setattr__(self, "upper_um", hi)

    def contains(self, points: np.ndarray) -> np.ndarray:
        return box_mask(points, self.lower_um, self.upper_um)
