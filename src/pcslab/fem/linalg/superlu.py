"""scipy's SuperLU: the fallback that works wherever scipy does, for SPD and general matrices."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class SpluFactor:
    """scipy SuperLU with the minimum-degree ordering on A^T + A."""

    name = "splu"

    def __init__(self, K: sp.spmatrix):
        from scipy.sparse.linalg import splu

        self.n = K.shape[0]
        self._lu = splu(
            sp.csc_matrix(K), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
        )

    def solve(self, b: np.ndarray) -> np.ndarray:
        return self._lu.solve(np.asarray(b, dtype=np.float64))


class SuperLU:
    """General tangents by SuperLU (no analysis to reuse: each matrix is factorised afresh)."""

    name = "splu"

    def factor(self, K: sp.spmatrix):
        from scipy.sparse.linalg import splu

        return splu(sp.csc_matrix(K)).solve

    def reset(self):
        pass
