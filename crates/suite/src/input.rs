//! What a run takes besides its methods: each scene as read ([`SceneInput`]) and the
//! [`Settings`].

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use skelbench_scene::{Reference, ReferenceError, RenderMesh, RenderMeshError, Scene, SceneFiles};

use crate::timing::TrajectorySpec;
use crate::verdict::{Budgets, Targets};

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
    /// Whether the caller shows the run's progress (a progress bar on a terminal): read by
    /// the caller's [`crate::observer::Observer`]; the suite itself draws nothing.
    #[serde(skip)]
    pub progress: bool,
    /// Threads of the parallel stages (build and accuracy, tables); `None`: one per core. The
    /// timed stage runs alone on one thread whatever this is.
    #[serde(skip)]
    pub jobs: Option<usize>,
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
            jobs: None,
        }
    }
}
