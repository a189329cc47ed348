"""VTU files round-trip through meshio with their data."""

import numpy as np

import pcslab as pl


def test_vtu_round_trip(tmp_path, rng):
    mesh = pl.mesh_lattice(pl.kelvin_lattice(100.0, 2), divisions=3)
    disp = rng.normal(size=(mesh.n_nodes, 3))
    stress = rng.normal(size=mesh.n_elements)
    path = pl.io.write_vtu(tmp_path / "m.vtu", mesh, cell_data={"stress_MPa": stress}, displacements=disp)
    back = pl.io.read_vtu(path)
    np.testing.assert_allclose(back.points, mesh.nodes, rtol=0, atol=0)
    np.testing.assert_array_equal(back.cells_dict["line"], mesh.elements)
    np.testing.assert_allclose(back.point_data["displacement_um"], disp, rtol=0, atol=0)
    np.testing.assert_array_equal(back.point_data["is_vertex"], mesh.node_is_vertex)
    np.testing.assert_allclose(back.cell_data["stress_MPa"][0], stress, rtol=0, atol=0)
    np.testing.assert_array_equal(back.cell_data["strut"][0], mesh.element_strut)
