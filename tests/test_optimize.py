"""Design optimisation: finds the known optimum, resumes exactly, never lists infeasible designs."""

import json
import math

import numpy as np
import pandas as pd
import pytest

import pcslab as pl
from pcslab.io.config import build_config
from pcslab.studies.optimize import OptimizeConfig, optimize
from pcslab.studies.optimize.engine import open_study
from pcslab.studies.optimize.sampling import ask, distributions, trial_sampler

BASE = {"cells": 3, "cell_count": 40, "cell_space_radius_um": 150.0, "fine_divisions": 4}
THESIS_LIKE = {
    "trials": 100,
    "replicates": 1,
    "seed": 3,
    "minimize": ["percent_area_contraction"],
    "variables": {"strut_modulus_mpa": [1.0, 10.0], "strut_thickness_um": [1.0, 8.0]},
    "constraints": {"porosity_percent_eq13": {"min": 98.0}},
}


def config(**settings):
    return build_config(OptimizeConfig, {"base": BASE, "optimize": {**THESIS_LIKE, **settings}})


@pytest.mark.slow
def test_finds_the_bound_optimum_in_100_trials(tmp_path):
    # %AC falls as Es and t grow, so the optimum is Es at its upper bound and t where the porosity
    # by Eq. 1.3-1.4 reaches 98 %: t = Ps sqrt(0.02 / 8.19)
    best = optimize(config(), tmp_path)
    t_star = 150.0 * math.sqrt(0.02 / 8.19)
    assert best["feasible"]
    np.testing.assert_allclose(best["params"]["strut_modulus_mpa"], 10.0, rtol=0.02)
    np.testing.assert_allclose(best["params"]["strut_thickness_um"], t_star, rtol=0.02)
    assert best["porosity_percent_eq13"] >= 98.0
    candidates = pd.read_csv(tmp_path / "candidates.csv")
    trials = pd.read_csv(tmp_path / "trials.csv")
    assert len(trials) == 100 and (candidates.porosity_percent_eq13 >= 98.0).all()
    assert set(candidates.number) <= set(trials.number[trials.feasible])
    assert (~trials.feasible).any()  # the optimiser did try infeasible designs ...
    assert not set(candidates.number) & set(trials.number[~trials.feasible])  # ... and never lists them
    for name in ("best.json", "history.png", "importance.png", "study.db"):
        assert (tmp_path / name).exists()


def test_resume_gives_the_same_trial_history(tmp_path):
    cfg_short, cfg_long = config(trials=6), config(trials=9)
    clean = tmp_path / "clean"
    optimize(cfg_long, clean)
    # interrupted: 6 trials done, the 7th asked (running) when the process died
    cut = tmp_path / "cut"
    optimize(cfg_short, cut)
    study = open_study(cfg_long, cut)
    ask(study, cfg_long.optimize, distributions(cfg_long))
    optimize(cfg_long, cut)
    a = pd.read_csv(clean / "trials.csv")
    b = pd.read_csv(cut / "trials.csv")
    pd.testing.assert_frame_equal(a, b)
    assert len(b) == 9 and (b.state == "COMPLETE").all()


def test_several_objectives_give_a_pareto_front(tmp_path):
    cfg = config(
        trials=12, sampler="nsga2", minimize=["percent_area_contraction"], targets={"k_ce_median_N_per_m": 0.01}
    )
    best = optimize(cfg, tmp_path)
    front = best["pareto_front"]
    assert len(front) >= 1 and (tmp_path / "pareto.png").exists()
    values = np.array(
        [[p["objective_percent_area_contraction"], p["objective_log10_distance_k_ce_median_N_per_m"]] for p in front]
    )
    for i in range(len(values)):  # nobody on the front is dominated by another on it
        assert not np.any(np.all(values <= values[i], axis=1) & np.any(values < values[i], axis=1))


def test_a_failing_design_is_recorded(tmp_path):
    # struts thicker than they are long (53 um): every design is rejected by the model
    cfg = config(trials=4, variables={"strut_thickness_um": [60.0, 70.0]}, constraints={})
    best = optimize(cfg, tmp_path)
    trials = pd.read_csv(tmp_path / "trials.csv")
    assert (trials.state == "FAIL").all() and trials.error.str.contains("must be smaller than the strut").all()
    assert best["params"] is None and best["failed"] == 4


@pytest.mark.parametrize(
    "settings, match",
    [
        ({"variables": {"pore_sise_um": [1, 2]}}, "'pore_sise_um' is not a numeric cell-matrix key"),
        ({"variables": {"strut_modulus_mpa": [5, 1]}}, r"low < high, got \[5.0, 1.0\]"),
        ({"sampler": "cmaes2"}, "unknown sampler 'cmaes2'"),
        ({"minimize": [], "maximize": [], "targets": {}}, "at least one objective"),
        ({"constraints": {"porosity_percent": {}}}, "a constraint needs min, max or both"),
        ({"trials": 0}, "trials: Input should be greater than or equal to 1"),
    ],
)
def test_bad_optimize_config(settings, match):
    with pytest.raises(pl.InputError, match=match):
        config(**settings)


def test_cli_optimize_and_other_study_in_the_same_dir(tmp_path, capsys):
    from pcslab.cli.main import main

    toml = tmp_path / "o.toml"
    toml.write_text(
        "[base]\ncells = 3\ncell_count = 40\ncell_space_radius_um = 150.0\nfine_divisions = 4\n"
        "[optimize]\ntrials = 3\nreplicates = 1\n[optimize.variables]\nstrut_modulus_mpa = [1.0, 10.0]\n"
    )
    assert main(["optimize", str(toml), "--out", str(tmp_path / "o")]) == 0
    best = json.loads((tmp_path / "o" / "best.json").read_text())
    assert set(best["params"]) == {"strut_modulus_mpa"} and best["trials"] == 3
    toml.write_text(toml.read_text().replace("[1.0, 10.0]", "[2.0, 10.0]"))
    assert main(["optimize", str(toml), "--out", str(tmp_path / "o")]) == 2
    assert "made with another config" in capsys.readouterr().err


def test_best_so_far_has_no_gaps_after_the_first_feasible_trial():
    from pcslab.studies.optimize.report import best_so_far

    values = [5.0, 0.5, 4.0, 0.1, 6.0, 2.0, 0.2]
    feasible = [False, False, True, False, True, True, False]
    best = best_so_far(values, feasible)
    # by hand: nothing before trial 2; then 4, 4 (trial 3 infeasible), 4, 2, 2
    np.testing.assert_array_equal(best, [np.nan, np.nan, 4.0, 4.0, 4.0, 2.0, 2.0])
    np.testing.assert_array_equal(
        best_so_far(values, feasible, maximize=True), [np.nan, np.nan, 4.0, 4.0, 6.0, 6.0, 6.0]
    )


def test_history_line_is_unbroken_and_the_printed_files_exist(tmp_path, capsys, saved_figures, monkeypatch):
    from pcslab.cli.main import main
    from tests.output_helpers import files_in, printed_files

    monkeypatch.setenv("COLUMNS", "1000")
    toml = tmp_path / "o.toml"
    # porosity (Eq. 1.3) above 99.5 % needs t < 150 sqrt(0.005 / 8.19) = 3.7 um: designs of thicker struts
    # are infeasible, so trials of both kinds alternate
    toml.write_text(
        "[base]\ncells = 3\ncell_count = 40\ncell_space_radius_um = 150.0\nfine_divisions = 4\n"
        '[optimize]\ntrials = 8\nreplicates = 1\nsampler = "random"\nseed = 4\n'
        "[optimize.variables]\nstrut_modulus_mpa = [1.0, 10.0]\nstrut_thickness_um = [1.0, 8.0]\n"
        "[optimize.constraints]\nporosity_percent_eq13 = { min = 99.5 }\n"
    )
    out = tmp_path / "o"
    assert main(["optimize", str(toml), "--out", str(out)]) == 0
    trials = pd.read_csv(out / "trials.csv")
    first = int(np.argmax(trials.feasible))
    assert trials.feasible.any() and not trials.feasible[first:].all()  # an infeasible trial after a feasible one
    history = saved_figures[0]
    (line,) = [ln for ln in history.axes[0].get_lines() if ln.get_label() == "best feasible so far"]
    y = np.asarray(line.get_ydata(), float)
    assert np.isnan(y[:first]).all() and np.isfinite(y[first:]).all()
    _folder, names = printed_files(capsys.readouterr().out)
    assert sorted(names) == files_in(out) and "importance.png" in names


@pytest.mark.parametrize("stored, trials", [(0, 6), (1, 6), (0, 12), (1, 12)])
def test_trial_killed_while_being_asked_gets_its_own_parameters(tmp_path, stored, trials):
    # the process died after writing the trial and `stored` of its two parameters: the resumed run
    # completes it with the parameters an uninterrupted run drew; 12 trials reach TPE's model-based
    # (relative) sampling after its 10 random start-up trials, 6 stay in them
    cfg_cut, cfg = config(trials=trials - 1, replicates=1), config(trials=trials + 1, replicates=1)
    clean, cut = tmp_path / "clean", tmp_path / "cut"
    optimize(cfg, clean)
    optimize(cfg_cut, cut)
    study = open_study(cfg, cut)
    study.sampler = trial_sampler(cfg.optimize, trials - 1)
    trial = study.ask()
    for name, d in list(distributions(cfg).items())[:stored]:
        trial.suggest_float(name, d.low, d.high)
    optimize(cfg, cut)
    pd.testing.assert_frame_equal(pd.read_csv(clean / "trials.csv"), pd.read_csv(cut / "trials.csv"))
