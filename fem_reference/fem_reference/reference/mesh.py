"""Second-order tetrahedral meshes taken from a live gmsh model.

scikit-fem's ``MeshTet.load`` of a second-order gmsh file loses the named boundaries
(scikit-fem issues #1179, #1203), so the mesh is read from the gmsh API directly: the 10-node
tetrahedra (gmsh element type 11) become a :class:`skfem.MeshTet2` whose edge nodes sit where
gmsh put them, on the CAD surface for boundary edges (isoparametric, curved geometry).

Boundaries are selected by coordinates (every face of a scene is a plane ``x_i = const`` or a
cylinder around a hole axis), which needs no tags at all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import skfem

# gmsh's 10-node tetrahedron numbers its edge nodes 01, 12, 02, 03, 23, 13; scikit-fem's P2
# element expects 01, 12, 02, 03, 13, 23 (``ElementTetP2.doflocs``): swap the last two.
_GMSH_TO_SKFEM_TET10 = np.array([0, 1, 2, 3, 4, 5, 6, 7, 9, 8])
_TET10_EDGES = np.array([[0, 1], [1, 2], [0, 2], [0, 3], [1, 3], [2, 3]])


class MeshError(RuntimeError):
    """The mesh generator produced something unusable (no tetrahedra, inverted elements)."""


@dataclass
class TetMesh:
    """A quadratic tetrahedral mesh and the figures that describe it.

    Attributes
    ----------
    mesh : skfem.MeshTet2
        Isoparametric quadratic mesh (positions in m).
    nodes : int
        Number of mesh nodes (vertices and edge nodes).
    elements : int
        Number of tetrahedra.
    """

    mesh: skfem.MeshTet2
    nodes: int
    elements: int

    @property
    def vertices(self) -> np.ndarray:
        """Corner-vertex positions, shape (3, N) (m)."""
        return self.mesh.p

    @property
    def tets(self) -> np.ndarray:
        """Corner connectivity, shape (4, E)."""
        return self.mesh.t

    def volume(self) -> float:
        """Volume of the curved mesh (m^3), by quadrature of ``|det DF|``."""
        basis = skfem.Basis(self.mesh, skfem.ElementTetP0(), intorder=2)
        return float(np.sum(basis.dx))


def gmsh_nodes(gmsh) -> tuple[np.ndarray, np.ndarray]:
    """The current gmsh model's node coordinates ``(n, 3)`` (m) and the map from gmsh node tags
    to their rows (``-1`` for tags that are not nodes)."""
    tags, coords, _ = gmsh.model.mesh.getNodes()
    if tags.size == 0:
        raise MeshError("gmsh produced no nodes")
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(tags.size)
    return coords.reshape(-1, 3), index


def mesh_from_gmsh(gmsh) -> TetMesh:
    """Read the current gmsh model's second-order volume mesh.

    Parameters
    ----------
    gmsh : module
        The initialised ``gmsh`` module whose model holds a mesh generated with
        ``generate(3)`` and ``setOrder(2)``.

    Returns
    -------
    TetMesh
    """
    coords, index = gmsh_nodes(gmsh)

    types, _, node_tags = gmsh.model.mesh.getElements(dim=3)
    tet10 = None
    for etype, ntags in zip(types, node_tags):
        if etype == 11:
            tet10 = index[ntags.astype(np.int64)].reshape(-1, 10)
        elif etype != 11:
            raise MeshError(f"unexpected 3D element type {etype} (want 10-node tetrahedra)")
    if tet10 is None or tet10.shape[0] == 0:
        raise MeshError("gmsh produced no 10-node tetrahedra (was setOrder(2) called?)")
    if np.any(tet10 < 0):
        raise MeshError("tetrahedron refers to an unknown node")
    tet10 = tet10[:, _GMSH_TO_SKFEM_TET10]

    # Check the edge-node convention: each edge node lies near the midpoint of its edge.
    p = coords
    mids = 0.5 * (p[tet10[:, _TET10_EDGES[:, 0]]] + p[tet10[:, _TET10_EDGES[:, 1]]])
    lengths = np.linalg.norm(p[tet10[:, _TET10_EDGES[:, 0]]] - p[tet10[:, _TET10_EDGES[:, 1]]], axis=2)
    off = np.linalg.norm(p[tet10[:, 4:]] - mids, axis=2)
    if np.any(off > 0.3 * lengths):
        raise MeshError("edge nodes do not match the expected 10-node ordering")

    # Orient every tetrahedron positively (gmsh does, but do not rely on it).
    a, b, c, d = (p[tet10[:, i]] for i in range(4))
    det = np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a)
    if np.any(det == 0.0):
        raise MeshError(f"{int(np.sum(det == 0.0))} degenerate tetrahedra")
    neg = det < 0
    if np.any(neg):
        # swapping corners 1 and 2 swaps edge nodes 01<->02 and 13<->23
        perm = np.array([0, 2, 1, 3, 6, 5, 4, 7, 9, 8])
        tet10[neg] = tet10[neg][:, perm]

    # scikit-fem reorders a 10-row ``t`` into vertex DOFs then edge DOFs.
    used = np.unique(tet10)
    remap = np.full(p.shape[0], -1, dtype=np.int64)
    remap[used] = np.arange(used.size)
    t = remap[tet10].T.astype(np.int64)
    m = skfem.MeshTet2(np.ascontiguousarray(p[used].T), t)
    return TetMesh(mesh=m, nodes=int(used.size), elements=int(t.shape[1]))
