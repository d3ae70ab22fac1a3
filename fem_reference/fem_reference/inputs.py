"""The inputs of each result file, hashed one by one: what makes a result stale.

A result depends on some sections of its scene only (``fem_reference/RESULTS.md``, "Inputs"):

- the render mesh on ``geometry`` (``[solid]``: size, min_wall, holes), ``render`` (the vertex
  target) and ``load_points`` (each load's name and point, in file order: they are embedded as
  vertices);
- a volume mesh on ``geometry`` (and its own element size, which its file name declares);
- a reference on ``geometry``, ``material`` (Young's modulus and Poisson's ratio; the density
  enters no static result), ``support`` (the clamped faces), ``probe`` (its radius),
  ``meshing`` (the ``[reference]`` element sizes, defaults resolved), its own ``load`` (name,
  kind, point, force or depths) and the SHA-256 of the render mesh it was probed on.

Each input is recorded as ``{"sha256": DIGEST, "value": VALUE}``: ``VALUE`` is the validated,
defaulted section as JSON (for messages), ``DIGEST`` the SHA-256 of its canonical text
(:func:`canonical`), which the Rust reader (``crates/scene/src/inputs.rs``) produces byte for
byte: keys sorted, no spaces, every float as the 16 lowercase hex digits of its IEEE-754 bits
(``struct.pack('>d', x).hex()``, Rust's ``f64::to_bits``) in quotes, integers in decimal, strings
as JSON strings. Reformatting the scene file (comments, key order, ``3e6`` or ``3000000.0``)
therefore changes no digest; changing a value changes exactly the inputs that hold it.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import struct

from .scene import format_float, format_str

#: The inputs of each kind of result file, in the order messages name them.
RENDER_MESH_INPUTS = ("geometry", "render", "load_points")
VOLUME_MESH_INPUTS = ("geometry",)
REFERENCE_INPUTS = ("geometry", "material", "support", "probe", "meshing", "load")
#: The migration command that upgrades version-1 result files (their whole-file scene hash).
MIGRATE_COMMAND = "python scripts/migrate_inputs.py"


class OldFormat(ValueError):
    """A result file of version 1 (one whole-file scene hash): upgraded by the migration."""


def old_format_message(path, kind: str, version) -> str:
    """``FILE: version = 1: a KIND of format version 1 (...); upgrade it with `COMMAND```."""
    path = os.path.relpath(path) if os.path.isabs(path) else str(path)
    return (f"{path}: version = {version}: a {kind} of format version 1 (one hash of the whole "
            f"scene file); upgrade it with `{MIGRATE_COMMAND}`")


def canonical(value) -> str:
    """The canonical text of a JSON-like value (dict, list, str, int, float)."""
    if isinstance(value, bool) or value is None:
        raise TypeError(f"no canonical form for {value!r}")
    if isinstance(value, float):
        return '"' + struct.pack(">d", value).hex() + '"'
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(canonical(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ",".join(json.dumps(k, ensure_ascii=False) + ":" + canonical(value[k])
                              for k in sorted(value)) + "}"
    raise TypeError(f"no canonical form for {type(value).__name__}")


def digest(value) -> str:
    """SHA-256 (hex) of :func:`canonical`."""
    return hashlib.sha256(canonical(value).encode("utf-8")).hexdigest()


def _floats(xs) -> list:
    return [float(x) for x in xs]


def load_value(load) -> dict:
    """The ``load`` input of a reference: the load case as validated."""
    doc = {"name": load.name, "kind": load.kind, "point": _floats(load.point)}
    if load.kind == "force":
        doc["force"] = _floats(load.force)
    else:
        doc["depths"] = _floats(load.depths)
    return doc


def values(scene) -> dict:
    """The value of every scene-wide input of ``scene`` (not ``load``, which is per load)."""
    holes = []
    for h in scene.solid.holes:
        hole = {"shape": h.shape, "center": _floats(h.center)}
        if h.shape == "square":
            hole["side"] = float(h.side)
        else:
            hole["radius"] = float(h.radius)
        holes.append(hole)
    ref = scene.reference
    return {
        "geometry": {"size": _floats(scene.solid.size), "min_wall": float(scene.solid.min_wall),
                     "holes": holes},
        "render": {"vertices": int(scene.render.vertices)},
        "load_points": [{"name": l.name, "point": _floats(l.point)} for l in scene.loads],
        "material": {"young": float(scene.material.young), "poisson": float(scene.material.poisson)},
        "support": {"clamped": sorted(scene.support.clamped)},
        "probe": {"radius": float(scene.probe.radius)},
        "meshing": {"h_probe": float(ref.h_probe), "h_wall": float(ref.h_wall),
                    "h_max": float(ref.h_max), "grading": float(ref.grading)},
    }


def record(scene, names, load=None) -> dict:
    """``{name: {"sha256", "value"}}`` of the inputs ``names`` (``load`` for the ``load`` one)."""
    vals = values(scene)
    out = {}
    for name in names:
        v = load_value(load) if name == "load" else vals[name]
        out[name] = {"sha256": digest(v), "value": v}
    return out


def key(scene, names, load=None) -> str:
    """One digest of the inputs ``names``: the SHA-256 of their digests joined by ``,`` in that
    order (names a cache entry that depends on exactly those inputs)."""
    rec = record(scene, names, load)
    return hashlib.sha256(",".join(rec[n]["sha256"] for n in names).encode()).hexdigest()


def show(v) -> str:
    """A value as the stale messages write it (floats by their shortest repr)."""
    if isinstance(v, str):
        return format_str(v)
    if isinstance(v, bool) or v is None:
        return "none" if v is None else json.dumps(v)
    if isinstance(v, float):
        return format_float(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, list):
        return "[" + ", ".join(show(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {show(v[k])}" for k in sorted(v)) + "}"
    return format_str(str(v))


def _same(a, b) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) \
            and not isinstance(a, bool) and not isinstance(b, bool):
        return float(a) == float(b) or (math.isnan(float(a)) and math.isnan(float(b)))
    return a == b


def differences(old, new, path: str = "") -> list[str]:
    """``PATH: OLD -> NEW`` for each leaf where ``old`` and ``new`` differ (objects by key,
    lists of equal length by index, anything else as a whole)."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for k in sorted(set(old) | set(new)):
            sub = f"{path}.{k}" if path else k
            out += differences(old.get(k), new.get(k), sub)
        return out
    if isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        out = []
        for i, (a, b) in enumerate(zip(old, new)):
            out += differences(a, b, f"{path}[{i}]")
        return out
    if isinstance(old, list) != isinstance(new, list) or isinstance(old, dict) != isinstance(new, dict) \
            or not _same(old, new):
        return [f"{path or 'value'}: {show(old)} -> {show(new)}"]
    return []


#: At most this many changed fields are listed per input.
MAX_SHOWN = 3


def changed(recorded, current: dict, names) -> str | None:
    """Compare the recorded ``scene.inputs`` of a result with ``current`` (:func:`record`):
    ``None`` if every input of ``names`` has the same digest, else the one-line
    ``material changed (young: 3000000.0 -> 4000000.0)`` (each changed input, its changed fields).
    A recorded input that is missing or malformed is a ``ValueError`` naming it."""
    if not isinstance(recorded, dict):
        raise ValueError("no scene.inputs")
    parts = []
    for name in names:
        rec = recorded.get(name)
        if not isinstance(rec, dict) or not isinstance(rec.get("sha256"), str):
            raise ValueError(f"no scene.inputs.{name}.sha256")
        cur = current[name]
        if rec["sha256"] == cur["sha256"]:
            continue
        diff = differences(rec.get("value"), cur["value"])
        if not diff:
            diff = [f"sha256 {rec['sha256'][:16]} -> {cur['sha256'][:16]}"]
        elif len(diff) > MAX_SHOWN:
            diff = diff[:MAX_SHOWN] + [f"{len(diff) - MAX_SHOWN} more"]
        parts.append(f"{name} changed ({', '.join(diff)})")
    return ", ".join(parts) + " since it was computed" if parts else None
