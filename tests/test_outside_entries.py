"""Outside entries end to end: written by `skelbench_report`'s writers, scored and merged into a
report by `skelbench merge REPORT ENTRY_DIR... --out OUT` (reports/README.md, "Outside methods
in a report").

A short `skelbench run` of `box` (two built configurations) is the report. Two entries answer
every load case of `box`:

- `mine/kuhn-grid`: a field computed on a mesh of its own, a jittered grid of tetrahedra of
  the box (Kuhn's subdivision of its cubes) whose nodes take the reference field (sampled from
  the render surface), carried back to the render vertices by `transfer_field`, written by
  `write_displacements` with 0.9 x the reference force, and a declared cost beyond every budget
  (p99.9 0.5 s). Its field errors are computed here from the field written and the render mesh
  (the area-weighted formulas of reports/README.md, "Metrics"); the merged report must give them
  to 1e-9 relative, and a force error of 10 % (to 1e-9) at every indentation step.
- `vtu/reference`: the reference field itself, written with meshio as VTU files on the render
  mesh's points (one per force load; a PVD collection of one VTU per depth for an indentation),
  the reference forces in a forces CSV, and a declared cost below every other configuration's
  (p99.9 0.3 us, 100 bytes). It scores 0 on every metric (bound 1e-15) and becomes the verdict
  of every use of `box`; the verdict of the report before it is then the runner-up.

Both appear in the merged report's tables (summary.csv, metrics.csv, cost.csv, verdict.csv,
summary.md, index.html, tables/*.tex), marked as outside entries, and in its charts' CSV files;
the built configurations' rows keep their numbers; the report merged into is left as it was,
byte for byte. An entry whose field is one vertex short is refused in one line naming its
file; a name holding `<script>`, `&`, `%`, `_`, `"` and a comma, written by `write_entry`,
comes back out of summary.csv exactly and is escaped in the page and the LaTeX tables.
"""

from __future__ import annotations

import csv
import hashlib
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
# The package of this repository, not another copy installed elsewhere.
sys.path.insert(0, str(REPO / "python" / "skelbench_report"))
import skelbench_report  # noqa: E402
from skelbench_report.displacements import render_mesh, scene_load, write_displacements, write_entry, write_forces  # noqa: E402
from skelbench_report.transfer import transfer_field  # noqa: E402

assert Path(skelbench_report.__file__).resolve().is_relative_to(REPO), f"skelbench_report imported from {skelbench_report.__file__}, not from {REPO}"

SCENE = "box"
LOADS = ["force_center", "indent_center", "force_edge", "indent_edge"]
METHODS = ["zero", "halfspace/hertz"]
USES = ("hand", "eye", "both")
# p99.9 budgets (s) of the run: 100 ms, wide enough for a debug build's timing of
# `halfspace/hertz` (about 12 ms), narrower than the grid entry's declared 0.5 s.
BUDGETS = {"hand": 0.1, "eye": 0.1, "both": 0.1}
GRID = "mine/kuhn-grid"
VTU = "vtu/reference"
MARK = "(outside)"
# The same formulas on the same numbers: only the order of the sums' rounding differs.
FORMULA_BOUND = 1e-9
# The reference field written and read back exactly (float64 in base64, repr in CSV).
EXACT_BOUND = 1e-15
GRID_COST = {"precompute_s": 2.0, "update_median_s": 0.2, "update_p99_s": 0.4, "update_p999_s": 0.5, "memory_bytes": 5_000_000,
             "source": "declared for this test: slower than every budget"}
VTU_COST = {"precompute_s": 1e-3, "update_median_s": 1e-7, "update_p99_s": 2e-7, "update_p999_s": 3e-7, "memory_bytes": 100,
            "source": "declared for this test: cheaper than every built configuration"}


def reference(load: str) -> tuple[np.ndarray, np.ndarray]:
    """The reference's (S, V, 3) displacement (m) and (S, 3) force (N) of a load case of `box`."""
    doc = json.loads((REPO / "meshes" / SCENE / "reference" / f"{load}.json").read_text())
    return (np.array([s["displacement"] for s in doc["steps"]], dtype=float),
            np.array([s["force"] for s in doc["steps"]], dtype=float))


def vertex_areas(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """a_v (m²): a third of the areas of the render triangles with `v` as a corner."""
    p = vertices[triangles]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    a = np.zeros(len(vertices))
    for k in range(3):
        np.add.at(a, triangles[:, k], area / 3.0)
    return a


def field_errors(u: np.ndarray, ref: np.ndarray, a: np.ndarray) -> tuple[float, float]:
    """(rel_l2, dent_rel_l2) of one step, as reports/README.md "Metrics" defines them."""
    e2 = (((u - ref) ** 2).sum(axis=1))
    r2 = (ref ** 2).sum(axis=1)
    norm = np.sqrt(r2)
    dent = norm >= 0.10 * norm.max()
    return float(np.sqrt((a * e2).sum() / (a * r2).sum())), float(np.sqrt((a * e2)[dent].sum() / (a * r2)[dent].sum()))


def kuhn_box(size, n, jitter: float, seed: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Tetrahedra of the box [0, size]: n[0] x n[1] x n[2] cubes, six tetrahedra each (Kuhn's
    subdivision), the interior nodes moved by up to `jitter` of a cell at random (the boundary
    nodes stay on the box's faces)."""
    nx, ny, nz = n
    axes = [np.linspace(0.0, s, k + 1) for s, k in zip(size, n)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3).copy()
    idx = np.stack(np.meshgrid(*(np.arange(k + 1) for k in n), indexing="ij"), axis=-1).reshape(-1, 3)
    interior = ((idx > 0) & (idx < np.array(n))).all(axis=1)
    rng = np.random.default_rng(seed)
    pts[interior] += rng.uniform(-jitter, jitter, (int(interior.sum()), 3)) * (np.array(size) / np.array(n))
    node = lambda i, j, k: (i * (ny + 1) + j) * (nz + 1) + k
    i, j, k = (a.ravel() for a in np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"))
    corner = [node(i + (c >> 2 & 1), j + (c >> 1 & 1), k + (c & 1)) for c in range(8)]
    paths = [(4, 6), (4, 5), (2, 6), (2, 3), (1, 5), (1, 3)]
    return pts, np.concatenate([np.stack([corner[0], corner[a], corner[b], corner[7]], axis=1) for a, b in paths])


def tree_digest(folder: Path) -> dict[str, str]:
    """SHA-256 of every file under `folder`, by relative path."""
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.rglob("*")) if p.is_file()}


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def label(cell: str) -> str:
    """A method cell without the outside entries' mark."""
    return cell[: -len(MARK)].rstrip() if cell.endswith(MARK) else cell


def write_grid_entry(folder: Path) -> dict:
    """Entry `mine/kuhn-grid`; returns per load its (S, V, 3) field at the render vertices."""
    vertices, triangles, _ = render_mesh(SCENE, REPO)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    points, tets = kuhn_box(hi - lo, (20, 12, 12), jitter=0.3)
    points += lo
    folder.mkdir()
    fields, answers, distances = {}, [], []
    for load in LOADS:
        u, f = reference(load)
        # The method's own nodal field: the reference's, sampled from the render surface (the
        # interior nodes take it at their closest surface point; they carry no weight at the
        # render vertices, which all lie on the box's faces).
        own, _ = transfer_field(vertices, triangles, u, points, axis=1, tolerance=np.inf)
        carried, report = transfer_field(points, tets, own, vertices, axis=1, strict=True)
        distances.append(report.max)
        fields[load] = carried
        name = f"{load}.json"
        write_displacements(folder / name, SCENE, load, {"displacement": carried, "force": 0.9 * f}, method=GRID, root=REPO)
        answers.append({"scene": SCENE, "load": load, "file": name})
    print(f"{GRID}: {len(tets)} tetrahedra, {len(points)} nodes; render vertices to the grid: max {max(distances):.1e} m (bound 1e-12 m)")
    assert max(distances) <= 1e-12
    write_entry(folder, GRID, "P1 field on a jittered Kuhn grid of the box (5 mm cubes, six tetrahedra each), carried to the render vertices", answers, GRID_COST)
    return fields


def write_vtu_entry(folder: Path) -> None:
    """Entry `vtu/reference`: the reference field as VTU (PVD per indentation), forces as CSV."""
    import meshio  # a pinned requirement (fem_reference/requirements.txt)
    vertices, triangles, _ = render_mesh(SCENE, REPO)
    folder.mkdir()
    answers = []

    def vtu(name: str, u: np.ndarray) -> str:
        mesh = meshio.Mesh(vertices, [("triangle", triangles)], point_data={"displacement": u})
        meshio.write(folder / name, mesh, file_format="vtu", binary=True, compression=None)
        return name

    for load in LOADS:
        u, f = reference(load)
        case = scene_load(SCENE, load, REPO)
        if case["kind"] == "force":
            answers.append({"scene": SCENE, "load": load, "file": vtu(f"{load}.vtu", u[0])})
            continue
        sets = "\n".join(f'    <DataSet timestep="{k}" part="0" file="{vtu(f"{load}_{k}.vtu", u[k])}"/>' for k in range(len(u)))
        (folder / f"{load}.pvd").write_text(
            f'<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n  <Collection>\n{sets}\n  </Collection>\n</VTKFile>\n',
            encoding="utf-8",
        )
        write_forces(folder / f"{load}.forces.csv", f)
        answers.append({"scene": SCENE, "load": load, "file": f"{load}.pvd", "forces": f"{load}.forces.csv"})
    write_entry(folder, VTU, "the reference field written as VTU by meshio, the reference forces as CSV", answers, VTU_COST)


def run(skelbench: Path, out: Path) -> Path:
    """`skelbench run` of METHODS on SCENE (as tests/conftest.py's `run_report`) with the budgets
    BUDGETS, so that `halfspace/hertz`, timed in a debug build, is the hand's verdict before the
    merge."""
    cmd = [str(skelbench), "run", "--scene", SCENE]
    for m in METHODS:
        cmd += ["--method", m]
    for use, seconds in BUDGETS.items():
        cmd += ["--budget", f"{use}={seconds}"]
    cmd += ["--updates", "1000", "--warmup", "0", "--no-charts", "--vertices", "--quiet", "--out", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=3600)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return out


@pytest.fixture(scope="module")
def merged(skelbench, tmp_path_factory):
    """(report, its digest before the merge, merged report, the grid entry's fields)."""
    base = tmp_path_factory.mktemp("outside")
    report = run(skelbench, base / "report")
    before = tree_digest(report)
    fields = write_grid_entry(base / "grid")
    write_vtu_entry(base / "vtu")
    out = base / "merged"
    cmd = [str(skelbench), "merge", str(report), str(base / "grid"), str(base / "vtu"), "--out", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=3600)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return report, before, out, fields


def test_the_report_merged_into_is_left_as_it_was(merged):
    report, before, out, _ = merged
    after = tree_digest(report)
    print(f"{len(before)} files of the report before the merge, {len(after)} after; {len(tree_digest(out))} in the merged report")
    assert after == before
    assert (out / "COMPLETE").exists() and (out / "results.json").exists()


def test_the_grid_entry_scores_the_errors_of_the_field_it_wrote(merged):
    _, _, out, fields = merged
    vertices, triangles, _ = render_mesh(SCENE, REPO)
    a = vertex_areas(vertices, triangles)
    rows = {(r["load"], int(r["step"])): r for r in read_rows(out / "metrics.csv") if r["scene"] == SCENE and label(r["method"]) == GRID}
    assert sorted(rows) == sorted((load, k) for load in LOADS for k in range(len(reference(load)[0]))), f"{GRID}'s metrics.csv rows: {sorted(rows)}"
    worst = {"rel_l2": 0.0, "dent_rel_l2": 0.0, "force_error": 0.0}
    want_all = []
    for load in LOADS:
        u, _ = reference(load)
        for k in range(len(u)):
            row = rows[(load, k)]
            want = field_errors(fields[load][k], u[k], a)
            want_all.append(want[0])
            for col, w in zip(("rel_l2", "dent_rel_l2"), want):
                got = float(row[col])
                worst[col] = max(worst[col], abs(got - w) / w)
                assert abs(got - w) <= FORMULA_BOUND * w, f"{load} step {k}: {col} = {got}, computed here {w}"
            assert row["failure"] == "", f"{load} step {k}: {row['failure']}"
            if load.startswith("indent"):
                worst["force_error"] = max(worst["force_error"], abs(float(row["force_error"]) - 0.1))
                assert abs(float(row["force_error"]) - 0.1) <= FORMULA_BOUND, f"{load} step {k}: force_error = {row['force_error']}"
    summary = [r for r in read_rows(out / "summary.csv") if r["scene"] == SCENE and label(r["method"]) == GRID]
    assert len(summary) == 1, f"{GRID}: {len(summary)} rows in summary.csv"
    mean = float(np.mean(want_all))
    assert abs(float(summary[0]["rel_l2_mean"]) - mean) <= FORMULA_BOUND * mean
    assert abs(float(summary[0]["rel_l2_worst"]) - max(want_all)) <= FORMULA_BOUND * max(want_all)
    print(f"{GRID}: rel_l2 per step {min(want_all):.4%} .. {max(want_all):.4%} (mean {mean:.4%}), computed here; "
          f"largest relative deviation of the merged report: rel_l2 {worst['rel_l2']:.1e}, dent_rel_l2 {worst['dent_rel_l2']:.1e} "
          f"(bound {FORMULA_BOUND:.0e}); |force_error - 10 %| <= {worst['force_error']:.1e}")
    # The field is not the reference's: the test would not tell a copy from a transfer otherwise.
    assert min(want_all) > 1e-3


def test_the_vtu_entry_scores_zero_and_carries_its_declared_cost(merged):
    _, _, out, _ = merged
    rows = [r for r in read_rows(out / "metrics.csv") if r["scene"] == SCENE and label(r["method"]) == VTU]
    assert len(rows) == sum(len(reference(load)[0]) for load in LOADS), f"{VTU}: {len(rows)} metrics.csv rows"
    worst = 0.0
    for r in rows:
        cols = ["rel_l2", "dent_rel_l2", "far_rel_l2", "max_error"] + (["force_error", "stiffness_error"] if r["kind"] == "indent" else [])
        for col in cols:
            assert r[col] != "", f"{r['load']} step {r['step']}: {col} is empty"
            worst = max(worst, float(r[col]))
        assert r["failure"] == ""
    print(f"{VTU}: largest error over {len(rows)} steps and every metric {worst:.1e} (bound {EXACT_BOUND:.0e})")
    assert worst <= EXACT_BOUND
    cost = [r for r in read_rows(out / "cost.csv") if r["scene"] == SCENE and label(r["method"]) == VTU]
    assert len(cost) == 1, f"{VTU}: {len(cost)} rows in cost.csv"
    for col, key in (("p999_s", "update_p999_s"), ("p99_s", "update_p99_s"), ("median_s", "update_median_s"), ("precompute_s", "precompute_s"), ("memory_bytes", "memory_bytes")):
        assert float(cost[0][col]) == pytest.approx(VTU_COST[key], rel=1e-12), f"cost.csv {col} = {cost[0][col]}, declared {VTU_COST[key]}"


def test_the_built_configurations_keep_their_rows(merged):
    report, _, out, _ = merged
    for table in ("summary.csv", "metrics.csv", "cost.csv"):
        old = {(r["scene"], r["method"], r.get("load"), r.get("step")): r for r in read_rows(report / table)}
        new = {(r["scene"], r["method"], r.get("load"), r.get("step")): r for r in read_rows(out / table)}
        assert set(old) <= set(new), f"{table}: rows lost: {sorted(set(old) - set(new))[:3]}"
        skip = {"vertices_file"}
        changed = [(k, c) for k in old for c in old[k] if c not in skip and old[k][c] != new[k][c]]
        assert not changed, f"{table}: built configurations' cells changed by the merge: {changed[:5]}"
        added = {label(m) for (_, m, _, _) in set(new) - set(old)}
        print(f"{table}: {len(old)} rows kept cell for cell, rows added for {sorted(added)}")
        assert added == {GRID, VTU}


def test_the_verdict_is_recomputed_with_the_entries(merged):
    report, _, out, _ = merged
    old = {r["use"]: r for r in read_rows(report / "verdict.csv") if r["scene"] == SCENE}
    new = {r["use"]: r for r in read_rows(out / "verdict.csv") if r["scene"] == SCENE}
    assert set(old) == set(new) == set(USES)
    # The run's budgets are the merged report's; the hand's verdict before is a built one.
    assert {u: float(new[u]["budget_s"]) for u in USES} == BUDGETS
    assert old["hand"]["cheapest"] == "halfspace/hertz", f"the hand's verdict before the merge is {old['hand']['cheapest']!r}"
    for use in USES:
        o, n = old[use], new[use]
        print(f"{SCENE}/{use}: before {o['cheapest'] or '-'} (judged {o['judged']}, meeting {o['meeting']}), "
              f"after {n['cheapest'] or '-'} (runner-up {n['runner_up'] or '-'}, judged {n['judged']}, meeting {n['meeting']})")
        assert label(n["cheapest"]) == VTU, f"{use}: the verdict is {n['cheapest']!r}, expected {VTU}"
        assert label(n["runner_up"]) == o["cheapest"], f"{use}: runner-up {n['runner_up']!r}, the verdict before was {o['cheapest']!r}"
        assert int(n["judged"]) == int(o["judged"]) + 2, "both entries declare a cost and answer every step: both are judged"
        assert int(n["meeting"]) == int(o["meeting"]) + 1, f"only {VTU} meets {use} ({GRID} is beyond every budget)"
        assert n["cheapest_p999_s"] != "" and float(n["cheapest_p999_s"]) == pytest.approx(VTU_COST["update_p999_s"], rel=1e-12)
        assert GRID not in {label(n["cheapest"]), label(n["runner_up"])}


def test_the_entries_are_in_every_table_marked_as_outside(merged):
    _, _, out, _ = merged
    texts = {"summary.md": (out / "summary.md").read_text(encoding="utf-8"), "index.html": (out / "index.html").read_text(encoding="utf-8")}
    for tex in sorted((out / "tables").glob("*.tex")):
        texts[f"tables/{tex.name}"] = tex.read_text(encoding="utf-8")
    for need in ("summary.md", "index.html", "tables/headline.tex", "tables/verdict.tex"):
        assert need in texts, f"the merged report has no {need}"
    for name in (GRID, VTU):
        marked = [f for f, t in texts.items() if f"{name} {MARK}" in t]
        print(f"{name} {MARK} in: {', '.join(marked)}")
        for need in ("summary.md", "index.html", "tables/headline.tex"):
            assert need in marked, f"{need} does not name {name} {MARK}"
    assert f"{VTU} {MARK}" in texts["tables/verdict.tex"], "the verdict table does not name the new verdict as an outside entry"
    summary = read_rows(out / "summary.csv")
    assert {label(r["method"]) for r in summary if r["scene"] == SCENE} == {"zero/field", "halfspace/hertz", GRID, VTU}
    assert {r["method"]: r["outside"] for r in summary if r["scene"] == SCENE} == {"zero/field": "false", "halfspace/hertz": "false", GRID: "true", VTU: "true"}
    # The package reads the merged report as a report of its format, `outside` typed.
    r = skelbench_report.read(out)
    assert {row["method"]: row["outside"] for row in r.summary} == {"zero/field": False, "halfspace/hertz": False, GRID: True, VTU: True}


def test_the_entries_are_in_the_charts_data(merged):
    """Every chart of the merged report that draws the built configurations draws the entries,
    at their declared p99.9, but those of counted work (`*_flops_*`: an entry counts no
    floating-point operations). The run is made with --no-charts, so it has no depth sweeps
    and no error map: the merged report has no `force_SCENE` or `map_SCENE` chart."""
    _, _, out, fields = merged
    charts = out / "charts"
    assert charts.is_dir(), "the merged report has no charts"
    vertices, triangles, _ = render_mesh(SCENE, REPO)
    a = vertex_areas(vertices, triangles)
    grid_mean = float(np.mean([field_errors(fields[load][k], u[k], a)[0] for load in LOADS for u in [reference(load)[0]] for k in range(len(u))]))
    pareto = {label(r["method"]): r for r in read_rows(charts / f"pareto_field_{SCENE}.csv") if r["series"] == "method"}
    print(f"pareto_field_{SCENE}.csv: " + "; ".join(f"{m} at {r['update_s']} s, {r['error_percent']} %" for m, r in sorted(pareto.items())))
    assert {GRID, VTU} <= set(pareto)
    assert float(pareto[GRID]["update_s"]) == pytest.approx(GRID_COST["update_p999_s"], rel=1e-12)
    assert float(pareto[VTU]["update_s"]) == pytest.approx(VTU_COST["update_p999_s"], rel=1e-12)
    assert abs(float(pareto[GRID]["error_percent"]) - 100 * grid_mean) <= FORMULA_BOUND * 100 * grid_mean, f"{GRID}: mean rel_l2 computed here {grid_mean:.6%}"
    assert float(pareto[VTU]["error_percent"]) <= 100 * EXACT_BOUND
    checked = []
    for csv_file in sorted(charts.glob("*.csv")):
        text = csv_file.read_text(encoding="utf-8")
        if "halfspace/hertz" in text and "_flops_" not in csv_file.name:
            assert GRID in text and VTU in text, f"{csv_file.name} draws the built configurations but not the entries"
            checked.append(csv_file.name)
    print(f"the entries are drawn in {', '.join(checked)}")
    assert {f"pareto_field_{SCENE}.csv", f"pareto_force_{SCENE}.csv", "pareto_field_pooled.csv", "profile_hand.csv", "profile_eye.csv", "profile_both.csv"} <= set(checked)


def test_an_entry_with_a_field_of_the_wrong_vertex_count_is_refused_naming_its_file(skelbench, merged, tmp_path):
    report, before, _, _ = merged
    u, _ = reference("force_center")
    np.save(tmp_path / "force_center.npy", np.ascontiguousarray(u[0][:-1]))  # one vertex short
    write_entry(tmp_path, "npy/short", "one render vertex missing", [{"scene": SCENE, "load": "force_center", "file": "force_center.npy"}])
    out = tmp_path / "merged"
    cmd = [str(skelbench), "merge", str(report), str(tmp_path), "--out", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    message = done.stderr.strip()
    print(f"exit {done.returncode}: {message}")
    assert done.returncode == 2, f"exit {done.returncode}, expected 2 (bad input):\n{done.stdout}\n{done.stderr}"
    assert "force_center.npy" in message and "1964" in message and "1965" in message
    assert len(message.splitlines()) == 1, "the refusal is one line"
    assert not (out / "COMPLETE").exists()
    assert tree_digest(report) == before


HOSTILE = 'x<script>&%_"/a,b'


def test_a_hostile_name_written_by_write_entry_is_data_in_the_merged_report(skelbench, merged, tmp_path):
    """The name goes through entry.toml as written (tomllib and the Rust reader agree on it) and
    comes back out of summary.csv exactly; the page and the LaTeX tables escape it."""
    report, before, _, _ = merged
    u, _ = reference("force_center")
    np.save(tmp_path / "force_center.npy", np.ascontiguousarray(u[0]))
    entry_dir = tmp_path / "entry"
    entry_dir.mkdir()
    (entry_dir / "force_center.npy").write_bytes((tmp_path / "force_center.npy").read_bytes())
    write_entry(entry_dir, HOSTILE, f"described as {HOSTILE}", [{"scene": SCENE, "load": "force_center", "file": "force_center.npy"}])
    out = tmp_path / "merged"
    cmd = [str(skelbench), "merge", str(report), str(entry_dir), "--out", str(out), "--no-charts"]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    names = [r["method"] for r in read_rows(out / "summary.csv")]
    print(f"summary.csv methods: {names}")
    assert HOSTILE in names
    html = (out / "index.html").read_text(encoding="utf-8")
    assert "<script>&" not in html and "x&lt;script&gt;&amp;%_" in html
    for tex in sorted((out / "tables").glob("*.tex")):
        text = tex.read_text(encoding="utf-8")
        assert "<script>&%_" not in text, f"{tex.name}: the name is not escaped"
    # `_` is set as `\_` or as the typewriter glyph `{\ttfamily\char95}` (skelbench_report::tex).
    headline = (out / "tables" / "headline.tex").read_text(encoding="utf-8")
    escaped = [r"x\textless{}script\textgreater{}\&\%" + u for u in (r"\_", r"{\ttfamily\char95}")]
    assert any(e in headline for e in escaped), "headline.tex: <, >, &, % and _ of the name are not escaped"
    assert tree_digest(report) == before
