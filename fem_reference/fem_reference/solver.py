r"""The sparse direct solvers under the reference: every call into MKL PARDISO goes through here.

PARDISO solves :math:`A x = b` in phases (Intel oneMKL Developer Reference, ``pardiso``):
11 the fill-reducing ordering and symbolic factorisation, 22 the numeric factorisation,
33 the solve (331, 332, 333 its forward, diagonal and backward substitutions), combinations
such as 12, 13 and 23, 0 / -1 to release the factor / all memory. Its cost is set by the
factor's fill, not by the right-hand side: phase 11 depends only on the sparsity pattern,
phase 22 on the values, and phase 33 is cheap, so the solvers here analyse a pattern once and
refactor or resolve on it.

Why pypardiso's private members
    pypardiso's public API (``spsolve``, ``PyPardisoSolver.factorize`` / ``solve``) runs only
    the phases 12, 13 and 33, and decides whether to refactor by comparing a stored copy of
    the matrix. The reference needs phase 11 alone (analysis kept while the values change),
    22 and 23 on that analysis, and the Schur-complement mode (``iparm[35] = 2`` with a
    ``perm`` vector marking the condensed rows), which the public API cannot express.
    :class:`Pardiso` therefore drives ``PyPardisoSolver._call_pardiso`` with the phase set by
    ``set_phase``, and :class:`SchurPardiso` calls the MKL entry point that pypardiso loaded
    (``PyPardisoSolver._mkl_pardiso``, the ``pardiso`` symbol of ``libmkl`` with pypardiso's
    ``argtypes``) and ``libmkl.pardisoinit`` directly. Checked against pypardiso 0.4.7 (pinned
    in ``fem_reference/requirements.txt``): ``_call_pardiso(A, b)`` passes one-based copies of
    ``A.indptr`` / ``A.indices``, ``nrhs = b.shape[1]`` and returns ``x`` in C order;
    ``_check_A`` sorts the indices, refuses empty rows and sets ``iparm[12]`` (CSR or CSC);
    ``free_memory(everything=True)`` runs phase -1. A new pypardiso must be checked against
    these before the pin is raised.

Where MKL is missing (not x86-64), :func:`direct_solver_available` is false; :func:`sparse_solve`
and :class:`TangentSolver` then use SuperLU and the elasticity solvers use AMG
(:func:`fem_reference.elasticity.make_solver`).
"""

from __future__ import annotations

import ctypes

import numpy as np
import scipy.sparse as sp


class SolverError(RuntimeError):
    """A linear solver failed or did not converge."""


def direct_solver_available() -> bool:
    """Whether MKL PARDISO can be loaded (``pypardiso`` and the ``mkl`` runtime)."""
    try:
        import pypardiso

        pypardiso.PyPardisoSolver()
        return True
    except Exception:  # ImportError, or OSError from a missing shared library
        return False


class Pardiso:
    """One PARDISO handle of matrix type ``mtype`` (2: real symmetric positive definite, upper
    triangle given; 11: real non-symmetric), run phase by phase.

    The handle keeps PARDISO's internal state (ordering, factor) between calls: phase 11 on a
    matrix, then any number of phase 22 / 33 / 23 calls on matrices of the same pattern.
    """

    def __init__(self, mtype: int):
        import pypardiso

        self._solver = pypardiso.PyPardisoSolver(mtype=mtype)

    def check(self, A: sp.csr_matrix) -> None:
        """pypardiso's checks of ``A``: square, CSR or CSC (sets ``iparm[12]``), float64, no
        empty row; sorts its indices in place."""
        self._solver._check_A(A)

    def run(self, phase: int, A: sp.csr_matrix, b: np.ndarray | None = None) -> np.ndarray:
        """Run PARDISO's ``phase`` on ``A`` with the right-hand sides ``b`` (n, nrhs) (Fortran
        order; zeros (n, 1) if None); returns ``x`` (n, nrhs), meaningful for solve phases."""
        self._solver.set_phase(phase)
        if b is None:
            b = np.zeros((A.shape[0], 1))
        return self._solver._call_pardiso(A, b)

    def release(self) -> None:
        """Free all of PARDISO's memory of this handle (phase -1)."""
        self._solver.free_memory(everything=True)


class SchurPardiso:
    r"""A PARDISO handle of a real symmetric positive definite matrix (type 2, ``upper`` its
    upper triangle, CSR) in Schur-complement mode (``iparm[35] = 2``): the rows ``schur``
    (int array, positions in the matrix) are eliminated last, phase 22 returns their dense
    Schur complement and leaves the partial factor of the others for phases 331-333.

    :meth:`run` passes ``b`` and ``x`` (float arrays, length n, or n x n for the Schur
    complement after phases 11 / 22) as they are.
    """

    def __init__(self, upper: sp.csr_matrix, schur: np.ndarray):
        import pypardiso

        self._upper = upper
        self._n = upper.shape[0]
        self._ia = upper.indptr.astype(np.int32) + 1  # PARDISO's default one-based indexing
        self._ja = upper.indices.astype(np.int32) + 1
        self._perm = np.zeros(self._n, dtype=np.int32)
        self._perm[schur] = 1  # the rows of the Schur complement
        self._lib = pypardiso.PyPardisoSolver(mtype=2)  # finds and loads mkl_rt
        self._pt = np.zeros(64, dtype=np.int64)
        self._iparm = np.zeros(64, dtype=np.int32)
        self._lib.libmkl.pardisoinit(self._pt.ctypes.data_as(ctypes.c_void_p),
                                     ctypes.byref(ctypes.c_int32(2)),
                                     self._iparm.ctypes.data_as(ctypes.c_void_p))
        self._iparm[35] = 2  # Schur complement and partial factorisation

    def run(self, phase: int, b: np.ndarray, x: np.ndarray) -> None:
        """Run PARDISO's ``phase`` with the right-hand side ``b`` into ``x``; raises
        :class:`SolverError` on PARDISO's error code."""
        ct = ctypes
        P = ct.POINTER
        err = ct.c_int32(0)
        self._lib._mkl_pardiso(
            self._pt.ctypes.data_as(P(ct.c_int64)), ct.byref(ct.c_int32(1)), ct.byref(ct.c_int32(1)),
            ct.byref(ct.c_int32(2)), ct.byref(ct.c_int32(phase)), ct.byref(ct.c_int32(self._n)),
            self._upper.data.ctypes.data_as(P(ct.c_double)), self._ia.ctypes.data_as(P(ct.c_int32)),
            self._ja.ctypes.data_as(P(ct.c_int32)), self._perm.ctypes.data_as(P(ct.c_int32)),
            ct.byref(ct.c_int32(1)), self._iparm.ctypes.data_as(P(ct.c_int32)), ct.byref(ct.c_int32(0)),
            b.ctypes.data_as(P(ct.c_double)), x.ctypes.data_as(P(ct.c_double)), ct.byref(err))
        if err.value != 0:
            raise SolverError(f"PARDISO phase {phase} failed with error {err.value}")

    def release(self) -> None:
        """Free all of PARDISO's memory of this handle (phase -1)."""
        self.run(-1, np.zeros(1), np.zeros(1))


def sparse_solve(A: sp.spmatrix, b: np.ndarray, lu: bool = False) -> np.ndarray:
    """``x`` with ``A x = b`` for a square sparse ``A``: one ``pypardiso.spsolve`` (real
    non-symmetric PARDISO, phases 12 and 33) where MKL is installed, else (or with ``lu``)
    SuperLU (``scipy.sparse.linalg.spsolve``)."""
    if not lu:
        try:
            import pypardiso
        except ImportError:  # no MKL
            pass
        else:
            return pypardiso.spsolve(A, b)
    import scipy.sparse.linalg as sla

    return sla.spsolve(A.tocsc(), b)


def solve_clamped(K: sp.spmatrix, fixed: np.ndarray, f: np.ndarray, lu: bool = False) -> np.ndarray:
    """The full solution ``u`` of ``K u = f`` with ``u = 0`` on the DOFs ``fixed``, by one
    :func:`sparse_solve` of the free block (SuperLU with ``lu``)."""
    n = K.shape[0]
    mask = np.ones(n, dtype=bool)
    mask[np.asarray(fixed, dtype=np.int64)] = False
    free = np.flatnonzero(mask)
    Kf = K[free][:, free]
    u = np.zeros(n)
    u[free] = sparse_solve(Kf if lu else Kf.tocsr(), f[free], lu=lu)
    return u


class TangentSolver:
    r"""Solves :math:`K\,x = b` for a sequence of matrices that share one sparsity pattern
    (MKL PARDISO, real non-symmetric matrix type 11 as :func:`pypardiso.spsolve`), doing the
    fill-reducing ordering and symbolic factorisation (phase 11) only when the pattern
    changes, and only the numeric factorisation and solve (phase 23) otherwise.

    Newton's method (:mod:`fem_reference.newton`) factors up to
    1 + :data:`~fem_reference.newton.CONTACT_PREDICTIONS` tangents of one fixed pattern per
    iteration; the analysis is a large share of a fresh ``pypardiso.spsolve``, so keeping it
    roughly halves the cost of an iteration (measured in ``reports/large_deformation/README.md``,
    "What the solver change was and what it costs"). The ordering depends on the pattern
    alone, so the solutions are those of ``pypardiso.spsolve`` up to round-off
    (``tests/test_hyperelastic.py`` compares them with SuperLU's). Without MKL, SuperLU on
    every call.
    """

    def __init__(self):
        self.analyses = 0
        self.factorisations = 0
        self._key = None
        try:
            import pypardiso  # noqa: F401
        except ImportError:
            self._pardiso = None
        else:
            self._pardiso = Pardiso(mtype=11)

    def solve(self, A: sp.csr_matrix, b: np.ndarray) -> np.ndarray:
        if self._pardiso is None:
            self.factorisations += 1
            return sparse_solve(A, b)
        A = A.tocsr()
        A.sort_indices()
        ps = self._pardiso
        ps.check(A)  # CSR flag, sorted indices, no empty rows
        key = (A.shape[0], A.indptr.tobytes(), A.indices.tobytes())
        if key != self._key:
            ps.run(11, A)
            self._key = key
            self.analyses += 1
        x = ps.run(23, A, np.asfortranarray(np.asarray(b, dtype=float).reshape(-1, 1)))
        self.factorisations += 1
        return x.ravel()

    def release(self) -> None:
        """Free PARDISO's memory (the next solve analyses again)."""
        if self._pardiso is not None and self._key is not None:
            self._pardiso.release()
        self._key = None
