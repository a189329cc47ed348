"""Graded struts (node_area_ratio): thicker at the nodes at the uniform strut's volume, against the
uniform strut, and a single tapered strut against the closed forms of beam theory."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

import pcslab as pl
from pcslab.errors import InputError
from pcslab.fem.constraints import Constraints
from pcslab.fem.linear import solve_linear
from pcslab.model.model import graded_area_scale

L, D, E, P = 100.0, 4.0, 5.0, 1e-3  # um, um, MPa, uN
A0, I0 = math.pi * D**2 / 4, math.pi * D**4 / 64


def strut(ratio, m=40):
    lattice = pl.custom_lattice([[0, 0, 0], [L, 0, 0]], [[0, 1]])
    return pl.Model(
        pl.mesh_lattice(lattice, m),
        pl.CircularSection(D),
        pl.LinearElastic(E, 0.3),
        beam="euler-bernoulli",
        node_area_ratio=ratio,
    )


def tip(model, dof):
    F = np.zeros(model.n_dofs)
    F[6 * 1 + dof] = P  # node 1 is the strut's far end (a lattice vertex)
    return solve_linear(model, Constraints().fix([0]), F).u[6 * 1 + dof]


@pytest.mark.parametrize("ratio", [2.0, 5.0])
def test_a_tapered_strut_against_beam_theory(ratio):
    a = ratio - 1.0
    A_mid = A0 / (1 + a / 3)  # the uniform strut's volume

    def area(x):
        u = 2 * x / L - 1
        return A_mid * (1 + a * u * u)

    # axial: u = P int dx / (E A) = P L arctan(sqrt a) / (E A_mid sqrt a), exact
    axial = P * L * math.atan(math.sqrt(a)) / (E * A_mid * math.sqrt(a))
    # bending (unit-load method, Euler-Bernoulli): delta = P int (L - x)^2 / (E I(x)) dx, I = A^2 / (4 pi)
    bending = quad(lambda x: P * (L - x) ** 2 / (E * area(x) ** 2 / (4 * math.pi)), 0, L, epsabs=0, epsrel=1e-12)[0]
    model = strut(ratio)
    # 40 elements of constant (mean) section: O(1/m^2) from the closed forms
    np.testing.assert_allclose(tip(model, 0), axial, rtol=2e-3)
    np.testing.assert_allclose(tip(model, 1), bending, rtol=2e-3)


def test_ratio_one_is_the_uniform_strut_and_the_volume_is_kept():
    uniform, graded = strut(1.0, 6), strut(3.0, 6)
    np.testing.assert_array_equal(
        uniform.properties.A,
        pl.Model(uniform.mesh, uniform.section, uniform.material, beam="euler-bernoulli").properties.A,
    )
    np.testing.assert_allclose((graded.properties.A * graded.properties.L).sum(), A0 * L, rtol=1e-12)
    assert graded.properties.A[0] > graded.properties.A[3]  # thicker at the node than mid-span
    np.testing.assert_allclose(graded_area_scale(graded.mesh, 3.0).mean(), 1.0, rtol=1e-12)


def test_thickened_nodes_stiffen_the_kelvin_lattice():
    from pcslab.studies.periodic import periodic_properties

    E_star = []
    for ratio in (1.0, 2.0, 4.0):
        model = pl.Model(
            pl.mesh_lattice(pl.kelvin_lattice(110.0, 1), 8),
            pl.CircularSection(2.95),
            pl.LinearElastic(5.28, 0.3),
            node_area_ratio=ratio,
        )
        E_star.append(periodic_properties(model).E_star_Pa)
    assert E_star[0] < E_star[1] < E_star[2]  # the same strut volume moved to the nodes, where bending is largest


def test_graded_struts_need_elements_along_them(tmp_path, capsys):
    # one element cannot vary along the strut, and two take the uniform strut's mean area each
    # (the mean of 1 + a u^2 over either half is 1 + a / 3): both refused
    for divisions in (1, 2):
        with pytest.raises(InputError, match="need at least 3 elements per strut"):
            strut(2.0, divisions)
    from pcslab.cli.main import main

    out = tmp_path / "graded"
    assert main(["compress", "--node-area-ratio", "2", "--cells", "2", "--no-plot", "--out", str(out)]) == 2
    assert "need at least 3 elements per strut" in capsys.readouterr().err and not out.exists()


def test_grading_follows_the_elements_of_a_reduced_mesh_and_refuses_cut_foams():
    # elements of unequal length (a reduced mesh joins them): each still takes the mean area of its
    # own stretch, so the strut's volume is kept (the exact integral of the profile)
    from pcslab.mesh.reduction import reduce_mesh

    model = strut(3.0, 10)
    keep = np.zeros(model.n_nodes, dtype=bool)
    keep[[0, 1, 2, 4, 5, 6, 7, 9]] = True  # interior nodes 3, 8 and 10 dropped: uneven elements
    reduced = reduce_mesh(model.mesh, keep).model(model)
    p = reduced.properties
    assert len(set(np.round(p.L, 9))) > 1
    np.testing.assert_allclose((p.A * p.L).sum(), A0 * L, rtol=1e-12)
    from pcslab.geometry.voronoi import voronoi_lattice

    with pytest.raises(InputError, match="box cut splits struts"):
        pl.Model(
            pl.mesh_lattice(voronoi_lattice(110.0, 2, 0.6, seed=1), 4),
            pl.CircularSection(2.95),
            pl.LinearElastic(5.28, 0.3),
            node_area_ratio=2.0,
        )
