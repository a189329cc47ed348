"""Strut-strut contact: penalty contact between the struts, cylinders of diameter t about each
element's chord, as one more contribution to a corotational solve (:mod:`pcslab.fem.equations`).

**Gap.** Two elements ``a`` and ``b`` (chords ``x1 + s (x2 - x1)``) at parameters ``(s, t)`` are
``d = P(s) - Q(t)`` apart; the gap is ``g = |d| - (r_a + r_b)``, ``r`` half each element's
section diameter (graded sections too). The penalty energy ``W = k w g^2 / 2`` for ``g < 0``
gives the forces ``k w g A^T n`` (``n = d / |d|``, ``A = [(1-s) I, s I, -(1-t) I, -t I]`` on the
four nodes' translations) and the tangent, the exact Hessian of ``W`` with the contact points
moving (``ds/dX``, ``dt/dX`` from the stationarity of ``|d|``; Wriggers & Zavarise 1997).

**All angles** (after Meier, Popp & Wall 2016, 2017). Crossing struts touch at a point: the
closest points of the two chords (*point-to-point*, weight 1), the distance of the two segments,
which is continuous as the crossing moves from one element to the next (where both elements
meet, both touch: the contact is stiffer there, not its force discontinuous). Nearly parallel
ones touch along a line, where the closest point is undetermined and
jumps: there each chord's ``GAUSS_POINTS`` Gauss points are projected onto the other
(*Gauss-point-to-segment*, both ways, weights summing to 1, so a parallel contact over one
element is as stiff as a point), counted where the projection lies on the element. Between
``LINE_ANGLE`` and ``POINT_ANGLE`` the two are blended linearly in the angle. The blend is taken
at each step's start and held through its Newton iterations, so the tangent stays consistent.

**Active set.** Each pair has ``1 + 2 GAUSS_POINTS`` contact points (its point contact, each
chord's Gauss points). As for the plates (:mod:`pcslab.fem.plate_contact`), the points in
contact are a set held through Newton's iterations, where each acts both ways (``W`` for either
sign of ``g``, up to ``RELEASE_GAP`` apart), and updated near convergence: points that penetrate
join, points pulled apart or slid off their element leave, each at most once a step. A penalty
switched on and off within the iterations makes Newton cycle between the two sides of a touching
point.
Not modelled: at a bend of a nearly parallel partner, a Gauss point that projects onto both of
its elements near the bend is counted twice, and one that projects beyond both is missed.

**Smooth law** (``smooth_band``, the cells' contact). No set: every point within an onset of
``smooth_band`` of the radii's sum about touching acts, at every evaluation, with an energy whose
force and stiffness are continuous (:func:`smooth_penalty`), so no set changes near convergence.
A contact pressed by more than ``k band / 2`` sits where the penalty alone puts it; a lighter one
a little apart, within half the onset.

**Candidates.** Element pairs whose struts' surfaces come within ``margin_um`` (the pairs of a
KD-tree of the element midpoints, never all pairs, sifted by the chords' distance), rebuilt when
a node has moved more than half the margin since. Never in contact: elements that share a node,
elements of one strut, and pairs already closer than their radii in the reference geometry
(struts meeting at a vertex).
"""

from __future__ import annotations

import functools
import time

import numpy as np
import scipy.sparse as sp

from pcslab.errors import InputError
from pcslab.fem.segments import closest_points, project
from pcslab.fem.strut_friction import friction_forces, friction_tangent

#: below this angle (degrees) between two chords their contact is a line contact ...
LINE_ANGLE = 10.0
#: ... above this one a point contact; linearly blended in between (Meier, Popp & Wall 2017)
POINT_ANGLE = 20.0
#: Gauss-Legendre points per element of the line contact
GAUSS_POINTS = 5
#: a Newton update may carry two struts not yet in contact this far into each other (a fraction
#: of their radii's sum) before it is cut short (:meth:`StrutContact.step_limit`) ...
ONSET_DEPTH = 0.1
#: ... by halving it at most this many times
STEP_HALVINGS = 8
#: a point of the active set that a Newton iteration has pulled this far apart (a fraction of the
#: radii's sum) acts with no force in that iteration; it leaves the set at the next settle. Acting
#: both ways, a penalty pulled a point back over gaps of tens of um in a collapsing cell space, with
#: forces of thousands of cell forces (F_c = 100 nN, issue 17)
RELEASE_GAP = ONSET_DEPTH
#: a converged contact deeper than this share of the strut diameter is visible interpenetration: the
#: run warns that the penalty is too small
PENETRATION_WARNING = 0.05


def overlap_warning(depth_um: float, diameter_um: float, penalty: str) -> str | None:
    """The warning of a run whose struts overlapped by ``depth_um`` at most, if that is visible
    interpenetration (over ``PENETRATION_WARNING`` of the diameter); ``penalty`` says what the
    penalty factor was (``"default 1e3"``, ``"now 1"``)."""
    share = depth_um / diameter_um
    if share <= PENETRATION_WARNING:
        return None
    return (
        f"struts overlapped by up to {depth_um:.3g} um ({100 * share:.1f} % of their diameter): "
        f"raise contact_penalty_factor ({penalty})"
    )


def smooth_penalty(g: np.ndarray, band: np.ndarray):
    """The smooth law's ``phi'(g)`` and ``phi''(g)`` (the energy ``k w phi(g)``): the penalty's
    ``phi = g^2 / 2`` below ``-band / 2``, nothing beyond ``+band / 2``, and between them the cubic
    that meets both with its force and stiffness, ``phi' = -(band / 2 - g)^2 / (2 band)``. A contact
    pressed by more than ``k band / 2`` sits where the penalty alone puts it."""
    half = 0.5 * band
    onset = g > -half
    slope = np.where(onset, -((half - g) ** 2) / (2 * band), g)
    curvature = np.where(onset, (half - g) / band, 1.0)
    apart = g >= half
    return np.where(apart, 0.0, slope), np.where(apart, 0.0, curvature)


def _in_sorted(keys: np.ndarray, sorted_keys: np.ndarray) -> np.ndarray:
    """Which of ``keys`` are in ``sorted_keys``, and where: ``(found, index)``."""
    at = np.searchsorted(sorted_keys, keys)
    if not len(sorted_keys):
        return np.zeros(len(keys), dtype=bool), at
    return sorted_keys[np.minimum(at, len(sorted_keys) - 1)] == keys, at


def _timed(method):
    """Add the method's wall time to ``self.elapsed_s`` (the contact's share of a run)."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        t0 = time.perf_counter()
        try:
            return method(self, *args, **kwargs)
        finally:
            self.elapsed_s += time.perf_counter() - t0

    return wrapper


class StrutContact:
    """Penalty contact between the elements of ``model`` (see the module's notes).

    ``penalty`` (uN/um): the point contact's stiffness, by default that of the plates
    (:func:`~pcslab.fem.plate_contact.contact_penalty`, 1e3 x the stiffest element's E A / L).
    ``margin_um``: the candidate search's reach beyond touching (default: the largest diameter).
    ``friction``: Coulomb's coefficient between struts (:mod:`pcslab.fem.strut_friction`; 0:
    frictionless, whose tangent is symmetric). ``smooth_band``: the smooth law's onset, a share of
    the radii's sum (frictionless only); None: the active set.
    """

    #: the penalty energy's Hessian, with the blend held through a step
    symmetric_tangent = True

    def __init__(
        self,
        model,
        penalty: float | None = None,
        margin_um: float | None = None,
        friction: float = 0.0,
        smooth_band: float | None = None,
    ):
        from pcslab.fem.plate_contact import contact_penalty
        from pcslab.model.model import graded_area_scale

        self.k = contact_penalty(model) if penalty is None else float(penalty)
        if not self.k > 0:
            raise InputError(f"the strut contact penalty must be positive, got {penalty}")
        self.mu = float(friction)
        if not self.mu >= 0:
            raise InputError(f"the strut friction coefficient must be 0 or more, got {friction}")
        self.symmetric_tangent = self.mu == 0.0  # slip's tangent is not
        self.band = None if smooth_band is None else float(smooth_band)
        if self.band is not None and not (self.band > 0 and self.mu == 0):
            raise InputError(
                f"a smooth contact takes a positive band and no friction, got {smooth_band}, mu {friction}"
            )
        self.X = np.asarray(model.nodes, float)
        self.elements = np.asarray(model.elements, dtype=np.int64)
        # the outer radius of each element's section, graded along the strut (the area's scale goes as
        # the radius squared); not the section factor, which halves a strut cut by a symmetry plane
        self.radius = model.section.outer_radius_um * np.sqrt(graded_area_scale(model.mesh, model.node_area_ratio))
        self.strut = np.asarray(model.mesh.element_strut)
        self.margin = float(2 * self.radius.max() if margin_um is None else margin_um)
        self.n_dofs = 6 * len(self.X)
        gauss, weights = np.polynomial.legendre.leggauss(GAUSS_POINTS)
        self.gauss, self.gauss_weights = 0.5 * (gauss + 1), 0.5 * weights
        self.pairs = np.zeros((0, 2), dtype=np.int64)
        self.active = np.zeros((0, self.slots), dtype=bool)
        self.elapsed_s = 0.0  # the time spent in the contact terms and their search
        self._U_start = np.zeros_like(self.X)  # the step's start, where friction's slip is counted from
        self._touching_as_built = np.sort(self._keys(self._nearby_pairs(self.X, 0.0)))  # struts at a vertex
        self._search(np.zeros_like(self.X))
        self._keep_step_start()

    @property
    def slots(self) -> int:
        """Contact points per pair: the point contact, then a's Gauss points on b, b's on a."""
        return 1 + 2 * len(self.gauss)

    # -- candidates ------------------------------------------------------------------------------
    def _search(self, U: np.ndarray) -> None:
        """Candidate pairs at displacements ``U`` (the active points of pairs that stay kept), and
        their blend from the chords' angle."""
        x = self.X + U
        pairs = self._candidate_pairs(x)
        old_key, new_key = self._keys(self.pairs), self._keys(pairs)
        kept, at = _in_sorted(new_key, old_key)

        def carried(values, dtype=bool):  # the old pairs' values on the new list
            out = np.zeros((len(pairs),) + values.shape[1:], dtype=dtype)
            out[kept] = values[at[kept]]
            return out

        old_blend = getattr(self, "blend", np.zeros(0))
        self.active, self._left = carried(self.active), carried(getattr(self, "_left", self.active))
        self.in_pattern = carried(getattr(self, "in_pattern", np.zeros(len(self.pairs), bool)))
        self.Q0 = carried(getattr(self, "Q0", np.zeros((len(self.pairs), self.slots, 3))), float)
        self.pairs = pairs
        self._built_at = U.copy()
        blend = self._blend(x)  # pairs already there keep the blend of the step's start
        blend[kept] = old_blend[at[kept]]
        self.blend = blend
        self._anchor()

    def _candidate_pairs(self, x: np.ndarray) -> np.ndarray:
        """``(p, 2)`` element pairs, sorted, whose surfaces come within the margin at positions
        ``x``, less those that never touch (sharing a node, on one strut, or touching as built)."""
        pairs = self._nearby_pairs(x, self.margin, exclude=self._touching_as_built)
        return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if len(pairs) else pairs

    def _nearby_pairs(self, x: np.ndarray, within_um: float, exclude: np.ndarray | None = None) -> np.ndarray:
        """``(p, 2)`` element pairs ``i < j`` on different struts, sharing no node and not in the
        sorted keys ``exclude``, whose surfaces at positions ``x`` are less than ``within_um``
        apart (their chords' distance less their radii; the chords' bounding spheres first, by a
        KD-tree of the midpoints, never all pairs)."""
        from scipy.spatial import cKDTree

        ends = x[self.elements]
        mid = ends.mean(axis=1)
        half = 0.5 * np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1)
        reach = 2 * half.max() + 2 * self.radius.max() + within_um
        pairs = cKDTree(mid).query_pairs(reach, output_type="ndarray").reshape(-1, 2).astype(np.int64)
        if not len(pairs):
            return pairs
        i, j = pairs[:, 0], pairs[:, 1]
        # no chord point lies farther than its half length from its midpoint: a pair whose
        # midpoints are farther apart than both halves, both radii and the distance cannot come
        # that close (the chords' distance below would drop it; this finds it cheaply)
        bound = half[i] + half[j] + self.radius[i] + self.radius[j] + within_um
        near = np.linalg.norm(mid[i] - mid[j], axis=1) < bound * (1 + 1e-9)
        pairs = pairs[near]
        i, j = pairs[:, 0], pairs[:, 1]
        e = self.elements
        shares = (e[i, 0] == e[j, 0]) | (e[i, 0] == e[j, 1]) | (e[i, 1] == e[j, 0]) | (e[i, 1] == e[j, 1])
        pairs = pairs[~shares & (self.strut[i] != self.strut[j])]
        if exclude is not None:
            pairs = pairs[~_in_sorted(self._keys(pairs), exclude)[0]]
        # within the distance now: no chord point moves more than its nodes, so a pair farther
        # apart cannot touch before some node has moved half the margin, which renews the search
        return pairs[self._segment_gaps(x, pairs) < within_um]

    def _keys(self, pairs: np.ndarray) -> np.ndarray:
        """The keys ``i n + j`` of element pairs ``(i, j)``, in their order (sorted where they are)."""
        return pairs[:, 0] * len(self.elements) + pairs[:, 1]

    def _radii(self, pairs: np.ndarray) -> np.ndarray:
        """The sum of each pair's two radii (um): the axes' distance at touching."""
        return self.radius[pairs[:, 0]] + self.radius[pairs[:, 1]]

    def _longest_chord(self, x: np.ndarray) -> float:
        ends = x[self.elements]
        return float(np.sqrt(np.max(np.sum((ends[:, 1] - ends[:, 0]) ** 2, axis=1), initial=0.0)))

    def _segment_gaps(self, x: np.ndarray, pairs: np.ndarray) -> np.ndarray:
        """The distance of each pair's chords at positions ``x``, less their radii (um)."""
        e = self.elements[pairs]
        p0, q0 = x[e[:, 0, 0]], x[e[:, 1, 0]]
        a, b = x[e[:, 0, 1]] - p0, x[e[:, 1, 1]] - q0
        s, t = closest_points(p0, a, q0, b)
        d = p0 + s[:, None] * a - q0 - t[:, None] * b
        return np.linalg.norm(d, axis=1) - self.radius[pairs[:, 0]] - self.radius[pairs[:, 1]]

    def _anchor(self) -> None:
        """Each contact point's material parameters at the step's start (friction's slip)."""
        *_, self.S0, self.T0 = self._points(self._U_start)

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
        """Every contact point of the candidates at ``U``, ``(pairs, slots)`` arrays: its weight,
        whether it lies on its elements (on), its gap (slot 0's: the segments' distance less
        the radii) and its parameters s, t on the two chords. :meth:`_active_points` takes the
        same points, the active ones only."""
        x = self.X + U
        e = self.elements[self.pairs]
        p0, q0 = x[e[:, 0, 0]], x[e[:, 1, 0]]
        a, b = x[e[:, 0, 1]] - p0, x[e[:, 1, 1]] - q0
        m, n_g = len(self.pairs), len(self.gauss)
        S, T = np.zeros((m, self.slots)), np.zeros((m, self.slots))
        W = np.zeros((m, self.slots))
        on = np.zeros((m, self.slots), bool)
        # an active point that slid off its element acts at the clamped closest point until it
        # leaves the set: the forces stay continuous through Newton's iterations
        S[:, 0], T[:, 0] = closest_points(p0, a, q0, b)  # the segments' distance: continuous everywhere
        W[:, 0] = 1.0 - self.blend
        on[:, 0] = self.blend < 1.0
        line = self.blend > 0.0
        for k, g in enumerate(self.gauss):  # a's Gauss points onto b (slot 1 + k), b's onto a (1 + n_g + k)
            w = 0.5 * self.gauss_weights[k] * self.blend
            t_k = project(p0 + g * a, q0, b)
            s_k = project(q0 + g * b, p0, a)
            i, j = 1 + k, 1 + n_g + k
            S[:, i], T[:, i], W[:, i] = g, np.clip(t_k, 0, 1), w
            S[:, j], T[:, j], W[:, j] = np.clip(s_k, 0, 1), g, w
            on[:, i] = line & (t_k >= 0) & (t_k < 1)  # projections onto the segment only
            on[:, j] = line & (s_k >= 0) & (s_k < 1)
        d = p0[:, None] + S[..., None] * a[:, None] - q0[:, None] - T[..., None] * b[:, None]
        R = self._radii(self.pairs)[:, None]
        gap = np.linalg.norm(d, axis=-1) - R
        return W, on, gap, S, T

    def _touching(self, U: np.ndarray) -> np.ndarray:
        """``(pairs, slots)`` the points that act at ``U``: the active set's, or in the smooth law
        those within its onset."""
        if self.band is None:
            return self.active
        _, on, gap, _, _ = self._points(U)
        R = self._radii(self.pairs)
        return on & (gap < 0.5 * self.band * R[:, None])

    def struts_touch(self, U: np.ndarray) -> bool:
        """Whether any point acts at ``U``."""
        return bool(self._touching(U).any())

    def _active_points(self, x: np.ndarray, acting: np.ndarray | None = None):
        """The ``acting`` points (default: the active set) at positions ``x``: pair, ``s``, ``t``,
        free flags, weight and slot."""
        pair, slot = np.nonzero(self.active if acting is None else acting)
        e = self.elements[self.pairs[pair]]
        p0, q0 = x[e[:, 0, 0]], x[e[:, 1, 0]]
        a, b = x[e[:, 0, 1]] - p0, x[e[:, 1, 1]] - q0
        n_g = len(self.gauss)
        s, t = np.zeros(len(pair)), np.zeros(len(pair))
        blend = self.blend[pair]
        w = np.where(slot == 0, 1.0 - blend, 0.5 * blend * self.gauss_weights[(slot - 1) % n_g])
        point, on_b = slot == 0, (slot >= 1) & (slot <= n_g)
        on_a = slot > n_g
        s[point], t[point] = closest_points(p0[point], a[point], q0[point], b[point])
        g_b, g_a = self.gauss[slot[on_b] - 1], self.gauss[slot[on_a] - 1 - n_g]
        s[on_b] = g_b
        t[on_b] = np.clip(project(p0[on_b] + g_b[:, None] * a[on_b], q0[on_b], b[on_b]), 0, 1)
        t[on_a] = g_a
        s[on_a] = np.clip(project(q0[on_a] + g_a[:, None] * b[on_a], p0[on_a], a[on_a]), 0, 1)
        free_s = ~on_b & (s > 0) & (s < 1)
        free_t = ~on_a & (t > 0) & (t < 1)
        return pair, e, p0, q0, a, b, s, t, free_s, free_t, w, slot

    def _evaluate(self, U: np.ndarray, tangent: bool):
        """The forces ``(c, 12)`` of the active points and their four nodes ``(c, 4)``; with
        ``tangent`` also the Hessians summed per pair, ``(p, 12, 12)``, and those pairs' nodes."""
        pair, e, p0, q0, a, b, s, t, free_s, free_t, w, slot = self._active_points(self.X + U, self._touching(U))
        nodes = e.reshape(-1, 4)
        d = p0 + s[:, None] * a - q0 - t[:, None] * b
        R = self._radii(self.pairs[pair])
        dist = np.maximum(np.linalg.norm(d, axis=1), 1e-9 * R)  # axes crossing: a diverging iterate
        g = dist - R
        n = d / dist[:, None]
        kw = np.where(g > RELEASE_GAP * R, 0.0, self.k * w)  # released: pulled well apart
        slope, curvature = (g, 1.0) if self.band is None else smooth_penalty(g, self.band * R)
        shape = np.stack([1 - s, s, -(1 - t), -t], axis=1)  # A's blocks' factors
        f = (kw * slope)[:, None, None] * shape[:, :, None] * n[:, None, :]  # (c, 4, 3): k w phi'(g) A^T n
        f = f.reshape(-1, 12)
        if self.mu > 0:
            args = self._friction_arguments(U, pair, slot, nodes, s, t, free_s, free_t, R, kw)
            f_friction, _, slipping = friction_forces(*args, self.mu)
            f = f + f_friction
        if not tangent:
            return nodes, f, None, None
        m = len(pair)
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
        det = ab**2 - aa * bb  # of [[aa, -ab], [ab, -bb]]; point contact only above LINE_ANGLE at the step's start
        # [[aa, -ab], [ab, -bb]] [ds; dt] = -[dF1; dF2]
        ds[both] = (bb[both, None] * dF1[both] - ab[both, None] * dF2[both]) / det[both, None]
        dt[both] = (ab[both, None] * dF1[both] - aa[both, None] * dF2[both]) / det[both, None]
        only_t = free_t & ~free_s
        dt[only_t] = dF2[only_t] / bb[only_t, None]
        only_s = free_s & ~free_t
        ds[only_s] = -dF1[only_s] / aa[only_s, None]
        J = A + a[:, :, None] * ds[:, None, :] - b[:, :, None] * dt[:, None, :]  # dd/dX
        nA = np.einsum("ci,cij->cj", n, A)  # n^T A = dg/dX
        proj = (np.eye(3) - n[:, :, None] * n[:, None, :]) / dist[:, None, None]  # dn/dd
        c_s = np.concatenate([-n, n, zero, zero], axis=1)  # d(A^T n)/ds
        c_t = np.concatenate([zero, zero, n, -n], axis=1)  # d(A^T n)/dt
        H = np.asarray(curvature)[..., None, None] * nA[:, :, None] * nA[:, None, :] + slope[:, None, None] * (
            np.einsum("cik,cij,cjl->ckl", A, proj, J)
            + c_s[:, :, None] * ds[:, None, :]
            + c_t[:, :, None] * dt[:, None, :]
        )
        H *= kw[:, None, None]
        if self.mu > 0:
            H += friction_tangent(*args, self.mu, slipping)
        # the Hessians summed per pair, on every pair that has acted since it became a candidate
        # (zeros where it does not act now): the pattern then changes only as contacts are first
        # found, not at each point that leaves or joins again, and the factorisation keeps its analysis
        self.in_pattern[pair] = True
        in_pattern = np.flatnonzero(self.in_pattern)
        H_pair = np.zeros((len(in_pattern), 12, 12))
        np.add.at(H_pair, np.searchsorted(in_pattern, pair), H)
        return nodes, f, H_pair, self.elements[self.pairs[in_pattern]].reshape(-1, 4)

    def _friction_arguments(self, U, pair, slot, nodes, s, t, free_s, free_t, radii, kw):
        """What :func:`~pcslab.fem.strut_friction.friction_forces` takes for the active points."""
        x, x_start = self.X + U, self.X + self._U_start
        return (
            x[nodes],
            x_start[nodes],
            s,
            t,
            free_s,
            free_t,
            self.S0[pair, slot],
            self.T0[pair, slot],
            self.Q0[pair, slot],
            radii,
            kw,
        )

    def _friction_now(self, U: np.ndarray):
        """The tangential forces ``q (c, 3)`` of the active points at ``U``, their pair and slot, and
        which slip."""
        pair, e, *_, s, t, free_s, free_t, w, slot = self._active_points(self.X + U)
        R = self._radii(self.pairs[pair])
        args = self._friction_arguments(U, pair, slot, e.reshape(-1, 4), s, t, free_s, free_t, R, self.k * w)
        _, q, slipping = friction_forces(*args, self.mu)
        return q, pair, slot, slipping

    # -- the contribution ------------------------------------------------------------------------
    @_timed
    def residual(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> np.ndarray:
        """``(n_dofs,)`` the contact forces on the nodes' translations, with the residual's sign."""
        return self._assemble(*self._evaluate(U, tangent=False))[0]

    @_timed
    def tangent(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> sp.coo_matrix:
        """``(n_dofs, n_dofs)`` d residual / d translations."""
        return self._assemble(*self._evaluate(U, tangent=True))[1]

    @_timed
    def residual_and_tangent(self, U: np.ndarray, Rn: np.ndarray, lam: float):
        """Both at once, from one evaluation of the contact points."""
        return self._assemble(*self._evaluate(U, tangent=True))

    def _assemble(self, nodes, f, H, pair_nodes):
        dofs = (6 * nodes[:, :, None] + np.arange(3)).reshape(-1, 12)
        r = np.bincount(dofs.ravel(), weights=f.ravel(), minlength=self.n_dofs)
        if H is None:
            return r, None
        dofs = (6 * pair_nodes[:, :, None] + np.arange(3)).reshape(-1, 12)
        rows = np.repeat(dofs, 12, axis=1).ravel()
        cols = np.tile(dofs, (1, 12)).ravel()
        return r, sp.coo_matrix((H.ravel(), (rows, cols)), shape=(self.n_dofs, self.n_dofs))

    # -- the active set --------------------------------------------------------------------------
    @_timed
    def settle(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> bool:
        """Near convergence: points that penetrate join the set; points pulled apart, or slid off
        their element, leave it, each at most once a step. A node that moved beyond half the margin
        since the search brings a new search first. True if the set changed (Newton iterates on).
        The smooth law has no set: only the search, if it changed the forces."""
        if self.band is not None:
            return self._renewed(U)
        dropped = False
        if self._moved_too_far(U):
            before = int(self.active.sum())
            self._search(U)
            dropped = int(self.active.sum()) != before  # points of pairs no longer candidates
        _, on, gap, _, _ = self._points(U)
        join = ~self.active & on & (gap < 0)
        leave = self.active & ~self._left & ((gap > 0) | ~on)
        self._left |= leave
        self.active = (self.active | join) & ~leave
        return bool(dropped or join.any() or leave.any())

    def _renewed(self, U: np.ndarray) -> bool:
        """The smooth law's candidates renewed if a node moved beyond half the margin; True if that
        changed the forces at ``U``."""
        if not self._moved_too_far(U):
            return False
        before = self._assemble(*self._evaluate(U, tangent=False))[0]
        self._search(U)
        return not np.array_equal(before, self._assemble(*self._evaluate(U, tangent=False))[0])

    @_timed
    def step_limit(self, U: np.ndarray, du: np.ndarray) -> float:
        """The largest fraction ``2^-k`` of the Newton update ``du`` ``(n_dofs,)`` from ``U`` that
        neither carries two struts, not in contact at ``U``, more than ``ONSET_DEPTH`` of their
        radii into each other, nor through each other (:meth:`_passed_through`). Contact is
        otherwise seen only near convergence, when a collapsing cell space has pushed struts deep
        into or through one another (issue 17). In the spirit of the collision-filtered line search
        of Li et al., "Incremental Potential Contact" (2020), for a penalty."""
        d = du.reshape(-1, 6)[:, :3]
        move = float(np.sqrt(np.max(np.einsum("ij,ij->i", d, d), initial=0.0)))
        if 2 * move <= ONSET_DEPTH * 2 * self.radius.min():
            return 1.0  # no two struts come closer by more than twice the largest move
        if self._moved_too_far(U):
            self._search(U)  # as settle would (a failed step reverts it)
        n = len(self.elements)
        touching = self.pairs[self._touching(U).any(axis=1)]
        touching_keys = np.sort(self._keys(touching))
        x0 = self.X + U
        longest = self._longest_chord(x0)
        alpha = 1.0
        pairs = None
        for _ in range(STEP_HALVINGS):
            x = x0 + alpha * d
            if pairs is None and self._longest_chord(x) > 2 * longest:
                alpha *= 0.5  # an update that stretches an element two-fold is no state to search
                continue
            if pairs is None:
                pairs = self.pairs  # the last search's candidates
                if alpha * move > 0.5 * self.margin:  # and those near at its end (not a search widened
                    # by the move: a collapsing cell space moves nodes by 100 um in one update, and
                    # so many pairs would not fit in memory; pairs that pass each other far from
                    # both ends of such a move are not seen)
                    ahead = self._candidate_pairs(x)
                    keys = np.union1d(self._keys(pairs), self._keys(ahead))
                    pairs = np.stack([keys // n, keys % n], axis=1)
                R = self._radii(pairs)
                # the chords' distance changes by no more than their nodes' moves against each other:
                # only pairs that move towards the allowed depth can reach it
                e = self.elements[pairs]
                relative = np.linalg.norm(d[e[:, 0]][:, :, None] - d[e[:, 1]][:, None, :], axis=-1).max(axis=(1, 2))
                g0 = self._segment_gaps(x0, pairs)
                near = alpha * relative > g0 + ONSET_DEPTH * R
                pairs, R, g0 = pairs[near], R[near], g0[near]
                seen = _in_sorted(self._keys(pairs), touching_keys)[0]  # in contact: only crossing counts
            deep = ~seen & (self._segment_gaps(x, pairs) < -ONSET_DEPTH * R) & (g0 >= -ONSET_DEPTH * R)
            bad = deep | self._passed_through(x0, x, pairs)
            if not bad.any():
                return alpha
            # a shorter move: the pairs in trouble on this one are those to watch
            pairs, R, g0, seen = pairs[bad], R[bad], g0[bad], seen[bad]
            alpha *= 0.5
        return alpha

    def _passed_through(self, x0: np.ndarray, x1: np.ndarray, pairs: np.ndarray) -> np.ndarray:
        """Pairs whose struts cross through each other on the straight move from positions ``x0``
        to ``x1``: one chord's line changes sides of the other's, the sign of
        ``(q0 - p0) . (a x b)``, and at the moment it does (interpolated linearly between the two
        ends) the chords are closer than their radii. Crossing chords only: nearly parallel ones,
        within ``LINE_ANGLE``, are left to the depth test."""
        e = self.elements[pairs]
        ends0, ends1 = x0[e], x1[e]  # (p, 2, 2, 3): pair, element, node

        def side(ends):
            p0, q0 = ends[:, 0, 0], ends[:, 1, 0]
            a, b = ends[:, 0, 1] - p0, ends[:, 1, 1] - q0
            normal = np.cross(a, b)
            crossing = np.linalg.norm(normal, axis=1) > np.sin(np.radians(LINE_ANGLE)) * np.linalg.norm(
                a, axis=1
            ) * np.linalg.norm(b, axis=1)
            return np.einsum("ij,ij->i", q0 - p0, normal), crossing

        T0, crossing0 = side(ends0)
        T1, crossing1 = side(ends1)
        flips = crossing0 & crossing1 & (T0 * T1 < 0)
        out = np.zeros(len(pairs), dtype=bool)
        if flips.any():
            when = (T0[flips] / (T0[flips] - T1[flips]))[:, None, None, None]
            at = ends0[flips] + when * (ends1[flips] - ends0[flips])
            p0, q0 = at[:, 0, 0], at[:, 1, 0]
            a, b = at[:, 0, 1] - p0, at[:, 1, 1] - q0
            s_, t_ = closest_points(p0, a, q0, b)
            dist = np.linalg.norm(p0 + s_[:, None] * a - q0 - t_[:, None] * b, axis=1)
            out[flips] = dist < self._radii(pairs[flips])
        return out

    @_timed
    def join(self, U: np.ndarray) -> bool:
        """After a limited Newton update: the points that penetrate at ``U`` join the set now, so
        the next iteration pushes them apart (the candidates renewed first if nodes moved beyond
        half the margin). True if the set changed (the smooth law: if a new search changed the forces)."""
        if self.band is not None:
            return self._renewed(U)
        if self._moved_too_far(U):
            self._search(U)
        _, on, gap, _, _ = self._points(U)
        join = ~self.active & on & (gap < 0)
        self.active |= join
        return bool(join.any())

    #: a converged state, beside the displacements: the candidates, their active points, those in
    #: the tangent's pattern and blend, where the search was built, and friction's anchors (a failed
    #: step goes back to them)
    STEP_START = ("pairs", "active", "in_pattern", "blend", "_built_at", "S0", "T0", "Q0")

    def revert(self) -> None:
        """The candidates, blend and active set of the last converged state (a step starts from
        them, whatever a failed step's search changed)."""
        for name, value in self._step_start.items():
            setattr(self, name, value.copy())
        self._left = np.zeros_like(self.active)

    def _keep_step_start(self) -> None:
        self._step_start = {name: getattr(self, name).copy() for name in self.STEP_START}
        self._left = np.zeros_like(self.active)

    @_timed
    def commit(self, U: np.ndarray, Rn: np.ndarray, lam: float) -> None:
        """A converged step: its active set kept, its friction forces and contact points the next
        step's start, the candidates renewed if need be, and the blend of the next step taken here."""
        if self.mu > 0:
            q, pair, slot, slipping = self._friction_now(U)
            self.Q0 = np.zeros((len(self.pairs), self.slots, 3))
            self.Q0[pair, slot] = q
            self.slipping_points, self.sticking_points = int(slipping.sum()), int((~slipping).sum())
        self._U_start = np.array(U, dtype=float, copy=True)
        if self._moved_too_far(U):
            self._search(U)  # anchors the contact points at U too
        else:
            self._anchor()
        self.blend = self._blend(self.X + U)
        self._keep_step_start()

    # -- a checkpoint ----------------------------------------------------------------------------
    #: friction's points that slipped and stuck at the last converged step (what it reports)
    FRICTION_COUNTS = ("slipping_points", "sticking_points")

    def arrays(self) -> dict:
        """The last converged state (:attr:`STEP_START`, where its step began, friction's counts),
        for a checkpoint: :meth:`load` of it goes on as this object would, bit for bit."""
        state = {**self._step_start, "_U_start": self._U_start}
        state.update({name: getattr(self, name, 0) for name in self.FRICTION_COUNTS})
        return {name.lstrip("_"): np.array(value, copy=True) for name, value in state.items()}

    def load(self, arrays: dict) -> None:
        """Go on from a state of :meth:`arrays`."""
        arrays = dict(arrays)
        arrays.setdefault("in_pattern", np.asarray(arrays["active"]).any(axis=1))  # a checkpoint from before it
        for name in (*self.STEP_START, "_U_start"):
            setattr(self, name, np.array(arrays[name.lstrip("_")], copy=True))
        for name in self.FRICTION_COUNTS:
            setattr(self, name, int(arrays[name]))
        self._keep_step_start()

    # -- what it did -----------------------------------------------------------------------------
    def state(self, U: np.ndarray) -> dict:
        """At ``U``: the pairs in contact, the deepest penetration (um), the penalty energy (uN um),
        and the closest approach of any two candidates' axes over the sum of their radii (1:
        touching; the segments' distance, whatever the active set)."""
        W, _, gap, _, _ = self._points(U)
        touching = self._touching(U)
        pen = np.where(touching, np.minimum(gap, 0.0), 0.0)
        R = self._radii(self.pairs)
        axes = gap[:, 0] + R  # slot 0's gap: the segments' distance less the radii
        return {
            "contact_pairs": int(touching.any(axis=1).sum()),
            "max_strut_penetration_um": float(max(0.0, -pen.min(initial=0.0))),
            "contact_energy_uN_um": float(0.5 * self.k * np.sum(W * np.where(touching, gap, 0.0) ** 2)),
            "closest_axes_over_radii": float(np.min(axes / R, initial=np.inf)),
            **self._friction_state(),
        }

    def touching_reference_midpoints(self) -> np.ndarray:
        """``(p, 2, 3)`` the reference midpoints of the two elements of each pair in contact."""
        pairs = self.pairs[self.active.any(axis=1)]
        return self.X[self.elements[pairs]].mean(axis=2)

    def _friction_state(self) -> dict:
        """At the last converged step: the points that slip and stick, and the friction forces' sum."""
        if self.mu == 0:
            return {}
        return {
            "slipping_points": getattr(self, "slipping_points", 0),
            "sticking_points": getattr(self, "sticking_points", 0),
            "strut_friction_force_uN": float(np.linalg.norm(self.Q0, axis=-1).sum()),
        }
