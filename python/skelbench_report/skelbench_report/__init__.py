"""Reads a skelbench report folder (format `skelbench-report` version 2) into typed tables.

    import skelbench_report
    r = skelbench_report.read("reports/default-suite")
    r.metrics.column("rel_l2")[:2]      # floats; None where the cell is empty
    r.run.git_revision
    frames = skelbench_report.to_dataframes("reports/default-suite")  # needs pandas
    s = skelbench_report.read_sweep("reports/sweeps")                  # the sweep report
    t = skelbench_report.read_trend("reports/nightly/trend")           # a trend page's data

Answers of a method run outside skelbench (these need numpy; `transfer_field` uses scipy where installed):

    skelbench_report.write_displacements("mine.json", "box", "indent_center", steps)
    skelbench_report.write_entry("entry", "mine/coarse", "P1 FEM", answers, cost)
    u, report = skelbench_report.transfer_field(points, tets, field, render_vertices)

No dependency beyond the standard library for reading; `to_dataframes` needs pandas. The columns
and their units are described in `reports/README.md`.
"""

from .report import (
    COMPLETE, REPORT_FORMAT, REPORT_VERSION, SWEEP_FORMAT, SWEEP_VERSION, Machine, Report, Run, SweepReport, Trend, check_report,
    method_table_ids, read, read_run, read_sweep, read_trend, to_dataframes,
)
from .tables import (
    COLUMNS, CURRENT, LAYOUTS, METHOD_TABLE_TYPES, OPTIONAL, SCHEMAS, SINGLE_VERDICT, SWEEP_SCHEMAS, TREND_SCHEMA, ReportError, Table,
    read_calibration, read_table, read_typed,
)

# The writers of outside answers need numpy: imported on first use, so that reading a report
# needs the standard library only.
_LAZY = {
    **{n: "displacements" for n in (
        "DISPLACEMENTS_FORMAT", "DISPLACEMENTS_VERSION", "find_root", "render_mesh", "scene_load", "toml_string",
        "write_displacements", "write_entry", "write_forces",
    )},
    **{n: "transfer" for n in (
        "Location", "TransferError", "TransferReport", "TransferWarning", "boundary_faces", "locate", "transfer_field",
    )},
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "COLUMNS", "COMPLETE", "CURRENT", "LAYOUTS", "METHOD_TABLE_TYPES", "OPTIONAL", "REPORT_FORMAT", "REPORT_VERSION", "SCHEMAS",
    "SINGLE_VERDICT", "SWEEP_FORMAT", "SWEEP_SCHEMAS", "SWEEP_VERSION", "TREND_SCHEMA", "Machine", "Report", "ReportError", "Run",
    "SweepReport", "Table", "Trend", "check_report", "method_table_ids", "read", "read_calibration", "read_run", "read_sweep",
    "read_table", "read_trend", "read_typed", "to_dataframes",
    "DISPLACEMENTS_FORMAT", "DISPLACEMENTS_VERSION", "Location", "TransferError", "TransferReport", "TransferWarning",
    "boundary_faces", "find_root", "locate", "render_mesh", "scene_load", "toml_string", "transfer_field", "write_displacements",
    "write_entry", "write_forces",
]
__version__ = "0.1.0"
