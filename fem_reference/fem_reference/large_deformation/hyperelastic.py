r"""Large deformation: a compressible neo-Hookean solid on quadratic tetrahedra, solved by Newton's
method with load stepping, under the two load cases of the reference (``force``, ``indent``).

Problem (total Lagrangian, SI units)
    Find the displacement :math:`u` (m) of the reference configuration :math:`\Omega` (the
    undeformed solid, m) with :math:`u = \bar u` on the clamped faces (and symmetry planes) and

    .. math:: R(u)\cdot v = \int_\Omega P(F) : \nabla v\,dX + \sum_{i \in \mathcal C}
              \frac{\partial \Pi_c}{\partial u_i}\cdot v_i - \lambda_L \int_S t_0 \cdot v\,dA
              = 0 \qquad \forall v,

    :math:`F = I + \nabla u` (the deformation gradient, gradients in the reference
    configuration), :math:`P` the first Piola-Kirchhoff stress (Pa) of the compressible
    neo-Hookean stored energy :math:`\psi` (J/m^3) and tangent :math:`\mathbb A` (Pa)
    (:mod:`fem_reference.large_deformation.neo_hookean`), :math:`\Pi_c` (J) the penalty
    contact energy of the ``indent`` load on the candidate nodes :math:`\mathcal C`
    (:mod:`fem_reference.large_deformation.sphere_contact`), :math:`t_0` (Pa) the dead
    traction of the ``force`` load at load factor :math:`\lambda_L = 1`. This module
    assembles :math:`R` (N) and its tangent :math:`K_T = \partial R/\partial u` (N/m); the
    load stepping and Newton's method are :mod:`fem_reference.large_deformation.newton`.
    ``python -m fem_reference.large_deformation`` runs the study of
    :mod:`fem_reference.large_deformation.study`.

Discretisation
    The same vector P2 space on isoparametric 10-node tetrahedra as the linear reference
    (:func:`fem_reference.elasticity.vector_p2_basis`); quadrature of order 2 (4 points; the
    integrand is no longer polynomial, but orders 3-4 have negative weights on tetrahedra, and
    order 2 keeps the small-load limit *identical* to the linear reference's stiffness).
    Residual and tangent are assembled in element chunks as batched tensor products and summed
    into a fixed CSR pattern.

``force`` load: a **dead load**
    The traction :math:`t_0 = F_{tot}/|S|` (Pa) is uniform over the footprint disc :math:`S`
    *of the reference configuration* and keeps its direction and its total
    (:func:`fem_reference.reference.loads.traction_load`): a dead load, not a follower
    (pressure) load.
    The total force is exactly the applied one at every step; it is what a probe pushing with
    a prescribed force on a glued pad would apply, and it needs no load-stiffness term.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import skfem

from ..elasticity import vector_p2_basis
from .neo_hookean import NeoHookean
from ..solver import TangentSolver
from .sphere_contact import SphereContact


@dataclass
class State:
    """Residual and tangent at one displacement."""

    R: np.ndarray  # residual (N), full vector
    K: sp.csr_matrix | None  # tangent (N/m)
    scale: float  # max(||f_int|| (all DOFs), ||f_c|| (free DOFs)) (N)
    energy: float  # total potential energy (J) of the modelled domain
    probe_force: float  # F_z on the probe (N, +z)
    penetration: float  # largest penetration (m)
    contact_nodes: int
    min_J: float


class Hyperelastic:
    r"""A neo-Hookean solid on a :class:`skfem.MeshTet2` with DOFs ``fixed`` held at prescribed
    values; :meth:`residual` assembles :math:`R = f_{int} + \partial\Pi_c/\partial u
    - \lambda_L f_{ext}` (N) and the tangent (N/m).

    Parameters
    ----------
    mesh : skfem.MeshTet2
        Reference configuration (m).
    material : NeoHookean
    fixed : int array
        Constrained DOFs.
    fixed_values : array or None
        Their prescribed displacement (m) at load factor 1 (scaled by the load factor; zero
        if None).
    f_ext : array (N,) or None
        Dead external load vector (N) at load factor 1.
    contact : SphereContact or None
    """

    def __init__(self, mesh: skfem.MeshTet2, material: NeoHookean, fixed: np.ndarray,
                 fixed_values: np.ndarray | None = None, f_ext: np.ndarray | None = None,
                 contact: SphereContact | None = None, chunk: int = 3000):
        self.material = material
        self.vb = vector_p2_basis(mesh)
        self.N = self.vb.N
        self.fixed = np.unique(np.asarray(fixed, dtype=np.int64))
        if fixed_values is None:
            self.fixed_values = np.zeros(self.fixed.size)
        else:
            order = np.argsort(np.asarray(fixed, dtype=np.int64), kind="stable")
            fv = np.asarray(fixed_values, dtype=float)[order]
            fx = np.asarray(fixed, dtype=np.int64)[order]
            self.fixed_values = fv[np.searchsorted(fx, self.fixed)]
        mask = np.ones(self.N, dtype=bool)
        mask[self.fixed] = False
        self.free = np.flatnonzero(mask)
        self.f_ext = np.zeros(self.N) if f_ext is None else np.asarray(f_ext, dtype=float)
        self.contact = contact
        self.solver = TangentSolver()
        self._chunks = []
        ne = mesh.t.shape[1]
        rows, cols = [], []
        for start in range(0, ne, chunk):
            elems = np.arange(start, min(start + chunk, ne))
            b = vector_p2_basis(mesh, elems)
            G = np.stack([phi[0].grad for phi in b.basis])  # (nl, 3 comp, 3 dir, ne, nq)
            comp = np.argmax(np.abs(G).sum(axis=(2, 3, 4)), axis=1)
            dN = G[np.arange(G.shape[0]), comp]  # (nl, 3, ne, nq)
            groups = [np.flatnonzero(comp == c) for c in range(3)]
            dofs = b.element_dofs  # (nl, ne)
            self._chunks.append((dofs, dN, b.dx, groups))
            d = dofs.T
            rows.append(np.broadcast_to(d[:, :, None], (d.shape[0], d.shape[1], d.shape[1])).ravel())
            cols.append(np.broadcast_to(d[:, None, :], (d.shape[0], d.shape[1], d.shape[1])).ravel())
        if contact is not None:
            for a in range(3):
                for c in range(3):
                    rows.append(contact.dofs[:, a])
                    cols.append(contact.dofs[:, c])
        rows, cols = np.concatenate(rows), np.concatenate(cols)
        pattern = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(self.N, self.N))
        pattern.sum_duplicates()
        pattern.sort_indices()
        self._pattern = pattern
        keys = np.repeat(np.arange(self.N, dtype=np.int64), np.diff(pattern.indptr)) * self.N + pattern.indices
        self._slot = np.searchsorted(keys, rows.astype(np.int64) * self.N + cols)
        self._n_elem_entries = sum(c[0].shape[0] ** 2 * c[0].shape[1] for c in self._chunks)

    # -----------------------------------------------------------------------------------------
    def _grad_u(self, u, dofs, dN, groups):
        ue = u[dofs]  # (nl, ne)
        H = np.empty((3, 3) + dN.shape[2:])
        for c in range(3):
            H[c] = np.einsum("ie,iAeq->Aeq", ue[groups[c]], dN[groups[c]])
        return H

    def full(self, u_free: np.ndarray, load_factor: float) -> np.ndarray:
        """The full displacement vector from its free part (fixed DOFs at their values)."""
        u = np.zeros(self.N)
        u[self.free] = u_free
        u[self.fixed] = load_factor * self.fixed_values
        return u

    def residual(self, u: np.ndarray, load_factor: float, tangent: bool = True):
        """The :class:`State` at ``u`` (full vector, m) and ``load_factor``; raises
        :class:`~fem_reference.large_deformation.neo_hookean.InvertedElement` where some J <= 0."""
        f_int = np.zeros(self.N)
        vals = [] if tangent else None
        jmin = np.inf
        energy = 0.0
        for dofs, dN, dx, groups in self._chunks:
            Hu = self._grad_u(u, dofs, dN, groups)  # displacement gradient H = F - I
            if tangent:
                P, A, J = self.material.tangent(Hu)
            else:
                P, J = self.material.stress(Hu)
            jmin = min(jmin, float(J.min()))
            energy += float(np.sum(self.material.energy(Hu) * dx))
            nl, ne = dofs.shape
            re = np.empty((nl, ne))
            for c in range(3):
                re[groups[c]] = np.einsum("Aeq,iAeq->ie", P[c] * dx, dN[groups[c]])
            f_int += np.bincount(dofs.ravel(), re.ravel(), minlength=self.N)
            if tangent:
                Ke = np.empty((ne, nl, nl))
                Adx = A * dx
                for c in range(3):
                    gc = groups[c]
                    for d in range(3):
                        gd = groups[d]
                        T = np.einsum("iAeq,ABeq->iBeq", dN[gc], Adx[c, :, d, :])
                        Ke[:, gc[:, None], gd[None, :]] = np.einsum("iBeq,jBeq->eij", T, dN[gd])
                vals.append(Ke.ravel())
        R = f_int - load_factor * self.f_ext
        energy -= load_factor * float(self.f_ext @ u)
        scale = float(np.linalg.norm(f_int))  # reactions on the fixed DOFs included
        Fz, pen, ncon = 0.0, 0.0, 0
        if self.contact is not None:
            grad, Hc, Fz, pen, ncon, e_c = self.contact.evaluate(u, hessian=tangent)
            energy += e_c
            f_c = np.bincount(self.contact.dofs.ravel(), grad.ravel(), minlength=self.N)
            R += f_c
            scale = max(scale, float(np.linalg.norm(f_c[self.free])))
            if tangent:
                for a in range(3):
                    for c in range(3):
                        vals.append(Hc[:, a, c])
        K = None
        if tangent:
            data = np.bincount(self._slot, np.concatenate(vals), minlength=self._pattern.nnz)
            K = sp.csr_matrix((data, self._pattern.indices, self._pattern.indptr),
                              shape=(self.N, self.N))
        return State(R=R, K=K, scale=scale, energy=energy, probe_force=Fz, penetration=pen,
                     contact_nodes=ncon, min_J=jmin)

