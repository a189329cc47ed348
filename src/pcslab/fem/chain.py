"""Solves along chains of beam elements (a strut of ``m`` collinear elements), batched over chains.

The ``m - 1`` interior nodes of a chain touch only their neighbours, so its interior stiffness
``K_ii`` is block tridiagonal with 6 x 6 blocks. With element ``j``'s local stiffness split as
``[[A_j, B_j], [B_j^T, C_j]]``, interior node ``p`` (the chain's node ``p + 1``) has the diagonal
block ``D_p = C_p + A_{p+1}`` and couples to ``p + 1`` through ``B_{p+1}``.

Block Gaussian elimination without pivoting (the block Thomas algorithm; Golub & Van Loan,
*Matrix Computations*, 4th ed., section 4.5) is stable here because ``K_ii`` is symmetric
positive definite: every eliminated pivot ``W_p = D_p - B_p^T W_{p-1}^-1 B_p`` is a Schur
complement of it, and so positive definite too. It costs ``O(m)`` 6 x 6 products per chain where
a dense factorisation of ``K_ii`` costs ``O(m^3)``, and it keeps ``O(m)`` blocks, not ``O(m^2)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ChainFactor:
    """The eliminated interior stiffness of ``g`` chains of ``m`` elements.

    ``pivots_inv (g, m-1, 6, 6)``: the inverses of the eliminated pivots ``W_p``;
    ``couplings (g, m-2, 6, 6)``: ``B_{p+1}``, interior node ``p`` to ``p + 1``.
    """

    pivots_inv: np.ndarray
    couplings: np.ndarray

    @classmethod
    def from_elements(cls, k: np.ndarray) -> ChainFactor:
        """Factor the interior of chains of local element stiffnesses ``k (g, m, 12, 12)``."""
        A, B, C = k[:, :, :6, :6], k[:, :, :6, 6:], k[:, :, 6:, 6:]
        D = C[:, :-1] + A[:, 1:]  # (g, m-1, 6, 6)
        couplings = np.ascontiguousarray(B[:, 1:-1])  # (g, m-2, 6, 6)
        pivots_inv = np.empty_like(D)
        W = D[:, 0]
        for p in range(D.shape[1]):  # over the divisions of one chain, all chains at once
            if p:
                U = couplings[:, p - 1]
                W = D[:, p] - U.transpose(0, 2, 1) @ pivots_inv[:, p - 1] @ U
            inv = np.linalg.inv(W)
            pivots_inv[:, p] = 0.5 * (inv + inv.transpose(0, 2, 1))
        return cls(pivots_inv, couplings)

    def take(self, labels: np.ndarray) -> ChainFactor:
        """The factors of chains ``labels`` (one per row, repeats allowed)."""
        return ChainFactor(self.pivots_inv[labels], self.couplings[labels])

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """``K_ii^-1 rhs`` for ``rhs (g, m-1, 6, k)``, one right-hand side block per chain."""
        Winv, U = self.pivots_inv, self.couplings
        n = rhs.shape[1]
        y = np.empty_like(rhs, dtype=float)
        y[:, 0] = rhs[:, 0]
        for p in range(1, n):  # forward elimination
            y[:, p] = rhs[:, p] - U[:, p - 1].transpose(0, 2, 1) @ (Winv[:, p - 1] @ y[:, p - 1])
        x = np.empty_like(y)
        x[:, n - 1] = Winv[:, n - 1] @ y[:, n - 1]
        for p in range(n - 2, -1, -1):  # back substitution
            x[:, p] = Winv[:, p] @ (y[:, p] - U[:, p] @ x[:, p + 1])
        return x


def condensed_chains(k: np.ndarray) -> tuple[np.ndarray, np.ndarray, ChainFactor]:
    """The exact condensation of chains of element stiffnesses ``k (g, m, 12, 12)`` (``m >= 2``) onto
    their end nodes: ``S (g, 12, 12)``, ``X = K_ii^-1 K_ib (g, 6(m-1), 12)`` and the interior factor.

    ``K_ib`` has two nonzero blocks: the first interior node couples to end 0 through ``B_0^T``,
    the last to end ``m`` through ``B_{m-1}``; then ``S = K_bb - K_bi X`` with
    ``K_bb = diag(A_0, C_{m-1})``.
    """
    g, m = k.shape[:2]
    factor = ChainFactor.from_elements(k)
    rhs = np.zeros((g, m - 1, 6, 12))
    rhs[:, 0, :, :6] = k[:, 0, 6:, :6]  # B_0^T
    rhs[:, -1, :, 6:] = k[:, -1, :6, 6:]  # B_{m-1}
    X = factor.solve(rhs)
    S = np.zeros((g, 12, 12))
    S[:, :6, :6] = k[:, 0, :6, :6]
    S[:, 6:, 6:] = k[:, -1, 6:, 6:]
    S[:, :6] -= k[:, 0, :6, 6:] @ X[:, 0]  # B_0 X_first
    S[:, 6:] -= k[:, -1, 6:, :6] @ X[:, -1]  # B_{m-1}^T X_last
    return 0.5 * (S + S.transpose(0, 2, 1)), X.reshape(g, 6 * (m - 1), 12), factor
