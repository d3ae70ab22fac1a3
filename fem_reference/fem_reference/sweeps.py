r"""Parameter sweeps: families of scene files that vary one thing at a time, for the failure maps
and curves of ``skelbench sweep``.

Every sweep is a folder ``sweeps/NAME/`` laid out like the repository's own suite, so that both
readers find its files without any new rule:

* ``sweeps/NAME/sweep.toml``: the manifest ``skelbench sweep`` reads (format
  ``skelbench-sweep`` version 1, below);
* ``sweeps/NAME/meshes/scenes/SCENE.toml``: the generated scene files (schema 1,
  ``meshes/scenes/SCHEMA.md``);
* ``sweeps/NAME/meshes/SCENE/``: their render meshes, references and volume meshes, written by
  ``python -m fem_reference run`` and ``volume`` exactly as for the default suite.

The sweeps (all on the default suite's rubber, E = 3 MPa, nu = 0.47 unless swept, a box of
100 x 60 x 60 mm, clamped at the bottom, indented by a rigid frictionless sphere of radius 5 mm
unless swept, at the depths 0.5 and 1 mm unless swept):

``contact_grid``
    One square hole (side 20 mm, centre (50, 30) mm in x-z, as ``one_square_hole``); the contact
    point on a 7 x 2 grid of the top face's quarter ``x <= Lx/2, y <= Ly/2`` (the scene is
    symmetric about both mid-planes): x = 6 (1 mm from the footprint touching the edge), 15,
    25, 35, 40 (above the hole's left wall), 45, 50 mm (above the hole's centre), y = 6 (near
    the front face) and 30 mm (the mid-plane). One scene, one indent load (1 mm) per grid
    point. Shown as a map.
``depth``
    The box without holes and a probe of radius 20 mm (so that the schema's ``d <= r`` allows
    30 % of the height), indented at the centre to 1 ... 18 mm = 30 % of H. The sweep
    parameter is the load step.
``wall``
    One round hole at the centre whose radius R grows from 6 to 27 mm, so that the top and
    bottom walls ``w = 30 mm - R`` thin from 24 to 3 mm. The paper's simple-hole condition
    under its literal curved-bar radius ``R_L = R - t > t`` (``t = w / 2``) holds for
    ``R > w``, i.e. for ``w < 15 mm``: thick walls around small holes break it.
``poisson``
    One square hole, nu = 0.30 ... 0.499.
``spacing``
    Two round holes of radius 14 mm (as ``two_round_holes``) at z = 30 mm whose centres are
    30 ... 64 mm apart (the wall between them 2 ... 36 mm), indented above the middle of that
    wall.
``render``
    One square hole, indented above the hole's left wall (as ``indent_edge``), render meshes of
    500 ... 8,000 vertices; the methods are also timed (their cost grows with the vertex count).

Manifest (``sweep.toml``)::

    format = "skelbench-sweep"
    version = 1
    name = "poisson"                 # the folder's name
    title = "Poisson's ratio"        # chart title
    parameter = "nu"                 # axis label ...
    unit = ""                        # ... and its unit ("" for a pure number)
    kind = "curve"                   # "curve": error against the parameter; "map": over (x, y)
    log_x = false
    timing = false                   # time the methods' updates too (else accuracy only)
    description = "..."
    marks = [[15.0, "simple-hole limit (literal)"]]   # vertical lines on the curve (optional)

    [[points]]                       # one per sweep point, in order
    scene = "nu_0p300"               # scene file meshes/scenes/SCENE.toml
    load = "indent"                  # load case
    step = 1                         # load step (0-based) the point's figures are taken from
    value = 0.3                      # the parameter (curve); a map gives x = ..., y = ... (m)

Commands (from the repository root)::

    python -m fem_reference.sweeps generate          # write every sweep's manifest and scenes
    python -m fem_reference.sweeps references [NAME ...]   # their references and volume meshes
    python -m fem_reference.sweeps status [NAME ...]       # every point's reference: its case, fresh
    skelbench sweep                                  # run the methods, write reports/sweeps/
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

#: The volume meshes the sweeps' baselines read (m): those of the default configurations of
#: ``green`` (p1-h10mm, p1-h7mm, p1-h5mm) and ``mass-spring`` (h10mm, h7mm). The default suite's
#: h3.5mm mesh, read only by configurations a run does not select by default, is left out to
#: keep the committed files small.
VOLUME_SIZES = (0.010, 0.007, 0.005)

#: Indentation depths of every sweep point but the depth sweep's and the contact grid's (m).
DEPTHS = (0.0005, 0.001)

#: The contact grid's one depth (m): its points off the mid-plane y = Ly/2 have no mirror
#: symmetry, so their references solve the whole solid (about twice the DOFs of a half model,
#: the costliest references of the sweeps); one depth keeps the contact zone's finest elements at a1/10, not a0/10.
GRID_DEPTHS = (0.001,)

SIZE = (0.10, 0.06, 0.06)


@dataclass
class Hole:
    shape: str
    center: tuple[float, float]
    size: float  # side (square) or radius (round), m

    def toml(self) -> str:
        key = "side" if self.shape == "square" else "radius"
        return (f'[[solid.holes]]\nshape = "{self.shape}"\n'
                f"center = [{_f(self.center[0])}, {_f(self.center[1])}]\n{key} = {_f(self.size)}\n")


@dataclass
class Point:
    scene: str
    load: str
    step: int
    value: float | None = None
    x: float | None = None
    y: float | None = None


@dataclass
class SceneSpec:
    name: str
    description: str
    holes: list[Hole]
    min_wall: float
    loads: list[tuple[str, tuple[float, float], tuple[float, ...]]]  # (name, (x, y), depths)
    poisson: float = 0.47
    radius: float = 0.005
    vertices: int = 1600

    def toml(self) -> str:
        out = [
            "# Generated by python -m fem_reference.sweeps generate; edit the sweep there, not here.",
            "schema = 1",
            f'name = "{self.name}"',
            f'description = "{self.description}"',
            "",
            "[solid]",
            f"size = [{', '.join(_f(v) for v in SIZE)}]",
            f"min_wall = {_f(self.min_wall)}",
            "",
        ]
        for h in self.holes:
            out.append(h.toml())
        out += [
            "[material]",
            "young = 3.0e6",
            f"poisson = {_f(self.poisson)}",
            "",
            "[probe]",
            f"radius = {_f(self.radius)}",
            "",
            "[render]",
            f"vertices = {self.vertices}",
            "",
        ]
        for name, (x, y), depths in self.loads:
            out += [
                "[[loads]]",
                f'name = "{name}"',
                'kind = "indent"',
                f"point = [{_f(x)}, {_f(y)}]",
                f"depths = [{', '.join(_f(d) for d in depths)}]",
                "",
            ]
        return "\n".join(out)


@dataclass
class Sweep:
    name: str
    title: str
    parameter: str
    unit: str
    kind: str
    description: str
    scenes: list[SceneSpec]
    points: list[Point]
    log_x: bool = False
    timing: bool = False
    marks: list[tuple[float, str]] = field(default_factory=list)

    def manifest(self) -> str:
        out = [
            "# Generated by python -m fem_reference.sweeps generate; read by skelbench sweep.",
            'format = "skelbench-sweep"',
            "version = 1",
            f'name = "{self.name}"',
            f'title = "{self.title}"',
            f'parameter = "{self.parameter}"',
            f'unit = "{self.unit}"',
            f'kind = "{self.kind}"',
            f"log_x = {'true' if self.log_x else 'false'}",
            f"timing = {'true' if self.timing else 'false'}",
            f'description = "{self.description}"',
        ]
        if self.marks:
            out.append("marks = [" + ", ".join(f'[{_f(v)}, "{t}"]' for v, t in self.marks) + "]")
        out.append("")
        for p in self.points:
            out += ["[[points]]", f'scene = "{p.scene}"', f'load = "{p.load}"', f"step = {p.step}"]
            if p.value is not None:
                out.append(f"value = {_f(p.value)}")
            if p.x is not None:
                out += [f"x = {_f(p.x)}", f"y = {_f(p.y)}"]
            out.append("")
        return "\n".join(out)


def _f(v: float) -> str:
    """A float as the shortest TOML text that reads back to it."""
    r = repr(float(v))
    return r if ("." in r or "e" in r) else r + ".0"


def _declared(w: float) -> float:
    """The ``min_wall`` declared for a thinnest wall ``w`` (m): 0.01 mm less, so that rounding in
    the readers' wall arithmetic cannot make the wall thinner than declared."""
    return float(f"{w - 1e-5:.6g}")


def _tag(v: float, digits: int = 3) -> str:
    """``0.495`` -> ``0p495``: a value as a name part."""
    return f"{v:.{digits}f}".replace(".", "p")


SQUARE = Hole("square", (0.05, 0.03), 0.02)
CENTRE = (0.05, 0.03)
EDGE = (0.04, 0.03)


def contact_grid() -> Sweep:
    xs = (0.006, 0.015, 0.025, 0.035, 0.040, 0.045, 0.050)
    ys = (0.006, 0.030)
    loads, points = [], []
    for y in ys:
        for x in xs:
            name = f"indent_x{round(x * 1e3):03d}_y{round(y * 1e3):03d}"
            loads.append((name, (x, y), GRID_DEPTHS))
            points.append(Point("grid", name, len(GRID_DEPTHS) - 1, x=x, y=y))
    scene = SceneSpec("grid", "One square hole (as one_square_hole); indent points on a 7 x 2 grid "
                      "of the top face's quarter x <= 50 mm, y <= 30 mm", [SQUARE], 0.01, loads)
    return Sweep("contact_grid", "Contact point over the top face", "contact point", "mm", "map",
                 "Indentation to 1 mm at each point of a 7 x 2 grid over a quarter of the top face of "
                 "one_square_hole (symmetric about both mid-planes); the hole spans x = 40-60 mm "
                 "and z = 20-40 mm.", [scene], points)


def depth() -> Sweep:
    depths = (0.001, 0.002, 0.004, 0.006, 0.009, 0.012, 0.015, 0.018)
    scene = SceneSpec("box_r20", "Box without holes, probe radius 20 mm, indented at the centre "
                      "to 30 % of the height", [], 0.001, [("indent", CENTRE, depths)], radius=0.02)
    points = [Point("box_r20", "indent", i, value=d * 1e3) for i, d in enumerate(depths)]
    return Sweep("depth", "Penetration depth", "depth", "mm", "curve",
                 "Box without holes (H = 60 mm), rigid sphere of radius 20 mm pushed to 1-18 mm "
                 "(30 % of H) at the centre. The reference is linear elasticity with the "
                 "linearised frictionless contact; reports/large_deformation/ gives where it "
                 "leaves a neo-Hookean solid.", [scene], points,
                 marks=[(6.0, "10 % of H")])


def wall() -> Sweep:
    scenes, points = [], []
    for r_mm in (6, 10, 14, 16, 20, 24, 27):
        r = r_mm * 1e-3
        w = 0.03 - r
        name = f"wall_{round(w * 1e3):02d}mm"
        scenes.append(SceneSpec(name, f"One round hole of radius {r_mm} mm at the centre: top and "
                                f"bottom walls {round(w * 1e3)} mm", [Hole("round", (0.05, 0.03), r)],
                                _declared(w), [("indent", CENTRE, DEPTHS)]))
        points.append(Point(name, "indent", len(DEPTHS) - 1, value=round(w * 1e3, 6)))
    return Sweep("wall", "Wall thickness above a round hole", "thinnest wall w", "mm", "curve",
                 "One round hole of radius R = 30 mm - w at the centre of the box, indented "
                 "above it. The paper's simple-hole condition with its literal curved-bar radius "
                 "R_L = R - t > t (t = w/2) holds for R > w, that is w < 15 mm; frame/paper "
                 "refuses the thicker walls.", scenes, points,
                 marks=[(15.0, "simple-hole limit (literal R_L)")])


def poisson() -> Sweep:
    scenes, points = [], []
    for nu in (0.30, 0.40, 0.45, 0.47, 0.49, 0.495, 0.499):
        name = f"nu_{_tag(nu)}"
        scenes.append(SceneSpec(name, f"One square hole (as one_square_hole), nu = {nu}",
                                [SQUARE], 0.01, [("indent", CENTRE, DEPTHS)], poisson=nu))
        points.append(Point(name, "indent", len(DEPTHS) - 1, value=nu))
    return Sweep("poisson", "Poisson's ratio", "nu", "", "curve",
                 "one_square_hole indented above the hole's centre, nu from 0.3 to 0.499 "
                 "(E = 3 MPa throughout). The reference is quadratic (P2); "
                 "reports/locking/ shows P2 free of locking to nu = 0.499 where P1 is not.",
                 scenes, points)


def spacing() -> Sweep:
    scenes, points = [], []
    R = 0.014
    for s_mm in (30, 34, 40, 48, 56, 64):
        s = s_mm * 1e-3
        gap = s - 2 * R
        side = 0.05 - s / 2 - R
        w = min(gap, side, 0.03 - R)
        name = f"spacing_{s_mm:02d}mm"
        holes = [Hole("round", (0.05 - s / 2, 0.03), R), Hole("round", (0.05 + s / 2, 0.03), R)]
        scenes.append(SceneSpec(name, f"Two round holes of radius 14 mm, centres {s_mm} mm apart "
                                f"(wall between them {round(gap * 1e3)} mm)", holes,
                                _declared(w), [("indent", CENTRE, DEPTHS)]))
        points.append(Point(name, "indent", len(DEPTHS) - 1, value=round(gap * 1e3, 6)))
    return Sweep("spacing", "Spacing of two holes", "wall between the holes", "mm", "curve",
                 "Two round holes of radius 14 mm at z = 30 mm (as two_round_holes), centres "
                 "30-64 mm apart, indented above the middle of the wall between them.",
                 scenes, points)


def render() -> Sweep:
    scenes, points = [], []
    for n in (500, 1000, 2000, 4000, 8000):
        name = f"render_{n:04d}"
        scenes.append(SceneSpec(name, f"One square hole (as one_square_hole), {n} render vertices",
                                [SQUARE], 0.01, [("indent", EDGE, DEPTHS)], vertices=n))
        points.append(Point(name, "indent", len(DEPTHS) - 1, value=float(n)))
    return Sweep("render", "Render-mesh resolution", "render vertices (target)", "", "curve",
                 "one_square_hole indented above the hole's left wall (as indent_edge) with "
                 "render meshes of 500-8,000 vertices; the methods' update cost is timed too.",
                 scenes, points, log_x=True, timing=True)


SWEEPS = {s.__name__: s for s in (contact_grid, depth, wall, poisson, spacing, render)}


def generate(root: Path, names=None) -> list[Path]:
    """Write the manifest and scene files of the sweeps ``names`` (default: all) under
    ``root/sweeps``; return the scene files written. Files whose text is unchanged are left
    alone, so that their references stay fresh."""
    written = []
    for key, make in SWEEPS.items():
        sweep = make()
        if names and sweep.name not in names:
            continue
        base = root / "sweeps" / sweep.name
        (base / "meshes" / "scenes").mkdir(parents=True, exist_ok=True)
        _write_if_changed(base / "sweep.toml", sweep.manifest())
        keep = set()
        for sc in sweep.scenes:
            path = base / "meshes" / "scenes" / f"{sc.name}.toml"
            _write_if_changed(path, sc.toml())
            keep.add(path.name)
            written.append(path)
        for old in (base / "meshes" / "scenes").glob("*.toml"):
            if old.name not in keep:
                old.unlink()
    return written


def _write_if_changed(path: Path, text: str):
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def sweep_names() -> list[str]:
    return [make().name for make in SWEEPS.values()]


def check_points(root: Path, names=None) -> int:
    """Check every point of the sweeps ``names`` (default: all) under ``root/sweeps``: its scene
    file validates, its load case exists, its reference is that load case's (scene, load, point
    and depths as the reference records them, ``identity.check_reference``), fresh, and has the
    point's step; a map point's ``x``, ``y`` (m) are its load's point. One line per point on
    stdout (fresh, stale, missing); a point or file that names another case is one line on
    stderr. Exit status 2 if any point names another case or a file cannot be read, else 1 if
    any reference is stale or missing, else 0."""
    import tomllib

    from .cli import _current_render, _reference_state
    from .reference.identity import IdentityError, show
    from .scene import SceneError, load_scene

    bad = broken = 0
    for name in names or sweep_names():
        base = root / "sweeps" / name
        manifest = base / "sweep.toml"
        try:
            doc = tomllib.loads(manifest.read_text(encoding="utf-8"))
            points = doc["points"]
            kind = doc["kind"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(f"error: {manifest}: not a readable sweep manifest ({type(e).__name__}: {e})", file=sys.stderr)
            broken += 1
            continue
        if doc.get("name") != name:
            print(f"error: {manifest}: name: expected {show(name)}, found {show(doc.get('name'))}; "
                  f"this manifest belongs to another sweep", file=sys.stderr)
            broken += 1
            continue
        scenes, renders = {}, {}
        for i, pt in enumerate(points):
            where = f"{manifest}: points[{i}]"
            try:
                sname, lname, step = pt["scene"], pt["load"], pt["step"]
                if sname not in scenes:
                    scenes[sname] = load_scene(base / "meshes" / "scenes" / f"{sname}.toml")
                    renders[sname] = _current_render(scenes[sname], base)
                scene = scenes[sname]
                if lname not in [l.name for l in scene.loads]:
                    raise IdentityError(manifest, f"points[{i}].load", f"a load case of scene {sname}",
                                        lname)
                load = scene.load(lname)
                if kind == "map" and (pt.get("x"), pt.get("y")) != tuple(load.point):
                    raise IdentityError(manifest, f"points[{i}].x, y", list(load.point),
                                        [pt.get("x"), pt.get("y")], f"the point of load case {lname}")
                state, ref = _reference_state(scene, load, base, renders[sname])
                if state == "fresh" and not (isinstance(step, int) and 0 <= step < len(ref["steps"])):
                    raise IdentityError(manifest, f"points[{i}].step", f"0 to {len(ref['steps']) - 1}",
                                        step, f"the steps of the reference of {sname}/{lname}")
            except (SceneError, IdentityError, ValueError) as e:
                print(f"error: {e}", file=sys.stderr)
                broken += 1
                continue
            except (KeyError, TypeError) as e:
                print(f"error: {where}: not a readable sweep point ({type(e).__name__}: {e})", file=sys.stderr)
                broken += 1
                continue
            if state != "fresh":
                bad += 1
            print(f"{name}/points[{i}] {sname}/{lname} step {step}: {state}")
    return 2 if broken else 1 if bad else 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m fem_reference.sweeps",
                                description="Generate parameter sweeps and their references")
    sub = p.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("generate", help="write sweeps/NAME/sweep.toml and the scene files")
    g.add_argument("names", nargs="*", help=f"sweeps (default all: {', '.join(sweep_names())})")
    g.add_argument("--root", default=".", help="repository root (default .)")
    r = sub.add_parser("references", help="generate, then compute the references (python -m "
                       "fem_reference run) and volume meshes of the sweeps")
    r.add_argument("names", nargs="*", help="sweeps (default all)")
    r.add_argument("--root", default=".", help="repository root (default .)")
    r.add_argument("--jobs", type=int, default=0, help="parallel jobs (default: number of cores)")
    r.add_argument("--scheduler", help="a Dask scheduler (as for python -m fem_reference run)")
    st = sub.add_parser("status", help="check every sweep point's reference: the point's case "
                        "(scene, load, step), fresh; exit 2 for a file or point of another case")
    st.add_argument("names", nargs="*", help="sweeps (default all)")
    st.add_argument("--root", default=".", help="repository root (default .)")
    a = p.parse_args(argv)
    unknown = set(a.names) - set(sweep_names())
    if unknown:
        print(f"error: no such sweep: {', '.join(sorted(unknown))} (there are: "
              f"{', '.join(sweep_names())})", file=sys.stderr)
        return 2
    root = Path(a.root).resolve()
    if a.cmd == "status":
        return check_points(root, a.names or None)
    paths = generate(root, a.names or None)
    if a.cmd == "generate":
        for path in paths:
            print(path.relative_to(root))
        return 0
    status = 0
    for name in a.names or sweep_names():
        scenes = sorted(str(q) for q in (root / "sweeps" / name / "meshes" / "scenes").glob("*.toml"))
        run = [sys.executable, "-m", "fem_reference", "run", *scenes, "--no-vtu"]
        if a.jobs:
            run += ["--jobs", str(a.jobs)]
        if a.scheduler:
            run += ["--scheduler", a.scheduler]
        print(f"== {name}: {' '.join(run[1:])}", file=sys.stderr, flush=True)
        rc = subprocess.call(run)
        vol = [sys.executable, "-m", "fem_reference", "volume", *scenes]
        for h in VOLUME_SIZES:
            vol += ["--size", repr(h)]
        rc2 = subprocess.call(vol)
        status = max(status, rc, rc2)
    return status


if __name__ == "__main__":
    raise SystemExit(main())
