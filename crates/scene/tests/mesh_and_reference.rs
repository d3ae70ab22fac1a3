//! Render-mesh and reference readers on a synthetic scene written to a temporary folder: valid
//! files read, every kind of defect is refused naming its field, and results go stale when an
//! input they depend on changes (the render mesh on the geometry, not on the material; a
//! reference on both, and on the render mesh).

use std::path::{Path, PathBuf};

use serde_json::{json, Value};
use skelbench_scene::inputs::{record, REFERENCE_INPUTS, RENDER_MESH_INPUTS};
use skelbench_scene::reference::StaleInput;
use skelbench_scene::{Reference, ReferenceError, RenderMesh, RenderMeshError, Scene, SceneFiles};

/// The shared box fixture (`tests/fixtures/good_scenes/box_push_poke.toml`).
const SCENE: &str = include_str!("../../../tests/fixtures/good_scenes/box_push_poke.toml");

/// The 8 corners of the box in feature order, and its 12 outward triangles.
fn box_mesh(l: [f64; 3], inputs: &Value) -> Value {
    let vertices: Vec<[f64; 3]> = (0..8)
        .map(|c| [l[0] * (c & 1) as f64, l[1] * ((c >> 1) & 1) as f64, l[2] * ((c >> 2) & 1) as f64])
        .collect();
    let triangles = [
        [0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 4, 2], [2, 4, 6],
        [1, 3, 5], [3, 7, 5], [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7],
    ];
    let features: Vec<Value> = (0..8)
        .map(|c| json!({"vertex": c, "kind": "box_corner", "hole": null, "position": vertices[c]}))
        .collect();
    json!({
        "format": "skelbench-render-mesh", "version": 2,
        "scene": {"name": "synthetic", "inputs": inputs},
        "vertices": vertices, "triangles": triangles,
        "triangle_surface": [0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5],
        "surfaces": ["box.bottom", "box.top", "box.x0", "box.x1", "box.y0", "box.y1"],
        "features": features, "target_vertices": 100, "mesh_size": 0.05
    })
}

fn reference(scene: &Scene, mesh: &RenderMesh, load: &str) -> Value {
    let l = scene.load(load).unwrap();
    let depths: Vec<Option<f64>> = match &l.kind {
        skelbench_scene::LoadKind::Force { .. } => vec![None],
        skelbench_scene::LoadKind::Indent { depths } => depths.iter().map(|&d| Some(d)).collect(),
    };
    let steps: Vec<Value> = depths
        .iter()
        .enumerate()
        .map(|(s, d)| {
            let u: Vec<[f64; 3]> = mesh.vertices.iter().map(|v| [0.0, 0.0, -1e-4 * (s + 1) as f64 * v.z / 0.05]).collect();
            json!({"depth": d, "force": [0.0, 0.0, 1.5 * (s + 1) as f64], "displacement": u,
                   "peak_displacement": 1e-4 * (s + 1) as f64, "contact_nodes": 3})
        })
        .collect();
    let errors: Vec<Value> = steps.iter().map(|_| json!({"displacement_max": 1e-7, "displacement_rel": 1e-3, "force_rel": null, "observed_order": 2.0})).collect();
    json!({
        "format": "skelbench-reference", "version": 2,
        "scene": {"name": scene.name, "file": "meshes/scenes/synthetic.toml", "inputs": record(scene, REFERENCE_INPUTS, Some(l))},
        "render_mesh": {"file": "render_mesh.json", "sha256": mesh.sha256, "vertices": mesh.vertices.len()},
        "load": {"name": load, "kind": l.kind.name(), "point": [0.05, 0.03]},
        "steps": steps,
        "error_estimate": {"method": "richardson", "levels": [{"h_scale": 2.0, "nodes": 10, "dofs": 30, "elements": 5}], "steps": errors},
        "provenance": {"element": "P2 tetrahedron", "element_order": 2, "gmsh": "4.15.2", "solver": {"name": "pyamg"}}
    })
}

struct Suite {
    dir: PathBuf,
}

impl Suite {
    fn new(tag: &str) -> Suite {
        let dir = std::env::temp_dir().join(format!("skelbench-scene-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("meshes/scenes")).unwrap();
        std::fs::create_dir_all(dir.join("meshes/synthetic/reference")).unwrap();
        std::fs::write(dir.join("meshes/scenes/synthetic.toml"), SCENE).unwrap();
        let suite = Suite { dir };
        let scene = suite.scene();
        suite.write_mesh(&box_mesh([0.1, 0.06, 0.05], &record(&scene, RENDER_MESH_INPUTS, None)));
        let mesh = RenderMesh::read(suite.files().render_mesh()).unwrap();
        for load in ["push", "poke"] {
            suite.write_reference(load, &reference(&scene, &mesh, load));
        }
        suite
    }

    fn scene_path(&self) -> PathBuf {
        self.dir.join("meshes/scenes/synthetic.toml")
    }

    fn scene(&self) -> Scene {
        Scene::from_path(self.scene_path()).unwrap()
    }

    fn files(&self) -> SceneFiles {
        SceneFiles::new(self.scene_path(), "synthetic")
    }

    fn write_mesh(&self, v: &Value) {
        write_json(&self.files().render_mesh(), v);
    }

    fn write_reference(&self, load: &str, v: &Value) {
        write_json(&self.files().reference(load), v);
    }
}

impl Drop for Suite {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn write_json(path: &Path, v: &Value) {
    std::fs::write(path, serde_json::to_string_pretty(v).unwrap()).unwrap();
}

fn mesh_error(mutate: impl FnOnce(&mut Value)) -> RenderMeshError {
    let mut v = box_mesh([0.1, 0.06, 0.05], &json!({}));
    mutate(&mut v);
    let bytes = serde_json::to_vec(&v).unwrap();
    RenderMesh::from_json_bytes(&bytes, "render_mesh.json").unwrap_err()
}

#[test]
fn a_consistent_suite_reads() {
    let suite = Suite::new("ok");
    let scene = suite.scene();
    let files = suite.files();
    let mesh = RenderMesh::read_for(&scene, &files).unwrap();
    assert_eq!(mesh.vertices.len(), 8);
    assert_eq!(mesh.surface_of(3), "box.top");
    let poke = Reference::read_for(&scene, &files, "poke", &mesh).unwrap();
    assert_eq!(poke.steps.len(), 2);
    assert_eq!(poke.last_step().depth, Some(0.001));
    assert_eq!(poke.provenance.other["gmsh"], "4.15.2");
    let push = Reference::read_for(&scene, &files, "push", &mesh).unwrap();
    assert_eq!(push.steps[0].depth, None);
}

#[test]
fn editing_the_material_makes_references_stale_but_not_the_mesh_naming_the_field() {
    let suite = Suite::new("stale-scene");
    let files = suite.files();
    let old_scene = suite.scene();
    std::fs::write(suite.scene_path(), SCENE.replace("young = 3.0e6", "young = 2.0e6")).unwrap();
    let scene = suite.scene();
    assert_ne!(scene.sha256, old_scene.sha256);
    // the render mesh depends on the geometry, render settings and load points only
    let mesh = RenderMesh::read_for(&scene, &files).unwrap();
    for load in ["push", "poke"] {
        let e = Reference::read_for(&scene, &files, load, &mesh).unwrap_err();
        match &e {
            ReferenceError::Stale { what, command, .. } => {
                assert_eq!(*what, StaleInput::Scene);
                assert_eq!(command, "python -m fem_reference run meshes/scenes/synthetic.toml");
            }
            other => panic!("expected stale, got {other}"),
        }
        assert!(e.needs_regeneration());
        let message = e.to_string();
        assert!(!message.contains('\n'));
        assert!(
            message.contains("reference/LOAD.json: stale: material changed (young: 3000000.0 -> 2000000.0) since it was computed; regenerate with `python -m fem_reference run meshes/scenes/synthetic.toml`".replace("LOAD", load).as_str()),
            "{message}"
        );
    }
}

#[test]
fn editing_the_geometry_makes_the_mesh_stale_naming_the_field() {
    let suite = Suite::new("stale-geometry");
    let files = suite.files();
    std::fs::write(suite.scene_path(), SCENE.replace("size = [0.1, 0.06, 0.05]", "size = [0.1, 0.06, 0.055]")).unwrap();
    let scene = suite.scene();
    let e = RenderMesh::read_for(&scene, &files).unwrap_err();
    assert!(matches!(e, RenderMeshError::Stale { .. }), "{e}");
    assert!(
        e.to_string().contains("render_mesh.json: stale: geometry changed (size[2]: 0.05 -> 0.055) since it was computed; regenerate with `python -m fem_reference run meshes/scenes/synthetic.toml`"),
        "{e}"
    );
}

#[test]
fn a_changed_depth_makes_only_that_load_stale() {
    let suite = Suite::new("stale-depth");
    let files = suite.files();
    std::fs::write(suite.scene_path(), SCENE.replace("depths = [0.0005, 0.001]", "depths = [0.0005, 0.0012]")).unwrap();
    let scene = suite.scene();
    let mesh = RenderMesh::read_for(&scene, &files).unwrap();
    Reference::read_for(&scene, &files, "push", &mesh).unwrap();
    let e = Reference::read_for(&scene, &files, "poke", &mesh).unwrap_err();
    assert!(e.to_string().contains("stale: load changed (depths[1]: 0.001 -> 0.0012) since it was computed"), "{e}");
}

#[test]
fn a_reformatted_scene_file_stales_nothing() {
    let suite = Suite::new("reformatted");
    let files = suite.files();
    // keys reordered, comments, other spellings of the same numbers, defaults written out
    let text = r#"# the same scene, written differently
schema = 1
[[loads]]
kind = "force"
name = "push"
force = [0.0, 0e0, -2e0]
point = [5e-2, 3.0e-2]
[[loads]]
depths = [5.0e-4, 1e-3]
point = [0.050, 0.030]
name = "poke"
kind = "indent"
[render]
vertices = 100
[probe]
radius = 5e-3
[material]
poisson = 0.450
young = 3000000.0
[solid]
size = [1e-1, 6e-2, 5e-2]
"#;
    std::fs::write(suite.scene_path(), text).unwrap();
    let scene = suite.scene();
    let mesh = RenderMesh::read_for(&scene, &files).unwrap();
    for load in ["push", "poke"] {
        Reference::read_for(&scene, &files, load, &mesh).unwrap();
    }
}

#[test]
fn a_new_render_mesh_makes_references_stale() {
    let suite = Suite::new("stale-mesh");
    let scene = suite.scene();
    let files = suite.files();
    let mut v = box_mesh([0.1, 0.06, 0.05], &record(&scene, RENDER_MESH_INPUTS, None));
    v["mesh_size"] = json!(0.04);
    suite.write_mesh(&v);
    let mesh = RenderMesh::read_for(&scene, &files).unwrap();
    let e = Reference::read_for(&scene, &files, "poke", &mesh).unwrap_err();
    assert!(matches!(e, ReferenceError::Stale { what: StaleInput::RenderMesh, .. }), "{e}");
}

#[test]
fn a_missing_reference_names_the_command() {
    let suite = Suite::new("missing");
    let scene = suite.scene();
    let files = suite.files();
    std::fs::remove_file(files.reference("poke")).unwrap();
    let mesh = RenderMesh::read_for(&scene, &files).unwrap();
    let e = Reference::read_for(&scene, &files, "poke", &mesh).unwrap_err();
    assert!(matches!(e, ReferenceError::Missing { .. }));
    assert!(e.to_string().ends_with("compute it with `python -m fem_reference run meshes/scenes/synthetic.toml`"), "{e}");
    std::fs::remove_file(files.render_mesh()).unwrap();
    assert!(matches!(RenderMesh::read_for(&scene, &files), Err(RenderMeshError::Missing { .. })));
}

#[test]
fn inconsistent_references_are_refused_naming_the_field() {
    let suite = Suite::new("bad-ref");
    let scene = suite.scene();
    let files = suite.files();
    let mesh = RenderMesh::read(files.render_mesh()).unwrap();
    let good = reference(&scene, &mesh, "poke");
    type Mutation = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Mutation)> = vec![
        ("version = 3", Box::new(|v| v["version"] = json!(3))),
        ("version = 1: a reference of format version 1 (one hash of the whole scene file); upgrade it with `python scripts/migrate_inputs.py`", Box::new(|v| v["version"] = json!(1))),
        ("scene.inputs.probe: missing", Box::new(|v| { v["scene"]["inputs"].as_object_mut().unwrap().remove("probe"); })),
        ("format = \"other\"", Box::new(|v| v["format"] = json!("other"))),
        ("render_mesh.vertices", Box::new(|v| v["render_mesh"]["vertices"] = json!(9))),
        ("steps[1].displacement", Box::new(|v| { v["steps"][1]["displacement"].as_array_mut().unwrap().pop(); })),
        ("steps:", Box::new(|v| { v["steps"].as_array_mut().unwrap().pop(); })),
        ("steps[0].depth", Box::new(|v| v["steps"][0]["depth"] = json!(0.0007))),
        ("steps[0].peak_displacement", Box::new(|v| v["steps"][0]["peak_displacement"] = json!(1.0))),
        ("load.name", Box::new(|v| v["load"]["name"] = json!("nudge"))),
        ("load.kind", Box::new(|v| v["load"]["kind"] = json!("force"))),
        ("error_estimate.steps", Box::new(|v| { v["error_estimate"]["steps"].as_array_mut().unwrap().pop(); })),
        ("line ", Box::new(|v| { v.as_object_mut().unwrap().remove("steps"); })),
    ];
    for (needle, mutate) in cases {
        let mut v = good.clone();
        mutate(&mut v);
        suite.write_reference("poke", &v);
        let e = Reference::read_for(&scene, &files, "poke", &mesh).unwrap_err();
        let message = e.to_string();
        assert!(message.contains(needle), "expected {needle:?} in {message}");
        assert!(!message.contains('\n'));
        assert!(!e.needs_regeneration(), "{message}");
    }
}

#[test]
fn defective_render_meshes_are_refused_naming_the_item() {
    let e = mesh_error(|v| v["triangles"][4][1] = json!(8));
    assert!(e.to_string().contains("triangles[4][1]: vertex index 8 is out of range"), "{e}");
    let e = mesh_error(|v| v["triangles"][2] = json!([4, 4, 6]));
    assert!(e.to_string().contains("triangles[2]: degenerate"), "{e}");
    let e = mesh_error(|v| v["vertices"][3] = json!([0.05, 0.0, 0.0]));
    assert!(e.to_string().contains("degenerate") || e.to_string().contains("features[3]"), "{e}");
    let e = mesh_error(|v| v["triangle_surface"][0] = json!(6));
    assert!(e.to_string().contains("triangle_surface[0]"), "{e}");
    let e = mesh_error(|v| v["features"][5]["vertex"] = json!(4));
    assert!(e.to_string().contains("features[5].position"), "{e}");
    let e = mesh_error(|v| v["features"][2]["kind"] = json!("corner"));
    assert!(e.to_string().contains("features[2].kind"), "{e}");
    let e = mesh_error(|v| v["version"] = json!(3));
    assert!(matches!(e, RenderMeshError::Version { found: 3, .. }));
    let text = serde_json::to_string(&box_mesh([0.1, 0.06, 0.05], &json!({}))).unwrap().replacen("[0.0,0.0,0.0]", "[1e400,0.0,0.0]", 1);
    let e = RenderMesh::from_json_bytes(text.as_bytes(), "render_mesh.json").unwrap_err();
    assert!(matches!(e, RenderMeshError::Json { .. }), "{e}");
}

#[test]
fn a_mesh_whose_features_disagree_with_the_scene_is_refused() {
    let suite = Suite::new("features");
    let scene = suite.scene();
    let mut v = box_mesh([0.1, 0.06, 0.05], &record(&scene, RENDER_MESH_INPUTS, None));
    v["features"].as_array_mut().unwrap().pop();
    suite.write_mesh(&v);
    let e = RenderMesh::read_for(&scene, &suite.files()).unwrap_err();
    assert!(e.to_string().contains("features: has 7 features; the scene has 8"), "{e}");
}
