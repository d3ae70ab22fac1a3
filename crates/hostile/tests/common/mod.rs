//! The default suite's `box` scene and the cheapest configuration of every method family.

#![allow(dead_code)]

use std::path::PathBuf;

use skelbench_method::{Method, MethodFactory};
use skelbench_scene::{RenderMesh, Scene, SceneFiles};

/// The scene `name` of the default suite and its render mesh.
pub fn scene(name: &str) -> (Scene, RenderMesh) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes/scenes").join(format!("{name}.toml"));
    let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    let files = SceneFiles::new(&path, &scene.name);
    let mesh = RenderMesh::read_for(&scene, &files).unwrap_or_else(|e| panic!("{e}"));
    (scene, mesh)
}

/// `(label, factory, config)` of the configurations tested: the three frame-skeleton presets,
/// the coarsest Green's functions, the coarsest, smallest-budget mass-spring network and the
/// coarsest rung of the subtraction peer.
pub fn configurations() -> Vec<(String, Box<dyn MethodFactory>, &'static str)> {
    let mut out: Vec<(String, Box<dyn MethodFactory>, &'static str)> = Vec::new();
    for preset in skelbench_frame::factory::PRESETS {
        out.push((format!("frame/{preset}"), Box::new(skelbench_frame::FrameFactory), preset));
    }
    out.push(("green/p1-h10mm".into(), Box::new(skelbench_baselines::GreenFactory), "p1-h10mm"));
    out.push(("mass-spring/h10mm-cg50".into(), Box::new(skelbench_baselines::MassSpringFactory), "h10mm-cg50"));
    out.push(("subtract/p2-h10mm-g5mm".into(), Box::new(skelbench_subtract::SubtractFactory), "p2-h10mm-g5mm"));
    out
}

/// Builds `config` of `factory`, panicking with the method's message.
pub fn build(factory: &dyn MethodFactory, config: &str, scene: &Scene, mesh: &RenderMesh) -> Box<dyn Method> {
    factory.build(scene, mesh, config).unwrap_or_else(|e| panic!("{}/{config}: {e}", factory.name()))
}
