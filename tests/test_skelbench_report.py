"""The report reader `python/skelbench_report` against the committed example report.

Checked: every table has one row per data line of its CSV file; values equal the raw CSV text
read independently here (split by hand, converted with `float`/`int`); empty cells are `None`;
`run.json` becomes a `Run`; the reader knows every column of the committed tables and reads
the format version the Rust writer writes; and it refuses, with one line naming the file, a
folder without `COMPLETE`, of another format or version, with a missing file or column or with
a cell that does not parse. The DataFrame tests skip where pandas is not installed.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
REPORT = REPO / "reports" / "default-suite"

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
    assert list(report.tables()[name].columns) == header
    assert list(skelbench_report.SCHEMAS[name]) == header, f"{name}.csv has columns the reader does not type"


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
    assert row["built"] is (raw["built"] == "true") and row["meets_targets"] is (raw["meets_targets"] == "true")
    assert row["rel_l2_mean"] == float(raw["rel_l2_mean"])
    assert report.verdict.column("scene") == [line.split(",")[0] for line in raw_lines("verdict")[1:]]
    assert all(isinstance(j, int) for j in report.verdict.column("judged"))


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
