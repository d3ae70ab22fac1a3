//! The per-vertex displacement files, format `skelbench-displacements`, version 2
//! (`reports/README.md`, "Scoring your own displacements"): one type, [`Displacements`], that
//! `skelbench run` writes (`vertices/SCENE/LOAD/FAMILY-CONFIG.json`), `skelbench deform` writes
//! beside its VTU files, and `skelbench score` reads back, so that a run's own output can be
//! scored. SI units: positions and displacements in m, forces in N, depths in m; displacements
//! in render-mesh vertex order.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use skelbench_scene::files::WriteError;
use skelbench_scene::{Load, LoadKind, Scene};
use thiserror::Error;

use crate::result::StepResult;
use crate::score::Answer;

/// The `format` of a displacement file.
pub const DISPLACEMENTS_FORMAT: &str = "skelbench-displacements";

/// The version written and read. Version 1 (the per-vertex output of runs before this one)
/// recorded no render-mesh hash and no applied force; it is refused with the fix.
pub const DISPLACEMENTS_VERSION: u64 = 2;

/// Relative tolerance between a step's recorded depth (or applied force) and the scene's: the
/// file may round them (a depth written with 9 significant digits passes), but it must be the
/// same load step.
pub const LOAD_TOLERANCE: f64 = 1e-9;

/// One `skelbench-displacements` file: a method's displacement of every render vertex at each
/// step of one load case of one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Displacements {
    /// [`DISPLACEMENTS_FORMAT`].
    pub format: String,
    /// [`DISPLACEMENTS_VERSION`].
    pub version: u64,
    /// The scene's name.
    pub scene: String,
    /// SHA-256 of the render mesh the displacements are given on.
    pub render_mesh_sha256: String,
    /// The load case's name.
    pub load: String,
    /// The method's label (`family/config`); `external` when a file has none.
    #[serde(default)]
    pub method: Option<String>,
    /// The steps, in order `0, 1, ...`.
    pub steps: Vec<DisplacementStep>,
}

/// One step of a [`Displacements`] file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DisplacementStep {
    /// The step's index (0-based).
    pub step: usize,
    /// Depth (m) of an indent step; none for a force step.
    #[serde(default)]
    pub depth: Option<f64>,
    /// Applied force (N) of a force step; none for an indent step.
    #[serde(default)]
    pub applied_force: Option<[f64; 3]>,
    /// The force the method computes at the probe (N).
    pub force: [f64; 3],
    /// Displacement of every render vertex (m), in render-mesh order.
    pub displacement: Vec<[f64; 3]>,
    /// The reference force (N), when the writer had the reference.
    #[serde(default)]
    pub reference_force: Option<[f64; 3]>,
    /// The step's metrics as the writer scored them (informative only: `skelbench score`
    /// recomputes every metric from the displacements and never reads these).
    #[serde(default, skip_deserializing)]
    pub metrics: Option<StepResult>,
    /// The VTU file of the step beside this one (`skelbench deform`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vtu: Option<String>,
}

impl DisplacementStep {
    /// Step `step` of `load` answered with `force` (N) and `displacement` (m); the depth or the
    /// applied force from the load case, no reference force, metrics or VTU file.
    pub fn new(load: &Load, step: usize, force: &Vector3<f64>, displacement: &[Vector3<f64>]) -> DisplacementStep {
        let (depth, applied_force) = match &load.kind {
            LoadKind::Indent { depths } => (Some(depths[step]), None),
            LoadKind::Force { force: f } => (None, Some([f.x, f.y, f.z])),
        };
        DisplacementStep {
            step,
            depth,
            applied_force,
            force: [force.x, force.y, force.z],
            displacement: displacement.iter().map(|u| [u.x, u.y, u.z]).collect(),
            reference_force: None,
            metrics: None,
            vtu: None,
        }
    }
}

/// Why a displacement file was refused: one line naming the file and the field.
#[derive(Debug, Error)]
#[error("{}: {message}", file.display())]
pub struct DisplacementsError {
    /// The file.
    pub file: PathBuf,
    /// What is wrong, naming the field.
    pub message: String,
}

/// The header every version shares, read first so that another version is named as such.
#[derive(Deserialize)]
struct Header {
    format: serde_json::Value,
    version: serde_json::Value,
}

/// A displacement file checked against a load case: the method's label and one answer per
/// load step.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The method label the file records (`external` if none).
    pub method: String,
    /// One answer per load step, in step order.
    pub answers: Vec<Answer>,
    /// Whether the answers carry the method's forces (a `skelbench-displacements` file always
    /// does; an NPY, CSV, VTU or PVD file only with a forces file beside it).
    pub has_forces: bool,
}

impl Displacements {
    /// The file of `method` (`family/config`) on `load` of `scene`, given on the render mesh
    /// with SHA-256 `render_mesh_sha256`.
    pub fn new(scene: &Scene, render_mesh_sha256: &str, load: &Load, method: &str, steps: Vec<DisplacementStep>) -> Displacements {
        Displacements {
            format: DISPLACEMENTS_FORMAT.into(),
            version: DISPLACEMENTS_VERSION,
            scene: scene.name.clone(),
            render_mesh_sha256: render_mesh_sha256.to_owned(),
            load: load.name.clone(),
            method: Some(method.to_owned()),
            steps,
        }
    }

    /// Writes the file to `path` through a temporary file: a failed write leaves no truncated
    /// file.
    pub fn write(&self, path: &Path) -> Result<(), WriteError> {
        let bytes = serde_json::to_vec(self).map_err(|e| WriteError::new(path, e))?;
        skelbench_scene::files::write_atomic(path, &bytes)
    }

    /// Reads `file`: another format, another version (version 1 named with the fix) or a
    /// field of the wrong type is refused in one line naming the field.
    pub fn read(file: &Path) -> Result<Displacements, DisplacementsError> {
        let bad = |message: String| DisplacementsError { file: file.to_owned(), message };
        // Bounded and regular files only: a FIFO, a device or an oversized file is refused
        // before anything is read ([`skelbench_scene::files::read_bounded`]).
        let text = skelbench_scene::files::read_bounded_string(file, skelbench_scene::files::MAX_DISPLACEMENTS_BYTES)
            .map_err(|e| bad(format!("cannot read: {}", e.reason())))?;
        let header: Header = serde_json::from_str(&text).map_err(|e| bad(format!("not a {DISPLACEMENTS_FORMAT} file: {e}")))?;
        if header.format.as_str() != Some(DISPLACEMENTS_FORMAT) {
            return Err(bad(format!("format = {}: expected \"{DISPLACEMENTS_FORMAT}\"", header.format)));
        }
        if header.version.as_u64() != Some(DISPLACEMENTS_VERSION) {
            return Err(bad(format!(
                "version = {}: this reader knows version {DISPLACEMENTS_VERSION} (version 1, the per-vertex output of older runs, lacks render_mesh_sha256 and applied_force: rerun `skelbench run` or `skelbench deform` to write version 2)",
                header.version
            )));
        }
        let de = &mut serde_json::Deserializer::from_str(&text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            let at = if path == "." { String::new() } else { format!("{path}: ") };
            bad(format!("{at}line {}, column {}: {}", inner.line(), inner.column(), strip_position(&inner.to_string())))
        })
    }

    /// The file's answers to `load` of `scene` on the render mesh with SHA-256 `mesh_sha256`
    /// and `vertices` vertices, `file` naming it in messages: the scene, render mesh, load
    /// case, step count, each step's depth or applied force (to [`LOAD_TOLERANCE`]) and vertex
    /// count must be the case's, every number finite.
    pub fn answers(self, file: &Path, scene: &Scene, load: &Load, mesh_sha256: &str, vertices: usize) -> Result<Checked, DisplacementsError> {
        let bad = |message: String| DisplacementsError { file: file.to_owned(), message };
        if self.scene != scene.name {
            return Err(bad(format!("scene = {:?}: the file answers another scene than {:?}", self.scene, scene.name)));
        }
        if self.render_mesh_sha256 != mesh_sha256 {
            return Err(bad(format!(
                "render_mesh_sha256 = {}: computed on another render mesh than the scene's, which has {mesh_sha256}",
                self.render_mesh_sha256
            )));
        }
        if self.load != load.name {
            return Err(bad(format!("load = {:?}: the file answers another load case than --load {}", self.load, load.name)));
        }
        let expected = load.kind.steps();
        if self.steps.len() != expected {
            return Err(bad(format!("steps: {} steps, but load case {} has {expected}", self.steps.len(), load.name)));
        }
        let mut answers = Vec::with_capacity(expected);
        for (s, st) in self.steps.into_iter().enumerate() {
            check_step(&st, s, load, vertices).map_err(bad)?;
            let force = Vector3::new(st.force[0], st.force[1], st.force[2]);
            let u = st.displacement.iter().map(|u| Vector3::new(u[0], u[1], u[2])).collect();
            answers.push(Ok((force, u, None)));
        }
        let method = self.method.unwrap_or_else(|| "external".into());
        if method.is_empty() || method.contains(['\n', '\r']) {
            return Err(bad(format!("method = {method:?}: a label is one non-empty line")));
        }
        Ok(Checked { method, answers, has_forces: true })
    }
}

/// Checks step `s` of a file against `load` and the render mesh's `vertices`: its index, its
/// depth or applied force, finite numbers, one vector per vertex.
fn check_step(st: &DisplacementStep, s: usize, load: &Load, vertices: usize) -> Result<(), String> {
    let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= LOAD_TOLERANCE * scale;
    if st.step != s {
        return Err(format!("steps[{s}].step = {}: steps must be listed in order 0, 1, ...", st.step));
    }
    match &load.kind {
        LoadKind::Indent { depths } => {
            let Some(depth) = st.depth else { return Err(format!("steps[{s}].depth: missing; an indent step records its depth (m)")) };
            if !depth.is_finite() || !close(depth, depths[s], depths[s].abs()) {
                return Err(format!("steps[{s}].depth = {depth}: load case {} has depth {} m at step {s}", load.name, depths[s]));
            }
            if st.applied_force.is_some() {
                return Err(format!("steps[{s}].applied_force: an indent step has none (it records its depth)"));
            }
        }
        LoadKind::Force { force } => {
            let Some(a) = st.applied_force else {
                return Err(format!("steps[{s}].applied_force: missing; a force step records the applied force (N)"));
            };
            let a = Vector3::new(a[0], a[1], a[2]);
            if !a.iter().all(|x| x.is_finite()) || !close((a - force).norm(), 0.0, force.norm()) {
                return Err(format!(
                    "steps[{s}].applied_force = [{}, {}, {}]: load case {} applies [{}, {}, {}] N",
                    a.x, a.y, a.z, load.name, force.x, force.y, force.z
                ));
            }
            if st.depth.is_some() {
                return Err(format!("steps[{s}].depth: a force step has none (it records applied_force)"));
            }
        }
    }
    if let Some(k) = st.force.iter().position(|x| !x.is_finite()) {
        return Err(format!("steps[{s}].force[{k}] = {}: not a finite number", st.force[k]));
    }
    if st.displacement.len() != vertices {
        return Err(format!("steps[{s}].displacement: {} vectors, but the render mesh has {vertices} vertices", st.displacement.len()));
    }
    for (v, u) in st.displacement.iter().enumerate() {
        if let Some(k) = u.iter().position(|x| !x.is_finite()) {
            return Err(format!("steps[{s}].displacement[{v}][{k}] = {}: not a finite number", u[k]));
        }
    }
    Ok(())
}

/// serde_json's message without its trailing " at line L column C" (the line names it once).
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_owned(),
        None => message.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(tag: &str) -> PathBuf {
        std::env::temp_dir().join(format!("skelbench-vertices-test-{}-{tag}.json", std::process::id()))
    }

    fn sample() -> Displacements {
        let step = DisplacementStep {
            step: 0,
            depth: Some(1e-3),
            applied_force: None,
            force: [0.0, 0.0, 1.5],
            displacement: vec![[0.0, 0.0, -1e-3], [1e-5, 0.0, -2e-4]],
            reference_force: Some([0.0, 0.0, 1.4]),
            metrics: None,
            vtu: None,
        };
        Displacements {
            format: DISPLACEMENTS_FORMAT.into(),
            version: DISPLACEMENTS_VERSION,
            scene: "s".into(),
            render_mesh_sha256: "00".into(),
            load: "indent".into(),
            method: Some("family/config".into()),
            steps: vec![step],
        }
    }

    #[test]
    fn a_file_written_reads_back_the_same() {
        let p = file("roundtrip");
        let d = sample();
        d.write(&p).unwrap();
        let back = Displacements::read(&p).unwrap();
        std::fs::remove_file(&p).unwrap();
        assert_eq!(back, d);
    }

    #[test]
    fn version_1_is_refused_in_one_line_naming_the_file_and_the_fix() {
        let p = file("v1");
        let mut v = serde_json::to_value(sample()).unwrap();
        v["version"] = serde_json::json!(1);
        std::fs::write(&p, serde_json::to_vec(&v).unwrap()).unwrap();
        let e = Displacements::read(&p).unwrap_err().to_string();
        std::fs::remove_file(&p).unwrap();
        println!("{e}");
        assert_eq!(e.lines().count(), 1);
        assert!(e.contains(&p.display().to_string()) && e.contains("version = 1") && e.contains("rerun `skelbench run`"), "{e}");
    }
}
