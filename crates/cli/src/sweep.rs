//! `skelbench sweep`: run the methods over parameter sweeps (`sweeps/NAME/`, see
//! `skelbench_suite::sweep`, `skelbench_report::sweep_page`) and write the sweep report: every method's error and failures
//! at each point, as curves against the parameter or maps over the top face.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use skelbench_suite::observer::Observer;
use skelbench_suite::sweep::{Manifest, SweepError, SweepResult, TopFace};
use skelbench_suite::sweep_run::{self, SweepOptions};
use skelbench_suite::SceneInput;

use crate::outcome::Outcome;
use crate::progress::Bar;
use crate::root::find_root;
use crate::run::{check_inputs, registry, scene_paths, Checked};

/// The sweeps folder, relative to the root.
pub const SWEEPS_DIR: &str = "sweeps";

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Sweeps to run: folders holding a sweep.toml, or names of folders under ROOT/sweeps.
    /// Default: every ROOT/sweeps/*/sweep.toml.
    #[arg(value_name = "SWEEP")]
    sweeps: Vec<String>,
    /// Repository root (default: the nearest folder upwards that holds meshes/scenes).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
    /// Report folder (default: ROOT/reports/sweep-TIMESTAMP, a new folder; `--example` writes
    /// the committed sweep report ROOT/reports/sweeps instead).
    #[arg(long, value_name = "DIR", conflicts_with = "example")]
    out: Option<PathBuf>,
    /// Regenerate the committed sweep report, ROOT/reports/sweeps (tracked files: only for
    /// every sweep with its default methods).
    #[arg(long)]
    example: bool,
    /// Only these methods: FAMILY (all its configurations) or FAMILY/CONFIG (repeatable).
    /// Default: each family's sweep configurations, but none of a family that trains, whose
    /// training needs load cases a sweep point lacks (a fit on the point itself would be
    /// in-sample).
    #[arg(long = "method", value_name = "SPEC")]
    method: Vec<String>,
    /// Only these readings (configuration names, repeatable).
    #[arg(long = "reading", value_name = "CONFIG")]
    reading: Vec<String>,
    /// Relative L2 field error above which a point counts as a failure of the method (1 = an
    /// error as large as the field, what predicting no motion scores).
    #[arg(long, default_value_t = 1.0, value_name = "FRACTION")]
    fail_above: f64,
    /// Time the updates of every sweep (default: only sweeps whose manifest says
    /// `timing = true`).
    #[arg(long, conflicts_with = "no_timing")]
    timing: bool,
    /// Time no sweep's updates.
    #[arg(long)]
    no_timing: bool,
    /// Timed updates per method and scene when timing (1,000 to 1,000,000, a fixed count;
    /// configurations that declare a prefix are timed over its first 1,000).
    #[arg(long, default_value_t = 10_000, value_name = "N")]
    updates: usize,
    /// Write no charts.
    #[arg(long)]
    no_charts: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    /// Write into an --out folder that holds files skelbench did not write (it is then moved
    /// aside to OUT.previous-UTC and kept).
    #[arg(long)]
    force: bool,
}

fn sweep_dirs(root: &Path, named: &[String]) -> Result<Vec<PathBuf>> {
    if named.is_empty() {
        let base = root.join(SWEEPS_DIR);
        let mut dirs: Vec<PathBuf> = std::fs::read_dir(&base)
            .with_context(|| format!("cannot list the sweeps folder {}", base.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.join("sweep.toml").is_file())
            .collect();
        dirs.sort();
        if dirs.is_empty() {
            bail!("no sweeps (*/sweep.toml) in {}; write them with: python -m fem_reference.sweeps generate", base.display());
        }
        return Ok(dirs);
    }
    named
        .iter()
        .map(|n| {
            let p = PathBuf::from(n);
            // `exists`, not `is_file`: a sweep.toml that is not a regular file is refused by
            // the manifest's reader, naming what it is.
            let p = if p.join("sweep.toml").exists() { p } else { root.join(SWEEPS_DIR).join(n) };
            if p.join("sweep.toml").exists() {
                Ok(p)
            } else {
                bail!("{n}: no sweep.toml there nor in {}", root.join(SWEEPS_DIR).join(n).display())
            }
        })
        .collect()
}

pub fn sweep(args: SweepArgs) -> Result<Outcome> {
    if !(args.fail_above > 0.0 && args.fail_above.is_finite()) {
        bail!("--fail-above {}: must be a positive finite fraction (1 = an error as large as the field)", args.fail_above);
    }
    if !(1000..=1_000_000).contains(&args.updates) {
        bail!("--updates {}: the latency trajectory takes 1000 to 1000000 updates", args.updates);
    }
    let root = find_root(args.root.clone())?;
    let dirs = sweep_dirs(&root, &args.sweeps)?;
    let manifests: Vec<(PathBuf, Manifest)> = dirs
        .iter()
        .map(|d| {
            let path = d.join("sweep.toml");
            Manifest::read(&path).map(|m| (d.clone(), m))
        })
        .collect::<Result<_, _>>()?;
    let entries = sweep_run::select(&registry(), &args.method, &args.reading)?;
    let info = skelbench_report::run_info::RunInfo::collect(&std::env::args().collect::<Vec<_>>(), &root);
    let out = match &args.out {
        Some(out) => out.clone(),
        None if args.example => {
            if !(args.sweeps.is_empty() && args.method.is_empty() && args.reading.is_empty()) {
                bail!("--example regenerates the committed sweep report of every sweep with the default methods: it takes no SWEEP, --method or --reading (use --out for a partial run)");
            }
            root.join("reports").join("sweeps")
        }
        // A new folder per run: a sweep never rewrites the committed report's tracked files.
        None => root.join("reports").join(format!("sweep-{}", info.started.replace([':', '-'], "").trim_end_matches('Z'))),
    };
    // Written into a partial folder and renamed into place once complete
    // (skelbench_report::folder), under the lock of --out.
    let staging = skelbench_report::folder::Staging::begin(&out, args.force)?;
    let options = SweepOptions {
        fail_above: args.fail_above,
        updates: args.updates,
        timing: if args.no_timing { Some(false) } else { args.timing.then_some(true) },
    };
    let mut reader = Reader { worst: Outcome::Ok, problems: Vec::new() };
    let observer = Printer { bar: Bar::new(!args.quiet) };
    let runs = match sweep_run::run_sweeps(&manifests, &entries, &options, &observer, |dir, manifest| reader.inputs(dir, manifest)) {
        Ok(runs) => runs,
        Err(Stop::Outcome(outcome)) => return Ok(outcome),
        Err(Stop::Error(e)) => return Err(e),
    };
    let results: Vec<SweepResult> = runs.iter().map(|r| r.result.clone()).collect();
    let tops: Vec<(String, TopFace)> = runs.into_iter().filter_map(|r| r.top_face).collect();
    skelbench_report::sweep_page::write(staging.dir(), &results, &tops, &info, &reader.problems, !args.no_charts)
        .map_err(|e| crate::run::as_write_error(e, staging.dir()))?;
    if let skelbench_report::folder::Previous::Kept(p) = staging.commit(&info.started)? {
        println!("the previous content of {} (files skelbench did not write among them) is kept in {}", out.display(), p.display());
    }
    println!("failure threshold: relative L2 field error above {:.0}% (100% = predicting no motion), or any build/update failure, non-finite output or inverted triangle", 100.0 * args.fail_above);
    println!("report: {}", out.join("index.html").display());
    Ok(reader.worst)
}

/// Why the sweeps stop before their report: an outcome to exit with (said on stderr), or an
/// error.
enum Stop {
    Outcome(Outcome),
    Error(anyhow::Error),
}

impl From<SweepError> for Stop {
    fn from(e: SweepError) -> Stop {
        Stop::Error(e.into())
    }
}

/// Reads each sweep's scenes, printing their references' table and problems as `run` does;
/// the worst outcome and every problem kept for the report.
struct Reader {
    worst: Outcome,
    problems: Vec<String>,
}

impl Reader {
    fn inputs(&mut self, dir: &Path, manifest: &Manifest) -> Result<Vec<SceneInput>, Stop> {
        let scenes_dir = dir.join("meshes").join("scenes");
        println!("== sweep {} ({} points): {}", manifest.name, manifest.points.len(), scenes_dir.display());
        let paths = scene_paths(&scenes_dir, &manifest.scenes())
            .with_context(|| format!("sweep {}: its scene files (regenerate with: python -m fem_reference.sweeps generate {})", manifest.name, manifest.name))
            .map_err(Stop::Error)?;
        let Checked { inputs, problems, commands, worst, misfiled } = check_inputs(&paths);
        if misfiled > 0 {
            eprintln!("{misfiled} result file(s) record another case than the one they are filed under; nothing measured, no report written");
            return Err(Stop::Outcome(worst.max(Outcome::BadInput)));
        }
        if !commands.is_empty() {
            eprintln!("or, for the whole sweep: python -m fem_reference.sweeps references {}", manifest.name);
        }
        self.worst = self.worst.max(worst);
        self.problems.extend(problems);
        Ok(inputs)
    }
}

/// The progress bar of each suite run, and each sweep's failures per method on stdout.
struct Printer {
    bar: Bar,
}

impl Observer for Printer {
    fn started(&self, total: u64) {
        self.bar.started(total);
    }
    fn working_on(&self, what: &str) {
        self.bar.working_on(what);
    }
    fn measured(&self) {
        self.bar.measured();
    }
    fn finished(&self) {
        self.bar.finished();
    }
    fn sweep_evaluated(&self, result: &SweepResult) {
        for label in &result.methods {
            println!("  {label:<28} {:>3} of {} points failed", result.failures_of(label), result.points.len());
        }
    }
}
