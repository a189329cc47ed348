"""Local axes of beam elements.

Local x runs from node i to node j. Local y is horizontal (perpendicular to global z,
``y = normalize(Z x x)``) and local z completes the right-handed triad, as ANSYS Beam188 does by
default; for an element parallel to global z, local y is global Y. Circular sections are
axisymmetric, so this choice changes the names of the bending components, not the stiffness.
"""

from __future__ import annotations

import numpy as np

#: An element whose direction is within this sine of global z is treated as vertical.
PARALLEL_TOLERANCE = 1e-8


def element_frames(xi: np.ndarray, xj: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation matrices ``R (e, 3, 3)`` (rows: local x, y, z in global) and lengths ``(e,)``."""
    d = xj - xi
    length = np.linalg.norm(d, axis=1)
    ex = d / length[:, None]
    ey = np.cross(np.array([0.0, 0.0, 1.0]), ex)
    norm = np.linalg.norm(ey, axis=1)
    vertical = norm < PARALLEL_TOLERANCE
    ey[vertical] = (0.0, 1.0, 0.0)
    norm[vertical] = 1.0
    ey /= norm[:, None]
    ez = np.cross(ex, ey)
    return np.stack([ex, ey, ez], axis=1), length
