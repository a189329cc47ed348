"""Two-node 3D beam element, Timoshenko (shear-deformable) or Euler-Bernoulli, batched.

All kernels take arrays over elements and return ``(e, 12, 12)`` stacks; nothing loops over
elements in Python.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ElementProperties:
    """Per-element arrays ``(e,)``: moduli (MPa), section properties (um^2, um^4), length (um).

    ``Asy`` / ``Asz`` are shear areas for shear along local y / z; ``c`` the outer-fibre
    distance (um). ``R`` ``(e, 3, 3)`` holds the local axes as rows.
    """

    E: np.ndarray
    G: np.ndarray
    A: np.ndarray
    Iy: np.ndarray
    Iz: np.ndarray
    J: np.ndarray
    Asy: np.ndarray
    Asz: np.ndarray
    L: np.ndarray
    R: np.ndarray
    c: np.ndarray
    shear_deformable: bool = True

    @property
    def phi_y(self) -> np.ndarray:
        """Shear parameter of bending in the local x-y plane, ``12 E Iz / (G Asy L^2)``."""
        if not self.shear_deformable:
            return np.zeros_like(self.L)
        return 12.0 * self.E * self.Iz / (self.G * self.Asy * self.L**2)

    @property
    def phi_z(self) -> np.ndarray:
        """Shear parameter of bending in the local x-z plane, ``12 E Iy / (G Asz L^2)``."""
        if not self.shear_deformable:
            return np.zeros_like(self.L)
        return 12.0 * self.E * self.Iy / (self.G * self.Asz * self.L**2)


def local_stiffness(p: ElementProperties) -> np.ndarray:
    """Element stiffness in local axes, ``(e, 12, 12)``; dofs (u, v, w, tx, ty, tz) at i then j.

    Notes
    -----
    The shear-deformable beam of Przemieniecki, *Theory of Matrix Structural Analysis* (1968),
    section 5.6, with shear parameter ``phi = 12 E I / (G A_s L^2)``; ``phi = 0`` is the
    Euler-Bernoulli beam. Bending in the x-y plane (v, tz)::

        EIz / (L^3 (1 + phi_y)) * [[ 12,        6L,  -12,        6L       ],
                                   [ 6L, (4+phi)L^2, -6L, (2-phi)L^2 ],
                                   [-12,       -6L,   12,       -6L       ],
                                   [ 6L, (2-phi)L^2, -6L, (4+phi)L^2 ]]

    and in the x-z plane (w, ty) the same with the signs of the 6L terms reversed. Axial
    ``EA / L``, torsion ``GJ / L``. The element is exact for a prismatic beam loaded at its ends.
    """
    E, G, A, J, L = p.E, p.G, p.A, p.J, p.L
    n = len(L)
    k = np.zeros((n, 12, 12))

    def put(rows, cols, block):
        k[:, np.asarray(rows)[:, None], np.asarray(cols)[None, :]] = block

    ax = E * A / L
    put([0, 6], [0, 6], ax[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]]))
    tor = G * J / L
    put([3, 9], [3, 9], tor[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]]))

    for dofs, inertia, phi, sign in (([1, 5, 7, 11], p.Iz, p.phi_y, 1.0), ([2, 4, 8, 10], p.Iy, p.phi_z, -1.0)):
        c = E * inertia / (L**3 * (1.0 + phi))
        s6 = sign * 6.0 * L
        a4 = (4.0 + phi) * L**2
        a2 = (2.0 - phi) * L**2
        twelve = np.full(n, 12.0)
        block = np.stack(
            [
                np.stack([twelve, s6, -twelve, s6], axis=-1),
                np.stack([s6, a4, -s6, a2], axis=-1),
                np.stack([-twelve, -s6, twelve, -s6], axis=-1),
                np.stack([s6, a2, -s6, a4], axis=-1),
            ],
            axis=-2,
        )
        put(dofs, dofs, c[:, None, None] * block)
    return k


def to_global(k_local: np.ndarray, R: np.ndarray) -> np.ndarray:
    """``T^T k T`` with ``T = diag(R, R, R, R)``, done on 3x3 blocks: ``(e, 12, 12)``."""
    n = len(R)
    kb = k_local.reshape(n, 4, 3, 4, 3)
    out = np.einsum("nij,naibk,nkl->najbl", R, kb, R, optimize=True)
    return out.reshape(n, 12, 12)


def to_local_vectors(v_global: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Element vectors ``(e, 12)`` from global to local axes: ``T v``."""
    n = len(R)
    return np.einsum("nij,naj->nai", R, v_global.reshape(n, 4, 3)).reshape(n, 12)


def global_stiffness(p: ElementProperties) -> np.ndarray:
    """Element stiffness matrices in global axes, ``(e, 12, 12)``."""
    return to_global(local_stiffness(p), p.R)
