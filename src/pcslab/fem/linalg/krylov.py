"""Preconditioned conjugate gradients, and the load cases that are really independent.

CG as in Saad, *Iterative Methods for Sparse Linear Systems* (2003), Algorithm 9.1, stopped on
the true relative residual ``||b - A x|| <= tol ||b||`` (the recursively updated residual, checked
against the true one at the end).

Load cases that are multiples or combinations of others (a compression's strain levels all scale
one prescribed displacement) need no solve of their own: :func:`independent_columns` finds a
basis of the right-hand sides, each basis vector is solved once, and the cases are recombined.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: singular values of the unit-normalised right-hand sides below this (relative) are dependent
RANK_TOLERANCE = 1e-12


@dataclass(frozen=True)
class CGResult:
    x: np.ndarray
    iterations: int
    relative_residual: float


def pcg(A, b: np.ndarray, precondition, tolerance: float, max_iterations: int, x0=None) -> CGResult:
    """Solve the SPD ``A x = b`` by CG preconditioned with ``precondition(r) -> z``, from ``x0``
    (default zero)."""
    norm_b = float(np.linalg.norm(b))
    if norm_b == 0.0:
        return CGResult(np.zeros_like(b), 0, 0.0)
    x = np.zeros_like(b) if x0 is None else np.array(x0, dtype=b.dtype)
    r = b.copy() if x0 is None else b - A @ x
    goal = tolerance * norm_b
    if np.linalg.norm(r) <= goal:  # the start is already the answer
        return CGResult(x, 0, float(np.linalg.norm(r)) / norm_b)
    z = precondition(r)
    p = z.copy()
    rz = float(r @ z)
    k = 0
    while k < max_iterations:
        q = A @ p
        alpha = rz / float(p @ q)
        x += alpha * p
        r -= alpha * q
        k += 1
        if np.linalg.norm(r) <= goal:
            break
        z = precondition(r)
        rz_next = float(r @ z)
        p *= rz_next / rz
        p += z
        rz = rz_next
    true = float(np.linalg.norm(b - A @ x)) / norm_b
    return CGResult(x, k, true)


def independent_columns(b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``b (n, k)`` as ``basis (n, r) @ coefficients (r, k)`` with ``r`` its numerical rank.

    The columns are normalised first, so a small load case is kept as exactly as a large one;
    the basis is the leading left singular vectors of the normalised columns.
    """
    norms = np.linalg.norm(b, axis=0)
    live = norms > 0
    coefficients = np.zeros((0, b.shape[1]))
    if not live.any():
        return np.zeros((b.shape[0], 0)), coefficients
    unit = b[:, live] / norms[live]
    U, S, Vt = np.linalg.svd(unit, full_matrices=False)
    rank = int(np.sum(S > RANK_TOLERANCE * S[0]))
    coefficients = np.zeros((rank, b.shape[1]))
    coefficients[:, live] = (S[:rank, None] * Vt[:rank]) * norms[live]
    return U[:, :rank], coefficients
