//! A report folder as `compare` and `trend` read it: the format and completion checks, the
//! compared columns of `metrics.csv` and `cost.csv`, the references and trained configurations.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde::Deserialize;
use skelbench_report::csv_files::{read_rows, CostRow, CsvRow, MetricsRow};
use skelbench_report::run_info::RunInfo;

use super::*;
use crate::error::{RegressionError, Result};

/// A report folder as read for comparison: per metric, per row, the value (`None` for an
/// empty cell: the step or build failed).
#[derive(Debug, Clone)]
pub struct ReportData {
    /// The folder.
    pub dir: PathBuf,
    /// Its `run.json`.
    pub run: RunInfo,
    /// The run's settings (`results.json` `settings`), if there: kept as JSON, so that the
    /// settings of reports of other revisions compare field by field.
    pub settings: Option<serde_json::Value>,
    /// `metric column -> row -> value`.
    pub values: BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>>,
    /// SHA-256 of each `(scene, load)` reference the run measured against (`results.json`
    /// `reference_sha256` per scene).
    pub references: BTreeMap<(String, String), String>,
    /// The `(scene, method)` pairs of the configurations that trained on the references of
    /// their scene (`results.json` `calibrations`): their accuracy on every load of a scene
    /// moves with any of its references.
    pub trained: BTreeSet<(String, String)>,
    /// Per update quantile of [`INTERVALS`], per row, its 95 % interval `[lo, hi]` over the
    /// timing rounds (absent for a report before the rounds, or a row timed in fewer rounds
    /// than an interval needs: coverage 0).
    pub intervals: BTreeMap<&'static str, BTreeMap<RowKey, [f64; 2]>>,
    /// How busy the machine was while the run timed (`results.json` `load`, else `run.json`
    /// `load`; `None` in a report before it was recorded).
    pub load: Option<LoadView>,
}

/// What compare reads of a run's load record ([`skelbench_report::run_info::LoadRecord`]):
/// read field by field, each with a default, so that a record of another revision still
/// tells whether the run was busy.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, serde::Serialize)]
pub struct LoadView {
    /// Whether other processes took more than `threshold` of the machine's CPU time while
    /// the run timed.
    #[serde(default)]
    pub busy: bool,
    /// Their share (`None`: not readable).
    #[serde(default)]
    pub other_share: Option<f64>,
    /// The share above which the run counts as busy.
    #[serde(default = "busy_share")]
    pub threshold: f64,
}

fn busy_share() -> f64 {
    skelbench_report::run_info::BUSY_SHARE
}

impl LoadView {
    /// The view of a load record.
    pub fn of(r: &skelbench_report::run_info::LoadRecord) -> LoadView {
        LoadView { busy: r.busy, other_share: r.other_share, threshold: r.threshold }
    }
}

/// The files a folder needs to be read as a report.
pub const REQUIRED_FILES: [&str; 4] = ["run.json", "results.json", MetricsRow::FILE, CostRow::FILE];

/// The format tag of a report's `results.json`.
pub const REPORT_FORMAT: &str = skelbench_report::report::REPORT_FORMAT;

/// The report format version that compare and trend read (`results.json` `"version"`; the
/// columns of its CSV tables are those of this version).
pub const REPORT_VERSION: u64 = skelbench_report::report::REPORT_VERSION as u64;

/// The format and version of a `results.json`, read before the rest (any JSON value, so that
/// another format or version is told as such).
#[derive(Debug, Deserialize)]
struct FormatTag {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
}

/// What compare reads of `results.json` ([`skelbench_report::report::ReportFile`]): the
/// settings, and per scene its references' digests and trained configurations.
#[derive(Debug, Default, Deserialize)]
pub struct ResultsView {
    /// `settings`.
    #[serde(default)]
    pub settings: Option<serde_json::Value>,
    /// `scenes`.
    #[serde(default)]
    pub scenes: Vec<SceneView>,
    /// `load`: how busy the machine was while the run timed (kept as JSON and read leniently
    /// by [`ResultsView::load`]: `null` or absent in a report before it was recorded).
    #[serde(default)]
    pub load: Option<serde_json::Value>,
}

impl ResultsView {
    /// The load record, if there and readable as one.
    pub fn load(&self) -> Option<LoadView> {
        self.load.as_ref().filter(|v| v.is_object()).and_then(|v| serde_json::from_value(v.clone()).ok())
    }
}

/// A scene of [`ResultsView`].
#[derive(Debug, Default, Deserialize)]
pub struct SceneView {
    /// `scene`.
    #[serde(default)]
    pub scene: String,
    /// `reference_sha256`: load case -> SHA-256.
    #[serde(default)]
    pub reference_sha256: BTreeMap<String, String>,
    /// `calibrations`: the trained configurations.
    #[serde(default)]
    pub calibrations: Vec<TrainedView>,
}

/// A trained configuration of [`SceneView`].
#[derive(Debug, Default, Deserialize)]
pub struct TrainedView {
    /// `method`.
    pub method: String,
}

/// Reads `results.json` of the report folder `dir` and checks that it is a `skelbench-report`
/// of version [`REPORT_VERSION`]; returns what compare reads of it. Fails with one line naming
/// the file and, for another version (or none), that version and the one read here, e.g.
/// `OLD/results.json: report format version 1; this skelbench reads version 2 (regenerate the
/// report with skelbench run)` ([`RegressionError::Version`]).
pub fn check_report_format(dir: &Path) -> Result<ResultsView> {
    let path = dir.join("results.json");
    let bytes = read_report_file(&path)?;
    let tag: FormatTag = serde_json::from_slice(&bytes).map_err(|e| RegressionError::json(&path, "JSON", e))?;
    if tag.format.as_ref().and_then(|f| f.as_str()) != Some(REPORT_FORMAT) {
        return Err(RegressionError::NotReportFormat(path));
    }
    match &tag.version {
        Some(x) if x.as_u64() == Some(REPORT_VERSION) => {}
        Some(x) => return Err(RegressionError::Version { file: path, found: Some(x.to_string()), newer: x.as_u64().is_some_and(|n| n > REPORT_VERSION) }),
        None => return Err(RegressionError::Version { file: path, found: None, newer: false }),
    }
    serde_json::from_slice(&bytes).map_err(|e| RegressionError::json(&path, "a skelbench results.json", e))
}

/// Reads a file of a report folder: a regular file of at most
/// [`skelbench_scene::files::MAX_REPORT_FILE_BYTES`]; one line naming it otherwise.
pub fn read_report_file(path: &Path) -> Result<Vec<u8>> {
    Ok(skelbench_scene::files::read_bounded(path, skelbench_scene::files::MAX_REPORT_FILE_BYTES)?)
}

/// Reads `dir/T::FILE` as typed rows ([`skelbench_report::csv_files::read_rows`]); a file of
/// before the columns [`CsvRow::ADDED_LATER`] is read with them empty.
pub fn read_table<T: CsvRow>(dir: &Path) -> Result<Vec<T>> {
    let path = dir.join(T::FILE);
    let bytes = read_report_file(&path)?;
    Ok(read_rows(&path, &with_added_later::<T>(&bytes).unwrap_or(bytes))?)
}

/// The CSV text `bytes` with every column of [`CsvRow::ADDED_LATER`] that its header lacks
/// appended, empty in every row (so that a field read by a cell function, which serde does not
/// default when absent, reads as empty); `None` if nothing is missing or the text is not CSV
/// (then read as it is, and refused by the reader naming what is wrong).
fn with_added_later<T: CsvRow>(bytes: &[u8]) -> Option<Vec<u8>> {
    let mut r = csv::ReaderBuilder::new().flexible(true).from_reader(bytes);
    let header: Vec<String> = r.headers().ok()?.iter().map(String::from).collect();
    let missing: Vec<&str> = T::ADDED_LATER.iter().copied().filter(|c| !header.iter().any(|h| h == c)).collect();
    if missing.is_empty() {
        return None;
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header.iter().map(String::as_str).chain(missing.iter().copied())).ok()?;
    for rec in r.records() {
        let rec = rec.ok()?;
        w.write_record(rec.iter().chain(missing.iter().map(|_| ""))).ok()?;
    }
    w.into_inner().ok()
}

/// Reads `run.json` of `dir`.
pub fn read_run(dir: &Path) -> Result<RunInfo> {
    let path = dir.join("run.json");
    serde_json::from_slice(&read_report_file(&path)?).map_err(|e| RegressionError::json(&path, "a skelbench run.json", e))
}

/// Fails with one line unless the report folder `dir` carries the completion marker
/// ([`skelbench_report::folder::COMPLETE`]): a folder without it is a run that was killed or failed
/// before it finished (or one written before the marker existed), whose files may come from
/// different runs.
pub fn check_complete(dir: &Path) -> Result<()> {
    if !skelbench_report::folder::is_complete(dir) {
        return Err(RegressionError::Incomplete(dir.to_owned()));
    }
    Ok(())
}

/// The compared values of typed rows: per metric of `specs`, per row key, its value.
fn values_of<T>(
    file: &Path,
    rows: &[T],
    key: impl Fn(&T) -> RowKey,
    specs: impl Iterator<Item = (&'static str, fn(&T) -> Option<f64>)> + Clone,
) -> Result<BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>>> {
    let mut out: BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>> = specs.clone().map(|(c, _)| (c, BTreeMap::new())).collect();
    for (n, row) in rows.iter().enumerate() {
        let k = key(row);
        for (column, get) in specs.clone() {
            if out.get_mut(column).expect("every column").insert(k.clone(), get(row)).is_some() {
                return Err(RegressionError::Duplicate { file: file.to_owned(), line: n + 2, key: k.to_string() });
            }
        }
    }
    Ok(out)
}

/// Whether a row's `*_lo`/`*_hi` are intervals: timed in rounds enough for one (a positive
/// `interval_coverage`; a row timed in one round writes its point value as both ends, with
/// coverage 0, and is judged by its point values).
fn has_intervals(r: &CostRow) -> bool {
    r.interval_coverage.is_some_and(|c| c > 0.0) && r.rounds.is_none_or(|n| n > 1)
}

impl ReportData {
    /// Reads the report folder `dir`. Fails with one line naming the folder and what is wrong
    /// when it is not a report, naming the version when it is a report of another format
    /// version than [`REPORT_VERSION`] ([`check_report_format`]), or when it lacks the
    /// completion marker ([`check_complete`]).
    pub fn read(dir: &Path) -> Result<ReportData> {
        ReportData::read_with(dir, true)
    }

    /// [`ReportData::read`] without the completion marker: for a run reading the report it is
    /// writing, before it marks it complete.
    pub fn read_in_progress(dir: &Path) -> Result<ReportData> {
        ReportData::read_with(dir, false)
    }

    fn read_with(dir: &Path, complete: bool) -> Result<ReportData> {
        if !dir.is_dir() {
            return Err(RegressionError::NoFolder(dir.to_owned()));
        }
        // The format version is checked before the tables: a report of another version has
        // other columns, and the version is what to tell.
        let mut results = None;
        for f in REQUIRED_FILES {
            // `exists`: a required file that is not a regular file is refused by its read,
            // naming what it is.
            if !dir.join(f).exists() {
                return Err(RegressionError::NotReport { dir: dir.to_owned(), file: f.into() });
            }
            if f == "results.json" {
                results = Some(check_report_format(dir)?);
            }
        }
        let results = results.expect("results.json is a required file");
        if complete {
            check_complete(dir)?;
        }
        let run = read_run(dir)?;
        let mut references = BTreeMap::new();
        let mut trained = BTreeSet::new();
        for sc in &results.scenes {
            trained.extend(sc.calibrations.iter().map(|c| (sc.scene.clone(), c.method.clone())));
            references.extend(sc.reference_sha256.iter().map(|(load, sha)| ((sc.scene.clone(), load.clone()), sha.clone())));
        }
        let metrics: Vec<MetricsRow> = read_table(dir)?;
        let metric_key = |r: &MetricsRow| RowKey { scene: r.scene.clone(), load: r.load.clone(), step: r.step.to_string(), method: r.method.clone() };
        let mut values = values_of(&dir.join(MetricsRow::FILE), &metrics, metric_key, METRICS.iter().filter_map(|m| m.metrics().map(|f| (m.column, f))))?;
        let cost: Vec<CostRow> = read_table(dir)?;
        let cost_key = |r: &CostRow| RowKey { scene: r.scene.clone(), load: "-".into(), step: "-".into(), method: r.method.clone() };
        values.extend(values_of(&dir.join(CostRow::FILE), &cost, cost_key, METRICS.iter().filter_map(|m| m.cost().map(|f| (m.column, f))))?);
        let intervals = INTERVALS
            .iter()
            .map(|(column, get)| (*column, cost.iter().filter(|r| has_intervals(r)).filter_map(|r| get(r).filter(|[lo, hi]| lo.is_finite() && hi.is_finite() && lo <= hi).map(|iv| (cost_key(r), iv))).collect()))
            .collect();
        let load = results.load().or_else(|| run.load.as_ref().map(LoadView::of));
        Ok(ReportData { dir: dir.to_path_buf(), run, settings: results.settings, values, references, trained, intervals, load })
    }

    /// Every row key of the report.
    pub fn rows(&self) -> BTreeSet<RowKey> {
        self.values.values().flat_map(|m| m.keys().cloned()).collect()
    }
}
