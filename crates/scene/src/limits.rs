//! Every bound of skelbench's inputs, in one place: counts and names of a scene, and the size
//! caps of the files read. A bound that depends on another is derived from it here, so that
//! whatever `check` accepts can be generated (the Python pipeline reads these numbers from
//! `skelbench check --resolved`, key `limits`), run, scored and exported:
//!
//! - the render mesh cap [`MAX_RENDER_MESH_BYTES`] is derived from the schema's largest
//!   `render.vertices` ([`MAX_RENDER_VERTICES`]) and the longest text of a vertex and of a
//!   triangle in `render_mesh.json` as the pipeline writes it (Python's `json.dumps` of doubles,
//!   compact separators: `fem_reference/reference/pipeline.py`, `write_render_mesh`);
//! - the reference cap [`MAX_REFERENCE_BYTES`] is a memory bound; the number of render vertices
//!   times the steps of one load case that fit it ([`MAX_REFERENCE_VERTEX_STEPS`]) is derived
//!   from it and the longest text of one displacement (`combine`), and `check` refuses a scene
//!   whose load case would exceed it;
//! - the names of scenes and load cases are at most [`MAX_NAME_BYTES`], so that the longest
//!   file name built from them ([`LONGEST_DERIVED_NAME`]) fits a file system's 255 bytes.

/// Longest file name (one path component) of the file systems skelbench writes to (bytes;
/// Linux's `NAME_MAX`, and that of ext4, XFS, Btrfs, APFS and NTFS).
pub const MAX_FILE_NAME_BYTES: usize = 255;

/// Longest decimal process id in a staging name (`.NAME.tmp-PID`, `.OUT.partial-PID`): a `u32`.
pub const PID_DIGITS: usize = 10;

/// At most this many holes, loads, and depths per load.
pub const MAX_ITEMS: usize = 64;

/// Longest scene name and load-case name (bytes; both `[a-z0-9_]+`, so also characters).
pub const MAX_NAME_BYTES: usize = 64;

/// Smallest allowed `render.vertices`.
pub const MIN_RENDER_VERTICES: i64 = 100;
/// Largest allowed `render.vertices`.
pub const MAX_RENDER_VERTICES: i64 = 1_000_000;

/// Largest scene file read (bytes).
pub const MAX_SCENE_BYTES: usize = 1 << 20;
/// Largest sweep manifest read (bytes).
pub const MAX_MANIFEST_BYTES: u64 = 1 << 20;
/// Largest volume mesh read (bytes).
pub const MAX_VOLUME_MESH_BYTES: u64 = 256 << 20;
/// Largest OBJ file read (bytes).
pub const MAX_OBJ_BYTES: u64 = 256 << 20;
/// Largest file of a report folder (`results.json`, `metrics.csv`, ...) that `compare` and
/// `trend` read (bytes).
pub const MAX_REPORT_FILE_BYTES: u64 = 512 << 20;
/// Largest displacement file read by `skelbench score` (bytes). Such a file answers one load
/// case on the render mesh, as the case's reference does, with every coordinate written in
/// full: about 1.3 times the reference's size (412 kB against 318 kB for box's
/// `indent_center`, 70 bytes per vertex and step). Twice [`MAX_REFERENCE_BYTES`] reads the
/// answer to any case whose reference can be read, and refuses at once what no case needs
/// (a 629 MB file, an endless device).
pub const MAX_DISPLACEMENTS_BYTES: u64 = 2 * MAX_REFERENCE_BYTES;

/// Longest JSON text of a double as Python's `json.dumps` writes it (its `repr`): sign, 17
/// significant digits, the point and a three-digit exponent, `-1.2345678901234567e-308`
/// (bytes).
pub const JSON_DOUBLE_BYTES: u64 = 24;

/// The mesher's vertex count over the target, at most (numerator, denominator): it aims within
/// 1 % of `render.vertices` and keeps the closest of eight meshes; the pipeline refuses to write
/// a mesh above [`MAX_RENDER_MESH_BYTES`] in any case.
pub const RENDER_VERTEX_MARGIN: (u64, u64) = (5, 4);

/// Most vertices a render mesh of the largest scene has ([`MAX_RENDER_VERTICES`] times
/// [`RENDER_VERTEX_MARGIN`]).
pub const MAX_MESH_VERTICES: u64 =
    (MAX_RENDER_VERTICES as u64 * RENDER_VERTEX_MARGIN.0).div_ceil(RENDER_VERTEX_MARGIN.1);

/// Decimal digits of `n` (at least 1).
pub const fn digits(mut n: u64) -> u64 {
    let mut d = 1;
    while n >= 10 {
        n /= 10;
        d += 1;
    }
    d
}

/// Longest text of one vertex in `render_mesh.json`: `[x,y,z],` (bytes).
pub const RENDER_VERTEX_BYTES: u64 = 3 * JSON_DOUBLE_BYTES + 5;

/// Longest text of one triangle: `[i,j,k],` in `triangles` and `s,` in `triangle_surface`
/// (vertex indices below [`MAX_MESH_VERTICES`], surface indices below 1,000: a box has 6
/// surfaces and each of at most [`MAX_ITEMS`] holes at most 4) (bytes).
pub const RENDER_TRIANGLE_BYTES: u64 = (3 * digits(MAX_MESH_VERTICES - 1) + 5) + (3 + 1);

/// Triangles of a closed surface of `V` vertices and genus `g` (Euler): `2 V + 4 (g - 1)`,
/// with `g` at most the number of holes; this is the most beyond `2 V`.
pub const RENDER_EXTRA_TRIANGLES: u64 = 4 * MAX_ITEMS as u64;

/// Bytes of a render mesh that do not grow with its vertices, at most: the header, the scene's
/// recorded inputs (a fraction of its file), the surface names, the features (8 per hole at
/// most) and the load points (one per load case at most, each naming its load cases).
pub const RENDER_MESH_FIXED_BYTES: u64 = MAX_SCENE_BYTES as u64;

/// Largest render mesh read (bytes), derived: the fixed part plus [`MAX_MESH_VERTICES`]
/// vertices and twice as many triangles, each at its longest. About 172 MB; a mesh of the
/// committed scenes is 0.1-0.7 MB.
pub const MAX_RENDER_MESH_BYTES: u64 = RENDER_MESH_FIXED_BYTES
    + MAX_MESH_VERTICES * (RENDER_VERTEX_BYTES + 2 * RENDER_TRIANGLE_BYTES)
    + RENDER_EXTRA_TRIANGLES * RENDER_TRIANGLE_BYTES;

/// Largest reference result (`reference/LOAD.json`) read (bytes): a memory bound (the
/// displacements read take about a third of the file's size again).
pub const MAX_REFERENCE_BYTES: u64 = 256 << 20;

/// Longest text of one vertex's figures in one step of a reference: the displacement
/// `[a,b,c],` with each component rounded to 10 significant digits (`-1.234567891e-100`, 17
/// bytes) and its error estimate `e,` rounded to 4 (`1.234e-100`, 10 bytes) (bytes).
pub const REFERENCE_VERTEX_STEP_BYTES: u64 = (3 * 17 + 5) + (10 + 1);

/// Bytes of a reference that do not grow with its vertices, at most: header, load, provenance
/// and the per-step error summaries of at most [`MAX_ITEMS`] steps.
pub const REFERENCE_FIXED_BYTES: u64 = 1 << 20;

/// Most render vertices times steps of one load case whose reference fits
/// [`MAX_REFERENCE_BYTES`] (derived): `check` refuses a scene whose mesh (at
/// [`RENDER_VERTEX_MARGIN`] over `render.vertices`) times a load's steps exceeds it.
pub const MAX_REFERENCE_VERTEX_STEPS: u64 = (MAX_REFERENCE_BYTES - REFERENCE_FIXED_BYTES) / REFERENCE_VERTEX_STEP_BYTES;

/// Most vertices of the render mesh of a scene asking for `render_vertices` (the mesher's
/// margin, [`RENDER_VERTEX_MARGIN`]).
pub const fn mesh_vertices(render_vertices: u64) -> u64 {
    (render_vertices * RENDER_VERTEX_MARGIN.0).div_ceil(RENDER_VERTEX_MARGIN.1)
}

/// Most steps a load case may have on a scene asking for `render_vertices`, so that its
/// reference fits [`MAX_REFERENCE_BYTES`] (at most [`MAX_ITEMS`]).
pub const fn max_steps(render_vertices: u64) -> u64 {
    let n = MAX_REFERENCE_VERTEX_STEPS / mesh_vertices(render_vertices);
    if n < MAX_ITEMS as u64 { n } else { MAX_ITEMS as u64 }
}

/// Longest method id part used in file names (`FAMILY-CONFIG`, bytes); the registry's longest
/// is far below.
pub const MAX_METHOD_ID_BYTES: usize = 64;

/// Longest suffix a staging write adds to a file name: `.` before and `.tmp-PID` after
/// (`files::write_atomic`), or Python's `.` and `.XXXXXXXX.tmp` (`atomic.py`) (bytes).
pub const STAGING_BYTES: usize = 1 + ".tmp-".len() + PID_DIGITS;

/// The longest file name skelbench and the pipeline build from a scene name and a load name
/// (bytes), each of its patterns with the names at [`MAX_NAME_BYTES`]:
/// - `SCENE` (folders `meshes/SCENE`, `.cache/reference/SCENE`);
/// - `LOAD.json`, `LOAD.vtu` (references);
/// - `KEY16.LOAD.p1.nozone.h1.4142.v99.npz` (the pipeline's cached levels);
/// - `SCENE-LOAD-FAMILY-CONFIG-step63.vtu` (`deform`);
/// - `TABLE_SCENE.EXT`, `map_SCENE.png` (report charts, table ids below 32 bytes);
///
/// each with its staging suffix ([`STAGING_BYTES`]).
pub const LONGEST_DERIVED_NAME: usize = {
    let n = MAX_NAME_BYTES;
    let patterns = [
        n,
        n + ".json".len(),
        16 + 1 + n + ".p1.nozone".len() + ".h1.4142".len() + ".v99".len() + ".npz".len(),
        n + 1 + n + 1 + MAX_METHOD_ID_BYTES + "-step63".len() + ".vtu".len(),
        32 + 1 + n + ".json".len(),
    ];
    let mut longest = 0;
    let mut i = 0;
    while i < patterns.len() {
        if patterns[i] > longest {
            longest = patterns[i];
        }
        i += 1;
    }
    longest + STAGING_BYTES
};

const _: () = assert!(LONGEST_DERIVED_NAME <= MAX_FILE_NAME_BYTES);

/// Longest UTC stamp in `OUT.previous-UTC` (bytes): the run's start, colons removed, is 18
/// (`2026-01-02T030405Z`); this leaves room for a fraction of a second.
pub const UTC_STAMP_BYTES: usize = 30;

/// Longest final component of a report folder (`--out`, bytes), so that its siblings
/// `.OUT.partial-PID`, `.OUT.lock` and `OUT.previous-UTC` fit [`MAX_FILE_NAME_BYTES`].
pub const MAX_OUT_NAME_BYTES: usize = {
    let partial = 1 + ".partial-".len() + PID_DIGITS;
    let previous = ".previous-".len() + UTC_STAMP_BYTES;
    MAX_FILE_NAME_BYTES - if partial > previous { partial } else { previous }
};

/// The limits the Python pipeline needs, as `skelbench check --resolved` writes them (key
/// `limits` of the resolved scene).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Limits {
    /// [`MAX_NAME_BYTES`].
    pub name_bytes: usize,
    /// [`MIN_RENDER_VERTICES`].
    pub min_render_vertices: i64,
    /// [`MAX_RENDER_VERTICES`].
    pub max_render_vertices: i64,
    /// [`MAX_RENDER_MESH_BYTES`]: the pipeline refuses to write a larger render mesh.
    pub render_mesh_bytes: u64,
    /// [`MAX_REFERENCE_BYTES`]: the pipeline refuses to write a larger reference.
    pub reference_bytes: u64,
    /// [`MAX_VOLUME_MESH_BYTES`]: the pipeline refuses to write a larger volume mesh.
    pub volume_mesh_bytes: u64,
}

/// The one [`Limits`] value.
pub const LIMITS: Limits = Limits {
    name_bytes: MAX_NAME_BYTES,
    min_render_vertices: MIN_RENDER_VERTICES,
    max_render_vertices: MAX_RENDER_VERTICES,
    render_mesh_bytes: MAX_RENDER_MESH_BYTES,
    reference_bytes: MAX_REFERENCE_BYTES,
    volume_mesh_bytes: MAX_VOLUME_MESH_BYTES,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn longest_json_double_is_counted() {
        // The longest shortest-round-trip text of a double: 17 significant digits, a
        // three-digit negative exponent, a sign.
        let x = -1.2345678901234567e-308_f64;
        let text = serde_json::to_string(&x).unwrap();
        assert!(text.len() as u64 <= JSON_DOUBLE_BYTES, "{text}");
        assert_eq!("-1.2345678901234567e-308".len() as u64, JSON_DOUBLE_BYTES);
    }

    #[test]
    fn render_mesh_cap_holds_the_largest_scene_at_its_longest() {
        assert_eq!(digits(0), 1);
        assert_eq!(digits(999_999), 6);
        assert_eq!(digits(1_000_000), 7);
        assert_eq!(MAX_MESH_VERTICES, 1_250_000);
        // the longest text of a vertex and its two triangles, written out
        let vertex = format!("[{0},{0},{0}],", "-1.2345678901234567e-308");
        let index = (MAX_MESH_VERTICES - 1).to_string();
        let triangle = format!("[{0},{0},{0}],999,", index);
        assert_eq!(vertex.len() as u64, RENDER_VERTEX_BYTES);
        assert_eq!(triangle.len() as u64, RENDER_TRIANGLE_BYTES);
        let per_vertex = vertex.len() as u64 + 2 * triangle.len() as u64;
        assert!(MAX_RENDER_MESH_BYTES >= MAX_MESH_VERTICES * per_vertex + RENDER_MESH_FIXED_BYTES);
        // the old 64 MiB cap held about 690,000 vertices of the pipeline's typical text, not
        // the schema's 1,000,000
        assert!(MAX_RENDER_MESH_BYTES > 64 << 20);
        assert!(MAX_RENDER_MESH_BYTES < 4 << 30, "{MAX_RENDER_MESH_BYTES}");
    }

    #[test]
    fn reference_steps_follow_from_the_cap() {
        let text = format!("[{0},{0},{0}],1.234e-100,", "-1.234567891e-100");
        assert_eq!(text.len() as u64, REFERENCE_VERTEX_STEP_BYTES);
        // the committed scenes: at most 8,000 render vertices, every depth count allowed
        assert_eq!(max_steps(8_000), MAX_ITEMS as u64);
        // the largest scene: a few depths per load case
        let at_max = max_steps(MAX_RENDER_VERTICES as u64);
        assert!((1..MAX_ITEMS as u64).contains(&at_max), "{at_max}");
        let bytes = REFERENCE_FIXED_BYTES + at_max * mesh_vertices(MAX_RENDER_VERTICES as u64) * REFERENCE_VERTEX_STEP_BYTES;
        assert!(bytes <= MAX_REFERENCE_BYTES);
        let one_more = REFERENCE_FIXED_BYTES + (at_max + 1) * mesh_vertices(MAX_RENDER_VERTICES as u64) * REFERENCE_VERTEX_STEP_BYTES;
        assert!(one_more > MAX_REFERENCE_BYTES);
    }

    #[test]
    fn derived_names_fit_a_file_name() {
        let name = "n".repeat(MAX_NAME_BYTES);
        let method = "m".repeat(MAX_METHOD_ID_BYTES);
        let pid = u32::MAX.to_string();
        let names = [
            format!(".{name}.tmp-{pid}"),
            format!(".{name}.json.tmp-{pid}"),
            format!(".{}.{name}.p1.nozone.h1.4142.v99.npz.tmp-{pid}", "k".repeat(16)),
            format!(".{name}-{name}-{method}-step63.vtu.tmp-{pid}"),
        ];
        for n in &names {
            assert!(n.len() <= LONGEST_DERIVED_NAME, "{n}");
            assert!(n.len() <= MAX_FILE_NAME_BYTES, "{n}");
        }
        assert!("2026-01-02T030405Z".len() <= UTC_STAMP_BYTES);
        let utc = "u".repeat(UTC_STAMP_BYTES);
        let out = "o".repeat(MAX_OUT_NAME_BYTES);
        assert!(format!(".{out}.partial-{pid}").len() <= MAX_FILE_NAME_BYTES);
        assert!(format!(".{out}.lock").len() <= MAX_FILE_NAME_BYTES);
        assert_eq!(format!("{out}.previous-{utc}").len(), MAX_FILE_NAME_BYTES);
        let too_long = "o".repeat(MAX_OUT_NAME_BYTES + 1);
        assert!(format!("{too_long}.previous-{utc}").len() > MAX_FILE_NAME_BYTES);
    }
}
