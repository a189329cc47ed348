"""Strut thickness from a target relative density (pcslab.thickness): the key relative_density_target,
resolved on each lattice as built, in every command, sweeps and optimisations."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from pcslab.cli.main import main
from pcslab.geometry.density import periodic_relative_density, relative_density, relative_density_eq13
from pcslab.io.config import build_config
from pcslab.scaffold import ScaffoldConfig, build_lattice, build_model
from pcslab.thickness import strut_thickness

MEASURES = {
    "periodic": lambda lat, t: periodic_relative_density(lat, t),
    "exact": lambda lat, t: relative_density(lat, t),
    "eq13": lambda lat, t: relative_density_eq13(lat.pore_size_um, t),
}

LATTICES = {
    "kelvin": {"cells": 3},
    "cubic": {"cell": "cubic", "cells": 3},
    "voronoi": {"cell": "voronoi", "regularity": 0.6, "cells": 2, "seed": 1},
}


@pytest.mark.parametrize(
    "name, definition", [(n, d) for n in LATTICES for d in ("periodic", "exact")] + [("kelvin", "eq13")]
)
def test_the_resolved_thickness_gives_the_target_back(name, definition):
    cfg = ScaffoldConfig(**LATTICES[name], relative_density_target=0.01, relative_density_definition=definition)
    lat = build_lattice(cfg)
    t = strut_thickness(cfg, lat)
    np.testing.assert_allclose(MEASURES[definition](lat, t), 0.01, rtol=1e-12)
    model = build_model(cfg)  # the section the model is built with is the resolved one
    assert model.section.diameter_um == pytest.approx(t, rel=1e-15)


@pytest.mark.parametrize("cells", [1, 3, (2, 3, 4)])
def test_kelvin_periodic_thickness_is_the_closed_form(cells):
    # density.py: a periodic Kelvin lattice has rho = (3 pi / sqrt 2) (t / Ps)^2, for any cell count
    rho, ps = 0.006, 110.0
    t = strut_thickness(
        ScaffoldConfig(pore_size_um=ps, cells=cells, relative_density_target=rho),
        build_lattice(ScaffoldConfig(pore_size_um=ps, cells=cells, relative_density_target=rho)),
    )
    np.testing.assert_allclose(t, ps * math.sqrt(rho * math.sqrt(2) / (3 * math.pi)), rtol=1e-12)


def test_each_foam_gets_its_own_thickness():
    # a foam's struts differ from seed to seed, so the thickness that meets the density does too
    a, b = (
        ScaffoldConfig(cell="voronoi", regularity=0.5, cells=2, seed=s, relative_density_target=0.01) for s in (1, 2)
    )
    ta, tb = strut_thickness(a, build_lattice(a)), strut_thickness(b, build_lattice(b))
    assert ta != tb and ta == pytest.approx(tb, rel=0.1)


def test_a_dumped_config_reads_back_the_same():
    cfg = ScaffoldConfig(
        cell="voronoi", regularity=0.6, cells=2, relative_density_target=0.02, relative_density_definition="exact"
    )
    assert ScaffoldConfig(**cfg.model_dump()) == cfg
    assert cfg.strut_thickness_um == 3.0  # the default, unused: the lattice's facts hold the resolved one


def test_the_facts_travel_with_what_is_cut_from_the_lattice():
    from pcslab.geometry.lattice import largest_part

    cfg = ScaffoldConfig(cell="voronoi", regularity=0.7, cells=3, seed=2, relative_density_target=0.01)
    lat = build_lattice(cfg)
    part, removed = largest_part(lat)
    assert removed > 0  # this foam has edge islands (tests/test_voronoi.py)
    assert strut_thickness(cfg, part) == lat.facts["strut_thickness_um"]


def summary(path):
    return json.loads((path / "summary.json").read_text())


def test_every_summary_reports_the_thickness_and_where_it_came_from(tmp_path):
    flags = ["--relative-density-target", "0.01", "--cells", "2", "--no-plot"]
    assert main(["lattice", *flags, "--out", str(tmp_path / "l")]) == 0
    assert main(["compress", *flags, "--specimen", "periodic", "--out", str(tmp_path / "c")]) == 0
    assert main(["size-effect", "--relative-density-target", "0.01", "--sizes", "2", "--out", str(tmp_path / "s")]) == 0
    t = 150.0 * math.sqrt(0.01 * math.sqrt(2) / (3 * math.pi))
    for name in "lcs":
        s = summary(tmp_path / name)
        assert s["strut_thickness_um"] == pytest.approx(t, rel=1e-12)
        assert s["relative_density_target"] == 0.01 and s["relative_density_definition"] == "periodic"
    assert summary(tmp_path / "l")["relative_density_periodic"] == pytest.approx(0.01, rel=1e-12)
    assert summary(tmp_path / "c")["relative_density"] == pytest.approx(0.01, rel=1e-12)  # the periodic specimen's
    assert summary(tmp_path / "s")["rows"][0]["strut_thickness_um"] == pytest.approx(t, rel=1e-12)


def test_the_cell_study_reports_the_resolved_thickness():
    from pcslab.studies.cells import CellsConfig, CellStudy

    cfg = CellsConfig(
        cells=3,
        cell_count=10,
        cell_space_radius_um=150.0,
        relative_density_target=0.01,
        relative_density_definition="exact",
    )
    study = CellStudy(cfg)
    s = study.run(seeds=(1,))[0].summary
    assert s["relative_density"] == pytest.approx(0.01, rel=1e-12)  # exact: of this 3^3 box
    assert s["strut_thickness_um"] == pytest.approx(study.model.section.diameter_um, rel=1e-15)


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            ["--strut-thickness-um", "2.5", "--relative-density-target", "0.01"],
            "give strut_thickness_um (2.5) or relative_density_target (0.01), not both",
        ),
        (["--relative-density-definition", "exact"], "relative_density_definition ('exact') says how"),
        (
            ["--cell", "cubic", "--relative-density-target", "0.01", "--relative-density-definition", "eq13"],
            "does not apply to cell 'cubic': use 'periodic' or 'exact'",
        ),
        (
            [
                "--cell",
                "voronoi",
                "--regularity",
                "0.5",
                "--cells",
                "2",
                "--relative-density-target",
                "0.01",
                "--relative-density-definition",
                "eq13",
            ],
            "does not apply to cell 'voronoi'",
        ),
        (["--relative-density-target", "1.5"], "relative_density_target: Input should be less than 1 (got 1.5)"),
        (["--relative-density-target", "0"], "relative_density_target: Input should be greater than 0 (got 0.0)"),
        (
            ["--relative-density-target", "0.9", "--cells", "2"],
            "relative_density_target 0.9 (periodic): strut thickness",
        ),
        (
            [
                "--relative-density-target",
                "0.01",
                "--specimen",
                "disc-full",
                "--diameter-mm",
                "1",
                "--thickness-mm",
                "0.3",
                "--relative-density-definition",
                "exact",
            ],
            "a disc is not: use 'periodic'",
        ),
        (
            ["--relative-density-target", "0.01", "--section", "pipe", "--inner-diameter-um", "1"],
            "gives the diameter of solid struts; for section 'pipe'",
        ),
    ],
)
def test_bad_density_keys_are_refused_in_one_line(tmp_path, capsys, argv, message):
    assert main(["compress", *argv, "--no-plot", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_size_effect_refuses_each_size_its_own_thickness(tmp_path, capsys):
    argv = [
        "size-effect",
        "--relative-density-target",
        "0.01",
        "--relative-density-definition",
        "exact",
        "--sizes",
        "2",
        "--out",
        str(tmp_path / "o"),
    ]
    assert main(argv) == 2 and "would give every size its own strut thickness" in capsys.readouterr().err


def test_an_imported_lattice_takes_the_exact_definition(tmp_path):
    from pcslab.geometry.importers.tables import write_tables
    from pcslab.geometry.lattice import kelvin_lattice

    write_tables(kelvin_lattice(150.0, 2), tmp_path / "k")
    cfg = ScaffoldConfig(lattice_file=str(tmp_path / "k"), relative_density_target=0.01)
    imported = build_lattice(cfg)
    assert imported.facts["relative_density_definition"] == "exact"
    np.testing.assert_allclose(relative_density(imported, strut_thickness(cfg, imported)), 0.01, rtol=1e-12)
    with pytest.raises(Exception, match="an imported lattice has none: use 'exact'"):
        build_config(
            ScaffoldConfig,
            {
                "lattice_file": str(tmp_path / "k"),
                "relative_density_target": 0.01,
                "relative_density_definition": "periodic",
            },
        )


def test_relative_density_target_is_a_sweep_variable(tmp_path):
    from pcslab.studies.sweep import SweepConfig, sweep

    base = {"cells": 3, "cell_count": 20, "cell_space_radius_um": 150.0}
    cfg = build_config(
        SweepConfig,
        {
            "base": base,
            "sweep": {
                "replicates": 1,
                "seed": 5,
                "include_base": False,
                "variables": {"relative_density_target": [0.005, 0.02]},
            },
        },
    )
    r = sweep(cfg, tmp_path, workers=1)["results"]
    assert (r.status == "ok").all() and len(r) == 2
    np.testing.assert_allclose(r.relative_density_periodic, [0.005, 0.02], rtol=1e-12)
    np.testing.assert_allclose(r.strut_thickness_um.iloc[1] / r.strut_thickness_um.iloc[0], 2.0, rtol=1e-12)
    assert r.k_ce_median_N_per_m.iloc[1] > r.k_ce_median_N_per_m.iloc[0]  # thicker struts, stiffer scaffold


def test_relative_density_target_is_a_design_variable(tmp_path):
    from pcslab.studies.optimize import OptimizeConfig, optimize

    base = {"cells": 3, "cell_count": 20, "cell_space_radius_um": 150.0}
    cfg = build_config(
        OptimizeConfig,
        {
            "base": base,
            "optimize": {
                "trials": 2,
                "replicates": 1,
                "seed": 2,
                "minimize": ["percent_area_contraction"],
                "variables": {"relative_density_target": [0.005, 0.02]},
            },
        },
    )
    optimize(cfg, tmp_path)
    trials = pd.read_csv(tmp_path / "trials.csv")
    assert (trials.state == "COMPLETE").all() and trials.relative_density_target.between(0.005, 0.02).all()


@pytest.mark.parametrize("cell", [["--cell", "kelvin"], ["--cell", "voronoi", "--regularity", "0.6", "--seed", "1"]])
def test_a_disc_is_cut_from_material_of_the_target_density(tmp_path, cell):
    # the tiling's period, or the foam generated over the disc's box, meets the target; the disc's
    # summary reports the density of that material
    args = [
        "compress",
        *cell,
        "--specimen",
        "disc-full",
        "--diameter-mm",
        "0.5",
        "--thickness-mm",
        "0.3",
        "--relative-density-target",
        "0.01",
        "--no-plot",
        "--out",
        str(tmp_path / "d"),
    ]
    assert main(args) == 0
    s = summary(tmp_path / "d")
    assert s["relative_density"] == pytest.approx(0.01, rel=1e-12) and s["relative_density_definition"] == "periodic"
    assert s["strut_thickness_um"] == pytest.approx(s["lattice"]["strut_thickness_um"], rel=1e-15)


def test_the_cells_command_takes_the_target(tmp_path):
    args = [
        "cells",
        "--cells",
        "3",
        "--cell-count",
        "10",
        "--cell-space-radius-um",
        "150",
        "--relative-density-target",
        "0.01",
        "--no-plot",
        "--out",
        str(tmp_path / "c"),
    ]
    assert main(args) == 0
    s = summary(tmp_path / "c")
    assert s["relative_density_periodic"] == pytest.approx(0.01, rel=1e-12) and s["relative_density_target"] == 0.01
