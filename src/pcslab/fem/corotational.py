"""Geometrically nonlinear 3D beams: the corotational formulation of Battini & Pacoste (2002).

Three separately testable parts, all batched over elements:

1. **kinematics** (:func:`kinematics`): from the current end positions and nodal triads, the
   corotated frame ``R_r`` (x axis along the chord, y from the mean of the nodal y axes) and the
   local deformations ``d_l = (u_bar, theta_bar_1, theta_bar_2)``: the chord's stretch and the
   rotation vectors of the nodal triads relative to ``R_r``;
2. **local response** (:func:`local_response`): ``f_l = K_l d_l`` with ``K_l`` the linear
   Timoshenko/Euler-Bernoulli element restricted to those 7 deformations (small local strains);
3. **transformation** (:func:`transformation`): ``delta d_l = B delta d_g`` with the global dofs
   ``d_g = (u1, w1, u2, w2)`` (translations and spatial spins), ``f_g = B^T f_l``.

``B`` is analytic (derivation in ``docs/conventions.md``). The tangent is
``K = B^T K_l B + K_sigma``: the material part analytic, the geometric part ``K_sigma =
d(B^T) / d d_g : f_l`` by forward differences of the analytic ``B`` (step 1e-8 relative), which
keeps it consistent to about 1e-7 of its size: Newton converges quadratically to that level.

References: J.-M. Battini, C. Pacoste, "Co-rotational beam elements with warping effects in
instability problems", CMAME 191 (2002) 1755-1789; M. A. Crisfield, *Non-linear Finite Element
Analysis of Solids and Structures*, vol. 2 (1997), ch. 17.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pcslab.fem.beam import ElementProperties, local_stiffness
from pcslab.fem.rotations import exp_so3, inverse_spin_jacobian, log_so3

#: rows/columns of the 12-dof local element that carry the 7 local deformations
LOCAL_DOFS = np.array([6, 3, 4, 5, 9, 10, 11])
#: relative step of the forward differences of ``B`` in the geometric stiffness (~ sqrt(eps))
GEOMETRIC_STEP = 1e-8


@dataclass(frozen=True)
class CorotationalElements:
    """Reference data: initial frames (columns = local axes), lengths, local 7x7 stiffness."""

    elements: np.ndarray
    R0: np.ndarray
    l0: np.ndarray
    K_l: np.ndarray

    @classmethod
    def from_properties(cls, elements: np.ndarray, p: ElementProperties) -> "CorotationalElements":
        k = local_stiffness(p)
        return cls(elements=elements, R0=np.transpose(p.R, (0, 2, 1)), l0=p.L.copy(),
                   K_l=k[:, LOCAL_DOFS][:, :, LOCAL_DOFS])


def _cross(a, b):
    return np.cross(a, b)


def kinematics(x1, x2, Rg1, Rg2, l0):
    """Corotated frame and local deformations of elements with ends ``x1, x2`` ``(e, 3)`` and
    nodal triads ``Rg1, Rg2`` ``(e, 3, 3)`` (columns: the nodes' current local axes)."""
    d = x2 - x1
    l = np.linalg.norm(d, axis=-1)
    r1 = d / l[..., None]
    q1, q2 = Rg1[..., :, 1], Rg2[..., :, 1]
    q = 0.5 * (q1 + q2)
    r3 = _cross(r1, q)
    r3 /= np.linalg.norm(r3, axis=-1)[..., None]
    r2 = _cross(r3, r1)
    Rr = np.stack([r1, r2, r3], axis=-1)
    RrT = np.swapaxes(Rr, -1, -2)
    theta1 = log_so3(RrT @ Rg1)
    theta2 = log_so3(RrT @ Rg2)
    u_bar = l - l0
    return {"l": l, "Rr": Rr, "q": q, "q1": q1, "q2": q2, "theta1": theta1, "theta2": theta2,
            "d_l": np.concatenate([u_bar[..., None], theta1, theta2], axis=-1)}


def transformation(kin) -> np.ndarray:
    """``B`` ``(e, 7, 12)``: variations of the local deformations by global translations and spins.

    With ``R_r`` the corotated frame, local components ``(.)bar = R_r^T (.)``, and
    ``eta = qbar_1 / qbar_2``, ``eta_ij = qbar_ij / qbar_2`` (``qbar_i`` the nodal y axes), the
    frame's spin in local components is ``G^T E^T d_g`` with ::

        G^T = [[0, 0,  eta/l, eta12/2, -eta11/2, 0,  0, 0, -eta/l, eta22/2, -eta21/2, 0],
               [0, 0,  1/l,   0,        0,       0,  0, 0, -1/l,   0,        0,       0],
               [0, -1/l, 0,   0,        0,       0,  0, 1/l, 0,    0,        0,       0]]

    each node's spin relative to the frame is ``P = [0 I 0 0; 0 0 0 I] - [G^T; G^T]``, and
    ``dtheta_bar = T_s^-1(theta_bar) P E^T d_g``, ``du_bar = r1 . (du2 - du1)``.
    """
    Rr, l = kin["Rr"], kin["l"]
    qb = np.einsum("...ji,...j->...i", Rr, kin["q"])
    qb1 = np.einsum("...ji,...j->...i", Rr, kin["q1"])
    qb2 = np.einsum("...ji,...j->...i", Rr, kin["q2"])
    eta = qb[..., 0] / qb[..., 1]
    e11, e12 = qb1[..., 0] / qb[..., 1], qb1[..., 1] / qb[..., 1]
    e21, e22 = qb2[..., 0] / qb[..., 1], qb2[..., 1] / qb[..., 1]
    shape = l.shape
    GT = np.zeros(shape + (3, 12))
    GT[..., 0, 2], GT[..., 0, 3], GT[..., 0, 4] = eta / l, e12 / 2, -e11 / 2
    GT[..., 0, 8], GT[..., 0, 9], GT[..., 0, 10] = -eta / l, e22 / 2, -e21 / 2
    GT[..., 1, 2], GT[..., 1, 8] = 1 / l, -1 / l
    GT[..., 2, 1], GT[..., 2, 7] = -1 / l, 1 / l
    P = -np.concatenate([GT, GT], axis=-2)
    P[..., 0:3, 3:6] += np.eye(3)
    P[..., 3:6, 9:12] += np.eye(3)
    # P E^T, E = diag(R_r, R_r, R_r, R_r): each 3-column block of P times R_r^T
    PE = (P.reshape(shape + (24, 3)) @ np.swapaxes(Rr, -1, -2)).reshape(shape + (6, 12))
    T1 = inverse_spin_jacobian(kin["theta1"])
    T2 = inverse_spin_jacobian(kin["theta2"])
    B = np.empty(shape + (7, 12))
    r1 = Rr[..., :, 0]
    B[..., 0, :] = np.concatenate([-r1, np.zeros_like(r1), r1, np.zeros_like(r1)], axis=-1)
    B[..., 1:4, :] = T1 @ PE[..., 0:3, :]
    B[..., 4:7, :] = T2 @ PE[..., 3:6, :]
    return B


def local_response(ref: CorotationalElements, d_l: np.ndarray):
    """Linear local law: ``f_l = K_l d_l`` and its tangent ``K_l``."""
    return np.einsum("eij,ej->ei", ref.K_l, d_l), ref.K_l


def _spin(R: np.ndarray, w: np.ndarray) -> np.ndarray:
    return exp_so3(w) @ R


def element_state(ref: CorotationalElements, X: np.ndarray, U: np.ndarray, Rn: np.ndarray):
    """End positions and nodal triads of every element, ``(e, 3)`` and ``(e, 3, 3)``."""
    i, j = ref.elements[:, 0], ref.elements[:, 1]
    return X[i] + U[i], X[j] + U[j], Rn[i] @ ref.R0, Rn[j] @ ref.R0


def forces_and_tangents(ref: CorotationalElements, X: np.ndarray, U: np.ndarray, Rn: np.ndarray,
                        tangent: bool = True, local_law=None):
    """Global element forces ``(e, 12)`` and tangents ``(e, 12, 12)`` (or None), and ``d_l``."""
    x1, x2, Rg1, Rg2 = element_state(ref, X, U, Rn)
    kin = kinematics(x1, x2, Rg1, Rg2, ref.l0)
    B = transformation(kin)
    law = local_law or (lambda d: local_response(ref, d))
    f_l, k_l = law(kin["d_l"])
    f_g = np.einsum("eki,ek->ei", B, f_l)
    if not tangent:
        return f_g, None, kin["d_l"]
    K = np.einsum("eki,ekl,elj->eij", B, k_l, B)
    K += geometric_stiffness(ref, x1, x2, Rg1, Rg2, f_l, B)
    return f_g, K, kin["d_l"]


def geometric_stiffness(ref, x1, x2, Rg1, Rg2, f_l, B=None) -> np.ndarray:
    """``d(B^T f_l)/d d_g`` at fixed ``f_l``, by forward differences of the analytic ``B``.

    One perturbation per dof (12 evaluations of ``B`` per element, batched), step
    ``GEOMETRIC_STEP`` relative: the truncation error is of that order of the geometric part.
    """
    e = len(x1)
    h = GEOMETRIC_STEP * np.maximum(ref.l0, 1e-30)
    hr = np.full(e, GEOMETRIC_STEP)
    X1 = np.broadcast_to(x1, (12, e, 3)).copy()
    X2 = np.broadcast_to(x2, (12, e, 3)).copy()
    G1 = np.broadcast_to(Rg1, (12, e, 3, 3)).copy()
    G2 = np.broadcast_to(Rg2, (12, e, 3, 3)).copy()
    for k in range(3):
        X1[k, :, k] += h
        X2[6 + k, :, k] += h
        w = np.zeros((e, 3))
        w[:, k] = hr
        G1[3 + k] = _spin(Rg1, w)
        G2[9 + k] = _spin(Rg2, w)
    if B is None:
        B = transformation(kinematics(x1, x2, Rg1, Rg2, ref.l0))
    base = np.einsum("eki,ek->ei", B, f_l)
    Bf = np.einsum("peki,ek->pei", transformation(kinematics(X1, X2, G1, G2, ref.l0[None])), f_l)  # (12, e, 12)
    steps = np.concatenate([np.repeat(h[None], 3, 0), np.repeat(hr[None], 3, 0)] * 2)  # (12, e)
    diff = (Bf - base[None]) / steps[..., None]
    return np.transpose(diff, (1, 2, 0))
