"""Coulomb friction between struts (pcslab.fem.strut_friction): its tangent against finite
differences in stick and in slip, and two clamped beams, one slid across the other, against beam
theory (stick) and Coulomb's law (slip)."""

import numpy as np
import pytest

import pcslab as pl
from pcslab.errors import InputError
from pcslab.fem.nonlinear import CorotationalProblem
from pcslab.fem.strut_contact import StrutContact
from tests.test_strut_contact import E, central_differences, crossing_beams, identity

MU = 0.3


def _pressed(angle, mu=MU, offset=0.0):
    """Two crossing beams, the upper 0.3 um into the lower, committed there (the step's start)."""
    m = crossing_beams(angle, offset_um=offset)
    contact = StrutContact(m, friction=mu)
    rng = np.random.default_rng(0)
    U = rng.normal(scale=0.02, size=(m.n_nodes, 3))
    U[m.nodes[:, 2] > 1, 2] -= 0.5
    Rn = identity(m.n_nodes)
    assert contact.settle(U, Rn, 0.0)
    contact.commit(U, Rn, 0.0)  # the pressing slid the points: their forces are on Coulomb's cone ...
    contact.Q0 *= 0.5  # ... halved, inside it, so that a small slide sticks
    contact._keep_step_start()
    return m, contact, U, Rn


@pytest.mark.parametrize("angle", [90.0, 45.0, 15.0, 0.0])  # point, blended, line contact
@pytest.mark.parametrize("slide_um", [1e-4, 0.5])  # stick, slip
def test_the_friction_tangent_is_the_derivative_of_the_forces(angle, slide_um):
    # reference: central differences of the contact forces with friction (step 1e-6 um)
    m, contact, U0, Rn = _pressed(angle, offset=2.0)
    U = U0.copy()
    U[m.nodes[:, 2] > 1, 0] += slide_um  # the upper beam slid along x
    U[m.nodes[:, 2] > 1, 1] += 0.3 * slide_um
    contact.settle(U, Rn, 0.0)
    q, *_, slipping = contact._friction_now(U)
    assert np.abs(q).max() > 0
    assert slipping.all() if slide_um > 0.1 else not slipping.any()
    K = contact.tangent(U, Rn, 0.0).toarray()
    fd = central_differences(contact, m, U, Rn)
    np.testing.assert_allclose(K, fd, rtol=0, atol=1e-7 * np.abs(K).max())
    if slide_um > 0.1:
        assert not contact.symmetric_tangent and np.abs(K - K.T).max() > 1e-6 * np.abs(K).max()


def _slid_across(slide_um, mu=MU, steps=8):
    """A clamped beam along y pressed onto a clamped beam along x (crossing at their mid-spans) and
    slid along x by ``slide_um``, both at once (proportional loading); returns the problem, the
    upper beam's support reactions and the two beams' bending stiffnesses."""
    L, L_top, gap, delta, D = 60.0, 80.0, 0.05, 0.3, 3.0
    m = crossing_beams(90.0, gap_um=gap, D=D, L=L, divisions=10, L_top=L_top)
    bc = (
        pl.Constraints()
        .fix([0, 1], ["ux", "uy", "uz", "rx", "ry", "rz"])
        .fix([2, 3], ["uy", "rx", "ry", "rz"])
        .prescribe([2, 3], "uz", -delta)
        .prescribe([2, 3], "ux", slide_um)
    )
    contact = StrutContact(m, friction=mu)
    p = CorotationalProblem(m, bc, contributions=[contact])
    res = p.solve(steps=steps)
    assert res.success, res.message
    inertia = np.pi * D**4 / 64
    k_b, k_t = (192 * E * inertia / length**3 for length in (L, L_top))  # clamped-clamped at mid-span
    return p, contact, p.reactions()[[2, 3]], k_b, k_t, (delta, gap)


def test_a_beam_slid_across_another_slips_at_mu_times_the_normal_force():
    # Coulomb: once slipping, the tangential force is mu N. The upper beam is held by its supports
    # and the contact alone, so their reaction, split along the contact normal n (from the closest
    # points of the two axes) and across it, is N and mu N, to the solver's tolerance. Along z and
    # x it is mu only up to the normal's tilt (the lower beam's slope where the point slid to,
    # about 1e-3 here: 24 w_mid e / L^2 for a clamped beam, e = 2 um off mid-span).
    p, contact, r, *_ = _slid_across(2.0)
    assert contact.state(p.U)["slipping_points"] >= 1 and contact.state(p.U)["sticking_points"] == 0
    _, _, p0, q0, a, b, s, t, *_ = contact._active_points(p.X + p.U)
    d = p0 + s[:, None] * a - q0 - t[:, None] * b
    n = d / np.linalg.norm(d, axis=1)[:, None]
    # the upper beam's two mid-span elements touch at their common node, their normals turned by
    # +-2e-3 rad about x (the beam's sag): split along their mean, the error is of their square
    assert len(n) == 2 and np.abs(n[0] - n[1]).max() < 1e-2
    n = n.mean(axis=0) / np.linalg.norm(n.mean(axis=0))
    R = r[:, :3].sum(axis=0)
    R_n = R @ n
    R_t = np.linalg.norm(R - R_n * n)
    np.testing.assert_allclose(R_t / abs(R_n), MU, rtol=1e-4)
    N, T = -r[:, 2].sum(), r[:, 0].sum()  # the supports push the beam down, and pull it back
    np.testing.assert_allclose(T / N, MU, rtol=5e-3)
    frictionless = _slid_across(2.0, mu=0.0)[2]
    assert abs(frictionless[:, 0].sum()) < 1e-3 * N  # without friction no tangential force


def test_a_beam_that_sticks_bends_as_a_clamped_beam_loaded_at_mid_span():
    # a small slide: the contact point holds (stick), so the upper beam bends sideways as a beam
    # clamped at both ends with its mid-span held: T = k_t (1 - lam0) slide, where lam0 = gap /
    # delta is the load factor at first touch (the slide before it is free), in series with the
    # lower beam's axial stiffness (4 E A / L, clamped ends) and the tangential penalty. Within
    # 1e-2: the upper beam's sag (0.18 um, a quarter of its radius of gyration) stretches it, and
    # that membrane force stiffens its sideways bending (0.5 % measured)
    slide = 0.02
    p, contact, r, _, k_t, (delta, gap) = _slid_across(slide, steps=16)
    N, T = -r[:, 2].sum(), r[:, 0].sum()
    assert contact.state(p.U)["sticking_points"] >= 1 and contact.state(p.U)["slipping_points"] == 0
    assert T < MU * N
    A = np.pi * 3.0**2 / 4
    k_axial = 4 * E * A / 60.0
    expected = (1 - gap / delta) * slide / (1 / k_t + 1 / k_axial + 1 / contact.k)
    np.testing.assert_allclose(T, expected, rtol=1e-2)


def test_without_friction_the_contact_is_the_frictionless_one_bit_for_bit():
    m = crossing_beams(45.0, offset_um=2.0)
    U = np.random.default_rng(3).normal(scale=0.02, size=(m.n_nodes, 3))
    U[m.nodes[:, 2] > 1, 2] -= 0.5
    Rn = identity(m.n_nodes)
    a, b = StrutContact(m), StrutContact(m, friction=0.0)
    for c in (a, b):
        c.settle(U, Rn, 0.0)
    assert np.array_equal(a.residual(U, Rn, 0.0), b.residual(U, Rn, 0.0))
    assert a.symmetric_tangent and b.symmetric_tangent and "slipping_points" not in b.state(U)


def test_a_negative_friction_coefficient_is_refused():
    with pytest.raises(InputError, match="-0.1"):
        StrutContact(crossing_beams(90.0), friction=-0.1)


def test_a_compression_with_strut_friction_reports_it(tmp_path):
    # the 2^3 Kelvin corner pressed until its struts touch (first contact near 0.41 strain), with
    # friction: the summary tells the coefficient and the points sticking and slipping at the end.
    # Until the first contact the curve is the frictionless one up to Newton's tolerance (1e-6 of
    # the loads' scale): friction's tangent is factorised by LU, not LDL^T, so the two runs stop at
    # different iterates (1e-8 measured up to buckling, 4e-4 past it, where the buckled branch
    # takes the difference as an imperfection)
    import json

    import pandas as pd

    from pcslab.cli.main import main

    argv = ["compress", "--formulation", "corotational", "--contact", "--cells", "2", "--strain", "0.45", "--no-plot"]
    runs = {}
    for name, extra in (("rough", ["--strut-friction", "0.3"]), ("smooth", [])):
        assert main([*argv, *extra, "--out", str(tmp_path / name)]) == 0
        summary = json.loads((tmp_path / name / "summary.json").read_text())
        runs[name] = summary, pd.read_csv(tmp_path / name / "curve.csv")
    (s, rough), (smooth_summary, smooth) = runs["rough"], runs["smooth"]
    assert s["strut_friction"] == 0.3 and s["sticking_points"] + s["slipping_points"] >= 1
    assert s["strut_friction_force_uN"] > 0 and "slipping_points" not in smooth_summary
    # the strains both runs stopped at (their stabilised steps may differ past buckling)
    both = rough.merge(smooth, on="strain", suffixes=("_rough", "_smooth"))
    elastic = both["strain"] < s["buckling_strain"]
    before = both["strain"] < s["first_strut_contact_strain"]
    assert elastic.sum() >= 3 and before.sum() > 10
    np.testing.assert_allclose(both["stress_Pa_rough"][elastic], both["stress_Pa_smooth"][elastic], rtol=1e-6)
    np.testing.assert_allclose(both["stress_Pa_rough"][before], both["stress_Pa_smooth"][before], rtol=3e-3)
    assert s["E_star_Pa"] == pytest.approx(smooth_summary["E_star_Pa"], rel=1e-8)


def test_cells_with_strut_friction_run_on_the_active_set():
    # found in review: the cells' contact took the smooth law, which refuses friction, so a cell run
    # with --strut-friction stopped in the solve. Friction now takes the active set (its points
    # stick or slip). 10 cells of 100 nN that fold nothing: the numbers of the run without contact
    # (no contact, no force) up to Newton's tolerance, since friction's tangent is factorised by LU,
    # not LDL^T, and the two stop at different iterates (3e-8 relative measured on k_ce)
    from pcslab.studies.cells import CellsConfig, CellStudy

    keys = {"formulation": "corotational", "cells": 2, "fine_divisions": 4, "cell_force_nn": 100, "cell_count": 10}
    keys["cell_space_radius_um"] = 80
    rough = CellStudy(CellsConfig(contact=True, strut_friction=0.3, **keys)).run([0])[0].summary
    free = CellStudy(CellsConfig(**keys)).run([0])[0].summary
    assert rough["strut_friction"] == 0.3 and rough["strut_contact_pairs"] == 0
    for key in ("k_ce_median_N_per_m", "k_ce_q25_N_per_m", "k_ce_q75_N_per_m", "percent_area_contraction"):
        assert rough[key] == pytest.approx(free[key], rel=1e-5), key
