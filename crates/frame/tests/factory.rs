//! The frame-skeleton through the suite's common interface (`skelbench-method`).

use nalgebra::Point2;
use skelbench_frame::{FrameFactory, PRESETS};
use skelbench_method::{MethodError, MethodFactory, ProbeLoad, ProbeState};
use skelbench_scene::{RenderMesh, Scene, SceneFiles};

fn scene(name: &str) -> (Scene, RenderMesh) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../meshes/scenes");
    let scene = Scene::from_path(root.join(format!("{name}.toml"))).unwrap();
    let files = SceneFiles::new(&scene.path, &scene.name);
    let mesh = RenderMesh::read_for(&scene, &files).unwrap();
    (scene, mesh)
}

#[test]
fn factory_offers_the_presets_and_refuses_unknown_ones() {
    let f = FrameFactory;
    assert_eq!(f.name(), "frame");
    assert_eq!(f.configurations(), PRESETS.map(String::from).to_vec());
    let (s, m) = scene("box");
    match f.build(&s, &m, "literal") {
        Err(MethodError::UnknownConfiguration { config, .. }) => assert_eq!(config, "literal"),
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("an unknown configuration was accepted"),
    }
}

#[test]
fn factory_method_updates_like_the_model() {
    let (s, m) = scene("one_square_hole");
    let mut built = FrameFactory.build(&s, &m, "corrected").unwrap();
    let probe = ProbeState { point: Point2::new(0.05, 0.03), load: ProbeLoad::Depth(5e-4) };
    let via_trait = built.update(&probe).unwrap().displacements.to_vec();
    let mut direct = skelbench_frame::FrameSkeleton::from_render_mesh(&s, &m, skelbench_frame::Options::corrected()).unwrap();
    let direct = direct.update(&probe).unwrap().displacements.to_vec();
    assert_eq!(via_trait.len(), m.vertices.len());
    assert_eq!(via_trait, direct);
    assert!(built.memory_bytes() > 0);
    // The counted work through the interface: the first update moved the contact (a rebuild),
    // the second is steady and counts less; the build counts something.
    let moved = built.work().expect("the frame counts its work");
    built.update(&probe).unwrap();
    let steady = built.work().expect("the frame counts its work");
    assert!(moved.flops > steady.flops && steady.flops > 0 && steady.bytes() > 0, "{moved:?} {steady:?}");
    assert_eq!(steady, direct_steady(&s, &m, &probe));
    assert!(built.build_work().expect("the frame counts its build").flops > 0);
    let bad = built.update(&ProbeState { point: Point2::new(0.05, 0.03), load: ProbeLoad::Depth(-1.0) });
    assert!(matches!(bad, Err(MethodError::BadProbe { .. })), "negative depth gives BadProbe");
}

/// The steady update's counted work of the model itself, at `probe`.
fn direct_steady(s: &Scene, m: &RenderMesh, probe: &ProbeState) -> skelbench_method::Work {
    let mut model = skelbench_frame::FrameSkeleton::from_render_mesh(s, m, skelbench_frame::Options::corrected()).unwrap();
    model.update(probe).unwrap();
    model.update(probe).unwrap();
    model.work()
}
