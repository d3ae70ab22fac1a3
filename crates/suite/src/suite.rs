//! The run: for every scene, load case and method configuration, the metrics of
//! `reports/README.md` ("Metrics") against the reference, the precompute cost, and the latency
//! over a scripted trajectory.
//! Every failure is recorded with its cause; none is dropped.

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use skelbench_method::{Method, MethodFactory, ProbeLoad, ProbeState};
use skelbench_scene::files::WriteError;
use skelbench_scene::{Load, LoadKind, Reference, ReferenceError, RenderMesh, RenderMeshError, Scene, SceneFiles};

use skelbench_method::Training;
use skelbench_method::MethodTable;
use skelbench_metrics::{self as metrics, AnchorError, FieldError, Latency};

use crate::score::Scorer;
pub use crate::verdict::{decide, decide_all, rank_by_cost, Budgets, CostKey, Targets, Use, Verdict, TIMING_TIE};
use skelbench_metrics::resolution::StepResolution;
use crate::stages;
use crate::registry::{Entry, Registry, SelectError};
use crate::timing::{self, Timing, TrajectorySpec};

/// One scene as read for the run: the scene, its render mesh and each load's reference, or why
/// not.
pub struct SceneInput {
    /// The scene.
    pub scene: Scene,
    /// Where its files are.
    pub files: SceneFiles,
    /// Its render mesh.
    pub mesh: Result<RenderMesh, RenderMeshError>,
    /// Per load case, in scene order (empty when the mesh is missing).
    pub references: Vec<Result<Reference, ReferenceError>>,
}

impl SceneInput {
    /// Reads the render mesh and references of `scene` read from `path`.
    pub fn read(scene: Scene, path: &Path) -> SceneInput {
        let files = SceneFiles::new(path, &scene.name);
        let mesh = RenderMesh::read_for(&scene, &files);
        let references = match &mesh {
            Ok(m) => scene.loads.iter().map(|l| Reference::read_for(&scene, &files, &l.name, m)).collect(),
            Err(_) => Vec::new(),
        };
        SceneInput { scene, files, mesh, references }
    }
}

/// What a run does besides the defaults.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Settings {
    /// The latency trajectory.
    pub trajectory: TrajectorySpec,
    /// The targets of the verdicts ([`Targets`]).
    pub targets: Targets,
    /// The p99.9 update budget of each use ([`Budgets`]).
    pub budgets: Budgets,
    /// Relative L2 field error above which a step is recorded as a failure (1 = an error as
    /// large as the reference field itself, which is what predicting no motion scores).
    pub fail_above: f64,
    /// A load case is in the calibration's training set when its name contains this text.
    pub train: String,
    /// Load case shown in the error maps (default: each scene's last load case).
    pub map_load: Option<String>,
    /// Depths of the force-depth sweep per indent load and method.
    pub sweep_points: usize,
    /// Time the updates over the trajectory (`false`: accuracy only, as `skelbench sweep`
    /// does for sweeps that are not about cost).
    pub timing: bool,
    /// Where per-vertex displacements are written (`DIR/SCENE/LOAD/FAMILY-CONFIG.json`), if
    /// anywhere.
    #[serde(skip)]
    pub vertices_dir: Option<PathBuf>,
    /// Show a progress bar on a terminal.
    #[serde(skip)]
    pub progress: bool,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            trajectory: TrajectorySpec::default(),
            targets: Targets::default(),
            budgets: Budgets::default(),
            fail_above: 1.0,
            train: "center".into(),
            map_load: None,
            sweep_points: 12,
            timing: true,
            vertices_dir: None,
            progress: true,
        }
    }
}

/// A recorded failure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// The scene.
    pub scene: String,
    /// `family/config`.
    pub method: String,
    /// `build`, `update`, `accuracy`, `trajectory`, `calibration` or `reference`.
    pub stage: String,
    /// The load case, if any.
    pub load: Option<String>,
    /// The step, if any.
    pub step: Option<usize>,
    /// Why.
    pub cause: String,
}

/// One load step of one method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepResult {
    /// Step index (0 for a force load).
    pub step: usize,
    /// Depth (m) of an indent step.
    pub depth: Option<f64>,
    /// Field error; `None` if the update failed.
    pub field: Option<FieldError>,
    /// The anchor error `max_k |u_M(k) - u_R(k)| / max_v |u_R(v)|`.
    pub anchor_error: Option<f64>,
    /// The per-anchor table.
    pub anchors: Vec<AnchorError>,
    /// The method's force (N).
    pub force: Option<[f64; 3]>,
    /// The reference force (N).
    pub reference_force: [f64; 3],
    /// `|F_M - F_R| / |F_R|` (indent steps only).
    pub force_error: Option<f64>,
    /// Secant stiffness error over the depth interval ending at this step (indent steps only,
    /// see [`metrics::stiffness_errors`]).
    pub stiffness_error: Option<f64>,
    /// The metrics on which this step is no better than predicting no motion (the method's
    /// value at least the "no model" value of [`NoModel`]).
    pub uninformative: Vec<String>,
    /// Inverted surface triangles of the deformed render mesh.
    pub inverted_triangles: usize,
    /// For a time-stepped method, the ticks it took to come to rest with the probe held at
    /// this step ([`settle`]), starting from the rest state of the step before.
    pub settle_ticks: Option<usize>,
    /// Why the step failed, if it did.
    pub failure: Option<String>,
}

/// One load case of one method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadResult {
    /// Load name.
    pub load: String,
    /// `force` or `indent`.
    pub kind: String,
    /// `train` or `held-out` for calibrated methods, else `-`.
    pub role: String,
    /// Steps.
    pub steps: Vec<StepResult>,
    /// File of the per-vertex displacements, relative to the report folder.
    pub vertices_file: Option<String>,
}

/// A force-depth sweep of one indent load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceCurve {
    /// Load name.
    pub load: String,
    /// `(depth m, |F| N)`.
    pub points: Vec<(f64, f64)>,
}

/// The cost of the precompute.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BuildCost {
    /// Wall time of `build` (s).
    pub seconds: f64,
    /// What the method reports holding (bytes).
    pub memory_bytes: usize,
    /// Heap bytes still allocated after `build` (counting allocator; `None` if not installed).
    pub heap_retained_bytes: Option<usize>,
    /// Peak heap bytes during `build` above the level before it.
    pub heap_peak_bytes: Option<usize>,
}

/// One method configuration on one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodResult {
    /// `family/config`.
    pub label: String,
    /// Family.
    pub family: String,
    /// Configuration.
    pub config: String,
    /// Precompute; `None` if the build failed.
    pub build: Option<BuildCost>,
    /// Accuracy per load case.
    pub loads: Vec<LoadResult>,
    /// Force-depth sweeps of the indent loads.
    pub force_curves: Vec<ForceCurve>,
    /// Latency over the trajectory.
    pub timing: Option<Timing>,
    /// Every failure of this method on this scene.
    pub failures: Vec<Failure>,
    /// Means and maxima over the steps.
    pub summary: Summary,
}

/// Per (scene, method): the figures of the headline table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Summary {
    /// Steps with an accuracy figure.
    pub steps_evaluated: usize,
    /// Steps with a reference.
    pub steps_total: usize,
    /// Mean over the evaluated steps of the relative L2 field error.
    pub rel_l2_mean: Option<f64>,
    /// Largest relative L2 field error over the evaluated steps.
    pub rel_l2_worst: Option<f64>,
    /// Mean dent relative L2 error.
    pub dent_rel_l2_mean: Option<f64>,
    /// Largest dent relative L2 error.
    pub dent_rel_l2_worst: Option<f64>,
    /// Mean far-field error (over the whole field's norm).
    pub far_rel_l2_mean: Option<f64>,
    /// Mean max error over the peak.
    pub max_error_mean: Option<f64>,
    /// Mean contact-point error.
    pub contact_error_mean: Option<f64>,
    /// Mean anchor error.
    pub anchor_mean: Option<f64>,
    /// Mean force error over the indent steps.
    pub force_error_mean: Option<f64>,
    /// Largest force error over the indent steps.
    pub force_error_worst: Option<f64>,
    /// Mean secant stiffness error over the indent steps.
    pub stiffness_error_mean: Option<f64>,
    /// Largest secant stiffness error.
    pub stiffness_error_worst: Option<f64>,
    /// Mean of the first version's metric, vertex RMS over the peak (secondary).
    pub rms_over_peak_mean: Option<f64>,
    /// Median update latency (s) over the successful timed updates.
    pub median_update: Option<f64>,
    /// 99.9th percentile update latency (s): the haptic budget is judged on it.
    pub p999_update: Option<f64>,
    /// Mean relative L2 error over the held-out loads (calibrated methods).
    pub held_out_rel_l2: Option<f64>,
    /// Mean force error over the held-out loads' steps.
    pub held_out_force_error: Option<f64>,
    /// The summary metrics (names as in `summary.csv`) on which the method's mean is no
    /// smaller than predicting no motion over the same steps.
    pub uninformative: Vec<String>,
}

/// What predicting no motion (and no force) scores at one load step: the "no model" line of
/// every chart and the bar every method must pass to count as informative.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoModel {
    /// Load name.
    pub load: String,
    /// Step.
    pub step: usize,
    /// Depth (m) of an indent step.
    pub depth: Option<f64>,
    /// The field error of the zero field (1 on every relative metric, the far field's share on
    /// `far_rel_l2`).
    pub field: FieldError,
    /// Its anchor error, `max_k |u_R(k)| / max_v |u_R(v)|`.
    pub anchor_error: f64,
    /// Its force error (1) at an indent step.
    pub force_error: Option<f64>,
    /// Its stiffness error (1) at an indent step.
    pub stiffness_error: Option<f64>,
}

/// The data of one error map: the load step and each method's field.
#[derive(Debug, Clone, PartialEq)]
pub struct MapData {
    /// Load name.
    pub load: String,
    /// Step.
    pub step: usize,
    /// Reference displacement (m).
    pub reference: Vec<Vector3<f64>>,
    /// `(label, displacement)` of every method that ran it.
    pub methods: Vec<(String, Vec<Vector3<f64>>)>,
}

/// One scene's results.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SceneResult {
    /// Scene name.
    pub scene: String,
    /// The scene file.
    pub path: String,
    /// Render vertices.
    pub vertices: usize,
    /// Holes.
    pub holes: usize,
    /// Load cases with a usable reference.
    pub loads: Vec<String>,
    /// SHA-256 of each load case's reference file (by load name): a comparison of two reports
    /// does not judge accuracy changes on load cases whose reference changed.
    pub reference_sha256: BTreeMap<String, String>,
    /// Per method configuration.
    pub methods: Vec<MethodResult>,
    /// What the configurations that train ([`MethodFactory::train`], the calibrated
    /// frame-skeleton) fitted on this scene.
    pub calibrations: Vec<Training>,
    /// The verdicts, one per use ([`Use::ALL`] order).
    pub verdicts: Vec<Verdict>,
    /// What predicting no motion scores at each load step.
    pub no_model: Vec<NoModel>,
    /// The reference's resolution of each metric at each load step.
    pub resolution: Vec<StepResolution>,
    /// The tables the configurations' families add to the report ([`MethodFactory::tables`]:
    /// the frame-skeleton's error budget).
    pub tables: Vec<MethodTable>,
    /// Failures not tied to a method (missing mesh or reference).
    pub failures: Vec<Failure>,
    /// Error-map data (not serialized).
    #[serde(skip)]
    pub map: Option<MapData>,
    /// Render mesh (not serialized).
    #[serde(skip)]
    pub mesh: Option<Arc<RenderMesh>>,
    /// Reference per load name (not serialized).
    #[serde(skip)]
    pub references: BTreeMap<String, Reference>,
}

impl SceneResult {
    /// The result of `scene` before anything ran.
    pub fn empty(scene: &Scene, targets: &Targets, budgets: &Budgets) -> SceneResult {
        SceneResult {
            scene: scene.name.clone(),
            path: scene.path.display().to_string(),
            vertices: 0,
            holes: scene.solid.holes.len(),
            loads: Vec::new(),
            reference_sha256: BTreeMap::new(),
            methods: Vec::new(),
            calibrations: Vec::new(),
            verdicts: decide_all(&[], targets, budgets, &[]),
            no_model: Vec::new(),
            resolution: Vec::new(),
            tables: Vec::new(),
            failures: Vec::new(),
            map: None,
            mesh: None,
            references: BTreeMap::new(),
        }
    }

    /// A failure of this scene not tied to a method.
    pub fn failure(&self, stage: &str, load: Option<&str>, cause: String) -> Failure {
        Failure { scene: self.scene.clone(), method: "-".into(), stage: stage.into(), load: load.map(str::to_owned), step: None, cause }
    }
}

/// The whole run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SuiteResult {
    /// Settings used.
    pub settings: Settings,
    /// Method labels in run order.
    pub methods: Vec<String>,
    /// Per scene.
    pub scenes: Vec<SceneResult>,
    /// Wall time of the run (s).
    pub seconds: f64,
}

impl SuiteResult {
    /// Every failure of the run.
    pub fn failures(&self) -> Vec<&Failure> {
        self.scenes
            .iter()
            .flat_map(|s| s.failures.iter().chain(s.methods.iter().flat_map(|m| m.failures.iter())))
            .collect()
    }
}

pub(crate) fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        format!("panicked: {s}")
    } else if let Some(s) = p.downcast_ref::<String>() {
        format!("panicked: {s}")
    } else {
        "panicked".into()
    }
}

/// The probe state of step `step` of `load`.
pub fn probe_of(load: &Load, step: usize) -> ProbeState {
    match &load.kind {
        LoadKind::Force { force } => ProbeState { point: load.point, load: ProbeLoad::Force(*force) },
        LoadKind::Indent { depths } => ProbeState { point: load.point, load: ProbeLoad::Depth(depths[step]) },
    }
}

/// A time-stepped method is at rest when one tick changes no render vertex by more than this
/// fraction of the largest displacement, and the force by no more than this fraction of its
/// magnitude (see [`settle`]).
pub const SETTLE_TOLERANCE: f64 = 1e-6;

/// Ticks a time-stepped method may take to come to rest at one load step (20 s of simulated
/// time at 1 kHz) before the step is recorded as a failure.
pub const SETTLE_MAX_TICKS: usize = 20_000;

/// One update with panics caught; the displacements copied out.
fn update_once(method: &mut dyn Method, probe: &ProbeState) -> Result<(Vector3<f64>, Vec<Vector3<f64>>), String> {
    match catch_unwind(AssertUnwindSafe(|| method.update(probe).map(|r| (r.force, r.displacements.to_vec())))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(e.to_string()),
        Err(p) => Err(panic_message(p)),
    }
}

/// The static answer of `method` at `probe`: for a static method one update; for a time-stepped
/// one ([`Method::time_step`] is `Some`), updates with the probe held still until it is at rest,
/// i.e. until one tick changes no render vertex by more than [`SETTLE_TOLERANCE`] times the
/// largest displacement and the force by no more than that fraction of its magnitude, at most
/// [`SETTLE_MAX_TICKS`] ticks. Returns the force (N), the displacements (m) and, for a
/// time-stepped method, the ticks taken (the last tick included).
pub fn settle(method: &mut dyn Method, probe: &ProbeState) -> Result<(Vector3<f64>, Vec<Vector3<f64>>, Option<usize>), String> {
    let (mut force, mut u) = update_once(method, probe)?;
    if method.time_step().is_none() {
        return Ok((force, u, None));
    }
    let mut last_change = f64::INFINITY;
    for tick in 2..=SETTLE_MAX_TICKS {
        let (f, v) = update_once(method, probe)?;
        if !metrics::all_finite(&v) || !f.iter().all(|x| x.is_finite()) {
            return Err(format!("non-finite output after {tick} ticks with the probe held"));
        }
        let du = u.iter().zip(&v).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
        let peak = metrics::peak(&v);
        let df = (f - force).norm();
        (force, u) = (f, v);
        last_change = if peak > 0.0 { du / peak } else if du == 0.0 { 0.0 } else { f64::INFINITY };
        if last_change <= SETTLE_TOLERANCE && df <= SETTLE_TOLERANCE * force.norm() {
            return Ok((force, u, Some(tick)));
        }
    }
    Err(format!(
        "not at rest after {SETTLE_MAX_TICKS} ticks with the probe held (last tick changed the field by {last_change:.2e} of its peak)"
    ))
}

/// The static answer of `method` at `probe` ([`settle`]) without the tick count.
pub fn evaluate(method: &mut dyn Method, probe: &ProbeState) -> Result<(Vector3<f64>, Vec<Vector3<f64>>), String> {
    settle(method, probe).map(|(f, u, _)| (f, u))
}

fn mean(xs: impl Iterator<Item = f64>) -> Option<f64> {
    let (s, n) = xs.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    (n > 0).then(|| s / n as f64)
}

/// Selects the methods of a run: `registry`'s entries filtered by `methods` and `readings`, as
/// [`Registry::entries`].
pub fn select(registry: &Registry, methods: &[String], readings: &[String]) -> Result<Vec<Entry>, SelectError> {
    registry.entries(methods, readings)
}

/// Runs `entries` on every scene of `inputs`.
pub fn run(inputs: &[SceneInput], entries: &[Entry], settings: &Settings) -> SuiteResult {
    let start = Instant::now();
    let total: u64 = inputs.iter().map(|i| entries.len() as u64 * if i.mesh.is_ok() { 1 } else { 0 }).sum();
    let bar = if settings.progress {
        ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    let mut scenes = Vec::new();
    for input in inputs {
        scenes.push(run_scene(input, entries, settings, &bar));
    }
    bar.finish_and_clear();
    SuiteResult {
        settings: settings.clone(),
        methods: entries.iter().map(Entry::label).collect(),
        scenes,
        seconds: start.elapsed().as_secs_f64(),
    }
}

fn run_scene(input: &SceneInput, entries: &[Entry], settings: &Settings, bar: &ProgressBar) -> SceneResult {
    let scene = &input.scene;
    let mut result = SceneResult::empty(scene, &settings.targets, &settings.budgets);
    let Some((mesh, cases)) = stages::inputs(input, &mut result) else {
        return result;
    };
    let trained = stages::train(scene, &mesh, &cases, entries, settings, bar, &mut result);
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
        bar.set_message(format!("{} {}", scene.name, entry.label()));
        let label = entry.label();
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
        bar.inc(1);
    }
    result.verdicts = decide_all(&result.methods, &settings.targets, &settings.budgets, &result.resolution);
    stages::method_tables(scene, &mesh, &cases, entries, bar, &mut result);
    result.map = map;
    result.mesh = Some(mesh);
    result
}

/// The means, maxima and "uninformative" flags of `mr` over its steps, against the no-model
/// values `no_model` of the same steps; `cases` gives the steps with a reference.
pub fn summarize(mr: &MethodResult, cases: &[(&Load, &Reference)], no_model: &[NoModel]) -> Summary {
    let steps: Vec<(&LoadResult, &StepResult)> = mr.loads.iter().flat_map(|l| l.steps.iter().map(move |s| (l, s))).collect();
    let fields: Vec<(&LoadResult, &StepResult, FieldError)> = steps.iter().filter_map(|(l, s)| s.field.map(|f| (*l, *s, f))).collect();
    let held: Vec<&StepResult> = mr.loads.iter().filter(|l| l.role == "held-out").flat_map(|l| l.steps.iter()).collect();
    let worst = |xs: Vec<f64>| xs.into_iter().reduce(f64::max);
    let zero_of = |l: &LoadResult, s: &StepResult| no_model.iter().find(|z| z.load == l.load && z.step == s.step);
    // Each summary metric: (name, the method's values, the no-model values over the same steps).
    type Getter = fn(&StepResult, &FieldError) -> Option<f64>;
    type ZeroGetter = fn(&NoModel) -> Option<f64>;
    let specs: [(&str, Getter, ZeroGetter); 8] = [
        ("rel_l2", |_, f| Some(f.rel_l2), |z| Some(z.field.rel_l2)),
        ("dent_rel_l2", |_, f| Some(f.dent_rel_l2), |z| Some(z.field.dent_rel_l2)),
        ("far_rel_l2", |_, f| Some(f.far_rel_l2), |z| Some(z.field.far_rel_l2)),
        ("max_error", |_, f| Some(f.max), |z| Some(z.field.max)),
        ("contact_error", |_, f| f.contact, |z| z.field.contact),
        ("anchor_error", |s, _| s.anchor_error, |z| Some(z.anchor_error)),
        ("force_error", |s, _| s.force_error, |z| z.force_error),
        ("stiffness_error", |s, _| s.stiffness_error, |z| z.stiffness_error),
    ];
    let mut means = BTreeMap::new();
    let mut uninformative = Vec::new();
    for (name, get, zget) in specs {
        let pairs: Vec<(f64, Option<f64>)> =
            fields.iter().filter_map(|(l, s, f)| get(s, f).map(|v| (v, zero_of(l, s).and_then(zget)))).collect();
        let m = mean(pairs.iter().map(|p| p.0));
        let zm = if pairs.iter().all(|p| p.1.is_some()) { mean(pairs.iter().filter_map(|p| p.1)) } else { None };
        if let (Some(m), Some(z)) = (m, zm) {
            if !(m < z * (1.0 - 1e-12)) {
                uninformative.push(format!("{name}_mean"));
            }
        }
        means.insert(name, (m, worst(pairs.iter().map(|p| p.0).collect())));
    }
    let latency = mr.timing.as_ref().and_then(|t| t.latency);
    Summary {
        steps_evaluated: fields.len(),
        steps_total: cases.iter().map(|(_, r)| r.steps.len()).sum(),
        rel_l2_mean: means["rel_l2"].0,
        rel_l2_worst: means["rel_l2"].1,
        dent_rel_l2_mean: means["dent_rel_l2"].0,
        dent_rel_l2_worst: means["dent_rel_l2"].1,
        far_rel_l2_mean: means["far_rel_l2"].0,
        max_error_mean: means["max_error"].0,
        contact_error_mean: means["contact_error"].0,
        anchor_mean: means["anchor_error"].0,
        force_error_mean: means["force_error"].0,
        force_error_worst: means["force_error"].1,
        stiffness_error_mean: means["stiffness_error"].0,
        stiffness_error_worst: means["stiffness_error"].1,
        rms_over_peak_mean: mean(fields.iter().map(|(_, _, f)| f.rms_over_peak)),
        median_update: latency.map(|l| l.median),
        p999_update: latency.map(|l| l.p999),
        held_out_rel_l2: mean(held.iter().filter_map(|s| s.field.map(|v| v.rel_l2))),
        held_out_force_error: mean(held.iter().filter_map(|s| s.force_error)),
        uninformative,
    }
}

/// The stage of a [`Failure`] that is skelbench's own, not a method's: a vertices file that
/// could not be written (its cause is the [`WriteError`] line, naming the file and the
/// system's reason). `skelbench run` stops on it with exit 4 and writes no report.
pub const IO_STAGE: &str = "io";

/// The per-vertex output of one (scene, load, method): format `skelbench-displacements`,
/// version 1: `{"format", "version", "scene", "load", "method", "steps": [{"step", "depth",
/// "force": [fx, fy, fz], "displacement": [[ux, uy, uz], ...]}]}`, SI units, render-mesh order.
/// Written through a temporary file: a failed write leaves no truncated file.
pub(crate) fn write_vertices(
    dir: &Path,
    rel: &str,
    scene: &Scene,
    load: &str,
    label: &str,
    steps: &[(usize, Option<f64>, Vector3<f64>, Vec<Vector3<f64>>)],
) -> Result<(), WriteError> {
    let path = dir.join(rel);
    let json = serde_json::json!({
        "format": "skelbench-displacements",
        "version": 1,
        "scene": scene.name,
        "load": load,
        "method": label,
        "steps": steps.iter().map(|(s, d, f, u)| serde_json::json!({
            "step": s,
            "depth": d,
            "force": [f.x, f.y, f.z],
            "displacement": u.iter().map(|x| [x.x, x.y, x.z]).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    });
    let bytes = serde_json::to_vec(&json).map_err(|e| WriteError::new(&path, e))?;
    skelbench_scene::files::write_atomic(&path, &bytes)
}

/// Latency statistics for a summary line (re-exported for the report).
pub fn latency_of(m: &MethodResult) -> Option<&Latency> {
    m.timing.as_ref().and_then(|t| t.latency.as_ref())
}

#[cfg(test)]
mod tests {
    use super::*;
    use skelbench_method::{MethodError, Response};

    /// A first-order system relaxing to `target` by the factor `rate` per tick (or a static
    /// method answering `target` at once when `step` is `None`); `oscillate` flips the sign of
    /// the remaining error every tick so that it never comes to rest.
    struct Relax {
        u: Vec<Vector3<f64>>,
        target: f64,
        rate: f64,
        step: Option<f64>,
        calls: usize,
    }

    impl Method for Relax {
        fn update(&mut self, _probe: &ProbeState) -> Result<Response<'_>, MethodError> {
            self.calls += 1;
            let (target, rate) = (self.target, self.rate);
            for u in &mut self.u {
                u.z = if self.step.is_some() { target + rate * (u.z - target) } else { target };
            }
            Ok(Response { force: Vector3::new(0.0, 0.0, -self.u[0].z), depth: 0.0, displacements: &self.u })
        }
        fn memory_bytes(&self) -> usize {
            0
        }
        fn time_step(&self) -> Option<f64> {
            self.step
        }
    }

    fn probe() -> ProbeState {
        ProbeState { point: nalgebra::Point2::new(0.0, 0.0), load: ProbeLoad::Depth(1e-3) }
    }

    #[test]
    fn a_static_method_is_updated_once() {
        let mut m = Relax { u: vec![Vector3::zeros(); 3], target: -1.0, rate: 0.5, step: None, calls: 0 };
        let (_, u, ticks) = settle(&mut m, &probe()).unwrap();
        assert_eq!((m.calls, ticks), (1, None));
        assert_eq!(u[0].z, -1.0);
    }

    #[test]
    fn a_time_stepped_method_is_held_until_a_tick_changes_it_by_the_tolerance() {
        // Error after k ticks: r^k; the change of tick k is (1 - r) r^(k-1) of the target.
        let rate: f64 = 0.5;
        let mut m = Relax { u: vec![Vector3::zeros(); 3], target: -1.0, rate, step: Some(1e-3), calls: 0 };
        let (_, u, ticks) = settle(&mut m, &probe()).unwrap();
        let ticks = ticks.unwrap();
        // The first k with (1 - r) r^(k-1) / |u_k| <= tol.
        let expected = (1..).find(|&k: &i32| (1.0 - rate) * rate.powi(k - 1) / (1.0 - rate.powi(k)) <= SETTLE_TOLERANCE).unwrap();
        println!("rate {rate}: at rest after {ticks} ticks (expected {expected}), remaining error {:.1e}", (u[0].z + 1.0).abs());
        assert_eq!(ticks as i32, expected);
        assert_eq!(m.calls, ticks);
        assert!((u[0].z + 1.0).abs() <= 2.0 * SETTLE_TOLERANCE);
    }

    #[test]
    fn a_method_that_never_comes_to_rest_is_a_failure() {
        let mut m = Relax { u: vec![Vector3::new(0.0, 0.0, 1.0); 3], target: 0.5, rate: -1.0, step: Some(1e-3), calls: 0 };
        let err = settle(&mut m, &probe()).unwrap_err();
        println!("{err}");
        assert!(err.contains("not at rest after 20000 ticks"), "{err}");
        assert_eq!(m.calls, SETTLE_MAX_TICKS);
    }
}
