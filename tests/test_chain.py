"""Block-tridiagonal elimination along a strut's chain of elements (pcslab.fem.chain)."""

import numpy as np

from pcslab.fem.beam import ElementProperties, local_stiffness
from pcslab.fem.chain import condensed_chains


def _chains(lengths_um: np.ndarray, m: int, area_profile: np.ndarray) -> np.ndarray:
    """Local stiffnesses ``(g, m, 12, 12)`` of round Timoshenko struts (Es 5 MPa, nu 0.3) of
    ``lengths_um`` in ``m`` equal elements whose diameters scale with ``sqrt(area_profile)``."""
    g = len(lengths_um)
    d = 3.0 * np.sqrt(np.tile(area_profile, g))
    A, I = np.pi * d**2 / 4, np.pi * d**4 / 64
    E = np.full(g * m, 5.0)
    G = E / 2.6
    p = ElementProperties(
        E=E,
        G=G,
        A=A,
        Iy=I,
        Iz=I,
        J=2 * I,
        Asy=0.9 * A,
        Asz=0.9 * A,
        L=np.repeat(lengths_um / m, m),
        R=np.broadcast_to(np.eye(3), (g * m, 3, 3)),
        c=d / 2,
    )
    return local_stiffness(p).reshape(g, m, 12, 12), p


def _dense(k: np.ndarray):
    g, m = k.shape[:2]
    n = 6 * (m + 1)
    K = np.zeros((g, n, n))
    for j in range(m):
        K[:, 6 * j : 6 * j + 12, 6 * j : 6 * j + 12] += k[:, j]
    b = np.r_[0:6, n - 6 : n]
    i = np.arange(6, n - 6)
    return K[:, b][:, :, b], K[:, b][:, :, i], K[:, i][:, :, i]


def test_elimination_equals_the_dense_schur_complement_for_graded_struts():
    # reference: the dense Schur complement and solves of the assembled chain
    rng = np.random.default_rng(3)
    for m in (2, 3, 10):
        profile = 1.0 + 2.0 * (2 * np.linspace(0.5 / m, 1 - 0.5 / m, m) - 1) ** 2  # thicker at the ends
        k, _ = _chains(rng.uniform(20.0, 80.0, 7), m, profile)
        S, X, factor = condensed_chains(k)
        K_bb, K_bi, K_ii = _dense(k)
        X_ref = np.linalg.solve(K_ii, K_bi.transpose(0, 2, 1))
        np.testing.assert_allclose(X, X_ref, rtol=0, atol=1e-11 * np.abs(X_ref).max())
        S_ref = K_bb - K_bi @ X_ref
        np.testing.assert_allclose(S, S_ref, rtol=0, atol=1e-11 * np.abs(S_ref).max())
        f = rng.standard_normal((7, m - 1, 6, 2))
        u = factor.solve(f).reshape(7, -1, 2)
        u_ref = np.linalg.solve(K_ii, f.reshape(7, -1, 2))
        np.testing.assert_allclose(u, u_ref, rtol=0, atol=1e-11 * np.abs(u_ref).max())
        picked = factor.take(np.array([4, 4, 0])).solve(f[[4, 4, 0]]).reshape(3, -1, 2)
        np.testing.assert_allclose(picked, u[[4, 4, 0]], rtol=1e-13, atol=0)


def test_a_uniform_chain_condenses_to_the_element_of_its_whole_length():
    # Przemieniecki's shear-deformable element is exact for a prismatic beam loaded at its ends,
    # so m of them in a chain condense to the one element of the strut's whole length
    lengths = np.array([12.0, 45.0, 150.0])
    k, _ = _chains(lengths, 10, np.ones(10))
    whole, _ = _chains(lengths, 1, np.ones(1))
    S, _, _ = condensed_chains(k)
    np.testing.assert_allclose(S, whole[:, 0], rtol=0, atol=1e-10 * np.abs(whole).max())
