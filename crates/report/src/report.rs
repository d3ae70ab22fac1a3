//! The report folder of a run (`reports/README.md` lists its files and columns):
//!
//! | file | what |
//! |---|---|
//! | `index.html` | one page ([`crate::html`]): contents, the data profiles per use, the pooled Pareto charts, the verdicts per scene and use, the error budgets, the charts per scene, then the tables |
//! | `summary.md` | the same, in Markdown, with the same units |
//! | `tables/NAME.tex` | each table as booktabs LaTeX ([`crate::tex`]) |
//! | `results.json` | everything, format `skelbench-report` version 2 |
//! | `run.json` | command line, machine, git revision, start time |
//! | `summary.csv` | per scene and method: the headline figures, whether it meets each use ([`SUMMARY_COLUMNS`]) |
//! | `metrics.csv` | per scene, load, step and method: vertex, anchor and force errors, the reference's resolution ([`METRICS_COLUMNS`]) |
//! | `verdict.csv` | per scene and use: the verdict ([`VERDICT_COLUMNS`]) |
//! | `anchors.csv` | per anchor of every step and method: its error |
//! | `cost.csv` | per scene and method: precompute time and memory, update latency, rate |
//! | `calibration.csv` | the fitted coefficients and their training / held-out errors |
//! | `failures.csv` | every failure with its cause |
//! | `charts/*` | data profiles per use ([`crate::profile`]), Pareto (per scene and pooled), error budgets, force-depth, error maps ([`crate::charts::render`]) |
//! | `vertices/SCENE/LOAD/FAMILY-CONFIG.json` | per-vertex displacements of every run |
//! | `COMPLETE` | the completion marker, written last ([`crate::folder`]) |

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use crate::error::{ReportError, Result};
use serde::Serialize;
use skelbench_scene::files::{write_atomic, WriteError};

use crate::charts::{self, ErrorMap, ForceDepth, ForcePanel, MapPanel, Pareto, ParetoPoint};
use crate::run_info::RunInfo;
use skelbench_metrics::resolution::StepResolution;
use skelbench_metrics::BUDGET;
use skelbench_method::{ColumnKind, MethodTable, TableColumn, TableRow, TableValue};
use skelbench_suite::suite::{MethodResult, SceneResult, SuiteResult};
use skelbench_suite::verdict::{self, Assessment, Metric, Use, Verdict};
use crate::units::{Quantity, Unit, PERCENT};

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

    /// HTML `<table>` ([`crate::html::table`]: numeric columns right-aligned, `code` spans).
    pub fn html(&self) -> String {
        crate::html::table(self)
    }

    /// A booktabs LaTeX table ([`crate::tex::table`]).
    pub fn latex(&self, caption: &str, label: &str) -> String {
        crate::tex::table(self, caption, label)
    }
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

fn first_cause(m: &MethodResult) -> String {
    m.failures.first().map_or_else(String::new, |f| f.cause.clone())
}

/// A percentage cell (the number alone: the unit is in the column head), marked with
/// [`NO_MODEL_MARK`] when the method is no better than predicting no motion on it.
fn pct_mark(x: Option<f64>, uninformative: bool) -> String {
    let v = PERCENT.cell(x);
    if uninformative && x.is_some() {
        format!("{v} {NO_MODEL_MARK}")
    } else {
        v
    }
}

/// The mark of a value that is not below predicting no motion (`zero/field`).
pub const NO_MODEL_MARK: &str = "*";

/// A percentage cell without a mark.
fn pc(x: Option<f64>) -> String {
    PERCENT.cell(x)
}

/// A load step's depth in mm (three decimals), or `force` for a force load.
fn step_cell(depth: Option<f64>) -> String {
    depth.map_or("force".into(), |d| format!("{:.3}", d * 1e3))
}

fn yes_no(b: bool) -> String {
    if b { "yes".into() } else { "no".into() }
}

/// The headline table: per scene, each method's field errors (relative L2 over the surface and
/// over the dent), force and stiffness errors, and cost (p99.9 update first: the haptic budget
/// is a worst-case one). Percent for the errors; each time and size column in the one unit its
/// median reads best in ([`Unit::of`]).
pub fn headline(result: &SuiteResult) -> Table {
    let methods = || result.scenes.iter().flat_map(|s| s.methods.iter());
    let p999 = Unit::of(Quantity::Seconds, methods().filter_map(|m| skelbench_suite::suite::latency_of(m).map(|l| l.p999)));
    let median = Unit::of(Quantity::Seconds, methods().filter_map(|m| skelbench_suite::suite::latency_of(m).map(|l| l.median)));
    let pre = Unit::of(Quantity::Seconds, methods().filter_map(|m| m.build.map(|b| b.seconds)));
    let mem = Unit::of(Quantity::Bytes, methods().filter_map(|m| m.build.map(|b| b.memory_bytes as f64)));
    let mut t = Table {
        header: vec![
            "scene".into(),
            "method".into(),
            "rel. L2, mean (%)".into(),
            "rel. L2, worst step (%)".into(),
            "dent rel. L2, mean (%)".into(),
            "force error, mean over indents (%)".into(),
            "stiffness error, mean (%)".into(),
            p999.head("p99.9 update"),
            median.head("median update"),
            "1 kHz at p99.9".into(),
            pre.head("precompute"),
            mem.head("memory"),
            "meets (hand / eye / both)".into(),
        ],
        rows: Vec::new(),
    };
    for s in &result.scenes {
        for m in &s.methods {
            if m.build.is_none() {
                let mut row = vec![s.scene.clone(), m.label.clone()];
                row.resize(t.header.len() - 1, "-".into());
                row.push(format!("failed: {}", first_cause(m)));
                t.rows.push(row);
                continue;
            }
            let sm = &m.summary;
            let u = |name: &str| sm.uninformative.iter().any(|x| x == &format!("{name}_mean"));
            let lat = skelbench_suite::suite::latency_of(m);
            t.rows.push(vec![
                s.scene.clone(),
                m.label.clone(),
                pct_mark(sm.rel_l2_mean, u("rel_l2")),
                within_or(sm.rel_l2_worst, worst_at(m, Metric::Field, &s.resolution).map_or(0.0, |w| w.1), false),
                pct_mark(sm.dent_rel_l2_mean, u("dent_rel_l2")),
                pct_mark(sm.force_error_mean, u("force_error")),
                pct_mark(sm.stiffness_error_mean, u("stiffness_error")),
                p999.cell(lat.map(|l| l.p999)),
                median.cell(lat.map(|l| l.median)),
                lat.map_or("-".into(), |l| yes_no(l.within_budget())),
                pre.cell(m.build.map(|b| b.seconds)),
                mem.cell(m.build.map(|b| b.memory_bytes as f64)),
                meets_cell(result, s, m),
            ]);
        }
    }
    t
}

/// The verdict of `use_` on `s` (the scene's verdicts are in [`Use::ALL`] order, but looked up
/// by use).
pub fn verdict_of(s: &SceneResult, use_: Use) -> Option<&Verdict> {
    s.verdicts.iter().find(|v| v.use_ == use_)
}

/// `m` on `s` against `use_`: the verdict's rule without the cost ranking, with the run's
/// targets and budgets ([`verdict::assess`]).
pub fn assessment(result: &SuiteResult, s: &SceneResult, m: &MethodResult, use_: Use) -> Assessment {
    let targets = verdict_of(s, use_).map_or(result.settings.targets, |v| v.targets);
    verdict::assess(m, use_, &targets, &result.settings.budgets, &s.resolution)
}

/// Whether `m` meets every target of `use_` on `s` within its budget.
pub fn meets(result: &SuiteResult, s: &SceneResult, m: &MethodResult, use_: Use) -> bool {
    assessment(result, s, m, use_).meets()
}

/// The headline's "meets (hand / eye / both)" cell: per use `chosen` where `m` is the use's
/// verdict, else `yes` or `no`.
fn meets_cell(result: &SuiteResult, s: &SceneResult, m: &MethodResult) -> String {
    Use::ALL
        .iter()
        .map(|&u| {
            if verdict_of(s, u).and_then(|v| v.chosen.as_ref()).is_some_and(|c| c.label == m.label) {
                "chosen".to_string()
            } else {
                yes_no(meets(result, s, m, u))
            }
        })
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The text of an error below twice the reference's resolution.
pub const WITHIN: &str = "within ref. res.";

/// An error cell of a human table: [`WITHIN`] `(≤ X %)` with `X` twice `resolution` (the
/// reference's resolution of that metric at that step) when `x` is below it, else the
/// percentage ([`pct_mark`]).
pub fn within_or(x: Option<f64>, resolution: f64, uninformative: bool) -> String {
    match x {
        Some(v) if v.is_finite() && resolution > 0.0 && v < 2.0 * resolution => format!("{WITHIN} (≤ {} %)", PERCENT.cell(Some(2.0 * resolution))),
        _ => pct_mark(x, uninformative),
    }
}

/// The resolution record of `load`'s step `step` among `resolution`
/// ([`skelbench_suite::verdict::resolution_of`]).
pub use skelbench_suite::verdict::resolution_of as resolution_at;

/// The largest value of `metric` over `m`'s steps where it applies, with the reference's
/// resolution of the metric at that step.
pub fn worst_at(m: &MethodResult, metric: Metric, resolution: &[StepResolution]) -> Option<(f64, f64)> {
    let mut worst: Option<(f64, f64)> = None;
    for l in m.loads.iter().filter(|l| metric.applies(l.kind == "indent")) {
        for st in &l.steps {
            if let Some(v) = metric.value(st) {
                if worst.is_none_or(|(w, _)| v > w) {
                    worst = Some((v, metric.resolution(resolution_at(resolution, &l.load, st.step))));
                }
            }
        }
    }
    worst
}

/// A margin (fraction) in percentage points.
fn points(x: Option<f64>) -> String {
    x.map_or("-".into(), |g| crate::units::number(100.0 * g))
}

/// The short name of a metric in the verdict table.
fn metric_title(m: Metric) -> &'static str {
    match m {
        Metric::Field => "rel. L2",
        Metric::Dent => "dent",
        Metric::Force => "force",
        Metric::Stiffness => "stiffness",
    }
}

/// The verdict table: one row per scene and use ([`Use::ALL`] order).
fn verdict_table(result: &SuiteResult) -> Table {
    let verdicts = || result.scenes.iter().flat_map(|s| s.verdicts.iter());
    let budget = Unit::of(Quantity::Seconds, verdicts().map(|v| v.budget));
    let cost = Unit::of(Quantity::Seconds, verdicts().flat_map(|v| [&v.chosen, &v.runner_up]).filter_map(|a| a.as_ref().and_then(|a| a.p999)));
    let mut header = vec!["scene".to_string(), "use".into(), budget.head("budget, p99.9"), "targets judged (%)".into(), "chosen".into(), cost.head("its p99.9")];
    header.extend(Metric::ALL.iter().map(|&m| format!("its worst {} (%)", metric_title(m))));
    header.extend(["binding metric", "binding margin (pp)", "runner-up", "runner-up's binding metric", "runner-up's binding margin (pp)"].map(String::from));
    header.push(cost.head("runner-up's p99.9"));
    header.extend(["at the target within the reference's resolution", "nearest per metric when none is chosen (worst in %)"].map(String::from));
    let mut t = Table { header, rows: Vec::new() };
    for s in &result.scenes {
        for v in &s.verdicts {
            let targets: Vec<String> = v.use_.metrics().iter().map(|&m| format!("{} {}", metric_title(m), pc(Some(v.targets.of(m))))).collect();
            let mut row = vec![s.scene.clone(), v.use_.name().into(), budget.cell(Some(v.budget)), targets.join(", ")];
            let c = v.chosen.as_ref();
            row.push(c.map_or_else(|| "none".into(), |c| c.label.clone()));
            row.push(cost.cell(c.and_then(|c| c.p999)));
            for m in Metric::ALL {
                let mm = c.and_then(|c| c.metrics.iter().find(|x| x.metric == m));
                row.push(mm.map_or("-".into(), |mm| within_or(mm.worst, mm.worst_resolution, false)));
            }
            let binding = c.and_then(Assessment::binding);
            row.push(binding.map_or("-".into(), |(m, _)| metric_title(m).into()));
            row.push(points(binding.map(|b| b.1)));
            let r = v.runner_up.as_ref();
            let r_binding = r.and_then(Assessment::binding);
            row.push(r.map_or("-".into(), |r| r.label.clone()));
            row.push(r_binding.map_or("-".into(), |(m, _)| metric_title(m).into()));
            row.push(points(r_binding.map(|b| b.1)));
            row.push(cost.cell(r.and_then(|r| r.p999)));
            row.push(if v.at_target.is_empty() { "-".into() } else { v.at_target.join(", ") });
            row.push(if c.is_some() { "-".into() } else { nearest_cell(v) });
            t.rows.push(row);
        }
    }
    t
}

/// The nearest configuration per metric of a verdict that chose none: `metric: label (worst X;
/// tied with a, b)`, `none better than no model` where none beats predicting no motion.
fn nearest_cell(v: &Verdict) -> String {
    v.nearest
        .iter()
        .map(|(m, n)| match n {
            None => format!("{}: none better than no model", metric_title(*m)),
            Some(n) => {
                let worst = within_or(Some(n.worst), n.resolution, false);
                let tied = if n.tied_with.is_empty() { String::new() } else { format!("; tied with {}", n.tied_with.join(", ")) };
                format!("{}: {} (worst {worst}{tied})", metric_title(*m), n.label)
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Update latency per scene and method; the rate in kHz or MHz and the 1 kHz verdict (p99.9
/// within 1 ms) in its own column.
fn latency_table(result: &SuiteResult) -> Table {
    let lats = || result.scenes.iter().flat_map(|s| s.methods.iter()).filter_map(|m| m.timing.as_ref().and_then(|t| t.latency));
    let unit = |f: fn(&skelbench_metrics::Latency) -> f64| Unit::of(Quantity::Seconds, lats().map(|l| f(&l)));
    let (median, p99, p999, max) = (unit(|l| l.median), unit(|l| l.p99), unit(|l| l.p999), unit(|l| l.max));
    let rate = Unit::of(Quantity::Hertz, lats().map(|l| l.rate));
    let mut t = Table {
        header: vec![
            "scene".into(),
            "method".into(),
            "timed updates".into(),
            "of trajectory".into(),
            "timed over".into(),
            "succeeded".into(),
            "failed updates".into(),
            "contact moves".into(),
            median.head("median"),
            p99.head("p99"),
            p999.head("p99.9"),
            max.head("max"),
            rate.head("rate"),
            "1 kHz at p99.9".into(),
            "over 1 ms".into(),
        ],
        rows: Vec::new(),
    };
    for s in &result.scenes {
        for m in &s.methods {
            if let Some(tm) = &m.timing {
                let l = tm.latency;
                t.rows.push(vec![
                    s.scene.clone(),
                    m.label.clone(),
                    tm.timed.to_string(),
                    tm.trajectory.to_string(),
                    if tm.prefix.is_some() { "declared prefix".into() } else { "whole trajectory".into() },
                    l.map_or("0".into(), |l| l.updates.to_string()),
                    tm.failed.to_string(),
                    tm.moves.to_string(),
                    median.cell(l.map(|l| l.median)),
                    p99.cell(l.map(|l| l.p99)),
                    p999.cell(l.map(|l| l.p999)),
                    max.cell(l.map(|l| l.max)),
                    rate.cell(l.map(|l| l.rate)),
                    l.map_or("-".into(), |l| yes_no(l.within_budget())),
                    l.map_or("-".into(), |l| l.over_budget.to_string()),
                ]);
            }
        }
    }
    t
}

/// The mean over the held-out loads of `training` of `m`'s field (or, with `force`, force)
/// error.
fn held_out(c: &skelbench_method::Training, m: Option<&MethodResult>, force: bool) -> Option<f64> {
    let m = m?;
    let steps = m.loads.iter().filter(|l| c.held_out.contains(&l.load)).flat_map(|l| l.steps.iter());
    let v: Vec<f64> = steps.filter_map(|st| if force { st.force_error } else { st.field.map(|v| v.rel_l2) }).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The fitted-value columns of the trainings of `result` that `cell` gives a cell for, in order
/// of first appearance.
fn parameter_columns<T>(result: &SuiteResult, cell: impl Fn(&skelbench_method::Parameter) -> Option<T>) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for c in result.scenes.iter().flat_map(|s| &s.calibrations) {
        for p in &c.parameters {
            if cell(p).is_some() && !names.contains(&p.name) {
                names.push(p.name.clone());
            }
        }
    }
    names
}

/// The training's cell of column `name`, `-` where it has none.
fn parameter_cell<T>(c: &skelbench_method::Training, name: &str, cell: impl Fn(&skelbench_method::Parameter) -> Option<T>, show: impl Fn(T) -> String) -> String {
    c.parameters.iter().find(|p| p.name == name).and_then(&cell).map_or("-".into(), show)
}

/// The configurations trained on one scene with their untrained baseline's result and their
/// own.
fn trainings(s: &SceneResult) -> impl Iterator<Item = (&skelbench_method::Training, Option<&MethodResult>, Option<&MethodResult>)> {
    s.calibrations.iter().map(move |c| {
        let base = c.baseline.as_ref().and_then(|b| s.methods.iter().find(|m| &m.label == b));
        let trained = s.methods.iter().find(|m| m.label == c.method);
        (c, base, trained)
    })
}

/// The calibration table of `calibration.csv` (its columns: reports/README.md): per trained
/// configuration its fitted values as the family writes them for the file.
fn calibration_table(result: &SuiteResult) -> Table {
    let csv = |p: &skelbench_method::Parameter| p.csv.clone();
    let columns = parameter_columns(result, csv);
    let mut header = vec!["scene".to_string(), "calibrated".into()];
    header.extend(columns.iter().cloned());
    header.extend(["train loads", "held-out rel. L2: base / calibrated", "held-out force error: base / calibrated"].map(String::from));
    let mut t = Table::new(&header.iter().map(String::as_str).collect::<Vec<_>>());
    for s in &result.scenes {
        for (c, base, cal) in trainings(s) {
            let mut row = vec![s.scene.clone(), c.method.clone()];
            row.extend(columns.iter().map(|n| parameter_cell(c, n, csv, |v| v)));
            row.push(c.train.join(", "));
            row.push(format!("{} / {}", pct(held_out(c, base, false)), pct(held_out(c, cal, false))));
            row.push(format!("{} / {}", pct(held_out(c, base, true)), pct(held_out(c, cal, true))));
            t.rows.push(row);
        }
    }
    t
}

/// The calibration table of the page, the summary and the LaTeX file: one number per cell.
fn calibration_page_table(result: &SuiteResult) -> Table {
    let page = |p: &skelbench_method::Parameter| p.page.clone();
    let show = |cell: skelbench_method::Cell| match cell {
        skelbench_method::Cell::Number(x) => crate::units::number(x),
        skelbench_method::Cell::Text(t) => t,
        skelbench_method::Cell::None => "-".into(),
    };
    let columns = parameter_columns(result, page);
    let mut header = vec!["scene".to_string(), "calibrated".into()];
    header.extend(columns.iter().cloned());
    header.extend(
        [
            "train loads",
            "held-out rel. L2, base (%)",
            "held-out rel. L2, calibrated (%)",
            "held-out force error, base (%)",
            "held-out force error, calibrated (%)",
        ]
        .map(String::from),
    );
    let mut t = Table::new(&header.iter().map(String::as_str).collect::<Vec<_>>());
    for s in &result.scenes {
        for (c, base, cal) in trainings(s) {
            let mut row = vec![s.scene.clone(), c.method.clone()];
            row.extend(columns.iter().map(|n| parameter_cell(c, n, page, show)));
            row.push(c.train.join(", "));
            row.extend([pc(held_out(c, base, false)), pc(held_out(c, cal, false)), pc(held_out(c, base, true)), pc(held_out(c, cal, true))]);
            t.rows.push(row);
        }
    }
    t
}

fn detail_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&[
        "scene",
        "load",
        "depth (mm)",
        "method",
        "role",
        "rel. L2 (%)",
        "dent rel. L2 (%)",
        "far field (%)",
        "max / peak (%)",
        "contact (%)",
        "anchor (%)",
        "force (N)",
        "reference force (N)",
        "force error (%)",
        "stiffness error (%)",
        "RMS / peak, v1 (%)",
        "note",
    ]);
    for s in &result.scenes {
        for load in &s.loads {
            for m in &s.methods {
                let Some(lr) = m.loads.iter().find(|l| &l.load == load) else { continue };
                for st in &lr.steps {
                    let fz = |f: [f64; 3]| format!("{:.4}", (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt() * f[2].signum());
                    let u = |name: &str| st.uninformative.iter().any(|x| x == name);
                    let f = st.field;
                    let res = resolution_at(&s.resolution, load, st.step);
                    let within = |metric: Metric| within_or(metric.value(st), metric.resolution(res), u(metric.column()));
                    t.rows.push(vec![
                        s.scene.clone(),
                        load.clone(),
                        step_cell(st.depth),
                        m.label.clone(),
                        lr.role.clone(),
                        within(Metric::Field),
                        within(Metric::Dent),
                        pct_mark(f.map(|v| v.far_rel_l2), u("far_rel_l2")),
                        pct_mark(f.map(|v| v.max), u("max_error")),
                        pct_mark(f.and_then(|v| v.contact), u("contact_error")),
                        pct_mark(st.anchor_error, u("anchor_error")),
                        st.force.map_or("-".into(), fz),
                        fz(st.reference_force),
                        within(Metric::Force),
                        within(Metric::Stiffness),
                        pc(f.map(|v| v.rms_over_peak)),
                        st.failure.clone().unwrap_or_default(),
                    ]);
                }
            }
        }
    }
    t
}

/// The method tables of the run ([`skelbench_method::MethodTable`]) grouped by id, in the order
/// of first appearance: each id's first table (its title, note and columns) and every row of
/// every table of that id with its scene.
pub fn method_table_groups(result: &SuiteResult) -> Vec<(&MethodTable, Vec<(&SceneResult, &TableRow)>)> {
    let mut groups: Vec<(&MethodTable, Vec<(&SceneResult, &TableRow)>)> = Vec::new();
    for s in &result.scenes {
        for t in &s.tables {
            let k = match groups.iter().position(|(g, _)| g.id == t.id) {
                Some(k) => k,
                None => {
                    groups.push((t, Vec::new()));
                    groups.len() - 1
                }
            };
            groups[k].1.extend(t.rows.iter().map(|r| (s, r)));
        }
    }
    groups
}

/// A method table's page cell: errors within the reference's resolution at the row's step.
fn method_page_cell(kind: ColumnKind, value: &TableValue, res: Option<&StepResolution>) -> String {
    match (kind, value) {
        (_, TableValue::Text(t)) => t.clone(),
        (ColumnKind::Depth, TableValue::Number(v)) => step_cell(*v),
        (ColumnKind::FieldError, TableValue::Number(v)) => within_or(*v, Metric::Field.resolution(res), false),
        (ColumnKind::DentError, TableValue::Number(v)) => within_or(*v, Metric::Dent.resolution(res), false),
        (ColumnKind::Fraction | ColumnKind::Text, TableValue::Number(v)) => pc(*v),
    }
}

/// The page table of one method-table group: `scene`, then the page columns.
fn method_page_table(group: &(&MethodTable, Vec<(&SceneResult, &TableRow)>)) -> Table {
    let (first, rows) = group;
    let cols: Vec<(usize, &TableColumn)> = first.columns.iter().enumerate().filter(|(_, c)| c.page.is_some()).collect();
    let mut t = Table { header: std::iter::once("scene".to_string()).chain(cols.iter().map(|(_, c)| c.page.clone().unwrap_or_default())).collect(), rows: Vec::new() };
    for (s, r) in rows {
        let res = resolution_at(&s.resolution, &r.load, r.step);
        let mut row = vec![s.scene.clone()];
        row.extend(cols.iter().map(|(k, c)| r.values.get(*k).map_or("-".into(), |v| method_page_cell(c.kind, v, res))));
        t.rows.push(row);
    }
    t
}

/// The CSV header and rows of one method-table group (`{id}.csv`): `scene`, then the CSV
/// columns; numbers as `{:e}`, empty for none.
fn method_csv(group: &(&MethodTable, Vec<(&SceneResult, &TableRow)>)) -> (Vec<String>, Vec<Vec<String>>) {
    let (first, rows) = group;
    let cols: Vec<usize> = first.columns.iter().enumerate().filter(|(_, c)| c.csv.is_some()).map(|(k, _)| k).collect();
    let header = std::iter::once("scene".to_string()).chain(cols.iter().map(|k| first.columns[*k].csv.clone().unwrap_or_default())).collect();
    let body = rows
        .iter()
        .map(|(s, r)| {
            let mut row = vec![s.scene.clone()];
            row.extend(cols.iter().map(|k| match r.values.get(*k) {
                Some(TableValue::Text(t)) => t.clone(),
                Some(TableValue::Number(v)) => num(*v),
                None => String::new(),
            }));
            row
        })
        .collect();
    (header, body)
}

/// What no model scores at one step, in the no-model tables' column order: relative L2, dent,
/// far field, max, contact point, anchors, force, stiffness (fractions).
fn no_model_values(z: &skelbench_suite::suite::NoModel) -> [Option<f64>; 8] {
    [
        Some(z.field.rel_l2),
        Some(z.field.dent_rel_l2),
        Some(z.field.far_rel_l2),
        Some(z.field.max),
        z.field.contact,
        Some(z.anchor_error),
        z.force_error,
        z.stiffness_error,
    ]
}

fn no_model_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&[
        "scene",
        "load",
        "depth (mm)",
        "rel. L2 (%)",
        "dent rel. L2 (%)",
        "far field (%)",
        "max / peak (%)",
        "contact (%)",
        "anchor (%)",
        "force error (%)",
        "stiffness error (%)",
    ]);
    for s in &result.scenes {
        for z in &s.no_model {
            let mut row = vec![s.scene.clone(), z.load.clone(), step_cell(z.depth)];
            row.extend(no_model_values(z).map(pc));
            t.rows.push(row);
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

/// The columns of `metrics.csv` (documented in `reports/README.md`).
pub const METRICS_COLUMNS: [&str; 36] = [
    "scene", "load", "kind", "step", "depth_m", "method", "role", "rel_l2", "dent_rel_l2", "far_rel_l2", "dent_vertices", "max_error",
    "max_error_at", "contact_error", "contact_vertex", "anchor_error", "rms_over_peak", "reference_peak_m", "force_x_n", "force_y_n",
    "force_z_n", "reference_force_x_n", "reference_force_y_n", "reference_force_z_n", "force_error", "stiffness_error",
    "rel_l2_resolution", "dent_rel_l2_resolution", "force_resolution", "stiffness_resolution", "resolution_basis",
    "inverted_triangles", "settle_ticks", "uninformative", "failure", "vertices_file",
];

/// The columns of `summary.csv` (documented in `reports/README.md`).
pub const SUMMARY_COLUMNS: [&str; 27] = [
    "scene", "method", "built", "steps_evaluated", "steps_total", "rel_l2_mean", "rel_l2_worst", "dent_rel_l2_mean", "dent_rel_l2_worst",
    "far_rel_l2_mean", "max_error_mean", "contact_error_mean", "anchor_error_mean", "force_error_mean", "force_error_worst",
    "stiffness_error_mean", "stiffness_error_worst", "rms_over_peak_mean", "median_update_s", "p999_update_s", "held_out_rel_l2",
    "held_out_force_error", "meets_hand", "meets_eye", "meets_both", "uninformative", "first_failure",
];

/// The columns of `verdict.csv`, one row per scene and use (documented in `reports/README.md`,
/// "Verdicts per use"): the use, its budget and targets (empty where the use does not judge
/// the metric), the counts, the chosen configuration (`cheapest`) with its cost, per metric its
/// worst error, the reference's resolution at that step and its margin, the binding metric,
/// the runner-up, the configurations at the target within the reference's resolution, and per
/// metric the nearest configuration.
pub const VERDICT_COLUMNS: [&str; 48] = [
    "scene", "use", "budget_s", "field_target", "dent_target", "force_target", "stiffness_target", "judged", "meeting", "cheapest",
    "cheapest_p999_s", "cheapest_memory_bytes", "cheapest_precompute_s", "rel_l2_worst", "rel_l2_resolution", "rel_l2_margin",
    "dent_rel_l2_worst", "dent_rel_l2_resolution", "dent_rel_l2_margin", "force_error_worst", "force_error_resolution", "force_error_margin",
    "stiffness_error_worst", "stiffness_error_resolution", "stiffness_error_margin", "binding_metric", "binding_margin", "runner_up",
    "runner_up_p999_s", "runner_up_binding_metric", "runner_up_binding_margin", "at_target", "nearest_field", "nearest_field_worst",
    "nearest_field_resolution", "nearest_field_tied", "nearest_dent", "nearest_dent_worst", "nearest_dent_resolution", "nearest_dent_tied",
    "nearest_force", "nearest_force_worst", "nearest_force_resolution", "nearest_force_tied", "nearest_stiffness", "nearest_stiffness_worst",
    "nearest_stiffness_resolution", "nearest_stiffness_tied",
];

/// The columns of `cost.csv`, in order (their meaning: reports/README.md, "Columns"), read
/// back by `skelbench compare` under the same names.
pub const COST_COLUMNS: [&str; 20] = [
    "scene", "method", "precompute_s", "memory_bytes", "heap_retained_bytes", "heap_peak_bytes", "trajectory_updates", "timed_updates",
    "timed_prefix", "warmup_updates", "succeeded_updates", "failed_updates", "contact_moves", "median_s", "p99_s", "p999_s", "max_s",
    "rate_hz", "over_1ms", "within_1khz_p999",
];

/// The `metrics.csv` row ([`METRICS_COLUMNS`]) of step `st` of load case `lr` of the method
/// `label` on `scene`, without the reference's resolution (its columns empty; see
/// [`metrics_row_resolved`]).
pub fn metrics_row(scene: &str, label: &str, lr: &skelbench_suite::suite::LoadResult, st: &skelbench_suite::suite::StepResult) -> Vec<String> {
    metrics_row_resolved(scene, label, lr, st, None)
}

/// The `metrics.csv` row ([`METRICS_COLUMNS`]) of step `st` of load case `lr` of the method
/// `label` on `scene`, with the reference's resolution `resolution` at that step (empty cells
/// where there is none).
pub fn metrics_row_resolved(
    scene: &str,
    label: &str,
    lr: &skelbench_suite::suite::LoadResult,
    st: &skelbench_suite::suite::StepResult,
    resolution: Option<&StepResolution>,
) -> Vec<String> {
    let f = |v: Option<[f64; 3]>, k: usize| v.map_or(String::new(), |v| format!("{:e}", v[k]));
    let fe = st.field;
    vec![
        scene.to_owned(),
        lr.load.clone(),
        lr.kind.clone(),
        st.step.to_string(),
        num(st.depth),
        label.to_owned(),
        lr.role.clone(),
        num(fe.map(|v| v.rel_l2)),
        num(fe.map(|v| v.dent_rel_l2)),
        num(fe.map(|v| v.far_rel_l2)),
        fe.map_or(String::new(), |v| v.dent_vertices.to_string()),
        num(fe.map(|v| v.max)),
        fe.map_or(String::new(), |v| v.max_vertex.to_string()),
        num(fe.and_then(|v| v.contact)),
        fe.and_then(|v| v.contact_vertex).map_or(String::new(), |c| c.to_string()),
        num(st.anchor_error),
        num(fe.map(|v| v.rms_over_peak)),
        num(fe.map(|v| v.peak)),
        f(st.force, 0),
        f(st.force, 1),
        f(st.force, 2),
        f(Some(st.reference_force), 0),
        f(Some(st.reference_force), 1),
        f(Some(st.reference_force), 2),
        num(st.force_error),
        num(st.stiffness_error),
        num(resolution.map(|r| r.rel_l2)),
        num(resolution.map(|r| r.dent_rel_l2)),
        num(resolution.and_then(|r| r.force)),
        num(resolution.and_then(|r| r.stiffness)),
        resolution.map_or(String::new(), |r| r.basis.name().to_owned()),
        st.inverted_triangles.to_string(),
        st.settle_ticks.map_or(String::new(), |t| t.to_string()),
        st.uninformative.join(";"),
        st.failure.clone().unwrap_or_default(),
        lr.vertices_file.clone().unwrap_or_default(),
    ]
}

/// The `verdict.csv` row ([`VERDICT_COLUMNS`]) of the verdict `v` on scene `s`.
pub fn verdict_row(s: &SceneResult, v: &Verdict) -> Vec<String> {
    let judges = |m: Metric| v.use_.metrics().contains(&m);
    let c = v.chosen.as_ref();
    let chosen = c.and_then(|c| s.methods.iter().find(|m| m.label == c.label));
    let mut row = vec![s.scene.clone(), v.use_.name().to_owned(), num(Some(v.budget))];
    row.extend(Metric::ALL.map(|m| num(judges(m).then(|| v.targets.of(m)))));
    row.push(v.judged.to_string());
    row.push(v.meeting.len().to_string());
    row.push(c.map_or(String::new(), |c| c.label.clone()));
    row.push(num(c.and_then(|c| c.p999)));
    row.push(chosen.and_then(|m| m.build).map_or(String::new(), |b| b.memory_bytes.to_string()));
    row.push(num(chosen.and_then(|m| m.build).map(|b| b.seconds)));
    for m in Metric::ALL {
        let mm = c.and_then(|c| c.metrics.iter().find(|x| x.metric == m));
        row.push(num(mm.and_then(|x| x.worst)));
        row.push(num(mm.and_then(|x| x.worst.map(|_| x.worst_resolution))));
        row.push(num(mm.and_then(|x| x.margin)));
    }
    let binding = c.and_then(Assessment::binding);
    row.push(binding.map_or(String::new(), |b| b.0.name().to_owned()));
    row.push(num(binding.map(|b| b.1)));
    let r = v.runner_up.as_ref();
    let r_binding = r.and_then(Assessment::binding);
    row.push(r.map_or(String::new(), |r| r.label.clone()));
    row.push(num(r.and_then(|r| r.p999)));
    row.push(r_binding.map_or(String::new(), |b| b.0.name().to_owned()));
    row.push(num(r_binding.map(|b| b.1)));
    row.push(v.at_target.join(";"));
    for m in Metric::ALL {
        let n = v.nearest.iter().find(|(k, _)| *k == m).and_then(|(_, n)| n.as_ref());
        row.push(n.map_or(String::new(), |n| n.label.clone()));
        row.push(num(n.map(|n| n.worst)));
        row.push(num(n.map(|n| n.resolution)));
        row.push(n.map_or(String::new(), |n| n.tied_with.join(";")));
    }
    row
}

/// Writes a CSV table to `path` through a temporary file ([`write_atomic`]); a failure is a
/// [`skelbench_scene::files::WriteError`] naming the file.
pub(crate) fn write_csv(path: &Path, header: &[&str], rows: impl IntoIterator<Item = Vec<String>>) -> Result<()> {
    let what = || path.display().to_string();
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(|e| ReportError::render(what(), e))?;
    for r in rows {
        w.write_record(&r).map_err(|e| ReportError::render(what(), e))?;
    }
    let bytes = w.into_inner().map_err(|e| ReportError::render(what(), e.error()))?;
    write_atomic(path, &bytes)?;
    Ok(())
}

pub(crate) fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x:e}"))
}

/// Which error a Pareto chart plots against the p99.9 update.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParetoAxis {
    /// The mean relative L2 field error over the load steps.
    Field,
    /// The mean force error over the indentation depths.
    Force,
}

impl ParetoAxis {
    fn of(self, m: &MethodResult) -> Option<f64> {
        match self {
            ParetoAxis::Field => m.summary.rel_l2_mean,
            ParetoAxis::Force => m.summary.force_error_mean,
        }
    }
    fn stem(self) -> &'static str {
        match self {
            ParetoAxis::Field => "field",
            ParetoAxis::Force => "force",
        }
    }
    fn y_label(self) -> &'static str {
        match self {
            ParetoAxis::Field => "relative L2 field error (%)",
            ParetoAxis::Force => "force error (%)",
        }
    }
    fn target(self, r: &SuiteResult) -> (f64, String) {
        let t = &r.settings.targets;
        match self {
            ParetoAxis::Field => (t.field, format!("field target {}", pct(Some(t.field)))),
            ParetoAxis::Force => (t.force, format!("force JND {}", pct(Some(t.force)))),
        }
    }
}

/// The pooled Pareto points: per method, the mean over the scenes where it ran of its `axis`
/// error, and the median over them of its p99.9 update time.
pub fn pooled_points(result: &SuiteResult, axis: ParetoAxis) -> Vec<(ParetoPoint, usize)> {
    let mut by: BTreeMap<&str, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for s in &result.scenes {
        for m in &s.methods {
            if let (Some(e), Some(c)) = (axis.of(m), m.summary.p999_update) {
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

/// The charts of one scene and the pooled ones; returns `(file stem, caption)` pairs.
fn write_charts(dir: &Path, result: &SuiteResult) -> Result<Vec<(String, String)>> {
    let labels = &result.methods;
    let mut out = Vec::new();
    let chart_err = |e: Box<dyn std::error::Error>| ReportError::render("chart", e);
    const LINES: &str = "Orange dotted: the 1 kHz haptic budget (1 ms at p99.9); green dashed: the target; grey dashed: what predicting no motion scores (100 %), so a point on or above it is no better than no model; black: the Pareto front.";
    // The data profiles, one per use with a case.
    for u in Use::ALL {
        let p = crate::profile::profile(result, u);
        if p.cases == 0 {
            continue;
        }
        let stem = crate::profile::stem(u);
        charts::render(&p, dir, &stem).map_err(chart_err)?;
        out.push((stem, p.caption()));
    }
    for axis in [ParetoAxis::Field, ParetoAxis::Force] {
        let pooled = pooled_points(result, axis);
        if !pooled.is_empty() {
            let fig = Pareto {
                title: format!("all scenes: {} against update cost", if axis == ParetoAxis::Field { "field error" } else { "force error" }),
                x_label: "p99.9 update time (s)".into(),
                y_label: axis.y_label().into(),
                points: pooled.iter().map(|p| p.0.clone()).collect(),
                labels: labels.clone(),
                target: Some(axis.target(result)),
                no_model: Some(1.0),
            };
            let stem = format!("pareto_{}_pooled", axis.stem());
            charts::render(&fig, dir, &stem).map_err(chart_err)?;
            out.push((
                stem,
                format!(
                    "All scenes pooled: mean over the scenes (where the method applies) of the mean {} against the median over the scenes of the p99.9 update time. {LINES}",
                    if axis == ParetoAxis::Field { "relative L2 field error over the load steps" } else { "force error over the indentation depths" }
                ),
            ));
        }
    }
    for s in &result.scenes {
        for axis in [ParetoAxis::Field, ParetoAxis::Force] {
            let points: Vec<ParetoPoint> =
                s.methods.iter().filter_map(|m| Some(ParetoPoint { label: m.label.clone(), cost: m.summary.p999_update?, error: axis.of(m)? })).collect();
            if points.is_empty() {
                continue;
            }
            let fig = Pareto {
                title: format!("{}: {} against update cost", s.scene, if axis == ParetoAxis::Field { "field error" } else { "force error" }),
                x_label: "p99.9 update time (s)".into(),
                y_label: axis.y_label().into(),
                points,
                labels: labels.clone(),
                target: Some(axis.target(result)),
                no_model: Some(1.0),
            };
            let stem = format!("pareto_{}_{}", axis.stem(), s.scene);
            charts::render(&fig, dir, &stem).map_err(chart_err)?;
            let missing: Vec<&str> = s.methods.iter().filter(|m| m.summary.p999_update.is_none() || axis.of(m).is_none()).map(|m| m.label.as_str()).collect();
            out.push((
                stem,
                format!(
                    "{}: mean {} against the p99.9 update time. {LINES}{}",
                    s.scene,
                    if axis == ParetoAxis::Field { "relative L2 field error over the load steps" } else { "force error over the indentation depths" },
                    if missing.is_empty() { String::new() } else { format!(" Not shown (failed or not timed): {}.", missing.join(", ")) }
                ),
            ));
        }
        // The charts the method tables ask for (the frame-skeleton's error budget).
        for t in s.tables.iter().filter(|t| !t.rows.is_empty()) {
            let Some(c) = &t.chart else { continue };
            let fig = charts::BudgetChart {
                title: format!("{}: {}", s.scene, c.title),
                style_prefix: t.id.clone(),
                series: c.series.iter().map(|(name, _)| name.clone()).collect(),
                groups: t
                    .rows
                    .iter()
                    .map(|r| {
                        let label = r.depth.map_or(format!("{} F", short_load(&r.load)), |d| format!("{} {:.2}", short_load(&r.load), d * 1e3));
                        let value = |k: usize| match r.values.get(k) {
                            Some(TableValue::Number(v)) => *v,
                            _ => None,
                        };
                        (label, c.series.iter().map(|(_, k)| value(*k)).collect())
                    })
                    .collect(),
            };
            let stem = format!("{}_{}", t.id, s.scene);
            if out.iter().any(|(o, _)| *o == stem) {
                continue;
            }
            charts::render(&fig, dir, &stem).map_err(chart_err)?;
            out.push((stem, format!("{}: {}", s.scene, c.caption)));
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
                let peak = skelbench_metrics::peak(&map.reference);
                let areas = skelbench_metrics::vertex_areas(&mesh.vertices, &mesh.triangles);
                let contact = mesh.load_point_vertex(&map.load);
                let mut panels = vec![MapPanel {
                    title: "reference (colour: |u_R|, 0 to peak)".into(),
                    displacement: map.reference.clone(),
                    value: map.reference.iter().map(|u| u.norm() / peak).collect(),
                    own_scale: true,
                }];
                let mut all_errors = Vec::new();
                for (label, u) in &map.methods {
                    let e: Vec<f64> = u.iter().zip(&map.reference).map(|(a, b)| (a - b).norm() / peak).collect();
                    let ve = skelbench_metrics::field_error(u, &map.reference, &areas, contact);
                    // The colour scale is set by the methods worth reading: those better than
                    // predicting no motion (relative L2 below 100 %).
                    if ve.rel_l2 < 1.0 {
                        all_errors.extend(e.iter().copied());
                    }
                    panels.push(MapPanel {
                        title: format!("{label}: rel. L2 {}, dent {}", pct(Some(ve.rel_l2)), pct(Some(ve.dent_rel_l2))),
                        displacement: u.clone(),
                        value: e,
                        own_scale: false,
                    });
                }
                all_errors.sort_by(f64::total_cmp);
                // The 98th percentile of those methods' vertex errors, rounded up to 1-2-5 and
                // at most 100 %: larger errors saturate and are outlined.
                let vmax = charts::map_top(&all_errors);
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
                        "{}: the render mesh deformed by each method at {} {} (displacements magnified {:.0} times), coloured by the vertex error |u_M - u_R| over the reference peak; the colour scale ends at {} (the 98th percentile of the vertex errors of the methods better than no model, rounded up to 1, 2 or 5 times a power of ten, at most 100 %; larger errors take its top colour, their regions outlined in red). First panel: the reference, coloured by |u_R| from 0 to its peak.{}",
                        s.scene,
                        map.load,
                        what,
                        magnification,
                        pct(Some(fig.top())),
                        absent
                    ),
                ));
            }
        }
    }
    Ok(out)
}

/// The version of the `skelbench-report` format this writer writes (2: relative L2 field
/// errors, stiffness errors, no-model values, latency over succeeded updates, the verdict on
/// three targets; version 1 had the vertex RMS over the peak as its headline).
pub const REPORT_VERSION: u32 = 2;

/// The `format` of `results.json`.
pub const REPORT_FORMAT: &str = "skelbench-report";

#[derive(Serialize)]
struct ReportFile<'a> {
    format: &'static str,
    version: u32,
    run: &'a RunInfo,
    problems: &'a [String],
    #[serde(flatten)]
    result: &'a SuiteResult,
    failures: Vec<&'a skelbench_suite::suite::Failure>,
}

/// Writes the report of `result` into `dir` (created if needed): see the module documentation.
/// `problems` are the input problems of the run (missing or stale references), listed first.
/// Returns the chart stems written.
pub fn write(dir: &Path, result: &SuiteResult, info: &RunInfo, problems: &[String], charts_on: bool) -> Result<Vec<String>> {
    std::fs::create_dir_all(dir).map_err(|e| WriteError::new(dir, e))?;
    let file = ReportFile { format: REPORT_FORMAT, version: REPORT_VERSION, run: info, problems, result, failures: result.failures() };
    write_atomic(&dir.join("results.json"), &serde_json::to_vec(&file)?)?;
    write_atomic(&dir.join("run.json"), &serde_json::to_vec_pretty(info)?)?;

    // CSV tables (columns: reports/README.md).
    let mut summary_rows = Vec::new();
    let mut metric_rows = Vec::new();
    let mut anchor_rows = Vec::new();
    let mut cost_rows = Vec::new();
    let mut zero_rows = Vec::new();
    let mut verdict_rows = Vec::new();
    for s in &result.scenes {
        for m in &s.methods {
            let sm = &m.summary;
            summary_rows.push(vec![
                s.scene.clone(),
                m.label.clone(),
                m.build.is_some().to_string(),
                sm.steps_evaluated.to_string(),
                sm.steps_total.to_string(),
                num(sm.rel_l2_mean),
                num(sm.rel_l2_worst),
                num(sm.dent_rel_l2_mean),
                num(sm.dent_rel_l2_worst),
                num(sm.far_rel_l2_mean),
                num(sm.max_error_mean),
                num(sm.contact_error_mean),
                num(sm.anchor_mean),
                num(sm.force_error_mean),
                num(sm.force_error_worst),
                num(sm.stiffness_error_mean),
                num(sm.stiffness_error_worst),
                num(sm.rms_over_peak_mean),
                num(sm.median_update),
                num(sm.p999_update),
                num(sm.held_out_rel_l2),
                num(sm.held_out_force_error),
                meets(result, s, m, Use::Hand).to_string(),
                meets(result, s, m, Use::Eye).to_string(),
                meets(result, s, m, Use::Both).to_string(),
                sm.uninformative.join(";"),
                first_cause(m),
            ]);
            let t = m.timing.as_ref();
            let l = t.and_then(|t| t.latency);
            cost_rows.push(vec![
                s.scene.clone(),
                m.label.clone(),
                num(m.build.map(|b| b.seconds)),
                m.build.map_or(String::new(), |b| b.memory_bytes.to_string()),
                m.build.and_then(|b| b.heap_retained_bytes).map_or(String::new(), |b| b.to_string()),
                m.build.and_then(|b| b.heap_peak_bytes).map_or(String::new(), |b| b.to_string()),
                t.map_or(String::new(), |t| t.trajectory.to_string()),
                t.map_or(String::new(), |t| t.timed.to_string()),
                t.and_then(|t| t.prefix).map_or(String::new(), |p| p.to_string()),
                t.map_or(String::new(), |t| t.warmup.to_string()),
                t.map_or(String::new(), |_| l.map_or(0, |l| l.updates).to_string()),
                t.map_or(String::new(), |t| t.failed.to_string()),
                t.map_or(String::new(), |t| t.moves.to_string()),
                num(l.map(|l| l.median)),
                num(l.map(|l| l.p99)),
                num(l.map(|l| l.p999)),
                num(l.map(|l| l.max)),
                num(l.map(|l| l.rate)),
                l.map_or(String::new(), |l| l.over_budget.to_string()),
                l.map_or(String::new(), |l| l.within_budget().to_string()),
            ]);
            for lr in &m.loads {
                for st in &lr.steps {
                    metric_rows.push(metrics_row_resolved(&s.scene, &m.label, lr, st, resolution_at(&s.resolution, &lr.load, st.step)));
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
        for z in &s.no_model {
            let mut row = vec![s.scene.clone(), z.load.clone(), z.step.to_string(), num(z.depth)];
            row.extend(no_model_values(z).map(num));
            zero_rows.push(row);
        }
        for v in &s.verdicts {
            verdict_rows.push(verdict_row(s, v));
        }
    }
    write_csv(&dir.join("summary.csv"), &SUMMARY_COLUMNS, summary_rows)?;
    write_csv(
        &dir.join("metrics.csv"),
        &METRICS_COLUMNS,
        metric_rows,
    )?;
    write_csv(&dir.join("anchors.csv"), &["scene", "load", "step", "method", "feature", "vertex", "kind", "hole", "error", "reference_m"], anchor_rows)?;
    write_csv(
        &dir.join("cost.csv"),
        &COST_COLUMNS,
        cost_rows,
    )?;
    let groups = method_table_groups(result);
    for g in &groups {
        let (header, rows) = method_csv(g);
        write_csv(&dir.join(format!("{}.csv", g.0.id)), &header.iter().map(String::as_str).collect::<Vec<_>>(), rows)?;
    }
    write_csv(
        &dir.join("no_model.csv"),
        &["scene", "load", "step", "depth_m", "rel_l2", "dent_rel_l2", "far_rel_l2", "max_error", "contact_error", "anchor_error", "force_error", "stiffness_error"],
        zero_rows,
    )?;
    write_csv(&dir.join("verdict.csv"), &VERDICT_COLUMNS, verdict_rows)?;
    let cal = calibration_table(result);
    write_csv(&dir.join("calibration.csv"), &cal.header.iter().map(String::as_str).collect::<Vec<_>>(), cal.rows.clone())?;
    let fails = failure_table(result);
    write_csv(&dir.join("failures.csv"), &fails.header.iter().map(String::as_str).collect::<Vec<_>>(), fails.rows.clone())?;

    let charts = if charts_on { write_charts(&dir.join("charts"), result)? } else { Vec::new() };

    // The tables of the page, the summary and tables/*.tex: (file name, title, note, table).
    let choice = verdict_table(result);
    let head = headline(result);
    let method_pages: Vec<(String, String, String, Table)> =
        groups.iter().map(|g| (g.0.id.clone(), g.0.title.clone(), g.0.note.clone(), method_page_table(g))).collect();
    let zero = no_model_table(result);
    let cal_page = calibration_page_table(result);
    let lat = latency_table(result);
    let detail = detail_table(result);
    let verdict_entry = ("verdict", "Verdict per scene and use: no more model than a use needs", CHOICE_NOTE, &choice);
    let calibration_note = calibration_note(result);
    let mut tables: Vec<(&str, &str, &str, &Table)> = vec![("headline", "Headline", HEADLINE_NOTE, &head)];
    tables.extend(method_pages.iter().map(|(id, title, note, t)| (id.as_str(), title.as_str(), note.as_str(), t)));
    tables.extend([
        ("no_model", "No model", NO_MODEL_NOTE, &zero),
        ("calibration", "Calibration", calibration_note.as_str(), &cal_page),
        ("latency", "Update latency", LATENCY_NOTE, &lat),
        ("failures", "Failures", "Every failure of the run with its cause.", &fails),
        ("steps", "Every load step", STEPS_NOTE, &detail),
    ]);
    let tex: Vec<(String, String, &Table)> =
        std::iter::once(&verdict_entry).chain(tables.iter()).map(|(name, title, _, t)| (name.to_string(), format!("skelbench: {title}"), *t)).collect();
    crate::tex::write_tables(&dir.join("tables"), &tex)?;

    // The charts in the page's order: pooled, the error budgets, then per scene.
    let caption = |stem: &str| charts.iter().find(|(s, _)| s == stem).map(|(_, c)| c.as_str());
    let pooled: Vec<&(String, String)> = charts.iter().filter(|(s, _)| s.ends_with("_pooled")).collect();
    let profiles: Vec<&(String, String)> = charts.iter().filter(|(s, _)| s.starts_with(crate::profile::STEM_PREFIX)).collect();
    // Per method-table chart: (heading, intro, the stems of its scenes).
    let method_charts: Vec<(&str, &str, Vec<String>)> = groups
        .iter()
        .filter_map(|(t, _)| {
            let c = result.scenes.iter().flat_map(|s| &s.tables).filter(|u| u.id == t.id).find_map(|u| u.chart.as_ref())?;
            let stems: Vec<String> = result.scenes.iter().map(|s| format!("{}_{}", t.id, s.scene)).filter(|s| caption(s).is_some()).collect();
            (!stems.is_empty()).then_some((c.heading.as_str(), c.intro.as_str(), stems))
        })
        .collect();
    let per_scene: Vec<(&str, Vec<String>)> = result
        .scenes
        .iter()
        .map(|s| (s.scene.as_str(), ["pareto_field", "pareto_force", "force", "map"].iter().map(|p| format!("{p}_{}", s.scene)).filter(|c| caption(c).is_some()).collect()))
        .collect();
    let intro = intro_lines(result, info, problems);

    // Markdown: the same order and tables.
    let mut md = String::from("# skelbench report\n\n");
    for l in &intro {
        let _ = writeln!(md, "- {l}");
    }
    let md_chart = |md: &mut String, stem: &str| {
        let files: Vec<String> = crate::html::CHART_FILES
            .iter()
            .filter(|(ext, _)| dir.join("charts").join(format!("{stem}.{ext}")).is_file())
            .map(|(ext, name)| format!("[{name}](charts/{stem}.{ext})"))
            .collect();
        if dir.join("charts").join(format!("{stem}.png")).is_file() {
            let _ = write!(md, "\n![{stem}](charts/{stem}.png)\n\n{} (files: {})\n", caption(stem).unwrap_or(""), files.join(", "));
        }
    };
    if !profiles.is_empty() {
        let _ = write!(md, "\n## Data profiles\n{PROFILE_NOTE}\n");
        for (stem, _) in &profiles {
            md_chart(&mut md, stem);
        }
    }
    if !pooled.is_empty() {
        md += "\n## All scenes pooled\n";
        for (stem, _) in &pooled {
            md_chart(&mut md, stem);
        }
    }
    let _ = write!(md, "\n## {}\n{}\n\n{}", verdict_entry.1, verdict_entry.2, choice.markdown());
    for (heading, intro, stems) in &method_charts {
        let _ = write!(md, "\n## {heading}\n{intro}\n");
        for stem in stems {
            md_chart(&mut md, stem);
        }
    }
    for (scene, stems) in &per_scene {
        if !stems.is_empty() {
            let _ = writeln!(md, "\n## Charts: {scene}");
            for stem in stems {
                md_chart(&mut md, stem);
            }
        }
    }
    for (name, title, note, table) in &tables {
        let _ = write!(md, "\n## {title}\n{note}\n\n{}\nLaTeX: [tables/{name}.tex](tables/{name}.tex)\n", table.markdown());
    }
    write_atomic(&dir.join("summary.md"), md.as_bytes())?;

    // HTML: contents, the headline figures, the tables.
    let mut page = crate::html::Page::new("skelbench report");
    page.link_existing(dir, &[("sweep report", "../sweeps/index.html"), ("trend across reports", "../trend/index.html")]);
    page.section(2, "Run");
    page.list(&intro);
    if !profiles.is_empty() {
        page.section(2, "Data profiles");
        page.paragraph(PROFILE_NOTE);
        for (stem, caption) in &profiles {
            page.figure(dir, "charts", stem, caption, false);
        }
    }
    if !pooled.is_empty() {
        page.section(2, "All scenes pooled: error against update cost");
        for (stem, caption) in &pooled {
            page.figure(dir, "charts", stem, caption, false);
        }
    }
    page.section(2, verdict_entry.1);
    page.paragraph(CHOICE_NOTE);
    page.table(&choice);
    page.raw("<p>LaTeX: <a href=\"tables/verdict.tex\">tables/verdict.tex</a></p>\n");
    for (heading, intro, stems) in &method_charts {
        page.section(2, heading);
        page.paragraph(intro);
        for stem in stems {
            page.figure(dir, "charts", stem, caption(stem).unwrap_or(""), false);
        }
    }
    if per_scene.iter().any(|(_, v)| !v.is_empty()) {
        page.section(2, "Charts per scene");
        for (scene, stems) in per_scene.iter().filter(|(_, v)| !v.is_empty()) {
            page.section(3, &format!("Charts: {scene}"));
            for stem in stems {
                // The error maps' SVGs are large: the page shows their PNG.
                page.figure(dir, "charts", stem, caption(stem).unwrap_or(""), stem.starts_with("map_"));
            }
        }
    }
    page.section(2, "Tables");
    page.paragraph("Each table is also in tables/ as a booktabs LaTeX table (\\usepackage{booktabs}; the long ones also \\usepackage{longtable}), in the same units. Errors are in percent; each time, size or rate column is in the one unit named in its head.");
    for (name, title, note, table) in &tables {
        page.section(3, title);
        page.paragraph(note);
        page.table(table);
        page.raw(&format!("<p>LaTeX: <a href=\"tables/{name}.tex\">tables/{name}.tex</a></p>\n"));
    }
    write_atomic(&dir.join("index.html"), page.finish().as_bytes())?;
    Ok(charts.into_iter().map(|c| c.0).collect())
}

const HEADLINE_NOTE: &str = "Field errors are area-weighted over the render surface (vertex weight: a third of the adjacent triangles' areas). Relative L2: sqrt(sum a |u_M - u_R|^2 / sum a |u_R|^2), so that predicting no motion scores exactly 100 %; dent: the same over the vertices where |u_R| is at least 10 % of its peak (the part of the surface a user sees move); both averaged over the scene's load steps (worst step beside). Force error: |F_M - F_R| / |F_R| per indentation depth; stiffness error: the secant stiffness (F(d_k) - F(d_k-1)) / (d_k - d_k-1) from d_0 = 0 against the reference's, per depth interval; both averaged. A value marked * is not below what predicting no motion and no force scores over the same steps (the No model table). Update times are over the succeeded updates of the fixed-length scripted trajectory (rebuilds included); the 1 kHz budget is judged on the p99.9; precompute is the wall time of build; memory what the method reports holding. The first version's metric, the unweighted vertex RMS over the peak, is in the last table (RMS / peak (v1)): the far field dominates it and predicting no motion scores 4-7 % on it. Meets (hand / eye / both): per use, chosen where the configuration is that use's verdict on the scene, yes where it meets the use's targets within its budget (the verdict's rule without the cost ranking), else no. The worst step's relative L2 error is shown as within ref. res. (≤ X %) where it is below twice the reference's resolution at that same step (X twice that resolution); the means are shown as numbers.";
const CHOICE_NOTE: &str = "One verdict per scene and use (crates/suite/src/verdict.rs): the cheapest configuration that meets every target of the use at every load step within the use's update budget. Three uses: hand, a haptic loop, judges the force error (7 %) and the secant stiffness error (20 %), the just-noticeable differences, with the p99.9 update within 1 ms (1 kHz); eye, a visual display, judges the relative L2 field error (10 %) and the dent's (15 %), the project's declared targets, within 16.7 ms (60 Hz); both judges all four within 1 ms (the force and the field from one update). Targets and budgets are these by default, overridable with --target NAME=VALUE and --budget USE=SECONDS; the table shows those of the run. A target is met at a step only when the error is below the target minus the reference's resolution of that metric at that step; an error within the resolution of the target is at the target within the reference's resolution, which does not count as met. Only a judged configuration counts (built, a figure at every step, no failed step or update, timed), and it must beat predicting no motion on each of the use's metrics at every step, so zero/field is never chosen where the reference moves. Cheapest: within the use's budget the p99.9 does not rank (it moves between runs by more than the differences, reports/README.md): the smaller memory, then the shorter precompute by half-decades (below 10 ms all equal), then the registry order; the next in that order is the runner-up. A metric's margin is the smallest headroom over the steps, target minus error minus resolution, in percentage points; the binding metric is the one with the least margin relative to its target. Where none is chosen, per metric the configuration with the smallest worst error among those with a figure at every step whose mean beats no model on it (failed steps allowed); two whose worst errors differ by less than the reference's resolution are tied, and the cheaper is named. A worst error below twice the reference's resolution at its step is shown as within ref. res. with that bound. Sources of the targets and the rule: reports/README.md, Verdicts per use.";
const STEPS_NOTE: &str = "Per scene, load step and method. A value marked * is no better than predicting no motion and no force scores at that step. A relative L2, dent, force or stiffness error below twice the reference's resolution of that metric at that step is shown as within ref. res. (≤ X %), X being twice the resolution: the reference cannot tell it from a smaller error (metrics.csv has the resolutions, reports/README.md, The reference's resolution).";
const PROFILE_NOTE: &str = "Data profiles (after Moré and Wild 2009, Benchmarking derivative-free optimization algorithms, SIAM J. Optim. 20(1)), one per use: the cases of a use are every load step of every scene with a reference at which one of its metrics applies (hand: the indentation steps; eye and both: every step). A configuration meets a case when it is judged on that scene (built, a figure at every step, no failed step or update, timed) and each of the use's metrics that applies there is below its target by more than the reference's resolution at that step, and better than predicting no motion; a stiffness without a figure where the reference's secant is zero does not apply there, as in the verdict. Each curve is the fraction of the cases a configuration meets with its p99.9 update on that scene within the update budget on the x axis, so it rises where a scene's p99.9 is reached and ends at the share of the cases it meets at any cost. One curve per method family: its configuration that meets the most cases, a tie going to the one whose largest p99.9 over the scenes is the smallest. The dashed line is the use's budget: the height of a curve there is the share of the cases that configuration meets in time.";
const NO_MODEL_NOTE: &str = "What predicting no motion and no force (zero/field) scores at each load step, computed from the reference alone: 100 % on every relative metric, and on the far field the share of the field's norm outside the dent. Every chart draws it as the no-model line.";
/// The note under the calibration tables: what the trained families fit, in their words
/// ([`skelbench_method::Training::note`]).
fn calibration_note(result: &SuiteResult) -> String {
    let mut notes: Vec<&str> = Vec::new();
    for c in result.scenes.iter().flat_map(|s| &s.calibrations) {
        if !notes.contains(&c.note.as_str()) {
            notes.push(&c.note);
        }
    }
    if notes.is_empty() { "No configuration of the run trains.".into() } else { notes.join(" ") }
}
const LATENCY_NOTE: &str = "Each update timed alone with a monotonic clock after a warm-up; the probe follows a Lissajous path over the top face whose point moves every few updates (each move is a rebuild) while the depth goes up and down between the scene's smallest and largest indentation depths. The trajectory has a fixed length in updates; a configuration that declares a prefix (its updates cost milliseconds) is timed over that prefix alone. Failed updates are counted apart and kept out of the percentiles.";

/// The configurations timed over a declared prefix, with its length.
fn prefixed(result: &SuiteResult) -> String {
    let mut v: Vec<String> = Vec::new();
    for s in &result.scenes {
        for m in &s.methods {
            if let Some(p) = m.timing.as_ref().and_then(|t| t.prefix) {
                let item = format!("{}: first {p}", m.label);
                if !v.contains(&item) {
                    v.push(item);
                }
            }
        }
    }
    if v.is_empty() { "none".into() } else { v.join(", ") }
}

fn intro_lines(result: &SuiteResult, info: &RunInfo, problems: &[String]) -> Vec<String> {
    let m = &info.machine;
    let mut v = vec![
        format!("Command: `{}`", crate::html::shown_command(&info.command)),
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
            "Trajectory: {} timed updates after {} warm-up updates, contact point moving every {} updates; configurations that declare a prefix are timed over it ({}); 1 kHz budget = {} per update, judged on the p99.9",
            result.settings.trajectory.updates,
            result.settings.trajectory.warmup,
            result.settings.trajectory.hold,
            prefixed(result),
            time(Some(BUDGET))
        ),
        format!(
            "Targets: field (relative L2) {}, dent {}, force {}, stiffness {}; p99.9 update budgets: hand {}, eye {}, both {}",
            pct(Some(result.settings.targets.field)),
            pct(Some(result.settings.targets.dent)),
            pct(Some(result.settings.targets.force)),
            pct(Some(result.settings.targets.stiffness)),
            time(Some(result.settings.budgets.hand)),
            time(Some(result.settings.budgets.eye)),
            time(Some(result.settings.budgets.both))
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

/// `indent_center` -> `ic`, `force_edge` -> `fe`: the load's initials, for chart labels.
fn short_load(load: &str) -> String {
    load.split('_').filter_map(|w| w.chars().next()).collect()
}

/// The chart stems a report of `result` holds (for tests and the README).
pub fn chart_stems(result: &SceneResult) -> [String; 4] {
    [format!("pareto_field_{}", result.scene), format!("pareto_force_{}", result.scene), format!("force_{}", result.scene), format!("map_{}", result.scene)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{force_load, indent_load, method, resolution, scene, suite, StepSpec};

    const GOOD: StepSpec = StepSpec { rel_l2: 0.05, dent: 0.08, force: Some(0.02), stiffness: Some(0.05) };

    /// Scene `a`: fam/fast (10 µs) and fam/slow (10 ms) meet every target; other/near (200 µs)
    /// has its field at 9.5 %, below the 10 % target by less than the 1 % resolution; other/far
    /// (500 µs) misses the force (50 %). Scene `c`: no configuration meets the force target;
    /// fam/fast's and other/near's worst force errors (30 %, 30.2 %) are within the 0.5 %
    /// resolution of each other; exact/x has a field error of 1.5 %, below twice the 1 %
    /// resolution.
    fn small() -> SuiteResult {
        let at_target = StepSpec { rel_l2: 0.095, ..GOOD };
        let far = StepSpec { force: Some(0.5), stiffness: Some(0.9), ..GOOD };
        let a = |label: &str, p999: f64, spec: StepSpec| method(label, p999, vec![indent_load("indent", &[spec, spec]), force_load("push", spec)]);
        let scene_a = scene(
            "a",
            vec![a("fam/fast", 1e-5, GOOD), a("fam/slow", 1e-2, GOOD), a("other/near", 2e-4, at_target), a("other/far", 5e-4, far)],
            resolution(&[("indent", 0, true), ("indent", 1, true), ("push", 0, false)]),
        );
        let c = |label: &str, p999: f64, spec: StepSpec| method(label, p999, vec![indent_load("indent", &[spec])]);
        let scene_c = scene(
            "c",
            vec![
                c("fam/fast", 1e-5, StepSpec { force: Some(0.3), ..GOOD }),
                c("other/near", 2e-4, StepSpec { force: Some(0.302), ..GOOD }),
                c("exact/x", 3e-3, StepSpec { rel_l2: 0.015, force: Some(0.4), ..GOOD }),
            ],
            resolution(&[("indent", 0, true)]),
        );
        suite(vec![scene_a, scene_c])
    }

    fn read_csv(path: &Path) -> (Vec<String>, Vec<BTreeMap<String, String>>) {
        let mut r = csv::Reader::from_path(path).unwrap();
        let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        let rows = r.records().map(|x| header.iter().cloned().zip(x.unwrap().iter().map(String::from)).collect()).collect();
        (header, rows)
    }

    fn f(cell: &str) -> f64 {
        cell.parse().unwrap_or_else(|_| panic!("{cell:?} is not a number"))
    }

    #[test]
    fn the_report_has_a_verdict_row_per_scene_and_use_and_the_resolutions() {
        let dir = std::env::temp_dir().join(format!("skelbench-report-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let result = small();
        let stems = write(&dir, &result, &RunInfo::default(), &[], true).unwrap();
        for u in ["hand", "eye", "both"] {
            let stem = format!("profile_{u}");
            assert!(stems.contains(&stem), "{stem} not written: {stems:?}");
            for ext in ["svg", "png", "pdf", "csv"] {
                assert!(dir.join("charts").join(format!("{stem}.{ext}")).is_file(), "{stem}.{ext}");
            }
        }

        // verdict.csv: three rows per scene, the uses in order.
        let (header, rows) = read_csv(&dir.join("verdict.csv"));
        assert_eq!(header, VERDICT_COLUMNS);
        let keys: Vec<(&str, &str)> = rows.iter().map(|r| (r["scene"].as_str(), r["use"].as_str())).collect();
        assert_eq!(keys, [("a", "hand"), ("a", "eye"), ("a", "both"), ("c", "hand"), ("c", "eye"), ("c", "both")]);
        let row = |scene: &str, u: &str| rows.iter().find(|r| r["scene"] == scene && r["use"] == u).unwrap();
        // Hand on a: fam/fast and other/near meet (fam/slow is over the 1 ms budget, far
        // misses the force); inside the budget the p99.9 does not rank, the memory does.
        let h = row("a", "hand");
        assert_eq!((h["cheapest"].as_str(), h["runner_up"].as_str(), h["meeting"].as_str(), h["judged"].as_str()), ("fam/fast", "other/near", "2", "4"));
        assert_eq!((f(&h["budget_s"]), h["field_target"].as_str(), h["dent_target"].as_str(), f(&h["force_target"]), f(&h["stiffness_target"])), (1e-3, "", "", 0.07, 0.2));
        assert_eq!((f(&h["cheapest_p999_s"]), h["cheapest_memory_bytes"].as_str(), f(&h["cheapest_precompute_s"])), (1e-5, "1000000", 0.1));
        // Its force: worst 2 %, resolution 0.5 %, margin 7 - 2 - 0.5 = 4.5 points (64 % of the
        // target, against the stiffness's 20 - 5 - 2 = 13 points, 65 %): binding.
        assert_eq!((f(&h["force_error_worst"]), f(&h["force_error_resolution"])), (0.02, 0.005));
        assert!((f(&h["force_error_margin"]) - 0.045).abs() < 1e-12 && (f(&h["stiffness_error_margin"]) - 0.13).abs() < 1e-12);
        assert_eq!((h["binding_metric"].as_str(), h["rel_l2_worst"].as_str(), h["rel_l2_margin"].as_str()), ("force", "", ""));
        assert!((f(&h["binding_margin"]) - 0.045).abs() < 1e-12);
        assert_eq!((h["runner_up_binding_metric"].as_str(), f(&h["runner_up_p999_s"])), ("force", 2e-4));
        // The nearest per metric is written whether or not one is chosen (the table shows it
        // only when none is): the three at 2 % are tied and the cheapest named.
        assert_eq!((h["at_target"].as_str(), h["nearest_force"].as_str(), h["nearest_force_tied"].as_str(), h["nearest_field"].as_str()), ("", "fam/fast", "other/near;fam/slow", ""));
        // Eye on a: near is at the target within the resolution; slow (within the 16.7 ms
        // budget) and far meet the field and dent; equal in memory and precompute, the given
        // order makes slow the runner-up.
        let e = row("a", "eye");
        assert_eq!((e["cheapest"].as_str(), e["runner_up"].as_str(), e["at_target"].as_str(), e["meeting"].as_str()), ("fam/fast", "fam/slow", "other/near", "3"));
        assert_eq!((e["force_target"].as_str(), f(&e["field_target"]), f(&e["dent_target"]), f(&e["budget_s"])), ("", 0.1, 0.15, 1.0 / 60.0));
        // Both on a: fam/fast alone.
        let b = row("a", "both");
        assert_eq!((b["cheapest"].as_str(), b["runner_up"].as_str(), b["meeting"].as_str(), b["at_target"].as_str()), ("fam/fast", "", "1", "other/near"));
        // Hand on c: none; the nearest on the force is fam/fast, tied with near (0.2 points
        // apart, within the 0.5 % resolution); on the stiffness all three are tied at 5 %.
        let n = row("c", "hand");
        assert_eq!((n["cheapest"].as_str(), n["binding_metric"].as_str(), n["force_error_worst"].as_str()), ("", "", ""));
        assert_eq!((n["nearest_force"].as_str(), f(&n["nearest_force_worst"]), f(&n["nearest_force_resolution"]), n["nearest_force_tied"].as_str()), ("fam/fast", 0.3, 0.005, "other/near"));
        assert_eq!((n["nearest_stiffness"].as_str(), n["nearest_stiffness_tied"].as_str()), ("fam/fast", "other/near;exact/x"));
        assert_eq!((n["nearest_field"].as_str(), n["nearest_dent"].as_str()), ("", ""));

        // summary.csv: a column per use.
        let (header, rows) = read_csv(&dir.join("summary.csv"));
        assert_eq!(header, SUMMARY_COLUMNS);
        let near = rows.iter().find(|r| r["scene"] == "a" && r["method"] == "other/near").unwrap();
        assert_eq!((near["meets_hand"].as_str(), near["meets_eye"].as_str(), near["meets_both"].as_str()), ("true", "false", "false"));
        let slow = rows.iter().find(|r| r["scene"] == "a" && r["method"] == "fam/slow").unwrap();
        assert_eq!((slow["meets_hand"].as_str(), slow["meets_eye"].as_str(), slow["meets_both"].as_str()), ("false", "true", "false"));

        // metrics.csv: the resolution of each step.
        let (header, rows) = read_csv(&dir.join("metrics.csv"));
        assert_eq!(header, METRICS_COLUMNS);
        for r in &rows {
            assert_eq!((f(&r["rel_l2_resolution"]), f(&r["dent_rel_l2_resolution"]), r["resolution_basis"].as_str()), (0.01, 0.01, "per_vertex"));
            if r["kind"] == "indent" {
                assert_eq!((f(&r["force_resolution"]), f(&r["stiffness_resolution"])), (0.005, 0.02));
            } else {
                assert_eq!((r["force_resolution"].as_str(), r["stiffness_resolution"].as_str()), ("", ""));
            }
        }

        // The human tables: the headline's meets column, the verdict table, errors within the
        // resolution.
        let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
        let line = |scene: &str, label: &str| md.lines().find(|l| l.starts_with(&format!("| {scene} | {label} |"))).unwrap_or_else(|| panic!("no headline row {label}")).to_owned();
        assert!(line("a", "fam/fast").ends_with("| chosen / chosen / chosen |"), "{}", line("a", "fam/fast"));
        assert!(line("a", "other/near").ends_with("| yes / no / no |"), "{}", line("a", "other/near"));
        assert!(line("a", "fam/slow").ends_with("| no / yes / no |"), "{}", line("a", "fam/slow"));
        let exact = md.lines().find(|l| l.starts_with("| c | indent | 1.000 | exact/x |")).expect("exact/x's step");
        assert!(exact.contains("| within ref. res. (≤ 2.00 %) |"), "{exact}");
        assert!(md.contains("force: fam/fast (worst 30.0; tied with other/near)"), "the nearest cell");
        let verdict_row = md.lines().find(|l| l.starts_with("| a | eye |")).unwrap();
        assert!(verdict_row.contains("| fam/fast |") && verdict_row.contains("| fam/slow |") && verdict_row.contains("| other/near |"), "{verdict_row}");
        assert!(std::fs::read_to_string(dir.join("tables/verdict.tex")).unwrap().contains("within the reference"));

        // The data profiles come first among the results, on the page and in the summary.
        let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
        let at = |id: &str| html.find(&format!("<h2 id=\"{id}")).unwrap_or_else(|| panic!("no section {id}"));
        assert!(at("run") < at("data-profiles") && at("data-profiles") < at("all-scenes-pooled") && at("all-scenes-pooled") < at("verdict-per-scene"));
        assert!(html[at("data-profiles")..].find("<figure").unwrap() < html[at("data-profiles")..].find("fig-pareto").unwrap());
        assert!(html.contains("<figure id=\"fig-profile-hand\"") && html.contains("<figure id=\"fig-profile-both\""));
        assert!(md.find("## Data profiles").unwrap() < md.find("## All scenes pooled").unwrap());
        assert!(md.contains("![profile_eye](charts/profile_eye.png)"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_error_below_twice_the_resolution_is_shown_as_within_it() {
        assert_eq!(within_or(Some(0.009), 0.005, false), "within ref. res. (≤ 1.00 %)");
        assert_eq!(within_or(Some(0.01), 0.005, false), "1.00");
        assert_eq!(within_or(Some(0.0), 0.005, false), "within ref. res. (≤ 1.00 %)");
        // No resolution, no value: as before.
        assert_eq!(within_or(Some(0.001), 0.0, false), "0.100");
        assert_eq!(within_or(None, 0.005, false), "-");
        assert_eq!(within_or(Some(1.0), 0.005, true), "100 *");
    }

    #[test]
    fn the_worst_step_carries_its_own_resolution() {
        let mut m = method("f/x", 1e-5, vec![indent_load("indent", &[GOOD, StepSpec { force: Some(0.06), ..GOOD }])]);
        let mut res = resolution(&[("indent", 0, true), ("indent", 1, true)]);
        res[1].force = Some(0.04);
        assert_eq!(worst_at(&m, Metric::Force, &res), Some((0.06, 0.04)));
        // A force load has no force error.
        m.loads.push(force_load("push", GOOD));
        assert_eq!(worst_at(&m, Metric::Force, &res), Some((0.06, 0.04)));
        assert_eq!(worst_at(&m, Metric::Field, &[]), Some((0.05, 0.0)));
    }
}
