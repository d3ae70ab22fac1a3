//! `skelbench compare`, `run --baseline` and `trend` on report folders written by real (small)
//! runs of `skelbench run`: an unchanged rerun passes, an injected accuracy regression is
//! flagged with exit code 3 naming its row, a timing change inside the measured band passes
//! and one outside it is flagged, missing rows are reported, a folder that is not a report is
//! bad input, and a report of another format version than 2 is refused by `compare` (and
//! skipped by `trend`) with one line naming its version.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use serde_json::Value;

mod common;
use common::repo;


fn skelbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skelbench")).args(args).current_dir(repo()).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skelbench-compare-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A small real run: one scene, two methods, the shortest trajectory.
fn small_run(out: &Path, extra: &[&str]) -> Output {
    let root = repo();
    let mut args = vec!["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--method", "frame/stiffness"];
    args.extend(["--updates", "1000", "--warmup", "10", "--no-charts", "--no-vertices", "--quiet"]);
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend(extra);
    skelbench(&args)
}

/// Two reruns of the same small suite, made once for every test.
fn reruns() -> &'static (PathBuf, PathBuf) {
    static RUNS: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    RUNS.get_or_init(|| {
        let (a, b) = (scratch("run-a"), scratch("run-b"));
        for d in [&a, &b] {
            let o = small_run(d, &[]);
            assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
        }
        (a, b)
    })
}

fn copy_dir(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
        }
    }
}

/// Multiplies `column` of the rows of `file` in `dir` matching every `(column, value)` of
/// `select` by `factor`; returns the rows changed.
fn scale(dir: &Path, file: &str, select: &[(&str, &str)], column: &str, factor: f64) -> usize {
    let path = dir.join(file);
    let mut r = csv::Reader::from_path(&path).unwrap();
    let header = r.headers().unwrap().clone();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap_or_else(|| panic!("no column {n}"));
    let target = col(column);
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut changed = 0;
    for rec in r.records() {
        let rec = rec.unwrap();
        let mut row: Vec<String> = rec.iter().map(str::to_owned).collect();
        if select.iter().all(|(c, v)| row[col(c)] == *v) {
            let x: f64 = row[target].parse().unwrap();
            row[target] = format!("{:e}", x * factor);
            changed += 1;
        }
        rows.push(row);
    }
    let mut w = csv::Writer::from_path(&path).unwrap();
    w.write_record(&header).unwrap();
    for row in rows {
        w.write_record(&row).unwrap();
    }
    w.flush().unwrap();
    changed
}

fn read_json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

fn changes(dir: &Path) -> Vec<Value> {
    read_json(&dir.join("compare.json"))["changes"].as_array().unwrap().clone()
}

/// The committed band factor of a timing metric for the method family `family` (its own, where
/// the family was measured, as `compare` uses it).
fn band(family: &str, metric: &str) -> f64 {
    let b = read_json(&repo().join("crates/regression/timing_band.json"));
    b["families"][family][metric]["factor"].as_f64().or_else(|| b["metrics"][metric]["factor"].as_f64()).unwrap()
}

const ROW: [(&str, &str); 4] = [("scene", "box"), ("load", "force_center"), ("step", "0"), ("method", "frame/stiffness")];

#[test]
fn an_unchanged_rerun_passes() {
    let (a, b) = reruns();
    // Two real runs: the accuracy figures must agree to the formatting tolerance (the timing of
    // a debug build is not what this checks, hence the wide band).
    let o = skelbench(&["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--timing-band", "1000"]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{stdout}{}", text(&o.stderr));
    assert!(stdout.contains("0 regressions"), "{stdout}");
    let c = read_json(&b.join("compare.json"));
    assert!(c["changes"].as_array().unwrap().is_empty(), "{}", c["changes"]);
    assert!(c["unchanged"]["accuracy"].as_u64().unwrap() > 20, "{}", c["unchanged"]);
    assert!(c["missing_rows"].as_array().unwrap().is_empty() && c["new_rows"].as_array().unwrap().is_empty());
    assert!(b.join("compare.md").is_file());

    // The same files under the committed band: nothing moved at all.
    let same = scratch("same");
    copy_dir(a, &same);
    let o = skelbench(&["compare", a.to_str().unwrap(), same.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stdout));
    assert!(changes(&same).is_empty());
}

#[test]
fn an_injected_accuracy_regression_is_flagged_and_an_improvement_is_not() {
    let (a, _) = reruns();
    let worse = scratch("worse");
    copy_dir(a, &worse);
    assert_eq!(scale(&worse, "metrics.csv", &ROW, "rel_l2", 1.10), 1);
    let o = skelbench(&["compare", a.to_str().unwrap(), worse.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{stdout}{}", text(&o.stderr));
    // (a cell of its own: dent_rel_l2 and far_rel_l2 contain the name)
    let line = stdout.lines().find(|l| l.split_whitespace().any(|w| w == "rel_l2")).unwrap_or_else(|| panic!("no rel_l2 line in {stdout}"));
    for word in ["box", "force_center", "frame/stiffness", "+10.000%"] {
        assert!(line.contains(word), "{line} lacks {word}");
    }
    assert!(stdout.contains("1 regressions") && stdout.contains("REGRESSION"), "{stdout}");
    let c = changes(&worse);
    assert_eq!(c.len(), 1, "{c:?}");
    assert_eq!((c[0]["metric"].as_str(), c[0]["verdict"].as_str(), c[0]["load"].as_str()), (Some("rel_l2"), Some("regression"), Some("force_center")));

    // A change of one part in 10^7 is beyond float formatting: flagged too.
    let slight = scratch("slight");
    copy_dir(a, &slight);
    scale(&slight, "metrics.csv", &ROW, "anchor_error", 1.0 + 1e-7);
    assert_eq!(skelbench(&["compare", a.to_str().unwrap(), slight.to_str().unwrap()]).status.code(), Some(3));

    let better = scratch("better");
    copy_dir(a, &better);
    scale(&better, "metrics.csv", &ROW, "rel_l2", 0.9);
    let o = skelbench(&["compare", a.to_str().unwrap(), better.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stdout));
    assert!(text(&o.stdout).contains("1 improvements"), "{}", text(&o.stdout));
}

/// Sets `column` of the rows of `file` in `dir` matching every `(column, value)` of `select`
/// to `value`; returns the rows changed.
fn set(dir: &Path, file: &str, select: &[(&str, &str)], column: &str, value: &str) -> usize {
    let mut n = 0;
    let path = dir.join(file);
    let mut r = csv::Reader::from_path(&path).unwrap();
    let header = r.headers().unwrap().clone();
    let col = |c: &str| header.iter().position(|h| h == c).unwrap();
    let rows: Vec<Vec<String>> = r
        .records()
        .map(|rec| {
            let mut row: Vec<String> = rec.unwrap().iter().map(str::to_owned).collect();
            if select.iter().all(|(c, v)| row[col(c)] == *v) {
                row[col(column)] = value.to_string();
                n += 1;
            }
            row
        })
        .collect();
    let mut w = csv::Writer::from_path(&path).unwrap();
    w.write_record(&header).unwrap();
    for row in rows {
        w.write_record(&row).unwrap();
    }
    w.flush().unwrap();
    n
}

/// `metric`'s value and its rounds' interval `[lo, hi]` of the rows selected (timed in six
/// rounds, the intervals' coverage 0.969, whatever the engine of this revision wrote).
fn set_quantile(dir: &Path, select: &[(&str, &str)], metric: &str, [v, lo, hi]: [f64; 3]) {
    assert_eq!(set(dir, "cost.csv", select, metric, &format!("{v:e}")), 1);
    set(dir, "cost.csv", select, &format!("{metric}_lo"), &format!("{lo:e}"));
    set(dir, "cost.csv", select, &format!("{metric}_hi"), &format!("{hi:e}"));
    set(dir, "cost.csv", select, "rounds", "6");
    set(dir, "cost.csv", select, "interval_coverage", "9.69e-1");
}

/// Marks the run of `dir` as timed on a quiet machine (`load` in `results.json` and
/// `run.json`): the copies below fabricate their timings, so whether the machine that ran
/// the test was busy (other tests' runs beside it) is no part of what they test.
fn quiet(dir: &Path) {
    for file in ["results.json", "run.json"] {
        let path = dir.join(file);
        let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        if let Some(load) = v.get_mut("load").filter(|l| l.is_object()) {
            load["busy"] = Value::Bool(false);
            load["other_share"] = serde_json::json!(0.01);
        }
        std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    }
}

/// An update quantile is judged by its rounds' intervals: apart by more than the band is a
/// change, inside it is noise. The row's median is set to 1 ms [0.9, 1.1] in a copy of a real
/// run (above the 20 µs floor below which nothing is judged) and moved from there.
#[test]
fn timing_inside_the_band_passes_and_outside_is_flagged() {
    let (a, _) = reruns();
    let f = band("frame", "median_s");
    assert!(f > 1.0);
    let method = [("scene", "box"), ("method", "frame/stiffness")];
    let base = scratch("base");
    copy_dir(a, &base);
    quiet(&base);
    set_quantile(&base, &method, "median_s", [1e-3, 0.9e-3, 1.1e-3]);
    set_quantile(&base, &method, "p99_s", [2e-3, 1.8e-3, 2.2e-3]);
    let moved = |name: &str, metric: &str, k: f64| {
        let d = scratch(name);
        copy_dir(&base, &d);
        let [v, lo, hi] = if metric == "median_s" { [1e-3, 0.9e-3, 1.1e-3] } else { [2e-3, 1.8e-3, 2.2e-3] };
        set_quantile(&d, &method, metric, [k * v, k * lo, k * hi]);
        d
    };
    // slower by sqrt(f): the new lo 0.9 sqrt(f) ms is below the old hi times the band
    let inside = moved("inside", "median_s", f.sqrt());
    let o = skelbench(&["compare", base.to_str().unwrap(), inside.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stdout));
    assert!(changes(&inside).is_empty(), "{:?}", changes(&inside));

    // slower by 1.5 f: the new lo 1.35 f ms is above the old hi times the band, 1.1 f ms
    let outside = moved("outside", "median_s", 1.5 * f);
    let o = skelbench(&["compare", base.to_str().unwrap(), outside.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{stdout}");
    assert!(stdout.lines().any(|l| l.contains("median_s") && l.contains("frame/stiffness") && l.contains("intervals apart")), "{stdout}");
    // A narrower band given on the command line flags the change inside the committed one.
    let o = skelbench(&["compare", base.to_str().unwrap(), inside.to_str().unwrap(), "--timing-band", "median_s=1"]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o.stdout));
    // Faster beyond the band is an improvement, not a regression.
    let faster = moved("faster", "p99_s", 1.0 / (1.5 * band("frame", "p99_s")));
    let o = skelbench(&["compare", base.to_str().unwrap(), faster.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stdout));
    assert_eq!(changes(&faster).len(), 1, "{:?}", changes(&faster));
}

#[test]
fn missing_rows_are_reported_and_a_folder_that_is_not_a_report_is_bad_input() {
    let (a, _) = reruns();
    let fewer = scratch("fewer");
    copy_dir(a, &fewer);
    let metrics = std::fs::read_to_string(fewer.join("metrics.csv")).unwrap();
    let kept: Vec<&str> = metrics.lines().filter(|l| !(l.starts_with("box,indent_edge,indent,2,") && l.contains(",zero/field,"))).collect();
    assert_eq!(kept.len() + 1, metrics.lines().count());
    std::fs::write(fewer.join("metrics.csv"), kept.join("\n") + "\n").unwrap();
    let o = skelbench(&["compare", a.to_str().unwrap(), fewer.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{stdout}");
    assert!(stdout.contains("1 rows missing from the new report") && stdout.contains("box indent_edge step 2 zero/field"), "{stdout}");
    let o = skelbench(&["compare", a.to_str().unwrap(), fewer.to_str().unwrap(), "--allow-missing"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stdout));
    // Reversed, the row is new: reported, not a regression.
    let out = scratch("reversed");
    let o = skelbench(&["compare", fewer.to_str().unwrap(), a.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stdout));
    assert_eq!(read_json(&out.join("compare.json"))["new_rows"].as_array().unwrap().len(), 1);

    let empty = scratch("empty");
    std::fs::create_dir_all(&empty).unwrap();
    for args in [vec!["compare", a.to_str().unwrap(), empty.to_str().unwrap()], vec!["compare", a.to_str().unwrap()], vec!["trend", empty.to_str().unwrap()]] {
        let o = skelbench(&args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    }
    let o = skelbench(&["compare", a.to_str().unwrap(), empty.to_str().unwrap()]);
    assert!(text(&o.stderr).contains("not a skelbench report folder (no run.json)"), "{}", text(&o.stderr));
}

/// Sets the format version of the report in `dir` (`None`: removes it from results.json).
fn set_version(dir: &Path, version: Option<u64>) {
    let path = dir.join("results.json");
    let mut results = read_json(&path);
    assert_eq!(results["format"].as_str(), Some("skelbench-report"));
    assert_eq!(results["version"].as_u64(), Some(2), "the reports this skelbench writes are version 2");
    match version {
        Some(v) => results["version"] = v.into(),
        None => {
            results.as_object_mut().unwrap().remove("version");
        }
    }
    std::fs::write(&path, serde_json::to_vec_pretty(&results).unwrap()).unwrap();
}

#[test]
fn a_report_of_format_version_1_is_refused_with_one_line_naming_the_version() {
    let (a, _) = reruns();
    let old = scratch("version-1");
    copy_dir(a, &old);
    set_version(&old, Some(1));
    let expect = format!(
        "{}: report format version 1; this skelbench reads version 2 (regenerate the report with skelbench run)",
        old.join("results.json").display()
    );
    // as the old report and as the new one
    for args in [vec!["compare", old.to_str().unwrap(), a.to_str().unwrap()], vec!["compare", a.to_str().unwrap(), old.to_str().unwrap()]] {
        let o = skelbench(&args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}{}", text(&o.stdout));
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(&expect), "{args:?}: {err}");
        assert!(text(&o.stdout).is_empty(), "{args:?}: {}", text(&o.stdout));
    }
    // refused before anything is written
    assert!(!old.join("compare.json").exists() && !a.join("compare.json").exists());
    // and as a baseline of `run`, before the run
    let o = small_run(&scratch("never-v1"), &["--baseline", old.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.lines().any(|l| l.contains(&expect)), "{err}");

    // results.json without a version: the same, saying there is none
    let unversioned = scratch("unversioned");
    copy_dir(a, &unversioned);
    set_version(&unversioned, None);
    let o = skelbench(&["compare", unversioned.to_str().unwrap(), a.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("results.json: no report format version; this skelbench reads version 2"), "{err}");
}

#[test]
fn trend_skips_a_report_of_format_version_1_naming_the_version() {
    let (a, b) = reruns();
    let dir = scratch("trend-v1");
    let (old, new) = (dir.join("old"), dir.join("new"));
    copy_dir(a, &old);
    copy_dir(b, &new);
    set_version(&old, Some(1));
    let expect = format!(
        "skipped {}: {}/results.json: report format version 1; this skelbench reads version 2 (regenerate the report with skelbench run)",
        old.display(),
        old.display()
    );
    let out = scratch("trend-v1-page");
    let o = skelbench(&["trend", dir.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(text(&o.stdout).contains("trend of 1 reports (1 scenes)"), "{}", text(&o.stdout));
    assert_eq!(err.lines().collect::<Vec<_>>(), vec![expect.as_str()], "{err}");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("report format version 1; this skelbench reads version 2"), "the page lists the skipped report");

    // Nothing but a report of version 1: bad input, one line naming the version.
    std::fs::remove_dir_all(&new).unwrap();
    let o = skelbench(&["trend", dir.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("no report folder of format version 2") && err.contains("report format version 1; this skelbench reads version 2"), "{err}");
}

#[test]
fn run_with_a_baseline_compares_and_exits_3_on_a_regression() {
    let (a, _) = reruns();
    // A baseline whose error is smaller than what the code gives: the new run is worse.
    let baseline = scratch("baseline");
    copy_dir(a, &baseline);
    scale(&baseline, "metrics.csv", &ROW, "max_error", 0.5);
    let out = scratch("with-baseline");
    let o = small_run(&out, &["--baseline", baseline.to_str().unwrap(), "--timing-band", "1000"]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{stdout}{}", text(&o.stderr));
    let c = changes(&out);
    assert_eq!(c.len(), 1, "{c:?}");
    assert_eq!(c[0]["metric"].as_str(), Some("max_error"));
    // A baseline that is not a report fails before the run.
    let o = small_run(&scratch("never"), &["--baseline", "/nonexistent-report"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
}

#[test]
fn trend_orders_the_reports_by_start_time_and_charts_every_scene() {
    let (a, b) = reruns();
    let dir = scratch("trend");
    // Folder names in the opposite order of the start times.
    let (older, newer) = (dir.join("b-older"), dir.join("a-newer"));
    copy_dir(a, &older);
    copy_dir(b, &newer);
    for (d, started) in [(&older, "2020-01-01T00:00:00Z"), (&newer, "2030-01-01T00:00:00Z")] {
        let mut run = read_json(&d.join("run.json"));
        run["started"] = Value::String(started.into());
        std::fs::write(d.join("run.json"), serde_json::to_vec_pretty(&run).unwrap()).unwrap();
    }
    std::fs::create_dir_all(dir.join("not-a-report")).unwrap();
    let out = dir.join("page");
    let o = skelbench(&["trend", dir.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("trend of 2 reports (1 scenes)"), "{}", text(&o.stdout));
    assert!(text(&o.stderr).contains("not-a-report"));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let (i, j) = (html.find("b-older").unwrap(), html.find("a-newer").unwrap());
    assert!(i < j, "the older report must come first");
    assert!(html.contains("2020-01-01T00:00:00Z") && html.contains("2030-01-01T00:00:00Z"));
    assert!(html.contains("trend_box.svg"));
    let svg = std::fs::read_to_string(out.join("trend_box.svg")).unwrap();
    for label in ["frame/stiffness", "zero/field", "#1", "#2"] {
        assert!(svg.contains(label), "trend_box.svg lacks {label}");
    }
    assert!(out.join("trend_box.png").is_file());
}

#[test]
fn accuracy_that_moved_with_a_changed_reference_is_not_judged() {
    let (a, _) = reruns();
    // the run records the SHA-256 of every reference it measured against
    let results = read_json(&a.join("results.json"));
    let scene = results["scenes"].as_array().unwrap().iter().find(|s| s["scene"] == "box").unwrap();
    let committed = std::fs::read(repo().join("meshes/box/reference/force_center.json")).unwrap();
    let sha = scene["reference_sha256"]["force_center"].as_str().unwrap_or_else(|| panic!("no reference_sha256 in {scene}"));
    assert_eq!(sha.len(), 64);
    assert_eq!(sha, skelbench_scene_sha(&committed));

    // the same accuracy change as the injected regression, but with box/force_center's
    // reference changed: listed as moved with the reference, exit 0
    let moved = scratch("moved");
    copy_dir(a, &moved);
    assert_eq!(scale(&moved, "metrics.csv", &ROW, "rel_l2", 1.10), 1);
    let text_of = std::fs::read_to_string(moved.join("results.json")).unwrap();
    std::fs::write(moved.join("results.json"), text_of.replacen(sha, &"0".repeat(64), 1)).unwrap();
    let o = skelbench(&["compare", a.to_str().unwrap(), moved.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{stdout}{}", text(&o.stderr));
    assert!(stdout.contains("0 regressions") && stdout.contains("1 accuracy values moved with their reference"), "{stdout}");
    assert!(stdout.contains("box/force_center"), "{stdout}");
    let c = changes(&moved);
    assert_eq!(c.len(), 1, "{c:?}");
    assert_eq!(c[0]["verdict"].as_str(), Some("reference"));
    assert!(std::fs::read_to_string(moved.join("compare.md")).unwrap().contains("Moved with the reference (not judged) (1)"));

    // a change on a load case whose reference did not change is still a regression
    assert_eq!(scale(&moved, "metrics.csv", &[("scene", "box"), ("load", "indent_center"), ("step", "0"), ("method", "frame/stiffness")], "rel_l2", 1.10), 1);
    let o = skelbench(&["compare", a.to_str().unwrap(), moved.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o.stdout));
}

/// SHA-256 of `bytes` in hex, by the scene crate (the same digest the readers use).
fn skelbench_scene_sha(bytes: &[u8]) -> String {
    skelbench_scene::sha256_hex(bytes)
}
