"""Unit cells of scaffold lattices: the cube and the 14-sided Kelvin cell (tetrakaidecahedron).

A unit cell is a set of vertices and the struts joining them, inside the box
``[0, W] x [0, H] x [0, D]`` that is its pitch when cells are tiled (thesis section 2.4).
The y axis is the cell's height axis, as in the thesis (Fig. 2.3, Table 2.3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pcslab.errors import InputError, positive_number

#: Below this aspect ratio the pore-size-driven Kelvin cell has no real solution
#: (the quadratic of Appendix A.2.2 gives alpha_2 <= 0): AR > 1 / (2 sqrt 2).
KELVIN_MIN_ASPECT_RATIO = 1.0 / (2.0 * math.sqrt(2.0))
#: Above this the cell is a flat sheet; a "sane range" bound, not a geometric one.
KELVIN_MAX_ASPECT_RATIO = 4.0


@dataclass(frozen=True)
class UnitCell:
    """One pore: vertices ``(n_v, 3)`` in um, struts ``(n_s, 2)`` vertex indices, pitch ``(3,)`` um."""

    name: str
    vertices: np.ndarray
    struts: np.ndarray
    pitch: np.ndarray
    pore_size_um: float
    aspect_ratio: float = 1.0

    def __post_init__(self):
        for name in ("vertices", "struts", "pitch"):
            getattr(self, name).setflags(write=False)

    @property
    def strut_lengths_um(self) -> np.ndarray:
        """Length of every strut, ``(n_s,)`` um."""
        a, b = self.vertices[self.struts[:, 0]], self.vertices[self.struts[:, 1]]
        return np.linalg.norm(b - a, axis=1)


def cubic_cell(pore_size_um: float) -> UnitCell:
    """Cube of edge Ps: 8 vertices, 12 struts of length Ps (thesis section 2.4.1, Appendix A.1)."""
    ps = positive_number("pore_size_um", pore_size_um)
    corners = np.array([(i, j, k) for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=float)
    diffs = np.abs(corners[:, None, :] - corners[None, :, :]).sum(axis=2)
    i, j = np.nonzero(np.triu(diffs == 1))
    return UnitCell(
        name="cubic", vertices=corners * ps, struts=np.column_stack([i, j]), pitch=np.full(3, ps), pore_size_um=ps
    )


def kelvin_offsets(pore_size_um: float, aspect_ratio: float = 1.0) -> tuple[float, float, float]:
    """The coordinate steps ``(alpha_1, alpha_2, gamma)`` of a pore-size-driven Kelvin cell.

    Notes
    -----
    Appendix A.2.2 of the thesis, with W = D = Ps and H = Ps / AR::

        gamma   = H / 4
        2 a2^2 - 4 D a2 + (16 AR^2 - 2) gamma^2 = 0      (Eq. A.15, smaller root)
        a1      = D / 2 - a2                              (Eq. A.1; the script's dx1)

    The quadratic is the condition that all 36 struts have equal length,
    ``2 a1^2 = gamma^2 + a2^2`` (Eq. A.5-A.6), so the cell's struts are equal for every AR.
    Closed form: ``a2 = D (4 - sqrt(8 + 1/AR^2)) / 4``, real and positive for AR > 1/(2 sqrt 2).
    """
    ps = positive_number("pore_size_um", pore_size_um)
    ar = positive_number("aspect_ratio", aspect_ratio)
    if not (KELVIN_MIN_ASPECT_RATIO < ar <= KELVIN_MAX_ASPECT_RATIO):
        raise InputError(
            f"aspect_ratio {ar} is outside the range ({KELVIN_MIN_ASPECT_RATIO:.4f}, "
            f"{KELVIN_MAX_ASPECT_RATIO}] for which the Kelvin cell exists and is not degenerate"
        )
    gamma = ps / ar / 4.0
    a, b, c = 2.0, -4.0 * ps, (16.0 * ar**2 - 2.0) * gamma**2
    alpha2 = (-b - math.sqrt(b * b - 4.0 * a * c)) / (2.0 * a)
    alpha1 = ps / 2.0 - alpha2
    return alpha1, alpha2, gamma


# The 36 struts of the thesis' script (Appendix A.3, lines L1-L36), as 1-based point pairs.
_KELVIN_STRUTS_1BASED = [
    (1, 2),
    (2, 3),
    (3, 4),
    (4, 1),  # L1-L4: square face y = 0
    (5, 9),
    (5, 16),
    (9, 17),
    (16, 17),  # L5-L8: square face z = 0
    (6, 10),
    (6, 11),
    (10, 18),
    (11, 18),  # L9-L12: square face x = 0
    (1, 5),
    (2, 6),
    (3, 7),
    (4, 8),
    (7, 12),
    (7, 13),
    (8, 14),
    (8, 15),  # L13-L20
    (9, 10),
    (11, 12),
    (13, 14),
    (15, 16),
    (12, 19),
    (13, 19),
    (14, 20),
    (15, 20),  # L21-L28
    (17, 21),
    (18, 22),
    (19, 23),
    (20, 24),  # L29-L32
    (21, 22),
    (22, 23),
    (23, 24),
    (24, 21),  # L33-L36: square face y = H
]


def kelvin_cell(pore_size_um: float, aspect_ratio: float = 1.0) -> UnitCell:
    """Tetrakaidecahedron of width = depth = Ps and height Ps/AR (Appendix A.2.2 and A.3).

    For AR = 1 this is the truncated octahedron: 24 vertices, 36 struts of length
    ``Ps / (2 sqrt 2)``, and for Ps = 150 um the vertices of the thesis' Table 2.3.

    Notes
    -----
    Vertices are numbered as in Table 2.3 / Fig. 2.4 (P1..P24 -> 0..23). Every vertex lies on
    one of the six square faces, which touch the cell box at its face centres, so tiled cells
    share those squares. The thesis' script places the cell shifted by ``alpha_1 - alpha_2``
    along z (zero for AR = 1); here it is centred in its box.
    """
    a1, a2, g = kelvin_offsets(pore_size_um, aspect_ratio)
    w = d = float(pore_size_um)
    h = 4.0 * g
    cx, cz = w / 2.0, d / 2.0
    pts = [
        # y = 0: square face (P1-P4)
        (cx, 0, cz - a1),
        (cx - a1, 0, cz),
        (cx, 0, cz + a1),
        (cx + a1, 0, cz),
        # y = gamma: apexes of the side squares (P5-P8)
        (cx, g, 0),
        (0, g, cz),
        (cx, g, d),
        (w, g, cz),
        # y = H/2: side-square corners (P9-P16)
        (cx - a2, 2 * g, 0),
        (0, 2 * g, cz - a2),
        (0, 2 * g, cz + a2),
        (cx - a2, 2 * g, d),
        (cx + a2, 2 * g, d),
        (w, 2 * g, cz + a2),
        (w, 2 * g, cz - a2),
        (cx + a2, 2 * g, 0),
        # y = 3 gamma (P17-P20)
        (cx, 3 * g, 0),
        (0, 3 * g, cz),
        (cx, 3 * g, d),
        (w, 3 * g, cz),
        # y = H: square face (P21-P24)
        (cx, h, cz - a1),
        (cx - a1, h, cz),
        (cx, h, cz + a1),
        (cx + a1, h, cz),
    ]
    return UnitCell(
        name="kelvin",
        vertices=np.array(pts, dtype=float),
        struts=np.array(_KELVIN_STRUTS_1BASED, dtype=np.int64) - 1,
        pitch=np.array([w, h, d]),
        pore_size_um=w,
        aspect_ratio=float(aspect_ratio),
    )


def kelvin_pore_size_from_strut_length(strut_length_um: float, aspect_ratio: float = 1.0) -> float:
    """Pore size (width) of the Kelvin cell with the given strut length (Appendix A.2.1).

    Notes
    -----
    With ``a1 = Sl / sqrt 2`` (Eq. A.8), Eq. A.11 is the quadratic in ``a2``::

        (4 + 16 AR^2) a2^2 + (8 / sqrt 2) Sl a2 + (2 - 16 AR^2) Sl^2 = 0

    whose positive root gives ``W = 2 a1 + 2 a2`` (Eq. A.1).
    """
    sl = positive_number("strut_length_um", strut_length_um)
    ar = positive_number("aspect_ratio", aspect_ratio)
    if not (KELVIN_MIN_ASPECT_RATIO < ar <= KELVIN_MAX_ASPECT_RATIO):
        kelvin_offsets(1.0, ar)  # raises with the range in the message
    a, b, c = 4.0 + 16.0 * ar**2, 8.0 / math.sqrt(2.0) * sl, (2.0 - 16.0 * ar**2) * sl**2
    alpha2 = (-b + math.sqrt(b * b - 4.0 * a * c)) / (2.0 * a)
    alpha1 = sl / math.sqrt(2.0)
    return 2.0 * alpha1 + 2.0 * alpha2


def kelvin_cell_from_strut_length(strut_length_um: float, aspect_ratio: float = 1.0) -> UnitCell:
    """Kelvin cell given its strut length instead of its pore size (Appendix A.2.1)."""
    ps = kelvin_pore_size_from_strut_length(strut_length_um, aspect_ratio)
    return kelvin_cell(ps, aspect_ratio)


#: name -> generator ``(pore_size_um, aspect_ratio) -> UnitCell``; :func:`register_unit_cell` adds one
UNIT_CELLS: dict = {}


def register_unit_cell(name: str, generator=None):
    """Make ``generator(pore_size_um, aspect_ratio) -> UnitCell`` the unit cell ``name`` (usable
    as ``@register_unit_cell("name")``); it then works in every config (``cell = "name"``)."""

    def add(fn):
        UNIT_CELLS[name] = fn
        return fn

    return add(generator) if generator is not None else add


def _cubic(pore_size_um: float, aspect_ratio: float = 1.0) -> UnitCell:
    if aspect_ratio != 1.0:
        raise InputError(f"aspect_ratio {aspect_ratio} is only defined for the kelvin cell; cubic needs 1")
    return cubic_cell(pore_size_um)


register_unit_cell("cubic", _cubic)
register_unit_cell("kelvin", kelvin_cell)


def unit_cell(name: str, pore_size_um: float, aspect_ratio: float = 1.0) -> UnitCell:
    """Unit cell by name (``"cubic"``, ``"kelvin"`` or a registered one)."""
    if name not in UNIT_CELLS:
        raise InputError(f"unknown cell {name!r}; choose one of {sorted(UNIT_CELLS)}")
    return UNIT_CELLS[name](pore_size_um, aspect_ratio)
