//! `skelbench export`: a scene's render mesh or one of its volume meshes as a VTK XML
//! unstructured grid (`.vtu`, [`skelbench_report::vtu`]), readable by ParaView, VTK and meshio.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use skelbench_scene::VolumeMeshError;
use skelbench_scene::VolumeMesh;
use skelbench_report::vtu::{self, FieldValue, Grid};
use skelbench_scene::{RenderMesh, RenderMeshError, Scene, SceneFiles};

use crate::deform::scene_path;
use crate::outcome::Outcome;

#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("what").required(true).args(["render_mesh", "volume"]))]
pub struct ExportArgs {
    /// The scene: a scene file, or the name of one in ROOT/meshes/scenes.
    #[arg(value_name = "SCENE")]
    scene: String,
    /// Write the render mesh (meshes/NAME/render_mesh.json) to OUT.vtu: its triangles, with
    /// the cell data surface_id and the field data surface_names, scene and units.
    #[arg(long, value_name = "OUT.vtu")]
    render_mesh: Option<PathBuf>,
    /// Write the volume mesh of element size hXmm (meshes/NAME/volume/hXmm.json, e.g. h5mm) to
    /// OUT.vtu: its tetrahedra, then its boundary triangles with their surface_id.
    #[arg(long, num_args = 2, value_names = ["hXmm", "OUT.vtu"])]
    volume: Option<Vec<String>>,
    /// Repository root (default: found upwards from the current folder).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
}

pub fn export(args: ExportArgs) -> Result<Outcome> {
    let path = scene_path(&args.scene, args.root.clone())?;
    let scene = Scene::from_path(&path)?;
    let files = SceneFiles::new(&path, &scene.name);
    if let Some(out) = &args.render_mesh {
        let mesh = match RenderMesh::read_for(&scene, &files) {
            Ok(m) => m,
            Err(e @ (RenderMeshError::Missing { .. } | RenderMeshError::Stale { .. })) => {
                eprintln!("{e}");
                return Ok(Outcome::NeedsRegeneration);
            }
            Err(e) => bail!("{e}"),
        };
        let surface_id = mesh.triangle_surface.iter().map(|&s| s as i32).collect();
        let grid = Grid {
            points: &mesh.vertices,
            triangles: &mesh.triangles,
            cell_integers: vec![("surface_id", surface_id)],
            field: vec![
                ("scene".into(), FieldValue::Text(scene.name.clone())),
                ("units".into(), FieldValue::Text("m".into())),
                ("render_mesh_sha256".into(), FieldValue::Text(mesh.sha256.clone())),
                vtu::surface_names(&mesh.surfaces),
            ],
            ..Grid::default()
        };
        skelbench_scene::files::write_atomic(out, &vtu::write_vtu(&grid))?;
        println!("wrote {}", out.display());
    }
    if let Some(v) = &args.volume {
        let (label, out) = (&v[0], PathBuf::from(&v[1]));
        let Some(size_mm) = label.strip_prefix('h').and_then(|s| s.strip_suffix("mm")).filter(|s| skelbench_scene::volume_mesh::size_of_label(s).is_some()) else {
            bail!("--volume {label}: not an element size label hXmm (h5mm, h3.5mm)");
        };
        let mesh = match VolumeMesh::read_for(&scene, &files, size_mm) {
            Ok(m) => m,
            Err(e @ (VolumeMeshError::Missing { .. } | VolumeMeshError::Stale { .. })) => {
                eprintln!("{e}");
                return Ok(Outcome::NeedsRegeneration);
            }
            Err(e) => bail!("{e}"),
        };
        // The boundary triangles by surface, in the order of `surface_names` (sorted names).
        let names: Vec<String> = mesh.surfaces.keys().cloned().collect();
        let mut triangles = Vec::new();
        let mut surface_id = vec![-1; mesh.tetrahedra.len()];
        for (k, tris) in mesh.surfaces.values().enumerate() {
            triangles.extend_from_slice(tris);
            surface_id.extend(std::iter::repeat_n(k as i32, tris.len()));
        }
        let grid = Grid {
            points: &mesh.nodes,
            tetrahedra: &mesh.tetrahedra,
            triangles: &triangles,
            cell_integers: vec![("surface_id", surface_id)],
            field: vec![
                ("scene".into(), FieldValue::Text(scene.name.clone())),
                ("units".into(), FieldValue::Text("m".into())),
                ("element_size_m".into(), FieldValue::Reals { values: vec![mesh.size], components: 1 }),
                vtu::surface_names(&names),
            ],
            ..Grid::default()
        };
        skelbench_scene::files::write_atomic(&out, &vtu::write_vtu(&grid))?;
        println!("wrote {}", out.display());
    }
    Ok(Outcome::Ok)
}
