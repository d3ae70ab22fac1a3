#!/usr/bin/env bash
# The nightly job: refresh stale references, run the default suite into reports/nightly/DATE,
# compare it with the newest earlier report there, write the trend page.
#   bash scripts/nightly.sh [NIGHTLY_DIR]        (default: reports/nightly)
# Standard output: the run's headline, the comparison (regressions, improvements, unchanged
# count) and the trend page's path; the build and the reference pipeline log to standard error.
# Exit status: 0 no regression (or no earlier report to compare with), 1 a reference is
# missing or stale after the refresh, 2 bad input, 3 a regression (skelbench's exit codes).
set -uo pipefail
cd "$(dirname "$0")/.."
nightly=${1:-reports/nightly}

cargo build --release --locked -p skelbench >&2 || exit 2
bin=${CARGO_TARGET_DIR:-target}/release/skelbench

# 1. References: `skelbench check` exits 1 for a missing or stale one (reference, render mesh or
#    volume mesh); regenerate those.
for scene in meshes/scenes/*.toml; do
    "$bin" check "$scene" > /dev/null 2>&1
    rc=$?
    if [ "$rc" -eq 1 ]; then
        echo "== stale or missing reference: $scene; regenerating" >&2
        if [ -x .venv/bin/python ]; then
            .venv/bin/python -m fem_reference run "$scene" >&2 || exit 1
            .venv/bin/python -m fem_reference volume "$scene" >&2 || exit 1
        else
            "$bin" reference "$scene" >&2 || exit 1
        fi
    elif [ "$rc" -ne 0 ]; then
        "$bin" check "$scene" >&2
        exit "$rc"
    fi
done

# 2. The newest earlier report (by the start time in its run.json) of the report format that
#    `skelbench compare` reads (results.json "version": 2); a report of an earlier format is
#    passed over (the trend page lists it as skipped, with its version).
mkdir -p "$nightly"
previous=""
newest=""
for d in "$nightly"/*/; do
    [ -f "$d/run.json" ] && [ -f "$d/metrics.csv" ] && [ -f "$d/results.json" ] || continue
    if ! [ -f "$d/COMPLETE" ]; then
        echo "== not compared with ${d%/}: not a complete report (no COMPLETE marker)" >&2
        continue
    fi
    top=$(head -c 512 "$d/results.json")
    if ! [[ $top =~ \"version\":[[:space:]]*2[[:space:]]*[,}] ]]; then
        echo "== not compared with ${d%/}: not a report of format version 2" >&2
        continue
    fi
    started=$(sed -n 's/^ *"started": "\(.*\)",*$/\1/p' "$d/run.json")
    if [ -z "$newest" ] || [[ "$started" > "$newest" ]]; then
        newest=$started
        previous=${d%/}
    fi
done

# 3. The run (with the comparison when there is an earlier report).
out="$nightly/$(date -u +%Y-%m-%d)"
[ -e "$out" ] && out="$nightly/$(date -u +%Y-%m-%dT%H%M%SZ)"
echo "== skelbench nightly: $out"
if [ -n "$previous" ]; then
    echo "== compared with: $previous"
    "$bin" run --out "$out" --quiet --no-vertices --baseline "$previous"
    status=$?
else
    "$bin" run --out "$out" --quiet --no-vertices
    status=$?
    [ "$status" -eq 0 ] && echo "== no earlier report (of format version 2) in $nightly: nothing to compare with"
fi

# 4. The trend page (also after a regression: it shows where).
"$bin" trend "$nightly" --out "$nightly/trend" || [ "$status" -ne 0 ] || status=2
case $status in
    0) echo "== nightly: no regression" ;;
    3) echo "== nightly: REGRESSION (see $out/compare.md)" ;;
    *) echo "== nightly: failed with exit status $status" ;;
esac
exit "$status"
