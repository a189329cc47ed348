"""Published numbers the thesis cites, and the analytic models it validates against.

Every value carries its source. Units as named (Pa, um, MPa, N/m).
"""

from __future__ import annotations

import math

#: Harley et al. 2007a, hydrated CG scaffolds in unconfined compression (thesis Table 1.1):
#: pore size um -> (E* Pa, plateau modulus Pa, buckling stress Pa, buckling strain, relative density),
#: each as (mean, sd).
HARLEY_2007A = {
    96: {
        "E_star_Pa": (206, 36),
        "plateau_modulus_Pa": (98, 15),
        "buckling_stress_Pa": (18, 4),
        "buckling_strain": (0.079, 0.017),
        "relative_density": (0.0058, 0.0003),
    },
    110: {
        "E_star_Pa": (176, 41),
        "plateau_modulus_Pa": (83, 11),
        "buckling_stress_Pa": (14, 8),
        "buckling_strain": (0.076, 0.031),
        "relative_density": (0.0059, 0.0003),
    },
    121: {
        "E_star_Pa": (221, 47),
        "plateau_modulus_Pa": (93, 11),
        "buckling_stress_Pa": (31, 5),
        "buckling_strain": (0.151, 0.055),
        "relative_density": (0.0061, 0.0003),
    },
    151: {
        "E_star_Pa": (229, 22),
        "plateau_modulus_Pa": (94, 18),
        "buckling_stress_Pa": (22, 4),
        "buckling_strain": (0.107, 0.022),
        "relative_density": (0.0062, 0.0005),
    },
}

#: Hydrated strut modulus (Harley et al. 2007a; thesis section 1.2.2): 5.28 +/- 0.25 MPa.
HARLEY_STRUT_MODULUS_MPA = (5.28, 0.25)

#: Thesis Table 1.2: E*/Es = C1 rho^n (Eq. 1.1), sigma_el/Es = C2 rho^m (Eq. 1.2).
FOAM_CONSTANTS = {
    "Gibson 1997": {"C1": 1.0, "n": 2.0, "C2": 0.2, "m": 2.0},
    "Harley 2007a": {"C1": 0.00416, "n": 0.89, "C2": 0.000873, "m": 0.95},
    "Kanungo 2010": {"C1": 0.006, "n": 0.98, "C2": 0.0009, "m": 0.94},
}


def foam_modulus_Pa(relative_density: float, strut_modulus_mpa: float, source: str) -> float:
    """Eq. 1.1, ``E* = Es C1 rho^n``, in Pa."""
    c = FOAM_CONSTANTS[source]
    return strut_modulus_mpa * 1e6 * c["C1"] * relative_density ** c["n"]


def foam_buckling_stress_Pa(relative_density: float, strut_modulus_mpa: float, source: str) -> float:
    """Eq. 1.2, ``sigma_el* = Es C2 rho^m``, in Pa."""
    c = FOAM_CONSTANTS[source]
    return strut_modulus_mpa * 1e6 * c["C2"] * relative_density ** c["m"]


#: The thesis' own results. Table 3.1: linear E* (Pa) of the 1/8 corner of 10^3 Kelvin cells,
#: rough plate, Beam188 vs Pipe288 elements.
THESIS_TABLE_3_1 = {96: {"beam": 170.53, "pipe": 170.89}, 110: {"beam": 177.05, "pipe": 177.43}}
#: Table 3.2: neo-Hookean Kelvin corner models.
THESIS_TABLE_3_2 = {
    96: {
        "E_star_Pa": 170.74,
        "plateau_modulus_Pa": 70.44,
        "buckling_stress_Pa": 13.0,
        "buckling_strain": 0.08,
        "plateau_r2": 0.9997,
    },
    110: {
        "E_star_Pa": 179.07,
        "plateau_modulus_Pa": 72.73,
        "buckling_stress_Pa": 17.5,
        "buckling_strain": 0.1,
        "plateau_r2": 0.9985,
    },
}
#: Table 3.3: E*, sigma_el* (Pa) from Eq. 1.1/1.2 with Table 1.2 constants, as printed.
THESIS_TABLE_3_3 = {
    96: {"Harley 2007a": (224.4, 34.59), "Kanungo 2010": (203.7, 37.54)},
    110: {"Harley 2007a": (227.9, 35.15), "Kanungo 2010": (207.12, 38.14)},
}
#: Table 3.4: cubic lattices, linear E* (Pa): beam, pipe, analytic (Eq. 2.6-2.9).
THESIS_TABLE_3_4 = {
    96: {"beam": 8412.534, "pipe": 8426.296, "analytic": 8424.97},
    110: {"beam": 8572.38, "pipe": 8579.83, "analytic": 8591.60},
}
#: Table 3.5: cubic Ps = 96 um, neo-Hookean.
THESIS_TABLE_3_5 = {
    "E_star_Pa": 7700.46,
    "plateau_modulus_Pa": 275.95,
    "buckling_stress_Pa": 6.26,
    "buckling_strain": 0.0016,
}
#: Table 2.4: the compression cases (Ps um -> t um), Es = 5.28 MPa, nu = 0.3.
THESIS_COMPRESSION_CASES = {96: 2.55, 110: 2.95}
#: Table 2.6: the nominal cell-matrix case, as examples/nominal.toml reads it (one cell space at
#: the scaffold centre, random cells, faces normal to z fixed as in Fig. 2.11; linear analysis).
#: Table 3.6 and Table 3.7 vary it one key at a time: their numbers describe this case only.
THESIS_NOMINAL_CASE = {
    "cell": "kelvin",
    "pore_size_um": 150.0,
    "strut_length_um": None,
    "strut_thickness_um": 3.0,
    "aspect_ratio": 1.0,
    "cells": (7, 7, 7),
    "strut_modulus_mpa": 5.0,
    "poisson_ratio": 0.3,
    "cell_count": 1000,
    "cell_force_nn": 25.0,
    "cell_space_radius_um": 400.0,
    "cell_space_center_um": None,
    "cell_spaces": None,
    "max_separation_um": 100.0,
    "supports": "fixed-z-faces",
    "pairs_csv": None,
    "formulation": "linear",
    "material": "linear-elastic",
}


def nominal_case_differences(config: dict, rtol: float = 1e-9) -> dict:
    """The keys of a cell-matrix config (``CellsConfig.model_dump()``) that differ from the
    thesis' nominal case, Table 2.6: ``key -> (value, nominal)``. Keys that only set the mesh,
    the seed or the solver's numerics are not compared; a missing ``formulation`` or
    ``material`` is the default (linear, linear-elastic)."""
    defaults = {"formulation": "linear", "material": "linear-elastic"}
    differ = {}
    for key, nominal in THESIS_NOMINAL_CASE.items():
        value = config.get(key, defaults.get(key))
        if isinstance(nominal, (int, float)) and not isinstance(nominal, bool):
            same = isinstance(value, (int, float)) and math.isclose(value, nominal, rel_tol=rtol)
        elif isinstance(nominal, tuple):
            same = value is not None and tuple(value) == nominal
        else:
            same = value == nominal
        if not same:
            differ[key] = (value, nominal)
    return differ


def is_nominal_case(config: dict) -> bool:
    """Whether a cell-matrix config is the thesis' nominal case (Table 2.6), so that the values
    of its Tables 3.6 and 3.7 apply to it."""
    return not nominal_case_differences(config)


#: Table 3.6: mean k_ce (N/m) and mean %AC of the variable study (value -> (k_ce, %AC)).
THESIS_TABLE_3_6 = {
    "nominal": {None: (2.69, 0.027)},
    "strut_thickness_um": {1: (0.01, 46.29), 2: (0.38, 0.230), 4: (9.02, 0.013), 5: (28.67, 0.008)},
    "strut_modulus_mpa": {0.1: (0.02, 15.66), 0.5: (0.12, 0.800), 1: (0.35, 0.250), 10: (4.61, 0.012)},
    "cell_force_nn": {10: (5.48, 0.010), 40: (2.93, 0.051), 50: (2.89, 0.069), 100: (1.53, 0.194)},
    "cell_count": {500: (6.99, 0.016), 2000: (2.43, 0.052), 3000: (2.99, 0.072), 4000: (2.22, 0.079)},
    "cell_space_radius_um": {100: (25, 0.020), 150: (10.43, 0.027), 200: (2.42, 0.029), 300: (4.76, 0.027)},
    "pore_size_um": {100: (185.74, 0.040), 200: (35.98, 0.032), 250: (18.07, 0.024)},
}
#: Table 3.7: optimisation candidates (t um, Es MPa, %AC, porosity %, mean k_ce N/m).
THESIS_TABLE_3_7 = [
    ("nominal", 3.0, 5.0, 0.04, 99.7, 5.02),
    ("No. 1", 3.766, 9.736, 0.00893, 99.48, 970.4),
    ("No. 2", 3.702, 9.761, 0.0092, 99.50, 2592),
    ("No. 3", 3.094, 9.73, 0.0153, 99.65, 381),
    ("No. 4", 3.074, 9.73, 0.0156, 99.66, 395),
]


def cubic_spring_modulus_Pa(
    strut_modulus_mpa: float, strut_thickness_um: float, pore_size_um: float, cells: tuple[int, int, int], axis: int = 1
) -> float:
    """Thesis Eq. 2.6-2.9: vertical struts as springs, E* = k_T L / A.

    ``k_s = Es A_s / Sl`` per strut (Eq. 2.6); ``N_con = n_axis`` struts in series per line and
    ``N_par = (n_a + 1)(n_b + 1)`` lines in parallel (Eq. 2.7); with ``L = n_axis Sl`` and the
    plate area ``A = n_a n_b Sl^2``, ``E* = N_par k_s L / (N_con A)``. Returned in Pa.
    """
    n = list(cells)
    n_axis = n.pop(axis)
    strut_area = math.pi * strut_thickness_um**2 / 4
    k_s = strut_modulus_mpa * strut_area / pore_size_um
    k_t = (n[0] + 1) * (n[1] + 1) * k_s / n_axis
    height, area = n_axis * pore_size_um, n[0] * n[1] * pore_size_um**2
    return k_t * height / area * 1e6


def cubic_periodic_modulus_Pa(strut_modulus_mpa: float, strut_thickness_um: float, pore_size_um: float) -> float:
    """Eq. 2.6-2.9 for infinitely many cells: one strut of stiffness ``Es A / Ps`` per cell face
    ``Ps^2`` and one per cell height, so ``E* = Es A / Ps^2`` (Pa)."""
    return strut_modulus_mpa * math.pi * strut_thickness_um**2 / 4 / pore_size_um**2 * 1e6


def kelvin_periodic_modulus_Pa(strut_modulus_mpa: float, strut_thickness_um: float, strut_length_um: float) -> float:
    """Kelvin foam with uniform circular struts loaded along [001] (Zhu, Knott & Mills 1997):

    ``E* = 6 sqrt(2) Es I / (l^4 (1 + 12 I / (A l^2)))`` (Euler-Bernoulli bending + axial), in Pa.
    """
    I = math.pi * strut_thickness_um**4 / 64
    A = math.pi * strut_thickness_um**2 / 4
    l = strut_length_um
    return 6 * math.sqrt(2) * strut_modulus_mpa * I / (l**4 * (1 + 12 * I / (A * l**2))) * 1e6
