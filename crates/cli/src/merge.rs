//! `skelbench merge REPORT ENTRY_DIR... --out OUT`: outside entries (methods run by another
//! tool, each a folder with an `entry.toml`, [`skelbench_suite::outside::OutsideEntry`]) scored
//! against the references of the report's scenes through the same [`Scorer`] as `run` and
//! `score`, added to the report's result as configurations marked outside, with the cost their
//! authors declare (or none: then they are not judged for a verdict), every scene's verdicts
//! recomputed with them among the candidates ([`verdict::decide_all`]), and a whole new report
//! written into OUT ([`report::write`]). REPORT is only read.
//!
//! Every refusal (a file missing, an entry naming a scene or load case the report lacks, a
//! name already taken, a field of the wrong vertex count, a reference that changed since the
//! report was run) is one line naming the entry file and the field: bad input, exit 2.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use skelbench_report::folder::{Previous, Staging};
use skelbench_report::report::{self, ReportFile};
use skelbench_scene::{Load, Reference};
use skelbench_suite::outside::{self, OutsideEntry, ENTRY_FILE};
use skelbench_suite::result::{Outside, Role};
use skelbench_suite::score::Scorer;
use skelbench_suite::verdict;
use skelbench_suite::SceneInput;

use crate::outcome::Outcome;
use crate::score::{method_result, open_scene, read_answers};

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The report folder the entries join (format version 2, complete: written by `run`); it is
    /// read, never changed.
    #[arg(value_name = "REPORT")]
    report: PathBuf,
    /// Outside entry folders, each holding an entry.toml (name, description, optional [cost]
    /// declared in s and bytes, [[answers]]: scene, load, file relative to the folder in any
    /// format `score` reads, optional forces CSV `step,fx,fy,fz` in N).
    #[arg(value_name = "ENTRY_DIR", required = true)]
    entries: Vec<PathBuf>,
    /// The folder of the merged report (a new folder, or a report folder with --force).
    #[arg(long, value_name = "OUT")]
    out: PathBuf,
    /// Replace the content of an --out that holds a report (kept beside it as
    /// OUT.previous-UTC when it holds files skelbench did not write).
    #[arg(long)]
    force: bool,
    /// Write no charts (the tables, CSV files, results.json and page only).
    #[arg(long)]
    no_charts: bool,
    /// Repository root holding meshes/scenes (found upward from the working directory if
    /// omitted).
    #[arg(long)]
    root: Option<PathBuf>,
}

/// `path` made absolute and free of `.`/`..` where it exists (for telling two paths apart).
fn canonical(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| std::path::absolute(path).unwrap_or_else(|_| path.to_owned()))
}

/// The report's result read from `dir/results.json`, checked to be a complete report of this
/// format version.
fn read_report(dir: &Path) -> Result<ReportFile<'static>> {
    skelbench_regression::compare::check_report_format(dir).map_err(crate::compare::from_regression)?;
    skelbench_regression::compare::check_complete(dir).map_err(crate::compare::from_regression)?;
    let path = dir.join("results.json");
    let bytes = skelbench_regression::compare::read_report_file(&path).map_err(crate::compare::from_regression)?;
    serde_json::from_slice(&bytes).with_context(|| format!("{}: not a skelbench results.json", path.display()))
}

pub fn merge(args: MergeArgs) -> Result<Outcome> {
    let file = read_report(&args.report)?;
    let problems: Vec<String> = file.problems.into_owned();
    let mut info = file.run.into_owned();
    // The measurements are the run's; the command that made this report follows it.
    let merge_command: Vec<String> = std::iter::once("skelbench".to_string()).chain(std::env::args().skip(1)).collect();
    info.command = format!("{} (then {})", info.command, merge_command.join(" "));
    let mut result = file.result.into_owned();

    crate::out::check_folder("--out", &args.out)?;
    crate::out::check_name(&args.out)?;
    let (rep, out) = (canonical(&args.report), canonical(&args.out));
    if rep == out || out.starts_with(&rep) {
        bail!("--out {}: is or lies inside REPORT {}, which merge never changes: give another folder", args.out.display(), args.report.display());
    }

    // The entries, read and checked before anything is scored.
    let mut entries: Vec<OutsideEntry> = Vec::new();
    for dir in &args.entries {
        let entry = OutsideEntry::read(dir)?;
        let efile = dir.join(ENTRY_FILE);
        let taken = result.scenes.iter().flat_map(|s| s.methods.iter()).any(|m| m.label == entry.name) || result.methods.contains(&entry.name);
        if taken {
            bail!("{}: name = {:?}: already the name of a configuration of {}: give the entry another name", efile.display(), entry.name, args.report.display());
        }
        if let Some(other) = entries.iter().find(|e| e.name == entry.name) {
            bail!("{}: name = {:?}: already the name of the entry {}", efile.display(), entry.name, other.dir.join(ENTRY_FILE).display());
        }
        for (i, a) in entry.answers.iter().enumerate() {
            let Some(s) = result.scenes.iter().find(|s| s.scene == a.scene) else {
                bail!(
                    "{}: answers[{i}].scene = {:?}: not a scene of {} (it has {})",
                    efile.display(),
                    a.scene,
                    args.report.display(),
                    result.scenes.iter().map(|s| s.scene.as_str()).collect::<Vec<_>>().join(", ")
                );
            };
            if !s.loads.contains(&a.load) {
                bail!("{}: answers[{i}].load = {:?}: not a load case of scene {} with a reference in {} (it has {})", efile.display(), a.load, s.scene, args.report.display(), s.loads.join(", "));
            }
        }
        entries.push(entry);
    }

    // The scenes the entries answer, opened once each, their references checked to be those
    // the report was scored against.
    let mut inputs: BTreeMap<String, SceneInput> = BTreeMap::new();
    for e in &entries {
        for a in &e.answers {
            if inputs.contains_key(&a.scene) {
                continue;
            }
            let input = match open_scene(&a.scene, args.root.clone())? {
                Ok(i) => i,
                Err(outcome) => return Ok(outcome),
            };
            let s = result.scenes.iter().find(|s| s.scene == a.scene).expect("checked above");
            for (load, r) in input.scene.loads.iter().zip(&input.references) {
                let Some(sha) = s.reference_sha256.get(&load.name) else { continue };
                match r {
                    Ok(r) if &r.sha256 == sha => {}
                    Ok(_) => bail!("scene {} load {}: its reference is not the one {} was scored against (SHA-256 {sha}): run the report again, or merge into a report of this reference", s.scene, load.name, args.report.display()),
                    Err(err) => {
                        eprintln!("{err}");
                        return Ok(crate::check::severity_of_reference(err));
                    }
                }
            }
            let mesh = input.mesh.as_ref().expect("open_scene checks the render mesh");
            if mesh.vertices.len() != s.vertices {
                bail!("scene {}: the render mesh has {} vertices, but {} was scored on {}: run the report again", s.scene, mesh.vertices.len(), args.report.display(), s.vertices);
            }
            inputs.insert(a.scene.clone(), input);
        }
    }

    // Each entry scored per scene, as the run scores a configuration.
    let fail_above = result.settings.fail_above;
    for e in &entries {
        let efile = e.dir.join(ENTRY_FILE);
        let mut scenes: Vec<&str> = Vec::new();
        for a in &e.answers {
            if !scenes.contains(&a.scene.as_str()) {
                scenes.push(&a.scene);
            }
        }
        for scene_name in scenes {
            let input = &inputs[scene_name];
            let scene = &input.scene;
            let mesh = input.mesh.as_ref().expect("checked above");
            let s = result.scenes.iter().find(|s| s.scene == scene_name).expect("checked above");
            let cases: Vec<(&Load, &Reference)> = scene
                .loads
                .iter()
                .zip(&input.references)
                .filter(|(l, _)| s.loads.contains(&l.name))
                .filter_map(|(l, r)| r.as_ref().ok().map(|r| (l, r)))
                .collect();
            let scorer = Scorer::new(scene, mesh, &cases, fail_above);
            let mut scored = Vec::new();
            let mut files = Vec::new();
            // In the scene's order of load cases, as the run's.
            for (load, reference) in &cases {
                let Some((i, a)) = e.answers.iter().enumerate().find(|(_, a)| a.scene == scene_name && a.load == load.name) else { continue };
                let path = e.dir.join(&a.file);
                let forces = a.forces.as_ref().map(|f| e.dir.join(f));
                let d = read_answers(&path, forces.as_deref(), Some(&e.name), scene, load, mesh)
                    .map_err(|err| anyhow::anyhow!("{}: answers[{i}] (scene {}, load {}): {err}", efile.display(), a.scene, a.load))?;
                let has_forces = d.has_forces;
                scored.push((scorer.score_load(load, reference, &e.name, Role::None, d.answers), has_forces));
                // As entry.toml names it (relative to the entry's folder): no path of this
                // machine enters the report.
                files.push(a.file.clone());
            }
            let cost = e.cost.as_ref().map(outside::declared);
            let mut mr = method_result(&e.name, scored, &cases, &scorer, cost);
            mr.outside = Some(Outside { description: e.description.clone(), cost_source: e.cost.as_ref().map_or(String::new(), |c| c.source.clone()), files });
            let s = result.scenes.iter_mut().find(|s| s.scene == scene_name).expect("checked above");
            s.methods.push(mr);
        }
        result.methods.push(e.name.clone());
    }

    // Every scene's verdicts, by the suite's rule, with the entries among the candidates.
    for s in &mut result.scenes {
        s.verdicts = verdict::decide_all(&s.methods, &result.settings.targets, &result.settings.budgets, &s.resolution);
    }

    let staging = Staging::begin(&args.out, args.force)?;
    report::write(staging.dir(), &result, &info, &problems, !args.no_charts).map_err(|e| crate::run::as_write_error(e, staging.dir()))?;
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let previous = staging.commit(&skelbench_report::run_info::iso8601(now))?;
    for e in &entries {
        let judged: Vec<&str> = result
            .scenes
            .iter()
            .filter_map(|s| s.methods.iter().find(|m| m.label == e.name).map(|m| (s, m)))
            .map(|(s, m)| if verdict::judged(m) { s.scene.as_str() } else { "" })
            .filter(|x| !x.is_empty())
            .collect();
        let why = if e.cost.is_none() {
            " (no declared cost: not judged for a verdict)".to_string()
        } else if judged.is_empty() {
            " (judged on no scene: a load case unanswered or a failed step)".to_string()
        } else {
            format!(" (judged on {})", judged.join(", "))
        };
        println!("merged {:?} (outside) from {}{why}", e.name, e.dir.join(ENTRY_FILE).display());
    }
    // With the (outside) mark, as the report's tables.
    let marked = report::marked(&result);
    for w in skelbench_report::verdict_words::sentences(marked.as_ref().unwrap_or(&result)) {
        print!("{}", crate::run::wrap(&w));
    }
    println!("report: {}", args.out.join("index.html").display());
    if let Previous::Kept(p) = &previous {
        println!("the previous content of {} (files skelbench did not write among them) is kept in {}", args.out.display(), p.display());
    }
    Ok(Outcome::Ok)
}
