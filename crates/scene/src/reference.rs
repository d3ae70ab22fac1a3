//! A reference result `meshes/NAME/reference/LOAD.json` (format `skelbench-reference`,
//! version 2, documented in `fem_reference/RESULTS.md`): the finite-element displacement at
//! every render vertex and the probe force, per load step, with an estimate of its own error
//! and its provenance.
//!
//! A reference is only usable with the inputs it was computed from
//! ([`crate::inputs::REFERENCE_INPUTS`]: geometry, material, support, probe, meshing, its own
//! load) and the render mesh it was probed on: a result whose recorded digest of one of them
//! differs from the current one is refused as [`ReferenceError::Stale`], naming the input, the
//! changed field and the command that regenerates it. It is only usable for
//! the case it was computed for: a result that records another scene, load case (name, kind,
//! point, force or depths) or render mesh than the case it is read for (a file copied under
//! another load's name) is refused as [`ReferenceError::Identity`], naming both.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::inputs::{RecordedInputs, REFERENCE_INPUTS};
use crate::layout::SceneFiles;
use crate::data_file::{DataFile, DataFileError};
use crate::render_mesh::{from_versioned_json, RenderMesh};
use crate::scene::{Load, LoadKind, Scene};
use crate::validate::MAX_MAGNITUDE;

/// The `format` string of a reference result.
pub const REFERENCE_FORMAT: &str = "skelbench-reference";
/// The only reference `version` this crate reads.
pub const REFERENCE_VERSION: u64 = 2;
/// Dimensionless tolerance of consistency checks between recorded figures (depths against the
/// scene's, `peak_displacement` against the displacements): JSON floats carry 9 or more
/// significant digits.
pub const RECORD_TOLERANCE: f64 = 1e-6;

/// The kind of file this module reads.
const KIND: DataFile = DataFile::Reference;

/// Dimensionless tolerance of an indent reference's displacement at its load point against the
/// depth ([`Reference::check`]): the contact is enforced on the finite-element nodes and the
/// render vertex's displacement interpolated, which the committed references meet within
/// 6e-4 of the depth (the stiffest contact, Poisson's ratio 0.499); a displacement of another
/// vertex misses by far more.
pub const DENT_TOLERANCE: f64 = 1e-2;

/// Which input of a reference changed since it was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StaleInput {
    /// An input of the scene file (`scene.inputs`).
    Scene,
    /// The render mesh.
    RenderMesh,
}

impl std::fmt::Display for StaleInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StaleInput::Scene => "scene.inputs",
            StaleInput::RenderMesh => "render_mesh.sha256",
        })
    }
}

/// Why a reference result was refused: a [`DataFileError`] of kind [`DataFile::Reference`].
pub type ReferenceError = DataFileError;


/// What a result records about the scene file it was computed from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneStamp {
    /// Scene name.
    pub name: String,
    /// Scene file, relative to the repository root.
    #[serde(default)]
    pub file: Option<String>,
    /// The inputs it was computed from (digest and value of each of
    /// [`crate::inputs::REFERENCE_INPUTS`]).
    pub inputs: RecordedInputs,
}

/// What a result records about the render mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshStamp {
    /// The render mesh file, relative to the scene's mesh folder.
    pub file: String,
    /// SHA-256 of its bytes.
    pub sha256: String,
    /// Its vertex count.
    pub vertices: usize,
}

/// The load case as the result records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadStamp {
    /// Load name.
    pub name: String,
    /// `force` or `indent`.
    pub kind: String,
    /// Contact point `(x, y)` (m).
    pub point: [f64; 2],
    /// Total force (N) of a `force` load.
    #[serde(default)]
    pub force: Option<[f64; 3]>,
    /// Depths (m) of an `indent` load.
    #[serde(default)]
    pub depths: Option<Vec<f64>>,
}

/// One load step of the reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// Indentation depth (m); `None` for a `force` load.
    pub depth: Option<f64>,
    /// `force` load: the applied total force (N); `indent`: the force the body exerts on the
    /// probe (N), positive z for a probe pressed down.
    pub force: Vector3<f64>,
    /// Displacement (m) of every render vertex, in render-mesh order.
    pub displacement: Vec<Vector3<f64>>,
    /// `max_v |u(v)|` (m).
    pub peak_displacement: f64,
    /// Number of finite-element nodes in contact (indent only).
    #[serde(default)]
    pub contact_nodes: Option<u64>,
}

/// One refinement level of the error study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Level {
    /// Element size relative to the finest level.
    pub h_scale: f64,
    /// Nodes.
    pub nodes: u64,
    /// Degrees of freedom.
    pub dofs: u64,
    /// Elements.
    pub elements: u64,
}

/// The estimated error of one step of the committed (finest) solution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepError {
    /// Estimated max-norm error of the displacement over the render vertices (m).
    pub displacement_max: f64,
    /// The same divided by the step's `peak_displacement`.
    pub displacement_rel: f64,
    /// Estimated error of the displacement in the RMS norm over the render vertices (m; absent
    /// in the oldest files).
    #[serde(default)]
    pub displacement_rms: Option<f64>,
    /// The same estimate at each render vertex (m), in render-mesh order: the grid convergence
    /// index of `|u_fine(v) - u_mid(v)|` (absent in files written before the key existed).
    #[serde(default)]
    pub displacement_error: Option<Vec<f64>>,
    /// Estimated relative error of the force magnitude (indent only).
    #[serde(default)]
    pub force_rel: Option<f64>,
    /// Observed convergence order of the refinement study.
    #[serde(default)]
    pub observed_order: Option<f64>,
    /// The force's z component (N) at each level, coarsest first (indent only).
    #[serde(default)]
    pub level_forces: Option<Vec<f64>>,
}

/// The reference's estimate of its own error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorEstimate {
    /// How it was obtained (`richardson`).
    pub method: String,
    /// The grid convergence index's safety factor.
    #[serde(default)]
    pub safety_factor: Option<f64>,
    /// The refinement ratio between consecutive levels.
    #[serde(default)]
    pub ratio: Option<f64>,
    /// The refinement levels, finest last.
    #[serde(default)]
    pub levels: Vec<Level>,
    /// One per step.
    pub steps: Vec<StepError>,
}

/// What made the result. Unlisted keys are kept in `other`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Element description.
    #[serde(default)]
    pub element: Option<String>,
    /// Polynomial order.
    #[serde(default)]
    pub element_order: Option<u32>,
    /// Nodes of the finest level.
    #[serde(default)]
    pub nodes: Option<u64>,
    /// Elements of the finest level.
    #[serde(default)]
    pub elements: Option<u64>,
    /// Degrees of freedom of the finest level.
    #[serde(default)]
    pub dofs: Option<u64>,
    /// Solve time (s).
    #[serde(default)]
    pub solve_seconds: Option<f64>,
    /// The command that wrote the file.
    #[serde(default)]
    pub command: Option<String>,
    /// When (ISO 8601, UTC).
    #[serde(default)]
    pub created: Option<String>,
    /// Tool versions, solver settings and anything else recorded.
    #[serde(flatten)]
    pub other: serde_json::Map<String, serde_json::Value>,
}

/// A validated reference result of one load case.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// The file it was read from.
    pub path: PathBuf,
    /// The scene file it was computed from.
    pub scene: SceneStamp,
    /// The render mesh its displacements belong to.
    pub render_mesh: MeshStamp,
    /// The load case.
    pub load: LoadStamp,
    /// One step for `force`, one per depth for `indent`.
    pub steps: Vec<Step>,
    /// Its own error estimate.
    pub error_estimate: ErrorEstimate,
    /// What made it.
    pub provenance: Provenance,
    /// SHA-256 of the file's bytes: which reference a report was measured against.
    pub sha256: String,
}

#[derive(Deserialize)]
struct ReferenceFile {
    scene: SceneStamp,
    render_mesh: MeshStamp,
    load: LoadStamp,
    steps: Vec<Step>,
    error_estimate: ErrorEstimate,
    provenance: Provenance,
}

impl Reference {
    /// Reads the reference of load case `load` of `scene` from its documented place
    /// ([`SceneFiles::reference`]), checks that it records that case
    /// ([`Reference::check_identity`]: a result of another case is
    /// [`ReferenceError::Identity`]) and validates it against the scene and `mesh`; a missing
    /// file is [`ReferenceError::Missing`] with the command that computes it.
    pub fn read_for(
        scene: &Scene,
        files: &SceneFiles,
        load: &str,
        mesh: &RenderMesh,
    ) -> Result<Reference, ReferenceError> {
        let path = files.reference(load);
        if !crate::files::entry_exists(&path) {
            return Err(ReferenceError::Missing { file: path, kind: KIND, command: files.regenerate_command() });
        }
        let reference = Reference::read_bytes(&path)?;
        reference.check_identity(scene, files, load)?;
        reference.check(scene, files, mesh)?;
        Ok(reference)
    }

    /// Checks that the file records the case it is read for, load case `load` of `scene` with
    /// the render mesh `files.render_mesh()`: `scene.name`, `load.name` and
    /// `render_mesh.file` first (a result copied from another case, exit 2 rather than
    /// stale), then, when the recorded input digests are the current ones (else the result is
    /// stale, [`Reference::check`]), `load.kind`, `load.point` and `load.force` or
    /// `load.depths` (where recorded; the steps' depths are checked by [`Reference::check`])
    /// against the scene's load case. Floats are compared exactly: the pipeline writes the
    /// scene's own values, which JSON and TOML both carry to the last bit.
    pub fn check_identity(&self, scene: &Scene, files: &SceneFiles, load: &str) -> Result<(), ReferenceError> {
        let differs = |field: &str, expected: String, found: String| ReferenceError::Identity {
            file: self.path.clone(),
            kind: KIND,
            field: field.to_owned(),
            expected,
            found,
        };
        if self.scene.name != scene.name {
            return Err(differs("scene.name", format!("scene {:?}", scene.name), format!("scene {:?}", self.scene.name)));
        }
        if self.load.name != load {
            if scene.load(&self.load.name).is_none() {
                return Err(ReferenceError::Invalid {
                    file: self.path.clone(),
                    kind: KIND,
                    field: "load.name".into(),
                    message: format!("{:?} is not a load case of scene {} (the file is read for load {load:?})", self.load.name, scene.name),
                });
            }
            return Err(differs("load.name", format!("load {load:?}"), format!("load {:?}", self.load.name)));
        }
        let mesh_file = files.render_mesh();
        let mesh_name = mesh_file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if self.render_mesh.file != mesh_name {
            return Err(differs("render_mesh.file", format!("{mesh_name:?}"), format!("{:?}", self.render_mesh.file)));
        }
        let Some(case) = scene.load(load) else {
            return Err(differs("load.name", format!("a load case of scene {:?}", scene.name), format!("load {load:?}")));
        };
        // The load fields are compared when every other input is the current one and either the
        // load input is too or the recorded load input names another load than the case (a file
        // copied under this load's name): a load the scene edited since leaves the file stale
        // ([`Reference::check`], exit 1), a load taken from another case is misfiled (exit 2).
        let others: Vec<&str> = REFERENCE_INPUTS.iter().copied().filter(|&n| n != "load").collect();
        if !matches!(crate::inputs::changed(&self.scene.inputs, scene, Some(case), &others), Ok(None)) {
            return Ok(());
        }
        let load_fresh = matches!(crate::inputs::changed(&self.scene.inputs, scene, Some(case), &["load"]), Ok(None));
        let recorded_name = self.scene.inputs.get("load").and_then(|r| r.value.get("name")).and_then(|v| v.as_str());
        if !load_fresh && recorded_name.is_none_or(|n| n == case.name) {
            return Ok(());
        }
        if self.load.kind != case.kind.name() {
            return Err(ReferenceError::Invalid {
                file: self.path.clone(),
                kind: KIND,
                field: "load.kind".into(),
                message: format!("{:?}, but the scene's load {} is {:?}", self.load.kind, case.name, case.kind.name()),
            });
        }
        let point = [case.point.x, case.point.y];
        if self.load.point != point {
            return Err(differs("load.point", format!("{point:?}"), format!("{:?}", self.load.point)));
        }
        match (&case.kind, &self.load.force, &self.load.depths) {
            (LoadKind::Force { force }, Some(f), _) if *f != [force.x, force.y, force.z] => {
                Err(differs("load.force", format!("{:?}", [force.x, force.y, force.z]), format!("{f:?}")))
            }
            (LoadKind::Indent { depths }, _, Some(d)) if d != depths => {
                Err(differs("load.depths", format!("{depths:?}"), format!("{d:?}")))
            }
            _ => Ok(()),
        }
    }

    /// Reads and parses the reference file at `path` (a regular file of at most
    /// [`crate::files::MAX_REFERENCE_BYTES`]), checking format and version only.
    fn read_bytes(path: &Path) -> Result<Reference, ReferenceError> {
        let bytes = crate::files::read_bounded(path, crate::files::MAX_REFERENCE_BYTES)
            .map_err(|e| ReferenceError::Io { file: path.to_owned(), kind: KIND, message: e.reason() })?;
        Reference::from_json_bytes(&bytes, path)
    }

    /// Reads the reference at `path` and validates it: known format and version, not stale
    /// against `scene` and `mesh`, a load case of the scene with matching kind and depths, one
    /// step per depth, a displacement per render vertex, finite values throughout. The load case
    /// is the one the file names: [`Reference::read_for`] also checks it is the one asked for.
    pub fn read(
        path: impl AsRef<Path>,
        scene: &Scene,
        files: &SceneFiles,
        mesh: &RenderMesh,
    ) -> Result<Reference, ReferenceError> {
        let reference = Reference::read_bytes(path.as_ref())?;
        reference.check(scene, files, mesh)?;
        Ok(reference)
    }

    /// Parses reference JSON bytes as if read from `path`, checking format and version only.
    pub fn from_json_bytes(bytes: &[u8], path: impl AsRef<Path>) -> Result<Reference, ReferenceError> {
        let file = path.as_ref();
        let raw: ReferenceFile =
            from_versioned_json(bytes, REFERENCE_FORMAT, REFERENCE_VERSION).map_err(|e| DataFileError::from_versioned(KIND, file, e))?;
        Ok(Reference {
            path: file.to_owned(),
            scene: raw.scene,
            render_mesh: raw.render_mesh,
            load: raw.load,
            steps: raw.steps,
            error_estimate: raw.error_estimate,
            provenance: raw.provenance,
            sha256: crate::digest::sha256_hex(bytes),
        })
    }

    /// Validates the result against the current `scene` and `mesh` (staleness first).
    pub fn check(&self, scene: &Scene, files: &SceneFiles, mesh: &RenderMesh) -> Result<(), ReferenceError> {
        let stale = |what, changed: String| ReferenceError::Stale {
            file: self.path.clone(),
            kind: KIND,
            what,
            changed,
            command: files.regenerate_command(),
        };
        let invalid = |field: String, message: String| ReferenceError::Invalid { file: self.path.clone(), kind: KIND, field, message };
        // the load case the file names (a name the scene lacks: every input but the load
        // can still be compared, and the load is reported below)
        match crate::inputs::changed(&self.scene.inputs, scene, scene.load(&self.load.name), REFERENCE_INPUTS) {
            Ok(None) => {}
            Ok(Some(changed)) => return Err(stale(StaleInput::Scene, changed)),
            Err(field) => return Err(invalid(field, "missing: a reference records the digest of each input".into())),
        }
        if self.render_mesh.sha256 != mesh.sha256 {
            return Err(stale(
                StaleInput::RenderMesh,
                format!("render mesh changed (sha256 {} -> {}) since it was computed", self.render_mesh.sha256, mesh.sha256),
            ));
        }
        if self.scene.name != scene.name {
            return Err(invalid("scene.name".into(), format!("{:?} is not the scene's name {:?}", self.scene.name, scene.name)));
        }
        let n = mesh.vertices.len();
        if self.render_mesh.vertices != n {
            return Err(invalid(
                "render_mesh.vertices".into(),
                format!("{} vertices recorded; the render mesh has {n}", self.render_mesh.vertices),
            ));
        }
        let load = scene.load(&self.load.name).ok_or_else(|| {
            invalid("load.name".into(), format!("{:?} is not a load case of scene {}", self.load.name, scene.name))
        })?;
        if self.load.kind != load.kind.name() {
            return Err(invalid(
                "load.kind".into(),
                format!("{:?}, but the scene's load {} is {:?}", self.load.kind, load.name, load.kind.name()),
            ));
        }
        let expected_steps = load.kind.steps();
        if self.steps.len() != expected_steps {
            return Err(invalid(
                "steps".into(),
                format!("{} steps; load {} needs {expected_steps}", self.steps.len(), load.name),
            ));
        }
        self.check_steps(load, n)?;
        self.check_dent(load, mesh)?;
        self.check_error_estimate()
    }

    /// An indent reference against the render mesh's load point: the probe pushes the top face
    /// down by the depth right under it, so the displacement of the load point's vertex along z
    /// is minus the step's depth, within [`DENT_TOLERANCE`]. This catches displacements filed
    /// under other vertices than the mesh's (a mesh whose vertices were permuted, the reference
    /// re-hashed without being permuted). A mesh without load points (written before they were
    /// recorded) is not checked.
    fn check_dent(&self, load: &Load, mesh: &RenderMesh) -> Result<(), ReferenceError> {
        let (LoadKind::Indent { depths }, Some(vertex)) = (&load.kind, mesh.load_point_vertex(&load.name)) else {
            return Ok(());
        };
        for (s, (step, &depth)) in self.steps.iter().zip(depths).enumerate() {
            let uz = step.displacement[vertex].z;
            if (uz + depth).abs() > DENT_TOLERANCE * depth {
                return Err(ReferenceError::Invalid {
                    file: self.path.clone(),
                    kind: KIND,
                    field: format!("steps[{s}].displacement[{vertex}]"),
                    message: format!(
                        "u_z = {uz} m at the load point (render vertex {vertex}), but the depth is {depth} m: an indent reference moves its load point by minus the depth (within {}%); the displacements do not belong to this render mesh's vertices",
                        DENT_TOLERANCE * 100.0
                    ),
                });
            }
        }
        Ok(())
    }

    /// Each step against the scene's load case `load` and the render mesh's `n` vertices: the
    /// depth of the step (none for a force load), a finite force and displacement per vertex,
    /// the recorded peak displacement.
    fn check_steps(&self, load: &Load, n: usize) -> Result<(), ReferenceError> {
        let invalid = |field: String, message: String| ReferenceError::Invalid { file: self.path.clone(), kind: KIND, field, message };
        let close = |a: f64, b: f64| (a - b).abs() <= RECORD_TOLERANCE * a.abs().max(b.abs());
        for (s, step) in self.steps.iter().enumerate() {
            let at = |key: &str| format!("steps[{s}].{key}");
            match (&load.kind, step.depth) {
                (LoadKind::Indent { depths }, Some(d)) if close(d, depths[s]) => {}
                (LoadKind::Indent { depths }, d) => {
                    return Err(invalid(at("depth"), format!("{d:?}, but the scene's depth {s} is {}", depths[s])));
                }
                (LoadKind::Force { .. }, None) => {}
                (LoadKind::Force { .. }, Some(d)) => {
                    return Err(invalid(at("depth"), format!("{d}, but a force load has no depth (null)")));
                }
            }
            if !step.force.iter().all(|x| x.abs() <= MAX_MAGNITUDE) {
                return Err(invalid(at("force"), "must be finite and at most 1e12 N in magnitude".into()));
            }
            if step.displacement.len() != n {
                return Err(invalid(
                    at("displacement"),
                    format!("{} displacements for {n} render vertices", step.displacement.len()),
                ));
            }
            if let Some(v) = step.displacement.iter().position(|u| !u.iter().all(|x| x.abs() <= MAX_MAGNITUDE)) {
                return Err(invalid(
                    format!("steps[{s}].displacement[{v}]"),
                    "must be finite and at most 1e12 m in magnitude".into(),
                ));
            }
            let peak = step.displacement.iter().map(|u| u.norm()).fold(0.0, f64::max);
            if !step.peak_displacement.is_finite() || !(close(peak, step.peak_displacement) || peak == step.peak_displacement) {
                return Err(invalid(
                    at("peak_displacement"),
                    format!("{} m, but the largest displacement is {peak} m", step.peak_displacement),
                ));
            }
        }
        Ok(())
    }

    /// The error estimate: one finite, non-negative entry per step (and per render vertex where
    /// it gives a field), a positive safety factor and a refinement ratio above 1.
    fn check_error_estimate(&self) -> Result<(), ReferenceError> {
        let invalid = |field: String, message: String| ReferenceError::Invalid { file: self.path.clone(), kind: KIND, field, message };
        if self.error_estimate.steps.len() != self.steps.len() {
            return Err(invalid(
                "error_estimate.steps".into(),
                format!("{} entries for {} steps", self.error_estimate.steps.len(), self.steps.len()),
            ));
        }
        for (s, e) in self.error_estimate.steps.iter().enumerate() {
            let finite = e.displacement_max.is_finite()
                && e.displacement_rel.is_finite()
                && e.force_rel.is_none_or(f64::is_finite)
                && e.observed_order.is_none_or(f64::is_finite);
            if !finite || e.displacement_max < 0.0 || e.displacement_rel < 0.0 {
                return Err(invalid(format!("error_estimate.steps[{s}]"), "must be finite and >= 0".into()));
            }
            if e.displacement_rms.is_some_and(|x| !(x.is_finite() && x >= 0.0)) {
                return Err(invalid(format!("error_estimate.steps[{s}].displacement_rms"), "must be finite and >= 0".into()));
            }
            if let Some(field) = &e.displacement_error {
                if field.len() != self.steps[s].displacement.len() {
                    return Err(invalid(
                        format!("error_estimate.steps[{s}].displacement_error"),
                        format!("{} entries for {} render vertices", field.len(), self.steps[s].displacement.len()),
                    ));
                }
                if let Some(v) = field.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
                    return Err(invalid(format!("error_estimate.steps[{s}].displacement_error[{v}]"), "must be finite and >= 0".into()));
                }
            }
            if let Some(f) = &e.level_forces {
                if f.is_empty() || f.iter().any(|x| !x.is_finite()) {
                    return Err(invalid(format!("error_estimate.steps[{s}].level_forces"), "must be one finite force (N) per level".into()));
                }
            }
        }
        let positive = |x: Option<f64>| x.is_none_or(|x| x.is_finite() && x > 0.0);
        if !positive(self.error_estimate.safety_factor) || !self.error_estimate.ratio.is_none_or(|r| r.is_finite() && r > 1.0) {
            return Err(invalid("error_estimate".into(), "safety_factor must be finite and > 0, ratio finite and > 1".into()));
        }
        Ok(())
    }

    /// The last step (the deepest indentation, or the only step of a force load).
    pub fn last_step(&self) -> &Step {
        self.steps.last().expect("a validated reference has at least one step")
    }
}
