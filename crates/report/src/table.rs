//! A table of the report pages, rendered as Markdown, HTML ([`crate::html`]) and booktabs
//! LaTeX ([`crate::tex`]).

use std::fmt::Write as _;

/// A table rendered both as Markdown and as HTML.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column heads.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub(crate) fn new(header: &[&str]) -> Table {
        Table { header: header.iter().map(|s| s.to_string()).collect(), rows: Vec::new() }
    }

    /// Markdown (GitHub pipe table), each cell as [`markdown_text`].
    pub fn markdown(&self) -> String {
        let cells = |r: &[String]| r.iter().map(|c| markdown_text(c).replace('\n', " ")).collect::<Vec<_>>().join(" | ");
        let mut s = format!("| {} |\n|{}|\n", cells(&self.header), vec!["---"; self.header.len()].join("|"));
        for r in &self.rows {
            let _ = writeln!(s, "| {} |", cells(r));
        }
        s
    }

    /// The table without the columns whose every cell is `-` (or empty); a table without rows
    /// keeps them all.
    pub fn without_empty_columns(self) -> Table {
        if self.rows.is_empty() {
            return self;
        }
        let keep: Vec<bool> =
            (0..self.header.len()).map(|j| self.rows.iter().any(|r| r.get(j).is_some_and(|c| !matches!(c.trim(), "-" | "")))).collect();
        let pick = |r: Vec<String>| r.into_iter().enumerate().filter(|(j, _)| keep.get(*j).copied().unwrap_or(true)).map(|(_, c)| c).collect();
        Table { header: pick(self.header), rows: self.rows.into_iter().map(pick).collect() }
    }

    /// HTML `<table>` ([`crate::html::table`]: numeric columns right-aligned, `code` spans).
    pub fn html(&self) -> String {
        crate::html::table(self)
    }

    /// A booktabs LaTeX table ([`crate::tex::table`]).
    pub fn latex(&self, caption: &str, label: &str) -> String {
        crate::tex::table(self, caption, label)
    }
}

/// Text from data (a method's name, a cause) as Markdown that shows it as written: `&`, `<` and
/// `>` as entities (no HTML reaches the summary); `|`, backticks, `\\`, `*`, `_`, `[` and `]`
/// escaped with a backslash (no table cell splits, no code span, emphasis or link opens).
pub fn markdown_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out += "&amp;",
            '<' => out += "&lt;",
            '>' => out += "&gt;",
            '|' | '`' | '\\' | '*' | '_' | '[' | ']' => {
                out.push('\\');
                out.push(c);
            }
            c => out.push(c),
        }
    }
    out
}

/// Prose with code spans as Markdown, as [`crate::html::text`] reads it: a span between a pair
/// of backticks stays a code span (shown literally), the rest is [`markdown_text`], and an
/// unpaired backtick becomes an apostrophe.
pub fn markdown_prose(s: &str) -> String {
    let parts: Vec<&str> = s.split('`').collect();
    let mut out = markdown_text(parts[0]);
    for (i, p) in parts.iter().enumerate().skip(1) {
        if i % 2 == 1 && i + 1 < parts.len() {
            let _ = write!(out, "`{p}`");
        } else {
            if i % 2 == 1 {
                out.push('\'');
            }
            out += &markdown_text(p);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_cells_are_escaped_and_never_split() {
        let t = Table { header: vec!["name".into(), "x".into()], rows: vec![vec!["a|b `c` <script>&\\|".into(), "-".into()]] };
        let md = t.markdown();
        let row = md.lines().nth(2).unwrap();
        assert_eq!(row, "| a\\|b \\`c\\` &lt;script&gt;&amp;\\\\\\| | - |");
        // Unescaped pipes: the two borders and the one separator.
        let bare = row.char_indices().filter(|&(i, c)| c == '|' && (i == 0 || row.as_bytes()[i - 1] != b'\\')).count();
        assert_eq!(bare, 3, "{row}");
    }

    #[test]
    fn prose_keeps_its_code_spans_and_escapes_the_rest() {
        assert_eq!(markdown_prose("run `skelbench run --method <x>` on a|b <b>"), "run `skelbench run --method <x>` on a\\|b &lt;b&gt;");
        assert_eq!(markdown_prose("it`s"), "it's");
    }

    #[test]
    fn columns_that_say_nothing_are_dropped() {
        let t = Table {
            header: vec!["a".into(), "b".into(), "c".into()],
            rows: vec![vec!["1".into(), "-".into(), "x".into()], vec!["2".into(), "-".into(), "-".into()]],
        };
        let u = t.without_empty_columns();
        assert_eq!(u.header, vec!["a", "c"]);
        assert_eq!(u.rows, vec![vec!["1", "x"], vec!["2", "-"]]);
        assert_eq!(Table::new(&["a", "b"]).without_empty_columns().header.len(), 2);
    }
}
