"""Element properties: symmetry, six rigid-body modes, rotation invariance, scalar reference."""

import numpy as np
import pytest

import pcslab as pl
from pcslab.fem.assembly import stiffness_matrix
from pcslab.fem.beam import global_stiffness
from tests.fem_helpers import NU, D, E, block_rotation, random_rotation, strut_model

DIRECTIONS = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, -1), (1, 2, 3), (-2, 0.5, 1e-12)]


def reference_local_stiffness(E, G, A, I, J, As, L, shear=True):
    """Scalar textbook element (Przemieniecki 1968, Eq. 5.116 / McGuire, Gallagher & Ziemian,
    Matrix Structural Analysis, Eq. 4.34 with shear), entry by entry."""
    phi = 12 * E * I / (G * As * L**2) if shear else 0.0
    k = np.zeros((12, 12))
    k[0, 0] = k[6, 6] = E * A / L
    k[0, 6] = k[6, 0] = -E * A / L
    k[3, 3] = k[9, 9] = G * J / L
    k[3, 9] = k[9, 3] = -G * J / L
    c = E * I / ((1 + phi) * L**3)
    # v, rz bending: dofs 1, 5, 7, 11
    k[1, 1] = k[7, 7] = 12 * c
    k[1, 7] = k[7, 1] = -12 * c
    k[1, 5] = k[5, 1] = k[1, 11] = k[11, 1] = 6 * L * c
    k[5, 7] = k[7, 5] = k[7, 11] = k[11, 7] = -6 * L * c
    k[5, 5] = k[11, 11] = (4 + phi) * L**2 * c
    k[5, 11] = k[11, 5] = (2 - phi) * L**2 * c
    # w, ry bending: dofs 2, 4, 8, 10
    k[2, 2] = k[8, 8] = 12 * c
    k[2, 8] = k[8, 2] = -12 * c
    k[2, 4] = k[4, 2] = k[2, 10] = k[10, 2] = -6 * L * c
    k[4, 8] = k[8, 4] = k[8, 10] = k[10, 8] = 6 * L * c
    k[4, 4] = k[10, 10] = (4 + phi) * L**2 * c
    k[4, 10] = k[10, 4] = (2 - phi) * L**2 * c
    return k


@pytest.mark.parametrize("beam", ["timoshenko", "euler-bernoulli"])
@pytest.mark.parametrize("direction", DIRECTIONS)
def test_batched_kernel_equals_scalar_reference(beam, direction):
    L = 37.0
    end = L * np.asarray(direction, float) / np.linalg.norm(direction)
    model = strut_model((1.0, 2.0, 3.0), np.add((1.0, 2.0, 3.0), end), beam=beam)
    p = model.properties
    s = pl.CircularSection(D)
    k_loc = reference_local_stiffness(
        E,
        E / (2 * (1 + NU)),
        s.area_um2,
        s.second_moment_um4,
        s.polar_moment_um4,
        s.shear_coefficient(NU) * s.area_um2,
        L,
        shear=beam == "timoshenko",
    )
    T = np.kron(np.eye(4), p.R[0])
    np.testing.assert_allclose(global_stiffness(p)[0], T.T @ k_loc @ T, rtol=1e-12, atol=1e-12 * np.abs(k_loc).max())
    # the local frame is orthonormal and right-handed, local x along the element
    np.testing.assert_allclose(p.R[0] @ p.R[0].T, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(p.R[0]), 1.0, rtol=1e-14)
    np.testing.assert_allclose(p.R[0, 0], end / L, atol=1e-14)


@pytest.mark.parametrize("beam", ["timoshenko", "euler-bernoulli"])
@pytest.mark.parametrize("direction", DIRECTIONS)
def test_free_element_is_symmetric_with_six_rigid_modes(beam, direction):
    model = strut_model((0, 0, 0), 25.0 * np.asarray(direction, float) / np.linalg.norm(direction), beam=beam)
    K = stiffness_matrix(model).toarray()
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-14 * np.abs(K).max())
    w = np.linalg.eigvalsh(K)
    assert np.sum(np.abs(w) < 1e-10 * w.max()) == 6
    assert np.all(w > -1e-10 * w.max())


def test_free_lattice_has_exactly_six_rigid_modes():
    for lat in (pl.kelvin_lattice(100.0, 1), pl.cubic_lattice(100.0, (2, 1, 1))):
        model = pl.Model(pl.mesh_lattice(lat, 2), pl.CircularSection(3.0), pl.LinearElastic(E, NU))
        K = stiffness_matrix(model).toarray()
        np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-14 * np.abs(K).max())
        w = np.linalg.eigvalsh(K)
        assert np.sum(np.abs(w) < 1e-9 * w.max()) == 6
        assert np.sum(w < -1e-9 * w.max()) == 0


@pytest.mark.parametrize("beam", ["timoshenko", "euler-bernoulli"])
def test_stiffness_is_invariant_under_a_global_rotation(rng, beam):
    lat = pl.kelvin_lattice(100.0, 1)
    Q = random_rotation(rng)
    turned = pl.custom_lattice(lat.vertices @ Q.T, lat.struts)
    K0 = stiffness_matrix(
        pl.Model(pl.mesh_lattice(lat, 1), pl.CircularSection(3.0), pl.LinearElastic(E, NU), beam=beam)
    ).toarray()
    K1 = stiffness_matrix(
        pl.Model(pl.mesh_lattice(turned, 1), pl.CircularSection(3.0), pl.LinearElastic(E, NU), beam=beam)
    ).toarray()
    B = block_rotation(Q, lat.n_vertices)
    np.testing.assert_allclose(K1, B @ K0 @ B.T, rtol=0, atol=1e-11 * np.abs(K0).max())
