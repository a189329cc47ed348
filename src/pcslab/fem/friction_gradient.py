"""Coulomb friction on a plate by projected gradients, one linear solve per iteration.

For plates too large for their flexibility matrix (:mod:`pcslab.fem.friction`): the Tresca dual
``min 1/2 q.F q + w0.q`` over the discs ``|q_i| <= g_i`` by conjugate gradients on the nodes
strictly inside their disc while the gradient there dominates (Dostal's MPRGP; discs as Kucera,
Comput. Optim. Appl. 2008), else a projected-gradient step with the Barzilai-Borwein length and
the exact line search of a quadratic (Birgin, Martinez & Raydan, SIAM J. Optim. 2000); then
Coulomb's radii ``g = mu N+`` from the normal forces reached, and again, until they settle
(Panagiotopoulos 1975).
"""

from __future__ import annotations

import numpy as np

from pcslab.errors import ModelError
from pcslab.fem.friction import MAX_RADIUS_UPDATES, complementarity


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
    root = np.sqrt(np.maximum(qp**2 - pp[on] * (qq - g[on] ** 2), 0.0))
    return float(((qp + root) / pp[on]).min())


def solve_dual(respond, w0, N0, sign, mu, free, scale, tolerance, max_iterations, q0=None):
    """The fixed point of Coulomb's radii around the Tresca dual (module doc): ``q`` and counts."""
    q = np.zeros_like(w0)
    w, N = w0.copy(), N0.copy()
    iterations = updates = 0
    g = mu * np.maximum(N, 0.0)
    if q0 is not None:  # a start (Newton's best iterate), on its own radii
        dw, dN = respond(q0)
        g = mu * np.maximum(N0 + dN, 0.0)
        q = _project(q0, g, free)
        dw, dN = respond(q)
        w, N = w0 + dw, N0 + dN
    step, p = None, None  # the projected-gradient step length; the conjugate direction
    while True:
        error, _ = complementarity(q, w, g, scale)
        g_now = mu * np.maximum(N, 0.0)
        radii_settled = np.abs(g_now - g).max(initial=0.0) <= tolerance * max(g_now.max(initial=0.0), 1e-300)
        if error <= tolerance and radii_settled:
            return q, g, iterations, updates
        if iterations >= max_iterations or (error <= tolerance and updates >= MAX_RADIUS_UPDATES):
            raise ModelError(
                f"Coulomb friction did not converge: after {iterations} iterations and {updates} "
                f"updates of the normal forces the stick/slip error is {error:.2e} of the plate "
                f"displacement (tolerance {tolerance:g}); try a smaller friction coefficient"
            )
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
