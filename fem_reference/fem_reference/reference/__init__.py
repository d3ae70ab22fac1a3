"""The small-strain reference pipeline: scene -> render mesh -> per-level P2 solves -> result files.

- :mod:`~fem_reference.reference.pipeline`: the jobs (render mesh, one load case at one level)
  and the combination of the levels into the committed result, with its error estimate;
- :mod:`~fem_reference.reference.geometry`, :mod:`~fem_reference.reference.meshing`,
  :mod:`~fem_reference.reference.mesh`: the gmsh solid, its render and volume meshes;
- :mod:`~fem_reference.reference.loads`: the traction disc and the rigid-sphere contact;
- :mod:`~fem_reference.reference.probe`: the solution at the render vertices;
- :mod:`~fem_reference.reference.identity`: what every result file read records (its case);
- :mod:`~fem_reference.reference.vtk_output`, :mod:`~fem_reference.reference.volume_export`:
  the reference's VTU files and the linear volume meshes of the Rust baselines.

``python -m fem_reference run`` (:mod:`fem_reference.cli`) drives it.
"""
