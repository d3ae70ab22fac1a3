//! `index.html` of a run's report: the page's contents ([`crate::contents::Contents`]) through
//! [`crate::html::Page`]: the run, the data profiles, the pooled charts, the verdict, the method
//! tables' charts, the charts per scene, then every table with its LaTeX file.

use std::path::Path;

use skelbench_scene::files::write_atomic;

use crate::contents::Contents;
use crate::error::Result;
use crate::report::PROFILE_NOTE;

const TABLES_NOTE: &str = "Each table is also in tables/ as a booktabs LaTeX table (\\usepackage{booktabs}; the long ones also \\usepackage{longtable}), in the same units. Errors are in percent; each time, size or rate column is in the one unit named in its head.";

/// The page of the report in `dir`.
pub fn render(dir: &Path, c: &Contents) -> String {
    let mut page = crate::html::Page::new("skelbench report");
    page.link_existing(dir, &[("sweep report", "../sweeps/index.html"), ("trend across reports", "../trend/index.html")]);
    page.section(2, "Run");
    page.list(&c.intro);
    let caption = |stem: &str| c.caption(stem).unwrap_or("");
    let figures = |page: &mut crate::html::Page, heading: &str, charts: Vec<&(String, String)>, note: Option<&str>| {
        if charts.is_empty() {
            return;
        }
        page.section(2, heading);
        if let Some(n) = note {
            page.paragraph(n);
        }
        for (stem, caption) in charts {
            page.figure(dir, "charts", stem, caption, false);
        }
    };
    figures(&mut page, "Data profiles", c.profiles(), Some(PROFILE_NOTE));
    figures(&mut page, "All scenes pooled: error against update cost", c.pooled(), None);
    page.section(2, &c.verdict.title);
    page.paragraph(&c.verdict.note);
    page.table(&c.verdict.table);
    page.raw("<p>LaTeX: <a href=\"tables/verdict.tex\">tables/verdict.tex</a></p>\n");
    for g in &c.method_charts {
        page.section(2, &g.heading);
        page.paragraph(&g.intro);
        for stem in &g.stems {
            page.figure(dir, "charts", stem, caption(stem), false);
        }
    }
    if c.per_scene.iter().any(|(_, v)| !v.is_empty()) {
        page.section(2, "Charts per scene");
        for (scene, stems) in c.per_scene.iter().filter(|(_, v)| !v.is_empty()) {
            page.section(3, &format!("Charts: {scene}"));
            for stem in stems {
                // The error maps' SVGs are large: the page shows their PNG.
                page.figure(dir, "charts", stem, caption(stem), stem.starts_with("map_"));
            }
        }
    }
    page.section(2, "Tables");
    page.paragraph(TABLES_NOTE);
    for s in &c.tables {
        page.section(3, &s.title);
        page.paragraph(&s.note);
        page.table(&s.table);
        page.raw(&format!("<p>LaTeX: <a href=\"tables/{}.tex\">tables/{}.tex</a></p>\n", s.name, s.name));
    }
    page.finish()
}

/// Writes `dir/index.html`.
pub fn write(dir: &Path, c: &Contents) -> Result<()> {
    write_atomic(&dir.join("index.html"), render(dir, c).as_bytes())?;
    Ok(())
}
