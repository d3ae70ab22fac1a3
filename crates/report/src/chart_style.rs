//! The one chart style of skelbench: a method's colour and marker from `chart_style.toml`
//! (embedded at build time), the same on every chart and the same as the Python side
//! (`fem_reference/fem_reference/chart_style.py`).
//!
//! A label `FAMILY/CONFIG` (family: the text before the first `/`, or the whole label) resolves
//! as follows:
//! - listed family, listed config: the family's `hue` at the config's `shade`, the config's
//!   `marker`;
//! - listed family, unlisted config: the family's hue (shade 0) and
//!   `fallback_markers[fnv1a64(label) % len]`;
//! - unlisted family: `fallback_hues[fnv1a64(family) % len]` and
//!   `fallback_markers[fnv1a64(label) % len]`.
//!
//! Shade `s > 0` darkens each channel, `c -> round(c 0.78^s)`; `s < 0` lightens it,
//! `c -> round(255 - (255 - c) 0.78^|s|)`; rounding is half away from zero.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use plotters::style::RGBColor;
use serde::Deserialize;

/// The style table, as committed.
pub const TABLE: &str = include_str!("../chart_style.toml");

/// The factor of one shade step (22 % toward black or white).
pub const SHADE_STEP: f64 = 0.78;

/// A point marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    Circle,
    /// Filled square.
    Square,
    /// Filled triangle, apex up.
    Triangle,
    /// Filled diamond.
    Diamond,
    /// Diagonal cross (stroked).
    Cross,
    /// Upright plus (stroked).
    Plus,
    /// Filled five-pointed star.
    Star,
    /// Filled triangle, apex down (also the mark of a zero drawn at a log axis's floor).
    TriangleDown,
}

impl Marker {
    /// The table's name of the marker.
    pub fn name(self) -> &'static str {
        match self {
            Marker::Circle => "circle",
            Marker::Square => "square",
            Marker::Triangle => "triangle",
            Marker::Diamond => "diamond",
            Marker::Cross => "cross",
            Marker::Plus => "plus",
            Marker::Star => "star",
            Marker::TriangleDown => "triangle_down",
        }
    }

    fn parse(name: &str) -> Option<Marker> {
        [
            Marker::Circle,
            Marker::Square,
            Marker::Triangle,
            Marker::Diamond,
            Marker::Cross,
            Marker::Plus,
            Marker::Star,
            Marker::TriangleDown,
        ]
        .into_iter()
        .find(|m| m.name() == name)
    }
}

/// A resolved style: colour and marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Style {
    /// sRGB colour.
    pub color: RGBColor,
    /// Marker.
    pub marker: Marker,
}

/// A guide line of the table's `[lines]`: colour and dash pattern (on, off in px; empty =
/// solid).
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// sRGB colour.
    pub color: RGBColor,
    /// Dash pattern `[on, off]` in SVG pixels, empty for solid.
    pub dash: Vec<u32>,
}

#[derive(Deserialize)]
struct RawConfig {
    shade: i32,
    marker: String,
}

#[derive(Deserialize)]
struct RawFamily {
    hue: String,
    #[serde(default)]
    configs: BTreeMap<String, RawConfig>,
}

#[derive(Deserialize)]
struct RawLine {
    color: String,
    #[serde(default)]
    dash: Vec<u32>,
}

#[derive(Deserialize)]
struct RawTable {
    version: u32,
    fallback_markers: Vec<String>,
    fallback_hues: Vec<String>,
    #[serde(default)]
    lines: BTreeMap<String, RawLine>,
    #[serde(default)]
    families: BTreeMap<String, RawFamily>,
}

struct Family {
    hue: RGBColor,
    configs: BTreeMap<String, (i32, Marker)>,
}

/// The parsed style table.
pub struct Table {
    fallback_markers: Vec<Marker>,
    fallback_hues: Vec<RGBColor>,
    lines: BTreeMap<String, Line>,
    families: BTreeMap<String, Family>,
}

/// `#RRGGBB` (either case) as a colour.
pub fn parse_hex(s: &str) -> Option<RGBColor> {
    let h = s.strip_prefix('#')?;
    if h.len() != 6 || !h.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
    Some(RGBColor(c(0)?, c(2)?, c(4)?))
}

/// The colour as `#RRGGBB`, upper case.
pub fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// FNV-1a, 64 bit (offset basis `0xcbf29ce484222325`, prime `0x100000001b3`) over the UTF-8
/// bytes of `s`.
pub fn fnv1a64(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// `c` at shade `s`: darker for `s > 0` (`round(c 0.78^s)`), lighter for `s < 0`
/// (`round(255 - (255 - c) 0.78^|s|)`), rounded half away from zero. The factor is `powf`, the
/// C library's `pow`, as Python's `**` on floats.
pub fn shade(c: RGBColor, s: i32) -> RGBColor {
    let f = SHADE_STEP.powf(s.unsigned_abs() as f64);
    let ch = |v: u8| -> u8 {
        let v = v as f64;
        let out = if s >= 0 { v * f } else { 255.0 - (255.0 - v) * f };
        out.round().clamp(0.0, 255.0) as u8
    };
    RGBColor(ch(c.0), ch(c.1), ch(c.2))
}

impl Table {
    /// Parses a style table; the error names the field.
    pub fn parse(text: &str) -> Result<Table, String> {
        let raw: RawTable = toml::from_str(text).map_err(|e| format!("chart_style.toml: {}", e.message()))?;
        if raw.version != 1 {
            return Err(format!("chart_style.toml: version {} (this build reads version 1)", raw.version));
        }
        let marker = |field: &str, name: &str| Marker::parse(name).ok_or_else(|| format!("chart_style.toml: {field}: unknown marker {name:?}"));
        let colour = |field: &str, s: &str| parse_hex(s).ok_or_else(|| format!("chart_style.toml: {field}: {s:?} is not #RRGGBB"));
        let fallback_markers = raw.fallback_markers.iter().enumerate().map(|(i, m)| marker(&format!("fallback_markers[{i}]"), m)).collect::<Result<Vec<_>, _>>()?;
        let fallback_hues = raw.fallback_hues.iter().enumerate().map(|(i, h)| colour(&format!("fallback_hues[{i}]"), h)).collect::<Result<Vec<_>, _>>()?;
        if fallback_markers.is_empty() || fallback_hues.is_empty() {
            return Err("chart_style.toml: fallback_markers and fallback_hues must not be empty".into());
        }
        let mut lines = BTreeMap::new();
        for (name, l) in raw.lines {
            lines.insert(name.clone(), Line { color: colour(&format!("lines.{name}.color"), &l.color)?, dash: l.dash });
        }
        let mut families = BTreeMap::new();
        for (name, f) in raw.families {
            let hue = colour(&format!("families.{name}.hue"), &f.hue)?;
            let mut configs = BTreeMap::new();
            for (c, rc) in f.configs {
                configs.insert(c.clone(), (rc.shade, marker(&format!("families.{name}.configs.{c}.marker"), &rc.marker)?));
            }
            families.insert(name, Family { hue, configs });
        }
        Ok(Table { fallback_markers, fallback_hues, lines, families })
    }

    /// The style of `label` by the rules of the module.
    pub fn style(&self, label: &str) -> Style {
        let (family, config) = match label.split_once('/') {
            Some((f, c)) => (f, Some(c)),
            None => (label, None),
        };
        let fallback_marker = || self.fallback_markers[(fnv1a64(label) % self.fallback_markers.len() as u64) as usize];
        match self.families.get(family) {
            Some(f) => match config.and_then(|c| f.configs.get(c)) {
                Some(&(s, marker)) => Style { color: shade(f.hue, s), marker },
                None => Style { color: f.hue, marker: fallback_marker() },
            },
            None => Style { color: self.fallback_hues[(fnv1a64(family) % self.fallback_hues.len() as u64) as usize], marker: fallback_marker() },
        }
    }

    /// Every listed label `FAMILY/CONFIG`, in table order.
    pub fn labels(&self) -> Vec<String> {
        self.families.iter().flat_map(|(f, fam)| fam.configs.keys().map(move |c| format!("{f}/{c}"))).collect()
    }

    /// The guide line `name` if the table has it.
    pub fn line_if_any(&self, name: &str) -> Option<Line> {
        self.lines.get(name).cloned()
    }

    /// The guide line `name` (`reference`, `no_model`, `budget_1khz`, `target`), black and
    /// solid if the table lacks it.
    pub fn line(&self, name: &str) -> Line {
        self.lines.get(name).cloned().unwrap_or(Line { color: RGBColor(0, 0, 0), dash: Vec::new() })
    }
}

/// The committed table, parsed once (it is checked by this module's tests, so a broken table
/// fails the build's tests, not a run).
pub fn table() -> &'static Table {
    static TABLE_PARSED: OnceLock<Table> = OnceLock::new();
    TABLE_PARSED.get_or_init(|| Table::parse(TABLE).expect("the embedded chart_style.toml parses (tested)"))
}

/// The style of `label` in the committed table.
pub fn style(label: &str) -> Style {
    table().style(label)
}

/// The guide line `name` of the committed table.
pub fn line(name: &str) -> Line {
    table().line(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_table_parses_and_lists_labels() {
        let t = Table::parse(TABLE).unwrap();
        let labels = t.labels();
        assert!(labels.contains(&"frame/corrected".to_string()), "{labels:?}");
        assert!(labels.len() >= 29, "{} labels", labels.len());
    }

    #[test]
    fn fnv1a64_known_values() {
        // FNV-1a 64 of the empty string is the offset basis; of "a", the published test vector
        // 0xaf63dc4c8601ec8c (Fowler, Noll, Vo: the FNV test suite).
        assert_eq!(fnv1a64(""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64("a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64("foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn shade_worked_by_hand() {
        // frame's hue #0072B2 = (0, 114, 178).
        // Shade 1: 0.78 * (0, 114, 178) = (0, 88.92, 138.84) -> (0, 89, 139) = #00598B.
        assert_eq!(hex(shade(RGBColor(0, 114, 178), 1)), "#00598B");
        // Shade 2: 0.6084 * (0, 114, 178) = (0, 69.36, 108.30) -> (0, 69, 108) = #00456C.
        assert_eq!(hex(shade(RGBColor(0, 114, 178), 2)), "#00456C");
        // Shade -1: 255 - 0.78 * (255, 141, 77) = 255 - (198.9, 109.98, 60.06)
        //   = (56.1, 145.02, 194.94) -> (56, 145, 195) = #3891C3.
        assert_eq!(hex(shade(RGBColor(0, 114, 178), -1)), "#3891C3");
        // Shade -2: 255 - 0.6084 * (255, 141, 77) = 255 - (155.142, 85.784, 46.847)
        //   = (99.858, 169.216, 208.153) -> (100, 169, 208) = #64A9D0.
        assert_eq!(hex(shade(RGBColor(0, 114, 178), -2)), "#64A9D0");
        // Shade 0 is the hue itself.
        assert_eq!(shade(RGBColor(0, 114, 178), 0), RGBColor(0, 114, 178));
    }

    #[test]
    fn a_listed_label() {
        // frame/corrected: hue #0072B2, shade 1, square.
        let s = style("frame/corrected");
        assert_eq!(hex(s.color), "#00598B");
        assert_eq!(s.marker, Marker::Square);
        // frame/paper: shade 0, circle.
        assert_eq!(style("frame/paper"), Style { color: RGBColor(0, 114, 178), marker: Marker::Circle });
    }

    #[test]
    fn an_unlisted_config_takes_the_family_hue_and_a_hashed_marker() {
        let t = table();
        let label = "frame/not-a-config";
        let s = t.style(label);
        assert_eq!(s.color, RGBColor(0, 114, 178));
        let k = (fnv1a64(label) % 7) as usize;
        let expected = ["circle", "square", "triangle", "diamond", "cross", "plus", "star"][k];
        assert_eq!(s.marker.name(), expected);
    }

    #[test]
    fn an_unlisted_family_takes_a_hashed_hue_and_marker() {
        let t = table();
        for label in ["mine/one", "mine/two", "solo"] {
            let family = label.split('/').next().unwrap();
            let s = t.style(label);
            let hues = ["#999999", "#882255", "#44AA99", "#332288"];
            assert_eq!(hex(s.color), hues[(fnv1a64(family) % 4) as usize], "{label}");
            let markers = ["circle", "square", "triangle", "diamond", "cross", "plus", "star"];
            assert_eq!(s.marker.name(), markers[(fnv1a64(label) % 7) as usize], "{label}");
        }
        // Same family, same hue.
        assert_eq!(t.style("mine/one").color, t.style("mine/two").color);
    }

    #[test]
    fn a_listed_family_of_a_small_table() {
        let t = Table::parse(
            "version = 1\nfallback_markers = [\"star\"]\nfallback_hues = [\"#102030\"]\n[families.a]\nhue = \"#FF8000\"\n[families.a.configs]\nb = { shade = -3, marker = \"triangle_down\" }\n",
        )
        .unwrap();
        // Shade -3: 0.78^3 = 0.474552; 255 - (0, 127, 255) * 0.474552 = (255, 194.732, 133.989)
        // -> (255, 195, 134) = #FFC386.
        assert_eq!(t.style("a/b"), Style { color: RGBColor(255, 195, 134), marker: Marker::TriangleDown });
        assert_eq!(t.style("a/c"), Style { color: RGBColor(255, 128, 0), marker: Marker::Star });
        assert_eq!(t.style("z/c"), Style { color: RGBColor(16, 32, 48), marker: Marker::Star });
    }

    #[test]
    fn a_bad_table_is_one_line_naming_the_field() {
        let e = Table::parse("version = 1\nfallback_markers = [\"blob\"]\nfallback_hues = [\"#000000\"]\n").err().unwrap();
        assert!(e.contains("fallback_markers[0]") && !e.contains('\n'), "{e}");
        let e = Table::parse("version = 1\nfallback_markers = [\"star\"]\nfallback_hues = [\"#00000\"]\n").err().unwrap();
        assert!(e.contains("fallback_hues[0]"), "{e}");
    }
}
