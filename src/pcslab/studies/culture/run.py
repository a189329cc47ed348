"""A simulated culture: cells that attach, pull, hold, release, migrate and divide, in a scaffold
whose matrix remodels, over days.

Each time step of ``cycle_h / steps_per_cycle`` hours solves the scaffold once under the cells
pulling in it, with its remodelled rest geometry (:mod:`~pcslab.studies.culture.mechanics`: one
factorisation kept for a linear culture, a Newton solve per step in large displacements). After
each solve the rest geometry remodels (:mod:`~pcslab.studies.culture.remodelling`) and the cells
divide; at the start of each step the cells whose hold begins migrate and attach on the deformed
struts (:mod:`~pcslab.studies.culture.population`).

The state after every cycle is a checkpoint (:mod:`~pcslab.studies.culture.checkpoint`): a run
killed at any point and started again with the same config resumes from the last one and ends
with the same numbers, bit for bit, as one that ran through.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np

from pcslab.errors import ModelError
from pcslab.fem.dofs import nodal_translations
from pcslab.geometry.select import bounding_box
from pcslab.studies.cells.results import buckled_struts, contraction, disc_contraction
from pcslab.studies.culture.config import CultureConfig
from pcslab.studies.culture.population import Population

log = logging.getLogger(__name__)

#: a node search is renewed within a cycle once a node has moved this fraction of
#: ``max_separation_um`` since it was built: its nearest nodes are then no longer the nearest
SEARCH_DRIFT = 0.05


@dataclass
class CultureState:
    """Everything a culture needs to go on from the end of step ``step - 1``."""

    step: int
    population: Population
    mechanics: dict  # the scaffold's arrays (rest geometry, displacements): its mechanics' arrays()
    u: np.ndarray
    rng: np.random.Generator
    rows: list = field(default_factory=list)
    snapshots: list = field(default_factory=list)  # (file name, time_h)
    timings: dict = field(default_factory=lambda: {"solve_s": 0.0, "cells_s": 0.0, "steps_s": 0.0})


def diameter_contraction(percent_area: float) -> float:
    """The cross-section's equivalent-diameter contraction (%) from its area contraction:
    ``1 - sqrt(A1 / A0)`` (a disc's diameter, a square's side)."""
    return 100.0 * (1.0 - math.sqrt(max(0.0, 1.0 - percent_area / 100.0)))


class Culture:
    """One scaffold, its supports and mechanics, and the culture's clock and cells."""

    def __init__(self, cfg: CultureConfig, backend: str = "auto"):
        from pcslab.studies.cells import CellStudy
        from pcslab.studies.culture.mechanics import CorotationalMechanics, LinearMechanics

        self.cfg = cfg
        linear = cfg.formulation == "linear"  # one factorisation, built by the cell study
        self.study = CellStudy(cfg, backend=backend, direct=_many_solves_factorisation(), build_solver=linear)
        self.model, self.mesh = self.study.model, self.study.mesh
        if linear:
            self.mechanics = LinearMechanics(self.study, cfg)
        else:
            self.mechanics = CorotationalMechanics(self.study, cfg)
        self.strut_length_um = self.study.scaffold_summary["strut_length_um"]
        self.snapshot_every = max(1, round(cfg.snapshot_every_h / cfg.time_step_h))
        self._search, self._search_cycle = None, None
        self._last_arrays = None

    def initial_state(self) -> CultureState:
        """The seeded culture at t = 0: the cells of ``pcslab cells`` with the same seed, the
        scaffold at its reference geometry."""
        cfg = self.cfg
        pairs = self.study.place(cfg.seed) if cfg.seeding == "cell-spaces" else self.uniform_seeding()
        rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, 18]))  # the culture's own stream
        pop = Population.seeded(pairs, self.mesh.nodes, cfg.cycle_h, rng)
        fresh = self.mechanics.reference_arrays()
        return CultureState(step=0, population=pop, mechanics=fresh, u=np.zeros(self.model.n_dofs), rng=rng)

    def uniform_seeding(self):
        """``cell_count`` cells through the whole scaffold: A uniform among all its nodes, B among
        the nodes within the separation of A (Appendix A.4.1 with the scaffold as the cell space)."""
        from pcslab.studies.cells.placement import CellSpace, PartnerSearch, random_pairs

        nodes = self.mesh.nodes
        lo, hi = nodes.min(axis=0), nodes.max(axis=0)
        everywhere = CellSpace(tuple(0.5 * (lo + hi)), float(np.linalg.norm(hi - lo)))
        search = PartnerSearch(nodes, [everywhere], self.cfg.max_separation_um)
        force_uN = self.cfg.cell_force_nn * 1e-3
        return random_pairs(search, self.cfg.cell_count, force_uN, rng=np.random.default_rng(self.cfg.seed))

    def node_search(self, step: int, x: np.ndarray):
        """A KD-tree of the deformed nodes, renewed at the first attachment of every cycle, and
        within one wherever a node has moved more than ``SEARCH_DRIFT`` of the separation since
        (a cycle's first step is always computed afresh, so a resumed run renews it where an
        uninterrupted one does)."""
        from scipy.spatial import cKDTree

        cycle = step // self.cfg.steps_per_cycle
        stale = self._search is None or self._search_cycle != cycle
        if not stale:
            drift = np.max(np.einsum("ij,ij->i", x - self._search.data, x - self._search.data))
            stale = drift > (SEARCH_DRIFT * self.cfg.max_separation_um) ** 2
        if stale:
            self._search = cKDTree(x, balanced_tree=False, compact_nodes=False)  # 2.5x faster to build
            self._search_cycle = cycle
        return self._search

    def step(self, state: CultureState) -> dict:
        """Advance ``state`` by one time step; returns the step's row of the time series."""
        cfg, pop, rng = self.cfg, state.population, state.rng
        dt, n = cfg.time_step_h, state.step
        t_h = n * dt
        if state.mechanics is not self._last_arrays:  # another state than the one it left off at
            self.mechanics.load(state.mechanics)
        t0 = time.perf_counter()
        active = pop.active(t_h + 0.5 * dt, cfg.cycle_h, cfg.hold_h)
        starting = active & ~pop.last_active
        if n == 0:
            starting &= ~pop.attached  # the seeded cells pull where they were placed
        if starting.any():
            x = self.mesh.nodes + nodal_translations(state.u)
            pop.migrate(starting, cfg.migration_speed_um_per_h * (cfg.cycle_h - cfg.hold_h), bounding_box(x), rng)
            pop.attach(starting, x, cfg.max_separation_um, rng, tree=self.node_search(n, x))
        if starting.any() and not pop.attached.any():  # some tried to, and no cell holds on
            raise ModelError(
                f"none of the {int(starting.sum())} cells could attach: no node lies within max_separation_um "
                f"{cfg.max_separation_um} um of another near them (the scaffold collapsed, or the "
                "separation is below the node spacing)"
            )
        pulling = np.flatnonzero(active & pop.attached)
        t1 = time.perf_counter()
        u = self.mechanics.solve(pop.a[pulling], pop.b[pulling], pop.pull[pulling], cfg.cell_force_nn * 1e-3)
        t2 = time.perf_counter()
        row = self.measure(t_h, pop, pulling, u, self.mechanics.fibre_strain())
        row.update(self.mechanics.measure())
        row["remodelling_elements"] = self.mechanics.remodel(dt)
        pop.last_active = active
        row["births"] = pop.divide(dt, cfg.doubling_time_h, cfg.capacity(), cfg.cycle_h, rng)
        state.mechanics = self._last_arrays = {k: np.array(v, copy=True) for k, v in self.mechanics.arrays().items()}
        state.u, state.step = u, n + 1
        state.timings["solve_s"] += t2 - t1
        state.timings["cells_s"] += t1 - t0
        state.timings["steps_s"] += time.perf_counter() - t0
        return row

    def measure(self, t_h: float, pop: Population, pulling: np.ndarray, u: np.ndarray, strain: np.ndarray) -> dict:
        """The row of the time series at ``t_h``: cells, contraction, k_ce of the ``pulling`` cells
        (their indices)."""
        if self.cfg.disc_diameter_mm is not None:  # the rim's radial displacement
            c = disc_contraction(self.mesh.nodes, u)
        else:
            c = contraction(self.mesh, u, self.study.plane, self.study.faces)
            c["percent_diameter_contraction"] = diameter_contraction(c["percent_area_contraction"])
        x = self.mesh.nodes + nodal_translations(u)
        idx = pulling
        L1 = np.linalg.norm(x[pop.b[idx]] - x[pop.a[idx]], axis=1)
        with np.errstate(divide="ignore"):
            k = self.cfg.cell_force_nn * 1e-3 / (pop.L0_um[idx] - L1)  # uN / um = N/m (Eq. 2.11)
        k = k[np.isfinite(k)]
        q25, q50, q75 = np.percentile(k, [25, 50, 75]) if len(k) else (np.nan,) * 3
        max_disp = float(np.abs(nodal_translations(u)).max())
        return {
            "time_h": t_h,
            "time_d": t_h / 24.0,
            "cells": pop.n,
            "active_cells": len(idx),
            "unattached_cells": int((~pop.attached).sum()),
            "percent_diameter_contraction": c["percent_diameter_contraction"],
            "percent_area_contraction": c["percent_area_contraction"],
            "percent_volume_contraction": c["percent_volume_contraction"],
            "k_ce_median_N_per_m": float(q50),
            "k_ce_q25_N_per_m": float(q25),
            "k_ce_q75_N_per_m": float(q75),
            "max_displacement_um": max_disp,
            "max_elastic_fibre_strain": float(strain.max()),
            "buckled_struts": len(buckled_struts(self.mesh, u)),
            "linear_valid": bool(self.mechanics.name != "linear" or max_disp / self.strut_length_um <= _linear_limit()),
        }


def _many_solves_factorisation() -> str:
    """CHOLMOD where it is installed: one factorisation and a solve per time step, and CHOLMOD's
    solves take half of PARDISO's (3.3 against 7.0 ms on 28,200 dofs, PARDISO without iterative
    refinement; its factorisation 0.8 against 0.4 s; docs/benchmarks.md, "Culture")."""
    import importlib.util

    return "cholmod" if importlib.util.find_spec("cholespy") is not None else "auto"


def _linear_limit() -> float:
    from pcslab.studies.validity import LINEAR_VALIDITY_LIMIT

    return LINEAR_VALIDITY_LIMIT


@dataclass
class CultureResult:
    """The time series (one row per time step), the final state and the summary."""

    series: object
    state: CultureState
    summary: dict


def run_culture(culture: Culture, out=None, update=None, stop_after_step: int | None = None) -> CultureResult:
    """Run ``culture`` to its end, or resume it from the checkpoint in ``out``.

    With ``out`` the time series, the VTU snapshots and the checkpoint are written after every
    cycle (:func:`~pcslab.studies.culture.output.write_progress`). ``update(done, total, note)``
    is told after every step. ``stop_after_step`` ends the run early (for tests of resuming).
    """
    import pandas as pd

    from pcslab.studies.culture import checkpoint
    from pcslab.studies.culture.output import write_progress, write_snapshot

    cfg = culture.cfg
    state = checkpoint.load(out, cfg) if out is not None else None
    resumed_at = state.step if state is not None else None
    state = state or culture.initial_state()
    total = cfg.n_steps
    t_start = time.perf_counter()
    stopped = None
    if update is not None and resumed_at:  # what the checkpoint holds, told before the first step
        update(resumed_at, total, f"resumed at day {resumed_at * cfg.time_step_h / 24:.1f}")
    for n in range(state.step, total):
        try:
            row = culture.step(state)
        except ModelError as e:  # kept: every step before it; the checkpoint of the last whole cycle
            stopped = f"stopped at day {n * cfg.time_step_h / 24:.4g} (time step {n}): {e}"
            log.warning("%s", stopped)
            if out is not None and state.rows:
                write_progress(out, culture, state)
            break
        state.rows.append(row)
        last = n + 1 == total
        if out is not None and (n % culture.snapshot_every == 0 or last):
            state.snapshots.append(write_snapshot(out, culture, state, n))
        if out is not None and ((n + 1) % cfg.steps_per_cycle == 0 or last):
            write_progress(out, culture, state)
            checkpoint.save(out, state, cfg)
        if update is not None:
            row = state.rows[-1]
            update(
                n + 1,
                total,
                f"day {row['time_d']:.1f}: {row['cells']} cells, {row['percent_diameter_contraction']:.3g} % diameter",
            )
        if stop_after_step is not None and n + 1 >= stop_after_step:
            break
    series = pd.DataFrame(state.rows)
    summary = culture_summary(culture, state, series, resumed_at, time.perf_counter() - t_start)
    if stopped:
        summary["stopped"] = stopped
    return CultureResult(series=series, state=state, summary=summary)


def culture_summary(culture: Culture, state: CultureState, series, resumed_at, elapsed_s: float) -> dict:
    cfg = culture.cfg
    last = series.iloc[-1] if len(series) else None
    done = state.step >= cfg.n_steps
    summary = {
        "finished": done,
        "steps_done": state.step,
        "steps": cfg.n_steps,
        "time_step_h": cfg.time_step_h,
        "days_done": state.step * cfg.time_step_h / 24.0,
        "resumed_at_step": resumed_at,
        "cells_seeded": cfg.cell_count,
        "cell_capacity": cfg.capacity(),
        "formulation": cfg.formulation,
        **culture.mechanics.runs(),
        "supports": cfg.supports,
        "remodelling": cfg.remodelling,
        **culture.study.scaffold_summary,
        "timings": {
            **state.timings,
            "build_s": culture.study.timings["build_s"],
            "factor_s": culture.study.timings["factor_s"],
            "this_run_s": elapsed_s,
        },
    }
    if last is not None:
        for key in (
            "cells",
            "percent_diameter_contraction",
            "percent_area_contraction",
            "percent_volume_contraction",
            "k_ce_median_N_per_m",
            "max_displacement_um",
        ):
            summary[f"final_{key}"] = last[key].item() if hasattr(last[key], "item") else last[key]
        summary["max_percent_diameter_contraction"] = float(series["percent_diameter_contraction"].max())
        if "viscous_stabilisation" in series:  # the time steps whose stabilisation was raised to go on
            raised = series["viscous_stabilisation"] > culture.mechanics.stabilisation
            summary["time_steps_with_raised_stabilisation"] = int(raised.sum())
            summary["time_steps_ending_unbalanced"] = int(series["unbalanced_end"].fillna(False).astype(bool).sum())
        if "end_out_of_balance" in series:  # the most a time step's end held (History.end_out_of_balance)
            summary["largest_end_out_of_balance"] = float(series["end_out_of_balance"].fillna(0.0).max())
        summary["linear_valid"] = bool(series["linear_valid"].all())
        if not summary["linear_valid"]:
            first = series.loc[~series["linear_valid"], "time_d"].iloc[0]
            summary["linear_invalid_from_day"] = float(first)
    return summary
