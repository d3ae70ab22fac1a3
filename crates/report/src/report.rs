//! The report folder of a run (`reports/README.md` lists its files and columns):
//!
//! | file | what |
//! |---|---|
//! | `index.html` | one page ([`crate::page`], [`crate::html`]): contents, the data profiles per use, the pooled Pareto charts, the verdicts per scene and use, the error budgets, the charts per scene, then the tables |
//! | `summary.md` | the same, in Markdown, with the same units ([`crate::markdown`]) |
//! | `tables/NAME.tex` | each table as booktabs LaTeX ([`crate::tex`]) |
//! | `results.json` | everything, format `skelbench-report` version 2 ([`ReportFile`]) |
//! | `run.json` | command line, machine, git revision, start time ([`RunInfo`]) |
//! | `summary.csv`, `metrics.csv`, `verdict.csv`, `anchors.csv`, `cost.csv`, `no_model.csv`, `failures.csv` | one typed row per file ([`crate::csv_files`]) |
//! | `calibration.csv` | the fitted coefficients and their training / held-out errors ([`crate::csv_files::CalibrationTable`]) |
//! | `{id}.csv` | each method table's rows (the frame-skeleton's `budget.csv`; [`crate::csv_files::method_csv`]) |
//! | `charts/*` | data profiles per use ([`crate::profile`]), Pareto (per scene and pooled), error budgets, force-depth, error maps ([`crate::report_charts`]) |
//! | `vertices/SCENE/LOAD/FAMILY-CONFIG.json` | per-vertex displacements of every run |
//! | `COMPLETE` | the completion marker, written last ([`crate::folder`]) |
//!
//! This file holds the human tables of the page, the summary and the LaTeX files (headline,
//! verdict, latency, calibration, every step, method tables, no model, failures), the
//! `results.json` wrapper and [`write`].

use std::borrow::Cow;
use std::path::Path;

use crate::error::Result;
use serde::{Deserialize, Serialize};
use skelbench_scene::files::{write_atomic, WriteError};

use crate::contents::Contents;
use crate::csv_files::{CalibrationRow, CalibrationTable, MethodTableGroup, RunTables};
use crate::run_info::RunInfo;
use skelbench_metrics::resolution::StepResolution;
use skelbench_metrics::BUDGET;
use skelbench_method::{ColumnKind, TableColumn, TableValue};
use skelbench_suite::suite::{Failure, MethodResult, SceneResult, SuiteResult};
use skelbench_suite::verdict::{self, Assessment, Metric, Use, Verdict};
use crate::units::{Quantity, Unit, PERCENT};

pub use crate::report_charts::{chart_stems, pooled_points, ParetoAxis};
pub use crate::table::Table;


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

pub(crate) fn first_cause(m: &MethodResult) -> String {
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

/// The mark of a value that is not below predicting no motion (the method crate's `zero`).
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
            if m.build.is_none() && m.outside.is_none() {
                let mut row = vec![s.scene.clone(), shown(m)];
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
                shown(m),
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

/// The mark after an outside entry's name in every human table and verdict
/// ([`MethodResult::outside`]: a method run by another tool, merged by `skelbench merge`).
pub const OUTSIDE_MARK: &str = " (outside)";

/// The label of `m` as the tables show it: with [`OUTSIDE_MARK`] for an outside entry.
pub fn shown(m: &MethodResult) -> String {
    if m.outside.is_some() { format!("{}{OUTSIDE_MARK}", m.label) } else { m.label.clone() }
}

/// The configuration `label` of `s` as the tables show it ([`shown`]; the label itself where
/// `s` has no configuration of that name).
pub fn shown_in(s: &SceneResult, label: &str) -> String {
    s.methods.iter().find(|m| m.label == label).map_or_else(|| label.to_owned(), shown)
}

/// The configurations `labels` of `s` as the tables show them, comma-separated.
fn shown_list(s: &SceneResult, labels: &[String]) -> String {
    labels.iter().map(|l| shown_in(s, l)).collect::<Vec<_>>().join(", ")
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
pub(crate) fn verdict_table(result: &SuiteResult) -> Table {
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
            row.push(c.map_or_else(|| "none".into(), |c| shown_in(s, &c.label)));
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
            row.push(r.map_or("-".into(), |r| shown_in(s, &r.label)));
            row.push(r_binding.map_or("-".into(), |(m, _)| metric_title(m).into()));
            row.push(points(r_binding.map(|b| b.1)));
            row.push(cost.cell(r.and_then(|r| r.p999)));
            row.push(if v.at_target.is_empty() { "-".into() } else { shown_list(s, &v.at_target) });
            row.push(if c.is_some() { "-".into() } else { nearest_cell(s, v) });
            t.rows.push(row);
        }
    }
    t
}

/// The nearest configuration per metric of a verdict that chose none: `metric: label (worst X;
/// tied with a, b)`, `none better than no model` where none beats predicting no motion.
fn nearest_cell(s: &SceneResult, v: &Verdict) -> String {
    v.nearest
        .iter()
        .map(|(m, n)| match n {
            None => format!("{}: none better than no model", metric_title(*m)),
            Some(n) => {
                let worst = within_or(Some(n.worst), n.resolution, false);
                let tied = if n.tied_with.is_empty() { String::new() } else { format!("; tied with {}", shown_list(s, &n.tied_with)) };
                format!("{}: {} (worst {worst}{tied})", metric_title(*m), shown_in(s, &n.label))
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Update latency per scene and method; the rate in kHz or MHz and the 1 kHz verdict (p99.9
/// within 1 ms) in its own column.
pub(crate) fn latency_table(result: &SuiteResult) -> Table {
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
            p999.head("p99.9, 95 % interval"),
            max.head("max"),
            rate.head("rate"),
            "1 kHz at p99.9".into(),
            "over 1 ms".into(),
            "counted flops per update (mean)".into(),
            "counted bytes per update (mean)".into(),
        ],
        rows: Vec::new(),
    };
    let busy = result.load.as_ref().is_some_and(|l| l.busy);
    for s in &result.scenes {
        for m in &s.methods {
            if let Some(tm) = &m.timing {
                let l = tm.latency;
                let interval = tm.intervals.map_or("-".into(), |iv| format!("{} - {}", p999.cell(Some(iv.p999[0])), p999.cell(Some(iv.p999[1]))));
                let judged = |ok: bool| if busy { format!("{} (busy machine)", yes_no(ok)) } else { yes_no(ok) };
                // An outside entry's figures are declared by its authors: nothing was timed here.
                let counted = |n: usize| if m.outside.is_some() { "-".to_string() } else { n.to_string() };
                t.rows.push(vec![
                    s.scene.clone(),
                    shown(m),
                    counted(tm.timed),
                    counted(tm.trajectory),
                    if m.outside.is_some() { "declared by its authors".into() } else if tm.prefix.is_some() { "declared prefix".into() } else { "whole trajectory".into() },
                    counted(l.map_or(0, |l| l.updates)),
                    counted(tm.failed),
                    counted(tm.moves),
                    median.cell(l.map(|l| l.median)),
                    p99.cell(l.map(|l| l.p99)),
                    p999.cell(l.map(|l| l.p999)),
                    interval,
                    max.cell(l.map(|l| l.max)),
                    rate.cell(l.map(|l| l.rate)),
                    l.map_or("-".into(), |l| judged(l.within_budget())),
                    l.map_or("-".into(), |l| l.over_budget.to_string()),
                    tm.work.map_or("-".into(), |w| count(w.flops_mean)),
                    tm.work.map_or("-".into(), |w| count(w.bytes_read_mean + w.bytes_written_mean)),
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

/// `calibration.csv` (its columns: reports/README.md): per trained configuration its fitted
/// values as the family writes them for the file.
pub fn calibration_csv(result: &SuiteResult) -> CalibrationTable {
    let csv = |p: &skelbench_method::Parameter| p.csv.clone();
    let parameters = parameter_columns(result, csv);
    let mut rows = Vec::new();
    for s in &result.scenes {
        for (c, base, cal) in trainings(s) {
            rows.push(CalibrationRow {
                scene: s.scene.clone(),
                calibrated: c.method.clone(),
                parameters: parameters.iter().map(|n| parameter_cell(c, n, csv, |v| v)).collect(),
                train_loads: c.train.join(", "),
                held_out_rel_l2: format!("{} / {}", pct(held_out(c, base, false)), pct(held_out(c, cal, false))),
                held_out_force_error: format!("{} / {}", pct(held_out(c, base, true)), pct(held_out(c, cal, true))),
            });
        }
    }
    CalibrationTable { parameters, rows }
}

/// The calibration table of the page, the summary and the LaTeX file: one number per cell.
pub(crate) fn calibration_page_table(result: &SuiteResult) -> Table {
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

/// The heads of the field and anchor errors of a step, in the tables of every step and of no
/// model.
const FIELD_HEADS: [&str; 6] = ["rel. L2 (%)", "dent rel. L2 (%)", "far field (%)", "max / peak (%)", "contact (%)", "anchor (%)"];

pub(crate) fn detail_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&[&["scene", "load", "depth (mm)", "method", "role"][..], &FIELD_HEADS, &["force (N)", "reference force (N)", "force error (%)", "stiffness error (%)", "RMS / peak, v1 (%)", "note"]].concat());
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
                        shown(m),
                        lr.role.name().to_owned(),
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
pub fn method_table_groups(result: &SuiteResult) -> Vec<MethodTableGroup<'_>> {
    let mut groups: Vec<MethodTableGroup> = Vec::new();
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
pub(crate) fn method_page_table(group: &MethodTableGroup) -> Table {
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

/// What no model scores at one step, in the no-model tables' column order: relative L2, dent,
/// far field, max, contact point, anchors, force, stiffness (fractions).
pub(crate) fn no_model_values(z: &skelbench_suite::suite::NoModel) -> [Option<f64>; 8] {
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

pub(crate) fn no_model_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&[&["scene", "load", "depth (mm)"][..], &FIELD_HEADS, &["force error (%)", "stiffness error (%)"]].concat());
    for s in &result.scenes {
        for z in &s.no_model {
            let mut row = vec![s.scene.clone(), z.load.clone(), step_cell(z.depth)];
            row.extend(no_model_values(z).map(pc));
            t.rows.push(row);
        }
    }
    t
}

pub(crate) fn failure_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&["scene", "method", "stage", "load", "step", "cause"]);
    for f in result.failures() {
        t.rows.push(vec![
            f.scene.clone(),
            f.method.clone(),
            f.stage.name().to_owned(),
            f.load.clone().unwrap_or_default(),
            f.step.map_or(String::new(), |s| s.to_string()),
            f.cause.clone(),
        ]);
    }
    t
}

/// The version of the `skelbench-report` format this writer writes (2: relative L2 field
/// errors, stiffness errors, no-model values, latency over succeeded updates, the verdict on
/// three targets; version 1 had the vertex RMS over the peak as its headline).
pub const REPORT_VERSION: u32 = 2;

/// The `format` of `results.json`.
pub const REPORT_FORMAT: &str = "skelbench-report";

/// `results.json`: the format and version, the run, the input problems, the suite's result
/// (its `settings`, `methods`, `scenes` and `seconds` at the top level) and every failure.
/// Written borrowing the run's data; read owning it (`ReportFile<'static>`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReportFile<'a> {
    /// [`REPORT_FORMAT`].
    pub format: Cow<'a, str>,
    /// [`REPORT_VERSION`].
    pub version: u32,
    /// The run (`run.json`).
    pub run: Cow<'a, RunInfo>,
    /// The input problems of the run (missing or stale references).
    pub problems: Cow<'a, [String]>,
    /// The suite's result.
    #[serde(flatten)]
    pub result: Cow<'a, SuiteResult>,
    /// Every failure of the run ([`SuiteResult::failures`]).
    pub failures: Cow<'a, [Failure]>,
}

impl<'a> ReportFile<'a> {
    /// The file of `result`, run `info` with `problems`.
    pub fn new(result: &'a SuiteResult, info: &'a RunInfo, problems: &'a [String]) -> ReportFile<'a> {
        let failures: Vec<Failure> = result.failures().into_iter().cloned().collect();
        ReportFile {
            format: Cow::Borrowed(REPORT_FORMAT),
            version: REPORT_VERSION,
            run: Cow::Borrowed(info),
            problems: Cow::Borrowed(problems),
            result: Cow::Borrowed(result),
            failures: Cow::Owned(failures),
        }
    }
}

/// Writes the report of `result` into `dir` (created if needed): see the module documentation.
/// `problems` are the input problems of the run (missing or stale references), listed first.
/// Returns the chart stems written.
pub fn write(dir: &Path, result: &SuiteResult, info: &RunInfo, problems: &[String], charts_on: bool) -> Result<Vec<String>> {
    std::fs::create_dir_all(dir).map_err(|e| WriteError::new(dir, e))?;
    write_atomic(&dir.join("results.json"), &serde_json::to_vec(&ReportFile::new(result, info, problems))?)?;
    write_atomic(&dir.join("run.json"), &serde_json::to_vec_pretty(info)?)?;
    RunTables::of(result).write(dir)?;
    let groups = method_table_groups(result);
    crate::csv_files::write_method_tables(dir, &groups)?;
    calibration_csv(result).write(dir)?;
    let charts = if charts_on { crate::report_charts::write(&dir.join("charts"), result)? } else { Vec::new() };
    let contents = Contents::of(result, info, problems, &groups, charts);
    contents.write_latex(&dir.join("tables"))?;
    crate::markdown::write(dir, &contents)?;
    crate::page::write(dir, &contents)?;
    Ok(contents.charts.into_iter().map(|c| c.0).collect())
}

pub(crate) const HEADLINE_NOTE: &str = "Field errors are area-weighted over the render surface (vertex weight: a third of the adjacent triangles' areas). Relative L2: sqrt(sum a |u_M - u_R|^2 / sum a |u_R|^2), so that predicting no motion scores exactly 100 %; dent: the same over the vertices where |u_R| is at least 10 % of its peak (the part of the surface a user sees move); both averaged over the scene's load steps (worst step beside). Force error: |F_M - F_R| / |F_R| per indentation depth; stiffness error: the secant stiffness (F(d_k) - F(d_k-1)) / (d_k - d_k-1) from d_0 = 0 against the reference's, per depth interval; both averaged. A value marked * is not below what predicting no motion and no force scores over the same steps (the No model table). Update times are over the succeeded updates of the fixed-length scripted trajectory (rebuilds included); the 1 kHz budget is judged on the p99.9; precompute is the wall time of build; memory what the method reports holding. The first version's metric, the unweighted vertex RMS over the peak, is in the last table (RMS / peak (v1)): the far field dominates it and predicting no motion scores 4-7 % on it. Meets (hand / eye / both): per use, chosen where the configuration is that use's verdict on the scene, yes where it meets the use's targets within its budget (the verdict's rule without the cost ranking), else no. The worst step's relative L2 error is shown as within ref. res. (≤ X %) where it is below twice the reference's resolution at that same step (X twice that resolution); the means are shown as numbers.";
pub(crate) const CHOICE_NOTE: &str = "One verdict per scene and use (crates/suite/src/verdict.rs): the cheapest configuration that meets every target of the use at every load step within the use's update budget. Three uses: hand, a haptic loop, judges the force error (7 %) and the secant stiffness error (20 %), the just-noticeable differences, with the p99.9 update within 1 ms (1 kHz); eye, a visual display, judges the relative L2 field error (10 %) and the dent's (15 %), the project's declared targets, within 16.7 ms (60 Hz); both judges all four within 1 ms (the force and the field from one update). Targets and budgets are these by default, overridable with --target NAME=VALUE and --budget USE=SECONDS; the table shows those of the run. A target is met at a step only when the error is below the target minus the reference's resolution of that metric at that step; an error within the resolution of the target is at the target within the reference's resolution, which does not count as met. Only a judged configuration counts (built, a figure at every step, no failed step or update, timed), and it must beat predicting no motion on each of the use's metrics at every step, so predicting no motion is never chosen where the reference moves. Cheapest: within the use's budget the p99.9 does not rank (it moves between runs by more than the differences, reports/README.md): the smaller memory, then the shorter precompute by half-decades (below 10 ms all equal), then the fewer counted flops per update (the same on every machine), then the registry order; the next in that order is the runner-up. A metric's margin is the smallest headroom over the steps, target minus error minus resolution, in percentage points; the binding metric is the one with the least margin relative to its target. Where none is chosen, per metric the configuration with the smallest worst error among those with a figure at every step whose mean beats no model on it (failed steps allowed); two whose worst errors differ by less than the reference's resolution are tied, and the cheaper is named. A worst error below twice the reference's resolution at its step is shown as within ref. res. with that bound. Sources of the targets and the rule: reports/README.md, Verdicts per use.";
pub(crate) const STEPS_NOTE: &str = "Per scene, load step and method. A value marked * is no better than predicting no motion and no force scores at that step. A relative L2, dent, force or stiffness error below twice the reference's resolution of that metric at that step is shown as within ref. res. (≤ X %), X being twice the resolution: the reference cannot tell it from a smaller error (metrics.csv has the resolutions, reports/README.md, The reference's resolution).";
pub(crate) const PROFILE_NOTE: &str = "Data profiles (after Moré and Wild 2009, Benchmarking derivative-free optimization algorithms, SIAM J. Optim. 20(1)), one per use: the cases of a use are every load step of every scene with a reference at which one of its metrics applies (hand: the indentation steps; eye and both: every step). A configuration meets a case when it is judged on that scene (built, a figure at every step, no failed step or update, timed) and each of the use's metrics that applies there is below its target by more than the reference's resolution at that step, and better than predicting no motion; a stiffness without a figure where the reference's secant is zero does not apply there, as in the verdict. Each curve is the fraction of the cases a configuration meets with its p99.9 update on that scene within the update budget on the x axis, so it rises where a scene's p99.9 is reached and ends at the share of the cases it meets at any cost. One curve per method family: its configuration that meets the most cases, a tie going to the one whose largest p99.9 over the scenes is the smallest. The dashed line is the use's budget: the height of a curve there is the share of the cases that configuration meets in time.";
pub(crate) const NO_MODEL_NOTE: &str = "What predicting no motion and no force scores at each load step, computed from the reference alone: 100 % on every relative metric, and on the far field the share of the field's norm outside the dent. Every chart draws it as the no-model line.";
/// The note under the calibration tables: what the trained families fit, in their words
/// ([`skelbench_method::Training::note`]).
pub(crate) fn calibration_note(result: &SuiteResult) -> String {
    let mut notes: Vec<&str> = Vec::new();
    for c in result.scenes.iter().flat_map(|s| &s.calibrations) {
        if !notes.contains(&c.note.as_str()) {
            notes.push(&c.note);
        }
    }
    if notes.is_empty() { "No configuration of the run trains.".into() } else { notes.join(" ") }
}
pub(crate) const LATENCY_NOTE: &str = "Each update timed alone with a monotonic clock, on one thread pinned to one core while nothing else of the run works; the probe follows a Lissajous path over the top face whose point moves every few updates (each move is a rebuild) while the depth goes up and down between the scene's smallest and largest indentation depths. The trajectory has a fixed length in updates, cut into consecutive segments timed in rounds interleaved across the scene's configurations (round 1 of each, then round 2 of each, ...), each round after a warm-up, so that a burst of load falls on all of them alike; the median, p99 and p99.9 are the medians over the rounds of each round's quantile, with the distribution-free 95 % interval of that median (order statistics of the rounds; from 6 rounds on), the largest and the rate over every update. A configuration that declares a prefix (its updates cost milliseconds) is timed over that prefix alone. Failed updates are counted apart and kept out of the percentiles. The counted flops and bytes are the method's own count of the floating-point operations and the bytes of its arrays it reads and writes per update (crates/method/src/work.rs): the same on every machine and every run. Where other processes took more than 10 % of the machine's CPU time while the run timed, the 1 kHz judgements say busy machine.";

/// A count in three significant figures (`1.23e4`), `0` as `0`.
fn count(x: f64) -> String {
    if x == 0.0 { "0".into() } else { format!("{x:.2e}") }
}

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

pub(crate) fn intro_lines(result: &SuiteResult, info: &RunInfo, problems: &[String]) -> Vec<String> {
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
            "Trajectory: {} timed updates in {} rounds interleaved across a scene's configurations, {} warm-up updates before each round, contact point moving every {} updates; configurations that declare a prefix are timed over it ({}); 1 kHz budget = {} per update, judged on the p99.9 (the median over the rounds)",
            result.settings.trajectory.updates,
            result.settings.trajectory.rounds.max(1),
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
    if let Some(l) = &result.load {
        v.push(load_line(l));
        if let Some(w) = l.warning() {
            v.push(format!("Warning: {w}"));
        }
    }
    for p in problems {
        v.push(format!("Input problem: {p}"));
    }
    v.extend(outside_lines(result));
    v
}

/// One line per outside entry of `result` (its name, description and where its cost comes
/// from), and what the verdict made of it: an entry without a declared cost is not judged.
pub fn outside_lines(result: &SuiteResult) -> Vec<String> {
    let mut v = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    for s in &result.scenes {
        for m in &s.methods {
            let Some(o) = &m.outside else { continue };
            if seen.contains(&m.label.as_str()) {
                continue;
            }
            seen.push(&m.label);
            let scenes: Vec<&str> = result.scenes.iter().filter(|s| s.methods.iter().any(|x| x.label == m.label)).map(|s| s.scene.as_str()).collect();
            let cost = if m.build.is_none() {
                "no declared cost: its cost columns are -, and no verdict judges it".to_string()
            } else if o.cost_source.is_empty() {
                "cost declared by its authors (not measured by skelbench; no source given)".to_string()
            } else {
                format!("cost declared by its authors (not measured by skelbench): {}", o.cost_source)
            };
            let what = if o.description.is_empty() { String::new() } else { format!(": {}", o.description) };
            v.push(format!("Outside entry {}{OUTSIDE_MARK}{what}; answers scored by skelbench on {}; {cost}", m.label, scenes.join(", ")));
        }
    }
    v
}

/// The machine's load while the run timed, in one line.
pub(crate) fn load_line(l: &skelbench_suite::load::LoadRecord) -> String {
    let avg = |a: Option<[f64; 3]>| a.map_or("unknown".into(), |a| format!("{:.2} {:.2} {:.2}", a[0], a[1], a[2]));
    format!(
        "Load: other processes took {} of the CPU time while the run timed ({:.0} s, on {}; this run {}); load average {} before, {} after; builds and accuracy on {} thread{}",
        l.other_share.map_or("an unknown share".into(), |s| format!("{:.1} %", 100.0 * s)),
        l.timed_seconds,
        l.pinned_core.map_or("no pinned core".into(), |c| format!("core {c}, pinned")),
        l.own_share.map_or("unknown".into(), |s| format!("{:.1} %", 100.0 * s)),
        avg(l.load_before),
        avg(l.load_after),
        l.jobs,
        if l.jobs == 1 { "" } else { "s" }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;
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
        assert_eq!(header, crate::csv_files::header::<crate::csv_files::VerdictRow>());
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
        assert_eq!(header, crate::csv_files::header::<crate::csv_files::SummaryRow>());
        let near = rows.iter().find(|r| r["scene"] == "a" && r["method"] == "other/near").unwrap();
        assert_eq!((near["meets_hand"].as_str(), near["meets_eye"].as_str(), near["meets_both"].as_str()), ("true", "false", "false"));
        let slow = rows.iter().find(|r| r["scene"] == "a" && r["method"] == "fam/slow").unwrap();
        assert_eq!((slow["meets_hand"].as_str(), slow["meets_eye"].as_str(), slow["meets_both"].as_str()), ("false", "true", "false"));

        // metrics.csv: the resolution of each step.
        let (header, rows) = read_csv(&dir.join("metrics.csv"));
        assert_eq!(header, crate::csv_files::header::<crate::csv_files::MetricsRow>());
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
    fn results_json_reads_back_as_the_report_file_it_was_written_from() {
        let dir = std::env::temp_dir().join(format!("skelbench-report-json-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let result = small();
        let info = RunInfo { command: "skelbench run".into(), ..RunInfo::default() };
        write(&dir, &result, &info, &["a problem".to_string()], false).unwrap();
        let bytes = std::fs::read(dir.join("results.json")).unwrap();
        let file: ReportFile<'static> = serde_json::from_slice(&bytes).unwrap();
        assert_eq!((file.format.as_ref(), file.version, file.run.command.as_str()), (REPORT_FORMAT, REPORT_VERSION, "skelbench run"));
        assert_eq!(file.problems.as_ref(), ["a problem".to_string()]);
        assert_eq!(file.result.scenes.len(), 2);
        assert_eq!(file.failures.len(), result.failures().len());
        // Owned, it writes the same bytes again.
        assert!(serde_json::to_vec(&file).unwrap() == bytes);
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
