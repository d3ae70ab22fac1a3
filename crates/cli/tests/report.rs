//! `skelbench run` end to end on one committed scene into a temporary folder, and a metric of
//! its report recomputed independently from the written per-vertex outputs and the reference
//! file (read here with serde_json alone, not through the bench crate).

use std::path::Path;
use std::process::Command;

use serde_json::Value;

mod common;
use common::test_root as repo;


fn read_json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[test]
fn run_writes_the_report_and_its_field_errors_are_recomputed_from_the_outputs() {
    let root = repo();
    let out = std::env::temp_dir().join(format!("skelbench-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_skelbench"))
        .args(["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "frame/stiffness", "--method", "frame-cal/stiffness", "--method", "zero"])
        .args(["--updates", "1000", "--warmup", "50", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&status.stderr);
    assert_eq!(status.status.code(), Some(0), "{stderr}");
    for f in ["index.html", "summary.md", "results.json", "run.json", "metrics.csv", "cost.csv", "anchors.csv", "failures.csv", "calibration.csv", "no_model.csv", "verdict.csv"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for stem in ["pareto_field_pooled", "pareto_force_pooled", "pareto_field_box", "pareto_force_box", "force_box", "map_box"] {
        assert!(out.join(format!("charts/{stem}.svg")).is_file() && out.join(format!("charts/{stem}.png")).is_file(), "{stem}");
        assert!(html.contains(&format!("charts/{stem}.")), "index.html lacks {stem}");
    }
    let run = read_json(&out.join("run.json"));
    assert!(run["command"].as_str().unwrap().contains("--scene box"));
    assert!(run["machine"]["cores"].as_u64().unwrap() >= 1);

    // A second implementation of the area weights, from the render mesh file.
    let mesh = read_json(&root.join("meshes/box/render_mesh.json"));
    let vertices: Vec<[f64; 3]> = mesh["vertices"].as_array().unwrap().iter().map(vec3).collect();
    let mut area = vec![0.0; vertices.len()];
    for t in mesh["triangles"].as_array().unwrap() {
        let i: Vec<usize> = t.as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as usize).collect();
        let (a, b, c) = (vertices[i[0]], vertices[i[1]], vertices[i[2]]);
        let (p, q) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
        let n = [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]];
        for k in i {
            area[k] += norm(n) / 6.0;
        }
    }

    // Recompute the field errors and the force error of every step of every row.
    let mut csv = csv_rows(&out.join("metrics.csv"));
    let header = csv.remove(0);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    let mut checked = 0;
    let mut worst = 0.0f64;
    for row in &csv {
        let (load, step, method) = (&row[col("load")], row[col("step")].parse::<usize>().unwrap(), &row[col("method")]);
        if row[col("rel_l2")].is_empty() {
            continue;
        }
        let reference = read_json(&root.join(format!("meshes/box/reference/{load}.json")));
        let rstep = &reference["steps"][step];
        let u_ref: Vec<[f64; 3]> = rstep["displacement"].as_array().unwrap().iter().map(vec3).collect();
        let dump = read_json(&out.join(&row[col("vertices_file")]));
        assert_eq!(dump["method"].as_str().unwrap(), method);
        let dstep = dump["steps"].as_array().unwrap().iter().find(|s| s["step"].as_u64() == Some(step as u64)).unwrap();
        let u: Vec<[f64; 3]> = dstep["displacement"].as_array().unwrap().iter().map(vec3).collect();
        assert_eq!(u.len(), u_ref.len());
        let peak = u_ref.iter().map(|&x| norm(x)).fold(0.0, f64::max);
        let errors: Vec<f64> = u.iter().zip(&u_ref).map(|(a, b)| norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]])).collect();
        let (mut num, mut den, mut num_d, mut den_d) = (0.0, 0.0, 0.0, 0.0);
        for v in 0..u.len() {
            let r = norm(u_ref[v]);
            num += area[v] * errors[v] * errors[v];
            den += area[v] * r * r;
            if r >= 0.1 * peak {
                num_d += area[v] * errors[v] * errors[v];
                den_d += area[v] * r * r;
            }
        }
        let expect = [
            ("rel_l2", (num / den).sqrt()),
            ("dent_rel_l2", (num_d / den_d).sqrt()),
            ("far_rel_l2", ((num - num_d) / den).sqrt()),
            ("max_error", errors.iter().copied().fold(0.0, f64::max) / peak),
            ("rms_over_peak", (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt() / peak),
        ];
        for (name, e) in expect {
            let reported: f64 = row[col(name)].parse().unwrap();
            let d = (e - reported).abs() / e.max(1e-300);
            worst = worst.max(if name == "far_rel_l2" { 0.0 } else { d });
            // the far field by difference of sums loses digits where it is small: an absolute bound there
            let bound = if name == "far_rel_l2" { 1e-9 * (num / den).sqrt().max(1e-300) } else { 1e-9 * e.max(1e-300) };
            assert!((e - reported).abs() <= bound, "{load} {step} {method} {name}: {e} vs {reported}");
        }
        if !row[col("force_error")].is_empty() {
            let f = vec3(&dstep["force"]);
            let fr = vec3(&rstep["force"]);
            let e = norm([f[0] - fr[0], f[1] - fr[1], f[2] - fr[2]]) / norm(fr);
            let reported: f64 = row[col("force_error")].parse().unwrap();
            assert!((e - reported).abs() <= 1e-9 * e.max(1e-300), "{load} {step} {method}: force {e} vs {reported}");
        }
        if method == "zero/field" {
            for name in ["rel_l2", "dent_rel_l2", "max_error", "contact_error"] {
                assert_eq!(row[col(name)], "1e0", "zero/field {load} {step} {name}");
            }
            if row[col("kind")] == "indent" {
                assert_eq!((row[col("force_error")].as_str(), row[col("stiffness_error")].as_str()), ("1e0", "1e0"), "zero/field {load} {step}");
            }
            assert!(row[col("uninformative")].split(';').any(|m| m == "rel_l2"), "zero/field is marked uninformative");
        }
        checked += 1;
    }
    println!("largest relative difference between the report and the recomputation: {worst:.2e} (bound 1e-9)");
    // Three methods, four loads, eight steps: every step recomputed.
    assert_eq!(checked, 24, "rows recomputed");

    // The headline figure of the summary is the mean of those steps.
    let results = read_json(&out.join("results.json"));
    assert_eq!((results["format"].as_str(), results["version"].as_u64()), (Some("skelbench-report"), Some(2)));
    let m = &results["scenes"][0]["methods"].as_array().unwrap().iter().find(|m| m["label"] == "frame/stiffness").unwrap().clone();
    let steps: Vec<f64> = m["loads"].as_array().unwrap().iter().flat_map(|l| l["steps"].as_array().unwrap().iter().map(|s| s["field"]["rel_l2"].as_f64().unwrap())).collect();
    let mean = steps.iter().sum::<f64>() / steps.len() as f64;
    assert!((mean - m["summary"]["rel_l2_mean"].as_f64().unwrap()).abs() <= 1e-12 * mean);
    let t = &m["timing"];
    assert_eq!((t["timed"].as_u64(), t["trajectory"].as_u64(), t["latency"]["updates"].as_u64()), (Some(1000), Some(1000), Some(1000)));
    let lat = &t["latency"];
    assert!(lat["median"].as_f64().unwrap() <= lat["p99"].as_f64().unwrap() && lat["p99"].as_f64().unwrap() <= lat["max"].as_f64().unwrap());
    // zero/field is never the verdict, and never the nearest to a target.
    let verdict = csv_rows(&out.join("verdict.csv"));
    assert!(verdict.iter().flatten().all(|c| c != "zero/field"), "{verdict:?}");
    let _ = std::fs::remove_dir_all(&out);
}

/// Even with targets it meets on paper (a field target of 150 %, force and stiffness of
/// 200 %), predicting no motion is never the verdict on a scene whose reference moves.
#[test]
fn zero_field_is_never_chosen_whatever_the_targets() {
    let root = repo();
    let out = std::env::temp_dir().join(format!("skelbench-report-lax-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_skelbench"))
        .args(["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--method", "frame-cal/stiffness"])
        .args(["--target", "field=1.5", "--target", "force=2", "--target", "stiffness=2", "--fail-above", "10"])
        .args(["--updates", "1000", "--warmup", "0", "--no-charts", "--no-vertices", "--quiet", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let line = stdout.lines().find(|l| l.starts_with("box: ")).unwrap_or_else(|| panic!("no verdict line in {stdout}"));
    println!("{line}");
    assert!(!line.contains("zero/field"), "{line}");
    assert!(line.contains("frame-cal/stiffness"), "the calibrated skeleton meets such lax targets: {line}");
    let bad = Command::new(env!("CARGO_BIN_EXE_skelbench"))
        .args(["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--target", "speed=0.1", "--no-charts", "--quiet", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{err}");
    assert!(err.contains("unknown target \"speed\"") && err.trim().lines().count() == 1, "{err}");
    let _ = std::fs::remove_dir_all(&out);
}

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    // The metrics table has no quoted commas except in failure texts; parse RFC 4180 minimally.
    let text = std::fs::read_to_string(path).unwrap();
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => row.push(std::mem::take(&mut cell)),
            ('\n', false) => {
                row.push(std::mem::take(&mut cell));
                rows.push(std::mem::take(&mut row));
            }
            _ => cell.push(c),
        }
    }
    rows
}

#[test]
fn deform_writes_json_and_vtu_and_bad_input_exits_2() {
    let root = repo();
    let out = std::env::temp_dir().join(format!("skelbench-deform-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_skelbench")).args(args).arg("--root").arg(&root).output().unwrap();
    let o = run(&["deform", "box", "--load", "indent_edge", "--method", "frame/corrected", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let json = read_json(&out.join("box-indent_edge-frame-corrected.json"));
    assert_eq!(json["steps"].as_array().unwrap().len(), 3);
    let vtu = std::fs::read_to_string(out.join("box-indent_edge-frame-corrected-step2.vtu")).unwrap();
    assert!(vtu.contains("Name=\"reference_displacement\"") && vtu.contains("Name=\"error_norm\""));
    let o = run(&["deform", "box", "--load", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--load nope"), "{err}");
    let o = run(&["deform", "box", "--load", "indent_edge", "--method", "frame/nope"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["reference", "no_such_scene"]);
    assert_eq!(o.status.code(), Some(2));
    for sub in ["deform", "reference", "run"] {
        let o = Command::new(env!("CARGO_BIN_EXE_skelbench")).args([sub, "--help"]).output().unwrap();
        assert_eq!(o.status.code(), Some(0));
        assert!(String::from_utf8_lossy(&o.stdout).contains("Exit codes:"));
    }
    let _ = std::fs::remove_dir_all(&out);
}
