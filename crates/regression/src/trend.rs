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

use skelbench_report::charts;
use skelbench_report::csv_files::{CsvRow, SummaryRow};
use skelbench_report::html::Page;
use skelbench_report::run_info::RunInfo;
use skelbench_report::table::Table;
use skelbench_report::units::{Quantity, Unit};

use crate::compare::{check_complete, check_report_format, read_run, read_table};
use crate::error::{RegressionError, Result};
use crate::trend_chart::{TrendChart, TrendPanel};

/// A headline metric of the trend: its `summary.csv` column, axis title and field.
pub type HeadlineMetric = (&'static str, &'static str, fn(&SummaryRow) -> Option<f64>);

/// The headline metrics of the trend: `(summary.csv column, axis title, field)`.
pub const HEADLINE_METRICS: [HeadlineMetric; 4] = [
    ("rel_l2_mean", "relative L2 field error", |r| r.rel_l2_mean),
    ("force_error_mean", "force error (indent)", |r| r.force_error_mean),
    ("stiffness_error_mean", "stiffness error (indent)", |r| r.stiffness_error_mean),
    ("p999_update_s", "p99.9 update (s)", |r| r.p999_update),
];

/// The time columns of [`HEADLINE_METRICS`] (the others are fractions, shown in percent).
const TIME_METRICS: [&str; 1] = ["p999_update_s"];

/// The files a folder needs to be a point of the trend.
const TREND_FILES: [&str; 3] = ["run.json", SummaryRow::FILE, "results.json"];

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

impl TrendPoint {
    /// Reads the report in `dir`. A folder that is not a report (a file missing), is a report
    /// of another format version than [`crate::compare::REPORT_VERSION`], or lacks the
    /// completion marker fails with an error whose [`RegressionError::skip_reason`] says why
    /// [`collect`] skips it.
    pub fn read(dir: &Path) -> Result<TrendPoint> {
        for f in TREND_FILES {
            if !dir.join(f).exists() {
                return Err(RegressionError::NotReport { dir: dir.to_owned(), file: f.into() });
            }
        }
        check_report_format(dir)?;
        check_complete(dir)?;
        let run = read_run(dir)?;
        let regression = crate::compare::read_report_file(&dir.join("compare.json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<crate::compare::Comparison>(&b).ok())
            .map(|c| c.is_regression());
        let rows: Vec<SummaryRow> = read_table(dir)?;
        let order: Vec<(String, String)> = rows.iter().map(|r| (r.scene.clone(), r.method.clone())).collect();
        let values = rows.iter().map(|r| ((r.scene.clone(), r.method.clone()), HEADLINE_METRICS.iter().map(|(c, _, get)| (c.to_string(), get(r))).collect())).collect();
        Ok(TrendPoint { dir: dir.to_path_buf(), run, values, order, regression })
    }
}

/// The reports among the sub-folders of `dir`, oldest first (by `run.json` start time, then
/// folder name); the folders skipped (not reports, or reports of another format version) are
/// returned second, with the reason.
pub fn collect(dir: &Path) -> Result<(Vec<TrendPoint>, Vec<Skipped>)> {
    if !dir.is_dir() {
        return Err(RegressionError::NoReports(dir.to_owned()));
    }
    let list = |e: std::io::Error| RegressionError::List { dir: dir.to_owned(), reason: e.to_string() };
    let mut subdirs: Vec<PathBuf> = std::fs::read_dir(dir).map_err(list)?.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_dir()).collect();
    subdirs.sort();
    let mut points = Vec::new();
    let mut skipped = Vec::new();
    for d in subdirs {
        match TrendPoint::read(&d) {
            Ok(p) => points.push(p),
            Err(e) => match e.skip_reason() {
                Some(reason) => skipped.push(Skipped { dir: d, reason }),
                None => return Err(e),
            },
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

/// The scenes and method configurations of `points` in first-seen order, oldest report first.
fn scenes_and_labels(points: &[TrendPoint]) -> (Vec<String>, Vec<String>) {
    let mut scenes: Vec<String> = Vec::new();
    let mut labels: Vec<String> = Vec::new();
    for (scene, method) in points.iter().flat_map(|p| &p.order) {
        if !scenes.contains(scene) {
            scenes.push(scene.clone());
        }
        if !labels.contains(method) {
            labels.push(method.clone());
        }
    }
    (scenes, labels)
}

/// The folder `d` as shown on the page in `out`: relative to it, never a path of the machine.
fn shown(out: &Path, d: &Path) -> String {
    skelbench_report::html::relative_href(out, d).unwrap_or_else(|| skelbench_report::html::shown_path(&d.display().to_string()))
}

/// The page's links to the sweep and suite reports beside the reports, and its list of
/// reports with their compare verdicts.
fn reports_section(page: &mut Page, reports_dir: &Path, out: &Path, points: &[TrendPoint]) {
    for (title, folder) in [("sweep report", "sweeps"), ("suite report (committed example)", "default-suite")] {
        let index = reports_dir.join(folder).join("index.html");
        if let Some(href) = index.is_file().then(|| skelbench_report::html::relative_href(out, &index)).flatten() {
            page.link(title, &href);
        }
    }
    page.section(2, "Reports");
    page.paragraph(&format!("{} reports in `{}`, oldest first, ordered by the start time in their `run.json`. Per scene: the mean relative L2 field error over the load steps, the mean force error and the mean stiffness error over the indentation depths, and the p99.9 update time of every method configuration, log scale; a gap where a report lacks the value (a failed build or a method not run). In the tables, errors in percent and times in the unit of the column head.", points.len(), shown(out, reports_dir)));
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
}

/// The value of `column` for `(scene, m)` in the report `p`.
fn value_of(p: &TrendPoint, scene: &str, m: &str, column: &str) -> Option<f64> {
    p.values.get(&(scene.to_string(), m.to_string())).and_then(|r| r.get(column).copied().flatten())
}

/// The table of one scene: per method its latest value of each headline metric beside the
/// previous report's, one unit per metric.
fn latest_table(points: &[TrendPoint], scene: &str, methods: &[&String]) -> Table {
    let latest = points.last().expect("non-empty");
    let prev = (points.len() > 1).then(|| &points[points.len() - 2]);
    let unit_of = |column: &str| {
        if TIME_METRICS.contains(&column) {
            let values = methods.iter().flat_map(|m| std::iter::once(value_of(latest, scene, m, column)).chain(prev.map(|p| value_of(p, scene, m, column)))).flatten();
            Unit::of(Quantity::Seconds, values)
        } else {
            skelbench_report::units::PERCENT
        }
    };
    let units: Vec<Unit> = HEADLINE_METRICS.iter().map(|(c, _, _)| unit_of(c)).collect();
    let mut header = vec!["method".to_string()];
    for ((_, desc, _), u) in HEADLINE_METRICS.iter().zip(&units) {
        let name = desc.split(" (").next().unwrap_or(desc);
        header.push(u.head(&format!("{name}: latest")));
        header.push(u.head("previous"));
    }
    let mut t = Table { header, rows: Vec::new() };
    for m in methods {
        let mut row = vec![(*m).clone()];
        for ((column, _, _), u) in HEADLINE_METRICS.iter().zip(&units) {
            row.push(u.cell(value_of(latest, scene, m, column)));
            row.push(prev.map_or("-".into(), |p| u.cell(value_of(p, scene, m, column))));
        }
        t.rows.push(row);
    }
    t
}

/// The chart and table of one scene.
fn scene_section(page: &mut Page, out: &Path, points: &[TrendPoint], scene: &str, labels: &[String]) -> Result<()> {
    let methods: Vec<&String> = labels.iter().filter(|m| points.iter().any(|p| p.values.contains_key(&(scene.to_string(), (*m).clone())))).collect();
    let panels: Vec<TrendPanel> = HEADLINE_METRICS
        .iter()
        .map(|(column, desc, _)| TrendPanel {
            y_desc: desc.to_string(),
            series: methods.iter().map(|m| ((*m).clone(), points.iter().map(|p| value_of(p, scene, m, column)).collect())).collect(),
        })
        .collect();
    let runs: Vec<String> = (1..=points.len()).map(|k| format!("#{k}")).collect();
    let fig = TrendChart { title: format!("{scene}: headline metrics across the reports"), runs, panels, labels: labels.to_vec() };
    let stem = format!("trend_{scene}");
    charts::render(&fig, out, &stem).map_err(|e| RegressionError::Chart { stem: stem.clone(), reason: e.to_string() })?;
    page.section(2, scene);
    page.figure(out, "", &stem, &format!("{scene}: relative L2 field error, force error, stiffness error and p99.9 update per method configuration across the reports."), false);
    page.table(&latest_table(points, scene, &methods));
    Ok(())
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
        let version = skipped.iter().find(|s| s.reason.contains("report format version")).map(|s| s.reason.clone());
        return Err(RegressionError::NoTrend { dir: reports_dir.to_owned(), skipped: skipped.len(), reason: version });
    }
    std::fs::create_dir_all(out).map_err(|e| skelbench_scene::files::WriteError::new(out, e))?;
    let (scenes, labels) = scenes_and_labels(&points);
    let mut page = Page::new("skelbench trend");
    reports_section(&mut page, reports_dir, out, &points);
    for scene in &scenes {
        scene_section(&mut page, out, &points, scene, &labels)?;
    }
    if !skipped.is_empty() {
        page.section(2, "Skipped");
        let (abs, reports_shown) = (reports_dir.display().to_string(), shown(out, reports_dir));
        let items: Vec<String> = skipped.iter().map(|s| format!("`{}`: {}", shown(out, &s.dir), s.reason.replace(&abs, &reports_shown))).collect();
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
            let row = SummaryRow {
                scene: "box".into(),
                method: "zero/field".into(),
                built: true,
                rel_l2_mean: Some(1.0),
                force_error_mean: Some(1.0),
                stiffness_error_mean: Some(1.0),
                median_update: Some(1e-9),
                p999_update: Some(2e-9),
                ..SummaryRow::default()
            };
            String::from_utf8(skelbench_report::csv_files::to_csv(&[row]).unwrap()).unwrap()
        } else {
            "scene,method,built,vertex_rms_mean,force_error_mean,median_update_s\nbox,zero/field,true,1,1,1e-9\n".to_string()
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
        let e = write(&d, &d.join("page")).unwrap_err().to_string();
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("no report folder of format version 2") && e.contains("report format version 1; this skelbench reads version 2"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
