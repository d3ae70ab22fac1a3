//! The report's charts, sized and lettered to stay legible at the width of one column of a
//! two-column paper, each written by [`render`] as SVG, PNG (twice the SVG's pixel size), PDF
//! (vector, converted from the SVG, text as text) and the CSV of exactly its plotted data:
//! - [`Pareto`]: error against per-update cost, log-log, one point per method configuration,
//!   with the Pareto front and the 1 kHz line;
//! - [`ForceDepth`]: force against depth per indent load, the reference and each method;
//! - [`ErrorMap`]: the deformed render mesh coloured by the error, one panel per method;
//! - [`BudgetChart`]: the parts of a method's error budget per load step.
//!
//! Colours and markers come from [`crate::chart_style`], the drawing rules (log axes, legends,
//! zeros at a log axis's floor, colour bars) from [`crate::chart_axes`]. Text is drawn with the
//! embedded DejaVu Sans font (PNG and PDF), so no system font is needed.

use std::path::Path;
use std::sync::{Arc, Once, OnceLock};

use nalgebra::{Point3, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart_axes::{self, decade_labels, decade_range, draw_marker, log_label, minor_ticks, on_log, Legend, Swatch};
use crate::chart_data::{flag, num, sig4, ChartData};
use crate::chart_style::{self, Marker};

type Res = Result<(), Box<dyn std::error::Error>>;

pub const FONT: &str = "sans-serif";

/// The largest SVG [`render`] writes (bytes): an SVG over it (an error map's thousands of
/// triangles) is not written, and its PNG, PDF and CSV stand for it.
pub const MAX_SVG_BYTES: usize = 1_500_000;

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// A figure drawable on any plotters backend at a size scale `s` (1 for SVG, 2 for PNG), with
/// the table of what it draws.
pub trait Figure {
    /// Size in SVG pixels.
    fn size(&self) -> (u32, u32);
    /// Draws on `root`, every length multiplied by `s`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static;
    /// Exactly the plotted data, one row per drawn point, segment end, bar or cell, from the
    /// same rows `draw` draws.
    fn data(&self) -> ChartData;
    /// The PNG's scale over the SVG's pixel size.
    fn png_scale(&self) -> f64 {
        2.0
    }
}

/// The fonts the PDF conversion shapes text with: the embedded DejaVu Sans as `sans-serif`.
fn fontdb() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(dejavu::sans::regular().to_vec());
        db.load_font_data(dejavu::sans::bold().to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        Arc::new(db)
    })
    .clone()
}

/// The SVG `svg` as a vector PDF (content streams compressed, the font embedded as a subset).
pub fn svg_to_pdf(svg: &str) -> Result<Vec<u8>, String> {
    let options = usvg::Options { fontdb: fontdb(), ..usvg::Options::default() };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| format!("SVG: {e}"))?;
    svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), svg2pdf::PageOptions::default()).map_err(|e| format!("PDF: {e}"))
}

/// Writes `DIR/STEM.svg`, `STEM.png`, `STEM.pdf` and `STEM.csv` (each through a temporary
/// file, the folder created if needed). An SVG over [`MAX_SVG_BYTES`] is not written (and an
/// older one of that stem is removed), so a page links only the files that exist.
pub fn render<F: Figure>(figure: &F, dir: &Path, stem: &str) -> Res {
    register_font();
    let (w, h) = figure.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        figure.draw(&root, 1.0)?;
        root.present()?;
    }
    let svg_path = dir.join(format!("{stem}.svg"));
    if svg.len() <= MAX_SVG_BYTES {
        skelbench_scene::files::write_atomic(&svg_path, svg.as_bytes())?;
    } else if svg_path.exists() {
        std::fs::remove_file(&svg_path)?;
    }
    let pdf = svg_to_pdf(&svg).map_err(|e| format!("{stem}.pdf: {e}"))?;
    skelbench_scene::files::write_atomic(&dir.join(format!("{stem}.pdf")), &pdf)?;
    skelbench_scene::files::write_atomic(&dir.join(format!("{stem}.csv")), &figure.data().to_csv())?;
    let ps = figure.png_scale();
    let (pw, ph) = ((ps * w as f64).round() as u32, (ps * h as f64).round() as u32);
    let mut buf = vec![0u8; (pw * ph * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (pw, ph)).into_drawing_area();
        root.fill(&WHITE)?;
        figure.draw(&root, ps)?;
        root.present()?;
    }
    skelbench_scene::files::write_atomic(&dir.join(format!("{stem}.png")), &png_bytes(&buf, pw, ph)?)?;
    Ok(())
}

/// The PNG file of an RGB buffer of `w` x `h` pixels (8 bits per channel).
pub(crate) fn png_bytes(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut bytes, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    // Balanced: the same size as High here (14.7 MB of PNG in the default report either
    // way) in a third of the time (2.6 s against 7.5 s).
    enc.set_compression(png::Compression::Balanced);
    let mut writer = enc.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(bytes)
}

/// The charts' text style at `size` points times the scale `s`.
pub fn font(size: f64, s: f64) -> TextStyle<'static> {
    (FONT, size * s).into_font().into()
}

/// The areas of a chart of `panels` panels side by side, `panel_w` pixels wide each at scale 1,
/// under `title`, and of the legend to their right.
pub type Panels<DB> = (Vec<DrawingArea<DB, Shift>>, DrawingArea<DB, Shift>);

/// Splits `root` into `title` above `panels` panels of `panel_w` pixels (at scale `s`) side by
/// side, and the legend to their right (the trend and sweep-curve charts' layout).
pub fn panels_and_legend<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str, panel_w: u32, panels: usize, s: f64) -> Result<Panels<DB>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let titled = root.margin((10.0 * s) as u32, 0, 0, 0).titled(title, font(19.0, s))?;
    let (plots, legend_area) = titled.split_horizontally((panel_w as f64 * panels.max(1) as f64 * s) as u32);
    Ok((plots.split_evenly((1, panels.max(1))), legend_area))
}

/// The label of a log axis's tick at `v = log10(value)` (see [`chart_axes::log_label`]).
fn log_tick(v: &f64) -> String {
    log_label(*v)
}

/// One point of a [`Pareto`] chart.
#[derive(Debug, Clone)]
pub struct ParetoPoint {
    /// `family/config`.
    pub label: String,
    /// Update time (s): the p99.9 of the suite's charts.
    pub cost: f64,
    /// Error (fraction; drawn in percent).
    pub error: f64,
    /// The cost's 95 % interval `[lo, hi]`, drawn as a horizontal bar through the point
    /// (`None`: not drawn).
    pub interval: Option<[f64; 2]>,
}

/// Error against per-update cost, log-log, errors in percent; the Pareto front is drawn among
/// the points below the no-model line. A zero error is drawn at the y axis's floor as ▼.
pub struct Pareto {
    /// Caption.
    pub title: String,
    /// The x axis (for example `p99.9 update time (s)`).
    pub x_label: String,
    /// The y axis, in percent (for example `relative L2 field error (%)`).
    pub y_label: String,
    /// The points.
    pub points: Vec<ParetoPoint>,
    /// Every method label of the report (the legend's order).
    pub labels: Vec<String>,
    /// The target (fraction) and its legend text, drawn as the style table's `target` line.
    pub target: Option<(f64, String)>,
    /// What predicting no motion scores (fraction), drawn as the `no_model` line: a point on
    /// or above it is no better than no model.
    pub no_model: Option<f64>,
    /// Whether the x axis is a time, with the 1 kHz budget drawn on it (`false` for the
    /// counted-work axis, which has no budget).
    pub budget: bool,
}

/// The Pareto front of `(cost, error)` points, by increasing cost: the points that no other
/// point beats in both.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(points[a].1.total_cmp(&points[b].1)));
    let mut best = f64::INFINITY;
    let mut front = Vec::new();
    for i in idx {
        if points[i].1 < best {
            best = points[i].1;
            front.push(i);
        }
    }
    front
}

/// A drawn point of a [`Pareto`] chart.
struct ParetoRow<'a> {
    label: &'a str,
    cost: f64,
    interval: Option<[f64; 2]>,
    error_percent: f64,
    /// `(log10 cost, log10 error %)` as drawn.
    at: (f64, f64),
    at_floor: bool,
    on_front: bool,
}

/// The 1 kHz haptic budget (s).
const BUDGET_S: f64 = 1e-3;
const PARETO_H: u32 = 480;
const PARETO_PLOT_W: u32 = 580;

impl Pareto {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pc = |f: f64| 100.0 * f;
        let budget = self.budget.then_some(BUDGET_S);
        let x = decade_range(self.points.iter().flat_map(|p| std::iter::once(p.cost).chain(p.interval.into_iter().flatten())).chain(budget));
        let y = decade_range(self.points.iter().map(|p| pc(p.error)).chain(self.target.as_ref().map(|t| pc(t.0))).chain(self.no_model.map(pc)));
        (x, y)
    }

    fn rows(&self) -> Vec<ParetoRow<'_>> {
        let ((x0, _), (y0, _)) = self.ranges();
        let pts: Vec<(f64, f64)> = self.points.iter().map(|p| (p.cost, p.error)).collect();
        // The front among the informative points only: one on or above the no-model line is no
        // better than predicting no motion, whatever it costs.
        let informative: Vec<usize> = (0..pts.len()).filter(|&i| self.no_model.is_none_or(|z| pts[i].1 < z * (1.0 - 1e-12))).collect();
        let sub: Vec<(f64, f64)> = informative.iter().map(|&i| pts[i]).collect();
        let front: Vec<usize> = pareto_front(&sub).into_iter().map(|k| informative[k]).collect();
        self.points
            .iter()
            .enumerate()
            .filter_map(|(i, p)| {
                let (x, _) = on_log(Some(p.cost), x0)?;
                let (y, at_floor) = on_log(Some(100.0 * p.error), y0)?;
                Some(ParetoRow { label: &p.label, cost: p.cost, interval: p.interval, error_percent: 100.0 * p.error, at: (x, y), at_floor, on_front: front.contains(&i) })
            })
            .collect()
    }

    fn legend(&self) -> Legend {
        let mut entries = Vec::new();
        if self.budget {
            entries.push((Swatch::Line(chart_style::line("budget_1khz"), 2.0), "1 kHz budget (1 ms)".to_string()));
        }
        if self.points.iter().any(|p| p.interval.is_some()) {
            entries.push((Swatch::Line(chart_style::line("interval"), 1.0), "95 % interval (rounds)".to_string()));
        }
        if let Some((_, t)) = &self.target {
            entries.push((Swatch::Line(chart_style::line("target"), 1.5), t.clone()));
        }
        if self.no_model.is_some() {
            entries.push((Swatch::Line(chart_style::line("no_model"), 1.5), "no model (zero field)".into()));
        }
        entries.push((Swatch::Ring, "Pareto front (< no model)".into()));
        let rows = self.rows();
        if rows.iter().any(|r| r.at_floor) {
            entries.push((Swatch::Floor, "zero (drawn at the axis floor)".into()));
        }
        let mut order: Vec<&str> = self.labels.iter().map(String::as_str).filter(|l| rows.iter().any(|r| r.label == *l)).collect();
        order.extend(rows.iter().map(|r| r.label).filter(|l| !self.labels.iter().any(|m| m.as_str() == *l)));
        for l in order {
            entries.push((Swatch::Method(chart_style::style(l), false), l.to_string()));
        }
        Legend { entries }
    }
}

impl Figure for Pareto {
    fn size(&self) -> (u32, u32) {
        (PARETO_PLOT_W + self.legend().width(PARETO_H as f64), PARETO_H)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (plot, legend_area) = root.split_horizontally((PARETO_PLOT_W as f64 * s) as u32);
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(&plot)
            .caption(&self.title, font(18.0, s))
            .margin((12.0 * s) as i32)
            .x_label_area_size((48.0 * s) as i32)
            .y_label_area_size((66.0 * s) as i32)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(font(15.0, s))
            .axis_desc_style(font(16.0, s))
            .x_labels(decade_labels(x0, x1))
            .y_labels(decade_labels(y0, y1))
            .x_label_formatter(&log_tick)
            .y_label_formatter(&log_tick)
            .disable_mesh()
            .draw()?;
        minor_ticks(&mut chart, true, true, s)?;
        if self.budget {
            let b = BUDGET_S.log10();
            chart_axes::guide_line(&mut chart, vec![(b, y0), (b, y1)], &chart_style::line("budget_1khz"), 2.0, s)?;
        }
        if let Some((t, _)) = &self.target {
            let t = (100.0 * t).log10();
            chart_axes::guide_line(&mut chart, vec![(x0, t), (x1, t)], &chart_style::line("target"), 1.5, s)?;
        }
        if let Some(z) = self.no_model {
            let z = (100.0 * z).log10();
            chart_axes::guide_line(&mut chart, vec![(x0, z), (x1, z)], &chart_style::line("no_model"), 1.5, s)?;
        }
        let rows = self.rows();
        let mut front: Vec<&ParetoRow> = rows.iter().filter(|r| r.on_front).collect();
        front.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        if front.len() > 1 {
            let mut steps = Vec::new();
            for w in front.windows(2) {
                steps.push(w[0].at);
                steps.push((w[1].at.0, w[0].at.1));
            }
            steps.push(front.last().expect("non-empty").at);
            chart.draw_series(LineSeries::new(steps, BLACK.stroke_width((1.5 * s) as u32)))?;
        }
        for r in &front {
            chart.draw_series(std::iter::once(Circle::new(r.at, (10.0 * s) as i32, BLACK.stroke_width((1.5 * s) as u32))))?;
        }
        for row in &rows {
            if let Some([lo, hi]) = row.interval.filter(|[lo, hi]| *lo > 0.0 && *hi > 0.0) {
                let y = row.at.1.clamp(y0, y1);
                chart_axes::guide_line(&mut chart, vec![(lo.log10().max(x0), y), (hi.log10().min(x1), y)], &chart_style::line("interval"), 1.0, s)?;
            }
        }
        let r = (6.0 * s) as i32;
        let area = chart.plotting_area();
        for row in &rows {
            let st = chart_style::style(row.label);
            let at = (row.at.0, row.at.1.clamp(y0, y1));
            draw_marker(area, at, if row.at_floor { Marker::TriangleDown } else { st.marker }, r, st.color)?;
        }
        self.legend().draw(&legend_area, s)
    }

    fn data(&self) -> ChartData {
        let x_column = if self.budget { "update_s" } else { "update_cost" };
        let mut d = ChartData::new(&["series", "method", x_column, "error_percent", "drawn_at_floor", "on_pareto_front", "interval_lo", "interval_hi"]);
        let ((x0, x1), (y0, y1)) = self.ranges();
        if self.budget {
            let b = BUDGET_S;
            d.push(vec!["1 kHz budget".into(), String::new(), num(Some(b)), num(Some(10f64.powf(y0))), flag(false), flag(false), String::new(), String::new()]);
            d.push(vec!["1 kHz budget".into(), String::new(), num(Some(b)), num(Some(10f64.powf(y1))), flag(false), flag(false), String::new(), String::new()]);
        }
        let lines = self.target.as_ref().map(|t| ("target", t.0)).into_iter().chain(self.no_model.map(|z| ("no model", z)));
        for (name, v) in lines {
            for x in [x0, x1] {
                d.push(vec![name.into(), String::new(), num(Some(10f64.powf(x))), num(Some(100.0 * v)), flag(false), flag(false), String::new(), String::new()]);
            }
        }
        for r in self.rows() {
            d.push(vec![
                "method".into(),
                r.label.into(),
                num(Some(r.cost)),
                num(Some(r.error_percent)),
                flag(r.at_floor),
                flag(r.on_front),
                num(r.interval.map(|i| i[0])),
                num(r.interval.map(|i| i[1])),
            ]);
        }
        d
    }
}

/// One indent load of a [`ForceDepth`] chart.
pub struct ForcePanel {
    /// Load name.
    pub load: String,
    /// Reference `(depth m, |F| N)`.
    pub reference: Vec<(f64, f64)>,
    /// `(label, (depth m, |F| N))` per method.
    pub methods: Vec<(String, Vec<(f64, f64)>)>,
}

/// Force against depth, one panel per indent load, log-log; a method's zero force is drawn at
/// the force axis's floor as ▼.
pub struct ForceDepth {
    /// Caption.
    pub title: String,
    /// Panels.
    pub panels: Vec<ForcePanel>,
    /// Every method label (the legend's order).
    pub labels: Vec<String>,
}

/// The reference's series name in legends and CSVs.
pub const REFERENCE: &str = "reference (FEM)";
const FORCE_H: u32 = 440;
const FORCE_PANEL_W: u32 = 420;

/// A drawn point of a [`ForceDepth`] panel.
struct ForceRow<'a> {
    panel: usize,
    series: &'a str,
    depth_mm: f64,
    force: f64,
    at: (f64, f64),
    at_floor: bool,
}

impl ForceDepth {
    fn y_range(&self) -> (f64, f64) {
        decade_range(self.panels.iter().flat_map(|p| p.reference.iter().chain(p.methods.iter().flat_map(|m| m.1.iter()))).map(|p| p.1))
    }

    fn x_range(panel: &ForcePanel) -> (f64, f64) {
        let depths = panel.reference.iter().chain(panel.methods.iter().flat_map(|m| m.1.iter())).map(|p| 1e3 * p.0);
        let (lo, hi) = depths.filter(|d| *d > 0.0 && d.is_finite()).fold((f64::INFINITY, 0.0f64), |(a, b), d| (a.min(d), b.max(d)));
        if lo.is_finite() && hi > lo {
            ((lo / 1.15).log10(), (hi * 1.15).log10())
        } else {
            (-1.0, 1.0)
        }
    }

    fn rows(&self) -> Vec<ForceRow<'_>> {
        let (y0, _) = self.y_range();
        let mut out = Vec::new();
        for (k, panel) in self.panels.iter().enumerate() {
            let series = std::iter::once((REFERENCE, &panel.reference)).chain(panel.methods.iter().map(|(l, p)| (l.as_str(), p)));
            for (name, pts) in series {
                for &(d, f) in pts {
                    let depth_mm = 1e3 * d;
                    let (Some((x, false)), Some((y, at_floor))) = (on_log(Some(depth_mm), f64::NEG_INFINITY), on_log(Some(f), y0)) else { continue };
                    out.push(ForceRow { panel: k, series: name, depth_mm, force: f, at: (x, y), at_floor });
                }
            }
        }
        out
    }

    fn legend(&self) -> Legend {
        let mut entries = vec![(Swatch::Method(chart_style::Style { color: chart_style::line("reference").color, marker: Marker::Circle }, true), REFERENCE.to_string())];
        let rows = self.rows();
        if rows.iter().any(|r| r.at_floor) {
            entries.push((Swatch::Floor, "zero force (at axis floor)".into()));
        }
        let shown = |l: &str| rows.iter().any(|r| r.series == l);
        let mut order: Vec<&str> = self.labels.iter().map(String::as_str).filter(|l| shown(l)).collect();
        for p in &self.panels {
            for (l, _) in &p.methods {
                if !order.contains(&l.as_str()) && shown(l) {
                    order.push(l.as_str());
                }
            }
        }
        entries.extend(order.into_iter().map(|l| (Swatch::Method(chart_style::style(l), true), l.to_string())));
        Legend { entries }
    }
}

impl Figure for ForceDepth {
    fn size(&self) -> (u32, u32) {
        (FORCE_PANEL_W * self.panels.len().max(1) as u32 + self.legend().width(FORCE_H as f64), FORCE_H)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let titled = root.margin((10.0 * s) as u32, 0, 0, 0).titled(&self.title, font(19.0, s))?;
        let (plots, legend_area) = titled.split_horizontally((FORCE_PANEL_W as f64 * self.panels.len().max(1) as f64 * s) as u32);
        let areas = plots.split_evenly((1, self.panels.len().max(1)));
        let (y0, y1) = self.y_range();
        let rows = self.rows();
        let r = (4.0 * s) as i32;
        for (k, (panel, area)) in self.panels.iter().zip(&areas).enumerate() {
            let (x0, x1) = Self::x_range(panel);
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.load, font(16.0, s))
                .margin((10.0 * s) as i32)
                .x_label_area_size((44.0 * s) as i32)
                .y_label_area_size((60.0 * s) as i32)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("depth (mm)")
                .y_desc("|force| (N)")
                .label_style(font(14.0, s))
                .axis_desc_style(font(15.0, s))
                .x_labels(decade_labels(x0, x1))
                .y_labels(decade_labels(y0, y1))
                .x_label_formatter(&log_tick)
                .y_label_formatter(&log_tick)
                .draw()?;
            minor_ticks(&mut chart, true, true, s)?;
            chart_axes::between_decades(root, &chart, x0, x1, s)?;
            let mine: Vec<&ForceRow> = rows.iter().filter(|r| r.panel == k).collect();
            let mut names: Vec<&str> = Vec::new();
            for row in &mine {
                if !names.contains(&row.series) {
                    names.push(row.series);
                }
            }
            // Methods first, the reference on top.
            names.sort_by_key(|n| *n == REFERENCE);
            for name in names {
                let (color, marker, width) = if name == REFERENCE {
                    (chart_style::line("reference").color, Marker::Circle, 1.0)
                } else {
                    let st = chart_style::style(name);
                    (st.color, st.marker, 2.0)
                };
                let pts: Vec<&&ForceRow> = mine.iter().filter(|r| r.series == name).collect();
                // The line joins the drawn points that are not at the floor.
                let line: Vec<(f64, f64)> = pts.iter().filter(|r| !r.at_floor).map(|r| r.at).collect();
                chart.draw_series(LineSeries::new(line, color.stroke_width((width * s) as u32)))?;
                for p in pts {
                    draw_marker(chart.plotting_area(), p.at, if p.at_floor { Marker::TriangleDown } else { marker }, if name == REFERENCE { r + (1.0 * s) as i32 } else { r }, color)?;
                }
            }
        }
        self.legend().draw(&legend_area, s)
    }

    fn data(&self) -> ChartData {
        let mut d = ChartData::new(&["load", "series", "depth_mm", "force_N", "drawn_at_floor"]);
        for r in self.rows() {
            d.push(vec![self.panels[r.panel].load.clone(), r.series.into(), num(Some(r.depth_mm)), num(Some(r.force)), flag(r.at_floor)]);
        }
        d
    }
}

/// The viridis colour map at `t` in `[0, 1]` (piecewise linear through nine samples).
pub fn viridis(t: f64) -> RGBColor {
    const C: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 1.0 };
    let x = t * (C.len() - 1) as f64;
    let i = (x.floor() as usize).min(C.len() - 2);
    let f = x - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    RGBColor(lerp(C[i].0, C[i + 1].0), lerp(C[i].1, C[i + 1].1), lerp(C[i].2, C[i + 1].2))
}

/// The outline of saturated cells (values above a colour bar's top).
pub const SATURATED: RGBColor = RGBColor(230, 0, 0);

/// One panel of an [`ErrorMap`]: a deformed surface and a value per vertex.
pub struct MapPanel {
    /// Title.
    pub title: String,
    /// Displacement per vertex (m).
    pub displacement: Vec<Vector3<f64>>,
    /// Value per vertex (fraction of the reference's peak displacement).
    pub value: Vec<f64>,
    /// Coloured from 0 to its own largest value (the reference's |u_R| over its peak), not on
    /// the shared bar.
    pub own_scale: bool,
}

/// The render mesh, deformed (magnified) and coloured, seen from the front, left and above.
/// The colour bar runs from 0 to [`ErrorMap::top`], a 1-2-5 value; a triangle whose value is
/// above it takes the top colour and is outlined in red, and the bar's top reads `≥ top`.
pub struct ErrorMap {
    /// Caption.
    pub title: String,
    /// Undeformed vertices (m).
    pub vertices: Vec<Point3<f64>>,
    /// Triangles.
    pub triangles: Vec<[usize; 3]>,
    /// Displacement magnification.
    pub magnification: f64,
    /// The top of the colour scale asked for (fraction); the bar ends at the 1-2-5 value at or
    /// above it.
    pub vmax: f64,
    /// What the colour means.
    pub colorbar_label: String,
    /// Panels.
    pub panels: Vec<MapPanel>,
}

const MAP_COLS: usize = 3;

/// A drawn triangle of an [`ErrorMap`] panel, in painting order.
struct Face {
    triangle: usize,
    shade: f64,
    /// Mean of the vertex values.
    value: f64,
    pts: [(f64, f64); 3],
}

impl ErrorMap {
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = n.min(MAP_COLS);
        (n.div_ceil(cols), cols)
    }

    /// The colour bar's top (fraction): the 1-2-5 value at or above `vmax`.
    pub fn top(&self) -> f64 {
        chart_axes::ceil_125(self.vmax)
    }

    /// The panel's value scale: the shared top, or its own largest value.
    fn scale_of(&self, panel: &MapPanel) -> f64 {
        if panel.own_scale {
            panel.value.iter().copied().filter(|v| v.is_finite()).fold(0.0f64, f64::max).max(f64::MIN_POSITIVE)
        } else {
            self.top()
        }
    }

    /// The visible triangles of `panel`, back to front, with their projected corners in the
    /// unit of the framing (`a`, `b` in metres on the view plane).
    fn faces(&self, panel: &MapPanel) -> Vec<Face> {
        let (view, right, up) = view_axes();
        let deformed: Vec<Point3<f64>> = self.vertices.iter().zip(&panel.displacement).map(|(p, u)| p + self.magnification * u).collect();
        let light = Vector3::new(-0.3, -0.5, 0.8).normalize();
        let mut faces: Vec<(f64, Face)> = Vec::with_capacity(self.triangles.len());
        for (t, tri) in self.triangles.iter().enumerate() {
            let [a, b, c] = tri.map(|i| deformed[i]);
            let n = (b - a).cross(&(c - a));
            let nn = n.norm();
            if nn == 0.0 || n.dot(&view) <= 0.0 {
                continue;
            }
            let depth = (a.coords + b.coords + c.coords).dot(&view) / 3.0;
            let shade = 0.55 + 0.45 * (n.dot(&light) / nn).max(0.0);
            let value = tri.iter().map(|&i| panel.value.get(i).copied().unwrap_or(0.0)).sum::<f64>() / 3.0;
            let pts = tri.map(|i| (deformed[i].coords.dot(&right), deformed[i].coords.dot(&up)));
            faces.push((depth, Face { triangle: t, shade, value, pts }));
        }
        faces.sort_by(|x, y| x.0.total_cmp(&y.0));
        faces.into_iter().map(|f| f.1).collect()
    }
}

/// The view direction (from the front -y, left -x and above +z) and the view plane's axes.
pub(crate) fn view_axes() -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let view = Vector3::new(-0.35, -0.80, 0.48).normalize();
    let forward = -view;
    let right = forward.cross(&Vector3::z()).normalize();
    let up = right.cross(&forward);
    (view, right, up)
}

/// The top of an error map's colour bar (fraction of the reference's peak) from the sorted
/// vertex errors of the methods worth reading (better than predicting no motion): their 98th
/// percentile rounded up to 1, 2 or 5 times a power of ten, between 1 % and 100 %.
pub fn map_top(sorted: &[f64]) -> f64 {
    if sorted.is_empty() {
        return 1.0;
    }
    chart_axes::ceil_125(skelbench_metrics::quantile_sorted(sorted, 0.98).max(0.01)).min(1.0)
}

/// The colour bar's ticks for `[0, top]`, `top` a 1-2-5 value: five or four steps.
fn bar_ticks(top: f64) -> Vec<f64> {
    let m = top / 10f64.powf(top.log10().floor());
    let n = if (m - 2.0).abs() < 1e-9 { 4 } else { 5 };
    (0..=n).map(|k| top * k as f64 / n as f64).collect()
}

impl Figure for ErrorMap {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (400 * cols as u32, 300 * rows as u32 + 120)
    }

    fn png_scale(&self) -> f64 {
        // Thousands of shaded triangles compress poorly: 1.5 times keeps the PNG of 27 panels
        // near a megabyte and still twice as sharp as a page shows it.
        1.5
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (rows, cols) = self.grid();
        let titled = root.margin((10.0 * s) as u32, 0, 0, 0).titled(&self.title, font(19.0, s))?;
        let (w, h) = titled.dim_in_pixel();
        let bar_h = (62.0 * s) as u32;
        let (grid, bar) = titled.split_vertically(h - bar_h);
        let panels = grid.split_evenly((rows, cols));
        let (_, right, up) = view_axes();
        // Common framing from the undeformed mesh.
        let project = |p: &Point3<f64>| (p.coords.dot(&right), p.coords.dot(&up));
        let (mut a0, mut a1, mut b0, mut b1) = (f64::INFINITY, -f64::INFINITY, f64::INFINITY, -f64::INFINITY);
        for p in &self.vertices {
            let (a, b) = project(p);
            a0 = a0.min(a);
            a1 = a1.max(a);
            b0 = b0.min(b);
            b1 = b1.max(b);
        }
        let (pad_a, pad_b) = (0.06 * (a1 - a0), 0.10 * (b1 - b0));
        let (a0, a1, b0, b1) = (a0 - pad_a, a1 + pad_a, b0 - pad_b, b1 + pad_b);
        let top = self.top();
        let mut any_saturated = false;
        for (panel, area) in self.panels.iter().zip(&panels) {
            let (pw, ph) = area.dim_in_pixel();
            let title_h = 26.0 * s;
            let scale = ((pw as f64) / (a1 - a0)).min((ph as f64 - title_h) / (b1 - b0));
            let ox = 0.5 * (pw as f64 - scale * (a1 - a0));
            let oy = title_h + 0.5 * (ph as f64 - title_h - scale * (b1 - b0));
            let px = |(a, b): (f64, f64)| ((ox + scale * (a - a0)).round() as i32, (oy + scale * (b1 - b)).round() as i32);
            let vscale = self.scale_of(panel);
            let faces = self.faces(panel);
            // A saturated triangle's edges that no other saturated visible triangle shares:
            // the outline of each saturated region.
            let saturated = |f: &Face| !panel.own_scale && f.value > top * (1.0 + 1e-9);
            let mut shared: std::collections::HashMap<(usize, usize), u32> = std::collections::HashMap::new();
            for f in faces.iter().filter(|f| saturated(f)) {
                let t = self.triangles[f.triangle];
                for (i, j) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                    *shared.entry((i.min(j), i.max(j))).or_default() += 1;
                }
            }
            for f in &faces {
                let c = viridis(f.value / vscale);
                let c = RGBColor((c.0 as f64 * f.shade) as u8, (c.1 as f64 * f.shade) as u8, (c.2 as f64 * f.shade) as u8);
                let pts: Vec<(i32, i32)> = f.pts.iter().map(|&p| px(p)).collect();
                area.draw(&Polygon::new(pts.clone(), c.filled()))?;
                if saturated(f) {
                    any_saturated = true;
                    let t = self.triangles[f.triangle];
                    for (k, (i, j)) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])].into_iter().enumerate() {
                        if shared.get(&(i.min(j), i.max(j))).copied().unwrap_or(0) < 2 {
                            area.draw(&PathElement::new(vec![pts[k], pts[(k + 1) % 3]], SATURATED.stroke_width(s.max(1.0) as u32)))?;
                        }
                    }
                }
            }
            area.draw(&Text::new(panel.title.clone(), ((8.0 * s) as i32, (4.0 * s) as i32), font(14.0, s)))?;
        }
        // Colour bar.
        let x0 = (0.15 * w as f64) as i32;
        let x1 = (0.80 * w as f64) as i32;
        let y0 = (8.0 * s) as i32;
        let y1 = (26.0 * s) as i32;
        let steps = 120;
        for k in 0..steps {
            let xa = x0 + (x1 - x0) * k / steps;
            let xb = x0 + (x1 - x0) * (k + 1) / steps;
            bar.draw(&Rectangle::new([(xa, y0), (xb, y1)], viridis((k as f64 + 0.5) / steps as f64).filled()))?;
        }
        bar.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(s.max(1.0) as u32)))?;
        let ticks = bar_ticks(top);
        let centred = font(13.0, s).pos(plotters::style::text_anchor::Pos::new(plotters::style::text_anchor::HPos::Center, plotters::style::text_anchor::VPos::Top));
        for (k, v) in ticks.iter().enumerate() {
            let x = x0 + ((x1 - x0) as f64 * v / top).round() as i32;
            bar.draw(&PathElement::new(vec![(x, y1), (x, y1 + (4.0 * s) as i32)], BLACK.stroke_width(s.max(1.0) as u32)))?;
            let last = k + 1 == ticks.len();
            let t = if last && any_saturated { format!("≥ {}", chart_axes::percent(100.0 * v)) } else { chart_axes::percent(100.0 * v) };
            bar.draw(&Text::new(t, (x, y1 + (6.0 * s) as i32), centred.clone()))?;
        }
        let note = if any_saturated { format!("{} (red outline: above {})", self.colorbar_label, chart_axes::percent(100.0 * top)) } else { self.colorbar_label.clone() };
        bar.draw(&Text::new(note, (x1 + (10.0 * s) as i32, y0), font(13.0, s)))?;
        Ok(())
    }

    fn data(&self) -> ChartData {
        // One row per triangle drawn in any panel, one column per panel (wide, so that a map of
        // thousands of triangles stays small): the triangle's colour value, the mean of its
        // vertices' values, in percent of the reference's peak displacement, to 4 significant
        // digits; empty where the triangle faces away in that panel.
        let mut columns = vec!["triangle".to_string()];
        let faces: Vec<Vec<Option<f64>>> = self
            .panels
            .iter()
            .map(|p| {
                let mut v = vec![None; self.triangles.len()];
                for f in self.faces(p) {
                    v[f.triangle] = Some(f.value);
                }
                v
            })
            .collect();
        for p in &self.panels {
            let name = p.title.split([':', '(']).next().unwrap_or(&p.title).trim();
            columns.push(format!("{name} (% of peak)"));
        }
        let cols: Vec<&str> = columns.iter().map(String::as_str).collect();
        let mut d = ChartData::new(&cols);
        for t in 0..self.triangles.len() {
            if faces.iter().all(|f| f[t].is_none()) {
                continue;
            }
            let mut row = vec![t.to_string()];
            for f in &faces {
                row.push(f[t].map_or(String::new(), |v| sig4(100.0 * v)));
            }
            d.push(row);
        }
        d
    }
}

/// Grouped bars on a log axis in percent: one group per load step, one bar per part of the
/// error budget (a method table's chart, [`skelbench_method::TableChart`]), with the no-model
/// line at 100 %. A part's colour is the style table's `PREFIX/NAME`; a zero part is drawn as ▼
/// at the axis floor.
pub struct BudgetChart {
    /// Caption.
    pub title: String,
    /// The style table's prefix of the series' colours (the method table's id).
    pub style_prefix: String,
    /// The names of the bars of a group (the budget's parts), in order.
    pub series: Vec<String>,
    /// `(group label, one value per series: a fraction, or None)`.
    pub groups: Vec<(String, Vec<Option<f64>>)>,
}

/// A drawn bar of a [`BudgetChart`].
struct BarRow {
    group: usize,
    series: usize,
    percent: f64,
    /// `log10` of the top as drawn.
    top: f64,
    at_floor: bool,
}

impl BudgetChart {
    fn y_range(&self) -> (f64, f64) {
        decade_range(self.groups.iter().flat_map(|g| g.1.iter().flatten().map(|v| 100.0 * v)).chain([100.0]))
    }

    fn rows(&self) -> Vec<BarRow> {
        let (y0, _) = self.y_range();
        let mut out = Vec::new();
        for (g, (_, vals)) in self.groups.iter().enumerate() {
            for (j, v) in vals.iter().enumerate() {
                if let Some((top, at_floor)) = on_log(v.map(|v| 100.0 * v), y0) {
                    out.push(BarRow { group: g, series: j, percent: 100.0 * v.expect("some"), top, at_floor });
                }
            }
        }
        out
    }

    fn colour(&self, j: usize) -> RGBColor {
        chart_style::style(&format!("{}/{}", self.style_prefix, self.series[j])).color
    }
}

const BUDGET_H: u32 = 470;

impl Figure for BudgetChart {
    fn size(&self) -> (u32, u32) {
        (160 + 70 * self.groups.len().max(4) as u32 + chart_axes::LEGEND_COL as u32 + 20, BUDGET_H)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (w, _) = root.dim_in_pixel();
        let (plot, legend_area) = root.split_horizontally(w - ((chart_axes::LEGEND_COL + 20.0) * s) as u32);
        let (y0, y1) = self.y_range();
        let n = self.groups.len().max(1) as f64;
        let mut chart = ChartBuilder::on(&plot)
            .caption(&self.title, font(17.0, s))
            .margin((12.0 * s) as i32)
            .x_label_area_size((70.0 * s) as i32)
            .y_label_area_size((66.0 * s) as i32)
            .build_cartesian_2d(0.0..n, y0..y1)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(0)
            .y_desc("relative error (%)")
            .label_style(font(13.0, s))
            .axis_desc_style(font(15.0, s))
            .y_labels(decade_labels(y0, y1))
            .y_label_formatter(&log_tick)
            .draw()?;
        minor_ticks(&mut chart, false, true, s)?;
        let k = self.series.len().max(1) as f64;
        let width = 0.8 / k;
        for r in self.rows() {
            let x0 = r.group as f64 + 0.1 + r.series as f64 * width;
            let c = self.colour(r.series);
            if r.at_floor {
                draw_marker(chart.plotting_area(), (x0 + 0.46 * width, y0), Marker::TriangleDown, (5.0 * s) as i32, c)?;
            } else {
                chart.draw_series(std::iter::once(Rectangle::new([(x0, y0), (x0 + width * 0.92, r.top.min(y1))], c.filled())))?;
            }
        }
        let z = 100f64.log10();
        chart_axes::guide_line(&mut chart, vec![(0.0, z), (n, z)], &chart_style::line("no_model"), 1.5, s)?;
        // The group labels, centred under each group.
        let style = font(12.0, s).pos(plotters::style::text_anchor::Pos::new(plotters::style::text_anchor::HPos::Center, plotters::style::text_anchor::VPos::Top));
        for (g, (label, _)) in self.groups.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(g as f64 + 0.5, y0));
            let (bx, by) = plot.get_base_pixel();
            plot.draw(&Text::new(label.clone(), (px - bx, py - by + (8.0 * s) as i32), style.clone()))?;
        }
        let mut entries: Vec<(Swatch, String)> = (0..self.series.len()).map(|j| (Swatch::Bar(self.colour(j)), self.series[j].clone())).collect();
        entries.push((Swatch::Line(chart_style::line("no_model"), 1.5), "no model (100 %)".into()));
        if self.rows().iter().any(|r| r.at_floor) {
            entries.push((Swatch::Floor, "zero (drawn at the axis floor)".into()));
        }
        Legend { entries }.draw(&legend_area, s)
    }

    fn data(&self) -> ChartData {
        let mut d = ChartData::new(&["group", "part", "error_percent", "drawn_at_floor"]);
        d.push(vec![String::new(), "no model".into(), num(Some(100.0)), flag(false)]);
        for r in self.rows() {
            d.push(vec![self.groups[r.group].0.clone(), self.series[r.series].clone(), num(Some(r.percent)), flag(r.at_floor)]);
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_front_by_hand() {
        // (cost, error): 0 (1, 5) front; 1 (2, 3) front; 2 (3, 4) dominated by 1; 3 (4, 1) front;
        // 4 (0.5, 9) front (cheapest).
        let pts = [(1.0, 5.0), (2.0, 3.0), (3.0, 4.0), (4.0, 1.0), (0.5, 9.0)];
        assert_eq!(pareto_front(&pts), vec![4, 0, 1, 3]);
    }

    #[test]
    fn viridis_ends() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(f64::NAN), RGBColor(253, 231, 37));
    }

    fn small_pareto() -> Pareto {
        Pareto {
            budget: true,
            title: "test: field error against update cost".into(),
            x_label: "p99.9 update time (s)".into(),
            y_label: "relative L2 field error (%)".into(),
            points: vec![
                ParetoPoint { label: "frame/corrected".into(), cost: 2e-5, error: 0.12, interval: Some([1.5e-5, 3e-5]) },
                ParetoPoint { label: "green/p1-h7mm".into(), cost: 3e-3, error: 0.04, interval: None },
                ParetoPoint { label: "zero/field".into(), cost: 1e-7, error: 1.0, interval: None },
                // A zero error: drawn at the floor, not dropped.
                ParetoPoint { label: "mine/exact".into(), cost: 2e-2, error: 0.0, interval: None },
            ],
            labels: vec!["frame/corrected".into(), "green/p1-h7mm".into(), "zero/field".into(), "mine/exact".into()],
            target: Some((0.05, "field target 5 %".into())),
            no_model: Some(1.0),
        }
    }

    #[test]
    fn a_charts_csv_holds_one_row_per_drawn_point() {
        let dir = std::env::temp_dir().join(format!("skelbench-charts-csv-{}", std::process::id()));
        let fig = small_pareto();
        render(&fig, &dir, "p").unwrap();
        let mut r = csv::Reader::from_path(dir.join("p.csv")).unwrap();
        let header = r.headers().unwrap().clone();
        assert_eq!(header.iter().collect::<Vec<_>>(), ["series", "method", "update_s", "error_percent", "drawn_at_floor", "on_pareto_front", "interval_lo", "interval_hi"]);
        let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
        let methods: Vec<&csv::StringRecord> = rows.iter().filter(|r| &r[0] == "method").collect();
        // Four points given, four drawn (the zero at the floor), four rows.
        assert_eq!(methods.len(), fig.points.len());
        let exact = methods.iter().find(|r| &r[1] == "mine/exact").unwrap();
        assert_eq!((&exact[3], &exact[4]), ("0", "true"));
        let corrected = methods.iter().find(|r| &r[1] == "frame/corrected").unwrap();
        assert_eq!((&corrected[2], &corrected[3], &corrected[4]), ("0.00002", "12", "false"));
        // Its interval is in the table as drawn; a point without one has empty cells.
        assert_eq!((&corrected[6], &corrected[7]), ("0.000015", "0.00003"));
        assert_eq!((&exact[6], &exact[7]), ("", ""));
        // Two ends of each of the three guide lines.
        assert_eq!(rows.len() - methods.len(), 6);
        // The front: the cheapest informative point, then each cheaper-or-better one; zero/field
        // is on the no-model line and not informative.
        let on_front: Vec<&str> = methods.iter().filter(|r| &r[5] == "true").map(|r| &r[1]).collect();
        assert_eq!(on_front, ["frame/corrected", "green/p1-h7mm", "mine/exact"]);
        for ext in ["svg", "png", "pdf"] {
            assert!(dir.join(format!("p.{ext}")).exists(), "p.{ext}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The text of every page of a PDF, as lopdf extracts it. svg2pdf writes each glyph run
    /// apart (lopdf ends each with a line break) and may set "fi" as one ligature glyph: both
    /// are undone, so that a label reads as it was written.
    fn pdf_text(bytes: &[u8]) -> String {
        let doc = lopdf::Document::load_mem(bytes).unwrap();
        let pages: Vec<u32> = doc.get_pages().keys().copied().collect();
        doc.extract_text(&pages).unwrap().replace('\n', "").replace('\u{FB01}', "fi").replace('\u{FB02}', "fl")
    }

    #[test]
    fn the_pdf_is_vector_with_its_labels_as_text() {
        let dir = std::env::temp_dir().join(format!("skelbench-charts-pdf-{}", std::process::id()));
        render(&small_pareto(), &dir, "p").unwrap();
        let bytes = std::fs::read(dir.join("p.pdf")).unwrap();
        assert!(bytes.starts_with(b"%PDF-"));
        let text = pdf_text(&bytes);
        for want in ["update time", "relative L2 field error", "frame/corrected"] {
            assert!(text.contains(want), "{want:?} not in the PDF's text: {text:?}");
        }
        // No raster image in it: every page's resources name no image XObject.
        let doc = lopdf::Document::load_mem(&bytes).unwrap();
        let images = doc.objects.values().filter(|o| o.as_stream().is_ok_and(|s| s.dict.get(b"Subtype").ok().and_then(|v| v.as_name().ok()) == Some(&b"Image"[..]))).count();
        assert_eq!(images, 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn force_depth_draws_a_zero_force_at_the_floor() {
        let fig = ForceDepth {
            title: "t".into(),
            panels: vec![ForcePanel {
                load: "indent".into(),
                reference: vec![(1e-3, 1.0), (2e-3, 2.5)],
                methods: vec![("frame/paper".into(), vec![(1e-3, 0.9), (2e-3, 0.0)])],
            }],
            labels: vec!["frame/paper".into()],
        };
        let d = fig.data();
        assert_eq!(d.rows.len(), 4);
        let zero = d.rows.iter().find(|r| r[1] == "frame/paper" && r[3] == "0").unwrap();
        assert_eq!(zero[4], "true");
        assert_eq!(zero[2], "2");
    }

    #[test]
    fn error_map_top_is_one_two_five_and_its_csv_has_a_row_per_drawn_triangle() {
        // A tetrahedron's four faces, seen from the front-left-above: three face the viewer.
        let vertices = vec![Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0), Point3::new(0.0, 0.0, 1.0)];
        let triangles = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let zero = vec![Vector3::zeros(); 4];
        let fig = ErrorMap {
            title: "t".into(),
            vertices,
            triangles,
            magnification: 1.0,
            vmax: 0.37,
            colorbar_label: "of peak".into(),
            panels: vec![MapPanel { title: "frame/paper: rel. L2 3 %".into(), displacement: zero, value: vec![0.1, 0.2, 0.3, 0.9], own_scale: false }],
        };
        assert!((fig.top() - 0.5).abs() < 1e-12);
        let drawn = fig.faces(&fig.panels[0]).len();
        let d = fig.data();
        assert_eq!(d.columns, ["triangle", "frame/paper (% of peak)"]);
        assert_eq!(d.rows.len(), drawn);
        assert!(drawn >= 1 && drawn < 4, "{drawn} faces drawn");
    }
}
