//! Every file a report can hold and the columns of each CSV file, as one JSON document
//! ([`columns_json`]) for readers in other languages: the Python reader
//! (`python/skelbench_report`) reads its column lists from the committed copy,
//! `python/skelbench_report/skelbench_report/columns.json`, which a test holds equal to this
//! (`SKELBENCH_BLESS=1 cargo test -p skelbench-report columns` rewrites it).

use serde_json::{json, Value};

use crate::csv_files::{
    header, AnchorRow, CostRow, CsvRow, FailureRow, MetricsRow, NoModelRow, PointRow, SummaryRow, SweepFailureRow, VerdictRow, CALIBRATION_LEADING,
    CALIBRATION_TRAILING,
};

/// The columns of the trend charts' data (`trend_SCENE.csv` of `skelbench trend`): one row per
/// metric, method and report.
pub const TREND_CHART_COLUMNS: [&str; 5] = ["metric", "method", "report", "value", "drawn_at_floor"];

/// The top-level files of a run's report beside its CSV files and `{id}.csv` method tables.
pub const RUN_FILES: [&str; 6] = [crate::folder::COMPLETE, "results.json", "run.json", "summary.md", "index.html", "calibration.csv"];

/// The top-level files of a sweep report beside its CSV files.
pub const SWEEP_FILES: [&str; 5] = [crate::folder::COMPLETE, "sweeps.json", "run.json", "summary.md", "index.html"];

fn table<T: CsvRow>() -> (String, Value) {
    let stem = T::FILE.trim_end_matches(".csv").to_string();
    (stem, json!({ "file": T::FILE, "columns": header::<T>(), "added_later": T::ADDED_LATER }))
}

/// The document: per kind of report its files and, per CSV file, its columns in order and the
/// columns added after the first reports of its format version (absent in older files).
pub fn columns_json() -> Value {
    let run: serde_json::Map<String, Value> =
        [table::<SummaryRow>(), table::<MetricsRow>(), table::<NoModelRow>(), table::<AnchorRow>(), table::<CostRow>(), table::<VerdictRow>(), table::<FailureRow>()]
            .into_iter()
            .collect();
    let sweep: serde_json::Map<String, Value> = [table::<PointRow>(), table::<SweepFailureRow>()].into_iter().collect();
    let files = |fixed: &[&str], tables: &serde_json::Map<String, Value>| -> Vec<String> {
        fixed.iter().map(|s| s.to_string()).chain(tables.values().map(|t| t["file"].as_str().unwrap_or_default().to_string())).collect()
    };
    json!({
        "format": crate::report::REPORT_FORMAT,
        "version": crate::report::REPORT_VERSION,
        "run": {
            "files": files(&RUN_FILES, &run),
            "tables": run,
            "calibration": { "file": "calibration.csv", "leading": CALIBRATION_LEADING, "trailing": CALIBRATION_TRAILING },
            "method_tables": "one {id}.csv per method table of the run (results.json scenes[].tables[].id): scene, then the table's own columns",
        },
        "sweep": { "format": crate::sweep_page::SWEEP_FORMAT, "version": crate::sweep_page::SWEEP_VERSION, "files": files(&SWEEP_FILES, &sweep), "tables": sweep },
        "trend": { "files": ["index.html"], "charts": "trend_SCENE.{svg,png,pdf,csv}", "chart_columns": TREND_CHART_COLUMNS },
    })
}

/// [`columns_json`] as the committed file's text (pretty, one trailing newline).
pub fn columns_json_text() -> String {
    serde_json::to_string_pretty(&columns_json()).expect("JSON") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed copy the Python reader reads.
    fn committed() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../python/skelbench_report/skelbench_report/columns.json")
    }

    #[test]
    fn columns_json_is_the_committed_one() {
        let text = columns_json_text();
        if std::env::var_os("SKELBENCH_BLESS").is_some() {
            std::fs::write(committed(), &text).unwrap();
        }
        let found = std::fs::read_to_string(committed()).unwrap_or_default();
        assert!(
            found == text,
            "{} differs from the columns the report writes; regenerate it with SKELBENCH_BLESS=1 cargo test -p skelbench-report columns",
            committed().display()
        );
    }
}
