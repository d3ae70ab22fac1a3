"""Where the reference jobs run: a local process pool (default) or a Dask cluster.

Every job of ``python -m fem_reference run`` (a render mesh, or one load case at one refinement
level) is independent. :func:`open_executor` gives the run one interface over two engines:

- **local** (no scheduler address): a :class:`concurrent.futures.ProcessPoolExecutor` of
  ``jobs`` spawned processes, each reading and writing the repository directly. The workers die
  with their client (:func:`_watch_parent`): a client killed with SIGKILL leaves no worker
  solving on, and no worker renames a result into place after its client is gone
  (``atomic.replace``), so the cache holds only levels finished while the client lived and a
  rerun resumes from them;
- **Dask** (``--scheduler tcp://HOST:PORT``): a ``dask.distributed`` client of that scheduler.
  Workers need ``fem_reference`` and its pinned requirements installed, but *not* the
  repository: a job ships its inputs (the scene file's bytes, and the render mesh's for a solve)
  and returns its outputs as bytes, which the client writes with the same atomic writes as a
  local run (:mod:`fem_reference.atomic`), at the same paths. A job that raises is retried
  ``retries`` times on any worker, then reported as failed; the run goes on, and a rerun
  resumes from the cached levels already written.

Both engines return ``concurrent.futures``-like futures (``result()``), completed in any order
by :meth:`Executor.as_completed`.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import tempfile
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from .atomic import atomic_write_bytes

#: How often a failed job is retried on a Dask cluster before it counts as failed.
DASK_RETRIES = 1
#: How often (s) a local pool worker checks that its client is alive (the portable watchdog;
#: on Linux the kernel also kills the worker at once when the client dies, PR_SET_PDEATHSIG).
WATCH_SECONDS = 0.25
#: ``prctl`` option of Linux: the signal a process gets when its parent dies.
_PR_SET_PDEATHSIG = 1


def _watch_parent(parent: int) -> None:
    """Initializer of every local pool worker: tie the worker's life to its client ``parent``.

    - on Linux, ``prctl(PR_SET_PDEATHSIG, SIGKILL)``: the kernel kills the worker the moment the
      client dies, even in the middle of a long computation that holds the GIL;
    - everywhere, a daemon thread compares ``os.getppid()`` with ``parent`` every
      :data:`WATCH_SECONDS` and ends the worker (``os._exit``) once the client is gone (a dead
      client's children are re-parented);
    - ``atomic.PARENT_PID`` makes every atomic write of the worker check the client before its
      rename, so that no result file lands after the client died.

    A client that died before this ran (the worker already re-parented) ends the worker here.
    """
    from . import atomic

    atomic.PARENT_PID = parent
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the watchdog remains
            pass
    if os.getppid() != parent:
        os._exit(1)

    def watch():
        while True:
            time.sleep(WATCH_SECONDS)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="fem_reference-client-watchdog", daemon=True).start()


class Executor:
    """Submit the run's jobs; see the module docstring."""

    def __init__(self, kind: str, engine, retries: int = 0):
        self.kind = kind  # "local" or "dask"
        self._engine = engine
        self._retries = retries
        self._submitted = 0

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        """Shut the local pool down (waiting for its jobs), or disconnect from the scheduler
        (the cluster stays up)."""
        if self.kind == "local":
            self._engine.shutdown(wait=True, cancel_futures=True)
        else:
            self._engine.close()

    def render(self, scene_path: str, root: str):
        """Submit the render-mesh job of a scene; the future's result is the written path."""
        from . import cli

        if self.kind == "local":
            return self._engine.submit(cli._render_worker, scene_path, root)
        fut = self._engine.submit(_render_remote, Path(scene_path).name, Path(scene_path).read_bytes(),
                                  pure=False, retries=self._retries)
        return _Landing(fut, Path(root), self._engine)

    def solve(self, scene_path: str, load: str, h: float, root: str, vtu: bool):
        """Submit one load case at one level; the future's result is the cached file's path."""
        from . import cli

        if self.kind == "local":
            return self._engine.submit(cli._solve_worker, scene_path, load, h, root, vtu)
        from .scene import load_scene
        from .pipeline import paths_of

        scene = load_scene(Path(scene_path))
        render = paths_of(scene, Path(root))["render"].read_bytes()
        # Dask runs ready tasks by priority, not in submission order: keep the caller's order
        # (the run submits the finest, slowest levels first, for load balance)
        self._submitted += 1
        fut = self._engine.submit(_solve_remote, Path(scene_path).name, Path(scene_path).read_bytes(),
                                  render, load, h, vtu, pure=False, retries=self._retries,
                                  priority=-self._submitted)
        return _Landing(fut, Path(root), self._engine)

    def as_completed(self, futures):
        """Yield the futures (keys of a dict, or any iterable) as they complete."""
        futures = list(futures)
        if self.kind == "local":
            yield from as_completed(futures)
            return
        from distributed import as_completed as dask_completed

        by_key = {f.inner.key: f for f in futures}
        for inner in dask_completed([f.inner for f in futures]):
            yield by_key[inner.key]


class _Landing:
    """A Dask future whose result (relative path -> bytes) is written under ``root`` on
    ``result()``, atomically, and whose value is then the path of its main file."""

    def __init__(self, inner, root: Path, client):
        self.inner, self._root, self._client = inner, root, client
        self._path = None

    def result(self):
        if self._path is None:
            files = self.inner.result()
            for rel, data in files.items():
                atomic_write_bytes(self._root / rel, data)
            self._path = self._root / next(iter(files))
        return self._path

    def __hash__(self):
        return id(self)


def open_executor(jobs: int, scheduler: str | None = None, retries: int = DASK_RETRIES,
                  timeout: float = 30.0) -> Executor:
    """The run's :class:`Executor` (a context manager): a local pool of ``jobs`` spawned
    processes, or a client of the Dask scheduler at ``scheduler`` (``tcp://HOST:PORT``),
    connected within ``timeout`` seconds or ``OSError`` / ``TimeoutError``."""
    if scheduler is None:
        ctx = multiprocessing.get_context("spawn")
        return Executor("local", ProcessPoolExecutor(max_workers=jobs, mp_context=ctx,
                                                     initializer=_watch_parent,
                                                     initargs=(os.getpid(),)))
    try:
        from distributed import Client
    except ImportError as e:  # pragma: no cover - distributed is pinned in requirements.txt
        raise OSError("--scheduler needs dask.distributed (pip install -r "
                      "fem_reference/requirements.txt)") from e
    return Executor("dask", Client(scheduler, timeout=f"{timeout}s"), retries)


# ---------------------------------------------------------------------------------------------
# the jobs as a Dask worker runs them: in a private scratch root, inputs and outputs as bytes


def _scratch(scene_name: str, scene_bytes: bytes, render: bytes | None):
    """A temporary repository root holding the scene file (and its render mesh)."""
    tmp = tempfile.TemporaryDirectory(prefix="fem_reference-")
    root = Path(tmp.name)
    scene_file = root / "meshes" / "scenes" / scene_name
    scene_file.parent.mkdir(parents=True)
    scene_file.write_bytes(scene_bytes)
    if render is not None:
        from .scene import load_scene
        from .pipeline import paths_of

        rp = paths_of(load_scene(scene_file), root)["render"]
        rp.parent.mkdir(parents=True, exist_ok=True)
        rp.write_bytes(render)
    return tmp, root, scene_file


def _render_remote(scene_name: str, scene_bytes: bytes) -> dict:
    from .pipeline import write_render_mesh
    from .scene import load_scene

    tmp, root, scene_file = _scratch(scene_name, scene_bytes, None)
    with tmp:
        path = write_render_mesh(load_scene(scene_file), root)
        return {os.path.relpath(path, root): path.read_bytes()}


def _solve_remote(scene_name: str, scene_bytes: bytes, render: bytes, load_name: str,
                  h: float, vtu: bool) -> dict:
    from .pipeline import paths_of, solve_job
    from .scene import load_scene

    tmp, root, scene_file = _scratch(scene_name, scene_bytes, render)
    with tmp:
        scene = load_scene(scene_file)
        load = next(l for l in scene.loads if l.name == load_name)
        out = solve_job(scene, load, h, root, vtu=vtu)
        files = {os.path.relpath(out, root): out.read_bytes()}
        if vtu:
            v = paths_of(scene, root)["reference"] / f"{load.name}.vtu"
            files[os.path.relpath(v, root)] = v.read_bytes()
        return files
