//! The `skelbench` binary on the bad-scene fixtures, the good scenes, and synthetic suites with
//! fresh, stale and missing references.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{json, Value};
use skelbench_scene::inputs::{record, REFERENCE_INPUTS, RENDER_MESH_INPUTS};
use skelbench_scene::{LoadKind, RenderMesh, Scene};

mod common;
use common::repo;

fn skelbench(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skelbench")).args(args).current_dir(cwd).output().unwrap()
}


fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_bad_fixture_exits_2_with_one_line_naming_the_field() {
    let dir = repo().join("tests/fixtures/bad_scenes");
    let files = toml_files(&dir);
    assert!(files.len() >= 35);
    for path in files {
        let expect = std::fs::read_to_string(&path).unwrap().lines().next().unwrap().replace("# expect: ", "");
        let out = skelbench(&["check", path.to_str().unwrap()], &repo());
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{}: {err}", path.display());
        assert_eq!(err.lines().count(), 1, "{}: {err}", path.display());
        assert!(err.contains(&expect), "{}: {err} lacks {expect}", path.display());
        assert!(!err.contains("panicked"));
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn good_and_default_scenes_check_ok() {
    let mut args = vec!["check".to_owned()];
    for p in toml_files(&repo().join("tests/fixtures/good_scenes")) {
        args.push(p.to_str().unwrap().to_owned());
    }
    let out = skelbench(&args.iter().map(String::as_str).collect::<Vec<_>>(), &repo());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("ok explicit_everything (2 holes, 2 loads)"), "{stdout}");
    assert!(stdout.contains("ok minimal (0 holes, 1 loads)"), "{stdout}");

    let out = skelbench(
        &["check", "meshes/scenes/box.toml", "meshes/scenes/one_square_hole.toml", "meshes/scenes/two_round_holes.toml"],
        &repo(),
    );
    let stdout = text(&out.stdout);
    assert!(stdout.starts_with("ok box (0 holes, 4 loads)"), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("ok two_round_holes (2 holes, 4 loads)"), "{stdout}");
}

#[test]
fn one_bad_file_among_good_ones_exits_2_and_still_checks_the_rest() {
    let repo = repo();
    let out = skelbench(
        &["check", "tests/fixtures/bad_scenes/poisson_half.toml", "tests/fixtures/good_scenes/minimal.toml", "no/such.toml"],
        &repo,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stdout).contains("ok minimal"));
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 2, "{err}");
    assert!(err.lines().nth(1).unwrap().starts_with("no/such.toml: cannot read"), "{err}");
}

#[test]
fn help_documents_the_exit_codes() {
    for args in [vec!["--help"], vec!["run", "--help"], vec!["check", "--help"]] {
        let out = skelbench(&args, &repo());
        assert_eq!(out.status.code(), Some(0));
        let help = text(&out.stdout);
        assert!(help.contains("Exit codes:") && help.contains("stale") && help.contains("  2  bad input"), "{help}");
    }
    assert_eq!(skelbench(&["frobnicate"], &repo()).status.code(), Some(2));
}

/// The shared box fixture (`tests/fixtures/good_scenes/box_push_poke.toml`).
const SCENE: &str = include_str!("../../../tests/fixtures/good_scenes/box_push_poke.toml");

/// A temporary repository with `meshes/scenes/cube.toml`, its render mesh (the box's 8 corners
/// and 12 triangles) and fresh references of both loads.
struct Suite {
    root: PathBuf,
}

impl Suite {
    fn new(tag: &str) -> Suite {
        let root = std::env::temp_dir().join(format!("skelbench-cli-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("meshes/scenes")).unwrap();
        std::fs::create_dir_all(root.join("meshes/cube/reference")).unwrap();
        std::fs::write(root.join("meshes/scenes/cube.toml"), SCENE).unwrap();
        let suite = Suite { root };
        let scene = Scene::from_path(suite.root.join("meshes/scenes/cube.toml")).unwrap();
        let l = [0.1, 0.06, 0.05];
        let vertices: Vec<[f64; 3]> =
            (0..8).map(|c| [l[0] * (c & 1) as f64, l[1] * ((c >> 1) & 1) as f64, l[2] * ((c >> 2) & 1) as f64]).collect();
        let features: Vec<Value> =
            (0..8).map(|c| json!({"vertex": c, "kind": "box_corner", "hole": null, "position": vertices[c]})).collect();
        let mesh = json!({
            "format": "skelbench-render-mesh", "version": 2,
            "scene": {"name": "cube", "inputs": record(&scene, RENDER_MESH_INPUTS, None)},
            "vertices": vertices,
            "triangles": [[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 4, 2], [2, 4, 6],
                          [1, 3, 5], [3, 7, 5], [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7]],
            "triangle_surface": [0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5],
            "surfaces": ["box.bottom", "box.top", "box.x0", "box.x1", "box.y0", "box.y1"],
            "features": features, "target_vertices": 100, "mesh_size": 0.05
        });
        let mesh_path = suite.root.join("meshes/cube/render_mesh.json");
        std::fs::write(&mesh_path, mesh.to_string()).unwrap();
        let mesh = RenderMesh::read(&mesh_path).unwrap();
        for load in &scene.loads {
            let depths: Vec<Option<f64>> = match &load.kind {
                LoadKind::Force { .. } => vec![None],
                LoadKind::Indent { depths } => depths.iter().map(|&d| Some(d)).collect(),
            };
            let steps: Vec<Value> = depths
                .iter()
                .map(|d| {
                    let u: Vec<[f64; 3]> = mesh.vertices.iter().map(|v| [0.0, 0.0, -2e-4 * v.z / 0.05]).collect();
                    json!({"depth": d, "force": [0.0, 0.0, 2.0], "displacement": u, "peak_displacement": 2e-4})
                })
                .collect();
            let errors: Vec<Value> =
                steps.iter().map(|_| json!({"displacement_max": 2e-7, "displacement_rel": 1e-3, "force_rel": null})).collect();
            let reference = json!({
                "format": "skelbench-reference", "version": 2,
                "scene": {"name": "cube", "file": "meshes/scenes/cube.toml", "inputs": record(&scene, REFERENCE_INPUTS, Some(load))},
                "render_mesh": {"file": "render_mesh.json", "sha256": mesh.sha256, "vertices": 8},
                "load": {"name": load.name, "kind": load.kind.name(), "point": [0.05, 0.03]},
                "steps": steps,
                "error_estimate": {"method": "richardson", "levels": [], "steps": errors},
                "provenance": {}
            });
            std::fs::write(suite.root.join(format!("meshes/cube/reference/{}.json", load.name)), reference.to_string())
                .unwrap();
        }
        suite
    }
}

impl Drop for Suite {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.root);
    }
}

#[test]
fn run_tabulates_fresh_references_and_exits_0() {
    let suite = Suite::new("fresh");
    let out = skelbench(&["run", "--updates", "1000"], &suite.root.join("meshes"));
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(lines[0].starts_with("scene") && lines[0].contains("peak displacement (mm)"));
    let poke: Vec<&str> = lines.iter().find(|l| l.contains("poke")).unwrap().split_whitespace().collect();
    assert_eq!(poke, ["cube", "poke", "2", "8", "0.2000", "2.0000", "0.100", "ok"]);
    let out = skelbench(&["check", "meshes/scenes/cube.toml"], &suite.root);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("ok cube (0 holes, 2 loads); render mesh 8 vertices, 2 of 2 references fresh"));
}

#[test]
fn run_refuses_stale_and_missing_references_naming_the_command() {
    let suite = Suite::new("stale");
    let scene = suite.root.join("meshes/scenes/cube.toml");
    // a geometry change: the render mesh is stale
    std::fs::write(&scene, SCENE.replace("size = [0.1, 0.06, 0.05]", "size = [0.1, 0.06, 0.045]")).unwrap();
    let out = skelbench(&["run", "--root", suite.root.to_str().unwrap()], Path::new("/"));
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stdout).contains("stale render mesh"));
    assert!(text(&out.stderr).contains("regenerate with: python -m fem_reference run meshes/scenes/cube.toml"));
    let out = skelbench(&["check", "meshes/scenes/cube.toml"], &suite.root);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("render_mesh.json: stale: geometry changed (size[2]: 0.05 -> 0.045) since it was computed"), "{}", text(&out.stderr));
    // a material change: the render mesh stays fresh, every reference is stale, naming the field
    std::fs::write(&scene, SCENE.replace("poisson = 0.45", "poisson = 0.4")).unwrap();
    let out = skelbench(&["check", "meshes/scenes/cube.toml"], &suite.root);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(!err.contains("render_mesh.json"), "{err}");
    for load in ["push", "poke"] {
        assert!(
            err.contains(&format!("reference/{load}.json: stale: material changed (poisson: 0.45 -> 0.4) since it was computed; regenerate with `python -m fem_reference run meshes/scenes/cube.toml`")),
            "{err}"
        );
    }
    let out = skelbench(&["run", "--root", suite.root.to_str().unwrap()], Path::new("/"));
    assert_eq!(out.status.code(), Some(1));
    assert!(!text(&out.stdout).contains("stale render mesh"), "{}", text(&out.stdout));

    let suite = Suite::new("missing");
    std::fs::remove_file(suite.root.join("meshes/cube/reference/push.json")).unwrap();
    let out = skelbench(&["run", "--scene", "cube", "--updates", "1000"], &suite.root);
    assert_eq!(out.status.code(), Some(1));
    let stdout = text(&out.stdout);
    assert!(stdout.lines().any(|l| l.starts_with("cube") && l.contains("push") && l.ends_with("missing")), "{stdout}");
    assert!(stdout.lines().any(|l| l.contains("poke") && l.ends_with("ok")), "{stdout}");
    assert!(text(&out.stderr).contains("meshes/cube/reference/push.json: reference missing; compute it with `python -m fem_reference run meshes/scenes/cube.toml`"));
}

#[test]
fn run_exits_2_on_bad_input() {
    let suite = Suite::new("bad");
    std::fs::write(suite.root.join("meshes/scenes/broken.toml"), "schema = 1\n[solid\n").unwrap();
    let out = skelbench(&["run"], &suite.root);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("broken.toml: toml (line 2"), "{}", text(&out.stderr));
    let out = skelbench(&["run", "--scene", "nope"], &suite.root);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--scene nope"));
    std::fs::write(suite.root.join("meshes/cube/reference/poke.json"), "{\"format\": \"skelbench-reference\", \"version\": 7}").unwrap();
    let out = skelbench(&["run", "--scene", "cube", "--updates", "1000"], &suite.root);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stdout).lines().any(|l| l.contains("poke") && l.ends_with("invalid")));
    let out = skelbench(&["run"], Path::new("/"));
    assert_eq!(out.status.code(), Some(2));
}

/// A run never rewrites the committed example: without `--out` it writes a new
/// `reports/run-TIMESTAMP/`; only `--example` writes `reports/default-suite/`, and only for the
/// whole suite. The command in `run.json` names the program, not the path it ran from.
#[test]
fn a_run_writes_a_new_folder_and_only_example_writes_the_committed_one() {
    let suite = Suite::new("example");
    let out = skelbench(&["run", "--updates", "1000", "--no-charts", "--quiet"], &suite.root);
    assert_eq!(out.status.code(), Some(0), "{}{}", text(&out.stdout), text(&out.stderr));
    let names = || -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(suite.root.join("reports")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    };
    let first = names();
    assert_eq!(first.len(), 1, "{first:?}");
    assert!(first[0].starts_with("run-"), "{first:?}");
    let run = suite.root.join("reports").join(&first[0]);
    assert!(run.join("COMPLETE").exists());
    let info = std::fs::read_to_string(run.join("run.json")).unwrap();
    println!("{}", info.lines().find(|l| l.contains("\"command\"")).unwrap_or_default());
    assert!(info.contains("\"command\": \"skelbench run --updates 1000"), "{info}");

    let out = skelbench(&["run", "--example", "--scene", "cube"], &suite.root);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--example regenerates the committed example report of the whole suite"), "{}", text(&out.stderr));
    let out = skelbench(&["run", "--example", "--out", "elsewhere"], &suite.root);
    assert_eq!(out.status.code(), Some(2), "--example and --out together");

    let out = skelbench(&["run", "--example", "--updates", "1000", "--no-charts", "--quiet"], &suite.root);
    assert_eq!(out.status.code(), Some(0), "{}{}", text(&out.stdout), text(&out.stderr));
    assert!(suite.root.join("reports/default-suite/COMPLETE").exists(), "{:?}", names());
    assert!(names().iter().filter(|n| n.starts_with("run-")).count() == 1);
}
