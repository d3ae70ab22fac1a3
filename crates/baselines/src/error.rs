//! The typed error of building or running a baseline.

use std::path::PathBuf;

use nalgebra::Vector3;
use skelbench_method::{MethodError, ProbeLoad, ProbeState};
use skelbench_scene::VolumeMeshError;

/// Why a baseline could not be built or updated. Each variant names the offending item.
#[derive(Debug, thiserror::Error)]
pub enum BaselineError {
    /// The volume mesh could not be used (missing, unreadable, stale, or not of its format).
    #[error(transparent)]
    VolumeMesh(#[from] VolumeMeshError),
    /// An element of the volume mesh that the baseline cannot use (degenerate, inverted), by
    /// field path (`tetrahedra[12]`).
    #[error("{}: {field}: {message}", file.display())]
    MeshInvalid {
        /// The file.
        file: PathBuf,
        /// The field path.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A render vertex lies farther from the tetrahedral mesh than the location tolerance.
    #[error("render vertex {vertex} lies {distance:e} m from the volume mesh (tolerance {tolerance:e} m)")]
    VertexOutside {
        /// The render vertex.
        vertex: usize,
        /// Its distance to the nearest tetrahedron (m).
        distance: f64,
        /// The tolerance (m).
        tolerance: f64,
    },
    /// The sparse Cholesky factorisation failed (the stiffness is not positive definite: no
    /// support, or a degenerate element).
    #[error("sparse Cholesky factorisation failed: {0}")]
    Factorisation(String),
    /// A bad probe state.
    #[error("bad probe state: {0}")]
    BadProbe(String),
    /// The footprint disc covers no top-face node.
    #[error("the footprint at ({x}, {y}) m covers no top-face triangle of the volume mesh")]
    FootprintOffMesh {
        /// Contact x (m).
        x: f64,
        /// Contact y (m).
        y: f64,
    },
    /// The contact (active-set) iteration did not settle.
    #[error("contact active set did not settle in {iterations} iterations ({cause})")]
    ContactNotSettled {
        /// Iterations made.
        iterations: usize,
        /// What was still changing.
        cause: String,
    },
    /// An iterative solve diverged or produced non-finite values.
    #[error("static solve diverged: {0}")]
    Diverged(String),
}

impl BaselineError {
    /// The suite's [`MethodError`] for the method named `method` (`green/p1-h5mm`).
    pub fn into_method_error(self, method: &str) -> MethodError {
        let method = method.to_owned();
        match self {
            BaselineError::BadProbe(_) | BaselineError::FootprintOffMesh { .. } => {
                MethodError::BadProbe { method, cause: self.to_string() }
            }
            BaselineError::VolumeMesh(VolumeMeshError::Missing { .. } | VolumeMeshError::Stale { .. }) => {
                MethodError::NotApplicable { method, cause: self.to_string() }
            }
            _ => MethodError::Failed { method, cause: self.to_string() },
        }
    }
}

/// A probe state both baselines accept: a finite contact point on the top face of a solid of
/// `size` (m), a finite depth in `[0, radius)` (m), a finite force (N).
pub(crate) fn check_probe(probe: &ProbeState, size: &Vector3<f64>, radius: f64) -> Result<(), BaselineError> {
    let p = probe.point;
    if !(p.x.is_finite() && p.y.is_finite()) || p.x < 0.0 || p.y < 0.0 || p.x > size.x || p.y > size.y {
        return Err(BaselineError::BadProbe(format!("contact point ({}, {}) m is not on the top face", p.x, p.y)));
    }
    match probe.load {
        ProbeLoad::Depth(d) if !(d.is_finite() && d >= 0.0 && d < radius) => {
            Err(BaselineError::BadProbe(format!("depth {d} m must be finite, >= 0 and below the probe radius")))
        }
        ProbeLoad::Force(f) if !f.iter().all(|x| x.is_finite()) => Err(BaselineError::BadProbe("force must be finite".into())),
        _ => Ok(()),
    }
}
