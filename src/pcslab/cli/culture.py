"""``pcslab culture``: a simulated culture over days; the scaffold's contraction against time."""

from __future__ import annotations

import argparse
from pathlib import Path

from pcslab.errors import EXIT_INVALID
from pcslab.io.config import add_config_arguments, config_from_args

HELP = (
    "Culture over days: cells attach, pull, release, migrate and divide in a remodelling scaffold; "
    "contraction and k_ce against days (resumes after a crash)."
)

SUMMARY_ROWS = (
    ("days simulated", lambda s: f"{s['days_done']:.4g} of {s['steps'] * s['time_step_h'] / 24:.4g}"),
    ("cells seeded / at the end", lambda s: f"{s['cells_seeded']} / {s['final_cells']}"),
    ("diameter contraction at the end", lambda s: f"{s['final_percent_diameter_contraction']:.4g} %"),
    ("area contraction at the end", lambda s: f"{s['final_percent_area_contraction']:.4g} %"),
    ("volume contraction at the end", lambda s: f"{s['final_percent_volume_contraction']:.4g} %"),
    ("k_ce median of the pulling cells (N/m)", lambda s: f"{s['final_k_ce_median_N_per_m']:.4g}"),
    ("max displacement (um)", lambda s: f"{s['final_max_displacement_um']:.4g}"),
    ("remodelling", lambda s: s["remodelling"]),
    ("solve time (s)", lambda s: f"{s['timings']['solve_s']:.3g}"),
)
#: with contact, beside them
CONTACT_ROWS = (
    ("strut pairs touching at the end", lambda s: f"{s['strut_contact_pairs']}"),
    ("closest strut axes / diameter", lambda s: f"{s['closest_strut_axes_over_diameter']:.3f}"),
)
#: in large displacements, where a time step needed more viscous stabilisation to go on
RAISED_STABILISATION_ROWS = (
    ("time steps with raised stabilisation", lambda s: f"{s['time_steps_with_raised_stabilisation']}"),
    ("of those, ending out of static balance", lambda s: f"{s['time_steps_ending_unbalanced']}"),
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from pcslab.studies.culture import CultureConfig

    parser.add_argument("config", nargs="?", help="TOML config (flags override its keys)")
    parser.add_argument("--out", required=True, help="output directory (a run there resumes from its checkpoint)")
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG picture")
    add_config_arguments(parser, CultureConfig, "culture")


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from pcslab.cli.written import print_strut_contact_warning, results_line
    from pcslab.io.progress import progress
    from pcslab.studies.culture import Culture, CultureConfig, run_culture
    from pcslab.studies.culture.output import write_culture_outputs

    cfg = config_from_args(CultureConfig, args, section="culture")
    out = Path(args.out)
    console = Console()
    with progress("setting up", total=1, unit="stages", transient=True) as update:
        update(0, note="building the scaffold and factorising")
        culture = Culture(cfg)
        update(1)
    with progress("culture", total=cfg.n_steps, unit="time steps") as update:
        result = run_culture(culture, out=out, update=update)
    summary = write_culture_outputs(out, result, cfg.model_dump(), plot=not args.no_plot)
    if summary["resumed_at_step"] is not None:
        console.print(f"resumed from the checkpoint at step {summary['resumed_at_step']} of {summary['steps']}")
    table = Table(title="Culture")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    if "final_cells" in summary:  # a run that stopped at its first step has no rows
        rows = SUMMARY_ROWS + (CONTACT_ROWS if summary.get("strut_contact") else ())
        rows += RAISED_STABILISATION_ROWS if summary.get("time_steps_with_raised_stabilisation") else ()
        for label, fmt in rows:
            table.add_row(label, fmt(summary))
        console.print(table)
    console.print(results_line(out, summary["files"]))
    print_strut_contact_warning(console, summary)
    if summary.get("stopped"):
        console.print(
            f"[bold red]STOPPED[/]: {summary['stopped']}. The results up to there are kept in {out}; "
            "a changed config runs in another --out"
        )
        return EXIT_INVALID
    if not summary["linear_valid"]:
        console.print(
            f"[bold red]OUTSIDE THE LINEAR RANGE[/] from day {summary['linear_invalid_from_day']:.3g}: nodes move by "
            "more than a linear analysis can follow; fewer or weaker cells, stiffer struts, or a shorter culture"
        )
        return EXIT_INVALID
    return 0
