"""Relative density and porosity of a lattice of circular struts, and their inverses.

Two definitions are kept side by side, because they disagree for the same strut thickness:

* ``exact``: strut volume / volume of the lattice's box, each strut a cylinder of diameter t
  and its full length. Node overlap is **not** corrected (cylinders meeting at a vertex are
  counted in full), which overestimates by a relative O(t / l), under 1 % for the thesis'
  scaffolds (t / l ~ 0.05). This is the geometry pcslab actually simulates.
* ``eq13``: the thesis' Eq. 1.3, ``rho = 8.19 (t / Ps)^2`` (from Harley et al. 2007a for
  tetrakaidecahedra), used by the thesis for its porosity constraint (sections 1.3, 2.8).

For a periodic Kelvin lattice (AR = 1) the exact value is ``(3 pi / sqrt 2) (t / Ps)^2
= 6.66 (t / Ps)^2``, 0.81 of Eq. 1.3; for a periodic cubic lattice ``(3 pi / 4) (t / Ps)^2``.
"""

from __future__ import annotations

import math

import numpy as np

from pcslab.errors import InputError, positive_number
from pcslab.geometry.lattice import Lattice

#: Coefficient of Eq. 1.3 (thesis; Harley et al. 2007a).
EQ13_COEFFICIENT = 8.19

DEFINITIONS = ("exact", "eq13", "periodic")


def check_strut_thickness(lattice: Lattice, strut_thickness_um: float) -> float:
    """Validate ``t``: positive, finite and smaller than the struts (their mean length).

    A lattice of equal struts is checked against its strut length. A foam has struts of every
    length down to zero (Voronoi edges of nearly cospherical seeds), so it is checked against its
    mean; its struts shorter than ``t`` lie within a node (:func:`density_summary` counts them).
    """
    t = float(strut_thickness_um)
    if not math.isfinite(t) or t <= 0:
        raise InputError(f"strut_thickness_um must be positive, got {strut_thickness_um}")
    lengths = lattice.strut_lengths_um
    mean = float(lengths.mean())
    if t >= mean:
        which = "strut length" if float(lengths.min()) > (1 - 1e-9) * mean else "mean strut length"
        raise InputError(f"strut thickness {t} um must be smaller than the {which} {mean:.4g} um")
    return t


def relative_density(lattice: Lattice, strut_thickness_um: float) -> float:
    """Exact relative density: ``sum(l_i) * pi t^2 / 4 / V_box`` (no node-overlap correction)."""
    t = check_strut_thickness(lattice, strut_thickness_um)
    return float(lattice.strut_lengths_um.sum() * math.pi * t**2 / 4.0 / lattice.volume_um3)


def relative_density_eq13(pore_size_um: float, strut_thickness_um: float) -> float:
    """Thesis Eq. 1.3: ``rho* / rho_s = 8.19 (t / Ps)^2``."""
    ps, t = positive_number("pore_size_um", pore_size_um), positive_number("strut_thickness_um", strut_thickness_um)
    return EQ13_COEFFICIENT * (t / ps) ** 2


def periodic_relative_density(lattice: Lattice, strut_thickness_um: float) -> float:
    """Exact relative density of the infinite lattice whose period ``lattice`` carries (NaN for a
    lattice with no period): the struts of one period, each periodic copy once (cubic: 3 per
    cell; Kelvin: 12 connecting struts + 24 square-face ones shared by two cells, so 24)."""
    if not lattice.periodic:
        return float("nan")
    length, volume = _strut_length_per_period(lattice)
    return length * math.pi * float(strut_thickness_um) ** 2 / 4.0 / volume


def _strut_length_per_period(lattice: Lattice) -> tuple[float, float]:
    """The strut length of one period (each periodic copy once, um) and the period's volume (um^3)."""
    from pcslab.geometry.periodicity import periodic_classes

    mid = 0.5 * (lattice.vertices[lattice.struts[:, 0]] + lattice.vertices[lattice.struts[:, 1]])
    label, _ = periodic_classes(mid, lattice.period_um, lattice.box_um[0], lattice.merge_tolerance_um)
    _, first = np.unique(label, return_index=True)
    return float(lattice.strut_lengths_um[first].sum()), abs(float(np.linalg.det(lattice.period_um)))


def porosity_percent(relative_density_value: float) -> float:
    """Thesis Eq. 1.4: ``%porosity = (1 - rho* / rho_s) * 100``."""
    return (1.0 - float(relative_density_value)) * 100.0


def _check_fraction(name: str, value: float) -> float:
    v = float(value)
    if not (0.0 < v < 1.0):
        raise InputError(f"{name} must lie in (0, 1), got {value}")
    return v


def thickness_for_relative_density(lattice: Lattice, target: float, definition: str = "exact") -> float:
    """Strut thickness (um) that gives relative density ``target`` by the chosen definition
    (``exact``: of the lattice's own box, the default here; ``eq13``; ``periodic``: of the
    infinite lattice whose period it carries, the same for any number of cells, and the config key
    ``relative_density_definition``'s default, which resolves it on the lattice as built). Not
    ``periodic`` by default here: a lattice given here may have been perturbed
    (:func:`~pcslab.geometry.imperfections.imperfect_lattice` keeps the period its copies no longer
    repeat), and its strut length per period would be every strut's.

    All are proportional to t^2, so the inverse is closed-form.
    """
    rho = _check_fraction("relative density target", target)
    if definition == "eq13":
        t = lattice.pore_size_um * math.sqrt(rho / EQ13_COEFFICIENT)
    elif definition == "exact":
        t = math.sqrt(4.0 * rho * lattice.volume_um3 / (math.pi * lattice.strut_lengths_um.sum()))
    elif definition == "periodic":  # the infinite lattice's (:func:`periodic_relative_density`)
        if not lattice.periodic:
            raise InputError(f"the {lattice.cell} lattice has no period: use the 'exact' density definition")
        length, volume = _strut_length_per_period(lattice)
        t = math.sqrt(4.0 * rho * volume / (math.pi * length))
    else:
        raise InputError(f"unknown density definition {definition!r}; choose one of {DEFINITIONS}")
    return check_strut_thickness(lattice, t)


def thickness_for_porosity(lattice: Lattice, porosity_percent_target: float, definition: str = "exact") -> float:
    """Strut thickness (um) that gives porosity ``porosity_percent_target`` (in percent), by
    ``definition`` as :func:`thickness_for_relative_density`."""
    p = float(porosity_percent_target)
    if not (0.0 < p < 100.0):
        raise InputError(f"porosity target must lie in (0, 100) percent, got {porosity_percent_target}")
    return thickness_for_relative_density(lattice, 1.0 - p / 100.0, definition)


def density_summary(lattice: Lattice, strut_thickness_um: float) -> dict:
    """The density and porosity figures of a scaffold under both definitions."""
    rho = relative_density(lattice, strut_thickness_um)
    rho13 = relative_density_eq13(lattice.pore_size_um, strut_thickness_um)
    return {
        "strut_thickness_um": float(strut_thickness_um),
        "relative_density": rho,
        "relative_density_eq13": rho13,
        "relative_density_periodic": periodic_relative_density(lattice, strut_thickness_um),
        "porosity_percent": porosity_percent(rho),
        "porosity_percent_eq13": porosity_percent(rho13),
        "struts_shorter_than_thickness": int((lattice.strut_lengths_um <= float(strut_thickness_um)).sum()),
    }
