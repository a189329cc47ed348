"""Imported strut graphs (issue 15, item 5): CSV and VTK round trips, voxelised Kelvin lattices
recovered from their images, cleaning, bad input, configs and the CLI."""

import json
import logging

import numpy as np
import pytest
from scipy.spatial import cKDTree

import pcslab as pl
from pcslab.cli.main import main
from pcslab.errors import InputError
from pcslab.geometry.importers import image_lattice, read_lattice, voxelise, write_lattice
from pcslab.geometry.importers.graph import clean_graph, collapse_chains
from pcslab.scaffold import ScaffoldConfig, build_lattice, build_model
from pcslab.studies.compression import CompressionConfig, compression

PS = 150.0
#: the voxelised lattice: 2 x 2 x 2 Kelvin cells of Ps 150 um (strut length 53 um), struts of
#: 18 um, voxels of 2.5 um (132^3 voxels, about 3 s to voxelise and import)
VOXEL_UM, THICKNESS_UM = 2.5, 18.0


@pytest.fixture(scope="module")
def kelvin():
    return pl.kelvin_lattice(PS, 2)


@pytest.fixture(scope="module")
def kelvin_image(kelvin):
    return voxelise(kelvin, VOXEL_UM, THICKNESS_UM)


def same_struts(a, b) -> bool:
    return set(map(tuple, np.sort(a, axis=1))) == set(map(tuple, np.sort(b, axis=1)))


def matched(lat, reference, offset=0.0):
    """Distance from each vertex of ``lat`` to its nearest ``reference`` vertex, and which."""
    return cKDTree(reference.vertices).query(lat.vertices + offset)


# -- round trips ---------------------------------------------------------------------------------


@pytest.mark.parametrize("target", ["dir", "nodes.csv", "lattice.vtu"])
def test_kelvin_round_trip(tmp_path, kelvin, target):
    write_lattice(kelvin, tmp_path)
    back = read_lattice(tmp_path if target == "dir" else tmp_path / target)
    # written with 17 significant digits (CSV) or as float64 (VTU): read back to round-off
    np.testing.assert_allclose(back.vertices, kelvin.vertices, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(back.struts, kelvin.struts)
    assert back.cell == "imported" and not any(back.facts["dropped"].values())
    # the nominal pore size: the Kelvin cell's of the same strut length, Ps = 2 sqrt(2) l
    assert back.pore_size_um == pytest.approx(PS, rel=1e-12)


def test_round_trip_keeps_diameters(tmp_path, kelvin):
    d = np.linspace(10.0, 20.0, kelvin.n_struts)
    write_lattice(kelvin.replace(strut_diameters_um=d), tmp_path)
    for target in ("nodes.csv", "lattice.vtu"):
        np.testing.assert_allclose(read_lattice(tmp_path / target).strut_diameters_um, d, rtol=1e-15)


def test_legacy_vtk_lines(tmp_path, kelvin):
    import meshio

    meshio.write(tmp_path / "k.vtk", meshio.Mesh(kelvin.vertices, [("line", kelvin.struts)]))
    back = read_lattice(tmp_path / "k.vtk")
    np.testing.assert_allclose(back.vertices, kelvin.vertices, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(back.struts, kelvin.struts)


def polyline_vtu(path, points, polylines, diameters=None):
    """An ASCII VTU of polyline cells (VTK type 4), which meshio cannot write."""
    conn = np.concatenate(polylines)
    offsets = np.cumsum([len(p) for p in polylines])
    text = lambda a: " ".join(map(repr, np.asarray(a).ravel().tolist()))
    cell_data = (
        ""
        if diameters is None
        else f'<CellData><DataArray type="Float64" Name="diameter_um" format="ascii">{text(diameters)}'
        "</DataArray></CellData>"
    )
    path.write_text(
        '<?xml version="1.0"?><VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">'
        f'<UnstructuredGrid><Piece NumberOfPoints="{len(points)}" NumberOfCells="{len(polylines)}">'
        f'<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">{text(points)}</DataArray></Points>'
        f'<Cells><DataArray type="Int64" Name="connectivity" format="ascii">{text(conn)}</DataArray>'
        f'<DataArray type="Int64" Name="offsets" format="ascii">{text(offsets)}</DataArray>'
        f'<DataArray type="UInt8" Name="types" format="ascii">{text(np.full(len(polylines), 4))}</DataArray></Cells>'
        f"{cell_data}</Piece></UnstructuredGrid></VTKFile>"
    )
    return path


def test_vtu_polylines_collapsed_or_kept(tmp_path, kelvin):
    # every strut a polyline of 4 points with its own copies of its end points (coincident ones)
    a, b = kelvin.vertices[kelvin.struts[:, 0]], kelvin.vertices[kelvin.struts[:, 1]]
    f = np.array([0.0, 0.3, 0.7, 1.0])
    points = (a[:, None, :] + f[None, :, None] * (b - a)[:, None, :]).reshape(-1, 3)
    lines = list(np.arange(len(points)).reshape(-1, 4))
    d = np.linspace(5.0, 9.0, kelvin.n_struts)
    path = polyline_vtu(tmp_path / "poly.vtu", points, lines, d)
    lat = read_lattice(path)
    dist, which = matched(lat, kelvin)
    assert lat.n_vertices == kelvin.n_vertices and dist.max() < 1e-9
    assert same_struts(which[lat.struts], kelvin.struts)
    drop = lat.facts["dropped"]
    assert drop["points_collapsed"] == 2 * kelvin.n_struts
    assert drop["vertices_merged_coincident"] == 2 * kelvin.n_struts - kelvin.n_vertices
    # a run's diameter is its cell's (every segment of one polyline has it)
    order = np.lexsort(np.sort(which[lat.struts], axis=1).T[::-1])
    ref = np.lexsort(np.sort(kelvin.struts, axis=1).T[::-1])
    np.testing.assert_allclose(lat.strut_diameters_um[order], d[ref], rtol=1e-12)
    kept = read_lattice(path, keep_polyline_points=True)
    assert (kept.n_vertices, kept.n_struts) == (kelvin.n_vertices + 2 * kelvin.n_struts, 3 * kelvin.n_struts)


def test_pcslab_mesh_vtu_strut_interiors_collapsed(tmp_path, kelvin):
    from pcslab.io.vtu import write_vtu

    write_vtu(tmp_path / "mesh.vtu", pl.mesh_lattice(kelvin, 4))  # 3 interior nodes per strut, is_vertex 0
    lat = read_lattice(tmp_path / "mesh.vtu")
    np.testing.assert_allclose(lat.vertices, kelvin.vertices, rtol=0, atol=1e-9)
    assert same_struts(lat.struts, kelvin.struts)


# -- images --------------------------------------------------------------------------------------


def test_voxelised_kelvin_recovered(kelvin, kelvin_image):
    image, lower = kelvin_image
    lat = image_lattice(image, VOXEL_UM)
    # the graph: every vertex found once, joined as in the lattice voxelised
    dist, which = matched(lat, kelvin, lower)
    assert (lat.n_vertices, lat.n_struts) == (kelvin.n_vertices, kelvin.n_struts)
    assert len(np.unique(which)) == kelvin.n_vertices and same_struts(which[lat.struts], kelvin.struts)
    # Tolerances, in voxels, from 24 voxelised 2^3 Kelvin lattices (struts 12-20 um, voxels 2-3 um),
    # which all recovered the graph exactly. Junction displacement: a node thins to a cluster of
    # junction voxels that need not sit on it; their mean lay within 2.4 voxels of it
    assert dist.max() <= 3 * VOXEL_UM
    # lengths: both ends displaced, so a strut by up to twice that (measured at most 3.0 voxels);
    # the displacements mostly cancel over the struts (mean 0.1-0.4 voxel short)
    lengths = lat.strut_lengths_um
    np.testing.assert_allclose(lengths, kelvin.strut_length_um, rtol=0, atol=4 * VOXEL_UM)
    assert abs(lengths.mean() - kelvin.strut_length_um) <= 0.5 * VOXEL_UM
    # thickness: the distance transform is a distance between voxel centres and the skeleton need
    # not lie on the axis, so a diameter is known to about a voxel (measured within 1.53 voxels);
    # the mean came out 0.1-1.1 voxel thin
    np.testing.assert_allclose(lat.strut_diameters_um, THICKNESS_UM, rtol=0, atol=2 * VOXEL_UM)
    assert abs(lat.strut_diameters_um.mean() - THICKNESS_UM) <= 1.25 * VOXEL_UM
    facts = lat.facts
    assert facts["junction_voxels_merged"] > 0 and facts["format"] == "image"
    np.testing.assert_allclose(lat.size_um, np.array(image.shape[::-1]) * VOXEL_UM, rtol=1e-12)


def test_tiff_and_npy_read_alike(tmp_path, kelvin_image):
    import tifffile

    image, _ = kelvin_image
    tifffile.imwrite(tmp_path / "k.tif", (255 * image).astype(np.uint8))  # 0 and 255, as an 8-bit stack
    np.save(tmp_path / "k.npy", image)
    a = read_lattice(tmp_path / "k.tif", voxel_size_um=VOXEL_UM)
    b = read_lattice(tmp_path / "k.npy", voxel_size_um=VOXEL_UM)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.struts, b.struts)


def test_image_islands_reported_and_dropped(kelvin_image):
    image, _ = kelvin_image
    padded = np.pad(image, ((0, 0), (0, 0), (0, 20)))
    padded[60:64, 60:64, -10:-3] = True  # a separate blob: its own skeleton part
    padded[20:60, 20, -8] = True  # and a free rod
    lat = image_lattice(padded, VOXEL_UM)
    assert lat.n_struts == 240 and lat.facts["dropped"]["parts_dropped"] >= 1


@pytest.mark.parametrize(
    "image, match",
    [
        (np.arange(27).reshape(3, 3, 3), "not binary: it holds 27 distinct values"),
        (np.zeros((4, 5, 6)), "empty: no voxel is foreground"),
        (np.ones((4, 5, 6), bool), "foreground everywhere"),
        (np.ones((5, 6), bool), r"must be 3-D \(z, y, x\), got shape \[5, 6\]"),
    ],
)
def test_bad_images(image, match):
    with pytest.raises(InputError, match=match):
        image_lattice(image, 1.0)


def test_image_without_network():
    ball = np.zeros((15, 15, 15), bool)
    ball[4:11, 4:11, 4:11] = True  # thins to a point or a short segment: no junction
    with pytest.raises(InputError, match="no strut network"):
        image_lattice(ball, 1.0)


def test_image_needs_voxel_size(tmp_path, kelvin_image):
    np.save(tmp_path / "k.npy", kelvin_image[0])
    with pytest.raises(InputError, match="needs the voxel size"):
        read_lattice(tmp_path / "k.npy")
    with pytest.raises(InputError, match="voxel size must be a positive number of um, got -1"):
        read_lattice(tmp_path / "k.npy", voxel_size_um=-1.0)


# -- cleaning ------------------------------------------------------------------------------------


def test_clean_graph_counts_what_it_drops():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1e-9, 0, 0], [5, 5, 5], [9, 9, 9], [9, 9, 8], [3, 3, 3]], float)
    s = np.array([[0, 1], [1, 2], [2, 0], [1, 0], [3, 1], [5, 6], [0, 3]])
    d = np.array([1.0, 2.0, 3.0, 3.0, 5.0, 6.0, 7.0])
    lat = clean_graph(v, s, d)
    drop = lat.facts["dropped"]
    # 3 coincides with 0; 0-3 then has zero length; 1-0 and 3-1 duplicate 0-1; 4 and 7 are used
    # by no strut; 5-6 is a part of its own
    assert drop == {
        "vertices_merged_coincident": 1,
        "struts_dropped_zero_length": 1,
        "struts_merged_duplicate": 2,
        "vertices_dropped_isolated": 2,
        "parts_dropped": 1,
        "struts_dropped_in_other_parts": 1,
        "vertices_dropped_in_other_parts": 2,
    }
    np.testing.assert_array_equal(lat.struts, [[0, 1], [1, 2], [2, 0]])
    # the merged strut's diameter: the mean of its three copies (1, 3 and 5)
    np.testing.assert_allclose(lat.strut_diameters_um, [3.0, 2.0, 3.0], rtol=1e-15)


def test_collapse_chains_ring_and_run():
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0], [9, 0, 0], [9, 1, 0], [8, 1, 0]], float)
    s = np.array([[0, 1], [1, 2], [2, 3], [4, 5], [5, 6], [6, 4]])
    kept, struts, _, counts = collapse_chains(v, s, np.ones(7, bool))
    # 1 and 2 run from 0 to 3; 4-5-6 is a ring with no end
    np.testing.assert_array_equal(kept, v[[0, 3]])
    np.testing.assert_array_equal(struts, [[0, 1]])
    assert counts == {"points_collapsed": 5, "closed_loops_dropped": 1}


def test_lattice_diameters_follow_their_struts(kelvin):
    d = np.arange(kelvin.n_struts, dtype=float)
    lat = kelvin.replace(strut_diameters_um=d)
    corner = pl.crop(lat, [0, 0, 0], [150, 150, 150])
    mid = lambda x: 0.5 * (x.vertices[x.struts[:, 0]] + x.vertices[x.struts[:, 1]])
    _, where = cKDTree(mid(kelvin)).query(mid(corner))
    np.testing.assert_array_equal(corner.strut_diameters_um, d[where])
    with pytest.raises(InputError, match="one value per strut"):
        kelvin.replace(strut_diameters_um=d[:-1])


# -- bad tables ----------------------------------------------------------------------------------


def write_tables(tmp_path, nodes: str, struts: str):
    (tmp_path / "nodes.csv").write_text(nodes)
    (tmp_path / "struts.csv").write_text(struts)
    return tmp_path / "nodes.csv"


NODES = "id,x_um,y_um,z_um\n0,0,0,0\n1,50,0,0\n2,0,50,0\n3,0,0,50\n"
STRUTS = "node_a,node_b\n0,1\n0,2\n0,3\n1,2\n"


@pytest.mark.parametrize(
    "nodes, struts, match",
    [
        ("id,x_um,y_um\n0,0,0\n", STRUTS, "lacks the column z_um"),
        (NODES, "node_a,diameter_um\n0,3\n", "lacks the column node_b"),
        (NODES, STRUTS + "3,3\n", "line 6: a strut joins node 3 to itself"),
        (NODES, STRUTS + "1,7\n", "line 6: node 7 \\(node_b\\) is not in the nodes table"),
        (NODES + "2,1,1,1\n", STRUTS, "lines 4, 6: node id 2 is given twice"),
        (NODES.replace("50,0,0", "fifty,0,0"), STRUTS, "line 3, column x_um: 'fifty' is not a finite number"),
        (NODES, "node_a,node_b,diameter_um\n0,1,2\n0,2,2\n1,3,-1\n", "line 4: diameter_um -1.0 must be positive"),
        (NODES.replace("\n1,", "\n1.5,"), STRUTS, "column id: 1.5 is not a whole number"),
        ("", STRUTS, "is empty"),
    ],
)
def test_bad_tables(tmp_path, nodes, struts, match):
    with pytest.raises(InputError, match=match):
        read_lattice(write_tables(tmp_path, nodes, struts))


def test_tables_with_own_ids_and_names(tmp_path):
    (tmp_path / "foam_nodes.csv").write_text("z_um,id,y_um,x_um,label\n0,10,0,0,a\n0,20,0,50,b\n0,30,50,0,c\n")
    (tmp_path / "foam_struts.csv").write_text("node_a,node_b,note\n10,20,x\n30,10,y\n20,30,z\n")
    lat = read_lattice(tmp_path / "foam_nodes.csv")
    np.testing.assert_array_equal(lat.struts, [[0, 1], [2, 0], [1, 2]])
    np.testing.assert_array_equal(lat.vertices[1], [50.0, 0.0, 0.0])


def test_vtu_line_self_loop(tmp_path):
    import meshio

    path = tmp_path / "loop.vtu"
    meshio.write(path, meshio.Mesh(np.eye(3), [("line", np.array([[0, 1], [2, 2]]))]))
    with pytest.raises(InputError, match="line cell 1 joins point 2 to itself"):
        read_lattice(path)


# -- configs and models --------------------------------------------------------------------------


def test_imported_kelvin_same_modulus(tmp_path, kelvin):
    write_lattice(kelvin, tmp_path)
    imported = ScaffoldConfig(lattice_file=str(tmp_path), strut_thickness_um=3.0)
    assert imported.cell == "imported"
    generated = ScaffoldConfig(cells=2, strut_thickness_um=3.0)
    E = [compression(build_model(c), "full", "rough", 0.01, steps=1).E_star_Pa for c in (generated, imported)]
    # the reference is the generated Kelvin lattice; the same graph gives the same E* to round-off
    np.testing.assert_allclose(E[1], E[0], rtol=1e-9)


def test_config_thickness_from_diameters(tmp_path, kelvin, caplog):
    d = np.linspace(2.0, 4.0, kelvin.n_struts)
    write_lattice(kelvin.replace(strut_diameters_um=d), tmp_path)
    with caplog.at_level(logging.WARNING):
        cfg = ScaffoldConfig(lattice_file=str(tmp_path / "nodes.csv"))
    assert cfg.strut_thickness_um == pytest.approx(d.mean(), abs=1e-6)  # the mean, to the 6 digits kept
    assert "the model gives every strut their mean" in caplog.text
    assert ScaffoldConfig(**cfg.model_dump()) == cfg  # a dumped config reads back the same
    given = ScaffoldConfig(lattice_file=str(tmp_path), strut_thickness_um=2.5)
    assert given.strut_thickness_um == 2.5
    np.testing.assert_allclose(build_lattice(given).strut_diameters_um, d, rtol=1e-15)


@pytest.mark.parametrize(
    "extra, match",
    [
        ({"cells": 3}, r"cells \(\[3, 3, 3\]\) sizes a generated lattice"),
        ({"pore_size_um": 110.0}, "pore_size_um"),
        ({"cell": "kelvin"}, "lattice_file .* is for cell 'imported', but the cell is 'kelvin'"),
        ({"specimen": "eighth"}, "use specimen 'full'"),
        ({"specimen": "periodic"}, "an imported lattice has none"),
    ],
)
def test_config_refusals(tmp_path, kelvin, extra, match):
    write_lattice(kelvin, tmp_path)
    with pytest.raises(Exception, match=match):
        CompressionConfig(lattice_file=str(tmp_path), **extra)


def test_config_refuses_missing_and_image_files(tmp_path):
    with pytest.raises(Exception, match="does not exist"):
        ScaffoldConfig(lattice_file=str(tmp_path / "none.csv"))
    np.save(tmp_path / "a.npy", np.zeros((2, 2, 2)))
    with pytest.raises(Exception, match="is an image: import it first"):
        ScaffoldConfig(lattice_file=str(tmp_path / "a.npy"))


def test_size_estimate_counts_the_file(tmp_path, kelvin):
    from pcslab.sizing import require_config_fits

    write_lattice(kelvin, tmp_path)
    size = require_config_fits(ScaffoldConfig(lattice_file=str(tmp_path)))
    assert (size.vertices, size.struts) == (kelvin.n_vertices, kelvin.n_struts)


# -- CLI -----------------------------------------------------------------------------------------


def test_cli_import_then_compress(tmp_path, kelvin_image, capsys):
    np.save(tmp_path / "k.npy", kelvin_image[0])
    assert (
        main(["import", str(tmp_path / "k.npy"), "--voxel-size-um", str(VOXEL_UM), "--out", str(tmp_path / "i")]) == 0
    )
    summary = json.loads((tmp_path / "i" / "summary.json").read_text())
    assert (summary["vertices"], summary["struts"]) == (144, 240)
    assert {"strut_length_um", "strut_diameter_um", "dropped"} <= set(summary)
    assert (
        main(
            [
                "compress",
                "--lattice-file",
                str(tmp_path / "i" / "nodes.csv"),
                "--strain",
                "0.01",
                "--steps",
                "1",
                "--no-plot",
                "--out",
                str(tmp_path / "c"),
            ]
        )
        == 0
    )
    out = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert np.isfinite(out["E_star_Pa"]) and out["E_star_Pa"] > 0
    assert out["config"]["strut_thickness_um"] == pytest.approx(summary["strut_diameter_um"]["mean"], abs=1e-6)


def test_cli_kelvin_file_same_modulus(tmp_path, kelvin, capsys):
    write_lattice(kelvin, tmp_path / "k")
    common = ["--strut-thickness-um", "3", "--strain", "0.01", "--steps", "1", "--no-plot"]
    assert main(["import", str(tmp_path / "k" / "lattice.vtu"), "--out", str(tmp_path / "i")]) == 0
    assert main(["compress", "--cells", "2", *common, "--out", str(tmp_path / "a")]) == 0
    assert main(["compress", "--lattice-file", str(tmp_path / "i"), *common, "--out", str(tmp_path / "b")]) == 0
    E = [json.loads((tmp_path / d / "summary.json").read_text())["E_star_Pa"] for d in "ab"]
    np.testing.assert_allclose(E[1], E[0], rtol=1e-9)  # reference: the generated Kelvin lattice


@pytest.mark.parametrize(
    "argv, match",
    [
        (["import", "{tmp}/none.vtu"], "does not exist"),
        (["import", "{tmp}/x.json"], "cannot tell the format"),
        (["import", "{tmp}/g.npy", "--voxel-size-um", "1"], "is not binary"),
        (["compress", "--lattice-file", "{tmp}/g.npy"], "is an image: import it first"),
    ],
)
def test_cli_mistakes_one_line(tmp_path, capsys, argv, match):
    import re

    np.save(tmp_path / "g.npy", np.arange(8.0).reshape(2, 2, 2))
    (tmp_path / "x.json").write_text("{}")
    assert main([a.format(tmp=tmp_path) for a in argv] + ["--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and re.search(match, err)
