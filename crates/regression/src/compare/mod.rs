//! Regression tracking: two report folders compared metric by metric.
//!
//! Both folders must be reports of format `skelbench-report` version [`REPORT_VERSION`]
//! (`results.json` `"format"` and `"version"`); a report of another version (or of none: the
//! first format did not always record it) is refused with one line naming its version and the
//! one this code reads, before any table is read ([`check_report_format`]).
//!
//! Rows are matched by their key in the report's CSV tables (see [`skelbench_report::report`]):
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
//! - **Timing** (`cost.csv`: `median_s`, `p99_s`, `p999_s` per-update latency, `precompute_s`):
//!   noise is told from change by the measured noise band `f` per metric and method family
//!   (measured on repeated runs of the suite on one machine: the largest ratio between any two
//!   runs, at least the 90th percentile over every row, widened by the leave-one-out margin,
//!   [`TimingBand::measure`]; the committed measurement is `crates/regression/timing_band.json`,
//!   made by `scripts/measure_timing_band.sh`). Where both reports carry the 95 % intervals of
//!   the update quantiles over the timing rounds (`median_s_lo`/`_hi`, ..., `cost.csv`), a
//!   quantile regressed only when the intervals separate by more than the band,
//!   `new.lo > old.hi * f`, and improved when `new.hi * f < old.lo`; otherwise (a report of
//!   the format before the rounds, the precompute, which is timed once) the point values are
//!   judged: the ratio `new / old` outside `[1 / f, f]`. A time is not judged where both values
//!   are below its floor: [`UPDATE_FLOOR_S`] (20 µs) for the update quantiles, where a 1 kHz
//!   loop has 50 times the room and the VM's scheduler moves a few microseconds by a factor of
//!   two, and [`PRECOMPUTE_FLOOR`] (10 ms, the verdict's) for the precompute. The maximum
//!   (`max_s`) is not judged: one sample, no interval.
//! - **Busy machine**: where either report's run was timed on a busy machine
//!   (`results.json` `load.busy`, else `run.json` `load.busy`: other processes took more than
//!   10 % of the machine's CPU time while it timed), no wall time is judged at all; one line
//!   says which run and why ([`Comparison::timing_not_compared`]).
//! - **Counted work** (`cost.csv`: `update_flops_mean`, `update_bytes_read_mean`,
//!   `update_bytes_written_mean`, their `_max`, `precompute_flops`, `precompute_bytes_read`,
//!   `precompute_bytes_written`): the operations and bytes a method counts are a function of
//!   the code and the inputs, not of the machine, so they are judged on a busy machine too,
//!   and always: a change beyond [`WORK_REL`] (1 %) relative is a regression (more) or an
//!   improvement (less). A count the old report lacks (a report before counting) is not
//!   judged; one the new report lost is a regression.
//! - A value present in the old report and absent in the new one (the step or the build now
//!   fails) is a regression; the reverse an improvement. A row of the old report missing from
//!   the new one is reported, and counts as a regression unless missing rows are allowed; new
//!   rows are reported.
//!
//! Files: `read.rs` (a report folder as read), `band.rs` (the timing noise band and its
//! measurement), `judge.rs` (the tolerance, the verdict per value, the comparison),
//! `output.rs` (the comparison as JSON and Markdown).

use serde::{Deserialize, Serialize};
use skelbench_report::csv_files::{CostRow, CsvRow, MetricsRow};

mod band;
mod judge;
mod output;
mod read;
#[cfg(test)]
mod noise_tests;

pub use band::{power_of_ten_above, AccuracySpread, BandMeasure, TimingBand, MEASURED_BAND_JSON};
pub use judge::{busy_line, compare, judge, judge_timing, Change, Comparison, TimingJudgement, Tolerance, Verdict};
pub use read::{check_complete, check_report_format, read_report_file, read_run, read_table, LoadView, ReportData, ResultsView, SceneView, TrainedView, REPORT_FORMAT, REPORT_VERSION, REQUIRED_FILES};

/// Which kind of metric: decides how a change is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MetricKind {
    /// A deterministic figure: judged by [`Tolerance`].
    Accuracy,
    /// A measured time: judged by [`TimingBand`] (not at all when a run was busy).
    Timing,
    /// Counted operations or bytes: machine-independent, judged by [`WORK_REL`].
    Work,
}

impl MetricKind {
    /// Its name in the unchanged counts of `compare.json`.
    pub fn name(self) -> &'static str {
        match self {
            MetricKind::Accuracy => "accuracy",
            MetricKind::Timing => "timing",
            MetricKind::Work => "work",
        }
    }
}

/// Update quantiles (median, p99, p99.9) whose old and new values are both below this (s) are
/// not judged: 20 µs, a fiftieth of the 1 kHz budget, where the scheduler's and the
/// frequency's noise is of the order of the time itself.
pub const UPDATE_FLOOR_S: f64 = 20e-6;

/// Precompute times whose old and new values are both below this (s) are not judged (the
/// verdict's floor, [`skelbench_report::run_info::PRECOMPUTE_FLOOR`]: 10 ms).
pub const PRECOMPUTE_FLOOR: f64 = skelbench_report::run_info::PRECOMPUTE_FLOOR;

/// The relative change of a counted operation or byte count beyond which it is a change: 1 %
/// (the counts are deterministic; the margin is for a mean over a trajectory that a future
/// change of its length moves slightly).
pub const WORK_REL: f64 = 0.01;

/// Where a compared value is read: a typed row of `metrics.csv` or of `cost.csv`.
#[derive(Debug, Clone, Copy)]
pub enum Source {
    /// A value of a [`MetricsRow`].
    Metrics(fn(&MetricsRow) -> Option<f64>),
    /// A value of a [`CostRow`].
    Cost(fn(&CostRow) -> Option<f64>),
}

/// One compared column of a report table. Every one is "lower is better".
#[derive(Debug, Clone, Copy)]
pub struct MetricSpec {
    /// The CSV file of the report.
    pub file: &'static str,
    /// Its column (the name in the file and in `compare.json`).
    pub column: &'static str,
    /// How a change is judged.
    pub kind: MetricKind,
    /// The field of the typed row that holds it.
    pub source: Source,
}

impl MetricSpec {
    /// The field of a `metrics.csv` row, if it is one.
    pub fn metrics(&self) -> Option<fn(&MetricsRow) -> Option<f64>> {
        match self.source {
            Source::Metrics(f) => Some(f),
            Source::Cost(_) => None,
        }
    }

    /// The field of a `cost.csv` row, if it is one.
    pub fn cost(&self) -> Option<fn(&CostRow) -> Option<f64>> {
        match self.source {
            Source::Cost(f) => Some(f),
            Source::Metrics(_) => None,
        }
    }
}

const fn m(column: &'static str, get: fn(&MetricsRow) -> Option<f64>) -> MetricSpec {
    MetricSpec { file: MetricsRow::FILE, column, kind: MetricKind::Accuracy, source: Source::Metrics(get) }
}

const fn c(column: &'static str, kind: MetricKind, get: fn(&CostRow) -> Option<f64>) -> MetricSpec {
    MetricSpec { file: CostRow::FILE, column, kind, source: Source::Cost(get) }
}

/// The compared metrics: fields of the writer's typed rows ([`MetricsRow`], [`CostRow`]) under
/// their column names (a test holds each name to the field it reads).
pub const METRICS: [MetricSpec; 25] = [
    m("rel_l2", |r| r.rel_l2),
    m("dent_rel_l2", |r| r.dent_rel_l2),
    m("far_rel_l2", |r| r.far_rel_l2),
    m("max_error", |r| r.max_error),
    m("contact_error", |r| r.contact_error),
    m("anchor_error", |r| r.anchor_error),
    m("rms_over_peak", |r| r.rms_over_peak),
    m("force_error", |r| r.force_error),
    m("stiffness_error", |r| r.stiffness_error),
    m("inverted_triangles", |r| Some(r.inverted_triangles as f64)),
    c("memory_bytes", MetricKind::Accuracy, |r| r.memory_bytes.map(|b| b as f64)),
    c("failed_updates", MetricKind::Accuracy, |r| r.failed_updates.map(|b| b as f64)),
    c("median_s", MetricKind::Timing, |r| r.median),
    c("p99_s", MetricKind::Timing, |r| r.p99),
    c("p999_s", MetricKind::Timing, |r| r.p999),
    c("precompute_s", MetricKind::Timing, |r| r.precompute),
    c("update_flops_mean", MetricKind::Work, |r| r.update_flops_mean),
    c("update_bytes_read_mean", MetricKind::Work, |r| r.update_bytes_read_mean),
    c("update_bytes_written_mean", MetricKind::Work, |r| r.update_bytes_written_mean),
    c("update_flops_max", MetricKind::Work, |r| r.update_flops_max.map(|x| x as f64)),
    c("update_bytes_read_max", MetricKind::Work, |r| r.update_bytes_read_max.map(|x| x as f64)),
    c("update_bytes_written_max", MetricKind::Work, |r| r.update_bytes_written_max.map(|x| x as f64)),
    c("precompute_flops", MetricKind::Work, |r| r.precompute_flops.map(|x| x as f64)),
    c("precompute_bytes_read", MetricKind::Work, |r| r.precompute_bytes_read.map(|x| x as f64)),
    c("precompute_bytes_written", MetricKind::Work, |r| r.precompute_bytes_written.map(|x| x as f64)),
];

/// The timing metrics, in [`METRICS`] order: the ones the band measures and `compare` judges.
pub const TIMING_METRICS: [&str; 4] = ["median_s", "p99_s", "p999_s", "precompute_s"];

/// The timing metrics of an update (the others, the precompute, are timed once and have no
/// interval): each with the `cost.csv` fields of its 95 % interval over the timing rounds.
pub const INTERVALS: [(&str, fn(&CostRow) -> Option<[f64; 2]>); 3] = [
    ("median_s", |r| r.median_lo.zip(r.median_hi).map(|(a, b)| [a, b])),
    ("p99_s", |r| r.p99_lo.zip(r.p99_hi).map(|(a, b)| [a, b])),
    ("p999_s", |r| r.p999_lo.zip(r.p999_hi).map(|(a, b)| [a, b])),
];

/// The floor (s) below which a timing `metric` is not judged when both values are under it.
pub fn timing_floor(metric: &str) -> f64 {
    if metric == "precompute_s" {
        PRECOMPUTE_FLOOR
    } else {
        UPDATE_FLOOR_S
    }
}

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

/// The family of `family/config`.
pub fn family(method: &str) -> &str {
    method.split('/').next().unwrap_or(method)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::{BTreeMap, BTreeSet};
    use std::path::PathBuf;

    use skelbench_report::run_info::RunInfo;

    /// Each compared metric reads the field of the column it is named after: its value, on
    /// every row of the committed example report, is the number in that column's cell.
    #[test]
    fn every_compared_column_is_one_the_report_writes() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reports/default-suite");
        for file in [MetricsRow::FILE, CostRow::FILE] {
            let bytes = std::fs::read(dir.join(file)).unwrap();
            let mut raw = csv::Reader::from_reader(bytes.as_slice());
            let header: Vec<String> = raw.headers().unwrap().iter().map(String::from).collect();
            let cells: Vec<Vec<String>> = raw.records().map(|r| r.unwrap().iter().map(String::from).collect()).collect();
            let metrics: Vec<MetricsRow> = if file == MetricsRow::FILE { read_table(&dir).unwrap() } else { Vec::new() };
            let cost: Vec<CostRow> = if file == CostRow::FILE { read_table(&dir).unwrap() } else { Vec::new() };
            for spec in METRICS.iter().filter(|s| s.file == file) {
                // a column added after the committed report was written is read empty there
                if file == CostRow::FILE && CostRow::ADDED_LATER.contains(&spec.column) && !header.iter().any(|h| h == spec.column) {
                    continue;
                }
                let k = header.iter().position(|h| h == spec.column).unwrap_or_else(|| panic!("{file}: no column {}", spec.column));
                for (n, row) in cells.iter().enumerate() {
                    let cell: Option<f64> = (!row[k].is_empty()).then(|| row[k].parse().unwrap());
                    let typed = match spec.source {
                        Source::Metrics(f) => f(&metrics[n]),
                        Source::Cost(f) => f(&cost[n]),
                    };
                    assert_eq!(typed.map(f64::to_bits), cell.map(f64::to_bits), "{file} line {}: {}", n + 2, spec.column);
                }
            }
        }
        for m in TIMING_METRICS {
            assert!(METRICS.iter().any(|s| s.column == m && s.kind == MetricKind::Timing), "{m}");
        }
    }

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
        assert_eq!(judge(MetricKind::Accuracy, Some(0.1), Some(0.11), &t, 1.0), Some(Verdict::Regression));
        assert_eq!(judge(MetricKind::Accuracy, Some(0.1), Some(0.09), &t, 1.0), Some(Verdict::Improvement));
        assert_eq!(judge(MetricKind::Accuracy, Some(0.1), Some(0.1), &t, 1.0), None);
        assert_eq!(judge(MetricKind::Timing, Some(1e-6), Some(1.4e-6), &t, 1.5), None);
        assert_eq!(judge(MetricKind::Timing, Some(1e-6), Some(1.6e-6), &t, 1.5), Some(Verdict::Regression));
        assert_eq!(judge(MetricKind::Timing, Some(1e-6), Some(0.6e-6), &t, 1.5), Some(Verdict::Improvement));
        assert_eq!(judge(MetricKind::Timing, Some(1e-6), None, &t, 1.5), Some(Verdict::Regression));
        assert_eq!(judge(MetricKind::Accuracy, None, Some(0.2), &t, 1.0), Some(Verdict::Improvement));
        assert_eq!(judge(MetricKind::Accuracy, Some(0.2), Some(f64::NAN), &t, 1.0), Some(Verdict::Regression));
        assert_eq!(judge(MetricKind::Accuracy, None, None, &t, 1.0), None);
    }

    fn report(name: &str, median: &[(&str, f64)], rms: &[(&str, f64)]) -> ReportData {
        let row = |m: &str, load: &str| RowKey { scene: "s".into(), load: load.into(), step: if load == "-" { "-".into() } else { "0".into() }, method: m.into() };
        let mut values: BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>> = METRICS.iter().map(|m| (m.column, BTreeMap::new())).collect();
        for (m, v) in median {
            values.get_mut("median_s").unwrap().insert(row(m, "-"), Some(*v));
            values.get_mut("p99_s").unwrap().insert(row(m, "-"), Some(2.0 * v));
            values.get_mut("p999_s").unwrap().insert(row(m, "-"), Some(3.0 * v));
            values.get_mut("precompute_s").unwrap().insert(row(m, "-"), Some(1.0));
        }
        for (m, v) in rms {
            values.get_mut("rel_l2").unwrap().insert(row(m, "l"), Some(*v));
        }
        ReportData { dir: PathBuf::from(name), run: RunInfo::default(), settings: None, values, references: BTreeMap::new(), trained: BTreeSet::new(), intervals: BTreeMap::new(), load: None }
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
        // (the synthetic p99 and p99.9 are twice and three times the median, so they move with it)
        let c = compare(&runs[0], &slow(1.05 * expect, 1.0), &opts);
        let r = c.regressions();
        assert_eq!(r.len(), 3);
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
        std::fs::write(d.join(skelbench_report::folder::COMPLETE), skelbench_report::folder::COMPLETE_TEXT).unwrap();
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
            let e = ReportData::read(&d).unwrap_err().to_string();
            assert_eq!(e.lines().count(), 1, "{e}");
            assert!(e.starts_with(&format!("{}: ", d.join("results.json").display())), "{e}");
            assert!(e.contains(says), "{name}: {e}");
            let _ = std::fs::remove_dir_all(&d);
        }
        // version 2 passes the check (and then reads its tables: these are the first format's)
        let d = folder_of_version("v2", Some(serde_json::json!(2)));
        assert!(check_report_format(&d).is_ok());
        let e = ReportData::read(&d).unwrap_err().to_string();
        assert!(e.starts_with(&format!("{}: no column ", d.join("metrics.csv").display())) && e.contains(" rel_l2,"), "{e}");
        // Without its completion marker it is refused before its tables are read.
        std::fs::remove_file(d.join(skelbench_report::folder::COMPLETE)).unwrap();
        let e = ReportData::read(&d).unwrap_err().to_string();
        assert_eq!(e, format!("{}: not a complete report (no COMPLETE marker: the run that wrote it was interrupted or failed before finishing); rerun skelbench run", d.display()));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn reads_the_version_the_report_writer_writes() {
        assert_eq!(REPORT_VERSION, u64::from(skelbench_report::report::REPORT_VERSION));
    }

    #[test]
    fn the_new_accuracy_columns_and_failed_updates_are_judged_and_p999_and_work_are_too() {
        let columns: Vec<&str> = METRICS.iter().map(|m| m.column).collect();
        for c in ["rel_l2", "dent_rel_l2", "far_rel_l2", "max_error", "contact_error", "anchor_error", "rms_over_peak", "force_error", "stiffness_error", "inverted_triangles"] {
            assert!(METRICS.iter().any(|m| m.column == c && m.file == "metrics.csv" && m.kind == MetricKind::Accuracy), "{c}");
        }
        for c in ["memory_bytes", "failed_updates"] {
            assert!(METRICS.iter().any(|m| m.column == c && m.file == "cost.csv" && m.kind == MetricKind::Accuracy), "{c}");
        }
        let timing: Vec<&str> = METRICS.iter().filter(|m| m.kind == MetricKind::Timing).map(|m| m.column).collect();
        assert_eq!(timing, TIMING_METRICS);
        let work: Vec<&str> = METRICS.iter().filter(|m| m.kind == MetricKind::Work).map(|m| m.column).collect();
        assert_eq!(work.len(), 9);
        assert!(work.iter().all(|c| CostRow::ADDED_LATER.contains(c)), "{work:?}");
        for old in ["vertex_rms", "vertex_max", "max_s"] {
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
        assert_eq!((c.regressions()[0].metric.as_str(), c.regressions()[0].kind), ("failed_updates", MetricKind::Accuracy));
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
            // the p99.9's band is the p99's until it is remeasured (timing_band.json says so)
            assert!(b.metrics[m].samples > 0 || m == "p999_s", "{m}");
        }
        // every family of the committed report has a band of its own for every timing metric
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reports/default-suite");
        let cost: Vec<CostRow> = read_table(&dir).unwrap();
        for row in &cost {
            for m in TIMING_METRICS {
                assert!(b.families.get(family(&row.method)).is_some_and(|f| f.contains_key(m)), "{} {m}: no band", row.method);
            }
        }
    }
}
