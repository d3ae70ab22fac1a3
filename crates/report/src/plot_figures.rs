//! The figures for a paper, each built from the CSV of a report's chart ([`FigureKind`]) and
//! drawn at a [`Preset`]'s print size by [`render`]: one colour per method family, one marker
//! per configuration; the subject (`frame/corrected`), each family's best configuration and
//! every outside entry drawn in colour and labelled beside the point or line end, the rest in
//! light grey (all in colour with a legend under [`Look::all`]); axes cut to the span of the
//! configurations singled out, a value beyond an axis marked at its edge by a small triangle
//! and its number; guide lines in colours no series uses.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use nalgebra::{Point3, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart_data::{flag, num, ChartData};
use crate::chart_style::{Line, Marker, Table};
use crate::plot_draw::{axes, plain, value, Anchor, Canvas, Frame, Labels, LogAxis, Preset, Res, Unit, LIGHT, OUTSIDE, OUTSIDE_MARKER, UNITS_PER_PT};

/// The benchmark's subject, always singled out.
pub const SUBJECT: &str = "frame/corrected";

/// What decides a figure's look beyond its data.
#[derive(Clone)]
pub struct Look<'a> {
    /// The style table.
    pub table: &'a Table,
    /// The labels of outside entries (methods run by another tool).
    pub outside: BTreeSet<String>,
    /// Methods chosen on the command line: only they are drawn, all singled out.
    pub chosen: Option<BTreeSet<String>>,
    /// Every configuration in colour, with a legend.
    pub all: bool,
    /// The print size.
    pub preset: Preset,
}

impl Look<'_> {
    fn keeps(&self, label: &str) -> bool {
        // A chart CSV names an outside entry with its mark (`report::OUTSIDE_MARK`); it is
        // chosen by its bare label.
        let bare = label.strip_suffix(crate::report::OUTSIDE_MARK).unwrap_or(label);
        self.chosen.as_ref().is_none_or(|c| c.contains(label) || c.contains(bare))
    }

    /// The guide line `name` (`target`, `no_model`, `budget_1khz`, `budget`) of the figures
    /// for a paper: the table's `paper_NAME` (in colours no family's series uses), else the
    /// compiled-in table's, else the table's `NAME`.
    pub fn line(&self, name: &str) -> Line {
        let paper = format!("paper_{name}");
        self.table.line_if_any(&paper).or_else(|| crate::chart_style::table().line_if_any(&paper)).unwrap_or_else(|| self.table.line(name))
    }

    /// The label drawn for `label`: `NAME (outside)` for an outside entry.
    pub fn name(&self, label: &str) -> String {
        if self.outside.contains(label) && !label.ends_with(crate::report::OUTSIDE_MARK) {
            format!("{label}{}", crate::report::OUTSIDE_MARK)
        } else {
            label.to_string()
        }
    }

    /// Colour and marker of `label`, singled out (`emph`) or not.
    fn style(&self, label: &str, emph: bool) -> (RGBColor, Marker) {
        if self.outside.contains(label) {
            return (OUTSIDE, OUTSIDE_MARKER);
        }
        let st = self.table.style(label);
        if emph || self.all {
            (st.color, st.marker)
        } else {
            (LIGHT, st.marker)
        }
    }

    /// The labels singled out among `scored` (label, score: lower is better): the chosen ones
    /// if any were chosen, else the subject, each family's best and every outside entry.
    fn singled_out(&self, scored: &[(String, f64)]) -> BTreeSet<String> {
        if self.chosen.is_some() {
            return scored.iter().map(|s| s.0.clone()).collect();
        }
        let mut best: BTreeMap<&str, (&str, f64)> = BTreeMap::new();
        for (l, v) in scored {
            if self.outside.contains(l) || !v.is_finite() {
                continue;
            }
            let fam = l.split('/').next().unwrap_or(l);
            if best.get(fam).is_none_or(|b| *v < b.1) {
                best.insert(fam, (l, *v));
            }
        }
        let mut out: BTreeSet<String> = best.values().map(|b| b.0.to_string()).collect();
        out.extend(scored.iter().filter(|s| s.0 == SUBJECT || self.outside.contains(&s.0)).map(|s| s.0.clone()));
        out
    }
}

/// Which chart of a report a CSV holds, by its stem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FigureKind {
    /// `pareto_*`: error against update cost.
    Pareto,
    /// `force_SCENE`: force against depth.
    Force,
    /// `profile_USE`: the data profiles.
    Profile,
    /// `budget_SCENE`: the error budget's bars.
    Budget,
    /// `map_SCENE`: the error map.
    Map,
}

impl FigureKind {
    /// The kind of the chart `stem`, `None` for a stem no figure is drawn from.
    pub fn of(stem: &str) -> Option<FigureKind> {
        [("pareto_", FigureKind::Pareto), ("force_", FigureKind::Force), ("profile_", FigureKind::Profile), ("budget_", FigureKind::Budget), ("map_", FigureKind::Map)]
            .into_iter()
            .find(|(p, _)| stem.starts_with(p))
            .map(|(_, k)| k)
    }
}

/// A figure drawn in points at a preset's size.
pub trait PaperFigure {
    /// Height (pt) at the look's preset (its width is the preset's).
    fn height(&self, look: &Look) -> f64;
    /// Draws on the canvas.
    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>, look: &Look) -> Res
    where
        DB::ErrorType: 'static;
    /// The drawn data: one row per drawn point or bar, with whether it is singled out and
    /// whether it lies beyond the axis (drawn at the edge).
    fn data(&self, look: &Look) -> ChartData;
}

fn col(d: &ChartData, name: &str) -> Result<usize, String> {
    d.columns.iter().position(|c| c == name).ok_or_else(|| format!("no column {name:?}"))
}

fn f(s: &str) -> Option<f64> {
    s.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

fn title_size(look: &Look) -> f64 {
    look.preset.text + 0.5
}

/// Draws a figure's title from `x` (the plot frame's left), moved left as far as the canvas's
/// edge where it would run off the right.
fn title<DB: DrawingBackend>(c: &Canvas<'_, DB>, look: &Look, x: f64, y: f64, text: &str) -> Res
where
    DB::ErrorType: 'static,
{
    let w = crate::plot_draw::text_width(text, title_size(look));
    let x = if x + w > look.preset.width - 2.0 { (look.preset.width - 2.0 - w).max(2.0) } else { x };
    c.text((x, y), text, title_size(look), BLACK, Anchor::Left)
}

/// The plot frame of a figure `w` x `h` pt with a title line.
fn frame(look: &Look, x: f64, y: f64, w: f64, h: f64) -> Frame {
    let t = look.preset.text;
    Frame { x0: x + 5.6 * t, y0: y + 2.0 * t, x1: x + w - 0.6 * t, y1: y + h - 3.4 * t }
}

/// Marks a value beyond an axis at the frame's edge: a triangle pointing out, the value beside.
#[allow(clippy::too_many_arguments)]
/// Returns whether the text (if any) found a place.
fn edge_mark<DB: DrawingBackend>(c: &Canvas<'_, DB>, fr: &Frame, labels: &mut Labels, at: (f64, f64), dir: (f64, f64), text: Option<&str>, color: RGBColor, look: &Look) -> Result<bool, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let r = 2.2;
    let at = (at.0.clamp(fr.x0 + r, fr.x1 - r), at.1.clamp(fr.y0 + r, fr.y1 - r));
    let at = (at.0 - dir.0 * r, at.1 - dir.1 * r);
    c.arrow(at, dir, r, color)?;
    labels.occupy(at, r);
    let Some(text) = text else { return Ok(true) };
    if let Some((p, a)) = labels.place(at, r, text, look.preset.small(), fr) {
        c.text(p, text, look.preset.small(), if color == LIGHT { RGBColor(0x77, 0x77, 0x77) } else { color }, a)?;
        return Ok(true);
    }
    Ok(false)
}

/// The height of the key of `labels` under a plot (the singled-out configurations whose name
/// found no place beside their point).
fn key_height(look: &Look, labels: &[String]) -> f64 {
    if labels.is_empty() {
        return 0.0;
    }
    let (cols, _) = legend_rows(look, labels);
    labels.len().div_ceil(cols) as f64 * 1.35 * look.preset.small() + 4.0
}

/// The key of `labels` under a plot: marker and name, as many columns as fit.
fn draw_key<DB: DrawingBackend>(c: &Canvas<'_, DB>, look: &Look, labels: &[String], y: f64) -> Res
where
    DB::ErrorType: 'static,
{
    let size = look.preset.small();
    let (cols, w) = legend_rows(look, labels);
    for (i, l) in labels.iter().enumerate() {
        let (x, yy) = (6.0 + (i % cols) as f64 * w, y + 2.0 + (i / cols) as f64 * 1.35 * size + 0.6 * size);
        let (colour, marker) = look.style(l, true);
        c.marker((x + 0.5 * size, yy), marker, 0.3 * size, colour)?;
        c.text((x + 1.4 * size, yy), &look.name(l), size, colour, Anchor::Left)?;
    }
    Ok(())
}

/// The legend of every drawn configuration under the plot ([`Look::all`]): rows of marker and
/// name, as many columns as fit.
fn legend_rows(look: &Look, labels: &[String]) -> (usize, f64) {
    let size = look.preset.small();
    let w = labels.iter().map(|l| crate::plot_draw::text_width(&look.name(l), size) + 3.0 * size).fold(0.0, f64::max).max(1.0);
    let cols = ((look.preset.width - 8.0) / w).floor().max(1.0) as usize;
    (cols, w)
}

/// The height of the legend under the plot: a key of every drawn configuration, under
/// [`Look::all`] only.
fn legend_height(look: &Look, labels: &[String]) -> f64 {
    if look.all { key_height(look, labels) } else { 0.0 }
}

fn draw_legend<DB: DrawingBackend>(c: &Canvas<'_, DB>, look: &Look, labels: &[String], y: f64) -> Res
where
    DB::ErrorType: 'static,
{
    if !look.all {
        return Ok(());
    }
    let size = look.preset.small();
    let (cols, w) = legend_rows(look, labels);
    for (i, l) in labels.iter().enumerate() {
        let (x, yy) = (6.0 + (i % cols) as f64 * w, y + 2.0 + (i / cols) as f64 * 1.35 * size + 0.6 * size);
        let (colour, marker) = look.style(l, true);
        c.marker((x + 0.5 * size, yy), marker, 0.3 * size, colour)?;
        c.text((x + 1.4 * size, yy), &look.name(l), size, BLACK, Anchor::Left)?;
    }
    Ok(())
}

/// One point of a [`ParetoFigure`].
#[derive(Debug, Clone)]
pub struct ParetoPt {
    label: String,
    cost: f64,
    error: f64,
    interval: Option<(f64, f64)>,
    front: bool,
}

/// Error (%) against update cost, log-log.
#[derive(Debug, Clone)]
pub struct ParetoFigure {
    title: String,
    x_title: String,
    y_title: String,
    unit: Unit,
    points: Vec<ParetoPt>,
    target: Option<f64>,
    no_model: Option<f64>,
    budget: Option<f64>,
}

impl ParetoFigure {
    /// From a `pareto_*.csv` (columns `series, method, update_s | update_cost, error_percent,
    /// drawn_at_floor, on_pareto_front, interval_lo, interval_hi`), the points `look` keeps.
    pub fn from_data(d: &ChartData, title: &str, y_title: &str, look: &Look) -> Result<ParetoFigure, String> {
        let (series, method, err) = (col(d, "series")?, col(d, "method")?, col(d, "error_percent")?);
        let (x, unit, x_title) = match col(d, "update_s") {
            Ok(x) => (x, Unit::Seconds, "p99.9 update time"),
            Err(_) => (col(d, "update_cost")?, Unit::Count, "counted flops per update"),
        };
        let (front, lo, hi) = (col(d, "on_pareto_front")?, col(d, "interval_lo")?, col(d, "interval_hi")?);
        let mut fig = ParetoFigure { title: title.into(), x_title: x_title.into(), y_title: y_title.into(), unit, points: Vec::new(), target: None, no_model: None, budget: None };
        for r in &d.rows {
            match r[series].as_str() {
                "target" => fig.target = f(&r[err]),
                "no model" => fig.no_model = f(&r[err]),
                "1 kHz budget" => fig.budget = f(&r[x]),
                "method" if look.keeps(&r[method]) => {
                    let (Some(cost), Some(error)) = (f(&r[x]), f(&r[err])) else { continue };
                    let interval = f(&r[lo]).zip(f(&r[hi]));
                    fig.points.push(ParetoPt { label: r[method].clone(), cost, error, interval, front: r[front] == "true" });
                }
                _ => {}
            }
        }
        Ok(fig)
    }

    fn emph(&self, look: &Look) -> BTreeSet<String> {
        look.singled_out(&self.points.iter().map(|p| (p.label.clone(), p.error)).collect::<Vec<_>>())
    }

    fn axes(&self, look: &Look) -> (LogAxis, LogAxis) {
        let emph = self.emph(look);
        let shown: Vec<&ParetoPt> = self.points.iter().filter(|p| look.all || emph.contains(&p.label)).collect();
        let x = LogAxis::around(shown.iter().map(|p| p.cost).chain(self.budget), 0.25, 1.0, self.unit);
        let top = shown.iter().map(|p| p.error).fold(0.0, f64::max);
        let no_model = self.no_model.filter(|z| top > 0.2 * z);
        let y = LogAxis::around(shown.iter().map(|p| p.error).chain(self.target).chain(no_model), 0.2, 1.0, Unit::Plain);
        (x, y)
    }

    fn labels(&self) -> Vec<String> {
        self.points.iter().map(|p| p.label.clone()).collect()
    }
}

impl ParetoFigure {
    /// The singled-out points whose name found no free place beside them (listed in a key
    /// under the plot), from a drawing on a scratch canvas.
    fn unplaced(&self, look: &Look) -> Vec<String> {
        let mut svg = String::new();
        let (w, h) = ((look.preset.width * UNITS_PER_PT) as u32, (look.preset.height * UNITS_PER_PT) as u32);
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        self.paint(&Canvas { root: &root, s: UNITS_PER_PT }, look).unwrap_or_default()
    }

    /// Draws the plot; returns the singled-out labels left without a name beside them.
    fn paint<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>, look: &Look) -> Result<Vec<String>, Box<dyn std::error::Error>>
    where
        DB::ErrorType: 'static,
    {
        let p = look.preset;
        let fr = frame(look, 0.0, 0.0, p.width, p.height);
        let (xa, ya) = self.axes(look);
        title(c, look, fr.x0, 0.9 * p.text, &self.title)?;
        axes(c, &fr, Some(&xa), Some(&ya), &self.x_title, &self.y_title, p.text)?;
        let px = |x: f64, y: f64| (fr.x(x, xa.lo, xa.hi), fr.y(y, ya.lo, ya.hi));
        let mut labels = Labels::default();
        if let Some(b) = self.budget.and_then(|b| xa.place(b)).and_then(Result::ok) {
            c.guide(&[px(b, ya.lo), px(b, ya.hi)], &look.line("budget_1khz"), 0.9)?;
            let x = px(b, ya.hi).0;
            let w = crate::plot_draw::text_width("1 kHz", p.small());
            let (at, anchor) = if x + 1.5 + w > fr.x1 - 1.0 { ((x - 1.5, fr.y0 + 0.8 * p.small()), Anchor::Right) } else { ((x + 1.5, fr.y0 + 0.8 * p.small()), Anchor::Left) };
            c.text(at, "1 kHz", p.small(), look.line("budget_1khz").color, anchor)?;
            let x0 = if anchor == Anchor::Right { at.0 - w } else { at.0 };
            labels.occupy_box([x0, fr.y0, x0 + w, fr.y0 + 1.6 * p.small()]);
        }
        let mut guides = Vec::new();
        for (v, name, text) in [(self.target, "target", "target"), (self.no_model, "no_model", "no model")] {
            if let Some(t) = v.and_then(|v| ya.place(v)).and_then(Result::ok) {
                c.guide(&[px(xa.lo, t), px(xa.hi, t)], &look.line(name), 0.9)?;
                guides.push((format!("{text} {} %", plain(10f64.powf(t))), px(xa.hi, t).1, look.line(name).color));
            }
        }
        let emph = self.emph(look);
        let mut order: Vec<&ParetoPt> = self.points.iter().collect();
        // Light ones first, so the singled-out ones are drawn over them, the subject last.
        order.sort_by_key(|q| (emph.contains(&q.label) || look.all, q.label == SUBJECT));
        let mut unplaced = Vec::new();
        for q in &order {
            let e = emph.contains(&q.label);
            let (colour, marker) = look.style(&q.label, e);
            let (Some(xp), Some(yp)) = (xa.place(q.cost), ya.place(q.error)) else { continue };
            match (xp, yp) {
                (Ok(x), Ok(y)) => {
                    if let Some((lo, hi)) = q.interval.filter(|_| e) {
                        let (a, b) = (lo.log10().clamp(xa.lo, xa.hi), hi.log10().clamp(xa.lo, xa.hi));
                        c.line(&[px(a, y), px(b, y)], colour, 0.5, &[])?;
                    }
                    let r = if e { 2.4 } else { 1.6 };
                    c.marker(px(x, y), marker, r, colour)?;
                    labels.occupy(px(x, y), r);
                    if q.front && e {
                        labels.occupy(px(x, y), r + 1.5);
                    }
                }
                (xp, yp) => {
                    let x = xp.unwrap_or(if xp == Err(-1) { xa.lo } else { xa.hi });
                    let y = yp.unwrap_or(if yp == Err(-1) { ya.lo } else { ya.hi });
                    let dir = match (xp, yp) {
                        (_, Err(d)) => (0.0, -(d as f64)),
                        (Err(d), _) => (d as f64, 0.0),
                        _ => (0.0, 0.0),
                    };
                    let v = if yp.is_err() { format!("{} %", plain(q.error)) } else { value(q.cost, self.unit) };
                    // A light point's value is left to the CSV; a singled-out one is named.
                    let text = e.then(|| format!("{}: {v}", look.name(&q.label)));
                    if !edge_mark(c, &fr, &mut labels, px(x, y), dir, text.as_deref(), colour, look)? {
                        unplaced.push(q.label.clone());
                    }
                }
            }
        }
        // Names beside the singled-out points, after every marker is placed: the subject
        // first, then from the lowest error up.
        let mut named: Vec<&ParetoPt> = self.points.iter().filter(|q| emph.contains(&q.label)).collect();
        named.sort_by(|a, b| (b.label == SUBJECT).cmp(&(a.label == SUBJECT)).then(a.error.total_cmp(&b.error)));
        for q in named {
            if let (Some(Ok(x)), Some(Ok(y))) = (xa.place(q.cost), ya.place(q.error)) {
                let (colour, _) = look.style(&q.label, true);
                let name = look.name(&q.label);
                match labels.place(px(x, y), 2.4, &name, p.text, &fr) {
                    Some((at, a)) => c.text(at, &name, p.text, colour, a)?,
                    None => unplaced.push(q.label.clone()),
                }
            }
        }
        // The guide lines' names, after every marker and name: above the line at its left
        // end, else at its right end, else below.
        for (label, y, colour) in guides {
            let (w, h) = (crate::plot_draw::text_width(&label, p.small()), 1.1 * p.small());
            let tries = [(fr.x0 + 1.5, y - 0.7 * p.small()), (fr.x1 - 1.5 - w, y - 0.7 * p.small()), (fr.x0 + 1.5, y + 0.7 * p.small()), (fr.x1 - 1.5 - w, y + 0.7 * p.small())];
            let fits = |&(x, yy): &(f64, f64)| labels.fits([x, yy - 0.5 * h, x + w, yy + 0.5 * h], &fr);
            let at = tries.iter().copied().find(fits).unwrap_or(tries[0]);
            c.text(at, &label, p.small(), colour, Anchor::Left)?;
            labels.occupy_box([at.0, at.1 - 0.5 * h, at.0 + w, at.1 + 0.5 * h]);
        }
        Ok(unplaced)
    }
}

impl PaperFigure for ParetoFigure {
    fn height(&self, look: &Look) -> f64 {
        let key = if look.all { 0.0 } else { key_height(look, &self.unplaced(look)) };
        look.preset.height + legend_height(look, &self.labels()) + key
    }

    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>, look: &Look) -> Res
    where
        DB::ErrorType: 'static,
    {
        let unplaced = self.paint(c, look)?;
        if look.all {
            draw_legend(c, look, &self.labels(), look.preset.height)
        } else {
            draw_key(c, look, &unplaced, look.preset.height)
        }
    }

    fn data(&self, look: &Look) -> ChartData {
        let emph = self.emph(look);
        let (xa, ya) = self.axes(look);
        let x_col = if self.unit == Unit::Seconds { "update_s" } else { "update_cost" };
        let mut d = ChartData::new(&["method", x_col, "error_percent", "singled_out", "beyond_axis", "interval_lo", "interval_hi"]);
        for q in &self.points {
            let beyond = !matches!((xa.place(q.cost), ya.place(q.error)), (Some(Ok(_)), Some(Ok(_))));
            d.push(vec![look.name(&q.label), num(Some(q.cost)), num(Some(q.error)), flag(emph.contains(&q.label)), flag(beyond), num(q.interval.map(|i| i.0)), num(q.interval.map(|i| i.1))]);
        }
        d
    }
}

/// Cuts the segment `a`-`b` to the box `[x0, x1] x [y0, y1]` (Liang-Barsky); `None` if it
/// lies outside.
fn clip(a: (f64, f64), b: (f64, f64), x: (f64, f64), y: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - x.0), (dx, x.1 - a.0), (-dy, a.1 - y.0), (dy, y.1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some(((a.0 + t0 * dx, a.1 + t0 * dy), (a.0 + t1 * dx, a.1 + t1 * dy)))
}

/// One load of a [`ForceFigure`]: the reference's and each method's `(depth mm, |F| N)`.
#[derive(Debug, Clone)]
pub struct ForceLoad {
    load: String,
    reference: Vec<(f64, f64)>,
    methods: Vec<(String, Vec<(f64, f64)>)>,
}

/// Force against depth per indent load, log-log, one panel per load (stacked at `column`).
#[derive(Debug, Clone)]
pub struct ForceFigure {
    title: String,
    loads: Vec<ForceLoad>,
}

/// The reference's series name in a force chart's CSV.
const REFERENCE: &str = "reference (FEM)";

/// `v` at `d` on the log-log polyline `pts` (sorted by depth), `None` outside it.
fn loglog_at(pts: &[(f64, f64)], d: f64) -> Option<f64> {
    pts.windows(2).find(|w| w[0].0 <= d && d <= w[1].0 && w[0].1 > 0.0 && w[1].1 > 0.0).map(|w| {
        if w[1].0 == w[0].0 {
            return w[0].1;
        }
        let t = (d.ln() - w[0].0.ln()) / (w[1].0.ln() - w[0].0.ln());
        (w[0].1.ln() + t * (w[1].1.ln() - w[0].1.ln())).exp()
    })
}

impl ForceFigure {
    /// From a `force_SCENE.csv` (columns `load, series, depth_mm, force_N, drawn_at_floor`).
    pub fn from_data(d: &ChartData, title: &str, look: &Look) -> Result<ForceFigure, String> {
        let (load, series, depth, force) = (col(d, "load")?, col(d, "series")?, col(d, "depth_mm")?, col(d, "force_N")?);
        let mut loads: Vec<ForceLoad> = Vec::new();
        for r in &d.rows {
            let (Some(dm), Some(fv)) = (f(&r[depth]), f(&r[force])) else { continue };
            if !loads.iter().any(|l| l.load == r[load]) {
                loads.push(ForceLoad { load: r[load].clone(), reference: Vec::new(), methods: Vec::new() });
            }
            let l = loads.iter_mut().find(|l| l.load == r[load]).expect("pushed");
            if r[series] == REFERENCE {
                l.reference.push((dm, fv));
            } else if look.keeps(&r[series]) {
                match l.methods.iter_mut().find(|m| m.0 == r[series]) {
                    Some(m) => m.1.push((dm, fv)),
                    None => l.methods.push((r[series].clone(), vec![(dm, fv)])),
                }
            }
        }
        for l in &mut loads {
            for m in &mut l.methods {
                m.1.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
        }
        Ok(ForceFigure { title: title.into(), loads })
    }

    /// Mean |log(F_M / F_R)| over the reference's depths a method's sweep covers.
    fn scores(&self) -> Vec<(String, f64)> {
        let mut by: BTreeMap<String, Vec<f64>> = BTreeMap::new();
        for l in &self.loads {
            for (m, pts) in &l.methods {
                let e = by.entry(m.clone()).or_default();
                for &(d, fr) in &l.reference {
                    if let Some(fm) = loglog_at(pts, d) {
                        e.push((fm / fr).ln().abs());
                    }
                }
            }
        }
        by.into_iter().map(|(m, v)| (m, if v.is_empty() { f64::INFINITY } else { v.iter().sum::<f64>() / v.len() as f64 })).collect()
    }

    fn stacked(&self, look: &Look) -> bool {
        look.preset.width / self.loads.len().max(1) as f64 <= 200.0
    }

    fn panel_size(&self, look: &Look) -> (f64, f64) {
        let n = self.loads.len().max(1) as f64;
        if self.stacked(look) {
            (look.preset.width, look.preset.height * 0.8)
        } else {
            (look.preset.width / n, look.preset.height)
        }
    }

    fn axes(&self, l: &ForceLoad, look: &Look) -> (LogAxis, LogAxis) {
        let emph = look.singled_out(&self.scores());
        let x = LogAxis::around(l.reference.iter().map(|p| p.0), 0.08, 0.5, Unit::Plain);
        let (d0, d1) = (10f64.powf(x.lo), 10f64.powf(x.hi));
        // The informative range: the methods drawn within a factor 3 of the reference's
        // forces; a line beyond is cut at the edge, one wholly beyond marked there.
        let (r0, r1) = l.reference.iter().map(|p| p.1).filter(|f| *f > 0.0).fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(f), b.max(f)));
        let shown = l.methods.iter().filter(|m| look.all || emph.contains(&m.0)).flat_map(|m| m.1.iter().filter(|p| p.0 >= d0 && p.0 <= d1).map(|p| p.1)).filter(|f| *f >= r0 / 3.0 && *f <= 3.0 * r1);
        let y = LogAxis::around(l.reference.iter().map(|p| p.1).chain(shown), 0.12, 0.5, Unit::Plain);
        (x, y)
    }

    fn labels(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for l in &self.loads {
            for m in &l.methods {
                if !out.contains(&m.0) {
                    out.push(m.0.clone());
                }
            }
        }
        out
    }
}

impl PaperFigure for ForceFigure {
    fn height(&self, look: &Look) -> f64 {
        let (_, h) = self.panel_size(look);
        let rows = if self.stacked(look) { self.loads.len().max(1) as f64 } else { 1.0 };
        rows * h + legend_height(look, &self.labels())
    }

    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>, look: &Look) -> Res
    where
        DB::ErrorType: 'static,
    {
        let p = look.preset;
        let emph = look.singled_out(&self.scores());
        let (w, h) = self.panel_size(look);
        for (i, l) in self.loads.iter().enumerate() {
            let (ox, oy) = if self.stacked(look) { (0.0, i as f64 * h) } else { (i as f64 * w, 0.0) };
            let fr = frame(look, ox, oy, w, h);
            let (xa, ya) = self.axes(l, look);
            let heading = if i == 0 { format!("{}: {}", self.title, l.load) } else { l.load.clone() };
            title(c, look, fr.x0, oy + 0.9 * p.text, &heading)?;
            axes(c, &fr, Some(&xa), Some(&ya), "indentation depth (mm)", "|force| (N)", p.text)?;
            let px = |x: f64, y: f64| (fr.x(x, xa.lo, xa.hi), fr.y(y, ya.lo, ya.hi));
            let mut labels = Labels::default();
            let mut order: Vec<&(String, Vec<(f64, f64)>)> = l.methods.iter().collect();
            order.sort_by_key(|m| emph.contains(&m.0) || look.all);
            let mut ends = Vec::new();
            for (m, pts) in order {
                let e = emph.contains(m);
                let (colour, marker) = look.style(m, e);
                let logs: Vec<(f64, f64)> = pts.iter().filter(|q| q.0 > 0.0 && q.1 > 0.0).map(|q| (q.0.log10(), q.1.log10())).collect();
                let mut last_in = None;
                let mut along = Vec::new();
                for s in logs.windows(2) {
                    if let Some((a, b)) = clip(s[0], s[1], (xa.lo, xa.hi), (ya.lo, ya.hi)) {
                        c.line(&[px(a.0, a.1), px(b.0, b.1)], colour, if e { 1.0 } else { 0.5 }, &[])?;
                        last_in = Some(b);
                        for k in 1..4 {
                            let t = k as f64 / 4.0;
                            along.push(px(a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                        }
                    }
                }
                match last_in {
                    Some(b) if e => {
                        along.reverse();
                        ends.push((m.clone(), px(b.0, b.1), colour, marker, along))
                    }
                    Some(_) => {}
                    None => {
                        // The whole sweep beyond the axis: marked at the edge at the deepest
                        // depth the axis shows, with its force there.
                        let inside: Vec<&(f64, f64)> = pts.iter().filter(|q| q.0 > 0.0 && xa.place(q.0).is_some_and(|r| r.is_ok())).collect();
                        if let Some(q) = inside.last() {
                            let dir = if q.1 > 0.0 && q.1.log10() > ya.hi { -1.0 } else { 1.0 };
                            let y = if dir < 0.0 { ya.hi } else { ya.lo };
                            let text = e.then(|| format!("{}: {} N", look.name(m), plain(q.1)));
                            edge_mark(c, &fr, &mut labels, px(q.0.log10(), y), (0.0, dir), text.as_deref(), colour, look)?;
                        }
                    }
                }
            }
            for &(d, fv) in &l.reference {
                if let (Some(Ok(x)), Some(Ok(y))) = (xa.place(d), ya.place(fv)) {
                    c.marker(px(x, y), Marker::Circle, 2.0, BLACK)?;
                    labels.occupy(px(x, y), 2.0);
                }
            }
            if let Some(&(d, fv)) = l.reference.first() {
                if let (Some(Ok(x)), Some(Ok(y))) = (xa.place(d), ya.place(fv)) {
                    if let Some((at, a)) = labels.place(px(x, y), 2.0, "FEM reference", p.text, &fr) {
                        c.text(at, "FEM reference", p.text, BLACK, a)?;
                    }
                }
            }
            for (_, at, colour, marker, _) in &ends {
                c.marker(*at, *marker, 2.0, *colour)?;
                labels.occupy(*at, 2.0);
            }
            // Each name at its line's end, else at the first free place along the line from
            // the end back.
            for (m, at, colour, _, along) in ends {
                let name = look.name(&m);
                if let Some((t, a)) = std::iter::once(at).chain(along).find_map(|q| labels.place(q, 2.0, &name, p.text, &fr)) {
                    c.text(t, &name, p.text, colour, a)?;
                }
            }
        }
        let legend_y = self.height(look) - legend_height(look, &self.labels());
        draw_legend(c, look, &self.labels(), legend_y)
    }

    fn data(&self, look: &Look) -> ChartData {
        let emph = look.singled_out(&self.scores());
        let mut d = ChartData::new(&["load", "series", "depth_mm", "force_N", "singled_out", "beyond_axis"]);
        for l in &self.loads {
            let (xa, ya) = self.axes(l, look);
            let beyond = |q: &(f64, f64)| !matches!((xa.place(q.0), ya.place(q.1)), (Some(Ok(_)), Some(Ok(_))));
            for q in &l.reference {
                d.push(vec![l.load.clone(), REFERENCE.into(), num(Some(q.0)), num(Some(q.1)), flag(true), flag(beyond(q))]);
            }
            for (m, pts) in &l.methods {
                for q in pts {
                    d.push(vec![l.load.clone(), look.name(m), num(Some(q.0)), num(Some(q.1)), flag(emph.contains(m)), flag(beyond(q))]);
                }
            }
        }
        d
    }
}

/// A data profile: the fraction of cases met against the update budget, one step curve per
/// method (the best of each family).
#[derive(Debug, Clone)]
pub struct ProfileFigure {
    title: String,
    curves: Vec<(String, Vec<(f64, f64)>)>,
    /// The use's update budget (s), drawn as a vertical guide line.
    budget: Option<f64>,
}

impl ProfileFigure {
    /// From a `profile_USE.csv` ([`crate::profile::CSV_COLUMNS`]).
    pub fn from_data(d: &ChartData, title: &str, budget: Option<f64>, look: &Look) -> Result<ProfileFigure, String> {
        let (method, tau, frac) = (col(d, "method")?, col(d, "tau_s")?, col(d, "fraction")?);
        let mut curves: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for r in d.rows.iter().filter(|r| look.keeps(&r[method])) {
            let (Some(t), Some(v)) = (f(&r[tau]), f(&r[frac])) else { continue };
            match curves.iter_mut().find(|c| c.0 == r[method]) {
                Some(c) => c.1.push((t, v)),
                None => curves.push((r[method].clone(), vec![(t, v)])),
            }
        }
        Ok(ProfileFigure { title: title.into(), curves, budget })
    }
}

impl ProfileFigure {
    /// The curves that meet no case at any budget: listed in a key under the plot.
    fn flat(&self) -> Vec<String> {
        self.curves.iter().filter(|c| c.1.iter().all(|q| q.1 <= 0.0)).map(|c| c.0.clone()).collect()
    }

    /// The budget axis: from half a decade below the first rise of any curve to half a decade
    /// above its last (and the use's budget), the flat ends left out.
    fn axis(&self) -> LogAxis {
        let mut rises = Vec::new();
        for (_, pts) in &self.curves {
            for w in pts.windows(2) {
                if w[1].1 != w[0].1 {
                    rises.push(w[1].0);
                }
            }
        }
        if rises.is_empty() {
            rises.extend(self.curves.iter().flat_map(|c| c.1.iter().map(|q| q.0)));
        }
        LogAxis::around(rises.into_iter().chain(self.budget), 0.5, 1.5, Unit::Seconds)
    }
}

impl PaperFigure for ProfileFigure {
    fn height(&self, look: &Look) -> f64 {
        let flat = self.flat();
        look.preset.height + if flat.is_empty() { 0.0 } else { 1.35 * look.preset.small() + key_height(look, &flat) }
    }

    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>, look: &Look) -> Res
    where
        DB::ErrorType: 'static,
    {
        let p = look.preset;
        let fr = frame(look, 0.0, 0.0, p.width, p.height);
        let xa = self.axis();
        title(c, look, fr.x0, 0.9 * p.text, &self.title)?;
        axes(c, &fr, Some(&xa), None, "update budget (p99.9)", "fraction of cases met", p.text)?;
        let px = |x: f64, y: f64| (fr.x(x, xa.lo, xa.hi), fr.y(y, 0.0, 1.05));
        for (k, label) in [(0.0, "0"), (0.5, "0.5"), (1.0, "1")] {
            let (_, y) = px(xa.lo, k);
            c.line(&[(fr.x0, y), (fr.x0 + 3.0, y)], BLACK, 0.6, &[])?;
            c.text((fr.x0 - 2.0, y), label, p.text, BLACK, Anchor::Right)?;
        }
        if let Some(b) = self.budget.and_then(|b| xa.place(b)).and_then(Result::ok) {
            let line = look.line("budget");
            c.guide(&[px(b, 0.0), px(b, 1.05)], &line, 0.9)?;
            let text = format!("budget {}", crate::plot_draw::time(10f64.powf(b)));
            let x = px(b, 1.05).0;
            if x + 1.5 + crate::plot_draw::text_width(&text, p.small()) > fr.x1 - 1.0 {
                c.text((x - 1.5, px(b, 0.5).1), &text, p.small(), line.color, Anchor::Right)?;
            } else {
                c.text((x + 1.5, px(b, 0.5).1), &text, p.small(), line.color, Anchor::Left)?;
            }
        }
        let flat = self.flat();
        let mut ends = Vec::new();
        for (m, pts) in &self.curves {
            let (colour, marker) = look.style(m, true);
            let mut path = Vec::new();
            for (i, q) in pts.iter().enumerate() {
                let x = q.0.log10().clamp(xa.lo, xa.hi);
                if i > 0 {
                    path.push(px(x, pts[i - 1].1));
                }
                path.push(px(x, q.1));
            }
            c.line(&path, colour, 1.0, &[])?;
            for q in pts.iter().skip(1).take(pts.len().saturating_sub(2)) {
                if xa.place(q.0).is_some_and(|r| r.is_ok()) {
                    c.marker(px(q.0.log10(), q.1), marker, 1.6, colour)?;
                }
            }
            if let (Some(&last), false) = (path.last(), flat.contains(m)) {
                ends.push((m, last, colour));
            }
        }
        // Names above the right ends of the curves that meet a case, moved apart where they
        // meet, inside the frame.
        ends.sort_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
        let step = 1.15 * p.small();
        let mut y_prev = f64::INFINITY;
        for (m, at, colour) in ends.into_iter().rev() {
            let y = (at.1 - 0.7 * p.small()).max(fr.y0 + 0.7 * p.small());
            let y = if y > y_prev - step { y_prev - step } else { y };
            let y = y.max(fr.y0 + 0.7 * p.small());
            y_prev = y;
            c.text((fr.x1 - 1.5, y), &look.name(m), p.small(), colour, Anchor::Right)?;
        }
        if !flat.is_empty() {
            c.text((6.0, p.height + 0.6 * p.small()), "meet no case at any budget:", p.small(), BLACK, Anchor::Left)?;
            draw_key(c, look, &flat, p.height + 1.35 * p.small())?;
        }
        Ok(())
    }

    fn data(&self, look: &Look) -> ChartData {
        let mut d = ChartData::new(&["method", "tau_s", "fraction"]);
        for (m, pts) in &self.curves {
            for q in pts {
                d.push(vec![look.name(m), num(Some(q.0)), num(Some(q.1))]);
            }
        }
        d
    }
}

/// The error budget's parts per load step as grouped bars (log axis, percent), each part in
/// its own fill: the model in the subject's colour, the others grey or hatched.
#[derive(Debug, Clone)]
pub struct BudgetFigure {
    title: String,
    parts: Vec<String>,
    groups: Vec<(String, Vec<Option<f64>>)>,
    no_model: Option<f64>,
}

impl BudgetFigure {
    /// From a `budget_SCENE.csv` (columns `group, part, error_percent, drawn_at_floor`; the
    /// row of no group is the no-model line).
    pub fn from_data(d: &ChartData, title: &str) -> Result<BudgetFigure, String> {
        let (group, part, err) = (col(d, "group")?, col(d, "part")?, col(d, "error_percent")?);
        let mut fig = BudgetFigure { title: title.into(), parts: Vec::new(), groups: Vec::new(), no_model: None };
        for r in &d.rows {
            if r[group].is_empty() {
                fig.no_model = f(&r[err]);
                continue;
            }
            if !fig.parts.contains(&r[part]) {
                fig.parts.push(r[part].clone());
            }
            if fig.groups.last().is_none_or(|g| g.0 != r[group]) {
                fig.groups.push((r[group].clone(), Vec::new()));
            }
            let j = fig.parts.iter().position(|p| *p == r[part]).expect("pushed");
            let g = &mut fig.groups.last_mut().expect("pushed").1;
            g.resize(g.len().max(j + 1), None);
            g[j] = f(&r[err]);
        }
        let n = fig.parts.len();
        for g in &mut fig.groups {
            g.1.resize(n, None);
        }
        Ok(fig)
    }

    /// Whether the groups' names take two staggered rows (one row has room for every other).
    fn staggered(&self, look: &Look) -> bool {
        let p = look.preset;
        let fr = frame(look, 0.0, 0.0, p.width, p.height);
        let gw = (fr.x1 - fr.x0) / self.groups.len().max(1) as f64;
        let every = ((text_w(&self.groups, p.small()) / gw).ceil() as usize).max(1);
        every == 2
    }

    /// The extra height a second row of group names takes.
    fn stagger_room(&self, look: &Look) -> f64 {
        if self.staggered(look) { 1.15 * look.preset.small() } else { 0.0 }
    }

    fn axis(&self) -> LogAxis {
        LogAxis::around(self.groups.iter().flat_map(|g| g.1.iter().flatten().copied()).chain(self.no_model), 0.15, 1.0, Unit::Plain)
    }
}

/// The fills of a budget's parts: (fill colour, hatching: none, rising, falling, both).
fn budget_fill(table: &Table, j: usize) -> (RGBColor, u8) {
    match j {
        0 => (table.style(SUBJECT).color, 0),
        1 => (RGBColor(0xCC, 0xCC, 0xCC), 0),
        2 => (WHITE, 1),
        3 => (WHITE, 2),
        4 => (RGBColor(0x66, 0x66, 0x66), 0),
        _ => (WHITE, 3),
    }
}

impl PaperFigure for BudgetFigure {
    fn height(&self, look: &Look) -> f64 {
        let p = look.preset;
        let rows = self.parts.len().div_ceil(if p.width < 400.0 { 2 } else { 3 }) as f64;
        p.height - 1.6 * p.text + self.stagger_room(look) + rows * 1.35 * p.small() + 4.0
    }

    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>, look: &Look) -> Res
    where
        DB::ErrorType: 'static,
    {
        let p = look.preset;
        let fr = frame(look, 0.0, 0.0, p.width, p.height);
        let ya = self.axis();
        title(c, look, fr.x0, 0.9 * p.text, &self.title)?;
        axes(c, &fr, None, Some(&ya), "", "error (%)", p.text)?;
        let n = self.groups.len().max(1) as f64;
        let gw = (fr.x1 - fr.x0) / n;
        let bw = 0.8 * gw / self.parts.len().max(1) as f64;
        let y_of = |v: f64| fr.y(v.log10().clamp(ya.lo, ya.hi), ya.lo, ya.hi);
        if let Some(z) = self.no_model {
            c.guide(&[(fr.x0, y_of(z)), (fr.x1, y_of(z))], &look.line("no_model"), 0.9)?;
        }
        let ticks_every = ((text_w(&self.groups, p.small()) / gw).ceil() as usize).max(1);
        let stagger = self.staggered(look);
        for (g, (name, vals)) in self.groups.iter().enumerate() {
            let gx = fr.x0 + g as f64 * gw + 0.1 * gw;
            for (j, v) in vals.iter().enumerate() {
                let Some(v) = v else { continue };
                let (x0, x1) = (gx + j as f64 * bw, gx + (j as f64 + 1.0) * bw);
                let top = y_of(*v);
                let (fill, hatch) = budget_fill(look.table, j);
                c.rect((x0, top), (x1, fr.y1), fill, true, 0.0)?;
                if hatch & 1 != 0 {
                    c.hatch((x0, top), (x1, fr.y1), 2.5, true, BLACK)?;
                }
                if hatch & 2 != 0 {
                    c.hatch((x0, top), (x1, fr.y1), 2.5, false, BLACK)?;
                }
                c.rect((x0, top), (x1, fr.y1), BLACK, false, 0.4)?;
                if v.log10() > ya.hi {
                    c.arrow(((x0 + x1) * 0.5, fr.y0 + 2.0), (0.0, -1.0), 2.0, BLACK)?;
                }
            }
            // Every group named: on two staggered rows where one row has no room.
            if stagger || g % ticks_every == 0 {
                let row = if stagger { (g % 2) as f64 } else { 0.0 };
                c.text((fr.x0 + (g as f64 + 0.5) * gw, fr.y1 + 2.0 + row * 1.15 * p.small()), name, p.small(), BLACK, Anchor::Top)?;
            }
        }
        // The key of the parts, under the plot.
        let per_row = if p.width < 400.0 { 2 } else { 3 };
        let kw = (p.width - 8.0) / per_row as f64;
        for (j, part) in self.parts.iter().enumerate() {
            let (x, y) = (6.0 + (j % per_row) as f64 * kw, p.height - 1.6 * p.text + self.stagger_room(look) + (j / per_row) as f64 * 1.35 * p.small());
            let (fill, hatch) = budget_fill(look.table, j);
            let (a, b) = ((x, y), (x + 1.6 * p.small(), y + p.small()));
            c.rect(a, b, fill, true, 0.0)?;
            if hatch & 1 != 0 {
                c.hatch(a, b, 2.5, true, BLACK)?;
            }
            if hatch & 2 != 0 {
                c.hatch(a, b, 2.5, false, BLACK)?;
            }
            c.rect(a, b, BLACK, false, 0.4)?;
            c.text((x + 2.0 * p.small(), y + 0.5 * p.small()), part, p.small(), BLACK, Anchor::Left)?;
        }
        Ok(())
    }

    fn data(&self, _look: &Look) -> ChartData {
        let ya = self.axis();
        let mut d = ChartData::new(&["group", "part", "error_percent", "beyond_axis"]);
        for (g, vals) in &self.groups {
            for (j, v) in vals.iter().enumerate() {
                if let Some(v) = v {
                    d.push(vec![g.clone(), self.parts[j].clone(), num(Some(*v)), flag(v.log10() > ya.hi)]);
                }
            }
        }
        d
    }
}

fn text_w(groups: &[(String, Vec<Option<f64>>)], size: f64) -> f64 {
    groups.iter().map(|g| crate::plot_draw::text_width(&g.0, size)).fold(0.0, f64::max) + 4.0
}

/// The error map of one load case: the render mesh seen from the front-left-above, one panel
/// per chosen method coloured by its per-triangle error (percent of the reference's peak) on
/// one colour bar, and the reference's |u_R| in greys.
#[derive(Debug, Clone)]
pub struct MapFigure {
    title: String,
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[usize; 3]>,
    /// `(name, per-triangle value %, None where not drawn)`; the first is the reference.
    panels: Vec<(String, Vec<Option<f64>>)>,
    /// The panels that set the colour bar: the methods better than predicting no motion on
    /// the scene (mean relative L2 below 100 %), as the report's map.
    informative: BTreeSet<String>,
}

impl MapFigure {
    /// From a `map_SCENE.csv` (column `triangle`, then one `NAME (% of peak)` column per
    /// panel, the first the reference) and the scene's render mesh: the reference, the
    /// subject and the best configuration of the two families whose best scores lowest on
    /// `score` (the scene's mean relative L2 field error per method), or the chosen methods.
    pub fn from_data(d: &ChartData, title: &str, vertices: Vec<Point3<f64>>, triangles: Vec<[usize; 3]>, score: &BTreeMap<String, f64>, look: &Look) -> Result<MapFigure, String> {
        let tri = col(d, "triangle")?;
        let names: Vec<(usize, String)> = d.columns.iter().enumerate().filter_map(|(i, c)| c.strip_suffix(" (% of peak)").map(|n| (i, n.to_string()))).collect();
        let Some((ref_col, ref_name)) = names.first().cloned() else { return Err("no panel columns".into()) };
        let methods: Vec<&(usize, String)> = names.iter().skip(1).filter(|(_, n)| look.keeps(n)).collect();
        let chosen: Vec<&(usize, String)> = if look.chosen.is_some() || look.all {
            methods
        } else {
            let scored: Vec<(String, f64)> = methods.iter().map(|(_, n)| (n.clone(), score.get(n).copied().unwrap_or(f64::INFINITY))).collect();
            let mut fams: Vec<(String, f64)> = scored.iter().filter(|s| s.0 != SUBJECT && !look.outside.contains(&s.0) && s.1.is_finite()).cloned().collect();
            fams.sort_by(|a, b| a.1.total_cmp(&b.1));
            let mut keep: Vec<String> = scored.iter().filter(|s| s.0 == SUBJECT).map(|s| s.0.clone()).collect();
            let mut seen = BTreeSet::new();
            for (n, _) in fams {
                let fam = n.split('/').next().unwrap_or(&n).to_string();
                if seen.len() < 2 && seen.insert(fam) {
                    keep.push(n);
                }
            }
            keep.extend(scored.iter().filter(|s| look.outside.contains(&s.0)).map(|s| s.0.clone()));
            methods.into_iter().filter(|(_, n)| keep.contains(n)).collect()
        };
        let n = triangles.len();
        let mut panels = vec![(ref_name, vec![None; n])];
        panels.extend(chosen.iter().map(|(_, name)| (name.clone(), vec![None; n])));
        let cols: Vec<usize> = std::iter::once(ref_col).chain(chosen.iter().map(|(i, _)| *i)).collect();
        for r in &d.rows {
            let Ok(t) = r[tri].parse::<usize>() else { continue };
            if t >= n {
                return Err(format!("triangle {t} beyond the render mesh's {n}"));
            }
            for (k, &c) in cols.iter().enumerate() {
                panels[k].1[t] = f(&r[c]);
            }
        }
        let informative = score.iter().filter(|(_, v)| **v < 1.0).map(|(k, _)| k.clone()).collect();
        Ok(MapFigure { title: title.into(), vertices, triangles, panels, informative })
    }

    /// The panels' names, the reference first.
    pub fn panel_names(&self) -> Vec<String> {
        self.panels.iter().map(|p| p.0.clone()).collect()
    }

    fn grid(&self, look: &Look) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = if look.preset.width < 400.0 { 2 } else { 4 }.min(n);
        (n.div_ceil(cols), cols)
    }

    /// The colour bar's top (%): the 98th percentile of the triangle values of the methods
    /// better than no model (of every method if none is), rounded up to 1, 2 or 5 times a
    /// power of ten, at most 100 %; larger values take the top colour.
    fn top(&self) -> f64 {
        let any = self.panels.iter().skip(1).any(|p| self.informative.contains(&p.0));
        let mut v: Vec<f64> = self.panels.iter().skip(1).filter(|p| !any || self.informative.contains(&p.0)).flat_map(|p| p.1.iter().flatten().copied()).collect();
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            return 100.0;
        }
        crate::chart_axes::ceil_125(skelbench_metrics::quantile_sorted(&v, 0.98).max(1.0)).min(100.0)
    }

    fn framing(&self) -> (f64, f64, f64, f64) {
        let (_, right, up) = crate::charts::view_axes();
        let mut b = (f64::INFINITY, -f64::INFINITY, f64::INFINITY, -f64::INFINITY);
        for p in &self.vertices {
            let (a, c) = (p.coords.dot(&right), p.coords.dot(&up));
            b = (b.0.min(a), b.1.max(a), b.2.min(c), b.3.max(c));
        }
        b
    }

    fn panel_h(&self, look: &Look) -> f64 {
        let (_, cols) = self.grid(look);
        let w = look.preset.width / cols as f64;
        let (a0, a1, b0, b1) = self.framing();
        w * 0.92 * (b1 - b0) / (a1 - a0).max(1e-12) + 1.6 * look.preset.text
    }
}

impl PaperFigure for MapFigure {
    fn height(&self, look: &Look) -> f64 {
        let (rows, _) = self.grid(look);
        1.8 * look.preset.text + rows as f64 * self.panel_h(look) + 5.4 * look.preset.text
    }

    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>, look: &Look) -> Res
    where
        DB::ErrorType: 'static,
    {
        let p = look.preset;
        let (_, cols) = self.grid(look);
        let (view, right, up) = crate::charts::view_axes();
        let light = Vector3::new(-0.3, -0.5, 0.8).normalize();
        let (a0, a1, b0, b1) = self.framing();
        let pw = p.width / cols as f64;
        let ph = self.panel_h(look);
        let top = self.top();
        c.text((4.0, 0.9 * p.text), &self.title, title_size(look), BLACK, Anchor::Left)?;
        // The visible faces back to front, with their shading.
        let mut faces: Vec<(f64, usize, f64)> = Vec::new();
        for (t, tri) in self.triangles.iter().enumerate() {
            let [a, b, cc] = tri.map(|i| self.vertices[i]);
            let nrm = (b - a).cross(&(cc - a));
            let nn = nrm.norm();
            if nn == 0.0 || nrm.dot(&view) <= 0.0 {
                continue;
            }
            faces.push(((a.coords + b.coords + cc.coords).dot(&view) / 3.0, t, 0.6 + 0.4 * (nrm.dot(&light) / nn).max(0.0)));
        }
        faces.sort_by(|x, y| x.0.total_cmp(&y.0));
        let ref_top = self.panels[0].1.iter().flatten().copied().fold(0.0, f64::max).max(1e-12);
        for (k, (name, vals)) in self.panels.iter().enumerate() {
            let (ox, oy) = ((k % cols) as f64 * pw, 1.8 * p.text + (k / cols) as f64 * ph);
            let scale = (0.92 * pw / (a1 - a0)).min((ph - 1.6 * p.text) / (b1 - b0));
            let (mx, my) = (ox + 0.5 * (pw - scale * (a1 - a0)), oy + 1.6 * p.text);
            for &(_, t, shade) in &faces {
                let base = if let Some(v) = vals[t] {
                    if k == 0 {
                        let g = 235.0 - 175.0 * (v / ref_top).clamp(0.0, 1.0);
                        RGBColor(g as u8, g as u8, g as u8)
                    } else {
                        crate::charts::viridis((v / top).min(1.0))
                    }
                } else {
                    // Hidden in that panel's deformed view (the chart's CSV has no value).
                    RGBColor(0xD0, 0xD0, 0xD0)
                };
                let colour = RGBColor((base.0 as f64 * shade) as u8, (base.1 as f64 * shade) as u8, (base.2 as f64 * shade) as u8);
                let pts: Vec<(f64, f64)> = self.triangles[t].iter().map(|&i| {
                    let q = self.vertices[i].coords;
                    (mx + scale * (q.dot(&right) - a0), my + scale * (b1 - q.dot(&up)))
                }).collect();
                c.polygon(&pts, colour)?;
            }
            let label = if k == 0 { "reference |u_R| (greys)".to_string() } else { look.name(name) };
            c.text((ox + 0.5 * pw, oy + 0.2 * p.text), &label, p.small(), BLACK, Anchor::Top)?;
        }
        // The colour bar of the methods' error.
        let (rows, _) = self.grid(look);
        let y0 = 1.8 * p.text + rows as f64 * ph + 0.6 * p.text;
        let (x0, x1) = (0.1 * p.width, 0.9 * p.width);
        let bh = 0.9 * p.text;
        let steps = 100;
        for s in 0..steps {
            let (xa, xb) = (x0 + (x1 - x0) * s as f64 / steps as f64, x0 + (x1 - x0) * (s + 1) as f64 / steps as f64 + 0.3);
            c.rect((xa, y0), (xb, y0 + bh), crate::charts::viridis((s as f64 + 0.5) / steps as f64), true, 0.0)?;
        }
        c.rect((x0, y0), (x1, y0 + bh), BLACK, false, 0.5)?;
        for k in 0..=4 {
            let v = top * k as f64 / 4.0;
            let x = x0 + (x1 - x0) * k as f64 / 4.0;
            c.line(&[(x, y0 + bh), (x, y0 + bh + 2.0)], BLACK, 0.5, &[])?;
            let t = if k == 4 { format!("≥{}", plain(v)) } else { plain(v) };
            c.text((x, y0 + bh + 2.5), &t, p.small(), BLACK, Anchor::Top)?;
        }
        c.text((0.5 * (x0 + x1), y0 + bh + 3.0 + 1.3 * p.small()), "|u_M − u_R| (% of the reference's peak |u_R|)", p.small(), BLACK, Anchor::Top)?;
        Ok(())
    }

    fn data(&self, look: &Look) -> ChartData {
        let mut columns = vec!["triangle".to_string()];
        columns.extend(self.panels.iter().map(|p| format!("{} (% of peak)", look.name(&p.0))));
        let cols: Vec<&str> = columns.iter().map(String::as_str).collect();
        let mut d = ChartData::new(&cols);
        for t in 0..self.triangles.len() {
            if self.panels.iter().all(|p| p.1[t].is_none()) {
                continue;
            }
            let mut row = vec![t.to_string()];
            row.extend(self.panels.iter().map(|p| p.1[t].map_or(String::new(), crate::chart_data::sig4)));
            d.push(row);
        }
        d
    }
}

/// Writes `DIR/STEM.svg` (declaring its print size in pt), `STEM.pdf` (the same size in pt),
/// `STEM.csv` (the drawn data) and, with `png`, `STEM.png` at [`UNITS_PER_PT`] pixels per point.
pub fn render<F: PaperFigure>(fig: &F, look: &Look, dir: &Path, stem: &str, png: bool) -> Res {
    crate::charts::register_font();
    let (w_pt, h_pt) = (look.preset.width, fig.height(look).ceil());
    let (w, h) = ((w_pt * UNITS_PER_PT).round() as u32, (h_pt * UNITS_PER_PT).round() as u32);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        fig.draw(&Canvas { root: &root, s: UNITS_PER_PT }, look)?;
        root.present()?;
    }
    // The PDF at 1 pt per unit of the declared width; the SVG file declares its size in pt.
    let head = format!("<svg width=\"{w}\" height=\"{h}\"");
    let for_pdf = svg.replacen(&head, &format!("<svg width=\"{w_pt}\" height=\"{h_pt}\""), 1);
    let printed = svg.replacen(&head, &format!("<svg width=\"{w_pt}pt\" height=\"{h_pt}pt\""), 1);
    std::fs::create_dir_all(dir)?;
    skelbench_scene::files::write_atomic(&dir.join(format!("{stem}.svg")), printed.as_bytes())?;
    let pdf = crate::charts::svg_to_pdf(&for_pdf).map_err(|e| format!("{stem}.pdf: {e}"))?;
    skelbench_scene::files::write_atomic(&dir.join(format!("{stem}.pdf")), &pdf)?;
    skelbench_scene::files::write_atomic(&dir.join(format!("{stem}.csv")), &fig.data(look).to_csv())?;
    if png {
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE)?;
            fig.draw(&Canvas { root: &root, s: UNITS_PER_PT }, look)?;
            root.present()?;
        }
        skelbench_scene::files::write_atomic(&dir.join(format!("{stem}.png")), &crate::charts::png_bytes(&buf, w, h)?)?;
    }
    Ok(())
}

/// The `Shift` area type, for callers naming the canvas's backend.
pub type Area<DB> = DrawingArea<DB, Shift>;

#[cfg(test)]
mod tests {
    use super::*;

    fn look(table: &Table) -> Look<'_> {
        Look { table, outside: BTreeSet::new(), chosen: None, all: false, preset: Preset::named("column").unwrap() }
    }

    #[test]
    fn the_subject_and_each_familys_best_are_singled_out() {
        let t = crate::chart_style::table();
        let l = look(t);
        let s = l.singled_out(&[("frame/paper".into(), 0.5), ("frame/corrected".into(), 0.9), ("frame/legacy".into(), 0.3), ("green/p1-h7mm".into(), 0.1), ("green/p1-h5mm".into(), 0.2)]);
        let s: Vec<&str> = s.iter().map(String::as_str).collect();
        assert_eq!(s, ["frame/corrected", "frame/legacy", "green/p1-h7mm"]);
    }

    #[test]
    fn paper_guide_lines_use_no_series_colour() {
        let t = crate::chart_style::table();
        let l = look(t);
        // Every colour a method can be drawn in: each listed configuration (the families of
        // methods, not the reference studies' or the budget's parts), an unlisted one of each
        // family (its hue), the fallback hues, the outside entries' purple.
        let mut series: Vec<(String, RGBColor)> = t.labels().into_iter().filter(|s| !s.starts_with("reference/") && !s.starts_with("budget/")).map(|s| (s.clone(), t.style(&s).color)).collect();
        for fam in ["frame", "frame-cal", "green", "halfspace", "mass-spring", "zero", "subtract", "anyfamily"] {
            series.push((format!("{fam}/unlisted"), t.style(&format!("{fam}/unlisted")).color));
        }
        series.push(("outside".into(), OUTSIDE));
        for name in ["target", "no_model", "budget_1khz", "budget"] {
            let line = l.line(name);
            assert!(t.line_if_any(&format!("paper_{name}")).is_some(), "the style table has paper_{name}");
            for (label, c) in &series {
                assert_ne!(line.color, *c, "paper_{name} has the colour of {label}");
            }
            println!("paper_{name}: {} differs from the {} series colours", crate::chart_style::hex(line.color), series.len());
        }
    }

    #[test]
    fn clip_cuts_segments_to_the_box() {
        let c = clip((-1.0, 0.5), (2.0, 0.5), (0.0, 1.0), (0.0, 1.0)).unwrap();
        assert_eq!(c, ((0.0, 0.5), (1.0, 0.5)));
        assert!(clip((-1.0, 2.0), (2.0, 2.0), (0.0, 1.0), (0.0, 1.0)).is_none());
    }

    #[test]
    fn outside_entries_and_unknown_families_get_a_style() {
        let t = crate::chart_style::table();
        let mut l = look(t);
        l.outside.insert("tool/x".into());
        assert_eq!(l.style("tool/x", true), (OUTSIDE, OUTSIDE_MARKER));
        assert_eq!(l.name("tool/x"), "tool/x (outside)");
        let (c, _) = l.style("nosuchfamily/cfg", true);
        assert_ne!(c, OUTSIDE);
    }
}
