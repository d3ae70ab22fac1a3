//! Bounded reads and atomic writes: how every file of skelbench is read and written.
//!
//! Every input file is checked to be a regular file *before* it is opened (a FIFO or a device
//! would block the open or never end) and read with a size cap: at most the cap plus one byte
//! is read, so a file that grows while it is read (`/dev/zero` behind a symlink) is refused
//! without allocating more. The caps, defined in [`crate::limits`] (each about a hundred times the largest
//! committed file of its kind or more, and far below the memory of a laptop):
//!
//! | file | cap | largest committed |
//! |---|---|---|
//! | scene file (`meshes/scenes/NAME.toml`) | [`MAX_SCENE_BYTES`], 1 MiB | 1.6 kB |
//! | sweep manifest (`sweeps/NAME/sweep.toml`) | [`MAX_MANIFEST_BYTES`], 1 MiB | 1.6 kB |
//! | render mesh (`render_mesh.json`) | [`MAX_RENDER_MESH_BYTES`], 172 MB (derived from the largest `render.vertices`) | 0.7 MB |
//! | reference (`reference/LOAD.json`) | [`MAX_REFERENCE_BYTES`], 256 MiB | 0.7 MB |
//! | volume mesh (`volume/hXmm.json`) | [`MAX_VOLUME_MESH_BYTES`], 256 MiB | 1.3 MB |
//! | OBJ surface mesh | [`MAX_OBJ_BYTES`], 256 MiB | none committed |
//! | a report's files read by `compare` and `trend` (JSON, CSV) | [`MAX_REPORT_FILE_BYTES`], 512 MiB | 3.2 MB |
//! | displacement file read by `score` (`skelbench-displacements`) | [`MAX_DISPLACEMENTS_BYTES`], 512 MiB | none committed (0.4 MB as `deform` writes box's `indent_center`) |
//!
//! Every output file is written to a temporary file in the same folder
//! (`.NAME.tmp-PID`) and renamed over `NAME` once complete ([`write_atomic`]), so that a
//! failed or interrupted write never leaves a truncated file under the real name; a failure is
//! a [`WriteError`] naming the file and the operating system's reason.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The caps, defined in [`crate::limits`] (the render mesh's derived there from the schema's
/// largest `render.vertices`).
pub use crate::limits::{
    MAX_MANIFEST_BYTES, MAX_OBJ_BYTES, MAX_REFERENCE_BYTES, MAX_RENDER_MESH_BYTES, MAX_REPORT_FILE_BYTES, MAX_SCENE_BYTES,
    MAX_VOLUME_MESH_BYTES, MAX_DISPLACEMENTS_BYTES,
};

/// Why a file was not read. The message is one line naming the file.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The path names something other than a regular file (a folder, a FIFO, a device, a
    /// socket).
    #[error("{}: not a regular file ({kind})", file.display())]
    NotAFile {
        /// The path.
        file: PathBuf,
        /// What it is instead (`a FIFO`, `a folder`, ...).
        kind: &'static str,
    },
    /// The file is larger than the cap of its kind.
    #[error("{}: {size} bytes or more; at most {cap} bytes are read from such a file", file.display())]
    TooLarge {
        /// The file.
        file: PathBuf,
        /// Its size (bytes), or the bytes read when it grew while being read.
        size: u64,
        /// The cap (bytes).
        cap: u64,
    },
    /// The operating system refused the read.
    #[error("{}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
}

impl ReadError {
    /// Whether the file does not exist.
    pub fn is_not_found(&self) -> bool {
        matches!(self, ReadError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound)
    }

    /// The reason without the file name, for readers whose own error names the file.
    pub fn reason(&self) -> String {
        match self {
            ReadError::NotAFile { kind, .. } => format!("not a regular file ({kind})"),
            ReadError::TooLarge { size, cap, .. } => format!("{size} bytes or more; at most {cap} bytes are read from such a file"),
            ReadError::Io { source, .. } => source.to_string(),
        }
    }
}

fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a folder";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a file"
}

/// `kind` of a symbolic link that leads to no file: one that points to itself (or into a
/// loop), or to a path that does not exist.
pub const BROKEN_LINK: &str = "a symbolic link that leads to no file: a loop or a missing target";

/// Whether `path` names a directory entry, of any kind: unlike [`Path::exists`], a symbolic link
/// to itself or to nothing counts, so that a reader reports it instead of taking it for a
/// missing file.
pub fn entry_exists(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok()
}

/// Checks, without opening it, that `path` (after symlinks) is a regular file of at most `cap`
/// bytes; returns its size (bytes). A symbolic link that leads to no file is
/// [`ReadError::NotAFile`] ([`BROKEN_LINK`]).
pub fn check_file(path: &Path, cap: u64) -> Result<u64, ReadError> {
    let meta = std::fs::metadata(path).map_err(|source| {
        if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
            ReadError::NotAFile { file: path.to_owned(), kind: BROKEN_LINK }
        } else {
            ReadError::Io { file: path.to_owned(), source }
        }
    })?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile { file: path.to_owned(), kind: kind_of(&meta) });
    }
    if meta.len() > cap {
        return Err(ReadError::TooLarge { file: path.to_owned(), size: meta.len(), cap });
    }
    Ok(meta.len())
}

/// Reads the regular file `path` of at most `cap` bytes ([`check_file`] first, then at most
/// `cap + 1` bytes read).
pub fn read_bounded(path: &Path, cap: u64) -> Result<Vec<u8>, ReadError> {
    let len = check_file(path, cap)?;
    let io = |source| ReadError::Io { file: path.to_owned(), source };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(cap + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > cap {
        return Err(ReadError::TooLarge { file: path.to_owned(), size: bytes.len() as u64, cap });
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text.
pub fn read_bounded_string(path: &Path, cap: u64) -> Result<String, ReadError> {
    let bytes = read_bounded(path, cap)?;
    String::from_utf8(bytes).map_err(|e| ReadError::Io {
        file: path.to_owned(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8: {}", e.utf8_error())),
    })
}

/// A file skelbench could not write: one line naming the file and the operating system's
/// reason (`reports/x/metrics.csv: cannot write: No space left on device (os error 28)`).
/// Not a fault of the input nor of a method: `skelbench` exits 4 on it.
#[derive(Debug, thiserror::Error)]
#[error("{}: cannot write: {message}", file.display())]
pub struct WriteError {
    /// The file (or folder) that could not be written.
    pub file: PathBuf,
    /// What the operating system said.
    pub message: String,
}

impl WriteError {
    /// The error of writing `file`.
    pub fn new(file: impl Into<PathBuf>, e: impl std::fmt::Display) -> WriteError {
        WriteError { file: file.into(), message: e.to_string() }
    }
}

/// The temporary name [`write_atomic`] writes `path` under first: `.NAME.tmp-PID` beside it.
pub fn temporary_of(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Writes `bytes` to `path` through a temporary file in the same folder renamed over it once
/// complete, creating the folder if needed. On failure the temporary file is removed and
/// `path` is as before.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// [`write_atomic`] with the content produced by `fill` into a buffered writer.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| WriteError::new(dir, e))?;
    }
    let tmp = temporary_of(path);
    let result = (|| {
        let file = std::fs::OpenOptions::new().write(true).create(true).truncate(true).open(&tmp)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_data()?;
        drop(file);
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        WriteError::new(path, e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn caps_and_kinds() {
        let dir = std::env::temp_dir().join(format!("skelbench-files-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.txt");
        write_atomic(&f, b"hello").unwrap();
        assert_eq!(read_bounded(&f, 5).unwrap(), b"hello");
        assert!(matches!(read_bounded(&f, 4), Err(ReadError::TooLarge { size: 5, cap: 4, .. })));
        assert!(matches!(read_bounded(&dir, 4), Err(ReadError::NotAFile { kind: "a folder", .. })));
        assert!(read_bounded(&dir.join("none"), 4).unwrap_err().is_not_found());
        assert!(!temporary_of(&f).exists());
        let e = write_atomic(&dir.join("a.txt/b"), b"x").unwrap_err();
        assert!(e.to_string().starts_with(&format!("{}: cannot write: ", dir.join("a.txt").display())), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
