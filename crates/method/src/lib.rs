//! The interface every real-time method of the suite implements (`DESIGN.md`, "Methods"; the
//! methods in `README.md` and `crates/baselines/README.md`): build once for a scene and its
//! render mesh (precompute), then, per haptic update, take the probe state and return the
//! contact force and the displacement of every render vertex.
//!
//! A method comes in two parts: a [`MethodFactory`] (a name, the configurations it offers, and
//! `build`) and the built [`Method`] (the per-update state). The suite times `build` as
//! precompute and `update` as the per-update cost, and treats every registered factory alike,
//! built-in or not: a researcher adds a method by implementing both traits in a crate of their
//! own and registering the factory with the suite.
//!
//! Two optional hooks let a family do what the built-in frame-skeleton does, with nothing
//! special-cased by name in the suite:
//! - **training** ([`MethodFactory::train`]): a family whose configurations are fitted to the
//!   references of a scene's training load cases (the calibrated frame-skeleton `frame-cal`)
//!   says so with [`MethodFactory::needs_training`]; the suite then trains it on the load cases
//!   the run names as training, reports the [`Training`] record, and scores the trained method
//!   on every load, marking each as `train` or `held-out`;
//! - **tables** ([`MethodFactory::tables`]): the family's own analysis of a configuration for
//!   the report, as titled generic tables ([`table`]); the frame-skeleton's error budget, its
//!   field error split into its parts by oracle substitution, is one.
//!
//! Two report what the method costs independently of the machine ([`work`]):
//! [`Method::work`] (the last update) and [`Method::build_work`] (the precompute).
//!
//! Two more let the runner treat every family alike: [`MethodFactory::sweep_configurations`]
//! (which configurations a parameter sweep runs by default) and [`Method::reset`] (back to the
//! rest state before each load case).
//!
//! Units are SI (m, N, s); z is up and the probe touches the top face `z = Lz`.

use nalgebra::{Point2, Vector3};
use serde::{Deserialize, Serialize};
use skelbench_scene::{Load, Reference, RenderMesh, Scene};

pub mod table;
pub mod work;
pub mod zero;

pub use table::{ColumnKind, MethodTable, TableChart, TableColumn, TableRow, TableValue};
pub use work::Work;

/// What the probe applies, one of the scene files' two load kinds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProbeLoad {
    /// `indent`: the rigid sphere's penetration depth (m, >= 0) below the undeformed top face.
    Depth(f64),
    /// `force`: the total force on the body (N), spread over the probe's footprint.
    Force(Vector3<f64>),
}

/// The probe state of one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeState {
    /// `(x, y)` of the contact point on the top face `z = Lz` (m).
    pub point: Point2<f64>,
    /// The load.
    pub load: ProbeLoad,
}

/// Which probe states a build must serve at the cost of any other update: the suite asks for
/// [`Coverage::Everywhere`] when it times the method over its trajectory across the top face,
/// and for [`Coverage::LoadPoints`] when it only scores the scene's load cases (a sweep point
/// without timing), so that a method whose precompute grows with the contact points it covers
/// can limit it to those points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coverage {
    /// Any contact point on the top face.
    Everywhere,
    /// The contact points of the scene's load cases (a method may fail elsewhere, saying so).
    LoadPoints,
}

/// What one update returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Response<'a> {
    /// The contact force (N), as the reference files report it: for `Depth`, the force the body
    /// exerts on the probe (`+z` for a probe pressed down); for `Force`, the applied force.
    pub force: Vector3<f64>,
    /// The penetration depth the update used (m); for `Force`, the method's own estimate
    /// (`NaN` if the method has none).
    pub depth: f64,
    /// Displacement of every render vertex (m), in render-mesh order.
    pub displacements: &'a [Vector3<f64>],
}

/// Why a method could not be built or updated.
#[derive(Debug, thiserror::Error)]
pub enum MethodError {
    /// The method does not apply to this scene (for example the frame-skeleton's simple-hole
    /// condition); the suite records it as a failure with this cause.
    #[error("{method} does not apply: {cause}")]
    NotApplicable { method: String, cause: String },
    /// The configuration string is not one the factory offers.
    #[error("{method}: unknown configuration {config:?} (offered: {offered})")]
    UnknownConfiguration { method: String, config: String, offered: String },
    /// A bad probe state (non-finite, off the top face, negative depth).
    #[error("{method}: bad probe state: {cause}")]
    BadProbe { method: String, cause: String },
    /// The method's own computation failed (diverged, did not converge, non-finite output).
    #[error("{method} failed: {cause}")]
    Failed { method: String, cause: String },
}

impl MethodError {
    /// The cause alone, without the method's name (the whole message for an unknown
    /// configuration).
    pub fn cause(&self) -> String {
        match self {
            MethodError::NotApplicable { cause, .. } | MethodError::BadProbe { cause, .. } | MethodError::Failed { cause, .. } => cause.clone(),
            MethodError::UnknownConfiguration { .. } => self.to_string(),
        }
    }
}

/// A built method: the per-update state of one (scene, render mesh, configuration).
pub trait Method: Send {
    /// One haptic update. Should not allocate once warm: the suite times it.
    fn update(&mut self, probe: &ProbeState) -> Result<Response<'_>, MethodError>;

    /// Bytes held by the built method (its precomputed data), for the cost table.
    fn memory_bytes(&self) -> usize;

    /// The simulated time (s) one update advances, for a method that steps a dynamic model in
    /// time (one update is one tick of the haptic loop); `None`, the default, for a method
    /// whose every update is a static solution. The suite times a time-stepped method tick by
    /// tick, and measures its static accuracy after holding the probe still until the response
    /// stops changing, reporting the ticks that took (`skelbench_suite::suite::settle`).
    fn time_step(&self) -> Option<f64> {
        None
    }

    /// Returns the method to its rest state, as built: the suite calls it before each load
    /// case, so that a load case's result does not depend on the ones before it. A static
    /// method (whose every update is a fresh solution) has nothing to reset, the default; a
    /// time-stepped one zeroes its displacements and velocities.
    fn reset(&mut self) {}

    /// The counted work ([`work`]) of the last update: its floating-point operations and the
    /// bytes it read and wrote, by the method's own accounting of the arrays it touched
    /// (`None`, the default: the method does not count). The suite records it after every
    /// timed update, beside the update's wall time.
    fn work(&self) -> Option<Work> {
        None
    }

    /// The counted work ([`work`]) of the build (precompute) that made this method (`None`,
    /// the default: not counted).
    fn build_work(&self) -> Option<Work> {
        None
    }

    /// Whether the build reused a precompute that another configuration of the run computed
    /// for the same scene and meshes (one [`MethodFactory::precompute_group`]): the suite then
    /// reports that computation's time and heap as this build's own, what the configuration
    /// costs built alone. Default: no.
    fn shares_precompute(&self) -> bool {
        false
    }
}

/// Builds a [`Method`] for a scene; one per method family (for example `frame`, `green`,
/// `mass-spring`), each offering named configurations (readings, mesh resolutions, budgets).
pub trait MethodFactory: Send + Sync {
    /// The family's name, lower case, no spaces (`frame`, `green`, ...).
    fn name(&self) -> &str;

    /// The configurations this factory offers, by name; the first is the default.
    fn configurations(&self) -> Vec<String>;

    /// The configurations the default suite run (`skelbench run` without `--method`) times: by
    /// default all of them. A family whose finest configurations cost many milliseconds per
    /// update lists the others here; naming the family (`--method FAMILY`) or a configuration
    /// (`--method FAMILY/CONFIG`) reaches every one.
    fn suite_configurations(&self) -> Vec<String> {
        self.configurations()
    }

    /// The configurations a parameter sweep (`skelbench sweep` without `--method`) runs at
    /// every point: by default those of the suite. A family with many readings that differ in
    /// one choice each lists the few that carry a sweep's finding here.
    fn sweep_configurations(&self) -> Vec<String> {
        self.suite_configurations()
    }

    /// How many updates of the suite's timed trajectory `config` is timed over, if not all of
    /// them: a configuration whose update costs milliseconds declares a fixed prefix (for
    /// example the first 1,000 updates) so that a run stays short and two runs time, and count
    /// failures over, exactly the same updates. The report names every configuration timed so.
    fn timed_prefix(&self, _config: &str) -> Option<usize> {
        None
    }

    /// The group of configurations whose builds compute the same precompute for a scene (for
    /// example one factorisation and one set of Green's functions, used two ways), if `config`
    /// is in one: the suite builds a group's configurations one after the other on one thread,
    /// so that the later ones may share what the first computed
    /// ([`Method::shares_precompute`]). Default: none.
    fn precompute_group(&self, _config: &str) -> Option<String> {
        None
    }

    /// Build (precompute) the method of `config` for `scene` and its render mesh.
    fn build(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError>;

    /// Builds `config` for the probe states of `coverage`; the default builds for every
    /// contact point ([`MethodFactory::build`]), which serves any coverage.
    fn build_for(&self, scene: &Scene, mesh: &RenderMesh, config: &str, coverage: Coverage) -> Result<Box<dyn Method>, MethodError> {
        let _ = coverage;
        self.build(scene, mesh, config)
    }

    /// Whether this family's configurations are fitted to references before they are built:
    /// the suite then calls [`MethodFactory::train`] instead of `build` directly, and leaves
    /// the family out where no training load cases exist (a sweep point). Default: no.
    fn needs_training(&self) -> bool {
        false
    }

    /// Fits `config` on `scene` to the training load cases `train` (`held_out` names the other
    /// load cases, for the record) and returns what was fitted with the fitted method's
    /// factory, whose `build` the suite times as precompute like any other. The default, for a
    /// family that does not train, builds nothing and says so.
    fn train(
        &self,
        scene: &Scene,
        mesh: &RenderMesh,
        config: &str,
        train: &[TrainingCase<'_>],
        held_out: &[String],
    ) -> Result<Trained, MethodError> {
        let _ = (scene, mesh, train, held_out);
        Err(MethodError::NotApplicable { method: format!("{}/{config}", self.name()), cause: "the family does not train".into() })
    }

    /// The family's own tables of `config` over `cases` for the report ([`table`]): the
    /// frame-skeleton's error budget, for example. Default: none. An error is reported as a
    /// failure of the run's `tables` stage with its cause; the rest of the run goes on.
    fn tables(&self, scene: &Scene, mesh: &RenderMesh, config: &str, cases: &[(&Load, &Reference)]) -> Result<Vec<MethodTable>, MethodError> {
        let _ = (scene, mesh, config, cases);
        Ok(Vec::new())
    }
}

/// One load case with its reference, as training reads it.
#[derive(Debug, Clone, Copy)]
pub struct TrainingCase<'a> {
    /// The scene's load case.
    pub load: &'a Load,
    /// Its reference.
    pub reference: &'a Reference,
}

/// A configuration fitted to a scene's training load cases.
pub struct Trained {
    /// What was fitted, for the report.
    pub record: Training,
    /// The fitted method's factory: the suite builds (and times) the method through it.
    pub factory: Box<dyn MethodFactory>,
}

/// What one training fitted: the report's calibration table and `results.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Training {
    /// The scene.
    pub scene: String,
    /// `family/config` of the trained configuration.
    pub method: String,
    /// `family/config` of the untrained configuration it improves on, if any: the report puts
    /// its held-out errors beside the trained one's.
    pub baseline: Option<String>,
    /// The fitted values, in the order of the table's columns.
    pub parameters: Vec<Parameter>,
    /// Training load cases.
    pub train: Vec<String>,
    /// Held-out load cases.
    pub held_out: Vec<String>,
    /// Wall time of the training (s).
    pub seconds: f64,
    /// The family's own record of the fit (its coefficients, as it names them).
    pub detail: serde_json::Value,
    /// What the family fits and on what, for the note under the calibration tables (empty in
    /// reports written before the field existed).
    #[serde(default)]
    pub note: String,
}

/// One fitted value, as the calibration tables show it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// Column header, with its unit (`w0^2 (1/s^2)`).
    pub name: String,
    /// The value, `None` when the training did not fit it.
    pub value: Option<f64>,
    /// The cell of `calibration.csv` (machine-readable); `None`: not a column of that file.
    pub csv: Option<String>,
    /// The cell of the page and LaTeX tables; `None`: not a column of those.
    pub page: Option<Cell>,
}

/// A cell of the calibration page table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Cell {
    /// A number, written in the page's number format.
    Number(f64),
    /// Text, written as it is.
    Text(String),
    /// No value (`-`).
    None,
}
