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

    def summary(self) -> dict:
        return {"friction_method": self.method, "friction_iterations": self.iterations, "friction_radius_updates": self.radius_updates,
                "friction_complementarity": self.complementarity,
                "friction_stick_fraction": float(self.stick.mean()) if len(self.stick) else 1.0}


def _project(q: np.ndarray, g: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Each row of ``q`` (its ``free`` components) onto the disc of radius ``g``."""
    q = q * free
    norm = np.linalg.norm(q, axis=1)
    scale = np.where(norm > g, g / np.maximum(norm, 1e-300), 1.0)
    return q * scale[:, None]


def _inside(q: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Nodes strictly inside their disc (sticking without reaching the friction limit)."""
    return (g > 0) & (np.linalg.norm(q, axis=1) < g * (1 - 1e-12))


def _chopped(q, w, g, inside) -> np.ndarray:
    """The gradient on the rim nodes that the disc lets them follow: all of it where it points
    inwards, its tangential part where it points out (the chopped gradient of MPRGP)."""
    rim = ~inside & (g > 0)
    n = q / np.maximum(np.linalg.norm(q, axis=1), 1e-300)[:, None]
    outward = np.minimum((w * n).sum(axis=1), 0.0)  # w is the gradient: -w is the descent
    return np.where(rim[:, None], w - outward[:, None] * n, 0.0)


def _step_to_rim(q, p, g, inside) -> float:
    """The largest ``a`` with every inside node's ``q - a p`` still in its disc."""
    pp = (p * p).sum(axis=1)
    on = inside & (pp > 0)
    if not on.any():
        return np.inf
    qp, qq = (q[on] * p[on]).sum(axis=1), (q[on] * q[on]).sum(axis=1)
    root = np.sqrt(np.maximum(qp ** 2 - pp[on] * (qq - g[on] ** 2), 0.0))
    return float(((qp + root) / pp[on]).min())


def _complementarity(q, w, g, scale) -> tuple[float, np.ndarray]:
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


def coulomb_plates(system, nodes, axis: int, normal_sign, mu: float, displacement_um: float,
                   tolerance: float = TOLERANCE, max_iterations: int = MAX_ITERATIONS) -> FrictionSolution:
    """Coulomb friction of coefficient ``mu`` on ``nodes`` of a :class:`~pcslab.fem.linear.LinearSystem`
    whose supports prescribe their ``axis`` dof.

    In-plane dofs the supports hold (the normal of a symmetry plane through a node, a pin) carry
    no friction. ``normal_sign`` (per node, +-1) turns the reaction on ``axis`` into the compressive normal
    force (-1 on a plate pushing down along ``axis``); ``displacement_um`` (the plate's) scales the
    tolerance. Raises :class:`~pcslab.errors.ModelError` if it does not converge.
    """
    if not mu >= 0:
        raise InputError(f"the friction coefficient must be >= 0, got {mu}")
    nodes = np.asarray(nodes, dtype=np.int64)
    sign = np.broadcast_to(np.asarray(normal_sign, float), nodes.shape)
    lateral = [b for b in range(3) if b != axis]
    tdofs = (6 * nodes[:, None] + np.array(lateral)).ravel()
    ndofs = 6 * nodes + axis
    if not np.isin(ndofs, system.fixed).all():
        raise InputError("friction nodes need their normal dof prescribed by the supports")
    # in-plane dofs the supports hold (a symmetry plane's normal, a pin) take no friction force
    free = ~np.isin(tdofs, system.fixed).reshape(-1, 2)
    scale = max(abs(displacement_um), 1e-300)
    U0, R0 = system.solve_many(np.zeros((system.model.n_dofs, 1)), prescribed_scale=1.0)
    w0, N0 = U0[tdofs, 0].reshape(-1, 2), sign * R0[ndofs, 0]
    q = np.zeros((len(nodes), 2))
    method = "none"
    if mu > 0:
        respond = _Flexibility(system, tdofs, free, ndofs, sign)
        x = None
        if respond.dense:  # semi-smooth Newton on the flexibility matrix; its force tolerance from
            # the slip tolerance through the plate's mean flexibility
            from pcslab.fem.friction_newton import coulomb_newton

            force = tolerance * scale / max(float(np.mean(np.diag(respond.F))), 1e-300)
            x, iterations = coulomb_newton(respond.F, respond.G, w0.ravel(), N0, mu, respond.cols, force)
            updates = 0
        if x is not None:
            q = np.zeros(2 * len(nodes))
            q[respond.cols] = x
            q = q.reshape(-1, 2)
            g = mu * np.maximum(N0 + respond.G @ x, 0.0)
            method = "semi-smooth Newton"
        else:
            method = "projected conjugate gradients"
            q, g, iterations, updates = _solve_dual(respond, w0, N0, sign, mu, free, scale, tolerance,
                                                    max_iterations)
        dU, dR = respond.full(q)  # the displacements afresh, by one solve
    else:
        iterations = updates = 0
        g = np.zeros(len(nodes))
        dU, dR = np.zeros_like(U0[:, 0]), np.zeros_like(R0[:, 0])
    U, R = U0[:, 0] + dU, R0[:, 0] + dR
    w, normal = U[tdofs].reshape(-1, 2), sign * R[ndofs]
    # checked on the solution afresh, with the radii it converged on (those of the final normal
    # forces agree with them to the tolerance)
    error, stick = _complementarity(q, w, g, scale)
    return FrictionSolution(U, R, q, normal, stick, iterations, updates, error, method)


def _solve_dual(respond, w0, N0, sign, mu, free, scale, tolerance, max_iterations):
    """The fixed point of Coulomb's radii around the Tresca dual (module doc): ``q`` and counts."""
    q = np.zeros_like(w0)
    w, N = w0.copy(), N0.copy()
    iterations = updates = 0
    g = mu * np.maximum(N, 0.0)
    step, p = None, None  # the projected-gradient step length; the conjugate direction
    while True:
        error, _ = _complementarity(q, w, g, scale)
        g_now = mu * np.maximum(N, 0.0)
        radii_settled = np.abs(g_now - g).max(initial=0.0) <= tolerance * max(g_now.max(initial=0.0), 1e-300)
        if error <= tolerance and radii_settled:
            return q, g, iterations, updates
        if iterations >= max_iterations or (error <= tolerance and updates >= MAX_RADIUS_UPDATES):
            raise ModelError(f"Coulomb friction did not converge: after {iterations} iterations and {updates} "
                             f"updates of the normal forces the stick/slip error is {error:.2e} of the plate "
                             f"displacement (tolerance {tolerance:g}); try a smaller friction coefficient")
        iterations += 1
        if error <= tolerance:  # Coulomb: the radii from the normal forces reached, and on from there
            g, updates, p = g_now, updates + 1, None
            q = _project(q, g, free)
            dw, dN = respond(q)  # afresh from the frictionless state: no drift from the updates
            w, N = w0 + dw, N0 + dN
            continue
        inside = _inside(q, g)
        phi = w * free * inside[:, None]  # the gradient on the nodes that stick strictly inside their disc
        beta = _chopped(q, w * free, g, inside)
        if p is not None or float((beta * beta).sum()) <= float((phi * phi).sum()):
            # proportional: conjugate gradients on the sticking nodes (Dostal's MPRGP, disc constraints
            # as Kucera 2008), until a node reaches its disc's rim
            p = phi if p is None else p
            Ap, Np = respond(p)
            pAp = float((p * Ap).sum())
            if pAp > 0:
                cg = float((phi * p).sum()) / pAp
                feasible = _step_to_rim(q, p, g, inside)
                if cg <= feasible:
                    q, w, N = q - cg * p, w - cg * Ap, N - cg * Np
                    phi_new = w * free * inside[:, None]
                    p = phi_new - (float((phi_new * Ap).sum()) / pAp) * p
                    continue
                q, w, N = q - feasible * p, w - feasible * Ap, N - feasible * Np  # to the rim: expand
            p = None
        # projected gradient (the gradient is w), Barzilai-Borwein step, exact line search
        if step is None:
            step = 1.0 / max(np.abs(respond(w * free)[0]).max() / max(np.abs(w * free).max(), 1e-300), 1e-300)
        # a step beyond a thousand times the largest disc only lands on the rims: no longer
        reach = 1e3 * max(g.max(initial=0.0), np.abs(q).max(initial=0.0)) / max(np.abs(w).max(), 1e-300)
        d = _project(q - min(step, reach) * w, g, free) - q
        Fd, Nd = respond(d)
        curvature = float((d * Fd).sum())
        slope = float((d * w).sum())
        if curvature <= 0 or slope >= 0:
            step = 1.0 / max(np.abs(Fd).max() / max(np.abs(d).max(), 1e-300), 1e-300)
            continue
        t = min(1.0, -slope / curvature)
        q, w, N = q + t * d, w + t * Fd, N + t * Nd
        step = float((d * d).sum()) / curvature
