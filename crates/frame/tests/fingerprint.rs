//! A fingerprint of the model's outputs (every bit of every displacement and force) over the
//! suite's scenes, every preset, several contact points (moves and repeats) and both load kinds:
//! run it before and after a change that must not change results and compare the printed
//! lines (`cargo test -p skelbench-frame --test fingerprint -- --ignored --nocapture`). Ignored by
//! default: it only prints (the fingerprint depends on the CPU's kernel path, AVX2 or portable).

mod common;

use nalgebra::{Point2, Vector3};
use skelbench_frame::{factory::preset, factory::PRESETS, FrameSkeleton, ProbeLoad, ProbeState};

fn mix(h: &mut u64, x: f64) {
    *h ^= x.to_bits();
    *h = h.wrapping_mul(0x100000001b3);
}

#[test]
#[ignore]
fn fingerprint_of_every_preset() {
    for scene_name in ["box", "two_square_holes", "two_round_holes"] {
        let (scene, mesh) = common::load(scene_name);
        let s = scene.solid.size;
        let points = [
            Point2::new(0.5 * s.x, 0.5 * s.y),
            Point2::new(0.31 * s.x, 0.62 * s.y),
            Point2::new(0.5 * s.x, 0.5 * s.y),
            Point2::new(0.77 * s.x, 0.23 * s.y),
            Point2::new(0.0, 0.0),
        ];
        for name in PRESETS {
            let mut model = match FrameSkeleton::from_render_mesh(&scene, &mesh, preset(name).unwrap()) {
                Ok(m) => m,
                Err(e) => {
                    println!("{scene_name} {name}: {e}");
                    continue;
                }
            };
            let mut h = 0xcbf29ce484222325u64;
            for (i, &point) in points.iter().enumerate() {
                for load in [ProbeLoad::Depth(2e-4 + 1e-5 * i as f64), ProbeLoad::Depth(0.0), ProbeLoad::Force(Vector3::new(0.0, 0.0, -0.7)), ProbeLoad::Force(Vector3::new(0.05, -0.02, -0.5))] {
                    match model.update(&ProbeState { point, load }) {
                        Ok(r) => {
                            mix(&mut h, r.depth);
                            r.force.iter().for_each(|&x| mix(&mut h, x));
                            r.displacements.iter().for_each(|u| u.iter().for_each(|&x| mix(&mut h, x)));
                        }
                        Err(e) => mix(&mut h, e.to_string().len() as f64),
                    }
                }
            }
            println!("FINGERPRINT {scene_name} {name} {h:016x}");
        }
    }
}
