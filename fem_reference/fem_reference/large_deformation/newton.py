r"""Newton's method with load stepping for the large-deformation reference
(:class:`fem_reference.large_deformation.hyperelastic.Hyperelastic`).

Load stepping and Newton iteration
    Each load step (load factor :math:`\lambda_L` or depth :math:`d`) starts from the secant
    extrapolation of the last two converged states (a change of prescribed displacements is
    lifted into the interior by one solve with the last tangent, not applied as a jump at the
    boundary); each iteration solves :math:`K_T\,\delta u = -R` on the free DOFs (MKL PARDISO
    with the symbolic analysis reused while the pattern stays,
    :class:`fem_reference.solver.TangentSolver`; SuperLU where it is missing) and takes the
    largest step
    :math:`\alpha \le 1` (backtracking from 1 by safeguarded quadratic interpolation, down to
    :data:`MIN_STEP`) that keeps every :math:`J > 0` and either
    satisfies Armijo's condition on the total potential energy
    :math:`\Pi = \int_\Omega \psi\,dX + \Pi_c - \lambda_L f_{ext}\cdot u` (J) or reduces
    :math:`\|R\|` (the penalty contact makes :math:`\|R\|` jump when a node enters contact,
    while :math:`\Pi` stays :math:`C^1`). With contact, a node that the step would push into
    the sphere (linearised gap :math:`g_i + n_i\cdot\delta u_i < 0`) joins the Newton model with
    its linearised penalty and the step is solved again, until that set settles (a semi-smooth
    Newton step on the predicted contact set; without it a node outside contact is moved
    freely into the sphere and the line search stalls). Converged when
    :math:`\|R_{free}\| \le` :data:`RTOL` :math:`\cdot \max(\|f_{ext}\|, \|f_{int}\|,
    \|f_c\|)` (N; :math:`f_{int}` over all DOFs, so that the reactions of prescribed
    displacements count, the others over the free DOFs; :math:`f_c` the contact forces). A
    step that does not converge in :data:`MAX_ITER` iterations is halved, up to
    :data:`MAX_CUTS` times; then :class:`NewtonError` is raised with the residual history.
    Every step's residual history (N, relative) is returned.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .hyperelastic import Hyperelastic, State
from .neo_hookean import InvertedElement

#: Newton stops when ||R_free|| <= RTOL * max(||f_ext||, ||f_int||, ||f_contact||).
RTOL = 1e-9
#: Newton iterations allowed per load step before the step is halved.
MAX_ITER = 40
#: How many times a load step may be halved before :class:`NewtonError`.
MAX_CUTS = 6
#: Smallest line-search step before Newton gives up on the step.
MIN_STEP = 1e-4
#: Linear solves per Newton step to settle the predicted contact set.
CONTACT_PREDICTIONS = 6
#: Newton leaves the contact Hessian's curvature term out (see
#: :meth:`fem_reference.large_deformation.sphere_contact.SphereContact.evaluate`)
#: while the relative residual is above this, and takes it in below (quadratic convergence).
CURVATURE_SWITCH = 1e-3


def _debug() -> bool:
    """Whether to print every line-search trial (``HYPER_DEBUG`` set; read at run time)."""
    return bool(os.environ.get("HYPER_DEBUG"))


class NewtonError(RuntimeError):
    """Newton's method did not converge (the message gives the step and the residuals)."""


@dataclass
class StepResult:
    """One converged load step."""

    load_factor: float
    depth: float | None
    u: np.ndarray
    residuals: list  # per sub-step, the relative residual of every Newton iteration
    probe_force: float = 0.0  # F_z on the probe (N, +z, modelled domain), indent only
    penetration: float = 0.0  # largest penetration of a node into the sphere (m)
    contact_nodes: int = 0
    cuts: int = 0
    seconds: float = 0.0
    min_J: float = 1.0
    before: tuple | None = None  # the converged (u, load factor, depth) before this one


def newton_step(problem: Hyperelastic, u: np.ndarray, load_factor: float,
                rtol: float = RTOL, max_iter: int = MAX_ITER):
    """Newton iterations from ``u`` (full vector, m) at ``load_factor`` (and the contact's
    current depth). Returns ``(u, residuals, info)`` or raises :class:`NewtonError`.

    ``residuals`` are ``||R_free|| / max(||f_ext||, ||f_int||, ||f_c||)`` per iteration
    (``f_int`` over all DOFs, reactions included; ``f_c`` the contact forces), the last one
    below ``rtol``."""
    free = problem.free
    debug = _debug()
    u = u.copy()
    jump = load_factor * problem.fixed_values - u[problem.fixed]
    if np.any(jump):
        # prescribed displacements changed: lift them into the interior with the tangent of
        # the last state (u_f += -K_ff^-1 (R_f + K_fc jump)) instead of a jump at the boundary
        try:
            st0 = problem.residual(u, load_factor)
        except InvertedElement as e:
            raise NewtonError(f"the start of the step is inverted ({e})") from e
        Kf = st0.K[free]
        u[free] += problem.solver.solve(Kf[:, free].tocsr(), -(st0.R[free] + Kf[:, problem.fixed] @ jump))
        u[problem.fixed] += jump
    fext = load_factor * np.linalg.norm(problem.f_ext[free])
    history = []
    contact = problem.contact
    if contact is not None:
        contact.curvature = False  # Gauss-Newton contact Hessian until the residual is small
    try:
        st = problem.residual(u, load_factor)
    except InvertedElement as e:
        raise NewtonError(f"the start of the step is inverted ({e})") from e
    for it in range(max_iter + 1):
        scale = max(fext, st.scale)
        rn = float(np.linalg.norm(st.R[free]))
        rel = rn / scale if scale > 0 else 0.0
        history.append(rel)
        if rel <= rtol:
            return u, history, {"probe_force": st.probe_force, "penetration": st.penetration,
                                "contact_nodes": st.contact_nodes, "min_J": st.min_J}
        if it == max_iter:
            break
        if contact is not None and contact.curvature != (rel <= CURVATURE_SWITCH):
            contact.curvature = rel <= CURVATURE_SWITCH
            st = problem.residual(u, load_factor)  # the tangent with / without the term
        du = _newton_direction(problem, u, st)
        if not np.all(np.isfinite(du)):
            raise NewtonError(f"non-finite Newton update (iteration {it + 1})")
        # backtracking: Armijo on the potential energy (a descent direction where K_T > 0), or
        # any decrease of the residual norm
        slope = float(st.R[free] @ du[free])
        alpha = 1.0
        while True:
            trial = u + alpha * du
            t, rt = None, np.inf
            try:
                t = problem.residual(trial, load_factor, tangent=False)
                rt = float(np.linalg.norm(t.R[free]))
                armijo = slope < 0 and t.energy <= st.energy + 1e-4 * alpha * slope
                ok = bool(np.isfinite(rt) and (armijo or rt < rn))
            except InvertedElement:
                ok = False  # some J <= 0: shorten the step
            if debug:
                print(f"      it {it} alpha {alpha:g} ok {ok} "
                      f"dE {(t.energy - st.energy) if t else float('nan'):.3e} rn {rn:.3e} rt {rt:.3e}")
            if ok or alpha <= MIN_STEP:
                break
            # the minimiser of the quadratic through E(0), E'(0) and E(alpha), kept in
            # [alpha / 20, alpha / 2]; halve where the trial was inverted
            dE = t.energy - st.energy if t is not None and np.isfinite(rt) else None
            a_q = (-slope * alpha ** 2 / (2.0 * (dE - slope * alpha))
                   if dE is not None and slope < 0 and dE - slope * alpha > 0 else alpha / 2.0)
            alpha = min(max(a_q, alpha / 20.0), alpha / 2.0)
        if not ok:
            raise NewtonError(f"line search failed at iteration {it + 1} "
                              f"(residuals {', '.join(f'{r:.2e}' for r in history)})")
        u = trial
        st = problem.residual(u, load_factor)
    raise NewtonError(f"no convergence in {max_iter} iterations "
                      f"(residuals {', '.join(f'{r:.2e}' for r in history)})")


def _newton_direction(problem: Hyperelastic, u: np.ndarray, st: State) -> np.ndarray:
    """The Newton step (full vector, m): ``K_T du = -R`` on the free DOFs, where with contact
    the nodes that the step would push into the sphere join the model (their linearised gap
    penalised, :meth:`~fem_reference.large_deformation.sphere_contact.SphereContact.predicted_blocks`) until that
    set settles (at most :data:`CONTACT_PREDICTIONS` solves)."""
    free = problem.free
    du = np.zeros(problem.N)
    du[free] = problem.solver.solve(st.K[free][:, free].tocsr(), -st.R[free])
    c = problem.contact
    if c is None:
        return du
    current = np.zeros(c.dofs.shape[0], dtype=bool)
    for _ in range(CONTACT_PREDICTIONS):
        mask, grad, Hb = c.predicted_blocks(u, du, current)
        if np.array_equal(mask, current):
            break
        current = mask
        rows = np.repeat(c.dofs[:, :, None], 3, axis=2)
        cols = np.repeat(c.dofs[:, None, :], 3, axis=1)
        Kx = sp.csr_matrix((Hb.ravel(), (rows.ravel(), cols.ravel())), shape=st.K.shape)
        rhs = st.R + np.bincount(c.dofs.ravel(), grad.ravel(), minlength=problem.N)
        du = np.zeros(problem.N)
        du[free] = problem.solver.solve(_add_in_pattern(st.K, Kx)[free][:, free].tocsr(), -rhs[free])
    return du


def _add_in_pattern(K: sp.csr_matrix, X: sp.csr_matrix) -> sp.csr_matrix:
    """``K + X`` on ``K``'s sparsity pattern (``X``'s entries must lie in it; scipy's sum would
    drop entries that cancel to zero and change the pattern the factorisation is analysed
    for)."""
    X = X.tocoo()
    X.sum_duplicates()
    out = K.copy()
    n = K.shape[1]
    keys = np.repeat(np.arange(K.shape[0], dtype=np.int64), np.diff(K.indptr)) * n + K.indices
    want = X.row.astype(np.int64) * n + X.col
    pos = np.searchsorted(keys, want)
    if np.any(pos >= keys.size) or np.any(keys[np.minimum(pos, keys.size - 1)] != want):
        raise ValueError("an entry outside the tangent's sparsity pattern")
    np.add.at(out.data, pos, X.data)
    return out


def _predict(problem: Hyperelastic, u, lf, d, prev, new_lf, new_d) -> np.ndarray:
    """Secant predictor: extrapolate the last two converged states linearly in the load
    parameter (the depth with contact, else the load factor) to the new one; ``u`` itself
    where there is no earlier state or the prediction inverts an element."""
    if prev is None:
        return u
    u0, lf0, d0 = prev
    t, t0, t1 = (d, d0, new_d) if problem.contact is not None else (lf, lf0, new_lf)
    if t is None or t0 is None or t == t0:
        return u
    guess = u + (t1 - t) / (t - t0) * (u - u0)
    if problem.contact is not None:
        problem.contact.depth = new_d
    try:
        problem.residual(guess, new_lf, tangent=False)
    except InvertedElement:
        return u
    return guess


def solve_path(problem: Hyperelastic, loads, u0: np.ndarray | None = None,
               start: tuple | None = None, max_cuts: int = MAX_CUTS, log=None,
               prev: tuple | None = None) -> list[StepResult]:
    """Follow the load path ``loads``, a list of ``(load_factor, depth)`` (depth in m, or None
    without contact), from ``u0`` (default zero) at the load ``start`` (default
    ``(0, 0)``, or ``(0, None)`` without contact), returning one :class:`StepResult` per entry.
    ``prev`` is the converged state before ``u0``, ``(u, load_factor, depth)``, for the first
    step's secant predictor (a path continued from an earlier one; default none, the first
    step starts from ``u0`` itself). The last result's ``before`` is the state before it, the
    ``prev`` to continue this path with.

    Each step that fails to converge is split in halves (recursively, at most ``max_cuts``
    times); the histories of the sub-steps are concatenated into the step's ``residuals``
    (each sub-step's list starts with its own initial residual). Raises :class:`NewtonError`
    naming the load at which it gave up.
    """
    u = np.zeros(problem.N) if u0 is None else u0.copy()
    last_lf, last_d = start if start is not None else (0.0, 0.0 if problem.contact is not None else None)
    # the converged state before u and its load parameter, for the predictor
    out = []
    for lf, d in loads:
        t0 = time.perf_counter()
        todo = [(lf, d, 0)]
        hist, cuts, info = [], 0, {}
        cur_lf, cur_d = last_lf, last_d
        while todo:
            tlf, td, level = todo.pop(0)
            if problem.contact is not None:
                problem.contact.depth = td
            try:
                u_new, h, info = newton_step(problem, _predict(problem, u, cur_lf, cur_d, prev,
                                                               tlf, td), tlf)
            except NewtonError as e:
                if level >= max_cuts:
                    raise NewtonError(f"load factor {tlf:g}, depth {td}: {e} (after {cuts} step cuts)") from e
                cuts += 1
                mlf = 0.5 * (cur_lf + tlf)
                md = None if td is None else 0.5 * (cur_d + td)
                todo = [(mlf, md, level + 1), (tlf, td, level + 1)] + todo
                if log:
                    log(f"    step to load {tlf:g} depth {td} cut ({e})")
                continue
            hist.append(h)
            prev = (u, cur_lf, cur_d)
            u, cur_lf, cur_d = u_new, tlf, td
        last_lf, last_d = lf, d
        res = StepResult(load_factor=lf, depth=d, u=u.copy(), residuals=hist, before=prev,
                         probe_force=info.get("probe_force", 0.0),
                         penetration=info.get("penetration", 0.0),
                         contact_nodes=info.get("contact_nodes", 0), cuts=cuts,
                         seconds=time.perf_counter() - t0, min_J=info.get("min_J", 1.0))
        out.append(res)
        if log:
            log(f"  load {lf:g} depth {d}: Newton residuals "
                + " | ".join(", ".join(f"{r:.1e}" for r in h) for h in hist)
                + f"  F_z {res.probe_force:.4g} N, min J {res.min_J:.3f}, {res.seconds:.1f} s")
    return out
