"""Fixtures shared by the fem_reference tests."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def tiny_scene_path(tmp_path_factory) -> Path:
    """``ROOT/meshes/scenes/tiny.toml`` in a fresh repository root ``ROOT`` (one per test module):
    the small coarse block with one round hole of ``tests/fixtures/good_scenes/tiny.toml``."""
    root = tmp_path_factory.mktemp("root")
    scene_path = root / "meshes" / "scenes" / "tiny.toml"
    scene_path.parent.mkdir(parents=True)
    scene_path.write_text((REPO / "tests" / "fixtures" / "good_scenes" / "tiny.toml").read_text())
    return scene_path
