"""Parts of a fixed-pattern sparse matrix by gathered positions (pcslab.fem.blocks), against scipy's slicing."""

import numpy as np
import pytest
import scipy.sparse as sp

from pcslab.fem.blocks import FreeBlock, UpperSymmetricPart


def _matrix(rng, n=40, density=0.15, symmetric_pattern=True):
    """Random values on a random pattern with a full diagonal (made symmetric, or left as it is)."""
    pattern = sp.random(n, n, density=density, random_state=rng, format="csr") + sp.eye(n, format="csr")
    if symmetric_pattern:
        pattern = pattern + pattern.T
    pattern = sp.csr_matrix(pattern)
    pattern.sort_indices()
    return sp.csr_matrix((rng.normal(size=pattern.nnz), pattern.indices, pattern.indptr), shape=pattern.shape)


def test_free_block_is_scipys_slice_for_every_matrix_of_the_pattern():
    rng = np.random.default_rng(0)
    K = _matrix(rng)
    keep = np.flatnonzero(rng.random(K.shape[0]) < 0.7)
    block = FreeBlock(keep)
    for _ in range(3):  # new values on the same pattern: gathered, not sliced
        K = sp.csr_matrix((rng.normal(size=K.nnz), K.indices, K.indptr), shape=K.shape)
        got = block(K)
        np.testing.assert_array_equal(got.toarray(), K[keep][:, keep].toarray())


def test_free_block_keeps_explicit_zeros_so_the_pattern_stays():
    rng = np.random.default_rng(1)
    K = _matrix(rng)
    keep = np.arange(0, K.shape[0], 2)
    first = FreeBlock(keep)(K)
    K.data[:] = 0.0  # every entry an explicit zero
    again = FreeBlock(keep)(K)
    np.testing.assert_array_equal(again.indptr, first.indptr)
    np.testing.assert_array_equal(again.indices, first.indices)


@pytest.mark.parametrize("symmetric_pattern", [True, False])
def test_upper_symmetric_part_is_the_triangle_of_the_mean_with_the_transpose(symmetric_pattern):
    rng = np.random.default_rng(2)
    K = _matrix(rng, symmetric_pattern=symmetric_pattern)
    part = UpperSymmetricPart()
    for _ in range(2):
        K = sp.csr_matrix((rng.normal(size=K.nnz), K.indices, K.indptr), shape=K.shape)
        got = part(K)
        expected = sp.triu(0.5 * (K + K.T)).toarray()
        np.testing.assert_allclose(got.toarray(), expected, rtol=0, atol=1e-15)
        assert got.has_sorted_indices


@pytest.mark.parametrize("n_nodes, n_elements", [(1, 2), (6, 9), (40, 150)])
def test_the_pattern_assembles_what_scipys_coo_sum_does(n_nodes, n_elements):
    # reference: scipy's COO sum of every element's 12 x 12 matrix at its dofs; the pattern's CSR
    # is sorted, with each pair of connected nodes' whole 6 x 6 block stored (zeros too). Repeated
    # elements, a zero-length element and unconnected nodes (rows left empty) included
    from pcslab.fem.assembly import SparsityPattern
    from pcslab.fem.dofs import element_dofs

    rng = np.random.default_rng(n_nodes)
    elements = rng.integers(0, n_nodes, size=(n_elements, 2))
    elements[0] = elements[1]
    elements[-1] = [0, 0]
    n_dofs = 6 * (n_nodes + 2)
    k = rng.normal(size=(n_elements, 12, 12))
    k[1] = 0.0
    pattern = SparsityPattern(elements, n_dofs)
    K = pattern.matrix(k)
    dofs = element_dofs(elements)
    rows, cols = np.repeat(dofs, 12, axis=1).ravel(), np.tile(dofs, (1, 12)).ravel()
    expected = sp.coo_matrix((k.ravel(), (rows, cols)), shape=(n_dofs, n_dofs)).tocsr()
    np.testing.assert_allclose(K.toarray(), expected.toarray(), rtol=0, atol=1e-13)
    assert K.has_sorted_indices
    stored = set(zip(rows.tolist(), cols.tolist()))
    K_rows = np.repeat(np.arange(n_dofs), np.diff(K.indptr))
    assert set(zip(K_rows.tolist(), K.indices.tolist())) == stored  # every element's entries, no more
    np.testing.assert_array_equal(pattern.keys, K_rows * n_dofs + K.indices)


def test_a_sum_beyond_the_pattern_is_the_plain_sum_and_keeps_explicit_zeros():
    # reference: scipy's K + E; the union of the two patterns keeps E's explicit zeros (a strut
    # contact's pairs about to touch), so a factorisation's analysis can be reused
    from pcslab.fem.assembly import SparsityPattern

    rng = np.random.default_rng(3)
    elements = rng.integers(0, 30, size=(60, 2))
    elements = elements[elements[:, 0] != elements[:, 1]]
    pattern = SparsityPattern(elements, 180)
    K = pattern.matrix(rng.normal(size=(len(elements), 12, 12)))
    rows, cols = rng.integers(0, 180, 500), rng.integers(0, 180, 500)
    values = rng.normal(size=500)
    values[:50] = 0.0
    E = sp.coo_matrix((values, (rows, cols)), shape=(180, 180))
    for _ in range(2):  # the second sum reuses the union's structure
        got = pattern.add(K.copy(), E)
        np.testing.assert_allclose(got.toarray(), (K + E).toarray(), rtol=0, atol=1e-14)
        got_rows = np.repeat(np.arange(180), np.diff(got.indptr))
        stored = set(zip(got_rows.tolist(), got.indices.tolist()))
        K_rows = np.repeat(np.arange(180), np.diff(K.indptr))
        assert set(zip(rows.tolist(), cols.tolist())) <= stored  # E's zeros too
        assert set(zip(K_rows.tolist(), K.indices.tolist())) <= stored
    # a second contribution (a strut contact after the cells' pulls) sums onto the union
    F = sp.coo_matrix((rng.normal(size=200), (rng.integers(0, 180, 200), rng.integers(0, 180, 200))), shape=(180, 180))
    for _ in range(2):
        got = pattern.add(pattern.add(K.copy(), E), F)
        np.testing.assert_allclose(got.toarray(), (K + E + F).toarray(), rtol=0, atol=1e-14)


def test_each_part_follows_a_new_pattern():
    # a second, different pattern must not reuse the first one's positions
    keep = np.arange(0, 40, 3)
    block, part = FreeBlock(keep), UpperSymmetricPart()
    for seed in (0, 1):
        K = _matrix(np.random.default_rng(seed))
        np.testing.assert_array_equal(block(K).toarray(), K[keep][:, keep].toarray())
        np.testing.assert_allclose(part(K).toarray(), sp.triu(0.5 * (K + K.T)).toarray(), rtol=0, atol=1e-15)


def test_a_general_backend_without_the_symmetric_option_still_loads():
    # found in review: register_backend's general backends are classes built with no arguments
    from pcslab.fem.linalg.registry import BACKENDS, before_retry, general_factorizer, register_backend

    class Plain:
        def factor(self, K):
            return lambda b: b

        def reset(self):
            pass

    register_backend("plain-test", general=Plain)
    try:
        assert isinstance(general_factorizer("plain-test", symmetric=True), Plain)
        before_retry(general_factorizer("plain-test"))  # no retry(): its reset() serves
    finally:
        BACKENDS.pop("plain-test")


def test_a_sum_onto_a_pattern_that_holds_the_other_is_scipys_sum_on_that_pattern():
    # reference: scipy's a + b. b's pattern inside a's (a viscous tangent on the beams' pattern, a
    # tangent on the beams' and a contact's): the result keeps a's pattern, explicit zeros too, and
    # the positions found once serve new values; b outside a's pattern: the union, as before
    from pcslab.fem.assembly import SubpatternSum

    rng = np.random.default_rng(4)
    a = _matrix(rng)
    a.data[:5] = 0.0  # explicit zeros stay stored
    inside = sp.csr_matrix(a, copy=True)
    inside.data = rng.normal(size=inside.nnz)
    inside = sp.csr_matrix(sp.triu(inside))  # a part of a's pattern
    inside.sort_indices()
    add = SubpatternSum()
    for _ in range(2):
        inside.data = rng.normal(size=inside.nnz)
        got = add(a, inside)
        np.testing.assert_array_equal(got.indptr, a.indptr)
        np.testing.assert_array_equal(got.indices, a.indices)
        np.testing.assert_allclose(got.toarray(), (a + inside).toarray(), rtol=0, atol=1e-15)
    outside = _matrix(rng, symmetric_pattern=False)
    got = add(a, outside)
    np.testing.assert_allclose(got.toarray(), (a + outside).toarray(), rtol=0, atol=1e-15)
    assert got.nnz >= a.nnz


def test_contributions_alternating_their_keys_add_onto_the_pattern_each_at_its_own_positions():
    # the positions of the last few contributions' keys are kept: two contributions in turn (the
    # plates and a second term), each checked against scipy's sum
    from pcslab.fem.assembly import SparsityPattern

    rng = np.random.default_rng(5)
    elements = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    pattern = SparsityPattern(elements, 24)
    diagonal = sp.coo_matrix((np.ones(24), (np.arange(24), np.arange(24))), shape=(24, 24))
    block = sp.coo_matrix((rng.normal(size=3), ([0, 6, 7], [6, 0, 1])), shape=(24, 24))
    for _ in range(3):
        for extra in (diagonal, block):
            K = pattern.matrix(rng.normal(size=(4, 12, 12)))
            expected = (K + extra).toarray()
            got = pattern.add(K, extra)
            assert got.nnz == pattern.nnz
            np.testing.assert_allclose(got.toarray(), expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("symmetric", [True, False])
def test_a_retry_keeps_ldlts_analysis_and_redoes_lus(monkeypatch, symmetric):
    # LDL^T (mtype -2) has no scaling or matching, so its analysis is the pattern's alone and a
    # failed step's retry keeps it; LU's scaling and matching come from the values, so it is redone.
    # Either way the retry's solve is the matrix's: checked against scipy's solve
    pytest.importorskip("pypardiso", reason="MKL PARDISO is installed on x86-64 only")
    import scipy.sparse.linalg as spla

    from pcslab.fem.linalg import pardiso
    from pcslab.fem.linalg.registry import before_retry

    phases = []
    real = pardiso._pardiso_phase
    monkeypatch.setattr(pardiso, "_pardiso_phase", lambda s, A, b, phase: phases.append(phase) or real(s, A, b, phase))
    rng = np.random.default_rng(6)
    K = _matrix(rng, n=30)
    K = sp.csr_matrix(K + K.T + 30 * sp.eye(30))  # symmetric, diagonally dominant
    lu = pardiso.PardisoLU(symmetric=symmetric)
    lu.factor(K)
    before_retry(lu)
    b = rng.normal(size=30)
    x = lu.factor(K)(b)
    np.testing.assert_allclose(x, spla.spsolve(K.tocsc(), b), rtol=1e-10)
    assert [p for p in phases if p != 33] == ([12, 22] if symmetric else [12, 12])


def test_stabilised_steps_sharing_their_blocks_are_the_steps_each_made_afresh():
    # reference: scipy's slices of C = beta (lam / dlam) K_b and the plain sum K_ff + C_ff. Steps of
    # one problem share the bending tangent's free block and the sum's positions (ViscousBlocks);
    # each step's values are its own
    from pcslab.fem.viscous import ViscousBlocks, ViscousStabilisation

    rng = np.random.default_rng(7)
    n = 40
    free, fixed = np.arange(0, n, 2), np.arange(1, n, 2)
    K = _matrix(rng, n)  # the tangent: the beams' pattern and more
    shared = ViscousBlocks(free)
    for lam, dlam in ((0.5, 0.1), (0.6, 0.05), (0.7, 0.02)):
        K_b = sp.csr_matrix(sp.triu(K))  # on a part of K's pattern
        K_b.data = rng.normal(size=K_b.nnz)
        K_b.sort_indices()
        du_p = rng.normal(size=len(fixed))
        K.data = rng.normal(size=K.nnz)
        K_ff = K[free][:, free]
        C = (1e-3 * lam / dlam) * K_b
        step = ViscousStabilisation(K_b, 1e-3, lam, dlam, free, fixed, du_p, shared)
        np.testing.assert_allclose(step.C_ff.toarray(), C[free][:, free].toarray(), rtol=0, atol=1e-15)
        np.testing.assert_allclose(step.prescribed, C[free][:, fixed] @ du_p, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(step.added_to(K_ff).toarray(), (K_ff + C[free][:, free]).toarray(), atol=1e-15)
        alone = ViscousStabilisation(K_b, 1e-3, lam, dlam, free, fixed, du_p)
        np.testing.assert_array_equal(alone.added_to(K_ff).toarray(), step.added_to(K_ff).toarray())
