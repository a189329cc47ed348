"""Node-to-plane contact with the rigid plates: closed forms, the tangent, and the Kelvin crush."""

import numpy as np
import pytest

import pcslab as pl
from pcslab.fem.nonlinear import CorotationalProblem
from pcslab.fem.plate_contact import PlateContact, contact_penalty
from pcslab.studies.compression import eighth_specimen, full_specimen
from pcslab.studies.crush import crush
from tests.fem_helpers import line_model

E, NU, D = 5.0, 0.3, 3.0  # the strut of tests.fem_helpers.line_model


def test_bar_pulled_against_a_plane_stops_there_and_the_plane_takes_the_rest():
    # a vertical bar (root fixed) pulled up by P, whose end would rise P L / EA = 2 gap: the plane at
    # gap above it stops it. Bar and penalty are springs in parallel on the end's travel u, so
    # EA u / L + k (u - gap) = P: u = (P + k gap) / (EA / L + k), exact for a corotational bar in
    # pure stretch (its axial force is EA (l - L) / L)
    L, gap = 50.0, 0.2
    m = line_model([[0, 0, 0], [0, L, 0]])
    EA = E * np.pi * D**2 / 4
    P = 2 * gap * EA / L
    k = contact_penalty(m)
    np.testing.assert_allclose(k, 1e3 * EA / L, rtol=1e-12)  # PENALTY_FACTOR x the element's EA / L
    plane = PlateContact(m.nodes, [1], axis=1, plane_um=L + gap, side=1, penalty=k)
    F = pl.Loads().force([1], fy=P).vector(m.n_dofs)
    p = CorotationalProblem(m, pl.Constraints().fix([0]), F, contributions=[plane])
    assert p.solve(steps=4).success
    u = (P + k * gap) / (EA / L + k)
    np.testing.assert_allclose(p.U[1], [0.0, u, 0.0], rtol=0, atol=1e-9 * u)
    contact = plane.normal_force(p.U, p.lam)
    np.testing.assert_allclose(contact, k * (u - gap), rtol=1e-6)
    # the penetration is the contact force over k, here (P - EA gap / L) / k = 5e-4 gap
    np.testing.assert_allclose(plane.penetration(p.U, p.lam), [contact / k], rtol=1e-9)
    assert plane.penetration(p.U, p.lam)[0] < 1e-3 * gap
    # equilibrium: the root's reaction and the plane's push balance the load
    np.testing.assert_allclose(-p.reactions()[0, 1] + contact, P, rtol=1e-6)


@pytest.mark.parametrize("stick", [False, True])
def test_cantilever_tip_pressed_onto_a_plane_is_a_propped_cantilever(stick):
    # a horizontal cantilever (L = 100 um) under a tip load P that alone would deflect it
    # P L^3 / 3EI = 4 um; a plane 1 um below the tip holds it there. Small-deflection theory
    # (a propped cantilever with the tip displacement delta prescribed): the beam carries
    # 3 EI delta / L^3 and the plane the rest, P - 3 EI delta / L^3; geometric nonlinearity at
    # delta / L = 1 % changes that by ~(delta / L)^2, so rtol 1e-3 on a frictionless plane. On a
    # rough one the tip sticks where it touched, and the beam's shortening as its shape changes
    # from the cantilever's to the propped one's is held: a membrane tension (measured 1.7 % of P
    # in the vertical split), so there only equilibrium, which holds whatever the deflection
    L, delta, n = 100.0, 1.0, 10
    x = np.linspace(0, L, n + 1)
    m = line_model(np.column_stack([x, np.zeros(n + 1), np.zeros(n + 1)]))
    EI = E * np.pi * D**4 / 64
    P = 4.0 * 3 * EI / L**3
    k = contact_penalty(m)
    plane = PlateContact(m.nodes, np.arange(1, n + 1), axis=1, plane_um=-delta, side=-1, penalty=k, stick=stick)
    F = pl.Loads().force([n], fy=-P).vector(m.n_dofs)
    p = CorotationalProblem(
        m, pl.Constraints().fix([0]).fix(np.arange(n + 1), ["uz", "rx", "ry"]), F, contributions=[plane]
    )
    assert p.solve(steps=8).success
    np.testing.assert_array_equal(plane.in_contact(), [n])  # only the tip touches
    contact = plane.normal_force(p.U, p.lam)
    g = plane.penetration(p.U, p.lam)
    assert g.max() <= contact / k * (1 + 1e-9) and g.max() < 1e-4 * delta  # stopped at the plane
    # equilibrium: root reaction + the plane's push = P; along the beam, the root's reaction
    # balances the plane's in-plane hold (zero on a frictionless plane)
    np.testing.assert_allclose(p.reactions()[0, 1] + contact, P, rtol=1e-6)
    hold = plane.residual(p.U, p.Rn, p.lam)[6 * n]
    np.testing.assert_allclose(p.reactions()[0, 0], hold, rtol=1e-6, atol=1e-8 * P)  # Newton: 1e-8 of P
    if stick:
        assert abs(hold) > 1e-3 * P
    else:
        assert hold == 0.0
        np.testing.assert_allclose(contact, P - 3 * EI * delta / L**3, rtol=1e-3)


def test_contact_tangent_and_load_rate_against_finite_differences(rng):
    # the residual of a fixed active set against central differences: d/dU (k on the contact dofs'
    # diagonal) and d/dlam (-k travel on the normal dof). Exact for a penalty linear in U and lam,
    # so the differences agree to round-off
    X = rng.uniform(0, 10, size=(12, 3))
    nodes = np.arange(2, 12)
    plane = PlateContact(X, nodes, axis=2, plane_um=6.0, travel_um=-3.0, side=1, penalty=250.0, stick=True)
    U = rng.normal(scale=0.5, size=X.shape)
    Rn = np.broadcast_to(np.eye(3), (12, 3, 3))
    lam = 0.4
    plane.commit(np.zeros_like(X), Rn, 0.0)
    assert plane.settle(U, Rn, lam)  # nodes beyond the plane join the set
    on = plane.in_contact()
    assert 0 < len(on) < len(nodes)
    K = plane.tangent(U, Rn, lam).toarray()
    h = 1e-6
    fd = np.zeros((6 * 12, 6 * 12))
    for dof in range(6 * 12):
        if dof % 6 >= 3:
            continue  # rotations: the contact does not depend on them (tangent column zero)
        dU = np.zeros(6 * 12)
        dU[dof] = h
        dU = dU.reshape(-1, 6)[:, :3]
        fd[:, dof] = (plane.residual(U + dU, Rn, lam) - plane.residual(U - dU, Rn, lam)) / (2 * h)
    np.testing.assert_allclose(K, fd, rtol=0, atol=1e-7 * plane.k)
    assert np.count_nonzero(K) == 3 * len(on)  # normal and two in-plane dofs of each node in contact
    rate = (plane.residual(U, Rn, lam + h) - plane.residual(U, Rn, lam - h)) / (2 * h)
    np.testing.assert_allclose(plane.load_rate(U, Rn, lam), rate, rtol=0, atol=1e-7 * plane.k)


def test_settle_revert_and_grazing_nodes():
    X = np.array([[0.0, 0, 0], [0.0, 1, 0], [1.0, 1, 0]])
    Rn = np.broadcast_to(np.eye(3), (3, 3, 3))
    plane = PlateContact(X, [1, 2], axis=1, plane_um=1.5, side=1, penalty=10.0)
    U = np.zeros((3, 3))
    U[1, 1] = 0.6  # node 1 beyond by 0.1
    assert plane.settle(U, Rn, 0.0) and not plane.settle(U, Rn, 0.0)
    np.testing.assert_array_equal(plane.in_contact(), [1])
    plane.revert()  # a failed step: back to the last converged set (none)
    assert len(plane.in_contact()) == 0
    plane.settle(U, Rn, 0.0)
    U[1, 1] = 0.4  # pulled: leaves
    assert plane.settle(U, Rn, 0.0) and len(plane.in_contact()) == 0
    U[1, 1] = 0.6  # beyond again in the same step: joins and, a grazing node, stays for the step
    assert plane.settle(U, Rn, 0.0)
    U[1, 1] = 0.4
    assert not plane.settle(U, Rn, 0.0)
    np.testing.assert_array_equal(plane.in_contact(), [1])
    with pytest.raises(pl.InputError, match="side must be"):
        PlateContact(X, [1], axis=1, plane_um=0.0, side=0)


@pytest.fixture(scope="module")
def readme_crushes():
    # the README's Kelvin crush: 4^3 cells, 2 elements per strut, 0.5 um imperfection (seed 0),
    # rough plate, 80 initial steps to 0.8, stabilisation 1e-3; with and without plate contact
    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(110.0, 4), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28, 0.3)
    )
    spec = eighth_specimen(model, "y", imperfection_um=0.5, seed=0)
    on = crush(spec, "rough", 0.8, steps=80, stabilisation=1e-3)
    off = crush(spec, "rough", 0.8, steps=80, stabilisation=1e-3, plate_contact=False)
    return spec, on, off


@pytest.mark.slow
def test_kelvin_crush_keeps_every_node_behind_the_plate(readme_crushes):
    spec, on, off = readme_crushes
    # without contact, struts pass through the plate (the issue: 95 of 384 nodes, up to 70 um)
    assert off.success and off.plate_contact_nodes > 50 and off.max_plate_penetration_um > 10.0
    assert on.success and on.strain[-1] == pytest.approx(0.8)
    assert on.contact_nodes.max() > 0 and on.first_contact_strain < 0.5  # contact happens
    # the deepest node over the run is its contact force / k beyond the plane; k = 1e3 max EA / L
    # (1,883 uN/um) and a node's push is below the plate force, so below max force / k (5e-4 um)
    k = on.plates[0].k
    assert on.max_plate_penetration_um <= on.plate_force_uN.max() / k
    assert on.max_plate_penetration_um < 1e-3 * 2.95  # a thousandth of the strut thickness
    assert (spec.model.nodes[:, 1] + on.final_displacements_um[:, 1]).max() <= on.plates[0].plane_at(
        1.0
    ) + on.max_plate_penetration_um


@pytest.mark.slow
def test_kelvin_crush_is_unchanged_until_the_first_contact(readme_crushes):
    # until a node touches the plate the contact term is zero, so the path is the same, step for
    # step, as without it (rtol 1e-9: the same arithmetic)
    _, on, off = readme_crushes
    before = int(np.argmax(on.contact_nodes > 0))
    assert before > 10
    np.testing.assert_allclose(on.strain[:before], off.strain[:before], rtol=1e-9)
    np.testing.assert_allclose(on.stress_Pa[:before], off.stress_Pa[:before], rtol=1e-9)
    np.testing.assert_allclose(on.E_star_Pa, off.E_star_Pa, rtol=1e-9)
    # past it the plate force counts the contact forces: the curve carries on without a jump
    jump = abs(on.stress_Pa[before] - on.stress_Pa[before - 1])
    assert jump < 0.2 * on.stress_Pa[before - 1]


@pytest.mark.slow
def test_full_specimen_frictionless_plates_both_hold():
    # the full 2^3 specimen between frictionless plates to 0.6: no node passes the top plate
    # (moving) or the bottom one (fixed), and both carry contact forces
    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(110.0, 2), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28, 0.3)
    )
    spec = full_specimen(model, "y", imperfection_um=0.5, seed=0)
    r = crush(spec, "frictionless", 0.6, steps=60, stabilisation=1e-3)
    assert r.success and r.strain[-1] == pytest.approx(0.6)
    top, bottom = r.plates
    assert len(top.in_contact()) > 0 and len(bottom.in_contact()) > 0
    for plate in (top, bottom):
        assert plate.penetration(r.final_displacements_um, 1.0).max() < 1e-3 * 2.95
    assert r.max_plate_penetration_um < 1e-3 * 2.95
