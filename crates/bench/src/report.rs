//! The report folder of a run (`DESIGN.md`, "Outputs"):
//!
//! | file | what |
//! |---|---|
//! | `index.html` | summary tables and every chart, one page |
//! | `summary.md` | the same tables in Markdown |
//! | `results.json` | everything, format `skelbench-report` version 1 |
//! | `run.json` | command line, machine, git revision, start time |
//! | `summary.csv` | per scene and method: the headline figures |
//! | `metrics.csv` | per scene, load, step and method: vertex, anchor and force errors |
//! | `anchors.csv` | per anchor of every step and method: its error |
//! | `cost.csv` | per scene and method: precompute time and memory, update latency, rate |
//! | `calibration.csv` | the fitted coefficients and their training / held-out errors |
//! | `failures.csv` | every failure with its cause |
//! | `charts/*.svg`, `charts/*.png` | Pareto (per scene and pooled), force-depth, error maps |
//! | `vertices/SCENE/LOAD/FAMILY-CONFIG.json` | per-vertex displacements of every run |

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;

use crate::charts::{self, ErrorMap, ForceDepth, ForcePanel, MapPanel, Pareto, ParetoPoint};
use crate::machine::RunInfo;
use crate::metrics::BUDGET;
use crate::suite::{MethodResult, SceneResult, SuiteResult};

/// A table rendered both as Markdown and as HTML.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column heads.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub(crate) fn new(header: &[&str]) -> Table {
        Table { header: header.iter().map(|s| s.to_string()).collect(), rows: Vec::new() }
    }

    /// Markdown (GitHub pipe table).
    pub fn markdown(&self) -> String {
        let esc = |c: &str| c.replace('|', "\\|");
        let mut s = format!("| {} |\n|{}|\n", self.header.iter().map(|h| esc(h)).collect::<Vec<_>>().join(" | "), vec!["---"; self.header.len()].join("|"));
        for r in &self.rows {
            let _ = writeln!(s, "| {} |", r.iter().map(|c| esc(c)).collect::<Vec<_>>().join(" | "));
        }
        s
    }

    /// HTML `<table>`.
    pub fn html(&self) -> String {
        let mut s = String::from("<table>\n<thead><tr>");
        for h in &self.header {
            let _ = write!(s, "<th>{}</th>", html_escape(h));
        }
        s += "</tr></thead>\n<tbody>\n";
        for r in &self.rows {
            s += "<tr>";
            for c in r {
                let _ = write!(s, "<td>{}</td>", html_escape(c));
            }
            s += "</tr>\n";
        }
        s += "</tbody>\n</table>\n";
        s
    }
}

pub(crate) fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A fraction as a percentage with three significant digits.
pub fn pct(x: Option<f64>) -> String {
    match x {
        None => "-".into(),
        Some(x) if !x.is_finite() => "n/a".into(),
        Some(x) => {
            let p = 100.0 * x;
            if p == 0.0 {
                "0%".into()
            } else if p.abs() >= 1e4 {
                format!("{p:.2e}%")
            } else if p.abs() >= 100.0 {
                format!("{p:.0}%")
            } else if p.abs() >= 10.0 {
                format!("{p:.1}%")
            } else if p.abs() >= 1.0 {
                format!("{p:.2}%")
            } else {
                format!("{p:.3}%")
            }
        }
    }
}

/// Seconds as microseconds (or milliseconds above 10 ms).
pub fn time(x: Option<f64>) -> String {
    match x {
        None => "-".into(),
        Some(t) if t >= 1e-2 => format!("{:.1} ms", t * 1e3),
        Some(t) if t >= 1e-4 => format!("{:.0} µs", t * 1e6),
        Some(t) if t >= 1e-6 => format!("{:.1} µs", t * 1e6),
        Some(t) => format!("{:.0} ns", t * 1e9),
    }
}

fn bytes(b: Option<usize>) -> String {
    match b {
        None => "-".into(),
        Some(b) if b >= 10 << 20 => format!("{:.1} MB", b as f64 / 1e6),
        Some(b) => format!("{:.0} kB", b as f64 / 1e3),
    }
}

fn first_cause(m: &MethodResult) -> String {
    m.failures.first().map_or_else(String::new, |f| f.cause.clone())
}

/// The headline table: per scene, each method's vertex RMS error, force error and median
/// update time (and the rest of the cost).
pub fn headline(result: &SuiteResult) -> Table {
    let mut t = Table::new(&[
        "scene",
        "method",
        "vertex RMS error (mean)",
        "vertex RMS error (worst step)",
        "anchor error (mean)",
        "force error (mean, indent)",
        "median update",
        "p99.9 update",
        "rate",
        "precompute",
        "memory",
    ]);
    for s in &result.scenes {
        for m in &s.methods {
            if m.build.is_none() {
                t.rows.push(vec![
                    s.scene.clone(),
                    m.label.clone(),
                    format!("failed: {}", first_cause(m)),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                ]);
                continue;
            }
            let lat = m.timing.as_ref().map(|t| t.latency);
            t.rows.push(vec![
                s.scene.clone(),
                m.label.clone(),
                pct(m.summary.vertex_rms_mean),
                pct(m.summary.vertex_rms_worst),
                pct(m.summary.anchor_mean),
                pct(m.summary.force_error_mean),
                time(lat.map(|l| l.median)),
                time(lat.map(|l| l.p999)),
                lat.map_or("-".into(), |l| format!("{:.0} kHz{}", l.rate / 1e3, if l.within_budget() { "" } else { " (misses 1 kHz)" })),
                time(m.build.map(|b| b.seconds)),
                bytes(m.build.map(|b| b.memory_bytes)),
            ]);
        }
    }
    t
}

fn choice_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&["scene", "target (vertex RMS, every step)", "cheapest meeting it", "its worst error", "its median update", "most accurate otherwise"]);
    for s in &result.scenes {
        let c = &s.choice;
        t.rows.push(vec![
            s.scene.clone(),
            pct(Some(c.target)),
            c.cheapest.clone().unwrap_or_else(|| "none".into()),
            pct(c.cheapest_error),
            time(c.cheapest_update),
            c.closest.as_ref().map_or("-".into(), |(l, e)| format!("{l} ({})", pct(Some(*e)))),
        ]);
    }
    t
}

fn latency_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&["scene", "method", "updates", "contact moves", "median", "p99", "p99.9", "max", "over 1 ms", "failed updates"]);
    for s in &result.scenes {
        for m in &s.methods {
            if let Some(tm) = &m.timing {
                let l = tm.latency;
                t.rows.push(vec![
                    s.scene.clone(),
                    m.label.clone(),
                    l.updates.to_string(),
                    tm.moves.to_string(),
                    time(Some(l.median)),
                    time(Some(l.p99)),
                    time(Some(l.p999)),
                    time(Some(l.max)),
                    l.over_budget.to_string(),
                    tm.failed.to_string(),
                ]);
            }
        }
    }
    t
}

fn calibration_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&[
        "scene",
        "calibrated",
        "w0^2 (1/s^2)",
        "b (1/(m^2 s^2))",
        "modulus factor s",
        "train loads",
        "held-out vertex RMS: base / calibrated",
        "held-out force error: base / calibrated",
    ]);
    for s in &result.scenes {
        for c in &s.calibrations {
            let base = s.methods.iter().find(|m| m.label == format!("frame/{}", c.base));
            let cal = s.methods.iter().find(|m| m.label == format!("frame-cal/{}", c.base));
            let held = |m: Option<&MethodResult>, force: bool| -> Option<f64> {
                let m = m?;
                let steps = m.loads.iter().filter(|l| c.held_out.contains(&l.load)).flat_map(|l| l.steps.iter());
                let v: Vec<f64> = steps.filter_map(|st| if force { st.force_error } else { st.vertex.map(|v| v.rms) }).collect();
                (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
            };
            t.rows.push(vec![
                s.scene.clone(),
                format!("frame-cal/{}", c.base),
                c.duffing.map_or("-".into(), |d| format!("{:.4e}", d.w0_squared)),
                c.duffing.map_or("-".into(), |d| format!("{:.4e}{}", d.b, if d.cubic { "" } else { " (linear fit)" })),
                format!("{:.4}", c.young_scale),
                c.train.join(", "),
                format!("{} / {}", pct(held(base, false)), pct(held(cal, false))),
                format!("{} / {}", pct(held(base, true)), pct(held(cal, true))),
            ]);
        }
    }
    t
}

fn detail_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&["scene", "load", "step", "method", "role", "vertex RMS", "vertex max", "anchor", "force (N)", "reference force (N)", "force error", "note"]);
    for s in &result.scenes {
        for load in &s.loads {
            for m in &s.methods {
                let Some(lr) = m.loads.iter().find(|l| &l.load == load) else { continue };
                for st in &lr.steps {
                    let step = st.depth.map_or("force".into(), |d| format!("d = {:.3} mm", d * 1e3));
                    let fz = |f: [f64; 3]| format!("{:.4}", (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt() * f[2].signum());
                    t.rows.push(vec![
                        s.scene.clone(),
                        load.clone(),
                        step,
                        m.label.clone(),
                        lr.role.clone(),
                        pct(st.vertex.map(|v| v.rms)),
                        pct(st.vertex.map(|v| v.max)),
                        pct(st.anchor_error),
                        st.force.map_or("-".into(), fz),
                        fz(st.reference_force),
                        pct(st.force_error),
                        st.failure.clone().unwrap_or_default(),
                    ]);
                }
            }
        }
    }
    t
}

fn failure_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&["scene", "method", "stage", "load", "step", "cause"]);
    for f in result.failures() {
        t.rows.push(vec![
            f.scene.clone(),
            f.method.clone(),
            f.stage.clone(),
            f.load.clone().unwrap_or_default(),
            f.step.map_or(String::new(), |s| s.to_string()),
            f.cause.clone(),
        ]);
    }
    t
}

pub(crate) fn write_csv(path: &Path, header: &[&str], rows: impl IntoIterator<Item = Vec<String>>) -> Result<()> {
    let mut w = csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    w.write_record(header)?;
    for r in rows {
        w.write_record(&r)?;
    }
    w.flush()?;
    Ok(())
}

pub(crate) fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x:e}"))
}

/// The pooled Pareto points: per method, the mean over the scenes where it ran of its mean
/// vertex RMS error, and the median over them of its median update time.
pub fn pooled_points(result: &SuiteResult) -> Vec<(ParetoPoint, usize)> {
    let mut by: BTreeMap<&str, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for s in &result.scenes {
        for m in &s.methods {
            if let (Some(e), Some(c)) = (m.summary.vertex_rms_mean, m.summary.median_update) {
                let entry = by.entry(&m.label).or_default();
                entry.0.push(e);
                entry.1.push(c);
            }
        }
    }
    let mut out = Vec::new();
    for label in &result.methods {
        if let Some((e, c)) = by.get(label.as_str()) {
            let mut c = c.clone();
            c.sort_by(f64::total_cmp);
            let n = c.len();
            let median = if n % 2 == 1 { c[n / 2] } else { 0.5 * (c[n / 2 - 1] + c[n / 2]) };
            out.push((ParetoPoint { label: label.clone(), cost: median, error: e.iter().sum::<f64>() / e.len() as f64 }, e.len()));
        }
    }
    out
}

/// The charts of one scene and the pooled one; returns `(file stem, caption)` pairs.
fn write_charts(dir: &Path, result: &SuiteResult) -> Result<Vec<(String, String)>> {
    let labels = &result.methods;
    let mut out = Vec::new();
    let target = Some(result.settings.target);
    let chart_err = |e: Box<dyn std::error::Error>| anyhow::anyhow!("chart: {e}");
    let pooled = pooled_points(result);
    if !pooled.is_empty() {
        let fig = Pareto {
            title: "all scenes: error against update cost".into(),
            points: pooled.iter().map(|p| p.0.clone()).collect(),
            labels: labels.clone(),
            target,
        };
        charts::render(&fig, dir, "pareto_pooled").map_err(chart_err)?;
        out.push((
            "pareto_pooled".to_string(),
            "All scenes pooled: mean over the scenes (where the method applies) of the mean vertex RMS error over the load steps, against the median over the scenes of the median update time. Black: Pareto front; red: the 1 kHz budget; grey: the accuracy target.".to_string(),
        ));
    }
    for s in &result.scenes {
        let points: Vec<ParetoPoint> = s
            .methods
            .iter()
            .filter_map(|m| Some(ParetoPoint { label: m.label.clone(), cost: m.summary.median_update?, error: m.summary.vertex_rms_mean? }))
            .collect();
        if !points.is_empty() {
            let fig = Pareto { title: format!("{}: error against update cost", s.scene), points, labels: labels.clone(), target };
            let stem = format!("pareto_{}", s.scene);
            charts::render(&fig, dir, &stem).map_err(chart_err)?;
            let missing: Vec<&str> = s.methods.iter().filter(|m| m.summary.median_update.is_none() || m.summary.vertex_rms_mean.is_none()).map(|m| m.label.as_str()).collect();
            out.push((
                stem,
                format!(
                    "{}: mean vertex RMS error over the load steps against the median update time{}.",
                    s.scene,
                    if missing.is_empty() { String::new() } else { format!("; not shown (failed): {}", missing.join(", ")) }
                ),
            ));
        }
        // Force against depth.
        let mut panels = Vec::new();
        for load in &s.loads {
            let Some(r) = s.references.get(load) else { continue };
            if r.steps.iter().any(|st| st.depth.is_none()) {
                continue;
            }
            let reference: Vec<(f64, f64)> = r.steps.iter().filter_map(|st| st.depth.map(|d| (d, st.force.norm()))).collect();
            let methods: Vec<(String, Vec<(f64, f64)>)> = s
                .methods
                .iter()
                .filter_map(|m| m.force_curves.iter().find(|c| &c.load == load).map(|c| (m.label.clone(), c.points.clone())))
                .collect();
            panels.push(ForcePanel { load: load.clone(), reference, methods });
        }
        if !panels.is_empty() {
            let stem = format!("force_{}", s.scene);
            charts::render(&ForceDepth { title: format!("{}: force against depth", s.scene), panels, labels: labels.clone() }, dir, &stem)
                .map_err(chart_err)?;
            out.push((stem, format!("{}: |force| on the probe against indentation depth, log-log; dots: the reference at its depths, lines: each method's sweep.", s.scene)));
        }
        // Error map.
        if let (Some(map), Some(mesh)) = (&s.map, &s.mesh) {
            if !map.methods.is_empty() {
                let peak = crate::metrics::peak(&map.reference);
                let mut panels = vec![MapPanel {
                    title: "reference (colour: |u_R|, 0 to peak)".into(),
                    displacement: map.reference.clone(),
                    value: Vec::new(),
                }];
                let mut all_errors = Vec::new();
                for (label, u) in &map.methods {
                    let e: Vec<f64> = u.iter().zip(&map.reference).map(|(a, b)| (a - b).norm() / peak).collect();
                    all_errors.extend(e.iter().copied());
                    let ve = crate::metrics::vertex_error(u, &map.reference);
                    panels.push(MapPanel {
                        title: format!("{label}: RMS {}, max {}", pct(Some(ve.rms)), pct(Some(ve.max))),
                        displacement: u.clone(),
                        value: e,
                    });
                }
                all_errors.sort_by(f64::total_cmp);
                let vmax = crate::metrics::quantile_sorted(&all_errors, 0.98).max(1e-3);
                // The reference panel spans the whole colour map from 0 to its peak.
                panels[0].value = map.reference.iter().map(|u| vmax * u.norm() / peak).collect();
                let size = mesh.vertices.iter().fold(0.0f64, |m, p| m.max(p.z));
                let magnification = 0.12 * size / peak;
                let step = &s.references[&map.load].steps[map.step];
                let what = step.depth.map_or("force".to_string(), |d| format!("d = {:.2} mm", d * 1e3));
                let fig = ErrorMap {
                    title: format!("{}: {} {}, displacements x{:.0}; colour: |u_M - u_R| / peak", s.scene, map.load, what, magnification),
                    vertices: mesh.vertices.clone(),
                    triangles: mesh.triangles.clone(),
                    magnification,
                    vmax,
                    colorbar_label: "of peak".into(),
                    panels,
                };
                let stem = format!("map_{}", s.scene);
                charts::render(&fig, dir, &stem).map_err(chart_err)?;
                let absent: Vec<&str> =
                    s.methods.iter().filter(|m| !map.methods.iter().any(|(l, _)| l == &m.label)).map(|m| m.label.as_str()).collect();
                let absent = if absent.is_empty() { String::new() } else { format!(" Not shown (failed on this step): {}.", absent.join(", ")) };
                out.push((
                    stem,
                    format!(
                        "{}: the render mesh deformed by each method at {} {} (displacements magnified {:.0} times), coloured by the vertex error |u_M - u_R| over the reference peak; the colour scale ends at {} (the 98th percentile of all panels' vertex errors; larger errors take its top colour). First panel: the reference, coloured by |u_R| from 0 to its peak.{}",
                        s.scene,
                        map.load,
                        what,
                        magnification,
                        pct(Some(vmax)),
                        absent
                    ),
                ));
            }
        }
    }
    Ok(out)
}

#[derive(Serialize)]
struct ReportFile<'a> {
    format: &'static str,
    version: u32,
    run: &'a RunInfo,
    problems: &'a [String],
    #[serde(flatten)]
    result: &'a SuiteResult,
    failures: Vec<&'a crate::suite::Failure>,
}

/// Writes the report of `result` into `dir` (created if needed): see the module documentation.
/// `problems` are the input problems of the run (missing or stale references), listed first.
/// Returns the chart stems written.
pub fn write(dir: &Path, result: &SuiteResult, info: &RunInfo, problems: &[String], charts_on: bool) -> Result<Vec<String>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create the report folder {}", dir.display()))?;
    let file = ReportFile { format: "skelbench-report", version: 1, run: info, problems, result, failures: result.failures() };
    std::fs::write(dir.join("results.json"), serde_json::to_vec(&file)?)?;
    std::fs::write(dir.join("run.json"), serde_json::to_vec_pretty(info)?)?;

    // CSV tables.
    let mut summary_rows = Vec::new();
    let mut metric_rows = Vec::new();
    let mut anchor_rows = Vec::new();
    let mut cost_rows = Vec::new();
    for s in &result.scenes {
        for m in &s.methods {
            let sm = &m.summary;
            summary_rows.push(vec![
                s.scene.clone(),
                m.label.clone(),
                m.build.is_some().to_string(),
                sm.steps_evaluated.to_string(),
                sm.steps_total.to_string(),
                num(sm.vertex_rms_mean),
                num(sm.vertex_rms_worst),
                num(sm.vertex_max_mean),
                num(sm.anchor_mean),
                num(sm.force_error_mean),
                num(sm.median_update),
                num(sm.held_out_vertex_rms),
                num(sm.held_out_force_error),
                first_cause(m),
            ]);
            let l = m.timing.as_ref().map(|t| t.latency);
            cost_rows.push(vec![
                s.scene.clone(),
                m.label.clone(),
                num(m.build.map(|b| b.seconds)),
                m.build.map_or(String::new(), |b| b.memory_bytes.to_string()),
                m.build.and_then(|b| b.heap_retained_bytes).map_or(String::new(), |b| b.to_string()),
                m.build.and_then(|b| b.heap_peak_bytes).map_or(String::new(), |b| b.to_string()),
                l.map_or(String::new(), |l| l.updates.to_string()),
                m.timing.as_ref().map_or(String::new(), |t| t.moves.to_string()),
                num(l.map(|l| l.median)),
                num(l.map(|l| l.p99)),
                num(l.map(|l| l.p999)),
                num(l.map(|l| l.max)),
                num(l.map(|l| l.rate)),
                l.map_or(String::new(), |l| l.over_budget.to_string()),
                l.map_or(String::new(), |l| l.within_budget().to_string()),
                m.timing.as_ref().map_or(String::new(), |t| t.failed.to_string()),
            ]);
            for lr in &m.loads {
                for st in &lr.steps {
                    let f = |v: Option<[f64; 3]>, k: usize| v.map_or(String::new(), |v| format!("{:e}", v[k]));
                    metric_rows.push(vec![
                        s.scene.clone(),
                        lr.load.clone(),
                        lr.kind.clone(),
                        st.step.to_string(),
                        num(st.depth),
                        m.label.clone(),
                        lr.role.clone(),
                        num(st.vertex.map(|v| v.rms)),
                        num(st.vertex.map(|v| v.max)),
                        st.vertex.map_or(String::new(), |v| v.max_vertex.to_string()),
                        num(st.vertex.map(|v| v.peak)),
                        num(st.anchor_error),
                        f(st.force, 0),
                        f(st.force, 1),
                        f(st.force, 2),
                        f(Some(st.reference_force), 0),
                        f(Some(st.reference_force), 1),
                        f(Some(st.reference_force), 2),
                        num(st.force_error),
                        st.inverted_triangles.to_string(),
                        st.failure.clone().unwrap_or_default(),
                        lr.vertices_file.clone().unwrap_or_default(),
                    ]);
                    for a in &st.anchors {
                        anchor_rows.push(vec![
                            s.scene.clone(),
                            lr.load.clone(),
                            st.step.to_string(),
                            m.label.clone(),
                            a.feature.to_string(),
                            a.vertex.to_string(),
                            a.kind.clone(),
                            a.hole.map_or(String::new(), |h| h.to_string()),
                            format!("{:e}", a.error),
                            format!("{:e}", a.reference),
                        ]);
                    }
                }
            }
        }
    }
    write_csv(
        &dir.join("summary.csv"),
        &["scene", "method", "built", "steps_evaluated", "steps_total", "vertex_rms_mean", "vertex_rms_worst", "vertex_max_mean", "anchor_error_mean", "force_error_mean", "median_update_s", "held_out_vertex_rms", "held_out_force_error", "first_failure"],
        summary_rows,
    )?;
    write_csv(
        &dir.join("metrics.csv"),
        &["scene", "load", "kind", "step", "depth_m", "method", "role", "vertex_rms", "vertex_max", "vertex_max_at", "reference_peak_m", "anchor_error", "force_x_n", "force_y_n", "force_z_n", "reference_force_x_n", "reference_force_y_n", "reference_force_z_n", "force_error", "inverted_triangles", "failure", "vertices_file"],
        metric_rows,
    )?;
    write_csv(&dir.join("anchors.csv"), &["scene", "load", "step", "method", "feature", "vertex", "kind", "hole", "error", "reference_m"], anchor_rows)?;
    write_csv(
        &dir.join("cost.csv"),
        &["scene", "method", "precompute_s", "memory_bytes", "heap_retained_bytes", "heap_peak_bytes", "updates", "contact_moves", "median_s", "p99_s", "p999_s", "max_s", "rate_hz", "over_1ms", "within_1khz_p999", "failed_updates"],
        cost_rows,
    )?;
    let cal = calibration_table(result);
    write_csv(&dir.join("calibration.csv"), &cal.header.iter().map(String::as_str).collect::<Vec<_>>(), cal.rows.clone())?;
    let fails = failure_table(result);
    write_csv(&dir.join("failures.csv"), &fails.header.iter().map(String::as_str).collect::<Vec<_>>(), fails.rows.clone())?;

    let charts = if charts_on { write_charts(&dir.join("charts"), result)? } else { Vec::new() };

    // Markdown and HTML from the same tables.
    let head = headline(result);
    let choice = choice_table(result);
    let lat = latency_table(result);
    let detail = detail_table(result);
    let intro = intro_lines(result, info, problems);
    let mut md = String::from("# skelbench report\n\n");
    for l in &intro {
        let _ = writeln!(md, "- {l}");
    }
    let sections: [(&str, &str, &Table); 6] = [
        ("Headline", HEADLINE_NOTE, &head),
        ("No more model than a scene needs", CHOICE_NOTE, &choice),
        ("Calibration", CALIBRATION_NOTE, &cal),
        ("Update latency", LATENCY_NOTE, &lat),
        ("Failures", "Every failure of the run with its cause.", &fails),
        ("Every load step", "Per scene, load step and method.", &detail),
    ];
    for (title, note, table) in &sections {
        let _ = write!(md, "\n## {title}\n{note}\n\n{}", table.markdown());
    }
    md += "\n## Charts\n";
    for (stem, caption) in &charts {
        let _ = write!(md, "\n![{stem}](charts/{stem}.png)\n\n{caption} ([SVG](charts/{stem}.svg))\n");
    }
    std::fs::write(dir.join("summary.md"), md)?;

    let mut html = String::from(HTML_HEAD);
    html += "<h1>skelbench report</h1>\n<ul>\n";
    for l in &intro {
        let _ = writeln!(html, "<li>{}</li>", html_escape(l));
    }
    html += "</ul>\n";
    let (first, rest) = sections.split_at(3);
    for (title, note, table) in first {
        let _ = write!(html, "<h2>{}</h2>\n<p>{}</p>\n{}", html_escape(title), html_escape(note), table.html());
    }
    html += "<h2>Charts</h2>\n";
    for (stem, caption) in &charts {
        let src = if stem.starts_with("map_") { format!("charts/{stem}.png") } else { format!("charts/{stem}.svg") };
        let _ = write!(html, "<figure><img src=\"{src}\" alt=\"{stem}\"><figcaption>{}</figcaption></figure>\n", html_escape(caption));
    }
    for (title, note, table) in rest {
        let _ = write!(html, "<h2>{}</h2>\n<p>{}</p>\n<details open><summary>{} rows</summary>\n{}</details>\n", html_escape(title), html_escape(note), table.rows.len(), table.html());
    }
    html += "</body>\n</html>\n";
    std::fs::write(dir.join("index.html"), html)?;
    Ok(charts.into_iter().map(|c| c.0).collect())
}

const HEADLINE_NOTE: &str = "Vertex error: |u_M - u_R| over the render vertices, RMS (or max), divided by the reference's peak displacement max |u_R|, then averaged over the scene's load steps (force loads and every indentation depth). Anchor error: the largest error at an anchor (feature vertex) over the peak. Force error: |F_M - F_R| / |F_R| per indentation depth, averaged. Update times are medians over the scripted trajectory (rebuilds included); rate is updates per second of update time; precompute is the wall time of build; memory what the method reports holding.";
const CHOICE_NOTE: &str = "For each scene, the configuration with the smallest median update time whose vertex RMS error meets the target at every load step (without failures), or none.";
const CALIBRATION_NOTE: &str = "frame-cal fits, per scene, the Duffing coefficients (linear least squares on the training indent loads' reference force-depth pairs) and a factor s on the modulus the skeleton sees (an effective section stiffness, least squares on the training loads' displacements), for the corrected and stiffness readings. Training loads are those whose name contains the --train text; the error columns are over the held-out loads only.";
const LATENCY_NOTE: &str = "Each update timed alone with a monotonic clock after a warm-up; the probe follows a Lissajous path over the top face whose point moves every few updates (each move is a rebuild) while the depth goes up and down between the scene's smallest and largest indentation depths.";

fn intro_lines(result: &SuiteResult, info: &RunInfo, problems: &[String]) -> Vec<String> {
    let m = &info.machine;
    let mut v = vec![
        format!("Command: `{}`", info.command),
        format!("Started {} (UTC), took {:.0} s", info.started, result.seconds),
        format!(
            "Git revision {}{}",
            info.git_revision,
            match info.git_dirty {
                Some(true) => " (with uncommitted changes)",
                _ => "",
            }
        ),
        format!(
            "Machine: {}, {} cores, {}, {} ({} build)",
            m.cpu,
            m.cores,
            m.memory_bytes.map_or("memory unknown".into(), |b| format!("{:.0} GiB", b as f64 / (1u64 << 30) as f64)),
            m.os,
            info.profile
        ),
        format!(
            "Trajectory: up to {} timed updates after up to {} warm-up updates, contact point moving every {} updates; a method's timing stops after {} s once it has {} updates (the table gives each count); 1 kHz budget = {} per update",
            result.settings.trajectory.updates,
            result.settings.trajectory.warmup,
            result.settings.trajectory.hold,
            result.settings.trajectory.budget,
            crate::timing::MIN_TIMED_UPDATES,
            time(Some(BUDGET))
        ),
        format!(
            "Scenes: {}; methods: {}",
            result.scenes.iter().map(|s| s.scene.as_str()).collect::<Vec<_>>().join(", "),
            result.methods.join(", ")
        ),
    ];
    for p in problems {
        v.push(format!("Input problem: {p}"));
    }
    v
}

pub(crate) const HTML_HEAD: &str = r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>skelbench report</title>
<style>
body { font-family: sans-serif; margin: 2em auto; max-width: 1300px; color: #222; }
table { border-collapse: collapse; font-size: 13px; margin: 0.5em 0 1.5em; }
th, td { border: 1px solid #ccc; padding: 3px 7px; text-align: left; }
th { background: #f0f0f0; }
tr:nth-child(even) td { background: #fafafa; }
figure { margin: 1.5em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 13px; color: #444; max-width: 1000px; }
code { background: #f4f4f4; }
</style>
</head>
<body>
"#;

/// The chart stems a report of `result` holds (for tests and the README).
pub fn chart_stems(result: &SceneResult) -> [String; 3] {
    [format!("pareto_{}", result.scene), format!("force_{}", result.scene), format!("map_{}", result.scene)]
}
