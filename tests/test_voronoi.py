"""Periodic Voronoi foams (issue 15, item 1): seeds, tessellation, the box cut, configs and CLI."""

import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

import pcslab as pl
from pcslab.cli.main import main
from pcslab.errors import InputError
from pcslab.geometry.periodicity import periodic_classes
from pcslab.geometry.seeds import _first_come, bcc_nearest_distance_um, regular_seeds, rsa_seeds
from pcslab.geometry.voronoi import MERGE_FRACTION, periodic_voronoi, voronoi_lattice
from pcslab.studies.compression import compression
from pcslab.studies.periodic import periodic_properties

PS = 150.0
SECTION = pl.CircularSection(3.0)
MATERIAL = pl.LinearElastic(5.0, 0.3)


def model_of(lattice):
    return pl.Model(pl.mesh_lattice(lattice, 1), SECTION, MATERIAL)


def periodic_graph(lat):
    """The periodic graph a lattice cut from a periodic foam describes: each vertex's and each
    strut's periodic class, and the degree of each vertex class (struts counted once per class)."""
    tol = lat.merge_tolerance_um
    vertex_class, _ = periodic_classes(lat.vertices, lat.period_um, lat.box_um[0], tol)
    mid = 0.5 * (lat.vertices[lat.struts[:, 0]] + lat.vertices[lat.struts[:, 1]])
    strut_class, _ = periodic_classes(mid, lat.period_um, lat.box_um[0], tol)
    _, first = np.unique(strut_class, return_index=True)
    ends = vertex_class[lat.struts[first]]
    return vertex_class, ends, np.bincount(ends.ravel(), minlength=vertex_class.max() + 1)


# -- A = 1: the Kelvin lattice -------------------------------------------------------------------


@pytest.mark.parametrize("cells", [1, 2, 3, (2, 3, 2)])
def test_bcc_seeds_give_the_kelvin_lattice(cells):
    # the reference is the Kelvin tiling itself (truncated octahedra are the BCC Voronoi cells)
    foam, kelvin = voronoi_lattice(PS, cells, regularity=1.0), pl.kelvin_lattice(PS, cells)
    assert foam.n_vertices == kelvin.n_vertices and foam.n_struts == kelvin.n_struts
    distance, match = cKDTree(kelvin.vertices).query(foam.vertices)
    np.testing.assert_allclose(distance, 0.0, atol=1e-9 * PS)  # matched to 1e-9 of the pore size
    assert len(np.unique(match)) == kelvin.n_vertices
    ours = np.unique(np.sort(match[foam.struts], axis=1), axis=0)
    np.testing.assert_array_equal(ours, np.unique(np.sort(kelvin.struts, axis=1), axis=0))
    np.testing.assert_allclose(foam.period_um, np.diag(np.asarray(kelvin.cells) * PS), rtol=1e-15)
    assert foam.facts["faces_per_cell_mean"] == 14 and foam.facts["merged_vertices"] == 0


def test_bcc_foam_has_the_kelvin_E_star():
    # reference: the same studies on the Kelvin lattice itself (the same struts, so the same E*)
    foam, kelvin = model_of(voronoi_lattice(PS, 2, 1.0)), model_of(pl.kelvin_lattice(PS, 2))
    np.testing.assert_allclose(periodic_properties(foam).E_star_Pa, periodic_properties(kelvin).E_star_Pa, rtol=1e-9)
    for specimen in ("full", "eighth"):
        ours, theirs = compression(foam, specimen, "rough", 0.01), compression(kelvin, specimen, "rough", 0.01)
        np.testing.assert_allclose(ours.E_star_Pa, theirs.E_star_Pa, rtol=1e-9)
        np.testing.assert_allclose(ours.poisson_ratio, theirs.poisson_ratio, rtol=1e-9)


# -- irregular foams ----------------------------------------------------------------------------


@pytest.mark.parametrize("regularity", [1e-6, 0.5, 0.7])  # 1e-6: Poisson seeds in effect
def test_irregular_foam_obeys_plateau_and_euler(regularity):
    # the tessellation itself, vertices identified to 1e-12 of the box (nothing merged): every
    # vertex has 4 edges (Plateau's laws), V - E + F - C = 0 on the 3-torus, one cell per seed
    seeds = regular_seeds((3, 3, 3), PS, regularity, np.random.default_rng(4))
    exact = periodic_voronoi(seeds, 3 * PS, merge_fraction=0.0, tolerance_um=1e-12 * 3 * PS)
    assert exact.merged_vertices == 0 and np.all(exact.degrees == 4) and exact.euler_characteristic == 0
    assert len(exact.faces_per_cell) == len(seeds) == 54 and exact.faces_per_cell.min() >= 4
    # the lattice cut from it, read back as a periodic graph: cut points (the two pieces of one
    # strut, on opposite faces) have degree 2, the Voronoi vertices 4 but where round-off-short
    # edges (under 1e-5 of the pore size) were merged
    lat = voronoi_lattice(PS, 3, regularity, seed=4, merge_fraction=0.0)
    vertex_class, ends, degree = periodic_graph(lat)
    cut_points = np.flatnonzero(degree == 2)
    on_face = np.isclose(lat.vertices, 0, atol=1e-9 * PS) | np.isclose(lat.vertices, lat.size_um, atol=1e-9 * PS)
    assert on_face[np.isin(vertex_class, cut_points)].any(axis=1).all()
    merged = lat.facts["merged_vertices"]
    assert int((~np.isin(degree, (2, 4))).sum()) <= 2 * merged
    V, E = int((degree != 2).sum()), len(ends) - len(cut_points)
    assert V == lat.facts["foam_vertices"] and E == lat.facts["foam_struts"]
    if merged == 0:  # then also Euler's relation, with the tessellation's faces
        F = round(lat.facts["faces_per_cell_mean"] * 54 / 2)
        assert set(np.unique(degree)) == {2, 4} and V - E + F - 54 == 0


def test_faces_per_cell():
    # Poisson seeds (A = 0): 2 + 48 pi^2 / 35 = 15.535 faces per cell (Meijering 1953); 2,000
    # cells give its mean to about 0.5 % (sd 3.3 faces)
    poisson = periodic_voronoi(regular_seeds((10, 10, 10), PS, 0.0, np.random.default_rng(1)), 10 * PS)
    assert len(poisson.faces_per_cell) == 2000 and poisson.faces_per_cell.min() >= 4
    np.testing.assert_allclose(poisson.faces_per_cell.mean(), 2 + 48 * math.pi**2 / 35, rtol=0.015)
    assert poisson.euler_characteristic == 0 and np.all(poisson.degrees == 4)
    # more regular seeds: fewer faces, towards Kelvin's 14 at A = 1 (Zhu, Hobdell & Windle 2000)
    regular = periodic_voronoi(regular_seeds((8, 8, 8), PS, 0.8, np.random.default_rng(1)), 8 * PS)
    assert 14.0 < regular.faces_per_cell.mean() < poisson.faces_per_cell.mean() - 0.3


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_short_edges_are_merged_and_counted(seed):
    exact = voronoi_lattice(PS, 4, 0.3, seed=seed, merge_fraction=0.0)
    merged = voronoi_lattice(PS, 4, 0.3, seed=seed)
    n = merged.facts["merged_vertices"]
    assert merged.facts["merge_fraction"] == MERGE_FRACTION and n > 0
    assert exact.facts["foam_vertices"] - merged.facts["foam_vertices"] == n
    length = merged.facts["merge_length_um"]
    np.testing.assert_allclose(length, MERGE_FRACTION * exact.facts["mean_foam_strut_um"], rtol=1e-6)
    assert merged.facts["shortest_foam_strut_um"] >= length
    # the pieces of struts cut at the faces are no shorter than about the merge length either
    assert merged.strut_lengths_um.min() >= 0.5 * length
    # only merged vertices (and the neighbours of triangles they closed) leave degree 4
    _, _, degree = periodic_graph(merged)
    assert 0 < int(((degree != 4) & (degree != 2)).sum()) <= 2 * n


def test_seeds_reproducible_and_far_enough_apart():
    a, b = voronoi_lattice(PS, 3, 0.7, seed=11), voronoi_lattice(PS, 3, 0.7, seed=11)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.struts, b.struts)
    c = voronoi_lattice(PS, 3, 0.7, seed=12)
    assert c.n_vertices != a.n_vertices or not np.array_equal(c.vertices, a.vertices)
    seeds = regular_seeds((3, 3, 3), PS, 0.7, np.random.default_rng(5))
    d0 = bcc_nearest_distance_um(54, (3 * PS) ** 3)
    np.testing.assert_allclose(d0, math.sqrt(3) / 2 * PS, rtol=1e-12)  # BCC: half the cube's diagonal
    nearest = cKDTree(seeds, boxsize=3 * PS).query(seeds, k=2)[0][:, 1]
    assert len(seeds) == 54 and nearest.min() >= 0.7 * d0


def test_batched_addition_keeps_what_one_by_one_addition_keeps(rng):
    size, d = np.full(3, 10.0), 1.5
    candidates = rng.random((400, 3)) * size
    kept = []
    for p in candidates:  # the textbook loop
        delta = np.array(kept) - p if kept else np.zeros((0, 3))
        delta -= size * np.round(delta / size)
        if not len(kept) or np.linalg.norm(delta, axis=1).min() >= d:
            kept.append(p)
    np.testing.assert_array_equal(candidates[_first_come(candidates, size, d)], np.array(kept))


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: voronoi_lattice(PS, 2, 1.5), r"regularity must lie in \[0, 1\].*got 1.5"),
        (lambda: voronoi_lattice(PS, 2, -0.1), r"regularity must lie in \[0, 1\].*got -0.1"),
        (lambda: voronoi_lattice(PS, 2, 0.0), r"regularity must lie in \(0, 1\].*got 0.0"),
        (lambda: voronoi_lattice(PS, 3, 0.95), r"random sequential addition placed \d+ of 54 seeds 123.4 um apart"),
        (lambda: voronoi_lattice(PS, 1, 0.5), r"needs at least 2 cells per axis, got \[1, 1, 1\]"),
        (lambda: voronoi_lattice(PS, 2, 0.5, seed=-1), "seed must be a non-negative integer"),
        (lambda: rsa_seeds(10, 1.0, 0.9, np.random.default_rng(0), max_tries=500), r"placed \d of 10 seeds"),
        (lambda: periodic_voronoi(np.zeros((5, 3)), 1.0, merge_fraction=0.6), "merge_fraction must lie in"),
    ],
)
def test_bad_input(call, message):
    with pytest.raises(InputError, match=message):
        call()


# -- the rest of the pipeline -------------------------------------------------------------------


def test_pipeline_runs_on_a_foam():
    foam = model_of(voronoi_lattice(PS, 2, 0.7, seed=2))
    periodic = periodic_properties(foam)
    assert math.isfinite(periodic.E_star_Pa) and periodic.E_star_Pa > 0
    # the foam's period repeated is the same infinite foam: the same E* (to round-off)
    np.testing.assert_allclose(periodic_properties(foam, cells=2).E_star_Pa, periodic.E_star_Pa, rtol=1e-8)
    full = compression(foam, "full", "rough", 0.01)
    assert math.isfinite(full.E_star_Pa) and full.E_star_Pa > 0
    with pytest.raises(InputError, match="own mirror image"):
        compression(foam, "eighth", "rough", 0.01)


def test_irregular_E_star_near_kelvin():
    # a sanity bound, not a published value: A = 0.7 moves E* by well under a factor of 2 from
    # Kelvin's at the same struts (Zhu, Hobdell & Windle 2000 find tens of per cent)
    kelvin = periodic_properties(model_of(pl.kelvin_lattice(PS, 1))).E_star_Pa
    foam = periodic_properties(model_of(voronoi_lattice(PS, 3, 0.7, seed=1))).E_star_Pa
    assert 0.5 * kelvin < foam < 2.0 * kelvin


def test_cli_compress_and_lattice(tmp_path, capsys):
    args = [
        "compress",
        "--cell",
        "voronoi",
        "--regularity",
        "0.7",
        "--cells",
        "2",
        "--seed",
        "3",
        "--specimen",
        "periodic",
        "--no-plot",
    ]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    a, b = (json.loads((tmp_path / d / "summary.json").read_text()) for d in "ab")
    assert a["E_star_Pa"] == b["E_star_Pa"] and a["E_star_Pa"] > 0  # same config and seed: same numbers
    assert a["cells"] == [2, 2, 2] and a["lattice"]["seeds"] == 16 and a["lattice"]["regularity"] == 0.7
    assert (
        main(
            [
                "lattice",
                "--cell",
                "voronoi",
                "--regularity",
                "0.5",
                "--cells",
                "2",
                "--no-plot",
                "--out",
                str(tmp_path / "l"),
            ]
        )
        == 0
    )
    s = json.loads((tmp_path / "l" / "summary.json").read_text())
    assert s["cell"] == "voronoi" and "merged_vertices" in s and s["struts_shorter_than_thickness"] >= 0
    capsys.readouterr()
    for bad, message in [
        (["--regularity", "1.2"], "regularity: Input should be less than or equal to 1 (got 1.2)"),
        ([], "cell 'voronoi' needs regularity"),
        (["--regularity", "0.5", "--aspect-ratio", "1.2"], "aspect_ratio 1.2 is for the kelvin cell"),
        (["--regularity", "0.5", "--specimen", "eighth"], "own mirror image"),
    ]:
        rc = main(["compress", "--cell", "voronoi", "--cells", "2", *bad, "--out", str(tmp_path / "x")])
        assert rc == 2 and message in capsys.readouterr().err
    rc = main(["compress", "--regularity", "0.5", "--out", str(tmp_path / "x")])
    assert rc == 2 and "regularity (0.5) is for cell 'voronoi', but the cell is 'kelvin'" in capsys.readouterr().err


def test_cells_study_config_takes_a_foam():
    from pcslab.studies.cells import CellsConfig

    cfg = CellsConfig(cell="voronoi", regularity=0.6, cells=(2, 2, 2), seed=1)
    lattice = pl.build_lattice(cfg)
    assert lattice.cell == "voronoi" and lattice.facts["seeds"] == 16


def test_the_cell_study_runs_on_a_foam_without_its_edge_islands():
    # the box cut of a periodic foam leaves pieces at its edges joined to the rest only through the
    # period; a finite scaffold drops them, so the supports hold every part (no singular model)
    from pcslab.studies.cells import CellsConfig, CellStudy

    cfg = CellsConfig(
        cell="voronoi",
        regularity=0.7,
        pore_size_um=150.0,
        strut_thickness_um=3.0,
        cells=5,
        cell_count=60,
        cell_space_radius_um=250.0,
        supports="fixed-z-faces",
        seed=2,
    )
    study = CellStudy(cfg)
    summary = study.run(seeds=(2,))[0].summary
    assert study.scaffold_summary["struts_removed_islands"] > 0  # this foam (seed 2) has such pieces
    assert np.isfinite(summary["k_ce_median_N_per_m"]) and summary["k_ce_median_N_per_m"] > 0


FOAM_BASE = {
    "cell": "voronoi",
    "regularity": 0.7,
    "cells": 3,
    "cell_count": 40,
    "cell_space_radius_um": 150.0,
    "fine_divisions": 4,
    "seed": 3,
}


def test_regularity_is_a_sweep_variable(tmp_path):
    from pcslab.io.config import build_config
    from pcslab.studies.sweep import SweepConfig, sweep

    cfg = build_config(
        SweepConfig, {"base": FOAM_BASE, "sweep": {"replicates": 2, "seed": 5, "variables": {"regularity": [0.4, 1.0]}}}
    )
    results = sweep(cfg, tmp_path, workers=1)["results"]
    assert (results.status == "ok").all() and set(results.case_id) == {"base", "regularity=0.4", "regularity=1.0"}
    medians = results.groupby("case_id").k_ce_median_N_per_m.mean()
    assert np.isfinite(medians).all() and medians.nunique() == 3  # the foams differ


def test_regularity_is_a_design_variable(tmp_path):
    from pcslab.io.config import build_config
    from pcslab.studies.optimize import OptimizeConfig, optimize

    cfg = build_config(
        OptimizeConfig,
        {
            "base": FOAM_BASE,
            "optimize": {
                "trials": 3,
                "replicates": 1,
                "seed": 2,
                "minimize": ["percent_area_contraction"],
                "variables": {"regularity": [0.3, 0.8]},
            },
        },
    )
    best = optimize(cfg, tmp_path)
    trials = pd.read_csv(tmp_path / "trials.csv")
    assert (trials.state == "COMPLETE").all() and trials.regularity.between(0.3, 0.8).all()
    assert 0.3 <= best["params"]["regularity"] <= 0.8
