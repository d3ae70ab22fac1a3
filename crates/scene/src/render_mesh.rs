//! The render mesh `meshes/NAME/render_mesh.json` (format `skelbench-render-mesh`, version 2,
//! documented in `fem_reference/RESULTS.md`): the surface triangulation of the scene's CAD
//! solid whose vertices every method must displace. It records the digests of the inputs it was
//! made from ([`crate::inputs::RENDER_MESH_INPUTS`]: geometry, render, load points) and is
//! stale when one of them changed.

use std::path::{Path, PathBuf};

use nalgebra::Point3;
use serde::Deserialize;

use crate::data_file::{DataFile, DataFileError};
use crate::digest::sha256_hex;
use crate::feature::FeatureKind;
use crate::inputs::{RecordedInputs, RENDER_MESH_INPUTS};
use crate::layout::SceneFiles;
use crate::reference::StaleInput;
use crate::scene::Scene;
use crate::surface;

/// The `format` string of a render mesh file.
pub const RENDER_MESH_FORMAT: &str = "skelbench-render-mesh";
/// The only render mesh `version` this crate reads.
pub const RENDER_MESH_VERSION: u64 = 2;
/// Dimensionless tolerance of feature positions: a feature may lie `FEATURE_TOLERANCE * d` (m)
/// from its vertex and from the scene's feature point, with `d` the larger of the mesh's
/// bounding-box diagonal and the scene's largest side. JSON floats carry 9 or more significant
/// digits, so this leaves room for rounding and nothing else.
pub const FEATURE_TOLERANCE: f64 = 1e-7;

/// A validated render mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderMesh {
    /// The file it was read from.
    pub path: PathBuf,
    /// SHA-256 (hex) of the file's bytes, which reference results record.
    pub sha256: String,
    /// The scene it was made for.
    pub scene_name: String,
    /// The inputs it was made from (`scene.inputs`: digest and value of each of
    /// [`crate::inputs::RENDER_MESH_INPUTS`]).
    pub scene_inputs: RecordedInputs,
    /// Vertex positions (m).
    pub vertices: Vec<Point3<f64>>,
    /// Zero-based vertex indices, counter-clockwise seen from outside the material.
    pub triangles: Vec<[usize; 3]>,
    /// For each triangle, its index into [`RenderMesh::surfaces`].
    pub triangle_surface: Vec<usize>,
    /// CAD surface groups (`box.bottom`, ..., `hole0.wall`, `hole1.x0`, ...).
    pub surfaces: Vec<String>,
    /// Feature points, each an exact mesh vertex, in the order of [`Scene::feature_points`].
    pub features: Vec<MeshFeature>,
    /// The vertex count the scene asked for.
    pub target_vertices: Option<u64>,
    /// The mesher's element size (m).
    pub mesh_size: Option<f64>,
    /// The scene's load points embedded as top-face vertices (empty in meshes written before
    /// the key existed).
    pub load_points: Vec<MeshLoadPoint>,
}

/// A load point of the scene that is a render-mesh vertex, so that the reference is sampled
/// right under the probe.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshLoadPoint {
    /// The mesh vertex it is.
    pub vertex: usize,
    /// Its position `(x, y, Lz)` (m).
    pub position: Point3<f64>,
    /// The names of the load cases at this point.
    pub loads: Vec<String>,
}

/// A feature point of the render mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshFeature {
    /// The mesh vertex it is.
    pub vertex: usize,
    /// What it is.
    pub kind: FeatureKind,
    /// Its hole, `None` for a box corner.
    pub hole: Option<usize>,
    /// Its position (m).
    pub position: Point3<f64>,
}

/// Why a render mesh was refused: a [`DataFileError`] of kind [`DataFile::RenderMesh`]. Fix by
/// regenerating it with the command the message names, or by fixing the writer.
pub type RenderMeshError = DataFileError;

/// The kind of file this module reads.
const KIND: DataFile = DataFile::RenderMesh;

#[derive(Deserialize)]
struct Header {
    format: String,
    version: u64,
}

/// Why a versioned JSON file was refused before its body was read, or while it was.
pub(crate) enum VersionedJsonError {
    /// Not JSON, or not of the expected shape.
    Json(JsonProblem),
    /// Another `format` (found).
    Format(String),
    /// Another `version` (found).
    Version(u64),
}

/// Reads a versioned JSON file: its `format` and `version` first (so that a file of another
/// kind or version is named as such, not as a shape error), then the whole file as `T`.
pub(crate) fn from_versioned_json<T: serde::de::DeserializeOwned>(bytes: &[u8], format: &str, version: u64) -> Result<T, VersionedJsonError> {
    let header: Header = from_json(bytes).map_err(VersionedJsonError::Json)?;
    if header.format != format {
        return Err(VersionedJsonError::Format(header.format));
    }
    if header.version != version {
        return Err(VersionedJsonError::Version(header.version));
    }
    from_json(bytes).map_err(VersionedJsonError::Json)
}

#[derive(Deserialize)]
struct SceneStampFile {
    name: String,
    inputs: RecordedInputs,
}

/// The tail of a version error: version 1 names the migration, any other is unknown.
pub(crate) fn version_tail(found: u64, kind: &str, known: u64) -> String {
    if found == 1 {
        crate::inputs::old_format_hint(kind)
    } else {
        format!("unknown; this reader knows version {known}")
    }
}

#[derive(Deserialize)]
struct FeatureFile {
    vertex: usize,
    kind: String,
    hole: Option<usize>,
    position: [f64; 3],
}

#[derive(Deserialize)]
struct LoadPointFile {
    vertex: usize,
    position: [f64; 3],
    loads: Vec<String>,
}

#[derive(Deserialize)]
struct RenderMeshFile {
    scene: SceneStampFile,
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[usize; 3]>,
    triangle_surface: Vec<usize>,
    surfaces: Vec<String>,
    features: Vec<FeatureFile>,
    #[serde(default)]
    target_vertices: Option<u64>,
    #[serde(default)]
    mesh_size: Option<f64>,
    #[serde(default)]
    load_points: Vec<LoadPointFile>,
}

/// `FIELD: ` for a field path, nothing for the whole document.
pub(crate) fn field_prefix(field: &str) -> String {
    if field.is_empty() { String::new() } else { format!("{field}: ") }
}

/// What a JSON reader error is about: the path of the offending value (empty for the document),
/// line, column, and a message that names the problem where serde_json's does not (an empty or
/// cut-off file, NaN or Infinity, which JSON does not have).
pub(crate) struct JsonProblem {
    pub field: String,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

/// Deserializes `T` from JSON bytes, naming the path of the value where it fails.
pub(crate) fn from_json<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, JsonProblem> {
    // a JSON value that is not an object (serde would read an array as a struct's fields)
    if let Some(start) = bytes.iter().position(|b| !b.is_ascii_whitespace()) {
        let first = bytes[start];
        if first != b'{' && (first == b'[' || first == b'"' || first == b'-' || first.is_ascii_digit() || b"tfn".contains(&first)) {
            let line = bytes[..start].iter().filter(|&&b| b == b'\n').count() + 1;
            let column = start - bytes[..start].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1) + 1;
            return Err(JsonProblem {
                field: String::new(),
                line,
                column,
                message: "not a JSON object: the file must be one JSON object".to_owned(),
            });
        }
    }
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| json_problem(bytes, &e))?;
    de.end().map_err(|e| json_problem_at(bytes, String::new(), &e))?;
    Ok(value)
}

fn json_problem(bytes: &[u8], e: &serde_path_to_error::Error<serde_json::Error>) -> JsonProblem {
    let path = e.path().to_string();
    json_problem_at(bytes, if path == "." { String::new() } else { path }, e.inner())
}

fn json_problem_at(bytes: &[u8], field: String, inner: &serde_json::Error) -> JsonProblem {
    let (line, column) = (inner.line(), inner.column());
    // the byte where serde_json stopped (its column is 1-based, in bytes)
    let offset = bytes
        .split(|&b| b == b'\n')
        .take(line.saturating_sub(1))
        .map(|l| l.len() + 1)
        .sum::<usize>()
        + column.saturating_sub(1);
    let offset = offset.min(bytes.len());
    let at = &bytes[offset..];
    let word = ["NaN", "-Infinity", "Infinity"].into_iter().find(|w| at.starts_with(w.as_bytes()));
    let negative = offset > 0 && bytes[offset - 1] == b'-';
    // a syntax error happens between values, where serde's path stops at the enclosing array:
    // name the value at the error's byte instead
    let field = if inner.classify() == serde_json::error::Category::Syntax {
        let scanned = json_path_at(bytes, offset);
        if scanned.len() > field.len() { scanned } else { field }
    } else {
        field
    };
    let message = if let Some(w) = word {
        let w = if negative && w == "Infinity" { "-Infinity" } else { w };
        format!("{w} is not a JSON number; values must be finite")
    } else if inner.is_eof() {
        if bytes.iter().all(u8::is_ascii_whitespace) {
            "empty file: not JSON".to_owned()
        } else {
            "the file ends early (truncated)".to_owned()
        }
    } else {
        let text = inner.to_string();
        let text = text.rsplit_once(" at line ").map_or(text.as_str(), |(m, _)| m);
        if text == "trailing characters" && field.ends_with(']') {
            "one entry too many: the array is longer than the format allows".to_owned()
        } else {
            crate::error::one_line(text)
        }
    };
    // a mangled file can make a key of anything: keep the message on one line
    let field = crate::error::one_line(&field);
    JsonProblem { field, line, column, message }
}

/// The path (`vertices[3][1]`, `steps[0].force`) of the value at byte `offset` of a JSON text
/// that is well-formed up to there: object keys and array indices of the containers open at
/// `offset`.
fn json_path_at(bytes: &[u8], offset: usize) -> String {
    enum Frame {
        Object { key: Option<String>, expecting_key: bool },
        Array { index: usize },
    }
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    while i < offset.min(bytes.len()) {
        match bytes[i] {
            b'{' => stack.push(Frame::Object { key: None, expecting_key: true }),
            b'[' => stack.push(Frame::Array { index: 0 }),
            b'}' | b']' => {
                stack.pop();
            }
            b',' => match stack.last_mut() {
                Some(Frame::Array { index }) => *index += 1,
                Some(Frame::Object { expecting_key, .. }) => *expecting_key = true,
                None => {}
            },
            b':' => {
                if let Some(Frame::Object { expecting_key, .. }) = stack.last_mut() {
                    *expecting_key = false;
                }
            }
            b'"' => {
                let start = i + 1;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                if let Some(Frame::Object { key, expecting_key: true }) = stack.last_mut() {
                    *key = Some(String::from_utf8_lossy(&bytes[start..i.min(bytes.len())]).into_owned());
                }
            }
            _ => {}
        }
        i += 1;
    }
    let mut path = String::new();
    for frame in &stack {
        match frame {
            Frame::Object { key: Some(key), .. } => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(key);
            }
            Frame::Object { key: None, .. } => {}
            Frame::Array { index } => path.push_str(&format!("[{index}]")),
        }
    }
    path
}

impl RenderMesh {
    /// Reads and validates the render mesh at `path` (format, version, finite coordinates,
    /// indices in range, non-degenerate triangles, surface labels, features at vertices); a
    /// regular file of at most [`crate::files::MAX_RENDER_MESH_BYTES`].
    pub fn read(path: impl AsRef<Path>) -> Result<RenderMesh, RenderMeshError> {
        let path = path.as_ref();
        let bytes = crate::files::read_bounded(path, crate::files::MAX_RENDER_MESH_BYTES)
            .map_err(|e| RenderMeshError::Io { file: path.to_owned(), kind: KIND, message: e.reason() })?;
        RenderMesh::from_json_bytes(&bytes, path)
    }

    /// Reads the render mesh of `scene` from its documented place ([`SceneFiles::render_mesh`])
    /// and checks it against the scene ([`RenderMesh::check_scene`]); a missing file is
    /// [`RenderMeshError::Missing`] with the command that writes it.
    pub fn read_for(scene: &Scene, files: &SceneFiles) -> Result<RenderMesh, RenderMeshError> {
        let path = files.render_mesh();
        if !crate::files::entry_exists(&path) {
            return Err(RenderMeshError::Missing { file: path, kind: KIND, command: files.regenerate_command() });
        }
        let mesh = RenderMesh::read(&path)?;
        mesh.check_scene(scene, files)?;
        Ok(mesh)
    }

    /// Validates render-mesh JSON bytes as if read from `path`.
    pub fn from_json_bytes(bytes: &[u8], path: impl AsRef<Path>) -> Result<RenderMesh, RenderMeshError> {
        let file = path.as_ref();
        let raw: RenderMeshFile =
            from_versioned_json(bytes, RENDER_MESH_FORMAT, RENDER_MESH_VERSION).map_err(|e| DataFileError::from_versioned(KIND, file, e))?;
        let invalid = |field: String, message: String| RenderMeshError::Invalid { file: file.to_owned(), kind: KIND, field, message };
        let vertices: Vec<Point3<f64>> = raw.vertices.iter().map(|v| Point3::new(v[0], v[1], v[2])).collect();
        if vertices.is_empty() || raw.triangles.is_empty() {
            return Err(invalid("vertices".into(), "a render mesh needs vertices and triangles".into()));
        }
        surface::check(&vertices, &raw.triangles)
            .and_then(|()| surface::check_closed(&vertices, &raw.triangles))
            .map_err(|d| {
                let (field, message) = d.describe(vertices.len());
                invalid(field, message)
            })?;
        if raw.triangle_surface.len() != raw.triangles.len() {
            return Err(invalid(
                "triangle_surface".into(),
                format!("has {} entries for {} triangles", raw.triangle_surface.len(), raw.triangles.len()),
            ));
        }
        if let Some(t) = raw.triangle_surface.iter().position(|&s| s >= raw.surfaces.len()) {
            return Err(invalid(
                format!("triangle_surface[{t}]"),
                format!("surface index {} is out of range ({} surfaces)", raw.triangle_surface[t], raw.surfaces.len()),
            ));
        }
        let tol = FEATURE_TOLERANCE * surface::diagonal(&vertices);
        let mut features = Vec::with_capacity(raw.features.len());
        for (f, feat) in raw.features.iter().enumerate() {
            let kind = FeatureKind::from_name(&feat.kind).ok_or_else(|| {
                invalid(
                    format!("features[{f}].kind"),
                    format!("{:?} is not box_corner, square_hole_corner or round_hole_rim", feat.kind),
                )
            })?;
            let position = Point3::new(feat.position[0], feat.position[1], feat.position[2]);
            if !position.iter().all(|x| x.is_finite()) {
                return Err(invalid(format!("features[{f}].position"), "coordinates must be finite".into()));
            }
            let vertex = vertices.get(feat.vertex).ok_or_else(|| {
                invalid(
                    format!("features[{f}].vertex"),
                    format!("vertex index {} is out of range ({} vertices)", feat.vertex, vertices.len()),
                )
            })?;
            let distance = (vertex - position).norm();
            if distance > tol {
                return Err(invalid(
                    format!("features[{f}].position"),
                    format!("lies {distance:e} m from its vertex {}; a feature must be a mesh vertex", feat.vertex),
                ));
            }
            features.push(MeshFeature { vertex: feat.vertex, kind, hole: feat.hole, position });
        }
        let mut load_points = Vec::with_capacity(raw.load_points.len());
        for (k, p) in raw.load_points.into_iter().enumerate() {
            let position = Point3::new(p.position[0], p.position[1], p.position[2]);
            let vertex = vertices.get(p.vertex).ok_or_else(|| {
                invalid(
                    format!("load_points[{k}].vertex"),
                    format!("vertex index {} is out of range ({} vertices)", p.vertex, vertices.len()),
                )
            })?;
            let distance = (vertex - position).norm();
            if !(distance <= tol) {
                return Err(invalid(
                    format!("load_points[{k}].position"),
                    format!("lies {distance:e} m from its vertex {}; a load point must be a mesh vertex", p.vertex),
                ));
            }
            load_points.push(MeshLoadPoint { vertex: p.vertex, position, loads: p.loads });
        }
        Ok(RenderMesh {
            path: file.to_owned(),
            sha256: sha256_hex(bytes),
            scene_name: raw.scene.name,
            scene_inputs: raw.scene.inputs,
            vertices,
            triangles: raw.triangles,
            triangle_surface: raw.triangle_surface,
            surfaces: raw.surfaces,
            features,
            target_vertices: raw.target_vertices,
            mesh_size: raw.mesh_size,
            load_points,
        })
    }

    /// The vertex embedded at the point of the load case `load`, if the mesh has one.
    pub fn load_point_vertex(&self, load: &str) -> Option<usize> {
        self.load_points.iter().find(|p| p.loads.iter().any(|l| l == load)).map(|p| p.vertex)
    }

    /// Checks that the mesh was made for `scene` and is fresh: the same name (else
    /// [`RenderMeshError::Invalid`]), the same digest of each of its inputs (else
    /// [`RenderMeshError::Stale`], naming the changed input and field), and the scene's feature
    /// points in order.
    pub fn check_scene(&self, scene: &Scene, files: &SceneFiles) -> Result<(), RenderMeshError> {
        let invalid = |field: String, message: String| RenderMeshError::Invalid { file: self.path.clone(), kind: KIND, field, message };
        if self.scene_name != scene.name {
            return Err(invalid("scene.name".into(), format!("{:?} is not the scene's name {:?}", self.scene_name, scene.name)));
        }
        match crate::inputs::changed(&self.scene_inputs, scene, None, RENDER_MESH_INPUTS) {
            Ok(None) => {}
            Ok(Some(changed)) => {
                return Err(RenderMeshError::Stale { file: self.path.clone(), kind: KIND, what: StaleInput::Scene, changed, command: files.regenerate_command() })
            }
            Err(field) => return Err(invalid(field, "missing: a render mesh records the digest of each input".into())),
        }
        let expected = scene.feature_points();
        if self.features.len() != expected.len() {
            return Err(invalid(
                "features".into(),
                format!("has {} features; the scene has {}", self.features.len(), expected.len()),
            ));
        }
        let tol = FEATURE_TOLERANCE * surface::diagonal(&self.vertices).max(scene.solid.size.max());
        for (f, (got, want)) in self.features.iter().zip(&expected).enumerate() {
            let distance = (got.position - want.position).norm();
            if got.kind != want.kind || got.hole != want.hole || distance > tol {
                return Err(invalid(
                    format!("features[{f}]"),
                    format!(
                        "{} of hole {:?} at {:?} does not match the scene's {} of hole {:?} at {:?}",
                        got.kind.name(),
                        got.hole,
                        got.position.coords.as_slice(),
                        want.kind.name(),
                        want.hole,
                        want.position.coords.as_slice()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The surface group of triangle `t`.
    pub fn surface_of(&self, t: usize) -> &str {
        &self.surfaces[self.triangle_surface[t]]
    }
}
/// Area weight of each vertex of a triangle mesh (m^2): a third of the area of every triangle
/// that has the vertex as a corner, so that the weights sum to the surface's area. The field
/// metrics of the suite (`skelbench_metrics`) weigh every render vertex by it.
pub fn vertex_areas(vertices: &[Point3<f64>], triangles: &[[usize; 3]]) -> Vec<f64> {
    let mut a = vec![0.0; vertices.len()];
    for t in triangles {
        let [p, q, r] = t.map(|i| vertices[i]);
        let third = (q - p).cross(&(r - p)).norm() / 6.0;
        for &i in t {
            a[i] += third;
        }
    }
    a
}

