"""Figures: fit lines clipped to the data, the buckling point and Harley 2007a on a crush curve,
the picture of a cell run, and labels with units on every axis."""

import re
from types import SimpleNamespace

import numpy as np
import pytest

from pcslab.io.plots import Line, Point, clip_line, stress_strain_figure
from tests.output_helpers import axis_labels

UNIT_AT_END = re.compile(r"\([^()]+\)$")


def test_clip_line_keeps_the_part_inside_the_window():
    # y = 4231 x reaches 90 at x = 90 / 4231 (the cubic crush of docs: E* 4231 Pa, curve up to 90 Pa)
    np.testing.assert_allclose(clip_line(4231.0, 0.0, (0.0, 0.5), (0.0, 90.0)), (0.0, 90.0 / 4231.0), rtol=1e-12)
    # y = 7 + 163 x stays inside 0..90 up to x = 83 / 163 = 0.509; within 0..0.5 all of it
    np.testing.assert_allclose(clip_line(163.0, 7.0, (0.0, 1.0), (0.0, 90.0)), (0.0, 83.0 / 163.0), rtol=1e-12)
    np.testing.assert_allclose(clip_line(163.0, 7.0, (0.0, 0.5), (0.0, 90.0)), (0.0, 0.5), rtol=1e-12)
    np.testing.assert_allclose(clip_line(-10.0, 5.0, (0.0, 1.0), (0.0, 90.0)), (0.0, 0.5), rtol=1e-12)
    assert clip_line(0.0, 100.0, (0.0, 1.0), (0.0, 90.0)) is None
    assert clip_line(1000.0, 200.0, (0.0, 1.0), (0.0, 90.0)) is None


def _bilinear_crush():
    """A crush curve of 0-25 Pa whose E* tangent, drawn to 0.25 strain, would reach 1000 Pa (the issue's
    cubic plot): 4000 Pa up to the buckling strain 0.002, then a 35 Pa plateau."""
    from pcslab.studies.curves import curve_landmarks

    strain = np.concatenate([np.linspace(0.0, 0.002, 5), np.linspace(0.01, 0.5, 40)])
    stress = np.where(strain <= 0.002, 4000.0 * strain, 8.0 + 35.0 * (strain - 0.002))
    lm = curve_landmarks(strain, stress, initial_upto=0.002).summary()
    return SimpleNamespace(strain=strain, stress_Pa=stress, E_star_Pa=lm.pop("E_star_Pa"), landmarks=lm)


def _data_lines(ax):
    return [ln for ln in ax.get_lines() if ln.get_linestyle() not in ("None", "none", "")]


def test_fit_lines_lie_within_the_data():
    result = _bilinear_crush()
    lines = [
        Line(result.E_star_Pa, 0.0, 0.0, 0.25, "E*"),  # as the old plot drew it: to 1000 Pa
        Line(35.0, 7.93, 0.0, np.inf, "plateau"),
        Line(206.0, 0.0, 0.0, 0.087, "Harley E*"),
    ]
    fig = stress_strain_figure([(result.strain, result.stress_Pa, "pcslab")], lines)
    ax = fig.axes[0]
    top = result.stress_Pa.max()  # 25.4 Pa, from the curve's definition above
    for ln in _data_lines(ax):
        y = np.asarray(ln.get_ydata(), float)
        assert y.min() >= -1e-9 and y.max() <= top * (1 + 1e-12), ln.get_label()
    assert ax.get_ylim()[1] <= 1.1 * top  # the axis is the curve's, not the tangent's


def test_crush_figure_marks_buckling_and_harley(saved_figures, tmp_path):
    from pcslab.cli.compress import plot_curve

    result = _bilinear_crush()
    summary = {
        "specimen": "eighth",
        "plate": "rough",
        "config": {"formulation": "corotational"},
        "pore_size_um": 96.0,
        "cell": "cubic",
        "strut_thickness_um": 2.55,
        "strut_modulus_mpa": 5.28,
    }
    plot_curve(tmp_path / "stress_strain.png", result, summary)
    fig = saved_figures[-1]
    ax = fig.axes[0]
    (inset,) = ax.child_axes
    names = [t.get_text() for t in ax.get_legend().get_texts()]
    # the buckling point of the curve above: E* and plateau lines meet at strain 0.002, 8 Pa
    assert any(n.startswith("buckling point: strain 0.002, 8 Pa") for n in names)
    # Harley 2007a, Table 1.1, Ps = 96 um: E* 206 +- 36 Pa, plateau 98 +- 15 Pa
    assert "Harley 2007a experiment, Ps = 96 um: E* 206 +- 36 Pa" in names
    assert any(n.startswith("Harley 2007a experiment, Ps = 96 um: plateau 98 +- 15 Pa") for n in names)
    # the buckling strain is 0.4 % of the crush: the inset shows strains up to 4 times it
    np.testing.assert_allclose(inset.get_xlim()[1], 0.008, rtol=1e-9)
    for ln in _data_lines(ax):
        assert np.max(ln.get_ydata()) <= result.stress_Pa.max() * (1 + 1e-12)
    assert all(UNIT_AT_END.search(t) for t in axis_labels(fig))


def test_points_beyond_the_curve_are_left_out():
    strain = np.linspace(0.0, 0.05, 6)
    fig = stress_strain_figure([(strain, 80.0 * strain, "linear")], points=[Point(0.079, 18.0, "Harley buckling")])
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["linear"]


@pytest.mark.parametrize(
    "max_u, length, scale", [(8.6, 53.0, 1.0), (0.3, 50.0, 10.0), (0.01, 50.0, 500.0), (0.0, 50.0, 1.0)]
)
def test_displacement_scale(max_u, length, scale):
    from pcslab.studies.cells.picture import displacement_scale

    # a 1-2-5 factor making the largest displacement at most a tenth of a strut (VISIBLE_SHARE)
    assert displacement_scale(max_u, length) == scale


def test_cell_picture_shows_cells_cell_space_supports_and_a_cut(saved_figures, tmp_path):
    from matplotlib.patches import Circle

    from pcslab.studies.cells import CellsConfig, CellStudy
    from pcslab.studies.cells.output import write_cell_outputs

    cfg = CellsConfig(cells=3, cell_count=30, cell_space_radius_um=150.0, fine_divisions=4)
    study = CellStudy(cfg)
    result = study.run([1])[0]
    summary = write_cell_outputs(tmp_path, study, result, cfg.model_dump())
    fig = saved_figures[-1]
    ax3d, cut = fig.axes[0], fig.axes[1]
    title = fig._suptitle.get_text()
    assert "30 cells of 25 nN" in title and "supports fixed-z-faces" in title
    assert f"%AC = {summary['percent_area_contraction']:.4g} %" in title  # with its unit
    legend3d = [t.get_text() for t in ax3d.get_legend().get_texts()]
    assert legend3d == ["cells (30)", "cell space", "supported nodes"]
    assert [len(c.get_segments()) for c in ax3d.collections if c.get_label() == "cells (30)"] == [30]
    # the cut: the cell space's section through its centre is the full radius, 150 um
    circles = [p for p in cut.patches if isinstance(p, Circle)]
    assert len(circles) == 1 and circles[0].get_radius() == pytest.approx(150.0, rel=1e-12)
    arrows = [c for c in cut.collections if c.get_label().startswith("cell forces")]
    assert len(arrows) == 1 and len(arrows[0].get_offsets()) > 0  # two arrows per cell in the slab
    # fixed z faces show edge-on: supported nodes at the bottom and top of the cut
    held = next(c for c in cut.collections if c.get_label() == "supported nodes").get_offsets()
    z = study.mesh.nodes[:, 2]
    np.testing.assert_allclose(sorted({round(v, 6) for v in held[:, 1]}), [z.min(), z.max()], atol=1e-6)
    assert all(UNIT_AT_END.search(t) for t in axis_labels(fig))


def test_sweep_and_optimisation_figures_label_every_axis_with_a_unit(saved_figures, tmp_path):
    from pcslab.io.config import build_config
    from pcslab.studies.optimize import OptimizeConfig, optimize

    base = {"cells": 3, "cell_count": 40, "cell_space_radius_um": 150.0, "fine_divisions": 4}
    cfg = build_config(
        OptimizeConfig,
        {
            "base": base,
            "optimize": {
                "trials": 5,
                "replicates": 1,
                "seed": 3,
                "minimize": ["percent_area_contraction"],
                "targets": {"k_ce_median_N_per_m": 0.01},
                "sampler": "random",
                "variables": {"strut_modulus_mpa": [1.0, 10.0], "strut_thickness_um": [1.0, 8.0]},
            },
        },
    )
    optimize(cfg, tmp_path)
    labels = [t for fig in saved_figures for t in axis_labels(fig)]
    assert len(saved_figures) >= 2 and labels
    for text in labels:
        assert UNIT_AT_END.search(text) and not re.search(r"[a-z]+_[a-z]+_[a-z]+", text), text


@pytest.mark.parametrize("chosen", ["pyplot", "env"])
def test_figures_keep_the_backend_the_user_chose(tmp_path, chosen):
    # a notebook's inline figures must keep showing after pcslab writes a PNG (it used to force Agg)
    import os
    import subprocess
    import sys

    pick = 'import matplotlib; matplotlib.use("svg"); import matplotlib.pyplot\n' if chosen == "pyplot" else ""
    code = (
        pick + "import matplotlib\nfrom pcslab.io.plots import plot_stress_strain\n"
        f"plot_stress_strain({str(tmp_path / 'c.png')!r}, [([0, 1], [0, 1], 'c')])\n"
        "print(matplotlib.get_backend())"
    )
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    if chosen == "env":
        env["MPLBACKEND"] = "svg"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split()[-1].lower() == "svg" and (tmp_path / "c.png").exists()


def test_figures_default_to_agg(tmp_path):
    import os
    import subprocess
    import sys

    code = (
        "import matplotlib\nfrom pcslab.io.plots import plot_stress_strain\n"
        f"plot_stress_strain({str(tmp_path / 'c.png')!r}, [([0, 1], [0, 1], 'c')])\n"
        "print(matplotlib.get_backend())"
    )
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split()[-1].lower() == "agg"
