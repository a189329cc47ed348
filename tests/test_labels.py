"""Axis labels: words and a unit for every key a figure plots."""

import re

import pytest

from pcslab.io.labels import LABELS, has_label, label, unit, words
from pcslab.studies.cells import CellsConfig
from pcslab.studies.optimize.config import GEOMETRIC_KEYS
from pcslab.studies.optimize.report import CANDIDATE_COLUMNS

#: keys the figures plot: sweep box plots, optimisation history / importance / Pareto, stress-strain,
#: size effect, lattice and cell pictures
PLOTTED_KEYS = (
    "k_ce_median_N_per_m",
    "k_ce_abs_mean_N_per_m",
    "percent_area_contraction",
    "trial",
    "importance",
    "objective_percent_area_contraction",
    "objective_log10_distance_k_ce_median_N_per_m",
    "strain",
    "stress_Pa",
    "cells",
    "E_star_Pa",
    "x_um",
    "y_um",
    "z_um",
    "displacement_magnitude_um",
    *CANDIDATE_COLUMNS,
    *GEOMETRIC_KEYS,
)
#: every numeric cell-matrix key can be swept or optimised, so it can be an axis
NUMERIC_CONFIG_KEYS = tuple(k for k, f in CellsConfig.model_fields.items() if f.annotation in (int, float))
UNIT_AT_END = re.compile(r"\([^()]+\)$")


@pytest.mark.parametrize("key", sorted(set(PLOTTED_KEYS + NUMERIC_CONFIG_KEYS)))
def test_every_plotted_key_has_words_and_a_unit(key):
    assert has_label(key), f"{key} is not in pcslab.io.labels.LABELS"
    text = label(key)
    assert UNIT_AT_END.search(text) and not ("_" in key and key in text)


def test_labels_read_as_engineers_write_them():
    assert label("strut_modulus_mpa") == "Strut modulus Es (MPa)"
    assert label("objective_percent_area_contraction") == "Area contraction %AC (%)"
    assert (
        label("objective_log10_distance_k_ce_median_N_per_m")
        == "Distance from target, |log10(Median k_ce / target)| (-)"
    )
    assert words("cell_force_nn") == "Cell force F_c" and unit("cell_force_nn") == "nN"


def test_unknown_keys_are_spelled_out_with_the_unit_of_their_suffix():
    assert label("plate_gap_um") == "Plate gap (um)" and label("spring_N_per_m") == "Spring (N/m)"
    assert label("something") == "Something (-)" and not has_label("something")


def test_every_label_has_a_unit():
    assert all(u for _, u in LABELS.values())
