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
use crate::load::{load_average, LoadMeter, LoadRecord};
use crate::timed;
use crate::timing;
use crate::verdict::decide_all;
use rayon::prelude::*;

/// Selects the methods of a run: `registry`'s entries filtered by `methods` and `readings`, as
/// [`Registry::entries`].
pub fn select(registry: &Registry, methods: &[String], readings: &[String]) -> Result<Vec<Entry>, SelectError> {
    registry.entries(methods, readings)
}

/// Runs `entries` on every scene of `inputs`, telling nobody how it goes.
pub fn run(inputs: &[SceneInput], entries: &[Entry], settings: &Settings) -> SuiteResult {
    run_observed(inputs, entries, settings, &Silent)
}

/// Runs `entries` on every scene of `inputs`, telling `observer` how it goes. Per scene, the
/// configurations are built and measured for accuracy in parallel (`settings.jobs` threads),
/// then timed alone ([`crate::timed`]), then the families' tables are made in parallel.
pub fn run_observed(inputs: &[SceneInput], entries: &[Entry], settings: &Settings, observer: &dyn Observer) -> SuiteResult {
    let start = Instant::now();
    let load_before = load_average();
    let total: u64 = inputs.iter().map(|i| entries.len() as u64 * if i.mesh.is_ok() { 1 } else { 0 }).sum();
    observer.started(total);
    let jobs = settings.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).thread_name(|i| format!("skelbench-{i}")).build();
    let mut meter = LoadMeter::new();
    let mut core = None;
    let costs = Costs::default();
    let scenes = match &pool {
        Ok(pool) => inputs.iter().map(|input| pool.install(|| run_scene(input, entries, settings, observer, &mut meter, &mut core, &costs))).collect(),
        // No pool (threads could not start): one thread does it all.
        Err(_) => inputs.iter().map(|input| run_scene(input, entries, settings, observer, &mut meter, &mut core, &costs)).collect(),
    };
    observer.finished();
    let load = settings.timing.then(|| {
        let mut record = LoadRecord::of(&meter, load_before, load_average());
        record.pinned_core = core;
        record.jobs = if pool.is_ok() { jobs } else { 1 };
        record
    });
    SuiteResult {
        settings: settings.clone(),
        methods: entries.iter().map(Entry::label).collect(),
        scenes,
        seconds: start.elapsed().as_secs_f64(),
        load,
    }
}

/// One scene: its inputs, the training of the families that train, every configuration
/// measured (in parallel) and timed (alone, metered by `meter`), the verdicts, the families'
/// tables.
fn run_scene(input: &SceneInput, entries: &[Entry], settings: &Settings, observer: &dyn Observer, meter: &mut LoadMeter, core: &mut Option<usize>, costs: &Costs) -> SceneResult {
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
    let map_key = map.as_ref().map(|m| (m.load.clone(), m.step));
    let path = timing::trajectory(scene, &settings.trajectory);
    // What predicting no motion scores at every step (the bar of "informative"), and the
    // scoring of every method's answers against the references.
    let scorer = Scorer::new(scene, &mesh, &cases, settings.fail_above);
    result.no_model = scorer.no_model.clone();
    result.resolution = scorer.resolution.clone();
    let context = stages::Context { scene, mesh: &mesh, cases: &cases, settings, scorer: &scorer, path: &path };
    let labels: Vec<String> = entries.iter().map(Entry::label).collect();
    let untrained: Vec<Option<stages::Untrained>> = labels
        .iter()
        .map(|label| match trained.get(label) {
            Some(Err(cause)) => Some(stages::Untrained { label: label.as_str(), cause }),
            _ => None,
        })
        .collect();
    let factory_of = |k: usize| -> &dyn MethodFactory {
        match (trained.get(&labels[k]), &untrained[k]) {
            (Some(Ok(t)), _) => t.factory.as_ref(),
            (_, Some(u)) => u,
            _ => entries[k].factory.as_ref(),
        }
    };
    // Accuracy, in parallel over the configurations: longest first (by what each took on the
    // scenes before), each thread taking the next one when it is free, so that the stage is
    // not left waiting on one long configuration started last. The results are in registry
    // order whatever the order of work; nothing measured depends on it.
    let order = costs.longest_first(&labels);
    let slots: Vec<std::sync::Mutex<Option<stages::Measured>>> = (0..entries.len()).map(|_| std::sync::Mutex::new(None)).collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let workers = rayon::current_num_threads().min(entries.len()).max(1);
    (0..workers).into_par_iter().for_each(|_| loop {
        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let Some(&k) = order.get(i) else { break };
        observer.working_on(&format!("{} {}", scene.name, labels[k]));
        let t0 = Instant::now();
        let m = stages::measure_accuracy(&context, &entries[k], factory_of(k), map_key.as_ref().map(|(l, s)| (l.as_str(), *s)));
        costs.note(&labels[k], t0.elapsed().as_secs_f64());
        *slots[k].lock().unwrap_or_else(|e| e.into_inner()) = Some(m);
        observer.measured();
    });
    let mut measured: Vec<stages::Measured> =
        slots.into_iter().map(|s| s.into_inner().unwrap_or_else(|e| e.into_inner()).expect("every configuration measured")).collect();
    // Timing, alone on one core.
    if settings.timing {
        observer.working_on(&format!("{} timing {} configurations in {} rounds", scene.name, measured.len(), settings.trajectory.rounds));
        *core = timed::time_rounds(&context, &mut measured, Some(meter)).or(*core);
    }
    for m in measured {
        result.methods.push(stages::finish(&context, m, map.as_mut()));
    }
    result.verdicts = decide_all(&result.methods, &settings.targets, &settings.budgets, &result.resolution);
    stages::method_tables(scene, &mesh, &cases, entries, observer, &mut result);
    result.map = map;
    result.mesh = Some(mesh);
    result
}

/// What each configuration's accuracy stage took on the scenes run so far (s, by label), to
/// order the next scene's work longest first. Only the order of work depends on it.
#[derive(Default)]
struct Costs {
    seconds: std::sync::Mutex<std::collections::HashMap<String, f64>>,
}

impl Costs {
    fn note(&self, label: &str, seconds: f64) {
        let mut m = self.seconds.lock().unwrap_or_else(|e| e.into_inner());
        *m.entry(label.to_owned()).or_insert(0.0) += seconds;
    }

    /// The indices of `labels`, the longest so far first; those not run yet (every one on the
    /// first scene) keep their registry order, ahead of the rest.
    fn longest_first(&self, labels: &[String]) -> Vec<usize> {
        let m = self.seconds.lock().unwrap_or_else(|e| e.into_inner());
        let mut order: Vec<usize> = (0..labels.len()).collect();
        let key = |k: &usize| m.get(&labels[*k]).copied().unwrap_or(f64::INFINITY);
        order.sort_by(|a, b| key(b).total_cmp(&key(a)));
        order
    }
}
