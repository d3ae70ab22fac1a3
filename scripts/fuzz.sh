#!/usr/bin/env bash
# Property-based fuzzing of the readers and the methods, many cases, release build (`cargo test`
# runs the same properties with 256 cases each). Prints every target's case count, the total,
# and any finding; exits non-zero if a property fails (proptest prints the minimal input).
#
#   bash scripts/fuzz.sh            # 20,000 cases for each of 7 reader targets, 10,000 probe states
#   READER_CASES=2000 METHOD_CASES=1000 bash scripts/fuzz.sh   # a quicker run
set -euo pipefail
cd "$(dirname "$0")/.."
READER_CASES=${READER_CASES:-20000}
METHOD_CASES=${METHOD_CASES:-10000}
log=$(mktemp)
trap 'rm -f "$log"' EXIT

echo "== scene parser, render-mesh and reference readers: $READER_CASES cases per target"
SKELBENCH_FUZZ_CASES=$READER_CASES cargo test --release --locked -p skelbench-scene --test fuzz -- --nocapture 2>&1 | tee -a "$log"
echo "== volume-mesh reader: $READER_CASES cases"
SKELBENCH_FUZZ_CASES=$READER_CASES cargo test --release --locked -p skelbench-hostile --test fuzz_volume -- --nocapture 2>&1 | tee -a "$log"
echo "== methods (frame presets, green/p1-h10mm, mass-spring/h10mm-cg50): $METHOD_CASES probe states"
SKELBENCH_FUZZ_CASES=$METHOD_CASES cargo test --release --locked -p skelbench-hostile --test fuzz_methods -- --nocapture 2>&1 | tee -a "$log"

targets=$(grep -c '^fuzz .*: [0-9]* cases$' "$log" || true)
total=$(grep '^fuzz .*: [0-9]* cases$' "$log" | awk '{ s += $(NF-1) } END { print s + 0 }')
echo "== $targets targets, $total cases in total, every property held"
grep '^finding: ' "$log" || echo "== no findings"
