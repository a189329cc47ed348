"""Coulomb friction on a plate by semi-smooth Newton, given the plate's flexibility matrix.

With the plate's in-plane forces ``x`` (the free in-plane dofs of its nodes), the in-plane
displacements ``w = w0 + F x`` and compressive normal reactions ``N = N0 + G x``, Coulomb's law
(:mod:`pcslab.fem.friction`) is the nonsmooth equation (Alart & Curnier 1991; Hueeber, Stadler &
Wohlmuth, SIAM J. Sci. Comput. 30, 2008)

    q_i = P_{g_i}(z_i),   z_i = q_i - c w_i,   g_i = mu max(N_i, 0)

with ``P_g`` the projection onto the disc of radius g and ``c > 0`` any constant (taken as one
over the mean diagonal of ``F``, which makes both terms of ``z`` forces). Written per node,

* stick (``|z_i| <= g_i``):   r_i = c w_i = 0,
* slip  (``|z_i| >  g_i``):   r_i = q_i - g_i z_i / |z_i| = 0,

it is differentiable where no node sits on the switch, and Newton's method on it, with the set
of sticking nodes taken from the current iterate, is the primal-dual active set method; the
radii's dependence on ``N`` is in the Jacobian too, so Coulomb's law is solved at once, not by a
fixed point. A backtracking line search on ``|r|`` makes it descend where it can; it converges in a few
iterations once the sets are found, to the accuracy of ``F``.
"""

from __future__ import annotations

import numpy as np

MAX_NEWTON = 200
#: Newton gives up after this many iterations without a new smallest residual
STALL = 25


def coulomb_newton(F, G, w0, N0, mu, cols, tolerance_force):
    """``x`` solving Coulomb's law for ``F (n, n)``, ``G (m, n)``, ``w0 (2m,)``, ``N0 (m,)`` with the
    free in-plane dofs ``cols`` (indices into the flattened ``(m, 2)`` nodal layout); stops when
    ``max |r| <= tolerance_force`` (uN). Returns ``(x, iterations, x)``, or ``(None, iterations,
    best)`` if it stalls, ``best`` the iterate of smallest residual (the caller then goes on from it
    by the projected-gradient method)."""
    m, n = len(N0), len(cols)
    c = 1.0 / max(float(np.mean(np.diag(F))), 1e-300)
    E = np.zeros((2 * m, n))
    E[cols, np.arange(n)] = 1.0
    Fz = np.zeros((2 * m, n))
    Fz[cols] = F
    w0z = np.zeros(2 * m)
    w0z[cols] = w0[cols]
    free = np.zeros(2 * m, dtype=bool)
    free[cols] = True
    free = free.reshape(m, 2)

    def residual(x):
        q, w = np.zeros(2 * m), w0z.copy()
        q[cols] = x
        w[cols] += F @ x
        q, w = q.reshape(m, 2), w.reshape(m, 2)
        N = N0 + G @ x
        g = mu * np.maximum(N, 0.0)
        z = (q - c * w) * free
        zn = np.linalg.norm(z, axis=1)
        slip = zn > g
        zhat = z / np.maximum(zn, 1e-300)[:, None]
        r = np.where(slip[:, None], q - g[:, None] * zhat, c * w) * free
        return r.ravel()[cols], (q, w, N, g, z, zn, slip, zhat)

    x = np.zeros(n)
    r, state = residual(x)
    best, best_norm, since_best = x, float(np.linalg.norm(r)), 0
    for it in range(1, MAX_NEWTON + 1):
        _q, _w, N, g, _z, zn, slip, zhat = state
        # Jacobian rows, (m, 2, n): stick c F; slip E - (g/|z|)(I - zz^T)(E - c F) - zhat mu dN+/dx
        A = (E - c * Fz).reshape(m, 2, n)
        P = (g / np.maximum(zn, 1e-300))[:, None, None] * (np.eye(2) - zhat[:, :, None] * zhat[:, None, :])
        P = P * free[:, :, None] * free[:, None, :]
        dg = mu * (N > 0)[:, None] * G  # (m, n)
        slip_rows = E.reshape(m, 2, n) - np.einsum("mij,mjk->mik", P, A) - zhat[:, :, None] * dg[:, None, :]
        J = np.where(slip[:, None, None], slip_rows, c * Fz.reshape(m, 2, n)).reshape(2 * m, n)[cols]
        try:
            dx = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            return None, it, best
        # backtracking on |r|; where no step descends (the sets predicted wrongly: |r| is not
        # smooth there) the full step is taken all the same, and the best iterate kept
        norm0, t = float(np.linalg.norm(r)), 1.0
        while t >= 1e-3:
            r_new, state_new = residual(x + t * dx)
            if np.linalg.norm(r_new) < (1 - 1e-4 * t) * norm0:
                break
            t *= 0.5
        else:
            t = 1.0
            r_new, state_new = residual(x + dx)
        x, r, state = x + t * dx, r_new, state_new
        norm = float(np.linalg.norm(r))
        if norm < best_norm:
            best, best_norm, since_best = x, norm, 0
        else:
            since_best += 1
        if np.abs(r).max(initial=0.0) <= tolerance_force:
            return x, it, x
        if since_best > STALL:
            return None, it, best
    return None, MAX_NEWTON, best
