"""Strut-strut contact: penalty contact between the struts, cylinders of diameter t about each
element's chord, as one more contribution to a corotational solve (:mod:`pcslab.fem.equations`).

**Gap.** Two elements ``a`` and ``b`` (chords ``x1 + s (x2 - x1)``) at parameters ``(s, t)`` are
``d = P(s) - Q(t)`` apart; the gap is ``g = |d| - (r_a + r_b)``, ``r`` half each element's
section diameter (graded sections too). The penalty energy ``W = k w g^2 / 2`` for ``g < 0``
gives the forces ``k w g A^T n`` (``n = d / |d|``, ``A = [(1-s) I, s I, -(1-t) I, -t I]`` on the
four nodes' translations) and the tangent, the exact Hessian of ``W`` with the contact points
moving (``ds/dX``, ``dt/dX`` from the stationarity of ``|d|``; Wriggers & Zavarise 1997).

**All angles** (after Meier, Popp & Wall 2016, 2017). Crossing struts touch at a point: the
closest points of the two chords (*point-to-point*, weight 1), counted where they lie on both
elements (``0 <= s, t < 1``: a crossing at a node counts once, by the elements that start
there). Nearly parallel ones touch along a line, where the closest point is undetermined and
jumps: there each chord's ``GAUSS_POINTS`` Gauss points are projected onto the other
(*Gauss-point-to-segment*, both ways, weights summing to 1, so a parallel contact over one
element is as stiff as a point), counted where the projection lies on the element. Between
``LINE_ANGLE`` and ``POINT_ANGLE`` the two are blended linearly in the angle. The blend is taken
at each step's start and held through its Newton iterations, so the tangent stays consistent.
Not modelled: the free end of a strut (a lattice's struts end in vertices, where the next strut
takes over) and, at a bend of a nearly parallel partner, the point that projects onto both of
its elements near the bend (counted twice) or onto neither (missed).

**Candidates.** Element pairs whose chords' bounding spheres come within ``margin_um`` (a
KD-tree of the element midpoints, never all pairs), rebuilt when a node has moved more than
half the margin since. Never in contact: elements that share a node, elements of one strut, and
pairs already closer than their radii in the reference geometry (struts meeting at a vertex).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from pcslab.errors import InputError
from pcslab.fem.segments import closest_points, line_parameters, project

#: below this angle (degrees) between two chords their contact is a line contact ...
LINE_ANGLE = 10.0
#: ... above this one a point contact; linearly blended in between (Meier, Popp & Wall 2017)
POINT_ANGLE = 20.0
#: Gauss-Legendre points per element of the line contact
GAUSS_POINTS = 5
#: the tangent keeps the blocks of pairs within this fraction of their radii of touching (explicit
#: zeros), so the sparsity pattern, and with it the factorisation's analysis, changes less often
PATTERN_BAND = 0.25


class StrutContact:
    """Penalty contact between the elements of ``model`` (see the module's notes).

    ``penalty`` (uN/um): the point contact's stiffness, by default that of the plates
    (:func:`~pcslab.fem.plate_contact.contact_penalty`, 1e3 x the stiffest element's E A / L).
    ``margin_um``: the candidate search's reach beyond touching (default: the largest diameter).
    """

    #: the penalty energy's Hessian, with the blend held through a step
    symmetric_tangent = True

    def __init__(self, model, penalty: float | None = None, margin_um: float | None = None):
        from pcslab.fem.plate_contact import contact_penalty
        from pcslab.model.model import graded_area_scale

        self.k = contact_penalty(model) if penalty is None else float(penalty)
        if not self.k > 0:
            raise InputError(f"the strut contact penalty must be positive, got {penalty}")
        self.X = np.asarray(model.nodes, float)
        self.elements = np.asarray(model.elements, dtype=np.int64)
        # the outer radius of each element's section, graded along the strut (the area's scale goes as
        # the radius squared); not the section factor, which halves a strut cut by a symmetry plane
        self.radius = model.section.outer_radius_um * np.sqrt(graded_area_scale(model.mesh, model.node_area_ratio))
        self.strut = np.asarray(model.mesh.element_strut)
        self.margin = float(2 * self.radius.max() if margin_um is None else margin_um)
        self.n_dofs = 6 * len(self.X)
        self.half_length = 0.5 * np.linalg.norm(self.X[self.elements[:, 1]] - self.X[self.elements[:, 0]], axis=1)
        gauss, weights = np.polynomial.legendre.leggauss(GAUSS_POINTS)
        self.gauss, self.gauss_weights = 0.5 * (gauss + 1), 0.5 * weights
        self._built_at = None
        self.pairs = np.zeros((0, 2), dtype=np.int64)
        self.blend = np.zeros(0)  # 0: point contact, 1: line contact
        self._search(np.zeros_like(self.X))

    # -- candidates ------------------------------------------------------------------------------
    def _search(self, U: np.ndarray) -> None:
        """Candidate pairs at displacements ``U``, and their blend from the chords' angle."""
        from scipy.spatial import cKDTree

        x = self.X + U
        ends = x[self.elements]
        mid = ends.mean(axis=1)
        half = 0.5 * np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1)
        reach = 2 * half.max() + 2 * self.radius.max() + self.margin
        pairs = cKDTree(mid).query_pairs(reach, output_type="ndarray")
        if len(pairs):
            i, j = pairs[:, 0], pairs[:, 1]
            e = self.elements
            shares = (e[i, 0] == e[j, 0]) | (e[i, 0] == e[j, 1]) | (e[i, 1] == e[j, 0]) | (e[i, 1] == e[j, 1])
            keep = ~shares & (self.strut[i] != self.strut[j])
            pairs = pairs[keep]
            pairs = pairs[self._reference_gap(pairs) > 0]  # touching already: struts at a vertex
        self.pairs = pairs.astype(np.int64).reshape(-1, 2)
        self._built_at = U.copy()
        self.blend = self._blend(x)

    def _reference_gap(self, pairs: np.ndarray) -> np.ndarray:
        e = self.elements
        p0, q0 = self.X[e[pairs[:, 0], 0]], self.X[e[pairs[:, 1], 0]]
        a, b = self.X[e[pairs[:, 0], 1]] - p0, self.X[e[pairs[:, 1], 1]] - q0
        s, t = closest_points(p0, a, q0, b)
        d = p0 + s[:, None] * a - q0 - t[:, None] * b
        return np.linalg.norm(d, axis=1) - self.radius[pairs[:, 0]] - self.radius[pairs[:, 1]]

    def _blend(self, x: np.ndarray) -> np.ndarray:
        e = self.elements[self.pairs]
        a = x[e[:, 0, 1]] - x[e[:, 0, 0]]
        b = x[e[:, 1, 1]] - x[e[:, 1, 0]]
        cos = np.abs(np.einsum("ij,ij->i", a, b)) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
        angle = np.degrees(np.arccos(np.clip(cos, 0.0, 1.0)))
        return np.clip((POINT_ANGLE - angle) / (POINT_ANGLE - LINE_ANGLE), 0.0, 1.0)

    def _moved_too_far(self, U: np.ndarray) -> bool:
        return bool(np.max(np.linalg.norm(U - self._built_at, axis=1), initial=0.0) > 0.5 * self.margin)

    # -- contact points --------------------------------------------------------------------------
    def _points(self, U: np.ndarray):
        """Every contact point of the candidates at ``U``: pair, ``s``, ``t``, which of them follow
        the closest point (free), and the weight."""
        x = self.X + U
        e = self.elements[self.pairs]
        p0, q0 = x[e[:, 0, 0]], x[e[:, 1, 0]]
        a, b = x[e[:, 0, 1]] - p0, x[e[:, 1, 1]] - q0
        point = np.flatnonzero(self.blend < 1.0)
        s, t = line_parameters(p0[point], a[point], q0[point], b[point])
        inside = (s >= 0) & (s < 1) & (t >= 0) & (t < 1)  # half-open: a crossing at a node counts once
        rows, S, T, W = [point[inside]], [s[inside]], [t[inside]], [1.0 - self.blend[point[inside]]]
        free_s, free_t = [np.ones(inside.sum(), bool)], [np.ones(inside.sum(), bool)]
        line = np.flatnonzero(self.blend > 0.0)
        for k in range(len(self.gauss)):  # a's Gauss points onto b, then b's onto a
            g = self.gauss[k]
            w = 0.5 * self.gauss_weights[k] * self.blend[line]
            t_k = project(p0[line] + g * a[line], q0[line], b[line])
            s_k = project(q0[line] + g * b[line], p0[line], a[line])
            on_b, on_a = (t_k >= 0) & (t_k < 1), (s_k >= 0) & (s_k < 1)  # projections onto the segment only
            rows += [line[on_b], line[on_a]]
            S += [np.full(on_b.sum(), g), s_k[on_a]]
            T += [t_k[on_b], np.full(on_a.sum(), g)]
            free_s += [np.zeros(on_b.sum(), bool), np.ones(on_a.sum(), bool)]
            free_t += [np.ones(on_b.sum(), bool), np.zeros(on_a.sum(), bool)]
            W += [w[on_b], w[on_a]]
        return (
            np.concatenate(rows),
            np.concatenate(S),
            np.concatenate(T),
            np.concatenate(free_s),
            np.concatenate(free_t),
            np.concatenate(W),
        )

    def _evaluate(self, U: np.ndarray, tangent: bool):
        """Gaps of every contact point; forces ``(c, 12)`` and, with ``tangent``, Hessians
        ``(c, 12, 12)`` of those within ``PATTERN_BAND`` of touching (zero where not touching)."""
        pair, s, t, free_s, free_t, w = self._points(U)
        x = self.X + U
        e = self.elements[self.pairs[pair]]  # (c, 2, 2)
        p0, q0 = x[e[:, 0, 0]], x[e[:, 1, 0]]
        a, b = x[e[:, 0, 1]] - p0, x[e[:, 1, 1]] - q0
        d = p0 + s[:, None] * a - q0 - t[:, None] * b
        dist = np.linalg.norm(d, axis=1)
        R = self.radius[self.pairs[pair, 0]] + self.radius[self.pairs[pair, 1]]
        gap = dist - R
        near = gap < PATTERN_BAND * R
        c = np.flatnonzero(near)
        nodes = e[c].reshape(-1, 4)
        s, t, w, gap_c, dist_c = s[c], t[c], w[c], gap[c], np.maximum(dist[c], 1e-300)
        n = d[c] / dist_c[:, None]
        a, b, d = a[c], b[c], d[c]
        free_s, free_t = free_s[c], free_t[c]
        pen = np.minimum(gap_c, 0.0)  # only a penetration pushes
        kw = self.k * w
        shape = np.stack([1 - s, s, -(1 - t), -t], axis=1)  # A's blocks' factors
        f = (kw * pen)[:, None, None] * shape[:, :, None] * n[:, None, :]  # (c, 4, 3)
        if not tangent:
            return pair[c], nodes, f.reshape(-1, 12), None, gap
        m = len(c)
        # A (c, 3, 12)
        A = np.zeros((m, 3, 12))
        for k in range(4):
            A[:, :, 3 * k : 3 * k + 3] = shape[:, k, None, None] * np.eye(3)
        # stationarity: F1 = d.a, F2 = d.b; dF1/dX = a^T A + [-d, d, 0, 0], dF2/dX = b^T A + [0, 0, -d, d]
        zero = np.zeros_like(d)
        dF1 = np.einsum("ci,cij->cj", a, A) + np.concatenate([-d, d, zero, zero], axis=1)
        dF2 = np.einsum("ci,cij->cj", b, A) + np.concatenate([zero, zero, -d, d], axis=1)
        aa, bb, ab = (np.einsum("ij,ij->i", u, v) for u, v in ((a, a), (b, b), (a, b)))
        ds, dt = np.zeros((m, 12)), np.zeros((m, 12))
        both = free_s & free_t
        det = -aa * bb + ab**2  # of [[aa, -ab], [ab, -bb]]
        ok = both & (np.abs(det) > 1e-12 * aa * bb)
        # [[aa, -ab], [ab, -bb]] [ds; dt] = -[dF1; dF2]
        ds[ok] = (-(-bb[ok])[:, None] * dF1[ok] + (-ab[ok])[:, None] * dF2[ok]) / det[ok, None]
        dt[ok] = (-aa[ok][:, None] * dF2[ok] + ab[ok][:, None] * dF1[ok]) / det[ok, None]
        only_t = free_t & ~free_s
        dt[only_t] = dF2[only_t] / bb[only_t, None]
        only_s = free_s & ~free_t
        ds[only_s] = -dF1[only_s] / aa[only_s, None]
        J = A + a[:, :, None] * ds[:, None, :] - b[:, :, None] * dt[:, None, :]  # dd/dX
        nA = np.einsum("ci,cij->cj", n, A)  # n^T A (c, 12)
        proj = (np.eye(3) - n[:, :, None] * n[:, None, :]) / dist_c[:, None, None]
        c_s = np.concatenate([-n, n, zero, zero], axis=1)
        c_t = np.concatenate([zero, zero, n, -n], axis=1)
        active = (pen < 0)[:, None, None]
        H = nA[:, :, None] * nA[:, None, :] + pen[:, None, None] * (
            np.einsum("cik,cij,cjl->ckl", A, proj, J)
            + c_s[:, :, None] * ds[:, None, :]
            + c_t[:, :, None] * dt[:, None, :]
        )
        H = np.where(active, kw[:, None, None] * H, 0.0)
        return pair[c], nodes, f.reshape(-1, 12), H, gap

    # -- the contribution ------------------------------------------------------------------------
    def residual(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> np.ndarray:
        """``(n_dofs,)`` the contact forces on the nodes' translations, with the residual's sign."""
        _, nodes, f, _, _ = self._evaluate(U, tangent=False)
        dofs = (6 * nodes[:, :, None] + np.arange(3)).reshape(-1, 12)
        return np.bincount(dofs.ravel(), weights=f.ravel(), minlength=self.n_dofs)

    def tangent(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> sp.coo_matrix:
        """``(n_dofs, n_dofs)`` d residual / d translations (explicit zeros on the pairs within
        ``PATTERN_BAND`` of touching)."""
        _, nodes, _, H, _ = self._evaluate(U, tangent=True)
        dofs = (6 * nodes[:, :, None] + np.arange(3)).reshape(-1, 12)
        rows = np.repeat(dofs, 12, axis=1).ravel()
        cols = np.tile(dofs, (1, 12)).ravel()
        return sp.coo_matrix((H.ravel(), (rows, cols)), shape=(self.n_dofs, self.n_dofs))

    # -- steps -----------------------------------------------------------------------------------
    def settle(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> bool:
        """Near convergence: a node moved beyond half the margin since the search, so a pair not
        among the candidates may touch; search again and iterate on (True)."""
        if self._moved_too_far(U):
            self._search(U)
            return True
        return False

    def revert(self) -> None:
        """A step starts from the last converged state (the candidates and blend stay theirs)."""

    def commit(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> None:
        """A converged step: the blend of the next is taken here, the candidates renewed if need be."""
        if self._moved_too_far(U):
            self._search(U)
        else:
            self.blend = self._blend(self.X + U)

    # -- what it did -----------------------------------------------------------------------------
    def state(self, U: np.ndarray) -> dict:
        """At ``U``: the pairs in contact, the deepest penetration (um) and the penalty energy (uN um)."""
        pair, s, t, _, _, w = self._points(U)
        x = self.X + U
        e = self.elements[self.pairs[pair]]
        d = x[e[:, 0, 0]] + s[:, None] * (x[e[:, 0, 1]] - x[e[:, 0, 0]])
        d -= x[e[:, 1, 0]] + t[:, None] * (x[e[:, 1, 1]] - x[e[:, 1, 0]])
        gap = np.linalg.norm(d, axis=1) - self.radius[self.pairs[pair, 0]] - self.radius[self.pairs[pair, 1]]
        pen = np.minimum(gap, 0.0)
        return {
            "contact_pairs": len(np.unique(pair[pen < 0])),
            "max_strut_penetration_um": float(-pen.min(initial=0.0)),
            "contact_energy_uN_um": float(0.5 * self.k * np.sum(w * pen**2)),
        }
