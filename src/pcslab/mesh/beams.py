"""Beam meshes: every strut divided into equal two-node elements, finer inside refinement zones.

Node numbering: the lattice's vertices keep their indices ``0 .. n_v - 1``; the interior nodes of
each strut follow, strut by strut, in order from the strut's first vertex to its second.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pcslab.errors import InputError
from pcslab.geometry.lattice import Lattice


@dataclass(frozen=True, eq=False)
class BeamMesh:
    """Nodes ``(n, 3)`` um and two-node elements ``(e, 2)`` of a meshed lattice.

    ``element_strut[e]`` is the strut element ``e`` belongs to; ``node_strut[i]`` the strut an
    interior node lies on (``-1`` for vertices); ``strut_divisions[s]`` the elements of strut ``s``.
    """

    lattice: Lattice
    nodes: np.ndarray
    elements: np.ndarray
    element_strut: np.ndarray
    node_strut: np.ndarray
    strut_divisions: np.ndarray
    #: struts meshed with the fine zone's divisions (None: those with more than the fewest)
    fine_strut_count: int | None = None

    def __post_init__(self):
        for name in ("nodes", "elements", "element_strut", "node_strut", "strut_divisions"):
            value = getattr(self, name)  # frozen: a copy where the caller could still write to it
            value = np.array(value) if not isinstance(value, np.ndarray) or value.flags.writeable else value
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_elements(self) -> int:
        return len(self.elements)

    @property
    def node_is_vertex(self) -> np.ndarray:
        return self.node_strut < 0

    @property
    def strut_inner_start(self) -> np.ndarray:
        """``(n_s,)`` index of each strut's first interior node (its ``m - 1`` are consecutive)."""
        n_inner = self.strut_divisions - 1
        return self.lattice.n_vertices + np.concatenate([[0], np.cumsum(n_inner)[:-1]])

    @property
    def element_lengths_um(self) -> np.ndarray:
        a, b = self.nodes[self.elements[:, 0]], self.nodes[self.elements[:, 1]]
        return np.linalg.norm(b - a, axis=1)

    def summary(self) -> dict:
        return {
            "nodes": self.n_nodes,
            "elements": self.n_elements,
            "fine_struts": int((self.strut_divisions > self.strut_divisions.min()).sum())
            if self.fine_strut_count is None
            else self.fine_strut_count,
        }


def _check_divisions(name: str, value) -> int:
    if isinstance(value, bool) or not float(value).is_integer() or int(value) < 1:
        raise InputError(f"{name} must be a whole number of at least 1, got {value!r}")
    return int(value)


def fine_struts(lattice: Lattice, fine_divisions: int | None = None, fine_zone=None) -> np.ndarray:
    """``(n_s,)`` whether each strut's midpoint lies in ``fine_zone`` (none without one)."""
    if fine_zone is None or fine_divisions is None:
        return np.zeros(lattice.n_struts, dtype=bool)
    v = lattice.vertices
    return fine_zone.contains(0.5 * (v[lattice.struts[:, 0]] + v[lattice.struts[:, 1]]))


def strut_divisions(
    lattice: Lattice, divisions: int = 1, fine_divisions: int | None = None, fine_zone=None
) -> np.ndarray:
    """Elements per strut: ``fine_divisions`` for struts whose midpoint lies in ``fine_zone``."""
    m = np.full(lattice.n_struts, _check_divisions("divisions", divisions), dtype=np.int64)
    if fine_zone is not None and fine_divisions is not None:
        m[fine_struts(lattice, fine_divisions, fine_zone)] = _check_divisions("fine_divisions", fine_divisions)
    return m


def mesh_lattice(lattice: Lattice, divisions: int = 1, fine_divisions: int | None = None, fine_zone=None) -> BeamMesh:
    """Divide every strut into ``divisions`` equal elements (``fine_divisions`` inside ``fine_zone``)."""
    if not isinstance(lattice, Lattice):
        raise InputError(f"mesh_lattice takes a Lattice, got {type(lattice).__name__}")
    m = strut_divisions(lattice, divisions, fine_divisions, fine_zone)
    nv, ns = lattice.n_vertices, lattice.n_struts
    a, b = lattice.struts[:, 0], lattice.struts[:, 1]
    va, vb = lattice.vertices[a], lattice.vertices[b]

    # interior nodes: strut s has m[s] - 1 of them at fractions k / m[s], k = 1 .. m[s] - 1
    n_inner = m - 1
    inner_start = nv + np.concatenate([[0], np.cumsum(n_inner)[:-1]])
    inner_strut = np.repeat(np.arange(ns), n_inner)
    k = np.arange(n_inner.sum()) - np.repeat(inner_start - nv, n_inner) + 1
    frac = (k / m[inner_strut])[:, None]
    inner_xyz = va[inner_strut] + (vb[inner_strut] - va[inner_strut]) * frac

    # elements: strut s's j-th element joins its j-th and (j+1)-th node along the strut
    elem_strut = np.repeat(np.arange(ns), m)
    j = np.arange(m.sum()) - np.repeat(np.concatenate([[0], np.cumsum(m)[:-1]]), m)
    first = np.where(j == 0, a[elem_strut], inner_start[elem_strut] + j - 1)
    last_of_strut = j == m[elem_strut] - 1
    second = np.where(last_of_strut, b[elem_strut], inner_start[elem_strut] + j)

    return BeamMesh(
        lattice=lattice,
        nodes=np.vstack([lattice.vertices, inner_xyz]),
        elements=np.column_stack([first, second]),
        element_strut=elem_strut,
        node_strut=np.concatenate([np.full(nv, -1), inner_strut]),
        strut_divisions=m,
        fine_strut_count=int(fine_struts(lattice, fine_divisions, fine_zone).sum()),
    )
