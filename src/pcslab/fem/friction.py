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

whose gradient is ``w``. It is solved by projected gradients with Barzilai-Borwein steps and the
exact line search of a quadratic (Birgin, Martinez & Raydan 2000); one linear solve (one load
case on the model's one factorisation) gives ``F d`` for each search direction, and the
displacements and normal reactions follow by linearity. Coulomb's radii depend on the solution:
they are updated from ``N`` and the Tresca problem solved again from where it stood (the fixed
point of Panagiotopoulos 1975), until the radii settle.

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

    def summary(self) -> dict:
        return {"friction_iterations": self.iterations, "friction_radius_updates": self.radius_updates,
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
    n = system.model.n_dofs
    if not np.isin(ndofs, system.fixed).all():
        raise InputError("friction nodes need their normal dof prescribed by the supports")
    # in-plane dofs the supports hold (a symmetry plane's normal, a pin) take no friction force
    free = ~np.isin(tdofs, system.fixed).reshape(-1, 2)
    scale = max(abs(displacement_um), 1e-300)

    def respond(q_flat):
        """Displacements and reactions of the in-plane plate forces ``q`` alone (no plate motion)."""
        F = np.zeros((n, 1))
        F[tdofs, 0] = q_flat
        U, R = system.solve_many(F, prescribed_scale=0.0)
        return U[:, 0], R[:, 0]

    U0, R0 = system.solve_many(np.zeros((n, 1)), prescribed_scale=1.0)
    U, R = U0[:, 0], R0[:, 0]
    q = np.zeros((len(nodes), 2))
    iterations = updates = 0
    g = mu * np.maximum(sign * R[ndofs], 0.0)
    step, p = None, None  # the projected-gradient step length; the conjugate direction
    while True:
        w = U[tdofs].reshape(-1, 2)
        error, stick = _complementarity(q, w, g, scale)
        g_now = mu * np.maximum(sign * R[ndofs], 0.0)
        radii_settled = np.abs(g_now - g).max(initial=0.0) <= tolerance * max(g_now.max(initial=0.0), 1e-300)
        if error <= tolerance and radii_settled:
            return FrictionSolution(U, R, q, sign * R[ndofs], stick, iterations, updates, error)
        if iterations >= max_iterations or (error <= tolerance and updates >= MAX_RADIUS_UPDATES):
            raise ModelError(f"Coulomb friction did not converge: after {iterations} iterations and {updates} "
                             f"updates of the normal forces the stick/slip error is {error:.2e} of the plate "
                             f"displacement (tolerance {tolerance:g}); try a smaller friction coefficient")
        iterations += 1
        if error <= tolerance:  # Coulomb: the radii from the normal forces reached, and on from there
            g, updates, p = g_now, updates + 1, None
            q = _project(q, g, free)
            dU, dR = respond(q.ravel())  # afresh from the frictionless state: no drift from the updates
            U, R = U0[:, 0] + dU, R0[:, 0] + dR
            continue
        inside = _inside(q, g)
        phi = w * free * inside[:, None]  # the gradient on the nodes that stick strictly inside their disc
        beta = _chopped(q, w * free, g, inside)
        if p is not None or float((beta * beta).sum()) <= float((phi * phi).sum()):
            # proportional: conjugate gradients on the sticking nodes (Dostal's MPRGP, disc constraints
            # as Kucera 2008), until a node reaches its disc's rim
            p = phi if p is None else p
            dU, dR = respond(p.ravel())
            Ap = dU[tdofs].reshape(-1, 2)
            pAp = float((p * Ap).sum())
            if pAp > 0:
                cg = float((phi * p).sum()) / pAp
                feasible = _step_to_rim(q, p, g, inside)
                if cg <= feasible:
                    q, U, R = q - cg * p, U - cg * dU, R - cg * dR
                    phi_new = (w - cg * Ap) * free * inside[:, None]
                    p = phi_new - (float((phi_new * Ap).sum()) / pAp) * p
                    continue
                q, U, R = q - feasible * p, U - feasible * dU, R - feasible * dR  # to the rim: expand
                w = U[tdofs].reshape(-1, 2)
            p = None
        # projected gradient (the gradient is w), Barzilai-Borwein step, exact line search
        if step is None:
            step = 1.0 / max(np.abs(respond(w.ravel())[0][tdofs]).max() / max(np.abs(w).max(), 1e-300), 1e-300)
        # a step beyond a thousand times the largest disc only lands on the rims: no longer
        reach = 1e3 * max(g.max(initial=0.0), np.abs(q).max(initial=0.0)) / max(np.abs(w).max(), 1e-300)
        d = _project(q - min(step, reach) * w, g, free) - q
        dU, dR = respond(d.ravel())
        Fd = dU[tdofs]
        curvature = float(d.ravel() @ Fd)
        slope = float(d.ravel() @ w.ravel())
        if curvature <= 0 or slope >= 0:
            step = 1.0 / max(np.abs(Fd).max() / max(np.abs(d).max(), 1e-300), 1e-300)
            continue
        t = min(1.0, -slope / curvature)
        q, U, R = q + t * d, U + t * dU, R + t * dR
        step = float(d.ravel() @ d.ravel()) / curvature
