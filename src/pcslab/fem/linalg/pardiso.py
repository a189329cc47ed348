"""Intel MKL PARDISO through pypardiso: the fastest factorisation measured here (x86-64 only).

``PardisoFactor``: real symmetric positive definite (mtype 2), 12x CHOLMOD on a 77,000-dof
lattice (docs/benchmarks.md). ``PardisoLU``: general, possibly indefinite, slightly unsymmetric
tangents (mtype 11), its ordering and symbolic factorisation done once per sparsity pattern; with
``symmetric=True`` the symmetric part's LDL^T (mtype -2, Bunch-Kaufman pivoting), for tangents
that are symmetric at equilibrium: 0.25 s against 0.44 s on 149,382 dofs.
"""

from __future__ import annotations

import glob
import os
import sys

import numpy as np
import scipy.sparse as sp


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


#: iparm entries (0-based) changed from MKL's defaults (``pardisoinit``)
REFINEMENT_STEPS, ZERO_BASED = 7, 34


def _new_solver(mtype: int):
    """A pypardiso handle with MKL's defaults for ``mtype`` (``pardisoinit``), but two changes:

    - iterative refinement only where pivots were perturbed (``iparm[7] = 0``). MKL's default, two
      steps after every solve, tripled a solve's time (107 against 34 ms on 149,382 dofs, LDL^T)
      for a relative residual of 6e-12 against 9e-12; Newton's own iterations correct the rest;
    - zero-based indices (``iparm[34] = 1``), so a CSR matrix is passed as it is, not copied."""
    import ctypes

    import pypardiso

    solver = pypardiso.PyPardisoSolver(mtype=mtype)
    init = solver.libmkl.pardisoinit
    init.restype = None
    init(
        solver.pt.ctypes.data_as(ctypes.c_void_p),
        ctypes.byref(ctypes.c_int32(mtype)),
        solver.iparm.ctypes.data_as(ctypes.POINTER(ctypes.c_int32)),
    )
    solver.iparm[REFINEMENT_STEPS] = 0
    solver.iparm[ZERO_BASED] = 1
    return solver


def _pardiso_phase(solver, A: sp.csr_matrix, b: np.ndarray, phase: int) -> np.ndarray:
    """Run one PARDISO phase (12 analyse + factorise, 22 factorise, 33 solve) on ``A`` (CSR,
    sorted indices); ``b`` in column-major order, as PARDISO reads several right-hand sides.

    pypardiso's public ``solve`` always re-analyses, and its call copies the index arrays to
    one-based ones; reusing the analysis of a sparsity pattern (phase 22 alone, half the cost)
    with zero-based indices (:func:`_new_solver`) needs the MKL function it wraps. This is the
    one place that calls it.
    """
    import ctypes

    from pypardiso.pardiso_wrapper import PyPardisoError

    if phase == 12 and not np.diff(A.indptr).all():  # PARDISO would crash on it
        raise ValueError("the matrix is singular: it has an empty row")
    ia = np.asarray(A.indptr, dtype=np.int32)
    ja = np.asarray(A.indices, dtype=np.int32)
    data = np.asarray(A.data, dtype=np.float64)
    b = np.asfortranarray(b, dtype=np.float64)
    x = np.zeros_like(b)
    error = ctypes.c_int32(0)
    int_p, double_p = ctypes.POINTER(ctypes.c_int32), ctypes.POINTER(ctypes.c_double)
    solver._mkl_pardiso(
        solver.pt.ctypes.data_as(ctypes.POINTER(solver._pt_type[0])),
        ctypes.byref(ctypes.c_int32(1)),  # maxfct
        ctypes.byref(ctypes.c_int32(1)),  # mnum
        ctypes.byref(ctypes.c_int32(solver.mtype)),
        ctypes.byref(ctypes.c_int32(phase)),
        ctypes.byref(ctypes.c_int32(A.shape[0])),
        data.ctypes.data_as(double_p),
        ia.ctypes.data_as(int_p),
        ja.ctypes.data_as(int_p),
        solver.perm.ctypes.data_as(int_p),
        ctypes.byref(ctypes.c_int32(1 if b.ndim == 1 else b.shape[1])),  # right-hand sides
        solver.iparm.ctypes.data_as(int_p),
        ctypes.byref(ctypes.c_int32(0)),  # no messages
        b.ctypes.data_as(double_p),
        x.ctypes.data_as(double_p),
        ctypes.byref(error),
    )
    if error.value != 0:
        raise PyPardisoError(error.value)
    return np.ascontiguousarray(x)


class PardisoFactor:
    """MKL PARDISO, real symmetric positive definite (mtype 2): it reads the upper triangle."""

    name = "pardiso"

    def __init__(self, K: sp.spmatrix):
        _locate_mkl()
        self._A = sp.triu(K, format="csr")
        self._A.sort_indices()
        self.n = K.shape[0]
        self._solver = _new_solver(mtype=2)
        _pardiso_phase(self._solver, self._A, np.zeros((self.n, 1)), 12)

    def solve(self, b: np.ndarray) -> np.ndarray:
        # the solve phase alone: pypardiso's public solve first hashes the whole matrix (SHA-1 of
        # its arrays) to tell whether it is the factorised one, which cost 2x the solve itself
        # (50 against 17 ms on 28,218 dofs, a culture's one solve per time step)
        return _pardiso_phase(self._solver, self._A, np.asfortranarray(b, dtype=np.float64), 33)

    def __del__(self):
        try:
            self._solver.free_memory(everything=True)
        except Exception:  # noqa: BLE001, S110 - interpreter shutdown
            pass


class PardisoLU:
    """PARDISO LU of general tangents, one handle reused: the analysis (ordering, symbolic
    factorisation, scaling and matching from the first matrix) is done once per sparsity pattern;
    each new matrix of that pattern is only factorised numerically. ``reset`` forgets the
    analysis (after a failed step); a new pattern releases the old factors first. A ``solve`` of
    replaced factors is refused.

    ``symmetric``: factorise the symmetric part ``(K + K^T) / 2`` instead (LDL^T, mtype -2). For a
    tangent that is symmetric at equilibrium (corotational beams under conservative loads; Simo &
    Vu-Quoc 1986) its steps differ from Newton's by the asymmetry, which vanishes with the
    residual: Newton still converges, on the same residual test, to the same state.
    """

    name = "pardiso"

    def __init__(self, symmetric: bool = False):
        _locate_mkl()
        from pcslab.fem.blocks import UpperSymmetricPart

        self.symmetric = bool(symmetric)
        self._solver = _new_solver(mtype=-2 if self.symmetric else 11)
        self._symmetric_part = UpperSymmetricPart() if self.symmetric else None
        self._pattern = None
        self._generation = 0

    def factor(self, K: sp.spmatrix):
        from pcslab.fem.blocks import _same_pattern

        A = sp.csr_matrix(K)
        A.sort_indices()
        if self.symmetric:
            A = self._symmetric_part(A)
        same = _same_pattern(self._pattern, A)
        try:
            if same:
                _pardiso_phase(self._solver, A, np.zeros((A.shape[0], 1)), 22)
            else:
                self.reset()
                _pardiso_phase(self._solver, A, np.zeros((A.shape[0], 1)), 12)
                self._pattern = (A.indptr.copy(), A.indices.copy())
        except Exception:
            self.reset()  # no factors to reuse after a failure
            raise
        self._generation += 1
        generation, solver = self._generation, self._solver

        def solve(b):
            if generation != self._generation:
                raise RuntimeError("these factors were replaced by a later factorisation")
            return _pardiso_phase(solver, A, np.asfortranarray(b, dtype=np.float64), 33)

        return solve

    def retry(self):
        """Before a failed step's retry: LU's analysis is redone, its scaling and matching taken
        from the retry's values; LDL^T's, which has neither (MKL's defaults for mtype -2), depends
        on the sparsity pattern alone and is kept."""
        if not self.symmetric:
            self.reset()

    def reset(self):
        """Forget the analysis: the next factorisation redoes it."""
        if self._pattern is not None:
            self._pattern = None
            self._solver.free_memory(everything=True)

    def __del__(self):
        try:
            if self._pattern is not None:
                self._solver.free_memory(everything=True)
        except Exception:  # noqa: BLE001, S110 - interpreter shutdown
            pass
