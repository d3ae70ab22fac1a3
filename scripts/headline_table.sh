#!/usr/bin/env bash
# The headline table of docs/findings.md, from a report's summary.csv (report format version 2;
# default: reports/default-suite):
#   bash scripts/headline_table.sh [REPORT_DIR [METHOD_REGEX]]
# (METHOD_REGEX, an awk extended regular expression, keeps the matching methods only).
# Per scene and method: relative L2 field error and its dent part (means over the scene's load
# steps, %), force error and stiffness error (means over the indentation depths, %), p99.9
# update time. Columns are found by name in the header; an empty cell is shown as -.
set -euo pipefail
dir=${1:-reports/default-suite}
only=${2:-.}
echo "| scene | method | rel L2 (mean) | dent rel L2 (mean) | force error (mean) | stiffness error (mean) | p99.9 update |"
echo "|---|---|---|---|---|---|---|"
awk -v only="$only" '
# Splits one CSV line into f[1..n] (quoted cells may hold commas and "" quotes); returns n.
function split_csv(line, f,    n, i, c, cell, q) {
    n = 0; cell = ""; q = 0
    for (i = 1; i <= length(line); i++) {
        c = substr(line, i, 1)
        if (q) {
            if (c == "\"" && substr(line, i + 1, 1) == "\"") { cell = cell c; i++ }
            else if (c == "\"") q = 0
            else cell = cell c
        } else if (c == "\"") q = 1
        else if (c == ",") { f[++n] = cell; cell = "" }
        else cell = cell c
    }
    f[++n] = cell
    return n
}
function pct(x) { return x == "" ? "-" : sprintf("%.3g%%", 100 * x) }
function t(x) {
    if (x == "") return "-"
    x += 0
    return (x < 1e-6) ? sprintf("%.0f ns", x * 1e9) : (x < 1e-3) ? sprintf("%.1f µs", x * 1e6) : sprintf("%.1f ms", x * 1e3)
}
NR == 1 {
    n = split_csv($0, h)
    for (i = 1; i <= n; i++) col[h[i]] = i
    split("scene method built rel_l2_mean dent_rel_l2_mean force_error_mean stiffness_error_mean p999_update_s first_failure", need, " ")
    for (k in need) if (!(need[k] in col)) { print "headline_table.sh: summary.csv has no column " need[k] " (this script reads report format version 2)" > "/dev/stderr"; exit 2 }
    next
}
{
    split_csv($0, f)
    if (f[col["method"]] !~ only) next
    if (f[col["built"]] != "true") { printf "| %s | %s | not built: %s | | | | |\n", f[col["scene"]], f[col["method"]], f[col["first_failure"]]; next }
    printf "| %s | %s | %s | %s | %s | %s | %s |\n", f[col["scene"]], f[col["method"]], pct(f[col["rel_l2_mean"]]), pct(f[col["dent_rel_l2_mean"]]),
        pct(f[col["force_error_mean"]]), pct(f[col["stiffness_error_mean"]]), t(f[col["p999_update_s"]])
}' "$dir/summary.csv"
