"""Coulomb friction at the contact points of two struts: a tangential penalty spring per point
with Coulomb's cone as its return map (Wriggers, *Computational Contact Mechanics*, 2006,
sections 5.2 and 6.3; Laursen 2002).

At a contact point (:mod:`pcslab.fem.strut_contact`) the material points at the step's start, a
at ``s0`` and b at ``t0``, have since moved relatively by ``dr = A(s0, t0) (x - x_start)``. With
the current normal ``n`` and ``P = I - n n^T``:

    trial force   q* = P (q0 + k_t w dr)              (q0 the point's force at the step's start)
    Coulomb       |q| <= mu N,   N = k w max(-g, 0)   (the point's normal force)
    stick         q = q*            if |q*| <= mu N
    slip          q = mu N q* / |q*|   otherwise

The force ``-q`` acts on strut a at the current contact point, ``+q`` on b: the nodal residual is
``A(s, t)^T q``, ``A = [(1-s) I, s I, -(1-t) I, -t I]``. ``k_t`` is the normal penalty.

**Tangent.** One point's forces depend on its four nodes' 12 translations only. Their derivative
is taken by the complex step (Squire & Trapp 1998; Martins, Sturdza & Alonso 2003):
``Im f(x + i h e_j) / h = df/dx_j + O(h^2)`` with no subtraction, so at ``h = 1e-30`` it is exact
to round-off, in 12 evaluations vectorised over the points. The contact point's clamping and the
stick or slip branch are those of the real evaluation. In slip it is not symmetric.
"""

from __future__ import annotations

import numpy as np

#: the complex step's size relative to the nodes' coordinates
COMPLEX_STEP = 1e-30


def _dot(u, v):
    return np.sum(u * v, axis=-1)  # no conjugate: analytic in complex arguments


def contact_parameters(xn, s, t, free_s, free_t):
    """The contact point's ``(s, t)`` on the chords of ``xn (c, 4, 3)`` (nodes a1, a2, b1, b2),
    with the branch of the real evaluation: where both are free the segments' closest points,
    where one is, the other's projection, else the given values. Analytic in ``xn``."""
    p0, a = xn[:, 0], xn[:, 1] - xn[:, 0]
    q0, b = xn[:, 2], xn[:, 3] - xn[:, 2]
    r = p0 - q0
    aa, bb, ab, ar, br = _dot(a, a), _dot(b, b), _dot(a, b), _dot(a, r), _dot(b, r)
    both = free_s & free_t
    denom = np.where(both, aa * bb - ab**2, 1.0)
    s = np.where(both, (ab * br - ar * bb) / denom, np.where(free_s & ~free_t, (t * ab - ar) / aa, s))
    t = np.where(free_t, (ab * s + br) / bb, t)
    return s, t


def friction_forces(xn, x_start, s, t, free_s, free_t, s0, t0, q0, radii, kw, mu, slipping=None):
    """The residual forces ``(c, 12)`` of the friction at ``c`` active contact points, their
    tangential forces ``q (c, 3)`` and which slip.

    ``xn``/``x_start`` ``(c, 4, 3)``: the four nodes now and at the step's start; ``s, t, free_s,
    free_t``: the real evaluation's contact parameters and which are free; ``s0, t0, q0``: each
    point's material parameters and force at the step's start; ``radii``: the two struts' radii
    summed; ``kw``: the penalty times the point's weight. ``slipping``: the branch to take (the
    real evaluation's), or None to decide it here."""
    s, t = contact_parameters(xn, s, t, free_s, free_t)
    shape = np.stack([1 - s, s, -(1 - t), -t], axis=1)  # A(s, t)'s blocks
    d = np.einsum("ck,ckj->cj", shape, xn)  # P(s) - Q(t)
    dist = np.sqrt(_dot(d, d))
    n = d / dist[:, None]
    N = kw * np.where((dist - radii).real < 0, radii - dist, 0.0)
    shape0 = np.stack([1 - s0, s0, -(1 - t0), -t0], axis=1)
    dr = np.einsum("ck,ckj->cj", shape0, xn - x_start)
    trial = q0 + kw[:, None] * dr
    trial = trial - n * _dot(n, trial)[:, None]
    size = np.sqrt(_dot(trial, trial) + 1e-300)
    if slipping is None:
        slipping = size.real > mu * N.real
    q = np.where(slipping[:, None], (mu * N / size)[:, None] * trial, trial)
    f = shape[:, :, None] * q[:, None, :]
    return f.reshape(-1, 12), q, slipping


def friction_tangent(xn, x_start, s, t, free_s, free_t, s0, t0, q0, radii, kw, mu, slipping) -> np.ndarray:
    """``(c, 12, 12)``: the derivative of :func:`friction_forces` in the 12 translations, by the
    complex step on the real evaluation's branch."""
    c = len(xn)
    h = COMPLEX_STEP * max(1.0, float(np.abs(xn).max(initial=1.0)))
    J = np.zeros((c, 12, 12))
    for j in range(12):
        z = xn.astype(complex)
        z[:, j // 3, j % 3] += 1j * h
        f, _, _ = friction_forces(z, x_start, s, t, free_s, free_t, s0, t0, q0, radii, kw, mu, slipping)
        J[:, :, j] = f.imag / h
    return J
