"""Tiled lattices: closed-form counts, shared vertices and struts, no duplicates."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import pcslab as pl


def kelvin_counts(nx, ny, nz):
    """Every Kelvin vertex lies on exactly one of the cell's six square faces, and square faces
    are shared by the two cells they join: (n+1) layers of squares per axis, 4 vertices and
    4 struts per square, plus the 12 struts per cell that join the squares."""
    squares = (nx + 1) * ny * nz + nx * (ny + 1) * nz + nx * ny * (nz + 1)
    return 4 * squares, 4 * squares + 12 * nx * ny * nz


def cubic_counts(nx, ny, nz):
    v = (nx + 1) * (ny + 1) * (nz + 1)
    s = nx * (ny + 1) * (nz + 1) + (nx + 1) * ny * (nz + 1) + (nx + 1) * (ny + 1) * nz
    return v, s


@pytest.mark.parametrize("cells", [1, 2, 3, 5, (2, 3, 4), (1, 1, 6)])
def test_kelvin_counts(cells):
    lat = pl.kelvin_lattice(150.0, cells)
    n = (cells,) * 3 if np.isscalar(cells) else cells
    assert (lat.n_vertices, lat.n_struts) == kelvin_counts(*n)
    assert lat.n_cells == np.prod(n)


@pytest.mark.parametrize("cells", [1, 2, 4, (3, 1, 2)])
def test_cubic_counts(cells):
    lat = pl.cubic_lattice(100.0, cells)
    n = (cells,) * 3 if np.isscalar(cells) else cells
    assert (lat.n_vertices, lat.n_struts) == cubic_counts(*n)


@pytest.mark.parametrize(
    "make",
    [lambda: pl.kelvin_lattice(110.0, 4), lambda: pl.kelvin_lattice(100.0, 3, 1.6), lambda: pl.cubic_lattice(96.0, 4)],
)
def test_merged_lattice_has_no_duplicates(make):
    lat = make()
    tree = cKDTree(lat.vertices)
    assert len(tree.query_pairs(1e-3 * lat.strut_length_um)) == 0
    pairs = np.sort(lat.struts, axis=1)
    assert len(np.unique(pairs, axis=0)) == lat.n_struts
    assert np.all(pairs[:, 0] != pairs[:, 1])
    np.testing.assert_allclose(lat.strut_lengths_um, lat.strut_length_um, rtol=1e-10)


def test_kelvin_lattice_is_the_kelvin_foam_inside():
    # interior vertices of tiled truncated octahedra have 4 struts, as in Kelvin's BCC foam
    lat = pl.kelvin_lattice(150.0, 4)
    degree = np.bincount(lat.struts.ravel(), minlength=lat.n_vertices)
    inside = np.all((lat.vertices > 1e-6) & (lat.vertices < lat.size_um - 1e-6), axis=1)
    assert inside.sum() > 0 and np.all(degree[inside] == 4)
    assert set(np.unique(degree)) <= {3, 4}


def test_lattice_box():
    lat = pl.kelvin_lattice(110.0, (2, 3, 4), aspect_ratio=1.1)
    np.testing.assert_allclose(lat.size_um, [220, 3 * 100.0, 440], rtol=1e-12)
    np.testing.assert_allclose(lat.bounds_um, [[0, 0, 0], lat.size_um], atol=1e-9)


@pytest.mark.parametrize(
    "cells, match",
    [
        (0, "cells must be at least 1 per axis, got 0"),
        (2.5, "cells must be whole numbers, got 2.5"),
        ((2, 2), r"one integer or three"),
        ((3, -1, 3), "at least 1 per axis, got -1"),
    ],
)
def test_bad_cell_counts(cells, match):
    with pytest.raises(pl.InputError, match=match):
        pl.kelvin_lattice(150.0, cells)


def test_a_lattice_is_a_strut_graph_with_a_period():
    # one period cut from a 3^3 tiling and repeated twice is the 2^3 tiling, vertex for vertex
    from pcslab.geometry.lattice import one_period, repeat

    big, small = pl.kelvin_lattice(150.0, 3), pl.kelvin_lattice(150.0, 2)
    again = repeat(one_period(big), 2)
    np.testing.assert_array_equal(again.struts, small.struts)
    np.testing.assert_allclose(again.vertices, small.vertices, rtol=0, atol=1e-9)
    np.testing.assert_allclose(again.size_um, small.size_um, rtol=1e-15)
    assert big.periodic and not pl.custom_lattice([[0, 0, 0], [1, 0, 0]], [[0, 1]]).periodic


def test_periodic_density_from_the_graph_matches_the_closed_forms():
    # docs of pcslab.geometry.density: Kelvin (3 pi / sqrt 2) (t / Ps)^2, cubic (3 pi / 4) (t / Ps)^2
    t, ps = 3.0, 150.0
    for lat, closed in ((pl.kelvin_lattice(ps, 2), 3 * np.pi / np.sqrt(2)), (pl.cubic_lattice(ps, 3), 3 * np.pi / 4)):
        np.testing.assert_allclose(pl.periodic_relative_density(lat, t), closed * (t / ps) ** 2, rtol=1e-12)
    assert np.isnan(pl.periodic_relative_density(pl.custom_lattice([[0, 0, 0], [10, 0, 0]], [[0, 1]]), 1.0))


def test_a_registered_unit_cell_works_everywhere(tmp_path):
    # a cube with one body diagonal: 8 vertices, 13 struts; registered, it is a config key value
    from pcslab.cli.main import main
    from pcslab.geometry.unitcells import UNIT_CELLS, UnitCell, cubic_cell, register_unit_cell

    @register_unit_cell("diagonal-cube")
    def diagonal_cube(pore_size_um, aspect_ratio=1.0):
        cube = cubic_cell(pore_size_um)
        return UnitCell(
            "diagonal-cube",
            cube.vertices.copy(),
            np.vstack([cube.struts, [[0, 7]]]),
            cube.pitch.copy(),
            cube.pore_size_um,
        )

    try:
        lat = pl.lattice("diagonal-cube", 100.0, 2)
        # a 2^3 tiling: the 54 struts of the cubic one plus one diagonal per cell
        assert lat.n_struts == pl.cubic_lattice(100.0, 2).n_struts + 8
        assert (
            main(
                [
                    "lattice",
                    "--cell",
                    "diagonal-cube",
                    "--pore-size-um",
                    "100",
                    "--cells",
                    "2",
                    "--strut-thickness-um",
                    "3",
                    "--no-plot",
                    "--out",
                    str(tmp_path / "o"),
                ]
            )
            == 0
        )
    finally:
        UNIT_CELLS.pop("diagonal-cube")
