"""Where the reference jobs run: a local process pool (default) or a Dask cluster.

Every job of ``python -m fem_reference run`` (a render mesh, or one load case at one refinement
level) is independent. :func:`open_executor` chooses, once, one of two executors that
share one interface (``render``, ``solve``, ``as_completed``, ``close``):

- :class:`LocalExecutor` (no scheduler address): a
  :class:`concurrent.futures.ProcessPoolExecutor` of ``jobs`` spawned processes, each reading
  and writing the repository directly. The workers die with their client
  (:func:`fem_reference.workers.watch_parent`): a client killed with SIGKILL leaves no worker
  solving on, and no worker renames a result into place after its client is gone
  (``atomic.replace``), so the cache holds only levels finished while the client lived and a
  rerun resumes from them;
- :class:`DaskExecutor` (``--scheduler tcp://HOST:PORT``): a ``dask.distributed`` client of that
  scheduler. Workers need ``fem_reference`` and its pinned requirements installed, but *not* the
  repository: a job ships its inputs (the scene file's bytes, and the render mesh's for a solve)
  and returns its outputs as bytes, which the client writes with the same atomic writes as a
  local run (:mod:`fem_reference.atomic`), at the same paths. A job that raises is retried
  ``retries`` times on any worker, then reported as failed; the run goes on, and a rerun
  resumes from the cached levels already written.

Both return ``concurrent.futures``-like futures (``result()``), completed in any order by
:meth:`Executor.as_completed`. The jobs themselves are :mod:`fem_reference.workers`.
"""

from __future__ import annotations

import multiprocessing
import os
from abc import ABC, abstractmethod
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from . import workers
from .atomic import atomic_write_bytes

#: How often a failed job is retried on a Dask cluster before it counts as failed.
DASK_RETRIES = 1


class Executor(ABC):
    """Submit the run's jobs (a context manager: leaving it calls :meth:`close`); see the
    module docstring."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @abstractmethod
    def close(self) -> None:
        """Release the engine (see the subclasses)."""

    @abstractmethod
    def render(self, scene_path: str, root: str):
        """Submit the render-mesh job of a scene; the future's result is the written path."""

    @abstractmethod
    def solve(self, scene_path: str, load: str, h: float, root: str, vtu: bool):
        """Submit one load case at one level; the future's result is the cached file's path."""

    @abstractmethod
    def as_completed(self, futures):
        """Yield the futures (keys of a dict, or any iterable) as they complete."""


class LocalExecutor(Executor):
    """A pool of ``jobs`` spawned processes on this machine, tied to this process's life."""

    def __init__(self, jobs: int):
        ctx = multiprocessing.get_context("spawn")
        self._pool = ProcessPoolExecutor(max_workers=jobs, mp_context=ctx,
                                         initializer=workers.watch_parent,
                                         initargs=(os.getpid(),))

    def close(self) -> None:
        """Shut the pool down, waiting for its running jobs (queued ones are cancelled)."""
        self._pool.shutdown(wait=True, cancel_futures=True)

    def render(self, scene_path: str, root: str):
        return self._pool.submit(workers.render_local, scene_path, root)

    def solve(self, scene_path: str, load: str, h: float, root: str, vtu: bool):
        return self._pool.submit(workers.solve_local, scene_path, load, h, root, vtu)

    def as_completed(self, futures):
        yield from as_completed(list(futures))


class DaskExecutor(Executor):
    """A client of a Dask scheduler: the jobs' inputs go out and their outputs come back as
    bytes, written here under the run's root (:class:`_Landing`)."""

    def __init__(self, client, retries: int = 0):
        self._client = client
        self._retries = retries
        self._submitted = 0

    def close(self) -> None:
        """Disconnect from the scheduler (the cluster stays up)."""
        self._client.close()

    def render(self, scene_path: str, root: str):
        fut = self._client.submit(workers.render_remote, Path(scene_path).name,
                                  Path(scene_path).read_bytes(), pure=False, retries=self._retries)
        return _Landing(fut, Path(root))

    def solve(self, scene_path: str, load: str, h: float, root: str, vtu: bool):
        from .scene import load_scene
        from .reference.pipeline import paths_of

        scene = load_scene(Path(scene_path))
        render = paths_of(scene, Path(root))["render"].read_bytes()
        # Dask runs ready tasks by priority, not in submission order: keep the caller's order
        # (the run submits the finest, slowest levels first, for load balance)
        self._submitted += 1
        fut = self._client.submit(workers.solve_remote, Path(scene_path).name,
                                  Path(scene_path).read_bytes(), render, load, h, vtu, pure=False,
                                  retries=self._retries, priority=-self._submitted)
        return _Landing(fut, Path(root))

    def as_completed(self, futures):
        from distributed import as_completed as dask_completed

        futures = list(futures)
        by_key = {f.inner.key: f for f in futures}
        for inner in dask_completed([f.inner for f in futures]):
            yield by_key[inner.key]


class _Landing:
    """A Dask future whose result (relative path -> bytes) is written under ``root`` on
    ``result()``, atomically, and whose value is then the path of its main file."""

    def __init__(self, inner, root: Path):
        self.inner, self._root = inner, root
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
    """The run's :class:`Executor` (a context manager): a :class:`LocalExecutor` of ``jobs``
    spawned processes, or a :class:`DaskExecutor`, the client of the Dask scheduler at
    ``scheduler`` (``tcp://HOST:PORT``), connected within ``timeout`` seconds or ``OSError`` /
    ``TimeoutError``."""
    if scheduler is None:
        return LocalExecutor(jobs)
    try:
        from distributed import Client
    except ImportError as e:  # pragma: no cover - distributed is pinned in requirements.txt
        raise OSError("--scheduler needs dask.distributed (pip install -r "
                      "fem_reference/requirements.txt)") from e
    return DaskExecutor(Client(scheduler, timeout=f"{timeout}s"), retries)
