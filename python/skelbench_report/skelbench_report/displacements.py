"""Writes the answers of a method run outside skelbench, for `skelbench score` and `skelbench merge`.

- `write_displacements`: one load case's field as a `skelbench-displacements` file, version 2
  (`reports/README.md`, "Scoring your own displacements"), checked against the scene, its load
  case and its render mesh before anything is written.
- `write_forces`: the force per step as CSV `step,fx,fy,fz` (N), for answers in a format that
  records no force (VTU, NPY, CSV).
- `write_entry`: an entry folder's `entry.toml` (name, description, declared cost, answers), the
  contract `skelbench merge REPORT ENTRY_DIR... --out OUT` reads.

SI units throughout: displacements and depths in m, forces in N, times in s, memory in bytes.
Needs numpy.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tomllib
import unicodedata
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

DISPLACEMENTS_FORMAT = "skelbench-displacements"
"""The `format` of a displacement file."""

DISPLACEMENTS_VERSION = 2
"""The version `write_displacements` writes."""

LOAD_TOLERANCE = 1e-9
"""Relative tolerance `skelbench score` allows between a step's depth (or applied force) and the
scene's; the writer copies them from the scene file, so it is met exactly."""

COST_KEYS = ("precompute_s", "update_median_s", "update_p99_s", "update_p999_s", "memory_bytes")
"""The numbers of an entry's declared cost, all required when a cost is declared: precompute (s),
median, 99th and 99.9th percentile of one update (s), memory of the precomputed state (bytes)."""

ANSWER_KEYS = ("scene", "load", "file", "forces")
"""The keys of one answer of an entry: `scene`, `load`, `file` (relative to the entry folder) and,
optionally, `forces` (a CSV `step,fx,fy,fz` in N, for formats without forces)."""


def find_root(start: str | os.PathLike | None = None) -> Path:
    """The repository root: the first of `start` (default: the current folder) and its parents
    that holds `meshes/scenes`.

    Raises
    ------
    ValueError
        if none does (pass `root=` explicitly then).
    """
    here = Path(start if start is not None else Path.cwd()).resolve()
    for d in (here, *here.parents):
        if (d / "meshes" / "scenes").is_dir():
            return d
    raise ValueError(f"{here}: no meshes/scenes in it or any parent; pass root= (the skelbench repository root)")


def scene_load(scene: str, load: str, root: str | os.PathLike | None = None) -> dict:
    """The `[[loads]]` table named `load` of the scene file `ROOT/meshes/scenes/SCENE.toml`
    (`kind` `"force"` with `force` [fx, fy, fz] in N, or `"indent"` with `depths` in m).

    Raises
    ------
    ValueError
        if the scene file is missing or unreadable, or has no such load case.
    """
    root = find_root() if root is None else Path(root)
    file = root / "meshes" / "scenes" / f"{scene}.toml"
    try:
        with file.open("rb") as f:
            doc = tomllib.load(f)
    except FileNotFoundError:
        raise ValueError(f"{file}: no such scene file (scene {scene!r} under root {root})") from None
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise ValueError(f"{file}: cannot read the scene file: {e}") from None
    loads = doc.get("loads")
    if not isinstance(loads, list):
        raise ValueError(f"{file}: loads: no [[loads]] tables")
    for entry in loads:
        if isinstance(entry, dict) and entry.get("name") == load:
            kind = entry.get("kind")
            if kind == "indent" and isinstance(entry.get("depths"), list) and entry["depths"]:
                return entry
            if kind == "force" and isinstance(entry.get("force"), list) and len(entry["force"]) == 3:
                return entry
            raise ValueError(f"{file}: loads.{load}: kind {kind!r} without its depths or force")
    names = ", ".join(str(e.get("name")) for e in loads if isinstance(e, dict))
    raise ValueError(f"{file}: no load case {load!r} (the scene has: {names})")


def render_mesh(scene: str, root: str | os.PathLike | None = None) -> tuple[np.ndarray, np.ndarray, str]:
    """The render mesh of `scene`, `ROOT/meshes/SCENE/render_mesh.json`: its vertices (V, 3) in m,
    its triangles (T, 3) as vertex indices, and the SHA-256 (hex) of the file's bytes, which a
    displacement file records.

    Raises
    ------
    ValueError
        if the file is missing or is not a render mesh.
    """
    root = find_root() if root is None else Path(root)
    file = root / "meshes" / scene / "render_mesh.json"
    try:
        data = file.read_bytes()
    except FileNotFoundError:
        raise ValueError(f"{file}: no render mesh; generate it with: python -m fem_reference run meshes/scenes/{scene}.toml") from None
    try:
        doc = json.loads(data)
        vertices = np.asarray(doc["vertices"], dtype=float).reshape(-1, 3)
        triangles = np.asarray(doc["triangles"], dtype=np.int64).reshape(-1, 3)
    except (ValueError, KeyError, TypeError) as e:
        raise ValueError(f"{file}: not a render mesh (vertices, triangles): {e}") from None
    return vertices, triangles, hashlib.sha256(data).hexdigest()


def write_displacements(
    path: str | os.PathLike,
    scene: str,
    load: str,
    steps: Sequence[Mapping[str, Any]] | Mapping[str, Any],
    method: str = "external",
    root: str | os.PathLike | None = None,
) -> Path:
    """Writes one load case's answers as a `skelbench-displacements` file, version 2.

    Parameters
    ----------
    path
        The JSON file to write.
    scene
        The scene's name: its file is `ROOT/meshes/scenes/SCENE.toml` and its render mesh
        `ROOT/meshes/SCENE/render_mesh.json`, whose SHA-256 the file records.
    load
        The load case's name (a `[[loads]]` table of the scene). Its depths (indent, m) or its
        applied force (force, N) are copied into the steps from the scene file.
    steps
        Either one mapping per load step, in order, each with `displacement` (V, 3) in m and
        `force` (3,) in N, or one mapping with `displacement` (S, V, 3) in m and `force` (S, 3)
        in N; numpy arrays or nested lists. `force` is the force the method predicts on the
        probe; it is required on indent steps, and on a force step it may be omitted or `None`,
        and is then the load's applied force (the probe's force in equilibrium).
    method
        A one-line label for the output, `FAMILY/CONFIG`.
    root
        The repository root; default: found upwards from the current folder (`find_root`).

    Returns
    -------
    Path
        `path`.

    Raises
    ------
    ValueError
        naming the step and what is wrong, before anything is written: an unknown scene or
        load case, a step count other than the load's (1 for a force load, one per depth), a
        vertex count other than the render mesh's, a vector that is not 3 numbers, a value that
        is not finite, a missing force on an indent step, a method label with a line break.
    """
    root = find_root() if root is None else Path(root)
    case = scene_load(scene, load, root)
    vertices, _, sha = render_mesh(scene, root)
    if not isinstance(method, str) or not method or "\n" in method or "\r" in method:
        raise ValueError(f"method = {method!r}: must be one non-empty line (FAMILY/CONFIG)")
    displacements, forces = _steps(steps)
    n_steps = len(case["depths"]) if case["kind"] == "indent" else 1
    if len(displacements) != n_steps:
        raise ValueError(f"steps: {len(displacements)} given, but load case {load} of {scene} has {n_steps}")
    out = []
    for k, (u, f) in enumerate(zip(displacements, forces)):
        u = _array(u, f"steps[{k}].displacement")
        if u.ndim != 2 or u.shape[1] != 3:
            raise ValueError(f"steps[{k}].displacement: shape {u.shape}, expected (V, 3) with V = {len(vertices)}")
        if len(u) != len(vertices):
            raise ValueError(f"steps[{k}].displacement: {len(u)} vectors, but the render mesh of {scene} has {len(vertices)} vertices")
        _finite(u, f"steps[{k}].displacement")
        entry: dict[str, Any] = {"step": k}
        if case["kind"] == "indent":
            entry["depth"] = float(case["depths"][k])
            if f is None:
                raise ValueError(f"steps[{k}].force: missing; an indent step needs the force the method predicts on the probe (N)")
        else:
            entry["applied_force"] = [float(x) for x in case["force"]]
            if f is None:
                f = entry["applied_force"]
        f = _array(f, f"steps[{k}].force")
        if f.shape != (3,):
            raise ValueError(f"steps[{k}].force: shape {f.shape}, expected 3 components (N)")
        _finite(f, f"steps[{k}].force")
        entry["force"] = [float(x) for x in f]
        entry["displacement"] = u.tolist()
        out.append(entry)
    doc = {
        "format": DISPLACEMENTS_FORMAT,
        "version": DISPLACEMENTS_VERSION,
        "scene": scene,
        "render_mesh_sha256": sha,
        "load": load,
        "method": method,
        "steps": out,
    }
    path = Path(path)
    path.write_text(json.dumps(doc, allow_nan=False), encoding="utf-8")
    return path


def write_forces(path: str | os.PathLike, forces: Any) -> Path:
    """Writes the force per step, (S, 3) in N, as CSV `step,fx,fy,fz` (the `forces` file of an
    answer in a format without forces).

    Raises
    ------
    ValueError
        if `forces` is not (S, 3) or holds a value that is not finite.
    """
    f = _array(forces, "forces")
    if f.ndim == 1 and f.shape == (3,):
        f = f[None, :]
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"forces: shape {f.shape}, expected (S, 3) in N")
    _finite(f, "forces")
    lines = ["step,fx,fy,fz"] + [f"{k},{_num(x)},{_num(y)},{_num(z)}" for k, (x, y, z) in enumerate(f)]
    path = Path(path)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_entry(
    dir: str | os.PathLike,
    name: str,
    description: str,
    answers: Sequence[Mapping[str, str]],
    cost: Mapping[str, Any] | None = None,
) -> Path:
    """Writes `DIR/entry.toml`, the entry `skelbench merge REPORT ENTRY_DIR... --out OUT` reads.

    Parameters
    ----------
    dir
        The entry folder (created if missing); the answers' files are relative to it.
    name
        The configuration's label, `FAMILY/CONFIG`: one line of printable text (it is data:
        every output escapes it).
    description
        One line on what the method is.
    answers
        One mapping per answered load case: `scene`, `load`, `file` (relative to `dir`, any
        format `skelbench score` reads) and optionally `forces` (relative to `dir`, CSV
        `step,fx,fy,fz` in N, see `write_forces`).
    cost
        The declared cost, or `None` (the entry is then in the tables and charts but not judged
        for a verdict): `precompute_s` (s), `update_median_s`, `update_p99_s`, `update_p999_s`
        (s, one update), `memory_bytes` (bytes, an integer), and optionally `source` (one line:
        the machine and how it was timed).

    Returns
    -------
    Path
        the `entry.toml` written.

    Raises
    ------
    ValueError
        naming the field: a name or description that is empty or holds a control character
        (tab, line feed, DEL, ...) or a line separator, an
        answer with an unknown or missing key, a file that is absent from `dir` or lies outside
        it, a load case answered twice, a cost with an unknown or missing key, a number that is
        not finite or is negative, quantiles out of order.
    """
    dir = Path(dir)
    _line(name, "name")
    _line(description, "description")
    if isinstance(answers, (str, bytes, Mapping)) or not answers:
        raise ValueError("answers: expected a non-empty list of {scene, load, file[, forces]} mappings")
    lines = [f"name = {toml_string(name)}", f"description = {toml_string(description)}"]
    if cost is not None:
        lines += ["", "[cost]"] + _cost(cost)
    seen = set()
    for k, a in enumerate(answers):
        if not isinstance(a, Mapping):
            raise ValueError(f"answers[{k}]: expected a mapping with scene, load, file")
        unknown = sorted(set(a) - set(ANSWER_KEYS))
        if unknown:
            raise ValueError(f"answers[{k}]: unknown key {unknown[0]!r} (known: {', '.join(ANSWER_KEYS)})")
        for key in ("scene", "load", "file"):
            if key not in a:
                raise ValueError(f"answers[{k}].{key}: missing")
        _line(a["scene"], f"answers[{k}].scene")
        _line(a["load"], f"answers[{k}].load")
        if (a["scene"], a["load"]) in seen:
            raise ValueError(f"answers[{k}]: load case {a['load']} of {a['scene']} is answered twice")
        seen.add((a["scene"], a["load"]))
        lines += ["", "[[answers]]", f"scene = {toml_string(a['scene'])}", f"load = {toml_string(a['load'])}"]
        for key in ("file", "forces"):
            if a.get(key) is not None:
                lines.append(f"{key} = {toml_string(_relative(dir, a[key], f'answers[{k}].{key}'))}")
    text = "\n".join(lines) + "\n"
    tomllib.loads(text)  # a writer bug, not bad input, if this fails
    dir.mkdir(parents=True, exist_ok=True)
    out = dir / "entry.toml"
    out.write_text(text, encoding="utf-8")
    return out


def toml_string(s: str) -> str:
    """`s` as a TOML basic string: `"` and `\\` escaped, control characters (and DEL) as
    `\\uXXXX` or their short escapes; every other character as is (TOML files are UTF-8)."""
    short = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}
    out = []
    for ch in s:
        if ch in short:
            out.append(short[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _steps(steps: Any) -> tuple[list, list]:
    """(displacements, forces) per step from either accepted layout."""
    if isinstance(steps, Mapping):
        if "displacement" not in steps:
            raise ValueError("steps: a mapping of arrays needs displacement (S, V, 3) in m")
        u = _array(steps["displacement"], "steps.displacement")
        if u.ndim != 3:
            raise ValueError(f"steps.displacement: shape {u.shape}, expected (S, V, 3)")
        f = steps.get("force")
        if f is None:
            return list(u), [None] * len(u)
        f = _array(f, "steps.force")
        if f.ndim != 2 or len(f) != len(u):
            raise ValueError(f"steps.force: shape {f.shape}, expected (S, 3) with S = {len(u)}")
        return list(u), list(f)
    if isinstance(steps, (str, bytes)) or not isinstance(steps, Sequence):
        raise ValueError("steps: expected a list of {displacement, force} mappings, or a mapping of arrays")
    us, fs = [], []
    for k, st in enumerate(steps):
        if not isinstance(st, Mapping) or "displacement" not in st:
            raise ValueError(f"steps[{k}]: expected a mapping with displacement (V, 3) in m and force (3,) in N")
        us.append(st["displacement"])
        fs.append(st.get("force"))
    return us, fs


def _array(x: Any, what: str) -> np.ndarray:
    try:
        return np.asarray(x, dtype=float)
    except (ValueError, TypeError) as e:
        raise ValueError(f"{what}: not an array of numbers ({e})") from None


def _finite(a: np.ndarray, what: str) -> None:
    bad = np.argwhere(~np.isfinite(a))
    if len(bad):
        idx = "][".join(str(int(i)) for i in bad[0])
        raise ValueError(f"{what}[{idx}] = {a[tuple(bad[0])]}: not a finite number")


def _num(x: float) -> str:
    return repr(float(x))


_NOT_IN_A_LINE = ("Cc", "Zl", "Zp")
"""Unicode categories refused in a one-line string: control characters (tab, line feed, DEL,
...; `skelbench merge` refuses them too) and the line and paragraph separators."""


def _line(s: Any, what: str) -> None:
    if not isinstance(s, str) or not s.strip():
        raise ValueError(f"{what} = {s!r}: must be non-empty text")
    bad = next((ch for ch in s if unicodedata.category(ch) in _NOT_IN_A_LINE), None)
    if bad is not None:
        raise ValueError(f"{what}: holds the control character or line break U+{ord(bad):04X}; it must be one line of printable text")


def _relative(dir: Path, file: Any, what: str) -> str:
    """`file` (relative to `dir`, or a path inside it) as a relative POSIX path; it must exist."""
    p = Path(file)
    if p.is_absolute():
        try:
            p = p.resolve().relative_to(dir.resolve())
        except ValueError:
            raise ValueError(f"{what} = {str(file)!r}: lies outside the entry folder {dir}") from None
    if ".." in p.parts:
        raise ValueError(f"{what} = {str(file)!r}: must lie inside the entry folder (no ..)")
    if not (dir / p).is_file():
        raise ValueError(f"{what} = {str(file)!r}: no such file in {dir}; write the answers before the entry")
    return p.as_posix()


def _cost(cost: Mapping[str, Any]) -> list[str]:
    if not isinstance(cost, Mapping):
        raise ValueError("cost: expected a mapping (precompute_s, update_median_s, update_p99_s, update_p999_s, memory_bytes, source)")
    unknown = sorted(set(cost) - set(COST_KEYS) - {"source"})
    if unknown:
        raise ValueError(f"cost.{unknown[0]}: unknown key (known: {', '.join(COST_KEYS)}, source)")
    out = []
    values = {}
    for key in COST_KEYS:
        if key not in cost:
            raise ValueError(f"cost.{key}: missing (a declared cost gives {', '.join(COST_KEYS)})")
        v = cost[key]
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise ValueError(f"cost.{key} = {v!r}: not a number")
        v = float(v)
        if not math.isfinite(v) or v < 0:
            raise ValueError(f"cost.{key} = {v}: must be finite and >= 0")
        if key == "memory_bytes":
            if v != int(v):
                raise ValueError(f"cost.memory_bytes = {v}: must be a whole number of bytes")
            out.append(f"{key} = {int(v)}")
        else:
            out.append(f"{key} = {_num(v)}")
        values[key] = v
    if not values["update_median_s"] <= values["update_p99_s"] <= values["update_p999_s"]:
        raise ValueError(
            f"cost: update_median_s <= update_p99_s <= update_p999_s does not hold "
            f"({values['update_median_s']}, {values['update_p99_s']}, {values['update_p999_s']} s)"
        )
    if cost.get("source") is not None:
        _line(cost["source"], "cost.source")
        out.append(f"source = {toml_string(cost['source'])}")
    return out
