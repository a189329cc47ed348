"""Lattices: strut graphs (vertices and struts in a box), tilings of unit cells among them.

A :class:`Lattice` is what every later stage needs and nothing more: the vertices, the struts
joining them, the box the scaffold fills and, for a tiling or any periodic foam, the period
(three lattice vectors under which the graph repeats). Generators (tilings of the unit cells of
:mod:`~pcslab.geometry.unitcells`, :func:`custom_lattice`, ...) produce one; densities,
selections and periodic homogenisation read it, not the generator.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from pcslab.errors import InputError, whole_numbers
from pcslab.geometry.unitcells import UnitCell, cubic_cell, kelvin_cell, kelvin_cell_from_strut_length, unit_cell

#: Vertices closer than this fraction of the lattice's length scale are one vertex.
MERGE_TOLERANCE = 1e-6


@dataclass(frozen=True, eq=False)
class Lattice:
    """A scaffold's strut network: unique vertices ``(n_v, 3)`` um and struts ``(n_s, 2)``.

    ``box_um`` ``(2, 3)`` is the box the scaffold fills (lower and upper corners, um);
    ``period_um`` ``(3, 3)``, where given, holds the lattice vectors (rows, um) under which the
    graph repeats, so that it describes an infinite lattice too. The rest describes where it came
    from: ``cell`` the generator's name, ``pore_size_um`` its nominal pore size (the length of
    Eq. 1.3; the largest extent for a custom lattice), ``aspect_ratio`` and ``cells`` the number of
    periods along x, y, z; ``facts`` what its generator reports of it (a foam's seeds, merged
    vertices, ...), carried into :meth:`summary`.
    """

    vertices: np.ndarray
    struts: np.ndarray
    box_um: np.ndarray
    period_um: np.ndarray | None = None
    cell: str = "custom"
    pore_size_um: float = 1.0
    aspect_ratio: float = 1.0
    cells: tuple[int, int, int] = field(default=(1, 1, 1))
    facts: dict = field(default_factory=dict)
    strut_diameters_um: np.ndarray | None = None

    def __post_init__(self):
        d = self.strut_diameters_um
        if d is not None and np.shape(d) != (len(self.struts),):
            raise InputError(
                f"strut_diameters_um must hold one value per strut ({len(self.struts)}), got shape {np.shape(d)}"
            )
        for name in ("vertices", "struts", "box_um", "period_um", "strut_diameters_um"):
            value = getattr(self, name)
            if value is not None:  # frozen: a copy where the caller could still write to it
                value = np.array(value) if not isinstance(value, np.ndarray) or value.flags.writeable else value
                value.setflags(write=False)
                object.__setattr__(self, name, value)

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_struts(self) -> int:
        return len(self.struts)

    @property
    def n_cells(self) -> int:
        return int(np.prod(self.cells))

    @property
    def periodic(self) -> bool:
        return self.period_um is not None

    @property
    def size_um(self) -> np.ndarray:
        """Edge lengths of the lattice's box, ``(3,)`` um."""
        return self.box_um[1] - self.box_um[0]

    @property
    def bounds_um(self) -> np.ndarray:
        """``[[xmin, ymin, zmin], [xmax, ymax, zmax]]`` of the vertices, um."""
        return np.array([self.vertices.min(axis=0), self.vertices.max(axis=0)])

    @property
    def merge_tolerance_um(self) -> float:
        """Distance below which two points are one vertex."""
        return MERGE_TOLERANCE * self.pore_size_um

    @cached_property
    def strut_lengths_um(self) -> np.ndarray:
        a, b = self.vertices[self.struts[:, 0]], self.vertices[self.struts[:, 1]]
        return np.linalg.norm(b - a, axis=1)

    @property
    def strut_length_um(self) -> float:
        """The (common) strut length; the mean when struts differ."""
        return float(self.strut_lengths_um.mean())

    @property
    def volume_um3(self) -> float:
        """Volume of the lattice's box (the specimen's envelope), um^3."""
        return float(np.prod(self.size_um))

    def replace(self, **changes) -> Lattice:
        """A copy with ``changes`` (e.g. moved ``vertices``); the rest shared."""
        from dataclasses import replace

        return replace(self, **changes)

    def with_struts(self, keep: np.ndarray) -> Lattice:
        """The struts ``keep`` (a mask or indices) with the vertices they use, renumbered in order
        (their diameters, where given, kept with them)."""
        struts = self.struts[keep]
        used = np.unique(struts)
        new = np.full(self.n_vertices, -1)
        new[used] = np.arange(len(used))
        d = None if self.strut_diameters_um is None else self.strut_diameters_um[keep].copy()
        return self.replace(vertices=self.vertices[used].copy(), struts=new[struts], strut_diameters_um=d)

    def summary(self) -> dict:
        out = {
            "cell": self.cell,
            "pore_size_um": self.pore_size_um,
            "aspect_ratio": self.aspect_ratio,
            "cells": list(self.cells),
            "size_um": self.size_um.tolist(),
            "vertices": self.n_vertices,
            "struts": self.n_struts,
            "strut_length_um": self.strut_length_um,
        }
        if self.strut_diameters_um is not None:
            d = self.strut_diameters_um
            out.update(
                strut_diameter_mean_um=float(d.mean()),
                strut_diameter_sd_um=float(d.std()),
                strut_diameter_min_um=float(d.min()),
                strut_diameter_max_um=float(d.max()),
            )
        return {**out, **self.facts}


def as_cell_counts(cells) -> tuple[int, int, int]:
    """``7`` or ``(7, 7, 10)`` -> a validated triple of positive integers."""
    if cells is None or isinstance(cells, str) or not (np.isscalar(cells) or np.iterable(cells)):
        raise InputError(f"cells must be one integer or three (x, y, z), got {cells!r}")
    values = [cells] * 3 if np.isscalar(cells) else list(cells)
    if len(values) != 3:
        raise InputError(f"cells must be one integer or three (x, y, z), got {cells!r}")
    out = []
    for v in values:
        if isinstance(v, bool) or not float(v).is_integer():
            raise InputError(f"cells must be whole numbers, got {v!r}")
        if int(v) < 1:
            raise InputError(f"cells must be at least 1 per axis, got {int(v)}")
        out.append(int(v))
    return tuple(out)


def merge_vertices(points: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Merge points closer than ``tolerance``; return ``(unique_points, index_of_each_point)``.

    Unique points are ordered lexicographically by (z, y, x) of their first occurrence, so the
    numbering is deterministic.
    """
    pairs = cKDTree(points).query_pairs(tolerance, output_type="ndarray")
    n = len(points)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    first = np.full(labels.max() + 1, n)
    np.minimum.at(first, labels, np.arange(n))
    reps = points[first]
    order = np.lexsort((reps[:, 0], reps[:, 1], reps[:, 2]))
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return reps[order], rank[labels]


def unique_struts(struts: np.ndarray) -> np.ndarray:
    """Struts as sorted vertex pairs, duplicates and zero-length ones removed, in sorted order."""
    s = np.sort(struts, axis=1)
    s = s[s[:, 0] != s[:, 1]]
    return np.unique(s, axis=0)


#: bytes per unmerged vertex and per strut while tiling (copies, sort keys and merge maps)
TILING_BYTES_PER_VERTEX, TILING_BYTES_PER_STRUT = 200, 100


def _require_tiling_fits(period: Lattice, counts) -> None:
    from pcslab.memory import available_memory_bytes, gib_text

    n = int(np.prod(counts, dtype=np.int64))
    need = n * (TILING_BYTES_PER_VERTEX * period.n_vertices + TILING_BYTES_PER_STRUT * period.n_struts)
    free = available_memory_bytes()
    if need > free:
        raise InputError(
            f"tiling {list(counts)} {period.cell} cells ({n:,} cells) needs about {gib_text(need)}, but only "
            f"{gib_text(free)} is available; refused before building. Try fewer cells per axis"
        )


def unit_lattice(unit: UnitCell) -> Lattice:
    """One period of the tiling of ``unit``: its vertices and struts in its box, with its pitch as
    the period."""
    return Lattice(
        vertices=np.array(unit.vertices, dtype=float),
        struts=np.array(unit.struts, dtype=np.int64),
        box_um=np.array([np.zeros(3), unit.pitch], dtype=float),
        period_um=np.diag(unit.pitch).astype(float),
        cell=unit.name,
        pore_size_um=float(unit.pore_size_um),
        aspect_ratio=float(unit.aspect_ratio),
    )


def repeat(period: Lattice, cells=1) -> Lattice:
    """``period`` (one period of a periodic lattice) repeated ``cells`` times along its three
    lattice vectors, with what is shared merged."""
    if not period.periodic:
        raise InputError(f"the {period.cell} lattice has no period to repeat")
    counts = as_cell_counts(cells)
    if period.strut_diameters_um is not None:
        raise InputError(f"the {period.cell} lattice with per-strut diameters cannot be repeated")
    _require_tiling_fits(period, counts)
    grid = np.stack(np.meshgrid(*[np.arange(n) for n in counts], indexing="ij"), axis=-1).reshape(-1, 3)
    offsets = grid @ period.period_um
    points = (offsets[:, None, :] + period.vertices[None, :, :]).reshape(-1, 3)
    nv = period.n_vertices
    struts = (np.arange(len(grid))[:, None, None] * nv + period.struts[None, :, :]).reshape(-1, 2)
    vertices, index = merge_vertices(points, period.merge_tolerance_um)
    span = np.asarray(counts)[:, None] * period.period_um
    box = np.array([period.box_um[0], period.box_um[0] + span.sum(axis=0)])
    return period.replace(vertices=vertices, struts=unique_struts(index[struts]), box_um=box, cells=counts)


def tile(unit: UnitCell, cells=1) -> Lattice:
    """Tile ``unit`` over ``cells`` (one int or (nx, ny, nz)) with its pitch; merge what is shared."""
    return repeat(unit_lattice(unit), cells)


def one_period(lat: Lattice) -> Lattice:
    """One period of a periodic lattice (its lower corner's), cut from it."""
    if not lat.periodic:
        raise InputError(f"the {lat.cell} lattice is not periodic: it has no period to cut")
    lower = lat.box_um[0]
    upper = lower + lat.period_um.sum(axis=0)
    return crop(lat, lower, upper).replace(box_um=np.array([lower, upper]), cells=(1, 1, 1))


def kelvin_lattice(pore_size_um: float = 150.0, cells=7, aspect_ratio: float = 1.0) -> Lattice:
    """Lattice of Kelvin (tetrakaidecahedral) cells, as in thesis Fig. 2.5."""
    return tile(kelvin_cell(pore_size_um, aspect_ratio), cells)


def kelvin_lattice_from_strut_length(strut_length_um: float, cells=7, aspect_ratio: float = 1.0) -> Lattice:
    """Lattice of Kelvin cells sized by their strut length (Appendix A.2.1)."""
    return tile(kelvin_cell_from_strut_length(strut_length_um, aspect_ratio), cells)


def cubic_lattice(pore_size_um: float = 150.0, cells=7) -> Lattice:
    """Lattice of cubic cells of edge Ps (thesis Fig. 2.2)."""
    return tile(cubic_cell(pore_size_um), cells)


def lattice(cell: str = "kelvin", pore_size_um: float = 150.0, cells=7, aspect_ratio: float = 1.0) -> Lattice:
    """Lattice of the named unit cell (``"kelvin"`` or ``"cubic"``)."""
    return tile(unit_cell(cell, pore_size_um, aspect_ratio), cells)


@dataclass(frozen=True)
class LatticeGenerator:
    """A lattice that is not a tiling of one unit cell (a foam), as a config names it (``cell``).

    ``build(cfg) -> Lattice`` reads the scaffold config's keys; ``pitch(pore_size_um,
    aspect_ratio)`` is the box of one of its nominal cells ``(3,)`` um; ``counts(cells)`` gives
    ``(vertices, struts)`` for ``cells`` per axis, estimates that err high (memory checks);
    ``keys`` are the config keys only it reads, ``required`` those of them it needs, and
    ``check(cfg)`` refuses (``ValueError``) the other keys' values it cannot build;
    ``file_counts(cfg)``, where given, gives the exact ``(vertices, struts)`` of a lattice that
    the config's keys do not size (one read from a file), in place of ``counts``; ``size_key`` is
    the config key ``pitch`` takes as its pore size.
    """

    build: Callable
    pitch: Callable
    counts: Callable
    keys: tuple = ()
    required: tuple = ()
    check: Callable | None = None
    file_counts: Callable | None = None
    size_key: str = "pore_size_um"


#: name -> :class:`LatticeGenerator` of the lattices that are not tilings; :func:`register_lattice` adds one
LATTICE_GENERATORS: dict = {}


def register_lattice(name: str, generator: LatticeGenerator) -> LatticeGenerator:
    """Make ``generator`` the cell ``name`` of every config (``cell = "name"``)."""
    from pcslab.geometry.unitcells import UNIT_CELLS

    if name in UNIT_CELLS:
        raise InputError(f"cell {name!r} is a unit cell already")
    LATTICE_GENERATORS[name] = generator
    return generator


def cell_names() -> list[str]:
    """Every cell a config may name: the unit cells and the registered lattice generators."""
    from pcslab.geometry.unitcells import UNIT_CELLS

    return sorted({*UNIT_CELLS, *LATTICE_GENERATORS})


def cell_pitch(cell: str, pore_size_um: float, aspect_ratio: float = 1.0) -> np.ndarray:
    """The box ``(3,)`` um of one cell of ``cell`` (a unit cell's pitch, a foam's nominal cell)."""
    if cell in LATTICE_GENERATORS:
        return np.asarray(LATTICE_GENERATORS[cell].pitch(pore_size_um, aspect_ratio), float)
    return np.asarray(unit_cell(cell, pore_size_um, aspect_ratio).pitch, float)


def largest_part(lat: Lattice) -> tuple[Lattice, int]:
    """The largest connected part of ``lat`` (by struts), renumbered, and how many struts the
    other parts held (0: ``lat`` itself)."""
    n = lat.n_vertices
    graph = coo_matrix((np.ones(lat.n_struts), (lat.struts[:, 0], lat.struts[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    strut_label = label[lat.struts[:, 0]]
    main = strut_label == np.argmax(np.bincount(strut_label))
    if main.all():
        return lat, 0
    return lat.with_struts(main), int((~main).sum())


def mirror_symmetric(lat: Lattice, tolerance: float | None = None) -> bool:
    """Whether ``lat`` is its own mirror image in each of its three mid-planes (vertices and strut
    midpoints alike), as a symmetric specimen cut at them needs."""
    tol = lat.merge_tolerance_um if tolerance is None else tolerance
    mid = 0.5 * (lat.bounds_um[0] + lat.bounds_um[1])
    for points in (lat.vertices, 0.5 * (lat.vertices[lat.struts[:, 0]] + lat.vertices[lat.struts[:, 1]])):
        tree = cKDTree(points)
        for a in range(3):
            image = points.copy()
            image[:, a] = 2.0 * mid[a] - image[:, a]
            if np.max(tree.query(image)[0], initial=0.0) > tol:
                return False
    return True


def custom_lattice(vertices, struts) -> Lattice:
    """A lattice from explicit vertices ``(n, 3)`` um and struts ``(m, 2)``: any frame, no period."""
    v = np.asarray(vertices, dtype=float)
    shape = np.shape(struts)
    if v.ndim != 2 or v.shape[1] != 3 or len(shape) != 2 or shape[1] != 2:
        raise InputError(f"vertices must be (n, 3) and struts (m, 2), got {v.shape} and {shape}")
    s = whole_numbers("strut vertex indices", struts).reshape(shape)
    if not len(s):
        raise InputError(f"a lattice needs at least one strut, got {len(v)} vertices and none")
    if s.min() < 0 or s.max() >= len(v):
        raise InputError(f"strut vertex indices must lie in [0, {len(v)}), got {int(s.min())}..{int(s.max())}")
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        raise InputError(f"vertex {int(np.flatnonzero(bad)[0])} is not finite: {v[bad][0].tolist()}")
    loops = np.flatnonzero(s[:, 0] == s[:, 1])
    if len(loops):
        raise InputError(f"strut {int(loops[0])} joins vertex {int(s[loops[0], 0])} to itself")
    _, first, count = np.unique(np.sort(s, axis=1), axis=0, return_index=True, return_counts=True)
    if (count > 1).any():
        k = int(first[np.flatnonzero(count > 1)[0]])
        raise InputError(f"strut {k} (vertices {s[k].tolist()}) is given more than once: each strut once")
    short = np.flatnonzero(np.linalg.norm(v[s[:, 1]] - v[s[:, 0]], axis=1) == 0)
    if len(short):
        raise InputError(f"strut {int(short[0])} has length 0: its vertices {s[short[0]].tolist()} coincide")
    unused = np.setdiff1d(np.arange(len(v)), s)
    if len(unused):
        raise InputError(
            f"{len(unused)} of {len(v)} vertices belong to no strut (the first: vertex {int(unused[0])}); "
            "leave them out: a vertex without a strut has no stiffness"
        )
    lower = v.min(axis=0)
    extent = np.maximum(np.ptp(v, axis=0), 1e-12)
    return Lattice(
        vertices=v.copy(),
        struts=s.copy(),
        box_um=np.array([lower, lower + extent]),
        cell="custom",
        pore_size_um=float(extent.max()),
    )


def crop(lat: Lattice, lower, upper, tolerance: float | None = None) -> Lattice:
    """The struts of ``lat`` lying wholly inside the box ``[lower, upper]`` (um), renumbered.

    Used to cut a symmetric specimen along its symmetry planes (e.g. the 1/8 corner).
    """
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    tol = lat.merge_tolerance_um if tolerance is None else tolerance
    inside = np.all((lat.vertices >= lo - tol) & (lat.vertices <= hi + tol), axis=1)
    keep = inside[lat.struts].all(axis=1)
    if not keep.any():
        raise InputError(f"no strut lies inside the box {lo.tolist()}..{hi.tolist()} um")
    return lat.with_struts(keep)
