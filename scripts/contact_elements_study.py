"""The three-level refinement study of one indent load case with a given number of elements per
contact radius (``fem_reference.reference.meshing.CONTACT_ELEMENTS``), in a scratch root, printing each
depth's force and estimated errors and each level's DOFs and seconds:

    .venv/bin/python scripts/contact_elements_study.py ELEMENTS SCRATCH_DIR SCENE LOAD
    .venv/bin/python scripts/contact_elements_study.py 10 /tmp/ce10 two_square_holes indent_edge

The jobs run in this process, one after the other (a spawned pool would not see the changed
constant).
"""

import json
import shutil
import sys
import time
from pathlib import Path

from fem_reference.reference import meshing, pipeline
from fem_reference.scene import load_scene

REPO = Path(__file__).resolve().parents[1]


def main(elements: float, root: Path, scene_name: str, load_name: str) -> None:
    meshing.CONTACT_ELEMENTS = elements
    (root / "meshes" / "scenes").mkdir(parents=True, exist_ok=True)
    (root / "meshes" / scene_name).mkdir(parents=True, exist_ok=True)
    shutil.copy(REPO / "meshes" / "scenes" / f"{scene_name}.toml", root / "meshes" / "scenes")
    shutil.copy(REPO / "meshes" / scene_name / "render_mesh.json", root / "meshes" / scene_name)
    scene = load_scene(root / "meshes" / "scenes" / f"{scene_name}.toml")
    load = next(l for l in scene.loads if l.name == load_name)
    files = []
    for h in pipeline.LEVELS:
        t0 = time.perf_counter()
        path = pipeline.cache_path(scene, load, h, root)
        if not path.exists():
            pipeline.solve_job(scene, load, h, root)
        files.append(path)
        print(f"h_scale {h:.3f}: {time.perf_counter() - t0:.1f} s", flush=True)
    doc = json.loads(pipeline.combine(scene, load, files, root).read_text())
    for step, est in zip(doc["steps"], doc["error_estimate"]["steps"]):
        print(f"d = {1e3 * step['depth']:.3g} mm: F = {step['force'][2]:.5f} N, estimated error "
              f"{100 * est['displacement_rel']:.3f} % of peak, force {100 * est['force_rel']:.3f} %")
    for lev in doc["error_estimate"]["levels"]:
        print(f"level h_scale {lev['h_scale']:.3f}: {lev['dofs']} DOFs, {lev['seconds']:.1f} s")


if __name__ == "__main__":
    main(float(sys.argv[1]), Path(sys.argv[2]), sys.argv[3], sys.argv[4])
