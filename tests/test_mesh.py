"""Beam meshes: equal subdivision, refinement zones, bookkeeping of struts and vertices."""

import numpy as np
import pytest

import pcslab as pl


@pytest.mark.parametrize("m", [1, 2, 10])
def test_uniform_subdivision(m):
    lat = pl.kelvin_lattice(150.0, 2)
    mesh = pl.mesh_lattice(lat, divisions=m)
    assert mesh.n_nodes == lat.n_vertices + (m - 1) * lat.n_struts
    assert mesh.n_elements == m * lat.n_struts
    np.testing.assert_allclose(mesh.element_lengths_um, lat.strut_length_um / m, rtol=1e-12)
    assert mesh.node_is_vertex.sum() == lat.n_vertices
    np.testing.assert_array_equal(np.bincount(mesh.element_strut), np.full(lat.n_struts, m))
    # every interior node lies on its strut's segment
    inner = np.flatnonzero(~mesh.node_is_vertex)
    s = lat.struts[mesh.node_strut[inner]]
    a, b = lat.vertices[s[:, 0]], lat.vertices[s[:, 1]]
    p = mesh.nodes[inner]
    np.testing.assert_allclose(
        np.linalg.norm(p - a, axis=1) + np.linalg.norm(b - p, axis=1), lat.strut_length_um, rtol=1e-12
    )


def test_elements_chain_each_strut_from_end_to_end():
    lat = pl.cubic_lattice(100.0, 1)
    mesh = pl.mesh_lattice(lat, divisions=3)
    for s in range(lat.n_struts):
        el = mesh.elements[mesh.element_strut == s]
        assert el[0, 0] == lat.struts[s, 0] and el[-1, 1] == lat.struts[s, 1]
        np.testing.assert_array_equal(el[1:, 0], el[:-1, 1])


def test_thesis_fine_box_zone():
    # Appendix A.5: 1050 um scaffold, 10 divisions for struts inside the box 100..950 um, 1 outside
    lat = pl.kelvin_lattice(150.0, 7)
    zone = pl.BoxZone((100, 100, 100), (950, 950, 950))
    mesh = pl.mesh_lattice(lat, divisions=1, fine_divisions=10, fine_zone=zone)
    mid = 0.5 * (lat.vertices[lat.struts[:, 0]] + lat.vertices[lat.struts[:, 1]])
    inside = np.all((mid >= 100) & (mid <= 950), axis=1)
    np.testing.assert_array_equal(mesh.strut_divisions, np.where(inside, 10, 1))
    assert mesh.n_nodes == lat.n_vertices + 9 * inside.sum()


def test_sphere_zone():
    lat = pl.cubic_lattice(100.0, 4)
    mesh = pl.mesh_lattice(lat, 1, 5, pl.SphereZone((200, 200, 200), 60.0))
    assert set(np.unique(mesh.strut_divisions)) == {1, 5}
    assert (mesh.strut_divisions == 5).sum() == 6  # the six struts at the centre vertex


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"divisions": 0}, "divisions must be a whole number of at least 1, got 0"),
        ({"divisions": 2.5}, "got 2.5"),
        ({"divisions": 1, "fine_divisions": 0, "fine_zone": pl.SphereZone((0, 0, 0), 10)}, "fine_divisions must be"),
    ],
)
def test_bad_mesh_input(kwargs, match):
    with pytest.raises(pl.InputError, match=match):
        pl.mesh_lattice(pl.cubic_lattice(100.0, 1), **kwargs)
