//! Scene files of the skelbench suite, their validation, the geometry queries the solvers
//! need, and the readers of render meshes and finite-element reference results.
//!
//! - [`Scene`] (read with [`Scene::from_path`]): a validated `meshes/scenes/NAME.toml`, exactly
//!   as `meshes/scenes/SCHEMA.md` defines it; a bad file gives a [`SceneError`] whose one-line
//!   message names the file and the field.
//! - Geometry on [`Scene`]: [`Scene::contains`], [`Scene::segment_in_material`],
//!   [`Scene::holes_crossed`], [`Scene::nearest_hole_wall`], [`Scene::thinnest_wall`],
//!   [`Scene::feature_points`], [`Scene::clamped_faces`].
//! - [`RenderMesh`] (`meshes/NAME/render_mesh.json`) and [`SurfaceMesh`] (OBJ files).
//! - [`Reference`] (`meshes/NAME/reference/LOAD.json`), refused as stale when an input of the
//!   scene it depends on or the render mesh changed since it was computed.
//! - [`resolved`]: the validated scene, defaults filled in, as versioned JSON
//!   (`skelbench check --resolved`), which the Python reference pipeline reads instead of
//!   validating scene files itself.
//! - [`inputs`]: the digests of the scene sections each result file depends on.
//! - [`SceneFiles`]: where the files of a scene live and the command that regenerates them.
//! - [`limits`]: every bound (counts, names, file sizes), defined once and derived where one
//!   depends on another.
//! - [`files`]: the regular-file checks and size caps of every read, and atomic writes.
//!
//! Units are SI (m, N, Pa, kg, s); z is up; holes run along y.

pub mod data_file;
pub mod digest;
pub mod error;
pub mod face;
pub mod feature;
pub mod files;
pub mod geometry;
pub mod inputs;
pub mod layout;
pub mod limits;
pub mod obj;
pub mod reference;
pub mod render_mesh;
pub mod resolved;
pub mod scene;
pub mod spec;
mod surface;
pub mod validate;
pub mod volume_mesh;

pub use data_file::{DataFile, DataFileError};
pub use digest::sha256_hex;
pub use error::SceneError;
pub use face::Face;
pub use feature::{FeatureKind, FeaturePoint};
pub use geometry::{HoleExtent, HoleWallDistance, Wall, WallSide, GEOMETRY_TOLERANCE};
pub use layout::SceneFiles;
pub use obj::{ObjError, SurfaceMesh};
pub use reference::{Reference, ReferenceError, Step, StepError};
pub use render_mesh::{vertex_areas, MeshFeature, MeshLoadPoint, RenderMesh, RenderMeshError};
pub use surface::DEGENERATE_AREA;
pub use volume_mesh::{VolumeMesh, VolumeMeshError};
pub use scene::{
    Hole, HoleShape, Lame, Load, LoadKind, Material, Probe, ReferenceMeshing, Render, Scene, Solid,
    Support, SCHEMA_VERSION,
};
