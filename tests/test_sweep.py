"""Sweeps: plan, resume after kill -9, local vs Dask, failures recorded, config errors."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

import pcslab as pl
from pcslab.io.config import build_config
from pcslab.studies.sweep import SweepConfig, build_cases, sweep

BASE = {"cells": 3, "cell_count": 40, "cell_space_radius_um": 150.0, "fine_divisions": 4}


def config(variables, replicates=3, **settings):
    return build_config(
        SweepConfig, {"base": BASE, "sweep": {"replicates": replicates, "seed": 5, "variables": variables, **settings}}
    )


def test_plan_has_base_variables_and_grid():
    cfg = build_config(
        SweepConfig,
        {
            "base": BASE,
            "sweep": {
                "variables": {"cell_force_nn": [10, 20]},
                "grid": {"cell_count": [10, 20], "strut_modulus_mpa": [1, 2]},
            },
        },
    )
    ids = [c.case_id for c in build_cases(cfg.base, cfg.sweep)]
    assert ids == [
        "base",
        "cell_force_nn=10",
        "cell_force_nn=20",
        "grid:cell_count=10,strut_modulus_mpa=1",
        "grid:cell_count=10,strut_modulus_mpa=2",
        "grid:cell_count=20,strut_modulus_mpa=1",
        "grid:cell_count=20,strut_modulus_mpa=2",
    ]


def test_sweep_table_and_outputs(tmp_path):
    res = sweep(config({"cell_force_nn": [10, 40]}), tmp_path, workers=1)
    results = res["results"]
    assert len(results) == 9 and (results.status == "ok").all()
    assert list(results.case_id.unique()) == ["base", "cell_force_nn=10", "cell_force_nn=40"]
    assert results.seed.nunique() == 9  # independent, recorded seeds
    for name in (
        "results.parquet",
        "results.csv",
        "summary.csv",
        "report.md",
        "summary.json",
        "sweep_cell_force_nn.png",
    ):
        assert (tmp_path / name).exists()
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "results.parquet"), results, check_dtype=False)
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert list(summary.case_id) == ["base", "cell_force_nn=10", "cell_force_nn=40"]
    # a 3^3-cell, 40-cell base is not the thesis' nominal case: no Table 3.6 beside it
    report = (tmp_path / "report.md").read_text()
    assert "Table 3.6 is not shown" in report and "cells = 3x3x3 (nominal 7x7x7)" in report
    assert "thesis mean k_ce" not in report and "Units of the thesis' numbers" not in report


def test_linear_k_ce_does_not_depend_on_force_and_contraction_scales_with_it(tmp_path):
    res = sweep(config({"cell_force_nn": [10, 50]}, replicates=2, common_random_numbers=True), tmp_path, workers=1)
    r = res["results"]
    a = r[r.case_id == "cell_force_nn=10"].reset_index(drop=True)
    b = r[r.case_id == "cell_force_nn=50"].reset_index(drop=True)
    np.testing.assert_array_equal(a.seed, b.seed)  # common random numbers: the same placements
    # linear: the linearised shortening is proportional to F, so that k_ce does not change at all;
    # with the exact L1 (the thesis' measure) only through the small transverse part
    np.testing.assert_allclose(b.k_ce_linear_median_N_per_m, a.k_ce_linear_median_N_per_m, rtol=1e-9)
    np.testing.assert_allclose(b.k_ce_median_N_per_m, a.k_ce_median_N_per_m, rtol=0.05)
    # the face displacements scale with F exactly; %AC nearly (Eq. 2.12 multiplies two side lengths)
    for axis in "xy":
        np.testing.assert_allclose(b[f"size_change_{axis}_um"], 5 * a[f"size_change_{axis}_um"], rtol=1e-9)
    np.testing.assert_allclose(b.percent_area_contraction, 5 * a.percent_area_contraction, rtol=0.02)


def test_failed_case_is_recorded_and_the_rest_complete(tmp_path):
    cfg = config({"cell_space_radius_um": [1.0, 150.0], "cell_space_center_um": [[1.0, 1.0, 1.0]]}, replicates=2)
    res = sweep(cfg, tmp_path, workers=1)
    r = res["results"]
    bad = r[r.case_id == "cell_space_radius_um=1.0"]
    assert (bad.status == "failed").all() and bad.error.str.contains("holds no mesh node").all()
    assert (r[r.case_id == "cell_space_radius_um=150.0"].status == "ok").all()
    assert res["failed"] == 2


def test_local_processes_and_dask_give_identical_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    cfg = config({"strut_modulus_mpa": [1.0, 10.0]}, replicates=2)
    serial = sweep(cfg, tmp_path / "serial", workers=1, plots=False)["results"]
    local = sweep(cfg, tmp_path / "local", workers=2, plots=False)["results"]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        dask = sweep(cfg, tmp_path / "dask", scheduler=cluster.scheduler_address, plots=False)["results"]
    pd.testing.assert_frame_equal(local, serial)
    pd.testing.assert_frame_equal(dask, serial)


def test_resume_after_kill_9_gives_the_uninterrupted_table(tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text(
        "[base]\ncells = 3\ncell_count = 40\ncell_space_radius_um = 150.0\nfine_divisions = 4\n"
        "[sweep]\nreplicates = 40\nseed = 2\n[sweep.variables]\ncell_force_nn = [10, 30]\n"
    )
    command = [sys.executable, "-m", "pcslab.cli.main", "sweep", str(toml), "--workers", "1", "--no-plot"]
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [*command, "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    rows = out / "rows"
    deadline = time.time() + 120
    while time.time() < deadline and (not rows.exists() or len(list(rows.glob("*.json"))) < 10):
        time.sleep(0.005)
    assert proc.poll() is None  # rows appear while the sweep is still running
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    written = len(list(rows.glob("*.json")))
    assert 10 <= written < 100, written  # killed mid-sweep, well before the end
    assert subprocess.run([*command, "--out", str(out)], capture_output=True, check=False).returncode == 0
    resumed = pd.read_parquet(out / "results.parquet")
    assert (
        subprocess.run([*command, "--out", str(tmp_path / "clean")], capture_output=True, check=False).returncode == 0
    )
    clean = pd.read_parquet(tmp_path / "clean" / "results.parquet")
    assert len(resumed) == 120 and not resumed.duplicated(["case_id", "replicate"]).any()
    pd.testing.assert_frame_equal(resumed, clean)


@pytest.mark.parametrize(
    "values, match",
    [
        ({"sweep": {"variables": {"pore_sise_um": [1]}}}, "'pore_sise_um' is not a cell-matrix key"),
        ({"sweep": {"variables": {"cell_force_nn": []}}}, "needs a non-empty list"),
        ({"sweep": {"replicates": 0}}, "replicates: Input should be greater than or equal to 1"),
        ({"base": {"cell_count": -1}}, "base.cell_count: Input should be greater than or equal to 1"),
    ],
)
def test_bad_sweep_config(values, match):
    with pytest.raises(pl.InputError, match=match):
        build_config(SweepConfig, values)


def test_bad_values_and_other_sweep_in_the_same_dir(tmp_path):
    with pytest.raises(pl.InputError, match=r"sweep case 'cell_force_nn=-5': invalid config: cell_force_nn"):
        sweep(config({"cell_force_nn": [-5]}), tmp_path / "a", workers=1)
    sweep(config({"cell_force_nn": [10]}, replicates=1), tmp_path / "b", workers=1, plots=False)
    with pytest.raises(pl.InputError, match="holds the results of a different sweep"):
        sweep(config({"cell_force_nn": [20]}, replicates=1), tmp_path / "b", workers=1)


def test_sweep_accepts_the_corotational_formulation(tmp_path):
    cfg = config({"cell_force_nn": [0.01]}, replicates=1, formulation="corotational", include_base=False)
    r = sweep(cfg, tmp_path, workers=1, plots=False)["results"]
    assert (r.status == "ok").all() and (r.formulation == "corotational").all() and "buckled_struts" in r


def test_thesis_values_apply_to_the_nominal_base_only():
    from pcslab.reference import is_nominal_case, nominal_case_differences
    from pcslab.studies.cells import CellsConfig
    from pcslab.studies.sweep.report import thesis_applies

    nominal = CellsConfig().model_dump()  # the defaults are the thesis' Table 2.6
    assert is_nominal_case(nominal)
    assert is_nominal_case({**nominal, "divisions": 2, "fine_divisions": 6, "seed": 9})  # mesh and seed only
    reduced = CellsConfig(cells=3, cell_count=60).model_dump()
    assert not is_nominal_case(reduced)
    assert nominal_case_differences(reduced) == {"cells": ((3, 3, 3), (7, 7, 7)), "cell_count": (60, 1000)}
    assert not is_nominal_case({**nominal, "cell_space_radius_um": 150.0})
    assert not is_nominal_case({**nominal, "supports": "free-floating"})
    sweep_of = lambda base, **s: build_config(SweepConfig, {"base": base, "sweep": s}).model_dump()
    assert thesis_applies(sweep_of({}))
    assert not thesis_applies(sweep_of(BASE))
    assert not thesis_applies(sweep_of({}, formulation="corotational"))  # the thesis' analysis is linear


def _fake_results(values=(1.0, 10.0)):
    """Results of a strut_modulus_mpa sweep, two replicates per case, numbers made up."""
    rows = []
    cases = [("base", "base", None)] + [(f"strut_modulus_mpa={v}", "strut_modulus_mpa", v) for v in values]
    for index, (case_id, variable, value) in enumerate(cases):
        for rep in range(2):
            rows.append(
                {
                    "case_id": case_id,
                    "case_index": index,
                    "variable": variable,
                    "value": value,
                    "replicate": rep,
                    "status": "ok",
                    "k_ce_median_N_per_m": 0.01 + rep,
                    "k_ce_geomean_N_per_m": 0.02,
                    "k_ce_mean_N_per_m": 0.03,
                    "k_ce_abs_mean_N_per_m": 0.5 + rep,
                    "percent_area_contraction": 0.03 + 0.01 * rep,
                    "n_shortened": 50,
                    "n_lengthened": 10,
                }
            )
    return pd.DataFrame(rows)


@pytest.mark.parametrize("base, thesis", [({}, True), (BASE, False)])
def test_report_and_box_plots_show_table_3_6_for_the_nominal_base_only(tmp_path, saved_figures, base, thesis):
    from pcslab.studies.sweep.report import THESIS_MARKER, plot_boxes, summary_table, thesis_applies, write_report

    cfg = build_config(SweepConfig, {"base": base, "sweep": {"variables": {"strut_modulus_mpa": [1.0, 10.0]}}})
    results = _fake_results()
    meta = {"simulations": len(results), "replicates": 2, "seed": 1, "config": cfg.model_dump()}
    report = write_report(tmp_path, summary_table(results), results, meta).read_text()
    # thesis Table 3.6: Es = 1 MPa -> k_ce 0.35 N/m, %AC 0.25; Es = 10 MPa -> 4.61, 0.012; nominal 2.69, 0.027
    for row in ("| 0.35 | ", "| 4.61 | ", "| 2.69 | "):
        assert (row in report) is thesis
    assert ("Table 3.6 is not shown" in report) is not thesis
    plot_boxes(tmp_path, results, thesis=thesis_applies(meta["config"]))
    fig = saved_figures[-1]
    stars = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_marker() == THESIS_MARKER["marker"]]
    if thesis:
        k_ce, ac = stars
        np.testing.assert_allclose(k_ce.get_ydata(), [0.35, 4.61], rtol=1e-12)
        np.testing.assert_allclose(ac.get_ydata(), [0.25, 0.012], rtol=1e-12)
    else:
        assert stars == []


def test_sweep_command_lists_exactly_the_files_it_wrote(tmp_path, capsys, monkeypatch):
    from pcslab.cli.main import main
    from tests.output_helpers import files_in, printed_files

    monkeypatch.setenv("COLUMNS", "1000")
    toml = tmp_path / "s.toml"
    toml.write_text(
        "[base]\ncells = 3\ncell_count = 20\ncell_space_radius_um = 150.0\nfine_divisions = 4\n"
        "[sweep]\nreplicates = 1\n[sweep.variables]\ncell_force_nn = [10, 40]\n"
    )
    out = tmp_path / "s"
    assert main(["sweep", str(toml), "--out", str(out), "--workers", "1", "--no-plot"]) == 0
    _, names = printed_files(capsys.readouterr().out)
    assert sorted(names) == files_in(out) and not any(n.endswith(".png") for n in names)
