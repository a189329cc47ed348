"""Neo-Hookean struts (thesis Eq. 2.1-2.3, Table 2.2) as an axial resultant law for beams.

Strain energy (ANSYS's compressible form; the thesis' Eq. 2.1 drops the square of ``J - 1``)::

    psi = mu/2 (I1_bar - 3) + (1/d) (J - 1)^2,   mu = E / (2 (1 + nu)),   d = 2 / K = 6 (1 - 2 nu) / E

A strut in uniaxial stress, ``F = diag(lam, lam_t, lam_t)``, has Cauchy stress
``sigma = mu J^-5/3 dev(F F^T) + (2/d)(J - 1) I``; the lateral stretch ``lam_t`` makes the lateral
stress vanish (solved by Newton, batched). The axial force is ``N = A0 sigma_a lam_t^2``.

Documented resultant law (the element asks the material for :meth:`NeoHookean.axial_response`;
:func:`pcslab.fem.corotational.material_local_law`): the axial force follows this neo-Hookean
response of the strut's chord stretch; bending and torsion keep the initial moduli (E, G), to which the law reduces at small
strain (``dN/dlam = E A0`` at ``lam = 1``). In the incompressible limit the nominal stress is
``mu (lam - lam^-2)`` (closed form, tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pcslab.model.materials import LinearElastic


@dataclass(frozen=True)
class NeoHookean(LinearElastic):
    """Compressible neo-Hookean material from the initial ``E_MPa`` and ``nu`` (Eq. 2.2-2.3): at
    small strain the linear elastic material of the same constants (``G_MPa``, ``K_MPa``)."""

    @property
    def mu_MPa(self) -> float:
        """Initial shear modulus, Eq. 2.2 (Table 2.2: 2.03 MPa for E = 5.28 MPa, nu = 0.3)."""
        return self.G_MPa

    @property
    def d_per_MPa(self) -> float:
        """Incompressibility constant ``d = 2 / K``, Eq. 2.3 (Table 2.2: 0.45 MPa^-1)."""
        return 2.0 / self.K_MPa

    def principal_stresses(self, lam, lt):
        """Axial and lateral Cauchy stress (MPa) at axial stretch ``lam`` and lateral ``lt``."""
        J = lam * lt**2
        b_mean = (lam**2 + 2 * lt**2) / 3
        iso = self.mu_MPa * J ** (-5.0 / 3.0)
        vol = (2.0 / self.d_per_MPa) * (J - 1)
        return iso * (lam**2 - b_mean) + vol, iso * (lt**2 - b_mean) + vol  # axial, lateral Cauchy

    def lateral_stretch(self, lam: np.ndarray) -> np.ndarray:
        """``lam_t`` with zero lateral stress (Newton on the lateral stress, batched)."""
        lam = np.asarray(lam, dtype=float)
        lt = lam ** (-self.nu)  # small-strain guess
        for _ in range(50):
            _, s = self.principal_stresses(lam, lt)
            h = 1e-7 * lt
            ds = (self.principal_stresses(lam, lt + h)[1] - self.principal_stresses(lam, lt - h)[1]) / (2 * h)
            step = s / ds
            lt = lt - step
            if np.all(np.abs(step) < 1e-14 * lt):
                break
        return lt

    def nominal_stress(self, lam: np.ndarray) -> np.ndarray:
        """Axial force per initial area (MPa) at axial stretch ``lam``, laterally free."""
        lam = np.asarray(lam, dtype=float)
        lt = self.lateral_stretch(lam)
        return self.principal_stresses(lam, lt)[0] * lt**2

    def axial_response(self, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nominal axial stress ``P(lam)`` (MPa) of a laterally free strut and ``dP/dlam``
        (central differences, step 1e-6): what a beam element needs of this material."""
        h = 1e-6
        return (self.nominal_stress(lam), (self.nominal_stress(lam + h) - self.nominal_stress(lam - h)) / (2 * h))
