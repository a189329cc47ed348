"""Does E* depend on specimen size? (thesis chapter 4.) E* against cells per side, per plate.

Each size is solved as its 1/8 corner when the cell count is even (identical to the full specimen,
and 8x smaller) and as the full specimen when odd; the periodic value is the infinite limit.
"""

from __future__ import annotations

import time

import numpy as np
from pydantic import model_validator

from pcslab.errors import InputError, whole_numbers
from pcslab.scaffold import ScaffoldConfig, SolverKey, build_model
from pcslab.studies.compression import compression
from pcslab.studies.periodic import periodic_properties


class SizeEffectConfig(SolverKey, ScaffoldConfig):
    """Scaffold keys and the linear solver (``auto`` chooses per specimen size)."""

    @model_validator(mode="after")
    def _a_unit_cell_to_converge_to(self):
        # the infinite limit is the periodic unit cell (one cell per axis): a random foam has none,
        # and an imported graph is one specimen
        irregular = self.cell == "laguerre" or (self.cell == "voronoi" and (self.regularity or 1.0) < 1.0)
        if irregular or self.cell == "imported":
            what = "an imported strut graph" if self.cell == "imported" else f"an irregular foam (cell {self.cell!r})"
            raise ValueError(
                f"the size effect converges to a lattice's periodic unit cell, which {what} does not have; "
                "compare its specimens with pcslab compress (--specimen periodic for the infinite limit, "
                "--cells N for each size)"
            )
        if self.changed("cells"):
            raise ValueError(f"cells {list(self.cells)}: the size effect takes the sizes from --sizes, not cells")
        return self

    @model_validator(mode="after")
    def _one_material(self):
        if self.relative_density_definition == "exact":
            raise ValueError(
                "the size effect compares specimens of one material: relative_density_definition 'exact' "
                "(each box's own density) would give every size its own strut thickness; use 'periodic'"
            )
        return self


def specimen_solver(cfg: ScaffoldConfig, n: int) -> tuple[str, str]:
    """The solver of the ``n``-cell specimen (solved as its 1/8 corner when ``n`` is even) and why."""
    from pcslab.sizing import require_config_fits

    solved = n // 2 if n % 2 == 0 else n
    size = require_config_fits(cfg, solve="linear", cells=solved, what=f"the {n}-cell specimen")
    chosen = getattr(cfg, "solver", "auto")
    return ("amg" if size.solver == "amg" and chosen == "auto" else chosen), size.solver_reason


def size_effect(
    cfg: ScaffoldConfig, sizes=range(2, 13), plates=("rough", "frictionless"), axis: str = "y", progress=None
):
    """A table (pandas DataFrame) of E* per cells per side and plate, with its ratio to periodic,
    and the solver used (``cfg.solver``, a :class:`SizeEffectConfig` key; default auto)."""
    import pandas as pd

    from pcslab.geometry.select import axis_index

    axis_index(axis)  # an unknown axis refused, named
    if isinstance(plates, str):
        plates = (plates,)
    if isinstance(sizes, str) or not np.iterable(sizes):
        raise InputError(f"sizes must be a list of whole numbers of cells per side, got {sizes!r}")
    sizes = whole_numbers("sizes (cells per side)", list(sizes)).tolist()
    small = [n for n in sizes if n < 2]
    if small:
        raise InputError(
            f"size {small[0]} is too small: a specimen of one cell per side leaves a rigid-body mode "
            "free under frictionless plates; give sizes of 2 cells per side or more"
        )
    periodic = periodic_properties(build_model(cfg.model_copy(update={"cells": (1, 1, 1)})), axis).E_star_Pa
    rows = []
    for n in sizes:
        model = build_model(cfg.model_copy(update={"cells": (n, n, n)}))
        specimen = "eighth" if n % 2 == 0 else "full"
        solver, reason = specimen_solver(cfg, n)
        for plate in plates:
            t0 = time.perf_counter()
            r = compression(model, specimen, plate, strain=0.01, steps=1, axis=axis, solver=solver)
            rows.append(
                {
                    "cells": n,
                    "plate": plate,
                    "specimen_solved": specimen,
                    "E_star_Pa": r.E_star_Pa,
                    "strut_thickness_um": model.section.diameter_um,
                    "E_over_periodic": r.E_star_Pa / periodic,
                    "poisson_ratio": r.poisson_ratio,
                    "solver_used": (r.solver_report or {}).get("solver_used", solver),
                    "solver_reason": reason,
                    "solve_s": time.perf_counter() - t0,
                }
            )
            if progress:
                progress()
    frame = pd.DataFrame(rows)
    return frame, periodic


def plot_size_effect(path, frame, periodic: float, title: str | None = None):
    from pcslab.io.labels import label
    from pcslab.io.plots import _pyplot

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=110)
    for plate, group in frame.groupby("plate"):
        ax.plot(group["cells"], group["E_star_Pa"], "o-", label=f"{plate} plates")
    ax.axhline(periodic, color="k", ls="--", lw=1, label=f"periodic (infinite) {periodic:.4g} Pa")
    ax.set_xlabel(label("cells"))
    ax.set_ylabel(label("E_star_Pa"))
    ax.set_xticks(np.unique(frame["cells"]))
    ax.grid(alpha=0.3)
    ax.legend(frameon=False)
    if title:
        ax.set_title(title)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path
