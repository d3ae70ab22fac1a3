//! The result types of a run, serialized into `results.json` (and read back by the report
//! and the regression tools): per scene ([`SceneResult`]), per method configuration
//! ([`MethodResult`]), per load case ([`LoadResult`]) and load step ([`StepResult`]), the
//! failures ([`Failure`], each at a [`Stage`]), the summaries ([`Summary`]) and what
//! predicting no motion scores ([`NoModel`]). The names matched by value (stages, roles, the
//! metrics flagged uninformative) are the enums [`Stage`], [`Role`] and [`StepMetric`], written as
//! the same strings as ever.

use std::collections::BTreeMap;
use std::sync::Arc;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use skelbench_method::{MethodTable, Training};
use skelbench_metrics::resolution::StepResolution;
use skelbench_metrics::{AnchorError, FieldError, Latency};
use skelbench_scene::{Reference, RenderMesh, Scene};

use crate::input::Settings;
use crate::timing::Timing;
use crate::verdict::{decide_all, Budgets, Targets, Verdict};

/// Where a [`Failure`] happened; written as its [`Stage::name`] in `results.json` and
/// `failures.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// A scene's render mesh or a load case's reference could not be used.
    Reference,
    /// The training of a family that trains failed.
    Calibration,
    /// The method's build (precompute) failed or panicked.
    Build,
    /// An update failed, panicked, or a time-stepped method did not come to rest.
    Update,
    /// An answer was refused or scored above the failure threshold: non-finite output, a wrong
    /// vertex count, inverted triangles, an error above `fail_above`.
    Accuracy,
    /// Timed updates over the trajectory failed or panicked.
    Trajectory,
    /// A family's report tables ([`skelbench_method::MethodFactory::tables`]) failed.
    Tables,
    /// skelbench's own failure, not a method's: a vertices file that could not be written
    /// (its cause is the [`skelbench_scene::files::WriteError`] line, naming the file and the
    /// system's reason). `skelbench run` stops on it with exit 4 and writes no report.
    Io,
}

impl Stage {
    /// The stage's name as written in `results.json` and `failures.csv`.
    pub const fn name(self) -> &'static str {
        match self {
            Stage::Reference => "reference",
            Stage::Calibration => "calibration",
            Stage::Build => "build",
            Stage::Update => "update",
            Stage::Accuracy => "accuracy",
            Stage::Trajectory => "trajectory",
            Stage::Tables => "tables",
            Stage::Io => "io",
        }
    }
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}


/// The stage of a [`Failure`] that is skelbench's own ([`Stage::Io`]), by name.
pub const IO_STAGE: &str = Stage::Io.name();

/// The role of a load case for a configuration: in the training set of a family that trains,
/// held out from it, or neither (a family that does not train); written as [`Role::name`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Role {
    /// A training load case of a family that trains.
    #[serde(rename = "train")]
    Train,
    /// A load case held out from the training of a family that trains.
    #[serde(rename = "held-out")]
    HeldOut,
    /// A load case of a family that does not train.
    #[serde(rename = "-")]
    None,
}

impl Role {
    /// The role's name as written in `results.json` and `metrics.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Role::Train => "train",
            Role::HeldOut => "held-out",
            Role::None => "-",
        }
    }

    /// The role of load case `load` for a family that trains (`trains`) on the load cases
    /// whose name contains `train`.
    pub fn of(load: &str, trains: bool, train: &str) -> Role {
        if !trains {
            Role::None
        } else if load.contains(train) {
            Role::Train
        } else {
            Role::HeldOut
        }
    }
}


/// A metric scored at every load step, by its column in `metrics.csv`: the names a step's
/// and a summary's "uninformative" flags hold (a summary's with [`StepMetric::mean_flag`]'s
/// `_mean` suffix).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepMetric {
    /// Relative L2 field error.
    RelL2,
    /// The dent's relative L2 error.
    DentRelL2,
    /// Far-field error.
    FarRelL2,
    /// Max error over the peak.
    MaxError,
    /// Contact-point error.
    ContactError,
    /// Anchor error.
    AnchorError,
    /// Force error (indent steps).
    ForceError,
    /// Secant stiffness error (indent steps).
    StiffnessError,
}

impl StepMetric {
    /// Every metric flagged, in `metrics.csv` order.
    pub const ALL: [StepMetric; 8] = [
        StepMetric::RelL2,
        StepMetric::DentRelL2,
        StepMetric::FarRelL2,
        StepMetric::MaxError,
        StepMetric::ContactError,
        StepMetric::AnchorError,
        StepMetric::ForceError,
        StepMetric::StiffnessError,
    ];

    /// The column in `metrics.csv`, the name of a step's flag.
    pub fn column(self) -> &'static str {
        match self {
            StepMetric::RelL2 => "rel_l2",
            StepMetric::DentRelL2 => "dent_rel_l2",
            StepMetric::FarRelL2 => "far_rel_l2",
            StepMetric::MaxError => "max_error",
            StepMetric::ContactError => "contact_error",
            StepMetric::AnchorError => "anchor_error",
            StepMetric::ForceError => "force_error",
            StepMetric::StiffnessError => "stiffness_error",
        }
    }

    /// The name of a summary's flag: the mean's column in `summary.csv` (`rel_l2_mean`).
    pub fn mean_flag(self) -> String {
        format!("{}_mean", self.column())
    }
}

/// A recorded failure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// The scene.
    pub scene: String,
    /// `family/config`, `-` for a failure of the scene itself.
    pub method: String,
    /// The [`Stage`]'s name.
    pub stage: Stage,
    /// The load case, if any.
    pub load: Option<String>,
    /// The step, if any.
    pub step: Option<usize>,
    /// Why.
    pub cause: String,
}

impl Failure {
    /// A failure of `method` on `scene` at `stage`, at load case `load` and step `step` if
    /// any, because of `cause`.
    pub fn new(scene: &str, method: &str, stage: Stage, load: Option<&str>, step: Option<usize>, cause: impl Into<String>) -> Failure {
        Failure { scene: scene.to_owned(), method: method.to_owned(), stage, load: load.map(str::to_owned), step, cause: cause.into() }
    }

    /// Whether the failure is at `stage`.
    pub fn is(&self, stage: Stage) -> bool {
        self.stage == stage
    }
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
    /// see [`skelbench_metrics::stiffness_errors`]).
    pub stiffness_error: Option<f64>,
    /// The metrics on which this step is no better than predicting no motion (the method's
    /// value at least the "no model" value of [`NoModel`]).
    pub uninformative: Vec<String>,
    /// Inverted surface triangles of the deformed render mesh.
    pub inverted_triangles: usize,
    /// For a time-stepped method, the ticks it took to come to rest with the probe held at
    /// this step ([`crate::settle::settle`]): the first step of a load case from the method's rest
    /// state ([`skelbench_method::Method::reset`]), each later one from the rest state of the step
    /// before.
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
    /// The [`Role`]'s name: `train` or `held-out` for a family that trains, else `-`.
    pub role: Role,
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
    /// The build's counted work ([`skelbench_method::work`]); `None` when the method does not
    /// count it (or in reports written before it was counted).
    #[serde(default)]
    pub work: Option<skelbench_method::Work>,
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
    /// Set for an outside entry: a method run by another tool, its answers scored by
    /// `skelbench score` and merged into a report (`skelbench merge`), its cost declared by its
    /// authors rather than measured here. `None` for every configuration the run built.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outside: Option<Outside>,
}

/// What a report says of an outside entry ([`MethodResult::outside`]). Every string here is
/// data written by its authors: each output escapes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Outside {
    /// One line on what the method is, as its authors describe it.
    pub description: String,
    /// Where its cost comes from, in their words (machine, how timed); empty when none declared.
    #[serde(default)]
    pub cost_source: String,
    /// The files its answers were read from, one per load case (as given to `merge`).
    #[serde(default)]
    pub files: Vec<String>,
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
    /// What the configurations that train ([`skelbench_method::MethodFactory::train`], the calibrated
    /// frame-skeleton) fitted on this scene.
    pub calibrations: Vec<Training>,
    /// The verdicts, one per use ([`crate::verdict::Use::ALL`] order).
    pub verdicts: Vec<Verdict>,
    /// What predicting no motion scores at each load step.
    pub no_model: Vec<NoModel>,
    /// The reference's resolution of each metric at each load step.
    pub resolution: Vec<StepResolution>,
    /// The tables the configurations' families add to the report ([`skelbench_method::MethodFactory::tables`]:
    /// the frame-skeleton's error budget).
    #[serde(default)]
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
    pub fn failure(&self, stage: Stage, load: Option<&str>, cause: String) -> Failure {
        Failure::new(&self.scene, "-", stage, load, None, cause)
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
    /// How busy the machine was while the run timed (`None` in reports written before it was
    /// recorded, or for a run that timed nothing).
    #[serde(default)]
    pub load: Option<crate::load::LoadRecord>,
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

/// Latency statistics of `m` over its timed updates, if it was timed.
pub fn latency_of(m: &MethodResult) -> Option<&Latency> {
    m.timing.as_ref().and_then(|t| t.latency.as_ref())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_enums_are_written_as_the_names_of_results_json() {
        for stage in [Stage::Reference, Stage::Calibration, Stage::Build, Stage::Update, Stage::Accuracy, Stage::Trajectory, Stage::Tables, Stage::Io] {
            assert_eq!(serde_json::to_value(stage).unwrap(), serde_json::json!(stage.name()));
            assert_eq!(serde_json::from_value::<Stage>(serde_json::json!(stage.name())).unwrap(), stage);
        }
        for role in [Role::Train, Role::HeldOut, Role::None] {
            assert_eq!(serde_json::to_value(role).unwrap(), serde_json::json!(role.name()));
        }
        assert_eq!([Role::Train, Role::HeldOut, Role::None].map(Role::name), ["train", "held-out", "-"]);
        for m in StepMetric::ALL {
            assert_eq!(serde_json::to_value(m).unwrap(), serde_json::json!(m.column()));
        }
        assert_eq!(StepMetric::DentRelL2.mean_flag(), "dent_rel_l2_mean");
        assert_eq!(IO_STAGE, "io");
        let f = Failure::new("box", "f/c", Stage::Build, Some("l"), Some(2), "why");
        assert!(f.is(Stage::Build) && f.stage == Stage::Build && !f.is(Stage::Update));
        assert_eq!(serde_json::to_value(&f).unwrap()["stage"], "build");
    }
}
