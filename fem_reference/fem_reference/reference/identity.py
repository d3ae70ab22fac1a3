"""Identity checks of result files: a file is used only for the case it was written for.

Every result file records what it belongs to (``fem_reference/RESULTS.md``): a reference
``meshes/NAME/reference/LOAD.json`` its ``scene`` (name, file, the digests of its inputs), its ``render_mesh``
(file, SHA-256, vertex count) and its ``load`` (name, kind, point, force or depths); a render mesh
and a volume mesh ``meshes/NAME/volume/hXmm.json`` their scene (name, input digests), the volume mesh
also its element size; a cached level of the pipeline (``.cache/reference/*.npz``) its scene,
load case and refinement level. A file copied over another one (``force_center.json`` over
``force_edge.json``) is well-formed and, by the scene hash alone, fresh: only comparing what it
records with the case it is read for catches it.

Two outcomes are told apart:

- **stale** (the reader returns a reason; exit 1 where reported): the file was made for this case
  before an input it depends on changed (a digest of ``scene.inputs``, see :mod:`inputs`, or the
  reference's ``render_mesh.sha256`` differs); the reason names the input and field
  (``material changed (young: 3000000.0 -> 4000000.0) since it was computed``); regenerating it
  fixes it;
- **another case** (:class:`IdentityError`; exit 2): the file names another scene, scene file,
  load case, level or element size, or, with the same hashes, another load point, force, depths
  or vertex count. Nothing regenerates into that by itself, so no reader computes anything from
  it; the message is one line naming the file, the field, what was expected and what was found.

A name that differs is always another case; fields that the scene file defines (the load's
kind, point, force and depths) are compared only when the inputs' digests match, since a scene
edited since the file was written is reported stale, not mismatched. A file of format version 1
(one whole-file scene hash) is refused with :class:`inputs.OldFormat`, naming the migration.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

from .. import inputs
from ..inputs import OldFormat, old_format_message
from ..scene import format_float, format_str

#: Version of the result files this module reads (render mesh, reference, volume mesh).
VERSION = 2


class IdentityError(Exception):
    """A result file recorded for another case than the one it is read for; ``str(e)`` is one
    line: ``FILE: FIELD: expected X, found Y (...)``."""

    def __init__(self, path, field: str, expected, found, why: str = ""):
        self.path, self.field = Path(path), field
        self.expected, self.found = expected, found
        rel = os.path.relpath(path) if os.path.isabs(path) else str(path)
        tail = f" ({why})" if why else ""
        super().__init__(f"{rel}: {field}: expected {show(expected)}, found {show(found)}{tail}; "
                         f"this file belongs to another case")


def show(v) -> str:
    """A recorded or expected value as the messages write it: strings quoted with visible
    escapes (``"force_center "``), floats by their shortest repr, lists in brackets."""
    if isinstance(v, str):
        return format_str(v)
    if isinstance(v, bool) or v is None:
        return json.dumps(v)
    if isinstance(v, float):
        return format_float(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(show(x) for x in v) + "]"
    if isinstance(v, int):
        return str(v)
    return format_str(json.dumps(v, sort_keys=True))[:200]


def _get(doc, path: str, key: str, where):
    """``doc[key]`` of a recorded object, or a ``ValueError`` naming the field ``path`` (an
    unreadable file; the caller names the file ``where``)."""
    if not isinstance(doc, dict) or key not in doc:
        raise ValueError(f"no {path}")
    return doc[key]


def _same_floats(recorded, expected) -> bool:
    """Whether a recorded list of numbers equals the expected one exactly (the files are written
    from the same doubles with a round-tripping repr, so no tolerance is needed)."""
    if not isinstance(recorded, list) or len(recorded) != len(expected):
        return False
    for r, e in zip(recorded, expected):
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not math.isfinite(r) or float(r) != e:
            return False
    return True


def load_stamp(load) -> dict:
    """The ``load`` object a reference records for the scene's load case ``load``."""
    doc = {"name": load.name, "kind": load.kind, "point": [float(v) for v in load.point]}
    if load.kind == "force":
        doc["force"] = [float(v) for v in load.force]
    else:
        doc["depths"] = [float(v) for v in load.depths]
    return doc


def scene_file_of(scene, root: Path) -> str:
    """The ``scene.file`` a reference of ``scene`` records: the scene file relative to ``root``."""
    return os.path.relpath(scene.path, root).replace(os.sep, "/")


def _in_layout(scene, root: Path) -> bool:
    """Whether the scene file sits at ``root/meshes/scenes/`` (then its recorded path is fixed)."""
    try:
        return Path(scene.path).resolve().parent == (Path(root).resolve() / "meshes" / "scenes")
    except OSError:
        return False


def check_load(recorded, path, load) -> None:
    """Refuse a recorded ``load`` object that is not ``load``'s (kind, point, force or depths)."""
    want = load_stamp(load)
    kind = _get(recorded, "load.kind", "kind", path)
    if kind != want["kind"]:
        raise IdentityError(path, "load.kind", want["kind"], kind, f"load case {load.name}")
    point = _get(recorded, "load.point", "point", path)
    if not _same_floats(point, want["point"]):
        raise IdentityError(path, "load.point", want["point"], point, f"load case {load.name}")
    key = "force" if load.kind == "force" else "depths"
    got = _get(recorded, f"load.{key}", key, path)
    if not _same_floats(got, want[key]):
        raise IdentityError(path, f"load.{key}", want[key], got, f"load case {load.name}")


def check_reference(doc, path, scene, load, root: Path, render: dict | None) -> str | None:
    """Check the reference ``doc`` read from ``path`` for load case ``load`` of ``scene`` (whose
    files live under ``root``) against the render mesh now on disk (``render``: its
    ``_sha256`` and ``vertices``, as :func:`pipeline.read_render_mesh` gives them; ``None`` if
    there is none). Return ``None`` if it is fresh, or why it is stale; raise
    :class:`IdentityError` if it belongs to another case, ``ValueError`` if a field is missing."""
    if not isinstance(doc, dict):
        raise ValueError("not a JSON object")
    if doc.get("format") != "skelbench-reference":
        raise ValueError(f"format = {show(doc.get('format'))}: unknown; expected \"skelbench-reference\"")
    if doc.get("version") == 1:
        raise OldFormat(old_format_message(path, "reference", 1))
    if doc.get("version") != VERSION:
        raise ValueError(f"version = {show(doc.get('version'))}: unknown; this reader knows version {VERSION}")
    rec_scene = _get(doc, "scene", "scene", path)
    rec_load = _get(doc, "load", "load", path)
    name = _get(rec_scene, "scene.name", "name", path)
    if name != scene.name:
        raise IdentityError(path, "scene.name", scene.name, name)
    got = _get(rec_load, "load.name", "name", path)
    if got != load.name:
        raise IdentityError(path, "load.name", load.name, got,
                            f"read as the reference of load case {load.name} of scene {scene.name}")
    file = _get(rec_scene, "scene.file", "file", path)
    want_file = scene_file_of(scene, root)
    if _in_layout(scene, root) and file != want_file:
        raise IdentityError(path, "scene.file", want_file, file)
    if not _in_layout(scene, root) and (not isinstance(file, str) or Path(file).name != Path(scene.path).name):
        raise IdentityError(path, "scene.file", f".../{Path(scene.path).name}", file)
    rec_render = _get(doc, "render_mesh", "render_mesh", path)
    rfile = _get(rec_render, "render_mesh.file", "file", path)
    if rfile != "render_mesh.json":
        raise IdentityError(path, "render_mesh.file", "render_mesh.json", rfile)
    rec_inputs = _get(rec_scene, "scene.inputs", "inputs", path)
    stale = inputs.changed(rec_inputs, inputs.record(scene, inputs.REFERENCE_INPUTS, load),
                           inputs.REFERENCE_INPUTS)
    if stale:
        return stale
    check_load(rec_load, path, load)
    if render is None:
        return "there is no render mesh to check it against"
    rsha = _get(rec_render, "render_mesh.sha256", "sha256", path)
    if rsha != render["_sha256"]:
        shown = rsha if isinstance(rsha, str) else show(rsha)
        return f"render mesh changed (sha256 {shown} -> {render['_sha256']}) since it was computed"
    nv = _get(rec_render, "render_mesh.vertices", "vertices", path)
    if nv != len(render["vertices"]):
        raise IdentityError(path, "render_mesh.vertices", len(render["vertices"]), nv,
                            "the render mesh with the recorded SHA-256 has that many")
    return None


def check_render_mesh(doc, path, scene) -> str | None:
    """Check a render mesh (``pipeline.read_render_mesh``'s dict) for ``scene``: ``None`` if it
    is fresh, why it is stale, or :class:`IdentityError` if it records another scene."""
    rec = _get(doc, "scene", "scene", path)
    name = _get(rec, "scene.name", "name", path)
    if name != scene.name:
        raise IdentityError(path, "scene.name", scene.name, name)
    rec_inputs = _get(rec, "scene.inputs", "inputs", path)
    return inputs.changed(rec_inputs, inputs.record(scene, inputs.RENDER_MESH_INPUTS),
                          inputs.RENDER_MESH_INPUTS)


def volume_size_of(path: Path) -> float | None:
    """The element size (m) a volume mesh's file name ``hXmm.json`` declares (``None`` if the
    name does not follow that pattern)."""
    stem = Path(path).name
    if not (stem.startswith("h") and stem.endswith("mm.json")):
        return None
    try:
        return float(stem[1:-len("mm.json")]) * 1e-3
    except ValueError:
        return None


def check_volume_mesh(doc, path, scene) -> str | None:
    """Check a volume mesh ``meshes/NAME/volume/hXmm.json`` for ``scene``: format, scene name
    and the element size its file name declares (another case: :class:`IdentityError`), then the
    scene hash (stale: the reason)."""
    from .volume_export import FORMAT, VERSION

    if not isinstance(doc, dict):
        raise ValueError("not a JSON object")
    if doc.get("format") == FORMAT and doc.get("version") == 1:
        raise OldFormat(old_format_message(path, "volume mesh", 1))
    if doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise ValueError(f"not a version-{VERSION} {FORMAT} file")
    rec = _get(doc, "scene", "scene", path)
    name = _get(rec, "scene.name", "name", path)
    if name != scene.name:
        raise IdentityError(path, "scene.name", scene.name, name)
    size = _get(doc, "size", "size", path)
    want = volume_size_of(path)
    if want is not None and (isinstance(size, bool) or not isinstance(size, (int, float))
                             or f"h{size * 1e3:g}mm.json" != Path(path).name):
        raise IdentityError(path, "size", want, size, f"the file name {Path(path).name} declares it")
    rec_inputs = _get(rec, "scene.inputs", "inputs", path)
    return inputs.changed(rec_inputs, inputs.record(scene, inputs.VOLUME_MESH_INPUTS),
                          inputs.VOLUME_MESH_INPUTS)


def level_stamp(scene, load, h_scale: float) -> dict:
    """What a cached level records about its case (``meta["identity"]`` of the ``.npz``)."""
    return {"scene": {"name": scene.name, "inputs": inputs.key(scene, inputs.REFERENCE_INPUTS, load)},
            "load": load_stamp(load), "h_scale": float(h_scale)}


def check_level(meta: dict, path, scene, load, h_scale: float) -> bool:
    """Check the cached level ``path`` (its ``meta``) for ``load`` of ``scene`` at ``h_scale``.
    Return ``False`` if it records no identity (written before identities were recorded: not
    used, recomputed); raise :class:`IdentityError` if it records another case."""
    rec = meta.get("identity") if isinstance(meta, dict) else None
    if not isinstance(rec, dict):
        return False
    want = level_stamp(scene, load, h_scale)
    rs = rec.get("scene") if isinstance(rec.get("scene"), dict) else {}
    # the names first: a level of another load case says so rather than that its inputs differ
    if rs.get("name") != want["scene"]["name"]:
        raise IdentityError(path, "identity.scene.name", want["scene"]["name"], rs.get("name"))
    rl = rec.get("load") if isinstance(rec.get("load"), dict) else {}
    if rl.get("name") != load.name:
        raise IdentityError(path, "identity.load.name", load.name, rl.get("name"))
    if rs.get("inputs") != want["scene"]["inputs"]:
        raise IdentityError(path, "identity.scene.inputs", want["scene"]["inputs"], rs.get("inputs"))
    try:
        check_load(rl, path, load)
    except IdentityError as e:
        raise IdentityError(path, "identity." + e.field, e.expected, e.found) from None
    except ValueError:
        raise IdentityError(path, "identity.load", want["load"], rl) from None
    if rec.get("h_scale") != want["h_scale"]:
        raise IdentityError(path, "identity.h_scale", want["h_scale"], rec.get("h_scale"))
    return True
