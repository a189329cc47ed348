"""Conjugate gradients preconditioned by PETSc's algebraic multigrid (GAMG), on one or many ranks.

For lattices beyond one machine's memory: PETSc (Balay et al., petsc.org) holds each MPI rank's
rows of the matrix, and GAMG (smoothed aggregation, Adams et al. 2004) builds the hierarchy in
parallel. Aggregation needs the near-null space, the six rigid-body motions of every node:

- with the matrix's block size 6 (ux uy uz rx ry rz per node), ``PCSetCoordinates`` with the
  nodes' 3-D coordinates makes GAMG build them itself, rotation dofs included (PETSc 3.26,
  ``src/ksp/pc/impls/gamg/agg.c``; ``MatNullSpaceCreateRigidBody`` assumes block size 3);
- or they are given explicitly (:func:`pcslab.fem.checks.rigid_body_modes`) with
  ``MatSetNearNullSpace``, which is what a matrix without node blocks (``K_ff``) can have.

Many right-hand sides share the hierarchy, and CG runs only for an orthonormal basis of their
span: a compression's strain levels are multiples of one load, so they take one solve.

``OPTIONS`` are the defaults (measured in docs/benchmarks.md); any PETSc option given as
``PETSC_OPTIONS="-pcslab_<option> value"`` overrides them.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from pcslab.errors import InputError, ModelError
from pcslab.mpi import INSTALL_HINT

#: relative residual ||b - A x|| / ||b|| of each solve (as ``amg``): ~1e-8 against a factorisation
TOLERANCE = 1e-10
MAX_ITERATIONS = 5000
PREFIX = "pcslab_"
#: CG on the true residual; GAMG with a symmetric SOR smoother (fewest iterations and least time
#: on the Kelvin blocks of docs/benchmarks.md)
OPTIONS = {
    "ksp_type": "cg",
    "ksp_norm_type": "unpreconditioned",
    "pc_type": "gamg",
    "pc_gamg_type": "agg",
    "mg_levels_ksp_type": "richardson",
    "mg_levels_pc_type": "sor",
}


def petsc():
    """petsc4py's ``PETSc`` module, or an :class:`InputError` saying how to install it."""
    try:
        import petsc4py
    except ImportError:
        raise InputError(f"solver 'petsc' needs petsc4py, which is not installed; {INSTALL_HINT}") from None
    petsc4py.init([])  # PETSc reads PETSC_OPTIONS from the environment, never pcslab's arguments
    from petsc4py import PETSc

    return PETSc


def span(B: np.ndarray, dot) -> tuple[np.ndarray, np.ndarray]:
    """``B = Q R`` with orthonormal ``Q (n, r)``, ``r <= k`` columns of ``B (n, k)`` kept.

    Classical Gram-Schmidt twice (Giraud et al. 2005), accurate to round-off; ``dot(X, Y)`` is
    ``X^T Y`` summed over the ranks holding rows of ``B``. A column within 1e-12 of the span of
    the earlier ones adds no direction.
    """
    n, k = B.shape
    Q, R = np.zeros((n, 0)), np.zeros((0, k))
    for j in range(k):  # over right-hand sides, a handful
        v, h = B[:, j].copy(), np.zeros(Q.shape[1])
        for _ in range(2):
            c = dot(Q, v)
            v -= Q @ c
            h += c
        norm, total = np.sqrt(dot(v, v)), np.sqrt(dot(B[:, j], B[:, j]))
        R[:, j] = h
        if norm > 1e-12 * total:
            Q = np.column_stack([Q, v / norm])
            R = np.vstack([R, np.zeros(k)])
            R[-1, j] = norm
    return Q, R


def _reason_names(PETSc) -> dict:
    reasons = PETSc.KSP.ConvergedReason
    return {getattr(reasons, a): a for a in dir(reasons) if not a.startswith("_")}


class GamgCG:
    """CG + GAMG for the SPD PETSc matrix ``A``: the hierarchy built once, any number of solves.

    ``coordinates (n_local_nodes, 3)``: GAMG builds the rigid-body modes (``A``'s block size 6);
    ``modes (n_local_rows, m)``: an explicit near-null space. Arrays hold this rank's rows.
    """

    name = "petsc"

    def __init__(
        self, A, coordinates: np.ndarray | None = None, modes: np.ndarray | None = None, tolerance: float = TOLERANCE
    ):
        PETSc = petsc()
        self.PETSc, self.A, self.tolerance = PETSc, A, tolerance
        self.mpi = A.getComm().tompi4py() if A.getComm().getSize() > 1 else None
        options = PETSc.Options(PREFIX)
        for key, value in OPTIONS.items():
            if not options.hasName(key):  # PETSC_OPTIONS given by the user win
                options[key] = value
        if modes is not None:
            A.setNearNullSpace(self.null_space(modes))
        ksp = PETSc.KSP().create(comm=A.getComm())
        ksp.setOptionsPrefix(PREFIX)
        ksp.setOperators(A)
        ksp.setTolerances(rtol=tolerance, atol=0.0, max_it=MAX_ITERATIONS)
        ksp.setFromOptions()
        self.tolerance = ksp.getTolerances()[0]  # -pcslab_ksp_rtol may have changed it
        if coordinates is not None:
            ksp.getPC().setCoordinates(np.ascontiguousarray(coordinates, dtype=PETSc.RealType))
        ksp.setUp()
        self.ksp = ksp
        self.near_null = "coordinates" if coordinates is not None else "modes" if modes is not None else "none"
        self.iterations: list[int] = []
        self.residuals: list[float] = []

    def dot(self, X: np.ndarray, Y: np.ndarray):
        local = X.T @ Y
        return local if self.mpi is None else self.mpi.allreduce(local)

    def null_space(self, modes: np.ndarray):
        """The near-null space of ``modes``' span, orthonormalised over all ranks."""
        Q, _ = span(np.asarray(modes, float), self.dot)
        vectors = []
        for j in range(Q.shape[1]):
            v = self.A.createVecLeft()
            v.setArray(Q[:, j])
            vectors.append(v)
        return self.PETSc.NullSpace().create(constant=False, vectors=vectors, comm=self.A.getComm())

    def _solve_one(self, q: np.ndarray) -> np.ndarray:
        x, b = self.A.createVecs()
        b.setArray(q)
        self.ksp.solve(b, x)
        reason = self.ksp.getConvergedReason()
        r = b.duplicate()
        self.A.mult(x, r)
        r.aypx(-1.0, b)  # r = b - A x, the true residual
        relative = r.norm() / b.norm()
        if reason < 0 or relative > 10 * self.tolerance:
            raise ModelError(
                f"GAMG-preconditioned CG did not converge ({_reason_names(self.PETSc).get(reason, reason)}): "
                f"relative residual {relative:.2e} after {self.ksp.getIterationNumber()} iterations "
                f"(tolerance {self.tolerance:g}); use a direct solver"
            )
        self.iterations.append(self.ksp.getIterationNumber())
        self.residuals.append(relative)
        return x.getArray().copy()

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``A^-1 b`` for this rank's rows ``b (n_local,)`` or ``(n_local, k)``."""
        b = np.asarray(b, dtype=np.float64)
        B = b.reshape(len(b), -1)
        Q, R = span(B, self.dot)
        X = (
            np.zeros((len(b), 0))
            if not Q.shape[1]
            else np.column_stack([self._solve_one(Q[:, j]) for j in range(Q.shape[1])])
        )  # one per direction, few
        X = X @ R
        return X[:, 0] if b.ndim == 1 else X

    def summary(self) -> dict:
        """What the solves took: iterations (max) and the largest relative residual."""
        return {
            "solver_used": "petsc",
            "solver_tolerance": self.tolerance,
            "solver_iterations": int(max(self.iterations, default=0)),
            "solver_relative_residual": float(max(self.residuals, default=0.0)),
            "solver_near_null_space": self.near_null,
            "gamg_levels": self.ksp.getPC().getMGLevels(),
            "mpi_ranks": self.A.getComm().getSize(),
        }


def matrix(rows: sp.csr_matrix, n: int, comm, block_size: int = 1):
    """A PETSc AIJ matrix ``(n, n)`` from this rank's consecutive ``rows`` (global columns)."""
    PETSc = petsc()
    rows = sp.csr_matrix(rows)
    rows.sort_indices()
    m = rows.shape[0]
    A = PETSc.Mat().createAIJ(
        size=((m, n), (m, n)),
        bsize=block_size,
        comm=comm,
        csr=(rows.indptr.astype(PETSc.IntType), rows.indices.astype(PETSc.IntType), rows.data),
    )
    A.assemble()
    return A


class PetscSolver(GamgCG):
    """The registry's ``petsc`` backend: an SPD scipy ``K`` on this process, ``near_null (n, m)``
    its near-null space (the rigid-body modes on its dofs). Distributed solves, with each rank's
    rows and node blocks, are :class:`pcslab.fem.distributed.DistributedSystem`."""

    def __init__(self, K: sp.spmatrix, near_null: np.ndarray | None = None, tolerance: float = TOLERANCE):
        PETSc = petsc()
        super().__init__(matrix(K, K.shape[0], PETSc.COMM_SELF), modes=near_null, tolerance=tolerance)
