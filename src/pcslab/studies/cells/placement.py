"""Where cells attach: cell spaces, random attachment pairs (Appendix A.4.1), or pairs from a CSV.

A cell is a pair of mesh nodes A, B pulled towards each other by equal and opposite forces of
magnitude F_c (Eq. 2.10, Fig. 2.9).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from pcslab.errors import InputError

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class CellSpace:
    """A sphere in which cells may attach (thesis Fig. 2.10; several make a cluster, Fig. 4.1)."""

    center_um: tuple[float, float, float]
    radius_um: float

    def __post_init__(self):
        if not self.radius_um > 0:
            raise InputError(f"cell space radius must be positive, got {self.radius_um} um")

    def contains(self, points: np.ndarray) -> np.ndarray:
        from pcslab.geometry.select import sphere_mask

        return sphere_mask(points, self.center_um, self.radius_um)

    def describe(self) -> str:
        c = ", ".join(f"{v:.4g}" for v in self.center_um)
        return f"cell space (centre ({c}) um, radius {self.radius_um:.4g} um)"


@dataclass(frozen=True)
class CellPairs:
    """Attachment nodes ``a``, ``b`` ``(n,)`` and force magnitudes ``force_uN`` ``(n,)``."""

    a: np.ndarray
    b: np.ndarray
    force_uN: np.ndarray
    snap_a_um: np.ndarray | None = None
    snap_b_um: np.ndarray | None = None

    def __post_init__(self):
        from pcslab.fem.dofs import node_indices

        a, b = node_indices(self.a), node_indices(self.b)
        force = np.asarray(self.force_uN, dtype=float).reshape(-1)
        if not (len(a) == len(b) == len(force)):
            raise InputError(f"cell pairs need as many a, b and forces: got {len(a)}, {len(b)} and {len(force)}")
        bad = ~np.isfinite(force) | (force < 0)
        if bad.any():
            raise InputError(
                f"cell {int(np.flatnonzero(bad)[0])}'s force {force[bad][0].item()!r} uN: forces must be finite and >= 0"
            )
        same = np.flatnonzero(a == b)
        if len(same):
            raise InputError(f"cell {int(same[0])} pulls node {int(a[same[0]])} onto itself: a cell needs two nodes")
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "force_uN", force)

    @property
    def n(self) -> int:
        return len(self.a)


def nodes_in_spaces(nodes: np.ndarray, spaces: list[CellSpace], box: np.ndarray | None = None) -> np.ndarray:
    """Indices of the nodes inside any of ``spaces``; clear errors for empty or outside spaces."""
    inside = np.zeros(len(nodes), dtype=bool)
    lo, hi = (nodes.min(axis=0), nodes.max(axis=0)) if box is None else box
    for s in spaces:
        nearest = np.clip(np.asarray(s.center_um, float), lo, hi)
        if np.linalg.norm(nearest - np.asarray(s.center_um)) > s.radius_um:
            raise InputError(
                f"{s.describe()} lies outside the scaffold (box {lo.round(4).tolist()} .. {hi.round(4).tolist()} um)"
            )
        mask = s.contains(nodes)
        if not mask.any():
            raise InputError(f"{s.describe()} holds no mesh node: enlarge it or refine the mesh")
        inside |= mask
    return np.flatnonzero(inside)


class PartnerSearch:
    """The nodes that may host a cell's first attachment A, and a search for its partners B.

    Built once per scaffold and cell spaces; each placement then only queries its own A nodes.
    """

    def __init__(self, nodes: np.ndarray, spaces: list[CellSpace], max_separation_um: float = 100.0):
        if not max_separation_um > 0:
            raise InputError(f"max_separation_um must be positive, got {max_separation_um}")
        self.nodes = nodes
        self.max_separation_um = float(max_separation_um)
        self.tree = cKDTree(nodes)
        candidates = nodes_in_spaces(nodes, spaces)
        # a host needs a partner other than itself: its second-nearest node within the separation
        # (k = 2 stops at that node, where counting every node within it cost a foam 0.3 s). The
        # k-query's bound is strict and compares squared distances with its own rounding, so the
        # nodes whose second neighbour lies within a hair of the separation are decided by the
        # partner search's own test (d <= r, query_ball_point), not by it
        r = self.max_separation_um
        second, _ = self.tree.query(nodes[candidates], k=2, distance_upper_bound=r * (1 + 1e-9))
        d = second[:, 1]
        host = d < r * (1 - 1e-9)
        edge = np.flatnonzero(np.isfinite(d) & ~host)
        if len(edge):
            host[edge] = self.tree.query_ball_point(nodes[candidates[edge]], r, return_length=True) > 1
        self.hosts = candidates[host]
        self._warned = False
        if not len(self.hosts):
            raise InputError(
                f"max_separation_um {max_separation_um} um is too small: no node in the cell spaces has "
                "a partner node that close (elements are longer); raise it or refine the mesh"
            )

    def partners(self, a: np.ndarray, rng) -> np.ndarray:
        """One partner per node of ``a``, uniform among the nodes within the separation (not itself)."""
        pairs = cKDTree(self.nodes[a]).sparse_distance_matrix(self.tree, self.max_separation_um, output_type="ndarray")
        rows, cols = pairs["i"], pairs["j"]
        keep = a[rows] != cols
        rows, cols = rows[keep], cols[keep]
        order = np.lexsort((cols, rows))
        rows, cols = rows[order], cols[order]
        n = np.bincount(rows, minlength=len(a))
        if np.any(n == 0):  # a node without a partner is never a host (__init__); say so if it is
            raise ValueError(f"no partner node within {self.max_separation_um} um of node {a[n == 0][0]}")
        start = np.concatenate([[0], np.cumsum(n)[:-1]])
        return cols[start + np.floor(rng.random(len(a)) * n).astype(np.int64)]


def random_pairs(search: PartnerSearch, count: int, force_uN: float, rng=None) -> CellPairs:
    """``count`` cells: A uniform among nodes in the cell spaces, B uniform among the nodes
    within the maximum separation of A (B != A), as the thesis' APDL script does (Appendix A.4.1).

    A nodes are drawn with replacement (two cells may share a node, as in the thesis).
    """
    rng = np.random.default_rng(rng)
    if isinstance(count, bool) or int(count) != count or count < 1:
        raise InputError(f"cell_count must be a whole number of at least 1, got {count!r}")
    if not force_uN > 0:
        raise InputError(f"cell force must be positive (cells contract), got {force_uN * 1e3:.6g} nN")
    if len(search.hosts) < count and not search._warned:
        search._warned = True
        log.warning(
            "only %d distinct nodes can host the %d cells: cells will share attachment nodes", len(search.hosts), count
        )
    a = search.hosts[rng.integers(0, len(search.hosts), size=count)]
    return CellPairs(a=a, b=search.partners(a, rng), force_uN=np.full(count, float(force_uN)))


def default_snap_tolerance(mesh, strut_thickness_um: float) -> float:
    """Half the longest element plus the strut radius (um): the farthest from every node that a
    point on a strut's surface can lie."""
    ends = mesh.nodes[mesh.elements]
    return 0.5 * float(np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1).max()) + 0.5 * strut_thickness_um


def pairs_from_csv(
    path: str | Path, nodes: np.ndarray, default_force_uN: float, snap_tolerance_um: float = np.inf
) -> CellPairs:
    """Cells from a CSV of coordinates (:mod:`~pcslab.studies.cells.pairs_csv`), snapped to the
    nearest mesh nodes; the snap distances are kept.

    A point farther than ``snap_tolerance_um`` from every node is refused with its line
    (:class:`~pcslab.studies.cells.CellStudy` gives :func:`default_snap_tolerance` of its mesh).
    """
    from pcslab.studies.cells.pairs_csv import _lines, read_pairs_csv

    xa, xb, force_nN, line = read_pairs_csv(path)
    tree = cKDTree(nodes)
    da, a = tree.query(xa)
    db, b = tree.query(xb)
    far = np.flatnonzero(np.maximum(da, db) > snap_tolerance_um)
    if len(far):
        i = far[0]
        point = ("A", xa[i], da[i]) if da[i] > snap_tolerance_um else ("B", xb[i], db[i])
        low, high = nodes.min(axis=0), nodes.max(axis=0)
        where = (
            f"it lies outside the scaffold (box {low.round(4).tolist()} .. {high.round(4).tolist()} um)"
            if np.any(point[1] < low) or np.any(point[1] > high)
            else "it lies in a pore (give a point on a strut, or a larger snap_tolerance_um)"
        )
        raise InputError(
            f"pairs_csv {str(path)!r}: {_lines(line[far])}: point {point[0]} {point[1].round(4).tolist()} um "
            f"is {point[2]:.4g} um from the nearest node, beyond the snap tolerance "
            f"{snap_tolerance_um:.4g} um (snap_tolerance_um): {where}"
        )
    same = np.flatnonzero(a == b)
    if len(same):
        raise InputError(
            f"pairs_csv {str(path)!r}: {_lines(line[same])}: A and B snap to the same node: the cell would pull on nothing"
        )
    force = force_nN * 1e-3 if force_nN is not None else np.full(len(a), default_force_uN)
    return CellPairs(a=a, b=b, force_uN=force, snap_a_um=da, snap_b_um=db)


def pairs_to_csv(path: str | Path, pairs: CellPairs, nodes: np.ndarray) -> Path:
    """Write ``pairs`` as the CSV that :func:`pairs_from_csv` reads (exactly reproducible)."""
    import pandas as pd

    from pcslab.io.files import atomic_write_bytes
    from pcslab.studies.cells.pairs_csv import CSV_COLUMNS

    xa, xb = nodes[pairs.a], nodes[pairs.b]
    frame = pd.DataFrame(np.column_stack([xa, xb]), columns=list(CSV_COLUMNS))
    frame["force_nN"] = pairs.force_uN * 1e3
    return atomic_write_bytes(path, frame.to_csv(index=False, float_format="%.17g").encode())


def pair_loads(n_dofs: int, nodes: np.ndarray, pairs: CellPairs) -> np.ndarray:
    """Load vector ``(n_dofs,)``: at A the force ``F (B - A) / |B - A|``, at B its opposite."""
    from pcslab.fem.constraints import Loads

    if pairs.n and max(pairs.a.max(), pairs.b.max()) >= len(nodes):
        raise InputError(
            f"a cell on node {int(max(pairs.a.max(), pairs.b.max()))}, outside the model's {len(nodes)} nodes"
        )
    d = nodes[pairs.b] - nodes[pairs.a]
    pull = pairs.force_uN[:, None] * d / np.linalg.norm(d, axis=1)[:, None]  # (n, 3) at A, towards B
    return Loads().add(pairs.a, "translations", pull.ravel()).add(pairs.b, "translations", -pull.ravel()).vector(n_dofs)


def snap_pairs(nodes: np.ndarray, xa: np.ndarray, xb: np.ndarray, force_uN: np.ndarray) -> tuple[CellPairs, int]:
    """Cells given by coordinates, snapped to the nearest nodes; pairs that fall on one node are
    dropped. Returns the pairs and how many were dropped."""
    tree = cKDTree(nodes)
    da, a = tree.query(xa)
    db, b = tree.query(xb)
    keep = a != b
    return (
        CellPairs(
            a=a[keep], b=b[keep], force_uN=np.asarray(force_uN, float)[keep], snap_a_um=da[keep], snap_b_um=db[keep]
        ),
        int((~keep).sum()),
    )


def cell_spaces(cfg, lattice) -> list[CellSpace]:
    """The cell spaces of a cell-matrix config (one sphere at the scaffold centre by default)."""
    if cfg.cell_spaces:
        return [CellSpace(tuple(s.center_um), s.radius_um) for s in cfg.cell_spaces]
    centre = cfg.cell_space_center_um or tuple(0.5 * (lattice.bounds_um[0] + lattice.bounds_um[1]))
    return [CellSpace(tuple(centre), cfg.cell_space_radius_um)]


def holding_box(spaces: list[CellSpace], lattice):
    """The box holding the cell spaces, clipped to the lattice (the ``auto`` fine zone)."""
    from pcslab.mesh import BoxZone

    lo = np.min([np.subtract(s.center_um, s.radius_um) for s in spaces], axis=0)
    hi = np.max([np.add(s.center_um, s.radius_um) for s in spaces], axis=0)
    b = lattice.bounds_um
    lo, hi = np.maximum(lo, b[0]), np.minimum(hi, b[1])
    if np.any(lo > hi):
        spaces_told = ", ".join(s.describe() for s in spaces)
        raise InputError(
            f"{spaces_told} lies outside the scaffold (box {b[0].round(4).tolist()} .. {b[1].round(4).tolist()} um)"
        )
    return BoxZone(tuple(lo), tuple(hi))
