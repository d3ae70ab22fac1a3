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

/// The fixture's optional second line `# message: TEXT`: a part of the message it must get (the
/// same in both readers; `fem_reference/tests/test_scene.py` checks it too).
fn expected_message(path: &PathBuf) -> Option<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().nth(1).and_then(|l| l.strip_prefix("# message: ")).map(str::to_owned)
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
                if let Some(wanted) = expected_message(path) {
                    if !message.contains(&wanted) {
                        failures.push(format!("{}: message lacks {wanted:?}: {message}", path.display()));
                    }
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

/// The messages of issue 16: an exact `min_wall` shows the difference (not "0.01 is less than
/// 0.01"), tangent circles are a touch (an overlap), not a thin wall, and a trailing space in a
/// load name is visible.
#[test]
fn wall_touch_and_name_messages_say_what_is_true() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/bad_scenes");
    let e = Scene::from_path(root.join("hole_wall_exactly_min_wall.toml")).unwrap_err().to_string();
    assert!(
        e.contains(
            "thin wall: 0.009999999999999998 m to the box face x0 is less than solid.min_wall = 0.01 \
             (short by 1.73472348e-18 m, from rounding in the floating-point arithmetic of the coordinates)"
        ),
        "{e}"
    );
    let e = Scene::from_path(root.join("holes_tangent_round_round.toml")).unwrap_err().to_string();
    assert!(
        e.contains("touches solid.holes[0] (tangent: the gap 3.46944695e-18 m is zero to within rounding); touching holes overlap"),
        "{e}"
    );
    assert!(!e.contains("thin wall"), "{e}");
    let e = Scene::from_path(root.join("load_name_trailing_space.toml")).unwrap_err().to_string();
    assert!(e.ends_with("loads[0].name = \"force_center \": must match [a-z0-9_]+"), "{e}");
}
