//! `skelbench compare OLD_REPORT NEW_REPORT`: every metric that moved beyond its tolerance or
//! noise band, with exit code 3 on a regression; `--measure-band` measures the timing band
//! from reruns of the suite. Both folders must be reports of format version 2
//! (`results.json`) carrying the completion marker (`COMPLETE`, written last by the run); a
//! folder that is not a report, a report of another version, or one without the marker (a run
//! killed or failed while writing it) is bad input (exit 2) with one line naming the folder.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use skelbench_regression::compare::{self, Options, ReportData, TimingBand, Tolerance, TIMING_METRICS};
use skelbench_regression::error::RegressionError;

use crate::outcome::Outcome;
use crate::table;

/// The error of the regression crate as the binary reports it: a file that could not be
/// written stays a [`skelbench_scene::files::WriteError`] (exit 4), every other one is bad
/// input (exit 2).
pub fn from_regression(e: RegressionError) -> anyhow::Error {
    match e {
        RegressionError::Write(w) => w.into(),
        e => e.into(),
    }
}

/// How changes are judged (shared by `compare` and `run --baseline`).
#[derive(Debug, Clone, Args)]
pub struct JudgeArgs {
    /// Timing band override: FACTOR for every timing metric, or METRIC=FACTOR for one
    /// (median_s, p99_s, p999_s, precompute_s; repeatable). An update quantile whose rounds'
    /// 95 % intervals are apart by more than FACTOR (new lo > old hi x FACTOR, or new hi x
    /// FACTOR < old lo) is a change; without intervals (older reports, the precompute), a ratio
    /// new/old outside [1/FACTOR, FACTOR]. Times below 20 us (update) or 10 ms (precompute) in
    /// both reports are not judged, nor any time when a run was timed on a busy machine.
    /// Default: the band measured on reruns of the suite (crates/regression/timing_band.json).
    #[arg(long = "timing-band", value_name = "[METRIC=]FACTOR")]
    timing_band: Vec<String>,
    /// A band file written by `compare --measure-band` instead of the committed one.
    #[arg(long = "band-file", value_name = "FILE")]
    band_file: Option<PathBuf>,
    /// Accuracy tolerance, absolute part: |new - old| <= ABS + REL max(|old|, |new|) is
    /// unchanged (the default covers float formatting only: the methods are deterministic).
    #[arg(long = "abs-tol", default_value_t = Tolerance::DEFAULT.abs, value_name = "ABS")]
    abs_tol: f64,
    /// Accuracy tolerance, relative part.
    #[arg(long = "rel-tol", default_value_t = Tolerance::DEFAULT.rel, value_name = "REL")]
    rel_tol: f64,
    /// Report rows of the old report that the new one lacks without counting them as a
    /// regression.
    #[arg(long)]
    allow_missing: bool,
}

impl JudgeArgs {
    /// The comparison options these flags give.
    pub fn options(&self) -> Result<Options> {
        if !(self.abs_tol >= 0.0 && self.rel_tol >= 0.0 && self.abs_tol.is_finite() && self.rel_tol.is_finite()) {
            bail!("--abs-tol {} --rel-tol {}: tolerances must be finite and non-negative", self.abs_tol, self.rel_tol);
        }
        let mut band = match &self.band_file {
            Some(p) => TimingBand::read(p).map_err(from_regression)?,
            None => TimingBand::measured(),
        };
        for spec in &self.timing_band {
            let (metric, factor) = match spec.split_once('=') {
                Some((m, f)) => (Some(m.trim()), f.trim()),
                None => (None, spec.trim()),
            };
            if let Some(m) = metric {
                if !TIMING_METRICS.contains(&m) {
                    bail!("--timing-band {spec}: no timing metric {m} (one of {})", TIMING_METRICS.join(", "));
                }
            }
            let factor: f64 = factor.parse().ok().filter(|f: &f64| *f >= 1.0 && f.is_finite()).with_context(|| {
                format!("--timing-band {spec}: the factor must be a number >= 1 (1.5: a change beyond x1.5 or /1.5)")
            })?;
            band.set(metric, factor);
        }
        Ok(Options { tolerance: Tolerance { abs: self.abs_tol, rel: self.rel_tol }, band, allow_missing: self.allow_missing })
    }
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// OLD_REPORT NEW_REPORT (report folders written by `skelbench run`, report format
    /// version 2); with --measure-band, two or more reruns of the same suite on one machine.
    #[arg(required = true, value_name = "REPORT")]
    reports: Vec<PathBuf>,
    /// Folder for compare.json and compare.md (default: the new report folder); with
    /// --measure-band, the band file to write (default: standard output).
    #[arg(long, value_name = "PATH")]
    out: Option<PathBuf>,
    /// Measure the timing noise band from the reruns given instead of comparing: per timing
    /// metric and method family (every family present in the runs) the largest ratio between
    /// any two runs, widened by the leave-one-out margin. A run timed on a busy machine is
    /// refused: its times are not the machine's noise.
    #[arg(long)]
    measure_band: bool,
    #[command(flatten)]
    judge: JudgeArgs,
}

/// Compares the reports in `old` and `new` (already read), prints the summary on standard
/// output, writes compare.json and compare.md into `out` (named as in `shown`: a run writes
/// into its partial folder, renamed afterwards); `Regression` if there is one.
pub fn compare_and_write(old: &ReportData, new: &ReportData, options: &Options, out: &Path, shown: &Path) -> Result<Outcome> {
    let c = compare::compare(old, new, options);
    print!("{}", c.text(|h, rows| table::render(h, rows, &[2, 5, 6, 7])));
    c.write(out)?;
    println!("written: {} and compare.md", shown.join("compare.json").display());
    Ok(if c.is_regression() { Outcome::Regression } else { Outcome::Ok })
}

pub fn compare(args: CompareArgs) -> Result<Outcome> {
    if args.measure_band {
        if args.reports.len() < 2 {
            bail!("--measure-band: give two or more report folders (reruns of the same suite)");
        }
        let reports: Vec<ReportData> = args.reports.iter().map(|d| ReportData::read(d).map_err(from_regression)).collect::<Result<_>>()?;
        let command = std::env::args().collect::<Vec<_>>().join(" ");
        let band = TimingBand::measure(&reports, &command).map_err(from_regression)?;
        let json = serde_json::to_string_pretty(&band)? + "\n";
        match &args.out {
            Some(p) => {
                skelbench_scene::files::write_atomic(p, json.as_bytes())?;
                for (m, b) in &band.metrics {
                    println!(
                        "{m}: every row x{} (largest |ln ratio| {:.4} at {}; floor {:.4}; leave-one-out margin {:.3}; {} ratios)",
                        b.factor, b.max_abs_log_ratio, b.worst_row, b.floor_abs_log_ratio, b.margin, b.samples
                    );
                    for (f, per) in &band.families {
                        if let Some(x) = per.get(m) {
                            println!("  {f}: x{} (largest |ln ratio| {:.4})", x.factor, x.max_abs_log_ratio);
                        }
                    }
                }
                for (f, a) in &band.accuracy {
                    println!(
                        "accuracy {f}: {} of {} values differ between runs, largest relative difference {:.3e}; tolerance {:e}",
                        a.values_changed, a.values_compared, a.max_rel_difference, a.tolerance_rel
                    );
                }
                println!("written: {}", p.display());
            }
            None => print!("{json}"),
        }
        return Ok(Outcome::Ok);
    }
    let [old, new] = args.reports.as_slice() else {
        bail!("compare takes two report folders, OLD_REPORT NEW_REPORT (got {})", args.reports.len());
    };
    let options = args.judge.options()?;
    let (old, new) = (ReportData::read(old).map_err(from_regression)?, ReportData::read(new).map_err(from_regression)?);
    if let Some(out) = &args.out {
        // As `run --out`: a link or a path under a file is the caller's mistake (exit 2).
        crate::out::check_folder("--out", out)?;
    }
    let out = args.out.clone().unwrap_or_else(|| new.dir.clone());
    compare_and_write(&old, &new, &options, &out, &out)
}
