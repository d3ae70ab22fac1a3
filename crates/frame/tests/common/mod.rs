//! Shared helpers of the integration tests: the default suite's scenes and render meshes.
#![allow(dead_code)]

use std::path::PathBuf;

use skelbench_scene::{RenderMesh, Scene, SceneFiles};

/// The default suite (meshes/scenes/SCHEMA.md).
pub const SUITE: [&str; 5] = ["box", "one_square_hole", "one_round_hole", "two_square_holes", "two_round_holes"];

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Scene `name` of the default suite and its render mesh.
pub fn load(name: &str) -> (Scene, RenderMesh) {
    let path = root().join("meshes/scenes").join(format!("{name}.toml"));
    let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    let files = SceneFiles::new(&path, &scene.name);
    let mesh = RenderMesh::read_for(&scene, &files).unwrap_or_else(|e| panic!("{e}"));
    (scene, mesh)
}
