"""Disc specimens (pcslab.studies.discs): the cut, the 1/8 model against the whole disc, and the
refusals of discs too thin or too narrow."""

import json

import numpy as np
import pytest

from pcslab.cli.main import main
from pcslab.geometry.cylinder import cut_cylinder
from pcslab.geometry.lattice import custom_lattice, lattice
from pcslab.studies.compression import compression

DISC = {"diameter_mm": 0.66, "thickness_mm": 0.44}


@pytest.fixture(scope="module")
def template():
    from pcslab.scaffold import build_model
    from pcslab.studies.compression import CompressionConfig

    return build_model(CompressionConfig(cells=1, pore_size_um=110, strut_thickness_um=2.95, strut_modulus_mpa=5.28))


@pytest.mark.parametrize("plate, mu", [("frictionless", None), ("rough", None), ("friction", 0.3)])
def test_the_eighth_disc_equals_the_whole_disc(template, plate, mu):
    # the symmetry planes of the 1/8 model reproduce the whole disc (issue: to 1e-6)
    eighth = compression(template, "disc", plate, 0.05, friction_coefficient=mu, steps=1, **DISC)
    whole = compression(template, "disc-full", plate, 0.05, friction_coefficient=mu, steps=1, **DISC)
    np.testing.assert_allclose(eighth.E_star_Pa, whole.E_star_Pa, rtol=1e-6)
    assert eighth.area_um2 == pytest.approx(whole.area_um2 / 4, rel=1e-12)
    assert eighth.height_um == pytest.approx(whole.height_um / 2, rel=1e-12)


def test_the_cut_keeps_struts_whole_and_inside_the_radius(template):
    from pcslab.studies.discs import disc_specimen

    spec = disc_specimen(template, 1000.0, 440.0, "y", whole=True)
    lat = spec.model.mesh.lattice
    np.testing.assert_allclose(lat.strut_lengths_um, lattice("kelvin", 110.0, 1).strut_length_um, rtol=1e-9)
    r = np.linalg.norm(lat.vertices[:, [0, 2]] - 0.5 * (lat.box_um[0] + lat.box_um[1])[[0, 2]], axis=1)
    assert r.max() <= 500.0 * (1 + 1e-9)
    degree = np.bincount(lat.struts.ravel(), minlength=lat.n_vertices)
    assert degree.min() >= 2  # no dangling strut left
    assert spec.facts["thickness_mm"] == pytest.approx(0.44) and spec.facts["diameter_mm"] == pytest.approx(1.0)


def test_a_strut_leaving_a_symmetry_plane_is_not_dangling():
    # a chain from the plane x = 0 to a loop: on the plane its first vertex meets one strut, whose
    # mirror image is the second; off any plane the same vertex would be dangling
    v = [[0, 0, 0], [10, 0, 0], [20, 0, 0], [15, 10, 0], [15, 10, 10]]
    s = [[0, 1], [1, 2], [2, 3], [3, 1], [3, 4]]
    lat = custom_lattice(v, s)
    kept, cut = cut_cylinder(lat, [0, 0, 0], 2, 1e3, symmetry_planes=[(0, 0.0)])
    assert kept.n_struts == 4 and cut.struts_dangling == 1  # only [3, 4] dangles
    loose, cut = cut_cylinder(lat, [0, 0, 0], 2, 1e3)
    assert loose.n_struts == 3 and cut.struts_dangling == 2


def summary(out):
    return json.loads((out / "summary.json").read_text())


def test_compress_a_disc_from_the_command_line(tmp_path):
    args = [
        "compress",
        "--pore-size-um",
        "110",
        "--strut-thickness-um",
        "2.95",
        "--specimen",
        "disc",
        "--diameter-mm",
        "0.66",
        "--thickness-mm",
        "0.44",
        "--plate",
        "friction",
        "--friction-coefficient",
        "0.3",
        "--no-plot",
        "--out",
        str(tmp_path / "d"),
    ]
    assert main(args) == 0
    s = summary(tmp_path / "d")
    assert s["specimen"] == "disc" and s["plate"] == "friction" and s["friction_iterations"] > 0
    assert s["diameter_mm"] == pytest.approx(0.66) and s["struts"] > 0 and s["cells"] == [3, 2, 3]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--specimen", "disc", "--diameter-mm", "0.2", "--thickness-mm", "0.44"], "narrower than three cells"),
        (["--specimen", "disc-full", "--diameter-mm", "2", "--thickness-mm", "0.1"], "thinner than one cell"),
        (["--specimen", "disc", "--diameter-mm", "2", "--thickness-mm", "0.11"], "at least two cells thick"),
        (["--specimen", "disc", "--diameter-mm", "2"], "needs thickness_mm"),
        (["--diameter-mm", "2"], "diameter_mm 2 sizes a disc"),
        (["--plate", "friction"], "needs friction_coefficient"),
        (["--plate", "friction", "--friction-coefficient", "-0.1"], "-0.1"),
        (["--plate", "rough", "--friction-coefficient", "0.1"], "acts on plate 'friction' only"),
        (["--plate", "friction", "--friction-coefficient", "0.1", "--formulation", "corotational"], "linear analyses"),
    ],
)
def test_bad_discs_and_plates_are_refused_in_one_line(tmp_path, capsys, argv, message):
    assert main(["compress", "--pore-size-um", "110", *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_a_bonded_flat_disc_is_stiffened_as_gent_and_lindley_say(template):
    # a bonded, nearly incompressible disc of shape factor S = D / (4 H) has E_c = E (1 + 2 S^2)
    # (Gent & Lindley, Proc. Inst. Mech. Eng. 173, 1959); the Kelvin lattice's nu is 0.496 and E
    # its frictionless disc's. Harley's disc scaled by 1/8: 2.5 mm x 0.44 mm, S = 1.42
    disc = {"diameter_mm": 2.5, "thickness_mm": 0.44}
    free = compression(template, "disc", "frictionless", 0.01, steps=1, **disc)
    bonded = compression(template, "disc", "rough", 0.01, steps=1, **disc)
    assert free.poisson_ratio == pytest.approx(0.5, abs=0.01)
    S = 2.5 / (4 * 2 * free.height_um / 1000)
    np.testing.assert_allclose(bonded.E_star_Pa / free.E_star_Pa, 1 + 2 * S**2, rtol=0.03)


def test_the_size_estimate_of_a_disc_counts_about_the_nodes_built(template):
    # the estimate takes a box of as many cells as the disc holds (pi/4 of its bounding square);
    # the cut keeps only the struts wholly within the radius, so the rim's cells are incomplete and
    # the estimate errs high, most for small discs
    # (Harley's 1/8 disc at Ps 110 um: 1.217 M estimated, 1.199 M built; this 3 mm disc: 18 %)
    from pcslab.cli.compress import disc_equivalent_cells
    from pcslab.sizing import estimate
    from pcslab.studies.compression import CompressionConfig
    from pcslab.studies.discs import disc_specimen

    cfg = CompressionConfig(
        pore_size_um=110, strut_thickness_um=2.95, specimen="disc", diameter_mm=3.0, thickness_mm=0.88
    )
    est = estimate("kelvin", disc_equivalent_cells(cfg), 1, solve="linear")
    built = disc_specimen(template, 3000.0, 880.0, "y").model.n_nodes
    assert built <= est.nodes <= 1.25 * built
