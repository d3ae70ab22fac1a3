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
        .args(["--updates", "1000", "--warmup", "50", "--vertices", "--out", out.to_str().unwrap()])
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

    // Recompute the field errors and the force error of every step of every row, and the
    // reference's resolution of each metric at that step.
    let mut csv = csv_rows(&out.join("metrics.csv"));
    let header = csv.remove(0);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    for name in ["rel_l2_resolution", "dent_rel_l2_resolution", "force_resolution", "stiffness_resolution", "resolution_basis"] {
        assert!(header.iter().any(|h| h == name), "metrics.csv has no column {name}");
    }
    assert_eq!(col("rel_l2_resolution"), col("stiffness_error") + 1, "the resolutions follow the errors");
    let mut checked = 0;
    let mut resolved = 0;
    let mut worst = 0.0f64;
    for row in &csv {
        let (load, step, method) = (&row[col("load")], row[col("step")].parse::<usize>().unwrap(), &row[col("method")]);
        let reference = read_json(&root.join(format!("meshes/box/reference/{load}.json")));
        let rstep = &reference["steps"][step];
        let u_ref: Vec<[f64; 3]> = rstep["displacement"].as_array().unwrap().iter().map(vec3).collect();
        check_resolution(row, &col, &reference, step, &u_ref, &area);
        resolved += 1;
        if row[col("rel_l2")].is_empty() {
            continue;
        }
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
    assert_eq!(resolved, 24, "rows whose resolution was recomputed");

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
    // verdict.csv: one row per use, in order; zero/field is never the verdict, never the
    // runner-up, never at the target and never the nearest to a target.
    let verdict = records(&out.join("verdict.csv"));
    let uses: Vec<(&str, &str)> = verdict.iter().map(|r| (r["scene"].as_str(), r["use"].as_str())).collect();
    assert_eq!(uses, [("box", "hand"), ("box", "eye"), ("box", "both")]);
    assert!(verdict.iter().flat_map(|r| r.values()).flat_map(|c| c.split(';')).all(|c| c != "zero/field"), "{verdict:?}");
    check_verdicts(&out);
    let _ = std::fs::remove_dir_all(&out);
}

/// The rows of a CSV table as maps from column name to cell.
fn records(path: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut rows = csv_rows(path);
    let header = rows.remove(0);
    rows.into_iter()
        .map(|r| {
            assert_eq!(r.len(), header.len(), "{}: a row of {} cells for {} columns", path.display(), r.len(), header.len());
            header.iter().cloned().zip(r).collect()
        })
        .collect()
}

fn number(cell: &str) -> Option<f64> {
    (!cell.is_empty()).then(|| cell.parse().unwrap_or_else(|_| panic!("{cell:?} is not a number")))
}

/// The grid convergence index of the finest of three levels refined by `ratio`: the observed
/// order from the three values, clipped to [0.5, 2] (0.5 where two levels agree).
fn gci(coarse: f64, mid: f64, fine: f64, ratio: f64, safety: f64) -> f64 {
    let (e1, e0) = ((mid - coarse).abs(), (fine - mid).abs());
    let p = if e0 > 0.0 && e1 > 0.0 { ((e1 / e0).ln() / ratio.ln()).clamp(0.5, 2.0) } else { 0.5 };
    safety * e0 / (ratio.powf(p) - 1.0)
}

/// The resolution columns of one metrics.csv row against the reference file (reports/README.md,
/// "The reference's resolution"): the field's from the per-vertex estimate or, without it, the
/// max-norm bound spread over the area; the force's the file's `force_rel`; the stiffness's the
/// index of the secant stiffness from the levels' forces.
fn check_resolution(row: &[String], col: &dyn Fn(&str) -> usize, reference: &Value, step: usize, u_ref: &[[f64; 3]], area: &[f64]) {
    let est = &reference["error_estimate"];
    let e = &est["steps"][step];
    let peak = u_ref.iter().map(|&x| norm(x)).fold(0.0, f64::max);
    let per_vertex: Option<Vec<f64>> = e["displacement_error"].as_array().map(|a| a.iter().map(|x| x.as_f64().unwrap()).collect());
    let (mut ref_all, mut ref_dent, mut a_all, mut a_dent, mut eps_all, mut eps_dent) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (v, u) in u_ref.iter().enumerate() {
        let r = norm(*u);
        let eps = per_vertex.as_ref().map_or(0.0, |p| p[v]);
        ref_all += area[v] * r * r;
        a_all += area[v];
        eps_all += area[v] * eps * eps;
        if r >= 0.1 * peak {
            ref_dent += area[v] * r * r;
            a_dent += area[v];
            eps_dent += area[v] * eps * eps;
        }
    }
    let (l2, dent, basis) = match &per_vertex {
        Some(_) => ((eps_all / ref_all).sqrt(), (eps_dent / ref_dent).sqrt(), "per_vertex"),
        None => {
            let m = e["displacement_max"].as_f64().unwrap();
            (m * (a_all / ref_all).sqrt(), m * (a_dent / ref_dent).sqrt(), "max_bound")
        }
    };
    let what = format!("{} {} step {step}", row[col("method")], row[col("load")]);
    assert_eq!(row[col("resolution_basis")], basis, "{what}");
    for (name, want) in [("rel_l2_resolution", l2), ("dent_rel_l2_resolution", dent)] {
        let got = number(&row[col(name)]).unwrap_or_else(|| panic!("{what}: no {name}"));
        assert!((got - want).abs() <= 1e-9 * want, "{what} {name}: {got} vs {want}");
    }
    let indent = row[col("kind")] == "indent";
    let force = number(&row[col("force_resolution")]);
    assert_eq!(force, if indent { e["force_rel"].as_f64() } else { None }, "{what} force_resolution");
    // The stiffness: the secants from d = 0 by increasing depth, level by level.
    let stiffness = number(&row[col("stiffness_resolution")]);
    if !indent {
        assert_eq!(stiffness, None, "{what}");
        return;
    }
    let steps = reference["steps"].as_array().unwrap();
    let depth = |i: usize| steps[i]["depth"].as_f64().unwrap();
    let levels = |i: usize| est["steps"][i]["level_forces"].as_array().filter(|a| a.len() == 3).map(|a| a.iter().map(|x| x.as_f64().unwrap()).collect::<Vec<f64>>());
    let previous = (0..steps.len()).filter(|&i| depth(i) < depth(step)).max_by(|&a, &b| depth(a).total_cmp(&depth(b)));
    let (d0, f0) = match previous {
        None => (0.0, Some(vec![0.0; 3])),
        Some(i) => (depth(i), levels(i)),
    };
    let want = match (f0, levels(step)) {
        (Some(f0), Some(f1)) => {
            let k: Vec<f64> = (0..3).map(|l| (f1[l] - f0[l]) / (depth(step) - d0)).collect();
            let ratio = est["ratio"].as_f64().unwrap_or(std::f64::consts::SQRT_2);
            let safety = est["safety_factor"].as_f64().unwrap_or(1.25);
            (k[2] != 0.0).then(|| gci(k[0], k[1], k[2], ratio, safety) / k[2].abs())
        }
        _ => None,
    };
    match (stiffness, want) {
        (Some(got), Some(want)) => assert!((got - want).abs() <= 1e-9 * want, "{what} stiffness_resolution: {got} vs {want}"),
        (got, want) => assert_eq!(got, want, "{what} stiffness_resolution"),
    }
}

/// The verdicts of verdict.csv against the rule recomputed from metrics.csv, summary.csv and
/// cost.csv (reports/README.md, "Verdicts per use"): a configuration meets a use when it is
/// judged (built, a figure at every step, no failed step or update, timed), its p99.9 is within
/// the use's budget, and at every step each of the use's metrics that applies is below its
/// target minus the step's resolution and not flagged no better than no motion. The count of
/// those is `meeting`, the chosen and the runner-up are among them, and summary.csv's
/// `meets_USE` says the same per configuration. Returns the number of (scene, use,
/// configuration) that meet.
fn check_verdicts(out: &Path) -> usize {
    let metrics = records(&out.join("metrics.csv"));
    let summary = records(&out.join("summary.csv"));
    let cost = records(&out.join("cost.csv"));
    // (target column, error column, resolution column, applies to force loads)
    let judged_metrics = [
        ("field_target", "rel_l2", "rel_l2_resolution", true),
        ("dent_target", "dent_rel_l2", "dent_rel_l2_resolution", true),
        ("force_target", "force_error", "force_resolution", false),
        ("stiffness_target", "stiffness_error", "stiffness_resolution", false),
    ];
    let mut met_total = 0;
    for v in records(&out.join("verdict.csv")) {
        let (scene, use_) = (&v["scene"], &v["use"]);
        let budget = number(&v["budget_s"]).unwrap();
        let mut meeting = Vec::new();
        let mut judged = 0;
        for m in summary.iter().filter(|m| &m["scene"] == scene) {
            let label = &m["method"];
            let rows: Vec<_> = metrics.iter().filter(|r| &r["scene"] == scene && &r["method"] == label).collect();
            let c = cost.iter().find(|c| &c["scene"] == scene && &c["method"] == label).unwrap();
            let is_judged = m["built"] == "true"
                && m["steps_evaluated"] == m["steps_total"]
                && m["steps_total"] != "0"
                && rows.iter().all(|r| r["failure"].is_empty())
                && c["failed_updates"] == "0"
                && !c["p999_s"].is_empty();
            judged += usize::from(is_judged);
            let within = number(&m["p999_update_s"]).is_some_and(|t| t <= budget);
            let steps_meet = rows.iter().all(|r| {
                judged_metrics.iter().filter(|(t, _, _, all)| !v[*t].is_empty() && (*all || r["kind"] == "indent")).all(|(t, e, res, _)| {
                    let target = number(&v[*t]).unwrap();
                    let flagged = r["uninformative"].split(';').any(|u| u == *e);
                    match number(&r[*e]) {
                        Some(x) => !flagged && x < target - number(&r[*res]).unwrap_or(0.0),
                        // No secant where the reference's is zero: the stiffness does not apply.
                        None => *e == "stiffness_error" && !r["rel_l2"].is_empty(),
                    }
                })
            });
            let meets = is_judged && within && steps_meet;
            assert_eq!(m[&format!("meets_{use_}")], meets.to_string(), "{scene} {label} meets_{use_}");
            if meets {
                meeting.push(label.clone());
            }
        }
        assert_eq!(v["judged"], judged.to_string(), "{scene} {use_} judged");
        assert_eq!(v["meeting"], meeting.len().to_string(), "{scene} {use_} meeting: {meeting:?}");
        assert_eq!(v["cheapest"].is_empty(), meeting.is_empty(), "{scene} {use_}: chosen {:?} of {meeting:?}", v["cheapest"]);
        for who in ["cheapest", "runner_up"] {
            assert!(v[who].is_empty() || meeting.contains(&v[who]), "{scene} {use_} {who} {:?} does not meet: {meeting:?}", v[who]);
        }
        assert_eq!(v["runner_up"].is_empty(), meeting.len() < 2, "{scene} {use_} runner-up");
        met_total += meeting.len();
    }
    met_total
}

/// Even with targets it meets on paper (field and dent targets of 150 %, force and stiffness
/// of 200 %) and budgets of a second, predicting no motion is never the verdict on a scene
/// whose reference moves; the calibrated skeleton, whose force and stiffness errors are a
/// small fraction of 200 %, is the hand's.
#[test]
fn zero_field_is_never_chosen_whatever_the_targets() {
    let root = repo();
    let out = std::env::temp_dir().join(format!("skelbench-report-lax-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_skelbench"))
        .args(["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--method", "frame-cal/stiffness"])
        .args(["--target", "field=1.5", "--target", "dent=1.5", "--target", "force=2", "--target", "stiffness=2", "--fail-above", "100"])
        .args(["--budget", "hand=1", "--budget", "eye=1", "--budget", "both=1"])
        .args(["--updates", "1000", "--warmup", "0", "--no-charts", "--no-vertices", "--quiet", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // The terminal: one sentence per use (a sentence may wrap onto indented lines), the short
    // table of each family's best configuration within 99 columns, the failures counted
    // apart from tool errors (none here), and where the report is.
    let mut sentences: Vec<String> = Vec::new();
    for l in stdout.lines() {
        if ["hand (", "eye (", "both ("].iter().any(|u| l.starts_with(u)) {
            sentences.push(l.to_owned());
        } else if let (Some(s), true) = (sentences.last_mut(), l.starts_with("  ")) {
            if !s.ends_with('.') {
                s.push(' ');
                s.push_str(l.trim());
            }
        }
    }
    println!("{}", sentences.join("\n"));
    assert_eq!(sentences.len(), 3, "one verdict sentence per use: {stdout}");
    for (s, u) in sentences.iter().zip(["hand", "eye", "both"]) {
        assert!(s.starts_with(&format!("{u} (")) && s.ends_with('.'), "{s}");
        assert!(!s.contains("zero/field"), "{s}");
    }
    assert!(
        sentences[0].starts_with("hand (force within 200 %, stiffness within 200 %, p99.9 within 1 s): frame-cal/stiffness on the one scene."),
        "the calibrated skeleton meets such lax force and stiffness targets: {}",
        sentences[0]
    );
    let table: Vec<&str> = stdout.lines().skip_while(|l| !l.starts_with("best of its family ")).take_while(|l| !l.is_empty()).collect();
    let widest = table.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    println!("{}\nwidest line of the short table: {widest} columns (bound 99)", table.join("\n"));
    assert!(table.len() >= 4 && widest <= 99, "{widest} columns: {stdout}");
    for family in ["zero/", "frame-cal/"] {
        assert_eq!(table.iter().filter(|l| l.starts_with(family)).count(), 1, "one row of {family}: {stdout}");
    }
    assert!(table.iter().any(|l| l.starts_with("frame-cal/stiffness ") && l.contains(" 6/6 ")), "the hand's six indentation steps met: {stdout}");
    assert!(stdout.lines().any(|l| l.ends_with(" (expected: methods above the thresholds)") && l.contains(" method accuracy failure")), "{stdout}");
    assert!(!stdout.contains("tool error"), "no tool error in this run: {stdout}");
    assert!(stdout.lines().any(|l| l == format!("report: {}", out.join("index.html").display())), "{stdout}");
    let verdict = records(&out.join("verdict.csv"));
    assert_eq!((verdict[0]["use"].as_str(), verdict[0]["cheapest"].as_str()), ("hand", "frame-cal/stiffness"));
    assert!(verdict.iter().all(|r| r["cheapest"] != "zero/field" && r["runner_up"] != "zero/field" && !r["at_target"].split(';').any(|c| c == "zero/field")));
    assert!(check_verdicts(&out) >= 1);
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
