"""Words and units for the keys that figures plot: ``strut_modulus_mpa`` -> "Strut modulus Es (MPa)".

One table for every figure, so an axis reads the same in a sweep, an optimisation and a crush.
Symbols follow the thesis (Ps, t, Es, F_c, C_n, r: Table 2.6; k_ce: Eq. 2.11; %AC: Eq. 2.12);
``(-)`` marks a dimensionless quantity or a count.
"""

from __future__ import annotations

import re

#: key -> (words, unit)
LABELS: dict[str, tuple[str, str]] = {
    # scaffold and cell-matrix keys (pcslab.scaffold.ScaffoldConfig, pcslab.studies.cells.CellsConfig)
    "pore_size_um": ("Pore size Ps", "um"),
    "strut_length_um": ("Strut length l", "um"),
    "strut_thickness_um": ("Strut thickness t", "um"),
    "aspect_ratio": ("Cell aspect ratio W/H", "-"),
    "node_area_ratio": ("Strut area at the nodes over mid-span", "-"),
    "regularity": ("Foam regularity A", "-"),
    "merge_fraction": ("Shortest strut kept, over the mean", "-"),
    "cells": ("Cells per side", "-"),
    "divisions": ("Elements per strut", "-"),
    "fine_divisions": ("Elements per strut, fine zone", "-"),
    "fine_zone_radius_um": ("Fine-zone radius", "um"),
    "strut_modulus_mpa": ("Strut modulus Es", "MPa"),
    "poisson_ratio": ("Strut Poisson's ratio", "-"),
    "inner_diameter_um": ("Pipe inner diameter", "um"),
    "seed": ("Random seed", "-"),
    "pore_size_mean_um": ("Mean pore size", "um"),
    "pore_size_sd_um": ("Pore-size SD", "um"),
    "pore_diameter_um": ("Equivalent pore diameter", "um"),
    "pores": ("Pores", "-"),
    "cell_count": ("Number of cells C_n", "-"),
    "cell_force_nn": ("Cell force F_c", "nN"),
    "cell_space_radius_um": ("Cell-space radius r", "um"),
    "max_separation_um": ("Largest attachment separation", "um"),
    "strut_friction": ("Strut-strut friction coefficient mu", "-"),
    # what a cell-matrix simulation finds (pcslab.studies.cells.results)
    "percent_area_contraction": ("Area contraction %AC", "%"),
    "percent_volume_contraction": ("Volume contraction", "%"),
    "k_ce_median_N_per_m": ("Median k_ce", "N/m"),
    "k_ce_geomean_N_per_m": ("Geometric mean of |k_ce|", "N/m"),
    "k_ce_mean_N_per_m": ("Mean k_ce, signed", "N/m"),
    "k_ce_abs_mean_N_per_m": ("Mean of |k_ce|, thesis A.4.2", "N/m"),
    "k_ce_linear_median_N_per_m": ("Median k_ce, linearised shortening", "N/m"),
    "k_ce_N_per_m": ("Cell-sensed stiffness k_ce", "N/m"),
    "max_displacement_um": ("Largest displacement", "um"),
    "displacement_magnitude_um": ("Displacement", "um"),
    "porosity_percent": ("Porosity, exact", "%"),
    "porosity_percent_eq13": ("Porosity, Eq. 1.3", "%"),
    "relative_density": ("Relative density, exact", "-"),
    "relative_density_eq13": ("Relative density, Eq. 1.3", "-"),
    # compression (pcslab.studies.compression, pcslab.studies.size_effect)
    "strain": ("Nominal strain", "-"),
    "stress_Pa": ("Nominal stress", "Pa"),
    "E_star_Pa": ("Compressive modulus E*", "Pa"),
    "plateau_modulus_Pa": ("Plateau modulus", "Pa"),
    "buckling_stress_Pa": ("Elastic buckling stress", "Pa"),
    "buckling_strain": ("Elastic buckling strain", "-"),
    # coordinates and study bookkeeping
    "x_um": ("x", "um"),
    "y_um": ("y", "um"),
    "z_um": ("z", "um"),
    "trial": ("Trial", "-"),
    "importance": ("PED-ANOVA importance", "-"),
}

#: a key's unit suffix -> the unit it names, for keys outside LABELS
SUFFIX_UNITS = {
    "_um": "um",
    "_mpa": "MPa",
    "_MPa": "MPa",
    "_Pa": "Pa",
    "_nn": "nN",
    "_nN": "nN",
    "_uN": "uN",
    "_N_per_m": "N/m",
    "_percent": "%",
    "_s": "s",
}

OBJECTIVE = "objective_"
TARGET_DISTANCE = "objective_log10_distance_"


def words(key: str) -> str:
    """The quantity ``key`` names, without its unit: ``"Strut modulus Es"``."""
    return _lookup(key)[0]


def unit(key: str) -> str:
    """The unit of ``key``: ``"MPa"``, ``"%"``, ``"-"`` for dimensionless."""
    return _lookup(key)[1]


def label(key: str) -> str:
    """Axis label with unit: ``label("strut_modulus_mpa") == "Strut modulus Es (MPa)"``.

    Objective columns of an optimisation read as their key (``objective_percent_area_contraction``
    -> "Area contraction %AC (%)"); a target objective as its distance
    ``|log10(value / target)|``. Unknown keys are spelled out, the unit taken from the suffix.
    """
    text, u = _lookup(key)
    return f"{text} ({u})"


def has_label(key: str) -> bool:
    """Whether ``key`` (or the key an objective column names) is in :data:`LABELS`."""
    if key.startswith(TARGET_DISTANCE):
        return has_label(key[len(TARGET_DISTANCE) :])
    if key.startswith(OBJECTIVE):
        return has_label(key[len(OBJECTIVE) :])
    return key in LABELS


def _lookup(key: str) -> tuple[str, str]:
    if key.startswith(TARGET_DISTANCE):
        inner = words(key[len(TARGET_DISTANCE) :])
        return f"Distance from target, |log10({inner} / target)|", "-"
    if key.startswith(OBJECTIVE):
        return _lookup(key[len(OBJECTIVE) :])
    if key in LABELS:
        return LABELS[key]
    for suffix, u in SUFFIX_UNITS.items():
        if key.endswith(suffix):
            return _spelled(key[: -len(suffix)]), u
    return _spelled(key), "-"


def _spelled(key: str) -> str:
    text = re.sub(r"_+", " ", key).strip()
    return text[:1].upper() + text[1:]
