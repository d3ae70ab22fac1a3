//! The drawing rules of the figures for a paper ([`crate::plot_figures`]): a canvas measured
//! in points at print size ([`Preset`]), log axes with tick labels in plain units ([`LogAxis`]:
//! `0.2 0.5 1`, `1 µs 10 µs 1 ms`), direct labels that avoid each other ([`Labels`]), values
//! beyond an axis marked at its edge, and hatched bars.
//!
//! Every length here is in points of the printed figure; the SVG is drawn at [`UNITS_PER_PT`]
//! user units per point and declares its printed size (`width="252pt"`), so a reader scaling
//! the figure to its canvas sees the text at the preset's size.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::chart_axes::draw_marker;
use crate::chart_style::{Line, Marker};

/// A drawing result.
pub type Res = Result<(), Box<dyn std::error::Error>>;

/// SVG user units (and PNG pixels) per printed point: 4, so the PNG is 288 dpi.
pub const UNITS_PER_PT: f64 = 4.0;

/// plotters' font size over the em size it writes (`font-size = size / 1.24` in its SVG).
const PLOTTERS_EM: f64 = 1.24;

/// The size a figure is printed at, and its text size there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preset {
    /// The preset's name (`column`, `text`, `slide`): the default output folder's name.
    pub name: &'static str,
    /// Canvas width (pt).
    pub width: f64,
    /// Height of one plot panel (pt).
    pub height: f64,
    /// Text size (pt) of labels and ticks; titles are one point larger.
    pub text: f64,
}

/// The presets: `column` 3.5 in (252 pt), `text` 7 in (504 pt), `slide` 10 in x 5.6 in.
pub const PRESETS: [Preset; 3] = [
    Preset { name: "column", width: 252.0, height: 190.0, text: 8.0 },
    Preset { name: "text", width: 504.0, height: 260.0, text: 8.5 },
    Preset { name: "slide", width: 720.0, height: 403.0, text: 14.0 },
];

impl Preset {
    /// The preset called `name`.
    pub fn named(name: &str) -> Option<Preset> {
        PRESETS.into_iter().find(|p| p.name == name)
    }

    /// The preset's names.
    pub fn names() -> Vec<&'static str> {
        PRESETS.iter().map(|p| p.name).collect()
    }

    /// The smallest text drawn (pt): edge values and light annotations.
    pub fn small(&self) -> f64 {
        (self.text - 1.0).max(7.0)
    }
}

/// A canvas in points over a plotters drawing area.
pub struct Canvas<'a, DB: DrawingBackend> {
    /// The whole drawing area.
    pub root: &'a DrawingArea<DB, Shift>,
    /// Backend units per point.
    pub s: f64,
}

/// Where a text's anchor sits on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// Left end, vertical centre.
    Left,
    /// Right end, vertical centre.
    Right,
    /// Horizontal centre, top.
    Top,
    /// Horizontal centre, bottom.
    Bottom,
    /// Horizontal and vertical centre.
    Centre,
}

impl<DB: DrawingBackend> Canvas<'_, DB>
where
    DB::ErrorType: 'static,
{
    fn px(&self, (x, y): (f64, f64)) -> (i32, i32) {
        ((x * self.s).round() as i32, (y * self.s).round() as i32)
    }

    /// Text of `size` pt at `at`.
    pub fn text(&self, at: (f64, f64), text: &str, size: f64, color: RGBColor, anchor: Anchor) -> Res {
        let pos = match anchor {
            Anchor::Left => Pos::new(HPos::Left, VPos::Center),
            Anchor::Right => Pos::new(HPos::Right, VPos::Center),
            Anchor::Top => Pos::new(HPos::Center, VPos::Top),
            Anchor::Bottom => Pos::new(HPos::Center, VPos::Bottom),
            Anchor::Centre => Pos::new(HPos::Center, VPos::Center),
        };
        let style = TextStyle::from((crate::charts::FONT, size * PLOTTERS_EM * self.s).into_font()).color(&color).pos(pos);
        self.root.draw(&Text::new(text.to_string(), self.px(at), style))?;
        Ok(())
    }

    /// Text turned a quarter counter-clockwise (a y axis's title), centred at `at`.
    pub fn text_up(&self, at: (f64, f64), text: &str, size: f64) -> Res {
        let style = TextStyle::from((crate::charts::FONT, size * PLOTTERS_EM * self.s).into_font().transform(FontTransform::Rotate270)).pos(Pos::new(HPos::Center, VPos::Center));
        self.root.draw(&Text::new(text.to_string(), self.px(at), style))?;
        Ok(())
    }

    /// A polyline `width` pt wide, dashed by `dash` (on, off in pt; empty: solid).
    pub fn line(&self, pts: &[(f64, f64)], color: RGBColor, width: f64, dash: &[f64]) -> Res {
        let w = (width * self.s).round().max(1.0) as u32;
        if dash.len() < 2 {
            let p: Vec<(i32, i32)> = pts.iter().map(|&p| self.px(p)).collect();
            self.root.draw(&PathElement::new(p, color.stroke_width(w)))?;
            return Ok(());
        }
        let (on, off) = (dash[0].max(0.1), dash[1].max(0.1));
        for seg in pts.windows(2) {
            let (a, b) = (seg[0], seg[1]);
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let mut t = 0.0;
            while t < len {
                let t1 = (t + on).min(len);
                let at = |u: f64| (a.0 + (b.0 - a.0) * u / len, a.1 + (b.1 - a.1) * u / len);
                self.root.draw(&PathElement::new(vec![self.px(at(t)), self.px(at(t1))], color.stroke_width(w)))?;
                t = t1 + off;
            }
        }
        Ok(())
    }

    /// A guide line in the style table's `line`.
    pub fn guide(&self, pts: &[(f64, f64)], line: &Line, width: f64) -> Res {
        let dash: Vec<f64> = line.dash.iter().map(|&d| d as f64 * 0.5).collect();
        self.line(pts, line.color, width, &dash)
    }

    /// A filled polygon.
    pub fn polygon(&self, pts: &[(f64, f64)], color: RGBColor) -> Res {
        let p: Vec<(i32, i32)> = pts.iter().map(|&p| self.px(p)).collect();
        self.root.draw(&Polygon::new(p, color.filled()))?;
        Ok(())
    }

    /// A rectangle `[x0, x1] x [y0, y1]`, filled or outlined `width` pt wide.
    pub fn rect(&self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), color: RGBColor, fill: bool, width: f64) -> Res {
        let style = if fill { color.filled() } else { color.stroke_width((width * self.s).round().max(1.0) as u32) };
        self.root.draw(&Rectangle::new([self.px((x0, y0)), self.px((x1, y1))], style))?;
        Ok(())
    }

    /// `marker` of half-size `r` pt at `at`.
    pub fn marker(&self, at: (f64, f64), marker: Marker, r: f64, color: RGBColor) -> Res {
        draw_marker(self.root, self.px(at), marker, (r * self.s).round().max(1.0) as i32, color)
    }

    /// A small triangle at `at` pointing `dir` (`(0, 1)` down, `(0, -1)` up, `(1, 0)` right,
    /// `(-1, 0)` left): a value beyond the axis's end.
    pub fn arrow(&self, at: (f64, f64), dir: (f64, f64), r: f64, color: RGBColor) -> Res {
        let (dx, dy) = dir;
        let (nx, ny) = (-dy, dx);
        let tip = (at.0 + dx * r, at.1 + dy * r);
        let a = (at.0 - dx * r + nx * r, at.1 - dy * r + ny * r);
        let b = (at.0 - dx * r - nx * r, at.1 - dy * r - ny * r);
        self.polygon(&[tip, a, b], color)
    }

    /// Diagonal hatching of the rectangle `[x0, x1] x [y0, y1]`: lines `gap` pt apart, rising
    /// (`rising`) or falling.
    pub fn hatch(&self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), gap: f64, rising: bool, color: RGBColor) -> Res {
        let (w, h) = (x1 - x0, y1 - y0);
        let mut c = -h;
        while c < w {
            // The line x - x0 = c + t, y = y1 - t (rising) for t in [0, h], cut to the box.
            let t0 = (-c).max(0.0);
            let t1 = h.min(w - c);
            if t1 > t0 {
                let (a, b) = if rising { ((x0 + c + t0, y1 - t0), (x0 + c + t1, y1 - t1)) } else { ((x0 + c + t0, y0 + t0), (x0 + c + t1, y0 + t1)) };
                self.line(&[a, b], color, 0.5, &[])?;
            }
            c += gap;
        }
        Ok(())
    }
}

/// The unit a log axis's ticks are written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Seconds, written `1 µs`, `10 µs`, `1 ms`, `1 s`.
    Seconds,
    /// A plain number (the axis title names the unit): `0.2 0.5 1 10`.
    Plain,
    /// A count, thousands and millions as `k` and `M`: `20k 50k 100k 1M`.
    Count,
}

/// A count with `k`, `M`, `G` for thousands, millions, billions: `20k`, `1.5M`.
pub fn count(v: f64) -> String {
    let a = v.abs();
    let (k, u) = if a >= 1e9 {
        (1e-9, "G")
    } else if a >= 1e6 {
        (1e-6, "M")
    } else if a >= 1e3 {
        (1e-3, "k")
    } else {
        (1.0, "")
    };
    format!("{}{u}", plain(v * k))
}

/// A plain number to 3 significant digits without trailing zeros: `0.2`, `15`, `1000`.
pub fn plain(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if v.abs() >= 1e5 {
        format!("{v:.0e}")
    } else {
        s
    }
}

/// A time (s) in the unit that keeps it between 1 and 1000: `3 µs`, `1.5 ms`, `20 s`.
pub fn time(v: f64) -> String {
    let a = v.abs();
    let (k, u) = if a >= 1.0 {
        (1.0, "s")
    } else if a >= 1e-3 {
        (1e3, "ms")
    } else if a >= 1e-6 {
        (1e6, "µs")
    } else {
        (1e9, "ns")
    };
    format!("{} {u}", plain(v * k))
}

/// A value in `unit`.
pub fn value(v: f64, unit: Unit) -> String {
    match unit {
        Unit::Seconds => time(v),
        Unit::Plain => plain(v),
        Unit::Count => count(v),
    }
}

/// A logarithmic axis over `[lo, hi]` (`log10` of the values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogAxis {
    /// `log10` of the lower end.
    pub lo: f64,
    /// `log10` of the upper end.
    pub hi: f64,
    /// How the ticks are written.
    pub unit: Unit,
}

impl LogAxis {
    /// The axis around the positive finite `values`, widened by `margin` decades each side and
    /// to at least `min_span` decades.
    pub fn around(values: impl Iterator<Item = f64>, margin: f64, min_span: f64, unit: Unit) -> LogAxis {
        let (lo, hi) = values.filter(|v| *v > 0.0 && v.is_finite()).map(f64::log10).fold((f64::INFINITY, -f64::INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (mut lo, mut hi) = if lo.is_finite() { (lo - margin, hi + margin) } else { (-3.0, 0.0) };
        if hi - lo < min_span {
            let mid = 0.5 * (lo + hi);
            lo = mid - 0.5 * min_span;
            hi = mid + 0.5 * min_span;
        }
        // An end within 0.1 decade of a 1-2-5 value is moved out to it, so that the axis is
        // labelled at both ends where it nearly is.
        let nice = [1.0f64, 2.0, 5.0, 10.0].map(f64::log10);
        let below = nice.iter().map(|n| lo.floor() + n).filter(|v| *v <= lo + 1e-12).fold(f64::NEG_INFINITY, f64::max);
        let above = nice.iter().map(|n| hi.floor() + n).filter(|v| *v >= hi - 1e-12).fold(f64::INFINITY, f64::min);
        if lo - below < 0.1 {
            lo = below;
        }
        if above - hi < 0.1 {
            hi = above;
        }
        LogAxis { lo, hi, unit }
    }

    /// Where `v` falls: `Ok(log10 v)` inside, `Err(-1)` below, `Err(1)` above, `None` for no
    /// positive finite value.
    pub fn place(&self, v: f64) -> Option<Result<f64, i8>> {
        if !(v > 0.0 && v.is_finite()) {
            return None;
        }
        let l = v.log10();
        Some(if l < self.lo - 1e-9 {
            Err(-1)
        } else if l > self.hi + 1e-9 {
            Err(1)
        } else {
            Ok(l)
        })
    }

    /// The ticks `(log10 value, label)`: 1-2-5 within a span of up to 2.5 decades, 1-3 up to
    /// 4, every decade up to 6, every other one beyond.
    pub fn ticks(&self) -> Vec<(f64, String)> {
        let span = self.hi - self.lo;
        let level = if span <= 2.5 {
            0
        } else if span <= 4.0 {
            1
        } else if span <= 6.0 {
            2
        } else {
            3
        };
        self.ticks_at(level)
    }

    /// The ticks at a density `level`: 0 at 1-2-5, 1 at 1-3, 2 at every decade, 3 (or more) at
    /// every other decade.
    pub fn ticks_at(&self, level: usize) -> Vec<(f64, String)> {
        let mults: &[f64] = match level {
            0 => &[1.0, 2.0, 5.0],
            1 => &[1.0, 3.0],
            _ => &[1.0],
        };
        let step = if level >= 3 { 2 } else { 1 };
        let mut out = Vec::new();
        let (k0, k1) = (self.lo.floor() as i32 - 1, self.hi.ceil() as i32 + 1);
        for k in k0..=k1 {
            if step == 2 && k.rem_euclid(2) != 0 {
                continue;
            }
            for m in mults {
                let v = m * 10f64.powi(k);
                let l = v.log10();
                if l >= self.lo - 1e-9 && l <= self.hi + 1e-9 {
                    out.push((l, value(v, self.unit)));
                }
            }
        }
        out
    }
}

/// A plot rectangle in points and its two axes.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    /// Left, top (pt).
    pub x0: f64,
    /// Top (pt).
    pub y0: f64,
    /// Right (pt).
    pub x1: f64,
    /// Bottom (pt).
    pub y1: f64,
}

impl Frame {
    /// The x position of `t` on `[lo, hi]`.
    pub fn x(&self, t: f64, lo: f64, hi: f64) -> f64 {
        self.x0 + (self.x1 - self.x0) * (t - lo) / (hi - lo)
    }
    /// The y position of `t` on `[lo, hi]` (up).
    pub fn y(&self, t: f64, lo: f64, hi: f64) -> f64 {
        self.y1 - (self.y1 - self.y0) * (t - lo) / (hi - lo)
    }
}

/// Draws the frame and the ticks of `x` and `y` (either `None` for a linear axis drawn by the
/// caller), with the axis titles, in `size` pt text.
pub fn axes<DB: DrawingBackend>(c: &Canvas<'_, DB>, f: &Frame, x: Option<&LogAxis>, y: Option<&LogAxis>, x_title: &str, y_title: &str, size: f64) -> Res
where
    DB::ErrorType: 'static,
{
    c.rect((f.x0, f.y0), (f.x1, f.y1), BLACK, false, 0.6)?;
    let tick = 3.0;
    // The densest ticks whose labels keep apart: a gap of one character on x, a line on y.
    let fitting = |a: &LogAxis, along_x: bool| -> Vec<(f64, String)> {
        let first = a.ticks();
        let start = (0..4).find(|&l| a.ticks_at(l).len() <= first.len()).unwrap_or(0);
        for level in start..4 {
            let t = a.ticks_at(level);
            let clash = t.windows(2).any(|w| {
                if along_x {
                    let gap = f.x(w[1].0, a.lo, a.hi) - f.x(w[0].0, a.lo, a.hi);
                    gap < 0.5 * (text_width(&w[0].1, size) + text_width(&w[1].1, size)) + 0.6 * size
                } else {
                    f.y(w[0].0, a.lo, a.hi) - f.y(w[1].0, a.lo, a.hi) < 1.3 * size
                }
            });
            if !clash {
                return t;
            }
        }
        a.ticks_at(4)
    };
    if let Some(a) = x {
        for (t, label) in fitting(a, true) {
            let px = f.x(t, a.lo, a.hi);
            c.line(&[(px, f.y1), (px, f.y1 - tick)], BLACK, 0.6, &[])?;
            // A label that would run off the canvas's right edge is left out.
            if px + 0.5 * text_width(&label, size) > f.x1 + 0.5 * size {
                continue;
            }
            c.text((px, f.y1 + 2.0), &label, size, BLACK, Anchor::Top)?;
        }
    }
    // The x axis's first label, if at the left corner, keeps it: a y label there is left out.
    let corner = x.is_some_and(|a| fitting(a, true).first().is_some_and(|t| f.x(t.0, a.lo, a.hi) - f.x0 < 1.5 * size));
    if let Some(a) = y {
        for (t, label) in fitting(a, false) {
            let py = f.y(t, a.lo, a.hi);
            if corner && f.y1 - py < 0.8 * size {
                c.line(&[(f.x0, py), (f.x0 + tick, py)], BLACK, 0.6, &[])?;
                continue;
            }
            c.line(&[(f.x0, py), (f.x0 + tick, py)], BLACK, 0.6, &[])?;
            c.text((f.x0 - 2.0, py), &label, size, BLACK, Anchor::Right)?;
        }
    }
    c.text((0.5 * (f.x0 + f.x1), f.y1 + 3.0 + 1.25 * size), x_title, size, BLACK, Anchor::Top)?;
    c.text_up((f.x0 - 3.4 * size, 0.5 * (f.y0 + f.y1)), y_title, size)?;
    Ok(())
}

/// The width (pt) of `text` at `size` pt in DejaVu Sans, estimated (0.6 em a character).
pub fn text_width(text: &str, size: f64) -> f64 {
    0.6 * size * text.chars().count() as f64
}

/// Direct labels placed so that none overlaps another or a marked point: each tries right,
/// left, above and below its point and is dropped if none is free (the CSV still lists it).
#[derive(Debug, Default)]
pub struct Labels {
    boxes: Vec<[f64; 4]>,
}

impl Labels {
    /// Reserves the area of a marker at `at` of half-size `r`.
    pub fn occupy(&mut self, at: (f64, f64), r: f64) {
        self.boxes.push([at.0 - r, at.1 - r, at.0 + r, at.1 + r]);
    }

    /// Reserves a box `[x0, y0, x1, y1]` (a guide line's name).
    pub fn occupy_box(&mut self, b: [f64; 4]) {
        self.boxes.push(b);
    }

    /// Whether the box `b` lies inside `frame` and overlaps nothing reserved.
    pub fn fits(&self, b: [f64; 4], frame: &Frame) -> bool {
        let inside = b[0] >= frame.x0 + 1.0 && b[2] <= frame.x1 - 1.0 && b[1] >= frame.y0 + 1.0 && b[3] <= frame.y1 - 1.0;
        inside && self.boxes.iter().all(|o| b[2] <= o[0] || b[0] >= o[2] || b[3] <= o[1] || b[1] >= o[3])
    }

    /// The anchor point and side of a free place for `text` beside `at` (half-size `r` marker)
    /// inside `frame`, reserved; `None` if there is none.
    pub fn place(&mut self, at: (f64, f64), r: f64, text: &str, size: f64, frame: &Frame) -> Option<((f64, f64), Anchor)> {
        let w = text_width(text, size);
        let h = size * 1.1;
        let gap = r + 1.5;
        let tries = [
            ((at.0 + gap, at.1), Anchor::Left, [at.0 + gap, at.1 - 0.5 * h, at.0 + gap + w, at.1 + 0.5 * h]),
            ((at.0 - gap, at.1), Anchor::Right, [at.0 - gap - w, at.1 - 0.5 * h, at.0 - gap, at.1 + 0.5 * h]),
            ((at.0, at.1 - gap), Anchor::Bottom, [at.0 - 0.5 * w, at.1 - gap - h, at.0 + 0.5 * w, at.1 - gap]),
            ((at.0, at.1 + gap), Anchor::Top, [at.0 - 0.5 * w, at.1 + gap, at.0 + 0.5 * w, at.1 + gap + h]),
            ((at.0 + gap, at.1 - h), Anchor::Left, [at.0 + gap, at.1 - 1.5 * h, at.0 + gap + w, at.1 - 0.5 * h]),
            ((at.0 + gap, at.1 + h), Anchor::Left, [at.0 + gap, at.1 + 0.5 * h, at.0 + gap + w, at.1 + 1.5 * h]),
            ((at.0 - gap, at.1 - h), Anchor::Right, [at.0 - gap - w, at.1 - 1.5 * h, at.0 - gap, at.1 - 0.5 * h]),
            ((at.0 - gap, at.1 + h), Anchor::Right, [at.0 - gap - w, at.1 + 0.5 * h, at.0 - gap, at.1 + 1.5 * h]),
            ((at.0, at.1 - gap - h), Anchor::Bottom, [at.0 - 0.5 * w, at.1 - gap - 2.0 * h, at.0 + 0.5 * w, at.1 - gap - h]),
            ((at.0, at.1 + gap + h), Anchor::Top, [at.0 - 0.5 * w, at.1 + gap + h, at.0 + 0.5 * w, at.1 + gap + 2.0 * h]),
        ];
        for (p, anchor, b) in tries {
            let inside = b[0] >= frame.x0 + 1.0 && b[2] <= frame.x1 - 1.0 && b[1] >= frame.y0 + 1.0 && b[3] <= frame.y1 - 1.0;
            let free = self.boxes.iter().all(|o| b[2] <= o[0] || b[0] >= o[2] || b[3] <= o[1] || b[1] >= o[3]);
            if inside && free {
                self.boxes.push(b);
                return Some((p, anchor));
            }
        }
        None
    }
}

/// The light grey of the configurations not singled out.
pub const LIGHT: RGBColor = RGBColor(0xBB, 0xBB, 0xBB);
/// The colour of an outside entry (a method run by another tool): a purple no built family
/// uses.
pub const OUTSIDE: RGBColor = RGBColor(0x6A, 0x3D, 0x9A);
/// The marker of an outside entry.
pub const OUTSIDE_MARKER: Marker = Marker::Star;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_plain_units() {
        let a = LogAxis { lo: (0.15f64).log10(), hi: 1.1f64.log10(), unit: Unit::Plain };
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["0.2", "0.5", "1"]);
        let a = LogAxis { lo: -6.0, hi: -3.0, unit: Unit::Seconds };
        let t: Vec<String> = a.ticks_at(2).into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["1 µs", "10 µs", "100 µs", "1 ms"]);
        // Three decades: 1-3 by default.
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["1 µs", "3 µs", "10 µs", "30 µs", "100 µs", "300 µs", "1 ms"]);
        assert_eq!(plain(1000.0), "1000");
        assert_eq!(plain(0.02), "0.02");
        assert_eq!(time(1.5e-3), "1.5 ms");
        assert_eq!(count(2e4), "20k");
        assert_eq!(count(1e6), "1M");
        assert_eq!(count(150.0), "150");
    }

    #[test]
    fn an_axis_places_values_beyond_its_ends() {
        let a = LogAxis::around([1e-3, 1e-2].into_iter(), 0.1, 0.5, Unit::Plain);
        assert!(a.place(1e-5).unwrap().is_err());
        assert_eq!(a.place(1e-5).unwrap(), Err(-1));
        assert_eq!(a.place(1.0).unwrap(), Err(1));
        assert!(a.place(3e-3).unwrap().is_ok());
        assert!(a.place(0.0).is_none());
    }

    #[test]
    fn labels_do_not_overlap() {
        let f = Frame { x0: 0.0, y0: 0.0, x1: 200.0, y1: 200.0 };
        let mut l = Labels::default();
        let placed: Vec<_> = (0..12).map_while(|_| l.place((50.0, 50.0), 2.0, "frame/corrected", 8.0, &f)).collect();
        println!("{} labels placed around one point: {placed:?}", placed.len());
        assert!(placed.len() >= 3 && placed.len() < 12, "{} placed", placed.len());
        for (i, a) in l.boxes.iter().enumerate() {
            for b in &l.boxes[i + 1..] {
                assert!(a[2] <= b[0] || a[0] >= b[2] || a[3] <= b[1] || a[1] >= b[3], "{a:?} overlaps {b:?}");
            }
        }
    }
}
