"""Parts of a sparse matrix of a fixed pattern, taken by positions worked out once per pattern.

A Newton solve factorises a tangent of one sparsity pattern many times. Slicing it anew each
time (``K[free][:, free]``, ``triu(K + K.T)``) costs as much as a tenth of a factorisation; the
positions of the part's entries in ``K.data`` do not change with the pattern, so each part is a
gather of ``K.data`` once they are known.

- :class:`FreeBlock`: the free rows and columns ``K[free][:, free]``, every stored entry kept
  (explicit zeros too, so the pattern a factorisation analysed stays the same);
- :class:`UpperSymmetricPart`: the upper triangle of ``(K + K^T) / 2``, the input of a
  symmetric (LDL^T) factorisation.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def _same_pattern(pattern, A: sp.csr_matrix) -> bool:
    return (
        pattern is not None
        and pattern[0].shape == A.indptr.shape
        and pattern[1].shape == A.indices.shape
        and np.array_equal(pattern[0], A.indptr)
        and np.array_equal(pattern[1], A.indices)
    )


class FreeBlock:
    """``K[keep][:, keep]`` of CSR matrices with sorted indices, by a gather of their data."""

    def __init__(self, keep: np.ndarray):
        self.keep = np.asarray(keep)
        self._pattern = None

    def __call__(self, K: sp.csr_matrix) -> sp.csr_matrix:
        if not _same_pattern(self._pattern, K):
            numbered = sp.csr_matrix((np.arange(1, K.nnz + 1, dtype=np.float64), K.indices, K.indptr), shape=K.shape)
            sub = numbered[self.keep][:, self.keep]
            sub.sort_indices()
            self._positions = sub.data.astype(np.int64) - 1
            self._sub = (sub.indices, sub.indptr, sub.shape)
            self._pattern = (K.indptr.copy(), K.indices.copy())
        indices, indptr, shape = self._sub
        return sp.csr_matrix((K.data[self._positions], indices, indptr), shape=shape)


class UpperSymmetricPart:
    """The upper triangle of ``(K + K^T) / 2`` of CSR matrices with sorted indices: where ``K``'s
    pattern is symmetric, each entry is ``(K_ij + K_ji) / 2`` gathered from ``K.data``; else it is
    computed the plain way."""

    def __init__(self):
        self._pattern = None

    def __call__(self, K: sp.csr_matrix) -> sp.csr_matrix:
        if not _same_pattern(self._pattern, K):
            self._analyse(K)
        if self._upper is None:  # an unsymmetric pattern
            A = sp.triu(K + K.T, format="csr") * 0.5
            A.sort_indices()
            return A
        indices, indptr, shape = self._structure
        data = 0.5 * (K.data[self._upper] + K.data[self._mirror])
        return sp.csr_matrix((data, indices, indptr), shape=shape)

    def _analyse(self, K: sp.csr_matrix) -> None:
        n = K.shape[0]
        # the transpose of the entries' numbers: scipy's counting sort, where a search of every
        # mirrored key among the keys took 4x as long (15 million entries: a culture's time step)
        numbered = sp.csr_matrix((np.arange(K.nnz, dtype=np.float64), K.indices, K.indptr), shape=K.shape)
        transposed = numbered.T.tocsr()
        transposed.sort_indices()
        self._pattern = (K.indptr.copy(), K.indices.copy())
        if not (np.array_equal(transposed.indptr, K.indptr) and np.array_equal(transposed.indices, K.indices)):
            self._upper = None
            return
        mirror = transposed.data.astype(np.int64)  # entry (i, j) of K^T is entry (j, i) of K
        rows = np.repeat(np.arange(n, dtype=np.int64), np.diff(K.indptr))
        cols = K.indices
        up = cols >= rows
        self._upper, self._mirror = np.flatnonzero(up), mirror[up]
        indptr = np.concatenate([[0], np.cumsum(np.bincount(rows[up], minlength=n))])
        self._structure = (K.indices[up], indptr, K.shape)
