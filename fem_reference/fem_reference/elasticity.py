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

The stiffness is assembled in element chunks (assembly, not the solve, sets peak memory). The
solvers of the constrained system (sparse Cholesky by MKL PARDISO where it is installed, else
CG preconditioned with smoothed-aggregation AMG using the rigid-body modes of
:func:`rigid_body_modes` as near-null space) are :mod:`fem_reference.solver`
(:func:`fem_reference.solver.make_solver`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import skfem
from skfem.helpers import ddot, sym_grad, trace, eye
from skfem.models.elasticity import lame_parameters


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
