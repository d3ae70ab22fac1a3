//! The drawing rules every chart of skelbench shares:
//! - logarithmic axes are linear axes over `log10` of the values, labelled `10⁻³`-style at each
//!   decade ([`pow10`], [`log_label`]), with minor ticks at 2..9 times each decade
//!   ([`minor_ticks`]);
//! - a zero (or negative) value on a log axis is drawn at the axis floor with the ▼ marker
//!   ([`on_log`]), never dropped, and flagged in the chart's CSV;
//! - legends stand beside the plotting area, in as many columns as they need ([`Legend`]),
//!   never over data;
//! - colour bars end on round 1-2-5 values ([`ceil_125`], [`floor_125`]); a bar whose top
//!   saturates reads `≥ X` there, and the saturated cells are outlined;
//! - markers of [`crate::chart_style`] drawn by [`draw_marker`].

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart_style::{Line, Marker, Style};
use crate::charts::font;

type Res = Result<(), Box<dyn std::error::Error>>;

/// A 2-D chart over `f64` axes (logarithmic ones as `log10` of the values).
pub type Chart2d<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// `10^k` written with superscript digits: `10⁻³`, `10⁰`, `10²`.
pub fn pow10(k: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if k < 0 {
        s.push('⁻');
    }
    for d in k.unsigned_abs().to_string().bytes() {
        s.push(SUP[(d - b'0') as usize]);
    }
    s
}

/// The tick label at `v = log10(value)`: [`pow10`] at a whole decade, nothing between.
pub fn log_label(v: f64) -> String {
    let k = v.round();
    if (v - k).abs() < 1e-6 {
        pow10(k as i32)
    } else {
        String::new()
    }
}

/// The number of tick labels that puts one at each decade of `[lo, hi]` (`log10` units).
pub fn decade_labels(lo: f64, hi: f64) -> usize {
    ((hi.floor() - lo.ceil()).max(0.0) as usize) + 1
}

/// `log10` bounds around the positive finite values: whole decades, with a margin of 0.15
/// decade, at least one decade; `(-3, 0)` if there is none.
pub fn decade_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.filter(|v| *v > 0.0 && v.is_finite()).fold((f64::INFINITY, -f64::INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (-3.0, 0.0);
    }
    let a = (lo.log10() - 0.15).floor();
    let b = (hi.log10() + 0.15).ceil();
    (a, if b > a { b } else { a + 1.0 })
}

/// A value placed on a log axis whose floor is `floor` (`log10` units): `(log10 v, false)` for
/// a positive finite `v`, `(floor, true)` for zero or a negative (drawn there with ▼), `None`
/// for no value or a non-finite one.
pub fn on_log(v: Option<f64>, floor: f64) -> Option<(f64, bool)> {
    match v {
        Some(x) if x.is_finite() && x > 0.0 => Some((x.log10().max(floor), false)),
        Some(x) if x.is_finite() => Some((floor, true)),
        _ => None,
    }
}

/// The smallest 1-2-5 value (`1, 2, 5 × 10^k`) at or above `x > 0`.
pub fn ceil_125(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return 1.0;
    }
    let e = x.log10().floor();
    for k in [e - 1.0, e, e + 1.0] {
        for m in [1.0, 2.0, 5.0] {
            let v = m * 10f64.powf(k);
            if v >= x * (1.0 - 1e-12) {
                return v;
            }
        }
    }
    10f64.powf(e + 1.0)
}

/// The largest 1-2-5 value at or below `x > 0`.
pub fn floor_125(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return 1.0;
    }
    let e = x.log10().floor();
    for k in [e + 1.0, e, e - 1.0] {
        for m in [5.0, 2.0, 1.0] {
            let v = m * 10f64.powf(k);
            if v <= x * (1.0 + 1e-12) {
                return v;
            }
        }
    }
    10f64.powf(e - 1.0)
}

/// The 1-2-5 values in `[lo, hi]` (for the ticks of a colour bar).
pub fn ticks_125(lo: f64, hi: f64) -> Vec<f64> {
    let mut out = Vec::new();
    if !(lo > 0.0 && hi >= lo) {
        return out;
    }
    let mut k = lo.log10().floor() as i32;
    while 10f64.powi(k) <= hi * (1.0 + 1e-12) {
        for m in [1.0, 2.0, 5.0] {
            let v = m * 10f64.powi(k);
            if v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12) {
                out.push(v);
            }
        }
        k += 1;
    }
    out
}

/// A percentage for a tick or a colour bar: `0.5 %`, `20 %`, `100 %`.
pub fn percent(v: f64) -> String {
    let s = if v >= 10.0 || v == 0.0 {
        format!("{v:.0}")
    } else {
        let t = format!("{v:.3}");
        t.trim_end_matches('0').trim_end_matches('.').to_owned()
    };
    format!("{s} %")
}

/// Minor ticks (2..9 times each decade, drawn inward from the axis) and a faint grid line at
/// each decade, on the logarithmic axes of `chart` (`log_x`, `log_y`).
pub fn minor_ticks<DB: DrawingBackend>(chart: &mut Chart2d<'_, DB>, log_x: bool, log_y: bool, s: f64) -> Res
where
    DB::ErrorType: 'static,
{
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let area = chart.plotting_area();
    let (px, py) = area.get_pixel_range();
    let (w, h) = ((px.end - px.start).max(1) as f64, (py.end - py.start).max(1) as f64);
    let grey = RGBColor(90, 90, 90).stroke_width(s.max(1.0) as u32);
    let grid = RGBColor(232, 232, 232).stroke_width(s.max(1.0) as u32);
    let minors = |lo: f64, hi: f64| -> Vec<(f64, bool)> {
        let mut v = Vec::new();
        let mut k = lo.floor() as i32 - 1;
        while (k as f64) <= hi {
            for m in 1..10 {
                let t = k as f64 + (m as f64).log10();
                if t >= lo && t <= hi {
                    v.push((t, m == 1));
                }
            }
            k += 1;
        }
        v
    };
    if log_x {
        let len = 5.0 * s / h * (yr.end - yr.start);
        for (t, decade) in minors(xr.start, xr.end) {
            if decade {
                area.draw(&PathElement::new(vec![(t, yr.start), (t, yr.end)], grid))?;
            } else {
                area.draw(&PathElement::new(vec![(t, yr.start), (t, yr.start + len)], grey))?;
            }
        }
    }
    if log_y {
        let len = 5.0 * s / w * (xr.end - xr.start);
        for (t, decade) in minors(yr.start, yr.end) {
            if decade {
                area.draw(&PathElement::new(vec![(xr.start, t), (xr.end, t)], grid))?;
            } else {
                area.draw(&PathElement::new(vec![(xr.start, t), (xr.start + len, t)], grey))?;
            }
        }
    }
    Ok(())
}

/// Labels 2 and 5 times each decade (`2×10^k`, `5×10^k`) under a log x axis spanning `[lo, hi]` (`log10` units) of
/// under two decades, where the decade labels alone would be one or two; drawn on `root`, the
/// figure's whole area.
pub fn between_decades<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, chart: &Chart2d<'_, DB>, lo: f64, hi: f64, s: f64) -> Res
where
    DB::ErrorType: 'static,
{
    if hi - lo >= 2.0 {
        return Ok(());
    }
    let (bx, by) = root.get_base_pixel();
    let y_floor = chart.y_range().start;
    let style = font(13.0, s).pos(plotters::style::text_anchor::Pos::new(plotters::style::text_anchor::HPos::Center, plotters::style::text_anchor::VPos::Top));
    let mut k = lo.floor() as i32;
    while k as f64 <= hi {
        for m in [2.0f64, 5.0] {
            let t = k as f64 + m.log10();
            if t >= lo && t <= hi {
                let (px, py) = chart.backend_coord(&(t, y_floor));
                // written as the decades are, `2×10⁻¹` rather than `0.2`
                let text = format!("{m}×{}", pow10(k));
                root.draw(&Text::new(text, (px - bx, py - by + (6.0 * s) as i32), style.clone()))?;
            }
        }
        k += 1;
    }
    Ok(())
}

/// Draws `marker` of half-size `size` px centred at `at`, filled with `color` (stroked for the
/// cross and the plus).
pub fn draw_marker<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(area: &DrawingArea<DB, CT>, at: CT::From, marker: Marker, size: i32, color: RGBColor) -> Res
where
    DB::ErrorType: 'static,
    CT::From: Clone,
{
    let r = size.max(1);
    let fill = color.filled();
    let stroke = color.stroke_width((r / 3).max(2) as u32);
    let at = || EmptyElement::at(at.clone());
    let poly = |pts: Vec<(f64, f64)>| Polygon::new(pts.into_iter().map(|(x, y)| ((x * r as f64).round() as i32, (y * r as f64).round() as i32)).collect::<Vec<_>>(), fill);
    match marker {
        Marker::Circle => area.draw(&(at() + Circle::new((0, 0), r, fill)))?,
        Marker::Square => {
            let q = (r as f64 * 0.85).round() as i32;
            area.draw(&(at() + Rectangle::new([(-q, -q), (q, q)], fill)))?
        }
        Marker::Triangle => area.draw(&(at() + poly(vec![(0.0, -1.2), (1.1, 0.75), (-1.1, 0.75)])))?,
        Marker::TriangleDown => area.draw(&(at() + poly(vec![(0.0, 1.2), (1.1, -0.75), (-1.1, -0.75)])))?,
        Marker::Diamond => area.draw(&(at() + poly(vec![(0.0, -1.25), (1.0, 0.0), (0.0, 1.25), (-1.0, 0.0)])))?,
        Marker::Star => {
            let pts = (0..10)
                .map(|i| {
                    let a = std::f64::consts::PI * (i as f64) / 5.0;
                    let rr = if i % 2 == 0 { 1.3 } else { 0.55 };
                    (rr * a.sin(), -rr * a.cos())
                })
                .collect();
            area.draw(&(at() + poly(pts)))?
        }
        Marker::Cross => {
            let q = r;
            area.draw(&(at() + PathElement::new(vec![(-q, -q), (q, q)], stroke)))?;
            area.draw(&(at() + PathElement::new(vec![(-q, q), (q, -q)], stroke)))?
        }
        Marker::Plus => {
            let q = (r as f64 * 1.2).round() as i32;
            area.draw(&(at() + PathElement::new(vec![(-q, 0), (q, 0)], stroke)))?;
            area.draw(&(at() + PathElement::new(vec![(0, -q), (0, q)], stroke)))?
        }
    }
    Ok(())
}

/// Draws a polyline in pixel coordinates with the dash pattern `dash` (`[on, off]` px times
/// `s`; empty: solid).
pub fn dashed_path<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, pts: &[(i32, i32)], color: RGBColor, dash: &[u32], width: f64, s: f64) -> Res
where
    DB::ErrorType: 'static,
{
    let style = color.stroke_width((width * s).round().max(1.0) as u32);
    if dash.len() < 2 || dash[0] == 0 {
        area.draw(&PathElement::new(pts.to_vec(), style))?;
        return Ok(());
    }
    let (on, off) = (dash[0] as f64 * s, dash[1] as f64 * s);
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
        let len = (dx * dx + dy * dy).sqrt();
        let mut t = 0.0;
        while t < len {
            let e = (t + on).min(len);
            let p = |u: f64| ((a.0 as f64 + dx * u / len).round() as i32, (a.1 as f64 + dy * u / len).round() as i32);
            area.draw(&PathElement::new(vec![p(t), p(e)], style))?;
            t = e + off;
        }
    }
    Ok(())
}

/// A dashed line in data coordinates, with the pattern of a [`Line`] of the style table.
pub fn guide_line<DB: DrawingBackend>(chart: &mut Chart2d<'_, DB>, pts: Vec<(f64, f64)>, line: &Line, width: f64, s: f64) -> Res
where
    DB::ErrorType: 'static,
{
    let style = line.color.stroke_width((width * s).round().max(1.0) as u32);
    if line.dash.len() < 2 || line.dash[0] == 0 {
        chart.draw_series(LineSeries::new(pts, style))?;
    } else {
        chart.draw_series(DashedLineSeries::new(pts, (line.dash[0] as f64 * s) as u32, (line.dash[1] as f64 * s) as u32, style))?;
    }
    Ok(())
}

/// What a legend entry shows before its text.
#[derive(Debug, Clone)]
pub enum Swatch {
    /// A method's marker (with a short line through it when `line`).
    Method(Style, bool),
    /// A guide line.
    Line(Line, f64),
    /// A filled box (a bar's colour).
    Bar(RGBColor),
    /// An open black ring (the Pareto front).
    Ring,
    /// A red cross (a failed point).
    Failed,
    /// A ▼ at the axis floor (a zero on a log axis).
    Floor,
}

/// A legend: entries stacked in columns beside (or below) the plotting area.
pub struct Legend {
    /// `(swatch, text)` per entry.
    pub entries: Vec<(Swatch, String)>,
}

/// The height of one legend entry (SVG px).
pub const LEGEND_LINE: f64 = 20.0;
/// The width of one legend column (SVG px).
pub const LEGEND_COL: f64 = 210.0;

impl Legend {
    /// The number of columns needed for the entries in `height` SVG px (below a top margin of
    /// 40 px).
    pub fn columns(&self, height: f64) -> usize {
        let per = (((height - 50.0) / LEGEND_LINE).floor() as usize).max(1);
        self.entries.len().div_ceil(per).max(1)
    }

    /// The width the legend needs beside a plot of `height` SVG px.
    pub fn width(&self, height: f64) -> u32 {
        (self.columns(height) as f64 * LEGEND_COL) as u32
    }

    /// Draws the legend into `area` (its own area, beside the plots), at scale `s`.
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (_, h) = area.dim_in_pixel();
        let per = (((h as f64 / s - 50.0) / LEGEND_LINE).floor() as usize).max(1);
        let line_h = LEGEND_LINE * s;
        for (i, (swatch, text)) in self.entries.iter().enumerate() {
            let col = i / per;
            let row = i % per;
            let x = (8.0 * s + col as f64 * LEGEND_COL * s) as i32;
            let y = (40.0 * s + row as f64 * line_h) as i32;
            let cx = x + (11.0 * s) as i32;
            let r = (5.0 * s) as i32;
            match swatch {
                Swatch::Method(st, line) => {
                    if *line {
                        area.draw(&PathElement::new(vec![(x, y), (x + (22.0 * s) as i32, y)], st.color.stroke_width((1.5 * s) as u32)))?;
                    }
                    draw_marker(area, (cx, y), st.marker, r, st.color)?;
                }
                Swatch::Line(l, wd) => dashed_path(area, &[(x, y), (x + (22.0 * s) as i32, y)], l.color, &l.dash, *wd, s)?,
                Swatch::Bar(c) => area.draw(&Rectangle::new([(x, y - (6.0 * s) as i32), (x + (22.0 * s) as i32, y + (6.0 * s) as i32)], c.filled()))?,
                Swatch::Ring => area.draw(&Circle::new((cx, y), (8.0 * s) as i32, BLACK.stroke_width((1.5 * s) as u32)))?,
                Swatch::Failed => draw_marker(area, (cx, y), Marker::Cross, r, RGBColor(230, 0, 0))?,
                Swatch::Floor => draw_marker(area, (cx, y), Marker::TriangleDown, r, RGBColor(60, 60, 60))?,
            }
            let max_chars = ((LEGEND_COL - 36.0) / 6.6) as usize;
            let t: String = if text.chars().count() > max_chars { text.chars().take(max_chars - 1).chain(['…']).collect() } else { text.clone() };
            area.draw(&Text::new(t, (x + (28.0 * s) as i32, y - (7.0 * s) as i32), font(12.0, s)))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn superscript_decades() {
        assert_eq!(pow10(-3), "10⁻³");
        assert_eq!(pow10(0), "10⁰");
        assert_eq!(pow10(12), "10¹²");
        assert_eq!(log_label(-2.0), "10⁻²");
        assert_eq!(log_label(-2.5), "");
        assert_eq!(decade_labels(-3.0, 1.0), 5);
    }

    #[test]
    fn one_two_five() {
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        for (x, up, down) in [(0.37, 0.5, 0.2), (0.5, 0.5, 0.5), (0.51, 1.0, 0.5), (1.7, 2.0, 1.0), (23.0, 50.0, 20.0), (0.0099, 0.01, 0.005)] {
            assert!(near(ceil_125(x), up), "ceil_125({x}) = {}", ceil_125(x));
            assert!(near(floor_125(x), down), "floor_125({x}) = {}", floor_125(x));
        }
        let t = ticks_125(0.01, 0.5);
        let want = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5];
        assert_eq!(t.len(), want.len(), "{t:?}");
        assert!(t.iter().zip(want).all(|(a, b)| near(*a, b)), "{t:?}");
    }

    #[test]
    fn zero_goes_to_the_floor() {
        assert_eq!(on_log(Some(0.0), -3.0), Some((-3.0, true)));
        assert_eq!(on_log(Some(-1.0), -3.0), Some((-3.0, true)));
        assert_eq!(on_log(Some(0.01), -3.0), Some((-2.0, false)));
        assert_eq!(on_log(None, -3.0), None);
        assert_eq!(on_log(Some(f64::NAN), -3.0), None);
    }

    #[test]
    fn legend_wraps_into_columns() {
        let l = Legend { entries: (0..30).map(|i| (Swatch::Bar(RGBColor(0, 0, 0)), format!("m{i}"))).collect() };
        // 480 px: (480 - 50) / 20 = 21 per column, so 30 entries take two.
        assert_eq!(l.columns(480.0), 2);
        assert_eq!(l.width(480.0), 420);
    }
}
