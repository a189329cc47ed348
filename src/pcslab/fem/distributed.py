"""A linear system solved by PETSc over MPI ranks, each assembling only the rows it owns.

Every rank builds the (cheap) mesh, supports and condensation bookkeeping; the retained nodes
are split into slabs (:mod:`pcslab.fem.partition`) and numbered rank by rank, six dofs each, so
rank ``r`` owns global dofs ``6 starts[r] .. 6 starts[r+1]``. A rank assembles the elements and
condensed struts touching its nodes and keeps its nodes' rows (:func:`rank_rows`). Supports are
imposed on those rows by zeroing the constrained rows and columns (their diagonal kept), and
the prescribed displacements ``u_p`` enter the right-hand side::

    A x0 = b0,   b0_f = f_f - K_fp u_p,   b0_p = 0,   x = x0 + u_p,   r_p = K_p x - f_p

so a rank holds one matrix, ``A``, and of ``K`` only the few columns ``K_fp`` and rows ``K_p``
of the constrained dofs; the block size stays 6, so GAMG can build the rigid-body modes from the
nodes' coordinates.
The solution and reactions are gathered onto every rank, which carries on as in a serial run.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from pcslab.fem.checks import rigid_body_modes
from pcslab.fem.condense import reduction
from pcslab.fem.constraints import Constraints
from pcslab.fem.dofs import DOFS_PER_NODE
from pcslab.fem.linalg.petsc import GamgCG, matrix, petsc
from pcslab.fem.linear import LinearSystem, checked_supports
from pcslab.fem.partition import ownership_order, slab_owners

log = logging.getLogger(__name__)


def _node_dofs(nodes: np.ndarray) -> np.ndarray:
    return (DOFS_PER_NODE * nodes[:, None] + np.arange(DOFS_PER_NODE)).reshape(-1)


@dataclass
class RankRows:
    """One rank's share of the reduced system."""

    reduction: object  #: the condensation, its ``K`` dropped (only its rank's rows were whole)
    dof_of: np.ndarray  #: ``(n,)`` global dof -> reduced-system dof
    starts: np.ndarray  #: ``(ranks + 1,)`` first node of each rank, global numbering
    rows: sp.csr_matrix  #: ``(n_local, n)`` this rank's rows of ``K``, global columns
    rank: int

    @property
    def span(self) -> tuple[int, int]:
        """This rank's global rows ``lo, hi``."""
        return DOFS_PER_NODE * int(self.starts[self.rank]), DOFS_PER_NODE * int(self.starts[self.rank + 1])


def rank_rows(model, fixed: np.ndarray, condense: bool, ranks: int, rank: int) -> RankRows:
    """Assemble rank ``rank`` of ``ranks``' rows of the (unconstrained) reduced stiffness matrix:
    only the elements and condensed struts touching its slab of nodes are computed."""
    owner = slab_owners(model.nodes, model.mesh.node_is_vertex, ranks)
    red = reduction(model, fixed, condense, rows=owner == rank)
    order, starts = ownership_order(owner[red.retained], ranks)
    dof_of = _node_dofs(order)
    global_of = np.empty(len(dof_of), dtype=np.int64)
    global_of[dof_of] = np.arange(len(dof_of))
    lo, hi = DOFS_PER_NODE * starts[rank], DOFS_PER_NODE * starts[rank + 1]
    rows = red.K[dof_of[lo:hi]].tocsr()
    rows.indices = global_of[rows.indices].astype(rows.indices.dtype)
    rows.has_sorted_indices = False
    red.K = None  # its other rows are partial: not to be used
    return RankRows(red, dof_of, starts, rows, rank)


class DistributedSystem(LinearSystem):
    """:class:`~pcslab.fem.linear.LinearSystem` over PETSc's ``COMM_WORLD`` (one rank or many):
    the same ``solve_many``/``solve``/``solutions``, the same answer on every rank.

    ``near_null``: ``"coordinates"`` (GAMG builds the rigid-body modes from the nodes'),
    ``"modes"`` (pcslab's :func:`~pcslab.fem.checks.rigid_body_modes`, given explicitly) or
    ``"none"`` (GAMG's default for block size 6: one constant per dof component).
    """

    def __init__(self, model, constraints: Constraints, condense: bool = True, near_null: str = "coordinates"):
        if near_null not in ("coordinates", "modes", "none"):
            raise ValueError(f"near_null must be 'coordinates', 'modes' or 'none', got {near_null!r}")
        PETSc = petsc()
        world = PETSc.COMM_WORLD
        self.model = model
        self.timings: dict[str, float] = {}
        t0 = time.perf_counter()
        self.fixed, self.fixed_values = checked_supports(model, constraints)
        t1 = time.perf_counter()
        share = rank_rows(model, self.fixed, condense, world.getSize(), world.getRank())
        self.reduction, self._dof_of = share.reduction, share.dof_of
        n, (lo, hi) = len(share.dof_of), share.span
        self._counts = DOFS_PER_NODE * np.diff(share.starts)
        self._local = share.dof_of[lo:hi]  # this rank's rows, as reduced dofs
        self._fixed_r = self.reduction.dofs(self.fixed)
        global_of = np.argsort(share.dof_of)  # reduced-system dof -> global dof
        fixed = np.zeros(n, dtype=bool)
        fixed[global_of[self._fixed_r]] = True  # in the global numbering
        self._free_r = np.flatnonzero(~fixed[global_of])
        self._fixed_local = fixed[lo:hi]
        K = share.rows
        self._K_fp = K[:, np.flatnonzero(fixed)]  # lifts the prescribed displacements
        self._K_p = K[self._fixed_local]  # the reactions
        self._fixed_global = np.flatnonzero(fixed)
        A = sp.coo_matrix(K)
        del K, share
        A.data[(self._fixed_local[A.row] | fixed[A.col]) & (A.row + lo != A.col)] = 0.0  # the diagonal kept
        A = A.tocsr()
        A.eliminate_zeros()
        self.A = matrix(A, n, world, DOFS_PER_NODE)
        del A
        t2 = time.perf_counter()
        nodes = model.nodes[self.reduction.retained]
        mine = nodes[self._local[::DOFS_PER_NODE] // DOFS_PER_NODE] - nodes.mean(axis=0)
        self.factor = GamgCG(
            self.A,
            coordinates=mine if near_null == "coordinates" else None,
            modes=rigid_body_modes(mine, np.zeros(3)) if near_null == "modes" else None,
        )
        t3 = time.perf_counter()
        self.timings.update(check_s=t1 - t0, assembly_s=t2 - t1, factor_s=t3 - t2)
        log.debug(
            "distributed linear system: %d free dofs of %d on %d ranks, rank %d rows %d..%d",
            len(self._free_r),
            model.n_dofs,
            world.getSize(),
            world.getRank(),
            lo,
            hi,
        )

    def _gather(self, local: np.ndarray) -> np.ndarray:
        """This rank's rows ``(n_local, k)`` -> every rank's, ``(n, k)`` in the global numbering."""
        mpi = self.factor.mpi
        if mpi is None:
            return local
        from mpi4py import MPI

        k = local.shape[1]
        rows = np.empty((int(self._counts.sum()), k))
        counts = self._counts * k
        mpi.Allgatherv(
            np.ascontiguousarray(local), [rows, counts, np.concatenate([[0], np.cumsum(counts)[:-1]]), MPI.DOUBLE]
        )
        return rows

    def solve_many(self, loads, prescribed_scale=1.0) -> tuple[np.ndarray, np.ndarray]:
        """Displacements and reactions, each ``(n_dofs, k)``, for ``k`` load cases, on every rank."""
        F = self.load_matrix(loads)
        k = F.shape[1]
        scale = np.broadcast_to(np.asarray(prescribed_scale, dtype=float), (k,))
        t0 = time.perf_counter()
        F_r = self.reduction.loads(F)
        U_p = np.zeros_like(F_r)
        U_p[self._fixed_r] = self.fixed_values[:, None] * scale[None, :]
        f = F_r[self._local]
        b = f - self._K_fp @ U_p[self._dof_of[self._fixed_global]]
        b[self._fixed_local] = 0.0
        x = self.factor.solve(b).reshape(len(b), k)
        x[self._fixed_local] = U_p[self._local][self._fixed_local]  # decoupled rows: exactly u_p
        X = self._gather(x)  # global numbering
        R = np.zeros_like(x)
        R[self._fixed_local] = self._K_p @ X - f[self._fixed_local]
        U_r, R_r = np.empty_like(X), np.empty_like(X)
        U_r[self._dof_of], R_r[self._dof_of] = X, self._gather(R)
        reactions = np.zeros_like(F)
        reactions[self.fixed] = R_r[self._fixed_r]
        U = self.reduction.expand(U_r, F)
        self.timings["solve_s"] = time.perf_counter() - t0
        return U, reactions
