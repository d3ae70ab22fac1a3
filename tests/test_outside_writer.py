"""The writers of outside answers (`skelbench_report.displacements`) and the field transfer
(`skelbench_report.transfer`).

- A field written by `write_displacements` scores through `skelbench score`: 0.9 x the reference
  field with 0.9 x its force scores a relative L2 error of 10 % (dent too) and a force error of
  10 %, to 1e-9 (the scorer reads the same reference numbers; only rounding differs).
- Bad answers are refused with a ValueError naming the step and the field; `entry.toml` parses
  back through tomllib to the exact strings, whatever characters they hold.
- `transfer`: barycentric interpolation reproduces a linear field `u(x) = A x + b` given on the
  nodes of another mesh of the same solid, to 1e-12 of the field's magnitude, at every render
  vertex (all lie on or inside those meshes: the box's faces are planes); the distance report is
  the exact distance to a shifted mesh; vertices off every cell and degenerate triangles give
  finite answers; the k-d tree and the brute-force search agree; 5,000 vertices against a
  50,000-tetrahedron mesh take seconds.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import time
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
# The package of this repository, not another copy installed elsewhere.
sys.path.insert(0, str(REPO / "python" / "skelbench_report"))
import skelbench_report  # noqa: E402
from skelbench_report import transfer as transfer_module  # noqa: E402
from skelbench_report.displacements import render_mesh, scene_load, write_displacements, write_entry, write_forces  # noqa: E402
from skelbench_report.transfer import TransferError, TransferWarning, boundary_faces, locate, transfer_field  # noqa: E402

assert Path(skelbench_report.__file__).resolve().is_relative_to(REPO), f"skelbench_report imported from {skelbench_report.__file__}, not from {REPO}"
SCENE = "box"
LOADS = ["force_center", "indent_center", "force_edge", "indent_edge"]
# Relative bound of a linear field reproduced by barycentric weights: rounding only.
LINEAR_BOUND = 1e-12


def reference(scene: str, load: str) -> tuple[np.ndarray, np.ndarray]:
    """The reference's (S, V, 3) displacement (m) and (S, 3) force (N) of a load case."""
    doc = json.loads((REPO / "meshes" / scene / "reference" / f"{load}.json").read_text())
    u = np.array([s["displacement"] for s in doc["steps"]], dtype=float)
    f = np.array([s["force"] for s in doc["steps"]], dtype=float)
    return u, f


def score_json(skelbench: Path, scene: str, load: str, file: Path, out: Path) -> dict:
    cmd = [str(skelbench), "score", scene, "--load", load, str(file), "--json", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return json.loads(out.read_text())


def score_csv(skelbench: Path, scene: str, load: str, file: Path, out: Path) -> list[dict]:
    cmd = [str(skelbench), "score", scene, "--load", load, str(file), "--csv", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    with out.open(newline="") as f:
        return list(csv.DictReader(f))


def linear(x: np.ndarray) -> np.ndarray:
    """u(x) = A x + b, a linear field of about 1e-3 m over the box."""
    a = np.array([[0.012, -0.004, 0.007], [0.003, 0.009, -0.011], [-0.006, 0.002, 0.015]])
    b = np.array([2e-4, -1e-4, 3e-4])
    return x @ a.T + b


def box_distance(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Distance (m) from each point to the solid box [lo, hi]: 0 inside."""
    return np.linalg.norm(np.maximum(0.0, np.maximum(lo - x, x - hi)), axis=1)


def box_surface_distance(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Distance (m) from each point to the surface of the box [lo, hi]: outside, to the solid;
    inside, to the nearest face."""
    inside = ((x >= lo) & (x <= hi)).all(axis=1)
    return np.where(inside, np.minimum(x - lo, hi - x).min(axis=1), box_distance(x, lo, hi))


def kuhn_box(size, n, jitter: float = 0.0, seed: int = 7) -> tuple[np.ndarray, np.ndarray]:
    """A tetrahedral mesh of the box [0, size]: n[0] x n[1] x n[2] cubes, six tetrahedra each
    (Kuhn's subdivision), the interior nodes moved by up to `jitter` of a cell at random."""
    nx, ny, nz = n
    g = np.stack(np.meshgrid(*(np.linspace(0, s, k + 1) for s, k in zip(size, n)), indexing="ij"), axis=-1)
    pts = g.reshape(-1, 3).copy()
    if jitter:
        h = np.array(size) / np.array(n)
        idx = np.stack(np.meshgrid(*(np.arange(k + 1) for k in n), indexing="ij"), axis=-1).reshape(-1, 3)
        interior = ((idx > 0) & (idx < np.array(n))).all(axis=1)
        rng = np.random.default_rng(seed)
        pts[interior] += rng.uniform(-jitter, jitter, (interior.sum(), 3)) * h
    node = lambda i, j, k: (i * (ny + 1) + j) * (nz + 1) + k
    i, j, k = (a.ravel() for a in np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"))
    corner = [node(i + (c >> 2 & 1), j + (c >> 1 & 1), k + (c & 1)) for c in range(8)]
    paths = [(4, 6), (4, 5), (2, 6), (2, 3), (1, 5), (1, 3)]  # 0 -> x -> x+y -> 7, etc.
    tets = [np.stack([corner[0], corner[a], corner[b], corner[7]], axis=1) for a, b in paths]
    return pts, np.concatenate(tets)


# --- write_displacements through `skelbench score` -------------------------------------------


def test_nine_tenths_of_the_reference_scores_ten_percent_field_and_force_error(skelbench, tmp_path):
    worst_field = worst_force = 0.0
    steps_seen = 0
    for load in LOADS:
        u, f = reference(SCENE, load)
        file = write_displacements(tmp_path / f"{load}.json", SCENE, load, {"displacement": 0.9 * u, "force": 0.9 * f}, method="scaled/0.9")
        scored = score_csv(skelbench, SCENE, load, file, tmp_path / f"{load}.csv")
        assert len(scored) == len(u), f"{load}: {len(scored)} scored steps, the reference has {len(u)}"
        for row in scored:
            assert row["method"] == "scaled/0.9" and row["failure"] == "", f"{load}: {row['failure']}"
            for col in ("rel_l2", "dent_rel_l2"):
                worst_field = max(worst_field, abs(float(row[col]) - 0.1))
                assert abs(float(row[col]) - 0.1) <= 1e-9, f"{load} step {row['step']}: {col} = {row[col]}, expected 0.1 within 1e-9"
            if load.startswith("indent"):
                worst_force = max(worst_force, abs(float(row["force_error"]) - 0.1))
                assert abs(float(row["force_error"]) - 0.1) <= 1e-9, f"{load} step {row['step']}: force_error = {row['force_error']}"
            steps_seen += 1
    print(f"0.9 x the reference on {steps_seen} steps of {SCENE}: |rel_l2 - 10 %| <= {worst_field:.2e}, "
          f"|force_error - 10 %| <= {worst_force:.2e} (bound 1e-9)")
    assert steps_seen == 8


def test_both_layouts_of_steps_write_the_same_file_and_a_force_step_defaults_to_the_applied_force(tmp_path):
    u, f = reference(SCENE, "indent_center")
    a = write_displacements(tmp_path / "a.json", SCENE, "indent_center", {"displacement": u, "force": f})
    b = write_displacements(tmp_path / "b.json", SCENE, "indent_center", [{"displacement": s.tolist(), "force": list(g)} for s, g in zip(u, f)])
    assert a.read_bytes() == b.read_bytes()
    doc = json.loads(a.read_text())
    _, _, sha = render_mesh(SCENE, REPO)
    assert (doc["format"], doc["version"], doc["scene"], doc["load"], doc["render_mesh_sha256"]) == ("skelbench-displacements", 2, SCENE, "indent_center", sha)
    assert [s["depth"] for s in doc["steps"]] == scene_load(SCENE, "indent_center", REPO)["depths"]
    assert np.array_equal(np.array([s["displacement"] for s in doc["steps"]]), u)
    uf, _ = reference(SCENE, "force_center")
    doc = json.loads(write_displacements(tmp_path / "c.json", SCENE, "force_center", [{"displacement": uf[0]}]).read_text())
    assert doc["steps"][0]["applied_force"] == doc["steps"][0]["force"] == [0.0, 0.0, -2.0]
    assert "depth" not in doc["steps"][0]


@pytest.mark.parametrize(
    "case, message",
    [
        ("vertices", "steps[1].displacement: 1964 vectors, but the render mesh of box has 1965 vertices"),
        ("nan", "steps[2].displacement[7][1] = nan: not a finite number"),
        ("inf_force", "steps[0].force[2] = inf: not a finite number"),
        ("steps", "steps: 2 given, but load case indent_center of box has 3"),
        ("no_force", "steps[0].force: missing; an indent step needs the force"),
        ("shape", "steps[0].displacement: shape (1965, 2), expected (V, 3)"),
        ("load", "no load case 'indent_middle' (the scene has: force_center, indent_center, force_edge, indent_edge)"),
        ("scene", "no such scene file (scene 'nosuch'"),
    ],
)
def test_bad_answers_are_refused_naming_the_step_and_field(tmp_path, case, message):
    u, f = reference(SCENE, "indent_center")
    scene, load = SCENE, "indent_center"
    steps = [{"displacement": u[k].copy(), "force": f[k].copy()} for k in range(3)]
    if case == "vertices":
        steps[1]["displacement"] = u[1][:-1]
    elif case == "nan":
        steps[2]["displacement"][7, 1] = np.nan
    elif case == "inf_force":
        steps[0]["force"][2] = np.inf
    elif case == "steps":
        steps = steps[:2]
    elif case == "no_force":
        del steps[0]["force"]
    elif case == "shape":
        steps[0]["displacement"] = u[0][:, :2]
    elif case == "load":
        load = "indent_middle"
    elif case == "scene":
        scene = "nosuch"
    out = tmp_path / "out.json"
    with pytest.raises(ValueError) as err:
        write_displacements(out, scene, load, steps, root=REPO)
    assert message in str(err.value), f"message: {err.value}"
    assert "\n" not in str(err.value)
    assert not out.exists(), "a refused answer must leave no file"


# --- write_entry and write_forces ---------------------------------------------------------------


HOSTILE = 'x<script>&%_"/a,b'


def test_entry_toml_round_trips_every_string_and_number_through_tomllib(tmp_path):
    (tmp_path / "box_indent_center.npy").write_bytes(b"")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "f.csv").write_text("step,fx,fy,fz\n")
    description = HOSTILE + ' \\ back\\slash, "quotes", \'single\', ünïcode µm, no\u00a0break, [brackets] = # hash'
    cost = {"precompute_s": 12, "update_median_s": 0.002, "update_p99_s": 0.003, "update_p999_s": 4e-3,
            "memory_bytes": 1_000_000, "source": 'Intel i7-1185G7, 1 thread, "1000" updates \\ ok'}
    answers = [{"scene": "box", "load": "indent_center", "file": "box_indent_center.npy", "forces": str(tmp_path / "sub" / "f.csv")}]
    entry = write_entry(tmp_path, HOSTILE, description, answers, cost)
    doc = tomllib.loads(entry.read_text(encoding="utf-8"))
    assert doc["name"] == HOSTILE
    assert doc["description"] == description
    assert doc["cost"] == {**cost, "precompute_s": 12.0}
    assert isinstance(doc["cost"]["precompute_s"], float) and isinstance(doc["cost"]["memory_bytes"], int)
    assert doc["answers"] == [{"scene": "box", "load": "indent_center", "file": "box_indent_center.npy", "forces": "sub/f.csv"}]
    assert set(doc) == {"name", "description", "cost", "answers"}
    no_cost = tomllib.loads(write_entry(tmp_path, "a/b", "d", answers[:1]).read_text(encoding="utf-8"))
    assert "cost" not in no_cost
    print(f"entry.toml: {entry.read_text(encoding='utf-8').splitlines()[0]}")


@pytest.mark.parametrize(
    "change, message",
    [
        ({"name": "two\nlines"}, "name: holds the control character or line break U+000A"),
        ({"name": "tab\there"}, "name: holds the control character or line break U+0009"),
        ({"description": "del\x7f"}, "description: holds the control character or line break U+007F"),
        ({"description": "a\u2028b"}, "description: holds the control character or line break U+2028"),
        ({"description": ""}, "description = '': must be non-empty text"),
        ({"answers": []}, "answers: expected a non-empty list"),
        ({"answers": [{"scene": "box", "load": "indent_center", "file": "missing.json"}]}, "answers[0].file = 'missing.json': no such file"),
        ({"answers": [{"scene": "box", "load": "indent_center", "file": "../x.json"}]}, "must lie inside the entry folder"),
        ({"answers": [{"scene": "box", "load": "indent_center", "file": "a.json", "extra": 1}]}, "answers[0]: unknown key 'extra'"),
        ({"answers": [{"scene": "box", "load": "indent_center", "file": "a.json"}] * 2}, "answers[1]: load case indent_center of box is answered twice"),
        ({"cost": {"precompute_s": 1.0}}, "cost.update_median_s: missing"),
        ({"cost": {"precompute_s": 1, "update_median_s": 1, "update_p99_s": 1, "update_p999_s": 1, "memory_bytes": 1, "gpu": 1}}, "cost.gpu: unknown key"),
        ({"cost": {"precompute_s": float("nan"), "update_median_s": 1, "update_p99_s": 1, "update_p999_s": 1, "memory_bytes": 1}}, "cost.precompute_s = nan: must be finite"),
        ({"cost": {"precompute_s": 1, "update_median_s": 2, "update_p99_s": 1, "update_p999_s": 3, "memory_bytes": 1}}, "update_median_s <= update_p99_s <= update_p999_s does not hold"),
        ({"cost": {"precompute_s": 1, "update_median_s": 1, "update_p99_s": 1, "update_p999_s": 1, "memory_bytes": 1.5}}, "cost.memory_bytes = 1.5: must be a whole number"),
    ],
)
def test_bad_entries_are_refused_naming_the_field(tmp_path, change, message):
    (tmp_path / "a.json").write_text("{}")
    args = {"name": "mine/coarse", "description": "P1", "answers": [{"scene": "box", "load": "indent_center", "file": "a.json"}], "cost": None}
    args.update(change)
    with pytest.raises(ValueError) as err:
        write_entry(tmp_path, args["name"], args["description"], args["answers"], args["cost"])
    assert message in str(err.value), f"message: {err.value}"
    assert not (tmp_path / "entry.toml").exists()


def test_forces_csv_reads_back_exactly(tmp_path):
    _, f = reference(SCENE, "indent_edge")
    out = write_forces(tmp_path / "forces.csv", f)
    with out.open(newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["step", "fx", "fy", "fz"]
    assert [int(r[0]) for r in rows[1:]] == [0, 1, 2]
    assert np.array_equal(np.array([[float(x) for x in r[1:]] for r in rows[1:]]), f)
    with pytest.raises(ValueError, match=r"forces\[1\]\[0\] = nan"):
        write_forces(tmp_path / "bad.csv", [[0, 0, 1], [np.nan, 0, 0]])


# --- transfer ----------------------------------------------------------------------------------


def volume_mesh(name: str) -> tuple[np.ndarray, np.ndarray]:
    doc = json.loads((REPO / "meshes" / SCENE / "volume" / f"{name}.json").read_text())
    return np.array(doc["nodes"], dtype=float), np.array(doc["tetrahedra"], dtype=np.int64)


def test_a_linear_field_on_the_exported_volume_mesh_is_reproduced_at_every_render_vertex(skelbench, tmp_path):
    import meshio  # a pinned requirement (fem_reference/requirements.txt)
    out = tmp_path / "h5mm.vtu"
    done = subprocess.run([str(skelbench), "export", SCENE, "--volume", "h5mm", str(out)], cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    mesh = meshio.read(out)
    points, tets, faces = mesh.points, mesh.cells_dict["tetra"], mesh.cells_dict["triangle"]
    vertices, _, _ = render_mesh(SCENE, REPO)
    field = linear(points)
    scale = np.abs(field).max()
    for what, cells in (("tetrahedra", tets), ("boundary triangles", faces)):
        got, report = transfer_field(points, cells, field, vertices, strict=True)
        err = np.abs(got - linear(vertices)).max() / scale
        print(f"linear field from the h5mm {what} ({len(cells)}) at {len(vertices)} render vertices: "
              f"max error {err:.2e} of its magnitude (bound {LINEAR_BOUND:.0e}); {report}")
        assert err <= LINEAR_BOUND
        assert report.max <= 1e-12 and report.beyond == 0


def test_a_linear_field_on_a_perturbed_mesh_is_reproduced_inside_and_on_the_surface():
    size = (0.10, 0.06, 0.06)
    points, tets = kuhn_box(size, (14, 9, 9), jitter=0.3)
    vertices, triangles, _ = render_mesh(SCENE, REPO)
    rng = np.random.default_rng(3)
    inner = rng.uniform(0, 1, (2000, 3)) * np.array(size)
    targets = np.concatenate([vertices, inner])
    field = np.concatenate([linear(points), (points @ [1.0, -2.0, 0.5])[:, None]], axis=1)  # a 4-component field
    want = np.concatenate([linear(targets), (targets @ [1.0, -2.0, 0.5])[:, None]], axis=1)
    where = locate(points, tets, targets, strict=True)
    err = np.abs(where.apply(field) - want).max() / np.abs(field).max()
    print(f"linear field on a jittered {len(tets)}-tetrahedron mesh at {len(vertices)} render vertices and {len(inner)} "
          f"interior points: max error {err:.2e} (bound {LINEAR_BOUND:.0e}); {where.inside.sum()} inside a tetrahedron")
    assert err <= LINEAR_BOUND
    assert where.inside[len(vertices):].all(), "an interior point was not found in its tetrahedron"
    assert np.allclose(where.weights.sum(axis=1), 1.0, rtol=0, atol=1e-12)
    # The render mesh itself, refined (each triangle split at its centroid), as a surface mesh.
    c = len(vertices) + np.arange(len(triangles))
    refined = np.concatenate([np.stack([triangles[:, 0], triangles[:, 1], c], 1), np.stack([triangles[:, 1], triangles[:, 2], c], 1), np.stack([triangles[:, 2], triangles[:, 0], c], 1)])
    pts = np.concatenate([vertices, vertices[triangles].mean(axis=1)])
    steps = np.stack([linear(pts), 2 * linear(pts)])  # (S, N, 3)
    got, report = transfer_field(pts, refined, steps, vertices, axis=1)
    err = np.abs(got - np.stack([linear(vertices), 2 * linear(vertices)])).max() / np.abs(steps).max()
    print(f"the same on the refined render mesh ({len(refined)} triangles, 2 steps): max error {err:.2e}; {report}")
    assert got.shape == (2, len(vertices), 3) and err <= LINEAR_BOUND


def test_the_distance_report_is_the_distance_to_a_shifted_mesh():
    points, tets = volume_mesh("h7mm")
    vertices, _, _ = render_mesh(SCENE, REPO)
    offset = np.array([0.3e-3, -0.2e-3, 0.5e-3])
    lo, hi = offset, offset + np.array([0.10, 0.06, 0.06])
    # To the tetrahedra: the distance to the solid (0 inside); to the boundary faces alone (a
    # surface mesh): the distance to the box's surface, from inside too.
    for what, cells, want in (
        ("tetrahedra", tets, box_distance(vertices, lo, hi)),
        ("boundary faces", boundary_faces(tets), box_surface_distance(vertices, lo, hi)),
    ):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", TransferWarning)  # checked below
            where = locate(points + offset, cells, vertices, tolerance=0.4e-3)
        r = where.report
        dev = np.abs(r.distance - want).max()
        print(f"h7mm {what} shifted by {offset * 1e3} mm: {r}; largest deviation from the exact distance {dev:.1e} m (bound 1e-12 m)")
        assert dev <= 1e-12
        assert r.max == pytest.approx(want.max(), abs=1e-15) and r.mean == pytest.approx(want.mean(), abs=1e-15)
        assert r.p99 == pytest.approx(np.percentile(want, 99), abs=1e-15)
        assert r.beyond == int((want > 0.4e-3).sum()) > 0
        text = str(r)
        assert "\n" not in text and f"max {want.max() * 1e3:.4g} mm" in text and f"{r.beyond} of {len(vertices)} beyond 0.4 mm" in text
    with pytest.warns(TransferWarning, match="the meshes differ"):
        locate(points + offset, tets, vertices, tolerance=0.4e-3)
    with pytest.raises(TransferError, match="beyond 0.4 mm"):
        locate(points + offset, tets, vertices, tolerance=0.4e-3, strict=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the default tolerance, 1 % of the diagonal (1.3 mm), is not reached
        assert locate(points + offset, tets, vertices).report.beyond == 0


def test_vertices_off_every_cell_and_degenerate_triangles_give_finite_answers():
    points, tets = kuhn_box((1.0, 1.0, 1.0), (2, 2, 2))
    far = np.array([[3.0, 0.5, 0.5], [0.5, -2.0, 0.25], [2.0, 2.0, 2.0], [0.5, 0.5, 0.5]])
    with pytest.warns(TransferWarning):
        where = locate(points, tets, far)
    assert np.allclose(where.report.distance, box_distance(far, np.zeros(3), np.ones(3)), rtol=0, atol=1e-14)
    assert where.inside.tolist() == [False, False, False, True]
    got = where.apply(linear(points))
    closest = np.clip(far, 0.0, 1.0)
    assert np.isfinite(got).all() and np.abs(got - linear(closest)).max() <= LINEAR_BOUND * np.abs(linear(points)).max()
    # Triangles with a repeated node, three collinear nodes, and one good triangle.
    p = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [5, 5, 5]])
    tri = np.array([[0, 1, 2], [1, 1, 4], [4, 4, 4], [0, 1, 3]])
    x = np.array([[1.5, -1.0, 0.0], [3.0, 3.0, 3.0], [0.25, 0.25, 1.0], [5.0, 5.0, 6.0]])
    with pytest.warns(TransferWarning):
        got, report = transfer_field(p, tri, p[:, 0], x)
    seg = lambda q, a, b: np.linalg.norm(q - (a + np.clip(np.dot(q - a, b - a) / np.dot(b - a, b - a), 0, 1) * (b - a)))
    want = [1.0, seg(x[1], p[1], p[4]), 1.0, 1.0]
    print(f"degenerate triangles: distances {report.distance}, expected {want}")
    assert np.isfinite(got).all() and np.allclose(report.distance, want, rtol=0, atol=1e-14)
    assert got[0] == pytest.approx(1.5) and got[2] == pytest.approx(0.25) and got[3] == pytest.approx(5.0)


def test_the_brute_force_search_without_scipy_finds_the_same_cells(monkeypatch):
    points, tets = kuhn_box((0.10, 0.06, 0.06), (8, 5, 5), jitter=0.25)
    vertices, _, _ = render_mesh(SCENE, REPO)
    targets = np.concatenate([vertices[::5], [[0.2, 0.03, 0.03]]])
    with pytest.warns(TransferWarning):
        tree = [locate(points, cells, targets) for cells in (tets, boundary_faces(tets))]
    monkeypatch.setattr(transfer_module, "_KDTree", None)
    monkeypatch.setattr(transfer_module, "_BLOCK", 50_000)  # several blocks
    with pytest.warns(TransferWarning):
        brute = [locate(points, cells, targets) for cells in (tets, boundary_faces(tets))]
    for a, b in zip(tree, brute):
        assert np.array_equal(a.report.distance, b.report.distance)
        assert np.allclose(a.apply(points), b.apply(points), rtol=0, atol=1e-15)


def test_five_thousand_vertices_against_fifty_thousand_tetrahedra_take_seconds():
    size = (0.10, 0.06, 0.06)
    points, tets = kuhn_box(size, (25, 18, 18), jitter=0.2)
    rng = np.random.default_rng(11)
    vertices, _, _ = render_mesh(SCENE, REPO)
    targets = np.concatenate([vertices, rng.uniform(0, 1, (5000 - len(vertices), 3)) * np.array(size)])
    t0 = time.perf_counter()
    got, report = transfer_field(points, tets, linear(points), targets, strict=True)
    seconds = time.perf_counter() - t0
    err = np.abs(got - linear(targets)).max() / np.abs(linear(points)).max()
    print(f"{len(targets)} targets in {len(tets)} tetrahedra: {seconds:.2f} s (bound 30 s), max error {err:.1e}; {report}")
    assert len(tets) >= 48_000 and err <= LINEAR_BOUND
    assert seconds < 30.0


def test_the_package_exports_the_writers_and_reading_needs_no_numpy():
    for name in ("write_displacements", "write_entry", "write_forces", "transfer_field", "locate", "TransferReport"):
        assert name in skelbench_report.__all__ and callable(getattr(skelbench_report, name))
    code = "import sys, skelbench_report; assert 'numpy' not in sys.modules, 'reading imports numpy'"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(REPO / "python" / "skelbench_report")})
    assert done.returncode == 0, done.stderr
