#!/usr/bin/env bash
# The verdict table of docs/verdicts.md, from a report's verdict.csv (report format version 2,
# one row per scene and use; default: reports/default-suite):
#   bash scripts/verdict_table.sh [REPORT_DIR]
# Per scene and use (hand, eye, both): the chosen configuration with its p99.9 update, or "none"
# and the configuration nearest to each of the use's targets with its worst error (%); the
# chosen one's binding metric and margin (percentage points); the runner-up with its binding
# margin and p99.9. Columns are found by name in the header.
set -euo pipefail
dir=${1:-reports/default-suite}
awk -F, '
function need(name) { if (!(name in col)) { print "verdict.csv: no column " name " (not a per-use verdict.csv)" > "/dev/stderr"; exit 2 } return col[name] }
function pct(x) { return x == "" ? "-" : sprintf("%.3g%%", 100 * x) }
function us(x) { return x == "" ? "-" : (x >= 1e-3 ? sprintf("%.3g ms", 1e3 * x) : sprintf("%.3g us", 1e6 * x)) }
function margin(m, g) { return m == "" ? "-" : sprintf("%s %+.2f pp", m, 100 * g) }
NR == 1 {
    for (i = 1; i <= NF; i++) col[$i] = i
    n = split("scene use cheapest cheapest_p999_s binding_metric binding_margin runner_up runner_up_p999_s runner_up_binding_metric runner_up_binding_margin", names, " ")
    for (k = 1; k <= n; k++) need(names[k])
    split("field dent force stiffness", metrics, " ")
    for (k = 1; k <= 4; k++) { need(metrics[k] "_target"); need("nearest_" metrics[k]); need("nearest_" metrics[k] "_worst") }
    print "| scene | use | chosen (p99.9) | binding margin | runner-up (binding margin, p99.9) |"
    print "|---|---|---|---|---|"
    next
}
{
    if ($col["cheapest"] != "") {
        chosen = $col["cheapest"] " (" us($col["cheapest_p999_s"]) ")"
    } else {
        near = ""
        for (k = 1; k <= 4; k++) {
            m = metrics[k]
            if ($col[m "_target"] == "") continue
            n = $col["nearest_" m] == "" ? "none better than no model" : $col["nearest_" m] " (" pct($col["nearest_" m "_worst"]) ")"
            near = near (near == "" ? "" : ", ") m " " n
        }
        chosen = "none; nearest: " near
    }
    runner = $col["runner_up"] == "" ? "-" : $col["runner_up"] " (" margin($col["runner_up_binding_metric"], $col["runner_up_binding_margin"]) ", " us($col["runner_up_p999_s"]) ")"
    printf "| %s | %s | %s | %s | %s |\n", $col["scene"], $col["use"], chosen, margin($col["binding_metric"], $col["binding_margin"]), runner
}' "$dir/verdict.csv"
