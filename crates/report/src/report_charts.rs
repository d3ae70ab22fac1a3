//! The charts of a run's report, chosen per scene and pooled ([`write`]): the data profiles
//! per use ([`crate::profile`]), Pareto charts of the field and force errors against the p99.9
//! update (pooled and per scene), the charts the method tables ask for (the frame-skeleton's
//! error budget), force against depth and the error maps; each drawn by [`crate::charts`].

use std::collections::BTreeMap;
use std::path::Path;

use rayon::prelude::*;

use skelbench_method::{MethodTable, TableValue};
use skelbench_suite::suite::{MethodResult, SceneResult, SuiteResult};
use skelbench_suite::verdict::Use;

use crate::charts::{self, ErrorMap, ForceDepth, ForcePanel, MapPanel, Pareto, ParetoPoint};
use crate::error::{ReportError, Result};
use crate::report::pct;

/// A chart written: its file stem and its caption.
pub type Chart = (String, String);

fn chart_err(e: Box<dyn std::error::Error>) -> ReportError {
    ReportError::render("chart", e)
}

const LINES: &str = "Orange dotted: the 1 kHz haptic budget (1 ms at p99.9); grey bars: the 95 % interval of the p99.9 over the timing rounds; green dashed: the target; grey dashed: what predicting no motion scores (100 %), so a point on or above it is no better than no model; black: the Pareto front.";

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

/// What a Pareto chart's x axis is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CostAxis {
    /// The p99.9 update time (s), with its 95 % interval over the timing rounds.
    Time,
    /// The counted floating-point operations per update (the mean over the timed updates):
    /// the same on every machine.
    Flops,
}

impl CostAxis {
    fn of(self, m: &MethodResult) -> Option<f64> {
        match self {
            CostAxis::Time => m.summary.p999_update,
            CostAxis::Flops => m.timing.as_ref().and_then(|t| t.work).map(|w| w.flops_mean),
        }
    }
    fn interval(self, m: &MethodResult) -> Option<[f64; 2]> {
        match self {
            CostAxis::Time => m.timing.as_ref().and_then(|t| t.intervals).map(|iv| iv.p999),
            CostAxis::Flops => None,
        }
    }
    fn label(self) -> &'static str {
        match self {
            CostAxis::Time => "p99.9 update time (s)",
            CostAxis::Flops => "counted flops per update (mean)",
        }
    }
}

/// The pooled Pareto points: per method, the mean over the scenes where it ran of its `axis`
/// error, and the median over them of its p99.9 update time.
pub fn pooled_points(result: &SuiteResult, axis: ParetoAxis) -> Vec<(ParetoPoint, usize)> {
    pooled_points_on(result, axis, CostAxis::Time)
}

/// [`pooled_points`] against the cost `cost`: the median over the scenes of it.
pub fn pooled_points_on(result: &SuiteResult, axis: ParetoAxis, cost: CostAxis) -> Vec<(ParetoPoint, usize)> {
    let mut by: BTreeMap<&str, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for s in &result.scenes {
        for m in &s.methods {
            if let (Some(e), Some(c)) = (axis.of(m), cost.of(m)) {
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
            out.push((ParetoPoint { label: label.clone(), cost: median, error: e.iter().sum::<f64>() / e.len() as f64, interval: None }, e.len()));
        }
    }
    out
}

impl ParetoAxis {
    fn title(self) -> &'static str {
        match self {
            ParetoAxis::Field => "field error",
            ParetoAxis::Force => "force error",
        }
    }

    fn mean_of(self) -> &'static str {
        match self {
            ParetoAxis::Field => "relative L2 field error over the load steps",
            ParetoAxis::Force => "force error over the indentation depths",
        }
    }
}

/// A Pareto chart of `points` on `axis` against `cost`.
fn pareto(result: &SuiteResult, axis: ParetoAxis, cost: CostAxis, title: String, points: Vec<ParetoPoint>) -> Pareto {
    Pareto {
        budget: cost == CostAxis::Time,
        title,
        x_label: cost.label().into(),
        y_label: axis.y_label().into(),
        points,
        labels: result.methods.clone(),
        target: Some(axis.target(result)),
        no_model: Some(1.0),
    }
}

/// The data profiles, one per use with a case.
fn profile_charts(dir: &Path, result: &SuiteResult, out: &mut Vec<Chart>) -> Result<()> {
    for u in Use::ALL {
        let p = crate::profile::profile(result, u);
        if p.cases == 0 {
            continue;
        }
        let stem = crate::profile::stem(u);
        charts::render(&p, dir, &stem).map_err(chart_err)?;
        out.push((stem, p.caption()));
    }
    Ok(())
}

/// The pooled Pareto charts.
fn pooled_charts(dir: &Path, result: &SuiteResult, out: &mut Vec<Chart>) -> Result<()> {
    for axis in [ParetoAxis::Field, ParetoAxis::Force] {
        let pooled = pooled_points(result, axis);
        if pooled.is_empty() {
            continue;
        }
        let fig = pareto(result, axis, CostAxis::Time, format!("all scenes: {} against update cost", axis.title()), pooled.iter().map(|p| p.0.clone()).collect());
        let stem = format!("pareto_{}_pooled", axis.stem());
        charts::render(&fig, dir, &stem).map_err(chart_err)?;
        let caption = format!(
            "All scenes pooled: mean over the scenes (where the method applies) of the mean {} against the median over the scenes of the p99.9 update time. {LINES}",
            axis.mean_of()
        );
        out.push((stem, caption));
        // The same against the counted work, which no machine changes.
        let counted = pooled_points_on(result, axis, CostAxis::Flops);
        if counted.is_empty() {
            continue;
        }
        let fig = pareto(result, axis, CostAxis::Flops, format!("all scenes: {} against counted work", axis.title()), counted.iter().map(|p| p.0.clone()).collect());
        let stem = format!("pareto_{}_flops_pooled", axis.stem());
        charts::render(&fig, dir, &stem).map_err(chart_err)?;
        let caption = format!(
            "All scenes pooled, against the machine-independent cost: mean over the scenes of the mean {} against the median over the scenes of the counted floating-point operations per update (the method's own count, crates/method/src/work.rs; the same on every machine); only the methods that count. Green dashed: the target; grey dashed: what predicting no motion scores; black: the Pareto front; a zero count is drawn at the axis floor.",
            axis.mean_of()
        );
        out.push((stem, caption));
    }
    Ok(())
}

/// The Pareto charts of one scene.
fn scene_pareto_charts(dir: &Path, result: &SuiteResult, s: &SceneResult, out: &mut Vec<Chart>) -> Result<()> {
    for axis in [ParetoAxis::Field, ParetoAxis::Force] {
        let points: Vec<ParetoPoint> =
            s.methods.iter().filter_map(|m| Some(ParetoPoint { label: m.label.clone(), cost: m.summary.p999_update?, error: axis.of(m)?, interval: CostAxis::Time.interval(m) })).collect();
        if points.is_empty() {
            continue;
        }
        let fig = pareto(result, axis, CostAxis::Time, format!("{}: {} against update cost", s.scene, axis.title()), points);
        let stem = format!("pareto_{}_{}", axis.stem(), s.scene);
        charts::render(&fig, dir, &stem).map_err(chart_err)?;
        let missing: Vec<&str> = s.methods.iter().filter(|m| m.summary.p999_update.is_none() || axis.of(m).is_none()).map(|m| m.label.as_str()).collect();
        let missing = if missing.is_empty() { String::new() } else { format!(" Not shown (failed or not timed): {}.", missing.join(", ")) };
        out.push((stem, format!("{}: mean {} against the p99.9 update time. {LINES}{missing}", s.scene, axis.mean_of())));
    }
    Ok(())
}

/// The chart a method table asks for (the frame-skeleton's error budget) on one scene.
fn method_table_chart(dir: &Path, s: &SceneResult, t: &MethodTable, out: &mut Vec<Chart>) -> Result<()> {
    let Some(c) = &t.chart else { return Ok(()) };
    let value = |r: &skelbench_method::TableRow, k: usize| match r.values.get(k) {
        Some(TableValue::Number(v)) => *v,
        _ => None,
    };
    let groups = t
        .rows
        .iter()
        .map(|r| {
            let label = r.depth.map_or(format!("{} F", short_load(&r.load)), |d| format!("{} {:.2}", short_load(&r.load), d * 1e3));
            (label, c.series.iter().map(|(_, k)| value(r, *k)).collect())
        })
        .collect();
    let fig = charts::BudgetChart {
        title: format!("{}: {}", s.scene, c.title),
        style_prefix: t.id.clone(),
        series: c.series.iter().map(|(name, _)| name.clone()).collect(),
        groups,
    };
    let stem = format!("{}_{}", t.id, s.scene);
    if out.iter().any(|(o, _)| *o == stem) {
        return Ok(());
    }
    charts::render(&fig, dir, &stem).map_err(chart_err)?;
    out.push((stem, format!("{}: {}", s.scene, c.caption)));
    Ok(())
}

/// Force against depth on one scene: the reference at its depths, each method's sweep.
fn force_chart(dir: &Path, result: &SuiteResult, s: &SceneResult, out: &mut Vec<Chart>) -> Result<()> {
    let mut panels = Vec::new();
    for load in &s.loads {
        let Some(r) = s.references.get(load) else { continue };
        if r.steps.iter().any(|st| st.depth.is_none()) {
            continue;
        }
        let reference: Vec<(f64, f64)> = r.steps.iter().filter_map(|st| st.depth.map(|d| (d, st.force.norm()))).collect();
        let methods: Vec<(String, Vec<(f64, f64)>)> =
            s.methods.iter().filter_map(|m| m.force_curves.iter().find(|c| &c.load == load).map(|c| (m.label.clone(), c.points.clone()))).collect();
        panels.push(ForcePanel { load: load.clone(), reference, methods });
    }
    if panels.is_empty() {
        return Ok(());
    }
    let stem = format!("force_{}", s.scene);
    charts::render(&ForceDepth { title: format!("{}: force against depth", s.scene), panels, labels: result.methods.clone() }, dir, &stem).map_err(chart_err)?;
    out.push((stem, format!("{}: |force| on the probe against indentation depth, log-log; dots: the reference at its depths, lines: each method's sweep.", s.scene)));
    Ok(())
}

/// The error map of one scene: the render mesh deformed by each method, coloured by its vertex
/// error.
fn error_map(dir: &Path, s: &SceneResult, out: &mut Vec<Chart>) -> Result<()> {
    let (Some(map), Some(mesh)) = (&s.map, &s.mesh) else { return Ok(()) };
    if map.methods.is_empty() {
        return Ok(());
    }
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
        // The colour scale is set by the methods worth reading: those better than predicting
        // no motion (relative L2 below 100 %).
        if ve.rel_l2 < 1.0 {
            all_errors.extend(e.iter().copied());
        }
        panels.push(MapPanel { title: format!("{label}: rel. L2 {}, dent {}", pct(Some(ve.rel_l2)), pct(Some(ve.dent_rel_l2))), displacement: u.clone(), value: e, own_scale: false });
    }
    all_errors.sort_by(f64::total_cmp);
    // The 98th percentile of those methods' vertex errors, rounded up to 1-2-5 and at most
    // 100 %: larger errors saturate and are outlined.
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
    let absent: Vec<&str> = s.methods.iter().filter(|m| !map.methods.iter().any(|(l, _)| l == &m.label)).map(|m| m.label.as_str()).collect();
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
    Ok(())
}

/// Writes the charts of `result` into `dir`: the data profiles, the pooled Pareto charts, then
/// per scene its Pareto charts, the method tables' charts, force against depth and the error
/// map. Returns the charts written, in that order.
pub fn write(dir: &Path, result: &SuiteResult) -> Result<Vec<Chart>> {
    // Each scene's charts, and the suite's, are independent files: drawn in parallel (one
    // thread per core), listed in the order they are drawn one after the other.
    let (suite, scenes) = rayon::join(
        || -> Result<Vec<Chart>> {
            let mut out = Vec::new();
            profile_charts(dir, result, &mut out)?;
            pooled_charts(dir, result, &mut out)?;
            Ok(out)
        },
        || result.scenes.par_iter().map(|s| scene_charts(dir, result, s)).collect::<Result<Vec<_>>>(),
    );
    let mut out = suite?;
    out.extend(scenes?.into_iter().flatten());
    Ok(out)
}

/// The charts of one scene: its Pareto charts, its method tables' charts, its force-depth
/// chart and its error map.
fn scene_charts(dir: &Path, result: &SuiteResult, s: &SceneResult) -> Result<Vec<Chart>> {
    let mut out = Vec::new();
    scene_pareto_charts(dir, result, s, &mut out)?;
    for t in s.tables.iter().filter(|t| !t.rows.is_empty()) {
        method_table_chart(dir, s, t, &mut out)?;
    }
    force_chart(dir, result, s, &mut out)?;
    error_map(dir, s, &mut out)?;
    Ok(out)
}

/// `indent_center` -> `ic`, `force_edge` -> `fe`: the load's initials, for chart labels.
fn short_load(load: &str) -> String {
    load.split('_').filter_map(|w| w.chars().next()).collect()
}

/// The chart stems a report of `result` holds (for tests and the README).
pub fn chart_stems(result: &SceneResult) -> [String; 4] {
    [format!("pareto_field_{}", result.scene), format!("pareto_force_{}", result.scene), format!("force_{}", result.scene), format!("map_{}", result.scene)]
}
