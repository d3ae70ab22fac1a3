#!/usr/bin/env python3
"""Worst-step accuracy and cost per scene and configuration, as a Markdown table, from a report
folder's summary.csv and cost.csv (the table of the subtraction peer's ladder in
docs/findings.md).

    python3 scripts/ladder_table.py [REPORT_DIR [METHOD_REGEX]]
        (default: reports/default-suite, '^subtract/')

Standard library only. Columns: relative L2 field error and its dent part at the worst load
step, force and stiffness error at the worst indentation depth and interval (%), median and
p99.9 update (µs), precompute (s), memory of the precomputed state and the heap's peak during
the precompute (MB, 10^6 bytes). An empty cell is shown as -.
"""

from __future__ import annotations

import csv
import re
import sys
from pathlib import Path


def rows(path: Path) -> list[dict]:
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def num(cell: str | None) -> float | None:
    try:
        return float(cell) if cell not in (None, "") else None
    except ValueError:
        return None


def fmt(v: float | None, scale: float, digits: int) -> str:
    if v is None:
        return "-"
    x = v * scale
    if x == 0:
        return "0"
    if abs(x) >= 100:
        return f"{x:,.0f}"
    return f"{x:.{digits}g}" if abs(x) >= 1 else f"{x:.{digits - 1}g}"


def main() -> int:
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else "reports/default-suite")
    pattern = re.compile(sys.argv[2] if len(sys.argv) > 2 else "^subtract/")
    summary = rows(folder / "summary.csv")
    cost = {(r["scene"], r["method"]): r for r in rows(folder / "cost.csv")}
    print("| scene | configuration | rel L2 worst | dent worst | force worst | stiffness worst | median update | p99.9 update | precompute | memory | peak heap in precompute |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in summary:
        if not pattern.search(r["method"]):
            continue
        c = cost.get((r["scene"], r["method"]), {})
        cells = [
            r["scene"],
            r["method"],
            fmt(num(r["rel_l2_worst"]), 100, 3) + " %",
            fmt(num(r["dent_rel_l2_worst"]), 100, 3) + " %",
            fmt(num(r["force_error_worst"]), 100, 3) + " %",
            fmt(num(r["stiffness_error_worst"]), 100, 3) + " %",
            fmt(num(c.get("median_s")), 1e6, 3) + " µs",
            fmt(num(c.get("p999_s")), 1e6, 3) + " µs",
            fmt(num(c.get("precompute_s")), 1, 3) + " s",
            fmt(num(c.get("memory_bytes")), 1e-6, 3) + " MB",
            fmt(num(c.get("heap_peak_bytes")), 1e-6, 3) + " MB",
        ]
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
