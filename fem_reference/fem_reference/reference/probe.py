"""Evaluating a P2 field at arbitrary points of a curved quadratic tetrahedral mesh.

scikit-fem's ``probes``/``interpolator`` fail on second-order meshes (their Newton inversion
does not converge for points on a curved boundary), and points on a curved face can lie outside
the straight-sided cell. Here each point is located among the straight-sided cells nearest to it
(k-d tree on cell centroids, barycentric coordinates), then the isoparametric map
``x(X) = sum_i N_i(X) x_i`` of each candidate is inverted by Newton's method from the straight
guess; the candidate whose reference coordinates are least outside the reference tetrahedron
wins. The residual ``|x(X) - p|`` is returned so that callers can check it.
"""

from __future__ import annotations

import numpy as np
import skfem
from scipy.spatial import cKDTree

from ..elasticity import component_dofs


def _p2_shape(X: np.ndarray):
    """P2 shape functions and their gradients at reference points X (3, n).

    Returns ``N`` (10, n) and ``dN`` (10, 3, n), in the local order of
    :class:`skfem.ElementTetP2` (vertices 0-3, then edges 01, 12, 02, 03, 13, 23).
    """
    x, y, z = X
    l0 = 1.0 - x - y - z
    lam = [l0, x, y, z]
    dlam = [np.array([-1.0, -1.0, -1.0]), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]),
            np.array([0, 0, 1.0])]
    edges = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]
    n = x.size
    N = np.empty((10, n))
    dN = np.empty((10, 3, n))
    for i in range(4):
        N[i] = lam[i] * (2.0 * lam[i] - 1.0)
        dN[i] = dlam[i][:, None] * (4.0 * lam[i] - 1.0)
    for k, (a, b) in enumerate(edges):
        N[4 + k] = 4.0 * lam[a] * lam[b]
        dN[4 + k] = 4.0 * (dlam[a][:, None] * lam[b] + dlam[b][:, None] * lam[a])
    return N, dN


def _locate(nodes: np.ndarray, tree: cKDTree, pts: np.ndarray, k: int):
    """Best cell of each point (n, 3) among its ``k`` nearest by centroid: cells, reference
    coordinates (3, n), how far outside (0 = inside) and the residual ``|x(X) - p|`` (m)."""
    _, cand = tree.query(pts, k=k)
    cand = cand.reshape(pts.shape[0], k)
    best_cell = np.full(pts.shape[0], -1)
    best_X = np.zeros((3, pts.shape[0]))
    best_out = np.full(pts.shape[0], np.inf)
    best_res = np.full(pts.shape[0], np.inf)
    for j in range(k):
        cells = cand[:, j]
        xn = nodes[:, :, cells]  # (3, 10, n)
        # straight-sided guess from the corner vertices
        v0 = xn[:, 0, :]
        A = np.stack([xn[:, 1, :] - v0, xn[:, 2, :] - v0, xn[:, 3, :] - v0], axis=1)  # (3,3,n)
        X = np.linalg.solve(np.moveaxis(A, 2, 0), (pts.T - v0).T[..., None])[..., 0].T
        for _ in range(8):
            N, dN = _p2_shape(X)
            xm = np.einsum("dkn,kn->dn", xn, N)
            J = np.einsum("dkn,ken->nde", xn, dN)
            r = pts.T - xm
            dX = np.linalg.solve(J, r.T[..., None])[..., 0].T
            X = X + dX
            if np.max(np.abs(dX)) < 1e-13:
                break
        N, _ = _p2_shape(X)
        res = np.linalg.norm(pts.T - np.einsum("dkn,kn->dn", xn, N), axis=0)
        lam = np.vstack([1.0 - X.sum(axis=0), X])
        out = np.maximum(0.0, -lam.min(axis=0))
        better = (out < best_out - 1e-14) | ((np.abs(out - best_out) <= 1e-14) & (res < best_res))
        best_out = np.where(better, out, best_out)
        best_res = np.where(better, res, best_res)
        best_cell = np.where(better, cells, best_cell)
        best_X = np.where(better[None, :], X, best_X)
    return best_cell, best_X, best_out, best_res


class PointLocator:
    """Locate points in a :class:`skfem.MeshTet2` and evaluate P2 fields there.

    Parameters
    ----------
    mesh : skfem.MeshTet2
    points : array (3, n)
        Query points (m).
    candidates : int
        How many nearest cells (by centroid) to try per point.
    retry : int
        Points found in none of them are tried again among ``retry * candidates`` cells.
    """

    def __init__(self, mesh: skfem.MeshTet2, points: np.ndarray, candidates: int = 24,
                 retry: int = 8):
        self.sbasis = skfem.Basis(mesh, skfem.ElementTetP2(), intorder=1)
        nodes = self.sbasis.doflocs[:, self.sbasis.element_dofs]  # (3, 10, E)
        centroids = mesh.p[:, mesh.t].mean(axis=1).T
        tree = cKDTree(centroids)
        pts = np.asarray(points, dtype=float).T  # (n, 3)
        cell, X, out, res = _locate(nodes, tree, pts, min(candidates, centroids.shape[0]))
        # A point on a curved face of a thin wall can have its cell beyond the nearest few
        # centroids (long flat cells of the coarser levels): try those points again among
        # ``retry`` times as many.
        again = np.flatnonzero(out > 1e-9)
        k2 = min(retry * candidates, centroids.shape[0])
        if again.size and k2 > candidates:
            c2, X2, o2, r2 = _locate(nodes, tree, pts[again], k2)
            better = o2 < out[again]
            idx = again[better]
            cell[idx], X[:, idx], out[idx], res[idx] = c2[better], X2[:, better], o2[better], r2[better]
        self.cells = cell
        self.X = X
        #: how far outside the reference tetrahedron each point's coordinates are (0 = inside)
        self.outside = out
        #: |x(X) - p| (m) for each point
        self.residual = res
        self._N, _ = _p2_shape(X)

    def evaluate(self, vbasis: skfem.Basis, u: np.ndarray) -> np.ndarray:
        """Evaluate the vector P2 field ``u`` (DOF vector of ``vbasis``) at the points, (n, 3)."""
        edofs = self.sbasis.element_dofs[:, self.cells]  # scalar P2 DOFs, (10, n)
        nv = self.sbasis.mesh.nvertices
        out = np.empty((edofs.shape[1], 3))
        for c in range(3):
            scalar = u[component_dofs(vbasis, c)]
            if scalar.size != self.sbasis.N or vbasis.nodal_dofs.shape[1] != nv:
                raise ValueError("vector basis does not match the located mesh")
            out[:, c] = np.sum(self._N * scalar[edofs], axis=0)
        return out
