"""The one chart style: the Python resolution of a label (fem_reference.chart_style) against the
Rust side's (`crates/report/examples/chart_style.rs`), and the shade and hash arithmetic worked by
hand.

The Rust example is built by `cargo test -p skelbench-report` into
`$CARGO_TARGET_DIR/debug/examples/chart_style` (default `target/`). Without it the comparison
fails, unless `SKELBENCH_NO_RUST=1`, where it is skipped.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from fem_reference import chart_style
from fem_reference.chart_style import ChartStyle, fnv1a64, shade

REPO = Path(__file__).resolve().parents[1]

#: Labels the table does not list: unlisted configurations of listed families, unlisted
#: families (one without a slash, one with a non-ASCII configuration).
UNLISTED = ("frame/not-listed", "mass-spring/h3mm-ie", "reference/p1-h", "fem-p3/h2mm",
            "solo", "newfamily/ν-0.499")


def rust_styles(labels) -> dict[str, dict]:
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    exe = target / "debug" / "examples" / "chart_style"
    if not exe.exists():
        if os.environ.get("SKELBENCH_NO_RUST") == "1":
            pytest.skip(f"SKELBENCH_NO_RUST=1 and {exe} absent")
        pytest.fail(f"{exe} is missing: build it with `cargo test -p skelbench-report` (or "
                    f"`cargo build -p skelbench-report --example chart_style`); set "
                    f"SKELBENCH_NO_RUST=1 to skip the cross-language comparison")
    out = subprocess.run([str(exe), *labels], capture_output=True, text=True, check=True)
    lines = [json.loads(line) for line in out.stdout.splitlines() if line.strip()]
    assert len(lines) == len(labels), out.stdout
    return {d["label"]: d for d in lines}


def test_every_label_matches_the_rust_side():
    table = ChartStyle.from_toml(chart_style.TOML_PATH)
    labels = table.labels() + list(UNLISTED)
    assert len(table.labels()) >= 28  # every family's configurations were read
    rust = rust_styles(labels)
    mismatches = []
    for label in labels:
        color, marker = table.style(label)
        r = rust[label]
        if (color, marker) != (r["color"], r["marker"]):
            mismatches.append(f"{label}: Python {color} {marker}, Rust {r['color']} {r['marker']}")
    print(f"{len(labels)} labels compared, {len(mismatches)} differ")
    assert not mismatches, "\n".join(mismatches)


def test_fnv1a64_reference_vectors():
    # the FNV reference test vectors (Fowler, Noll, Vo: "FNV hash", test suite of fnv_test.c)
    assert fnv1a64("") == 0xCBF29CE484222325
    assert fnv1a64("a") == 0xAF63DC4C8601EC8C
    assert fnv1a64("foobar") == 0x85944171F73967E8


def test_shade_worked_by_hand():
    # frame's hue #0072B2 = (0, 114, 178)
    assert shade("#0072B2", 0) == "#0072B2"
    # s = 1: 114 * 0.78 = 88.92 -> 89 = 0x59; 178 * 0.78 = 138.84 -> 139 = 0x8B
    assert shade("#0072B2", 1) == "#00598B"
    # s = 2: 0.78^2 = 0.6084; 114 * 0.6084 = 69.3576 -> 69 = 0x45; 178 * 0.6084 = 108.2952 -> 108
    assert shade("#0072B2", 2) == "#00456C"
    # s = -1: 255 - 255 * 0.78 = 56.1 -> 56 = 0x38; 255 - 141 * 0.78 = 145.02 -> 145 = 0x91;
    # 255 - 77 * 0.78 = 194.94 -> 195 = 0xC3
    assert shade("#0072B2", -1) == "#3891C3"
    # ties round away from zero (not to even): 75 * 0.78 = 58.5 -> 59 = 0x3B
    assert shade("#4B4B4B", 1) == "#3B3B3B"
    # 255 - 75 * 0.78 = 196.5 -> 197 = 0xC5
    assert shade("#b4b4b4", -1) == "#C5C5C5"
    # black stays black when darkened; white stays white when lightened
    assert shade("#000000", 3) == "#000000" and shade("#FFFFFF", -3) == "#FFFFFF"


def test_resolution_rules_on_a_small_table(tmp_path):
    p = tmp_path / "style.toml"
    p.write_text('version = 1\nfallback_markers = ["circle", "square", "star"]\n'
                 'fallback_hues = ["#112233", "#445566"]\n'
                 '[families.f]\nhue = "#0072B2"\n[families.f.configs]\n'
                 'a = { shade = 1, marker = "cross" }\n')
    t = ChartStyle.from_toml(p)
    assert t.style("f/a") == ("#00598B", "cross")
    # unlisted configuration: the family's hue, the marker by the label's hash
    assert t.style("f/b") == ("#0072B2", ["circle", "square", "star"][fnv1a64("f/b") % 3])
    # unlisted family: hue by the family's hash, marker by the label's
    assert t.style("g/a/b") == (["#112233", "#445566"][fnv1a64("g") % 2],
                                ["circle", "square", "star"][fnv1a64("g/a/b") % 3])
    assert t.style("g") == (["#112233", "#445566"][fnv1a64("g") % 2],
                            ["circle", "square", "star"][fnv1a64("g") % 3])


def test_bad_tables_are_refused_in_one_line(tmp_path):
    p = tmp_path / "style.toml"
    p.write_text('fallback_markers = ["circle", "hexagon"]\nfallback_hues = ["#000000"]\n')
    with pytest.raises(ValueError, match=r"fallback_markers: unknown marker 'hexagon'"):
        ChartStyle.from_toml(p)
    p.write_text('fallback_hues = ["#000000"]\n')
    with pytest.raises(ValueError, match=r"`fallback_markers` is missing"):
        ChartStyle.from_toml(p)


def test_every_listed_marker_has_a_matplotlib_marker():
    table = chart_style.default()
    for label in table.labels():
        assert chart_style.MARKERS[table.style(label)[1]]
