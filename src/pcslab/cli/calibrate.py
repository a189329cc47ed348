"""``pcslab calibrate``: fit Es, node thickening or foam regularity to a measured set (default Harley 2007a, thesis Table 1.1)."""

from __future__ import annotations

import argparse
from pathlib import Path

from pcslab.io.config import add_config_arguments, config_from_args

HELP = (
    "Calibration: fit Es, node thickening or the foam regularity so that the model's E* and buckling point match a measured set "
    "(default Harley 2007a, thesis Table 1.1), with uncertainties and what the data determine."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from pcslab.studies.calibrate import CalibrationConfig

    parser.add_argument(
        "config", nargs="?", help="TOML config (keys at the top level or in [calibrate]; flags override its keys)"
    )
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG figure")
    add_config_arguments(parser, CalibrationConfig, "calibration")


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pcslab.cli.written import results_line
    from pcslab.io.files import write_json
    from pcslab.io.tables import table_paths, write_table
    from pcslab.studies.calibrate import CalibrationConfig, calibrate
    from pcslab.studies.calibrate.report import (
        calibration_frame,
        plot_calibration,
        plot_profile,
        profile_table,
        summary,
    )
    from pcslab.studies.calibrate.study import measured_set

    cfg = config_from_args(CalibrationConfig, args, section="calibrate")
    measured = measured_set(cfg)  # a bad CSV is refused before any solve
    out = Path(args.out)
    console, chatter = Console(), Console(stderr=True, highlight=False)
    chatter.print(f"calibrating {', '.join(cfg.parameters)} to {', '.join(cfg.fit)} of {measured.source}")
    cal = calibrate(cfg, measured, progress=lambda message: chatter.print(message, style="dim"))
    frame = calibration_frame(cal)
    write_table(frame, out / "calibration.csv")
    files = table_paths(out / "calibration.csv")
    if cal.profile is not None:
        import pandas as pd

        write_table(pd.DataFrame(profile_table(cal)), out / "regularity_profile.csv")
        files += table_paths(out / "regularity_profile.csv")
    if not args.no_plot:
        files.append(plot_calibration(out / "calibration.png", cal))
        if cal.profile is not None and len(cal.profile.points) > 1:
            files.append(plot_profile(out / "regularity_profile.png", cal))
    files.append(write_json(out / "summary.json", summary(cal)))

    r = cal.result
    for name in r.names:
        console.print(f"{name}: {r.statements[name]}")
    for name, value in r.held.items():
        console.print(f"{name}: held at {value:g}")
    shown = frame[
        ["pore_size_um", "observable", "measured", "measured_sd", "model", "residual_sd", "fitted", "model_source"]
    ]
    console.print(shown.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    reduced = f" (chi2 / dof = {r.chi2 / r.dof:.3g})" if r.dof > 0 else ""
    console.print(
        f"chi2 = {r.chi2:.4g} over {r.dof + len(r.names)} residuals, "
        f"{r.dof} degrees of freedom{reduced}; condition number {r.condition_number:.3g}"
    )
    console.print(cal.prefactor["statement"])
    if not r.success:
        console.print(f"[bold yellow]the least-squares search stopped without converging[/]: {r.message}")
    console.print(f"{cal.solves} model solves ({cal.solve_s:.0f} s) in {cal.elapsed_s:.0f} s")
    console.print(results_line(out, files))
    return 0
