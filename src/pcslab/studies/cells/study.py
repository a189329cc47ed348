"""The cell-matrix study (thesis section 2.6): contractile cells in a scaffold, k_ce and %AC.

One :class:`CellStudy` builds the scaffold, its supports and its solver once; every replicate
(a new random placement of the cells) is then only a new load case, so replicates share one
factorisation and are solved together. The solver is a pluggable *formulation*: anything with
``solve_many(loads (n_dofs, k)) -> (U, R)``; ``linear`` is the thesis' analysis (section 3.2).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np

from pcslab.errors import InputError
from pcslab.fem.dofs import nodal_translations
from pcslab.geometry.lattice import largest_part
from pcslab.geometry.select import FACES, face
from pcslab.scaffold import build_lattice, build_model
from pcslab.studies.cells.config import CellsConfig
from pcslab.studies.cells.formulations import CELL_STABILISATION, CorotationalFormulation, LinearFormulation
from pcslab.studies.cells.placement import (
    CellPairs,
    PartnerSearch,
    cell_spaces,
    default_snap_tolerance,
    holding_box,
    pair_loads,
    pairs_from_csv,
    random_pairs,
)
from pcslab.studies.cells.results import (
    LINEAR_VALIDITY_LIMIT,
    buckled_struts,
    cell_table,
    contraction,
    physical_validity,
    stiffness_statistics,
)
from pcslab.studies.cells.supports import cell_supports, contraction_plane, remove_rigid_motion
from pcslab.thickness import strut_thickness

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class CellResult:
    """One simulation: the cells, the displacements, the per-cell table and the summary."""

    seed: int | None
    pairs: CellPairs
    u: np.ndarray
    reactions: np.ndarray
    table: object
    summary: dict = field(default_factory=dict)


class CellStudy:
    """A scaffold with supports and a solver, ready for any number of cell placements."""

    def __init__(
        self,
        cfg: CellsConfig,
        formulation: str | None = None,
        backend: str = "auto",
        material: str | None = None,
        direct: str = "auto",
        build_solver: bool = True,
    ):
        """``formulation`` and ``material``, where given, replace the config's keys of that name.
        ``direct``: the factorisation an ``auto`` backend and solver take where a direct solve is
        chosen (``auto``: the fastest factorisation; a culture's many solves prefer cholmod's).
        ``build_solver=False``: the scaffold, its supports and its cells only (a culture brings
        its own solver)."""
        from pcslab.geometry.density import density_summary
        from pcslab.io.config import build_config
        from pcslab.scaffold import build_mesh
        from pcslab.sizing import require_config_fits

        overrides = {"formulation": formulation, "material": material}
        if any(v is not None for v in overrides.values()):
            cfg = build_config(CellsConfig, cfg.model_dump(), overrides)
        formulation, material = cfg.formulation, cfg.material
        size = require_config_fits(
            cfg,
            solve=formulation,
            extra_solved_nodes=2 * cfg.cell_count,
            what=f"the {formulation} cell-matrix model",
            hint="fewer cells per axis (cells), fewer divisions or fine_divisions"
            + (", or formulation 'linear' (strut interiors condensed)" if formulation == "corotational" else ""),
        )
        t0 = time.perf_counter()
        self.cfg = cfg
        # a finite scaffold: pieces that a box cut of a periodic foam leaves at its edges, joined
        # to the rest only through the period, are dropped (none in a tiling of unit cells)
        lattice = build_lattice(cfg)
        disc = getattr(cfg, "disc_diameter_mm", None)  # a culture's disc (pcslab.studies.discs)
        if disc is not None:
            from pcslab.studies.discs import cut_disc

            lattice = cut_disc(lattice, 2, 1000 * disc, 1000 * cfg.disc_thickness_mm)[0]
        lattice, removed_struts = largest_part(lattice)
        self.spaces = cell_spaces(cfg, lattice)
        mesh = build_mesh(cfg, lattice, auto_zone=holding_box(self.spaces, lattice))
        self.model = build_model(cfg, mesh)
        self.mesh = mesh
        self.constraints, self.free_floating = cell_supports(mesh, cfg.supports)
        self.plane = contraction_plane(cfg.supports)
        self.faces = {name: face(mesh, name) for name in FACES}
        self._search = None
        t1 = time.perf_counter()
        if not build_solver:
            self.solver = None
        elif formulation == "linear":
            if (
                backend == "auto"
            ):  # the config's solver; auto: iterative where a factorisation would not fit or be slower
                backend = "amg" if size.solver == "amg" else (direct if cfg.solver == "auto" else cfg.solver)
            self.solver = LinearFormulation(self.model, self.constraints, backend)
        else:
            if self.free_floating:
                raise InputError(
                    "free-floating supports need follower cell forces in large displacements; "
                    "use fixed faces with formulation 'corotational'"
                )
            # the model carries its material
            self.solver = CorotationalFormulation(
                self.model,
                self.constraints,
                stabilisation=CELL_STABILISATION if cfg.stabilisation is None else cfg.stabilisation,
                contact=cfg.contact,
                strut_friction=cfg.strut_friction,
                contact_penalty_factor=cfg.contact_penalty_factor,
            )
        t2 = time.perf_counter()
        self.timings = {"build_s": t1 - t0, "factor_s": t2 - t1}
        self.scaffold_summary = {
            **lattice.summary(),
            **mesh.summary(),
            "struts_removed_islands": removed_struts,
            **density_summary(lattice, strut_thickness(cfg, lattice)),
        }
        if formulation == "linear" and size.solver_reason:
            self.scaffold_summary["solver_reason"] = size.solver_reason

    def for_cells(self, cfg: CellsConfig) -> CellStudy:
        """The same scaffold and factorisation with other cell keys (count, force, separation).

        ``cfg`` must describe the same scaffold (see ``pcslab.studies.sweep.plan.scaffold_key``).
        """
        import copy

        other = copy.copy(self)
        other.cfg = cfg
        if cfg.max_separation_um != self.cfg.max_separation_um:
            other._search = None
        return other

    def place(self, seed: int | None = None) -> CellPairs:
        """The cells of one replicate: from ``pairs_csv`` if given, else random with ``seed`` (the
        config's where None)."""
        cfg = self.cfg
        seed = cfg.seed if seed is None else seed
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise InputError(f"seed must be a whole number >= 0, got {seed!r}")
        if cfg.pairs_csv:
            t = strut_thickness(cfg, self.mesh.lattice)
            tolerance = cfg.snap_tolerance_um or default_snap_tolerance(self.mesh, t)
            return pairs_from_csv(cfg.pairs_csv, self.mesh.nodes, cfg.cell_force_nn * 1e-3, tolerance)
        if self._search is None:
            self._search = PartnerSearch(self.mesh.nodes, self.spaces, cfg.max_separation_um)
        return random_pairs(self._search, cfg.cell_count, cfg.cell_force_nn * 1e-3, rng=np.random.default_rng(seed))

    def solve(self, placements: list[CellPairs]) -> tuple[np.ndarray, np.ndarray]:
        """Displacements and reactions ``(n_dofs, k)`` of ``k`` placements, solved together."""
        U, R, _ = self.solve_runs(placements)
        return U, R

    def solve_runs(self, placements: list[CellPairs]) -> tuple[np.ndarray, np.ndarray, list[dict]]:
        """:meth:`solve`, and what each solve took (load steps, iterations; empty if linear)."""
        F = np.column_stack([pair_loads(self.model.n_dofs, self.mesh.nodes, p) for p in placements])
        U, R, runs = self.solver.solve_many(F)
        if self.free_floating:
            U = remove_rigid_motion(self.mesh.nodes, U)
        return U, R, runs

    def run(self, seeds=None) -> list[CellResult]:
        """One simulation per seed (the config's ``seed`` where None), all sharing the factorisation.

        Each is solved on its own, so a simulation's numbers are bit-for-bit the same whatever
        other seeds it is run with (a batched solve changes the last digits of the displacements,
        which ``k_ce = F / (L0 - L1)`` amplifies).
        """
        return [self.run_one(seed) for seed in ((self.cfg.seed,) if seeds is None else seeds)]

    def run_one(self, seed: int | None = None, pairs: CellPairs | None = None) -> CellResult:
        """One simulation: the cells placed with ``seed`` (the config's where None), or the given
        ``pairs``."""
        t0 = time.perf_counter()
        if pairs is None:
            seed = self.cfg.seed if seed is None else seed
            pairs = self.place(seed)
        t1 = time.perf_counter()
        U, R, runs = self.solve_runs([pairs])
        t2 = time.perf_counter()
        result = self.evaluate(seed, pairs, U[:, 0], R[:, 0], runs[0])
        t3 = time.perf_counter()
        result.summary["timings"] = {**self.timings, "place_s": t1 - t0, "solve_s": t2 - t1, "post_s": t3 - t2}
        return result

    def evaluate(self, seed, pairs: CellPairs, u: np.ndarray, r: np.ndarray, run: dict | None = None) -> CellResult:
        table = cell_table(self.mesh.nodes, pairs, u)
        summary = {
            "seed": seed,
            **stiffness_statistics(table["k_ce_N_per_m"].to_numpy(), table["k_ce_linear_N_per_m"].to_numpy()),
            **contraction(self.mesh, u, self.plane, self.faces),
            "max_displacement_um": float(np.abs(nodal_translations(u)).max()),
            "max_reaction_uN": float(np.abs(nodal_translations(r)).max()),
            "supports": self.cfg.supports,
            "formulation": self.solver.name,
            **self.scaffold_summary,
        }
        if summary["n_pinned"]:
            log.warning(
                "%d of %d cells pull between two nodes that do not move (supported): their k_ce is infinite and "
                "left out of the k_ce statistics (n_pinned)",
                summary["n_pinned"],
                summary["n_cells"],
            )
        if self.solver.name == "corotational":
            summary["buckled_struts"] = len(buckled_struts(self.mesh, u))
        summary.update(run or {})  # what the solve took: load steps and iterations, or the linear solver
        ratio = summary["max_displacement_um"] / self.scaffold_summary["strut_length_um"]
        summary["displacement_over_strut_length"] = ratio
        summary["linear_valid"] = bool(self.solver.name != "linear" or ratio <= LINEAR_VALIDITY_LIMIT)
        if not summary["linear_valid"]:
            log.warning(
                "nodes move by %.3g strut lengths: far outside the range of a linear analysis; "
                "k_ce from the exact distance L1 is not meaningful (see k_ce_linear_*)",
                ratio,
            )
        summary.update(physical_validity(summary))
        if self._search is not None:
            summary["host_nodes"] = len(self._search.hosts)  # fewer than n_cells: cells share nodes
        if pairs.snap_a_um is not None:
            summary["max_snap_distance_um"] = float(max(pairs.snap_a_um.max(), pairs.snap_b_um.max()))
        return CellResult(seed=seed, pairs=pairs, u=u, reactions=r, table=table, summary=summary)
