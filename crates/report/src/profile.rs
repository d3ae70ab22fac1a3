//! Data profiles, after Moré and Wild (2009, "Benchmarking derivative-free optimization
//! algorithms", SIAM J. Optim. 20(1)): per use ([`Use`]), the fraction of the suite's cases a
//! configuration meets within an update budget `tau`.
//!
//! - The **cases** of a use are every `(scene, load, step)` of the suite with a reference (the
//!   steps of the scene's no-model record, [`SceneResult::no_model`]) where at least one of the
//!   use's metrics applies ([`Metric::applies`]: the hand's force and stiffness at indentation
//!   steps only; the eye's field and dent at every step).
//! - A configuration `c` **meets** a case when it is [`verdict::judged`] on that scene and every
//!   metric of the use that applies at the step has a value `v` there with
//!   [`verdict::step_meets`]`(v, target, resolution)` (the reference's resolution of the metric
//!   at that step) and the step is not flagged uninformative on it (`uninformative` holds no
//!   [`Metric::column`]): the verdict's rule, step by step. As in [`verdict::metric_margin`], a
//!   stiffness without a figure at a step whose field was evaluated (the reference's secant is
//!   zero there) does not apply at that step.
//! - With `t_s(c)` the p99.9 update of `c` on scene `s`,
//!   `y_c(tau) = #{cases of scene s met by c with t_s(c) <= tau} / #cases`, a step function of
//!   `tau` that rises at each scene's p99.9 and ends at `y_c(inf)`, the share of the cases `c`
//!   meets at any cost.
//! - Per method family ([`MethodResult::family`]) one curve is drawn, its **best
//!   configuration**: the largest `y_c(inf)`, a tie going to the smaller largest p99.9 over the
//!   scenes (then to the first in the run's order).
//!
//! The chart ([`DataProfile`], a [`Figure`]) draws one step curve per family on a log axis of
//! `tau` spanning the data (at least 1e-7 to 1e-1 s), the fraction from 0 to 1, and the use's
//! budget as a dashed vertical line labelled with its rate (`1 kHz`, `60 Hz`). Its CSV has the
//! columns [`CSV_COLUMNS`]: one row per breakpoint of each curve (the p99.9 of a scene where
//! it meets at least one case, the fraction and count met up to it), preceded and followed by
//! the curve's ends at the axis limits (fraction 0 at the left end, `y_c(inf)` at the right).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use skelbench_metrics::resolution::StepResolution;
use skelbench_suite::suite::{MethodResult, SceneResult, StepResult, SuiteResult};
use skelbench_suite::verdict::{self, Metric, Targets, Use};

use crate::chart_axes::{self, decade_labels, draw_marker, log_label, minor_ticks, Legend, Swatch};
use crate::chart_data::{num, ChartData};
use crate::charts::{font, Figure};
use crate::chart_style;

type Res = Result<(), Box<dyn std::error::Error>>;

/// The chart stems start with this (`profile_hand`, `profile_eye`, `profile_both`).
pub const STEM_PREFIX: &str = "profile_";

/// The columns of a data profile's CSV.
pub const CSV_COLUMNS: [&str; 7] = ["use", "family", "method", "tau_s", "fraction", "cases_met", "cases_total"];

/// The chart stem of `u`'s profile.
pub fn stem(u: Use) -> String {
    format!("{STEM_PREFIX}{}", u.name())
}

/// One case of a use: a load step of a scene.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Case {
    /// Scene name.
    pub scene: String,
    /// Load name.
    pub load: String,
    /// Step.
    pub step: usize,
    /// Whether it is an indentation step.
    pub indent: bool,
}

/// Whether `load` of scene `s` is an indentation: the kind its results carry, else whether
/// the step has a depth.
fn is_indent(s: &SceneResult, load: &str, depth: Option<f64>) -> bool {
    s.methods.iter().flat_map(|m| m.loads.iter()).find(|l| l.load == load).map_or(depth.is_some(), |l| l.kind == "indent")
}

/// The cases of `use_` over the suite, in scene and step order.
pub fn cases(result: &SuiteResult, use_: Use) -> Vec<Case> {
    let mut out = Vec::new();
    for s in &result.scenes {
        for z in &s.no_model {
            let indent = is_indent(s, &z.load, z.depth);
            if use_.metrics().iter().any(|m| m.applies(indent)) {
                out.push(Case { scene: s.scene.clone(), load: z.load.clone(), step: z.step, indent });
            }
        }
    }
    out
}

/// `m`'s result at `case`'s step.
fn step_of<'a>(m: &'a MethodResult, case: &Case) -> Option<&'a StepResult> {
    m.loads.iter().find(|l| l.load == case.load).and_then(|l| l.steps.iter().find(|st| st.step == case.step))
}

/// Whether `m`'s values at `case` meet every target of `use_` that applies there, with the
/// reference's `resolution` of the scene (the judged test is the caller's).
pub fn meets_case(m: &MethodResult, case: &Case, use_: Use, targets: &Targets, resolution: &[StepResolution]) -> bool {
    let Some(st) = step_of(m, case) else { return false };
    let res = verdict::resolution_of(resolution, &case.load, case.step);
    use_.metrics().iter().filter(|k| k.applies(case.indent)).all(|&k| match k.value(st) {
        Some(v) => v.is_finite() && verdict::step_meets(v, targets.of(k), k.resolution(res)) && !st.uninformative.iter().any(|u| u == k.column()),
        None => k == Metric::Stiffness && st.field.is_some(),
    })
}

/// One configuration's curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Its family.
    pub family: String,
    /// `family/config`.
    pub label: String,
    /// The breakpoints `(tau s, cases met with their scene's p99.9 <= tau)`, by increasing
    /// `tau`, the count cumulative.
    pub breaks: Vec<(f64, usize)>,
    /// Its largest p99.9 over the scenes where it has one (infinite without any).
    pub largest_p999: f64,
}

impl Curve {
    /// The cases met at any cost, `#cases y_c(inf)`.
    pub fn met(&self) -> usize {
        self.breaks.last().map_or(0, |b| b.1)
    }

    /// The cases met within `tau` (s).
    pub fn met_within(&self, tau: f64) -> usize {
        self.breaks.iter().take_while(|b| b.0 <= tau).last().map_or(0, |b| b.1)
    }
}

/// The curve of the configuration `label` for `use_` over `cases`.
pub fn curve(result: &SuiteResult, label: &str, family: &str, use_: Use, cases: &[Case]) -> Curve {
    let targets = &result.settings.targets;
    let mut per_scene: Vec<(f64, usize)> = Vec::new();
    let mut largest = f64::NEG_INFINITY;
    for s in &result.scenes {
        let Some(m) = s.methods.iter().find(|m| m.label == label) else { continue };
        if let Some(t) = m.summary.p999_update {
            largest = largest.max(t);
        }
        let Some(t) = m.summary.p999_update.filter(|_| verdict::judged(m)) else { continue };
        let met = cases.iter().filter(|c| c.scene == s.scene && meets_case(m, c, use_, targets, &s.resolution)).count();
        if met > 0 {
            per_scene.push((t, met));
        }
    }
    per_scene.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut breaks: Vec<(f64, usize)> = Vec::new();
    let mut total = 0;
    for (t, n) in per_scene {
        total += n;
        match breaks.last_mut() {
            Some(last) if last.0 == t => last.1 = total,
            _ => breaks.push((t, total)),
        }
    }
    Curve { family: family.to_owned(), label: label.to_owned(), breaks, largest_p999: if largest.is_finite() { largest } else { f64::INFINITY } }
}

/// The data profile of one use.
#[derive(Debug, Clone, PartialEq)]
pub struct DataProfile {
    /// The use.
    pub use_: Use,
    /// Its p99.9 budget (s).
    pub budget: f64,
    /// The run's targets (the use's metrics only are judged).
    pub targets: Targets,
    /// The number of cases.
    pub cases: usize,
    /// One curve per family, its best configuration, in the run's order of families.
    pub curves: Vec<Curve>,
}

/// The data profile of `use_` over `result`: the run's targets and budget of the use, one curve
/// per family (see the module documentation).
pub fn profile(result: &SuiteResult, use_: Use) -> DataProfile {
    let all = cases(result, use_);
    // Every configuration, in the run's order, then any result not listed there.
    let mut labels: Vec<(String, String)> = Vec::new();
    let family_of = |label: &str| result.scenes.iter().flat_map(|s| s.methods.iter()).find(|m| m.label == label).map(|m| m.family.clone());
    for l in &result.methods {
        if let Some(f) = family_of(l) {
            labels.push((l.clone(), f));
        }
    }
    for m in result.scenes.iter().flat_map(|s| s.methods.iter()) {
        if !labels.iter().any(|(l, _)| l == &m.label) {
            labels.push((m.label.clone(), m.family.clone()));
        }
    }
    let mut best: Vec<Curve> = Vec::new();
    for (label, family) in &labels {
        let c = curve(result, label, family, use_, &all);
        match best.iter_mut().find(|b| &b.family == family) {
            None => best.push(c),
            Some(b) => {
                if c.met() > b.met() || (c.met() == b.met() && c.largest_p999 < b.largest_p999) {
                    *b = c;
                }
            }
        }
    }
    DataProfile { use_, budget: result.settings.budgets.of(use_), targets: result.settings.targets, cases: all.len(), curves: best }
}

/// `x` with up to three significant digits and no trailing zeros (`60`, `1`, `16.7`).
fn short(x: f64) -> String {
    let s = crate::units::number(x);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// The update rate of a budget of `seconds` per update: `1 kHz`, `60 Hz`.
pub fn rate_label(seconds: f64) -> String {
    let f = 1.0 / seconds;
    if f >= 1e3 {
        format!("{} kHz", short(f / 1e3))
    } else {
        format!("{} Hz", short(f))
    }
}

/// A budget as a time: `1 ms`, `16.7 ms`, `500 µs`.
pub fn time_label(seconds: f64) -> String {
    if seconds >= 1e-3 {
        format!("{} ms", short(seconds * 1e3))
    } else {
        format!("{} µs", short(seconds * 1e6))
    }
}

/// The use's metrics and targets as text: `force 7 %, stiffness 20 %`.
pub fn targets_text(use_: Use, targets: &Targets) -> String {
    use_.metrics().iter().map(|&m| format!("{} {} %", m.name(), short(100.0 * targets.of(m)))).collect::<Vec<_>>().join(", ")
}

const PROFILE_H: u32 = 480;
const PROFILE_PLOT_W: u32 = 600;
/// The y axis: the fraction 0..1, with a strip above 1 for the budget's label.
const Y_RANGE: (f64, f64) = (-0.03, 1.14);

impl DataProfile {
    /// The chart's x range in `log10` seconds: whole decades around the breakpoints and the
    /// budget (0.15 decade of margin), at least 1e-7 to 1e-1 s.
    pub fn x_range(&self) -> (f64, f64) {
        let values = self.curves.iter().flat_map(|c| c.breaks.iter().map(|b| b.0)).chain([self.budget]).filter(|v| *v > 0.0 && v.is_finite());
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v.log10()), b.max(v.log10())));
        let lo = if lo.is_finite() { (lo - 0.15).floor().min(-7.0) } else { -7.0 };
        let hi = if hi.is_finite() { (hi + 0.15).ceil().max(-1.0) } else { -1.0 };
        (lo, hi)
    }

    /// The caption of the chart on the page.
    pub fn caption(&self) -> String {
        let where_ = if self.use_ == Use::Hand { "the indentation steps of every scene" } else { "every load step of every scene" };
        format!(
            "Data profile of the {} use ({}; budget {} at p99.9, {}): per method family, the fraction of the {} cases ({where_}) that its best configuration meets, each metric below its target by more than the reference's resolution at the step, with its p99.9 update on that scene within the update budget tau on the x axis. Dashed: the use's budget.",
            self.use_.name(),
            targets_text(self.use_, &self.targets),
            rate_label(self.budget),
            time_label(self.budget),
            self.cases,
        )
    }

    /// The drawn points of `c` in `(log10 tau, fraction)`: from the left end at 0 through each
    /// breakpoint (a horizontal then a vertical segment) to the right end.
    fn path(&self, c: &Curve) -> Vec<(f64, f64)> {
        let (x0, x1) = self.x_range();
        let n = self.cases.max(1) as f64;
        let mut pts = vec![(x0, 0.0)];
        let mut y = 0.0;
        for &(t, met) in &c.breaks {
            let x = t.log10();
            pts.push((x, y));
            y = met as f64 / n;
            pts.push((x, y));
        }
        pts.push((x1, y));
        pts
    }

    fn legend(&self) -> Legend {
        let mut entries = vec![(Swatch::Line(chart_style::line("budget"), 2.0), format!("budget: {} ({})", rate_label(self.budget), time_label(self.budget)))];
        for c in &self.curves {
            entries.push((Swatch::Method(chart_style::style(&c.label), true), c.label.clone()));
        }
        Legend { entries }
    }
}

impl Figure for DataProfile {
    fn size(&self) -> (u32, u32) {
        (PROFILE_PLOT_W + self.legend().width(PROFILE_H as f64), PROFILE_H)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (plot, legend_area) = root.split_horizontally((PROFILE_PLOT_W as f64 * s) as u32);
        let (x0, x1) = self.x_range();
        let (y0, y1) = Y_RANGE;
        let title = format!("{}: fraction of the {} cases met", self.use_.name(), self.cases);
        let mut chart = ChartBuilder::on(&plot)
            .caption(&title, font(18.0, s))
            .margin((12.0 * s) as i32)
            .x_label_area_size((48.0 * s) as i32)
            .y_label_area_size((60.0 * s) as i32)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        let fraction = |v: &f64| if *v < -1e-9 || *v > 1.0 + 1e-9 { String::new() } else { format!("{v:.1}") };
        chart
            .configure_mesh()
            .x_desc("update budget τ: p99.9 update time (s)")
            .y_desc("fraction of cases met")
            .label_style(font(15.0, s))
            .axis_desc_style(font(16.0, s))
            .x_labels(decade_labels(x0, x1))
            .y_labels(7)
            .x_label_formatter(&|v: &f64| log_label(*v))
            .y_label_formatter(&fraction)
            .disable_mesh()
            .draw()?;
        minor_ticks(&mut chart, true, false, s)?;
        let grid = RGBColor(232, 232, 232).stroke_width(s.max(1.0) as u32);
        for y in [0.0, 1.0] {
            chart.draw_series(LineSeries::new(vec![(x0, y), (x1, y)], grid))?;
        }
        let b = self.budget.log10();
        let line = chart_style::line("budget");
        chart_axes::guide_line(&mut chart, vec![(b, y0), (b, 1.0)], &line, 2.0, s)?;
        let right = (b - x0) / (x1 - x0) < 0.7;
        let anchor = Pos::new(if right { HPos::Left } else { HPos::Right }, VPos::Center);
        let dx = if right { 0.04 } else { -0.04 } * (x1 - x0);
        chart.draw_series(std::iter::once(Text::new(format!("{} budget", rate_label(self.budget)), (b + dx, 1.075), font(13.0, s).color(&line.color).pos(anchor))))?;
        for c in &self.curves {
            let st = chart_style::style(&c.label);
            let path = self.path(c);
            chart.draw_series(LineSeries::new(path.clone(), st.color.stroke_width((2.0 * s) as u32)))?;
            // A marker where the curve reaches each breakpoint's height.
            for p in path.iter().skip(2).step_by(2).take(c.breaks.len()) {
                draw_marker(chart.plotting_area(), *p, st.marker, (5.0 * s) as i32, st.color)?;
            }
        }
        self.legend().draw(&legend_area, s)
    }

    fn data(&self) -> ChartData {
        let mut d = ChartData::new(&CSV_COLUMNS);
        let (x0, x1) = self.x_range();
        let n = self.cases;
        let fraction = |met: usize| num(Some(if n == 0 { 0.0 } else { met as f64 / n as f64 }));
        for c in &self.curves {
            let row = |tau: f64, met: usize| vec![self.use_.name().to_owned(), c.family.clone(), c.label.clone(), num(Some(tau)), fraction(met), met.to_string(), n.to_string()];
            d.push(row(10f64.powf(x0), 0));
            for &(t, met) in &c.breaks {
                d.push(row(t, met));
            }
            d.push(row(10f64.powf(x1), c.met()));
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{indent_load, method, resolution, scene, suite, StepSpec};

    /// Two scenes: `a` with an indentation of two steps and a force load, `b` with one
    /// indentation step. Targets: the defaults (force 7 %, stiffness 20 %, field 10 %, dent
    /// 15 %); every resolution 1 % (force 0.5 %, stiffness 2 %).
    fn small() -> SuiteResult {
        let good = StepSpec { rel_l2: 0.05, dent: 0.08, force: Some(0.02), stiffness: Some(0.05) };
        // The field at 9.5 %: below the 10 % target but not by more than the 1 % resolution.
        let at_target = StepSpec { rel_l2: 0.095, ..good };
        let a = |label: &str, p999: f64, spec: StepSpec, force_spec: StepSpec| method(label, p999, vec![indent_load("indent", &[spec, spec]), crate::testing::force_load("push", force_spec)]);
        let b = |label: &str, p999: f64, spec: StepSpec| method(label, p999, vec![indent_load("indent", &[spec])]);
        let scene_a = scene(
            "a",
            vec![
                a("fam/fast", 1e-5, good, good),
                a("fam/slow", 1e-2, good, good),
                a("other/near", 2e-4, at_target, at_target),
                a("other/far", 5e-4, StepSpec { force: Some(0.5), stiffness: Some(0.9), ..good }, good),
            ],
            resolution(&[("indent", 0, true), ("indent", 1, true), ("push", 0, false)]),
        );
        let scene_b = scene(
            "b",
            vec![b("fam/fast", 2e-3, good), b("fam/slow", 1e-2, good), b("other/near", 2e-4, good), b("other/far", 5e-4, good)],
            resolution(&[("indent", 0, true)]),
        );
        suite(vec![scene_a, scene_b])
    }

    #[test]
    fn the_cases_of_a_use_are_the_steps_where_one_of_its_metrics_applies() {
        let r = small();
        let hand = cases(&r, Use::Hand);
        assert_eq!(hand.len(), 3, "{hand:?}");
        assert!(hand.iter().all(|c| c.indent && c.load == "indent"));
        // The eye and both: the force step too.
        assert_eq!(cases(&r, Use::Eye).len(), 4);
        assert_eq!(cases(&r, Use::Both).len(), 4);
        assert!(cases(&r, Use::Both).iter().any(|c| !c.indent && c.load == "push"));
    }

    #[test]
    fn each_family_is_drawn_by_its_configuration_that_meets_the_most_cases() {
        let r = small();
        let p = profile(&r, Use::Hand);
        assert_eq!(p.cases, 3);
        let labels: Vec<&str> = p.curves.iter().map(|c| c.label.as_str()).collect();
        // fam: fast and slow meet all three; fast's largest p99.9 (2 ms) is below slow's (10 ms).
        // other: near meets the hand's force and stiffness everywhere (its field is not judged),
        // far misses the force on scene a.
        assert_eq!(labels, ["fam/fast", "other/near"]);
        let fast = &p.curves[0];
        assert_eq!(fast.breaks, vec![(1e-5, 2), (2e-3, 3)]);
        // Within the 1 ms budget, scene b's step is not met yet.
        assert_eq!(fast.met_within(1e-3), 2);
        assert_eq!(fast.met_within(1e-6), 0);
        assert_eq!(fast.met_within(f64::INFINITY), 3);
        // The eye: near's field is at its target within the resolution on scene a (not met),
        // so only scene b's step counts for it, and far (its field good everywhere) draws the
        // family; fam/fast meets all four.
        let eye = profile(&r, Use::Eye);
        let near = curve(&r, "other/near", "other", Use::Eye, &cases(&r, Use::Eye));
        assert_eq!(near.breaks, vec![(2e-4, 1)]);
        let labels: Vec<&str> = eye.curves.iter().map(|c| c.label.as_str()).collect();
        assert_eq!(labels, ["fam/fast", "other/far"]);
        assert_eq!((eye.curves[0].met(), eye.curves[1].met()), (4, 4));
    }

    #[test]
    fn a_step_is_met_only_below_the_target_minus_the_resolution_and_when_informative() {
        let r = small();
        let s = &r.scenes[0];
        let m = s.methods.iter().find(|m| m.label == "fam/fast").unwrap();
        let case = Case { scene: "a".into(), load: "indent".into(), step: 0, indent: true };
        let targets = Targets::default();
        assert!(meets_case(m, &case, Use::Hand, &targets, &s.resolution));
        // The force at exactly target - resolution (7 % - 0.5 %) is not below it.
        let mut edge = m.clone();
        edge.loads[0].steps[0].force_error = Some(0.065);
        assert!(!meets_case(&edge, &case, Use::Hand, &targets, &s.resolution));
        edge.loads[0].steps[0].force_error = Some(0.0649);
        assert!(meets_case(&edge, &case, Use::Hand, &targets, &s.resolution));
        // Without the resolution the same error meets the 7 % target.
        edge.loads[0].steps[0].force_error = Some(0.069);
        assert!(meets_case(&edge, &case, Use::Hand, &targets, &[]));
        assert!(!meets_case(&edge, &case, Use::Hand, &targets, &s.resolution));
        // Flagged no better than no motion on the stiffness: not met.
        let mut flagged = m.clone();
        flagged.loads[0].steps[0].uninformative = vec!["stiffness_error".into()];
        assert!(!meets_case(&flagged, &case, Use::Hand, &targets, &s.resolution));
        assert!(meets_case(&flagged, &case, Use::Eye, &targets, &s.resolution));
        // No stiffness where the field was evaluated: the stiffness does not apply there.
        let mut no_secant = m.clone();
        no_secant.loads[0].steps[0].stiffness_error = None;
        assert!(meets_case(&no_secant, &case, Use::Hand, &targets, &s.resolution));
        // No force figure: not met.
        no_secant.loads[0].steps[0].force_error = None;
        assert!(!meets_case(&no_secant, &case, Use::Hand, &targets, &s.resolution));
    }

    #[test]
    fn a_configuration_not_judged_meets_nothing() {
        let mut r = small();
        for s in &mut r.scenes {
            for m in s.methods.iter_mut().filter(|m| m.label == "fam/fast") {
                m.timing.as_mut().unwrap().failed = 1;
            }
        }
        let p = profile(&r, Use::Hand);
        // fam/slow now draws the family.
        assert_eq!(p.curves[0].label, "fam/slow");
        assert_eq!(p.curves[0].breaks, vec![(1e-2, 3)]);
        let c = curve(&r, "fam/fast", "fam", Use::Hand, &cases(&r, Use::Hand));
        assert_eq!(c.met(), 0);
        // Its largest p99.9 still counts for the tie between configurations.
        assert_eq!(c.largest_p999, 2e-3);
    }

    #[test]
    fn the_csv_has_each_breakpoint_between_the_curve_ends_and_the_axis_spans_the_data() {
        let r = small();
        let p = profile(&r, Use::Hand);
        let (x0, x1) = p.x_range();
        assert!(x0 <= -7.0 && x1 >= -1.0, "{x0} {x1}");
        // fam/fast's first break at 1e-5 and the budget are inside.
        assert!(x0 < -5.0 && x1 > -3.0);
        let d = p.data();
        assert_eq!(d.columns, CSV_COLUMNS);
        let fast: Vec<&Vec<String>> = d.rows.iter().filter(|r| r[2] == "fam/fast").collect();
        assert_eq!(fast.len(), 4, "{fast:?}");
        assert_eq!((fast[0][3].parse::<f64>().unwrap(), fast[0][4].as_str(), fast[0][5].as_str()), (10f64.powf(x0), "0", "0"));
        assert_eq!(fast[1][3..].to_vec(), ["0.00001", &(2.0f64 / 3.0).to_string(), "2", "3"]);
        assert_eq!(fast[2][3..].to_vec(), ["0.002", "1", "3", "3"]);
        assert_eq!((fast[3][4].as_str(), fast[3][5].as_str()), ("1", "3"));
        assert!(d.rows.iter().all(|r| r[0] == "hand" && r[6] == "3"));
        // A wider range when a drawn p99.9 is beyond 0.1 s.
        let mut slow = r.clone();
        for m in slow.scenes[1].methods.iter_mut().filter(|m| m.label == "other/near") {
            m.summary.p999_update = Some(0.5);
        }
        let q = profile(&slow, Use::Hand);
        assert_eq!(q.curves[1].breaks, vec![(2e-4, 2), (0.5, 3)]);
        assert_eq!(q.x_range().1, 0.0);
    }

    #[test]
    fn budget_labels_read_as_rates() {
        assert_eq!(rate_label(1e-3), "1 kHz");
        assert_eq!(rate_label(1.0 / 60.0), "60 Hz");
        assert_eq!(rate_label(5e-4), "2 kHz");
        assert_eq!(time_label(1.0 / 60.0), "16.7 ms");
        assert_eq!(time_label(1e-3), "1 ms");
        assert_eq!(targets_text(Use::Hand, &Targets::default()), "force 7 %, stiffness 20 %");
    }

    #[test]
    fn the_chart_is_written_with_its_budget_label() {
        let dir = std::env::temp_dir().join(format!("skelbench-profile-{}", std::process::id()));
        let p = profile(&small(), Use::Eye);
        crate::charts::render(&p, &dir, "profile_eye").unwrap();
        for ext in ["svg", "png", "pdf", "csv"] {
            assert!(dir.join(format!("profile_eye.{ext}")).is_file(), "profile_eye.{ext}");
        }
        let svg = std::fs::read_to_string(dir.join("profile_eye.svg")).unwrap();
        for want in ["60 Hz budget", "fam/fast", "other/far", "fraction of cases met"] {
            assert!(svg.contains(want), "{want} not in the SVG");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
