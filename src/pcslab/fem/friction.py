"""Coulomb friction between a linear model and rigid plates: the exact stick/slip solution.

The plates hold their nodes along the normal (prescribed displacements) and by friction in the
plane. At each plate node i, with ``N_i`` its compressive normal reaction, ``w_i`` its in-plane
displacement (2 components; the plate does not move in-plane) and ``q_i`` the plate's in-plane
force on it, Coulomb's law is the complementarity problem

    |q_i| <= mu N_i+,   and   w_i = 0 (stick)   or   w_i = -a q_i, a >= 0, |q_i| = mu N_i+ (slip).

The model is linear, so ``w = w0 + F q`` (``w0`` the frictionless plates' solution, ``F`` the
flexibility of the plate nodes' in-plane dofs, symmetric positive definite) and ``N = N0 + G q``.
For fixed radii ``g = mu N+`` (Tresca's law) the conditions above are exactly the optimality
conditions of the convex problem (the dual of the friction problem; Duvaut & Lions 1976, Kikuchi &
Oden 1988, ch. 10)

    min  1/2 q.F q + w0.q   over the discs  |q_i| <= g_i,

whose gradient is ``w``. Two solvers:

* plates of at most ``DENSE_LIMIT`` free in-plane dofs: ``F`` and ``G`` are built once (that
  many load cases on the model's one factorisation, :meth:`LinearSystem.flexibility`), then
  Coulomb's law is solved by semi-smooth Newton on them (:mod:`pcslab.fem.friction_newton`, a
  few to a few tens of iterations);
* larger plates, or where Newton stalls: conjugate gradients on the sticking nodes and projected
  gradients with Barzilai-Borwein steps and the exact line search of a quadratic on the others
  (Dostal's MPRGP, Kucera 2008 for discs; Birgin, Martinez & Raydan 2000), one linear solve per
  iteration; Coulomb's radii are updated from ``N`` and the Tresca problem solved again from
  where it stood (the fixed point of Panagiotopoulos 1975) until they settle. It takes hundreds to
  thousands of iterations where many nodes slip.

Converged means: every stick node's ``|w_i|`` and every slip node's misalignment
``|w_i + |w_i| q_i / |q_i||`` below ``tolerance`` times the plate displacement, and the radii from
the final ``N`` within ``tolerance`` of those used. The loading is proportional (the plate moves
monotonically from the unloaded state), so this one-step problem is the incremental one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pcslab.errors import InputError, ModelError

#: stick/slip error over the plate displacement: well above the ~1e-8 relative accuracy of a
#: linear solve of a slender-strut lattice (condition numbers near 1e8), well below what E* feels
TOLERANCE = 1e-6
MAX_ITERATIONS = 20_000
MAX_RADIUS_UPDATES = 50
#: plates with at most this many free in-plane dofs get their flexibility matrix built (module doc)
DENSE_LIMIT = 6000


@dataclass
class FrictionSolution:
    """The plates' in-plane forces ``q (m, 2)`` uN, and what they give."""

    U: np.ndarray  # (n_dofs,) displacements
    R: np.ndarray  # (n_dofs,) reactions at the constrained dofs (uN)
    q: np.ndarray  # (m, 2) in-plane plate forces on the nodes
    normal: np.ndarray  # (m,) compressive normal reactions
    stick: np.ndarray  # (m,) bool
    iterations: int
    radius_updates: int
    complementarity: float  # the largest stick slip / misalignment over the plate displacement
    method: str = "none"
    cg_iterations: int = 0  # conjugate-gradient iterations of the displacement Newton method

    def summary(self) -> dict:
        return {
            "friction_method": self.method,
            "friction_iterations": self.iterations,
            "friction_radius_updates": self.radius_updates,
            "friction_complementarity": self.complementarity,
            "friction_cg_iterations": self.cg_iterations,
            "friction_stick_fraction": float(self.stick.mean()) if len(self.stick) else 1.0,
        }


def complementarity(q, w, g, scale) -> tuple[float, np.ndarray]:
    """The largest violation of stick or slip over ``scale`` (um), and the stick mask."""
    qn = np.linalg.norm(q, axis=1)
    loose = g <= 0  # no normal force: nothing holds the node in-plane
    slip = ~loose & (qn >= g * (1 - 1e-12))
    wn = np.linalg.norm(w, axis=1)
    err = np.where(loose, 0.0, wn)
    direction = q[slip] / np.maximum(qn[slip], 1e-300)[:, None]
    err[slip] = np.linalg.norm(w[slip] + wn[slip, None] * direction, axis=1)
    return float(err.max(initial=0.0) / scale), ~(slip | loose) | (wn <= 0)


class _Flexibility:
    """``q -> (w, N)`` responses of the in-plane plate forces: by one linear solve each, or, for
    plates of at most ``DENSE_LIMIT`` free in-plane dofs, from the flexibility matrix and the
    normal-reaction matrix built once (one solve of that many load cases), after which an
    iteration costs a small matrix product instead of a solve."""

    def __init__(self, system, tdofs, free, ndofs, sign):
        self.system, self.tdofs, self.ndofs, self.sign = system, tdofs, ndofs, sign
        self.cols = np.flatnonzero(free.ravel())
        self.dense = len(self.cols) <= DENSE_LIMIT
        self.solves = 0
        if self.dense:
            W, N = system.flexibility(tdofs[self.cols], tdofs[self.cols], ndofs)
            self.solves = len(self.cols)
            self.F, self.G = W, sign[:, None] * N

    def _loads(self, cols, values):
        n = self.system.model.n_dofs
        F = np.zeros((n, values.shape[1]))
        F[self.tdofs[cols]] = values
        self.solves += values.shape[1]
        return self.system.solve_many(F, prescribed_scale=0.0)

    def full(self, q: np.ndarray):
        """Displacements and reactions ``(n_dofs,)`` of ``q (m, 2)`` (one solve)."""
        U, R = self._loads(self.cols, q.ravel()[self.cols][:, None])
        return U[:, 0], R[:, 0]

    def __call__(self, q: np.ndarray):
        """In-plane displacements ``(m, 2)`` and compressive normal reactions ``(m,)`` of ``q``."""
        if self.dense:
            x = q.ravel()[self.cols]
            w = np.zeros(2 * len(self.ndofs))
            w[self.cols] = self.F @ x
            return w.reshape(-1, 2), self.G @ x
        U, R = self.full(q)
        return U[self.tdofs].reshape(-1, 2), self.sign * R[self.ndofs]


class PlateFriction:
    """Coulomb friction on ``nodes`` of a :class:`~pcslab.fem.linear.LinearSystem` whose supports
    prescribe their ``axis`` dof; :meth:`solve` for any coefficient, the frictionless solution and
    the plate's flexibility shared between them.

    In-plane dofs the supports hold (the normal of a symmetry plane through a node, a pin) carry
    no friction. ``normal_sign`` (per node, +-1) turns the reaction on ``axis`` into the compressive
    normal force (-1 on a plate pushing down along ``axis``); ``displacement_um`` (the plate's)
    scales the tolerance.
    """

    def __init__(self, system, nodes, axis: int, normal_sign, displacement_um: float):
        self.system = system
        self.nodes = np.asarray(nodes, dtype=np.int64)
        self.sign = np.broadcast_to(np.asarray(normal_sign, float), self.nodes.shape)
        lateral = [b for b in range(3) if b != axis]
        self.tdofs = (6 * self.nodes[:, None] + np.array(lateral)).ravel()
        self.ndofs = 6 * self.nodes + axis
        if not np.isin(self.ndofs, system.fixed).all():
            raise InputError("friction nodes need their normal dof prescribed by the supports")
        # in-plane dofs the supports hold (a symmetry plane's normal, a pin) take no friction force
        self.free = ~np.isin(self.tdofs, system.fixed).reshape(-1, 2)
        self.scale = max(abs(displacement_um), 1e-300)
        U0, R0 = system.solve_many(np.zeros((system.model.n_dofs, 1)), prescribed_scale=1.0)
        self.U0, self.R0 = U0[:, 0], R0[:, 0]
        self.w0, self.N0 = self.U0[self.tdofs].reshape(-1, 2), self.sign * self.R0[self.ndofs]
        self._respond = None
        self._primal_start = None

    @property
    def respond(self) -> _Flexibility:
        if self._respond is None:
            self._respond = _Flexibility(self.system, self.tdofs, self.free, self.ndofs, self.sign)
        return self._respond

    def solve(self, mu: float, tolerance: float = TOLERANCE, max_iterations: int = MAX_ITERATIONS) -> FrictionSolution:
        """The stick/slip solution for the coefficient ``mu``; :class:`~pcslab.errors.ModelError` if
        it does not converge."""
        if not mu >= 0:
            raise InputError(f"the friction coefficient must be >= 0, got {mu}")
        m = len(self.nodes)
        q, g, iterations, updates, method = np.zeros((m, 2)), np.zeros(m), 0, 0, "none"
        dU, dR = np.zeros_like(self.U0), np.zeros_like(self.R0)
        if mu > 0 and not self.respond.dense:  # a large plate: Newton on the displacements
            solved = self.solve_displacement_newton(mu, tolerance)
            if solved is not None:
                return solved
        if mu > 0:
            respond, x, start = self.respond, None, None
            if respond.dense:  # semi-smooth Newton on the flexibility matrix; its force tolerance
                # from the slip tolerance through the plate's mean flexibility
                from pcslab.fem.friction_newton import coulomb_newton

                force = tolerance * self.scale / max(float(np.mean(np.diag(respond.F))), 1e-300)
                x, iterations, start = coulomb_newton(
                    respond.F, respond.G, self.w0.ravel(), self.N0, mu, respond.cols, force
                )
            elif self._primal_start is not None:  # on from the displacement Newton's best iterate
                start = self._primal_start.ravel()[respond.cols]
            if x is not None:
                q = np.zeros(2 * m)
                q[respond.cols] = x
                q = q.reshape(-1, 2)
                g, method = mu * np.maximum(self.N0 + respond.G @ x, 0.0), "semi-smooth Newton"
            else:
                from pcslab.fem.friction_gradient import solve_dual

                method = "projected conjugate gradients"
                q0 = None
                if start is not None:  # on from Newton's best iterate
                    q0 = np.zeros(2 * m)
                    q0[respond.cols] = start
                    q0 = q0.reshape(-1, 2)
                try:
                    q, g, its, updates = solve_dual(
                        respond, self.w0, self.N0, self.sign, mu, self.free, self.scale, tolerance, max_iterations, q0
                    )
                except ModelError as e:
                    raise ModelError(f"{e}{self.wedges(mu)}") from None
                iterations += its
            dU, dR = respond.full(q)  # the displacements afresh, by one solve
        U, R = self.U0 + dU, self.R0 + dR
        w, normal = U[self.tdofs].reshape(-1, 2), self.sign * R[self.ndofs]
        # checked on the solution afresh, with the radii it converged on (those of the final
        # normal forces agree with them to the tolerance)
        error, stick = complementarity(q, w, g, self.scale)
        return FrictionSolution(U, R, q, normal, stick, iterations, updates, error, method)

    def self_coupling(self) -> np.ndarray:
        """``|dN_i / dq_i|`` ``(m,)``: how much an in-plane force on plate node ``i`` raises its own
        compressive normal force (from the plate's dense response matrices; zeros without them)."""
        m, respond = len(self.nodes), self.respond
        if not respond.dense:
            return np.zeros(m)
        node = respond.cols // 2
        own = respond.G[node, np.arange(len(node))]
        return np.sqrt(np.bincount(node, own**2, minlength=m))

    def wedges(self, mu: float) -> str:
        """Why Coulomb's law may have no single solution here, or nothing: plate nodes where ``mu``
        times :meth:`self_coupling` exceeds 1, a strut standing on the plate at a slant, which a push
        along the plate presses harder onto it (it wedges; quasi-static Coulomb problems lose
        uniqueness as mu grows, Klarbring, Ing. Arch. 60, 1990)."""
        c = self.self_coupling()
        k = int((mu * c > 1.0).sum())
        if not k:
            return ""
        return (
            f"; at {k} plate node{'s' if k > 1 else ''} a strut stands on the plate at a slant that a push along "
            f"it presses harder onto the plate (mu x dN/dq up to {mu * c.max():.2g}, above 1: it wedges, and "
            f"Coulomb's law need not have one solution): try a coefficient below {1 / c.max():.2g}, or plate "
            "'rough' (the bonded limit)"
        )

    def solve_displacement_newton(self, mu: float, tolerance: float = TOLERANCE) -> FrictionSolution | None:
        """:func:`~pcslab.fem.friction_primal.coulomb_primal`, or None (its best iterate kept as
        the projected gradients' start) where it does not converge."""
        from pcslab.fem.friction_primal import coulomb_primal

        u, q, g, newton, updates, cg, worst = coulomb_primal(
            self.system, self.tdofs.reshape(-1, 2), self.ndofs, self.sign, mu, self.U0, self.scale, tolerance
        )
        if worst > tolerance:
            self._primal_start = q
            return None
        U, R = self.system.complete(u)
        w, normal = U[self.tdofs].reshape(-1, 2), self.sign * R[self.ndofs]
        error, stick = complementarity(q, w, g, self.scale)
        return FrictionSolution(
            U, R, q, normal, stick, newton, updates, error, "active-set Newton on the displacements", cg_iterations=cg
        )


def coulomb_plates(
    system,
    nodes,
    axis: int,
    normal_sign,
    mu: float,
    displacement_um: float,
    tolerance: float = TOLERANCE,
    max_iterations: int = MAX_ITERATIONS,
) -> FrictionSolution:
    """:class:`PlateFriction` ``(system, nodes, axis, normal_sign, displacement_um).solve(mu)``."""
    return PlateFriction(system, nodes, axis, normal_sign, displacement_um).solve(mu, tolerance, max_iterations)
