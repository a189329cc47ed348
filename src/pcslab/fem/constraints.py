"""Supports: fixed dofs, prescribed displacements and symmetry planes (immutable builders)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pcslab.errors import InputError
from pcslab.fem.dofs import node_dofs, node_indices

#: Dofs held on a symmetry plane normal to each axis: the normal translation and the two
#: rotations about in-plane axes.
SYMMETRY_DOFS = {"x": ("ux", "ry", "rz"), "y": ("uy", "rx", "rz"), "z": ("uz", "rx", "ry")}


@dataclass(frozen=True)
class Constraints:
    """Prescribed dof values; a later entry for the same dof replaces an earlier one.

    >>> bc = Constraints().fix(bottom).prescribe(top, "uy", -1.0).symmetry(left, "x")
    """

    dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    values: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def _add(self, dofs: np.ndarray, value) -> Constraints:
        vals = np.broadcast_to(np.asarray(value, dtype=float), dofs.shape)
        if not np.all(np.isfinite(vals)):
            raise InputError("prescribed displacements must be finite")
        return Constraints(np.concatenate([self.dofs, dofs]), np.concatenate([self.values, vals]))

    def fix(self, nodes, dofs="all") -> Constraints:
        """Hold ``dofs`` (names, ``"all"``, ``"translations"``, ``"rotations"``) at zero."""
        return self._add(node_dofs(nodes, dofs), 0.0)

    def prescribe(self, nodes, dofs, value) -> Constraints:
        """Impose ``value`` (um or rad) on ``dofs`` of ``nodes``."""
        return self._add(node_dofs(nodes, dofs), value)

    def symmetry(self, nodes, axis: str) -> Constraints:
        """Symmetry about the plane normal to ``axis``: e.g. on x = 0, ux = ry = rz = 0."""
        if axis not in SYMMETRY_DOFS:
            raise InputError(f"symmetry axis must be one of {tuple(SYMMETRY_DOFS)}, got {axis!r}")
        return self._add(node_dofs(nodes, SYMMETRY_DOFS[axis]), 0.0)

    def resolved(self, n_dofs: int) -> tuple[np.ndarray, np.ndarray]:
        """Unique constrained dofs (sorted) and their values, the last entry winning."""
        outside = self.dofs[(self.dofs < 0) | (self.dofs >= n_dofs)]
        if len(outside):
            raise InputError(f"a support on node {int(outside[0]) // 6}, outside the model's {n_dofs // 6} nodes")
        rev_dofs = self.dofs[::-1]
        dofs, first = np.unique(rev_dofs, return_index=True)
        return dofs, self.values[::-1][first]


@dataclass(frozen=True)
class Loads:
    """Nodal forces (uN) and moments (uN um), accumulated: loads on the same dof add up."""

    dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    values: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def add(self, nodes, dofs, value) -> Loads:
        d = node_dofs(nodes, dofs)
        v = np.broadcast_to(np.asarray(value, dtype=float), d.shape)
        if not np.all(np.isfinite(v)):
            raise InputError(f"loads must be finite, got {v[~np.isfinite(v)][0].item()!r}")
        return Loads(np.concatenate([self.dofs, d]), np.concatenate([self.values, v]))

    def force(self, nodes, fx=0.0, fy=0.0, fz=0.0, mx=0.0, my=0.0, mz=0.0) -> Loads:
        """The same force and moment on every node of ``nodes``."""
        nodes = node_indices(nodes)
        vals = np.tile([fx, fy, fz, mx, my, mz], len(nodes))
        return self.add(nodes, "all", vals)

    def vector(self, n_dofs: int) -> np.ndarray:
        outside = self.dofs[(self.dofs < 0) | (self.dofs >= n_dofs)]
        if len(outside):
            raise InputError(f"a load on node {int(outside[0]) // 6}, outside the model's {n_dofs // 6} nodes")
        f = np.zeros(n_dofs)
        np.add.at(f, self.dofs, self.values)
        return f
