r"""Small-strain isotropic linear elasticity on quadratic tetrahedra (scikit-fem).

Find :math:`u \in V_h` (m) with :math:`u = \bar u` on the clamped boundary and

.. math:: \int_\Omega \sigma(u) : \varepsilon(v)\,dx = \int_{\Gamma_N} t \cdot v\,ds
          \quad \forall v, \qquad
          \sigma = \lambda\,\mathrm{tr}(\varepsilon) I + 2\mu\,\varepsilon, \quad
          \varepsilon = \tfrac12 (\nabla u + \nabla u^T),

with Lamé parameters :math:`\lambda = E\nu/((1+\nu)(1-2\nu))`, :math:`\mu = E/(2(1+\nu))` (Pa)
and traction :math:`t` (Pa). :math:`V_h` is the vector P2 space on an isoparametric
:class:`skfem.MeshTet2`; quadrature of order 2 integrates the stiffness of straight-sided P2
elements exactly (order 3 and 4 rules on tetrahedra have negative weights).

The stiffness is assembled in element chunks (assembly, not the solve, sets peak memory). Two
solvers of the constrained system share one interface (:func:`make_solver`):

- :class:`CholeskySolver`, the default where Intel MKL is installed (x86-64): a sparse Cholesky
  factorisation by MKL PARDISO (:mod:`fem_reference.solver`; nested-dissection ordering),
  factored once and solved by cheap substitutions for every right-hand side, and a contact
  active set refactors numerically on the ordering it already has. On the scenes' meshes it is
  faster than the AMG solve below (the costs measured are in ``fem_reference/README.md``).
- :class:`DirichletSolver`: conjugate gradients preconditioned with smoothed-aggregation AMG
  (pyamg) using the six rigid-body modes as near-null space, much faster than SuperLU at the
  scenes' sizes; the fallback where MKL is missing.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np
import pyamg
import scipy.sparse as sp
import skfem
from skfem.helpers import ddot, sym_grad, trace, eye
from skfem.models.elasticity import lame_parameters

from .solver import Pardiso, SchurPardiso, SolverError, direct_solver_available

#: Relative residual at which CG stops: ||r|| <= RTOL ||b||.
RTOL = 1e-9


def vector_p2_basis(mesh: skfem.MeshTet2, elements=None) -> skfem.Basis:
    """The vector P2 basis of ``mesh`` (optionally restricted to ``elements``)."""
    kw = {} if elements is None else {"elements": elements}
    return skfem.Basis(mesh, skfem.ElementVector(skfem.ElementTetP2()), intorder=2, **kw)


def assemble_stiffness(mesh: skfem.MeshTet2, young: float, poisson: float,
                       chunk: int = 8000) -> sp.csr_matrix:
    r"""Assemble the stiffness matrix :math:`K` (N/m) in chunks of ``chunk`` elements.

    The element matrices are :math:`K^e_{ij} = \sum_q w_q |J_q|\,(2\mu\,\varepsilon(\phi_i):
    \varepsilon(\phi_j) + \lambda\,\mathrm{tr}\,\varepsilon(\phi_i)\,\mathrm{tr}\,
    \varepsilon(\phi_j))`, computed from scikit-fem's basis gradients as one batched product
    :math:`A A^T` per chunk; this equals ``skfem.asm`` of the weak form (checked in
    ``tests/test_elasticity.py``) and is several times faster.

    Parameters
    ----------
    mesh : skfem.MeshTet2
    young : float
        Young's modulus E (Pa).
    poisson : float
        Poisson's ratio nu.
    """
    lam, mu = lame_parameters(young, poisson)
    ne = mesh.t.shape[1]
    N = None
    rows, cols, vals = [], [], []
    for start in range(0, ne, chunk):
        elems = np.arange(start, min(start + chunk, ne))
        b = vector_p2_basis(mesh, elems)
        N = b.N
        G = np.stack([phi[0].grad for phi in b.basis])  # (nl, 3, 3, ne, nq)
        eps = 0.5 * (G + G.transpose(0, 2, 1, 3, 4))
        tr = np.einsum("iaaeq->ieq", eps)
        dx = b.dx  # (ne, nq): quadrature weight times |det J|
        nl, _, _, nc, nq = eps.shape
        E = eps.reshape(nl, 9, nc, nq) * np.sqrt(2.0 * mu * dx)[None, None]
        T = tr * np.sqrt(lam * dx)[None]
        A = np.concatenate([E.transpose(2, 0, 1, 3).reshape(nc, nl, 9 * nq),
                            T.transpose(1, 0, 2)], axis=2)
        Ke = np.matmul(A, A.transpose(0, 2, 1))  # (ne, nl, nl)
        d = b.element_dofs.T  # (ne, nl)
        rows.append(np.broadcast_to(d[:, :, None], Ke.shape).ravel())
        cols.append(np.broadcast_to(d[:, None, :], Ke.shape).ravel())
        vals.append(Ke.ravel())
    K = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(N, N))
    return K.tocsr()


def assemble_stiffness_skfem(mesh: skfem.MeshTet2, young: float, poisson: float) -> sp.csr_matrix:
    """The same matrix as :func:`assemble_stiffness` through ``skfem.asm`` (for checking)."""
    lam, mu = lame_parameters(young, poisson)

    @skfem.BilinearForm
    def form(u, v, w):
        eps_u = sym_grad(u)
        sigma = lam * eye(trace(eps_u), 3) + 2.0 * mu * eps_u
        return ddot(sigma, sym_grad(v))

    return form.assemble(vector_p2_basis(mesh)).tocsr()


def dof_components(vbasis: skfem.Basis) -> np.ndarray:
    """The displacement component (0, 1, 2) of every DOF of a vector P2 basis, shape (N,)."""
    comp = np.empty(vbasis.N, dtype=np.int64)
    for c in range(3):
        comp[vbasis.nodal_dofs[c]] = c
        comp[vbasis.edge_dofs[c]] = c
    return comp


def component_dofs(vbasis: skfem.Basis, c: int) -> np.ndarray:
    """All DOFs of component ``c``: vertex DOFs, then edge DOFs (the scalar P2 numbering)."""
    return np.concatenate([vbasis.nodal_dofs[c], vbasis.edge_dofs[c]])


def rigid_body_modes(basis: skfem.Basis) -> np.ndarray:
    """The six rigid-body modes (3 translations, 3 rotations) as columns, shape (N, 6)."""
    x = basis.doflocs  # (3, N): location of every DOF
    n = basis.N
    comp = dof_components(basis)
    B = np.zeros((n, 6))
    for c in range(3):
        B[comp == c, c] = 1.0
    # rotations about x, y, z: omega x r
    X, Y, Z = x
    B[comp == 1, 3], B[comp == 2, 3] = -Z[comp == 1], Y[comp == 2]
    B[comp == 0, 4], B[comp == 2, 4] = Z[comp == 0], -X[comp == 2]
    B[comp == 0, 5], B[comp == 1, 5] = -Y[comp == 0], X[comp == 1]
    # scale rotations to the size of the translations
    scale = np.max(np.abs(x)) or 1.0
    B[:, 3:] /= scale
    return B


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


def clamped_dofs(basis: skfem.Basis, faces: list[str], size, tol: float) -> np.ndarray:
    """All DOFs (every component) at nodes on the named box faces.

    Parameters
    ----------
    faces : list of str
        Face names ``bottom`` (z=0), ``top`` (z=Lz), ``x0``, ``x1``, ``y0``, ``y1``.
    size : (Lx, Ly, Lz)
        Box size (m).
    tol : float
        Distance (m) within which a node counts as on the face.
    """
    planes = {"bottom": (2, 0.0), "top": (2, size[2]), "x0": (0, 0.0), "x1": (0, size[0]),
              "y0": (1, 0.0), "y1": (1, size[1])}
    x = basis.doflocs
    sel = np.zeros(basis.N, dtype=bool)
    for name in faces:
        axis, value = planes[name]
        sel |= np.abs(x[axis] - value) <= tol
    return np.flatnonzero(sel)


class CholeskySolver:
    r"""Solve :math:`K u = f` with prescribed values on a set of DOFs by a sparse Cholesky
    factorisation (MKL PARDISO through :class:`fem_reference.solver.Pardiso`, matrix type 2:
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
    :class:`fem_reference.solver.SchurPardiso`).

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
