"""Which points of a periodic lattice are copies of one another under its period."""

from __future__ import annotations

import numpy as np


def periodic_classes(
    points: np.ndarray, period_um: np.ndarray, origin_um=(0.0, 0.0, 0.0), tol: float = 1e-9
) -> tuple[np.ndarray, np.ndarray]:
    """Label of each point's periodic class and its shift from the class's first point (um).

    Points are reduced into the period's parallelepiped from ``origin_um`` (points within ``tol``
    of an upper face onto the lower one); two points whose reduced positions agree to ``tol``
    (um) are one class.
    """
    points = np.asarray(points, float)
    period = np.asarray(period_um, float)
    frac = np.mod((points - np.asarray(origin_um, float)) @ np.linalg.inv(period), 1.0)
    frac[np.abs(frac - 1.0) * np.linalg.norm(period, axis=1) < tol] = 0.0
    keys = np.round(frac @ period / tol).astype(np.int64)
    _, first, label = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    label = label.reshape(-1)
    return label, points - points[first][label]
