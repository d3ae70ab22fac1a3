//! Regression tracking: two report folders compared metric by metric.
//!
//! Both folders must be reports of format `skelbench-report` version [`REPORT_VERSION`]
//! (`results.json` `"format"` and `"version"`); a report of another version (or of none: the
//! first format did not always record it) is refused with one line naming its version and the
//! one this code reads, before any table is read ([`check_report_format`]).
//!
//! Rows are matched by their key in the report's CSV tables (see [`crate::report`]):
//! `metrics.csv` gives one row per (scene, load case, step, method configuration) with the
//! accuracy metrics; `cost.csv` one row per (scene, method configuration) with the cost.
//!
//! - **Accuracy** (from `metrics.csv`: `rel_l2`, `dent_rel_l2`, `far_rel_l2`, `max_error`,
//!   `contact_error`, `anchor_error`, `rms_over_peak`, `force_error`, `stiffness_error`,
//!   `inverted_triangles`; from `cost.csv`: the method's own `memory_bytes` and its
//!   `failed_updates`, where more failed updates is a regression): a method's output is a
//!   function of the scene, the reference and the code, so a change is a real change. The
//!   tolerance, [`Tolerance::DEFAULT`], `|new - old| <= 1e-12 + 1e-9 max(|old|, |new|)`,
//!   covers float formatting only: the report writes shortest round-trip decimals, and the
//!   tolerance also lets a table rounded to ten significant digits compare equal; the
//!   absolute part is for values at zero. Every family's figures are bit-for-bit equal
//!   between processes (`crates/cli/tests/determinism.rs` runs the suite twice and demands
//!   equal bytes; the mass-spring network, whose springs were once assembled in hash-map
//!   order, assembles them in edge order), so no family has a tolerance of its own. Should a
//!   measurement of reruns ever find a family whose figures differ, its relative tolerance is
//!   the measured spread rounded up to the next power of ten ([`AccuracySpread`], in
//!   `timing_band.json`). A larger error is a regression, a smaller one an improvement.
//! - **Timing** (`cost.csv`: `median_s`, `p99_s` per-update latency, `precompute_s`): a change
//!   counts when the ratio `new / old` leaves the noise band `[1 / f, f]`, where `f` per
//!   metric and method family is measured on repeated runs of the suite on one machine: the
//!   largest ratio between any two runs (at least the 90th percentile over every row), widened
//!   by the leave-one-out margin ([`TimingBand::measure`]; the committed measurement is
//!   `crates/bench/timing_band.json`, made by `scripts/measure_timing_band.sh`). Slower is a
//!   regression, faster an improvement. The p99.9 latency (`p999_s`) and the maximum
//!   (`max_s`) are not judged: the committed band measures only these three metrics, and a
//!   tail that far out has no measured noise band to judge it by.
//! - A value present in the old report and absent in the new one (the step or the build now
//!   fails) is a regression; the reverse an improvement. A row of the old report missing from
//!   the new one is reported, and counts as a regression unless missing rows are allowed; new
//!   rows are reported.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

/// Which kind of metric: decides how a change is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A deterministic figure: judged by [`Tolerance`].
    Accuracy,
    /// A measured time: judged by [`TimingBand`].
    Timing,
}

/// One compared column of a report table. Every one is "lower is better".
#[derive(Debug, Clone, Copy)]
pub struct MetricSpec {
    /// The CSV file of the report.
    pub file: &'static str,
    /// Its column.
    pub column: &'static str,
    /// How a change is judged.
    pub kind: Kind,
}

/// The compared metrics.
pub const METRICS: [MetricSpec; 15] = [
    MetricSpec { file: "metrics.csv", column: "rel_l2", kind: Kind::Accuracy },
    MetricSpec { file: "metrics.csv", column: "dent_rel_l2", kind: Kind::Accuracy },
    MetricSpec { file: "metrics.csv", column: "far_rel_l2", kind: Kind::Accuracy },
    MetricSpec { file: "metrics.csv", column: "max_error", kind: Kind::Accuracy },
    MetricSpec { file: "metrics.csv", column: "contact_error", kind: Kind::Accuracy },
    MetricSpec { file: "metrics.csv", column: "anchor_error", kind: Kind::Accuracy },
    MetricSpec { file: "metrics.csv", column: "rms_over_peak", kind: Kind::Accuracy },
    MetricSpec { file: "metrics.csv", column: "force_error", kind: Kind::Accuracy },
    MetricSpec { file: "metrics.csv", column: "stiffness_error", kind: Kind::Accuracy },
    MetricSpec { file: "metrics.csv", column: "inverted_triangles", kind: Kind::Accuracy },
    MetricSpec { file: "cost.csv", column: "memory_bytes", kind: Kind::Accuracy },
    MetricSpec { file: "cost.csv", column: "failed_updates", kind: Kind::Accuracy },
    MetricSpec { file: "cost.csv", column: "median_s", kind: Kind::Timing },
    MetricSpec { file: "cost.csv", column: "p99_s", kind: Kind::Timing },
    MetricSpec { file: "cost.csv", column: "precompute_s", kind: Kind::Timing },
];

/// The timing metrics, in [`METRICS`] order: the ones the committed band measures (`p999_s`
/// is not among them, so it is not judged).
pub const TIMING_METRICS: [&str; 3] = ["median_s", "p99_s", "precompute_s"];

/// The key of a row: scene, load case, step and method configuration (`-` for the load and
/// step of a per-method row of `cost.csv`).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct RowKey {
    /// Scene name.
    pub scene: String,
    /// Load case, or `-`.
    pub load: String,
    /// Step index, or `-`.
    pub step: String,
    /// `family/config`.
    pub method: String,
}

impl std::fmt::Display for RowKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.load == "-" {
            write!(f, "{} {}", self.scene, self.method)
        } else {
            write!(f, "{} {} step {} {}", self.scene, self.load, self.step, self.method)
        }
    }
}

/// What a report's `run.json` says about its run (the fields compare and trend use).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct RunMeta {
    /// Command line.
    #[serde(default)]
    pub command: String,
    /// Start time (UTC, ISO 8601; sorts as text).
    #[serde(default)]
    pub started: String,
    /// Git revision.
    #[serde(default)]
    pub git_revision: String,
    /// Whether the tree had changes.
    #[serde(default)]
    pub git_dirty: Option<bool>,
    /// The machine.
    #[serde(default)]
    pub machine: MachineMeta,
    /// `release` or `debug`.
    #[serde(default)]
    pub profile: String,
}

/// The machine fields of `run.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MachineMeta {
    /// CPU model.
    #[serde(default)]
    pub cpu: String,
    /// Logical cores.
    #[serde(default)]
    pub cores: usize,
    /// Host name.
    #[serde(default)]
    pub hostname: String,
}

/// A report folder as read for comparison: per metric, per row, the value (`None` for an
/// empty cell: the step or build failed).
#[derive(Debug, Clone)]
pub struct ReportData {
    /// The folder.
    pub dir: PathBuf,
    /// Its `run.json`.
    pub run: RunMeta,
    /// The run's settings (`results.json` `settings`), if there.
    pub settings: Option<serde_json::Value>,
    /// `metric column -> row -> value`.
    pub values: BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>>,
    /// SHA-256 of each `(scene, load)` reference the run measured against (`results.json`
    /// `reference_sha256` per scene).
    pub references: BTreeMap<(String, String), String>,
}

/// The files a folder needs to be read as a report.
pub const REQUIRED_FILES: [&str; 4] = ["run.json", "results.json", "metrics.csv", "cost.csv"];

/// The format tag of a report's `results.json`.
pub const REPORT_FORMAT: &str = "skelbench-report";

/// The report format version that compare and trend read (`results.json` `"version"`; the
/// columns of its CSV tables are those of this version).
pub const REPORT_VERSION: u64 = 2;

/// Reads `results.json` of the report folder `dir` and checks that it is a `skelbench-report`
/// of version [`REPORT_VERSION`]; returns its contents. Fails with one line naming the file
/// and, for another version (or none), that version and the one read here, e.g.
/// `OLD/results.json: report format version 1; this skelbench reads version 2 (regenerate the
/// report with skelbench run)`.
pub fn check_report_format(dir: &Path) -> Result<serde_json::Value> {
    read_results(dir)?.map_err(anyhow::Error::msg)
}

/// [`check_report_format`], telling apart a file that cannot be read or is not JSON (`Err`)
/// from a readable one of another format or version (`Ok(Err(line))`, the one-line reason).
pub fn read_results(dir: &Path) -> Result<std::result::Result<serde_json::Value, String>> {
    let path = dir.join("results.json");
    let bytes = read_report_file(&path)?;
    let v: serde_json::Value = serde_json::from_slice(&bytes).with_context(|| format!("{}: not JSON", path.display()))?;
    if v.get("format").and_then(|f| f.as_str()) != Some(REPORT_FORMAT) {
        return Ok(Err(format!("{}: not a {REPORT_FORMAT} file", path.display())));
    }
    let reads = format!("this skelbench reads version {REPORT_VERSION}");
    Ok(match v.get("version") {
        Some(x) if x.as_u64() == Some(REPORT_VERSION) => Ok(v),
        Some(x) if x.as_u64().is_some_and(|n| n > REPORT_VERSION) => {
            Err(format!("{}: report format version {x}; {reads} (a newer skelbench wrote it)", path.display()))
        }
        Some(x) => Err(format!("{}: report format version {x}; {reads} (regenerate the report with skelbench run)", path.display())),
        None => Err(format!("{}: no report format version; {reads} (regenerate the report with skelbench run)", path.display())),
    })
}

/// Reads a file of a report folder: a regular file of at most
/// [`skelbench_scene::files::MAX_REPORT_FILE_BYTES`]; one line naming it otherwise.
pub fn read_report_file(path: &Path) -> Result<Vec<u8>> {
    Ok(skelbench_scene::files::read_bounded(path, skelbench_scene::files::MAX_REPORT_FILE_BYTES)?)
}

/// Fails with one line unless the report folder `dir` carries the completion marker
/// ([`crate::folder::COMPLETE`]): a folder without it is a run that was killed or failed
/// before it finished (or one written before the marker existed), whose files may come from
/// different runs.
pub fn check_complete(dir: &Path) -> Result<()> {
    if !crate::folder::is_complete(dir) {
        bail!(
            "{}: not a complete report (no {} marker: the run that wrote it was interrupted or failed before finishing); rerun skelbench run",
            dir.display(),
            crate::folder::COMPLETE
        );
    }
    Ok(())
}

fn parse_cell(cell: &str, path: &Path, line: usize, column: &str) -> Result<Option<f64>> {
    let cell = cell.trim();
    if cell.is_empty() {
        return Ok(None);
    }
    cell.parse::<f64>().map(Some).with_context(|| format!("{}: line {line}: column {column}: {cell:?} is not a number", path.display()))
}

fn read_table(path: &Path, columns: &[&'static str], key_columns: &[&str]) -> Result<BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>>> {
    let bytes = read_report_file(path)?;
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let header = r.headers().with_context(|| format!("{}: no header line", path.display()))?.clone();
    let index = |name: &str| -> Result<usize> {
        header.iter().position(|h| h == name).with_context(|| format!("{}: no column {name}", path.display()))
    };
    let keys: Vec<usize> = key_columns.iter().map(|k| index(k)).collect::<Result<_>>()?;
    let cols: Vec<usize> = columns.iter().map(|c| index(c)).collect::<Result<_>>()?;
    let mut out: BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>> = columns.iter().map(|c| (*c, BTreeMap::new())).collect();
    for (n, rec) in r.records().enumerate() {
        let line = n + 2;
        let rec = rec.with_context(|| format!("{}: line {line}: not CSV", path.display()))?;
        let get = |i: usize| rec.get(i).unwrap_or("").to_string();
        let key = if keys.len() == 4 {
            RowKey { scene: get(keys[0]), load: get(keys[1]), step: get(keys[2]), method: get(keys[3]) }
        } else {
            RowKey { scene: get(keys[0]), load: "-".into(), step: "-".into(), method: get(keys[1]) }
        };
        for (c, &i) in columns.iter().zip(&cols) {
            let v = parse_cell(rec.get(i).unwrap_or(""), path, line, c)?;
            if out.get_mut(c).expect("every column").insert(key.clone(), v).is_some() {
                bail!("{}: line {line}: row {key} appears twice", path.display());
            }
        }
    }
    Ok(out)
}

impl ReportData {
    /// Reads the report folder `dir`. Fails with one line naming the folder and what is wrong
    /// when it is not a report, naming the version when it is a report of another format
    /// version than [`REPORT_VERSION`] ([`check_report_format`]), or when it lacks the
    /// completion marker ([`check_complete`]).
    pub fn read(dir: &Path) -> Result<ReportData> {
        if !dir.is_dir() {
            bail!("{}: no such report folder", dir.display());
        }
        ReportData::read_with(dir, true)
    }

    /// [`ReportData::read`] without the completion marker: for a run reading the report it is
    /// writing, before it marks it complete.
    pub fn read_in_progress(dir: &Path) -> Result<ReportData> {
        ReportData::read_with(dir, false)
    }

    fn read_with(dir: &Path, complete: bool) -> Result<ReportData> {
        if !dir.is_dir() {
            bail!("{}: no such report folder", dir.display());
        }
        // The format version is checked before the tables: a report of another version has
        // other columns, and the version is what to tell.
        let mut results = None;
        for f in REQUIRED_FILES {
            // `exists`: a required file that is not a regular file is refused by its read,
            // naming what it is.
            if !dir.join(f).exists() {
                bail!("{}: not a skelbench report folder (no {f})", dir.display());
            }
            if f == "results.json" {
                results = Some(check_report_format(dir)?);
            }
        }
        let results = results.expect("results.json is a required file");
        if complete {
            check_complete(dir)?;
        }
        let run_path = dir.join("run.json");
        let run: RunMeta = serde_json::from_slice(&read_report_file(&run_path)?)
            .with_context(|| format!("{}: not a skelbench run.json", run_path.display()))?;
        let mut references = BTreeMap::new();
        for sc in results.get("scenes").and_then(|x| x.as_array()).into_iter().flatten() {
            let name = sc.get("scene").and_then(|x| x.as_str()).unwrap_or_default();
            for (load, sha) in sc.get("reference_sha256").and_then(|x| x.as_object()).into_iter().flatten() {
                if let Some(sha) = sha.as_str() {
                    references.insert((name.to_string(), load.clone()), sha.to_string());
                }
            }
        }
        let settings = results.get("settings").cloned();
        let mut values = BTreeMap::new();
        for file in ["metrics.csv", "cost.csv"] {
            let columns: Vec<&'static str> = METRICS.iter().filter(|m| m.file == file).map(|m| m.column).collect();
            let keys: &[&str] = if file == "metrics.csv" { &["scene", "load", "step", "method"] } else { &["scene", "method"] };
            values.extend(read_table(&dir.join(file), &columns, keys)?);
        }
        Ok(ReportData { dir: dir.to_path_buf(), run, settings, values, references })
    }

    /// Every row key of the report.
    pub fn rows(&self) -> BTreeSet<RowKey> {
        self.values.values().flat_map(|m| m.keys().cloned()).collect()
    }
}

/// The accuracy tolerance: `|new - old| <= abs + rel max(|old|, |new|)` counts as unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerance {
    /// Absolute part (units of the metric: a fraction of the peak, a count, bytes).
    pub abs: f64,
    /// Relative part.
    pub rel: f64,
}

impl Tolerance {
    /// Float formatting only (module documentation).
    pub const DEFAULT: Tolerance = Tolerance { abs: 1e-12, rel: 1e-9 };

    /// Whether `old` and `new` are the same figure.
    pub fn same(&self, old: f64, new: f64) -> bool {
        if old.is_nan() || new.is_nan() {
            return old.is_nan() && new.is_nan();
        }
        if old == new {
            return true;
        }
        (new - old).abs() <= self.abs + self.rel * old.abs().max(new.abs())
    }
}

impl Default for Tolerance {
    fn default() -> Tolerance {
        Tolerance::DEFAULT
    }
}

/// The measured spread of one timing metric between reruns (over every row, or over the rows
/// of one method family).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandMeasure {
    /// The band: a ratio `new / old` outside `[1 / factor, factor]` is a change. It is
    /// `exp(margin * max(max_abs_log_ratio, floor_abs_log_ratio))`, rounded up to two decimals.
    pub factor: f64,
    /// Largest `|ln(b / a)|` over the rows and every pair of runs.
    pub max_abs_log_ratio: f64,
    /// The floor: the 90th percentile of `|ln(b / a)|` over every row of every family (so that
    /// a family whose few rows happened to agree still gets the machine's typical noise).
    pub floor_abs_log_ratio: f64,
    /// The leave-one-out margin of the metric: the smallest multiplier of the log band such
    /// that no run, compared with any other, leaves the band measured on the runs without it
    /// (at least 1).
    pub margin: f64,
    /// 99th percentile of `|ln(b / a)|`.
    pub q99_abs_log_ratio: f64,
    /// 95th percentile.
    pub q95_abs_log_ratio: f64,
    /// Median.
    pub median_abs_log_ratio: f64,
    /// The row and pair of runs with the largest ratio.
    pub worst_row: String,
    /// Ratios measured (rows times pairs of runs).
    pub samples: usize,
}

/// The measured spread of one method family's accuracy figures between reruns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AccuracySpread {
    /// Largest `|b - a| / max(|a|, |b|)` over every accuracy value and pair of runs.
    pub max_rel_difference: f64,
    /// The relative tolerance this gives the family: [`Tolerance::DEFAULT`]'s if every value
    /// agreed within it (a reproducible family), else the measured spread rounded up to the
    /// next power of ten.
    pub tolerance_rel: f64,
    /// The value with the largest difference.
    pub worst_row: String,
    /// Values that differed beyond [`Tolerance::DEFAULT`].
    pub values_changed: usize,
    /// Values compared.
    pub values_compared: usize,
}

/// The noise band measured on reruns of the suite on one machine: per timing metric (over
/// every row, and per method family) the factor beyond which a ratio of two runs is a change,
/// and per method family the spread of its accuracy figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimingBand {
    /// Format tag `skelbench-timing-band`.
    pub format: String,
    /// Format version (1).
    pub version: u32,
    /// How it was measured (command line), or how it was set.
    pub command: String,
    /// When (UTC): the latest start time of the runs.
    #[serde(default)]
    pub measured: String,
    /// The machine of the runs.
    #[serde(default)]
    pub machine: MachineMeta,
    /// The report folders measured.
    #[serde(default)]
    pub runs: Vec<String>,
    /// The command line of the first run (from its run.json).
    #[serde(default)]
    pub run_command: String,
    /// Per timing metric, over every row; its factor, the band of a family not measured, is
    /// `exp(margin * floor)` (the typical noise of the machine, not the noisiest family's).
    pub metrics: BTreeMap<String, BandMeasure>,
    /// Per method family (`frame`, `green`, ...), per timing metric.
    #[serde(default)]
    pub families: BTreeMap<String, BTreeMap<String, BandMeasure>>,
    /// Per method family, the spread of the accuracy figures.
    #[serde(default)]
    pub accuracy: BTreeMap<String, AccuracySpread>,
}

/// The committed measurement (`crates/bench/timing_band.json`).
pub const MEASURED_BAND_JSON: &str = include_str!("../timing_band.json");

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    crate::metrics::quantile_sorted(sorted, q)
}

/// The family of a method label (`frame` of `frame/paper`).
pub fn family(method: &str) -> &str {
    method.split('/').next().unwrap_or(method)
}

fn band_of(mut ratios: Vec<(f64, String)>, floor: f64, margin: f64) -> BandMeasure {
    ratios.sort_by(|x, y| x.0.total_cmp(&y.0));
    let sorted: Vec<f64> = ratios.iter().map(|r| r.0).collect();
    let (max, worst) = ratios.last().cloned().expect("non-empty");
    BandMeasure {
        factor: ((margin * max.max(floor)).exp() * 100.0).ceil() / 100.0,
        max_abs_log_ratio: max,
        floor_abs_log_ratio: floor,
        margin,
        q99_abs_log_ratio: quantile(&sorted, 0.99),
        q95_abs_log_ratio: quantile(&sorted, 0.95),
        median_abs_log_ratio: quantile(&sorted, 0.5),
        worst_row: worst,
        samples: sorted.len(),
    }
}

/// `|ln(b / a)|` of `metric` for every row with a positive value in both runs of every pair
/// of `runs`, with the row's family and a description.
fn log_ratios(reports: &[ReportData], runs: &[usize], metric: &str) -> Vec<(String, f64, String)> {
    let mut out = Vec::new();
    for (n, &i) in runs.iter().enumerate() {
        for &j in &runs[n + 1..] {
            let (a, b) = (&reports[i].values[metric], &reports[j].values[metric]);
            for (key, va) in a {
                if let (Some(va), Some(Some(vb))) = (va, b.get(key)) {
                    if *va > 0.0 && *vb > 0.0 {
                        out.push((family(&key.method).to_string(), (vb / va).ln().abs(), format!("{key} (runs {} and {})", i + 1, j + 1)));
                    }
                }
            }
        }
    }
    out
}

/// The floor (90th percentile over every row) and the per-family log bands
/// `max(family max, floor)` of `metric` over the pairs of `runs`.
fn log_bands(reports: &[ReportData], runs: &[usize], metric: &str) -> (f64, BTreeMap<String, f64>) {
    let r = log_ratios(reports, runs, metric);
    let mut all: Vec<f64> = r.iter().map(|x| x.1).collect();
    all.sort_by(f64::total_cmp);
    let floor = quantile(&all, 0.90);
    let mut bands: BTreeMap<String, f64> = BTreeMap::new();
    for (f, v, _) in r {
        let e = bands.entry(f).or_insert(floor);
        *e = e.max(v);
    }
    (floor, bands)
}

/// The leave-one-out margin of `metric` (see [`BandMeasure::margin`]); 1 with fewer than
/// three runs.
fn margin_of(reports: &[ReportData], metric: &str) -> f64 {
    let n = reports.len();
    if n < 3 {
        return 1.0;
    }
    let mut margin = 1.0f64;
    for held in 0..n {
        let rest: Vec<usize> = (0..n).filter(|&k| k != held).collect();
        let (floor, bands) = log_bands(reports, &rest, metric);
        for &other in &rest {
            for (key, v) in &reports[held].values[metric] {
                if let (Some(v), Some(Some(w))) = (v, reports[other].values[metric].get(key)) {
                    if *v > 0.0 && *w > 0.0 {
                        let band = bands.get(family(&key.method)).copied().unwrap_or(floor);
                        let d = (v / w).ln().abs();
                        if band > 0.0 {
                            margin = margin.max(d / band);
                        } else if d > 0.0 {
                            margin = f64::INFINITY;
                        }
                    }
                }
            }
        }
    }
    margin
}

/// The smallest power of ten at or above `x > 0`.
pub fn power_of_ten_above(x: f64) -> f64 {
    let k = x.log10().ceil() as i32;
    let p = 10f64.powi(k);
    if p < x { 10f64.powi(k + 1) } else { p }
}

impl TimingBand {
    /// The committed measured band.
    pub fn measured() -> TimingBand {
        serde_json::from_str(MEASURED_BAND_JSON).expect("crates/bench/timing_band.json is a skelbench-timing-band file")
    }

    /// Reads a band file.
    pub fn read(path: &Path) -> Result<TimingBand> {
        let band: TimingBand = serde_json::from_slice(&read_report_file(path)?)
            .with_context(|| format!("{}: not a skelbench-timing-band file", path.display()))?;
        if band.format != "skelbench-timing-band" {
            bail!("{}: format {:?}, not skelbench-timing-band", path.display(), band.format);
        }
        for m in TIMING_METRICS {
            match band.metrics.get(m) {
                Some(b) if b.factor >= 1.0 && b.factor.is_finite() => {}
                _ => bail!("{}: no factor >= 1 for {m}", path.display()),
            }
        }
        Ok(band)
    }

    /// The factor of `metric` for the rows of `method`: its family's, else the one over
    /// every row (1 if absent: every change counts).
    pub fn factor(&self, metric: &str, method: &str) -> f64 {
        self.families
            .get(family(method))
            .and_then(|m| m.get(metric))
            .or_else(|| self.metrics.get(metric))
            .map_or(1.0, |b| b.factor)
    }

    /// The measured relative accuracy tolerance of `method`'s family, if measured.
    pub fn accuracy_rel(&self, method: &str) -> Option<f64> {
        self.accuracy.get(family(method)).map(|a| a.tolerance_rel)
    }

    /// Sets the factor of `metric` (or of every timing metric for `None`) for every family,
    /// as an override.
    pub fn set(&mut self, metric: Option<&str>, factor: f64) {
        let new = || BandMeasure {
            factor,
            max_abs_log_ratio: factor.ln(),
            floor_abs_log_ratio: 0.0,
            margin: 1.0,
            q99_abs_log_ratio: 0.0,
            q95_abs_log_ratio: 0.0,
            median_abs_log_ratio: 0.0,
            worst_row: String::new(),
            samples: 0,
        };
        for m in TIMING_METRICS {
            if metric.is_none_or(|x| x == m) {
                self.metrics.entry(m.to_string()).or_insert_with(new).factor = factor;
                for f in self.families.values_mut() {
                    f.entry(m.to_string()).or_insert_with(new).factor = factor;
                }
            }
        }
        if !self.command.ends_with("(overridden on the command line)") {
            self.command = format!("{} (overridden on the command line)", self.command);
        }
    }

    /// Measures the band from repeated runs of the same suite on one machine: per timing
    /// metric, `|ln(b / a)|` for every row present with a positive value in both runs of every
    /// pair of runs; per method family the largest of them, at least the 90th percentile over
    /// every row, widened by the leave-one-out margin ([`BandMeasure::margin`]); the factor
    /// is its `exp`, rounded up to two decimals. Per family, the largest relative difference
    /// of its accuracy values between any two runs.
    pub fn measure(reports: &[ReportData], command: &str) -> Result<TimingBand> {
        if reports.len() < 2 {
            bail!("measuring the timing band needs at least two runs, got {}", reports.len());
        }
        let pairs: Vec<(usize, usize)> = (0..reports.len()).flat_map(|i| (i + 1..reports.len()).map(move |j| (i, j))).collect();
        let every: Vec<usize> = (0..reports.len()).collect();
        let mut metrics = BTreeMap::new();
        let mut families: BTreeMap<String, BTreeMap<String, BandMeasure>> = BTreeMap::new();
        for m in TIMING_METRICS {
            let ratios = log_ratios(reports, &every, m);
            if ratios.is_empty() {
                bail!("no row has {m} in two of the runs");
            }
            let (floor, _) = log_bands(reports, &every, m);
            let margin = margin_of(reports, m);
            if !margin.is_finite() {
                bail!("{m}: a family's rows agree exactly in every run but one, which no band can cover; measure with more runs");
            }
            let mut by_family: BTreeMap<String, Vec<(f64, String)>> = BTreeMap::new();
            for (f, v, d) in &ratios {
                by_family.entry(f.clone()).or_default().push((*v, d.clone()));
            }
            let mut every_row = band_of(ratios.into_iter().map(|(_, v, d)| (v, d)).collect(), floor, margin);
            // A family not measured gets the machine's typical noise, not the noisiest family's.
            every_row.factor = ((margin * floor).exp() * 100.0).ceil() / 100.0;
            metrics.insert(m.to_string(), every_row);
            for (f, r) in by_family {
                families.entry(f).or_default().insert(m.to_string(), band_of(r, floor, margin));
            }
        }
        let tol = Tolerance::DEFAULT;
        let mut accuracy: BTreeMap<String, AccuracySpread> = BTreeMap::new();
        for spec in METRICS.iter().filter(|m| m.kind == Kind::Accuracy) {
            for &(i, j) in &pairs {
                let (a, b) = (&reports[i].values[spec.column], &reports[j].values[spec.column]);
                for (key, va) in a {
                    let e = accuracy.entry(family(&key.method).to_string()).or_insert_with(|| AccuracySpread {
                        max_rel_difference: 0.0,
                        tolerance_rel: tol.rel,
                        worst_row: String::new(),
                        values_changed: 0,
                        values_compared: 0,
                    });
                    if let (Some(va), Some(Some(vb))) = (va, b.get(key)) {
                        e.values_compared += 1;
                        if !tol.same(*va, *vb) {
                            e.values_changed += 1;
                        }
                        let scale = va.abs().max(vb.abs());
                        let d = if scale > 0.0 && scale.is_finite() { (vb - va).abs() / scale } else { 0.0 };
                        if d > e.max_rel_difference {
                            e.max_rel_difference = d;
                            e.worst_row = format!("{key} {} (runs {} and {})", spec.column, i + 1, j + 1);
                        }
                    }
                }
            }
        }
        for e in accuracy.values_mut() {
            if e.values_changed > 0 {
                e.tolerance_rel = power_of_ten_above(e.max_rel_difference).max(tol.rel);
            }
        }
        Ok(TimingBand {
            format: "skelbench-timing-band".into(),
            version: 1,
            command: command.to_string(),
            measured: reports.iter().map(|r| r.run.started.clone()).max().unwrap_or_default(),
            machine: reports[0].run.machine.clone(),
            runs: reports.iter().map(|r| r.dir.display().to_string()).collect(),
            run_command: reports[0].run.command.clone(),
            metrics,
            families,
            accuracy,
        })
    }
}

/// What happened to one value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Worse beyond the tolerance or band, or lost (now empty).
    Regression,
    /// Better beyond it, or gained.
    Improvement,
    /// An accuracy value that moved on a load case whose reference file changed between the
    /// reports (or, for the calibrated `frame-cal` family, in a scene where any reference
    /// changed): measured against a different truth, so not judged.
    Reference,
}

/// One value that moved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Change {
    /// The row.
    #[serde(flatten)]
    pub row: RowKey,
    /// The metric (CSV column).
    pub metric: String,
    /// Its kind.
    pub kind: Kind,
    /// Old value (`None`: empty cell).
    pub old: Option<f64>,
    /// New value.
    pub new: Option<f64>,
    /// `new / old` where both are non-zero numbers.
    pub ratio: Option<f64>,
    /// Regression or improvement.
    pub verdict: Verdict,
}

/// The comparison of two reports.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Comparison {
    /// Format tag `skelbench-compare`.
    pub format: String,
    /// Format version (1).
    pub version: u32,
    /// The old report folder.
    pub old: String,
    /// The new one.
    pub new: String,
    /// Old run's start time, revision, host.
    pub old_run: RunMeta,
    /// New run's.
    pub new_run: RunMeta,
    /// Accuracy tolerance used (of a reproducible family).
    pub tolerance: Tolerance,
    /// Relative accuracy tolerance per method family whose reruns were measured to differ
    /// (the larger of the measured spread's and `tolerance.rel`).
    pub accuracy_rel_by_family: BTreeMap<String, f64>,
    /// Timing factors used, per metric, per method family (`*`: a family not measured).
    pub timing_band: BTreeMap<String, BTreeMap<String, f64>>,
    /// Where the band came from.
    pub timing_band_source: String,
    /// Every value that moved beyond its tolerance or band, regressions first.
    pub changes: Vec<Change>,
    /// Rows of the old report that the new one lacks.
    pub missing_rows: Vec<RowKey>,
    /// Rows of the new report that the old one lacks.
    pub new_rows: Vec<RowKey>,
    /// Values compared and unchanged, per kind.
    pub unchanged: BTreeMap<String, usize>,
    /// Whether missing rows count as regressions.
    pub missing_is_regression: bool,
    /// `scene/load` cases whose reference file differs between the reports (their accuracy
    /// changes are [`Verdict::Reference`], not judged).
    #[serde(default)]
    pub changed_references: Vec<String>,
    /// Caveats: different settings, machines or build profiles.
    pub warnings: Vec<String>,
}

/// How to compare.
#[derive(Debug, Clone)]
pub struct Options {
    /// Accuracy tolerance.
    pub tolerance: Tolerance,
    /// Timing band.
    pub band: TimingBand,
    /// Whether rows missing from the new report are only reported (`true`) or regressions.
    pub allow_missing: bool,
}

impl Default for Options {
    fn default() -> Options {
        Options { tolerance: Tolerance::DEFAULT, band: TimingBand::measured(), allow_missing: false }
    }
}

/// Judges one pair of values of a metric; `None` if unchanged.
pub fn judge(kind: Kind, old: Option<f64>, new: Option<f64>, tolerance: &Tolerance, factor: f64) -> Option<Verdict> {
    match (old, new) {
        (None, None) => None,
        (Some(_), None) => Some(Verdict::Regression),
        (None, Some(_)) => Some(Verdict::Improvement),
        (Some(a), Some(b)) => {
            if a.is_nan() || b.is_nan() || a.is_infinite() || b.is_infinite() {
                return if tolerance.same(a, b) || a == b {
                    None
                } else if !b.is_finite() && a.is_finite() {
                    Some(Verdict::Regression)
                } else if !a.is_finite() && b.is_finite() {
                    Some(Verdict::Improvement)
                } else {
                    // both non-finite and different (NaN against infinity): a change for the worse
                    Some(Verdict::Regression)
                };
            }
            match kind {
                Kind::Accuracy => {
                    if tolerance.same(a, b) {
                        None
                    } else if b > a {
                        Some(Verdict::Regression)
                    } else {
                        Some(Verdict::Improvement)
                    }
                }
                Kind::Timing => {
                    if a <= 0.0 || b <= 0.0 {
                        return if a == b { None } else if b > a { Some(Verdict::Regression) } else { Some(Verdict::Improvement) };
                    }
                    let r = b / a;
                    if r > factor {
                        Some(Verdict::Regression)
                    } else if r < 1.0 / factor {
                        Some(Verdict::Improvement)
                    } else {
                        None
                    }
                }
            }
        }
    }
}

fn settings_trajectory(v: &Option<serde_json::Value>) -> Option<serde_json::Value> {
    v.as_ref().and_then(|s| s.get("trajectory").cloned())
}

/// Compares `old` with `new`.
pub fn compare(old: &ReportData, new: &ReportData, options: &Options) -> Comparison {
    // the load cases measured against a different reference file in the two reports
    let changed_references: BTreeSet<(String, String)> = old
        .references
        .iter()
        .filter(|(k, sha)| new.references.get(*k).is_some_and(|n| n != *sha))
        .map(|(k, _)| k.clone())
        .collect();
    let moved_with_reference = |key: &RowKey| {
        if family(&key.method) == "frame-cal" {
            changed_references.iter().any(|(scene, _)| *scene == key.scene)
        } else {
            changed_references.contains(&(key.scene.clone(), key.load.clone()))
        }
    };
    let mut changes = Vec::new();
    let mut unchanged: BTreeMap<String, usize> = [("accuracy".to_string(), 0), ("timing".to_string(), 0)].into_iter().collect();
    for spec in METRICS {
        let (a, b) = (&old.values[spec.column], &new.values[spec.column]);
        for (key, va) in a {
            let Some(vb) = b.get(key) else { continue };
            let factor = options.band.factor(spec.column, &key.method);
            let tolerance = Tolerance {
                abs: options.tolerance.abs,
                rel: options.tolerance.rel.max(options.band.accuracy_rel(&key.method).unwrap_or(0.0)),
            };
            match judge(spec.kind, *va, *vb, &tolerance, factor) {
                None => {
                    *unchanged.entry(match spec.kind {
                        Kind::Accuracy => "accuracy".into(),
                        Kind::Timing => "timing".into(),
                    })
                    .or_default() += 1
                }
                Some(verdict) => changes.push(Change {
                    verdict: if spec.kind == Kind::Accuracy && spec.file == "metrics.csv" && moved_with_reference(key) {
                        Verdict::Reference
                    } else {
                        verdict
                    },
                    row: key.clone(),
                    metric: spec.column.to_string(),
                    kind: spec.kind,
                    old: *va,
                    new: *vb,
                    ratio: va.zip(*vb).filter(|(x, _)| *x != 0.0).map(|(x, y)| y / x),
                }),
            }
        }
    }
    changes.sort_by(|x, y| (x.verdict, x.kind, &x.row, &x.metric).cmp(&(y.verdict, y.kind, &y.row, &y.metric)));
    let (old_rows, new_rows) = (old.rows(), new.rows());
    let missing_rows: Vec<RowKey> = old_rows.difference(&new_rows).cloned().collect();
    let added: Vec<RowKey> = new_rows.difference(&old_rows).cloned().collect();

    let mut warnings = Vec::new();
    let (mo, mn) = (&old.run.machine, &new.run.machine);
    if mo != mn {
        warnings.push(format!(
            "the runs are on different machines ({}, {} cores, {} / {}, {} cores, {}): timing changes may be the machine's",
            mo.cpu, mo.cores, mo.hostname, mn.cpu, mn.cores, mn.hostname
        ));
    }
    if old.run.profile != new.run.profile {
        warnings.push(format!("build profiles differ ({} / {}): timing changes may be the build's", old.run.profile, new.run.profile));
    }
    if let (Some(a), Some(b)) = (settings_trajectory(&old.settings), settings_trajectory(&new.settings)) {
        if a != b {
            warnings.push(format!("the latency trajectories differ ({a} / {b}): timing changes may be the settings'"));
        }
    }
    if old.settings.is_some() && new.settings.is_some() && old.settings != new.settings {
        let strip = |v: &serde_json::Value| {
            let mut v = v.clone();
            if let Some(o) = v.as_object_mut() {
                o.remove("trajectory");
            }
            v
        };
        let (a, b) = (strip(old.settings.as_ref().expect("some")), strip(new.settings.as_ref().expect("some")));
        if a != b {
            warnings.push(format!("the run settings differ ({a} / {b})"));
        }
    }
    Comparison {
        format: "skelbench-compare".into(),
        version: 1,
        old: old.dir.display().to_string(),
        new: new.dir.display().to_string(),
        old_run: old.run.clone(),
        new_run: new.run.clone(),
        tolerance: options.tolerance,
        accuracy_rel_by_family: options
            .band
            .accuracy
            .iter()
            .filter(|(_, a)| a.tolerance_rel > options.tolerance.rel)
            .map(|(f, a)| (f.clone(), a.tolerance_rel))
            .collect(),
        timing_band: TIMING_METRICS
            .iter()
            .map(|m| {
                let mut per: BTreeMap<String, f64> = options.band.families.iter().map(|(f, _)| (f.clone(), options.band.factor(m, f))).collect();
                per.insert("*".into(), options.band.metrics.get(*m).map_or(1.0, |b| b.factor));
                (m.to_string(), per)
            })
            .collect(),
        timing_band_source: options.band.command.clone(),
        changes,
        missing_rows,
        new_rows: added,
        unchanged,
        missing_is_regression: !options.allow_missing,
        changed_references: changed_references.iter().map(|(s, l)| format!("{s}/{l}")).collect(),
        warnings,
    }
}

fn value(x: Option<f64>) -> String {
    match x {
        None => "(none)".into(),
        Some(v) => format!("{v:.4e}"),
    }
}

fn change_cell(c: &Change) -> String {
    match (c.old, c.new, c.ratio) {
        (Some(_), Some(_), Some(r)) if r.is_finite() => match c.kind {
            Kind::Timing => format!("x{r:.3}"),
            Kind::Accuracy => format!("{:+.3}%", 100.0 * (r - 1.0)),
        },
        (Some(_), None, _) => "lost".into(),
        (None, Some(_), _) => "gained".into(),
        _ => "changed".into(),
    }
}

impl Comparison {
    /// The regressions.
    pub fn regressions(&self) -> Vec<&Change> {
        self.changes.iter().filter(|c| c.verdict == Verdict::Regression).collect()
    }

    /// The improvements.
    pub fn improvements(&self) -> Vec<&Change> {
        self.changes.iter().filter(|c| c.verdict == Verdict::Improvement).collect()
    }

    /// The accuracy values that moved with their reference (not judged).
    pub fn with_reference(&self) -> Vec<&Change> {
        self.changes.iter().filter(|c| c.verdict == Verdict::Reference).collect()
    }

    /// Whether the new report regresses: a regression, or (unless allowed) a missing row.
    pub fn is_regression(&self) -> bool {
        !self.regressions().is_empty() || (self.missing_is_regression && !self.missing_rows.is_empty())
    }

    fn table_rows(changes: &[&Change]) -> Vec<Vec<String>> {
        changes
            .iter()
            .map(|c| {
                vec![
                    c.row.scene.clone(),
                    c.row.load.clone(),
                    c.row.step.clone(),
                    c.row.method.clone(),
                    c.metric.clone(),
                    value(c.old),
                    value(c.new),
                    change_cell(c),
                ]
            })
            .collect()
    }

    fn header_lines(&self) -> Vec<String> {
        let spread: Vec<String> = self.accuracy_rel_by_family.iter().map(|(f, r)| format!("{f} {r:e}")).collect();
        let mut v = vec![
            format!("old: {} (started {}, revision {})", self.old, self.old_run.started, short(&self.old_run.git_revision)),
            format!("new: {} (started {}, revision {})", self.new, self.new_run.started, short(&self.new_run.git_revision)),
            format!(
                "accuracy tolerance: |new - old| <= {:e} + {:e} max(|old|, |new|), float formatting only; relative, for the families whose reruns differ (measured): {}",
                self.tolerance.abs,
                self.tolerance.rel,
                if spread.is_empty() { "none".to_string() } else { spread.join(", ") }
            ),
            "timing band per family (a ratio new/old beyond xF or /F is a change; *: a family not measured):".to_string(),
        ];
        for (m, per) in &self.timing_band {
            v.push(format!("  {m}: {}", per.iter().map(|(f, x)| format!("{f} {x}")).collect::<Vec<_>>().join(", ")));
        }
        v.push(format!("band source: {}", self.timing_band_source));
        v
    }

    fn verdict_line(&self) -> String {
        let r = self.regressions().len();
        let missing = self.missing_rows.len();
        if self.is_regression() {
            format!(
                "REGRESSION: {r} regressions{}",
                if missing > 0 && self.missing_is_regression { format!(", {missing} missing rows") } else { String::new() }
            )
        } else {
            "no regression".into()
        }
    }

    /// A plain text summary: regressions, improvements, missing and new rows, unchanged counts.
    pub fn text(&self, render: impl Fn(&[&str], &[Vec<String>]) -> String) -> String {
        let mut s = String::new();
        for l in self.header_lines() {
            let _ = writeln!(s, "{l}");
        }
        for w in &self.warnings {
            let _ = writeln!(s, "warning: {w}");
        }
        let header = ["scene", "load", "step", "method", "metric", "old", "new", "change"];
        for (title, list) in [("regressions", self.regressions()), ("improvements", self.improvements())] {
            let _ = writeln!(s, "\n{} {title}", list.len());
            if !list.is_empty() {
                s += &render(&header, &Comparison::table_rows(&list));
            }
        }
        if !self.changed_references.is_empty() {
            let _ = writeln!(
                s,
                "\n{} accuracy values moved with their reference, not judged ({} references changed: {}; compare.md lists them)",
                self.with_reference().len(),
                self.changed_references.len(),
                self.changed_references.join(", ")
            );
        }
        for (title, rows) in [("rows missing from the new report", &self.missing_rows), ("new rows", &self.new_rows)] {
            let _ = writeln!(s, "\n{} {title}", rows.len());
            for r in rows.iter() {
                let _ = writeln!(s, "  {r}");
            }
        }
        let _ = writeln!(
            s,
            "\nunchanged: {} accuracy values, {} timing values",
            self.unchanged.get("accuracy").copied().unwrap_or(0),
            self.unchanged.get("timing").copied().unwrap_or(0)
        );
        let _ = writeln!(s, "{}", self.verdict_line());
        s
    }

    /// The same in Markdown.
    pub fn markdown(&self) -> String {
        let mut s = String::from("# skelbench compare\n\n");
        for l in self.header_lines() {
            let _ = writeln!(s, "- {l}");
        }
        for w in &self.warnings {
            let _ = writeln!(s, "- warning: {w}");
        }
        let _ = writeln!(s, "\n**{}**", self.verdict_line());
        let header: Vec<String> = ["scene", "load", "step", "method", "metric", "old", "new", "change"].iter().map(|h| h.to_string()).collect();
        if !self.changed_references.is_empty() {
            let _ = writeln!(
                s,
                "\nReferences changed between the reports (accuracy on these load cases, and on every load of frame-cal in their scenes, is measured against a different truth and not judged): {}.",
                self.changed_references.join(", ")
            );
        }
        for (title, list) in [
            ("Regressions", self.regressions()),
            ("Improvements", self.improvements()),
            ("Moved with the reference (not judged)", self.with_reference()),
        ] {
            let _ = writeln!(s, "\n## {title} ({})\n", list.len());
            if !list.is_empty() {
                let t = crate::report::Table { header: header.clone(), rows: Comparison::table_rows(&list) };
                s += &t.markdown();
            }
        }
        for (title, rows) in [("Rows missing from the new report", &self.missing_rows), ("New rows", &self.new_rows)] {
            let _ = writeln!(s, "\n## {title} ({})\n", rows.len());
            for r in rows.iter() {
                let _ = writeln!(s, "- {r}");
            }
        }
        let _ = writeln!(
            s,
            "\nUnchanged: {} accuracy values, {} timing values.",
            self.unchanged.get("accuracy").copied().unwrap_or(0),
            self.unchanged.get("timing").copied().unwrap_or(0)
        );
        s
    }

    /// Writes `compare.json` and `compare.md` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        skelbench_scene::files::write_atomic(&dir.join("compare.json"), &serde_json::to_vec_pretty(self)?)?;
        skelbench_scene::files::write_atomic(&dir.join("compare.md"), self.markdown().as_bytes())?;
        Ok(())
    }
}

fn short(rev: &str) -> &str {
    &rev[..rev.len().min(10)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerance_covers_formatting_and_nothing_more() {
        let t = Tolerance::DEFAULT;
        assert!(t.same(0.0338757789776, 3.3875778977601176e-2));
        assert!(t.same(0.0, 5e-13));
        assert!(!t.same(0.0338757789776, 0.0338757789776 * (1.0 + 1e-7)));
        assert!(!t.same(1.0, 1.1));
        assert!(t.same(f64::NAN, f64::NAN) && !t.same(f64::NAN, 1.0));
    }

    #[test]
    fn judge_by_kind() {
        let t = Tolerance::DEFAULT;
        assert_eq!(judge(Kind::Accuracy, Some(0.1), Some(0.11), &t, 1.0), Some(Verdict::Regression));
        assert_eq!(judge(Kind::Accuracy, Some(0.1), Some(0.09), &t, 1.0), Some(Verdict::Improvement));
        assert_eq!(judge(Kind::Accuracy, Some(0.1), Some(0.1), &t, 1.0), None);
        assert_eq!(judge(Kind::Timing, Some(1e-6), Some(1.4e-6), &t, 1.5), None);
        assert_eq!(judge(Kind::Timing, Some(1e-6), Some(1.6e-6), &t, 1.5), Some(Verdict::Regression));
        assert_eq!(judge(Kind::Timing, Some(1e-6), Some(0.6e-6), &t, 1.5), Some(Verdict::Improvement));
        assert_eq!(judge(Kind::Timing, Some(1e-6), None, &t, 1.5), Some(Verdict::Regression));
        assert_eq!(judge(Kind::Accuracy, None, Some(0.2), &t, 1.0), Some(Verdict::Improvement));
        assert_eq!(judge(Kind::Accuracy, Some(0.2), Some(f64::NAN), &t, 1.0), Some(Verdict::Regression));
        assert_eq!(judge(Kind::Accuracy, None, None, &t, 1.0), None);
    }

    fn report(name: &str, median: &[(&str, f64)], rms: &[(&str, f64)]) -> ReportData {
        let row = |m: &str, load: &str| RowKey { scene: "s".into(), load: load.into(), step: if load == "-" { "-".into() } else { "0".into() }, method: m.into() };
        let mut values: BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>> = METRICS.iter().map(|m| (m.column, BTreeMap::new())).collect();
        for (m, v) in median {
            values.get_mut("median_s").unwrap().insert(row(m, "-"), Some(*v));
            values.get_mut("p99_s").unwrap().insert(row(m, "-"), Some(2.0 * v));
            values.get_mut("precompute_s").unwrap().insert(row(m, "-"), Some(1.0));
        }
        for (m, v) in rms {
            values.get_mut("rel_l2").unwrap().insert(row(m, "l"), Some(*v));
        }
        ReportData { dir: PathBuf::from(name), run: RunMeta::default(), settings: None, values, references: BTreeMap::new() }
    }

    /// Three runs: `a/x` median 1.0, 1.1, 0.9, `b/y` 2.0 every time. Largest log ratio (and
    /// 90th percentile of the six): ln(1.1 / 0.9); leaving out the run at 0.9 leaves the band
    /// ln 1.1, which 0.9 against 1.1 exceeds by ln(1.1 / 0.9) / ln 1.1: the margin. `b/y` gets
    /// the floor. `a/x`'s error differs by 3e-8 relative in one run, `b/y`'s not at all.
    #[test]
    fn band_measured_per_family_by_hand() {
        let runs = [
            report("1", &[("a/x", 1.0), ("b/y", 2.0)], &[("a/x", 0.5), ("b/y", 0.25)]),
            report("2", &[("a/x", 1.1), ("b/y", 2.0)], &[("a/x", 0.5 * (1.0 + 3e-8)), ("b/y", 0.25)]),
            report("3", &[("a/x", 0.9), ("b/y", 2.0)], &[("a/x", 0.5), ("b/y", 0.25)]),
        ];
        let band = TimingBand::measure(&runs, "test").unwrap();
        let spread = (1.1f64 / 0.9).ln();
        let margin = spread / 1.1f64.ln();
        let expect = ((margin * spread).exp() * 100.0).ceil() / 100.0;
        assert!((band.metrics["median_s"].margin - margin).abs() < 1e-12, "{}", band.metrics["median_s"].margin);
        assert!((band.metrics["median_s"].floor_abs_log_ratio - spread).abs() < 1e-12);
        assert_eq!(band.factor("median_s", "a/x"), expect);
        assert_eq!(band.factor("median_s", "b/other"), expect);
        // A family not measured: the floor (here the same as the largest) times the margin.
        assert_eq!(band.factor("median_s", "new/family"), expect);
        assert_eq!(band.metrics["median_s"].samples, 6);
        assert_eq!(band.factor("precompute_s", "a/x"), 1.0);
        assert_eq!(band.accuracy["a"].values_changed, 2);
        assert!((band.accuracy["a"].max_rel_difference - 3e-8).abs() < 1e-12);
        assert_eq!(band.accuracy["a"].tolerance_rel, 1e-7);
        assert_eq!(band.accuracy["b"].values_changed, 0);
        assert_eq!(band.accuracy["b"].tolerance_rel, Tolerance::DEFAULT.rel);

        // Judged with it: every run against every other passes; a 1e-6 change of a/x's error
        // is flagged, a 1e-8 one not; b/y's error may not move by 1e-8.
        let opts = Options { tolerance: Tolerance::DEFAULT, band: band.clone(), allow_missing: false };
        for (i, j) in [(0, 1), (0, 2), (1, 2), (2, 1)] {
            assert!(!compare(&runs[i], &runs[j], &opts).is_regression(), "{i} {j}");
        }
        let moved = |a: f64, b: f64| report("n", &[("a/x", 1.0), ("b/y", 2.0)], &[("a/x", 0.5 * (1.0 + a)), ("b/y", 0.25 * (1.0 + b))]);
        let c = compare(&runs[0], &moved(1e-6, 0.0), &opts);
        assert_eq!(c.regressions().len(), 1);
        assert_eq!(c.regressions()[0].row.method, "a/x");
        assert!(!compare(&runs[0], &moved(1e-8, 0.0), &opts).is_regression());
        assert!(compare(&runs[0], &moved(0.0, 1e-8), &opts).is_regression());
        // 1.05 times the band slower: flagged, for a/x as for b/y; 0.95 times: not.
        let slow = |f: f64, g: f64| report("n", &[("a/x", f), ("b/y", 2.0 * g)], &[("a/x", 0.5), ("b/y", 0.25)]);
        // (the synthetic p99 is twice the median, so it moves with it)
        let c = compare(&runs[0], &slow(1.05 * expect, 1.0), &opts);
        let r = c.regressions();
        assert_eq!(r.len(), 2);
        assert!(r.iter().all(|c| c.row.method == "a/x") && r.iter().any(|c| c.metric == "median_s"));
        assert_eq!(compare(&runs[0], &slow(1.0, 1.05 * expect), &opts).regressions()[0].row.method, "b/y");
        assert!(!compare(&runs[0], &slow(0.95 * expect, 0.95 * expect), &opts).is_regression());
        // An override widens every family.
        let mut wide = opts.clone();
        wide.band.set(None, 1.1 * expect);
        assert!(!compare(&runs[0], &slow(1.05 * expect, 1.05 * expect), &wide).is_regression());
    }

    /// A folder with a `results.json` of `version` (`None`: no version field) and the first
    /// format's tables.
    fn folder_of_version(name: &str, version: Option<serde_json::Value>) -> PathBuf {
        let d = std::env::temp_dir().join(format!("skelbench-compare-unit-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let mut results = serde_json::json!({ "format": "skelbench-report", "scenes": [] });
        if let Some(v) = version {
            results["version"] = v;
        }
        std::fs::write(d.join("results.json"), serde_json::to_vec(&results).unwrap()).unwrap();
        std::fs::write(d.join("run.json"), "{}").unwrap();
        std::fs::write(d.join("metrics.csv"), "scene,load,kind,step,method,vertex_rms,vertex_max\nbox,l,indent,0,zero/field,1,1\n").unwrap();
        std::fs::write(d.join("cost.csv"), "scene,method,median_s\nbox,zero/field,1e-9\n").unwrap();
        std::fs::write(d.join(crate::folder::COMPLETE), crate::folder::COMPLETE_TEXT).unwrap();
        d
    }

    #[test]
    fn a_report_of_another_version_is_refused_with_one_line_naming_it() {
        for (name, version, says) in [
            ("v1", Some(serde_json::json!(1)), "report format version 1; this skelbench reads version 2 (regenerate the report with skelbench run)"),
            ("none", None, "no report format version; this skelbench reads version 2 (regenerate the report with skelbench run)"),
            ("v3", Some(serde_json::json!(3)), "report format version 3; this skelbench reads version 2 (a newer skelbench wrote it)"),
            ("text", Some(serde_json::json!("2")), "report format version \"2\"; this skelbench reads version 2"),
        ] {
            let d = folder_of_version(name, version);
            let e = format!("{:#}", ReportData::read(&d).unwrap_err());
            assert_eq!(e.lines().count(), 1, "{e}");
            assert!(e.starts_with(&format!("{}: ", d.join("results.json").display())), "{e}");
            assert!(e.contains(says), "{name}: {e}");
            let _ = std::fs::remove_dir_all(&d);
        }
        // version 2 passes the check (and then reads its tables: these are the first format's)
        let d = folder_of_version("v2", Some(serde_json::json!(2)));
        assert!(check_report_format(&d).is_ok());
        let e = format!("{:#}", ReportData::read(&d).unwrap_err());
        assert!(e.contains("no column rel_l2"), "{e}");
        // Without its completion marker it is refused before its tables are read.
        std::fs::remove_file(d.join(crate::folder::COMPLETE)).unwrap();
        let e = format!("{:#}", ReportData::read(&d).unwrap_err());
        assert_eq!(e, format!("{}: not a complete report (no COMPLETE marker: the run that wrote it was interrupted or failed before finishing); rerun skelbench run", d.display()));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn reads_the_version_the_report_writer_writes() {
        assert_eq!(REPORT_VERSION, u64::from(crate::report::REPORT_VERSION));
    }

    #[test]
    fn the_new_accuracy_columns_and_failed_updates_are_judged_and_p999_is_not() {
        let columns: Vec<&str> = METRICS.iter().map(|m| m.column).collect();
        for c in ["rel_l2", "dent_rel_l2", "far_rel_l2", "max_error", "contact_error", "anchor_error", "rms_over_peak", "force_error", "stiffness_error", "inverted_triangles"] {
            assert!(METRICS.iter().any(|m| m.column == c && m.file == "metrics.csv" && m.kind == Kind::Accuracy), "{c}");
        }
        for c in ["memory_bytes", "failed_updates"] {
            assert!(METRICS.iter().any(|m| m.column == c && m.file == "cost.csv" && m.kind == Kind::Accuracy), "{c}");
        }
        let timing: Vec<&str> = METRICS.iter().filter(|m| m.kind == Kind::Timing).map(|m| m.column).collect();
        assert_eq!(timing, TIMING_METRICS);
        for old in ["vertex_rms", "vertex_max", "p999_s", "max_s"] {
            assert!(!columns.contains(&old), "{old}");
        }
        // more failed updates: a regression; fewer: an improvement
        let with_failed = |n: f64, err: f64| {
            let mut r = report("f", &[("a/x", 1.0)], &[("a/x", 0.5)]);
            let key = RowKey { scene: "s".into(), load: "-".into(), step: "-".into(), method: "a/x".into() };
            r.values.get_mut("failed_updates").unwrap().insert(key, Some(n));
            let key = RowKey { scene: "s".into(), load: "l".into(), step: "0".into(), method: "a/x".into() };
            r.values.get_mut("stiffness_error").unwrap().insert(key, Some(err));
            r
        };
        let opts = Options { tolerance: Tolerance::DEFAULT, band: TimingBand::measured(), allow_missing: false };
        let c = compare(&with_failed(0.0, 0.1), &with_failed(3.0, 0.1), &opts);
        assert_eq!(c.regressions().len(), 1);
        assert_eq!((c.regressions()[0].metric.as_str(), c.regressions()[0].kind), ("failed_updates", Kind::Accuracy));
        assert!(!compare(&with_failed(3.0, 0.1), &with_failed(0.0, 0.1), &opts).is_regression());
        let c = compare(&with_failed(0.0, 0.1), &with_failed(0.0, 0.2), &opts);
        assert_eq!(c.regressions().len(), 1);
        assert_eq!(c.regressions()[0].metric, "stiffness_error");
    }

    #[test]
    fn power_of_ten_above_by_hand() {
        assert_eq!(power_of_ten_above(2.13e-6), 1e-5);
        assert_eq!(power_of_ten_above(2e-3), 1e-2);
        assert_eq!(power_of_ten_above(0.5), 1.0);
    }

    #[test]
    fn committed_band_is_readable_and_wider_than_one() {
        let b = TimingBand::measured();
        for m in TIMING_METRICS {
            assert!(b.factor(m, "frame/paper") > 1.0, "{m}: {}", b.factor(m, "frame/paper"));
            assert!(b.metrics[m].samples > 0);
        }
    }
}
