"""The size of a model before it is built: nodes, unknowns and peak memory, against what is free.

A lattice's vertex and strut counts are exact polynomials in the cells per axis (a box of
``nx x ny x nz`` cells shares faces, edges and corners), fitted here from tilings of 1..4 cells,
which take milliseconds. Memory follows from the counts with constants measured on this project's
own runs (docs/benchmarks.md, "Memory"):

- lattice and mesh: about ``MESH_BYTES_PER_NODE`` per node and per element (coordinates, maps,
  the tiling's unmerged copies);
- assembly: ``ASSEMBLY_BYTES_PER_ELEMENT`` per element assembled (per strut for a linear solve,
  whose strut interiors are condensed): the block pattern, the 6 x 6 blocks and the CSR matrix
  (measured 1,960 B per element on Kelvin 20^3, 3,000 before the assembly was batched);
- sparse direct factorisation of the ``N`` solved unknowns: ``c N^(4/3)`` bytes, the fill-in of a
  nested-dissection order on a 3D graph (George 1973; Kelvin c = 100, cubic c = 200, measured to
  within 30 % above the real peak on Kelvin 16^3 and cubic 40^3), plus ``CHAIN_BYTES_PER_DOF`` for
  strut-interior unknowns that are not condensed (large displacements), which add no 3D fill.

The estimate errs high: a model refused by it would need at least most of what it says.

Time follows from the same counts, with models fitted to ``benchmarks/scale.py`` on the machine of
docs/benchmarks.md ("Cost growth"): the factorisation ``c N^p`` (PARDISO; nested dissection's
flop count grows as N^2 on a 3D graph, George 1973, the measured exponent is below that), each
factorised solve ``c N``, the multigrid setup and each CG solve ``c N`` (flat iteration count).
``solver = "auto"`` takes the iterative solver where the factorisation alone would not fit in
memory, or where it is predicted slower (:func:`linear_solver_choice`).
"""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass, replace

import numpy as np

from pcslab.errors import InputError
from pcslab.memory import available_memory_bytes, gib_text

log = logging.getLogger(__name__)

MESH_BYTES_PER_NODE = 400
ASSEMBLY_BYTES_PER_ELEMENT = 2_000
CHAIN_BYTES_PER_DOF = 2_000
FILL_CONSTANT = {"kelvin": 100.0, "cubic": 200.0}
#: the iterative solver (``amg``) holds, beyond the assembled matrix, its scaled copy and the
#: multigrid hierarchy (float32, operator complexity 1.5): taken as two more matrices, no fill-in
#: (Kelvin 20^3: 1.38 GB measured, 1.50 GB estimated)
AMG_MATRICES = 2
#: the iterative solvers: no fill-in (``petsc``: the most any one rank holds)
ITERATIVE = ("amg", "petsc")
#: seconds of a factorised linear solve of N unknowns (assembly, PARDISO's factorisation):
#: ``DIRECT_FACTOR_S * (N / 1e5) ** DIRECT_FACTOR_EXPONENT``, fitted to Kelvin 10^3-24^3 cells
#: (benchmarks/scale.py, 2026-12-15, on the shared 2-core machine: a quiet machine is 2-4x faster,
#: for both solvers, so the choice between them holds)
DIRECT_FACTOR_S = 4.5
DIRECT_FACTOR_EXPONENT = 1.65
#: seconds per unknown of each factorised right-hand side (forward and back substitution)
DIRECT_SOLVE_S_PER_DOF = 5e-6
#: seconds per unknown of the multigrid setup, and of one CG solve to the default tolerance
#: (Kelvin 20^3-30^3: 1.2-1.6e-5 and 5.8-6.7e-5; the iterations grow from 134 to 169 over 10^3-30^3)
AMG_SETUP_S_PER_DOF = 1.5e-5
AMG_SOLVE_S_PER_DOF = 6.5e-5
#: the interpreter with numpy, scipy, MKL and pandas loaded
BASE_BYTES = 200e6
DOFS_PER_NODE = 6


@functools.cache
def _count_polynomial(cell: str, aspect_ratio: float) -> np.ndarray:
    """Coefficients ``(a, b, c, d)`` of vertices and of struts in ``a xyz + b (xy+yz+zx) + c (x+y+z) + d``."""
    from pcslab.geometry.lattice import lattice

    rows, vertices, struts = [], [], []
    for n in (1, 2, 3, 4):
        lat = lattice(cell, 150.0, n, aspect_ratio)
        rows.append([n**3, 3 * n**2, 3 * n, 1])
        vertices.append(lat.n_vertices)
        struts.append(lat.n_struts)
    return np.linalg.solve(np.array(rows, float), np.column_stack([vertices, struts]).astype(float))


def lattice_counts(cell: str, cells, aspect_ratio: float = 1.0) -> tuple[int, int]:
    """``(vertices, struts)`` of a tiling of ``cells`` (one int or three) of ``cell``; for a
    registered lattice generator (a foam), its own estimate."""
    from pcslab.geometry.lattice import LATTICE_GENERATORS, as_cell_counts

    if cell in LATTICE_GENERATORS:
        v, s = LATTICE_GENERATORS[cell].counts(as_cell_counts(cells))
        return int(v), int(s)
    x, y, z = as_cell_counts(cells)
    terms = np.array([x * y * z, x * y + y * z + z * x, x + y + z, 1], float)
    v, s = terms @ _count_polynomial(cell, float(aspect_ratio))
    return round(v), round(s)


@dataclass(frozen=True)
class SizeEstimate:
    """What building (and solving) a model would take."""

    what: str
    vertices: int
    struts: int
    nodes: int
    elements: int
    solved_dofs: int
    peak_bytes: float
    solver: str = "direct"
    seconds: float = 0.0  # predicted time of the linear solves (0: nothing solved)
    solver_reason: str = ""

    def describe(self) -> str:
        solve = f", {self.solved_dofs:,} unknowns solved" if self.solved_dofs else ""
        return (
            f"{self.what}: about {self.nodes:,} nodes, {self.elements:,} elements{solve}, "
            f"peak memory about {gib_text(self.peak_bytes)}"
        )


def estimate(
    cell: str,
    cells,
    divisions: int,
    aspect_ratio: float = 1.0,
    fine_divisions: int | None = None,
    solve: str | None = None,
    extra_solved_nodes: int = 0,
    what: str = "the model",
    solver: str = "direct",
    load_cases: int = 1,
    counts: tuple | None = None,
) -> SizeEstimate:
    """Estimate a model of ``cells`` of ``cell``, every strut in ``max(divisions, fine_divisions)``
    elements (an upper bound where a fine zone covers part of it).

    ``solve``: None (build only), ``"linear"`` (strut interiors condensed, ``extra_solved_nodes``
    kept, e.g. loaded ones) or ``"corotational"`` (every node solved). ``load_cases``: the
    independent right-hand sides (each one a CG solve for the iterative solver). ``counts``:
    the lattice's ``(vertices, struts)`` where known (an imported lattice), in place of ``cells``'.
    """
    v, s = lattice_counts(cell, cells, aspect_ratio) if counts is None else counts
    d = max(divisions, fine_divisions or 1)
    nodes, elements = v + s * (d - 1), s * d
    peak = BASE_BYTES + MESH_BYTES_PER_NODE * (nodes + elements)
    solved, seconds = 0, 0.0
    if solve is not None:
        vertex_dofs = DOFS_PER_NODE * v
        solved = DOFS_PER_NODE * (min(nodes, v + extra_solved_nodes) if solve == "linear" else nodes)
        assembled = s if solve == "linear" else elements  # a linear system is assembled per condensed strut
        if solve == "linear" and solver in ITERATIVE:
            peak += (1 + AMG_MATRICES) * ASSEMBLY_BYTES_PER_ELEMENT * assembled
            seconds = (AMG_SETUP_S_PER_DOF + load_cases * AMG_SOLVE_S_PER_DOF) * solved
        else:
            peak += (
                ASSEMBLY_BYTES_PER_ELEMENT * assembled
                + FILL_CONSTANT.get(cell, 200.0) * vertex_dofs ** (4 / 3)
                + CHAIN_BYTES_PER_DOF * max(0, solved - vertex_dofs)
            )
            seconds = (
                DIRECT_FACTOR_S * (solved / 1e5) ** DIRECT_FACTOR_EXPONENT
                + load_cases * DIRECT_SOLVE_S_PER_DOF * solved
            )
    return SizeEstimate(what, v, s, nodes, elements, solved, float(peak), solver, float(seconds))


def require_fits(est: SizeEstimate, hint: str = "") -> SizeEstimate:
    """``est``, or an :class:`InputError` with the estimate, the free memory and what would fit."""
    free = available_memory_bytes()
    if est.peak_bytes > free:
        advice = hint or "fewer cells per axis or fewer divisions per strut"
        raise InputError(
            f"{est.describe()}, but only {gib_text(free)} is available; refused before building. Try {advice}"
        )
    return est


def _seconds_text(t: float) -> str:
    return f"{t:.2g} s" if t < 120 else f"{t / 60:.3g} min"


def linear_solver_choice(direct: SizeEstimate, iterative: SizeEstimate, free: float) -> tuple[str, str]:
    """``("direct" | "amg", reason)`` for a linear solve: the iterative solver where the
    factorisation would not fit in ``free`` bytes but it would, or where it is predicted faster."""
    d = f"a factorisation needs about {gib_text(direct.peak_bytes)} and {_seconds_text(direct.seconds)}"
    i = f"the iterative solver about {gib_text(iterative.peak_bytes)} and {_seconds_text(iterative.seconds)}"
    if direct.peak_bytes > free and iterative.peak_bytes <= free:
        return "amg", f"auto: amg, since {d}, more memory than the {gib_text(free)} available, and {i}"
    if direct.seconds > iterative.seconds and iterative.peak_bytes <= free:
        return "amg", f"auto: amg, since {d}, {i} (predicted faster)"
    return "direct", f"auto: direct, since {d}, {i}"


def require_config_fits(
    cfg,
    solve: str | None = None,
    extra_solved_nodes: int = 0,
    cells=None,
    what: str = "the model",
    hint: str = "",
    load_cases: int = 1,
) -> SizeEstimate:
    """:func:`require_fits` for a scaffold config (``cells`` overrides its cells per axis).

    A linear solve with ``solver = "auto"`` is given the iterative solver where a factorisation
    would not fit but the iterative solver would, or where the iterative one is predicted faster;
    the estimate's ``solver`` and ``solver_reason`` say which and why (also logged at INFO)."""
    from pcslab.geometry.lattice import LATTICE_GENERATORS

    args = (
        cfg.cell,
        cfg.cells if cells is None else cells,
        cfg.divisions,
        cfg.aspect_ratio,
        getattr(cfg, "fine_divisions", None),
        solve,
        extra_solved_nodes,
        what,
    )
    generator = LATTICE_GENERATORS.get(cfg.cell)
    counts = generator.file_counts(cfg) if generator is not None and generator.file_counts is not None else None
    chosen = getattr(cfg, "solver", "auto")
    if solve != "linear" or chosen not in ("auto", *ITERATIVE):
        reason = f"{chosen}: named" if solve == "linear" else ""
        return require_fits(replace(estimate(*args, load_cases=load_cases, counts=counts), solver_reason=reason), hint)
    if chosen in ITERATIVE:
        return require_fits(
            replace(
                estimate(*args, solver=chosen, load_cases=load_cases, counts=counts), solver_reason=f"{chosen}: named"
            ),
            hint,
        )
    direct = estimate(*args, load_cases=load_cases, counts=counts)
    iterative = estimate(*args, solver="amg", load_cases=load_cases, counts=counts)
    free = available_memory_bytes()
    name, reason = linear_solver_choice(direct, iterative, free)
    log.info("%s: %s", what, reason)
    if min(direct.peak_bytes, iterative.peak_bytes) > free:  # neither fits: say what the leaner one needs
        return require_fits(
            replace(iterative, solver_reason=reason),
            "a smaller model, a machine with more memory, or --solver petsc on MPI ranks across machines",
        )
    return require_fits(replace(iterative if name == "amg" else direct, solver_reason=reason), hint)
