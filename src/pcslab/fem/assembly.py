"""Global assembly, the one place for it: element matrices summed into a CSR matrix (linear
solves), and a sparsity pattern built once and reused by every tangent of a nonlinear solve.

Linear assembly is lean for large models: the nodal block pattern (a 6 x 6 block per pair of
connected nodes) is found once from the element connectivity, element matrices are computed and
summed into it ``BATCH`` elements at a time, and the result is CSR with 32-bit indices. No
full-size ``(e, 12, 12)`` stack or 64-bit COO index arrays are made. The blocks' exact zeros (about
half of a Kelvin lattice's entries) are kept: PARDISO factorises the whole-block pattern 1.2-5x
faster than the same matrix without them (its supernodes follow the nodes); the multigrid cycle
drops them from its own copies.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from pcslab.fem.beam import global_stiffness

#: elements whose matrices are computed at once (their temporaries stay small)
BATCH = 32_768

#: the contributions' keys whose positions in a pattern are kept (:meth:`SparsityPattern.add`):
#: one each for the plates, the strut contact and the cells' pulls, and a spare
POSITION_CACHE = 4


def _block_pattern(pairs: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The nodal blocks of two-node elements ``pairs (e, 2)``: ``indptr``, ``indices`` of the block
    CSR pattern and, per element, the positions of its blocks ii, ij, ji, jj ``(e, 4)``."""
    i, j = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
    keys = np.stack([i * n_nodes + i, i * n_nodes + j, j * n_nodes + i, j * n_nodes + j], axis=1)
    unique, position = np.unique(keys.reshape(-1), return_inverse=True)
    del keys
    rows, cols = np.divmod(unique, n_nodes)
    indptr = np.zeros(n_nodes + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=n_nodes), out=indptr[1:])
    return indptr, cols.astype(np.int32), position.reshape(-1, 4).astype(np.int32)


def assemble_blocks(n_nodes: int, parts) -> sp.csr_matrix:
    """Sum two-node element matrices into the ``(6 n_nodes)^2`` CSR matrix.

    ``parts``: ``(pairs (e, 2), kernel)`` with ``kernel(idx) -> (len(idx), 12, 12)`` the global
    matrices of elements ``idx`` of that part, called on batches of ``BATCH``.
    """
    parts = [(np.asarray(pairs), kernel) for pairs, kernel in parts if len(pairs)]
    all_pairs = np.vstack([pairs for pairs, _ in parts]) if parts else np.zeros((0, 2), int)
    indptr, indices, position = _block_pattern(all_pairs, n_nodes)
    data = np.zeros((len(indices), 6, 6))
    start = 0
    for pairs, kernel in parts:
        for lo in range(0, len(pairs), BATCH):  # over batches of elements, not over elements
            idx = np.arange(lo, min(lo + BATCH, len(pairs)))
            k = kernel(idx).reshape(len(idx), 2, 6, 2, 6).transpose(0, 1, 3, 2, 4).reshape(len(idx), 4, 6, 6)
            np.add.at(data, position[start + idx].reshape(-1), k.reshape(-1, 6, 6))
        start += len(pairs)
    return sp.bsr_matrix((data, indices, indptr.astype(np.int32)), shape=(6 * n_nodes, 6 * n_nodes)).tocsr()


def assemble_matrix(elements: np.ndarray, k_global: np.ndarray, n_dofs: int) -> sp.csr_matrix:
    """Sum element matrices ``(e, 12, 12)`` into an ``(n_dofs, n_dofs)`` CSR matrix."""
    return assemble_blocks(n_dofs // 6, [(elements, lambda idx: k_global[idx])])


def stiffness_matrix(model) -> sp.csr_matrix:
    """The model's global stiffness matrix (symmetric, singular until supported)."""
    from pcslab.fem.condense import _take

    p = model.properties
    return assemble_blocks(model.n_nodes, [(model.elements, lambda idx: global_stiffness(_take(p, idx)))])


class SparsityPattern:
    """The CSR structure of the global matrix, built once; assembly is then one ``bincount``."""

    def __init__(self, elements: np.ndarray, n_dofs: int):
        # from the nodal blocks (:func:`_block_pattern`, 4 keys an element, not 144): row 6a+i of
        # CSR holds node a's blocks in column order, 6 entries each, so an element's entry (a, i;
        # b, j) lies at 36 start[a] + 6 i deg[a] + 6 (its block's rank in a's row) + j
        n_nodes = n_dofs // 6
        block_ptr, block_cols, block_at = _block_pattern(np.asarray(elements), n_nodes)
        degree = np.diff(block_ptr)
        pairs = np.asarray(elements, dtype=np.int64)
        node = pairs[:, [0, 0, 1, 1]]  # the row node of blocks ii, ij, ji, jj
        block_start = (36 * block_ptr[node] + 6 * (block_at - block_ptr[node])).reshape(-1, 2, 1, 2, 1)
        row_stride = (6 * degree[pairs]).reshape(-1, 2, 1, 1, 1)
        # (e, la, i, lb, j): an element matrix's (e, 12, 12) entries in their flattened order
        self.position = (block_start + row_stride * np.arange(6).reshape(6, 1, 1) + np.arange(6)).reshape(-1)
        self.nnz = 36 * int(block_ptr[-1])
        self.n = n_dofs
        row_count = np.zeros(n_dofs, dtype=np.int64)
        row_count[: 6 * n_nodes] = np.repeat(6 * degree, 6)
        self.indptr = np.concatenate([[0], np.cumsum(row_count)])
        row_node = np.repeat(np.arange(n_nodes), degree)  # each block's row node, blocks in CSR order
        block = np.arange(len(block_cols))
        i, j = np.arange(6)[:, None], np.arange(6)
        at = (
            (36 * block_ptr[row_node] + 6 * (block - block_ptr[row_node]))[:, None, None]
            + (6 * degree[row_node])[:, None, None] * i
            + j
        )
        self.indices = np.empty(self.nnz, dtype=np.int32)
        self.indices[at] = (6 * block_cols[:, None, None] + j).astype(np.int32)  # the same in each of the 6 rows
        rows = np.repeat(np.arange(n_dofs, dtype=np.int64), row_count)
        self.keys = rows * n_dofs + self.indices
        self._looked_up = []  # (key, its positions or None), the latest first (:meth:`_positions`)

    def matrix(self, k_elements: np.ndarray) -> sp.csr_matrix:
        data = np.bincount(self.position, weights=k_elements.reshape(-1), minlength=self.nnz)
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))

    def add(self, K: sp.csr_matrix, extra: sp.spmatrix) -> sp.csr_matrix:
        """``K + extra`` on ``K``'s pattern (in place) when ``extra``'s entries lie in it (a plate
        contact's diagonal does), so the factorisation's analysis is reused; else on the union of
        the two patterns (a strut contact's pairs), every stored entry of both kept, the union's
        structure kept for the next sum of the same patterns."""
        extra = sp.coo_matrix(extra)
        if not extra.nnz:
            return K
        key = extra.row.astype(np.int64) * self.n + extra.col
        at = self._positions(key) if len(K.data) == self.nnz else None
        if at is not None:
            np.add.at(K.data, at, extra.data)
            return K
        return self._union(sp.csr_matrix(K), key, extra.data)

    def _positions(self, key: np.ndarray) -> np.ndarray | None:
        """The positions of ``key`` in this pattern, or None where one is not in it; the last few
        keys' answers kept (each contribution adds the same keys at every Newton iteration until
        its active set changes: a search of 15 million entries each time was 2 % of a contact
        crush)."""
        cache = self._looked_up
        for known, at in cache:
            if len(known) == len(key) and np.array_equal(known, key):
                return at
        at = np.minimum(np.searchsorted(self.keys, key), self.nnz - 1)
        at = at if np.array_equal(self.keys[at], key) else None
        cache.insert(0, (key.copy(), at))
        del cache[POSITION_CACHE:]
        return at

    def _union(self, K: sp.csr_matrix, key: np.ndarray, values: np.ndarray) -> sp.csr_matrix:
        K.sort_indices()
        on_pattern = len(K.data) == self.nnz  # K's keys are this pattern's, known and sorted
        cached = getattr(self, "_last_union", None)
        same = (
            cached is not None
            and cached[0] == on_pattern
            and np.array_equal(cached[1], key)
            and (on_pattern or (np.array_equal(cached[2], K.indptr) and np.array_equal(cached[3], K.indices)))
        )
        if not same:
            structure = self._inserted(key) if on_pattern else self._merged(K, key)
            self._last_union = (on_pattern, key.copy(), K.indptr.copy(), K.indices.copy(), structure)
        indices, indptr, at_k, at_extra = self._last_union[4]
        data = np.zeros(len(indices))
        data[at_k] = K.data
        np.add.at(data, at_extra, values)
        return sp.csr_matrix((data, indices, indptr), shape=(self.n, self.n))

    def _inserted(self, key: np.ndarray):
        """The union's structure of this pattern and ``key``: the new keys inserted among the
        pattern's, every pattern entry shifted by the new ones before it (no search of the pattern
        in the union: a culture's new pulls, every time step, on 15 million entries)."""
        new = np.unique(key)
        at = np.minimum(np.searchsorted(self.keys, new), self.nnz - 1)
        new = new[self.keys[at] != new]
        before = np.searchsorted(self.keys, new)  # each new key goes before this pattern entry
        at_k = np.arange(self.nnz) + np.cumsum(np.bincount(before, minlength=self.nnz + 1))[: self.nnz]
        at_new = before + np.arange(len(new))
        union = np.empty(self.nnz + len(new), dtype=np.int64)
        union[at_k], union[at_new] = self.keys, new
        indices = np.empty(len(union), dtype=np.int32)
        indices[at_k], indices[at_new] = self.indices, new % self.n
        added = np.concatenate([[0], np.cumsum(np.bincount(new // self.n, minlength=self.n))])
        return indices, self.indptr + added, at_k, np.searchsorted(union, key)

    def _merged(self, K: sp.csr_matrix, key: np.ndarray):
        """The union's structure of ``K``'s pattern (not this one) and ``key``."""
        rows = np.repeat(np.arange(self.n, dtype=np.int64), np.diff(K.indptr))
        k_keys = rows * self.n + K.indices
        union = np.union1d(k_keys, key)
        r, c = np.divmod(union, self.n)
        indptr = np.concatenate([[0], np.cumsum(np.bincount(r, minlength=self.n))])
        return c.astype(np.int32), indptr, np.searchsorted(union, k_keys), np.searchsorted(union, key)


class SubpatternSum:
    """``a + b`` for matrices ``b`` whose pattern lies in ``a``'s (a step's viscous tangent, on the
    beams' pattern, and a tangent on the union of the beams' and a contact's): ``b``'s entries
    added where they lie in ``a``, found once per pair of patterns. Otherwise, and where ``b``
    has an entry outside ``a``'s pattern, :func:`add_same_pattern`'s union. The same values as
    that union, which took 10 % of a contact crush's time converting COO to CSR."""

    def __init__(self):
        self._known = None  # (a's indptr, a's indices, b's indptr, b's indices, positions or None)

    def __call__(self, a: sp.csr_matrix, b: sp.csr_matrix) -> sp.csr_matrix:
        k = self._known
        if not (
            k is not None
            and np.array_equal(k[0], a.indptr)
            and np.array_equal(k[1], a.indices)
            and np.array_equal(k[2], b.indptr)
            and np.array_equal(k[3], b.indices)
        ):
            k = self._known = (a.indptr.copy(), a.indices.copy(), b.indptr.copy(), b.indices.copy(), _within(a, b))
        if k[4] is None:
            return add_same_pattern(a, b)
        data = a.data.copy()
        data[k[4]] += b.data
        return sp.csr_matrix((data, a.indices, a.indptr), shape=a.shape)


def _within(a: sp.csr_matrix, b: sp.csr_matrix) -> np.ndarray | None:
    """The positions of ``b``'s stored entries among ``a``'s, or None if one is not there (or
    either has unsorted or repeated entries)."""
    if not (a.has_canonical_format and b.has_canonical_format) or a.shape != b.shape:
        return None
    n = a.shape[1]
    key_a = np.repeat(np.arange(a.shape[0], dtype=np.int64), np.diff(a.indptr)) * n + a.indices
    key_b = np.repeat(np.arange(b.shape[0], dtype=np.int64), np.diff(b.indptr)) * n + b.indices
    if not len(key_a):
        return None if len(key_b) else np.zeros(0, dtype=np.int64)
    at = np.minimum(np.searchsorted(key_a, key_b), len(key_a) - 1)
    return at if np.array_equal(key_a[at], key_b) else None


def add_same_pattern(a: sp.csr_matrix, b: sp.csr_matrix) -> sp.csr_matrix:
    """``a + b`` keeping both one's stored entries (scipy's sum drops exact zeros, which would
    change the sparsity pattern and force a new symbolic factorisation)."""
    if np.array_equal(a.indptr, b.indptr) and np.array_equal(a.indices, b.indices):
        return sp.csr_matrix((a.data + b.data, a.indices, a.indptr), shape=a.shape)
    a, b = sp.coo_matrix(a), sp.coo_matrix(b)  # the union of both patterns, every stored entry kept
    rows, cols = np.concatenate([a.row, b.row]), np.concatenate([a.col, b.col])
    out = sp.coo_matrix((np.concatenate([a.data, b.data]), (rows, cols)), shape=a.shape).tocsr()
    out.sum_duplicates()
    return out
