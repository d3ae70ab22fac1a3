//! The update allocates nothing (the suite's counting allocator), in a test binary of its own:
//! the allocator counts every thread of the process, so no other test may run beside it.

use std::path::PathBuf;

use nalgebra::{Point2, Vector3};
use skelbench_method::{ProbeLoad, ProbeState};
use skelbench_scene::{RenderMesh, Scene, SceneFiles};
use skelbench_subtract::SubtractFactory;

#[global_allocator]
static ALLOCATOR: skelbench_suite::CountingAllocator = skelbench_suite::CountingAllocator;

fn scene(name: &str) -> (Scene, SceneFiles, RenderMesh) {
    let root = std::env::var_os("SKELBENCH_MESHES").map(PathBuf::from).unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes"));
    let path = root.join("scenes").join(format!("{name}.toml"));
    let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    let files = SceneFiles::new(&path, &scene.name);
    let mesh = RenderMesh::read_for(&scene, &files).unwrap_or_else(|e| panic!("{e}"));
    (scene, files, mesh)
}

/// Updates allocate nothing once built: the counting allocator's peak does not move over 200
/// updates of both load kinds at points all over the built cells.
#[test]
fn update_allocates_nothing() {
    let (scene, _, mesh) = scene("box");
    let points = [Point2::new(0.05, 0.03), Point2::new(0.0512, 0.0317)];
    let mut sc = scene.clone();
    sc.loads.truncate(1);
    sc.loads[0].point = points[0];
    let mut m = SubtractFactory.build_subtract(&sc, &mesh, "p2-h10mm-g5mm", Some(&points)).unwrap();
    let probes: Vec<ProbeState> = (0..200)
        .map(|i| {
            let t = i as f64 / 200.0;
            let p = Point2::new(0.05 + 0.0012 * t, 0.03 + 0.0017 * t);
            let load = if i % 2 == 0 { ProbeLoad::Depth(2.5e-4 + 7.5e-4 * t) } else { ProbeLoad::Force(Vector3::new(0.0, 0.0, -2.0 * t)) };
            ProbeState { point: p, load }
        })
        .collect();
    use skelbench_method::Method;
    m.update(&probes[0]).unwrap();
    let before = skelbench_suite::timing::reset_peak().expect("the counting allocator is installed");
    let mut total = 0.0;
    for p in &probes {
        let r = m.update(p).unwrap();
        total += r.force.z + r.displacements[0].z;
    }
    let peak = skelbench_suite::timing::peak_bytes().unwrap();
    println!("200 updates: peak heap {peak} bytes against {before} before (0 allocated); checksum {total:e}");
    assert_eq!(peak, before);
}

