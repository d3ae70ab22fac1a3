"""gmsh geometry and meshing shared by the validation cases.

Each case builds its solid with gmsh's OpenCASCADE kernel in a fresh session
(:func:`fem_reference.reference.meshing.gmsh_session`) and meshes it with quadratic tetrahedra whose
edge nodes lie on the CAD surfaces (:func:`fem_reference.reference.meshing.second_order_mesh`).
"""

from __future__ import annotations

import math

from ..reference.mesh import TetMesh
from ..reference.meshing import gmsh_session, second_order_mesh


def uniform_mesh(gmsh, h: float) -> TetMesh:
    """Mesh the current (synchronised) gmsh model to second order with element sizes between
    ``h / 2`` and ``h`` (m)."""
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    gmsh.option.setNumber("Mesh.MeshSizeMin", 0.5 * h)
    return second_order_mesh(gmsh)


def quarter_ring_mesh(a: float, b: float, height: float, h: float) -> TetMesh:
    """The quarter ring ``a < r < b`` (m), ``x, y >= 0``, ``0 < z < height`` (m), meshed with
    element size ``h`` (m) (:func:`uniform_mesh`)."""
    with gmsh_session() as gmsh:
        occ = gmsh.model.occ
        outer = occ.addCylinder(0, 0, 0, 0, 0, height, b, angle=math.pi / 2)
        inner = occ.addCylinder(0, 0, 0, 0, 0, height, a, angle=math.pi / 2)
        occ.cut([(3, outer)], [(3, inner)])
        occ.synchronize()
        return uniform_mesh(gmsh, h)
