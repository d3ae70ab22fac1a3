//! The run of parameter sweeps ([`run_sweeps`]): for each sweep, its scenes read (by the
//! caller, which reports on their references), its points checked against them, the suite run
//! over them and every point evaluated ([`crate::sweep::evaluate`]). The binary parses the
//! arguments, reads the manifests and writes the sweep report.

use std::path::{Path, PathBuf};

use skelbench_scene::Scene;

use crate::engine::run_observed;
use crate::input::{SceneInput, Settings};
use crate::observer::Observer;
use crate::registry::{Entry, Registry, SelectError};
use crate::sweep::{evaluate, Manifest, SweepError, SweepKind, SweepResult, TopFace};
use crate::timing::TrajectorySpec;

/// How the sweeps run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOptions {
    /// Relative L2 field error above which a point is a failure of the method.
    pub fail_above: f64,
    /// Timed updates per method and scene when timing.
    pub updates: usize,
    /// Time the updates of every sweep (`Some(true)`), of none (`Some(false)`), or of those
    /// whose manifest says `timing = true` (`None`).
    pub timing: Option<bool>,
}

/// One sweep run: its evaluated points and, for a map, its scene's top face.
#[derive(Debug, Clone)]
pub struct SweepRun {
    /// Every point's figures.
    pub result: SweepResult,
    /// The top face of a map sweep's (first) scene, named by the sweep.
    pub top_face: Option<(String, TopFace)>,
}

/// The configurations a sweep runs: `registry`'s entries selected by `methods` and
/// `readings`; with no `methods`, those of the families that do not train (a sweep point has
/// no training load cases; a fit on the point itself would be in-sample), each family's
/// [`skelbench_method::MethodFactory::sweep_configurations`].
pub fn select(registry: &Registry, methods: &[String], readings: &[String]) -> Result<Vec<Entry>, SelectError> {
    let mut entries = registry.entries(methods, readings)?;
    if methods.is_empty() {
        entries.retain(|e| !e.factory.needs_training() && e.factory.sweep_configurations().contains(&e.config));
    }
    Ok(entries)
}

/// Runs every sweep of `sweeps` (`(folder, manifest)`) with `entries`: `inputs_of` reads the
/// scenes of a sweep (or stops the sweeps with its error), then [`run_sweep`]; `observer` is
/// told the progress of each suite run and each sweep's figures.
pub fn run_sweeps<E: From<SweepError>>(
    sweeps: &[(PathBuf, Manifest)],
    entries: &[Entry],
    options: &SweepOptions,
    observer: &dyn Observer,
    mut inputs_of: impl FnMut(&Path, &Manifest) -> Result<Vec<SceneInput>, E>,
) -> Result<Vec<SweepRun>, E> {
    let mut out = Vec::new();
    for (dir, manifest) in sweeps {
        let inputs = inputs_of(dir, manifest)?;
        let run = run_sweep(dir, manifest, &inputs, entries, options, observer)?;
        observer.sweep_evaluated(&run.result);
        out.push(run);
    }
    Ok(out)
}

/// One sweep: its points checked against its scenes `inputs` ([`Manifest::check_points`]),
/// the suite run over them (accuracy only unless timed, no vertex files), every point
/// evaluated. `dir` is the sweep's folder.
pub fn run_sweep(
    dir: &Path,
    manifest: &Manifest,
    inputs: &[SceneInput],
    entries: &[Entry],
    options: &SweepOptions,
    observer: &dyn Observer,
) -> Result<SweepRun, SweepError> {
    let path = dir.join("sweep.toml");
    let scenes: Vec<&Scene> = inputs.iter().map(|i| &i.scene).collect();
    manifest.check_points(&path, &scenes)?;
    let settings = Settings {
        trajectory: TrajectorySpec { updates: options.updates, ..TrajectorySpec::default() },
        fail_above: options.fail_above,
        timing: options.timing.unwrap_or(manifest.timing),
        vertices_dir: None,
        ..Settings::default()
    };
    let suite = run_observed(inputs, entries, &settings, observer);
    let result = evaluate(manifest, &path, &suite, options.fail_above);
    let top_face = match (manifest.kind, inputs.first()) {
        (SweepKind::Map, Some(input)) => Some((manifest.name.clone(), TopFace::of(&input.scene))),
        _ => None,
    };
    Ok(SweepRun { result, top_face })
}
