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
``K = B^T K_l B + K_sigma``, both parts analytic: ``K_sigma = d(B^T)/d d_g : f_l`` from the
variations of the chord, the corotated frame, ``P`` and ``T_s^-T`` (:func:`geometric_stiffness`;
the 3x3 derivative of ``T_s^-T m`` in closed form too).
Forward differences of ``B`` check it in the tests (tests/corotational_oracles.py).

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


@dataclass(frozen=True)
class CorotationalElements:
    """Reference data: initial frames (columns = local axes), lengths, local 7x7 stiffness."""

    elements: np.ndarray
    R0: np.ndarray
    l0: np.ndarray
    K_l: np.ndarray

    @classmethod
    def from_properties(cls, elements: np.ndarray, p: ElementProperties) -> CorotationalElements:
        k = local_stiffness(p)
        # C order, as the compiled kernels take them (a transposed or fancy-indexed view was copied
        # at every element evaluation: 3 s of F_c = 100 nN's 128 s of Newton)
        return cls(
            elements=elements,
            R0=np.ascontiguousarray(np.transpose(p.R, (0, 2, 1))),
            l0=p.L.copy(),
            K_l=np.ascontiguousarray(k[:, LOCAL_DOFS][:, :, LOCAL_DOFS]),
        )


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
    return {
        "l": l,
        "Rr": Rr,
        "q": q,
        "q1": q1,
        "q2": q2,
        "theta1": theta1,
        "theta2": theta2,
        "d_l": np.concatenate([u_bar[..., None], theta1, theta2], axis=-1),
    }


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


def material_local_law(ref: CorotationalElements, material, area_um2: np.ndarray):
    """The local law of ``material``: None (the linear one) unless it has an ``axial_response(lam)
    -> (P, dP/dlam)``, whose nominal stress then gives the axial force ``N = A0 P(lam)`` of the
    chord stretch ``lam = 1 + d_l[0] / l0``; bending and torsion stay linear at the initial moduli."""
    response = getattr(material, "axial_response", None)
    if response is None:
        return None

    def law(d_l: np.ndarray):
        """``f_l, k_l`` of every element at its local deformations ``d_l``."""
        K_l, l0, A = ref.K_l, ref.l0, area_um2
        f = np.einsum("eij,ej->ei", K_l, d_l)
        k = K_l.copy()
        P, dP = response(1.0 + d_l[:, 0] / l0)
        f[:, 0] = A * P  # the axial row of K_l has no coupling to bending
        k[:, 0, :] = 0.0
        k[:, :, 0] = 0.0
        k[:, 0, 0] = A * dP / l0
        return f, k

    return law


def spin(R: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``R`` turned by the spatial rotation vector ``w``: ``exp(w) R``."""
    return exp_so3(w) @ R


def element_state(ref: CorotationalElements, X: np.ndarray, U: np.ndarray, Rn: np.ndarray):
    """End positions and nodal triads of every element, ``(e, 3)`` and ``(e, 3, 3)``."""
    i, j = ref.elements[:, 0], ref.elements[:, 1]
    return X[i] + U[i], X[j] + U[j], Rn[i] @ ref.R0, Rn[j] @ ref.R0


def forces_and_tangents(
    ref: CorotationalElements,
    X: np.ndarray,
    U: np.ndarray,
    Rn: np.ndarray,
    tangent: bool = True,
    local_law=None,
    bending_part: bool = False,
    rest: np.ndarray | None = None,
):
    """Global element forces ``(e, 12)`` and tangents ``(e, 12, 12)`` (or None), and ``d_l``, by
    the compiled kernels (:mod:`pcslab.fem.corotational_kernel`; :func:`kinematics`,
    :func:`transformation` and :func:`geometric_stiffness` are their reference).

    ``bending_part``: also return, as a fourth item, the bending part of the material tangent,
    ``B^T K_b B`` with ``K_b`` the local tangent without its axial term (positive semi-definite,
    zero on rigid motions and on stretching; the weights of the viscous stabilisation).

    ``rest`` ``(e, 7)``: rest local deformations (a remodelled rest length and rest end rotations
    relative to the chord); the local law then acts on ``d_l - rest``, the elastic part."""
    kin = compiled_kinematics(ref, X, U, Rn)
    law = local_law or (lambda d: local_response(ref, d))
    f_l, k_l = law(kin["d_l"] if rest is None else kin["d_l"] - rest)
    B, f_g, K = compiled_element_terms(kin, f_l, k_l, tangent)
    if not tangent:
        return f_g, None, kin["d_l"]
    if bending_part:
        B_b = B[:, 1:]  # the end rotations relative to the chord, not the stretch
        return f_g, K, kin["d_l"], np.transpose(B_b, (0, 2, 1)) @ (k_l[:, 1:, 1:] @ B_b)
    return f_g, K, kin["d_l"]


def compiled_kinematics(ref: CorotationalElements, X: np.ndarray, U: np.ndarray, Rn: np.ndarray) -> dict:
    """:func:`kinematics` of every element at ``(U, Rn)`` by the compiled kernel, the same keys."""
    from pcslab.fem.corotational_kernel import kinematics_kernel

    c = np.ascontiguousarray
    names = ("Rr", "l", "q", "q1", "q2", "theta1", "theta2", "d_l")
    out = kinematics_kernel(
        c(X, dtype=float), c(U, dtype=float), c(Rn, dtype=float), c(ref.elements, dtype=np.int64), c(ref.R0), c(ref.l0)
    )
    return dict(zip(names, out))


def compiled_element_terms(kin, f_l: np.ndarray, k_l: np.ndarray, tangent: bool = True):
    """``B``, ``B^T f_l`` and ``B^T k_l B + K_sigma`` of every element by the compiled kernel
    (:mod:`pcslab.fem.corotational_kernel`, element by element on every core): the formulas of
    :func:`transformation` and :func:`geometric_stiffness`, which are its reference."""
    from pcslab.fem.corotational_kernel import element_kernel

    c = np.ascontiguousarray
    return element_kernel(
        *(c(kin[k]) for k in ("Rr", "l", "q", "q1", "q2", "theta1", "theta2")),
        c(f_l, dtype=float),
        c(k_l, dtype=float),
        tangent,
    )


def d_inverse_transpose(theta: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``D = d(T_s^-T(theta) m) / d theta`` ``(e, 3, 3)`` at fixed ``m``, in closed form.

    ``T_s^-T m = m + (theta x m) / 2 + c(t) w`` with ``w = theta (theta . m) - t^2 m`` and
    ``c(t) = (1 - (t/2) cot(t/2)) / t^2``, so ``D = -S(m)/2 + (c'/t) w theta^T
    + c ((theta . m) I + theta m^T - 2 m theta^T)`` (series for small ``t``)."""
    from pcslab.fem.rotations import skew

    t = np.linalg.norm(theta, axis=-1)
    small = t < 1e-3
    ts = np.where(small, 1.0, t)
    u = ts / 2
    c = np.where(small, 1 / 12 + t**2 / 720 + t**4 / 30240, (1 - u / np.tan(u)) / ts**2)
    dc_dt = -0.5 * (1 / np.tan(u) - u / np.sin(u) ** 2) / ts**2 - 2 * (1 - u / np.tan(u)) / ts**3
    dc_over_t = np.where(small, 1 / 360 + t**2 / 7560, dc_dt / ts)
    tm = np.einsum("ei,ei->e", theta, m)
    w = theta * tm[:, None] - (t**2)[:, None] * m
    D = -0.5 * skew(m) + dc_over_t[:, None, None] * w[:, :, None] * theta[:, None, :]
    D += c[:, None, None] * (theta[:, :, None] * m[:, None, :] - 2 * m[:, :, None] * theta[:, None, :])
    for i in range(3):
        D[:, i, i] += c * tm
    return D


def geometric_stiffness(kin, f_l: np.ndarray) -> np.ndarray:
    """``d(B^T f_l)/d d_g`` at fixed ``f_l`` from the variations of ``r1``, ``R_r``, ``P`` and
    ``T_s^-T`` (Battini & Pacoste 2002, section 4), ``(e, 12, 12)``; everything is built in the
    corotated frame's components and rotated once at the end."""
    from pcslab.fem.rotations import skew

    Rr, l = kin["Rr"], kin["l"]
    e = len(l)
    qb = np.einsum("eji,ej->ei", Rr, kin["q"])
    qb1 = np.einsum("eji,ej->ei", Rr, kin["q1"])
    qb2 = np.einsum("eji,ej->ei", Rr, kin["q2"])
    q2 = qb[:, 1]
    eta = qb[:, 0] / q2
    e11, e12, e21, e22 = qb1[:, 0] / q2, qb1[:, 1] / q2, qb2[:, 0] / q2, qb2[:, 1] / q2
    GT = np.zeros((e, 3, 12))
    GT[:, 0, 2], GT[:, 0, 3], GT[:, 0, 4] = eta / l, e12 / 2, -e11 / 2
    GT[:, 0, 8], GT[:, 0, 9], GT[:, 0, 10] = -eta / l, e22 / 2, -e21 / 2
    GT[:, 1, 2], GT[:, 1, 8] = 1 / l, -1 / l
    GT[:, 2, 1], GT[:, 2, 7] = -1 / l, 1 / l
    P = -np.concatenate([GT, GT], axis=1)
    P[:, 0:3, 3:6] += np.eye(3)
    P[:, 3:6, 9:12] += np.eye(3)
    th1, th2 = kin["theta1"], kin["theta2"]
    Ti_nodes = inverse_spin_jacobian(np.stack([th1, th2], axis=1))  # (e, 2, 3, 3)
    N, mbar = f_l[:, 0], f_l[:, 1:]
    m_a = np.einsum("enji,enj->eni", Ti_nodes, mbar.reshape(e, 2, 3)).reshape(e, 6)  # T^-T mbar, per node
    v = np.einsum("eji,ej->ei", P, m_a)  # P^T m_a, local components (12)
    s = m_a[:, 0:3] + m_a[:, 3:6]

    # rows acting on the local components of d_g
    dl = np.zeros((e, 12))
    dl[:, 0], dl[:, 6] = -1.0, 1.0
    # variations of the first two local components of qbar, qbar_1, qbar_2 (only those are used):
    # dq = S(qb) G^T - (S(qb1) W1 + S(qb2) W2) / 2, dq_i = S(qb_i) (G^T - W_i), W_i picking node i's spin
    S_rows = skew(np.stack([qb, qb1, qb2], axis=1))[:, :, :2]  # (e, 3, 2, 3)
    dq, dq1, dq2 = np.moveaxis(S_rows @ GT[:, None], 1, 0)  # each (e, 2, 12)
    dq[:, :, 3:6] -= 0.5 * S_rows[:, 1]
    dq[:, :, 9:12] -= 0.5 * S_rows[:, 2]
    dq1[:, :, 3:6] -= S_rows[:, 1]
    dq2[:, :, 9:12] -= S_rows[:, 2]
    d_eta = (dq[:, 0] - eta[:, None] * dq[:, 1]) / q2[:, None]
    d11 = (dq1[:, 0] - e11[:, None] * dq[:, 1]) / q2[:, None]
    d12 = (dq1[:, 1] - e12[:, None] * dq[:, 1]) / q2[:, None]
    d21 = (dq2[:, 0] - e21[:, None] * dq[:, 1]) / q2[:, None]
    d22 = (dq2[:, 1] - e22[:, None] * dq[:, 1]) / q2[:, None]
    # (dG) s: the columns of G vary with eta, eta_ij and l
    dGs = np.zeros((e, 12, 12))
    d_eta_l = d_eta / l[:, None] - (eta / l**2)[:, None] * dl
    s1 = s[:, 0][:, None]
    dGs[:, 2] += s1 * d_eta_l
    dGs[:, 8] -= s1 * d_eta_l
    dGs[:, 3] += 0.5 * s1 * d12
    dGs[:, 4] -= 0.5 * s1 * d11
    dGs[:, 9] += 0.5 * s1 * d22
    dGs[:, 10] -= 0.5 * s1 * d21
    g23 = s[:, 1, None] * GT[:, 1] + s[:, 2, None] * GT[:, 2]  # (e, 12), both scale as 1/l
    dGs -= np.einsum("ei,ej->eij", g23, dl) / l[:, None, None]
    # the frame's rotation carries the vectors v along: -Q G^T, Q = [S(v_1); ...; S(v_4)]
    Q = np.concatenate([skew(v[:, 3 * k : 3 * k + 3]) for k in range(4)], axis=1)  # (e, 12, 3)
    # P^T D T^-1 P with D, T^-1 block diagonal: per node, (D_i T_i^-1) times node i's rows of P
    th, mb = np.stack([th1, th2], axis=1), mbar.reshape(e, 2, 3)
    DT = d_inverse_transpose(th.reshape(-1, 3), mb.reshape(-1, 3)).reshape(e, 2, 3, 3) @ Ti_nodes
    DTP = (DT @ P.reshape(e, 2, 3, 12)).reshape(e, 6, 12)
    K_loc = -Q @ GT - dGs + np.swapaxes(P, 1, 2) @ DTP
    # axial force turning with the chord: N (I - r1 r1^T) / l on the translations
    A = np.zeros((e, 3, 3))
    A[:, 1, 1] = A[:, 2, 2] = 1.0
    NA = (N / l)[:, None, None] * A
    for a, b, sign in ((0, 0, 1), (0, 2, -1), (2, 0, -1), (2, 2, 1)):
        K_loc[:, 3 * a : 3 * a + 3, 3 * b : 3 * b + 3] += sign * NA
    # back to global: E K_loc E^T with E = diag(R_r x 4)
    E12 = np.zeros((e, 12, 12))
    for k in range(4):
        E12[:, 3 * k : 3 * k + 3, 3 * k : 3 * k + 3] = Rr
    return E12 @ K_loc @ np.transpose(E12, (0, 2, 1))
