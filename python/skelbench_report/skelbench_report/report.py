"""A whole report folder: the run record, `results.json` and every CSV table.

A folder is read only when it is complete and of the format version this package reads, the
same rules as `skelbench compare` (`crates/regression/src/compare/read.rs`, `check_complete` and
`read_results`): the completion marker `COMPLETE` is written last by the run, so a folder
without it may hold files of different runs; `results.json` names the format
(`"format": "skelbench-report"`) and its version (`"version": 2`), and the CSV columns are
those of that version.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .tables import (
    COLUMNS, METHOD_TABLE_TYPES, SCHEMAS, SWEEP_SCHEMAS, TREND_SCHEMA, ReportError, Table, read_table, read_typed,
)

# The report format and version read here (`results.json` "format" and "version"; from
# columns.json: crates/report/src/report.rs REPORT_FORMAT, REPORT_VERSION).
REPORT_FORMAT = COLUMNS["format"]
REPORT_VERSION = COLUMNS["version"]
SWEEP_FORMAT = COLUMNS["sweep"]["format"]
SWEEP_VERSION = COLUMNS["sweep"]["version"]
COMPLETE = "COMPLETE"


@dataclass(frozen=True)
class Machine:
    """The machine of the run (`run.json` "machine"); `memory_bytes` in bytes."""

    cpu: str
    cores: int
    memory_bytes: int
    os: str
    hostname: str
    arch: str
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Run:
    """`run.json`: the command line, the start time (UTC, RFC 3339), the git revision and
    whether the tree had changes, the machine, the skelbench version and build profile.
    Fields a later writer added are kept in `extra`."""

    command: str
    started: str
    git_revision: str | None
    git_dirty: bool | None
    machine: Machine
    version: str
    profile: str
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Report:
    """A report folder read whole: `run`, `results` (the parsed `results.json`), one `Table`
    per CSV file every report has (`metrics`, `summary`, `no_model`, `anchors`, `cost`,
    `verdict`, `calibration`, `failures`), and `method_tables`, the tables of the method
    families that ran (`{id}.csv`, by id: the frame-skeleton's error budget is `budget`; a run
    without them has none)."""

    folder: Path
    run: Run
    results: dict[str, Any]
    metrics: Table
    summary: Table
    no_model: Table
    anchors: Table
    cost: Table
    verdict: Table
    calibration: Table
    failures: Table
    method_tables: dict[str, Table] = field(default_factory=dict)

    @property
    def budget(self) -> Table | None:
        """The frame-skeleton's error budget (`budget.csv`), where the run has it."""
        return self.method_tables.get("budget")

    def tables(self) -> dict[str, Table]:
        """Every CSV table by name: those of `SCHEMAS` in order, then the method tables."""
        return {**{name: getattr(self, name) for name in SCHEMAS}, **self.method_tables}


def _json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ReportError(f"{path}: missing") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError(f"{path}: cannot be read ({e})") from None
    except json.JSONDecodeError as e:
        raise ReportError(f"{path}: not JSON ({e})") from None


def _fields(cls, data: Any, path: Path, what: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """Splits the JSON object `data` into the dataclass `cls`'s fields and the rest."""
    if not isinstance(data, dict):
        raise ReportError(f"{path}: {what} is not an object")
    names = [f.name for f in dataclasses.fields(cls) if f.name != "extra"]
    missing = [n for n in names if n not in data]
    if missing:
        raise ReportError(f"{path}: {what} has no {', '.join(missing)}")
    return {n: data[n] for n in names}, {k: v for k, v in data.items() if k not in names}


def read_run(path: Path) -> Run:
    """Reads `run.json` into a `Run`; one line naming the file and field otherwise."""
    known, extra = _fields(Run, _json(path), path, "run.json")
    machine, machine_extra = _fields(Machine, known.pop("machine"), path, "machine")
    for name, kind in [("cores", int), ("memory_bytes", int)]:
        if not isinstance(machine[name], kind) or isinstance(machine[name], bool):
            raise ReportError(f"{path}: machine.{name} is not an integer")
    if known["git_dirty"] is not None and not isinstance(known["git_dirty"], bool):
        raise ReportError(f"{path}: git_dirty is not true, false or null")
    return Run(machine=Machine(**machine, extra=machine_extra), **known, extra=extra)


def _check_folder(folder: Path, name: str, fmt: str, version_read: int) -> dict[str, Any]:
    """Checks that `folder` is complete and that its JSON file `name` is of format `fmt` and
    version `version_read`; returns the parsed file."""
    if not folder.is_dir():
        raise ReportError(f"{folder}: not a folder")
    if not (folder / COMPLETE).is_file():
        raise ReportError(
            f"{folder}: not a complete report (no {COMPLETE} marker: the run that wrote it was interrupted "
            "or failed before finishing)"
        )
    path = folder / name
    results = _json(path)
    if not isinstance(results, dict) or results.get("format") != fmt:
        raise ReportError(f"{path}: not a {fmt} file")
    version = results.get("version")
    if version is None:
        raise ReportError(f"{path}: no report format version; this reader reads version {version_read}")
    if not isinstance(version, int) or isinstance(version, bool):
        raise ReportError(f"{path}: report format version {json.dumps(version)} is not an integer")
    if version != version_read:
        raise ReportError(f"{path}: report format version {version}; this reader reads version {version_read}")
    return results


def check_report(folder: Path) -> dict[str, Any]:
    """Checks that `folder` is a complete report of format version `REPORT_VERSION` and
    returns its parsed `results.json`; raises `ReportError` (one line) otherwise."""
    return _check_folder(Path(folder), "results.json", REPORT_FORMAT, REPORT_VERSION)


def method_table_ids(results: dict[str, Any]) -> list[str]:
    """The ids of the method tables of a run (`results.json` `scenes[].tables[].id`), in order of
    first appearance: the report has one `{id}.csv` per id. A report written before the method
    tables holds the frame-skeleton's error budget as each scene's `budget`: its id is
    `budget`."""
    ids: list[str] = []
    for scene in results.get("scenes", []) or []:
        found = [t["id"] for t in scene.get("tables", []) or [] if isinstance(t, dict) and isinstance(t.get("id"), str)]
        if scene.get("budget") is not None:
            found.append("budget")
        ids.extend(i for i in found if i not in ids)
    return ids


def read(folder: str | Path) -> Report:
    """Reads the report folder `folder` (written by `skelbench run`) into typed tables.

    Parameters
    ----------
    folder : str or Path
        The report folder (holding `COMPLETE`, `run.json`, `results.json` and the CSV tables).

    Returns
    -------
    Report
        `run` as a `Run`, `results` as parsed JSON, and a `Table` per CSV file, whose cells
        are parsed by column type (numbers as float or int, `true`/`false` as bool, the
        `uninformative` lists as tuples of str) and whose empty cells are `None`.

    Raises
    ------
    ReportError
        One line naming the folder or file: no `COMPLETE` marker, another format or version, a
        missing file or column, a cell that does not parse.
    """
    folder = Path(folder)
    results = check_report(folder)
    run = read_run(folder / "run.json")
    tables = {name: read_table(folder / f"{name}.csv", name) for name in SCHEMAS}
    methods = {
        i: read_typed(folder / f"{i}.csv", i, METHOD_TABLE_TYPES.get(i, {}), strict=False) for i in method_table_ids(results)
    }
    return Report(folder=folder, run=run, results=results, **tables, method_tables=methods)


@dataclass(frozen=True)
class SweepReport:
    """A sweep report folder (`skelbench sweep`, e.g. `reports/sweeps`): `run`, `sweeps` (the
    parsed `sweeps.json`), `points` (every point and method) and `failures`."""

    folder: Path
    run: Run
    sweeps: dict[str, Any]
    points: Table
    failures: Table

    def tables(self) -> dict[str, Table]:
        """Every CSV table by name, in `SWEEP_SCHEMAS` order."""
        return {name: getattr(self, name) for name in SWEEP_SCHEMAS}


def read_sweep(folder: str | Path) -> SweepReport:
    """Reads the sweep report folder `folder` (written by `skelbench sweep`): complete, its
    `sweeps.json` of format `SWEEP_FORMAT` version `SWEEP_VERSION`, `points.csv` and
    `failures.csv` in the columns of `columns.json`; `ReportError` (one line) otherwise."""
    folder = Path(folder)
    sweeps = _check_folder(folder, "sweeps.json", SWEEP_FORMAT, SWEEP_VERSION)
    run = read_run(folder / "run.json")
    tables = {name: read_typed(folder / COLUMNS["sweep"]["tables"][name]["file"], name, schema) for name, schema in SWEEP_SCHEMAS.items()}
    return SweepReport(folder=folder, run=run, sweeps=sweeps, **tables)


@dataclass(frozen=True)
class Trend:
    """A trend page folder (`skelbench trend`): its `index.html` and, per scene, the data of
    its chart (`trend_SCENE.csv`: per metric, method configuration and report, the value)."""

    folder: Path
    index: Path
    charts: dict[str, Table]


def read_trend(folder: str | Path) -> Trend:
    """Reads the trend page folder `folder` (written by `skelbench trend`): `index.html` and
    every `trend_SCENE.csv` in the columns of `columns.json`; `ReportError` (one line)
    otherwise."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ReportError(f"{folder}: not a folder")
    index = folder / "index.html"
    if not index.is_file():
        raise ReportError(f"{folder}: not a trend page (no index.html)")
    charts = {p.stem[len("trend_"):]: read_typed(p, p.stem, TREND_SCHEMA) for p in sorted(folder.glob("trend_*.csv"))}
    if not charts:
        raise ReportError(f"{folder}: not a trend page (no trend_SCENE.csv)")
    return Trend(folder=folder, index=index, charts=charts)


_DTYPES = {"str": "string", "float": "Float64", "int": "Int64", "bool": "boolean", "list": "object", "float-or-dash": "Float64"}


def to_dataframes(folder: str | Path) -> dict[str, Any]:
    """Reads the report folder `folder` (`read`) into one pandas DataFrame per CSV table
    (keys `metrics`, `summary`, ...), with pandas' nullable column types (`Float64`, `Int64`,
    `boolean`, `string`; an empty cell is `<NA>`), and `run`, a one-row DataFrame of `run.json`
    (the machine's fields prefixed `machine_`). Needs pandas (`pip install pandas`)."""
    try:
        import pandas as pd
    except ImportError:
        raise ReportError("to_dataframes needs pandas, which is not installed (pip install pandas)") from None
    report = read(folder)
    frames = {}
    for name, table in report.tables().items():
        columns = {c: [r[c] for r in table.rows] for c in table.columns}
        frames[name] = pd.DataFrame(
            {c: pd.Series(v, dtype=_DTYPES[table.types[c]]) for c, v in columns.items()}, columns=list(table.columns)
        )
    run = {k: v for k, v in dataclasses.asdict(report.run).items() if k not in ("machine", "extra")}
    run.update({f"machine_{k}": v for k, v in dataclasses.asdict(report.run.machine).items() if k != "extra"})
    frames["run"] = pd.DataFrame([run])
    return frames
