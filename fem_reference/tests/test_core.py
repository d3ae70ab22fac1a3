"""Unit tests of the reference solver's parts: mesh reading, assembly, solver, probing, contact,
the error estimator and atomic writes. Each states its bound; tolerances scale with the size of
the quantity they bound."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
import skfem

from fem_reference import atomic
from fem_reference.elasticity import (assemble_stiffness, assemble_stiffness_skfem, clamped_dofs,
                                      component_dofs, dof_components, rigid_body_modes,
                                      vector_p2_basis)
from fem_reference.reference.geometry import SolidGeometry, build_solid
from fem_reference.reference.loads import ContactSurface, contact_surface, indent, traction_load
from fem_reference.reference.meshing import MeshSizes, gmsh_session, render_mesh, volume_mesh
from fem_reference.reference.mesh import mesh_from_gmsh
from fem_reference.reference.pipeline import grid_convergence_index, observed_order, solid_of
from fem_reference.scene import load_scene
from fem_reference.solver import (RTOL, CholeskySolver, CondensedCholesky, DirichletSolver,
                                  direct_solver_available, make_contact_solver, make_solver)
from fem_reference.reference.probe import PointLocator

E, NU = 3.0e6, 0.47
SCENE = load_scene(Path(__file__).resolve().parents[2] / "tests" / "fixtures" / "good_scenes" / "tiny.toml")
SOLID = solid_of(SCENE)
BOX = SolidGeometry((0.02, 0.02, 0.02), ())


@pytest.fixture(scope="module")
def holed_mesh():
    sizes = MeshSizes(h_probe=0.002, h_wall=0.002, h_max=0.004, grading=0.5)
    return volume_mesh(SOLID, (0.02, 0.01), 0.004, sizes, min_wall=0.005)


def test_curved_mesh_volume_matches_the_cad(holed_mesh):
    """Isoparametric P2 geometry: the meshed volume equals box minus cylinder to 1e-5."""
    Lx, Ly, Lz = SOLID.size
    exact = Lx * Ly * Lz - math.pi * 0.006 ** 2 * Ly
    err = abs(holed_mesh.volume() / exact - 1.0)
    print(f"volume relative error {err:.2e} (bound 1e-5)")
    assert err < 1e-5


def test_fast_assembly_equals_scikit_fem(holed_mesh):
    """The batched element products equal skfem.asm of the weak form to 1e-12 relative."""
    A = assemble_stiffness(holed_mesh.mesh, E, NU, chunk=700)
    B = assemble_stiffness_skfem(holed_mesh.mesh, E, NU)
    err = abs(A - B).max() / abs(B).max()
    print(f"assembly difference {err:.2e} (bound 1e-12)")
    assert err < 1e-12


def test_rigid_body_modes_are_the_kernel(holed_mesh):
    """K B = 0 for the six rigid-body modes, relative to ||K|| ||B||, to 1e-12."""
    K = assemble_stiffness(holed_mesh.mesh, E, NU)
    B = rigid_body_modes(vector_p2_basis(holed_mesh.mesh))
    rel = np.abs(K @ B).max() / (abs(K).max() * np.abs(B).max())
    assert rel < 1e-12, rel


def test_uniaxial_patch_is_exact():
    """Uniform tension on a box with rollers: P2 holds the linear exact field; the error is that
    of the CG stop, bounded by 1e3 * RTOL relative."""
    sigma = 1.0e4
    Lx, Ly, Lz = BOX.size
    with gmsh_session() as gmsh:
        build_solid(gmsh, BOX)
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.006)
        gmsh.model.mesh.generate(3)
        gmsh.model.mesh.setOrder(2)
        tm = mesh_from_gmsh(gmsh)
    m = tm.mesh
    vb = vector_p2_basis(m)
    K = assemble_stiffness(m, E, NU)
    x = vb.doflocs
    comp = dof_components(vb)
    tol = 1e-9
    fixed = np.flatnonzero(((comp == 0) & (np.abs(x[0]) < tol)) | ((comp == 1) & (np.abs(x[1]) < tol))
                           | ((comp == 2) & (np.abs(x[2]) < tol)))
    top = m.facets_satisfying(lambda p: np.abs(p[2] - Lz) < tol, boundaries_only=True)
    f, area = traction_load(vb, top, [0.0, 0.0, sigma * Lx * Ly])
    assert area == pytest.approx(Lx * Ly, rel=1e-12)
    u, info = DirichletSolver(K, rigid_body_modes(vb), fixed).solve(f)
    own = x[comp, np.arange(vb.N)]  # the coordinate along each DOF's own direction
    exact = np.where(comp == 2, sigma * own / E, -NU * sigma * own / E)
    err = np.abs(u - exact).max() / (sigma * Lz / E)
    print(f"patch test error {err:.2e} after {info.iterations} CG iterations (bound {1e3 * RTOL:.0e})")
    assert err < 1e3 * RTOL


def test_locator_reproduces_linear_fields_on_curved_boundaries(holed_mesh):
    """Isoparametric P2 reproduces linear fields exactly; render vertices on the curved hole
    wall are found inside their cells and the field is recovered to 1e-12 relative."""
    rm = render_mesh(SOLID, 400, SCENE.feature_points())
    m = holed_mesh.mesh
    vb = vector_p2_basis(m)
    x = vb.doflocs
    comp = dof_components(vb)
    G = np.array([[1.0, 2.0, -1.0], [0.5, -3.0, 2.0], [4.0, 1.0, 0.25]])
    u = np.einsum("ij,jn->in", G, x)[comp, np.arange(vb.N)] + 0.1 * comp
    loc = PointLocator(m, rm.vertices.T)
    assert loc.outside.max() < 1e-9
    assert loc.residual.max() < 1e-12 * SOLID.scale
    got = loc.evaluate(vb, u)
    want = rm.vertices @ G.T + 0.1 * np.arange(3)
    err = np.abs(got - want).max() / np.abs(want).max()
    print(f"locator error {err:.2e} over {len(rm.vertices)} render vertices (bound 1e-12)")
    assert err < 1e-12


def test_locator_retries_points_missed_by_their_nearest_cells(holed_mesh):
    """A point whose cell is not among its nearest few centroids (thin curved walls of the
    coarser levels) is found on the retry among more cells: with one candidate and no retry
    some render vertices are reported outside; with the retry every one is inside, and the
    field there is exact (linear field, bound 1e-12)."""
    m = holed_mesh.mesh
    rm = render_mesh(SOLID, 900, SCENE.feature_points())
    vb = vector_p2_basis(m)
    x = vb.doflocs
    comp = dof_components(vb)
    G = np.array([[1.0, 2.0, -1.0], [0.5, -3.0, 2.0], [4.0, 1.0, 0.25]])
    u = np.einsum("ij,jn->in", G, x)[comp, np.arange(vb.N)]
    alone = PointLocator(m, rm.vertices.T, candidates=1, retry=1)
    missed = int((alone.outside > 1e-9).sum())
    loc = PointLocator(m, rm.vertices.T, candidates=1, retry=48)
    print(f"one candidate: {missed} of {len(rm.vertices)} vertices outside; with the retry: "
          f"{int((loc.outside > 1e-9).sum())} (bound 0)")
    assert missed > 0, "the single nearest centroid misses some vertices"
    assert loc.outside.max() < 1e-9
    err = np.abs(loc.evaluate(vb, u) - rm.vertices @ G.T).max() / np.abs(rm.vertices @ G.T).max()
    assert err < 1e-12


def test_render_mesh_hits_the_vertex_count_and_features():
    """Vertex count within 3% of the target, every feature a vertex, outward orientation,
    closed 2-manifold (every edge shared by exactly two triangles)."""
    rm = render_mesh(SOLID, 900, SCENE.feature_points())
    assert abs(len(rm.vertices) - 900) / 900 < 0.03
    assert len(rm.features) == 8 + 8
    for f in rm.features:
        assert np.allclose(rm.vertices[f["vertex"]], f["position"], atol=1e-12)
    t = rm.triangles
    edges = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)
    a, b, c = (rm.vertices[t[:, i]] for i in range(3))
    # divergence theorem: the outward-oriented surface encloses the solid's volume
    vol = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    Lx, Ly, Lz = SOLID.size
    exact = Lx * Ly * Lz - math.pi * 0.006 ** 2 * Ly
    assert vol == pytest.approx(exact, rel=0.01)  # faceted circle: chord error ~ (h/r)^2


needs_mkl = pytest.mark.skipif(not direct_solver_available(),
                               reason="MKL PARDISO is not installed (non-x86-64 machine)")


@needs_mkl
def test_traction_load_splits_a_chunk_whose_inverse_map_fails(holed_mesh, monkeypatch):
    """Where scikit-fem's inverse isoparametric map gives up on a chunk of facets (its Newton
    stop is summed over the chunk), the chunk is split and the load is unchanged: the same
    vector and area as without a failure, to 1e-11 relative (the inverse map's points are
    converged to 1e-12 in reference coordinates, differently in differently grouped chunks)."""
    from fem_reference.reference import loads

    m = holed_mesh.mesh
    vb = vector_p2_basis(m)
    top = m.facets_satisfying(lambda p: np.abs(p[2] - SOLID.size[2]) < 1e-9, boundaries_only=True)
    f0, a0 = traction_load(vb, top, [0.3, -0.2, -1.0])
    real, calls = skfem.FacetBasis, []

    def flaky(mesh, elem, facets, intorder):
        calls.append(facets.size)
        if facets.size > 16:
            raise Exception("Newton iteration didn't converge up to TOL=1e-12")
        return real(mesh, elem, facets=facets, intorder=intorder)

    monkeypatch.setattr(loads.skfem, "FacetBasis", flaky)
    f1, a1 = traction_load(vb, top, [0.3, -0.2, -1.0])
    err = np.abs(f1 - f0).max() / np.abs(f0).max()
    print(f"{top.size} facets, {len(calls)} basis attempts: load vector difference {err:.1e} "
          f"(bound 1e-11), area {abs(a1 - a0) / a0:.1e}")
    assert top.size > 16 and len(calls) > 2
    assert err < 1e-11 and abs(a1 - a0) <= 1e-11 * a0


def test_cholesky_and_amg_solvers_agree(holed_mesh):
    """The sparse Cholesky and the AMG-CG solver give the same displacement, with and without
    extra prescribed DOFs (the contact path), to 1e3 * RTOL relative (the CG stop); the Cholesky
    residual is below 1e-10 (a backward-stable factorisation: about the condition number times
    the rounding unit; the solver itself refuses above 1e-8)."""
    m = holed_mesh.mesh
    vb = vector_p2_basis(m)
    K = assemble_stiffness(m, E, NU)
    B = rigid_body_modes(vb)
    fixed = clamped_dofs(vb, ["bottom"], SOLID.size, 1e-9)
    top = m.facets_satisfying(lambda p: np.abs(p[2] - SOLID.size[2]) < 1e-9, boundaries_only=True)
    f, _ = traction_load(vb, top, [0.3, -0.2, -1.0])
    chol, amg = CholeskySolver(K, B, fixed), DirichletSolver(K, B, fixed)
    zd = component_dofs(vb, 2)
    x = vb.doflocs[:, zd]
    on_top = zd[np.abs(x[2] - SOLID.size[2]) < 1e-9][:25]
    vals = -1e-5 * np.linspace(0.5, 1.0, on_top.size)
    for name, (uc, ic), (ua, _) in [("plain", chol.solve(f), amg.solve(f)),
                                    ("prescribed", chol.solve_with(f, on_top, vals),
                                     amg.solve_with(f, on_top, vals))]:
        err = np.abs(uc - ua).max() / np.abs(ua).max()
        print(f"{name}: Cholesky vs AMG {err:.2e} (bound {1e3 * RTOL:.0e}), "
              f"Cholesky residual {ic.residual:.1e} (bound 1e-10)")
        assert err < 1e3 * RTOL and ic.residual < 1e-10
    uc, _ = chol.solve_with(f, on_top, vals)
    assert np.allclose(uc[on_top], vals, rtol=0, atol=1e-18)
    assert chol.factorisations == 2  # the plain factor and one refactorisation


def test_make_solver_honours_the_choice(holed_mesh, monkeypatch):
    """``make_solver`` builds the requested kind and refuses an unknown one."""
    m = holed_mesh.mesh
    vb = vector_p2_basis(m)
    K = assemble_stiffness(m, E, NU)
    B = rigid_body_modes(vb)
    fixed = clamped_dofs(vb, ["bottom"], SOLID.size, 1e-9)
    assert isinstance(make_solver(K, B, fixed, "amg"), DirichletSolver)
    monkeypatch.setenv("SKELBENCH_SOLVER", "amg")
    assert isinstance(make_solver(K, B, fixed), DirichletSolver)
    with pytest.raises(ValueError, match="unknown solver"):
        make_solver(K, B, fixed, "lu")


@pytest.mark.parametrize("kind", ["amg", pytest.param("cholesky", marks=needs_mkl),
                                  pytest.param("condensed", marks=needs_mkl)])
@pytest.mark.parametrize("rule", ["p1", "nodal"])
def test_contact_solution_is_complementary(holed_mesh, kind, rule):
    """At the returned active set no active corner pulls (lumped reaction, P1 rule; node-wise,
    nodal rule), no free corner penetrates, the prescribed nodes sit on the sphere, and the force
    is the sum of the reactions; the AMG solver gives the Cholesky solver's force to 1e-6, the
    condensed (Schur complement) solver its displacement field to 1e-9."""
    m = holed_mesh.mesh
    vb = vector_p2_basis(m)
    K = assemble_stiffness(m, E, NU)
    B = rigid_body_modes(vb)
    fixed = clamped_dofs(vb, ["bottom"], SOLID.size, 1e-9)
    R, d = 0.004, 0.0003
    surface = contact_surface(vb, (0.02, 0.01), 0.98 * R, SOLID.size[2], 1e-9)
    assert surface.n_corners > 10 and len(surface.ends) > 10
    if kind == "condensed":
        solver = make_contact_solver(K, B, fixed, surface.zdofs, "cholesky")
        assert isinstance(solver, CondensedCholesky)
    else:
        solver = make_solver(K, B, fixed, kind)
    res = indent(solver, surface, R, d, rule=rule)
    print(f"{kind}/{rule}: force {res.force_z:.6g} N, {res.active.size} active corners, "
          f"{res.iterations} iterations, free edge nodes penetrate by {res.edge_penetration:.2e} m")
    s = surface if rule == "p1" else ContactSurface.nodal(surface.zdofs, surface.rho)
    nc = s.n_corners
    r = K @ res.u
    active = np.zeros(nc, dtype=bool)
    active[res.active] = True
    on_edge = active[s.ends[:, 0]] & active[s.ends[:, 1]]
    lumped = np.where(active, r[s.zdofs[:nc]], 0.0)
    re = np.where(on_edge, r[s.zdofs[nc:]], 0.0)
    np.add.at(lumped, s.ends[:, 0], 0.5 * re)
    np.add.at(lumped, s.ends[:, 1], 0.5 * re)
    g = R - np.sqrt(R ** 2 - s.rho ** 2)
    uz = res.u[s.zdofs]
    assert res.force_z > 0
    assert res.force_z == pytest.approx(-lumped[active].sum(), rel=1e-12)
    assert np.all(lumped[active] <= 1e-6 * np.abs(lumped[active]).max())
    free = np.concatenate([~active, np.zeros(len(s.ends), dtype=bool)])
    assert np.all(uz[free] <= g[free] - d + 1e-6 * d)
    held = np.concatenate([active, on_edge])
    assert np.allclose(uz[held], g[held] - d, rtol=0, atol=1e-12)
    CONTACT_FORCES.setdefault(rule, {})[kind] = (res.force_z, res.u)
    f = CONTACT_FORCES[rule]
    if "cholesky" in f and "amg" in f:
        assert f["amg"][0] == pytest.approx(f["cholesky"][0], rel=1e-6)
    if "cholesky" in f and "condensed" in f:
        uc, ud = f["cholesky"][1], f["condensed"][1]
        err = np.abs(ud - uc).max() / np.abs(uc).max()
        print(f"condensed against refactored Cholesky: displacement {err:.1e}, force "
              f"{abs(f['condensed'][0] / f['cholesky'][0] - 1):.1e} (bounds 1e-9, 1e-9)")
        assert err <= 1e-9
        assert f["condensed"][0] == pytest.approx(f["cholesky"][0], rel=1e-9)


CONTACT_FORCES: dict = {}


@needs_mkl
def test_condensed_solver_is_the_schur_complement(holed_mesh):
    """``CondensedCholesky.S`` is the stiffness condensed onto its DOFs (``S u_c`` is the
    reaction ``(K u)_c`` of the expanded field) and ``expand`` with a load solves the same
    system as prescribing ``u_c`` with the refactoring Cholesky solver."""
    m = holed_mesh.mesh
    vb = vector_p2_basis(m)
    K = assemble_stiffness(m, E, NU)
    B = rigid_body_modes(vb)
    fixed = clamped_dofs(vb, ["bottom"], SOLID.size, 1e-9)
    surface = contact_surface(vb, (0.02, 0.01), 0.004, SOLID.size[2], 1e-9)
    cond = CondensedCholesky(K, fixed, surface.zdofs[::-1])  # any order in, sorted inside
    assert np.all(np.diff(cond.dofs) > 0) and cond.S.shape == (surface.zdofs.size,) * 2
    rng = np.random.default_rng(3)
    uc = -1e-4 * rng.random(cond.dofs.size)
    f = np.zeros(K.shape[0])
    f[component_dofs(vb, 0)[:50]] = 0.1  # some load away from the condensed DOFs
    f[cond.dofs] = 0.0
    u, info = cond.expand(uc, f)
    ref, _ = make_solver(K, B, fixed, "cholesky").solve_with(f, cond.dofs, uc)
    err = np.abs(u - ref).max() / np.abs(ref).max()
    u0, _ = cond.expand(uc)
    reac = (K @ u0)[cond.dofs]
    rerr = np.abs(cond.S @ uc - reac).max() / np.abs(reac).max()
    print(f"expand against solve_with {err:.1e}, S u_c against (K u)_c {rerr:.1e} "
          f"(bounds 1e-9); expansion residual {info.residual:.1e}")
    assert np.allclose(u[cond.dofs], uc, rtol=0, atol=0)
    assert err <= 1e-9 and rerr <= 1e-9
    np.testing.assert_allclose(cond.S, cond.S.T, rtol=0, atol=1e-12 * np.abs(cond.S).max())
    cond.release()


def test_grid_convergence_index_bounds_a_known_error():
    """On f(h) = f0 + C h^p the observed order is p and the GCI bounds the true error."""
    f0, C, p = 1.0, 0.3, 1.5
    r = math.sqrt(2.0)
    hs = [2.0, r, 1.0]
    vals = [np.array([[f0 + C * h ** p, 0.0, 0.0]]) for h in hs]
    q = observed_order(*vals, r, norm="rms")
    assert q == pytest.approx(p, rel=1e-12)
    est = grid_convergence_index(vals[1], vals[2], r, q, "max")
    true = C * 1.0 ** p
    assert true <= est <= 1.25 * true * (1 + 1e-12)


def test_atomic_write_leaves_the_old_file_on_failure(tmp_path, monkeypatch):
    path = tmp_path / "result.json"
    atomic.atomic_write_json(path, {"a": 1})

    def boom(*args):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        atomic.atomic_write_json(path, {"a": 2})
    assert path.read_text().strip() == '{"a":1}'
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]
