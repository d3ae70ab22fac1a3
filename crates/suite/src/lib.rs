//! The suite engine of skelbench: which methods run ([`Registry`]), every scene, load case and
//! method configuration run and scored against the finite-element reference ([`engine::run`]),
//! the scripted probe trajectory and the timing harness ([`timing`]), and the parameter
//! sweeps ([`sweep`], [`sweep_run`]). It depends on no method crate: the built-in methods are
//! registered by `skelbench-builtins`, and a family that trains or offers report tables does
//! so through the hooks of [`skelbench_method::MethodFactory`].
//!
//! Imports flow one way: [`engine`] -> [`stages`] -> [`settle`], [`score`], [`summary`],
//! [`vertices`], [`verdict`] -> [`result`], [`input`]; [`suite`] only re-exports.
//!
//! - [`Registry`]: the methods of a run; register one more with `.with(MyFactory)` (any
//!   [`skelbench_method::MethodFactory`]); see `crates/builtins/examples/custom_method.rs`.
//! - [`engine::run`]: every scene, load case and method configuration, in stages
//!   ([`stages`]): training, the static answers scored, force-depth curves, latency, the
//!   families' tables; its progress told to an [`observer::Observer`].
//! - [`result`]: the result types written into `results.json`.
//! - [`score`]: the scoring of one method's answers on one load case, which the run and
//!   `skelbench score` share; the metrics themselves are `skelbench_metrics`.
//! - [`vertices`]: the `skelbench-displacements` files (version 2) the run and `deform` write
//!   and `score` reads.
//! - [`timing`]: trajectory, latency, the counting allocator.
//! - [`sweep`]: sweep manifests and the evaluation of their points; [`sweep_run`]: the loop
//!   over the sweeps.

pub mod engine;
pub mod guard;
pub mod input;
pub mod load;
pub mod observer;
pub mod outside;
pub mod pin;
pub mod registry;
pub mod result;
pub mod score;
pub mod settle;
pub mod stages;
pub mod suite;
pub mod summary;
pub mod sweep;
pub mod sweep_run;
pub mod timed;
pub mod timing;
pub mod verdict;
pub mod vertices;

pub use engine::{run, run_observed, select};
pub use input::{SceneInput, Settings};
pub use registry::{Entry, Registry};
pub use result::SuiteResult;
pub use timing::{CountingAllocator, TrajectorySpec};
