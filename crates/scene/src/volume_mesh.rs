//! The volume mesh `meshes/NAME/volume/h{mm}mm.json` (format `skelbench-volume-mesh`, version 2,
//! documented at the end of `fem_reference/RESULTS.md`): linear tetrahedra of the scene's solid
//! with named boundary surfaces, written by the reference pipeline.
//!
//! A mesh depends on the scene's geometry only ([`crate::inputs::VOLUME_MESH_INPUTS`]):
//! [`VolumeMesh::read_for`] refuses one whose recorded `scene.inputs.geometry` digest differs
//! from the scene's as [`VolumeMeshError::Stale`], naming the changed field and the command
//! that regenerates it; a material or load change leaves it fresh. It is read here, beside the
//! render mesh and the references, so that every reader of a scene's files (the baselines,
//! `skelbench check` and `export`) shares it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::Point3;
use serde::Deserialize;
use crate::data_file::{DataFile, DataFileError};
use crate::inputs::{RecordedInputs, VOLUME_MESH_INPUTS};
use crate::reference::StaleInput;
use crate::{Scene, SceneFiles};

/// Why a volume mesh could not be used: a [`DataFileError`] of kind [`DataFile::VolumeMesh`].
pub type VolumeMeshError = DataFileError;

/// The kind of file this module reads.
const KIND: DataFile = DataFile::VolumeMesh;

/// The `format` string of a volume mesh file.
pub const VOLUME_MESH_FORMAT: &str = "skelbench-volume-mesh";
/// The only `version` this crate reads.
pub const VOLUME_MESH_VERSION: u64 = 2;
/// The element sizes the reference pipeline writes by default, as their file-name labels (mm).
pub const DEFAULT_SIZES_MM: [&str; 4] = ["10", "7", "5", "3.5"];

/// A validated linear tetrahedral mesh of a scene's solid.
#[derive(Debug, Clone)]
pub struct VolumeMesh {
    /// The file it was read from.
    pub path: PathBuf,
    /// The scene's name as recorded.
    pub scene_name: String,
    /// The inputs it was made from (`scene.inputs`: the geometry's digest and value).
    pub scene_inputs: RecordedInputs,
    /// Element size `H` (m).
    pub size: f64,
    /// Node positions (m).
    pub nodes: Vec<Point3<f64>>,
    /// Tetrahedra, positively oriented: `(b - a) x (c - a) . (d - a) > 0`.
    pub tetrahedra: Vec<[usize; 4]>,
    /// Boundary triangles per CAD surface group (`box.top`, `hole0.wall`, ...), outward normals.
    pub surfaces: BTreeMap<String, Vec<[usize; 3]>>,
}

#[derive(Deserialize)]
struct Header {
    format: String,
    version: u64,
}

#[derive(Deserialize)]
struct Stamp {
    name: String,
    inputs: RecordedInputs,
}

#[derive(Deserialize)]
struct VolumeMeshFile {
    scene: Stamp,
    element: String,
    size: f64,
    nodes: Vec<[f64; 3]>,
    tetrahedra: Vec<[usize; 4]>,
    surfaces: BTreeMap<String, Vec<[usize; 3]>>,
}

/// Relative tolerance between a volume mesh's recorded `size` (m) and the size its file name
/// says (`h3.5mm` is 0.0035 m): the label is in mm with few digits, the size a float in m.
pub const SIZE_TOLERANCE: f64 = 1e-9;

/// The element size (m) of a size label in mm (`"3.5"` is 0.0035 m), if it is a number.
pub fn size_of_label(size_mm: &str) -> Option<f64> {
    size_mm.parse::<f64>().ok().filter(|x| x.is_finite() && *x > 0.0).map(|x| x / 1e3)
}

/// `DIR/NAME/volume/h{label}mm.json` for the scene files `files` and the size label (`"3.5"`).
pub fn volume_mesh_path(files: &SceneFiles, size_mm: &str) -> PathBuf {
    files.mesh_dir.join("volume").join(format!("h{size_mm}mm.json"))
}

/// The command that regenerates the volume meshes of a scene.
pub fn regenerate_command(files: &SceneFiles) -> String {
    files.regenerate_command().replacen(" run ", " volume ", 1)
}

impl VolumeMesh {
    /// Reads the volume mesh of size label `size_mm` (`"5"` for `h5mm.json`) of `scene` and checks
    /// that it records that case (its `scene.name` the scene's, its `size` the label's, to
    /// [`SIZE_TOLERANCE`]; else [`VolumeMeshError::Invalid`] naming the field, both values)
    /// and that it is not stale: its recorded geometry digest is the scene's.
    pub fn read_for(scene: &Scene, files: &SceneFiles, size_mm: &str) -> Result<VolumeMesh, VolumeMeshError> {
        let path = volume_mesh_path(files, size_mm);
        if !crate::files::entry_exists(&path) {
            return Err(VolumeMeshError::Missing { file: path, kind: KIND, command: regenerate_command(files) });
        }
        let mesh = VolumeMesh::read(&path)?;
        // Identity before staleness: a mesh of another scene or size under this name is a
        // misplaced file (exit 2), not one to regenerate.
        if mesh.scene_name != scene.name {
            return Err(VolumeMeshError::Invalid {
                file: path,
                kind: KIND,
                field: "scene.name".into(),
                message: format!("the file records scene {:?}, but it is read for scene {:?} (a mesh of another scene under this name)", mesh.scene_name, scene.name),
            });
        }
        if let Some(expected) = size_of_label(size_mm) {
            if (mesh.size - expected).abs() > SIZE_TOLERANCE * expected {
                return Err(VolumeMeshError::Invalid {
                    file: path,
                    kind: KIND,
                    field: "size".into(),
                    message: format!("the file records element size {} m, but it is read for h{size_mm}mm, {expected} m (a mesh of another size under this name)", mesh.size),
                });
            }
        }
        match crate::inputs::changed(&mesh.scene_inputs, scene, None, VOLUME_MESH_INPUTS) {
            Ok(None) => {}
            Ok(Some(changed)) => {
                return Err(VolumeMeshError::Stale { file: path, kind: KIND, what: StaleInput::Scene, changed, command: regenerate_command(files) })
            }
            Err(field) => {
                return Err(VolumeMeshError::Invalid {
                    file: path,
                    kind: KIND,
                    field,
                    message: "missing: a volume mesh records the digest of its geometry".into(),
                })
            }
        }
        Ok(mesh)
    }

    /// Reads and validates the file at `path` (format, version, finite nodes, indices in range,
    /// positive orientation), without a scene check; a regular file of at most
    /// [`crate::files::MAX_VOLUME_MESH_BYTES`].
    pub fn read(path: impl AsRef<Path>) -> Result<VolumeMesh, VolumeMeshError> {
        let path = path.as_ref();
        let bytes = crate::files::read_bounded(path, crate::files::MAX_VOLUME_MESH_BYTES)
            .map_err(|e| VolumeMeshError::Io { file: path.to_owned(), kind: KIND, message: e.reason() })?;
        VolumeMesh::from_json_bytes(&bytes, path)
    }

    /// Validates JSON bytes as if read from `path`.
    pub fn from_json_bytes(bytes: &[u8], path: impl AsRef<Path>) -> Result<VolumeMesh, VolumeMeshError> {
        let file = path.as_ref();
        let io = |e: serde_json::Error| VolumeMeshError::Io { file: file.to_owned(), kind: KIND, message: e.to_string() };
        let invalid = |field: String, message: String| VolumeMeshError::Invalid { file: file.to_owned(), kind: KIND, field, message };
        let header: Header = serde_json::from_slice(bytes).map_err(io)?;
        if header.format != VOLUME_MESH_FORMAT {
            return Err(invalid("format".into(), format!("{:?}: unknown; expected {VOLUME_MESH_FORMAT:?}", header.format)));
        }
        if header.version == 1 {
            return Err(invalid("version".into(), format!("1: {}", crate::inputs::old_format_hint("volume mesh"))));
        }
        if header.version != VOLUME_MESH_VERSION {
            return Err(invalid("version".into(), format!("{}: unknown; this reader knows version {VOLUME_MESH_VERSION}", header.version)));
        }
        let raw: VolumeMeshFile = serde_json::from_slice(bytes).map_err(io)?;
        if raw.element != "tet4" {
            return Err(invalid("element".into(), format!("{:?}: only \"tet4\" is read", raw.element)));
        }
        if !(raw.size.is_finite() && raw.size > 0.0) {
            return Err(invalid("size".into(), format!("{}: must be finite and > 0", raw.size)));
        }
        let nodes: Vec<Point3<f64>> = raw.nodes.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect();
        if let Some(i) = nodes.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
            return Err(invalid(format!("nodes[{i}]"), "coordinates must be finite".into()));
        }
        if raw.tetrahedra.is_empty() {
            return Err(invalid("tetrahedra".into(), "a volume mesh needs tetrahedra".into()));
        }
        let n = nodes.len();
        for (t, tet) in raw.tetrahedra.iter().enumerate() {
            if let Some(&i) = tet.iter().find(|&&i| i >= n) {
                return Err(invalid(format!("tetrahedra[{t}]"), format!("node index {i} is out of range ({n} nodes)")));
            }
            let [a, b, c, d] = tet.map(|i| nodes[i]);
            let det = (b - a).cross(&(c - a)).dot(&(d - a));
            if !(det > 0.0) {
                return Err(invalid(format!("tetrahedra[{t}]"), format!("not positively oriented (6 V = {det:e} m^3)")));
            }
        }
        for (name, tris) in &raw.surfaces {
            for (k, tri) in tris.iter().enumerate() {
                if let Some(&i) = tri.iter().find(|&&i| i >= n) {
                    return Err(invalid(format!("surfaces.{name}[{k}]"), format!("node index {i} is out of range ({n} nodes)")));
                }
            }
        }
        Ok(VolumeMesh {
            path: file.to_owned(),
            scene_name: raw.scene.name,
            scene_inputs: raw.scene.inputs,
            size: raw.size,
            nodes,
            tetrahedra: raw.tetrahedra,
            surfaces: raw.surfaces,
        })
    }

    /// The nodes of the named surface groups, sorted, without repeats.
    pub fn surface_nodes<'a>(&self, names: impl IntoIterator<Item = &'a str>) -> Vec<usize> {
        let mut out: Vec<usize> = names
            .into_iter()
            .filter_map(|n| self.surfaces.get(n))
            .flat_map(|tris| tris.iter().flatten().copied())
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The triangles of surface group `name` (empty if the mesh has none).
    pub fn surface(&self, name: &str) -> &[[usize; 3]] {
        self.surfaces.get(name).map(Vec::as_slice).unwrap_or(&[])
    }

    /// Bytes held (nodes, tetrahedra, surfaces).
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * 24 + self.tetrahedra.len() * 32 + self.surfaces.values().map(|t| t.len() * 24).sum::<usize>()
    }
}
