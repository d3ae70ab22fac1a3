"""The Python scene reader on the hostile-input corpus (``tests/fixtures/hostile/``): every
``[[scene]]`` case of its ``MANIFEST.toml`` run through ``python -m fem_reference check`` gives
the manifest's exit status and, when refused, exactly one line on stderr holding the expected
fragments, no traceback, nothing on stdout; the reader's ``SceneError`` names the manifest's
field. The Rust side runs the same cases (``crates/cli/tests/hostile.rs``).

Run from ``fem_reference/``: ``python -m pytest tests/test_hostile.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from fem_reference.scene import SceneError, load_scene, shorten

REPO = Path(__file__).resolve().parents[2]
CORPUS = REPO / "tests" / "fixtures" / "hostile"
MANIFEST = tomllib.loads((CORPUS / "MANIFEST.toml").read_text(encoding="utf-8"))
CASES = MANIFEST["scene"]
PACKAGE = REPO / "fem_reference"
TIMEOUT = 60  # s, per case; a generous bound, the largest case has 100,000 holes


def case_id(case: dict) -> str:
    return case.get("file", case.get("generate", "?")).removesuffix(".toml")


@pytest.fixture(scope="module")
def generated(tmp_path_factory) -> dict[str, Path]:
    """The cases too large to commit: the base scene with a million hole tables (70 MB), and a
    file that never ends."""
    d = tmp_path_factory.mktemp("hostile")
    base = (CORPUS / "meshes" / "base" / "cube.toml").read_text()
    head, tail = base.split("[material]", 1)
    hole = '[[solid.holes]]\nshape = "round"\ncenter = [0.05, 0.025]\nradius = 0.01\n'
    path = d / "million_holes.toml"
    path.write_text(head + hole * 1_000_000 + "[material]" + tail)
    return {"million_holes": path, "endless": Path("/dev/zero")}


def path_of(case: dict, generated: dict[str, Path]) -> Path:
    if "file" in case:
        return CORPUS / "scenes" / case["file"]
    path = generated[case["generate"]]
    if not path.exists():
        pytest.skip(f"{path} does not exist on this system")
    return path


def check(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "fem_reference", "check", str(path)],
        cwd=PACKAGE, capture_output=True, text=True, errors="replace", timeout=TIMEOUT,
        env={**os.environ, "PYTHONPATH": str(PACKAGE)},
    )


def test_the_corpus_is_large_and_every_file_is_listed():
    files = sorted(p.name for p in (CORPUS / "scenes").glob("*.toml"))
    assert len(files) >= 100
    assert files == sorted(c["file"] for c in CASES if "file" in c)


@pytest.fixture(scope="module")
def runs(generated) -> dict[str, tuple[Path, subprocess.CompletedProcess]]:
    """Every case's CLI run, four at a time (each is a fresh interpreter)."""
    paths = {case_id(c): (CORPUS / "scenes" / c["file"]) if "file" in c else generated[c["generate"]]
             for c in CASES}
    paths = {k: p for k, p in paths.items() if p.exists()}
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = dict(zip(paths, pool.map(check, paths.values())))
    return {k: (paths[k], results[k]) for k in paths}


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_cli_exit_status_and_one_line(case, runs):
    if case_id(case) not in runs:
        pytest.skip("not available on this system")
    path, run = runs[case_id(case)]
    assert "Traceback" not in run.stderr, run.stderr
    assert run.returncode == case["status"], run.stdout + run.stderr
    if case["status"] == 0:
        assert run.stderr == ""
        for fragment in case["expect"]:
            assert fragment in run.stdout
        return
    assert run.stdout == "", "a refused file must write nothing to stdout"
    lines = run.stderr.splitlines()
    assert len(lines) == 1, run.stderr
    assert lines[0].startswith(f"error: {path}: "), lines[0]
    for fragment in case["expect"]:
        assert fragment in lines[0], f"{fragment!r} not in {lines[0]!r}"


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_reader_names_the_field(case, generated):
    path = path_of(case, generated)
    field = case.get("field")
    if field is None:
        load_scene(path)
        return
    with pytest.raises(SceneError) as info:
        load_scene(path)
    e = info.value
    if field.endswith("..."):
        assert e.field.startswith(field[:-3]), shorten(e.field, 80)
    else:
        assert e.field == field, str(e)
    assert "\n" not in str(e)
    if field != "file":
        assert shorten(field.removesuffix("..."), 240) in str(e)


#: The [[reference]] cases that ``python -m fem_reference status`` must give the manifest's exit
#: status: unreadable, of an unknown format or version, of another case (its load name or kind,
#: its render mesh's vertex count) or stale. The others are wrong inside (steps, displacements,
#: estimates), which only the Rust reader validates.
STATUS_CASES = {"empty.json", "truncated.json", "format_render_mesh.json", "version_99.json",
                "render_mesh_vertices_wrong.json", "load_name_unknown.json", "load_kind_wrong.json",
                "provenance_deeply_nested.json", "stale_scene_sha256.json",
                "stale_render_mesh_sha256.json"}


def test_status_on_hostile_references_gives_no_traceback(tmp_path):
    """The Python side of the [[reference]] cases: ``status`` checks each reference's format,
    version and identity (scene, load case, render mesh) and staleness, not its contents; it
    gives the manifest's status for :data:`STATUS_CASES`, and never crashes. Stops at the first
    case that fails."""
    base = CORPUS / "meshes" / "base"
    for case in MANIFEST["reference"]:
        root = tmp_path / case["file"].removesuffix(".json")
        (root / "meshes" / "scenes").mkdir(parents=True)
        (root / "meshes" / "cube" / "reference").mkdir(parents=True)
        (root / "meshes" / "scenes" / "cube.toml").write_bytes((base / "cube.toml").read_bytes())
        (root / "meshes" / "cube" / "render_mesh.json").write_bytes((base / "render_mesh.json").read_bytes())
        for load in ("push", "poke"):
            src = CORPUS / "meshes" / "reference" / case["file"] if load == case["load"] else base / f"{load}.json"
            (root / "meshes" / "cube" / "reference" / f"{load}.json").write_bytes(src.read_bytes())
        run = subprocess.run(
            [sys.executable, "-m", "fem_reference", "status", "meshes/scenes/cube.toml", "--root", "."],
            cwd=root, capture_output=True, text=True, errors="replace", timeout=TIMEOUT,
            env={**os.environ, "PYTHONPATH": str(PACKAGE)},
        )
        assert "Traceback" not in run.stderr, f"{case['file']}: {run.stderr[-300:]}"
        if case["file"] in STATUS_CASES:
            assert run.returncode == case["status"], f"{case['file']}: {run.stdout}{run.stderr}"
        if run.returncode == 2:
            lines = run.stderr.splitlines()
            assert len(lines) == 1 and f"reference/{case['load']}.json" in lines[0], run.stderr
