"""``python -m fem_reference``: generate, check and report the reference results.

Exit status: 0 success; 1 a job failed or a result is stale/missing (``status``); 2 bad input
(a scene file that does not validate, an unknown option, a result file that records another case
than the one it is read for: ``reference/identity.py``, refused before any job runs).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .executor import open_executor
from .reference.identity import IdentityError, check_reference, check_render_mesh, check_volume_mesh
from .inputs import OldFormat
from .scene import SceneError, load_scene

if TYPE_CHECKING:
    from .reference.pipeline import Settings


def _root_of(scene_path: Path, override: str | None) -> Path:
    if override:
        return Path(override).resolve()
    p = scene_path.resolve()
    if p.parent.name == "scenes" and p.parent.parent.name == "meshes":
        return p.parent.parent.parent
    return Path.cwd().resolve()


def _default_scenes(root: Path) -> list[Path]:
    return sorted((root / "meshes" / "scenes").glob("*.toml"))


def _scene_paths(args) -> list[str]:
    """The scene files named on the command line, else those of the repository
    (``--root``, default the working directory)."""
    root_hint = Path(args.root).resolve() if args.root else Path.cwd()
    return args.scenes or [str(p) for p in _default_scenes(root_hint)]


def _load_all(paths: list[str]):
    scenes = []
    for p in paths:
        try:
            scenes.append(load_scene(p))
        except SceneError as e:
            print(f"error: {e}", file=sys.stderr)
            raise SystemExit(2)
        except OSError as e:
            print(f"error: {p}: {e.strerror}", file=sys.stderr)
            raise SystemExit(2)
    return scenes


class _Progress:
    """One line per finished job on stderr, with elapsed time and a rough ETA."""

    def __init__(self, total: int):
        self.total, self.done, self.t0 = total, 0, time.perf_counter()
        self.tty = sys.stderr.isatty()

    def step(self, what: str, ok: bool = True):
        self.done += 1
        el = time.perf_counter() - self.t0
        eta = el / self.done * (self.total - self.done)
        bar = ""
        if self.tty:
            n = int(30 * self.done / self.total)
            bar = "[" + "#" * n + "." * (30 - n) + "] "
        status = "done" if ok else "FAILED"
        print(f"{bar}{self.done}/{self.total} {what} {status} ({el:.0f} s elapsed, ~{eta:.0f} s left)",
              file=sys.stderr, flush=True)


def _cached_fresh(check) -> bool:
    """Whether a cached file is fresh: ``check()`` reads it and compares it with the case it is
    read for (``None``: it matches). A file that cannot be read is not fresh; one of another case
    (``IdentityError``) or of an old format (``OldFormat``) raises, for :func:`_refused`."""
    try:
        return check() is None
    except (IdentityError, OldFormat):
        raise
    except (ValueError, KeyError, TypeError, RecursionError, OSError):
        return False


def _refused(e: IdentityError | OldFormat, identity_fix: str, format_fix: str) -> int:
    """Prints the one line that refuses a cached file of another case (``IdentityError``: delete
    it, or ``--force`` to IDENTITY_FIX it) or of an old format (``OldFormat``: ``--force`` to
    FORMAT_FIX it); returns the exit status 2."""
    if isinstance(e, IdentityError):
        print(f"error: {e} (delete it, or rerun with --force to {identity_fix} it)", file=sys.stderr)
    else:
        print(f"error: {e} (or rerun with --force to {format_fix} it)", file=sys.stderr)
    return 2


# -- run: plan, execute, combine ------------------------------------------------------------------


@dataclass
class RunPlan:
    """What a ``run`` does, decided before any job starts (:func:`plan_run`)."""

    scenes: list  # every scene of the run, in the order given
    roots: dict  # scene name -> its repository root
    only: set  # the load cases of ``--load`` (empty: all)
    kept: set  # (scene name, load name) of the references kept as they are
    need: list  # the scenes whose render mesh is (re)generated
    todo: list  # (scene, load, h_scale) of the levels to solve
    jobs: int  # parallel jobs
    settings: Settings  # of the pipeline, read from the environment once, when the run is planned


@dataclass
class RunOutcome:
    """What the jobs of a run left (:func:`execute_run`)."""

    failures: list = field(default_factory=list)  # one message per failed job
    bad_scenes: set = field(default_factory=set)  # the scenes whose render mesh failed


def _share_cores(jobs: int) -> None:
    """Each worker's MKL (the Cholesky solver) and OpenMP get an equal share of the cores."""
    share = str(max(1, multiprocessing.cpu_count() // jobs))
    for var in ("MKL_NUM_THREADS", "OMP_NUM_THREADS"):
        os.environ.setdefault(var, share)


def _render_fresh(s, root: Path, force: bool) -> bool:
    """Whether the render mesh of ``s`` under ``root`` is kept; raises for one of another case
    or of an old format (:func:`_cached_fresh`)."""
    from .reference.pipeline import paths_of, read_render_mesh

    rp = paths_of(s, root)["render"]
    return (rp.exists() and not force
            and _cached_fresh(lambda: check_render_mesh(read_render_mesh(rp), rp, s)))


def _reference_fresh(s, load, root: Path, force: bool, need: list) -> bool:
    """Whether the reference of ``load`` is kept as it is: its inputs (inputs.REFERENCE_INPUTS
    and the render mesh) are unchanged; a material change recomputes every reference of the
    scene, a changed depth only that load's."""
    from .reference.pipeline import paths_of, read_render_mesh

    if force or s in need:
        return False
    p = paths_of(s, root)["reference"] / f"{load.name}.json"
    if not p.exists():
        return False

    def check():
        render = read_render_mesh(paths_of(s, root)["render"])
        return check_reference(json.loads(p.read_bytes()), p, s, load, root, render)

    return _cached_fresh(check)


def _level_usable(s, load, h: float, root: Path, force: bool, need: list, settings) -> bool:
    """Whether a cached level counts: it is the level of this case and was probed on the render
    mesh now on disk (one that is about to be regenerated, or was regenerated since,
    invalidates it)."""
    from .reference.pipeline import cache_path, cached_level_usable, paths_of, read_render_mesh

    if force or s in need:
        return False
    try:
        current = read_render_mesh(paths_of(s, root)["render"])["_sha256"]
    except (ValueError, KeyError, TypeError, RecursionError, OSError):
        return False
    return cached_level_usable(cache_path(s, load, h, root, settings), current, s, load, h)


def plan_run(args) -> RunPlan:
    """The scenes, load cases and levels that ``run`` solves, and the render meshes it
    regenerates. Everything the run reads from earlier runs is checked here, before any job
    starts: a render mesh, reference or cached level that records another case is refused
    (``SystemExit(2)``), a stale one recomputed."""
    from .reference.pipeline import LEVELS, Settings

    paths = args.scenes or None
    root_hint = Path(args.root).resolve() if args.root else Path.cwd()
    if paths is None:
        paths = [str(p) for p in _default_scenes(root_hint)]
        if not paths:
            print(f"error: no scene files in {root_hint / 'meshes' / 'scenes'}", file=sys.stderr)
            raise SystemExit(2)
    scenes = _load_all(paths)
    roots = {s.name: _root_of(s.path, args.root) for s in scenes}
    only = set(args.load or [])
    unknown = only - {l.name for s in scenes for l in s.loads}
    if unknown:
        print(f"error: --load {', '.join(sorted(unknown))}: no such load case in the given scenes",
              file=sys.stderr)
        raise SystemExit(2)
    levels = LEVELS[len(LEVELS) - args.levels:]
    jobs = args.jobs or max(1, multiprocessing.cpu_count())
    _share_cores(jobs)
    settings = Settings.from_env()

    need = []
    for s in scenes:
        try:
            fresh = _render_fresh(s, roots[s.name], args.force)
        except (IdentityError, OldFormat) as e:
            raise SystemExit(_refused(e, "overwrite", "recompute"))
        if not fresh:
            need.append(s)

    plan, kept = [], set()
    try:
        for s in scenes:
            for load in s.loads:
                if only and load.name not in only:
                    continue
                if _reference_fresh(s, load, roots[s.name], args.force, need):
                    kept.add((s.name, load.name))
                    continue
                for h in levels:
                    plan.append((s, load, h))
    except (IdentityError, OldFormat) as e:
        raise SystemExit(_refused(e, "recompute", "recompute"))
    # said once every reference was read: a refused one is then the run's only line
    for s in scenes:
        for load in s.loads:
            if (s.name, load.name) in kept:
                print(f"{s.name}/{load.name}: reference fresh, kept", file=sys.stderr)

    try:
        todo = [(s, l, h) for (s, l, h) in plan
                if not _level_usable(s, l, h, roots[s.name], args.force, need, settings)]
    except IdentityError as e:
        print(f"error: {e} (delete it, or rerun with --force to recompute it)", file=sys.stderr)
        raise SystemExit(2)
    return RunPlan(scenes=scenes, roots=roots, only=only, kept=kept, need=need, todo=todo,
                   jobs=jobs, settings=settings)


def _run_renders(pool, plan: RunPlan, progress: _Progress, outcome: RunOutcome) -> None:
    """The render-mesh jobs of ``plan``; a scene whose render mesh fails is left out after."""
    futs = {pool.render(str(s.path), str(plan.roots[s.name])): s for s in plan.need}
    for f in pool.as_completed(futs):
        s = futs[f]
        try:
            f.result()
            progress.step(f"{s.name} render mesh")
        except Exception as e:  # noqa: BLE001 - reported, the run goes on
            outcome.bad_scenes.add(s.name)
            outcome.failures.append(f"{s.name}: render mesh: {e}")
            progress.step(f"{s.name} render mesh", ok=False)


def _run_solves(pool, plan: RunPlan, progress: _Progress, outcome: RunOutcome, args) -> None:
    """The level jobs of ``plan`` (every planned level's cache file removed first), finest
    (slowest) first for load balance; those of a scene whose render mesh failed are not run."""
    from .reference.pipeline import LEVELS, cache_path

    for (s, l, h) in plan.todo:
        cache_path(s, l, h, plan.roots[s.name], plan.settings).unlink(missing_ok=True)
    todo = [t for t in plan.todo if t[0].name not in outcome.bad_scenes]
    todo.sort(key=lambda t: t[2])
    futs = {pool.solve(str(s.path), l.name, h, str(plan.roots[s.name]),
                       (h == LEVELS[-1]) and not args.no_vtu): (s, l, h)
            for (s, l, h) in todo}
    for f in pool.as_completed(futs):
        s, l, h = futs[f]
        try:
            f.result()
            progress.step(f"{s.name}/{l.name} h_scale={h:.3g}")
        except Exception as e:  # noqa: BLE001
            outcome.failures.append(f"{s.name}/{l.name} h_scale={h:.3g}: {type(e).__name__}: {e}")
            if args.verbose:
                traceback.print_exception(e)
            progress.step(f"{s.name}/{l.name} h_scale={h:.3g}", ok=False)


def execute_run(plan: RunPlan, args) -> RunOutcome:
    """Run the planned jobs on the executor of ``args`` (a local pool, or ``--scheduler``):
    1. the render meshes, 2. the levels. A job that fails is reported in the outcome and the
    run goes on; an unreachable scheduler is ``SystemExit(2)``."""
    try:
        executor = open_executor(plan.jobs, args.scheduler, timeout=args.scheduler_timeout)
    except (OSError, TimeoutError) as e:
        print(f"error: --scheduler {args.scheduler}: cannot reach the Dask scheduler "
              f"({type(e).__name__}: {e})", file=sys.stderr)
        raise SystemExit(2)
    outcome = RunOutcome()
    with executor as pool:
        progress = _Progress(len(plan.need) + len(plan.todo))
        if args.scheduler:
            print(f"{len(plan.need) + len(plan.todo)} jobs on the Dask scheduler {args.scheduler}",
                  file=sys.stderr)
        _run_renders(pool, plan, progress, outcome)
        _run_solves(pool, plan, progress, outcome, args)
    return outcome


def _result_line(name: str, doc: dict) -> str:
    """The one line that sums up a written reference ``doc`` of the load case ``name``."""
    last = doc["steps"][-1]
    est = doc["error_estimate"]["steps"][-1]
    force = f", force {last['force'][2]:.4g} N (est. {100 * est['force_rel']:.2f}%)" \
        if est["force_rel"] is not None else ""
    return (f"{name}: {doc['provenance']['dofs']} DOFs, "
            f"{doc['provenance']['solve_seconds']:.1f} s, peak "
            f"{1e3 * last['peak_displacement']:.4g} mm (est. error "
            f"{100 * est['displacement_rel']:.2f}% of peak){force}")


def combine_run(plan: RunPlan, outcome: RunOutcome) -> int:
    """3. Combine the levels of every complete load case into its reference file, and print a
    line per load case and the failures; the run's exit status (2 a level of another case, 1 a
    failure, else 0)."""
    from .reference.pipeline import LEVELS, cache_path, combine

    failures = outcome.failures
    identity_failures = 0
    for s in plan.scenes:
        if s.name in outcome.bad_scenes:
            continue
        root = plan.roots[s.name]
        for load in s.loads:
            if (plan.only and load.name not in plan.only) or (s.name, load.name) in plan.kept:
                continue
            files = [cache_path(s, load, h, root, plan.settings) for h in LEVELS]
            if not all(p.exists() for p in files):
                have = sum(p.exists() for p in files)
                print(f"{s.name}/{load.name}: {have} of {len(files)} levels cached, no result "
                      f"written (a run without --levels computes the others)", file=sys.stderr)
                continue
            try:
                out = combine(s, load, files, root)
            except IdentityError as e:
                failures.append(str(e))
                identity_failures += 1
                continue
            except Exception as e:  # noqa: BLE001 - reported, the other load cases go on
                failures.append(f"{s.name}/{load.name}: combining the levels: {type(e).__name__}: {e}")
                continue
            print(_result_line(f"{s.name}/{load.name}", json.loads(out.read_text())))
    for msg in failures:
        print(f"error: {msg}", file=sys.stderr)
    return 2 if identity_failures else 1 if failures else 0


def cmd_run(args) -> int:
    """``run``: :func:`plan_run`, :func:`execute_run`, :func:`combine_run`."""
    plan = plan_run(args)
    return combine_run(plan, execute_run(plan, args))


def cmd_check(args) -> int:
    scenes = _load_all(args.scenes)
    for s in scenes:
        print(f"ok {s.name} ({len(s.solid.holes)} holes, {len(s.loads)} loads)")
    return 0


def _reason(e: BaseException) -> str:
    """A reader's exception as the one-line ``(Type: what)`` of the messages."""
    what = f"no {e}" if isinstance(e, KeyError) else (str(e).splitlines() or [""])[0][:200]
    return f"{type(e).__name__}: {what}"


def _current_render(scene, root: Path):
    """The render mesh of ``scene`` now on disk, checked to be ``scene``'s (``None`` if there is
    none; :class:`IdentityError` if it records another scene; ``ValueError`` if unreadable). A
    stale render mesh is returned as it is: the references compare their own hash with it."""
    from .reference.pipeline import paths_of, read_render_mesh

    rp = paths_of(scene, root)["render"]
    if not rp.exists():
        return None
    try:
        doc = read_render_mesh(rp)
    except OldFormat:
        raise
    except (KeyError, TypeError, OSError, RecursionError) as e:
        raise ValueError(f"{os.path.relpath(rp)}: not a readable render mesh ({_reason(e)})") from None
    except ValueError as e:
        raise ValueError(f"{os.path.relpath(rp)}: not a readable render mesh ({_reason(e)})") from None
    check_render_mesh(doc, rp, scene)
    return doc


def _reference_state(scene, load, root: Path, render) -> tuple[str, dict | None]:
    """``("fresh" | "stale: why" | "missing", doc)`` of the reference of ``load``; raises
    :class:`IdentityError` for a file of another case and ``ValueError`` for an unreadable one."""
    from .reference.pipeline import paths_of

    p = paths_of(scene, root)["reference"] / f"{load.name}.json"
    if not p.exists():
        return "missing", None
    try:
        doc = json.loads(p.read_bytes())
        stale = check_reference(doc, p, scene, load, root, render)
    except (IdentityError, OldFormat):
        raise
    except (ValueError, KeyError, TypeError, OSError, RecursionError) as e:
        raise ValueError(f"{os.path.relpath(p)}: not a readable reference result ({_reason(e)})") from None
    return ("fresh" if stale is None else f"stale: {stale}"), doc


def _scene_renders(args):
    """Load every scene of :func:`_scene_paths` now (exit 2 if one cannot be read), and return
    an iterator of ``(scene, root, render, error)`` per scene, read in turn: its repository
    root, its render mesh as :func:`_current_render` reads it, and the :class:`IdentityError`
    or ``ValueError`` (``render`` None) where that fails."""
    def renders(scenes):
        for s in scenes:
            root = _root_of(s.path, args.root)
            try:
                render, err = _current_render(s, root), None
            except (IdentityError, ValueError) as e:
                render, err = None, e
            yield s, root, render, err

    return renders(_load_all(_scene_paths(args)))


def cmd_status(args) -> int:
    """One line per load case (fresh, stale or missing) and per volume mesh; a file that records
    another case than the one it is read for, or cannot be read, is an error (exit 2)."""
    from .reference.identity import volume_size_of
    from .reference.pipeline import paths_of, regenerate_command

    bad = unreadable = 0
    for s, root, render, err in _scene_renders(args):
        if err is not None:
            print(f"error: {err}", file=sys.stderr)
            unreadable += 1
            continue
        for load in s.loads:
            try:
                state, _ = _reference_state(s, load, root, render)
            except (IdentityError, ValueError) as e:
                print(f"error: {e}", file=sys.stderr)
                unreadable += 1
                continue
            if state != "fresh":
                bad += 1
                state += f" (regenerate: {regenerate_command(s, root)})"
            print(f"{s.name}/{load.name}: {state}")
        for vp in sorted((paths_of(s, root)["dir"] / "volume").glob("*.json")):
            if volume_size_of(vp) is None:
                continue
            try:
                stale = check_volume_mesh(json.loads(vp.read_bytes()), vp, s)
            except (IdentityError, OldFormat) as e:
                print(f"error: {e}", file=sys.stderr)
                unreadable += 1
                continue
            except (ValueError, KeyError, TypeError, OSError, RecursionError) as e:
                print(f"error: {os.path.relpath(vp)}: not a readable volume mesh ({_reason(e)})",
                      file=sys.stderr)
                unreadable += 1
                continue
            state = "fresh"
            if stale:
                bad += 1
                cmd = regenerate_command(s, root).replace(" run ", " volume ", 1)
                state = f"stale: {stale} (regenerate: {cmd})"
            print(f"{s.name}/volume/{vp.name}: {state}")
    return 2 if unreadable else 1 if bad else 0


def cmd_report(args) -> int:
    """Markdown table of the committed references: size, cost, peak and error estimate."""
    scenes = _scene_renders(args)
    print("| scene | load | nodes | DOFs | model | solve (s) | step | peak (mm) | force (N) "
          "| est. error, max (% of peak) | est. error, RMS (%) | est. force error (%) | observed order |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    missing = unreadable = stale = 0
    for s, root, render, err in scenes:
        if err is not None:
            print(f"error: {err}", file=sys.stderr)
            unreadable += 1
            continue
        for load in s.loads:
            p = root / "meshes" / s.name / "reference" / f"{load.name}.json"
            try:
                state, doc = _reference_state(s, load, root, render)
                if state == "missing":
                    missing += 1
                    continue
                if state != "fresh":
                    print(f"error: {os.path.relpath(p)}: {state}", file=sys.stderr)
                    stale += 1
                    continue
                rows = _report_rows(s.name, load.name, doc)
            except (IdentityError, ValueError) as e:
                print(f"error: {e}", file=sys.stderr)
                unreadable += 1
                continue
            except (KeyError, TypeError, IndexError, OSError, RecursionError) as e:
                print(f"error: {os.path.relpath(p)}: not a readable reference result "
                      f"({_reason(e)})", file=sys.stderr)
                unreadable += 1
                continue
            print("\n".join(rows))
    if missing:
        print(f"({missing} load cases have no reference yet)", file=sys.stderr)
    return 2 if unreadable else 1 if missing or stale else 0


def _report_rows(scene: str, load: str, doc) -> list[str]:
    prov = doc["provenance"]
    rows = []
    for k, (step, est) in enumerate(zip(doc["steps"], doc["error_estimate"]["steps"])):
        what = "force" if step["depth"] is None else f"d = {1e3 * step['depth']:g} mm"
        fe = "" if est["force_rel"] is None else f"{100 * est['force_rel']:.2f}"
        order = "-" if est["observed_order"] is None else f"{est['observed_order']:.2f}"
        head = (f"| {scene} | {load} | {prov['nodes']} | {prov['dofs']} | "
                f"{'half' if prov['half_model'] else 'full'} | {prov['solve_seconds']:.1f} |"
                if k == 0 else "| | | | | | |")
        rows.append(f"{head} {what} | {1e3 * step['peak_displacement']:.4f} | "
                    f"{step['force'][2]:.4g} | {100 * est['displacement_rel']:.2f} | "
                    f"{100 * est['displacement_rms_rel']:.3f} | {fe} | {order} |")
    return rows


def cmd_volume(args) -> int:
    """Write the load-independent linear tetrahedral meshes the Rust baselines read; a mesh
    whose geometry input is unchanged is kept (``--force`` rewrites it)."""
    from .reference.identity import volume_size_of
    from .reference.pipeline import paths_of
    from .reference.volume_export import DEFAULT_SIZES, write_volume_meshes

    sizes = tuple(args.size) if args.size else None
    for s in _load_all(_scene_paths(args)):
        root = _root_of(s.path, args.root)
        want, kept = [], []
        for h in sizes or DEFAULT_SIZES:
            vp = paths_of(s, root)["dir"] / "volume" / f"h{h * 1e3:g}mm.json"
            try:
                fresh = (vp.exists() and not args.force and volume_size_of(vp) is not None
                         and _cached_fresh(lambda: check_volume_mesh(json.loads(vp.read_bytes()), vp, s)))
            except (IdentityError, OldFormat) as e:
                return _refused(e, "overwrite", "rewrite")
            (kept if fresh else want).append(h)
        if kept:
            print(f"{s.name}: {len(kept)} volume meshes fresh, kept", flush=True)
        if not want:
            continue
        t0 = time.perf_counter()
        written = write_volume_meshes(s, root, sizes=tuple(want))
        print(f"{s.name}: {len(written)} meshes in {time.perf_counter() - t0:.1f} s "
              f"({', '.join(p.name for p in written)})", flush=True)
    return 0


def _positive_size(text: str) -> float:
    v = float(text)
    if not (v > 0 and v < float("inf")):
        raise argparse.ArgumentTypeError(f"--size {text}: must be a positive length in m")
    return v


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m fem_reference",
        description="Finite-element reference results for skelbench scenes (gmsh + scikit-fem).",
        epilog="Exit status: 0 success; 1 a job failed, or a result is stale or missing; 2 bad input.")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="mesh and solve scenes; write render meshes and reference results")
    r.add_argument("scenes", nargs="*", help="scene files (default: meshes/scenes/*.toml)")
    r.add_argument("--jobs", type=int, default=0, help="parallel jobs (default: number of cores)")
    r.add_argument("--load", action="append", help="only this load case (repeatable)")
    r.add_argument("--root", help="repository root (default: from the scene path)")
    r.add_argument("--force", action="store_true", help="recompute even where cached results exist")
    r.add_argument("--no-vtu", action="store_true", help="do not write the volume solution files")
    r.add_argument("-v", "--verbose", action="store_true", help="print tracebacks of failed jobs")
    r.add_argument("--levels", type=int, choices=range(1, 4), default=3, metavar="N",
                   help="solve only the N finest refinement levels (default 3, all; 1: the "
                        "committed resolution alone, e.g. to time it); a load case's result is "
                        "written once all three levels are cached")
    r.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run the jobs on this Dask scheduler instead of a local process pool "
                        "(results land locally, as from the pool; see fem_reference/README.md)")
    r.add_argument("--scheduler-timeout", type=float, default=30.0, metavar="SECONDS",
                   help="how long to wait for the Dask scheduler (default: 30)")
    r.set_defaults(func=cmd_run)
    c = sub.add_parser("check", help="validate scene files")
    c.add_argument("scenes", nargs="+")
    c.set_defaults(func=cmd_check)
    s = sub.add_parser("status", help="report fresh, stale and missing reference results")
    s.add_argument("scenes", nargs="*")
    s.add_argument("--root")
    s.set_defaults(func=cmd_status)
    rp = sub.add_parser("report", help="Markdown table of the committed reference results")
    rp.add_argument("scenes", nargs="*")
    rp.add_argument("--root")
    rp.set_defaults(func=cmd_report)
    vm = sub.add_parser("volume", help="write linear tetrahedral meshes for the Rust baselines "
                                       "(meshes/NAME/volume/h*mm.json)")
    vm.add_argument("scenes", nargs="*")
    vm.add_argument("--size", type=_positive_size, action="append",
                    help="element size in m (repeatable; default 0.010, 0.007, 0.005, 0.0035)")
    vm.add_argument("--force", action="store_true", help="rewrite meshes whose geometry is unchanged")
    vm.add_argument("--root")
    vm.set_defaults(func=cmd_volume)
    try:
        args = ap.parse_args(argv)
    except SystemExit as e:
        return 2 if e.code else 0
    try:
        return args.func(args)
    except SystemExit as e:
        return int(e.code or 0)
    except KeyboardInterrupt:
        print("interrupted; finished jobs are cached and a rerun resumes from them", file=sys.stderr)
        return 130
