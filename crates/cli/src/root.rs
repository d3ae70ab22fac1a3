//! Finding the repository root: the nearest folder, from the current one upwards, that holds
//! `meshes/scenes`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// The folder of the default suite's scene files, relative to the root.
pub const SCENES_DIR: &str = "meshes/scenes";

/// `root` if given (it must hold `meshes/scenes`), else the nearest folder upwards from the
/// current directory that does.
pub fn find_root(root: Option<PathBuf>) -> Result<PathBuf> {
    if let Some(root) = root {
        if !root.join(SCENES_DIR).is_dir() {
            bail!("--root {}: no {SCENES_DIR} folder there", root.display());
        }
        return Ok(root);
    }
    let cwd = std::env::current_dir().context("cannot read the current directory")?;
    let mut dir: &Path = &cwd;
    let mut up = PathBuf::new();
    loop {
        if dir.join(SCENES_DIR).is_dir() {
            // Relative to the current directory, so that messages show `meshes/...` paths.
            return Ok(up);
        }
        up.push("..");
        match dir.parent() {
            Some(parent) => dir = parent,
            None => bail!(
                "no {SCENES_DIR} folder in {} or above; run inside the repository or pass --root",
                cwd.display()
            ),
        }
    }
}
