r"""Where the linear reference leaves the truth: force against depth, linear P2 and neo-Hookean.

For a scene and one of its load cases this builds one quadratic volume mesh (the pipeline's
:func:`fem_reference.reference.meshing.volume_mesh`, element sizes times ``--h-scale``; the half model
``y <= Ly/2`` with ``u_y = 0`` on the cut where the load is symmetric, as in
:mod:`fem_reference.reference.pipeline`), and solves on that *same* mesh

- the linear reference: small-strain P2 elasticity, the rigid sphere by the pipeline's
  node-wise active set on the linearised gap (:func:`fem_reference.reference.loads.indent`), or the
  traction disc;
- the compressible neo-Hookean solid of :mod:`fem_reference.large_deformation.hyperelastic` (the same E, nu in
  its small-strain limit; Newton with load stepping; the sphere by penalty on the exact gap,
  the traction as a dead load),

so that their difference is not discretisation. Under ``indent`` it is two effects, which the
study separates with a third solve on the same mesh, the linear material with the
neo-Hookean solve's contact (:func:`linear_deformed_indent`: penalty on the gap in the deformed
shape, :class:`fem_reference.large_deformation.small_strain.SmallStrain`), ``F_def(d)``:

- the contact formulation, ``(F_lin - F_def) / F_nh`` (``contact_formulation_effect``;
  linearised gap and active set against the deformed gap and penalty, the same linear material);
- the material and geometric nonlinearity, ``(F_def - F_nh) / F_nh`` (``nonlinear_effect``;
  the same contact);

which add up to ``total_effect = (F_lin - F_nh) / F_nh``. The two Newton solves advance side
by side, depth by depth. The linear material does not resist inversion: once its deformed
shape has an element with J <= 0 (:data:`INVERTED_J`) its gap is measured on a shape no body
takes, and that solve stops (the split ends at that depth, kept and flagged by
``deformed_gap_min_J``); the neo-Hookean one goes on. The relative force error of the
linear reference is ``|F_lin(d) - F_nh(d)| / |F_nh(d)|`` per depth (``indent``), or, for
``force`` (a dead load, no contact), the relative difference of the displacement under the
probe's centre. These are the differences on one mesh; a mesh-error estimate of each needs
the study on two meshes.

Command::

    python -m fem_reference.large_deformation study meshes/scenes/box.toml --load indent_center \
        --max-depth-fraction 0.3 --steps 12 --h-scale 2 --out reports/large_deformation/

writes ``SCENE_LOAD.csv`` (depth (m), depth / height, F_linear (N), F_linear with the deformed
gap (N), F_neo-Hookean (N), the relative error, the two effects and their sum, Newton
iterations and final residual, penetration, min J), ``SCENE_LOAD.json``
(the same plus every step's residual history, mesh figures and timings), and
``SCENE_LOAD.svg``/``.png``/``.pdf`` (force against depth, and the error against depth, with
the 10 % crossing marked; in the chart style of :mod:`fem_reference.chart_style`) with
``SCENE_LOAD_figure.csv``, exactly the points drawn; ``--suffix S`` appends ``S`` to that stem.
After every depth the files are rewritten and the converged states saved to
``.cache/large_deformation/STEM.npz`` (``--state-dir``); ``--resume`` continues a study that
was stopped, from its JSON and states (the same scene, load, mesh and parameters, else it is
refused). ``python -m fem_reference.large_deformation convergence A.json B.json [C.json]``
(:mod:`fem_reference.large_deformation.study_convergence`) estimates the mesh error of every quantity from the
study on two or three meshes.
``python -m fem_reference.large_deformation replot reports/large_deformation`` redraws every study's
figure of a folder from its JSON, without solving. ``--shaft`` gives the neo-Hookean
probe a vertical cylinder of its radius above the sphere's centre (a ball-ended probe, instead
of a free sphere that the material could close over once d > r). ``--skelbench BIN`` (or afterwards ``python -m fem_reference.large_deformation
methods reports/large_deformation/SCENE_LOAD.json --skelbench BIN``) adds the forces of
skelbench's methods (:data:`SKELBENCH_METHODS`) at the depths a scene file accepts, at most the
probe radius, to the figure and to ``SCENE_LOAD_methods.csv``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..elasticity import assemble_stiffness, clamped_dofs, component_dofs, rigid_body_modes, vector_p2_basis
from ..solver import make_contact_solver, make_solver
from .hyperelastic import Hyperelastic
from .neo_hookean import NeoHookean
from .small_strain import SmallStrain
from .newton import NewtonError, StepResult, solve_path
from .sphere_contact import PENALTY, sphere_contact
from ..reference.loads import ContactSurface, contact_surface, disc_facets, indent, traction_load
from ..reference.meshing import volume_mesh
from ..reference.pipeline import is_symmetric, sizes_of, solid_of
from ..scene import load_scene

#: The linear reference's force error that counts as "leaving the truth".
THRESHOLD = 0.10


@dataclass
class Setup:
    """One scene, load case and mesh: what both solvers share."""

    scene: object
    load: object
    mesh: object
    vb: object
    fixed: np.ndarray
    half: bool
    share: float  # the modelled domain carries 1/share of the load
    tol: float
    nodes: int
    elements: int
    mesh_seconds: float
    h_contact: float  # element size in the contact zone (m)


def setup(scene, load, h_scale: float) -> Setup:
    """Mesh ``load``'s scene at ``h_scale`` times the finest reference sizes; clamped and
    symmetry DOFs as in :func:`fem_reference.reference.pipeline.solve_job`."""
    solid = solid_of(scene)
    Lx, Ly, Lz = solid.size
    half = is_symmetric(scene, load)
    tol = 1e-7 * solid.scale
    sizes = sizes_of(scene).scaled(h_scale)
    t0 = time.perf_counter()
    tm = volume_mesh(solid, tuple(load.point), scene.probe.radius, sizes, scene.solid.min_wall,
                     half=half, clamped=tuple(scene.support.clamped))
    t_mesh = time.perf_counter() - t0
    vb = vector_p2_basis(tm.mesh)
    fixed = clamped_dofs(vb, list(scene.support.clamped), solid.size, tol)
    if half:
        on_plane = np.abs(vb.doflocs[1] - 0.5 * Ly) <= tol
        ydofs = component_dofs(vb, 1)
        fixed = np.union1d(fixed, ydofs[on_plane[ydofs]])
    return Setup(scene, load, tm.mesh, vb, fixed, half, 2.0 if half else 1.0, tol, tm.nodes,
                 tm.elements, t_mesh, 0.5 * sizes.h_probe)


def centre_dof(s: Setup) -> int:
    """The z DOF of the top-face node nearest the load point."""
    zd = component_dofs(s.vb, 2)
    x = s.vb.doflocs[:, zd]
    Lz = s.scene.solid.size[2]
    d = np.hypot(x[0] - s.load.point[0], x[1] - s.load.point[1]) + np.abs(x[2] - Lz) * 1e3
    return int(zd[np.argmin(d)])


def linear_indent(s: Setup, depths) -> list[float]:
    """The linear reference's probe force F_z (N, whole solid) at each depth (m)."""
    scene, load = s.scene, s.load
    r, Lz = scene.probe.radius, scene.solid.size[2]
    K = assemble_stiffness(s.mesh, scene.material.young, scene.material.poisson)
    surface = contact_surface(s.vb, load.point, 0.98 * r, Lz, s.tol)
    surface = ContactSurface.nodal(surface.zdofs, surface.rho)
    solver = make_contact_solver(K, rigid_body_modes(s.vb), s.fixed, surface.zdofs)
    out, active, prev = [], None, None
    rc = surface.corner_rho
    for d in depths:
        if active is not None:
            active = rc <= rc[active].max() * math.sqrt(d / prev)
        res = indent(solver, surface, r, d, active0=active, rule="nodal")
        active = np.zeros(surface.n_corners, dtype=bool)
        active[res.active] = True
        prev = d
        out.append(s.share * res.force_z)
    if hasattr(solver, "release"):
        solver.release()
    return out


class IndentPath:
    """One Newton solve of the sphere's indentation, advanced depth by depth (so that two
    solves can go side by side and a long study can be resumed from a saved state).

    The depth advances by at most ``max_increment`` (m; default the contact zone's element
    size h_c) per load step, and by at most the depth reached so far once past h_c / 8 (0,
    h_c/8, h_c/4, h_c/2, h_c, 2 h_c, 3 h_c, ...). With ``shaft`` the probe is the sphere
    continued by a vertical cylinder of its radius above its centre (a ball-ended probe), which
    matters only past d = r, where the contact reaches the sphere's equator. ``material`` is the
    neo-Hookean law of the scene's E and nu by default;
    :class:`fem_reference.large_deformation.small_strain.SmallStrain` gives the linear material with the gap in
    the deformed shape (:func:`linear_deformed_indent`)."""

    def __init__(self, s: Setup, penalty: float = PENALTY, max_increment: float | None = None,
                 shaft: bool = False, material=None, log=None):
        scene, load = s.scene, s.load
        r, Lz, Ly = scene.probe.radius, scene.solid.size[2], scene.solid.size[1]
        mat = material if material is not None else NeoHookean(scene.material.young,
                                                                scene.material.poisson)
        k = penalty * scene.material.young * s.h_contact
        contact = sphere_contact(s.vb, load.point, Lz, r, k, s.tol,
                                 symmetry_y=0.5 * Ly if s.half else None, shaft=shaft)
        self.problem = Hyperelastic(s.mesh, mat, s.fixed, contact=contact)
        self.increment = max_increment if max_increment is not None else s.h_contact
        self.log = log
        self.u = None  # the converged state at ``self.depth`` (None: undeformed)
        self.depth = 0.0
        self.before = None  # the converged (u, 0, depth) before it, for the secant predictor
        self.steps = []  # one StepResult per depth reached (``u`` kept on the last only)
        self.failure = None

    def advance(self, d: float):
        """Solve to depth ``d`` (m) from the state reached; returns the step's result, or None
        once Newton has failed (``failure`` says where)."""
        if self.failure is not None:
            return None
        # sub-steps of at most ``increment``, and from a small depth on at most doubling it (the
        # contact radius grows fastest at the start, sqrt(r d))
        inc, path, cur = self.increment, [], self.depth
        while cur < d * (1 - 1e-12):
            cur = min(d, cur + min(inc, max(cur, inc / 8)))
            path.append((0.0, cur))
        try:
            res = solve_path(self.problem, path, u0=self.u, start=(0.0, self.depth), log=self.log,
                             prev=self.before)
        except NewtonError as e:
            self.failure = f"depth {d:g} m: {e}"
            return None
        last = res[-1]
        last.residuals = [h for r in res for h in r.residuals]
        last.cuts = sum(r.cuts for r in res)
        last.seconds = sum(r.seconds for r in res)
        self.u, self.depth = last.u, d
        self.before = last.before  # the predictor's second state for the next depth
        for r in res:
            r.before = None
        if self.steps:
            self.steps[-1].u = None  # only the last state is needed to go on
        self.steps.append(last)
        return last

    def record(self) -> dict:
        """The steps and failure as JSON-able data (without the states), for :meth:`restore`."""
        return {"failure": self.failure,
                "before_depth": self.before[2] if self.before is not None else None,
                "steps": [{"depth": st.depth, "probe_force": st.probe_force,
                           "residuals": st.residuals, "penetration": st.penetration,
                           "contact_nodes": st.contact_nodes, "cuts": st.cuts,
                           "seconds": st.seconds, "min_J": st.min_J} for st in self.steps]}

    def restore(self, record: dict, u: np.ndarray | None, before: np.ndarray | None = None) -> None:
        """Continue from a :meth:`record` and the last step's state ``u`` (full vector, m), with
        ``before`` the converged state before it (at ``record["before_depth"]``) for the
        predictor."""
        self.steps = [StepResult(load_factor=0.0, u=None, **st) for st in record["steps"]]
        self.failure = record["failure"]
        if self.steps:
            if u is None or u.shape != (self.problem.N,):
                raise ValueError("the saved state does not fit this mesh")
            self.steps[-1].u = u
            self.u, self.depth = u, self.steps[-1].depth
            if before is not None and record.get("before_depth") is not None:
                self.before = (before, 0.0, record["before_depth"])


def neo_indent(s: Setup, depths, penalty: float = PENALTY, log=None,
               max_increment: float | None = None, on_step=None, shaft: bool = False,
               material=None):
    """The step results at each depth (m) (``probe_force`` is the modelled domain's) of one
    :class:`IndentPath` (the neo-Hookean solid unless ``material``); stops at the first depth
    where Newton fails, returning the error message; ``on_step(steps)`` after every depth."""
    path = IndentPath(s, penalty, max_increment, shaft, material, log)
    for d in depths:
        if path.advance(d) is None:
            break
        if on_step:
            on_step(path.steps)
    return path.steps, path.failure


def linear_deformed_indent(s: Setup, depths, **kwargs):
    """The linear material's step results at each depth (m) with the sphere's gap taken in the
    deformed shape (the contact of :func:`neo_indent`, the law of
    :class:`fem_reference.large_deformation.small_strain.SmallStrain`): what separates the linear reference
    (:func:`linear_indent`, gap linearised at the undeformed surface) from the neo-Hookean
    solve is split into the contact formulation (this against :func:`linear_indent`) and the
    material and geometric nonlinearity (:func:`neo_indent` against this)."""
    mat = SmallStrain(s.scene.material.young, s.scene.material.poisson)
    return neo_indent(s, depths, material=mat, **kwargs)


def linear_force(s: Setup, factors) -> tuple[list[float], np.ndarray]:
    """The linear reference's downward displacement (m) of the centre node at each load factor."""
    scene = s.scene
    K = assemble_stiffness(s.mesh, scene.material.young, scene.material.poisson)
    f = force_vector(s)
    u, _ = make_solver(K, rigid_body_modes(s.vb), s.fixed).solve(f)
    c = centre_dof(s)
    return [float(-a * u[c]) for a in factors], u


def force_vector(s: Setup) -> np.ndarray:
    """The load vector (N) of the ``force`` load on the modelled domain."""
    Lz = s.scene.solid.size[2]
    fac = disc_facets(s.mesh, s.load.point, s.scene.probe.radius, Lz, s.tol)
    f, _ = traction_load(s.vb, fac, np.asarray(s.load.force, dtype=float) / s.share)
    return f


def crossing(x, err, threshold: float = THRESHOLD):
    """The first ``x`` at which ``err`` passes ``threshold``, linearly interpolated; None if
    it never does."""
    for i in range(1, len(x)):
        if err[i - 1] < threshold <= err[i]:
            t = (threshold - err[i - 1]) / (err[i] - err[i - 1])
            return float(x[i - 1] + t * (x[i] - x[i - 1]))
    if err and err[0] >= threshold:
        return float(x[0])
    return None


#: The linear material with the deformed-shape gap (:func:`linear_deformed_indent`) does not
#: resist inversion: once the smallest Jacobian of its deformed shape is at most this, the gap
#: is measured on a shape no body takes, and the study stops that solve (the depth where it
#: happened is kept, flagged by its ``deformed_gap_min_J``).
INVERTED_J = 0.0

#: Where a study keeps its last converged states (for ``--resume``), relative to the working
#: directory (git-ignored).
STATE_DIR = Path(".cache") / "large_deformation"

#: The fields of a study's JSON that a resumed run must share with the one it continues.
RESUME_KEYS = ("scene", "load", "kind", "h_scale", "suffix", "nodes", "elements", "dofs",
               "young", "poisson", "probe_radius", "penalty_factor", "max_increment_m",
               "probe_shape", "mesh_fingerprint")


class ResumeError(RuntimeError):
    """A study cannot be resumed: its files are missing or were written by another study."""


def mesh_fingerprint(mesh) -> str:
    """A hash of the mesh's points and elements (a resumed study must solve on the same mesh)."""
    import hashlib

    h = hashlib.sha256(np.ascontiguousarray(mesh.p, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.t, dtype=np.int64).tobytes())
    return h.hexdigest()[:16]


def _stem(doc: dict) -> str:
    return f"{doc['scene']}_{doc['load']}{doc.get('suffix', '')}"


def _resumed(doc: dict, out: Path, state_dir: Path, params: list[float]):
    """The earlier run's JSON and saved states for ``doc``'s study; raises :class:`ResumeError`
    where there is none or it was another study (other parameters, mesh or depths)."""
    stem = _stem(doc)
    jp, sp = out / f"{stem}.json", state_dir / f"{stem}.npz"
    for path in (jp, sp):
        if not path.exists():
            raise ResumeError(f"--resume: {path} does not exist (run the study without --resume)")
    old = json.loads(jp.read_text())
    for key in RESUME_KEYS:
        if old.get(key) != doc.get(key):
            raise ResumeError(f"--resume: {jp} was written with {key} = {old.get(key)!r}, this run "
                              f"has {doc.get(key)!r}")
    old_params = old.get("parameters") or []
    if len(old_params) != len(params) or not np.allclose(old_params, params, rtol=1e-12, atol=0):
        raise ResumeError(f"--resume: {jp} solved the loads {old_params}, this run asks for {params}")
    with np.load(sp) as z:
        states = {k: z[k] for k in z.files}
    return old, states


def _study_doc(scene, load, s: Setup, h_scale: float, penalty: float, increment: float,
               shaft: bool, suffix: str) -> dict:
    """The head of a study's JSON: its case, mesh and parameters, and the command that ran it."""
    return {"scene": scene.name, "load": load.name, "kind": load.kind, "h_scale": h_scale,
            "suffix": suffix, "h_contact_m": s.h_contact, "mesh_fingerprint": mesh_fingerprint(s.mesh),
            "nodes": s.nodes, "elements": s.elements, "dofs": int(s.vb.N), "half_model": s.half,
            "young": scene.material.young, "poisson": scene.material.poisson,
            "probe_radius": scene.probe.radius, "height": scene.solid.size[2], "threshold": THRESHOLD,
            "penalty_factor": penalty, "max_increment_m": increment * s.h_contact,
            "probe_shape": "capsule (sphere and shaft)" if shaft else "sphere",
            # the study's command (a resumed run's without --resume: the same study)
            "command": " ".join(["python -m fem_reference.large_deformation"]
                                + [a for a in sys.argv[1:] if a != "--resume"])}


def _study_parameters(s: Setup, load, max_fraction: float, steps: int,
                      max_force: float | None) -> list[float]:
    """The depths (m) of an ``indent`` study, or the load factors of a ``force`` study (see
    :func:`study`)."""
    Lz = s.scene.solid.size[2]
    if load.kind == "indent":
        return [float(d) for d in np.linspace(max_fraction * Lz / steps, max_fraction * Lz, steps)]
    w1, _ = linear_force(s, [1.0])
    top = (max_force / float(np.linalg.norm(load.force)) if max_force is not None
           else max_fraction * Lz / w1[0])
    return [float(a) for a in np.linspace(top / steps, top, steps)]


def _state_saver(state_path: Path):
    """``save_states(arrays)``: the converged states, saved atomically at ``state_path``."""
    def save_states(arrays: dict) -> None:
        state_path.parent.mkdir(parents=True, exist_ok=True)
        tmp = state_path.with_name(state_path.name + ".tmp.npz")
        np.savez(tmp, **arrays)
        tmp.replace(state_path)  # atomic: a run killed while saving keeps the previous states

    return save_states


def _indent_rows(s: Setup, paths: dict, depths: list[float], F_lin) -> list:
    """The rows of an ``indent`` study: per depth the linear force, and where solved the
    deformed-gap and neo-Hookean forces, the effects and the Newton solves' figures."""
    Lz = s.scene.solid.size[2]
    # the deformed-gap solve up to its first inverted depth (kept, flagged by its min J;
    # a run before the stop was introduced may hold more, in "paths" only)
    lin_def = paths["linear_deformed_gap"].steps
    bad = [i for i, st in enumerate(lin_def) if st.min_J <= INVERTED_J]
    lin_def = lin_def[:bad[0] + 1] if bad else lin_def
    F_def = [s.share * st.probe_force for st in lin_def]
    nh = paths["neo_hookean"].steps
    rows = []
    for i, d in enumerate(depths):
        row = {"depth_m": d, "depth_fraction": d / Lz, "force_linear_N": F_lin[i]}
        if i < len(F_def):
            row["force_linear_deformed_gap_N"] = F_def[i]
        if i < len(nh):
            st = nh[i]
            F_nh = s.share * st.probe_force
            row.update(force_neo_hookean_N=F_nh,
                       linear_force_error=abs(F_lin[i] - F_nh) / abs(F_nh),
                       total_effect=(F_lin[i] - F_nh) / F_nh)
            if i < len(F_def):
                # signed, over the neo-Hookean force; they add up to the total
                row.update(contact_formulation_effect=(F_lin[i] - F_def[i]) / F_nh,
                           nonlinear_effect=(F_def[i] - F_nh) / F_nh)
            row.update(
                       newton_iterations=sum(len(h) - 1 for h in st.residuals),
                       final_residual=st.residuals[-1][-1], step_cuts=st.cuts,
                       penetration_rel=st.penetration / d, min_J=st.min_J,
                       contact_nodes=st.contact_nodes, seconds=st.seconds,
                       residual_history=st.residuals)
        if i < len(F_def):
            sd = lin_def[i]
            row.update(deformed_gap_newton_iterations=sum(len(h) - 1 for h in sd.residuals),
                       deformed_gap_final_residual=sd.residuals[-1][-1],
                       deformed_gap_step_cuts=sd.cuts,
                       deformed_gap_penetration_rel=sd.penetration / d,
                       # the linear material does not resist inversion: where this is
                       # <= 0 the deformed shape its gap is measured on is not a body's
                       deformed_gap_min_J=sd.min_J)
        rows.append(row)
    return rows


def _indent_study(s: Setup, depths: list[float], doc: dict, old, states: dict, out: Path,
                  penalty: float, increment: float, shaft: bool, log, save_states):
    """The solves of an ``indent`` study (see the module docstring), written after every
    depth; returns ``(rows, linear seconds, neo-Hookean seconds, Newton failure)``."""
    scene, load = s.scene, s.load
    t1 = time.perf_counter()
    F_lin = linear_indent(s, depths)
    t_lin = time.perf_counter() - t1
    log(f"  linear reference: {t_lin:.1f} s")
    # Two Newton solves side by side, depth by depth: the neo-Hookean one and the linear
    # material with its contact (gap in the deformed shape), which separates the contact
    # formulation from the nonlinearity (the effects in the rows).
    inc = increment * s.h_contact
    paths = {"linear_deformed_gap": IndentPath(s, penalty, inc, shaft, SmallStrain(
                 scene.material.young, scene.material.poisson), log),
             "neo_hookean": IndentPath(s, penalty, inc, shaft, None, log)}
    if old is not None:
        for key, path in paths.items():
            path.restore(old["paths"][key], states.get(key), states.get(key + "_before"))
        log(f"  resumed: " + ", ".join(f"{k} at {1e3 * p.depth:g} mm" +
                                       (" (failed)" if p.failure else "")
                                       for k, p in paths.items()))

    def record(finished: bool) -> list:
        lp, nh = paths["linear_deformed_gap"], paths["neo_hookean"]
        doc.update(linear_seconds=t_lin,
                   neo_hookean_seconds=sum(st.seconds for st in nh.steps),
                   linear_deformed_gap_seconds=sum(st.seconds for st in lp.steps),
                   newton_failure=nh.failure if finished or nh.failure else "(unfinished)",
                   linear_deformed_gap_failure=lp.failure if finished or lp.failure
                   else "(unfinished)",
                   paths={k: p.record() for k, p in paths.items()})
        return _indent_rows(s, paths, depths, F_lin)

    def stop_if_inverted(path: IndentPath) -> None:
        last = path.steps[-1] if path.steps else None
        if path.failure is None and last is not None and last.min_J <= INVERTED_J:
            path.failure = (f"stopped after depth {last.depth:g} m: the linear material's deformed "
                            f"shape has inverted elements (min J = {last.min_J:.3g}), so the gap "
                            "measured on it is not a body's; the split ends here")
            log(f"  linear, deformed gap: {path.failure}")

    stop_if_inverted(paths["linear_deformed_gap"])
    for d in depths:
        if all(p.failure is not None or p.depth >= d for p in paths.values()):
            continue  # done before (resumed) or failed
        for path in paths.values():
            if path.depth < d:
                path.advance(d)
        stop_if_inverted(paths["linear_deformed_gap"])
        # write what is done so far: a long study killed midway keeps it, and can resume
        _write(doc, record(False), load, out, skelbench=None)
        arrays = {k: p.u for k, p in paths.items() if p.u is not None}
        arrays.update({k + "_before": p.before[0] for k, p in paths.items()
                       if p.before is not None and p.before[0] is not None})
        save_states(arrays)
    rows = record(True)
    return rows, t_lin, doc["neo_hookean_seconds"], doc["newton_failure"]


def _force_study(s: Setup, factors: list[float], doc: dict, old, states: dict, out: Path, log,
                 save_states):
    """The solves of a ``force`` study (a dead load; see the module docstring), written after
    every load; returns ``(rows, linear seconds, neo-Hookean seconds, Newton failure)``."""
    scene, load = s.scene, s.load
    Lz = scene.solid.size[2]
    t1 = time.perf_counter()
    w_lin, _ = linear_force(s, factors)
    t_lin = time.perf_counter() - t1
    mat = NeoHookean(scene.material.young, scene.material.poisson)
    prob = Hyperelastic(s.mesh, mat, s.fixed, f_ext=force_vector(s))
    c = centre_dof(s)
    nh, failure, u, prev = [], None, None, 0.0
    if old is not None:
        rec = old["paths"]["neo_hookean"]
        nh = [StepResult(load_factor=st["load_factor"], depth=None, u=None,
                         residuals=st["residuals"], cuts=st["cuts"], seconds=st["seconds"],
                         min_J=st["min_J"]) for st in rec["steps"]]
        failure = rec["failure"]
        if nh:
            u, prev = states["neo_hookean"], nh[-1].load_factor
        log(f"  resumed at load factor {prev:g}" + (" (failed)" if failure else ""))
    Ftot = float(np.linalg.norm(load.force))
    w_nh = list(old["paths"]["neo_hookean"]["w_m"]) if old is not None else []

    def force_rows(finished: bool) -> list:
        doc.update(linear_seconds=t_lin, neo_hookean_seconds=sum(st.seconds for st in nh),
                   newton_failure=failure if finished or failure else "(unfinished)",
                   paths={"neo_hookean": {"failure": failure, "w_m": w_nh, "steps": [
                       {"load_factor": st.load_factor, "residuals": st.residuals,
                        "cuts": st.cuts, "seconds": st.seconds, "min_J": st.min_J}
                       for st in nh]}})
        rows = []
        for i, a in enumerate(factors):
            row = {"force_N": a * Ftot, "load_factor": a, "displacement_linear_m": w_lin[i],
                   "depth_fraction_linear": w_lin[i] / Lz}
            if i < len(nh):
                st = nh[i]
                row.update(displacement_neo_hookean_m=w_nh[i],
                           linear_displacement_error=abs(w_lin[i] - w_nh[i]) / abs(w_nh[i]),
                           newton_iterations=sum(len(h) - 1 for h in st.residuals),
                           final_residual=st.residuals[-1][-1], step_cuts=st.cuts,
                           min_J=st.min_J, seconds=st.seconds, residual_history=st.residuals)
            rows.append(row)
        return rows

    for a in factors[len(nh):]:
        if failure is not None:
            break
        try:
            res = solve_path(prob, [(a, None)], u0=u, start=(prev, None), log=log)[0]
        except NewtonError as e:
            failure = f"load factor {a:g}: {e}"
            break
        u, prev = res.u, a
        res.u = res.before = None
        nh.append(res)
        w_nh.append(float(-u[c]))
        _write(doc, force_rows(False), load, out, skelbench=None)
        save_states({"neo_hookean": u})
    rows = force_rows(True)
    return rows, t_lin, doc["neo_hookean_seconds"], failure


def study(scene_path: str, load_name: str, max_fraction: float, steps: int, h_scale: float,
          out: Path, skelbench: str | None = None, log=print, penalty: float = PENALTY,
          increment: float = 1.0, shaft: bool = False, suffix: str = "",
          max_force: float | None = None, resume: bool = False,
          state_dir: Path = STATE_DIR) -> dict:
    """Run the large-deformation study of ``load_name`` (see the module docstring).

    Under ``indent`` the depths are ``max_fraction`` H / ``steps`` ... ``max_fraction`` H;
    under ``force`` the load factors scale the load until the linear centre displacement is
    ``max_fraction`` H, or its magnitude is ``max_force`` (N) if given (the same forces on every
    mesh, so that two meshes' rows compare load for load). After every depth (load) the JSON,
    CSV and figures are written and the converged states saved to ``state_dir/STEM.npz``;
    ``resume`` continues a study from them (same scene, load, mesh, parameters, else
    :class:`ResumeError`)."""
    scene = load_scene(scene_path)
    load = scene.load(load_name)
    t0 = time.perf_counter()
    s = setup(scene, load, h_scale)
    log(f"{scene.name}/{load.name}: {s.nodes} nodes, {s.elements} elements, {s.vb.N} DOFs "
        f"({'half' if s.half else 'whole'} model), mesh {s.mesh_seconds:.1f} s")
    doc = _study_doc(scene, load, s, h_scale, penalty, increment, shaft, suffix)
    params = _study_parameters(s, load, max_fraction, steps, max_force)
    doc["parameters"] = params
    old, states = _resumed(doc, out, state_dir, params) if resume else (None, {})
    if old is not None:
        doc["resumed"] = int(old.get("resumed", 0)) + 1  # how many times it was continued
    save_states = _state_saver(state_dir / f"{_stem(doc)}.npz")
    if load.kind == "indent":
        rows, t_lin, t_nh, failure = _indent_study(s, params, doc, old, states, out, penalty,
                                                   increment, shaft, log, save_states)
    else:
        rows, t_lin, t_nh, failure = _force_study(s, params, doc, old, states, out, log,
                                                  save_states)
    doc.update(linear_seconds=t_lin, neo_hookean_seconds=t_nh,
               total_seconds=time.perf_counter() - t0, newton_failure=failure)
    _write(doc, rows, load, out, skelbench)
    log(f"  neo-Hookean: {t_nh:.1f} s; linear error passes {THRESHOLD:.0%} at "
        f"{doc['depth_at_10_percent_m']} m" + (f"; Newton failed at {failure}" if failure else ""))
    return doc


def _write(doc: dict, rows: list, load, out: Path, skelbench=None) -> None:
    """Fill in the 10 % crossing and write the CSV, JSON and figures."""
    doc["steps"] = rows
    errkey = "linear_force_error" if load.kind == "indent" else "linear_displacement_error"
    good = [r for r in rows if errkey in r]
    xs = [r["depth_m"] if load.kind == "indent" else r["displacement_neo_hookean_m"] for r in good]
    doc["depth_at_10_percent_m"] = crossing([0.0] + xs, [0.0] + [r[errkey] for r in good])
    out.mkdir(parents=True, exist_ok=True)
    stem = f"{doc['scene']}_{doc['load']}{doc.get('suffix', '')}"
    _write_csv(out / f"{stem}.csv", rows)
    (out / f"{stem}.json").write_text(json.dumps(doc, indent=1))
    figure(doc, out / stem)


def _write_csv(path: Path, rows: list[dict]) -> None:
    keys = []
    for r in rows:
        for k in r:
            if k != "residual_history" and k not in keys:
                keys.append(k)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()
                        if k != "residual_history"})


#: The skelbench method configurations whose forces the figure shows.
SKELBENCH_METHODS = ("frame/corrected", "frame/paper", "frame/contact", "halfspace/hertz", "green/p1-h5mm", "green/p1-h5mm-hertz")


def skelbench_forces(binary: str, scene_path: str, load_name: str, depths, root: Path,
                     methods=SKELBENCH_METHODS, log=print) -> dict:
    """The probe force F_z (N) of skelbench's methods at the ``depths`` (m) that a scene file
    accepts (below the probe radius r: the scene schema rejects deeper ones and the methods
    reject d >= r; evaluated up to 0.99 r), by ``skelbench deform`` on a copy of the scene whose ``load_name`` has those
    depths.

    The copy lives in a temporary repository root with the scene's committed render mesh and
    volume meshes as they are (only the load's depths differ, which no mesh depends on: their
    recorded inputs stay fresh); no reference is copied, so the methods run
    without one (``frame-cal``, which trains on references, is not evaluated)."""
    import re
    import shutil
    import subprocess
    import tempfile

    scene = load_scene(scene_path)
    R = scene.probe.radius
    cap = 0.99 * R
    ok = sorted([float(d) for d in depths if d < cap * (1 - 1e-9)] + [cap])
    out = {"depths_m": ok, "methods": {}, "limit": f"the scene schema rejects depths above the "
           f"probe radius r = {R:g} m and the methods depths of r or more; evaluated up to 0.99 r"}
    text = Path(scene_path).read_text()
    pat = re.compile(r'(name\s*=\s*"' + re.escape(load_name) + r'"(?:(?!\[\[).)*?depths\s*=\s*)\[[^\]]*\]', re.S)
    new_text, n = pat.subn(lambda m: m.group(1) + "[" + ", ".join(f"{d:.9g}" for d in ok) + "]", text, count=1)
    if n != 1:
        raise ValueError(f"{scene_path}: cannot find the depths of load {load_name!r}")
    src = root / "meshes" / scene.name
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        (t / "Cargo.toml").write_text("")
        (t / "meshes" / "scenes").mkdir(parents=True)
        (t / "meshes" / "scenes" / f"{scene.name}.toml").write_text(new_text)
        dst = t / "meshes" / scene.name
        (dst / "volume").mkdir(parents=True)
        files = [src / "render_mesh.json"] + sorted((src / "volume").glob("*.json"))
        for f in files:
            # a change of depths alone leaves every input of the meshes as it was (their
            # ``scene.inputs``: geometry, render, load points), so the copies stay fresh
            shutil.copyfile(f, dst / f.relative_to(src))
        for m in methods:
            r = subprocess.run([binary, "deform", scene.name, "--load", load_name, "--method", m,
                                "--root", str(t), "--out", str(t / "out")],
                               capture_output=True, text=True)
            got = sorted((t / "out").glob(f"{scene.name}-{load_name}-*.json")) if (t / "out").exists() else []
            if r.returncode != 0 or not got:
                out["methods"][m] = {"error": (r.stderr.strip().splitlines() or ["no output"])[-1]}
                log(f"  skelbench {m}: {out['methods'][m]['error']}")
                continue
            doc = json.loads(got[-1].read_text())
            out["methods"][doc["method"]] = {"depths_m": [s["depth"] for s in doc["steps"]],
                                             "force_N": [s["force"][2] for s in doc["steps"]]}
            forces = ', '.join(f"{st['force'][2]:.4g}" for st in doc['steps'])
            log(f"  skelbench {doc['method']}: F_z {forces} N")
            for g in got:
                g.unlink()
    return out


def add_methods(json_path: Path, binary: str, root: Path, log=print) -> dict:
    """Add skelbench's method forces to a finished study (its JSON) and redraw its figure."""
    doc = json.loads(Path(json_path).read_text())
    scene_path = root / "meshes" / "scenes" / f"{doc['scene']}.toml"
    depths = [r["depth_m"] for r in doc["steps"]]
    doc["skelbench"] = skelbench_forces(binary, str(scene_path), doc["load"], depths, root, log=log)
    Path(json_path).write_text(json.dumps(doc, indent=1))
    stem = Path(json_path).with_suffix("")
    figure(doc, stem)
    with open(f"{stem}_methods.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method", "depth_m", "force_N"])
        for name, m in doc["skelbench"]["methods"].items():
            for d, F in zip(m.get("depths_m", []), m.get("force_N", [])):
                w.writerow([name, f"{d:.6g}", f"{F:.6g}"])
    return doc


def _styled(fn):
    from ..chart_style import styled

    return styled(fn)


#: The chart-style labels (crates/report/chart_style.toml) of the two reference solves.
LINEAR_STYLE, NEO_STYLE = "reference/linear", "reference/neo-hookean"
DEFORMED_GAP_STYLE = "reference/linear-deformed-gap"


def _label_and_draw_error(data, a1, a2, labels, x_mm, error_percent, error_labels) -> None:
    """Labels the left panel ``a1`` (``labels``: x, y) and draws the linear reference's error
    (``error_percent``, %) against ``x_mm`` (mm) in the right panel ``a2``, labelled
    ``error_labels`` (x, y)."""
    a1.set_xlabel(labels[0])
    a1.set_ylabel(labels[1])
    data.plot(a2, "error", "linear P2 reference", x_mm, error_percent, style_label=LINEAR_STYLE,
              x_unit="mm", y_unit="%")
    a2.set_xlabel(error_labels[0])
    a2.set_ylabel(error_labels[1])


@_styled
def draw(doc: dict):
    r"""The study's figure: force (or displacement) against depth (or force), and the linear
    reference's error in percent; returns the matplotlib figure and its
    :class:`~fem_reference.chart_style.FigureData` (every plotted point).

    With skelbench's methods the force axis is logarithmic (the frame-skeleton's paper
    configuration is orders of magnitude below the others); a zero or negative force is drawn
    at the axis floor, :math:`10^{\lfloor \log_{10} F_{min} \rfloor - 1}` with
    :math:`F_{min}` the smallest positive force, with a downward triangle."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .. import chart_style as cs

    data = cs.FigureData()
    rows = doc["steps"]
    H = doc["height"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    if doc["kind"] == "indent":
        nh = [r for r in rows if "force_neo_hookean_N" in r]
        methods = {k: m for k, m in (doc.get("skelbench") or {}).get("methods", {}).items()
                   if "force_N" in m}
        floor = None
        if methods:
            ys = [r["force_linear_N"] for r in rows] + [r["force_neo_hookean_N"] for r in nh]
            ys += [F for m in methods.values() for F in m["force_N"]]
            floor = 10.0 ** (math.floor(math.log10(min(y for y in ys if y > 0))) - 1)
            cs.log_axis(a1, "y")
        else:
            cs.linear_minor(a1)
        kw = {"x_unit": "mm", "y_unit": "N", "floor": floor}
        data.plot(a1, "force", "linear P2 reference", [1e3 * r["depth_m"] for r in rows],
                  [r["force_linear_N"] for r in rows], style_label=LINEAR_STYLE, **kw)
        data.plot(a1, "force", "neo-Hookean P2", [1e3 * r["depth_m"] for r in nh],
                  [r["force_neo_hookean_N"] for r in nh], style_label=NEO_STYLE, **kw)
        dg = [r for r in rows if "force_linear_deformed_gap_N" in r]
        if dg:
            data.plot(a1, "force", "linear P2, deformed-shape gap", [1e3 * r["depth_m"] for r in dg],
                      [r["force_linear_deformed_gap_N"] for r in dg], style_label=DEFORMED_GAP_STYLE,
                      **kw)
        for name, m in methods.items():
            data.plot(a1, "force", f"skelbench {name}", [1e3 * d for d in m["depths_m"]],
                      m["force_N"], style_label=name, linestyle="--", **kw)
        if any(r["at_floor"] for r in data.rows):
            a1.set_ylim(bottom=floor)
            cs.floor_legend_entry(a1, data, "force")
        _label_and_draw_error(data, a1, a2, ("depth d (mm)", "probe force $F_z$ (N)"),
                              [1e3 * r["depth_m"] for r in nh],
                              [100 * r["linear_force_error"] for r in nh],
                              ("depth d (mm)", r"force error $|F_{lin} - F_{nh}|\,/\,|F_{nh}|$"))
        a2.set_xlim(a1.get_xlim())
    else:
        nh = [r for r in rows if "displacement_neo_hookean_m" in r]
        kw = {"x_unit": "N", "y_unit": "mm"}
        data.plot(a1, "displacement", "linear P2 reference", [r["force_N"] for r in rows],
                  [1e3 * r["displacement_linear_m"] for r in rows], style_label=LINEAR_STYLE, **kw)
        data.plot(a1, "displacement", "neo-Hookean P2 (dead load)", [r["force_N"] for r in nh],
                  [1e3 * r["displacement_neo_hookean_m"] for r in nh], style_label=NEO_STYLE, **kw)
        cs.linear_minor(a1)
        _label_and_draw_error(data, a1, a2, ("total force |F| (N)", "centre displacement w (mm)"),
                              [1e3 * r["displacement_neo_hookean_m"] for r in nh],
                              [100 * r["linear_displacement_error"] for r in nh],
                              ("neo-Hookean centre displacement $w_{nh}$ (mm)",
                               r"displacement error $|w_{lin} - w_{nh}|\,/\,|w_{nh}|$"))
        a2.set_xlim(left=0.0)
    cs.percent_axis(a2, "y", decimals=0)
    cs.linear_minor(a2, "x")
    thr = 100 * doc["threshold"]
    cs.guide(a2, "target", y=thr, label=f"{thr:.0f} % threshold")
    top = max([thr] + [y for y in a2.get_ylim()])
    a2.set_ylim(0.0, 1.1 * top)
    x10 = doc.get("depth_at_10_percent_m")
    if x10 is not None:
        cs.guide(a2, "reference", x=1e3 * x10,
                 label=f"{thr:.0f} % crossing: {1e3 * x10:.2f} mm ({x10 / H:.1%} of H)")
    for ax in (a1, a2):
        ax.grid(alpha=0.3, which="major")
    probe = f", {doc['probe_shape']} probe" if doc.get("probe_shape") else ""
    fig.suptitle(f"{doc['scene']} / {doc['load']}{doc.get('suffix', '')}: E = {doc['young']:.3g} Pa, "
                 f"nu = {doc['poisson']}, H = {1e3 * H:.0f} mm, r = {1e3 * doc['probe_radius']:g} mm"
                 f"{probe}, {doc['dofs']} DOFs")
    fig.tight_layout()
    for ax in (a1, a2):
        cs.legend_outside(ax, "below", ncol=2)
    return fig, data


def figure(doc: dict, stem: Path) -> list[Path]:
    """The study's figure (:func:`draw`) as ``STEM.svg``, ``.png``, ``.pdf`` and the plotted
    points as ``STEM_figure.csv`` (``STEM.csv`` is the study's data)."""
    from .. import chart_style as cs

    fig, data = draw(doc)
    return cs.save(fig, Path(stem), data)


def replot(directory: Path, log=print) -> list[Path]:
    """Redraw every study of ``directory`` (its ``SCENE_LOAD*.json``) without solving."""
    out = []
    for path in sorted(Path(directory).glob("*.json")):
        doc = json.loads(path.read_text())
        if isinstance(doc, dict) and "rows" in doc and "crossing" in doc:
            from .. import chart_style as cs
            from .study_convergence import draw as draw_convergence

            fig, data = draw_convergence(doc)
            written = cs.save(fig, path.with_suffix(""), data)
            log("wrote " + ", ".join(str(p) for p in written))
            out += written
            continue
        if not isinstance(doc, dict) or "steps" not in doc or "kind" not in doc:
            continue
        written = figure(doc, path.with_suffix(""))
        log("wrote " + ", ".join(str(p) for p in written))
        out += written
    if not out:
        raise FileNotFoundError(f"{directory}: no large-deformation study (*.json) to redraw")
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m fem_reference.large_deformation",
                                description="Large-deformation (neo-Hookean) studies")
    sub = p.add_subparsers(dest="cmd", required=True)
    q = sub.add_parser("study", help="force against depth, linear P2 and neo-Hookean")
    q.add_argument("scene")
    q.add_argument("--load", required=True)
    q.add_argument("--max-depth-fraction", type=float, default=0.3,
                   help="largest depth as a fraction of the solid's height (default 0.3)")
    q.add_argument("--steps", type=int, default=12, help="number of depths (default 12)")
    q.add_argument("--h-scale", type=float, default=2.0,
                   help="element sizes relative to the finest reference level (default 2)")
    q.add_argument("--out", default="reports/large_deformation")
    q.add_argument("--penalty", type=float, default=PENALTY,
                   help=f"dimensionless contact penalty kappa (k = kappa E h_c; default {PENALTY:g})")
    q.add_argument("--skelbench", default=None, help="skelbench binary: add its methods' forces")
    q.add_argument("--increment", type=float, default=1.0,
                   help="largest depth increment per load step, in contact-zone element sizes "
                        "(default 1)")
    q.add_argument("--shaft", action="store_true",
                   help="neo-Hookean probe: the sphere with a vertical cylinder of its radius above "
                        "its centre (a ball-ended probe; differs from the sphere only past d = r)")
    q.add_argument("--suffix", default="",
                   help="appended to the output files' stem SCENE_LOAD (default none)")
    q.add_argument("--max-force", type=float, default=None,
                   help="force load: the largest total force (N) instead of the linear centre "
                        "displacement of --max-depth-fraction H (the same forces on every mesh)")
    q.add_argument("--resume", action="store_true",
                   help="continue a study stopped midway from its JSON in --out and its saved "
                        f"states in --state-dir (refused if either is missing or was another study)")
    q.add_argument("--state-dir", default=str(STATE_DIR),
                   help=f"where the converged states are saved after every depth (default {STATE_DIR})")
    q3 = sub.add_parser("replot", help="redraw the figures of the studies in a folder from their "
                                       "JSON (SVG, PNG, PDF and STEM_figure.csv), without solving")
    q3.add_argument("folder")
    q2 = sub.add_parser("methods", help="add skelbench's method forces to a finished study")
    q2.add_argument("study_json")
    q2.add_argument("--skelbench", required=True, help="the skelbench binary")
    q2.add_argument("--root", default=".", help="repository root (default .)")
    q4 = sub.add_parser("convergence", help="the mesh error of a study's differences, from the "
                                            "same study on two or three meshes (grid convergence index)")
    q4.add_argument("study_json", nargs="+", help="the study's JSON on each mesh")
    q4.add_argument("--out", default="reports/large_deformation")
    a = p.parse_args(argv)
    if a.cmd == "convergence":
        from .study_convergence import ConvergenceError, main as convergence_main

        try:
            return convergence_main(a.study_json, a.out)
        except ConvergenceError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
    if a.cmd == "replot":
        from ..chart_style import replot_command

        return replot_command(replot, a.folder)
    if a.cmd == "methods":
        add_methods(Path(a.study_json), a.skelbench, Path(a.root))
        return 0
    try:
        doc = study(a.scene, a.load, a.max_depth_fraction, a.steps, a.h_scale, Path(a.out),
                    penalty=a.penalty, increment=a.increment, shaft=a.shaft, suffix=a.suffix,
                    max_force=a.max_force, resume=a.resume, state_dir=Path(a.state_dir))
    except ResumeError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if a.skelbench:
        stem = Path(a.out) / f"{doc['scene']}_{doc['load']}{a.suffix}.json"
        add_methods(stem, a.skelbench, Path("."))
    return 0

