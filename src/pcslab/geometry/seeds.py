"""Seeds of periodic foams: body-centred cubic points and random sequential addition (RSA).

The regularity ``A`` of Zhu, Hobdell & Windle (2000) sets how far apart the seeds of a Voronoi
foam must be: at least ``A d0``, with ``d0`` the nearest-neighbour distance of the body-centred
cubic (BCC) packing of as many seeds in the same box. ``A = 0`` is a Poisson process, ``A = 1``
the BCC packing itself (the only arrangement that far apart, placed here directly), whose Voronoi
cells are Kelvin's truncated octahedra.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from pcslab.errors import InputError

#: candidates drawn per seed before random sequential addition gives up
RSA_TRIES_PER_SEED = 2000
#: RSA of hard spheres jams at a packing fraction of about 0.38 (Torquato, Uche & Stillinger,
#: Phys. Rev. E 74, 2006: 0.3841); spheres of diameter A d0 fill 0.68 A^3 of the BCC box, so
#: addition stalls near A = (0.384 / 0.680)^(1/3) = 0.83
RSA_JAMMING_FRACTION = 0.3841
BCC_PACKING_FRACTION = math.pi * math.sqrt(3.0) / 8.0


def bcc_seeds(cells, pitch_um) -> np.ndarray:
    """The BCC points of ``cells`` ``(nx, ny, nz)`` cubes of edge ``pitch_um``: the cubes' corners
    and centres, ``(2 nx ny nz, 3)`` um, every point once in the periodic box."""
    counts = np.asarray(cells, dtype=np.int64)
    pitch = np.broadcast_to(np.asarray(pitch_um, float), (3,))
    grid = np.stack(np.meshgrid(*[np.arange(n) for n in counts], indexing="ij"), axis=-1).reshape(-1, 3)
    return np.concatenate([grid, grid + 0.5]) * pitch


def bcc_nearest_distance_um(n_seeds: int, volume_um3: float) -> float:
    """Nearest-neighbour distance of the BCC packing of ``n_seeds`` in ``volume_um3``: with the
    cube edge ``a = (2 V / n)^(1/3)`` (two points per cube), ``d0 = a sqrt(3) / 2``."""
    return math.sqrt(3.0) / 2.0 * (2.0 * volume_um3 / n_seeds) ** (1.0 / 3.0)


def check_regularity(regularity: float) -> float:
    """``A`` as a float in [0, 1], or an :class:`InputError` naming it."""
    if isinstance(regularity, bool) or not isinstance(regularity, (int, float, np.integer, np.floating)):
        raise InputError(f"regularity must be a number in [0, 1], got {regularity!r}")
    a = float(regularity)
    if not (0.0 <= a <= 1.0):
        raise InputError(f"regularity must lie in [0, 1] (0: Poisson seeds, 1: BCC, the Kelvin lattice), got {a}")
    return a


def as_rng(seed) -> np.random.Generator:
    """A numpy Generator from ``seed`` (an int, a SeedSequence or a Generator, used as it is)."""
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def _first_come(candidates: np.ndarray, size_um: np.ndarray, min_distance_um: float) -> np.ndarray:
    """Which of ``candidates`` (in order) sequential addition keeps among themselves: each one
    unless an earlier kept one lies closer than ``min_distance_um`` (periodically)."""
    pairs = cKDTree(candidates, boxsize=size_um).query_pairs(min_distance_um, output_type="ndarray")
    return _first_come_of(len(candidates), pairs)


def _first_come_of(n: int, pairs: np.ndarray) -> np.ndarray:
    """Which of ``n`` candidates (in order) sequential addition keeps, ``pairs`` ``(m, 2)`` being those
    in conflict: each one unless an earlier kept one conflicts with it."""
    keep = np.ones(n, dtype=bool)
    if not len(pairs):
        return keep
    pairs = np.sort(pairs, axis=1)  # (earlier, later)
    undecided = np.zeros(n, dtype=bool)
    undecided[pairs[:, 1]] = True
    # a candidate with no undecided earlier rival is decided: kept unless a kept rival precedes it
    while undecided.any():
        live = pairs[undecided[pairs[:, 1]]]
        blocked = np.zeros(n, dtype=bool)
        blocked[live[undecided[live[:, 0]], 1]] = True  # an earlier rival still undecided
        ready = undecided & ~blocked
        lost = np.zeros(n, dtype=bool)
        lost[live[keep[live[:, 0]] & ~undecided[live[:, 0]], 1]] = True
        keep[ready & lost] = False
        undecided[ready] = False
    return keep


def rsa_seeds(n_seeds: int, size_um, min_distance_um: float, rng=None, max_tries: int | None = None) -> np.ndarray:
    """``n_seeds`` points in the periodic box ``[0, size_um)`` by random sequential addition:
    uniform candidates, each kept if no kept point lies within ``min_distance_um`` (the
    minimum image); ``(n_seeds, 3)`` um.

    Candidates are drawn and tested in batches (a periodic KD-tree of the kept points, then the
    batch's own conflicts in drawing order), which keeps exactly the points that one-by-one
    addition of the same candidate stream would. At most ``max_tries`` candidates (default
    ``RSA_TRIES_PER_SEED`` per seed) are drawn; a box that jams first is refused.
    """
    rng = as_rng(rng)
    size = np.broadcast_to(np.asarray(size_um, float), (3,)).copy()
    n = int(n_seeds)
    limit = RSA_TRIES_PER_SEED * n if max_tries is None else int(max_tries)
    kept = np.empty((0, 3))
    tries, batch = 0, 256
    while len(kept) < n and tries < limit:
        candidates = rng.random((min(batch, limit - tries), 3)) * size
        tries += len(candidates)
        drawn = len(candidates)
        if len(kept) and min_distance_um > 0:
            d, _ = cKDTree(kept, boxsize=size).query(candidates, distance_upper_bound=min_distance_um)
            candidates = candidates[~(d < min_distance_um)]
        if len(candidates) > 1 and min_distance_um > 0:
            candidates = candidates[_first_come(candidates, size, min_distance_um)]
        kept = np.concatenate([kept, candidates[: n - len(kept)]])
        rate = max(len(candidates) / drawn, 1e-6)
        batch = int(np.clip(2 * (n - len(kept)) / rate, 256, 2**17))
    if len(kept) < n:
        fraction = n * math.pi / 6 * min_distance_um**3 / float(np.prod(size))
        raise InputError(
            f"random sequential addition placed {len(kept)} of {n} seeds {min_distance_um:.4g} um apart "
            f"in {tries:,} tries (spheres filling {fraction:.3f} of the box; addition jams near "
            f"{RSA_JAMMING_FRACTION}, regularity about "
            f"{(RSA_JAMMING_FRACTION / BCC_PACKING_FRACTION) ** (1 / 3):.2f}); use a lower regularity, "
            "or 1 for the BCC seeds"
        )
    return kept


#: one batch of :func:`rsa_spheres` draws candidates for the next seeds in order, at most this many
#: and only those of radius above ``RSA_BATCH_RADII`` of the first one's (so that large spheres are
#: placed before the smaller ones that would fill their holes), up to this many candidates per seed
RSA_BATCH_SEEDS, RSA_BATCH_RADII, RSA_CANDIDATES_PER_SEED = 64, 0.9, 64


def _overlaps(a: np.ndarray, ra: np.ndarray, b: np.ndarray, rb: np.ndarray, size: np.ndarray) -> np.ndarray:
    """Pairs ``(i, j)`` of spheres ``a[i]`` and ``b[j]`` (radii ``ra``, ``rb``) closer than
    ``ra[i] + rb[j]`` in the periodic box."""
    m = cKDTree(a, boxsize=size).sparse_distance_matrix(
        cKDTree(b, boxsize=size), float(ra.max() + rb.max()), output_type="ndarray"
    )
    hit = m["v"] < ra[m["i"]] + rb[m["j"]]
    return np.column_stack([m["i"][hit], m["j"][hit]])


def rsa_spheres(radii_um, size_um, rng=None, max_tries: int | None = None) -> np.ndarray:
    """Centres ``(n, 3)`` um of spheres of ``radii_um`` ``(n,)`` placed by random sequential addition
    in the periodic box ``[0, size_um)``, in the order given (largest first packs best): a uniform
    candidate is kept if its sphere overlaps no kept one (minimum image).

    Candidates are drawn in batches for the next seeds to place (``RSA_BATCH_SEEDS`` at most, of
    radii within ``RSA_BATCH_RADII`` of the first; as many candidates per seed as the acceptance
    rate asks, up to ``RSA_CANDIDATES_PER_SEED``) and tested against the kept spheres, then among
    themselves in drawing order; each seed takes its first kept candidate and a seed with none
    draws again. At most ``max_tries`` candidates (default
    ``RSA_TRIES_PER_SEED`` per seed) are drawn; a box that jams first is refused.
    """
    rng = as_rng(rng)
    r = np.asarray(radii_um, float)
    size = np.broadcast_to(np.asarray(size_um, float), (3,)).copy()
    n = len(r)
    limit = RSA_TRIES_PER_SEED * n if max_tries is None else int(max_tries)
    centres = np.zeros((n, 3))
    placed = np.zeros(n, dtype=bool)
    pending = np.arange(n)
    tries, per_seed = 0, 1
    while len(pending) and tries < limit:
        head = pending[:RSA_BATCH_SEEDS]
        head = head[r[head] >= RSA_BATCH_RADII * r[head[0]]]
        seeds = np.repeat(head, per_seed)[: limit - tries]
        candidates = rng.random((len(seeds), 3)) * size
        tries += len(seeds)
        ok = np.ones(len(seeds), dtype=bool)
        if placed.any():
            kept = np.flatnonzero(placed)
            ok[_overlaps(candidates, r[seeds], centres[kept], r[kept], size)[:, 0]] = False
        live = np.flatnonzero(ok)
        if len(live) > 1:
            pairs = _overlaps(candidates[live], r[seeds[live]], candidates[live], r[seeds[live]], size)
            ok[live[~_first_come_of(len(live), pairs[pairs[:, 0] < pairs[:, 1]])]] = False
        live = np.flatnonzero(ok)
        first = live[np.unique(seeds[live], return_index=True)[1]]  # each seed's first kept candidate
        centres[seeds[first]] = candidates[first]
        placed[seeds[first]] = True
        pending = pending[~placed[pending]]
        per_seed = int(np.clip(round(len(seeds) / max(len(first), 1)), 1, RSA_CANDIDATES_PER_SEED))
    if len(pending):
        fraction = float(np.sum(4.0 / 3.0 * math.pi * r**3)) / float(np.prod(size))
        raise InputError(
            f"random sequential addition placed {n - len(pending)} of {n} spheres (radii "
            f"{r.min():.4g}-{r.max():.4g} um, filling {fraction:.3f} of the box) in {tries:,} tries"
        )
    return centres


def regular_seeds(cells, pitch_um, regularity: float, rng=None) -> np.ndarray:
    """The ``2 nx ny nz`` seeds of a foam of ``cells`` Kelvin-sized cubes of edge ``pitch_um`` with
    regularity ``A``: the BCC points for ``A = 1``, else random sequential addition with the
    minimum distance ``A d0`` (Zhu, Hobdell & Windle 2000)."""
    a = check_regularity(regularity)
    counts = np.asarray(cells, dtype=np.int64)
    pitch = np.broadcast_to(np.asarray(pitch_um, float), (3,))
    if a == 1.0:
        return bcc_seeds(counts, pitch)
    size = counts * pitch
    n = 2 * int(np.prod(counts))
    d0 = bcc_nearest_distance_um(n, float(np.prod(size)))
    return rsa_seeds(n, size, a * d0, rng)
