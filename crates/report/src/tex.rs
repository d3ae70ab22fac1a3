//! Tables as LaTeX, for a paper: booktabs rules (`\toprule`, `\midrule`, `\bottomrule`), the
//! units in the column heads as on the HTML page, numeric columns right-aligned, and a table of
//! more than [`crate::html::FOLD_ROWS`] rows as a `longtable` (it breaks across pages).
//!
//! A file is a fragment for `\input`; it needs `\usepackage{booktabs}` and, for a long table,
//! `\usepackage{longtable}` (its first line says which). Text is escaped: `\ { } _ % & # $ ~ ^`,
//! and the non-ASCII characters of the tables (µ, ≥, ±, ×, ...) as LaTeX commands, so the file
//! compiles with pdflatex as well as with XeLaTeX or LuaLaTeX.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::Result;
use skelbench_scene::files::write_atomic;

use crate::html::{numeric_columns, FOLD_ROWS};
use crate::table::Table;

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
    for c in s.chars() {
        match c {
            '\\' => out += "\\textbackslash{}",
            '{' => out += "\\{",
            '}' => out += "\\}",
            '_' => out += "\\_",
            '%' => out += "\\%",
            '&' => out += "\\&",
            '#' => out += "\\#",
            '$' => out += "\\$",
            '~' => out += "\\textasciitilde{}",
            '^' => out += "\\textasciicircum{}",
            '<' => out += "\\textless{}",
            '>' => out += "\\textgreater{}",
            '|' => out += "\\textbar{}",
            'µ' | 'μ' => out += "\\ensuremath{\\mu}",
            'ν' => out += "\\ensuremath{\\nu}",
            '≥' => out += "\\ensuremath{\\geq}",
            '≤' => out += "\\ensuremath{\\leq}",
            '±' => out += "\\ensuremath{\\pm}",
            '×' => out += "\\ensuremath{\\times}",
            '·' => out += "\\ensuremath{\\cdot}",
            '−' => out += "\\ensuremath{-}",
            '→' => out += "\\ensuremath{\\to}",
            '²' => out += "\\textsuperscript{2}",
            '³' => out += "\\textsuperscript{3}",
            '–' => out += "--",
            '—' => out += "---",
            '‘' | '’' => out.push('\''),
            '“' => out += "``",
            '”' => out += "''",
            '…' => out += "\\dots{}",
            '°' => out += "\\ensuremath{^\\circ}",
            c if c.is_ascii() => out.push(c),
            _ => out.push('?'),
        }
    }
    out
}

/// `t` as a booktabs table captioned `caption` and labelled `tab:LABEL`; text columns whose
/// longest cell exceeds 40 characters wrap (`p{5cm}`).
pub fn table(t: &Table, caption: &str, label: &str) -> String {
    let num = numeric_columns(t);
    let spec: String = (0..t.header.len())
        .map(|j| {
            let longest = t.rows.iter().filter_map(|r| r.get(j)).map(|c| c.chars().count()).max().unwrap_or(0);
            if num[j] {
                "r".to_owned()
            } else if longest > 40 {
                "p{5cm}".to_owned()
            } else {
                "l".to_owned()
            }
        })
        .collect();
    let head = t.header.iter().map(|h| escape(h)).collect::<Vec<_>>().join(" & ");
    let long = t.rows.len() > FOLD_ROWS;
    let mut s = format!(
        "% skelbench table {label}: needs \\usepackage{{booktabs}}{}.\n",
        if long { " and \\usepackage{longtable}" } else { "" }
    );
    if long {
        let _ = write!(
            s,
            "\\begin{{longtable}}{{{spec}}}\n\\caption{{{}}}\\label{{tab:{label}}}\\\\\n\\toprule\n{head} \\\\\n\\midrule\n\\endfirsthead\n\\toprule\n{head} \\\\\n\\midrule\n\\endhead\n\\bottomrule\n\\endlastfoot\n",
            escape(caption)
        );
    } else {
        let _ = write!(s, "\\begin{{table}}[htbp]\n\\centering\n\\caption{{{}}}\\label{{tab:{label}}}\n\\begin{{tabular}}{{{spec}}}\n\\toprule\n{head} \\\\\n\\midrule\n", escape(caption));
    }
    for r in &t.rows {
        let mut cells: Vec<String> = r.iter().map(|c| escape(c)).collect();
        cells.resize(t.header.len(), String::new());
        let _ = writeln!(s, "{} \\\\", cells.join(" & "));
    }
    if long {
        s += "\\end{longtable}\n";
    } else {
        s += "\\bottomrule\n\\end{tabular}\n\\end{table}\n";
    }
    s
}

/// Writes `dir/NAME.tex` for each `(name, caption, table)` (the folder created if needed).
pub fn write_tables(dir: &Path, tables: &[(String, String, &Table)]) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| skelbench_scene::files::WriteError::new(dir, e))?;
    for (name, caption, t) in tables {
        write_atomic(&dir.join(format!("{name}.tex")), table(t, caption, name).as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_characters_are_escaped() {
        assert_eq!(escape("a_b 10% & #1 $x {y} ~ ^ \\"), "a\\_b 10\\% \\& \\#1 \\$x \\{y\\} \\textasciitilde{} \\textasciicircum{} \\textbackslash{}");
        assert_eq!(escape("p99.9 update (µs)"), "p99.9 update (\\ensuremath{\\mu}s)");
        assert_eq!(escape("run `a_b`"), "run \\texttt{a\\_b}");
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
}
