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

    /// Markdown (GitHub pipe table).
    pub fn markdown(&self) -> String {
        let esc = |c: &str| c.replace('|', "\\|");
        let mut s = format!("| {} |\n|{}|\n", self.header.iter().map(|h| esc(h)).collect::<Vec<_>>().join(" | "), vec!["---"; self.header.len()].join("|"));
        for r in &self.rows {
            let _ = writeln!(s, "| {} |", r.iter().map(|c| esc(c)).collect::<Vec<_>>().join(" | "));
        }
        s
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
