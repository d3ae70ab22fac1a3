//! Informational only (the accuracy comparison is a later issue's job): for every default scene
//! whose finite-element references exist, prints the frame-skeleton model's vertex error
//! (RMS and max over the render vertices, divided by the reference's peak displacement) and
//! force error for `paper`, `corrected` and `stiffness`, and the Duffing coefficients fitted to
//! the reference force-depth curve.
//!
//! Run: `cargo run --release -p skelbench-frame --example compare_reference`

use std::path::PathBuf;

use skelbench_frame::{Duffing, DuffingCoefficients, FrameSkeleton, Options, ProbeLoad, ProbeState};
use skelbench_scene::{LoadKind, Reference, RenderMesh, Scene, SceneFiles};

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    for name in ["box", "one_square_hole", "one_round_hole", "two_square_holes", "two_round_holes"] {
        let path = root.join("meshes/scenes").join(format!("{name}.toml"));
        let scene = Scene::from_path(&path).expect("scene");
        let files = SceneFiles::new(&path, &scene.name);
        let Ok(mesh) = RenderMesh::read_for(&scene, &files) else {
            println!("{name}: no render mesh");
            continue;
        };
        // Duffing coefficients fitted to the centred indent reference, where it exists.
        let fitted = Reference::read_for(&scene, &files, "indent_center", &mesh).ok().and_then(|r| {
            let samples: Vec<(f64, f64)> = r.steps.iter().filter_map(|s| s.depth.map(|d| (d, s.force.norm()))).collect();
            Duffing::fit(scene.probe.mass, &samples)
        });
        if let Some(f) = fitted {
            println!("{name}: Duffing fit to indent_center: w0^2 = {:.4e} 1/s^2, b = {:.4e} 1/(m^2 s^2)", f.w0_squared, f.b);
        }
        let mut presets = vec![("paper", Options::paper()), ("corrected", Options::corrected()), ("stiffness", Options::stiffness())];
        if let Some(f) = fitted {
            presets.push(("corrected+fit", Options::corrected().with_duffing(DuffingCoefficients::Given { w0_squared: f.w0_squared, b: f.b })));
        }
        for load in &scene.loads {
            let Ok(reference) = Reference::read_for(&scene, &files, &load.name, &mesh) else {
                println!("{name} {}: no reference yet", load.name);
                continue;
            };
            for (preset, options) in &presets {
                let mut model = match FrameSkeleton::from_render_mesh(&scene, &mesh, *options) {
                    Ok(m) => m,
                    Err(e) => {
                        println!("{name} {} {preset}: refused: {e}", load.name);
                        continue;
                    }
                };
                for step in &reference.steps {
                    let state = match (&load.kind, step.depth) {
                        (LoadKind::Indent { .. }, Some(d)) => ProbeState { point: load.point, load: ProbeLoad::Depth(d) },
                        (LoadKind::Force { force }, _) => ProbeState { point: load.point, load: ProbeLoad::Force(*force) },
                        _ => continue,
                    };
                    let r = model.update(&state).expect("update");
                    let peak = step.peak_displacement;
                    let errs: Vec<f64> = r.displacements.iter().zip(&step.displacement).map(|(a, b)| (a - b).norm()).collect();
                    let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt() / peak;
                    let max = errs.iter().copied().fold(0.0, f64::max) / peak;
                    let force = (r.force - step.force).norm() / step.force.norm();
                    println!(
                        "{name} {} depth {:?} {preset}: vertex error rms {rms:.3} max {max:.3} (of peak {peak:.3e} m); force error {force:.3}",
                        load.name, step.depth
                    );
                }
            }
        }
    }
}
