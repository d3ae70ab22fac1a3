#!/usr/bin/env python3
"""The reference's resolution of each metric per scene and load case, from a report's
`metrics.csv` (`*_resolution` columns, reports/README.md "The reference's resolution"), against
a quarter of each metric's target: the rule by which a reference is refined.

    python3 scripts/resolution_table.py [REPORT]   (default: reports/default-suite)

Prints a Markdown table (the largest resolution over each case's steps, in %) and, last, the
largest per metric over the suite with its case; exits 1 when a case's resolution exceeds a
quarter of its target (the case to refine). Targets: field 10 %, dent 15 %, force 7 %,
stiffness 20 % (the defaults of `skelbench run`; pass others as NAME=FRACTION after REPORT).
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

COLUMNS = {
    "field": "rel_l2_resolution",
    "dent": "dent_rel_l2_resolution",
    "force": "force_resolution",
    "stiffness": "stiffness_resolution",
}


def main(argv: list[str]) -> int:
    args = [a for a in argv if "=" not in a]
    targets = {"field": 0.10, "dent": 0.15, "force": 0.07, "stiffness": 0.20}
    for a in argv:
        if "=" in a:
            name, value = a.split("=", 1)
            if name not in targets:
                print(f"unknown target {name!r} (known: {', '.join(targets)})", file=sys.stderr)
                return 2
            targets[name] = float(value)
    report = Path(args[0] if args else "reports/default-suite")
    path = report / "metrics.csv"
    if not path.is_file():
        print(f"{path}: no such file (a report folder written by skelbench run)", file=sys.stderr)
        return 2
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    missing = [c for c in COLUMNS.values() if rows and c not in rows[0]]
    if missing:
        print(f"{path}: no column {', '.join(missing)} (a report written before the resolution was recorded)", file=sys.stderr)
        return 2
    cases: dict[tuple[str, str], dict[str, float]] = {}
    basis: dict[tuple[str, str], set[str]] = {}
    for r in rows:
        key = (r["scene"], r["load"])
        worst = cases.setdefault(key, {})
        basis.setdefault(key, set()).add(r.get("resolution_basis", ""))
        for name, col in COLUMNS.items():
            if r[col] != "":
                worst[name] = max(worst.get(name, 0.0), float(r[col]))
    quarter = {k: v / 4 for k, v in targets.items()}
    print("| scene | load | " + " | ".join(f"{n} (%, quarter of target {100 * quarter[n]:.3g})" for n in COLUMNS) + " | basis |")
    print("|---|---|" + "---|" * len(COLUMNS) + "---|")
    over = []
    for (scene, load), worst in sorted(cases.items()):
        cells = []
        for n in COLUMNS:
            if n in worst:
                flag = " **over**" if worst[n] > quarter[n] else ""
                if flag:
                    over.append((scene, load, n, worst[n]))
                cells.append(f"{100 * worst[n]:.3f}{flag}")
            else:
                cells.append("")
        print(f"| {scene} | {load} | " + " | ".join(cells) + f" | {', '.join(sorted(basis[(scene, load)]))} |")
    print()
    for n in COLUMNS:
        best = max(((w[n], k) for k, w in cases.items() if n in w), default=None)
        if best:
            print(f"largest {n} resolution: {100 * best[0]:.3f} % ({best[1][0]}/{best[1][1]}); a quarter of the target is {100 * quarter[n]:.3g} %")
    for scene, load, n, v in over:
        print(f"refine: {scene}/{load}: {n} resolution {100 * v:.3f} % above a quarter of the target ({100 * quarter[n]:.3g} %)")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
