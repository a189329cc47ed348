"""Cells as constant-tension cables between node pairs: follower forces in large displacements.

A cell attached at nodes A and B pulls them together with a force of constant magnitude F along
the *current* line between them (force-limited cells, Freyman 2002): at A ``F e``, at B ``-F e``
with ``e = (x_B - x_A) / l``. The pair is self-equilibrated in every configuration, so a
free-floating scaffold held by a statically determinate 3-2-1 set of supports stays unloaded
there. The forces derive from the potential ``F l`` (a cable of constant tension), so they are
conservative and their stiffness ``F / l (I - e e^T)`` is symmetric.

That stiffness is in the tangent. It is far from negligible: ``F / l`` of a 25 nN cell over 30 um
is a tenth of the lattice's own stiffness at the cell (k_ce about 0.007 N/m), and Newton without
it needed 156 iterations and stabilised steps at 20 nN where it needs a few. The tangent's
sparsity pattern then changes with the cells' attachments, so each time step of a culture redoes
the factorisation's analysis.

**Below a span ``shortest_um``** the cable becomes a linear spring of zero rest length with the
same force at that span, ``F d / shortest_um``: the potential ``F (l^2 + s^2) / (2 s)`` meets
``F l`` with its slope at ``l = s``. A constant force along ``e`` has no limit as A and B meet,
and its stiffness ``F / l`` none either: a cell whose struts give way pulls its two attachment
points onto each other and through, and Newton cannot follow (a 3^3 culture stopped at day 4.8 so,
one span at 0.001 um). The spring ends that at a state the struts can hold. The culture sets
``shortest_um`` to the struts' diameter: closer than that the two struts would touch, which no
culture models yet.

Between two sets of pulls (the cells pulling before and after a time step's re-attachments) the
load factor ``lam`` blends them, ``(1 - lam) before + lam after``, so the adaptive load stepping
of :func:`~pcslab.fem.paths.step_load_factor` can take a time step in several if it must.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from pcslab.fem.dofs import DOFS_PER_NODE


def pair_forces(n_dofs: int, a, b, pull_at_a: np.ndarray) -> np.ndarray:
    """Forces ``pull_at_a (n, 3)`` at nodes ``a`` and their opposites at ``b``, as a load vector."""
    k = np.arange(3)
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    dofs = np.concatenate([DOFS_PER_NODE * a[:, None] + k, DOFS_PER_NODE * b[:, None] + k], axis=1)
    return np.bincount(dofs.ravel(), weights=np.hstack([pull_at_a, -pull_at_a]).ravel(), minlength=n_dofs)


class Pulls:
    """Node pairs ``a``, ``b`` ``(n,)`` pulled together by ``force_uN`` ``(n,)``; below a span of
    ``shortest_um`` as a spring to zero length (see the module's notes)."""

    def __init__(self, a=(), b=(), force_uN=(), shortest_um: float = 0.0):
        self.a = np.asarray(a, dtype=np.int64)
        self.b = np.asarray(b, dtype=np.int64)
        self.force_uN = np.broadcast_to(np.asarray(force_uN, float), self.a.shape).copy()
        self.shortest_um = float(shortest_um)

    def _lines(self, X, U):
        """The A-B vectors ``d``, their lengths and the pulls' ``F / max(l, s)``: the force at A is
        that factor times ``d``."""
        d = X[self.b] + U[self.b] - X[self.a] - U[self.a]
        length = np.linalg.norm(d, axis=1)
        return d, length, self.force_uN / np.maximum(length, self.shortest_um)

    def _dofs(self) -> np.ndarray:
        """The translation dofs of A then B, ``(n, 6)``."""
        k = np.arange(3)
        return np.concatenate([DOFS_PER_NODE * self.a[:, None] + k, DOFS_PER_NODE * self.b[:, None] + k], axis=1)

    def residual(self, X: np.ndarray, U: np.ndarray, n_dofs: int) -> np.ndarray:
        """Their contribution to the residual: minus the forces they apply, ``(n_dofs,)``."""
        if not len(self.a):
            return np.zeros(n_dofs)
        d, _, per_um = self._lines(X, U)
        return -pair_forces(n_dofs, self.a, self.b, per_um[:, None] * d)  # at A, towards B

    def tangent(self, X: np.ndarray, U: np.ndarray, n_dofs: int) -> sp.csr_matrix:
        """The Hessian of ``F l``: ``F / l (I - e e^T)`` on A-A and B-B, its negative on A-B; below
        the shortest span the spring's ``F / s I``."""
        if not len(self.a):
            return sp.csr_matrix((n_dofs, n_dofs))
        d, length, per_um = self._lines(X, U)
        cable = length >= self.shortest_um
        e = d / np.where(length > 0, length, 1.0)[:, None]
        P = per_um[:, None, None] * (np.eye(3)[None] - cable[:, None, None] * e[:, :, None] * e[:, None, :])
        blocks = np.block([[P, -P], [-P, P]])  # (n, 6, 6)
        dofs = self._dofs()
        rows = np.repeat(dofs, 6, axis=1).ravel()
        cols = np.tile(dofs, (1, 6)).ravel()
        return sp.csr_matrix((blocks.ravel(), (rows, cols)), shape=(n_dofs, n_dofs))


class CellTension:
    """A residual contribution (:mod:`pcslab.fem.equations`): the pulls ``before`` and ``after``
    a time step, blended by the load factor."""

    symmetric_tangent = True

    def __init__(self, nodes: np.ndarray):
        self.X = np.asarray(nodes, float)
        self.n_dofs = DOFS_PER_NODE * len(self.X)
        self.before = Pulls()
        self.after = Pulls()

    def step_to(self, pulls: Pulls) -> None:
        """The next time step pulls with ``pulls``, from those of the last."""
        self.before, self.after = self.after, pulls

    def force_scale(self) -> float:
        forces = [p.force_uN.max() for p in (self.before, self.after) if len(p.a)]
        return max(forces, default=0.0)

    def residual(self, U, Rn, lam):
        r = self.after.residual(self.X, U, self.n_dofs)
        if lam < 1.0:
            r = lam * r + (1.0 - lam) * self.before.residual(self.X, U, self.n_dofs)
        return r

    def tangent(self, U, Rn, lam):
        """``lam`` after's Hessian and ``1 - lam`` before's, on the pattern of both at every
        ``lam`` (explicit zeros for before's at 1): a time step's sub-steps then share one sparsity
        pattern, and its factorisation's analysis. At 1 the pattern had been after's alone, so a
        stabilised time step taken in two went through three patterns: three analyses (0.7 s each
        against 0.27 s for a numerical factorisation on the nominal culture's 242,064 dofs)."""
        after = self.after.tangent(self.X, U, self.n_dofs).tocoo()
        before = self.before.tangent(self.X, U, self.n_dofs).tocoo()
        # each key holds at most one entry of each, so the sum is scipy's lam A + (1 - lam) B
        # entry for entry, and at 1 it is A's own values
        weights = (lam, 1.0 - lam) if lam < 1.0 else (1.0, 0.0)
        values = np.concatenate([weights[0] * after.data, weights[1] * before.data])
        keys = (np.concatenate([after.row, before.row]), np.concatenate([after.col, before.col]))
        return sp.coo_matrix((values, keys), shape=(self.n_dofs, self.n_dofs)).tocsr()  # explicit zeros kept
