"""Load-independent linear tetrahedral meshes of a scene's solid, for the Rust baselines.

The baselines (precomputed Green's functions, mass-spring) must handle a probe anywhere on the
top face, so their meshes carry no contact refinement: a quasi-uniform element size ``h`` (m)
everywhere, on the same OpenCASCADE solid as the reference (``geometry.build_solid``). Each mesh
is written as ``meshes/NAME/volume/h{mm}mm.json`` (format ``skelbench-volume-mesh``, version 2):

``nodes``
    ``[[x, y, z], ...]`` (m).
``tetrahedra``
    ``[[a, b, c, d], ...]``, 0-based node indices, positively oriented
    (``(b - a) x (c - a) . (d - a) > 0``).
``surfaces``
    ``{name: [[a, b, c], ...]}``: the boundary triangles of each named CAD surface group
    (``box.bottom``, ``box.top``, ``box.x0``, ``box.x1``, ``box.y0``, ``box.y1``, ``hole0.wall``,
    ...; see ``SolidGeometry.surface_names``), oriented with the outward normal.
``scene``, ``size``, ``gmsh``
    The scene's name and its ``geometry`` input (``scene.inputs.geometry``: digest and value, see
    ``inputs``; a mesh whose digest differs is stale), ``h`` (m) and the gmsh version.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import inputs
from ..atomic import atomic_write_json

FORMAT = "skelbench-volume-mesh"
VERSION = 2

#: Element sizes (m) written for every scene by ``python -m fem_reference volume``.
DEFAULT_SIZES = (0.010, 0.007, 0.005, 0.0035)


def linear_volume_mesh(solid, h: float) -> dict:
    """Mesh ``solid`` with linear tetrahedra of size ``h`` (m); return nodes, tets, surfaces."""
    from .geometry import build_solid, surface_groups
    from .mesh import gmsh_nodes
    from .meshing import gmsh_session, linear_tetrahedra

    with gmsh_session() as gmsh:
        build_solid(gmsh, solid)
        groups = surface_groups(gmsh, solid)
        gmsh.option.setNumber("Mesh.MeshSizeMin", h)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        linear_tetrahedra(gmsh)
        version = gmsh.__version__
        coords, index = gmsh_nodes(gmsh)
        types, _, ntags = gmsh.model.mesh.getElements(dim=3)
        tets = [index[n.astype(np.int64)].reshape(-1, 4) for t, n in zip(types, ntags) if t == 4]
        if not tets or any(t != 4 for t in types):
            raise RuntimeError(f"gmsh produced 3D element types {list(types)}, want only 4-node tetrahedra")
        tet = np.concatenate(tets)
        surf = {}
        for s, name in groups.items():
            st, _, sn = gmsh.model.mesh.getElements(dim=2, tag=s)
            tri = [index[n.astype(np.int64)].reshape(-1, 3) for t, n in zip(st, sn) if t == 2]
            if tri:
                surf.setdefault(name, []).append(np.concatenate(tri))
    surf = {k: np.concatenate(v) for k, v in surf.items()}

    used = np.unique(tet)
    remap = np.full(coords.shape[0], -1, dtype=np.int64)
    remap[used] = np.arange(used.size)
    p = coords[used]
    tet = remap[tet]
    a, b, c, d = (p[tet[:, i]] for i in range(4))
    det = np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a)
    if np.any(det == 0.0):
        raise RuntimeError(f"{int(np.sum(det == 0.0))} degenerate tetrahedra")
    neg = det < 0
    tet[neg] = tet[neg][:, [0, 2, 1, 3]]

    out = {}
    for name, tri in surf.items():
        tri = remap[tri]
        if np.any(tri < 0):
            raise RuntimeError(f"surface {name} has nodes outside the volume mesh")
        out[name] = tri
    out = _orient_outward(p, tet, out)
    return {"nodes": p, "tetrahedra": tet, "surfaces": out, "gmsh": version}


def _orient_outward(p, tet, surfaces):
    """Flip boundary triangles whose normal points into the tetrahedron they bound."""
    faces = {}
    for k, t in enumerate(tet):
        for f in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)):
            key = tuple(sorted(t[list(f)]))
            opposite = t[[i for i in range(4) if i not in f][0]]
            faces[key] = opposite
    fixed = {}
    for name, tri in surfaces.items():
        tri = tri.copy()
        for i, t in enumerate(tri):
            opp = faces.get(tuple(sorted(t)))
            if opp is None:
                raise RuntimeError(f"surface {name} triangle {i} bounds no tetrahedron")
            n = np.cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]])
            if np.dot(n, p[opp] - p[t[0]]) > 0:
                tri[i] = t[[0, 2, 1]]
        fixed[name] = tri
    return fixed


def write_volume_meshes(scene, root: Path, sizes=DEFAULT_SIZES) -> list[Path]:
    """Write one mesh per size under ``meshes/NAME/volume/``; return the paths."""
    from .pipeline import paths_of, solid_of

    solid = solid_of(scene)
    folder = paths_of(scene, root)["render"].parent / "volume"
    paths = []
    for h in sizes:
        m = linear_volume_mesh(solid, h)
        doc = {
            "format": FORMAT,
            "version": VERSION,
            "scene": {"name": scene.name, "inputs": inputs.record(scene, inputs.VOLUME_MESH_INPUTS)},
            "element": "tet4",
            "size": h,
            "gmsh": m["gmsh"],
            "nodes": np.round(m["nodes"], 12).tolist(),
            "tetrahedra": m["tetrahedra"].tolist(),
            "surfaces": {k: v.tolist() for k, v in sorted(m["surfaces"].items())},
        }
        path = folder / f"h{h * 1e3:g}mm.json"
        atomic_write_json(path, doc, max_bytes=scene.limits.volume_mesh_bytes, what="volume mesh")
        paths.append(path)
    return paths
