//! Parameter sweeps: one quantity varied at a time (contact point, depth, wall thickness,
//! Poisson's ratio, hole spacing, render resolution), every method's error and failures at each
//! point, as curves against the parameter or maps over the top face. This module reads the
//! manifest and evaluates the points; the sweep report is `skelbench_report::sweep_page`.
//!
//! A sweep is a folder `sweeps/NAME/` laid out like the repository's suite (its scene files in
//! `meshes/scenes/`, their render meshes and references in `meshes/SCENE/`), plus the manifest
//! `sweep.toml` read here (format `skelbench-sweep`, version 1, written by
//! `python -m fem_reference.sweeps generate`; fields in [`Manifest`]). Each point of the manifest
//! names a scene, a load case and a load step; its figures are that step's, from an ordinary
//! [`crate::engine::run`] over the sweep's scenes ([`crate::sweep_run`]).
//!
//! **What counts as a failure at a point** (the same rule as the report of `skelbench run`): the
//! method's build failed, or its update at that step returned an error, panicked, returned a
//! non-finite force or displacement, inverted a surface triangle of the render mesh, or had a
//! vertex RMS error above the declared threshold `fail_above` (a fraction of the reference's
//! peak displacement; 1.0 by default: an error as large as the deformation itself); or the
//! point's reference is missing.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::result::{latency_of, MethodResult, Stage, SuiteResult};

/// The largest manifest read (bytes).
pub const MAX_MANIFEST_BYTES: u64 = skelbench_scene::files::MAX_MANIFEST_BYTES;

/// The largest number of points of one sweep.
pub const MAX_POINTS: usize = 4096;

/// How the points of a sweep are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SweepKind {
    /// Each point has a `value`; errors are drawn against it.
    Curve,
    /// Each point has a contact point `(x, y)` on the top face; errors are drawn as a map.
    Map,
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// Scene name (its file is `meshes/scenes/SCENE.toml` in the sweep folder).
    pub scene: String,
    /// Load case of the scene.
    pub load: String,
    /// Load step (0-based) whose figures the point takes.
    pub step: usize,
    /// The swept parameter (curves).
    #[serde(default)]
    pub value: Option<f64>,
    /// The contact point's x (m) (maps).
    #[serde(default)]
    pub x: Option<f64>,
    /// The contact point's y (m) (maps).
    #[serde(default)]
    pub y: Option<f64>,
}

/// The manifest `sweep.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// `skelbench-sweep`.
    pub format: String,
    /// `1`.
    pub version: u32,
    /// The sweep's name (`[a-z0-9_]+`).
    pub name: String,
    /// Chart title.
    pub title: String,
    /// The parameter's axis label.
    pub parameter: String,
    /// Its unit (`""` for a pure number).
    #[serde(default)]
    pub unit: String,
    /// Curve or map.
    pub kind: SweepKind,
    /// Logarithmic parameter axis.
    #[serde(default)]
    pub log_x: bool,
    /// Time the methods' updates too (else accuracy only).
    #[serde(default)]
    pub timing: bool,
    /// What the sweep is.
    #[serde(default)]
    pub description: String,
    /// Vertical lines on the curves: `(value, text)`.
    #[serde(default)]
    pub marks: Vec<(f64, String)>,
    /// The points, in order.
    pub points: Vec<PointSpec>,
}

/// Why a manifest was refused.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A point names a case its scene file does not hold, or records another load point or
    /// parameter value than the case's ([`Manifest::check_points`]).
    #[error("{path}: {field}: the manifest records {found}, but the case it names has {expected}")]
    Identity {
        /// The manifest.
        path: PathBuf,
        /// The point's field (`points[3].x`).
        field: String,
        /// What the scene file says, as written.
        expected: String,
        /// What the manifest says, as written.
        found: String,
    },
    /// The file is not a valid manifest; `field` names what is wrong.
    #[error("{path}: {field}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The field (`points[3].value`), or `toml`.
        field: String,
        /// What is wrong.
        message: String,
    },
}

fn valid_name(s: &str) -> bool {
    !s.is_empty() && s.len() <= 64 && s.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_')
}

impl Manifest {
    /// Reads and checks `path`.
    pub fn read(path: &Path) -> Result<Manifest, SweepError> {
        let io = |source| SweepError::Io { path: path.to_owned(), source };
        let bad = |field: &str, message: String| SweepError::Invalid { path: path.to_owned(), field: field.to_owned(), message };
        let text = match skelbench_scene::files::read_bounded_string(path, MAX_MANIFEST_BYTES) {
            Ok(text) => text,
            Err(skelbench_scene::files::ReadError::Io { source, .. }) => return Err(io(source)),
            Err(skelbench_scene::files::ReadError::TooLarge { size, .. }) => {
                return Err(bad("file", format!("{size} bytes; a sweep manifest is at most {MAX_MANIFEST_BYTES}")))
            }
            Err(e) => return Err(bad("file", e.reason())),
        };
        let m: Manifest = toml::from_str(&text).map_err(|e| bad("toml", e.message().to_owned()))?;
        m.check().map_err(|(f, msg)| bad(&f, msg))?;
        Ok(m)
    }

    /// The checks of [`Manifest::read`] on a parsed manifest: `(field, message)` of the first
    /// fault.
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.format != "skelbench-sweep" {
            return Err(("format".into(), format!("{:?}: must be \"skelbench-sweep\"", self.format)));
        }
        if self.version != 1 {
            return Err(("version".into(), format!("{}: this skelbench reads version 1", self.version)));
        }
        if !valid_name(&self.name) {
            return Err(("name".into(), format!("{:?}: must match [a-z0-9_]+ (at most 64)", self.name)));
        }
        for (i, (v, _)) in self.marks.iter().enumerate() {
            if !v.is_finite() {
                return Err((format!("marks[{i}]"), format!("{v}: must be finite")));
            }
        }
        if self.points.is_empty() {
            return Err(("points".into(), "no points; a sweep needs at least one".into()));
        }
        if self.points.len() > MAX_POINTS {
            return Err(("points".into(), format!("{} points; at most {MAX_POINTS}", self.points.len())));
        }
        for (i, p) in self.points.iter().enumerate() {
            let f = |k: &str| format!("points[{i}].{k}");
            if !valid_name(&p.scene) {
                return Err((f("scene"), format!("{:?}: must match [a-z0-9_]+", p.scene)));
            }
            if !valid_name(&p.load) {
                return Err((f("load"), format!("{:?}: must match [a-z0-9_]+", p.load)));
            }
            match self.kind {
                SweepKind::Curve => match p.value {
                    None => return Err((f("value"), "missing; a curve's points need a value".into())),
                    Some(v) if !v.is_finite() || (self.log_x && v <= 0.0) => {
                        return Err((f("value"), format!("{v}: must be finite{}", if self.log_x { " and > 0 (log_x)" } else { "" })))
                    }
                    _ => {}
                },
                SweepKind::Map => {
                    for (k, v) in [("x", p.x), ("y", p.y)] {
                        match v {
                            None => return Err((f(k), "missing; a map's points need x and y".into())),
                            Some(v) if !v.is_finite() => return Err((f(k), format!("{v}: must be finite"))),
                            _ => {}
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Checks that every point names a case of its scene and records that case's figures, so
    /// that a point is never scored against another case's reference: the scene (among
    /// `scenes`) and its load case exist, the step is one of the load's; a map point's `x`,
    /// `y` are the load's contact point; a curve point's `value` is the scene's Poisson's
    /// ratio (parameter `nu`), render vertex target (`render vertices (target)`) or the step's
    /// depth in mm (`depth`). Compared exactly, but the depth in mm to 1e-9 relative (the
    /// generator writes depth x 1000). Other parameters (derived geometry: wall thickness, hole
    /// spacing) are checked for scene, load and step only. `path` is the manifest, for
    /// messages.
    pub fn check_points(&self, path: &Path, scenes: &[&skelbench_scene::Scene]) -> Result<(), SweepError> {
        let differs = |field: String, expected: String, found: String| SweepError::Identity { path: path.to_owned(), field, expected, found };
        for (i, p) in self.points.iter().enumerate() {
            let f = |k: &str| format!("points[{i}].{k}");
            let Some(scene) = scenes.iter().find(|s| s.name == p.scene) else {
                continue; // Reported by the run as a scene not run.
            };
            let Some(load) = scene.load(&p.load) else {
                let names: Vec<&str> = scene.loads.iter().map(|l| l.name.as_str()).collect();
                return Err(differs(f("load"), format!("the load cases {names:?}"), format!("{:?}", p.load)));
            };
            let steps = load.kind.steps();
            if p.step >= steps {
                return Err(differs(f("step"), format!("{steps} steps in load {}", load.name), p.step.to_string()));
            }
            match self.kind {
                SweepKind::Map => {
                    for (k, v, want) in [("x", p.x, load.point.x), ("y", p.y, load.point.y)] {
                        if v != Some(want) {
                            return Err(differs(f(k), format!("{want} (load {} point)", load.name), format!("{v:?}")));
                        }
                    }
                }
                SweepKind::Curve => {
                    let v = p.value.unwrap_or(f64::NAN);
                    let want = match self.parameter.as_str() {
                        "nu" => Some(scene.material.poisson),
                        "render vertices (target)" => Some(scene.render.vertices as f64),
                        "depth" => match &load.kind {
                            skelbench_scene::LoadKind::Indent { depths } => Some(1e3 * depths[p.step]),
                            skelbench_scene::LoadKind::Force { .. } => None,
                        },
                        _ => None,
                    };
                    if let Some(want) = want {
                        let tol = if self.parameter == "depth" { 1e-9 * want.abs() } else { 0.0 };
                        let close = (v - want).abs() <= tol; // false for a NaN value
                        if !close {
                            return Err(differs(f("value"), format!("{want} ({} of scene {})", self.parameter, scene.name), v.to_string()));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The scene names of the points, each once, in order.
    pub fn scenes(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for p in &self.points {
            if !out.contains(&p.scene) {
                out.push(p.scene.clone());
            }
        }
        out
    }

    /// The parameter's axis label with its unit.
    pub fn axis_label(&self) -> String {
        if self.unit.is_empty() {
            self.parameter.clone()
        } else {
            format!("{} ({})", self.parameter, self.unit)
        }
    }
}

/// One method at one point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodPoint {
    /// `family/config`.
    pub method: String,
    /// Relative L2 field error over the surface (1 = predicting no motion).
    pub rel_l2: Option<f64>,
    /// Relative L2 error over the dent.
    pub dent_rel_l2: Option<f64>,
    /// Max error over the peak.
    pub max_error: Option<f64>,
    /// Anchor error (fraction of the peak).
    pub anchor: Option<f64>,
    /// `|F_M - F_R| / |F_R|` (indent steps).
    pub force_error: Option<f64>,
    /// Inverted surface triangles.
    pub inverted_triangles: usize,
    /// The method's median update time on the point's scene (s), when timed.
    pub median_update: Option<f64>,
    /// The method's p99.9 update time on the point's scene (s), when timed.
    pub p999_update: Option<f64>,
    /// Whether the method failed at this point ([module docs](self)).
    pub failed: bool,
    /// Why, if it failed.
    pub cause: Option<String>,
}

/// One point's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// The point as given.
    #[serde(flatten)]
    pub spec: PointSpec,
    /// Depth of the step (m), for an indent load.
    pub depth: Option<f64>,
    /// The reference's peak displacement at the step (m).
    pub reference_peak: Option<f64>,
    /// The reference's |force| at the step (N).
    pub reference_force: Option<f64>,
    /// The reference's estimated displacement error (max norm, fraction of the peak).
    pub reference_error: Option<f64>,
    /// The reference's estimated force error (fraction), for an indent load.
    pub reference_force_error: Option<f64>,
    /// Per method, in run order.
    pub methods: Vec<MethodPoint>,
}

/// A whole sweep's outcome.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepResult {
    /// The manifest.
    pub manifest: Manifest,
    /// Where it was read from.
    pub path: String,
    /// Method labels in run order.
    pub methods: Vec<String>,
    /// The failure threshold (vertex RMS, fraction of the peak).
    pub fail_above: f64,
    /// Per point, in manifest order.
    pub points: Vec<PointResult>,
    /// Wall time of the sweep's run (s).
    pub seconds: f64,
}

impl SweepResult {
    /// Failed points of `method`.
    pub fn failures_of(&self, method: &str) -> usize {
        self.points.iter().filter(|p| p.methods.iter().any(|m| m.method == method && m.failed)).count()
    }
}

fn first_build_failure(m: &MethodResult) -> Option<String> {
    m.failures.iter().find(|f| f.is(Stage::Build)).map(|f| format!("build: {}", f.cause))
}

/// The figures of every point of `manifest` from `suite`, a run over the sweep's scenes.
pub fn evaluate(manifest: &Manifest, path: &Path, suite: &SuiteResult, fail_above: f64) -> SweepResult {
    let mut points = Vec::new();
    for spec in &manifest.points {
        let scene = suite.scenes.iter().find(|s| s.scene == spec.scene);
        let reference = scene.and_then(|s| s.references.get(&spec.load));
        let rstep = reference.and_then(|r| r.steps.get(spec.step));
        let estimate = reference.and_then(|r| r.error_estimate.steps.get(spec.step));
        let missing = match (scene, reference, rstep) {
            (None, _, _) => Some(format!("scene {} was not run (no meshes/scenes/{}.toml?)", spec.scene, spec.scene)),
            (Some(s), None, _) => Some(
                s.failures
                    .iter()
                    .find(|f| f.load.as_deref() == Some(spec.load.as_str()) || f.load.is_none())
                    .map_or_else(|| format!("no load case {} with a reference", spec.load), |f| format!("reference: {}", f.cause)),
            ),
            (Some(_), Some(r), None) => Some(format!("step {} beyond the reference's {} steps", spec.step, r.steps.len())),
            _ => None,
        };
        let mut methods = Vec::new();
        for label in &suite.methods {
            let mr = scene.and_then(|s| s.methods.iter().find(|m| &m.label == label));
            let step = mr
                .and_then(|m| m.loads.iter().find(|l| l.load == spec.load))
                .and_then(|l| l.steps.iter().find(|st| st.step == spec.step));
            let cause = missing
                .clone()
                .or_else(|| mr.and_then(first_build_failure))
                .or_else(|| step.and_then(|st| st.failure.clone()))
                .or_else(|| step.is_none().then(|| "not evaluated".to_owned()));
            methods.push(MethodPoint {
                method: label.clone(),
                rel_l2: step.and_then(|st| st.field.map(|v| v.rel_l2)),
                dent_rel_l2: step.and_then(|st| st.field.map(|v| v.dent_rel_l2)),
                max_error: step.and_then(|st| st.field.map(|v| v.max)),
                anchor: step.and_then(|st| st.anchor_error),
                force_error: step.and_then(|st| st.force_error),
                inverted_triangles: step.map_or(0, |st| st.inverted_triangles),
                median_update: mr.and_then(|m| latency_of(m).map(|l| l.median)),
                p999_update: mr.and_then(|m| latency_of(m).map(|l| l.p999)),
                failed: cause.is_some(),
                cause,
            });
        }
        points.push(PointResult {
            spec: spec.clone(),
            depth: rstep.and_then(|s| s.depth),
            reference_peak: rstep.map(|s| s.peak_displacement),
            reference_force: rstep.map(|s| s.force.norm()),
            reference_error: estimate.map(|e| e.displacement_rel),
            reference_force_error: estimate.and_then(|e| e.force_rel),
            methods,
        });
    }
    SweepResult {
        manifest: manifest.clone(),
        path: path.display().to_string(),
        methods: suite.methods.clone(),
        fail_above,
        points,
        seconds: suite.seconds,
    }
}

/// The holes of a map sweep's scene seen from above: the face's size and each hole's x range
/// (m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopFace {
    /// `[Lx, Ly]` (m).
    pub size: [f64; 2],
    /// Each hole's `[x0, x1]` (m).
    pub holes: Vec<[f64; 2]>,
}

impl TopFace {
    /// The top face of `scene`.
    pub fn of(scene: &skelbench_scene::Scene) -> TopFace {
        TopFace {
            size: [scene.solid.size.x, scene.solid.size.y],
            holes: scene.solid.holes.iter().map(|h| [h.center.x - h.half_width(), h.center.x + h.half_width()]).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn manifest(kind: &str, points: &str) -> String {
        format!(
            "format = \"skelbench-sweep\"\nversion = 1\nname = \"t\"\ntitle = \"T\"\nparameter = \"p\"\nkind = \"{kind}\"\n{points}"
        )
    }

    fn read(text: &str) -> Result<Manifest, SweepError> {
        let dir = std::env::temp_dir().join(format!("skelbench-sweep-test-{}-{}", std::process::id(), text.len()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("sweep.toml");
        std::fs::write(&p, text).unwrap();
        let r = Manifest::read(&p);
        std::fs::remove_dir_all(&dir).unwrap();
        r
    }

    fn field_of(e: SweepError) -> String {
        match e {
            SweepError::Invalid { field, .. } => field,
            other => panic!("{other}"),
        }
    }

    #[test]
    fn reads_a_curve_and_a_map() {
        let m = read(&manifest("curve", "[[points]]\nscene = \"a\"\nload = \"indent\"\nstep = 1\nvalue = 0.3\n")).unwrap();
        assert_eq!(m.kind, SweepKind::Curve);
        assert_eq!(m.points[0].value, Some(0.3));
        let m = read(&manifest("map", "[[points]]\nscene = \"a\"\nload = \"l\"\nstep = 0\nx = 0.01\ny = 0.02\n")).unwrap();
        assert_eq!((m.points[0].x, m.points[0].y), (Some(0.01), Some(0.02)));
        assert_eq!(m.scenes(), vec!["a".to_owned()]);
    }

    #[test]
    fn refuses_bad_manifests_naming_the_field() {
        let p = "[[points]]\nscene = \"a\"\nload = \"l\"\nstep = 0\n";
        assert_eq!(field_of(read(&manifest("curve", p)).unwrap_err()), "points[0].value");
        assert_eq!(field_of(read(&manifest("map", &format!("{p}x = 0.1\n"))).unwrap_err()), "points[0].y");
        assert_eq!(field_of(read(&manifest("curve", &format!("{p}value = nan\n"))).unwrap_err()), "points[0].value");
        assert_eq!(field_of(read(&manifest("curve", "")).unwrap_err()), "toml", "points is required");
        assert_eq!(field_of(read(&manifest("line", &format!("{p}value = 1.0\n"))).unwrap_err()), "toml");
        assert_eq!(field_of(read(&manifest("curve", &format!("{p}value = 1.0\nvalu = 2.0\n"))).unwrap_err()), "toml");
        let bad_scene = "[[points]]\nscene = \"A B\"\nload = \"l\"\nstep = 0\nvalue = 1.0\n";
        assert_eq!(field_of(read(&manifest("curve", bad_scene)).unwrap_err()), "points[0].scene");
        let text = manifest("curve", &format!("{p}value = 1.0\n")).replace("version = 1", "version = 2");
        assert_eq!(field_of(read(&text).unwrap_err()), "version");
        let text = manifest("curve", &format!("{p}value = -1.0\n")).replace("kind", "log_x = true\nkind");
        assert_eq!(field_of(read(&text).unwrap_err()), "points[0].value");
    }
}
