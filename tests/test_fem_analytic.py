"""Single struts against beam theory (Timoshenko & Gere, Mechanics of Materials; Cowper 1966)."""

import math

import numpy as np
import pytest

import pcslab as pl
from tests.fem_helpers import NU, D, E, random_rotation, strut_model

L = 40.0
G = E / (2 * (1 + NU))
SEC = pl.CircularSection(D)
A, I, J = SEC.area_um2, SEC.second_moment_um4, SEC.polar_moment_um4
K_SHEAR = 6 * (1 + NU) / (7 + 6 * NU)  # Cowper's solid circle


def cantilever(load, beam="timoshenko", divisions=1, direction=(1, 0, 0), Q=None):
    """Fixed at vertex 0, ``load`` (6 components, local/global along x) at vertex 1."""
    Q = np.eye(3) if Q is None else Q
    model = strut_model((0, 0, 0), Q @ (L * np.asarray(direction, float)), divisions, beam)
    f = np.asarray(load, float)
    loads = pl.Loads().force([1], *(Q @ f[:3]), *(Q @ f[3:]))
    sol = pl.solve_linear(model, pl.Constraints().fix([0]), loads)
    return model, sol


@pytest.mark.parametrize("divisions", [1, 10])
@pytest.mark.parametrize("beam, shear", [("euler-bernoulli", 0.0), ("timoshenko", 1.0)])
def test_tip_force(beam, shear, divisions):
    # round-off: 10 elements condensed accumulate ~1e-12 relative
    P = 2e-3
    _, sol = cantilever([0, P, 0, 0, 0, 0], beam, divisions)
    # tip deflection P L^3 / 3EI (+ P L / k G A for Timoshenko); section rotation P L^2 / 2EI
    np.testing.assert_allclose(
        sol.displacements[1, 1], P * L**3 / (3 * E * I) + shear * P * L / (K_SHEAR * G * A), rtol=1e-10
    )
    np.testing.assert_allclose(sol.rotations[1, 2], P * L**2 / (2 * E * I), rtol=1e-10)
    # root reaction and bending moment balance the load
    np.testing.assert_allclose(sol.reactions[0, 1], -P, rtol=1e-10)
    np.testing.assert_allclose(sol.reactions[0, 5], -P * L, rtol=1e-10)
    # outer-fibre stress at the root: M c / I
    np.testing.assert_allclose(sol.max_fibre_stress.max(), P * L * (D / 2) / I, rtol=1e-10)


@pytest.mark.parametrize("divisions", [1, 10])
@pytest.mark.parametrize("beam", ["euler-bernoulli", "timoshenko"])
def test_tip_moment(beam, divisions):
    M = 0.05
    _, sol = cantilever([0, 0, 0, 0, M, 0], beam, divisions)
    # moment about local y bends in the x-z plane: w = -M L^2 / 2EI, theta_y = M L / EI (no shear)
    np.testing.assert_allclose(sol.displacements[1, 2], -M * L**2 / (2 * E * I), rtol=1e-10)
    np.testing.assert_allclose(sol.rotations[1, 1], M * L / (E * I), rtol=1e-10)


def test_axial_and_torsion():
    P, T = 1e-2, 3e-2
    _model, sol = cantilever([P, 0, 0, T, 0, 0])
    np.testing.assert_allclose(sol.displacements[1, 0], P * L / (E * A), rtol=1e-12)  # P L / E A
    np.testing.assert_allclose(sol.rotations[1, 0], T * L / (G * J), rtol=1e-12)  # T L / G J
    np.testing.assert_allclose(sol.axial_force, P, rtol=1e-12)
    np.testing.assert_allclose(sol.end_forces[:, :, 3], T, rtol=1e-12)
    # strain energy of both: P^2 L / 2EA + T^2 L / 2GJ
    np.testing.assert_allclose(sol.strain_energy, P**2 * L / (2 * E * A) + T**2 * L / (2 * G * J), rtol=1e-12)


@pytest.mark.parametrize("beam", ["euler-bernoulli", "timoshenko"])
def test_one_or_ten_elements_same_end_response(rng, beam):
    load = rng.normal(size=6) * [1e-3, 1e-3, 1e-3, 1e-2, 1e-2, 1e-2]
    _, s1 = cantilever(load, beam, 1, direction=(0.3, -0.5, 0.8))
    _, s10 = cantilever(load, beam, 10, direction=(0.3, -0.5, 0.8))
    np.testing.assert_allclose(s10.u.reshape(-1, 6)[:2], s1.u.reshape(-1, 6)[:2], rtol=1e-10, atol=1e-14)


def test_rotated_cantilever_rotates_the_answer(rng):
    Q = random_rotation(rng)
    load = [1e-3, 2e-3, -1e-3, 1e-2, 0, 2e-2]
    _, s0 = cantilever(load)
    _, s1 = cantilever(load, Q=Q)
    np.testing.assert_allclose(s1.displacements[1], Q @ s0.displacements[1], rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(s1.rotations[1], Q @ s0.rotations[1], rtol=1e-10, atol=1e-13)


def test_pipe_section_properties():
    s = pl.CircularSection(4.0, 2.0)
    np.testing.assert_allclose(s.area_um2, math.pi * (16 - 4) / 4, rtol=1e-15)
    np.testing.assert_allclose(s.second_moment_um4, math.pi * (256 - 16) / 64, rtol=1e-15)
    np.testing.assert_allclose(s.polar_moment_um4, math.pi * (256 - 16) / 32, rtol=1e-15)
    # Cowper 1966: solid circle 6(1+nu)/(7+6nu); thin-walled tube limit 2(1+nu)/(4+3nu)
    np.testing.assert_allclose(pl.CircularSection(4.0).shear_coefficient(0.3), 7.8 / 8.8, rtol=1e-15)
    np.testing.assert_allclose(pl.CircularSection(4.0, 4.0 - 1e-9).shear_coefficient(0.3), 2.6 / 4.9, rtol=1e-8)
    # the thesis' Pipe288 with a 0.1 nm bore is the solid strut to 1e-10
    pipe = pl.pipe_section(2.95)
    np.testing.assert_allclose(pipe.second_moment_um4, pl.solid_section(2.95).second_moment_um4, rtol=1e-15)


def test_pipe_cantilever():
    P = 1e-3
    model = strut_model((0, 0, 0), (L, 0, 0), beam="euler-bernoulli", inner=2.0)
    sol = pl.solve_linear(model, pl.Constraints().fix([0]), pl.Loads().force([1], fz=P))
    Ip = pl.CircularSection(D, 2.0).second_moment_um4
    np.testing.assert_allclose(sol.displacements[1, 2], P * L**3 / (3 * E * Ip), rtol=1e-12)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: pl.CircularSection(-1.0), "section diameter must be positive, got -1.0 um"),
        (lambda: pl.CircularSection(2.0, 3.0), r"inner diameter 3.0 um must lie in \[0, outer diameter 2.0 um\)"),
        (lambda: pl.LinearElastic(-5.0), "strut modulus must be positive, got -5.0 MPa"),
        (lambda: pl.LinearElastic(5.0, 0.5), r"poisson_ratio must lie in \(-1, 0.5\), got 0.5"),
        (lambda: strut_model((0, 0, 0), (1, 0, 0), diameter=2.0), "strut thickness 2.0 um must be smaller"),
        (lambda: strut_model((0, 0, 0), (L, 0, 0), beam="bernoulli"), "unknown beam theory 'bernoulli'"),
    ],
)
def test_bad_element_input(make, match):
    with pytest.raises(pl.InputError, match=match):
        make()
