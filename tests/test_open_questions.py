"""The thesis' open questions (issue 20): equal-density lattices, the Kelvin cell's aspect ratio,
and the periodic tools they use (density inverse, full orthotropic stiffness)."""

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import pcslab as pl
from pcslab.geometry.density import periodic_relative_density, thickness_for_relative_density
from pcslab.studies.periodic import PeriodicCell

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def example(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("cell, coefficient", [("kelvin", 3 * math.pi / math.sqrt(2)), ("cubic", 3 * math.pi / 4)])
def test_periodic_density_inverse(cell, coefficient):
    # the infinite lattice's density is coefficient (t / Ps)^2 (pcslab.geometry.density's closed forms)
    one, three = pl.lattice(cell, 110.0, 1), pl.lattice(cell, 110.0, 3)
    t = thickness_for_relative_density(one, 0.006, "periodic")
    np.testing.assert_allclose(periodic_relative_density(one, t), 0.006, rtol=1e-12)
    np.testing.assert_allclose(coefficient * (t / 110.0) ** 2, 0.006, rtol=1e-12)
    # the same for any number of periods, unlike the 'exact' density of the lattice's own box
    np.testing.assert_allclose(thickness_for_relative_density(three, 0.006, "periodic"), t, rtol=1e-12)


def test_periodic_density_needs_a_period():
    from pcslab.errors import InputError

    frame = pl.custom_lattice([[0, 0, 0], [0, 100, 0]], [[0, 1]])
    with pytest.raises(InputError, match="no period"):
        thickness_for_relative_density(frame, 0.01, "periodic")


def kelvin_cell(aspect_ratio, t=2.95):
    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(110.0, 1, aspect_ratio=aspect_ratio), 1),
        pl.CircularSection(t),
        pl.LinearElastic(5.28, 0.3),
        beam="euler-bernoulli",
    )
    return PeriodicCell(model)


def test_the_full_stiffness_agrees_with_uniaxial_stress_and_is_symmetric():
    cell = kelvin_cell(1.5)
    C = cell.stiffness_matrix()
    np.testing.assert_allclose(C, C.T, atol=1e-12 * np.abs(C).max())  # Betti: a symmetric stiffness
    constants = cell.elastic_constants()
    for a, axis in enumerate("xyz"):  # two routes to one modulus: the compliance, and uniaxial
        strain, stress = cell.solve_strain(a)  # stress solved directly (the other strains free)
        np.testing.assert_allclose(constants[f"E_{axis}_Pa"], stress[a] / strain[a] * 1e6, rtol=1e-10)
        for b, other in enumerate("xyz"):
            if b != a:
                np.testing.assert_allclose(constants[f"nu_{axis}{other}"], -strain[b] / strain[a], rtol=1e-10)
    # Maxwell-Betti reciprocity of the compliance: nu_ij / E_i = nu_ji / E_j
    np.testing.assert_allclose(
        constants["nu_xy"] / constants["E_x_Pa"], constants["nu_yx"] / constants["E_y_Pa"], rtol=1e-10
    )


def test_aspect_ratio_one_is_cubic_and_the_closed_form():
    from pcslab.reference import kelvin_periodic_modulus_Pa

    cell = kelvin_cell(1.0)
    c = cell.elastic_constants()
    np.testing.assert_allclose([c["E_x_Pa"], c["E_z_Pa"]], c["E_y_Pa"], rtol=1e-9)  # cubic symmetry
    np.testing.assert_allclose([c["G_yz_Pa"], c["G_xz_Pa"]], c["G_xy_Pa"], rtol=1e-9)
    # Zhu, Knott & Mills (1997), Euler-Bernoulli struts
    lattice = pl.kelvin_lattice(110.0, 1)
    np.testing.assert_allclose(c["E_y_Pa"], kelvin_periodic_modulus_Pa(5.28, 2.95, lattice.strut_length_um), rtol=1e-10)


def test_elongated_cells_are_stiffer_along_their_length():
    rho = periodic_relative_density(pl.kelvin_lattice(110.0, 1), 2.95)
    E_y, E_x = [], []
    for ar in (0.5, 0.8, 1.0, 1.25, 2.0):  # AR = W / H: below 1 the cells are long along y
        t = thickness_for_relative_density(pl.kelvin_lattice(110.0, 1, aspect_ratio=ar), rho, "periodic")
        c = kelvin_cell(ar, t).elastic_constants()
        E_y.append(c["E_y_Pa"])
        E_x.append(c["E_x_Pa"])
    assert np.all(np.diff(E_y) < 0) and np.all(np.diff(E_x) > 0)


def test_the_equal_density_example_checks_the_spring_model_and_resumes(tmp_path):
    module = example("equal_density")
    argv = [
        "--densities",
        "0.006",
        "--pore-sizes-um",
        "110",
        "--corner-cells",
        "4",
        "--cell-count",
        "40",
        "--cell-lattice-um",
        "450",
        "--out",
        str(tmp_path),
    ]
    figures = module.main(argv)
    table = pd.read_csv(tmp_path / "equal_density.csv")
    assert sorted(table.cell) == ["cubic", "kelvin"]
    np.testing.assert_allclose(table.relative_density_check, 0.006, rtol=1e-12)
    assert figures["cubic_spring_max_rel_error"] < 1e-9  # the spring model of the infinite cubic lattice
    assert (tmp_path / "equal_density.png").stat().st_size > 0
    assert json.loads((tmp_path / "summary.json").read_text())["cases"] == 2
    module.main(argv)  # a rerun computes nothing again and duplicates nothing
    assert len(pd.read_csv(tmp_path / "equal_density.csv")) == 2


def test_the_aspect_ratio_example(tmp_path):
    figures = example("aspect_ratio").main(
        ["--aspect-ratios", "1", "1.5", "--cell-count", "40", "--cell-lattice-um", "450", "--out", str(tmp_path)]
    )
    assert figures["ar1_cubic_symmetry"] < 1e-9 and abs(figures["ar1_vs_zhu_knott_mills"]) < 1e-9
    assert figures["max_betti_asymmetry"] < 1e-9
    table = pd.read_csv(tmp_path / "aspect_ratio.csv")
    assert len(table) == 2 and (table.k_ce_median_N_per_m > 0).all()
