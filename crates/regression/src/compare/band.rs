//! The timing noise band: the factor by which a timing may move between two runs of the same
//! code on one machine, measured from reruns (`skelbench compare --measure-band`), and the
//! committed band (`timing_band.json`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use skelbench_report::run_info::Machine;

use super::*;
use crate::error::{RegressionError, Result};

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
    pub machine: Machine,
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

/// The committed measurement (`crates/regression/timing_band.json`).
pub const MEASURED_BAND_JSON: &str = include_str!("../../timing_band.json");

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    skelbench_metrics::quantile_sorted(sorted, q)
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
        serde_json::from_str(MEASURED_BAND_JSON).expect("crates/regression/timing_band.json is a skelbench-timing-band file")
    }

    /// Reads a band file.
    pub fn read(path: &Path) -> Result<TimingBand> {
        let band: TimingBand = serde_json::from_slice(&read_report_file(path)?).map_err(|e| RegressionError::json(path, "a skelbench-timing-band file", e))?;
        let wrong = |what: String| RegressionError::Band { file: path.to_owned(), what };
        if band.format != "skelbench-timing-band" {
            return Err(wrong(format!("format {:?}, not skelbench-timing-band", band.format)));
        }
        // A band file of before the p99.9 was judged has no p999_s: the p99's factor serves.
        for m in TIMING_METRICS.iter().filter(|m| **m != "p999_s") {
            match band.metrics.get(*m) {
                Some(b) if b.factor >= 1.0 && b.factor.is_finite() => {}
                _ => return Err(wrong(format!("no factor >= 1 for {m} (measure it with skelbench compare --measure-band)"))),
            }
        }
        Ok(band)
    }

    /// The factor of `metric` for the rows of `method`: its family's, else the one over
    /// every row (1 if absent: every change counts). A band file of before the p99.9 was
    /// judged has no `p999_s`: the p99's factor serves for it.
    pub fn factor(&self, metric: &str, method: &str) -> f64 {
        let of = |metric: &str| self.families.get(family(method)).and_then(|m| m.get(metric)).or_else(|| self.metrics.get(metric)).map(|b| b.factor);
        of(metric).or_else(|| (metric == "p999_s").then(|| of("p99_s")).flatten()).unwrap_or(1.0)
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
            return Err(RegressionError::Measure(format!("measuring the timing band needs at least two runs, got {}", reports.len())));
        }
        // A busy run's times are the other processes', not the machine's noise.
        if let Some(r) = reports.iter().find(|r| r.load.as_ref().is_some_and(|l| l.busy)) {
            let share = r.load.as_ref().and_then(|l| l.other_share).map_or_else(|| "an unknown share".to_string(), |s| format!("{:.0} %", 100.0 * s));
            return Err(RegressionError::Measure(format!(
                "{}: timed on a busy machine (other processes took {share} of the CPU time); its times are not the machine's noise: rerun it on a quiet machine",
                r.dir.display()
            )));
        }
        let pairs: Vec<(usize, usize)> = (0..reports.len()).flat_map(|i| (i + 1..reports.len()).map(move |j| (i, j))).collect();
        let every: Vec<usize> = (0..reports.len()).collect();
        let mut metrics = BTreeMap::new();
        let mut families: BTreeMap<String, BTreeMap<String, BandMeasure>> = BTreeMap::new();
        for m in TIMING_METRICS {
            let ratios = log_ratios(reports, &every, m);
            if ratios.is_empty() {
                return Err(RegressionError::Measure(format!("no row has {m} in two of the runs")));
            }
            let (floor, _) = log_bands(reports, &every, m);
            let margin = margin_of(reports, m);
            if !margin.is_finite() {
                return Err(RegressionError::Measure(format!("{m}: a family's rows agree exactly in every run but one, which no band can cover; measure with more runs")));
            }
            let mut by_family: BTreeMap<String, Vec<(f64, String)>> = BTreeMap::new();
            for (f, v, d) in &ratios {
                by_family.entry(f.clone()).or_default().push((*v, d.clone()));
            }
            let mut every_row = band_of(ratios.into_iter().map(|(_, v, d)| (v, d)).collect(), floor, margin);
            // A family not measured gets the machine's typical noise, not the noisiest family's.
            every_row.factor = ((margin * floor).exp() * 100.0).ceil() / 100.0;
            metrics.insert(m.to_string(), every_row);
            let typical = metrics[m].factor;
            for (f, r) in by_family {
                families.entry(f).or_default().insert(m.to_string(), band_of(r, floor, margin));
            }
            // Every family present in the runs gets a band, also one none of whose rows was
            // timed in two runs (its builds failed, say): the machine's typical noise.
            for f in reports.iter().flat_map(|r| r.values[m].keys().map(|k| family(&k.method).to_string())) {
                families.entry(f).or_default().entry(m.to_string()).or_insert_with(|| BandMeasure {
                    factor: typical,
                    max_abs_log_ratio: 0.0,
                    floor_abs_log_ratio: floor,
                    margin,
                    q99_abs_log_ratio: 0.0,
                    q95_abs_log_ratio: 0.0,
                    median_abs_log_ratio: 0.0,
                    worst_row: "no row of the family timed in two runs: the typical noise over every row".into(),
                    samples: 0,
                });
            }
        }
        let tol = Tolerance::DEFAULT;
        let mut accuracy: BTreeMap<String, AccuracySpread> = BTreeMap::new();
        for spec in METRICS.iter().filter(|m| m.kind == MetricKind::Accuracy) {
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
