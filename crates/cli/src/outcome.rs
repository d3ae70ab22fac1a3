//! The overall result of a command, which decides its exit code.

use std::process::ExitCode;

use skelbench_report::folder::FolderError;
use skelbench_scene::files::WriteError;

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
    /// skelbench could not write one of its own files (disk full, permissions, file too
    /// large): exit 4. Neither the input's fault nor a method's.
    IoError,
}

impl Outcome {
    /// The process exit code.
    pub fn exit_code(self) -> ExitCode {
        ExitCode::from(match self {
            Outcome::Ok => 0,
            Outcome::NeedsRegeneration => 1,
            Outcome::BadInput => 2,
            Outcome::Regression => 3,
            Outcome::IoError => 4,
        })
    }
}

/// The outcome of a command that failed with `e`: [`Outcome::IoError`] when skelbench could
/// not write one of its files (a [`WriteError`] anywhere in the chain), else
/// [`Outcome::BadInput`].
pub fn of_error(e: &anyhow::Error) -> Outcome {
    let write = e.chain().any(|c| {
        c.is::<WriteError>() || c.downcast_ref::<FolderError>().is_some_and(|f| matches!(f, FolderError::Write(_)))
    });
    if write { Outcome::IoError } else { Outcome::BadInput }
}
