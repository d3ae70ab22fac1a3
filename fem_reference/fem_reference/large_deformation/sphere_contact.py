r"""Node-wise penalty contact of a rigid sphere (or ball-ended probe) on the deformed surface,
the ``indent`` load of the large-deformation reference (:mod:`fem_reference.large_deformation.hyperelastic`).

Contact on the deformed gap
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
    :data:`fem_reference.large_deformation.newton.CURVATURE_SWITCH` and the exact one below it (the residual,
    hence the solution, is the same). The force on the probe is
    :math:`F_z = \sum_i k w_i\,g_i\,n_{i,z}` (N, +z). With a *shaft*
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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import skfem

from ..elasticity import component_dofs

#: Dimensionless penalty factor kappa: the node-wise contact stiffness is kappa * E * h_c.
PENALTY = 1e3
#: Contact candidates: top-face nodes within this many probe radii of the probe axis.
CANDIDATE_RADII = 4.0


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


def sphere_contact(vb: skfem.Basis, axis, top: float, radius: float, stiffness: float,
                   tol: float, symmetry_y: float | None = None,
                   reach: float = CANDIDATE_RADII, shaft: bool = False) -> SphereContact:
    """The penalty contact of a sphere of radius ``radius`` (m) on the top face ``z = top`` (m)
    around ``axis`` (m): every P2 node of that face within ``reach`` radii of the axis, with
    stiffness ``stiffness`` (N/m) halved on the plane ``y = symmetry_y`` if given; with
    ``shaft`` the sphere carries a vertical cylinder of its radius above its centre
    (:meth:`SphereContact._offset`)."""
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
