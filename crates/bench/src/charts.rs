//! The report's charts, each written as SVG and as PNG (twice the SVG's pixel size), sized and
//! lettered to stay legible at the width of one column of a two-column paper:
//! - [`Pareto`]: error against per-update cost, log-log, one point per method configuration,
//!   with the Pareto front and the 1 kHz line;
//! - [`ForceDepth`]: force against depth per indent load, the reference and each method;
//! - [`ErrorMap`]: the deformed render mesh coloured by the error, one panel per method.
//!
//! PNG text is drawn with the embedded DejaVu Sans font, so no system font is needed.

use std::path::Path;
use std::sync::Once;

use nalgebra::{Point3, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;

type Res = Result<(), Box<dyn std::error::Error>>;

const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Ten distinguishable colours (Tableau 10).
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of method `label` among `labels` (stable across a report's charts).
pub fn color_of(label: &str, labels: &[String]) -> RGBColor {
    let i = labels.iter().position(|l| l == label).unwrap_or(0);
    PALETTE[i % PALETTE.len()]
}

/// A figure drawable on any plotters backend at a size scale `s` (1 for SVG, 2 for PNG).
pub trait Figure {
    /// Size in SVG pixels.
    fn size(&self) -> (u32, u32);
    /// Draws on `root`, every length multiplied by `s`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static;
}

/// Writes `DIR/STEM.svg` and `DIR/STEM.png` (each through a temporary file, created with its
/// folder if needed).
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
    skelbench_scene::files::write_atomic(&dir.join(format!("{stem}.svg")), svg.as_bytes())?;
    let (pw, ph) = (2 * w, 2 * h);
    let mut buf = vec![0u8; (pw * ph * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (pw, ph)).into_drawing_area();
        root.fill(&WHITE)?;
        figure.draw(&root, 2.0)?;
        root.present()?;
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, pw, ph);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Balanced);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&buf)?;
        writer.finish()?;
    }
    skelbench_scene::files::write_atomic(&dir.join(format!("{stem}.png")), &bytes)?;
    Ok(())
}

/// The charts' text style at `size` points times the scale `s`.
pub fn font(size: f64, s: f64) -> TextStyle<'static> {
    (FONT, size * s).into_font().into()
}

/// `10^k` bounds around positive values, with a margin.
pub fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.filter(|v| *v > 0.0 && v.is_finite()).fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (1e-3, 1.0);
    }
    let lo = 10f64.powf((lo.log10() - 0.15).floor());
    let hi = 10f64.powf((hi.log10() + 0.15).ceil());
    (lo, if hi > lo { hi } else { lo * 10.0 })
}

/// A tick label: `0.01`, `1e-5`, `3e-4`.
pub fn sci(x: f64) -> String {
    if x <= 0.0 {
        return "0".into();
    }
    let e = x.log10().round() as i32;
    if (x / 10f64.powi(e) - 1.0).abs() < 1e-6 {
        match e {
            -2..=2 => format!("{x}"),
            _ => format!("1e{e}"),
        }
    } else {
        format!("{x:.0e}")
    }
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
}

/// Error against per-update cost, log-log, errors in percent; the Pareto front is drawn among
/// the points below the no-model line.
pub struct Pareto {
    /// Caption.
    pub title: String,
    /// The x axis (for example `p99.9 update time (s)`).
    pub x_label: String,
    /// The y axis, in percent (for example `relative L2 field error (%)`).
    pub y_label: String,
    /// The points.
    pub points: Vec<ParetoPoint>,
    /// Every method label of the report (for colours).
    pub labels: Vec<String>,
    /// The target (fraction) and its legend text, drawn as a dotted grey line, if any.
    pub target: Option<(f64, String)>,
    /// What predicting no motion scores (fraction), drawn as a dash-dotted blue line: a point
    /// on or above it is no better than no model.
    pub no_model: Option<f64>,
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

/// The marker of a family: circles, triangles, squares, in the order families first appear.
pub fn marker_kind(label: &str, labels: &[String]) -> usize {
    let family = |l: &str| l.split('/').next().unwrap_or("").to_string();
    let mut families: Vec<String> = Vec::new();
    for l in labels {
        let f = family(l);
        if !families.contains(&f) {
            families.push(f);
        }
    }
    families.iter().position(|f| *f == family(label)).unwrap_or(0) % 3
}

/// Draws the marker `kind` of [`marker_kind`] at `at`.
pub fn draw_marker<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    at: CT::From,
    kind: usize,
    size: i32,
    color: RGBColor,
) -> Res
where
    DB::ErrorType: 'static,
    CT::From: Clone,
{
    match kind {
        0 => area.draw(&Circle::new(at, size, color.filled()))?,
        1 => area.draw(&TriangleMarker::new(at, size + size / 3, color.filled()))?,
        _ => area.draw(&(EmptyElement::at(at) + Rectangle::new([(-size, -size), (size, size)], color.filled())))?,
    }
    Ok(())
}

impl Figure for Pareto {
    fn size(&self) -> (u32, u32) {
        (780, 480)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (w, _) = root.dim_in_pixel();
        let (plot, legend) = root.split_horizontally(w - (200.0 * s) as u32);
        let (x0, x1) = log_range(self.points.iter().map(|p| p.cost).chain([1e-3]));
        let pc = |f: f64| 100.0 * f;
        let (y0, y1) = log_range(self.points.iter().map(|p| pc(p.error)).chain(self.target.as_ref().map(|t| pc(t.0))).chain(self.no_model.map(pc)));
        let mut chart = ChartBuilder::on(&plot)
            .caption(&self.title, font(19.0, s))
            .margin((12.0 * s) as i32)
            .x_label_area_size((48.0 * s) as i32)
            .y_label_area_size((70.0 * s) as i32)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(font(15.0, s))
            .axis_desc_style(font(16.0, s))
            .x_label_formatter(&|x| sci(*x))
            .y_label_formatter(&|y| sci(*y))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        let budget = RGBColor(200, 0, 0);
        let grey = RGBColor(90, 90, 90);
        let blue = RGBColor(40, 70, 200);
        chart.draw_series(DashedLineSeries::new(vec![(1e-3, y0), (1e-3, y1)], (8.0 * s) as u32, (5.0 * s) as u32, budget.stroke_width((2.0 * s) as u32)))?;
        if let Some((t, _)) = &self.target {
            chart.draw_series(DashedLineSeries::new(vec![(x0, pc(*t)), (x1, pc(*t))], (3.0 * s) as u32, (4.0 * s) as u32, grey.stroke_width((1.5 * s) as u32)))?;
        }
        if let Some(z) = self.no_model {
            chart.draw_series(DashedLineSeries::new(vec![(x0, pc(z)), (x1, pc(z))], (12.0 * s) as u32, (4.0 * s) as u32, blue.stroke_width((1.5 * s) as u32)))?;
        }
        let pts: Vec<(f64, f64)> = self.points.iter().map(|p| (p.cost, pc(p.error))).collect();
        // The front is drawn among the informative points only: one on or above the no-model
        // line is no better than predicting no motion, whatever it costs.
        let informative: Vec<(f64, f64)> = pts.iter().copied().filter(|p| self.no_model.is_none_or(|z| p.1 < pc(z) * (1.0 - 1e-12))).collect();
        let front: Vec<(f64, f64)> = pareto_front(&informative).into_iter().map(|i| informative[i]).collect();
        if front.len() > 1 {
            let mut steps = Vec::new();
            for w in front.windows(2) {
                steps.push(w[0]);
                steps.push((w[1].0, w[0].1));
            }
            steps.push(*front.last().expect("non-empty"));
            chart.draw_series(LineSeries::new(steps, BLACK.stroke_width((1.5 * s) as u32)))?;
        }
        for &p in &front {
            chart.draw_series(std::iter::once(Circle::new(p, (10.0 * s) as i32, BLACK.stroke_width((1.5 * s) as u32))))?;
        }
        let r = (6.0 * s) as i32;
        let area = chart.plotting_area();
        for p in &self.points {
            draw_marker(area, (p.cost, pc(p.error).clamp(y0, y1)), marker_kind(&p.label, &self.labels), r, color_of(&p.label, &self.labels))?;
        }
        // The legend, beside the plot.
        let line_h = (22.0 * s) as i32;
        let mut y = (52.0 * s) as i32;
        let x = (8.0 * s) as i32;
        let tx = x + (30.0 * s) as i32;
        let text = |t: &str, y: i32| Text::new(t.to_string(), (tx, y - (8.0 * s) as i32), font(13.0, s));
        legend.draw(&PathElement::new(vec![(x, y), (x + (22.0 * s) as i32, y)], budget.stroke_width((2.0 * s) as u32)))?;
        legend.draw(&text("1 kHz budget (1 ms)", y))?;
        y += line_h;
        if let Some((_, t)) = &self.target {
            legend.draw(&PathElement::new(vec![(x, y), (x + (22.0 * s) as i32, y)], grey.stroke_width((1.5 * s) as u32)))?;
            legend.draw(&text(t, y))?;
            y += line_h;
        }
        if self.no_model.is_some() {
            legend.draw(&PathElement::new(vec![(x, y), (x + (22.0 * s) as i32, y)], blue.stroke_width((1.5 * s) as u32)))?;
            legend.draw(&text("no model (zero field)", y))?;
            y += line_h;
        }
        legend.draw(&Circle::new((x + (11.0 * s) as i32, y), (10.0 * s) as i32, BLACK.stroke_width((1.5 * s) as u32)))?;
        legend.draw(&text("Pareto front (below no model)", y))?;
        y += line_h + (6.0 * s) as i32;
        for p in &self.points {
            draw_marker(&legend, (x + (11.0 * s) as i32, y), marker_kind(&p.label, &self.labels), r, color_of(&p.label, &self.labels))?;
            legend.draw(&text(&p.label, y))?;
            y += line_h;
        }
        Ok(())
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

/// Force against depth, one panel per indent load, log-log.
pub struct ForceDepth {
    /// Caption.
    pub title: String,
    /// Panels.
    pub panels: Vec<ForcePanel>,
    /// Every method label (for colours).
    pub labels: Vec<String>,
}

impl Figure for ForceDepth {
    fn size(&self) -> (u32, u32) {
        (440 * self.panels.len().max(1) as u32, 440)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let titled = root.margin((10.0 * s) as u32, 0, 0, 0).titled(&self.title, font(20.0, s))?;
        let areas = titled.split_evenly((1, self.panels.len().max(1)));
        let all = self.panels.iter().flat_map(|p| p.reference.iter().chain(p.methods.iter().flat_map(|m| m.1.iter())));
        let (y0, y1) = log_range(all.map(|p| p.1));
        for (panel, area) in self.panels.iter().zip(&areas) {
            let depths = panel.reference.iter().chain(panel.methods.iter().flat_map(|m| m.1.iter())).map(|p| p.0);
            let (lo, hi) = depths.fold((f64::INFINITY, 0.0f64), |(a, b), d| (a.min(d), b.max(d)));
            let (x0, x1) = if lo.is_finite() && hi > lo { (lo / 1.15, hi * 1.15) } else { (1e-4, 1e-3) };
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.load, font(17.0, s))
                .margin((10.0 * s) as i32)
                .x_label_area_size((44.0 * s) as i32)
                .y_label_area_size((64.0 * s) as i32)
                .build_cartesian_2d((x0 * 1e3..x1 * 1e3).log_scale(), (y0..y1).log_scale())?;
            chart
                .configure_mesh()
                .x_desc("depth (mm)")
                .y_desc("|force| (N)")
                .label_style(font(14.0, s))
                .axis_desc_style(font(15.0, s))
                .x_label_formatter(&|x| sci(*x))
                .y_label_formatter(&|y| sci(*y))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()?;
            for (label, pts) in &panel.methods {
                let c = color_of(label, &self.labels);
                let data: Vec<(f64, f64)> = pts.iter().filter(|p| p.1 > 0.0).map(|p| (p.0 * 1e3, p.1)).collect();
                chart
                    .draw_series(LineSeries::new(data, c.stroke_width((2.0 * s) as u32)))?
                    .label(label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + (18.0 * s) as i32, y)], c.stroke_width((2.0 * s) as u32)));
            }
            let r = (5.0 * s) as i32;
            let data: Vec<(f64, f64)> = panel.reference.iter().map(|p| (p.0 * 1e3, p.1)).collect();
            chart.draw_series(LineSeries::new(data.clone(), BLACK.stroke_width((1.0 * s) as u32)))?;
            chart
                .draw_series(data.into_iter().map(|p| Circle::new(p, r, BLACK.filled())))?
                .label("reference (FEM)")
                .legend(move |(x, y)| Circle::new((x + (9.0 * s) as i32, y), r, BLACK.filled()));
            chart
                .configure_series_labels()
                .label_font(font(12.0, s))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(150, 150, 150))
                .position(SeriesLabelPosition::LowerRight)
                .draw()?;
        }
        Ok(())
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

/// One panel of an [`ErrorMap`]: a deformed surface and a value per vertex.
pub struct MapPanel {
    /// Title.
    pub title: String,
    /// Displacement per vertex (m).
    pub displacement: Vec<Vector3<f64>>,
    /// Value per vertex, coloured on `[0, vmax]`.
    pub value: Vec<f64>,
}

/// The render mesh, deformed (magnified) and coloured, seen from the front, left and above.
pub struct ErrorMap {
    /// Caption.
    pub title: String,
    /// Undeformed vertices (m).
    pub vertices: Vec<Point3<f64>>,
    /// Triangles.
    pub triangles: Vec<[usize; 3]>,
    /// Displacement magnification.
    pub magnification: f64,
    /// Top of the colour scale.
    pub vmax: f64,
    /// What the colour means.
    pub colorbar_label: String,
    /// Panels.
    pub panels: Vec<MapPanel>,
}

const MAP_COLS: usize = 3;

impl ErrorMap {
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = n.min(MAP_COLS);
        (n.div_ceil(cols), cols)
    }
}

impl Figure for ErrorMap {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (400 * cols as u32, 300 * rows as u32 + 120)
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
        // View: from the front (-y), left (-x) and above (+z).
        let view = Vector3::new(-0.35, -0.80, 0.48).normalize();
        let forward = -view;
        let right = forward.cross(&Vector3::z()).normalize();
        let up = right.cross(&forward);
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
        for (panel, area) in self.panels.iter().zip(&panels) {
            let (pw, ph) = area.dim_in_pixel();
            let title_h = 26.0 * s;
            let scale = ((pw as f64) / (a1 - a0)).min((ph as f64 - title_h) / (b1 - b0));
            let ox = 0.5 * (pw as f64 - scale * (a1 - a0));
            let oy = title_h + 0.5 * (ph as f64 - title_h - scale * (b1 - b0));
            let deformed: Vec<Point3<f64>> =
                self.vertices.iter().zip(&panel.displacement).map(|(p, u)| p + self.magnification * u).collect();
            let mut faces: Vec<(f64, usize, f64)> = Vec::with_capacity(self.triangles.len());
            for (t, tri) in self.triangles.iter().enumerate() {
                let [a, b, c] = tri.map(|i| deformed[i]);
                let n = (b - a).cross(&(c - a));
                let nn = n.norm();
                if nn == 0.0 || n.dot(&view) <= 0.0 {
                    continue;
                }
                let depth = (a.coords + b.coords + c.coords).dot(&view) / 3.0;
                let shade = 0.55 + 0.45 * (n.dot(&Vector3::new(-0.3, -0.5, 0.8).normalize()) / nn).max(0.0);
                faces.push((depth, t, shade));
            }
            faces.sort_by(|x, y| x.0.total_cmp(&y.0));
            for (_, t, shade) in faces {
                let tri = self.triangles[t];
                let v = tri.iter().map(|&i| panel.value[i]).sum::<f64>() / 3.0;
                let c = viridis(v / self.vmax);
                let c = RGBColor((c.0 as f64 * shade) as u8, (c.1 as f64 * shade) as u8, (c.2 as f64 * shade) as u8);
                let pts: Vec<(i32, i32)> = tri
                    .iter()
                    .map(|&i| {
                        let (a, b) = project(&deformed[i]);
                        ((ox + scale * (a - a0)).round() as i32, (oy + scale * (b1 - b)).round() as i32)
                    })
                    .collect();
                area.draw(&Polygon::new(pts, c.filled()))?;
            }
            area.draw(&Text::new(panel.title.clone(), ((8.0 * s) as i32, (4.0 * s) as i32), font(14.0, s)))?;
        }
        // Colour bar.
        let x0 = (0.15 * w as f64) as i32;
        let x1 = (0.85 * w as f64) as i32;
        let y0 = (8.0 * s) as i32;
        let y1 = (26.0 * s) as i32;
        let steps = 120;
        for k in 0..steps {
            let xa = x0 + (x1 - x0) * k / steps;
            let xb = x0 + (x1 - x0) * (k + 1) / steps;
            bar.draw(&Rectangle::new([(xa, y0), (xb, y1)], viridis((k as f64 + 0.5) / steps as f64).filled()))?;
        }
        bar.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(s.max(1.0) as u32)))?;
        for k in 0..=4 {
            let x = x0 + (x1 - x0) * k / 4;
            let v = self.vmax * k as f64 / 4.0;
            bar.draw(&Text::new(format!("{:.0}%", 100.0 * v), (x - (10.0 * s) as i32, y1 + (4.0 * s) as i32), font(13.0, s)))?;
        }
        bar.draw(&Text::new(self.colorbar_label.clone(), (x1 + (10.0 * s) as i32, y0), font(13.0, s)))?;
        Ok(())
    }
}

/// Grouped bars on a log axis in percent: one group per load step, one bar per part of the
/// error budget ([`crate::budget`]), with the no-model line at 100 %.
pub struct BudgetChart {
    /// Caption.
    pub title: String,
    /// The names of the bars of a group (the budget's parts), in order.
    pub series: Vec<String>,
    /// `(group label, one value per series: a fraction, or None)`.
    pub groups: Vec<(String, Vec<Option<f64>>)>,
}

impl Figure for BudgetChart {
    fn size(&self) -> (u32, u32) {
        (160 + 70 * self.groups.len().max(4) as u32, 470)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (w, _) = root.dim_in_pixel();
        let (plot, legend) = root.split_horizontally(w - (230.0 * s) as u32);
        let values = self.groups.iter().flat_map(|g| g.1.iter().flatten().map(|v| 100.0 * v));
        let (y0, y1) = log_range(values.chain([100.0]));
        let n = self.groups.len().max(1) as f64;
        let mut chart = ChartBuilder::on(&plot)
            .caption(&self.title, font(17.0, s))
            .margin((12.0 * s) as i32)
            .x_label_area_size((70.0 * s) as i32)
            .y_label_area_size((70.0 * s) as i32)
            .build_cartesian_2d(0.0..n, (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("relative error (%)")
            .label_style(font(12.0, s))
            .axis_desc_style(font(15.0, s))
            .y_label_formatter(&|y| sci(*y))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        let k = self.series.len().max(1) as f64;
        let width = 0.8 / k;
        for (g, (_, vals)) in self.groups.iter().enumerate() {
            for (j, v) in vals.iter().enumerate() {
                if let Some(v) = v {
                    let x0 = g as f64 + 0.1 + j as f64 * width;
                    let top = (100.0 * v).clamp(y0, y1);
                    chart.draw_series(std::iter::once(Rectangle::new([(x0, y0), (x0 + width * 0.92, top)], PALETTE[j % PALETTE.len()].filled())))?;
                }
            }
        }
        let blue = RGBColor(40, 70, 200);
        chart.draw_series(DashedLineSeries::new(vec![(0.0, 100.0), (n, 100.0)], (12.0 * s) as u32, (4.0 * s) as u32, blue.stroke_width((1.5 * s) as u32)))?;
        // The group labels, centred under each group.
        let style = font(12.0, s).pos(plotters::style::text_anchor::Pos::new(plotters::style::text_anchor::HPos::Center, plotters::style::text_anchor::VPos::Top));
        for (g, (label, _)) in self.groups.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(g as f64 + 0.5, y0));
            plot.draw(&Text::new(label.clone(), (px, py + (8.0 * s) as i32), style.clone()))?;
        }
        let line_h = (22.0 * s) as i32;
        let mut y = (52.0 * s) as i32;
        let x = (8.0 * s) as i32;
        let tx = x + (30.0 * s) as i32;
        for (j, name) in self.series.iter().enumerate() {
            legend.draw(&Rectangle::new([(x, y - (7.0 * s) as i32), (x + (20.0 * s) as i32, y + (7.0 * s) as i32)], PALETTE[j % PALETTE.len()].filled()))?;
            legend.draw(&Text::new(name.clone(), (tx, y - (8.0 * s) as i32), font(13.0, s)))?;
            y += line_h;
        }
        legend.draw(&PathElement::new(vec![(x, y), (x + (22.0 * s) as i32, y)], blue.stroke_width((1.5 * s) as u32)))?;
        legend.draw(&Text::new("no model (100 %)".to_string(), (tx, y - (8.0 * s) as i32), font(13.0, s)))?;
        Ok(())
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
}
