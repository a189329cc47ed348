"""The extension examples of docs/conventions.md work as written: a factorisation backend and a
residual contribution are one class and a registration (the unit cell is tests/test_lattice.py)."""

import numpy as np
import scipy.sparse as sp

import pcslab as pl
from pcslab.fem.linalg import BACKENDS, register_backend


class JacobiCG:
    name = "jacobi-cg"

    def __init__(self, K):
        import scipy.sparse.linalg as sla

        self.K, self.M = K, sla.LinearOperator(K.shape, matvec=lambda x: x / K.diagonal())

    def solve(self, b):
        import scipy.sparse.linalg as sla

        x, info = sla.cg(self.K, b, M=self.M, rtol=1e-12, maxiter=100_000)
        assert info == 0
        return x


class Spring:
    def __init__(self, dof, k, n_dofs):
        self.dof, self.k, self.n = dof, k, n_dofs

    def residual(self, U, Rn, lam):
        node, k = divmod(self.dof, 6)
        r = np.zeros(self.n)
        r[self.dof] = self.k * U[node, k]
        return r

    def tangent(self, U, Rn, lam):
        return sp.csr_matrix(([self.k], ([self.dof], [self.dof])), shape=(self.n, self.n))


def test_a_registered_backend_solves_like_the_direct_one():
    model = pl.Model(pl.mesh_lattice(pl.kelvin_lattice(150.0, 2), 2), pl.CircularSection(3.0), pl.LinearElastic(5.0))
    bottom, top = pl.face(model.mesh, "y_min"), pl.face(model.mesh, "y_max")
    bc = pl.Constraints().fix(bottom).prescribe(top, "uy", -1.0)
    register_backend("jacobi-cg", spd=JacobiCG)
    try:
        system = pl.LinearSystem(model, bc, backend="jacobi-cg")
        assert system.factor.name == "jacobi-cg"  # the registered class did the solving
        iterative = system.solve()
    finally:
        BACKENDS.pop("jacobi-cg")
    direct = pl.LinearSystem(model, bc).solve()
    # the same linear system; CG to a 1e-12 residual agrees with the factorisation to ~1e-8
    np.testing.assert_allclose(iterative.u, direct.u, rtol=0, atol=1e-7 * np.abs(direct.u).max())


def test_a_spring_contribution_is_a_spring():
    # an axial bar (EA/L) with a spring k to ground at its free end, end force F: the end moves
    # F / (EA/L + k), two springs in parallel on one dof (closed form; the corotational bar's
    # axial law is linear in its length change, so the answer is exact)
    L, D, E = 50.0, 3.0, 5.0
    lat = pl.custom_lattice([[0, 0, 0], [L, 0, 0]], [[0, 1]])
    m = pl.Model(pl.mesh_lattice(lat, 1), pl.CircularSection(D), pl.LinearElastic(E), beam="euler-bernoulli")
    EA_L = E * np.pi * D**2 / 4 / L
    k, F = 0.5 * EA_L, 0.01
    n_dofs = 6 * m.n_nodes
    loads = np.zeros(n_dofs)
    loads[6 * 1 + 0] = F
    bc = pl.Constraints().fix([0]).fix([1], ["uy", "uz", "rx", "ry", "rz"])
    p = pl.CorotationalProblem(m, bc, loads, contributions=[Spring(6 * 1 + 0, k, n_dofs)])
    assert p.solve(steps=2).success
    np.testing.assert_allclose(p.U[1, 0], F / (EA_L + k), rtol=1e-6)


def test_amg_backend_agrees_with_the_factorisation():
    # SA-AMG preconditioned CG with the rigid-body modes as near-null space, on the 1/8 corner of
    # a 4^3 Kelvin compression: displacements to 1e-7 of the largest and E* to 1e-7 of PARDISO's
    # (1e-6 asked; measured 1.5e-9: the plate force sums reactions, as accurate as the displacements)
    from pcslab.studies.compression import compression

    model = pl.Model(pl.mesh_lattice(pl.kelvin_lattice(110.0, 4), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28))
    direct = compression(model, "eighth", "rough", steps=2)
    amg = compression(model, "eighth", "rough", steps=2, solver="amg")
    np.testing.assert_allclose(amg.E_star_Pa, direct.E_star_Pa, rtol=1e-7)
    u = direct.solution.u
    np.testing.assert_allclose(amg.solution.u, u, rtol=0, atol=1e-7 * np.abs(u).max())
    small = pl.Model(pl.mesh_lattice(pl.kelvin_lattice(110.0, 2), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28))
    system = pl.LinearSystem(
        small,
        pl.Constraints().fix(pl.face(small.mesh, "y_min")).prescribe(pl.face(small.mesh, "y_max"), "uy", -1.0),
        backend="amg",
    )
    system.solve()
    report = system.solver_summary()
    assert report["solver_used"] == "amg" and 0 < report["solver_iterations"] < 2000
    assert report["solver_relative_residual"] <= 10 * report["solver_tolerance"]
