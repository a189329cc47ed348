"""Valid but unusual runs a review found mishandled (2026-12-25): cells on supported nodes, a
nonlinear cell run that stops, a fine zone over the whole lattice, graded struts' elements."""

import json

import numpy as np
import pytest

from pcslab.cli.main import main
from pcslab.errors import EXIT_INVALID
from pcslab.studies.cells.results import stiffness_statistics


def test_cells_between_supported_nodes_are_counted_and_left_out():
    # k_ce = F / (L0 - L1) is infinite where neither node moves: not shortened, not in the statistics
    stats = stiffness_statistics(np.array([np.inf, 2.0, -1.0, np.inf]))
    assert (stats["n_cells"], stats["n_pinned"], stats["n_shortened"], stats["n_lengthened"]) == (4, 2, 1, 1)
    np.testing.assert_allclose(stats["k_ce_median_N_per_m"], 0.5, rtol=1e-12)  # median of 2 and -1
    none = stiffness_statistics(np.array([np.inf]), np.array([np.inf]))
    assert none["n_pinned"] == 1 and np.isnan(none["k_ce_median_N_per_m"]) and np.isnan(none["k_ce_q25_N_per_m"])
    assert np.isnan(none["k_ce_linear_median_N_per_m"])


def test_a_cell_run_whose_only_cell_is_pinned_writes_its_summary(tmp_path, caplog):
    # one cubic cell fixed on its z faces: the one random pair lies on supported nodes
    out = tmp_path / "o"
    argv = ["cells", "--cell", "cubic", "--cells", "1", "--fine-divisions", "2", "--cell-count", "1"]
    assert main([*argv, "--out", str(out), "--no-plot"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["n_pinned"] == 1 and s["k_ce_median_N_per_m"] is None  # NaN is written as null
    assert "1 of 1 cells pull between two nodes that do not move" in caplog.text


def test_a_nonlinear_cell_run_that_stops_says_so_and_what_to_change(tmp_path, capsys):
    out = tmp_path / "o"
    argv = ["cells", "--cells", "2", "--fine-divisions", "2", "--cell-count", "5", "--formulation", "corotational"]
    argv += ["--cell-force-nn", "1000000", "--stabilisation", "0"]
    assert main([*argv, "--out", str(out), "--no-plot"]) == EXIT_INVALID
    s = json.loads((out / "summary.json").read_text())
    assert s["success"] is False and "no convergence beyond load factor" in s["message"]
    assert "--stabilisation 0.001" in s["message"] and s["config"]["cell_force_nn"] == 1e6
    assert "STOPPED" in capsys.readouterr().out


def test_a_fine_zone_over_the_whole_lattice_counts_every_strut_fine(tmp_path):
    out = tmp_path / "o"
    argv = ["lattice", "--cells", "2", "--fine-zone", "sphere", "--fine-zone-radius-um", "1000"]
    assert main([*argv, "--fine-divisions", "3", "--out", str(out), "--no-plot"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["fine_struts"] == s["struts"] and s["elements"] == 3 * s["struts"]


@pytest.mark.parametrize("divisions", ["1", "2"])
def test_a_lattice_of_graded_struts_needs_three_elements(tmp_path, capsys, divisions):
    argv = ["lattice", "--cells", "2", "--node-area-ratio", "5", "--divisions", divisions, "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    assert "need at least 3 elements per strut" in capsys.readouterr().err


def test_a_corotational_compression_of_graded_struts_takes_three_elements():
    from pcslab.studies.compression import CompressionConfig

    cfg = CompressionConfig(formulation="corotational", node_area_ratio=5.0, cells=2)
    assert cfg.divisions == 3 and CompressionConfig(formulation="corotational", cells=2).divisions == 2
