"""Sparse SPD factorisations behind one interface: factor once, solve any number of right-hand sides.

``pardiso``: Intel MKL PARDISO (``pypardiso``), symmetric positive definite mode, the default
where MKL exists (x86-64): fastest measured, 12x CHOLMOD on a 77,000-dof lattice
(``docs/benchmarks.md``). ``cholmod``: CHOLMOD's Cholesky through ``cholespy``, the default
elsewhere. ``splu``: scipy's SuperLU with a symmetric ordering, the fallback that works wherever
scipy does.
"""

from __future__ import annotations

import glob
import logging
import os
import sys

import numpy as np
import scipy.sparse as sp

log = logging.getLogger(__name__)

BACKENDS = ("auto", "pardiso", "cholmod", "splu")


def _locate_mkl() -> None:
    """Set MKL up before it loads: bit-for-bit reproducible results whatever else the machine is
    doing (conditional numerical reproducibility, a fixed thread count), and point pypardiso at the
    MKL runtime installed beside this Python so that it does not search the file system (0.5 s) at
    import and for every new solver."""
    os.environ.setdefault("MKL_CBWR", "AUTO")
    os.environ.setdefault("MKL_DYNAMIC", "FALSE")
    if "PYPARDISO_MKL_RT" in os.environ:
        return
    found = sorted(glob.glob(os.path.join(sys.prefix, "lib", "libmkl_rt.so*")))
    if found:
        os.environ["PYPARDISO_MKL_RT"] = found[-1]


class PardisoFactor:
    """MKL PARDISO, real symmetric positive definite (mtype 2): it reads the upper triangle."""

    name = "pardiso"

    def __init__(self, K: sp.spmatrix):
        _locate_mkl()
        import pypardiso

        self._A = sp.triu(K, format="csr")
        self._A.sort_indices()
        self.n = K.shape[0]
        self._solver = pypardiso.PyPardisoSolver(mtype=2)
        self._solver.factorize(self._A)

    def solve(self, b: np.ndarray) -> np.ndarray:
        return self._solver.solve(self._A, np.asarray(b, dtype=np.float64))

    def __del__(self):
        try:
            self._solver.free_memory(everything=True)
        except Exception:  # interpreter shutdown
            pass


class CholmodFactor:
    """CHOLMOD via cholespy, given the full symmetric matrix in CSR form."""

    name = "cholmod"

    def __init__(self, K: sp.spmatrix):
        from cholespy import CholeskySolverD, MatrixType

        K = sp.csr_matrix(K)
        self.n = K.shape[0]
        self._solver = CholeskySolverD(self.n, K.indptr.astype(np.int32), K.indices.astype(np.int32),
                                       K.data.astype(np.float64), MatrixType.CSR)

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.ascontiguousarray(b, dtype=np.float64)
        x = np.empty_like(b)
        self._solver.solve(b, x)
        return x


class SpluFactor:
    """scipy SuperLU with the minimum-degree ordering on A^T + A."""

    name = "splu"

    def __init__(self, K: sp.spmatrix):
        from scipy.sparse.linalg import splu

        self.n = K.shape[0]
        self._lu = splu(sp.csc_matrix(K), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                        options={"SymmetricMode": True})

    def solve(self, b: np.ndarray) -> np.ndarray:
        return self._lu.solve(np.asarray(b, dtype=np.float64))


class EmptyFactor:
    """Nothing to solve: every dof is prescribed."""

    name = "empty"

    def solve(self, b: np.ndarray) -> np.ndarray:
        return np.zeros_like(b, dtype=np.float64)


def factorize(K: sp.spmatrix, backend: str = "auto"):
    """Factor the SPD matrix ``K`` with the named backend (``auto`` tries cholmod, then splu)."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown solver backend {backend!r}; choose one of {BACKENDS}")
    if K.shape[0] == 0:
        return EmptyFactor()
    order = {"auto": (PardisoFactor, CholmodFactor, SpluFactor), "pardiso": (PardisoFactor,),
             "cholmod": (CholmodFactor,), "splu": (SpluFactor,)}[backend]
    for i, factor in enumerate(order):
        try:
            return factor(K)
        except (ImportError, OSError) as e:  # package missing, or MKL not loadable on this platform
            if i == len(order) - 1:
                raise
            log.info("%s not available (%s); trying the next backend", factor.name, e)
