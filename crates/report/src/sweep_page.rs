//! The sweep report (`skelbench sweep`): per sweep its curves or maps, the failure summary, and
//! the tables of every point as CSV and LaTeX, on one page (`index.html`). The evaluation of
//! the points is [`skelbench_suite::sweep`].

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{ReportError, Result};
use serde::Serialize;
use skelbench_method::zero::ZeroFactory;
use skelbench_method::MethodFactory;
use skelbench_metrics::BUDGET;
use skelbench_scene::files::write_atomic;
use skelbench_suite::sweep::{Manifest, MethodPoint, PointResult, SweepKind, SweepResult, TopFace};

use crate::charts;
use crate::csv_files::{write_rows, PointRow, SweepFailureRow};
use crate::table::Table;
use crate::run_info::RunInfo;
use crate::sweep_charts::{Cell, CurvePanel, CurveSeries, MapPanel, SweepCurves, SweepMap, XAxis};
use crate::units::PERCENT;

/// What failed for `method` over the sweep: `(points failed, distinct causes, shortened)`.
fn causes(result: &SweepResult, method: &str) -> (usize, Vec<String>) {
    let mut out: Vec<String> = Vec::new();
    let mut n = 0;
    for p in &result.points {
        for m in p.methods.iter().filter(|m| m.method == method && m.failed) {
            n += 1;
            let c = m.cause.clone().unwrap_or_default();
            // Vertex RMS causes differ only in their number: keep one per kind.
            let key: String = c.split(|ch: char| ch.is_ascii_digit()).next().unwrap_or("").to_owned();
            if !out.iter().any(|o| o.starts_with(&key)) {
                out.push(c);
            }
        }
    }
    (n, out)
}

fn point_label(m: &Manifest, p: &PointResult) -> String {
    match m.kind {
        SweepKind::Curve => {
            let v = p.spec.value.unwrap_or(f64::NAN);
            let t = format!("{v:.4}");
            t.trim_end_matches('0').trim_end_matches('.').to_owned()
        }
        SweepKind::Map => format!("({:.0}, {:.0})", 1e3 * p.spec.x.unwrap_or(f64::NAN), 1e3 * p.spec.y.unwrap_or(f64::NAN)),
    }
}

/// The per-point table of one quantity: a row per point, a column per method; errors in
/// percent, a failed cell marked `FAIL` before its value.
fn point_table(r: &SweepResult, quantity: &str, get: impl Fn(&MethodPoint) -> Option<f64>) -> Table {
    let first = if r.manifest.kind == SweepKind::Map { "contact point (x, y) (mm)".to_owned() } else { r.manifest.axis_label() };
    // The depth column, unless the parameter is the depth itself.
    let depth_column = r.manifest.parameter != "depth";
    let mut header = vec![first];
    if depth_column {
        header.push("depth (mm)".to_owned());
    }
    header.extend(["reference peak (mm)".to_owned(), "reference est. error (%)".to_owned()]);
    header.extend(r.methods.iter().map(|m| format!("{m} (%)")));
    let mut t = Table { header, rows: Vec::new() };
    for p in &r.points {
        let mut row = vec![point_label(&r.manifest, p)];
        if depth_column {
            row.push(p.depth.map_or("-".into(), |d| format!("{:.3}", 1e3 * d)));
        }
        row.push(p.reference_peak.map_or("-".into(), |d| format!("{:.4}", 1e3 * d)));
        row.push(PERCENT.cell(if quantity == "force" { p.reference_force_error } else { p.reference_error }));
        for m in &p.methods {
            let v = PERCENT.cell(get(m));
            row.push(if m.failed { format!("FAIL {v}") } else { v });
        }
        t.rows.push(row);
    }
    t
}

/// Points where `method` was evaluated and its relative L2 field error is no smaller than that
/// of predicting no motion at all, which is exactly 1 by definition.
/// The rows of `points.csv` and `failures.csv`: every point and method, and those that failed.
fn point_rows(results: &[SweepResult]) -> (Vec<PointRow>, Vec<SweepFailureRow>) {
    let mut rows = Vec::new();
    let mut fails = Vec::new();
    for r in results {
        for (i, p) in r.points.iter().enumerate() {
            for m in &p.methods {
                rows.push(PointRow {
                    sweep: r.manifest.name.clone(),
                    point: i,
                    scene: p.spec.scene.clone(),
                    load: p.spec.load.clone(),
                    step: p.spec.step,
                    value: p.spec.value,
                    x: p.spec.x,
                    y: p.spec.y,
                    depth: p.depth,
                    reference_peak: p.reference_peak,
                    reference_force: p.reference_force,
                    reference_error: p.reference_error,
                    reference_force_error: p.reference_force_error,
                    method: m.method.clone(),
                    rel_l2: m.rel_l2,
                    dent_rel_l2: m.dent_rel_l2,
                    max_error: m.max_error,
                    anchor_error: m.anchor,
                    force_error: m.force_error,
                    inverted_triangles: m.inverted_triangles,
                    median_update: m.median_update,
                    p999_update: m.p999_update,
                    failed: m.failed,
                    cause: m.cause.clone().unwrap_or_default(),
                });
                if m.failed {
                    fails.push(SweepFailureRow {
                        sweep: r.manifest.name.clone(),
                        point: i,
                        scene: p.spec.scene.clone(),
                        load: p.spec.load.clone(),
                        method: m.method.clone(),
                        cause: m.cause.clone().unwrap_or_default(),
                    });
                }
            }
        }
    }
    (rows, fails)
}

fn no_better_than_zero(r: &SweepResult, method: &str) -> usize {
    r.points
        .iter()
        .filter(|p| p.methods.iter().find(|m| m.method == method).and_then(|m| m.rel_l2).is_some_and(|e| !(e < 1.0 - 1e-12)))
        .count()
}

/// The floor every method is compared with: predicting no motion ([`ZeroFactory`]).
fn zero_label() -> String {
    let zero = ZeroFactory;
    let config = zero.configurations().into_iter().next().unwrap_or_default();
    format!("{}/{config}", zero.name())
}

fn failure_summary(r: &SweepResult) -> Table {
    let zero_label = zero_label();
    let mut t = Table::new(&["method", "points failed", "of", &format!("no better than {zero_label}"), "causes"]);
    for label in &r.methods {
        let (n, c) = causes(r, label);
        let zero = if *label == zero_label { "-".to_owned() } else { no_better_than_zero(r, label).to_string() };
        t.rows.push(vec![label.clone(), n.to_string(), r.points.len().to_string(), zero, c.join("; ")]);
    }
    t
}

fn failure_note(fail_above: f64) -> String {
    format!(
        "A method fails at a point when its build failed, or its update at that step returned an error, panicked, gave a non-finite force or displacement, inverted a surface triangle of the render mesh, or had a relative L2 field error above {:.0}% (--fail-above {}; 100 % is what predicting no motion scores); or when the point has no reference. FAIL marks such a cell; its value, if any, is still shown. 'No better than {}' counts the points where a method's relative L2 field error is at least 100 %, that of predicting no motion at all (a method that misses the contact, such as a volume mesh coarser than the contact patch, lands exactly there). Errors are in percent: relative L2 sqrt(sum a |u_M - u_R|^2 / sum a |u_R|^2) over the render surface (vertex weight a: a third of the adjacent triangles' areas), force error |F_M - F_R| / |F_R|.",
        100.0 * fail_above,
        fail_above,
        zero_label()
    )
}

fn write_sweep_charts(dir: &Path, r: &SweepResult, top: Option<&TopFace>) -> Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    let name = &r.manifest.name;
    let err = |e: Box<dyn std::error::Error>| ReportError::render(format!("sweep {name} chart"), e);
    match r.manifest.kind {
        SweepKind::Curve => {
            // Each method's values at the points, times `scale` (100 for a fraction in percent).
            let series = |get: &dyn Fn(&MethodPoint) -> Option<f64>, scale: f64| -> Vec<CurveSeries> {
                r.methods
                    .iter()
                    .map(|label| CurveSeries {
                        label: label.clone(),
                        points: r
                            .points
                            .iter()
                            .filter_map(|p| {
                                let m = p.methods.iter().find(|m| &m.method == label)?;
                                Some((p.spec.value?, get(m).map(|v| scale * v), m.failed))
                            })
                            .collect(),
                    })
                    .collect()
            };
            let floor = |get: &dyn Fn(&PointResult) -> Option<f64>, text: &str| {
                let pts: Vec<(f64, f64)> = r.points.iter().filter_map(|p| Some((p.spec.value?, 100.0 * get(p)?))).collect();
                (!pts.is_empty()).then(|| (pts, text.to_owned()))
            };
            let mut panels = vec![
                CurvePanel {
                    y_label: "relative L2 field error (%)".into(),
                    log_y: true,
                    series: series(&|m| m.rel_l2, 100.0),
                    hline: Some((
                        100.0 * r.fail_above,
                        if (r.fail_above - 1.0).abs() < 1e-12 {
                            "no model = failure (100%)".to_owned()
                        } else {
                            format!("failure above {:.0}%", 100.0 * r.fail_above)
                        },
                        crate::chart_style::line("no_model"),
                    )),
                    floor: floor(&|p| p.reference_error, "reference error (est.)"),
                },
                CurvePanel {
                    y_label: "force error (%)".into(),
                    log_y: true,
                    series: series(&|m| m.force_error, 100.0),
                    hline: Some((100.0, "no model (zero force)".into(), crate::chart_style::line("no_model"))),
                    floor: floor(&|p| p.reference_force_error, "ref. force error (est.)"),
                },
            ];
            if r.manifest.timing {
                panels.push(CurvePanel {
                    y_label: "p99.9 update (s)".into(),
                    log_y: true,
                    series: series(&|m| m.p999_update, 1.0),
                    hline: Some((BUDGET, "1 kHz budget (1 ms)".into(), crate::chart_style::line("budget_1khz"))),
                    floor: None,
                });
            }
            let fig = SweepCurves {
                title: format!("{}: every method against the parameter", r.manifest.title),
                x_label: r.manifest.axis_label(),
                x_axis: XAxis::for_parameter(&r.manifest.parameter, r.manifest.log_x),
                marks: r.manifest.marks.clone(),
                panels,
                labels: r.methods.clone(),
            };
            let stem = format!("{name}_curves");
            charts::render(&fig, dir, &stem).map_err(err)?;
            out.push((stem, format!("{}: relative L2 field error and force error (percent) of every method at each point (crosses: failed there), with the reference's own estimated error; 100 % is what predicting no motion scores on both.", r.manifest.title)));
        }
        SweepKind::Map => {
            let (size, holes) = top.map_or(([0.1, 0.06], Vec::new()), |t| (t.size, t.holes.iter().map(|h| (h[0], h[1])).collect()));
            let xs: Vec<f64> = r.points.iter().filter_map(|p| p.spec.x).collect();
            let ys: Vec<f64> = r.points.iter().filter_map(|p| p.spec.y).collect();
            let hi = |v: &[f64], full: f64| if v.iter().all(|x| *x <= 0.5 * full + 1e-12) { 0.5 * full } else { full };
            let extent = [0.0, hi(&xs, size[0]), 0.0, hi(&ys, size[1])];
            for (q, what, get) in [
                ("field", "relative L2 field error", (&|m: &MethodPoint| m.rel_l2) as &dyn Fn(&MethodPoint) -> Option<f64>),
                ("force", "force error |F - F_R| / |F_R|", &|m: &MethodPoint| m.force_error),
            ] {
                let panels = r
                    .methods
                    .iter()
                    .map(|label| MapPanel {
                        title: format!("{label} ({} failed)", r.points.iter().filter(|p| p.methods.iter().any(|m| &m.method == label && m.failed)).count()),
                        cells: r
                            .points
                            .iter()
                            .filter_map(|p| {
                                let m = p.methods.iter().find(|m| &m.method == label)?;
                                Some(Cell { x: p.spec.x?, y: p.spec.y?, value: get(m), failed: m.failed })
                            })
                            .collect(),
                    })
                    .collect();
                let fig = SweepMap { title: format!("{}: {what}", r.manifest.title), quantity: what.to_owned(), extent, holes: holes.clone(), panels };
                let stem = format!("{name}_map_{q}");
                charts::render(&fig, dir, &stem).map_err(err)?;
                out.push((stem, format!("{}: {what} of every method at each contact point (red crosses: failed there; dashed red: the hole's extent below the face).", r.manifest.title)));
            }
        }
    }
    Ok(out)
}

/// The sweep report file `sweeps.json`.
#[derive(Serialize)]
struct SweepFile<'a> {
    format: &'static str,
    version: u32,
    run: &'a RunInfo,
    problems: &'a [String],
    sweeps: &'a [SweepResult],
}

/// The `format` of `sweeps.json`.
pub const SWEEP_FORMAT: &str = "skelbench-sweep-report";

/// The version of the sweep report format this writer writes.
pub const SWEEP_VERSION: u32 = 2;

/// Writes the sweep report into `dir`: `sweeps.json` (format `skelbench-sweep-report` version
/// 2), `points.csv` (every point and method), `failures.csv`, `run.json`, `summary.md`,
/// `index.html` and `charts/` (curves, or maps for a map sweep). Version 2: relative L2 field
/// errors (version 1 had the vertex RMS over the peak). `tops` gives the top face of
/// each map sweep (by sweep name). Returns the chart stems.
pub fn write(dir: &Path, results: &[SweepResult], tops: &[(String, TopFace)], info: &RunInfo, problems: &[String], charts_on: bool) -> Result<Vec<String>> {
    std::fs::create_dir_all(dir).map_err(|e| skelbench_scene::files::WriteError::new(dir, e))?;
    let file = SweepFile { format: SWEEP_FORMAT, version: SWEEP_VERSION, run: info, problems, sweeps: results };
    write_atomic(&dir.join("sweeps.json"), &serde_json::to_vec(&file)?)?;
    write_atomic(&dir.join("run.json"), &serde_json::to_vec_pretty(info)?)?;
    let (rows, fails) = point_rows(results);
    write_rows(dir, &rows)?;
    write_rows(dir, &fails)?;

    let mut md = String::from("# skelbench sweeps\n\n");
    let mut page = crate::html::Page::new("skelbench sweeps");
    page.link_existing(dir, &[("suite report", "../default-suite/index.html"), ("trend across reports", "../trend/index.html")]);
    let mut intro = vec![
        format!("Command: `{}`", crate::html::shown_command(&info.command)),
        format!("Started {} on {} ({} cores), git {}{}, {} build", info.started, info.machine.cpu, info.machine.cores, info.git_revision, if info.git_dirty == Some(true) { " (with changes)" } else { "" }, info.profile),
        failure_note(results.first().map_or(1.0, |r| r.fail_above)),
        "Errors are against each point's finite-element reference (linear elasticity, quadratic tetrahedra); its own estimated error (three-level refinement study) is given per point.".to_owned(),
        "Every table is also in tables/ as a booktabs LaTeX table (SWEEP_failures.tex, SWEEP_field.tex, SWEEP_dent.tex, SWEEP_force.tex), in the same units.".to_owned(),
    ];
    intro.extend(problems.iter().map(|p| format!("problem: {p}")));
    for l in &intro {
        let _ = writeln!(md, "- {l}");
    }
    page.section(2, "Run");
    page.list(&intro);
    let mut stems = Vec::new();
    let mut tex: Vec<(String, String, Table)> = Vec::new();
    for r in results {
        let name = &r.manifest.name;
        let top = tops.iter().find(|(n, _)| n == name).map(|(_, t)| t);
        let charts = if charts_on { write_sweep_charts(&dir.join("charts"), r, top)? } else { Vec::new() };
        let fs = failure_summary(r);
        let field = point_table(r, "field", |m| m.rel_l2);
        let dent = point_table(r, "field", |m| m.dent_rel_l2);
        let force = point_table(r, "force", |m| m.force_error);
        let heading = format!("{} (`{name}`)", r.manifest.title);
        let size = format!("{} points, {} methods, {:.1} s.", r.points.len(), r.methods.len(), r.seconds);
        let _ = write!(md, "\n## {heading}\n{}\n\n{size}\n", r.manifest.description);
        page.section(2, &heading);
        page.paragraph(&r.manifest.description);
        page.paragraph(&size);
        for (stem, caption) in &charts {
            let files: Vec<String> = crate::html::CHART_FILES
                .iter()
                .filter(|(ext, _)| dir.join("charts").join(format!("{stem}.{ext}")).is_file())
                .map(|(ext, n)| format!("[{n}](charts/{stem}.{ext})"))
                .collect();
            let _ = write!(md, "\n![{stem}](charts/{stem}.png)\n\n{caption} (files: {})\n", files.join(", "));
            page.figure(dir, "charts", stem, caption, false);
            stems.push(stem.clone());
        }
        let parts = [
            ("failures", "Failures", &fs),
            ("field", "Relative L2 field error (100 % = no model)", &field),
            ("dent", "Dent relative L2 error (vertices where |u_R| >= 10 % of its peak)", &dent),
            ("force", "Force error (100 % = no model)", &force),
        ];
        for (suffix, title, t) in parts {
            let file = format!("{name}_{suffix}");
            let _ = write!(md, "\n### {title}\n\n{}\nLaTeX: [tables/{file}.tex](tables/{file}.tex)\n", t.markdown());
            page.section(3, &format!("{}: {title}", r.manifest.title));
            page.table(t);
            page.raw(&format!("<p>LaTeX: <a href=\"tables/{file}.tex\">tables/{file}.tex</a></p>\n"));
            tex.push((file, format!("Sweep {}: {title}", r.manifest.title), t.clone()));
        }
    }
    let tex_refs: Vec<(String, String, &Table)> = tex.iter().map(|(f, c, t)| (f.clone(), c.clone(), t)).collect();
    crate::tex::write_tables(&dir.join("tables"), &tex_refs)?;
    write_atomic(&dir.join("summary.md"), md.as_bytes())?;
    write_atomic(&dir.join("index.html"), page.finish().as_bytes())?;
    Ok(stems)
}

