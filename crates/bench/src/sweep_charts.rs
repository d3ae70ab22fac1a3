//! The charts of a sweep report, on the [`Figure`] machinery of [`crate::charts`]:
//! - [`SweepCurves`]: errors (and cost) against the swept parameter, one line per method, failed
//!   points as crosses, the failure threshold and the parameter's marks as dashed lines;
//! - [`SweepMap`]: one panel per method over the top face, each contact point a cell coloured by
//!   the error on a shared logarithmic scale, failed points crossed out, holes outlined.
//!
//! Logarithmic axes are drawn as linear axes over `log10` of the values, with tick labels
//! written back as values.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::charts::{color_of, draw_marker, font, marker_kind, sci, viridis, Figure};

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
    /// A horizontal dashed line and its legend text (the failure threshold, the 1 ms budget).
    pub hline: Option<(f64, String)>,
    /// A grey dotted curve and its legend text (the reference's own error estimate).
    pub floor: Option<(Vec<(f64, f64)>, String)>,
}

/// Errors against the swept parameter.
pub struct SweepCurves {
    /// Caption.
    pub title: String,
    /// The parameter with its unit.
    pub x_label: String,
    /// Logarithmic parameter axis.
    pub log_x: bool,
    /// Vertical dashed lines `(value, text)`.
    pub marks: Vec<(f64, String)>,
    /// Panels, side by side.
    pub panels: Vec<CurvePanel>,
    /// Every method label (colours and markers).
    pub labels: Vec<String>,
}

fn tx(log: bool, v: f64) -> Option<f64> {
    if log {
        (v > 0.0 && v.is_finite()).then(|| v.log10())
    } else {
        v.is_finite().then_some(v)
    }
}

fn range(vals: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (lo, hi) = vals.fold((f64::INFINITY, -f64::INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return if log { (-3.0, 0.0) } else { (0.0, 1.0) };
    }
    if log {
        ((lo - 0.15).floor(), (hi + 0.15).ceil().max((lo - 0.15).floor() + 1.0))
    } else {
        let pad = if hi > lo { 0.06 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
        (lo - pad, hi + pad)
    }
}

fn label_of(log: bool, v: f64) -> String {
    if log {
        sci(10f64.powf(v))
    } else {
        let a = v.abs();
        if a != 0.0 && (a < 1e-3 || a >= 1e5) {
            format!("{v:.0e}")
        } else {
            let s = format!("{v:.3}");
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        }
    }
}

fn draw_cross<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    at: CT::From,
    size: i32,
    color: RGBColor,
    width: u32,
) -> Res
where
    DB::ErrorType: 'static,
    CT::From: Clone,
{
    let style = color.stroke_width(width);
    area.draw(&(EmptyElement::at(at.clone()) + PathElement::new(vec![(-size, -size), (size, size)], style)))?;
    area.draw(&(EmptyElement::at(at) + PathElement::new(vec![(-size, size), (size, -size)], style)))?;
    Ok(())
}

impl Figure for SweepCurves {
    fn size(&self) -> (u32, u32) {
        (440 * self.panels.len().max(1) as u32 + 230, 460)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let titled = root.margin((10.0 * s) as u32, 0, 0, 0).titled(&self.title, font(19.0, s))?;
        let (w, _) = titled.dim_in_pixel();
        let (plots, legend) = titled.split_horizontally(w - (230.0 * s) as u32);
        let areas = plots.split_evenly((1, self.panels.len().max(1)));
        let xs = self.panels.iter().flat_map(|p| p.series.iter().flat_map(|c| c.points.iter().map(|q| q.0)));
        // The parameter axis is padded by a tenth of its span (of a decade when logarithmic),
        // not widened to whole decades.
        let (x0, x1) = range(xs.filter_map(|x| tx(self.log_x, x)), false);
        let r = (5.0 * s) as i32;
        for (panel, area) in self.panels.iter().zip(&areas) {
            let ys = panel
                .series
                .iter()
                .flat_map(|c| c.points.iter().filter_map(|q| q.1))
                .chain(panel.hline.as_ref().map(|h| h.0))
                .chain(panel.floor.iter().flat_map(|f| f.0.iter().map(|q| q.1)));
            let (y0, y1) = range(ys.filter_map(|y| tx(panel.log_y, y)), panel.log_y);
            let mut chart = ChartBuilder::on(area)
                .margin((10.0 * s) as i32)
                .x_label_area_size((44.0 * s) as i32)
                .y_label_area_size((64.0 * s) as i32)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            let (lx, ly) = (self.log_x, panel.log_y);
            let fx = |x: &f64| label_of(lx, *x);
            let fy = |y: &f64| label_of(ly, *y);
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(&self.x_label)
                .y_desc(&panel.y_label)
                .label_style(font(14.0, s))
                .axis_desc_style(font(15.0, s))
                .x_label_formatter(&fx)
                .y_label_formatter(&fy)
                .light_line_style(RGBColor(235, 235, 235));
            if lx {
                mesh.x_labels((3.0 * (x1 - x0)).round().max(2.0) as usize);
            }
            if ly {
                mesh.y_labels(((y1 - y0).round() as usize + 1).max(2));
            }
            mesh.draw()?;
            let grey = RGBColor(110, 110, 110);
            for (v, text) in &self.marks {
                if let Some(v) = tx(lx, *v) {
                    chart.draw_series(DashedLineSeries::new(vec![(v, y0), (v, y1)], (6.0 * s) as u32, (4.0 * s) as u32, grey.stroke_width(s as u32)))?;
                    chart.draw_series(std::iter::once(Text::new(format!(" {text}"), (v, y0 + 0.06 * (y1 - y0)), font(11.0, s))))?;
                }
            }
            if let Some((v, _)) = &panel.hline {
                if let Some(v) = tx(ly, *v) {
                    let red = RGBColor(200, 0, 0);
                    chart.draw_series(DashedLineSeries::new(vec![(x0, v), (x1, v)], (8.0 * s) as u32, (5.0 * s) as u32, red.stroke_width((1.5 * s) as u32)))?;
                }
            }
            if let Some((pts, _)) = &panel.floor {
                let data: Vec<(f64, f64)> = pts.iter().filter_map(|&(x, y)| Some((tx(lx, x)?, tx(ly, y)?))).collect();
                chart.draw_series(DashedLineSeries::new(data, (2.0 * s) as u32, (3.0 * s) as u32, grey.stroke_width((1.5 * s) as u32)))?;
            }
            for series in &panel.series {
                let c = color_of(&series.label, &self.labels);
                let kind = marker_kind(&series.label, &self.labels);
                // Lines join consecutive points that did not fail.
                let mut run: Vec<(f64, f64)> = Vec::new();
                let mut runs = Vec::new();
                for &(x, y, failed) in &series.points {
                    match (tx(lx, x), y.and_then(|y| tx(ly, y)), failed) {
                        (Some(x), Some(y), false) => run.push((x, y)),
                        _ => runs.push(std::mem::take(&mut run)),
                    }
                }
                runs.push(run);
                for run in runs.into_iter().filter(|r| r.len() > 1) {
                    chart.draw_series(LineSeries::new(run, c.stroke_width((1.5 * s) as u32)))?;
                }
                let plot = chart.plotting_area();
                for &(x, y, failed) in &series.points {
                    let Some(x) = tx(lx, x) else { continue };
                    // A failure without a value is drawn at the top edge.
                    let y = y.and_then(|y| tx(ly, y)).map(|y| y.clamp(y0, y1));
                    if failed {
                        draw_cross(plot, (x, y.unwrap_or(y1)), (5.0 * s) as i32, c, (2.0 * s) as u32)?;
                    } else if let Some(y) = y {
                        draw_marker(plot, (x, y), kind, r, c)?;
                    }
                }
            }
        }
        // The legend.
        let line_h = (21.0 * s) as i32;
        let mut y = (40.0 * s) as i32;
        let x = (8.0 * s) as i32;
        let tx0 = x + (30.0 * s) as i32;
        let text = |t: &str, y: i32| Text::new(t.to_string(), (tx0, y - (8.0 * s) as i32), font(12.0, s));
        // The threshold-like lines (red, dashed) and the reference floors (grey, dotted), each
        // text once.
        let mut seen: Vec<String> = Vec::new();
        let lines = self.panels.iter().flat_map(|p| {
            p.hline.iter().map(|h| (&h.1, RGBColor(200, 0, 0), 8.0)).chain(p.floor.iter().map(|f| (&f.1, RGBColor(110, 110, 110), 2.0)))
        });
        for (t, colour, dash) in lines {
            if seen.contains(t) {
                continue;
            }
            let (dash, gap) = ((dash * s) as i32, ((dash * 0.6 + 1.0) * s) as i32);
            let mut a = x;
            while a < x + (22.0 * s) as i32 {
                let b = (a + dash).min(x + (22.0 * s) as i32);
                legend.draw(&PathElement::new(vec![(a, y), (b, y)], colour.stroke_width((1.5 * s) as u32)))?;
                a = b + gap;
            }
            legend.draw(&text(t, y))?;
            y += line_h;
            seen.push(t.clone());
        }
        draw_cross(&legend, (x + (11.0 * s) as i32, y), (5.0 * s) as i32, BLACK, (2.0 * s) as u32)?;
        legend.draw(&text("failed at that point", y))?;
        y += line_h + (6.0 * s) as i32;
        for label in &self.labels {
            draw_marker(&legend, (x + (11.0 * s) as i32, y), marker_kind(label, &self.labels), r, color_of(label, &self.labels))?;
            legend.draw(&text(label, y))?;
            y += line_h;
        }
        Ok(())
    }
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

/// A value over the top face, one panel per method.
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

impl SweepMap {
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = n.min(MAP_COLS);
        (n.div_ceil(cols), cols)
    }

    /// The shared colour range, `log10` of the values.
    fn scale(&self) -> (f64, f64) {
        let vals = self.panels.iter().flat_map(|p| p.cells.iter().filter_map(|c| c.value)).filter(|v| *v > 0.0 && v.is_finite());
        let (lo, hi) = vals.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        if !lo.is_finite() {
            return (-3.0, 0.0);
        }
        let (a, b) = (lo.log10().floor(), hi.log10().ceil());
        (a, if b > a { b } else { a + 1.0 })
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
        (380 * cols as u32, 260 * rows as u32 + 110)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (rows, cols) = self.grid();
        let titled = root.margin((10.0 * s) as u32, 0, 0, 0).titled(&self.title, font(18.0, s))?;
        let (w, h) = titled.dim_in_pixel();
        let bar_h = (64.0 * s) as u32;
        let (grid, bar) = titled.split_vertically(h - bar_h);
        let areas = grid.split_evenly((rows, cols));
        let (c0, c1) = self.scale();
        let colour = |v: f64| viridis(((v.log10() - c0) / (c1 - c0)).clamp(0.0, 1.0));
        let [ex0, ex1, ey0, ey1] = self.extent;
        let mm = |v: f64| 1e3 * v;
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
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("x (mm)")
                .y_desc("y (mm)")
                .label_style(font(11.0, s))
                .axis_desc_style(font(12.0, s))
                .draw()?;
            for c in &panel.cells {
                let i = xs.iter().position(|x| (x - c.x).abs() < 1e-12).expect("listed");
                let j = ys.iter().position(|y| (y - c.y).abs() < 1e-12).expect("listed");
                let (a, b) = bx[i];
                let (p, q) = by[j];
                let fill = match c.value {
                    Some(v) if v > 0.0 && v.is_finite() => colour(v),
                    _ => RGBColor(200, 200, 200),
                };
                chart.draw_series(std::iter::once(Rectangle::new([(mm(a), mm(p)), (mm(b), mm(q))], fill.filled())))?;
                chart.draw_series(std::iter::once(Rectangle::new([(mm(a), mm(p)), (mm(b), mm(q))], WHITE.stroke_width(s as u32))))?;
                chart.draw_series(std::iter::once(Circle::new((mm(c.x), mm(c.y)), (2.0 * s) as i32, WHITE.filled())))?;
                // Text and crosses at the cell's centre (a point on the face's edge or mid-plane
                // is at its cell's border).
                let centre = (mm(0.5 * (a + b)), mm(0.5 * (p + q)));
                let plot = chart.plotting_area();
                if c.failed {
                    draw_cross(plot, centre, (6.0 * s) as i32, RGBColor(230, 0, 0), (2.5 * s) as u32)?;
                } else if let Some(v) = c.value {
                    let t = if v >= 0.095 { format!("{:.0}", 100.0 * v) } else { format!("{:.1}", 100.0 * v) };
                    let dark = ((v.log10() - c0) / (c1 - c0)) < 0.55;
                    let style = font(9.5, s).color(if dark { &WHITE } else { &BLACK }).pos(plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Center,
                    ));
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
                        RGBColor(230, 0, 0).stroke_width((1.5 * s) as u32),
                    ))?;
                }
            }
        }
        // Colour bar.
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
        let decades = (c1 - c0).round() as i32;
        for k in 0..=decades {
            let x = (k as f64 / decades.max(1) as f64 * bw as f64) as i32;
            let v = 10f64.powf(c0 + k as f64);
            bar.draw(&Text::new(format!("{}%", sci(100.0 * v)), (x - (10.0 * s) as i32, bh + (4.0 * s) as i32), font(11.0, s)))?;
        }
        bar.draw(&Text::new(
            format!("{} (cell text: %; white dot: the contact point); red cross: failed; dashed red: hole below", self.quantity),
            ((bw as f64 * 0.02) as i32, bh + (20.0 * s) as i32),
            font(12.0, s),
        ))?;
        let _ = w;
        Ok(())
    }
}
