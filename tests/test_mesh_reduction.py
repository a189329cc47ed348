"""Reduced meshes: kept nodes, joined elements, and supports/loads/solutions mapped both ways."""

import numpy as np

import pcslab as pl
from pcslab.mesh.reduction import reduce_mesh, strut_node_sequences
from pcslab.studies.cells import CellsConfig, CellStudy
from pcslab.studies.cells.placement import pair_loads


def test_strut_sequences_run_from_end_to_end():
    mesh = pl.mesh_lattice(pl.kelvin_lattice(100.0, 1), 4)
    nodes, strut, frac = strut_node_sequences(mesh)
    expected = (
        mesh.nodes[mesh.lattice.struts[strut, 0]] * (1 - frac[:, None])
        + mesh.nodes[mesh.lattice.struts[strut, 1]] * frac[:, None]
    )
    np.testing.assert_allclose(mesh.nodes[nodes], expected, rtol=0, atol=1e-9)
    assert len(nodes) == mesh.n_elements + mesh.lattice.n_struts


def test_reduced_linear_solution_is_exact_at_the_kept_nodes():
    # a beam element is exact for end loads, so joining the elements between loaded nodes changes
    # nothing at the nodes kept (reference: the fully meshed linear solve)
    study = CellStudy(CellsConfig(cells=3, cell_space_radius_um=120.0, cell_count=30, fine_divisions=6))
    pairs = study.place(seed=4)
    F = pair_loads(study.model.n_dofs, study.mesh.nodes, pairs)
    full = pl.LinearSystem(study.model, study.constraints, condense=False).solve(F)
    keep = np.any(F.reshape(-1, 6) != 0, axis=1)
    keep[np.unique(study.constraints.dofs // 6)] = True
    red = reduce_mesh(study.model.mesh, keep)
    assert red.mesh.n_nodes < 0.7 * study.mesh.n_nodes
    assert (red.mesh.strut_divisions >= np.minimum(study.mesh.strut_divisions, 2)).all()
    model = red.model(study.model)
    sol = pl.LinearSystem(model, red.constraints(study.constraints), condense=False).solve(red.loads(F))
    u = red.expand(sol.u)
    scale = np.abs(full.u).max()
    np.testing.assert_allclose(u.reshape(-1, 6)[red.kept], full.u.reshape(-1, 6)[red.kept], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(red.expand(sol.r, interpolate=False), full.r, rtol=0, atol=1e-9 * np.abs(full.r).max())
    # the dropped nodes: transverse translations by Hermite cubics from the end slopes, axial ones
    # linear, exact for an Euler-Bernoulli beam without interior loads
    eb = study.model.with_(beam="euler-bernoulli")
    full = pl.LinearSystem(eb, study.constraints, condense=False).solve(F)
    sol = pl.LinearSystem(red.model(eb), red.constraints(study.constraints), condense=False).solve(red.loads(F))
    t_full, t_red = full.u.reshape(-1, 6)[:, :3], red.expand(sol.u).reshape(-1, 6)[:, :3]
    np.testing.assert_allclose(t_red, t_full, rtol=0, atol=1e-9 * np.abs(t_full).max())


def test_condensing_a_foam_with_interior_loads_is_exact():
    # every strut of a foam differs (the batched products, the inverses of loaded struts only);
    # the reference is the fully meshed solve of the same model; graded struts on a foam's
    # vertices taken as a custom graph (whole struts, every one different)
    from pcslab.geometry.lattice import largest_part
    from pcslab.geometry.voronoi import voronoi_lattice

    foam, _ = largest_part(voronoi_lattice(110.0, 2, 0.6, seed=2))  # the box cut's edge pieces dropped
    for ratio in (1.0, 2.5):
        lattice = foam if ratio == 1.0 else pl.custom_lattice(foam.vertices, foam.struts)
        model = pl.Model(
            pl.mesh_lattice(lattice, 4), pl.CircularSection(2.95), pl.LinearElastic(5.28, 0.3), node_area_ratio=ratio
        )
        bottom = np.flatnonzero(model.nodes[:, 1] < 1e-6)
        supports = pl.Constraints().fix(bottom)
        interior = np.flatnonzero(~model.mesh.node_is_vertex)
        rng = np.random.default_rng(3)
        F = np.zeros(model.n_dofs)
        loaded = rng.choice(interior, 40, replace=False)
        F[(6 * loaded[:, None] + np.arange(3)).ravel()] = rng.normal(0, 1e-3, 3 * len(loaded))
        full = pl.LinearSystem(model, supports, condense=False).solve(F)
        condensed = pl.LinearSystem(model, supports).solve(F)
        np.testing.assert_allclose(condensed.u, full.u, rtol=0, atol=1e-9 * np.abs(full.u).max())
