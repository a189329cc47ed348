"""Viscous stabilisation of one load step: the second contribution to the residual, after the beams.

Forces ``C d`` on the step's increment ``d`` (prescribed dofs included), with
``C = beta (lam / dlam) K_b`` and ``K_b`` the bending and torsion part of the material tangent
at the step's start: stiffness-proportional damping in the pseudo-time ``lam``, zero on rigid
motions and on stretching. Along a smooth path these forces are of relative size ``beta``
whatever the step; a local snap-through, which has no nearby static state, is carried over a
load-factor interval of about ``beta lam``.

Unlike the contributions of :mod:`pcslab.fem.equations`, which depend on a state, it depends on
the increment since the step began (``d``, the sum of the Newton updates, spins included), so it
is made for one step and given that increment.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from pcslab.fem.assembly import SubpatternSum
from pcslab.fem.blocks import FreeBlock


class ViscousBlocks:
    """What one problem's stabilised steps share: the bending tangent's free block and its sum onto
    the tangent's, by positions worked out once per pattern, not once per step (a step's
    ``K_b`` keeps the beams' pattern; with cells' pulls the tangent's is larger, and finding
    ``K_b``'s entries in it took 6 s of F_c = 100 nN's 128 s of Newton)."""

    def __init__(self, free: np.ndarray):
        self.free_block = FreeBlock(free)
        self.sum = SubpatternSum()


class ViscousStabilisation:
    """``beta``'s viscous forces of the step from ``lam0`` to ``lam`` on the free dofs (``blocks``:
    the problem's :class:`ViscousBlocks`, shared by its steps)."""

    def __init__(
        self,
        K_b: sp.csr_matrix,
        beta: float,
        lam: float,
        dlam: float,
        free: np.ndarray,
        fixed: np.ndarray,
        du_prescribed: np.ndarray,
        blocks: ViscousBlocks | None = None,
    ):
        blocks = blocks or ViscousBlocks(free)
        self.C = (beta * abs(lam) / abs(dlam)) * K_b
        self.free, self.fixed, self.du_p = free, fixed, du_prescribed
        self.C_ff = blocks.free_block(self.C)
        d = np.zeros(self.C.shape[0])
        d[fixed] = du_prescribed
        self.prescribed = (self.C @ d)[free]  # the plate's share of the increment
        self._sum = blocks.sum

    def residual(self, d_free: np.ndarray) -> np.ndarray:
        """Forces on the free dofs ``(n_free,)`` for the free dofs' increment ``d_free``."""
        return self.C_ff @ d_free + self.prescribed

    def added_to(self, K_ff: sp.csr_matrix) -> sp.csr_matrix:
        """``K_ff + C_ff`` (``C_ff``: the forces' derivative in the free dofs), every stored entry of
        both kept (the pattern, and so the factorisation's analysis, stays that of ``K_ff``, which
        holds the beams' pattern)."""
        return self._sum(K_ff, self.C_ff)

    def work(self, d_free: np.ndarray) -> float:
        """The work of the viscous forces over the step (they act on the free dofs), uN um."""
        d = np.zeros(self.C.shape[0])
        d[self.free], d[self.fixed] = d_free, self.du_p
        return float(d_free @ (self.C @ d)[self.free])
