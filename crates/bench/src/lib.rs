//! The comparison and report library of skelbench: the metrics of `DESIGN.md` against the
//! finite-element reference, the scripted probe trajectory and timing harness, calibration of
//! the frame-skeleton, charts, and the report writer behind `skelbench run`.
//!
//! - [`Registry`]: the methods of a run; register one more with `.with(MyFactory)` (any
//!   [`skelbench_method::MethodFactory`]); see `examples/custom_method.rs`.
//! - [`suite::run`]: every scene, load case and method configuration; [`report::write`]: the
//!   report folder (JSON, CSV, Markdown, charts, HTML, run information).
//! - [`metrics`]: the metrics as plain functions; [`timing`]: trajectory, latency, allocator.
//! - [`calibrate`]: Duffing and effective-stiffness fits, the `frame-cal` family.
//! - [`budget`]: the frame-skeleton's error budget by oracle substitution.
//! - [`vtu`]: per-vertex displacements as VTU for ParaView.
//! - [`compare`]: two reports compared metric by metric (accuracy tolerance, measured timing
//!   noise band); [`trend`]: the headline metrics across a folder of reports.
//! - [`folder`]: report folders written atomically under a lock, with a completion marker.

pub mod budget;
pub mod calibrate;
pub mod charts;
pub mod compare;
pub mod floor;
pub mod folder;
pub mod machine;
pub mod metrics;
pub mod registry;
pub mod report;
pub mod suite;
pub mod sweep;
pub mod sweep_charts;
pub mod timing;
pub mod trend;
pub mod vtu;

pub use registry::{Entry, Registry};
pub use suite::{run, select, SceneInput, Settings, SuiteResult};
pub use timing::{CountingAllocator, TrajectorySpec};
