"""Results of a linear solution: displacements, reactions, element forces, stresses, energy."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from pcslab.fem.beam import local_stiffness, to_local_vectors
from pcslab.fem.dofs import DOFS_PER_NODE, element_dofs

#: Column names of the element end forces, in local axes (internal resultants, tension positive).
FORCE_NAMES = ("N", "Vy", "Vz", "T", "My", "Mz")


@dataclass(frozen=True, eq=False)
class Solution:
    """One load case: displacements ``u``, applied loads ``f`` and reactions ``r``, all ``(n_dofs,)``.

    Units: um, rad, uN, uN um, MPa.
    """

    model: object
    u: np.ndarray
    f: np.ndarray
    r: np.ndarray

    @property
    def displacements(self) -> np.ndarray:
        """``(n_nodes, 3)`` translations (um)."""
        return self.u.reshape(-1, DOFS_PER_NODE)[:, :3]

    @property
    def rotations(self) -> np.ndarray:
        """``(n_nodes, 3)`` rotations (rad)."""
        return self.u.reshape(-1, DOFS_PER_NODE)[:, 3:]

    @property
    def reactions(self) -> np.ndarray:
        """``(n_nodes, 6)`` support reactions (uN, uN um); zero at unconstrained dofs."""
        return self.r.reshape(-1, DOFS_PER_NODE)

    @cached_property
    def end_forces(self) -> np.ndarray:
        """Internal resultants ``(e, 2, 6)`` at ends i and j in local axes: N, Vy, Vz, T, My, Mz.

        N is positive in tension. They are the element's local nodal forces ``k T u_e``,
        negated at end i, so that both ends carry the resultant acting on the cut face whose
        outward normal is +x.
        """
        p = self.model.properties
        ue = self.u[element_dofs(self.model.elements)]
        f_local = np.einsum("nij,nj->ni", local_stiffness(p), to_local_vectors(ue, p.R))
        return np.stack([-f_local[:, :6], f_local[:, 6:]], axis=1)

    @property
    def axial_force(self) -> np.ndarray:
        """``(e,)`` axial force (uN), tension positive."""
        return self.end_forces[:, 1, 0]

    @cached_property
    def max_fibre_stress(self) -> np.ndarray:
        """``(e,)`` largest outer-fibre ``|sigma| = |N| / A + |M| c / I`` over both ends (MPa)."""
        p = self.model.properties
        F = self.end_forces
        bending = np.hypot(F[:, :, 4], F[:, :, 5]).max(axis=1)
        return np.abs(F[:, 1, 0]) / p.A + bending * p.c / p.Iy

    @cached_property
    def strain_energy(self) -> float:
        """``U = u^T K u / 2 = u^T (f + r) / 2`` (uN um = pJ), since ``K u = f + r``."""
        return float(0.5 * self.u @ (self.f + self.r))

    def summary(self) -> dict:
        d = np.linalg.norm(self.displacements, axis=1)
        return {
            "max_displacement_um": float(d.max()),
            "strain_energy_pJ": self.strain_energy,
            "max_fibre_stress_MPa": float(self.max_fibre_stress.max()),
        }
