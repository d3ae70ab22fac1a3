#!/usr/bin/env bash
# Measures the timing noise band of `skelbench compare`: runs the default suite N times on this
# machine (default 6) on its default trajectory (the timed updates in rounds, as every report
# now times them) with the nightly's flags (charts off: they are drawn after the timing), then
# writes the spread of the timing metrics' ratios (median, p99, p99.9 update, precompute)
# between every pair of reruns, per method family (every family present in the runs), into
# crates/regression/timing_band.json:
#   bash scripts/measure_timing_band.sh [N] [WORK_DIR]
# The runs go to WORK_DIR/noise1 ... (default: a fresh temporary folder). Run it on a quiet
# machine: `compare --measure-band` refuses a run that recorded a busy machine (other processes
# above 10 % of the CPU time while it timed), naming it.
# Environment: RUN_ARGS, extra arguments of every `skelbench run` (e.g. "--scene box" for a
# quick check of the script; default none, the default suite); BAND_OUT, the band file written
# (default crates/regression/timing_band.json).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-6}
work=${2:-$(mktemp -d)}
out=${BAND_OUT:-crates/regression/timing_band.json}
read -r -a extra <<< "${RUN_ARGS:-}"
cargo build --release --locked -p skelbench
bin=${CARGO_TARGET_DIR:-target}/release/skelbench
dirs=()
for k in $(seq 1 "$n"); do
    echo "== run $k of $n: $work/noise$k" >&2
    "$bin" run --out "$work/noise$k" --quiet --no-vertices --no-charts "${extra[@]}" > /dev/null
    dirs+=("$work/noise$k")
done
"$bin" compare --measure-band "${dirs[@]}" --out "$out"
