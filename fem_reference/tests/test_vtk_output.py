"""The reference's VTU output: the full solid mirrored from the half model, one file per step,
a ParaView collection, and meshio reading back what was written."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from fem_reference.reference import vtk_output
from fem_reference.reference.pipeline import is_symmetric, solve_job, write_render_mesh
from fem_reference.scene import load_scene


@pytest.fixture(scope="module")
def solved(tiny_scene_path):
    """The tiny scene's two-depth indentation, solved at the coarsest level with the VTU on."""
    root = tiny_scene_path.parents[2]
    scene = load_scene(tiny_scene_path)
    load = scene.load("poke")
    assert is_symmetric(scene, load)  # the half model is what this test mirrors
    write_render_mesh(scene, root)
    captured = {}
    real = vtk_output.mirror

    def spy(points, cells, fields, plane_y, tol):
        captured.update(points=points, cells=cells, fields=fields, plane_y=plane_y, tol=tol)
        return real(points, cells, fields, plane_y, tol)

    vtk_output.mirror = spy
    try:
        solve_job(scene, load, 2.0, root, vtu=True)
    finally:
        vtk_output.mirror = real
    return scene, load, root / "meshes" / "tiny" / "reference", captured


def _tet_volumes(P, C):
    a, b, c, d = (P[C[:, i]] for i in range(4))
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) / 6.0


def test_collection_lists_one_file_per_step(solved):
    scene, load, ref, _ = solved
    pvd = ref / "poke.pvd"
    root = ET.parse(pvd).getroot()
    assert root.attrib["type"] == "Collection"
    sets = root.find("Collection").findall("DataSet")
    assert [float(s.attrib["timestep"]) for s in sets] == list(load.depths)
    assert [s.attrib["file"] for s in sets] == ["poke-step0.vtu", "poke-step1.vtu"]
    assert [p.name for p in vtk_output.reference_files(ref, "poke")] == [
        "poke.pvd", "poke-step0.vtu", "poke-step1.vtu"]
    for s in sets:
        assert (ref / s.attrib["file"]).exists()


def test_full_solid_is_the_half_model_and_its_mirror_image(solved):
    scene, load, ref, cap = solved
    P, C, Ly = cap["points"], cap["cells"], scene.solid.size[1]
    on = np.abs(P[:, 1] - 0.5 * Ly) <= cap["tol"]
    assert P[:, 1].max() <= 0.5 * Ly + cap["tol"]  # the solve's mesh was the half y <= Ly/2
    n, n_plane = len(P), int(on.sum())
    assert n_plane > 0
    for k in range(len(load.depths)):
        m = meshio.read(ref / f"poke-step{k}.vtu")
        Q = m.points
        # 2N - (plane nodes): the plane's nodes are shared, not duplicated
        assert len(Q) == 2 * n - n_plane
        u = m.point_data["displacement"]
        assert u.shape == (len(Q), 3)
        assert set(m.point_data) == {"displacement"}
        # the first N nodes are the half model's, with its displacement
        u_half = cap["fields"][k]
        assert np.array_equal(Q[:n], P) and np.array_equal(u[:n], u_half)
        # u_y = 0 on the symmetry plane (the half model's boundary condition)
        assert np.max(np.abs(u[:n][on, 1])) == 0.0
        # each image node: the source's position and displacement with y and u_y reflected
        src = np.flatnonzero(~on)
        img = Q[n:]
        assert np.allclose(img[:, 0], P[src, 0], rtol=0, atol=0)
        assert np.allclose(img[:, 1], Ly - P[src, 1], rtol=0, atol=1e-15)
        assert np.array_equal(img[:, 2], P[src, 2])
        assert np.array_equal(u[n:, 0], u_half[src, 0])
        assert np.array_equal(u[n:, 1], -u_half[src, 1])
        assert np.array_equal(u[n:, 2], u_half[src, 2])
        # the image covers y >= Ly/2: the whole solid, twice the half's volume, every
        # tetrahedron positively oriented
        assert Q[:, 1].min() == pytest.approx(0.0, abs=1e-12)
        assert Q[:, 1].max() == pytest.approx(Ly, abs=1e-12)
        cells = m.cells_dict["tetra10"]
        assert len(cells) == 2 * len(C)
        vol = _tet_volumes(Q, cells)
        assert vol.min() > 0
        assert vol[len(C):].sum() == pytest.approx(vol[:len(C)].sum(), rel=1e-12)
        # the edge nodes of the image cells sit near the midpoints of their (permuted) edges
        edges = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]
        for e, (i, j) in enumerate(edges):
            mid = 0.5 * (Q[cells[:, i]] + Q[cells[:, j]])
            length = np.linalg.norm(Q[cells[:, i]] - Q[cells[:, j]], axis=1)
            off = np.linalg.norm(Q[cells[:, 4 + e]] - mid, axis=1)
            assert np.all(off <= 0.25 * length), f"edge {i}{j}"


def test_field_data_reads_back(solved):
    scene, load, ref, _ = solved
    for k, d in enumerate(load.depths):
        m = meshio.read(ref / f"poke-step{k}.vtu")
        fd = m.field_data
        assert bytes(fd["scene"].astype(np.uint8)).decode() == "tiny"
        assert bytes(fd["load"].astype(np.uint8)).decode() == "poke"
        assert bytes(fd["kind"].astype(np.uint8)).decode() == "indent"
        assert bytes(fd["units"].astype(np.uint8)).decode().startswith("SI")
        assert int(fd["step"][0]) == k and int(fd["steps"][0]) == 2
        assert float(fd["depth_m"][0]) == d
        assert int(fd["half_model"][0]) == 1
        assert float(fd["mirror_plane_y_m"][0]) == 0.5 * scene.solid.size[1]
        F = fd["probe_force_N"]
        assert F.shape == (3,) and F[2] > 0  # the solid pushes the probe up
        # the file is binary (zlib) for the big arrays
        text = (ref / f"poke-step{k}.vtu").read_text()
        assert 'compressor="vtkZLibDataCompressor"' in text
        assert re.search(r'Name="displacement"[^>]*format="binary"', text)


def test_mirror_of_a_single_tetrahedron_by_hand():
    # one straight P2 tetrahedron with a face on the plane y = 1
    V = np.array([[0, 1, 0], [1, 1, 0], [0, 0, 0], [0, 1, 1]], dtype=float)
    edges = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]
    P = np.vstack([V] + [0.5 * (V[i] + V[j]) for i, j in edges])
    C = np.arange(10)[None, :]
    if _tet_volumes(P, C)[0] < 0:
        C = C[:, vtk_output.MIRROR_TETRA10]
    u = np.arange(30, dtype=float).reshape(10, 3) + 1.0
    on = np.abs(P[:, 1] - 1.0) <= 1e-12
    u[on, 1] = 0.0
    Q, D, (w,), src = vtk_output.mirror(P, C, [u], 1.0, 1e-12)
    # 4 of the 10 nodes are off the plane (vertex 2 and the edge nodes 12, 02, 23)
    assert on.sum() == 6 and len(Q) == 14
    assert list(src[10:]) == [2, 5, 6, 9]
    assert np.array_equal(Q[10:], P[[2, 5, 6, 9]] * [1, -1, 1] + [0, 2, 0])
    assert np.array_equal(w[10:], u[[2, 5, 6, 9]] * [1, -1, 1])
    vol = _tet_volumes(Q, D)
    assert vol[0] > 0 and vol[1] == pytest.approx(vol[0])
