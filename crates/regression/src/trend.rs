//! The trend page: each headline metric of every scene across a folder of past reports.
//!
//! Every sub-folder of the folder that holds a report (`run.json`, `summary.csv` and a
//! `results.json` of format `skelbench-report` version [`REPORT_VERSION`]) is one point in
//! time, ordered by the start time its `run.json` records. Per scene, one chart with four
//! panels, one line per method configuration: the relative L2 field error (mean over the load
//! steps, `summary.csv` `rel_l2_mean`), the force error and the stiffness error (means over the
//! indentation depths, `force_error_mean`, `stiffness_error_mean`) and the p99.9 update time
//! (`p999_update_s`), all log scale. The page, `index.html`, lists the reports (with the
//! verdict of their `compare.json` where there is one) and, per scene, the chart and the latest
//! values beside the previous report's (errors in percent).
//!
//! A sub-folder that is not a report (a file missing, or a `results.json` of another format),
//! or is a report of another format version, is skipped with a one-line reason (for another
//! version, the version it has and the one read here), listed on the page and by the command;
//! a folder whose `run.json`, `results.json` or `summary.csv` cannot be read or parsed is an
//! error.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use skelbench_report::charts;
use crate::compare::{read_results, REPORT_VERSION};
use skelbench_report::run_info::RunInfo;
use skelbench_report::report::Table;
use crate::trend_chart::{TrendChart, TrendPanel};
use skelbench_report::units::{Quantity, Unit};

/// The headline metrics of the trend: `(summary.csv column, axis title)`.
pub const HEADLINE_METRICS: [(&str, &str); 4] = [
    ("rel_l2_mean", "relative L2 field error"),
    ("force_error_mean", "force error (indent)"),
    ("stiffness_error_mean", "stiffness error (indent)"),
    ("p999_update_s", "p99.9 update (s)"),
];

/// The time columns of [`HEADLINE_METRICS`] (the others are fractions, shown in percent).
const TIME_METRICS: [&str; 1] = ["p999_update_s"];

/// A sub-folder that [`collect`] skipped, and why (one line).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Skipped {
    /// The folder.
    pub dir: PathBuf,
    /// Why: not a report (a file missing, or a `results.json` of another format), or a report
    /// of another format version (naming it).
    pub reason: String,
}

/// One past report.
#[derive(Debug, Clone)]
pub struct TrendPoint {
    /// Its folder.
    pub dir: PathBuf,
    /// Its `run.json`.
    pub run: RunInfo,
    /// `(scene, method) -> column -> value` from `summary.csv`.
    pub values: BTreeMap<(String, String), BTreeMap<String, Option<f64>>>,
    /// The `(scene, method)` rows in file order (the run's order).
    pub order: Vec<(String, String)>,
    /// The verdict of its `compare.json`, if any: `Some(true)` for a regression.
    pub regression: Option<bool>,
}

type Rows = (BTreeMap<(String, String), BTreeMap<String, Option<f64>>>, Vec<(String, String)>);

fn read_summary(path: &Path) -> Result<Rows> {
    let bytes = crate::compare::read_report_file(path)?;
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let header = r.headers().with_context(|| format!("{}: no header line", path.display()))?.clone();
    let col = |name: &str| header.iter().position(|h| h == name).with_context(|| format!("{}: no column {name}", path.display()));
    let (scene, method) = (col("scene")?, col("method")?);
    let cols: Vec<(&str, usize)> = HEADLINE_METRICS.iter().map(|(c, _)| Ok((*c, col(c)?))).collect::<Result<_>>()?;
    let mut out = BTreeMap::new();
    let mut order = Vec::new();
    for (n, rec) in r.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: line {}: not CSV", path.display(), n + 2))?;
        let mut row = BTreeMap::new();
        for (c, i) in &cols {
            let cell = rec.get(*i).unwrap_or("").trim();
            let v = if cell.is_empty() {
                None
            } else {
                Some(cell.parse::<f64>().with_context(|| format!("{}: line {}: column {c}: {cell:?} is not a number", path.display(), n + 2))?)
            };
            row.insert(c.to_string(), v);
        }
        let key = (rec.get(scene).unwrap_or("").to_string(), rec.get(method).unwrap_or("").to_string());
        order.push(key.clone());
        out.insert(key, row);
    }
    Ok((out, order))
}

impl TrendPoint {
    /// Reads the report in `dir`; `Ok(Err(reason))` if the folder is not a report (a file
    /// missing) or is a report of another format version than [`REPORT_VERSION`] (the reason
    /// names its version).
    pub fn read(dir: &Path) -> Result<std::result::Result<TrendPoint, String>> {
        let (run_path, summary) = (dir.join("run.json"), dir.join("summary.csv"));
        for f in ["run.json", "summary.csv", "results.json"] {
            if !dir.join(f).exists() {
                return Ok(Err(format!("not a report folder (no {f})")));
            }
        }
        if let Err(reason) = read_results(dir)? {
            return Ok(Err(reason));
        }
        if !skelbench_report::folder::is_complete(dir) {
            return Ok(Err(format!(
                "not a complete report (no {} marker: its run was interrupted or failed before finishing)",
                skelbench_report::folder::COMPLETE
            )));
        }
        let run: RunInfo = serde_json::from_slice(&crate::compare::read_report_file(&run_path)?)
            .with_context(|| format!("{}: not a skelbench run.json", run_path.display()))?;
        let regression = crate::compare::read_report_file(&dir.join("compare.json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<crate::compare::Comparison>(&b).ok())
            .map(|c| c.is_regression());
        let (values, order) = read_summary(&summary)?;
        Ok(Ok(TrendPoint { dir: dir.to_path_buf(), run, values, order, regression }))
    }
}

/// The reports among the sub-folders of `dir`, oldest first (by `run.json` start time, then
/// folder name); the folders skipped (not reports, or reports of another format version) are
/// returned second, with the reason.
pub fn collect(dir: &Path) -> Result<(Vec<TrendPoint>, Vec<Skipped>)> {
    if !dir.is_dir() {
        bail!("{}: no such folder of reports", dir.display());
    }
    let mut subdirs: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot list {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    subdirs.sort();
    let mut points = Vec::new();
    let mut skipped = Vec::new();
    for d in subdirs {
        match TrendPoint::read(&d)? {
            Ok(p) => points.push(p),
            Err(reason) => skipped.push(Skipped { dir: d, reason }),
        }
    }
    points.sort_by(|a, b| (&a.run.started, &a.dir).cmp(&(&b.run.started, &b.dir)));
    Ok((points, skipped))
}

/// What [`write`] wrote.
#[derive(Debug, Clone)]
pub struct TrendPage {
    /// The reports, oldest first.
    pub reports: Vec<PathBuf>,
    /// Folders skipped (not reports, or reports of another format version), with the reason.
    pub skipped: Vec<Skipped>,
    /// The scenes charted.
    pub scenes: Vec<String>,
    /// The page.
    pub index: PathBuf,
}

/// Reads every report under `reports_dir` and writes the trend page into `out`: `index.html`
/// and `trend_SCENE.svg` / `.png` per scene. The folder `out` itself is skipped if it is under
/// `reports_dir`.
pub fn write(reports_dir: &Path, out: &Path) -> Result<TrendPage> {
    let (points, mut skipped) = collect(reports_dir)?;
    let out_abs = std::fs::canonicalize(out).ok();
    skipped.retain(|s| std::fs::canonicalize(&s.dir).ok() != out_abs || out_abs.is_none());
    if points.is_empty() {
        // One line; where a folder was skipped for its format version, the first such reason.
        let version = skipped.iter().find(|s| s.reason.contains("report format version"));
        match version {
            Some(s) => bail!(
                "{}: no report folder of format version {REPORT_VERSION} in it ({} skipped; {})",
                reports_dir.display(),
                skipped.len(),
                s.reason
            ),
            None => bail!("{}: no report folders in it (a report folder holds run.json, summary.csv and results.json)", reports_dir.display()),
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    // Scenes and methods in first-seen order, oldest report first.
    let mut scenes: Vec<String> = Vec::new();
    let mut labels: Vec<String> = Vec::new();
    for p in &points {
        for (scene, method) in &p.order {
            if !scenes.contains(scene) {
                scenes.push(scene.clone());
            }
            if !labels.contains(method) {
                labels.push(method.clone());
            }
        }
    }
    let latest = points.last().expect("non-empty");
    let runs: Vec<String> = (1..=points.len()).map(|k| format!("#{k}")).collect();
    // The folders as shown: relative to the page, never a path of the machine.
    let shown = |d: &Path| skelbench_report::html::relative_href(out, d).unwrap_or_else(|| skelbench_report::html::shown_path(&d.display().to_string()));
    let reports_shown = shown(reports_dir);
    let mut page = skelbench_report::html::Page::new("skelbench trend");
    let sweeps = reports_dir.join("sweeps").join("index.html");
    if sweeps.is_file() {
        if let Some(href) = skelbench_report::html::relative_href(out, &sweeps) {
            page.link("sweep report", &href);
        }
    }
    let suite = reports_dir.join("default-suite").join("index.html");
    if suite.is_file() {
        if let Some(href) = skelbench_report::html::relative_href(out, &suite) {
            page.link("suite report (committed example)", &href);
        }
    }
    page.section(2, "Reports");
    page.paragraph(&format!("{} reports in `{}`, oldest first, ordered by the start time in their `run.json`. Per scene: the mean relative L2 field error over the load steps, the mean force error and the mean stiffness error over the indentation depths, and the p99.9 update time of every method configuration, log scale; a gap where a report lacks the value (a failed build or a method not run). In the tables, errors in percent and times in the unit of the column head.", points.len(), reports_shown));
    let mut t = Table { header: ["#", "started (UTC)", "report", "git revision", "compare"].iter().map(|s| s.to_string()).collect(), rows: Vec::new() };
    let mut links = Vec::new();
    for (k, p) in points.iter().enumerate() {
        let name = p.dir.file_name().map_or_else(|| p.dir.display().to_string(), |n| n.to_string_lossy().into_owned());
        if let Some(href) = p.dir.join("index.html").is_file().then(|| skelbench_report::html::relative_href(out, &p.dir.join("index.html"))).flatten() {
            links.push((name.clone(), href));
        }
        t.rows.push(vec![
            (k + 1).to_string(),
            p.run.started.clone(),
            name,
            format!("{}{}", &p.run.git_revision[..p.run.git_revision.len().min(10)], if p.run.git_dirty == Some(true) { " (dirty)" } else { "" }),
            match p.regression {
                None => "-".into(),
                Some(true) => "regression".into(),
                Some(false) => "no regression".into(),
            },
        ]);
    }
    page.table(&t);
    if !links.is_empty() {
        let items: Vec<String> = links.iter().map(|(n, h)| format!("<a href=\"{}\">{}</a>", skelbench_report::html::escape(h), skelbench_report::html::escape(n))).collect();
        page.raw(&format!("<p>Pages of the reports: {}</p>\n", items.join(", ")));
    }
    for scene in &scenes {
        let methods: Vec<&String> = labels.iter().filter(|m| points.iter().any(|p| p.values.contains_key(&(scene.clone(), (*m).clone())))).collect();
        let panels: Vec<TrendPanel> = HEADLINE_METRICS
            .iter()
            .map(|(column, desc)| TrendPanel {
                y_desc: desc.to_string(),
                series: methods
                    .iter()
                    .map(|m| {
                        let key = (scene.clone(), (*m).clone());
                        ((*m).clone(), points.iter().map(|p| p.values.get(&key).and_then(|r| r.get(*column).copied().flatten())).collect())
                    })
                    .collect(),
            })
            .collect();
        let fig = TrendChart { title: format!("{scene}: headline metrics across the reports"), runs: runs.clone(), panels, labels: labels.clone() };
        let stem = format!("trend_{scene}");
        charts::render(&fig, out, &stem).map_err(|e| anyhow::anyhow!("chart {stem}: {e}"))?;
        page.section(2, scene);
        page.figure(out, "", &stem, &format!("{scene}: relative L2 field error, force error, stiffness error and p99.9 update per method configuration across the reports."), false);
        let prev = (points.len() > 1).then(|| &points[points.len() - 2]);
        let get = |p: &TrendPoint, m: &String, column: &str| p.values.get(&(scene.clone(), m.clone())).and_then(|r| r.get(column).copied().flatten());
        // One unit per metric, shared by its latest and previous columns.
        let unit_of = |column: &str| {
            if TIME_METRICS.contains(&column) {
                let values = methods.iter().flat_map(|m| std::iter::once(get(latest, m, column)).chain(prev.map(|p| get(p, m, column)))).flatten();
                Unit::of(Quantity::Seconds, values)
            } else {
                skelbench_report::units::PERCENT
            }
        };
        let units: Vec<Unit> = HEADLINE_METRICS.iter().map(|(c, _)| unit_of(c)).collect();
        let mut header = vec!["method".to_string()];
        for ((_, desc), u) in HEADLINE_METRICS.iter().zip(&units) {
            let name = desc.split(" (").next().unwrap_or(desc);
            header.push(u.head(&format!("{name}: latest")));
            header.push(u.head("previous"));
        }
        let mut t = Table { header, rows: Vec::new() };
        for m in &methods {
            let mut row = vec![(*m).clone()];
            for ((column, _), u) in HEADLINE_METRICS.iter().zip(&units) {
                row.push(u.cell(get(latest, m, column)));
                row.push(prev.map_or("-".into(), |p| u.cell(get(p, m, column))));
            }
            t.rows.push(row);
        }
        page.table(&t);
    }
    if !skipped.is_empty() {
        page.section(2, "Skipped");
        let abs = reports_dir.display().to_string();
        let items: Vec<String> = skipped.iter().map(|s| format!("`{}`: {}", shown(&s.dir), s.reason.replace(&abs, &reports_shown))).collect();
        page.list(&items);
    }
    let index = out.join("index.html");
    skelbench_scene::files::write_atomic(&index, page.finish().as_bytes())?;
    Ok(TrendPage { reports: points.iter().map(|p| p.dir.clone()).collect(), skipped, scenes, index })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(dir: &Path, version: Option<u64>, started: &str) {
        std::fs::create_dir_all(dir).unwrap();
        let mut results = serde_json::json!({ "format": "skelbench-report" });
        if let Some(v) = version {
            results["version"] = v.into();
        }
        std::fs::write(dir.join("results.json"), serde_json::to_vec(&results).unwrap()).unwrap();
        std::fs::write(dir.join("run.json"), format!("{{\"started\": \"{started}\"}}")).unwrap();
        let summary = if version == Some(2) {
            "scene,method,built,rel_l2_mean,force_error_mean,stiffness_error_mean,median_update_s,p999_update_s\nbox,zero/field,true,1,1,1,1e-9,2e-9\n"
        } else {
            "scene,method,built,vertex_rms_mean,force_error_mean,median_update_s\nbox,zero/field,true,1,1,1e-9\n"
        };
        std::fs::write(dir.join("summary.csv"), summary).unwrap();
        std::fs::write(dir.join(skelbench_report::folder::COMPLETE), skelbench_report::folder::COMPLETE_TEXT).unwrap();
    }

    #[test]
    fn a_report_of_another_version_is_skipped_naming_its_version() {
        let d = std::env::temp_dir().join(format!("skelbench-trend-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        report(&d.join("old"), Some(1), "2020-01-01T00:00:00Z");
        report(&d.join("unversioned"), None, "2019-01-01T00:00:00Z");
        report(&d.join("new"), Some(2), "2030-01-01T00:00:00Z");
        std::fs::create_dir_all(d.join("other")).unwrap();
        report(&d.join("killed"), Some(2), "2031-01-01T00:00:00Z");
        std::fs::remove_file(d.join("killed").join(skelbench_report::folder::COMPLETE)).unwrap();
        let (points, skipped) = collect(&d).unwrap();
        assert_eq!(points.len(), 1);
        assert_eq!(points[0].values[&("box".to_string(), "zero/field".to_string())]["p999_update_s"], Some(2e-9));
        let reasons: BTreeMap<String, String> =
            skipped.iter().map(|s| (s.dir.file_name().unwrap().to_string_lossy().into_owned(), s.reason.clone())).collect();
        assert_eq!(reasons.len(), 4, "{reasons:?}");
        assert!(reasons["killed"].starts_with("not a complete report (no COMPLETE marker"), "{}", reasons["killed"]);
        assert_eq!(
            reasons["old"],
            format!("{}: report format version 1; this skelbench reads version 2 (regenerate the report with skelbench run)", d.join("old/results.json").display())
        );
        assert!(reasons["unversioned"].contains("no report format version; this skelbench reads version 2"), "{}", reasons["unversioned"]);
        assert_eq!(reasons["other"], "not a report folder (no run.json)");
        for r in reasons.values() {
            assert_eq!(r.lines().count(), 1, "{r}");
        }

        // Nothing but reports of another version: one line naming the version.
        std::fs::remove_dir_all(d.join("new")).unwrap();
        let e = format!("{:#}", write(&d, &d.join("page")).unwrap_err());
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("no report folder of format version 2") && e.contains("report format version 1; this skelbench reads version 2"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
