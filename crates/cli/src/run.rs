//! `skelbench run`: check the suite's references, run every method on every scene and load
//! case, and write the report folder.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use skelbench_report::folder::{Previous, Staging};
use skelbench_report::report;
use skelbench_suite::{suite, Registry, SceneInput, Settings, TrajectorySpec};
use skelbench_scene::files::WriteError;
use skelbench_scene::{Reference, ReferenceError, RenderMeshError, Scene};

use crate::check::severity_of_reference;
use crate::outcome::Outcome;
use crate::root::{find_root, SCENES_DIR};
use crate::table;

/// The methods of the suite: every built-in, registered in `skelbench_builtins::registry`.
pub fn registry() -> Registry {
    skelbench_builtins::registry()
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Repository root (default: the nearest folder upwards from the current one that holds
    /// meshes/scenes).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
    /// Folder of scene files (default: ROOT/meshes/scenes).
    #[arg(long, value_name = "DIR")]
    scenes: Option<PathBuf>,
    /// Only these scenes (by name; repeatable). Default: every scene in the folder.
    #[arg(long = "scene", value_name = "NAME")]
    scene: Vec<String>,
    /// Only these methods: FAMILY (all its configurations) or FAMILY/CONFIG (repeatable).
    /// Default: every registered family's suite configurations.
    #[arg(long = "method", value_name = "SPEC")]
    method: Vec<String>,
    /// Only these readings (configuration names, repeatable).
    #[arg(long = "reading", value_name = "CONFIG")]
    reading: Vec<String>,
    /// Report folder (default: ROOT/reports/run-TIMESTAMP, a new folder; `--example` writes
    /// the committed example ROOT/reports/default-suite instead). Written as PARENT/.OUT.partial-PID and
    /// moved into place once complete, exchanged with the previous report in one step (which
    /// stays until then), under the lock PARENT/.OUT.lock; an OUT in use by another run is
    /// refused, as is one holding files skelbench did not write (unless --force), and, before
    /// anything is measured, a symbolic link, a path under a file, a name over 215 bytes and a
    /// folder holding files tracked by git (the committed example is rewritten by --example alone).
    #[arg(long, value_name = "DIR", conflicts_with = "example")]
    out: Option<PathBuf>,
    /// Regenerate the committed example report, ROOT/reports/default-suite (tracked files:
    /// only for the whole suite, every scene and method, so that it never holds a partial run).
    #[arg(long)]
    example: bool,
    /// Timed updates of the latency trajectory (1,000 to 1,000,000; a fixed count, never cut
    /// by wall time). A configuration whose family declares a timed prefix (an update that
    /// costs milliseconds) is timed over that prefix of the trajectory only.
    #[arg(long, default_value_t = 6_000, value_name = "N")]
    updates: usize,
    /// Untimed warm-up updates before each timing round (at most 100,000; min(N, prefix /
    /// rounds / 5) for a configuration timed over a prefix).
    #[arg(long, default_value_t = 100, value_name = "N")]
    warmup: usize,
    /// Timing rounds (1 to 100): the timed updates are cut into this many consecutive
    /// segments, and each round times its segment of every configuration of a scene in turn,
    /// so that a burst of load falls on all of them alike; the median, p99 and p99.9 are the
    /// medians over the rounds, with 95 % intervals from 6 rounds on.
    #[arg(long, default_value_t = 6, value_name = "N")]
    rounds: usize,
    /// The probe's contact point moves every N updates of the trajectory (each move rebuilds).
    #[arg(long, default_value_t = 10, value_name = "N")]
    hold: usize,
    /// A target of the verdicts, NAME=FRACTION (repeatable): field (relative L2 field error at
    /// every load step, default 0.10), dent (the dent's relative L2 error, default 0.15), force
    /// (force error at every depth, default 0.07, the force JND) or stiffness (secant stiffness
    /// error, default 0.20, the stiffness JND). A bare FRACTION sets field. The report names,
    /// per use, the cheapest configuration that meets the use's targets: hand (force,
    /// stiffness), eye (field, dent), both (all four).
    #[arg(long = "target", value_name = "NAME=FRACTION")]
    target: Vec<String>,
    /// The p99.9 update budget of a use, USE=SECONDS (repeatable): hand (default 0.001, a 1 kHz
    /// haptic loop), eye (default 0.016667, a 60 Hz display) or both (default 0.001).
    #[arg(long = "budget", value_name = "USE=SECONDS")]
    budget: Vec<String>,
    /// Relative L2 field error above which a step is recorded as a failure (1 = as large as
    /// the field itself, what predicting no motion scores).
    #[arg(long, default_value_t = 1.0, value_name = "FRACTION")]
    fail_above: f64,
    /// Calibration training set: the load cases whose name contains TEXT; the others are held
    /// out.
    #[arg(long, default_value = "center", value_name = "TEXT")]
    train: String,
    /// Load case shown in the error maps (default: each scene's last load case, deepest step).
    #[arg(long, value_name = "NAME")]
    map_load: Option<String>,
    /// Write no charts.
    #[arg(long)]
    no_charts: bool,
    /// Write the per-vertex displacement files (`vertices/SCENE/LOAD/FAMILY-CONFIG.json`,
    /// which `skelbench score` reads; about 140 MB for the default suite). Not written unless
    /// asked for.
    #[arg(long, conflicts_with = "no_vertices")]
    vertices: bool,
    /// Write no per-vertex displacement files (the default; kept for scripts that say so).
    #[arg(long)]
    no_vertices: bool,
    /// Threads of the parallel stages (build and accuracy, tables; default: one per core).
    /// The timed stage runs alone on one thread, pinned to one core, whatever this is.
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// No progress bar (it is shown only on a terminal anyway).
    #[arg(long, short)]
    quiet: bool,
    /// Write into an --out folder that holds files skelbench did not write: the folder is then
    /// moved aside to OUT.previous-UTC and kept, never deleted.
    #[arg(long)]
    force: bool,
    /// A report folder to compare the new report with (as `skelbench compare BASELINE OUT`):
    /// prints the regressions and improvements, writes compare.json and compare.md into the
    /// report, and exits 3 on a regression.
    #[arg(long, value_name = "DIR")]
    baseline: Option<PathBuf>,
    #[command(flatten)]
    judge: crate::compare::JudgeArgs,
}

const HEADER: [&str; 8] = [
    "scene",
    "load",
    "steps",
    "render vertices",
    "peak displacement (mm)",
    "force (N)",
    "est. error (% of peak)",
    "status",
];

/// The scene files of the folder, restricted to `only`.
pub fn scene_paths(dir: &Path, only: &[String]) -> Result<Vec<PathBuf>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot list the scene folder {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    if !only.is_empty() {
        let stems: Vec<String> =
            paths.iter().filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned())).collect();
        for name in only {
            if !stems.contains(name) {
                bail!("--scene {name}: no {name}.toml in {}", dir.display());
            }
        }
        paths.retain(|p| p.file_stem().is_some_and(|s| only.iter().any(|n| s == n.as_str())));
    }
    if paths.is_empty() {
        bail!("no scene files (*.toml) in {}", dir.display());
    }
    Ok(paths)
}

/// `--target` values: `NAME=FRACTION` or a bare `FRACTION` (the field target).
pub fn parse_targets(values: &[String]) -> Result<suite::Targets> {
    let mut t = suite::Targets::default();
    for v in values {
        let (name, value) = v.split_once('=').unwrap_or(("field", v.as_str()));
        let x: f64 = value.trim().parse().map_err(|_| anyhow::anyhow!("--target {v}: {value:?} is not a number (NAME=FRACTION, e.g. force=0.07)"))?;
        t.set(name.trim(), x).map_err(|e| anyhow::anyhow!("--target {v}: {e}"))?;
    }
    Ok(t)
}

/// `--budget` values: `USE=SECONDS`.
pub fn parse_budgets(values: &[String]) -> Result<suite::Budgets> {
    let mut b = suite::Budgets::default();
    for v in values {
        let Some((name, value)) = v.split_once('=') else {
            bail!("--budget {v}: expected USE=SECONDS (hand, eye or both), e.g. eye=0.0333");
        };
        let x: f64 = value.trim().parse().map_err(|_| anyhow::anyhow!("--budget {v}: {value:?} is not a number of seconds (USE=SECONDS, e.g. hand=0.001)"))?;
        b.set(name.trim(), x).map_err(|e| anyhow::anyhow!("--budget {v}: {e}"))?;
    }
    Ok(b)
}

pub fn run(args: RunArgs) -> Result<Outcome> {
    if !(1000..=1_000_000).contains(&args.updates) {
        bail!("--updates {}: the latency trajectory takes 1000 to 1000000 updates", args.updates);
    }
    if args.jobs == Some(0) {
        bail!("--jobs 0: at least one thread");
    }
    if !(1..=100).contains(&args.rounds) {
        bail!("--rounds {}: 1 to 100 timing rounds", args.rounds);
    }
    if args.warmup > 100_000 {
        bail!("--warmup {}: at most 100000 warm-up updates", args.warmup);
    }
    if !(1..=args.updates).contains(&args.hold) {
        bail!("--hold {}: the contact point moves every 1 to {} (--updates) updates", args.hold, args.updates);
    }
    if !(args.fail_above > 0.0 && args.fail_above.is_finite()) {
        bail!("--fail-above {}: must be a positive finite fraction (1 = an error as large as the field)", args.fail_above);
    }
    let targets = parse_targets(&args.target)?;
    let budgets = parse_budgets(&args.budget)?;
    // The comparison flags are checked even without --baseline: a bad one is never ignored.
    let judge = args.judge.options()?;
    let root = match (&args.root, &args.scenes) {
        (_, None) | (Some(_), Some(_)) => Some(find_root(args.root.clone())?),
        (None, Some(_)) => find_root(None).ok(),
    };
    let dir = match &args.scenes {
        Some(dir) => dir.clone(),
        None => root.clone().expect("found above").join(SCENES_DIR),
    };
    let paths = scene_paths(&dir, &args.scene)?;
    // The baseline is read before the run, so that a bad one fails at once.
    let baseline = match &args.baseline {
        Some(b) => Some((skelbench_regression::compare::ReportData::read(b).context("--baseline")?, judge)),
        None => None,
    };
    let registry = registry();
    let entries = suite::select(&registry, &args.method, &args.reading)?;

    let Checked { inputs, problems, commands: _, mut worst, misfiled } = check_inputs(&paths);
    if misfiled > 0 {
        // A result of another case under a load's name: nothing is measured against it.
        eprintln!("{misfiled} result file(s) record another case than the one they are filed under; nothing measured, no report written");
        return Ok(worst.max(Outcome::BadInput));
    }
    let usable: usize = inputs.iter().map(|i| i.references.iter().filter(|r| r.is_ok()).count()).sum();
    if usable == 0 {
        eprintln!("no load case has a usable reference: nothing to measure, no report written");
        return Ok(worst.max(Outcome::NeedsRegeneration));
    }

    // The benchmark.
    let whole_suite = args.scene.is_empty() && args.method.is_empty() && args.reading.is_empty() && args.scenes.is_none();
    let mut info = skelbench_report::run_info::RunInfo::collect(&std::env::args().collect::<Vec<_>>(), root.as_deref().unwrap_or(Path::new(".")));
    let out = match &args.out {
        Some(out) => out.clone(),
        None => {
            let base = root.clone().unwrap_or_default().join("reports");
            if args.example {
                if !whole_suite {
                    bail!("--example regenerates the committed example report of the whole suite: it takes no --scene, --scenes, --method or --reading (use --out for a partial run)");
                }
                base.join("default-suite")
            } else {
                // A new folder per run: a run never rewrites the committed example's tracked files.
                base.join(format!("run-{}", info.started.replace([':', '-'], "").trim_end_matches('Z')))
            }
        }
    };
    // What the folder is, not how it was named, decides whether a run may write it: a link, a
    // file, a name too long for its staging siblings, and committed files (unless this is
    // --example, a whole-suite run) are refused before anything is measured.
    crate::out::check_folder("--out", &out)?;
    crate::out::check_name(&out)?;
    if !args.example {
        crate::out::check_untracked(&out, root.as_deref())?;
    }
    // The report is written into a partial folder beside --out and moved into place once
    // complete (skelbench_report::folder): nothing in --out is touched before then.
    let staging = Staging::begin(&out, args.force)?;
    let settings = Settings {
        trajectory: TrajectorySpec { updates: args.updates, warmup: args.warmup, hold: args.hold.max(1), rounds: args.rounds.max(1) },
        targets,
        budgets,
        fail_above: args.fail_above,
        train: args.train.clone(),
        map_load: args.map_load.clone(),
        vertices_dir: args.vertices.then(|| staging.dir().to_owned()),
        progress: !args.quiet,
        jobs: args.jobs,
        ..Settings::default()
    };
    let result = suite::run_observed(&inputs, &entries, &settings, &crate::progress::Bar::new(settings.progress));
    if let Some(f) = result.failures().into_iter().find(|f| f.stage == suite::Stage::Io) {
        return Err(io_failure(&f.cause).into());
    }
    info.load = result.load.clone();
    report::write(staging.dir(), &result, &info, &problems, !args.no_charts).map_err(|e| as_write_error(e, staging.dir()))?;
    let compared = match &baseline {
        Some((old, options)) => {
            println!();
            let mut new = skelbench_regression::compare::ReportData::read_in_progress(staging.dir())?;
            // Named as it will be once in place.
            new.dir = out.clone();
            Some(crate::compare::compare_and_write(old, &new, options, staging.dir(), &out)?)
        }
        None => None,
    };
    let previous = staging.commit(&info.started)?;
    println!();
    print!("{}", closing_text(&result, &out));
    if let Some(w) = result.load.as_ref().and_then(|l| l.warning()) {
        eprintln!("warning: {w}");
    }
    if let Previous::Kept(p) = &previous {
        println!("the previous content of {} (files skelbench did not write among them) is kept in {}", out.display(), p.display());
    }
    if let Some(c) = compared {
        worst = worst.max(c);
    }
    Ok(worst)
}

/// The [`WriteError`] of a vertices file that could not be written, from its failure's cause
/// (the error's own line, `FILE: cannot write: REASON`).
fn io_failure(cause: &str) -> WriteError {
    match cause.split_once(": cannot write: ") {
        Some((file, reason)) => WriteError::new(file, reason),
        None => WriteError::new("vertices", cause),
    }
}

/// A failure of writing the report into `dir`, as the [`WriteError`] it is (exit 4): the file
/// that could not be written, or the table or chart that could not be rendered into `dir`.
pub fn as_write_error(e: skelbench_report::error::ReportError, dir: &Path) -> anyhow::Error {
    match e {
        skelbench_report::error::ReportError::Write(w) => w.into(),
        render @ skelbench_report::error::ReportError::Render { .. } => WriteError::new(dir, render.to_string()).into(),
    }
}

/// The scenes of a run read and their references checked: the inputs, one line per problem,
/// the commands that regenerate what is missing or stale, and the worst outcome so far.
pub struct Checked {
    pub inputs: Vec<SceneInput>,
    pub problems: Vec<String>,
    pub commands: Vec<String>,
    pub worst: Outcome,
    /// How many references record another case than the one they are read for
    /// ([`ReferenceError::Identity`]): a run refuses to measure anything then.
    pub misfiled: usize,
}

/// Reads `paths` and checks their render meshes and references, printing the reference table
/// on stdout and the problems and regenerating commands on stderr.
pub fn check_inputs(paths: &[PathBuf]) -> Checked {
    let mut worst = Outcome::Ok;
    let mut rows = Vec::new();
    let mut problems = Vec::new();
    let mut commands: Vec<String> = Vec::new();
    let mut inputs = Vec::new();
    let mut misfiled = 0;
    for path in paths {
        let scene = match Scene::from_path(path) {
            Ok(scene) => scene,
            Err(e) => {
                problems.push(e.to_string());
                worst = Outcome::BadInput;
                continue;
            }
        };
        let input = SceneInput::read(scene, path);
        let scene = &input.scene;
        match &input.mesh {
            Err(e) => {
                let (severity, status) = match e {
                    RenderMeshError::Missing { .. } => (Outcome::NeedsRegeneration, "missing render mesh"),
                    RenderMeshError::Stale { .. } => (Outcome::NeedsRegeneration, "stale render mesh"),
                    _ => (Outcome::BadInput, "invalid render mesh"),
                };
                worst = worst.max(severity);
                if severity == Outcome::NeedsRegeneration && !commands.contains(&input.files.regenerate_command()) {
                    commands.push(input.files.regenerate_command());
                }
                problems.push(e.to_string());
                for load in &scene.loads {
                    rows.push(row(&scene.name, &load.name, None, status));
                }
            }
            Ok(_) => {
                for (load, r) in scene.loads.iter().zip(&input.references) {
                    match r {
                        Ok(reference) => rows.push(row(&scene.name, &load.name, Some(reference), "ok")),
                        Err(e) => {
                            let severity = severity_of_reference(e);
                            worst = worst.max(severity);
                            let status = match e {
                                ReferenceError::Missing { .. } => "missing",
                                ReferenceError::Stale { .. } => "stale",
                                ReferenceError::Identity { .. } => {
                                    misfiled += 1;
                                    "misfiled"
                                }
                                _ => "invalid",
                            };
                            if severity == Outcome::NeedsRegeneration && !commands.contains(&input.files.regenerate_command()) {
                                commands.push(input.files.regenerate_command());
                            }
                            problems.push(e.to_string());
                            rows.push(row(&scene.name, &load.name, None, status));
                        }
                    }
                }
            }
        }
        inputs.push(input);
    }
    if !rows.is_empty() {
        print!("{}", table::render(&HEADER, &rows, &[2, 3, 4, 5, 6]));
    }
    for p in &problems {
        eprintln!("{p}");
    }
    for c in &commands {
        eprintln!("regenerate with: {c}");
    }

    Checked { inputs, problems, commands, worst, misfiled }
}

/// The widest line `run` prints at its end (the short headline table, the wrapped sentences),
/// in columns.
pub const TERMINAL_WIDTH: usize = 99;

/// `text` broken at spaces into lines of at most [`TERMINAL_WIDTH`] columns (a word longer
/// than that stays whole, a unit stays with its number), the lines after the first indented
/// by two spaces.
pub fn wrap(text: &str) -> String {
    let mut out = String::new();
    let mut line = String::new();
    // A unit stays on the line of its number (`0.680 %`, `1 ms)`).
    let mut words: Vec<String> = Vec::new();
    for w in text.split(' ').filter(|w| !w.is_empty()) {
        let bare = w.trim_end_matches([')', ',', ';', ':', '.']);
        match words.last_mut() {
            Some(last) if ["%", "ms", "µs", "ns", "s", "mm", "N"].contains(&bare) && last.ends_with(|c: char| c.is_ascii_digit()) => {
                last.push(' ');
                last.push_str(w);
            }
            _ => words.push(w.to_owned()),
        }
    }
    for word in &words {
        if !line.trim().is_empty() && line.chars().count() + 1 + word.chars().count() > TERMINAL_WIDTH {
            out += line.trim_end();
            out.push('\n');
            line = "  ".into();
        } else if !line.trim().is_empty() {
            line.push(' ');
        }
        line += word;
    }
    out += line.trim_end();
    out.push('\n');
    out
}

/// A family's best configuration, as the terminal's headline table shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct Best {
    /// The family.
    pub family: String,
    /// `family/config`.
    pub label: String,
    /// The hand's cases it meets (data profile, [`skelbench_report::profile`]).
    pub hand: usize,
    /// The eye's cases it meets.
    pub eye: usize,
    /// Its mean relative L2 field error, averaged over the scenes that have one (fraction).
    pub rel_l2: Option<f64>,
    /// Its mean force error over indentations, averaged over the scenes that have one.
    pub force: Option<f64>,
    /// Its largest p99.9 update over the scenes (s).
    pub p999: Option<f64>,
}

/// The mean of the values present, `None` without any.
fn mean_of(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let v: Vec<f64> = values.flatten().filter(|x| x.is_finite()).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Per method family (in the run's order), its best configuration: the one that meets the most
/// cases of the hand's and the eye's data profiles together (each a load step of a scene met
/// within the use's targets at any cost, [`skelbench_report::profile::curve`]); a tie goes to
/// the smaller mean field error over the scenes, then to the first in the run's order.
pub fn best_per_family(result: &skelbench_suite::SuiteResult) -> Vec<Best> {
    use skelbench_report::profile::{cases, curve};
    use skelbench_suite::verdict::Use;
    let (hand_cases, eye_cases) = (cases(result, Use::Hand), cases(result, Use::Eye));
    let mut labels: Vec<&str> = result.methods.iter().map(String::as_str).collect();
    for m in result.scenes.iter().flat_map(|s| s.methods.iter()) {
        if !labels.contains(&m.label.as_str()) {
            labels.push(&m.label);
        }
    }
    let mut best: Vec<Best> = Vec::new();
    for label in labels {
        let runs: Vec<&skelbench_suite::suite::MethodResult> = result.scenes.iter().flat_map(|s| s.methods.iter()).filter(|m| m.label == label).collect();
        let Some(first) = runs.first() else { continue };
        let family = first.family.clone();
        let b = Best {
            hand: curve(result, label, &family, Use::Hand, &hand_cases).met(),
            eye: curve(result, label, &family, Use::Eye, &eye_cases).met(),
            rel_l2: mean_of(runs.iter().map(|m| m.summary.rel_l2_mean)),
            force: mean_of(runs.iter().map(|m| m.summary.force_error_mean)),
            p999: runs.iter().filter_map(|m| m.summary.p999_update).fold(None, |a: Option<f64>, t| Some(a.map_or(t, |a| a.max(t)))),
            family,
            label: label.to_owned(),
        };
        let better = |b: &Best, than: &Best| {
            let (x, y) = (b.hand + b.eye, than.hand + than.eye);
            x > y || (x == y && b.rel_l2.unwrap_or(f64::INFINITY) < than.rel_l2.unwrap_or(f64::INFINITY))
        };
        match best.iter_mut().find(|x| x.family == b.family) {
            None => best.push(b),
            Some(x) => {
                if better(&b, x) {
                    *x = b;
                }
            }
        }
    }
    best
}

/// `s` cut to at most `n` characters, the cut marked with `…`.
fn clip(s: &str, n: usize) -> String {
    if s.chars().count() <= n { s.to_owned() } else { s.chars().take(n - 1).chain(['…']).collect() }
}

/// The short headline table `run` prints: one row per family, its best configuration
/// ([`best_per_family`]), at most [`TERMINAL_WIDTH`] columns wide (a name is cut to 32
/// characters, the other cells are at most as wide as their heads), with a line saying what
/// the columns are and where the full table is.
pub fn short_headline(result: &skelbench_suite::SuiteResult) -> String {
    use skelbench_report::units::{number, Quantity, Unit};
    let best = best_per_family(result);
    let (hand_n, eye_n) = {
        use skelbench_suite::verdict::Use;
        (skelbench_report::profile::cases(result, Use::Hand).len(), skelbench_report::profile::cases(result, Use::Eye).len())
    };
    let p999 = Unit::of(Quantity::Seconds, best.iter().filter_map(|b| b.p999));
    let pct = |x: Option<f64>| x.filter(|x| x.is_finite()).map_or("-".into(), |x| number(100.0 * x));
    let rows: Vec<Vec<String>> = best
        .iter()
        .map(|b| {
            vec![
                clip(&b.label, 32),
                format!("{}/{hand_n}", b.hand),
                format!("{}/{eye_n}", b.eye),
                pct(b.rel_l2),
                pct(b.force),
                p999.cell(b.p999),
            ]
        })
        .collect();
    let p999_head = p999.head("worst p99.9");
    let header = ["best of its family", "hand met", "eye met", "rel. L2 (%)", "force (%)", p999_head.as_str()];
    let mut s = table::render(&header, &rows, &[1, 2, 3, 4, 5]);
    s += &wrap(
        "Per method family, the configuration that meets the most cases (load steps) of the hand's and the eye's targets at any cost (a tie: the smaller rel. L2); rel. L2 and force errors are means over the scenes, p99.9 the worst scene's. Every configuration on every scene: the report's Headline table.",
    );
    s
}

/// What `run` prints once the report is in place: the verdict in words
/// ([`skelbench_report::verdict_words`]), the short headline table ([`short_headline`]), the
/// failures counted apart (methods failing accuracy thresholds, expected, and the other
/// failures, the tool's errors, only if any, with where they are listed), and where the
/// report is.
pub fn closing_text(result: &skelbench_suite::SuiteResult, out: &Path) -> String {
    let mut s = String::new();
    for w in skelbench_report::verdict_words::sentences(result) {
        s += &wrap(&w);
    }
    s.push('\n');
    s += &short_headline(result);
    s.push('\n');
    let failures = result.failures();
    let accuracy = failures.iter().filter(|f| f.stage == suite::Stage::Accuracy).count();
    let plural = |n: usize, one: &str, many: &str| if n == 1 { one.to_owned() } else { many.to_owned() };
    s += &format!("{accuracy} method accuracy {} (expected: methods above the thresholds)\n", plural(accuracy, "failure", "failures"));
    let errors: Vec<&&suite::Failure> = failures.iter().filter(|f| f.stage != suite::Stage::Accuracy).collect();
    if !errors.is_empty() {
        let mut stages: Vec<(&str, usize)> = Vec::new();
        for f in &errors {
            match stages.iter_mut().find(|(n, _)| *n == f.stage.name()) {
                Some((_, k)) => *k += 1,
                None => stages.push((f.stage.name(), 1)),
            }
        }
        let by: Vec<String> = stages.iter().map(|(n, k)| format!("{n} {k}")).collect();
        s += &format!("{} tool {} ({}): listed in {}\n", errors.len(), plural(errors.len(), "error", "errors"), by.join(", "), out.join("failures.csv").display());
    }
    s += &format!("report: {}\n", out.join("index.html").display());
    s
}

fn row(scene: &str, load: &str, reference: Option<&Reference>, status: &str) -> Vec<String> {
    let dash = || "-".to_owned();
    match reference {
        Some(r) => {
            let last = r.last_step();
            let error = r.error_estimate.steps.last().map_or_else(dash, |e| format!("{:.3}", 100.0 * e.displacement_rel));
            vec![
                scene.to_owned(),
                load.to_owned(),
                r.steps.len().to_string(),
                r.render_mesh.vertices.to_string(),
                format!("{:.4}", 1e3 * last.peak_displacement),
                format!("{:.4}", last.force.norm()),
                error,
                status.to_owned(),
            ]
        }
        None => vec![scene.to_owned(), load.to_owned(), dash(), dash(), dash(), dash(), dash(), status.to_owned()],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_sentences_wrap_and_units_stay_with_their_numbers() {
        let text = "hand (force within 7 %, stiffness within 20 %, p99.9 within 1 ms): none on box (closest: force halfspace/hertz, worst 0.680 %, 6.32 points below the target; stiffness halfspace/hertz, worst 1.05 %, 18.9 points below).";
        let w = wrap(text);
        println!("{w}");
        let lines: Vec<&str> = w.lines().collect();
        assert!(lines.len() >= 3, "{w}");
        for l in &lines {
            assert!(l.chars().count() <= TERMINAL_WIDTH, "{} columns: {l}", l.chars().count());
            let first = l.trim_start().split(' ').next().unwrap();
            assert!(!["%", "%,", "%)", "ms", "ms):"].contains(&first), "a unit opens a line: {l}");
        }
        assert!(lines[1..].iter().all(|l| l.starts_with("  ") && !l.starts_with("   ")), "{w}");
        // Nothing lost or added but the breaks and the indent.
        assert_eq!(w.split_whitespace().collect::<Vec<_>>(), text.split_whitespace().collect::<Vec<_>>());
        assert_eq!(wrap("short"), "short\n");
    }
}
