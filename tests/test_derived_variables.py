"""Derived design variables (issue 20, the thesis' third open question): keys that follow a design
variable by a relation, checked over the variable's range, and optimised through it."""

import json

import numpy as np
import pandas as pd
import pytest

import pcslab as pl
from pcslab.io.config import build_config
from pcslab.reference import FOAM_CONSTANTS, foam_modulus_Pa
from pcslab.studies.optimize import OptimizeConfig, optimize
from pcslab.studies.optimize.derived import derive
from pcslab.studies.optimize.evaluate import design_config

BASE = {"cells": 3, "cell_count": 40, "cell_space_radius_um": 150.0, "fine_divisions": 4}
EQ11_13 = {"of": "strut_modulus_mpa", "relation": "eq11-eq13", "target_E_star_Pa": 229.0}


def config(variables=None, derived=None, **settings):
    optimize_keys = {
        "trials": 3,
        "replicates": 1,
        "seed": 2,
        "minimize": ["percent_area_contraction"],
        "variables": variables or {"strut_modulus_mpa": [2.0, 10.0]},
        "derived": derived if derived is not None else {"strut_thickness_um": EQ11_13},
        **settings,
    }
    return build_config(OptimizeConfig, {"base": BASE, "optimize": optimize_keys})


def test_the_eq11_eq13_thickness_keeps_the_target_modulus():
    cfg = config()
    for es in (2.0, 5.0, 10.0):
        t = derive(cfg.optimize.derived, {"strut_modulus_mpa": es}, cfg.base.model_dump())["strut_thickness_um"]
        rho = 8.19 * (t / cfg.base.pore_size_um) ** 2  # Eq. 1.3 forward
        # Eq. 1.1 forward with Harley's constants gives back the target E*
        np.testing.assert_allclose(foam_modulus_Pa(rho, es, "Harley 2007a"), 229.0, rtol=1e-12)
    assert FOAM_CONSTANTS["Harley 2007a"]["n"] == 0.89  # the constants the default names


def test_a_power_law_and_a_latent_variable(tmp_path):
    table = tmp_path / "t.csv"  # measured the other way round: Es rising down the table, t its column
    pd.DataFrame({"collagen_wt_percent": [0.25, 0.5, 1.0], "strut_thickness_um": [2.0, 3.0, 5.0]}).to_csv(
        table, index=False
    )
    derived = {
        "strut_modulus_mpa": {"of": "collagen_wt_percent", "relation": "power", "coefficient": 8.0, "exponent": 1.5},
        "strut_thickness_um": {"of": "collagen_wt_percent", "relation": "table", "table_csv": str(table)},
    }
    cfg = config(variables={"collagen_wt_percent": [0.25, 1.0]}, derived=derived)
    design = design_config(cfg.base.model_dump(), {"collagen_wt_percent": 0.75}, None, cfg.optimize.derived)
    assert "collagen_wt_percent" not in design  # latent: read by the derived keys only
    np.testing.assert_allclose(design["strut_modulus_mpa"], 8.0 * 0.75**1.5, rtol=1e-12)
    np.testing.assert_allclose(design["strut_thickness_um"], 4.0, rtol=1e-12)  # halfway between 3 and 5


def test_bad_relations_get_one_line_errors(tmp_path):
    flat = tmp_path / "flat.csv"
    pd.DataFrame({"strut_modulus_mpa": [1.0, 5.0, 3.0], "strut_thickness_um": [2.0, 3.0, 4.0]}).to_csv(
        flat, index=False
    )
    cases = [
        ({"strut_thickness_um": {**EQ11_13, "range": [1.0, 3.0]}}, r"gives \d.* outside its range \[1.0, 3.0\]"),
        (
            {"strut_thickness_um": {"of": "strut_modulus_mpa", "relation": "table", "table_csv": str(flat)}},
            "not strictly monotone in 'strut_modulus_mpa'",
        ),
        (
            {
                "strut_thickness_um": {
                    "of": "strut_modulus_mpa",
                    "relation": "power",
                    "coefficient": 100.0,
                    "exponent": 1.0,
                }
            },
            "derived value .* of 'strut_thickness_um' is not a valid design",
        ),
        (
            {
                "strut_thickness_um": {
                    "of": "strut_modulus_mpa",
                    "relation": "power",
                    "coefficient": -1.0,
                    "exponent": 1.0,
                }
            },
            "must stay finite and positive",
        ),
        (
            {"strut_thickness_um": {"of": "pore_size_um", "relation": "power", "coefficient": 1.0, "exponent": 1.0}},
            "follows 'pore_size_um', which is not a design variable",
        ),
        ({"strut_modulus_mpa": EQ11_13}, "both a design variable and derived"),
        ({"strut_thickness_um": {"of": "strut_modulus_mpa", "relation": "power"}}, "needs coefficient, exponent"),
        (
            {"cell": {"of": "strut_modulus_mpa", "relation": "power", "coefficient": 1.0, "exponent": 1.0}},
            "'cell' is not a numeric cell-matrix key",
        ),
        (
            {"cell_count": {"of": "strut_modulus_mpa", "relation": "power", "coefficient": 10.0, "exponent": 1.0}},
            "'cell_count' takes whole numbers",
        ),
    ]
    for derived, match in cases:
        with pytest.raises(pl.InputError, match=match):
            config(derived=derived)
    with pytest.raises(pl.InputError, match="leaves the table"):
        table = tmp_path / "short.csv"
        pd.DataFrame({"strut_modulus_mpa": [3.0, 6.0], "strut_thickness_um": [3.0, 4.0]}).to_csv(table, index=False)
        config(
            derived={"strut_thickness_um": {"of": "strut_modulus_mpa", "relation": "table", "table_csv": str(table)}}
        )


def test_the_optimiser_searches_the_variable_and_reports_the_derived_key(tmp_path):
    cfg = config(trials=4, constraints={"strut_thickness_um": {"max": 6.0}})
    best = optimize(cfg, tmp_path)
    trials = pd.read_csv(tmp_path / "trials.csv")
    assert len(trials) == 4 and "strut_modulus_mpa" in trials and "strut_thickness_um" in trials
    expected = [
        derive(cfg.optimize.derived, {"strut_modulus_mpa": es}, cfg.base.model_dump())["strut_thickness_um"]
        for es in trials.strut_modulus_mpa
    ]
    np.testing.assert_allclose(trials.strut_thickness_um, expected, rtol=1e-12)
    # the derived thickness is constrained like a result: designs above 6 um are infeasible
    assert (trials.feasible == (trials.strut_thickness_um <= 6.0)).all()
    stored = json.loads((tmp_path / "best.json").read_text())
    assert set(stored["params"]) == {"strut_modulus_mpa"} and set(stored["derived"]) == {"strut_thickness_um"}
    assert best["trials"] == 4
