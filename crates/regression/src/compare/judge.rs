//! The accuracy tolerance, the verdict on one value, and the comparison of two reports.

use std::collections::{BTreeMap, BTreeSet};

use serde::{Deserialize, Serialize};
use skelbench_report::run_info::RunInfo;

use super::*;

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

/// What happened to one value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Worse beyond the tolerance or band, or lost (now empty).
    Regression,
    /// Better beyond it, or gained.
    Improvement,
    /// An accuracy value that moved on a load case whose reference file changed between the
    /// reports (or, for a configuration that trained on its scene's references (`frame-cal`), in a scene where any reference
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
    pub kind: MetricKind,
    /// Old value (`None`: empty cell).
    pub old: Option<f64>,
    /// New value.
    pub new: Option<f64>,
    /// `new / old` where both are non-zero numbers.
    pub ratio: Option<f64>,
    /// The old value's 95 % interval over the timing rounds, where it was judged by intervals.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub old_interval: Option<[f64; 2]>,
    /// The new value's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub new_interval: Option<[f64; 2]>,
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
    pub old_run: RunInfo,
    /// New run's.
    pub new_run: RunInfo,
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
    /// Values compared and unchanged, per kind (`accuracy`, `timing`, `work`).
    pub unchanged: BTreeMap<String, usize>,
    /// Timing values not judged, by why: `below_floor` (both under [`UPDATE_FLOOR_S`] or
    /// [`PRECOMPUTE_FLOOR`]), `busy` (a run was timed on a busy machine).
    #[serde(default)]
    pub not_judged: BTreeMap<String, usize>,
    /// Why no timing was judged (a run timed on a busy machine), in one line; `None` when the
    /// timings were compared.
    #[serde(default)]
    pub timing_not_compared: Option<String>,
    /// The relative change of a counted operation or byte count beyond which it is a change.
    #[serde(default = "work_rel")]
    pub work_rel: f64,
    /// The floors (s) below which a time is not judged: `update` and `precompute`.
    #[serde(default)]
    pub timing_floor: BTreeMap<String, f64>,
    /// Whether missing rows count as regressions.
    pub missing_is_regression: bool,
    /// `scene/load` cases whose reference file differs between the reports (their accuracy
    /// changes are [`Verdict::Reference`], not judged).
    #[serde(default)]
    pub changed_references: Vec<String>,
    /// Caveats: different settings, machines or build profiles.
    pub warnings: Vec<String>,
}

fn work_rel() -> f64 {
    WORK_REL
}

/// How a timing pair came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimingJudgement {
    /// Inside the band (or the intervals overlap within it).
    Unchanged,
    /// Both values below the metric's floor: not judged.
    BelowFloor,
    /// A regression or an improvement.
    Changed(Verdict),
}

/// Judges one timing pair: not at all where both values are below `floor`; by the intervals
/// where both have one (a regression where `new.lo > old.hi * factor`, an improvement where
/// `new.hi * factor < old.lo`); else by the ratio of the values ([`judge`]).
pub fn judge_timing(old: Option<f64>, new: Option<f64>, old_interval: Option<[f64; 2]>, new_interval: Option<[f64; 2]>, factor: f64, floor: f64) -> TimingJudgement {
    if let (Some(a), Some(b)) = (old, new) {
        if a.is_finite() && b.is_finite() && a < floor && b < floor {
            return TimingJudgement::BelowFloor;
        }
        if let (Some([olo, ohi]), Some([nlo, nhi])) = (old_interval, new_interval) {
            if a.is_finite() && b.is_finite() {
                return if nlo > ohi * factor {
                    TimingJudgement::Changed(Verdict::Regression)
                } else if nhi * factor < olo {
                    TimingJudgement::Changed(Verdict::Improvement)
                } else {
                    TimingJudgement::Unchanged
                };
            }
        }
    }
    match judge(MetricKind::Timing, old, new, &Tolerance::DEFAULT, factor) {
        None => TimingJudgement::Unchanged,
        Some(v) => TimingJudgement::Changed(v),
    }
}

/// Judges one pair of values of a metric; `None` if unchanged (for counted work, also a count
/// the old report lacks: not counted then, so nothing to compare).
pub fn judge(kind: MetricKind, old: Option<f64>, new: Option<f64>, tolerance: &Tolerance, factor: f64) -> Option<Verdict> {
    match (old, new) {
        (None, None) => None,
        (None, Some(_)) if kind == MetricKind::Work => None,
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
                MetricKind::Accuracy => {
                    if tolerance.same(a, b) {
                        None
                    } else if b > a {
                        Some(Verdict::Regression)
                    } else {
                        Some(Verdict::Improvement)
                    }
                }
                MetricKind::Work => {
                    if (b - a).abs() <= WORK_REL * a.abs().max(b.abs()) {
                        None
                    } else if b > a {
                        Some(Verdict::Regression)
                    } else {
                        Some(Verdict::Improvement)
                    }
                }
                MetricKind::Timing => {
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

/// The line that says why no timing is judged, if either run was timed on a busy machine:
/// `timings not compared: NEW was timed on a busy machine (other processes 48 % of CPU time >
/// 10 %); comparing counted operations and bytes only`.
pub fn busy_line(old: Option<&LoadView>, new: Option<&LoadView>) -> Option<String> {
    let busy: Vec<(&str, &LoadView)> = [("OLD", old), ("NEW", new)].into_iter().filter_map(|(n, l)| l.filter(|l| l.busy).map(|l| (n, l))).collect();
    if busy.is_empty() {
        return None;
    }
    let share = |l: &LoadView| l.other_share.map_or_else(|| "an unknown share".to_string(), |s| format!("{:.0} %", 100.0 * s));
    let threshold = format!("{:.0} %", 100.0 * busy[0].1.threshold);
    let (who, shares) = match busy.as_slice() {
        [(n, l)] => (format!("{n} was timed on a busy machine"), share(l)),
        _ => ("OLD and NEW were timed on busy machines".to_string(), format!("{} and {}", share(busy[0].1), share(busy[1].1))),
    };
    Some(format!("timings not compared: {who} (other processes {shares} of CPU time > {threshold}); comparing counted operations and bytes only"))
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
        if old.trained.contains(&(key.scene.clone(), key.method.clone())) || new.trained.contains(&(key.scene.clone(), key.method.clone())) {
            changed_references.iter().any(|(scene, _)| *scene == key.scene)
        } else {
            changed_references.contains(&(key.scene.clone(), key.load.clone()))
        }
    };
    let timing_not_compared = busy_line(old.load.as_ref(), new.load.as_ref());
    let mut changes = Vec::new();
    let mut unchanged: BTreeMap<String, usize> = [MetricKind::Accuracy, MetricKind::Timing, MetricKind::Work].iter().map(|k| (k.name().to_string(), 0)).collect();
    let mut not_judged: BTreeMap<String, usize> = BTreeMap::new();
    for spec in METRICS {
        let (a, b) = (&old.values[spec.column], &new.values[spec.column]);
        let no_intervals = BTreeMap::new();
        let (ia, ib) = (old.intervals.get(spec.column).unwrap_or(&no_intervals), new.intervals.get(spec.column).unwrap_or(&no_intervals));
        for (key, va) in a {
            let Some(vb) = b.get(key) else { continue };
            let factor = options.band.factor(spec.column, &key.method);
            let tolerance = Tolerance {
                abs: options.tolerance.abs,
                rel: options.tolerance.rel.max(options.band.accuracy_rel(&key.method).unwrap_or(0.0)),
            };
            let (mut old_interval, mut new_interval) = (None, None);
            let verdict = match spec.kind {
                MetricKind::Timing if timing_not_compared.is_some() => {
                    *not_judged.entry("busy".into()).or_default() += 1;
                    continue;
                }
                MetricKind::Timing => {
                    let (x, y) = (ia.get(key).copied(), ib.get(key).copied());
                    if x.is_some() && y.is_some() {
                        (old_interval, new_interval) = (x, y);
                    }
                    match judge_timing(*va, *vb, x, y, factor, timing_floor(spec.column)) {
                        TimingJudgement::Unchanged => None,
                        TimingJudgement::BelowFloor => {
                            *not_judged.entry("below_floor".into()).or_default() += 1;
                            continue;
                        }
                        TimingJudgement::Changed(v) => Some(v),
                    }
                }
                // a count the old report lacks (not counted then): nothing to compare
                MetricKind::Work if va.is_none() => continue,
                kind => judge(kind, *va, *vb, &tolerance, factor),
            };
            match verdict {
                None => *unchanged.entry(spec.kind.name().into()).or_default() += 1,
                Some(verdict) => changes.push(Change {
                    verdict: if spec.kind == MetricKind::Accuracy && spec.file == "metrics.csv" && moved_with_reference(key) {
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
                    old_interval,
                    new_interval,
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
    if !mo.same_machine(mn) {
        warnings.push(format!("the runs are on different machines ({} / {}): timing changes may be the machine's", mo.identity(), mn.identity()));
    } else if let (Some(a), Some(b)) = (&mo.governor, &mn.governor) {
        if a != b {
            warnings.push(format!("the CPU frequency governors differ ({a} / {b}): timing changes may be the governor's"));
        }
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
                // a family not measured: the factor over every row (`factor` of a family not in the band)
                per.insert("*".into(), options.band.factor(m, "*"));
                (m.to_string(), per)
            })
            .collect(),
        timing_band_source: options.band.command.clone(),
        changes,
        missing_rows,
        new_rows: added,
        unchanged,
        not_judged,
        timing_not_compared,
        work_rel: WORK_REL,
        timing_floor: [("update".to_string(), UPDATE_FLOOR_S), ("precompute".to_string(), PRECOMPUTE_FLOOR)].into_iter().collect(),
        missing_is_regression: !options.allow_missing,
        changed_references: changed_references.iter().map(|(s, l)| format!("{s}/{l}")).collect(),
        warnings,
    }
}
