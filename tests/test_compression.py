"""Linear compression against the spring model, the symmetry cut, and periodic homogenisation."""

import math

import numpy as np
import pytest

import pcslab as pl
from pcslab.reference import cubic_spring_modulus_Pa, kelvin_periodic_modulus_Pa
from pcslab.studies.compression import compression
from pcslab.studies.periodic import periodic_properties

ES, NU = 5.28, 0.3  # thesis Table 2.4


def model(cell, ps, t, cells, divisions=1, beam="timoshenko", inner=0.0):
    lat = pl.lattice(cell, ps, cells)
    return pl.Model(pl.mesh_lattice(lat, divisions), pl.CircularSection(t, inner), pl.LinearElastic(ES, NU), beam=beam)


@pytest.mark.parametrize("n, ps, t", [(2, 96.0, 2.55), (3, 110.0, 2.95), ((4, 3, 2), 150.0, 4.0)])
@pytest.mark.parametrize("plate", ["rough", "frictionless"])
def test_cubic_lattice_equals_the_spring_model(n, ps, t, plate):
    # thesis Eq. 2.6-2.9: vertical struts are springs in series (N_con) and parallel (N_par)
    cells = (n,) * 3 if np.isscalar(n) else n
    r = compression(model("cubic", ps, t, cells), "full", plate, strain=0.05, steps=4)
    np.testing.assert_allclose(r.E_star_Pa, cubic_spring_modulus_Pa(ES, t, ps, cells), rtol=1e-9)
    # linear: the whole curve is one straight line through the origin
    np.testing.assert_allclose(r.stress_Pa, r.E_star_Pa * r.strain, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("cell", ["kelvin", "cubic"])
@pytest.mark.parametrize("plate", ["rough", "frictionless"])
def test_eighth_corner_reproduces_the_full_specimen(cell, plate):
    m = model(cell, 100.0, 3.0, 4, divisions=3)
    full = compression(m, "full", plate, strain=0.04, steps=2)
    eighth = compression(m, "eighth", plate, strain=0.04, steps=2)
    np.testing.assert_allclose(eighth.stress_Pa, full.stress_Pa, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(eighth.poisson_ratio, full.poisson_ratio, rtol=1e-9, atol=1e-12)
    # the corner carries a quarter of the plate force, over half the height
    np.testing.assert_allclose(4 * eighth.plate_force_uN, full.plate_force_uN, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(2 * eighth.height_um, full.height_um, rtol=1e-15)


def test_eighth_needs_even_cells():
    with pytest.raises(pl.InputError, match=r"even number of cells per axis, got \[3, 3, 3\]"):
        compression(model("kelvin", 100.0, 3.0, 3), "eighth")


@pytest.mark.parametrize("ps, t", [(110.0, 2.95), (96.0, 2.55), (150.0, 3.0)])
def test_periodic_kelvin_equals_closed_form(ps, t):
    # Zhu, Knott & Mills 1997, [001] loading, Euler-Bernoulli bending + axial
    l = ps / (2 * math.sqrt(2))
    expected = kelvin_periodic_modulus_Pa(ES, t, l)
    eb = periodic_properties(model("kelvin", ps, t, 1, beam="euler-bernoulli"), "y")
    np.testing.assert_allclose(eb.E_star_Pa, expected, rtol=1e-6)
    timo = periodic_properties(model("kelvin", ps, t, 1), "y")
    assert 0.95 * expected < timo.E_star_Pa < expected  # shear deformation softens it a little
    # cubic symmetry of the Kelvin foam: the same modulus along x, y, z; nu ~ 0.5 for [001] (ZKM 1997)
    for axis in "xz":
        np.testing.assert_allclose(
            periodic_properties(model("kelvin", ps, t, 1), axis).E_star_Pa, timo.E_star_Pa, rtol=1e-9
        )
    np.testing.assert_allclose(timo.poisson_ratio, 0.5, atol=0.01)


def test_periodic_cubic_modulus_and_rve_size():
    m = model("cubic", 96.0, 2.55, 1)
    p = periodic_properties(m, "y")
    # one strut of area A per cell face Ps^2 carries the load: E* = Es A / Ps^2, no lateral coupling
    np.testing.assert_allclose(p.E_star_Pa, ES * 1e6 * math.pi * 2.55**2 / 4 / 96.0**2, rtol=1e-10)
    np.testing.assert_allclose(p.poisson_ratio, 0.0, atol=1e-12)
    # the RVE size does not matter for a periodic lattice
    np.testing.assert_allclose(periodic_properties(m, "y", cells=2).E_star_Pa, p.E_star_Pa, rtol=1e-9)


def test_periodic_shear_modulus_of_kelvin_is_isotropic_in_its_axes():
    p = periodic_properties(model("kelvin", 110.0, 2.95, 1, beam="euler-bernoulli"), "y")
    g = list(p.shear_moduli_Pa.values())
    np.testing.assert_allclose(g, g[0], rtol=1e-9)
    assert 0 < g[0] < p.E_star_Pa


def test_finite_kelvin_specimens_approach_the_periodic_value():
    per = periodic_properties(model("kelvin", 110.0, 2.95, 1), "y").E_star_Pa
    errors = []
    for n in (2, 4, 6):
        r = compression(model("kelvin", 110.0, 2.95, n), "eighth" if n % 2 == 0 else "full", "frictionless")
        errors.append(abs(r.E_star_Pa / per - 1))
    assert errors[0] > errors[1] > errors[2]


def test_pipe_and_solid_sections_agree_like_the_thesis_table_3_1():
    # a 0.1 nm bore changes A (and Cowper's k) by (1e-4 / 2.95)^2 ~ 1e-9 and I by ~1e-18: the same
    # E* to 1e-8 (the thesis' ANSYS Beam188 and Pipe288 differed by 0.21 %, Table 3.1)
    solid = compression(model("kelvin", 110.0, 2.95, 2), "eighth")
    pipe = compression(model("kelvin", 110.0, 2.95, 2, inner=1e-4), "eighth")
    np.testing.assert_allclose(pipe.E_star_Pa, solid.E_star_Pa, rtol=1e-8)


def test_bad_compression_input():
    m = model("cubic", 100.0, 3.0, 2)
    with pytest.raises(pl.InputError, match="unknown specimen 'half'"):
        compression(m, "half")
    with pytest.raises(pl.InputError, match="unknown plate 'sticky'"):
        compression(m, "full", "sticky")
    with pytest.raises(pl.InputError, match=r"strain must lie in \(0, 1\), got 1.5"):
        compression(m, "full", strain=1.5)
