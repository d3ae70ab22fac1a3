#!/usr/bin/env bash
# Measures the timing noise band of `skelbench compare`: runs the default suite N times on this
# machine (default 6) with the nightly's flags (charts off: they are drawn after the timing), then writes the spread of the timing metrics'
# ratios between every pair of reruns into crates/regression/timing_band.json:
#   bash scripts/measure_timing_band.sh [N] [WORK_DIR]
# The runs go to WORK_DIR/noise1 ... (default: a fresh temporary folder).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-6}
work=${2:-$(mktemp -d)}
cargo build --release --locked -p skelbench
bin=${CARGO_TARGET_DIR:-target}/release/skelbench
dirs=()
for k in $(seq 1 "$n"); do
    "$bin" run --out "$work/noise$k" --quiet --no-vertices --no-charts > /dev/null
    dirs+=("$work/noise$k")
done
"$bin" compare --measure-band "${dirs[@]}" --out crates/regression/timing_band.json
