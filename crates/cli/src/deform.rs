//! `skelbench deform`: the per-vertex displacements of one method on one load case, as JSON
//! (format `skelbench-displacements`, version 2) and as one binary VTU per step with a `.pvd`
//! collection of the steps (timestep = step index), for ParaView.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use nalgebra::Vector3;
use skelbench_method::{MethodFactory, Trained, TrainingCase};
use skelbench_report::vtu::{self, FieldValue, Grid};
use skelbench_scene::{Load, LoadKind, Reference, ReferenceError, RenderMesh, RenderMeshError, Scene};
use skelbench_suite::result::Role;
use skelbench_suite::score::{Answer, Scorer};
use skelbench_suite::vertices::{DisplacementStep, Displacements};
use skelbench_suite::{stages, suite, Entry, Registry, SceneInput, Settings};

use crate::outcome::Outcome;
use crate::root::{find_root, SCENES_DIR};

#[derive(Debug, Args)]
pub struct DeformArgs {
    /// The scene: a scene file, or the name of one in ROOT/meshes/scenes.
    #[arg(value_name = "SCENE")]
    scene: String,
    /// The load case.
    #[arg(long, value_name = "NAME")]
    load: String,
    /// The method: FAMILY/CONFIG, or FAMILY for its default configuration (its first). Default:
    /// the first registered family's default configuration.
    #[arg(long, value_name = "SPEC")]
    method: Option<String>,
    /// Output folder (default: ROOT/reports/deform).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Repository root (default: found upwards from the current folder).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
    /// Training set of a family that trains: the load cases whose name contains TEXT.
    #[arg(long, default_value = "center", value_name = "TEXT")]
    train: String,
}

/// The scene file of `arg`: a path if it names an existing file or ends in `.toml`, else
/// `ROOT/meshes/scenes/ARG.toml`.
pub fn scene_path(arg: &str, root: Option<PathBuf>) -> Result<PathBuf> {
    let p = PathBuf::from(arg);
    if p.is_file() || arg.ends_with(".toml") {
        return Ok(p);
    }
    let path = find_root(root)?.join(SCENES_DIR).join(format!("{arg}.toml"));
    if !path.is_file() {
        bail!("{arg}: neither a scene file nor a scene in {}", path.parent().map_or(String::new(), |d| d.display().to_string()));
    }
    Ok(path)
}

/// Opens load case `load_name` of the scene `scene_arg` (a file or a scene name) for `deform`
/// and `score`: its inputs read, the load case and its index, or the outcome to exit with when
/// the render mesh is missing or stale (said on stderr); a load the scene lacks, or an invalid
/// render mesh, is an error.
pub fn open_case(scene_arg: &str, root: Option<PathBuf>, load_name: &str) -> Result<std::result::Result<(SceneInput, Load, usize), Outcome>> {
    let path = scene_path(scene_arg, root)?;
    let scene = Scene::from_path(&path)?;
    let Some(index) = scene.loads.iter().position(|l| l.name == load_name) else {
        bail!(
            "--load {load_name}: not a load case of {} (it has {})",
            scene.name,
            scene.loads.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", ")
        );
    };
    let load = scene.loads[index].clone();
    let input = SceneInput::read(scene, &path);
    match &input.mesh {
        Ok(_) => Ok(Ok((input, load, index))),
        Err(e @ (RenderMeshError::Missing { .. } | RenderMeshError::Stale { .. })) => {
            eprintln!("{e}");
            Ok(Err(Outcome::NeedsRegeneration))
        }
        Err(e) => bail!("{e}"),
    }
}

pub fn deform(args: DeformArgs) -> Result<Outcome> {
    let (input, load, li) = match open_case(&args.scene, args.root.clone(), &args.load)? {
        Ok(case) => case,
        Err(outcome) => return Ok(outcome),
    };
    let scene = &input.scene;
    let mesh = input.mesh.as_ref().expect("open_case checks the render mesh");
    let reference = input.references[li].as_ref().ok();
    if let Err(e @ ReferenceError::Identity { .. }) = &input.references[li] {
        // A result of another case under this load's name: nothing is written.
        eprintln!("{e}");
        return Ok(Outcome::BadInput);
    }
    if let Err(e) = &input.references[li] {
        eprintln!("{e} (writing the method's displacements without the reference)");
    }
    let registry = crate::run::registry();
    let entry = entry_of(&registry, args.method.as_deref())?;
    // A family that trains is fitted first on the load cases named by --train.
    let trained;
    let factory: &dyn MethodFactory = if entry.factory.needs_training() {
        match fit(&input, &entry, &args.train) {
            Some(t) => {
                trained = t;
                trained.factory.as_ref()
            }
            None => return Ok(Outcome::BadInput),
        }
    } else {
        entry.factory.as_ref()
    };
    let mut method = match factory.build(scene, mesh, &entry.config) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            return Ok(Outcome::BadInput);
        }
    };
    let out = match &args.out {
        Some(o) => o.clone(),
        None => find_root(args.root.clone()).unwrap_or_default().join("reports/deform"),
    };
    std::fs::create_dir_all(&out).map_err(|e| skelbench_scene::files::WriteError::new(&out, e))?;
    let stem = format!("{}-{}-{}-{}", scene.name, load.name, entry.family(), entry.config);
    // The static answer at every step from the method's rest state, as the run computes it,
    // scored through the run's scoring code where the reference exists.
    let answers: Vec<Answer> = stages::static_answers(method.as_mut(), &load, load.kind.steps());
    let mut failed = false;
    for (s, a) in answers.iter().enumerate() {
        if let Err(cause) = a {
            eprintln!("{} step {s}: {cause}", load.name);
            failed = true;
        }
    }
    let scored = reference.map(|r| {
        let cases = [(&load, r)];
        Scorer::new(scene, mesh, &cases, Settings::default().fail_above).score_load(&load, r, &entry.label(), Role::None, answers.clone()).result
    });
    let case = Case { scene, mesh, load: &load, reference, label: entry.label() };
    let mut steps = Vec::new();
    let mut datasets = Vec::new();
    for (s, answer) in answers.iter().enumerate() {
        let Ok((force, u, _)) = answer else { continue };
        let vtu_name = format!("{stem}-step{s}.vtu");
        write_step_vtu(&case, s, force, u, &out.join(&vtu_name))?;
        datasets.push((s as f64, vtu_name.clone()));
        let mut step = DisplacementStep::new(&load, s, force, u);
        step.reference_force = reference.map(|r| [r.steps[s].force.x, r.steps[s].force.y, r.steps[s].force.z]);
        step.metrics = scored.as_ref().map(|lr| lr.steps[s].clone());
        step.vtu = Some(vtu_name);
        steps.push(step);
    }
    let pvd_path = out.join(format!("{stem}.pvd"));
    let listed: Vec<(f64, &str)> = datasets.iter().map(|(t, f)| (*t, f.as_str())).collect();
    skelbench_scene::files::write_atomic(&pvd_path, &vtu::write_pvd(&listed))?;
    println!("wrote {}", pvd_path.display());
    // `skelbench score` reads it back when every step succeeded.
    let json_path = out.join(format!("{stem}.json"));
    Displacements::new(scene, &mesh.sha256, &load, &entry.label(), steps).write(&json_path)?;
    println!("wrote {}", json_path.display());
    Ok(if failed { Outcome::BadInput } else { Outcome::Ok })
}

/// The entry of `--method`: `FAMILY/CONFIG`, or a family's first configuration, the
/// registry's first family when none is given.
fn entry_of(registry: &Registry, method: Option<&str>) -> Result<Entry> {
    let families = registry.families();
    let spec = method.map(str::to_owned).or_else(|| families.first().cloned()).context("no method family is registered")?;
    let spec = if spec.contains('/') {
        spec
    } else {
        let fam = suite::select(registry, std::slice::from_ref(&spec), &[])?;
        fam.first().map(|e| e.label()).context("no configuration")?
    };
    Ok(suite::select(registry, std::slice::from_ref(&spec), &[])?.remove(0))
}

/// `entry`'s family fitted on the load cases of `input` whose name contains `train` (said on
/// stderr), or `None` when the training failed (said on stderr).
fn fit(input: &SceneInput, entry: &Entry, train: &str) -> Option<Trained> {
    let (scene, mesh) = (&input.scene, input.mesh.as_ref().expect("open_case checks the render mesh"));
    let cases: Vec<TrainingCase> = scene
        .loads
        .iter()
        .zip(&input.references)
        .filter(|(l, _)| l.name.contains(train))
        .filter_map(|(l, r)| r.as_ref().ok().map(|r| TrainingCase { load: l, reference: r }))
        .collect();
    let held: Vec<String> = scene.loads.iter().filter(|l| !l.name.contains(train)).map(|l| l.name.clone()).collect();
    match entry.factory.train(scene, mesh, &entry.config, &cases, &held) {
        Ok(t) => {
            let fitted: Vec<String> = t.record.parameters.iter().filter_map(|p| p.value.map(|v| format!("{} = {v:.4e}", p.name))).collect();
            eprintln!("calibrated {}: {}", entry.label(), fitted.join(", "));
            Some(t)
        }
        Err(e) => {
            eprintln!("{} does not apply: calibration failed: {}", entry.label(), e.cause());
            None
        }
    }
}

/// What every step's VTU file of one `deform` shares.
struct Case<'a> {
    scene: &'a Scene,
    mesh: &'a RenderMesh,
    load: &'a Load,
    reference: Option<&'a Reference>,
    label: String,
}

/// Writes step `s`'s VTU file to `path`: the render mesh with the method's displacement
/// `u` (m), and where the reference exists its displacement, the error and its norm; the
/// scene, load, method, units, step, forces (N) and depth (m) as field data.
fn write_step_vtu(case: &Case, s: usize, force: &Vector3<f64>, u: &[Vector3<f64>], path: &Path) -> Result<()> {
    let (mesh, load) = (case.mesh, case.load);
    let rstep = case.reference.map(|r| &r.steps[s]);
    let error: Option<Vec<Vector3<f64>>> = rstep.map(|r| u.iter().zip(&r.displacement).map(|(a, b)| a - b).collect());
    let mut point_vectors: Vec<(&str, &[Vector3<f64>])> = vec![("displacement", u)];
    if let (Some(r), Some(e)) = (rstep, &error) {
        point_vectors.push(("reference_displacement", &r.displacement));
        point_vectors.push(("error", e));
    }
    let norms: Vec<f64> = error.as_ref().map_or_else(Vec::new, |e| e.iter().map(|x| x.norm()).collect());
    let point_scalars: Vec<(&str, &[f64])> = if norms.is_empty() { Vec::new() } else { vec![("error_norm", &norms)] };
    let mut field = vec![
        ("scene".to_string(), FieldValue::Text(case.scene.name.clone())),
        ("load".to_string(), FieldValue::Text(load.name.clone())),
        ("method".to_string(), FieldValue::Text(case.label.clone())),
        ("units".to_string(), FieldValue::Text(UNITS.into())),
        ("step".to_string(), FieldValue::Integers(vec![s as i64])),
        ("force_n".to_string(), FieldValue::Reals { values: vec![force.x, force.y, force.z], components: 3 }),
    ];
    match &load.kind {
        LoadKind::Indent { depths } => field.push(("depth_m".into(), FieldValue::Reals { values: vec![depths[s]], components: 1 })),
        LoadKind::Force { force: f } => field.push(("applied_force_n".into(), FieldValue::Reals { values: vec![f.x, f.y, f.z], components: 3 })),
    }
    if let Some(r) = rstep {
        field.push(("reference_force_n".into(), FieldValue::Reals { values: vec![r.force.x, r.force.y, r.force.z], components: 3 }));
    }
    field.push(vtu::surface_names(&mesh.surfaces));
    let grid = Grid {
        points: &mesh.vertices,
        triangles: &mesh.triangles,
        point_vectors,
        point_scalars,
        cell_integers: vec![("surface_id", mesh.triangle_surface.iter().map(|&k| k as i32).collect())],
        field,
        ..Grid::default()
    };
    skelbench_scene::files::write_atomic(path, &vtu::write_vtu(&grid))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// The units of every VTU file's numbers.
const UNITS: &str = "SI: positions and displacements in m, forces in N, depth in m";
