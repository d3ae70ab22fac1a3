"""The pipeline keeps to the bounds of ``crates/scene/src/limits.rs``, which it reads from the
binary (key ``limits`` of ``skelbench check --resolved``) and never defines itself: a render mesh
or reference larger than every reader takes is refused before it is written, a name too long for
the file names made from it is refused by the reader, as ``check`` refuses it."""

from __future__ import annotations

import dataclasses
import json
import subprocess

import pytest

from fem_reference.atomic import TooLarge, atomic_write_json
from fem_reference.reference.pipeline import write_render_mesh
from fem_reference.scene import ReaderError, SceneError, _scene, load_scene, skelbench_binary


def test_the_limits_are_the_binarys(tiny_scene_path):
    scene = load_scene(tiny_scene_path)
    run = subprocess.run([str(skelbench_binary()), "check", "--resolved", "--", str(tiny_scene_path)],
                         capture_output=True, check=True)
    given = json.loads(run.stdout)["limits"]
    assert dataclasses.asdict(scene.limits) == given
    # the render mesh cap follows from the schema's largest render.vertices: above the old
    # 64 MiB, which held about 690,000 vertices
    assert scene.limits.max_render_vertices == 1_000_000
    assert scene.limits.render_mesh_bytes > 64 << 20
    assert scene.limits.name_bytes == 64


def test_a_resolved_scene_without_limits_is_an_outdated_binary(tiny_scene_path):
    run = subprocess.run([str(skelbench_binary()), "check", "--resolved", "--", str(tiny_scene_path)],
                         capture_output=True, check=True)
    doc = json.loads(run.stdout)
    assert _scene(doc, tiny_scene_path).limits.reference_bytes == doc["limits"]["reference_bytes"]
    del doc["limits"]
    with pytest.raises(KeyError):
        _scene(doc, tiny_scene_path)


def test_a_render_mesh_above_the_readers_cap_is_not_written(tiny_scene_path):
    scene = load_scene(tiny_scene_path)
    root = tiny_scene_path.parents[2]
    path = root / "meshes" / scene.name / "render_mesh.json"
    assert not path.exists()
    # the same scene with a cap below its mesh's size: refused, nothing written
    small = dataclasses.replace(scene, limits=dataclasses.replace(scene.limits, render_mesh_bytes=10_000))
    with pytest.raises(TooLarge, match=r"render_mesh\.json: the render mesh takes \d+ bytes; every reader "
                                        r"takes at most 10000 \(crates/scene/src/limits\.rs\)"):
        write_render_mesh(small, root)
    assert not path.exists()
    if path.parent.exists():
        assert not [p.name for p in path.parent.iterdir() if p.name.startswith(".")]
    # under the binary's cap it is written
    assert write_render_mesh(scene, root) == path
    assert path.stat().st_size <= scene.limits.render_mesh_bytes


def test_the_cap_is_exact(tmp_path):
    doc = {"a": "x" * 100}
    size = len(json.dumps(doc, separators=(",", ":"))) + 1
    atomic_write_json(tmp_path / "at.json", doc, max_bytes=size)
    assert (tmp_path / "at.json").stat().st_size == size
    with pytest.raises(TooLarge):
        atomic_write_json(tmp_path / "over.json", doc, max_bytes=size - 1)
    assert not (tmp_path / "over.json").exists()


def test_a_name_too_long_is_refused_by_the_reader(tmp_path):
    scene = tmp_path / "long.toml"
    scene.write_text(f'schema = 1\nname = "{"n" * 65}"\n[solid]\nsize = [0.04, 0.02, 0.03]\n'
                     '[material]\nyoung = 3.0e6\npoisson = 0.47\n[probe]\nradius = 0.004\n'
                     '[render]\nvertices = 400\n[[loads]]\nname = "press"\nkind = "force"\n'
                     'point = [0.02, 0.01]\nforce = [0.0, 0.0, -0.5]\n')
    with pytest.raises(SceneError) as e:
        load_scene(scene)
    assert not isinstance(e.value, ReaderError)
    assert e.value.field == "name"
    assert "at most 64 characters (limits::MAX_NAME_BYTES)" in str(e.value)
