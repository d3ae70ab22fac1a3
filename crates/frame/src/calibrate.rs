//! Calibration of the frame-skeleton to the reference, on a training set of load cases, and
//! the calibrated method family `frame-cal`: a family that trains
//! ([`skelbench_method::MethodFactory::train`]), run by the suite like any other.
//!
//! Two fits per scene and base preset (`corrected`, `stiffness`):
//! 1. **Duffing coefficients.** The contact law `|F| = m (w0^2 D + 0.75 b D^3)` (paper eq. 1,
//!    [`crate::Duffing`]) is linear in `w0^2` and `b`, so the least-squares fit to the
//!    training `indent` loads' reference `(depth, |force|)` pairs is the solution of the 2x2
//!    normal equations ([`crate::Duffing::fit`]). With fewer than two training depths,
//!    or a fit with `w0^2 <= 0`, the linear law `b = 0` is fitted instead (one normal equation).
//! 2. **Effective section stiffness.** With the derived section (`G = E / (2 (1 + nu))`,
//!    geometric `I`, `J`, `A`), every bar and fixed-end compliance of the skeleton is
//!    proportional to `1 / E`: scaling the modulus the skeleton sees by `s` scales its
//!    displacement field (at a given force) by `1 / s`. The factor `s` is fitted to the training
//!    loads' reference displacements by least squares on `c = 1 / s`:
//!    `c = sum <u_1, u_R> / sum <u_1, u_1>` over every training step and every render vertex
//!    outside the probe's footprint (where the local-deformation rule sets the displacement,
//!    independent of `s`), `u_1` the field at `s = 1` with the fitted Duffing law. One
//!    correction step is taken with the model rebuilt at the fitted `s`.
//!
//! The calibrated models are built through the public API alone: the scene's Young's modulus
//! multiplied by `s` (an effective section stiffness `sEI`, `sGA`, `sGJ`) and
//! `Options::with_duffing(DuffingCoefficients::Given { .. })`.

use std::time::Instant;

use nalgebra::Vector3;
use serde::Serialize;
use skelbench_method::{Cell, Method, MethodError, MethodFactory, Parameter, Response, Trained, TrainingCase as Case};
use skelbench_scene::{LoadKind, RenderMesh, Scene};

use crate::{factory::preset, Duffing, DuffingCoefficients, FrameSkeleton, Options, ProbeLoad, ProbeState};

/// The base presets that `frame-cal` calibrates.
pub const CALIBRATED_PRESETS: [&str; 2] = ["corrected", "stiffness"];

/// A fitted Duffing law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DuffingFit {
    /// `w0^2` (1/s^2).
    pub w0_squared: f64,
    /// `b` (1/(m^2 s^2)).
    pub b: f64,
    /// Whether the cubic term was fitted (`false`: the linear law `b = 0`).
    pub cubic: bool,
    /// Number of `(depth, force)` samples.
    pub samples: usize,
}

/// The calibration of one base preset on one scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// The scene.
    pub scene: String,
    /// The base preset (`corrected` or `stiffness`).
    pub base: String,
    /// The fitted Duffing law, if the training set has indentation depths.
    pub duffing: Option<DuffingFit>,
    /// The fitted factor `s` on the modulus the skeleton sees (dimensionless).
    pub young_scale: f64,
    /// Training load cases.
    pub train: Vec<String>,
    /// Held-out load cases.
    pub held_out: Vec<String>,
    /// Wall time of the calibration (s).
    pub seconds: f64,
}

impl Calibration {
    /// The options and scene of the calibrated model.
    pub fn model_inputs(&self, scene: &Scene) -> (Scene, Options) {
        let mut options = preset(&self.base).expect("a calibrated base is a preset");
        if let Some(d) = self.duffing {
            options = options.with_duffing(DuffingCoefficients::Given { w0_squared: d.w0_squared, b: d.b });
        }
        let mut scaled = scene.clone();
        scaled.material.young *= self.young_scale;
        (scaled, options)
    }
}

/// Least-squares `c` minimising `sum |c a_i - b_i|^2`: `sum <a, b> / sum <a, a>`; `None` if `a`
/// is zero.
pub fn fit_scale(pairs: &[(&[Vector3<f64>], &[Vector3<f64>])]) -> Option<f64> {
    let (mut ab, mut aa) = (0.0, 0.0);
    for (a, b) in pairs {
        for (x, y) in a.iter().zip(b.iter()) {
            ab += x.dot(y);
            aa += x.dot(x);
        }
    }
    (aa > 0.0 && ab.is_finite()).then(|| ab / aa)
}

/// The Duffing law fitted to `(depth m, |force| N)` samples with probe mass `mass` (kg); see the
/// module documentation.
pub fn fit_duffing(mass: f64, samples: &[(f64, f64)]) -> Option<DuffingFit> {
    let distinct = {
        let mut d: Vec<f64> = samples.iter().map(|s| s.0).filter(|&d| d > 0.0).collect();
        d.sort_by(f64::total_cmp);
        d.dedup();
        d.len()
    };
    if distinct >= 2 {
        if let Some(f) = Duffing::fit(mass, samples) {
            if f.w0_squared > 0.0 && f.w0_squared.is_finite() && f.b.is_finite() {
                return Some(DuffingFit { w0_squared: f.w0_squared, b: f.b, cubic: true, samples: samples.len() });
            }
        }
    }
    // Linear law: |F| / m = w0^2 D.
    let (num, den) = samples.iter().fold((0.0, 0.0), |(n, d), &(x, f)| (n + x * f / mass, d + x * x));
    (den > 0.0 && num > 0.0).then(|| DuffingFit { w0_squared: num / den, b: 0.0, cubic: false, samples: samples.len() })
}

fn probe_states(case: &Case) -> Vec<(ProbeState, usize)> {
    match &case.load.kind {
        LoadKind::Force { force } => vec![(ProbeState { point: case.load.point, load: ProbeLoad::Force(*force) }, 0)],
        LoadKind::Indent { depths } => depths
            .iter()
            .enumerate()
            .map(|(s, &d)| (ProbeState { point: case.load.point, load: ProbeLoad::Depth(d) }, s))
            .collect(),
    }
}

/// Vertices outside the probe footprint of `case` (horizontal distance from the load point at
/// least the probe radius, or not on the top face).
fn outside_footprint(scene: &Scene, mesh: &RenderMesh, case: &Case) -> Vec<bool> {
    let lz = scene.solid.size.z;
    let r = scene.probe.radius;
    let tol = 1e-9 * scene.solid.size.norm();
    mesh.vertices
        .iter()
        .map(|p| {
            let rho = ((p.x - case.load.point.x).powi(2) + (p.y - case.load.point.y).powi(2)).sqrt();
            (p.z - lz).abs() > tol || rho >= r
        })
        .collect()
}

fn masked_fields(
    scene: &Scene,
    mesh: &RenderMesh,
    options: Options,
    cases: &[Case],
) -> Result<Vec<(Vec<Vector3<f64>>, Vec<Vector3<f64>>)>, String> {
    let mut model = FrameSkeleton::from_render_mesh(scene, mesh, options).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    for case in cases {
        let mask = outside_footprint(scene, mesh, case);
        for (state, s) in probe_states(case) {
            let r = model.update(&state).map_err(|e| format!("{}: {e}", case.load.name))?;
            let keep = |u: &[Vector3<f64>]| -> Vec<Vector3<f64>> {
                u.iter().zip(&mask).map(|(x, &m)| if m { *x } else { Vector3::zeros() }).collect()
            };
            out.push((keep(r.displacements), keep(&case.reference.steps[s].displacement)));
        }
    }
    Ok(out)
}

/// Calibrates preset `base` on `scene` with the training cases `train` (see the module
/// documentation); `held_out` only names the rest for the report.
pub fn calibrate(
    scene: &Scene,
    mesh: &RenderMesh,
    base: &str,
    train: &[Case],
    held_out: &[String],
) -> Result<Calibration, String> {
    let start = Instant::now();
    let mut options = preset(base).ok_or_else(|| format!("{base} is not a frame preset"))?;
    if train.is_empty() {
        return Err("no training load cases".into());
    }
    let samples: Vec<(f64, f64)> = train
        .iter()
        .filter(|c| matches!(c.load.kind, LoadKind::Indent { .. }))
        .flat_map(|c| c.reference.steps.iter().filter_map(|s| s.depth.map(|d| (d, s.force.norm()))))
        .collect();
    let duffing = if samples.is_empty() { None } else { fit_duffing(scene.probe.mass, &samples) };
    if let Some(d) = duffing {
        options = options.with_duffing(DuffingCoefficients::Given { w0_squared: d.w0_squared, b: d.b });
    }
    let mut scale = 1.0;
    for _ in 0..2 {
        let mut scaled = scene.clone();
        scaled.material.young *= scale;
        let fields = masked_fields(&scaled, mesh, options, train)?;
        let pairs: Vec<(&[Vector3<f64>], &[Vector3<f64>])> = fields.iter().map(|(a, b)| (a.as_slice(), b.as_slice())).collect();
        let c = fit_scale(&pairs).ok_or("the model's training displacements are zero")?;
        if !(c > 0.0 && c.is_finite()) {
            return Err(format!("the fitted compliance factor {c} is not positive"));
        }
        scale /= c;
    }
    Ok(Calibration {
        scene: scene.name.clone(),
        base: base.to_owned(),
        duffing,
        young_scale: scale,
        train: train.iter().map(|c| c.load.name.clone()).collect(),
        held_out: held_out.to_vec(),
        seconds: start.elapsed().as_secs_f64(),
    })
}

impl Calibration {
    /// The record the report shows: the fitted Duffing coefficients and modulus factor, with
    /// the uncalibrated reading as the baseline.
    pub fn record(&self) -> skelbench_method::Training {
        let number = |v: Option<f64>| v.map_or(Cell::None, Cell::Number);
        let d = self.duffing;
        let parameters = vec![
            Parameter {
                name: "w0^2 (1/s^2)".into(),
                value: d.map(|d| d.w0_squared),
                csv: Some(d.map_or("-".into(), |d| format!("{:.4e}", d.w0_squared))),
                page: Some(number(d.map(|d| d.w0_squared))),
            },
            Parameter {
                name: "b (1/(m^2 s^2))".into(),
                value: d.map(|d| d.b),
                csv: Some(d.map_or("-".into(), |d| format!("{:.4e}{}", d.b, if d.cubic { "" } else { " (linear fit)" }))),
                page: Some(number(d.map(|d| d.b))),
            },
            Parameter {
                name: "fit".into(),
                value: None,
                csv: None,
                page: Some(d.map_or(Cell::None, |d| Cell::Text(if d.cubic { "cubic" } else { "linear" }.into()))),
            },
            Parameter {
                name: "modulus factor s".into(),
                value: Some(self.young_scale),
                csv: Some(format!("{:.4}", self.young_scale)),
                page: Some(Cell::Text(format!("{:.4}", self.young_scale))),
            },
        ];
        skelbench_method::Training {
            scene: self.scene.clone(),
            method: format!("{FAMILY}/{}", self.base),
            baseline: Some(format!("frame/{}", self.base)),
            parameters,
            train: self.train.clone(),
            held_out: self.held_out.clone(),
            seconds: self.seconds,
            detail: serde_json::to_value(self).expect("a calibration serializes"),
            note: NOTE.into(),
        }
    }
}

/// What the calibration fits, for the note under the report's calibration tables.
pub const NOTE: &str = "frame-cal fits, per scene, the Duffing coefficients (linear least squares on the training indent loads' reference force-depth pairs) and a factor s on the modulus the skeleton sees (an effective section stiffness, least squares on the training loads' displacements), for the corrected and stiffness readings. Training loads are those whose name contains the --train text; the error columns are over the held-out loads only.";

/// The family name of the calibrated frame-skeleton.
pub const FAMILY: &str = "frame-cal";

/// The calibrated frame-skeleton: family `frame-cal`, configurations [`CALIBRATED_PRESETS`]. It
/// trains ([`MethodFactory::train`]: [`calibrate`] on the training load cases); `build` without
/// training is `NotApplicable`.
#[derive(Debug, Clone, Copy, Default)]
pub struct CalibratedFrameFactory;

fn check_config(config: &str) -> Result<(), MethodError> {
    if CALIBRATED_PRESETS.contains(&config) {
        Ok(())
    } else {
        Err(MethodError::UnknownConfiguration { method: FAMILY.into(), config: config.into(), offered: CALIBRATED_PRESETS.join(", ") })
    }
}

impl MethodFactory for CalibratedFrameFactory {
    fn name(&self) -> &str {
        FAMILY
    }

    fn configurations(&self) -> Vec<String> {
        CALIBRATED_PRESETS.iter().map(|s| s.to_string()).collect()
    }

    fn build(&self, _scene: &Scene, _mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        check_config(config)?;
        Err(MethodError::NotApplicable {
            method: format!("{FAMILY}/{config}"),
            cause: "needs training: it is calibrated on a scene's training load cases first".into(),
        })
    }

    fn needs_training(&self) -> bool {
        true
    }

    fn train(&self, scene: &Scene, mesh: &RenderMesh, config: &str, train: &[Case<'_>], held_out: &[String]) -> Result<Trained, MethodError> {
        check_config(config)?;
        let calibration = calibrate(scene, mesh, config, train, held_out)
            .map_err(|cause| MethodError::Failed { method: format!("{FAMILY}/{config}"), cause })?;
        Ok(Trained { record: calibration.record(), factory: Box::new(Fitted { calibration }) })
    }
}

/// The factory of one calibrated configuration on one scene.
struct Fitted {
    calibration: Calibration,
}

impl MethodFactory for Fitted {
    fn name(&self) -> &str {
        FAMILY
    }

    fn configurations(&self) -> Vec<String> {
        vec![self.calibration.base.clone()]
    }

    fn build(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        let method = format!("{FAMILY}/{config}");
        if config != self.calibration.base || scene.name != self.calibration.scene {
            return Err(MethodError::NotApplicable {
                method,
                cause: format!("calibrated for {}/{}, not this scene and reading", self.calibration.scene, self.calibration.base),
            });
        }
        let (scaled, options) = self.calibration.model_inputs(scene);
        let model = FrameSkeleton::from_render_mesh(&scaled, mesh, options)
            .map_err(|e| MethodError::NotApplicable { method: method.clone(), cause: e.to_string() })?;
        Ok(Box::new(Calibrated { model, method }))
    }
}

struct Calibrated {
    model: FrameSkeleton,
    method: String,
}

impl Method for Calibrated {
    fn update(&mut self, probe: &ProbeState) -> Result<Response<'_>, MethodError> {
        let method = &self.method;
        self.model.update(probe).map_err(|e| MethodError::Failed { method: method.clone(), cause: e.to_string() })
    }
    fn memory_bytes(&self) -> usize {
        self.model.memory_bytes()
    }
    fn work(&self) -> Option<skelbench_method::Work> {
        Some(self.model.work())
    }
    fn build_work(&self) -> Option<skelbench_method::Work> {
        Some(self.model.build_work())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn scale_fit_by_hand() {
        // a = (1,0,0), (0,2,0); b = (2,0,0), (0,3,1): <a,b> = 2 + 6 = 8, <a,a> = 1 + 4 = 5.
        let a = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 2.0, 0.0)];
        let b = [Vector3::new(2.0, 0.0, 0.0), Vector3::new(0.0, 3.0, 1.0)];
        assert_relative_eq!(fit_scale(&[(&a, &b)]).unwrap(), 1.6);
        assert!(fit_scale(&[(&[Vector3::zeros()], &b[..1])]).is_none());
    }

    #[test]
    fn duffing_fit_recovers_a_cubic_law_and_falls_back_to_linear() {
        let (m, w, b) = (0.2, 5.0e4, 2.0e10);
        let law = |d: f64| m * (w * d + 0.75 * b * d * d * d);
        let samples: Vec<(f64, f64)> = [2.5e-4, 5e-4, 1e-3].iter().map(|&d| (d, law(d))).collect();
        let f = fit_duffing(m, &samples).unwrap();
        assert!(f.cubic);
        assert_relative_eq!(f.w0_squared, w, max_relative = 1e-9);
        assert_relative_eq!(f.b, b, max_relative = 1e-9);
        // One depth: the linear law through it.
        let f = fit_duffing(m, &[(1e-3, 2.0)]).unwrap();
        assert!(!f.cubic);
        assert_relative_eq!(f.w0_squared, 2.0 / (m * 1e-3), max_relative = 1e-12);
    }
}
