"""The reference pipeline: scene file -> render mesh -> per-level FEM solves -> result files.

Every (scene, load case, refinement level) is an independent job (:func:`solve_job`); its result
is cached as an ``.npz`` file keyed by the digest of the reference's inputs (``inputs.key``), written atomically, so that a run
killed midway resumes with the jobs it had finished. :func:`combine` turns the levels of one load
case into the committed result (finest level) with a Richardson error estimate, see
``fem_reference/README.md``.

Loads whose point lies on the mid-plane ``y = Ly/2`` (with no force component along y and a
support symmetric about that plane) are solved on the half ``y <= Ly/2`` with ``u_y = 0`` on the
cut; holes always run along y, so the solid itself is always symmetric about that plane. The
displacement of a render vertex at ``(x, y, z)`` with ``y > Ly/2`` is that at
``(x, Ly - y, z)`` with ``u_y`` negated.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from ..atomic import atomic_write_json, atomic_savez, replace
from ..elasticity import assemble_stiffness, clamped_dofs, component_dofs, rigid_body_modes, vector_p2_basis
from .geometry import HoleGeometry, SolidGeometry
from .. import inputs
from .identity import IdentityError, check_level, check_render_mesh, level_stamp
from ..inputs import OldFormat, old_format_message
from .loads import DEFAULT_RULE, ContactError, ContactSurface, contact_surface, disc_facets, indent, traction_load
from . import meshing
from .meshing import MeshSizes, render_mesh, volume_mesh
from .probe import PointLocator
from ..solver import RTOL, make_contact_solver, make_solver

#: Refinement levels: element-size multipliers, coarsest first, finest (committed) last.
LEVELS = (2.0, math.sqrt(2.0), 1.0)
#: Version of the result files (fem_reference/RESULTS.md).
FORMAT_VERSION = 2
#: Contact candidates of an ``indent`` load: the top-face nodes within this multiple of Hertz's
#: contact radius ``sqrt(r d)`` of the deepest step (capped at the probe radius); nodes beyond
#: it are checked for penetration after each step.
CANDIDATE_FACTOR = 1.3
#: Version of the cached per-level files; bump when the solution or the cached metadata changes
#: (not for changes of the solver that leave the solution the same to its tolerance).
CACHE_VERSION = 7


@dataclass(frozen=True)
class Settings:
    """The choices of a run that the environment makes, read by :meth:`from_env` when a run (or
    a job) starts, never on import. A non-default choice has cache files of its own
    (:func:`cache_path`)."""

    #: The contact rule of ``indent`` loads (``loads.indent``): ``"nodal"`` (node-wise on every
    #: P2 node, the default) or ``"p1"`` (active set on the corner nodes, lumped reactions);
    #: ``SKELBENCH_CONTACT_RULE`` chooses.
    contact_rule: str = DEFAULT_RULE
    #: Whether ``indent`` meshes resolve the smallest depth's Hertz contact radius
    #: ``sqrt(r d_min)`` (``meshing.CONTACT_ELEMENTS`` elements across it);
    #: ``SKELBENCH_CONTACT_ZONE=0`` turns it off.
    contact_zone: bool = True

    @classmethod
    def from_env(cls, environ=None) -> "Settings":
        """The settings of ``environ`` (default ``os.environ``, read now)."""
        env = os.environ if environ is None else environ
        return cls(contact_rule=env.get("SKELBENCH_CONTACT_RULE", DEFAULT_RULE),
                   contact_zone=env.get("SKELBENCH_CONTACT_ZONE", "1") != "0")


def solid_of(scene) -> SolidGeometry:
    """The CAD description of a parsed scene."""
    holes = []
    for h in scene.solid.holes:
        half = h.side / 2.0 if h.shape == "square" else h.radius
        holes.append(HoleGeometry(h.shape, (float(h.center[0]), float(h.center[1])), float(half)))
    return SolidGeometry(tuple(float(v) for v in scene.solid.size), tuple(holes))


def sizes_of(scene) -> MeshSizes:
    """Element sizes of the finest level (m)."""
    ref = scene.reference
    return MeshSizes(ref.h_probe, ref.h_wall, ref.h_max, ref.grading)


def paths_of(scene, root: Path) -> dict:
    """Where the files of ``scene`` live (see RESULTS.md)."""
    base = root / "meshes" / scene.name
    return {"dir": base, "render": base / "render_mesh.json", "reference": base / "reference",
            "cache": root / ".cache" / "reference" / scene.name}


def regenerate_command(scene, root: Path) -> str:
    if root.parent.name == "sweeps":
        # a sweep's scene (sweeps/NAME/meshes/scenes/): from the repository root
        root = root.parent.parent
    rel = os.path.relpath(scene.path, root)
    return f"python -m fem_reference run {rel}"


def is_symmetric(scene, load) -> bool:
    """Whether ``load`` on ``scene`` is mirror-symmetric about the plane ``y = Ly/2``."""
    Ly = scene.solid.size[1]
    if abs(load.point[1] - 0.5 * Ly) > 1e-9 * Ly:
        return False
    if load.kind == "force" and load.force[1] != 0.0:
        return False
    clamped = set(scene.support.clamped)
    return ("y0" in clamped) == ("y1" in clamped)


# ---------------------------------------------------------------------------------------------
# render mesh


def write_render_mesh(scene, root: Path) -> Path:
    """Generate and atomically write ``render_mesh.json``; return its path."""
    solid = solid_of(scene)
    points = []
    for load in scene.loads:
        if tuple(load.point) not in points:
            points.append(tuple(load.point))
    rm = render_mesh(solid, scene.render.vertices, scene.feature_points(), load_points=points)
    doc = {
        "format": "skelbench-render-mesh",
        "version": FORMAT_VERSION,
        "scene": {"name": scene.name, "inputs": inputs.record(scene, inputs.RENDER_MESH_INPUTS)},
        "vertices": rm.vertices.tolist(),
        "triangles": rm.triangles.tolist(),
        "triangle_surface": rm.triangle_surface.tolist(),
        "surfaces": rm.surfaces,
        "features": rm.features,
        "load_points": [{**p, "loads": [l.name for l in scene.loads if tuple(l.point) == tuple(p["position"][:2])]}
                        for p in rm.load_points],
        "target_vertices": int(scene.render.vertices),
        "mesh_size": rm.mesh_size,
    }
    path = paths_of(scene, root)["render"]
    atomic_write_json(path, doc, max_bytes=scene.limits.render_mesh_bytes, what="render mesh")
    return path


def read_render_mesh(path: Path, scene=None) -> dict:
    """Read ``render_mesh.json``; its SHA-256 (hex of the bytes) is added as ``_sha256``.

    With ``scene``, the mesh must be ``scene``'s and fresh: one that records another scene's name
    raises :class:`identity.IdentityError`, a stale one (another scene hash) ``ValueError``, so
    that no job probes a reference on another scene's vertices."""
    with open(path, "rb") as f:
        raw = f.read()
    doc = json.loads(raw)
    if isinstance(doc, dict) and doc.get("format") == "skelbench-render-mesh" and doc.get("version") == 1:
        raise OldFormat(old_format_message(path, "render mesh", 1))
    if not isinstance(doc, dict) or doc.get("format") != "skelbench-render-mesh" or doc.get("version") != FORMAT_VERSION:
        raise ValueError(f"{path}: not a version-{FORMAT_VERSION} skelbench render mesh")
    doc["_sha256"] = hashlib.sha256(raw).hexdigest()
    if scene is not None:
        stale = check_render_mesh(doc, path, scene)
        if stale:
            raise ValueError(f"{path}: stale: {stale}; regenerate with `{regenerate_command(scene, Path(path).parents[2])}`")
    return doc


# ---------------------------------------------------------------------------------------------
# one job


def cache_path(scene, load, h_scale: float, root: Path, settings: Settings | None = None) -> Path:
    """The cached level ``h_scale`` of ``load`` of ``scene`` under ``root``, for ``settings``
    (default :meth:`Settings.from_env`)."""
    settings = Settings.from_env() if settings is None else settings
    rule = ""
    if load.kind == "indent":
        rule = ((f".{settings.contact_rule}" if settings.contact_rule != DEFAULT_RULE else "")
                + ("" if settings.contact_zone else ".nozone"))
    return (paths_of(scene, root)["cache"]
            / f"{inputs.key(scene, inputs.REFERENCE_INPUTS, load)[:16]}.{load.name}{rule}"
              f".h{h_scale:.4f}.v{CACHE_VERSION}.npz")


def cached_render_sha(path: Path) -> str | None:
    """The SHA-256 of the render mesh a cached level was probed on (``None`` for a level cached
    before it was recorded, or an unreadable file)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            return json.loads(str(z["meta"])).get("render_sha256")
    except (OSError, ValueError, KeyError):
        return None


def cached_meta(path: Path) -> dict | None:
    """The metadata of a cached level (``None`` for an unreadable file)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
        return meta if isinstance(meta, dict) else None
    except (OSError, ValueError, KeyError, EOFError):
        return None


def cached_level_usable(path: Path, render_sha: str, scene, load, h_scale: float) -> bool:
    """Whether the cached level ``path`` exists, is the level ``h_scale`` of ``load`` of
    ``scene`` and was probed on the render mesh ``render_sha``. A level that records another
    case (a file copied over this one) raises :class:`identity.IdentityError`; one that records
    no case (cached before the identity was recorded) or is unreadable is not used (recomputed)."""
    if not path.exists():
        return False
    meta = cached_meta(path)
    if meta is None or not check_level(meta, path, scene, load, h_scale):
        return False
    got = meta.get("render_sha256")
    return got is None or got == render_sha


@dataclass
class _Level:
    """One load case at one refinement level, meshed and assembled (:func:`_level_problem`)."""

    solid: SolidGeometry
    half: bool  # the half model y <= Ly/2 with u_y = 0 on the cut
    share: float  # the modelled domain carries 1/share of the load
    tol: float  # distance (m) within which a node counts as on a face
    contact: tuple | None  # the Hertz contact radii the mesh resolves (indent)
    tm: object  # the volume mesh (meshing.volume_mesh)
    vb: object  # its vector P2 basis
    K: object  # the stiffness (N/m)
    B: np.ndarray  # the rigid-body modes
    fixed: np.ndarray  # the clamped (and symmetry) DOFs
    t_mesh: float
    t_asm: float


def _level_problem(scene, load, h_scale: float, settings: Settings) -> _Level:
    """Mesh ``load``'s scene at ``h_scale`` times the finest sizes and assemble its stiffness,
    with the clamped and (half model) symmetry DOFs."""
    solid = solid_of(scene)
    Lx, Ly, Lz = solid.size
    r = scene.probe.radius
    half = is_symmetric(scene, load)
    tol = 1e-7 * solid.scale

    t0 = time.perf_counter()
    contact = None
    if load.kind == "indent" and settings.contact_zone:
        contact = (math.sqrt(r * min(load.depths)), math.sqrt(r * max(load.depths)))
    tm = volume_mesh(solid, tuple(load.point), r, sizes_of(scene).scaled(h_scale),
                     scene.solid.min_wall, half=half, clamped=tuple(scene.support.clamped),
                     contact=contact, h_scale=h_scale)
    t_mesh = time.perf_counter() - t0
    m = tm.mesh
    vb = vector_p2_basis(m)
    t0 = time.perf_counter()
    K = assemble_stiffness(m, scene.material.young, scene.material.poisson)
    t_asm = time.perf_counter() - t0
    B = rigid_body_modes(vb)
    fixed = clamped_dofs(vb, list(scene.support.clamped), solid.size, tol)
    if half:
        on_plane = np.abs(vb.doflocs[1] - 0.5 * Ly) <= tol
        ydofs = component_dofs(vb, 1)
        fixed = np.union1d(fixed, ydofs[on_plane[ydofs]])
    return _Level(solid=solid, half=half, share=2.0 if half else 1.0, tol=tol, contact=contact,
                  tm=tm, vb=vb, K=K, B=B, fixed=fixed, t_mesh=t_mesh, t_asm=t_asm)


def _render_probe(scene, root: Path, lv: _Level):
    """The render mesh now on disk, the locator of its vertices in the volume mesh (mirrored
    into the half model), and ``at_vertices(u)``: the displacement ``u`` at every vertex."""
    Ly = lv.solid.size[1]
    rm = read_render_mesh(paths_of(scene, root)["render"], scene)
    V = np.asarray(rm["vertices"])
    mirrored = lv.half & (V[:, 1] > 0.5 * Ly)
    Q = V.copy()
    Q[mirrored, 1] = Ly - Q[mirrored, 1]
    loc = PointLocator(lv.tm.mesh, Q.T)
    bad = loc.outside > 1e-6
    if np.any(bad):
        raise RuntimeError(f"{int(bad.sum())} render vertices lie outside the volume mesh "
                           f"(worst {loc.outside.max():.2e} in reference coordinates)")

    def at_vertices(u):
        w = loc.evaluate(lv.vb, u)
        w[mirrored, 1] *= -1.0
        return w

    return rm, loc, at_vertices


@dataclass
class _Solved:
    """The solution of one level at every step (:func:`_solve_force`, :func:`_solve_indent`)."""

    solver: object
    forces: list = field(default_factory=list)  # probe force (N) per step
    disps: list = field(default_factory=list)  # displacement at the render vertices per step
    contact_nodes: list = field(default_factory=list)
    solver_log: list = field(default_factory=list)
    fields: list = field(default_factory=list)  # the full solution vector per step
    extra: dict = field(default_factory=dict)  # the load kind's metadata


def _solve_force(scene, load, lv: _Level, at_vertices) -> _Solved:
    """The ``force`` load: the traction disc under the probe, one solve."""
    m, r, Lz = lv.tm.mesh, scene.probe.radius, lv.solid.size[2]
    fac = disc_facets(m, load.point, r, Lz, lv.tol)
    F = np.asarray(load.force, dtype=float)
    f, area = traction_load(lv.vb, fac, F / lv.share)
    out = _Solved(solver=make_solver(lv.K, lv.B, lv.fixed))
    u, info = out.solver.solve(f)
    out.solver_log.append({"iterations": info.iterations, "residual": info.residual,
                           "setup_seconds": info.setup_seconds, "solve_seconds": info.solve_seconds})
    out.forces.append(F)
    out.disps.append(at_vertices(u))
    out.contact_nodes.append(0)
    out.fields = [u]
    out.extra = {"disc_area": area * lv.share, "disc_area_exact": math.pi * r * r}
    return out


def _solve_indent(scene, load, lv: _Level, at_vertices, settings: Settings) -> _Solved:
    """The ``indent`` load: the rigid sphere's active set at every depth."""
    vb, r, tol, half = lv.vb, scene.probe.radius, lv.tol, lv.half
    Ly, Lz = lv.solid.size[1], lv.solid.size[2]
    share = lv.share
    # every top-face node under the probe is watched for penetration; the candidates of
    # the active set are those within CANDIDATE_FACTOR times Hertz's contact radius of the
    # deepest step, and the solver is condensed on them
    watched = contact_surface(vb, load.point, 0.98 * r, Lz, tol)
    reach = min(0.98 * r, CANDIDATE_FACTOR * math.sqrt(r * max(load.depths)))
    surface = contact_surface(vb, load.point, reach, Lz, tol)
    if settings.contact_rule == "nodal":
        surface = ContactSurface.nodal(surface.zdofs, surface.rho)
    outside = ~np.isin(watched.zdofs, surface.zdofs)
    g_out = r - np.sqrt(r ** 2 - watched.rho[outside] ** 2)
    out = _Solved(solver=make_contact_solver(lv.K, lv.B, lv.fixed, surface.zdofs))
    u = None
    prev = None
    active = None
    rc = surface.corner_rho
    for d in load.depths:
        u0 = None if u is None else u * (d / prev)
        if active is not None:
            # predict the contact radius from the last depth's by Hertz's a ~ sqrt(d)
            active = rc <= rc[active].max() * math.sqrt(d / prev)
        res = indent(out.solver, surface, r, d, u0=u0, active0=active, rule=settings.contact_rule)
        over = res.u[watched.zdofs[outside]] - (g_out - d)
        if over.size and over.max() > 1e-6 * d:
            raise ContactError(f"{load.name}: at depth {d:g} m a top-face node beyond the "
                               f"contact candidates (rho >= {reach:g} m) penetrates the probe by "
                               f"{over.max():.3g} m; raise CANDIDATE_FACTOR")
        # (with the nodal rule every candidate node is a "corner" of ``surface``)
        active = np.zeros(surface.n_corners, dtype=bool)
        active[res.active] = True
        u, prev = res.u, d
        out.solver_log.append({"depth": d, "active_set_iterations": res.iterations,
                               "iterations": [s.iterations for s in res.solves],
                               "residuals": [s.residual for s in res.solves],
                               "seconds": sum(s.solve_seconds for s in res.solves),
                               "edge_penetration": res.edge_penetration})
        out.forces.append(np.array([0.0, 0.0, share * res.force_z]))
        out.disps.append(at_vertices(u))
        # count active corner nodes on the whole (mirrored) footprint
        on_plane = np.abs(vb.doflocs[1, surface.zdofs[res.active]] - 0.5 * Ly) <= tol
        out.contact_nodes.append(int(res.active.size * share - (on_plane.sum() if half else 0)))
        out.fields.append(u)
    zone = None if lv.contact is None else {
        "radii": list(lv.contact), "elements_per_radius": meshing.CONTACT_ELEMENTS,
        "ball": meshing.CONTACT_BALL, "growth": meshing.CONTACT_GROWTH}
    out.extra = {"contact_rule": settings.contact_rule, "contact_zone": zone,
                 "contact_candidates": int(surface.zdofs.size)}
    return out


def solve_job(scene, load, h_scale: float, root: Path, vtu: bool = False,
              settings: Settings | None = None) -> Path:
    """Solve one load case at one refinement level and cache the result; return its path.

    A cached result for the same scene hash, load, level and cache version is reused.
    ``settings`` default to :meth:`Settings.from_env`, read when the job starts.
    """
    settings = Settings.from_env() if settings is None else settings
    out = cache_path(scene, load, h_scale, root, settings)
    if out.exists():
        current = read_render_mesh(paths_of(scene, root)["render"], scene)["_sha256"]
        if cached_level_usable(out, current, scene, load, h_scale):
            return out
        out.unlink()  # probed on another render mesh, or recording no case
    t_start = time.perf_counter()
    lv = _level_problem(scene, load, h_scale, settings)
    rm, loc, at_vertices = _render_probe(scene, root, lv)

    t0 = time.perf_counter()
    if load.kind == "force":
        sol = _solve_force(scene, load, lv, at_vertices)
    else:
        sol = _solve_indent(scene, load, lv, at_vertices, settings)
    t_solve = time.perf_counter() - t0
    solver = sol.solver
    factorisations = getattr(solver, "factorisations", None)
    if hasattr(solver, "release"):
        solver.release()  # the worker process runs further jobs

    if vtu:
        from .vtk_output import write_reference
        write_reference(scene, load, lv.vb, sol.fields, sol.forces, root, lv.half)

    meta = {
        "h_scale": h_scale, "nodes": lv.tm.nodes, "elements": lv.tm.elements, "dofs": int(lv.vb.N),
        "half_model": bool(lv.half), "mesh_seconds": lv.t_mesh, "assembly_seconds": lv.t_asm,
        "solve_seconds": t_solve, "total_seconds": time.perf_counter() - t_start,
        "solver": sol.solver_log, "solver_method": solver.method,
        "factorisations": factorisations, "locate_max_residual": float(loc.residual.max()),
        "render_sha256": rm["_sha256"], "identity": level_stamp(scene, load, h_scale), **sol.extra,
    }
    atomic_savez(out, forces=np.array(sol.forces), displacements=np.array(sol.disps),
                 contact_nodes=np.array(sol.contact_nodes), meta=json.dumps(meta))
    return out


def write_vtu(scene, load, vb, fields, root: Path, half: bool) -> Path:
    """Write the volume solution (10-node tetrahedra, one displacement field per step)."""
    import meshio

    import skfem

    sb = skfem.Basis(vb.mesh, skfem.ElementTetP2(), intorder=1)
    points = sb.doflocs.T
    cells = [("tetra10", sb.element_dofs.T.astype(np.int64))]
    data = {}
    for k, u in enumerate(fields):
        comp = [u[component_dofs(vb, c)] for c in range(3)]
        data[f"displacement_{k}"] = np.stack(comp, axis=1)
    mesh = meshio.Mesh(points, cells, point_data=data,
                       field_data={"half_model_y_max": np.array([0.5 * scene.solid.size[1] if half else -1.0])})
    path = paths_of(scene, root)["reference"] / f"{load.name}.vtu"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.vtu")
    try:
        meshio.write(tmp, mesh, binary=True, compression="zlib")
        replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


# ---------------------------------------------------------------------------------------------
# combining levels


#: Safety factor of the grid convergence index for three levels (Roache 1994).
SAFETY = 1.25
#: The observed order is clipped to [ORDER_MIN, ORDER_MAX] (P2: at most 2 is credited).
ORDER_MIN, ORDER_MAX = 0.5, 2.0


def _vdist(a, b, norm: str) -> float:
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    if d.ndim == 0:
        return float(abs(d))
    n = np.linalg.norm(d, axis=-1)
    return float(np.max(n)) if norm == "max" else float(np.sqrt(np.mean(n ** 2)))


def observed_order(coarse, mid, fine, ratio: float, norm: str = "rms") -> float | None:
    """``p = ln(e1 / e0) / ln(ratio)`` with ``e1 = |mid - coarse|``, ``e0 = |fine - mid|``."""
    e1, e0 = _vdist(mid, coarse, norm), _vdist(fine, mid, norm)
    if e0 == 0.0 or e1 == 0.0:
        return None
    return math.log(e1 / e0) / math.log(ratio)


def grid_convergence_index(mid, fine, ratio: float, order: float | None, norm: str) -> float:
    """Estimated error of ``fine`` in the given norm: ``Fs e0 / (ratio^q - 1)``.

    This is Roache's grid convergence index (P. J. Roache, "Perspective: a method for uniform
    reporting of grid refinement studies", J. Fluids Eng. 116 (1994) 405-413) with safety
    factor ``Fs = 1.25`` for three levels and ``q`` the observed order clipped to
    ``[0.5, 2]``: never credited with more than P2's second order, and never with less than
    half an order where the levels are not yet in the asymptotic range (``None`` -> 0.5).
    """
    q = ORDER_MIN if order is None else min(max(order, ORDER_MIN), ORDER_MAX)
    return SAFETY * _vdist(fine, mid, norm) / (ratio ** q - 1.0)


def grid_convergence_field(mid, fine, ratio: float, order: float | None) -> np.ndarray:
    """The grid convergence index of ``fine`` vertex by vertex: ``Fs |fine(v) - mid(v)| /
    (ratio^q - 1)`` (m), with ``q`` clipped as in :func:`grid_convergence_index`, whose max and
    RMS over the vertices are this field's."""
    q = ORDER_MIN if order is None else min(max(order, ORDER_MIN), ORDER_MAX)
    d = np.linalg.norm(np.asarray(fine, dtype=float) - np.asarray(mid, dtype=float), axis=-1)
    return SAFETY * d / (ratio ** q - 1.0)


def combine(scene, load, level_files: list[Path], root: Path) -> Path:
    """Write ``reference/LOAD.json`` from the cached levels (coarsest first, finest last)."""
    import gmsh
    import meshio
    import pyamg
    import scipy

    levels = [np.load(p, allow_pickle=False) for p in level_files]
    metas = [json.loads(str(lv["meta"])) for lv in levels]
    fine, fmeta = levels[-1], metas[-1]
    rpath = paths_of(scene, root)["render"]
    rm = read_render_mesh(rpath, scene)
    for p, meta, h in zip(level_files, metas, LEVELS):
        if not check_level(meta, p, scene, load, h):
            raise RuntimeError(f"{p.name} records no scene, load case and level (cached by an older "
                               f"version); delete it and rerun to recompute that level")
    for p, lv, meta in zip(level_files, levels, metas):
        got = meta.get("render_sha256")
        if (got is not None and got != rm["_sha256"]) or lv["displacements"].shape[1] != len(rm["vertices"]):
            raise RuntimeError(f"{p.name} was probed on another render mesh "
                               f"({lv['displacements'].shape[1]} vertices, not {len(rm['vertices'])}); "
                               f"delete it and rerun to recompute that level")
    ratio = LEVELS[0] / LEVELS[1]

    steps, est_steps = [], []
    for s in range(fine["forces"].shape[0]):
        u = fine["displacements"][s]
        peak = float(np.max(np.linalg.norm(u, axis=1)))
        lv = [l["displacements"][s] for l in levels]
        # the order is observed in the RMS norm over the render vertices, which the pointwise
        # scatter of non-nested unstructured meshes disturbs least, and used for both norms
        p = observed_order(*lv, ratio, norm="rms")
        e_max = grid_convergence_index(lv[1], lv[2], ratio, p, "max")
        e_rms = grid_convergence_index(lv[1], lv[2], ratio, p, "rms")
        entry = {"displacement_max": e_max,
                 # the same estimate vertex by vertex (m): the skelbench metrics take its
                 # area-weighted norms over the surface and the dent (their resolution)
                 "displacement_error": [float(f"{e:.4g}") for e in
                                        grid_convergence_field(lv[1], lv[2], ratio, p)],
                 "displacement_rel": e_max / peak if peak > 0 else None,
                 "displacement_rms": e_rms,
                 "displacement_rms_rel": e_rms / peak if peak > 0 else None,
                 "observed_order": p,
                 "level_differences_max": [_vdist(lv[1], lv[0], "max"), _vdist(lv[2], lv[1], "max")],
                 "level_differences_rms": [_vdist(lv[1], lv[0], "rms"), _vdist(lv[2], lv[1], "rms")],
                 "force_rel": None, "force_observed_order": None}
        if load.kind == "indent":
            fz = [float(l["forces"][s][2]) for l in levels]
            pf = observed_order(*fz, ratio)
            entry["force_rel"] = grid_convergence_index(fz[1], fz[2], ratio, pf, "max") / abs(fz[-1])
            entry["force_observed_order"] = pf
            entry["level_forces"] = fz
        est_steps.append(entry)
        steps.append({
            "depth": None if load.kind == "force" else float(load.depths[s]),
            "force": [float(v) for v in fine["forces"][s]],
            "displacement": [[float(f"{c:.10g}") for c in row] for row in u],
            "peak_displacement": peak,
            "contact_nodes": int(fine["contact_nodes"][s]),
        })

    load_doc = {"name": load.name, "kind": load.kind, "point": [float(v) for v in load.point]}
    if load.kind == "force":
        load_doc["force"] = [float(v) for v in load.force]
    else:
        load_doc["depths"] = [float(v) for v in load.depths]
    doc = {
        "format": "skelbench-reference",
        "version": FORMAT_VERSION,
        "scene": {"name": scene.name, "file": os.path.relpath(scene.path, root).replace(os.sep, "/"),
                  "inputs": inputs.record(scene, inputs.REFERENCE_INPUTS, load)},
        "render_mesh": {"file": "render_mesh.json", "sha256": rm["_sha256"],
                        "vertices": len(rm["vertices"])},
        "load": load_doc,
        "steps": steps,
        "error_estimate": {
            "method": "grid convergence index (Roache 1994), three levels",
            "safety_factor": SAFETY, "ratio": ratio,
            "levels": [{"h_scale": m["h_scale"], "nodes": m["nodes"], "dofs": m["dofs"],
                        "elements": m["elements"], "seconds": m["total_seconds"]} for m in metas],
            "steps": est_steps,
        },
        "provenance": {
            "element": "P2 tetrahedron, isoparametric (10 nodes)",
            "element_order": 2,
            "quadrature_order": 2,
            "nodes": fmeta["nodes"], "elements": fmeta["elements"], "dofs": fmeta["dofs"],
            "half_model": fmeta["half_model"],
            "solve_seconds": fmeta["total_seconds"],
            "timings": {k: fmeta[k] for k in ("mesh_seconds", "assembly_seconds", "solve_seconds")},
            "mesh_sizes": {"h_probe": scene.reference.h_probe, "h_wall": scene.reference.h_wall,
                           "h_max": scene.reference.h_max, "grading": sizes_of(scene).grading},
            "solver": {"method": fmeta["solver_method"],
                       "rtol": RTOL if "AMG" in fmeta["solver_method"] else None,
                       "factorisations": fmeta["factorisations"], "log": fmeta["solver"]},
            "contact_rule": fmeta.get("contact_rule"),
            "contact_zone": fmeta.get("contact_zone"),
            "contact_candidates": fmeta.get("contact_candidates"),
            "material": {"young": scene.material.young, "poisson": scene.material.poisson},
            "gmsh": gmsh.__version__, "scikit_fem": _version("scikit-fem"),
            "meshio": meshio.__version__, "numpy": np.__version__, "scipy": scipy.__version__,
            "pyamg": pyamg.__version__, "pypardiso": _version("pypardiso"), "mkl": _version("mkl"),
            "python": platform.python_version(),
            "machine": f"{platform.machine()} {os.cpu_count()} cores",
            "created": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "command": regenerate_command(scene, root),
        },
    }
    if "disc_area" in fmeta:
        doc["provenance"]["disc_area"] = {"discrete": fmeta["disc_area"],
                                          "exact": fmeta["disc_area_exact"]}
    path = paths_of(scene, root)["reference"] / f"{load.name}.json"
    atomic_write_json(path, doc, max_bytes=scene.limits.reference_bytes, what="reference")
    return path


def _version(dist: str) -> str | None:
    """The installed version of ``dist``, None if it is not installed."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return None
