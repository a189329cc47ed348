"""Circular strut sections: solid (Beam188-like) and pipe (Pipe288-like).

Properties for a section of outer diameter d_o and inner diameter d_i::

    A  = pi (d_o^2 - d_i^2) / 4        I = Iy = Iz = pi (d_o^4 - d_i^4) / 64      J = 2 I

Shear correction factor (Cowper 1966, "The shear coefficient in Timoshenko's beam theory",
J. Appl. Mech. 33, 335-340, Table 1, hollow circle with m = d_i / d_o)::

    k = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu) (1 + m^2)^2 + (20 + 12 nu) m^2)

which is ``6 (1 + nu) / (7 + 6 nu)`` for the solid circle (m = 0). Shear area ``A_s = k A``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pcslab.errors import InputError, positive_number, real_number


@dataclass(frozen=True)
class CircularSection:
    """Hollow or solid circle; ``inner_diameter_um = 0`` is the solid section."""

    diameter_um: float
    inner_diameter_um: float = 0.0

    def __post_init__(self):
        d = positive_number("section diameter", self.diameter_um, "um")
        di = real_number("inner diameter", self.inner_diameter_um, "um")
        if not (0.0 <= di < d):
            raise InputError(f"inner diameter {di} um must lie in [0, outer diameter {d} um)")

    @property
    def kind(self) -> str:
        return "pipe" if self.inner_diameter_um > 0 else "solid"

    @property
    def area_um2(self) -> float:
        return math.pi * (self.diameter_um**2 - self.inner_diameter_um**2) / 4.0

    @property
    def second_moment_um4(self) -> float:
        """``I = Iy = Iz`` (um^4)."""
        return math.pi * (self.diameter_um**4 - self.inner_diameter_um**4) / 64.0

    @property
    def polar_moment_um4(self) -> float:
        """Torsion constant ``J = 2 I`` (um^4), exact for circular sections."""
        return 2.0 * self.second_moment_um4

    @property
    def outer_radius_um(self) -> float:
        return self.diameter_um / 2.0

    def shear_coefficient(self, nu: float) -> float:
        """Cowper's shear correction factor k(nu, d_i / d_o)."""
        m2 = (self.inner_diameter_um / self.diameter_um) ** 2
        return 6 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)


def solid_section(diameter_um: float) -> CircularSection:
    """Solid circle of diameter t (the thesis' Beam188 struts)."""
    return CircularSection(diameter_um)


def pipe_section(diameter_um: float, inner_diameter_um: float = 1e-4) -> CircularSection:
    """Pipe of outer diameter t; the thesis' Pipe288 used an inner diameter of 0.1 nm (1e-4 um)."""
    return CircularSection(diameter_um, inner_diameter_um)
