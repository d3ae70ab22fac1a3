//! Shared test fixtures: the default suite's scene files, render meshes and volume meshes.
//!
//! The suite is read from `meshes/` of the repository, or from `$SKELBENCH_MESHES` when set (a
//! folder of the same layout, for example an export of a committed revision).

#![allow(dead_code)]

use std::path::PathBuf;

use skelbench_scene::VolumeMesh;
use skelbench_scene::{RenderMesh, Scene, SceneFiles};

/// The folder holding `scenes/` and the scenes' generated files.
pub fn meshes() -> PathBuf {
    std::env::var_os("SKELBENCH_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes"))
}

/// Scene, its files and its render mesh.
pub fn scene(name: &str) -> (Scene, SceneFiles, RenderMesh) {
    let path = meshes().join("scenes").join(format!("{name}.toml"));
    let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    let files = SceneFiles::new(&path, &scene.name);
    let mesh = RenderMesh::read_for(&scene, &files).unwrap_or_else(|e| panic!("{e}"));
    (scene, files, mesh)
}

/// The volume mesh of size label `mm`.
pub fn volume(scene: &Scene, files: &SceneFiles, mm: &str) -> VolumeMesh {
    VolumeMesh::read_for(scene, files, mm).unwrap_or_else(|e| panic!("{e}"))
}

/// RMS of `|a - b|` over the vertices.
pub fn rms(a: &[nalgebra::Vector3<f64>], b: &[nalgebra::Vector3<f64>]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).norm_squared()).sum::<f64>() / a.len() as f64).sqrt()
}

/// Max of `|a - b|` over the vertices.
pub fn max_diff(a: &[nalgebra::Vector3<f64>], b: &[nalgebra::Vector3<f64>]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max)
}

/// Max of `|a|`.
pub fn peak(a: &[nalgebra::Vector3<f64>]) -> f64 {
    a.iter().map(|x| x.norm()).fold(0.0, f64::max)
}
