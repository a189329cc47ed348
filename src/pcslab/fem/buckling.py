"""Linear buckling analysis: critical load factors and mode shapes of a supported lattice.

The reference loads (and prescribed displacements) are solved linearly; the element forces of
that solution give the geometric stiffness ``K_sigma`` at the undeformed state (the corotational
element's, :func:`pcslab.fem.corotational.geometric_stiffness`). The critical load factors are
the ``lam`` with ``(K + lam K_sigma) phi = 0``, found as the largest ``mu = 1/lam`` of
``-K_sigma phi = mu K phi`` (ARPACK through scipy, ``K`` positive definite on the free dofs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from pcslab.errors import ModelError
from pcslab.fem.assembly import SparsityPattern, stiffness_matrix
from pcslab.fem.constraints import Constraints
from pcslab.fem.corotational import CorotationalElements, geometric_stiffness, kinematics, transformation
from pcslab.fem.dofs import element_dofs
from pcslab.fem.linear import LinearSystem


@dataclass(frozen=True)
class BucklingResult:
    """Critical load factors ``(k,)`` (ascending, positive) and modes ``(n_dofs, k)``."""

    load_factors: np.ndarray
    modes: np.ndarray
    reference: object  # the linear Solution under the reference loading


def geometric_stiffness_matrix(model, u: np.ndarray) -> sp.csr_matrix:
    """``K_sigma`` at the undeformed state for the element forces of displacements ``u``."""
    ref = CorotationalElements.from_properties(model.elements, model.properties)
    el = model.elements
    X = model.nodes
    eye = np.broadcast_to(np.eye(3), (len(el), 3, 3))
    x1, x2 = X[el[:, 0]], X[el[:, 1]]
    Rg1, Rg2 = eye @ ref.R0, eye @ ref.R0
    kin = kinematics(x1, x2, Rg1, Rg2, ref.l0)
    B = transformation(kin)
    d_l = np.einsum("eij,ej->ei", B, u[element_dofs(el)])  # linearised local deformations
    f_l = np.einsum("eij,ej->ei", ref.K_l, d_l)
    k_sigma = geometric_stiffness(kin, f_l)
    k_sigma = 0.5 * (k_sigma + np.transpose(k_sigma, (0, 2, 1)))  # symmetric at equilibrium
    return SparsityPattern(el, model.n_dofs).matrix(k_sigma)


def linear_buckling(model, constraints: Constraints, loads=None, modes: int = 4, tol: float = 0.0) -> BucklingResult:
    """The ``modes`` lowest critical load factors of the reference ``loads`` / prescribed values
    (``tol``: ARPACK's relative accuracy, 0 = machine precision)."""
    from scipy.sparse.linalg import eigsh

    system = LinearSystem(model, constraints, condense=False)
    reference = system.solve(loads)
    K = stiffness_matrix(model)
    Ks = geometric_stiffness_matrix(model, reference.u)
    mask = np.ones(model.n_dofs, dtype=bool)
    mask[system.fixed] = False
    free = np.flatnonzero(mask)
    Kf = K[free][:, free].tocsc()
    Ksf = (-Ks[free][:, free]).tocsc()
    k = min(modes, len(free) - 2)
    if k < 1:
        raise ModelError("too few free dofs for a buckling analysis")
    # ARPACK starts from a random vector of its own unless given one: a seeded start makes the
    # critical load factors, and the crush steps placed by them, the same from run to run
    v0 = np.random.default_rng(0).standard_normal(len(free))
    mu, vec = eigsh(Ksf, k=k, M=Kf, which="LA", tol=tol, v0=v0)
    positive = mu > 1e-12 * np.abs(mu).max()
    if not positive.any():
        raise ModelError("no buckling under this loading: the reference load stiffens the structure")
    lam = 1.0 / mu[positive]
    order = np.argsort(lam)
    full = np.zeros((model.n_dofs, int(positive.sum())))
    full[free] = vec[:, positive][:, order]
    return BucklingResult(load_factors=lam[order], modes=full, reference=reference)
