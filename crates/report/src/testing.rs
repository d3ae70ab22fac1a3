//! Small synthetic suite results for the unit tests: scenes, load cases and configurations
//! written out by hand, with the verdicts decided by the suite's own rule.

use std::collections::BTreeMap;

use skelbench_metrics::resolution::{Basis, StepResolution};
use skelbench_metrics::{FieldError, Latency};
use skelbench_suite::suite::{BuildCost, LoadResult, MethodResult, NoModel, SceneResult, Settings, StepResult, Summary, SuiteResult};
use skelbench_suite::timing::Timing;
use skelbench_suite::verdict::{decide_all, Budgets, Targets};

/// The errors of one step.
#[derive(Debug, Clone, Copy)]
pub struct StepSpec {
    /// Relative L2 field error.
    pub rel_l2: f64,
    /// Dent relative L2 error.
    pub dent: f64,
    /// Force error (indent steps).
    pub force: Option<f64>,
    /// Stiffness error (indent steps).
    pub stiffness: Option<f64>,
}

/// A field error with `rel_l2` and `dent` (the rest small).
pub fn field(rel_l2: f64, dent: f64) -> FieldError {
    FieldError {
        rel_l2,
        dent_rel_l2: dent,
        far_rel_l2: rel_l2 / 2.0,
        dent_vertices: 4,
        max: rel_l2,
        max_vertex: 0,
        contact: Some(rel_l2),
        contact_vertex: Some(0),
        rms_over_peak: rel_l2 / 10.0,
        peak: 1e-3,
    }
}

fn step(k: usize, depth: Option<f64>, spec: StepSpec) -> StepResult {
    StepResult {
        step: k,
        depth,
        field: Some(field(spec.rel_l2, spec.dent)),
        anchor_error: Some(spec.rel_l2),
        anchors: Vec::new(),
        force: Some([0.0, 0.0, -1.0]),
        reference_force: [0.0, 0.0, -1.0],
        force_error: depth.and(spec.force),
        stiffness_error: depth.and(spec.stiffness),
        uninformative: Vec::new(),
        inverted_triangles: 0,
        settle_ticks: None,
        failure: None,
    }
}

/// An indentation `name` with one step per spec (depths 1, 2, ... mm).
pub fn indent_load(name: &str, specs: &[StepSpec]) -> LoadResult {
    LoadResult {
        load: name.into(),
        kind: "indent".into(),
        role: skelbench_suite::suite::Role::None,
        steps: specs.iter().enumerate().map(|(k, s)| step(k, Some(1e-3 * (k + 1) as f64), *s)).collect(),
        vertices_file: None,
    }
}

/// A force load `name` of one step (its force and stiffness errors none).
pub fn force_load(name: &str, spec: StepSpec) -> LoadResult {
    LoadResult { load: name.into(), kind: "force".into(), role: skelbench_suite::suite::Role::None, steps: vec![step(0, None, spec)], vertices_file: None }
}

fn mean_max(v: &[f64]) -> (Option<f64>, Option<f64>) {
    if v.is_empty() {
        return (None, None);
    }
    (Some(v.iter().sum::<f64>() / v.len() as f64), Some(v.iter().copied().fold(f64::NEG_INFINITY, f64::max)))
}

/// The configuration `label` (`family/config`), built (0.1 s, 1 MB), timed with `p999` (s) as
/// its p99.9, with `loads`, its summary computed from them.
pub fn method(label: &str, p999: f64, loads: Vec<LoadResult>) -> MethodResult {
    let (family, config) = label.split_once('/').unwrap_or((label, ""));
    let steps: Vec<&StepResult> = loads.iter().flat_map(|l| l.steps.iter()).collect();
    let of = |f: fn(&StepResult) -> Option<f64>| -> Vec<f64> { steps.iter().filter_map(|s| f(s)).collect() };
    let (rel_l2_mean, rel_l2_worst) = mean_max(&of(|s| s.field.map(|f| f.rel_l2)));
    let (dent_rel_l2_mean, dent_rel_l2_worst) = mean_max(&of(|s| s.field.map(|f| f.dent_rel_l2)));
    let (force_error_mean, force_error_worst) = mean_max(&of(|s| s.force_error));
    let (stiffness_error_mean, stiffness_error_worst) = mean_max(&of(|s| s.stiffness_error));
    let summary = Summary {
        steps_evaluated: steps.iter().filter(|s| s.field.is_some()).count(),
        steps_total: steps.len(),
        rel_l2_mean,
        rel_l2_worst,
        dent_rel_l2_mean,
        dent_rel_l2_worst,
        force_error_mean,
        force_error_worst,
        stiffness_error_mean,
        stiffness_error_worst,
        median_update: Some(p999 / 2.0),
        p999_update: Some(p999),
        ..Summary::default()
    };
    let latency = Latency { updates: 1000, median: p999 / 2.0, p99: p999, p999, max: p999, mean: p999 / 2.0, rate: 2.0 / p999, over_budget: 0 };
    MethodResult {
        label: label.into(),
        family: family.into(),
        config: config.into(),
        build: Some(BuildCost { seconds: 0.1, memory_bytes: 1_000_000, heap_retained_bytes: None, heap_peak_bytes: None, work: None }),
        loads,
        force_curves: Vec::new(),
        timing: Some(Timing { latency: Some(latency), timed: 1000, trajectory: 1000, warmup: 0, prefix: None, moves: 0, failed: 0, first_failure: None, rounds: 1, intervals: None, work: None }),
        failures: Vec::new(),
        summary,
        outside: None,
    }
}

/// The reference's resolution at each `(load, step, indent)`: 1 % on the field and the dent,
/// 0.5 % on the force and 2 % on the stiffness of an indentation step.
pub fn resolution(steps: &[(&str, usize, bool)]) -> Vec<StepResolution> {
    steps
        .iter()
        .map(|&(load, step, indent)| StepResolution {
            load: load.into(),
            step,
            depth: indent.then(|| 1e-3 * (step + 1) as f64),
            rel_l2: 0.01,
            dent_rel_l2: 0.01,
            basis: Basis::PerVertex,
            force: indent.then_some(0.005),
            stiffness: indent.then_some(0.02),
        })
        .collect()
}

/// The scene `name` with `methods`, a reference at each step of `resolution`, and its verdicts
/// on the default targets and budgets.
pub fn scene(name: &str, methods: Vec<MethodResult>, resolution: Vec<StepResolution>) -> SceneResult {
    let mut loads: Vec<String> = Vec::new();
    for r in &resolution {
        if !loads.contains(&r.load) {
            loads.push(r.load.clone());
        }
    }
    let no_model = resolution
        .iter()
        .map(|r| NoModel {
            load: r.load.clone(),
            step: r.step,
            depth: r.depth,
            field: FieldError { far_rel_l2: 0.3, ..field(1.0, 1.0) },
            anchor_error: 1.0,
            force_error: r.depth.map(|_| 1.0),
            stiffness_error: r.depth.map(|_| 1.0),
        })
        .collect();
    let verdicts = decide_all(&methods, &Targets::default(), &Budgets::default(), &resolution);
    SceneResult {
        scene: name.into(),
        path: format!("meshes/scenes/{name}.toml"),
        vertices: 100,
        holes: 0,
        loads,
        reference_sha256: BTreeMap::new(),
        methods,
        calibrations: Vec::new(),
        verdicts,
        no_model,
        resolution,
        tables: Vec::new(),
        failures: Vec::new(),
        map: None,
        mesh: None,
        references: BTreeMap::new(),
    }
}

/// The run of `scenes` with the default settings, the configurations in order of appearance.
pub fn suite(scenes: Vec<SceneResult>) -> SuiteResult {
    let mut methods: Vec<String> = Vec::new();
    for m in scenes.iter().flat_map(|s| s.methods.iter()) {
        if !methods.contains(&m.label) {
            methods.push(m.label.clone());
        }
    }
    SuiteResult { settings: Settings::default(), methods, scenes, seconds: 1.0, load: None }
}
