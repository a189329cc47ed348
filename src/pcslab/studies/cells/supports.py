"""Supports of a cell-seeded scaffold: fixed faces (thesis Fig. 2.11) or free floating.

Free floating: cell forces are self-equilibrated, so the scaffold is held by a statically
determinate 3-2-1 set of translations at three far-apart nodes (which then carry no force, to
round-off), and the rigid-body part of the solution is removed afterwards by a least-squares fit.
"""

from __future__ import annotations

import numpy as np

from pcslab.errors import InputError
from pcslab.fem.constraints import Constraints
from pcslab.geometry.select import FACES, face

SUPPORTS = ("fixed-z-faces", "free-floating")


def parse_supports(spec: str) -> list[str] | str:
    """``fixed-z-faces``, ``free-floating`` or a comma-separated list of face names to fix."""
    if spec == "fixed-z-faces":
        return ["z_min", "z_max"]
    if spec == "free-floating":
        return "free-floating"
    faces = [s.strip() for s in spec.split(",") if s.strip()]
    bad = [f for f in faces if f not in FACES]
    if bad or not faces:
        raise InputError(f"supports {spec!r} is not one of {SUPPORTS} nor a comma-separated list of faces from {FACES}")
    twice = sorted({f for f in faces if faces.count(f) > 1})
    if twice:
        raise InputError(f"supports {spec!r} names {', '.join(twice)} more than once")
    return faces


def three_two_one(nodes: np.ndarray) -> Constraints:
    """Six translations at three far-apart, non-collinear nodes: removes rigid motion, no stress."""
    centre = nodes.mean(axis=0)
    a = int(np.argmax(np.linalg.norm(nodes - centre, axis=1)))
    b = int(np.argmax(np.linalg.norm(nodes - nodes[a], axis=1)))
    ab = nodes[b] - nodes[a]
    off = np.linalg.norm(np.cross(nodes - nodes[a], ab), axis=1)
    c = int(np.argmax(off))
    normal = np.cross(ab, nodes[c] - nodes[a])
    along = int(np.argmax(np.abs(ab)))
    across = [k for k in range(3) if k != along]
    names = ("ux", "uy", "uz")
    return (
        Constraints()
        .fix([a], "translations")
        .fix([b], [names[k] for k in across])
        .fix([c], names[int(np.argmax(np.abs(normal)))])
    )


def cell_supports(mesh, spec: str) -> tuple[Constraints, bool]:
    """Constraints for ``spec`` and whether the model is free floating."""
    kind = parse_supports(spec)
    if kind == "free-floating":
        return three_two_one(mesh.nodes), True
    bc = Constraints()
    for name in kind:
        bc = bc.fix(face(mesh, name), "all")
    return bc, False


class RigidMotionFit:
    """The least-squares rigid motion ``u = t + w x (X - c)`` of a node set's translations, its
    pseudo-inverse worked out once (a culture removes it at every time step)."""

    def __init__(self, nodes: np.ndarray):
        n = len(nodes)
        r = nodes - nodes.mean(axis=0)
        # rigid translation field basis (3n, 6): columns t_x, t_y, t_z, w_x, w_y, w_z
        B = np.zeros((n, 3, 6))
        B[:, :, :3] = np.eye(3)
        eye = np.eye(3)
        for k in range(3):
            B[:, :, 3 + k] = np.cross(eye[k], r)
        self.B = B.reshape(3 * n, 6)
        self.pinv = np.linalg.pinv(self.B)  # (6, 3n)
        self.n = n

    def remove(self, U: np.ndarray) -> np.ndarray:
        """``U (n_dofs, k)`` less the rigid motion that best fits its translations (rotations lose
        ``w`` too)."""
        k = U.shape[1]
        Un = U.reshape(self.n, 6, k)
        coef = self.pinv @ Un[:, :3, :].reshape(3 * self.n, k)
        out = Un.copy()
        out[:, :3, :] -= (self.B @ coef).reshape(self.n, 3, k)
        out[:, 3:, :] -= coef[3:][None, :, :]
        return out.reshape(-1, k)


def remove_rigid_motion(nodes: np.ndarray, U: np.ndarray) -> np.ndarray:
    """Subtract from ``U (n_dofs, k)`` the rigid motion that best fits its translations.

    Least squares over all nodes of ``u = t + w x (X - c)``; rotations lose ``w`` too.
    """
    return RigidMotionFit(nodes).remove(U)


def contraction_plane(supports: str) -> tuple[str, str]:
    """The cross-section whose area change is %AC: the axes without fixed faces (x, y by default)."""
    kind = parse_supports(supports)
    if kind == "free-floating":
        return ("x", "y")
    free = [a for a in "xyz" if not any(f.startswith(a) for f in kind)]
    if len(free) < 2:
        raise InputError(
            f"supports {supports!r} leave fewer than two axes free: %AC (the area change of the "
            "cross-section spanned by two free axes) is not defined"
        )
    return tuple(free[:2])
