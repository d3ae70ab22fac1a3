//! The on-disk cache of the subtraction peer's tables, keyed by the digest of everything they
//! depend on.
//!
//! A file `DIR/NAME/cache/subtract-CONFIG.bin` (`DIR/NAME` the scene's generated files,
//! git-ignored; [`path`]) holds one build's [`Tables`]. Its header records the SHA-256 key of its inputs:
//! the format and algorithm version ([`ALGORITHM`]), the configuration, the bytes of the volume
//! mesh file, the render vertices, Young's modulus, Poisson's ratio, the clamped faces, the
//! block's size and the probe radius (which fix the grid), and the grid points computed. A
//! reader refuses a file whose key, length or layout differs (it is then rebuilt and
//! replaced, written atomically); nothing in it is trusted before the key matches and every
//! length is checked against the header. `SKELBENCH_SUBTRACT_CACHE=off` turns the cache off.

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};
use skelbench_scene::files::{read_bounded, write_atomic};
use skelbench_scene::{RenderMesh, Scene, SceneFiles, VolumeMesh};

use crate::tables::{ContactGrid, TableStats, Tables};

/// The version of the tables' algorithm: bump it when what they hold changes.
pub const ALGORITHM: &str = "skelbench-subtract-tables v1";

const MAGIC: &[u8; 16] = b"skelbench-sbtc1\n";

/// Largest cache file read (bytes).
pub const CACHE_CAP: u64 = 1 << 30;

/// Whether the cache is on (`SKELBENCH_SUBTRACT_CACHE` is not `off`).
pub fn enabled() -> bool {
    std::env::var("SKELBENCH_SUBTRACT_CACHE").map_or(true, |v| v != "off")
}

/// The key of the tables of `config` for `scene`, `volume`, `render` and the grid points
/// `points` (all when `None`).
pub fn key(scene: &Scene, volume: &VolumeMesh, render: &RenderMesh, config: &str, grid: &ContactGrid, points: Option<&[usize]>) -> Result<[u8; 32], String> {
    let mut h = Sha256::new();
    h.update(ALGORITHM.as_bytes());
    h.update(config.as_bytes());
    let bytes = read_bounded(&volume.path, skelbench_scene::files::MAX_VOLUME_MESH_BYTES).map_err(|e| format!("{}: {}", volume.path.display(), e.reason()))?;
    h.update(Sha256::digest(&bytes));
    for p in &render.vertices {
        for c in 0..3 {
            h.update(p[c].to_le_bytes());
        }
    }
    h.update(scene.material.young.to_le_bytes());
    h.update(scene.material.poisson.to_le_bytes());
    for f in &scene.support.clamped {
        h.update(f.surface().as_bytes());
        h.update([0u8]);
    }
    for c in 0..3 {
        h.update(scene.solid.size[c].to_le_bytes());
    }
    h.update(scene.probe.radius.to_le_bytes());
    for v in grid.origin.iter().chain(&grid.step) {
        h.update(v.to_le_bytes());
    }
    for n in grid.count {
        h.update((n as u64).to_le_bytes());
    }
    match points {
        None => h.update(b"all"),
        Some(p) => {
            for k in p {
                h.update((*k as u64).to_le_bytes());
            }
        }
    }
    Ok(h.finalize().into())
}

/// The cache file of the tables `config` for the scene's files: one file per tables
/// configuration over the whole grid (`subtract-CONFIG.bin`), and per set of grid points for a
/// build of some points only (`subtract-CONFIG-points-HASH.bin`), so that a file made from other
/// inputs is found, refused as stale and replaced, never left beside its successor.
pub fn path(files: &SceneFiles, config: &str, points: Option<&[usize]>) -> PathBuf {
    let name = match points {
        None => format!("subtract-{config}.bin"),
        Some(p) => {
            let mut h = Sha256::new();
            for k in p {
                h.update((*k as u64).to_le_bytes());
            }
            let hex: String = h.finalize()[..8].iter().map(|b| format!("{b:02x}")).collect();
            format!("subtract-{config}-points-{hex}.bin")
        }
    };
    files.mesh_dir.join("cache").join(name)
}

fn put_u64(out: &mut Vec<u8>, v: u64) {
    out.extend_from_slice(&v.to_le_bytes());
}

/// Writes `tables` with `key` to `path` (atomically; the folder is created).
pub fn write(path: &Path, key: &[u8; 32], tables: &Tables) -> Result<(), String> {
    let mut out = Vec::with_capacity(64 + tables.response.len() * 4 + tables.compliance.len() * 8 + tables.row.len() * 4);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(key);
    for v in tables.grid.origin.iter().chain(&tables.grid.step) {
        out.extend_from_slice(&v.to_le_bytes());
    }
    put_u64(&mut out, tables.grid.count[0] as u64);
    put_u64(&mut out, tables.grid.count[1] as u64);
    put_u64(&mut out, tables.vertices as u64);
    put_u64(&mut out, tables.compliance.len() as u64);
    let stats = serde_json::to_vec(&tables.stats).map_err(|e| e.to_string())?;
    put_u64(&mut out, stats.len() as u64);
    out.extend_from_slice(&stats);
    for r in &tables.row {
        out.extend_from_slice(&r.to_le_bytes());
    }
    for c in &tables.compliance {
        out.extend_from_slice(&c.to_le_bytes());
    }
    for h in &tables.response {
        out.extend_from_slice(&h.to_le_bytes());
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    write_atomic(path, &out).map_err(|e| e.to_string())
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len()).ok_or("truncated")?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
}

/// Why a cache file was not used.
#[derive(Debug, Clone, PartialEq)]
pub enum Refused {
    /// No file.
    Missing,
    /// A file of other inputs (stale).
    Stale,
    /// Not a cache file of this layout, or inconsistent.
    Invalid(String),
}

/// Reads the tables at `path` if their key is `key` and the file is consistent with the grid
/// `grid` and `vertices`.
pub fn read(path: &Path, key: &[u8; 32], grid: &ContactGrid, vertices: usize) -> Result<Tables, Refused> {
    if !path.exists() {
        return Err(Refused::Missing);
    }
    let bytes = read_bounded(path, CACHE_CAP).map_err(|e| Refused::Invalid(e.reason()))?;
    let mut r = Reader { bytes: &bytes, at: 0 };
    let bad = Refused::Invalid;
    if r.take(16).map_err(bad)? != MAGIC {
        return Err(Refused::Invalid("not a subtraction cache file of this version".into()));
    }
    if r.take(32).map_err(bad)? != key {
        return Err(Refused::Stale);
    }
    let origin = [r.f64().map_err(bad)?, r.f64().map_err(bad)?];
    let step = [r.f64().map_err(bad)?, r.f64().map_err(bad)?];
    let count = [r.u64().map_err(bad)? as usize, r.u64().map_err(bad)? as usize];
    let got = ContactGrid { origin, step, count };
    if got != *grid {
        return Err(Refused::Invalid("grid differs from the configuration's".into()));
    }
    let nv = r.u64().map_err(bad)? as usize;
    let rows = r.u64().map_err(bad)? as usize;
    if nv != vertices || rows > grid.len() {
        return Err(Refused::Invalid(format!("{nv} vertices and {rows} rows, expected {vertices} and at most {}", grid.len())));
    }
    let stats_len = r.u64().map_err(bad)? as usize;
    let expected = (r.at as u64)
        .checked_add(stats_len as u64)
        .and_then(|n| n.checked_add(grid.len() as u64 * 4))
        .and_then(|n| n.checked_add(rows as u64 * 8))
        .and_then(|n| n.checked_add(rows as u64 * 3 * nv as u64 * 4));
    if expected != Some(bytes.len() as u64) {
        return Err(Refused::Invalid(format!("{} bytes, the header says {expected:?}", bytes.len())));
    }
    let mut stats: TableStats = serde_json::from_slice(r.take(stats_len).map_err(bad)?).map_err(|e| Refused::Invalid(e.to_string()))?;
    stats.cached = true;
    let row: Vec<u32> = r.take(grid.len() * 4).map_err(bad)?.chunks_exact(4).map(|c| u32::from_le_bytes(c.try_into().unwrap())).collect();
    if row.iter().any(|&x| x != u32::MAX && x as usize >= rows) {
        return Err(Refused::Invalid("row index out of range".into()));
    }
    let compliance: Vec<f64> = r.take(rows * 8).map_err(bad)?.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
    let response: Vec<f32> = r.take(rows * 3 * nv * 4).map_err(bad)?.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect();
    if compliance.iter().any(|c| !c.is_finite()) || response.iter().any(|h| !h.is_finite()) {
        return Err(Refused::Invalid("non-finite table entries".into()));
    }
    Ok(Tables { grid: *grid, row, response, compliance, vertices: nv, stats })
}
