"""Lattice solutions: equilibrium, exact condensation, symmetry planes, singular-model errors."""

import numpy as np
import pytest

import pcslab as pl
from pcslab.fem.symmetry import plane_nodes, symmetry_section_factor

MATERIAL = pl.LinearElastic(5.0, 0.3)


def kelvin_model(cells=2, divisions=3, **kw):
    mesh = pl.mesh_lattice(pl.kelvin_lattice(100.0, cells), divisions, **kw)
    return pl.Model(mesh, pl.CircularSection(3.0), MATERIAL)


def random_loads(model, rng, scale=1e-3):
    return rng.normal(size=model.n_dofs) * scale


def test_equilibrium_reactions_balance_loads(rng):
    model = kelvin_model()
    bc = pl.Constraints().fix(pl.face(model.mesh, "y_min"))
    f = random_loads(model, rng)
    sol = pl.solve_linear(model, bc, f)
    total = f.reshape(-1, 6) + sol.reactions
    x = model.nodes
    np.testing.assert_allclose(total[:, :3].sum(axis=0), 0.0, atol=1e-12)
    moment = np.cross(x, total[:, :3]).sum(axis=0) + total[:, 3:].sum(axis=0)
    np.testing.assert_allclose(moment, 0.0, atol=1e-9)
    free = np.ones(model.n_dofs, bool)
    free[pl.face(model.mesh, "y_min")[:, None] * 6 + np.arange(6)] = False
    assert np.all(sol.r[free] == 0)
    # strain energy = work of the loads / 2 (supports do no work when held at zero)
    np.testing.assert_allclose(sol.strain_energy, 0.5 * f @ sol.u, rtol=1e-10)


@pytest.mark.parametrize("case", ["uniform", "fine-zone", "prescribed", "interior-held"])
def test_condensation_is_exact(rng, case):
    kw = {"fine_divisions": 6, "fine_zone": pl.SphereZone((100, 100, 100), 90.0)} if case == "fine-zone" else {}
    model = kelvin_model(divisions=4, **kw)
    mesh = model.mesh
    bc = pl.Constraints().fix(pl.face(mesh, "y_min"))
    if case == "prescribed":
        bc = bc.prescribe(pl.face(mesh, "y_max"), "uy", -2.0)
    if case == "interior-held":  # struts with held interior nodes stay meshed
        bc = bc.fix(pl.face(mesh, "y_max"), "uy")
    F = rng.normal(size=(model.n_dofs, 3)) * 1e-3
    condensed = pl.LinearSystem(model, bc, condense=True)
    full = pl.LinearSystem(model, bc, condense=False)
    assert condensed.n_free < full.n_free / 2
    U1, R1 = condensed.solve_many(F)
    U0, R0 = full.solve_many(F)
    np.testing.assert_allclose(U1, U0, rtol=0, atol=1e-9 * np.abs(U0).max())
    np.testing.assert_allclose(R1, R0, rtol=0, atol=1e-9 * np.abs(R0).max())


def test_many_load_cases_equal_single_solves(rng):
    model = kelvin_model()
    system = pl.LinearSystem(model, pl.Constraints().fix(pl.face(model.mesh, "z_min")))
    F = rng.normal(size=(model.n_dofs, 4)) * 1e-3
    U, _ = system.solve_many(F)
    for j in range(4):
        np.testing.assert_allclose(system.solve(F[:, j]).u, U[:, j], rtol=0, atol=1e-12 * np.abs(U).max())


@pytest.mark.parametrize("backend", ["pardiso", "cholmod"])
def test_backends_agree(rng, backend):
    if backend == "pardiso":
        pytest.importorskip("pypardiso", reason="MKL PARDISO is installed on x86-64 only")
    model = kelvin_model()
    bc = pl.Constraints().fix(pl.face(model.mesh, "z_min"))
    f = random_loads(model, rng)
    a = pl.solve_linear(model, bc, f, backend=backend)
    b = pl.solve_linear(model, bc, f, backend="splu").u
    np.testing.assert_allclose(a.u, b, rtol=0, atol=1e-9 * np.abs(b).max())


def test_symmetry_half_model_reproduces_full_model():
    # Kelvin lattice 2 x 2 x 1, symmetric about x = 100 um: top face pushed down, bottom fixed
    full_lat = pl.kelvin_lattice(100.0, (2, 2, 1))
    full_mesh = pl.mesh_lattice(full_lat, 3)
    section = pl.CircularSection(3.0)
    top = lambda mesh: pl.face(mesh, "y_max")
    full = pl.Model(full_mesh, section, MATERIAL)
    bc_full = pl.Constraints().fix(pl.face(full_mesh, "y_min")).prescribe(top(full_mesh), "uy", -1.0)
    sol_full = pl.solve_linear(full, bc_full)

    half_lat = pl.crop(full_lat, (0, 0, 0), (100, 200, 100))
    half_mesh = pl.mesh_lattice(half_lat, 3)
    plane = plane_nodes(half_mesh, "x", 100.0)
    factor = symmetry_section_factor(half_mesh, [("x", 100.0)])
    assert np.sum(factor == 0.5) > 0
    half = pl.Model(half_mesh, section, MATERIAL, section_factor=factor)
    bc_half = (
        pl.Constraints().fix(pl.face(half_mesh, "y_min")).prescribe(top(half_mesh), "uy", -1.0).symmetry(plane, "x")
    )
    sol_half = pl.solve_linear(half, bc_half)

    # match nodes by coordinates
    from scipy.spatial import cKDTree

    dist, idx = cKDTree(full_mesh.nodes).query(half_mesh.nodes)
    assert dist.max() < 1e-9
    np.testing.assert_allclose(
        sol_half.u.reshape(-1, 6), sol_full.u.reshape(-1, 6)[idx], rtol=0, atol=1e-10 * np.abs(sol_full.u).max()
    )
    # the plate force of the half is half the full one
    np.testing.assert_allclose(
        sol_half.reactions[top(half_mesh), 1].sum(), 0.5 * sol_full.reactions[top(full_mesh), 1].sum(), rtol=1e-10
    )


def test_unsupported_model_names_all_six_modes():
    model = kelvin_model(1, 1)
    with pytest.raises(
        pl.ModelError,
        match="6 rigid-body modes unconstrained: translation x, translation y, "
        "translation z, rotation x, rotation y, rotation z",
    ):
        pl.LinearSystem(model, pl.Constraints())


def test_roller_plane_leaves_three_modes():
    model = kelvin_model(1, 1)
    bc = pl.Constraints().fix(pl.face(model.mesh, "z_min"), "uz")
    with pytest.raises(
        pl.ModelError,
        match="3 rigid-body modes unconstrained: translation x, translation y, rotation z .*hold those motions",
    ):
        pl.LinearSystem(model, bc)


def test_pinned_point_leaves_rotations():
    model = kelvin_model(1, 1)
    with pytest.raises(pl.ModelError, match="3 rigid-body modes unconstrained: rotation x, rotation y, rotation z"):
        pl.LinearSystem(model, pl.Constraints().fix([0], "translations"))


def test_disconnected_parts_are_reported():
    cell = pl.kelvin_cell(100.0)
    v = np.vstack([cell.vertices, cell.vertices + [300.0, 0, 0]])
    s = np.vstack([cell.struts, cell.struts + 24])
    model = pl.Model(pl.mesh_lattice(pl.custom_lattice(v, s), 1), pl.CircularSection(3.0), MATERIAL)
    with pytest.raises(
        pl.ModelError,
        match=r"2 disconnected parts \(sizes \[24, 24\]\); part 2 of 2 \(24 nodes\): "
        "6 rigid-body modes",
    ):
        pl.LinearSystem(model, pl.Constraints().fix(np.arange(4)))
    # supporting both parts is fine
    pl.LinearSystem(model, pl.Constraints().fix(np.arange(4)).fix(np.arange(24, 28)))


def test_fully_held_model_solves_to_the_prescribed_values():
    model = kelvin_model(1, 2)
    bc = (
        pl.Constraints()
        .prescribe(np.arange(model.n_nodes), "ux", 0.5)
        .fix(np.arange(model.n_nodes), ["uy", "uz", "rx", "ry", "rz"])
    )
    sol = pl.solve_linear(model, bc)
    np.testing.assert_allclose(sol.displacements[:, 0], 0.5, rtol=1e-15)
    np.testing.assert_allclose(sol.reactions, 0.0, atol=1e-12)  # rigid translation: no forces


def test_bad_load_shape():
    model = kelvin_model(1, 1)
    system = pl.LinearSystem(model, pl.Constraints().fix(pl.face(model.mesh, "y_min")))
    with pytest.raises(pl.InputError, match="load vector has 5 rows; the model has"):
        system.solve(np.zeros(5))
