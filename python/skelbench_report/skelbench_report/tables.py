"""The CSV tables of a report folder and the type of each of their columns.

The columns are those of report format `skelbench-report` version 2 (`reports/README.md`,
"Columns"), in the order of `columns.json` beside this file: generated from the Rust writer's
typed rows (`crates/report/src/csv_files.rs`, `crates/report/src/columns.rs`; a Rust test holds the
committed file to them, `SKELBENCH_BLESS=1 cargo test -p skelbench-report columns` rewrites it).
This module adds only each column's type. Numbers are written in Rust's `{:e}`
(shortest round trip, `2.5e-4`), which `float` reads back exactly; an empty cell means no value
and is read as `None`. Quantities are in SI units as the column names say (`_s` seconds, `_m`
metres, `_n` newtons, `_bytes` bytes, `_hz` hertz); the error columns are ratios (1 = 100 %).

Two layouts of version 2 are read (`LAYOUTS`): `current`, with one verdict per scene and use
(`verdict.csv`), `meets_hand`/`meets_eye`/`meets_both` in `summary.csv` and the reference's
resolution in `metrics.csv`; and `single-verdict`, the reports written before (one verdict per
scene, `meets_targets`, no resolution columns). Each table is read in the layout its header
matches; `Table.layout` says which. A header with a column of the current layout only is read
as the current layout, so a damaged current file is refused rather than read as the older one.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

# Column types: the cell text -> value conversions. Each raises ValueError on a bad cell.
STR = "str"
FLOAT = "float"
INT = "int"
BOOL = "bool"
LIST = "list"  # names separated by `;` (the `uninformative` columns), read as a tuple of str
FLOAT_OR_DASH = "float-or-dash"  # a number, or `-` for none (calibration.csv's fitted values)


def _bool(cell: str) -> bool:
    if cell == "true":
        return True
    if cell == "false":
        return False
    raise ValueError(f"{cell!r} is not true or false")


def _int(cell: str) -> int:
    try:
        return int(cell)
    except ValueError:
        raise ValueError(f"{cell!r} is not an integer") from None


def _float(cell: str) -> float:
    try:
        return float(cell)
    except ValueError:
        raise ValueError(f"{cell!r} is not a number") from None


def _float_or_dash(cell: str) -> float | None:
    return None if cell == "-" else _float(cell)


PARSERS: dict[str, Callable[[str], Any]] = {
    STR: str,
    FLOAT: _float,
    INT: _int,
    BOOL: _bool,
    LIST: lambda cell: tuple(cell.split(";")),
    FLOAT_OR_DASH: _float_or_dash,
}


def _floats(*names: str) -> dict[str, str]:
    return {n: FLOAT for n in names}


_FIELD = ("rel_l2", "dent_rel_l2", "far_rel_l2", "max_error", "contact_error", "anchor_error")
# The metrics a verdict judges, as metrics.csv names them, and their targets' names.
_METRICS = ("rel_l2", "dent_rel_l2", "force_error", "stiffness_error")
_TARGETS = ("field", "dent", "force", "stiffness")

# The files and columns of every report the writer writes (generated from the Rust definitions).
COLUMNS: dict[str, Any] = json.loads((Path(__file__).parent / "columns.json").read_text(encoding="utf-8"))

# The type of each column of each table of a version-2 report folder: file stem -> {column: type}.
_TYPES: dict[str, dict[str, str]] = {
    "metrics": {
        "scene": STR, "load": STR, "kind": STR, "step": INT, "depth_m": FLOAT, "method": STR, "role": STR,
        "rel_l2": FLOAT, "dent_rel_l2": FLOAT, "far_rel_l2": FLOAT, "dent_vertices": INT, "max_error": FLOAT,
        "max_error_at": INT, "contact_error": FLOAT, "contact_vertex": INT, "anchor_error": FLOAT,
        "rms_over_peak": FLOAT, "reference_peak_m": FLOAT,
        **_floats("force_x_n", "force_y_n", "force_z_n", "reference_force_x_n", "reference_force_y_n", "reference_force_z_n"),
        "force_error": FLOAT, "stiffness_error": FLOAT,
        # The reference's resolution of each metric at the step (reports/README.md, "The
        # reference's resolution"); `resolution_basis` is `per_vertex` or `max_bound`.
        **_floats("rel_l2_resolution", "dent_rel_l2_resolution", "force_resolution", "stiffness_resolution"),
        "resolution_basis": STR,
        "inverted_triangles": INT, "settle_ticks": INT, "uninformative": LIST, "failure": STR, "vertices_file": STR,
    },
    "summary": {
        "scene": STR, "method": STR, "built": BOOL, "steps_evaluated": INT, "steps_total": INT,
        **_floats(
            "rel_l2_mean", "rel_l2_worst", "dent_rel_l2_mean", "dent_rel_l2_worst", "far_rel_l2_mean", "max_error_mean",
            "contact_error_mean", "anchor_error_mean", "force_error_mean", "force_error_worst", "stiffness_error_mean",
            "stiffness_error_worst", "rms_over_peak_mean", "median_update_s", "p999_update_s", "held_out_rel_l2",
            "held_out_force_error",
        ),
        "meets_hand": BOOL, "meets_eye": BOOL, "meets_both": BOOL, "uninformative": LIST, "first_failure": STR,
        # Whether the row is an outside entry (`skelbench merge`): its answers scored by skelbench,
        # its cost declared by its authors.
        "outside": BOOL,
    },
    "no_model": {
        "scene": STR, "load": STR, "step": INT, "depth_m": FLOAT, **_floats(*_FIELD, "force_error", "stiffness_error"),
    },
    "anchors": {
        "scene": STR, "load": STR, "step": INT, "method": STR, "feature": INT, "vertex": INT, "kind": STR, "hole": INT,
        "error": FLOAT, "reference_m": FLOAT,
    },
    "cost": {
        "scene": STR, "method": STR, "precompute_s": FLOAT, "memory_bytes": INT, "heap_retained_bytes": INT,
        "heap_peak_bytes": INT, "trajectory_updates": INT, "timed_updates": INT, "timed_prefix": INT,
        "warmup_updates": INT, "succeeded_updates": INT, "failed_updates": INT, "contact_moves": INT,
        **_floats("median_s", "p99_s", "p999_s", "max_s", "rate_hz"), "over_1ms": INT, "within_1khz_p999": BOOL,
        # The timing rounds and the 95 % intervals of the quantiles over them; the counted work
        # (machine-independent) per update (mean, largest) and of the precompute.
        "rounds": INT,
        **_floats("interval_coverage", "median_s_lo", "median_s_hi", "p99_s_lo", "p99_s_hi", "p999_s_lo", "p999_s_hi"),
        **_floats("update_flops_mean", "update_bytes_read_mean", "update_bytes_written_mean"),
        "update_flops_max": INT, "update_bytes_read_max": INT, "update_bytes_written_max": INT,
        "precompute_flops": INT, "precompute_bytes_read": INT, "precompute_bytes_written": INT,
    },
    # One row per scene and use (`hand`, `eye`, `both`; reports/README.md, "Verdicts per use"):
    # a target is empty where the use does not judge the metric; `cheapest` is the chosen
    # configuration (empty where none meets the use); the `{metric}_*` columns are the chosen
    # one's worst error, the resolution at that step and its margin; `at_target` and
    # `nearest_*_tied` list configurations.
    "verdict": {
        "scene": STR, "use": STR, "budget_s": FLOAT,
        **_floats("field_target", "dent_target", "force_target", "stiffness_target"),
        "judged": INT, "meeting": INT, "cheapest": STR, "cheapest_p999_s": FLOAT, "cheapest_memory_bytes": INT,
        "cheapest_precompute_s": FLOAT,
        **{f"{m}_{part}": FLOAT for m in _METRICS for part in ("worst", "resolution", "margin")},
        "binding_metric": STR, "binding_margin": FLOAT, "runner_up": STR, "runner_up_p999_s": FLOAT,
        "runner_up_binding_metric": STR, "runner_up_binding_margin": FLOAT, "at_target": LIST,
        **{
            column: kind
            for name in _TARGETS
            for column, kind in ((f"nearest_{name}", STR), (f"nearest_{name}_worst", FLOAT),
                                 (f"nearest_{name}_resolution", FLOAT), (f"nearest_{name}_tied", LIST))
        },
    },
    "failures": {"scene": STR, "method": STR, "stage": STR, "load": STR, "step": INT, "cause": STR},
}

_CALIBRATION = COLUMNS["run"]["calibration"]
# calibration.csv: its fixed columns (a table for reading: the held-out columns are text such as
# `740% / 763%`), and the types of the fitted values the built-in families write between them
# (any other fitted-value column is read as text).
CALIBRATION_LEADING: tuple[str, ...] = tuple(_CALIBRATION["leading"])
CALIBRATION_TRAILING: tuple[str, ...] = tuple(_CALIBRATION["trailing"])
PARAMETER_TYPES: dict[str, str] = {"w0^2 (1/s^2)": FLOAT_OR_DASH, "b (1/(m^2 s^2))": STR, "modulus factor s": FLOAT}

# The method tables (`{id}.csv`, their columns from the method family): the types of the columns
# of the built-in ones; another column is read as text.
METHOD_TABLE_TYPES: dict[str, dict[str, str]] = {
    "budget": {
        "scene": STR, "method": STR, "load": STR, "kind": STR, "step": INT, "depth_m": FLOAT,
        **_floats(
            "model_rel_l2", "model_dent_rel_l2", "model_far_rel_l2", "reference_force_rel_l2",
            "reference_force_dent_rel_l2", "reference_force_far_rel_l2", "floor_rel_l2", "floor_dent_rel_l2",
            "floor_far_rel_l2", "skeleton", "skeleton_reference_force", "contact_error",
        ),
    },
}

# The sweep report's tables (`reports/sweeps`): the type of each column.
SWEEP_TYPES: dict[str, dict[str, str]] = {
    "points": {
        "sweep": STR, "point": INT, "scene": STR, "load": STR, "step": INT,
        **_floats("value", "x_m", "y_m", "depth_m", "reference_peak_m", "reference_force_n", "reference_error", "reference_force_error"),
        "method": STR, **_floats("rel_l2", "dent_rel_l2", "max_error", "anchor_error", "force_error"),
        "inverted_triangles": INT, **_floats("median_update_s", "p999_update_s"), "failed": BOOL, "cause": STR,
    },
    "failures": {"sweep": STR, "point": INT, "scene": STR, "load": STR, "method": STR, "cause": STR},
}

# A trend page's chart data (`trend_SCENE.csv` of `skelbench trend`).
TREND_TYPES: dict[str, str] = {"metric": STR, "method": STR, "report": STR, "value": FLOAT, "drawn_at_floor": BOOL}


def _ordered(columns: list[str], types: dict[str, str], what: str) -> dict[str, str]:
    missing = [c for c in columns if c not in types]
    if missing:
        raise ImportError(f"skelbench_report: no type for column {', '.join(missing)} of {what} (columns.json is newer than the reader)")
    return {c: types[c] for c in columns}


# Every table of a version-2 report folder: file stem -> {column: type}, in the file's order
# (`columns.json`); calibration.csv with the built-in families' fitted values.
SCHEMAS: dict[str, dict[str, str]] = {
    **{stem: _ordered(t["columns"], _TYPES[stem], t["file"]) for stem, t in COLUMNS["run"]["tables"].items()},
    "calibration": {
        **{c: STR for c in CALIBRATION_LEADING}, **PARAMETER_TYPES, **{c: STR for c in CALIBRATION_TRAILING},
    },
}

# The sweep report's tables in the file's order.
SWEEP_SCHEMAS: dict[str, dict[str, str]] = {
    stem: _ordered(t["columns"], SWEEP_TYPES[stem], t["file"]) for stem, t in COLUMNS["sweep"]["tables"].items()
}
TREND_SCHEMA: dict[str, str] = _ordered(COLUMNS["trend"]["chart_columns"], TREND_TYPES, "trend_SCENE.csv")


CURRENT = "current"
SINGLE_VERDICT = "single-verdict"


def _single_verdict() -> dict[str, dict[str, str]]:
    """The tables of the `single-verdict` layout that differ from the current one."""
    metrics = {c: t for c, t in SCHEMAS["metrics"].items() if not c.endswith("_resolution") and c != "resolution_basis"}
    summary = {}
    for c, t in SCHEMAS["summary"].items():
        if c == "meets_hand":
            summary["meets_targets"] = BOOL
        elif c not in ("meets_eye", "meets_both", "outside"):
            summary[c] = t
    verdict = {
        "scene": STR, **_floats("field_target", "force_target", "stiffness_target"), "cheapest": STR,
        **_floats("rel_l2_worst", "force_error_worst", "stiffness_error_worst", "p999_s"), "judged": INT,
        "nearest_field": STR, "nearest_field_error": FLOAT, "nearest_force": STR, "nearest_force_error": FLOAT,
        "nearest_stiffness": STR, "nearest_stiffness_error": FLOAT,
    }
    return {"metrics": metrics, "summary": summary, "verdict": verdict}


# Every layout of version 2: layout name -> file stem -> {column: type}, in the file's order.
LAYOUTS: dict[str, dict[str, dict[str, str]]] = {CURRENT: SCHEMAS, SINGLE_VERDICT: {**SCHEMAS, **_single_verdict()}}

# Columns written only when the run had something to put in them: calibration.csv's fitted
# values are those of the families that trained in the run (none without one).
# cost.csv's rounds, intervals and counted work, and summary.csv's `outside`, came later in
# version 2 (`added_later` of columns.json, as the Rust reader): an older file reads them as
# empty.
OPTIONAL: dict[str, frozenset[str]] = {
    "calibration": frozenset(PARAMETER_TYPES),
    "cost": frozenset(COLUMNS["run"]["tables"]["cost"]["added_later"]),
    "summary": frozenset({"outside"}),
}


class ReportError(Exception):
    """A report folder that cannot be read: the message is one line naming the file."""


@dataclass(frozen=True)
class Table:
    """One CSV table of a report: `columns` in the file's order, `types` their types (`str`,
    `float`, `int`, `bool`, `list`, `float-or-dash`), `rows` one dict per data line with the
    parsed values (`None` for an empty cell), `layout` the layout of version 2 its header
    matched (`CURRENT` or `SINGLE_VERDICT`, see `LAYOUTS`)."""

    name: str
    columns: tuple[str, ...]
    types: dict[str, str]
    rows: tuple[dict[str, Any], ...]
    layout: str = CURRENT

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return iter(self.rows)

    def column(self, name: str) -> list[Any]:
        """Every row's value of the column `name`."""
        if name not in self.types:
            raise KeyError(f"{self.name}.csv has no column {name!r}")
        return [r[name] for r in self.rows]


def _open(path: Path) -> tuple[Any, list[str]]:
    """The CSV reader of `path` past its header, and the header."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ReportError(f"{path}: missing (a report of format version 2 has {path.name})") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError(f"{path}: cannot be read ({e})") from None
    reader = csv.reader(io.StringIO(text, newline=""))
    header = next(reader, None)
    if header is None:
        raise ReportError(f"{path}: empty (no header line)")
    if len(set(header)) != len(header):
        raise ReportError(f"{path}: a column name appears twice in the header")
    return reader, header


def _rows(path: Path, reader: Any, header: list[str], types: dict[str, str]) -> tuple[dict[str, Any], ...]:
    parsers = [PARSERS[types[c]] for c in header]
    rows = []
    for cells in reader:
        line = reader.line_num
        if len(cells) != len(header):
            raise ReportError(f"{path}: line {line} has {len(cells)} cells, the header {len(header)}")
        row = {}
        for column, parse, cell in zip(header, parsers, cells):
            try:
                row[column] = None if cell == "" else parse(cell)
            except ValueError as e:
                raise ReportError(f"{path}: line {line}, column {column}: {e}") from None
        rows.append(row)
    return tuple(rows)


def read_table(path: Path, name: str) -> Table:
    """Reads the CSV table `name` (a key of `SCHEMAS`) from `path`.

    Every column of the schema of one layout (`LAYOUTS`) must be in the header, but for the
    `OPTIONAL` ones; a column the schema does not list (one a later writer added) is kept as
    text. `calibration` is read by `read_calibration`. Fails with `ReportError`, one line naming
    the file, the line and the column of a bad cell.
    """
    if name == "calibration":
        return read_calibration(path)
    reader, header = _open(path)
    optional = OPTIONAL.get(name, frozenset())
    current_only = [c for c in SCHEMAS[name] if all(c not in LAYOUTS[k][name] for k in LAYOUTS if k != CURRENT)]
    candidates = [(k, LAYOUTS[k][name]) for k in LAYOUTS if k == CURRENT or not any(c in header for c in current_only)]

    def missing_of(schema: dict[str, str]) -> list[str]:
        return [c for c in schema if c not in header and c not in optional]

    # The layout the header matches best (the current one on a tie).
    layout, schema = min(candidates, key=lambda c: len(missing_of(c[1])))
    missing = missing_of(schema)
    if missing:
        raise ReportError(f"{path}: no column {', '.join(missing)} (not a version-2 {path.name})")
    types = {c: schema.get(c, STR) for c in header}
    return Table(name, tuple(header), types, _rows(path, reader, header, types), layout)


def read_calibration(path: Path) -> Table:
    """Reads `calibration.csv`: its fixed columns first and last (`CALIBRATION_LEADING`,
    `CALIBRATION_TRAILING`), between them one column per fitted value of the families that
    trained in the run, whatever they are (none where no configuration trained); the built-in
    ones typed by `PARAMETER_TYPES`, any other read as text."""
    reader, header = _open(path)
    lead, trail = len(CALIBRATION_LEADING), len(CALIBRATION_TRAILING)
    missing = [c for c in (*CALIBRATION_LEADING, *CALIBRATION_TRAILING) if c not in header]
    if missing:
        raise ReportError(f"{path}: no column {', '.join(missing)} (not a version-2 {path.name})")
    if tuple(header[:lead]) != CALIBRATION_LEADING or tuple(header[len(header) - trail:]) != CALIBRATION_TRAILING:
        raise ReportError(f"{path}: the header must begin with {', '.join(CALIBRATION_LEADING)} and end with {', '.join(CALIBRATION_TRAILING)}")
    types = {c: PARAMETER_TYPES.get(c, STR) for c in header}
    return Table("calibration", tuple(header), types, _rows(path, reader, header, types))


def read_typed(path: Path, name: str, schema: dict[str, str], strict: bool = True) -> Table:
    """Reads the CSV table `name` from `path` with the column types `schema`: every column of
    `schema` must be in the header where `strict` (a method table, whose columns its family
    chooses, is read with `strict=False`); a column it does not list is read as text."""
    reader, header = _open(path)
    missing = [c for c in schema if c not in header] if strict else []
    if missing:
        raise ReportError(f"{path}: no column {', '.join(missing)} (not a version-2 {path.name})")
    types = {c: schema.get(c, STR) for c in header}
    return Table(name, tuple(header), types, _rows(path, reader, header, types))
