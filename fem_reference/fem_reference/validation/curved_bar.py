r"""A curved bar (quarter ring) bent by a radial force at its end: Timoshenko & Goodier §31.

Problem
    The quarter ring :math:`a < r < b`, :math:`0 < \theta < \pi/2` (polar angle :math:`\theta`
    from the :math:`x` axis), of out-of-plane thickness :math:`t` (m). The end
    :math:`\theta = 0` (face :math:`y = 0`) carries the radial end force :math:`P` per unit
    thickness (N/m), applied as the shear traction of the theory,

    .. math:: \tau_{r\theta}(r, 0) = -\frac{P}{N}\left(r + \frac{a^2 b^2}{r^3}
              - \frac{a^2+b^2}{r}\right), \qquad N = a^2 - b^2 + (a^2+b^2)\ln\frac{b}{a},

    (Pa), whose resultant on the face (outward normal :math:`-e_\theta`) is :math:`-P\,e_r`;
    the curved faces are free. Plane strain is exact in 3D with :math:`u_z = 0` on both flat
    faces :math:`z = 0, t`.

Fixed end, and why the comparison is exact
    Timoshenko & Goodier hold the end :math:`\theta = \pi/2` by fixing the point
    :math:`r_0 = (a+b)/2` and the radial element there (:math:`u_r = u_\theta = 0`,
    :math:`\partial u_\theta/\partial r = 0`). Their displacement field (§31, the expressions for
    :math:`u` and :math:`v`) then has :math:`u_\theta(r, \pi/2) = 0` on the *whole* end section
    (the section stays plane and does not turn) and :math:`\tau_{r\theta}(r, \pi/2) = 0`, while
    :math:`u_r(r, \pi/2)` varies with :math:`r` (Poisson expansion of the section). So that end
    is modelled as what the theory really imposes: :math:`u_x = 0` (:math:`= -u_\theta`) on the
    face :math:`x = 0`, its tangential displacement free (a frictionless sliding clamp), and
    :math:`u_y = 0` on one node of the face to remove the remaining translation; that node
    carries no force (the theory's end reaction has no :math:`y` component). With the
    theory's end-load distribution and this support, the 3D plane-strain FEM problem has the
    closed-form solution exactly, so the difference measures discretisation error only. A
    fully clamped end (all DOFs zero, :math:`u_r` held too) would add a local stiffening
    that the closed form does not contain; ``run(support="clamped")`` quantifies it.

Closed form
    The end section :math:`\theta = 0` translates rigidly along the load (its :math:`u_r` is the
    same at every :math:`r`) by

    .. math:: \delta = \frac{\pi P (a^2+b^2)}{E N}

    (m) in plane stress (Timoshenko & Goodier, *Theory of Elasticity*, 3rd ed., §31, eq. (h)
    and the text after it; Golovin 1881); in plane strain :math:`E \to E/(1-\nu^2)`
    (:math:`\delta` does not contain :math:`\nu`, so :math:`\nu \to \nu/(1-\nu)` changes nothing).

Measured
    :math:`-u_x` (the displacement along the load) at every node of the loaded face; the error
    is the larger of the relative deviations of their mean and of their extreme values from
    :math:`\delta`.

Bound
    1 %, for :math:`\nu = 0.3` and :math:`\nu = 0.47`, on the default mesh (element size
    :math:`(b-a)/8`: about 3500 nodes, 10.5k DOFs). Measured: 0.012 % (:math:`\nu = 0.3`),
    0.03 % (:math:`\nu = 0.47`); at :math:`h = (b-a)/12` 0.004 % and 0.009 %.

    For scale (not asserted), with :math:`a = 10`, :math:`b = 20` mm: a uniform end traction
    instead of the theory's distribution gives a mean end deflection 2 % larger and a 2.5 %
    spread over the end face (the end is then not a Saint-Venant section); clamping all DOFs
    of the fixed end makes the bar 1.0 % (:math:`\nu = 0.3`) and 3.4 % (:math:`\nu = 0.47`)
    stiffer than the closed form.

    The hoop stress on the fixed section is reported too (informational): at the quadrature
    points nearest the inner and outer radius it is within 0.8 % of the closed form; the
    largest deviation over the section, relative to the peak, is 1.5 % (:math:`\nu = 0.3`)
    and 6.7 % (:math:`\nu = 0.47`, P2 stresses oscillate as :math:`\nu \to 1/2`).
"""

from __future__ import annotations

import math
import time

import numpy as np
import skfem

from ..elasticity import rigid_body_modes
from ..solver import make_solver
from . import boundary_facets_on, dofs_where, quarter_ring

#: Relative error bound on the end deflection.
BOUND = 1e-2

INNER = 0.01  # a (m)
OUTER = 0.02  # b (m)
YOUNG = 2.0e6  # E (Pa)
LOAD = 10.0  # P, end force per unit thickness (N/m)


def golovin_n(a: float, b: float) -> float:
    """:math:`N = a^2 - b^2 + (a^2+b^2)\\ln(b/a)` (m^2)."""
    return a * a - b * b + (a * a + b * b) * math.log(b / a)


def exact_deflection(a: float, b: float, P: float, young: float, poisson: float,
                     plane_strain: bool = True) -> float:
    """End deflection along the load (m); ``P`` per unit thickness (N/m)."""
    e = young / (1.0 - poisson ** 2) if plane_strain else young
    return math.pi * P * (a * a + b * b) / (e * golovin_n(a, b))


def run(poisson: float = 0.47, h: float | None = None, load: str = "theory",
        support: str = "sliding", a: float = INNER, b: float = OUTER, young: float = YOUNG,
        P: float = LOAD) -> dict:
    """Solve the plane-strain quarter ring and compare the end deflection with the closed form.

    Parameters
    ----------
    poisson : float
    h : float or None
        Element size (m); by default ``(b - a) / 8``.
    load : {"theory", "uniform"}
        End traction distributed as in the theory, or uniform with the same resultant.
    support : {"sliding", "clamped"}
        The fixed end as the theory holds it (see the module docstring), or fully clamped.

    Returns
    -------
    dict
        ``deflection`` (m, mean of ``-u_x`` over the loaded face), ``exact``, ``error``,
        ``spread`` (relative range of ``-u_x`` over the loaded face), the hoop stress at the
        fixed section (see :func:`_hoop_stress`), ``nodes``, ``dofs``, ``seconds``.
    """
    t0 = time.perf_counter()
    thickness = 0.25 * (b - a)
    h, tm, vb, K, tol = quarter_ring(a, b, thickness, h, young, poisson)
    m = tm.mesh

    on_end = lambda x: np.abs(x[0]) <= tol  # noqa: E731  (theta = pi/2)
    flat = lambda x: (np.abs(x[2]) <= tol) | (np.abs(x[2] - thickness) <= tol)  # noqa: E731
    if support == "sliding":
        ydofs = dofs_where(vb, 1, on_end)
        anchor = ydofs[np.argmin(np.abs(vb.doflocs[1, ydofs] - 0.5 * (a + b))
                                 + np.abs(vb.doflocs[2, ydofs]))]
        fixed = [dofs_where(vb, 0, on_end), [anchor]]
    elif support == "clamped":
        fixed = [dofs_where(vb, 0, on_end), dofs_where(vb, 1, on_end)]
    else:
        raise ValueError(f"unknown support {support!r}")
    fixed = np.unique(np.concatenate(fixed + [dofs_where(vb, 2, flat)]).astype(np.int64))

    n = golovin_n(a, b)
    loaded = boundary_facets_on(m, lambda x: np.abs(x[1]) <= tol)  # theta = 0
    fb = skfem.FacetBasis(m, vb.elem, facets=loaded, intorder=6)
    if load == "theory":
        @skfem.LinearForm
        def traction(v, w):
            r = w.x[0]
            return P / n * (r + a * a * b * b / r ** 3 - (a * a + b * b) / r) * v[0]
    elif load == "uniform":
        @skfem.LinearForm
        def traction(v, w):
            return -P / (b - a) * v[0] + 0.0 * w.x[0]
    else:
        raise ValueError(f"unknown load {load!r}")
    f = traction.assemble(fb)
    applied = float(f[np.concatenate([vb.nodal_dofs[0], vb.edge_dofs[0]])].sum())

    u, info = make_solver(K, rigid_body_modes(vb), fixed).solve(f)

    hoop = _hoop_stress(vb, u, young, poisson, a, b, P, n, on_end)

    xd = dofs_where(vb, 0, lambda x: np.abs(x[1]) <= tol)
    defl = -u[xd]
    exact = exact_deflection(a, b, P, young, poisson)
    mean = float(defl.mean())
    error = max(abs(mean - exact), abs(defl.max() - exact), abs(defl.min() - exact)) / exact
    return {"poisson": poisson, "load": load, "support": support, "deflection": mean,
            "exact": exact, "error": float(error),
            "spread": float((defl.max() - defl.min()) / exact),
            **hoop, "applied_force": applied, "expected_force": -P * thickness,
            "nodes": tm.nodes, "dofs": int(vb.N), "solver_iterations": info.iterations,
            "seconds": time.perf_counter() - t0}


def _hoop_stress(vb, u, young, poisson, a, b, P, n, on_end) -> dict:
    r"""Hoop stress :math:`\sigma_\theta = \sigma_{xx}` on the fixed section :math:`x = 0`
    (informational): the FEM value from the displacement gradient at the facet quadrature
    points against :math:`\sigma_\theta = \frac{P}{N}\left(3r - \frac{a^2b^2}{r^3}
    - \frac{a^2+b^2}{r}\right)` (Timoshenko & Goodier §31) at the same points. Returns the
    values at the quadrature points nearest to :math:`r = a` and :math:`r = b` and the largest
    deviation relative to the largest exact value."""
    from skfem.models.elasticity import lame_parameters

    lam, mu = lame_parameters(young, poisson)
    facets = boundary_facets_on(vb.mesh, on_end)
    fb = skfem.FacetBasis(vb.mesh, vb.elem, facets=facets, intorder=4)
    G = np.asarray(fb.interpolate(u).grad)  # (3, 3, nf, nq)
    sxx = (lam * (G[0, 0] + G[1, 1] + G[2, 2]) + 2.0 * mu * G[0, 0]).ravel()
    r = np.hypot(*np.asarray(fb.global_coordinates())[:2]).ravel()
    exact = P / n * (3.0 * r - a * a * b * b / r ** 3 - (a * a + b * b) / r)
    i, o = int(np.argmin(r)), int(np.argmax(r))
    return {"hoop_inner": float(sxx[i]), "hoop_inner_exact": float(exact[i]),
            "hoop_outer": float(sxx[o]), "hoop_outer_exact": float(exact[o]),
            "hoop_error": float(np.max(np.abs(sxx - exact)) / np.max(np.abs(exact)))}
