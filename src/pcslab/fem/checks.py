"""Find what would make a supported model singular, before any factorisation is tried.

A connected frame of beams with rigid joints has exactly six zero-energy modes, the rigid-body
motions. So the stiffness restricted to the free dofs is positive definite iff, in every
connected part of the mesh, the constrained dofs leave none of the six rigid motions free.
That is a rank test on a ``(n_constrained, 6)`` matrix per part: cheap and exact.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from pcslab.errors import ModelError
from pcslab.fem.dofs import DOFS_PER_NODE

MODE_NAMES = ("translation x", "translation y", "translation z", "rotation x", "rotation y", "rotation z")


def mesh_parts(n_nodes: int, elements: np.ndarray) -> tuple[int, np.ndarray]:
    """Number of connected parts and the part label of every node."""
    graph = sp.coo_matrix((np.ones(len(elements)), (elements[:, 0], elements[:, 1])), shape=(n_nodes, n_nodes))
    return connected_components(graph, directed=False)


def rigid_body_modes(nodes: np.ndarray, point: np.ndarray) -> np.ndarray:
    """The six rigid motions of ``nodes`` about ``point``, ``(6 * n, 6)``.

    Columns: translations x, y, z, then rotations about the axes through ``point``
    (displacement ``e_a x (X - point)``, rotation ``e_a``).
    """
    n = len(nodes)
    modes = np.zeros((n, DOFS_PER_NODE, 6))
    eye = np.eye(3)
    modes[:, 0:3, 0:3] = eye
    r = nodes - point
    for a in range(3):
        modes[:, 0:3, 3 + a] = np.cross(eye[a], r)
        modes[:, 3 + a, 3 + a] = 1.0
    return modes.reshape(n * DOFS_PER_NODE, 6)


def _reduced_row_echelon(basis: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Row-reduce ``(k, 6)`` rows so that axis-aligned modes come out as unit vectors."""
    m = basis.copy()
    row = 0
    for col in range(m.shape[1]):
        if row == len(m):
            break
        pivot = row + np.argmax(np.abs(m[row:, col]))
        if abs(m[pivot, col]) < tol:
            continue
        m[[row, pivot]] = m[[pivot, row]]
        m[row] /= m[row, col]
        others = np.arange(len(m)) != row
        m[others] -= np.outer(m[others, col], m[row])
        row += 1
    m[np.abs(m) < tol] = 0.0
    return m


def describe_mode(mode: np.ndarray) -> str:
    terms = [(c, MODE_NAMES[i]) for i, c in enumerate(mode) if abs(c) > 1e-9]
    if len(terms) == 1:
        return terms[0][1]
    return " + ".join(f"{c:.3g} {name}" for c, name in terms)


def free_rigid_modes(held_nodes_xyz: np.ndarray, held_components: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Rigid motions (rows, ``(k, 6)``) of a part that its constrained dofs do not stop.

    ``held_nodes_xyz`` ``(c, 3)`` are the coordinates of each constrained dof's node and
    ``held_components`` ``(c,)`` its component (0..5).
    """
    if len(held_components) == 0:
        return np.eye(6)
    modes = rigid_body_modes(held_nodes_xyz, point).reshape(-1, DOFS_PER_NODE, 6)
    rows = modes[np.arange(len(held_components)), held_components]
    # eigenvectors of the 6 x 6 Gram matrix with (near) zero eigenvalue span the free motions
    length = float(np.abs(held_nodes_xyz - point).max()) or 1.0
    scale = np.array([1.0] * 3 + [1.0 / length] * 3)  # rotations in units of displacement
    gram = (rows * scale).T @ (rows * scale)
    w, v = np.linalg.eigh(gram)
    null = v[:, w <= 1e-10 * max(w.max(), 1.0)].T * scale
    return _reduced_row_echelon(null) if len(null) else null


def check_supports(nodes: np.ndarray, elements: np.ndarray, constrained_dofs: np.ndarray) -> None:
    """Raise :class:`ModelError` naming every unconstrained rigid-body mode of every mesh part."""
    n_parts, labels = mesh_parts(len(nodes), elements)
    constrained_node = constrained_dofs // DOFS_PER_NODE
    problems = []
    sizes = np.bincount(labels)
    for part in range(n_parts):
        held = constrained_dofs[labels[constrained_node] == part]
        held_node = held // DOFS_PER_NODE
        if len(held):
            point = nodes[np.unique(held_node)].mean(axis=0)
        else:
            point = nodes[labels == part].mean(axis=0)
        free = free_rigid_modes(nodes[held_node], held % DOFS_PER_NODE, point)
        if len(free):
            names = ", ".join(describe_mode(m) for m in free)
            where = "" if n_parts == 1 else f"part {part + 1} of {n_parts} ({sizes[part]} nodes): "
            about = np.array2string(point, precision=4, separator=", ")
            problems.append(
                f"{where}{len(free)} rigid-body mode{'s' if len(free) > 1 else ''} "
                f"unconstrained: {names} (rotations about {about} um)"
            )
    if problems:
        head = "" if n_parts == 1 else f"the mesh has {n_parts} disconnected parts (sizes {sizes.tolist()}); "
        raise ModelError(
            "model is singular: "
            + head
            + "; ".join(problems)
            + "; hold those motions (a cell run: --supports, or free-floating; a compression: rough plates, "
            "or a specimen of 2 cells or more per side)"
        )
