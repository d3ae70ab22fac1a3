//! The structure of the report page of a real run (one scene, three methods): the verdict in
//! words and the headline figure before a contents list whose every anchor resolves, the
//! figures before the tables, units in the column heads only, the 1 kHz verdict as its own
//! yes/no column, every relative link resolving to a file, no backtick and no path of the
//! machine (the LaTeX tables are compiled by the test latex.rs).

use std::process::Command;

mod common;
use common::test_root as repo;


/// Every value of the attribute `name` (`href`, `src`, `id`) in `html`.
fn attributes<'a>(html: &'a str, name: &str) -> Vec<&'a str> {
    let key = format!(" {name}=\"");
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find(&key) {
        rest = &rest[i + key.len()..];
        let end = rest.find('"').expect("a closed attribute");
        out.push(&rest[..end]);
        rest = &rest[end..];
    }
    out
}

/// The text between `open` (a tag start such as `<td`) and `close`, for every occurrence, with
/// the tag's own attributes dropped and inner tags (`<code>`) removed.
fn elements(html: &str, open: &str, close: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find(open) {
        rest = &rest[i + open.len()..];
        let gt = rest.find('>').unwrap();
        let attrs = rest[..gt].to_owned();
        let end = rest.find(close).unwrap();
        let inner = &rest[gt + 1..end];
        let mut text = String::new();
        let mut in_tag = false;
        for c in inner.chars() {
            match c {
                '<' => in_tag = true,
                '>' => in_tag = false,
                c if !in_tag => text.push(c),
                _ => {}
            }
        }
        out.push((attrs, text.replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"")));
        rest = &rest[end..];
    }
    out
}

/// The unit symbols no numeric cell may carry.
const UNITS: [&str; 15] = ["%", "s", "ms", "µs", "us", "ns", "B", "kB", "MB", "GB", "Hz", "kHz", "MHz", "mm", "N"];

/// `Some(suffix)` if `cell` is a number followed by a unit symbol (`12.3 %`, `4 ms`).
fn unit_suffix(cell: &str) -> Option<String> {
    let c = cell.trim().trim_start_matches("FAIL").trim();
    let end = c.find(|ch: char| !(ch.is_ascii_digit() || ".-+e".contains(ch))).unwrap_or(c.len());
    if end == 0 || c[..end].parse::<f64>().is_err() {
        return None;
    }
    let rest = c[end..].trim();
    let word = rest.split(|ch: char| ch.is_whitespace() || ch == '(' || ch == ')').next().unwrap_or("");
    UNITS.contains(&word).then(|| word.to_owned())
}

#[test]
fn the_report_page_is_navigable() {
    let root = repo();
    let parent = std::env::temp_dir().join(format!("skelbench-page-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&parent);
    // A sweep page beside the report, and no trend page: the report links the first only.
    std::fs::create_dir_all(parent.join("sweeps")).unwrap();
    std::fs::write(parent.join("sweeps/index.html"), "<!DOCTYPE html><title>sweeps</title>").unwrap();
    let out = parent.join("suite");
    let o = Command::new(env!("CARGO_BIN_EXE_skelbench"))
        .args(["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--method", "frame/corrected", "--method", "frame/stiffness"])
        .args(["--updates", "1000", "--warmup", "10", "--quiet", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();

    // The contents list comes first, and every anchor in it resolves.
    let contents_at = html.find("<nav class=\"contents\"").expect("a contents list");
    let contents = &html[contents_at..contents_at + html[contents_at..].find("</nav>").unwrap()];
    let ids = attributes(&html, "id");
    let anchors: Vec<&str> = attributes(contents, "href").into_iter().filter_map(|h| h.strip_prefix('#')).collect();
    assert!(anchors.len() >= 8, "contents: {anchors:?}");
    for a in &anchors {
        assert_eq!(ids.iter().filter(|i| *i == a).count(), 1, "#{a}: no single element with this id");
    }
    for a in attributes(&html, "href").into_iter().filter_map(|h| h.strip_prefix('#')) {
        assert!(ids.contains(&a), "#{a} does not resolve");
    }
    // The lead opens the page: the verdict in words, then the headline figure (the data
    // profile of both uses), before the contents list; then the contents list before every
    // other figure and every table.
    let lead_at = html.find("<section class=\"lead\"").expect("a lead");
    let words_at = html.find("<ul class=\"verdict\" id=\"verdict-words\">").expect("the verdict in words");
    let headline_fig = html.find("<figure id=\"fig-headline\"><img src=\"charts/profile_both.png\"").expect("the headline figure");
    assert!(lead_at < words_at && words_at < headline_fig && headline_fig < contents_at, "the lead: {lead_at} {words_at} {headline_fig}, contents at {contents_at}");
    let words = &html[words_at..html[words_at..].find("</ul>").unwrap() + words_at];
    assert_eq!(words.matches("<li>").count(), 3, "a sentence per use: {words}");
    let first_figure = contents_at + html[contents_at..].find("<figure").expect("figures");
    assert!(contents_at < html.find("<table").unwrap(), "the contents list comes before the tables");

    // The figures first (the pooled Pareto charts before any table), the tables after.
    assert!(first_figure < html.find("<table").unwrap(), "a table before the first figure");
    assert!(html[first_figure..].starts_with("<figure id=\"fig-profile-hand\""), "the hand's data profile is the first figure");
    let tables_at = html.find("<h2 id=\"tables\"").expect("a Tables section");
    assert!(html.rfind("<figure").unwrap() < tables_at, "a figure after the tables' section");
    let verdict_at = html.find("id=\"verdict-per-scene").expect("the verdict section");
    let budget_at = html.find("id=\"fig-budget-box\"").expect("the error budget figure");
    assert!(verdict_at < budget_at && budget_at < tables_at);

    // Units in the heads only; the 1 kHz verdict in its own yes/no column.
    let mut numeric = 0;
    for (attrs, cell) in elements(&html, "<td", "</td>") {
        assert_eq!(unit_suffix(&cell), None, "a unit in the cell {cell:?}");
        if attrs.contains("class=\"num\"") {
            numeric += 1;
        }
    }
    assert!(numeric > 100, "{numeric} right-aligned numeric cells");
    let heads: Vec<String> = elements(&html, "<th", "</th>").into_iter().map(|(_, t)| t).collect();
    for h in ["rel. L2, mean (%)", "force error, mean over indents (%)"] {
        assert!(heads.iter().any(|x| x == h), "no head {h:?}");
    }
    let time_head = heads.iter().find(|h| h.starts_with("p99.9 update (")).expect("the p99.9 column");
    assert!(["(s)", "(ms)", "(µs)", "(ns)"].iter().any(|u| time_head.ends_with(u)), "{time_head}");
    assert!(heads.iter().any(|h| h.starts_with("rate (kHz)") || h.starts_with("rate (MHz)")), "the rate in kHz or MHz");
    let headline = &html[html.find("id=\"headline\"").unwrap()..];
    let headline = &headline[..headline.find("</table>").unwrap()];
    let hh: Vec<String> = elements(headline, "<th", "</th>").into_iter().map(|(_, t)| t).collect();
    let k = hh.iter().position(|h| h == "1 kHz at p99.9").expect("the 1 kHz column");
    let rows = headline.split("<tr>").skip(2);
    let mut verdicts = 0;
    for r in rows {
        let cells: Vec<String> = elements(r, "<td", "</td>").into_iter().map(|(_, t)| t).collect();
        assert!(matches!(cells[k].as_str(), "yes" | "no"), "1 kHz cell {:?}", cells[k]);
        verdicts += 1;
    }
    assert_eq!(verdicts, 3, "one row per method");

    // Every relative link resolves to a file; the sweep page is linked, the absent trend not.
    let mut links = 0;
    for h in attributes(&html, "href").into_iter().chain(attributes(&html, "src")) {
        if h.starts_with('#') || h.starts_with("http://") || h.starts_with("https://") {
            continue;
        }
        let path = h.split('#').next().unwrap();
        assert!(out.join(path).is_file(), "{h} does not resolve");
        links += 1;
    }
    assert!(html.contains("href=\"../sweeps/index.html\""), "the sweep page beside it is linked");
    assert!(!html.contains("../trend/"), "the absent trend page is not linked");
    for stem in ["pareto_field_pooled", "force_box", "map_box"] {
        for ext in ["svg", "png"] {
            assert!(html.contains(&format!("href=\"charts/{stem}.{ext}\"")), "{stem}.{ext} not linked");
        }
    }
    println!("{links} relative links and images, all resolving; {} anchors; {numeric} numeric cells", anchors.len());

    // No backtick, no path of this machine.
    assert!(!html.contains('`'), "a backtick on the page");
    for p in [root.display().to_string(), parent.display().to_string(), std::env::temp_dir().display().to_string()] {
        assert!(!html.contains(&p), "the page holds the path {p}");
    }
    for h in attributes(&html, "href").into_iter().chain(attributes(&html, "src")) {
        assert!(!h.starts_with('/') && !h.starts_with("file:"), "an absolute link {h}");
    }
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(!md.contains(&root.display().to_string()) && !md.contains(&parent.display().to_string()), "summary.md holds a path");

    // The report's own files, charts' PDFs and CSVs among them, are its own: a second run into
    // the same folder replaces them without --force and leaves no other folder behind.
    for ext in ["png", "pdf", "csv"] {
        assert!(out.join("charts").join(format!("pareto_field_box.{ext}")).is_file(), "charts/pareto_field_box.{ext}");
    }
    let again = Command::new(env!("CARGO_BIN_EXE_skelbench"))
        .args(["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--method", "frame/corrected"])
        .args(["--updates", "1000", "--warmup", "10", "--quiet", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(0), "a second run into the same folder: {}", String::from_utf8_lossy(&again.stderr));
    let left: Vec<String> = std::fs::read_dir(&parent).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(left.iter().all(|n| ["suite", "sweeps"].contains(&n.as_str())), "left beside the report: {left:?}");
    let _ = std::fs::remove_dir_all(&parent);
}
