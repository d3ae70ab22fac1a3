r"""Hertz indentation: a rigid sphere pressed into a large elastic block.

Problem
    A rigid frictionless sphere of radius :math:`R` (m) is pushed by :math:`d` (m) into the flat
    top face of a block; Hertz's contact radius is :math:`a = \sqrt{R d}`, here
    :math:`a/R = 0.1`. The block is a quarter :math:`0 < x, y < W`, :math:`0 < z < H` with the
    sphere's axis on the edge :math:`x = y = 0` and the symmetry conditions :math:`u_x = 0` on
    :math:`x = 0`, :math:`u_y = 0` on :math:`y = 0`; the bottom :math:`z = 0` is clamped, the
    other faces are free. The mesh is graded from :math:`h_0 = a/6` under the contact.
    The contact is solved by the pipeline's own active-set solver
    (:func:`fem_reference.reference.loads.indent`) on the top-face nodes within :math:`2a` of the axis.

Closed form
    Hertz's force on an elastic half-space (Johnson, *Contact Mechanics*, 1985, §4.2, eqs.
    4.22-4.23 with a rigid indenter, :math:`E^* = E/(1-\nu^2)`),

    .. math:: F = \frac{4}{3} \frac{E}{1-\nu^2} \sqrt{R}\, d^{3/2}, \qquad a = \sqrt{R d}

    (N and m). The quarter model carries :math:`F/4`.

Finite block
    A layer bonded to a rigid base is *stiffer* than the half-space, to first order by
    :math:`1 + c\,a/H` with :math:`c = 0.88` at :math:`\nu = 0.3`, :math:`1.07` at
    :math:`\nu = 0.47` (Dimitriadis et al., Biophys. J. 82 (2002) 2798, the series for a
    sample bonded to its base); the free lateral faces soften it a little. The block is
    therefore large, :math:`W = H = 100a` (the grading keeps it cheap), where the estimate is
    0.9 % resp. 1.1 %. The effect is measured as well (:func:`finite_block`): halving the block
    to :math:`50a` raises the force by 0.78 % (the first-order estimate says 0.87 %), and the
    linear extrapolation in :math:`a/H` to an infinite block, :math:`2F_{100a} - F_{50a}`, is
    within 0.14 % of Hertz, i.e. nearly all of the deviation below is the block's size, not
    the discretisation.

Measured
    The reaction force ``4 * force_z`` against :math:`F`; the contact radius (informational)
    as the mean of the largest active and the smallest inactive candidate radius, against
    :math:`\sqrt{R d}`.

Bound
    Force within 3 %. Measured (default mesh, :math:`h_0 = a/6`, 7800 nodes, 23k DOFs):
    0.93 % at :math:`\nu = 0.3`, 1.2 % at :math:`\nu = 0.47`; contact radius 1 %
    above :math:`\sqrt{R d}` (the candidate nodes are :math:`a/12` apart at the rim).
    With :math:`h_0 = a/8` and grading 0.3 (15k nodes) the force error at
    :math:`\nu = 0.3` is 0.80 % (50a block: 1.64 %).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..elasticity import assemble_stiffness, rigid_body_modes, vector_p2_basis
from ..solver import make_solver
from ..reference.loads import DEFAULT_RULE, contact_surface, indent
from ..reference.meshing import gmsh_session, second_order_mesh
from . import dofs_where, relative_error

#: Relative error bound on the indentation force.
BOUND = 3e-2

RADIUS = 0.01  # R (m)
YOUNG = 2.0e6  # E (Pa)


def hertz_force(radius: float, depth: float, young: float, poisson: float) -> float:
    """Hertz's force (N) of a rigid sphere pressed ``depth`` (m) into a half-space."""
    return 4.0 / 3.0 * young / (1.0 - poisson ** 2) * math.sqrt(radius) * depth ** 1.5


def _mesh(width: float, height: float, a: float, h0: float, grading: float):
    with gmsh_session() as gmsh:
        occ = gmsh.model.occ
        occ.addBox(0, 0, 0, width, width, height)
        occ.synchronize()
        f = gmsh.model.mesh.field
        fid = f.add("MathEval")
        r = f"Sqrt(x*x + y*y + (z - {height!r})*(z - {height!r}))"
        f.setString(fid, "F", f"{h0!r} + {grading!r} * Max(0, {r} - {1.5 * a!r})")
        f.setAsBackgroundMesh(fid)
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.2 * width)
        return second_order_mesh(gmsh)


def run(poisson: float = 0.3, size: float = 100.0, ratio: float = 0.1, h0: float | None = None,
        grading: float = 0.4, radius: float = RADIUS, young: float = YOUNG,
        rule: str = DEFAULT_RULE) -> dict:
    """Indent the quarter block and compare the force with Hertz.

    Parameters
    ----------
    poisson : float
    size : float
        Block width and height in contact radii, ``W = H = size * a``.
    ratio : float
        ``a / R``.
    h0 : float or None
        Element size under the contact (m); by default ``a / 6``.
    grading : float
        Growth of the element size with the distance from the contact centre.

    Returns
    -------
    dict
        ``force`` and ``force_exact`` (N, whole block), ``error``, ``contact_radius`` and
        ``contact_radius_exact`` (m), ``contact_radius_error``, ``active_nodes``,
        ``active_set_iterations``, ``nodes``, ``dofs``, ``seconds``.
    """
    t0 = time.perf_counter()
    a = ratio * radius
    depth = a * a / radius
    h0 = a / 6.0 if h0 is None else h0
    W = H = size * a
    tm = _mesh(W, H, a, h0, grading)
    m = tm.mesh
    vb = vector_p2_basis(m)
    K = assemble_stiffness(m, young, poisson)
    tol = 1e-7 * W

    fixed = np.unique(np.concatenate([
        dofs_where(vb, 0, lambda x: np.abs(x[0]) <= tol),
        dofs_where(vb, 1, lambda x: np.abs(x[1]) <= tol),
        *[dofs_where(vb, c, lambda x: np.abs(x[2]) <= tol) for c in range(3)],
    ]))
    surface = contact_surface(vb, (0.0, 0.0), 2.0 * a, H, tol)
    res = indent(make_solver(K, rigid_body_modes(vb), fixed), surface, radius, depth, rule=rule)
    force = 4.0 * res.force_z
    exact = hertz_force(radius, depth, young, poisson)

    rho = surface.rho if rule == "nodal" else surface.corner_rho
    active = np.zeros(rho.size, dtype=bool)
    active[res.active] = True
    r_in = float(rho[active].max())
    r_out = float(rho[~active & (rho > r_in)].min())
    contact = 0.5 * (r_in + r_out)
    return {"poisson": poisson, "size": size, "force": force, "force_exact": exact,
            "error": relative_error(force, exact), "contact_radius": contact,
            "contact_radius_exact": a, "contact_radius_error": relative_error(contact, a),
            "contact_radius_bracket": (r_in, r_out), "active_nodes": int(active.sum()),
            "active_set_iterations": res.iterations,
            "solver_iterations": [s.iterations for s in res.solves], "rule": rule,
            "nodes": tm.nodes, "dofs": int(vb.N), "seconds": time.perf_counter() - t0}


def finite_block(poisson: float = 0.3, sizes=(50.0, 100.0)) -> dict:
    """Runs on two block sizes and the force extrapolated linearly in ``a/H`` to an infinite
    block (the bonded-layer correction is first order in ``a/H``)."""
    small, large = (run(poisson, size=s) for s in sizes)
    x0, x1 = 1.0 / sizes[0], 1.0 / sizes[1]
    f_inf = large["force"] - (small["force"] - large["force"]) * x1 / (x0 - x1)
    return {"small": small, "large": large, "force_infinite": f_inf,
            "error_infinite": relative_error(f_inf, large["force_exact"]),
            "size_effect": small["force"] / large["force"] - 1.0}
