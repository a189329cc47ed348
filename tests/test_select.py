"""Node selections return indices of the points they describe."""

import numpy as np
import pytest

import pcslab as pl


def test_faces_of_a_cubic_lattice():
    lat = pl.cubic_lattice(100.0, 3)
    for name, axis, value in [("x_min", 0, 0), ("x_max", 0, 300), ("y_min", 1, 0), ("z_max", 2, 300)]:
        idx = pl.face(lat, name)
        assert len(idx) == 16  # (n + 1)^2 vertices on a face
        np.testing.assert_allclose(lat.vertices[idx, axis], value, atol=1e-12)


def test_faces_include_strut_interior_nodes():
    mesh = pl.mesh_lattice(pl.cubic_lattice(100.0, 2), divisions=4)
    top = pl.face(mesh, "y_max")
    # 9 vertices + 12 struts in the face plane with 3 interior nodes each
    assert len(top) == 9 + 12 * 3


def test_sphere_box_and_predicate():
    pts = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 3, 0]], dtype=float)
    np.testing.assert_array_equal(pl.in_sphere(pts, (0, 0, 0), 1.0), [0, 1])
    np.testing.assert_array_equal(pl.in_box(pts, (0.5, -1, -1), (2, 1, 1)), [1, 2])
    np.testing.assert_array_equal(pl.where(pts, lambda p: p[:, 1] > 1), [3])
    np.testing.assert_array_equal(pl.on_plane(pts, "x", 2.0), [2])


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda p: pl.face(p, "top"), "unknown face 'top'"),
        (lambda p: pl.in_sphere(p, (0, 0, 0), -1.0), "sphere radius must be positive, got -1.0"),
        (lambda p: pl.in_box(p, (1, 1, 1), (0, 0, 0)), "must not lie below"),
        (lambda p: pl.where(p, lambda q: np.ones(2, bool)), "predicate must return"),
        (lambda p: pl.face(np.zeros((3, 2)), "x_min"), r"points must have shape \(n, 3\)"),
    ],
)
def test_bad_selection_input(call, match):
    with pytest.raises(pl.InputError, match=match):
        call(np.zeros((4, 3)))
