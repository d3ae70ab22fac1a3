"""Large deformation: where the linear reference leaves the truth (``fem_reference/LARGE_DEFORMATION.md``).

- :mod:`~fem_reference.large_deformation.study`: force against depth on one mesh, linear P2
  and neo-Hookean, and the command line (``python -m fem_reference.large_deformation``);
- :mod:`~fem_reference.large_deformation.hyperelastic`: residual and tangent of the
  compressible neo-Hookean solid (:mod:`~fem_reference.large_deformation.neo_hookean`), with
  the penalty sphere contact (:mod:`~fem_reference.large_deformation.sphere_contact`);
- :mod:`~fem_reference.large_deformation.newton`: Newton's method with load stepping;
- :mod:`~fem_reference.large_deformation.small_strain`: the linear material with the
  deformed-shape gap;
- :mod:`~fem_reference.large_deformation.study_convergence`: the mesh error of a study from
  the study on two or three meshes.
"""
