"""Compression specimens and their plates: what is compressed, and how the plates hold it.

Specimens: the ``full`` lattice, or its ``eighth`` (the 1/8 corner, thesis Fig. 2.6-2.7: the
upper corner, cut by the three mid-planes, which become symmetry planes), or a disc cut from it
(``disc``, its 1/8 model, and ``disc-full``: :mod:`pcslab.studies.discs`). Plates on the faces
normal to ``axis``:

* ``rough``: every node on the plate plane (strut-interior nodes of struts lying in it too) moves
  with the plate along the axis and not at all laterally;
* ``frictionless``: those nodes move with the plate along the axis only; in the full specimen
  two bottom nodes are pinned laterally just enough to stop rigid sliding and spinning (they
  carry no force, the specimen being symmetric);
* ``friction``: those nodes move with the plate along the axis and stick or slip in its plane by
  Coulomb's law (linear analyses, :mod:`pcslab.fem.friction`): the frictionless supports here,
  the friction solved on them.

The top plate moves down (towards the bottom); the bottom is the other plate (full specimen) or
the mid-plane of symmetry (eighth). In large strain (:func:`plate_contacts`) every other node is
kept from passing a plate's plane by a penalty contact: on a rough plate a node that touches it
sticks there, on a frictionless plate it slides; either way it may leave the plate again.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pcslab.errors import InputError
from pcslab.fem.constraints import Constraints
from pcslab.fem.dofs import nodal_translations
from pcslab.fem.symmetry import plane_nodes, symmetry_section_factor
from pcslab.geometry.imperfections import imperfect_lattice
from pcslab.geometry.lattice import crop, largest_part, mirror_symmetric
from pcslab.geometry.select import axis_index
from pcslab.mesh import mesh_lattice
from pcslab.mesh.imperfections import bowed_mesh
from pcslab.model.model import Model

SPECIMENS = ("full", "eighth", "periodic", "disc", "disc-full")
PLATES = ("rough", "frictionless", "friction")


@dataclass(frozen=True, eq=False)
class Specimen:
    """The model actually compressed, with its plate and support node sets."""

    model: Model
    kind: str
    axis: int
    top: np.ndarray
    bottom: np.ndarray
    height_um: float
    area_um2: float
    symmetry: list = field(default_factory=list)  # (axis name, plane value, nodes)
    facts: dict = field(default_factory=dict)  # what the summary reports of it (a disc's dimensions)

    @property
    def bottom_plate(self) -> bool:
        """A plate below too (else the bottom is a mid-plane of symmetry)."""
        return all(name != "xyz"[self.axis] for name, _, _ in self.symmetry)

    def plate_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """The nodes on the plates and the sign that turns their reaction along the axis into the
        compressive normal force (-1 under the top plate, +1 on the bottom one)."""
        if not self.bottom_plate:
            return self.top, -np.ones(len(self.top))
        return np.concatenate([self.top, self.bottom]), np.concatenate(
            [-np.ones(len(self.top)), np.ones(len(self.bottom))]
        )


def _lateral(axis: int) -> list[int]:
    return [b for b in range(3) if b != axis]


def _perturbed(model: Model, lattice, imperfection_um: float, seed: int):
    """``model``'s mesh rebuilt on ``lattice`` with its vertices perturbed and its struts bowed,
    both by up to ``imperfection_um`` (``imperfect_lattice``, ``bowed_mesh``; seeded)."""
    lat = imperfect_lattice(lattice, imperfection_um, seed)
    mesh = mesh_lattice(lat, int(model.mesh.strut_divisions.max()))
    return bowed_mesh(mesh, imperfection_um, np.random.default_rng([seed, 1]))


def full_specimen(model: Model, axis: str = "y", imperfection_um: float = 0.0, seed: int = 0) -> Specimen:
    """The whole lattice of ``model`` between the plates. The box of a periodic lattice whose
    struts cross its faces (a foam) is cut at them, which can leave pieces at its edges that join
    the rest only through the period: those are dropped (``facts``: ``struts_removed_islands``)."""
    lat, facts = model.mesh.lattice, {}
    if lat.periodic:
        lat, removed = largest_part(lat)
        if removed:
            facts["struts_removed_islands"] = removed
            if not imperfection_um:
                mesh = mesh_lattice(lat, int(model.mesh.strut_divisions.max()))
                model = model.with_(mesh=mesh)
    if imperfection_um:
        mesh = _perturbed(model, lat, imperfection_um, seed)
        model = model.with_(mesh=mesh)
    a = axis_index(axis)
    mesh = model.mesh
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    b, c = _lateral(a)
    return Specimen(
        model=model,
        kind="full",
        axis=a,
        top=plane_nodes(mesh, axis, hi[a]),
        bottom=plane_nodes(mesh, axis, lo[a]),
        height_um=float(hi[a] - lo[a]),
        area_um2=float((hi[b] - lo[b]) * (hi[c] - lo[c])),
        facts=facts,
    )


def eighth_specimen(model: Model, axis: str = "y", imperfection_um: float = 0.0, seed: int = 0) -> Specimen:
    """The upper 1/8 corner of ``model``'s lattice, cut at the three mid-planes.

    Every strut gets the divisions of the densest strut of ``model``. Struts lying in a
    symmetry plane carry half their section, a quarter on two planes.
    """
    lat = model.mesh.lattice
    if not mirror_symmetric(lat):
        raise InputError(
            f"specimen 'eighth' needs a lattice that is its own mirror image in its mid-planes; this "
            f"{lat.cell} lattice is not (an irregular foam): use specimen 'full' or 'periodic'"
        )
    cells = lat.facts.get("cells", lat.cells)  # a foam's own count (its period is its box)
    if any(n % 2 for n in cells):
        raise InputError(
            f"specimen 'eighth' needs an even number of cells per axis, got {list(cells)}: "
            "the symmetry planes must fall on cell faces"
        )
    lo, hi = lat.bounds_um
    mid = 0.5 * (lo + hi)
    corner = crop(lat, mid, hi)
    if imperfection_um:  # nothing moves off the corner's faces (plate, symmetry planes, free faces)
        mesh = _perturbed(model, corner, imperfection_um, seed)
    else:
        mesh = mesh_lattice(corner, int(model.mesh.strut_divisions.max()))
    planes = [("xyz"[k], float(mid[k])) for k in range(3)]
    factor = symmetry_section_factor(mesh, planes)
    cut = model.with_(mesh=mesh, section_factor=factor)
    a = axis_index(axis)
    b, c = _lateral(a)
    return Specimen(
        model=cut,
        kind="eighth",
        axis=a,
        top=plane_nodes(mesh, axis, hi[a]),
        bottom=plane_nodes(mesh, axis, mid[a]),
        height_um=float(hi[a] - mid[a]),
        area_um2=float((hi[b] - mid[b]) * (hi[c] - mid[c])),
        symmetry=[(name, value, plane_nodes(mesh, name, value)) for name, value in planes],
    )


def _stop_rigid_sliding(spec: Specimen, bc: Constraints) -> Constraints:
    """Between frictionless (or friction) plates the whole specimen could slide and spin: hold it
    where the symmetric answer does not move, so the holds carry no force. On the mid-plane
    ``b = centre`` (a mirror plane of the specimen) ``u_b`` is zero: two nodes of it, far apart
    along ``c``, hold ``u_b`` (sliding along b, spinning); a node of the plane ``c = centre`` holds
    ``u_c``. Without nodes on those planes, the nodes nearest the centre hold (statically
    determinate, so still free of force where no lateral load acts, e.g. frictionless plates)."""
    names = "xyz"
    b, c = _lateral(spec.axis)
    x = spec.model.nodes
    lo, hi = x.min(axis=0), x.max(axis=0)
    centre = 0.5 * (lo + hi)
    on_b = plane_nodes(spec.model.mesh, names[b], centre[b])
    on_c = plane_nodes(spec.model.mesh, names[c], centre[c])
    if len(on_b) >= 2 and len(on_c) >= 1:
        ends = on_b[[np.argmin(x[on_b, c]), np.argmax(x[on_b, c])]]
        return bc.fix(ends, f"u{names[b]}").fix(on_c[[np.argmax(x[on_c, b])]], f"u{names[c]}")
    bottom = x[spec.bottom]
    first = spec.bottom[np.argmin(np.linalg.norm(bottom - centre, axis=1))]
    second = spec.bottom[np.argmax(np.abs(bottom[:, c] - centre[c]))]
    return bc.fix([first], [f"u{names[b]}", f"u{names[c]}"]).fix([second], f"u{names[b]}")


def plate_supports(spec: Specimen, plate: str, displacement_um: float) -> Constraints:
    """Supports for a top-plate displacement ``displacement_um`` (positive = towards the bottom)."""
    if plate not in PLATES:
        raise InputError(f"unknown plate {plate!r}; choose one of {PLATES}")
    names = "xyz"
    a = spec.axis
    lateral = [f"u{names[b]}" for b in _lateral(a)]
    bc = Constraints()
    for name, _, nodes in spec.symmetry:
        bc = bc.symmetry(nodes, name)
    bc = bc.prescribe(spec.top, f"u{names[a]}", -displacement_um)
    if plate == "rough":
        bc = bc.fix(spec.top, lateral)
    if spec.bottom_plate:
        bc = bc.fix(spec.bottom, f"u{names[a]}")
        if plate == "rough":
            bc = bc.fix(spec.bottom, lateral)
        else:
            bc = _stop_rigid_sliding(spec, bc)
    return bc


def plate_contacts(
    spec: Specimen, plate: str, displacement_um: float, supports: Constraints, penalty: float | None = None
) -> list:
    """The plates of ``spec`` as :class:`~pcslab.fem.plate_contact.PlateContact` terms: the top
    plate moving ``displacement_um`` towards the bottom and, for the full specimen, the fixed
    bottom plate. Candidates are the nodes whose plate-normal dof ``supports`` leave free (the
    nodes prescribed on a plate move with it; those on the eighth's mid-plane are held on it);
    nodes in contact stick on a rough plate. ``penalty`` defaults to
    :func:`~pcslab.fem.plate_contact.contact_penalty`."""
    from pcslab.fem.plate_contact import PlateContact, contact_penalty

    if plate == "friction":
        raise InputError(
            "plate 'friction' (Coulomb) is solved in linear analyses; in large displacements the "
            "plates are 'rough' (sticking) or 'frictionless'"
        )
    if plate not in PLATES:
        raise InputError(f"unknown plate {plate!r}; choose one of {PLATES}")
    model, a = spec.model, spec.axis
    k = contact_penalty(model) if penalty is None else penalty
    fixed, _ = supports.resolved(model.n_dofs)
    candidates = np.flatnonzero(~np.isin(6 * np.arange(model.n_nodes) + a, fixed))
    x = model.nodes[:, a]
    stick = plate == "rough"
    out = [
        PlateContact(
            model.nodes, candidates, a, float(x[spec.top].max()), -displacement_um, side=1, penalty=k, stick=stick
        )
    ]
    if spec.bottom_plate:
        out.append(
            PlateContact(model.nodes, candidates, a, float(x[spec.bottom].min()), 0.0, side=-1, penalty=k, stick=stick)
        )
    return out


def lateral_strain(spec: Specimen, u: np.ndarray) -> float:
    """Mean lateral strain from the mean displacements of the free lateral faces."""
    nodes, disp = spec.model.nodes, nodal_translations(u)
    strains = []
    for b in _lateral(spec.axis):
        lo, hi = nodes[:, b].min(), nodes[:, b].max()
        top = plane_nodes(spec.model.mesh, "xyz"[b], hi)
        bot = plane_nodes(spec.model.mesh, "xyz"[b], lo)
        strains.append((disp[top, b].mean() - disp[bot, b].mean()) / (hi - lo))
    return float(np.mean(strains))
