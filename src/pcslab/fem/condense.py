"""Exact static condensation of strut-interior nodes.

A strut divided into m collinear elements has ``6 (m - 1)`` interior dofs that only its own
elements touch. Eliminating them (a Schur complement per strut) is exact:

    S   = K_bb - K_bi K_ii^-1 K_ib          strut stiffness on its two end nodes (12 x 12)
    f_b'= f_b  - X^T f_i,   X = K_ii^-1 K_ib   loads on interior nodes moved to the ends
    u_i = K_ii^-1 f_i - X u_b               interior displacements recovered afterwards

In the strut's own axes all its elements share one frame, so ``S``, ``X`` and ``K_ii``'s factor
are the same for every strut with the same length, section and divisions: they are computed once
per distinct strut (usually one or two per lattice; every strut of a foam) and rotated per strut
in batch. ``K_ii`` is block tridiagonal and is eliminated block by block
(:mod:`pcslab.fem.chain`), never formed.
Struts with a constrained interior node are not condensed; their elements stay in the system.
Both classes here are :class:`~pcslab.fem.reduction.DofReduction` s.
"""

from __future__ import annotations

import numpy as np

from pcslab.fem.assembly import assemble_blocks
from pcslab.fem.beam import ElementProperties, global_stiffness, local_stiffness, to_global
from pcslab.fem.chain import condensed_chains
from pcslab.fem.dofs import DOFS_PER_NODE
from pcslab.fem.frames import element_frames


def _rotate_nodal(v: np.ndarray, R: np.ndarray, inverse: bool = False) -> np.ndarray:
    """Rotate ``(s, n_nodes, 6, k)`` nodal vectors into (or back from) strut axes ``R (s, 3, 3)``."""
    s, n, _, k = v.shape
    # one (2 n k, 3) x (3, 3) product per strut: the triplets as rows, times R^T (or R)
    rows = v.reshape(s, 2 * n, 3, k).transpose(0, 1, 3, 2).reshape(s, 2 * n * k, 3)
    out = np.matmul(rows, R if inverse else R.transpose(0, 2, 1))
    return out.reshape(s, 2 * n, k, 3).transpose(0, 1, 3, 2).reshape(s, n, 6, k)


#: above this many distinct strut matrices, products are batched per strut instead of per matrix
MANY_DISTINCT = 16


def _per_label(label: np.ndarray, matrices: np.ndarray, vectors: np.ndarray, transpose: bool = False) -> np.ndarray:
    """``matrices[label[s]] @ vectors[s]`` for every strut s, as one GEMM per distinct matrix.

    ``vectors`` is ``(s, n, k)``; struts that share a matrix are stacked side by side.
    """
    s, n, k = vectors.shape
    out_rows = matrices.shape[2] if transpose else matrices.shape[1]
    distinct = np.unique(label)
    if len(distinct) > MANY_DISTINCT:  # a foam's struts all differ: one batched product, no loop
        M = matrices[label]
        return np.matmul(M.transpose(0, 2, 1) if transpose else M, vectors)
    out = np.empty((s, out_rows, k))
    for g in distinct:  # one per distinct strut: usually one or two
        M = matrices[g].T if transpose else matrices[g]
        if len(label) and np.all(label == g):  # the common case: no gather/scatter copies
            out = np.matmul(M, vectors.transpose(1, 0, 2).reshape(n, -1)).reshape(out_rows, s, k)
            return out.transpose(1, 0, 2)
        idx = np.flatnonzero(label == g)
        block = vectors[idx].transpose(1, 0, 2).reshape(n, -1)
        out[idx] = (M @ block).reshape(out_rows, len(idx), k).transpose(1, 0, 2)
    return out


class StrutCondensation:
    """The model reduced to its vertices and the nodes of struts that cannot be condensed.

    ``rows`` (bool per node of the mesh), for a rank of a distributed solve: only the elements
    and struts with an end among them are assembled, so ``K``'s rows of those nodes are complete
    and the others are not."""

    def __init__(self, model, constrained_dofs: np.ndarray, rows: np.ndarray | None = None):
        mesh, p = model.mesh, model.properties
        n_nodes = mesh.n_nodes
        m = mesh.strut_divisions
        held = np.zeros(n_nodes, dtype=bool)
        held[constrained_dofs // DOFS_PER_NODE] = True
        strut_held = np.zeros(mesh.lattice.n_struts, dtype=bool)
        inner = ~mesh.node_is_vertex
        strut_held[mesh.node_strut[inner & held]] = True
        condensed = (m > 1) & ~strut_held
        self.n_nodes = n_nodes

        keep_node = ~(inner & condensed[np.maximum(mesh.node_strut, 0)])
        self.retained = np.flatnonzero(keep_node)
        self.new_index = np.full(n_nodes, -1)
        self.new_index[self.retained] = np.arange(len(self.retained))

        keep_elem = ~condensed[mesh.element_strut]
        if rows is not None:
            keep_elem &= rows[mesh.elements].any(axis=1)
        el = mesh.elements[keep_elem]
        first_elem = np.concatenate([[0], np.cumsum(m)[:-1]])
        sel = np.flatnonzero(keep_elem)

        lat = mesh.lattice
        self.groups = []
        # the condensed system is assembled straight from the kept elements and the per-strut Schur
        # complements, rotated batch by batch (pcslab.fem.assembly.assemble_blocks)
        parts = [(self.new_index[el], lambda idx, sel=sel: global_stiffness(_take(p, sel[idx])))]
        for mm in np.unique(m[condensed]):
            struts = np.flatnonzero(condensed & (m == mm))
            e0 = first_elem[struts]  # the first element and the strut's totals stand for its elements
            along = e0[:, None] + np.arange(mm)[None, :]  # (graded struts' elements differ along them)
            key = np.column_stack(
                [
                    p.E[e0],
                    p.G[e0],
                    p.A[e0],
                    p.Iy[e0],
                    p.Iz[e0],
                    p.J[e0],
                    p.Asy[e0],
                    p.Asz[e0],
                    p.L[e0],
                    p.A[along].sum(axis=1),
                    p.Iy[along].sum(axis=1),
                    (p.A[along] * np.arange(mm)).sum(axis=1),
                ]
            )
            scale = np.abs(key).max(axis=0)
            _, rep, label = np.unique(np.round(key / scale, 12), axis=0, return_index=True, return_inverse=True)
            rep_elems = (e0[rep][:, None] + np.arange(mm)[None, :]).reshape(-1)
            k_local = local_stiffness(_take(p, rep_elems, local=True)).reshape(len(rep), int(mm), 12, 12)
            S, X, interior = condensed_chains(k_local)
            # with few distinct struts, their interior flexibility K_ii^-1 as dense matrices: a
            # load on every interior node (a culture's rest deformations) is then one GEMM per
            # distinct strut instead of a block-tridiagonal sweep over every strut
            flexibility = None
            if len(rep) <= MANY_DISTINCT:
                n_i = 6 * (int(mm) - 1)
                eye = np.broadcast_to(np.eye(n_i).reshape(1, int(mm) - 1, 6, n_i), (len(rep), int(mm) - 1, 6, n_i))
                flexibility = interior.solve(eye).reshape(len(rep), n_i, n_i)
                flexibility = 0.5 * (flexibility + flexibility.transpose(0, 2, 1))
            ends = lat.struts[struts]
            R, _ = element_frames(lat.vertices[ends[:, 0]], lat.vertices[ends[:, 1]])
            label = label.reshape(-1)
            own = np.ones(len(ends), dtype=bool) if rows is None else rows[ends].any(axis=1)
            parts.append(
                (
                    self.new_index[ends[own]],
                    lambda idx, S=S, label=label[own], R=R[own]: to_global(S[label[idx]], R[idx]),
                )
            )
            inner_nodes = mesh.strut_inner_start[struts][:, None] + np.arange(mm - 1)[None, :]
            flat = inner_nodes.reshape(-1)
            span = slice(flat[0], flat[-1] + 1) if np.array_equal(flat, np.arange(flat[0], flat[-1] + 1)) else None
            self.groups.append(
                {
                    "ends": ends,
                    "R": R,
                    "label": label,
                    "X": X,
                    "interior": interior,
                    "flexibility": flexibility,
                    "inner": inner_nodes,
                    "span": span,
                }
            )

        self.K = assemble_blocks(len(self.retained), parts)
        self.n_condensed_struts = int(condensed.sum())

    def dofs(self, dofs: np.ndarray) -> np.ndarray:
        """Full-model dofs (all on retained nodes) -> reduced-system dofs."""
        node = self.new_index[dofs // DOFS_PER_NODE]
        if np.any(node < 0):
            raise ValueError("a constrained dof lies on a condensed node")
        return DOFS_PER_NODE * node + dofs % DOFS_PER_NODE

    def loads(self, F: np.ndarray) -> np.ndarray:
        """Full load matrix ``(n_dofs, k)`` -> reduced ``(n_reduced_dofs, k)``."""
        k = F.shape[1]
        F_nodes = F.reshape(self.n_nodes, DOFS_PER_NODE, k)
        F_r = F_nodes[self.retained]
        node_loaded = np.any(F_nodes != 0.0, axis=(1, 2))
        for g in self.groups:
            loaded = np.flatnonzero(node_loaded[g["inner"]].any(axis=1))
            if not len(loaded):
                continue
            R = g["R"][loaded]
            f_loc = _rotate_nodal(F_nodes[g["inner"][loaded]], R).reshape(len(loaded), -1, k)
            moved = -_per_label(g["label"][loaded], g["X"], f_loc, transpose=True)
            moved = _rotate_nodal(moved.reshape(len(loaded), 2, 6, k), R, inverse=True)
            ends = self.new_index[g["ends"][loaded]]
            np.add.at(F_r, ends.reshape(-1), moved.reshape(-1, 6, k))
        return F_r.reshape(-1, k)

    def expand(self, U_r: np.ndarray, F: np.ndarray | None = None) -> np.ndarray:
        """Reduced displacements ``(n_reduced_dofs, k)`` -> full ``(n_dofs, k)`` (``F``: the full
        loads, whose interior part the interior displacements carry; None for no interior load)."""
        k = U_r.shape[1]
        if F is None:
            F = np.zeros((self.n_nodes * DOFS_PER_NODE, k))
        U = np.empty((self.n_nodes, DOFS_PER_NODE, k))
        U_r_nodes = U_r.reshape(-1, DOFS_PER_NODE, k)
        U[self.retained] = U_r_nodes
        F_nodes = F.reshape(self.n_nodes, DOFS_PER_NODE, k)
        node_loaded = np.any(F_nodes != 0.0, axis=(1, 2))
        for g in self.groups:
            R = g["R"]
            u_b = _rotate_nodal(U_r_nodes[self.new_index[g["ends"]]], R).reshape(len(R), 12, k)
            u_i = -_per_label(g["label"], g["X"], u_b)
            loaded = np.flatnonzero(node_loaded[g["inner"]].any(axis=1))
            if len(loaded):
                f_loc = _rotate_nodal(F_nodes[g["inner"][loaded]], R[loaded])
                if g["flexibility"] is not None:
                    f_loc = f_loc.reshape(len(loaded), -1, k)
                    u_i[loaded] += _per_label(g["label"][loaded], g["flexibility"], f_loc)
                else:
                    u_i[loaded] += g["interior"].take(g["label"][loaded]).solve(f_loc).reshape(len(loaded), -1, k)
            u_i = _rotate_nodal(u_i.reshape(len(R), -1, 6, k), R, inverse=True)
            if g["span"] is not None:  # interior nodes numbered consecutively: write a slice
                U[g["span"]] = u_i.reshape(-1, DOFS_PER_NODE, k)
            else:
                U[g["inner"]] = u_i
        return U.reshape(-1, k)


class NoCondensation:
    """The full model, for comparison and for models with nothing to condense."""

    def __init__(self, model, constrained_dofs: np.ndarray, rows: np.ndarray | None = None):
        from pcslab.fem.assembly import stiffness_matrix  # every row: ``rows`` is not used

        self.K = stiffness_matrix(model)
        self.n_condensed_struts = 0
        self.retained = np.arange(model.n_nodes)

    def dofs(self, dofs):
        return dofs

    def loads(self, F):
        return F

    def expand(self, U_r, F=None):
        return U_r


def _take(p: ElementProperties, idx: np.ndarray, local: bool = False) -> ElementProperties:
    """Rows ``idx`` of element properties (with identity frames if ``local``)."""
    R = np.broadcast_to(np.eye(3), (len(idx), 3, 3)) if local else p.R[idx]
    return ElementProperties(
        E=p.E[idx],
        G=p.G[idx],
        A=p.A[idx],
        Iy=p.Iy[idx],
        Iz=p.Iz[idx],
        J=p.J[idx],
        Asy=p.Asy[idx],
        Asz=p.Asz[idx],
        L=p.L[idx],
        R=R,
        c=p.c[idx],
        shear_deformable=p.shear_deformable,
    )


def reduction(model, constrained_dofs: np.ndarray, condense: bool = True, rows: np.ndarray | None = None):
    """The exact reduction to use for this model and its supports (``rows``: the nodes whose
    rows of ``K`` are wanted, None for all)."""
    make = StrutCondensation if condense else NoCondensation
    return make(model, constrained_dofs, rows)
