"""Linear buckling of the infinite periodic lattice in uniaxial compression: Bloch waves on one period.

The reference state is the periodic volume of :class:`~pcslab.studies.periodic.PeriodicCell` (one
period) under uniaxial stress along ``axis``: that strain held at ``-REFERENCE_STRAIN``, the other
five free (zero stress). Its element forces give the geometric stiffness ``K_sigma`` of the
undeformed state (:func:`pcslab.fem.buckling.geometric_stiffness_matrix`, linearised prebuckling
as in :func:`~pcslab.fem.buckling.linear_buckling`).

A buckling mode of the infinite lattice need not repeat with the period: it is a Bloch wave
``u(x + s) = exp(i k.s) u(x)`` for a lattice shift ``s`` and a wave vector ``k`` (Gong, Kyriakides
& Triantafyllidis 2005, "On the stability of Kelvin cell foams under compressive loads", J. Mech.
Phys. Solids 53, 771-794, sec. 3). For each ``k`` the independent nodes' dofs carry the wave,
``T(k)`` maps them to every node with its phase, and the Hermitian problem
``(K(k) + lam K_sigma(k)) phi = 0``, ``K(k) = T(k)^H K T(k)``, gives the critical load factor of
that wave. ``k = 0`` is the volume's own periodic modes with the six macroscopic strains free but
the loaded one (``PeriodicCell.T``); a wave of small ``k`` is a long wave, which in the limit is the
lattice's macroscopic (loss-of-ellipticity) instability. The first bifurcation is the smallest
``lam`` over the wave vectors checked: a finite set, so it is an upper bound on the lattice's.

Wave vectors are given as fractions ``f`` of the reciprocal lattice vectors, ``k = f @ B`` with
``B = 2 pi inv(P)^T`` (the rows of ``P`` the period vectors): ``f = 1/2`` along an axis is a mode
that alternates from period to period, ``f = 1/N`` one that repeats every ``N`` periods (an
``N``-period supercell holds exactly the waves ``f`` in ``{0, 1/N, ..., (N-1)/N}^3``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from pcslab.errors import ModelError
from pcslab.fem.assembly import stiffness_matrix
from pcslab.fem.buckling import geometric_stiffness_matrix
from pcslab.fem.dofs import DOFS_PER_NODE
from pcslab.geometry.select import axis_index
from pcslab.model.model import Model
from pcslab.studies.periodic import PeriodicCell

#: the reference compressive strain whose load factors are found (the problem is linear in it)
REFERENCE_STRAIN = 1e-3
#: the long-wave limit: a wave of 100 periods (Harley's 3.4 mm discs are 22-35 cells thick)
LONG_WAVE = 0.01
#: problems this small are solved dense; larger ones by ARPACK (a dense solve of a few hundred
#: unknowns is fast alone, but threaded LAPACK slows 30-fold on cores shared with other work)
DENSE_UP_TO = 24


def wave_vectors(scan: str = "fit") -> np.ndarray:
    """Fractional wave vectors ``(m, 3)``, the zero wave not among them (it is always solved).

    ``fit``: the long-wave limit along each lattice vector, the zone boundary along each and at its
    corner: among them the first bifurcation of Kelvin lattices (the long-wave limit along the load
    axis, at node-area ratios 0.5 to 10, on a 6^3 grid; docs/validation.md).
    ``grid``: every point of ``{0, 1/4, 1/2}^3`` and the long-wave limit along the 13 directions
    of a cube's axes, face and body diagonals, to check that choice.
    """
    axes = np.eye(3)
    if scan == "fit":
        return np.array([*(LONG_WAVE * axes), *(0.5 * axes), (0.5, 0.5, 0.5)])
    if scan == "grid":
        grid = [np.array(f) for f in itertools.product((0.0, 0.25, 0.5), repeat=3) if any(f)]
        directions = [np.array(d, float) for d in itertools.product((0, 1), repeat=3) if any(d)]
        directions += [
            np.array(d, float) for d in ((1, -1, 0), (1, 0, -1), (0, 1, -1), (1, 1, -1), (1, -1, 1), (-1, 1, 1))
        ]
        return np.array([*grid, *(LONG_WAVE * d / np.linalg.norm(d) for d in directions)])
    raise ValueError(f"unknown wave-vector scan {scan!r}; choose 'fit' or 'grid'")


@dataclass(frozen=True)
class PeriodicBuckling:
    """The first bifurcation of the infinite lattice under uniaxial compression along ``axis``.

    ``strain``: the critical nominal compressive strain (positive); ``stress_Pa = E_star_Pa *
    strain`` (linear prebuckling); ``wave_vector``: its fractional wave vector (zeros: the
    period's own modes); ``strains``: the critical strain of every wave vector solved ``(m,)``
    (inf where that wave does not buckle), in the order of ``wave_vectors`` ``(m, 3)``.
    """

    axis: str
    strain: float
    stress_Pa: float
    E_star_Pa: float
    wave_vector: tuple
    wave_vectors: np.ndarray
    strains: np.ndarray

    def summary(self) -> dict:
        return {
            "axis": self.axis,
            "buckling_strain": self.strain,
            "buckling_stress_Pa": self.stress_Pa,
            "E_star_Pa": self.E_star_Pa,
            "critical_wave_vector": list(self.wave_vector),
            "wave_vectors_checked": len(self.strains),
        }


def _largest_mu(A, M) -> float:
    """The largest ``mu`` of ``A phi = mu M phi`` (``M`` positive definite, both Hermitian)."""
    n = A.shape[0]
    if n <= DENSE_UP_TO:
        A, M = (np.asarray(X.todense()) if sp.issparse(X) else X for X in (A, M))
        return float(sla.eigh(A, M, eigvals_only=True, subset_by_index=[n - 1, n - 1])[0])
    from scipy.sparse.linalg import LinearOperator, eigsh, splu

    lu = splu(M.tocsc())
    dtype = np.result_type(A.dtype, M.dtype)
    v0 = np.random.default_rng(0).standard_normal(n).astype(dtype)  # seeded: the same answer every run
    minv = LinearOperator((n, n), matvec=lu.solve, dtype=dtype)
    return float(eigsh(A, k=1, M=M, Minv=minv, which="LA", v0=v0, tol=1e-8, return_eigenvectors=False)[0])


def _hermitian(X):
    return 0.5 * (X + X.conj().T)


def periodic_buckling(model: Model, axis: str = "y", scan: str | np.ndarray = "fit", cells=1) -> PeriodicBuckling:
    """The first bifurcation of ``model``'s infinite periodic lattice in uniaxial compression along
    ``axis``, over the zero wave and the wave vectors of ``scan`` (:func:`wave_vectors`, or a
    ``(m, 3)`` array of fractional wave vectors) of a volume of ``cells`` periods."""
    a = axis_index(axis)
    cell = PeriodicCell(model, cells)
    q = cell.solve_state(a, -REFERENCE_STRAIN)
    stress = (cell.K @ q)[cell.strain_dofs[a]] / cell.volume  # MPa, compression < 0
    E_star = float(stress / -REFERENCE_STRAIN) * 1e6
    K = stiffness_matrix(cell.model).tocsr()
    Ks = geometric_stiffness_matrix(cell.model, cell.T @ q)

    # the zero wave: the period's own modes, the macroscopic strains free but the loaded one
    free = np.setdiff1d(np.arange(cell.K.shape[0]), cell.held_dofs(a))
    Ks0 = (cell.T.T @ Ks @ cell.T).tocsr()
    mus = [_largest_mu(-_hermitian(Ks0[free][:, free]), _hermitian(cell.K[free][:, free]))]

    fractions = wave_vectors(scan) if isinstance(scan, str) else np.asarray(scan, float).reshape(-1, 3)
    lattice = cell.model.mesh.lattice
    period = np.asarray(lattice.cells)[:, None] * lattice.period_um
    B = 2.0 * np.pi * np.linalg.inv(period).T  # rows: reciprocal vectors, a_i . b_j = 2 pi delta_ij
    n_nodes, n_masters = len(cell.node_class), int(cell.node_class.max()) + 1
    rows = (DOFS_PER_NODE * np.arange(n_nodes)[:, None] + np.arange(DOFS_PER_NODE)).ravel()
    cols = (DOFS_PER_NODE * cell.node_class[:, None] + np.arange(DOFS_PER_NODE)).ravel()
    for f in fractions:
        phase = np.exp(1j * (cell.shift @ (f @ B)))
        if np.abs(phase.imag).max() < 1e-12:  # a wave of whole or half periods: a real problem, faster
            phase = phase.real
        T = sp.csr_matrix(
            (np.repeat(phase, DOFS_PER_NODE), (rows, cols)), shape=(DOFS_PER_NODE * n_nodes, DOFS_PER_NODE * n_masters)
        )
        TH = T.conj().T.tocsr()
        mus.append(_largest_mu(-_hermitian(TH @ Ks @ T), _hermitian(TH @ K @ T)))
    mus = np.array(mus)
    scale = np.abs(mus).max()
    strains = np.where(mus > 1e-12 * scale, REFERENCE_STRAIN / np.where(mus > 0, mus, 1.0), np.inf)
    if not np.isfinite(strains).any():
        raise ModelError("the periodic lattice does not buckle in uniaxial compression (no positive load factor)")
    every = np.vstack([np.zeros((1, 3)), fractions])
    i = int(np.argmin(strains))
    strain = float(strains[i])
    return PeriodicBuckling(
        axis=axis,
        strain=strain,
        stress_Pa=E_star * strain,
        E_star_Pa=E_star,
        wave_vector=tuple(float(v) for v in every[i]),
        wave_vectors=every,
        strains=strains,
    )
