"""Carries a field from a mesh of one's own to the render vertices, by barycentric location.

A method run outside skelbench computes its displacement on its own mesh; `skelbench score`
wants it at the scene's render vertices (`meshes/NAME/render_mesh.json`, in their order).
`locate` finds, for every render vertex `x`:

- on a surface mesh (points, triangles): the closest point `q` of the closest triangle, and
  `q`'s barycentric weights `(l0, l1, l2)` in it;
- on a volume mesh (points, tetrahedra): the tetrahedron that contains `x` and `x`'s
  barycentric weights in it (solving `x = sum_i l_i p_i`, `sum_i l_i = 1`), or, for a vertex
  outside every tetrahedron, the closest point of the closest boundary face (a face of exactly
  one tetrahedron), as on a surface mesh;

so that the carried field is `u(x) = sum_i l_i u(p_i)`: exact for a field linear in position
on each cell (P1 interpolation), so for any linear field `u(x) = A x + b`.

With each location comes a `TransferReport`: per render vertex, the distance (m) from it to the
mesh (0 inside a tetrahedron), its maximum, mean and 99th percentile, and how many vertices lie
farther than a tolerance (default: 1 % of the diagonal of the render vertices' bounding box).
Beyond the tolerance `locate` warns (`TransferWarning`), or raises `TransferError` with
`strict=True`: the two meshes are then not of the same solid, or not in the same frame or units.

The search is vectorised: a k-d tree over the cells' centroids (`scipy.spatial.cKDTree`) bounds
the candidate cells of each vertex (a cell can hold or be closest to `x` only if its centroid
lies within its own radius of `x`, resp. of the best distance found so far); without scipy the
same bounds are applied by brute force over blocks of vertices, which is slower (it scales as
vertices x cells) but gives the same answer. SI units: positions and distances in m.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

try:  # optional: the k-d tree search; the brute-force bounds below give the same answer
    from scipy.spatial import cKDTree as _KDTree
except ImportError:  # pragma: no cover - exercised only where scipy is missing
    _KDTree = None

DEFAULT_TOLERANCE = 0.01
"""The default tolerance of the distance report, as a fraction of the diagonal of the render
vertices' bounding box."""

INSIDE_EPS = 1e-9
"""A vertex is inside a tetrahedron when each barycentric weight is at least `-INSIDE_EPS`
(dimensionless: a vertex on a face, up to rounding, is inside)."""

_NEAREST = 8  # centroids queried for the first distance bound on a surface
_BLOCK = 2_000_000  # (vertex, cell) pairs evaluated at once


class TransferError(ValueError):
    """The render vertices lie farther from the mesh than the tolerance (with `strict=True`), or
    the mesh or field is malformed (the message names which array and why)."""


class TransferWarning(UserWarning):
    """The render vertices lie farther from the mesh than the tolerance."""


@dataclass(frozen=True)
class TransferReport:
    """How far the render vertices lie from the mesh a field was carried from.

    Attributes
    ----------
    distance
        (V,) distance (m) of each render vertex to the mesh: 0 inside a tetrahedron, else to the
        closest point of the closest (boundary) triangle.
    tolerance
        The tolerance (m) the distances were judged against.
    """

    distance: np.ndarray
    tolerance: float

    @property
    def max(self) -> float:
        """The largest distance (m)."""
        return float(self.distance.max()) if len(self.distance) else 0.0

    @property
    def mean(self) -> float:
        """The mean distance (m)."""
        return float(self.distance.mean()) if len(self.distance) else 0.0

    @property
    def p99(self) -> float:
        """The 99th percentile of the distances (m, linear interpolation between order statistics)."""
        return float(np.percentile(self.distance, 99)) if len(self.distance) else 0.0

    @property
    def beyond(self) -> int:
        """How many render vertices lie farther than the tolerance."""
        return int(np.count_nonzero(self.distance > self.tolerance))

    def __str__(self) -> str:
        mm = 1e3
        return (
            f"render vertices to the mesh: max {self.max * mm:.4g} mm, mean {self.mean * mm:.4g} mm, "
            f"99th percentile {self.p99 * mm:.4g} mm; {self.beyond} of {len(self.distance)} beyond "
            f"{self.tolerance * mm:.4g} mm"
        )


@dataclass(frozen=True)
class Location:
    """Where each render vertex lies on the mesh: the nodes of its cell and its barycentric
    weights there (`apply` interpolates a nodal field with them), and the distance report.

    Attributes
    ----------
    nodes
        (V, k) node indices of the cell each vertex was located in (k = 3: a triangle, the
        closest point's; k = 4: a tetrahedron; a vertex outside every tetrahedron has its
        boundary triangle's three nodes and a fourth of weight 0).
    weights
        (V, k) barycentric weights, each row summing to 1.
    inside
        (V,) whether the vertex lies in a tetrahedron (always False on a surface mesh).
    report
        The distances from the vertices to the mesh.
    """

    nodes: np.ndarray
    weights: np.ndarray
    inside: np.ndarray
    report: TransferReport

    def apply(self, field: Any, axis: int = 0) -> np.ndarray:
        """The nodal `field` interpolated at the render vertices.

        `field` has one entry per mesh point along `axis` (for example (N,), (N, 3), or
        (S, N, 3) with `axis=1`); the result has V entries along that axis, in the units of
        `field`.
        """
        f = np.moveaxis(np.asarray(field, dtype=float), axis, 0)
        if len(f) <= int(self.nodes.max(initial=-1)):
            raise TransferError(f"field: {len(f)} entries along axis {axis}, but the mesh has node {int(self.nodes.max())}")
        w = self.weights.reshape(self.weights.shape + (1,) * (f.ndim - 1))
        return np.moveaxis((f[self.nodes] * w).sum(axis=1), 0, axis)


def locate(points: Any, cells: Any, targets: Any, *, tolerance: float | None = None, strict: bool = False) -> Location:
    """Locates every target (render vertex) on the mesh (`points`, `cells`).

    Parameters
    ----------
    points
        (N, 3) mesh node positions, m.
    cells
        (M, 3) triangles (a surface mesh) or (M, 4) tetrahedra (a volume mesh), as node indices.
        Degenerate cells are allowed: a zero-area triangle is reached through its edges, a
        zero-volume tetrahedron never contains a vertex.
    targets
        (V, 3) the positions to locate, m (the render vertices).
    tolerance
        The distance (m) beyond which a target counts as off the mesh; default
        `DEFAULT_TOLERANCE` times the diagonal of the targets' bounding box.
    strict
        Raise `TransferError` instead of warning when a target lies beyond the tolerance.

    Returns
    -------
    Location
        The cells and weights, and the distance report.
    """
    p = _points(points, "points")
    c = np.asarray(cells)
    x = _points(targets, "targets")
    if c.ndim != 2 or c.shape[1] not in (3, 4) or len(c) == 0:
        raise TransferError(f"cells: shape {c.shape}, expected (M, 3) triangles or (M, 4) tetrahedra, M >= 1")
    if not np.issubdtype(c.dtype, np.integer):
        raise TransferError(f"cells: dtype {c.dtype}, expected node indices (integers)")
    c = c.astype(np.int64)
    if c.min() < 0 or c.max() >= len(p):
        raise TransferError(f"cells: node index {int(c.max() if c.max() >= len(p) else c.min())} out of range for {len(p)} points")
    if tolerance is None:
        tolerance = DEFAULT_TOLERANCE * (float(np.linalg.norm(x.max(axis=0) - x.min(axis=0))) if len(x) else 0.0)
    if c.shape[1] == 3:
        nodes, weights, dist = _on_surface(p, c, x)
        inside = np.zeros(len(x), dtype=bool)
    else:
        nodes, weights, dist, inside = _in_volume(p, c, x)
    report = TransferReport(dist, float(tolerance))
    if report.beyond:
        message = f"{report} (tolerance {tolerance * 1e3:.4g} mm): the meshes differ"
        if strict:
            raise TransferError(message)
        warnings.warn(message, TransferWarning, stacklevel=2)
    return Location(nodes, weights, inside, report)


def transfer_field(
    points: Any,
    cells: Any,
    field: Any,
    targets: Any,
    *,
    axis: int = 0,
    tolerance: float | None = None,
    strict: bool = False,
) -> tuple[np.ndarray, TransferReport]:
    """Carries the nodal `field` of the mesh (`points`, `cells`) to `targets`: `locate`, then
    `Location.apply`. Returns the field at the targets (V entries along `axis`, units of
    `field`) and the distance report (m). See `locate` for the parameters."""
    where = locate(points, cells, targets, tolerance=tolerance, strict=strict)
    return where.apply(field, axis=axis), where.report


def boundary_faces(tetrahedra: Any) -> np.ndarray:
    """(F, 3) the faces that belong to exactly one of the (M, 4) `tetrahedra`: the boundary."""
    t = np.asarray(tetrahedra, dtype=np.int64)
    faces = np.concatenate([t[:, [1, 2, 3]], t[:, [0, 2, 3]], t[:, [0, 1, 3]], t[:, [0, 1, 2]]])
    key = np.sort(faces, axis=1)
    _, first, count = np.unique(key, axis=0, return_index=True, return_counts=True)
    return faces[first[count == 1]]


def _points(a: Any, what: str) -> np.ndarray:
    try:
        p = np.asarray(a, dtype=float)
    except (TypeError, ValueError) as e:
        raise TransferError(f"{what}: not an array of numbers ({e})") from None
    if p.ndim != 2 or p.shape[1] != 3:
        raise TransferError(f"{what}: shape {p.shape}, expected (N, 3) positions in m")
    if not np.isfinite(p).all():
        raise TransferError(f"{what}[{int(np.argwhere(~np.isfinite(p))[0][0])}]: not finite")
    return p


class _Centroids:
    """The cells' centroids, searched by k-d tree or, without scipy, by brute force."""

    def __init__(self, centroids: np.ndarray):
        self.c = centroids
        self.tree = _KDTree(centroids) if _KDTree is not None else None

    def nearest(self, x: np.ndarray, k: int) -> np.ndarray:
        """(V, k) indices of the k nearest centroids of each target."""
        k = min(k, len(self.c))
        if self.tree is not None:
            _, idx = self.tree.query(x, k=k)
            return idx.reshape(len(x), k)
        out = np.empty((len(x), k), dtype=np.int64)
        for s in self._blocks(len(x)):
            d2 = ((x[s, None, :] - self.c[None, :, :]) ** 2).sum(axis=2)
            out[s] = np.argpartition(d2, k - 1, axis=1)[:, :k] if k < len(self.c) else np.arange(k)
        return out

    def within(self, x: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(target, cell) index pairs with the cell's centroid within `r[target]` of the target."""
        if self.tree is not None:
            lists = self.tree.query_ball_point(x, r, return_sorted=False)
            counts = np.fromiter((len(l) for l in lists), dtype=np.int64, count=len(lists))
            cells = np.fromiter((j for l in lists for j in l), dtype=np.int64, count=int(counts.sum()))
            return np.repeat(np.arange(len(x)), counts), cells
        ti, ci = [], []
        for s in self._blocks(len(x)):
            d2 = ((x[s, None, :] - self.c[None, :, :]) ** 2).sum(axis=2)
            a, b = np.nonzero(d2 <= (r[s, None] ** 2))
            ti.append(a + s.start)
            ci.append(b)
        return np.concatenate(ti), np.concatenate(ci)

    def _blocks(self, n: int):
        step = max(1, _BLOCK // max(1, len(self.c)))
        return (slice(i, min(n, i + step)) for i in range(0, n, step))


def _on_surface(p: np.ndarray, tri: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest point of the closest triangle: (V, 3) nodes, (V, 3) weights, (V,) distances."""
    corners = p[tri]
    centroid = corners.mean(axis=1)
    radius = np.sqrt(((corners - centroid[:, None, :]) ** 2).sum(axis=2)).max(axis=1)
    search = _Centroids(centroid)
    # A first bound: the best of the triangles of the nearest centroids.
    near = search.nearest(x, _NEAREST)
    ti = np.repeat(np.arange(len(x)), near.shape[1])
    d2, _ = _closest_on_triangles(x[ti], corners[near.ravel()])
    bound = np.sqrt(d2.reshape(len(x), -1).min(axis=1))
    # Every triangle that can be as close: |x - c_T| - r_T <= bound, so |x - c_T| <= bound + max r.
    ti, ci = search.within(x, bound + radius.max() * (1 + 1e-12) + 1e-300)
    gap = np.sqrt(((x[ti] - centroid[ci]) ** 2).sum(axis=1)) - radius[ci]
    keep = gap <= bound[ti] * (1 + 1e-9) + 1e-15
    ti, ci = ti[keep], ci[keep]
    best_d2 = np.full(len(x), np.inf)
    best_w = np.zeros((len(x), 3))
    best_c = np.zeros(len(x), dtype=np.int64)
    for s in range(0, len(ti), _BLOCK):
        t, c = ti[s : s + _BLOCK], ci[s : s + _BLOCK]
        d2, w = _closest_on_triangles(x[t], corners[c])
        order = np.lexsort((d2, t))
        t, c, d2, w = t[order], c[order], d2[order], w[order]
        first = np.r_[True, t[1:] != t[:-1]]
        t, c, d2, w = t[first], c[first], d2[first], w[first]
        better = d2 < best_d2[t]
        best_d2[t[better]] = d2[better]
        best_w[t[better]] = w[better]
        best_c[t[better]] = c[better]
    return tri[best_c], best_w, np.sqrt(best_d2)


def _closest_on_triangles(x: np.ndarray, corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per pair, the squared distance from x to the closest point of the triangle (corners
    (n, 3, 3)) and that point's barycentric weights (n, 3). The closest point is the projection
    into the plane where it falls inside a non-degenerate triangle, else the closest point of
    the three edges (a zero-length edge is its endpoint), so degenerate triangles give finite
    answers."""
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    n = len(x)
    best = np.full(n, np.inf)
    w = np.zeros((n, 3))
    for i, j in ((0, 1), (1, 2), (2, 0)):
        pi, pj = corners[:, i], corners[:, j]
        e = pj - pi
        ee = (e * e).sum(axis=1)
        t = np.where(ee > 0, ((x - pi) * e).sum(axis=1) / np.where(ee > 0, ee, 1.0), 0.0)
        t = np.clip(t, 0.0, 1.0)
        q = pi + t[:, None] * e
        d2 = ((x - q) ** 2).sum(axis=1)
        better = d2 < best
        best[better] = d2[better]
        w[better] = 0.0
        w[better, i] = 1.0 - t[better]
        w[better, j] = t[better]
    e0, e1, v = b - a, c - a, x - a
    d00, d01, d11 = (e0 * e0).sum(axis=1), (e0 * e1).sum(axis=1), (e1 * e1).sum(axis=1)
    d20, d21 = (v * e0).sum(axis=1), (v * e1).sum(axis=1)
    det = d00 * d11 - d01 * d01
    ok = det > 1e-12 * d00 * d11
    safe = np.where(ok, det, 1.0)
    lb = (d11 * d20 - d01 * d21) / safe
    lc = (d00 * d21 - d01 * d20) / safe
    la = 1.0 - lb - lc
    ok &= (la >= 0) & (lb >= 0) & (lc >= 0)
    q = a + lb[:, None] * e0 + lc[:, None] * e1
    d2 = ((x - q) ** 2).sum(axis=1)
    better = ok & (d2 <= best)
    best[better] = d2[better]
    w[better] = np.stack([la, lb, lc], axis=1)[better]
    return best, w


def _in_volume(p: np.ndarray, tet: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Containing tetrahedron, else the closest boundary face: (V, 4) nodes, (V, 4) weights,
    (V,) distances, (V,) inside."""
    corners = p[tet]
    centroid = corners.mean(axis=1)
    radius = np.sqrt(((corners - centroid[:, None, :]) ** 2).sum(axis=2)).max(axis=1)
    # x = p0 + J l with J = [p1 - p0, p2 - p0, p3 - p0]; l0 = 1 - sum(l).
    jac = np.stack([corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 0]], axis=2)
    det = np.linalg.det(jac)
    scale = np.maximum(radius, 1e-300) ** 3
    ok = np.abs(det) > 1e-12 * scale
    inv = np.zeros_like(jac)
    inv[ok] = np.linalg.inv(jac[ok])
    search = _Centroids(centroid)
    ti, ci = search.within(x, np.full(len(x), radius.max() * (1 + 1e-12) + 1e-300))
    keep = ok[ci] & (((x[ti] - centroid[ci]) ** 2).sum(axis=1) <= (radius[ci] * (1 + 1e-9)) ** 2)
    ti, ci = ti[keep], ci[keep]
    best_min = np.full(len(x), -np.inf)
    best_w = np.zeros((len(x), 4))
    best_c = np.zeros(len(x), dtype=np.int64)
    for s in range(0, len(ti), _BLOCK):
        t, c = ti[s : s + _BLOCK], ci[s : s + _BLOCK]
        l123 = np.einsum("nij,nj->ni", inv[c], x[t] - corners[c, 0])
        w = np.concatenate([1.0 - l123.sum(axis=1, keepdims=True), l123], axis=1)
        m = w.min(axis=1)
        order = np.lexsort((-m, t))
        t, c, m, w = t[order], c[order], m[order], w[order]
        first = np.r_[True, t[1:] != t[:-1]]
        t, c, m, w = t[first], c[first], m[first], w[first]
        better = m > best_min[t]
        best_min[t[better]] = m[better]
        best_w[t[better]] = w[better]
        best_c[t[better]] = c[better]
    inside = best_min >= -INSIDE_EPS
    nodes = tet[best_c].copy()
    weights = best_w
    dist = np.zeros(len(x))
    out = np.nonzero(~inside)[0]
    if len(out):
        faces = boundary_faces(tet)
        fn, fw, fd = _on_surface(p, faces, x[out])
        nodes[out, :3], nodes[out, 3] = fn, fn[:, 0]
        weights[out, :3], weights[out, 3] = fw, 0.0
        dist[out] = fd
    return nodes, weights, dist, inside
