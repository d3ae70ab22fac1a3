//! Every method built into skelbench, registered in one place ([`registry`]): the only crate
//! besides the binary that depends on the method crates. The suite (`skelbench-suite`) runs
//! whatever a [`Registry`] holds and special-cases none of them.
//!
//! ```
//! let registry = skelbench_builtins::registry();
//! let names: Vec<String> = registry.entries(&[], &[]).unwrap().iter().map(|e| e.label()).collect();
//! assert!(names.contains(&"frame/paper".to_string()));
//! assert!(names.contains(&"frame-cal/corrected".to_string()));
//! assert!(names.contains(&"zero/field".to_string()));
//! ```

use skelbench_suite::Registry;

/// The built-in methods, in the report's order: the frame-skeleton with its presets
/// (`skelbench_frame::PRESETS`), the calibrated frame-skeleton `frame-cal` (which trains on the
/// run's training load cases), the floor `zero/field` (predicts no motion), and the baselines:
/// the half-space, Green's functions of the holed solid, and mass-spring.
pub fn registry() -> Registry {
    Registry::new()
        .with(skelbench_frame::FrameFactory)
        .with(skelbench_frame::CalibratedFrameFactory)
        .with(skelbench_method::zero::ZeroFactory)
        .with(skelbench_baselines::HalfSpaceFactory)
        .with(skelbench_baselines::GreenFactory)
        .with(skelbench_baselines::MassSpringFactory)
        .with(skelbench_subtract::SubtractFactory)
}
