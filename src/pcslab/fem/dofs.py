"""Degrees of freedom: 6 per node, ``dof = 6 * node + k`` with k in (ux, uy, uz, rx, ry, rz)."""

from __future__ import annotations

import numpy as np

from pcslab.errors import InputError, whole_numbers

DOFS_PER_NODE = 6
DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
TRANSLATIONS = ("ux", "uy", "uz")
ROTATIONS = ("rx", "ry", "rz")


def dof_components(dofs) -> list[int]:
    """``"all"``, ``"translations"``, ``"rotations"``, one name or a list of names -> indices k."""
    if isinstance(dofs, str):
        named = {"all": DOF_NAMES, "translations": TRANSLATIONS, "rotations": ROTATIONS}
        dofs = named.get(dofs, (dofs,))
    out = []
    for d in dofs:
        if d not in DOF_NAMES:
            raise InputError(f"unknown dof {d!r}; choose from {DOF_NAMES}, 'all', 'translations', 'rotations'")
        out.append(DOF_NAMES.index(d))
    return out


def node_indices(nodes) -> np.ndarray:
    """``nodes`` as node ids ``(n,)`` (:func:`~pcslab.errors.whole_numbers`: a boolean mask is
    refused, since without the model's node count one of the wrong length would pass)."""
    return whole_numbers("node ids", nodes)


def node_dofs(nodes, dofs="all") -> np.ndarray:
    """Global dof indices of ``dofs`` components at ``nodes`` (:func:`node_indices`),
    ``(len(nodes) * len(dofs),)``."""
    nodes = node_indices(nodes)
    comps = np.asarray(dof_components(dofs), dtype=np.int64)
    return (DOFS_PER_NODE * nodes[:, None] + comps[None, :]).reshape(-1)


def element_dofs(elements: np.ndarray) -> np.ndarray:
    """Dofs of two-node elements, ``(e, 12)``: node i's six, then node j's six."""
    k = np.arange(DOFS_PER_NODE)
    return np.concatenate([DOFS_PER_NODE * elements[:, :1] + k, DOFS_PER_NODE * elements[:, 1:2] + k], axis=1)


def nodal(vector: np.ndarray) -> np.ndarray:
    """A dof vector ``(6 n,)`` as ``(n, 6)`` rows of ux uy uz rx ry rz (a view)."""
    return np.asarray(vector).reshape(-1, DOFS_PER_NODE)


def nodal_translations(vector: np.ndarray) -> np.ndarray:
    """The translations ``(n, 3)`` of a dof vector ``(6 n,)`` (a view)."""
    return nodal(vector)[:, :3]
