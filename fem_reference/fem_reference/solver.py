r"""The linear solvers of the reference: every call into MKL PARDISO goes through here, and the
constrained solvers of the linear reference (below) are built on it.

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
(:func:`make_solver`).

The constrained solvers of the linear reference
    Two solvers of the constrained system :math:`K u = f` (``K`` from
    :func:`fem_reference.elasticity.assemble_stiffness`) share one interface
    (:func:`make_solver`):

    - :class:`CholeskySolver`, the default where Intel MKL is installed (x86-64): a sparse
      Cholesky factorisation by MKL PARDISO (:class:`Pardiso`; nested-dissection ordering),
      factored once and solved by cheap substitutions for every right-hand side, and a contact
      active set refactors numerically on the ordering it already has. On the scenes' meshes
      it is faster than the AMG solve below (the costs measured are in
      ``fem_reference/README.md``).
    - :class:`DirichletSolver`: conjugate gradients preconditioned with smoothed-aggregation
      AMG (pyamg) using the six rigid-body modes as near-null space, much faster than SuperLU
      at the scenes' sizes; the fallback where MKL is missing.

    :class:`CondensedCholesky` condenses the factorisation onto a contact problem's candidate
    DOFs (:func:`make_contact_solver`).
"""

from __future__ import annotations

import ctypes
import os
import time
from dataclasses import dataclass, field

import numpy as np
import pyamg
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

    Newton's method (:mod:`fem_reference.large_deformation.newton`) factors up to
    1 + :data:`~fem_reference.large_deformation.newton.CONTACT_PREDICTIONS` tangents of one fixed pattern per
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


# ---------------------------------------------------------------------------------------------
# the constrained solvers of the linear reference

#: Relative residual at which CG stops: ||r|| <= RTOL ||b||.
RTOL = 1e-9


@dataclass
class SolveInfo:
    """What one linear solve cost."""

    iterations: int = 0
    setup_seconds: float = 0.0
    solve_seconds: float = 0.0
    residual: float = 0.0
    history: list = field(default_factory=list)


def _free_blocks(K: sp.csr_matrix, fixed: np.ndarray):
    """The sorted fixed DOFs, the free DOFs, and the blocks ``K_ff``, ``K_fc`` of ``K``."""
    fixed = np.unique(np.asarray(fixed, dtype=np.int64))
    mask = np.ones(K.shape[0], dtype=bool)
    mask[fixed] = False
    free = np.flatnonzero(mask)
    Kf = K[free]
    return fixed, free, Kf[:, free].tocsr(), Kf[:, fixed].tocsr()


def _positions_in(free: np.ndarray, extra: np.ndarray) -> np.ndarray:
    """Positions of the DOFs ``extra`` among the sorted ``free`` ones; every one must be free."""
    pos = np.searchsorted(free, extra)
    if np.any(pos >= free.size) or np.any(free[np.minimum(pos, free.size - 1)] != extra):
        raise ValueError("extra DOFs must be free DOFs of this solver")
    return pos


class DirichletSolver:
    """Solve :math:`K u = f` with prescribed values on a set of DOFs, by AMG-preconditioned CG.

    The AMG hierarchy is built once per set of constrained DOFs and reused for any right-hand
    side and prescribed values on that set.
    """

    method = "CG + smoothed-aggregation AMG (pyamg), rigid-body near-null space"

    def __init__(self, K: sp.csr_matrix, near_null: np.ndarray, fixed: np.ndarray):
        t0 = time.perf_counter()
        self.n = K.shape[0]
        self.K = K
        self.fixed, self.free, self.Kff, self.Kfc = _free_blocks(K, fixed)
        B = near_null[self.free]
        self.ml = pyamg.smoothed_aggregation_solver(
            self.Kff, B=B, symmetry="symmetric", strength="symmetric",
            smooth="jacobi", max_coarse=500)
        self.setup_seconds = time.perf_counter() - t0

    def solve(self, f: np.ndarray, fixed_values=None, x0=None) -> tuple[np.ndarray, SolveInfo]:
        """Return the full solution vector ``u`` (m) and the solve's cost.

        Parameters
        ----------
        f : array (N,)
            Load vector (N).
        fixed_values : array (len(fixed),) or None
            Prescribed displacement on the fixed DOFs (m); zero if None.
        x0 : array (N,) or None
            Initial guess (full vector).
        """
        t0 = time.perf_counter()
        u = np.zeros(self.n)
        if fixed_values is not None:
            u[self.fixed] = fixed_values
        rhs = f[self.free] - (self.Kfc @ u[self.fixed] if fixed_values is not None else 0.0)
        bnorm = np.linalg.norm(rhs)
        info = SolveInfo(setup_seconds=self.setup_seconds)
        if bnorm == 0.0:
            info.solve_seconds = time.perf_counter() - t0
            return u, info
        residuals: list[float] = []
        guess = None if x0 is None else x0[self.free]
        uf = self.ml.solve(rhs, x0=guess, tol=RTOL, accel="cg", maxiter=2000,
                           residuals=residuals)
        res = float(np.linalg.norm(rhs - self.Kff @ uf) / bnorm)
        info.iterations = len(residuals) - 1
        info.residual = res
        info.solve_seconds = time.perf_counter() - t0
        if not np.isfinite(res) or res > 1e3 * RTOL:
            raise SolverError(f"AMG-CG stopped at relative residual {res:.2e} after "
                              f"{info.iterations} iterations")
        u[self.free] = uf
        return u, info

    def solve_with(self, f: np.ndarray, extra: np.ndarray, extra_values: np.ndarray,
                   x0=None) -> tuple[np.ndarray, SolveInfo]:
        r"""Solve with the DOFs ``extra`` (a subset of the free DOFs) also prescribed, reusing
        this solver's AMG hierarchy (the fixed DOFs are held at zero).

        With :math:`D` the diagonal 0/1 mask of the DOFs that stay free and :math:`e` the
        prescribed values, CG solves :math:`(D K D + I - D) z = D (f - K e)` preconditioned by
        :math:`D M D + I - D` (:math:`M` the AMG V-cycle of the free block), and
        :math:`u = z + e`. Both operators are symmetric positive definite, and no matrix is
        sliced or set up again: this is what makes the contact active set cheap to iterate.
        """
        from scipy.sparse.linalg import LinearOperator, cg

        t0 = time.perf_counter()
        pos = _positions_in(self.free, extra)
        keep = np.ones(self.free.size)
        keep[pos] = 0.0
        e = np.zeros(self.free.size)
        e[pos] = extra_values
        rhs = keep * (f[self.free] - self.Kff @ e)
        n = self.free.size
        A = LinearOperator((n, n), matvec=lambda z: keep * (self.Kff @ (keep * z)) + (1.0 - keep) * z,
                           dtype=float)
        P = self.ml.aspreconditioner(cycle="V")
        M = LinearOperator((n, n), matvec=lambda r: keep * P.matvec(keep * r) + (1.0 - keep) * r,
                           dtype=float)
        z0 = None if x0 is None else keep * (x0[self.free])
        count = [0]

        def tick(_):
            count[0] += 1

        bnorm = np.linalg.norm(rhs)
        info = SolveInfo(setup_seconds=0.0)
        u = np.zeros(self.n)
        if bnorm == 0.0:
            u[self.free] = e
            info.solve_seconds = time.perf_counter() - t0
            return u, info
        z, flag = cg(A, rhs, x0=z0, rtol=RTOL, atol=0.0, maxiter=2000, M=M, callback=tick)
        res = float(np.linalg.norm(rhs - A.matvec(z)) / bnorm)
        info.iterations = count[0]
        info.residual = res
        info.solve_seconds = time.perf_counter() - t0
        if not np.isfinite(res) or res > 1e3 * RTOL:
            raise SolverError(f"CG with the reused AMG stopped at relative residual {res:.2e} "
                              f"after {info.iterations} iterations")
        u[self.free] = z + e
        return u, info


class CholeskySolver:
    r"""Solve :math:`K u = f` with prescribed values on a set of DOFs by a sparse Cholesky
    factorisation (MKL PARDISO through :class:`Pardiso`, matrix type 2:
    real symmetric positive definite, upper triangle given).

    The free block :math:`K_{ff}` is factored once. :meth:`solve_with` prescribes further DOFs by
    replacing their rows and columns with those of the identity *inside the same sparsity
    pattern* (explicit zeros kept), so that the refactorisation reuses the fill-reducing ordering
    and symbolic analysis (PARDISO phase 22) and the original factor stays available.
    """

    method = "sparse Cholesky (MKL PARDISO via pypardiso), nested-dissection ordering"

    def __init__(self, K: sp.csr_matrix, near_null: np.ndarray | None, fixed: np.ndarray):
        t0 = time.perf_counter()
        self.n = K.shape[0]
        self.K = K
        self.fixed, self.free, self.Kff, self.Kfc = _free_blocks(K, fixed)
        upper = sp.triu(self.Kff, format="csr")
        upper.sort_indices()
        self._upper = upper
        self._rows = np.repeat(np.arange(upper.shape[0]), np.diff(upper.indptr))
        self._pardiso = Pardiso(mtype=2)
        self._pardiso.run(11, upper)  # ordering and symbolic factorisation; numeric on first use
        self._current = b"unfactored"  # the extra DOFs of the factor held now (None: plain K_ff)
        self.setup_seconds = time.perf_counter() - t0
        self.factorisations = 0

    def _factor_for(self, pos: np.ndarray | None):
        key = None if pos is None else pos.tobytes()
        if key == self._current:
            return self._matrix
        if pos is None:
            A = self._upper
        else:
            A = self._upper.copy()
            kill = np.zeros(A.shape[0], dtype=bool)
            kill[pos] = True
            hit = kill[self._rows] | kill[A.indices]
            A.data[hit] = 0.0
            A.data[hit & (self._rows == A.indices)] = 1.0
        self._pardiso.run(22, A)
        self.factorisations += 1
        self._matrix = A
        self._current = key
        return A

    def _backsolve(self, A, rhs: np.ndarray) -> np.ndarray:
        if not np.any(rhs):
            return np.zeros_like(rhs)
        return self._pardiso.run(33, A, rhs.reshape(-1, 1)).ravel()

    def solve(self, f: np.ndarray, fixed_values=None, x0=None) -> tuple[np.ndarray, "SolveInfo"]:
        """Return the full solution ``u`` (m) and the solve's cost (see :class:`DirichletSolver`;
        ``x0`` is ignored)."""
        t0 = time.perf_counter()
        u = np.zeros(self.n)
        if fixed_values is not None:
            u[self.fixed] = fixed_values
        rhs = f[self.free] - (self.Kfc @ u[self.fixed] if fixed_values is not None else 0.0)
        A = self._factor_for(None)
        x = self._backsolve(A, rhs)
        bnorm = np.linalg.norm(rhs)
        res = float(np.linalg.norm(rhs - self.Kff @ x) / bnorm) if bnorm > 0 else 0.0
        info = SolveInfo(setup_seconds=self.setup_seconds, residual=res,
                         solve_seconds=time.perf_counter() - t0)
        if not np.isfinite(res) or res > 1e-8:
            raise SolverError(f"Cholesky solve left relative residual {res:.2e}")
        u[self.free] = x
        return u, info

    def solve_with(self, f: np.ndarray, extra: np.ndarray, extra_values: np.ndarray,
                   x0=None) -> tuple[np.ndarray, "SolveInfo"]:
        """Solve with the DOFs ``extra`` (free DOFs of this solver) also prescribed to
        ``extra_values`` (m), the fixed DOFs held at zero; ``x0`` is ignored."""
        t0 = time.perf_counter()
        pos = _positions_in(self.free, extra)
        order = np.argsort(pos)
        pos, vals = pos[order], np.asarray(extra_values, dtype=float)[order]
        e = np.zeros(self.free.size)
        e[pos] = vals
        rhs = f[self.free] - self.Kff @ e
        rhs[pos] = vals
        A = self._factor_for(pos)
        x = self._backsolve(A, rhs)
        keep = np.ones(self.free.size)
        keep[pos] = 0.0
        r = keep * (f[self.free] - self.Kff @ x)
        bnorm = np.linalg.norm(keep * (f[self.free] - self.Kff @ e))
        res = float(np.linalg.norm(r) / bnorm) if bnorm > 0 else 0.0
        info = SolveInfo(setup_seconds=0.0, residual=res, solve_seconds=time.perf_counter() - t0)
        if not np.isfinite(res) or res > 1e-8:
            raise SolverError(f"Cholesky solve with {pos.size} prescribed DOFs left relative "
                              f"residual {res:.2e}")
        u = np.zeros(self.n)
        u[self.free] = x
        return u, info

    def release(self):
        """Free PARDISO's factor memory."""
        self._pardiso.release()


class CondensedCholesky:
    r"""A sparse Cholesky factorisation of :math:`K_{ff}` that also condenses it onto a few
    free DOFs :math:`c` (MKL PARDISO's Schur-complement mode, ``iparm[35] = 2``, through
    :class:`SchurPardiso`).

    With the remaining free DOFs :math:`i`, PARDISO eliminates :math:`i` first and returns the
    dense Schur complement

    .. math:: S = K_{cc} - K_{ci} K_{ii}^{-1} K_{ic} \quad (\mathrm{N/m}),

    the stiffness seen at the DOFs :math:`c` when the others carry no load. Its partial factor
    then solves the full system for any :math:`u_c`: :meth:`expand` returns
    :math:`u_i = K_{ii}^{-1}(f_i - K_{ic} u_c)` by PARDISO's forward (331), diagonal (332) and
    backward (333) substitution phases with :math:`u_c` put in between. A contact problem on
    the DOFs :math:`c` is thereby a dense problem of their size, solved for every active set
    and depth with one factorisation, where :class:`CholeskySolver` refactors per active set.
    """

    method = ("sparse Cholesky (MKL PARDISO via pypardiso), nested-dissection ordering, "
              "Schur complement on the contact candidates")

    def __init__(self, K: sp.csr_matrix, fixed: np.ndarray, condensed: np.ndarray):
        t0 = time.perf_counter()
        self.n = K.shape[0]
        self.K = K
        self.fixed, self.free, self.Kff, self.Kfc = _free_blocks(K, fixed)
        condensed = np.asarray(condensed, dtype=np.int64)
        pos = _positions_in(self.free, condensed)
        if np.unique(pos).size != pos.size:
            raise ValueError("condensed DOFs must be distinct")
        order = np.argsort(pos)
        #: The condensed DOFs in the order of :attr:`S` (ascending DOF number).
        self.dofs = condensed[order]
        self._pos = pos[order]
        upper = sp.triu(self.Kff, format="csr")
        upper.sort_indices()
        nf = upper.shape[0]
        self._pardiso = SchurPardiso(upper, self._pos)
        ns = self._pos.size
        S = np.zeros(max(ns * ns, 1))
        self._pardiso.run(11, np.zeros(nf), S)
        self._pardiso.run(22, np.zeros(nf), S)
        #: The Schur complement (N/m), dense, rows and columns in the order of :attr:`dofs`.
        self.S = S[:ns * ns].reshape(ns, ns)
        self.factorisations = 1
        self.setup_seconds = time.perf_counter() - t0

    def expand(self, u_c: np.ndarray, f: np.ndarray | None = None) -> tuple[np.ndarray, SolveInfo]:
        """The full solution ``u`` (m) with ``u[dofs] = u_c``, the fixed DOFs at zero and the
        load ``f`` (N, full length; default none) on the other free DOFs, and its cost.

        The residual checked is that of the rows of the non-condensed free DOFs; the rows of
        :attr:`dofs` carry the reaction ``(K u)[dofs]``."""
        t0 = time.perf_counter()
        nf = self.free.size
        b = np.zeros(nf) if f is None else np.ascontiguousarray(f[self.free], dtype=float)
        y = np.zeros(nf)
        self._pardiso.run(331, b.copy(), y)
        z = np.zeros(nf)
        self._pardiso.run(332, y, z)
        z[self._pos] = u_c
        x = np.zeros(nf)
        self._pardiso.run(333, z, x)
        x[self._pos] = u_c  # exact by construction; set against round-off in the last phase
        keep = np.ones(nf, dtype=bool)
        keep[self._pos] = False
        r = (b - self.Kff @ x)[keep]
        scale = np.linalg.norm((self.Kff[:, self._pos] @ u_c)[keep]) + np.linalg.norm(b[keep])
        res = float(np.linalg.norm(r) / scale) if scale > 0 else 0.0
        info = SolveInfo(setup_seconds=0.0, residual=res, solve_seconds=time.perf_counter() - t0)
        if not np.isfinite(res) or res > 1e-8:
            raise SolverError(f"condensed Cholesky expansion left relative residual {res:.2e}")
        u = np.zeros(self.n)
        u[self.free] = x
        return u, info

    def release(self):
        """Free PARDISO's factor memory."""
        self._pardiso.release()


#: The solver kinds of :func:`make_solver`; ``SKELBENCH_SOLVER`` overrides the default.
SOLVERS = ("cholesky", "amg")


def solver_kind(kind: str | None = None) -> str:
    """``kind`` if given, else ``$SKELBENCH_SOLVER``, else ``"cholesky"`` where MKL is available
    and ``"amg"`` otherwise."""
    return kind or os.environ.get("SKELBENCH_SOLVER") or ("cholesky" if direct_solver_available() else "amg")


def make_solver(K: sp.csr_matrix, near_null: np.ndarray, fixed: np.ndarray, kind: str | None = None):
    """The constrained solver of ``kind`` (``"cholesky"`` or ``"amg"``); by default
    ``$SKELBENCH_SOLVER``, else ``"cholesky"`` where MKL is available and ``"amg"`` otherwise."""
    kind = solver_kind(kind)
    if kind == "cholesky":
        return CholeskySolver(K, near_null, fixed)
    if kind == "amg":
        return DirichletSolver(K, near_null, fixed)
    raise ValueError(f"unknown solver {kind!r} (one of {', '.join(SOLVERS)})")


def make_contact_solver(K: sp.csr_matrix, near_null: np.ndarray, fixed: np.ndarray,
                        candidates: np.ndarray, kind: str | None = None):
    """The solver of a contact problem whose candidate DOFs are ``candidates``: a
    :class:`CondensedCholesky` condensed on them where the solver kind (see
    :func:`make_solver`) is ``"cholesky"``, else the AMG :class:`DirichletSolver`."""
    kind = solver_kind(kind)
    if kind == "cholesky":
        return CondensedCholesky(K, fixed, candidates)
    return make_solver(K, near_null, fixed, kind)
