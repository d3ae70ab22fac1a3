"""An independent check of the report's metrics (report format version 2).

`skelbench run` on the `box` scene with three methods (the calibrated frame-skeleton, the
no-motion floor `zero/field` and the P1 Green function on the 10 mm mesh) writes `metrics.csv`,
`no_model.csv` and the per-vertex outputs `vertices/box/LOAD/FAMILY-CONFIG.json`. This module
recomputes every metric of every row from those outputs, the committed render mesh and the
committed references, with its own numpy code (nothing is imported from, or copied out of, the
Rust crates), and requires agreement to 1e-9 relative (1e-12 absolute where the value is 0).

The definitions recomputed, with `a_v` a third of the areas of the render triangles that have
`v` as a corner, `e_v = u_M(v) - u_R(v)`, `peak = max_v |u_R(v)|` and the dent
`D = {v : |u_R(v)| >= 0.1 peak}`:
  rel_l2          sqrt(sum_v a_v |e_v|^2 / sum_v a_v |u_R(v)|^2)
  dent_rel_l2     the same over D
  far_rel_l2      sqrt(sum_{v not in D} a_v |e_v|^2 / sum_v a_v |u_R(v)|^2)
  max_error       max_v |e_v| / peak
  contact_error   |e_c| / |u_R(c)| at the render mesh's load-point vertex c
  anchor_error    max over the feature vertices k of |e_k| / peak
  rms_over_peak   sqrt(mean_v |e_v|^2) / peak
  force_error     |F_M - F_R| / |F_R| (indent steps)
  stiffness_error |k_M,i - k_R,i| / |k_R,i|, k_i the secant of the normal force f = F . F_R/|F_R|
                  (|F_R| for the reference) over (d_{i-1}, d_i], d_0 = 0, f(0) = 0 (indent steps)

The reference's resolution of each metric (`*_resolution`) is recomputed from the reference's
own error estimate: with the per-vertex grid convergence index eps_v of `error_estimate`,
  rel_l2_resolution       sqrt(sum_v a_v eps_v^2 / sum_v a_v |u_R(v)|^2)
  dent_rel_l2_resolution  the same over D
  force_resolution        the file's force_rel
  stiffness_resolution    Roache's index of the secant stiffness, computed on each of the three
                          levels from their forces, order ln(|k1-k0|/|k2-k1|)/ln(r) clipped to
                          [0.5, 2], 1.25 |k2 - k1| / (r^p - 1) / |k2|

Predicting no motion (`zero/field`) must score exactly 1 on rel_l2, dent_rel_l2, max_error,
contact_error, force_error and stiffness_error, both in the report and in this recomputation.
Each test prints what it measured (the suite runs with -s).
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
SCENE = "box"
MESH_DIR = REPO / "meshes" / SCENE
METHODS = ["frame-cal", "zero", "green/p1-h10mm"]
REL_TOL = 1e-9
ABS_TOL = 1e-12
DENT_FRACTION = 0.10

METRICS_COLUMNS = [
    "scene", "load", "kind", "step", "depth_m", "method", "role", "rel_l2", "dent_rel_l2",
    "far_rel_l2", "dent_vertices", "max_error", "max_error_at", "contact_error", "contact_vertex",
    "anchor_error", "rms_over_peak", "reference_peak_m", "force_x_n", "force_y_n", "force_z_n",
    "reference_force_x_n", "reference_force_y_n", "reference_force_z_n", "force_error",
    "stiffness_error", "rel_l2_resolution", "dent_rel_l2_resolution", "force_resolution",
    "stiffness_resolution", "resolution_basis", "inverted_triangles", "uninformative", "failure",
    "vertices_file",
]
NO_MODEL_COLUMNS = [
    "scene", "load", "step", "depth_m", "rel_l2", "dent_rel_l2", "far_rel_l2", "max_error",
    "contact_error", "anchor_error", "force_error", "stiffness_error",
]
# The real-valued metrics compared row by row (column of metrics.csv = key of `field_metrics`).
FIELD_METRICS = ["rel_l2", "dent_rel_l2", "far_rel_l2", "max_error", "contact_error", "anchor_error",
                 "rms_over_peak", "reference_peak_m"]
FORCE_METRICS = ["force_error", "stiffness_error"]
# Metrics on which a step can be "uninformative" (no better than no motion), as no_model.csv has them.
COMPARED_WITH_NO_MODEL = ["rel_l2", "dent_rel_l2", "far_rel_l2", "max_error", "contact_error",
                          "anchor_error", "force_error", "stiffness_error"]
EXACTLY_ONE_FOR_NO_MOTION = ["rel_l2", "dent_rel_l2", "max_error", "contact_error", "force_error",
                             "stiffness_error"]


# --------------------------------------------------------------------------------------------
# The run
# --------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def report(run_report, tmp_path_factory) -> Path:
    return run_report(tmp_path_factory.mktemp("report"), SCENE, METHODS)


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        return list(reader.fieldnames or []), list(reader)


def num(cell: str) -> float | None:
    """A `{:e}` cell as a float; None for an empty cell."""
    return None if cell == "" else float(cell)


# --------------------------------------------------------------------------------------------
# The inputs: render mesh and references
# --------------------------------------------------------------------------------------------

class Inputs:
    def __init__(self) -> None:
        mesh = json.loads((MESH_DIR / "render_mesh.json").read_text())
        assert (mesh["format"], mesh["version"]) == ("skelbench-render-mesh", 2)
        self.vertices = np.asarray(mesh["vertices"], dtype=float)
        self.triangles = np.asarray(mesh["triangles"], dtype=np.int64)
        self.areas = vertex_areas(self.vertices, self.triangles)
        self.features = np.asarray([f["vertex"] for f in mesh["features"]], dtype=np.int64)
        self.load_vertex = {name: lp["vertex"] for lp in mesh.get("load_points", []) for name in lp["loads"]}
        self.references = {}
        for path in sorted((MESH_DIR / "reference").glob("*.json")):
            ref = json.loads(path.read_text())
            assert (ref["format"], ref["version"]) == ("skelbench-reference", 2)
            name = ref["load"]["name"]
            self.references[name] = {
                "estimate": ref["error_estimate"],
                "kind": ref["load"]["kind"],
                "depth": [s["depth"] for s in ref["steps"]],
                "force": np.asarray([s["force"] for s in ref["steps"]], dtype=float),
                "displacement": [np.asarray(s["displacement"], dtype=float) for s in ref["steps"]],
            }


def vertex_areas(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """a_v: one third of the area of each triangle that has v as a corner (m^2)."""
    p = vertices[triangles]  # (T, 3 corners, 3 coordinates)
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    return np.bincount(triangles.ravel(), weights=np.repeat(area / 3.0, 3), minlength=len(vertices))


@pytest.fixture(scope="module")
def inputs() -> Inputs:
    return Inputs()


# --------------------------------------------------------------------------------------------
# The independent recomputation
# --------------------------------------------------------------------------------------------

def norms(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.einsum("ij,ij->i", x, x))


def field_metrics(u_m: np.ndarray, u_r: np.ndarray, areas: np.ndarray, contact: int | None,
                  features: np.ndarray) -> dict[str, float | None]:
    e2 = np.einsum("ij,ij->i", u_m - u_r, u_m - u_r)
    r2 = np.einsum("ij,ij->i", u_r, u_r)
    r = np.sqrt(r2)
    e = np.sqrt(e2)
    peak = r.max()
    dent = r >= DENT_FRACTION * peak
    total = np.dot(areas, r2)
    contact_error = None
    if contact is not None and r[contact] > 0.0:
        contact_error = e[contact] / r[contact]
    return {
        "rel_l2": math.sqrt(np.dot(areas, e2) / total),
        "dent_rel_l2": math.sqrt(np.dot(areas[dent], e2[dent]) / np.dot(areas[dent], r2[dent])),
        "far_rel_l2": math.sqrt(np.dot(areas[~dent], e2[~dent]) / total),
        "dent_vertices": int(dent.sum()),
        "max_error": e.max() / peak,
        "max_error_at": int(np.argmax(e)),
        "e": e,
        "contact_error": contact_error,
        "contact_vertex": contact,
        "anchor_error": float(e[features].max() / peak) if len(features) else 0.0,
        "rms_over_peak": math.sqrt(e2.mean()) / peak,
        "reference_peak_m": peak,
    }


def stiffness_errors(depths: list[float], f_method: np.ndarray, f_reference: np.ndarray) -> np.ndarray:
    """Secant stiffness errors per step (in the order given); NaN where the method lacks a force
    at the step or at the one before it in depth. `f_method` rows are NaN for a missing force."""
    order = np.argsort(depths, kind="stable")
    d = np.concatenate([[0.0], np.asarray(depths, dtype=float)[order]])
    fr_vec = f_reference[order]
    fr = norms(fr_vec)
    fm = np.einsum("ij,ij->i", f_method[order], fr_vec) / fr
    k_r = np.diff(np.concatenate([[0.0], fr])) / np.diff(d)
    k_m = np.diff(np.concatenate([[0.0], fm])) / np.diff(d)
    out = np.empty(len(depths))
    out[order] = np.abs(k_m - k_r) / np.abs(k_r)
    return out


def force_error(f_m: np.ndarray, f_r: np.ndarray) -> float:
    return float(np.linalg.norm(f_m - f_r) / np.linalg.norm(f_r))


class Discrepancy:
    """The largest relative (or, at 0, absolute) difference seen per metric."""

    def __init__(self) -> None:
        self.worst: dict[str, tuple[float, str]] = {}
        self.count: dict[str, int] = {}
        self.bad: list[str] = []

    def check(self, metric: str, where: str, got: float | None, want: float | None) -> None:
        self.count[metric] = self.count.get(metric, 0) + 1
        if want is None or (isinstance(want, float) and math.isnan(want)):
            if got is not None and not math.isnan(got):
                self.bad.append(f"{where} {metric}: report {got!r}, expected no value")
            return
        if got is None:
            self.bad.append(f"{where} {metric}: report has no value, expected {want!r}")
            return
        if want == 0.0:
            d, ok = abs(got), abs(got) <= ABS_TOL
        else:
            d = abs(got - want) / abs(want)
            ok = d <= REL_TOL
        if not ok:
            self.bad.append(f"{where} {metric}: report {got!r}, recomputed {want!r} (discrepancy {d:.3e})")
        if metric not in self.worst or d > self.worst[metric][0]:
            self.worst[metric] = (d, where)

    def print(self, title: str) -> None:
        print(f"\n{title}: largest discrepancy report vs independent recomputation, per metric")
        for metric, (d, where) in self.worst.items():
            print(f"  {metric:22s} {d:.3e}  over {self.count[metric]:3d} values (worst at {where})")


def uninformative_expected(value: float | None, no_model: float | None) -> bool | None:
    """Whether a value is no better than no motion's: True, False, or None for a tie within
    the tolerance (where either reading of a rounding difference is defensible)."""
    if value is None or no_model is None:
        return False
    if value > no_model * (1 + REL_TOL) + (ABS_TOL if no_model == 0 else 0):
        return True
    if value < no_model * (1 - REL_TOL):
        return False
    return None


def no_model_of(inputs: Inputs, load: str, step: int) -> dict[str, float | None]:
    ref = inputs.references[load]
    u_r = ref["displacement"][step]
    z = field_metrics(np.zeros_like(u_r), u_r, inputs.areas, inputs.load_vertex.get(load), inputs.features)
    indent = ref["kind"] == "indent"
    forces = np.zeros_like(ref["force"])
    z["force_error"] = force_error(forces[step], ref["force"][step]) if indent else None
    z["stiffness_error"] = float(stiffness_errors(ref["depth"], forces, ref["force"])[step]) if indent else None
    return z


# --------------------------------------------------------------------------------------------
# The tests
# --------------------------------------------------------------------------------------------

def test_area_weights_add_up_to_the_box_surface(inputs):
    """The flat faces of the box are triangulated exactly: the a_v add up to its area."""
    lx, ly, lz = 0.10, 0.06, 0.06
    want = 2 * (lx * ly + lx * lz + ly * lz)
    got = inputs.areas.sum()
    print(f"\nsum of a_v {got!r} m^2, box surface {want!r} m^2, relative difference {abs(got - want) / want:.3e}")
    assert abs(got - want) <= 1e-9 * want
    assert (inputs.areas > 0).all()


def test_report_has_the_version_2_columns(report):
    for name, spec in [("metrics.csv", METRICS_COLUMNS), ("no_model.csv", NO_MODEL_COLUMNS)]:
        header, _ = read_csv(report / name)
        missing = [c for c in spec if c not in header]
        extra = [c for c in header if c not in spec]
        print(f"\n{name}: {len(header)} columns; missing against the spec: {missing}; not in the spec: {extra}")
        assert not missing, f"{name} lacks {missing}"
    results = json.loads((report / "results.json").read_text())
    assert (results.get("format"), results.get("version")) == ("skelbench-report", 2)


def test_every_metric_agrees_with_an_independent_recomputation(report, inputs):
    """rel_l2, dent_rel_l2, far_rel_l2, max_error, contact_error, force_error and
    stiffness_error (and the secondary columns) of every row of the three methods, every load
    and step, recomputed from the per-vertex outputs and the references."""
    _, rows = read_csv(report / "metrics.csv")
    rows = [r for r in rows if r["scene"] == SCENE]
    methods = sorted({r["method"] for r in rows})
    print(f"\nmethods in metrics.csv: {methods}")
    selected = [m for m in methods if m.startswith("frame-cal/") or m in ("zero/field", "green/p1-h10mm")]
    assert any(m.startswith("frame-cal/") for m in selected), methods
    assert "zero/field" in selected and "green/p1-h10mm" in selected, methods

    steps_total = sum(len(r["depth"]) for r in inputs.references.values())
    _, zero_rows = read_csv(report / "no_model.csv")
    no_model_csv = {(z["load"], int(z["step"])): z for z in zero_rows if z["scene"] == SCENE}
    disc = Discrepancy()
    recomputed = 0
    for method in selected:
        mrows = [r for r in rows if r["method"] == method]
        assert len(mrows) == steps_total, f"{method}: {len(mrows)} rows for {steps_total} load steps"
        assert {(r["load"], int(r["step"])) for r in mrows} == {
            (load, s) for load, ref in inputs.references.items() for s in range(len(ref["depth"]))
        }
        family, config = method.split("/", 1)
        for load, ref in inputs.references.items():
            lrows = {int(r["step"]): r for r in mrows if r["load"] == load}
            rel = f"vertices/{SCENE}/{load}/{family}-{config}.json"
            assert all(r["vertices_file"] == rel for r in lrows.values()), [r["vertices_file"] for r in lrows.values()]
            dump = json.loads((report / rel).read_text())
            assert (dump["format"], dump["version"]) == ("skelbench-displacements", 2)
            dumped = {s["step"]: s for s in dump["steps"]}
            n = len(ref["depth"])
            f_method = np.full((n, 3), np.nan)
            for s, d in dumped.items():
                f_method[s] = d["force"]
            indent = ref["kind"] == "indent"
            stiff = stiffness_errors(ref["depth"], f_method, ref["force"]) if indent else None
            for s in range(n):
                row = lrows[s]
                where = f"{method} {load} step {s}"
                assert row["kind"] == ref["kind"], where
                want_depth = ref["depth"][s]
                disc.check("depth_m", where, num(row["depth_m"]), want_depth)
                for k, axis in enumerate("xyz"):
                    disc.check(f"reference_force_{axis}_n", where, num(row[f"reference_force_{axis}_n"]), float(ref["force"][s][k]))
                if s not in dumped:
                    # a step without output: no field metrics, and a failure named
                    assert row["rel_l2"] == "" and row["failure"] != "", where
                    continue
                recomputed += 1
                step = dumped[s]
                assert step["depth"] == want_depth or (step["depth"] is not None and abs(step["depth"] - want_depth) <= 1e-15), where
                u_m = np.asarray(step["displacement"], dtype=float)
                u_r = ref["displacement"][s]
                assert u_m.shape == u_r.shape, where
                mine = field_metrics(u_m, u_r, inputs.areas, inputs.load_vertex.get(load), inputs.features)
                for metric in FIELD_METRICS:
                    disc.check(metric, where, num(row[metric]), mine[metric])
                assert int(row["dent_vertices"]) == mine["dent_vertices"], where
                assert row["contact_vertex"] == ("" if mine["contact_vertex"] is None else str(mine["contact_vertex"])), where
                at = int(row["max_error_at"])
                # the vertex named must reach the max (a tie may name another vertex)
                assert at == mine["max_error_at"] or abs(mine["e"][at] - mine["e"].max()) <= REL_TOL * mine["e"].max(), where
                for k, axis in enumerate("xyz"):
                    disc.check(f"force_{axis}_n", where, num(row[f"force_{axis}_n"]), float(step["force"][k]))
                want_force = force_error(np.asarray(step["force"]), ref["force"][s]) if indent else None
                disc.check("force_error", where, num(row["force_error"]), want_force)
                disc.check("stiffness_error", where, num(row["stiffness_error"]), float(stiff[s]) if indent else None)

                # uninformative: the metrics on which the step is no better than no motion
                zero = no_model_of(inputs, load, s)
                mine["force_error"], mine["stiffness_error"] = want_force, (float(stiff[s]) if indent else None)
                if indent and math.isnan(mine["stiffness_error"]):
                    mine["stiffness_error"] = None
                named = set(filter(None, row["uninformative"].split(";")))
                for metric in COMPARED_WITH_NO_MODEL:
                    expected = uninformative_expected(mine[metric], zero[metric])
                    if method == "zero/field" and mine[metric] is not None and zero[metric] is not None:
                        expected = True  # equal values: no better
                    if expected is not None:
                        assert (metric in named) == expected, (
                            f"{where}: {metric} {mine[metric]!r} against no motion's {zero[metric]!r}, "
                            f"uninformative = {row['uninformative']!r}")
                z_csv = no_model_csv[(load, s)]
                if method == "zero/field":
                    disc.check("far_rel_l2 = no_model's", where, num(row["far_rel_l2"]), num(z_csv["far_rel_l2"]))
    disc.print("metrics.csv")
    print(f"  ({recomputed} rows recomputed from their per-vertex output)")
    assert not disc.bad, "\n".join(disc.bad)


def test_no_model_csv_agrees_with_an_independent_recomputation(report, inputs):
    """no_model.csv, every load and step: what predicting no motion scores."""
    _, rows = read_csv(report / "no_model.csv")
    rows = {(r["load"], int(r["step"])): r for r in rows if r["scene"] == SCENE}
    want_keys = {(load, s) for load, ref in inputs.references.items() for s in range(len(ref["depth"]))}
    assert set(rows) == want_keys
    disc = Discrepancy()
    for (load, s), row in sorted(rows.items()):
        where = f"no model {load} step {s}"
        zero = no_model_of(inputs, load, s)
        disc.check("depth_m", where, num(row["depth_m"]), inputs.references[load]["depth"][s])
        for metric in COMPARED_WITH_NO_MODEL:
            disc.check(metric, where, num(row[metric]), zero[metric])
        for metric in EXACTLY_ONE_FOR_NO_MOTION:
            assert zero[metric] is None or zero[metric] == 1.0, (where, metric, zero[metric])
            assert row[metric] == "" or num(row[metric]) == 1.0, (where, metric, row[metric])
        # far_rel_l2 of no motion: the far field's share of the reference's norm
        u_r = inputs.references[load]["displacement"][s]
        r2 = np.einsum("ij,ij->i", u_r, u_r)
        far = np.sqrt(r2) < DENT_FRACTION * np.sqrt(r2.max())
        disc.check("far share", where, num(row["far_rel_l2"]),
                   math.sqrt(np.dot(inputs.areas[far], r2[far]) / np.dot(inputs.areas, r2)))
    disc.print("no_model.csv")
    far = [num(r["far_rel_l2"]) for r in rows.values()]
    print(f"  no motion's far_rel_l2 over the steps: {min(far):.4f} to {max(far):.4f}")
    assert not disc.bad, "\n".join(disc.bad)


def test_no_motion_scores_exactly_100_percent(report, inputs):
    """zero/field: exactly 1.0 on rel_l2, dent_rel_l2, max_error, contact_error, force_error
    and stiffness_error on every row, in the report and in the recomputation."""
    _, rows = read_csv(report / "metrics.csv")
    rows = [r for r in rows if r["scene"] == SCENE and r["method"] == "zero/field"]
    assert len(rows) == sum(len(r["depth"]) for r in inputs.references.values())
    seen = {m: [] for m in EXACTLY_ONE_FOR_NO_MOTION}
    for row in rows:
        load, s = row["load"], int(row["step"])
        where = f"zero/field {load} step {s}"
        assert row["failure"] == "", where
        indent = inputs.references[load]["kind"] == "indent"
        dump = json.loads((report / row["vertices_file"]).read_text())
        step = next(d for d in dump["steps"] if d["step"] == s)
        u_m = np.asarray(step["displacement"], dtype=float)
        assert not u_m.any() and not any(step["force"]), f"{where}: zero/field moved"
        mine = field_metrics(u_m, inputs.references[load]["displacement"][s], inputs.areas,
                             inputs.load_vertex.get(load), inputs.features)
        ref = inputs.references[load]
        f_method = np.asarray([d["force"] for d in sorted(dump["steps"], key=lambda d: d["step"])], dtype=float)
        if indent:
            mine["force_error"] = force_error(f_method[s], ref["force"][s])
            mine["stiffness_error"] = float(stiffness_errors(ref["depth"], f_method, ref["force"])[s])
        for metric in EXACTLY_ONE_FOR_NO_MOTION:
            if metric in ("force_error", "stiffness_error") and not indent:
                assert row[metric] == "", (where, metric, row[metric])
                continue
            assert num(row[metric]) == 1.0, (where, metric, row[metric])
            assert mine[metric] == 1.0, (where, metric, mine[metric])
            seen[metric].append(num(row[metric]))
    print("\nzero/field, report values (all must be exactly 1):")
    for metric, values in seen.items():
        print(f"  {metric:16s} {len(values)} rows, min {min(values)!r}, max {max(values)!r}")


def gci(coarse: float, mid: float, fine: float, ratio: float, safety: float) -> float:
    """Roache's grid convergence index of `fine`, the observed order clipped to [0.5, 2]."""
    e1, e0 = abs(mid - coarse), abs(fine - mid)
    p = 0.5 if e0 == 0.0 or e1 == 0.0 else min(max(math.log(e1 / e0) / math.log(ratio), 0.5), 2.0)
    return safety * e0 / (ratio ** p - 1.0)


def resolution_of(inputs: Inputs, load: str, step: int) -> dict[str, float | None]:
    """The reference's resolution of each metric at one step, from its error estimate."""
    ref = inputs.references[load]
    est = ref["estimate"]
    e = est["steps"][step]
    u_r = ref["displacement"][step]
    r2 = np.einsum("ij,ij->i", u_r, u_r)
    dent = np.sqrt(r2) >= DENT_FRACTION * np.sqrt(r2.max())
    eps2 = np.asarray(e["displacement_error"], dtype=float) ** 2
    out = {
        "rel_l2_resolution": math.sqrt(np.dot(inputs.areas, eps2) / np.dot(inputs.areas, r2)),
        "dent_rel_l2_resolution": math.sqrt(np.dot(inputs.areas[dent], eps2[dent]) / np.dot(inputs.areas[dent], r2[dent])),
        "force_resolution": None,
        "stiffness_resolution": None,
    }
    if ref["kind"] == "indent":
        out["force_resolution"] = e["force_rel"]
        order = sorted(range(len(ref["depth"])), key=lambda i: ref["depth"][i])
        k = order.index(step)
        d1, f1 = ref["depth"][order[k]], est["steps"][order[k]]["level_forces"]
        d0, f0 = (0.0, [0.0, 0.0, 0.0]) if k == 0 else (ref["depth"][order[k - 1]], est["steps"][order[k - 1]]["level_forces"])
        secants = [(b - a) / (d1 - d0) for a, b in zip(f0, f1)]
        out["stiffness_resolution"] = gci(*secants, est["ratio"], est["safety_factor"]) / abs(secants[2])
    return out


def test_the_resolution_agrees_with_a_recomputation_from_the_reference(report, inputs):
    """The `*_resolution` columns of every step, recomputed from the committed references'
    error estimates (the per-vertex index, force_rel and the levels' forces), the same for
    every method; by hand for one step: box, indent_center, the deepest."""
    _, rows = read_csv(report / "metrics.csv")
    rows = [r for r in rows if r["scene"] == SCENE]
    disc = Discrepancy()
    for row in rows:
        load, s = row["load"], int(row["step"])
        assert row["resolution_basis"] == "per_vertex", (load, s, row["resolution_basis"])
        for column, want in resolution_of(inputs, load, s).items():
            disc.check(column, f"{row['method']} {load} step {s}", num(row[column]), want)
    disc.print("resolution columns of metrics.csv")
    assert not disc.bad, "\n".join(disc.bad)

    # One step by hand, in loops, with nothing shared with resolution_of above.
    ref = inputs.references["indent_center"]
    s = len(ref["depth"]) - 1
    u, eps, a = ref["displacement"][s], ref["estimate"]["steps"][s]["displacement_error"], inputs.areas
    num_sum = sum(a[v] * eps[v] ** 2 for v in range(len(a)))
    den_sum = sum(a[v] * float(u[v] @ u[v]) for v in range(len(a)))
    by_hand = math.sqrt(num_sum / den_sum)
    lf = [ref["estimate"]["steps"][i]["level_forces"] for i in (s - 1, s)]
    dd = ref["depth"][s] - ref["depth"][s - 1]
    k = [(lf[1][i] - lf[0][i]) / dd for i in range(3)]
    p = min(max(math.log(abs(k[1] - k[0]) / abs(k[2] - k[1])) / math.log(math.sqrt(2.0)), 0.5), 2.0)
    stiff_by_hand = 1.25 * abs(k[2] - k[1]) / (math.sqrt(2.0) ** p - 1.0) / abs(k[2])
    row = next(r for r in rows if r["load"] == "indent_center" and int(r["step"]) == s)
    print(f"box/indent_center step {s}: rel_l2 resolution by hand {by_hand:.6e}, report {row['rel_l2_resolution']}; "
          f"stiffness resolution by hand {stiff_by_hand:.6e}, report {row['stiffness_resolution']}")
    assert abs(num(row["rel_l2_resolution"]) - by_hand) <= 1e-9 * by_hand
    assert abs(num(row["stiffness_resolution"]) - stiff_by_hand) <= 1e-9 * stiff_by_hand
