"""End-to-end run of the reference pipeline on a tiny scene: files in the documented format,
resumption from cached levels, staleness, and the committed default references."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pytest

from fem_reference import inputs
from fem_reference.cli import main
from fem_reference.reference.pipeline import FORMAT_VERSION, LEVELS, cache_path
from fem_reference.scene import load_scene

REPO = Path(__file__).resolve().parents[2]

#: A small coarse block with one round hole, shared with test_core.py.
TINY = (REPO / "tests" / "fixtures" / "good_scenes" / "tiny.toml").read_text()


@pytest.fixture(scope="module")
def tiny_run(tiny_scene_path):
    status = main(["run", str(tiny_scene_path), "--jobs", "2"])
    return tiny_scene_path.parents[2], tiny_scene_path, status


def test_run_writes_the_documented_files(tiny_run):
    root, scene_path, status = tiny_run
    assert status == 0
    scene = load_scene(scene_path)
    rm_path = root / "meshes" / "tiny" / "render_mesh.json"
    rm = json.loads(rm_path.read_text())
    assert rm["format"] == "skelbench-render-mesh" and rm["version"] == FORMAT_VERSION
    assert rm["scene"]["inputs"] == inputs.record(scene, inputs.RENDER_MESH_INPUTS)
    nv = len(rm["vertices"])
    for name, nsteps in (("press", 1), ("poke", 2)):
        doc = json.loads((root / "meshes" / "tiny" / "reference" / f"{name}.json").read_text())
        assert doc["format"] == "skelbench-reference" and doc["version"] == FORMAT_VERSION
        assert doc["scene"]["inputs"] == inputs.record(scene, inputs.REFERENCE_INPUTS, scene.load(name))
        assert doc["render_mesh"]["sha256"] == hashlib.sha256(rm_path.read_bytes()).hexdigest()
        assert len(doc["steps"]) == nsteps
        assert len(doc["error_estimate"]["levels"]) == len(LEVELS)
        for step, est in zip(doc["steps"], doc["error_estimate"]["steps"]):
            u = np.array(step["displacement"])
            assert u.shape == (nv, 3) and np.all(np.isfinite(u))
            assert step["peak_displacement"] == pytest.approx(np.linalg.norm(u, axis=1).max())
            assert est["displacement_max"] >= 0
        # the full solid's solution, one VTU per step in a ParaView collection (reference/vtk_output.py)
        ref = root / "meshes" / "tiny" / "reference"
        assert (ref / f"{name}.pvd").exists()
        assert [(ref / f"{name}-step{k}.vtu").exists() for k in range(nsteps)] == [True] * nsteps
        prov = doc["provenance"]
        assert prov["element_order"] == 2 and prov["dofs"] > 0 and prov["gmsh"]
    press = json.loads((root / "meshes" / "tiny" / "reference" / "press.json").read_text())
    assert press["steps"][0]["force"] == [0.0, 0.0, -0.5]
    poke = json.loads((root / "meshes" / "tiny" / "reference" / "poke.json").read_text())
    f = [s["force"][2] for s in poke["steps"]]
    # a deeper indentation needs more force; Hertz-like growth between d and 2d: 2^1.5 ~ 2.8
    assert 0 < f[0] < f[1] and 2.0 < f[1] / f[0] < 3.5
    # the probe pushes the top surface down by the depth under its axis
    u = np.array(poke["steps"][1]["displacement"])
    V = np.array(rm["vertices"])
    centre = np.argmin(np.linalg.norm(V - [0.02, 0.01, 0.03], axis=1))
    if np.linalg.norm(V[centre] - [0.02, 0.01, 0.03]) < 1e-4:
        assert u[centre, 2] == pytest.approx(-0.0004, rel=0.02)


def test_mirrored_half_model_gives_a_symmetric_field(tiny_run):
    """The load lies on y = Ly/2: vertices mirrored about that plane have mirrored displacements."""
    root, _, _ = tiny_run
    rm = json.loads((root / "meshes" / "tiny" / "render_mesh.json").read_text())
    V = np.array(rm["vertices"])
    u = np.array(json.loads((root / "meshes" / "tiny" / "reference" / "press.json").read_text())
                 ["steps"][0]["displacement"])
    mirror = V.copy()
    mirror[:, 1] = 0.02 - mirror[:, 1]
    d = np.linalg.norm(V[None, :, :] - mirror[:, None, :], axis=2)
    j = d.argmin(axis=1)
    pairs = d[np.arange(len(V)), j] < 1e-12
    assert pairs.sum() > 0.5 * len(V)  # gmsh meshes the y0/y1 faces alike
    flipped = u[j[pairs]] * [1, -1, 1]
    assert np.abs(u[pairs] - flipped).max() <= 1e-9 * np.abs(u).max()


def test_rerun_resumes_from_the_cache(tiny_run):
    root, scene_path, _ = tiny_run
    scene = load_scene(scene_path)
    files = [cache_path(scene, l, h, root) for l in scene.loads for h in LEVELS]
    before = [p.stat().st_mtime_ns for p in files]
    # remove one level as if the run had been killed before it finished (so before the load
    # case's reference was written: a fresh reference is kept without reading its levels)
    files[0].unlink()
    (root / "meshes" / "tiny" / "reference" / f"{scene.loads[0].name}.json").unlink()
    assert main(["run", str(scene_path), "--jobs", "1", "--no-vtu"]) == 0
    after = [p.stat().st_mtime_ns for p in files]
    assert files[0].exists()
    assert before[1:] == after[1:]


def test_a_level_probed_on_another_render_mesh_is_recomputed(tiny_run, tmp_path):
    """Every cached level records the render mesh it was probed on; after the render mesh
    changes under the same scene file (a worker left from a killed run, another gmsh), a
    rerun recomputes those levels instead of combining levels probed on different vertices,
    and a level that does not say which mesh it used but has the wrong vertex count is refused
    by name when the levels are combined."""
    import shutil

    from fem_reference.reference.pipeline import cached_render_sha, combine, read_render_mesh

    src, scene_path, _ = tiny_run
    root = tmp_path / "root"
    shutil.copytree(src, root)
    scene_path = root / "meshes" / "scenes" / "tiny.toml"
    scene = load_scene(scene_path)
    load = scene.loads[0]
    files = [cache_path(scene, load, h, root) for h in LEVELS]
    render = root / "meshes" / "tiny" / "render_mesh.json"
    sha = read_render_mesh(render)["_sha256"]
    assert all(cached_render_sha(p) == sha for p in files)
    # the same mesh, written again with other bytes: another hash
    render.write_text(json.dumps(json.loads(render.read_text())))
    new_sha = read_render_mesh(render)["_sha256"]
    assert new_sha != sha
    before = [p.stat().st_mtime_ns for p in files]
    assert main(["run", str(scene_path), "--jobs", "1", "--no-vtu", "--load", load.name]) == 0
    assert all(cached_render_sha(p) == new_sha for p in files)
    assert all(p.stat().st_mtime_ns != t for p, t in zip(files, before)), "every level recomputed"
    # a level with one vertex too few and no recorded mesh: combine names it
    z = dict(np.load(files[0], allow_pickle=False))
    meta = json.loads(str(z["meta"]))
    meta.pop("render_sha256")
    z["meta"] = json.dumps(meta)
    z["displacements"] = z["displacements"][:, :-1]
    np.savez(files[0], **z)
    with pytest.raises(RuntimeError, match=files[0].name + " was probed on another render mesh"):
        combine(scene, load, files, root)


def test_status_reports_a_stale_result(tiny_run, tmp_path, capsys):
    root, scene_path, _ = tiny_run
    assert main(["status", str(scene_path)]) == 0
    original = scene_path.read_text()
    try:
        scene_path.write_text(original.replace("young = 3.0e6", "young = 3.1e6"))
        capsys.readouterr()
        assert main(["status", str(scene_path)]) == 1
        out = capsys.readouterr().out
        assert "stale" in out and "python -m fem_reference run meshes/scenes/tiny.toml" in out
    finally:
        scene_path.write_text(original)


def test_unknown_load_name_is_refused(tiny_run, capsys):
    _, scene_path, _ = tiny_run
    capsys.readouterr()
    assert main(["run", str(scene_path), "--load", "nope"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--load nope" in err[0]


def test_bad_scene_is_refused_with_exit_2(tmp_path, capsys):
    bad = REPO / "tests" / "fixtures" / "bad_scenes" / "poisson_half.toml"
    if not bad.exists():
        bad = sorted((REPO / "tests" / "fixtures" / "bad_scenes").glob("*.toml"))[0]
    assert main(["run", str(bad), "--root", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ")
    assert not any(tmp_path.iterdir())


def test_committed_references_are_fresh_and_bounded():
    """Every committed default reference matches its scene file and render mesh, and its
    estimated error in the RMS norm over the render vertices is below 1% of its peak
    displacement. The max-norm and force estimates are printed (the project's target for them
    is also 1%; fem_reference/README.md and the top-level README list which cases meet it)."""
    from fem_reference.reference.identity import check_reference
    from fem_reference.reference.pipeline import read_render_mesh

    scenes = sorted((REPO / "meshes" / "scenes").glob("*.toml"))
    assert scenes
    for sp in scenes:
        scene = load_scene(sp)
        rm_path = REPO / "meshes" / scene.name / "render_mesh.json"
        rm_hash = hashlib.sha256(rm_path.read_bytes()).hexdigest()
        render = read_render_mesh(rm_path, scene)
        for load in scene.loads:
            doc = json.loads((REPO / "meshes" / scene.name / "reference" / f"{load.name}.json").read_text())
            p = REPO / "meshes" / scene.name / "reference" / f"{load.name}.json"
            assert check_reference(doc, p, scene, load, REPO, render) is None, f"{scene.name}/{load.name} is stale"
            assert doc["render_mesh"]["sha256"] == rm_hash
            for step, est in zip(doc["steps"], doc["error_estimate"]["steps"]):
                f = "" if est["force_rel"] is None else f", force {100 * est['force_rel']:.2f}%"
                print(f"{scene.name}/{load.name} depth={step['depth']}: estimated error "
                      f"{100 * est['displacement_rel']:.2f}% of peak (max), "
                      f"{100 * est['displacement_rms_rel']:.3f}% (RMS){f}")
                assert 0.0 <= est["displacement_rms_rel"] < 0.01
                assert 0.0 <= est["displacement_rel"] and math.isfinite(est["displacement_rel"])


# -- staleness by input: each result depends on some sections of the scene only (issue 17) ----

def _state(root: Path) -> dict:
    """Bytes and modification time of every result file under ``root/meshes/tiny``."""
    return {p.relative_to(root): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted((root / "meshes" / "tiny").rglob("*.json"))}


def test_a_material_change_recomputes_the_references_and_keeps_the_meshes(tiny_run, tmp_path, capsys):
    """After only ``material.young`` changes, ``run`` keeps the render mesh and the volume mesh
    (bytes and modification times unchanged) and recomputes both references, whose recorded
    ``material`` is the new one. Linear elasticity on the same mesh: the force load's
    displacements scale by E_old/E_new and the indentation forces by E_new/E_old (bound 1e-6
    relative, the solver's tolerance and the files' 10 significant digits)."""
    root, scene_path = _copy_run(tiny_run, tmp_path)
    assert main(["volume", str(scene_path), "--size", "0.01"]) == 0
    before = _state(root)
    render = Path("meshes/tiny/render_mesh.json")
    volume = Path("meshes/tiny/volume/h10mm.json")
    assert render in before and volume in before
    scene_path.write_text(TINY.replace("young = 3.0e6", "young = 3.6e6"))
    capsys.readouterr()
    assert main(["status", str(scene_path)]) == 1
    out = capsys.readouterr().out
    for name in ("press", "poke"):
        assert f"tiny/{name}: stale: material changed (young: 3000000.0 -> 3600000.0) since it was computed" in out, out
    assert "tiny/volume/h10mm.json: fresh" in out
    assert main(["run", str(scene_path), "--jobs", "2", "--no-vtu"]) == 0
    assert main(["volume", str(scene_path), "--size", "0.01"]) == 0
    assert "1 volume meshes fresh, kept" in capsys.readouterr().out
    after = _state(root)
    assert after[render] == before[render], "the render mesh was rewritten"
    assert after[volume] == before[volume], "the volume mesh was rewritten"
    ratio = 3.0e6 / 3.6e6
    for name in ("press", "poke"):
        key = Path(f"meshes/tiny/reference/{name}.json")
        assert after[key] != before[key], f"{name} was not recomputed"
        old, new = json.loads(before[key][0]), json.loads(after[key][0])
        assert new["scene"]["inputs"]["material"]["value"]["young"] == 3.6e6
        for so, sn in zip(old["steps"], new["steps"]):
            if name == "press":
                uo, un = np.array(so["displacement"]), np.array(sn["displacement"])
                err = np.abs(un - ratio * uo).max() / np.abs(uo).max()
                print(f"press: max |u_new - (E_old/E_new) u_old| / max |u_old| = {err:.2e} (bound 1e-6)")
                assert err < 1e-6
            else:
                err = abs(sn["force"][2] * ratio / so["force"][2] - 1.0)
                print(f"poke depth {sn['depth']}: |F_new E_old / (F_old E_new) - 1| = {err:.2e} (bound 1e-6)")
                assert err < 1e-6
    capsys.readouterr()
    assert main(["status", str(scene_path)]) == 0


def test_a_changed_depth_recomputes_only_that_load(tiny_run, tmp_path, capsys):
    """A new depth of ``poke`` leaves the render mesh and ``press``'s reference as they were
    (bytes and modification times) and recomputes ``poke``'s, which records the new depths."""
    root, scene_path = _copy_run(tiny_run, tmp_path)
    before = _state(root)
    scene_path.write_text(TINY.replace("depths = [0.0002, 0.0004]", "depths = [0.0002, 0.0005]"))
    capsys.readouterr()
    assert main(["status", str(scene_path)]) == 1
    out = capsys.readouterr().out
    assert "tiny/press: fresh" in out
    assert "tiny/poke: stale: load changed (depths[1]: 0.0004 -> 0.0005) since it was computed" in out, out
    assert main(["run", str(scene_path), "--jobs", "2", "--no-vtu"]) == 0
    assert "tiny/press: reference fresh, kept" in capsys.readouterr().err
    after = _state(root)
    for kept in ("render_mesh.json", "reference/press.json"):
        assert after[Path("meshes/tiny") / kept] == before[Path("meshes/tiny") / kept], kept
    poke = Path("meshes/tiny/reference/poke.json")
    assert after[poke] != before[poke]
    assert json.loads(after[poke][0])["load"]["depths"] == [0.0002, 0.0005]


#: tiny.toml written differently: keys and tables reordered, comments, other spellings of the
#: same numbers, a default written out. The same validated scene.
TINY_REFORMATTED = """# the tiny scene, reformatted
schema = 1
description = "another description (not an input of any result)"

[[loads]]
kind = "force"
point = [2e-2, 1.0e-2]   # the same point
name = "press"
force = [0.0, 0e0, -5e-1]

[[loads]]
depths = [2.0e-4, 4e-4]
point = [0.020, 0.010]
kind = "indent"
name = "poke"

[reference]
grading = 0.50
h_max = 6e-3
h_wall = 3.0e-3
h_probe = 0.0020

[render]
vertices = 400

[probe]
radius = 4.0e-3

[material]
poisson = 0.470
young = 3000000.0
density = 1100.0

[solid]
min_wall = 5e-3
size = [4e-2, 2e-2, 3.0e-2]

[[solid.holes]]
radius = 0.0060
center = [2.0e-2, 1.3e-2]
shape = "round"
"""


def test_a_reformatted_scene_stales_nothing(tiny_run, tmp_path, capsys):
    """The same scene written with other key order, comments and number spellings: every digest
    is the same, ``status`` finds everything fresh and ``run`` rewrites nothing."""
    root, scene_path = _copy_run(tiny_run, tmp_path)
    old = load_scene(scene_path)
    scene_path.write_text(TINY_REFORMATTED)
    new = load_scene(scene_path)
    assert new.sha256 != old.sha256
    assert new.material.density == old.material.density == 1100.0, "the reformatted file writes the default density"
    names = inputs.REFERENCE_INPUTS + inputs.RENDER_MESH_INPUTS
    for load in old.loads:
        assert inputs.record(new, names, new.load(load.name)) == inputs.record(old, names, load)
    before = _state(root)
    capsys.readouterr()
    assert main(["status", str(scene_path)]) == 0
    assert main(["run", str(scene_path), "--jobs", "1", "--no-vtu"]) == 0
    assert _state(root) == before


def test_a_version_1_file_is_refused_naming_the_migration(tiny_run, tmp_path, capsys):
    """A render mesh or reference of format version 1 (one whole-file scene hash) is refused
    by ``status`` and ``run`` with one line naming ``python scripts/migrate_inputs.py``; ``run``
    computes nothing."""
    root, scene_path = _copy_run(tiny_run, tmp_path)
    scene = load_scene(scene_path)
    p = root / "meshes" / "tiny" / "reference" / "poke.json"
    doc = json.loads(p.read_text())
    doc["version"] = 1
    doc["scene"] = {"name": "tiny", "file": doc["scene"]["file"], "sha256": scene.sha256}
    p.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["status", str(scene_path)]) == 2
    err = _one_error(capsys)
    assert "reference/poke.json: version = 1: a reference of format version 1" in err, err
    assert "upgrade it with `python scripts/migrate_inputs.py`" in err, err
    before = _state(root)
    assert main(["run", str(scene_path), "--jobs", "1", "--no-vtu"]) == 2
    assert "python scripts/migrate_inputs.py" in _one_error(capsys)
    assert _state(root) == before


# -- identity: a result file is used only for the case it was written for (issue 16) ----------

def _copy_run(tiny_run, tmp_path):
    import shutil

    src, _, _ = tiny_run
    root = tmp_path / "root"
    shutil.copytree(src, root)
    return root, root / "meshes" / "scenes" / "tiny.toml"


def _one_error(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_status_refuses_a_reference_of_another_load_case(tiny_run, tmp_path, capsys):
    """press.json copied over poke.json was reported fresh: it has the scene's hash."""
    root, scene_path = _copy_run(tiny_run, tmp_path)
    ref = root / "meshes" / "tiny" / "reference"
    (ref / "poke.json").write_bytes((ref / "press.json").read_bytes())
    capsys.readouterr()
    assert main(["status", str(scene_path)]) == 2
    err = _one_error(capsys)
    assert err.startswith("error: ") and "reference/poke.json: load.name" in err
    assert 'expected "poke", found "press"' in err, err
    assert main(["report", str(scene_path)]) == 2
    assert 'load.name: expected "poke", found "press"' in _one_error(capsys)


@pytest.mark.parametrize("field, change, expected, found", [
    ("scene.name", lambda d: d["scene"].update(name="other"), '"tiny"', '"other"'),
    ("scene.file", lambda d: d["scene"].update(file="meshes/scenes/other.toml"),
     '"meshes/scenes/tiny.toml"', '"meshes/scenes/other.toml"'),
    ("load.point", lambda d: d["load"].update(point=[0.021, 0.01]), "[0.02, 0.01]", "[0.021, 0.01]"),
    ("load.force", lambda d: d["load"].update(force=[0.0, 0.0, -1.0]), "[0.0, 0.0, -0.5]", "[0.0, 0.0, -1.0]"),
    ("load.kind", lambda d: d["load"].update(kind="indent"), '"force"', '"indent"'),
    ("render_mesh.vertices", lambda d: d["render_mesh"].update(vertices=d["render_mesh"]["vertices"] + 1),
     None, None),
])
def test_status_names_the_field_of_another_case(tiny_run, tmp_path, capsys, field, change, expected, found):
    root, scene_path = _copy_run(tiny_run, tmp_path)
    p = root / "meshes" / "tiny" / "reference" / "press.json"
    doc = json.loads(p.read_text())
    change(doc)
    p.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["status", str(scene_path)]) == 2
    err = _one_error(capsys)
    assert f"reference/press.json: {field}: expected " in err, err
    if expected is not None:
        assert f"expected {expected}, found {found}" in err, err


def test_status_reports_a_reference_of_another_render_mesh_as_stale(tiny_run, tmp_path, capsys):
    root, scene_path = _copy_run(tiny_run, tmp_path)
    p = root / "meshes" / "tiny" / "reference" / "press.json"
    doc = json.loads(p.read_text())
    doc["render_mesh"]["sha256"] = "e" * 64
    p.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["status", str(scene_path)]) == 1
    assert f"tiny/press: stale: render mesh changed (sha256 {'e' * 64} -> " in capsys.readouterr().out


def test_status_refuses_a_render_mesh_of_another_scene(tiny_run, tmp_path, capsys):
    root, scene_path = _copy_run(tiny_run, tmp_path)
    p = root / "meshes" / "tiny" / "render_mesh.json"
    doc = json.loads(p.read_text())
    doc["scene"]["name"] = "other"
    p.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["status", str(scene_path)]) == 2
    assert 'render_mesh.json: scene.name: expected "tiny", found "other"' in _one_error(capsys)
    # `run` refuses it too, before any job (and computes nothing)
    before = sorted(p.stat().st_mtime_ns for p in root.rglob("*") if p.is_file())
    assert main(["run", str(scene_path), "--jobs", "1", "--no-vtu"]) == 2
    assert 'scene.name: expected "tiny", found "other"' in _one_error(capsys)
    assert sorted(p.stat().st_mtime_ns for p in root.rglob("*") if p.is_file()) == before


def test_status_checks_volume_meshes(tiny_run, tmp_path, capsys):
    """A volume mesh records its scene and element size; one of another size or scene is refused,
    one of an older scene file is stale."""
    root, scene_path = _copy_run(tiny_run, tmp_path)
    scene = load_scene(scene_path)
    vol = root / "meshes" / "tiny" / "volume"
    vol.mkdir()
    geometry = inputs.record(scene, inputs.VOLUME_MESH_INPUTS)
    good = {"format": "skelbench-volume-mesh", "version": 2,
            "scene": {"name": "tiny", "inputs": geometry}, "element": "tet4", "size": 0.01,
            "gmsh": "4.15.2", "nodes": [], "tetrahedra": [], "surfaces": {}}
    (vol / "h10mm.json").write_text(json.dumps(good))
    capsys.readouterr()
    assert main(["status", str(scene_path)]) == 0
    assert "tiny/volume/h10mm.json: fresh" in capsys.readouterr().out
    (vol / "h7mm.json").write_text(json.dumps(good))  # h10mm.json copied to h7mm.json
    assert main(["status", str(scene_path)]) == 2
    assert "volume/h7mm.json: size: expected 0.007, found 0.01" in _one_error(capsys)
    (vol / "h7mm.json").write_text(json.dumps({**good, "size": 0.007, "scene": {"name": "box", "inputs": geometry}}))
    assert main(["status", str(scene_path)]) == 2
    assert 'volume/h7mm.json: scene.name: expected "tiny", found "box"' in _one_error(capsys)
    older = {"geometry": {**geometry["geometry"], "sha256": "0" * 64}}
    (vol / "h7mm.json").write_text(json.dumps({**good, "size": 0.007, "scene": {"name": "tiny", "inputs": older}}))
    assert main(["status", str(scene_path)]) == 1
    out = capsys.readouterr().out
    assert "tiny/volume/h7mm.json: stale: geometry changed (sha256 0000000000000000 -> " in out
    assert "python -m fem_reference volume meshes/scenes/tiny.toml" in out


def test_run_refuses_a_cached_level_of_another_case(tiny_run, tmp_path, capsys):
    """A cached level copied over another one (another load case or level) is refused by `run`
    before any job starts, naming the file, the field, expected and found; the cache is left as
    it was. `combine` refuses it too."""
    from fem_reference.reference.identity import IdentityError
    from fem_reference.reference.pipeline import combine

    root, scene_path = _copy_run(tiny_run, tmp_path)
    scene = load_scene(scene_path)
    press, poke = scene.load("press"), scene.load("poke")
    # without their references (a run killed before combining): `run` must read the levels
    for load in (press, poke):
        (root / "meshes" / "tiny" / "reference" / f"{load.name}.json").unlink()
    src, dst = cache_path(scene, press, LEVELS[1], root), cache_path(scene, press, LEVELS[2], root)
    dst.write_bytes(src.read_bytes())  # level sqrt(2) h over level h
    before = {p: p.stat().st_mtime_ns for p in root.rglob("*") if p.is_file()}
    capsys.readouterr()
    assert main(["run", str(scene_path), "--jobs", "1", "--no-vtu"]) == 2
    err = _one_error(capsys)
    assert f"{dst.name}: identity.h_scale: expected 1.0, found {LEVELS[1]!r}" in err, err
    assert {p: p.stat().st_mtime_ns for p in root.rglob("*") if p.is_file()} == before
    with pytest.raises(IdentityError, match="identity.h_scale"):
        combine(scene, press, [cache_path(scene, press, h, root) for h in LEVELS], root)
    # a level of press filed as poke's
    cache_path(scene, poke, LEVELS[0], root).write_bytes(src.read_bytes())
    assert main(["run", str(scene_path), "--jobs", "1", "--no-vtu", "--load", "poke"]) == 2
    assert 'identity.load.name: expected "poke", found "press"' in _one_error(capsys)
    # --force recomputes instead of reading the cache
    assert main(["run", str(scene_path), "--jobs", "2", "--no-vtu", "--force", "--load", "press"]) == 0


def test_sweep_points_are_checked_for_their_case(tmp_path, capsys):
    """`python -m fem_reference.sweeps status`: a committed sweep point's reference copied over
    another point's is refused, naming both load cases; so is a manifest point of another step."""
    import shutil

    from fem_reference import sweeps

    base = tmp_path / "sweeps" / "contact_grid"
    shutil.copytree(REPO / "sweeps" / "contact_grid", base, ignore=shutil.ignore_patterns("*.vtu", ".cache"))
    assert sweeps.main(["status", "contact_grid", "--root", str(tmp_path)]) == 0
    ref = base / "meshes" / "grid" / "reference"
    (ref / "indent_x015_y006.json").write_bytes((ref / "indent_x006_y006.json").read_bytes())
    capsys.readouterr()
    assert sweeps.main(["status", "contact_grid", "--root", str(tmp_path)]) == 2
    err = _one_error(capsys)
    assert 'indent_x015_y006.json: load.name: expected "indent_x015_y006", found "indent_x006_y006"' in err, err
    (ref / "indent_x015_y006.json").write_bytes((REPO / "sweeps/contact_grid/meshes/grid/reference/indent_x015_y006.json").read_bytes())
    manifest = base / "sweep.toml"
    manifest.write_text(manifest.read_text().replace("step = 0\nx = 0.025", "step = 1\nx = 0.025", 1))
    assert sweeps.main(["status", "contact_grid", "--root", str(tmp_path)]) == 2
    assert "points[2].step: expected \"0 to 0\", found 1" in _one_error(capsys)
