"""Node selections: bounding faces, spheres, boxes and arbitrary predicates.

Each takes the points to select from (an ``(n, 3)`` array, or anything with ``.nodes`` or
``.vertices``) and returns the sorted indices of the selected points.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pcslab.errors import InputError

FACES = ("x_min", "x_max", "y_min", "y_max", "z_min", "z_max")
AXES = {"x": 0, "y": 1, "z": 2}


def axis_index(axis) -> int:
    """0, 1, 2 for ``"x"``, ``"y"``, ``"z"``; any other axis refused, named."""
    if not isinstance(axis, str) or axis not in AXES:
        raise InputError(f"unknown axis {axis!r}; choose one of {tuple(AXES)}")
    return AXES[axis]


#: Points within this fraction of the box diagonal of a face plane are on the face.
FACE_TOLERANCE = 1e-9


def _points(obj) -> np.ndarray:
    for name in ("nodes", "vertices"):
        if hasattr(obj, name):
            return np.asarray(getattr(obj, name))
    pts = np.asarray(obj, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise InputError(f"points must have shape (n, 3), got {pts.shape}")
    return pts


def bounding_box(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lower and upper corners ``(3,)`` of ``points (n, 3)``'s box, column by column (NumPy's
    ``min(axis=0)`` over the short rows of an ``(n, 3)`` array is some 20 times slower)."""
    cols = np.asarray(points, dtype=float).T
    return np.array([c.min() for c in cols]), np.array([c.max() for c in cols])


def face(points, name: str, tolerance: float | None = None) -> np.ndarray:
    """Points on one of the six faces of their bounding box (``"x_min"`` ... ``"z_max"``)."""
    if name not in FACES:
        raise InputError(f"unknown face {name!r}; choose one of {FACES}")
    pts = _points(points)
    axis = AXES[name[0]]
    lo, hi = bounding_box(pts)
    tol = FACE_TOLERANCE * float(np.linalg.norm(hi - lo)) if tolerance is None else tolerance
    plane = lo[axis] if name.endswith("min") else hi[axis]
    return np.flatnonzero(np.abs(pts[:, axis] - plane) <= tol)


def on_box_faces(points, lower, upper) -> np.ndarray:
    """``(n, 3)`` flags: point ``i`` lies on the face of the box ``[lower, upper]`` normal to axis ``k``
    (either side); a point on an edge or corner has two or three."""
    pts = _points(points)
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    tol = FACE_TOLERANCE * float(np.max(hi - lo))
    return (np.abs(pts - lo) < tol) | (np.abs(pts - hi) < tol)


def on_plane(points, axis: str, value: float, tolerance: float | None = None) -> np.ndarray:
    """Points with coordinate ``axis`` (``"x"``, ``"y"``, ``"z"``) equal to ``value``."""
    pts = _points(points)
    k = axis_index(axis)
    tol = FACE_TOLERANCE * float(np.ptp(pts, axis=0).max()) if tolerance is None else tolerance
    return np.flatnonzero(np.abs(pts[:, k] - value) <= tol)


def sphere_mask(points: np.ndarray, center, radius: float) -> np.ndarray:
    """``(n,)`` flags: inside or on the sphere (a relative 1e-12 of the radius counts as on it)."""
    return np.linalg.norm(np.asarray(points, float) - np.asarray(center, float), axis=1) <= radius * (1 + 1e-12)


def box_mask(points: np.ndarray, lower, upper) -> np.ndarray:
    """``(n,)`` flags: inside or on the axis-aligned box ``[lower, upper]``."""
    pts = np.asarray(points, float)
    return np.all((pts >= np.asarray(lower, float)) & (pts <= np.asarray(upper, float)), axis=1)


def in_sphere(points, center, radius: float) -> np.ndarray:
    """Points inside (or on) the sphere of ``center`` (um) and ``radius`` (um)."""
    if not radius > 0:
        raise InputError(f"sphere radius must be positive, got {radius}")
    return np.flatnonzero(sphere_mask(_points(points), center, radius))


def in_box(points, lower, upper) -> np.ndarray:
    """Points inside (or on) the axis-aligned box ``[lower, upper]`` (um)."""
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    if np.any(hi < lo):
        raise InputError(f"box upper corner {hi.tolist()} must not lie below its lower corner {lo.tolist()}")
    return np.flatnonzero(box_mask(_points(points), lo, hi))


def where(points, predicate: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """Points for which ``predicate(points) -> bool (n,)`` is true."""
    pts = _points(points)
    mask = np.asarray(predicate(pts), dtype=bool)
    if mask.shape != (len(pts),):
        raise InputError(f"predicate must return a boolean array of shape ({len(pts)},), got {mask.shape}")
    return np.flatnonzero(mask)
