"""Cell-matrix interactions: placement, loads, k_ce against spring models, %AC, reproducibility."""

import numpy as np
import pandas as pd
import pytest

import pcslab as pl
from pcslab.io.config import build_config
from pcslab.studies.cells import CellPairs, CellsConfig, CellSpace, CellStudy, PartnerSearch, pair_loads, random_pairs
from pcslab.studies.cells.placement import pairs_from_csv, pairs_to_csv
from pcslab.studies.cells.results import cell_table, contraction
from pcslab.studies.cells.supports import remove_rigid_motion

E, NU, T = 5.0, 0.3, 3.0
SMALL = {"cells": 3, "cell_space_radius_um": 150.0, "cell_count": 60, "max_separation_um": 60.0, "fine_divisions": 4}


def bar(length=100.0, divisions=10):
    lat = pl.custom_lattice([[0, 0, 0], [length, 0, 0]], [[0, 1]])
    return pl.Model(pl.mesh_lattice(lat, divisions), pl.CircularSection(T), pl.LinearElastic(E, NU))


def test_pair_at_the_ends_of_a_free_strut_senses_EA_over_L():
    model = bar(divisions=1)
    pairs = CellPairs(a=np.array([0]), b=np.array([1]), force_uN=np.array([0.025]))
    f = pair_loads(model.n_dofs, model.nodes, pairs)
    # a lone straight strut: hold one end, and the other across the axis (no force is needed there)
    system = pl.LinearSystem(model, pl.Constraints().fix([0]).fix([1], ["uy", "uz"]))
    U, R = system.solve_many(f)
    np.testing.assert_allclose(R, 0.0, atol=1e-15)  # self-equilibrated: the 3-2-1 supports carry nothing
    k = cell_table(model.nodes, pairs, U[:, 0])["k_ce_N_per_m"].iloc[0]
    A = np.pi * T**2 / 4
    np.testing.assert_allclose(k, E * A / 100.0, rtol=1e-6)  # EA / L; L1 is exact, so O(strain) off


def test_pair_inside_a_clamped_bar_senses_springs_in_parallel():
    # bar clamped at both ends, cell on interior nodes at 20 and 50 um of 100: the segment between
    # them (k2) in parallel with the two outer segments in series (k1 k3 / (k1 + k3))
    model = bar(divisions=10)
    a = int(np.argmin(np.abs(model.nodes[:, 0] - 20))), int(np.argmin(np.abs(model.nodes[:, 0] - 50)))
    pairs = CellPairs(a=np.array([a[0]]), b=np.array([a[1]]), force_uN=np.array([1e-3]))
    bc = pl.Constraints().fix([0, 1])
    sol = pl.LinearSystem(model, bc).solve(pair_loads(model.n_dofs, model.nodes, pairs))
    k = cell_table(model.nodes, pairs, sol.u)["k_ce_N_per_m"].iloc[0]
    EA = E * np.pi * T**2 / 4
    k1, k2, k3 = EA / 20, EA / 30, EA / 50
    np.testing.assert_allclose(k, k2 + k1 * k3 / (k1 + k3), rtol=1e-7)


def test_superposition_of_cells(rng):
    study = CellStudy(CellsConfig(**SMALL))
    p = study.place(3)
    one = CellPairs(p.a[:1], p.b[:1], p.force_uN[:1])
    two = CellPairs(p.a[1:2], p.b[1:2], p.force_uN[1:2])
    both = CellPairs(p.a[:2], p.b[:2], p.force_uN[:2])
    U, _ = study.solve([one, two, both])
    np.testing.assert_allclose(U[:, 2], U[:, 0] + U[:, 1], rtol=0, atol=1e-12 * np.abs(U).max())


def test_forces_pull_each_pair_together_and_balance():
    study = CellStudy(CellsConfig(**SMALL))
    p = study.place(5)
    f = pair_loads(study.model.n_dofs, study.mesh.nodes, p).reshape(-1, 6)
    x = study.mesh.nodes
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=1e-15)
    np.testing.assert_allclose(np.cross(x, f[:, :3]).sum(axis=0), 0.0, atol=1e-12)
    # single pair: force at A points to B, magnitude F_c (Eq. 2.10)
    one = CellPairs(p.a[:1], p.b[:1], p.force_uN[:1])
    g = pair_loads(study.model.n_dofs, x, one).reshape(-1, 6)[:, :3]
    d = x[p.b[0]] - x[p.a[0]]
    np.testing.assert_allclose(g[p.a[0]], 0.025 * d / np.linalg.norm(d), rtol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(g[p.b[0]]), 0.025, rtol=1e-14)
    # the supported scaffold's reactions balance the (zero) net cell load
    r = study.run([5])[0]
    np.testing.assert_allclose(r.reactions.reshape(-1, 6)[:, :3].sum(axis=0), 0.0, atol=1e-12)


def test_placement_follows_the_rules():
    study = CellStudy(CellsConfig(**SMALL))
    p = study.place(11)
    x = study.mesh.nodes
    assert np.all(p.a != p.b)
    assert np.all(np.linalg.norm(x[p.a] - study.spaces[0].center_um, axis=1) <= 150.0 + 1e-9)
    assert np.all(np.linalg.norm(x[p.b] - x[p.a], axis=1) <= 60.0 + 1e-9)
    np.testing.assert_allclose(p.force_uN, 0.025, rtol=0)


def test_seeds_reproduce_exactly():
    study = CellStudy(CellsConfig(**SMALL))
    a, b, c = study.run([7, 7, 8])
    pd.testing.assert_frame_equal(a.table, b.table)
    assert a.summary["k_ce_median_N_per_m"] == b.summary["k_ce_median_N_per_m"]
    assert not np.array_equal(a.pairs.a, c.pairs.a)
    # a fresh study with the same config and seed gives the same numbers
    again = CellStudy(CellsConfig(**SMALL)).run([7])[0]
    np.testing.assert_array_equal(again.table["k_ce_N_per_m"], a.table["k_ce_N_per_m"])


def test_free_floating_reactions_vanish_and_rigid_motion_is_removed():
    study = CellStudy(CellsConfig(**SMALL, supports="free-floating"))
    r = study.run([2])[0]
    assert r.summary["max_reaction_uN"] < 1e-12 * 0.025 * SMALL["cell_count"] + 1e-14
    # nothing rigid is left: removing it again changes nothing
    again = remove_rigid_motion(study.mesh.nodes, r.u[:, None])[:, 0]
    np.testing.assert_allclose(again, r.u, rtol=0, atol=1e-12 * np.abs(r.u).max())
    # and k_ce does not depend on how the rigid motion was taken out (it is a distance)
    fixed = CellStudy(CellsConfig(**SMALL, supports="free-floating")).run([2])[0]
    np.testing.assert_allclose(fixed.table["k_ce_N_per_m"], r.table["k_ce_N_per_m"], rtol=1e-9)


def test_batched_solve_matches_single_solves_to_round_off():
    study = CellStudy(CellsConfig(**SMALL))
    placements = [study.place(s) for s in (1, 2, 3)]
    U, _ = study.solve(placements)
    for j, p in enumerate(placements):
        np.testing.assert_allclose(study.solve([p])[0][:, 0], U[:, j], rtol=0, atol=1e-12 * np.abs(U).max())


def test_area_contraction_of_a_uniform_shrinkage():
    # Eq. 2.12-2.13 on u = -alpha X: each side shrinks by alpha, %AC = (1 - (1 - alpha)^2) 100
    mesh = pl.mesh_lattice(pl.kelvin_lattice(100.0, 2), 2)
    alpha = 1e-3
    u = np.zeros((mesh.n_nodes, 6))
    u[:, :3] = -alpha * mesh.nodes
    c = contraction(mesh, u.ravel(), ("x", "y"))
    np.testing.assert_allclose(c["percent_area_contraction"], (1 - (1 - alpha) ** 2) * 100, rtol=1e-12)
    np.testing.assert_allclose(c["percent_volume_contraction"], (1 - (1 - alpha) ** 3) * 100, rtol=1e-12)


def test_csv_round_trip(tmp_path):
    study = CellStudy(CellsConfig(**SMALL))
    first = study.run([4])[0]
    path = pairs_to_csv(tmp_path / "pairs.csv", first.pairs, study.mesh.nodes)
    again = CellStudy(CellsConfig(**SMALL, pairs_csv=str(path))).run([0])[0]
    np.testing.assert_array_equal(again.pairs.a, first.pairs.a)
    np.testing.assert_array_equal(again.pairs.b, first.pairs.b)
    np.testing.assert_allclose(again.summary["max_snap_distance_um"], 0.0, atol=1e-12)
    np.testing.assert_allclose(again.table["k_ce_N_per_m"], first.table["k_ce_N_per_m"], rtol=1e-12)
    # cells.csv, as written by a run, is itself a valid pairs_csv (microscopy coordinates get snapped)
    moved = first.table[["ax_um", "ay_um", "az_um", "bx_um", "by_um", "bz_um"]] + 0.5
    moved.to_csv(tmp_path / "moved.csv", index=False)
    snapped = pairs_from_csv(tmp_path / "moved.csv", study.mesh.nodes, 0.025)
    np.testing.assert_allclose(snapped.snap_a_um, np.sqrt(3 * 0.25), rtol=1e-9)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"cell_space_center_um": (5000, 5000, 5000)}, "lies outside the scaffold"),
        ({"cell_space_radius_um": 1.0, "cell_space_center_um": (1.0, 1.0, 1.0)}, "holds no mesh node"),
        ({"max_separation_um": 0.5}, "max_separation_um 0.5 um is too small"),
        ({"supports": "sideways"}, "supports 'sideways' is not one of"),
    ],
)
def test_bad_cell_input(kwargs, match):
    with pytest.raises(pl.InputError, match=match):
        study = CellStudy(CellsConfig(**{**SMALL, **kwargs}))
        study.place(0)


def test_bad_forces_and_csv(tmp_path):
    study = CellStudy(CellsConfig(**SMALL))
    search = PartnerSearch(study.mesh.nodes, study.spaces, 60.0)
    with pytest.raises(pl.InputError, match="cell force must be positive"):
        random_pairs(search, 10, -0.01)
    with pytest.raises(pl.InputError, match="cell_force_nn: Input should be greater than 0"):
        build_config(CellsConfig, {"cell_force_nn": -5})
    (tmp_path / "bad.csv").write_text("ax_um,ay_um\n1,2\n")
    with pytest.raises(pl.InputError, match=r"lacks the columns \['az_um'"):
        pairs_from_csv(tmp_path / "bad.csv", study.mesh.nodes, 0.025)
    x = study.mesh.nodes[0]
    pd.DataFrame([[*x, *x]], columns=["ax_um", "ay_um", "az_um", "bx_um", "by_um", "bz_um"]).to_csv(
        tmp_path / "same.csv", index=False
    )
    with pytest.raises(pl.InputError, match=r"line 2: A and B snap to the same node"):
        pairs_from_csv(tmp_path / "same.csv", study.mesh.nodes, 0.025)


def test_cell_space_clusters():
    spaces = [{"center_um": [100, 100, 100], "radius_um": 80}, {"center_um": [350, 350, 350], "radius_um": 80}]
    one_space = {k: v for k, v in SMALL.items() if k != "cell_space_radius_um"}  # each space has its radius
    study = CellStudy(CellsConfig(**{**one_space, "cell_spaces": spaces}))
    p = study.place(1)
    x = study.mesh.nodes[p.a]
    near = [np.linalg.norm(x - s["center_um"], axis=1) <= 80 + 1e-9 for s in spaces]
    assert np.all(near[0] | near[1]) and near[0].any() and near[1].any()
    assert CellSpace((0, 0, 0), 1.0).contains(np.zeros((1, 3)))[0]


def test_supports_that_leave_no_cross_section_free():
    with pytest.raises(pl.InputError, match="leave fewer than two axes free"):
        CellStudy(CellsConfig(**{**SMALL, "supports": "x_min,y_min"}))


def test_a_far_too_soft_scaffold_is_flagged_outside_the_linear_range():
    soft = CellStudy(CellsConfig(**{**SMALL, "strut_modulus_mpa": 0.001})).run([1])[0].summary
    stiff = CellStudy(CellsConfig(**SMALL)).run([1])[0].summary
    assert not soft["linear_valid"] and soft["displacement_over_strut_length"] > 1.0
    assert stiff["linear_valid"]


def test_corotational_cells_match_the_linear_model_at_small_forces():
    kw = {**SMALL, "cell_force_nn": 0.01}  # nonlinear effects scale with the force
    lin = CellStudy(CellsConfig(**kw)).run([1])[0].summary
    nl = CellStudy(CellsConfig(**kw), formulation="corotational").run([1])[0].summary
    np.testing.assert_allclose(nl["k_ce_linear_median_N_per_m"], lin["k_ce_linear_median_N_per_m"], rtol=1e-2)
    np.testing.assert_allclose(nl["percent_area_contraction"], lin["percent_area_contraction"], rtol=2e-2)
    assert nl["buckled_struts"] == 0 and nl["formulation"] == "corotational"
    assert nl["end_out_of_balance"] == 0.0  # its one step was static


def test_the_stabilisation_key_reaches_the_corotational_solve():
    from pcslab.studies.cells.formulations import CELL_STABILISATION

    kw = {**SMALL, "formulation": "corotational"}
    assert CellStudy(CellsConfig(**kw)).solver.stabilisation == CELL_STABILISATION
    assert CellStudy(CellsConfig(**kw, stabilisation=0.004)).solver.stabilisation == 0.004
    with pytest.raises(ValueError, match="stabilisation 0.004 carries load steps in large displacements"):
        CellsConfig(**SMALL, stabilisation=0.004)  # linear: no load steps to carry


def test_buckled_strut_detection():
    from pcslab.studies.cells import buckled_struts

    mesh = pl.mesh_lattice(pl.custom_lattice([[0, 0, 0], [100, 0, 0], [0, 100, 0]], [[0, 1], [0, 2]]), 4)
    u = np.zeros((mesh.n_nodes, 6))
    u[1, 0] = -2.0  # strut 0 shortened by 2 um ...
    inner = np.flatnonzero(mesh.node_strut == 0)
    u[inner, 1] = 8.0  # ... and bowed 8 um sideways: buckled; strut 1 untouched
    np.testing.assert_array_equal(buckled_struts(mesh, u.ravel()), [0])
    with pytest.raises(pl.InputError, match="free-floating supports need follower"):
        CellStudy(CellsConfig(**{**SMALL, "supports": "free-floating"}), formulation="corotational")


def test_reduced_mesh_of_the_corotational_cells_changes_little():
    # the corotational solve joins elements between the nodes it keeps (pcslab.mesh.reduction);
    # against all nodes kept, on a case where struts bow: k_ce and %AC within a few percent
    kw = {**SMALL, "fine_divisions": 8, "cell_force_nn": 25.0}
    study = CellStudy(CellsConfig(**kw), formulation="corotational")
    reduced = study.run([2])[0].summary
    study.solver.reduce = False
    full = study.run([2])[0].summary
    assert full["buckled_struts"] > 0
    for key in ("k_ce_median_N_per_m", "percent_area_contraction"):
        np.testing.assert_allclose(reduced[key], full[key], rtol=0.05)


def test_hosts_are_the_nodes_the_partner_search_can_pair():
    # node 1 lies a hair beyond the separation from node 0 (its squared distance one ulp above
    # 100^2), nodes 2 and 3 are 1 um apart: only node 2 may host a cell, whose partner is node 3;
    # the host test and the partner search use one comparison (d <= r), so node 0 is no host
    beyond = [31.638940957447787, 30.661105421141166, 89.77123163600243]
    nodes = np.array([[0.0, 0, 0], beyond, [500.0, 0, 0], [501.0, 0, 0]])
    assert np.linalg.norm(nodes[1]) > 100.0 or np.sum(nodes[1] ** 2) > 100.0**2
    search = PartnerSearch(nodes, [CellSpace((0.0, 0.0, 0.0), 1.0), CellSpace((500.0, 0.0, 0.0), 0.5)], 100.0)
    np.testing.assert_array_equal(search.hosts, [2])
    np.testing.assert_array_equal(search.partners(np.array([2]), np.random.default_rng(0)), [3])
    with pytest.raises(ValueError, match="no partner node within 100.0 um of node 0"):
        search.partners(np.array([0]), np.random.default_rng(0))
