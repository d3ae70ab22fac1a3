#!/usr/bin/env python3
"""The ranges over the scenes that the README and docs/*.md quote, from a report folder's CSV
files.

    python3 scripts/readme_ranges.py [REPORT_DIR]        (default: reports/default-suite)

Standard library only. For every method configuration, the range (smallest-largest over the
scenes of the report) of
- accuracy (summary.csv): relative L2 field error, mean over the load steps and worst step; the
  same over the dent; force error, mean over the indentation depths and worst depth;
  stiffness error, mean and worst interval (all in %);
- cost (cost.csv): precompute time, memory of the precomputed state, median and p99.9 update;
and, for the frame-skeleton's error budget (budget.csv), per scene and load kind, the ranges over
the steps of the model's relative L2 error and of the interpolation floor. Each printed line is
`METHOD: QUANTITY a-b UNIT`; an empty cell (a quantity the method does not have) is left out.
"""

from __future__ import annotations

import csv
import sys
from collections import defaultdict
from pathlib import Path


def rows(path: Path) -> list[dict]:
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def num(cell: str) -> float | None:
    return None if cell in ("", None) else float(cell)


def pct(x: float) -> str:
    return f"{100 * x:.3g}"


def seconds(x: float) -> str:
    if x < 1e-6:
        return f"{x * 1e9:.3g} ns"
    if x < 1e-3:
        return f"{x * 1e6:.3g} µs"
    if x < 1:
        return f"{x * 1e3:.3g} ms"
    return f"{x:.3g} s"


def span(values, show) -> str:
    lo, hi = min(values), max(values)
    return show(lo) if show(lo) == show(hi) else f"{show(lo)}-{show(hi)}"


def main(argv: list[str]) -> int:
    report = Path(argv[1] if len(argv) > 1 else "reports/default-suite")
    for name in ("summary.csv", "cost.csv", "budget.csv"):
        if not (report / name).is_file():
            print(f"error: {report / name}: missing (is {report} a skelbench report folder?)", file=sys.stderr)
            return 2
    by_method: dict[str, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    accuracy = [("rel_l2_mean", "rel L2 mean"), ("rel_l2_worst", "rel L2 worst step"),
                ("dent_rel_l2_mean", "dent rel L2 mean"), ("dent_rel_l2_worst", "dent rel L2 worst step"),
                ("force_error_mean", "force error mean"), ("force_error_worst", "force error worst depth"),
                ("stiffness_error_mean", "stiffness error mean"),
                ("stiffness_error_worst", "stiffness error worst interval")]
    for r in rows(report / "summary.csv"):
        for col, _ in accuracy:
            v = num(r.get(col, ""))
            if v is not None:
                by_method[r["method"]][col].append(v)
    cost = [("precompute_s", "precompute"), ("memory_bytes", "memory"),
            ("median_s", "median update"), ("p999_s", "p99.9 update")]
    for r in rows(report / "cost.csv"):
        for col, _ in cost:
            v = num(r.get(col, ""))
            if v is not None:
                by_method[r["method"]][col].append(v)
    for method in sorted(by_method):
        got = by_method[method]
        for col, label in accuracy:
            if got[col]:
                print(f"{method}: {label} {span(got[col], pct)} %")
        for col, label in cost:
            if got[col]:
                show = (lambda b: f"{b / 1e6:.3g} MB") if col == "memory_bytes" else seconds
                print(f"{method}: {label} {span(got[col], show)}")
    budget: dict[tuple[str, str], dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    for r in rows(report / "budget.csv"):
        for col in ("model_rel_l2", "floor_rel_l2", "reference_force_rel_l2", "skeleton"):
            v = num(r.get(col, ""))
            if v is not None:
                budget[(r["method"], r["kind"])][col].append(v)
                budget[(r["method"], r["kind"] + " " + r["scene"])][col].append(v)
    for (method, what) in sorted(budget):
        for col, vals in budget[(method, what)].items():
            print(f"budget {method} {what}: {col} {span(vals, pct)} %")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
