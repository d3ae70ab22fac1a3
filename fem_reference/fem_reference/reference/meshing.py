"""Meshing a scene with gmsh: graded quadratic volume meshes and the render surface mesh.

Volume mesh sizes (m), all multiplied by the refinement level's ``h_scale``:

- ``h_probe / 2`` inside a ball of radius ``0.6 r`` around the contact point (the
  contact radius ``sqrt(r d)`` of the deepest default indentation is below ``0.45 r``);
- ``h_probe`` on the footprint disc, growing linearly with the distance from it,
  ``h = h_probe + grading * distance``, up to ``h_max``;
- ``h_probe / 4`` at the disc's rim, where the uniform traction of a ``force`` load jumps and
  the displacement gradient is logarithmically singular, growing at 0.5 m/m;
- ``0.6 h_wall`` along the edges where a clamped face meets a free one and along the re-entrant
  corner edges of square holes (singular stresses), growing at 0.5 m/m;
- ``h_wall`` on hole walls, growing to ``h_max`` over ``2 min_wall``;
- ``h_max`` elsewhere.

The mesh is optimised (gmsh's own tetrahedral optimiser) while still linear and only then raised
to order 2: ``optimize("Netgen")`` after ``setOrder(2)`` silently turns it back into 4-node
tetrahedra (FEM_NOTES pitfall 3).
"""

from __future__ import annotations

from dataclasses import dataclass
import contextlib
import threading

import numpy as np

from .geometry import SolidGeometry, build_solid, surface_groups
from .mesh import TetMesh, gmsh_nodes, mesh_from_gmsh


#: Element size in the contact ball, relative to ``h_probe``.
CONTACT_FACTOR = 0.5
#: Contact zone of an indentation (``volume_mesh(contact=(a0, a1))``, the smallest and largest
#: contact radius): at distance ``rho`` from the contact point the element size is
#: ``h_scale * max(a0, rho) / CONTACT_ELEMENTS`` up to ``rho = CONTACT_BALL * a1``, beyond which
#: it grows at ``CONTACT_GROWTH`` (m/m).
#: Chosen on the hardest default case, ``two_square_holes/indent_edge``, by
#: ``scripts/contact_elements_study.py`` (largest estimated force error over its depths;
#: finest-level DOFs): 8 elements per radius 1.05 % (about 160k DOFs; the levels' forces do not
#: converge monotonically), 9: 0.96 % (176k), 10: 0.21 % (198k), 11: 0.15 % (226k).
CONTACT_ELEMENTS = 10.0
CONTACT_BALL = 1.2
CONTACT_GROWTH = 1.0
#: Element size at the footprint disc's rim, relative to ``h_probe``.
RIM_FACTOR = 0.25
#: Element size along singular edges (clamped-to-free edges, square-hole corners), relative to
#: ``h_wall``.
EDGE_FACTOR = 0.6
#: Growth of the element size away from refined edges (m per m).
EDGE_GRADING = 0.5


#: gmsh keeps one model per process: sessions in threads (a Dask worker running several jobs)
#: take turns.
_GMSH_LOCK = threading.Lock()


@contextlib.contextmanager
def gmsh_session(threads: int = 1):
    """Initialise gmsh quietly for the duration of a block and finalise it afterwards. Off the
    main thread (a Dask worker's task) gmsh does not install its SIGINT handler, which only the
    main thread may."""
    import gmsh

    with _GMSH_LOCK:
        main = threading.current_thread() is threading.main_thread()
        gmsh.initialize(readConfigFiles=False, interruptible=main)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setNumber("General.Verbosity", 1)
            gmsh.option.setNumber("General.NumThreads", threads)
            gmsh.model.add("scene")
            yield gmsh
        finally:
            gmsh.finalize()


def second_order_mesh(gmsh) -> TetMesh:
    """Mesh the current gmsh model: linear tetrahedra, optimised, then raised to order 2.

    Sizes come only from the size fields and ``Mesh.MeshSize*`` options the caller set. The
    optimisation happens while the mesh is linear (``Mesh.Optimize``); ``optimize("Netgen")``
    after ``setOrder(2)`` would turn it back into 4-node tetrahedra (FEM_NOTES pitfall 3).
    """
    linear_tetrahedra(gmsh)
    gmsh.option.setNumber("Mesh.HighOrderOptimize", 0)
    gmsh.model.mesh.setOrder(2)
    return mesh_from_gmsh(gmsh)


def linear_tetrahedra(gmsh) -> None:
    """Generate the current model's optimised linear tetrahedral mesh, sizes only from the
    caller's size fields and ``Mesh.MeshSize*`` options (Frontal-Delaunay surfaces, Delaunay
    volume)."""
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.Algorithm", 6)
    gmsh.option.setNumber("Mesh.Algorithm3D", 1)
    gmsh.option.setNumber("Mesh.Optimize", 1)
    gmsh.model.mesh.generate(3)


@dataclass(frozen=True)
class MeshSizes:
    """Element sizes (m) of the finest reference level; see the module docstring."""

    h_probe: float
    h_wall: float
    h_max: float
    grading: float = 0.15

    def scaled(self, s: float) -> "MeshSizes":
        return MeshSizes(self.h_probe * s, self.h_wall * s, self.h_max * s, self.grading)


def _refinement(f, what: str, entities, h_min: float, h_max: float, dist_max: float,
                sampling: int) -> int:
    """A size field ``h_min`` (m) on the ``what`` (``"CurvesList"`` or ``"SurfacesList"``)
    ``entities``, growing linearly with the distance to ``h_max`` at ``dist_max`` (m)."""
    d = f.add("Distance")
    f.setNumbers(d, what, entities)
    f.setNumber(d, "Sampling", sampling)
    t = f.add("Threshold")
    f.setNumber(t, "InField", d)
    f.setNumber(t, "SizeMin", h_min)
    f.setNumber(t, "SizeMax", h_max)
    f.setNumber(t, "DistMin", 0.0)
    f.setNumber(t, "DistMax", dist_max)
    return t


def _line_refinement(f, curves, h_min: float, h_max: float, growth: float) -> int:
    """A size field ``h_min`` on ``curves`` growing at ``growth`` (m/m) up to ``h_max``."""
    return _refinement(f, "CurvesList", curves, h_min, h_max, (h_max - h_min) / growth, 400)


def volume_mesh(solid: SolidGeometry, point: tuple[float, float], radius: float,
                sizes: MeshSizes, min_wall: float, half: bool = False, threads: int = 1,
                clamped: tuple[str, ...] = ("bottom",), contact: tuple[float, float] | None = None,
                h_scale: float = 1.0) -> TetMesh:
    """Quadratic tetrahedral mesh of ``solid`` refined at the footprint of a probe of radius
    ``radius`` (m) centred at ``point = (x, y)`` (m) on the top face; only the half
    ``y <= Ly/2`` if ``half``. ``clamped`` names the clamped faces, whose edges (where the
    clamped face meets a free one, and the stress is singular) are refined. ``contact`` (m), for
    an indentation, is the range ``(a0, a1)`` of contact radii to resolve, each with
    ``CONTACT_ELEMENTS`` elements across it (see ``CONTACT_ELEMENTS``; ``sizes`` are already
    scaled by ``h_scale``, the contact zone is scaled here)."""
    x0, y0 = point
    Lz = solid.size[2]
    with gmsh_session(threads) as gmsh:
        _, disc = build_solid(gmsh, solid, footprint=(x0, y0, radius), half=half,
                              centre_vertex=True)
        groups = surface_groups(gmsh, solid)
        f = gmsh.model.mesh.field
        fields = []

        ball = f.add("Ball")
        f.setNumber(ball, "Radius", 0.6 * radius)
        f.setNumber(ball, "Thickness", 0.3 * radius)
        f.setNumber(ball, "VIn", CONTACT_FACTOR * sizes.h_probe)
        f.setNumber(ball, "VOut", sizes.h_max)
        f.setNumber(ball, "XCenter", x0)
        f.setNumber(ball, "YCenter", y0)
        f.setNumber(ball, "ZCenter", Lz)
        fields.append(ball)
        if contact is not None:
            a0, a1 = contact
            dist = f"sqrt((x-{x0!r})^2+(y-{y0!r})^2+(z-{Lz!r})^2)"
            parts = []
            for expr in (f"{h_scale * a0 / CONTACT_ELEMENTS!r}",
                         f"{h_scale / CONTACT_ELEMENTS!r}*{dist}",
                         f"{CONTACT_GROWTH!r}*({dist}-{CONTACT_BALL * a1!r})"):
                parts.append(f.add("MathEval"))
                f.setString(parts[-1], "F", expr)
            cone = f.add("Max")
            f.setNumbers(cone, "FieldsList", parts)
            fields.append(cone)

        # h = h_probe + grading * distance from the disc
        fields.append(_refinement(f, "SurfacesList", [disc], sizes.h_probe, sizes.h_max,
                                  (sizes.h_max - sizes.h_probe) / sizes.grading, 60))

        # the traction jumps at the disc's rim: refine a thin torus around it
        Ly = solid.size[1]
        tol = 1e-5 * solid.scale

        def on_cut(c):
            bb = gmsh.model.getBoundingBox(1, c)
            return half and abs(bb[1] - 0.5 * Ly) <= tol and abs(bb[4] - 0.5 * Ly) <= tol

        def edges_of(surfaces):
            out = gmsh.model.getBoundary([(2, s) for s in surfaces], combined=False,
                                         oriented=False)
            return sorted({c for (_, c) in out if not on_cut(c)})

        rim = edges_of([disc])
        fields.append(_line_refinement(f, rim, RIM_FACTOR * sizes.h_probe, sizes.h_max,
                                       EDGE_GRADING))
        # where a clamped face meets a free one the stress is singular: refine along those edges
        held = [s for s, name in groups.items() if name in {f"box.{c}" for c in clamped}]
        if held:
            fields.append(_line_refinement(f, edges_of(held), EDGE_FACTOR * sizes.h_wall,
                                           sizes.h_max, EDGE_GRADING))
        # the corners of square holes are re-entrant edges: refine along them
        corners = []
        for s, name in groups.items():
            if name.startswith("hole") and not name.endswith(".wall"):
                for c in edges_of([s]):
                    bb = gmsh.model.getBoundingBox(1, c)
                    if abs(bb[3] - bb[0]) <= tol and abs(bb[5] - bb[2]) <= tol:
                        corners.append(c)
        if corners:
            fields.append(_line_refinement(f, sorted(set(corners)), EDGE_FACTOR * sizes.h_wall,
                                           sizes.h_max, EDGE_GRADING))

        walls = [s for s, name in groups.items() if name.startswith("hole")]
        if walls:
            fields.append(_refinement(f, "SurfacesList", walls, sizes.h_wall, sizes.h_max,
                                      2.0 * min_wall, 40))

        fmin = f.add("Min")
        f.setNumbers(fmin, "FieldsList", fields)
        f.setAsBackgroundMesh(fmin)
        gmsh.option.setNumber("Mesh.MeshSizeMax", sizes.h_max)
        return second_order_mesh(gmsh)


@dataclass
class RenderMesh:
    """The render mesh as written to ``render_mesh.json`` (see RESULTS.md)."""

    vertices: np.ndarray  # (n, 3) m
    triangles: np.ndarray  # (t, 3), outward counter-clockwise
    triangle_surface: np.ndarray  # (t,)
    surfaces: list[str]
    features: list[dict]
    mesh_size: float
    load_points: list[dict]


def _surface_mesh(solid: SolidGeometry, h: float, points=()):
    with gmsh_session() as gmsh:
        build_solid(gmsh, solid)
        groups = surface_groups(gmsh, solid)
        Lz = solid.size[2]
        embedded = []
        if points:
            top = [s for s, name in groups.items() if name == "box.top"]
            if len(top) != 1:
                raise RuntimeError(f"expected one top face, found {len(top)}")
            tags = [gmsh.model.occ.addPoint(x, y, Lz) for (x, y) in points]
            gmsh.model.occ.synchronize()
            gmsh.model.mesh.embed(0, tags, 2, top[0])
            embedded = tags
        gmsh.option.setNumber("Mesh.MeshSizeMin", h)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.Algorithm", 6)
        gmsh.model.mesh.generate(2)
        coords, index = gmsh_nodes(gmsh)
        names = solid.surface_names()
        tris, labels = [], []
        for (_, s) in gmsh.model.getEntities(2):
            types, _, ntags = gmsh.model.mesh.getElements(2, s)
            for et, nt in zip(types, ntags):
                if et != 2:
                    raise RuntimeError(f"surface mesh holds element type {et}, expected triangles")
                t = index[nt.astype(np.int64)].reshape(-1, 3)
                tris.append(t)
                labels.append(np.full(len(t), names.index(groups[s])))
        corner_nodes, point_nodes = {}, []
        for (_, pt) in gmsh.model.getEntities(0):
            nt, nc, _ = gmsh.model.mesh.getNodes(0, pt)
            if nt.size and pt not in embedded:
                corner_nodes[int(index[int(nt[0])])] = nc[:3]
        for pt in embedded:
            nt, _, _ = gmsh.model.mesh.getNodes(0, pt)
            if nt.size != 1:
                raise RuntimeError("an embedded load point did not become a mesh vertex")
            point_nodes.append(int(index[int(nt[0])]))
    tris = np.vstack(tris)
    labels = np.concatenate(labels)
    # keep the vertices the triangles use
    used = np.unique(tris)
    remap = np.full(coords.shape[0], -1, dtype=np.int64)
    remap[used] = np.arange(used.size)
    return (coords[used], remap[tris], labels, {int(remap[k]): v for k, v in corner_nodes.items()},
            [int(remap[k]) for k in point_nodes])


def render_mesh(solid: SolidGeometry, target_vertices: int, features, rtol: float = 0.01,
                max_tries: int = 8, load_points=()) -> RenderMesh:
    """Surface triangulation of ``solid`` with about ``target_vertices`` vertices.

    ``features`` are the scene's feature points (``Scene.feature_points()``: objects with
    ``kind``, ``hole`` and ``position``); each must be a CAD vertex and is recorded with its
    mesh vertex. ``load_points`` are ``(x, y)`` points (m) of the top face embedded as vertices
    (the scene's load points: the reference is then sampled right under the probe).

    The uniform element size is adjusted by the square root of the vertex-count ratio until the
    count is within ``rtol`` of the target (or ``max_tries`` meshes were made; the closest wins).
    CAD vertices (box and square-hole corners, round-hole rim points) are mesh vertices.
    """
    Lx, Ly, Lz = solid.size
    area = 2 * (Lx * Ly + Ly * Lz + Lx * Lz)
    for h in solid.holes:
        if h.shape == "square":
            area += 4 * 2 * h.half * Ly - 2 * (2 * h.half) ** 2
        else:
            area += 2 * np.pi * h.half * Ly - 2 * np.pi * h.half ** 2
    h = float(np.sqrt(area / (0.866 * target_vertices)))
    best = None
    for _ in range(max_tries):
        v, t, lab, corners, pts = _surface_mesh(solid, h, tuple(load_points))
        err = abs(len(v) - target_vertices) / target_vertices
        if best is None or err < best[0]:
            best = (err, h, v, t, lab, corners, pts)
        if err <= rtol:
            break
        h *= float(np.sqrt(len(v) / target_vertices))
    _, h, v, t, lab, corners, pts = best
    names = solid.surface_names()

    # orient every triangle outward
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    normal = np.cross(b - a, c - a)
    centre = (a + b + c) / 3.0
    out = np.zeros_like(normal)
    for k, name in enumerate(names):
        sel = lab == k
        if np.any(sel):
            out[sel] = solid.outward_normal(name, centre[sel])
    flip = np.einsum("ij,ij->i", normal, out) < 0
    t = t.copy()
    t[flip] = t[flip][:, [0, 2, 1]]

    # features: each expected anchor must be a CAD vertex, hence a mesh vertex
    tol = 1e-7 * solid.scale
    corner_ids = np.array(sorted(corners))
    corner_pos = v[corner_ids]
    found = []
    for feat in features:  # the scene's feature points, in its order
        kind, hole, pos = feat.kind, feat.hole, feat.position
        d = np.linalg.norm(corner_pos - np.asarray(pos), axis=1)
        j = int(np.argmin(d))
        if d[j] > tol:
            raise RuntimeError(f"feature point {kind} at {pos} is not a CAD vertex (nearest {d[j]:.3g} m)")
        vid = int(corner_ids[j])
        v[vid] = pos  # snap to the exact position (OCC vertices agree to ~1e-16 m)
        found.append({"vertex": vid, "kind": kind, "hole": hole,
                      "position": [float(p) for p in pos]})
    Lz = solid.size[2]
    points = []
    for (x, y), vid in zip(load_points, pts):
        v[vid] = (x, y, Lz)
        points.append({"vertex": vid, "position": [float(x), float(y), float(Lz)]})
    return RenderMesh(vertices=v, triangles=t, triangle_surface=lab, surfaces=names,
                      features=found, mesh_size=h, load_points=points)
