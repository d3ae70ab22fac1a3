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

/// The displacements (m) and forces (N) of every step of a `skelbench-displacements` file.
fn fields_of(v: &Value) -> (Vec<Vec<[f64; 3]>>, Vec<[f64; 3]>) {
    let vec3 = |x: &Value| [0, 1, 2].map(|k| x[k].as_f64().unwrap());
    let steps = v["steps"].as_array().unwrap();
    (steps.iter().map(|s| s["displacement"].as_array().unwrap().iter().map(vec3).collect()).collect(), steps.iter().map(|s| vec3(&s["force"])).collect())
}

/// An NPY file (version 1, `<f8`, C order) of shape `(S, V, 3)`.
fn npy(steps: &[Vec<[f64; 3]>]) -> Vec<u8> {
    let mut h = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {}, 3), }}", steps.len(), steps[0].len());
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend_from_slice(&(h.len() as u16).to_le_bytes());
    b.extend_from_slice(h.as_bytes());
    for u in steps.iter().flatten().flatten() {
        b.extend_from_slice(&u.to_le_bytes());
    }
    b
}

/// A displacement CSV file (`step,vertex,ux,uy,uz`), numbers written to round trip.
fn csv_text(steps: &[Vec<[f64; 3]>]) -> String {
    let mut s = String::from("step,vertex,ux,uy,uz\n");
    for (k, u) in steps.iter().enumerate() {
        for (v, x) in u.iter().enumerate() {
            s.push_str(&format!("{k},{v},{:?},{:?},{:?}\n", x[0], x[1], x[2]));
        }
    }
    s
}

fn forces_text(f: &[[f64; 3]]) -> String {
    let mut s = String::from("step,fx,fy,fz\n");
    for (k, x) in f.iter().enumerate() {
        s.push_str(&format!("{k},{:?},{:?},{:?}\n", x[0], x[1], x[2]));
    }
    s
}

/// The rows of a `--csv` output of `score`: header and records.
fn score_rows(path: &Path) -> (Vec<String>, Vec<csv::StringRecord>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    (r.headers().unwrap().iter().map(str::to_owned).collect(), r.records().map(Result::unwrap).collect())
}

/// Every cell of two `score --csv` outputs equal, numbers to `tol`; returns the largest
/// difference met.
fn assert_same_rows(what: &str, a: &(Vec<String>, Vec<csv::StringRecord>), b: &(Vec<String>, Vec<csv::StringRecord>), tol: f64) -> f64 {
    assert_eq!(a.0, b.0, "{what}: header");
    assert_eq!(a.1.len(), b.1.len(), "{what}: rows");
    let mut worst = 0.0f64;
    for (ra, rb) in a.1.iter().zip(&b.1) {
        for (k, (x, y)) in ra.iter().zip(rb.iter()).enumerate() {
            match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(x), Ok(y)) => {
                    let d = (x - y).abs();
                    worst = worst.max(d);
                    assert!(d <= tol, "{what}: column {}: {x} vs {y} (|diff| {d:e} > {tol:e})", a.0[k]);
                }
                _ => assert_eq!(x, y, "{what}: column {}", a.0[k]),
            }
        }
    }
    worst
}

/// The same numbers as JSON, VTU (one step), PVD, NPY and CSV, with a forces CSV for the formats
/// without forces, score the same to 1e-12 on every metric of every step; `--all` scores every
/// load case of the scene at once as one call per load case does; 0.9 x the reference scores
/// 10.000 % field error.
#[test]
fn every_format_scores_as_the_json_of_the_same_numbers() {
    let root = box_root("formats");
    let out = root.join("deform");
    let method = "halfspace/hertz";
    let tol = 1e-12;
    let mut worst = 0.0f64;
    let all = root.join("all");
    std::fs::create_dir_all(&all).unwrap();
    for load in ["force_edge", "indent_edge"] {
        let o = skelbench(&["deform", "box", "--load", load, "--method", method, "--out", out.to_str().unwrap()], &root);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
        let stem = format!("box-{load}-halfspace-hertz");
        let json = out.join(format!("{stem}.json"));
        let v: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        let (fields, forces) = fields_of(&v);
        let dir = root.join(load);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("u.npy"), npy(&fields)).unwrap();
        std::fs::write(dir.join("u.csv"), csv_text(&fields)).unwrap();
        std::fs::write(dir.join("f.csv"), forces_text(&forces)).unwrap();
        let score = |file: &Path, extra: &[&str]| {
            let csv_out = root.join("out.csv");
            let mut args = vec!["score", "box", "--load", load, file.to_str().unwrap(), "--csv", csv_out.to_str().unwrap()];
            args.extend(extra);
            let o = skelbench(&args, &root);
            assert_eq!(o.status.code(), Some(0), "{}: {}", file.display(), text(&o.stderr));
            score_rows(&csv_out)
        };
        let base = score(&json, &[]);
        let f = dir.join("f.csv");
        let with_forces = ["--forces", f.to_str().unwrap(), "--method", method];
        let mut files = vec![out.join(format!("{stem}.pvd")), dir.join("u.npy"), dir.join("u.csv")];
        if fields.len() == 1 {
            files.push(out.join(format!("{stem}-step0.vtu")));
        }
        for file in &files {
            let d = assert_same_rows(&format!("{load} {}", file.display()), &base, &score(file, &with_forces), tol);
            println!("{load}: {} scores as the JSON (largest difference {d:e}, bound {tol:e})", file.file_name().unwrap().to_string_lossy());
            worst = worst.max(d);
        }
        // Without forces the force and stiffness metrics are absent, the field's the same.
        let (h, rows) = score(&dir.join("u.npy"), &["--method", method]);
        let fe = h.iter().position(|c| c == "force_error").unwrap();
        let rl = h.iter().position(|c| c == "rel_l2").unwrap();
        assert!(rows.iter().all(|r| r[fe].is_empty()), "{load}: force_error without forces: {rows:?}");
        assert_eq!(rows.iter().map(|r| r[rl].to_owned()).collect::<Vec<_>>(), base.1.iter().map(|r| r[rl].to_owned()).collect::<Vec<_>>());
        // The --all folder: NPY answers with their forces beside.
        std::fs::copy(dir.join("u.npy"), all.join(format!("{load}.npy"))).unwrap();
        std::fs::copy(dir.join("f.csv"), all.join(format!("{load}.forces.csv"))).unwrap();
        // 0.9 x the reference as JSON scores 10 % on the field at every step.
        let reference: Value = serde_json::from_slice(&std::fs::read(root.join(format!("meshes/box/reference/{load}.json"))).unwrap()).unwrap();
        let mut scaled = v.clone();
        for (k, st) in reference["steps"].as_array().unwrap().iter().enumerate() {
            let u: Vec<Value> = st["displacement"].as_array().unwrap().iter().map(|x| json!([0, 1, 2].map(|c| 0.9 * x[c].as_f64().unwrap()))).collect();
            scaled["steps"][k]["displacement"] = json!(u);
        }
        let p = write(&root, "scaled.json", &scaled);
        let (h, rows) = score(&p, &[]);
        let rl = h.iter().position(|c| c == "rel_l2").unwrap();
        for r in &rows {
            let x: f64 = r[rl].parse().unwrap();
            println!("{load}: 0.9 x reference: rel_l2 {:.3} % (expected 10.000 %)", 100.0 * x);
            assert!((x - 0.1).abs() < 1e-12, "{load}: 0.9 x reference scores {x}");
        }
    }
    // --all: every load case found in the folder, each as one call scores it.
    let csv_out = root.join("all.csv");
    let o = skelbench(&["score", "box", "--all", all.to_str().unwrap(), "--method", method, "--csv", csv_out.to_str().unwrap()], &root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    println!("{stdout}");
    assert!(stdout.contains("force_center: no") && stdout.contains("not scored"), "{stdout}");
    assert!(stdout.contains("mean over the scene"), "{stdout}");
    let (h, rows) = score_rows(&csv_out);
    let load_col = h.iter().position(|c| c == "load").unwrap();
    let mut one_by_one = (h.clone(), Vec::new());
    for load in ["force_edge", "indent_edge"] {
        let c = root.join("one.csv");
        let npy_file = all.join(format!("{load}.npy"));
        let f = all.join(format!("{load}.forces.csv"));
        let o = skelbench(&["score", "box", "--load", load, npy_file.to_str().unwrap(), "--forces", f.to_str().unwrap(), "--method", method, "--csv", c.to_str().unwrap()], &root);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
        one_by_one.1.extend(score_rows(&c).1);
    }
    let d = assert_same_rows("--all", &(h, rows.clone()), &one_by_one, tol);
    println!("--all: {} rows of {:?} as one call per load case (largest difference {d:e})", rows.len(), rows.iter().map(|r| r[load_col].to_owned()).collect::<std::collections::BTreeSet<_>>());
    println!("largest difference over the formats: {worst:e} (bound {tol:e})");
    let _ = std::fs::remove_dir_all(&root);
}

/// A file of a format `score` does not read, a field of the wrong vertex count, a VTU whose
/// points are not the render mesh's, a PVD with a missing step, a forces file of the wrong step
/// count, and forces given with JSON are refused in one line naming the file, exit 2.
#[test]
fn files_of_the_new_formats_are_refused_in_one_line_naming_the_file() {
    let root = box_root("badformats");
    let out = root.join("deform");
    let o = skelbench(&["deform", "box", "--load", "force_edge", "--method", "halfspace/hertz", "--out", out.to_str().unwrap()], &root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let json = out.join("box-force_edge-halfspace-hertz.json");
    let vtu = out.join("box-force_edge-halfspace-hertz-step0.vtu");
    let v: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let (fields, forces) = fields_of(&v);
    let n = fields[0].len();
    let short: Vec<Vec<[f64; 3]>> = vec![fields[0][..n - 1].to_vec()];
    std::fs::write(root.join("short.npy"), npy(&short)).unwrap();
    std::fs::write(root.join("short.csv"), csv_text(&short)).unwrap();
    std::fs::write(root.join("u.txt"), csv_text(&fields)).unwrap();
    std::fs::write(root.join("two.csv"), forces_text(&[forces[0], forces[0]])).unwrap();
    // A VTU whose points are moved by 1 mm: the field is not on the render mesh.
    let grid = skelbench_report::vtu::read_vtu(&std::fs::read_to_string(&vtu).unwrap()).unwrap();
    let mut moved = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    moved.push_str(&format!("<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"0\">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n"));
    for p in &grid.points {
        moved.push_str(&format!("{:?} {:?} {:?}\n", p[0] + 1e-3, p[1], p[2]));
    }
    moved.push_str("</DataArray>\n</Points>\n<PointData>\n<DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for u in &fields[0] {
        moved.push_str(&format!("{:?} {:?} {:?}\n", u[0], u[1], u[2]));
    }
    moved.push_str("</DataArray>\n</PointData>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\"></DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\"></DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\"></DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    std::fs::write(root.join("moved.vtu"), &moved).unwrap();
    // The same file on the right points scores (the hand-written ASCII layout is read).
    let right: String = {
        let mut s = moved.clone();
        for p in &grid.points {
            s = s.replacen(&format!("{:?} {:?} {:?}\n", p[0] + 1e-3, p[1], p[2]), &format!("{:?} {:?} {:?}\n", p[0], p[1], p[2]), 1);
        }
        s
    };
    std::fs::write(root.join("ascii.vtu"), &right).unwrap();
    let o = skelbench(&["score", "box", "--load", "force_edge", root.join("ascii.vtu").to_str().unwrap()], &root);
    assert_eq!(o.status.code(), Some(0), "an ASCII VTU on the render mesh: {}", text(&o.stderr));
    // A PVD listing a step that is not there.
    std::fs::write(root.join("gap.pvd"), "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n<DataSet timestep=\"0\" file=\"none.vtu\"/>\n</Collection>\n</VTKFile>\n").unwrap();
    let f = root.join("two.csv");
    let cases: Vec<(&str, String, Vec<&str>, &str)> = vec![
        ("a .txt file", root.join("u.txt").display().to_string(), vec![], "extension"),
        ("an NPY of too few vertices", root.join("short.npy").display().to_string(), vec![], "vertices"),
        ("a CSV of too few vertices", root.join("short.csv").display().to_string(), vec![], "rows"),
        ("a VTU off the render mesh", root.join("moved.vtu").display().to_string(), vec![], "render mesh"),
        ("a PVD of a missing VTU", root.join("gap.pvd").display().to_string(), vec![], "none.vtu"),
        ("forces of the wrong step count", vtu.display().to_string(), vec!["--forces", f.to_str().unwrap()], "two.csv"),
        ("forces with JSON", json.display().to_string(), vec!["--forces", f.to_str().unwrap()], "JSON"),
    ];
    let mut failures = Vec::new();
    for (what, file, extra, needle) in &cases {
        let mut args = vec!["score", "box", "--load", "force_edge", file.as_str()];
        args.extend(extra.iter().copied());
        let o = skelbench(&args, &root);
        let err = text(&o.stderr);
        println!("{what}: exit {:?}: {}", o.status.code(), err.trim());
        if o.status.code() != Some(2) || err.lines().count() != 1 || !err.contains(needle) || err.contains("panicked") {
            failures.push(format!("{what}: exit {:?}, expected 2 and one line with {needle:?}: {err}", o.status.code()));
        }
    }
    assert!(failures.is_empty(), "{} of {} refusals wrong:\n{}", failures.len(), cases.len(), failures.join("\n"));
    let _ = std::fs::remove_dir_all(&root);
}
