#!/usr/bin/env bash
# Every test of skelbench, with all set-up on a fresh machine:
#   1. a Python virtual environment in .venv with the pinned requirements and fem_reference;
#   2. the Rust workspace's tests (cargo test), which also builds the skelbench binary;
#   3. the Python tests (fem_reference/tests) and the cross-language tests (tests/).
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
    echo "== creating .venv"
    "$PYTHON" -m venv .venv
fi
echo "== installing pinned Python requirements"
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r fem_reference/requirements.txt
.venv/bin/python -m pip install --quiet --disable-pip-version-check --no-deps -e fem_reference

echo "== Rust tests"
cargo test --workspace --locked

echo "== Python tests"
# pytest exits 5 when it collects nothing: that is a failure here, as every other non-zero status.
.venv/bin/python -m pytest fem_reference/tests tests -ra -s -p no:cacheprovider
