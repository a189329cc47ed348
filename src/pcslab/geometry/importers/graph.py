"""A strut graph read from a file, made a valid lattice: what every importer does last.

:func:`clean_graph` merges coincident vertices, drops struts that then join a vertex to itself,
merges duplicate struts (their diameters averaged), drops vertices no strut uses and keeps the
largest connected part, counting each in the lattice's ``facts["dropped"]``. :func:`collapse_chains`
turns runs of degree-2 points (polyline interiors, a mesh's strut-interior nodes) into one
straight strut between the vertices at their ends.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from pcslab.errors import InputError
from pcslab.geometry.lattice import MERGE_TOLERANCE, Lattice, largest_part

#: cell name of every imported lattice
IMPORTED = "imported"
#: nominal pore size of an imported lattice: the Kelvin cell's of the same mean strut length
#: (Ps = 2 sqrt(2) l, thesis Appendix A.2.1), the length Eq. 1.3 and the comparisons read
KELVIN_PORE_PER_STRUT = 2.0 * math.sqrt(2.0)


def _components(n: int, pairs: np.ndarray) -> np.ndarray:
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def _first_order_labels(label: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Labels renumbered in the order of their first occurrence, and the first index of each."""
    _, first, inverse = np.unique(label, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return rank[inverse], first[order]


def _weighted_mean(label: np.ndarray, values: np.ndarray, weights: np.ndarray, n: int, at: np.ndarray) -> np.ndarray:
    """The ``weights``-weighted mean of ``values`` per ``label`` (of ``n``), at the labels ``at``."""
    return np.bincount(label, values * weights, n)[at] / np.bincount(label, weights, n)[at]


def collapse_chains(
    vertices: np.ndarray, struts: np.ndarray, collapsible: np.ndarray, diameters: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, dict]:
    """Each run of ``collapsible`` degree-2 vertices made one strut between the vertices at its ends.

    Returns the kept vertices, the struts (the others first, in order, then one per run), their
    diameters (a run's: the length-weighted mean of its pieces) and counts: ``points_collapsed``,
    ``closed_loops_dropped`` (runs that close on themselves, touching no kept vertex).
    """
    n = len(vertices)
    degree = np.bincount(struts.ravel(), minlength=n)
    c = np.asarray(collapsible, bool) & (degree == 2)
    if not c.any():
        return vertices, struts, diameters, {"points_collapsed": 0, "closed_loops_dropped": 0}
    ca, cb = c[struts[:, 0]], c[struts[:, 1]]
    inner, end, plain = ca & cb, ca ^ cb, ~ca & ~cb
    label = _components(n, struts[inner])  # one label per run (and one per kept vertex, unused)
    length = np.linalg.norm(vertices[struts[:, 1]] - vertices[struts[:, 0]], axis=1)
    run_of = label[np.where(ca, struts[:, 0], struts[:, 1])]  # the run an inner or end piece is in
    kept_end = np.where(ca, struts[:, 1], struts[:, 0])[end]
    order = np.argsort(run_of[end], kind="stable")
    pairs = kept_end[order].reshape(-1, 2)  # every run has two end pieces (its points have degree 2)
    runs = run_of[end][order][::2]
    piece = inner | end
    m = int(label.max()) + 1
    d_run = None
    if diameters is not None:
        d_run = _weighted_mean(run_of[piece], diameters[piece], length[piece], m, runs)
    rings = len(np.setdiff1d(np.unique(label[c]), runs))
    new_struts = np.concatenate([struts[plain], pairs])
    new_d = None if diameters is None else np.concatenate([diameters[plain], d_run])
    keep = ~c
    index = np.full(n, -1)
    index[keep] = np.arange(int(keep.sum()))
    return (
        vertices[keep],
        index[new_struts],
        new_d,
        {"points_collapsed": int(c.sum()), "closed_loops_dropped": int(rings)},
    )


def clean_graph(
    vertices,
    struts,
    diameters=None,
    *,
    facts: dict | None = None,
    box_um=None,
    dropped: dict | None = None,
    what: str = "the strut graph",
) -> Lattice:
    """The lattice of ``vertices`` ``(n, 3)`` um and ``struts`` ``(m, 2)`` (and ``diameters``
    ``(m,)`` um), made valid; ``facts["dropped"]`` counts what was merged or dropped.

    Vertices closer than ``MERGE_TOLERANCE`` of the graph's largest extent are one (first
    occurrence kept); struts then joining a vertex to itself are dropped; duplicate struts are
    merged, their diameters averaged; vertices no strut uses are dropped; of the parts not
    connected to one another the largest (by struts) is kept. The order of what is kept is the
    file's. ``box_um`` defaults to the vertices' bounds; ``dropped`` adds the importer's own counts.
    """
    v = np.asarray(vertices, float)
    s = np.asarray(struts, np.int64).reshape(-1, 2)
    d = None if diameters is None else np.asarray(diameters, float)
    report = dict(dropped or {})
    if not len(s):
        raise InputError(f"{what} has no struts")
    extent = float(np.ptp(v, axis=0).max()) if len(v) else 0.0
    tol = MERGE_TOLERANCE * max(extent, 1e-12)
    pairs = cKDTree(v).query_pairs(tol, output_type="ndarray")
    report["vertices_merged_coincident"] = 0
    if len(pairs):
        label, first = _first_order_labels(_components(len(v), pairs))
        report["vertices_merged_coincident"] = len(v) - len(first)
        v, s = v[first], label[s]
    loop = s[:, 0] == s[:, 1]
    report["struts_dropped_zero_length"] = int(loop.sum())
    s = s[~loop]
    d = None if d is None else d[~loop]
    if not len(s):
        raise InputError(f"{what} has no strut of non-zero length")
    _, first, inverse = np.unique(np.sort(s, axis=1), axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    report["struts_merged_duplicate"] = int(len(s) - len(first))
    if len(first) < len(s):
        rank, firsts = _first_order_labels(inverse)
        if d is not None:
            d = np.bincount(rank, d) / np.bincount(rank)
        s = s[firsts]
    used = np.zeros(len(v), bool)
    used[s.ravel()] = True
    report["vertices_dropped_isolated"] = int((~used).sum())
    index = np.cumsum(used) - 1
    v, s = v[used], index[s]
    lower = v.min(axis=0) if box_um is None else np.asarray(box_um, float)[0]
    upper = v.max(axis=0) if box_um is None else np.asarray(box_um, float)[1]
    lat = Lattice(
        vertices=v,
        struts=s,
        box_um=np.array([lower, np.maximum(upper, lower + 1e-12)]),
        cell=IMPORTED,
        strut_diameters_um=d,
    )
    n_parts = int(
        connected_components(coo_matrix((np.ones(len(s)), (s[:, 0], s[:, 1])), shape=(len(v), len(v))), directed=False)[
            0
        ]
    )
    lat, removed = largest_part(lat)
    report.update(
        parts_dropped=n_parts - 1,
        struts_dropped_in_other_parts=int(removed),
        vertices_dropped_in_other_parts=int(len(v) - lat.n_vertices),
    )
    pore = KELVIN_PORE_PER_STRUT * lat.strut_length_um
    return lat.replace(pore_size_um=float(pore), facts={**(facts or {}), "dropped": report})


def dropped_total(lat: Lattice) -> int:
    """How many vertices and struts an import merged or dropped (0: the file was a clean graph)."""
    return int(sum(v for k, v in lat.facts.get("dropped", {}).items() if isinstance(v, int)))
