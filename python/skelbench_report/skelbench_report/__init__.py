"""Reads a skelbench report folder (format `skelbench-report` version 2) into typed tables.

    import skelbench_report
    r = skelbench_report.read("reports/default-suite")
    r.metrics.column("rel_l2")[:2]      # floats; None where the cell is empty
    r.run.git_revision
    frames = skelbench_report.to_dataframes("reports/default-suite")  # needs pandas
    s = skelbench_report.read_sweep("reports/sweeps")                  # the sweep report
    t = skelbench_report.read_trend("reports/nightly/trend")           # a trend page's data

No dependency beyond the standard library; `to_dataframes` needs pandas. The columns and their
units are described in `reports/README.md`.
"""

from .report import (
    COMPLETE, REPORT_FORMAT, REPORT_VERSION, SWEEP_FORMAT, SWEEP_VERSION, Machine, Report, Run, SweepReport, Trend, check_report,
    method_table_ids, read, read_run, read_sweep, read_trend, to_dataframes,
)
from .tables import (
    COLUMNS, CURRENT, LAYOUTS, METHOD_TABLE_TYPES, OPTIONAL, SCHEMAS, SINGLE_VERDICT, SWEEP_SCHEMAS, TREND_SCHEMA, ReportError, Table,
    read_calibration, read_table, read_typed,
)

__all__ = [
    "COLUMNS", "COMPLETE", "CURRENT", "LAYOUTS", "METHOD_TABLE_TYPES", "OPTIONAL", "REPORT_FORMAT", "REPORT_VERSION", "SCHEMAS",
    "SINGLE_VERDICT", "SWEEP_FORMAT", "SWEEP_SCHEMAS", "SWEEP_VERSION", "TREND_SCHEMA", "Machine", "Report", "ReportError", "Run",
    "SweepReport", "Table", "Trend", "check_report", "method_table_ids", "read", "read_calibration", "read_run", "read_sweep",
    "read_table", "read_trend", "read_typed", "to_dataframes",
]
__version__ = "0.1.0"
