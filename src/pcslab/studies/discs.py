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

Stress is the plate force over the nominal area pi D^2 / 4 (a quarter of it for the 1/8 model),
strain the plate displacement over the thickness modelled (Eq. 2.4-2.5).
"""

from __future__ import annotations

import numpy as np

from pcslab.errors import InputError
from pcslab.fem.symmetry import plane_nodes, symmetry_section_factor
from pcslab.geometry.cylinder import cut_cylinder
from pcslab.geometry.lattice import one_period, repeat
from pcslab.mesh import mesh_lattice
from pcslab.model.model import Model

DISC_SPECIMENS = ("disc", "disc-full")


def disc_cell_counts(pitch_um, axis: int, diameter_um: float, thickness_um: float, whole: bool) -> tuple:
    """Periods per axis of the box the disc (or its 1/8) is cut from, refusing a disc too thin
    or too narrow for its cells."""
    pitch = np.asarray(pitch_um, float)
    lateral = [b for b in range(3) if b != axis]
    if thickness_um < pitch[axis] * (1 - 1e-9):
        raise InputError(f"a disc {thickness_um:g} um thick is thinner than one cell ({pitch[axis]:g} um)")
    if diameter_um < 3 * pitch[lateral].max() * (1 - 1e-9):
        raise InputError(f"a disc {diameter_um:g} um across is narrower than three cells "
                         f"({3 * pitch[lateral].max():g} um)")
    radius = 0.5 * diameter_um
    counts = [0, 0, 0]
    for b in lateral:
        half = int(np.ceil(radius / pitch[b] - 1e-9))
        counts[b] = 2 * half if whole else half
    if whole:
        counts[axis] = max(1, int(round(thickness_um / pitch[axis])))
    else:
        counts[axis] = int(round(thickness_um / (2 * pitch[axis])))
        if counts[axis] < 1:
            raise InputError(f"the 1/8 disc model needs a disc at least two cells thick (its mid-plane on a cell "
                             f"face), got {thickness_um:g} um with cells of {pitch[axis]:g} um; use specimen "
                             "'disc-full'")
    return tuple(counts)


def disc_specimen(model: Model, diameter_um: float, thickness_um: float, axis: str = "y", whole: bool = False):
    """The disc (``whole``) or its 1/8 model, of ``model``'s periodic lattice, section, material
    and strut divisions, with its plates and symmetry planes (a
    :class:`~pcslab.studies.specimens.Specimen`; ``facts`` has the disc's dimensions and what the
    cut removed)."""
    from pcslab.geometry.select import AXES
    from pcslab.studies.specimens import Specimen

    lat = model.mesh.lattice
    if not lat.periodic:
        raise InputError(f"a disc is cut from a periodic lattice; the {lat.cell} lattice has no period")
    period = one_period(lat)
    a = AXES[axis]
    pitch = np.diag(period.period_um)
    counts = disc_cell_counts(pitch, a, diameter_um, thickness_um, whole)
    box = repeat(period, counts)
    lo, hi = box.box_um
    centre = 0.5 * (lo + hi) if whole else lo
    planes = [] if whole else [(k, float(lo[k])) for k in range(3)]
    cut, removed = cut_cylinder(box, centre, a, 0.5 * diameter_um, planes)
    mesh = mesh_lattice(cut, int(model.mesh.strut_divisions.max()))
    named = [("xyz"[k], v) for k, v in planes]
    factor = symmetry_section_factor(mesh, named) if named else None
    disc = model.with_(mesh=mesh, section_factor=factor)
    area = np.pi * diameter_um ** 2 / 4 * (1.0 if whole else 0.25)
    height = float(hi[a] - lo[a])
    facts = {"diameter_mm": diameter_um / 1000, "thickness_mm": (height if whole else 2 * height) / 1000,
             "thickness_requested_mm": thickness_um / 1000, "disc_cells_in_box": list(counts),
             "vertices": cut.n_vertices, "struts": cut.n_struts, **removed.summary()}
    symmetry = [(name, value, plane_nodes(mesh, name, value)) for name, value in named]
    return Specimen(model=disc, kind="disc-full" if whole else "disc", axis=a, top=plane_nodes(mesh, axis, hi[a]),
                    bottom=plane_nodes(mesh, axis, lo[a]), height_um=height, area_um2=float(area),
                    symmetry=symmetry, facts=facts)
