//! Outside methods: answers computed by another tool in formats that carry no method name and
//! no forces (NPY arrays, CSV tables; the VTU and PVD readers are `skelbench_report::vtu`),
//! the forces file that may go beside them, and the `entry.toml` of an outside entry that
//! `skelbench merge` adds to a report (`reports/README.md`, "Outside methods in a report").
//! SI units throughout: displacements in m, forces in N, times in s, memory in bytes.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::Deserialize;
use skelbench_metrics::Latency;
use skelbench_scene::files::{read_bounded, MAX_DISPLACEMENTS_BYTES};
use skelbench_scene::Load;

use crate::result::{BuildCost, LoadResult, StepMetric};
use crate::timing::Timing;
use crate::vertices::{Checked, DisplacementsError};

/// The label of a file's method when none is given (`--method`).
pub const DEFAULT_METHOD: &str = "external";

/// The header of a displacement CSV file.
pub const CSV_HEADER: [&str; 5] = ["step", "vertex", "ux", "uy", "uz"];

/// The header of a forces CSV file.
pub const FORCES_HEADER: [&str; 4] = ["step", "fx", "fy", "fz"];

/// The file name of an outside entry's declaration inside its folder.
pub const ENTRY_FILE: &str = "entry.toml";

fn bad(file: &Path, message: impl Into<String>) -> DisplacementsError {
    DisplacementsError { file: file.to_owned(), message: message.into() }
}

/// The bytes of `file`, bounded by [`MAX_DISPLACEMENTS_BYTES`] (a FIFO, a device or an
/// oversized file is refused before anything is read).
pub fn read_file(file: &Path) -> Result<Vec<u8>, DisplacementsError> {
    read_bounded(file, MAX_DISPLACEMENTS_BYTES).map_err(|e| bad(file, format!("cannot read: {}", e.reason())))
}

/// Per step, the displacement of every render vertex (m).
pub type StepFields = Vec<Vec<[f64; 3]>>;

/// Reads an NPY file (format versions 1 to 3): `float64` or `float32`, little-endian, C order,
/// shape `(V, 3)` (one step) or `(S, V, 3)`, in metres.
pub fn read_npy(file: &Path) -> Result<StepFields, DisplacementsError> {
    let bytes = read_file(file)?;
    parse_npy(&bytes).map_err(|m| bad(file, m))
}

/// [`read_npy`] of the bytes of a file.
pub fn parse_npy(bytes: &[u8]) -> Result<StepFields, String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("not an NPY file (no \\x93NUMPY magic)".into());
    }
    let (header_len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize, 12),
        v => return Err(format!("NPY format version {v}: versions 1 to 3 are read")),
    };
    let header = bytes.get(start..start + header_len).ok_or("NPY header longer than the file")?;
    let header = std::str::from_utf8(header).map_err(|_| "NPY header is not text")?;
    let field = |key: &str| -> Result<&str, String> {
        let at = header.find(&format!("'{key}'")).ok_or_else(|| format!("NPY header has no '{key}': {}", header.trim()))?;
        let rest = header[at + key.len() + 2..].trim_start();
        Ok(rest.strip_prefix(':').ok_or_else(|| format!("NPY header: no ':' after '{key}'"))?.trim_start())
    };
    let descr = field("descr")?;
    let size = if descr.starts_with("'<f8'") {
        8
    } else if descr.starts_with("'<f4'") {
        4
    } else {
        let d = descr.split(',').next().unwrap_or("");
        return Err(format!("NPY dtype {d}: expected little-endian float64 '<f8' or float32 '<f4'"));
    };
    if !field("fortran_order")?.starts_with("False") {
        return Err("NPY fortran_order is True: write the array in C order (numpy.ascontiguousarray)".into());
    }
    let shape = field("shape")?;
    let shape = shape.strip_prefix('(').and_then(|s| s.split(')').next()).ok_or("NPY shape is not a tuple")?;
    let dims: Vec<usize> = shape
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.trim_end_matches('L').parse::<usize>().map_err(|_| format!("NPY shape ({shape}): not a tuple of counts")))
        .collect::<Result<_, _>>()?;
    let (steps, vertices) = match dims.as_slice() {
        [v, 3] => (1, *v),
        [s, v, 3] => (*s, *v),
        _ => return Err(format!("NPY shape ({shape}): expected (V, 3) for one step or (S, V, 3)")),
    };
    let data = &bytes[start + header_len..];
    let count = steps.checked_mul(vertices).and_then(|n| n.checked_mul(3)).ok_or("NPY shape too large")?;
    if data.len() != count * size {
        return Err(format!("NPY data: {} bytes, but shape ({shape}) of {size}-byte values needs {}", data.len(), count * size));
    }
    let values: Vec<f64> = if size == 8 {
        data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect()
    } else {
        data.chunks_exact(4).map(|c| f64::from(f32::from_le_bytes(c.try_into().expect("4 bytes")))).collect()
    };
    Ok(values.chunks_exact(3 * vertices.max(1)).take(steps).map(|s| s.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()).collect())
}

/// The rows of a small numeric CSV file whose header must be `header`: per row, its values
/// (the first `integers` columns as counts), `file` naming it in messages.
fn csv_rows(file: &Path, header: &[&str], integers: usize) -> Result<Vec<(Vec<usize>, Vec<f64>)>, DisplacementsError> {
    let bytes = read_file(file)?;
    let text = String::from_utf8(bytes).map_err(|_| bad(file, "not UTF-8 text"))?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let Some((_, first)) = lines.next() else { return Err(bad(file, format!("empty: expected the header {}", header.join(",")))) };
    let got: Vec<&str> = first.trim_start_matches('\u{feff}').split(',').map(str::trim).collect();
    if got != header {
        return Err(bad(file, format!("header {:?}: expected {}", first.trim(), header.join(","))));
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != header.len() {
            return Err(bad(file, format!("line {}: {} columns, expected {} ({})", i + 1, cells.len(), header.len(), header.join(","))));
        }
        let mut ints = Vec::with_capacity(integers);
        for (k, c) in cells[..integers].iter().enumerate() {
            ints.push(c.parse::<usize>().map_err(|_| bad(file, format!("line {}: {} = {c:?}: not a count", i + 1, header[k])))?);
        }
        let mut reals = Vec::with_capacity(header.len() - integers);
        for (k, c) in cells[integers..].iter().enumerate() {
            let x = c.parse::<f64>().map_err(|_| bad(file, format!("line {}: {} = {c:?}: not a number", i + 1, header[integers + k])))?;
            if !x.is_finite() {
                return Err(bad(file, format!("line {}: {} = {c}: not a finite number", i + 1, header[integers + k])));
            }
            reals.push(x);
        }
        rows.push((ints, reals));
    }
    Ok(rows)
}

/// Reads a displacement CSV file: header `step,vertex,ux,uy,uz` (m), one row per step and
/// vertex, every vertex of every step exactly once; `vertices` is the render mesh's count.
pub fn read_csv(file: &Path, vertices: usize) -> Result<StepFields, DisplacementsError> {
    let rows = csv_rows(file, &CSV_HEADER, 2)?;
    let steps = rows.iter().map(|(i, _)| i[0] + 1).max().unwrap_or(0);
    if steps == 0 {
        return Err(bad(file, "no rows"));
    }
    if rows.len() != steps.saturating_mul(vertices) {
        return Err(bad(file, format!("{} rows, but {steps} steps of {vertices} render vertices need {}", rows.len(), steps.saturating_mul(vertices))));
    }
    let mut out: Vec<Vec<Option<[f64; 3]>>> = vec![vec![None; vertices]; steps];
    for (ints, u) in rows {
        let (s, v) = (ints[0], ints[1]);
        if v >= vertices {
            return Err(bad(file, format!("step {s}, vertex {v}: the render mesh has {vertices} vertices (0 to {})", vertices.saturating_sub(1))));
        }
        if out[s][v].replace([u[0], u[1], u[2]]).is_some() {
            return Err(bad(file, format!("step {s}, vertex {v}: given twice")));
        }
    }
    out.into_iter()
        .enumerate()
        .map(|(s, step)| {
            step.into_iter().enumerate().map(|(v, u)| u.ok_or_else(|| bad(file, format!("step {s}, vertex {v}: missing")))).collect()
        })
        .collect()
}

/// Reads a forces CSV file: header `step,fx,fy,fz` (N), one row per step in order `0, 1, ...`.
pub fn read_forces(file: &Path) -> Result<Vec<[f64; 3]>, DisplacementsError> {
    let rows = csv_rows(file, &FORCES_HEADER, 1)?;
    rows.into_iter()
        .enumerate()
        .map(|(k, (i, f))| if i[0] == k { Ok([f[0], f[1], f[2]]) } else { Err(bad(file, format!("step {}: steps must be listed in order 0, 1, ... (expected {k})", i[0]))) })
        .collect()
}

/// The answers of `fields` (per step, one displacement per render vertex, m) to `load`, with the
/// probe forces `forces` (N, one per step) if given, as the method `method`; `file` names the
/// field file in messages. Without forces every force is zero and [`Checked::has_forces`] is
/// false: the caller drops the force metrics ([`crate::score::drop_force_metrics`]).
pub fn answers_of(file: &Path, fields: StepFields, forces: Option<(&Path, Vec<[f64; 3]>)>, load: &Load, vertices: usize, method: &str) -> Result<Checked, DisplacementsError> {
    let expected = load.kind.steps();
    if fields.len() != expected {
        return Err(bad(file, format!("{} steps, but load case {} has {expected}", fields.len(), load.name)));
    }
    if let Some((ffile, f)) = &forces {
        if f.len() != expected {
            return Err(bad(ffile, format!("{} steps, but load case {} has {expected}", f.len(), load.name)));
        }
    }
    if method.is_empty() || method.contains(['\n', '\r']) {
        return Err(bad(file, format!("method = {method:?}: a label is one non-empty line")));
    }
    let mut answers = Vec::with_capacity(expected);
    for (s, u) in fields.into_iter().enumerate() {
        if u.len() != vertices {
            return Err(bad(file, format!("step {s}: {} displacement vectors, but the render mesh has {vertices} vertices", u.len())));
        }
        if let Some((v, k)) = u.iter().enumerate().find_map(|(v, x)| x.iter().position(|c| !c.is_finite()).map(|k| (v, k))) {
            return Err(bad(file, format!("step {s}, vertex {v}, component {k}: {} is not a finite number", u[v][k])));
        }
        let force = forces.as_ref().map_or(Vector3::zeros(), |(_, f)| Vector3::new(f[s][0], f[s][1], f[s][2]));
        answers.push(Ok((force, u.iter().map(|x| Vector3::new(x[0], x[1], x[2])).collect(), None)));
    }
    Ok(Checked { method: method.to_owned(), answers, has_forces: forces.is_some() })
}

/// Clears the force and stiffness figures of `lr` (and their "uninformative" flags): the
/// answers carried no force.
pub fn clear_forces(lr: &mut LoadResult) {
    let dropped = [StepMetric::ForceError.column(), StepMetric::StiffnessError.column()];
    for st in &mut lr.steps {
        st.force = None;
        st.force_error = None;
        st.stiffness_error = None;
        st.uninformative.retain(|m| !dropped.contains(&m.as_str()));
    }
}

/// The `[cost]` table of an `entry.toml`: the cost the entry's authors declare (it is not
/// measured by skelbench).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeclaredCost {
    /// Precompute (s).
    pub precompute_s: f64,
    /// Median update (s).
    pub update_median_s: f64,
    /// 99th-percentile update (s).
    pub update_p99_s: f64,
    /// 99.9th-percentile update (s): the budgets are judged on it.
    pub update_p999_s: f64,
    /// Memory of the precomputed state (bytes).
    pub memory_bytes: u64,
    /// Where the figures come from (machine, threads, how many updates).
    #[serde(default)]
    pub source: String,
}

/// One `[[answers]]` table of an `entry.toml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntryAnswer {
    /// The scene answered.
    pub scene: String,
    /// The load case answered.
    pub load: String,
    /// The displacement file, relative to the entry's folder, in any format `skelbench score`
    /// reads.
    pub file: String,
    /// The forces CSV file (`step,fx,fy,fz`, N) for a format without forces.
    #[serde(default)]
    pub forces: Option<String>,
}

/// An outside entry: the `entry.toml` of its folder.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutsideEntry {
    /// `FAMILY/CONFIG` (any printable text: it is data).
    pub name: String,
    /// One line on what the method is.
    #[serde(default)]
    pub description: String,
    /// The declared cost; without it the entry is not judged for a verdict.
    #[serde(default)]
    pub cost: Option<DeclaredCost>,
    /// The answers, one per load case.
    #[serde(default)]
    pub answers: Vec<EntryAnswer>,
    /// The folder it was read from (not in the file).
    #[serde(skip)]
    pub dir: PathBuf,
}

/// Why an `entry.toml` was refused: one line naming the file.
pub type EntryError = DisplacementsError;

impl OutsideEntry {
    /// Reads `DIR/entry.toml`: unknown keys, a name or description that is not one printable
    /// line, a cost that is not finite and non-negative, or no answers are refused.
    pub fn read(dir: &Path) -> Result<OutsideEntry, EntryError> {
        let file = dir.join(ENTRY_FILE);
        let bytes = read_bounded(&file, skelbench_scene::limits::MAX_MANIFEST_BYTES).map_err(|e| bad(&file, format!("cannot read: {}", e.reason())))?;
        let text = String::from_utf8(bytes).map_err(|_| bad(&file, "not UTF-8 text"))?;
        let mut entry: OutsideEntry = toml::from_str(&text).map_err(|e| bad(&file, e.message().replace('\n', " ")))?;
        entry.dir = dir.to_owned();
        let one_line = |what: &str, s: &str, empty_ok: bool| -> Result<(), EntryError> {
            if (!empty_ok && s.trim().is_empty()) || s.chars().any(char::is_control) {
                return Err(bad(&file, format!("{what} = {s:?}: one line of printable text{}", if empty_ok { "" } else { ", not empty" })));
            }
            Ok(())
        };
        one_line("name", &entry.name, false)?;
        one_line("description", &entry.description, true)?;
        if let Some(c) = &entry.cost {
            one_line("cost.source", &c.source, true)?;
            for (k, x) in [("precompute_s", c.precompute_s), ("update_median_s", c.update_median_s), ("update_p99_s", c.update_p99_s), ("update_p999_s", c.update_p999_s)] {
                if !(x.is_finite() && x >= 0.0) {
                    return Err(bad(&file, format!("cost.{k} = {x}: a finite time in s, at least 0")));
                }
            }
            if !(c.update_median_s <= c.update_p99_s && c.update_p99_s <= c.update_p999_s) {
                return Err(bad(&file, "cost: update_median_s <= update_p99_s <= update_p999_s must hold"));
            }
        }
        if entry.answers.is_empty() {
            return Err(bad(&file, "no [[answers]]: an entry answers at least one load case"));
        }
        for (i, a) in entry.answers.iter().enumerate() {
            if entry.answers[..i].iter().any(|b| b.scene == a.scene && b.load == a.load) {
                return Err(bad(&file, format!("answers: scene {:?}, load {:?} answered twice", a.scene, a.load)));
            }
        }
        Ok(entry)
    }

    /// `(family, config)` of [`OutsideEntry::name`]: split at its first `/` (config empty
    /// without one).
    pub fn family_config(&self) -> (String, String) {
        self.name.split_once('/').map_or((self.name.clone(), String::new()), |(a, b)| (a.to_owned(), b.to_owned()))
    }
}

/// The build cost and timing of a declared cost: a [`Timing`] with the declared quantiles,
/// one round, no intervals and no counted work (nothing was timed by skelbench: the update
/// count is 0).
pub fn declared(cost: &DeclaredCost) -> (BuildCost, Timing) {
    let build = BuildCost {
        seconds: cost.precompute_s,
        memory_bytes: usize::try_from(cost.memory_bytes).unwrap_or(usize::MAX),
        heap_retained_bytes: None,
        heap_peak_bytes: None,
        work: None,
    };
    let latency = Latency {
        updates: 0,
        median: cost.update_median_s,
        p99: cost.update_p99_s,
        p999: cost.update_p999_s,
        max: cost.update_p999_s,
        mean: cost.update_median_s,
        rate: if cost.update_median_s > 0.0 { 1.0 / cost.update_median_s } else { f64::INFINITY },
        over_budget: 0,
    };
    let timing = Timing {
        latency: Some(latency),
        timed: 0,
        trajectory: 0,
        warmup: 0,
        prefix: None,
        moves: 0,
        failed: 0,
        first_failure: None,
        rounds: 1,
        intervals: None,
        work: None,
    };
    (build, timing)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
        let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
        while (10 + h.len() + 1) % 64 != 0 {
            h.push(' ');
        }
        h.push('\n');
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend_from_slice(&(h.len() as u16).to_le_bytes());
        b.extend_from_slice(h.as_bytes());
        b.extend_from_slice(data);
        b
    }

    #[test]
    fn npy_of_one_and_of_several_steps_in_both_precisions() {
        let v: Vec<f64> = (0..12).map(|i| i as f64 * 0.25).collect();
        let f8: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        let one = parse_npy(&npy("<f8", "(4, 3)", &f8)).unwrap();
        assert_eq!((one.len(), one[0].len(), one[0][3]), (1, 4, [2.25, 2.5, 2.75]));
        let two = parse_npy(&npy("<f8", "(2, 2, 3)", &f8)).unwrap();
        assert_eq!((two.len(), two[1][0]), (2, [1.5, 1.75, 2.0]));
        let f4: Vec<u8> = v.iter().flat_map(|x| (*x as f32).to_le_bytes()).collect();
        assert_eq!(parse_npy(&npy("<f4", "(4, 3)", &f4)).unwrap(), one);
        let e = parse_npy(&npy(">f8", "(4, 3)", &f8)).unwrap_err();
        assert!(e.contains("'>f8'"), "{e}");
        let e = parse_npy(&npy("<f8", "(4, 2)", &f8[..64])).unwrap_err();
        assert!(e.contains("expected (V, 3)"), "{e}");
        let e = parse_npy(&npy("<f8", "(5, 3)", &f8)).unwrap_err();
        assert!(e.contains("96 bytes"), "{e}");
    }
}
