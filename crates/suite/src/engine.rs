//! The engine of a run ([`run`]): for every scene, load case and method configuration, the
//! metrics of `reports/README.md` ("Metrics") against the reference, the precompute cost, and
//! the latency over a scripted trajectory, in the order of stages of [`crate::stages`].
//! Every failure is recorded with its cause; none is dropped.

use std::time::Instant;

use skelbench_method::MethodFactory;

use crate::input::{SceneInput, Settings};
use crate::observer::{Observer, Silent};
use crate::registry::{Entry, Registry, SelectError};
use crate::result::{MapData, SceneResult, SuiteResult};
use crate::score::Scorer;
use crate::stages;
use crate::timing;
use crate::verdict::decide_all;

/// Selects the methods of a run: `registry`'s entries filtered by `methods` and `readings`, as
/// [`Registry::entries`].
pub fn select(registry: &Registry, methods: &[String], readings: &[String]) -> Result<Vec<Entry>, SelectError> {
    registry.entries(methods, readings)
}

/// Runs `entries` on every scene of `inputs`, telling nobody how it goes.
pub fn run(inputs: &[SceneInput], entries: &[Entry], settings: &Settings) -> SuiteResult {
    run_observed(inputs, entries, settings, &Silent)
}

/// Runs `entries` on every scene of `inputs`, telling `observer` how it goes.
pub fn run_observed(inputs: &[SceneInput], entries: &[Entry], settings: &Settings, observer: &dyn Observer) -> SuiteResult {
    let start = Instant::now();
    let total: u64 = inputs.iter().map(|i| entries.len() as u64 * if i.mesh.is_ok() { 1 } else { 0 }).sum();
    observer.started(total);
    let scenes = inputs.iter().map(|input| run_scene(input, entries, settings, observer)).collect();
    observer.finished();
    SuiteResult {
        settings: settings.clone(),
        methods: entries.iter().map(Entry::label).collect(),
        scenes,
        seconds: start.elapsed().as_secs_f64(),
        load: None,
    }
}

/// One scene: its inputs, the training of the families that train, every configuration
/// measured, the verdicts, the families' tables.
fn run_scene(input: &SceneInput, entries: &[Entry], settings: &Settings, observer: &dyn Observer) -> SceneResult {
    let scene = &input.scene;
    let mut result = SceneResult::empty(scene, &settings.targets, &settings.budgets);
    let Some((mesh, cases)) = stages::inputs(input, &mut result) else {
        return result;
    };
    let trained = stages::train(scene, &mesh, &cases, entries, settings, observer, &mut result);
    let map_load = settings.map_load.clone().or_else(|| cases.last().map(|(l, _)| l.name.clone()));
    let map_case = map_load.as_ref().and_then(|n| cases.iter().find(|(l, _)| &l.name == n));
    let mut map = map_case.map(|(l, r)| MapData {
        load: l.name.clone(),
        step: r.steps.len() - 1,
        reference: r.steps[r.steps.len() - 1].displacement.clone(),
        methods: Vec::new(),
    });
    let path = timing::trajectory(scene, &settings.trajectory);
    // What predicting no motion scores at every step (the bar of "informative"), and the
    // scoring of every method's answers against the references.
    let scorer = Scorer::new(scene, &mesh, &cases, settings.fail_above);
    result.no_model = scorer.no_model.clone();
    result.resolution = scorer.resolution.clone();
    let context = stages::Context { scene, mesh: &mesh, cases: &cases, settings, scorer: &scorer, path: &path };
    for entry in entries {
        let label = entry.label();
        observer.working_on(&format!("{} {label}", scene.name));
        let untrained;
        let factory: &dyn MethodFactory = match trained.get(&label) {
            Some(Ok(t)) => t.factory.as_ref(),
            Some(Err(cause)) => {
                untrained = stages::Untrained { label: &label, cause };
                &untrained
            }
            None => entry.factory.as_ref(),
        };
        let mr = stages::measure(&context, entry, factory, map.as_mut());
        result.methods.push(mr);
        observer.measured();
    }
    result.verdicts = decide_all(&result.methods, &settings.targets, &settings.budgets, &result.resolution);
    stages::method_tables(scene, &mesh, &cases, entries, observer, &mut result);
    result.map = map;
    result.mesh = Some(mesh);
    result
}
