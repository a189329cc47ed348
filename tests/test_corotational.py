"""Corotational beams: kinematics, consistent tangent, rigid motion, and large-deflection benchmarks."""

import numpy as np
import pytest

import pcslab as pl
from pcslab.fem.beam import global_stiffness
from pcslab.fem.corotational import CorotationalElements, forces_and_tangents
from pcslab.fem.nonlinear import CorotationalProblem
from pcslab.fem.rotations import exp_so3, inverse_spin_jacobian, log_so3
from tests.fem_helpers import line_model

E, NU, D = 5.0, 0.3, 3.0  # the strut of tests.fem_helpers.line_model


def test_rotation_maps(rng):
    theta = rng.normal(size=(200, 3))
    theta *= rng.uniform(0, 3.0, size=(200, 1)) / np.linalg.norm(theta, axis=1)[:, None]
    theta[:3] *= 1e-9
    R = exp_so3(theta)
    np.testing.assert_allclose(R @ np.swapaxes(R, 1, 2), np.broadcast_to(np.eye(3), R.shape), atol=1e-14)
    np.testing.assert_allclose(log_so3(R), theta, rtol=0, atol=1e-13)
    # T_s^-1 against finite differences of log(exp(S(dw)) R)
    t, h = theta[10], 1e-6
    for k in range(3):
        dw = np.zeros(3)
        dw[k] = h
        fd = (log_so3(exp_so3(dw) @ exp_so3(t)) - log_so3(exp_so3(-dw) @ exp_so3(t))) / (2 * h)
        np.testing.assert_allclose(fd, inverse_spin_jacobian(t)[:, k], rtol=0, atol=1e-8)


@pytest.mark.parametrize("beam", ["timoshenko", "euler-bernoulli"])
def test_reference_tangent_is_the_linear_element(beam):
    m = line_model([[0, 0, 0], [30, 10, -5]], beam=beam)
    ref = CorotationalElements.from_properties(m.elements, m.properties)
    f, K, _d_l = forces_and_tangents(ref, m.nodes, np.zeros((2, 3)), np.broadcast_to(np.eye(3), (2, 3, 3)).copy())
    k_lin = global_stiffness(m.properties)[0]
    np.testing.assert_allclose(K[0], k_lin, rtol=0, atol=1e-12 * np.abs(k_lin).max())
    np.testing.assert_allclose(f, 0.0, atol=1e-15)


@pytest.mark.parametrize("beam", ["timoshenko", "euler-bernoulli"])
def test_tangent_against_finite_differences_of_the_internal_force(rng, beam):
    m = line_model([[0, 0, 0], [30, 10, -5]], beam=beam)
    ref = CorotationalElements.from_properties(m.elements, m.properties)
    U, Rn = rng.normal(size=(2, 3)) * 3, exp_so3(rng.normal(size=(2, 3)) * 0.5)
    _, K, _ = forces_and_tangents(ref, m.nodes, U, Rn)
    h, fd = 1e-6, np.zeros((12, 12))
    for j in range(12):
        node, comp = divmod(j, 6)
        f = []
        for s in (1, -1):
            U2, R2 = U.copy(), Rn.copy()
            if comp < 3:
                U2[node, comp] += s * h
            else:
                w = np.zeros(3)
                w[comp - 3] = s * h
                R2[node] = exp_so3(w) @ Rn[node]
            f.append(forces_and_tangents(ref, m.nodes, U2, R2, tangent=False)[0][0])
        fd[:, j] = (f[0] - f[1]) / (2 * h)
    np.testing.assert_allclose(K[0], fd, rtol=0, atol=1e-7 * np.abs(fd).max())


def test_rigid_motion_gives_no_strain(rng):
    lat = pl.kelvin_lattice(100.0, 1)
    m = pl.Model(pl.mesh_lattice(lat, 2), pl.CircularSection(D), pl.LinearElastic(E, NU))
    ref = CorotationalElements.from_properties(m.elements, m.properties)
    Q = exp_so3(np.array([1.1, -0.7, 2.0]))  # a large rotation
    U = m.nodes @ Q.T + [20.0, -5.0, 3.0] - m.nodes
    Rn = np.broadcast_to(Q, (m.n_nodes, 3, 3)).copy()
    f, _, d_l = forces_and_tangents(ref, m.nodes, U, Rn, tangent=False)
    np.testing.assert_allclose(d_l, 0.0, atol=1e-12)
    np.testing.assert_allclose(f, 0.0, atol=1e-12)


def test_small_loads_recover_the_linear_solution(rng):
    mesh = pl.mesh_lattice(pl.kelvin_lattice(100.0, (2, 1, 1)), 2)
    model = pl.Model(mesh, pl.CircularSection(D), pl.LinearElastic(E, NU))
    bc = pl.Constraints().fix(pl.face(mesh, "y_min"))
    F = rng.normal(size=model.n_dofs) * 1e-7
    linear = pl.solve_linear(model, bc, F).u
    p = CorotationalProblem(model, bc, F)
    assert p.solve(steps=1).success
    np.testing.assert_allclose(p.displacement_vector(), linear, rtol=0, atol=1e-5 * np.abs(linear).max())


def test_elastica_under_a_tip_moment_rolls_into_a_circle():
    # cantilever, tip moment M: circular arc of curvature M / EI; M = 2 pi EI / L closes the circle
    L = 100.0
    m = line_model([[0, 0, 0], [L, 0, 0]], divisions=20)
    I = np.pi * D**4 / 64
    M = 2 * np.pi * E * I / L
    for fraction in (0.25, 1.0):
        p = CorotationalProblem(m, pl.Constraints().fix([0]), pl.Loads().force([1], mz=fraction * M).vector(m.n_dofs))
        assert p.solve(steps=10, tolerance=1e-10).success  # tighter than the default: the check is to 1e-9
        k = fraction * M / (E * I)
        tip = p.X[1] + p.U[1]
        np.testing.assert_allclose(tip[:2], [np.sin(k * L) / k, (1 - np.cos(k * L)) / k], rtol=0, atol=1e-3 * L)
        np.testing.assert_allclose(log_so3(p.Rn[1])[2], k * L if fraction < 1 else 0.0, atol=1e-9)


def test_without_strut_contact_newton_takes_its_full_updates(monkeypatch):
    # the elastica rolled into a closed circle (the check above): no line search, so the internal
    # forces are evaluated without their tangent only where Newton expects to have converged, and
    # each such point is where it stopped or where it evaluates the tangent next; the tangent at
    # a converged point is not evaluated where the last residual foretold it, so fewer tangents
    # are evaluated than the factorisations and Newton calls together; the circle is still exact
    from pcslab.fem import paths

    L = 100.0
    m = line_model([[0, 0, 0], [L, 0, 0]], divisions=20)
    M = 2 * np.pi * E * (np.pi * D**4 / 64) / L
    p = CorotationalProblem(m, pl.Constraints().fix([0]), pl.Loads().force([1], mz=M).vector(m.n_dofs))
    internal, factor, newton = p.equations.internal, p.equations.linear_solver.factor, paths.newton
    evaluations, counts = [], {"factorisations": 0, "newton_calls": 0}

    def counted(U, Rn, lam, tangent=True, bending_part=False):
        evaluations.append((tangent, U.copy()))
        return internal(U, Rn, lam, tangent=tangent, bending_part=bending_part)

    def counted_factor(K):
        counts["factorisations"] += 1
        return factor(K)

    def counted_newton(*args, **kwargs):
        counts["newton_calls"] += 1
        return newton(*args, **kwargs)

    monkeypatch.setattr(p.equations, "internal", counted)
    monkeypatch.setattr(p.equations.linear_solver, "factor", counted_factor)
    monkeypatch.setattr(paths, "newton", counted_newton)
    assert p.solve(steps=10, tolerance=1e-10).success
    forces_only = [i for i, (tangent, _) in enumerate(evaluations) if not tangent]
    assert len(evaluations) > 20 and forces_only
    for i in forces_only:  # no line search: a forces-only point is where Newton stopped or goes on
        assert i == len(evaluations) - 1 or (
            evaluations[i + 1][0] and np.array_equal(evaluations[i + 1][1], evaluations[i][1])
        )
    tangents = len(evaluations) - len(forces_only)
    assert tangents < counts["factorisations"] + counts["newton_calls"]
    np.testing.assert_allclose(p.U[1, :2], [-L, 0.0], rtol=0, atol=1e-3 * L)
    # and the same path as with every tangent evaluated at once, bit for bit
    from pcslab.fem import newton as newton_module

    monkeypatch.setattr(newton_module, "TANGENT_AFTER_BELOW", 0.0)
    eager = CorotationalProblem(m, pl.Constraints().fix([0]), pl.Loads().force([1], mz=M).vector(m.n_dofs))
    assert eager.solve(steps=10, tolerance=1e-10).success
    assert np.array_equal(eager.U, p.U) and np.array_equal(eager.Rn, p.Rn)


def test_euler_buckling_of_a_pinned_column_with_a_small_imperfection():
    # pinned-pinned column, initial sine imperfection of L/1000: the load under end shortening
    # rises to the Euler load pi^2 EI / L^2 (Timoshenko & Gere, Theory of Elastic Stability)
    L, n = 100.0, 20
    x = np.linspace(0, L, n + 1)
    m = line_model(np.column_stack([np.zeros(n + 1), x, 1e-3 * L * np.sin(np.pi * x / L)]))
    euler = np.pi**2 * E * (np.pi * D**4 / 64) / L**2
    bc = pl.Constraints().fix([0], ["ux", "uy", "uz", "ry"]).fix([n], ["ux", "uz"]).prescribe([n], "uy", -0.01 * L)
    p = CorotationalProblem(m, bc)
    forces = []
    result = p.solve(steps=100, max_step=0.01, callback=lambda prob, rep: forces.append(-prob.reactions()[n, 1]))
    assert result.success
    np.testing.assert_allclose(max(forces), euler, rtol=0.01)
    assert p.U[n // 2, 2] > 10 * 1e-3 * L  # it buckled sideways, the imperfection grown tenfold


def test_neo_hookean_uniaxial_response():
    from pcslab.model.hyperelastic import NeoHookean

    m = NeoHookean(5.28, 0.3)
    # thesis Table 2.2: mu = 2.03 MPa, K = 4.40 MPa, d = 0.45 MPa^-1 (Eq. 2.2-2.3)
    np.testing.assert_allclose([m.mu_MPa, m.K_MPa, m.d_per_MPa], [2.03, 4.40, 0.45], atol=0.005)  # as printed
    # small strain: the linear material, slope E
    h = 1e-6
    slope = (m.nominal_stress(np.array([1 + h])) - m.nominal_stress(np.array([1 - h]))) / (2 * h)
    np.testing.assert_allclose(slope, 5.28, rtol=1e-6)
    # incompressible limit: nominal stress mu (lam - lam^-2) (closed form)
    lam = np.array([0.4, 0.7, 1.3, 2.0])
    inc = NeoHookean(5.28, 0.5 - 1e-8)
    np.testing.assert_allclose(inc.nominal_stress(lam), inc.mu_MPa * (lam - lam**-2), rtol=1e-6)
    # compressible: the lateral stress really vanishes
    lt = m.lateral_stretch(lam)
    np.testing.assert_allclose(m.principal_stresses(lam, lt)[1], 0.0, atol=1e-12)
    # the axial stress of the exact-derivative path is the direct formula's (principal_stresses)
    np.testing.assert_allclose(m.nominal_stress(lam), m.principal_stresses(lam, lt)[0] * lt**2, rtol=1e-13)


@pytest.mark.parametrize("nu", [0.0, 0.3, 0.45])
def test_neo_hookean_tangent_is_the_derivative_of_its_stress(nu):
    from pcslab.model.hyperelastic import NeoHookean

    m = NeoHookean(5.28, nu)
    lam = np.linspace(0.3, 1.8, 31)
    _P, dP = m.axial_response(lam)
    h = 1e-6  # central differences of the stress, error O(h^2)
    numeric = (m.nominal_stress(lam + h) - m.nominal_stress(lam - h)) / (2 * h)
    np.testing.assert_allclose(dP, numeric, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(m.axial_response(np.array([1.0]))[1], 5.28, rtol=1e-12)  # E at zero strain


def test_neo_hookean_strut_in_tension_follows_its_law():
    from pcslab.model.hyperelastic import NeoHookean

    L = 50.0
    m = line_model([[0, 0, 0], [L, 0, 0]], divisions=2)
    mat = NeoHookean(E, NU)
    A = np.pi * D**2 / 4
    lam = 1.4  # 40 % stretch, far from linear
    bc = pl.Constraints().fix([0]).fix([1], ["uy", "uz", "rx", "ry", "rz"]).prescribe([1], "ux", (lam - 1) * L)
    p = CorotationalProblem(m.with_(material=mat), bc)
    assert p.solve(steps=4).success
    np.testing.assert_allclose(p.reactions()[1, 0], A * mat.nominal_stress(np.array([lam]))[0], rtol=1e-9)


def test_linear_buckling_of_a_pinned_column():
    # Euler: P_n = n^2 pi^2 EI / L^2 (two equal planes for a circular section)
    L, n = 100.0, 20
    x = np.linspace(0, L, n + 1)
    m = line_model(np.column_stack([np.zeros(n + 1), x, np.zeros(n + 1)]))
    euler = np.pi**2 * E * (np.pi * D**4 / 64) / L**2
    bc = pl.Constraints().fix([0], ["ux", "uy", "uz", "ry"]).fix([n], ["ux", "uz"])
    r = pl.linear_buckling(m, bc, pl.Loads().force([n], fy=-1e-3).vector(m.n_dofs), modes=4)
    np.testing.assert_allclose(r.load_factors * 1e-3, euler * np.array([1, 1, 4, 4]), rtol=0.01)
    # the same column shortened: the critical strain is P_cr / (E A)
    r2 = pl.linear_buckling(m, bc.prescribe([n], "uy", -1e-3 * L), modes=2)
    np.testing.assert_allclose(r2.load_factors[0] * 1e-3, euler / (E * np.pi * D**2 / 4), rtol=0.01)


def test_linear_buckling_is_the_same_from_run_to_run():
    # ARPACK's own start vector is random; pcslab seeds it, so the critical factors repeat exactly
    model = pl.Model(pl.mesh_lattice(pl.kelvin_lattice(110.0, 2), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28))
    top, bottom = pl.face(model.mesh, "y_max"), pl.face(model.mesh, "y_min")
    bc = pl.Constraints().fix(bottom).prescribe(top, "uy", -1.0)
    first, second = pl.linear_buckling(model, bc, modes=3), pl.linear_buckling(model, bc, modes=3)
    np.testing.assert_array_equal(first.load_factors, second.load_factors)


def shallow_arch(n=10, L=100.0, h=8.0):
    left = np.column_stack([np.linspace(-L, 0, n + 1), np.linspace(0, h, n + 1), np.zeros(n + 1)])
    right = np.column_stack([np.linspace(0, L, n + 1), np.linspace(h, 0, n + 1), np.zeros(n + 1)])[1:]
    m = line_model(np.vstack([left, right]))
    planar = pl.Constraints().fix([0, 2 * n]).fix(np.arange(2 * n + 1), ["uz", "rx", "ry"])
    return m, planar, n


def arch_under_one_and_a_half_its_limit_load():
    """The shallow arch and a dead load of 1.5x its limit load at the apex: the limit load read
    off the apex's reaction under displacement control (as in the arc-length test)."""
    m, planar, apex = shallow_arch()
    q = CorotationalProblem(m, planar.prescribe([apex], "uy", -8.0))
    loads = []
    assert q.solve(steps=80, max_step=0.0125, callback=lambda p, r: loads.append(-p.reactions()[apex, 1])).success
    F = pl.Loads().force([apex], fy=-1.5 * max(loads[: len(loads) // 2])).vector(m.n_dofs)
    return m, planar, apex, F


def test_arc_length_follows_the_snap_through_of_a_shallow_arch():
    m, planar, apex = shallow_arch()
    # reference: the apex driven down by displacement control, the load read off as its reaction
    q = CorotationalProblem(m, planar.prescribe([apex], "uy", -8.0))
    loads = []
    assert q.solve(steps=80, max_step=0.0125, callback=lambda p, r: loads.append(-p.reactions()[apex, 1])).success
    limit = max(loads[: len(loads) // 2])
    # arc-length under a dead load: the load factor rises to the limit point, then falls (snap-through)
    F = pl.Loads().force([apex], fy=-0.01).vector(m.n_dofs)
    p = CorotationalProblem(m, planar, F)
    path = []
    res = p.solve_arc_length(
        arc_length=0.2, max_steps=400, lam_max=1.5, callback=lambda pr, rep: path.append(pr.lam * 0.01)
    )
    assert res.success
    path = np.array(path)
    peak = int(np.argmax(path[: len(path) // 2]))
    np.testing.assert_allclose(path[peak], limit, rtol=0.01)
    assert path[peak:].min() < 0.2 * path[peak]  # it went over the top and down the unstable branch


def test_analytic_geometric_stiffness_equals_differences_of_B(rng):
    from pcslab.fem.corotational import element_state, geometric_stiffness, kinematics, local_response
    from tests.corotational_oracles import geometric_stiffness_by_differences

    lat = pl.custom_lattice([[0, 0, 0], [30, 10, -5], [10, 40, 20], [-20, 5, 30]], [[0, 1], [1, 2], [2, 3]])
    m = pl.Model(pl.mesh_lattice(lat, 1), pl.CircularSection(D), pl.LinearElastic(E, NU))
    ref = CorotationalElements.from_properties(m.elements, m.properties)
    U, Rn = rng.normal(size=(4, 3)) * 3, exp_so3(rng.normal(size=(4, 3)) * 0.6)
    x1, x2, G1, G2 = element_state(ref, m.nodes, U, Rn)
    kin = kinematics(x1, x2, G1, G2, ref.l0)
    f_l, _ = local_response(ref, kin["d_l"])
    fd = geometric_stiffness_by_differences(ref, x1, x2, G1, G2, f_l)
    np.testing.assert_allclose(geometric_stiffness(kin, f_l), fd, rtol=0, atol=1e-6 * np.abs(fd).max())


@pytest.mark.parametrize("angle", [1e-5, 0.999e-3, 1.001e-3, 0.3, 1.5, 3.0])
def test_closed_form_derivative_of_the_inverse_spin_jacobian(rng, angle):
    from pcslab.fem.corotational import d_inverse_transpose
    from tests.corotational_oracles import d_inverse_transpose_by_differences

    theta = rng.normal(size=(20, 3))
    theta *= angle / np.linalg.norm(theta, axis=1)[:, None]  # both sides of the small-angle switch
    m = rng.normal(size=(20, 3))
    # reference: central differences (h = 1e-6) of T_s^-T m, error ~1e-10
    np.testing.assert_allclose(
        d_inverse_transpose(theta, m), d_inverse_transpose_by_differences(theta, m), rtol=0, atol=1e-8
    )


def test_stabilised_steps_stay_on_the_static_path_of_a_buckled_column():
    # the pinned column above pushed past buckling to 1 % end shortening, every step with the
    # viscous stabilisation: its forces are (beta / dlam) K_m times the increment, of relative
    # size beta / lam along a smooth path, so the plate force stays within beta of the static one
    # (measured: 0.34 beta, at beta = 1e-3 and 1e-2 alike); Newton keeps converging quadratically
    # (its tangent includes the viscous part)
    L, n = 100.0, 20
    x = np.linspace(0, L, n + 1)
    m = line_model(np.column_stack([np.zeros(n + 1), x, 1e-3 * L * np.sin(np.pi * x / L)]))
    bc = pl.Constraints().fix([0], ["ux", "uy", "uz", "ry"]).fix([n], ["ux", "uz"]).prescribe([n], "uy", -0.01 * L)
    beta = 1e-3
    static, damped = CorotationalProblem(m, bc), CorotationalProblem(m, bc)
    for lam in np.linspace(0.02, 1.0, 50):
        assert static.newton(lam).success
        report = damped.newton(lam, stabilisation=beta)
        assert report.success and report.iterations <= 6
    f_static, f_damped = -static.reactions()[n, 1], -damped.reactions()[n, 1]
    np.testing.assert_allclose(f_damped, f_static, rtol=beta)
    np.testing.assert_allclose(damped.U[n // 2, 2], static.U[n // 2, 2], rtol=beta)
    assert damped.dissipated > 0 and static.dissipated == 0


def test_stabilised_steps_converge_to_beta_and_the_last_step_to_the_tolerance(monkeypatch):
    # the shallow arch under a dead load of 1.5x its limit load (from apex displacement control,
    # as above): the static step at the limit point fails and the stabilised steps carry it
    # through the snap. Those short of the end converge to beta (pcslab.fem.paths.step_tolerance),
    # the last one to Newton's tolerance, and the end state is the one of a path whose every step
    # converges to the tolerance (the inverted arch, a unique state at this load), to round-off
    from pcslab.fem import paths
    from pcslab.fem.newton import TOLERANCE

    m, planar, apex, F = arch_under_one_and_a_half_its_limit_load()
    beta = 1e-3

    def run():
        p, last = CorotationalProblem(m, planar, F), []
        history = p.solve(steps=10, stabilisation=beta, callback=lambda pr, rep: last.append(rep.residuals[-1]))
        assert history.success and history.stabilised_steps > 0
        return p, np.array(last)

    loose, residuals = run()
    assert residuals.max() < beta and residuals[-1] < TOLERANCE
    assert (residuals > TOLERANCE).sum() >= 3  # stabilised steps that stopped at beta
    monkeypatch.setattr(paths, "step_tolerance", lambda tolerance, beta, final: tolerance)
    tight, residuals = run()
    assert residuals.max() < TOLERANCE
    assert loose.U[apex, 1] < -8.0  # through the snap: the apex below the arch's far side
    np.testing.assert_allclose(loose.U, tight.U, rtol=0, atol=1e-6 * np.abs(tight.U).max())


def test_a_path_that_ends_stabilised_reports_the_viscous_forces_its_end_holds(monkeypatch):
    # the shallow arch under 1.5x its limit load, as above. Ended by static steps, its end is in
    # balance to Newton's tolerance on Newton's own measure, and no out-of-balance is reported;
    # kept stabilised to the end (every step after the first failure), the end holds the last
    # step's viscous forces: above the tolerance, of relative size below beta, and gone after a
    # static Newton from there
    from pcslab.fem import paths
    from pcslab.fem.newton import TOLERANCE

    m, planar, _, F = arch_under_one_and_a_half_its_limit_load()
    beta = 1e-3
    static_end = CorotationalProblem(m, planar, F)
    history = static_end.solve(steps=10, stabilisation=beta)
    assert history.success and history.stabilised_steps > 0 and history.end_out_of_balance == 0.0
    assert static_end.equations.out_of_balance(static_end.state) < TOLERANCE
    monkeypatch.setattr(paths, "STABILISED_RUN", 10**6)
    damped_end = CorotationalProblem(m, planar, F)
    history = damped_end.solve(steps=10, stabilisation=beta)
    assert history.success
    assert TOLERANCE < history.end_out_of_balance < beta
    assert history.end_out_of_balance == damped_end.equations.out_of_balance(damped_end.state)
    assert damped_end.newton(1.0).success
    assert damped_end.equations.out_of_balance(damped_end.state) < TOLERANCE


def test_a_stabilised_run_that_cannot_go_on_starts_again_with_more_stabilisation():
    # the shallow arch under 1.5x its limit load, as above, with far too little damping
    # (beta = 1e-7) for the snap: its stabilised steps fall below the smallest step and it stops.
    # With max_stabilisation the run starts again from the step its stabilised run began with,
    # with 10x the damping, and ends at the inverted arch of the run with enough damping from the
    # start (the unique state at this load), to round-off; its end is in static balance (a static
    # Newton after the raised run)
    from pcslab.fem.newton import TOLERANCE

    m, planar, apex, F = arch_under_one_and_a_half_its_limit_load()

    def run(beta, cap=None):
        p = CorotationalProblem(m, planar, F)
        return p, p.solve(steps=10, stabilisation=beta, min_step=1e-4, max_stabilisation=cap)

    reference, enough = run(1e-3)
    assert enough.success and enough.raised_stabilisation_steps == 0
    _, stuck = run(1e-7)
    assert not stuck.success and "raised" not in stuck.message
    raised, history = run(1e-7, cap=1e-3)
    assert history.success
    assert history.raised_stabilisation_steps > 0 and 1e-7 < history.largest_stabilisation <= 1e-3
    assert raised.U[apex, 1] < -8.0  # through the snap
    assert not history.unbalanced_end and history.steps[-1].residuals[-1] < TOLERANCE
    np.testing.assert_allclose(raised.U, reference.U, rtol=0, atol=1e-6 * np.abs(reference.U).max())


def test_the_stabilisation_is_raised_tenfold_up_to_its_cap_and_back_after_each_run(monkeypatch):
    # the driver's rule with a Newton that converges only with a stabilisation of 1e-3 or more:
    # from 1e-5 it is raised to 1e-4, then 1e-3, where every step of the run converges; the next
    # run starts from 1e-5 again. Its end, under a raised stabilisation, is given a static Newton,
    # which this one fails: the history says so. Capped at 1e-4 it stops, and says how far it
    # raised it
    from pcslab.fem import paths
    from pcslab.fem.newton import NewtonResult
    from pcslab.fem.state import State

    taken = []

    def newton(eqs, state, lam, max_iterations, tolerance, beta):
        taken.append(beta)
        ok = beta >= 1e-3
        return NewtonResult(lam, 1, [0.0 if ok else 1.0], ok, state.at(lam) if ok else state)

    class Solver:
        def reset(self):
            pass

    # its end's out-of-balance, as the equations would measure it
    eqs = type("Equations", (), {"linear_solver": Solver(), "out_of_balance": lambda self, state: 0.25})()
    monkeypatch.setattr(paths, "newton", newton)
    start = State.initial(1)
    capped = paths.step_load_factor(eqs, start, steps=4, min_step=0.1, stabilisation=1e-5, max_stabilisation=1e-4)
    assert not capped.success and "stabilisation raised to 0.0001" in capped.message
    assert max(taken) == pytest.approx(1e-4, rel=1e-12)
    taken.clear()
    history = paths.step_load_factor(eqs, start, steps=4, min_step=0.1, stabilisation=1e-5, max_stabilisation=1e-2)
    assert history.success and history.largest_stabilisation == pytest.approx(1e-3, rel=1e-12)
    assert history.raised_stabilisation_steps == history.stabilised_steps == len(history.steps)
    assert max(taken) == pytest.approx(1e-3, rel=1e-12)  # never beyond what converged
    assert taken[-1] == 0.0 and history.unbalanced_end and history.end_out_of_balance == 0.25
    # each static failure starts a run at 1e-5 again: 0 (static), 1e-5 (and its halvings), 1e-4 ...
    assert taken[:2] == [0.0, 1e-5]


def test_arc_length_follows_a_snap_back_under_displacement_control():
    # the shallow arch pushed down through a soft spring (a thin vertical strut, stiffness 0.3x
    # the arch's steepest softening) whose top end is driven: past the arch's limit point the
    # driven end must move back up (snap-back). Plain displacement control stops there; the
    # arc-length method, driving the prescribed displacement, follows the loop, and its peak
    # force is the arch's limit load from apex displacement control (the reference above)
    m, planar, apex = shallow_arch()
    q = CorotationalProblem(m, planar.prescribe([apex], "uy", -6.0))
    v, P = [0.0], [0.0]
    assert q.solve(
        steps=60, max_step=1 / 60, callback=lambda p, r: (v.append(-p.U[apex, 1]), P.append(-p.reactions()[apex, 1]))
    ).success
    limit, softening = max(P), -np.min(np.diff(P) / np.diff(v))
    n, h, length = 2 * apex, 8.0, 50.0
    k_spring = 0.3 * softening
    points = np.vstack([m.nodes, [[0.0, h + length, 0.0]]])
    struts = np.vstack([m.elements, [[apex, n + 1]]])
    factor = np.r_[np.ones(n), k_spring * length / (E * np.pi * D**2 / 4)]
    ms = pl.Model(
        pl.mesh_lattice(pl.custom_lattice(points, struts), 1),
        pl.CircularSection(D),
        pl.LinearElastic(E, NU),
        beam="euler-bernoulli",
        section_factor=factor,
    )
    top = n + 1
    bc = (
        pl.Constraints()
        .fix([0, n])
        .fix(np.arange(n + 2), ["uz", "rx", "ry"])
        .fix([top], ["ux", "rz"])
        .prescribe([top], "uy", -(6.0 + 1.5 * limit / k_spring))
    )
    assert not CorotationalProblem(ms, bc).solve(steps=60, max_step=1 / 60).success
    p = CorotationalProblem(ms, bc)
    path = []
    res = p.solve_arc_length(
        arc_length=0.5, max_steps=300, callback=lambda pr, rep: path.append((pr.lam, -pr.reactions()[top, 1]))
    )
    assert res.success and p.lam == pytest.approx(1.0)
    lam, force = np.array(path).T
    first_peak = int(np.argmax(np.diff(force) < 0))
    np.testing.assert_allclose(force[first_peak], limit, rtol=0.01)
    assert lam[first_peak:].min() < 0.8 * lam[first_peak]  # the driven end went back: a snap-back


def test_a_residual_above_the_loads_scale_for_four_iterations_stops_newton_across_set_changes():
    # pcslab.fem.newton.stagnating: above the loads' scale (1) for STAGNATION_WINDOW iterations
    # running is divergence, even where contact's active sets changed in between (since: the
    # index of the residual after the last change); the halving test counts only since the change
    from pcslab.fem.newton import STAGNATION_WINDOW, stagnating

    assert STAGNATION_WINDOW == 4
    diverging = [1e3, 9e2, 8e2, 7e2]
    assert stagnating(diverging, since=0)
    assert stagnating(diverging, since=3)  # a set change at the last iteration does not reset it
    assert not stagnating([1e3, 9e2, 8e2, 0.5], since=3)  # one below the scale: not diverging
    recovering = [1e-5, 50.0, 0.3, 1e-2]  # a new contact raised it once, and Newton goes on
    assert not stagnating(recovering, since=1)
    # no halving in four iterations since the change, below the scale: stagnating; before it: not counted
    slow = [1e-1, 1e-2, 1e-3, 1e-4, 0.5, 0.4, 0.35, 0.3, 0.28, 0.27, 0.26, 0.25]
    assert stagnating(slow, since=4)
    assert not stagnating(slow[:8], since=4)


def test_an_end_holding_more_than_ten_times_beta_is_told():
    # F_c = 100 nN's end held 0.155 of a cell force at beta = 1e-3 (docs/benchmarks.md): told, with
    # the flag and a smaller value to compare against; a static end (0) or one within 10 beta is not
    from pcslab.fem.paths import end_warning

    text = end_warning(0.155, 1e-3)
    assert "0.155 of the largest load" in text and "--stabilisation 0.000333333 (now 0.001)" in text
    assert end_warning(0.0, 1e-3) is None and end_warning(0.009, 1e-3) is None
    assert end_warning(0.5, 0.0) is None  # no stabilisation, no viscous forces


def test_a_run_takes_over_the_step_control_an_earlier_run_ended_with(monkeypatch):
    # a culture's time steps are runs one after another (pcslab.studies.culture.mechanics): a run
    # given `stabilised_ahead` takes its first steps stabilised, with no static attempt first, and
    # each run says where its control ended (the arch under 1.5x its limit load, as above)
    from pcslab.fem import paths

    m, planar, _, F = arch_under_one_and_a_half_its_limit_load()
    beta = 1e-3
    fresh = CorotationalProblem(m, planar, F).solve(steps=10, stabilisation=beta)
    assert fresh.success and fresh.steps[0].dissipated == 0.0  # its first step static
    ahead = CorotationalProblem(m, planar, F).solve(steps=10, stabilisation=beta, stabilised_ahead=2)
    assert ahead.success and all(r.dissipated > 0.0 for r in ahead.steps[:2])
    assert ahead.stabilised_steps >= 2
    # without a stabilisation there is nothing to carry
    static = CorotationalProblem(m, planar, 0.5 * F).solve(steps=4, stabilised_ahead=2)
    assert static.success and static.stabilised_steps == 0 and static.stabilised_ahead == 0
    monkeypatch.setattr(paths, "STABILISED_RUN", 10**6)  # stabilised to the end: its run goes on
    damped = CorotationalProblem(m, planar, F).solve(steps=10, stabilisation=beta)
    assert damped.success and damped.stabilised_ahead > 10**5 and 0.0 < damped.next_step <= 0.4
