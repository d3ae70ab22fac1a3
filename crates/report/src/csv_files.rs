//! The CSV files of a report, one typed row per file (`reports/README.md`, "Columns"): each row
//! struct is the one definition of its file's columns (their names through serde renames, their
//! order the field order), written by [`crate::report::write`] and [`crate::sweep_page::write`]
//! and read back through the same type by `skelbench compare`, `skelbench trend` and the tests
//! ([`read_rows`]). The header of a file is [`header`] of its row type.
//!
//! Cells keep the formats of format version 2: numbers as `{:e}` (shortest round trip, `2.5e-4`)
//! and an empty cell for none ([`sci`]), lists joined by `;` ([`list`]), integers and `true` /
//! `false` as they print. `calibration.csv` has, between its fixed columns, one column per
//! fitted value of the families that trained in the run ([`CalibrationTable`]); the method
//! tables' `{id}.csv` (the frame-skeleton's `budget.csv`) take their columns from their
//! [`skelbench_method::MethodTable`].

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use skelbench_scene::files::write_atomic;

use crate::error::{ReportError, Result};

/// A row of one CSV file of a report.
pub trait CsvRow: Serialize + DeserializeOwned + Default {
    /// The file's name in the report folder.
    const FILE: &'static str;
    /// Columns added after the first reports of format version 2 were written: a reader fills
    /// them with their default (empty) where an older file lacks them; every other column must
    /// be in the header.
    const ADDED_LATER: &'static [&'static str] = &[];
}

/// `Option<f64>` cells: `{:e}` (shortest round trip), empty for none.
pub mod sci {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes `{:e}`, or an empty cell.
    pub fn serialize<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match x {
            Some(x) => s.serialize_str(&format!("{x:e}")),
            None => s.serialize_str(""),
        }
    }

    /// Reads a number, or none from an empty cell.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        let cell = String::deserialize(d)?;
        let cell = cell.trim();
        if cell.is_empty() {
            return Ok(None);
        }
        cell.parse::<f64>().map(Some).map_err(|_| serde::de::Error::custom(format!("{cell:?} is not a number")))
    }
}

/// `f64` cells that always hold a number, written as `{:e}`.
pub mod sci_value {
    use serde::{Deserializer, Serializer};

    /// Writes `{:e}`.
    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{x:e}"))
    }

    /// Reads a number; an empty cell is refused.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        super::sci::deserialize(d)?.ok_or_else(|| serde::de::Error::custom("an empty cell where a number is due"))
    }
}

/// `Vec<String>` cells: the names joined by `;`, empty for none.
pub mod list {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes the names joined by `;`.
    pub fn serialize<S: Serializer>(v: &[String], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&v.join(";"))
    }

    /// Reads `;`-separated names; an empty cell is an empty list.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<String>, D::Error> {
        let cell = String::deserialize(d)?;
        Ok(if cell.is_empty() { Vec::new() } else { cell.split(';').map(String::from).collect() })
    }
}

/// The header of `T`'s file: its field names in order, as serde names them.
pub fn header<T: CsvRow>() -> Vec<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(T::default()).expect("a default row serializes");
    let bytes = w.into_inner().expect("in-memory CSV");
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    r.headers().expect("the header just written").iter().map(String::from).collect()
}

/// The CSV text of a header and rows of cells (fields quoted where needed).
pub(crate) fn cells_to_csv(what: &str, header: &[String], rows: &[Vec<String>]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(|e| ReportError::render(what, e))?;
    for r in rows {
        w.write_record(r).map_err(|e| ReportError::render(what, e))?;
    }
    w.into_inner().map_err(|e| ReportError::render(what, e.error()))
}

/// The CSV text of `rows`: [`header`] of `T`, then one line per row (the header also when
/// there is no row).
pub fn to_csv<T: CsvRow>(rows: &[T]) -> Result<Vec<u8>> {
    let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
    w.write_record(header::<T>()).map_err(|e| ReportError::render(T::FILE, e))?;
    for r in rows {
        w.serialize(r).map_err(|e| ReportError::render(T::FILE, e))?;
    }
    w.into_inner().map_err(|e| ReportError::render(T::FILE, e.error()))
}

/// Writes `rows` as `dir/T::FILE` through a temporary file ([`write_atomic`]).
pub fn write_rows<T: CsvRow>(dir: &Path, rows: &[T]) -> Result<()> {
    write_atomic(&dir.join(T::FILE), &to_csv(rows)?)?;
    Ok(())
}

/// The cells of one row, in [`header`] order.
pub fn cells<T: CsvRow>(row: &T) -> Vec<String> {
    let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
    w.serialize(row).expect("a row serializes");
    let bytes = w.into_inner().expect("in-memory CSV");
    let mut r = csv::ReaderBuilder::new().has_headers(false).from_reader(bytes.as_slice());
    r.records().next().and_then(|x| x.ok()).map_or_else(Vec::new, |rec| rec.iter().map(String::from).collect())
}

/// Why a CSV file of a report cannot be read: one line naming the file, and the line and column
/// where there is one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CsvError {
    /// The header lacks columns of the row type.
    #[error("{}: no column {} (not a version-2 {}; regenerate the report with skelbench run)", file.display(), missing.join(", "), name)]
    Columns {
        /// The file.
        file: PathBuf,
        /// Its name in a report folder.
        name: String,
        /// The columns missing.
        missing: Vec<String>,
    },
    /// No header line, or a line that is not CSV.
    #[error("{}: {what}", file.display())]
    Syntax {
        /// The file.
        file: PathBuf,
        /// What is wrong, with the line.
        what: String,
    },
    /// A cell that does not read as its column's type.
    #[error("{}: line {line}: column {column}: {what}", file.display())]
    Cell {
        /// The file.
        file: PathBuf,
        /// The line (the header is line 1).
        line: u64,
        /// The column.
        column: String,
        /// What is wrong with the cell.
        what: String,
    },
}

/// The columns of `T` that `found` (a file's header) lacks, but those of [`CsvRow::ADDED_LATER`].
pub fn missing_columns<T: CsvRow>(found: &[String]) -> Vec<String> {
    header::<T>().into_iter().filter(|c| !found.contains(c) && !T::ADDED_LATER.contains(&c.as_str())).collect()
}

/// Reads the CSV text `bytes` of the file `path` as rows of `T`: the header must hold every
/// column of `T` (but those added later, read as empty); columns it does not know are ignored.
pub fn read_rows<T: CsvRow>(path: &Path, bytes: &[u8]) -> std::result::Result<Vec<T>, CsvError> {
    let mut r = csv::Reader::from_reader(bytes);
    let syntax = |what: String| CsvError::Syntax { file: path.to_owned(), what };
    let found: Vec<String> = r.headers().map_err(|e| syntax(format!("no header line ({e})")))?.iter().map(String::from).collect();
    let missing = missing_columns::<T>(&found);
    if !missing.is_empty() {
        return Err(CsvError::Columns { file: path.to_owned(), name: T::FILE.into(), missing });
    }
    let names = csv::StringRecord::from(found.clone());
    let mut out = Vec::new();
    for (n, rec) in r.records().enumerate() {
        let line = n as u64 + 2;
        let rec = rec.map_err(|e| syntax(format!("line {line}: not CSV ({e})")))?;
        let row = rec.deserialize::<T>(Some(&names)).map_err(|e| match e.kind() {
            csv::ErrorKind::Deserialize { err, .. } => {
                let what = err.kind().to_string();
                // The cell functions of this module ([`sci`]) name the cell, not its column: the
                // column is the first whose cell the message names.
                let k = err.field().map(|k| k as usize).or_else(|| rec.iter().position(|c| what == format!("{:?} is not a number", c.trim())));
                CsvError::Cell { file: path.to_owned(), line, column: k.and_then(|k| found.get(k)).cloned().unwrap_or_else(|| "?".into()), what }
            }
            _ => syntax(format!("line {line}: {e}")),
        })?;
        out.push(row);
    }
    Ok(out)
}

/// `summary.csv`: one row per scene and method, the headline figures.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    pub scene: String,
    pub method: String,
    pub built: bool,
    pub steps_evaluated: usize,
    pub steps_total: usize,
    #[serde(with = "sci")]
    pub rel_l2_mean: Option<f64>,
    #[serde(with = "sci")]
    pub rel_l2_worst: Option<f64>,
    #[serde(with = "sci")]
    pub dent_rel_l2_mean: Option<f64>,
    #[serde(with = "sci")]
    pub dent_rel_l2_worst: Option<f64>,
    #[serde(with = "sci")]
    pub far_rel_l2_mean: Option<f64>,
    #[serde(with = "sci")]
    pub max_error_mean: Option<f64>,
    #[serde(with = "sci")]
    pub contact_error_mean: Option<f64>,
    #[serde(with = "sci")]
    pub anchor_error_mean: Option<f64>,
    #[serde(with = "sci")]
    pub force_error_mean: Option<f64>,
    #[serde(with = "sci")]
    pub force_error_worst: Option<f64>,
    #[serde(with = "sci")]
    pub stiffness_error_mean: Option<f64>,
    #[serde(with = "sci")]
    pub stiffness_error_worst: Option<f64>,
    #[serde(with = "sci")]
    pub rms_over_peak_mean: Option<f64>,
    #[serde(rename = "median_update_s", with = "sci")]
    pub median_update: Option<f64>,
    #[serde(rename = "p999_update_s", with = "sci")]
    pub p999_update: Option<f64>,
    #[serde(with = "sci")]
    pub held_out_rel_l2: Option<f64>,
    #[serde(with = "sci")]
    pub held_out_force_error: Option<f64>,
    /// Whether it meets the use's targets within its budget (none in reports written before
    /// the verdict per use, which had one `meets_targets`).
    #[serde(default)]
    pub meets_hand: Option<bool>,
    #[serde(default)]
    pub meets_eye: Option<bool>,
    #[serde(default)]
    pub meets_both: Option<bool>,
    #[serde(with = "list")]
    pub uninformative: Vec<String>,
    pub first_failure: String,
    /// Whether the row is an outside entry (answers scored by skelbench, cost declared by its
    /// authors; `skelbench merge`); none in reports written before outside entries.
    #[serde(default)]
    pub outside: Option<bool>,
}

impl CsvRow for SummaryRow {
    const FILE: &'static str = "summary.csv";
    const ADDED_LATER: &'static [&'static str] = &["meets_hand", "meets_eye", "meets_both", "outside"];
}

/// `metrics.csv`: one row per scene, load, step and method, every error of the step.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MetricsRow {
    pub scene: String,
    pub load: String,
    pub kind: String,
    pub step: usize,
    #[serde(rename = "depth_m", with = "sci")]
    pub depth: Option<f64>,
    pub method: String,
    pub role: String,
    #[serde(with = "sci")]
    pub rel_l2: Option<f64>,
    #[serde(with = "sci")]
    pub dent_rel_l2: Option<f64>,
    #[serde(with = "sci")]
    pub far_rel_l2: Option<f64>,
    pub dent_vertices: Option<usize>,
    #[serde(with = "sci")]
    pub max_error: Option<f64>,
    pub max_error_at: Option<usize>,
    #[serde(with = "sci")]
    pub contact_error: Option<f64>,
    pub contact_vertex: Option<usize>,
    #[serde(with = "sci")]
    pub anchor_error: Option<f64>,
    #[serde(with = "sci")]
    pub rms_over_peak: Option<f64>,
    #[serde(rename = "reference_peak_m", with = "sci")]
    pub reference_peak: Option<f64>,
    #[serde(rename = "force_x_n", with = "sci")]
    pub force_x: Option<f64>,
    #[serde(rename = "force_y_n", with = "sci")]
    pub force_y: Option<f64>,
    #[serde(rename = "force_z_n", with = "sci")]
    pub force_z: Option<f64>,
    #[serde(rename = "reference_force_x_n", with = "sci")]
    pub reference_force_x: Option<f64>,
    #[serde(rename = "reference_force_y_n", with = "sci")]
    pub reference_force_y: Option<f64>,
    #[serde(rename = "reference_force_z_n", with = "sci")]
    pub reference_force_z: Option<f64>,
    #[serde(with = "sci")]
    pub force_error: Option<f64>,
    #[serde(with = "sci")]
    pub stiffness_error: Option<f64>,
    /// The reference's resolution of each metric at the step (none in reports written before
    /// it was recorded).
    #[serde(default, with = "sci")]
    pub rel_l2_resolution: Option<f64>,
    #[serde(default, with = "sci")]
    pub dent_rel_l2_resolution: Option<f64>,
    #[serde(default, with = "sci")]
    pub force_resolution: Option<f64>,
    #[serde(default, with = "sci")]
    pub stiffness_resolution: Option<f64>,
    #[serde(default)]
    pub resolution_basis: String,
    pub inverted_triangles: usize,
    pub settle_ticks: Option<u64>,
    #[serde(with = "list")]
    pub uninformative: Vec<String>,
    pub failure: String,
    pub vertices_file: String,
}

impl CsvRow for MetricsRow {
    const FILE: &'static str = "metrics.csv";
    const ADDED_LATER: &'static [&'static str] =
        &["rel_l2_resolution", "dent_rel_l2_resolution", "force_resolution", "stiffness_resolution", "resolution_basis"];
}

/// `no_model.csv`: one row per scene, load and step, what predicting no motion scores.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NoModelRow {
    pub scene: String,
    pub load: String,
    pub step: usize,
    #[serde(rename = "depth_m", with = "sci")]
    pub depth: Option<f64>,
    #[serde(with = "sci")]
    pub rel_l2: Option<f64>,
    #[serde(with = "sci")]
    pub dent_rel_l2: Option<f64>,
    #[serde(with = "sci")]
    pub far_rel_l2: Option<f64>,
    #[serde(with = "sci")]
    pub max_error: Option<f64>,
    #[serde(with = "sci")]
    pub contact_error: Option<f64>,
    #[serde(with = "sci")]
    pub anchor_error: Option<f64>,
    #[serde(with = "sci")]
    pub force_error: Option<f64>,
    #[serde(with = "sci")]
    pub stiffness_error: Option<f64>,
}

impl CsvRow for NoModelRow {
    const FILE: &'static str = "no_model.csv";
}

/// `anchors.csv`: one row per anchor, step and method.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct AnchorRow {
    pub scene: String,
    pub load: String,
    pub step: usize,
    pub method: String,
    pub feature: usize,
    pub vertex: usize,
    pub kind: String,
    pub hole: Option<usize>,
    #[serde(with = "sci_value")]
    pub error: f64,
    #[serde(rename = "reference_m", with = "sci_value")]
    pub reference: f64,
}

impl CsvRow for AnchorRow {
    const FILE: &'static str = "anchors.csv";
}

/// `cost.csv`: one row per scene and method, precompute, memory, latency.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CostRow {
    pub scene: String,
    pub method: String,
    #[serde(rename = "precompute_s", with = "sci")]
    pub precompute: Option<f64>,
    pub memory_bytes: Option<u64>,
    pub heap_retained_bytes: Option<u64>,
    pub heap_peak_bytes: Option<u64>,
    pub trajectory_updates: Option<usize>,
    pub timed_updates: Option<usize>,
    pub timed_prefix: Option<usize>,
    pub warmup_updates: Option<usize>,
    pub succeeded_updates: Option<usize>,
    pub failed_updates: Option<usize>,
    pub contact_moves: Option<usize>,
    #[serde(rename = "median_s", with = "sci")]
    pub median: Option<f64>,
    #[serde(rename = "p99_s", with = "sci")]
    pub p99: Option<f64>,
    #[serde(rename = "p999_s", with = "sci")]
    pub p999: Option<f64>,
    #[serde(rename = "max_s", with = "sci")]
    pub max: Option<f64>,
    #[serde(rename = "rate_hz", with = "sci")]
    pub rate: Option<f64>,
    pub over_1ms: Option<usize>,
    pub within_1khz_p999: Option<bool>,
    /// Timing rounds ([`skelbench_suite::timing::Rounds`]).
    #[serde(default)]
    pub rounds: Option<usize>,
    /// The coverage of the intervals below (0.969 for six rounds).
    #[serde(default, with = "sci")]
    pub interval_coverage: Option<f64>,
    #[serde(default, rename = "median_s_lo", with = "sci")]
    pub median_lo: Option<f64>,
    #[serde(default, rename = "median_s_hi", with = "sci")]
    pub median_hi: Option<f64>,
    #[serde(default, rename = "p99_s_lo", with = "sci")]
    pub p99_lo: Option<f64>,
    #[serde(default, rename = "p99_s_hi", with = "sci")]
    pub p99_hi: Option<f64>,
    #[serde(default, rename = "p999_s_lo", with = "sci")]
    pub p999_lo: Option<f64>,
    #[serde(default, rename = "p999_s_hi", with = "sci")]
    pub p999_hi: Option<f64>,
    /// Counted work per timed update ([`skelbench_method::work`]): mean and largest.
    #[serde(default, with = "sci")]
    pub update_flops_mean: Option<f64>,
    #[serde(default, with = "sci")]
    pub update_bytes_read_mean: Option<f64>,
    #[serde(default, with = "sci")]
    pub update_bytes_written_mean: Option<f64>,
    #[serde(default)]
    pub update_flops_max: Option<u64>,
    #[serde(default)]
    pub update_bytes_read_max: Option<u64>,
    #[serde(default)]
    pub update_bytes_written_max: Option<u64>,
    /// Counted work of the precompute.
    #[serde(default)]
    pub precompute_flops: Option<u64>,
    #[serde(default)]
    pub precompute_bytes_read: Option<u64>,
    #[serde(default)]
    pub precompute_bytes_written: Option<u64>,
}

impl CsvRow for CostRow {
    const FILE: &'static str = "cost.csv";
    const ADDED_LATER: &'static [&'static str] = &[
        "rounds",
        "interval_coverage",
        "median_s_lo",
        "median_s_hi",
        "p99_s_lo",
        "p99_s_hi",
        "p999_s_lo",
        "p999_s_hi",
        "update_flops_mean",
        "update_bytes_read_mean",
        "update_bytes_written_mean",
        "update_flops_max",
        "update_bytes_read_max",
        "update_bytes_written_max",
        "precompute_flops",
        "precompute_bytes_read",
        "precompute_bytes_written",
    ];
}

/// Per metric of a verdict: the chosen configuration's worst error, the reference's resolution
/// at that step and the margin (fractions).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MetricCells {
    pub worst: Option<f64>,
    pub resolution: Option<f64>,
    pub margin: Option<f64>,
}

/// Per metric of a verdict: the nearest configuration, its worst error, the resolution there,
/// the configurations tied with it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NearestCells {
    pub label: String,
    pub worst: Option<f64>,
    pub resolution: Option<f64>,
    pub tied: Vec<String>,
}

/// `verdict.csv`: one row per scene and use.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct VerdictRow {
    pub scene: String,
    #[serde(rename = "use")]
    pub use_: String,
    #[serde(rename = "budget_s", with = "sci")]
    pub budget: Option<f64>,
    #[serde(with = "sci")]
    pub field_target: Option<f64>,
    #[serde(with = "sci")]
    pub dent_target: Option<f64>,
    #[serde(with = "sci")]
    pub force_target: Option<f64>,
    #[serde(with = "sci")]
    pub stiffness_target: Option<f64>,
    pub judged: usize,
    pub meeting: usize,
    pub cheapest: String,
    #[serde(rename = "cheapest_p999_s", with = "sci")]
    pub cheapest_p999: Option<f64>,
    pub cheapest_memory_bytes: Option<u64>,
    #[serde(rename = "cheapest_precompute_s", with = "sci")]
    pub cheapest_precompute: Option<f64>,
    #[serde(with = "sci")]
    pub rel_l2_worst: Option<f64>,
    #[serde(with = "sci")]
    pub rel_l2_resolution: Option<f64>,
    #[serde(with = "sci")]
    pub rel_l2_margin: Option<f64>,
    #[serde(with = "sci")]
    pub dent_rel_l2_worst: Option<f64>,
    #[serde(with = "sci")]
    pub dent_rel_l2_resolution: Option<f64>,
    #[serde(with = "sci")]
    pub dent_rel_l2_margin: Option<f64>,
    #[serde(with = "sci")]
    pub force_error_worst: Option<f64>,
    #[serde(with = "sci")]
    pub force_error_resolution: Option<f64>,
    #[serde(with = "sci")]
    pub force_error_margin: Option<f64>,
    #[serde(with = "sci")]
    pub stiffness_error_worst: Option<f64>,
    #[serde(with = "sci")]
    pub stiffness_error_resolution: Option<f64>,
    #[serde(with = "sci")]
    pub stiffness_error_margin: Option<f64>,
    pub binding_metric: String,
    #[serde(with = "sci")]
    pub binding_margin: Option<f64>,
    pub runner_up: String,
    #[serde(rename = "runner_up_p999_s", with = "sci")]
    pub runner_up_p999: Option<f64>,
    pub runner_up_binding_metric: String,
    #[serde(with = "sci")]
    pub runner_up_binding_margin: Option<f64>,
    #[serde(with = "list")]
    pub at_target: Vec<String>,
    pub nearest_field: String,
    #[serde(with = "sci")]
    pub nearest_field_worst: Option<f64>,
    #[serde(with = "sci")]
    pub nearest_field_resolution: Option<f64>,
    #[serde(with = "list")]
    pub nearest_field_tied: Vec<String>,
    pub nearest_dent: String,
    #[serde(with = "sci")]
    pub nearest_dent_worst: Option<f64>,
    #[serde(with = "sci")]
    pub nearest_dent_resolution: Option<f64>,
    #[serde(with = "list")]
    pub nearest_dent_tied: Vec<String>,
    pub nearest_force: String,
    #[serde(with = "sci")]
    pub nearest_force_worst: Option<f64>,
    #[serde(with = "sci")]
    pub nearest_force_resolution: Option<f64>,
    #[serde(with = "list")]
    pub nearest_force_tied: Vec<String>,
    pub nearest_stiffness: String,
    #[serde(with = "sci")]
    pub nearest_stiffness_worst: Option<f64>,
    #[serde(with = "sci")]
    pub nearest_stiffness_resolution: Option<f64>,
    #[serde(with = "list")]
    pub nearest_stiffness_tied: Vec<String>,
}

impl CsvRow for VerdictRow {
    const FILE: &'static str = "verdict.csv";
}

impl VerdictRow {
    /// Sets the cells of one metric's worst error, resolution and margin (`Metric::ALL` order:
    /// field, dent, force, stiffness).
    pub fn set_metric(&mut self, k: usize, c: MetricCells) {
        let (w, r, m) = match k {
            0 => (&mut self.rel_l2_worst, &mut self.rel_l2_resolution, &mut self.rel_l2_margin),
            1 => (&mut self.dent_rel_l2_worst, &mut self.dent_rel_l2_resolution, &mut self.dent_rel_l2_margin),
            2 => (&mut self.force_error_worst, &mut self.force_error_resolution, &mut self.force_error_margin),
            _ => (&mut self.stiffness_error_worst, &mut self.stiffness_error_resolution, &mut self.stiffness_error_margin),
        };
        (*w, *r, *m) = (c.worst, c.resolution, c.margin);
    }

    /// Sets the cells of one metric's nearest configuration (`Metric::ALL` order).
    pub fn set_nearest(&mut self, k: usize, n: NearestCells) {
        let (l, w, r, t) = match k {
            0 => (&mut self.nearest_field, &mut self.nearest_field_worst, &mut self.nearest_field_resolution, &mut self.nearest_field_tied),
            1 => (&mut self.nearest_dent, &mut self.nearest_dent_worst, &mut self.nearest_dent_resolution, &mut self.nearest_dent_tied),
            2 => (&mut self.nearest_force, &mut self.nearest_force_worst, &mut self.nearest_force_resolution, &mut self.nearest_force_tied),
            _ => (
                &mut self.nearest_stiffness,
                &mut self.nearest_stiffness_worst,
                &mut self.nearest_stiffness_resolution,
                &mut self.nearest_stiffness_tied,
            ),
        };
        (*l, *w, *r, *t) = (n.label, n.worst, n.resolution, n.tied);
    }

    /// The target of one metric (`Metric::ALL` order), `None` where the use does not judge it.
    pub fn set_target(&mut self, k: usize, t: Option<f64>) {
        *match k {
            0 => &mut self.field_target,
            1 => &mut self.dent_target,
            2 => &mut self.force_target,
            _ => &mut self.stiffness_target,
        } = t;
    }
}

/// `failures.csv` of a run: every failure with its cause.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FailureRow {
    pub scene: String,
    pub method: String,
    pub stage: String,
    pub load: String,
    pub step: Option<usize>,
    pub cause: String,
}

impl CsvRow for FailureRow {
    const FILE: &'static str = "failures.csv";
}

/// `calibration.csv`: the fixed columns before and after the fitted values.
pub const CALIBRATION_LEADING: [&str; 2] = ["scene", "calibrated"];
/// `calibration.csv`: the columns after the fitted values.
pub const CALIBRATION_TRAILING: [&str; 3] = ["train loads", "held-out rel. L2: base / calibrated", "held-out force error: base / calibrated"];

/// One trained configuration of `calibration.csv`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CalibrationRow {
    pub scene: String,
    pub calibrated: String,
    /// The cells of [`CalibrationTable::parameters`], in order (`-` where it has none).
    pub parameters: Vec<String>,
    /// The training loads, joined by `, `.
    pub train_loads: String,
    /// `base / calibrated`, percentages.
    pub held_out_rel_l2: String,
    pub held_out_force_error: String,
}

/// `calibration.csv`: [`CALIBRATION_LEADING`], one column per fitted value of the families that
/// trained in the run (the family's names for the file, in order of first appearance; none when
/// no configuration trained), then [`CALIBRATION_TRAILING`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CalibrationTable {
    pub parameters: Vec<String>,
    pub rows: Vec<CalibrationRow>,
}

impl CalibrationTable {
    /// The file's name.
    pub const FILE: &'static str = "calibration.csv";

    /// The header.
    pub fn header(&self) -> Vec<String> {
        CALIBRATION_LEADING.iter().map(|s| s.to_string()).chain(self.parameters.iter().cloned()).chain(CALIBRATION_TRAILING.iter().map(|s| s.to_string())).collect()
    }

    /// The cells of each row, in [`CalibrationTable::header`] order.
    pub fn cells(&self) -> Vec<Vec<String>> {
        self.rows
            .iter()
            .map(|r| {
                let mut v = vec![r.scene.clone(), r.calibrated.clone()];
                v.extend(r.parameters.iter().cloned());
                v.extend([r.train_loads.clone(), r.held_out_rel_l2.clone(), r.held_out_force_error.clone()]);
                v
            })
            .collect()
    }

    /// Writes `dir/calibration.csv`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        write_atomic(&dir.join(Self::FILE), &cells_to_csv(Self::FILE, &self.header(), &self.cells())?)?;
        Ok(())
    }

    /// Reads the CSV text of `path`: the fixed columns must lead and end the header; what lies
    /// between are the fitted values.
    pub fn read(path: &Path, bytes: &[u8]) -> std::result::Result<CalibrationTable, CsvError> {
        let mut r = csv::Reader::from_reader(bytes);
        let syntax = |what: String| CsvError::Syntax { file: path.to_owned(), what };
        let found: Vec<String> = r.headers().map_err(|e| syntax(format!("no header line ({e})")))?.iter().map(String::from).collect();
        let (lead, trail) = (CALIBRATION_LEADING.len(), CALIBRATION_TRAILING.len());
        let fixed_ok = found.len() >= lead + trail
            && found[..lead].iter().zip(CALIBRATION_LEADING).all(|(a, b)| a == b)
            && found[found.len() - trail..].iter().zip(CALIBRATION_TRAILING).all(|(a, b)| a == b);
        if !fixed_ok {
            let missing = CALIBRATION_LEADING.iter().chain(&CALIBRATION_TRAILING).filter(|c| !found.iter().any(|f| f == *c)).map(|c| c.to_string()).collect::<Vec<_>>();
            if !missing.is_empty() {
                return Err(CsvError::Columns { file: path.to_owned(), name: Self::FILE.into(), missing });
            }
            return Err(syntax(format!("the header must begin with {} and end with {}", CALIBRATION_LEADING.join(", "), CALIBRATION_TRAILING.join(", "))));
        }
        let parameters = found[lead..found.len() - trail].to_vec();
        let mut rows = Vec::new();
        for (n, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| syntax(format!("line {}: not CSV ({e})", n + 2)))?;
            let c: Vec<String> = rec.iter().map(String::from).collect();
            let k = c.len();
            rows.push(CalibrationRow {
                scene: c[0].clone(),
                calibrated: c[1].clone(),
                parameters: c[lead..k - trail].to_vec(),
                train_loads: c[k - 3].clone(),
                held_out_rel_l2: c[k - 2].clone(),
                held_out_force_error: c[k - 1].clone(),
            });
        }
        Ok(CalibrationTable { parameters, rows })
    }
}

/// `points.csv` of the sweep report: every point and method.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PointRow {
    pub sweep: String,
    pub point: usize,
    pub scene: String,
    pub load: String,
    pub step: usize,
    #[serde(with = "sci")]
    pub value: Option<f64>,
    #[serde(rename = "x_m", with = "sci")]
    pub x: Option<f64>,
    #[serde(rename = "y_m", with = "sci")]
    pub y: Option<f64>,
    #[serde(rename = "depth_m", with = "sci")]
    pub depth: Option<f64>,
    #[serde(rename = "reference_peak_m", with = "sci")]
    pub reference_peak: Option<f64>,
    #[serde(rename = "reference_force_n", with = "sci")]
    pub reference_force: Option<f64>,
    #[serde(with = "sci")]
    pub reference_error: Option<f64>,
    #[serde(with = "sci")]
    pub reference_force_error: Option<f64>,
    pub method: String,
    #[serde(with = "sci")]
    pub rel_l2: Option<f64>,
    #[serde(with = "sci")]
    pub dent_rel_l2: Option<f64>,
    #[serde(with = "sci")]
    pub max_error: Option<f64>,
    #[serde(with = "sci")]
    pub anchor_error: Option<f64>,
    #[serde(with = "sci")]
    pub force_error: Option<f64>,
    pub inverted_triangles: usize,
    #[serde(rename = "median_update_s", with = "sci")]
    pub median_update: Option<f64>,
    #[serde(rename = "p999_update_s", with = "sci")]
    pub p999_update: Option<f64>,
    pub failed: bool,
    pub cause: String,
}

impl CsvRow for PointRow {
    const FILE: &'static str = "points.csv";
}

/// `failures.csv` of the sweep report: every failed point and method.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SweepFailureRow {
    pub sweep: String,
    pub point: usize,
    pub scene: String,
    pub load: String,
    pub method: String,
    pub cause: String,
}

impl CsvRow for SweepFailureRow {
    const FILE: &'static str = "failures.csv";
}

// The rows of a run's result.

use skelbench_metrics::resolution::StepResolution;
use skelbench_method::{MethodTable, TableRow, TableValue};
use skelbench_suite::suite::{LoadResult, MethodResult, NoModel, SceneResult, StepResult, SuiteResult};
use skelbench_suite::verdict::{Assessment, Metric, Use, Verdict};

use crate::report::{first_cause, meets, resolution_at};

impl SummaryRow {
    /// The row of `m` on `s`.
    pub fn of(result: &SuiteResult, s: &SceneResult, m: &MethodResult) -> SummaryRow {
        let sm = &m.summary;
        let meets = |u: Use| Some(meets(result, s, m, u));
        SummaryRow {
            scene: s.scene.clone(),
            method: m.label.clone(),
            // An outside entry was built by its authors' tool, whether it declares a cost or not.
            built: m.build.is_some() || m.outside.is_some(),
            steps_evaluated: sm.steps_evaluated,
            steps_total: sm.steps_total,
            rel_l2_mean: sm.rel_l2_mean,
            rel_l2_worst: sm.rel_l2_worst,
            dent_rel_l2_mean: sm.dent_rel_l2_mean,
            dent_rel_l2_worst: sm.dent_rel_l2_worst,
            far_rel_l2_mean: sm.far_rel_l2_mean,
            max_error_mean: sm.max_error_mean,
            contact_error_mean: sm.contact_error_mean,
            anchor_error_mean: sm.anchor_mean,
            force_error_mean: sm.force_error_mean,
            force_error_worst: sm.force_error_worst,
            stiffness_error_mean: sm.stiffness_error_mean,
            stiffness_error_worst: sm.stiffness_error_worst,
            rms_over_peak_mean: sm.rms_over_peak_mean,
            median_update: sm.median_update,
            p999_update: sm.p999_update,
            held_out_rel_l2: sm.held_out_rel_l2,
            held_out_force_error: sm.held_out_force_error,
            meets_hand: meets(Use::Hand),
            meets_eye: meets(Use::Eye),
            meets_both: meets(Use::Both),
            uninformative: sm.uninformative.clone(),
            first_failure: first_cause(m),
            outside: Some(m.outside.is_some()),
        }
    }
}

impl CostRow {
    /// The row of `m` on `scene`.
    pub fn of(scene: &str, m: &MethodResult) -> CostRow {
        let t = m.timing.as_ref();
        let l = t.and_then(|t| t.latency);
        let iv = t.and_then(|t| t.intervals);
        let w = t.and_then(|t| t.work);
        let bw = m.build.and_then(|b| b.work);
        CostRow {
            scene: scene.to_owned(),
            method: m.label.clone(),
            precompute: m.build.map(|b| b.seconds),
            memory_bytes: m.build.map(|b| b.memory_bytes as u64),
            heap_retained_bytes: m.build.and_then(|b| b.heap_retained_bytes).map(|b| b as u64),
            heap_peak_bytes: m.build.and_then(|b| b.heap_peak_bytes).map(|b| b as u64),
            trajectory_updates: t.map(|t| t.trajectory),
            timed_updates: t.map(|t| t.timed),
            timed_prefix: t.and_then(|t| t.prefix),
            warmup_updates: t.map(|t| t.warmup),
            succeeded_updates: t.map(|_| l.map_or(0, |l| l.updates)),
            failed_updates: t.map(|t| t.failed),
            contact_moves: t.map(|t| t.moves),
            median: l.map(|l| l.median),
            p99: l.map(|l| l.p99),
            p999: l.map(|l| l.p999),
            max: l.map(|l| l.max),
            rate: l.map(|l| l.rate),
            over_1ms: l.map(|l| l.over_budget),
            within_1khz_p999: l.map(|l| l.within_budget()),
            rounds: t.map(|t| t.rounds.max(1)),
            interval_coverage: iv.map(|i| i.coverage),
            median_lo: iv.map(|i| i.median[0]),
            median_hi: iv.map(|i| i.median[1]),
            p99_lo: iv.map(|i| i.p99[0]),
            p99_hi: iv.map(|i| i.p99[1]),
            p999_lo: iv.map(|i| i.p999[0]),
            p999_hi: iv.map(|i| i.p999[1]),
            update_flops_mean: w.map(|w| w.flops_mean),
            update_bytes_read_mean: w.map(|w| w.bytes_read_mean),
            update_bytes_written_mean: w.map(|w| w.bytes_written_mean),
            update_flops_max: w.map(|w| w.max.flops),
            update_bytes_read_max: w.map(|w| w.max.bytes_read),
            update_bytes_written_max: w.map(|w| w.max.bytes_written),
            precompute_flops: bw.map(|w| w.flops),
            precompute_bytes_read: bw.map(|w| w.bytes_read),
            precompute_bytes_written: bw.map(|w| w.bytes_written),
        }
    }
}

impl MetricsRow {
    /// The row of step `st` of load case `lr` of the method `label` on `scene`, with the
    /// reference's resolution `resolution` at that step (empty cells where there is none).
    pub fn of(scene: &str, label: &str, lr: &LoadResult, st: &StepResult, resolution: Option<&StepResolution>) -> MetricsRow {
        let fe = st.field;
        let f = |v: Option<[f64; 3]>, k: usize| v.map(|v| v[k]);
        MetricsRow {
            scene: scene.to_owned(),
            load: lr.load.clone(),
            kind: lr.kind.clone(),
            step: st.step,
            depth: st.depth,
            method: label.to_owned(),
            role: lr.role.name().to_owned(),
            rel_l2: fe.map(|v| v.rel_l2),
            dent_rel_l2: fe.map(|v| v.dent_rel_l2),
            far_rel_l2: fe.map(|v| v.far_rel_l2),
            dent_vertices: fe.map(|v| v.dent_vertices),
            max_error: fe.map(|v| v.max),
            max_error_at: fe.map(|v| v.max_vertex),
            contact_error: fe.and_then(|v| v.contact),
            contact_vertex: fe.and_then(|v| v.contact_vertex),
            anchor_error: st.anchor_error,
            rms_over_peak: fe.map(|v| v.rms_over_peak),
            reference_peak: fe.map(|v| v.peak),
            force_x: f(st.force, 0),
            force_y: f(st.force, 1),
            force_z: f(st.force, 2),
            reference_force_x: f(Some(st.reference_force), 0),
            reference_force_y: f(Some(st.reference_force), 1),
            reference_force_z: f(Some(st.reference_force), 2),
            force_error: st.force_error,
            stiffness_error: st.stiffness_error,
            rel_l2_resolution: resolution.map(|r| r.rel_l2),
            dent_rel_l2_resolution: resolution.map(|r| r.dent_rel_l2),
            force_resolution: resolution.and_then(|r| r.force),
            stiffness_resolution: resolution.and_then(|r| r.stiffness),
            resolution_basis: resolution.map_or(String::new(), |r| r.basis.name().to_owned()),
            inverted_triangles: st.inverted_triangles,
            settle_ticks: st.settle_ticks.map(|t| t as u64),
            uninformative: st.uninformative.clone(),
            failure: st.failure.clone().unwrap_or_default(),
            vertices_file: lr.vertices_file.clone().unwrap_or_default(),
        }
    }
}

impl NoModelRow {
    /// The row of what no model scores at one step of `scene`.
    pub fn of(scene: &str, z: &NoModel) -> NoModelRow {
        let [rel_l2, dent_rel_l2, far_rel_l2, max_error, contact_error, anchor_error, force_error, stiffness_error] = crate::report::no_model_values(z);
        NoModelRow {
            scene: scene.to_owned(),
            load: z.load.clone(),
            step: z.step,
            depth: z.depth,
            rel_l2,
            dent_rel_l2,
            far_rel_l2,
            max_error,
            contact_error,
            anchor_error,
            force_error,
            stiffness_error,
        }
    }
}

impl VerdictRow {
    /// The row of the verdict `v` on scene `s`.
    pub fn of(s: &SceneResult, v: &Verdict) -> VerdictRow {
        let c = v.chosen.as_ref();
        let chosen = c.and_then(|c| s.methods.iter().find(|m| m.label == c.label));
        let binding = c.and_then(Assessment::binding);
        let r = v.runner_up.as_ref();
        let r_binding = r.and_then(Assessment::binding);
        let mut row = VerdictRow {
            scene: s.scene.clone(),
            use_: v.use_.name().to_owned(),
            budget: Some(v.budget),
            judged: v.judged,
            meeting: v.meeting.len(),
            cheapest: c.map_or(String::new(), |c| crate::report::shown_in(s, &c.label)),
            cheapest_p999: c.and_then(|c| c.p999),
            cheapest_memory_bytes: chosen.and_then(|m| m.build).map(|b| b.memory_bytes as u64),
            cheapest_precompute: chosen.and_then(|m| m.build).map(|b| b.seconds),
            binding_metric: binding.map_or(String::new(), |b| b.0.name().to_owned()),
            binding_margin: binding.map(|b| b.1),
            runner_up: r.map_or(String::new(), |r| crate::report::shown_in(s, &r.label)),
            runner_up_p999: r.and_then(|r| r.p999),
            runner_up_binding_metric: r_binding.map_or(String::new(), |b| b.0.name().to_owned()),
            runner_up_binding_margin: r_binding.map(|b| b.1),
            at_target: v.at_target.iter().map(|l| crate::report::shown_in(s, l)).collect(),
            ..VerdictRow::default()
        };
        for (k, m) in Metric::ALL.into_iter().enumerate() {
            row.set_target(k, v.use_.metrics().contains(&m).then(|| v.targets.of(m)));
            let mm = c.and_then(|c| c.metrics.iter().find(|x| x.metric == m));
            row.set_metric(k, MetricCells { worst: mm.and_then(|x| x.worst), resolution: mm.and_then(|x| x.worst.map(|_| x.worst_resolution)), margin: mm.and_then(|x| x.margin) });
            let n = v.nearest.iter().find(|(x, _)| *x == m).and_then(|(_, n)| n.as_ref());
            row.set_nearest(
                k,
                NearestCells {
                    label: n.map_or(String::new(), |n| crate::report::shown_in(s, &n.label)),
                    worst: n.map(|n| n.worst),
                    resolution: n.map(|n| n.resolution),
                    tied: n.map_or(Vec::new(), |n| n.tied_with.iter().map(|l| crate::report::shown_in(s, l)).collect()),
                },
            );
        }
        row
    }
}

/// The rows of `summary.csv`, `cost.csv`, `metrics.csv`, `anchors.csv`, `no_model.csv`,
/// `verdict.csv` and `failures.csv` of a run.
#[derive(Debug, Clone, Default)]
pub struct RunTables {
    pub summary: Vec<SummaryRow>,
    pub metrics: Vec<MetricsRow>,
    pub anchors: Vec<AnchorRow>,
    pub cost: Vec<CostRow>,
    pub no_model: Vec<NoModelRow>,
    pub verdict: Vec<VerdictRow>,
    pub failures: Vec<FailureRow>,
}

impl RunTables {
    /// The rows of `result`.
    pub fn of(result: &SuiteResult) -> RunTables {
        let mut t = RunTables::default();
        for s in &result.scenes {
            for m in &s.methods {
                t.summary.push(SummaryRow::of(result, s, m));
                t.cost.push(CostRow::of(&s.scene, m));
                for lr in &m.loads {
                    for st in &lr.steps {
                        t.metrics.push(MetricsRow::of(&s.scene, &m.label, lr, st, resolution_at(&s.resolution, &lr.load, st.step)));
                        t.anchors.extend(st.anchors.iter().map(|a| AnchorRow {
                            scene: s.scene.clone(),
                            load: lr.load.clone(),
                            step: st.step,
                            method: m.label.clone(),
                            feature: a.feature,
                            vertex: a.vertex,
                            kind: a.kind.clone(),
                            hole: a.hole,
                            error: a.error,
                            reference: a.reference,
                        }));
                    }
                }
            }
            t.no_model.extend(s.no_model.iter().map(|z| NoModelRow::of(&s.scene, z)));
            t.verdict.extend(s.verdicts.iter().map(|v| VerdictRow::of(s, v)));
        }
        t.failures = result
            .failures()
            .into_iter()
            .map(|f| FailureRow { scene: f.scene.clone(), method: f.method.clone(), stage: f.stage.name().to_owned(), load: f.load.clone().unwrap_or_default(), step: f.step, cause: f.cause.clone() })
            .collect();
        t
    }

    /// Writes every file into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        write_rows(dir, &self.summary)?;
        write_rows(dir, &self.metrics)?;
        write_rows(dir, &self.anchors)?;
        write_rows(dir, &self.cost)?;
        write_rows(dir, &self.no_model)?;
        write_rows(dir, &self.verdict)?;
        write_rows(dir, &self.failures)
    }
}

/// The method tables of the run ([`skelbench_method::MethodTable`]) grouped by id, in the order
/// of first appearance: each id's first table (its title, note and columns) and every row of
/// every table of that id with its scene.
pub type MethodTableGroup<'a> = (&'a MethodTable, Vec<(&'a SceneResult, &'a TableRow)>);

/// The CSV header and rows of one method-table group (`{id}.csv`): `scene`, then the CSV
/// columns; numbers as `{:e}`, empty for none.
pub fn method_csv(group: &MethodTableGroup) -> (Vec<String>, Vec<Vec<String>>) {
    let (first, rows) = group;
    let cols: Vec<usize> = first.columns.iter().enumerate().filter(|(_, c)| c.csv.is_some()).map(|(k, _)| k).collect();
    let header = std::iter::once("scene".to_string()).chain(cols.iter().map(|k| first.columns[*k].csv.clone().unwrap_or_default())).collect();
    let body = rows
        .iter()
        .map(|(s, r)| {
            let mut row = vec![s.scene.clone()];
            row.extend(cols.iter().map(|k| match r.values.get(*k) {
                Some(TableValue::Text(t)) => t.clone(),
                Some(TableValue::Number(v)) => num(*v),
                None => String::new(),
            }));
            row
        })
        .collect();
    (header, body)
}

/// The file of a method table: `{id}.csv`.
pub fn method_csv_file(table: &MethodTable) -> String {
    format!("{}.csv", table.id)
}

/// Writes each method-table group's `{id}.csv` into `dir`.
pub fn write_method_tables(dir: &Path, groups: &[MethodTableGroup]) -> Result<()> {
    for g in groups {
        let file = method_csv_file(g.0);
        let (header, rows) = method_csv(g);
        write_atomic(&dir.join(&file), &cells_to_csv(&file, &header, &rows)?)?;
    }
    Ok(())
}

/// A number cell: `{:e}`, empty for none.
pub fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x:e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn committed(report: &str, file: &str) -> (PathBuf, Vec<u8>) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reports").join(report).join(file);
        let bytes = std::fs::read(&path).unwrap();
        (path, bytes)
    }

    /// Read through its typed rows and written again, each committed CSV file is the same bytes.
    fn round_trip<T: CsvRow + std::fmt::Debug>(report: &str) {
        let (path, bytes) = committed(report, T::FILE);
        let rows: Vec<T> = read_rows(&path, &bytes).unwrap_or_else(|e| panic!("{e}"));
        assert!(!rows.is_empty() || T::FILE == "calibration.csv", "{}", path.display());
        assert!(to_csv(&rows).unwrap() == bytes, "{} does not write back byte for byte", path.display());
    }

    #[test]
    fn the_committed_reports_read_and_write_back_byte_for_byte() {
        round_trip::<SummaryRow>("default-suite");
        round_trip::<MetricsRow>("default-suite");
        round_trip::<NoModelRow>("default-suite");
        round_trip::<AnchorRow>("default-suite");
        round_trip::<CostRow>("default-suite");
        round_trip::<VerdictRow>("default-suite");
        round_trip::<FailureRow>("default-suite");
        round_trip::<PointRow>("sweeps");
        round_trip::<SweepFailureRow>("sweeps");
        let (path, bytes) = committed("default-suite", CalibrationTable::FILE);
        let cal = CalibrationTable::read(&path, &bytes).unwrap();
        assert_eq!(cal.parameters, ["w0^2 (1/s^2)", "b (1/(m^2 s^2))", "modulus factor s"]);
        assert!(cells_to_csv("calibration.csv", &cal.header(), &cal.cells()).unwrap() == bytes);
    }

    #[test]
    fn a_missing_column_and_a_bad_cell_are_named() {
        let p = Path::new("r/no_model.csv");
        let header = header::<NoModelRow>();
        let without: Vec<&str> = header.iter().map(String::as_str).filter(|c| *c != "far_rel_l2").collect();
        let e = read_rows::<NoModelRow>(p, format!("{}\n", without.join(",")).as_bytes()).unwrap_err();
        assert_eq!(e.to_string(), "r/no_model.csv: no column far_rel_l2 (not a version-2 no_model.csv; regenerate the report with skelbench run)");
        let mut cells = vec!["box", "l", "0", "", "1.0x"];
        cells.resize(header.len(), "");
        let e = read_rows::<NoModelRow>(p, format!("{}\n{}\n", header.join(","), cells.join(",")).as_bytes()).unwrap_err();
        assert_eq!(e.to_string(), "r/no_model.csv: line 2: column rel_l2: \"1.0x\" is not a number");
        // A column added later is read as empty where an older file lacks it.
        let older: Vec<&str> = super::header::<MetricsRow>().leak().iter().map(String::as_str).filter(|c| !MetricsRow::ADDED_LATER.contains(c)).collect();
        assert!(read_rows::<MetricsRow>(Path::new("m.csv"), format!("{}\n", older.join(",")).as_bytes()).unwrap().is_empty());
        // A cost.csv of before the rounds and the counted work: a row reads, those cells empty.
        let older: Vec<&str> = super::header::<CostRow>().leak().iter().map(String::as_str).filter(|c| !CostRow::ADDED_LATER.contains(c)).collect();
        let row: Vec<&str> = older.iter().map(|c| if *c == "scene" { "box" } else { "" }).collect();
        let rows = read_rows::<CostRow>(Path::new("cost.csv"), format!("{}\n{}\n", older.join(","), row.join(",")).as_bytes()).unwrap();
        assert_eq!((rows[0].scene.as_str(), rows[0].rounds, rows[0].p999_hi, rows[0].update_flops_max), ("box", None, None, None));
    }

    #[test]
    fn numbers_are_written_shortest_round_trip_and_none_as_empty() {
        let row = NoModelRow { scene: "a,b".into(), rel_l2: Some(2.5e-4), dent_rel_l2: Some(1.0), force_error: None, ..NoModelRow::default() };
        assert_eq!(cells(&row)[..7], ["a,b", "", "0", "", "2.5e-4", "1e0", ""]);
        let back: Vec<NoModelRow> = read_rows(Path::new("x.csv"), &to_csv(&[row.clone()]).unwrap()).unwrap();
        assert_eq!(back, [row]);
    }
}
