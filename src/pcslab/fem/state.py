"""The state of a large-displacement solve: nodal translations, nodal rotations, load factor.

Immutable: a Newton iteration or a step makes a new :class:`State`, it never edits one. The
unknown increments are translations and spatial spins, applied as ``U + du`` and
``exp(S(dw)) Rn``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pcslab.fem.dofs import DOFS_PER_NODE
from pcslab.fem.rotations import exp_so3, log_so3


def move(U: np.ndarray, Rn: np.ndarray, du: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(U, Rn)`` moved by the dof increment ``du`` ``(n_dofs,)``: translations added, spins
    composed onto the rotations (``exp(S(dw)) Rn``)."""
    d = du.reshape(-1, DOFS_PER_NODE)
    return U + d[:, :3], exp_so3(d[:, 3:]) @ Rn


@dataclass(frozen=True, eq=False)
class State:
    """``U (n, 3)`` um, ``Rn (n, 3, 3)`` nodal rotation matrices, ``lam`` the load factor (or a
    pseudo-time)."""

    U: np.ndarray
    Rn: np.ndarray
    lam: float = 0.0

    def __post_init__(self):
        self.U.setflags(write=False)
        self.Rn.setflags(write=False)

    @classmethod
    def initial(cls, n_nodes: int) -> State:
        """The undeformed state at load factor 0."""
        return cls(np.zeros((n_nodes, 3)), np.broadcast_to(np.eye(3), (n_nodes, 3, 3)).copy(), 0.0)

    def moved(self, du: np.ndarray) -> State:
        """This state moved by the dof increment ``du`` ``(n_dofs,)``: translations added, spins
        composed onto the rotations; the load factor unchanged."""
        return State(*move(self.U, self.Rn, du), self.lam)

    def at(self, lam: float) -> State:
        """The same displacements at load factor ``lam``."""
        return replace(self, lam=float(lam))

    def displacement_vector(self) -> np.ndarray:
        """``(n_dofs,)`` with translations and the rotation vectors of the nodal rotations."""
        return np.concatenate([self.U, log_so3(self.Rn)], axis=1).ravel()
