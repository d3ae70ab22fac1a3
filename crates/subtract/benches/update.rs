//! `cargo bench -p skelbench-subtract`: the update of the subtraction peer's ladder on
//! `two_square_holes`, and in the same group, as the ratio's references, the frame-skeleton's
//! default reading (`frame/corrected`) and the closed-form half-space (`halfspace/sneddon`),
//! all under a 1 mm indentation whose contact point moves a little every update (so that the
//! bilinear weights and the near field change as on the suite's trajectory), and under the
//! 2 N `force` load. The tables come from the cache when present (the first run builds them).

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{BenchmarkId, Criterion};
use nalgebra::{Point2, Vector3};
use skelbench_baselines::HalfSpace;
use skelbench_method::{Method, ProbeLoad, ProbeState};
use skelbench_scene::{RenderMesh, Scene, SceneFiles};
use skelbench_subtract::SubtractFactory;

fn load() -> (Scene, RenderMesh) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes");
    let path = root.join("scenes/two_square_holes.toml");
    let scene = Scene::from_path(&path).expect("scene");
    let files = SceneFiles::new(&path, &scene.name);
    let mesh = RenderMesh::read_for(&scene, &files).expect("render mesh");
    (scene, mesh)
}

fn probe(i: u32, force: bool) -> ProbeState {
    let t = f64::from(i % 64) / 64.0;
    let point = Point2::new(0.05 + 0.002 * t, 0.03 + 0.001 * t);
    let load = if force { ProbeLoad::Force(Vector3::new(0.0, 0.0, -2.0 * (1.0 + 1e-3 * t))) } else { ProbeLoad::Depth(1e-3 * (1.0 + 1e-3 * t)) };
    ProbeState { point, load }
}

fn main() {
    let (scene, mesh) = load();
    let nv = mesh.vertices.len();
    let mut c = Criterion::default().configure_from_args();
    let mut g = c.benchmark_group("update");
    for config in ["p2-h10mm-g5mm", "p2-h7mm-g5mm", "p2-h7mm-g2.5mm", "p2-h5mm-g2.5mm"] {
        let mut m = SubtractFactory.build_subtract(&scene, &mesh, config, None).expect("build");
        for force in [false, true] {
            let mut i = 0u32;
            let name = format!("subtract/{config}/{}", if force { "force" } else { "indent" });
            g.bench_function(BenchmarkId::new(name, nv), |b| {
                b.iter(|| {
                    i = i.wrapping_add(1);
                    black_box(m.update(black_box(&probe(i, force))).expect("update").force)
                })
            });
        }
        println!("  subtract/{config}: {} vertices took the exact near field (radius {:.1} mm)", m.model.last_near, 1e3 * m.model.near_radius);
    }
    let mut half = HalfSpace::new(&scene, &mesh, true);
    let mut i = 0u32;
    g.bench_function(BenchmarkId::new("halfspace/sneddon/indent", nv), |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            black_box(half.update(&probe(i, false)).expect("update").0)
        })
    });
    let mut frame = skelbench_frame::FrameSkeleton::from_render_mesh(&scene, &mesh, skelbench_frame::Options::corrected()).expect("build");
    g.bench_function(BenchmarkId::new("frame/corrected/indent", nv), |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            black_box(frame.update(&probe(i, false)).expect("update").force)
        })
    });
    g.finish();
    c.final_summary();
}
