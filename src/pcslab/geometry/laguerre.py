"""Periodic Laguerre foams: power diagrams of weighted seeds with a target pore-size distribution.

A Laguerre (power) cell of seed ``x_i`` with weight ``w_i`` is where ``|p - x_i|^2 - w_i`` is least
(Aurenhammer 1987; :mod:`~pcslab.geometry.power`): the weights set the cells' volumes, so a foam
can take any distribution of them, where a Voronoi foam's sizes follow from its seeds alone. The
tessellation, its periodic graph, the merging of short edges and the box cut are those of the
Voronoi foams (:func:`~pcslab.geometry.voronoi.periodic_foam`).

Pore size here is the equivalent diameter ``D = (6 V / pi)^(1/3)`` of a cell of volume ``V``. The
target distribution of ``D`` is lognormal or gamma, of mean ``M`` and SD ``S``. The foam is built in
four steps (the method of Bourne, Kok, Roper & Spanjer, Phil. Mag. 100, 2020, without their
centroid steps):

1. **Box and seeds.** The box is ``cells`` Kelvin-sized cubes of edge ``M`` per axis (the Kelvin
   cell of pore size Ps has pitch Ps and two cells per pitch^3), and holds
   ``n = round(L^3 / E[pi D^3 / 6])`` seeds, so that the mean cell volume is the target's. A
   Kelvin cell of pore size ``M`` has ``D = (3 / pi)^(1/3) M = 0.985 M``; as ``S -> 0`` the box
   holds ``6 / pi = 1.91`` seeds per ``M^3`` against Kelvin's 2, and fewer as ``S`` grows.
2. **Target diameters**, one per seed, by stratified sampling of the distribution:
   ``D_k = F^-1((k + U_k) / n)``, ``U_k`` uniform (one per stratum), which follows the target far
   more closely than ``n`` independent draws; their volumes are scaled by one factor to fill the box.
   Pores below ``SMALLEST_PORE_FRACTION`` of the mean are not drawn (the distribution is truncated
   there; only a gamma distribution of SD near the mean or above has mass there to lose).
3. **Seeds** by random sequential addition of spheres of ``EXCLUSION`` times the target radii,
   largest first (:func:`~pcslab.geometry.seeds.rsa_spheres`; they fill ``EXCLUSION^3`` of the box).
4. **Weights** by damped Newton iterations on the cell volumes ``V(w) = V*`` (Kitagawa, Merigot &
   Thibert, J. Eur. Math. Soc. 21, 2019): the Jacobian is the Laplacian of face area over twice
   the seed distance (:meth:`~pcslab.geometry.voronoi.PeriodicDual.cell_measures`), the step halved
   until every cell keeps half the smallest volume and the volume error falls. They start from
   ``w = (EXCLUSION r)^2``, whose cells hold their non-overlapping spheres (none is empty), and
   converge quadratically to ``VOLUME_RTOL``. Any positive volumes filling the box have such
   weights (semi-discrete optimal transport), so the achieved diameters are the sampled targets;
   what a box of few seeds cannot give is a heavy tail, and a foam whose mean or SD ends more than
   ``MOMENT_RTOL`` off the target is refused, saying what was achieved.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.sparse import diags
from scipy.sparse.linalg import cg

from pcslab.errors import InputError
from pcslab.geometry.lattice import MERGE_TOLERANCE, Lattice, LatticeGenerator, as_cell_counts, register_lattice
from pcslab.geometry.seeds import rsa_spheres
from pcslab.geometry.unitcells import kelvin_cell
from pcslab.geometry.voronoi import (
    MERGE_FRACTION,
    PeriodicDual,
    PeriodicFoam,
    foam_counts,
    foam_lattice,
    foam_rng,
    periodic_dual,
    periodic_foam,
)

DISTRIBUTIONS = ("lognormal", "gamma")
#: an int seed draws a Laguerre foam from the stream ``[seed, LAGUERRE_STREAM]`` (Voronoi foams: 15)
LAGUERRE_STREAM = 16
#: seeds are at least this fraction of the sum of their target radii apart (spheres filling 0.216 of
#: the box, well below random sequential addition's jamming near 0.38)
EXCLUSION = 0.6
#: Newton iterations stop when every cell's volume is this close to its target (relative): the
#: diameters to a third of it
VOLUME_RTOL = 1e-6
MAX_NEWTON_ITERATIONS = 30
#: the smallest Newton step tried before the iterations are given up
MIN_STEP = 2.0**-12
#: a foam whose pore-size mean or SD is this far off the target (relative) is refused
MOMENT_RTOL = 0.10
#: pores below this fraction of the mean are not sampled (a gamma distribution of SD >= mean has
#: its mode at 0): their cells, 1e-4 of the mean volume, would have struts of the order of the
#: merging length, and Newton's iterations take longer the smaller the smallest cell
SMALLEST_PORE_FRACTION = 0.05


def pore_size_distribution(mean_um: float, sd_um: float, kind: str = "lognormal"):
    """The ``scipy.stats`` distribution of equivalent pore diameters (um) of ``mean_um`` and ``sd_um``:
    lognormal (``sigma^2 = ln(1 + S^2 / M^2)``, ``mu = ln M - sigma^2 / 2``) or gamma (shape
    ``M^2 / S^2``, scale ``S^2 / M``)."""
    for name, value in (("pore_size_mean_um", mean_um), ("pore_size_sd_um", sd_um)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise InputError(f"{name} must be a number of um, got {value!r}")
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"{name} must be a positive number of um, got {value}")
    if kind not in DISTRIBUTIONS:
        raise InputError(f"pore_size_distribution must be one of {list(DISTRIBUTIONS)}, got {kind!r}")
    m, s = float(mean_um), float(sd_um)
    if kind == "lognormal":
        sigma2 = math.log1p((s / m) ** 2)
        return stats.lognorm(s=math.sqrt(sigma2), scale=math.exp(math.log(m) - sigma2 / 2))
    return stats.gamma(a=(m / s) ** 2, scale=s * s / m)


def target_diameters(distribution, n: int, volume_um3: float, rng, smallest_um: float = 0.0) -> np.ndarray:
    """``n`` equivalent diameters ``(n,)`` um, largest first, stratified from ``distribution`` above
    ``smallest_um`` (``D_k = F^-1(F_0 + (1 - F_0) (k + U_k) / n)``, ``F_0 = F(smallest_um)``) and
    scaled together so that their spheres' volumes sum to ``volume_um3``."""
    f0 = float(distribution.cdf(smallest_um))
    q = f0 + (1.0 - f0) * (np.arange(n) + rng.random(n)) / n
    d = np.sort(distribution.ppf(q))[::-1]
    return d * (volume_um3 / float(np.sum(math.pi / 6.0 * d**3))) ** (1.0 / 3.0)


@dataclass(frozen=True, eq=False)
class WeightFit:
    """Weights ``(C,)`` um^2 whose power cells have ``volumes_um3`` ``(C,)``; ``iterations`` Newton
    steps, the largest relative volume error before each and after the last (``errors``), whether
    that met the tolerance, and the tessellation of the weights (``dual``)."""

    weights_um2: np.ndarray
    volumes_um3: np.ndarray
    iterations: int
    errors: tuple
    converged: bool
    dual: PeriodicDual


def _solve_laplacian(J, b: np.ndarray) -> np.ndarray:
    """``J x = b`` for the grounded Laplacian ``J`` (SPD) by Jacobi-preconditioned conjugate gradients
    to scipy's relative residual, 1e-5: an inexact Newton step, whose error adds 1e-5 of the current
    one to the quadratic term (Dembo, Eisenstat & Steihaug, SIAM J. Numer. Anal. 19, 1982)."""
    x, info = cg(J, b, atol=0.0, M=diags(1.0 / J.diagonal()), maxiter=10 * J.shape[0])
    if info != 0:
        raise InputError(f"the Newton step of the Laguerre weights did not converge (conjugate gradients: {info})")
    return x


def fit_weights(
    seeds,
    size_um,
    target_volumes_um3,
    weights_um2=None,
    tolerance_um: float | None = None,
    rtol: float = VOLUME_RTOL,
    max_iterations: int = MAX_NEWTON_ITERATIONS,
) -> WeightFit:
    """Weights giving the power cells of ``seeds`` ``(C, 3)`` um in the periodic box ``size_um`` the
    volumes ``target_volumes_um3`` ``(C,)`` (summing to the box's), by damped Newton iterations from
    ``weights_um2`` (default 0, the Voronoi cells; every cell must be non-empty there).

    Each step solves ``J dw = V* - V`` (``J`` the Laplacian of the volumes' weight derivatives, one
    weight held, as weights matter up to a constant; :func:`_solve_laplacian`) and is halved until
    every cell keeps half the smallest initial or target volume and ``|V - V*|`` falls by at least
    half the step fraction (Kitagawa, Merigot & Thibert 2019, Algorithm 1).
    """
    seeds = np.asarray(seeds, float)
    size = np.broadcast_to(np.asarray(size_um, float), (3,)).copy()
    target = np.asarray(target_volumes_um3, float)
    tol = 1e-9 * float(size.max()) if tolerance_um is None else float(tolerance_um)
    w = np.zeros(len(seeds)) if weights_um2 is None else np.asarray(weights_um2, float).copy()
    dual = periodic_dual(seeds, size, tol, w)
    volumes, jacobian = dual.cell_measures()
    floor = 0.5 * min(float(volumes.min()), float(target.min()))
    if not floor > 0:
        raise InputError(f"the initial weights leave {int(np.sum(volumes <= 0))} of {len(seeds)} power cells empty")
    errors = []
    for iteration in range(max_iterations + 1):
        residual = target - volumes
        errors.append(float(np.max(np.abs(residual) / target)))
        if errors[-1] <= rtol or iteration == max_iterations:
            break
        step = np.zeros(len(w))
        step[1:] = _solve_laplacian(jacobian[1:, 1:], residual[1:])
        norm, alpha = float(np.linalg.norm(residual)), 1.0
        while alpha >= MIN_STEP:
            trial = periodic_dual(seeds, size, tol, w + alpha * step, dual.margin_um)
            trial_volumes, trial_jacobian = trial.cell_measures()
            if trial_volumes.min() >= floor and np.linalg.norm(target - trial_volumes) <= (1 - alpha / 2) * norm:
                break
            alpha /= 2
        else:
            break  # no step reduces the error: stop with the best weights so far
        w, dual, volumes, jacobian = w + alpha * step, trial, trial_volumes, trial_jacobian
    return WeightFit(
        weights_um2=w,
        volumes_um3=volumes,
        iterations=iteration,
        errors=tuple(errors),
        converged=errors[-1] <= rtol,
        dual=dual,
    )


def equivalent_diameters(volumes_um3) -> np.ndarray:
    """Diameters of the spheres of ``volumes_um3``: ``(6 V / pi)^(1/3)``."""
    return np.cbrt(6.0 / math.pi * np.asarray(volumes_um3, float))


def moments(diameters_um) -> dict:
    """Mean, SD (``n - 1``) and skewness (adjusted Fisher-Pearson) of pore diameters."""
    d = np.asarray(diameters_um, float)
    return {"mean_um": float(d.mean()), "sd_um": float(d.std(ddof=1)), "skewness": float(stats.skew(d, bias=False))}


@dataclass(frozen=True, eq=False)
class LaguerreFoam:
    """A periodic Laguerre foam and its pore sizes: the ``foam`` (seeds, weights, cells), the target
    ``distribution`` (``kind``, ``mean_um``, ``sd_um``) and each seed's ``target_diameters_um``, the
    Newton ``fit`` of the weights, the ``exclusion`` of the seeds."""

    foam: PeriodicFoam
    kind: str
    mean_um: float
    sd_um: float
    target_diameters_um: np.ndarray
    fit: WeightFit
    exclusion: float

    @property
    def distribution(self):
        return pore_size_distribution(self.mean_um, self.sd_um, self.kind)

    @property
    def pore_diameters_um(self) -> np.ndarray:
        """Equivalent diameters ``(C,)`` um of the foam's cells (exact tessellation)."""
        return equivalent_diameters(self.foam.cell_volumes_um3)

    def histogram(self, bins: int | None = None) -> dict:
        """The achieved pore diameters binned (``edges_um``, ``counts``) with the counts the target
        distribution expects in each bin (``target_counts``); ``bins`` default ``sqrt(n)`` (8-30)."""
        d, dist = self.pore_diameters_um, self.distribution
        bins = int(np.clip(round(math.sqrt(len(d))), 8, 30)) if bins is None else int(bins)
        lo, hi = min(float(d.min()), float(dist.ppf(0.001))), max(float(d.max()), float(dist.ppf(0.999)))
        counts, edges = np.histogram(d, bins=bins, range=(lo, hi))
        expected = len(d) * np.diff(dist.cdf(edges))
        return {"edges_um": edges.tolist(), "counts": counts.tolist(), "target_counts": expected.tolist()}

    def facts(self) -> dict:
        """The target and achieved pore-size moments, the histogram and the fit, for a lattice's facts."""
        achieved = moments(self.pore_diameters_um)
        skewness = float(self.distribution.stats(moments="s"))
        return {
            "pore_size_distribution": self.kind,
            "pore_size_mean_um": self.mean_um,
            "pore_size_sd_um": self.sd_um,
            "pore_size_skewness": skewness,
            "pore_diameter_mean_um": achieved["mean_um"],
            "pore_diameter_sd_um": achieved["sd_um"],
            "pore_diameter_skewness": achieved["skewness"],
            "pore_diameter_histogram": self.histogram(),
            "empty_cells": len(self.foam.seeds) - self.foam.n_cells,
            "weight_iterations": self.fit.iterations,
            "cell_volume_error_max": self.fit.errors[-1],
            "exclusion": self.exclusion,
        }


def laguerre_foam(
    pore_size_mean_um: float = 110.0,
    pore_size_sd_um: float = 30.0,
    distribution: str = "lognormal",
    cells=3,
    seed=0,
    merge_fraction: float = MERGE_FRACTION,
    exclusion: float = EXCLUSION,
) -> LaguerreFoam:
    """A periodic Laguerre foam of ``cells`` (one int or three) Kelvin-sized cells per axis whose
    equivalent pore diameters follow ``distribution`` (``"lognormal"`` or ``"gamma"``) of mean
    ``pore_size_mean_um`` and SD ``pore_size_sd_um`` (method: module docstring; ``seed`` an int or
    a numpy Generator). Refused where the achieved mean or SD is more than ``MOMENT_RTOL`` off."""
    dist = pore_size_distribution(pore_size_mean_um, pore_size_sd_um, distribution)
    mean, sd = float(pore_size_mean_um), float(pore_size_sd_um)
    counts = as_cell_counts(cells)
    if min(counts) < 2:
        raise InputError(f"a Laguerre foam needs at least 2 cells per axis, got {list(counts)}: its period is its box")
    if not 0.0 < exclusion < 1.0:
        raise InputError(f"exclusion must lie in (0, 1) of the sum of the target radii, got {exclusion}")
    pitch = float(kelvin_cell(mean).pitch[0])
    size = np.asarray(counts, float) * pitch
    volume = float(np.prod(size))
    seeds_in_box = volume / (math.pi / 6.0 * float(dist.moment(3)))
    what = f"{distribution} pore sizes of mean {mean:.4g} um and SD {sd:.4g} um"
    if seeds_in_box < 2:
        raise InputError(
            f"{what} have a mean cell volume of {volume / seeds_in_box:.4g} um^3: a box of "
            f"{list(counts)} cells holds {seeds_in_box:.3g} of them; give more cells per axis or a "
            "smaller SD"
        )
    n = round(seeds_in_box)
    rng = foam_rng(seed, LAGUERRE_STREAM)
    diameters = target_diameters(dist, n, volume, rng, SMALLEST_PORE_FRACTION * mean)
    radii = 0.5 * diameters
    seeds = rsa_spheres(exclusion * radii, size, rng)
    tol = MERGE_TOLERANCE * pitch
    fit = fit_weights(seeds, size, math.pi / 6.0 * diameters**3, (exclusion * radii) ** 2, tolerance_um=tol)
    foam = periodic_foam(seeds, size, fit.weights_um2, merge_fraction, tolerance_um=tol, dual=fit.dual)
    result = LaguerreFoam(
        foam=foam,
        kind=distribution,
        mean_um=mean,
        sd_um=sd,
        target_diameters_um=diameters,
        fit=fit,
        exclusion=float(exclusion),
    )
    achieved = moments(result.pore_diameters_um)
    line = (
        f"the Laguerre foam of {n} seeds in {list(counts)} cells has equivalent pore diameters of mean "
        f"{achieved['mean_um']:.4g} um and SD {achieved['sd_um']:.4g} um"
    )
    if not fit.converged:
        raise InputError(
            f"{what}: the cell volumes stayed {fit.errors[-1]:.2g} (relative) off their targets after "
            f"{fit.iterations} Newton iterations; {line}"
        )
    off = max(abs(achieved["mean_um"] - mean) / mean, abs(achieved["sd_um"] - sd) / sd)
    if off > MOMENT_RTOL:
        raise InputError(
            f"{what} cannot be achieved: {line}, {off:.0%} off (more than {MOMENT_RTOL:.0%}); give "
            "more cells per axis or a smaller SD"
        )
    return result


def laguerre_lattice(
    pore_size_mean_um: float = 110.0,
    pore_size_sd_um: float = 30.0,
    distribution: str = "lognormal",
    cells=3,
    seed=0,
    merge_fraction: float = MERGE_FRACTION,
    exclusion: float = EXCLUSION,
) -> Lattice:
    """The lattice of :func:`laguerre_foam` (its box cut, its period the box), its nominal pore size
    the target mean; ``facts`` give the target and achieved pore-size moments and histogram."""
    lag = laguerre_foam(pore_size_mean_um, pore_size_sd_um, distribution, cells, seed, merge_fraction, exclusion)
    facts = {
        "seeds": len(lag.foam.seeds),
        "cells": list(as_cell_counts(cells)),
        "merge_fraction": merge_fraction,
        **lag.facts(),
    }
    return foam_lattice(lag.foam, "laguerre", lag.mean_um, facts, seed)


def _check_config(cfg) -> None:
    from pcslab.geometry.voronoi import check_foam_config

    check_foam_config(cfg, "laguerre", "pore_size_mean_um")
    if cfg.pore_size_um != type(cfg).model_fields["pore_size_um"].default:
        raise ValueError(
            f"pore_size_um ({cfg.pore_size_um}) sizes the other cells; cell 'laguerre' takes "
            "pore_size_mean_um and pore_size_sd_um"
        )


def _from_config(cfg) -> Lattice:
    fraction = MERGE_FRACTION if cfg.merge_fraction is None else cfg.merge_fraction
    return laguerre_lattice(
        cfg.pore_size_mean_um,
        cfg.pore_size_sd_um,
        cfg.pore_size_distribution or "lognormal",
        cfg.cells,
        seed=cfg.seed,
        merge_fraction=fraction,
    )


register_lattice(
    "laguerre",
    LatticeGenerator(
        build=_from_config,
        pitch=lambda pore_size_um, aspect_ratio=1.0: kelvin_cell(pore_size_um).pitch,
        counts=foam_counts,
        keys=("pore_size_mean_um", "pore_size_sd_um", "pore_size_distribution", "merge_fraction"),
        required=("pore_size_mean_um", "pore_size_sd_um"),
        check=_check_config,
        size_key="pore_size_mean_um",
    ),
)
