"""A real kill -9 of ``python -m fem_reference run``: its pool workers die with it, write nothing
after it, and a rerun resumes from the levels cached before the kill.

The run is the smallest the pipeline offers on the shared tiny scene (``tiny.toml``, one force
load, its three refinement levels on two workers, no VTU files); the client is killed with
SIGKILL as soon as its first level is cached, while the other worker is solving; the rerun
solves the levels the kill interrupted.

Run from the repository root: ``python -m pytest fem_reference/tests/test_kill.py``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

psutil = pytest.importorskip("psutil")

from fem_reference.cli import main  # noqa: E402
from fem_reference.reference.pipeline import LEVELS, cache_path  # noqa: E402
from fem_reference.scene import load_scene  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
TINY = (REPO / "tests" / "fixtures" / "good_scenes" / "tiny.toml").read_text()
#: How long (s) the workers may outlive their client, and how long the test then watches the
#: folders for a file written after the kill.
GRACE, WATCH = 5.0, 3.0


def _files(root: Path) -> dict[str, int]:
    """Every file under ``root`` with its modification time (ns)."""
    out = {}
    for p in root.rglob("*"):
        if p.is_file():
            try:
                out[str(p.relative_to(root))] = p.stat().st_mtime_ns
            except FileNotFoundError:
                pass
    return out


def _alive(pid: int) -> bool:
    """Whether process ``pid`` still runs (a zombie waiting to be reaped does not)."""
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL (POSIX)")
def test_kill_9_of_the_client_ends_its_workers_and_the_rerun_resumes(tmp_path):
    root = tmp_path
    scene_path = root / "meshes" / "scenes" / "tiny.toml"
    scene_path.parent.mkdir(parents=True)
    scene_path.write_text(TINY)
    scene = load_scene(scene_path)
    load = scene.load("press")
    levels = [cache_path(scene, load, h, root) for h in LEVELS]
    args = ["run", str(scene_path), "--jobs", "2", "--no-vtu", "--load", "press"]
    log = (root / "client.log").open("w")
    client = subprocess.Popen([sys.executable, "-m", "fem_reference", *args], cwd=root,
                              stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    workers: set[int] = set()
    try:
        deadline = time.monotonic() + 300
        while not any(p.exists() for p in levels):
            assert client.poll() is None, (root / "client.log").read_text()
            assert time.monotonic() < deadline, "no level cached in 300 s"
            try:
                for c in psutil.Process(client.pid).children(recursive=True):
                    if "spawn_main" in " ".join(c.cmdline()):
                        workers.add(c.pid)
            except psutil.Error:
                pass
            time.sleep(0.05)
        os.kill(client.pid, signal.SIGKILL)
        client.wait()
        cached = {p for p in levels if p.exists()}
        assert workers, "the pool's workers were never seen"
        assert len(cached) < len(levels), "the run finished before the kill"

        # the workers die with the client ...
        until = time.monotonic() + GRACE
        while any(_alive(w) for w in workers) and time.monotonic() < until:
            time.sleep(0.05)
        survivors = [w for w in workers if _alive(w)]
        assert not survivors, f"workers {survivors} outlived their client by {GRACE} s"
        # ... and nothing is written after it: no new level, no partial or temporary file.
        # client.log is this test's capture of the process group's output, not a result: the
        # standard library's multiprocessing resource tracker may still report to it (on the
        # inherited stderr) that its parent is gone, so it is left out of the comparison.
        before = _files(root)
        time.sleep(WATCH)
        after = _files(root)
        before.pop("client.log", None)
        after.pop("client.log", None)
        assert after == before, f"written after the kill: {sorted(set(after.items()) - set(before.items()))}"
        assert {p for p in levels if p.exists()} == cached
        for p in cached:
            with np.load(p, allow_pickle=False) as z:  # complete, readable
                assert json.loads(str(z["meta"]))["identity"]["load"]["name"] == "press"
        assert not any(".tmp" in name and "cache" in name for name in after), after
    finally:
        log.close()
        for w in workers:  # only the processes this test started, by pid
            if _alive(w):
                os.kill(w, signal.SIGKILL)
        if client.poll() is None:
            os.kill(client.pid, signal.SIGKILL)
            client.wait()

    # the rerun resumes: the levels cached before the kill are kept, the others computed
    mtimes = {p: p.stat().st_mtime_ns for p in cached}
    assert main(args) == 0
    assert all(p.exists() for p in levels)
    assert {p: p.stat().st_mtime_ns for p in cached} == mtimes
    assert main(["status", str(scene_path)]) in (0, 1)  # poke has no reference: 1
    assert (root / "meshes" / "tiny" / "reference" / "press.json").exists()
