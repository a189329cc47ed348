"""Small models shared by the FE tests."""

import numpy as np

import pcslab as pl

E, NU, D = 5.0, 0.3, 4.0  # MPa, -, um


def strut_model(start, end, divisions=1, beam="timoshenko", diameter=D, inner=0.0, E_MPa=E, nu=NU):
    lat = pl.custom_lattice(np.array([start, end], dtype=float), [[0, 1]])
    mesh = pl.mesh_lattice(lat, divisions)
    return pl.Model(mesh, pl.CircularSection(diameter, inner), pl.LinearElastic(E_MPa, nu), beam=beam)


def random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def block_rotation(Q, n_nodes):
    return np.kron(np.eye(2 * n_nodes), Q)


def line_model(points, divisions=1, beam="euler-bernoulli", diameter=3.0, E_MPa=5.0, nu=0.3):
    """A chain of struts through ``points`` (the corotational tests' 3 um, 5 MPa strut)."""
    pts = np.asarray(points, float)
    n = len(pts) - 1
    lat = pl.custom_lattice(pts, np.column_stack([np.arange(n), np.arange(1, n + 1)]))
    return pl.Model(
        pl.mesh_lattice(lat, divisions), pl.CircularSection(diameter), pl.LinearElastic(E_MPa, nu), beam=beam
    )
