"""Disc specimens of foams (pcslab.studies.discs): a Voronoi or Laguerre foam generated over the
disc's box, the cylinder cut with struts whole, the plates on the box's cut faces."""

import json

import numpy as np
import pytest
from scipy.spatial import cKDTree

from pcslab.cli.compress import disc_template
from pcslab.cli.main import main
from pcslab.errors import InputError
from pcslab.scaffold import build_model
from pcslab.studies.compression import CompressionConfig, compression
from pcslab.studies.discs import box_cut_points, disc_specimen

# 0.5 mm across and 0.3 mm thick at Ps 150 um: a box of 4 x 2 x 4 cells (64 seeds), the radius
# 3.33 pitches (no box face at the radius)
DISC = {"diameter_mm": 0.5, "thickness_mm": 0.3}
FOAM = {"cell": "voronoi", "regularity": 0.6, "seed": 1}


def disc_config(**keys):
    return CompressionConfig(**{**FOAM, "specimen": "disc-full", **DISC, **keys})


@pytest.fixture(scope="module")
def foam_disc():
    template = build_model(disc_template(disc_config()))
    return template, disc_specimen(template, 500.0, 300.0, "y", whole=True)


def test_the_foam_is_generated_over_the_discs_box(foam_disc):
    template, spec = foam_disc
    assert template.mesh.lattice.facts["cells"] == [4, 2, 4] and template.mesh.lattice.facts["seeds"] == 64
    assert spec.facts["disc_cells_in_box"] == [4, 2, 4] and spec.height_um == pytest.approx(300.0, rel=1e-12)


def test_the_foam_disc_is_whole_struts_inside_the_radius_without_dangling_ones(foam_disc):
    template, spec = foam_disc
    box, disc = template.mesh.lattice, spec.model.mesh.lattice
    r = np.linalg.norm(disc.vertices[:, [0, 2]] - 0.5 * (box.box_um[0] + box.box_um[1])[[0, 2]], axis=1)
    assert r.max() <= 250.0 * (1 + 1e-9)
    # no dangling strut: off the plates every vertex joins two struts or more. A vertex on a plate
    # may join one: it is where the box cut a strut, which the plate holds (it carries the plate's
    # load into the foam, and leaves no free end)
    degree = np.bincount(disc.struts.ravel(), minlength=disc.n_vertices)
    plate = np.isin(np.arange(disc.n_vertices), np.concatenate([spec.top, spec.bottom]))
    assert degree[~plate].min() >= 2 and degree[plate].min() >= 1
    # struts whole: no vertex is a point where the box cut a strut at a lateral face, and every
    # vertex off the plates is a vertex of the foam (three struts or more in the uncut box)
    distance, at = cKDTree(box.vertices).query(disc.vertices)
    np.testing.assert_allclose(distance, 0.0, atol=1e-9)
    assert not box_cut_points(box, [0, 2])[at].any()
    box_degree = np.bincount(box.struts.ravel(), minlength=box.n_vertices)
    assert box_degree[at[~plate]].min() >= 3
    # every strut of the disc is a strut of the box, at its full length
    pairs = {tuple(p) for p in np.sort(box.struts, axis=1)}
    assert all(tuple(p) in pairs for p in np.sort(at[disc.struts], axis=1))
    # what the summary reports is what was built
    assert spec.facts["vertices"] == disc.n_vertices and spec.facts["struts"] == disc.n_struts
    assert spec.facts["struts_removed_dangling"] >= 0 and spec.facts["struts_cut_outside"] > 0


@pytest.mark.parametrize("plate, mu", [("rough", None), ("frictionless", None), ("friction", 0.3)])
def test_a_small_foam_disc_solves(foam_disc, plate, mu):
    template, _ = foam_disc
    r = compression(template, "disc-full", plate, 0.01, steps=1, friction_coefficient=mu, **DISC)
    assert np.isfinite(r.E_star_Pa) and r.E_star_Pa > 0
    assert r.specimen_facts["struts"] > 0


def test_friction_that_cannot_converge_says_where_struts_wedge():
    # a strut standing on a plate at a slant is pressed harder onto it by a push along it; where mu
    # times that rise exceeds 1 it wedges and Coulomb's law need not have one solution (Klarbring
    # 1990). Foam plates have such struts (a tiling's Kelvin plates: mu x dN/dq below 0.6 at mu 1);
    # this foam's plates do not converge at mu 0.3 (20,000 iterations on the command line; 300 here)
    from pcslab.errors import ModelError
    from pcslab.fem.friction import PlateFriction
    from pcslab.fem.linear import linear_system
    from pcslab.studies.specimens import plate_supports

    template = build_model(disc_template(disc_config(seed=3)))
    spec = disc_specimen(template, 500.0, 300.0, "y", whole=True)
    delta = 0.01 * spec.height_um
    nodes, sign = spec.plate_nodes()
    plates = PlateFriction(
        linear_system(spec.model, plate_supports(spec, "frictionless", delta)), nodes, 1, sign, delta
    )
    assert 1 / plates.self_coupling().max() == pytest.approx(0.176, abs=0.001)
    with pytest.raises(ModelError, match=r"it wedges.*try a coefficient below 0\.18"):
        plates.solve(0.3, max_iterations=300)


def test_plate_friction_lies_between_frictionless_and_bonded(foam_disc):
    template, _ = foam_disc
    E = {
        p: compression(template, "disc-full", p, 0.01, steps=1, friction_coefficient=mu, **DISC).E_star_Pa
        for p, mu in (("frictionless", None), ("friction", 0.3), ("rough", None))
    }
    assert E["frictionless"] <= E["friction"] * (1 + 1e-9) and E["friction"] <= E["rough"] * (1 + 1e-9)


@pytest.mark.parametrize("plate", ["rough", "frictionless"])
def test_a_bcc_foam_disc_is_the_kelvin_disc(plate):
    # A = 1 gives the Kelvin tiling over the same box (tests/test_voronoi.py, to 1e-9 of Ps): the
    # foam generated over the disc's box and the Kelvin period repeated over it are one lattice, and
    # the cut treats them alike (a tiling has no box cut points), so the discs are one model
    kelvin = build_model(disc_template(CompressionConfig(specimen="disc-full", **DISC)))
    foam = build_model(disc_template(disc_config(regularity=1.0)))
    a = compression(kelvin, "disc-full", plate, 0.01, steps=1, **DISC)
    b = compression(foam, "disc-full", plate, 0.01, steps=1, **DISC)
    assert a.specimen_facts["struts"] == b.specimen_facts["struts"]
    np.testing.assert_allclose(b.E_star_Pa, a.E_star_Pa, rtol=1e-9)
    np.testing.assert_allclose(b.poisson_ratio, a.poisson_ratio, rtol=1e-9)


def test_a_foam_generated_over_another_box_is_refused():
    model = build_model(CompressionConfig(**FOAM, cells=3))
    with pytest.raises(InputError, match=r"generate it with cells \[4, 2, 4\]"):
        disc_specimen(model, 500.0, 300.0, "y", whole=True)
    with pytest.raises(InputError, match="use specimen 'disc-full'"):
        disc_specimen(model, 500.0, 300.0, "y", whole=False)


def test_a_laguerre_foam_disc(tmp_path):
    args = [
        "compress",
        "--cell",
        "laguerre",
        "--pore-size-mean-um",
        "110",
        "--pore-size-sd-um",
        "25",
        "--seed",
        "2",
        "--specimen",
        "disc-full",
        "--diameter-mm",
        "0.5",
        "--thickness-mm",
        "0.22",
        "--plate",
        "frictionless",
        "--no-plot",
        "--out",
        str(tmp_path / "l"),
    ]
    assert main(args) == 0
    s = json.loads((tmp_path / "l" / "summary.json").read_text())
    assert s["cells"] == [6, 2, 6] and s["lattice"]["cells"] == [6, 2, 6] and s["E_star_Pa"] > 0


def test_compress_a_foam_disc_from_the_command_line(tmp_path, capsys):
    args = [
        "compress",
        "--cell",
        "voronoi",
        "--regularity",
        "0.6",
        "--cells",
        "4",
        "--seed",
        "3",
        "--specimen",
        "disc-full",
        "--diameter-mm",
        "1.0",
        "--thickness-mm",
        "0.3",
        "--no-plot",
    ]
    assert main([*args, "--out", str(tmp_path / "d")]) == 0
    s = json.loads((tmp_path / "d" / "summary.json").read_text())
    assert s["specimen"] == "disc-full" and s["cells"] == [8, 2, 8] and s["lattice"]["seeds"] == 256
    assert s["vertices"] > 0 and s["struts"] > 0 and s["E_star_Pa"] > 0
    assert {"struts_cut_outside", "struts_removed_dangling", "struts_removed_islands"} <= set(s)
    assert "dangling struts and" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--specimen", "disc", "--diameter-mm", "1", "--thickness-mm", "0.3"], "use specimen 'disc-full'"),
        (["--specimen", "eighth", "--cells", "2"], "use specimen 'full' or 'periodic'"),
        (["--specimen", "disc-full", "--diameter-mm", "1", "--thickness-mm", "0.2"], "at least two cells thick"),
        (["--specimen", "disc-full", "--diameter-mm", "0.3", "--thickness-mm", "0.3"], "narrower than three cells"),
    ],
)
def test_foam_discs_that_cannot_be_built_are_refused_in_one_line(tmp_path, capsys, argv, message):
    assert main(["compress", "--cell", "voronoi", "--regularity", "0.6", *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err
