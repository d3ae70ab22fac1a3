//! Where the files of a scene live, and the command that regenerates them.
//!
//! For the scene file `DIR/scenes/NAME.toml` (the default suite: `meshes/scenes/NAME.toml`) the
//! reference pipeline writes `DIR/NAME/render_mesh.json` and `DIR/NAME/reference/LOAD.json`
//! (`fem_reference/RESULTS.md`). A scene file elsewhere keeps its outputs in `NAME/` beside it.

use std::path::{Path, PathBuf};

/// The files belonging to one scene.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneFiles {
    /// The scene file, as given.
    pub scene: PathBuf,
    /// The scene name.
    pub name: String,
    /// `DIR/NAME/`: the scene's generated files.
    pub mesh_dir: PathBuf,
}

impl SceneFiles {
    /// The files of the scene `name` read from `scene`.
    pub fn new(scene: impl AsRef<Path>, name: &str) -> SceneFiles {
        let scene = scene.as_ref().to_owned();
        let dir = scene.parent().map(Path::to_owned).unwrap_or_default();
        let base = if dir.file_name().is_some_and(|n| n == "scenes") {
            dir.parent().map(Path::to_owned).unwrap_or_default()
        } else {
            dir
        };
        SceneFiles { mesh_dir: base.join(name), scene, name: name.to_owned() }
    }

    /// `DIR/NAME/render_mesh.json`.
    pub fn render_mesh(&self) -> PathBuf {
        self.mesh_dir.join("render_mesh.json")
    }

    /// `DIR/NAME/reference/LOAD.json`.
    pub fn reference(&self, load: &str) -> PathBuf {
        self.mesh_dir.join("reference").join(format!("{load}.json"))
    }

    /// The command that (re)generates this scene's render mesh and references:
    /// `python -m fem_reference run meshes/scenes/NAME.toml` for the default suite (the path is
    /// written from `meshes/` on when the scene file lies in a `meshes/scenes` folder, so that
    /// it runs from the repository root; from `sweeps/` on for a sweep's scene,
    /// `sweeps/SWEEP/meshes/scenes/NAME.toml`), else with the scene path as given.
    pub fn regenerate_command(&self) -> String {
        regenerate_command(&self.scene)
    }
}

/// The regenerate command of the scene file `scene`; see [`SceneFiles::regenerate_command`].
pub fn regenerate_command(scene: &Path) -> String {
    let parts: Vec<_> = scene.components().collect();
    let n = parts.len();
    let shown = if n >= 3
        && parts[n - 3].as_os_str() == "meshes"
        && parts[n - 2].as_os_str() == "scenes"
    {
        let file = parts[n - 1].as_os_str().to_string_lossy();
        if n >= 5 && parts[n - 5].as_os_str() == "sweeps" {
            // A sweep's scene: sweeps/NAME/meshes/scenes/FILE, from the repository root.
            format!("sweeps/{}/meshes/scenes/{file}", parts[n - 4].as_os_str().to_string_lossy())
        } else {
            format!("meshes/scenes/{file}")
        }
    } else {
        scene.display().to_string()
    };
    format!("python -m fem_reference run {shown}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_suite_layout() {
        let f = SceneFiles::new("/repo/meshes/scenes/box.toml", "box");
        assert_eq!(f.render_mesh(), PathBuf::from("/repo/meshes/box/render_mesh.json"));
        assert_eq!(f.reference("force_center"), PathBuf::from("/repo/meshes/box/reference/force_center.json"));
        assert_eq!(f.regenerate_command(), "python -m fem_reference run meshes/scenes/box.toml");
    }

    #[test]
    fn sweep_scenes_keep_the_suite_layout_inside_their_sweep() {
        let f = SceneFiles::new("/repo/sweeps/wall/meshes/scenes/wall_03mm.toml", "wall_03mm");
        assert_eq!(f.render_mesh(), PathBuf::from("/repo/sweeps/wall/meshes/wall_03mm/render_mesh.json"));
        assert_eq!(f.regenerate_command(), "python -m fem_reference run sweeps/wall/meshes/scenes/wall_03mm.toml");
    }

    #[test]
    fn scene_outside_the_suite_keeps_outputs_beside_it() {
        let f = SceneFiles::new("work/mine.toml", "mine");
        assert_eq!(f.render_mesh(), PathBuf::from("work/mine/render_mesh.json"));
        assert_eq!(f.regenerate_command(), "python -m fem_reference run work/mine.toml");
    }
}
