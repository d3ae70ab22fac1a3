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
    // not left waiting on one long configuration started last. The configurations of one
    // precompute group run one after the other on one thread, the first computing what the
    // others share. The results are in registry order whatever the order of work; nothing
    // measured depends on it.
    let tasks = precompute_groups(entries);
    let order = costs.longest_first(&tasks, &labels);
    let slots: Vec<std::sync::Mutex<Option<stages::Measured>>> = (0..entries.len()).map(|_| std::sync::Mutex::new(None)).collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let workers = rayon::current_num_threads().min(tasks.len()).max(1);
    (0..workers).into_par_iter().for_each(|_| loop {
        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let Some(task) = order.get(i).map(|&t| &tasks[t]) else { break };
        let mut computed: Option<crate::result::BuildCost> = None;
        for &k in task {
            observer.working_on(&format!("{} {}", scene.name, labels[k]));
            let t0 = Instant::now();
            let mut m = stages::measure_accuracy(&context, &entries[k], factory_of(k), map_key.as_ref().map(|(l, s)| (l.as_str(), *s)));
            costs.note(&labels[k], t0.elapsed().as_secs_f64());
            let shares = m.method.as_ref().is_some_and(|m| m.shares_precompute());
            match (m.result.build.as_mut(), &computed) {
                (Some(b), Some(first)) if shares => stages::charge_shared(b, first),
                (Some(b), None) if !shares => computed = Some(b.clone()),
                _ => {}
            }
            *slots[k].lock().unwrap_or_else(|e| e.into_inner()) = Some(m);
            observer.measured();
        }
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

    /// The indices of `tasks` (each a list of indices of `labels`), the longest so far first;
    /// those with a configuration not run yet (every one on the first scene) keep their order,
    /// ahead of the rest.
    fn longest_first(&self, tasks: &[Vec<usize>], labels: &[String]) -> Vec<usize> {
        let m = self.seconds.lock().unwrap_or_else(|e| e.into_inner());
        let key = |t: &usize| tasks[*t].iter().map(|&k| m.get(&labels[k]).copied().unwrap_or(f64::INFINITY)).sum::<f64>();
        let mut order: Vec<usize> = (0..tasks.len()).collect();
        order.sort_by(|a, b| key(b).total_cmp(&key(a)));
        order
    }
}

/// The configurations of `entries` as units of work: each precompute group
/// ([`MethodFactory::precompute_group`]) of a family one unit, in registry order (at the place
/// of its first member), every other configuration one on its own.
fn precompute_groups(entries: &[Entry]) -> Vec<Vec<usize>> {
    let mut tasks: Vec<Vec<usize>> = Vec::new();
    let mut by_group: std::collections::HashMap<(String, String), usize> = std::collections::HashMap::new();
    for (k, e) in entries.iter().enumerate() {
        match e.factory.precompute_group(&e.config) {
            Some(g) => {
                let t = *by_group.entry((e.family(), g)).or_insert_with(|| {
                    tasks.push(Vec::new());
                    tasks.len() - 1
                });
                tasks[t].push(k);
            }
            None => tasks.push(vec![k]),
        }
    }
    tasks
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::result::BuildCost;

    /// A configuration that shares its group's precompute is charged what it costs alone: the
    /// first's measured time and heap where they exceed its own, its own memory and work.
    #[test]
    fn a_shared_build_is_charged_the_computation() {
        let first = BuildCost { seconds: 2.5, memory_bytes: 100, heap_retained_bytes: Some(80), heap_peak_bytes: Some(120), work: None };
        let mut shared = BuildCost { seconds: 0.01, memory_bytes: 101, heap_retained_bytes: Some(5), heap_peak_bytes: None, work: None };
        stages::charge_shared(&mut shared, &first);
        assert_eq!((shared.seconds, shared.memory_bytes, shared.heap_retained_bytes, shared.heap_peak_bytes), (2.5, 101, Some(80), Some(120)));
    }

    /// The units of work: the costliest so far first, those not yet run ahead in their order.
    #[test]
    fn longest_first_puts_unknown_then_costly_work_first() {
        let labels: Vec<String> = ["a", "b", "c", "d"].map(String::from).to_vec();
        let costs = Costs::default();
        let tasks = vec![vec![0], vec![1, 2], vec![3]];
        assert_eq!(costs.longest_first(&tasks, &labels), vec![0, 1, 2]);
        costs.note("a", 1.0);
        costs.note("b", 0.5);
        costs.note("c", 0.75);
        assert_eq!(costs.longest_first(&tasks, &labels), vec![2, 1, 0], "d unknown first, then b + c (1.25) before a (1.0)");
    }
}
