//! `skelbench sweep` on the committed sweeps (real runs against their references): every point
//! and method is in points.csv, a point is failed exactly when it has a cause, every vertex RMS
//! error above the declared threshold is a failure, the curves and maps are drawn; a bad
//! manifest is bad input naming its field; a sweep without its references exits 1 with the
//! command that makes them and records the points as failed, not dropped.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::repo;


fn skelbench(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skelbench")).args(args).current_dir(cwd).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skelbench-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `points.csv` as header-keyed rows.
fn rows(dir: &Path, file: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(dir.join(file)).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    r.records().map(|rec| header.iter().cloned().zip(rec.unwrap().iter().map(str::to_owned)).collect()).collect()
}

fn check_consistent(out: &Path, threshold: f64, points: usize, methods: usize) -> usize {
    let pts = rows(out, "points.csv");
    assert_eq!(pts.len(), points * methods, "one row per point and method");
    let mut failed = 0;
    for r in &pts {
        let is_failed = r["failed"] == "true";
        assert_eq!(is_failed, !r["cause"].is_empty(), "failed exactly when a cause is given: {r:?}");
        if let Ok(rms) = r["rel_l2"].parse::<f64>() {
            if rms > threshold {
                assert!(is_failed, "relative L2 {rms} above the threshold {threshold} must be a failure: {r:?}");
                assert!(r["cause"].contains("declared threshold") || r["cause"].contains("inverted"), "{r:?}");
            }
        }
        failed += is_failed as usize;
    }
    assert_eq!(rows(out, "failures.csv").len(), failed, "failures.csv lists every failed point");
    failed
}

#[test]
fn poisson_sweep_records_every_point_and_its_failures() {
    let out = scratch("poisson");
    let root = repo();
    let args = [
        "sweep", "poisson", "--root", root.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet",
        "--method", "zero", "--method", "frame/corrected", "--method", "green/p1-h10mm", "--fail-above", "0.1",
    ];
    let o = skelbench(&args, &root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(stdout.contains("failure threshold: relative L2 field error above 10%"), "{stdout}");
    let failed = check_consistent(&out, 0.1, 7, 3);
    println!("poisson sweep, threshold 10 %: {failed} of 21 (point, method) pairs failed");
    for stem in ["poisson_curves"] {
        for ext in ["svg", "png"] {
            assert!(out.join("charts").join(format!("{stem}.{ext}")).is_file(), "{stem}.{ext}");
        }
    }
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("relative L2 field error above 10%"), "the threshold is stated");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("sweeps.json")).unwrap()).unwrap();
    assert_eq!(json["format"], "skelbench-sweep-report");
    assert_eq!(json["sweeps"][0]["points"].as_array().unwrap().len(), 7);
    // The reference's own estimated error is carried with every point, and is small.
    for p in json["sweeps"][0]["points"].as_array().unwrap() {
        let e = p["reference_error"].as_f64().expect("an estimate");
        assert!(e > 0.0 && e < 0.02, "reference estimate {e}");
    }
}

#[test]
fn contact_grid_sweep_draws_maps() {
    let out = scratch("grid");
    let root = repo();
    let args = [
        "sweep", "contact_grid", "--root", root.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet",
        "--method", "zero", "--method", "frame/paper",
    ];
    let o = skelbench(&args, &root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    check_consistent(&out, 1.0, 14, 2);
    for stem in ["contact_grid_map_field", "contact_grid_map_force"] {
        assert!(out.join("charts").join(format!("{stem}.png")).is_file(), "{stem}");
    }
    // zero/field never fails its build or updates: its only failures can be the threshold.
    for r in rows(&out, "points.csv").iter().filter(|r| r["method"] == "zero/field") {
        assert!(r["rel_l2"].parse::<f64>().is_ok(), "{r:?}");
    }
}

/// A root with `meshes/scenes` (empty) and one sweep folder.
fn fake_root(name: &str, manifest: &str, scenes: &[(&str, &str)]) -> PathBuf {
    let root = scratch(name);
    std::fs::create_dir_all(root.join("meshes/scenes")).unwrap();
    let dir = root.join("sweeps/s/meshes/scenes");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(root.join("sweeps/s/sweep.toml"), manifest).unwrap();
    for (n, t) in scenes {
        std::fs::write(dir.join(format!("{n}.toml")), t).unwrap();
    }
    root
}

const HEAD: &str = "format = \"skelbench-sweep\"\nversion = 1\nname = \"s\"\ntitle = \"S\"\nparameter = \"nu\"\nkind = \"curve\"\n";

#[test]
fn a_bad_manifest_is_bad_input_naming_the_field() {
    let root = fake_root("bad", &format!("{HEAD}[[points]]\nscene = \"a\"\nload = \"indent\"\nstep = 0\nvalue = inf\n"), &[]);
    let o = skelbench(&["sweep", "--root", root.to_str().unwrap(), "--quiet"], &root);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(err.contains("sweep.toml: points[0].value: inf: must be finite"), "{err}");
    assert!(o.stdout.is_empty(), "nothing on stdout");
}

#[test]
fn a_sweep_without_references_exits_1_and_records_failed_points() {
    let scene = std::fs::read_to_string(repo().join("sweeps/poisson/meshes/scenes/nu_0p300.toml")).unwrap();
    let root = fake_root("missing", &format!("{HEAD}[[points]]\nscene = \"nu_0p300\"\nload = \"indent\"\nstep = 1\nvalue = 0.3\n"), &[("nu_0p300", &scene)]);
    let out = root.join("report");
    let o = skelbench(&["sweep", "--root", root.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--method", "zero"], &root);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.contains("python -m fem_reference.sweeps references s"), "{err}");
    let pts = rows(&out, "points.csv");
    assert_eq!(pts.len(), 1);
    assert_eq!(pts[0]["failed"], "true");
    assert!(pts[0]["cause"].contains("reference"), "{:?}", pts[0]);
}

/// Only `--example` writes the committed sweep report, and only for every sweep with the
/// default methods; a partial sweep with it is refused before anything runs.
#[test]
fn example_is_refused_for_a_partial_sweep() {
    let scene = std::fs::read_to_string(repo().join("sweeps/poisson/meshes/scenes/nu_0p300.toml")).unwrap();
    let root = fake_root("example", &format!("{HEAD}[[points]]\nscene = \"nu_0p300\"\nload = \"indent\"\nstep = 1\nvalue = 0.3\n"), &[("nu_0p300", &scene)]);
    for args in [vec!["sweep", "s", "--example"], vec!["sweep", "--example", "--method", "zero"]] {
        let mut a = args.clone();
        a.extend(["--root", root.to_str().unwrap(), "--quiet"]);
        let o = skelbench(&a, &root);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o.stderr));
        assert!(text(&o.stderr).contains("--example regenerates the committed sweep report"), "{}", text(&o.stderr));
        assert!(!root.join("reports").exists(), "nothing written");
    }
}
