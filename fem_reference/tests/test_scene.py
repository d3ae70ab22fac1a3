"""The Python scene reader against the shared fixtures (``tests/fixtures/bad_scenes``, whose
first line is ``# expect: FIELD_PATH``), the good scenes, and the default suite.

Run from ``fem_reference/``: ``python -m pytest tests/test_scene.py``.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from fem_reference.scene import SceneError, load_scene, parse_scene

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
    assert GOOD and len(SUITE) == 5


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
    """The 1e-12..1e12 bounds both readers enforce are written in SCHEMA.md."""
    from fem_reference.scene import MAX_MAGNITUDE, MIN_MAGNITUDE

    assert (MAX_MAGNITUDE, MIN_MAGNITUDE) == (1e12, 1e-12)
    schema = " ".join((REPO / "meshes/scenes/SCHEMA.md").read_text().split())
    assert "must be finite and at most `1e12` in magnitude" in schema
    assert "must also be at least `1e-12`" in schema
    assert "must be `0` or at least `1e-12` in magnitude" in schema
    rust = (REPO / "crates/scene/src/validate.rs").read_text()
    assert "pub const MAX_MAGNITUDE: f64 = 1e12;" in rust and "pub const MIN_MAGNITUDE: f64 = 1e-12;" in rust


@pytest.mark.parametrize("path", GOOD + SUITE, ids=lambda p: p.stem)
def test_good_scene_parses(path: Path):
    scene = load_scene(path)
    assert scene.sha256 == hashlib.sha256(path.read_bytes()).hexdigest()
    assert scene.path == path
    assert len(scene.feature_points()) == 8 + 8 * len(scene.solid.holes)


def test_default_suite_resolves_documented_defaults():
    counts = {"box": 8, "one_square_hole": 16, "one_round_hole": 16, "two_square_holes": 24, "two_round_holes": 24}
    for path in SUITE:
        s = load_scene(path)
        assert s.name == path.stem
        assert len(s.feature_points()) == counts[s.name]
        assert [l.name for l in s.loads] == ["force_center", "indent_center", "force_edge", "indent_edge"]
        assert s.material.density == 1100.0 and s.probe.mass == 1.0
        assert s.support.clamped == ("bottom",)
        assert s.reference.h_probe == s.probe.radius / 8
        assert s.reference.h_wall == s.solid.min_wall / 4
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


def _binary() -> Path | None:
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for profile in ("debug", "release"):
        exe = target / profile / "skelbench"
        if exe.exists():
            return exe
    return shutil.which("skelbench") and Path(shutil.which("skelbench"))


# Skipped only outside CI: scripts/test.sh builds the binary (cargo test) before pytest runs.
@pytest.mark.skipif(_binary() is None and not os.environ.get("CI"),
                    reason="the skelbench binary is not built (cargo build -p skelbench)")
def test_same_messages_as_the_rust_reader():
    """Both readers give the same message for every fixture, except the position that only the
    Rust reader knows for a wrong type (' (line L, column C)' after the field) and the wording of
    the parsers' own syntax and type messages."""
    exe = _binary()
    for path in BAD:
        out = subprocess.run([exe, "check", str(path)], capture_output=True, text=True, cwd=REPO)
        assert out.returncode == 2, out
        rust = out.stderr.strip()
        with pytest.raises(SceneError) as info:
            load_scene(path)
        python = str(info.value)
        field = info.value.field
        assert rust.startswith(f"{path}: {field}"), (rust, python)
        if field == "toml" or ": invalid " in python:
            continue
        assert rust == python

