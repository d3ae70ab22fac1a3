//! `skelbench plot REPORT` on the committed report of the default suite: the figures at the
//! column preset are 252 pt wide (each PDF's MediaBox) and their smallest text is at least 7 pt
//! (every `font-size` of the SVG written beside each PDF, over its user units per point); a
//! chosen method subset is what is drawn; unknown methods, families, scenes, presets, style
//! files and folders are bad input (exit 2) naming what was wrong; `--all` and `--style`
//! change what is drawn.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn report() -> PathBuf {
    common::repo().join("reports/default-suite")
}

fn plot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skelbench")).arg("plot").args(args).current_dir(common::repo()).output().expect("skelbench runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skelbench-plot-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|x| x == ext)).collect();
    v.sort();
    v
}

/// The width (pt) of the first page's MediaBox `[0 0 W H]`.
fn media_width(pdf: &Path) -> f64 {
    let bytes = std::fs::read(pdf).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    let at = text.find("/MediaBox").unwrap_or_else(|| panic!("{}: no MediaBox", pdf.display()));
    let open = at + text[at..].find('[').expect("[");
    let close = open + text[open..].find(']').expect("]");
    let v: Vec<f64> = text[open + 1..close].split_whitespace().map(|x| x.parse().unwrap()).collect();
    v[2] - v[0]
}

/// The attribute `name="..."` of the `<svg` element.
fn svg_attr<'a>(svg: &'a str, name: &str) -> &'a str {
    let head = &svg[..svg.find('>').unwrap()];
    let key = format!(" {name}=\"");
    let at = head.find(&key).unwrap_or_else(|| panic!("no {name}")) + key.len();
    &head[at..at + head[at..].find('"').unwrap()]
}

/// The smallest text (pt) of an SVG: each `font-size` in user units over the units per point
/// (the viewBox width over the declared width in pt).
fn smallest_text_pt(svg: &str) -> Option<f64> {
    let width_pt: f64 = svg_attr(svg, "width").strip_suffix("pt").expect("width in pt").parse().unwrap();
    let view: Vec<f64> = svg_attr(svg, "viewBox").split_whitespace().map(|x| x.parse().unwrap()).collect();
    let per_pt = view[2] / width_pt;
    svg.split("font-size=\"").skip(1).map(|s| s[..s.find('"').unwrap()].parse::<f64>().unwrap() / per_pt).reduce(f64::min)
}

/// The values of `column` in a CSV file.
fn column(csv_file: &Path, column: &str) -> Vec<String> {
    let mut r = csv::Reader::from_path(csv_file).unwrap();
    let i = r.headers().unwrap().iter().position(|c| c == column).unwrap_or_else(|| panic!("{}: no column {column}", csv_file.display()));
    r.records().map(|rec| rec.unwrap()[i].to_string()).collect()
}

fn fills(svg: &str) -> BTreeSet<String> {
    svg.split("fill=\"").skip(1).map(|s| s[..s.find('"').unwrap()].to_string()).filter(|f| f.starts_with('#')).collect()
}

#[test]
fn column_figures_are_252_pt_wide_with_text_of_at_least_7_pt() {
    let out = tmp("column");
    let o = plot(&[report().to_str().unwrap(), "--method", "frame/corrected", "--method", "halfspace/hertz", "--preset", "column", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "exit {:?}\n{stdout}\n{}", o.status.code(), String::from_utf8_lossy(&o.stderr));
    let pdfs = files(&out, "pdf");
    // Every chart of the report with a figure kind: 7 scenes x (2 Pareto, force, budget, map),
    // 4 pooled Pareto charts, 3 data profiles.
    println!("{} PDFs written", pdfs.len());
    assert_eq!(pdfs.len(), 7 * 5 + 4 + 3, "{stdout}");
    let mut smallest = f64::INFINITY;
    for pdf in &pdfs {
        let w = media_width(pdf);
        assert!((w - 252.0).abs() < 0.01, "{}: page {w} pt wide, expected 252", pdf.display());
        let svg = std::fs::read_to_string(pdf.with_extension("svg")).unwrap();
        assert_eq!(svg_attr(&svg, "width"), "252pt", "{}", pdf.display());
        let s = smallest_text_pt(&svg).unwrap_or_else(|| panic!("{}: no text", pdf.display()));
        assert!(s >= 7.0 - 1e-9, "{}: text of {s} pt, expected at least 7", pdf.display());
        smallest = smallest.min(s);
    }
    println!("every page 252 pt wide; smallest text {smallest} pt (bound: 7 pt)");
    // Only the chosen methods are drawn.
    for stem in ["pareto_field_pooled", "pareto_force_box"] {
        let drawn: BTreeSet<String> = column(&out.join(format!("{stem}.csv")), "method").into_iter().collect();
        println!("{stem}: drawn {drawn:?}");
        assert_eq!(drawn, ["frame/corrected", "halfspace/hertz"].map(String::from).into_iter().collect(), "{stem}");
    }
    let map_cols = csv::Reader::from_path(out.join("map_box.csv")).unwrap().headers().unwrap().iter().map(str::to_string).collect::<Vec<_>>();
    println!("map_box columns: {map_cols:?}");
    assert_eq!(map_cols, ["triangle", "reference (% of peak)", "frame/corrected (% of peak)", "halfspace/hertz (% of peak)"]);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_input_is_refused_naming_it() {
    let r = report();
    let r = r.to_str().unwrap();
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let style = dir.join("broken_style.toml");
    std::fs::write(&style, "version = 1\nfallback_markers = [\"circle\"]\nfallback_hues = [\"blue\"]\n").unwrap();
    let not_report = dir.join("empty");
    std::fs::create_dir_all(&not_report).unwrap();
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let cases: [(Vec<&str>, &[&str]); 6] = [
        (vec![r, "--method", "nosuch/cfg", "--out", o], &["--method nosuch/cfg", "known:", "frame/corrected", "halfspace/hertz"]),
        (vec![r, "--family", "nofamily", "--out", o], &["--family nofamily", "known:", "green"]),
        (vec![r, "--scene", "noscene", "--out", o], &["--scene noscene", "known:", "two_round_holes"]),
        (vec![r, "--preset", "poster", "--out", o], &["--preset poster", "column, text, slide"]),
        (vec![r, "--style", style.to_str().unwrap(), "--out", o], &["broken_style.toml", "fallback_hues[0]", "#RRGGBB"]),
        (vec![not_report.to_str().unwrap(), "--out", o], &["results.json", "cannot read"]),
    ];
    for (args, expect) in cases {
        let out = plot(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        println!("{args:?} -> exit {:?}: {}", out.status.code(), err.trim());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        for e in expect {
            assert!(err.contains(e), "{args:?}: {e:?} not in {err}");
        }
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    }
    assert!(!out.join("pareto_field_box.pdf").exists(), "nothing drawn on bad input");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn all_and_style_change_what_is_drawn() {
    let r = report();
    let dir = tmp("all");
    let run = |name: &str, extra: &[&str]| -> String {
        let out = dir.join(name);
        let mut args = vec![r.to_str().unwrap(), "--scene", "box", "--preset", "text", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = plot(&args);
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(!out.join("pareto_field_pooled.pdf").exists(), "--scene box leaves the pooled charts out");
        std::fs::read_to_string(out.join("pareto_field_box.svg")).unwrap()
    };
    let default = run("default", &[]);
    let all = run("all", &["--all"]);
    let (h0, h1) = (svg_attr(&default, "height").to_string(), svg_attr(&all, "height").to_string());
    let (c0, c1) = (fills(&default).len(), fills(&all).len());
    println!("pareto_field_box: default {h0} high, {c0} fill colours; --all {h1} high, {c1} fill colours");
    // --all draws every configuration in its colour, with a legend under the plot.
    assert!(c1 > c0 + 5, "--all: {c1} fill colours against {c0}");
    let (h0, h1): (f64, f64) = (h0.trim_end_matches("pt").parse().unwrap(), h1.trim_end_matches("pt").parse().unwrap());
    assert!(h1 > h0, "--all adds a legend: {h1} pt against {h0} pt");
    for label in ["mass-spring/h5mm-ie", "frame/legacy", "green/p1-h10mm"] {
        assert!(all.contains(label), "--all names {label}");
    }
    // A style whose frame hue is magenta: frame/corrected (shade 1) is drawn in #C700C7
    // (round(255 x 0.78) = 199), which the compiled-in style never draws.
    let text = std::fs::read_to_string(common::repo().join("crates/report/chart_style.toml")).unwrap();
    let magenta = text.replacen("[families.frame]\nhue = \"#0072B2\"", "[families.frame]\nhue = \"#FF00FF\"", 1);
    assert_ne!(magenta, text, "the committed style lists the frame family's hue");
    std::fs::create_dir_all(&dir).unwrap();
    let style = dir.join("magenta.toml");
    std::fs::write(&style, magenta).unwrap();
    let styled = run("styled", &["--style", style.to_str().unwrap()]);
    println!("#C700C7 in the default: {}, with --style: {}", default.contains("#C700C7"), styled.contains("#C700C7"));
    assert!(!default.contains("#C700C7") && styled.contains("#C700C7"));
    let _ = std::fs::remove_dir_all(&dir);
}
