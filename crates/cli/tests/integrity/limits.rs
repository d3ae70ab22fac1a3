//! The bounds of `crates/scene/src/limits.rs` as the commands apply them, and the output
//! folders `run` and `compare` refuse up front: each case asserts the exit code and the one
//! line on stderr.
//! - a scene at the schema's largest `render.vertices` is accepted, and a render mesh above the
//!   old 64 MiB cap is read; a load case whose reference would exceed its cap, and scene and
//!   load names too long for the file names made from them, are refused by `check`;
//! - a reference that is a symbolic link to itself is reported, not counted as missing;
//! - an indent reference whose displacement at the load point is not minus the depth (a render
//!   mesh permuted, the reference re-hashed without being permuted) is refused;
//! - `--out`: a name too long for `.NAME.partial-PID`, a symbolic link, a path under a file
//!   (`run` and `compare` alike), and a folder holding files tracked by git (or the committed
//!   example folder where git gives no answer) are refused with exit 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use serde_json::Value;
use skelbench_scene::limits;

use super::common::repo;
use super::{one_line, skelbench, text};

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skelbench-limits-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d.canonicalize().unwrap()
}

/// A temporary repository holding the suite's `box` scene with its render mesh and the
/// references of `loads`.
fn box_root(tag: &str, loads: &[&str]) -> PathBuf {
    let root = scratch(tag);
    let repo = repo();
    std::fs::create_dir_all(root.join("meshes/scenes")).unwrap();
    std::fs::create_dir_all(root.join("meshes/box/reference")).unwrap();
    std::fs::copy(repo.join("meshes/scenes/box.toml"), root.join("meshes/scenes/box.toml")).unwrap();
    std::fs::copy(repo.join("meshes/box/render_mesh.json"), root.join("meshes/box/render_mesh.json")).unwrap();
    for load in loads {
        let f = format!("meshes/box/reference/{load}.json");
        std::fs::copy(repo.join(&f), root.join(&f)).unwrap();
    }
    root
}

const ALL_LOADS: [&str; 4] = ["force_center", "force_edge", "indent_center", "indent_edge"];

/// The fast run: the box scene, the zero baseline, the shortest trajectory.
fn fast_run(root: &Path, out: &Path) -> Output {
    let args = [
        "run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--updates", "1000", "--warmup", "0",
        "--no-charts", "--quiet", "--out", out.to_str().unwrap(),
    ];
    skelbench(&args, root)
}

/// `box.toml` with `render.vertices` set to `vertices` and `edit` applied to the text.
fn box_scene(dir: &Path, file: &str, vertices: i64, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("meshes/scenes/box.toml")).unwrap();
    assert!(text.contains("vertices = 2000"), "box.toml's render.vertices changed");
    let text = edit(text.replace("vertices = 2000", &format!("vertices = {vertices}")));
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

// Render vertices, references, names.

#[test]
fn the_largest_render_vertices_with_the_depths_that_fit_is_accepted_and_one_more_depth_refused() {
    let dir = scratch("vertices");
    let most = limits::max_steps(limits::MAX_RENDER_VERTICES as u64);
    assert_eq!(most, 3, "the box's indent loads have 3 depths: this case assumes they fit at the maximum");
    let ok = box_scene(&dir, "big.toml", limits::MAX_RENDER_VERTICES, |t| t);
    let out = skelbench(&["check", ok.to_str().unwrap()], &dir);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).starts_with("ok big"), "{}", text(&out.stdout));

    // a fourth depth: the reference of that load case would exceed its cap
    let bad = box_scene(&dir, "deep.toml", limits::MAX_RENDER_VERTICES, |t| t.replacen("depths = [0.00025, 0.0005, 0.001]", "depths = [0.00025, 0.0005, 0.001, 0.002]", 1));
    let out = skelbench(&["check", bad.to_str().unwrap()], &dir);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert!(err.contains("loads[1].depths = 4 depths: at most 3 depths at render.vertices = 1000000"), "{err}");
    assert!(err.contains("limits::MAX_REFERENCE_VERTEX_STEPS"), "{err}");
    // the same depths at the committed vertex count are fine
    let fine = box_scene(&dir, "deep_small.toml", 2000, |t| t.replacen("depths = [0.00025, 0.0005, 0.001]", "depths = [0.00025, 0.0005, 0.001, 0.002]", 1));
    let out = skelbench(&["check", fine.to_str().unwrap()], &dir);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}

#[test]
fn a_render_mesh_above_the_old_64_mib_cap_is_read() {
    let root = box_root("big-mesh", &[]);
    let path = root.join("meshes/box/render_mesh.json");
    let mut bytes = std::fs::read(&path).unwrap();
    // JSON whitespace up to one byte over 64 MiB: the same mesh, a file the old cap refused
    let pad = (64usize << 20) + 1 - bytes.len();
    bytes.splice(1..1, std::iter::repeat_n(b' ', pad));
    assert!(bytes.len() as u64 > 64 << 20 && (bytes.len() as u64) < limits::MAX_RENDER_MESH_BYTES);
    std::fs::write(&path, &bytes).unwrap();
    let out = skelbench(&["check", "meshes/scenes/box.toml"], &root);
    let _ = std::fs::remove_dir_all(&root);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let vertices = serde_json::from_slice::<Value>(&std::fs::read(repo().join("meshes/box/render_mesh.json")).unwrap()).unwrap()["vertices"].as_array().unwrap().len();
    assert!(text(&out.stdout).contains(&format!("; render mesh {vertices} vertices, 0 of 4 references fresh")), "{}", text(&out.stdout));
}

#[test]
fn names_too_long_for_their_file_names_are_refused_in_one_line() {
    let dir = scratch("names");
    let at_limit = "s".repeat(limits::MAX_NAME_BYTES);
    let ok = box_scene(&dir, "named.toml", 2000, |t| format!("name = \"{at_limit}\"\n{t}"));
    let out = skelbench(&["check", ok.to_str().unwrap()], &dir);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));

    let long = "s".repeat(limits::MAX_NAME_BYTES + 1);
    let cases = [
        (box_scene(&dir, "long_name.toml", 2000, |t| format!("name = \"{long}\"\n{t}")), "name = "),
        (box_scene(&dir, "long_load.toml", 2000, |t| t.replacen("name = \"force_center\"", &format!("name = \"{long}\""), 1)), "loads[0].name = "),
        (box_scene(&dir, &format!("{long}.toml"), 2000, |t| t), "name = "),
    ];
    for (path, field) in cases {
        let out = skelbench(&["check", path.to_str().unwrap()], &dir);
        assert_eq!(out.status.code(), Some(2), "{}: {}", path.display(), text(&out.stderr));
        let err = one_line(&out);
        assert!(err.contains(&format!(": {field}\"")), "{err}");
        assert!(err.contains("at most 64 characters (limits::MAX_NAME_BYTES)"), "{err}");
    }
    // the 300 characters of the issue
    let path = box_scene(&dir, "n300.toml", 2000, |t| format!("name = \"{}\"\n{t}", "n".repeat(300)));
    let out = skelbench(&["check", path.to_str().unwrap()], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(one_line(&out).contains("(300 characters): at most 64 characters"), "{}", text(&out.stderr));
}

#[test]
fn every_registered_method_id_fits_the_file_names_made_from_it() {
    // `deform` names its files SCENE-LOAD-FAMILY-CONFIG-stepS.vtu: LONGEST_DERIVED_NAME counts
    // FAMILY-CONFIG at MAX_METHOD_ID_BYTES
    let registry = skelbench_builtins::registry();
    let mut longest = (0, String::new());
    for family in registry.families() {
        let factory = registry.factory(&family).unwrap();
        for config in factory.configurations() {
            let id = format!("{family}-{config}");
            assert!(id.len() <= limits::MAX_METHOD_ID_BYTES, "{id}: {} bytes", id.len());
            if id.len() > longest.0 {
                longest = (id.len(), id);
            }
        }
    }
    assert!(longest.0 > 0, "no method registered");
}

// References.

#[test]
fn a_reference_that_links_to_itself_is_reported_in_one_line() {
    let root = box_root("self-link", &["force_center"]);
    let link = root.join("meshes/box/reference/indent_center.json");
    std::os::unix::fs::symlink("indent_center.json", &link).unwrap();
    let out = skelbench(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert_eq!(
        err.trim_end(),
        "meshes/box/reference/indent_center.json: cannot read the reference: not a regular file (a symbolic link that leads to no file: a loop or a missing target)"
    );
    assert!(out.stdout.is_empty(), "{}", text(&out.stdout));
}

/// The render mesh with its vertices in reverse order (triangles, features and load points
/// renumbered: a valid mesh), and the references of `loads` re-hashed to it, displacements
/// left in the old order.
fn permute_mesh(root: &Path, loads: &[&str]) {
    let path = root.join("meshes/box/render_mesh.json");
    let mut mesh: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let n = mesh["vertices"].as_array().unwrap().len();
    let new = |i: &Value| Value::from(n - 1 - i.as_u64().unwrap() as usize);
    mesh["vertices"].as_array_mut().unwrap().reverse();
    for t in mesh["triangles"].as_array_mut().unwrap() {
        for i in t.as_array_mut().unwrap() {
            *i = new(i);
        }
    }
    for key in ["features", "load_points"] {
        for f in mesh[key].as_array_mut().unwrap() {
            f["vertex"] = new(&f["vertex"]);
        }
    }
    let bytes = serde_json::to_vec(&mesh).unwrap();
    std::fs::write(&path, &bytes).unwrap();
    let sha = skelbench_scene::sha256_hex(&bytes);
    for load in loads {
        let p = root.join(format!("meshes/box/reference/{load}.json"));
        let mut r: Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
        r["render_mesh"]["sha256"] = Value::from(sha.clone());
        std::fs::write(&p, serde_json::to_vec(&r).unwrap()).unwrap();
    }
}

#[test]
fn an_indent_reference_on_a_permuted_render_mesh_is_refused_in_one_line() {
    let root = box_root("permuted", &["force_center", "indent_center"]);
    // as committed: both fresh
    let out = skelbench(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("2 of 4 references fresh"), "{}", text(&out.stdout));

    permute_mesh(&root, &["force_center", "indent_center"]);
    let out = skelbench(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert!(err.starts_with("meshes/box/reference/indent_center.json: steps[0].displacement["), "{err}");
    assert!(err.contains("at the load point (render vertex") && err.contains("but the depth is 0.00025 m"), "{err}");
    assert!(err.contains("do not belong to this render mesh's vertices"), "{err}");
    // a force reference has no such check: only the indent case is refused
    assert!(!err.contains("force_center"), "{err}");
}

// --out.

#[test]
fn out_names_too_long_for_their_staging_sibling_are_refused_up_front() {
    let root = box_root("out-name", &ALL_LOADS);
    let long = root.join("reports").join("r".repeat(limits::MAX_OUT_NAME_BYTES + 1));
    let out = fast_run(&root, &long);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert!(err.contains(&format!("a folder name of {} bytes; at most {}", limits::MAX_OUT_NAME_BYTES + 1, limits::MAX_OUT_NAME_BYTES)), "{err}");
    assert!(err.contains(".NAME.partial-PID"), "{err}");
    // nothing written beside it
    assert!(std::fs::read_dir(root.join("reports")).map_or(true, |mut d| d.next().is_none()));

    // the longest name allowed runs, and compare reads and writes beside it
    let at_limit = root.join("reports").join("r".repeat(limits::MAX_OUT_NAME_BYTES));
    let out = fast_run(&root, &at_limit);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(at_limit.join("COMPLETE").is_file());
}

#[test]
fn out_links_and_paths_under_files_are_refused_by_run_and_compare_alike() {
    let root = box_root("out-kinds", &ALL_LOADS);
    let report = root.join("reports/r");
    let out = fast_run(&root, &report);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));

    // a symbolic link (to a folder): refused, the link and its target left as they are
    let target = root.join("elsewhere");
    std::fs::create_dir_all(&target).unwrap();
    let link = root.join("reports/link");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let out = fast_run(&root, &link);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert!(err.contains(&format!("--out {}: a symbolic link (to {}), which is not followed", link.display(), target.display())), "{err}");
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(std::fs::read_dir(&target).unwrap().next().is_none());
    let r = report.to_str().unwrap();
    let out = skelbench(&["compare", r, r, "--out", link.to_str().unwrap()], &root);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(one_line(&out).contains("a symbolic link"), "{}", text(&out.stderr));
    // named with a trailing slash, which resolves the link: still refused
    let slash = format!("{}/", link.display());
    let out = fast_run(&root, Path::new(&slash));
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(one_line(&out).contains("a symbolic link"), "{}", text(&out.stderr));
    assert!(std::fs::read_dir(&target).unwrap().next().is_none());

    // a regular file, and a path under one: exit 2 for both commands, the same line
    let file = root.join("reports/plain");
    std::fs::write(&file, "x").unwrap();
    let under = file.join("sub");
    for (path, said) in [(&file, "a file, not a folder"), (&under, &*format!("lies under {}, a file, not a folder", file.display()))] {
        let run = fast_run(&root, path);
        let compare = skelbench(&["compare", r, r, "--out", path.to_str().unwrap()], &root);
        for (what, out) in [("run", &run), ("compare", &compare)] {
            assert_eq!(out.status.code(), Some(2), "{what} {}: {}", path.display(), text(&out.stderr));
            let err = one_line(out);
            assert!(err.contains(&format!("--out {}: {said}", path.display())), "{what}: {err}");
        }
        assert_eq!(std::fs::read(&file).unwrap(), b"x");
    }
}

/// `git` with `args` in `dir`; false when git is not installed.
fn git(dir: &Path, args: &[&str]) -> bool {
    match Command::new("git").args(args).current_dir(dir).stdout(Stdio::null()).stderr(Stdio::null()).status() {
        Ok(s) => {
            assert!(s.success(), "git {args:?}");
            true
        }
        Err(_) => false,
    }
}

#[test]
fn a_run_never_rewrites_tracked_files() {
    let root = box_root("tracked", &ALL_LOADS);
    // a committed report folder, under another name than the example's
    let committed = root.join("reports/committed");
    std::fs::create_dir_all(&committed).unwrap();
    std::fs::write(committed.join("COMPLETE"), "complete\n").unwrap();
    std::fs::write(committed.join("summary.md"), "committed\n").unwrap();
    if !git(&root, &["init", "-q"]) {
        eprintln!("git not installed: the tracked-files case is covered by the fallback test");
        return;
    }
    assert!(git(&root, &["add", "reports/committed"]));
    let out = fast_run(&root, &committed);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert!(err.contains(&format!("--out {}: holds 2 file(s) tracked by git (such as reports/committed/COMPLETE)", committed.display())), "{err}");
    assert!(err.contains("--example"), "{err}");
    assert_eq!(std::fs::read_to_string(committed.join("summary.md")).unwrap(), "committed\n");
    // a relative --out naming it from inside it, the same
    let out = skelbench(
        &["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--updates", "1000", "--warmup", "0", "--no-charts", "--quiet", "--out", "."],
        &committed,
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(one_line(&out).contains("tracked by git"), "{}", text(&out.stderr));
    // a tracked folder deleted from the work tree is still refused (the run would recreate it)
    std::fs::remove_dir_all(&committed).unwrap();
    let out = fast_run(&root, &committed);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(one_line(&out).contains("tracked by git"), "{}", text(&out.stderr));
    assert!(!committed.exists());
    // an untracked folder beside it runs
    let out = fast_run(&root, &root.join("reports/new"));
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}

#[test]
fn without_git_the_committed_example_folder_is_refused() {
    let root = box_root("no-git", &ALL_LOADS);
    let example = root.join("reports/default-suite");
    std::fs::create_dir_all(&example).unwrap();
    let args = [
        "run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--updates", "1000", "--warmup", "0",
        "--no-charts", "--quiet", "--out", example.to_str().unwrap(),
    ];
    // no git on PATH
    let out = Command::new(env!("CARGO_BIN_EXE_skelbench")).args(args).current_dir(&root).env("PATH", "/nonexistent").stdin(Stdio::null()).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert!(err.contains(&format!("--out {}: is the committed example report folder (git gave no answer on its tracked files)", example.display())), "{err}");
    assert!(err.contains("regenerate the committed example reports/default-suite with --example (the whole suite)"), "{err}");
    assert!(std::fs::read_dir(&example).unwrap().next().is_none());
}
