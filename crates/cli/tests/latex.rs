//! The LaTeX tables fit the page: every table a report writes, portrait (`tables/NAME.tex`) and
//! landscape (`tables/landscape/NAME.tex`), of a small real run and of the committed report of
//! the default suite (written again by `skelbench tables`), compiled by pdflatex in a minimal
//! `\documentclass[10pt]{article}` with the packages the tables' first lines name, without an
//! overfull box or a float too large for the page; and an outside entry's name holding LaTeX's
//! special characters compiled as a table row. Where pdflatex is not installed the tests say so
//! and skip (`scripts/test.sh` installs texlive-latex-recommended).

use std::path::{Path, PathBuf};
use std::process::Command;

use skelbench_report::table::Table;
use skelbench_report::tex::{self, Variant};

mod common;

/// The preamble of every compiled table: a standard article at 10 pt (text width 345 pt, text
/// height 550 pt) and the packages the tables need.
const PREAMBLE: &str = "\\documentclass[10pt]{article}\n\\usepackage{booktabs}\n\\usepackage{longtable}\n\\usepackage{pdflscape}\n";

fn pdflatex_installed() -> bool {
    let ok = Command::new("pdflatex").arg("--version").output().is_ok_and(|o| o.status.success());
    if !ok {
        println!("SKIPPED: pdflatex is not installed, the LaTeX tables were not compiled (apt-get install texlive-latex-recommended)");
    }
    ok
}

/// What pdflatex said of one table.
#[derive(Debug)]
struct Compiled {
    /// The table's file.
    table: PathBuf,
    /// The widths by which boxes overflowed (pt), from the log's `Overfull \hbox (Xpt too wide)`.
    overfull_pt: Vec<f64>,
    /// The log's `Float too large for page` warnings.
    too_tall: Vec<String>,
    /// The PDF's pages.
    pages: usize,
}

/// Compiles `table` (a fragment for `\input`) alone in a minimal article in the folder `work`,
/// twice (a longtable's column widths settle on the second run); fails on a LaTeX error.
fn compile(table: &Path, work: &Path) -> Compiled {
    let _ = std::fs::remove_dir_all(work);
    std::fs::create_dir_all(work).unwrap();
    let fragment = std::fs::read_to_string(table).unwrap_or_else(|e| panic!("{}: {e}", table.display()));
    // The first line names the packages the table needs: all of them are in the preamble.
    let first = fragment.lines().next().unwrap_or_default();
    assert!(first.starts_with("% skelbench table ") && first.contains("\\usepackage{booktabs}"), "{}: first line {first:?}", table.display());
    for p in first.split("\\usepackage{").skip(1).map(|p| p.split('}').next().unwrap()) {
        assert!(PREAMBLE.contains(&format!("\\usepackage{{{p}}}")), "{}: needs {p}, which the test's preamble lacks", table.display());
    }
    std::fs::write(work.join("table.tex"), &fragment).unwrap();
    std::fs::write(work.join("doc.tex"), format!("{PREAMBLE}\\begin{{document}}\n\\input{{table.tex}}\n\\end{{document}}\n")).unwrap();
    let mut log = String::new();
    for _ in 0..2 {
        let o = Command::new("pdflatex").args(["-interaction=nonstopmode", "-halt-on-error", "doc.tex"]).current_dir(work).output().unwrap();
        log = std::fs::read_to_string(work.join("doc.log")).unwrap_or_else(|_| String::from_utf8_lossy(&o.stdout).into_owned());
        assert!(o.status.success(), "pdflatex failed on {}:\n{}", table.display(), &log[log.len().saturating_sub(3000)..]);
    }
    let overfull_pt = log
        .lines()
        .filter_map(|l| l.strip_prefix("Overfull \\hbox ("))
        .map(|r| r.split("pt too wide").next().unwrap().parse::<f64>().unwrap_or(f64::INFINITY))
        .collect();
    let too_tall = log.lines().filter(|l| l.contains("Float too large for page")).map(str::to_owned).collect();
    let pages = log
        .lines()
        .find_map(|l| l.strip_prefix("Output written on doc.pdf ("))
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    Compiled { table: table.to_owned(), overfull_pt, too_tall, pages }
}

/// Compiles every table of `tables` and `tables/landscape` (at least `at_least` in all) and fails
/// naming the worst overfull box and its table; prints each table's pages.
fn compile_all(tables: &Path, work: &Path, at_least: usize) {
    let mut files: Vec<PathBuf> = Vec::new();
    for dir in [tables.to_owned(), tables.join("landscape")] {
        let mut here: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "tex"))
            .collect();
        assert!(!here.is_empty(), "{}: no table", dir.display());
        here.sort();
        files.extend(here);
    }
    assert!(files.len() >= at_least, "{} tables under {}, expected at least {at_least}", files.len(), tables.display());
    let results: Vec<Compiled> = files.iter().enumerate().map(|(i, f)| compile(f, &work.join(i.to_string()))).collect();
    for r in &results {
        let worst = r.overfull_pt.iter().copied().fold(0.0, f64::max);
        println!("{}: {} pages, {} overfull boxes (worst {worst:.2} pt)", r.table.display(), r.pages, r.overfull_pt.len());
    }
    let worst = results.iter().flat_map(|r| r.overfull_pt.iter().map(move |pt| (*pt, &r.table))).max_by(|a, b| a.0.total_cmp(&b.0));
    let overfull: usize = results.iter().map(|r| r.overfull_pt.len()).sum();
    if let Some((pt, table)) = worst {
        panic!("{overfull} overfull boxes (bound: none); the worst {pt} pt too wide, in {}", table.display());
    }
    let tall: Vec<String> = results.iter().flat_map(|r| r.too_tall.iter().map(move |w| format!("{}: {w}", r.table.display()))).collect();
    assert!(tall.is_empty(), "floats too large for the page (bound: none): {tall:?}");
    println!("{} tables compiled, no overfull box, no float too large", results.len());
}

#[test]
fn the_tables_of_a_small_run_fit_the_page() {
    if !pdflatex_installed() {
        return;
    }
    let root = common::test_root();
    let parent = std::env::temp_dir().join(format!("skelbench-latex-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&parent);
    let out = parent.join("suite");
    let o = Command::new(env!("CARGO_BIN_EXE_skelbench"))
        .args(["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--method", "frame/corrected", "--method", "frame/stiffness"])
        .args(["--updates", "1000", "--warmup", "10", "--quiet", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    for n in ["verdict", "headline", "budget", "no_model", "calibration", "latency", "failures", "steps"] {
        for f in [out.join("tables").join(format!("{n}.tex")), out.join("tables/landscape").join(format!("{n}.tex"))] {
            let tex = std::fs::read_to_string(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            assert!(tex.contains("\\toprule") && tex.contains("\\midrule") && tex.contains("\\bottomrule"), "{}: booktabs rules", f.display());
            assert!(!tex.contains("µ") && !tex.contains('`') && !tex.contains("skelbench:"), "{}: unescaped text or a prefixed caption", f.display());
        }
    }
    compile_all(&out.join("tables"), &parent.join("latex"), 16);

    // Columns chosen by name, in that order; an unknown one is refused naming the known ones.
    let chosen = parent.join("chosen");
    let o = Command::new(env!("CARGO_BIN_EXE_skelbench"))
        .args(["tables", out.to_str().unwrap(), "--out", chosen.to_str().unwrap(), "--table", "headline", "--columns", "headline=method,p99_9_update,rel_l2_mean"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let tex = std::fs::read_to_string(chosen.join("headline.tex")).unwrap();
    assert!(tex.contains("\\begin{tabular}{lrr}"), "three columns, a text and two numbers:\n{tex}");
    let heads = tex.lines().find(|l| l.starts_with("method & ")).expect("the heads");
    assert!(heads.find("p99.9").unwrap() < heads.find("rel. L2").unwrap(), "in the order chosen: {heads}");
    assert_eq!(std::fs::read_dir(&chosen).unwrap().count(), 1, "only the table asked for");
    let o = Command::new(env!("CARGO_BIN_EXE_skelbench")).args(["tables", out.to_str().unwrap(), "--out", chosen.to_str().unwrap(), "--columns", "headline=method,nonsense"]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "bad input: {err}");
    assert!(err.contains("nonsense") && err.contains("rel_l2_mean"), "{err}");
    // A folder that cannot be written (under a file): an I/O error, naming the path.
    let under_a_file = out.join("results.json").join("tables");
    let o = Command::new(env!("CARGO_BIN_EXE_skelbench")).args(["tables", out.to_str().unwrap(), "--out", under_a_file.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(4), "an I/O error: {err}");
    assert!(err.contains("results.json"), "{err}");
    let _ = std::fs::remove_dir_all(&parent);
}

#[test]
fn the_committed_reports_tables_fit_the_page() {
    if !pdflatex_installed() {
        return;
    }
    let report = common::repo().join("reports/default-suite");
    let parent = std::env::temp_dir().join(format!("skelbench-latex-committed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&parent);
    let out = parent.join("tables");
    for landscape in [false, true] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_skelbench"));
        cmd.args(["tables", report.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        if landscape {
            cmd.arg("--landscape");
        }
        let o = cmd.output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        print!("{}", String::from_utf8_lossy(&o.stdout));
    }
    compile_all(&out, &parent.join("latex"), 16);
    let _ = std::fs::remove_dir_all(&parent);
}

/// The name of an outside entry holding every character LaTeX treats specially.
const OUTSIDE: &str = "x<script>&%_\"/a,b";

#[test]
fn an_outside_name_compiles_as_it_reads() {
    let t = Table {
        header: vec!["scene".into(), "method".into(), "rel. L2, mean (%)".into(), "p99.9 update (µs)".into()],
        rows: vec![vec!["box".into(), OUTSIDE.into(), "12.3".into(), "8.65".into()], vec!["box".into(), "frame/corrected".into(), "770 *".into(), "8.65".into()]],
    };
    let parent = std::env::temp_dir().join(format!("skelbench-latex-outside-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&parent);
    std::fs::create_dir_all(parent.join("tables/landscape")).unwrap();
    for variant in [Variant::Portrait, Variant::Landscape] {
        let r = tex::table_of(&t, &[], &format!("Outside entry {OUTSIDE}."), "", "outside", variant);
        assert!(!r.latex.contains(OUTSIDE) && !r.latex.contains("<script>") && !r.latex.contains("_%"), "unescaped:\n{}", r.latex);
        assert!(r.latex.contains(&tex::escape(OUTSIDE)), "{}", r.latex);
        let dir = if variant == Variant::Portrait { parent.join("tables") } else { parent.join("tables/landscape") };
        std::fs::write(dir.join("outside.tex"), &r.latex).unwrap();
    }
    if !pdflatex_installed() {
        return;
    }
    compile_all(&parent.join("tables"), &parent.join("latex"), 2);
    // Where mutool is installed, the PDF's text holds the name as written.
    let pdf = parent.join("latex/0/doc.pdf");
    match Command::new("mutool").args(["draw", "-q", "-F", "txt", "-o", "-"]).arg(&pdf).output() {
        Ok(o) if o.status.success() => {
            let text = String::from_utf8_lossy(&o.stdout);
            let lines: Vec<&str> = text.lines().filter(|l| l.contains("script")).collect();
            println!("the lines of the PDF holding the name: {lines:?}");
            assert!(lines.len() >= 2, "the caption and the row: {lines:?}");
            for l in lines {
                assert!(l.contains(OUTSIDE), "the PDF reads {l:?}, not {OUTSIDE:?}");
            }
        }
        _ => println!("mutool not installed: the PDF's text was not read back"),
    }
    let _ = std::fs::remove_dir_all(&parent);
}

#[test]
fn a_table_wider_than_the_page_is_seen() {
    // Twelve columns of unbreakable names, all shown: no layout fits them in 345 pt.
    let t = Table { header: (0..12).map(|i| format!("c{i}")).collect(), rows: vec![(0..12).map(|_| "frame-cal/corrected".to_owned()).collect()] };
    let r = tex::table_of(&t, &[], "Too wide.", "", "wide", Variant::Portrait);
    println!("estimated {:.0} pt (page: {} pt)", r.width_pt, tex::PORTRAIT_PT);
    assert!(r.width_pt > tex::PORTRAIT_PT, "the estimate {:.0} pt should exceed the page", r.width_pt);
    if !pdflatex_installed() {
        return;
    }
    let parent = std::env::temp_dir().join(format!("skelbench-latex-wide-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&parent);
    std::fs::create_dir_all(&parent).unwrap();
    std::fs::write(parent.join("wide.tex"), &r.latex).unwrap();
    let c = compile(&parent.join("wide.tex"), &parent.join("latex"));
    let worst = c.overfull_pt.iter().copied().fold(0.0, f64::max);
    println!("pdflatex: {} overfull boxes, the worst {worst:.1} pt too wide", c.overfull_pt.len());
    // The estimate is within a few points of what pdflatex sets.
    assert!(worst > 0.0, "pdflatex saw no overfull box in a table estimated {:.0} pt wide", r.width_pt);
    assert!((worst + tex::PORTRAIT_PT - r.width_pt).abs() < 0.03 * r.width_pt, "set {:.1} pt, estimated {:.1} pt (bound: 3 %)", worst + tex::PORTRAIT_PT, r.width_pt);
    let _ = std::fs::remove_dir_all(&parent);
}
