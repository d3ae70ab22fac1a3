//! Faults (issue 6, item 5): one method or scene failing does not stop the suite, and every
//! failure is reported. A faulty method family whose configurations fail in each way a method
//! can (an error at build, a panic at build, a panic in an update, non-finite outputs) runs in
//! one suite with the zero baseline, on the default suite's `box` scene and on a valid scene
//! that has no render mesh or references; the zero baseline's results on `box` must be complete,
//! and each fault must appear as a failure of its own configuration and stage.

use std::path::PathBuf;

use nalgebra::Vector3;
use skelbench_suite::{suite, Registry, SceneInput, Settings, TrajectorySpec};
use skelbench_method::{Method, MethodError, MethodFactory, ProbeState, Response};
use skelbench_scene::{RenderMesh, Scene};

struct Faulty;

const CONFIGS: [&str; 4] = ["build-error", "build-panic", "update-panic", "nan"];

struct Broken {
    panic: bool,
    u: Vec<Vector3<f64>>,
}

impl Method for Broken {
    fn update(&mut self, _probe: &ProbeState) -> Result<Response<'_>, MethodError> {
        if self.panic {
            panic!("faulty/update-panic: deliberate panic in an update");
        }
        Ok(Response { force: Vector3::repeat(f64::NAN), depth: f64::NAN, displacements: &self.u })
    }
    fn memory_bytes(&self) -> usize {
        0
    }
}

impl MethodFactory for Faulty {
    fn name(&self) -> &str {
        "faulty"
    }
    fn configurations(&self) -> Vec<String> {
        CONFIGS.map(String::from).to_vec()
    }
    fn build(&self, _scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        match config {
            "build-error" => Err(MethodError::Failed { method: "faulty".into(), cause: "deliberate build error".into() }),
            "build-panic" => panic!("faulty/build-panic: deliberate panic in a build"),
            _ => Ok(Box::new(Broken { panic: config == "update-panic", u: vec![Vector3::repeat(f64::NAN); mesh.vertices.len()] })),
        }
    }
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

fn input(path: PathBuf) -> SceneInput {
    let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    SceneInput::read(scene, &path)
}

#[test]
fn failing_methods_and_scenes_are_reported_and_the_rest_of_the_suite_runs() {
    // a valid scene without render mesh or references (nothing lies beside the corpus scenes)
    let orphan = repo().join("tests/fixtures/hostile/scenes/accepted_crlf_line_ends.toml");
    let inputs = vec![input(orphan), input(repo().join("meshes/scenes/box.toml"))];
    let registry = Registry::new().with(Faulty).with(skelbench_method::zero::ZeroFactory);
    let entries = suite::select(&registry, &[], &[]).unwrap();
    let settings = Settings {
        trajectory: TrajectorySpec { updates: 1000, warmup: 0, hold: 1000, rounds: 1 },
        sweep_points: 2,
        progress: false,
        ..Settings::default()
    };
    let result = suite::run(&inputs, &entries, &settings);

    assert_eq!(result.scenes.len(), 2, "both scenes are in the result");
    let orphan = &result.scenes[0];
    assert!(!orphan.failures.is_empty(), "the scene without a render mesh records no failure");
    assert!(orphan.failures.iter().all(|f| !f.cause.is_empty()));

    let boxed = result.scenes.iter().find(|s| s.scene == "box").unwrap();
    let method = |label: &str| boxed.methods.iter().find(|m| m.label == label).unwrap_or_else(|| panic!("no row for {label}"));
    // the zero baseline ran completely: every step of every load has its vertex error
    let zero = method("zero/field");
    assert!(zero.failures.is_empty(), "{:?}", zero.failures);
    assert_eq!(zero.loads.len(), 4);
    assert!(zero.loads.iter().all(|l| !l.steps.is_empty() && l.steps.iter().all(|s| s.field.is_some())));
    assert!(zero.timing.is_some());
    // every fault is a failure of its own configuration, at its stage, with its cause
    for (config, stage, cause) in [
        ("build-error", "build", "deliberate build error"),
        ("build-panic", "build", "deliberate panic in a build"),
        ("update-panic", "update", "deliberate panic in an update"),
    ] {
        let m = method(&format!("faulty/{config}"));
        assert!(
            m.failures.iter().any(|f| f.stage.name() == stage && f.cause.contains(cause)),
            "faulty/{config}: no {stage} failure naming {cause:?}: {:?}",
            m.failures
        );
    }
    let nan = method("faulty/nan");
    assert!(!nan.failures.is_empty(), "non-finite outputs were not recorded as a failure");
    assert!(nan.loads.iter().flat_map(|l| &l.steps).all(|s| s.failure.is_some()), "a non-finite step without its failure");
}

/// A vertices file skelbench cannot write (here its folder is a file) is skelbench's failure,
/// at stage [`suite::IO_STAGE`] with the file and the system's reason: never one of the method's
/// stages, which would score it as the method's fault (issue 16, item 5).
#[test]
fn a_vertices_file_that_cannot_be_written_is_not_the_methods_failure() {
    let dir = std::env::temp_dir().join(format!("skelbench-hostile-io-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // `vertices` is a file: nothing can be written under it.
    std::fs::write(dir.join("vertices"), "not a folder").unwrap();
    let inputs = vec![input(repo().join("meshes/scenes/box.toml"))];
    let registry = Registry::new().with(skelbench_method::zero::ZeroFactory);
    let entries = suite::select(&registry, &[], &[]).unwrap();
    let settings = Settings {
        trajectory: TrajectorySpec { updates: 1000, warmup: 0, hold: 1000, rounds: 1 },
        sweep_points: 2,
        timing: false,
        vertices_dir: Some(dir.clone()),
        progress: false,
        ..Settings::default()
    };
    let result = suite::run(&inputs, &entries, &settings);
    let zero = &result.scenes[0].methods[0];
    assert!(!zero.failures.is_empty());
    for f in &zero.failures {
        assert_eq!(f.stage.name(), suite::IO_STAGE, "{f:?}");
        assert!(f.cause.starts_with(&dir.join("vertices").display().to_string()) && f.cause.contains(": cannot write: "), "{}", f.cause);
    }
    assert!(zero.loads.iter().all(|l| l.steps.iter().all(|s| s.failure.is_none())), "a step scored as failed");
    assert_eq!(std::fs::read_to_string(dir.join("vertices")).unwrap(), "not a folder");
    std::fs::remove_dir_all(&dir).unwrap();
}
