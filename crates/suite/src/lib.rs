//! The suite engine of skelbench: which methods run ([`Registry`]), every scene, load case and
//! method configuration run and scored against the finite-element reference ([`suite::run`]),
//! the scripted probe trajectory and the timing harness ([`timing`]), and the evaluation of
//! parameter sweeps ([`sweep`]). It depends on no method crate: the built-in methods are
//! registered by `skelbench-builtins`, and a family that trains (the calibrated
//! frame-skeleton) or offers an error budget does so through the hooks of
//! [`skelbench_method::MethodFactory`].
//!
//! - [`Registry`]: the methods of a run; register one more with `.with(MyFactory)` (any
//!   [`skelbench_method::MethodFactory`]); see `crates/builtins/examples/custom_method.rs`.
//! - [`suite::run`]: every scene, load case and method configuration, in stages
//!   ([`stages`]): training, the static answers scored, force-depth curves, latency, error
//!   budget.
//! - [`score`]: the scoring of one method's answers on one load case, which the run and
//!   `skelbench score` share; the metrics themselves are `skelbench_metrics`.
//! - [`timing`]: trajectory, latency, the counting allocator.
//! - [`sweep`]: sweep manifests and the evaluation of their points.

pub mod registry;
pub mod score;
pub mod stages;
pub mod suite;
pub mod sweep;
pub mod timing;
pub mod verdict;

pub use registry::{Entry, Registry};
pub use suite::{run, select, SceneInput, Settings, SuiteResult};
pub use timing::{CountingAllocator, TrajectorySpec};
