"""Strut materials (MPa; 1 MPa = 1 uN / um^2)."""

from __future__ import annotations

from dataclasses import dataclass

from pcslab.errors import InputError, positive_number, real_number


def check_elastic_constants(E_MPa: float, nu: float) -> None:
    """Young's modulus positive and finite, Poisson's ratio in (-1, 0.5)."""
    positive_number("strut modulus", E_MPa, "MPa")
    if not (-1.0 < real_number("poisson_ratio", nu) < 0.5):
        raise InputError(f"poisson_ratio must lie in (-1, 0.5), got {nu}")


@dataclass(frozen=True)
class LinearElastic:
    """Isotropic linear elastic strut material: Young's modulus ``E_MPa``, Poisson's ratio ``nu``."""

    E_MPa: float
    nu: float = 0.3

    def __post_init__(self):
        check_elastic_constants(self.E_MPa, self.nu)

    @property
    def G_MPa(self) -> float:
        """Shear modulus ``G = E / (2 (1 + nu))`` (thesis Eq. 2.2)."""
        return self.E_MPa / (2.0 * (1.0 + self.nu))

    @property
    def K_MPa(self) -> float:
        """Bulk modulus ``K = E / (3 (1 - 2 nu))`` (thesis Eq. 2.3)."""
        return self.E_MPa / (3.0 * (1.0 - 2.0 * self.nu))

    #: no axial law of its own: the beam's linear local law is this material's response
    axial_response = None
