"""Strut-strut contact (pcslab.fem.strut_contact): its tangent, its invariance, and two beams
pressed together against beam theory."""

import numpy as np
import pytest
import scipy.sparse as sp

import pcslab as pl
from pcslab.fem.nonlinear import CorotationalProblem
from pcslab.fem.strut_contact import StrutContact
from tests.fem_helpers import random_rotation

E, NU = 5.0, 0.3  # MPa


def crossing_beams(angle_deg, gap_um=0.2, D=3.0, L=30.0, divisions=3, offset_um=0.0, L_top=None):
    """A beam along x at z = 0 and one ``L_top`` long turned by ``angle_deg`` about z above it,
    ``gap_um`` apart."""
    L_top = L if L_top is None else L_top
    th = np.radians(angle_deg)
    c, s = 0.5 * L_top * np.cos(th), 0.5 * L_top * np.sin(th)
    pts = np.array([[-L / 2, 0, 0], [L / 2, 0, 0], [-c + offset_um, -s, D + gap_um], [c + offset_um, s, D + gap_um]])
    lat = pl.custom_lattice(pts, [[0, 1], [2, 3]])
    return pl.Model(
        pl.mesh_lattice(lat, divisions), pl.CircularSection(D), pl.LinearElastic(E, NU), beam="euler-bernoulli"
    )


def identity(n):
    return np.broadcast_to(np.eye(3), (n, 3, 3)).copy()


def central_differences(contact, m, U, Rn, h=1e-6):
    """``d residual / d translations`` of ``contact`` at ``U (n, 3)`` by central differences."""
    fd = np.zeros((6 * m.n_nodes, 6 * m.n_nodes))
    for i in range(m.n_nodes):
        for k in range(3):
            up, down = U.copy(), U.copy()
            up[i, k] += h
            down[i, k] -= h
            fd[:, 6 * i + k] = (contact.residual(up, Rn, 0.0) - contact.residual(down, Rn, 0.0)) / (2 * h)
    return fd


@pytest.mark.parametrize("angle", [90.0, 45.0, 15.0, 5.0, 0.0])  # point, blended, line contact
@pytest.mark.parametrize("offset", [0.0, 4.0, 14.0])  # crossing mid-element, near a node, near an end
def test_tangent_is_the_derivative_of_the_forces(angle, offset):
    # reference: central differences of the contact forces (step 1e-6 um)
    m = crossing_beams(angle, offset_um=offset)
    contact = StrutContact(m)
    rng = np.random.default_rng(0)
    U = rng.normal(scale=0.05, size=(m.n_nodes, 3))
    U[m.nodes[:, 2] > 1, 2] -= 0.5  # the upper beam 0.3 um into the lower one
    Rn = identity(m.n_nodes)
    assert contact.settle(U, Rn, 0.0)  # the penetrating points join the active set
    K = contact.tangent(U, Rn, 0.0).toarray()
    assert np.abs(contact.residual(U, Rn, 0.0)).max() > 0  # in contact
    fd = central_differences(contact, m, U, Rn)
    np.testing.assert_allclose(K, fd, rtol=0, atol=1e-7 * np.abs(K).max())
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max())  # a Hessian


def test_the_smooth_law_meets_the_penalty_with_its_force_and_stiffness():
    # phi' = g below -band / 2 (the penalty), 0 beyond +band / 2, and the cubic between them meets
    # both with phi' and phi'' (a C2 energy); phi'' is the derivative of phi' (central differences)
    from pcslab.fem.strut_contact import smooth_penalty

    band, eps = 0.3, 1e-9
    for g in (-0.15, 0.15):
        (below, above), (c_below, c_above) = smooth_penalty(np.array([g - eps, g + eps]), band)
        np.testing.assert_allclose(below, above, rtol=0, atol=1e-8)
        np.testing.assert_allclose(c_below, c_above, rtol=0, atol=1e-8)
    g = np.linspace(-0.4, 0.3, 71)
    slope, curvature = smooth_penalty(g, band)
    np.testing.assert_array_equal(slope[g < -0.15], g[g < -0.15])
    np.testing.assert_array_equal(curvature[g < -0.15], 1.0)
    assert not slope[g >= 0.15].any() and not curvature[g >= 0.15].any()
    h = 1e-7
    fd = (smooth_penalty(g + h, band)[0] - smooth_penalty(g - h, band)[0]) / (2 * h)
    np.testing.assert_allclose(curvature, fd, rtol=0, atol=1e-6)


@pytest.mark.parametrize("angle", [90.0, 15.0, 0.0])  # point, blended, line contact
@pytest.mark.parametrize("overlap_um", [0.05, 0.5])  # within the smooth onset, beyond it
def test_the_smooth_laws_tangent_is_the_derivative_of_its_forces(angle, overlap_um):
    # reference: central differences; the smooth law has no set: every point within its onset acts
    m = crossing_beams(angle)
    contact = StrutContact(m, smooth_band=0.1)  # an onset of +-0.15 um on struts of 3 um
    rng = np.random.default_rng(0)
    U = rng.normal(scale=0.01, size=(m.n_nodes, 3))
    U[m.nodes[:, 2] > 1, 2] -= 0.2 + overlap_um
    Rn = identity(m.n_nodes)
    assert not contact.settle(U, Rn, 0.0)  # nothing to settle
    K = contact.tangent(U, Rn, 0.0).toarray()
    assert np.abs(contact.residual(U, Rn, 0.0)).max() > 0
    fd = central_differences(contact, m, U, Rn)
    np.testing.assert_allclose(K, fd, rtol=0, atol=1e-7 * np.abs(K).max())
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max())


def test_a_rigid_motion_turns_the_forces_and_changes_nothing_else():
    m = crossing_beams(60.0, offset_um=3.0)
    rng = np.random.default_rng(1)
    U = rng.normal(scale=0.05, size=(m.n_nodes, 3))
    U[m.nodes[:, 2] > 1, 2] -= 0.5
    Q, c = random_rotation(rng), rng.normal(size=3) * 20
    moved = (m.nodes + U) @ Q.T + c - m.nodes  # the deformed pair, turned and shifted
    contact = StrutContact(m)
    contact.settle(U, identity(m.n_nodes), 0.0)
    f = contact.residual(U, identity(m.n_nodes), 0.0).reshape(-1, 6)[:, :3]
    assert np.abs(f).max() > 0
    f_moved = contact.residual(moved, identity(m.n_nodes), 0.0).reshape(-1, 6)[:, :3]
    np.testing.assert_allclose(f_moved, f @ Q.T, rtol=0, atol=1e-9 * np.abs(f).max())
    assert contact.state(moved)["contact_energy_uN_um"] == pytest.approx(
        contact.state(U)["contact_energy_uN_um"], rel=1e-9
    )


def test_crossed_beams_pressed_together_are_two_springs_in_series():
    # two simply supported beams crossing at mid-span; the upper one's supports are pushed down by
    # delta. Euler-Bernoulli: each is a spring k = 48 E I / L^3 at mid-span, so the contact force is
    # F = (delta - gap) / (1 / k_bottom + 1 / k_top), and each beam's mid-span deflection F / k.
    # The penalty adds 1 / k_p to that compliance: below 1e-3 of it at the default penalty.
    L, L_top, gap, delta, D = 100.0, 80.0, 0.05, 0.3, 3.0
    m = crossing_beams(90.0, gap_um=gap, D=D, L=L, divisions=10, L_top=L_top)
    x = m.nodes
    ends_b = [0, 1]
    ends_t = [2, 3]
    mid_b = int(np.argmin(np.linalg.norm(x - [0, 0, 0], axis=1)))
    mid_t = int(np.argmin(np.linalg.norm(x - [0, 0, x[2, 2]], axis=1)))
    bc = (
        pl.Constraints()
        .fix([0], ["ux", "uy", "uz", "rx"])
        .fix([1], ["uy", "uz"])  # a roller: no membrane force
        .fix([2], ["ux", "uy", "ry"])
        .fix([3], ["ux"])
        .prescribe(ends_t, "uz", -delta)
    )
    contact = StrutContact(m)
    p = CorotationalProblem(m, bc, contributions=[contact])
    res = p.solve(steps=4)
    assert res.success, res.message
    inertia = np.pi * D**4 / 64
    k_b, k_t = (48 * E * inertia / length**3 for length in (L, L_top))
    F = (delta - gap) / (1 / k_b + 1 / k_t)
    reactions = p.reactions()
    np.testing.assert_allclose(-reactions[ends_t, 2].sum(), F, rtol=1e-3)  # the upper supports push down F ...
    np.testing.assert_allclose(reactions[ends_b, 2].sum(), F, rtol=1e-3)  # ... and all of it reaches the lower ones
    np.testing.assert_allclose(-p.U[mid_b, 2], F / k_b, rtol=1e-3)
    np.testing.assert_allclose(p.U[mid_t, 2] + delta, F / k_t, rtol=1e-3)  # bowed up between its supports
    penalty_share = (1 / contact.k) / (1 / k_b + 1 / k_t)
    assert penalty_share < 1e-3


def test_crossed_beams_pressed_together_with_the_smooth_law_rest_where_it_balances_them():
    # the springs in series of the test above, with the smooth law at the cells' penalty
    # (1 x E A / L): the contact force F closes the gap to g = gap - delta + F (1/k_b + 1/k_t), and
    # F = -4 k phi'(g): the beams cross at a node of each, where two elements of each meet, so four
    # pairs touch there (the module's notes). The root of that one equation is the reference
    from scipy.optimize import brentq

    from pcslab.fem.plate_contact import contact_penalty
    from pcslab.fem.strut_contact import smooth_penalty

    L, L_top, gap, D, band = 100.0, 80.0, 0.05, 3.0, 0.1
    m = crossing_beams(90.0, gap_um=gap, D=D, L=L, divisions=10, L_top=L_top)
    x = m.nodes
    mid_b = int(np.argmin(np.linalg.norm(x - [0, 0, 0], axis=1)))
    inertia = np.pi * D**4 / 64
    k_b, k_t = (48 * E * inertia / length**3 for length in (L, L_top))
    k = contact_penalty(m, 1.0)
    for delta in (0.1, 0.3):  # the contact's force within the onset, and beyond it
        bc = (
            pl.Constraints()
            .fix([0], ["ux", "uy", "uz", "rx"])
            .fix([1], ["uy", "uz"])
            .fix([2], ["ux", "uy", "ry"])
            .fix([3], ["ux"])
            .prescribe([2, 3], "uz", -delta)
        )
        contact = StrutContact(m, penalty=k, smooth_band=band)
        p = CorotationalProblem(m, bc, contributions=[contact])
        assert p.solve(steps=4).success

        def balance(F, delta=delta):
            g = gap - delta + F * (1 / k_b + 1 / k_t)
            return F + 4 * k * float(smooth_penalty(np.array(g), band * D)[0])

        F = brentq(
            balance, 0.0, (delta - gap + band * D / 2) / (1 / k_b + 1 / k_t), xtol=1e-15
        )  # g = band / 2: no force
        assert contact.state(p.U)["contact_pairs"] == 4
        np.testing.assert_allclose(p.reactions()[[0, 1], 2].sum(), F, rtol=1e-3)
        np.testing.assert_allclose(-p.U[mid_b, 2], F / k_b, rtol=1e-3)


@pytest.mark.parametrize("deflection_um", [30.0, 100.0])
def test_a_beam_pushed_through_another_in_one_step_rests_on_it(deflection_um):
    # Two clamped beams crossing at mid-span, 0.5 um apart; a force at the upper one's middle that
    # alone would deflect it 30 or 100 um (beam theory, 192 E I / L^3), far through the lower one.
    # In one requested load step Newton's first update carries the upper beam through the lower one
    # (before the step limit: 30 um ended with the upper beam under the lower one, pushed by
    # contacts on the wrong side; 100 um with no contact at all). The step limit
    # (StrutContact.step_limit) keeps them on their sides: the answer is that of 40 steps, where
    # contact is found on the way, and the axes are a diameter apart.
    L, L_top, D, gap = 100.0, 80.0, 3.0, 0.5
    m = crossing_beams(90.0, gap_um=gap, D=D, L=L, divisions=10, L_top=L_top)
    x = m.nodes
    mid_b = int(np.argmin(np.linalg.norm(x - [0, 0, 0], axis=1)))
    mid_t = int(np.argmin(np.linalg.norm(x - [0, 0, x[2, 2]], axis=1)))
    bc = pl.Constraints().fix([0, 1, 2, 3])
    P = 192 * E * (np.pi * D**4 / 64) / L_top**3 * deflection_um
    F = pl.Loads().force([mid_t], fz=-P).vector(m.n_dofs)
    ends = []
    for steps in (1, 40):
        contact = StrutContact(m)
        p = CorotationalProblem(m, bc, F, contributions=[contact])
        assert p.solve(steps=steps, max_step=1.0).success
        ends.append(p.U.copy())
        state = contact.state(p.U)
        assert state["contact_pairs"] > 0 and 0.95 < state["closest_axes_over_radii"] < 1.0  # touching
    one, many = ends
    np.testing.assert_allclose(one, many, rtol=0, atol=1e-6 * np.abs(many).max())
    above = (x[mid_t, 2] + one[mid_t, 2]) - one[mid_b, 2]  # the upper beam's middle over the lower one's
    assert 0.95 * D < above < 1.01 * D


def test_parallel_beams_pressed_together_touch_uniformly():
    # an upper beam moved straight down onto a lower one, parallel: every point penetrates alike,
    # so the contact pressure is uniform: equal forces on the interior nodes, half at the two
    # ends, each element's share k_p * overlap (the Gauss weights sum to 1), no node left out or
    # counted twice; and the set of touching points is settled at once (no chatter)
    L, gap, delta, n = 40.0, 0.1, 0.3, 8
    m = crossing_beams(0.0, gap_um=gap, L=L, divisions=n)
    upper = np.flatnonzero(m.nodes[:, 2] > 1)
    U = np.zeros((m.n_nodes, 3))
    U[upper, 2] = -delta
    contact = StrutContact(m)
    Rn = identity(m.n_nodes)
    assert contact.settle(U, Rn, 0.0)
    assert not contact.settle(U, Rn, 0.0)  # settled
    f = -contact.residual(U, Rn, 0.0).reshape(-1, 6)[upper, 2]  # the push up on the upper beam
    f = f[np.argsort(m.nodes[upper, 0])]
    per_element = contact.k * (delta - gap)
    np.testing.assert_allclose(f[1:-1], per_element, rtol=1e-9)
    np.testing.assert_allclose(f[[0, -1]], per_element / 2, rtol=1e-9)


@pytest.mark.slow
def test_strut_contact_crush_to_90_percent():
    # the thesis' Kelvin Ps = 110 um corner, 4^3 cells, neo-Hookean struts, to 0.9 strain with strut
    # contact: it gets there; at every converged step no two candidate elements' axes come closer
    # than 0.95 of the diameter (the interpenetration bound); the first contact comes past
    # the buckling point and after the plateau began; the curve well before it is the one
    # without contact bit for bit (the contact adds nothing where nothing touches)
    from pcslab.studies.compression import compression

    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(110.0, 4), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28, 0.3)
    )
    common = {"steps": 80, "formulation": "corotational", "material": "neo-hookean", "imperfection_um": 0.5, "seed": 1}
    r = compression(model, "eighth", "rough", strain=0.9, contact=True, **common)
    assert r.success and r.strain[-1] == pytest.approx(0.9)
    c = r.strut_contact
    assert c["closest_strut_axes_over_diameter"] > 0.95
    assert c["max_strut_penetration_over_diameter"] < 0.05 and "strut_contact_warning" not in c
    assert r.landmarks["buckling_strain"] < c["first_strut_contact_strain"] < 0.9
    assert c["max_strut_contact_pairs"] > 10 and c["strut_contact_energy_uN_um"] > 0
    free = compression(model, "eighth", "rough", strain=0.9, contact=False, **common)
    # (up to 0.5 strain: a step that touched and failed changes the steps after it, before the
    # first converged contact)
    assert c["first_strut_contact_strain"] > 0.5
    n = int((r.strain < 0.5).sum())
    np.testing.assert_array_equal(r.strain[:n], free.strain[:n])
    np.testing.assert_array_equal(r.stress_Pa[:n], free.stress_Pa[:n])


def _cells(contact: bool, **keys):
    from pcslab.studies.cells import CellsConfig, CellStudy

    cfg = CellsConfig(formulation="corotational", contact=contact, cells=2, fine_divisions=4, cell_force_nn=100, **keys)
    return CellStudy(cfg).run([0])[0].summary


def test_cells_where_nothing_touches_are_the_same_with_contact():
    # 10 cells of 100 nN in a 2^3 scaffold fold no strut onto another: the same numbers bit for bit
    keys = {"cell_count": 10, "cell_space_radius_um": 80}
    with_contact, without = _cells(True, **keys), _cells(False, **keys)
    assert with_contact["strut_contact_pairs"] == 0
    for key in ("k_ce_median_N_per_m", "percent_area_contraction", "newton_iterations"):
        assert with_contact[key] == without[key]


@pytest.mark.slow
def test_cells_that_fold_the_lattice_touch_instead_of_passing_through(monkeypatch):
    # 30 cells of 100 nN in a 100 um cell space of a 2^3 scaffold: struts meet; with contact they
    # touch (no two axes closer than 0.95 of the diameter) and the scaffold contracts less. The
    # cells' penalty (1 x E A / L, the smooth law) and ten times it give the same answer: the
    # penalty's error is small against the folding's (38.27 against 38.34 %, 46.09 % without contact)
    from pcslab.studies.cells import formulations

    keys = {"cell_count": 30, "cell_space_radius_um": 100}
    with_contact, without = _cells(True, **keys), _cells(False, **keys)
    assert with_contact["strut_contact_pairs"] > 0
    assert with_contact["closest_strut_axes_over_diameter"] > 0.95
    assert with_contact["max_strut_penetration_over_diameter"] < 0.05
    assert with_contact["percent_area_contraction"] < without["percent_area_contraction"]
    monkeypatch.setattr(formulations, "CONTACT_PENALTY_FACTOR", 10 * formulations.CONTACT_PENALTY_FACTOR)
    stiffer = _cells(True, **keys)
    assert stiffer["closest_strut_axes_over_diameter"] > 0.95
    for key in ("percent_area_contraction", "k_ce_median_N_per_m"):
        np.testing.assert_allclose(stiffer[key], with_contact[key], rtol=5e-3)


def test_densification_onset_is_where_the_secant_tangent_is_back_at_E_star():
    # a curve made of lines: slope 100 Pa to 0.1 (E*), 10 Pa to 0.6, then 400 Pa: the secant over
    # 0.05 of strain reaches 100 Pa where a quarter of its window lies on the last line:
    # 10 (0.05 - x) + 400 x = 100 * 0.05 -> x = 0.0115, onset 0.6 + 0.0115 - 0.025
    from pcslab.studies.crush import densification_onset

    s = np.linspace(0, 0.9, 901)
    stress = np.where(s < 0.1, 100 * s, 10 + 10 * (s - 0.1))
    stress = np.where(s > 0.6, 15 + 400 * (s - 0.6), stress)
    onset = densification_onset(s, stress, 100.0, 0.1)
    x = (100 * 0.05 - 10 * 0.05) / (400 - 10)
    assert onset == pytest.approx(0.6 + x - 0.025, abs=0.005)  # on the 0.005 grid
    assert np.isnan(densification_onset(s, np.where(s < 0.1, 100 * s, 10 + 10 * (s - 0.1)), 100.0, 0.1))


def test_a_failed_step_after_a_new_search_starts_again_from_the_committed_contact():
    # found in review: a search inside a step that then fails must not lose the converged contact
    m = crossing_beams(90.0)
    U = np.zeros((m.n_nodes, 3))
    U[m.nodes[:, 2] > 1, 2] -= 0.5
    Rn = identity(m.n_nodes)
    contact = StrutContact(m)
    contact.settle(U, Rn, 0.0)
    contact.commit(U, Rn, 0.0)
    committed = contact.residual(U, Rn, 0.0)
    assert np.abs(committed).max() > 0
    far = U.copy()
    far[m.nodes[:, 2] > 1, 0] += 40.0  # the upper beam slid away: a new search drops the pair
    assert contact.settle(far, Rn, 0.0)  # the dropped points are a change
    contact.revert()
    np.testing.assert_array_equal(contact.residual(U, Rn, 0.0), committed)


def test_a_contact_loaded_from_its_arrays_goes_on_as_the_one_that_saved_them():
    # a checkpoint's round trip (a culture's resumption): the same forces, tangent and state, bit for
    # bit, and the same answer to the next step's settle; a fresh contact would know no contact
    m = crossing_beams(90.0)
    U = np.zeros((m.n_nodes, 3))
    U[m.nodes[:, 2] > 1, 2] -= 0.5
    Rn = identity(m.n_nodes)
    saved = StrutContact(m, friction=0.3)
    saved.settle(U, Rn, 0.0)
    saved.commit(U, Rn, 0.0)
    loaded = StrutContact(m, friction=0.3)
    assert not loaded.active.any()
    loaded.load(saved.arrays())
    moved = U.copy()
    moved[m.nodes[:, 2] > 1, 0] += 0.2  # sliding: friction counts its slip from the step's start
    np.testing.assert_array_equal(saved.residual(moved, Rn, 0.0), loaded.residual(moved, Rn, 0.0))
    np.testing.assert_array_equal(saved.tangent(moved, Rn, 0.0).toarray(), loaded.tangent(moved, Rn, 0.0).toarray())
    assert saved.settle(moved, Rn, 0.0) == loaded.settle(moved, Rn, 0.0)
    assert saved.state(moved) == loaded.state(moved)
    assert saved.state(moved)["sticking_points"] + saved.state(moved)["slipping_points"] > 0


def test_a_pair_that_acted_stays_in_the_tangents_pattern_with_zeros_once_it_lets_go():
    # the tangent's pattern grows as contacts are found and does not shrink as they leave, so a
    # factorisation's analysis is kept (docs/benchmarks.md, issue 17): pressed together, then pulled
    # apart, the crossed beams' tangent keeps the pair's entries, all zero, and its values are
    # those of a contact that never touched; a checkpoint's round trip keeps the pattern too
    m = crossing_beams(90.0)
    Rn = identity(m.n_nodes)
    U = np.zeros((m.n_nodes, 3))
    U[m.nodes[:, 2] > 1, 2] -= 0.5  # 0.3 um into the lower beam
    contact = StrutContact(m)
    contact.settle(U, Rn, 0.0)
    pressed = contact.tangent(U, Rn, 0.0)
    assert np.abs(pressed.toarray()).max() > 0
    apart = np.zeros_like(U)
    apart[m.nodes[:, 2] > 1, 2] += 1.0
    contact.settle(apart, Rn, 0.0)
    assert not contact.active.any()
    released = contact.tangent(apart, Rn, 0.0)
    assert released.nnz == pressed.nnz  # the same entries stored
    np.testing.assert_array_equal(sp.csr_matrix(released).indices, sp.csr_matrix(pressed).indices)
    assert not np.any(released.data)  # every one of them zero: nothing acts
    never = StrutContact(m)
    assert never.tangent(apart, Rn, 0.0).nnz == 0 and not never.in_pattern.any()
    contact.commit(apart, Rn, 0.0)
    loaded = StrutContact(m)
    loaded.load(contact.arrays())
    assert loaded.tangent(apart, Rn, 0.0).nnz == pressed.nnz


def test_no_buckling_point_no_densification_onset():
    from pcslab.studies.crush import densification_onset

    s = np.linspace(0, 0.3, 31)
    assert np.isnan(densification_onset(s, 100 * s, 100.0, float("nan")))
    assert np.isnan(densification_onset(s, 100 * s, 100.0, None))


def test_closest_points_of_segments_are_the_brute_force_minimum():
    # reference: the distance minimised over a 401 x 401 grid of (s, t), refined by its spacing
    from pcslab.fem.segments import closest_points

    rng = np.random.default_rng(7)
    p0, a, q0, b = (rng.normal(size=(30, 3)) for _ in range(4))
    a[:3] = b[:3]  # parallel
    s, t = closest_points(p0, a, q0, b)
    grid = np.linspace(0, 1, 401)
    P = p0[:, None, None] + grid[None, :, None, None] * a[:, None, None]
    Q = q0[:, None, None] + grid[None, None, :, None] * b[:, None, None]
    brute = np.linalg.norm(P - Q, axis=-1).min(axis=(1, 2))
    got = np.linalg.norm(p0 + s[:, None] * a - q0 - t[:, None] * b, axis=1)
    assert np.all((s >= 0) & (s <= 1) & (t >= 0) & (t <= 1))
    assert np.all(got <= brute + 1e-12)  # never farther than the grid's best
    np.testing.assert_allclose(got, brute, rtol=0, atol=1e-4 * np.abs(brute).max())


def test_the_candidate_search_finds_exactly_the_pairs_of_an_all_pairs_check():
    # reference: every element pair of a 2^3 Kelvin lattice (6 elements per strut, 8 um thick, so
    # that elements near a vertex overlap as built), squashed to a
    # tenth of its height and shaken, tested one by one: different struts, no shared node, not
    # touching as built, surfaces within the margin. The search (KD-tree, the midpoints' bound,
    # the pairs touching as built found once) must return exactly these
    from pcslab.fem.segments import closest_points

    model = pl.Model(
        pl.mesh_lattice(pl.lattice("kelvin", 110.0, 2), 6), pl.CircularSection(8.0), pl.LinearElastic(5.0, 0.3)
    )
    contact = StrutContact(model)
    X, e = contact.X, contact.elements
    rng = np.random.default_rng(3)
    U = rng.normal(scale=2.0, size=X.shape)
    U[:, 2] -= 0.9 * (X[:, 2] - X[:, 2].min())

    def gaps(x, i, j):
        p0, q0 = x[e[i, 0]], x[e[j, 0]]
        s_, t_ = closest_points(p0, x[e[i, 1]] - p0, q0, x[e[j, 1]] - q0)
        d = p0 + s_[:, None] * (x[e[i, 1]] - p0) - q0 - t_[:, None] * (x[e[j, 1]] - q0)
        return np.linalg.norm(d, axis=1) - contact.radius[i] - contact.radius[j]

    i, j = np.triu_indices(len(e), k=1)
    apart = (contact.strut[i] != contact.strut[j]) & ~(e[j, :, None] == e[i, None, :]).any(axis=(1, 2))
    i, j = i[apart], j[apart]
    keep = (gaps(X, i, j) >= 0) & (gaps(X + U, i, j) < contact.margin)
    expected = np.stack([i[keep], j[keep]], axis=1)
    found = contact._candidate_pairs(X + U)
    assert len(expected) > 100  # the squash brings many struts within the margin
    np.testing.assert_array_equal(found, expected)


def test_a_cell_run_whose_struts_overlap_warns_with_the_overlap_and_the_penalty(caplog):
    # a cell solve's contact at its end overlapping 10 % of a 3 um strut (over the 5 % bound): its
    # summary says so, with the measured overlap and the penalty factor to raise, and logs it; at
    # 1 % it does not
    from types import SimpleNamespace

    from pcslab.studies.cells.formulations import strut_contact_summary

    model = SimpleNamespace(section=pl.CircularSection(3.0))

    def struts(depth_um):
        state = {"contact_pairs": 2, "max_strut_penetration_um": depth_um, "closest_axes_over_radii": 0.9}
        return SimpleNamespace(state=lambda U: state, elapsed_s=0.0, mu=0.0)

    with caplog.at_level("WARNING"):
        deep = strut_contact_summary(struts(0.3), model, None, 1.0)
    assert deep["max_strut_penetration_over_diameter"] == pytest.approx(0.1, rel=1e-12)
    assert deep["strut_contact_warning"] == (
        "struts overlapped by up to 0.3 um (10.0 % of their diameter): raise contact_penalty_factor (now 1)"
    )
    assert deep["strut_contact_warning"] in caplog.text
    assert "strut_contact_warning" not in strut_contact_summary(struts(0.03), model, None, 1.0)


def test_a_penalty_too_small_for_the_struts_warns_with_the_overlap(caplog):
    # an overlap of 10 % of the diameter at some point of the curve: the report says so, with the
    # measured overlap and the flag that helps, and logs it
    from types import SimpleNamespace

    from pcslab.studies.compression import eighth_specimen
    from pcslab.studies.crush import strut_contact_report

    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(110.0, 2), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28, 0.3)
    )
    spec = eighth_specimen(model, "y")
    s = np.linspace(0, 0.6, 7)
    state = {
        "contact_pairs": 0,
        "max_strut_penetration_um": 0.0,
        "contact_energy_uN_um": 0.0,
        "closest_axes_over_radii": 2.0,
        "contact_depth_um": 0.0,
    }
    contacts = [state] * 6 + [
        {**state, "contact_pairs": 3, "max_strut_penetration_um": 0.295, "closest_axes_over_radii": 0.9}
    ]
    with caplog.at_level("WARNING"):
        report = strut_contact_report(
            s, 10 * s, {"buckling_strain": 0.1}, 80.0, contacts, spec, SimpleNamespace(elapsed_s=1.0, mu=0.0), 4.0
        )
    assert report["max_strut_penetration_over_diameter"] == pytest.approx(0.1, rel=1e-12)
    assert "0.295 um (10.0 % of their diameter)" in report["strut_contact_warning"]
    assert "contact_penalty_factor" in report["strut_contact_warning"] and "overlapped" in caplog.text
    assert report["first_strut_contact_strain"] == pytest.approx(0.6) and report["strut_contact_share"] == 0.25


def test_a_contact_is_as_deep_as_its_shallower_element_from_the_free_faces_not_the_symmetry_planes():
    # the 1/8 corner of a 4^3 Kelvin lattice (cut at x, y, z = mid): its mid-planes are symmetry
    # planes, inside the whole specimen; its free faces and the plate are the box's far faces
    from pcslab.studies.compression import eighth_specimen
    from pcslab.studies.crush import contact_depth

    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(110.0, 4), 1), pl.CircularSection(2.95), pl.LinearElastic(5.0, 0.3)
    )
    spec = eighth_specimen(model, "y")
    lo, hi = spec.model.nodes.min(axis=0), spec.model.nodes.max(axis=0)
    on_planes = np.array([[lo + 1.0, lo + 2.0]])  # both on the symmetry planes' corner: deep inside
    np.testing.assert_allclose(contact_depth(spec, on_planes), np.min(hi - lo - 2.0), rtol=1e-12)
    near_side = np.array([[lo + 30.0, hi - [5.0, 40.0, 40.0]]])  # one element 5 um from the free x face
    assert contact_depth(spec, near_side) == pytest.approx(5.0, rel=1e-12)
    assert contact_depth(spec, np.zeros((0, 2, 3))) == 0.0
