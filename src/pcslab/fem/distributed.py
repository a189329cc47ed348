"""A linear system solved by PETSc over MPI ranks, each assembling only the rows it owns.

Every rank builds the (cheap) mesh, supports and condensation bookkeeping; the retained nodes
are split into slabs (:mod:`pcslab.fem.partition`) and numbered rank by rank, six dofs each, so
rank ``r`` owns global dofs ``6 starts[r] .. 6 starts[r+1]``. A rank assembles the elements and
condensed struts touching its nodes and keeps its nodes' rows. Supports are imposed on the
assembled ``K`` by zeroing the constrained rows and columns (their diagonal kept), and the
prescribed displacements ``u_p`` enter the right-hand side::

    A x0 = b0,   b0_f = f_f - (K u_p)_f,   b0_p = 0,   x = x0 + u_p,   r = K x - f

so the block size stays 6 and GAMG can build the rigid-body modes from the nodes' coordinates.
The solution and reactions are gathered onto every rank, which carries on as in a serial run.
"""

from __future__ import annotations

import logging
import time

import numpy as np

from pcslab.fem.checks import check_supports, rigid_body_modes
from pcslab.fem.condense import reduction
from pcslab.fem.constraints import Constraints
from pcslab.fem.dofs import DOFS_PER_NODE
from pcslab.fem.linalg.petsc import GamgCG, matrix, petsc
from pcslab.fem.linear import LinearSystem
from pcslab.fem.partition import ownership_order, slab_owners

log = logging.getLogger(__name__)


def _node_dofs(nodes: np.ndarray) -> np.ndarray:
    return (DOFS_PER_NODE * nodes[:, None] + np.arange(DOFS_PER_NODE)).reshape(-1)


class DistributedSystem(LinearSystem):
    """:class:`~pcslab.fem.linear.LinearSystem` over PETSc's ``COMM_WORLD`` (one rank or many):
    the same ``solve_many``/``solve``/``solutions``, the same answer on every rank.

    ``near_null``: ``"coordinates"`` (GAMG builds the rigid-body modes from the nodes'),
    ``"modes"`` (pcslab's :func:`~pcslab.fem.checks.rigid_body_modes`, given explicitly) or
    ``"none"`` (GAMG's default for block size 6: one constant per dof component).
    """

    def __init__(self, model, constraints: Constraints, condense: bool = True, near_null: str = "coordinates"):
        PETSc = petsc()
        world = PETSc.COMM_WORLD
        self.model = model
        self.timings: dict[str, float] = {}
        self.fixed, self.fixed_values = constraints.resolved(model.n_dofs)
        t0 = time.perf_counter()
        check_supports(model.nodes, model.elements, self.fixed)
        t1 = time.perf_counter()
        ranks, me = world.getSize(), world.getRank()
        owner = slab_owners(model.nodes, model.mesh.node_is_vertex, ranks)
        self.reduction = red = reduction(model, self.fixed, condense, rows=owner == me)
        order, starts = ownership_order(owner[red.retained], ranks)
        self._dof_of = _node_dofs(order)  # global dof -> reduced-system dof
        n = len(self._dof_of)
        self._counts = DOFS_PER_NODE * np.diff(starts)
        lo, hi = DOFS_PER_NODE * starts[me], DOFS_PER_NODE * starts[me + 1]
        self._local = self._dof_of[lo:hi]  # this rank's rows, as reduced dofs
        global_of = np.empty(n, dtype=np.int64)
        global_of[self._dof_of] = np.arange(n)
        rows = red.K[self._local].tocsr()  # the complete rows of this rank's nodes
        rows.indices = global_of[rows.indices].astype(rows.indices.dtype)
        red.K = None  # its other rows are partial: not to be used
        self.K = matrix(rows, n, world, DOFS_PER_NODE)  # unconstrained: reactions
        del rows
        self._fixed_r = red.dofs(self.fixed)
        fixed_g = global_of[self._fixed_r]
        self._fixed_local = np.zeros(hi - lo, dtype=bool)
        self._fixed_local[fixed_g[(fixed_g >= lo) & (fixed_g < hi)] - lo] = True
        free = np.ones(n, dtype=bool)
        free[self._fixed_r] = False
        self._free_r = np.flatnonzero(free)
        A = self.K.duplicate(copy=True)
        diagonal = self.K.getDiagonal()
        A.zeroRowsColumns((np.flatnonzero(self._fixed_local) + lo).astype(PETSc.IntType), diag=1.0)
        A.setDiagonal(diagonal)  # the constrained rows keep their scale
        t2 = time.perf_counter()
        nodes = model.nodes[red.retained]
        mine = nodes[self._local[::DOFS_PER_NODE] // DOFS_PER_NODE] - nodes.mean(axis=0)
        if near_null not in ("coordinates", "modes", "none"):
            raise ValueError(f"near_null must be 'coordinates', 'modes' or 'none', got {near_null!r}")
        self.factor = GamgCG(A, coordinates=mine if near_null == "coordinates" else None,
                             modes=rigid_body_modes(mine, np.zeros(3)) if near_null == "modes" else None)
        t3 = time.perf_counter()
        self.timings.update(check_s=t1 - t0, assembly_s=t2 - t1, factor_s=t3 - t2)
        log.debug("distributed linear system: %d free dofs of %d on %d ranks, rank %d rows %d..%d",
                  len(self._free_r), model.n_dofs, ranks, me, lo, hi)

    def _gather(self, local: np.ndarray) -> np.ndarray:
        """This rank's rows ``(n_local, k)`` -> every rank's, ``(n_reduced, k)`` reduced order."""
        k = local.shape[1]
        mpi = self.factor.mpi
        if mpi is None:
            rows = local
        else:
            from mpi4py import MPI

            rows = np.empty((int(self._counts.sum()), k))
            counts = self._counts * k
            mpi.Allgatherv(np.ascontiguousarray(local), [rows, counts, np.concatenate([[0], np.cumsum(counts)[:-1]]),
                                                        MPI.DOUBLE])
        out = np.empty_like(rows)
        out[self._dof_of] = rows
        return out

    def _times_K(self, X: np.ndarray) -> np.ndarray:
        """``K X`` on this rank's rows, for ``X (n_local, k)``."""
        x, y = self.K.createVecs()
        out = np.empty_like(X)
        for j in range(X.shape[1]):  # over load cases
            x.setArray(X[:, j])
            self.K.mult(x, y)
            out[:, j] = y.getArray()
        return out

    def solve_many(self, loads, prescribed_scale=1.0) -> tuple[np.ndarray, np.ndarray]:
        """Displacements and reactions, each ``(n_dofs, k)``, for ``k`` load cases, on every rank."""
        F = self.load_matrix(loads)
        k = F.shape[1]
        scale = np.broadcast_to(np.asarray(prescribed_scale, dtype=float), (k,))
        t0 = time.perf_counter()
        F_r = self.reduction.loads(F)
        U_p = np.zeros_like(F_r)
        U_p[self._fixed_r] = self.fixed_values[:, None] * scale[None, :]
        f, u_p = F_r[self._local], U_p[self._local]
        b = f - self._times_K(u_p)
        b[self._fixed_local] = 0.0
        x = self.factor.solve(b).reshape(len(b), k)
        x[self._fixed_local] = 0.0  # decoupled rows with zero load: zero to round-off, now exactly
        x += u_p
        U_r = self._gather(x)
        R_r = self._gather(self._times_K(x) - f)
        reactions = np.zeros_like(F)
        reactions[self.fixed] = R_r[self._fixed_r]
        U = self.reduction.expand(U_r, F)
        self.timings["solve_s"] = time.perf_counter() - t0
        return U, reactions
