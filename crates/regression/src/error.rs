//! [`RegressionError`]: why `compare` or `trend` could not read a report, a band file or a
//! folder of reports, or could not write their output; one line naming the file, the field
//! and what to do.

use std::path::PathBuf;

use skelbench_report::csv_files::CsvError;
use skelbench_scene::files::{ReadError, WriteError};

use crate::compare::{REPORT_FORMAT, REPORT_VERSION};

/// Why a report (or a folder of them, or a band file) could not be read, or the output of
/// `compare` or `trend` could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RegressionError {
    /// The report folder does not exist.
    #[error("{}: no such report folder", .0.display())]
    NoFolder(PathBuf),
    /// The folder of reports does not exist.
    #[error("{}: no such folder of reports", .0.display())]
    NoReports(PathBuf),
    /// A file every report has is missing.
    #[error("{}: not a skelbench report folder (no {file})", dir.display())]
    NotReport {
        /// The folder.
        dir: PathBuf,
        /// The file it lacks.
        file: String,
    },
    /// The folder lacks the completion marker.
    #[error("{}: not a complete report (no {} marker: the run that wrote it was interrupted or failed before finishing); rerun skelbench run", .0.display(), skelbench_report::folder::COMPLETE)]
    Incomplete(PathBuf),
    /// A file that could not be read (missing, not a regular file, too large, I/O).
    #[error(transparent)]
    Read(#[from] ReadError),
    /// A JSON file that does not parse as its type.
    #[error("{}: not {what}: {reason}", file.display())]
    Json {
        /// The file.
        file: PathBuf,
        /// What it should be (`JSON`, `a skelbench run.json`, ...).
        what: &'static str,
        /// The parser's reason, naming the field.
        reason: String,
    },
    /// `results.json` of another format.
    #[error("{}: not a {REPORT_FORMAT} file", .0.display())]
    NotReportFormat(PathBuf),
    /// `results.json` of another format version, or of none.
    #[error("{}: {}", file.display(), version_message(found.as_deref(), *newer))]
    Version {
        /// The file.
        file: PathBuf,
        /// Its `version` as JSON text, `None` where it has none.
        found: Option<String>,
        /// Whether it is newer than [`REPORT_VERSION`].
        newer: bool,
    },
    /// A CSV file of the report that does not read as its typed rows.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// A row key twice in one table.
    #[error("{}: line {line}: row {key} appears twice", file.display())]
    Duplicate {
        /// The file.
        file: PathBuf,
        /// The line of the second one.
        line: usize,
        /// The row.
        key: String,
    },
    /// A timing band file that is not one.
    #[error("{}: {what}", file.display())]
    Band {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// Reports from which no band can be measured.
    #[error("{0}")]
    Measure(String),
    /// A folder that cannot be listed.
    #[error("cannot list {}: {reason}", dir.display())]
    List {
        /// The folder.
        dir: PathBuf,
        /// The system's reason.
        reason: String,
    },
    /// A folder of reports without a report of this version.
    #[error("{}: {}", dir.display(), no_reports_message(*skipped, reason.as_deref()))]
    NoTrend {
        /// The folder.
        dir: PathBuf,
        /// Sub-folders skipped.
        skipped: usize,
        /// The first reason naming a format version, if one was skipped for it.
        reason: Option<String>,
    },
    /// A file of the output that could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// A chart that could not be drawn.
    #[error("chart {stem}: {reason}")]
    Chart {
        /// The chart's file stem.
        stem: String,
        /// Why.
        reason: String,
    },
}

fn version_message(found: Option<&str>, newer: bool) -> String {
    let reads = format!("this skelbench reads version {REPORT_VERSION}");
    match (found, newer) {
        (None, _) => format!("no report format version; {reads} (regenerate the report with skelbench run)"),
        (Some(v), true) => format!("report format version {v}; {reads} (a newer skelbench wrote it)"),
        (Some(v), false) => format!("report format version {v}; {reads} (regenerate the report with skelbench run)"),
    }
}

fn no_reports_message(skipped: usize, reason: Option<&str>) -> String {
    match reason {
        Some(r) => format!("no report folder of format version {REPORT_VERSION} in it ({skipped} skipped; {r})"),
        None => "no report folders in it (a report folder holds run.json, summary.csv and results.json)".into(),
    }
}

impl RegressionError {
    /// Why `trend` skips the folder rather than failing, for an error of a folder that is not a
    /// report of this version (a file missing, another format or version, no completion
    /// marker); `None` for every other error.
    pub fn skip_reason(&self) -> Option<String> {
        match self {
            RegressionError::NotReport { file, .. } => Some(format!("not a report folder (no {file})")),
            RegressionError::Incomplete(_) => Some(format!(
                "not a complete report (no {} marker: its run was interrupted or failed before finishing)",
                skelbench_report::folder::COMPLETE
            )),
            RegressionError::NotReportFormat(_) | RegressionError::Version { .. } => Some(self.to_string()),
            _ => None,
        }
    }

    /// The error of a JSON file `file` that is not `what`.
    pub(crate) fn json(file: &std::path::Path, what: &'static str, e: serde_json::Error) -> RegressionError {
        RegressionError::Json { file: file.to_owned(), what, reason: e.to_string() }
    }
}

/// A result of this crate.
pub type Result<T> = std::result::Result<T, RegressionError>;
