"""The one interface of every reduction from a full model's dofs to a smaller system's.

Two reductions exist: the exact static condensation of strut interiors
(:class:`pcslab.fem.condense.StrutCondensation`, linear solves) and the coarser mesh of the same
struts (:class:`pcslab.mesh.reduction.Reduction`, large displacements). Both read the same way:

    r = reduction(...)
    K_r, F_r = ..., r.loads(F)          # loads on the full model's dofs -> the reduced system's
    fixed_r = r.dofs(fixed)             # dofs of retained nodes -> their reduced numbers
    U = r.expand(U_r, F)                # the reduced solution back on every node
"""

from __future__ import annotations

from typing import Protocol

import numpy as np


class DofReduction(Protocol):
    def dofs(self, full_dofs: np.ndarray) -> np.ndarray:
        """Dofs of retained nodes, in the full numbering -> the same dofs in the reduced one."""

    def loads(self, F: np.ndarray) -> np.ndarray:
        """A load vector (or ``(n_dofs, k)`` matrix) on the full model -> on the reduced system."""

    def expand(self, U_r: np.ndarray, F: np.ndarray | None = None) -> np.ndarray:
        """The reduced system's solution -> displacements of every node of the full model
        (``F``, the full loads, where the interior response depends on them)."""
