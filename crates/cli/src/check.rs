//! `skelbench check`: validate scene files and, where they exist, their render meshes,
//! references and volume meshes (`meshes/NAME/volume/h*mm.json`, read by the baselines). A stale
//! file's message names the input that changed and its field; `--inputs` prints the digest of
//! every input ([`skelbench_scene::inputs`]); `--resolved` writes the validated scene, every
//! default filled in, as versioned JSON ([`skelbench_scene::resolved`]), which is how the Python
//! reference pipeline reads scene files.

use std::io::Write;
use std::path::PathBuf;

use skelbench_scene::VolumeMeshError;
use skelbench_scene::VolumeMesh;
use skelbench_scene::{Reference, ReferenceError, RenderMesh, RenderMeshError, Scene, SceneFiles};

use crate::outcome::Outcome;

/// The arguments of `skelbench check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Scene files (TOML, meshes/scenes/SCHEMA.md).
    #[arg(required = true, value_name = "SCENE.toml")]
    pub scenes: Vec<PathBuf>,
    /// Also print the digest of every input of each scene (the sections the render mesh,
    /// volume meshes and references depend on, fem_reference/RESULTS.md "Inputs"), one line
    /// each: `inputs SCENE INPUT SHA256 VALUE`, with INPUT `load:NAME` per load case.
    #[arg(long, conflicts_with = "resolved")]
    pub inputs: bool,
    /// Validate one scene file only (not its render mesh and references) and write it to
    /// stdout as JSON with every default filled in: format "skelbench-resolved-scene",
    /// version 1, SI units (m, N, Pa, kg), floats that read back to the same doubles
    /// (meshes/scenes/SCHEMA.md, "The resolved scene (JSON)"). A refused file exits 2 with
    /// the same one line on stderr as without --resolved, and writes the document
    /// {"format": "skelbench-scene-error", "version": 1, "file", "field", "message"} to stdout.
    #[arg(long)]
    pub resolved: bool,
}

/// Runs `skelbench check` with `args`.
pub fn run(args: CheckArgs) -> Outcome {
    if args.resolved {
        return match args.scenes.as_slice() {
            [path] => resolved(path),
            _ => {
                eprintln!("error: --resolved takes exactly one SCENE.toml, not {}", args.scenes.len());
                Outcome::BadInput
            }
        };
    }
    check(&args.scenes, args.inputs)
}

/// `check --resolved`: the resolved-scene document of `path` on stdout (exit 0), or its
/// one-line error on stderr and the error document on stdout (exit 2).
fn resolved(path: &PathBuf) -> Outcome {
    let (text, outcome) = match Scene::from_path(path) {
        Ok(scene) => (skelbench_scene::resolved::resolved_json(&scene), Outcome::Ok),
        Err(e) => {
            eprintln!("{e}");
            (skelbench_scene::resolved::error_json(&e), Outcome::BadInput)
        }
    };
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => outcome,
        Err(e) => {
            eprintln!("error: cannot write the resolved scene to stdout: {e}");
            Outcome::IoError
        }
    }
}

/// Checks every file; prints `ok NAME (N holes, M loads)` per valid scene and each error as one
/// line on stderr; with `inputs`, first `inputs SCENE INPUT SHA256 VALUE` per input of the scene
/// (`INPUT` is `load:NAME` for a load case's own input; `VALUE` compact JSON).
pub fn check(paths: &[PathBuf], inputs: bool) -> Outcome {
    let mut worst = Outcome::Ok;
    for path in paths {
        worst = worst.max(check_one(path, inputs));
    }
    worst
}

fn check_one(path: &PathBuf, print_inputs: bool) -> Outcome {
    let scene = match Scene::from_path(path) {
        Ok(scene) => scene,
        Err(e) => {
            eprintln!("{e}");
            return Outcome::BadInput;
        }
    };
    if print_inputs {
        for (load, input) in skelbench_scene::inputs::all_inputs(&scene) {
            let name = load.map_or_else(|| input.name.to_owned(), |l| format!("load:{l}"));
            println!("inputs {} {name} {} {}", scene.name, input.sha256, input.value.to_json());
        }
    }
    let files = SceneFiles::new(path, &scene.name);
    let mut outcome = Outcome::Ok;
    let mut notes = Vec::new();
    // Any directory entry, a symbolic link to nothing among them, is read (and reported).
    if skelbench_scene::files::entry_exists(&files.render_mesh()) {
        match RenderMesh::read_for(&scene, &files) {
            Ok(mesh) => {
                let mut fresh = 0;
                for load in &scene.loads {
                    if !skelbench_scene::files::entry_exists(&files.reference(&load.name)) {
                        continue;
                    }
                    match Reference::read_for(&scene, &files, &load.name, &mesh) {
                        Ok(_) => fresh += 1,
                        Err(e) => {
                            eprintln!("{e}");
                            outcome = outcome.max(severity_of_reference(&e));
                        }
                    }
                }
                notes.push(format!(
                    "render mesh {} vertices, {fresh} of {} references fresh",
                    mesh.vertices.len(),
                    scene.loads.len()
                ));
            }
            Err(e) => {
                eprintln!("{e}");
                outcome = outcome.max(match e {
                    RenderMeshError::Missing { .. } | RenderMeshError::Stale { .. } => Outcome::NeedsRegeneration,
                    _ => Outcome::BadInput,
                });
            }
        }
    }
    let volume = files.mesh_dir.join("volume");
    if volume.is_dir() {
        let mut labels: Vec<String> = std::fs::read_dir(&volume)
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .filter_map(|e| {
                        let name = e.file_name().to_string_lossy().into_owned();
                        name.strip_prefix('h').and_then(|n| n.strip_suffix("mm.json")).map(str::to_owned)
                    })
                    .collect()
            })
            .unwrap_or_default();
        labels.sort();
        let mut fresh = 0;
        for label in &labels {
            match VolumeMesh::read_for(&scene, &files, label) {
                Ok(_) => fresh += 1,
                Err(e) => {
                    eprintln!("{e}");
                    outcome = outcome.max(match e {
                        VolumeMeshError::Missing { .. } | VolumeMeshError::Stale { .. } => Outcome::NeedsRegeneration,
                        _ => Outcome::BadInput,
                    });
                }
            }
        }
        if !labels.is_empty() {
            notes.push(format!("{fresh} of {} volume meshes fresh", labels.len()));
        }
    }
    if outcome == Outcome::Ok {
        let extra = if notes.is_empty() { String::new() } else { format!("; {}", notes.join("; ")) };
        println!("ok {} ({} holes, {} loads){extra}", scene.name, scene.solid.holes.len(), scene.loads.len());
    }
    outcome
}

pub fn severity_of_reference(e: &ReferenceError) -> Outcome {
    if e.needs_regeneration() { Outcome::NeedsRegeneration } else { Outcome::BadInput }
}
