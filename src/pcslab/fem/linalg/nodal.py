"""The near-null space of a frame, by node: what an iterative solver needs beyond the matrix.

A system solved on the free dofs of a 6-dof-per-node frame has, per node, up to six unknowns.
Multigrid aggregates whole nodes (block size 6) when every node keeps all six: the constrained
dofs are put back as decoupled identity rows (they do not change the free unknowns' solution) and
their near-null rows set to zero. ``NodalNearNull`` carries the rigid-body modes on the free dofs
and where those dofs sit among ``6 * n_nodes``; the node coordinates serve solvers that build the
modes themselves (PETSc's ``PCSetCoordinates``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from pcslab.fem.dofs import DOFS_PER_NODE


@dataclass(frozen=True, eq=False)
class NodalNearNull:
    """Rigid-body modes ``modes (n_free, 6)`` of the free dofs ``free (n_free,)`` of
    ``n_nodes`` nodes at ``coordinates (n_nodes, 3)`` (dof ``6 node + k``)."""

    modes: np.ndarray
    free: np.ndarray
    n_nodes: int
    coordinates: np.ndarray

    @property
    def n_blocked(self) -> int:
        return DOFS_PER_NODE * self.n_nodes

    def pad_matrix(self, A: sp.spmatrix) -> sp.csr_matrix:
        """``A`` on the free dofs -> on all ``6 n_nodes`` dofs, identity on the constrained ones."""
        A = sp.csr_matrix(A)
        n, free = self.n_blocked, self.free.astype(np.int32)
        coo = A.tocoo()
        fixed = np.setdiff1d(np.arange(n, dtype=np.int32), free)
        rows = np.concatenate([free[coo.row], fixed])
        cols = np.concatenate([free[coo.col], fixed])
        data = np.concatenate([coo.data, np.ones(len(fixed), dtype=A.dtype)])
        out = sp.csr_matrix((data, (rows, cols)), shape=(n, n))
        out.sum_duplicates()
        return out

    def pad_vectors(self, v: np.ndarray) -> np.ndarray:
        """Rows on the free dofs -> rows on all dofs (zero on the constrained ones)."""
        out = np.zeros((self.n_blocked, *v.shape[1:]), dtype=v.dtype)
        out[self.free] = v
        return out


def nodal_near_null(coordinates: np.ndarray, free: np.ndarray) -> NodalNearNull:
    """The six rigid motions about the centroid of ``coordinates``, restricted to ``free`` dofs."""
    from pcslab.fem.checks import rigid_body_modes

    modes = rigid_body_modes(coordinates, coordinates.mean(axis=0))[free]
    return NodalNearNull(modes, np.asarray(free), len(coordinates), coordinates)
