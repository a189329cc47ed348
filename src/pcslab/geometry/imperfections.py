"""Geometric imperfections of a lattice: vertices moved at random (seeded), faces kept flat."""

from __future__ import annotations

import numpy as np

from pcslab.errors import InputError
from pcslab.geometry.select import on_box_faces


def imperfect_lattice(lattice, amplitude_um: float, seed: int = 0):
    """The lattice with every vertex moved by a random vector of length up to ``amplitude_um``
    (uniform direction), so that buckling modes are triggered, not bifurcated past. A vertex on a
    bounding face moves only within it (in neither direction normal to it on an edge or corner),
    so faces, symmetry planes and plates stay flat and the specimen keeps its size."""
    if amplitude_um < 0:
        raise InputError(f"imperfection_um must not be negative, got {amplitude_um}")
    if amplitude_um == 0:
        return lattice
    rng = np.random.default_rng(seed)
    v = lattice.vertices.copy()
    on_face = on_box_faces(v, *lattice.bounds_um)
    d = rng.normal(size=v.shape)
    d *= (amplitude_um * rng.random(len(v)) / np.linalg.norm(d, axis=1))[:, None]
    d[on_face] = 0.0
    v += d
    shortest = float(lattice.strut_lengths_um.min())
    if amplitude_um > 0.25 * shortest:
        raise InputError(
            f"imperfection_um {amplitude_um} is more than a quarter of the shortest strut, "
            f"{shortest:.4g} um: give at most {0.25 * shortest:.3g} um{_foam_hint(lattice, amplitude_um)}"
        )
    return lattice.replace(vertices=v, struts=lattice.struts.copy())


def _foam_hint(lattice, amplitude_um: float) -> str:
    """For a foam, whose shortest struts its merge fraction sets: the merge_fraction that would
    allow ``amplitude_um`` (or nothing)."""
    facts = lattice.facts
    if "merge_fraction" not in facts or "mean_foam_strut_um" not in facts:
        return ""
    # the foam collapses struts shorter than merge_fraction x its mean strut (geometry.voronoi), so
    # its shortest strut is about that long, and a quarter of it must reach the amplitude
    mean = facts["mean_foam_strut_um"]
    needed = float(np.ceil(100 * 4 * amplitude_um / mean) / 100)
    if needed >= 0.5:  # merge_fraction lies in [0, 0.5)
        return ""
    return (
        f", or merge_fraction {needed:g} or more (the foam's shortest struts are about merge_fraction, now "
        f"{facts['merge_fraction']:g}, of its mean strut, {mean:.3g} um)"
    )
