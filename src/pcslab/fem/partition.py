"""Which MPI rank owns which nodes: slabs across the model's longest axis.

A slab partition keeps a rank's rows together and its boundary with its neighbours one plane
(the lattice's struts are short), so the rows a rank assembles need few values of another's. The
cuts are quantiles of the lattice vertices' coordinates, which are always solved for; strut
interior nodes go with the slab they lie in.
"""

from __future__ import annotations

import numpy as np


def slab_owners(points: np.ndarray, balance: np.ndarray, parts: int) -> np.ndarray:
    """Owner ``0..parts-1`` of each of ``points (n, 3)``, slabs across their longest extent with
    about equal numbers of the points marked in ``balance (n,)`` (bool) in each."""
    if parts <= 1 or not len(points):
        return np.zeros(len(points), dtype=np.int64)
    axis = int(np.argmax(np.ptp(points, axis=0)))
    x = points[:, axis]
    cuts = np.quantile(x[balance], np.arange(1, parts) / parts)
    return np.searchsorted(cuts, x, side="right")


def ownership_order(owner: np.ndarray, parts: int) -> tuple[np.ndarray, np.ndarray]:
    """The nodes ordered rank by rank (their order kept within a rank) and the first node of each
    rank's range, ``(parts + 1,)``: node ``order[i]`` is global node ``i``."""
    order = np.argsort(owner, kind="stable")
    starts = np.concatenate([[0], np.cumsum(np.bincount(owner, minlength=parts))])
    return order, starts
