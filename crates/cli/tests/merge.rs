//! `skelbench merge REPORT ENTRY_DIR... --out OUT`: outside entries (an `entry.toml` and answers
//! in any format `score` reads) scored into a new report (`reports/README.md`, "Outside methods
//! in a report"): their rows carry the scores `score` gives, the (outside) mark, the verdicts
//! are recomputed with them, REPORT is not touched, bad entries are refused in one line naming
//! the entry file and the field (exit 2), and an entry's name is escaped in every output.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use serde_json::{json, Value};

mod common;
use common::{repo, tree, Unreadable};

fn skelbench(args: &[&str], root: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skelbench")).args(args).arg("--root").arg(root).current_dir(root).stdin(Stdio::null()).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const LOADS: [&str; 4] = ["force_center", "force_edge", "indent_center", "indent_edge"];

/// A temporary repository holding the suite's `box` scene, its render mesh and references.
fn box_root(tag: &str) -> PathBuf {
    let root = std::env::temp_dir().join(format!("skelbench-merge-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let repo = repo();
    std::fs::create_dir_all(root.join("meshes/scenes")).unwrap();
    std::fs::create_dir_all(root.join("meshes/box/reference")).unwrap();
    std::fs::copy(repo.join("meshes/scenes/box.toml"), root.join("meshes/scenes/box.toml")).unwrap();
    std::fs::copy(repo.join("meshes/box/render_mesh.json"), root.join("meshes/box/render_mesh.json")).unwrap();
    for load in LOADS {
        let f = format!("meshes/box/reference/{load}.json");
        std::fs::copy(repo.join(&f), root.join(&f)).unwrap();
    }
    root
}

/// The reference's displacements (m) and probe forces (N) of every step of `load`, scaled by `k`.
fn reference(root: &Path, load: &str, k: f64) -> (Vec<Vec<[f64; 3]>>, Vec<[f64; 3]>) {
    let r: Value = serde_json::from_slice(&std::fs::read(root.join(format!("meshes/box/reference/{load}.json"))).unwrap()).unwrap();
    let v3 = |x: &Value| [0, 1, 2].map(|c| k * x[c].as_f64().unwrap());
    let steps = r["steps"].as_array().unwrap();
    (steps.iter().map(|s| s["displacement"].as_array().unwrap().iter().map(v3).collect()).collect(), steps.iter().map(|s| v3(&s["force"])).collect())
}

/// An NPY file (version 1, `<f8`) of shape `(S, V, 3)`.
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

fn forces_text(f: &[[f64; 3]]) -> String {
    let mut s = String::from("step,fx,fy,fz\n");
    for (k, x) in f.iter().enumerate() {
        s.push_str(&format!("{k},{:?},{:?},{:?}\n", x[0], x[1], x[2]));
    }
    s
}

/// An ASCII VTU of one step on the render mesh's vertices.
fn vtu(points: &[[f64; 3]], u: &[[f64; 3]]) -> String {
    let mut s = format!("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"{}\" NumberOfCells=\"0\">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n", points.len());
    for p in points {
        s.push_str(&format!("{:?} {:?} {:?}\n", p[0], p[1], p[2]));
    }
    s.push_str("</DataArray>\n</Points>\n<PointData>\n<DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for x in u {
        s.push_str(&format!("{:?} {:?} {:?}\n", x[0], x[1], x[2]));
    }
    s.push_str("</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// A TOML basic string.
fn toml_str(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// Writes an entry folder `dir` named `name`: `kind` "json" (skelbench-displacements files,
/// from the `zero/field` file `deform` wrote, their fields and forces replaced), or "npy" (NPY
/// with a forces CSV; VTU for the one-step force loads), of the reference scaled by `k`.
fn entry(root: &Path, dir: &Path, name: &str, description: &str, kind: &str, k: f64, cost: Option<&str>) {
    std::fs::create_dir_all(dir).unwrap();
    let mesh: Value = serde_json::from_slice(&std::fs::read(root.join("meshes/box/render_mesh.json")).unwrap()).unwrap();
    let points: Vec<[f64; 3]> = mesh["vertices"].as_array().unwrap().iter().map(|p| [0, 1, 2].map(|c| p[c].as_f64().unwrap())).collect();
    let mut toml = format!("name = {}\ndescription = {}\n", toml_str(name), toml_str(description));
    if let Some(c) = cost {
        toml.push_str(c);
    }
    for load in LOADS {
        let (u, f) = reference(root, load, k);
        let (file, forces) = match kind {
            "json" => {
                let out = root.join("deform");
                let o = skelbench(&["deform", "box", "--load", load, "--method", "zero", "--out", out.to_str().unwrap()], root);
                assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
                let mut v: Value = serde_json::from_slice(&std::fs::read(out.join(format!("box-{load}-zero-field.json"))).unwrap()).unwrap();
                for (s, (us, fs)) in u.iter().zip(&f).enumerate() {
                    v["steps"][s]["displacement"] = json!(us);
                    v["steps"][s]["force"] = json!(fs);
                }
                let file = format!("{load}.json");
                std::fs::write(dir.join(&file), serde_json::to_vec(&v).unwrap()).unwrap();
                (file, None)
            }
            _ => {
                let file = if u.len() == 1 {
                    let file = format!("answers/{load}.vtu");
                    std::fs::create_dir_all(dir.join("answers")).unwrap();
                    std::fs::write(dir.join(&file), vtu(&points, &u[0])).unwrap();
                    file
                } else {
                    let file = format!("{load}.npy");
                    std::fs::write(dir.join(&file), npy(&u)).unwrap();
                    file
                };
                let forces = format!("{load}.forces.csv");
                std::fs::write(dir.join(&forces), forces_text(&f)).unwrap();
                (file, Some(forces))
            }
        };
        toml.push_str(&format!("\n[[answers]]\nscene = \"box\"\nload = \"{load}\"\nfile = {}\n", toml_str(&file)));
        if let Some(f) = forces {
            toml.push_str(&format!("forces = {}\n", toml_str(&f)));
        }
    }
    std::fs::write(dir.join("entry.toml"), toml).unwrap();
}

/// The rows of a CSV file of a report as maps of column to cell.
fn rows(path: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    r.records().map(|rec| h.iter().cloned().zip(rec.unwrap().iter().map(str::to_owned)).collect()).collect()
}

const FAST: &str = "[cost]\nprecompute_s = 0.001\nupdate_median_s = 1e-6\nupdate_p99_s = 2e-6\nupdate_p999_s = 3e-6\nmemory_bytes = 1000\nsource = \"declared for the test\"\n";

/// The name of the escaping test: every character an output must escape.
const HOSTILE: &str = "x<script>&%_\"/a,b";

#[test]
fn outside_entries_are_scored_marked_and_judged_in_a_new_report() {
    let root = box_root("ok");
    let report = root.join("report");
    let o = skelbench(
        &["run", "--scene", "box", "--method", "zero/field", "--method", "halfspace/hertz", "--updates", "1000", "--warmup", "0", "--no-charts", "--quiet", "--out", report.to_str().unwrap()],
        &root,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let before = tree(&report, Unreadable::Panic);
    let scaled = root.join("scaled");
    let exact = root.join("exact");
    let hostile = root.join("hostile");
    entry(&root, &scaled, "scaled/0.9", "0.9 times the reference", "json", 0.9, Some(FAST));
    entry(&root, &exact, "exact/reference", "the reference itself", "npy", 1.0, Some(FAST));
    entry(&root, &hostile, HOSTILE, "a <b>bold</b> & 100 % _claim_ | pipe", "npy", 0.5, None);
    let out = root.join("merged");
    let o = skelbench(&["merge", report.to_str().unwrap(), scaled.to_str().unwrap(), exact.to_str().unwrap(), hostile.to_str().unwrap(), "--out", out.to_str().unwrap()], &root);
    println!("{}", text(&o.stdout));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(tree(&report, Unreadable::Panic) == before, "merge changed REPORT");

    // summary.csv: the scores score gives, the outside column.
    let summary = rows(&out.join("summary.csv"));
    let row = |name: &str| summary.iter().find(|r| r["method"] == name).unwrap_or_else(|| panic!("no summary row {name:?}")).clone();
    let (s, e, h) = (row("scaled/0.9"), row("exact/reference"), row(HOSTILE));
    let num = |r: &std::collections::BTreeMap<String, String>, c: &str| r[c].parse::<f64>().unwrap_or_else(|_| panic!("{}: {c} = {:?}", r["method"], r[c]));
    println!("scaled/0.9: rel_l2_mean {:.6} % force_error_mean {:.6} %", 100.0 * num(&s, "rel_l2_mean"), 100.0 * num(&s, "force_error_mean"));
    assert!((num(&s, "rel_l2_mean") - 0.1).abs() < 1e-12 && (num(&s, "rel_l2_worst") - 0.1).abs() < 1e-12, "{s:?}");
    assert!((num(&s, "force_error_mean") - 0.1).abs() < 1e-12, "{s:?}");
    assert!((num(&h, "rel_l2_mean") - 0.5).abs() < 1e-12, "{h:?}");
    println!("exact/reference: rel_l2_mean {:e}, force_error_mean {:e}", num(&e, "rel_l2_mean"), num(&e, "force_error_mean"));
    assert!(num(&e, "rel_l2_mean") < 1e-12 && num(&e, "force_error_mean") < 1e-12, "{e:?}");
    for r in [&s, &e, &h] {
        assert_eq!(r["outside"], "true", "{r:?}");
        assert_eq!(r["steps_evaluated"], "8", "{r:?}");
    }
    assert_eq!((s["p999_update_s"].as_str(), h["p999_update_s"].as_str()), ("3e-6", ""), "declared p99.9; none without a cost");
    assert!(summary.iter().filter(|r| r["method"] == "zero/field" || r["method"] == "halfspace/hertz").all(|r| r["outside"] == "false"));

    // The verdict: the exact entry, declared cheapest, is chosen for every use; the 0.9 entry
    // meets no field target (10 % is not below 10 %); the one without a cost is never judged.
    let verdict = rows(&out.join("verdict.csv"));
    let old = rows(&report.join("verdict.csv"));
    for (v, o) in verdict.iter().zip(&old) {
        println!("{} {}: before {:?}, after {:?} ({} judged, {} meeting)", v["scene"], v["use"], o["cheapest"], v["cheapest"], v["judged"], v["meeting"]);
        assert_eq!(v["cheapest"], "exact/reference (outside)", "{v:?}");
        assert_ne!(o["cheapest"], v["cheapest"]);
        assert_eq!(v["judged"].parse::<usize>().unwrap(), o["judged"].parse::<usize>().unwrap() + 2, "two entries with a declared cost are judged");
    }
    let results: Value = serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    let methods = results["scenes"][0]["methods"].as_array().unwrap();
    let hm = methods.iter().find(|m| m["label"] == HOSTILE).unwrap();
    assert_eq!(hm["outside"]["description"], "a <b>bold</b> & 100 % _claim_ | pipe");
    assert!(hm["build"].is_null() && hm["timing"].is_null(), "no declared cost, no cost: {hm}");
    assert!(methods.iter().filter(|m| m["label"] == "zero/field").all(|m| m.get("outside").is_none()));

    // The mark and the escaping in every human output.
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("exact/reference (outside)"), "summary.md has no (outside) mark");
    assert!(md.contains("no declared cost"), "summary.md does not say the entry without a cost is not judged");
    let mut leaks = Vec::new();
    let mut tex_named = 0usize;
    let mut holding: std::collections::BTreeMap<String, usize> = std::collections::BTreeMap::new();
    for (path, bytes) in tree(&out, Unreadable::Panic) {
        let body = String::from_utf8_lossy(&bytes);
        let p = path.display().to_string();
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
        if body.contains("script") {
            *holding.entry(ext.clone()).or_default() += 1;
        }
        match ext.as_str() {
            "html" | "svg" => {
                if body.contains("<script>&") || body.contains("<b>bold") {
                    leaks.push(format!("{p}: the name or description as raw HTML"));
                }
            }
            "tex" => {
                // The name is the only `x<script` (raw) or `x\textless{}script` (escaped): a
                // caption's "description" or "scripted" is not it. Escaped, its `& % _` read
                // `\& \%` and `\_` or `{\ttfamily\char95}` (both set an underscore).
                let raw = body.contains("x<script") || body.contains("&%_");
                let escaped = [r"\&\%\_", r"\&\%{\ttfamily\char95}"].iter().any(|e| body.contains(&format!(r"x\textless{{}}script\textgreater{{}}{e}")));
                tex_named += usize::from(escaped);
                if raw || (body.contains(r"x\textless{}script") && !escaped) {
                    leaks.push(format!("{p}: & % _ of the name not escaped"));
                }
            }
            "md" => {
                for line in body.lines().filter(|l| l.contains("script") && l.starts_with('|')) {
                    // A table's line: as many cell separators as its table's header (the
                    // escaped pipe `\|` is not one).
                    let cells = line.replace(r"\|", "").matches(" | ").count();
                    if let Some(hd) = body.lines().rev().skip_while(|l| *l != line).take_while(|l| l.starts_with('|')).last() {
                        let want = hd.replace(r"\|", "").matches(" | ").count();
                        if cells != want {
                            leaks.push(format!("{p}: a row holding the name has {cells} separators, its header {want}"));
                        }
                    }
                }
            }
            "csv" => {
                for r in rows(&out.join(&path)) {
                    for (c, v) in &r {
                        // The whole name, marked or not, or its family (the part before its `/`).
                        let family = HOSTILE.split('/').next().unwrap();
                        if v.contains("script") && !(v == HOSTILE || v.contains(&format!("{HOSTILE} (outside)")) || (c == "family" && v == family)) {
                            leaks.push(format!("{p}: column {c} = {v:?}: not the exact name"));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    // The charts' CSV files name an entry with its mark, as the tables do.
    let charted: Vec<String> = tree(&out.join("charts"), Unreadable::Panic)
        .into_iter()
        .filter(|(p, b)| p.extension().is_some_and(|e| e == "csv") && String::from_utf8_lossy(b).contains("exact/reference (outside)"))
        .map(|(p, _)| p.display().to_string())
        .collect();
    println!("chart CSV files naming exact/reference (outside): {charted:?}");
    assert!(!charted.is_empty(), "no chart CSV file marks the outside entry");
    let csv_names = rows(&out.join("summary.csv")).iter().filter(|r| r["method"] == HOSTILE).count();
    assert_eq!(csv_names, 1, "summary.csv parses back to the exact name");
    println!("files holding the name (escaped), by extension: {holding:?}");
    for ext in ["html", "tex", "md", "csv", "json"] {
        assert!(holding.get(ext).is_some_and(|&n| n > 0), "no .{ext} file holds the name: the escaping check would test nothing");
    }
    println!(".tex files holding the escaped name: {tex_named}");
    assert!(tex_named > 0, "no .tex file holds the escaped name: the LaTeX check would test nothing");
    assert!(leaks.is_empty(), "{} leaks:\n{}", leaks.len(), leaks.join("\n"));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn bad_entries_are_refused_in_one_line_naming_the_entry_file_and_the_field() {
    let root = box_root("bad");
    let report = root.join("report");
    let o = skelbench(&["run", "--scene", "box", "--method", "zero/field", "--updates", "1000", "--warmup", "0", "--no-charts", "--quiet", "--out", report.to_str().unwrap()], &root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let good = root.join("good");
    entry(&root, &good, "good/one", "fine", "npy", 1.0, Some(FAST));
    let toml = std::fs::read_to_string(good.join("entry.toml")).unwrap();
    let variant = |tag: &str, edit: &dyn Fn(&Path, &str) -> String| {
        let dir = root.join(tag);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for f in std::fs::read_dir(&good).unwrap() {
            let f = f.unwrap().path();
            if f.is_file() {
                std::fs::copy(&f, dir.join(f.file_name().unwrap())).unwrap();
            }
        }
        std::fs::create_dir_all(dir.join("answers")).unwrap();
        for f in std::fs::read_dir(good.join("answers")).unwrap() {
            let f = f.unwrap().path();
            std::fs::copy(&f, dir.join("answers").join(f.file_name().unwrap())).unwrap();
        }
        std::fs::write(dir.join("entry.toml"), edit(&dir, &toml)).unwrap();
        dir
    };
    let cases: Vec<(&str, PathBuf, Vec<&str>, &str)> = vec![
        ("a missing file", variant("missing", &|d, t| { std::fs::remove_file(d.join("indent_edge.npy")).unwrap(); t.to_owned() }), vec![], "answers[3]"),
        ("an unknown scene", variant("scene", &|_, t| t.replacen("scene = \"box\"", "scene = \"nowhere\"", 1)), vec![], "answers[0].scene = \"nowhere\""),
        ("an unknown load", variant("load", &|_, t| t.replacen("load = \"force_edge\"", "load = \"sideways\"", 1)), vec![], "answers[1].load = \"sideways\""),
        ("a built method's name", variant("taken", &|_, t| t.replacen("good/one", "zero/field", 1)), vec![], "name = \"zero/field\""),
        ("another entry's name", variant("twin", &|_, t| t.to_owned()), vec!["good"], "name = \"good/one\""),
        ("a wrong vertex count", variant("count", &|d, t| { std::fs::write(d.join("indent_edge.npy"), npy(&vec![vec![[0.0; 3]; 10]; 3])).unwrap(); t.to_owned() }), vec![], "10 displacement vectors"),
        ("an unknown key", variant("key", &|_, t| format!("colour = \"red\"\n{t}")), vec![], "colour"),
        ("a negative cost", variant("cost", &|_, t| t.replace("precompute_s = 0.001", "precompute_s = -1")), vec![], "cost.precompute_s"),
    ];
    let mut failures = Vec::new();
    for (what, dir, extra, needle) in &cases {
        let out = root.join("out");
        let mut args = vec!["merge", report.to_str().unwrap()];
        let extra_dirs: Vec<String> = extra.iter().map(|e| root.join(e).display().to_string()).collect();
        args.extend(extra_dirs.iter().map(String::as_str));
        args.push(dir.to_str().unwrap());
        args.extend(["--out", out.to_str().unwrap(), "--no-charts"]);
        let o = skelbench(&args, &root);
        let err = text(&o.stderr);
        println!("{what}: exit {:?}: {}", o.status.code(), err.trim());
        let named = err.contains(&dir.join("entry.toml").display().to_string()) || (*what == "a missing file" && err.contains("indent_edge.npy"));
        if o.status.code() != Some(2) || err.lines().count() != 1 || !err.contains(needle) || !named || out.exists() {
            failures.push(format!("{what}: exit {:?}, expected 2, one line naming the entry file with {needle:?}, no --out: {err}", o.status.code()));
        }
    }
    // --out inside REPORT is refused.
    let o = skelbench(&["merge", report.to_str().unwrap(), good.to_str().unwrap(), "--out", report.join("x").to_str().unwrap()], &root);
    println!("--out in REPORT: exit {:?}: {}", o.status.code(), text(&o.stderr).trim());
    assert_eq!(o.status.code(), Some(2));
    assert!(failures.is_empty(), "{} of {} refusals wrong:\n{}", failures.len(), cases.len(), failures.join("\n"));
    let _ = std::fs::remove_dir_all(&root);
}

/// Merged into the committed report, an entry on `box` leaves every other scene's verdicts as
/// the run wrote them, cell for cell (the verdicts are recomputed by the suite's code from
/// `results.json`), and on `box` counts as one more judged configuration meeting the targets.
#[test]
fn merging_into_the_committed_report_keeps_the_other_verdicts() {
    let root = repo();
    let report = root.join("reports/default-suite");
    let tmp = std::env::temp_dir().join(format!("skelbench-merge-{}-committed", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let dir = tmp.join("entry");
    let slow = "[cost]\nprecompute_s = 1.0\nupdate_median_s = 1e-4\nupdate_p99_s = 2e-4\nupdate_p999_s = 3e-4\nmemory_bytes = 100000000\nsource = \"declared for the test\"\n";
    entry(&root, &dir, "mine/reference", "the reference, declared large", "npy", 1.0, Some(slow));
    let out = tmp.join("merged");
    let o = skelbench(&["merge", report.to_str().unwrap(), dir.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-charts"], &root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let (old, new) = (rows(&report.join("verdict.csv")), rows(&out.join("verdict.csv")));
    assert_eq!(old.len(), new.len());
    let mut same = 0;
    for (a, b) in old.iter().zip(&new) {
        if a["scene"] != "box" {
            assert_eq!(a, b, "{} {}: the verdict moved", a["scene"], a["use"]);
            same += 1;
        } else {
            // 100 MB of declared memory: judged and meeting, but not the cheapest.
            assert_eq!(b["judged"].parse::<usize>().unwrap(), a["judged"].parse::<usize>().unwrap() + 1, "{b:?}");
            assert_eq!(b["meeting"].parse::<usize>().unwrap(), a["meeting"].parse::<usize>().unwrap() + 1, "{b:?}");
            assert_eq!(a["cheapest"], b["cheapest"]);
        }
    }
    println!("{same} verdict rows of the other scenes unchanged, cell for cell");
    assert!(same > 0);
    let _ = std::fs::remove_dir_all(&tmp);
}
