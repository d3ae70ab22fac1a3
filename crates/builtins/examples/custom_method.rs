//! How a researcher benchmarks a method of their own: implement `Method` and `MethodFactory`
//! (from `skelbench-method`) in a crate of their own, register the factory with the suite, and
//! run it: it is measured and reported exactly like the built-in methods.
//!
//! The method here is the linear-elastic half-space: Hertz's law for the force of the sphere
//! (`F = 4/3 E* sqrt(R) d^1.5`, `E* = E / (1 - nu^2)`) and Boussinesq's point-load solution for
//! the displacement of every render vertex. It knows nothing of the holes, the finite block or
//! the clamped bottom: a cheap lower bar that every model of the holed solid should beat.
//!
//! Run (from the repository root; writes `reports/example-custom/`):
//! `cargo run --release -p skelbench-builtins --example custom_method -- [SCENE] [OUT]`
//!
//! `cargo test -p skelbench-builtins --example custom_method` runs the test at the end (the
//! example is declared with `test = true`, so the workspace's `cargo test` runs it too): the
//! method is built and measured by the suite like a built-in one and the report is written.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{Point3, Vector3};
use skelbench_report::{report, run_info::RunInfo};
use skelbench_suite::{suite, SceneInput, Settings};
use skelbench_method::{Method, MethodError, MethodFactory, ProbeLoad, ProbeState, Response};
use skelbench_scene::{RenderMesh, Scene};

/// The factory: a name, its configurations, and `build` (the precompute).
struct HalfSpace;

/// The built method: what `build` precomputed and the buffer `update` fills.
struct HalfSpaceMethod {
    vertices: Vec<Point3<f64>>,
    top: f64,
    shear: f64,
    poisson: f64,
    e_star: f64,
    radius: f64,
    out: Vec<Vector3<f64>>,
}

impl MethodFactory for HalfSpace {
    fn name(&self) -> &str {
        "halfspace"
    }

    fn configurations(&self) -> Vec<String> {
        vec!["hertz".into()]
    }

    fn build(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        if config != "hertz" {
            return Err(MethodError::UnknownConfiguration { method: "halfspace".into(), config: config.into(), offered: "hertz".into() });
        }
        let (e, nu) = (scene.material.young, scene.material.poisson);
        Ok(Box::new(HalfSpaceMethod {
            vertices: mesh.vertices.clone(),
            top: scene.solid.size.z,
            shear: e / (2.0 * (1.0 + nu)),
            poisson: nu,
            e_star: e / (1.0 - nu * nu),
            radius: scene.probe.radius,
            out: vec![Vector3::zeros(); mesh.vertices.len()],
        }))
    }
}

/// Updates of [`HalfSpaceMethod`] so far (the test checks that the suite called this method).
static UPDATES: AtomicUsize = AtomicUsize::new(0);

impl Method for HalfSpaceMethod {
    fn update(&mut self, probe: &ProbeState) -> Result<Response<'_>, MethodError> {
        UPDATES.fetch_add(1, Ordering::Relaxed);
        // Force on the body (pressing down) and the depth.
        let (push, depth, reported) = match probe.load {
            ProbeLoad::Depth(d) if d.is_finite() && d >= 0.0 => {
                let f = 4.0 / 3.0 * self.e_star * self.radius.sqrt() * d.powf(1.5);
                (f, d, Vector3::new(0.0, 0.0, f))
            }
            ProbeLoad::Force(f) if f.iter().all(|x| x.is_finite()) => {
                let p = (-f.z).max(0.0);
                (p, (p / (4.0 / 3.0 * self.e_star * self.radius.sqrt())).powf(2.0 / 3.0), f)
            }
            _ => return Err(MethodError::BadProbe { method: "halfspace/hertz".into(), cause: "non-finite or negative load".into() }),
        };
        // Boussinesq: a point force P into the half-space at the contact point.
        let c = push / (4.0 * std::f64::consts::PI * self.shear);
        let nu = self.poisson;
        for (u, p) in self.out.iter_mut().zip(&self.vertices) {
            let (dx, dy, z) = (p.x - probe.point.x, p.y - probe.point.y, (self.top - p.z).max(0.0));
            let r = (dx * dx + dy * dy).sqrt();
            let rho = (r * r + z * z).sqrt().max(self.radius);
            let uz = c * (2.0 * (1.0 - nu) / rho + z * z / rho.powi(3));
            let ur = c * (r * z / rho.powi(3) - (1.0 - 2.0 * nu) * r / (rho * (rho + z)));
            let (cx, cy) = if r > 0.0 { (dx / r, dy / r) } else { (0.0, 0.0) };
            *u = Vector3::new(ur * cx, ur * cy, -uz);
        }
        Ok(Response { force: reported, depth, displacements: &self.out })
    }

    fn memory_bytes(&self) -> usize {
        (self.vertices.len() + self.out.len()) * 24
    }
}

/// Runs the suite on `scene_name` with the example's method beside `frame/stiffness` and
/// writes the report into `out`.
fn run(root: &Path, scene_name: &str, out: &Path, settings: Settings) -> Result<suite::SuiteResult, Box<dyn std::error::Error>> {
    let path = root.join("meshes/scenes").join(format!("{scene_name}.toml"));
    let scene = Scene::from_path(&path)?;
    let inputs = vec![SceneInput::read(scene, &path)];

    // The one line that adds a method to the suite (beside the frame-skeleton here; the
    // built-ins, `skelbench_builtins::registry()`, hold a half-space family of their own, and a
    // family's name must be unique in a registry).
    let registry = skelbench_suite::Registry::new().with(skelbench_frame::FrameFactory).with(HalfSpace);

    let entries = suite::select(&registry, &["halfspace".into(), "frame/stiffness".into()], &[])?;
    let result = suite::run(&inputs, &entries, &settings);
    let info = RunInfo::collect(&std::env::args().collect::<Vec<_>>(), root);
    report::write(out, &result, &info, &[], true)?;
    Ok(result)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let scene_name = args.next().unwrap_or_else(|| "one_square_hole".into());
    let out = PathBuf::from(args.next().unwrap_or_else(|| "reports/example-custom".into()));
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let settings = Settings { vertices_dir: Some(out.clone()), ..Settings::default() };
    let result = run(&root, &scene_name, &out, settings)?;
    print!("{}", report::headline(&result).markdown());
    println!("report: {}", out.join("index.html").display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The example's method goes through the suite as a built-in one does: built, every load
    /// step scored, timed over the trajectory, in the report; and it is this file's method (its
    /// update counter moved), below what predicting no motion scores on `box`.
    #[test]
    fn the_custom_method_is_measured_and_reported() {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
        let out = std::env::temp_dir().join(format!("skelbench-custom-method-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let settings = Settings {
            trajectory: skelbench_suite::timing::TrajectorySpec { updates: 1000, warmup: 10, hold: 10, rounds: 1 },
            ..Settings::default()
        };
        let before = UPDATES.load(Ordering::Relaxed);
        let result = run(&root, "box", &out, settings).unwrap();
        let updates = UPDATES.load(Ordering::Relaxed) - before;
        let m = result.scenes[0].methods.iter().find(|m| m.label == "halfspace/hertz").expect("the example's method in the result");
        println!(
            "halfspace/hertz (the example's): {updates} updates, {}/{} steps, rel L2 mean {:?}, force error mean {:?}",
            m.summary.steps_evaluated, m.summary.steps_total, m.summary.rel_l2_mean, m.summary.force_error_mean
        );
        assert!(updates >= 1000, "the suite called the example's update {updates} times");
        assert!(m.failures.is_empty(), "{:?}", m.failures);
        assert_eq!(m.summary.steps_evaluated, m.summary.steps_total);
        let rel = m.summary.rel_l2_mean.unwrap();
        assert!(rel.is_finite() && rel < 1.0, "relative L2 {rel} not below no model (1)");
        assert!(m.timing.is_some(), "not timed");
        let html = std::fs::read_to_string(out.join("index.html")).unwrap();
        assert!(html.contains("halfspace/hertz") && html.contains("frame/stiffness"));
        std::fs::remove_dir_all(&out).unwrap();
    }
}
