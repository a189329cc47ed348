"""Periodic Voronoi foams (Zhu, Hobdell & Windle 2000): the cells of seeds in a periodic box.

The foam's struts are the edges of the Voronoi cells of the seeds (:mod:`~pcslab.geometry.seeds`)
in the periodic box. They come from qhull (``scipy.spatial.Delaunay``) on the seeds and the images
of them within a shell round the box, by duality: a Voronoi vertex is the circumcentre of a
Delaunay tetrahedron and a Voronoi edge joins the circumcentres of two tetrahedra sharing a
triangle. The shell is thick enough when no vertex of a seed's cell lies nearer another seed
than its own (checked on every vertex against the periodic KD-tree of the seeds; else widened).
The same machinery builds the power diagram of weighted seeds (:func:`periodic_foam` with
``weights``; :mod:`~pcslab.geometry.power`, the Laguerre foams of :mod:`~pcslab.geometry.laguerre`),
with power centres for circumcentres and power for distance.

Degenerate vertices: seeds nearly on one sphere give Voronoi edges of any length down to zero.
Edges shorter than ``merge_fraction`` of the mean edge length are collapsed (their vertices merged
at their mean), and vertices that near a face of the box are moved onto it; the lattice's facts
report how many vertices were merged. Every other vertex joins four struts (Plateau's laws).

The lattice is the box ``[0, L]`` cut from the periodic foam, as a tiling of unit cells is: a strut
crossing a face of the box is cut there, into a piece on each side, ending at the same point of
opposite faces; a strut lying in a face is on both. Its period is the box, so the periodic
machinery (homogenisation, :func:`~pcslab.geometry.lattice.repeat`, ``one_period``) reads it as it
reads a tiling. With ``A = 1`` (BCC seeds) it is the tiling of Kelvin cells.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import Delaunay, cKDTree

from pcslab.errors import InputError
from pcslab.geometry.lattice import (
    MERGE_TOLERANCE,
    Lattice,
    LatticeGenerator,
    as_cell_counts,
    merge_vertices,
    register_lattice,
    unique_struts,
)
from pcslab.geometry.power import PIECES, face_pieces, power_centres, regular_triangulation
from pcslab.geometry.seeds import check_regularity, regular_seeds
from pcslab.geometry.unitcells import kelvin_cell

#: edges shorter than this fraction of the mean edge length are collapsed (0.5-0.8 % of the
#: edges of RSA foams at A = 0-0.8, measured on 6^3-cell foams)
MERGE_FRACTION = 0.01
#: the shell of seed images round the box starts this many mean seed spacings thick, and grows
#: by this factor until every cell checks
SHELL_SPACINGS, SHELL_GROWTH = 2.0, 1.5
#: edges shorter than this many vertex tolerances are collapsed whatever the merge fraction
ROUND_OFF_LENGTHS = 10.0
#: rounds of collapsing short edges and moving vertices onto the box's faces
MAX_MERGE_ROUNDS = 20
#: an int seed draws the foam from its own stream ``[seed, FOAM_STREAM]``, so that the same seed's
#: other uses (a cell study's placements) are independent of the foam
FOAM_STREAM = 15


@dataclass(frozen=True, eq=False)
class PeriodicFoam:
    """The Voronoi (or, with ``weights``, power) foam of ``seeds`` ``(C, 3)`` um in the periodic box
    ``[0, size_um)``, as a graph on the 3-torus: ``vertices`` ``(V, 3)`` um (in the box), ``edges``
    ``(E, 2)`` and their ``shifts`` ``(E, 3)`` (an edge runs from ``vertices[i]`` to ``vertices[j] +
    shift * size_um``), each periodic edge once; ``faces`` the number of periodic faces,
    ``faces_per_cell`` ``(C,)`` (0 for a seed whose power cell is empty), ``cell_volumes_um3``
    ``(C,)`` of the exact tessellation (before merging), ``weights_um2`` ``(C,)`` the seeds' weights
    (None: a Voronoi foam), ``merged_vertices`` how many vertices the collapse of short edges removed."""

    seeds: np.ndarray
    size_um: np.ndarray
    vertices: np.ndarray
    edges: np.ndarray
    shifts: np.ndarray
    faces: int
    faces_per_cell: np.ndarray
    cell_volumes_um3: np.ndarray
    weights_um2: np.ndarray | None = None
    merged_vertices: int = 0
    merge_length_um: float = 0.0

    @property
    def n_cells(self) -> int:
        """Seeds with a cell (every seed of a Voronoi foam; a power cell can be empty)."""
        return int(np.count_nonzero(self.faces_per_cell))

    @property
    def edge_vectors_um(self) -> np.ndarray:
        return self.vertices[self.edges[:, 1]] + self.shifts * self.size_um - self.vertices[self.edges[:, 0]]

    @property
    def edge_lengths_um(self) -> np.ndarray:
        return np.linalg.norm(self.edge_vectors_um, axis=1)

    @property
    def degrees(self) -> np.ndarray:
        """Struts at each vertex, ``(V,)``."""
        return np.bincount(self.edges.ravel(), minlength=len(self.vertices))

    @property
    def euler_characteristic(self) -> int:
        """``V - E + F - C``: zero for a tessellation of the 3-torus."""
        return len(self.vertices) - len(self.edges) + self.faces - self.n_cells


def _with_images(seeds: np.ndarray, size: np.ndarray, margin: float):
    """The seeds, then their images (26 neighbouring boxes) within ``margin`` of the box: points,
    the seed each is, and its image shift (boxes)."""
    shifts = np.array(sorted(itertools.product((-1, 0, 1), repeat=3), key=lambda s: np.abs(s).sum()))
    images = seeds[None, :, :] + shifts[:, None, :] * size  # (27, C, 3), the seeds themselves first
    inside = np.all((images > -margin) & (images < size + margin), axis=2)
    box, seed = np.nonzero(inside)
    return images[box, seed], seed, shifts[box]


def _components(n: int, pairs: np.ndarray) -> np.ndarray:
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def _wrap(points: np.ndarray, size: np.ndarray) -> np.ndarray:
    w = np.mod(points, size)
    return np.where(w >= size, w - size, w)


def _canonical_edges(i, j, shift):
    """Each periodic edge once: ``(i, j, s)`` and ``(j, i, -s)`` are one; zero-length loops dropped."""
    flip = i > j
    same = i == j
    if same.any():  # a vertex joined to its own image: orient the shift lexicographically positive
        s = shift[same]
        first = np.argmax(s != 0, axis=1)
        flip[np.flatnonzero(same)] = s[np.arange(len(s)), first] < 0
    a, b = np.where(flip, j, i), np.where(flip, i, j)
    s = np.where(flip[:, None], -shift, shift)
    keep = (a != b) | np.any(s != 0, axis=1)
    rows = np.unique(np.column_stack([a, b, s])[keep], axis=0)
    return rows[:, :2], rows[:, 2:]


@dataclass(frozen=True, eq=False)
class PeriodicDual:
    """The triangulation dual to the power diagram of seeds in a periodic box (their Delaunay
    triangulation for equal weights): the seeds and their images within ``margin_um`` of the box,
    ``points`` ``(P, 3)`` um (the seeds first), each the image of ``seed`` ``(P,)`` shifted by ``shift``
    ``(P, 3)`` boxes, with weight ``weights`` ``(P,)`` um^2; the ``tetrahedra`` ``(T, 4)`` with a seed's
    own point among their vertices and their power ``centres`` ``(T, 3)`` um (the diagram's
    vertices); the diagram's edges as pairs of tetrahedra ``tet_pairs``."""

    n_seeds: int
    points: np.ndarray
    seed: np.ndarray
    shift: np.ndarray
    weights: np.ndarray
    tetrahedra: np.ndarray
    centres: np.ndarray
    tet_pairs: np.ndarray
    margin_um: float

    def faces(self) -> tuple[np.ndarray, np.ndarray]:
        """The diagram's faces as seed pairs ``(F, 2)`` with image shifts ``(F, 3)`` (boxes), each
        periodic face once: the triangulation's edges with a seed's own end."""
        n = self.n_seeds
        a, b = np.array(list(itertools.combinations(range(4), 2))).T
        pa, pb = self.tetrahedra[:, a].ravel(), self.tetrahedra[:, b].ravel()
        mine = (pa < n) | (pb < n)
        pa, pb = pa[mine], pb[mine]
        return _canonical_edges(self.seed[pa], self.seed[pb], self.shift[pb] - self.shift[pa])

    def cell_measures(self, jacobian: bool = True) -> tuple[np.ndarray, csr_matrix | None]:
        """The volume of each seed's cell ``(C,)`` um^3 (0 for an empty cell), and (if ``jacobian``)
        the derivatives of the volumes with respect to the weights ``dV_i / dw_j`` ``(C, C)`` um (a
        graph Laplacian: the face area over twice the seed distance, summed over the faces of ``i``
        and ``j``), from the pieces of the faces in the tetrahedra at each seed's own point
        (:func:`~pcslab.geometry.power.face_pieces`)."""
        n = self.n_seeds
        tets = self.tetrahedra
        area, t, d = face_pieces(self.points[tets], self.weights[tets], self.centres)
        a, b = tets[:, PIECES[:, 0]].ravel(), tets[:, PIECES[:, 1]].ravel()
        area, t, d = area.ravel(), t.ravel(), d.ravel()
        # each piece is in the cells of a and of b; kept for the seeds' own points
        own_a, own_b = a < n, b < n
        volumes = np.bincount(a[own_a], (area * t * d)[own_a] / 3.0, minlength=n) + np.bincount(
            b[own_b], (area * (1.0 - t) * d)[own_b] / 3.0, minlength=n
        )
        if not jacobian:
            return volumes, None
        rows = np.concatenate([a[own_a], b[own_b]])
        cols = np.concatenate([self.seed[b[own_a]], self.seed[a[own_b]]])
        c = np.concatenate([area[own_a], area[own_b]]) / (2.0 * np.concatenate([d[own_a], d[own_b]]))
        other = rows != cols  # a face with the seed's own image moves with neither weight
        rows, cols, c = rows[other], cols[other], c[other]
        entries = (np.concatenate([c, -c]), (np.concatenate([rows, rows]), np.concatenate([rows, cols])))
        return volumes, coo_matrix(entries, shape=(n, n)).tocsr()


def periodic_dual(
    seeds: np.ndarray,
    size: np.ndarray,
    tolerance: float,
    weights: np.ndarray | None = None,
    margin_um: float | None = None,
) -> PeriodicDual:
    """The triangulation dual to the power diagram of ``seeds`` (wrapped into the box) with ``weights``
    (None: the Voronoi diagram, from ``scipy.spatial.Delaunay``; else the regular triangulation,
    :func:`~pcslab.geometry.power.regular_triangulation`), from a shell of images ``margin_um``
    thick (default ``SHELL_SPACINGS`` mean seed spacings), widened until every cell checks.

    The check: no seed (or image) has less power at a vertex than the vertex's own four. With the
    seeds lifted to 4-D as ``(x_i, sqrt(w_max - w_i))``, a point's power with respect to seed ``i``
    is its squared 4-D distance from the lifted seed less ``w_max``, so the periodic KD-tree of the
    lifted seeds finds the least power (for equal weights, the nearest seed).
    """
    n = len(seeds)
    spacing = (float(np.prod(size)) / n) ** (1.0 / 3.0)
    w = np.zeros(n) if weights is None else np.asarray(weights, float)
    lift = np.sqrt(w.max() - w)
    tree = cKDTree(np.column_stack([seeds, lift]), boxsize=np.append(size, 3.0 * lift.max() + spacing))
    kind = "Voronoi" if weights is None else "Laguerre"
    margin = SHELL_SPACINGS * spacing if margin_um is None else float(margin_um)
    while True:
        points, seed, shift = _with_images(seeds, size, margin)
        if weights is None:
            tri = Delaunay(points)
            simplices, neighbors = tri.simplices, tri.neighbors
        else:
            simplices, neighbors = regular_triangulation(points, w[seed])
        own = simplices < n
        used = np.flatnonzero(own.any(axis=1))
        tets = simplices[used]
        cc = power_centres(points[tets], None if weights is None else w[seed[tets]])
        a = tets[:, 0]
        radius = np.sqrt(((cc - points[a]) ** 2).sum(axis=1) + lift[seed[a]] ** 2)
        finite = np.all(np.isfinite(cc), axis=1)
        nearest = np.full(len(used), -np.inf)
        nearest[finite], _ = tree.query(np.column_stack([_wrap(cc[finite], size), np.zeros(int(finite.sum()))]))
        # the diagram's edges: tetrahedra t, u across the triangle opposite vertex k of t, if a seed's own
        t, k = np.divmod(np.arange(4 * len(used)), 4)
        u = neighbors[used[t], k]
        face_own = own[used[t]].sum(axis=1) - own[used[t], k] > 0
        # a vertex of a seed's cell is right if no seed has less power there than the tetrahedron's
        # own four, and no seed's cell reaches the shell's hull
        if finite.all() and np.all(nearest >= radius - tolerance) and not np.any(face_own & (u < 0)):
            break
        if margin >= size.max():
            raise InputError(
                f"the periodic {kind} tessellation of {n} seeds failed its check even with every "
                "neighbouring box's images (degenerate seeds?)"
            )
        margin = min(SHELL_GROWTH * margin, float(size.max()))
    where = np.full(len(simplices), -1)
    where[used] = np.arange(len(used))
    pick = face_own & (where[np.maximum(u, 0)] > t)
    tet_pairs = np.column_stack([t[pick], where[u[pick]]])
    return PeriodicDual(
        n_seeds=n,
        points=points,
        seed=seed,
        shift=shift,
        weights=w[seed],
        tetrahedra=tets,
        centres=cc,
        tet_pairs=tet_pairs,
        margin_um=margin,
    )


def _collapse_short_edges(vertices, edges, shifts, size, length):
    """Merge the vertices joined by edges shorter than ``length`` (each group at its mean)."""
    for _ in range(MAX_MERGE_ROUNDS):
        vec = vertices[edges[:, 1]] + shifts * size - vertices[edges[:, 0]]
        short = np.linalg.norm(vec, axis=1) < length
        if not short.any():
            return vertices, edges, shifts
        label = _components(len(vertices), edges[short])
        first = np.full(label.max() + 1, len(vertices))
        np.minimum.at(first, label, np.arange(len(vertices)))
        rel = vertices - vertices[first[label]]
        rel -= size * np.round(rel / size)  # minimum image: a group spans far less than the box
        count = np.bincount(label)
        mean = np.stack([np.bincount(label, rel[:, d]) for d in range(3)], axis=1) / count[:, None]
        merged = _wrap(vertices[first] + mean, size)
        k = np.round((vertices - merged[label]) / size).astype(np.int64)
        edges, shifts = _canonical_edges(
            label[edges[:, 0]], label[edges[:, 1]], shifts + k[edges[:, 1]] - k[edges[:, 0]]
        )
        vertices = merged
    raise InputError(f"short Voronoi edges still remained after {MAX_MERGE_ROUNDS} rounds of merging")


def _onto_faces(vertices, size, distance):
    """Vertices within ``distance`` of a face of the box moved onto it (0 or the box's edge)."""
    v = vertices.copy()
    v[v < distance] = 0.0
    near_top = size - v < distance
    v[near_top] = np.broadcast_to(size, v.shape)[near_top]
    return v


def periodic_foam(
    seeds,
    size_um,
    weights=None,
    merge_fraction: float = 0.0,
    tolerance_um: float | None = None,
    dual: PeriodicDual | None = None,
) -> PeriodicFoam:
    """The power foam of ``seeds`` ``(C, 3)`` um with ``weights`` ``(C,)`` um^2 (None: the Voronoi foam)
    in the periodic box ``[0, size_um)``, a periodic graph.

    Vertices closer than ``tolerance_um`` (default 1e-9 of the box) are one; edges shorter than
    ``merge_fraction`` of the mean edge length (and at least ``ROUND_OFF_LENGTHS`` tolerances) are
    collapsed, and vertices that near the box's faces moved onto them, until neither is left.
    ``dual``: the tessellation of these seeds and weights if made already (:func:`periodic_dual`).
    """
    seeds = np.asarray(seeds, float)
    size = np.broadcast_to(np.asarray(size_um, float), (3,)).copy()
    tol = 1e-9 * float(size.max()) if tolerance_um is None else float(tolerance_um)
    kind = "Voronoi" if weights is None else "Laguerre"
    if seeds.ndim != 2 or seeds.shape[1] != 3 or len(seeds) < 2:
        raise InputError(f"a periodic {kind} foam needs at least 2 seeds as (n, 3), got shape {seeds.shape}")
    if weights is not None:
        weights = np.asarray(weights, float)
        if weights.shape != (len(seeds),) or not np.all(np.isfinite(weights)):
            raise InputError(
                f"a periodic Laguerre foam needs one finite weight per seed ({len(seeds)}), got shape {weights.shape}"
            )
    if not 0.0 <= merge_fraction < 0.5:
        raise InputError(f"merge_fraction must lie in [0, 0.5) of the mean strut length, got {merge_fraction}")
    if dual is None:
        dual = periodic_dual(_wrap(seeds, size), size, tol, weights)
    cc, tet_pairs = dual.centres, dual.tet_pairs
    wrapped = _wrap(cc, size)
    label = _components(len(cc), cKDTree(wrapped, boxsize=size).query_pairs(tol, output_type="ndarray"))
    first = np.full(label.max() + 1, len(cc))
    np.minimum.at(first, label, np.arange(len(cc)))
    vertices = wrapped[first]
    k = np.round((cc - vertices[label]) / size).astype(np.int64)
    edges, shifts = _canonical_edges(
        label[tet_pairs[:, 0]], label[tet_pairs[:, 1]], k[tet_pairs[:, 1]] - k[tet_pairs[:, 0]]
    )
    n_exact = len(vertices)
    mean = float(np.linalg.norm(vertices[edges[:, 1]] + shifts * size - vertices[edges[:, 0]], axis=1).mean())
    # at least ROUND_OFF_LENGTHS tolerances: nothing shorter is left for the lattice to merge
    length = max(merge_fraction * mean, ROUND_OFF_LENGTHS * tol)
    for _ in range(MAX_MERGE_ROUNDS):
        vertices, edges, shifts = _collapse_short_edges(vertices, edges, shifts, size, length)
        moved = _onto_faces(vertices, size, length)
        changed, vertices = not np.array_equal(moved, vertices), moved
        vec = vertices[edges[:, 1]] + shifts * size - vertices[edges[:, 0]]
        if not changed or np.linalg.norm(vec, axis=1).min() >= length:
            break
    cells, _ = dual.faces()
    faces_per_cell = np.bincount(cells.ravel(), minlength=len(seeds))
    volumes, _ = dual.cell_measures(jacobian=False)
    return PeriodicFoam(
        seeds=seeds,
        size_um=size,
        vertices=vertices,
        edges=edges,
        shifts=shifts,
        faces=len(cells),
        faces_per_cell=faces_per_cell,
        cell_volumes_um3=volumes,
        weights_um2=weights,
        merged_vertices=n_exact - len(vertices),
        merge_length_um=length,
    )


def periodic_voronoi(seeds, size_um, merge_fraction: float = 0.0, tolerance_um: float | None = None) -> PeriodicFoam:
    """The Voronoi foam of ``seeds`` ``(C, 3)`` um in the periodic box ``[0, size_um)``: :func:`periodic_foam`
    with equal weights."""
    return periodic_foam(seeds, size_um, None, merge_fraction, tolerance_um)


def cut_box(foam: PeriodicFoam) -> np.ndarray:
    """The struts of ``foam`` cut into its box ``[0, L]``: pieces ``(m, 2, 3)`` um.

    A strut crossing a face is cut at it, both pieces brought into the box (they end at one point
    of opposite faces); where it crosses two faces nearer than the foam's merge length to one
    another (near an edge of the box) the two cuts are one point, on the box's edge. A strut lying
    in a face is on the opposite face too.
    """
    size = foam.size_um
    P = foam.vertices[foam.edges[:, 0]]
    Q = foam.vertices[foam.edges[:, 1]] + foam.shifts * size
    d = Q - P
    length = np.linalg.norm(d, axis=1)
    lo, hi = np.minimum(P, Q), np.maximum(P, Q)
    if np.any(hi - lo >= size):
        raise InputError(
            f"a strut of {length.max():.4g} um spans the whole box {size.tolist()} um; give more cells per axis"
        )
    plane = np.floor(hi / size) * size
    crosses = (lo < plane) & (plane < hi)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(crosses, (plane - P) / d, np.nan)
    order = np.argsort(t, axis=1)  # the crossings in order along the strut, none (NaN) last
    ts = np.take_along_axis(t, order, axis=1)
    nodes = np.empty((len(P), 5, 3))
    nodes[:, 0], nodes[:, 4] = P, Q
    valid = np.ones((len(P), 5), dtype=bool)
    on = np.zeros((len(P), 3), dtype=bool)  # the planes the current cut lies on
    for slot in range(3):
        a = order[:, slot]
        has = np.isfinite(ts[:, slot])
        cut = P + np.nan_to_num(ts[:, slot])[:, None] * d
        on = np.where(has[:, None], on | (np.arange(3) == a[:, None]), on)
        cut = np.where(on, plane, cut)
        nodes[:, slot + 1] = cut
        valid[:, slot + 1] = has
        if slot < 2:  # the next cut nearer than the merge length: one point, on both planes
            join = (
                has & np.isfinite(ts[:, slot + 1]) & ((ts[:, slot + 1] - ts[:, slot]) * length < foam.merge_length_um)
            )
            valid[join, slot + 1] = False
            on = np.where(join[:, None], on, False)
    strut, slot = np.nonzero(valid)
    points = nodes[strut, slot]
    same = strut[1:] == strut[:-1]
    pieces = np.stack([points[:-1][same], points[1:][same]], axis=1)
    # each piece into the box by its midpoint; one lying in a face also onto the opposite face
    k = np.floor(0.5 * (pieces[:, 0] + pieces[:, 1]) / size)
    pieces = pieces - (k * size)[:, None, :]
    in_face = (pieces[:, 0] == 0.0) & (pieces[:, 1] == 0.0)
    copies = [
        pieces[np.all(in_face | ~np.array(mask, bool), axis=1)] + np.array(mask) * size
        for mask in itertools.product((0, 1), repeat=3)
    ]
    return np.concatenate(copies)


def voronoi_lattice(
    pore_size_um: float = 150.0, cells=3, regularity: float = 1.0, seed=0, merge_fraction: float = MERGE_FRACTION
) -> Lattice:
    """A periodic Voronoi foam of ``cells`` (one int or three) Kelvin-sized cells per axis.

    The box holds ``cells`` cubes of the Kelvin cell's pitch for ``pore_size_um`` and two seeds per
    cube (``2 nx ny nz``), placed with regularity ``A`` (:func:`~pcslab.geometry.seeds.regular_seeds`;
    ``seed``: an int or a numpy Generator). ``A = 1`` gives the tiling of Kelvin cells
    (:func:`~pcslab.geometry.lattice.kelvin_lattice`): the same vertices and struts. Edges shorter
    than ``merge_fraction`` of the mean are collapsed (module docstring); ``facts`` report it.
    """
    counts = as_cell_counts(cells)
    a = check_regularity(regularity)
    if a <= 0.0:  # Poisson seeds are the limit A -> 0, which any small A > 0 approaches
        raise InputError(f"regularity must lie in (0, 1] (near 0: Poisson seeds; 1: BCC, the Kelvin lattice), got {a}")
    if a < 1.0 and min(counts) < 2:
        raise InputError(
            f"an irregular foam (regularity {a} < 1) needs at least 2 cells per axis, got {list(counts)}: "
            "its period is its box, and a box of one cell is a foam of two"
        )
    pitch = np.asarray(kelvin_cell(pore_size_um).pitch, float)
    seeds = regular_seeds(counts, pitch, a, foam_rng(seed, FOAM_STREAM))
    size = np.asarray(counts) * pitch
    foam = periodic_voronoi(seeds, size, merge_fraction, tolerance_um=MERGE_TOLERANCE * float(pitch[0]))
    facts = {"regularity": a, "seeds": len(seeds), "cells": list(counts), "merge_fraction": merge_fraction}
    return foam_lattice(foam, "voronoi", pore_size_um, facts, seed)


def foam_rng(seed, stream: int) -> np.random.Generator:
    """The generator a foam draws from: ``seed`` itself if a numpy Generator, else the stream
    ``[seed, stream]`` of a non-negative int ``seed`` (each kind of foam its own ``stream``, so that
    the same seed's other uses, a cell study's placements, are independent of the foam)."""
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0:
        return np.random.default_rng([int(seed), stream])
    raise InputError(f"seed must be a non-negative integer or a numpy Generator, got {seed!r}")


def foam_lattice(foam: PeriodicFoam, cell: str, pore_size_um: float, facts: dict, seed=None) -> Lattice:
    """The lattice of ``foam``: its box cut (:func:`cut_box`), points closer than ``MERGE_TOLERANCE``
    of ``pore_size_um`` merged, the box its period; ``facts`` with the foam's own (merged
    vertices, faces per cell, strut lengths) and an int ``seed``."""
    tol = MERGE_TOLERANCE * float(pore_size_um)
    vertices, index = merge_vertices(cut_box(foam).reshape(-1, 3), tol)
    struts = unique_struts(index.reshape(-1, 2))
    lengths = foam.edge_lengths_um
    facts = {
        **facts,
        "merge_length_um": foam.merge_length_um,
        "merged_vertices": foam.merged_vertices,
        "faces_per_cell_mean": float(foam.faces_per_cell[foam.faces_per_cell > 0].mean()),
        "foam_vertices": len(foam.vertices),
        "foam_struts": len(foam.edges),
        "mean_foam_strut_um": float(lengths.mean()),
        "shortest_foam_strut_um": float(lengths.min()),
    }
    if isinstance(seed, (int, np.integer)):
        facts["seed"] = int(seed)
    size = foam.size_um
    return Lattice(
        vertices=vertices,
        struts=struts,
        box_um=np.array([np.zeros(3), size]),
        period_um=np.diag(size),
        cell=cell,
        pore_size_um=float(pore_size_um),
        facts=facts,
    )


#: a foam's vertices and struts against the Kelvin tiling of as many cells: the face points of the
#: struts cut at the box's faces and Poisson seeds' 6.77 vertices per cell (against 6) make at most
#: 1.61 and 1.18 of them (measured, A = 0 and 0.5, 2-8 cells per axis); the estimate errs high
COUNT_FACTORS = (1.7, 1.25)


def foam_counts(cells) -> tuple[int, int]:
    """``(vertices, struts)`` of a foam of ``cells`` Kelvin-sized cells per axis, estimates that err high."""
    from pcslab.sizing import lattice_counts

    v, s = lattice_counts("kelvin", cells)
    return math.ceil(COUNT_FACTORS[0] * v), math.ceil(COUNT_FACTORS[1] * s)


def check_foam_config(cfg, cell: str, size_key: str) -> None:
    """What a foam's config may not hold: a Kelvin aspect ratio, a strut length (``size_key`` sizes
    the foam's cells)."""
    if cfg.aspect_ratio != 1.0:
        raise ValueError(
            f"cell {cell!r} is built from cubic boxes of Kelvin-sized cells; aspect_ratio "
            f"{cfg.aspect_ratio} is for the kelvin cell (give 1)"
        )
    if cfg.strut_length_um is not None:
        raise ValueError(
            f"strut_length_um ({cfg.strut_length_um}) sizes the kelvin cell only; give {size_key} for cell {cell!r}"
        )


def _check_config(cfg) -> None:
    check_foam_config(cfg, "voronoi", "pore_size_um")


def _from_config(cfg) -> Lattice:
    fraction = MERGE_FRACTION if cfg.merge_fraction is None else cfg.merge_fraction
    return voronoi_lattice(cfg.pore_size_um, cfg.cells, cfg.regularity, seed=cfg.seed, merge_fraction=fraction)


register_lattice(
    "voronoi",
    LatticeGenerator(
        build=_from_config,
        pitch=lambda pore_size_um, aspect_ratio=1.0: kelvin_cell(pore_size_um).pitch,
        counts=foam_counts,
        keys=("regularity", "merge_fraction"),
        required=("regularity",),
        check=_check_config,
    ),
)
