"""The Python scene reader against the shared fixtures (``tests/fixtures/bad_scenes``, whose
first line is ``# expect: FIELD_PATH``), the good scenes, and the default suite. The reader
validates nothing itself: it reads the JSON of ``skelbench check --resolved`` (the Rust reader),
so these tests check that it gives the Rust reader's fields and messages, and the values the file
holds with SCHEMA.md's defaults filled in, bit for bit.

Run from ``fem_reference/``: ``python -m pytest tests/test_scene.py``.
"""

from __future__ import annotations

import hashlib
import os
import re
import stat
import subprocess
import tomllib
from pathlib import Path

import pytest

from fem_reference.scene import ReaderError, SceneError, load_scene, parse_scene, skelbench_binary

REPO = Path(__file__).resolve().parents[2]
BAD = sorted((REPO / "tests/fixtures/bad_scenes").glob("*.toml"))
GOOD = sorted((REPO / "tests/fixtures/good_scenes").glob("*.toml"))
SUITE = sorted((REPO / "meshes/scenes").glob("*.toml"))


def expected_field(path: Path) -> str:
    first = path.read_text().splitlines()[0]
    assert first.startswith("# expect: "), f"{path}: first line must be '# expect: FIELD_PATH'"
    return first[len("# expect: ") :].strip()


def expected_message(path: Path) -> str | None:
    """The fixture's optional second line ``# message: TEXT``: a part of the message it must get
    (the same in both readers: ``crates/scene/tests/bad_scenes.rs`` checks it too)."""
    lines = path.read_text().splitlines()
    if len(lines) > 1 and lines[1].startswith("# message: "):
        return lines[1][len("# message: ") :]
    return None


def test_there_are_enough_fixtures():
    assert len(BAD) >= 35
    assert GOOD and len(SUITE) == 7


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_bad_scene_is_refused_naming_its_field(path: Path):
    field = expected_field(path)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    e = info.value
    message = str(e)
    assert "\n" not in message
    assert e.field == field, message
    assert field in message
    assert message.startswith(str(path) + ": ")
    wanted = expected_message(path)
    if wanted is not None:
        assert wanted in message, message


@pytest.mark.parametrize("stem, wanted", [
    # an exact min_wall: the computed 0.009999999999999998 m was shown as "0.01 ... less than 0.01"
    ("hole_wall_exactly_min_wall", "thin wall: 0.009999999999999998 m to the box face x0 is less than "
     "solid.min_wall = 0.01 (short by 1.73472348e-18 m, from rounding"),
    # tangent circles were called a thin wall of 3.5e-18 m
    ("holes_tangent_round_round", "touches solid.holes[0] (tangent: the gap 3.46944695e-18 m is zero "
     "to within rounding); touching holes overlap"),
    # a trailing space in a load name was invisible ("force_center")
    ("load_name_trailing_space", 'loads[0].name = "force_center ": must match [a-z0-9_]+'),
])
def test_messages_of_issue_16(stem, wanted):
    path = REPO / "tests/fixtures/bad_scenes" / f"{stem}.toml"
    assert expected_message(path) is not None and wanted in expected_message(path)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert wanted in str(info.value), str(info.value)
    assert "less than solid.min_wall = 0.01" not in str(info.value).replace(
        "0.009999999999999998 m to the box face x0 is less than solid.min_wall = 0.01", "")


def test_string_values_are_shown_with_visible_escapes():
    from fem_reference.scene import format_str

    assert format_str("force_center ") == '"force_center "'
    assert format_str("two\nlines\t") == '"two\\nlines\\t"'
    assert format_str('a"b\\c') == '"a\\"b\\\\c"'
    assert format_str("nbsp\u00a0zw\u200bbom\ufeff\x01") == '"nbsp\\u{a0}zw\\u{200b}bom\\u{feff}\\u{1}"'
    assert format_str("bo\u00eete") == '"bo\u00eete"'
    assert format_str("a" * 61) == '"' + "a" * 60 + '..." (61 characters)'
    # runs of spaces inside a value survive into the one-line message
    with pytest.raises(SceneError) as info:
        parse_scene((REPO / "tests/fixtures/good_scenes/minimal.toml").read_bytes().replace(
            b'[[loads]]\nname = "', b'[[loads]]\nname = "a  b'), "m.toml")
    assert '"a  b' in str(info.value), str(info.value)


def test_schema_states_the_float_bounds():
    """The 1e-12..1e12 bounds the Rust reader enforces are written in SCHEMA.md (and refused
    through the Python reader too, which reads the Rust reader's verdict)."""
    schema = " ".join((REPO / "meshes/scenes/SCHEMA.md").read_text().split())
    assert "must be finite and at most `1e12` in magnitude" in schema
    assert "must also be at least `1e-12`" in schema
    assert "must be `0` or at least `1e-12` in magnitude" in schema
    rust = (REPO / "crates/scene/src/validate.rs").read_text()
    assert "pub const MAX_MAGNITUDE: f64 = 1e12;" in rust and "pub const MIN_MAGNITUDE: f64 = 1e-12;" in rust
    text = (REPO / "tests/fixtures/good_scenes/minimal.toml").read_text()
    for young, rule in (("2e12", "must be at most 1e12 (SI units)"), ("1e-13", "must be at least 1e-12 (SI units)")):
        with pytest.raises(SceneError) as info:
            parse_scene(text.replace("young = 1.0e6", f"young = {young}").encode(), "minimal.toml")
        assert info.value.field == "material.young" and str(info.value).endswith(rule), str(info.value)


@pytest.mark.parametrize("path", GOOD + SUITE, ids=lambda p: p.stem)
def test_good_scene_parses(path: Path):
    scene = load_scene(path)
    assert scene.sha256 == hashlib.sha256(path.read_bytes()).hexdigest()
    assert scene.path == path
    assert len(scene.feature_points()) == 8 + 8 * len(scene.solid.holes)


def test_default_suite_resolves_documented_defaults():
    counts = {"box": 8, "thick_block": 8, "thin_roof": 16, "one_square_hole": 16, "one_round_hole": 16, "two_square_holes": 24, "two_round_holes": 24}
    for path in SUITE:
        s = load_scene(path)
        assert s.name == path.stem
        assert len(s.feature_points()) == counts[s.name]
        assert [l.name for l in s.loads] == ["force_center", "indent_center", "force_edge", "indent_edge"]
        assert s.material.density == 1100.0 and s.probe.mass == 1.0
        assert s.support.clamped == ("bottom",)
        assert s.reference.h_probe == s.probe.radius / 8
        # the default, except where the scene refines it (thin_roof's roof: 0.8 mm)
        assert s.reference.h_wall == (0.0008 if s.name == "thin_roof" else s.solid.min_wall / 4)
        assert s.reference.grading == 0.2
        assert s.reference.h_max == min(s.solid.size) / 10
        assert s.description


def test_minimal_scene_defaults():
    s = load_scene(REPO / "tests/fixtures/good_scenes/minimal.toml")
    assert s.name == "minimal" and s.description == ""
    assert s.solid.min_wall == 0.001 and s.solid.holes == ()
    assert s.reference.h_max == pytest.approx(0.03 / 10)
    assert s.reference.grading == 0.2
    assert s.loads[0].force == (0.0, 0.0, -1.0) and s.loads[0].steps == 1


def test_explicit_values_are_kept():
    s = load_scene(REPO / "tests/fixtures/good_scenes/all_fields.toml")
    assert s.name == "explicit_everything"
    assert s.support.clamped == ("bottom", "x0", "x1")
    assert s.reference.h_wall == 0.001
    assert s.loads[0].force == (0.5, -0.25, -3.0)
    assert s.loads[1].depths == (0.001, 0.002, 0.006) and s.loads[1].steps == 3
    with pytest.raises(AttributeError):
        s.name = "other"  # frozen


def test_feature_points_order_and_positions():
    s = load_scene(REPO / "meshes/scenes/one_round_hole.toml")
    f = s.feature_points()
    assert [p.position for p in f[:3]] == [(0.0, 0.0, 0.0), (0.1, 0.0, 0.0), (0.0, 0.06, 0.0)]
    assert f[7].position == (0.1, 0.06, 0.06)
    assert all(p.kind == "box_corner" and p.hole is None for p in f[:8])
    rim = [p.position for p in f[8:]]
    expected = [(0.068, 0, 0.03), (0.05, 0, 0.048), (0.032, 0, 0.03), (0.05, 0, 0.012)]
    expected += [(x, 0.06, z) for x, _, z in expected]
    for got, want in zip(rim, expected, strict=True):
        assert got == pytest.approx(want, rel=1e-12)
    assert all(p.kind == "round_hole_rim" and p.hole == 0 for p in f[8:])
    sq = load_scene(REPO / "meshes/scenes/two_square_holes.toml").feature_points()
    assert sq[8].position == pytest.approx((0.022, 0.0, 0.022))
    assert sq[10].position == pytest.approx((0.038, 0.0, 0.038))
    assert [p.hole for p in sq[8:]] == [0] * 8 + [1] * 8


def test_hole_extent():
    s = load_scene(REPO / "meshes/scenes/two_round_holes.toml")
    e = s.hole_extent(1)
    assert e.x == pytest.approx((0.056, 0.084)) and e.z == pytest.approx((0.016, 0.044))
    with pytest.raises(IndexError):
        s.hole_extent(2)


def test_messages_show_value_and_rule():
    d = REPO / "tests/fixtures/bad_scenes"
    cases = {
        "poisson_half": "material.poisson = 0.5: must lie in the open interval (-1, 0.5)",
        "size_nan": "solid.size[0] = nan: must be finite",
        "hole_square_with_radius": "solid.holes[0].radius: unknown key (a square hole takes `side`, not `radius`)",
    }
    for stem, tail in cases.items():
        with pytest.raises(SceneError) as info:
            load_scene(d / f"{stem}.toml")
        assert str(info.value).endswith(tail), str(info.value)
    with pytest.raises(SceneError) as info:
        load_scene(d / "toml_syntax_error.toml")
    assert re.search(r": toml \(line \d+, column \d+\): ", str(info.value)), str(info.value)


def test_unreadable_and_non_utf8_files():
    with pytest.raises(SceneError) as info:
        load_scene(REPO / "no/such/scene.toml")
    assert info.value.field == "file"
    with pytest.raises(SceneError) as info:
        parse_scene(b"schema = 1\nname = \"\xff\"\n", "x.toml")
    assert info.value.field == "file"


def test_integers_are_accepted_as_floats_but_not_booleans():
    text = (REPO / "tests/fixtures/good_scenes/minimal.toml").read_text()
    s = parse_scene(text.replace("young = 1.0e6", "young = 1000000").encode(), "minimal.toml")
    assert s.material.young == 1e6 and isinstance(s.material.young, float)
    with pytest.raises(SceneError) as info:
        parse_scene(text.replace("young = 1.0e6", "young = true").encode(), "minimal.toml")
    assert info.value.field == "material.young"


def test_same_messages_as_the_rust_reader():
    """For every fixture the Python reader's one line is exactly the line `skelbench check`
    prints, and its field the fixture's (the Rust reader's verdict, read through `check
    --resolved`)."""
    exe = skelbench_binary()
    assert exe is not None, "the skelbench binary is not built (cargo build -p skelbench)"
    for path in BAD:
        out = subprocess.run([exe, "check", str(path)], capture_output=True, text=True, cwd=REPO)
        assert out.returncode == 2, out
        with pytest.raises(SceneError) as info:
            load_scene(path)
        assert out.stderr == str(info.value) + "\n"
        assert info.value.field == expected_field(path)


def _doc(path: Path) -> dict:
    return tomllib.loads(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize("path", GOOD + SUITE, ids=lambda p: p.stem)
def test_resolved_values_are_the_file_values_and_the_documented_defaults(path: Path):
    """Every value the file writes comes back as the same double (or int, or string), and every
    value it omits is SCHEMA.md's default: the values the Python validator resolved before it
    was replaced by `skelbench check --resolved` (the two were compared field by field, bit for
    bit, on every scene of the suite, the sweeps and the fixtures)."""
    d, s = _doc(path), load_scene(path)
    bits = lambda xs: [float(x).hex() for x in xs]  # noqa: E731
    assert s.name == d.get("name", path.stem) and s.description == d.get("description", "")
    solid = d["solid"]
    assert isinstance(s.solid.size, tuple) and bits(s.solid.size) == bits(solid["size"])
    assert s.solid.min_wall == solid.get("min_wall", 0.001)
    assert len(s.solid.holes) == len(solid.get("holes", []))
    for h, spec in zip(s.solid.holes, solid.get("holes", []), strict=True):
        assert h.shape == spec["shape"] and bits(h.center) == bits(spec["center"])
        assert isinstance(h.center, tuple)
        if h.shape == "square":
            assert (h.side, h.radius) == (float(spec["side"]), None)
        else:
            assert (h.side, h.radius) == (None, float(spec["radius"]))
    m = d["material"]
    assert bits([s.material.young, s.material.poisson]) == bits([m["young"], m["poisson"]])
    assert s.material.density == m.get("density", 1100.0)
    assert all(isinstance(x, float) for x in (s.material.young, s.material.poisson, s.material.density))
    assert s.support.clamped == tuple(d.get("support", {}).get("clamped", ["bottom"]))
    assert s.probe.radius == float(d["probe"]["radius"]) and s.probe.mass == d["probe"].get("mass", 1.0)
    assert s.render.vertices == d["render"]["vertices"] and type(s.render.vertices) is int
    ref, r = d.get("reference", {}), s.reference
    assert r.h_probe == ref.get("h_probe", s.probe.radius / 8)
    assert r.h_wall == ref.get("h_wall", s.solid.min_wall / 4)
    assert r.h_max == ref.get("h_max", min(s.solid.size) / 10)
    assert r.grading == ref.get("grading", 0.2)
    assert all(isinstance(x, float) for x in (r.h_probe, r.h_wall, r.h_max, r.grading))
    for load, spec in zip(s.loads, d["loads"], strict=True):
        assert (load.name, load.kind) == (spec["name"], spec["kind"])
        assert isinstance(load.point, tuple) and bits(load.point) == bits(spec["point"])
        if load.kind == "force":
            assert bits(load.force) == bits(spec["force"]) and load.depths is None and load.steps == 1
        else:
            assert bits(load.depths) == bits(spec["depths"]) and load.force is None
            assert isinstance(load.depths, tuple) and load.steps == len(spec["depths"])


def test_parse_scene_names_the_given_path():
    text = (REPO / "tests/fixtures/good_scenes/minimal.toml").read_bytes()
    s = parse_scene(text, "some/where/minimal.toml")
    assert s.path == Path("some/where/minimal.toml") and s.name == "minimal"
    assert s.sha256 == hashlib.sha256(text).hexdigest()
    with pytest.raises(SceneError) as info:
        parse_scene(text.replace(b"poisson = 0.3", b"poisson = 0.5"), "some/where/minimal.toml")
    assert str(info.value) == ("some/where/minimal.toml: material.poisson = 0.5: must lie in the open "
                               "interval (-1, 0.5)")


def _fake_binary(tmp_path: Path, script: str) -> Path:
    exe = tmp_path / "skelbench"
    exe.write_text("#!/bin/sh\n" + script + "\n")
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    return exe


def test_the_binary_is_found_as_documented(tmp_path, monkeypatch):
    fake = _fake_binary(tmp_path, "exit 0")
    monkeypatch.setenv("SKELBENCH_BIN", str(fake))
    assert skelbench_binary() == fake
    monkeypatch.delenv("SKELBENCH_BIN")
    debug, release = tmp_path / "t/debug/skelbench", tmp_path / "t/release/skelbench"
    for exe, mtime in ((debug, 1_000_000), (release, 2_000_000)):
        exe.parent.mkdir(parents=True)
        exe.write_text("")
        exe.chmod(0o755)
        os.utime(exe, (mtime, mtime))
    monkeypatch.setenv("CARGO_TARGET_DIR", str(tmp_path / "t"))
    monkeypatch.setattr("fem_reference.scene.REPO", tmp_path / "no_repo")
    assert skelbench_binary() == release  # the newest
    os.utime(debug, (3_000_000, 3_000_000))
    assert skelbench_binary() == debug
    monkeypatch.setenv("CARGO_TARGET_DIR", str(tmp_path / "none"))
    monkeypatch.setenv("PATH", str(tmp_path))
    assert skelbench_binary() == fake
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    assert skelbench_binary() is None
    with pytest.raises(ReaderError) as info:
        load_scene(SUITE[0])
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{SUITE[0]}: skelbench: ")
    assert "`cargo build -p skelbench`" in message and info.value.field == "skelbench"


def test_a_missing_or_outdated_binary_is_one_line_saying_how_to_build_it(tmp_path, monkeypatch):
    monkeypatch.setenv("SKELBENCH_BIN", str(tmp_path / "nowhere"))
    with pytest.raises(ReaderError) as info:
        load_scene(SUITE[0])
    assert "cannot run" in str(info.value) and "cargo build -p skelbench" in str(info.value)
    # a binary from before `check --resolved`: clap's usage error, exit 2, nothing on stdout
    old = _fake_binary(tmp_path, "echo \"error: unexpected argument '--resolved' found\" >&2\n"
                                 "echo \"Usage: skelbench check\" >&2; exit 2")
    monkeypatch.setenv("SKELBENCH_BIN", str(old))
    with pytest.raises(ReaderError) as info:
        load_scene(SUITE[0])
    message = str(info.value)
    assert "\n" not in message and "exit status 2" in message and "Usage: skelbench check" in message
    assert "rebuild it with `cargo build -p skelbench`" in message
    # a document of another version is not read
    other = _fake_binary(tmp_path, "echo '{\"format\": \"skelbench-resolved-scene\", \"version\": 2}'")
    monkeypatch.setenv("SKELBENCH_BIN", str(other))
    with pytest.raises(ReaderError):
        load_scene(SUITE[0])
