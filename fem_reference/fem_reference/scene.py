"""Scene files (``meshes/scenes/NAME.toml``), read and validated exactly as
``meshes/scenes/SCHEMA.md`` defines them.

This is the Python twin of the Rust crate ``skelbench-scene``: both read the same file, resolve
the same defaults, and refuse the same bad files naming the same field path
(``solid.holes[1].radius``, ``loads[0].depths[2]``, ``toml`` for a syntax error), in a one-line
message of the same shape::

    meshes/scenes/bad.toml: material.poisson = 0.5: must lie in the open interval (-1, 0.5)

The checks run in the order SCHEMA.md gives (syntax, ``schema``, unknown keys and types in
document order, then values table by table), so that both readers name the same field even for a
file with several faults. Units are SI (m, N, Pa, kg).
"""

from __future__ import annotations

import hashlib
import math
import re
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "SCHEMA_VERSION",
    "SceneError",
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
    "FeaturePoint",
    "load_scene",
    "parse_scene",
]

SCHEMA_VERSION = 1
DEFAULT_MIN_WALL = 0.001  # m
DEFAULT_DENSITY = 1100.0  # kg/m^3
DEFAULT_PROBE_MASS = 1.0  # kg
MAX_ITEMS = 64
MIN_RENDER_VERTICES = 100
MAX_RENDER_VERTICES = 1_000_000
FACES = ("bottom", "top", "x0", "x1", "y0", "y1")
SYNTAX_FIELD = "toml"
FILE_FIELD = "file"
# The largest scene file read (bytes, 1 MiB); Rust: MAX_SCENE_BYTES. The largest scene the
# schema allows takes about 150 kB, so a larger file (a million holes, /dev/zero) is refused
# before it is parsed.
MAX_SCENE_BYTES = 1 << 20
# Magnitudes of floats (SI units); Rust: MAX_MAGNITUDE, MIN_MAGNITUDE.
MAX_MAGNITUDE = 1e12
MIN_MAGNITUDE = 1e-12
# Values shown in messages are cut to this many characters; Rust: MAX_SHOWN_CHARS.
MAX_SHOWN_CHARS = 60
# TOML nesting (arrays, inline tables, dotted keys) deeper than this is a syntax error, as in the
# Rust reader's TOML parser.
MAX_NESTING = 80
_I64 = (-(2**63), 2**63 - 1)

_NAME = re.compile(r"[a-z0-9_]+")


class SceneError(Exception):
    """A scene file refused; ``field`` is the field path as SCHEMA.md writes it and ``str(e)``
    is one line: ``FILE: FIELD ...: RULE``."""

    def __init__(self, file: str | Path, field: str, message: str):
        self.file = str(file)
        self.field = field
        # line breaks and other non-space whitespace (from parsers' messages) become one space;
        # runs of plain spaces are kept, as in a quoted value (Rust shows them as they are)
        self.message = re.sub(r"\s*[^\S ]\s*", " ", message).strip()
        super().__init__(f"{self.file}: {self.message}")


# ---------------------------------------------------------------------------------------------
# value formatting, shared wording with the Rust reader


def format_float(x: float) -> str:
    """``nan``, ``inf``, ``-inf`` or the shortest repr that reads back to ``x``."""
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


def format_derived(x: float) -> str:
    """A computed float rounded to 9 significant digits (``0.02``, not ``0.019999999999999997``)."""
    if not math.isfinite(x):
        return format_float(x)
    return format_float(float(f"{x:.8e}"))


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

    def face_gaps(self, size: tuple[float, float, float]) -> list[tuple[str, float]]:
        """Wall thickness (m) to the faces x0, x1, bottom, top; <= 0 means the hole cuts it."""
        e = self.extent()
        return [("x0", e.x[0]), ("x1", size[0] - e.x[1]), ("bottom", e.z[0]), ("top", size[2] - e.z[1])]

    def signed_distance(self, x: float, z: float) -> float:
        """Signed x-z distance (m) to the wall: negative inside the hole."""
        dx, dz = x - self.center[0], z - self.center[1]
        if self.shape == "round":
            return math.sqrt(dx * dx + dz * dz) - self.radius
        w = 0.5 * self.side
        ox, oz = abs(dx) - w, abs(dz) - w
        outside = math.sqrt(max(ox, 0.0) ** 2 + max(oz, 0.0) ** 2)
        return outside + min(max(ox, oz), 0.0)

    def gap_to(self, other: Hole) -> float:
        """The gap (m) between two holes as SCHEMA.md defines it; <= 0 means overlap."""
        if self.shape == "square" and other.shape == "square":
            a, b = self.extent(), other.extent()
            gx = max(b.x[0] - a.x[1], a.x[0] - b.x[1])
            gz = max(b.z[0] - a.z[1], a.z[0] - b.z[1])
            return math.hypot(gx, gz) if gx > 0.0 and gz > 0.0 else max(gx, gz)
        if self.shape == "round" and other.shape == "round":
            dx, dz = self.center[0] - other.center[0], self.center[1] - other.center[1]
            return math.sqrt(dx * dx + dz * dz) - self.radius - other.radius
        square, circle = (self, other) if self.shape == "square" else (other, self)
        return max(square.signed_distance(*circle.center), 0.0) - circle.radius

    def describe(self) -> str:
        cx, cz = format_float(self.center[0]), format_float(self.center[1])
        if self.shape == "square":
            return f"square of side {format_float(self.side)} at (x, z) = ({cx}, {cz})"
        return f"round of radius {format_float(self.radius)} at (x, z) = ({cx}, {cz})"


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
# reading


def load_scene(path: str | Path) -> Scene:
    """Read and validate the scene file at ``path``; raises :class:`SceneError`."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_SCENE_BYTES + 1)
    except OSError as e:
        raise SceneError(path, FILE_FIELD, f"cannot read the scene file: {e}") from None
    if len(data) > MAX_SCENE_BYTES:
        size = path.stat().st_size if path.is_file() else None
        _too_large(path, size)
    return parse_scene(data, path)


def _too_large(path: Path, size: int | None):
    shown = f" ({size} bytes)" if size else ""
    raise SceneError(path, FILE_FIELD,
                     f"file: more than {MAX_SCENE_BYTES} bytes{shown}: a scene file holds at most 1 MiB")


class _FloatOverflow(Exception):
    def __init__(self, literal: str):
        self.literal = literal


def _parse_float(literal: str) -> float:
    """TOML floats as the Rust reader reads them: a finite literal beyond the double range is a
    syntax error (Python would make it ``inf``)."""
    x = float(literal)
    if math.isinf(x) and "inf" not in literal:
        raise _FloatOverflow(literal)
    return x


def _line_column(text: str, offset: int) -> tuple[int, int]:
    before = text[:offset]
    return before.count("\n") + 1, offset - (before.rfind("\n") + 1) + 1


_INT_LITERAL = re.compile(r"(?<![\w.+-])[+-]?(?:0x[0-9A-Fa-f_]+|0o[0-7_]+|0b[01_]+|\d[\d_]*)(?![\w.:-])")


def _syntax(path: Path, text: str, message: str, literal: str | None = None, offset: int | None = None):
    """A syntax error at the first occurrence of ``literal`` in ``text`` (or at ``offset``)."""
    if literal is not None and offset is None:
        i = text.find(literal)
        offset = i if i >= 0 else None
    where = " (line {}, column {})".format(*_line_column(text, offset)) if offset is not None else ""
    raise SceneError(path, SYNTAX_FIELD, f"{SYNTAX_FIELD}{where}: {message}")


def _check_parsed(path: Path, text: str, doc: dict) -> None:
    """What the Rust reader's TOML parser refuses and ``tomllib`` accepts: integers beyond 64
    bits, and nesting deeper than ``MAX_NESTING``."""
    stack: list[tuple[Any, int]] = [(doc, 0)]
    deep = False
    big = False
    while stack:
        value, depth = stack.pop()
        if isinstance(value, dict):
            children = value.values()
        elif isinstance(value, list):
            children = value
        else:
            if _is_int(value) and not (_I64[0] <= value <= _I64[1]):
                big = True
            continue
        if depth > MAX_NESTING:
            deep = True
            continue
        stack.extend((c, depth + 1) for c in children)
    if big:
        for m in _INT_LITERAL.finditer(text):
            try:
                v = int(m.group(0).replace("_", ""), 0)
            except ValueError:
                continue
            if not (_I64[0] <= v <= _I64[1]):
                _syntax(path, text, "integer out of range: TOML integers are 64-bit", offset=m.start())
        _syntax(path, text, "integer out of range: TOML integers are 64-bit")
    if deep:
        _syntax(path, text, f"nesting deeper than {MAX_NESTING} levels (max recursion depth met)")


def parse_scene(data: bytes, path: str | Path) -> Scene:
    """Validate scene-file bytes as if read from ``path`` (for messages and the default name)."""
    path = Path(path)
    v = _Validator(path)
    if len(data) > MAX_SCENE_BYTES:
        _too_large(path, len(data))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise SceneError(path, FILE_FIELD, f"cannot read the scene file: not UTF-8: {e}") from None
    # a leading byte-order mark is not part of the document (the Rust TOML parser skips it too)
    text = text.removeprefix("\ufeff")
    # 1. syntax
    try:
        doc = tomllib.loads(text, parse_float=_parse_float)
    except _FloatOverflow as e:
        _syntax(path, text, "float out of range: beyond the largest double (1.8e308)", literal=e.literal)
    except RecursionError:
        _syntax(path, text, f"nesting deeper than {MAX_NESTING} levels (max recursion depth met)")
    except tomllib.TOMLDecodeError as e:
        msg = str(e)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
        where = f" (line {m.group(1)}, column {m.group(2)})" if m else ""
        msg = re.sub(r"\s*\(at (line \d+, column \d+|end of document)\)", "", msg)
        raise SceneError(path, SYNTAX_FIELD, f"{SYNTAX_FIELD}{where}: {msg}") from None
    _check_parsed(path, text, doc)
    # 2. schema version
    if "schema" not in doc:
        v.missing("schema")
    schema = doc["schema"]
    if not (_is_int(schema) and schema == SCHEMA_VERSION):
        v.invalid(
            "schema",
            _toml_value_text(schema),
            f"unknown schema version; this reader knows schema = {SCHEMA_VERSION}",
        )
    # 3. structure
    _check_table(v, "", doc, _SCENE_KEYS)
    # 4. values
    return v.resolve(doc, hashlib.sha256(data).hexdigest())


def _is_int(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _is_float(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _toml_value_text(x: Any) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, float):
        return format_float(x)
    if isinstance(x, str):
        return format_str(x)
    return " ".join(str(x).split())


def _describe(x: Any) -> str:
    """What a value is, in serde's words."""
    if isinstance(x, bool):
        return f"boolean `{'true' if x else 'false'}`"
    if isinstance(x, int):
        return f"integer `{x}`"
    if isinstance(x, float):
        return f"floating point `{format_float(x)}`"
    if isinstance(x, str):
        return f'string "{shorten(x, 4 * MAX_SHOWN_CHARS)}"'
    if isinstance(x, dict):
        return "map"
    if isinstance(x, list):
        return "sequence"
    return f"{type(x).__name__} `{x}`"


# Structure: each key's expected type. A type is "float", "int", "str", ("float", n) for an
# array of exactly n floats, ("floats",) for any number of floats, ("strs",), a dict (a table),
# or [dict] (an array of tables). Holes and loads take the union of both shapes' / kinds' keys;
# a key of the other shape or kind is refused later, as in Rust.
_HOLE_KEYS = {"shape": "str", "center": ("float", 2), "side": "float", "radius": "float"}
_LOAD_KEYS = {"name": "str", "kind": "str", "point": ("float", 2), "force": ("float", 3), "depths": ("floats",)}
_SCENE_KEYS = {
    "schema": "int",
    "name": "str",
    "description": "str",
    "solid": {"size": ("float", 3), "min_wall": "float", "holes": [_HOLE_KEYS]},
    "material": {"young": "float", "poisson": "float", "density": "float"},
    "support": {"clamped": ("strs",)},
    "probe": {"radius": "float", "mass": "float"},
    "render": {"vertices": "int"},
    "reference": {"h_probe": "float", "h_wall": "float", "h_max": "float", "grading": "float"},
    "loads": [_LOAD_KEYS],
}


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _check_table(v: _Validator, prefix: str, table: dict, keys: dict) -> None:
    for key, value in table.items():
        field = _join(prefix, key)
        if key not in keys:
            expected = ", ".join(f"`{k}`" for k in keys)
            hint = f"expected one of {expected}" if len(keys) > 1 else f"expected {expected}"
            v.unknown(field, hint)
        _check_value(v, field, value, keys[key])


def _check_value(v: _Validator, field: str, value: Any, kind: Any) -> None:
    if isinstance(kind, dict):
        if not isinstance(value, dict):
            v.type_error(field, value, "a table")
        _check_table(v, field, value, kind)
    elif isinstance(kind, list):
        if not isinstance(value, list):
            v.type_error(field, value, "an array of tables")
        for i, item in enumerate(value):
            _check_value(v, f"{field}[{i}]", item, kind[0])
    elif kind == "float":
        if not _is_float(value):
            v.type_error(field, value, "f64")
    elif kind == "int":
        if not _is_int(value):
            v.type_error(field, value, "i64")
    elif kind == "str":
        if not isinstance(value, str):
            v.type_error(field, value, "a string")
    elif kind[0] == "float":
        n = kind[1]
        if not isinstance(value, list):
            v.type_error(field, value, f"an array of length {n}")
        for i, item in enumerate(value[:n]):
            _check_value(v, f"{field}[{i}]", item, "float")
        if len(value) != n:
            v.raise_(field, f"{field}: invalid length {len(value)}, expected an array of length {n}")
    elif kind[0] in ("floats", "strs"):
        if not isinstance(value, list):
            v.type_error(field, value, "a sequence")
        for i, item in enumerate(value):
            _check_value(v, f"{field}[{i}]", item, "float" if kind[0] == "floats" else "str")
    else:  # pragma: no cover - the table above has no other kinds
        raise AssertionError(kind)


def _shown_wall(gap: float, min_wall: float) -> tuple[str, str]:
    """A computed wall thickness ``gap`` (m) below ``min_wall`` as the thin-wall message shows it,
    and a note: rounded to 9 digits with no note, unless that rounding prints ``min_wall`` itself
    (a wall meant to be exactly ``min_wall`` that the binary floating-point arithmetic of the
    coordinates made a hair thinner, ``0.03 - 0.02``); then with all its digits and by how much
    it falls short, so that a message never reads "0.01 is less than 0.01". Rust:
    ``validate::shown_wall``."""
    rounded = format_derived(gap)
    if rounded != format_float(min_wall) and rounded != format_derived(min_wall):
        return rounded, ""
    return format_float(gap), (f" (short by {format_derived(min_wall - gap)} m, from rounding in the "
                               f"floating-point arithmetic of the coordinates)")


def _touch_tolerance(a: Hole, b: Hole) -> float:
    """The largest ``|gap|`` (m) between two holes that counts as zero, i.e. as tangent holes: 16
    rounding units of the magnitudes the gap is computed from (both centres' coordinates and
    half widths), far below any wall a mesh could resolve. A computed gap of ``3.5e-18`` m
    between circles meant to touch is a touch (an overlap), not a thin wall. Rust:
    ``validate::touch_tolerance``."""
    scale = (abs(a.center[0]) + abs(a.center[1]) + abs(b.center[0]) + abs(b.center[1])
             + a.half_width + b.half_width)
    return 16.0 * sys.float_info.epsilon * scale


class _Validator:
    """Builds the errors of one file and resolves its values, in the same order as Rust's
    ``validate.rs``."""

    def __init__(self, path: Path):
        self.path = path

    # errors
    def raise_(self, field: str, message: str):
        raise SceneError(self.path, field, message)

    def missing(self, field: str):
        self.raise_(field, f"{field}: missing; it is required")

    def invalid(self, field: str, value: str, rule: str):
        self.raise_(field, f"{field} = {value}: {rule}")

    def unknown(self, field: str, hint: str):
        self.raise_(field, f"{shorten(field, 4 * MAX_SHOWN_CHARS)}: unknown key ({hint})")

    def type_error(self, field: str, value: Any, expected: str):
        self.raise_(field, f"{shorten(field, 4 * MAX_SHOWN_CHARS)}: invalid type: {_describe(value)}, expected {expected}")

    def positive(self, field: str, x: float) -> float:
        x = float(x)
        if not math.isfinite(x):
            self.invalid(field, format_float(x), "must be finite")
        if x <= 0.0:
            self.invalid(field, format_float(x), "must be > 0")
        if x > MAX_MAGNITUDE:
            self.invalid(field, format_float(x), "must be at most 1e12 (SI units)")
        if x < MIN_MAGNITUDE:
            self.invalid(field, format_float(x), "must be at least 1e-12 (SI units)")
        return x

    def finite(self, field: str, x: float) -> float:
        x = float(x)
        if not math.isfinite(x):
            self.invalid(field, format_float(x), "must be finite")
        if abs(x) > MAX_MAGNITUDE:
            self.invalid(field, format_float(x), "must be at most 1e12 in magnitude (SI units)")
        if x != 0.0 and abs(x) < MIN_MAGNITUDE:
            self.invalid(field, format_float(x), "must be 0 or at least 1e-12 in magnitude (SI units)")
        return x

    def name(self, field: str, name: str) -> None:
        if not _NAME.fullmatch(name):
            self.invalid(field, format_str(name), "must match [a-z0-9_]+")

    def required(self, table: dict, key: str, field: str) -> Any:
        if key not in table:
            self.missing(field)
        return table[key]

    # values
    def resolve(self, doc: dict, sha256: str) -> Scene:
        if "name" in doc:
            name = doc["name"]
            self.name("name", name)
        else:
            name = self.path.stem
            if not _NAME.fullmatch(name):
                self.invalid(
                    "name",
                    format_str(name),
                    "the default name (the file stem) must match [a-z0-9_]+; rename the file or set `name`",
                )
        description = doc.get("description", "")

        solid = self.required(doc, "solid", "solid")
        size = self.required(solid, "size", "solid.size")
        for k, x in enumerate(size):
            self.positive(f"solid.size[{k}]", x)
        size = tuple(float(x) for x in size)
        min_wall = self.positive("solid.min_wall", solid.get("min_wall", DEFAULT_MIN_WALL))
        hole_specs = solid.get("holes", [])
        if len(hole_specs) > MAX_ITEMS:
            self.invalid("solid.holes", f"{len(hole_specs)} holes", f"at most {MAX_ITEMS} holes")
        holes: list[Hole] = []
        for i, spec in enumerate(hole_specs):
            hole = self.hole(i, spec)
            self.hole_geometry(i, hole, holes, size, min_wall)
            holes.append(hole)

        m = self.required(doc, "material", "material")
        young = self.positive("material.young", self.required(m, "young", "material.young"))
        poisson = self.finite("material.poisson", self.required(m, "poisson", "material.poisson"))
        if not (-1.0 < poisson < 0.5):
            self.invalid("material.poisson", format_float(poisson), "must lie in the open interval (-1, 0.5)")
        density = self.positive("material.density", m.get("density", DEFAULT_DENSITY))

        names = doc.get("support", {}).get("clamped", ["bottom"])
        if not names:
            self.invalid("support.clamped", "[]", "must name at least one face")
        clamped: list[str] = []
        for i, n in enumerate(names):
            field = f"support.clamped[{i}]"
            if n not in FACES:
                self.invalid(field, format_str(n), "must be one of bottom, top, x0, x1, y0, y1 (and not top)")
            if n == "top":
                self.invalid(field, format_str(n), "the top face carries the probe and cannot be clamped")
            if n in clamped:
                self.invalid(field, format_str(n), f"repeats support.clamped[{clamped.index(n)}]")
            clamped.append(n)

        p = self.required(doc, "probe", "probe")
        radius = self.positive("probe.radius", self.required(p, "radius", "probe.radius"))
        face_min = min(size[0], size[1])
        if 2.0 * radius > face_min:
            self.invalid(
                "probe.radius",
                format_float(radius),
                f"the footprint disc (diameter {format_derived(2.0 * radius)}) must fit on the top face: "
                f"2 r <= min(Lx, Ly) = {format_derived(face_min)}",
            )
        mass = self.positive("probe.mass", p.get("mass", DEFAULT_PROBE_MASS))

        r = self.required(doc, "render", "render")
        vertices = self.required(r, "vertices", "render.vertices")
        if not (MIN_RENDER_VERTICES <= vertices <= MAX_RENDER_VERTICES):
            self.invalid(
                "render.vertices", str(vertices), f"must lie in {MIN_RENDER_VERTICES} to {MAX_RENDER_VERTICES}"
            )

        rs = doc.get("reference", {})
        h_probe = self.positive("reference.h_probe", rs.get("h_probe", radius / 8.0))
        h_wall = self.positive("reference.h_wall", rs.get("h_wall", min_wall / 4.0))
        h_max = self.positive("reference.h_max", rs.get("h_max", min(size) / 10.0))
        grading = self.positive("reference.grading", rs.get("grading", 0.2))
        if grading > 1.0:
            self.invalid("reference.grading", format_float(grading), "must be at most 1")

        load_specs = self.required(doc, "loads", "loads")
        if not load_specs:
            self.invalid("loads", "[]", "must hold at least one load case")
        if len(load_specs) > MAX_ITEMS:
            self.invalid("loads", f"{len(load_specs)} load cases", f"at most {MAX_ITEMS} load cases")
        loads: list[Load] = []
        for i, spec in enumerate(load_specs):
            loads.append(self.load(i, spec, loads, size, radius))

        return Scene(
            name=name,
            description=description,
            solid=Solid(size=size, min_wall=min_wall, holes=tuple(holes)),
            material=Material(young=young, poisson=poisson, density=density),
            support=Support(clamped=tuple(clamped)),
            probe=Probe(radius=radius, mass=mass),
            render=Render(vertices=vertices),
            reference=ReferenceMeshing(h_probe=h_probe, h_wall=h_wall, h_max=h_max, grading=grading),
            loads=tuple(loads),
            path=self.path,
            sha256=sha256,
        )

    def hole(self, i: int, h: dict) -> Hole:
        at = f"solid.holes[{i}]."
        shape = self.required(h, "shape", at + "shape")
        if shape not in ("square", "round"):
            self.invalid(at + "shape", format_str(shape), 'must be "square" or "round"')
        if shape == "square" and "radius" in h:
            self.unknown(at + "radius", "a square hole takes `side`, not `radius`")
        if shape == "round" and "side" in h:
            self.unknown(at + "side", "a round hole takes `radius`, not `side`")
        center = self.required(h, "center", at + "center")
        for k, x in enumerate(center):
            self.finite(f"{at}center[{k}]", x)
        center = (float(center[0]), float(center[1]))
        if shape == "square":
            side = self.positive(at + "side", self.required(h, "side", at + "side"))
            return Hole("square", center, side=side)
        radius = self.positive(at + "radius", self.required(h, "radius", at + "radius"))
        return Hole("round", center, radius=radius)

    def hole_geometry(self, i: int, hole: Hole, earlier: list[Hole], size, min_wall: float) -> None:
        field = f"solid.holes[{i}]"
        e = hole.extent()
        lx, lz = size[0], size[2]
        extent = (
            f"extent x [{format_derived(e.x[0])}, {format_derived(e.x[1])}], "
            f"z [{format_derived(e.z[0])}, {format_derived(e.z[1])}]"
        )
        if e.x[1] <= 0.0 or e.x[0] >= lx or e.z[1] <= 0.0 or e.z[0] >= lz:
            self.invalid(
                field,
                hole.describe(),
                f"lies outside the box: its {extent} misses the cross-section "
                f"(0, {format_float(lx)}) x (0, {format_float(lz)})",
            )
        for face, gap in hole.face_gaps(size):
            if gap <= 0.0:
                self.invalid(field, hole.describe(), f"cuts the surface: its {extent} crosses the box face {face}")
        for face, gap in hole.face_gaps(size):
            if gap < min_wall:
                shown, short = _shown_wall(gap, min_wall)
                self.invalid(
                    field,
                    hole.describe(),
                    f"thin wall: {shown} m to the box face {face} is less than "
                    f"solid.min_wall = {format_float(min_wall)}{short}",
                )
        for k, other in enumerate(earlier):
            gap = hole.gap_to(other)
            if abs(gap) <= _touch_tolerance(hole, other):
                self.invalid(
                    field,
                    hole.describe(),
                    f"touches solid.holes[{k}] (tangent: the gap {format_derived(gap)} m is zero to "
                    f"within rounding); touching holes overlap",
                )
            if gap <= 0.0:
                self.invalid(field, hole.describe(), f"overlaps solid.holes[{k}] (gap {format_derived(gap)} m)")
            if gap < min_wall:
                shown, short = _shown_wall(gap, min_wall)
                self.invalid(
                    field,
                    hole.describe(),
                    f"thin wall: the gap {shown} m to solid.holes[{k}] is less than "
                    f"solid.min_wall = {format_float(min_wall)}{short}",
                )

    def load(self, i: int, l: dict, earlier: list[Load], size, radius: float) -> Load:
        at = f"loads[{i}]."
        name = self.required(l, "name", at + "name")
        self.name(at + "name", name)
        for j, e in enumerate(earlier):
            if e.name == name:
                self.invalid(at + "name", format_str(name), f"repeats loads[{j}].name; load names must be unique")
        kind = self.required(l, "kind", at + "kind")
        if kind not in ("force", "indent"):
            self.invalid(at + "kind", format_str(kind), 'must be "force" or "indent"')
        if kind == "force" and "depths" in l:
            self.unknown(at + "depths", "a force load takes `force`, not `depths`")
        if kind == "indent" and "force" in l:
            self.unknown(at + "force", "an indent load takes `depths`, not `force`")
        point = self.required(l, "point", at + "point")
        for k, x in enumerate(point):
            self.finite(f"{at}point[{k}]", x)
        point = (float(point[0]), float(point[1]))
        for k, (axis, length) in enumerate((("x", size[0]), ("y", size[1]))):
            x = point[k]
            field = f"{at}point[{k}]"
            if not (0.0 <= x <= length):
                self.invalid(
                    field, format_float(x), f"lies off the top face: need 0 <= {axis} <= L{axis} = {format_derived(length)}"
                )
            if x < radius or x > length - radius:
                self.invalid(
                    field,
                    format_float(x),
                    f"the footprint disc of radius probe.radius = {format_derived(radius)} must lie on the top face: "
                    f"need {format_derived(radius)} <= {axis} <= {format_derived(length - radius)}",
                )
        if kind == "force":
            force = self.required(l, "force", at + "force")
            for k, f in enumerate(force):
                self.finite(f"{at}force[{k}]", f)
            return Load(name, "force", point, force=tuple(float(f) for f in force))
        depths = self.required(l, "depths", at + "depths")
        if not depths:
            self.invalid(at + "depths", "[]", "must hold at least one depth")
        if len(depths) > MAX_ITEMS:
            self.invalid(at + "depths", f"{len(depths)} depths", f"at most {MAX_ITEMS} depths")
        for j, d in enumerate(depths):
            field = f"{at}depths[{j}]"
            d = self.positive(field, d)
            if j > 0 and d <= depths[j - 1]:
                self.invalid(
                    field,
                    format_float(d),
                    f"depths must be strictly increasing: {at}depths[{j - 1}] = {format_float(float(depths[j - 1]))}",
                )
            if d > radius:
                self.invalid(field, format_float(d), f"must be <= probe.radius = {format_derived(radius)}")
            if d >= size[2]:
                self.invalid(field, format_float(d), f"must be < Lz = {format_derived(size[2])}")
        return Load(name, "indent", point, depths=tuple(float(d) for d in depths))
