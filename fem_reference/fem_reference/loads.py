r"""The two load cases on a meshed solid: a uniform traction disc and a rigid frictionless sphere.

``force``
    A total force :math:`F` (N) spread as the uniform traction :math:`t = F / |S|` (Pa) over the
    footprint disc :math:`S` (radius :math:`r`) on the top face; :math:`|S|` is the discrete
    (curved P2) area of the imprinted disc, so the applied total force is exactly :math:`F`.

``indent``
    A rigid sphere of radius :math:`R`, lowest point at the contact point, pushed down by
    :math:`d` (m). Frictionless contact, linearised in the usual small-slope way (as in Hertz's
    theory): a top-face node at horizontal distance :math:`\rho` from the axis has the initial
    gap :math:`g(\rho) = R - \sqrt{R^2 - \rho^2}` and must satisfy :math:`u_z \le g(\rho) - d`;
    its horizontal displacement is free. The active set :math:`\mathcal A` of nodes held at
    :math:`u_z = g - d` is iterated (a primal-dual active set / semismooth Newton method for
    this linear complementarity problem) until no active node pulls (the constraint's reaction
    on the body :math:`r_i = (K u)_i` must push down, :math:`r_i \le 0`) and no free node
    penetrates; the force on the probe is :math:`F_z = -\sum_{i \in \mathcal A} r_i`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import skfem

from .elasticity import DirichletSolver, SolveInfo


class ContactError(RuntimeError):
    """The contact active set did not settle."""


def disc_facets(mesh: skfem.MeshTet2, center, radius: float, top: float, tol: float):
    """Boundary facets on the plane ``z = top`` whose centroid lies in the disc (m)."""
    x0, y0 = center

    def inside(x):
        return (np.abs(x[2] - top) <= tol) & ((x[0] - x0) ** 2 + (x[1] - y0) ** 2 <= radius ** 2)

    return mesh.facets_satisfying(inside, boundaries_only=True)


def traction_load(vbasis: skfem.Basis, facets: np.ndarray, force,
                  chunk: int = 400) -> tuple[np.ndarray, float]:
    """Load vector (N) of the total force ``force`` (N) spread uniformly over ``facets``.

    Returns the load vector and the discrete area (m^2). The facet bases are built ``chunk``
    facets at a time: scikit-fem's inverse isoparametric map stops on the 1-norm of the Newton
    step summed over all facets (absolute tolerance 1e-12), which rounding alone exceeds once
    there are a few thousand facets.
    """
    facets = np.asarray(facets)
    parts = [skfem.FacetBasis(vbasis.mesh, vbasis.elem, facets=facets[i:i + chunk], intorder=4)
             for i in range(0, facets.size, chunk)]
    area = float(sum(np.sum(fb.dx) for fb in parts))
    t = np.asarray(force, dtype=float) / area

    @skfem.LinearForm
    def form(v, w):
        return t[0] * v[0] + t[1] * v[1] + t[2] * v[2]

    return sum(form.assemble(fb) for fb in parts), area


@dataclass
class ContactResult:
    """Solution of one indentation depth."""

    u: np.ndarray
    force_z: float  # force the body exerts on the probe, +z (N), for the modelled domain
    active: np.ndarray  # indices into the candidate list
    iterations: int
    solves: list = field(default_factory=list)


def indent(solver: DirichletSolver, zdofs: np.ndarray, rho: np.ndarray,
           radius: float, depth: float, active0: np.ndarray | None = None,
           u0: np.ndarray | None = None, max_iter: int = 40, gap_tol: float = 1e-6,
           force_tol: float = 1e-6) -> ContactResult:
    """Frictionless indentation by a rigid sphere (see the module docstring).

    Parameters
    ----------
    solver : DirichletSolver
        The stiffness (N/m) of the modelled domain with its DOFs held at zero (clamped faces,
        symmetry planes); its AMG hierarchy is reused for every active set.
    zdofs : array of int
        The z DOFs of the candidate top-face nodes.
    rho : array
        Their horizontal distances from the probe axis (m), all ``< radius``.
    radius, depth : float
        Sphere radius R and depth d (m).
    active0 : bool array or None
        Initial active set; by default the nodes inside Hertz's contact radius ``sqrt(R d)``.
    gap_tol : float
        A free node penetrates when ``u_z > g - d + gap_tol * d``.
    force_tol : float
        An active node pulls when its reaction exceeds ``force_tol`` times the largest push.
    """
    g = radius - np.sqrt(radius ** 2 - rho ** 2)
    target = g - depth
    active = (rho ** 2 <= radius * depth) if active0 is None else active0.copy()
    if not np.any(active):
        active[np.argmin(rho)] = True
    seen = set()
    u = u0
    solves = []
    for it in range(1, max_iter + 1):
        key = active.tobytes()
        if key in seen:
            raise ContactError(f"active set cycles at depth {depth:g} m after {it - 1} iterations")
        seen.add(key)
        cons = zdofs[active]
        u, info = solver.solve_with(np.zeros(solver.n), cons, target[active], x0=u)
        solves.append(info)
        r = solver.K @ u
        ra = r[cons]
        push = max(float(-ra.min()), 0.0)
        pulls = ra > force_tol * push
        uz = u[zdofs]
        penetrates = (~active) & (uz > target + gap_tol * depth)
        if not np.any(pulls) and not np.any(penetrates):
            return ContactResult(u=u, force_z=float(-ra.sum()), active=np.flatnonzero(active),
                                 iterations=it, solves=solves)
        idx = np.flatnonzero(active)
        active[idx[pulls]] = False
        active |= penetrates
        if not np.any(active):
            raise ContactError(f"contact lost at depth {depth:g} m")
    raise ContactError(f"active set did not settle in {max_iter} iterations at depth {depth:g} m")
