//! `skelbench score`: the metrics of displacements (and forces) computed by any tool, read from
//! a `skelbench-displacements` file (version 2, `reports/README.md`, "Scoring your own
//! displacements"), through the same scoring code as the run ([`skelbench_suite::score`]).

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use clap::Args;
use nalgebra::Vector3;
use serde::Deserialize;
use skelbench_report::report::{self as report, metrics_row_resolved, METRICS_COLUMNS};
use skelbench_suite::score::{Answer, Scorer};
use skelbench_suite::suite::{self, MethodResult, Summary};
use skelbench_scene::{Load, LoadKind, Scene};

use crate::check::severity_of_reference;
use crate::deform::open_case;
use crate::outcome::Outcome;

/// The `format` of a displacement file.
pub const DISPLACEMENTS_FORMAT: &str = "skelbench-displacements";
/// The version `score` reads: version 1 (the run's per-vertex output) records no render-mesh
/// hash and no applied force.
pub const DISPLACEMENTS_VERSION: u64 = 2;
/// Relative tolerance between a step's recorded depth (or applied force) and the scene's: the
/// file may round them (a depth written with 9 significant digits passes), but it must be the
/// same load step.
pub const LOAD_TOLERANCE: f64 = 1e-9;
/// The failure threshold of the run's default settings: a step whose relative L2 field error
/// exceeds it is recorded as failed ([`suite::Settings::fail_above`]).
fn fail_above() -> f64 {
    suite::Settings::default().fail_above
}

#[derive(Debug, Args)]
pub struct ScoreArgs {
    /// The scene: a scene file, or the name of one in ROOT/meshes/scenes.
    #[arg(value_name = "SCENE")]
    scene: String,
    /// The load case the displacements answer.
    #[arg(long, value_name = "NAME")]
    load: String,
    /// The displacement file (format skelbench-displacements, version 2).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Also write the per-step and summary metrics as JSON.
    #[arg(long, value_name = "OUT", conflicts_with = "csv")]
    json: Option<PathBuf>,
    /// Also write the per-step metrics as CSV, in the columns of a report's metrics.csv.
    #[arg(long, value_name = "OUT")]
    csv: Option<PathBuf>,
    /// Repository root (default: found upwards from the current folder).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
}

#[derive(Deserialize)]
struct Header {
    format: serde_json::Value,
    version: serde_json::Value,
}

#[derive(Deserialize)]
struct DisplacementFile {
    scene: String,
    render_mesh_sha256: String,
    load: String,
    #[serde(default)]
    method: Option<String>,
    steps: Vec<StepIn>,
}

#[derive(Deserialize)]
struct StepIn {
    step: usize,
    #[serde(default)]
    depth: Option<f64>,
    #[serde(default)]
    applied_force: Option<[f64; 3]>,
    force: [f64; 3],
    displacement: Vec<[f64; 3]>,
}

/// A displacement file read and checked against the scene, its render mesh and a load case.
pub struct Displacements {
    /// The method label it records (`external` if none).
    pub method: String,
    /// One answer per load step.
    pub answers: Vec<Answer>,
}

/// Reads `file` as a `skelbench-displacements` file of version 2 answering `load` of `scene`
/// on the render mesh with SHA-256 `mesh_sha256` and `vertices` vertices. Every refusal is one
/// line naming the file and the field.
pub fn read_displacements(file: &Path, scene: &Scene, load: &Load, mesh_sha256: &str, vertices: usize) -> Result<Displacements> {
    let f = file.display();
    let text = std::fs::read_to_string(file).map_err(|e| anyhow::anyhow!("{f}: cannot read: {e}"))?;
    let header: Header = serde_json::from_str(&text).map_err(|e| anyhow::anyhow!("{f}: not a {DISPLACEMENTS_FORMAT} file: {e}"))?;
    if header.format.as_str() != Some(DISPLACEMENTS_FORMAT) {
        bail!("{f}: format = {}: expected \"{DISPLACEMENTS_FORMAT}\"", header.format);
    }
    if header.version.as_u64() != Some(DISPLACEMENTS_VERSION) {
        bail!(
            "{f}: version = {}: this reader knows version {DISPLACEMENTS_VERSION} (version 1, the run's per-vertex output, lacks render_mesh_sha256 and applied_force)",
            header.version
        );
    }
    let de = &mut serde_json::Deserializer::from_str(&text);
    let d: DisplacementFile = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        anyhow::anyhow!("{f}: {}line {}, column {}: {}", if path == "." { String::new() } else { format!("{path}: ") }, inner.line(), inner.column(), strip_position(&inner.to_string()))
    })?;
    if d.scene != scene.name {
        bail!("{f}: scene = {:?}: the file answers another scene than {:?}", d.scene, scene.name);
    }
    if d.render_mesh_sha256 != mesh_sha256 {
        bail!("{f}: render_mesh_sha256 = {}: computed on another render mesh than the scene's, which has {mesh_sha256}", d.render_mesh_sha256);
    }
    if d.load != load.name {
        bail!("{f}: load = {:?}: the file answers another load case than --load {}", d.load, load.name);
    }
    let expected = load.kind.steps();
    if d.steps.len() != expected {
        bail!("{f}: steps: {} steps, but load case {} has {expected}", d.steps.len(), load.name);
    }
    let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= LOAD_TOLERANCE * scale;
    let mut answers = Vec::with_capacity(expected);
    for (s, st) in d.steps.into_iter().enumerate() {
        if st.step != s {
            bail!("{f}: steps[{s}].step = {}: steps must be listed in order 0, 1, ...", st.step);
        }
        match &load.kind {
            LoadKind::Indent { depths } => {
                let Some(depth) = st.depth else { bail!("{f}: steps[{s}].depth: missing; an indent step records its depth (m)") };
                if !depth.is_finite() || !close(depth, depths[s], depths[s].abs()) {
                    bail!("{f}: steps[{s}].depth = {depth}: load case {} has depth {} m at step {s}", load.name, depths[s]);
                }
                if st.applied_force.is_some() {
                    bail!("{f}: steps[{s}].applied_force: an indent step has none (it records its depth)");
                }
            }
            LoadKind::Force { force } => {
                let Some(a) = st.applied_force else { bail!("{f}: steps[{s}].applied_force: missing; a force step records the applied force (N)") };
                let a = Vector3::new(a[0], a[1], a[2]);
                if !a.iter().all(|x| x.is_finite()) || !close((a - force).norm(), 0.0, force.norm()) {
                    bail!("{f}: steps[{s}].applied_force = [{}, {}, {}]: load case {} applies [{}, {}, {}] N", a.x, a.y, a.z, load.name, force.x, force.y, force.z);
                }
                if st.depth.is_some() {
                    bail!("{f}: steps[{s}].depth: a force step has none (it records applied_force)");
                }
            }
        }
        if let Some(k) = st.force.iter().position(|x| !x.is_finite()) {
            bail!("{f}: steps[{s}].force[{k}] = {}: not a finite number", st.force[k]);
        }
        if st.displacement.len() != vertices {
            bail!("{f}: steps[{s}].displacement: {} vectors, but the render mesh has {vertices} vertices", st.displacement.len());
        }
        for (v, u) in st.displacement.iter().enumerate() {
            if let Some(k) = u.iter().position(|x| !x.is_finite()) {
                bail!("{f}: steps[{s}].displacement[{v}][{k}] = {}: not a finite number", u[k]);
            }
        }
        let force = Vector3::new(st.force[0], st.force[1], st.force[2]);
        let u = st.displacement.iter().map(|u| Vector3::new(u[0], u[1], u[2])).collect();
        answers.push(Ok((force, u, None)));
    }
    let method = d.method.unwrap_or_else(|| "external".into());
    if method.is_empty() || method.contains(['\n', '\r']) {
        bail!("{f}: method = {method:?}: a label is one non-empty line");
    }
    Ok(Displacements { method, answers })
}

/// serde_json's message without its trailing " at line L column C" (the line names it once).
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_owned(),
        None => message.to_owned(),
    }
}

pub fn score(args: ScoreArgs) -> Result<Outcome> {
    let (input, load, li) = match open_case(&args.scene, args.root.clone(), &args.load)? {
        Ok(case) => case,
        Err(outcome) => return Ok(outcome),
    };
    let scene = &input.scene;
    let mesh = input.mesh.as_ref().expect("open_case checks the render mesh");
    let reference = match &input.references[li] {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            return Ok(severity_of_reference(e));
        }
    };
    let d = read_displacements(&args.file, scene, &load, &mesh.sha256, mesh.vertices.len())?;
    let cases = [(&load, reference)];
    let scorer = Scorer::new(scene, mesh, &cases, fail_above());
    let scored = scorer.score_load(&load, reference, &d.method, "-", d.answers);
    let (family, config) = d.method.split_once('/').map_or((d.method.clone(), String::new()), |(a, b)| (a.to_owned(), b.to_owned()));
    let mut mr = MethodResult {
        label: d.method.clone(),
        family,
        config,
        build: None,
        loads: vec![scored.result],
        force_curves: Vec::new(),
        timing: None,
        failures: scored.failures,
        summary: Summary::default(),
    };
    mr.summary = suite::summarize(&mr, &cases, &scorer.no_model);
    print_table(&scene.name, &mr);
    if let Some(out) = &args.csv {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(METRICS_COLUMNS)?;
        for st in &mr.loads[0].steps {
            w.write_record(metrics_row_resolved(&scene.name, &mr.label, &mr.loads[0], st, report::resolution_at(&scorer.resolution, &load.name, st.step)))?;
        }
        let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{}: {}", out.display(), e.error()))?;
        skelbench_scene::files::write_atomic(out, &bytes)?;
        println!("wrote {}", out.display());
    }
    if let Some(out) = &args.json {
        let json = serde_json::json!({
            "format": "skelbench-score",
            "version": 1,
            "scene": scene.name,
            "render_mesh_sha256": mesh.sha256,
            "reference_sha256": reference.sha256,
            "file": args.file.display().to_string(),
            "method": mr.label,
            "load": mr.loads[0],
            "summary": mr.summary,
            "no_model": scorer.no_model,
            "failures": mr.failures,
        });
        skelbench_scene::files::write_atomic(out, &serde_json::to_vec_pretty(&json)?)?;
        println!("wrote {}", out.display());
    }
    Ok(Outcome::Ok)
}

/// `x` as `{:e}`, empty for none (as in the report's CSV files).
fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x:e}"))
}

/// Prints one line per step and the means over the steps.
fn print_table(scene: &str, mr: &MethodResult) {
    let lr = &mr.loads[0];
    println!("{scene} {} {}: {} of {} steps scored", lr.load, mr.label, mr.summary.steps_evaluated, mr.summary.steps_total);
    println!("step  depth_m     rel_l2      dent_rel_l2 far_rel_l2  max_error   contact     anchor      force_err   stiff_err   failure");
    let c = |x: Option<f64>| if x.is_some() { format!("{:<11}", format!("{:.4e}", x.unwrap_or(0.0))) } else { format!("{:<11}", "-") };
    for st in &lr.steps {
        let f = st.field;
        println!(
            "{:<5} {} {} {} {} {} {} {} {} {} {}",
            st.step,
            c(st.depth),
            c(f.map(|v| v.rel_l2)),
            c(f.map(|v| v.dent_rel_l2)),
            c(f.map(|v| v.far_rel_l2)),
            c(f.map(|v| v.max)),
            c(f.and_then(|v| v.contact)),
            c(st.anchor_error),
            c(st.force_error),
            c(st.stiffness_error),
            st.failure.as_deref().unwrap_or("-"),
        );
    }
    let s = &mr.summary;
    println!(
        "mean: rel_l2 {}, dent_rel_l2 {}, far_rel_l2 {}, force_error {}, stiffness_error {}; no better than no motion on: {}",
        num(s.rel_l2_mean),
        num(s.dent_rel_l2_mean),
        num(s.far_rel_l2_mean),
        num(s.force_error_mean),
        num(s.stiffness_error_mean),
        if s.uninformative.is_empty() { "-".to_string() } else { s.uninformative.join(", ") }
    );
}
