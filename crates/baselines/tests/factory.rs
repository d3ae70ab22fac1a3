//! The factories through the suite's interface: configurations, unknown names, stale meshes.

mod common;

use common::scene;
use nalgebra::Vector3;
use skelbench_baselines::{GreenFactory, MassSpringFactory, GREEN_CONFIGURATIONS};
use skelbench_method::{MethodError, MethodFactory, ProbeLoad, ProbeState};
use skelbench_scene::{RenderMesh, Scene, SceneFiles};

#[test]
fn factories_offer_named_configurations_and_refuse_unknown_ones() {
    let (s, _, mesh) = scene("box");
    for f in [&GreenFactory as &dyn MethodFactory, &MassSpringFactory] {
        let configs = f.configurations();
        assert!(configs.len() >= 3, "{} offers a curve, not a point", f.name());
        match f.build(&s, &mesh, "no-such-config") {
            Err(MethodError::UnknownConfiguration { offered, .. }) => assert!(offered.contains(&configs[0])),
            other => panic!("expected UnknownConfiguration, got {:?}", other.err()),
        }
    }
    assert_eq!(GreenFactory.configurations(), GREEN_CONFIGURATIONS.map(String::from).to_vec());
}

#[test]
fn every_configuration_builds_and_updates_on_the_coarsest_scene() {
    let (s, _, mesh) = scene("box");
    let probe = ProbeState { point: s.loads[0].point, load: ProbeLoad::Force(Vector3::new(0.0, 0.0, -2.0)) };
    for (f, config) in [(&GreenFactory as &dyn MethodFactory, "p1-h10mm"), (&MassSpringFactory, "h10mm-cg50")] {
        let mut m = f.build(&s, &mesh, config).unwrap();
        let r = m.update(&probe).unwrap();
        assert_eq!(r.displacements.len(), mesh.vertices.len());
        assert!(r.displacements.iter().all(|u| u.iter().all(|x| x.is_finite())));
        let down = r.displacements.iter().map(|u| u.z).fold(0.0, f64::min);
        println!("{}/{config}: largest downward displacement {down:e} m, depth estimate {:e} m", f.name(), r.depth);
        assert!(down < 0.0 && r.depth > 0.0, "a downward force pushes the top face down");
        assert!(m.memory_bytes() > 0);
    }
}

#[test]
fn a_volume_mesh_of_another_scene_version_is_refused_as_stale() {
    let (s, files, mesh) = scene("box");
    let dir = std::env::temp_dir().join(format!("skelbench-baselines-stale-{}", std::process::id()));
    let scenes = dir.join("scenes");
    std::fs::create_dir_all(&scenes).unwrap();
    // A volume mesh depends on the geometry only: a longer block makes it stale (a comment or
    // a material change would not).
    let text = std::fs::read_to_string(&s.path).unwrap();
    assert!(text.contains("size = [0.10, 0.06, 0.06]"));
    let text = text.replace("size = [0.10, 0.06, 0.06]", "size = [0.11, 0.06, 0.06]");
    let path = scenes.join("box.toml");
    std::fs::write(&path, text).unwrap();
    let edited = Scene::from_path(&path).unwrap();
    let edited_files = SceneFiles::new(&path, &edited.name);
    std::fs::create_dir_all(edited_files.mesh_dir.join("volume")).unwrap();
    std::fs::copy(files.mesh_dir.join("volume/h10mm.json"), edited_files.mesh_dir.join("volume/h10mm.json")).unwrap();
    let _ = RenderMesh::read_for(&edited, &edited_files); // absent here; the volume mesh is checked on its own
    let err = GreenFactory.build(&edited, &mesh, "p1-h10mm").err().expect("stale mesh refused");
    let message = err.to_string();
    println!("{message}");
    assert!(matches!(err, MethodError::NotApplicable { .. }));
    assert!(message.contains("stale") && message.contains("python -m fem_reference volume"), "{message}");
    let missing = GreenFactory.build(&edited, &mesh, "p1-h5mm").err().expect("missing mesh refused").to_string();
    assert!(missing.contains("missing"), "{missing}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The suite's build of a local/global split after its configuration on one thread shares the
/// Green's functions (no second computation) and answers exactly as one computed alone: the
/// same force, depth and field, bit for bit, at force and depth loads and a contact move. A
/// build on another thread, or once the first model is dropped, computes its own.
#[test]
fn a_split_built_beside_its_configuration_shares_its_greens_functions_and_answers_the_same() {
    let (s, _, mesh) = scene("box");
    let (x, y) = (0.5 * s.solid.size.x, 0.5 * s.solid.size.y);
    let probes = [
        ProbeState { point: nalgebra::Point2::new(x, y), load: ProbeLoad::Force(Vector3::new(0.0, 0.0, -1.0)) },
        ProbeState { point: nalgebra::Point2::new(x, y), load: ProbeLoad::Depth(1e-3) },
        ProbeState { point: nalgebra::Point2::new(x + 0.004, y - 0.002), load: ProbeLoad::Depth(5e-4) },
    ];
    let first = GreenFactory.build(&s, &mesh, "p1-h10mm").unwrap();
    assert!(!first.shares_precompute(), "the first of a group computes");
    let mut shared = GreenFactory.build(&s, &mesh, "p1-h10mm-hertz").unwrap();
    assert!(shared.shares_precompute(), "the split built next on this thread shares the Green's functions");
    let other_thread = std::thread::scope(|t| t.spawn(|| GreenFactory.build(&s, &mesh, "p1-h10mm-hertz").unwrap().shares_precompute()).join().unwrap());
    assert!(!other_thread, "a build on another thread computes its own");
    let mut alone = GreenFactory.build_green(&s, &mesh, "p1-h10mm-hertz").unwrap();
    assert!(!skelbench_method::Method::shares_precompute(&alone));
    assert_eq!(shared.memory_bytes(), skelbench_method::Method::memory_bytes(&alone), "a shared model counts what it holds");
    assert_eq!(shared.build_work(), skelbench_method::Method::build_work(&alone), "and the computation's counted work");
    for p in &probes {
        let a = shared.update(p).unwrap();
        let (fa, da, ua) = (a.force, a.depth, a.displacements.to_vec());
        let b = skelbench_method::Method::update(&mut alone, p).unwrap();
        assert_eq!((fa, da), (b.force, b.depth), "at {p:?}");
        assert!(ua.iter().zip(b.displacements).all(|(u, v)| u == v), "the field at {p:?}");
    }
    assert_eq!(GreenFactory.precompute_group("p1-h10mm-hertz").as_deref(), Some("p1-h10mm"));
    assert_eq!(GreenFactory.precompute_group("p1-h10mm").as_deref(), Some("p1-h10mm"));
    drop((first, shared));
    let after = GreenFactory.build(&s, &mesh, "p1-h10mm-hertz").unwrap();
    assert!(!after.shares_precompute(), "once both are dropped, nothing is held to share");
}
