"""Cross-language tests: what the Python pipeline writes, the Rust side reads and checks.

The Rust binary recomputes the feature points from the scene file on its own and compares them
with the render mesh the Python side wrote, and refuses stale results; these tests drive it on
the committed default suite and on a doctored copy of it.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCENES = sorted((REPO / "meshes" / "scenes").glob("*.toml"))


def test_rust_accepts_every_committed_reference(skelbench):
    """`skelbench check` on the whole default suite: every scene's render mesh and every one of
    its load cases' references are read and found fresh by the Rust side."""
    import tomllib

    out = subprocess.run([skelbench, "check", *map(str, SCENES)], cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    for path in SCENES:
        n = len(tomllib.loads(path.read_text())["loads"])
        line = next((l for l in out.stdout.splitlines() if l.startswith(f"ok {path.stem} ")), None)
        assert line is not None, f"{path.stem} missing from:\n{out.stdout}"
        assert f"{n} of {n} references fresh" in line, line


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.stem)
def test_rust_check_agrees_with_the_python_render_mesh(skelbench, scene):
    """`skelbench check` validates the render mesh (features at the scene's own feature points,
    in the documented order) and every reference of the scene."""
    out = subprocess.run([skelbench, "check", str(scene)], cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    assert out.stdout.startswith(f"ok {scene.stem}")


def test_rust_refuses_a_stale_reference(skelbench, tmp_path):
    (tmp_path / "meshes" / "scenes").mkdir(parents=True)
    src = REPO / "meshes" / "scenes" / "box.toml"
    dst = tmp_path / "meshes" / "scenes" / "box.toml"
    shutil.copytree(REPO / "meshes" / "box", tmp_path / "meshes" / "box",
                    ignore=shutil.ignore_patterns("*.vtu"))
    shutil.copy(src, dst)
    ok = subprocess.run([skelbench, "check", str(dst)], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    dst.write_text(src.read_text().replace("young = 3.0e6", "young = 3.5e6"))
    # `run` refuses the stale inputs before it benchmarks anything
    stale = subprocess.run([skelbench, "run", "--root", str(tmp_path)], capture_output=True, text=True)
    assert stale.returncode == 1
    assert "stale" in stale.stderr + stale.stdout
    assert "python -m fem_reference run meshes/scenes/box.toml" in stale.stderr + stale.stdout


BAD = REPO / "tests" / "fixtures" / "bad_scenes"


def _message_fixtures():
    """The bad-scene fixtures whose second line is ``# message: TEXT`` (the text both readers'
    one-line error must hold)."""
    out = []
    for path in sorted(BAD.glob("*.toml")):
        lines = path.read_text().splitlines()
        if len(lines) > 1 and lines[1].startswith("# message: "):
            out.append((path, lines[1][len("# message: "):]))
    return out


@pytest.mark.parametrize("path, wanted", _message_fixtures(), ids=lambda v: getattr(v, "stem", "msg"))
def test_both_readers_give_the_fixture_message(skelbench, path, wanted):
    """`skelbench check` and `python -m fem_reference check` refuse the fixture with exit 2 and
    the same one line (but for Python's "error: " prefix), which holds the fixture's message (an exact min_wall shows the computed
    wall's digits, tangent holes touch, a trailing space in a name is visible)."""
    import os
    import sys

    rust = subprocess.run([skelbench, "check", str(path)], cwd=REPO, capture_output=True, text=True)
    python = subprocess.run([sys.executable, "-m", "fem_reference", "check", str(path)], cwd=REPO,
                            capture_output=True, text=True,
                            env={**os.environ, "PYTHONPATH": str(REPO / "fem_reference")})
    assert rust.returncode == 2 and python.returncode == 2, (rust.stderr, python.stderr)
    assert len(rust.stderr.splitlines()) == 1 and len(python.stderr.splitlines()) == 1
    assert wanted in rust.stderr, rust.stderr
    # the Python CLI prefixes "error: "; the rest of the line is the same
    assert python.stderr.removeprefix("error: ") == rust.stderr.removeprefix("error: ")


def test_the_message_fixtures_of_issue_16_exist():
    stems = {p.stem for p, _ in _message_fixtures()}
    assert {"hole_wall_exactly_min_wall", "holes_tangent_round_round", "load_name_trailing_space"} <= stems


def _rust_inputs(skelbench, scene: Path) -> dict:
    out = subprocess.run([skelbench, "check", "--inputs", str(scene)], cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    got = {}
    for line in out.stdout.splitlines():
        if line.startswith("inputs "):
            _, _name, inp, sha, value = line.split(" ", 4)
            got[inp] = (sha, value)
    return got


# the first and last scene of every sweep (wall thicknesses, Poisson's ratios to 0.499, ...)
SWEEP_SCENES = [p for d in sorted((REPO / "sweeps").glob("*/meshes/scenes"))
                for p in (lambda ps: ps[:1] + ps[-1:])(sorted(d.glob("*.toml")))]


@pytest.mark.parametrize("scene", SCENES + SWEEP_SCENES, ids=lambda p: p.stem)
def test_input_digests_agree_between_the_languages(skelbench, scene):
    """Every input digest `skelbench check --inputs` prints (Rust, `crates/scene/src/inputs.rs`)
    equals the one `fem_reference.inputs.record` computes (Python) for the same scene file, and
    the printed value is the Python value: the two writers' canonical texts are the same bytes."""
    import json
    import sys

    sys.path.insert(0, str(REPO / "fem_reference"))
    from fem_reference import inputs
    from fem_reference.scene import load_scene

    s = load_scene(scene)
    rust = _rust_inputs(skelbench, scene)
    python = {n: v for n, v in inputs.record(s, [n for n in inputs.REFERENCE_INPUTS + inputs.RENDER_MESH_INPUTS if n != "load"]).items()}
    for load in s.loads:
        python[f"load:{load.name}"] = inputs.record(s, ["load"], load)["load"]
    assert set(rust) == set(python), (sorted(rust), sorted(python))
    for name, rec in python.items():
        sha, value = rust[name]
        assert sha == rec["sha256"], f"{scene.stem} {name}: Rust {sha}, Python {rec['sha256']}"
        assert json.loads(value) == rec["value"], f"{scene.stem} {name}: {value} != {rec['value']}"
    print(f"{scene.stem}: {len(python)} input digests agree")


def test_input_digest_is_of_the_bit_pattern(skelbench, tmp_path):
    """A float written two ways (`3.0e6`, `3000000.0`) gives one digest, and a change in the last
    bit of Young's modulus changes the material digest and nothing else."""
    (tmp_path / "meshes" / "scenes").mkdir(parents=True)
    src = (REPO / "meshes" / "scenes" / "box.toml").read_text()
    assert "young = 3.0e6" in src
    a = tmp_path / "meshes" / "scenes" / "box.toml"
    a.write_text(src)
    base = _rust_inputs(skelbench, a)
    a.write_text(src.replace("young = 3.0e6", "young = 3000000.0"))
    assert _rust_inputs(skelbench, a) == base
    a.write_text(src.replace("young = 3.0e6", "young = 3000000.0000000005"))
    bumped = _rust_inputs(skelbench, a)
    changed = {k for k in base if base[k][0] != bumped[k][0]}
    assert changed == {"material"}, changed
