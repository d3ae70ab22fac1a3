r"""Large deformation: a compressible neo-Hookean solid on quadratic tetrahedra, solved by Newton's
method with load stepping, under the two load cases of the reference (``force``, ``indent``).

Problem (total Lagrangian, SI units)
    Find the displacement :math:`u` (m) of the reference configuration :math:`\Omega` (the
    undeformed solid, m) with :math:`u = \bar u` on the clamped faces (and symmetry planes) and

    .. math:: R(u)\cdot v = \int_\Omega P(F) : \nabla v\,dX + \sum_{i \in \mathcal C}
              \frac{\partial \Pi_c}{\partial u_i}\cdot v_i - \lambda_L \int_S t_0 \cdot v\,dA
              = 0 \qquad \forall v,

    :math:`F = I + \nabla u` (the deformation gradient, gradients in the reference
    configuration), :math:`J = \det F`. The stored energy per unit *reference* volume (J/m^3)
    is the compressible neo-Hookean one of scikit-fem's example ``ex43`` ("Hyperelasticity",
    ``docs/examples/ex43.py``):

    .. math:: \psi(F) = \frac{\mu}{2}\,(\mathrm{tr}(F^T F) - 3) - \mu \ln J
              + \frac{\lambda}{2} (\ln J)^2,

    first Piola-Kirchhoff stress (Pa)
    :math:`P = \partial\psi/\partial F = \mu (F - F^{-T}) + \lambda \ln J\,F^{-T}` and tangent
    (Pa)

    .. math:: \mathbb A_{iJkL} = \frac{\partial P_{iJ}}{\partial F_{kL}}
              = \mu\,\delta_{ik}\delta_{JL} + (\mu - \lambda \ln J)\,F^{-1}_{Li} F^{-1}_{Jk}
              + \lambda\,F^{-1}_{Ji} F^{-1}_{Lk}.

    At :math:`F = I` this is Hooke's law with the Lamé parameters
    :math:`\lambda = E\nu/((1+\nu)(1-2\nu))`, :math:`\mu = E/(2(1+\nu))` (Pa) of the scene's
    :math:`E` (Pa) and :math:`\nu`, so the solution agrees with the linear reference
    (:mod:`fem_reference.elasticity`) to first order in the load
    (``tests/test_hyperelastic.py`` measures it).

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
    (:func:`fem_reference.loads.traction_load`): a dead load, not a follower (pressure) load.
    The total force is exactly the applied one at every step; it is what a probe pushing with
    a prescribed force on a glued pad would apply, and it needs no load-stiffness term.

``indent`` load: **penalty contact on the deformed gap**
    A rigid frictionless sphere of radius :math:`r` (m), centre
    :math:`c(d) = (x_0, y_0, L_z + r - d)` at depth :math:`d` (m). Every P2 node :math:`i` of
    the top face within :data:`CANDIDATE_RADII` probe radii of the axis is a candidate; its
    *current* position :math:`x_i = X_i + u_i` has the exact gap
    :math:`g_i = |x_i - c| - r` (no small-slope linearisation, the normal
    :math:`n_i = (x_i - c)/|x_i - c|` turns with the deformation). The contact energy is the
    node-wise penalty

    .. math:: \Pi_c = \sum_i \tfrac12 k w_i \langle -g_i \rangle^2, \qquad
              k = \kappa\,E\,h_c \ (\mathrm{N/m}),

    with :math:`\kappa` = :data:`PENALTY` (dimensionless), :math:`h_c` the element size in the
    contact zone (m) and :math:`w_i = 1/2` for nodes on a symmetry plane (they carry half their
    stiffness in a half model), else 1. Its gradient :math:`k w_i g_i n_i` (N, for
    :math:`g_i < 0`) is the force the node exerts on the sphere, its Hessian
    :math:`k w_i (n_i n_i^T + (g_i/|x_i - c|)(I - n_i n_i^T))` (N/m) enters the tangent, so
    Newton stays (semi-smooth) quadratic once the contact set settles. Its curvature term
    :math:`k w_i (g_i/|x_i - c|)(I - n_i n_i^T)` is a tangential *softening* of
    :math:`k w_i |g_i| / r` (N/m) per penetrating node: at a converged state (:math:`|g_i|`
    below 1 um) it is small, but at the start of a load step, with penetrations of tens of um
    (k of order 1e6 N/m), it exceeds the elements' stiffness of order :math:`E h` and makes
    the tangent indefinite - the Newton step then threw rim nodes of the box by millimetres
    and inverted elements, and the line search stalled. Newton therefore uses the
    Gauss-Newton Hessian :math:`k w_i n_i n_i^T` while the relative residual is above
    :data:`CURVATURE_SWITCH` and the exact one below it (the residual, hence the solution,
    is the same). The force on the probe
    is :math:`F_z = \sum_i k w_i\,g_i\,n_{i,z}` (N, +z). With a *shaft*
    (:meth:`SphereContact._offset`) the probe is the sphere's lower half continued by a
    vertical cylinder of radius :math:`r` above :math:`c_z`: a node above the centre height has
    the gap :math:`g_i = \rho_i - r` from the axis and a horizontal normal (no :math:`F_z`), so
    that past :math:`d = r` the material is pushed aside by a ball-ended probe instead of
    closing over a free sphere's upper half. Penalty rather than an active set:
    the constraint is nonlinear in :math:`u` and the active set would have to be iterated
    inside Newton; with :math:`\kappa = 10^3` the penetration is below :math:`10^{-3}`
    of the depth (reported per step as ``penetration``), a force error of that order, far
    below the effects measured. In the limit :math:`k \to \infty` and small depth it is the
    linear reference's node-wise active set (``rule="nodal"``) on the same nodes.

Newton's method
    Each load step (load factor :math:`\lambda_L` or depth :math:`d`) starts from the secant
    extrapolation of the last two converged states (a change of prescribed displacements is lifted into the interior by one
    solve with the last tangent, not applied as a jump at the boundary); each iteration solves :math:`K_T\,\delta u = -R` on the free DOFs (MKL
    PARDISO with the symbolic analysis reused while the pattern stays, :class:`TangentSolver`;
    SuperLU where it is missing) and takes the largest step
    :math:`\alpha \le 1` (backtracking from 1 by safeguarded quadratic interpolation, down to
    :data:`MIN_STEP`) that keeps every :math:`J > 0` and either
    satisfies Armijo's condition on the total potential energy
    :math:`\Pi = \int_\Omega \psi\,dX + \Pi_c - \lambda_L f_{ext}\cdot u` (J) or reduces
    :math:`\|R\|` (the penalty contact makes :math:`\|R\|` jump when a node enters contact,
    while :math:`\Pi` stays :math:`C^1`). With contact, a node that the step would push into
    the sphere (linearised gap :math:`g_i + n_i\cdot\delta u_i < 0`) joins the Newton model with
    its linearised penalty and the step is solved again, until that set settles (a semi-smooth
    Newton step on the predicted contact set; without it a node outside contact is moved
    freely into the sphere and the line search stalls). Converged when
    :math:`\|R_{free}\| \le` :data:`RTOL` :math:`\cdot \max(\|f_{ext}\|, \|f_{int}\|,
    \|f_c\|)` (N; :math:`f_{int}` over all DOFs, so that the reactions of prescribed
    displacements count, the others over the free DOFs; :math:`f_c` the contact forces). A step that does not
    converge in :data:`MAX_ITER` iterations is halved, up to :data:`MAX_CUTS` times; then :class:`NewtonError` is raised with the
    residual history. Every step's residual history (N, relative) is returned.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import skfem

from .elasticity import vector_p2_basis

#: Newton stops when ||R_free|| <= RTOL * max(||f_ext||, ||f_int||, ||f_contact||).
RTOL = 1e-9
#: Newton iterations allowed per load step before the step is halved.
MAX_ITER = 25
#: How many times a load step may be halved before :class:`NewtonError`.
MAX_CUTS = 6
#: Smallest line-search step before Newton gives up on the step.
MIN_STEP = 1e-4
#: Linear solves per Newton step to settle the predicted contact set.
CONTACT_PREDICTIONS = 6
#: Dimensionless penalty factor kappa: the node-wise contact stiffness is kappa * E * h_c.
PENALTY = 1e3
#: Newton leaves the contact Hessian's curvature term out (see :meth:`SphereContact.evaluate`)
#: while the relative residual is above this, and takes it in below (quadratic convergence).
CURVATURE_SWITCH = 1e-3
#: Contact candidates: top-face nodes within this many probe radii of the probe axis.
CANDIDATE_RADII = 4.0


_DEBUG = bool(__import__("os").environ.get("HYPER_DEBUG"))


class NewtonError(RuntimeError):
    """Newton's method did not converge (the message gives the step and the residuals)."""


@dataclass(frozen=True)
class NeoHookean:
    """The compressible neo-Hookean material of scikit-fem's ex43 (see the module docstring).

    Parameters
    ----------
    young : float
        Young's modulus E (Pa) of the small-strain limit.
    poisson : float
        Poisson's ratio nu of the small-strain limit, in (-1, 0.5).
    """

    young: float
    poisson: float

    @property
    def lame(self) -> tuple[float, float]:
        """(lambda, mu) (Pa)."""
        E, nu = self.young, self.poisson
        return E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu))

    # Every function takes the displacement gradient H = F - I, not F: at small strain the
    # stress is a difference of O(1) terms (F - F^-T, ln J), and forming F first would leave
    # a round-off floor of about (lambda + mu) eps / |H| in the residual (1e-7 relative at
    # 0.01 % of the scenes' loads). With H, F - F^-T = H + H^T F^-T,
    # J - 1 = tr H + ((tr H)^2 - tr H^2) / 2 + det H and ln J = log1p(J - 1) are accurate.

    def energy(self, H: np.ndarray) -> np.ndarray:
        """Stored energy density psi (J/m^3) at displacement gradients ``H`` (3, 3, ...)."""
        lam, mu = self.lame
        trH, q, dH = _invariants(H)
        jm1 = trH + q + dH
        lnJ = np.log1p(jm1)
        # psi = mu (tr H + H:H / 2 - ln J) + lam/2 ln^2 J, with
        # tr H - ln J = -(q + det H) + (x - log1p(x)), x = J - 1
        x_minus_log = np.where(np.abs(jm1) < 1e-3,
                               jm1 ** 2 / 2 - jm1 ** 3 / 3 + jm1 ** 4 / 4 - jm1 ** 5 / 5,
                               jm1 - lnJ)
        HH = np.einsum("ij...,ij...->...", H, H)
        return mu * (0.5 * HH - q - dH + x_minus_log) + 0.5 * lam * lnJ ** 2

    def stress(self, H: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """First Piola-Kirchhoff stress P (Pa) at displacement gradients ``H`` (3, 3, ...),
        and J; raises ``_Inverted`` where J <= 0."""
        lam, mu = self.lame
        P, J, _ = self._stress(H)
        return P, J

    def _stress(self, H):
        lam, mu = self.lame
        trH, q, dH = _invariants(H)
        jm1 = trH + q + dH
        J = 1.0 + jm1
        if np.any(~(J > 0.0)):
            raise _Inverted(float(np.nanmin(J)))
        F = H + np.eye(3).reshape((3, 3) + (1,) * (H.ndim - 2))
        Finv = _inv(F)
        FinvT = np.swapaxes(Finv, 0, 1)
        lnJ = np.log1p(jm1)
        HtFinvT = np.einsum("ki...,kj...->ij...", H, FinvT)  # H^T F^-T
        return mu * (H + HtFinvT) + lam * lnJ * FinvT, J, (Finv, lnJ)

    def tangent(self, H: np.ndarray):
        """P (Pa), the tangent A_iJkL (Pa), shape (3, 3, 3, 3, ...), and J, at displacement
        gradients ``H`` (3, 3, ...)."""
        lam, mu = self.lame
        P, J, (Finv, lnJ) = self._stress(H)
        d = np.eye(3)
        extra = (1,) * (H.ndim - 2)
        A = (mu * np.einsum("ik,JL->iJkL", d, d).reshape((3, 3, 3, 3) + extra)
             + (mu - lam * lnJ) * np.einsum("Li...,Jk...->iJkL...", Finv, Finv)
             + lam * np.einsum("Ji...,Lk...->iJkL...", Finv, Finv))
        return P, A, J


def _invariants(H):
    """tr H, ((tr H)^2 - tr(H^2)) / 2 and det H of ``H`` (3, 3, ...): J = 1 + their sum."""
    trH = H[0, 0] + H[1, 1] + H[2, 2]
    trH2 = np.einsum("ij...,ji...->...", H, H)
    return trH, 0.5 * (trH * trH - trH2), _det(H)


class _Inverted(ArithmeticError):
    """An element's J <= 0 (an inverted quadrature point)."""

    def __init__(self, jmin: float):
        super().__init__(f"deformation gradient with J = {jmin:.3g} <= 0")
        self.jmin = jmin


def _det(F):
    return (F[0, 0] * (F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1])
            - F[0, 1] * (F[1, 0] * F[2, 2] - F[1, 2] * F[2, 0])
            + F[0, 2] * (F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0]))


def _inv(F):
    """Inverse of every 3x3 matrix of ``F`` (3, 3, ...)."""
    inv = np.linalg.inv(np.moveaxis(F, (0, 1), (-2, -1)))
    return np.moveaxis(inv, (-2, -1), (0, 1))


@dataclass
class SphereContact:
    r"""Node-wise penalty contact with a rigid sphere (see the module docstring).

    Attributes
    ----------
    dofs : int array (n, 3)
        The x, y, z DOFs of the candidate nodes.
    X : array (n, 3)
        Their reference positions (m).
    axis : (x0, y0)
        The probe axis (m).
    top : float
        Height of the undeformed top face (m); the sphere's lowest point is at ``top - d``.
    radius : float
        Sphere radius r (m).
    stiffness : array (n,)
        Node-wise penalty stiffness k w_i (N/m).
    """

    dofs: np.ndarray
    X: np.ndarray
    axis: tuple
    top: float
    radius: float
    stiffness: np.ndarray
    depth: float = 0.0
    shaft: bool = False
    curvature: bool = True

    def centre(self) -> np.ndarray:
        return np.array([self.axis[0], self.axis[1], self.top + self.radius - self.depth])

    def _offset(self, x: np.ndarray):
        r"""The vector from the probe's axis element nearest to each point ``x`` (n, 3) (m), and
        the mask of the points measured from the shaft. Without a shaft the probe is the
        sphere and the vector is :math:`x - c`. With ``shaft`` it is the sphere's lower half
        continued by a vertical cylinder of the same radius above its centre (a capsule, the
        shape of a ball-ended probe): a point above the centre height :math:`c_z` is measured
        from the axis, :math:`(x - c)` with its z component dropped, so that its gap is
        :math:`\rho - r` and its normal horizontal. The distance to a capsule is
        :math:`C^1`, so is the penalty energy."""
        rvec = x - self.centre()
        up = rvec[:, 2] > 0.0 if self.shaft else np.zeros(rvec.shape[0], dtype=bool)
        rvec[up, 2] = 0.0
        return rvec, up

    def gaps(self, u: np.ndarray):
        """Gap g (n,) (m) and outward probe normal n (n, 3) of every candidate at ``u``."""
        rvec, _ = self._offset(self.X + u[self.dofs])
        dist = np.linalg.norm(rvec, axis=1)
        return dist - self.radius, rvec / np.where(dist > 0, dist, 1.0)[:, None]

    def predicted_blocks(self, u: np.ndarray, du: np.ndarray, current: np.ndarray):
        """Nodes not penetrating at ``u`` whose linearised gap ``g + n . du`` is negative, or
        ``current`` (bool, n) if given: they enter the Newton model with the energy
        ``k/2 (g + n . du)^2``. Returns the mask, and the model's extra gradient (n, 3) (N)
        and Hessian blocks (n, 3, 3) (N/m) on those nodes."""
        g, n = self.gaps(u)
        pred = (g >= 0.0) & (g + np.einsum("ij,ij->i", n, du[self.dofs]) < 0.0)
        mask = pred | current
        k = np.where(mask, self.stiffness, 0.0)
        return mask, (k * g)[:, None] * n, k[:, None, None] * n[:, :, None] * n[:, None, :]

    def evaluate(self, u: np.ndarray, hessian: bool = True):
        """Gradient (n, 3) (N), Hessian blocks (n, 3, 3) (N/m) of the penalty energy, the
        probe force F_z (N, +z), the largest penetration (m), the number of penetrating nodes
        and the penalty energy (J), at displacement ``u`` (full vector, m)."""
        x = self.X + u[self.dofs]
        rvec, up = self._offset(x)
        dist = np.linalg.norm(rvec, axis=1)
        g = dist - self.radius
        on = g < 0.0
        n = rvec / np.where(dist > 0, dist, 1.0)[:, None]
        kg = np.where(on, self.stiffness * g, 0.0)
        grad = kg[:, None] * n
        Fz = float(np.sum(grad[:, 2]))
        pen = float(max(-g.min(), 0.0)) if g.size else 0.0
        e_c = float(0.5 * np.sum(np.where(on, self.stiffness * g * g, 0.0)))
        H = None
        if hessian:
            nn = n[:, :, None] * n[:, None, :]
            k = np.where(on, self.stiffness, 0.0)
            ratio = np.where(on, g / np.where(dist > 0, dist, 1.0), 0.0)
            # Hessian of the distance: (M - n n^T) / dist, M = I from the sphere's centre, the
            # horizontal projector I - e_z e_z^T from the shaft's axis
            M = np.broadcast_to(np.eye(3), (x.shape[0], 3, 3)).copy()
            M[up, 2, 2] = 0.0
            # the curvature term k g (M - n n^T) / dist is negative semi-definite (g < 0): a
            # tangential *softening* of k |g| / r per node, which at the start of a load step
            # (g of tens of um) can exceed the elements' own stiffness, ~E h, and make K_T
            # indefinite; without ``curvature`` it is left out (a Gauss-Newton Hessian
            # k n n^T; the residual, hence the solution, is unchanged)
            H = k[:, None, None] * (nn + ratio[:, None, None] * (M - nn)) if self.curvature \
                else k[:, None, None] * nn
        return grad, H, Fz, pen, int(on.sum()), e_c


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


@dataclass
class StepResult:
    """One converged load step."""

    load_factor: float
    depth: float | None
    u: np.ndarray
    residuals: list  # per sub-step, the relative residual of every Newton iteration
    probe_force: float = 0.0  # F_z on the probe (N, +z, modelled domain), indent only
    penetration: float = 0.0  # largest penetration of a node into the sphere (m)
    contact_nodes: int = 0
    cuts: int = 0
    seconds: float = 0.0
    min_J: float = 1.0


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
        ``_Inverted`` where some J <= 0."""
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


def _linear_solve(A: sp.csr_matrix, b: np.ndarray) -> np.ndarray:
    try:
        import pypardiso
    except ImportError:  # no MKL: SuperLU
        import scipy.sparse.linalg as sla

        return sla.spsolve(A.tocsc(), b)
    return pypardiso.spsolve(A, b)


class TangentSolver:
    r"""Solves :math:`K\,x = b` for a sequence of tangents that share one sparsity pattern
    (MKL PARDISO, real non-symmetric matrix type 11 as :func:`pypardiso.spsolve`), doing the
    fill-reducing ordering and symbolic factorisation (PARDISO phase 11) only when the
    pattern changes, and only the numeric factorisation and solve (phase 23) otherwise.

    Newton with the contact prediction of :func:`_newton_direction` factors up to
    1 + :data:`CONTACT_PREDICTIONS` matrices per iteration, all on the tangent's fixed
    pattern: on the box at ``--h-scale 3`` (18,906 DOFs, one MKL thread) the analysis took
    0.29 s and the numeric factorisation 0.24-0.28 s of each 0.58 s ``pypardiso.spsolve``
    call, and assembling the tangent 0.36 s, so reusing the analysis roughly halves the cost
    of a Newton iteration. The ordering depends on the pattern alone, so the solutions are
    those of ``pypardiso.spsolve`` up to round-off (``tests/test_hyperelastic.py`` compares
    them with SuperLU's). Without MKL, SuperLU on every call.
    """

    def __init__(self):
        self.analyses = 0
        self.factorisations = 0
        self._key = None
        try:
            import pypardiso
        except ImportError:
            self._pardiso = None
        else:
            self._pardiso = pypardiso.PyPardisoSolver(mtype=11)

    def solve(self, A: sp.csr_matrix, b: np.ndarray) -> np.ndarray:
        if self._pardiso is None:
            self.factorisations += 1
            return _linear_solve(A, b)
        A = A.tocsr()
        A.sort_indices()
        ps = self._pardiso
        ps._check_A(A)  # CSR flag, sorted indices, no empty rows
        key = (A.shape[0], A.indptr.tobytes(), A.indices.tobytes())
        if key != self._key:
            ps.set_phase(11)
            ps._call_pardiso(A, np.zeros((A.shape[0], 1)))
            self._key = key
            self.analyses += 1
        ps.set_phase(23)
        x = ps._call_pardiso(A, np.asfortranarray(np.asarray(b, dtype=float).reshape(-1, 1)))
        self.factorisations += 1
        return x.ravel()

    def release(self) -> None:
        """Free PARDISO's memory (the next solve analyses again)."""
        if self._pardiso is not None and self._key is not None:
            self._pardiso.free_memory(everything=True)
        self._key = None


def newton_step(problem: Hyperelastic, u: np.ndarray, load_factor: float,
                rtol: float = RTOL, max_iter: int = MAX_ITER):
    """Newton iterations from ``u`` (full vector, m) at ``load_factor`` (and the contact's
    current depth). Returns ``(u, residuals, info)`` or raises :class:`NewtonError`.

    ``residuals`` are ``||R_free|| / max(||f_ext||, ||f_int||, ||f_c||)`` per iteration
    (``f_int`` over all DOFs, reactions included; ``f_c`` the contact forces), the last one
    below ``rtol``."""
    free = problem.free
    u = u.copy()
    jump = load_factor * problem.fixed_values - u[problem.fixed]
    if np.any(jump):
        # prescribed displacements changed: lift them into the interior with the tangent of
        # the last state (u_f += -K_ff^-1 (R_f + K_fc jump)) instead of a jump at the boundary
        try:
            st0 = problem.residual(u, load_factor)
        except _Inverted as e:
            raise NewtonError(f"the start of the step is inverted ({e})") from e
        Kf = st0.K[free]
        u[free] += problem.solver.solve(Kf[:, free].tocsr(), -(st0.R[free] + Kf[:, problem.fixed] @ jump))
        u[problem.fixed] += jump
    fext = load_factor * np.linalg.norm(problem.f_ext[free])
    history = []
    contact = problem.contact
    if contact is not None:
        contact.curvature = False  # Gauss-Newton contact Hessian until the residual is small
    try:
        st = problem.residual(u, load_factor)
    except _Inverted as e:
        raise NewtonError(f"the start of the step is inverted ({e})") from e
    for it in range(max_iter + 1):
        scale = max(fext, st.scale)
        rn = float(np.linalg.norm(st.R[free]))
        rel = rn / scale if scale > 0 else 0.0
        history.append(rel)
        if rel <= rtol:
            return u, history, {"probe_force": st.probe_force, "penetration": st.penetration,
                                "contact_nodes": st.contact_nodes, "min_J": st.min_J}
        if it == max_iter:
            break
        if contact is not None and contact.curvature != (rel <= CURVATURE_SWITCH):
            contact.curvature = rel <= CURVATURE_SWITCH
            st = problem.residual(u, load_factor)  # the tangent with / without the term
        du = _newton_direction(problem, u, st)
        if not np.all(np.isfinite(du)):
            raise NewtonError(f"non-finite Newton update (iteration {it + 1})")
        # backtracking: Armijo on the potential energy (a descent direction where K_T > 0), or
        # any decrease of the residual norm
        slope = float(st.R[free] @ du[free])
        alpha = 1.0
        while True:
            trial = u + alpha * du
            t, rt = None, np.inf
            try:
                t = problem.residual(trial, load_factor, tangent=False)
                rt = float(np.linalg.norm(t.R[free]))
                armijo = slope < 0 and t.energy <= st.energy + 1e-4 * alpha * slope
                ok = bool(np.isfinite(rt) and (armijo or rt < rn))
            except _Inverted:
                ok = False  # some J <= 0: shorten the step
            if _DEBUG:
                print(f"      it {it} alpha {alpha:g} ok {ok} "
                      f"dE {(t.energy - st.energy) if t else float('nan'):.3e} rn {rn:.3e} rt {rt:.3e}")
            if ok or alpha <= MIN_STEP:
                break
            # the minimiser of the quadratic through E(0), E'(0) and E(alpha), kept in
            # [alpha / 20, alpha / 2]; halve where the trial was inverted
            dE = t.energy - st.energy if t is not None and np.isfinite(rt) else None
            a_q = (-slope * alpha ** 2 / (2.0 * (dE - slope * alpha))
                   if dE is not None and slope < 0 and dE - slope * alpha > 0 else alpha / 2.0)
            alpha = min(max(a_q, alpha / 20.0), alpha / 2.0)
        if not ok:
            raise NewtonError(f"line search failed at iteration {it + 1} "
                              f"(residuals {', '.join(f'{r:.2e}' for r in history)})")
        u = trial
        st = problem.residual(u, load_factor)
    raise NewtonError(f"no convergence in {max_iter} iterations "
                      f"(residuals {', '.join(f'{r:.2e}' for r in history)})")


def _newton_direction(problem: Hyperelastic, u: np.ndarray, st: State) -> np.ndarray:
    """The Newton step (full vector, m): ``K_T du = -R`` on the free DOFs, where with contact
    the nodes that the step would push into the sphere join the model (their linearised gap
    penalised, :meth:`SphereContact.predicted_blocks`) until that set settles (at most
    :data:`CONTACT_PREDICTIONS` solves)."""
    free = problem.free
    du = np.zeros(problem.N)
    du[free] = problem.solver.solve(st.K[free][:, free].tocsr(), -st.R[free])
    c = problem.contact
    if c is None:
        return du
    current = np.zeros(c.dofs.shape[0], dtype=bool)
    for _ in range(CONTACT_PREDICTIONS):
        mask, grad, Hb = c.predicted_blocks(u, du, current)
        if np.array_equal(mask, current):
            break
        current = mask
        rows = np.repeat(c.dofs[:, :, None], 3, axis=2)
        cols = np.repeat(c.dofs[:, None, :], 3, axis=1)
        Kx = sp.csr_matrix((Hb.ravel(), (rows.ravel(), cols.ravel())), shape=st.K.shape)
        rhs = st.R + np.bincount(c.dofs.ravel(), grad.ravel(), minlength=problem.N)
        du = np.zeros(problem.N)
        du[free] = problem.solver.solve(_add_in_pattern(st.K, Kx)[free][:, free].tocsr(), -rhs[free])
    return du


def _add_in_pattern(K: sp.csr_matrix, X: sp.csr_matrix) -> sp.csr_matrix:
    """``K + X`` on ``K``'s sparsity pattern (``X``'s entries must lie in it; scipy's sum would
    drop entries that cancel to zero and change the pattern the factorisation is analysed
    for)."""
    X = X.tocoo()
    X.sum_duplicates()
    out = K.copy()
    n = K.shape[1]
    keys = np.repeat(np.arange(K.shape[0], dtype=np.int64), np.diff(K.indptr)) * n + K.indices
    want = X.row.astype(np.int64) * n + X.col
    pos = np.searchsorted(keys, want)
    if np.any(pos >= keys.size) or np.any(keys[np.minimum(pos, keys.size - 1)] != want):
        raise ValueError("an entry outside the tangent's sparsity pattern")
    np.add.at(out.data, pos, X.data)
    return out


def _predict(problem: Hyperelastic, u, lf, d, prev, new_lf, new_d) -> np.ndarray:
    """Secant predictor: extrapolate the last two converged states linearly in the load
    parameter (the depth with contact, else the load factor) to the new one; ``u`` itself
    where there is no earlier state or the prediction inverts an element."""
    if prev is None:
        return u
    u0, lf0, d0 = prev
    t, t0, t1 = (d, d0, new_d) if problem.contact is not None else (lf, lf0, new_lf)
    if t is None or t0 is None or t == t0:
        return u
    guess = u + (t1 - t) / (t - t0) * (u - u0)
    if problem.contact is not None:
        problem.contact.depth = new_d
    try:
        problem.residual(guess, new_lf, tangent=False)
    except _Inverted:
        return u
    return guess


def solve_path(problem: Hyperelastic, loads, u0: np.ndarray | None = None,
               start: tuple | None = None, max_cuts: int = MAX_CUTS, log=None) -> list[StepResult]:
    """Follow the load path ``loads``, a list of ``(load_factor, depth)`` (depth in m, or None
    without contact), from ``u0`` (default zero) at the load ``start`` (default
    ``(0, 0)``, or ``(0, None)`` without contact), returning one :class:`StepResult` per entry.

    Each step that fails to converge is split in halves (recursively, at most ``max_cuts``
    times); the histories of the sub-steps are concatenated into the step's ``residuals``
    (each sub-step's list starts with its own initial residual). Raises :class:`NewtonError`
    naming the load at which it gave up.
    """
    u = np.zeros(problem.N) if u0 is None else u0.copy()
    last_lf, last_d = start if start is not None else (0.0, 0.0 if problem.contact is not None else None)
    prev = None  # the converged state before u and its load parameter, for the predictor
    out = []
    for lf, d in loads:
        t0 = time.perf_counter()
        todo = [(lf, d, 0)]
        hist, cuts, info = [], 0, {}
        cur_lf, cur_d = last_lf, last_d
        while todo:
            tlf, td, level = todo.pop(0)
            if problem.contact is not None:
                problem.contact.depth = td
            try:
                u_new, h, info = newton_step(problem, _predict(problem, u, cur_lf, cur_d, prev,
                                                               tlf, td), tlf)
            except NewtonError as e:
                if level >= max_cuts:
                    raise NewtonError(f"load factor {tlf:g}, depth {td}: {e} (after {cuts} step cuts)") from e
                cuts += 1
                mlf = 0.5 * (cur_lf + tlf)
                md = None if td is None else 0.5 * (cur_d + td)
                todo = [(mlf, md, level + 1), (tlf, td, level + 1)] + todo
                if log:
                    log(f"    step to load {tlf:g} depth {td} cut ({e})")
                continue
            hist.append(h)
            prev = (u, cur_lf, cur_d)
            u, cur_lf, cur_d = u_new, tlf, td
        last_lf, last_d = lf, d
        res = StepResult(load_factor=lf, depth=d, u=u.copy(), residuals=hist,
                         probe_force=info.get("probe_force", 0.0),
                         penetration=info.get("penetration", 0.0),
                         contact_nodes=info.get("contact_nodes", 0), cuts=cuts,
                         seconds=time.perf_counter() - t0, min_J=info.get("min_J", 1.0))
        out.append(res)
        if log:
            log(f"  load {lf:g} depth {d}: Newton residuals "
                + " | ".join(", ".join(f"{r:.1e}" for r in h) for h in hist)
                + f"  F_z {res.probe_force:.4g} N, min J {res.min_J:.3f}, {res.seconds:.1f} s")
    return out


def sphere_contact(vb: skfem.Basis, axis, top: float, radius: float, stiffness: float,
                   tol: float, symmetry_y: float | None = None,
                   reach: float = CANDIDATE_RADII, shaft: bool = False) -> SphereContact:
    """The penalty contact of a sphere of radius ``radius`` (m) on the top face ``z = top`` (m)
    around ``axis`` (m): every P2 node of that face within ``reach`` radii of the axis, with
    stiffness ``stiffness`` (N/m) halved on the plane ``y = symmetry_y`` if given; with
    ``shaft`` the sphere carries a vertical cylinder of its radius above its centre
    (:meth:`SphereContact._offset`)."""
    from .elasticity import component_dofs

    zd = component_dofs(vb, 2)
    X = vb.doflocs[:, zd]
    rho = np.hypot(X[0] - axis[0], X[1] - axis[1])
    sel = (np.abs(X[2] - top) <= tol) & (rho < reach * radius)
    zsel = zd[sel]
    # x and y DOFs of the same nodes: the vector basis numbers components of a node together
    xd, yd = component_dofs(vb, 0), component_dofs(vb, 1)
    dofs = np.stack([xd[sel], yd[sel], zsel], axis=1)
    pos = vb.doflocs[:, zsel].T
    if not (np.allclose(vb.doflocs[:, dofs[:, 0]].T, pos) and np.allclose(vb.doflocs[:, dofs[:, 1]].T, pos)):
        raise ValueError("component DOFs of the contact nodes do not coincide")
    w = np.ones(dofs.shape[0])
    if symmetry_y is not None:
        w[np.abs(pos[:, 1] - symmetry_y) <= tol] = 0.5
    return SphereContact(dofs=dofs, X=pos, axis=tuple(axis), top=top, radius=radius,
                         stiffness=stiffness * w, shaft=shaft)


if __name__ == "__main__":
    from .large_deformation import main

    raise SystemExit(main())
