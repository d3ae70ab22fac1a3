"""The VTU and PVD files of `skelbench deform` and `skelbench export`, read back with meshio.

Every value written must equal its source exactly (0 ulp: the arrays are binary Float64):
- `deform`: per step, the points and triangles equal the render mesh JSON, `surface_id` its
  `triangle_surface`, `displacement` the step's displacements in the JSON `deform` writes beside
  it, `reference_displacement` the reference JSON's, `error` their difference; the field data
  name the scene, load, method and units and hold the step, the depth (m) or the applied force
  (N) and the force (N); the `.pvd` lists the step files in order with timestep = step index;
- `export --render-mesh`: points, triangles, `surface_id`, `surface_names`;
- `export --volume h10mm`: the tetrahedra, then the boundary triangles of each surface in the
  order of `surface_names`, `surface_id` -1 on tetrahedra.
"""

from __future__ import annotations

import json
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

meshio = pytest.importorskip("meshio")

REPO = Path(__file__).resolve().parents[1]
SCENE = "box"
MESH = json.loads((REPO / "meshes" / SCENE / "render_mesh.json").read_text())


def text(field) -> str:
    """A text field-data entry: the UTF-8 bytes of the text as UInt8."""
    a = np.asarray(field)
    assert a.dtype == np.uint8, a.dtype
    return a.tobytes().decode()


def run(skelbench: Path, *args: str) -> None:
    done = subprocess.run([str(skelbench), *args], cwd=REPO, capture_output=True, text=True, timeout=1200)
    assert done.returncode == 0, f"skelbench {' '.join(args)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"


def exactly(a, b, what: str) -> None:
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, f"{what}: shape {a.shape} != {b.shape}"
    diff = int(np.count_nonzero(a != b))
    print(f"{what}: {a.size} values, {diff} differ")
    assert diff == 0, f"{what}: {diff} of {a.size} values differ"


@pytest.mark.parametrize("load,method", [("indent_edge", "frame/corrected"), ("force_center", "zero")])
def test_deform_writes_one_vtu_per_step_and_a_pvd(skelbench, tmp_path, load, method):
    run(skelbench, "deform", SCENE, "--load", load, "--method", method, "--out", str(tmp_path))
    label = method if "/" in method else f"{method}/field"
    stem = f"{SCENE}-{load}-{label.replace('/', '-')}"
    doc = json.loads((tmp_path / f"{stem}.json").read_text())
    assert (doc["format"], doc["version"]) == ("skelbench-displacements", 2)
    reference = json.loads((REPO / "meshes" / SCENE / "reference" / f"{load}.json").read_text())
    scene_load = reference["load"]
    pvd = ET.parse(tmp_path / f"{stem}.pvd").getroot()
    assert pvd.get("type") == "Collection"
    datasets = pvd.find("Collection").findall("DataSet")
    steps = doc["steps"]
    assert [d.get("file") for d in datasets] == [f"{stem}-step{s['step']}.vtu" for s in steps]
    assert [float(d.get("timestep")) for d in datasets] == [float(s["step"]) for s in steps]
    for s, ds in zip(steps, datasets):
        m = meshio.read(tmp_path / ds.get("file"))
        exactly(m.points, MESH["vertices"], f"step {s['step']} points")
        assert [c.type for c in m.cells] == ["triangle"]
        exactly(m.cells[0].data, MESH["triangles"], f"step {s['step']} triangles")
        exactly(m.cell_data["surface_id"][0], MESH["triangle_surface"], f"step {s['step']} surface_id")
        assert text(m.field_data["surface_names"]).split("\n") == MESH["surfaces"]
        u = np.asarray(s["displacement"])
        exactly(m.point_data["displacement"], u, f"step {s['step']} displacement")
        ref = np.asarray(reference["steps"][s["step"]]["displacement"])
        exactly(m.point_data["reference_displacement"], ref, f"step {s['step']} reference_displacement")
        exactly(m.point_data["error"], u - ref, f"step {s['step']} error")
        exactly(m.point_data["error_norm"], np.linalg.norm(u - ref, axis=1), f"step {s['step']} error_norm")
        f = m.field_data
        assert (text(f["scene"]), text(f["load"]), text(f["method"])) == (SCENE, load, label)
        assert "m" in text(f["units"]) and "N" in text(f["units"])
        assert int(np.asarray(f["step"]).ravel()[0]) == s["step"]
        exactly(np.asarray(f["force_n"]).ravel(), s["force"], f"step {s['step']} force_n")
        exactly(np.asarray(f["reference_force_n"]).ravel(), reference["steps"][s["step"]]["force"], "reference_force_n")
        if scene_load["kind"] == "indent":
            assert float(np.asarray(f["depth_m"]).ravel()[0]) == s["depth"] == reference["steps"][s["step"]]["depth"]
            assert "applied_force_n" not in f
        else:
            exactly(np.asarray(f["applied_force_n"]).ravel(), scene_load["force"], "applied_force_n")
            assert "depth_m" not in f


def test_export_render_mesh(skelbench, tmp_path):
    out = tmp_path / "render.vtu"
    run(skelbench, "export", SCENE, "--render-mesh", str(out))
    m = meshio.read(out)
    exactly(m.points, MESH["vertices"], "points")
    assert [c.type for c in m.cells] == ["triangle"]
    exactly(m.cells[0].data, MESH["triangles"], "triangles")
    exactly(m.cell_data["surface_id"][0], MESH["triangle_surface"], "surface_id")
    assert text(m.field_data["surface_names"]).split("\n") == MESH["surfaces"]
    assert text(m.field_data["scene"]) == SCENE


def test_export_volume_mesh(skelbench, tmp_path):
    out = tmp_path / "h10mm.vtu"
    run(skelbench, "export", SCENE, "--volume", "h10mm", str(out))
    vol = json.loads((REPO / "meshes" / SCENE / "volume" / "h10mm.json").read_text())
    m = meshio.read(out)
    exactly(m.points, vol["nodes"], "nodes")
    assert [c.type for c in m.cells] == ["tetra", "triangle"]
    exactly(m.cells[0].data, vol["tetrahedra"], "tetrahedra")
    names = text(m.field_data["surface_names"]).split("\n")
    assert names == sorted(vol["surfaces"])
    exactly(m.cells[1].data, [t for n in names for t in vol["surfaces"][n]], "boundary triangles")
    exactly(m.cell_data["surface_id"][0], [-1] * len(vol["tetrahedra"]), "surface_id of the tetrahedra")
    exactly(m.cell_data["surface_id"][1], [k for k, n in enumerate(names) for _ in vol["surfaces"][n]], "surface_id of the triangles")
    assert float(np.asarray(m.field_data["element_size_m"]).ravel()[0]) == vol["size"]
