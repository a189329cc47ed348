"""Coulomb plate friction (pcslab.fem.friction): against beam theory on a two-strut frame, its
limits (mu = 0 is frictionless, a large mu bonded), and its stick/slip conditions on a disc."""

import numpy as np
import pytest

from pcslab.fem.constraints import Constraints
from pcslab.fem.friction import coulomb_plates
from pcslab.fem.linear import LinearSystem
from pcslab.geometry.lattice import custom_lattice
from pcslab.mesh import mesh_lattice
from pcslab.model.materials import LinearElastic
from pcslab.model.model import Model
from pcslab.model.sections import CircularSection

L, THETA, D, E = 100.0, np.radians(30.0), 4.0, 5.0  # um, rad, um, MPa
DELTA = 1.0  # apex displacement, um


def v_frame():
    """Two struts from feet on the bottom plate (y = 0) to an apex, 30 degrees off vertical."""
    s, c = np.sin(THETA), np.cos(THETA)
    lat = custom_lattice([[-L * s, 0, 0], [L * s, 0, 0], [0, L * c, 0]], [[0, 2], [1, 2]])
    model = Model(mesh_lattice(lat, 1), CircularSection(D), LinearElastic(E, 0.3), beam="euler-bernoulli")
    bc = Constraints().fix([2]).prescribe([2], "uy", -DELTA).fix([0, 1], "uy")
    return model, bc


def beam_theory_foot(mu: float | None):
    """Plate forces (H outward-resisting, N) and outward slip s at the left foot, from the strut's
    end stiffnesses: axial EA/L, transverse 3EI/L^3 (apex clamped by symmetry, foot pinned)."""
    A, I = np.pi * D**2 / 4, np.pi * D**4 / 64
    ka, kt = E * A / L, 3 * E * I / L**3
    e = np.array([np.sin(THETA), np.cos(THETA)])  # foot -> apex
    n = np.array([np.cos(THETA), -np.sin(THETA)])

    def bar_on_foot(s):  # foot moved outward (-x) by s, apex down by DELTA
        rel = np.array([s, -DELTA])  # apex minus foot displacement
        return ka * (rel @ e) * e + kt * (rel @ n) * n

    H0, N0 = -bar_on_foot(0.0)  # plate forces on the foot when it sticks
    if mu is None or abs(H0) <= mu * N0:
        return H0, N0, 0.0
    P0, P1 = bar_on_foot(0.0), bar_on_foot(1.0) - bar_on_foot(0.0)  # linear in s
    s = (mu * P0[1] - P0[0]) / (P1[0] - mu * P1[1])  # -P_x = mu (-P_y): H = mu N
    H, N = -(P0 + s * P1)
    return H, N, s


@pytest.mark.parametrize("mu", [0.05, 0.2, 10.0])
def test_v_frame_sticks_or_slips_as_beam_theory_says(mu):
    model, bc = v_frame()
    fr = coulomb_plates(LinearSystem(model, bc), [0, 1], 1, [1, 1], mu, DELTA)
    H, N, s = beam_theory_foot(mu)
    # the left foot: in-plane plate force (x, z) and its compressive normal reaction, to a few
    # times the solver's tolerance (1e-6 on the friction radii and on the slip)
    np.testing.assert_allclose(fr.normal[0], N, rtol=5e-6)
    np.testing.assert_allclose(fr.q[0], [H, 0.0], rtol=5e-6, atol=1e-9 * abs(N))
    np.testing.assert_allclose(-fr.U[0], s, rtol=1e-5, atol=1e-9)
    assert bool(fr.stick[0]) == (s == 0.0)
    if s:  # slipping: on the friction limit (its radius from the normal force of the solver's last
        # update, which the final one matches to the solver's tolerance, 1e-6)
        np.testing.assert_allclose(abs(fr.q[0, 0]), mu * fr.normal[0], rtol=1e-6)


def test_the_frame_sticks_above_and_slips_below_the_strut_angle():
    # a pin-jointed frame would stick for mu >= tan 30 deg = 0.577; the struts' bending shifts it
    H0, N0, _ = beam_theory_foot(None)
    threshold = abs(H0) / N0
    assert 0.5 < threshold < 0.6
    assert beam_theory_foot(threshold * 1.01)[2] == 0.0 and beam_theory_foot(threshold * 0.99)[2] > 0.0


@pytest.fixture(scope="module")
def small_disc():
    from pcslab.scaffold import build_model
    from pcslab.studies.compression import CompressionConfig

    cfg = CompressionConfig(cells=1, pore_size_um=110, strut_thickness_um=2.95, strut_modulus_mpa=5.28)
    return build_model(cfg)


def disc_E(model, specimen, plate, mu=None):
    from pcslab.studies.compression import compression

    return compression(
        model, specimen, plate, 0.05, diameter_mm=0.66, thickness_mm=0.44, friction_coefficient=mu, steps=1
    )


def test_mu_zero_is_frictionless_and_a_large_mu_is_bonded(small_disc):
    free, bonded = disc_E(small_disc, "disc", "frictionless"), disc_E(small_disc, "disc", "rough")
    assert bonded.E_star_Pa > 1.3 * free.E_star_Pa  # the plates matter on a flat disc
    np.testing.assert_allclose(disc_E(small_disc, "disc", "friction", 0.0).E_star_Pa, free.E_star_Pa, rtol=1e-12)
    np.testing.assert_allclose(disc_E(small_disc, "disc", "friction", 1e4).E_star_Pa, bonded.E_star_Pa, rtol=1e-6)


def test_friction_stiffens_monotonically_between_the_limits(small_disc):
    free, bonded = disc_E(small_disc, "disc", "frictionless").E_star_Pa, disc_E(small_disc, "disc", "rough").E_star_Pa
    values = [disc_E(small_disc, "disc", "friction", mu).E_star_Pa for mu in (0.1, 0.3, 0.5)]
    assert free < values[0] < values[1] < values[2] < bonded


def test_the_disc_solution_satisfies_coulombs_law(small_disc):
    from pcslab.studies.compression import compression

    r = compression(
        small_disc, "disc", "friction", 0.05, diameter_mm=0.66, thickness_mm=0.44, friction_coefficient=0.3, steps=1
    )
    s = r.summary()
    assert s["friction_complementarity"] <= 1e-6 and s["friction_iterations"] > 0
    # re-solved independently: the plate forces as loads on the frictionless system give the same displacements
    from pcslab.studies.discs import disc_specimen
    from pcslab.studies.specimens import plate_supports

    spec = disc_specimen(small_disc, 660, 440, "y")
    delta = 0.05 * spec.height_um
    system = LinearSystem(spec.model, plate_supports(spec, "frictionless", delta))
    nodes, sign = spec.plate_nodes()
    fr = coulomb_plates(system, nodes, 1, sign, 0.3, delta)
    F = np.zeros(spec.model.n_dofs)
    F[(6 * nodes[:, None] + np.array([0, 2])).ravel()] = fr.q.ravel()
    U = system.solve(F).u
    np.testing.assert_allclose(U, fr.U, atol=1e-9 * delta)
    qn = np.linalg.norm(fr.q, axis=1)
    assert np.all(qn <= 0.3 * np.maximum(fr.normal, 0) * (1 + 1e-6))  # inside the cone, to the solver's 1e-6
    w = U.reshape(-1, 6)[nodes][:, [0, 2]]
    stuck = fr.stick
    assert np.all(np.linalg.norm(w[stuck], axis=1) <= 1e-6 * delta)
    slip = ~stuck & (qn > 0)
    cosine = (w[slip] * fr.q[slip]).sum(axis=1) / (np.linalg.norm(w[slip], axis=1) * qn[slip])
    np.testing.assert_allclose(cosine, -1.0, atol=1e-6)  # slip opposes the friction force


def test_a_negative_friction_coefficient_is_refused():
    from pcslab.errors import InputError

    model, bc = v_frame()
    with pytest.raises(InputError, match="-0.1"):
        coulomb_plates(LinearSystem(model, bc), [0, 1], 1, [1, 1], -0.1, DELTA)


def test_newton_on_the_displacements_gives_the_flexibility_matrix_answer(small_disc, monkeypatch):
    # plates beyond DENSE_LIMIT take Newton on the displacements; the flexibility-matrix Newton is
    # the independent solver here, both to the friction tolerance (1e-6 of the plate displacement)
    from pcslab.fem import friction

    for mu in (0.1, 0.5):
        monkeypatch.setattr(friction, "DENSE_LIMIT", 6000)
        dense = disc_E(small_disc, "disc", "friction", mu)
        monkeypatch.setattr(friction, "DENSE_LIMIT", 0)
        solved = disc_E(small_disc, "disc", "friction", mu)
        s = solved.summary()
        assert s["friction_method"] == "active-set Newton on the displacements"
        assert s["friction_complementarity"] <= 1e-6 and s["friction_cg_iterations"] > 0
        np.testing.assert_allclose(solved.E_star_Pa, dense.E_star_Pa, rtol=1e-6)


@pytest.mark.parametrize("mu", [0.05, 0.2, 10.0])
def test_newton_on_the_displacements_matches_beam_theory(mu, monkeypatch):
    from pcslab.fem import friction

    monkeypatch.setattr(friction, "DENSE_LIMIT", 0)
    model, bc = v_frame()
    fr = coulomb_plates(LinearSystem(model, bc), [0, 1], 1, [1, 1], mu, DELTA)
    assert fr.method == "active-set Newton on the displacements"
    H, N, s = beam_theory_foot(mu)  # the foot's forces and slip, as in the test above
    np.testing.assert_allclose(fr.normal[0], N, rtol=5e-6)
    np.testing.assert_allclose(fr.q[0], [H, 0.0], rtol=5e-6, atol=1e-9 * abs(N))
    np.testing.assert_allclose(-fr.U[0], s, rtol=1e-5, atol=1e-9)
    assert bool(fr.stick[0]) == (s == 0.0)


def test_projected_gradients_take_over_where_newton_does_not_converge(small_disc, monkeypatch):
    import pcslab.fem.friction_primal as primal
    from pcslab.fem import friction

    dense = disc_E(small_disc, "disc", "friction", 0.3)
    monkeypatch.setattr(friction, "DENSE_LIMIT", 0)
    monkeypatch.setattr(primal, "MAX_NEWTON", 1)  # stopped before it converges
    solved = disc_E(small_disc, "disc", "friction", 0.3)
    assert solved.summary()["friction_method"] == "projected conjugate gradients"
    np.testing.assert_allclose(solved.E_star_Pa, dense.E_star_Pa, rtol=1e-6)
