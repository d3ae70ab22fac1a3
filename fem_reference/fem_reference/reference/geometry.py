"""gmsh OpenCASCADE geometry of a scene: the box minus its through-holes.

The solid is ``[0, Lx] x [0, Ly] x [0, Lz]`` (m) minus prisms along y. A round hole is built from
four quarter arcs, so that its four rim points at 0, 90, 180 and 270 degrees (in the x-z plane)
are CAD vertices on both end faces, and its wall consists of four quarter-cylinder faces. For a
load case, the probe's footprint disc is imprinted on the top face (``fragment``), so that a
uniform traction over the disc is a sum over mesh facets and the mesh can be refined there.

Surfaces are grouped and named as in ``fem_reference/RESULTS.md``: ``box.bottom`` ... ``box.y1``,
``holeK.bottom|top|x0|x1`` (square hole K) and ``holeK.wall`` (round hole K).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

BOX_FACES = ("bottom", "top", "x0", "x1", "y0", "y1")


@dataclass(frozen=True)
class HoleGeometry:
    """One through-hole along y: ``shape`` is ``"square"`` or ``"round"``; ``half`` is half the
    side (square) or the radius (round), in m; ``center`` is ``(x, z)`` in m."""

    shape: str
    center: tuple[float, float]
    half: float


@dataclass(frozen=True)
class SolidGeometry:
    """Box size ``(Lx, Ly, Lz)`` (m) and holes."""

    size: tuple[float, float, float]
    holes: tuple[HoleGeometry, ...]

    @property
    def scale(self) -> float:
        """A length scale of the solid (m): its largest side."""
        return max(self.size)

    def surface_names(self) -> list[str]:
        """All surface group names, in the order ``triangle_surface`` indexes them."""
        names = [f"box.{f}" for f in BOX_FACES]
        for k, h in enumerate(self.holes):
            if h.shape == "square":
                names += [f"hole{k}.{s}" for s in ("bottom", "top", "x0", "x1")]
            else:
                names.append(f"hole{k}.wall")
        return names

    def classify_surface(self, bbox, tol: float) -> str:
        """Name of the surface group of a CAD face with bounding box
        ``(xmin, ymin, zmin, xmax, ymax, zmax)``."""
        xmin, ymin, zmin, xmax, ymax, zmax = bbox
        Lx, Ly, Lz = self.size
        planes = {"bottom": (zmin, zmax, 0.0), "top": (zmin, zmax, Lz), "x0": (xmin, xmax, 0.0),
                  "x1": (xmin, xmax, Lx), "y0": (ymin, ymax, 0.0), "y1": (ymin, ymax, Ly)}
        for name, (lo, hi, v) in planes.items():
            if abs(lo - v) <= tol and abs(hi - v) <= tol:
                return f"box.{name}"
        if abs(ymin - 0.5 * Ly) <= tol and abs(ymax - 0.5 * Ly) <= tol:
            return "symmetry"  # the cut face of a half model
        for k, h in enumerate(self.holes):
            cx, cz = h.center
            w = h.half
            inside = (xmin >= cx - w - tol and xmax <= cx + w + tol
                      and zmin >= cz - w - tol and zmax <= cz + w + tol)
            if not inside:
                continue
            if h.shape == "round":
                return f"hole{k}.wall"
            walls = {"bottom": (zmin, zmax, cz - w), "top": (zmin, zmax, cz + w),
                     "x0": (xmin, xmax, cx - w), "x1": (xmin, xmax, cx + w)}
            for name, (lo, hi, v) in walls.items():
                if abs(lo - v) <= tol and abs(hi - v) <= tol:
                    return f"hole{k}.{name}"
        raise ValueError(f"CAD face with bounding box {bbox} matches no surface of the scene")

    def outward_normal(self, name: str, x: np.ndarray) -> np.ndarray:
        """Outward unit normal (of the material) of surface group ``name`` at points x (n, 3)."""
        group, part = name.split(".")
        n = np.zeros_like(x)
        if group == "box":
            axis, sign = {"bottom": (2, -1), "top": (2, 1), "x0": (0, -1), "x1": (0, 1),
                          "y0": (1, -1), "y1": (1, 1)}[part]
            n[:, axis] = sign
            return n
        h = self.holes[int(group[4:])]
        cx, cz = h.center
        if part == "wall":
            d = np.stack([cx - x[:, 0], np.zeros(len(x)), cz - x[:, 2]], axis=1)
            return d / np.linalg.norm(d, axis=1, keepdims=True)
        # a hole wall's outward normal points into the hole
        axis, sign = {"bottom": (2, 1), "top": (2, -1), "x0": (0, 1), "x1": (0, -1)}[part]
        n[:, axis] = sign
        return n


def build_solid(gmsh, solid: SolidGeometry, footprint: tuple[float, float, float] | None = None,
                half: bool = False, centre_vertex: bool = False):
    """Create the solid in the current gmsh model with OpenCASCADE and synchronise.

    Parameters
    ----------
    footprint : (x, y, r) or None
        Centre (m) and radius (m) of a disc to imprint on the top face.
    half : bool
        Keep only the half ``y <= Ly/2`` (for loads symmetric about the plane ``y = Ly/2``).
    centre_vertex : bool
        Make the footprint's centre a geometric vertex (so that the mesh has a node there; in
        a half model the centre lies on the cut edge, which it splits).

    Returns
    -------
    volume : int
        The tag of the solid.
    disc : int or None
        The tag of the imprinted footprint surface.
    """
    occ = gmsh.model.occ
    Lx, Ly, Lz = solid.size
    ext = 0.05 * Ly
    box = occ.addBox(0.0, 0.0, 0.0, Lx, Ly, Lz)
    tools = []
    for h in solid.holes:
        cx, cz = h.center
        w = h.half
        if h.shape == "square":
            tools.append((3, occ.addBox(cx - w, -ext, cz - w, 2 * w, Ly + 2 * ext, 2 * w)))
        else:
            c = occ.addPoint(cx, -ext, cz)
            pts = [occ.addPoint(cx + w * math.cos(a), -ext, cz + w * math.sin(a))
                   for a in (0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi)]
            arcs = [occ.addCircleArc(pts[i], c, pts[(i + 1) % 4]) for i in range(4)]
            occ.remove([(0, c)])
            disk = occ.addPlaneSurface([occ.addCurveLoop(arcs)])
            out = occ.extrude([(2, disk)], 0.0, Ly + 2 * ext, 0.0)
            tools += [e for e in out if e[0] == 3]
    body = [(3, box)]
    if tools:
        body, _ = occ.cut(body, tools)
    disc = None
    if footprint is not None:
        x0, y0, r = footprint
        d = occ.addDisk(x0, y0, Lz, r, r)
        body, _ = occ.fragment(body, [(2, d)])
    if half:
        keep = occ.addBox(-ext, -ext, -ext, Lx + 2 * ext, 0.5 * Ly + ext, Lz + 2 * ext)
        body, _ = occ.intersect(body, [(3, keep)])
    if footprint is not None and centre_vertex:
        x0, y0, _ = footprint
        body, _ = occ.fragment(body, [(0, occ.addPoint(x0, y0, Lz))])
    occ.synchronize()
    vols = [t for (dim, t) in gmsh.model.getEntities(3)]
    if len(vols) != 1:
        raise RuntimeError(f"the CAD solid has {len(vols)} volumes, expected 1")
    if footprint is not None:
        x0, y0, r = footprint
        tol = 1e-5 * solid.scale
        for (_, s) in gmsh.model.getEntities(2):
            bb = gmsh.model.getBoundingBox(2, s)
            if (abs(bb[2] - Lz) <= tol and abs(bb[5] - Lz) <= tol
                    and bb[0] >= x0 - r - tol and bb[3] <= x0 + r + tol
                    and bb[1] >= y0 - r - tol and bb[4] <= y0 + r + tol):
                disc = s
        if disc is None:
            raise RuntimeError("the footprint disc was not imprinted on the top face")
    return vols[0], disc


def surface_groups(gmsh, solid: SolidGeometry) -> dict[int, str]:
    """Map every CAD surface tag of the current model to its group name."""
    tol = 1e-5 * solid.scale
    return {s: solid.classify_surface(gmsh.model.getBoundingBox(2, s), tol)
            for (_, s) in gmsh.model.getEntities(2)}
