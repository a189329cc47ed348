"""Sparse SPD factorisations behind one interface: factor once, solve any number of right-hand sides.

``cholmod``: CHOLMOD's supernodal Cholesky through ``cholespy`` (the default: fastest measured,
see ``docs/benchmarks.md``). ``splu``: scipy's SuperLU with a symmetric fill-reducing ordering,
the fallback that works wherever scipy does.
"""

from __future__ import annotations

import logging

import numpy as np
import scipy.sparse as sp

log = logging.getLogger(__name__)

BACKENDS = ("auto", "cholmod", "splu")


class CholmodFactor:
    """CHOLMOD via cholespy, given the full symmetric matrix in CSR form."""

    name = "cholmod"

    def __init__(self, K: sp.spmatrix):
        from cholespy import CholeskySolverD, MatrixType

        K = sp.csr_matrix(K)
        self.n = K.shape[0]
        self._solver = CholeskySolverD(self.n, K.indptr.astype(np.int32), K.indices.astype(np.int32),
                                       K.data.astype(np.float64), MatrixType.CSR)

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.ascontiguousarray(b, dtype=np.float64)
        x = np.empty_like(b)
        self._solver.solve(b, x)
        return x


class SpluFactor:
    """scipy SuperLU with the minimum-degree ordering on A^T + A."""

    name = "splu"

    def __init__(self, K: sp.spmatrix):
        from scipy.sparse.linalg import splu

        self.n = K.shape[0]
        self._lu = splu(sp.csc_matrix(K), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                        options={"SymmetricMode": True})

    def solve(self, b: np.ndarray) -> np.ndarray:
        return self._lu.solve(np.asarray(b, dtype=np.float64))


class EmptyFactor:
    """Nothing to solve: every dof is prescribed."""

    name = "empty"

    def solve(self, b: np.ndarray) -> np.ndarray:
        return np.zeros_like(b, dtype=np.float64)


def factorize(K: sp.spmatrix, backend: str = "auto"):
    """Factor the SPD matrix ``K`` with the named backend (``auto`` tries cholmod, then splu)."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown solver backend {backend!r}; choose one of {BACKENDS}")
    if K.shape[0] == 0:
        return EmptyFactor()
    if backend in ("auto", "cholmod"):
        try:
            return CholmodFactor(K)
        except ImportError:
            if backend == "cholmod":
                raise
            log.info("cholespy not available; using scipy splu")
    return SpluFactor(K)
