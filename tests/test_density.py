"""Relative density and porosity: closed forms, the thesis' Eq. 1.3-1.4, inverses."""

import math

import numpy as np
import pytest

import pcslab as pl
from tests.test_lattice import cubic_counts, kelvin_counts


@pytest.mark.parametrize("n, ps, t", [(1, 100.0, 3.0), (3, 96.0, 2.55), (5, 150.0, 4.0)])
def test_cubic_relative_density_closed_form(n, ps, t):
    _, struts = cubic_counts(n, n, n)
    expected = struts * ps * math.pi * t**2 / 4 / (n * ps) ** 3  # cylinders of length Ps / box
    np.testing.assert_allclose(pl.relative_density(pl.cubic_lattice(ps, n), t), expected, rtol=1e-12)


@pytest.mark.parametrize("n, ps, t", [(1, 150.0, 3.0), (4, 110.0, 2.95), (7, 150.0, 3.0)])
def test_kelvin_relative_density_closed_form(n, ps, t):
    _, struts = kelvin_counts(n, n, n)
    length = ps / (2 * math.sqrt(2))
    expected = struts * length * math.pi * t**2 / 4 / (n * ps) ** 3
    np.testing.assert_allclose(pl.relative_density(pl.kelvin_lattice(ps, n), t), expected, rtol=1e-12)


def test_periodic_density_is_the_large_lattice_limit():
    # Kelvin: 24 struts of length Ps/(2 sqrt 2) per cell -> rho = (3 pi / sqrt 2) (t / Ps)^2
    ps, t = 150.0, 3.0
    periodic = pl.periodic_relative_density(pl.kelvin_lattice(ps, 1), t)
    np.testing.assert_allclose(periodic, 3 * math.pi / math.sqrt(2) * (t / ps) ** 2, rtol=1e-12)
    finite = [pl.relative_density(pl.kelvin_lattice(ps, n), t) for n in (2, 4, 8)]
    assert finite[0] > finite[1] > finite[2] > periodic  # boundary squares add struts, decaying as 1/n
    np.testing.assert_allclose(finite[2], periodic, rtol=0.1)
    cubic = pl.periodic_relative_density(pl.cubic_lattice(ps, 1), t)
    np.testing.assert_allclose(cubic, 3 * math.pi / 4 * (t / ps) ** 2, rtol=1e-12)


def test_eq13_against_thesis_table_2_4():
    # Table 2.4: Ps = 110 um, t = 2.95 um -> rho = 0.0059; Ps = 96 um, t = 2.55 um -> 0.0058
    np.testing.assert_allclose(pl.relative_density_eq13(110, 2.95), 0.0059, rtol=0.01)
    np.testing.assert_allclose(pl.relative_density_eq13(96, 2.55), 0.0058, rtol=0.01)


def test_nominal_porosity_against_thesis():
    # section 3.3: the nominal scaffold (Ps = 150, t = 3) has porosity 99.7 % by Eq. 1.3 and 1.4
    rho = pl.relative_density_eq13(150, 3)
    np.testing.assert_allclose(pl.porosity_percent(rho), 99.7, atol=0.05)
    summary = pl.density_summary(pl.kelvin_lattice(150, 7), 3.0)
    np.testing.assert_allclose(summary["porosity_percent_eq13"], 100 * (1 - 8.19 * (3 / 150) ** 2), rtol=1e-14)
    # the two definitions differ: the exact value is 0.87 of Eq. 1.3 for this finite lattice
    np.testing.assert_allclose(summary["relative_density"] / summary["relative_density_eq13"], 0.8718, rtol=1e-3)


@pytest.mark.parametrize("definition", ["exact", "eq13"])
@pytest.mark.parametrize("make", [lambda: pl.kelvin_lattice(150, 3), lambda: pl.cubic_lattice(96, 2)])
def test_inverse_thickness(definition, make):
    lat = make()
    for target in (0.003, 0.006, 0.02):
        t = pl.thickness_for_relative_density(lat, target, definition)
        rho = pl.relative_density(lat, t) if definition == "exact" else pl.relative_density_eq13(lat.pore_size_um, t)
        np.testing.assert_allclose(rho, target, rtol=1e-12)
    t = pl.thickness_for_porosity(lat, 98.0, definition)
    rho = pl.relative_density(lat, t) if definition == "exact" else pl.relative_density_eq13(lat.pore_size_um, t)
    np.testing.assert_allclose(pl.porosity_percent(rho), 98.0, rtol=1e-12)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda lat: pl.thickness_for_relative_density(lat, 0.0), r"must lie in \(0, 1\), got 0.0"),
        (lambda lat: pl.thickness_for_relative_density(lat, 1.5), r"must lie in \(0, 1\), got 1.5"),
        (lambda lat: pl.thickness_for_porosity(lat, 100.0), r"must lie in \(0, 100\) percent, got 100.0"),
        (lambda lat: pl.thickness_for_porosity(lat, -3), r"percent, got -3"),
        (lambda lat: pl.thickness_for_relative_density(lat, 0.01, "volume"), "unknown density definition 'volume'"),
        (
            lambda lat: pl.relative_density(lat, 60.0),
            r"strut thickness 60.0 um must be smaller than the strut length 53.03",
        ),
        (lambda lat: pl.relative_density(lat, -1.0), "strut_thickness_um must be positive, got -1.0"),
    ],
)
def test_bad_density_input(call, match):
    with pytest.raises(pl.InputError, match=match):
        call(pl.kelvin_lattice(150, 1))
