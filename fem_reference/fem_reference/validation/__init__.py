"""Validations of the reference solver against closed-form solutions of linear elasticity.

One module per case; each builds its own gmsh OpenCASCADE geometry, meshes it with quadratic
tetrahedra, solves with :mod:`fem_reference.elasticity` (and :mod:`fem_reference.reference.loads` for the
contact case) and returns a dict with the measured value, the analytic value and the relative
error. ``tests/test_validation.py`` asserts the bound stated in each module's docstring.

========================  ======================================================  =========
module                    quantity                                                bound
========================  ======================================================  =========
``lame``                  radial displacement of a pressurised thick cylinder     0.5 %
``cantilever``            tip deflection of a tip-loaded cantilever (Timoshenko)  1 %
``hertz``                 reaction force of a rigid sphere indenting a block      3 %
``curved_bar``            end deflection of a curved bar (Timoshenko-Goodier)     1 %
========================  ======================================================  =========

The helpers below are shared by the cases: the quarter ring's P2 system, selecting DOFs by
component and position, facets by surface, and the relative error; their gmsh meshing is in
:mod:`.gmsh_util`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import skfem

from ..elasticity import assemble_stiffness, component_dofs, vector_p2_basis
from ..reference.mesh import TetMesh
from ..solver import solve_clamped
from .gmsh_util import quarter_ring_mesh


class QuarterRing(NamedTuple):
    """The quarter ring's P2 system: the element size ``h`` (m), the mesh ``tm``, its vector P2
    basis ``vb``, the stiffness matrix ``K`` and the position tolerance ``tol`` (m) of the
    face selections."""

    h: float
    tm: TetMesh
    vb: skfem.Basis
    K: object
    tol: float


def quarter_ring(a: float, b: float, height: float, h: float | None, young: float,
                 poisson: float) -> QuarterRing:
    """The quarter ring ``a < r < b`` (m), ``0 < z < height`` (m)
    (:func:`.gmsh_util.quarter_ring_mesh`) meshed with element size ``h`` (m; by default
    ``(b - a) / 8``), its P2 basis and its stiffness for Young's modulus ``young`` (Pa) and
    Poisson's ratio ``poisson``; the tolerance is ``1e-7 * b``."""
    h = (b - a) / 8.0 if h is None else h
    tm = quarter_ring_mesh(a, b, height, h)
    vb = vector_p2_basis(tm.mesh)
    return QuarterRing(h, tm, vb, assemble_stiffness(tm.mesh, young, poisson), 1e-7 * b)


def dofs_where(vbasis: skfem.Basis, c: int, mask) -> np.ndarray:
    """DOFs of component ``c`` whose location ``x`` (3, n) satisfies ``mask(x)``."""
    d = component_dofs(vbasis, c)
    return d[mask(vbasis.doflocs[:, d])]


def boundary_facets_on(mesh: skfem.MeshTet2, on_surface) -> np.ndarray:
    """Boundary facets whose three corner vertices all satisfy ``on_surface(x)`` (x of shape
    (3, n)).

    Corner vertices lie exactly on the CAD surface, so this selects the facets of a curved face
    without the bias of a straight-facet midpoint test.
    """
    bf = mesh.boundary_facets()
    corners = mesh.facets[:, bf]  # (3, nbf)
    ok = np.ones(bf.size, dtype=bool)
    for k in range(3):
        ok &= on_surface(mesh.p[:, corners[k]])
    return bf[ok]


def relative_error(measured: float, exact: float) -> float:
    """``|measured - exact| / |exact|``."""
    return abs(measured - exact) / abs(exact)


def direct_solve(K, fixed: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Solve ``K u = f`` with ``u = 0`` on ``fixed`` by sparse LU (SuperLU,
    :func:`fem_reference.solver.solve_clamped`), for small systems.

    Used where :class:`fem_reference.solver.DirichletSolver`'s AMG-CG does not converge: on
    the slender cantilever (L/h = 10, 20k DOFs) at nu = 0.47 it stagnates near 1e-6 relative
    residual and ends at 2e16 after its 2000 iterations (two-level hierarchy, 660 coarse
    unknowns), while LU of a system that size is cheap.
    """
    return solve_clamped(K, fixed, f, lu=True)
