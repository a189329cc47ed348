"""``pcslab sweep``: replicated variable-effect studies (thesis section 2.7), resumable, parallel."""

from __future__ import annotations

import argparse
from pathlib import Path

from pcslab.cli.execution import check_execution
from pcslab.errors import EXIT_INVALID

HELP = "Variable-effect sweep: each value run for R replicates, in parallel; resumes after a crash."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", nargs="?", help="sweep TOML with [base] and [sweep] tables")
    parser.add_argument("--out", required=True, help="output directory (a restart with the same one resumes)")
    parser.add_argument("--replicates", type=int, help="simulations per value [sweep.replicates, 20]")
    parser.add_argument("--workers", type=int, help="local worker processes [all cores]")
    parser.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://HOST:8786 (instead of local workers)")
    parser.add_argument("--retry-failed", action="store_true", help="run failed simulations again")
    parser.add_argument("--no-plot", action="store_true", help="skip the figures")


def load(args: argparse.Namespace):
    from pcslab.io.config import build_config, read_toml
    from pcslab.studies.sweep import SweepConfig

    values = read_toml(args.config) if args.config else {}
    if args.replicates is not None and isinstance(values.setdefault("sweep", {}), dict):  # else refused below
        values["sweep"]["replicates"] = args.replicates
    refuse_study_exclusive_keys(values, "sweep", ("variables", "grid"))
    return build_config(SweepConfig, values)


def refuse_study_exclusive_keys(values: dict, table: str, varied: tuple) -> None:
    """A study's ``[base]`` with the keys its ``[table]`` varies, as the user gave them
    (:func:`~pcslab.io.config.refuse_exclusive_keys`)."""
    from pcslab.io.config import refuse_exclusive_keys
    from pcslab.studies.cells import CellsConfig

    base, study = values.get("base"), values.get(table)
    given = dict(base) if isinstance(base, dict) else {}
    for name in varied:
        part = study.get(name) if isinstance(study, dict) else None
        if isinstance(part, dict):
            given.update({k: None for k in part})
    refuse_exclusive_keys(CellsConfig, given, f"[base] and [{table}]: ")


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pcslab.cli.written import results_line
    from pcslab.io.progress import progress as shown
    from pcslab.studies.sweep import sweep

    check_execution(args)
    cfg = load(args)
    out = Path(args.out)
    console = Console()
    with shown("sweep", unit="simulations") as update:
        start = {}

        def progress(done, total):
            import time

            now = time.perf_counter()
            start.setdefault("t", (now, done))
            t0, d0 = start["t"]
            rate = (done - d0) / (now - t0) if now > t0 and done > d0 else 0.0
            update(done, total, note=f"{rate:.2f} sim/s" if rate else "")

        res = sweep(
            cfg,
            out,
            workers=args.workers,
            scheduler=args.scheduler,
            retry_failed=args.retry_failed,
            progress=progress,
            plots=not args.no_plot,
        )
    console.print(
        res["summary"][
            [
                "case_id",
                "simulations",
                "failed",
                "k_ce_median_N_per_m",
                "k_ce_abs_mean_N_per_m",
                "percent_area_contraction_mean",
            ]
        ].to_string(index=False)
    )
    console.print(
        f"{res['simulations']} simulations ({res['ran']} run now, {res['resumed_from']} resumed, "
        f"{res['failed']} failed) in {res['total_s']:.1f} s"
    )
    console.print(results_line(out, res["files"]))
    usable = res["simulations"] - res["failed"] - res["invalid"]
    if res["invalid"]:
        console.print(
            f"{res['invalid']} simulations finished with a physically invalid result (column valid, invalid_reason)"
        )
    if usable == 0:
        reason = f"; the first error: {res['first_error']}" if res["first_error"] else ""
        console.print(f"[bold red]NO USABLE RESULT[/]: every simulation failed or is invalid{reason}")
        return EXIT_INVALID
    return 0
