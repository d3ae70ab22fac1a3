"""The jobs of ``python -m fem_reference run`` as the worker processes run them.

Module-level functions, so that they pickle (the local pool and Dask send them by name):

- :func:`watch_parent`, the initializer of every local pool worker (it ties the worker's life
  to its client);
- :func:`render_local` and :func:`solve_local`, the jobs of a local pool worker, which reads and
  writes the repository directly;
- :func:`render_remote` and :func:`solve_remote`, the jobs of a Dask worker, which has no
  repository: it runs the job in a private scratch root from its inputs as bytes and returns its
  outputs as bytes (relative path -> bytes), for the client to write (:mod:`fem_reference.executor`).

:mod:`fem_reference.executor` submits them; nothing here imports the command line.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import tempfile
import threading
import time
from pathlib import Path

#: How often (s) a local pool worker checks that its client is alive (the portable watchdog;
#: on Linux the kernel also kills the worker at once when the client dies, PR_SET_PDEATHSIG).
WATCH_SECONDS = 0.25
#: ``prctl`` option of Linux: the signal a process gets when its parent dies.
_PR_SET_PDEATHSIG = 1


def watch_parent(parent: int) -> None:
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


# ---------------------------------------------------------------------------------------------
# the jobs as a local pool worker runs them: in the repository


def render_local(scene_path: str, root: str) -> str:
    """Write the render mesh of the scene file ``scene_path`` under ``root``; its path."""
    from .reference.pipeline import write_render_mesh
    from .scene import load_scene

    return str(write_render_mesh(load_scene(scene_path), Path(root)))


def solve_local(scene_path: str, load_name: str, h_scale: float, root: str, vtu: bool) -> str:
    """Solve the load case ``load_name`` at the level ``h_scale`` under ``root``; the cached
    level's path."""
    from .reference.pipeline import solve_job
    from .scene import load_scene

    scene = load_scene(scene_path)
    load = next(l for l in scene.loads if l.name == load_name)
    return str(solve_job(scene, load, h_scale, Path(root), vtu=vtu))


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
        from .reference.pipeline import paths_of

        rp = paths_of(load_scene(scene_file), root)["render"]
        rp.parent.mkdir(parents=True, exist_ok=True)
        rp.write_bytes(render)
    return tmp, root, scene_file


def render_remote(scene_name: str, scene_bytes: bytes) -> dict:
    """The render mesh of a scene file given as bytes, as ``{relative path: bytes}``."""
    from .reference.pipeline import write_render_mesh
    from .scene import load_scene

    tmp, root, scene_file = _scratch(scene_name, scene_bytes, None)
    with tmp:
        path = write_render_mesh(load_scene(scene_file), root)
        return {os.path.relpath(path, root): path.read_bytes()}


def solve_remote(scene_name: str, scene_bytes: bytes, render: bytes, load_name: str,
                 h: float, vtu: bool) -> dict:
    """One load case at one level of a scene file and its render mesh given as bytes, as
    ``{relative path: bytes}``, the cached level first (then its volume solution with ``vtu``)."""
    from .reference.pipeline import paths_of, solve_job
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
