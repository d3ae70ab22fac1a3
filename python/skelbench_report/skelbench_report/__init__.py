"""Reads a skelbench report folder (format `skelbench-report` version 2) into typed tables.

    import skelbench_report
    r = skelbench_report.read("reports/default-suite")
    r.metrics.column("rel_l2")[:2]      # floats; None where the cell is empty
    r.run.git_revision
    frames = skelbench_report.to_dataframes("reports/default-suite")  # needs pandas

No dependency beyond the standard library; `to_dataframes` needs pandas. The columns and their
units are described in `reports/README.md`.
"""

from .report import COMPLETE, REPORT_FORMAT, REPORT_VERSION, Machine, Report, Run, check_report, read, read_run, to_dataframes
from .tables import CURRENT, LAYOUTS, OPTIONAL, SCHEMAS, SINGLE_VERDICT, ReportError, Table, read_table

__all__ = [
    "COMPLETE", "CURRENT", "LAYOUTS", "OPTIONAL", "REPORT_FORMAT", "REPORT_VERSION", "SCHEMAS", "SINGLE_VERDICT", "Machine",
    "Report", "ReportError", "Run", "Table", "check_report", "read", "read_run", "read_table", "to_dataframes",
]
__version__ = "0.1.0"
