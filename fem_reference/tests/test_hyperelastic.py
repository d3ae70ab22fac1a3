"""Validation of the neo-Hookean solver (``fem_reference/large_deformation/hyperelastic.py`` with
``neo_hookean.py``, ``sphere_contact.py``, ``newton.py``, and ``fem_reference/solver.py``).

Each test prints what it measured and asserts a stated bound. Run from the repository root:
``PYTHONPATH=fem_reference python -m pytest fem_reference/tests/test_hyperelastic.py -s``.
Coarse meshes (element sizes 3x the finest reference level) keep the solves small.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.optimize
import skfem

from fem_reference.elasticity import component_dofs
from fem_reference.large_deformation.hyperelastic import Hyperelastic
from fem_reference.large_deformation.neo_hookean import NeoHookean
from fem_reference.large_deformation.newton import NewtonError, newton_step, solve_path
from fem_reference.large_deformation.small_strain import SmallStrain
from fem_reference.elasticity import assemble_stiffness
from fem_reference.large_deformation import study as ld
from fem_reference.scene import load_scene

ROOT = Path(__file__).resolve().parents[2]
BOX = ROOT / "meshes" / "scenes" / "box.toml"
#: Element sizes of the scene tests relative to the finest reference level.
H_SCALE = 3.0
RUBBER = NeoHookean(3.0e6, 0.47)

#: Homogeneous stretch: the exact solution lies in the P2 space; force and lateral stretch to
#: this relative tolerance (a few hundred round-offs of the assembled sums).
EXACT_TOL = 1e-9
#: Small load: the neo-Hookean displacement differs from the linear one by O(load); at 1 % of
#: the scene's force the relative difference must be below this.
SMALL_LOAD_BOUND = 2e-4
#: Small indentation (d = R/100): force difference to the linear reference's active set. The
#: linear reference linearises the gap (vertical approach, small slope) and ignores the sliding
#: of the surface along the sphere; these effects are O(sqrt(d/R)) times (1 - 2 nu)-small terms.
SMALL_DEPTH_BOUND = 1.5e-2
#: Penalty penetration relative to the depth.
PENETRATION_BOUND = 1e-3
#: The small-strain material through the large-deformation assembly against the linear
#: reference's stiffness: equal to round-off (entries relative to the largest).
ROUND_OFF = 1e-13
#: Contact formulations in the limit d -> 0 (one node in contact, on the axis): the linear
#: material's force with the gap in the deformed shape (penalty) against the linearised gap
#: (active set), corrected for the penalty's penetration (F_pen = F(d - p)), agree to this
#: relative bound at d = R / 400, and the remaining difference is first order in d.
FORMULATION_LIMIT_BOUND = 1e-5


def _history(h) -> str:
    return ", ".join(f"{r:.2e}" for r in h)


def _quadratic(h, floor: float = 1e-12) -> list[float]:
    """Observed orders log r_{k+1} / log r_k over the pairs in the asymptotic range
    (r_k <= 1e-2, r_{k+1} above the round-off floor)."""
    return [math.log(b) / math.log(a) for a, b in zip(h, h[1:]) if a <= 1e-2 and b > floor]


def test_material_derivatives():
    """P = dpsi/dF and A = dP/dF by central differences at random deformations."""
    rng = np.random.default_rng(0)
    F = np.eye(3)[:, :, None] + 0.3 * rng.standard_normal((3, 3, 20))
    F = F[:, :, np.linalg.det(np.moveaxis(F, 2, 0)) > 0.2]
    H = F - np.eye(3)[:, :, None]  # the material functions take H = F - I
    P, A, _ = RUBBER.tangent(H)
    eps = 1e-6
    errP = errA = 0.0
    for k in range(3):
        for L in range(3):
            dF = np.zeros_like(F)
            dF[k, L] = eps
            dpsi = (RUBBER.energy(H + dF) - RUBBER.energy(H - dF)) / (2 * eps)
            errP = max(errP, float(np.abs(dpsi - P[k, L]).max() / np.abs(P).max()))
            dP = (RUBBER.stress(H + dF)[0] - RUBBER.stress(H - dF)[0]) / (2 * eps)
            errA = max(errA, float(np.abs(dP - A[:, :, k, L]).max() / np.abs(A).max()))
    print(f"\nmaterial: |dpsi/dF - P| / |P| = {errP:.1e}, |dP/dF - A| / |A| = {errA:.1e}")
    assert errP < 1e-7 and errA < 1e-7
    # small-strain limit: A(I) is Hooke's tensor
    lam, mu = RUBBER.lame
    _, A0, _ = RUBBER.tangent(np.zeros((3, 3, 1)))
    d = np.eye(3)
    hooke = (lam * np.einsum("ij,kl->ijkl", d, d) + mu * (np.einsum("ik,jl->ijkl", d, d)
                                                          + np.einsum("il,jk->ijkl", d, d)))
    assert np.abs(A0[..., 0] - hooke).max() < 1e-9 * lam
    # at small strain the stress is Hooke's to O(|H|^2) with no round-off floor
    for size in (1e-4, 1e-7, 1e-10):
        Hs = size * rng.standard_normal((3, 3, 4))
        eps_s = 0.5 * (Hs + np.swapaxes(Hs, 0, 1))
        tr = np.trace(eps_s)
        lin = lam * tr * np.eye(3)[:, :, None] + 2 * mu * eps_s
        rel = float(np.abs(RUBBER.stress(Hs)[0] - lin).max() / np.abs(lin).max())
        print(f"  |H| ~ {size:g}: |P - sigma_lin| / |sigma_lin| = {rel:.1e}")
        assert rel < 100 * size + 1e-12


def _cube(n: int = 3):
    x = np.linspace(0.0, 0.01, n + 1)
    return skfem.MeshTet2.from_mesh(skfem.MeshTet.init_tensor(x, x, x))


def test_tangent_is_the_derivative_of_the_residual():
    m = _cube()
    vb = skfem.Basis(m, skfem.ElementVector(skfem.ElementTetP2()), intorder=2)
    fixed = np.flatnonzero(vb.doflocs[2] < 1e-12)
    prob = Hyperelastic(m, RUBBER, fixed)
    rng = np.random.default_rng(1)
    u = 5e-5 * rng.standard_normal(prob.N)
    u[fixed] = 0.0
    K = prob.residual(u, 0.0).K
    du = 1e-9 * rng.standard_normal(prob.N)
    fd = (prob.residual(u + du, 0.0, tangent=False).R - prob.residual(u - du, 0.0, tangent=False).R) / 2
    err = float(np.abs(fd - K @ du).max() / np.abs(K @ du).max())
    print(f"\ntangent against central differences of the residual: {err:.1e}")
    assert err < 1e-6


def _lateral_stretch(l1: float, mat: NeoHookean) -> float:
    """lambda_2 with P_22 = 0 under the axial stretch l1 (the homogeneous uniaxial state)."""
    lam, mu = mat.lame
    return scipy.optimize.brentq(lambda l2: mu * (l2 - 1 / l2) + lam * math.log(l1 * l2 * l2) / l2,
                                 0.2, 5.0, xtol=1e-15)


@pytest.mark.parametrize("stretch", [1.3, 0.75])
def test_uniaxial_stretch_is_exact(stretch):
    r"""A cube [0, L]^3 with roller supports on x=0, y=0, z=0 and u_x = (lambda_1 - 1) L on
    x = L: the exact state is F = diag(l1, l2, l2) with P_22 = 0, in the P2 space. Checks the
    axial force P_11 L^2 (N) and the lateral stretch, and Newton's quadratic convergence."""
    L = 0.01
    m = _cube()
    vb = skfem.Basis(m, skfem.ElementVector(skfem.ElementTetP2()), intorder=2)
    x = vb.doflocs
    tol = 1e-9
    dx, dy, dz = (component_dofs(vb, c) for c in range(3))
    fixed = np.concatenate([dx[np.abs(x[0, dx]) < tol], dy[np.abs(x[1, dy]) < tol],
                            dz[np.abs(x[2, dz]) < tol], dx[np.abs(x[0, dx] - L) < tol]])
    pull = dx[np.abs(x[0, dx] - L) < tol]
    values = np.zeros(fixed.size)
    values[-pull.size:] = (stretch - 1.0) * L
    prob = Hyperelastic(m, RUBBER, fixed, fixed_values=values)
    steps = solve_path(prob, [(a, None) for a in (1 / 3, 2 / 3, 1.0)])
    u = steps[-1].u
    f_int = prob.residual(u, 1.0).R  # no external load: R = f_int
    force = float(f_int[pull].sum())
    lam, mu = RUBBER.lame
    l2 = _lateral_stretch(stretch, RUBBER)
    J = stretch * l2 * l2
    exact = (mu * (stretch - 1 / stretch) + lam * math.log(J) / stretch) * L * L
    far = (np.abs(x[0, dy] - L) < tol) & (np.abs(x[1, dy] - L) < tol) & (np.abs(x[2, dy] - L) < tol)
    l2_fe = 1.0 + float(u[dy[far]][0]) / L  # the y displacement of the far corner
    err_f = abs(force - exact) / abs(exact)
    err_l = abs(l2_fe - l2) / l2
    print(f"\nuniaxial stretch {stretch}: force {force:.10g} N (exact {exact:.10g}, error {err_f:.1e}), "
          f"lateral stretch {l2_fe:.10f} (exact {l2:.10f}, error {err_l:.1e}), J = {J:.4f}")
    for k, s in enumerate(steps):
        print(f"  step {k + 1}: Newton residuals {_history(s.residuals[0])}")
    assert err_f < EXACT_TOL and err_l < EXACT_TOL
    orders = [o for s in steps for h in s.residuals for o in _quadratic(h)]
    print(f"  observed orders {', '.join(f'{o:.2f}' for o in orders)}")
    assert orders and min(orders) > 1.7


@pytest.fixture(scope="module")
def box_force():
    scene = load_scene(BOX)
    return ld.setup(scene, scene.load("force_center"), H_SCALE)


@pytest.fixture(scope="module")
def box_indent():
    scene = load_scene(BOX)
    return ld.setup(scene, scene.load("indent_center"), H_SCALE)


def test_small_load_matches_linear_and_newton_is_quadratic(box_force):
    """Dead traction disc on the box: at 1 % and 10 % of the scene's 2 N, the neo-Hookean
    displacement field against the linear P2 reference on the same mesh; the difference must
    be below SMALL_LOAD_BOUND at 1 % and grow linearly with the load (ratio 10 +- 30 %)."""
    s = box_force
    _, u_lin = ld.linear_force(s, [1.0])
    prob = Hyperelastic(s.mesh, RUBBER, s.fixed, f_ext=ld.force_vector(s))
    diffs = {}
    for a in (0.01, 0.1, 1.0):
        st = solve_path(prob, [(a, None)])[0]
        ref = a * u_lin
        diffs[a] = float(np.abs(st.u - ref).max() / np.abs(ref).max())
        print(f"\nforce x {a:g} ({2 * a:g} N): max|u_nh - u_lin| / max|u_lin| = {diffs[a]:.2e}, "
              f"peak |u_lin| = {np.abs(ref).max():.3e} m; Newton residuals {_history(st.residuals[0])}")
        orders = _quadratic(st.residuals[0])
        print(f"  observed orders {', '.join(f'{o:.2f}' for o in orders)}")
        assert len(st.residuals) == 1, "a step cut at a small load"
        assert orders and min(orders) > 1.7, "Newton is not quadratic"
    print(f"  ratio of the differences at 10 % and 1 %: {diffs[0.1] / diffs[0.01]:.2f}")
    assert diffs[0.01] < SMALL_LOAD_BOUND
    assert 7.0 < diffs[0.1] / diffs[0.01] < 13.0


def test_small_indentation_matches_linear(box_indent):
    """Rigid sphere at d = R / 100 on the box: neo-Hookean (penalty, exact gap) against the
    linear reference's active set on the same mesh."""
    s = box_indent
    R = s.scene.probe.radius
    d = R / 100
    F_lin = ld.linear_indent(s, [d])[0]
    steps, failure = ld.neo_indent(s, [d])
    assert failure is None, failure
    st = steps[0]
    F_nh = s.share * st.probe_force
    err = abs(F_nh - F_lin) / F_lin
    print(f"\nindent d = {d:g} m: F_nh = {F_nh:.5g} N, F_lin = {F_lin:.5g} N, difference {err:.2%}; "
          f"penetration / d = {st.penetration / d:.1e}; {st.contact_nodes} nodes in contact; "
          f"Newton residuals {' | '.join(_history(h) for h in st.residuals)}")
    assert err < SMALL_DEPTH_BOUND
    assert st.penetration / d < PENETRATION_BOUND
    # the exact contact Hessian is taken in below CURVATURE_SWITCH: quadratic at the end
    orders = _quadratic(st.residuals[-1])
    print(f"  observed orders of the last step {', '.join(f'{o:.2f}' for o in orders)} (bound > 1.7)")
    assert orders and min(orders) > 1.7


def test_small_strain_assembly_is_the_linear_reference_stiffness(box_indent):
    """The small-strain material through the large-deformation assembly (Hyperelastic with
    SmallStrain) gives the linear reference's stiffness and a residual linear in u, so the
    deformed-gap linear solve differs from the linear reference by its contact alone."""
    s = box_indent
    E, nu = s.scene.material.young, s.scene.material.poisson
    prob = Hyperelastic(s.mesh, SmallStrain(E, nu), s.fixed)
    K_ref = assemble_stiffness(s.mesh, E, nu)
    u = 1e-5 * np.random.default_rng(1).standard_normal(prob.N)
    st = prob.residual(u, 0.0)
    dK = abs(st.K - K_ref).max() / abs(K_ref).max()
    dR = np.abs(st.R - K_ref @ u).max() / np.abs(K_ref @ u).max()
    print(f"\nsmall strain: max |K - K_lin| / max |K_lin| = {dK:.1e}, max |R - K_lin u| / max |K_lin u| = {dR:.1e} "
          f"(bound {ROUND_OFF:g})")
    assert dK < ROUND_OFF and dR < ROUND_OFF


def test_deformed_gap_agrees_with_the_linearised_gap_as_depth_vanishes(box_indent):
    """The linear material under the sphere with the gap in the deformed shape (penalty,
    linear_deformed_indent) against the linear reference's linearised gap (active set,
    linear_indent) at d = R/400 and R/200: corrected for the penalty's penetration p (the
    penalty force is the force at d - p), the two agree within FORMULATION_LIMIT_BOUND, and the
    remaining difference halves with the depth (first order in d)."""
    s = box_indent
    R = s.scene.probe.radius
    corrected = []
    for d in (R / 400, R / 200):
        F_lin = ld.linear_indent(s, [d])[0]
        steps, failure = ld.linear_deformed_indent(s, [d])
        assert failure is None, failure
        st = steps[0]
        F_def = s.share * st.probe_force
        rel, pen = (F_def - F_lin) / F_lin, st.penetration / d
        corrected.append(abs(rel + pen))
        print(f"\nd = {d:g} m: F_linearised = {F_lin:.7g} N, F_deformed = {F_def:.7g} N, relative difference "
              f"{rel:+.3e}, penetration / d = {pen:.3e}, corrected {rel + pen:+.2e}; {st.contact_nodes} nodes in contact")
    ratio = corrected[1] / corrected[0]
    print(f"  corrected difference at R/200 over R/400: {ratio:.2f} (first order: 2; bound 1.5-2.5); "
          f"at R/400 {corrected[0]:.1e} (bound {FORMULATION_LIMIT_BOUND:g})")
    assert corrected[0] < FORMULATION_LIMIT_BOUND
    assert 1.5 < ratio < 2.5


def test_newton_failure_is_an_error():
    """A pull that Newton solves in a few iterations must raise NewtonError, naming the
    residuals, when only one iteration is allowed (and converge when more are)."""
    m = _cube(2)
    vb = skfem.Basis(m, skfem.ElementVector(skfem.ElementTetP2()), intorder=2)
    fixed = np.flatnonzero(vb.doflocs[2] < 1e-12)
    top = component_dofs(vb, 2)
    top = top[np.abs(vb.doflocs[2, top] - 0.01) < 1e-12]
    prob = Hyperelastic(m, RUBBER, np.concatenate([fixed, top]),
                        fixed_values=np.concatenate([np.zeros(fixed.size), np.full(top.size, 0.002)]))
    with pytest.raises(NewtonError, match="no convergence in 1 iterations") as e:
        newton_step(prob, np.zeros(prob.N), 1.0, max_iter=1)
    print(f"\nNewtonError: {e.value}")
    _, h, _ = newton_step(prob, np.zeros(prob.N), 1.0)
    print(f"  with {len(h) - 1} iterations: {_history(h)}")
    assert h[-1] <= 1e-9


#: TangentSolver against pypardiso.spsolve / SuperLU: the same factorisation up to round-off.
SOLVER_TOL = 1e-10


def test_tangent_solver_reuses_the_analysis_and_matches_spsolve():
    """Tangents of one pattern at three displacements (and one with contact-prediction blocks
    added by ``_add_in_pattern``): :class:`TangentSolver` must analyse the pattern once, factor
    every matrix, and give the solution of a fresh direct solve to SOLVER_TOL (relative)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as sla

    from fem_reference.large_deformation.newton import _add_in_pattern
    from fem_reference.solver import TangentSolver

    m = _cube()
    vb = skfem.Basis(m, skfem.ElementVector(skfem.ElementTetP2()), intorder=2)
    fixed = np.flatnonzero(vb.doflocs[2] < 1e-12)
    prob = Hyperelastic(m, RUBBER, fixed)
    free = prob.free
    rng = np.random.default_rng(2)
    solver = TangentSolver()
    worst = 0.0
    mats = []
    for amp in (0.0, 3e-5, 6e-5):
        u = amp * rng.standard_normal(prob.N)
        u[fixed] = 0.0
        mats.append(prob.residual(u, 0.0).K)
    # a block on the first free node's 3x3 entries (they are in the pattern: same node)
    node = free[:3]
    X = sp.csr_matrix((np.full(9, 1e5), (np.repeat(node, 3), np.tile(node, 3))), shape=mats[0].shape)
    summed = _add_in_pattern(mats[-1], X)
    assert abs(summed - (mats[-1] + X)).max() == 0.0
    assert summed.nnz == mats[-1].nnz  # the pattern is kept
    mats.append(summed)
    for K in mats:
        A = K[free][:, free].tocsr()
        b = rng.standard_normal(free.size)
        x = solver.solve(A, b)
        ref = sla.spsolve(A.tocsc(), b)
        err = float(np.abs(x - ref).max() / np.abs(ref).max())
        worst = max(worst, err)
    print(f"\nTangentSolver: {solver.analyses} analysis, {solver.factorisations} factorisations, "
          f"largest relative difference to SuperLU {worst:.1e} (bound {SOLVER_TOL:g})")
    assert worst < SOLVER_TOL
    if solver._pardiso is not None:
        assert solver.analyses == 1 and solver.factorisations == len(mats)
    # an entry outside the pattern is refused
    far = sp.csr_matrix(([1.0], ([free[0]], [free[-1]])), shape=mats[0].shape)
    if mats[0][free[0], free[-1]] == 0 and free[-1] not in mats[0][free[0]].indices:
        with pytest.raises(ValueError, match="outside"):
            _add_in_pattern(mats[0], far)
    solver.release()


#: ``force`` study on a coarse box (element sizes FORCE_H_SCALE x the finest level).
FORCE_H_SCALE = 6.0
#: Its loads: linear centre displacements of FORCE_FRACTION / 2 and FORCE_FRACTION of H.
FORCE_FRACTION = 0.004


def test_force_study_end_to_end(tmp_path):
    r"""The ``force`` branch of ``large_deformation.study`` (dead-load traction disc) on the
    box: the two loads at which the linear centre displacement is 0.2 % and 0.4 % of H. Checks
    that it writes its CSV, JSON and figures; that Newton converged at both loads with its
    residual history recorded (last residual <= RTOL, no step cut); that the linear
    displacement matches the linear solve scaled; and that the linear reference's relative
    displacement error is first order in the load (the neo-Hookean and Hooke's law agree to
    O(strain)): it doubles with the load to within 20 % (ratio in [1.6, 2.4]) and, at 0.2 % of
    H, is below the local strain scale w / r under the pad (w the displacement, r the disc
    radius)."""
    import json

    from fem_reference.large_deformation.newton import RTOL

    doc = ld.study(str(BOX), "force_center", FORCE_FRACTION, 2, FORCE_H_SCALE, tmp_path,
                   log=lambda *a: None)
    stem = tmp_path / "box_force_center"
    for ext in (".csv", ".json", ".svg", ".png"):
        assert (stem.parent / (stem.name + ext)).stat().st_size > 0, ext
    assert doc["newton_failure"] is None
    rows = json.loads((tmp_path / "box_force_center.json").read_text())["steps"]
    assert len(rows) == 2
    H = doc["height"]
    r = doc["probe_radius"]
    errs = []
    for row, frac in zip(rows, (FORCE_FRACTION / 2, FORCE_FRACTION)):
        hist = row["residual_history"]
        print(f"\nforce {row['force_N']:.4g} N: w_lin = {1e3 * row['displacement_linear_m']:.4f} mm, "
              f"w_nh = {1e3 * row['displacement_neo_hookean_m']:.4f} mm, linear error "
              f"{row['linear_displacement_error']:.3%}; Newton {' | '.join(_history(h) for h in hist)}")
        assert abs(row["displacement_linear_m"] - frac * H) <= 1e-9 * H
        assert row["final_residual"] <= RTOL and hist[-1][-1] == row["final_residual"]
        assert row["step_cuts"] == 0 and row["newton_iterations"] >= 1
        errs.append(row["linear_displacement_error"])
    ratio = errs[1] / errs[0]
    w1 = rows[0]["displacement_neo_hookean_m"]
    print(f"  error ratio at 2x the load {ratio:.2f} (bound [1.6, 2.4]); error at 0.2 % of H "
          f"{errs[0]:.3%} against w / r = {w1 / r:.3%}")
    assert 1.6 <= ratio <= 2.4
    assert errs[0] < w1 / r


def test_indent_study_separates_the_two_effects(tmp_path):
    """The ``indent`` branch of ``large_deformation.study`` on the box at d = R/200 and R/100:
    every row holds the linear force, the linear force with the deformed gap and the
    neo-Hookean force, and the contact-formulation and nonlinear effects add up to the total
    ``(F_lin - F_nh) / F_nh`` (to 1e-12), whose magnitude is the row's linear_force_error."""
    import json

    R = load_scene(BOX).probe.radius
    H = load_scene(BOX).solid.size[2]
    doc = ld.study(str(BOX), "indent_center", (R / 100) / H, 2, H_SCALE, tmp_path, log=lambda *a: None)
    assert doc["newton_failure"] is None and doc["linear_deformed_gap_failure"] is None
    rows = json.loads((tmp_path / "box_indent_center.json").read_text())["steps"]
    assert len(rows) == 2
    for row in rows:
        c, n, t = row["contact_formulation_effect"], row["nonlinear_effect"], row["total_effect"]
        F_lin, F_def, F_nh = row["force_linear_N"], row["force_linear_deformed_gap_N"], row["force_neo_hookean_N"]
        print(f"\nd = {row['depth_m']:g} m: F_lin {F_lin:.6g} N, F_lin deformed gap {F_def:.6g} N, F_nh {F_nh:.6g} N; "
              f"contact formulation {c:+.3%}, nonlinearity {n:+.3%}, total {t:+.3%}")
        assert abs(c + n - t) <= 1e-12
        assert abs(abs(t) - row["linear_force_error"]) <= 1e-12
        assert abs(t - (F_lin - F_nh) / F_nh) <= 1e-12
    header = (tmp_path / "box_indent_center.csv").read_text().splitlines()[0].split(",")
    for col in ("force_linear_deformed_gap_N", "contact_formulation_effect", "nonlinear_effect", "total_effect"):
        assert col in header, col


#: Central differences of the contact penalty's energy and gradient, relative.
CONTACT_FD_TOL = 1e-6


@pytest.mark.parametrize("shaft", [False, True])
def test_contact_gradient_and_hessian(shaft):
    r"""The penalty contact's gradient and Hessian blocks against central differences of its
    energy and gradient, at penetrating nodes below and (with the shaft) above the sphere's
    centre, where the gap is measured from the axis (:math:`g = \rho - r`, horizontal normal),
    and the probe force :math:`F_z = \sum k g n_z` with no z part from the shaft."""
    from fem_reference.large_deformation.sphere_contact import SphereContact

    r, top, d = 0.005, 0.06, 0.007  # d > r: the centre is 2 mm below the undeformed top face
    rng = np.random.default_rng(3)
    n = 40
    # inside the sphere (0.3 to 0.95 r from its centre), below and above the centre height
    dirs = rng.standard_normal((n, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    X = np.array([0.05, 0.03, top + r - d]) + rng.uniform(0.3, 0.95, n)[:, None] * r * dirs
    c = SphereContact(dofs=np.arange(3 * n).reshape(n, 3), X=X, axis=(0.05, 0.03), top=top,
                      radius=r, stiffness=rng.uniform(0.5, 1.0, n) * 1e6, depth=d, shaft=shaft)
    u = 1e-4 * rng.standard_normal(3 * n)
    grad, H, Fz, pen, ncon, e = c.evaluate(u)
    up = (X + u.reshape(n, 3))[:, 2] > c.centre()[2]
    eps = 1e-9
    g_fd = np.zeros(3 * n)
    H_fd = np.zeros((n, 3, 3))
    for i in range(3 * n):
        du = np.zeros(3 * n)
        du[i] = eps
        ep, em = c.evaluate(u + du, hessian=False), c.evaluate(u - du, hessian=False)
        g_fd[i] = (ep[5] - em[5]) / (2 * eps)
        H_fd[i // 3, :, i % 3] = (ep[0][i // 3] - em[0][i // 3]) / (2 * eps)
    eg = float(np.abs(g_fd - grad.ravel()).max() / np.abs(grad).max())
    eH = float(np.abs(H_fd - H).max() / np.abs(H).max())
    shaft_z = float(np.abs(grad[up, 2]).max()) if shaft and up.any() else 0.0
    print(f"\nshaft={shaft}: {ncon} of {n} nodes penetrating ({int(up.sum())} above the centre), "
          f"max penetration {pen:.2e} m; gradient error {eg:.1e}, Hessian error {eH:.1e} "
          f"(bound {CONTACT_FD_TOL:g}); F_z = {Fz:.4g} N; largest z force on the shaft {shaft_z:.1e} N")
    assert ncon == n and up.sum() >= 5  # every node penetrates; some are above the centre
    assert eg < CONTACT_FD_TOL and eH < CONTACT_FD_TOL
    assert abs(Fz - grad[:, 2].sum()) <= 1e-12 * abs(Fz)
    if shaft:
        assert shaft_z == 0.0  # frictionless shaft: horizontal normals
    # the exact Hessian's curvature term k g (M - n n^T) / dist is negative semi-definite
    # (g < 0); Newton's Gauss-Newton variant (curvature=False) drops it: k n n^T, PSD
    eig_exact = float(np.linalg.eigvalsh(H).min() / c.stiffness.max())
    c.curvature = False
    _, H_gn, *_ = c.evaluate(u)
    g_, n_ = c.gaps(u)
    gn_err = float(np.abs(H_gn - c.stiffness[:, None, None] * n_[:, :, None] * n_[:, None, :]).max()
                   / np.abs(H_gn).max())
    eig_gn = float(np.linalg.eigvalsh(H_gn).min() / c.stiffness.max())
    print(f"  smallest eigenvalue / k: exact {eig_exact:.2e}, Gauss-Newton {eig_gn:.1e} "
          f"(bound >= -1e-12); Gauss-Newton against k n n^T {gn_err:.1e} (bound 1e-14)")
    assert eig_exact < 0.0  # the term the Gauss-Newton Hessian leaves out softens
    assert eig_gn >= -1e-12 and gn_err < 1e-14


class _Stop(Exception):
    pass


def test_indent_study_resumes_where_it_was_stopped(tmp_path, monkeypatch):
    """A study stopped after its first depth and resumed with ``resume=True`` solves only the
    second depth and gives the forces of the run that was not stopped (to 1e-9, the
    factorisation's round-off); a resume with other depths or without saved states is refused."""
    import json

    R = load_scene(BOX).probe.radius
    H = load_scene(BOX).solid.size[2]
    frac = (R / 100) / H
    quiet = lambda *a: None  # noqa: E731
    whole = ld.study(str(BOX), "indent_center", frac, 2, H_SCALE, tmp_path / "whole", log=quiet,
                     state_dir=tmp_path / "state_whole")
    calls = []
    real = ld.IndentPath.advance

    def stopping(self, d):
        if len(calls) == 2:  # both solves reached the first depth: stop like a killed run
            raise _Stop
        calls.append(d)
        return real(self, d)

    monkeypatch.setattr(ld.IndentPath, "advance", stopping)
    with pytest.raises(_Stop):
        ld.study(str(BOX), "indent_center", frac, 2, H_SCALE, tmp_path / "cut", log=quiet,
                 state_dir=tmp_path / "state")
    partial = json.loads((tmp_path / "cut" / "box_indent_center.json").read_text())
    assert partial["newton_failure"] == "(unfinished)"
    assert [("force_neo_hookean_N" in r) for r in partial["steps"]] == [True, False]
    with pytest.raises(ld.ResumeError, match="loads"):
        ld.study(str(BOX), "indent_center", frac, 3, H_SCALE, tmp_path / "cut", log=quiet,
                 state_dir=tmp_path / "state", resume=True)
    with pytest.raises(ld.ResumeError, match="does not exist"):
        ld.study(str(BOX), "indent_center", frac, 2, H_SCALE, tmp_path / "cut", log=quiet,
                 state_dir=tmp_path / "elsewhere", resume=True)
    calls.clear()
    monkeypatch.setattr(ld.IndentPath, "advance", lambda self, d: calls.append(d) or real(self, d))
    resumed = ld.study(str(BOX), "indent_center", frac, 2, H_SCALE, tmp_path / "cut", log=quiet,
                       state_dir=tmp_path / "state", resume=True)
    assert calls == [resumed["parameters"][1]] * 2, calls  # the second depth only, both solves
    assert resumed["newton_failure"] is None and resumed["linear_deformed_gap_failure"] is None
    for a, b in zip(whole["steps"], resumed["steps"]):
        for key in ("force_linear_N", "force_linear_deformed_gap_N", "force_neo_hookean_N"):
            rel = abs(a[key] - b[key]) / abs(a[key])
            print(f"\nd = {a['depth_m']:g} m, {key}: whole run {a[key]:.9g} N, resumed {b[key]:.9g} N "
                  f"(relative {rel:.1e}, bound 1e-9)")
            assert rel <= 1e-9, key


def test_deformed_gap_solve_stops_where_its_shape_inverts(tmp_path, monkeypatch):
    """With the inversion threshold raised above the first depth's min J (J ~ 0.99 at R/200),
    the deformed-gap linear solve stops after that depth: its row keeps F_def and the split,
    the next row has the neo-Hookean force and no split, and the failure says why."""
    import json

    monkeypatch.setattr(ld, "INVERTED_J", 0.99999)
    R = load_scene(BOX).probe.radius
    H = load_scene(BOX).solid.size[2]
    doc = ld.study(str(BOX), "indent_center", (R / 100) / H, 2, H_SCALE, tmp_path, log=lambda *a: None,
                   state_dir=tmp_path / "state")
    rows = json.loads((tmp_path / "box_indent_center.json").read_text())["steps"]
    print(f"\nfailure: {doc['linear_deformed_gap_failure']}; min J at the first depth "
          f"{rows[0]['deformed_gap_min_J']:.6f}")
    assert doc["linear_deformed_gap_failure"].startswith("stopped after depth")
    assert doc["newton_failure"] is None
    assert "contact_formulation_effect" in rows[0] and rows[0]["deformed_gap_min_J"] <= 0.99999
    assert "force_neo_hookean_N" in rows[1] and "force_linear_deformed_gap_N" not in rows[1]


def test_force_study_resumes_where_it_was_stopped(tmp_path, monkeypatch):
    """The ``force`` branch stopped after its first load and resumed solves only the second and
    gives the uninterrupted run's neo-Hookean displacements (to 1e-9)."""
    quiet = lambda *a: None  # noqa: E731
    whole = ld.study(str(BOX), "force_center", FORCE_FRACTION, 2, FORCE_H_SCALE, tmp_path / "whole",
                     log=quiet, state_dir=tmp_path / "s1")
    real, calls = ld.solve_path, []

    def stopping(*a, **k):
        if len(calls) == 1:
            raise _Stop
        calls.append(1)
        return real(*a, **k)

    monkeypatch.setattr(ld, "solve_path", stopping)
    with pytest.raises(_Stop):
        ld.study(str(BOX), "force_center", FORCE_FRACTION, 2, FORCE_H_SCALE, tmp_path / "cut",
                 log=quiet, state_dir=tmp_path / "s2")
    calls.clear()
    monkeypatch.setattr(ld, "solve_path", lambda *a, **k: calls.append(1) or real(*a, **k))
    resumed = ld.study(str(BOX), "force_center", FORCE_FRACTION, 2, FORCE_H_SCALE, tmp_path / "cut",
                       log=quiet, state_dir=tmp_path / "s2", resume=True)
    assert len(calls) == 1 and resumed["newton_failure"] is None
    for a, b in zip(whole["steps"], resumed["steps"]):
        w0, w1 = a["displacement_neo_hookean_m"], b["displacement_neo_hookean_m"]
        print(f"\nF = {a['force_N']:.4g} N: whole run w_nh {w0:.9e} m, resumed {w1:.9e} m "
              f"(relative {abs(w1 - w0) / w0:.1e}, bound 1e-9)")
        assert abs(w1 - w0) <= 1e-9 * abs(w0)
