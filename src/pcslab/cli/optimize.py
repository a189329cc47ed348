"""``pcslab optimize``: scaffold design optimisation (thesis section 2.8), resumable, parallel."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from pcslab.cli.execution import check_execution
from pcslab.errors import EXIT_INVALID, InputError

#: the optuna dashboard's port unless ``--dashboard-port`` says another (another free one if taken)
DASHBOARD_PORT = 8080

HELP = "Design optimisation with optuna: minimise %AC under porosity and k_ce constraints; resumes."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", help="TOML with [base] and [optimize] tables")
    parser.add_argument("--out", required=True, help="output directory (holds study.db; the same one resumes)")
    parser.add_argument("--trials", type=int, help="designs to evaluate [optimize.trials]")
    parser.add_argument("--storage", help="optuna storage URL (PostgreSQL, MySQL) instead of DIR/study.db")
    parser.add_argument("--workers", type=int, default=1, help="designs evaluated at once (local processes) [1]")
    parser.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://HOST:8786")
    parser.add_argument(
        "--dashboard",
        action="store_true",
        help="serve optuna-dashboard for the study on 127.0.0.1 while it runs, and print its address",
    )
    parser.add_argument(
        "--dashboard-port", type=int, help=f"the dashboard's port (another free one if taken) [{DASHBOARD_PORT}]"
    )


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pcslab.cli.sweep import refuse_study_exclusive_keys
    from pcslab.cli.written import results_line
    from pcslab.io.config import build_config, read_toml
    from pcslab.io.progress import progress as shown
    from pcslab.studies.optimize import OptimizeConfig, optimize

    values = read_toml(args.config)
    if args.trials is not None and isinstance(values.setdefault("optimize", {}), dict):  # else refused below
        values["optimize"]["trials"] = args.trials
    port = DASHBOARD_PORT if args.dashboard_port is None else args.dashboard_port
    if not 1 <= port <= 65535:
        raise InputError(f"--dashboard-port must be a port, 1 to 65535, got {port}")
    if args.dashboard_port is not None and not args.dashboard:
        raise InputError("--dashboard-port sets the dashboard's port: give --dashboard with it")
    check_execution(args, workers_mean_batch=True)
    refuse_study_exclusive_keys(values, "optimize", ("variables", "derived"))
    cfg = build_config(OptimizeConfig, values)
    out = Path(args.out)
    console = Console()
    with contextlib.ExitStack() as stack:
        if args.dashboard:
            from pcslab.studies.optimize.dashboard import dashboard
            from pcslab.studies.optimize.engine import open_study, storage_url

            out.mkdir(parents=True, exist_ok=True)
            open_study(cfg, out, args.storage)  # the storage made (or checked) before the dashboard reads it
            address = stack.enter_context(dashboard(storage_url(out, args.storage), port))
            console.print(f"dashboard: {address} (served while the optimisation runs)")
        with shown("optimize", total=cfg.optimize.trials, unit="trials") as update:
            best = optimize(
                cfg, out, storage=args.storage, workers=args.workers, scheduler=args.scheduler, progress=update
            )
    if best.get("params"):
        params = ", ".join(f"{k} = {v:.4g}" for k, v in best["params"].items())
        if best.get("derived"):
            params += " (derived: " + ", ".join(f"{k} = {v:.4g}" for k, v in best["derived"].items()) + ")"
        console.print(
            f"best feasible design (trial {best['trial']}): {params}; "
            f"%AC = {best.get('percent_area_contraction', float('nan')):.4g}, "
            f"porosity (Eq. 1.3) = {best.get('porosity_percent_eq13', float('nan')):.3f} %, "
            f"k_ce median = {best.get('k_ce_median_N_per_m', float('nan')):.4g} N/m"
        )
    else:
        console.print("no feasible design found")
    console.print(
        f"{best['trials']} trials ({best['feasible_trials']} feasible, {best['failed']} failed) in "
        f"{best['elapsed_s']:.1f} s"
    )
    database = [] if args.storage else [out / "study.db"]  # an explicit storage lives elsewhere
    console.print(results_line(out, database + best["files"]))
    if best["failed"] == best["trials"]:
        reason = f"; the first error: {best['first_error']}" if best.get("first_error") else ""
        console.print(f"[bold red]NO USABLE RESULT[/]: every trial failed{reason}")
        return EXIT_INVALID
    return 0
