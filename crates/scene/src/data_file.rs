//! [`DataFileError`]: why one of a scene's data files was refused — its render mesh
//! (`meshes/NAME/render_mesh.json`), a volume mesh (`meshes/NAME/volume/h{mm}mm.json`) or a
//! reference result (`meshes/NAME/reference/LOAD.json`).
//!
//! Every error displays as ONE line: the file, the field at fault (or the file's state:
//! missing, stale) and how to fix it, e.g.
//!
//! ```text
//! meshes/one_round_hole/render_mesh.json: stale: geometry changed (holes[0].radius: 0.01 -> 0.012) since it was computed; regenerate with `python -m fem_reference run meshes/scenes/one_round_hole.toml`
//! meshes/box/reference/force_center.json: load.name: "force_top" is not a load case of scene box
//! ```
//!
//! The readers' own names [`crate::ReferenceError`], [`crate::RenderMeshError`] and
//! [`crate::VolumeMeshError`] are this type.

use std::path::{Path, PathBuf};

use crate::reference::{StaleInput, REFERENCE_FORMAT, REFERENCE_VERSION};
use crate::render_mesh::{field_prefix, version_tail, VersionedJsonError, RENDER_MESH_FORMAT, RENDER_MESH_VERSION};
use crate::volume_mesh::{VOLUME_MESH_FORMAT, VOLUME_MESH_VERSION};

/// Which data file of a scene an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataFile {
    /// The render mesh (`skelbench-render-mesh`), written by the reference pipeline.
    RenderMesh,
    /// A volume mesh (`skelbench-volume-mesh`), written by the reference pipeline.
    VolumeMesh,
    /// A reference result (`skelbench-reference`), computed by the reference pipeline.
    Reference,
}

impl DataFile {
    /// The kind as messages name it: `render mesh`, `volume mesh`, `reference`.
    pub fn name(self) -> &'static str {
        match self {
            DataFile::RenderMesh => "render mesh",
            DataFile::VolumeMesh => "volume mesh",
            DataFile::Reference => "reference",
        }
    }

    /// The `format` string of the kind.
    pub fn format(self) -> &'static str {
        match self {
            DataFile::RenderMesh => RENDER_MESH_FORMAT,
            DataFile::VolumeMesh => VOLUME_MESH_FORMAT,
            DataFile::Reference => REFERENCE_FORMAT,
        }
    }

    /// The only `version` of the kind this crate reads.
    pub fn version(self) -> u64 {
        match self {
            DataFile::RenderMesh => RENDER_MESH_VERSION,
            DataFile::VolumeMesh => VOLUME_MESH_VERSION,
            DataFile::Reference => REFERENCE_VERSION,
        }
    }

    /// What the pipeline does to write a missing file of the kind: meshes are generated,
    /// references computed.
    fn writing(self) -> &'static str {
        match self {
            DataFile::RenderMesh | DataFile::VolumeMesh => "generate",
            DataFile::Reference => "compute",
        }
    }
}

impl std::fmt::Display for DataFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a data file of a scene was refused. Each variant names the file, its kind and the field
/// at fault, and says how to fix it.
#[derive(Debug, thiserror::Error)]
pub enum DataFileError {
    /// No file where the scene's is expected. Fix: run the command named (the reference
    /// pipeline writes it).
    #[error("{}: {kind} missing; {} it with `{command}`", file.display(), kind.writing())]
    Missing {
        /// The expected file.
        file: PathBuf,
        /// Its kind.
        kind: DataFile,
        /// The command that writes it.
        command: String,
    },
    /// Unreadable file (or, for a volume mesh, not JSON of the documented shape). Fix: the
    /// file's permissions, or regenerate it.
    #[error("{}: cannot read the {kind}: {message}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// Its kind.
        kind: DataFile,
        /// What the operating system (or the JSON reader) said.
        message: String,
    },
    /// Not JSON of the documented shape: `field` is the path of the offending value
    /// (`steps[0].displacement[3]`, `vertices[3][0]`), empty for the document itself. Fix: the
    /// writer, or regenerate the file.
    #[error("{}: {}line {line}, column {column}: {message}", file.display(), field_prefix(field))]
    Json {
        /// The file.
        file: PathBuf,
        /// Its kind.
        kind: DataFile,
        /// The path of the offending value, empty for the whole document.
        field: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What serde_json said.
        message: String,
    },
    /// A `format` this crate does not read: another kind of file in this place.
    #[error("{}: format = {found:?}: unknown; expected \"{}\"", file.display(), kind.format())]
    Format {
        /// The file.
        file: PathBuf,
        /// Its kind.
        kind: DataFile,
        /// Its `format`.
        found: String,
    },
    /// A `version` this crate does not read. Fix: regenerate it (version 1: the message names
    /// the migration).
    #[error("{}: version = {found}: {}", file.display(), version_tail(*found, kind.name(), kind.version()))]
    Version {
        /// The file.
        file: PathBuf,
        /// Its kind.
        kind: DataFile,
        /// Its `version`.
        found: u64,
    },
    /// Computed before an input it depends on changed. Fix: run the command named.
    #[error("{}: stale: {changed}; regenerate with `{command}`", file.display())]
    Stale {
        /// The file.
        file: PathBuf,
        /// Its kind.
        kind: DataFile,
        /// Which input changed: the scene's (every kind) or the render mesh (a reference).
        what: StaleInput,
        /// Which inputs changed and how (`material changed (young: 3000000.0 -> 4000000.0)
        /// since it was computed`).
        changed: String,
        /// The command that regenerates it.
        command: String,
    },
    /// The file records another identity than the case it is read for: another scene, load
    /// case or render mesh (a result copied under the wrong name). Not fixed by regenerating:
    /// the file in that place is not the one that belongs there; move it.
    #[error("{}: {field}: the file records {found}, but it is read for {expected} (a result of another case under this name)", file.display())]
    Identity {
        /// The file.
        file: PathBuf,
        /// Its kind.
        kind: DataFile,
        /// The field that differs (`load.name`, `load.point`, `scene.name`, ...).
        field: String,
        /// The value of the case the file is read for, as written.
        expected: String,
        /// The value the file records, as written.
        found: String,
    },
    /// Content that breaks a rule or disagrees with the scene or mesh, by field path
    /// (`steps[1].displacement`, `triangles[5]`, `tetrahedra[12]`). Fix: the writer, or
    /// regenerate the file.
    #[error("{}: {field}: {message}", file.display())]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Its kind.
        kind: DataFile,
        /// The field path.
        field: String,
        /// What is wrong.
        message: String,
    },
}

impl DataFileError {
    /// The error of the versioned-JSON reader for `file` of `kind`.
    pub(crate) fn from_versioned(kind: DataFile, file: &Path, e: VersionedJsonError) -> DataFileError {
        let file = file.to_owned();
        match e {
            VersionedJsonError::Json(p) => DataFileError::Json { file, kind, field: p.field, line: p.line, column: p.column, message: p.message },
            VersionedJsonError::Format(found) => DataFileError::Format { file, kind, found },
            VersionedJsonError::Version(found) => DataFileError::Version { file, kind, found },
        }
    }

    /// Whether the file is missing or stale, i.e. regenerating it fixes the error.
    pub fn needs_regeneration(&self) -> bool {
        matches!(self, DataFileError::Missing { .. } | DataFileError::Stale { .. })
    }

    /// The file the error is about.
    pub fn file(&self) -> &Path {
        match self {
            DataFileError::Missing { file, .. }
            | DataFileError::Io { file, .. }
            | DataFileError::Json { file, .. }
            | DataFileError::Format { file, .. }
            | DataFileError::Version { file, .. }
            | DataFileError::Stale { file, .. }
            | DataFileError::Identity { file, .. }
            | DataFileError::Invalid { file, .. } => file,
        }
    }

    /// The kind of the file.
    pub fn kind(&self) -> DataFile {
        match self {
            DataFileError::Missing { kind, .. }
            | DataFileError::Io { kind, .. }
            | DataFileError::Json { kind, .. }
            | DataFileError::Format { kind, .. }
            | DataFileError::Version { kind, .. }
            | DataFileError::Stale { kind, .. }
            | DataFileError::Identity { kind, .. }
            | DataFileError::Invalid { kind, .. } => *kind,
        }
    }

    /// The field at fault: the value's path (empty for a whole JSON document), `format`,
    /// `version`, the changed input of a stale file (`scene.inputs`, `render_mesh.sha256`), or
    /// `file` for a missing or unreadable one.
    pub fn field(&self) -> &str {
        match self {
            DataFileError::Missing { .. } | DataFileError::Io { .. } => crate::error::FILE_FIELD,
            DataFileError::Format { .. } => "format",
            DataFileError::Version { .. } => "version",
            DataFileError::Stale { what: StaleInput::Scene, .. } => "scene.inputs",
            DataFileError::Stale { what: StaleInput::RenderMesh, .. } => "render_mesh.sha256",
            DataFileError::Json { field, .. } | DataFileError::Identity { field, .. } | DataFileError::Invalid { field, .. } => field,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-line messages of each kind, as the three readers wrote them before they shared
    /// this type.
    #[test]
    fn messages_name_file_kind_field_and_fix() {
        let file = PathBuf::from("meshes/box/render_mesh.json");
        let command = "python -m fem_reference run meshes/scenes/box.toml".to_owned();
        let missing = |kind| DataFileError::Missing { file: file.clone(), kind, command: command.clone() }.to_string();
        assert_eq!(missing(DataFile::RenderMesh), format!("meshes/box/render_mesh.json: render mesh missing; generate it with `{command}`"));
        assert_eq!(missing(DataFile::VolumeMesh), format!("meshes/box/render_mesh.json: volume mesh missing; generate it with `{command}`"));
        assert_eq!(missing(DataFile::Reference), format!("meshes/box/render_mesh.json: reference missing; compute it with `{command}`"));
        let io = DataFileError::Io { file: file.clone(), kind: DataFile::VolumeMesh, message: "denied".into() };
        assert_eq!(io.to_string(), "meshes/box/render_mesh.json: cannot read the volume mesh: denied");
        assert_eq!((io.field(), io.kind(), io.file()), ("file", DataFile::VolumeMesh, file.as_path()));
        let format = DataFileError::Format { file: file.clone(), kind: DataFile::Reference, found: "x".into() };
        assert_eq!(format.to_string(), "meshes/box/render_mesh.json: format = \"x\": unknown; expected \"skelbench-reference\"");
        let version = DataFileError::Version { file: file.clone(), kind: DataFile::RenderMesh, found: 7 };
        assert_eq!(version.to_string(), "meshes/box/render_mesh.json: version = 7: unknown; this reader knows version 2");
        let stale = DataFileError::Stale { file: file.clone(), kind: DataFile::Reference, what: StaleInput::RenderMesh, changed: "c".into(), command };
        assert!(stale.needs_regeneration() && stale.field() == "render_mesh.sha256");
        let invalid = DataFileError::Invalid { file, kind: DataFile::RenderMesh, field: "triangles[5]".into(), message: "m".into() };
        assert!(!invalid.needs_regeneration() && invalid.field() == "triangles[5]");
        assert_eq!(invalid.to_string(), "meshes/box/render_mesh.json: triangles[5]: m");
    }
}
