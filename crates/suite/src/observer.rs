//! The progress of a run as it goes, told to an [`Observer`]: the binary draws a progress bar
//! from it; tests and library users pass [`Silent`]. The suite itself prints nothing.

use crate::sweep::SweepResult;

/// What a run tells its caller as it goes. Every method has a default that does nothing. The
/// run calls it from the threads of its parallel stages, hence `Sync`.
pub trait Observer: Sync {
    /// The run starts: `total` configurations will be measured (one per scene with a render
    /// mesh and entry).
    fn started(&self, total: u64) {
        let _ = total;
    }

    /// What runs now, e.g. `box FAMILY/CONFIG`, `box calibrating FAMILY/CONFIG` or
    /// `box tables of FAMILY/CONFIG`.
    fn working_on(&self, what: &str) {
        let _ = what;
    }

    /// One configuration on one scene is measured.
    fn measured(&self) {}

    /// The run is over.
    fn finished(&self) {}

    /// One sweep's points are evaluated ([`crate::sweep_run::run_sweeps`]).
    fn sweep_evaluated(&self, result: &SweepResult) {
        let _ = result;
    }
}

/// The observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}
