"""Node-to-plane contact with a rigid plate: a penalty force on the nodes that pass its plane.

The plate is the plane ``x[axis] = plane + lam * travel`` (it moves with the load factor, as the
prescribed displacements do). A node of ``nodes`` at ``x = X + U`` penetrates by

    g = side * (x[axis] - plane - lam * travel)        (side = +1: no node above the plane)

and, in contact, the plate pushes it back with the normal force ``k g`` (the penalty method:
Wriggers, *Computational Contact Mechanics*, 2nd ed., Springer 2006). On a rough plate a node
in contact also sticks: its two in-plane coordinates are held by penalty springs
``k (x_t - a_t)`` at its anchor ``a_t``, where it reached the plane (interpolated linearly in
the gap between the last converged state and the one at which it is found beyond: no slip, i.e.
unlimited friction, what ``rough`` means for the nodes that start on the plate, which are held
laterally). On a frictionless plate only the normal force acts. Rotations are free either way
(a node touches the plate at a point).

Which nodes are in contact is an active set, held fixed while Newton iterates and updated only
at a converged state (the active set strategy of contact solvers, Wriggers 2006): nodes beyond the plane
join it, nodes it pulls (``g < 0``, a tensile contact force) leave it, and Newton goes on from
there until the set no longer changes. For a fixed set the residual is smooth and the tangent
below exact, so Newton converges quadratically; letting the set follow each iterate instead
makes it cycle, a node caught by the plate in one iterate and released in the next, in the
buckling lattice.

As a residual contribution (added to the internal forces, ``r = f_int + r_c - lam F``):

* ``residual``: ``side k g`` on the normal dof and ``k (x_t - a_t)`` on the in-plane dofs of the
  nodes in contact;
* ``tangent``: its derivative with respect to the nodal translations, ``k`` on those dofs'
  diagonal;
* ``load_rate``: its derivative with respect to the load factor at fixed ``U``, ``-k travel`` on
  the normal dof (the arc-length method's load direction);
* ``settle`` (update the set at a converged state), ``revert`` (back to the last converged
  state's set and anchors) and ``commit`` (a step converged: keep them).

At equilibrium a node in contact carrying the normal force ``f`` sits ``f / k`` beyond the plane:
the penetration is the price of the penalty, bounded by the largest nodal contact force over
``k``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from pcslab.errors import InputError

#: the penalty over the axial stiffness E A / L of the stiffest element. A node's stiffness
#: against moving into the plate is at most a few E A / L (bending is softer still: 12 E I / L^3
#: = 0.75 (t / L)^2 E A / L for a round strut of thickness t), so this makes the plate 1,000x
#: stiffer than anything the node is attached to: the penetration is at most 1e-3 of the motion
#: the same force would cause in the stiffest strut, and a node in contact follows the plate to
#: within that. The tangent's largest entry grows by about 1e3, well inside what the double
#: precision LU resolves at the Newton tolerance: the README's Kelvin crush (4^3 corner to 0.8)
#: takes the same path in the same 293 Newton iterations with the factor 1e2, 1e3 or 1e4, only
#: the penetration scaling as 1 / k (3e-4 to 3e-6 um; 1e1: 314 iterations, 3e-3 um).
PENALTY_FACTOR = 1e3


def contact_penalty(model, factor: float | None = None) -> float:
    """The penalty stiffness (uN/um): ``factor`` (default ``PENALTY_FACTOR``) times the largest
    element E A / L of ``model``."""
    p = model.properties
    return float((PENALTY_FACTOR if factor is None else factor) * np.max(p.E * p.A / p.L))


class PlateContact:
    """A rigid plate's normal plane and the nodes that must not pass it.

    Parameters
    ----------
    X : (n_nodes, 3) reference coordinates (um)
    nodes : (m,) node indices that may touch the plate (not those moved by it)
    axis : 0, 1, 2, the plate normal
    plane_um : plate position along ``axis`` at load factor 0
    travel_um : plate displacement along ``axis`` per unit load factor (negative: moving down)
    side : +1 if the nodes must stay below the plane (a top plate), -1 above it (a bottom plate)
    penalty : k (uN/um), see :func:`contact_penalty`
    stick : hold nodes in contact in-plane (rough plate) or not (frictionless)
    """

    #: its tangent, ``k`` on the contact dofs' diagonal, is symmetric
    symmetric_tangent = True

    def __init__(
        self,
        X: np.ndarray,
        nodes,
        axis: int,
        plane_um: float,
        travel_um: float = 0.0,
        side: int = 1,
        penalty: float = 1.0,
        stick: bool = False,
    ):
        if side not in (1, -1):
            raise InputError(f"side must be +1 (nodes below the plate) or -1 (above it), got {side}")
        if not penalty > 0:
            raise InputError(f"the contact penalty must be positive, got {penalty}")
        self.X = np.asarray(X, float)
        self.nodes = np.asarray(nodes, dtype=np.int64)
        self.axis, self.side, self.stick = int(axis), int(side), bool(stick)
        self.plane, self.travel, self.k = float(plane_um), float(travel_um), float(penalty)
        self.lateral = np.array([b for b in range(3) if b != self.axis])
        self.n_dofs = 6 * len(self.X)
        self.active = np.zeros(len(self.nodes), dtype=bool)  # in contact (the current iterations')
        self._left = self.active.copy()  # nodes that left the set in this step
        # in-plane anchors of the nodes in contact (rough plate)
        self.anchor = self.X[self.nodes][:, self.lateral].copy()
        # the last converged state: the set, the anchors, in-plane positions and penetrations
        self._committed = self.active.copy()
        self._anchor = self.anchor.copy()
        self._lateral0 = self.anchor.copy()
        self._gap0 = self.penetration(np.zeros_like(self.X), 0.0)

    # -- geometry ------------------------------------------------------------------------------
    def plane_at(self, lam: float) -> float:
        return self.plane + lam * self.travel

    def penetration(self, U: np.ndarray, lam: float) -> np.ndarray:
        """``(m,)`` distance of each candidate node beyond the plane (negative: a gap)."""
        x = self.X[self.nodes, self.axis] + U[self.nodes, self.axis]
        return self.side * (x - self.plane_at(lam))

    # -- the residual contribution ---------------------------------------------------------------
    def residual(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> np.ndarray:
        """``(n_dofs,)`` the plate's forces on the nodes in contact, with the residual's sign."""
        on = self.active
        r = np.zeros(self.n_dofs)
        if not on.any():
            return r
        nodes = self.nodes[on]
        r[6 * nodes + self.axis] = self.side * self.k * self.penetration(U, lam)[on]
        if self.stick:
            x_t = self.X[nodes][:, self.lateral] + U[nodes][:, self.lateral]
            r[(6 * nodes[:, None] + self.lateral).ravel()] = (self.k * (x_t - self.anchor[on])).ravel()
        return r

    def tangent(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> sp.coo_matrix:
        """``(n_dofs, n_dofs)`` d residual / d translations: ``k`` on the contact dofs' diagonal."""
        nodes = self.nodes[self.active]
        comps = np.arange(3) if self.stick else np.array([self.axis])
        dofs = (6 * nodes[:, None] + comps).ravel()
        return sp.coo_matrix((np.full(len(dofs), self.k), (dofs, dofs)), shape=(self.n_dofs, self.n_dofs))

    def load_rate(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> np.ndarray:
        """``(n_dofs,)`` d residual / d lam at fixed ``U``: the moving plate's push, ``-k travel``."""
        r = np.zeros(self.n_dofs)
        r[6 * self.nodes[self.active] + self.axis] = -self.k * self.travel
        return r

    # -- the active set ------------------------------------------------------------------------
    def settle(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> bool:
        """At a converged state (or a nearly converged one, Newton's ``SETTLE_TOLERANCE``): nodes
        beyond the plane join the set, those pulled (``g < 0``) leave it, each at most once per
        step. True if the set changed.

        A node that left and is beyond the plane again at the next converged state grazes the
        plate at a limit point of the lattice: held on the plane it is pulled (slightly), free
        it passes it, and no nearby state has it either pressed or clear. It is then kept on the
        plane for the rest of the step (a pull the size of the out-of-balance between those two
        states; measured below 1e-4 uN in the Kelvin crush); the next step tries again."""
        g = self.penetration(U, lam)
        join = ~self.active & (g > 0)
        leave = self.active & (g < 0) & ~self._left
        self._left |= leave
        self.active = (self.active | join) & ~leave
        new = join & ~self._committed  # where it reached the plane, g = 0 on the line between states
        if self.stick and new.any():
            g0 = np.minimum(self._gap0[new], 0.0)
            s = (g0 / (g0 - g[new]))[:, None]
            x_t = self.X[self.nodes[new]][:, self.lateral] + U[self.nodes[new]][:, self.lateral]
            self.anchor[new] = self._lateral0[new] + s * (x_t - self._lateral0[new])
        return bool(join.any() or leave.any())

    def revert(self) -> None:
        """The set and anchors of the last converged state (a step starts from it)."""
        self.active = self._committed.copy()
        self.anchor = self._anchor.copy()
        self._left = np.zeros_like(self.active)

    def commit(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> None:
        """A converged state: its set and anchors are kept, and where the nodes are."""
        self._committed = self.active.copy()
        self._anchor = self.anchor.copy()
        self._lateral0 = self.X[self.nodes][:, self.lateral] + U[self.nodes][:, self.lateral]
        self._gap0 = self.penetration(U, lam)

    # -- what the plate feels ------------------------------------------------------------------
    def normal_force(self, U: np.ndarray, lam: float) -> float:
        """The push of the nodes in contact on the plate along its normal, away from them (uN;
        > 0 in compression)."""
        return float(self.k * self.penetration(U, lam)[self.active].sum())

    def in_contact(self) -> np.ndarray:
        """Indices of the nodes in contact."""
        return self.nodes[self.active]
