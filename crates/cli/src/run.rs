//! `skelbench run`: for now, check the committed references of the suite and tabulate them.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use skelbench_scene::{Reference, RenderMesh, RenderMeshError, Scene, SceneFiles};

use crate::check::severity_of_reference;
use crate::outcome::Outcome;
use crate::root::{find_root, SCENES_DIR};
use crate::table;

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

/// Runs the suite of `scenes` (default `ROOT/meshes/scenes`), restricted to `only` if given.
pub fn run(root: Option<PathBuf>, scenes: Option<PathBuf>, only: &[String]) -> Result<Outcome> {
    let dir = match scenes {
        Some(dir) => dir,
        None => find_root(root)?.join(SCENES_DIR),
    };
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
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

    let mut worst = Outcome::Ok;
    let mut rows = Vec::new();
    let mut problems = Vec::new();
    let mut commands: Vec<String> = Vec::new();
    for path in &paths {
        let scene = match Scene::from_path(path) {
            Ok(scene) => scene,
            Err(e) => {
                problems.push(e.to_string());
                worst = Outcome::BadInput;
                continue;
            }
        };
        let files = SceneFiles::new(path, &scene.name);
        let mesh = match RenderMesh::read_for(&scene, &files) {
            Ok(mesh) => Some(mesh),
            Err(e) => {
                let (severity, status) = match e {
                    RenderMeshError::Missing { .. } => (Outcome::NeedsRegeneration, "missing render mesh"),
                    RenderMeshError::Stale { .. } => (Outcome::NeedsRegeneration, "stale render mesh"),
                    _ => (Outcome::BadInput, "invalid render mesh"),
                };
                worst = worst.max(severity);
                if severity == Outcome::NeedsRegeneration && !commands.contains(&files.regenerate_command()) {
                    commands.push(files.regenerate_command());
                }
                problems.push(e.to_string());
                for load in &scene.loads {
                    rows.push(row(&scene.name, &load.name, None, status));
                }
                None
            }
        };
        let Some(mesh) = mesh else { continue };
        for load in &scene.loads {
            match Reference::read_for(&scene, &files, &load.name, &mesh) {
                Ok(reference) => rows.push(row(&scene.name, &load.name, Some(&reference), "ok")),
                Err(e) => {
                    let severity = severity_of_reference(&e);
                    worst = worst.max(severity);
                    let status = match e {
                        skelbench_scene::ReferenceError::Missing { .. } => "missing",
                        skelbench_scene::ReferenceError::Stale { .. } => "stale",
                        _ => "invalid",
                    };
                    if severity == Outcome::NeedsRegeneration && !commands.contains(&files.regenerate_command()) {
                        commands.push(files.regenerate_command());
                    }
                    problems.push(e.to_string());
                    rows.push(row(&scene.name, &load.name, None, status));
                }
            }
        }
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
    Ok(worst)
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
