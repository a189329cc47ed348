"""The equations of a large-displacement solve: residual contributions summed on the free dofs.

A **contribution** is anything that adds to the residual and its tangent at a state
``(U, Rn, lam)``: ``residual(U, Rn, lam) -> (n_dofs,)`` and ``tangent(U, Rn, lam) -> sparse
(n_dofs, n_dofs)``. Optional: ``load_rate(U, Rn, lam)`` (its derivative in ``lam``, for the
arc-length method) and an active set (contact): ``settle(U, Rn, lam) -> bool`` (update it at a
converged state; True if it changed, and Newton iterates on), ``revert()`` (back to the last
converged state's, at the start of each step) and ``commit(U, Rn, lam)`` (after each converged
step); ``residual_and_tangent`` gives both from one evaluation. The corotational beams (:class:`CorotationalBeams`) are the first contribution; the
viscous stabilisation of a step (:mod:`pcslab.fem.viscous`) the second; plate contact
(:mod:`pcslab.fem.plate_contact`) the next.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import scipy.sparse as sp

from pcslab.fem.assembly import SparsityPattern
from pcslab.fem.blocks import FreeBlock
from pcslab.fem.checks import check_supports
from pcslab.fem.constraints import Constraints
from pcslab.fem.corotational import CorotationalElements, forces_and_tangents, material_local_law
from pcslab.fem.dofs import DOFS_PER_NODE, element_dofs
from pcslab.fem.linalg import general_factorizer
from pcslab.fem.viscous import ViscousBlocks


class Contribution(Protocol):
    def residual(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> np.ndarray:
        """Its forces ``(n_dofs,)`` at the state, added to the internal forces."""

    def tangent(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> sp.spmatrix:
        """Their derivative in the dofs ``(n_dofs, n_dofs)``."""


class CorotationalBeams:
    """Every element of ``model`` as a corotational beam (Battini & Pacoste), following
    ``model.material`` (its axial law, where it has one); assembled on one sparsity pattern."""

    def __init__(self, model):
        self.ref = CorotationalElements.from_properties(model.elements, model.properties)
        self.local_law = material_local_law(self.ref, model.material, model.properties.A)
        self.X = model.nodes
        self.n_dofs = DOFS_PER_NODE * model.n_nodes
        self.pattern = SparsityPattern(model.elements, self.n_dofs)
        self.edofs = element_dofs(model.elements)
        #: rest local deformations ``(e, 7)`` of a remodelled lattice (None: the reference geometry)
        self.rest = None

    def forces(self, U, Rn, tangent=True, bending_part=False):
        """Forces ``(n_dofs,)``, tangent (or None) and local deformations; with ``bending_part``
        the third item is the assembled bending part of the material tangent instead."""
        out = forces_and_tangents(
            self.ref,
            self.X,
            U,
            Rn,
            tangent=tangent,
            local_law=self.local_law,
            bending_part=bending_part,
            rest=self.rest,
        )
        f = np.bincount(self.edofs.ravel(), weights=out[0].ravel(), minlength=self.n_dofs)
        K = self.pattern.matrix(out[1]) if tangent else None
        return f, K, (self.pattern.matrix(out[3]) if bending_part else out[2])

    def residual(self, U, Rn, lam):
        return self.forces(U, Rn, tangent=False)[0]

    def tangent(self, U, Rn, lam):
        return self.forces(U, Rn)[1]


class Equations:
    """The beams of ``model`` and further ``contributions`` under ``constraints`` and proportional
    loading: at load factor ``lam`` the prescribed dofs take ``lam`` times their values and the
    nodal loads are ``lam F``. Holds the factoriser of the tangents (its analysis kept per
    sparsity pattern)."""

    def __init__(self, model, constraints: Constraints, loads: np.ndarray | None = None, contributions=()):
        self.model = model
        self.beams = CorotationalBeams(model)
        self.contributions = tuple(contributions)
        self.n_dofs = self.beams.n_dofs
        self.fixed, self.fixed_values = constraints.resolved(self.n_dofs)
        check_supports(model.nodes, model.elements, self.fixed)
        free = np.ones(self.n_dofs, dtype=bool)
        free[self.fixed] = False
        self.free = np.flatnonzero(free)
        self.F = np.zeros(self.n_dofs) if loads is None else np.asarray(loads, dtype=float)
        # symmetric at equilibrium: the beams (conservative loads) and every contribution that says so
        self.symmetric = all(getattr(term, "symmetric_tangent", False) for term in self.contributions)
        self.linear_solver = general_factorizer(symmetric=self.symmetric)
        self.free_block = FreeBlock(self.free)  # K[free][:, free] of the tangents
        self.viscous_blocks = ViscousBlocks(self.free)  # the stabilised steps' (pcslab.fem.viscous)
        p = model.properties
        self.force_floor = 1e3 * np.finfo(float).eps * float(np.max(p.E * p.A))

    def internal(self, U, Rn, lam, tangent=True, bending_part=False):
        """Internal forces, tangent (or None) and local deformations (or, with ``bending_part``,
        the beams' bending tangent) at ``(U, Rn, lam)``; the contributions are in the forces and
        the tangent, not in the bending part."""
        if bending_part and not tangent:
            raise ValueError("the bending part comes with the tangent")
        f, K, third = self.beams.forces(U, Rn, tangent=tangent, bending_part=bending_part)
        for term in self.contributions:
            if tangent and hasattr(term, "residual_and_tangent"):  # one evaluation for both
                r, k = term.residual_and_tangent(U, Rn, lam)
                f += r
                K = self.beams.pattern.add(K, k)
                continue
            f += term.residual(U, Rn, lam)
            if tangent:
                K = self.beams.pattern.add(K, term.tangent(U, Rn, lam))
        return f, K, third

    # -- the contributions' active sets -------------------------------------------------------
    def revert(self):
        """A step starts from the last converged state: so do the active sets."""
        for term in self.contributions:
            if hasattr(term, "revert"):
                term.revert()

    def settle(self, U, Rn, lam) -> bool:
        """Update the active sets at a converged state; True if any changed (iterate on)."""
        changed = [term.settle(U, Rn, lam) for term in self.contributions if hasattr(term, "settle")]  # each
        return any(changed)

    def step_limit(self, U, Rn, du) -> float:
        """The largest fraction of the Newton update ``du`` that the contributions allow (1: all of
        it; strut contact cuts an update that would carry struts deep into one another unseen)."""
        return min((term.step_limit(U, du) for term in self.contributions if hasattr(term, "step_limit")), default=1.0)

    def struts_touch(self, U) -> bool:
        """Whether struts touch at ``U`` (strut contact, not a plate's): Newton then tempers its
        updates by a line search (:func:`~pcslab.fem.newton.newton`)."""
        return any(term.struts_touch(U) for term in self.contributions if hasattr(term, "struts_touch"))

    def join(self, U, Rn, lam) -> bool:
        """After a limited update: contacts that penetrate at ``U`` join the active sets at once."""
        joined = [term.join(U) for term in self.contributions if hasattr(term, "join")]  # each
        return any(joined)

    def commit(self, state):
        """``state`` is converged and accepted: the contributions record it."""
        for term in self.contributions:
            if hasattr(term, "commit"):
                term.commit(state.U, state.Rn, state.lam)

    def load_scale(self) -> float:
        """The largest force the contributions apply themselves (follower cell forces, which are
        not among the nodal loads ``F``): what Newton's residual is measured against with them."""
        return max(
            (float(term.force_scale()) for term in self.contributions if hasattr(term, "force_scale")), default=0.0
        )

    def out_of_balance(self, state) -> float:
        """The largest out-of-balance force (or moment) on a free dof at ``state``, without viscous
        forces, relative to the largest nodal load, support reaction or contribution's force there
        (Newton's measure, :func:`~pcslab.fem.newton.newton`, but for the prescribed step's part of
        its scale); the contributions' active sets those of the last converged state."""
        self.revert()  # a failed Newton call leaves its own sets behind
        r = self.internal(state.U, state.Rn, state.lam, tangent=False)[0] - state.lam * self.F
        scale = max(
            float(np.abs(state.lam * self.F).max(initial=0.0)),
            float(np.abs(r[self.fixed]).max(initial=0.0)),
            self.load_scale(),
            1e-300,
        )
        return float(np.abs(r[self.free]).max(initial=0.0)) / scale

    def reactions(self, state) -> np.ndarray:
        """``(n_nodes, 6)`` support reactions at ``state``."""
        r = self.internal(state.U, state.Rn, state.lam, tangent=False)[0] - state.lam * self.F
        out = np.zeros(self.n_dofs)
        out[self.fixed] = r[self.fixed]
        return out.reshape(-1, DOFS_PER_NODE)
