"""Smoothed-aggregation multigrid for frames: the hierarchy (pyamg) and a lean V-cycle over it.

The hierarchy is pyamg's smoothed aggregation (Vanek, Mandel & Brezina 1996) on the block-6
matrix, so whole nodes are aggregated and every aggregate carries the six rigid-body modes. The
settings are those measured best on Kelvin compression systems (docs/benchmarks.md, "AMG tuning"):

- aggregates of radius two (the node graph squared on the finest level): about 20 nodes each,
  so the coarse levels hold about 20 % of the nonzeros (operator complexity ~1.2, not 7.5);
- Jacobi-smoothed prolongation, each row weighted by its Gershgorin bound (``local``), which
  needs no eigenvalue estimate;
- symmetric point Gauss-Seidel, ``sweeps`` forward and backward before and after the coarse
  correction, so the cycle is a symmetric preconditioner for CG;
- the rigid-body modes used as they are (smoothing them first, pyamg's ``improve_candidates``,
  cost 4.6 s of setup at 20^3 cells and saved no iteration).

The cycle is written here, not pyamg's ``solve``: its matrices are CSR without stored zeros
(a beam's 6x6 blocks are half zeros), in single precision by default (the cycle is memory-bound;
a preconditioner need not be exact), and it computes no residual norms of its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp


@dataclass(frozen=True)
class MultigridSettings:
    """What the hierarchy and its cycle are built with (defaults: the tuned ones)."""

    aggregate_radius: int = 2  # 1: pyamg's standard aggregates (a node and its neighbours)
    strength_theta: float = 0.0  # drop couplings weaker than theta (pyamg 'symmetric' strength)
    prolongation: str = "jacobi"  # 'jacobi', 'energy' or 'none' (unsmoothed aggregation)
    jacobi_weighting: str = "local"  # 'local' (Gershgorin rows), 'diagonal' or 'block' (eigen-estimate)
    sweeps: int = 1  # symmetric Gauss-Seidel sweeps before and after the correction
    improve_candidates: int = 0  # block Gauss-Seidel sweeps on the near-null modes before aggregating
    max_coarse: int = 100  # block rows (nodes) of the coarsest level, a dense Cholesky factor
    single_precision: bool = True  # the cycle's matrices in float32


def _strength(A: sp.bsr_matrix, s: MultigridSettings):
    """pyamg's strength argument: on the finest level the node graph to the power ``aggregate_radius``."""
    coarse = ("symmetric", {"theta": s.strength_theta})
    if s.aggregate_radius <= 1 or A.format != "bsr":
        return coarse
    n = A.shape[0] // A.blocksize[0]
    G = sp.csr_matrix((np.ones(len(A.indices), np.float32), A.indices, A.indptr), shape=(n, n))
    graph = G
    for _ in range(s.aggregate_radius - 1):
        graph = graph @ G
        graph.data[:] = 1.0
    return [("predefined", {"C": graph.tocsr()}), coarse]


def _prolongation_smoother(s: MultigridSettings):
    if s.prolongation == "none":
        return None
    if s.prolongation == "energy":
        return ("energy", {"degree": 1, "maxiter": 4})
    return ("jacobi", {"omega": 4.0 / 3.0, "weighting": s.jacobi_weighting})


def build_hierarchy(A: sp.spmatrix, B: np.ndarray, settings: MultigridSettings):
    """pyamg's smoothed-aggregation hierarchy of the SPD ``A`` (BSR for nodal aggregation) with
    near-null space ``B``; only its matrices are used (no pyamg smoothers are set up)."""
    import pyamg

    s = settings
    improve = (
        [("block_gauss_seidel", {"sweep": "symmetric", "iterations": s.improve_candidates}), None]
        if s.improve_candidates
        else None
    )
    return pyamg.smoothed_aggregation_solver(
        A,
        B=B,
        symmetry="symmetric",
        strength=_strength(A, s),
        smooth=_prolongation_smoother(s),
        improve_candidates=improve,
        presmoother=None,
        postsmoother=None,
        max_coarse=s.max_coarse,
        max_levels=12,
    )


class CoarseSolver:
    """The coarsest level solved exactly: a dense Cholesky factor, or the pseudo-inverse where the
    level is only semidefinite. Aggregates whose modes vanish (nodes with every dof constrained)
    give zero rows; they are decoupled with a unit diagonal (their right-hand side is zero too)."""

    def __init__(self, A: sp.spmatrix):
        C = A.toarray().astype(np.float64)
        empty = np.flatnonzero(np.diag(C) <= 0)
        C[empty, empty] = 1.0
        self.nbytes = C.nbytes
        try:
            self.factor, self.inverse = scipy.linalg.cho_factor(C), None
        except np.linalg.LinAlgError:
            self.factor, self.inverse = None, scipy.linalg.pinvh(C)

    def __call__(self, b: np.ndarray) -> np.ndarray:
        b = b.astype(np.float64)
        if self.factor is not None:
            return scipy.linalg.cho_solve(self.factor, b, check_finite=False)
        return self.inverse @ b


def _lean(M: sp.spmatrix, dtype) -> sp.csr_matrix:
    M = sp.csr_matrix(M, dtype=dtype)
    M.eliminate_zeros()
    M.sort_indices()
    return M


class VCycle:
    """One symmetric V-cycle of a hierarchy, ``cycle(r) -> z``, a preconditioner for CG."""

    def __init__(self, hierarchy, settings: MultigridSettings):
        dtype = np.float32 if settings.single_precision else np.float64
        levels = hierarchy.levels
        self.dtype = dtype
        self.sweeps = settings.sweeps
        self.A = [_lean(lv.A, dtype) for lv in levels[:-1]]
        self.P = [_lean(lv.P, dtype) for lv in levels[:-1]]
        self.R = [p.T.tocsr() for p in self.P]
        self.coarse = CoarseSolver(levels[-1].A)
        self.sizes = [lv.A.shape[0] for lv in levels]
        self.nonzeros = [m.nnz for m in self.A] + [_lean(levels[-1].A, dtype).nnz]

    @property
    def operator_complexity(self) -> float:
        """Nonzeros of all levels over those of the finest (as stored: zeros dropped)."""
        return float(sum(self.nonzeros) / self.nonzeros[0])

    @property
    def nbytes(self) -> int:
        mats = [*self.A, *self.P, *self.R]
        return int(sum(m.data.nbytes + m.indices.nbytes + m.indptr.nbytes for m in mats) + self.coarse.nbytes)

    def _smooth(self, level: int, x: np.ndarray, b: np.ndarray, sweep: str) -> None:
        from pyamg.relaxation.relaxation import gauss_seidel

        gauss_seidel(self.A[level], x, b, iterations=self.sweeps, sweep=sweep)

    def _cycle(self, b: np.ndarray, level: int) -> np.ndarray:
        if level == len(self.A):
            return self.coarse(b).astype(self.dtype)
        A = self.A[level]
        x = np.zeros_like(b)
        self._smooth(level, x, b, "symmetric")
        x += self.P[level] @ self._cycle(self.R[level] @ (b - A @ x), level + 1)
        self._smooth(level, x, b, "symmetric")
        return x

    def __call__(self, r: np.ndarray) -> np.ndarray:
        return self._cycle(np.ascontiguousarray(r, dtype=self.dtype), 0).astype(np.float64)
