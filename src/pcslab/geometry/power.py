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
#: the 24 flags of a tetrahedron ``(i, j, k, l)``: a vertex ``i``, an edge ``ij`` at it, a triangle
#: ``ijk`` on the edge, ``l`` the vertex left
FLAGS = np.array([(*p, *(set(range(4)) - set(p))) for p in itertools.permutations(range(4), 3)])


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


def _planar_centre(u: np.ndarray, v: np.ndarray, a_u: np.ndarray, a_v: np.ndarray) -> np.ndarray:
    """The point ``y`` of the plane of ``u, v`` (from their common start) with ``2 y . u = a_u`` and
    ``2 y . v = a_v``: ``y = (a_u v x n + a_v n x u) / (2 |n|^2)``, ``n = u x v``."""
    n = np.cross(u, v)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (a_u[..., None] * np.cross(v, n) + a_v[..., None] * np.cross(n, u)) / (2.0 * (n * n).sum(-1))[..., None]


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
    vw, wu, uv = np.cross(v, w), np.cross(w, u), np.cross(u, v)
    num = au[:, None] * vw + av[:, None] * wu + aw[:, None] * uv
    with np.errstate(divide="ignore", invalid="ignore"):
        return a + num / (2.0 * (u * vw).sum(1))[:, None]


def flag_measures(X: np.ndarray, W: np.ndarray, centres: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pieces of power cells in flags ``X`` ``(F, 4, 3)``: tetrahedra with their vertices in the
    order ``(i, j, k, l)`` (a vertex ``i``, an edge ``ij`` at it, a triangle ``ijk`` on the edge; one
    of :data:`FLAGS`), weights ``W`` ``(F, 4)`` and the tetrahedra's power centres ``c`` ``(F, 3)``.
    Per flag: the signed area ``(F,)`` of the triangle ``(m_ij, f_ijk, c)`` in the face between the
    cells of ``i`` and ``j``, the signed distance ``(F,)`` from ``x_i`` to that face, and ``|x_j - x_i|``.

    ``m_ij`` is the edge's power centre (``x_i + t (x_j - x_i)``, ``t = 1/2 + (w_i - w_j) / (2 d^2)``),
    ``f_ijk`` the triangle's. The face of ``i`` and ``j`` is the fan of these triangles round
    ``m_ij`` over the tetrahedra round the edge, each signed by the orientation of ``(i, j, k, l)``,
    so sums are exact whether or not a centre lies in its simplex: the cell's volume is the sum of
    ``area * distance / 3`` (pyramids on its faces from ``x_i``), and ``dV_i / dw_j = -area / (2 d)``
    for ``j != i`` (the face moves by ``dw / (2 d)``; Aurenhammer 1987).
    """
    xi = X[:, 0]
    u, v, q = X[:, 1] - xi, X[:, 2] - xi, X[:, 3] - xi
    d2 = (u * u).sum(-1)
    d = np.sqrt(d2)
    dwj, dwk = W[:, 1] - W[:, 0], W[:, 2] - W[:, 0]
    t = 0.5 - dwj / (2.0 * d2)
    edge_centre = t[:, None] * u
    triangle_centre = _planar_centre(u, v, d2 - dwj, (v * v).sum(-1) - dwk)
    sign = np.sign((np.cross(u, v) * q).sum(-1))
    tri = np.cross(triangle_centre - edge_centre, centres - xi - edge_centre)
    area = 0.5 * sign * (tri * u).sum(-1) / d
    return area, t * d, d
