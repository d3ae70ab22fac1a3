r"""The reference's volume solution as VTK files for ParaView: the full solid, one file per step.

Where a load case is mirror-symmetric about :math:`y = L_y/2` the pipeline solves the half model
:math:`y \le L_y/2` with :math:`u_y = 0` on the cut (:func:`fem_reference.reference.pipeline.solve_job`).
This module writes the *full* solid: every node :math:`\mathbf x = (x, y, z)` off the plane gets
an image :math:`\mathbf x' = (x, L_y - y, z)` with the displacement mirrored,
:math:`\mathbf u' = (u_x, -u_y, u_z)`; the nodes on the plane are shared by both halves (not
duplicated). The image tetrahedra list their vertices 0, 2, 1, 3 (and the edge nodes to match)
so that both halves keep a positive orientation. A whole model (an unsymmetric load) is written
as it is.

Files (in ``meshes/NAME/reference/``, SI units: m, N):

- ``LOAD-stepK.vtu`` for each step K = 0, 1, ...: VTK XML unstructured grid, 10-node
  tetrahedra (VTK ordering: vertices, then the edges 01, 12, 02, 03, 13, 23), written by meshio
  (binary, zlib), with the point field ``displacement`` (3 components, m) and field data
  (ascii, readable by meshio and ParaView): ``step`` (K), ``steps`` (their number),
  ``depth_m`` (the probe's depth, m; ``indent`` loads), ``load_force_N`` (the applied force,
  N; ``force`` loads), ``probe_force_N`` (the reaction on the probe or the applied force of the
  whole solid, N), ``half_model`` (1 where the solve used the half model), ``mirror_plane_y_m``
  (L_y / 2, m; -1 for a whole model), and the strings ``scene``, ``load``, ``kind``, ``units``
  as UInt8 arrays of their UTF-8 bytes (meshio's VTU reader has no string arrays:
  ``bytes(a).decode()`` reads them back).
- ``LOAD.pvd``: the ParaView collection of those steps, its ``timestep`` the depth (m) of an
  ``indent`` load and the load factor 1 of a ``force`` load.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

#: The image of a 10-node tetrahedron under a reflection: vertices 0, 2, 1, 3 and the edges
#: 02, 21, 01, 03, 23, 13 (VTK ``tetra10`` numbering), which keeps the orientation positive.
MIRROR_TETRA10 = np.array([0, 2, 1, 3, 6, 5, 4, 7, 9, 8])

UNITS = "SI: length m, displacement m, force N, stress Pa"


def mirror(points: np.ndarray, cells: np.ndarray, fields, plane_y: float, tol: float):
    """The full solid from the half model ``y <= plane_y``.

    Parameters
    ----------
    points : (N, 3) array, m
    cells : (M, 10) int array, VTK ``tetra10`` numbering
    fields : list of (N, 3) arrays, the displacement (m) of each step
    plane_y : float, the symmetry plane's y (m)
    tol : float, the distance (m) within which a node lies on the plane

    Returns
    -------
    points (N + N', 3), cells (2M, 10), fields [(N + N', 3)], source (N + N',) int array: the
    half-model node each full-solid node is (the original for the first N, its mirror image for
    the N' = N - (nodes on the plane) others).
    """
    P = np.asarray(points, dtype=float)
    on = np.abs(P[:, 1] - plane_y) <= tol
    off = np.flatnonzero(~on)
    n = len(P)
    image = np.arange(n)
    image[off] = n + np.arange(off.size)
    Pi = P[off].copy()
    Pi[:, 1] = 2.0 * plane_y - Pi[:, 1]
    C = np.asarray(cells)
    Ci = image[C][:, MIRROR_TETRA10]
    out_fields = []
    for u in fields:
        u = np.asarray(u, dtype=float)
        ui = u[off].copy()
        ui[:, 1] *= -1.0
        out_fields.append(np.vstack([u, ui]))
    source = np.concatenate([np.arange(n), off])
    return np.vstack([P, Pi]), np.vstack([C, Ci]), out_fields, source


def _field_xml(values: dict) -> str:
    """A ``<FieldData>`` element of ascii DataArrays (ints Int64, floats Float64, strings UInt8
    of their UTF-8 bytes)."""
    parts = ["<FieldData>"]
    for name, v in values.items():
        if isinstance(v, str):
            a = np.frombuffer(v.encode("utf-8"), dtype=np.uint8)
            kind, text = "UInt8", " ".join(str(int(b)) for b in a)
        else:
            a = np.atleast_1d(np.asarray(v))
            if a.dtype.kind in "iub":
                kind, text = "Int64", " ".join(str(int(b)) for b in a)
            else:
                kind, text = "Float64", " ".join(repr(float(b)) for b in a)
        parts.append(f'<DataArray type="{kind}" Name="{name}" NumberOfTuples="{a.size}" '
                     f'format="ascii">{text}</DataArray>')
    parts.append("</FieldData>")
    return "\n".join(parts)


def write_vtu(path: Path, points, cells, displacement, field_data: dict) -> Path:
    """One step: meshio's binary VTU with ``field_data`` added as a ``<FieldData>`` element
    (meshio 5.3's VTU writer drops field data). Written to a temporary file and renamed."""
    import meshio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.vtu")
    try:
        mesh = meshio.Mesh(np.asarray(points, dtype=float),
                           [("tetra10", np.asarray(cells, dtype=np.int64))],
                           point_data={"displacement": np.asarray(displacement, dtype=float)})
        meshio.write(tmp, mesh, file_format="vtu", binary=True, compression="zlib")
        text = tmp.read_text(encoding="utf-8")
        text, n = re.subn(r"(<UnstructuredGrid>)", lambda m: m.group(1) + "\n" + _field_xml(field_data),
                          text, count=1)
        if n != 1:
            raise RuntimeError(f"{tmp}: no <UnstructuredGrid> element in meshio's output")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def write_pvd(path: Path, entries) -> Path:
    """The ParaView collection ``path`` of ``entries`` = [(timestep, file name relative to the
    collection)]."""
    path = Path(path)
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    for t, name in entries:
        lines.append(f'    <DataSet timestep="{t!r}" group="" part="0" file="{name}"/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text("\n".join(lines), encoding="utf-8")
    os.replace(tmp, path)
    return path


def step_name(load_name: str, k: int) -> str:
    return f"{load_name}-step{k}.vtu"


def reference_files(directory: Path, load_name: str) -> list[Path]:
    """The ``.pvd`` collection of ``load_name`` in ``directory`` and the step files it lists."""
    pvd = Path(directory) / f"{load_name}.pvd"
    if not pvd.exists():
        return []
    names = re.findall(r'file="([^"]+)"', pvd.read_text(encoding="utf-8"))
    return [pvd] + [pvd.parent / n for n in names]


def write_reference(scene, load, vb, fields, forces, root: Path, half: bool) -> Path:
    """Write the full solid's steps and their collection for ``load`` (see the module
    docstring); return the ``.pvd`` path.

    ``vb`` is the vector P2 basis of the solve, ``fields`` the solution vector of each step
    (its DOFs), ``forces`` the probe's (or the applied) force of the whole solid per step (N).
    """
    import skfem

    from ..elasticity import component_dofs
    from .pipeline import paths_of

    sb = skfem.Basis(vb.mesh, skfem.ElementTetP2(), intorder=1)
    points = sb.doflocs.T
    cells = sb.element_dofs.T.astype(np.int64)
    disps = [np.stack([u[component_dofs(vb, c)] for c in range(3)], axis=1) for u in fields]
    Ly = scene.solid.size[1]
    if half:
        tol = 1e-7 * max(scene.solid.size)
        points, cells, disps, _ = mirror(points, cells, disps, 0.5 * Ly, tol)
    directory = paths_of(scene, root)["reference"]
    directory.mkdir(parents=True, exist_ok=True)
    entries = []
    for k, u in enumerate(disps):
        fd = {"scene": scene.name, "load": load.name, "kind": load.kind, "units": UNITS,
              "step": np.int64(k), "steps": np.int64(len(disps)),
              "half_model": np.int64(1 if half else 0),
              "mirror_plane_y_m": 0.5 * Ly if half else -1.0,
              "probe_force_N": np.asarray(forces[k], dtype=float)}
        if load.kind == "indent":
            fd["depth_m"] = float(load.depths[k])
            t = float(load.depths[k])
        else:
            fd["load_force_N"] = np.asarray(load.force, dtype=float)
            t = 1.0
        name = step_name(load.name, k)
        write_vtu(directory / name, points, cells, u, fd)
        entries.append((t, name))
    # steps of an earlier solve with more depths than this one
    for old in directory.glob(f"{load.name}-step*.vtu"):
        m = re.fullmatch(re.escape(load.name) + r"-step(\d+)\.vtu", old.name)
        if m and int(m.group(1)) >= len(disps):
            old.unlink()
    return write_pvd(directory / f"{load.name}.pvd", entries)
