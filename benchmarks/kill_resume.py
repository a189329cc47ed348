"""Kill an optimisation and a sweep with ``kill -9`` at random moments, then check the tables.

Each study is run once uninterrupted, then again from scratch in a chain of ``--kills`` runs, each
killed (SIGKILL, the whole process group: the run and its workers) after a random delay, and
finally run to completion. The final tables must equal the uninterrupted ones (timings aside).

    python benchmarks/kill_resume.py [--kills 10] [--seed 0] [--workers 2]

Last line: one JSON object (kills, whether each table matched, seconds).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

BASE = "[base]\ncells = 3\ncell_count = 60\ncell_space_radius_um = 150.0\nfine_divisions = 4\n"
OPTIMIZE = (
    BASE
    + """[optimize]
trials = 16
replicates = 2
seed = 2
minimize = ["percent_area_contraction"]
[optimize.variables]
strut_modulus_mpa = [1.0, 10.0]
strut_thickness_um = [1.0, 8.0]
[optimize.constraints]
porosity_percent_eq13 = { min = 98.0 }
"""
)
SWEEP = (
    BASE
    + """[sweep]
replicates = 40
seed = 3
[sweep.variables]
cell_force_nn = [10.0, 40.0]
strut_modulus_mpa = [1.0, 5.0]
"""
)


def command(kind: str, cfg: Path, out: Path, workers: int) -> list[str]:
    return [
        sys.executable,
        "-m",
        "pcslab.cli.main",
        kind,
        str(cfg),
        "--out",
        str(out),
        "--workers",
        str(workers),
        "--no-plot" if kind == "sweep" else "--trials=16",
    ]


def run(cmd, timeout=None) -> int:
    return subprocess.run(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=timeout, check=False
    ).returncode


def kill_after(cmd, delay: float) -> bool:
    """Start ``cmd``, SIGKILL its process group after ``delay`` s; True if it was still running."""
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        p.wait(timeout=delay)
        return False
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
        return True


def table(kind: str, out: Path) -> pd.DataFrame:
    if kind == "optimize":
        return pd.read_csv(out / "trials.csv")
    frame = pd.read_csv(out / "results.csv")
    frame = frame.drop(columns=[c for c in frame.columns if c.endswith("_s") or c == "traceback"])
    return frame.sort_values(["case_id", "replicate"]).reset_index(drop=True)


def check(kind: str, text: str, root: Path, kills: int, rng, workers: int) -> dict:
    cfg = root / f"{kind}.toml"
    cfg.write_text(text)
    t0 = time.perf_counter()
    assert run(command(kind, cfg, root / f"{kind}_clean", workers)) == 0
    clean_s = time.perf_counter() - t0
    out = root / f"{kind}_killed"
    landed = 0
    for _ in range(kills):
        landed += kill_after(command(kind, cfg, out, workers), float(rng.uniform(1.5, max(2.0, 0.3 * clean_s))))
    assert run(command(kind, cfg, out, workers)) == 0
    a, b = table(kind, root / f"{kind}_clean"), table(kind, out)
    try:
        pd.testing.assert_frame_equal(a, b)
        same = True
    except AssertionError as e:
        print(f"{kind}: tables differ: {e}", file=sys.stderr)
        same = False
    print(f"{kind}: {landed} of {kills} kills landed mid-run; tables equal: {same}; clean run {clean_s:.1f} s")
    return {f"{kind}_kills_landed": landed, f"{kind}_tables_equal": same, f"{kind}_clean_s": clean_s}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--kills", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        figures = {"kills": args.kills, "workers": args.workers, "seed": args.seed}
        for kind, text in (("optimize", OPTIMIZE), ("sweep", SWEEP)):
            figures.update(check(kind, text, Path(tmp), args.kills, rng, args.workers))
    figures["total_s"] = time.perf_counter() - t0
    print(json.dumps(figures))
    return 0 if figures["optimize_tables_equal"] and figures["sweep_tables_equal"] else 1


if __name__ == "__main__":
    sys.exit(main())
