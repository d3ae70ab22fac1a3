//! The comparison and report library of skelbench: the metrics of `reports/README.md`
//! ("Metrics") against the finite-element reference, the scripted probe trajectory and timing
//! harness, calibration of the frame-skeleton, charts, and the report writer behind
//! `skelbench run`.
//!
//! - [`Registry`]: the methods of a run; register one more with `.with(MyFactory)` (any
//!   [`skelbench_method::MethodFactory`]); see `examples/custom_method.rs`.
//! - [`suite::run`]: every scene, load case and method configuration; [`report::write`]: the
//!   report folder (JSON, CSV, Markdown, charts, HTML, run information).
//! - [`metrics`]: the metrics as plain functions; [`timing`]: trajectory, latency, allocator.
//! - [`calibrate`]: Duffing and effective-stiffness fits, the `frame-cal` family.
//! - [`score`]: the scoring of one method's answers on one load case, which the run and
//!   `skelbench score` share.
//! - [`budget`]: the frame-skeleton's error budget by oracle substitution.
//! - [`vtu`]: per-vertex displacements as VTU for ParaView.
//! - [`compare`]: two reports compared metric by metric (accuracy tolerance, measured timing
//!   noise band); [`trend`]: the headline metrics across a folder of reports.
//! - [`html`], [`tex`], [`units`]: the report pages, tables as LaTeX, one unit per column.
//! - [`folder`]: report folders written atomically under a lock, with a completion marker.

pub mod budget;
pub mod calibrate;
pub mod chart_axes;
pub mod chart_data;
pub mod chart_style;
pub mod charts;
pub mod compare;
pub mod floor;
pub mod folder;
pub mod html;
pub mod machine;
pub mod metrics;
pub mod registry;
pub mod report;
pub mod score;
pub mod suite;
pub mod sweep;
pub mod sweep_charts;
pub mod tex;
pub mod timing;
pub mod trend;
pub mod trend_chart;
pub mod units;
pub mod vtu;

pub use registry::{Entry, Registry};
pub use suite::{run, select, SceneInput, Settings, SuiteResult};
pub use timing::{CountingAllocator, TrajectorySpec};
