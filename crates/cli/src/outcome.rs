//! The overall result of a command, which decides its exit code.

use std::process::ExitCode;

/// The worst thing a command met, in increasing order of severity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// Everything valid and fresh: exit 0.
    Ok,
    /// `compare` (or `run --baseline`) found a regression: exit 3. Below the input problems,
    /// which make a comparison moot.
    Regression,
    /// A render mesh or reference missing or stale: exit 1.
    NeedsRegeneration,
    /// Invalid input: exit 2.
    BadInput,
}

impl Outcome {
    /// The process exit code.
    pub fn exit_code(self) -> ExitCode {
        ExitCode::from(match self {
            Outcome::Ok => 0,
            Outcome::NeedsRegeneration => 1,
            Outcome::BadInput => 2,
            Outcome::Regression => 3,
        })
    }
}
