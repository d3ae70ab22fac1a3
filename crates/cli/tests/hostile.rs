//! `skelbench check` on the hostile-input corpus of `tests/fixtures/hostile/` (its
//! `MANIFEST.toml` says, for every case, the exit status, the field and fragments of the one-line
//! message): malformed scene files, render meshes, references and volume meshes each give exactly one line on
//! stderr naming what is wrong, the documented exit status, no panic, no output on stdout, no
//! file written, and no hang. The Python reader runs the same scene cases
//! (`fem_reference/tests/test_hostile.py`).

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::Value;
use skelbench_scene::Scene;

mod common;

/// Longest a single `skelbench check` may take on any case (a debug build on a busy machine;
/// the slowest case, 100,000 holes, takes well under a second).
const TIMEOUT: Duration = Duration::from_secs(60);

fn corpus() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/hostile").canonicalize().unwrap()
}

/// One `[[section]]` of the manifest with its keys.
#[derive(Debug)]
struct Case {
    section: String,
    keys: BTreeMap<String, Value>,
}

impl Case {
    fn str(&self, key: &str) -> Option<&str> {
        self.keys.get(key).and_then(Value::as_str)
    }

    fn status(&self) -> i32 {
        self.keys["status"].as_i64().expect("status") as i32
    }

    fn expect(&self) -> Vec<String> {
        self.keys["expect"].as_array().expect("expect").iter().map(|v| v.as_str().unwrap().to_owned()).collect()
    }

    fn name(&self) -> String {
        format!("[[{}]] {}", self.section, self.str("file").or(self.str("generate")).unwrap_or("?"))
    }
}

/// Reads MANIFEST.toml. It is TOML whose values are all JSON literals (strings, integers, arrays
/// of strings), written so that this test reads it without a TOML parser of its own: each
/// `key = value` line's value is the first JSON value after the `=`.
fn manifest() -> Vec<Case> {
    let text = std::fs::read_to_string(corpus().join("MANIFEST.toml")).unwrap();
    let mut cases: Vec<Case> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if let Some(section) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
            cases.push(Case { section: section.to_owned(), keys: BTreeMap::new() });
            continue;
        }
        let (key, value) = line.split_once(" = ").unwrap_or_else(|| panic!("MANIFEST.toml line {}: {line}", n + 1));
        let value = serde_json::Deserializer::from_str(value)
            .into_iter::<Value>()
            .next()
            .unwrap_or_else(|| panic!("MANIFEST.toml line {}: no value", n + 1))
            .unwrap_or_else(|e| panic!("MANIFEST.toml line {}: {e}", n + 1));
        cases.last_mut().expect("a key before any [[section]]").keys.insert(key.trim().to_owned(), value);
    }
    cases
}

struct Run {
    status: Option<i32>,
    stdout: String,
    stderr: String,
    seconds: f64,
}

/// `skelbench check ARG` in `cwd`, killed after [`TIMEOUT`].
fn check(arg: &Path, cwd: &Path) -> Run {
    let start = Instant::now();
    let mut child = common::spawn_piped(Command::new(env!("CARGO_BIN_EXE_skelbench")).arg("check").arg(arg).current_dir(cwd));
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        out.read_to_end(&mut s).unwrap();
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        err.read_to_end(&mut s).unwrap();
        s
    });
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status.code();
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let stdout = String::from_utf8_lossy(&reader.join().unwrap()).into_owned();
    let stderr = String::from_utf8_lossy(&err_reader.join().unwrap()).into_owned();
    Run { status, stdout, stderr, seconds: start.elapsed().as_secs_f64() }
}

/// Every file under `dir`, with its size, so that a run that writes anything is caught.
fn listing(dir: &Path) -> Vec<(PathBuf, u64)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let e = e.unwrap();
            let meta = e.metadata().unwrap();
            if meta.is_dir() {
                stack.push(e.path());
            } else {
                files.push((e.path(), meta.len()));
            }
        }
    }
    files.sort();
    files
}

/// What every refused case must show: the status, one stderr line that starts with `file` and
/// holds every fragment, nothing on stdout, no panic.
fn judge(case: &Case, run: &Run, file: &str, failures: &mut Vec<String>) {
    let name = case.name();
    let mut fail = |why: String| failures.push(format!("{name}: {why}\n    stdout: {:?}\n    stderr: {:?}", run.stdout, run.stderr));
    if run.status != Some(case.status()) {
        fail(format!("exit status {:?}, expected {} ({:.1} s)", run.status, case.status(), run.seconds));
        return;
    }
    if run.stderr.contains("panicked") || run.stderr.contains("RUST_BACKTRACE") {
        fail("panicked".into());
    }
    if case.status() == 0 {
        if !run.stderr.is_empty() {
            fail("an accepted case wrote to stderr".into());
        }
        for e in case.expect() {
            if !run.stdout.contains(&e) {
                fail(format!("stdout lacks {e:?}"));
            }
        }
        return;
    }
    if !run.stdout.is_empty() {
        fail("a refused case wrote to stdout (partial output)".into());
    }
    let lines: Vec<&str> = run.stderr.lines().collect();
    if lines.len() != 1 {
        fail(format!("{} stderr lines, expected exactly one", lines.len()));
        return;
    }
    if !lines[0].starts_with(&format!("{file}: ")) {
        fail(format!("the message does not start with {file:?}"));
    }
    for e in case.expect() {
        if !lines[0].contains(&e) {
            fail(format!("the message lacks {e:?}"));
        }
    }
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skelbench-hostile-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The million-hole scene: the corpus's base scene with 1,000,000 `[[solid.holes]]` tables
/// (70 MB, too large to commit).
fn million_holes(dir: &Path) -> PathBuf {
    let base = std::fs::read_to_string(corpus().join("meshes/base/cube.toml")).unwrap();
    let (head, tail) = base.split_once("[material]").unwrap();
    let hole = "[[solid.holes]]\nshape = \"round\"\ncenter = [0.05, 0.025]\nradius = 0.01\n";
    let mut text = String::with_capacity(head.len() + tail.len() + hole.len() * 1_000_000 + 16);
    text.push_str(head);
    for _ in 0..1_000_000 {
        text.push_str(hole);
    }
    text.push_str("[material]");
    text.push_str(tail);
    let path = dir.join("million_holes.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn every_hostile_scene_is_refused_with_one_line_naming_the_field() {
    let cases: Vec<Case> = manifest().into_iter().filter(|c| c.section == "scene").collect();
    assert!(cases.len() >= 100, "only {} scene cases", cases.len());
    let scenes = corpus().join("scenes");
    let before = listing(&corpus());
    let cwd = temp_dir("scenes");
    let generated = temp_dir("generated");
    let mut failures = Vec::new();
    for case in &cases {
        let path = match (case.str("file"), case.str("generate")) {
            (Some(file), None) => scenes.join(file),
            (None, Some("million_holes")) => million_holes(&generated),
            (None, Some("endless")) if Path::new("/dev/zero").exists() => PathBuf::from("/dev/zero"),
            (None, Some("endless")) => continue,
            other => panic!("{}: neither a file nor a known generated case: {other:?}", case.name()),
        };
        let run = check(&path, &cwd);
        judge(case, &run, &path.display().to_string(), &mut failures);
        // the reader's own error names the field the manifest gives
        match (Scene::from_path(&path), case.str("field")) {
            (Ok(_), None) => {}
            (Ok(_), Some(field)) => failures.push(format!("{}: read, expected an error at {field}", case.name())),
            (Err(e), None) => failures.push(format!("{}: refused ({e}), expected to be accepted", case.name())),
            (Err(e), Some(field)) => {
                let ok = match field.strip_suffix("...") {
                    Some(prefix) => e.field().starts_with(prefix),
                    None => e.field() == field,
                };
                if !ok {
                    failures.push(format!("{}: field {:?}, expected {field:?}", case.name(), shown(e.field())));
                }
                if field != "file" && !e.to_string().contains(&skelbench_scene::error::shorten(field.trim_end_matches("..."), 240)) {
                    failures.push(format!("{}: the message does not name {field}: {e}", case.name()));
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&generated);
    assert!(listing(&cwd).is_empty(), "check wrote files: {:?}", listing(&cwd));
    let _ = std::fs::remove_dir_all(&cwd);
    assert_eq!(listing(&corpus()), before, "check wrote into the corpus");
    assert!(failures.is_empty(), "{} of {} scene cases wrong:\n{}", failures.len(), cases.len(), failures.join("\n"));
}

fn shown(field: &str) -> String {
    skelbench_scene::error::shorten(field, 80)
}

/// A temporary repository with the corpus's base scene `meshes/scenes/cube.toml`, its valid
/// render mesh and both references.
fn base_root(tag: &str) -> PathBuf {
    let root = temp_dir(tag);
    let base = corpus().join("meshes/base");
    std::fs::create_dir_all(root.join("meshes/scenes")).unwrap();
    std::fs::create_dir_all(root.join("meshes/cube/reference")).unwrap();
    std::fs::copy(base.join("cube.toml"), root.join("meshes/scenes/cube.toml")).unwrap();
    std::fs::copy(base.join("render_mesh.json"), root.join("meshes/cube/render_mesh.json")).unwrap();
    for load in ["push", "poke"] {
        std::fs::copy(base.join(format!("{load}.json")), root.join(format!("meshes/cube/reference/{load}.json"))).unwrap();
    }
    root
}

#[test]
fn the_corpus_base_is_valid() {
    let root = base_root("base");
    let run = check(Path::new("meshes/scenes/cube.toml"), &root);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert_eq!(run.stdout.trim(), "ok cube (0 holes, 2 loads); render mesh 8 vertices, 2 of 2 references fresh");
    let _ = std::fs::remove_dir_all(&root);
}

fn run_mesh_cases(section: &str, target: impl Fn(&Case) -> String) {
    let cases: Vec<Case> = manifest().into_iter().filter(|c| c.section == section).collect();
    assert!(cases.len() >= 20, "only {} {section} cases", cases.len());
    let dir = corpus().join("meshes").join(match section {
        "render_mesh" => "render",
        "volume_mesh" => "volume",
        _ => "reference",
    });
    let mut failures = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        let root = base_root(&format!("{section}-{i}"));
        let relative = target(case);
        std::fs::create_dir_all(root.join(&relative).parent().unwrap()).unwrap();
        std::fs::copy(dir.join(case.str("file").unwrap()), root.join(&relative)).unwrap();
        let before = listing(&root);
        let run = check(Path::new("meshes/scenes/cube.toml"), &root);
        judge(case, &run, &relative, &mut failures);
        if listing(&root) != before {
            failures.push(format!("{}: check wrote files", case.name()));
        }
        let _ = std::fs::remove_dir_all(&root);
    }
    assert!(failures.is_empty(), "{} of {} {section} cases wrong:\n{}", failures.len(), cases.len(), failures.join("\n"));
}

#[test]
fn every_hostile_render_mesh_is_refused_with_one_line() {
    run_mesh_cases("render_mesh", |_| "meshes/cube/render_mesh.json".to_owned());
}

#[test]
fn every_hostile_reference_is_refused_with_one_line() {
    run_mesh_cases("reference", |c| format!("meshes/cube/reference/{}.json", c.str("load").expect("load")));
}

#[test]
fn every_hostile_volume_mesh_is_refused_with_one_line() {
    run_mesh_cases("volume_mesh", |_| "meshes/cube/volume/h10mm.json".to_owned());
}

#[test]
fn the_corpus_base_volume_mesh_is_valid() {
    let root = base_root("base-volume");
    std::fs::create_dir_all(root.join("meshes/cube/volume")).unwrap();
    std::fs::copy(corpus().join("meshes/base/volume_h10mm.json"), root.join("meshes/cube/volume/h10mm.json")).unwrap();
    let run = check(Path::new("meshes/scenes/cube.toml"), &root);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(run.stdout.trim().ends_with("; 1 of 1 volume meshes fresh"), "{}", run.stdout);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn every_corpus_file_has_a_manifest_entry_and_every_entry_a_file() {
    let cases = manifest();
    for (section, dir, ext) in [("scene", "scenes", "toml"), ("render_mesh", "meshes/render", "json"), ("reference", "meshes/reference", "json"), ("volume_mesh", "meshes/volume", "json")] {
        let mut files: Vec<String> = std::fs::read_dir(corpus().join(dir))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|f| f.ends_with(ext))
            .collect();
        files.sort();
        let mut listed: Vec<String> =
            cases.iter().filter(|c| c.section == section).filter_map(|c| c.str("file").map(str::to_owned)).collect();
        listed.sort();
        assert_eq!(files, listed, "{dir} and the [[{section}]] entries of MANIFEST.toml differ");
    }
}
