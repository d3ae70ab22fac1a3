//! A report folder as `compare` and `trend` read it: the format and completion checks, the
//! compared columns of `metrics.csv` and `cost.csv`, the references and trained configurations.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use skelbench_report::run_info::RunInfo;

use super::*;

/// A report folder as read for comparison: per metric, per row, the value (`None` for an
/// empty cell: the step or build failed).
#[derive(Debug, Clone)]
pub struct ReportData {
    /// The folder.
    pub dir: PathBuf,
    /// Its `run.json`.
    pub run: RunInfo,
    /// The run's settings (`results.json` `settings`), if there.
    pub settings: Option<serde_json::Value>,
    /// `metric column -> row -> value`.
    pub values: BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>>,
    /// SHA-256 of each `(scene, load)` reference the run measured against (`results.json`
    /// `reference_sha256` per scene).
    pub references: BTreeMap<(String, String), String>,
    /// The `(scene, method)` pairs of the configurations that trained on the references of
    /// their scene (`results.json` `calibrations`): their accuracy on every load of a scene
    /// moves with any of its references.
    pub trained: BTreeSet<(String, String)>,
}

/// The files a folder needs to be read as a report.
pub const REQUIRED_FILES: [&str; 4] = ["run.json", "results.json", "metrics.csv", "cost.csv"];

/// The format tag of a report's `results.json`.
pub const REPORT_FORMAT: &str = skelbench_report::report::REPORT_FORMAT;

/// The report format version that compare and trend read (`results.json` `"version"`; the
/// columns of its CSV tables are those of this version).
pub const REPORT_VERSION: u64 = skelbench_report::report::REPORT_VERSION as u64;

/// Reads `results.json` of the report folder `dir` and checks that it is a `skelbench-report`
/// of version [`REPORT_VERSION`]; returns its contents. Fails with one line naming the file
/// and, for another version (or none), that version and the one read here, e.g.
/// `OLD/results.json: report format version 1; this skelbench reads version 2 (regenerate the
/// report with skelbench run)`.
pub fn check_report_format(dir: &Path) -> Result<serde_json::Value> {
    read_results(dir)?.map_err(anyhow::Error::msg)
}

/// [`check_report_format`], telling apart a file that cannot be read or is not JSON (`Err`)
/// from a readable one of another format or version (`Ok(Err(line))`, the one-line reason).
pub fn read_results(dir: &Path) -> Result<std::result::Result<serde_json::Value, String>> {
    let path = dir.join("results.json");
    let bytes = read_report_file(&path)?;
    let v: serde_json::Value = serde_json::from_slice(&bytes).with_context(|| format!("{}: not JSON", path.display()))?;
    if v.get("format").and_then(|f| f.as_str()) != Some(REPORT_FORMAT) {
        return Ok(Err(format!("{}: not a {REPORT_FORMAT} file", path.display())));
    }
    let reads = format!("this skelbench reads version {REPORT_VERSION}");
    Ok(match v.get("version") {
        Some(x) if x.as_u64() == Some(REPORT_VERSION) => Ok(v),
        Some(x) if x.as_u64().is_some_and(|n| n > REPORT_VERSION) => {
            Err(format!("{}: report format version {x}; {reads} (a newer skelbench wrote it)", path.display()))
        }
        Some(x) => Err(format!("{}: report format version {x}; {reads} (regenerate the report with skelbench run)", path.display())),
        None => Err(format!("{}: no report format version; {reads} (regenerate the report with skelbench run)", path.display())),
    })
}

/// Reads a file of a report folder: a regular file of at most
/// [`skelbench_scene::files::MAX_REPORT_FILE_BYTES`]; one line naming it otherwise.
pub fn read_report_file(path: &Path) -> Result<Vec<u8>> {
    Ok(skelbench_scene::files::read_bounded(path, skelbench_scene::files::MAX_REPORT_FILE_BYTES)?)
}

/// Fails with one line unless the report folder `dir` carries the completion marker
/// ([`skelbench_report::folder::COMPLETE`]): a folder without it is a run that was killed or failed
/// before it finished (or one written before the marker existed), whose files may come from
/// different runs.
pub fn check_complete(dir: &Path) -> Result<()> {
    if !skelbench_report::folder::is_complete(dir) {
        bail!(
            "{}: not a complete report (no {} marker: the run that wrote it was interrupted or failed before finishing); rerun skelbench run",
            dir.display(),
            skelbench_report::folder::COMPLETE
        );
    }
    Ok(())
}

fn parse_cell(cell: &str, path: &Path, line: usize, column: &str) -> Result<Option<f64>> {
    let cell = cell.trim();
    if cell.is_empty() {
        return Ok(None);
    }
    cell.parse::<f64>().map(Some).with_context(|| format!("{}: line {line}: column {column}: {cell:?} is not a number", path.display()))
}

fn read_table(path: &Path, columns: &[&'static str], key_columns: &[&str]) -> Result<BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>>> {
    let bytes = read_report_file(path)?;
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let header = r.headers().with_context(|| format!("{}: no header line", path.display()))?.clone();
    let index = |name: &str| -> Result<usize> {
        header.iter().position(|h| h == name).with_context(|| format!("{}: no column {name}", path.display()))
    };
    let keys: Vec<usize> = key_columns.iter().map(|k| index(k)).collect::<Result<_>>()?;
    let cols: Vec<usize> = columns.iter().map(|c| index(c)).collect::<Result<_>>()?;
    let mut out: BTreeMap<&'static str, BTreeMap<RowKey, Option<f64>>> = columns.iter().map(|c| (*c, BTreeMap::new())).collect();
    for (n, rec) in r.records().enumerate() {
        let line = n + 2;
        let rec = rec.with_context(|| format!("{}: line {line}: not CSV", path.display()))?;
        let get = |i: usize| rec.get(i).unwrap_or("").to_string();
        let key = if keys.len() == 4 {
            RowKey { scene: get(keys[0]), load: get(keys[1]), step: get(keys[2]), method: get(keys[3]) }
        } else {
            RowKey { scene: get(keys[0]), load: "-".into(), step: "-".into(), method: get(keys[1]) }
        };
        for (c, &i) in columns.iter().zip(&cols) {
            let v = parse_cell(rec.get(i).unwrap_or(""), path, line, c)?;
            if out.get_mut(c).expect("every column").insert(key.clone(), v).is_some() {
                bail!("{}: line {line}: row {key} appears twice", path.display());
            }
        }
    }
    Ok(out)
}

impl ReportData {
    /// Reads the report folder `dir`. Fails with one line naming the folder and what is wrong
    /// when it is not a report, naming the version when it is a report of another format
    /// version than [`REPORT_VERSION`] ([`check_report_format`]), or when it lacks the
    /// completion marker ([`check_complete`]).
    pub fn read(dir: &Path) -> Result<ReportData> {
        if !dir.is_dir() {
            bail!("{}: no such report folder", dir.display());
        }
        ReportData::read_with(dir, true)
    }

    /// [`ReportData::read`] without the completion marker: for a run reading the report it is
    /// writing, before it marks it complete.
    pub fn read_in_progress(dir: &Path) -> Result<ReportData> {
        ReportData::read_with(dir, false)
    }

    fn read_with(dir: &Path, complete: bool) -> Result<ReportData> {
        if !dir.is_dir() {
            bail!("{}: no such report folder", dir.display());
        }
        // The format version is checked before the tables: a report of another version has
        // other columns, and the version is what to tell.
        let mut results = None;
        for f in REQUIRED_FILES {
            // `exists`: a required file that is not a regular file is refused by its read,
            // naming what it is.
            if !dir.join(f).exists() {
                bail!("{}: not a skelbench report folder (no {f})", dir.display());
            }
            if f == "results.json" {
                results = Some(check_report_format(dir)?);
            }
        }
        let results = results.expect("results.json is a required file");
        if complete {
            check_complete(dir)?;
        }
        let run_path = dir.join("run.json");
        let run: RunInfo = serde_json::from_slice(&read_report_file(&run_path)?)
            .with_context(|| format!("{}: not a skelbench run.json", run_path.display()))?;
        let mut references = BTreeMap::new();
        let mut trained = BTreeSet::new();
        for sc in results.get("scenes").and_then(|x| x.as_array()).into_iter().flatten() {
            let name = sc.get("scene").and_then(|x| x.as_str()).unwrap_or_default();
            for c in sc.get("calibrations").and_then(|x| x.as_array()).into_iter().flatten() {
                if let Some(method) = c.get("method").and_then(|x| x.as_str()) {
                    trained.insert((name.to_string(), method.to_string()));
                }
            }
            for (load, sha) in sc.get("reference_sha256").and_then(|x| x.as_object()).into_iter().flatten() {
                if let Some(sha) = sha.as_str() {
                    references.insert((name.to_string(), load.clone()), sha.to_string());
                }
            }
        }
        let settings = results.get("settings").cloned();
        let mut values = BTreeMap::new();
        for file in ["metrics.csv", "cost.csv"] {
            let columns: Vec<&'static str> = METRICS.iter().filter(|m| m.file == file).map(|m| m.column).collect();
            let keys: &[&str] = if file == "metrics.csv" { &["scene", "load", "step", "method"] } else { &["scene", "method"] };
            values.extend(read_table(&dir.join(file), &columns, keys)?);
        }
        Ok(ReportData { dir: dir.to_path_buf(), run, settings, values, references, trained })
    }

    /// Every row key of the report.
    pub fn rows(&self) -> BTreeSet<RowKey> {
        self.values.values().flat_map(|m| m.keys().cloned()).collect()
    }
}
