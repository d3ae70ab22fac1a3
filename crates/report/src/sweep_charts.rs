//! The charts of a sweep report, on the [`Figure`] machinery of [`crate::charts`] and the rules
//! of [`crate::chart_axes`]:
//! - [`SweepCurves`]: errors (and cost) against the swept parameter, one line per method, failed
//!   points as crosses, the failure threshold and the parameter's marks as dashed lines;
//!   Poisson's ratio is drawn against `0.5 - ν` on a log axis ([`XAxis::HalfMinus`]), so the
//!   locking at 0.49-0.499 spreads over two decades;
//! - [`SweepMap`]: one panel per method over the top face, each contact point a cell coloured by
//!   the error on a shared logarithmic scale with 1-2-5 limits, failed points crossed out,
//!   saturated cells outlined, holes outlined.
//!
//! Logarithmic axes are drawn as linear axes over `log10` of the values, labelled `10^k` at the
//! decades.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart_axes::{self, decade_labels, draw_marker, log_label, minor_ticks, on_log, Legend, Swatch};
use crate::chart_data::{flag, num, ChartData};
use crate::chart_style::{self, Line, Marker};
use crate::charts::{font, viridis, Figure};

type Res = Result<(), Box<dyn std::error::Error>>;

/// One method's points: `(parameter, value if any, failed)`.
pub struct CurveSeries {
    /// `family/config`.
    pub label: String,
    /// The points in parameter order.
    pub points: Vec<(f64, Option<f64>, bool)>,
}

/// One panel of [`SweepCurves`].
pub struct CurvePanel {
    /// The quantity.
    pub y_label: String,
    /// Logarithmic y.
    pub log_y: bool,
    /// Per method.
    pub series: Vec<CurveSeries>,
    /// A horizontal guide line, its legend text and its style (the one chart style's
    /// `no_model` for the failure threshold at 100 % and the zero force, `budget_1khz` for 1 ms).
    pub hline: Option<(f64, String, Line)>,
    /// A grey dotted curve and its legend text (the reference's own error estimate).
    pub floor: Option<(Vec<(f64, f64)>, String)>,
}

/// How the swept parameter is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum XAxis {
    /// Linear in the parameter.
    Linear,
    /// `log10` of the parameter.
    Log,
    /// `-log10(0.5 - x)`, labelled as `0.5 - x` (decreasing to the right, so the parameter
    /// grows to the right): Poisson's ratio near the incompressible limit.
    HalfMinus,
}

impl XAxis {
    /// The axis of a sweep's `parameter`: Poisson's ratio (`nu`) against `0.5 - nu`, else as
    /// its manifest's `log_x` says.
    pub fn for_parameter(parameter: &str, log_x: bool) -> XAxis {
        match (parameter, log_x) {
            ("nu", _) => XAxis::HalfMinus,
            (_, true) => XAxis::Log,
            _ => XAxis::Linear,
        }
    }

    /// The drawn coordinate of the parameter `v`, if it has one.
    pub fn of(self, v: f64) -> Option<f64> {
        match self {
            XAxis::Linear => v.is_finite().then_some(v),
            XAxis::Log => (v > 0.0 && v.is_finite()).then(|| v.log10()),
            XAxis::HalfMinus => (0.5 - v > 0.0 && v.is_finite()).then(|| -(0.5 - v).log10()),
        }
    }

    fn is_log(self) -> bool {
        self != XAxis::Linear
    }

    fn label(self, v: f64) -> String {
        match self {
            XAxis::Linear => linear_label(v),
            XAxis::Log => log_label(v),
            XAxis::HalfMinus => log_label(-v),
        }
    }

    fn title(self, parameter: &str) -> String {
        match self {
            XAxis::HalfMinus => format!("0.5 - {parameter} (log; {parameter} = 0.4, 0.49, 0.499 at 10⁻¹, 10⁻², 10⁻³)"),
            _ => parameter.to_owned(),
        }
    }
}

/// Errors against the swept parameter.
pub struct SweepCurves {
    /// Caption.
    pub title: String,
    /// The parameter with its unit.
    pub x_label: String,
    /// How the parameter is drawn.
    pub x_axis: XAxis,
    /// Vertical dashed lines `(value, text)`.
    pub marks: Vec<(f64, String)>,
    /// Panels, side by side.
    pub panels: Vec<CurvePanel>,
    /// Every method label (the legend's order).
    pub labels: Vec<String>,
}

fn linear_range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = vals.fold((f64::INFINITY, -f64::INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.06 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
    (lo - pad, hi + pad)
}

fn linear_label(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && (a < 1e-3 || a >= 1e5) {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}

fn draw_cross<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(area: &DrawingArea<DB, CT>, at: CT::From, size: i32, color: RGBColor, width: u32) -> Res
where
    DB::ErrorType: 'static,
    CT::From: Clone,
{
    let style = color.stroke_width(width);
    area.draw(&(EmptyElement::at(at.clone()) + PathElement::new(vec![(-size, -size), (size, size)], style)))?;
    area.draw(&(EmptyElement::at(at) + PathElement::new(vec![(-size, size), (size, -size)], style)))?;
    Ok(())
}

/// The failure crosses' colour.
const FAILED: RGBColor = RGBColor(230, 0, 0);
const CURVES_H: u32 = 460;
const CURVES_PANEL_W: u32 = 440;

/// A drawn point of a [`SweepCurves`] panel.
struct CurveRow<'a> {
    panel: usize,
    label: &'a str,
    parameter: f64,
    value: Option<f64>,
    failed: bool,
    /// As drawn (`y` clamped to the panel; a failure without a value at the top edge).
    at: (f64, f64),
    at_floor: bool,
}

impl SweepCurves {
    fn x_range(&self) -> (f64, f64) {
        let xs = self.panels.iter().flat_map(|p| p.series.iter().flat_map(|c| c.points.iter().map(|q| q.0)));
        // Padded by 6 % of the span (of the log span when logarithmic), not widened to decades.
        linear_range(xs.filter_map(|x| self.x_axis.of(x)))
    }

    fn y_range(panel: &CurvePanel) -> (f64, f64) {
        let ys = panel
            .series
            .iter()
            .flat_map(|c| c.points.iter().filter_map(|q| q.1))
            .chain(panel.hline.as_ref().map(|h| h.0))
            .chain(panel.floor.iter().flat_map(|f| f.0.iter().map(|q| q.1)));
        if panel.log_y {
            chart_axes::decade_range(ys)
        } else {
            linear_range(ys.filter(|v| v.is_finite()))
        }
    }

    fn rows(&self) -> Vec<CurveRow<'_>> {
        let mut out = Vec::new();
        for (k, panel) in self.panels.iter().enumerate() {
            let (y0, y1) = Self::y_range(panel);
            for series in &panel.series {
                for &(x, y, failed) in &series.points {
                    let Some(px) = self.x_axis.of(x) else { continue };
                    let placed = if panel.log_y { on_log(y, y0) } else { y.filter(|v| v.is_finite()).map(|v| (v, false)) };
                    let at = match (placed, failed) {
                        (Some((py, _)), _) => (px, py.clamp(y0, y1)),
                        (None, true) => (px, y1),
                        (None, false) => continue,
                    };
                    out.push(CurveRow { panel: k, label: &series.label, parameter: x, value: y, failed, at, at_floor: placed.is_some_and(|p| p.1) });
                }
            }
        }
        out
    }

    fn legend(&self) -> Legend {
        let mut entries = Vec::new();
        let mut seen: Vec<&String> = Vec::new();
        for p in &self.panels {
            if let Some((_, t, line)) = &p.hline {
                if !seen.contains(&t) {
                    entries.push((Swatch::Line(line.clone(), 1.5), t.clone()));
                    seen.push(t);
                }
            }
            if let Some((_, t)) = &p.floor {
                if !seen.contains(&t) {
                    entries.push((Swatch::Line(Line { color: RGBColor(110, 110, 110), dash: vec![2, 3] }, 1.5), t.clone()));
                    seen.push(t);
                }
            }
        }
        entries.push((Swatch::Failed, "failed at that point".into()));
        let rows = self.rows();
        if rows.iter().any(|r| r.at_floor) {
            entries.push((Swatch::Floor, "zero (drawn at the axis floor)".into()));
        }
        for label in &self.labels {
            entries.push((Swatch::Method(chart_style::style(label), true), label.clone()));
        }
        Legend { entries }
    }
}

impl Figure for SweepCurves {
    fn size(&self) -> (u32, u32) {
        (CURVES_PANEL_W * self.panels.len().max(1) as u32 + self.legend().width(CURVES_H as f64 - 30.0), CURVES_H)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (areas, legend_area) = crate::charts::panels_and_legend(root, &self.title, CURVES_PANEL_W, self.panels.len(), s)?;
        let (x0, x1) = self.x_range();
        let ax = self.x_axis;
        let r = (5.0 * s) as i32;
        let rows = self.rows();
        let x_title = ax.title(&self.x_label);
        for (k, (panel, area)) in self.panels.iter().zip(&areas).enumerate() {
            let (y0, y1) = Self::y_range(panel);
            let mut chart = ChartBuilder::on(area)
                .margin((10.0 * s) as i32)
                .x_label_area_size((44.0 * s) as i32)
                .y_label_area_size((64.0 * s) as i32)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            let ly = panel.log_y;
            let fx = |x: &f64| ax.label(*x);
            let fy = |y: &f64| if ly { log_label(*y) } else { linear_label(*y) };
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(x_title.as_str()).y_desc(&panel.y_label).label_style(font(14.0, s)).axis_desc_style(font(14.0, s)).x_label_formatter(&fx).y_label_formatter(&fy).disable_mesh();
            if ax.is_log() {
                mesh.x_labels(decade_labels(x0, x1));
            }
            if ly {
                mesh.y_labels(decade_labels(y0, y1));
            }
            mesh.draw()?;
            minor_ticks(&mut chart, ax == XAxis::Log, ly, s)?;
            if ax == XAxis::HalfMinus {
                half_minus_ticks(&mut chart, x0, x1, s)?;
            }
            if ax == XAxis::Log {
                chart_axes::between_decades(root, &chart, x0, x1, s)?;
            }
            let grey = RGBColor(110, 110, 110);
            for (v, text) in &self.marks {
                if let Some(v) = ax.of(*v) {
                    chart.draw_series(DashedLineSeries::new(vec![(v, y0), (v, y1)], (6.0 * s) as u32, (4.0 * s) as u32, grey.stroke_width(s as u32)))?;
                    chart.draw_series(std::iter::once(Text::new(format!(" {text}"), (v, y0 + 0.06 * (y1 - y0)), font(11.0, s))))?;
                }
            }
            let ty = |v: f64| if ly { (v > 0.0 && v.is_finite()).then(|| v.log10()) } else { v.is_finite().then_some(v) };
            if let Some((v, _, line)) = &panel.hline {
                if let Some(v) = ty(*v) {
                    chart_axes::guide_line(&mut chart, vec![(x0, v), (x1, v)], line, 1.5, s)?;
                }
            }
            if let Some((pts, _)) = &panel.floor {
                let data: Vec<(f64, f64)> = pts.iter().filter_map(|&(x, y)| Some((ax.of(x)?, ty(y)?))).collect();
                chart.draw_series(DashedLineSeries::new(data, (2.0 * s) as u32, (3.0 * s) as u32, grey.stroke_width((1.5 * s) as u32)))?;
            }
            for series in &panel.series {
                let st = chart_style::style(&series.label);
                let mine: Vec<&CurveRow> = rows.iter().filter(|r| r.panel == k && r.label == series.label).collect();
                // Lines join consecutive drawn points that did not fail and are not at the floor.
                let mut run: Vec<(f64, f64)> = Vec::new();
                let mut runs = Vec::new();
                for p in &mine {
                    if p.failed || p.at_floor {
                        runs.push(std::mem::take(&mut run));
                    } else {
                        run.push(p.at);
                    }
                }
                runs.push(run);
                for run in runs.into_iter().filter(|r| r.len() > 1) {
                    chart.draw_series(LineSeries::new(run, st.color.stroke_width((1.5 * s) as u32)))?;
                }
                let plot = chart.plotting_area();
                for p in &mine {
                    if p.failed {
                        draw_cross(plot, p.at, (5.0 * s) as i32, st.color, (2.0 * s) as u32)?;
                    } else {
                        draw_marker(plot, p.at, if p.at_floor { Marker::TriangleDown } else { st.marker }, r, st.color)?;
                    }
                }
            }
        }
        self.legend().draw(&legend_area, s)
    }

    fn data(&self) -> ChartData {
        let x = format!("{} (parameter)", self.x_label);
        let mut d = ChartData::new(&["quantity", "series", &x, "value", "failed", "drawn_at_floor"]);
        for (k, panel) in self.panels.iter().enumerate() {
            let (x0, x1) = self.x_range();
            let back = |v: f64| match self.x_axis {
                XAxis::Linear => v,
                XAxis::Log => 10f64.powf(v),
                XAxis::HalfMinus => 0.5 - 10f64.powf(-v),
            };
            if let Some((v, t, _)) = &panel.hline {
                for e in [x0, x1] {
                    d.push(vec![panel.y_label.clone(), t.clone(), num(Some(back(e))), num(Some(*v)), flag(false), flag(false)]);
                }
            }
            if let Some((pts, t)) = &panel.floor {
                for &(px, py) in pts {
                    d.push(vec![panel.y_label.clone(), t.clone(), num(Some(px)), num(Some(py)), flag(false), flag(false)]);
                }
            }
            for r in self.rows().into_iter().filter(|r| r.panel == k) {
                d.push(vec![panel.y_label.clone(), r.label.into(), num(Some(r.parameter)), num(r.value), flag(r.failed), flag(r.at_floor)]);
            }
        }
        for (v, t) in &self.marks {
            d.push(vec!["mark".into(), t.clone(), num(Some(*v)), String::new(), flag(false), flag(false)]);
        }
        d
    }
}

/// Minor ticks of a `0.5 - x` axis (drawn as `-log10(0.5 - x)`): 2..9 times each decade.
fn half_minus_ticks<DB: DrawingBackend>(chart: &mut chart_axes::Chart2d<'_, DB>, x0: f64, x1: f64, s: f64) -> Res
where
    DB::ErrorType: 'static,
{
    let yr = chart.y_range();
    let area = chart.plotting_area();
    let (_, py) = area.get_pixel_range();
    let len = 5.0 * s / (py.end - py.start).max(1) as f64 * (yr.end - yr.start);
    let grey = RGBColor(90, 90, 90).stroke_width(s.max(1.0) as u32);
    let grid = RGBColor(232, 232, 232).stroke_width(s.max(1.0) as u32);
    for k in (x0.floor() as i32 - 1)..=(x1.ceil() as i32 + 1) {
        for m in 1..10 {
            // 0.5 - x = m 10^-k.
            let t = k as f64 - (m as f64).log10();
            if t < x0 || t > x1 {
                continue;
            }
            if m == 1 {
                area.draw(&PathElement::new(vec![(t, yr.start), (t, yr.end)], grid))?;
            } else {
                area.draw(&PathElement::new(vec![(t, yr.start), (t, yr.start + len)], grey))?;
            }
        }
    }
    Ok(())
}

/// One cell of a [`SweepMap`] panel: a contact point (m) and its value.
#[derive(Debug, Clone, Copy)]
pub struct Cell {
    /// Contact point x (m).
    pub x: f64,
    /// Contact point y (m).
    pub y: f64,
    /// The value (fraction), if any.
    pub value: Option<f64>,
    /// Whether the method failed there.
    pub failed: bool,
}

/// One method's map.
pub struct MapPanel {
    /// `family/config`.
    pub title: String,
    /// Its cells.
    pub cells: Vec<Cell>,
}

/// A value over the top face, one panel per method. The colour scale is logarithmic from the
/// 1-2-5 value at or below the smallest value to the one at or above the largest, at most
/// 100 % (what predicting no motion scores): a larger value takes the top colour, its cell is
/// outlined, and the bar's top reads `≥ 100 %`.
pub struct SweepMap {
    /// Caption.
    pub title: String,
    /// What the colour shows.
    pub quantity: String,
    /// The face's x and y extent drawn (m): `[x0, x1, y0, y1]`.
    pub extent: [f64; 4],
    /// The holes' x ranges (m), drawn as dashed outlines over the whole y extent (the holes run
    /// along y).
    pub holes: Vec<(f64, f64)>,
    /// Panels.
    pub panels: Vec<MapPanel>,
}

const MAP_COLS: usize = 3;
/// The top of a sweep map's colour scale at most (fraction): predicting no motion.
pub const MAP_CAP: f64 = 1.0;

impl SweepMap {
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = n.min(MAP_COLS);
        (n.div_ceil(cols), cols)
    }

    /// The shared colour range (fractions), 1-2-5 values.
    pub fn scale(&self) -> (f64, f64) {
        let vals = self.panels.iter().flat_map(|p| p.cells.iter().filter_map(|c| c.value)).filter(|v| *v > 0.0 && v.is_finite());
        let (lo, hi) = vals.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        if !lo.is_finite() {
            return (1e-3, 1.0);
        }
        let top = chart_axes::ceil_125(hi).min(MAP_CAP);
        let bottom = chart_axes::floor_125(lo.min(top));
        (bottom, if top > bottom * 1.000001 { top } else { bottom * 10.0 })
    }

    fn saturated(&self, v: Option<f64>) -> bool {
        v.is_some_and(|v| v > self.scale().1 * (1.0 + 1e-9))
    }
}

/// Cell bounds of sorted distinct coordinates: midpoints between neighbours, the outer ones
/// clamped to `[lo, hi]`.
fn bounds(coords: &[f64], lo: f64, hi: f64) -> Vec<(f64, f64)> {
    (0..coords.len())
        .map(|i| {
            let a = if i == 0 { lo } else { 0.5 * (coords[i - 1] + coords[i]) };
            let b = if i + 1 == coords.len() { hi } else { 0.5 * (coords[i] + coords[i + 1]) };
            (a, b)
        })
        .collect()
}

fn distinct(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    v
}

impl Figure for SweepMap {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (380 * cols as u32, 260 * rows as u32 + 120)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (rows, cols) = self.grid();
        let titled = root.margin((10.0 * s) as u32, 0, 0, 0).titled(&self.title, font(18.0, s))?;
        let (_, h) = titled.dim_in_pixel();
        let bar_h = (74.0 * s) as u32;
        let (grid, bar) = titled.split_vertically(h - bar_h);
        let areas = grid.split_evenly((rows, cols));
        let (lo, hi) = self.scale();
        let (c0, c1) = (lo.log10(), hi.log10());
        let t_of = |v: f64| ((v.log10() - c0) / (c1 - c0)).clamp(0.0, 1.0);
        let [ex0, ex1, ey0, ey1] = self.extent;
        let mm = |v: f64| 1e3 * v;
        let mut any_saturated = false;
        for (panel, area) in self.panels.iter().zip(&areas) {
            let xs = distinct(panel.cells.iter().map(|c| c.x).collect());
            let ys = distinct(panel.cells.iter().map(|c| c.y).collect());
            let bx = bounds(&xs, ex0, ex1);
            let by = bounds(&ys, ey0, ey1);
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, font(14.0, s))
                .margin((8.0 * s) as i32)
                .x_label_area_size((34.0 * s) as i32)
                .y_label_area_size((44.0 * s) as i32)
                .build_cartesian_2d(mm(ex0)..mm(ex1), mm(ey0)..mm(ey1))?;
            chart.configure_mesh().disable_mesh().x_desc("x (mm)").y_desc("y (mm)").label_style(font(11.0, s)).axis_desc_style(font(12.0, s)).draw()?;
            for c in &panel.cells {
                let i = xs.iter().position(|x| (x - c.x).abs() < 1e-12).expect("listed");
                let j = ys.iter().position(|y| (y - c.y).abs() < 1e-12).expect("listed");
                let (a, b) = bx[i];
                let (p, q) = by[j];
                let fill = match c.value {
                    Some(v) if v > 0.0 && v.is_finite() => viridis(t_of(v)),
                    _ => RGBColor(200, 200, 200),
                };
                chart.draw_series(std::iter::once(Rectangle::new([(mm(a), mm(p)), (mm(b), mm(q))], fill.filled())))?;
                chart.draw_series(std::iter::once(Rectangle::new([(mm(a), mm(p)), (mm(b), mm(q))], WHITE.stroke_width(s as u32))))?;
                if self.saturated(c.value) {
                    any_saturated = true;
                    // Inset so that neighbouring outlines stay apart.
                    let (dx, dy) = (0.12 * (b - a), 0.12 * (q - p));
                    chart.draw_series(std::iter::once(Rectangle::new([(mm(a + dx), mm(p + dy)), (mm(b - dx), mm(q - dy))], BLACK.stroke_width((2.0 * s) as u32))))?;
                }
                chart.draw_series(std::iter::once(Circle::new((mm(c.x), mm(c.y)), (2.0 * s) as i32, WHITE.filled())))?;
                // Text and crosses at the cell's centre (a point on the face's edge or mid-plane
                // is at its cell's border).
                let centre = (mm(0.5 * (a + b)), mm(0.5 * (p + q)));
                let plot = chart.plotting_area();
                if c.failed {
                    draw_cross(plot, centre, (6.0 * s) as i32, FAILED, (2.5 * s) as u32)?;
                } else if let Some(v) = c.value {
                    let t = if v >= 0.095 { format!("{:.0}", 100.0 * v) } else { format!("{:.1}", 100.0 * v) };
                    let dark = v > 0.0 && t_of(v) < 0.55;
                    let style = font(9.5, s).color(if dark { &WHITE } else { &BLACK }).pos(plotters::style::text_anchor::Pos::new(plotters::style::text_anchor::HPos::Center, plotters::style::text_anchor::VPos::Center));
                    chart.draw_series(std::iter::once(Text::new(t, centre, style)))?;
                }
            }
            for &(a, b) in &self.holes {
                let (a, b) = (a.max(ex0), b.min(ex1));
                if b > a {
                    chart.draw_series(DashedLineSeries::new(
                        vec![(mm(a), mm(ey0)), (mm(a), mm(ey1)), (mm(b), mm(ey1)), (mm(b), mm(ey0))],
                        (5.0 * s) as u32,
                        (4.0 * s) as u32,
                        FAILED.stroke_width((1.5 * s) as u32),
                    ))?;
                }
            }
        }
        // Colour bar, logarithmic, ticks at the 1-2-5 values.
        let bar = bar.margin((10.0 * s) as u32, (24.0 * s) as u32, (60.0 * s) as u32, (60.0 * s) as u32);
        let (bw, _) = bar.dim_in_pixel();
        let n = 120;
        let bh = (16.0 * s) as i32;
        for k in 0..n {
            let t = k as f64 / n as f64;
            let x0 = (t * bw as f64) as i32;
            let x1 = (((k + 1) as f64 / n as f64) * bw as f64).ceil() as i32;
            bar.draw(&Rectangle::new([(x0, 0), (x1, bh)], viridis(t).filled()))?;
        }
        let centred = font(11.0, s).pos(plotters::style::text_anchor::Pos::new(plotters::style::text_anchor::HPos::Center, plotters::style::text_anchor::VPos::Top));
        let ticks = chart_axes::ticks_125(lo, hi);
        let decades_only = ticks.len() > 9;
        for (k, v) in ticks.iter().enumerate() {
            let m = v / 10f64.powf(v.log10().floor());
            let last = k + 1 == ticks.len();
            if decades_only && (m - 1.0).abs() > 1e-6 && !last {
                continue;
            }
            let x = (t_of(*v) * bw as f64).round() as i32;
            bar.draw(&PathElement::new(vec![(x, bh), (x, bh + (3.0 * s) as i32)], BLACK.stroke_width(s.max(1.0) as u32)))?;
            let text = chart_axes::percent(100.0 * v);
            let text = if last && any_saturated { format!("≥ {text}") } else { text };
            bar.draw(&Text::new(text, (x, bh + (4.0 * s) as i32), centred.clone()))?;
        }
        let saturation = if any_saturated { format!("; black outline: above {}", chart_axes::percent(100.0 * hi)) } else { String::new() };
        bar.draw(&Text::new(
            format!("{} (cell text: %; white dot: the contact point); red cross: failed; dashed red: hole below{saturation}", self.quantity),
            ((bw as f64 * 0.02) as i32, bh + (24.0 * s) as i32),
            font(12.0, s),
        ))?;
        Ok(())
    }

    fn data(&self) -> ChartData {
        let mut d = ChartData::new(&["method", "x_mm", "y_mm", "value_percent", "failed", "above_colour_top"]);
        for p in &self.panels {
            for c in &p.cells {
                d.push(vec![p.title.clone(), num(Some(1e3 * c.x)), num(Some(1e3 * c.y)), num(c.value.map(|v| 100.0 * v)), flag(c.failed), flag(self.saturated(c.value))]);
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poisson_is_drawn_against_half_minus_nu() {
        let ax = XAxis::for_parameter("nu", false);
        assert_eq!(ax, XAxis::HalfMinus);
        // 0.5 - 0.49 = 0.01: 2 decades right of 0.5 - 0.4 = 0.1.
        let (a, b, c) = (ax.of(0.4).unwrap(), ax.of(0.49).unwrap(), ax.of(0.499).unwrap());
        assert!((a - 1.0).abs() < 1e-9 && (b - 2.0).abs() < 1e-9 && (c - 3.0).abs() < 1e-9, "{a} {b} {c}");
        assert_eq!(ax.label(2.0), "10⁻²");
        assert_eq!(ax.of(0.5), None);
        assert_eq!(XAxis::for_parameter("depth", true), XAxis::Log);
        assert_eq!(XAxis::for_parameter("depth", false), XAxis::Linear);
    }

    #[test]
    fn map_scale_on_one_two_five_capped_at_no_model() {
        let cell = |v: f64| Cell { x: 0.0, y: 0.0, value: Some(v), failed: false };
        let m = SweepMap { title: "t".into(), quantity: "q".into(), extent: [0.0, 1.0, 0.0, 1.0], holes: vec![], panels: vec![MapPanel { title: "a/b".into(), cells: vec![cell(0.013), cell(0.4), cell(3.0)] }] };
        let (lo, hi) = m.scale();
        assert!((lo - 0.01).abs() < 1e-12 && (hi - 1.0).abs() < 1e-12, "{lo} {hi}");
        let d = m.data();
        assert_eq!(d.rows.len(), 3);
        assert_eq!(d.rows.iter().map(|r| r[5].as_str()).collect::<Vec<_>>(), ["false", "false", "true"]);
    }

    #[test]
    fn curves_keep_a_zero_at_the_floor() {
        let fig = SweepCurves {
            title: "t".into(),
            x_label: "nu".into(),
            x_axis: XAxis::HalfMinus,
            marks: vec![],
            panels: vec![CurvePanel {
                y_label: "force error (%)".into(),
                log_y: true,
                series: vec![CurveSeries { label: "frame/paper".into(), points: vec![(0.4, Some(12.0), false), (0.49, Some(0.0), false), (0.499, None, true)] }],
                hline: None,
                floor: None,
            }],
            labels: vec!["frame/paper".into()],
        };
        let d = fig.data();
        // Three points: one drawn as usual, one zero at the floor, one failure at the top.
        assert_eq!(d.rows.len(), 3);
        assert_eq!(d.rows[1][5], "true");
        assert_eq!(d.rows[2][4], "true");
    }
}
