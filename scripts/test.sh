#!/usr/bin/env bash
# Every test of skelbench, with all set-up on a fresh machine:
#   1. as root on a Debian-like system, the system packages of the optional tests where missing:
#      chromium (tests/test_browser.py) and texlive-latex-recommended (the LaTeX tables); if the
#      install fails, those tests skip and say what to install;
#   2. a Python virtual environment in .venv with the pinned requirements, fem_reference and the
#      report reader python/skelbench_report;
#   3. the Rust workspace's tests (cargo test), which also builds the skelbench binary;
#   4. the Python tests (fem_reference/tests) and the cross-language, browser, report-reader and
#      licence tests (tests/).
set -euo pipefail
cd "$(dirname "$0")/.."

apt_missing=()
command -v chromium >/dev/null 2>&1 || apt_missing+=(chromium)
dpkg -s texlive-latex-recommended >/dev/null 2>&1 || apt_missing+=(texlive-latex-recommended)
if [ "${#apt_missing[@]}" -gt 0 ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "== apt-get install ${apt_missing[*]} (for the browser and LaTeX tests; 1-2 minutes)"
        if ! (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${apt_missing[@]}" >/dev/null); then
            echo "== apt-get install ${apt_missing[*]} failed: the tests that need it skip"
        fi
    else
        echo "== not installing ${apt_missing[*]} (needs root and apt-get): the tests that need it skip"
    fi
fi

PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
    echo "== creating .venv"
    "$PYTHON" -m venv .venv
fi
echo "== installing pinned Python requirements"
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r fem_reference/requirements.txt -r tests/requirements.txt
.venv/bin/python -m pip install --quiet --disable-pip-version-check --no-deps -e fem_reference
.venv/bin/python -m pip install --quiet --disable-pip-version-check --no-deps -e python/skelbench_report

echo "== Rust tests"
cargo test --workspace --locked

echo "== Python tests"
# pytest exits 5 when it collects nothing: that is a failure here, as every other non-zero status.
.venv/bin/python -m pytest fem_reference/tests tests -ra -s -p no:cacheprovider
