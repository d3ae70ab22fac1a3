//! The stages of one scene's run ([`crate::suite::run`]), each a function of its own:
//! 1. [`inputs`]: the render mesh and the load cases with a usable reference;
//! 2. [`train`]: the configurations that train ([`MethodFactory::needs_training`]) fitted on
//!    the training load cases (those whose name contains `Settings::train`);
//! 3. [`measure`], per configuration: build (precompute, timed, its heap measured), the static
//!    answer at every load step scored ([`crate::score`]), the force-depth curves, and the
//!    latency over the scripted trajectory ([`crate::timing`]);
//! 4. [`method_tables`]: the tables of every configuration whose family offers some (the
//!    frame-skeleton's error budget; [`MethodFactory::tables`]).
//!
//! A panic in a method is caught and recorded as that stage's failure; the run goes on.

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;
use std::time::Instant;

use indicatif::ProgressBar;
use skelbench_method::{Method, MethodError, MethodFactory, ProbeLoad, ProbeState, Trained, TrainingCase};
use skelbench_scene::{Load, LoadKind, Reference, RenderMesh, Scene};

use crate::registry::Entry;
use crate::score::{Answer, Scorer};
use crate::suite::{
    evaluate, panic_message, probe_of, settle, summarize, write_vertices, BuildCost, Failure, ForceCurve, MapData, MethodResult,
    SceneInput, SceneResult, Settings, Summary, IO_STAGE,
};
use crate::timing::{self, time_updates};

/// The render mesh and the load cases with a usable reference of `input`, recorded in
/// `result` (a missing reference is a failure of the scene); `None` without a render mesh.
pub fn inputs<'a>(input: &'a SceneInput, result: &mut SceneResult) -> Option<(Arc<RenderMesh>, Vec<(&'a Load, &'a Reference)>)> {
    let mesh = match &input.mesh {
        Ok(m) => Arc::new(m.clone()),
        Err(e) => {
            let f = result.failure("reference", None, e.to_string());
            result.failures.push(f);
            return None;
        }
    };
    result.vertices = mesh.vertices.len();
    let mut cases = Vec::new();
    for (load, r) in input.scene.loads.iter().zip(&input.references) {
        match r {
            Ok(r) => {
                cases.push((load, r));
                result.references.insert(load.name.clone(), r.clone());
                result.reference_sha256.insert(load.name.clone(), r.sha256.clone());
                result.loads.push(load.name.clone());
            }
            Err(e) => {
                let f = result.failure("reference", Some(&load.name), e.to_string());
                result.failures.push(f);
            }
        }
    }
    Some((mesh, cases))
}

/// Trains every entry whose family trains, on the load cases whose name contains
/// `settings.train` (the others held out): by label, the trained factory or why training
/// failed. Each training's record goes into `result.calibrations`, each failure into
/// `result.failures` (stage `calibration`).
pub fn train(
    scene: &Scene,
    mesh: &RenderMesh,
    cases: &[(&Load, &Reference)],
    entries: &[Entry],
    settings: &Settings,
    bar: &ProgressBar,
    result: &mut SceneResult,
) -> BTreeMap<String, Result<Trained, String>> {
    let is_train = |name: &str| name.contains(settings.train.as_str());
    let train: Vec<TrainingCase> = cases.iter().filter(|(l, _)| is_train(&l.name)).map(|(l, r)| TrainingCase { load: l, reference: r }).collect();
    let held: Vec<String> = cases.iter().filter(|(l, _)| !is_train(&l.name)).map(|(l, _)| l.name.clone()).collect();
    let mut out = BTreeMap::new();
    for entry in entries.iter().filter(|e| e.factory.needs_training()) {
        let label = entry.label();
        bar.set_message(format!("{} calibrating {label}", scene.name));
        let trained = match catch_unwind(AssertUnwindSafe(|| entry.factory.train(scene, mesh, &entry.config, &train, &held))) {
            Ok(Ok(t)) => Ok(t),
            Ok(Err(e)) => Err(e.cause()),
            Err(p) => Err(panic_message(p)),
        };
        match &trained {
            Ok(t) => result.calibrations.push(t.record.clone()),
            Err(cause) => result.failures.push(Failure {
                scene: scene.name.clone(),
                method: label.clone(),
                stage: "calibration".into(),
                load: None,
                step: None,
                cause: cause.clone(),
            }),
        }
        out.insert(label, trained);
    }
    out
}

/// The factory of a configuration whose training failed: its build is `NotApplicable` with
/// the training's failure as cause.
pub struct Untrained<'a> {
    /// `family/config` of the configuration.
    pub label: &'a str,
    /// Why the training failed.
    pub cause: &'a str,
}

impl MethodFactory for Untrained<'_> {
    fn name(&self) -> &str {
        "untrained"
    }
    fn configurations(&self) -> Vec<String> {
        Vec::new()
    }
    fn build(&self, _: &Scene, _: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        let _ = config;
        Err(MethodError::NotApplicable { method: self.label.to_owned(), cause: format!("calibration failed: {}", self.cause) })
    }
}

/// What every configuration of one scene's run shares.
pub struct Context<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Its render mesh.
    pub mesh: &'a Arc<RenderMesh>,
    /// The load cases with a usable reference.
    pub cases: &'a [(&'a Load, &'a Reference)],
    /// The run's settings.
    pub settings: &'a Settings,
    /// The scoring against the references.
    pub scorer: &'a Scorer<'a>,
    /// The timed probe trajectory.
    pub path: &'a [ProbeState],
}

/// Builds `entry` through `factory` (the entry's own, or its trained one) and measures it:
/// accuracy at every load step, force-depth curves, latency. The method's field at the error
/// map's load step goes into `map`.
pub fn measure(cx: &Context, entry: &Entry, factory: &dyn MethodFactory, map: Option<&mut MapData>) -> MethodResult {
    let (scene, settings) = (cx.scene, cx.settings);
    let label = entry.label();
    let mut mr = MethodResult {
        label: label.clone(),
        family: entry.family(),
        config: entry.config.clone(),
        build: None,
        loads: Vec::new(),
        force_curves: Vec::new(),
        timing: None,
        failures: Vec::new(),
        summary: Summary::default(),
    };
    let failure = |stage: &str, load: Option<&str>, step: Option<usize>, cause: String| Failure {
        scene: scene.name.clone(),
        method: label.clone(),
        stage: stage.into(),
        load: load.map(str::to_owned),
        step,
        cause,
    };
    let before = timing::reset_peak();
    let t0 = Instant::now();
    let coverage = if settings.timing { skelbench_method::Coverage::Everywhere } else { skelbench_method::Coverage::LoadPoints };
    let built = catch_unwind(AssertUnwindSafe(|| factory.build_for(scene, cx.mesh, &entry.config, coverage)));
    let seconds = t0.elapsed().as_secs_f64();
    let built: Result<Box<dyn Method>, String> = match built {
        Ok(Ok(m)) => Ok(m),
        Ok(Err(e)) => Err(e.to_string()),
        Err(p) => Err(panic_message(p)),
    };
    let mut method = match built {
        Ok(m) => m,
        Err(cause) => {
            mr.failures.push(failure("build", None, None, cause));
            mr.summary.steps_total = cx.cases.iter().map(|(_, r)| r.steps.len()).sum();
            return mr;
        }
    };
    let after = timing::allocated_bytes();
    let peak = timing::peak_bytes();
    mr.build = Some(BuildCost {
        seconds,
        memory_bytes: method.memory_bytes(),
        heap_retained_bytes: before.zip(after).map(|(b, a)| a.saturating_sub(b)),
        heap_peak_bytes: before.zip(peak).map(|(b, p)| p.saturating_sub(b)),
    });
    accuracy(cx, entry, method.as_mut(), &mut mr, map);
    mr.force_curves = force_curves(cx.cases, settings.sweep_points, method.as_mut());
    latency(cx, entry, factory, method.as_mut(), &mut mr);
    drop(method);
    mr.summary = summarize(&mr, cx.cases, &cx.scorer.no_model);
    mr
}

/// The static answer at every step of every load case, in step order (a time-stepped method
/// starts each step from the rest state of the one before), scored; the fields dumped under
/// `settings.vertices_dir` when set.
fn accuracy(cx: &Context, entry: &Entry, method: &mut dyn Method, mr: &mut MethodResult, mut map: Option<&mut MapData>) {
    let label = entry.label();
    let trains = entry.factory.needs_training();
    for (load, reference) in cx.cases {
        let role = if !trains {
            "-"
        } else if load.name.contains(cx.settings.train.as_str()) {
            "train"
        } else {
            "held-out"
        };
        let answers: Vec<Answer> = (0..reference.steps.len()).map(|s| settle(method, &probe_of(load, s))).collect();
        let scored = cx.scorer.score_load(load, reference, &label, role, answers);
        mr.failures.extend(scored.failures);
        let mut lr = scored.result;
        if let Some(m) = map.as_deref_mut() {
            if let Some((_, _, _, u)) = scored.fields.iter().find(|(s, ..)| m.load == load.name && *s == m.step) {
                m.methods.push((label.clone(), u.clone()));
            }
        }
        if let Some(dir) = &cx.settings.vertices_dir {
            let rel = format!("vertices/{}/{}/{}-{}.json", cx.scene.name, load.name, entry.family(), entry.config);
            match write_vertices(dir, &rel, cx.scene, &load.name, &label, &scored.fields) {
                Ok(()) => lr.vertices_file = Some(rel),
                // skelbench's own failure, not the method's: the run stops on it.
                Err(e) => mr.failures.push(Failure {
                    scene: cx.scene.name.clone(),
                    method: label.clone(),
                    stage: IO_STAGE.into(),
                    load: Some(load.name.clone()),
                    step: None,
                    cause: e.to_string(),
                }),
            }
        }
        mr.loads.push(lr);
    }
}

/// The force-depth curve of every indentation load: `points` depths spaced logarithmically
/// from half the smallest to the largest depth, the finite forces kept.
fn force_curves(cases: &[(&Load, &Reference)], points: usize, method: &mut dyn Method) -> Vec<ForceCurve> {
    let mut out = Vec::new();
    for (load, _) in cases {
        if let LoadKind::Indent { depths } = &load.kind {
            let hi = depths.iter().copied().fold(0.0, f64::max);
            let lo = 0.5 * depths.iter().copied().fold(f64::INFINITY, f64::min);
            let n = points.max(2);
            let mut curve = Vec::new();
            for k in 0..n {
                let d = lo * (hi / lo).powf(k as f64 / (n - 1) as f64);
                let probe = ProbeState { point: load.point, load: ProbeLoad::Depth(d) };
                if let Ok((f, _)) = evaluate(method, &probe) {
                    if f.norm().is_finite() {
                        curve.push((d, f.norm()));
                    }
                }
            }
            out.push(ForceCurve { load: load.name.clone(), points: curve });
        }
    }
    out
}

/// Latency over the trajectory: a fixed number of updates (a declared prefix for slow
/// configurations), failed updates counted apart.
fn latency(cx: &Context, entry: &Entry, factory: &dyn MethodFactory, method: &mut dyn Method, mr: &mut MethodResult) {
    if !cx.settings.timing {
        return;
    }
    let prefix = factory.timed_prefix(&entry.config);
    let (n, warm) = cx.settings.trajectory.plan(prefix);
    let failure = |stage: &str, cause: String| Failure {
        scene: cx.scene.name.clone(),
        method: mr.label.clone(),
        stage: stage.into(),
        load: None,
        step: None,
        cause,
    };
    match catch_unwind(AssertUnwindSafe(|| time_updates(method, cx.path, warm, n, prefix))) {
        Ok(t) => {
            if t.failed > 0 {
                let f = failure(
                    "trajectory",
                    format!("{} of {} timed updates failed; first: {}", t.failed, t.timed, t.first_failure.clone().unwrap_or_default()),
                );
                mr.failures.push(f);
            }
            mr.timing = Some(t);
        }
        Err(p) => {
            let f = failure("trajectory", panic_message(p));
            mr.failures.push(f);
        }
    }
}

/// The tables of every entry whose family offers some ([`MethodFactory::tables`]).
pub fn method_tables(
    scene: &Scene,
    mesh: &RenderMesh,
    cases: &[(&Load, &Reference)],
    entries: &[Entry],
    bar: &ProgressBar,
    result: &mut SceneResult,
) {
    for entry in entries {
        let label = entry.label();
        bar.set_message(format!("{} tables of {label}", scene.name));
        let cause = match catch_unwind(AssertUnwindSafe(|| entry.factory.tables(scene, mesh, &entry.config, cases))) {
            Ok(Ok(tables)) => {
                result.tables.extend(tables);
                continue;
            }
            Ok(Err(e)) => e.to_string(),
            Err(p) => panic_message(p),
        };
        let f = result.failure("tables", None, cause);
        result.failures.push(f);
    }
}
