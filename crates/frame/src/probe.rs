//! `ProbeState` and `Response`: what one haptic update takes and gives.

use nalgebra::{Point2, Vector3};

/// What the probe applies, one of the scene files' two load kinds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProbeLoad {
    /// `indent`: the rigid sphere's penetration depth `D` (m, >= 0); the force follows from
    /// the Duffing law (paper eq. 1).
    Depth(f64),
    /// `force`: the total force on the body (N); the depth follows from the inverse Duffing law.
    Force(Vector3<f64>),
}

/// The probe state of one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeState {
    /// `(x, y)` of the contact point on the top face `z = Lz` (m).
    pub point: Point2<f64>,
    /// The load.
    pub load: ProbeLoad,
}

/// What one update returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Response<'a> {
    /// The contact force (N), as the reference files report it: for `Depth`, the force the body
    /// exerts on the probe (`+z` for a probe pressed down); for `Force`, the applied force.
    pub force: Vector3<f64>,
    /// The penetration depth the update used (m).
    pub depth: f64,
    /// Displacement of every render vertex (m), in render-mesh order.
    pub displacements: &'a [Vector3<f64>],
}
