"""A lattice cut to a cylinder (a disc specimen): struts kept whole, dangling struts removed.

A strut is kept when both its vertices lie within the radius of the cylinder's axis (no strut is
cut, so every kept strut keeps its length and section). What is left may hold dangling struts (a
vertex joined to one strut only, which carries nothing in a beam lattice but a rigid-body
mode of its own: Gibson & Ashby's foam has none) and small islands cut off by the cylinder; both
are removed, repeatedly until none is left, and counted.

On a symmetry plane of a cut specimen (the 1/8 disc's two vertical planes and its mid-plane) a
vertex's struts that leave the plane have mirror images in the half not modelled: each counts
``2^k`` times, ``k`` the symmetry planes that hold the vertex but not the strut. A vertex on a
plane with one strut leaving it is therefore not dangling (its mirror image is its second strut);
this keeps the cut 1/8 model the exact image of the whole cut disc.

Vertices ``held`` by a plate are not dangling whatever else meets them: a foam disc's plates are
where the box cut the foam's struts, each such strut ending on the plate at a point of its own
(:mod:`pcslab.studies.discs`), which is the plate's hold on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from pcslab.errors import InputError
from pcslab.geometry.lattice import Lattice


@dataclass(frozen=True)
class CylinderCut:
    """What the cut removed: struts outside the radius, dangling struts, islands."""

    struts_outside: int
    struts_dangling: int
    struts_in_islands: int

    def summary(self) -> dict:
        return {
            "struts_cut_outside": self.struts_outside,
            "struts_removed_dangling": self.struts_dangling,
            "struts_removed_islands": self.struts_in_islands,
        }


def _effective_degree(vertices: np.ndarray, struts: np.ndarray, planes, tol: float, held=None) -> np.ndarray:
    """Struts meeting at each vertex, those leaving a symmetry plane counted with their images; a
    ``held`` vertex (mask) counts two more (a plate supports it)."""
    weight = np.ones((len(struts), 2))
    for axis, value in planes:
        on = np.abs(vertices[:, axis] - value) <= tol
        in_plane = on[struts].all(axis=1)
        weight *= np.where(on[struts] & ~in_plane[:, None], 2.0, 1.0)
    degree = np.bincount(struts.ravel(), weights=weight.ravel(), minlength=len(vertices))
    if held is not None:
        degree[held] += 2.0
    return degree


def _largest_component(n_vertices: int, struts: np.ndarray) -> np.ndarray:
    """Mask of the struts in the largest connected piece (by struts)."""
    graph = coo_matrix((np.ones(len(struts)), (struts[:, 0], struts[:, 1])), shape=(n_vertices, n_vertices))
    _, label = connected_components(graph, directed=False)
    strut_label = label[struts[:, 0]]
    return strut_label == np.argmax(np.bincount(strut_label))


def cut_cylinder(
    lat: Lattice, centre, axis: int, radius_um: float, symmetry_planes=(), held=None
) -> tuple[Lattice, CylinderCut]:
    """The struts of ``lat`` within ``radius_um`` of the line through ``centre`` along ``axis``,
    without dangling struts or islands, renumbered; and what was removed.

    ``symmetry_planes``: ``(axis, value)`` planes the lattice is the cut half of; ``held``: a mask
    ``(n_vertices,)`` of the vertices a plate holds (see module doc).
    """
    tol = lat.merge_tolerance_um
    lateral = [b for b in range(3) if b != axis]
    c = np.asarray(centre, float)[lateral]
    r = np.linalg.norm(lat.vertices[:, lateral] - c, axis=1)
    keep = (r[lat.struts] <= radius_um + tol).all(axis=1)
    index = np.flatnonzero(keep)  # the struts kept, as indices into lat's
    outside = int((~keep).sum())
    dangling = islands = 0
    while len(index):
        struts = lat.struts[index]
        degree = _effective_degree(lat.vertices, struts, symmetry_planes, tol, held)
        loose = (degree[struts] < 1.5).any(axis=1)
        if loose.any():
            dangling += int(loose.sum())
            index = index[~loose]
            continue
        main = _largest_component(lat.n_vertices, struts)
        if main.all():
            break
        islands += int((~main).sum())
        index = index[main]
    if not len(index):
        raise InputError(f"no strut of the lattice lies within {radius_um:g} um of the disc's axis")
    cut = lat.with_struts(index)
    cut = cut.replace(period_um=None, box_um=np.array([cut.vertices.min(axis=0), cut.vertices.max(axis=0)]))
    return cut, CylinderCut(outside, dangling, islands)
