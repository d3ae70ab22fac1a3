//! `skelbench check --resolved`: the validated scene, every default filled in, as versioned JSON
//! on stdout (what `fem_reference/fem_reference/scene.py` reads), and a refused scene's exit 2,
//! one line on stderr and error document on stdout.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{json, Value};
use skelbench_scene::Scene;

mod common;
use common::repo;

fn skelbench(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skelbench")).args(args).current_dir(cwd).output().unwrap()
}


fn document(out: &Output) -> Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {out:?}"))
}

#[test]
fn a_scene_is_written_with_every_default_filled_in() {
    let path = "tests/fixtures/good_scenes/minimal.toml";
    let out = skelbench(&["check", "--resolved", path], &repo());
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    assert!(out.stderr.is_empty(), "{out:?}");
    let doc = document(&out);
    let sha = skelbench_scene::sha256_hex(&std::fs::read(repo().join(path)).unwrap());
    // minimal.toml sets only schema, solid.size, material.young and poisson, probe.radius,
    // render.vertices and one force load: the rest is SCHEMA.md's defaults
    assert_eq!(
        doc,
        json!({
            "format": "skelbench-resolved-scene",
            "version": 1,
            "schema": 1,
            "units": {"length": "m", "force": "N", "young": "Pa", "mass": "kg", "density": "kg/m^3"},
            "file": path,
            "sha256": sha,
            "name": "minimal",
            "description": "",
            "solid": {"size": [0.08, 0.04, 0.03], "min_wall": 0.001, "holes": []},
            "material": {"young": 1.0e6, "poisson": 0.3, "density": 1100.0},
            "support": {"clamped": ["bottom"]},
            "probe": {"radius": 0.004, "mass": 1.0},
            "render": {"vertices": 100},
            "reference": {"h_probe": 0.004 / 8.0, "h_wall": 0.001 / 4.0, "h_max": 0.03 / 10.0, "grading": 0.2},
            "loads": [{"name": "press", "kind": "force", "point": [0.04, 0.02], "force": [0.0, 0.0, -1.0]}],
            "limits": {
                "name_bytes": 64,
                "min_render_vertices": 100,
                "max_render_vertices": 1_000_000,
                "render_mesh_bytes": skelbench_scene::limits::MAX_RENDER_MESH_BYTES,
                "reference_bytes": 256u64 << 20,
                "volume_mesh_bytes": 256u64 << 20,
            },
        })
    );
}

#[test]
fn every_scene_of_the_suite_reads_back_to_the_rust_values_bit_for_bit() {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(repo().join("meshes/scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.push(repo().join("tests/fixtures/good_scenes/all_fields.toml"));
    for path in paths {
        let out = skelbench(&["check", "--resolved", path.to_str().unwrap()], &repo());
        assert_eq!(out.status.code(), Some(0), "{out:?}");
        let doc = document(&out);
        let scene = Scene::from_path(&path).unwrap();
        assert_eq!(out.stdout, skelbench_scene::resolved::resolved_json(&scene).into_bytes(), "{}", path.display());
        let bits = |v: &Value| v.as_f64().unwrap().to_bits();
        assert_eq!(bits(&doc["material"]["poisson"]), scene.material.poisson.to_bits());
        assert_eq!(bits(&doc["reference"]["h_max"]), scene.reference.h_max.to_bits());
        for (h, hole) in doc["solid"]["holes"].as_array().unwrap().iter().zip(&scene.solid.holes) {
            assert_eq!(bits(&h["center"][0]), hole.center.x.to_bits());
            assert_eq!(h["shape"], hole.shape.name());
        }
        assert_eq!(doc["loads"].as_array().unwrap().len(), scene.loads.len());
    }
}

#[test]
fn explicit_values_are_kept() {
    let out = skelbench(&["check", "--resolved", "tests/fixtures/good_scenes/all_fields.toml"], &repo());
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let doc = document(&out);
    assert_eq!(doc["name"], "explicit_everything");
    assert_eq!(doc["support"]["clamped"], json!(["bottom", "x0", "x1"]));
    assert_eq!(doc["reference"]["h_wall"], 0.001);
    assert_eq!(doc["loads"][0]["force"], json!([0.5, -0.25, -3.0]));
    assert_eq!(doc["loads"][1]["depths"], json!([0.001, 0.002, 0.006]));
    assert!(doc["loads"][1].get("force").is_none());
}

#[test]
fn a_bad_scene_exits_2_with_the_one_line_of_check() {
    let path = "tests/fixtures/bad_scenes/poisson_half.toml";
    let plain = skelbench(&["check", path], &repo());
    let out = skelbench(&["check", "--resolved", path], &repo());
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let stderr = String::from_utf8(out.stderr.clone()).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert_eq!(stderr, String::from_utf8(plain.stderr).unwrap());
    assert_eq!(
        stderr.trim_end(),
        format!("{path}: material.poisson = 0.5: must lie in the open interval (-1, 0.5)")
    );
    assert_eq!(
        document(&out),
        json!({
            "format": "skelbench-scene-error",
            "version": 1,
            "file": path,
            "field": "material.poisson",
            "message": "material.poisson = 0.5: must lie in the open interval (-1, 0.5)",
        })
    );
}

#[test]
fn every_bad_fixture_gives_the_same_line_and_its_field() {
    let dir = repo().join("tests/fixtures/bad_scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let p = path.to_str().unwrap();
        let plain = skelbench(&["check", p], &repo());
        let out = skelbench(&["check", "--resolved", p], &repo());
        assert_eq!(out.status.code(), Some(2), "{out:?}");
        assert_eq!(out.stderr, plain.stderr, "{p}");
        let expect = std::fs::read_to_string(&path).unwrap().lines().next().unwrap().replace("# expect: ", "");
        let doc = document(&out);
        assert_eq!(doc["field"], expect.trim(), "{p}");
        let line = format!("{}: {}\n", doc["file"].as_str().unwrap(), doc["message"].as_str().unwrap());
        assert_eq!(line.as_bytes(), out.stderr.as_slice(), "{p}");
        n += 1;
    }
    assert!(n >= 35);
}

#[test]
fn a_missing_file_and_a_path_like_an_option() {
    let out = skelbench(&["check", "--resolved", "no/such/scene.toml"], &repo());
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert_eq!(document(&out)["field"], "file");
    let out = skelbench(&["check", "--resolved", "--", "-x.toml"], &repo());
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert_eq!(document(&out)["file"], "-x.toml");
}

#[test]
fn resolved_takes_one_scene_and_not_inputs() {
    let out = skelbench(
        &["check", "--resolved", "meshes/scenes/box.toml", "meshes/scenes/one_round_hole.toml"],
        &repo(),
    );
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("exactly one"), "{out:?}");
    let out = skelbench(&["check", "--resolved", "--inputs", "meshes/scenes/box.toml"], &repo());
    assert_eq!(out.status.code(), Some(2), "{out:?}");
}

#[test]
fn help_documents_resolved() {
    let out = skelbench(&["check", "--help"], &repo());
    let help = String::from_utf8(out.stdout).unwrap();
    assert!(help.contains("--resolved"), "{help}");
    assert!(help.contains("skelbench-resolved-scene"), "{help}");
    assert!(help.contains("--inputs"), "{help}");
}
