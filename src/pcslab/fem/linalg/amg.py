"""Conjugate gradients preconditioned by smoothed-aggregation algebraic multigrid.

For lattices too large to factorise: memory and time grow about linearly with the unknowns. The
system is scaled symmetrically, ``A = D^-1/2 K D^-1/2``, which puts translations (uN/um) and
rotations (uN um/rad) on one scale; the near-null space, the six rigid-body modes of every node
(rotations included; Vanek, Mandel & Brezina 1996), is scaled the other way, ``D^1/2 B``. Given
the node layout (:class:`~pcslab.fem.linalg.nodal.NodalNearNull`) whole nodes are aggregated; the
hierarchy and its cycle are :mod:`.multigrid`, CG is :mod:`.krylov`. One hierarchy serves every
right-hand side, and right-hand sides that are combinations of others are not solved again.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import scipy.sparse as sp

from pcslab.errors import ModelError
from pcslab.fem.linalg.krylov import independent_columns, pcg
from pcslab.fem.linalg.multigrid import MultigridSettings, VCycle, build_hierarchy
from pcslab.fem.linalg.nodal import NodalNearNull

log = logging.getLogger(__name__)

#: relative residual of each solve: displacements then agree with a factorisation to ~1e-8
#: (largest nodal displacement) and E* to ~1e-14 (docs/benchmarks.md, "AMG tuning")
TOLERANCE = 1e-10
MAX_ITERATIONS = 2000


class AMGSolver:
    """SA-AMG preconditioned CG for an SPD ``K``.

    ``near_null``: a :class:`NodalNearNull` (nodes aggregated whole, the default of
    :class:`~pcslab.fem.linear.LinearSystem`), an ``(n, m)`` array of modes (dofs aggregated one
    by one), or None (the constant vector).
    """

    name = "amg"

    def __init__(
        self, K: sp.spmatrix, near_null=None, tolerance: float = TOLERANCE, settings: MultigridSettings | None = None
    ):
        t0 = time.perf_counter()
        self.settings = settings or MultigridSettings()
        K = sp.csr_matrix(K)
        d = K.diagonal()
        if np.any(d <= 0):
            raise ModelError("the stiffness matrix has a non-positive diagonal: it is not positive definite")
        self.scale = 1.0 / np.sqrt(d)
        S = sp.diags(self.scale)
        A = (S @ K @ S).tocsr()
        self.layout = near_null if isinstance(near_null, NodalNearNull) else None
        if self.layout is not None:
            B = self.layout.pad_vectors(near_null.modes / self.scale[:, None])
            A = self.layout.pad_matrix(A)
            H = sp.bsr_matrix(A, blocksize=(6, 6))
        else:
            B = None if near_null is None else np.asarray(near_null, float) / self.scale[:, None]
            H = A
        A.eliminate_zeros()
        self.A = A
        hierarchy = build_hierarchy(H, B, self.settings)
        self.cycle = VCycle(hierarchy, self.settings)
        del hierarchy, H
        self.tolerance = tolerance
        self.iterations: list[int] = []
        self.residuals: list[float] = []
        self.setup_s = time.perf_counter() - t0
        self.solve_s = 0.0
        log.info(
            "AMG hierarchy: %s unknowns per level, operator complexity %.2f, built in %.2f s",
            self.cycle.sizes,
            self.cycle.operator_complexity,
            self.setup_s,
        )

    def _solve_scaled(self, b: np.ndarray) -> np.ndarray:
        if self.layout is not None:
            b = self.layout.pad_vectors(b)
        result = pcg(self.A, b, self.cycle, self.tolerance, MAX_ITERATIONS)
        if result.relative_residual > 10 * self.tolerance:
            raise ModelError(
                f"AMG-preconditioned CG did not converge: relative residual "
                f"{result.relative_residual:.2e} after {result.iterations} iterations (tolerance "
                f"{self.tolerance:g}); use a direct solver"
            )
        self.iterations.append(result.iterations)
        return result.x if self.layout is None else result.x[self.layout.free]

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``K^-1 b`` for ``b (n,)`` or ``(n, k)``: one CG solve per independent column."""
        t0 = time.perf_counter()
        b = np.asarray(b, dtype=np.float64)
        one = b.ndim == 1
        bs = self.scale[:, None] * b.reshape(len(b), -1)
        basis, coefficients = independent_columns(bs)
        y = (
            np.column_stack([self._solve_scaled(basis[:, j]) for j in range(basis.shape[1])])
            if len(coefficients)
            else np.zeros((len(b), 0))
        )
        xs = y @ coefficients
        norms = np.linalg.norm(bs, axis=0)
        residual = np.linalg.norm(bs - self._free_matvec(xs), axis=0)
        self.residuals.extend((residual[norms > 0] / norms[norms > 0]).tolist())
        x = self.scale[:, None] * xs
        self.solve_s += time.perf_counter() - t0
        return x[:, 0] if one else x

    def precondition(self, r: np.ndarray) -> np.ndarray:
        """One V-cycle on the unscaled free unknowns ``r (n,)``: about ``K^-1 r``."""
        b = self.scale * r
        if self.layout is not None:
            b = self.layout.pad_vectors(b)
        z = self.cycle(b)
        return self.scale * (z if self.layout is None else z[self.layout.free])

    def _free_matvec(self, x: np.ndarray) -> np.ndarray:
        if self.layout is None:
            return self.A @ x
        return (self.A @ self.layout.pad_vectors(x))[self.layout.free]

    def summary(self) -> dict:
        """What the solves took: iterations (max), the largest relative residual, the hierarchy."""
        return {
            "solver_used": "amg",
            "solver_tolerance": self.tolerance,
            "solver_iterations": int(max(self.iterations, default=0)),
            "solver_solves": len(self.iterations),
            "solver_relative_residual": float(max(self.residuals, default=0.0)),
            "amg_levels": len(self.cycle.sizes),
            "amg_operator_complexity": round(self.cycle.operator_complexity, 3),
            "amg_setup_s": round(self.setup_s, 3),
            "amg_solve_s": round(self.solve_s, 3),
        }
