"""Power diagrams (Laguerre tessellations) of weighted points: triangulation, centres, cell measures.

The power of a point ``p`` with respect to the weighted seed ``(x_i, w_i)`` is ``|p - x_i|^2 - w_i``;
the cell of seed ``i`` is where its power is least (Aurenhammer, SIAM J. Comput. 16, 1987). Equal
weights give the Voronoi diagram. Its dual is the regular (weighted Delaunay) triangulation, the
lower convex hull of the lifted points ``(x_i, |x_i|^2 - w_i)`` in 4-D (Aurenhammer 1987;
Edelsbrunner & Shah, Algorithmica 15, 1996), taken here from qhull (``scipy.spatial.ConvexHull``).
A vertex of the diagram is the power centre of a tetrahedron (equal power to its four seeds), an
edge joins the centres of two tetrahedra sharing a triangle, and a face is dual to a triangulation
edge. A seed whose lifted point lies above the lower hull has an empty cell.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.spatial import ConvexHull

#: a hull facet is on the lower hull when its unit outward normal's lifted component is below -this
LOWER_FACET_NORMAL = 1e-12
#: the pieces of the diagram's faces in a tetrahedron: for each edge ``ab`` and each triangle ``abk``
#: on it (``l`` the vertex left), ``(a, b, k, l)``, with the parity of that permutation of ``(0, 1, 2, 3)``
PIECES = np.array(
    [(a, b, k, 6 - a - b - k) for a, b in itertools.combinations(range(4), 2) for k in range(4) if k not in (a, b)]
)
PIECE_PARITY = np.array([np.linalg.det(np.eye(4)[p]) for p in PIECES]).round()


def regular_triangulation(points: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The regular triangulation of ``points`` ``(P, 3)`` with ``weights`` ``(P,)``: tetrahedra
    ``(T, 4)`` (point indices) and ``neighbors`` ``(T, 4)``, the tetrahedron across the triangle
    opposite each vertex (-1 on the boundary), as ``scipy.spatial.Delaunay`` gives them.

    The lower facets of the convex hull of the lifted points ``(x, |x - c|^2 - w)`` (``c`` the
    points' centre, which changes the lifted height by an affine function only, so the same
    facets, with better conditioning), in units of the points' spread.
    """
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    scale = float(np.ptp(points, axis=0).max()) or 1.0
    x = (points - centre) / scale
    lifted = np.column_stack([x, (x * x).sum(axis=1) - np.asarray(weights, float) / scale**2])
    hull = ConvexHull(lifted, qhull_options="Qbb")
    lower = hull.equations[:, 3] < -LOWER_FACET_NORMAL
    index = np.full(len(lower), -1)
    index[lower] = np.arange(int(lower.sum()))
    return hull.simplices[lower], index[hull.neighbors[lower]]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` over the last axis (``np.cross`` without its generality, a few times faster)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _planar_centre(u: np.ndarray, v: np.ndarray, a_u: np.ndarray, a_v: np.ndarray) -> np.ndarray:
    """The point ``y`` of the plane of ``u, v`` (from their common start) with ``2 y . u = a_u`` and
    ``2 y . v = a_v``: ``y = (a_u v x n + a_v n x u) / (2 |n|^2)``, ``n = u x v``."""
    n = cross(u, v)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (a_u[..., None] * cross(v, n) + a_v[..., None] * cross(n, u)) / (2.0 * (n * n).sum(-1))[..., None]


def power_centres(X: np.ndarray, W: np.ndarray | None = None) -> np.ndarray:
    """Power centres of tetrahedra ``X`` ``(T, 4, 3)`` with vertex weights ``W`` ``(T, 4)``: the points
    of equal power to the four vertices; circumcentres for ``W = None``.

    With ``u, v, w`` the edges from the first vertex ``a`` and ``a_u = |u|^2 - (w_u - w_a)`` (so
    ``2 (c - a) . u = a_u``), ``c = a + (a_u v x w + a_v w x u + a_w u x v) / (2 u . v x w)``.
    """
    a = X[:, 0]
    u, v, w = (X[:, k] - a for k in (1, 2, 3))
    au, av, aw = ((e * e).sum(1) for e in (u, v, w))
    if W is not None:
        au, av, aw = (s - (W[:, k] - W[:, 0]) for s, k in ((au, 1), (av, 2), (aw, 3)))
    vw, wu, uv = cross(v, w), cross(w, u), cross(u, v)
    num = au[:, None] * vw + av[:, None] * wu + aw[:, None] * uv
    with np.errstate(divide="ignore", invalid="ignore"):
        return a + num / (2.0 * (u * vw).sum(1))[:, None]


def face_pieces(X: np.ndarray, W: np.ndarray, centres: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pieces of the power diagram's faces in tetrahedra ``X`` ``(T, 4, 3)`` with weights ``W``
    ``(T, 4)`` and power centres ``centres`` ``(T, 3)``: for each of :data:`PIECES` ``(a, b, k, l)``,
    the signed area ``(T, 12)`` of the triangle ``(m_ab, f_abk, c)`` in the face between the cells of
    ``a`` and ``b``, the fraction ``t`` ``(T, 12)`` of the seed distance ``d = |x_b - x_a|`` ``(T, 12)``
    from ``x_a`` to that face (``1 - t`` from ``x_b``).

    ``m_ab`` is the edge's power centre (``x_a + t (x_b - x_a)``, ``t = 1/2 + (w_a - w_b) / (2 d^2)``),
    ``f_abk`` the triangle's and ``c`` the tetrahedron's. The face of ``a`` and ``b`` is the fan of
    these triangles round ``m_ab`` over the tetrahedra round the edge, each signed by the
    orientation of ``(a, b, k, l)``, so sums are exact whether or not a centre lies in its simplex:
    a cell's volume is the sum over its faces of ``area * t d / 3`` (pyramids from its seed), and
    ``dV_a / dw_b = -area / (2 d)`` for ``b != a`` (the face moves by ``dw / (2 d)``; Aurenhammer 1987).
    """
    a, b, k, _m = PIECES.T
    xa = X[:, a]
    u, v = X[:, b] - xa, X[:, k] - xa
    d2 = (u * u).sum(-1)
    d = np.sqrt(d2)
    dwb, dwk = W[:, b] - W[:, a], W[:, k] - W[:, a]
    t = 0.5 - dwb / (2.0 * d2)
    edge_centre = t[..., None] * u
    triangle_centre = _planar_centre(u, v, d2 - dwb, (v * v).sum(-1) - dwk)
    x0 = X[:, 0]
    orientation = np.sign((cross(X[:, 1] - x0, X[:, 2] - x0) * (X[:, 3] - x0)).sum(-1))
    tri = cross(triangle_centre - edge_centre, centres[:, None, :] - xa - edge_centre)
    area = 0.5 * (orientation[:, None] * PIECE_PARITY) * (tri * u).sum(-1) / d
    return area, t, d
