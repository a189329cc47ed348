"""Large-strain (corotational) compression of foams: the full specimen and the foam disc, linear-elastic
and neo-Hookean struts, and the imperfection a foam's short struts allow."""

import json

import numpy as np
import pytest

from pcslab.cli.compress import disc_template
from pcslab.cli.main import main
from pcslab.scaffold import build_model
from pcslab.studies.compression import CompressionConfig, compression

FOAM = {"cell": "voronoi", "regularity": 0.6, "seed": 1, "divisions": 2}
SPECIMENS = {"full": {"cells": 2}, "disc-full": {"diameter_mm": 0.5, "thickness_mm": 0.3}}


@pytest.fixture(scope="module", params=list(SPECIMENS))
def foam(request):
    keys = SPECIMENS[request.param]
    cfg = CompressionConfig(**FOAM, specimen=request.param, **keys)
    model = build_model(disc_template(cfg) if request.param != "full" else cfg)
    return request.param, model, {k: v for k, v in keys.items() if k != "cells"}


def test_at_small_strain_the_corotational_foam_is_the_linear_one(foam):
    # the corotational initial slope falls below the linear E* in proportion to the strain it is
    # measured over (a foam softens at first order: 2.9 % at 0.2 % strain on the 2^3 foam, against
    # under 0.5 % for Kelvin, tests/test_crush.py), so it meets the linear one as the strain goes to 0
    specimen, model, disc = foam
    linear = compression(model, specimen, "rough", strain=2e-4, steps=1, **disc).E_star_Pa
    deficit = [
        1
        - compression(model, specimen, "rough", strain=eps, steps=2, formulation="corotational", **disc).E_star_Pa
        / linear
        for eps in (2e-4, 2e-5)
    ]
    assert 0 < deficit[1] < 1e-3
    np.testing.assert_allclose(deficit[0] / deficit[1], 10.0, rtol=0.05)  # first order in the strain


@pytest.mark.slow
@pytest.mark.parametrize("material", ["linear-elastic", "neo-hookean"])
def test_a_foam_is_crushed_to_20_percent(foam, material):
    # 2-5 s each here: a 2^3-cell foam and a 0.5 mm x 0.3 mm foam disc, two elements per strut
    specimen, model, disc = foam
    r = compression(
        model, specimen, "rough", strain=0.2, steps=8, formulation="corotational", material=material, **disc
    )
    assert r.success and r.strain[-1] == pytest.approx(0.2)
    assert np.all(np.isfinite(r.stress_Pa)) and r.stress_Pa[-1] > 0
    assert r.specimen_facts  # the specimen's facts reach the summary in large strain too


def test_a_foam_crush_from_the_command_line_reports_the_disc(tmp_path):
    args = [
        "compress",
        *(f"--{k.replace('_', '-')}={v}" for k, v in FOAM.items()),
        "--specimen",
        "disc-full",
        "--diameter-mm",
        "0.5",
        "--thickness-mm",
        "0.3",
        "--formulation",
        "corotational",
        "--material",
        "neo-hookean",
        "--strain",
        "0.02",
        "--steps",
        "2",
        "--no-plot",
        "--out",
        str(tmp_path / "c"),
    ]
    assert main(args) == 0
    s = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert s["cells"] == [4, 2, 4] and s["struts"] > 0 and s["max_strain_reached"] == pytest.approx(0.02)


def test_the_imperfection_refusal_names_the_merge_fraction_that_allows_it(tmp_path, capsys):
    # struts shorter than merge_fraction of the mean are merged (geometry.voronoi): at 0.01 this
    # foam's shortest strut is 0.69 um, which a 0.5 um imperfection would fold; 0.04 allows it
    args = [
        "compress",
        *(f"--{k.replace('_', '-')}={v}" for k, v in FOAM.items()),
        "--cells",
        "3",
        "--formulation",
        "corotational",
        "--imperfection-um",
        "0.5",
        "--strain",
        "0.01",
        "--steps",
        "1",
        "--no-plot",
    ]
    assert main([*args, "--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err.strip()
    assert "give at most 0.172 um, or merge_fraction 0.04 or more" in err and len(err.splitlines()) == 1
    assert main([*args, "--merge-fraction", "0.04", "--out", str(tmp_path / "b")]) == 0
