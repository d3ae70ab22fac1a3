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

    **The P1 rule (``rule="p1"``, an option).** On quadratic elements the node-wise test above is ill-posed at
    the corner nodes: the P2 corner shape functions integrate to zero over a triangle, so a
    smooth contact pressure gives corner reactions near zero of either sign, corners are
    released as "pulling" and sink below the sphere (a few percent of the depth under the probe,
    differing from mesh to mesh). The active set is therefore held on the corner (P1) nodes of
    the contact surface: an active corner prescribes its own :math:`u_z = g - d` and that of
    every edge node between two active corners, and the pull test uses the *lumped* reaction
    :math:`\tilde r_i = r_i + \tfrac12 \sum_{e \ni i} r_e`, half of each prescribed edge
    node's reaction to each end. Since the P1 hat function is
    :math:`\lambda_i = \lambda_i (2\lambda_i - 1) + \tfrac12 \sum_j 4\lambda_i\lambda_j`,
    :math:`\tilde r_i` is the pressure weighted by the P1 hat function of corner :math:`i`,
    the measure a P1 mortar multiplier uses; the total force is unchanged,
    :math:`F_z = -\sum_i \tilde r_i`. Penetration is tested at the corners; the largest
    penetration of a free edge node is reported (``edge_penetration``).

    **Which rule the references use.** ``nodal`` (:data:`DEFAULT_RULE`). Measured on the
    default meshes (three-level study, ``box`` and ``two_round_holes``, ``indent_*``): the P1
    rule converges far better at 1 mm depth (estimated force error 0.00-0.07 % against
    1.0-1.3 % node-wise) but worse at 0.25 mm (2.6-6.1 % against 0.3-0.7 %), where the contact
    radius (1.1 mm) spans only about four corner spacings; on Hertz's problem (``validation/
    hertz.py``) its force is 0.4 % softer than the node-wise one, whose error is nearly all the
    block's finite size. A finer contact zone, not the rule, is what the small depths needed:
    with the references' contact zone (``meshing.CONTACT_ELEMENTS`` elements per Hertz radius
    of the smallest depth) the node-wise rule's estimates fall below 1 % at every depth, and the
    P1 rule on such meshes (8 elements per radius) was worse, above 1 % on two of the ten indent
    cases.
    Reproduce on a copy of the repository (the run rewrites ``meshes/NAME/reference``):
    ``SKELBENCH_CONTACT_RULE=p1 python -m fem_reference run meshes/scenes/box.toml
    meshes/scenes/two_round_holes.toml --load indent_center --load indent_edge --no-vtu``, then
    ``python -m fem_reference report``; and ``validation.hertz.run(0.3, rule="p1")``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import skfem



#: The contact rule of the references (see the module docstring).
DEFAULT_RULE = "nodal"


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
    there are a few thousand facets, and now and then with a few hundred; a chunk whose map
    does not converge is split in halves until it does.
    """
    facets = np.asarray(facets)
    parts = []
    for i in range(0, facets.size, chunk):
        parts.extend(_facet_bases(vbasis, facets[i:i + chunk]))
    area = float(sum(np.sum(fb.dx) for fb in parts))
    t = np.asarray(force, dtype=float) / area

    @skfem.LinearForm
    def form(v, w):
        return t[0] * v[0] + t[1] * v[1] + t[2] * v[2]

    return sum(form.assemble(fb) for fb in parts), area


def _facet_bases(vbasis: skfem.Basis, facets: np.ndarray) -> list:
    """Facet bases of ``facets``: one, or (where scikit-fem's inverse map stops on its summed
    Newton step, see :func:`traction_load`) those of the two halves, recursively."""
    try:
        return [skfem.FacetBasis(vbasis.mesh, vbasis.elem, facets=facets, intorder=4)]
    except Exception as e:  # skfem raises a bare Exception
        if "Newton iteration didn't converge" not in str(e) or facets.size == 1:
            raise
        half = facets.size // 2
        return _facet_bases(vbasis, facets[:half]) + _facet_bases(vbasis, facets[half:])


@dataclass(frozen=True)
class ContactSurface:
    """The candidate nodes of an indentation: the z DOFs of the top-face nodes under the probe,
    corner nodes first, then edge nodes, with their P1 structure.

    Attributes
    ----------
    zdofs : int array (n,)
        z DOFs, ``n_corners`` corner nodes first.
    rho : array (n,)
        Horizontal distance of each node from the probe axis (m).
    n_corners : int
        How many of the nodes are corners (mesh vertices).
    ends : int array (n - n_corners, 2)
        For each edge node, its two end corners (indices into the corner nodes).
    """

    zdofs: np.ndarray
    rho: np.ndarray
    n_corners: int
    ends: np.ndarray

    @staticmethod
    def nodal(zdofs: np.ndarray, rho: np.ndarray) -> "ContactSurface":
        """Every node a corner, no edge nodes: the plain node-wise rule."""
        return ContactSurface(np.asarray(zdofs), np.asarray(rho, dtype=float), len(zdofs),
                              np.zeros((0, 2), dtype=np.int64))

    @property
    def corner_rho(self) -> np.ndarray:
        return self.rho[:self.n_corners]


def contact_surface(vbasis: skfem.Basis, center, radius: float, top: float,
                    tol: float) -> ContactSurface:
    """The top-face (``z = top``) nodes of ``vbasis`` (vector P2) whose horizontal distance from
    ``center`` (m) is below ``radius`` (m): corners within it, and the edge nodes of top-face
    edges whose both ends are."""
    m = vbasis.mesh
    x0, y0 = center
    p = m.p[:, :m.nvertices]  # a MeshTet2 lists its vertices first, then the edge nodes
    rho_v = np.hypot(p[0] - x0, p[1] - y0)
    corner = (np.abs(p[2] - top) <= tol) & (rho_v < radius)
    verts = np.flatnonzero(corner)
    index = np.full(p.shape[1], -1, dtype=np.int64)
    index[verts] = np.arange(verts.size)
    e = m.edges
    both = corner[e[0]] & corner[e[1]]
    edges = np.flatnonzero(both)
    zc = vbasis.nodal_dofs[2, verts]
    ze = vbasis.edge_dofs[2, edges]
    xe = vbasis.doflocs[:, ze]
    if xe.size and np.abs(xe[2] - top).max() > tol:
        raise ValueError("an edge with both ends on the top face has its node off it")
    rho_e = np.hypot(xe[0] - x0, xe[1] - y0)
    ends = np.stack([index[e[0, edges]], index[e[1, edges]]], axis=1)
    return ContactSurface(np.concatenate([zc, ze]).astype(np.int64),
                          np.concatenate([rho_v[verts], rho_e]), int(verts.size), ends)


@dataclass
class ContactResult:
    """Solution of one indentation depth."""

    u: np.ndarray
    force_z: float  # force the body exerts on the probe, +z (N), for the modelled domain
    active: np.ndarray  # indices of the active corner nodes of the ContactSurface
    iterations: int
    solves: list = field(default_factory=list)
    edge_penetration: float = 0.0  # largest penetration of a free edge node (m), P1 rule


def indent(solver, surface: ContactSurface, radius: float, depth: float,
           active0: np.ndarray | None = None, u0: np.ndarray | None = None,
           max_iter: int = 40, gap_tol: float = 1e-6, force_tol: float = 1e-6,
           rule: str = DEFAULT_RULE) -> ContactResult:
    """Frictionless indentation by a rigid sphere (see the module docstring).

    Parameters
    ----------
    solver : CondensedCholesky, CholeskySolver or DirichletSolver
        The stiffness (N/m) of the modelled domain with its DOFs held at zero (clamped faces,
        symmetry planes). A :class:`~fem_reference.solver.CondensedCholesky` condensed on
        (at least) the candidates' z DOFs solves every active set on its dense Schur
        complement and expands only the final one to the whole mesh; the others prescribe the
        active DOFs with ``solve_with`` on the whole mesh for every active set. Both give the
        same solution.
    surface : ContactSurface
        The candidate nodes (from :func:`contact_surface`; all ``rho < radius``).
    radius, depth : float
        Sphere radius R and depth d (m).
    active0 : bool array (n_corners,) or None
        Initial active corners; by default those inside Hertz's contact radius ``sqrt(R d)``.
    gap_tol : float
        A free corner penetrates when ``u_z > g - d + gap_tol * d``.
    force_tol : float
        An active corner pulls when its (lumped) reaction exceeds ``force_tol`` times the
        largest push.
    rule : ``"nodal"`` or ``"p1"``
        The node-wise test on every node (edge nodes treated as corners), or the P1 rule.
    """
    if rule == "nodal":
        surface = ContactSurface.nodal(surface.zdofs, surface.rho)
    elif rule != "p1":
        raise ValueError(f"unknown contact rule {rule!r} (p1 or nodal)")
    nc = surface.n_corners
    g = radius - np.sqrt(radius ** 2 - surface.rho ** 2)
    target = g - depth
    tc, te = target[:nc], target[nc:]
    rc = surface.corner_rho
    active = (rc ** 2 <= radius * depth) if active0 is None else active0.copy()
    if not np.any(active):
        active[np.argmin(rc)] = True
    a0, a1 = surface.ends[:, 0], surface.ends[:, 1]
    state = _CondensedState(solver, surface) if hasattr(solver, "S") else _FullState(solver, surface, u0)
    seen = set()
    for it in range(1, max_iter + 1):
        key = active.tobytes()
        if key in seen:
            raise ContactError(f"active set cycles at depth {depth:g} m after {it - 1} iterations")
        seen.add(key)
        on_edge = active[a0] & active[a1]
        cons = np.concatenate([np.flatnonzero(active), nc + np.flatnonzero(on_edge)])
        uz, r = state.solve(cons, target[cons])
        lumped = np.where(active, r[:nc], 0.0)
        re = np.where(on_edge, r[nc:], 0.0)
        lumped += 0.5 * (np.bincount(a0, re, minlength=nc) + np.bincount(a1, re, minlength=nc))
        ra = lumped[active]
        push = max(float(-ra.min()), 0.0)
        pulls = ra > force_tol * push
        penetrates = (~active) & (uz[:nc] > tc + gap_tol * depth)
        if not np.any(pulls) and not np.any(penetrates):
            free_e = ~on_edge
            pen = float(np.max(uz[nc:][free_e] - te[free_e], initial=0.0))
            u = state.field()
            return ContactResult(u=u, force_z=float(-ra.sum()), active=np.flatnonzero(active),
                                 iterations=it, solves=state.solves, edge_penetration=max(pen, 0.0))
        idx = np.flatnonzero(active)
        active[idx[pulls]] = False
        active |= penetrates
        if not np.any(active):
            raise ContactError(f"contact lost at depth {depth:g} m")
    raise ContactError(f"active set did not settle in {max_iter} iterations at depth {depth:g} m")


class _FullState:
    """Each active set solved on the whole mesh (:meth:`solve_with` of a constrained solver)."""

    def __init__(self, solver, surface: ContactSurface, u0):
        self.solver, self.zdofs, self.u, self.solves = solver, surface.zdofs, u0, []

    def solve(self, cons: np.ndarray, vals: np.ndarray):
        """``u_z`` and the reaction ``(K u)_z`` (N) of every candidate node with the candidates
        ``cons`` held at ``vals`` (m)."""
        s = self.solver
        self.u, info = s.solve_with(np.zeros(s.n), self.zdofs[cons], vals, x0=self.u)
        self.solves.append(info)
        return self.u[self.zdofs], (s.K @ self.u)[self.zdofs]

    def field(self) -> np.ndarray:
        return self.u


class _CondensedState:
    """Each active set solved on the Schur complement :math:`S` of a
    :class:`~fem_reference.solver.CondensedCholesky` whose condensed DOFs include the
    candidates' z DOFs: with the held candidates :math:`h` at :math:`v` and the others
    :math:`o` (candidates and any other condensed DOFs) unloaded,
    :math:`S_{oo} u_o = -S_{oh} v`, reactions :math:`S u`; only the final state is expanded to
    the whole mesh."""

    def __init__(self, cond, surface: ContactSurface):
        from scipy.linalg import cho_factor, cho_solve

        self.cond, self._cho, self._solve = cond, cho_factor, cho_solve
        idx = np.searchsorted(cond.dofs, surface.zdofs)
        if np.any(idx >= cond.dofs.size) or np.any(cond.dofs[np.minimum(idx, cond.dofs.size - 1)] != surface.zdofs):
            raise ValueError("the condensed DOFs must include every candidate's z DOF")
        self.idx = idx
        self.uc = None
        self.solves = []

    def solve(self, cons: np.ndarray, vals: np.ndarray):
        from ..solver import SolveInfo

        t0 = time.perf_counter()
        S = self.cond.S
        held = self.idx[cons]
        other = np.ones(S.shape[0], dtype=bool)
        other[held] = False
        other = np.flatnonzero(other)
        uc = np.zeros(S.shape[0])
        uc[held] = vals
        if other.size:
            c = self._cho(S[np.ix_(other, other)], lower=False, check_finite=True)
            uc[other] = self._solve(c, -S[np.ix_(other, held)] @ vals)
        r = S @ uc
        res = float(np.linalg.norm(r[other]) / (np.linalg.norm(r[held]) or 1.0))
        self.solves.append(SolveInfo(residual=res, solve_seconds=time.perf_counter() - t0))
        self.uc = uc
        return uc[self.idx], r[self.idx]

    def field(self) -> np.ndarray:
        u, info = self.cond.expand(self.uc)
        self.solves.append(info)
        return u
