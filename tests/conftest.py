"""Shared fixtures of the cross-language tests: the debug skelbench binary (built if missing), and
a short run of the suite into a temporary report folder."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def skelbench() -> Path:
    """The debug `skelbench` binary of the workspace (`cargo build -p skelbench` if absent)."""
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    exe = target / "debug" / "skelbench"
    if not exe.exists():
        subprocess.run(["cargo", "build", "-p", "skelbench"], cwd=REPO, check=True)
    return exe


@pytest.fixture(scope="session")
def run_report(skelbench):
    """`run_report(out, scene, methods)`: `skelbench run` of `methods` on `scene` into `out`
    (1,000 timed updates, no warm-up, no charts: the accuracy figures depend on neither);
    fails the test with the command's output if it does not exit 0 or writes no metrics.csv."""
    return lambda out, scene, methods: _run_report(skelbench, out, scene, methods)


def _run_report(skelbench: Path, out: Path, scene: str, methods: list[str]) -> Path:
    cmd = [str(skelbench), "run", "--scene", scene]
    for m in methods:
        cmd += ["--method", m]
    cmd += ["--updates", "1000", "--warmup", "0", "--no-charts", "--vertices", "--quiet", "--out", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=3600)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    assert (out / "metrics.csv").exists(), f"no metrics.csv in {out}:\n{done.stdout}\n{done.stderr}"
    return out
