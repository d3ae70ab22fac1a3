//! The stages of one scene's run ([`crate::engine::run`]), each a function of its own:
//! 1. [`inputs`]: the render mesh and the load cases with a usable reference;
//! 2. [`train`]: the configurations that train ([`MethodFactory::needs_training`]) fitted on
//!    the training load cases (those whose name contains `Settings::train`);
//! 3. [`measure_accuracy`], per configuration and in parallel: build (precompute, timed, its
//!    heap counted on the building thread), the static answer at every load step scored
//!    ([`crate::score`]), the force-depth curves; the built method kept for
//! 4. the timed stage, [`crate::timed::time_rounds`], alone on one core; then [`finish`];
//! 5. [`method_tables`]: the tables of every configuration whose family offers some (the
//!    frame-skeleton's error budget; [`MethodFactory::tables`]).
//!
//! A panic in a method is caught ([`crate::guard`]) and recorded as that stage's failure; the
//! run goes on. Every load case, force-depth curve and the timed trajectory starts from the
//! method's rest state ([`Method::reset`]), so that no result depends on the ones before it.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

use skelbench_method::{Method, MethodError, MethodFactory, ProbeLoad, ProbeState, Trained, TrainingCase};
use skelbench_scene::{Load, LoadKind, Reference, RenderMesh, Scene};

use crate::guard::guarded_result;
use crate::input::{SceneInput, Settings};
use crate::observer::Observer;
use crate::registry::Entry;
use crate::result::{BuildCost, Failure, ForceCurve, MapData, MethodResult, Role, SceneResult, Stage, StepResult, Summary};
use crate::score::{Answer, ScoredField, ScoredLoad, Scorer};
use crate::settle::{evaluate, probe_of, settle};
use crate::summary::summarize;
use crate::timing;
use crate::vertices::{DisplacementStep, Displacements};

/// The render mesh and the load cases with a usable reference of `input`, recorded in
/// `result` (a missing reference is a failure of the scene); `None` without a render mesh.
pub fn inputs<'a>(input: &'a SceneInput, result: &mut SceneResult) -> Option<(Arc<RenderMesh>, Vec<(&'a Load, &'a Reference)>)> {
    let mesh = match &input.mesh {
        Ok(m) => Arc::new(m.clone()),
        Err(e) => {
            let f = result.failure(Stage::Reference, None, e.to_string());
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
                let f = result.failure(Stage::Reference, Some(&load.name), e.to_string());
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
    observer: &dyn Observer,
    result: &mut SceneResult,
) -> BTreeMap<String, Result<Trained, String>> {
    let is_train = |name: &str| name.contains(settings.train.as_str());
    let train: Vec<TrainingCase> = cases.iter().filter(|(l, _)| is_train(&l.name)).map(|(l, r)| TrainingCase { load: l, reference: r }).collect();
    let held: Vec<String> = cases.iter().filter(|(l, _)| !is_train(&l.name)).map(|(l, _)| l.name.clone()).collect();
    let mut out = BTreeMap::new();
    for entry in entries.iter().filter(|e| e.factory.needs_training()) {
        let label = entry.label();
        observer.working_on(&format!("{} calibrating {label}", scene.name));
        let trained = guarded_result(|| entry.factory.train(scene, mesh, &entry.config, &train, &held), |e| e.cause());
        match &trained {
            Ok(t) => result.calibrations.push(t.record.clone()),
            Err(cause) => result.failures.push(Failure::new(&scene.name, &label, Stage::Calibration, None, None, cause.clone())),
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

/// A configuration measured but not yet timed: its result so far, the built method (kept
/// for the timed stage, `None` if the build failed) and its field at the error map's step.
pub struct Measured {
    /// The result: build, accuracy, force curves (timing and summary still to come).
    pub result: MethodResult,
    /// The built method.
    pub method: Option<Box<dyn Method>>,
    /// Its timed prefix: the one its family declares, cut by its counted work
    /// ([`crate::timing::TrajectorySpec::work_prefix`]).
    pub prefix: Option<usize>,
    /// Its field at the error map's load step, if it ran it.
    pub map_field: Option<Vec<nalgebra::Vector3<f64>>>,
}

/// Builds `entry` through `factory` (the entry's own, or its trained one) and measures what
/// does not depend on the machine: accuracy at every load step and the force-depth curves;
/// the precompute's wall time and heap (counted on this thread). The method is kept for the
/// timed stage ([`crate::timed`]). Safe to run beside other configurations on other threads.
pub fn measure_accuracy(cx: &Context, entry: &Entry, factory: &dyn MethodFactory, map_load: Option<(&str, usize)>) -> Measured {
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
        outside: None,
    };
    let before = timing::reset_thread_peak();
    let t0 = Instant::now();
    let coverage = if settings.timing { skelbench_method::Coverage::Everywhere } else { skelbench_method::Coverage::LoadPoints };
    let built = guarded_result(|| factory.build_for(scene, cx.mesh, &entry.config, coverage), |e| e.to_string());
    let seconds = t0.elapsed().as_secs_f64();
    let prefix = factory.timed_prefix(&entry.config);
    let mut method = match built {
        Ok(m) => m,
        Err(cause) => {
            mr.failures.push(Failure::new(&scene.name, &label, Stage::Build, None, None, cause));
            mr.summary.steps_total = cx.cases.iter().map(|(_, r)| r.steps.len()).sum();
            return Measured { result: mr, method: None, prefix, map_field: None };
        }
    };
    let after = timing::thread_allocated_bytes();
    let peak = timing::thread_peak_bytes();
    let bytes = |d: isize| usize::try_from(d).unwrap_or(0);
    mr.build = Some(BuildCost {
        seconds,
        memory_bytes: method.memory_bytes(),
        heap_retained_bytes: before.zip(after).map(|(b, a)| bytes(a - b)),
        heap_peak_bytes: before.zip(peak).map(|(b, p)| bytes(p - b)),
        work: method.build_work(),
    });
    let map_field = accuracy(cx, entry, method.as_mut(), &mut mr, map_load);
    mr.force_curves = force_curves(cx.cases, settings.sweep_points, method.as_mut());
    let prefix = settings.trajectory.work_prefix(prefix, method.work().map(|w| w.flops));
    Measured { result: mr, method: Some(method), prefix, map_field }
}

/// The build cost of a configuration that shared the precompute of the first of its group
/// (`first`, measured as it computed it; [`skelbench_method::Method::shares_precompute`]):
/// what it costs built alone, the computation's time and heap where they exceed its own.
pub fn charge_shared(build: &mut BuildCost, first: &BuildCost) {
    build.seconds = build.seconds.max(first.seconds);
    let max = |a: Option<usize>, b: Option<usize>| match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    };
    build.heap_peak_bytes = max(build.heap_peak_bytes, first.heap_peak_bytes);
    build.heap_retained_bytes = max(build.heap_retained_bytes, first.heap_retained_bytes);
}

/// The result of a measured (and timed) configuration: its summary made, its method dropped,
/// its map field handed to `map`.
pub fn finish(cx: &Context, m: Measured, map: Option<&mut MapData>) -> MethodResult {
    let Measured { result: mut mr, method, map_field, .. } = m;
    drop(method);
    if let (Some(map), Some(u)) = (map, map_field) {
        map.methods.push((mr.label.clone(), u));
    }
    mr.summary = summarize(&mr, cx.cases, &cx.scorer.no_model);
    mr
}

/// The static answer at every step of every load case, in step order (each load case from the
/// method's rest state, [`Method::reset`]; a time-stepped method starts each later step from
/// the rest state of the one before), scored; the fields written under
/// `settings.vertices_dir` when set.
fn accuracy(cx: &Context, entry: &Entry, method: &mut dyn Method, mr: &mut MethodResult, map: Option<(&str, usize)>) -> Option<Vec<nalgebra::Vector3<f64>>> {
    let label = entry.label();
    let mut map_field = None;
    let trains = entry.factory.needs_training();
    for (load, reference) in cx.cases {
        let role = Role::of(&load.name, trains, &cx.settings.train);
        let answers = static_answers(method, load, reference.steps.len());
        let scored = cx.scorer.score_load(load, reference, &label, role, answers);
        let ScoredLoad { result: mut lr, failures, fields } = scored;
        mr.failures.extend(failures);
        if let Some((map_load, map_step)) = map {
            if let Some((_, _, _, u)) = fields.iter().find(|(s, ..)| map_load == load.name && *s == map_step) {
                map_field = Some(u.clone());
            }
        }
        if let Some(dir) = &cx.settings.vertices_dir {
            let rel = format!("vertices/{}/{}/{}-{}.json", cx.scene.name, load.name, entry.family(), entry.config);
            match displacements_of(cx, load, &label, &fields, &lr.steps).write(&dir.join(&rel)) {
                Ok(()) => lr.vertices_file = Some(rel),
                // skelbench's own failure, not the method's: the run stops on it.
                Err(e) => mr.failures.push(Failure::new(&cx.scene.name, &label, Stage::Io, Some(&load.name), None, e.to_string())),
            }
        }
        mr.loads.push(lr);
    }
    map_field
}

/// The static answer ([`settle`]) of `method` at the first `steps` steps of `load`, in step
/// order, from the method's rest state ([`Method::reset`]): what `skelbench run` scores and
/// `skelbench deform` writes, so that both give the same field.
pub fn static_answers(method: &mut dyn Method, load: &Load, steps: usize) -> Vec<Answer> {
    method.reset();
    (0..steps).map(|s| settle(method, &probe_of(load, s))).collect()
}

/// The displacement file of `label`'s scored answers on `load`: every step with a field
/// error (`fields`, as [`ScoredLoad::fields`]), with its reference force and metrics (from
/// `scored`, the steps' results).
fn displacements_of(cx: &Context, load: &Load, label: &str, fields: &[ScoredField], scored: &[StepResult]) -> Displacements {
    let steps = fields
        .iter()
        .map(|(s, _, force, u)| {
            let mut step = DisplacementStep::new(load, *s, force, u);
            let metrics = scored.iter().find(|st| st.step == *s);
            step.reference_force = metrics.map(|st| st.reference_force);
            step.metrics = metrics.cloned();
            step
        })
        .collect();
    Displacements::new(cx.scene, &cx.mesh.sha256, load, label, steps)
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
            method.reset();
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

/// The tables of every entry whose family offers some ([`MethodFactory::tables`]), made in
/// parallel over the entries, kept in entry order.
pub fn method_tables(
    scene: &Scene,
    mesh: &RenderMesh,
    cases: &[(&Load, &Reference)],
    entries: &[Entry],
    observer: &dyn Observer,
    result: &mut SceneResult,
) {
    use rayon::prelude::*;
    let made: Vec<Result<Vec<skelbench_method::MethodTable>, String>> = entries
        .par_iter()
        .map(|entry| {
            observer.working_on(&format!("{} tables of {}", scene.name, entry.label()));
            guarded_result(|| entry.factory.tables(scene, mesh, &entry.config, cases), |e| e.to_string())
        })
        .collect();
    for m in made {
        match m {
            Ok(tables) => result.tables.extend(tables),
            Err(cause) => {
                let f = result.failure(Stage::Tables, None, cause);
                result.failures.push(f);
            }
        }
    }
}
