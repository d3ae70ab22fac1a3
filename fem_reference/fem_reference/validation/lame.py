r"""Lamé's thick-walled cylinder under internal pressure, in exact plane strain.

Problem
    A hollow circular cylinder, inner radius :math:`a`, outer radius :math:`b` (m), loaded by the
    internal pressure :math:`p` (Pa) on :math:`r = a`, outer surface free. Modelled in 3D as a
    quarter of the ring (:math:`x, y \ge 0`) of height :math:`H` with the symmetry conditions
    :math:`u_x = 0` on :math:`x = 0`, :math:`u_y = 0` on :math:`y = 0`, and :math:`u_z = 0` on
    both end faces :math:`z = 0, H`, which makes the 3D problem exactly plane strain. The
    pressure is the traction :math:`t = -p\,n` (outward normal :math:`n` of the curved P2 facets)
    on the inner face.

Closed form (plane strain)
    .. math:: u_r(r) = \frac{1+\nu}{E}\left[(1-2\nu) A r + \frac{B}{r}\right], \qquad
              A = \frac{p a^2}{b^2-a^2}, \quad B = \frac{p a^2 b^2}{b^2-a^2}

    (m), with :math:`E` (Pa) and :math:`\nu`; Timoshenko & Goodier, *Theory of Elasticity*,
    3rd ed., §28 (eqs. 44-45 for the stresses, the radial displacement from
    :math:`u = r\,\varepsilon_\theta`), written for plane strain; also Barber, *Elasticity*,
    3rd ed., §8.3.1.

Measured
    :math:`u_r = (x u_x + y u_y)/r` at every node (vertex and edge node) on the inner and on the
    outer face; the error is the largest relative deviation from :math:`u_r(a)` resp.
    :math:`u_r(b)` over those nodes (the solution is axisymmetric, so every node must agree).

Bound
    0.5 % at both radii, for :math:`\nu = 0.3` and for the project's rubber :math:`\nu = 0.47`,
    on the default mesh (element size :math:`(b-a)/8`: about 5500 nodes, 17k DOFs).
    Measured: 0.03 % / 0.008 % (inner / outer) at :math:`\nu = 0.3`, 0.07 % / 0.02 % at
    :math:`\nu = 0.47`; P2 does not lock noticeably at 0.47.

Refinement check
    :func:`convergence` measures the relative :math:`L^2` error of the whole displacement field
    on four meshes (:math:`h = (b-a)/k`, :math:`k = 6, 8, 10`); for P2 on curved
    (isoparametric) geometry it falls as :math:`h^3` (P1 would give :math:`h^2`). Measured
    slope 3.05 against :math:`h_\mathrm{eff} = n_\mathrm{nodes}^{-1/3}`; asserted within 0.3 of 3.
"""

from __future__ import annotations

import time

import numpy as np
import skfem
from skfem.helpers import dot

from ..elasticity import rigid_body_modes
from ..solver import make_solver
from . import boundary_facets_on, dofs_where, quarter_ring

#: Relative error bound on u_r at r = a and r = b.
BOUND = 5e-3
#: Expected L2 convergence order of P2 and the allowed deviation of the fitted slope.
ORDER, ORDER_TOL = 3.0, 0.3

INNER = 0.01  # a (m)
OUTER = 0.02  # b (m)
YOUNG = 2.0e6  # E (Pa)
PRESSURE = 1.0e4  # p (Pa)


def exact_ur(r, a: float, b: float, p: float, young: float, poisson: float):
    """Plane-strain radial displacement (m) of the pressurised thick cylinder."""
    A = p * a * a / (b * b - a * a)
    B = p * a * a * b * b / (b * b - a * a)
    return (1.0 + poisson) / young * ((1.0 - 2.0 * poisson) * A * r + B / r)


def run(poisson: float = 0.47, h: float | None = None, a: float = INNER, b: float = OUTER,
        young: float = YOUNG, p: float = PRESSURE, l2: bool = False) -> dict:
    """Solve the quarter cylinder and compare :math:`u_r` at both radii with Lamé's solution.

    Parameters
    ----------
    poisson : float
        Poisson's ratio.
    h : float or None
        Element size (m); by default ``(b - a) / 8``.
    l2 : bool
        Also compute the relative L2 error of the whole field (a higher-order quadrature pass).

    Returns
    -------
    dict
        ``ur_inner``/``ur_outer`` (m, mean over the face nodes) with their exact values,
        ``err_inner``/``err_outer`` (largest relative nodal deviation), ``error`` (the larger
        of the two), ``l2_error`` (relative L2 error of the displacement field, if ``l2``), ``nodes``,
        ``dofs``, ``seconds``.
    """
    t0 = time.perf_counter()
    height = 0.5 * (b - a)
    h, tm, vb, K, tol = quarter_ring(a, b, height, h, young, poisson)
    m = tm.mesh

    fixed = np.concatenate([
        dofs_where(vb, 0, lambda x: np.abs(x[0]) <= tol),
        dofs_where(vb, 1, lambda x: np.abs(x[1]) <= tol),
        dofs_where(vb, 2, lambda x: (np.abs(x[2]) <= tol) | (np.abs(x[2] - height) <= tol)),
    ])

    inner = boundary_facets_on(m, lambda x: np.abs(np.hypot(x[0], x[1]) - a) <= tol)
    fb = skfem.FacetBasis(m, vb.elem, facets=inner, intorder=4)

    @skfem.LinearForm
    def pressure(v, w):
        return -p * dot(w.n, v)

    f = pressure.assemble(fb)
    u, info = make_solver(K, rigid_body_modes(vb), fixed).solve(f)

    x = vb.doflocs
    ux = u[vb.nodal_dofs[0]], u[vb.edge_dofs[0]]
    uy = u[vb.nodal_dofs[1]], u[vb.edge_dofs[1]]
    xs = x[:, vb.nodal_dofs[0]], x[:, vb.edge_dofs[0]]
    X = np.hstack(xs)
    r = np.hypot(X[0], X[1])
    ur = (X[0] * np.concatenate(ux) + X[1] * np.concatenate(uy)) / r

    out = {"poisson": poisson, "h": h}
    for name, radius in (("inner", a), ("outer", b)):
        on = np.abs(r - radius) <= tol
        exact = float(exact_ur(radius, a, b, p, young, poisson))
        out[f"ur_{name}"] = float(ur[on].mean())
        out[f"ur_{name}_exact"] = exact
        out[f"err_{name}"] = float(np.max(np.abs(ur[on] - exact)) / abs(exact))
        out[f"nodes_{name}"] = int(on.sum())
    out["error"] = max(out["err_inner"], out["err_outer"])
    if l2:
        out["l2_error"] = _l2_error(vb, u, a, b, p, young, poisson)
    out.update(nodes=tm.nodes, dofs=int(vb.N), solver_iterations=info.iterations,
               seconds=time.perf_counter() - t0)
    return out


def _l2_error(vb, u, a, b, p, young, poisson) -> float:
    """Relative L2 error of the displacement field against Lamé's solution."""
    qb = skfem.Basis(vb.mesh, vb.elem, intorder=4)
    uh = np.asarray(qb.interpolate(u))  # (3, ne, nq)
    X = np.asarray(qb.global_coordinates())  # (3, ne, nq): quadrature points on the curved cells
    r = np.hypot(X[0], X[1])
    ur = exact_ur(r, a, b, p, young, poisson)
    ue = np.stack([ur * X[0] / r, ur * X[1] / r, np.zeros_like(r)])
    dx = qb.dx
    err = np.sum(np.sum((uh - ue) ** 2, axis=0) * dx)
    ref = np.sum(np.sum(ue ** 2, axis=0) * dx)
    return float(np.sqrt(err / ref))


def convergence(poisson: float = 0.3, divisions=(6, 8, 10)) -> dict:
    """The L2 error on meshes of size ``(b - a) / k`` for ``k`` in ``divisions`` and the observed
    order: the least-squares slope of ``log e`` against ``log h_eff``, where
    ``h_eff = nodes^(-1/3)`` is the mesh size the mesher actually delivered (3 for P2, 2 for P1).
    """
    runs = [run(poisson, h=(OUTER - INNER) / k, l2=True) for k in divisions]
    e = np.array([r["l2_error"] for r in runs])
    n = np.array([r["nodes"] for r in runs], dtype=float)
    order = float(np.polyfit(np.log(n ** (-1.0 / 3.0)), np.log(e), 1)[0])
    return {"runs": runs, "l2_errors": e.tolist(), "nodes": n.astype(int).tolist(),
            "order": order, "seconds": sum(r["seconds"] for r in runs)}
