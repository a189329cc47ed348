"""The Kelvin lattice's dilute limit against published closed forms (periodic round struts).

For round struts of diameter t and length l the relative density is (3 pi / (8 sqrt 2)) (t/l)^2
and Zhu, Knott & Mills' (1997) bending stiffness E[001] = 6 sqrt 2 Es I / l^4 (I = pi t^4 / 64)
gives E / (Es rho^2) -> 0.600 as rho -> 0 (their Plateau-border strut gives 1.009); nu[001] ->
0.5; and under hydrostatic load the struts only stretch, K -> Es rho / 9 (Gibson & Ashby's
stretch-dominated bulk modulus of a foam whose struts take a third of the load each way).
"""

import numpy as np
import pytest

import pcslab as pl
from pcslab.geometry.density import periodic_relative_density, thickness_for_relative_density
from pcslab.studies.periodic import PeriodicCell

ES = 5.28


# the closed forms are Euler-Bernoulli bending; Timoshenko struts add shear flexibility of order
# (t/l)^2, which at rho 0.005 (t/l 0.078) lowers E by 1.7 % (measured), so its tolerance is 2 % there
@pytest.mark.parametrize(
    "beam, rho, e_rtol",
    [
        ("euler-bernoulli", 0.002, 0.01),
        ("euler-bernoulli", 0.005, 0.01),
        ("timoshenko", 0.002, 0.01),
        ("timoshenko", 0.005, 0.02),
    ],
)
def test_dilute_kelvin_moduli(beam, rho, e_rtol):
    period = pl.kelvin_lattice(110.0, 1)
    t = thickness_for_relative_density(period, rho, "periodic")
    np.testing.assert_allclose(periodic_relative_density(period, t), rho, rtol=1e-12)
    model = pl.Model(pl.mesh_lattice(period, 1), pl.CircularSection(t), pl.LinearElastic(ES, 0.3), beam=beam)
    c = PeriodicCell(model).elastic_constants()
    np.testing.assert_allclose(c["E_y_Pa"] / (ES * 1e6 * rho**2), 0.600, rtol=e_rtol)
    np.testing.assert_allclose(c["nu_yx"], 0.50, atol=0.01)
    np.testing.assert_allclose(c["K_Pa"], ES * 1e6 * rho / 9, rtol=0.01)


def test_bulk_modulus_of_a_cubic_solid_is_c11_plus_2_c12_over_3():
    # the compliance route against the stiffness matrix's own cubic-symmetry formula
    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(110.0, 1), 1), pl.CircularSection(2.95), pl.LinearElastic(ES, 0.3)
    )
    cell = PeriodicCell(model)
    C = cell.stiffness_matrix()
    np.testing.assert_allclose(cell.elastic_constants()["K_Pa"], (C[0, 0] + 2 * C[0, 1]) / 3 * 1e6, rtol=1e-10)
