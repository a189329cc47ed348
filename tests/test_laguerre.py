"""Periodic Laguerre foams (issue 15, item 2): the power diagram, its cell volumes, the weight fit to a
target pore-size distribution, configs and CLI, and the pipeline downstream."""

import json
import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull, cKDTree

import pcslab as pl
from pcslab.cli.main import main
from pcslab.errors import InputError
from pcslab.geometry.laguerre import (
    LAGUERRE_STREAM,
    VOLUME_RTOL,
    equivalent_diameters,
    fit_weights,
    laguerre_foam,
    laguerre_lattice,
    moments,
    pore_size_distribution,
)
from pcslab.geometry.seeds import bcc_seeds, regular_seeds, rsa_spheres
from pcslab.geometry.voronoi import FOAM_STREAM, foam_lattice, periodic_dual, periodic_foam, periodic_voronoi
from pcslab.studies.compression import compression
from pcslab.studies.periodic import periodic_properties
from tests.output_helpers import axis_labels

PS = 110.0
SECTION = pl.CircularSection(3.0)
MATERIAL = pl.LinearElastic(5.0, 0.3)


def model_of(lattice):
    return pl.Model(pl.mesh_lattice(lattice, 1), SECTION, MATERIAL)


def torus_match(a, b, size):
    """Distance from each point of ``a`` to the nearest of ``b`` on the torus, and which it is."""
    return cKDTree(np.mod(b, size), boxsize=size).query(np.mod(a, size))


def exact(lag: "pl.laguerre_foam"):
    """The foam's tessellation with nothing merged (vertices one only to 1e-12 of the box)."""
    foam = lag.foam
    return periodic_foam(foam.seeds, foam.size_um, foam.weights_um2, 0.0, tolerance_um=1e-12 * foam.size_um.max())


@pytest.fixture(scope="module")
def lognormal_foam():
    # the case: mean 110 um, SD 30 um, 6^3 Kelvin-sized cells (333 seeds)
    return laguerre_foam(110.0, 30.0, "lognormal", cells=6, seed=3)


# -- the power diagram --------------------------------------------------------------------------


def test_equal_weights_give_the_voronoi_foam():
    # the reference is the Voronoi foam of the same seeds (Delaunay, not the lifted hull): equal
    # weights, any value, give the same vertices, edges, faces and cell volumes
    seeds = regular_seeds((3, 3, 3), PS, 0.5, np.random.default_rng(7))
    size, tol = np.full(3, 3 * PS), 1e-9 * 3 * PS
    voronoi = periodic_voronoi(seeds, size, tolerance_um=tol)
    power = periodic_foam(seeds, size, np.full(len(seeds), 123.0), tolerance_um=tol)
    assert len(power.vertices) == len(voronoi.vertices) and len(power.edges) == len(voronoi.edges)
    distance, match = torus_match(power.vertices, voronoi.vertices, size)
    np.testing.assert_allclose(distance, 0.0, atol=1e-9 * PS)  # vertices to 1e-9 of the pore size
    ours = {tuple(sorted(e)) for e in match[power.edges]}
    assert ours == {tuple(sorted(e)) for e in voronoi.edges}
    np.testing.assert_allclose(np.sort(power.edge_lengths_um), np.sort(voronoi.edge_lengths_um), rtol=0, atol=1e-9 * PS)
    np.testing.assert_array_equal(power.faces_per_cell, voronoi.faces_per_cell)
    np.testing.assert_allclose(power.cell_volumes_um3, voronoi.cell_volumes_um3, rtol=1e-9)
    # and the lattices cut from them: the same struts
    a, b = foam_lattice(power, "laguerre", PS, {}), foam_lattice(voronoi, "voronoi", PS, {})
    np.testing.assert_allclose(a.vertices, b.vertices, rtol=0, atol=1e-9 * PS)
    np.testing.assert_array_equal(a.struts, b.struts)


def test_equal_weights_on_bcc_seeds_give_the_kelvin_lattice():
    # BCC seeds' Voronoi cells are Kelvin's truncated octahedra (reference: the Kelvin tiling)
    foam = periodic_foam(bcc_seeds((2, 2, 2), PS), 2 * PS, np.zeros(16), tolerance_um=1e-6 * PS)
    lat, kelvin = foam_lattice(foam, "laguerre", PS, {}), pl.kelvin_lattice(PS, 2)
    distance, match = cKDTree(kelvin.vertices).query(lat.vertices)
    np.testing.assert_allclose(distance, 0.0, atol=1e-9 * PS)
    assert lat.n_vertices == kelvin.n_vertices and len(np.unique(match)) == kelvin.n_vertices
    np.testing.assert_array_equal(np.unique(np.sort(match[lat.struts], axis=1), axis=0), kelvin.struts)
    np.testing.assert_allclose(foam.cell_volumes_um3, PS**3 / 2, rtol=1e-12)  # two cells per pitch^3


@pytest.mark.parametrize("kind", ["lognormal", "gamma"])
def test_laguerre_foam_obeys_plateau_and_euler(kind):
    # the tessellation itself (nothing merged): every vertex joins 4 edges (Plateau's laws), V - E +
    # F - C = 0 on the 3-torus, every seed has a cell, and the cells fill the box
    lag = laguerre_foam(110.0, 35.0, kind, cells=4, seed=1)
    foam = exact(lag)
    assert foam.merged_vertices == 0 and np.all(foam.degrees == 4) and foam.euler_characteristic == 0
    assert foam.n_cells == len(foam.seeds) and foam.faces_per_cell.min() >= 4
    box = float(np.prod(foam.size_um))
    np.testing.assert_allclose(foam.cell_volumes_um3.sum(), box, rtol=1e-9)


def test_cell_volumes_are_the_cells_convex_hulls():
    # independent reference: the volume of the convex hull of each cell's vertices (the power
    # centres of the tetrahedra at its seed), by qhull
    rng = np.random.default_rng(5)
    seeds = rng.random((60, 3)) * 300.0
    weights = rng.random(60) * 40.0**2
    dual = periodic_dual(seeds, np.full(3, 300.0), 1e-9, weights)
    volumes, _ = dual.cell_measures()
    np.testing.assert_allclose(volumes.sum(), 300.0**3, rtol=1e-9)
    for i in range(0, 60, 7):
        corners = dual.centres[np.any(dual.tetrahedra == i, axis=1)]
        if len(corners):
            np.testing.assert_allclose(volumes[i], ConvexHull(corners).volume, rtol=1e-9)
        else:
            assert volumes[i] == 0.0


def test_volume_derivatives_are_the_finite_differences():
    # dV_i/dw_j from face areas (the Laplacian) against central differences of the volumes
    rng = np.random.default_rng(2)
    seeds, size = rng.random((50, 3)) * 250.0, np.full(3, 250.0)
    weights = rng.random(50) * 30.0**2
    _, J = periodic_dual(seeds, size, 1e-9, weights).cell_measures()
    np.testing.assert_allclose(J.sum(axis=0), 0.0, atol=1e-9 * abs(J).max())  # volumes sum to the box
    for j in (0, 17, 33):
        dw = np.zeros(50)
        dw[j] = 1e-3 * 30.0**2
        up, _ = periodic_dual(seeds, size, 1e-9, weights + dw).cell_measures(jacobian=False)
        down, _ = periodic_dual(seeds, size, 1e-9, weights - dw).cell_measures(jacobian=False)
        # central differences err by O(dw^2) where the cells' faces keep their topology
        np.testing.assert_allclose(
            (up - down) / (2 * dw[j]), J[:, j].toarray().ravel(), rtol=0, atol=1e-5 * abs(J).max()
        )


def test_a_seed_can_lose_its_cell():
    # a power cell can be empty: a seed of weight far below its neighbours' has none; the foam is
    # still a tessellation of the torus by the other cells
    seeds = regular_seeds((3, 3, 3), PS, 0.5, np.random.default_rng(3))
    weights = np.zeros(len(seeds))
    weights[[4, 20]] = -((2 * PS) ** 2)
    foam = periodic_foam(seeds, 3 * PS, weights, tolerance_um=1e-12 * 3 * PS)
    assert foam.n_cells == len(seeds) - 2 and np.all(foam.faces_per_cell[[4, 20]] == 0)
    np.testing.assert_array_equal(foam.cell_volumes_um3[[4, 20]], 0.0)
    assert np.all(foam.degrees == 4) and foam.euler_characteristic == 0
    np.testing.assert_allclose(foam.cell_volumes_um3.sum(), (3 * PS) ** 3, rtol=1e-9)
    lat = foam_lattice(foam, "laguerre", PS, {})
    assert lat.n_struts > 0 and lat.facts["faces_per_cell_mean"] >= 4


# -- the target distribution --------------------------------------------------------------------


def test_lognormal_target_is_met(lognormal_foam):
    lag = lognormal_foam
    target = pore_size_distribution(110.0, 30.0, "lognormal")
    # the seeds fill the box at the target's mean cell volume: n = round(L^3 / E[pi D^3 / 6])
    L = 6 * 110.0
    assert len(lag.foam.seeds) == round(L**3 / (math.pi / 6 * target.moment(3)))
    # every cell's volume meets its target to the fit's tolerance, so the diameters are the sampled ones
    assert lag.fit.converged and lag.foam.n_cells == len(lag.foam.seeds)
    np.testing.assert_allclose(lag.foam.cell_volumes_um3, math.pi / 6 * lag.target_diameters_um**3, rtol=VOLUME_RTOL)
    np.testing.assert_allclose(lag.pore_diameters_um, equivalent_diameters(lag.foam.cell_volumes_um3), rtol=1e-15)
    # the achieved moments differ from the target by the stratified sample of 333 diameters alone
    # (its largest stratum draws the tail): over seeds 0-19 at most 0.23 % (mean) and 0.83 % (SD),
    # and skewness 0.82 +- 0.06 against the lognormal's 0.838; tolerances about three times that
    m = moments(lag.pore_diameters_um)
    np.testing.assert_allclose(m["mean_um"], 110.0, rtol=0.01)
    np.testing.assert_allclose(m["sd_um"], 30.0, rtol=0.03)
    np.testing.assert_allclose(m["skewness"], float(target.stats(moments="s")), atol=0.25)
    facts = lag.facts()
    assert facts["pore_diameter_sd_um"] == m["sd_um"] and facts["empty_cells"] == 0
    histogram = facts["pore_diameter_histogram"]
    assert sum(histogram["counts"]) == 333 and len(histogram["edges_um"]) == len(histogram["counts"]) + 1
    np.testing.assert_allclose(sum(histogram["target_counts"]), 333, rtol=0.01)  # 0.1-99.9 % of the target


def test_gamma_target_is_met():
    # gamma of mean 110 um, SD 30 um: over seeds 0-19 at most 0.46 % (mean) and 2.0 % (SD) off
    m = moments(laguerre_foam(110.0, 30.0, "gamma", cells=6, seed=0).pore_diameters_um)
    np.testing.assert_allclose(m["mean_um"], 110.0, rtol=0.015)
    np.testing.assert_allclose(m["sd_um"], 30.0, rtol=0.05)


def test_distributions_have_the_mean_and_sd_asked():
    for kind in ("lognormal", "gamma"):
        dist = pore_size_distribution(110.0, 30.0, kind)
        np.testing.assert_allclose([dist.mean(), dist.std()], [110.0, 30.0], rtol=1e-12)


def test_newton_converges_quadratically(lognormal_foam):
    errors = np.array(lognormal_foam.fit.errors)
    assert errors[-1] <= VOLUME_RTOL and lognormal_foam.fit.iterations <= 8
    tail = errors[-3:]  # the last steps: each error about the square of the one before (up to a constant)
    assert tail[2] < 1e-2 * tail[1] and tail[1] < tail[0]


def test_fit_weights_from_voronoi_cells():
    # from w = 0 (the Voronoi cells of RSA seeds) to cells of prescribed, unequal volumes
    rng = np.random.default_rng(4)
    size = np.full(3, 400.0)
    seeds = rsa_spheres(np.full(40, 25.0), size, rng)
    target = rng.uniform(0.5, 1.5, 40)
    target *= 400.0**3 / target.sum()
    fit = fit_weights(seeds, size, target)
    assert fit.converged
    np.testing.assert_allclose(fit.volumes_um3, target, rtol=VOLUME_RTOL)


def test_rsa_spheres_do_not_overlap_and_are_reproducible():
    radii = np.sort(np.random.default_rng(0).uniform(5.0, 30.0, 200))[::-1]
    a = rsa_spheres(radii, 400.0, np.random.default_rng(9))
    np.testing.assert_array_equal(a, rsa_spheres(radii, 400.0, np.random.default_rng(9)))
    tree = cKDTree(a, boxsize=400.0)
    pairs = tree.sparse_distance_matrix(tree, 60.0, output_type="ndarray")
    pairs = pairs[pairs["i"] < pairs["j"]]
    assert np.all(pairs["v"] >= radii[pairs["i"]] + radii[pairs["j"]])
    assert np.all((a >= 0) & (a < 400.0))


def test_seed_reproducibility():
    a, b = laguerre_lattice(110.0, 30.0, cells=3, seed=11), laguerre_lattice(110.0, 30.0, cells=3, seed=11)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.struts, b.struts)
    assert a.facts == b.facts and a.facts["seed"] == 11
    c = laguerre_lattice(110.0, 30.0, cells=3, seed=12)
    assert c.n_vertices != a.n_vertices or not np.array_equal(c.vertices, a.vertices)
    # an int seed is the stream [seed, LAGUERRE_STREAM], not the Voronoi foams' [seed, FOAM_STREAM]
    assert LAGUERRE_STREAM != FOAM_STREAM
    d = laguerre_lattice(110.0, 30.0, cells=3, seed=np.random.default_rng([11, LAGUERRE_STREAM]))
    np.testing.assert_array_equal(d.vertices, a.vertices)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: laguerre_foam(-110.0, 30.0), "pore_size_mean_um must be a positive number of um, got -110.0"),
        (lambda: laguerre_foam(0.0, 30.0), "pore_size_mean_um must be a positive number of um, got 0.0"),
        (lambda: laguerre_foam(110.0, 0.0), "pore_size_sd_um must be a positive number of um, got 0.0"),
        (lambda: laguerre_foam(110.0, -5.0), "pore_size_sd_um must be a positive number of um, got -5.0"),
        (
            lambda: laguerre_foam(110.0, 30.0, "weibull"),
            r"pore_size_distribution must be one of \['lognormal', 'gamma'\]",
        ),
        (lambda: laguerre_foam(110.0, 30.0, cells=1), r"at least 2 cells per axis, got \[1, 1, 1\]"),
        # lognormal: E[D^3] = M^3 (1 + S^2 / M^2)^3, so a box of 3^3 pitches M holds 27 / (pi / 6 * 8.438^3) cells
        (
            lambda: laguerre_foam(110.0, 300.0, cells=3),
            rf"a box of \[3, 3, 3\] cells holds {27 / (math.pi / 6 * (1 + (300 / 110) ** 2) ** 3):.3g} of them",
        ),
        # a heavy tail that a hundred-odd seeds cannot sample: the message says what was achieved
        (
            lambda: laguerre_foam(110.0, 110.0, cells=8, seed=1),
            (
                r"SD 110 um cannot be achieved: the Laguerre foam of \d+ seeds in \[8, 8, 8\] cells has equivalent pore "
                r"diameters of mean [\d.]+ um and SD [\d.]+ um, \d+% off \(more than 10%\)"
            ),
        ),
        (lambda: laguerre_foam(110.0, 30.0, seed=-1), "seed must be a non-negative integer"),
    ],
)
def test_bad_input(call, message):
    with pytest.raises(InputError, match=message):
        call()


# -- configs, CLI and the pipeline --------------------------------------------------------------


def test_pipeline_runs_on_a_laguerre_foam():
    model = model_of(laguerre_lattice(110.0, 30.0, cells=3, seed=2))
    periodic = periodic_properties(model)
    assert math.isfinite(periodic.E_star_Pa) and periodic.E_star_Pa > 0
    full = compression(model, "full", "rough", 0.01)
    assert math.isfinite(full.E_star_Pa) and full.E_star_Pa > 0


def test_cli_lattice_writes_the_pore_sizes(tmp_path, capsys, saved_figures):
    args = [
        "lattice",
        "--cell",
        "laguerre",
        "--pore-size-mean-um",
        "110",
        "--pore-size-sd-um",
        "30",
        "--pore-size-distribution",
        "lognormal",
        "--cells",
        "3",
        "--seed",
        "5",
    ]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--no-plot", "--out", str(tmp_path / "b")]) == 0
    a, b = (json.loads((tmp_path / d / "summary.json").read_text()) for d in "ab")
    assert (tmp_path / "a" / "pore_sizes.png").stat().st_size > 0 and not (tmp_path / "b" / "pore_sizes.png").exists()
    for key in ("vertices", "struts", "pore_diameter_mean_um", "pore_diameter_sd_um", "pore_diameter_skewness"):
        assert a[key] == b[key]  # same config and seed: the same lattice and numbers
    assert a["cell"] == "laguerre" and a["pore_size_um"] == 110.0 and a["pore_size_sd_um"] == 30.0
    assert "pore diameters: mean" in capsys.readouterr().out
    labels = axis_labels(saved_figures[-1])  # the histogram, drawn after the lattice picture
    assert labels == ["Equivalent pore diameter (um)", "Pores (-)"]


def test_cli_refuses_bad_laguerre_input(tmp_path, capsys):
    base = ["lattice", "--cell", "laguerre", "--cells", "3", "--no-plot", "--out", str(tmp_path / "x")]
    for bad, message in [
        (
            ["--pore-size-mean-um", "110", "--pore-size-sd-um", "-3"],
            ("pore_size_sd_um: Input should be greater than 0 (got -3.0)"),
        ),
        (
            ["--pore-size-mean-um", "0", "--pore-size-sd-um", "30"],
            ("pore_size_mean_um: Input should be greater than 0 (got 0.0)"),
        ),
        (["--pore-size-mean-um", "110"], "cell 'laguerre' needs pore_size_sd_um"),
        (
            ["--pore-size-mean-um", "110", "--pore-size-sd-um", "30", "--pore-size-um", "90"],
            "pore_size_um (90.0) sizes the other cells; cell 'laguerre' takes pore_size_mean_um",
        ),
        (
            ["--pore-size-mean-um", "110", "--pore-size-sd-um", "30", "--regularity", "0.5"],
            "regularity (0.5) is for cell 'voronoi', but the cell is 'laguerre'",
        ),
        (
            ["--pore-size-mean-um", "110", "--pore-size-sd-um", "300"],  # as in test_bad_input
            f"cells holds {27 / (math.pi / 6 * (1 + (300 / 110) ** 2) ** 3):.3g} of them",
        ),
    ]:
        assert main([*base, *bad]) == 2
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1, err
    rc = main(["lattice", "--pore-size-sd-um", "30", "--out", str(tmp_path / "y")])
    err = capsys.readouterr().err
    assert rc == 2 and "pore_size_sd_um (30.0) is for cell 'laguerre', but the cell is 'kelvin'" in err


def test_config_builds_a_laguerre_foam():
    from pcslab.studies.cells import CellsConfig

    cfg = CellsConfig(cell="laguerre", pore_size_mean_um=110.0, pore_size_sd_um=30.0, cells=(3, 3, 3), seed=1)
    lattice = pl.build_lattice(cfg)
    assert lattice.cell == "laguerre" and lattice.facts["pore_size_distribution"] == "lognormal"
    np.testing.assert_allclose(lattice.size_um, 330.0, rtol=1e-15)  # 3 Kelvin pitches of the mean
