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
