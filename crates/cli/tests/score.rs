//! `skelbench score` on the `skelbench-displacements` format (version 2, `reports/README.md`,
//! "Scoring your own displacements"): a file `deform` wrote is scored, every bad file is
//! refused in one stderr line naming the file and the field, exit 2, and a missing or stale
//! reference or render mesh exits 1, as `run` does.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use serde_json::{json, Value};

mod common;
use common::repo;


fn skelbench(args: &[&str], root: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skelbench")).args(args).arg("--root").arg(root).current_dir(root).stdin(Stdio::null()).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skelbench-score-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A temporary repository holding the suite's `box` scene, its render mesh and references.
fn box_root(tag: &str) -> PathBuf {
    let root = scratch(tag);
    let repo = repo();
    std::fs::create_dir_all(root.join("meshes/scenes")).unwrap();
    std::fs::create_dir_all(root.join("meshes/box/reference")).unwrap();
    std::fs::copy(repo.join("meshes/scenes/box.toml"), root.join("meshes/scenes/box.toml")).unwrap();
    std::fs::copy(repo.join("meshes/box/render_mesh.json"), root.join("meshes/box/render_mesh.json")).unwrap();
    for load in ["force_center", "force_edge", "indent_center", "indent_edge"] {
        let f = format!("meshes/box/reference/{load}.json");
        std::fs::copy(repo.join(&f), root.join(&f)).unwrap();
    }
    root
}

/// The displacement file `deform` writes for `zero` on `load` of `box`.
fn deformed(root: &Path, load: &str) -> Value {
    let out = root.join("deform");
    let o = skelbench(&["deform", "box", "--load", load, "--method", "zero", "--out", out.to_str().unwrap()], root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    serde_json::from_slice(&std::fs::read(out.join(format!("box-{load}-zero-field.json"))).unwrap()).unwrap()
}

fn write(root: &Path, name: &str, v: &Value) -> PathBuf {
    let p = root.join(name);
    std::fs::write(&p, serde_json::to_vec(v).unwrap()).unwrap();
    p
}

/// The one stderr line of a refused command, checked to be the only one.
fn one_line(out: &Output) -> String {
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 1, "expected one stderr line: {err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn a_file_deform_wrote_is_scored_and_zero_scores_one() {
    let root = box_root("ok");
    let d = deformed(&root, "indent_edge");
    assert_eq!((d["format"].as_str(), d["version"].as_u64()), (Some("skelbench-displacements"), Some(2)));
    let file = write(&root, "zero.json", &d);
    let csv_path = root.join("zero.csv");
    let o = skelbench(&["score", "box", "--load", "indent_edge", file.to_str().unwrap(), "--csv", csv_path.to_str().unwrap()], &root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    println!("{}", text(&o.stdout));
    let mut r = csv::Reader::from_path(&csv_path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 3);
    // Predicting no motion scores exactly 1 on these (reports/README.md, "Metrics").
    for name in ["rel_l2", "dent_rel_l2", "max_error", "contact_error", "force_error", "stiffness_error"] {
        let k = header.iter().position(|h| h == name).unwrap();
        for row in &rows {
            assert_eq!(row[k].parse::<f64>().unwrap(), 1.0, "{name}: {row:?}");
        }
    }
    let json_path = root.join("zero-score.json");
    let o = skelbench(&["score", "box", "--load", "indent_edge", file.to_str().unwrap(), "--json", json_path.to_str().unwrap()], &root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let s: Value = serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
    assert_eq!(s["summary"]["rel_l2_mean"].as_f64(), Some(1.0));
    assert_eq!(s["load"]["steps"].as_array().unwrap().len(), 3);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn every_bad_file_is_refused_in_one_line_naming_the_field_with_exit_2() {
    let root = box_root("bad");
    let indent = deformed(&root, "indent_edge");
    let force = deformed(&root, "force_edge");
    let edit = |base: &Value, f: &dyn Fn(&mut Value)| {
        let mut v = base.clone();
        f(&mut v);
        v
    };
    // (what, --load, file, text the line must hold)
    let cases: Vec<(&str, &str, Value, &str)> = vec![
        ("another format", "indent_edge", edit(&indent, &|v| v["format"] = json!("skelbench-reference")), "format"),
        ("version 1", "indent_edge", edit(&indent, &|v| v["version"] = json!(1)), "version = 1"),
        ("a version as text", "indent_edge", edit(&indent, &|v| v["version"] = json!("2")), "version"),
        ("another scene", "indent_edge", edit(&indent, &|v| v["scene"] = json!("one_round_hole")), "scene = \"one_round_hole\""),
        ("another render mesh", "indent_edge", edit(&indent, &|v| v["render_mesh_sha256"] = json!("00")), "render_mesh_sha256"),
        ("no render mesh hash", "indent_edge", edit(&indent, &|v| { v.as_object_mut().unwrap().remove("render_mesh_sha256"); }), "render_mesh_sha256"),
        ("another load in the file", "indent_center", indent.clone(), "load = \"indent_edge\""),
        ("too few steps", "indent_edge", edit(&indent, &|v| { v["steps"].as_array_mut().unwrap().pop(); }), "steps: 2 steps"),
        ("too many steps", "indent_edge", edit(&indent, &|v| { let s = v["steps"][0].clone(); v["steps"].as_array_mut().unwrap().push(s); }), "steps: 4 steps"),
        ("steps out of order", "indent_edge", edit(&indent, &|v| v["steps"].as_array_mut().unwrap().swap(0, 1)), "steps[0].step = 1"),
        ("another depth", "indent_edge", edit(&indent, &|v| v["steps"][1]["depth"] = json!(0.0006)), "steps[1].depth = 0.0006"),
        ("no depth", "indent_edge", edit(&indent, &|v| v["steps"][0]["depth"] = Value::Null), "steps[0].depth: missing"),
        ("an applied force on an indent step", "indent_edge", edit(&indent, &|v| v["steps"][0]["applied_force"] = json!([0.0, 0.0, -2.0])), "steps[0].applied_force"),
        ("another applied force", "force_edge", edit(&force, &|v| v["steps"][0]["applied_force"] = json!([0.0, 0.0, -3.0])), "steps[0].applied_force = [0, 0, -3]"),
        ("no applied force", "force_edge", edit(&force, &|v| v["steps"][0]["applied_force"] = Value::Null), "steps[0].applied_force: missing"),
        ("a depth on a force step", "force_edge", edit(&force, &|v| v["steps"][0]["depth"] = json!(0.001)), "steps[0].depth"),
        ("a vertex missing", "indent_edge", edit(&indent, &|v| { v["steps"][2]["displacement"].as_array_mut().unwrap().pop(); }), "steps[2].displacement: 1964 vectors"),
        ("a vertex too many", "indent_edge", edit(&indent, &|v| v["steps"][0]["displacement"].as_array_mut().unwrap().push(json!([0.0, 0.0, 0.0]))), "steps[0].displacement: 1966 vectors"),
        ("a vector of two components", "indent_edge", edit(&indent, &|v| v["steps"][0]["displacement"][5] = json!([0.0, 0.0])), "steps[0].displacement[5]"),
        ("a component as text", "indent_edge", edit(&indent, &|v| v["steps"][0]["displacement"][5][1] = json!("0")), "steps[0].displacement[5][1]"),
        ("a force of two components", "indent_edge", edit(&indent, &|v| v["steps"][1]["force"] = json!([0.0, 1.0])), "steps[1].force"),
        ("no force", "indent_edge", edit(&indent, &|v| { v["steps"][1].as_object_mut().unwrap().remove("force"); }), "steps[1]"),
        ("no steps", "indent_edge", edit(&indent, &|v| { v.as_object_mut().unwrap().remove("steps"); }), "steps"),
        ("an empty method label", "indent_edge", edit(&indent, &|v| v["method"] = json!("")), "method"),
    ];
    let mut failures = Vec::new();
    for (what, load, v, needle) in &cases {
        let file = write(&root, "bad.json", v);
        let o = skelbench(&["score", "box", "--load", load, file.to_str().unwrap()], &root);
        let err = text(&o.stderr);
        println!("{what}: exit {:?}: {}", o.status.code(), err.trim());
        if o.status.code() != Some(2) || err.lines().count() != 1 || !err.contains(needle) || !err.contains("bad.json") {
            failures.push(format!("{what}: exit {:?}, expected 2 and one line with {needle:?} and the file: {err}", o.status.code()));
        }
    }
    // Non-finite values cannot be written as JSON numbers; an overflowing one is refused.
    let file = root.join("bad.json");
    let body = serde_json::to_string(&indent).unwrap();
    let first = indent["steps"][0]["displacement"][0].to_string();
    std::fs::write(&file, body.replacen(&first, "[1e999,0.0,0.0]", 1)).unwrap();
    let o = skelbench(&["score", "box", "--load", "indent_edge", file.to_str().unwrap()], &root);
    let err = one_line(&o);
    println!("an overflowing number: exit {:?}: {}", o.status.code(), err.trim());
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("steps[0].displacement[0]"), "{err}");
    // Not JSON, and no file.
    std::fs::write(&file, "{\"format\": ").unwrap();
    let o = skelbench(&["score", "box", "--load", "indent_edge", file.to_str().unwrap()], &root);
    assert_eq!((o.status.code(), one_line(&o).contains("bad.json")), (Some(2), true));
    let o = skelbench(&["score", "box", "--load", "indent_edge", root.join("none.json").to_str().unwrap()], &root);
    assert_eq!((o.status.code(), one_line(&o).contains("none.json")), (Some(2), true));
    // An unknown load case.
    let o = skelbench(&["score", "box", "--load", "nope", root.join("none.json").to_str().unwrap()], &root);
    let err = one_line(&o);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("--load nope") && err.contains("indent_edge"), "{err}");
    assert!(failures.is_empty(), "{} of {} refusals wrong:\n{}", failures.len(), cases.len(), failures.join("\n"));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_missing_or_stale_input_exits_1_naming_the_command() {
    let root = box_root("stale");
    let d = deformed(&root, "indent_edge");
    let file = write(&root, "zero.json", &d);
    let reference = root.join("meshes/box/reference/indent_edge.json");
    let kept = std::fs::read(&reference).unwrap();
    std::fs::remove_file(&reference).unwrap();
    let o = skelbench(&["score", "box", "--load", "indent_edge", file.to_str().unwrap()], &root);
    let err = one_line(&o);
    println!("missing: exit {:?}: {}", o.status.code(), err.trim());
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("python -m fem_reference run"), "{err}");
    std::fs::write(&reference, kept).unwrap();
    // A material change makes the reference (or, with whole-file hashes, the render mesh) stale.
    let scene = root.join("meshes/scenes/box.toml");
    let toml = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, toml.replace("young = 3.0e6", "young = 3.1e6")).unwrap();
    let o = skelbench(&["score", "box", "--load", "indent_edge", file.to_str().unwrap()], &root);
    let err = one_line(&o);
    println!("stale: exit {:?}: {}", o.status.code(), err.trim());
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("stale"), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}

/// A run's own per-vertex output (`vertices/SCENE/LOAD/FAMILY-CONFIG.json`) is a
/// `skelbench-displacements` file of the version `score` reads, and scores as in the run: the
/// same field error at every step, bit for bit.
#[test]
fn a_runs_vertices_file_is_scored_as_in_the_run() {
    let root = box_root("run");
    let report = root.join("report");
    let methods = ["zero/field", "frame/paper"];
    let mut args = vec!["run", "--scene", "box", "--updates", "1000", "--warmup", "0", "--no-charts", "--vertices", "--quiet", "--out", report.to_str().unwrap()];
    for m in &methods {
        args.extend(["--method", m]);
    }
    let o = skelbench(&args, &root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let results: Value = serde_json::from_slice(&std::fs::read(report.join("results.json")).unwrap()).unwrap();
    let mut scored = 0;
    for m in results["scenes"][0]["methods"].as_array().unwrap() {
        for lr in m["loads"].as_array().unwrap() {
            let file = report.join(lr["vertices_file"].as_str().unwrap());
            let v: Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
            assert_eq!((v["format"].as_str(), v["version"].as_u64()), (Some("skelbench-displacements"), Some(2)));
            let load = lr["load"].as_str().unwrap();
            let json_path = root.join("scored.json");
            let o = skelbench(&["score", "box", "--load", load, file.to_str().unwrap(), "--json", json_path.to_str().unwrap()], &root);
            assert_eq!(o.status.code(), Some(0), "{}: {}", file.display(), text(&o.stderr));
            let s: Value = serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
            assert_eq!(s["method"], m["label"]);
            let (ran, again) = (lr["steps"].as_array().unwrap(), s["load"]["steps"].as_array().unwrap());
            assert_eq!(ran.len(), again.len(), "{}", file.display());
            for (a, b) in ran.iter().zip(again) {
                for key in ["field", "anchor_error", "force_error", "stiffness_error", "uninformative"] {
                    assert_eq!(a[key], b[key], "{} step {}: {key}", file.display(), a["step"]);
                }
                scored += 1;
            }
        }
    }
    println!("{scored} steps of a run's vertices files scored as in the run");
    assert_eq!(scored, methods.len() * (1 + 1 + 3 + 3));
    let _ = std::fs::remove_dir_all(&root);
}

/// A version-1 file (the per-vertex output of older runs) is refused in one line naming the
/// file, its version and the fix.
#[test]
fn a_version_1_file_is_refused_naming_the_fix() {
    let root = box_root("v1");
    let mut v = deformed(&root, "indent_edge");
    v["version"] = json!(1);
    let file = write(&root, "old.json", &v);
    let o = skelbench(&["score", "box", "--load", "indent_edge", file.to_str().unwrap()], &root);
    let err = one_line(&o);
    println!("{}", err.trim());
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("old.json") && err.contains("version = 1") && err.contains("rerun"), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}
