//! The floor every model must beat: `zero/field`, which predicts no displacement and no force.
//! Its vertex error is the reference's own RMS over its peak (how localized the field is), so
//! it tells how demanding an accuracy target on the vertex RMS error really is.

use nalgebra::Vector3;
use crate::{Method, MethodError, MethodFactory, ProbeState, Response, Work};
use skelbench_scene::{RenderMesh, Scene};

/// The factory of `zero/field`.
#[derive(Debug, Clone, Copy, Default)]
pub struct ZeroFactory;

struct Zero {
    u: Vec<Vector3<f64>>,
}

impl Method for Zero {
    fn update(&mut self, _probe: &ProbeState) -> Result<Response<'_>, MethodError> {
        Ok(Response { force: Vector3::zeros(), depth: f64::NAN, displacements: &self.u })
    }
    fn memory_bytes(&self) -> usize {
        self.u.len() * std::mem::size_of::<Vector3<f64>>()
    }
    /// Nothing: the answer is the zero field written once by the build.
    fn work(&self) -> Option<Work> {
        Some(Work::ZERO)
    }
    /// The zero field written (24 bytes a vertex).
    fn build_work(&self) -> Option<Work> {
        Some(Work::new(0, 0, 24 * self.u.len() as u64))
    }
}

impl MethodFactory for ZeroFactory {
    fn name(&self) -> &str {
        "zero"
    }
    fn configurations(&self) -> Vec<String> {
        vec!["field".into()]
    }
    fn build(&self, _scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        if config != "field" {
            return Err(MethodError::UnknownConfiguration { method: "zero".into(), config: config.into(), offered: "field".into() });
        }
        Ok(Box::new(Zero { u: vec![Vector3::zeros(); mesh.vertices.len()] }))
    }
}
