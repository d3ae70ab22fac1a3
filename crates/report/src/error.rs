//! What can go wrong while a report is written: skelbench could not write one of its files
//! (the input's fault it is not; `skelbench` exits 4), or it could not render a table or a
//! chart of what it measured (its own failure; the binary reports it as a write error of the
//! report folder, exit 4).

use skelbench_scene::files::WriteError;

/// An error of the report writers.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file of the report could not be written (disk full, permissions, ...).
    #[error(transparent)]
    Write(#[from] WriteError),
    /// A table or chart could not be rendered.
    #[error("{what}: {message}")]
    Render {
        /// The table or chart.
        what: String,
        /// What failed.
        message: String,
    },
}

impl ReportError {
    /// A rendering failure of `what`.
    pub fn render(what: impl Into<String>, message: impl std::fmt::Display) -> ReportError {
        ReportError::Render { what: what.into(), message: message.to_string() }
    }
}

impl From<serde_json::Error> for ReportError {
    fn from(e: serde_json::Error) -> ReportError {
        ReportError::render("JSON", e)
    }
}

/// The report writers' result.
pub type Result<T, E = ReportError> = std::result::Result<T, E>;
