"""Closest points of line segments, vectorised over pairs: the geometry of strut-strut contact.

:func:`closest_points` is the clamped minimisation of ``|P(s) - Q(t)|`` over ``[0, 1]^2`` for
``P(s) = p0 + s a``, ``Q(t) = q0 + t b`` (C. Ericson, *Real-Time Collision Detection*, 2005,
section 5.1.9), with the parallel case resolved by ``s = 0``. :func:`project` is the parameter of
the point of a line nearest given points.
"""

from __future__ import annotations

import numpy as np


def project(points: np.ndarray, q0: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``t`` of the point of each line ``q0 + t b`` nearest ``points`` ``(m, 3)`` (unclamped)."""
    return np.einsum("ij,ij->i", points - q0, b) / np.einsum("ij,ij->i", b, b)


def closest_points(p0: np.ndarray, a: np.ndarray, q0: np.ndarray, b: np.ndarray, parallel_tol: float = 1e-12):
    """``(s, t)`` ``(m,)`` of the closest points of the segments ``p0 + s a`` and ``q0 + t b``."""
    r = p0 - q0
    aa = np.einsum("ij,ij->i", a, a)
    bb = np.einsum("ij,ij->i", b, b)
    ab = np.einsum("ij,ij->i", a, b)
    ar = np.einsum("ij,ij->i", a, r)
    br = np.einsum("ij,ij->i", b, r)
    denom = aa * bb - ab**2  # |a x b|^2 >= 0
    parallel = denom <= parallel_tol * aa * bb
    s = np.where(parallel, 0.0, np.clip((ab * br - ar * bb) / np.where(parallel, 1.0, denom), 0.0, 1.0))
    t = (ab * s + br) / bb
    # t outside [0, 1]: clamp it and take s again for the clamped t
    low, high = t < 0.0, t > 1.0
    t = np.clip(t, 0.0, 1.0)
    s = np.where(low, np.clip(-ar / aa, 0.0, 1.0), s)
    s = np.where(high, np.clip((ab - ar) / aa, 0.0, 1.0), s)
    return s, t
