"""The sweep generator: every generated scene file validates, the manifests name only scenes,
load cases and steps that exist, each sweep varies what it says it varies, and the committed
``sweeps/`` folder is exactly what the generator writes (so that its references belong to the
scene files the generator describes)."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

from fem_reference import sweeps
from fem_reference.scene import load_scene

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweeps")
    paths = sweeps.generate(root)
    return root, paths


def _manifest(root: Path, name: str) -> dict:
    return tomllib.loads((root / "sweeps" / name / "sweep.toml").read_text())


def test_every_generated_scene_validates_and_every_point_exists(generated):
    root, paths = generated
    assert len(paths) == 1 + 1 + 7 + 7 + 6 + 5
    for name in sweeps.sweep_names():
        m = _manifest(root, name)
        assert m["format"] == "skelbench-sweep" and m["version"] == 1 and m["name"] == name
        scenes = {}
        for p in m["points"]:
            path = root / "sweeps" / name / "meshes" / "scenes" / f"{p['scene']}.toml"
            scene = scenes.setdefault(p["scene"], load_scene(path))
            load = next(l for l in scene.loads if l.name == p["load"])
            assert 0 <= p["step"] < len(load.depths), (name, p)
            if m["kind"] == "map":
                assert (p["x"], p["y"]) == tuple(load.point)
            else:
                assert math.isfinite(p["value"])


def test_each_sweep_varies_its_parameter(generated):
    root, _ = generated

    def scenes(name):
        m = _manifest(root, name)
        return m, [load_scene(root / "sweeps" / name / "meshes" / "scenes" / f"{p['scene']}.toml")
                   for p in m["points"]]

    m, sc = scenes("poisson")
    assert [s.material.poisson for s in sc] == [p["value"] for p in m["points"]]
    assert max(p["value"] for p in m["points"]) == 0.499
    m, sc = scenes("wall")
    for p, s in zip(m["points"], sc):
        (h,) = s.solid.holes
        w = s.solid.size[2] / 2 - h.radius  # the top wall above a centred hole
        assert w == pytest.approx(p["value"] * 1e-3, abs=1e-12)
        assert s.solid.min_wall <= w
        # the paper's literal simple-hole condition R_L = R - t > t, t = w / 2, is R > w
        print(f"wall {1e3 * w:.0f} mm: R = {1e3 * h.radius:.0f} mm, literal simple-hole "
              f"condition {'holds' if h.radius > w else 'fails'}")
    holds = [s.solid.holes[0].radius > s.solid.size[2] / 2 - s.solid.holes[0].radius for s in sc]
    assert any(holds) and not all(holds), "the sweep crosses the simple-hole limit"
    m, sc = scenes("spacing")
    for p, s in zip(m["points"], sc):
        a, b = s.solid.holes
        assert b.center[0] - a.center[0] - a.radius - b.radius == pytest.approx(p["value"] * 1e-3, abs=1e-12)
    m, sc = scenes("render")
    assert [s.render.vertices for s in sc] == [int(p["value"]) for p in m["points"]]
    m, sc = scenes("depth")
    assert {p["scene"] for p in m["points"]} == {"box_r20"}
    s = sc[0]
    depths = s.loads[0].depths
    assert [p["step"] for p in m["points"]] == list(range(len(depths)))
    assert depths[-1] == pytest.approx(0.3 * s.solid.size[2]), "to 30 % of the height"
    assert depths[-1] <= s.probe.radius
    m = _manifest(root, "contact_grid")
    xs = sorted({p["x"] for p in m["points"]})
    assert 0.040 in xs, "a row of points above the hole's wall"
    assert min(xs) - 0.005 < 0.002 and min(p["y"] for p in m["points"]) - 0.005 < 0.002, "near the corner"


def test_committed_sweeps_are_what_the_generator_writes(generated):
    root, _ = generated
    for name in sweeps.sweep_names():
        ours = root / "sweeps" / name
        theirs = REPO / "sweeps" / name
        files = sorted(p.relative_to(ours) for p in ours.rglob("*.toml"))
        committed = sorted(p.relative_to(theirs) for p in theirs.glob("sweep.toml")) + \
            sorted(p.relative_to(theirs) for p in (theirs / "meshes" / "scenes").glob("*.toml"))
        assert sorted(files) == sorted(committed), name
        for f in files:
            assert (ours / f).read_text() == (theirs / f).read_text(), f"{name}/{f}: regenerate with " \
                "python -m fem_reference.sweeps generate"


def test_generate_leaves_unchanged_files_alone(tmp_path):
    sweeps.generate(tmp_path, ["poisson"])
    p = tmp_path / "sweeps" / "poisson" / "meshes" / "scenes" / "nu_0p300.toml"
    before = p.stat().st_mtime_ns
    stale = tmp_path / "sweeps" / "poisson" / "meshes" / "scenes" / "nu_0p111.toml"
    stale.write_text("schema = 1\n")
    sweeps.generate(tmp_path, ["poisson"])
    assert p.stat().st_mtime_ns == before
    assert not stale.exists(), "a scene the sweep no longer has is removed"


def test_unknown_sweep_is_exit_2(capsys):
    assert sweeps.main(["generate", "nosuch", "--root", "/nonexistent"]) == 2
    assert "no such sweep: nosuch" in capsys.readouterr().err
