"""Scene files (``meshes/scenes/NAME.toml``, ``meshes/scenes/SCHEMA.md``) as the Python side
reads them: validated once, by the Rust reader (``crates/scene``), through the ``skelbench``
binary.

:func:`load_scene` runs ``skelbench check --resolved FILE``, which validates the file and writes
the scene with every default filled in as versioned JSON (format ``skelbench-resolved-scene``,
version 1; ``meshes/scenes/SCHEMA.md``, "The resolved scene (JSON)"), and builds the
:class:`Scene` from it. Every float there is the shortest decimal that reads back to the double
the Rust reader holds, so both sides compute with the same bits (and the input digests of
:mod:`inputs` agree). A refused file raises :class:`SceneError` with the Rust reader's field path
and one-line message::

    meshes/scenes/bad.toml: material.poisson = 0.5: must lie in the open interval (-1, 0.5)

The binary is found as :func:`skelbench_binary` says: ``SKELBENCH_BIN``; else the newest of
``target/debug/skelbench`` and ``target/release/skelbench`` under ``CARGO_TARGET_DIR`` or the
repository's ``target/``; else ``skelbench`` on ``PATH``. Without one, reading a scene raises
:class:`ReaderError` saying how to build it (``cargo build -p skelbench``).

Units are SI (m, N, Pa, kg).
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "SCHEMA_VERSION",
    "RESOLVED_FORMAT",
    "RESOLVED_VERSION",
    "SceneError",
    "ReaderError",
    "Scene",
    "Solid",
    "Hole",
    "HoleExtent",
    "Material",
    "Support",
    "Probe",
    "Render",
    "ReferenceMeshing",
    "Load",
    "Limits",
    "FeaturePoint",
    "load_scene",
    "parse_scene",
    "skelbench_binary",
]

SCHEMA_VERSION = 1
#: The document ``skelbench check --resolved`` writes for a valid scene, and its version.
RESOLVED_FORMAT = "skelbench-resolved-scene"
RESOLVED_VERSION = 1
#: The document it writes for a refused scene (same version).
ERROR_FORMAT = "skelbench-scene-error"
SYNTAX_FIELD = "toml"
FILE_FIELD = "file"
#: The pseudo field of a :class:`ReaderError`.
READER_FIELD = "skelbench"
#: Values shown in messages (:func:`format_str`) are cut to this many characters; Rust:
#: ``error::MAX_SHOWN_CHARS``.
MAX_SHOWN_CHARS = 60
#: The build command a missing or outdated binary's message names.
BUILD_COMMAND = "cargo build -p skelbench"

REPO = Path(__file__).resolve().parents[2]


class SceneError(Exception):
    """A scene file refused; ``field`` is the field path as SCHEMA.md writes it and ``str(e)``
    is one line: ``FILE: FIELD ...: RULE``."""

    def __init__(self, file: str | Path, field: str, message: str):
        self.file = str(file)
        self.field = field
        # line breaks and other non-space whitespace become one space; runs of plain spaces are
        # kept, as in a quoted value
        self.message = re.sub(r"\s*[^\S ]\s*", " ", message).strip()
        super().__init__(f"{self.file}: {self.message}")


class ReaderError(SceneError):
    """A scene file that could not be read because the ``skelbench`` binary that validates it is
    missing, outdated or failed; ``field`` is ``"skelbench"`` and the message says what to do."""

    def __init__(self, file: str | Path, message: str):
        super().__init__(file, READER_FIELD, f"{READER_FIELD}: {message}")


# ---------------------------------------------------------------------------------------------
# value formatting for the messages of other modules (identity, inputs), in the Rust wording


def format_float(x: float) -> str:
    """``nan``, ``inf``, ``-inf`` or the shortest repr that reads back to ``x``."""
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


def shorten(text: str, limit: int) -> str:
    """``text`` if it has at most ``limit`` characters, else its start, ``...`` and its length."""
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text)} characters)"


def format_str(s: str) -> str:
    """A string value as messages show it: in double quotes, every character a reader could not
    see written as an escape (:func:`escape_str`), cut to ``MAX_SHOWN_CHARS`` characters of the
    value. A trailing space stays inside the quotes (``"force_center "``), a line break shows as
    ``\\n``. Rust: ``error::format_str``, which gives the same text."""
    if len(s) <= MAX_SHOWN_CHARS:
        return f'"{escape_str(s)}"'
    return f'"{escape_str(s[:MAX_SHOWN_CHARS])}..." ({len(s)} characters)'


#: Code points :func:`escape_str` writes as ``\\u{hex}``: controls, the no-break and typographic
#: spaces, zero-width and direction marks, line and paragraph separators, the byte order mark
#: (Rust: ``error::is_hidden``).
_HIDDEN = ((0x00, 0x1F), (0x7F, 0xA0), (0xAD, 0xAD), (0x1680, 0x1680), (0x180E, 0x180E),
           (0x2000, 0x200F), (0x2028, 0x202F), (0x205F, 0x206F), (0x3000, 0x3000), (0xFEFF, 0xFEFF))
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\n": "\\n", "\r": "\\r", "\t": "\\t"}


def escape_str(s: str) -> str:
    """``s`` with ``"`` and ``\\`` escaped, ``\\n``, ``\\r``, ``\\t`` written as such and every
    other invisible or space-like character (``_HIDDEN``) as ``\\u{hex}``, so that two values
    that differ look different; the plain space is kept (inside quotes it is visible)."""
    out = []
    for c in s:
        e = _ESCAPES.get(c)
        if e is None:
            o = ord(c)
            e = f"\\u{{{o:x}}}" if any(lo <= o <= hi for lo, hi in _HIDDEN) else c
        out.append(e)
    return "".join(out)


# ---------------------------------------------------------------------------------------------
# the validated scene


@dataclass(frozen=True)
class HoleExtent:
    """Extent of a hole in the x-z plane (m): ``x = (cx - w, cx + w)``, ``z = (cz - w, cz + w)``."""

    x: tuple[float, float]
    z: tuple[float, float]


@dataclass(frozen=True)
class Hole:
    """A prismatic through-hole along y; ``center`` is ``(x, z)`` (m)."""

    shape: str  # "square" or "round"
    center: tuple[float, float]
    side: float | None = None  # m, square only
    radius: float | None = None  # m, round only

    @property
    def half_width(self) -> float:
        """``side / 2`` for a square, ``radius`` for a round hole (m)."""
        return 0.5 * self.side if self.shape == "square" else self.radius

    def extent(self) -> HoleExtent:
        w = self.half_width
        cx, cz = self.center
        return HoleExtent(x=(cx - w, cx + w), z=(cz - w, cz + w))


@dataclass(frozen=True)
class Solid:
    """The box ``[0, Lx] x [0, Ly] x [0, Lz]`` (m) with its holes."""

    size: tuple[float, float, float]
    min_wall: float
    holes: tuple[Hole, ...]


@dataclass(frozen=True)
class Material:
    young: float  # Pa
    poisson: float
    density: float  # kg/m^3


@dataclass(frozen=True)
class Support:
    clamped: tuple[str, ...]  # face names


@dataclass(frozen=True)
class Probe:
    radius: float  # m
    mass: float  # kg


@dataclass(frozen=True)
class Render:
    vertices: int


@dataclass(frozen=True)
class ReferenceMeshing:
    """Element sizes (m) of the finest reference mesh."""

    h_probe: float
    h_wall: float
    h_max: float
    grading: float  # growth of the element size with distance from the footprint (m/m)


@dataclass(frozen=True)
class Load:
    """A load case; ``point`` is ``(x, y)`` on the top face (m)."""

    name: str
    kind: str  # "force" or "indent"
    point: tuple[float, float]
    force: tuple[float, float, float] | None = None  # N, force loads
    depths: tuple[float, ...] | None = None  # m, indent loads

    @property
    def steps(self) -> int:
        return 1 if self.kind == "force" else len(self.depths)


@dataclass(frozen=True)
class FeaturePoint:
    """A CAD feature the render mesh holds as a vertex."""

    kind: str  # "box_corner", "square_hole_corner", "round_hole_rim"
    hole: int | None
    position: tuple[float, float, float]  # m


@dataclass(frozen=True)
class Limits:
    """The bounds the pipeline keeps to so that every reader takes what it writes, as the binary
    gives them (key ``limits`` of the resolved scene): defined once, in Rust
    (``crates/scene/src/limits.rs``), never here."""

    name_bytes: int  # longest scene or load name
    min_render_vertices: int
    max_render_vertices: int
    render_mesh_bytes: int  # largest render_mesh.json every reader takes
    reference_bytes: int  # largest reference/LOAD.json every reader takes
    volume_mesh_bytes: int  # largest volume/hXmm.json every reader takes


@dataclass(frozen=True)
class Scene:
    """A validated scene file, every default resolved."""

    name: str
    description: str
    solid: Solid
    material: Material
    support: Support
    probe: Probe
    render: Render
    reference: ReferenceMeshing
    loads: tuple[Load, ...]
    path: Path
    sha256: str  # hex SHA-256 of the file's bytes
    limits: Limits  # the bounds of every reader (the binary's)

    def load(self, name: str) -> Load:
        for load in self.loads:
            if load.name == name:
                return load
        raise KeyError(name)

    def hole_extent(self, i: int) -> HoleExtent:
        """The x-z extent (m) of hole ``i``."""
        return self.solid.holes[i].extent()

    def feature_points(self) -> list[FeaturePoint]:
        """The feature points in SCHEMA.md's order (same as Rust ``Scene::feature_points``):
        8 box corners (corner ``c`` at ``(bit0 Lx, bit1 Ly, bit2 Lz)``), then per hole 4 points
        on ``y = 0`` and the same 4 on ``y = Ly``."""
        lx, ly, lz = self.solid.size
        points = [
            FeaturePoint("box_corner", None, ((c & 1) * lx, ((c >> 1) & 1) * ly, ((c >> 2) & 1) * lz))
            for c in range(8)
        ]
        for i, hole in enumerate(self.solid.holes):
            cx, cz = hole.center
            if hole.shape == "square":
                w = 0.5 * hole.side
                kind, offsets = "square_hole_corner", [(-w, -w), (w, -w), (w, w), (-w, w)]
            else:
                r = hole.radius
                kind, offsets = "round_hole_rim", [(r, 0.0), (0.0, r), (-r, 0.0), (0.0, -r)]
            for y in (0.0, ly):
                points.extend(FeaturePoint(kind, i, (cx + dx, y, cz + dz)) for dx, dz in offsets)
        return points


# ---------------------------------------------------------------------------------------------
# reading: through `skelbench check --resolved`


def skelbench_binary() -> Path | None:
    """The ``skelbench`` binary that validates scene files: ``$SKELBENCH_BIN`` if set; else the
    most recently built of ``debug/skelbench`` and ``release/skelbench`` under
    ``$CARGO_TARGET_DIR`` and the repository's ``target/``; else ``skelbench`` on ``PATH``; else
    ``None``."""
    exe = "skelbench.exe" if os.name == "nt" else "skelbench"
    env = os.environ.get("SKELBENCH_BIN")
    if env:
        return Path(env)
    targets = [Path(os.environ["CARGO_TARGET_DIR"])] if os.environ.get("CARGO_TARGET_DIR") else []
    targets.append(REPO / "target")
    built = []
    for target in targets:
        for profile in ("debug", "release"):
            p = target / profile / exe
            try:
                if p.is_file() and os.access(p, os.X_OK):
                    built.append((p.stat().st_mtime, p))
            except OSError:
                continue
    if built:
        return max(built, key=lambda b: b[0])[1]
    found = shutil.which(exe)
    return Path(found) if found else None


def _resolve(path: Path) -> dict:
    """The resolved-scene document of the file at ``path``; raises :class:`SceneError` (with the
    Rust reader's field and message) or :class:`ReaderError`."""
    exe = skelbench_binary()
    if exe is None:
        raise ReaderError(path, "the binary that validates scene files was not found (SKELBENCH_BIN, "
                                f"target/debug or target/release, PATH); build it with `{BUILD_COMMAND}`")
    try:
        run = subprocess.run([os.fspath(exe), "check", "--resolved", "--", os.fspath(path)],
                             capture_output=True, stdin=subprocess.DEVNULL)
    except OSError as e:
        raise ReaderError(path, f"cannot run {exe}: {e}; set SKELBENCH_BIN or build it with "
                                f"`{BUILD_COMMAND}`") from None
    try:
        doc = json.loads(run.stdout)
    except ValueError:
        doc = None
    if isinstance(doc, dict) and doc.get("version") == RESOLVED_VERSION:
        if run.returncode == 0 and doc.get("format") == RESOLVED_FORMAT:
            return doc
        if run.returncode == 2 and doc.get("format") == ERROR_FORMAT:
            raise SceneError(path, doc["field"], doc["message"])
    stderr = run.stderr.decode("utf-8", "replace").strip().splitlines()
    said = f": {stderr[-1]}" if stderr else ""
    raise ReaderError(path, f"`{exe} check --resolved` gave exit status {run.returncode} and no "
                            f"resolved scene{said}; rebuild it with `{BUILD_COMMAND}`")


def _floats(xs) -> tuple[float, ...]:
    return tuple(float(x) for x in xs)


def _scene(doc: dict, path: Path) -> Scene:
    """The :class:`Scene` of a resolved-scene document (``path``: the file, as given)."""
    solid = doc["solid"]
    holes = []
    for h in solid["holes"]:
        center = _floats(h["center"])
        if h["shape"] == "square":
            holes.append(Hole("square", center, side=float(h["side"])))
        elif h["shape"] == "round":
            holes.append(Hole("round", center, radius=float(h["radius"])))
        else:
            raise ValueError(f"hole shape {h['shape']!r}")
    loads = []
    for l in doc["loads"]:
        if l["kind"] == "force":
            loads.append(Load(l["name"], "force", _floats(l["point"]), force=_floats(l["force"])))
        elif l["kind"] == "indent":
            loads.append(Load(l["name"], "indent", _floats(l["point"]), depths=_floats(l["depths"])))
        else:
            raise ValueError(f"load kind {l['kind']!r}")
    m, p, r = doc["material"], doc["probe"], doc["reference"]
    return Scene(
        name=str(doc["name"]),
        description=str(doc["description"]),
        solid=Solid(size=_floats(solid["size"]), min_wall=float(solid["min_wall"]), holes=tuple(holes)),
        material=Material(young=float(m["young"]), poisson=float(m["poisson"]), density=float(m["density"])),
        support=Support(clamped=tuple(str(f) for f in doc["support"]["clamped"])),
        probe=Probe(radius=float(p["radius"]), mass=float(p["mass"])),
        render=Render(vertices=int(doc["render"]["vertices"])),
        reference=ReferenceMeshing(h_probe=float(r["h_probe"]), h_wall=float(r["h_wall"]),
                                   h_max=float(r["h_max"]), grading=float(r["grading"])),
        loads=tuple(loads),
        path=path,
        sha256=str(doc["sha256"]),
        limits=Limits(**{k: int(doc["limits"][k]) for k in (
            "name_bytes", "min_render_vertices", "max_render_vertices", "render_mesh_bytes",
            "reference_bytes", "volume_mesh_bytes")}),
    )


def _read(doc_path: Path, path: Path) -> Scene:
    doc = _resolve(doc_path)
    try:
        return _scene(doc, path)
    except (KeyError, TypeError, ValueError) as e:
        raise ReaderError(path, f"a malformed resolved scene ({type(e).__name__}: {e}); rebuild the "
                                f"binary with `{BUILD_COMMAND}`") from None


def load_scene(path: str | Path) -> Scene:
    """Read and validate the scene file at ``path`` (through ``skelbench check --resolved``);
    raises :class:`SceneError`."""
    path = Path(path)
    return _read(path, path)


def parse_scene(data: bytes, path: str | Path) -> Scene:
    """Validate scene-file bytes as if read from ``path`` (for messages and the default name):
    they are written to a temporary file of the same name, which the binary reads."""
    path = Path(path)
    with tempfile.TemporaryDirectory(prefix="skelbench-scene-") as d:
        tmp = Path(d) / (path.name if path.name not in ("", ".", "..") else "scene.toml")
        tmp.write_bytes(data)
        try:
            return _read(tmp, path)
        except SceneError as e:
            error = type(e).__new__(type(e))
            SceneError.__init__(error, path, e.field, e.message)
            raise error from None
