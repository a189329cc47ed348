"""Global stiffness assembly: batched element matrices -> one COO -> CSR conversion."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from pcslab.fem.beam import global_stiffness
from pcslab.fem.dofs import element_dofs


def assemble_matrix(elements: np.ndarray, k_global: np.ndarray, n_dofs: int) -> sp.csr_matrix:
    """Sum element matrices ``(e, 12, 12)`` into an ``(n_dofs, n_dofs)`` CSR matrix."""
    dofs = element_dofs(elements)
    rows = np.broadcast_to(dofs[:, :, None], k_global.shape).reshape(-1)
    cols = np.broadcast_to(dofs[:, None, :], k_global.shape).reshape(-1)
    K = sp.coo_matrix((k_global.reshape(-1), (rows, cols)), shape=(n_dofs, n_dofs)).tocsr()
    K.sum_duplicates()
    return K


def stiffness_matrix(model) -> sp.csr_matrix:
    """The model's global stiffness matrix (symmetric, singular until supported)."""
    return assemble_matrix(model.elements, global_stiffness(model.properties), model.n_dofs)
