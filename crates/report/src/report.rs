//! The report folder of a run (`reports/README.md` lists its files and columns):
//!
//! | file | what |
//! |---|---|
//! | `index.html` | one page ([`crate::html`]): contents, the pooled Pareto charts, the verdict per scene, the error budgets, the charts per scene, then the tables |
//! | `summary.md` | the same, in Markdown, with the same units |
//! | `tables/NAME.tex` | each table as booktabs LaTeX ([`crate::tex`]) |
//! | `results.json` | everything, format `skelbench-report` version 2 |
//! | `run.json` | command line, machine, git revision, start time |
//! | `summary.csv` | per scene and method: the headline figures |
//! | `metrics.csv` | per scene, load, step and method: vertex, anchor and force errors |
//! | `anchors.csv` | per anchor of every step and method: its error |
//! | `cost.csv` | per scene and method: precompute time and memory, update latency, rate |
//! | `calibration.csv` | the fitted coefficients and their training / held-out errors |
//! | `failures.csv` | every failure with its cause |
//! | `charts/*` | Pareto (per scene and pooled), error budgets, force-depth, error maps ([`crate::charts::render`]) |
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
use skelbench_metrics::BUDGET;
use skelbench_suite::suite::{MethodResult, SceneResult, SuiteResult};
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
            "meets targets".into(),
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
                pc(sm.rel_l2_worst),
                pct_mark(sm.dent_rel_l2_mean, u("dent_rel_l2")),
                pct_mark(sm.force_error_mean, u("force_error")),
                pct_mark(sm.stiffness_error_mean, u("stiffness_error")),
                p999.cell(lat.map(|l| l.p999)),
                median.cell(lat.map(|l| l.median)),
                lat.map_or("-".into(), |l| yes_no(l.within_budget())),
                pre.cell(m.build.map(|b| b.seconds)),
                mem.cell(m.build.map(|b| b.memory_bytes as f64)),
                if s.choice.cheapest.as_deref() == Some(m.label.as_str()) {
                    "chosen".into()
                } else {
                    yes_no(meets_all(m, &s.choice))
                },
            ]);
        }
    }
    t
}

/// Whether `m` meets every target of `choice` (the verdict's rule without the cost ranking).
pub fn meets_all(m: &MethodResult, choice: &skelbench_suite::suite::Choice) -> bool {
    skelbench_suite::suite::choose(std::slice::from_ref(m), &choice.targets).cheapest.is_some()
}

/// The verdict per scene.
fn choice_table(result: &SuiteResult) -> Table {
    let cost = Unit::of(Quantity::Seconds, result.scenes.iter().filter_map(|s| s.choice.cheapest_p999));
    let mut t = Table {
        header: vec![
            "scene".into(),
            "field target (%)".into(),
            "force target (%)".into(),
            "stiffness target (%)".into(),
            "cheapest meeting all".into(),
            "its rel. L2, worst (%)".into(),
            "its force error, worst (%)".into(),
            "its stiffness error, worst (%)".into(),
            cost.head("its p99.9 update"),
            "judged".into(),
            "nearest on field (worst, mean in %)".into(),
            "nearest on force (worst, mean in %)".into(),
            "nearest on stiffness (worst, mean in %)".into(),
        ],
        rows: Vec::new(),
    };
    for s in &result.scenes {
        let c = &s.choice;
        let near = |name: &str| {
            c.nearest.iter().find(|(n, _)| n == name).and_then(|(_, b)| b.as_ref()).map_or("none better than no model".into(), |(l, e)| {
                let m = s.methods.iter().find(|m| &m.label == l);
                let mean = m.and_then(|m| match name {
                    "field" => m.summary.rel_l2_mean,
                    "force" => m.summary.force_error_mean,
                    _ => m.summary.stiffness_error_mean,
                });
                let failures = m.map_or(0, |m| m.failures.len());
                format!(
                    "{l} (worst {}, mean {}{})",
                    pc(Some(*e)),
                    pc(mean),
                    if failures > 0 { format!("; {failures} failures") } else { String::new() }
                )
            })
        };
        let chosen = c.cheapest.is_some();
        t.rows.push(vec![
            s.scene.clone(),
            pc(Some(c.targets.field)),
            pc(Some(c.targets.force)),
            pc(Some(c.targets.stiffness)),
            c.cheapest.clone().unwrap_or_else(|| "none".into()),
            if chosen { pc(c.cheapest_rel_l2) } else { "-".into() },
            if chosen { pc(c.cheapest_force) } else { "-".into() },
            if chosen { pc(c.cheapest_stiffness) } else { "-".into() },
            cost.cell(c.cheapest_p999),
            c.judged.to_string(),
            near("field"),
            near("force"),
            near("stiffness"),
        ]);
    }
    t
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
                    t.rows.push(vec![
                        s.scene.clone(),
                        load.clone(),
                        step_cell(st.depth),
                        m.label.clone(),
                        lr.role.clone(),
                        pct_mark(f.map(|v| v.rel_l2), u("rel_l2")),
                        pct_mark(f.map(|v| v.dent_rel_l2), u("dent_rel_l2")),
                        pct_mark(f.map(|v| v.far_rel_l2), u("far_rel_l2")),
                        pct_mark(f.map(|v| v.max), u("max_error")),
                        pct_mark(f.and_then(|v| v.contact), u("contact_error")),
                        pct_mark(st.anchor_error, u("anchor_error")),
                        st.force.map_or("-".into(), fz),
                        fz(st.reference_force),
                        pct_mark(st.force_error, u("force_error")),
                        pct_mark(st.stiffness_error, u("stiffness_error")),
                        pc(f.map(|v| v.rms_over_peak)),
                        st.failure.clone().unwrap_or_default(),
                    ]);
                }
            }
        }
    }
    t
}

fn budget_table(result: &SuiteResult) -> Table {
    let mut t = Table::new(&[
        "scene",
        "reading",
        "load",
        "depth (mm)",
        "model: rel. L2 (%)",
        "model: dent (%)",
        "with the reference force: rel. L2 (%)",
        "with the reference force: dent (%)",
        "interpolation floor: rel. L2 (%)",
        "interpolation floor: dent (%)",
        "skeleton, anchors (%)",
        "skeleton, reference force (%)",
        "contact point (%)",
    ]);
    for s in &result.scenes {
        for b in &s.budget {
            t.rows.push(vec![
                s.scene.clone(),
                b.method.clone(),
                b.load.clone(),
                step_cell(b.depth),
                pc(Some(b.model.rel_l2)),
                pc(Some(b.model.dent_rel_l2)),
                pc(b.reference_force.map(|p| p.rel_l2)),
                pc(b.reference_force.map(|p| p.dent_rel_l2)),
                pc(Some(b.floor.rel_l2)),
                pc(Some(b.floor.dent_rel_l2)),
                pc(Some(b.skeleton)),
                pc(b.skeleton_reference_force),
                pc(b.contact),
            ]);
        }
    }
    t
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
pub const METRICS_COLUMNS: [&str; 31] = [
    "scene", "load", "kind", "step", "depth_m", "method", "role", "rel_l2", "dent_rel_l2", "far_rel_l2", "dent_vertices", "max_error",
    "max_error_at", "contact_error", "contact_vertex", "anchor_error", "rms_over_peak", "reference_peak_m", "force_x_n", "force_y_n",
    "force_z_n", "reference_force_x_n", "reference_force_y_n", "reference_force_z_n", "force_error", "stiffness_error",
    "inverted_triangles", "settle_ticks", "uninformative", "failure", "vertices_file",
];

/// The `metrics.csv` row ([`METRICS_COLUMNS`]) of step `st` of load case `lr` of the method
/// The columns of `cost.csv`, in order (their meaning: reports/README.md, "Columns"), read
/// back by `skelbench compare` under the same names.
pub const COST_COLUMNS: [&str; 20] = [
    "scene", "method", "precompute_s", "memory_bytes", "heap_retained_bytes", "heap_peak_bytes", "trajectory_updates", "timed_updates",
    "timed_prefix", "warmup_updates", "succeeded_updates", "failed_updates", "contact_moves", "median_s", "p99_s", "p999_s", "max_s",
    "rate_hz", "over_1ms", "within_1khz_p999",
];

/// `label` on `scene`.
pub fn metrics_row(scene: &str, label: &str, lr: &skelbench_suite::suite::LoadResult, st: &skelbench_suite::suite::StepResult) -> Vec<String> {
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
        st.inverted_triangles.to_string(),
        st.settle_ticks.map_or(String::new(), |t| t.to_string()),
        st.uninformative.join(";"),
        st.failure.clone().unwrap_or_default(),
        lr.vertices_file.clone().unwrap_or_default(),
    ]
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
        // The error budget of the default reading.
        let rows: Vec<&skelbench_metrics::budget::BudgetRow> = s.budget.iter().filter(|b| b.method == "frame/corrected").collect();
        if !rows.is_empty() {
            let fig = charts::BudgetChart {
                title: format!("{}: error budget of frame/corrected", s.scene),
                series: vec!["the model".into(), "with the reference force".into(), "interpolation floor".into(), "skeleton (anchors)".into(), "the model, dent only".into()],
                groups: rows
                    .iter()
                    .map(|b| {
                        let label = b.depth.map_or(format!("{} F", short_load(&b.load)), |d| format!("{} {:.2}", short_load(&b.load), d * 1e3));
                        (label, vec![Some(b.model.rel_l2), b.reference_force.map(|p| p.rel_l2), Some(b.floor.rel_l2), Some(b.skeleton), Some(b.model.dent_rel_l2)])
                    })
                    .collect(),
            };
            let stem = format!("budget_{}", s.scene);
            charts::render(&fig, dir, &stem).map_err(chart_err)?;
            out.push((
                stem,
                format!(
                    "{}: where frame/corrected's error comes from, per load step (F: the force load; numbers: the depth in mm; c: centre, e: edge). Bars: the model's relative L2 field error; the same with the reference's force in place of eq. 1's; the interpolation floor, the reference's own displacements at the key points (anchors and A) through the interpolation; the skeleton, the frames' anchor displacements against the reference's (relative L2 over the anchors); the model's error over the dent alone. The parts are norms of differences and do not add up; grey dashed: predicting no motion.",
                    s.scene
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
                meets_all(m, &s.choice).to_string(),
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
                    metric_rows.push(metrics_row(&s.scene, &m.label, lr, st));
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
        let c = &s.choice;
        let near = |name: &str| c.nearest.iter().find(|(n, _)| n == name).and_then(|(_, b)| b.clone());
        let mut row = vec![
            s.scene.clone(),
            num(Some(c.targets.field)),
            num(Some(c.targets.force)),
            num(Some(c.targets.stiffness)),
            c.cheapest.clone().unwrap_or_default(),
            num(c.cheapest_rel_l2),
            num(c.cheapest_force),
            num(c.cheapest_stiffness),
            num(c.cheapest_p999),
            c.judged.to_string(),
        ];
        for name in ["field", "force", "stiffness"] {
            let n = near(name);
            row.push(n.as_ref().map_or(String::new(), |(l, _)| l.clone()));
            row.push(num(n.map(|(_, e)| e)));
        }
        verdict_rows.push(row);
    }
    write_csv(
        &dir.join("summary.csv"),
        &[
            "scene", "method", "built", "steps_evaluated", "steps_total", "rel_l2_mean", "rel_l2_worst", "dent_rel_l2_mean", "dent_rel_l2_worst",
            "far_rel_l2_mean", "max_error_mean", "contact_error_mean", "anchor_error_mean", "force_error_mean", "force_error_worst",
            "stiffness_error_mean", "stiffness_error_worst", "rms_over_peak_mean", "median_update_s", "p999_update_s", "held_out_rel_l2",
            "held_out_force_error", "meets_targets", "uninformative", "first_failure",
        ],
        summary_rows,
    )?;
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
    let mut budget_rows = Vec::new();
    for s in &result.scenes {
        for b in &s.budget {
            budget_rows.push(vec![
                s.scene.clone(),
                b.method.clone(),
                b.load.clone(),
                b.kind.clone(),
                b.step.to_string(),
                num(b.depth),
                num(Some(b.model.rel_l2)),
                num(Some(b.model.dent_rel_l2)),
                num(Some(b.model.far_rel_l2)),
                num(b.reference_force.map(|p| p.rel_l2)),
                num(b.reference_force.map(|p| p.dent_rel_l2)),
                num(b.reference_force.map(|p| p.far_rel_l2)),
                num(Some(b.floor.rel_l2)),
                num(Some(b.floor.dent_rel_l2)),
                num(Some(b.floor.far_rel_l2)),
                num(Some(b.skeleton)),
                num(b.skeleton_reference_force),
                num(b.contact),
            ]);
        }
    }
    write_csv(
        &dir.join("budget.csv"),
        &[
            "scene", "method", "load", "kind", "step", "depth_m", "model_rel_l2", "model_dent_rel_l2", "model_far_rel_l2", "reference_force_rel_l2",
            "reference_force_dent_rel_l2", "reference_force_far_rel_l2", "floor_rel_l2", "floor_dent_rel_l2", "floor_far_rel_l2", "skeleton",
            "skeleton_reference_force", "contact_error",
        ],
        budget_rows,
    )?;
    write_csv(
        &dir.join("no_model.csv"),
        &["scene", "load", "step", "depth_m", "rel_l2", "dent_rel_l2", "far_rel_l2", "max_error", "contact_error", "anchor_error", "force_error", "stiffness_error"],
        zero_rows,
    )?;
    write_csv(
        &dir.join("verdict.csv"),
        &[
            "scene", "field_target", "force_target", "stiffness_target", "cheapest", "rel_l2_worst", "force_error_worst", "stiffness_error_worst",
            "p999_s", "judged", "nearest_field", "nearest_field_error", "nearest_force", "nearest_force_error", "nearest_stiffness",
            "nearest_stiffness_error",
        ],
        verdict_rows,
    )?;
    let cal = calibration_table(result);
    write_csv(&dir.join("calibration.csv"), &cal.header.iter().map(String::as_str).collect::<Vec<_>>(), cal.rows.clone())?;
    let fails = failure_table(result);
    write_csv(&dir.join("failures.csv"), &fails.header.iter().map(String::as_str).collect::<Vec<_>>(), fails.rows.clone())?;

    let charts = if charts_on { write_charts(&dir.join("charts"), result)? } else { Vec::new() };

    // The tables of the page, the summary and tables/*.tex: (file name, title, note, table).
    let choice = choice_table(result);
    let head = headline(result);
    let budget = budget_table(result);
    let zero = no_model_table(result);
    let cal_page = calibration_page_table(result);
    let lat = latency_table(result);
    let detail = detail_table(result);
    let verdict_entry = ("verdict", "Verdict per scene: no more model than a scene needs", CHOICE_NOTE, &choice);
    let tables: [(&str, &str, &str, &Table); 7] = [
        ("headline", "Headline", HEADLINE_NOTE, &head),
        ("budget", "Error budget of the frame-skeleton", BUDGET_NOTE, &budget),
        ("no_model", "No model", NO_MODEL_NOTE, &zero),
        ("calibration", "Calibration", CALIBRATION_NOTE, &cal_page),
        ("latency", "Update latency", LATENCY_NOTE, &lat),
        ("failures", "Failures", "Every failure of the run with its cause.", &fails),
        ("steps", "Every load step", "Per scene, load step and method. A value marked * is no better than predicting no motion and no force scores at that step.", &detail),
    ];
    let tex: Vec<(String, String, &Table)> =
        std::iter::once(&verdict_entry).chain(tables.iter()).map(|(name, title, _, t)| (name.to_string(), format!("skelbench: {title}"), *t)).collect();
    crate::tex::write_tables(&dir.join("tables"), &tex)?;

    // The charts in the page's order: pooled, the error budgets, then per scene.
    let caption = |stem: &str| charts.iter().find(|(s, _)| s == stem).map(|(_, c)| c.as_str());
    let pooled: Vec<&(String, String)> = charts.iter().filter(|(s, _)| s.ends_with("_pooled")).collect();
    let budgets: Vec<String> = result.scenes.iter().map(|s| format!("budget_{}", s.scene)).filter(|s| caption(s).is_some()).collect();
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
    if !pooled.is_empty() {
        md += "\n## All scenes pooled\n";
        for (stem, _) in &pooled {
            md_chart(&mut md, stem);
        }
    }
    let _ = write!(md, "\n## {}\n{}\n\n{}", verdict_entry.1, verdict_entry.2, choice.markdown());
    if !budgets.is_empty() {
        md += "\n## Error budget\n";
        for stem in &budgets {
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
    if !budgets.is_empty() {
        page.section(2, "Error budget of the frame-skeleton");
        page.paragraph("Per scene, where frame/corrected's error comes from; the numbers are in the Error budget table below.");
        for stem in &budgets {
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

const HEADLINE_NOTE: &str = "Field errors are area-weighted over the render surface (vertex weight: a third of the adjacent triangles' areas). Relative L2: sqrt(sum a |u_M - u_R|^2 / sum a |u_R|^2), so that predicting no motion scores exactly 100 %; dent: the same over the vertices where |u_R| is at least 10 % of its peak (the part of the surface a user sees move); both averaged over the scene's load steps (worst step beside). Force error: |F_M - F_R| / |F_R| per indentation depth; stiffness error: the secant stiffness (F(d_k) - F(d_k-1)) / (d_k - d_k-1) from d_0 = 0 against the reference's, per depth interval; both averaged. A value marked * is not below what predicting no motion and no force scores over the same steps (the No model table). Update times are over the succeeded updates of the fixed-length scripted trajectory (rebuilds included); the 1 kHz budget is judged on the p99.9; precompute is the wall time of build; memory what the method reports holding. The first version's metric, the unweighted vertex RMS over the peak, is in the last table (RMS / peak (v1)): the far field dominates it and predicting no motion scores 4-7 % on it.";
const CHOICE_NOTE: &str = "For each scene, the cheapest configuration that meets every target together (cheapest: the smallest p99.9 update time, where p99.9 times within 3 times the smallest count as equal, the timing noise between reruns, and the tie goes to the smaller memory, then the shorter precompute): relative L2 field error at every load step, force error at every indentation depth and stiffness error at every depth interval, with no failed step or update, and below predicting no motion on the field at every step (so zero/field is never chosen where the reference moves). Targets: field 10 % (the project's declared target), force 7 % and stiffness 20 % (just-noticeable differences; sources in reports/README.md, Targets); each overridable with --target NAME=VALUE. Where none meets them, per target the configuration with the smallest worst error among those with a figure at every step whose mean beats no model on it (failures allowed, and counted in the cell).";
const BUDGET_NOTE: &str = "The frame-skeleton's error split into its parts by oracle substitution, each through the same metrics (crates/frame/src/budget.rs): the model as it runs; the same with the reference's force in place of eq. 1's (indent steps: what the force law costs); the interpolation floor, the reference's own displacements at the key points (every anchor and A) through the reading's interpolation (the best the segmentation and weights can do); the skeleton, the frames' node displacements against the reference's at the anchors off the clamped faces, relative L2 over them (under eq. 1's force, and under the reference's); the contact point's error. Dent: over the vertices where |u_R| is at least 10 % of its peak. The parts are norms of differences and do not add up.";
const NO_MODEL_NOTE: &str = "What predicting no motion and no force (zero/field) scores at each load step, computed from the reference alone: 100 % on every relative metric, and on the far field the share of the field's norm outside the dent. Every chart draws it as the no-model line.";
const CALIBRATION_NOTE: &str = "frame-cal fits, per scene, the Duffing coefficients (linear least squares on the training indent loads' reference force-depth pairs) and a factor s on the modulus the skeleton sees (an effective section stiffness, least squares on the training loads' displacements), for the corrected and stiffness readings. Training loads are those whose name contains the --train text; the error columns are over the held-out loads only.";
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
            "Targets: field (relative L2) {}, force {}, stiffness {}",
            pct(Some(result.settings.targets.field)),
            pct(Some(result.settings.targets.force)),
            pct(Some(result.settings.targets.stiffness))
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
