"""Disc specimens: the lattice cut to a cylinder, as Harley et al. (2007a) compressed them.

A disc of diameter D and thickness H is built from the periodic lattice of a model: its period
repeated over the disc's box, the struts within D/2 of the axis kept whole, dangling struts and
islands removed (:func:`~pcslab.geometry.cylinder.cut_cylinder`). The plates are the disc's flat
faces, normal to ``axis``; its thickness is a whole number of periods (what the lattice allows
a flat face at), the one nearest H.

* ``disc`` (default): the 1/8 model, the quadrant of the upper half cut by two vertical
  symmetry planes through the axis and by the mid-plane, as the ``eighth`` box specimen; struts
  in a symmetry plane carry half their section. Its thickness is an even number of periods (the
  mid-plane on a cell face) and it is built directly, never the whole disc.
* ``disc-full``: the whole disc.

A foam (a Voronoi or Laguerre foam, whose period is its whole box) is not repeated: it is
generated over the disc's box itself (the cells per axis of :func:`disc_cell_counts`, so nothing
repeats inside the disc), and the cylinder cut from it. Its flat faces are the box's, where the
box cut the foam's struts (as in the ``full`` specimen of a foam). Such a cut point (a vertex on a
face of the box joined to one strut of the box: :func:`box_cut_points`) is the plate's hold on
its strut, so on a plate it is held, not dangling; a strut the box cut at a lateral face is not
whole and is dropped (it lies at or beyond the radius anyway). A vertex of the lattice itself that
the cylinder cut leaves with one strut is dangling, on a plate too, as in a tiling's discs; a
tiling has no cut points (its vertices on the box's faces join three struts), so with A = 1 a
Voronoi foam's disc is the Kelvin disc. Only the whole disc is built: the 1/8 model needs a lattice
that is its own mirror image in the disc's mid-planes, which a foam is not. The foam is periodic
across its box, so its top and bottom faces are cut through the same struts (their cut points
match under the period), which a disc cut from a larger block would not be.

Stress is the plate force over the nominal area pi D^2 / 4 (a quarter of it for the 1/8 model),
strain the plate displacement over the thickness modelled (Eq. 2.4-2.5).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pcslab.errors import InputError
from pcslab.fem.symmetry import plane_nodes, symmetry_section_factor
from pcslab.geometry.cylinder import cut_cylinder
from pcslab.geometry.lattice import LATTICE_GENERATORS, one_period, repeat
from pcslab.mesh import mesh_lattice
from pcslab.model.model import Model

DISC_SPECIMENS = ("disc", "disc-full")


def disc_cell_counts(
    pitch_um, axis: int, diameter_um: float, thickness_um: float, whole: bool, foam: bool = False
) -> tuple:
    """Periods per axis of the box the disc (or its 1/8) is cut from, refusing a disc too thin
    or too narrow for its cells (a ``foam``'s: at least two cells thick, its box being its period)."""
    pitch = np.asarray(pitch_um, float)
    lateral = [b for b in range(3) if b != axis]
    if thickness_um < pitch[axis] * (1 - 1e-9):
        raise InputError(f"a disc {thickness_um:g} um thick is thinner than one cell ({pitch[axis]:g} um)")
    if diameter_um < 3 * pitch[lateral].max() * (1 - 1e-9):
        raise InputError(
            f"a disc {diameter_um:g} um across is narrower than three cells ({3 * pitch[lateral].max():g} um)"
        )
    radius = 0.5 * diameter_um
    counts = [0, 0, 0]
    for b in lateral:
        half = int(np.ceil(radius / pitch[b] - 1e-9))
        counts[b] = 2 * half if whole else half
    if whole:
        counts[axis] = max(1, round(thickness_um / pitch[axis]))
        if foam and counts[axis] < 2:
            raise InputError(
                f"a foam disc must be at least two cells thick (the foam's box is its period: one cell "
                f"would repeat itself between the plates); {thickness_um:g} um is "
                f"{thickness_um / pitch[axis]:.3g} cells of {pitch[axis]:g} um"
            )
    else:
        counts[axis] = round(thickness_um / (2 * pitch[axis]))
        if counts[axis] < 1:
            raise InputError(
                f"the 1/8 disc model needs a disc at least two cells thick (its mid-plane on a cell "
                f"face), got {thickness_um:g} um with cells of {pitch[axis]:g} um; use specimen "
                "'disc-full'"
            )
    return tuple(counts)


def disc_specimen(model: Model, diameter_um: float, thickness_um: float, axis: str = "y", whole: bool = False):
    """The disc (``whole``) or its 1/8 model, of ``model``'s periodic lattice, section, material
    and strut divisions, with its plates and symmetry planes (a
    :class:`~pcslab.studies.specimens.Specimen`; ``facts`` has the disc's dimensions and what the
    cut removed)."""
    from pcslab.geometry.select import axis_index
    from pcslab.studies.specimens import Specimen

    lat = model.mesh.lattice
    a = axis_index(axis)
    cut, removed, counts, (lo, hi), planes = cut_disc(lat, a, diameter_um, thickness_um, whole)
    mesh = mesh_lattice(cut, int(model.mesh.strut_divisions.max()))
    named = [("xyz"[k], v) for k, v in planes]
    factor = symmetry_section_factor(mesh, named) if named else None
    disc = model.with_(mesh=mesh, section_factor=factor)
    area = np.pi * diameter_um**2 / 4 * (1.0 if whole else 0.25)
    height = float(hi[a] - lo[a])
    facts = {
        "diameter_mm": diameter_um / 1000,
        "thickness_mm": (height if whole else 2 * height) / 1000,
        "thickness_requested_mm": thickness_um / 1000,
        "disc_cells_in_box": list(counts),
        "vertices": cut.n_vertices,
        "struts": cut.n_struts,
        **removed.summary(),
    }
    if is_foam(lat):
        facts["foam_cells_in_box"] = counts[0] * counts[1] * counts[2]
    symmetry = [(name, value, plane_nodes(mesh, name, value)) for name, value in named]
    return Specimen(
        model=disc,
        kind="disc-full" if whole else "disc",
        axis=a,
        top=plane_nodes(mesh, axis, hi[a]),
        bottom=plane_nodes(mesh, axis, lo[a]),
        height_um=height,
        area_um2=float(area),
        symmetry=symmetry,
        facts=facts,
    )


def cut_disc(lat, axis: int, diameter_um: float, thickness_um: float, whole: bool = True):
    """The disc (``whole``) or its 1/8 corner cut from the periodic lattice ``lat`` (module doc):
    the cut lattice, what the cut removed, the periods (or foam cells) per axis of the box it was
    cut from, that box ``(lo, hi)`` and the symmetry planes ``[(axis, value)]`` of a 1/8 model."""
    if not lat.periodic:
        raise InputError(f"a disc is cut from a periodic lattice; the {lat.cell} lattice has no period")
    if is_foam(lat):
        if not whole:
            raise InputError(
                f"specimen 'disc' (the 1/8 model) needs a lattice that is its own mirror image in the "
                f"disc's mid-planes; this {lat.cell} foam is not: use specimen 'disc-full'"
            )
        box, counts, lateral_pieces = foam_disc_box(lat, axis, diameter_um, thickness_um)
    else:
        period = one_period(lat)
        counts = disc_cell_counts(np.diag(period.period_um), axis, diameter_um, thickness_um, whole)
        box, lateral_pieces = repeat(period, counts), None
    lo, hi = box.box_um
    centre = 0.5 * (lo + hi) if whole else lo
    planes = [] if whole else [(k, float(lo[k])) for k in range(3)]
    held = box_cut_points(box, [axis]) if lateral_pieces is not None else None
    cut, removed = cut_cylinder(box, centre, axis, 0.5 * diameter_um, planes, held)
    if lateral_pieces:
        removed = replace(removed, struts_outside=removed.struts_outside + lateral_pieces)
    return cut, removed, counts, (lo, hi), planes


def is_foam(lat) -> bool:
    """A lattice whose period is its whole box (a registered generator's foam), not one period of a
    tiling repeated."""
    return lat.cell in LATTICE_GENERATORS


def foam_cells(lat) -> np.ndarray:
    """The nominal cells per axis of a foam's box (its generator's count)."""
    return np.asarray(lat.facts.get("cells", lat.cells), int)


def foam_disc_box(lat, axis: int, diameter_um: float, thickness_um: float):
    """The box a foam disc is cut from: the foam ``lat`` itself, which must have been generated over
    the disc's box (:func:`disc_cell_counts`: as many cells along ``axis``, at least as many
    across), without the pieces of struts its box cut at the lateral faces; returns the box, the
    counts and how many pieces were dropped."""
    cells = foam_cells(lat)
    pitch = lat.size_um / cells
    counts = disc_cell_counts(pitch, axis, diameter_um, thickness_um, whole=True, foam=True)
    lateral = [b for b in range(3) if b != axis]
    if cells[axis] != counts[axis] or any(cells[b] < counts[b] for b in lateral):
        raise InputError(
            f"a {diameter_um:g} x {thickness_um:g} um disc is cut from a foam generated over its box, "
            f"{list(counts)} cells; this {lat.cell} foam has {cells.tolist()}: generate it with cells "
            f"{list(counts)} (the command line does)"
        )
    pieces = box_cut_points(lat, lateral)[lat.struts].any(axis=1)
    return lat.with_struts(~pieces), tuple(int(n) for n in counts), int(pieces.sum())


def box_cut_points(lat, axes) -> np.ndarray:
    """Mask ``(n_vertices,)`` of the points where the box of ``lat`` cut a strut at a face normal to
    one of ``axes``: vertices on such a face joined to one strut only (a foam's box cut,
    :func:`~pcslab.geometry.voronoi.cut_box`; a tiling's vertices on its faces join three)."""
    lo, hi = lat.box_um
    tol = lat.merge_tolerance_um
    v = lat.vertices[:, axes]
    on_face = ((np.abs(v - lo[axes]) <= tol) | (np.abs(v - hi[axes]) <= tol)).any(axis=1)
    return on_face & (np.bincount(lat.struts.ravel(), minlength=lat.n_vertices) == 1)
