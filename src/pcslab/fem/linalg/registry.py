"""The one registry of factorisations: a backend by name, ``factor(K).solve(b)`` whatever it is.

Two kinds of matrix are factorised:

- ``spd``: symmetric positive definite stiffness matrices of linear solves,
  :func:`factorize` ``(K, backend) -> object with solve(b)``, factorised once, solved many times;
- ``general``: tangents of large-displacement solves (possibly indefinite, slightly unsymmetric),
  :func:`general_factorizer` ``(backend) -> object with factor(K) -> solve``, which keeps the
  symbolic analysis of a sparsity pattern from one tangent to the next.

``auto`` tries the backends in ``AUTO_ORDER``: PARDISO where MKL loads (x86-64), then CHOLMOD
(SPD only), then SuperLU, which works wherever scipy does. A new backend (an iterative or a
distributed solver) is one module and a :func:`register_backend` call.
"""

from __future__ import annotations

import logging

import scipy.sparse as sp

from pcslab.errors import InputError

log = logging.getLogger(__name__)

#: name -> {"spd": class(K) with solve(b), "general": class() with factor(K) and reset()}
BACKENDS: dict[str, dict] = {}
AUTO_ORDER = ["pardiso", "cholmod", "splu"]


def register_backend(name: str, spd=None, general=None, auto_position: int | None = None) -> None:
    """Make ``name`` selectable (``backend=name``, ``--solver name``): ``spd`` a class built from
    an SPD matrix with ``solve(b)``, ``general`` a class with ``factor(K) -> solve`` and ``reset()``.
    ``auto_position`` puts it into the order ``auto`` tries."""
    BACKENDS[name] = {"spd": spd, "general": general}
    if auto_position is not None and name not in AUTO_ORDER:
        AUTO_ORDER.insert(auto_position, name)


def _pardiso_spd(K):
    from pcslab.fem.linalg.pardiso import PardisoFactor

    return PardisoFactor(K)


def _pardiso_general(symmetric=False):
    from pcslab.fem.linalg.pardiso import PardisoLU

    return PardisoLU(symmetric=symmetric)


def _cholmod_spd(K):
    from pcslab.fem.linalg.cholmod import CholmodFactor

    return CholmodFactor(K)


def _splu_spd(K):
    from pcslab.fem.linalg.superlu import SpluFactor

    return SpluFactor(K)


def _amg_spd(K, near_null=None):
    from pcslab.fem.linalg.amg import AMGSolver

    return AMGSolver(K, near_null)


def _petsc_spd(K, near_null=None):
    from pcslab.fem.linalg.petsc import PetscSolver

    # the rigid-body modes themselves (a NodalNearNull carries them with the node layout)
    return PetscSolver(K, getattr(near_null, "modes", near_null))


def _splu_general(symmetric=False):  # LU whatever the matrix: symmetric or not
    from pcslab.fem.linalg.superlu import SuperLU

    return SuperLU()


register_backend("pardiso", spd=_pardiso_spd, general=_pardiso_general)
register_backend("cholmod", spd=_cholmod_spd)
register_backend("splu", spd=_splu_spd, general=_splu_general)
register_backend("amg", spd=_amg_spd)  # iterative; not in AUTO_ORDER: chosen by name
register_backend("petsc", spd=_petsc_spd)  # iterative, PETSc's CG + GAMG; chosen by name

#: backends that use a near-null space (the rigid-body modes) when given one
NEAR_NULL_BACKENDS = {"amg", "petsc"}


class EmptyFactor:
    """Nothing to solve: every dof is prescribed."""

    name = "empty"

    def solve(self, b):
        import numpy as np

        return np.zeros_like(b, dtype=np.float64)


def _candidates(backend: str, kind: str) -> list:
    if backend != "auto" and backend not in BACKENDS:
        raise InputError(f"unknown solver backend {backend!r}; choose one of {['auto', 'direct', *BACKENDS]}")
    names = AUTO_ORDER if backend == "auto" else [backend]
    out = [(n, BACKENDS[n][kind]) for n in names if n in BACKENDS and BACKENDS[n][kind] is not None]
    if not out:
        raise InputError(f"solver backend {backend!r} cannot factorise {kind} matrices")
    return out


def _first_that_loads(backend: str, kind: str, build):
    candidates = _candidates(backend, kind)
    for i, (name, make) in enumerate(candidates):
        try:
            return build(make)
        except (ImportError, OSError) as e:  # package missing, or MKL not loadable on this platform
            if i == len(candidates) - 1:
                raise
            log.info("%s not available (%s); trying the next backend", name, e)


def factorize(K: sp.spmatrix, backend: str = "auto", near_null=None):
    """Factor the SPD matrix ``K`` with the named backend (``auto``: pardiso, cholmod, splu;
    ``direct``: the same; ``amg``, ``petsc``: the iterative solvers, given the ``near_null`` space)."""
    if K.shape[0] == 0:
        return EmptyFactor()
    backend = "auto" if backend == "direct" else backend
    if backend in NEAR_NULL_BACKENDS:
        return _first_that_loads(backend, "spd", lambda make: make(K, near_null=near_null))
    return _first_that_loads(backend, "spd", lambda make: make(K))


def before_retry(solver) -> None:
    """A failed step is retried: the factoriser's ``retry()`` (what it must redo for new values),
    or, for a backend without one, its ``reset()``."""
    getattr(solver, "retry", solver.reset)()


def general_factorizer(backend: str = "auto", symmetric: bool = False):
    """A factoriser of general tangents: ``.factor(K) -> solve``, ``.reset()``; it reuses the
    analysis of a sparsity pattern (``auto``: pardiso, then splu). ``symmetric``: the tangents are
    symmetric at equilibrium, and a backend may factorise their symmetric part (PARDISO's LDL^T)."""
    return _first_that_loads(backend, "general", lambda make: make(**_symmetric_if_taken(make, symmetric)))


def _symmetric_if_taken(make, symmetric: bool) -> dict:
    """``{"symmetric": ...}`` for a general backend that takes it (a registered one need not)."""
    import inspect

    try:
        return {"symmetric": symmetric} if "symmetric" in inspect.signature(make).parameters else {}
    except (TypeError, ValueError):  # no signature to read
        return {}
