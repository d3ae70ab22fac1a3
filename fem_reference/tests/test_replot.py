"""The study figures redrawn from their committed JSON (large deformation, locking): the figure
CSV holds exactly the points drawn, the chart style is the shared one, zeros on a log axis are
drawn at the floor, legends stay outside the data, and reruns are byte-stable."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from fem_reference import chart_style as cs
from fem_reference import locking
from fem_reference.large_deformation import study as large_deformation
from fem_reference.large_deformation import study_convergence

REPO = Path(__file__).resolve().parents[2]
LD = sorted((REPO / "reports" / "large_deformation").glob("*.json"))
LOCK = REPO / "reports" / "locking" / "lame_locking.json"
#: every committed figure's JSON with the module that draws it (a study, or the comparison of
#: a study on several meshes)
STUDIES = [(study_convergence if "crossing" in json.loads(p.read_text()) else large_deformation, p)
           for p in LD] + [(locking, LOCK)]


def _series_lines(fig):
    return [ln for ax in fig.axes for ln in ax.get_lines()
            if (ln.get_gid() or "").startswith("series:")]


def _points_of_lines(fig) -> dict:
    """{(panel, series): [(x, y), ...]} read back from the figure's Line2D objects."""
    out = {}
    for ln in _series_lines(fig):
        _, panel, series = ln.get_gid().split(":", 2)
        series = series.removesuffix(":floor")
        xs, ys = ln.get_data()
        out.setdefault((panel, series), []).extend(zip(map(float, xs), map(float, ys)))
    return {k: sorted(v) for k, v in out.items()}


def _points_of_rows(rows) -> dict:
    out = {}
    for r in rows:
        out.setdefault((r["panel"], r["series"]), []).append((r["x"], r["y"]))
    return {k: sorted(v) for k, v in out.items()}


@pytest.mark.parametrize("module,path", STUDIES, ids=lambda v: getattr(v, "stem", ""))
def test_figure_csv_holds_exactly_the_plotted_points(module, path, tmp_path):
    doc = json.loads(path.read_text())
    fig, data = module.draw(doc)
    drawn = _points_of_lines(fig)
    assert drawn, "no data series drawn"
    stem = tmp_path / path.stem
    written = cs.save(fig, stem, data)
    assert [p.name for p in written] == [f"{path.stem}.{e}" for e in ("svg", "pdf", "png")] + [
        f"{path.stem}_figure.csv"]
    rows = cs.read_csv(tmp_path / f"{path.stem}_figure.csv")
    assert _points_of_rows(rows) == drawn  # exactly: the CSV keeps every digit (repr)
    n_points = sum(len(v) for v in drawn.values())
    print(f"{path.name}: {n_points} points in {len(drawn)} series")


@pytest.mark.parametrize("module,path", STUDIES, ids=lambda v: getattr(v, "stem", ""))
def test_series_take_the_shared_chart_style(module, path):
    doc = json.loads(path.read_text())
    fig, data = module.draw(doc)
    styles = {}
    if module is locking:
        rows = doc["rows"]
        styles = {f"{lab} ({rows[0][dofs]} DOFs)": st for _, dofs, lab, st in locking.SERIES}
    elif module is study_convergence:
        styles = study_convergence.series_styles(doc)
        for label, st in list(styles.items()):  # the error bars' caps: the series' colour
            styles[f"{label} -"] = styles[f"{label} +"] = st
    else:
        for name in (doc.get("skelbench") or {}).get("methods", {}):
            styles[f"skelbench {name}"] = name
        styles.update({"linear P2 reference": "reference/linear",
                       "neo-Hookean P2": "reference/neo-hookean",
                       "neo-Hookean P2 (dead load)": "reference/neo-hookean",
                       "linear P2, deformed-shape gap": large_deformation.DEFORMED_GAP_STYLE})
    seen = 0
    for ln in _series_lines(fig):
        series = ln.get_gid().split(":", 2)[2]
        if series.endswith(":floor"):
            assert ln.get_marker() == cs.FLOOR_MARKER
            continue
        color, marker = cs.style(styles[series])
        assert ln.get_color() == color, series
        if series.endswith((" -", " +")):  # an error bar's caps
            assert ln.get_marker() == "_", series
        else:
            assert ln.get_marker() == cs.MARKERS[marker], series
        seen += 1
    assert seen == len({(r["panel"], r["series"]) for r in data.rows})


def test_a_zero_force_on_a_log_axis_is_drawn_at_the_floor_and_flagged():
    path = REPO / "reports" / "large_deformation" / "one_square_hole_indent_center.json"
    doc = json.loads(path.read_text())
    m = doc["skelbench"]["methods"]["green/p1-h5mm"]
    assert m["force_N"][0] == 0.0  # the committed study has a zero force there
    fig, data = large_deformation.draw(doc)
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    floor = ax.get_ylim()[0]
    flagged = [r for r in data.rows if r["at_floor"]]
    assert [(r["series"], r["x"], r["value"]) for r in flagged] == [
        ("skelbench green/p1-h5mm", 1e3 * m["depths_m"][0], 0.0)]
    assert flagged[0]["y"] == floor
    fl = [ln for ln in ax.get_lines() if ln.get_gid() == "series:force:skelbench green/p1-h5mm:floor"]
    assert len(fl) == 1 and list(fl[0].get_ydata()) == [floor]
    # the floor is a round decade below every positive force drawn
    positive = [r["y"] for r in data.rows if r["panel"] == "force" and not r["at_floor"]]
    assert np.log10(floor) == round(np.log10(floor)) and floor < min(positive)


def test_log_axes_are_labelled_in_decades_with_minor_ticks():
    from matplotlib.ticker import LogFormatterSciNotation

    fig, _ = locking.draw(json.loads(LOCK.read_text()))
    ax = fig.axes[0]
    for axis in (ax.xaxis, ax.yaxis):
        assert isinstance(axis.get_major_formatter(), LogFormatterSciNotation)
        assert len(axis.get_minorticklocs()) > 0


@pytest.mark.parametrize("module,path", STUDIES, ids=lambda v: getattr(v, "stem", ""))
def test_legends_sit_outside_the_axes(module, path):
    fig, _ = module.draw(json.loads(path.read_text()))
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    n = 0
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is None:
            continue
        a, b = ax.get_window_extent(r), leg.get_window_extent(r)
        overlap_w = min(a.x1, b.x1) - max(a.x0, b.x0)
        overlap_h = min(a.y1, b.y1) - max(a.y0, b.y0)
        assert overlap_w <= 0 or overlap_h <= 0, f"legend over the axes of {path.name}"
        # nor over the axis' tick labels and axis label
        tight = ax.get_tightbbox(r, bbox_extra_artists=[])
        assert b.y1 <= tight.y0 + 1 or b.x0 >= tight.x1 - 1, f"legend over the labels of {path.name}"
        n += 1
    assert n >= 1


def test_replot_writes_the_figures_byte_stable_and_leaves_the_data(tmp_path):
    src = REPO / "reports" / "large_deformation"
    d = tmp_path / "ld"
    d.mkdir()
    for p in src.glob("box_indent_center_shaft_h3.*"):
        shutil.copy(p, d / p.name)
    data_csv = (d / "box_indent_center_shaft_h3.csv").read_bytes()
    data_json = (d / "box_indent_center_shaft_h3.json").read_bytes()
    large_deformation.replot(d, log=lambda *_: None)
    first = {p.name: p.read_bytes() for p in d.glob("box_indent_center_shaft_h3*")}
    large_deformation.replot(d, log=lambda *_: None)
    second = {p.name: p.read_bytes() for p in d.glob("box_indent_center_shaft_h3*")}
    assert first == second
    assert (d / "box_indent_center_shaft_h3.csv").read_bytes() == data_csv
    assert (d / "box_indent_center_shaft_h3.json").read_bytes() == data_json
    for ext in ("svg", "pdf", "png"):
        assert len(first[f"box_indent_center_shaft_h3.{ext}"]) < 1 << 20
    assert b"<dc:date>" not in first["box_indent_center_shaft_h3.svg"]
    assert b"CreationDate" not in first["box_indent_center_shaft_h3.pdf"]


def test_replot_entry_points(tmp_path):
    d = tmp_path / "lk"
    d.mkdir()
    shutil.copy(LOCK, d / LOCK.name)
    assert locking.main(["--replot", str(d)]) == 0
    assert {p.name for p in d.iterdir()} == {"lame_locking.json", "lame_locking.svg",
                                             "lame_locking.png", "lame_locking.pdf",
                                             "lame_locking_figure.csv"}
    assert large_deformation.main(["replot", str(tmp_path / "empty")]) == 2
    assert locking.main(["--replot", str(tmp_path / "empty")]) == 2
