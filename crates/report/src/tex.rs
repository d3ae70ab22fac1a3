//! Tables as LaTeX, for a paper: booktabs rules (`\toprule`, `\midrule`, `\bottomrule`), the
//! units in the column heads as on the HTML page, numeric columns right-aligned, and a table of
//! more than [`crate::html::FOLD_ROWS`] rows, or taller than most of a page, as a `longtable`
//! (it breaks across pages).
//!
//! Every table fits the text width of a standard `article` at 10 pt (345 pt, [`PORTRAIT_PT`]):
//! it shows the columns a paper needs ([`defaults`], the leading ones that fit; every column
//! stays in the CSV files), it is set `\small`, its heads are stacked over lines where one line
//! each would not fit, a text column too wide for the page wraps, and it is set `\footnotesize`
//! where `\small` would not fit; leading scene and load columns become a row in italics above
//! their group of rows. The widths are estimated from the fonts' TFM metrics ([`Font::width`]).
//! A landscape variant with more columns ([`Variant::Landscape`], 550 pt, [`LANDSCAPE_PT`]) is
//! written beside it, in `tables/landscape/NAME.tex`, inside a `landscape` environment
//! (`pdflscape`).
//!
//! A column's numbers are written in one notation with the three significant digits of
//! [`crate::units::number`]: fixed (`527,000`, `70,400`, thousands separated by commas) where
//! every value of the column lies from 0.001 to 999,999, else scientific in every cell
//! (`5.27e5`, `7.04e4`). The caption is a sentence saying what the table shows, then which
//! columns are shown, then every mark and abbreviation the table holds.
//!
//! A file is a fragment for `\input`; it needs `\usepackage{booktabs}` and, for a long table,
//! `\usepackage{longtable}`, and for a landscape one `\usepackage{pdflscape}` (its first line
//! says which). Text is escaped: `\ { } [ ] _ % & # $ ~ ^ < > | "`, and the non-ASCII
//! characters of the tables (µ, ≥, ±, ×, ...) as LaTeX commands, so the file compiles with
//! pdflatex as well as with LuaLaTeX.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::contents::Contents;
use crate::error::Result;
use crate::report::{NO_MODEL_MARK, WITHIN};
use skelbench_scene::files::write_atomic;

use crate::html::FOLD_ROWS;
use crate::table::Table;

/// The text width of a standard `article` at 10 pt (pt).
pub const PORTRAIT_PT: f64 = 345.0;
/// The text height of a standard `article` at 10 pt (pt): the width of a landscape page.
pub const LANDSCAPE_PT: f64 = 550.0;
/// The space between two columns, each side (pt; LaTeX's default is 6 pt).
const TABCOLSEP_PT: f64 = 4.0;
/// The share of the width the estimate may fill: the estimate takes the fonts' own widths
/// ([`Font::width`]) but not the few characters taken from other fonts exactly.
const FILL: f64 = 0.98;
/// The narrowest a wrapped text column is made (pt).
const MIN_WRAP_PT: f64 = 60.0;

/// `s` escaped for LaTeX text mode; a span between backticks in `\texttt`.
pub fn escape(s: &str) -> String {
    let parts: Vec<&str> = s.split('`').collect();
    let mut out = plain(parts[0]);
    for (i, p) in parts.iter().enumerate().skip(1) {
        if i % 2 == 1 && i + 1 < parts.len() {
            let _ = write!(out, "\\texttt{{{}}}", plain(p));
        } else {
            if i % 2 == 1 {
                out.push('\'');
            }
            out += &plain(p);
        }
    }
    out
}

fn plain(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut previous = ' ';
    for c in s.chars() {
        match c {
            '\\' => out += "\\textbackslash{}",
            '{' => out += "\\{",
            '}' => out += "\\}",
            // Brackets in braces: a `[` after `\\` would be read as the row's optional argument.
            '[' => out += "{[}",
            ']' => out += "{]}",
            // A star in braces: `*` after `\\` would be read as its star form.
            '*' => out += "{*}",
            // No `--` or `---` ligature between two hyphens of a name.
            '-' if previous == '-' => out += "{}-",
            // A glyph, not `\\_`'s rule: the PDF's text then reads `_` (a name copied from it works).
            '_' => out += "{\\ttfamily\\char95}",
            '%' => out += "\\%",
            '&' => out += "\\&",
            '#' => out += "\\#",
            '$' => out += "\\$",
            '~' => out += "\\textasciitilde{}",
            '^' => out += "\\textasciicircum{}",
            '<' => out += "\\textless{}",
            '>' => out += "\\textgreater{}",
            '|' => out += "\\textbar{}",
            // A straight double quote (OT1 has none in the text fonts; `\textquotedbl` is T1's).
            '"' => out += "{\\ttfamily\\char34}",
            '\n' | '\r' | '\t' => out.push(' '),
            'µ' | 'μ' => out += "\\ensuremath{\\mu}",
            'ν' => out += "\\ensuremath{\\nu}",
            '≥' => out += "\\ensuremath{\\geq}",
            '≤' => out += "\\ensuremath{\\leq}",
            '±' => out += "\\ensuremath{\\pm}",
            '×' => out += "\\ensuremath{\\times}",
            '·' => out += "\\ensuremath{\\cdot}",
            '−' => out += "\\ensuremath{-}",
            '→' => out += "\\ensuremath{\\to}",
            '†' => out += "\\ensuremath{^\\dagger}",
            'Σ' => out += "\\ensuremath{\\Sigma}",
            '²' => out += "\\textsuperscript{2}",
            '³' => out += "\\textsuperscript{3}",
            '–' => out += "--",
            '—' => out += "---",
            '‘' | '’' => out.push('\''),
            '“' => out += "``",
            '”' => out += "''",
            '…' => out += "\\dots{}",
            '°' => out += "\\ensuremath{^\\circ}",
            c if c.is_ascii_control() => out.push('?'),
            c if c.is_ascii() => out.push(c),
            _ => out.push('?'),
        }
        previous = c;
    }
    out
}

/// A cell of a numeric column, read back from its text.
#[derive(Debug, Clone, PartialEq)]
enum Cell {
    /// A number (its text as written), with a mark before (`FAIL `) or after (` *`).
    Number { prefix: String, text: String, value: f64, suffix: String },
    /// [`WITHIN`] `(≤ X %)`: below twice the reference's resolution `X`.
    Within { bound: Cell2 },
    /// `-`, `n/a` or nothing.
    Neutral(String),
    /// Anything else.
    Text(String),
}

/// The bound of a [`Cell::Within`]: its text and value.
#[derive(Debug, Clone, PartialEq)]
struct Cell2 {
    text: String,
    value: f64,
}

fn number_text(s: &str) -> Option<f64> {
    let ok = !s.is_empty() && s.chars().all(|c| c.is_ascii_digit() || ".-+e".contains(c)) && s.chars().any(|c| c.is_ascii_digit());
    ok.then(|| s.parse::<f64>().ok()).flatten().filter(|x| x.is_finite())
}

fn read_cell(cell: &str) -> Cell {
    let c = cell.trim();
    if matches!(c, "" | "-" | "n/a") {
        return Cell::Neutral(c.to_owned());
    }
    if let Some(rest) = c.strip_prefix(WITHIN) {
        let inner = rest.trim().strip_prefix("(≤").and_then(|r| r.strip_suffix("%)")).map(str::trim);
        if let Some(value) = inner.and_then(number_text) {
            return Cell::Within { bound: Cell2 { text: inner.unwrap_or_default().to_owned(), value } };
        }
    }
    let (prefix, body) = match c.strip_prefix("FAIL") {
        Some(b) => ("FAIL ".to_owned(), b.trim()),
        None => (String::new(), c),
    };
    let mark = format!(" {NO_MODEL_MARK}");
    let (body, suffix) = match body.strip_suffix(&mark) {
        Some(b) => (b.trim(), mark.clone()),
        None => (body, String::new()),
    };
    match number_text(body) {
        Some(value) => Cell::Number { prefix, text: body.to_owned(), value, suffix },
        None => Cell::Text(cell.to_owned()),
    }
}

/// The notation of a column's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Notation {
    /// Without an exponent, thousands separated (`527,000`).
    Fixed,
    /// With an exponent, three significant digits (`5.27e5`).
    Scientific,
}

impl Notation {
    /// The notation of a column holding `values`: fixed where every non-zero magnitude lies
    /// from 0.001 to 999,999.
    fn of(values: impl IntoIterator<Item = f64>) -> Notation {
        let fixed = values.into_iter().map(f64::abs).filter(|a| *a > 0.0).all(|a| (1e-3..999_999.5).contains(&a));
        if fixed { Notation::Fixed } else { Notation::Scientific }
    }

    /// `text` (a number as [`crate::units::number`] or the tables write it, worth `value`) in
    /// this notation.
    fn display(self, text: &str, value: f64) -> String {
        match self {
            Notation::Scientific if value == 0.0 => "0".to_owned(),
            Notation::Scientific => format!("{value:.2e}"),
            // A decimal written with more digits (a force as `-2.0000`) gets three significant
            // ones as well; an integer (a count) stays as it is.
            Notation::Fixed if text.contains(['e', '.']) => thousands(&fixed_digits(value)),
            Notation::Fixed => thousands(text),
        }
    }
}

/// A number as LaTeX: its sign a minus, not a hyphen.
fn minus(n: &str) -> String {
    match n.strip_prefix('-') {
        Some(rest) => format!("\\ensuremath{{-}}{rest}"),
        None => n.to_owned(),
    }
}

/// `s` with every number of more than three significant digits in it (a word such as
/// `10.70786159568766`, or one in parentheses or before a comma) written with three
/// ([`crate::units::number`]): the numbers in a failure's cause (a column headed `cause` or
/// `causes`).
fn round_numbers(s: &str) -> String {
    s.split(' ')
        .map(|word| {
            let start = word.find(|c: char| c != '(').unwrap_or(word.len());
            let end = word.rfind(|c: char| !",;:)".contains(c)).map_or(start, |i| i + 1).max(start);
            let core = &word[start..end];
            let digits = core.split(['e', 'E']).next().unwrap_or_default().chars().filter(char::is_ascii_digit).collect::<String>();
            let significant = digits.trim_start_matches('0').len();
            match number_text(core) {
                Some(x) if significant > 3 && (core.contains('.') || core.contains('e')) => format!("{}{}{}", &word[..start], crate::units::number(x), &word[end..]),
                _ => word.to_owned(),
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// `x` without an exponent with three significant digits (`150000`, `0.00450`).
fn fixed_digits(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return "0".to_owned();
    }
    let exponent = x.abs().log10().floor() as i32;
    let decimals = (2 - exponent).max(0) as usize;
    format!("{x:.decimals$}")
}

/// `s` (digits, a point and decimals) with its integer part separated in thousands by commas
/// from 10,000 on (`70,400`; `6000` stays).
fn thousands(s: &str) -> String {
    let (sign, rest) = s.strip_prefix('-').map_or(("", s), |r| ("-", r));
    let (int, frac) = rest.split_once('.').map_or((rest, None), |(i, f)| (i, Some(f)));
    if int.len() < 5 || !int.chars().all(|c| c.is_ascii_digit()) {
        return s.to_owned();
    }
    let mut out = String::new();
    for (k, c) in int.chars().enumerate() {
        if k > 0 && (int.len() - k) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    match frac {
        Some(f) => format!("{sign}{out}.{f}"),
        None => format!("{sign}{out}"),
    }
}

/// Which page a table is set for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// The text width of a portrait page, [`PORTRAIT_PT`].
    Portrait,
    /// A landscape page ([`LANDSCAPE_PT`]), in a `landscape` environment.
    Landscape,
}

impl Variant {
    /// The width a table of this variant must fit (pt).
    pub fn width_pt(self) -> f64 {
        match self {
            Variant::Portrait => PORTRAIT_PT,
            Variant::Landscape => LANDSCAPE_PT,
        }
    }
}

/// The name of a column by which `--columns` chooses it: its head without the unit, in lower
/// case, every run of other characters than letters and digits one `_` (`rel. L2, mean (%)`:
/// `rel_l2_mean`; `p99.9 update (µs)`: `p99_9_update`).
pub fn column_key(head: &str) -> String {
    let name = match head.rfind(" (") {
        Some(i) if head.ends_with(')') && i > 0 => &head[..i],
        _ => head,
    };
    let mut out = String::new();
    for c in name.chars() {
        if c.is_alphanumeric() {
            out.extend(c.to_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_owned()
}

/// The column names of `t` ([`column_key`]), made unique by a suffix `_2`, `_3`, ...
pub fn column_keys(t: &Table) -> Vec<String> {
    let mut keys: Vec<String> = Vec::new();
    for h in &t.header {
        let k = column_key(h);
        let mut unique = k.clone();
        let mut n = 2;
        while keys.contains(&unique) {
            unique = format!("{k}_{n}");
            n += 1;
        }
        keys.push(unique);
    }
    keys
}

/// The columns a paper needs of the table `name`, per variant (column names, [`column_key`]),
/// of which the leading ones that fit the page are shown; `None` for a table without a chosen
/// set (a method table other than the error budget), whose leading columns are shown, as many
/// as fit.
pub fn defaults(name: &str, variant: Variant) -> Option<&'static [&'static str]> {
    let portrait = variant == Variant::Portrait;
    Some(match name {
        "verdict" if portrait => &["scene", "use", "chosen", "its_p99_9", "binding_metric", "binding_margin"],
        "verdict" => &[
            "scene",
            "use",
            "chosen",
            "its_p99_9",
            "its_worst_rel_l2",
            "its_worst_dent",
            "its_worst_force",
            "its_worst_stiffness",
            "binding_metric",
            "binding_margin",
            "runner_up",
        ],
        "headline" if portrait => &["scene", "method", "rel_l2_mean", "dent_rel_l2_mean", "force_error_mean_over_indents", "stiffness_error_mean", "p99_9_update"],
        "headline" => &[
            "scene",
            "method",
            "rel_l2_mean",
            "rel_l2_worst_step",
            "dent_rel_l2_mean",
            "force_error_mean_over_indents",
            "stiffness_error_mean",
            "p99_9_update",
            "median_update",
            "precompute",
            "memory",
            "meets",
        ],
        "no_model" if portrait => &["scene", "load", "depth", "rel_l2", "dent_rel_l2", "far_field", "force_error", "stiffness_error"],
        "no_model" => &["scene", "load", "depth", "rel_l2", "dent_rel_l2", "far_field", "max_peak", "contact", "anchor", "force_error", "stiffness_error"],
        "calibration" if portrait => &["scene", "calibrated", "held_out_rel_l2_base", "held_out_rel_l2_calibrated", "held_out_force_error_base", "held_out_force_error_calibrated"],
        "calibration" => &[
            "scene",
            "calibrated",
            "fit",
            "modulus_factor_s",
            "train_loads",
            "held_out_rel_l2_base",
            "held_out_rel_l2_calibrated",
            "held_out_force_error_base",
            "held_out_force_error_calibrated",
        ],
        "latency" if portrait => &["scene", "method", "median", "p99", "p99_9", "max", "1_khz_at_p99_9"],
        "latency" => &["scene", "method", "timed_updates", "failed_updates", "median", "p99", "p99_9", "p99_9_95_interval", "max", "rate", "1_khz_at_p99_9", "counted_flops_per_update"],
        "budget" if portrait => &["scene", "reading", "load", "depth", "model_rel_l2", "with_the_reference_force_rel_l2", "interpolation_floor_rel_l2", "skeleton_anchors"],
        "budget" => &[
            "scene",
            "reading",
            "load",
            "depth",
            "model_rel_l2",
            "model_dent",
            "with_the_reference_force_rel_l2",
            "with_the_reference_force_dent",
            "interpolation_floor_rel_l2",
            "interpolation_floor_dent",
            "skeleton_anchors",
            "skeleton_reference_force",
            "contact_point",
        ],
        "failures" if portrait => &["scene", "method", "load", "step", "cause"],
        "failures" => &["scene", "method", "stage", "load", "step", "cause"],
        "steps" if portrait => &["scene", "load", "depth", "method", "rel_l2", "dent_rel_l2", "force_error", "stiffness_error"],
        "steps" => &["scene", "load", "depth", "method", "role", "rel_l2", "dent_rel_l2", "far_field", "anchor", "force", "reference_force", "force_error", "stiffness_error"],
        _ => return None,
    })
}

/// What the table `name` shows, as the first sentence of its caption; `None` for a method
/// table (its title and the first sentence of its note say it).
fn what(name: &str) -> Option<&'static str> {
    Some(match name {
        "verdict" => "The verdict per scene and use: the cheapest method configuration that meets every target of the use (hand: force and stiffness errors; eye: relative L2 field and dent errors; both: all four) at every load step within the use's update budget, with its p99.9 update time and the metric it meets with the least margin.",
        "headline" => "Accuracy and cost of every method configuration per scene: the relative L2 field error over the render surface and over the dent, the force and stiffness errors, each averaged over the load steps, and the time of an update.",
        "no_model" => "What predicting no motion and no force scores at each load step, computed from the reference alone; a method must do better to count.",
        "calibration" => "The calibrated configurations per scene: the fitted parameters and the relative L2 field and force errors on the held-out loads, without (base) and with the calibration.",
        "latency" => "The time of one update of every method configuration per scene, over the scripted probe trajectory, and whether its p99.9 is within the 1 ms haptic budget.",
        "failures" => "Every failure of the run, with the stage, load case and step it happened at and its cause.",
        "steps" => "The errors of every method configuration at every load step of every scene.",
        _ => return None,
    })
}

/// The marks a table may hold and what they mean, explained in the caption where a shown cell
/// holds them.
const DAGGER: &str = "†";

/// The abbreviations of the heads, explained in the caption where a shown head holds them.
const ABBREVIATIONS: [(&str, &str); 9] = [
    ("rel. L2", "rel. L2: relative L2 field error over the render surface, area-weighted, sqrt(Σ a |u_M − u_R|² / Σ a |u_R|²) (predicting no motion scores 100 %)"),
    ("dent", "dent: the same over the vertices whose reference displacement is at least 10 % of its peak"),
    ("p99.9", "p99, p99.9: the 99th and 99.9th percentiles of the update time"),
    ("1 kHz", "1 kHz at p99.9: the p99.9 update within 1 ms"),
    ("(pp)", "pp: percentage points"),
    ("max / peak", "max / peak: the largest vertex error over the peak reference displacement"),
    ("RMS / peak", "RMS / peak, v1: the first format version's unweighted vertex RMS over the peak"),
    ("held-out", "held-out: the loads not used to calibrate"),
    ("flops", "counted flops: the method's own count of floating-point operations"),
];

/// The column indices of `t` named `keys`, or the unknown name with the known ones.
fn indices(t: &Table, keys: &[&str]) -> std::result::Result<Vec<usize>, String> {
    let known = column_keys(t);
    keys.iter().map(|k| known.iter().position(|n| n == k).ok_or_else(|| k.to_string())).collect()
}

/// A column as it is set.
#[derive(Debug, Clone)]
struct Column {
    /// Right-aligned numbers.
    numeric: bool,
    /// The cells as LaTeX.
    cells: Vec<String>,
    /// The cells as set, in plain text (for their widths).
    plain: Vec<String>,
    /// The head's text.
    head: String,
}

/// Whether a column's (unescaped) cells read as numbers: at least one number, and nothing else
/// but marked numbers and empty cells.
fn read_column(t: &Table, j: usize) -> (bool, Vec<Cell>) {
    let cells: Vec<Cell> = t.rows.iter().map(|r| read_cell(r.get(j).map_or("", String::as_str))).collect();
    let numeric = cells.iter().any(|c| matches!(c, Cell::Number { .. } | Cell::Within { .. })) && cells.iter().all(|c| !matches!(c, Cell::Text(_)));
    (numeric, cells)
}

/// The marks found in a table's shown cells.
#[derive(Debug, Default, Clone, Copy)]
struct Marks {
    no_model: bool,
    within: bool,
    dash: bool,
    na: bool,
    fail: bool,
    busy: bool,
    chosen: bool,
}

fn column(t: &Table, j: usize, marks: &mut Marks) -> Column {
    let (numeric, cells) = read_column(t, j);
    let head = t.header[j].clone();
    let mut out = Column { numeric, cells: Vec::new(), plain: Vec::new(), head };
    let values = cells.iter().filter_map(|c| match c {
        Cell::Number { value, .. } => Some(*value),
        Cell::Within { bound } => Some(bound.value),
        _ => None,
    });
    let notation = Notation::of(values.collect::<Vec<_>>());
    for (c, raw) in cells.iter().zip(t.rows.iter().map(|r| r.get(j).map_or("", String::as_str))) {
        let (tex, plain_text) = match c {
            Cell::Number { prefix, text, value, suffix } if numeric => {
                marks.no_model |= !suffix.is_empty();
                marks.fail |= !prefix.is_empty();
                let n = notation.display(text, *value);
                let s = format!("{}{}{}", escape(prefix), minus(&n), if suffix.is_empty() { String::new() } else { format!("\\,{}", escape(suffix.trim())) });
                (s, format!("{prefix}{}{suffix}", n.replace('-', "−")))
            }
            Cell::Within { bound } if numeric => {
                marks.within = true;
                let n = notation.display(&bound.text, bound.value);
                (format!("\\ensuremath{{\\leq}}{}\\ensuremath{{^\\dagger}}", minus(&n)), format!("≤{}†", n.replace('-', "−")))
            }
            Cell::Neutral(s) => {
                marks.dash |= s == "-";
                marks.na |= s == "n/a";
                (escape(s), s.clone())
            }
            _ => {
                marks.busy |= raw.contains("(busy machine)");
                marks.chosen |= raw.split(" / ").any(|p| p == "chosen") && out.head.starts_with("meets");
                marks.within |= raw.contains(WITHIN);
                marks.no_model |= raw.ends_with(&format!(" {NO_MODEL_MARK}"));
                // Only a cause's numbers are rounded: a name (an outside entry's) is data.
                let text = if !numeric && out.head.starts_with("cause") { round_numbers(raw) } else { raw.to_owned() };
                (escape(&text), text)
            }
        };
        out.plain.push(plain_text);
        out.cells.push(tex);
    }
    out
}

/// The head of a column split over lines: the name's words wrapped at `width` pt, the unit
/// (a trailing `(...)`) on its own line.
fn head_lines(head: &str, width: f64, font: Font) -> Vec<String> {
    let (name, unit) = match head.rfind(" (") {
        Some(i) if head.ends_with(')') && i > 0 => (&head[..i], Some(&head[i + 1..])),
        _ => (head, None),
    };
    let mut lines: Vec<String> = Vec::new();
    for w in name.split(' ') {
        match lines.last_mut() {
            Some(l) if font.width(&format!("{l} {w}")) <= width => {
                l.push(' ');
                l.push_str(w);
            }
            _ => lines.push(w.to_owned()),
        }
    }
    if let Some(u) = unit {
        match lines.last_mut() {
            Some(l) if font.width(&format!("{l} {u}")) <= width => {
                l.push(' ');
                l.push_str(u);
            }
            _ => lines.push(u.to_owned()),
        }
    }
    lines
}

/// A font size of the tables: its command and the advance widths of its glyphs.
#[derive(Debug, Clone, Copy)]
struct Font {
    command: &'static str,
    /// The size (pt): the em of the estimates below.
    size: f64,
    /// The widths (pt) of the characters from ` ` (32) to `~` (126) as set from OT1 Computer
    /// Modern Roman at this size (the interword space for ` `).
    ascii: &'static [f64; 95],
}

/// `cmr9` at 9 pt (`\small` in a 10 pt article): the `CHARWD` of each character in its TFM
/// file (`tftopl cmr9.tfm`) times the design size, the `SPACE` for ` `.
const CMR9: [f64; 95] = [
    3.083, 2.569, 4.625, 7.708, 4.625, 7.708, 7.194, 2.569, 3.597, 3.597, 4.625, 7.194, 2.569, 3.083, 2.569, 4.625, 4.625, 4.625, 4.625, 4.625, 4.625, 4.625, 4.625, 4.625, 4.625, 4.625, 2.569, 2.569,
    2.569, 7.194, 4.368, 4.368, 7.194, 6.936, 6.551, 6.681, 7.065, 6.294, 6.037, 7.258, 6.936, 3.339, 4.753, 7.193, 5.781, 8.478, 6.936, 7.194, 6.294, 7.194, 6.808, 5.139, 6.681, 6.936, 6.936, 9.505,
    6.936, 6.936, 5.653, 2.569, 4.625, 2.569, 4.625, 2.569, 2.569, 4.625, 5.139, 4.111, 5.139, 4.115, 2.826, 4.625, 5.139, 2.569, 2.826, 4.882, 2.569, 7.708, 5.139, 4.625, 5.139, 4.882, 3.618, 3.649,
    3.597, 5.139, 4.882, 6.681, 4.882, 4.882, 4.111, 4.625, 9.25, 4.625, 4.625,
];
/// `cmr8` at 8 pt (`\footnotesize`), as [`CMR9`].
const CMR8: [f64; 95] = [
    2.833, 2.361, 4.25, 7.083, 4.25, 7.083, 6.611, 2.361, 3.306, 3.306, 4.25, 6.611, 2.361, 2.833, 2.361, 4.25, 4.25, 4.25, 4.25, 4.25, 4.25, 4.25, 4.25, 4.25, 4.25, 4.25, 2.361, 2.361, 2.361,
    6.611, 4.014, 4.014, 6.611, 6.367, 6.017, 6.139, 6.489, 5.781, 5.545, 6.668, 6.367, 3.061, 4.364, 6.603, 5.308, 7.783, 6.367, 6.611, 5.781, 6.611, 6.253, 4.722, 6.139, 6.367, 6.367, 8.728, 6.367,
    6.367, 5.195, 2.361, 4.25, 2.361, 4.25, 2.361, 2.361, 4.25, 4.722, 3.778, 4.722, 3.778, 2.597, 4.25, 4.722, 2.361, 2.597, 4.486, 2.361, 7.083, 4.722, 4.25, 4.722, 4.486, 3.313, 3.353, 3.306,
    4.722, 4.486, 6.139, 4.486, 4.486, 3.778, 4.25, 8.5, 4.25, 4.25,
];

const SMALL: Font = Font { command: "\\small", size: 9.0, ascii: &CMR9 };
const FOOTNOTE: Font = Font { command: "\\footnotesize", size: 8.0, ascii: &CMR8 };

impl Font {
    /// The width of the plain text `s` as [`escape`] sets it in this font (pt): the TFM widths
    /// of the letters, digits and punctuation; the characters that [`escape`] takes from
    /// other fonts (`<`, `|`, `"`, µ, ≤, ...) at their widths in those fonts, rounded up. Kerns
    /// and ligatures, which only narrow a word, are left out, so the estimate is not short.
    fn width(&self, s: &str) -> f64 {
        s.chars()
            .map(|c| {
                let em = match c {
                    '"' | '_' => 0.525,
                    '<' | '>' | '≤' | '≥' | '±' | '×' | '→' | '−' => 0.778,
                    '\\' | '{' | '}' | '^' | '~' | 'ν' | '–' => 0.5,
                    '|' | '·' => 0.278,
                    'µ' | 'μ' => 0.6,
                    '†' | '²' | '³' | '°' => 0.45,
                    'Σ' => 0.722,
                    '—' => 1.0,
                    c if (' '..='~').contains(&c) => return self.ascii[c as usize - 32],
                    _ => 1.0,
                };
                em * self.size
            })
            .sum()
    }

    /// The widest word of `s` (pt).
    fn widest_word(&self, s: &str) -> f64 {
        s.split(' ').map(|w| self.width(w)).fold(0.0, f64::max)
    }
}

/// How each column is set: `None` natural, `Some(w)` wrapped at `w` pt.
#[derive(Debug, Clone)]
struct Layout {
    font: Font,
    wraps: Vec<Option<f64>>,
    heads: Vec<Vec<String>>,
    /// The estimated width of the table (pt).
    width: f64,
}

/// The widest thing of a head that cannot be broken (pt): a word of its name, or its unit.
fn head_atom(head: &str, font: Font) -> f64 {
    let (name, unit) = match head.rfind(" (") {
        Some(i) if head.ends_with(')') && i > 0 => (&head[..i], &head[i + 1..]),
        _ => (head, ""),
    };
    font.widest_word(name).max(font.width(unit))
}

/// How `cols` are set in `budget` pt: at `\small` with each head on one line if that fits,
/// else with the heads stacked, else with the widest text columns wrapped (no narrower than
/// their widest word), else the same at `\footnotesize`; the narrowest of these if none fits.
fn layout(cols: &[Column], budget: f64) -> Layout {
    let sep = 2.0 * TABCOLSEP_PT;
    let available = budget * FILL;
    let total = |w: &[f64]| w.iter().sum::<f64>() + sep * w.len() as f64;
    let mut best: Option<Layout> = None;
    for font in [SMALL, FOOTNOTE] {
        let cell_w: Vec<f64> = cols.iter().map(|c| c.plain.iter().map(|p| font.width(p)).fold(0.0, f64::max)).collect();
        // Each head on one line.
        let flat: Vec<f64> = cols.iter().zip(&cell_w).map(|(c, w)| font.width(&c.head).max(*w)).collect();
        if total(&flat) <= available {
            return Layout { font, wraps: vec![None; cols.len()], heads: cols.iter().map(|c| vec![c.head.clone()]).collect(), width: total(&flat) };
        }
        // The heads stacked: each column as wide as its widest cell, its head wrapped to that
        // (no head line narrower than 40 pt is asked for).
        let line_width = |lines: &[String]| lines.iter().map(|l| font.width(l)).fold(0.0, f64::max);
        let mut widths: Vec<f64> = cols.iter().zip(&cell_w).map(|(c, w)| line_width(&head_lines(&c.head, w.max(40.0), font)).max(*w)).collect();
        let mut wraps = vec![None; cols.len()];
        // Then the widest text column wrapped, one after the other, until the table fits.
        let narrowest_of = |j: usize| {
            let c = &cols[j];
            let word = c.plain.iter().map(|p| font.widest_word(p)).fold(head_atom(&c.head, font), f64::max);
            word.max(MIN_WRAP_PT) + 1.0
        };
        let mut guard = 0;
        while total(&widths) > available && guard < 4 * cols.len() {
            guard += 1;
            let candidate = (0..cols.len()).filter(|&j| !cols[j].numeric && widths[j] > narrowest_of(j) + 0.5).max_by(|&a, &b| widths[a].total_cmp(&widths[b]));
            let Some(j) = candidate else { break };
            let excess = total(&widths) - available;
            let w = (widths[j] - excess).max(narrowest_of(j));
            widths[j] = w;
            wraps[j] = Some(w);
        }
        let heads: Vec<Vec<String>> = cols.iter().zip(&widths).map(|(c, w)| head_lines(&c.head, *w, font)).collect();
        // A head line wider than its column (a word of the head wider than every cell) widens it.
        for ((w, lines), wrap) in widths.iter_mut().zip(&heads).zip(&wraps) {
            if wrap.is_none() {
                *w = w.max(line_width(lines));
            }
        }
        let l = Layout { font, wraps, heads, width: total(&widths) };
        if l.width <= available {
            return l;
        }
        if best.as_ref().is_none_or(|b| l.width < b.width) {
            best = Some(l);
        }
    }
    best.expect("two fonts tried")
}

/// A table ready to write: its file name, caption (plain text) and LaTeX.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// The file name without `.tex`.
    pub name: String,
    /// The variant.
    pub variant: Variant,
    /// The LaTeX fragment.
    pub latex: String,
    /// The estimated width of the table (pt).
    pub width_pt: f64,
}

/// `t` as a booktabs table of the columns `shown` (indices; all if empty), captioned
/// `caption` (a sentence saying what it shows) and labelled `tab:LABEL`; `note` (which
/// columns are shown) follows the caption's first sentence, then the marks and abbreviations
/// the shown cells and heads hold.
pub fn table_of(t: &Table, shown: &[usize], caption: &str, note: &str, label: &str, variant: Variant) -> Rendered {
    let shown: Vec<usize> = if shown.is_empty() { (0..t.header.len()).collect() } else { shown.to_vec() };
    // The leading scene (and load) columns become a row above each group of rows.
    let keys = column_keys(t);
    let mut group_n = shown.iter().take_while(|&&j| GROUPED.contains(&keys[j].as_str())).count().min(shown.len().saturating_sub(1));
    let group_of = |i: usize, n: usize| shown[..n].iter().map(|&j| t.rows[i].get(j).map_or("", String::as_str)).collect::<Vec<_>>().join(", ");
    let groups = (0..t.rows.len()).filter(|&i| i == 0 || group_of(i, group_n) != group_of(i - 1, group_n)).count();
    if groups == t.rows.len() {
        group_n = 0;
    }
    let mut marks = Marks::default();
    let cols: Vec<Column> = shown[group_n..].iter().map(|&j| column(t, j, &mut marks)).collect();
    let l = layout(&cols, variant.width_pt());
    let spec: String = cols.iter().map(|c| if c.numeric { 'r' } else { 'l' }).collect();
    let align = |c: &Column| if c.numeric { "r" } else { "l" };
    let head = cols
        .iter()
        .zip(&l.heads)
        .map(|(c, lines)| {
            let lines: Vec<String> = lines.iter().map(|s| escape(s)).collect();
            if lines.len() == 1 { lines[0].clone() } else { format!("\\begin{{tabular}}[b]{{@{{}}{}@{{}}}}{}\\end{{tabular}}", align(c), lines.join("\\\\")) }
        })
        .collect::<Vec<_>>()
        .join(" & ");
    let grouped_by: Vec<&str> = shown[..group_n].iter().map(|&j| t.header[j].as_str()).collect();
    let plain_caption = full_caption(caption, note, &marks, &cols, &grouped_by);
    let caption = escape(&plain_caption);
    let landscape = variant == Variant::Landscape;
    // A table taller than most of a page (its height estimated from its lines) breaks across
    // pages as a longtable, as one of more than FOLD_ROWS rows always does.
    let page_height = match variant {
        Variant::Portrait => LANDSCAPE_PT,
        Variant::Landscape => PORTRAIT_PT,
    };
    let long = t.rows.len() > FOLD_ROWS || height(&l, &cols, t.rows.len(), if group_n > 0 { groups } else { 0 }, &plain_caption, variant) > 0.85 * page_height;
    let mut needs = vec!["booktabs"];
    if long {
        needs.push("longtable");
    }
    if landscape {
        needs.push("pdflscape");
    }
    let mut s = format!("% skelbench table {label}: needs {}.\n", needs.iter().map(|p| format!("\\usepackage{{{p}}}")).collect::<Vec<_>>().join(" and "));
    if landscape {
        s += "\\begin{landscape}\n";
    }
    let size = format!("{}\\setlength{{\\tabcolsep}}{{{TABCOLSEP_PT}pt}}", l.font.command);
    if long {
        let _ = write!(
            s,
            "\\begingroup{size}\n\\begin{{longtable}}{{{spec}}}\n\\caption{{{caption}}}\\label{{tab:{label}}}\\\\\n\\toprule\n{head} \\\\\n\\midrule\n\\endfirsthead\n\\toprule\n{head} \\\\\n\\midrule\n\\endhead\n\\bottomrule\n\\endlastfoot\n"
        );
    } else {
        let _ = write!(s, "\\begin{{table}}[htbp]\n\\centering{size}\n\\caption{{{caption}}}\\label{{tab:{label}}}\n\\begin{{tabular}}{{{spec}}}\n\\toprule\n{head} \\\\\n\\midrule\n");
    }
    for i in 0..t.rows.len() {
        if group_n > 0 && (i == 0 || group_of(i, group_n) != group_of(i - 1, group_n)) {
            if i > 0 {
                s += "\\addlinespace\n";
            }
            let _ = writeln!(s, "\\multicolumn{{{}}}{{l}}{{\\textit{{{}}}}} \\\\", cols.len(), escape(&group_of(i, group_n)));
        }
        let cells: Vec<String> = cols
            .iter()
            .zip(&l.wraps)
            .map(|(c, wrap)| match wrap {
                Some(w) => format!("\\parbox[t]{{{w:.0}pt}}{{\\raggedright\\strut {}\\strut}}", c.cells[i]),
                None => c.cells[i].clone(),
            })
            .collect();
        let _ = writeln!(s, "{} \\\\", cells.join(" & "));
    }
    if long {
        s += "\\end{longtable}\n\\endgroup\n";
    } else {
        s += "\\bottomrule\n\\end{tabular}\n\\end{table}\n";
    }
    if landscape {
        s += "\\end{landscape}\n";
    }
    let group_width = (0..t.rows.len()).map(|i| l.font.width(&group_of(i, group_n))).fold(0.0, f64::max) + 2.0 * TABCOLSEP_PT;
    Rendered { name: label.to_owned(), variant, latex: s, width_pt: l.width.max(group_width) }
}

/// The columns shown as a row above each group of rows where they lead the shown columns
/// (by their names, [`column_key`]).
const GROUPED: [&str; 2] = ["scene", "load"];

/// The estimated height of a table laid out as `l` (pt): its caption, heads, rows (a wrapped
/// cell as many lines as its text over its width, plus one) and group rows.
fn height(l: &Layout, cols: &[Column], rows: usize, groups: usize, caption: &str, variant: Variant) -> f64 {
    let line = 1.25 * l.font.size;
    let caption_lines = (l.font.width(caption) / (0.9 * variant.width_pt().min(LONGTABLE_CAPTION_PT))).ceil() + 1.0;
    let head_lines = l.heads.iter().map(Vec::len).max().unwrap_or(1) as f64;
    let body: f64 = (0..rows)
        .map(|i| {
            cols.iter()
                .zip(&l.wraps)
                .filter_map(|(c, w)| w.map(|w| (l.font.width(&c.plain[i]) / w).ceil() + 1.0))
                .fold(1.0, f64::max)
        })
        .sum();
    (caption_lines + head_lines + body + 1.5 * groups as f64) * line + 12.0
}

/// The width of a longtable's caption (pt): `\LTcapwidth`, 4 in.
const LONGTABLE_CAPTION_PT: f64 = 289.0;

/// The caption: what the table shows, which columns, its marks and abbreviations.
fn full_caption(what: &str, note: &str, marks: &Marks, cols: &[Column], grouped_by: &[&str]) -> String {
    let mut parts = vec![what.trim().to_owned()];
    if !note.is_empty() {
        parts.push(note.to_owned());
    }
    if !grouped_by.is_empty() {
        parts.push(format!("The rows are grouped by {} (the rows in italics).", grouped_by.join(" and ")));
    }
    let mut explained: Vec<String> = Vec::new();
    if marks.no_model {
        explained.push(format!("{NO_MODEL_MARK}: not below what predicting no motion and no force scores at the same steps"));
    }
    if marks.within {
        explained.push(format!("≤X{DAGGER}: within the reference's resolution, the error being below X %, twice the reference's resolution of that metric at that step, which cannot tell it from a smaller error"));
    }
    if marks.fail {
        explained.push("FAIL: the method failed there; its value, if any, is still shown".into());
    }
    if marks.chosen {
        explained.push("chosen: the configuration is that use's verdict on the scene".into());
    }
    if marks.busy {
        explained.push("busy machine: other processes took more than 10 % of the machine's CPU time while the run timed".into());
    }
    if marks.dash {
        explained.push("-: no value (not applicable, not computed or failed)".into());
    }
    if marks.na {
        explained.push("n/a: not a finite number".into());
    }
    let heads: Vec<&str> = cols.iter().map(|c| c.head.as_str()).collect();
    for (token, text) in ABBREVIATIONS {
        let token_found = heads.iter().any(|h| h.contains(token) || (token == "p99.9" && h.starts_with("p99")));
        if token_found && !explained.iter().any(|e| e == text) {
            explained.push(text.to_owned());
        }
    }
    if !explained.is_empty() {
        parts.push(format!("{}.", capitalize(&explained.join("; "))));
    }
    parts.join(" ")
}

fn capitalize(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) if f.is_ascii_lowercase() => f.to_ascii_uppercase().to_string() + c.as_str(),
        _ => s.to_owned(),
    }
}

/// `t` as a booktabs table of all its columns, captioned `caption` and labelled `tab:LABEL`
/// ([`table_of`], portrait); a table wider than the page whose transpose ([`transpose`]) is
/// narrower is written transposed, the caption saying so (a sweep's table of a column per
/// method and a row per value of the swept parameter).
pub fn table(t: &Table, caption: &str, label: &str) -> String {
    let r = table_of(t, &[], caption, "", label, Variant::Portrait);
    if r.width_pt <= PORTRAIT_PT * FILL || t.rows.is_empty() {
        return r.latex;
    }
    let flipped = transpose(t);
    let note = format!("Transposed: a column per {}, a row per quantity.", t.header[0]);
    let f = table_of(&flipped, &[], caption, &note, label, Variant::Portrait);
    if f.width_pt < r.width_pt { f.latex } else { r.latex }
}

/// `t` with its rows as columns: the first column's cells become the heads (under the first
/// head), each other head the first cell of a row.
pub fn transpose(t: &Table) -> Table {
    let mut header = vec![t.header[0].clone()];
    header.extend(t.rows.iter().map(|r| r.first().cloned().unwrap_or_default()));
    let rows = (1..t.header.len())
        .map(|j| std::iter::once(t.header[j].clone()).chain(t.rows.iter().map(|r| r.get(j).cloned().unwrap_or_default())).collect())
        .collect();
    Table { header, rows }
}

/// Writes `dir/NAME.tex` for each `(name, caption, table)` (the folder created if needed).
pub fn write_tables(dir: &Path, tables: &[(String, String, &Table)]) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| skelbench_scene::files::WriteError::new(dir, e))?;
    for (name, caption, t) in tables {
        write_atomic(&dir.join(format!("{name}.tex")), table(t, caption, name).as_bytes())?;
    }
    Ok(())
}

/// Which tables to write and their columns: every table of the report with its default
/// columns unless chosen.
#[derive(Debug, Clone, Default)]
pub struct Choice {
    /// The tables by name (`verdict`, `headline`, ...); all if empty.
    pub tables: Vec<String>,
    /// Per table, its columns by name ([`column_key`]) in the order shown.
    pub columns: Vec<(String, Vec<String>)>,
}

/// A table or column name the report does not have.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ChoiceError {
    /// No table of that name.
    #[error("no table {name} in this report (known: {})", known.join(", "))]
    UnknownTable {
        /// The name asked for.
        name: String,
        /// The tables of the report.
        known: Vec<String>,
    },
    /// No column of that name in the table.
    #[error("table {table} has no column {column} (known: {})", known.join(", "))]
    UnknownColumn {
        /// The table.
        table: String,
        /// The name asked for.
        column: String,
        /// Its columns.
        known: Vec<String>,
    },
}

/// The tables of `contents`, the verdict first, as `(name, caption's first sentence, table)`.
fn sections(contents: &Contents) -> Vec<(String, String, &Table)> {
    std::iter::once(&contents.verdict)
        .chain(&contents.tables)
        .map(|s| {
            let sentence = match what(&s.name) {
                Some(w) => w.to_owned(),
                None => {
                    let first = s.note.split(". ").next().unwrap_or_default().trim_end_matches('.');
                    if first.is_empty() { format!("{}.", s.title) } else { format!("{}: {first}.", s.title) }
                }
            };
            (s.name.clone(), sentence, &s.table)
        })
        .collect()
}

/// The columns shown of `t` (named `name`) in `variant`, chosen by `choice` or by default, and
/// the note that says which.
fn shown(name: &str, t: &Table, variant: Variant, chosen: Option<&[String]>) -> std::result::Result<(Vec<usize>, String), ChoiceError> {
    let n = t.header.len();
    let unknown = |column: String| ChoiceError::UnknownColumn { table: name.to_owned(), column, known: column_keys(t) };
    let idx = match chosen {
        Some(keys) => indices(t, &keys.iter().map(String::as_str).collect::<Vec<_>>()).map_err(unknown)?,
        None => {
            let candidates: Vec<usize> = match defaults(name, variant) {
                // A column the table lacks in this run (an older report) is left out.
                Some(keys) => {
                    let known = column_keys(t);
                    keys.iter().filter_map(|k| known.iter().position(|n| n == k)).collect()
                }
                None => (0..n).collect(),
            };
            leading_that_fit(t, &candidates, variant)
        }
    };
    let note = if idx.len() == n {
        String::new()
    } else {
        format!("Shown: {} of the table's {n} columns; all are in the report's CSV files.", idx.len())
    };
    Ok((idx, note))
}

/// The leading columns of `candidates` (indices of `t`) that fit `variant`'s width: as many as
/// fit, at least two.
fn leading_that_fit(t: &Table, candidates: &[usize], variant: Variant) -> Vec<usize> {
    let mut k = candidates.len();
    while k > 2 && table_of(t, &candidates[..k], "", "", "fit", variant).width_pt > variant.width_pt() * FILL {
        k -= 1;
    }
    candidates[..k].to_vec()
}

/// The tables of `contents` chosen by `choice`, in `variant`.
pub fn render(contents: &Contents, choice: &Choice, variant: Variant) -> std::result::Result<Vec<Rendered>, ChoiceError> {
    let all = sections(contents);
    let known: Vec<String> = all.iter().map(|(n, _, _)| n.clone()).collect();
    for name in choice.tables.iter().chain(choice.columns.iter().map(|(n, _)| n)) {
        if !known.contains(name) {
            return Err(ChoiceError::UnknownTable { name: name.clone(), known });
        }
    }
    let mut out = Vec::new();
    for (name, sentence, t) in &all {
        if !choice.tables.is_empty() && !choice.tables.contains(name) {
            continue;
        }
        let chosen = choice.columns.iter().rev().find(|(n, _)| n == name).map(|(_, c)| c.as_slice());
        let (idx, note) = shown(name, t, variant, chosen)?;
        out.push(table_of(t, &idx, sentence, &note, name, variant));
    }
    Ok(out)
}

/// Writes `rendered` as `dir/NAME.tex` (portrait) and `dir/landscape/NAME.tex` (landscape),
/// the folders created if needed; returns the files written.
pub fn write_rendered(dir: &Path, rendered: &[Rendered]) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for r in rendered {
        let folder = match r.variant {
            Variant::Portrait => dir.to_path_buf(),
            Variant::Landscape => dir.join("landscape"),
        };
        std::fs::create_dir_all(&folder).map_err(|e| skelbench_scene::files::WriteError::new(&folder, e))?;
        let file = folder.join(format!("{}.tex", r.name));
        write_atomic(&file, r.latex.as_bytes())?;
        files.push(file);
    }
    Ok(files)
}

/// Writes every table of `contents`, the verdict first, with its default columns: portrait as
/// `dir/NAME.tex`, landscape as `dir/landscape/NAME.tex`.
pub fn write_contents(contents: &Contents, dir: &Path) -> Result<()> {
    for variant in [Variant::Portrait, Variant::Landscape] {
        let rendered = render(contents, &Choice::default(), variant).map_err(|e| crate::error::ReportError::render("LaTeX tables", e))?;
        write_rendered(dir, &rendered)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_characters_are_escaped() {
        assert_eq!(escape("a_b 10% & #1 $x {y} ~ ^ \\"), "a{\\ttfamily\\char95}b 10\\% \\& \\#1 \\$x \\{y\\} \\textasciitilde{} \\textasciicircum{} \\textbackslash{}");
        assert_eq!(escape("p99.9 update (µs)"), "p99.9 update (\\ensuremath{\\mu}s)");
        assert_eq!(escape("run `a_b`"), "run \\texttt{a{\\ttfamily\\char95}b}");
    }

    #[test]
    fn a_method_name_of_an_outside_user_is_escaped() {
        let name = "<script>&\"x\"_%,[1]*--y";
        assert_eq!(
            escape(name),
            "\\textless{}script\\textgreater{}\\&{\\ttfamily\\char34}x{\\ttfamily\\char34}{\\ttfamily\\char95}\\%,{[}1{]}{*}-{}-y"
        );
        // In a table, as a row's first cell and in a caption: nothing of it left unescaped.
        let t = Table { header: vec!["method".into(), "rel. L2 (%)".into()], rows: vec![vec![name.into(), "12.3".into()]] };
        let s = table(&t, name, "outside");
        let row = s.lines().find(|l| l.ends_with("12.3 \\\\")).unwrap();
        assert!(row.starts_with(&escape(name)), "{row}");
        assert!(!s.contains("<script>") && !s.contains("\"x") && !s.contains("_%"), "{s}");
    }

    #[test]
    fn a_table_has_booktabs_rules_and_aligned_columns() {
        let t = Table { header: vec!["method".into(), "rel. L2 (%)".into()], rows: vec![vec!["frame/corrected".into(), "12.3".into()]] };
        let s = table(&t, "Headline", "headline");
        assert!(s.contains("\\begin{tabular}{lr}") && s.contains("\\toprule") && s.contains("\\midrule") && s.contains("\\bottomrule"), "{s}");
        assert!(s.contains("method & rel. L2 (\\%) \\\\") && s.contains("frame/corrected & 12.3 \\\\"), "{s}");
        let long = Table { header: t.header.clone(), rows: vec![t.rows[0].clone(); FOLD_ROWS + 1] };
        assert!(table(&long, "Long", "long").contains("\\begin{longtable}{lr}"));
    }

    #[test]
    fn a_column_has_one_notation() {
        let col = |cells: &[&str]| {
            let t = Table { header: vec!["x (%)".into()], rows: cells.iter().map(|c| vec![c.to_string()]).collect() };
            let mut m = Marks::default();
            column(&t, 0, &mut m).cells
        };
        // 5.27e5 beside 70400: fixed, thousands separated.
        assert_eq!(col(&["5.27e5 *", "70400 *", "12.3", "-"]), ["527,000\\,{*}", "70,400\\,{*}", "12.3", "-"]);
        // 2.14e6 beside 1071: scientific in every cell.
        assert_eq!(col(&["2.14e6", "1071", "0.500"]), ["2.14e6", "1.07e3", "5.00e-1"]);
        assert_eq!(col(&["-4.50e-5", "0"]), ["\\ensuremath{-}4.50e-5", "0"]);
        // More digits than three in a decimal: three; an integer count as it is.
        assert_eq!(col(&["-2.0000", "0.0310", "83448", "100000", "0.000"]), ["\\ensuremath{-}2.00", "0.0310", "83,448", "100,000", "0"]);
        assert_eq!(col(&["within ref. res. (≤ 1.40 %)", "6000"]), ["\\ensuremath{\\leq}1.40\\ensuremath{^\\dagger}", "6000"]);
        assert_eq!(thousands("1234567.5"), "1,234,567.5");
        assert_eq!(thousands("-99999"), "-99,999");
    }

    #[test]
    fn a_wide_table_of_few_rows_is_transposed() {
        // A sweep's table: a row per depth, a column per method.
        let mut header = vec!["depth (mm)".to_owned()];
        header.extend((0..24).map(|i| format!("subtract/p2-h{i}mm-g2.5mm (%)")));
        let rows: Vec<Vec<String>> = [1, 2, 4].iter().map(|d| std::iter::once(d.to_string()).chain((0..24).map(|i| format!("{}.5", i + d))).collect()).collect();
        let t = Table { header, rows };
        assert!(table_of(&t, &[], "x", "", "x", Variant::Portrait).width_pt > 3.0 * PORTRAIT_PT);
        let s = table(&t, "A sweep.", "sweep");
        assert!(s.contains("\\begin{tabular}{lrrr}") && s.contains("Transposed: a column per depth (mm)"), "{s}");
        assert!(s.contains("subtract/p2-h3mm-g2.5mm (\\%) & 4.50 & 5.50 & 7.50 \\\\"), "{s}");
        assert_eq!(transpose(&transpose(&t)).rows, t.rows);
    }

    #[test]
    fn a_causes_numbers_are_rounded_and_names_kept() {
        assert_eq!(round_numbers("relative L2 field error 10.70786159568766 above the declared threshold 1"), "relative L2 field error 10.7 above the declared threshold 1");
        assert_eq!(round_numbers("error (20726.91400004219), 0.5 and 1.5e-7; 2.0001:"), "error (20700), 0.5 and 1.5e-7; 2.00:");
        let t = Table { header: vec!["method".into(), "cause".into()], rows: vec![vec!["3.14159".into(), "error 3.14159".into()], vec!["frame/corrected".into(), "-".into()]] };
        let mut m = Marks::default();
        assert_eq!(column(&t, 0, &mut m).cells, ["3.14159", "frame/corrected"]);
        assert_eq!(column(&t, 1, &mut m).cells, ["error 3.14", "-"]);
    }

    #[test]
    fn column_names_drop_the_unit() {
        assert_eq!(column_key("rel. L2, mean (%)"), "rel_l2_mean");
        assert_eq!(column_key("p99.9 update (µs)"), "p99_9_update");
        assert_eq!(column_key("meets (hand / eye / both)"), "meets");
        assert_eq!(column_key("runner-up's p99.9 (µs)"), "runner_up_s_p99_9");
        let t = Table { header: vec!["a (s)".into(), "a (ms)".into()], rows: vec![] };
        assert_eq!(column_keys(&t), ["a", "a_2"]);
    }

    #[test]
    fn marks_and_abbreviations_are_explained_in_the_caption() {
        let t = Table {
            header: vec!["method".into(), "rel. L2 (%)".into(), "p99.9 (µs)".into()],
            rows: vec![vec!["a".into(), "770 *".into(), "-".into()], vec!["b".into(), "within ref. res. (≤ 1.40 %)".into(), "3.1".into()]],
        };
        let s = table(&t, "What it shows.", "x");
        let caption = s.lines().find(|l| l.starts_with("\\caption")).unwrap();
        for needle in ["What it shows.", "{*}: not below what predicting no motion", "\\ensuremath{\\leq}X\\ensuremath{^\\dagger}: within the reference's resolution", "-: no value", "rel. L2: relative L2", "p99, p99.9"] {
            assert!(caption.contains(needle), "{needle} not in {caption}");
        }
        assert!(!caption.contains("skelbench"), "{caption}");
    }
}
