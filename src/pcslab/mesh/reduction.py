"""A coarser mesh of the same struts: keep chosen nodes, join the elements between them.

A cell simulation meshes the struts near the cells finely so that cells can attach anywhere, but
one placement loads only a few of those nodes. For a solve that cannot condense the unloaded ones
exactly (large displacements), :func:`reduce_mesh` keeps the vertices, the loaded and supported
nodes and each strut's middle node (so every strut of two or more elements keeps at least two
and can bow), and joins the elements in between; :class:`Reduction` maps supports, loads and solutions both ways.
In a linear analysis the reduced model is exact at its nodes (beam elements with end loads);
the dropped nodes' displacements are interpolated along their strut.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pcslab.fem.constraints import Constraints
from pcslab.fem.dofs import DOFS_PER_NODE
from pcslab.mesh import BeamMesh


def strut_node_sequences(mesh: BeamMesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every strut's nodes from end a to end b, concatenated: node ids, strut ids and each node's
    fraction along its strut."""
    lat = mesh.lattice
    m = mesh.strut_divisions
    ns = lat.n_struts
    strut = np.repeat(np.arange(ns), m + 1)
    k = np.arange(len(strut)) - np.repeat(np.concatenate([[0], np.cumsum(m + 1)[:-1]]), m + 1)  # 0 .. m
    inner = mesh.strut_inner_start[strut] + k - 1
    nodes = np.where(k == 0, lat.struts[strut, 0], np.where(k == m[strut], lat.struts[strut, 1], inner))
    return nodes, strut, k / m[strut]


@dataclass(frozen=True, eq=False)
class Reduction:
    """``mesh`` reduced to ``kept`` nodes (old ids, ascending); ``new_id[old]`` is -1 if dropped.

    A :class:`~pcslab.fem.reduction.DofReduction` (``F`` of :meth:`expand` is not needed: dropped
    nodes carry no load)."""

    full: BeamMesh
    mesh: BeamMesh
    kept: np.ndarray
    new_id: np.ndarray
    element_of_strut: np.ndarray  # (n_struts,) one old element of each strut (for per-strut data)

    def model(self, model):
        """``model`` on the reduced mesh (each element with its strut's section factor)."""
        factor = None
        if model.section_factor is not None:
            factor = model.section_factor[self.element_of_strut[self.mesh.element_strut]]
        return model.with_(mesh=self.mesh, section_factor=factor)

    def dofs(self, old_dofs: np.ndarray) -> np.ndarray:
        node, k = np.divmod(np.asarray(old_dofs), DOFS_PER_NODE)
        if np.any(self.new_id[node] < 0):
            raise ValueError("a dof of a dropped node")
        return self.new_id[node] * DOFS_PER_NODE + k

    def constraints(self, constraints: Constraints) -> Constraints:
        return Constraints(self.dofs(constraints.dofs), constraints.values.copy())

    def loads(self, F: np.ndarray) -> np.ndarray:
        F = np.asarray(F)
        f = F.reshape(self.full.n_nodes, DOFS_PER_NODE, -1)
        if np.any(f[self.new_id < 0]):
            raise ValueError("a load on a dropped node")
        return f[self.kept].reshape((-1,) + F.shape[1:])

    def expand(self, u: np.ndarray, F: np.ndarray | None = None, interpolate: bool = True) -> np.ndarray:
        """A reduced ``(n_new * 6,)`` vector on the full mesh: dropped nodes interpolated along
        their strut between its nearest kept nodes (or zero, for reactions). Transverse
        translations by cubic Hermite polynomials with the end slopes ``theta x e``, translations
        along the strut and rotations linearly: exact for a linear Euler-Bernoulli element without
        interior loads."""
        u = np.asarray(u).reshape(-1, DOFS_PER_NODE)
        out = np.zeros((self.full.n_nodes, DOFS_PER_NODE))
        out[self.kept] = u
        if interpolate:
            nodes, _strut, frac = strut_node_sequences(self.full)
            keep = self.new_id[nodes] >= 0
            idx = np.arange(len(nodes))
            before = np.maximum.accumulate(np.where(keep, idx, 0))
            after = np.minimum.accumulate(np.where(keep, idx, len(idx) - 1)[::-1])[::-1]
            drop = ~keep
            t = ((frac[drop] - frac[before[drop]]) / (frac[after[drop]] - frac[before[drop]]))[:, None]
            ia, ib = nodes[before[drop]], nodes[after[drop]]
            a, b = out[ia], out[ib]
            chord = self.full.nodes[ib] - self.full.nodes[ia]  # the segment, length L along e
            slope_a, slope_b = np.cross(a[:, 3:], chord), np.cross(b[:, 3:], chord)  # L theta x e
            h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, 3 * t**2 - 2 * t**3, t**3 - t**2
            linear = a + t * (b - a)
            value = linear.copy()
            hermite = h00 * a[:, :3] + h10 * slope_a + h01 * b[:, :3] + h11 * slope_b
            e = chord / np.linalg.norm(chord, axis=1)[:, None]
            # transverse part from the cubic, the part along the strut linear (constant axial force)
            value[:, :3] = hermite - np.einsum("ij,ij->i", hermite - linear[:, :3], e)[:, None] * e
            out[nodes[drop]] = value
        return out.ravel()


def reduce_mesh(mesh: BeamMesh, keep: np.ndarray, every: int = 0) -> Reduction:
    """Keep the nodes flagged in ``keep`` ``(n_nodes,)``, the vertices, each strut's middle node
    (the one nearest the middle) and, with ``every`` > 0, every ``every``-th node along each
    strut; join consecutive kept nodes of a strut by one element."""
    nodes, strut, frac = strut_node_sequences(mesh)
    m = mesh.strut_divisions
    k = np.rint(frac * m[strut]).astype(np.int64)
    flag = np.asarray(keep, dtype=bool).copy()
    flag[mesh.node_is_vertex] = True
    flag[nodes[k == m[strut] // 2]] = True
    if every > 0:
        flag[nodes[k % every == 0]] = True
    kept = np.flatnonzero(flag)
    new_id = np.full(mesh.n_nodes, -1, dtype=np.int64)
    new_id[kept] = np.arange(len(kept))
    on = flag[nodes]
    seq, seq_strut = nodes[on], strut[on]
    joined = seq_strut[:-1] == seq_strut[1:]
    elements = new_id[np.column_stack([seq[:-1][joined], seq[1:][joined]])]
    element_strut = seq_strut[:-1][joined]
    reduced = BeamMesh(
        lattice=mesh.lattice,
        nodes=mesh.nodes[kept],
        elements=elements,
        element_strut=element_strut,
        node_strut=mesh.node_strut[kept],
        strut_divisions=np.bincount(element_strut, minlength=len(m)),
    )
    first = np.full(len(m), -1, dtype=np.int64)
    first[mesh.element_strut[::-1]] = np.arange(mesh.n_elements)[::-1]
    return Reduction(full=mesh, mesh=reduced, kept=kept, new_id=new_id, element_of_strut=first)
