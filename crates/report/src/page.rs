//! `index.html` of a run's report: the page's contents ([`crate::contents::Contents`]) through
//! [`crate::html::Page`]. Its first screen (the lead, before the contents list) says the
//! verdict in words ([`crate::verdict_words`]) above the headline figure
//! ([`HEADLINE_CHARTS`]); then the run, the data profiles, the pooled charts, the verdict
//! table, the method tables' charts, the charts per scene, then every table with its LaTeX file.

use std::path::Path;

use skelbench_scene::files::write_atomic;

use crate::contents::Contents;
use crate::error::Result;
use crate::report::PROFILE_NOTE;

/// The chart the page opens on, the first of these that was written: the data profile of
/// both uses, else the pooled field Pareto chart.
pub const HEADLINE_CHARTS: [&str; 2] = ["profile_both", "pareto_field_pooled"];

const TABLES_NOTE: &str = "Each table is also in tables/ as a booktabs LaTeX table (\\usepackage{booktabs}; the long ones also \\usepackage{longtable}), in the same units. Errors are in percent; each time, size or rate column is in the one unit named in its head.";

/// The page of the report in `dir`.
pub fn render(dir: &Path, c: &Contents) -> String {
    let mut page = crate::html::Page::new("skelbench report");
    page.link_existing(dir, &[("sweep report", "../sweeps/index.html"), ("trend across reports", "../trend/index.html")]);
    let caption = |stem: &str| c.caption(stem).unwrap_or("");
    page.lead("verdict-in-words", |page| {
        page.section(2, "Result");
        page.raw("<ul class=\"verdict\" id=\"verdict-words\">\n");
        for w in &c.words {
            page.raw(&format!("<li>{}</li>\n", crate::html::text(w)));
        }
        page.raw("</ul>\n");
        if let Some(stem) = HEADLINE_CHARTS.iter().find(|s| c.caption(s).is_some()) {
            page.figure_as("fig-headline", dir, "charts", stem, caption(stem), true);
        }
    });
    page.section(2, "Run");
    page.list(&c.intro);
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

#[cfg(test)]
mod tests {
    use crate::run_info::RunInfo;
    use crate::testing::{indent_load, method, resolution, scene, suite, StepSpec};
    use skelbench_suite::result::{Failure, Stage};

    /// A name from data holding every character that HTML or Markdown reads as markup.
    const NAME: &str = "x<script>&%_\"/a,b";

    /// The report of one scene with a well-behaved configuration and one named [`NAME`] whose
    /// failure's cause holds markup too, written without charts into a fresh folder.
    fn hostile_report(tag: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("skelbench-page-unit-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let s = StepSpec { rel_l2: 0.02, dent: 0.03, force: Some(0.01), stiffness: Some(0.02) };
        let good = method("fam/good", 50e-6, vec![indent_load("indent_center", &[s, s])]);
        let mut bad = method(NAME, 50e-6, vec![indent_load("indent_center", &[s, s])]);
        bad.failures.push(Failure::new("a", NAME, Stage::Update, Some("indent_center"), Some(1), "cause <img src=x onerror=alert(1)> | *b* _c_ [d](e) `f"));
        let res = resolution(&[("indent_center", 0, true), ("indent_center", 1, true)]);
        let result = suite(vec![scene("a", vec![good, bad], res)]);
        crate::report::write(&dir, &result, &RunInfo::default(), &[], false).unwrap();
        dir
    }

    /// The page opens on the verdict in words: its sentences, each once, in the lead before
    /// the contents list and the run's lines; the verdict table drops its all-`-` columns.
    #[test]
    fn the_page_opens_on_the_verdict_in_words() {
        let dir = hostile_report("lead");
        let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
        let lead = html.find("<section class=\"lead\" id=\"verdict-in-words\">").expect("a lead");
        let contents = html.find("<nav class=\"contents\"").expect("a contents list");
        let run = html.find("<h2 id=\"run\"").expect("the run's section");
        assert!(lead < contents && contents < run, "lead at {lead}, contents at {contents}, run at {run}");
        let words = &html[lead..contents];
        for u in ["hand (", "eye (", "both ("] {
            assert_eq!(words.matches(&format!("<li>{u}")).count(), 1, "{u}: {words}");
        }
        assert!(words.contains("fam/good on the one scene."), "{words}");
        // The lead's heading is in the contents list like any other.
        assert!(html[contents..run].contains("href=\"#result\""), "{}", &html[contents..run]);
        // summary.md opens with the same sentences, before the run's lines.
        let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines[0], "# skelbench report");
        for (l, u) in lines[2..5].iter().zip(["- hand (", "- eye (", "- both ("]) {
            assert!(l.starts_with(u), "{l}");
        }
        assert!(md.find("- hand (").unwrap() < md.find("## Run").unwrap());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A name and a cause from data reach the page as text (escaped in text and attributes)
    /// and `summary.md` without HTML and without splitting a table cell.
    #[test]
    fn names_and_causes_from_data_are_escaped_on_the_page_and_in_the_summary() {
        let dir = hostile_report("escape");
        let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
        assert!(!html.contains("<script>&") && !html.contains("<img src=x"), "markup from data on the page");
        let shown = html.matches("x&lt;script&gt;&amp;%_&quot;/a,b").count();
        println!("the name is shown escaped {shown} times on the page");
        assert!(shown >= 2, "the name escaped in the tables: {shown} times");
        assert!(html.contains("cause &lt;img src=x onerror=alert(1)&gt; | *b* _c_ [d](e) 'f"), "the cause escaped");
        // The page's only script is its own.
        assert_eq!(html.matches("<script>").count(), 1);

        let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
        assert!(!md.contains('<'), "HTML in summary.md: {}", md.lines().find(|l| l.contains('<')).unwrap_or(""));
        assert!(md.contains("x&lt;script&gt;&amp;%\\_\"/a,b"), "the name escaped in summary.md");
        assert!(md.contains("cause &lt;img src=x onerror=alert(1)&gt; \\| \\*b\\* \\_c\\_ \\[d\\](e) \\`f"), "the cause escaped in summary.md");
        // Every row of every table has as many cells as its head: no cell split.
        let cells = |l: &str| l.char_indices().filter(|&(i, c)| c == '|' && (i == 0 || l.as_bytes()[i - 1] != b'\\')).count();
        let mut width = None;
        let mut rows = 0;
        for l in md.lines() {
            if !l.starts_with('|') {
                width = None;
                continue;
            }
            match width {
                None => width = Some(cells(l)),
                Some(w) => {
                    assert_eq!(cells(l), w, "a split cell: {l}");
                    rows += 1;
                }
            }
        }
        println!("{rows} table rows in summary.md, none split");
        assert!(rows > 10, "{rows} table rows");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
