"""`skelbench score` reproduces the run's figures for a field written outside the crates.

A plain-Python writer (json, hashlib, tomllib; nothing from the crates) writes
`skelbench-displacements` files, version 2 (reports/README.md, "Scoring your own
displacements"):
- the per-vertex fields of a run's own output (`vertices/SCENE/LOAD/FAMILY-CONFIG.json`, in
  the same format) re-written by this writer, for three methods on every load case of `box`;
- the zero field, written from the render mesh alone.
`skelbench score ... --csv` must give the run's `metrics.csv` rows for the same field, cell for
cell (every column but `vertices_file`, which names the run's own output): the same code scores
both, so the bound is equality of the printed values, 0 ulp.
"""

from __future__ import annotations

import csv
import hashlib
import json
import subprocess
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCENE = "box"
METHODS = ["zero", "frame/corrected", "green/p1-h10mm"]


def write_displacements(path: Path, scene: str, load: dict, method: str, steps: list[dict]) -> None:
    """Writes a `skelbench-displacements` file, version 2.

    `load` is the scene's `[[loads]]` table; each of `steps` has `force` [fx, fy, fz] (N) and
    `displacement` [[ux, uy, uz], ...] (m, one per render vertex, in render-mesh order).
    """
    mesh_sha = hashlib.sha256((REPO / "meshes" / scene / "render_mesh.json").read_bytes()).hexdigest()
    out_steps = []
    for k, st in enumerate(steps):
        entry = {"step": k, "force": st["force"], "displacement": st["displacement"]}
        if load["kind"] == "indent":
            entry["depth"] = load["depths"][k]
        else:
            entry["applied_force"] = load["force"]
        out_steps.append(entry)
    doc = {
        "format": "skelbench-displacements",
        "version": 2,
        "scene": scene,
        "render_mesh_sha256": mesh_sha,
        "load": load["name"],
        "method": method,
        "steps": out_steps,
    }
    path.write_text(json.dumps(doc))


def scene_loads(scene: str) -> dict[str, dict]:
    with (REPO / "meshes" / "scenes" / f"{scene}.toml").open("rb") as f:
        return {l["name"]: l for l in tomllib.load(f)["loads"]}


def score_rows(skelbench: Path, scene: str, load: str, file: Path, out: Path) -> tuple[list[str], list[list[str]]]:
    cmd = [str(skelbench), "score", scene, "--load", load, str(file), "--csv", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    with out.open(newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


@pytest.fixture(scope="module")
def report(run_report, tmp_path_factory) -> Path:
    return run_report(tmp_path_factory.mktemp("report"), SCENE, METHODS)


def run_rows(report: Path) -> tuple[list[str], dict[tuple[str, str, str], list[str]]]:
    with (report / "metrics.csv").open(newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    key = lambda r: (r[header.index("load")], r[header.index("method")], r[header.index("step")])
    return header, {key(r): r for r in rows[1:]}


def compare(header: list[str], scored: list[list[str]], expected: dict, what: str) -> int:
    """Every cell but `vertices_file` equal; returns the cells compared."""
    cells = 0
    skip = header.index("vertices_file")
    for row in scored:
        k = (row[header.index("load")], row[header.index("method")], row[header.index("step")])
        assert k in expected, f"{what}: no metrics.csv row for {k}"
        for j, (a, b) in enumerate(zip(row, expected[k])):
            if j == skip:
                continue
            assert a == b, f"{what} {k}: {header[j]} = {a!r} scored, {b!r} in the run's metrics.csv"
            cells += 1
    return cells


def test_a_runs_fields_rewritten_outside_the_crates_score_as_in_the_run(skelbench, report, tmp_path):
    header, expected = run_rows(report)
    loads = scene_loads(SCENE)
    compared = rows = 0
    for load in loads:
        for method in METHODS:
            label = method if "/" in method else "zero/field"
            dump = report / "vertices" / SCENE / load / (label.replace("/", "-") + ".json")
            own = json.loads(dump.read_text())
            assert (own["format"], own["version"]) == ("skelbench-displacements", 2)
            steps = own["steps"]
            assert [s["step"] for s in steps] == list(range(len(steps))), f"{dump}: a step failed in the run"
            file = tmp_path / f"{load}-{label.replace('/', '-')}.json"
            write_displacements(file, SCENE, loads[load], own["method"], steps)
            h, scored = score_rows(skelbench, SCENE, load, file, tmp_path / "scored.csv")
            assert h == header, f"score --csv columns differ from metrics.csv:\n{h}\n{header}"
            compared += compare(header, scored, expected, f"{label} on {load}")
            rows += len(scored)
    print(f"{rows} scored rows equal the run's metrics.csv rows in {compared} cells ({len(header) - 1} columns each)")
    assert rows == 3 * (1 + 3 + 1 + 3)


def test_the_zero_field_written_from_the_mesh_alone_scores_as_zero_field(skelbench, report, tmp_path):
    header, expected = run_rows(report)
    mesh = json.loads((REPO / "meshes" / SCENE / "render_mesh.json").read_text())
    zero = [[0.0, 0.0, 0.0]] * len(mesh["vertices"])
    compared = 0
    for name, load in scene_loads(SCENE).items():
        n = len(load["depths"]) if load["kind"] == "indent" else 1
        file = tmp_path / f"zero-{name}.json"
        write_displacements(file, SCENE, load, "zero/field", [{"force": [0.0, 0.0, 0.0], "displacement": zero}] * n)
        _, scored = score_rows(skelbench, SCENE, name, file, tmp_path / "zero.csv")
        compared += compare(header, scored, expected, f"zero field on {name}")
        for row in scored:
            assert float(row[header.index("rel_l2")]) == 1.0
    print(f"the zero field written from the render mesh alone: {compared} cells equal the run's zero/field rows")
