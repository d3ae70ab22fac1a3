//! Every file in `tests/fixtures/bad_scenes/` must be refused with a one-line message naming the
//! field its first line declares (`# expect: FIELD_PATH`). The Python reader runs the same
//! fixtures (`fem_reference/tests/test_scene.py`).

use std::path::PathBuf;

use skelbench_scene::Scene;

fn fixtures(dir: &str) -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures").join(dir);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap_or_else(|e| panic!("{}: {e}", root.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

fn expected_field(path: &PathBuf) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let first = text.lines().next().unwrap_or("");
    first
        .strip_prefix("# expect: ")
        .unwrap_or_else(|| panic!("{}: first line must be `# expect: FIELD_PATH`", path.display()))
        .trim()
        .to_owned()
}

#[test]
fn every_bad_scene_is_refused_naming_its_field() {
    let files = fixtures("bad_scenes");
    assert!(files.len() >= 35, "only {} bad-scene fixtures", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let field = expected_field(path);
        match Scene::from_path(path) {
            Ok(_) => failures.push(format!("{}: parsed, expected an error at {field}", path.display())),
            Err(e) => {
                let message = e.to_string();
                if message.contains('\n') {
                    failures.push(format!("{}: message is not one line: {message:?}", path.display()));
                }
                if e.field() != field {
                    failures.push(format!("{}: field {:?}, expected {field:?}: {message}", path.display(), e.field()));
                }
                if !message.contains(&field) {
                    failures.push(format!("{}: message does not name {field}: {message}", path.display()));
                }
                if !message.starts_with(&path.display().to_string()) {
                    failures.push(format!("{}: message does not start with the file: {message}", path.display()));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{} of {} fixtures wrong:\n{}", failures.len(), files.len(), failures.join("\n"));
}

#[test]
fn every_good_scene_parses() {
    let files = fixtures("good_scenes");
    assert!(!files.is_empty());
    for path in &files {
        if let Err(e) = Scene::from_path(path) {
            panic!("{e}");
        }
    }
}

#[test]
fn messages_show_value_and_rule() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/bad_scenes");
    let e = Scene::from_path(root.join("poisson_half.toml")).unwrap_err();
    assert!(e.to_string().ends_with("material.poisson = 0.5: must lie in the open interval (-1, 0.5)"), "{e}");
    let e = Scene::from_path(root.join("size_nan.toml")).unwrap_err();
    assert!(e.to_string().ends_with("solid.size[0] = nan: must be finite"), "{e}");
    let e = Scene::from_path(root.join("hole_square_with_radius.toml")).unwrap_err();
    assert!(e.to_string().ends_with("solid.holes[0].radius: unknown key (a square hole takes `side`, not `radius`)"), "{e}");
    let e = Scene::from_path(root.join("toml_syntax_error.toml")).unwrap_err();
    assert!(e.to_string().contains(": toml (line "), "{e}");
}
