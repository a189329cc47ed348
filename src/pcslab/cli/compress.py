"""``pcslab compress``: linear unconfined compression; curve, E*, comparison with the references."""

from __future__ import annotations

import argparse
from pathlib import Path

from pcslab.errors import EXIT_INVALID
from pcslab.io.config import add_config_arguments, config_from_args

HELP = "Unconfined compression between rigid plates: stress-strain curve, E*, comparison with experiment."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from pcslab.studies.compression import CompressionConfig

    parser.add_argument("config", nargs="?", help="TOML config (flags override its keys)")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG figures")
    add_config_arguments(parser, CompressionConfig, "compression")
    from pcslab.studies.compression import (
        LARGE_STRAIN_DIVISIONS,
        LARGE_STRAIN_IMPERFECTION_PER_PORE,
        LARGE_STRAIN_STEPS,
    )

    # the defaults a corotational run takes where none is given (CompressionConfig), told as well
    large_strain = {
        "divisions": f"elements per strut [default: 1; corotational: {LARGE_STRAIN_DIVISIONS}]",
        "imperfection_um": "random vertex perturbation of a corotational run, which also bows the struts, um "
        f"[default: 0; corotational Kelvin or cubic lattices: Ps / {1 / LARGE_STRAIN_IMPERFECTION_PER_PORE:.0f}, "
        f"{150 * LARGE_STRAIN_IMPERFECTION_PER_PORE:.2f} um at Ps = 150 um]",
        "steps": "linear: strain steps; corotational: sets the adaptive steps (each at most 4/steps of the "
        f"strain, cut where Newton fails), so the count taken differs [default: 10; corotational: {LARGE_STRAIN_STEPS}]",
    }
    for action in parser._actions:
        if action.dest in large_strain:
            action.help = large_strain[action.dest]


def require_compression_fits(cfg):
    """Refuse, before building, a compression that would not fit in memory (the whole lattice is
    built, then the specimen solved: the 1/8 corner has half the cells per axis; a disc is cut
    from the box of cells around it, which bounds it). Returns the specimen's
    :class:`~pcslab.sizing.SizeEstimate`: its ``solver`` (``direct``, or ``amg`` where only the
    iterative one fits or it is predicted faster) and ``solver_reason``."""
    from pcslab.geometry.lattice import LATTICE_GENERATORS
    from pcslab.sizing import require_config_fits

    if cfg.specimen in ("disc", "disc-full"):
        eighth = cfg.specimen == "disc-full" and cfg.cell not in LATTICE_GENERATORS  # a foam has no 1/8 model
        hint = "a smaller disc, fewer divisions, --solver amg" + (
            ", or --specimen disc (the 1/8 model)" if eighth else ""
        )
        return require_config_fits(
            cfg, solve=cfg.formulation, cells=disc_equivalent_cells(cfg), what=f"the {cfg.specimen} specimen", hint=hint
        )
    hint = "fewer cells per axis, fewer divisions" + (
        ", or --specimen eighth (1/8 of the unknowns)" if cfg.specimen == "full" else ""
    )
    require_config_fits(cfg, what="the lattice", hint=hint)
    solved = tuple(max(1, n // 2) for n in cfg.cells) if cfg.specimen == "eighth" else cfg.cells
    size = require_config_fits(cfg, solve=cfg.formulation, cells=solved, what=f"the {cfg.specimen} specimen", hint=hint)
    return size


def disc_equivalent_cells(cfg) -> tuple:
    """A box of about as many cells as the disc of ``cfg`` holds: its bounding box's lateral
    counts scaled by sqrt(pi / 4), the disc's share of its square (Harley's 1/8 disc at Ps 110 um:
    1.20 M nodes estimated, 1.20 M built)."""
    import math

    from pcslab.geometry.select import AXES

    counts = list(disc_box_cells(cfg))
    for b in range(3):
        if b != AXES[cfg.axis]:
            counts[b] = max(1, math.ceil(counts[b] * math.sqrt(math.pi / 4)))
    return tuple(counts)


def disc_box_cells(cfg) -> tuple:
    """Cells per axis of the box a disc specimen of ``cfg`` is cut from (refusing a disc too thin or
    too narrow, in one line)."""
    from pcslab.geometry.lattice import LATTICE_GENERATORS
    from pcslab.geometry.select import AXES
    from pcslab.scaffold import config_pitch
    from pcslab.studies.discs import disc_cell_counts

    return disc_cell_counts(
        config_pitch(cfg),
        AXES[cfg.axis],
        1000 * cfg.diameter_mm,
        1000 * cfg.thickness_mm,
        whole=cfg.specimen == "disc-full",
        foam=cfg.cell in LATTICE_GENERATORS,
    )


def disc_template(cfg):
    """The config whose lattice a disc of ``cfg`` is cut from: one period of a tiling (repeated over
    the disc's box), or a foam generated over the disc's box itself."""
    from pcslab.geometry.lattice import LATTICE_GENERATORS

    cells = disc_box_cells(cfg) if cfg.cell in LATTICE_GENERATORS else (1, 1, 1)
    return cfg.model_copy(update={"cells": cells})


def compression_validity(cfg, result, lattice) -> dict:
    """``valid`` (and ``invalid_reason``): a linear curve in which a strut element's ends move
    apart or round one another by more than ``ELEMENT_MOTION_LIMIT`` of its length is not an
    answer (the periodic cell is always valid). How far the farthest node moved, in strut
    lengths, is reported beside it."""
    import numpy as np

    from pcslab.studies.validity import ELEMENT_MOTION_LIMIT, element_motion_validity

    if cfg.formulation != "linear" or result.solution is None:
        return {"valid": True}
    sol, mesh = result.solution, result.model.mesh
    v = element_motion_validity(sol.displacements, mesh.elements, mesh.element_lengths_um)
    v["displacement_over_strut_length"] = float(np.abs(sol.displacements).max()) / lattice.strut_length_um
    if v["linear_valid"]:
        return {**v, "valid": True}
    return {
        **v,
        "valid": False,
        "invalid_reason": f"strut elements deform by {v['element_motion_over_length']:.3g} "
        f"of their length (more than {ELEMENT_MOTION_LIMIT:g}) in a linear analysis; use formulation "
        "'corotational' or a smaller strain",
    }


def run_compression(cfg, out: Path, plot: bool = True, solver_reason: str = "") -> dict:
    """Compress, then write curve, comparison, VTU, figure and summary into ``out``; returns the
    summary, the comparison table and the ``files`` written (``solver_reason``: why the solver)."""
    import pandas as pd

    from pcslab.geometry.density import density_summary, porosity_percent
    from pcslab.io.files import write_json
    from pcslab.io.tables import table_paths, write_table
    from pcslab.io.vtu import write_vtu
    from pcslab.scaffold import build_model
    from pcslab.studies.compression import compression
    from pcslab.studies.validation import modulus_comparison
    from pcslab.thickness import thickness_summary

    disc = cfg.specimen in ("disc", "disc-full")
    # a disc is cut from the period of a tiling (one cell is its template) or from a foam generated
    # over the disc's box
    model = build_model(disc_template(cfg) if disc else cfg)
    lat = model.mesh.lattice
    out.mkdir(parents=True, exist_ok=True)
    from pcslab.io.progress import progress as shown

    if cfg.formulation == "corotational":  # large strain: minutes; the strain reached, and the time left
        with shown("crush", total=cfg.strain) as update:
            result = compression(
                model, cfg.specimen, cfg.plate, cfg.strain, snapshot_dir=out, progress=update, **cfg.options()
            )
    else:  # one solve (a disc's: minutes); what it is doing, on a terminal
        with shown("compress", total=1, unit="solves", transient=True) as update:
            update(0, note=f"{cfg.specimen} specimen, {cfg.plate} plates: building and solving")
            result = compression(model, cfg.specimen, cfg.plate, cfg.strain, snapshot_dir=out, **cfg.options())
            update(1)
    thickness = thickness_summary(cfg, lat)
    dens = density_summary(lat, thickness["strut_thickness_um"])
    # the density of what was simulated: the infinite lattice for the periodic specimen and for a
    # disc (its material; the cut box's own envelope is not the disc's)
    rho = dens["relative_density_periodic"] if cfg.specimen == "periodic" or disc else dens["relative_density"]
    summary = {
        **result.summary(),
        "relative_density": rho,
        "relative_density_eq13": dens["relative_density_eq13"],
        "porosity_percent": porosity_percent(rho),
        "cells": (result.specimen_facts or {}).get("disc_cells_in_box")
        if disc
        else lat.facts.get("cells", list(lat.cells)),
        "cell": lat.cell,
        "pore_size_um": lat.pore_size_um,
        **thickness,
        "strut_modulus_mpa": cfg.strut_modulus_mpa,
        "section": cfg.section,
        "beam": cfg.beam,
        "config": cfg.model_dump(),
    }
    chosen = getattr(cfg, "large_strain_defaults", {})
    if chosen:  # what a corotational run took where no value was given (pcslab.studies.compression)
        summary["large_strain_defaults"] = chosen
    if lat.facts:  # what the lattice's generator reports (a foam's seeds, merged vertices, ...)
        summary["lattice"] = lat.facts
    summary.update(compression_validity(cfg, result, lat))
    if solver_reason:
        summary["solver_reason"] = solver_reason
    write_table(result.curve_table(), out / "curve.csv")
    comparison = pd.DataFrame(
        modulus_comparison(
            result.E_star_Pa, lat.pore_size_um, cfg.strut_modulus_mpa, dens["relative_density_eq13"], rho
        )
    )
    write_table(comparison, out / "comparison.csv")
    files = [*table_paths(out / "curve.csv"), *table_paths(out / "comparison.csv")]
    if result.solution is not None:
        sol = result.solution
        files.append(
            write_vtu(
                out / "deformed.vtu",
                result.model.mesh,
                displacements=sol.displacements,
                cell_data={"axial_force_uN": sol.axial_force, "max_fibre_stress_MPa": sol.max_fibre_stress},
            )
        )
    if result.snapshots:
        files += [Path(p) for p in result.snapshots] + [out / "compression.pvd"]
    if plot:
        files.append(plot_curve(out / "stress_strain.png", result, summary))
    files.append(write_json(out / "summary.json", summary))
    return {"summary": summary, "comparison": comparison, "files": files}


def plot_curve(path: Path, result, summary: dict) -> Path:
    """The stress-strain curve with its E* and plateau lines and buckling point, and Harley
    2007a's measured E*, plateau and buckling point when a pore size of Table 1.1 matches."""
    import numpy as np

    from pcslab.io.plots import Line, Point, plot_stress_strain
    from pcslab.reference import HARLEY_2007A
    from pcslab.studies.validation import harley_match

    s = summary
    plate = "" if s["specimen"] == "periodic" else f", {s['plate']} plate"
    if s.get("plate") == "friction":
        plate = f", Coulomb plates (mu {s['config']['friction_coefficient']:g})"
    curve = (result.strain, result.stress_Pa, f"pcslab, {s['specimen']} specimen{plate}, {s['config']['formulation']}")
    lines = [Line(result.E_star_Pa, 0.0, 0.0, np.inf, f"E* = {result.E_star_Pa:.4g} Pa (initial slope)", "C1")]
    points, zoom = [], None
    lm = result.landmarks or {}
    if np.isfinite(lm.get("plateau_modulus_Pa", np.nan)):
        start = lm["buckling_strain"] if np.isfinite(lm["buckling_strain"]) else 0.0
        lines.append(
            Line(
                lm["plateau_modulus_Pa"],
                lm["plateau_intercept_Pa"],
                start,
                np.inf,
                f"plateau {lm['plateau_modulus_Pa']:.4g} Pa (R2 {lm['plateau_r2']:.4f}, fitted over "
                f"{lm['plateau_range'][0]:.2g}-{lm['plateau_range'][1]:.2g})",
                "C2",
            )
        )
    if np.isfinite(lm.get("buckling_strain", np.nan)):
        eps, sigma = lm["buckling_strain"], lm["buckling_stress_Pa"]
        points.append(Point(eps, sigma, f"buckling point: strain {eps:.3g}, {sigma:.3g} Pa", color="C3", marker="D"))
        if eps < 0.05 * float(result.strain[-1]):  # lost at the scale of the crush: an inset shows it
            zoom = 4 * eps
    ps = harley_match(s["pore_size_um"])
    if ps is not None:
        h = HARLEY_2007A[ps]
        (E, E_sd), (P, P_sd) = h["E_star_Pa"], h["plateau_modulus_Pa"]
        (sigma, sigma_sd), (eps, eps_sd) = h["buckling_stress_Pa"], h["buckling_strain"]
        source = f"Harley 2007a experiment, Ps = {ps} um"
        lines += [
            Line(E, 0.0, 0.0, sigma / E, f"{source}: E* {E} +- {E_sd} Pa", "0.35", ":"),
            Line(
                P,
                sigma - P * eps,
                eps,
                np.inf,
                f"{source}: plateau {P} +- {P_sd} Pa, from its buckling point",
                "0.35",
                "-.",
            ),
        ]
        points.append(Point(eps, sigma, f"{source}: buckling point (mean +- sd)", eps_sd, sigma_sd, "0.35", "s"))
    title = (
        f"{s['cell']} Ps = {s['pore_size_um']:.4g} um, t = {s['strut_thickness_um']:.4g} um, "
        f"Es = {s['strut_modulus_mpa']} MPa"
    )
    return plot_stress_strain(path, [curve], lines, points, zoom_strain=zoom, title=title)


def large_strain_defaults_line(chosen: dict, seed: int) -> str:
    """What a corotational run chose where no value was given, and the flags that choose otherwise."""
    words = {
        "divisions": lambda v: f"{v} elements per strut (--divisions)",
        "imperfection_um": lambda v: f"a {v:g} um random vertex imperfection, seed {seed} (--imperfection-um, --seed)",
        "steps": lambda v: f"{v} initial steps (--steps)",
        "contact": lambda v: f"strut-strut contact {'on' if v else 'off'} (--contact/--no-contact)",
    }
    return "large-strain defaults: " + ", ".join(words[k](v) for k, v in chosen.items())


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from pcslab.cli.written import print_strut_contact_warning, results_line
    from pcslab.studies.compression import CompressionConfig

    cfg = config_from_args(CompressionConfig, args, section="compression")
    size = require_compression_fits(cfg)
    if size.solver == "amg" and cfg.solver == "auto":
        cfg = cfg.model_copy(update={"solver": "amg"})  # a factorisation would not fit, or be slower
    out = Path(args.out)
    res = run_compression(cfg, out, plot=not args.no_plot, solver_reason=size.solver_reason)
    s = res["summary"]
    plate = "" if s["specimen"] == "periodic" else f", {s['plate']} plate"
    table = Table(title=f"E* of {s['cell']} Ps = {s['pore_size_um']:.4g} um, {s['specimen']} specimen{plate}")
    for col in ("source", "relative density", "E* (Pa)", "pcslab / source"):
        table.add_column(col, justify="left" if col == "source" else "right")
    for row in res["comparison"].itertuples():
        table.add_row(row.source, f"{row.relative_density:.5f}", f"{row.E_star_Pa:.4g}", f"{row.ratio:.3f}")
    console = Console()
    console.print(table)
    if s.get("large_strain_defaults"):
        console.print(large_strain_defaults_line(s["large_strain_defaults"], cfg.seed))
    if "plateau_modulus_Pa" in s:  # large strain
        console.print(
            f"E* = {s['E_star_Pa']:.5g} Pa; plateau {s['plateau_modulus_Pa']:.4g} Pa (R2 {s['plateau_r2']:.4f}); "
            f"buckling at strain {s['buckling_strain']:.3g}, {s['buckling_stress_Pa']:.4g} Pa; strain reached "
            f"{s['max_strain_reached']:.3g}" + (f" ({s['message']})" if s["success"] else "") + "; stabilisation work "
            f"{100 * (s['stabilisation_energy_ratio'] or 0):.2g} % of the plate's"
            + (
                f" ({s['raised_stabilisation_steps']} steps with it raised 10x to go on); "
                if s.get("raised_stabilisation_steps")
                else "; "
            )
            + f"{s['plate_contact_nodes']} nodes in contact with the plates at the end, the deepest "
            f"{s['max_plate_penetration_um']:.2g} um beyond its plane"
        )
        if s.get("strut_contact"):
            console.print(
                f"strut contact: first at strain {s['first_strut_contact_strain']:.3g} "
                f"({s['first_interior_strut_contact_strain']:.3g} in the interior), up to "
                f"{s['max_strut_contact_pairs']} pairs touching, closest axes {s['closest_strut_axes_over_diameter']:.3f} "
                f"of the diameter; densification onset (tangent back at E*) "
                f"{s['densification_strain']:.3g}, Gibson & Ashby 1 - 1.4 rho = {s['gibson_ashby_densification_strain']:.3g}"
                + (
                    f"; friction mu {s['strut_friction']:g}: {s['slipping_points']} points slipping, "
                    f"{s['sticking_points']} sticking at the end"
                    if s.get("strut_friction")
                    else ""
                )
            )
            print_strut_contact_warning(console, s)
        if not s["success"]:
            console.print(
                f"[bold yellow]stopped at strain {s['max_strain_reached']:.3g} of {cfg.strain:g}[/]: {s['message']}"
            )
    else:
        console.print(f"E* = {s['E_star_Pa']:.5g} Pa, Poisson's ratio {s['poisson_ratio']:.3f}")
    if "diameter_mm" in s:
        console.print(
            f"disc {s['diameter_mm']:.4g} mm across, {s['thickness_mm']:.4g} mm thick (asked "
            f"{s['thickness_requested_mm']:.4g}: whole cells), {s['struts']:,} struts; the cut removed "
            f"{s['struts_removed_dangling']} dangling struts and {s['struts_removed_islands']} in islands"
        )
    if "friction_iterations" in s:
        console.print(
            f"Coulomb friction (mu {cfg.friction_coefficient:g}): {100 * s['friction_stick_fraction']:.3g} % "
            f"of the plate nodes stick; {s['friction_iterations']} iterations, stick/slip error "
            f"{s['friction_complementarity']:.1e} of the plate displacement"
        )
    console.print(results_line(out, res["files"]))
    if not s["valid"]:
        console.print(f"[bold red]INVALID RESULT[/]: {s['invalid_reason']}")
        return EXIT_INVALID
    return 0
