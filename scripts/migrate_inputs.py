"""Upgrade result files of format version 1 to version 2, in place.

Version 1 render meshes, references and volume meshes record one SHA-256 of the whole scene
file (``scene.sha256``); version 2 records, per input the file depends on, the digest and value
of that section of the validated scene (``scene.inputs``, ``fem_reference/RESULTS.md``, "Inputs").

A file is upgraded only where its recorded ``scene.sha256`` is the SHA-256 of the scene file
now, so a stale file is never declared fresh; a reference also needs its recorded
``render_mesh.sha256`` to be that of the render mesh it sits beside (before that mesh's own
upgrade), and then records the upgraded mesh's SHA-256. Every other key and value is kept as it
was, in its order, and the file is written with the pipeline's JSON writer
(``fem_reference.atomic.atomic_write_json``), which writes every float by its round-tripping
repr, so the arrays are numerically identical. Files of other formats and of version 2 are left
alone. Prints one line per file migrated or refused, and a summary.

    python scripts/migrate_inputs.py [ROOT ...]   (default: the repository root)

Searches ``ROOT/meshes`` and ``ROOT/sweeps/*/meshes`` (scene files in ``meshes/scenes/``).
Exit status: 0 every version-1 file was migrated, 1 some were refused (stale or unreadable).
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "fem_reference"))

from fem_reference import inputs  # noqa: E402
from fem_reference.atomic import atomic_write_json  # noqa: E402
from fem_reference.scene import SceneError, load_scene  # noqa: E402

RENDER, REFERENCE, VOLUME = "skelbench-render-mesh", "skelbench-reference", "skelbench-volume-mesh"


def _with_inputs(stamp: dict, record: dict) -> dict:
    """``stamp`` (the file's ``scene`` object) with ``sha256`` replaced by ``inputs``, in place
    of it; every other key kept in its order."""
    return {("inputs" if k == "sha256" else k): (record if k == "sha256" else v) for k, v in stamp.items()}


def _upgrade(doc: dict, scene, names, load=None) -> dict:
    out = {}
    for k, v in doc.items():
        if k == "version":
            out[k] = 2
        elif k == "scene":
            out[k] = _with_inputs(v, inputs.record(scene, names, load))
        else:
            out[k] = v
    return out


def _read(path: Path):
    """``(doc, bytes)`` of a result file, or ``(None, reason)``."""
    try:
        raw = path.read_bytes()
        doc = json.loads(raw)
    except (OSError, ValueError) as e:
        return None, f"unreadable ({type(e).__name__}: {str(e)[:120]})"
    if not isinstance(doc, dict):
        return None, "not a JSON object"
    return doc, raw


class Migration:
    def __init__(self, root: Path):
        self.root = root
        self.migrated: list[str] = []
        self.refused: list[str] = []
        self.kept = 0

    def rel(self, p: Path) -> str:
        return os.path.relpath(p, self.root)

    def refuse(self, path: Path, why: str) -> None:
        self.refused.append(path)
        print(f"refused {self.rel(path)}: {why}")

    def done(self, path: Path) -> None:
        self.migrated.append(path)
        print(f"migrated {self.rel(path)}")

    def stamp_ok(self, path: Path, doc: dict, scene, sha: str) -> bool:
        stamp = doc.get("scene")
        if not isinstance(stamp, dict) or stamp.get("name") != scene.name or not isinstance(stamp.get("sha256"), str):
            self.refuse(path, "no scene.name and scene.sha256 of this scene")
            return False
        if stamp["sha256"] != sha:
            self.refuse(path, f"stale: made from a scene file with SHA-256 {stamp['sha256']}, but "
                              f"{self.rel(scene.path)} now has {sha}; regenerate it")
            return False
        return True

    def scene(self, scene_path: Path) -> None:
        try:
            scene = load_scene(scene_path)
        except SceneError as e:
            print(f"skipped {self.rel(scene_path)}: {e}")
            return
        sha = hashlib.sha256(scene_path.read_bytes()).hexdigest()
        base = scene_path.parent.parent / scene.name
        if not base.is_dir():
            return
        # the render mesh first: its SHA-256 before and after links the references to it
        render = base / "render_mesh.json"
        old_mesh_sha = new_mesh_sha = None
        if render.exists():
            doc, raw = _read(render)
            if doc is None:
                self.refuse(render, raw)
            elif doc.get("format") == RENDER and doc.get("version") == 1:
                if self.stamp_ok(render, doc, scene, sha):
                    old_mesh_sha = hashlib.sha256(raw).hexdigest()
                    atomic_write_json(render, _upgrade(doc, scene, inputs.RENDER_MESH_INPUTS))
                    new_mesh_sha = hashlib.sha256(render.read_bytes()).hexdigest()
                    self.done(render)
            else:
                self.kept += 1
        for ref in sorted((base / "reference").glob("*.json")):
            doc, raw = _read(ref)
            if doc is None:
                self.refuse(ref, raw)
                continue
            if doc.get("format") != REFERENCE or doc.get("version") != 1:
                self.kept += 1
                continue
            if not self.stamp_ok(ref, doc, scene, sha):
                continue
            rec_load = doc.get("load", {}).get("name") if isinstance(doc.get("load"), dict) else None
            load = next((l for l in scene.loads if l.name == rec_load), None)
            if load is None or ref.stem != load.name:
                self.refuse(ref, f"load.name {rec_load!r} is not the load case {ref.stem!r} of the scene")
                continue
            mesh = doc.get("render_mesh")
            if old_mesh_sha is None:
                self.refuse(ref, "its render mesh was not migrated in this run (missing, stale or "
                                 "already version 2), so the link to it cannot be checked")
                continue
            if not isinstance(mesh, dict) or mesh.get("sha256") != old_mesh_sha:
                self.refuse(ref, f"stale: render_mesh.sha256 is not that of {self.rel(render)}")
                continue
            new = _upgrade(doc, scene, inputs.REFERENCE_INPUTS, load)
            new["render_mesh"] = {k: (new_mesh_sha if k == "sha256" else v) for k, v in mesh.items()}
            atomic_write_json(ref, new)
            self.done(ref)
        for vol in sorted((base / "volume").glob("h*mm.json")):
            doc, raw = _read(vol)
            if doc is None:
                self.refuse(vol, raw)
                continue
            if doc.get("format") != VOLUME or doc.get("version") != 1:
                self.kept += 1
                continue
            if self.stamp_ok(vol, doc, scene, sha):
                atomic_write_json(vol, _upgrade(doc, scene, inputs.VOLUME_MESH_INPUTS))
                self.done(vol)


def main(argv=None) -> int:
    roots = [Path(a).resolve() for a in (argv if argv is not None else sys.argv[1:])] or [REPO]
    total_migrated = total_refused = 0
    for root in roots:
        m = Migration(root)
        folders = [root / "meshes"] + sorted((root / "sweeps").glob("*/meshes"))
        for folder in folders:
            for scene_path in sorted((folder / "scenes").glob("*.toml")):
                m.scene(scene_path)
        print(f"{root}: {len(m.migrated)} migrated, {len(m.refused)} refused, "
              f"{m.kept} already version 2 or of another format (left alone)")
        total_migrated += len(m.migrated)
        total_refused += len(m.refused)
    return 1 if total_refused else 0


if __name__ == "__main__":
    sys.exit(main())
