"""CHOLMOD's supernodal Cholesky through cholespy: the SPD default where MKL is missing."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class CholmodFactor:
    """CHOLMOD via cholespy, given the full symmetric matrix in CSR form."""

    name = "cholmod"

    def __init__(self, K: sp.spmatrix):
        from cholespy import CholeskySolverD, MatrixType

        K = sp.csr_matrix(K)
        self.n = K.shape[0]
        self._solver = CholeskySolverD(
            self.n, K.indptr.astype(np.int32), K.indices.astype(np.int32), K.data.astype(np.float64), MatrixType.CSR
        )

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.ascontiguousarray(b, dtype=np.float64)
        x = np.empty_like(b)
        self._solver.solve(b, x)
        return x
