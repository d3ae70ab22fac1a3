//! `skelbench run` and `skelbench deform` give the same field, bit for bit, for every method
//! family of the registry: both compute a load case's static answers from the method's rest
//! state (`Method::reset` before each load case of the run), so a time-stepped method's answer
//! on a load case does not depend on the load cases the run took before it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use serde_json::Value;

mod common;
use common::test_root;

/// One cheap configuration of every family of the registry, on `box`.
const CONFIGURATIONS: [&str; 7] =
    ["frame/paper", "frame-cal/corrected", "zero/field", "halfspace/hertz", "green/p1-h10mm", "mass-spring/h10mm-ie", "subtract/p2-h10mm-g5mm"];

const LOADS: [&str; 4] = ["force_center", "force_edge", "indent_center", "indent_edge"];

fn skelbench(args: &[&str]) -> Output {
    let root = test_root();
    Command::new(env!("CARGO_BIN_EXE_skelbench")).args(args).arg("--root").arg(&root).current_dir(&root).stdin(Stdio::null()).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skelbench-run-deform-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn read(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

/// Every step's `(step, force, displacement)` of a displacement file, as the JSON numbers.
fn fields(v: &Value) -> Vec<(Value, Value, Value)> {
    v["steps"].as_array().unwrap().iter().map(|s| (s["step"].clone(), s["force"].clone(), s["displacement"].clone())).collect()
}

/// `run` of `label` on `box`, then `deform` of `label` on every load case: the same steps,
/// forces and displacements.
fn run_and_deform_agree(label: &str) {
    let (family, config) = label.split_once('/').unwrap();
    let dir = scratch(&label.replace('/', "-"));
    let report = dir.join("report");
    let o = skelbench(&["run", "--scene", "box", "--method", label, "--updates", "1000", "--warmup", "0", "--no-charts", "--vertices", "--quiet", "--out", report.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "run {label}: {}", text(&o.stderr));
    let mut compared = 0;
    for load in LOADS {
        let out = dir.join("deform");
        let o = skelbench(&["deform", "box", "--load", load, "--method", label, "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "deform {label} {load}: {}", text(&o.stderr));
        let ran = read(&report.join(format!("vertices/box/{load}/{family}-{config}.json")));
        let deformed = read(&out.join(format!("box-{load}-{family}-{config}.json")));
        assert_eq!((ran["format"].as_str(), ran["version"].as_u64()), (Some("skelbench-displacements"), Some(2)));
        let (a, b) = (fields(&ran), fields(&deformed));
        assert_eq!(a.len(), b.len(), "{label} {load}: steps");
        for ((sa, fa, ua), (sb, fb, ub)) in a.iter().zip(&b) {
            assert_eq!(sa, sb, "{label} {load}: step");
            // serde_json writes the shortest representation that reads back to the same
            // double: equal JSON numbers are equal bits.
            assert!(fa == fb && ua == ub, "{label} {load} step {sa}: run and deform give different fields");
            compared += 1;
        }
    }
    println!("{label}: {compared} steps equal bit for bit");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_family_of_the_registry_is_covered() {
    let families: Vec<String> = skelbench_builtins::registry().families();
    for f in &families {
        assert!(CONFIGURATIONS.iter().any(|c| c.split('/').next() == Some(f.as_str())), "family {f}: no configuration in CONFIGURATIONS");
    }
    let registry = skelbench_builtins::registry();
    for c in CONFIGURATIONS {
        let (family, config) = c.split_once('/').unwrap();
        let factory = registry.factory(family).unwrap_or_else(|| panic!("{c}: no such family"));
        assert!(factory.configurations().iter().any(|x| x == config), "{c}: no such configuration");
    }
}

#[test]
fn frame_run_and_deform_agree() {
    run_and_deform_agree(CONFIGURATIONS[0]);
}

#[test]
fn frame_cal_run_and_deform_agree() {
    run_and_deform_agree(CONFIGURATIONS[1]);
}

#[test]
fn zero_run_and_deform_agree() {
    run_and_deform_agree(CONFIGURATIONS[2]);
}

#[test]
fn halfspace_run_and_deform_agree() {
    run_and_deform_agree(CONFIGURATIONS[3]);
}

#[test]
fn green_run_and_deform_agree() {
    run_and_deform_agree(CONFIGURATIONS[4]);
}

/// The time-stepped family: without `Method::reset` before each load case the run carried the
/// state of one load case into the next and the fields differed by up to 7e-7 of the peak.
#[test]
fn mass_spring_run_and_deform_agree() {
    run_and_deform_agree(CONFIGURATIONS[5]);
}

#[test]
fn subtract_run_and_deform_agree() {
    run_and_deform_agree(CONFIGURATIONS[6]);
}
