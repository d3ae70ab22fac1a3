//! `summary.md` of a run's report: the page's contents ([`crate::contents::Contents`]) in
//! Markdown, with the PNG charts and links to each chart's files. It opens on the verdict in
//! words, as the page does. Text from data (names, causes, captions) is escaped
//! ([`crate::table::markdown_text`], [`crate::table::markdown_prose`]): no HTML, no split cell.

use std::fmt::Write as _;
use std::path::Path;

use skelbench_scene::files::write_atomic;

use crate::contents::Contents;
use crate::error::Result;
use crate::report::PROFILE_NOTE;
use crate::table::markdown_prose as prose;

/// A chart's Markdown: its PNG, caption and the links to its files (nothing without a PNG).
pub(crate) fn chart(md: &mut String, dir: &Path, stem: &str, caption: &str) {
    let charts = dir.join("charts");
    if !charts.join(format!("{stem}.png")).is_file() {
        return;
    }
    let files: Vec<String> = crate::html::CHART_FILES
        .iter()
        .filter(|(ext, _)| charts.join(format!("{stem}.{ext}")).is_file())
        .map(|(ext, name)| format!("[{name}](charts/{stem}.{ext})"))
        .collect();
    let _ = write!(md, "\n![{stem}](charts/{stem}.png)\n\n{} (files: {})\n", prose(caption), files.join(", "));
}

/// The Markdown of the report in `dir`.
pub fn render(dir: &Path, c: &Contents) -> String {
    let mut md = String::from("# skelbench report\n\n");
    for w in &c.words {
        let _ = writeln!(md, "- {}", prose(w));
    }
    md += "\n## Run\n";
    for l in &c.intro {
        let _ = writeln!(md, "- {}", prose(l));
    }
    let caption = |stem: &str| c.caption(stem).unwrap_or("");
    let profiles = c.profiles();
    if !profiles.is_empty() {
        let _ = write!(md, "\n## Data profiles\n{PROFILE_NOTE}\n");
        for (stem, _) in profiles {
            chart(&mut md, dir, stem, caption(stem));
        }
    }
    let pooled = c.pooled();
    if !pooled.is_empty() {
        md += "\n## All scenes pooled\n";
        for (stem, _) in pooled {
            chart(&mut md, dir, stem, caption(stem));
        }
    }
    let _ = write!(md, "\n## {}\n{}\n\n{}", prose(&c.verdict.title), prose(&c.verdict.note), c.verdict.table.markdown());
    for g in &c.method_charts {
        let _ = write!(md, "\n## {}\n{}\n", prose(&g.heading), prose(&g.intro));
        for stem in &g.stems {
            chart(&mut md, dir, stem, caption(stem));
        }
    }
    for (scene, stems) in c.per_scene.iter().filter(|(_, v)| !v.is_empty()) {
        let _ = writeln!(md, "\n## Charts: {}", prose(scene));
        for stem in stems {
            chart(&mut md, dir, stem, caption(stem));
        }
    }
    for s in &c.tables {
        let _ = write!(md, "\n## {}\n{}\n\n{}\nLaTeX: [tables/{}.tex](tables/{}.tex)\n", prose(&s.title), prose(&s.note), s.table.markdown(), s.name, s.name);
    }
    md
}

/// Writes `dir/summary.md`.
pub fn write(dir: &Path, c: &Contents) -> Result<()> {
    write_atomic(&dir.join("summary.md"), render(dir, c).as_bytes())?;
    Ok(())
}
