//! The HTML of the report pages (the suite's `index.html`, the sweep's and the trend's): one
//! head and style sheet, escaping, `code` spans, a contents list, tables, figure blocks and the
//! links between the pages. Every page is built as a [`Page`].
//!
//! - Text is escaped, and a span between backticks becomes `<code>`: no backtick reaches a
//!   page (an unpaired one is written as an apostrophe).
//! - A table whose every non-empty cell is a number (or `-`, `n/a`, `yes`/`no` aside) is
//!   right-aligned; a table of more than [`FOLD_ROWS`] rows sits inside `<details>`.
//! - A figure links the files of its chart that exist when the page is written (SVG, PNG, PDF,
//!   CSV), and only those.
//! - A page may open on a lead ([`Page::lead`]), written before its contents list: the first
//!   screen of a run's report holds the verdict in words and the headline figure.
//! - Every table sorts by a column when its head is clicked ([`SORT_SCRIPT`], a few lines of
//!   inline script: numbers numerically, `within ref. res. (≤ X %)` as X, `-` last; again to
//!   reverse), and its head stays in view while it scrolls (`position: sticky`). Without
//!   script the tables are the same, unsorted.

use std::fmt::Write as _;
use std::path::Path;

use crate::table::Table;

/// Tables longer than this are folded into `<details>`.
pub const FOLD_ROWS: usize = 30;

const STYLE: &str = r#"body { font-family: sans-serif; margin: 2em auto; max-width: 1300px; padding: 0 1em; color: #222; line-height: 1.4; }
h1 { margin-bottom: 0.2em; }
h2 { border-bottom: 1px solid #ddd; padding-bottom: 0.15em; margin-top: 2em; }
nav.pages { font-size: 14px; margin-bottom: 1em; }
nav.pages a { margin-right: 1.2em; }
nav.contents { background: #f7f7f7; border: 1px solid #ddd; padding: 0.4em 1.2em; display: inline-block; font-size: 14px; }
nav.contents ul { margin: 0.2em 0; padding-left: 1.3em; }
table { border-collapse: collapse; font-size: 13px; margin: 0.5em 0 1.5em; }
th, td { border: 1px solid #ccc; padding: 3px 7px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
thead th { position: sticky; top: 0; z-index: 1; box-shadow: inset 0 -1px #bbb; }
table.sortable th { cursor: pointer; user-select: none; }
table.sortable th::after { content: " \2195"; color: #aaa; font-weight: normal; }
table.sortable th[aria-sort="ascending"]::after { content: " \25B2"; color: #235; }
table.sortable th[aria-sort="descending"]::after { content: " \25BC"; color: #235; }
th.num, td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr:nth-child(even) td { background: #fafafa; }
details > summary { cursor: pointer; color: #235; margin: 0.3em 0; }
figure { margin: 1.5em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 13px; color: #444; max-width: 1000px; }
figcaption .files { display: block; margin-top: 0.2em; }
figcaption .files a { margin-right: 0.6em; }
code { background: #f4f4f4; padding: 0 2px; }
ul.run { font-size: 14px; }
section.lead h2 { margin-top: 0.6em; }
section.lead ul.verdict { font-size: 15px; margin: 0.3em 0 0.5em; padding-left: 1.3em; }
section.lead ul.verdict li { margin-bottom: 0.25em; }
section.lead figure { margin: 0.4em 0; }
section.lead figure img { height: min(420px, 52vh); width: auto; max-width: 100%; }
"#;

/// The pages' one script: every table with a head and a body sorts by a column when the head
/// is clicked (or, focused, takes Enter or Space), ascending first, then descending, the head
/// marked by `aria-sort` (its arrow from the style sheet). A column whose every cell is a
/// number, a `within ref. res. (≤ X %)` bound (read as X) or empty sorts numerically, else as
/// text; `-`, `n/a` and empty cells come last either way, and equal cells keep their order. A
/// number may carry a leading `FAIL` or a trailing `*` or `%`. No backtick (no page holds
/// one).
pub const SORT_SCRIPT: &str = r#"(function () {
  function key(text) {
    var t = text.trim();
    var w = /^within ref\. res\. \(\u2264 ([-+0-9.e]+) ?%\)$/.exec(t);
    if (w) return parseFloat(w[1]);
    t = t.replace(/^FAIL\s*/, '').replace(/\s*[*%]$/, '');
    if (t === '' || t === '-' || t === 'n/a') return null;
    return /^[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$/i.test(t) ? parseFloat(t) : NaN;
  }
  Array.prototype.forEach.call(document.querySelectorAll('table'), function (table) {
    var body = table.tBodies[0];
    if (!body || !table.tHead || !table.tHead.rows.length) return;
    var heads = table.tHead.rows[0].cells;
    table.classList.add('sortable');
    Array.prototype.forEach.call(heads, function (th, j) {
      th.tabIndex = 0;
      th.setAttribute('aria-sort', 'none');
      function sort() {
        var asc = th.getAttribute('aria-sort') !== 'ascending';
        Array.prototype.forEach.call(heads, function (h) { h.setAttribute('aria-sort', 'none'); });
        th.setAttribute('aria-sort', asc ? 'ascending' : 'descending');
        var rows = Array.prototype.map.call(body.rows, function (r, i) {
          var t = r.cells[j] ? r.cells[j].textContent.trim() : '';
          return { r: r, i: i, t: t, k: key(t) };
        });
        var numeric = rows.every(function (x) { return x.k === null || !isNaN(x.k); });
        rows.sort(function (a, b) {
          var ma = a.k === null, mb = b.k === null;
          if (ma || mb) return ma === mb ? a.i - b.i : (ma ? 1 : -1);
          var d = numeric ? a.k - b.k : a.t.localeCompare(b.t, undefined, { numeric: true });
          return (asc ? d : -d) || a.i - b.i;
        });
        rows.forEach(function (x) { body.appendChild(x.r); });
      }
      th.addEventListener('click', sort);
      th.addEventListener('keydown', function (e) {
        if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); sort(); }
      });
    });
  });
})();
"#;

/// The head of a page titled `title`, up to and with `<body>`.
pub fn head(title: &str) -> String {
    format!("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n", escape(title))
}

/// `s` with `& < > " '` escaped (safe in text and in a quoted attribute).
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;").replace('\'', "&#39;")
}

/// `s` escaped, with each span between a pair of backticks as `<code>`; an unpaired backtick
/// becomes an apostrophe.
pub fn text(s: &str) -> String {
    let parts: Vec<&str> = s.split('`').collect();
    let mut out = escape(parts[0]);
    for (i, p) in parts.iter().enumerate().skip(1) {
        // `p` follows the i-th backtick, which opens a pair when it is odd-numbered and another
        // one follows.
        if i % 2 == 1 && i + 1 < parts.len() {
            let _ = write!(out, "<code>{}</code>", escape(p));
        } else {
            if i % 2 == 1 {
                out.push('\'');
            }
            out += &escape(p);
        }
    }
    out
}

/// An id for an anchor: lower-case ASCII letters and digits, the rest as `-`.
pub fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    let out = out.trim_matches('-').to_owned();
    if out.is_empty() { "section".into() } else { out }
}

/// Whether `cell` reads as a number, possibly with a leading `FAIL` or trailing `*` mark.
fn is_number(cell: &str) -> bool {
    let c = cell.trim();
    let c = c.strip_prefix("FAIL").unwrap_or(c).trim();
    let c = c.strip_suffix('*').unwrap_or(c).trim();
    !c.is_empty() && c.parse::<f64>().is_ok()
}

/// Cells that say nothing about a column's kind.
fn is_neutral(cell: &str) -> bool {
    let c = cell.trim();
    let c = c.strip_prefix("FAIL").unwrap_or(c).trim();
    matches!(c, "" | "-" | "n/a")
}

/// Per column of `t`: whether it holds numbers (at least one number, and nothing else but
/// neutral cells).
pub fn numeric_columns(t: &Table) -> Vec<bool> {
    (0..t.header.len())
        .map(|j| {
            let cells: Vec<&str> = t.rows.iter().filter_map(|r| r.get(j).map(String::as_str)).filter(|c| !is_neutral(c)).collect();
            !cells.is_empty() && cells.iter().all(|c| is_number(c))
        })
        .collect()
}

/// `t` as an HTML `<table>`, numeric columns right-aligned.
pub fn table(t: &Table) -> String {
    let num = numeric_columns(t);
    let class = |j: usize| if num.get(j).copied().unwrap_or(false) { " class=\"num\"" } else { "" };
    let mut s = String::from("<table>\n<thead><tr>");
    for (j, h) in t.header.iter().enumerate() {
        let _ = write!(s, "<th{}>{}</th>", class(j), text(h));
    }
    s += "</tr></thead>\n<tbody>\n";
    for r in &t.rows {
        s += "<tr>";
        for (j, c) in r.iter().enumerate() {
            let _ = write!(s, "<td{}>{}</td>", class(j), text(c));
        }
        s += "</tr>\n";
    }
    s += "</tbody>\n</table>\n";
    s
}

/// The files a chart may have beside it, in the order a figure links them.
pub const CHART_FILES: [(&str, &str); 4] = [("svg", "SVG"), ("png", "PNG"), ("pdf", "PDF"), ("csv", "CSV (the plotted data)")];

/// One heading of a page.
#[derive(Debug, Clone)]
struct Heading {
    level: u8,
    id: String,
    title: String,
}

/// A page under construction: its links to the other pages, its headings (for the contents
/// list) and its body.
#[derive(Debug, Clone)]
pub struct Page {
    title: String,
    links: Vec<(String, String)>,
    headings: Vec<Heading>,
    lead: String,
    body: String,
}

impl Page {
    /// An empty page titled `title` (also its `<h1>`).
    pub fn new(title: &str) -> Page {
        Page { title: title.to_owned(), links: Vec::new(), headings: Vec::new(), lead: String::new(), body: String::new() }
    }

    /// Links, in the page's top bar, to each `(text, href)` whose target exists: `href` is
    /// relative to `dir`, the folder the page is written into.
    pub fn link_existing(&mut self, dir: &Path, pages: &[(&str, &str)]) {
        for (label, href) in pages {
            if dir.join(href).is_file() {
                self.links.push(((*label).to_owned(), (*href).to_owned()));
            }
        }
    }

    /// A link in the top bar, whatever exists (the caller checked).
    pub fn link(&mut self, label: &str, href: &str) {
        self.links.push((label.to_owned(), href.to_owned()));
    }

    /// A heading of `level` (2 or 3) listed in the contents; returns its anchor id.
    pub fn section(&mut self, level: u8, title: &str) -> String {
        let base = slug(title);
        let mut id = base.clone();
        let mut k = 2;
        while self.headings.iter().any(|h| h.id == id) {
            id = format!("{base}-{k}");
            k += 1;
        }
        let _ = writeln!(self.body, "<h{level} id=\"{id}\">{}</h{level}>", text(title));
        self.headings.push(Heading { level, id: id.clone(), title: title.to_owned() });
        id
    }

    /// A paragraph of text ([`text`]).
    pub fn paragraph(&mut self, s: &str) {
        if !s.is_empty() {
            let _ = writeln!(self.body, "<p>{}</p>", text(s));
        }
    }

    /// A bulleted list of text items.
    pub fn list(&mut self, items: &[String]) {
        self.body += "<ul class=\"run\">\n";
        for i in items {
            let _ = writeln!(self.body, "<li>{}</li>", text(i));
        }
        self.body += "</ul>\n";
    }

    /// A table, folded into `<details>` when it has more than [`FOLD_ROWS`] rows.
    pub fn table(&mut self, t: &Table) {
        if t.rows.len() > FOLD_ROWS {
            let _ = write!(self.body, "<details>\n<summary>{} rows (click to show)</summary>\n{}</details>\n", t.rows.len(), table(t));
        } else {
            self.body += &table(t);
        }
    }

    /// Raw HTML.
    pub fn raw(&mut self, html: &str) {
        self.body += html;
    }

    /// The figure of the chart `folder/stem.*` (relative to `dir`, the page's folder): the
    /// image (the PNG if `png_first`, else the SVG, whichever exists), the caption, and a link
    /// to each of its files that exists. Nothing if neither image exists.
    pub fn figure(&mut self, dir: &Path, folder: &str, stem: &str, caption: &str, png_first: bool) {
        self.figure_as(&format!("fig-{}", slug(stem)), dir, folder, stem, caption, png_first);
    }

    /// [`Page::figure`] with the element id `id` (a chart shown twice has two ids). Returns
    /// whether it was written (an image exists).
    pub fn figure_as(&mut self, id: &str, dir: &Path, folder: &str, stem: &str, caption: &str, png_first: bool) -> bool {
        let rel = |ext: &str| if folder.is_empty() { format!("{stem}.{ext}") } else { format!("{folder}/{stem}.{ext}") };
        let exists = |ext: &str| dir.join(rel(ext)).is_file();
        let order = if png_first { ["png", "svg"] } else { ["svg", "png"] };
        let Some(img) = order.iter().find(|e| exists(e)) else { return false };
        let files: Vec<String> =
            CHART_FILES.iter().filter(|(ext, _)| exists(ext)).map(|(ext, name)| format!("<a href=\"{}\">{name}</a>", escape(&rel(ext)))).collect();
        let _ = writeln!(
            self.body,
            "<figure id=\"{}\"><img src=\"{}\" alt=\"{}\" loading=\"lazy\"><figcaption>{}<span class=\"files\">Files: {}</span></figcaption></figure>",
            escape(id),
            escape(&rel(img)),
            escape(stem),
            text(caption),
            files.join(" ")
        );
        true
    }

    /// Writes what `f` adds to the page into its lead, before the contents list (its headings
    /// are listed in the contents all the same), inside `<section class="lead" id="ID">`.
    pub fn lead(&mut self, id: &str, f: impl FnOnce(&mut Page)) {
        let body = std::mem::take(&mut self.body);
        f(self);
        let added = std::mem::replace(&mut self.body, body);
        let _ = write!(self.lead, "<section class=\"lead\" id=\"{}\">\n{added}</section>\n", escape(id));
    }

    /// The whole page: head, title, links to the other pages, the lead, the contents list, the
    /// body, the script that sorts the tables ([`SORT_SCRIPT`]).
    pub fn finish(self) -> String {
        let mut s = head(&self.title);
        let _ = writeln!(s, "<h1>{}</h1>", text(&self.title));
        if !self.links.is_empty() {
            s += "<nav class=\"pages\">Other pages: ";
            for (label, href) in &self.links {
                let _ = write!(s, "<a href=\"{}\">{}</a>", escape(href), text(label));
            }
            s += "</nav>\n";
        }
        s += &self.lead;
        s += "<nav class=\"contents\" id=\"contents\"><strong>Contents</strong>\n<ul>\n";
        let mut open_sub = false;
        for (i, h) in self.headings.iter().enumerate() {
            let next_is_sub = self.headings.get(i + 1).is_some_and(|n| n.level > h.level);
            if h.level >= 3 && !open_sub {
                s += "<ul>\n";
                open_sub = true;
            } else if h.level < 3 && open_sub {
                s += "</ul></li>\n";
                open_sub = false;
            }
            let _ = write!(s, "<li><a href=\"#{}\">{}</a>", h.id, text(&h.title));
            if h.level >= 3 || !next_is_sub {
                s += "</li>\n";
            } else {
                s += "\n";
            }
        }
        if open_sub {
            s += "</ul></li>\n";
        }
        s += "</ul>\n</nav>\n";
        s += &self.body;
        let _ = write!(s, "<script>\n{SORT_SCRIPT}</script>\n");
        s += "</body>\n</html>\n";
        s
    }
}

/// `path` as shown on a page: a path of the machine (absolute, or under the home folder)
/// reduced to `…/NAME`, its last component, so that no local path enters a page.
pub fn shown_path(path: &str) -> String {
    if is_local_path(path) {
        let name = path.trim_end_matches(['/', '\\']).rsplit(['/', '\\']).next().unwrap_or("");
        format!("…/{name}")
    } else {
        path.to_owned()
    }
}

/// The relative link from a page in `from_dir` to the file `to` (both existing; `/` as the
/// separator), or `None` if either cannot be resolved.
pub fn relative_href(from_dir: &Path, to: &Path) -> Option<String> {
    let from = std::fs::canonicalize(from_dir).ok()?;
    let to = std::fs::canonicalize(to).ok()?;
    let (f, t): (Vec<_>, Vec<_>) = (from.components().collect(), to.components().collect());
    let common = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return None;
    }
    let mut parts: Vec<String> = vec!["..".to_owned(); f.len() - common];
    parts.extend(t[common..].iter().map(|c| c.as_os_str().to_string_lossy().into_owned()));
    Some(parts.join("/"))
}

fn is_local_path(s: &str) -> bool {
    let b = s.as_bytes();
    s.starts_with('/') || s.starts_with("~/") || s.starts_with('\\') || (b.len() > 2 && b[0].is_ascii_alphabetic() && b[1] == b':' && (b[2] == b'\\' || b[2] == b'/'))
}

/// A command line as shown on a page: each argument that is a path of the machine (also after
/// `--flag=`) as [`shown_path`].
pub fn shown_command(command: &str) -> String {
    command
        .split(' ')
        .map(|a| match a.split_once('=') {
            Some((flag, value)) if flag.starts_with("--") => format!("{flag}={}", shown_path(value)),
            _ => shown_path(a),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backticks_become_code_and_none_is_left() {
        assert_eq!(text("run `skelbench run` <now>"), "run <code>skelbench run</code> &lt;now&gt;");
        assert_eq!(text("a `b` c `d"), "a <code>b</code> c 'd");
        assert_eq!(text("`x`"), "<code>x</code>");
        assert_eq!(text("it`s"), "it's");
        for s in ["a `b` c `d", "``", "```", "a`b`c`d`e`"] {
            assert!(!text(s).contains('`'), "{s} -> {}", text(s));
        }
    }

    #[test]
    fn numeric_columns_are_recognised() {
        let t = Table {
            header: vec!["name".into(), "x (ms)".into(), "y (%)".into()],
            rows: vec![vec!["a".into(), "1.25".into(), "12.3 *".into()], vec!["b".into(), "-".into(), "FAIL 4.50e-5".into()]],
        };
        assert_eq!(numeric_columns(&t), vec![false, true, true]);
        assert!(table(&t).contains("<td class=\"num\">1.25</td>"));
    }

    #[test]
    fn contents_list_every_heading_and_ids_are_unique() {
        let mut p = Page::new("T");
        let a = p.section(2, "Charts");
        p.section(3, "box");
        let b = p.section(2, "Charts");
        p.section(2, "Tables");
        assert_ne!(a, b);
        let html = p.finish();
        for id in ["charts", "box", "charts-2", "tables"] {
            assert!(html.contains(&format!("href=\"#{id}\"")) && html.contains(&format!("id=\"{id}\"")), "{id}: {html}");
        }
        assert_eq!(html.matches("<ul>").count(), html.matches("</ul>").count());
    }

    /// A name from data, as a cell, a heading and an element id, is text: no tag, no attribute
    /// closed early.
    #[test]
    fn a_hostile_name_is_escaped_in_text_and_attributes() {
        let name = "x<script>&%_\"/a,b";
        assert_eq!(escape(name), "x&lt;script&gt;&amp;%_&quot;/a,b");
        assert_eq!(escape("it's"), "it&#39;s");
        let t = Table { header: vec!["method".into()], rows: vec![vec![name.into()]] };
        assert!(table(&t).contains("<td>x&lt;script&gt;&amp;%_&quot;/a,b</td>"), "{}", table(&t));
        let dir = std::env::temp_dir().join(format!("skelbench-html-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("c.svg"), "<svg xmlns=\"http://www.w3.org/2000/svg\"/>").unwrap();
        let mut p = Page::new(name);
        p.lead("lead", |p| {
            p.section(2, name);
            assert!(p.figure_as(name, &dir, "", "c", name, false));
        });
        let html = p.finish();
        assert!(!html.contains("<script>&") && html.matches("<script>").count() == 1, "{html}");
        assert!(html.contains("<figure id=\"x&lt;script&gt;&amp;%_&quot;/a,b\">"), "{html}");
        assert!(html.contains("<title>x&lt;script&gt;&amp;%_&quot;/a,b</title>"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn local_paths_are_shortened() {
        assert_eq!(shown_command("skelbench run --root /home/me/skelbench --out=/tmp/r1 --scene box"), "skelbench run --root …/skelbench --out=…/r1 --scene box");
        assert_eq!(shown_path("reports/run-1"), "reports/run-1");
        assert_eq!(shown_path("C:\\Users\\me\\out"), "…/out");
    }
}
