"""Compression at large strain: curve landmarks, imperfections, and a small corotational crush."""

import json

import numpy as np
import pytest

import pcslab as pl
from pcslab.fem.paths import END_WARNING_OVER_BETA
from pcslab.geometry.imperfections import imperfect_lattice
from pcslab.studies.compression import DEFAULT_STABILISATION, compression
from pcslab.studies.curves import curve_landmarks


def test_landmarks_of_a_bilinear_curve():
    # E* = 100 Pa up to 0.1, then a plateau of slope 20 Pa: the lines meet at (0.1, 10 Pa)
    s = np.linspace(0, 0.6, 61)
    t = np.where(s <= 0.1, 100 * s, 10 + 20 * (s - 0.1))
    lm = curve_landmarks(s, t)
    np.testing.assert_allclose(lm.E_star_Pa, 100, rtol=1e-12)
    np.testing.assert_allclose(lm.plateau_modulus_Pa, 20, rtol=1e-12)
    np.testing.assert_allclose(lm.plateau_r2, 1.0, rtol=1e-12)
    np.testing.assert_allclose([lm.buckling_strain, lm.buckling_stress_Pa], [0.1, 10.0], rtol=1e-10)
    short = curve_landmarks(s[:10], t[:10])  # never reached the plateau: no landmarks made up
    assert np.isnan(short.plateau_modulus_Pa) and np.isnan(short.buckling_strain)


def test_imperfection_moves_inner_vertices_only():
    lat = pl.kelvin_lattice(100.0, 2)
    a = imperfect_lattice(lat, 0.5, seed=3)
    b = imperfect_lattice(lat, 0.5, seed=3)
    np.testing.assert_array_equal(a.vertices, b.vertices)  # seeded
    moved = np.linalg.norm(a.vertices - lat.vertices, axis=1)
    assert moved.max() <= 0.5 + 1e-12 and (moved > 0).any()
    np.testing.assert_allclose(a.bounds_um, lat.bounds_um, atol=1e-12)  # faces stay flat
    lo, hi = lat.bounds_um
    on = (np.abs(lat.vertices - lo) < 1e-9) | (np.abs(lat.vertices - hi) < 1e-9)
    np.testing.assert_array_equal(a.vertices[on], lat.vertices[on])  # no move normal to a face
    assert (a.vertices[~on] != lat.vertices[~on]).all()  # every other coordinate moves
    # cubic cells have nearly all vertices on faces: they move within them, so columns get kinks
    cube = pl.lattice("cubic", 96.0, 2)
    kinked = imperfect_lattice(cube, 0.5, seed=1)
    assert (np.linalg.norm(kinked.vertices - cube.vertices, axis=1) > 0).sum() > 0.9 * len(cube.vertices) - 8
    with pytest.raises(pl.InputError, match="must not be negative"):
        imperfect_lattice(lat, -1.0)
    with pytest.raises(pl.InputError, match="more than a quarter of the shortest strut"):
        imperfect_lattice(lat, 20.0)


@pytest.mark.slow
def test_corotational_crush_of_a_small_kelvin_corner(tmp_path):
    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(110.0, 2), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28, 0.3)
    )
    # small strain, perfect lattice: the linear answer
    linear = compression(model, "eighth", "rough", strain=0.002, steps=1)
    small = compression(model, "eighth", "rough", strain=0.002, steps=2, formulation="corotational")
    np.testing.assert_allclose(small.E_star_Pa, linear.E_star_Pa, rtol=5e-3)
    big = compression(
        model,
        "eighth",
        "rough",
        strain=0.5,
        steps=25,
        formulation="corotational",
        imperfection_um=0.3,
        seed=1,
        snapshot_every=5,
        snapshot_dir=tmp_path,
    )
    assert big.success and big.strain[-1] == pytest.approx(0.5)
    lm = big.landmarks
    assert 0 < lm["plateau_modulus_Pa"] < big.E_star_Pa and lm["plateau_r2"] > 0.9
    assert 0 < lm["buckling_strain"] < 0.5
    assert (tmp_path / "compression.pvd").exists() and len(big.snapshots) >= 2


def test_compress_cli_corotational(tmp_path):
    from pcslab.cli.main import main

    out = tmp_path / "c"
    rc = main(
        [
            "compress",
            "--cell",
            "cubic",
            "--pore-size-um",
            "96",
            "--strut-thickness-um",
            "2.55",
            "--strut-modulus-mpa",
            "5.28",
            "--cells",
            "2",
            "--divisions",
            "2",
            "--specimen",
            "eighth",
            "--formulation",
            "corotational",
            "--imperfection-um",
            "0.2",
            "--strain",
            "0.05",
            "--steps",
            "10",
            "--out",
            str(out),
            "--no-plot",
        ]
    )
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    for key in (
        "E_star_Pa",
        "plateau_modulus_Pa",
        "buckling_stress_Pa",
        "buckling_strain",
        "plateau_r2",
        "max_strain_reached",
        "plate_contact_nodes",
        "max_plate_penetration_um",
        "first_contact_strain",
    ):
        assert key in s
    assert s["max_strain_reached"] == pytest.approx(0.05)
    assert s["plate_contact_nodes"] == 0 and s["max_plate_penetration_um"] == 0.0  # no node reached the plate
    rc = main(["compress", "--material", "neo-hookean", "--cells", "2", "--out", str(tmp_path / "x")])
    assert rc == 2  # neo-Hookean struts need the corotational formulation


@pytest.mark.slow
def test_cubic_columns_buckle_at_their_euler_strain_and_then_carry_the_critical_load():
    # thesis 3.1.2 (Table 3.5): the cubic Ps = 96 um lattice's vertical struts are columns; the first
    # bifurcation lies between the pinned and clamped Euler strains of one strut,
    # pi^2 I / (A L^2) x (1, 4) with I / A = t^2 / 16, and past it the plate force stays near the
    # critical load (flat post-buckling of an Euler column: P = P_cr (1 + O(w^2)))
    t, L = 2.55, 96.0
    model = pl.Model(
        pl.mesh_lattice(pl.lattice("cubic", 96.0, 4), 4), pl.CircularSection(t), pl.LinearElastic(5.28, 0.3)
    )
    linear = compression(model, "eighth", "rough", strain=0.001, steps=1)
    r = compression(
        model, "eighth", "rough", strain=0.05, steps=10, formulation="corotational", imperfection_um=0.5, seed=1
    )
    assert r.success and r.strain[-1] == pytest.approx(0.05)
    euler = np.pi**2 * t**2 / 16 / L**2
    assert euler < r.bifurcation_strain < 4 * euler
    np.testing.assert_allclose(r.E_star_Pa, linear.E_star_Pa, rtol=0.02)  # before buckling: linear
    critical = r.E_star_Pa * r.bifurcation_strain
    np.testing.assert_allclose(np.interp(2 * r.bifurcation_strain, r.strain, r.stress_Pa), critical, rtol=0.1)
    assert r.stress_Pa[-1] < 0.1 * r.E_star_Pa * 0.05  # collapsed: far below the linear line
    assert r.stabilisation_energy_ratio < 0.01


@pytest.mark.slow
def test_kelvin_corner_reaches_80_percent_strain():
    # the target strain on a 4^3 Kelvin Ps = 110 um lattice: it gets there (a static step
    # that fails is carried by the viscous stabilisation, which costs under 5 % of the plate's
    # work: 0.1 % with struts passing through the plate, 3.7 % now that the layer under it is
    # crushed against it and nodes stick to it and come off it at limit points, beyond 0.75
    # strain), and E* before buckling is the linear solver's on the same imperfect corner
    from pcslab.studies.compression import eighth_specimen, plate_supports

    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(110.0, 4), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28, 0.3)
    )
    # struts pass through one another here (contact=False): the stepping and arc length are checked
    # on the strut network alone; with contact, test_strut_contact_crush_to_90_percent
    common = {"steps": 80, "formulation": "corotational", "imperfection_um": 0.5, "seed": 1, "contact": False}
    r = compression(model, "eighth", "rough", strain=0.8, **common)
    assert r.success and r.strain[-1] == pytest.approx(0.8)
    assert r.stabilisation_energy_ratio < 0.05
    assert r.max_plate_penetration_um < 1e-3 and r.first_contact_strain < 0.5  # docs/validation.md
    spec = eighth_specimen(model, "y", imperfection_um=0.5, seed=1)
    delta = 1e-3 * spec.height_um
    reactions = pl.LinearSystem(spec.model, plate_supports(spec, "rough", delta)).solve().reactions
    linear_E = -reactions[spec.top, 1].sum() / spec.area_um2 / 1e-3 * 1e6
    np.testing.assert_allclose(r.E_star_Pa, linear_E, rtol=0.01)
    lm = r.landmarks
    assert 0.2 * r.E_star_Pa < lm["plateau_modulus_Pa"] < 0.6 * r.E_star_Pa and lm["plateau_r2"] > 0.98
    assert 0.05 < lm["buckling_strain"] < 0.2
    # its end is a stabilised step with a strut still snapping: it holds 0.058 of the largest plate
    # reaction in viscous forces at the worst dof (measured), 58 times beta, and says so
    # (docs/benchmarks.md: on the 6^3 corner a third of beta moved the last stress by 1.5-4.7 %)
    assert r.end_out_of_balance > END_WARNING_OVER_BETA * DEFAULT_STABILISATION
    assert "with stabilisation 0.000333333 (now 0.001)" in r.stabilisation_warning
    assert r.summary()["stabilisation_warning"] == r.stabilisation_warning
    # the arc-length method follows the snap-backs instead (the plate moves back at times) and
    # gives the same curve: plateau, buckling point and final stress within 2 %
    arc = compression(model, "eighth", "rough", strain=0.8, arc_length=True, **common)
    assert arc.success and arc.strain[-1] == pytest.approx(0.8)
    assert (np.diff(arc.strain) < 0).any()
    for key in ("plateau_modulus_Pa", "buckling_strain", "buckling_stress_Pa"):
        np.testing.assert_allclose(arc.landmarks[key], lm[key], rtol=0.02)
    np.testing.assert_allclose(arc.stress_Pa[-1], r.stress_Pa[-1], rtol=0.02)


# --- large-strain defaults (issue 16): what a corotational run takes where no value is given ---------


def test_corotational_runs_take_large_strain_defaults_where_none_is_given():
    from pcslab.studies.compression import LARGE_STRAIN_IMPERFECTION_PER_PORE, CompressionConfig

    cfg = CompressionConfig(formulation="corotational", pore_size_um=110.0)
    # 0.5 um at Ps 110 um: the imperfection of docs/benchmarks.md's crush
    # strut contact from strain 0.5 on (CONTACT_FROM_STRAIN): off at the default 0.05
    assert cfg.large_strain_defaults == {"divisions": 2, "imperfection_um": 0.5, "steps": 80, "contact": False}
    assert (cfg.divisions, cfg.imperfection_um, cfg.steps) == (2, 0.5, 80)
    deep = CompressionConfig(formulation="corotational", pore_size_um=110.0, strain=0.8)
    assert deep.large_strain_defaults["contact"] is True and deep.contact is True
    assert LARGE_STRAIN_IMPERFECTION_PER_PORE * 220.0 == pytest.approx(1.0, rel=1e-12)
    given = CompressionConfig(formulation="corotational", divisions=1, imperfection_um=0.0, steps=10, contact=False)
    assert given.large_strain_defaults == {} and (given.divisions, given.imperfection_um, given.steps) == (1, 0.0, 10)
    foam = CompressionConfig(formulation="corotational", cell="voronoi", regularity=0.5)
    assert foam.large_strain_defaults == {"divisions": 2, "steps": 80, "contact": False}  # its own irregularity
    disc = CompressionConfig(formulation="corotational", specimen="disc-full", diameter_mm=0.5, thickness_mm=0.4)
    assert disc.large_strain_defaults == {"divisions": 2, "steps": 80, "contact": False}  # no imperfection yet
    linear = CompressionConfig()
    assert linear.large_strain_defaults == {} and (linear.divisions, linear.imperfection_um, linear.steps) == (
        1,
        0.0,
        10,
    )


def test_compress_reports_the_large_strain_defaults(tmp_path, capsys):
    from pcslab.cli.main import main

    out = tmp_path / "d"
    argv = ["compress", "--formulation", "corotational", "--cells", "2", "--specimen", "eighth", "--strain", "0.02"]
    assert main([*argv, "--out", str(out), "--no-plot"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["large_strain_defaults"] == {
        "divisions": 2,
        "imperfection_um": pytest.approx(150 / 220, abs=1e-4),
        "steps": 80,
        "contact": False,
    }
    assert s["config"]["divisions"] == 2 and s["max_strain_reached"] == pytest.approx(0.02)
    assert s["strut_contact"] is False
    printed = " ".join(capsys.readouterr().out.split())
    assert "large-strain defaults: 2 elements per strut (--divisions)" in printed and "seed 0" in printed


def test_a_run_that_stops_says_what_to_change(tmp_path, capsys):
    """Found on the way (issue 16): a perfect 4^3 corner of one-element struts without stabilisation stops
    near 0.77 strain of 0.8; the run keeps its curve and names the flags, with values, that go further."""
    from pcslab.cli.main import main

    out = tmp_path / "stop"
    argv = ["compress", "--formulation", "corotational", "--strain", "0.8", "--cells", "4", "--specimen", "eighth"]
    argv += ["--pore-size-um", "110", "--divisions", "1", "--imperfection-um", "0", "--stabilisation", "0"]
    assert main([*argv, "--out", str(out), "--no-plot"]) == 0  # the curve so far is a result
    s = json.loads((out / "summary.json").read_text())
    assert not s["success"] and 0.5 < s["max_strain_reached"] < 0.8
    for advice in ("--stabilisation 0.001", "--divisions 2", "--imperfection-um 0.5", "--arc-length"):
        assert advice in s["message"], advice
    printed = " ".join(capsys.readouterr().out.split())
    assert f"stopped at strain {s['max_strain_reached']:.3g} of 0.8" in printed
    curve = np.loadtxt(out / "curve.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(curve[-1, 0], s["max_strain_reached"], rtol=1e-12)  # kept up to where it stopped
    # the advice works: with the defaults of a corotational run (2 elements, imperfection, stabilisation) it goes on
    argv = ["compress", "--formulation", "corotational", "--strain", "0.8", "--cells", "4", "--specimen", "eighth"]
    assert main([*argv, "--pore-size-um", "110", "--out", str(tmp_path / "go"), "--no-plot"]) == 0
    assert json.loads((tmp_path / "go" / "summary.json").read_text())["max_strain_reached"] == pytest.approx(0.8)
