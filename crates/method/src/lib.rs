//! The interface every real-time method of the suite implements (`DESIGN.md`, "Methods"; the
//! methods in `README.md` and `crates/baselines/README.md`): build once for a scene and its
//! render mesh (precompute), then, per haptic update, take the probe state and return the
//! contact force and the displacement of every render vertex.
//!
//! A method comes in two parts: a [`MethodFactory`] (a name, the configurations it offers, and
//! `build`) and the built [`Method`] (the per-update state). The suite times `build` as
//! precompute and `update` as the per-update cost, and treats every registered factory alike,
//! built-in or not: a researcher adds a method by implementing both traits in a crate of their
//! own and registering the factory with the suite.
//!
//! Units are SI (m, N, s); z is up and the probe touches the top face `z = Lz`.

use nalgebra::{Point2, Vector3};
use skelbench_scene::{RenderMesh, Scene};

/// What the probe applies, one of the scene files' two load kinds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProbeLoad {
    /// `indent`: the rigid sphere's penetration depth (m, >= 0) below the undeformed top face.
    Depth(f64),
    /// `force`: the total force on the body (N), spread over the probe's footprint.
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
    /// The penetration depth the update used (m); for `Force`, the method's own estimate
    /// (`NaN` if the method has none).
    pub depth: f64,
    /// Displacement of every render vertex (m), in render-mesh order.
    pub displacements: &'a [Vector3<f64>],
}

/// Why a method could not be built or updated.
#[derive(Debug, thiserror::Error)]
pub enum MethodError {
    /// The method does not apply to this scene (for example the frame-skeleton's simple-hole
    /// condition); the suite records it as a failure with this cause.
    #[error("{method} does not apply: {cause}")]
    NotApplicable { method: String, cause: String },
    /// The configuration string is not one the factory offers.
    #[error("{method}: unknown configuration {config:?} (offered: {offered})")]
    UnknownConfiguration { method: String, config: String, offered: String },
    /// A bad probe state (non-finite, off the top face, negative depth).
    #[error("{method}: bad probe state: {cause}")]
    BadProbe { method: String, cause: String },
    /// The method's own computation failed (diverged, did not converge, non-finite output).
    #[error("{method} failed: {cause}")]
    Failed { method: String, cause: String },
}

/// A built method: the per-update state of one (scene, render mesh, configuration).
pub trait Method: Send {
    /// One haptic update. Should not allocate once warm: the suite times it.
    fn update(&mut self, probe: &ProbeState) -> Result<Response<'_>, MethodError>;

    /// Bytes held by the built method (its precomputed data), for the cost table.
    fn memory_bytes(&self) -> usize;

    /// The simulated time (s) one update advances, for a method that steps a dynamic model in
    /// time (one update is one tick of the haptic loop); `None`, the default, for a method
    /// whose every update is a static solution. The suite times a time-stepped method tick by
    /// tick, and measures its static accuracy after holding the probe still until the response
    /// stops changing, reporting the ticks that took (`skelbench-bench`'s `settle`).
    fn time_step(&self) -> Option<f64> {
        None
    }
}

/// Builds a [`Method`] for a scene; one per method family (for example `frame`, `green`,
/// `mass-spring`), each offering named configurations (readings, mesh resolutions, budgets).
pub trait MethodFactory: Send + Sync {
    /// The family's name, lower case, no spaces (`frame`, `green`, ...).
    fn name(&self) -> &str;

    /// The configurations this factory offers, by name; the first is the default.
    fn configurations(&self) -> Vec<String>;

    /// The configurations the default suite run (`skelbench run` without `--method`) times: by
    /// default all of them. A family whose finest configurations cost many milliseconds per
    /// update lists the others here; naming the family (`--method FAMILY`) or a configuration
    /// (`--method FAMILY/CONFIG`) reaches every one.
    fn suite_configurations(&self) -> Vec<String> {
        self.configurations()
    }

    /// How many updates of the suite's timed trajectory `config` is timed over, if not all of
    /// them: a configuration whose update costs milliseconds declares a fixed prefix (for
    /// example the first 1,000 updates) so that a run stays short and two runs time, and count
    /// failures over, exactly the same updates. The report names every configuration timed so.
    fn timed_prefix(&self, _config: &str) -> Option<usize> {
        None
    }

    /// Build (precompute) the method of `config` for `scene` and its render mesh.
    fn build(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError>;
}
