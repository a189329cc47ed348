"""Runs killed at any point resume to the table of an uninterrupted run; workers die with their run.

The optimisation is killed right after chosen writes to its database: before a trial exists, with
the trial but no parameters, with one of two, with both but before the evaluation, while the
results are recorded, and after a trial is told. ``benchmarks/kill_resume.py`` adds kills at
random moments (``kill -9``) of an optimisation and a sweep.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from pcslab.cli.main import main

HERE = Path(__file__).parent
OPTIMIZE = """[base]
cells = 2
cell_count = 10
cell_space_radius_um = 100.0
fine_divisions = 2
[optimize]
trials = 5
replicates = 1
seed = 4
minimize = ["percent_area_contraction"]
[optimize.variables]
strut_modulus_mpa = [1.0, 10.0]
strut_thickness_um = [1.0, 8.0]
[optimize.constraints]
porosity_percent_eq13 = { min = 98.0 }
"""


@pytest.fixture(scope="module")
def optimisation(tmp_path_factory):
    root = tmp_path_factory.mktemp("kill")
    cfg = root / "opt.toml"
    cfg.write_text(OPTIMIZE)
    assert main(["optimize", str(cfg), "--out", str(root / "clean")]) == 0
    return cfg, pd.read_csv(root / "clean" / "trials.csv")


# 2 parameters per trial: set_trial_param call 5 is trial 2's first, call 6 its second
@pytest.mark.parametrize(
    "method, n",
    [
        ("create_new_trial", 3),  # trial 2 exists, no parameters
        ("set_trial_param", 5),  # trial 2 has one of its two parameters
        ("set_trial_param", 6),  # trial 2 suggested, not yet evaluated
        ("set_trial_user_attr", 4),  # trial 1's results half recorded
        ("set_trial_state_values", 3),  # trial 2 told: complete
        ("set_trial_state_values", 2),  # trial 1 told; trial 2 not yet asked
    ],
)
def test_optimisation_killed_at_a_write_resumes_exactly(tmp_path, optimisation, method, n):
    cfg, clean = optimisation
    out = tmp_path / "cut"
    crashed = subprocess.run(
        [sys.executable, str(HERE / "crash_driver.py"), method, str(n), "--", "optimize", str(cfg), "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert crashed.returncode == 9, crashed.stderr
    assert main(["optimize", str(cfg), "--out", str(out)]) == 0
    pd.testing.assert_frame_equal(pd.read_csv(out / "trials.csv"), clean)


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc to find the worker processes")
def test_workers_exit_when_their_sweep_is_killed(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text(
        "[base]\ncells = 3\ncell_count = 50\ncell_space_radius_um = 150.0\n"
        "[sweep]\nreplicates = 40\n[sweep.variables]\ncell_force_nn = [10.0, 20.0, 30.0]\n"
    )
    run = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pcslab.cli.main",
            "sweep",
            str(cfg),
            "--workers",
            "2",
            "--no-plot",
            "--out",
            str(tmp_path / "o"),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.time() + 60
    while time.time() < deadline and not list((tmp_path / "o").glob("rows/*")):
        time.sleep(0.2)  # the workers are up once rows arrive
    workers = _children(run.pid)
    assert len(workers) >= 2, "the sweep did not start its workers"
    os.kill(run.pid, signal.SIGKILL)
    run.wait()
    # each worker checks its parent every PARENT_POLL_S = 1 s; the resource tracker follows them
    deadline = time.time() + 15
    while time.time() < deadline and any(_alive(p) for p in workers):
        time.sleep(0.2)
    left = [p for p in workers if _alive(p)]
    for p in left:
        os.kill(p, signal.SIGKILL)
    assert not left, f"orphaned worker processes {left}"
