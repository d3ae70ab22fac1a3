"""The reference sweep through a Dask cluster (a LocalCluster on the loopback interface): same
results at the same paths as the local pool, atomic landing, and resumption."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest

from fem_reference.cli import main
from fem_reference.reference.pipeline import LEVELS, cache_path
from fem_reference.scene import load_scene

distributed = pytest.importorskip("distributed")

REPO = Path(__file__).resolve().parents[2]
TINY = (REPO / "tests" / "fixtures" / "good_scenes" / "tiny.toml").read_text()


def _root(tmp_path: Path, name: str) -> tuple[Path, Path]:
    root = tmp_path / name
    scene = root / "meshes" / "scenes" / "tiny.toml"
    scene.parent.mkdir(parents=True)
    scene.write_text(TINY)
    return root, scene


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as c:
        yield c


def test_dask_sweep_matches_the_local_pool_and_resumes(tmp_path, cluster):
    local_root, local_scene = _root(tmp_path, "local")
    dask_root, dask_scene = _root(tmp_path, "dask")
    t0 = time.perf_counter()
    assert main(["run", str(local_scene), "--jobs", "2", "--no-vtu"]) == 0
    t_local = time.perf_counter() - t0
    t0 = time.perf_counter()
    assert main(["run", str(dask_scene), "--no-vtu", "--scheduler", cluster.scheduler_address]) == 0
    t_dask = time.perf_counter() - t0
    scene = load_scene(dask_scene)
    jobs = len(scene.loads) * len(LEVELS)
    print(f"tiny sweep of {jobs} solve jobs: local pool (2 processes) {t_local:.1f} s, "
          f"Dask LocalCluster (2 workers) {t_dask:.1f} s")

    # the same files at the same relative paths, with the same numbers
    for load in scene.loads:
        a = json.loads((local_root / "meshes" / "tiny" / "reference" / f"{load.name}.json").read_text())
        b = json.loads((dask_root / "meshes" / "tiny" / "reference" / f"{load.name}.json").read_text())
        assert a["scene"] == b["scene"] and a["render_mesh"] == b["render_mesh"]
        for sa, sb in zip(a["steps"], b["steps"]):
            np.testing.assert_array_equal(np.array(sa["displacement"]), np.array(sb["displacement"]))
            assert sa["force"] == sb["force"]
    assert not list(dask_root.rglob("*.tmp*")), "a temporary file was left behind"

    # a level lost (as if the run had been killed before that load's result was written) is
    # recomputed, and only that one; a fresh result of the other load is kept as it is
    files = [cache_path(scene, l, h, dask_root) for l in scene.loads for h in LEVELS]
    before = [p.stat().st_mtime_ns for p in files]
    files[-1].unlink()
    (dask_root / "meshes" / "tiny" / "reference" / f"{scene.loads[-1].name}.json").unlink()
    assert main(["run", str(dask_scene), "--no-vtu", "--scheduler", cluster.scheduler_address]) == 0
    after = [p.stat().st_mtime_ns for p in files]
    assert files[-1].exists() and before[:-1] == after[:-1]


def test_unreachable_scheduler_is_a_clear_error(tmp_path, capsys):
    _, scene = _root(tmp_path, "nowhere")
    t0 = time.perf_counter()
    status = main(["run", str(scene), "--no-vtu", "--scheduler", "tcp://127.0.0.1:9",
                   "--scheduler-timeout", "3"])
    assert time.perf_counter() - t0 < 20, "the timeout was not honoured"
    err = capsys.readouterr().err
    assert status == 2
    assert "scheduler" in err and "tcp://127.0.0.1:9" in err and "Traceback" not in err


def test_a_job_failing_on_the_workers_is_reported_and_lands_nothing(tmp_path, cluster, capsys):
    """A render mesh that is fresh by its recorded inputs but has no vertices: every solve job raises
    on the worker (after its one retry); the run reports each one, exits 1, and writes no
    result, no cached level and no temporary file."""
    from fem_reference import inputs
    from fem_reference.reference.pipeline import FORMAT_VERSION

    root, scene_file = _root(tmp_path, "broken")
    scene = load_scene(scene_file)
    render = root / "meshes" / "tiny" / "render_mesh.json"
    render.parent.mkdir(parents=True)
    render.write_text(json.dumps({"format": "skelbench-render-mesh", "version": FORMAT_VERSION,
                                  "scene": {"name": "tiny",
                                            "inputs": inputs.record(scene, inputs.RENDER_MESH_INPUTS)}}))
    status = main(["run", str(scene_file), "--no-vtu", "--load", "press",
                   "--scheduler", cluster.scheduler_address])
    err = capsys.readouterr().err
    failed = [l for l in err.splitlines() if l.startswith("error: tiny/press h_scale=")]
    print(f"{len(failed)} jobs reported failed: {failed[:1]}")
    assert status == 1
    assert len(failed) == len(LEVELS) and all("vertices" in l for l in failed), err
    assert not (root / "meshes" / "tiny" / "reference").exists()
    assert not list(root.rglob("*.npz")), "a failed job left a cached level"
    assert not list(root.rglob("*.tmp*"))
