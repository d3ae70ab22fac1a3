//! The linear finite-element model of a scene on a volume mesh: the stiffness `K` (N/m) of
//! linear tetrahedra (see [`crate::tet`]) with the clamped faces' nodes eliminated, and its
//! sparse Cholesky factor, so that `K u = f` is one forward and one backward substitution.

use std::time::Instant;

use nalgebra::{Point3, Vector3};
use skelbench_scene::{Lame, Scene};

use crate::error::BaselineError;
use crate::sparse::{Cholesky, DofMap, SymmetricMatrix};
use crate::tet;
use skelbench_scene::VolumeMesh;

/// The assembled and factorised linear FEM of one scene on one mesh.
#[derive(Debug)]
pub struct LinearFem {
    /// Node positions (m).
    pub nodes: Vec<Point3<f64>>,
    /// Element size of the mesh (m).
    pub size: f64,
    /// Free dofs.
    pub dofs: DofMap,
    /// The reduced stiffness (N/m).
    pub stiffness: SymmetricMatrix,
    /// Its Cholesky factor.
    pub cholesky: Cholesky,
    /// Seconds spent assembling and factorising.
    pub assembly_seconds: f64,
    /// Seconds spent factorising.
    pub factor_seconds: f64,
}

/// The nodes of `mesh` on the scene's clamped faces.
pub fn clamped_nodes(scene: &Scene, mesh: &VolumeMesh) -> Result<Vec<usize>, BaselineError> {
    let names: Vec<String> = scene.support.clamped.iter().map(|f| f.surface()).collect();
    for n in &names {
        if mesh.surface(n).is_empty() {
            return Err(BaselineError::MeshInvalid {
                file: mesh.path.clone(),
                field: format!("surfaces.{n}"),
                message: "missing; the scene clamps this face".into(),
            });
        }
    }
    Ok(mesh.surface_nodes(names.iter().map(String::as_str)))
}

impl LinearFem {
    /// Assembles and factorises the stiffness of `mesh` for `scene`'s material and support.
    pub fn new(scene: &Scene, mesh: &VolumeMesh) -> Result<LinearFem, BaselineError> {
        let t0 = Instant::now();
        let lame = Lame::from(scene.material);
        let clamped = clamped_nodes(scene, mesh)?;
        let dofs = DofMap::new(mesh.nodes.len(), &clamped);
        let mut blocks = Vec::with_capacity(mesh.tetrahedra.len());
        for (t, tet) in mesh.tetrahedra.iter().enumerate() {
            let x = tet.map(|n| mesh.nodes[n]);
            let k = tet::stiffness(&x, lame).ok_or_else(|| BaselineError::MeshInvalid {
                file: mesh.path.clone(),
                field: format!("tetrahedra[{t}]"),
                message: "degenerate element".into(),
            })?;
            // Row-major copy (the element matrix is symmetric, so column-major is the same).
            blocks.push(k.as_slice().to_vec());
        }
        let stiffness = SymmetricMatrix::assemble(
            &dofs,
            mesh.tetrahedra.iter().zip(&blocks).map(|(t, k)| (t.as_slice(), k.as_slice())),
        );
        let t1 = Instant::now();
        let cholesky = Cholesky::new(&stiffness)?;
        let factor_seconds = t1.elapsed().as_secs_f64();
        Ok(LinearFem {
            nodes: mesh.nodes.clone(),
            size: mesh.size,
            dofs,
            stiffness,
            cholesky,
            assembly_seconds: t0.elapsed().as_secs_f64(),
            factor_seconds,
        })
    }

    /// Solves `K u = f` for nodal loads `loads` (`(node, force (N))`); returns the nodal
    /// displacements (m), zero at clamped nodes.
    pub fn solve(&self, loads: &[(usize, Vector3<f64>)]) -> Vec<Vector3<f64>> {
        let mut rhs = vec![0.0; self.dofs.count];
        for &(n, f) in loads {
            for c in 0..3 {
                if let Some(i) = self.dofs.get(n, c) {
                    rhs[i] += f[c];
                }
            }
        }
        self.cholesky.solve_in_place(&mut rhs);
        self.expand(&rhs)
    }

    /// Nodal displacements from the reduced vector `x`.
    pub fn expand(&self, x: &[f64]) -> Vec<Vector3<f64>> {
        (0..self.nodes.len())
            .map(|n| Vector3::from_fn(|c, _| self.dofs.get(n, c).map_or(0.0, |i| x[i])))
            .collect()
    }
}
