"""A beam model of a scaffold: mesh + strut section + material + beam theory."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from pcslab.errors import InputError
from pcslab.fem.beam import ElementProperties
from pcslab.fem.dofs import DOFS_PER_NODE
from pcslab.fem.frames import element_frames
from pcslab.geometry.density import check_strut_thickness
from pcslab.mesh import BeamMesh
from pcslab.model.hyperelastic import NeoHookean
from pcslab.model.materials import LinearElastic
from pcslab.model.sections import CircularSection

BEAM_THEORIES = ("timoshenko", "euler-bernoulli")
#: lattices cut from a periodic foam at their box: some of their struts are pieces of struts
CUT_STRUT_CELLS = ("voronoi", "laguerre")


#: graded struts need this many elements per strut at least: with 2, each half strut's mean area
#: is the uniform strut's, and the grading would vanish
GRADED_DIVISIONS = 3


def check_graded_divisions(mesh, node_area_ratio: float) -> None:
    """Refuse graded struts (``node_area_ratio`` not 1) on a mesh with too few elements per strut."""
    if node_area_ratio != 1.0 and mesh.strut_divisions.min() < GRADED_DIVISIONS:
        raise InputError(
            f"graded struts (node_area_ratio {node_area_ratio:g}) need at least {GRADED_DIVISIONS} elements per "
            f"strut (divisions; with 2, each half takes the uniform strut's mean area); some struts have "
            f"{int(mesh.strut_divisions.min())}"
        )


@dataclass(frozen=True, eq=False)
class Model:
    """Immutable model; results live in solution objects, never on the model.

    ``section_factor`` ``(e,)`` scales each element's section (A, I, J, shear areas): 0.5 for a
    strut lying in one symmetry plane of a cut specimen, 0.25 on two.

    ``node_area_ratio`` grades every strut (:func:`graded_area_scale`): its section's area is
    ``r`` times larger at the nodes than at mid-span, parabolically between, with the strut's
    volume (so the relative density) that of the uniform strut; each element takes the mean area
    of its stretch. 1 is the uniform strut.
    """

    mesh: BeamMesh
    section: CircularSection
    material: LinearElastic | NeoHookean
    beam: str = "timoshenko"
    section_factor: np.ndarray | None = field(default=None)
    node_area_ratio: float = 1.0

    def __post_init__(self):
        if not isinstance(self.mesh, BeamMesh):
            raise InputError(f"Model takes a BeamMesh (pcslab.mesh_lattice(lattice)), got {type(self.mesh).__name__}")
        if not isinstance(self.section, CircularSection):
            raise InputError(f"Model takes a CircularSection as its section, got {self.section!r}")
        if not isinstance(self.material, LinearElastic | NeoHookean):
            raise InputError(f"Model takes a LinearElastic or NeoHookean material, got {self.material!r}")
        if self.beam not in BEAM_THEORIES:
            raise InputError(f"unknown beam theory {self.beam!r}; choose one of {BEAM_THEORIES}")
        check_strut_thickness(self.mesh.lattice, self.section.diameter_um)
        if self.section_factor is not None:
            f = np.array(self.section_factor, dtype=float)  # a copy: the properties built from it stay its
            if f.shape != (self.mesh.n_elements,) or not np.all(np.isfinite(f) & (f > 0)):
                raise InputError(
                    f"section_factor must be finite and positive with one value per element ({self.mesh.n_elements}), "
                    f"got shape {f.shape}"
                    + (f", values {f[~(np.isfinite(f) & (f > 0))][:3]}" if f.shape == (self.mesh.n_elements,) else "")
                )
            f.setflags(write=False)
            object.__setattr__(self, "section_factor", f)
        r = float(self.node_area_ratio)
        if not (math.isfinite(r) and r > 0):
            raise InputError(f"node_area_ratio must be positive, got {self.node_area_ratio}")
        if r != 1.0 and self.mesh.lattice.cell in CUT_STRUT_CELLS:
            raise InputError(
                f"graded struts (node_area_ratio {r}) are not defined for a {self.mesh.lattice.cell} foam: "
                "its box cut splits struts, whose pieces would be thickened where they were cut"
            )
        check_graded_divisions(self.mesh, r)

    @property
    def n_nodes(self) -> int:
        return self.mesh.n_nodes

    @property
    def n_dofs(self) -> int:
        return DOFS_PER_NODE * self.mesh.n_nodes

    @property
    def nodes(self) -> np.ndarray:
        return self.mesh.nodes

    @property
    def elements(self) -> np.ndarray:
        return self.mesh.elements

    @cached_property
    def properties(self) -> ElementProperties:
        """Per-element arrays for the beam kernels."""
        nodes, el = self.mesh.nodes, self.mesh.elements
        R, L = element_frames(nodes[el[:, 0]], nodes[el[:, 1]])
        if np.any(L <= 0):
            raise InputError(f"{int((L <= 0).sum())} elements have zero length")
        n = len(L)
        s, m = self.section, self.material
        f = np.ones(n) if self.section_factor is None else self.section_factor
        g = graded_area_scale(self.mesh, self.node_area_ratio)  # a circle's I, J go as its area squared
        A = s.area_um2 * f * g
        I = s.second_moment_um4 * f * g**2
        As = s.shear_coefficient(m.nu) * A
        return ElementProperties(
            E=np.full(n, m.E_MPa),
            G=np.full(n, m.G_MPa),
            A=A,
            Iy=I,
            Iz=I.copy(),
            J=s.polar_moment_um4 * f * g**2,
            Asy=As,
            Asz=As.copy(),
            L=L,
            R=R,
            c=s.outer_radius_um * np.sqrt(g),
            shear_deformable=self.beam == "timoshenko",
        )

    def with_(self, **changes) -> Model:
        """A copy with some fields replaced."""
        from dataclasses import replace

        return replace(self, **changes)


def graded_area_scale(mesh: BeamMesh, node_area_ratio: float = 1.0) -> np.ndarray:
    """Each element's section area over the uniform strut's ``(e,)``, for struts whose area is
    ``A(u) = A_mid (1 + a u^2)``, ``u = 2 xi - 1`` from end to end (``xi`` along the strut),
    ``a = r - 1``: ``r`` times the mid-span area at the nodes. The strut's mean area is
    ``A_mid (1 + a / 3)``, held at the uniform strut's, so the volume does not change; an element
    from ``u_0`` to ``u_1`` takes the mean ``A_mid (1 + a (u_1^3 - u_0^3) / (3 (u_1 - u_0)))``."""
    n = mesh.n_elements
    a = float(node_area_ratio) - 1.0
    if a == 0.0:
        return np.ones(n)
    # where each element's ends lie along its strut's chord (elements of any lengths, as a
    # reduced mesh joins them; a bowed strut's nodes are projected onto the chord)
    lattice, strut = mesh.lattice, mesh.element_strut
    start = lattice.vertices[lattice.struts[strut, 0]]
    chord = lattice.vertices[lattice.struts[strut, 1]] - start
    length2 = np.einsum("ij,ij->i", chord, chord)
    xi = [np.einsum("ij,ij->i", mesh.nodes[mesh.elements[:, k]] - start, chord) / length2 for k in (0, 1)]
    u0, u1 = np.minimum(*xi) * 2.0 - 1.0, np.maximum(*xi) * 2.0 - 1.0
    mean_u2 = (u1**3 - u0**3) / (3.0 * (u1 - u0))
    return (1.0 + a * mean_u2) / (1.0 + a / 3.0)
