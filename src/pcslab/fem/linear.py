"""Linear static analysis: check supports, reduce exactly, factor once, solve many load cases.

With constrained dofs ``p`` (values ``u_p``) and free dofs ``f`` of the reduced system::

    K_ff u_f = f_f - K_fp u_p,        reactions r_p = K_pf u_f + K_pp u_p - f_p

Strut-interior nodes without supports are condensed out first (:mod:`pcslab.fem.condense`),
which is exact; ``condense=False`` solves the fully meshed system instead.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import scipy.sparse as sp

from pcslab.errors import InputError
from pcslab.fem.checks import check_supports
from pcslab.fem.condense import reduction
from pcslab.fem.constraints import Constraints, Loads
from pcslab.fem.linalg import factorize
from pcslab.fem.solution import Solution

log = logging.getLogger(__name__)


def checked_supports(model, constraints: Constraints) -> tuple[np.ndarray, np.ndarray]:
    """The constrained dofs of ``model`` and their values, once the supports are known to hold
    every rigid-body mode (:func:`~pcslab.fem.checks.check_supports`)."""
    fixed, values = constraints.resolved(model.n_dofs)
    check_supports(model.nodes, model.elements, fixed)
    return fixed, values


class LinearSystem:
    """A supported model, factorised once; :meth:`solve_many` takes any number of load cases.

    Parameters
    ----------
    model : Model
    constraints : Constraints
        Fixed and prescribed dofs. Rigid-body modes they leave free raise
        :class:`~pcslab.errors.ModelError` before anything is factorised.
    backend : {"auto", "direct", "pardiso", "cholmod", "splu", "amg", "petsc"} or a registered name
        The solver (:mod:`pcslab.fem.linalg`); ``auto`` and ``direct`` try pardiso, cholmod,
        splu; ``amg`` is conjugate gradients with smoothed-aggregation multigrid, ``petsc`` CG
        with PETSc's GAMG on ``K_ff`` (:func:`linear_system` gives the distributed solve).
    condense : bool
        Condense unsupported strut-interior nodes exactly (default).
    """

    def __init__(self, model, constraints: Constraints, backend: str = "auto", condense: bool = True):
        self.model = model
        t0 = time.perf_counter()
        self.fixed, self.fixed_values = checked_supports(model, constraints)
        t1 = time.perf_counter()
        self.timings: dict[str, float] = {"check_s": t1 - t0}
        self.reduction = reduction(model, self.fixed, condense)
        # the reduced matrix is sliced into its free and constrained parts and then let go, so
        # that no more than two copies of it live at once (7 M unknowns: 5 GB each)
        K, self.reduction.K = self.reduction.K, None
        n = self.n_reduced = K.shape[0]
        self._fixed_r = self.reduction.dofs(self.fixed)
        free_mask = np.ones(n, dtype=bool)
        free_mask[self._fixed_r] = False
        self._free_r = np.flatnonzero(free_mask)
        self.K_p = K[self._fixed_r]
        K_f = K[self._free_r]
        del K
        self.K_ff = K_f[:, self._free_r]
        self.K_fp = K_f[:, self._fixed_r]
        del K_f
        t2 = time.perf_counter()
        self.factor = factorize(self.K_ff, backend, near_null=self._near_null(backend))
        t3 = time.perf_counter()
        self.timings.update(assembly_s=t2 - t1, factor_s=t3 - t2)
        log.debug(
            "linear system: %d free dofs of %d, %d nonzeros, %s",
            len(self._free_r),
            model.n_dofs,
            self.K_ff.nnz,
            self.factor.name,
        )

    def _near_null(self, backend: str):
        """The rigid-body modes of the retained nodes on the free dofs, with the node layout,
        for iterative backends (:class:`~pcslab.fem.linalg.nodal.NodalNearNull`)."""
        from pcslab.fem.linalg.nodal import nodal_near_null
        from pcslab.fem.linalg.registry import NEAR_NULL_BACKENDS

        if backend not in NEAR_NULL_BACKENDS:
            return None
        return nodal_near_null(self.model.nodes[self.reduction.retained], self._free_r)

    def solver_summary(self) -> dict:
        """Which solver ran, and for an iterative one its tolerance, iterations and residual."""
        summary = getattr(self.factor, "summary", None)
        return summary() if summary else {"solver_used": self.factor.name}

    @property
    def n_free(self) -> int:
        """Unknowns in the factorised (reduced) system."""
        return len(self._free_r)

    def load_matrix(self, loads) -> np.ndarray:
        """``Loads``, ``(n_dofs,)`` or ``(n_dofs, k)`` -> ``(n_dofs, k)`` float array."""
        if isinstance(loads, Loads):
            loads = loads.vector(self.model.n_dofs)
        f = np.asarray(loads, dtype=float)
        f = f.reshape(-1, 1) if f.ndim == 1 else f
        if f.shape[0] != self.model.n_dofs:
            raise InputError(f"load vector has {f.shape[0]} rows; the model has {self.model.n_dofs} dofs")
        return f

    def solve_many(self, loads, prescribed_scale=1.0) -> tuple[np.ndarray, np.ndarray]:
        """Displacements and reactions, each ``(n_dofs, k)``, for ``k`` load cases.

        ``prescribed_scale`` (scalar or ``(k,)``) scales the prescribed displacements per case.
        """
        F = self.load_matrix(loads)
        k = F.shape[1]
        scale = np.broadcast_to(np.asarray(prescribed_scale, dtype=float), (k,))
        u_p = self.fixed_values[:, None] * scale[None, :]
        t0 = time.perf_counter()
        F_r = self.reduction.loads(F)
        rhs = F_r[self._free_r] - self.K_fp @ u_p
        u_f = self.factor.solve(np.ascontiguousarray(rhs)).reshape(len(self._free_r), k)
        U, reactions = self._completed(u_f, u_p, F, F_r)
        self.timings["solve_s"] = time.perf_counter() - t0
        return U, reactions

    def _completed(self, u_f, u_p, F, F_r) -> tuple[np.ndarray, np.ndarray]:
        """Free unknowns ``(n_free, k)`` -> displacements and reactions of the whole model."""
        U_r = np.zeros_like(F_r)
        U_r[self._free_r] = u_f
        U_r[self._fixed_r] = u_p
        reactions = np.zeros_like(F)
        reactions[self.fixed] = self.K_p @ U_r - F_r[self._fixed_r]
        return self.reduction.expand(U_r, F), reactions

    # -- the free unknowns themselves, for solvers that iterate on them (plate friction) --

    def free_positions(self, dofs) -> np.ndarray:
        """Where full-model ``dofs`` (on retained nodes) sit among the free unknowns; -1 for
        constrained ones."""
        position = np.full(self.n_reduced, -1)
        position[self._free_r] = np.arange(len(self._free_r))
        return position[self.reduction.dofs(np.asarray(dofs))]

    def free_part(self, U: np.ndarray) -> np.ndarray:
        """The free unknowns of full-model displacements ``U (n_dofs,)``."""
        return U.reshape(-1, 6)[self.reduction.retained].ravel()[self._free_r]

    def prescribed_rhs(self, prescribed_scale: float = 1.0) -> np.ndarray:
        """``-K_fp u_p``: the free unknowns' right-hand side of the prescribed displacements."""
        return -(self.K_fp @ (prescribed_scale * self.fixed_values))

    def reaction_map(self, dofs, prescribed_scale: float = 1.0) -> tuple[sp.csr_matrix, np.ndarray]:
        """The reactions of constrained ``dofs`` as ``rows @ u_f + offset`` (no loads on them):
        ``rows`` of ``K_pf``, ``offset = K_pp u_p``."""
        position = np.full(self.n_reduced, -1)
        position[self._fixed_r] = np.arange(len(self._fixed_r))
        rows = position[self.reduction.dofs(np.asarray(dofs))]
        if np.any(rows < 0):
            raise InputError("reaction_map: the dofs must be constrained")
        K_rows = self.K_p[rows]
        return K_rows[:, self._free_r], K_rows[:, self._fixed_r] @ (prescribed_scale * self.fixed_values)

    def complete(self, u_f: np.ndarray, prescribed_scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """Displacements and reactions ``(n_dofs,)`` of the free unknowns ``u_f`` (no loads
        but those on the free unknowns that ``u_f`` balances)."""
        F = np.zeros((self.model.n_dofs, 1))
        U, R = self._completed(u_f[:, None], prescribed_scale * self.fixed_values[:, None], F, self.reduction.loads(F))
        return U[:, 0], R[:, 0]

    def preconditioner(self):
        """``r -> z``, about ``K_ff^-1 r``: one multigrid cycle for AMG, the factorisation's solve
        for a direct solver."""
        cycle = getattr(self.factor, "precondition", None)
        return cycle if cycle is not None else self.factor.solve

    def flexibility(self, loaded, displaced, reacting, chunk: int = 256) -> tuple[np.ndarray, np.ndarray]:
        """Responses to unit forces on the free dofs ``loaded`` (of retained nodes), the prescribed
        displacements held at zero: the displacements of the free dofs ``displaced`` and the
        reactions of the constrained dofs ``reacting``, ``(len(displaced), len(loaded))`` and
        ``(len(reacting), len(loaded))``. Solved ``chunk`` load cases at a time on the reduced
        system, nothing expanded to the full model (a flexibility matrix, e.g. of plate nodes)."""
        free_pos = np.full(self.n_reduced, -1)
        free_pos[self._free_r] = np.arange(len(self._free_r))
        fixed_pos = np.full(self.n_reduced, -1)
        fixed_pos[self._fixed_r] = np.arange(len(self._fixed_r))
        load = free_pos[self.reduction.dofs(np.asarray(loaded))]
        shown = free_pos[self.reduction.dofs(np.asarray(displaced))]
        react = fixed_pos[self.reduction.dofs(np.asarray(reacting))]
        if np.any(load < 0) or np.any(shown < 0) or np.any(react < 0):
            raise InputError("flexibility: loaded and displaced dofs must be free, reacting ones constrained")
        K_pf = self.K_p[react][:, self._free_r]
        W = np.empty((len(shown), len(load)))
        N = np.empty((len(react), len(load)))
        for start in range(0, len(load), chunk):
            cols = load[start : start + chunk]
            rhs = np.zeros((len(self._free_r), len(cols)))
            rhs[cols, np.arange(len(cols))] = 1.0
            u_f = self.factor.solve(rhs).reshape(len(self._free_r), len(cols))
            W[:, start : start + len(cols)] = u_f[shown]
            N[:, start : start + len(cols)] = K_pf @ u_f
        return W, N

    def solve(self, loads=None, prescribed_scale: float = 1.0) -> Solution:
        """Solve one load case (default: no loads, only the prescribed displacements)."""
        F = self.load_matrix(np.zeros(self.model.n_dofs) if loads is None else loads)
        if F.shape[1] != 1:
            raise InputError("solve() takes one load case; use solve_many() for several")
        U, R = self.solve_many(F, prescribed_scale)
        return Solution(model=self.model, u=U[:, 0], f=F[:, 0], r=R[:, 0])

    def solutions(self, loads, prescribed_scale=1.0) -> list[Solution]:
        """:meth:`solve_many` wrapped as one :class:`Solution` per load case."""
        F = self.load_matrix(loads)
        U, R = self.solve_many(F, prescribed_scale)
        return [Solution(model=self.model, u=U[:, j], f=F[:, j], r=R[:, j]) for j in range(F.shape[1])]


def linear_system(model, constraints: Constraints, backend: str = "auto", condense: bool = True) -> LinearSystem:
    """A :class:`LinearSystem`; for ``backend="petsc"`` the distributed one
    (:class:`pcslab.fem.distributed.DistributedSystem`: each MPI rank assembles its own rows)."""
    if not (hasattr(model, "n_dofs") and hasattr(model, "properties")):
        raise InputError(
            f"a linear solve takes a Model (pcslab.Model(mesh, section, material)), got {type(model).__name__}"
        )
    if not isinstance(constraints, Constraints):
        raise InputError(f"a linear solve takes Constraints as its supports, got {type(constraints).__name__}")
    if backend == "petsc":
        from pcslab.fem.distributed import DistributedSystem

        return DistributedSystem(model, constraints, condense)
    return LinearSystem(model, constraints, backend, condense)


def solve_linear(model, constraints: Constraints, loads=None, backend: str = "auto", condense: bool = True) -> Solution:
    """Check, reduce, factor and solve one load case."""
    return linear_system(model, constraints, backend, condense).solve(loads)
