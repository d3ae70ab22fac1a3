r"""A tip-loaded cantilever of rectangular section against Timoshenko's beam.

Problem
    A straight bar :math:`0 < x < L`, section :math:`w \times h` (m, :math:`h` along :math:`z`,
    :math:`L/h = 10`), the end face :math:`x = 0` clamped (all DOFs zero), the total shear force
    :math:`P` (N, along :math:`-z`) applied as a uniform traction on the end face :math:`x = L`.

Closed form
    Timoshenko's beam (Timoshenko, *Strength of Materials* I, 3rd ed., §39 for the shear
    deflection; Cowper, "The shear coefficient in Timoshenko's beam theory", J. Appl. Mech. 33
    (1966) 335-340, Table 1 for the rectangle): over a span :math:`\ell` from a section whose
    deflection and rotation are zero,

    .. math:: \delta(\ell) = \frac{P \ell^3}{3 E I} + \frac{P \ell}{\kappa G A}, \qquad
              I = \frac{w h^3}{12}, \quad A = w h, \quad G = \frac{E}{2(1+\nu)}, \quad
              \kappa = \frac{10(1+\nu)}{12+11\nu}

    (m; :math:`E` in Pa). Cowper derives :math:`\kappa` from the exact (Saint-Venant) flexure
    solution with the beam deflection defined as the *mean* of :math:`u_z` over the section and
    the beam rotation as :math:`\psi = -\int u_x z\,dA / I` (:math:`z` from the centroid); with
    those definitions the formula holds between any two sections away from the ends.

Measurement, and why it is honest
    A fully clamped 3D face also stops the section from warping and from contracting
    laterally, which the beam has not got: a local stiffening within about one depth of the
    wall. So the asserted quantity is the *relative* deflection of the end section against a
    reference section at :math:`x_0 = 2h`, beyond that zone,

    .. math:: \delta_\mathrm{rel} = \bar w(L) - \bar w(x_0) - \psi(x_0)\,(L - x_0),

    compared with :math:`\delta(L - x_0)`; :math:`\bar w` and :math:`\psi` are integrated
    exactly over mesh faces (the geometry is split at :math:`x = x_0`). The uniform end
    traction differs from the parabolic Saint-Venant shear only by a self-equilibrated load
    whose effect is local to the end and of relative order :math:`(h/L)^3`.
    For scale, the raw tip deflection at the centroid of the end face against
    :math:`\delta(L)` is reported too (``raw_error``, not asserted): it contains the wall
    stiffening, measured 0.78 % (:math:`\nu = 0.3`) and 2.3 % (:math:`\nu = 0.47`) at
    :math:`L/h = 10`, and 1.1 % at :math:`\nu = 0.47`, :math:`L/h = 20`: it falls like
    :math:`h/L` (the wall acts on the root rotation), so the raw comparison would need
    :math:`L/h \gtrsim 25` at the project's rubber to fit in 1 %.

Bound
    1 % on :math:`\delta_\mathrm{rel}` for :math:`\nu = 0.3` and :math:`\nu = 0.47`. The shear
    term is itself only about 0.8 % of :math:`\delta`, so this mostly checks the bending part.
    Measured on the default mesh (element size :math:`h/4`: 6600 nodes, 20k DOFs):
    0.001 % (:math:`\nu = 0.3`) and 0.0002 % (:math:`\nu = 0.47`).

Solver
    The linear system is solved by sparse LU (:func:`fem_reference.validation.direct_solve`):
    the shared AMG-CG does not converge on this slender bar at :math:`\nu = 0.47`.
"""

from __future__ import annotations

import time

import numpy as np
import skfem

from ..elasticity import assemble_stiffness, clamped_dofs, vector_p2_basis
from ..reference.loads import traction_load
from ..reference.meshing import gmsh_session
from ..reference.probe import PointLocator
from . import boundary_facets_on, direct_solve, relative_error
from .gmsh_util import uniform_mesh

#: Relative error bound on the relative tip deflection.
BOUND = 1e-2

DEPTH = 0.01  # h (m)
WIDTH = 0.01  # w (m)
SLENDERNESS = 10.0  # L / h
YOUNG = 2.0e6  # E (Pa)
FORCE = 0.01  # P (N)


def timoshenko_deflection(span: float, P: float, young: float, poisson: float,
                          width: float, depth: float) -> float:
    """Deflection (m) of a Timoshenko beam of length ``span`` under the end force ``P``."""
    inertia = width * depth ** 3 / 12.0
    area = width * depth
    shear = young / (2.0 * (1.0 + poisson))
    kappa = 10.0 * (1.0 + poisson) / (12.0 + 11.0 * poisson)
    return P * span ** 3 / (3.0 * young * inertia) + P * span / (kappa * shear * area)


def _mesh(length: float, width: float, depth: float, x0: float, size: float):
    with gmsh_session() as gmsh:
        occ = gmsh.model.occ
        root = occ.addBox(0, 0, 0, x0, width, depth)
        rest = occ.addBox(x0, 0, 0, length - x0, width, depth)
        occ.fragment([(3, root)], [(3, rest)])
        occ.synchronize()
        return uniform_mesh(gmsh, size)


def _section(vb: skfem.Basis, u: np.ndarray, x: float, width: float, depth: float, tol: float):
    """Mean ``u_z`` (m) and rotation ``psi = -int u_x z dA / I`` over the section at ``x``."""
    m = vb.mesh
    cols = np.flatnonzero(np.all(np.abs(m.p[0, m.facets] - x) <= tol, axis=0))
    fb = skfem.FacetBasis(m, vb.elem, facets=cols, intorder=4)
    uq = np.asarray(fb.interpolate(u))  # (3, nf, nq)
    z = np.asarray(fb.global_coordinates())[2] - 0.5 * depth
    dA = fb.dx
    area = float(dA.sum())
    inertia = float(np.sum(z ** 2 * dA))
    return float(np.sum(uq[2] * dA) / area), float(-np.sum(uq[0] * z * dA) / inertia), area


def run(poisson: float = 0.47, size: float | None = None, slenderness: float = SLENDERNESS,
        width: float = WIDTH, depth: float = DEPTH, young: float = YOUNG,
        P: float = FORCE) -> dict:
    """Solve the clamped cantilever and compare its deflection with Timoshenko's beam.

    Parameters
    ----------
    poisson : float
    size : float or None
        Element size (m); by default ``depth / 4``.
    slenderness : float
        ``L / h``.

    Returns
    -------
    dict
        ``relative_deflection`` (m) and ``relative_exact`` (the beam over ``L - x0``),
        ``error``; ``tip_centroid`` (m) and ``tip_exact`` (the beam over ``L``), ``raw_error``;
        ``nodes``, ``dofs``, ``seconds``.
    """
    t0 = time.perf_counter()
    size = depth / 4.0 if size is None else size
    length = slenderness * depth
    x0 = 2.0 * depth
    tm = _mesh(length, width, depth, x0, size)
    m = tm.mesh
    vb = vector_p2_basis(m)
    K = assemble_stiffness(m, young, poisson)
    tol = 1e-7 * length

    fixed = clamped_dofs(vb, ["x0"], (length, width, depth), tol)
    tip = boundary_facets_on(m, lambda x: np.abs(x[0] - length) <= tol)
    f, _ = traction_load(vb, tip, (0.0, 0.0, -P))
    # sparse LU, not the shared AMG-CG, which does not converge here at nu = 0.47
    u = direct_solve(K, fixed, f)

    w0, psi0, a0 = _section(vb, u, x0, width, depth, tol)
    wL, _, aL = _section(vb, u, length, width, depth, tol)
    span = length - x0
    rel = -(wL - w0 - psi0 * span)  # downward positive
    rel_exact = timoshenko_deflection(span, P, young, poisson, width, depth)

    loc = PointLocator(m, np.array([[length], [0.5 * width], [0.5 * depth]]))
    tip_c = -float(loc.evaluate(vb, u)[0, 2])
    tip_exact = timoshenko_deflection(length, P, young, poisson, width, depth)
    return {"poisson": poisson, "slenderness": slenderness,
            "relative_deflection": rel, "relative_exact": rel_exact,
            "error": relative_error(rel, rel_exact),
            "tip_mean": -wL, "tip_centroid": tip_c, "tip_exact": tip_exact,
            "raw_error": relative_error(tip_c, tip_exact),
            "section_area_error": max(abs(a0 - width * depth), abs(aL - width * depth)) / (width * depth),
            "nodes": tm.nodes, "dofs": int(vb.N),
            "seconds": time.perf_counter() - t0}
