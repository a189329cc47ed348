"""Defects a review found using pcslab as a library (2026-12-25): bad arguments given in Python get
an InputError that names them, inputs are not changed, and the config's seed is the default one."""

from __future__ import annotations

import numpy as np
import pytest

import pcslab as pl
from pcslab.errors import InputError
from pcslab.studies.cells import CellsConfig, CellStudy
from pcslab.studies.cells.placement import CellPairs, pair_loads


def cube(cells=2, divisions=1):
    lat = pl.cubic_lattice(100.0, cells)
    return pl.Model(pl.mesh_lattice(lat, divisions), pl.CircularSection(3.0), pl.LinearElastic(5.0))


def squeezed(m, bottom):
    top = pl.face(m, "y_max")
    return pl.Constraints().fix(bottom).prescribe(top, "uy", -1.0).fix(top, ["ux", "uz", "rx", "ry", "rz"])


def test_a_boolean_node_mask_is_refused_not_read_as_node_ids():
    # cast to integers, a mask over the y = 0 nodes had fixed the nodes 0 and 1 (the 2^3 cube's top
    # reaction -0.354 against -1.590 uN); without the model's node count a mask of the wrong length
    # would pass, so a mask is refused with what to give instead, and its node ids solve
    m = cube()
    mask = m.nodes[:, 1] == 0
    with pytest.raises(InputError, match=r"got booleans: for a mask over the nodes give np.flatnonzero\(mask\)"):
        squeezed(m, mask)
    with pytest.raises(InputError, match="got booleans"):
        pl.Constraints().fix(True)
    assert pl.solve_linear(m, squeezed(m, np.flatnonzero(mask))).reactions[pl.face(m, "y_max"), 1].sum() < -1.0


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: pl.Loads().force([2.7], fy=1.0), "whole numbers, got 2.7"),
        (lambda: pl.Loads().force([-1], fy=1.0), "non-negative, got -1"),
        (lambda: pl.Loads().force([3], fy=np.nan), "finite"),
        (lambda: pl.Constraints().fix(["a"]), "must be integer ids"),
        (lambda: pl.Loads().force([1e30], fy=1.0), "at most 2\\^53, got 1e"),
    ],
)
def test_node_ids_and_loads_are_checked(call, words):
    with pytest.raises(InputError, match=words):
        call()


def test_a_load_beyond_the_model_is_named():
    m = cube()
    loads = pl.Loads().force([m.n_nodes + 5], fy=1.0)
    with pytest.raises(InputError, match=f"node {m.n_nodes + 5}, outside the model's {m.n_nodes} nodes"):
        loads.vector(m.n_dofs)


def test_the_cell_study_takes_the_config_seed_by_default():
    cfg = CellsConfig(cells=2, cell_count=8, cell_space_radius_um=100.0, max_separation_um=60.0, seed=5)
    study = CellStudy(cfg)
    seeded = study.run([5])[0].summary["k_ce_median_N_per_m"]
    # the same placement, so the same solve, bit for bit (before: seed 0, and run_one() unseeded)
    assert study.run()[0].summary["k_ce_median_N_per_m"] == seeded
    assert study.run_one().summary["k_ce_median_N_per_m"] == seeded
    assert study.run_one().summary["seed"] == 5


def test_a_lattice_leaves_the_callers_arrays_writable_and_takes_lists():
    v = np.array([[0.0, 0, 0], [100, 0, 0], [0, 100, 0]])
    s = np.array([[0, 1], [0, 2]])
    box = np.array([[0.0, 0, 0], [100, 100, 100]])
    lat = pl.Lattice(v, s, box)
    v[0, 0] = 1.0  # the caller's array is still theirs
    assert lat.vertices[0, 0] == 0.0 and not lat.vertices.flags.writeable
    assert pl.Lattice(v.tolist(), s.tolist(), box.tolist()).n_struts == 2


@pytest.mark.parametrize(
    "a, b, force, words",
    [
        ([3], [3], [0.025], "pulls node 3 onto itself"),
        ([1], [2], [-0.025], "finite and >= 0"),
        ([1], [2], [np.nan], "finite and >= 0"),
        ([1, 2], [3], [0.025], "as many a, b and forces: got 2, 1 and 1"),
        ([-1], [2], [0.025], "non-negative"),
    ],
)
def test_cell_pairs_are_checked(a, b, force, words):
    with pytest.raises(InputError, match=words):
        CellPairs(a, b, force)


def test_a_cell_beyond_the_mesh_is_named():
    m = cube()
    with pytest.raises(InputError, match=f"a cell on node {m.n_nodes}, outside the model's {m.n_nodes} nodes"):
        pair_loads(m.n_dofs, m.nodes, CellPairs([0], [m.n_nodes], [0.025]))


@pytest.mark.parametrize(
    "vertices, struts, words",
    [
        ([[0, 0, 0], [np.nan, 0, 0]], [[0, 1]], "vertex 1 is not finite"),
        (np.zeros((0, 3)), np.zeros((0, 2)), "at least one strut"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1]], "1 of 3 vertices belong to no strut"),
        ([[0, 0, 0], [1, 0, 0]], [[0, 1], [1, 1]], "strut 1 joins vertex 1 to itself"),
    ],
)
def test_custom_lattices_are_checked(vertices, struts, words):
    with pytest.raises(InputError, match=words):
        pl.custom_lattice(vertices, struts)


@pytest.mark.parametrize(
    "keys, words",
    [
        ({"plate": "glue"}, "unknown plate 'glue'"),
        ({"plate": "friction", "friction_coefficient": 0.3}, "plate 'friction' has no meaning for the periodic"),
        ({"diameter_mm": 20.0}, "diameter_mm 20 has no meaning for the periodic"),
    ],
)
def test_the_periodic_specimen_refuses_the_plates_keys(keys, words):
    with pytest.raises(InputError, match=words):
        pl.compression(cube(1), specimen="periodic", **keys)


def test_missing_specimen_keys_are_input_errors():
    with pytest.raises(InputError, match="needs friction_coefficient"):
        pl.compression(cube(), plate="friction")
    with pytest.raises(InputError, match="needs diameter_mm and thickness_mm"):
        pl.compression(cube(), specimen="disc")


@pytest.mark.parametrize(
    "call",
    [
        lambda m: pl.periodic_properties(m, "w"),
        lambda m: pl.periodic_buckling(m, "w"),
        lambda m: pl.on_plane(m.mesh.lattice, "w", 0.0),
    ],
)
def test_an_unknown_axis_is_named(call):
    with pytest.raises(InputError, match="unknown axis 'w'"):
        call(cube(1))


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: pl.relative_density_eq13(-1, 3), "pore_size_um must be positive, got -1"),
        (lambda: pl.relative_density_eq13(0, 3), "pore_size_um must be positive, got 0"),
        (lambda: pl.SphereZone((0, 0, 0), -1.0), "radius_um must be positive, got -1.0"),
        (lambda: pl.SphereZone((0, 0), 10.0), "center_um must be 3 finite coordinates"),
        (lambda: pl.SphereZone("abc", 10.0), "center_um must be 3 finite coordinates"),
        (lambda: pl.BoxZone((200, 200, 200), (0, 0, 0)), "must lie below its upper_um"),
        (lambda: pl.CircularSection("3"), "section diameter must be a finite number"),
        (lambda: pl.LinearElastic("5"), "strut modulus must be a finite number"),
        (lambda: pl.kelvin_lattice(100.0, None), "cells must be one integer or three"),
        (lambda: pl.mesh_lattice("abc"), "mesh_lattice takes a Lattice, got str"),
        (lambda: pl.compression(None), "compression takes a Model"),
        (lambda: pl.compression(cube(), strain="0.05"), "strain must be a number in"),
        (lambda: pl.solve_linear(cube().mesh.lattice, pl.Constraints()), "takes a Model"),
    ],
)
def test_bad_arguments_are_named(call, words):
    with pytest.raises(InputError, match=words):
        call()


def test_model_arguments_are_checked_and_its_section_factor_copied():
    mesh = pl.mesh_lattice(pl.cubic_lattice(100.0, 2), 1)
    with pytest.raises(InputError, match="CircularSection"):
        pl.Model(mesh, 3.0, pl.LinearElastic(5.0))
    with pytest.raises(InputError, match="takes a BeamMesh"):
        pl.Model(mesh.lattice, pl.CircularSection(3.0), pl.LinearElastic(5.0))
    f = np.ones(mesh.n_elements)
    f[0] = np.nan
    with pytest.raises(InputError, match="finite and positive"):
        pl.Model(mesh, pl.CircularSection(3.0), pl.LinearElastic(5.0), section_factor=f)
    f[0] = 1.0
    m = pl.Model(mesh, pl.CircularSection(3.0), pl.LinearElastic(5.0), section_factor=f)
    f[:] = 2.0  # the model keeps its own copy, so its properties and its factor agree
    assert np.all(m.section_factor == 1.0)


def test_voxel_sizes_are_checked():
    lat = pl.cubic_lattice(100.0, 1)
    with pytest.raises(InputError, match="voxel_size_um must be positive, got 0.0"):
        pl.voxelise(lat, 0.0, 3.0)
    with pytest.raises(InputError, match="diameter_um must be positive, got -3"):
        pl.voxelise(lat, 2.0, -3)


def test_a_bad_seed_is_named():
    study = CellStudy(CellsConfig(cells=2, cell_count=4, cell_space_radius_um=100.0, max_separation_um=60.0))
    with pytest.raises(InputError, match="seed must be a whole number >= 0, got -1"):
        study.run_one(-1)


def test_the_thickness_inverses_default_to_the_lattices_own_box():
    # exact by default (docs/conventions.md): the config's periodic default resolves on the lattice
    # as built, but a lattice given here may be perturbed, and imperfect_lattice keeps the period
    # its copies no longer repeat: taken as periodic, every strut had counted as one period's
    # (1.46 against 7.6 um, a density of 0.00074 for 0.02)
    from pcslab.geometry.density import relative_density
    from pcslab.geometry.imperfections import imperfect_lattice

    bowed = imperfect_lattice(pl.kelvin_lattice(150.0, 3), 150 / 220, 0)
    t = pl.thickness_for_relative_density(bowed, 0.02)
    assert relative_density(bowed, t) == pytest.approx(0.02, rel=1e-12)
    assert relative_density(bowed, pl.thickness_for_porosity(bowed, 98.0)) == pytest.approx(0.02, rel=1e-12)


def test_numbers_may_be_numpy_scalars_or_0d_arrays():
    assert pl.CircularSection(np.array(3.0), np.array(1.0)).diameter_um == 3.0
    assert pl.LinearElastic(np.float32(5.0), np.array(0.3)).nu == pytest.approx(0.3)
    assert pl.SphereZone((0, 0, 0), np.int64(5)).radius_um == 5.0
    with pytest.raises(InputError, match="radius_um must be a finite number"):
        pl.SphereZone((0, 0, 0), "5")
    with pytest.raises(InputError, match="must be a finite number"):
        pl.CircularSection(10**400)


@pytest.mark.parametrize(
    "struts, words",
    [
        ([[0, 1.7], [0, 2]], "must be whole numbers, got 1.7"),
        ([[0, 1], [1, 0], [0, 2]], r"strut 0 \(vertices \[0, 1\]\) is given more than once"),
    ],
)
def test_custom_lattice_struts_are_checked(struts, words):
    with pytest.raises(InputError, match=words):
        pl.custom_lattice([[0, 0, 0], [1, 0, 0], [0, 1, 0]], struts)


def test_a_zero_length_strut_is_refused():
    with pytest.raises(InputError, match="strut 1 has length 0"):
        pl.custom_lattice([[0, 0, 0], [1, 0, 0], [1, 0, 0]], [[0, 1], [1, 2]])


def test_an_inverted_box_fine_zone_names_the_config_keys():
    from pcslab.scaffold import ScaffoldConfig, build_mesh

    cfg = ScaffoldConfig(cells=2, fine_zone="box", fine_divisions=2, fine_zone_lower_um=(250.0, 250.0, 250.0))
    with pytest.raises(InputError, match=r"fine_zone_lower_um \[250.0.*must lie below fine_zone_upper_um.*given"):
        build_mesh(cfg)


def test_out_of_range_supports_and_loads_name_the_node():
    with pytest.raises(InputError, match="a support on node -1, outside"):
        pl.Constraints(np.array([-3, 5]), np.zeros(2)).resolved(60)
    with pytest.raises(InputError, match="a load on node -1, outside"):
        pl.Loads(np.array([-1]), np.array([1.0])).vector(60)


def test_sizes_are_whole_numbers():
    from pcslab.scaffold import ScaffoldConfig

    with pytest.raises(InputError, match="must be whole numbers, got 2.5"):
        pl.size_effect(ScaffoldConfig(), sizes=[2.5, 3])
    with pytest.raises(InputError, match="a list of whole numbers"):
        pl.size_effect(ScaffoldConfig(), sizes="23")


def test_the_compress_help_tells_the_large_strain_defaults(capsys):
    # a corotational compression takes 2 elements per strut, a Ps / 220 imperfection and 80 steps
    # where none is given (CompressionConfig); --help had told the linear defaults only
    from pcslab.cli.main import main

    with pytest.raises(SystemExit):
        main(["compress", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "[default: 1; corotational: 2]" in text
    assert "[default: 10; corotational: 80]" in text
    assert "Ps / 220" in text
