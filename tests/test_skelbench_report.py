"""The report reader `python/skelbench_report` against the committed example report and against
a report written now by the debug `skelbench` binary.

Checked: every table has one row per data line of its CSV file; values equal the raw CSV text
read independently here (split by hand, converted with `float`/`int`); empty cells are `None`;
`run.json` becomes a `Run`; the reader's columns are the ones the Rust writer writes
(`columns.json`, generated from `crates/report/src/csv_files.rs`), the ones `reports/README.md`
documents and those of a report it writes now, per scene and use in
`verdict.csv`, per use in `summary.csv`, with the reference's resolution in `metrics.csv`; the
committed report is read in whichever layout of version 2 it has; the reader reads the format
version the writer writes; and it refuses, with one line naming the file, a folder without
`COMPLETE`, of another format or version, with a missing file or column or with a cell that
does not parse, but not a calibration table without fitted values (a run without a family that
trains). Every report a run can write is read: the committed example, a `--scene` subset and a
`--method` subset written now (the latter without any method table), the committed sweep report
and a trend page written now over two reports. The DataFrame tests skip where pandas is not
installed.

The fresh report is of the scene `box` of `SKELBENCH_TEST_ROOT` (another checkout, as for the
Rust tests) or of this checkout.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
REPORT = REPO / "reports" / "default-suite"
ROOT = Path(os.environ.get("SKELBENCH_TEST_ROOT", REPO))
FRESH_METHODS = ["zero", "frame/corrected", "frame-cal/stiffness"]
USES = ("hand", "eye", "both")

try:
    import skelbench_report
except ImportError:  # not installed: use the package from the repository
    import sys

    sys.path.insert(0, str(REPO / "python" / "skelbench_report"))
    import skelbench_report

from skelbench_report import ReportError


@pytest.fixture(scope="module")
def report():
    return skelbench_report.read(REPORT)


@pytest.fixture(scope="module")
def fresh_dir(skelbench, tmp_path_factory) -> Path:
    """A report written now: `skelbench run` of `FRESH_METHODS` on `box` (1,000 timed updates,
    no charts, no vertex files: the reader needs neither)."""
    out = tmp_path_factory.mktemp("fresh") / "report"
    cmd = [str(skelbench), "run", "--root", str(ROOT), "--scene", "box"]
    for m in FRESH_METHODS:
        cmd += ["--method", m]
    cmd += ["--updates", "1000", "--warmup", "0", "--no-charts", "--no-vertices", "--quiet", "--out", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=3600)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return out


@pytest.fixture(scope="module")
def fresh(fresh_dir):
    return skelbench_report.read(fresh_dir)


def header_of(folder: Path, name: str) -> list[str]:
    return (folder / f"{name}.csv").read_text(encoding="utf-8").splitlines()[0].split(",")


def raw_rows(folder: Path, name: str) -> list[dict[str, str]]:
    """Every data line of a table whose cells hold no quotes or commas, split by hand."""
    lines = (folder / f"{name}.csv").read_text(encoding="utf-8").splitlines()
    assert all('"' not in line for line in lines), f"{name}.csv has quoted cells"
    header = lines[0].split(",")
    return [dict(zip(header, line.split(","))) for line in lines[1:]]


def readme_columns(name: str) -> list[str]:
    """The columns `reports/README.md` lists for `name.csv` ("Columns": `name.csv`, ...: `a, b, ...`.)."""
    text = (REPO / "reports" / "README.md").read_text(encoding="utf-8")
    body = re.search(rf"^`{name}\.csv`[^:]*:\n?(.*?)\.(?:\n|$)", text, re.S | re.M)
    assert body, f"reports/README.md lists no columns of {name}.csv"
    return [c.strip().strip("`") for c in body.group(1).replace("\n", " ").split(",")]


def raw_lines(name: str) -> list[str]:
    return (REPORT / f"{name}.csv").read_text(encoding="utf-8").splitlines()


def raw_row(name: str, index: int) -> dict[str, str]:
    """Data line `index` of a table whose cells hold no quotes or commas, split by hand."""
    lines = raw_lines(name)
    line = lines[1 + index]
    assert '"' not in line, f"{name}.csv line {index + 2} is quoted; pick another"
    return dict(zip(lines[0].split(","), line.split(",")))


@pytest.mark.parametrize("name", list(skelbench_report.SCHEMAS))
def test_row_count_equals_csv_lines(report, name):
    lines = len(raw_lines(name)) - 1
    rows = len(report.tables()[name])
    print(f"\n{name}.csv: {lines} data lines, {rows} rows read")
    assert rows == lines


@pytest.mark.parametrize("name", list(skelbench_report.SCHEMAS))
def test_reader_knows_every_column(report, name):
    header = raw_lines(name)[0].split(",") if name != "calibration" else list(report.calibration.columns)
    table = report.tables()[name]
    print(f"\n{name}.csv of the committed report: layout {table.layout}")
    assert list(table.columns) == header
    assert list(skelbench_report.LAYOUTS[table.layout][name]) == header, f"{name}.csv has columns the reader does not type"


@pytest.mark.parametrize("name", list(skelbench_report.SCHEMAS))
def test_reader_knows_every_column_of_a_report_written_now(fresh, fresh_dir, name):
    header = header_of(fresh_dir, name) if name != "calibration" else list(fresh.calibration.columns)
    table = fresh.tables()[name]
    assert table.layout == skelbench_report.CURRENT
    assert list(table.columns) == header
    assert list(skelbench_report.SCHEMAS[name]) == header, f"{name}.csv: the reader's columns are not the writer's"
    assert len(table) == len((fresh_dir / f"{name}.csv").read_text(encoding="utf-8").splitlines()) - 1


@pytest.mark.parametrize("name", ["metrics", "summary", "verdict", "cost", "no_model", "anchors"])
def test_the_schemas_are_the_writers_columns(name):
    # columns.json is generated from the writer's typed rows (a Rust test holds it to them):
    # the reader's columns are its, and the documented ones.
    assert list(skelbench_report.SCHEMAS[name]) == skelbench_report.COLUMNS["run"]["tables"][name]["columns"]
    assert list(skelbench_report.SCHEMAS[name]) == readme_columns(name)


def test_columns_json_lists_every_file_of_the_committed_reports():
    # Every file at the top of the committed reports is one columns.json names, but the method
    # tables (named by results.json) and the documentation committed beside them.
    run = skelbench_report.COLUMNS["run"]
    ids = skelbench_report.method_table_ids(json.loads((REPORT / "results.json").read_text(encoding="utf-8")))
    own = set(run["files"]) | {f"{i}.csv" for i in ids} | {"README.md"}
    assert {f.name for f in REPORT.iterdir() if f.is_file()} <= own
    sweep = REPO / "reports" / "sweeps"
    assert {f.name for f in sweep.iterdir() if f.is_file()} <= set(skelbench_report.COLUMNS["sweep"]["files"]) | {"README.md"}


def test_metrics_row_matches_raw_text(report):
    # An indentation step in the middle of the file: numbers, integers, lists and empty cells.
    lines = raw_lines("metrics")[1:]
    index = next(i for i, line in enumerate(lines) if '"' not in line and line.split(",")[2:4] == ["indent", "2"] and i > len(lines) // 2 and ",zero/" not in line)
    raw = raw_row("metrics", index)
    row = report.metrics.rows[index]
    print(f"\nmetrics.csv line {index + 2}: {raw['scene']} {raw['load']} step {raw['step']} {raw['method']} rel_l2 {raw['rel_l2']}")
    assert row["scene"] == raw["scene"] and row["method"] == raw["method"] and row["load"] == raw["load"]
    assert row["step"] == int(raw["step"]) and isinstance(row["step"], int)
    for column in ["depth_m", "rel_l2", "dent_rel_l2", "far_rel_l2", "force_z_n", "reference_force_z_n", "force_error"]:
        assert row[column] == float(raw[column]), column
        assert isinstance(row[column], float)
    assert row["dent_vertices"] == int(raw["dent_vertices"])
    assert row["uninformative"] == (tuple(raw["uninformative"].split(";")) if raw["uninformative"] else None)
    assert row["settle_ticks"] is None if raw["settle_ticks"] == "" else row["settle_ticks"] == int(raw["settle_ticks"])


def test_force_step_has_no_depth_or_force_error(report):
    raw = raw_row("metrics", 0)
    assert raw["kind"] == "force" and raw["depth_m"] == "" and raw["force_error"] == ""
    row = report.metrics.rows[0]
    assert row["depth_m"] is None and row["force_error"] is None and row["stiffness_error"] is None


def test_cost_row_matches_raw_text(report):
    index = len(raw_lines("cost")) // 2
    raw = raw_row("cost", index)
    row = report.cost.rows[index]
    print(f"\ncost.csv line {index + 2}: {raw['scene']} {raw['method']} p999_s {raw['p999_s']} memory_bytes {raw['memory_bytes']}")
    assert row["method"] == raw["method"]
    assert row["memory_bytes"] == int(raw["memory_bytes"]) and isinstance(row["memory_bytes"], int)
    assert row["p999_s"] == float(raw["p999_s"]) and row["rate_hz"] == float(raw["rate_hz"])
    assert row["within_1khz_p999"] is {"true": True, "false": False}[raw["within_1khz_p999"]]
    assert row["timed_prefix"] == (int(raw["timed_prefix"]) if raw["timed_prefix"] else None)


def test_summary_and_verdict_types(report):
    raw = raw_row("summary", 1)
    row = report.summary.rows[1]
    meets = ["meets_hand", "meets_eye", "meets_both"] if report.summary.layout == skelbench_report.CURRENT else ["meets_targets"]
    assert row["built"] is (raw["built"] == "true")
    assert all(row[m] is (raw[m] == "true") for m in meets)
    assert row["rel_l2_mean"] == float(raw["rel_l2_mean"])
    assert report.verdict.column("scene") == [line.split(",")[0] for line in raw_lines("verdict")[1:]]
    assert all(isinstance(j, int) for j in report.verdict.column("judged"))


def test_a_verdict_per_scene_and_use(fresh, fresh_dir):
    raw = raw_rows(fresh_dir, "verdict")
    assert [(r["scene"], r["use"]) for r in fresh.verdict] == [("box", u) for u in USES]
    for row, text in zip(fresh.verdict, raw):
        assert row["budget_s"] == float(text["budget_s"]) and isinstance(row["budget_s"], float)
        assert row["judged"] == int(text["judged"]) and row["meeting"] == int(text["meeting"])
        assert isinstance(row["judged"], int) and isinstance(row["meeting"], int)
        # The targets of the metrics the use judges, and none of the others.
        judged = {"hand": {"force", "stiffness"}, "eye": {"field", "dent"}, "both": {"field", "dent", "force", "stiffness"}}[row["use"]]
        for name in ("field", "dent", "force", "stiffness"):
            assert (row[f"{name}_target"] is not None) == (name in judged), (row["use"], name)
            if name in judged:
                assert row[f"{name}_target"] == float(text[f"{name}_target"])
        # Lists as tuples of names, None when empty; a chosen configuration or none.
        assert row["at_target"] == (tuple(text["at_target"].split(";")) if text["at_target"] else None)
        for name in ("field", "dent", "force", "stiffness"):
            tied = text[f"nearest_{name}_tied"]
            assert row[f"nearest_{name}_tied"] == (tuple(tied.split(";")) if tied else None)
            assert row[f"nearest_{name}_worst"] == (float(text[f"nearest_{name}_worst"]) if text[f"nearest_{name}_worst"] else None)
        assert (row["cheapest"] is None) == (row["meeting"] == 0)
        assert (row["cheapest_memory_bytes"] is None) == (row["cheapest"] is None)
        print(f"\nbox {row['use']}: chosen {row['cheapest']}, {row['meeting']} of {row['judged']} judged meet; "
              f"nearest on force {row['nearest_force']} ({row['nearest_force_worst']})")


def test_summary_meets_a_column_per_use(fresh, fresh_dir):
    raw = raw_rows(fresh_dir, "summary")
    assert [r["method"] for r in fresh.summary] == [r["method"] for r in raw]
    for row, text in zip(fresh.summary, raw):
        for u in USES:
            assert row[f"meets_{u}"] is {"true": True, "false": False}[text[f"meets_{u}"]]
    # zero/field beats no motion nowhere, so it meets no use.
    zero = next(r for r in fresh.summary if r["method"] == "zero/field")
    assert not any(zero[f"meets_{u}"] for u in USES)
    # What a use's verdict counts as meeting is what summary.csv says meets it.
    for v in fresh.verdict:
        assert v["meeting"] == sum(r[f"meets_{v['use']}"] for r in fresh.summary if r["scene"] == v["scene"])


def test_metrics_carry_the_references_resolution(fresh, fresh_dir):
    raw = [line.split(",") for line in (fresh_dir / "metrics.csv").read_text(encoding="utf-8").splitlines()]
    header = raw[0]
    columns = ["rel_l2_resolution", "dent_rel_l2_resolution", "force_resolution", "stiffness_resolution", "resolution_basis"]
    assert header[header.index("stiffness_error") + 1:header.index("stiffness_error") + 6] == columns
    unquoted = [i for i, line in enumerate(raw[1:]) if len(line) == len(header)]
    assert unquoted, "every metrics.csv line is quoted"
    for i in unquoted:
        row, text = fresh.metrics.rows[i], dict(zip(header, raw[1 + i]))
        for c in columns[:4]:
            assert row[c] == (float(text[c]) if text[c] else None), (i, c)
        # Every step with a reference has a field resolution; the force only at indentations.
        assert isinstance(row["rel_l2_resolution"], float) and row["rel_l2_resolution"] > 0
        assert row["resolution_basis"] in ("per_vertex", "max_bound")
        if row["kind"] == "force":
            assert row["force_resolution"] is None and row["stiffness_resolution"] is None
        else:
            assert isinstance(row["force_resolution"], float)


def test_quoted_cells_are_read_whole(report):
    # calibration.csv's `train loads` holds commas, so the writer quotes it.
    line = raw_lines("calibration")[1]
    quoted = re.search(r'"([^"]*)"', line).group(1)
    assert report.calibration.rows[0]["train loads"] == quoted
    assert report.calibration.rows[0]["w0^2 (1/s^2)"] == float(line.split(",")[2])


def test_run_json_is_a_run(report):
    raw = json.loads((REPORT / "run.json").read_text())
    run = report.run
    assert isinstance(run, skelbench_report.Run) and isinstance(run.machine, skelbench_report.Machine)
    assert run.command == raw["command"] and run.git_revision == raw["git_revision"] and run.git_dirty is raw["git_dirty"]
    assert run.machine.cores == raw["machine"]["cores"] and run.machine.memory_bytes == raw["machine"]["memory_bytes"]
    assert report.results["format"] == "skelbench-report"


def test_reads_the_version_the_writer_writes():
    source = (REPO / "crates" / "report" / "src" / "report.rs").read_text()
    written = int(re.search(r"pub const REPORT_VERSION: u32 = (\d+);", source).group(1))
    assert skelbench_report.REPORT_VERSION == written


# Refusals, on small copies of the committed report (results.json replaced by a small one).
@pytest.fixture
def copy(tmp_path):
    folder = tmp_path / "report"
    folder.mkdir()
    for f in REPORT.iterdir():
        if f.suffix in (".csv",) or f.name in ("run.json", "COMPLETE"):
            shutil.copy(f, folder / f.name)
    (folder / "results.json").write_text(json.dumps({"format": "skelbench-report", "version": 2, "scenes": []}))
    return folder


def refusal(folder) -> str:
    with pytest.raises(ReportError) as e:
        skelbench_report.read(folder)
    message = str(e.value)
    print(f"\nrefused: {message}")
    assert "\n" not in message
    return message


def test_small_copy_reads(copy):
    assert len(skelbench_report.read(copy).metrics) == len(raw_lines("metrics")) - 1


def test_refuses_a_folder_without_complete(copy):
    (copy / "COMPLETE").unlink()
    assert "no COMPLETE marker" in refusal(copy) and str(copy) in refusal(copy)


@pytest.mark.parametrize("version", [1, 3, None, "2"])
def test_refuses_another_version(copy, version):
    results = {"format": "skelbench-report", "scenes": []}
    if version is not None:
        results["version"] = version
    (copy / "results.json").write_text(json.dumps(results))
    message = refusal(copy)
    assert "results.json" in message and "version" in message
    assert ("reads version 2" in message) if isinstance(version, int) or version is None else ("is not an integer" in message)


def test_refuses_another_format(copy):
    (copy / "results.json").write_text(json.dumps({"format": "skelbench-sweep", "version": 2}))
    assert "not a skelbench-report file" in refusal(copy)


def test_refuses_a_missing_table(copy):
    (copy / "cost.csv").unlink()
    assert "cost.csv: missing" in refusal(copy)


def test_refuses_a_missing_column(copy):
    text = (copy / "verdict.csv").read_text().replace("judged", "judges", 1)
    (copy / "verdict.csv").write_text(text)
    assert "verdict.csv: no column judged" in refusal(copy)


@pytest.fixture
def fresh_copy(fresh_dir, tmp_path):
    folder = tmp_path / "fresh"
    shutil.copytree(fresh_dir, folder)
    return folder


def drop_column(path: Path, column: str) -> None:
    lines = path.read_text(encoding="utf-8").splitlines()
    header = lines[0].split(",")
    k = header.index(column)
    assert all('"' not in line for line in lines), f"{path.name} has quoted cells"
    path.write_text("\n".join(",".join(c for j, c in enumerate(line.split(",")) if j != k) for line in lines) + "\n")


def test_refuses_a_missing_column_of_the_current_layout(fresh_copy):
    text = (fresh_copy / "verdict.csv").read_text().replace(",judged,", ",judges,", 1)
    (fresh_copy / "verdict.csv").write_text(text)
    assert "verdict.csv: no column judged (" in refusal(fresh_copy)


def test_a_current_table_missing_a_resolution_is_not_read_as_the_older_layout(fresh_copy):
    drop_column(fresh_copy / "metrics.csv", "resolution_basis")
    message = refusal(fresh_copy)
    assert "metrics.csv: no column resolution_basis (" in message


def test_reads_a_calibration_table_without_fitted_values(fresh_copy):
    # A run without a family that trains writes calibration.csv without the fitted columns.
    path = fresh_copy / "calibration.csv"
    lines = path.read_text(encoding="utf-8").splitlines()
    path.write_text(",".join(c for c in lines[0].split(",") if c not in skelbench_report.OPTIONAL["calibration"]) + "\n")
    r = skelbench_report.read(fresh_copy)
    assert len(r.calibration) == 0 and "scene" in r.calibration.columns and "w0^2 (1/s^2)" not in r.calibration.columns


def test_refuses_a_bad_number_naming_line_and_column(copy):
    lines = (copy / "no_model.csv").read_text().splitlines()
    cells = lines[3].split(",")
    cells[4] = "1.0x"
    lines[3] = ",".join(cells)
    (copy / "no_model.csv").write_text("\n".join(lines) + "\n")
    message = refusal(copy)
    assert "no_model.csv: line 4, column rel_l2: '1.0x' is not a number" in message


def test_refuses_a_bad_run_json(copy):
    run = json.loads((copy / "run.json").read_text())
    del run["machine"]["cores"]
    (copy / "run.json").write_text(json.dumps(run))
    assert "run.json: machine has no cores" in refusal(copy)


def test_refuses_a_file_path():
    with pytest.raises(ReportError, match="not a folder"):
        skelbench_report.read(REPORT / "metrics.csv")


# DataFrames (pandas optional).
def test_dataframes(report):
    pd = pytest.importorskip("pandas", reason="pandas not installed (pip install -r tests/requirements.txt)")
    frames = skelbench_report.to_dataframes(REPORT)
    for name, table in report.tables().items():
        assert len(frames[name]) == len(table), name
        assert list(frames[name].columns) == list(table.columns)
    m = frames["metrics"]
    assert str(m["rel_l2"].dtype) == "Float64" and str(m["step"].dtype) == "Int64" and str(m["scene"].dtype) == "string"
    raw = raw_row("metrics", 0)
    assert m.loc[0, "rel_l2"] == float(raw["rel_l2"])
    assert pd.isna(m.loc[0, "depth_m"])
    assert str(frames["cost"]["within_1khz_p999"].dtype) == "boolean"
    assert frames["run"].loc[0, "git_revision"] == report.run.git_revision
    print(f"\nDataFrames: {', '.join(f'{k} {len(v)}' for k, v in frames.items())}")


def test_dataframes_of_the_new_columns(fresh, fresh_dir):
    pytest.importorskip("pandas", reason="pandas not installed (pip install -r tests/requirements.txt)")
    frames = skelbench_report.to_dataframes(fresh_dir)
    v, s, m = frames["verdict"], frames["summary"], frames["metrics"]
    assert str(v["use"].dtype) == "string" and str(v["budget_s"].dtype) == "Float64" and str(v["meeting"].dtype) == "Int64"
    assert list(v["use"]) == list(USES)
    assert all(str(s[f"meets_{u}"].dtype) == "boolean" for u in USES)
    assert str(m["rel_l2_resolution"].dtype) == "Float64" and str(m["resolution_basis"].dtype) == "string"
    assert m["force_resolution"][m["kind"] == "force"].isna().all()


# Every report a run can write: a --method subset (no method table, no fitted values), a
# --scene subset, the sweep report, and a trend page over reports.
@pytest.fixture(scope="module")
def method_subset_dir(skelbench, tmp_path_factory) -> Path:
    """`skelbench run --scene box --method zero`: a report without any method table
    (`budget.csv`) and without fitted values in `calibration.csv`."""
    out = tmp_path_factory.mktemp("subset") / "zero"
    cmd = [str(skelbench), "run", "--root", str(ROOT), "--scene", "box", "--method", "zero", "--updates", "1000", "--warmup", "0",
           "--no-charts", "--no-vertices", "--quiet", "--out", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=3600)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return out


def test_reads_a_method_subset(method_subset_dir):
    assert not (method_subset_dir / "budget.csv").exists()
    r = skelbench_report.read(method_subset_dir)
    assert r.method_tables == {} and r.budget is None
    assert set(r.summary.column("method")) == {"zero/field"}
    assert list(r.calibration.columns) == [*skelbench_report.COLUMNS["run"]["calibration"]["leading"],
                                           *skelbench_report.COLUMNS["run"]["calibration"]["trailing"]]
    assert len(r.calibration) == 0
    for name, table in r.tables().items():
        assert list(table.columns) == header_of(method_subset_dir, name), name
        assert len(table) == len((method_subset_dir / f"{name}.csv").read_text(encoding="utf-8").splitlines()) - 1, name


def test_reads_a_scene_subset_with_its_method_tables(fresh, fresh_dir):
    # `--scene box` with frame/corrected: the error budget is a method table of the run.
    assert set(fresh.summary.column("scene")) == {"box"}
    ids = skelbench_report.method_table_ids(fresh.results)
    assert "budget" in ids and set(fresh.method_tables) == set(ids)
    assert list(fresh.budget.columns) == header_of(fresh_dir, "budget")
    assert fresh.budget.types["model_rel_l2"] == "float" and all(v is None or isinstance(v, float) for v in fresh.budget.column("model_rel_l2"))


def test_reads_the_method_tables_of_the_committed_report(report):
    assert list(report.method_tables) == ["budget"]
    assert len(report.budget) == len(raw_lines("budget")) - 1
    assert list(report.budget.columns) == raw_lines("budget")[0].split(",") == readme_columns("budget")


def test_reads_the_committed_sweep_report():
    folder = REPO / "reports" / "sweeps"
    s = skelbench_report.read_sweep(folder)
    for name, table in s.tables().items():
        lines = (folder / f"{name}.csv").read_text(encoding="utf-8").splitlines()
        assert list(table.columns) == lines[0].split(",") == list(skelbench_report.SWEEP_SCHEMAS[name]), name
        assert len(table) == len(lines) - 1, name
    assert s.sweeps["format"] == "skelbench-sweep-report" and s.run.git_revision
    row = s.points.rows[0]
    assert isinstance(row["point"], int) and isinstance(row["failed"], bool) and (row["rel_l2"] is None or isinstance(row["rel_l2"], float))
    assert {r["sweep"] for r in s.points} == {sw["manifest"]["name"] for sw in s.sweeps["sweeps"]}


def test_refuses_a_sweep_report_as_a_run_report_and_the_reverse(report):
    with pytest.raises(ReportError, match="sweeps/results.json: missing"):
        skelbench_report.read(REPO / "reports" / "sweeps")
    with pytest.raises(ReportError, match="sweeps.json: missing"):
        skelbench_report.read_sweep(REPORT)


def test_reads_a_trend(skelbench, fresh_dir, method_subset_dir, tmp_path):
    reports = tmp_path / "reports"
    reports.mkdir()
    shutil.copytree(fresh_dir, reports / "a")
    shutil.copytree(method_subset_dir, reports / "b")
    out = tmp_path / "trend"
    cmd = [str(skelbench), "trend", str(reports), "--out", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    t = skelbench_report.read_trend(out)
    assert list(t.charts) == ["box"]
    chart = t.charts["box"]
    assert list(chart.columns) == skelbench_report.COLUMNS["trend"]["chart_columns"]
    lines = (out / "trend_box.csv").read_text(encoding="utf-8").splitlines()
    assert len(chart) == len(lines) - 1 > 0
    assert {r["method"] for r in chart} <= {*skelbench_report.read(fresh_dir).summary.column("method"), "zero/field"}
    assert all(isinstance(r["value"], float) and isinstance(r["drawn_at_floor"], bool) for r in chart)
    with pytest.raises(ReportError, match="not a trend page"):
        skelbench_report.read_trend(fresh_dir)
