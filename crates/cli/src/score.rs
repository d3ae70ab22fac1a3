//! `skelbench score`: the metrics of displacements (and forces) computed by any tool, read from
//! a `skelbench-displacements` file (version 2, `reports/README.md`, "Scoring your own
//! displacements"), or from VTU, PVD, NPY or CSV files (with an optional forces CSV), through
//! the same scoring code as the run ([`skelbench_suite::score`]); one load case, or every load
//! case of a scene at once (`--all DIR`).

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use skelbench_report::csv_files::{self, MetricsRow};
use skelbench_report::{report, vtu};
use skelbench_scene::{Load, Reference, RenderMesh, RenderMeshError, Scene};
use skelbench_suite::outside;
use skelbench_suite::result::{BuildCost, LoadResult, Role};
use skelbench_suite::timing::Timing;
use skelbench_suite::score::{ScoredLoad, Scorer};
use skelbench_suite::suite::{self, MethodResult, Summary};
use skelbench_suite::vertices::{Checked, Displacements, DisplacementsError};
use skelbench_suite::SceneInput;

use crate::check::severity_of_reference;
use crate::deform::{open_case, scene_path};
use crate::outcome::Outcome;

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
    #[arg(long, value_name = "NAME", required_unless_present = "all", conflicts_with = "all")]
    load: Option<String>,
    /// The displacement file: skelbench-displacements JSON (version 2), VTU (one step), PVD
    /// (a collection of VTUs, timestep = step index), NPY ((V, 3) or (S, V, 3), m) or CSV
    /// (step,vertex,ux,uy,uz, m), chosen by the extension.
    #[arg(value_name = "FILE", required_unless_present = "all", conflicts_with = "all")]
    file: Option<PathBuf>,
    /// Score every load case of the scene at once from DIR/LOAD.{json,vtu,pvd,npy,csv} (the
    /// forces of a format without them from DIR/LOAD.forces.csv), printing per load case and
    /// the means over the scene.
    #[arg(long, value_name = "DIR")]
    all: Option<PathBuf>,
    /// The method's label for a format that records none (VTU, PVD, NPY, CSV; it replaces a
    /// JSON file's).
    #[arg(long, value_name = "LABEL")]
    method: Option<String>,
    /// The probe forces of a format without forces: CSV `step,fx,fy,fz` in N (without it the
    /// force and stiffness metrics are absent).
    #[arg(long, value_name = "FILE", conflicts_with = "all")]
    forces: Option<PathBuf>,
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

/// The extensions `score` reads, in the order `--all` looks for them.
pub const EXTENSIONS: [&str; 5] = ["json", "vtu", "pvd", "npy", "csv"];

/// Absolute tolerance (m) between a VTU file's points and the render vertices.
pub const POINT_TOLERANCE_M: f64 = 1e-9;
/// Relative tolerance (of the vertex's distance from the origin) between a VTU file's points
/// and the render vertices.
pub const POINT_TOLERANCE_REL: f64 = 1e-9;

fn bad(file: &Path, message: impl Into<String>) -> DisplacementsError {
    DisplacementsError { file: file.to_owned(), message: message.into() }
}

/// The displacement of every render vertex in the VTU file `file` (one step), its points
/// checked against the render mesh's vertices.
fn read_vtu_step(file: &Path, mesh: &RenderMesh) -> Result<Vec<[f64; 3]>, DisplacementsError> {
    let bytes = outside::read_file(file)?;
    let text = String::from_utf8(bytes).map_err(|_| bad(file, "not UTF-8 text (raw appended data is not read: write base64, binary or ascii arrays)"))?;
    let grid = vtu::read_vtu(&text).map_err(|e| bad(file, e.to_string()))?;
    let n = mesh.vertices.len();
    if grid.points.len() != n {
        return Err(bad(file, format!("{} points, but the render mesh has {n} vertices", grid.points.len())));
    }
    let (mut worst, mut at, mut over) = (0.0f64, 0usize, false);
    for (v, (p, q)) in grid.points.iter().zip(&mesh.vertices).enumerate() {
        let d = ((p[0] - q.x).powi(2) + (p[1] - q.y).powi(2) + (p[2] - q.z).powi(2)).sqrt();
        if !(d <= POINT_TOLERANCE_M + POINT_TOLERANCE_REL * q.coords.norm()) {
            over = true;
        }
        if !(d <= worst) {
            (worst, at) = (d, v);
        }
    }
    if over {
        return Err(bad(file, format!("points differ from the render mesh's vertices by up to {worst:e} m (vertex {at}); tolerance {POINT_TOLERANCE_M:e} m + {POINT_TOLERANCE_REL:e} relative: write the field on the render mesh, in its vertex order")));
    }
    let Some(u) = grid.point_array("displacement") else {
        let names: Vec<&str> = grid.point_data.iter().map(|a| a.name.as_str()).collect();
        return Err(bad(file, format!("no point data array \"displacement\" (it has: {})", if names.is_empty() { "none".to_owned() } else { names.join(", ") })));
    };
    if u.components != 3 {
        return Err(bad(file, format!("point data displacement: {} components, expected 3 (m)", u.components)));
    }
    Ok(u.values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// The steps of the PVD collection `file`: its datasets' VTU files (relative to it), timestep
/// `k` being step `k`, each timestep once.
fn read_pvd_steps(file: &Path, mesh: &RenderMesh) -> Result<outside::StepFields, DisplacementsError> {
    let bytes = outside::read_file(file)?;
    let text = String::from_utf8(bytes).map_err(|_| bad(file, "not UTF-8 text"))?;
    let mut sets = vtu::read_pvd(&text).map_err(|e| bad(file, e.to_string()))?;
    if sets.is_empty() {
        return Err(bad(file, "no DataSet: the collection lists no step"));
    }
    sets.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (k, (t, f)) in sets.iter().enumerate() {
        if *t != k as f64 {
            return Err(bad(file, format!("DataSet {f}: timestep {t}, expected {k} (timestep = step index, each step once)")));
        }
    }
    let dir = file.parent().unwrap_or(Path::new("."));
    sets.iter().map(|(_, f)| read_vtu_step(&dir.join(f), mesh)).collect()
}

/// Reads `file` in the format of its extension as the answers to `load` of `scene` on `mesh`:
/// a JSON file is checked as `skelbench-displacements` (its method replaced by `method` if
/// given); another format takes `method` (default `external`) and the forces of `forces`.
pub fn read_answers(file: &Path, forces: Option<&Path>, method: Option<&str>, scene: &Scene, load: &Load, mesh: &RenderMesh) -> Result<Checked, DisplacementsError> {
    let ext = file.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
    let n = mesh.vertices.len();
    let fields = match ext.as_str() {
        "json" => {
            if let Some(f) = forces {
                return Err(bad(f, "a skelbench-displacements JSON file carries its forces: give --forces only with VTU, PVD, NPY or CSV"));
            }
            let mut checked = Displacements::read(file)?.answers(file, scene, load, &mesh.sha256, n)?;
            if let Some(m) = method {
                checked.method = m.to_owned();
            }
            return Ok(checked);
        }
        "vtu" => vec![read_vtu_step(file, mesh)?],
        "pvd" => read_pvd_steps(file, mesh)?,
        "npy" => outside::read_npy(file)?,
        "csv" => outside::read_csv(file, n)?,
        _ => return Err(bad(file, format!("extension {ext:?}: score reads .json (skelbench-displacements), .vtu, .pvd, .npy or .csv"))),
    };
    let forces = match forces {
        Some(f) => Some((f, outside::read_forces(f)?)),
        None => None,
    };
    outside::answers_of(file, fields, forces, load, n, method.unwrap_or(outside::DEFAULT_METHOD))
}

/// The result of the method `label` on the scored load cases `loads` (each with whether its
/// answers carried forces) of a scene (`cases`: every load case with a reference, which the
/// summary counts), with the build cost and timing `cost` where one is declared
/// ([`outside::declared`]).
pub fn method_result(label: &str, loads: Vec<(ScoredLoad, bool)>, cases: &[(&Load, &Reference)], scorer: &Scorer, cost: Option<(BuildCost, Timing)>) -> MethodResult {
    let (family, config) = label.split_once('/').map_or((label.to_owned(), String::new()), |(a, b)| (a.to_owned(), b.to_owned()));
    let (build, timing) = cost.unzip();
    let mut mr = MethodResult {
        label: label.to_owned(),
        family,
        config,
        build,
        loads: Vec::new(),
        force_curves: Vec::new(),
        timing,
        failures: Vec::new(),
        summary: Summary::default(),
        outside: None,
    };
    for (mut scored, has_forces) in loads {
        if !has_forces {
            outside::clear_forces(&mut scored.result);
        }
        mr.loads.push(scored.result);
        mr.failures.extend(scored.failures);
    }
    mr.summary = suite::summarize(&mr, cases, &scorer.no_model);
    mr
}

pub fn score(args: ScoreArgs) -> Result<Outcome> {
    let first_load = match &args.load {
        Some(l) => l.clone(),
        None => String::new(),
    };
    let opened = if args.all.is_some() { open_scene(&args.scene, args.root.clone())? } else { open_case(&args.scene, args.root.clone(), &first_load)?.map(|(i, _, _)| i) };
    let input = match opened {
        Ok(i) => i,
        Err(outcome) => return Ok(outcome),
    };
    let scene = &input.scene;
    let mesh = input.mesh.as_ref().expect("open_case checks the render mesh");
    // (load, reference, file, forces file)
    let mut wanted: Vec<(&Load, &Reference, PathBuf, Option<PathBuf>)> = Vec::new();
    let mut worst = Outcome::Ok;
    match &args.all {
        None => {
            let li = scene.loads.iter().position(|l| l.name == first_load).expect("open_case checks the load");
            let reference = match &input.references[li] {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("{e}");
                    return Ok(severity_of_reference(e));
                }
            };
            wanted.push((&scene.loads[li], reference, args.file.clone().expect("clap requires FILE without --all"), args.forces.clone()));
        }
        Some(dir) => {
            if !dir.is_dir() {
                anyhow::bail!("--all {}: not a folder", dir.display());
            }
            for (load, r) in scene.loads.iter().zip(&input.references) {
                let found: Vec<PathBuf> = EXTENSIONS.iter().map(|e| dir.join(format!("{}.{e}", load.name))).filter(|p| p.is_file()).collect();
                let file = match found.as_slice() {
                    [] => {
                        println!("{}: no {}/{}.{{{}}}: not scored", load.name, dir.display(), load.name, EXTENSIONS.join(","));
                        continue;
                    }
                    [f] => f.clone(),
                    _ => anyhow::bail!("--all {}: {} files answer load case {}: keep one", dir.display(), found.len(), load.name),
                };
                let reference = match r {
                    Ok(r) => r,
                    Err(e) => {
                        eprintln!("{e}");
                        worst = worst.max(severity_of_reference(e));
                        continue;
                    }
                };
                let forces = dir.join(format!("{}.forces.csv", load.name));
                let forces = (forces.is_file() && file.extension().is_some_and(|e| e != "json")).then_some(forces);
                wanted.push((load, reference, file, forces));
            }
            if wanted.is_empty() {
                anyhow::bail!("--all {}: no file answers a load case of {} with a reference", dir.display(), scene.name);
            }
        }
    }
    // Every load case with a reference counts in the summary's steps under --all; one alone
    // otherwise.
    let cases: Vec<(&Load, &Reference)> = if args.all.is_some() {
        scene.loads.iter().zip(&input.references).filter_map(|(l, r)| r.as_ref().ok().map(|r| (l, r))).collect()
    } else {
        wanted.iter().map(|(l, r, _, _)| (*l, *r)).collect()
    };
    let scorer = Scorer::new(scene, mesh, &cases, fail_above());
    let mut label: Option<String> = None;
    let mut scored = Vec::new();
    for (load, reference, file, forces) in &wanted {
        let d = read_answers(file, forces.as_deref(), args.method.as_deref(), scene, load, mesh)?;
        if !d.has_forces {
            println!("{}: {} carries no forces{}: the force and stiffness metrics are absent", load.name, file.display(), if load.kind.name() == "indent" { " (give --forces FILE, CSV step,fx,fy,fz in N)" } else { "" });
        }
        match &label {
            None => label = Some(d.method.clone()),
            Some(l) if *l != d.method => anyhow::bail!("{}: method = {:?}, but {:?} answers the other load cases: one method per call (or --method LABEL)", file.display(), d.method, l),
            Some(_) => {}
        }
        let has_forces = d.has_forces;
        scored.push((scorer.score_load(load, reference, &d.method, Role::None, d.answers), has_forces));
    }
    let label = label.expect("at least one load case");
    let mr = method_result(&label, scored, &cases, &scorer, None);
    for lr in &mr.loads {
        print_table(&scene.name, &mr, lr);
    }
    print_means(&mr, args.all.is_some());
    if let Some(out) = &args.csv {
        // The rows of the run's metrics.csv, through the same typed row.
        let rows: Vec<MetricsRow> = mr
            .loads
            .iter()
            .flat_map(|lr| lr.steps.iter().map(move |st| (lr, st)))
            .map(|(lr, st)| MetricsRow::of(&scene.name, &mr.label, lr, st, report::resolution_at(&scorer.resolution, &lr.load, st.step)))
            .collect();
        let bytes = csv_files::to_csv(&rows).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
        skelbench_scene::files::write_atomic(out, &bytes)?;
        println!("wrote {}", out.display());
    }
    if let Some(out) = &args.json {
        let files: Vec<String> = wanted.iter().map(|w| w.2.display().to_string()).collect();
        let references: Vec<&str> = wanted.iter().map(|w| w.1.sha256.as_str()).collect();
        let mut json = serde_json::json!({
            "format": "skelbench-score",
            "version": 1,
            "scene": scene.name,
            "render_mesh_sha256": mesh.sha256,
            "method": mr.label,
            "summary": mr.summary,
            "no_model": scorer.no_model,
            "failures": mr.failures,
        });
        if args.all.is_some() {
            json["files"] = serde_json::json!(files);
            json["reference_sha256"] = serde_json::json!(references);
            json["loads"] = serde_json::json!(mr.loads);
        } else {
            json["file"] = serde_json::json!(files[0]);
            json["reference_sha256"] = serde_json::json!(references[0]);
            json["load"] = serde_json::json!(mr.loads[0]);
        }
        skelbench_scene::files::write_atomic(out, &serde_json::to_vec_pretty(&json)?)?;
        println!("wrote {}", out.display());
    }
    Ok(worst)
}

/// Opens the scene `scene_arg` (a file or a scene name) with its inputs, or the outcome to exit
/// with when the render mesh is missing or stale (said on stderr).
pub fn open_scene(scene_arg: &str, root: Option<PathBuf>) -> Result<std::result::Result<SceneInput, Outcome>> {
    let path = scene_path(scene_arg, root)?;
    let scene = Scene::from_path(&path)?;
    let input = SceneInput::read(scene, &path);
    match &input.mesh {
        Ok(_) => Ok(Ok(input)),
        Err(e @ (RenderMeshError::Missing { .. } | RenderMeshError::Stale { .. })) => {
            eprintln!("{e}");
            Ok(Err(Outcome::NeedsRegeneration))
        }
        Err(e) => anyhow::bail!("{e}"),
    }
}

/// `x` as `{:e}`, empty for none (as in the report's CSV files).
fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x:e}"))
}

/// Prints one line per step of the load case `lr` of `mr`.
fn print_table(scene: &str, mr: &MethodResult, lr: &LoadResult) {
    let evaluated = lr.steps.iter().filter(|s| s.field.is_some()).count();
    println!("{scene} {} {}: {evaluated} of {} steps scored", lr.load, mr.label, lr.steps.len());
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
}

/// Prints the means over the steps (over the scene's load cases with `scene`).
fn print_means(mr: &MethodResult, scene: bool) {
    let s = &mr.summary;
    println!(
        "{}: {} of {} steps scored; rel_l2 {}, dent_rel_l2 {}, far_rel_l2 {}, force_error {}, stiffness_error {}; no better than no motion on: {}",
        if scene { "mean over the scene" } else { "mean" },
        s.steps_evaluated,
        s.steps_total,
        num(s.rel_l2_mean),
        num(s.dent_rel_l2_mean),
        num(s.far_rel_l2_mean),
        num(s.force_error_mean),
        num(s.stiffness_error_mean),
        if s.uninformative.is_empty() { "-".to_string() } else { s.uninformative.join(", ") }
    );
}
