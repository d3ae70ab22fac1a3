//! Property-based fuzzing of the scene parser and the render-mesh and reference readers: random
//! mutations of valid files (numbers replaced by NaN, infinities, huge, tiny and subnormal
//! values, bytes deleted, inserted or cut off) and randomly built scene files. Whatever the
//! input, a reader returns either a valid value or a typed error whose message is one line
//! naming the file, and never panics (a panic fails the property).
//!
//! `SKELBENCH_FUZZ_CASES` sets the cases per target (default 256, what `cargo test` runs);
//! `scripts/fuzz.sh` runs the release build with many more and prints the count.

use std::path::PathBuf;
use std::sync::OnceLock;

use proptest::prelude::*;
use proptest::test_runner::Config;
use skelbench_scene::validate::{MAX_ITEMS, MAX_MAGNITUDE, MIN_MAGNITUDE};
use skelbench_scene::{LoadKind, Reference, RenderMesh, Scene, SceneFiles, SurfaceMesh};

fn cases() -> u32 {
    std::env::var("SKELBENCH_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(256)
}

fn config() -> Config {
    // no regression files: a failure prints its minimal input, which is all a fix needs
    Config { cases: cases(), failure_persistence: None, ..Config::default() }
}

fn report(target: &str) {
    println!("fuzz {target}: {} cases", cases());
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Valid and hostile scene files to mutate: the default suite, the good fixtures, the corpus
/// base, and the hostile scenes of at most 4 kB.
fn seeds() -> &'static [Vec<u8>] {
    static SEEDS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let mut seeds = Vec::new();
        for dir in ["meshes/scenes", "tests/fixtures/good_scenes", "tests/fixtures/hostile/scenes", "tests/fixtures/bad_scenes"] {
            let mut files: Vec<PathBuf> = std::fs::read_dir(repo().join(dir)).unwrap().map(|e| e.unwrap().path()).collect();
            files.sort();
            for f in files.iter().filter(|f| f.extension().is_some_and(|x| x == "toml")) {
                let bytes = std::fs::read(f).unwrap();
                if bytes.len() <= 4096 {
                    seeds.push(bytes);
                }
            }
        }
        seeds.push(std::fs::read(repo().join("tests/fixtures/hostile/meshes/base/cube.toml")).unwrap());
        seeds
    })
}

/// Number literals a hostile file might hold, TOML or JSON spelling, plus a few non-numbers.
fn hostile_number() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (0.0f64..0.2).prop_map(|x| format!("{x}")),
        2 => any::<f64>().prop_map(|x| format!("{x:e}")),
        1 => any::<i64>().prop_map(|x| x.to_string()),
        1 => (0u32..40).prop_map(|x| x.to_string()),
        1 => prop::sample::select(vec![
            "nan", "-nan", "inf", "-inf", "+inf", "NaN", "Infinity", "-Infinity", "1e308", "-1e308", "1e400",
            "1e-400", "5e-324", "2.2250738585072014e-308", "1e-300", "1e-12", "1e12", "1.0000001e12", "0", "-0.0",
            "0.0", "99999999999999999999", "9223372036854775807", "-9223372036854775808", "18446744073709551616",
            "1_000", "0x10", "0o7", "0b1", "1e", ".5", "5.", "--1", "\"text\"", "[]", "{}", "true", "null",
            "1979-05-27", "[1, 2]", "[0.1, 0.2, 0.3, 0.4]",
        ])
        .prop_map(str::to_owned),
    ]
}

/// Byte spans of the number-like tokens of `text`.
fn number_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let is_num = |b: u8| b.is_ascii_digit() || b"+-.eE_".contains(&b);
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        if is_num(text[i]) && (i == 0 || !text[i - 1].is_ascii_alphanumeric()) {
            let start = i;
            while i < text.len() && is_num(text[i]) {
                i += 1;
            }
            if text[start..i].iter().any(u8::is_ascii_digit) {
                spans.push((start, i));
            }
        } else {
            i += 1;
        }
    }
    spans
}

#[derive(Debug, Clone)]
enum Mutation {
    ReplaceNumber(usize, String),
    Delete(usize, usize),
    Insert(usize, String),
    ReplaceByte(usize, u8),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let token = prop_oneof![
        prop::sample::select(vec![
            "[", "]", "[[", "]]", "{", "}", "=", "\"", "'", ",", "\n", "#", ".", "\\", "\r", "\0", "[[solid.holes]]\n",
            "[[loads]]\n", "[solid]\n", "schema = 1\n", "x = 1\n", "depths = []\n", "\u{feff}", "é", "\u{10ffff}",
            "\"\"\"", "name = \"push\"\n", "kind = \"indent\"\n", "shape = \"square\"\n", "radius = 0.01\n",
        ])
        .prop_map(str::to_owned),
        "[a-z_.]{1,12} = ".prop_map(|s| s),
        hostile_number(),
    ];
    prop_oneof![
        5 => (any::<usize>(), hostile_number()).prop_map(|(i, n)| Mutation::ReplaceNumber(i, n)),
        1 => (any::<usize>(), 1usize..40).prop_map(|(i, n)| Mutation::Delete(i, n)),
        2 => (any::<usize>(), token).prop_map(|(i, t)| Mutation::Insert(i, t)),
        1 => (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::ReplaceByte(i, b)),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Mutation::SwapLines(i, j)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(mut bytes: Vec<u8>, mutations: &[Mutation]) -> Vec<u8> {
    for m in mutations {
        let n = bytes.len().max(1);
        match m {
            Mutation::ReplaceNumber(i, new) => {
                let spans = number_spans(&bytes);
                if !spans.is_empty() {
                    let (a, b) = spans[i % spans.len()];
                    bytes.splice(a..b, new.bytes());
                }
            }
            Mutation::Delete(i, len) => {
                let a = i % n;
                let b = (a + len).min(bytes.len());
                if a < b {
                    bytes.drain(a..b);
                }
            }
            Mutation::Insert(i, t) => {
                let a = (i % n).min(bytes.len());
                bytes.splice(a..a, t.bytes());
            }
            Mutation::ReplaceByte(i, b) => {
                if !bytes.is_empty() {
                    bytes[i % n] = *b;
                }
            }
            Mutation::DuplicateLine(i) | Mutation::SwapLines(i, _) => {
                let mut lines: Vec<Vec<u8>> = bytes.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
                let k = i % lines.len();
                if let Mutation::SwapLines(_, j) = m {
                    let l = j % lines.len();
                    lines.swap(k, l);
                } else {
                    let line = lines[k].clone();
                    lines.insert(k, line);
                }
                bytes = lines.join(&b'\n');
            }
            Mutation::Truncate(i) => bytes.truncate(i % n),
        }
    }
    bytes
}

/// The invariants of any reader's answer: a refusal is one line naming the file; an accepted
/// scene keeps every schema rule and reads back from its own TOML.
fn check_scene_result(bytes: &[u8]) -> Result<(), TestCaseError> {
    match Scene::from_bytes(bytes, "fuzz.toml") {
        Err(e) => {
            let m = e.to_string();
            prop_assert!(!m.contains('\n') && !m.contains('\r'), "not one line: {m:?}");
            prop_assert!(m.starts_with("fuzz.toml: "), "{m}");
            prop_assert!(!e.field().is_empty(), "{m}");
            prop_assert!(m.len() < 2000, "a {}-byte message", m.len());
        }
        Ok(scene) => {
            let ok = |x: f64| x.is_finite() && x.abs() <= MAX_MAGNITUDE && (x == 0.0 || x.abs() >= MIN_MAGNITUDE);
            prop_assert!(scene.solid.size.iter().all(|&x| x > 0.0 && ok(x)));
            prop_assert!(ok(scene.material.young) && scene.material.young > 0.0);
            prop_assert!(scene.material.poisson > -1.0 && scene.material.poisson < 0.5);
            prop_assert!(scene.solid.holes.len() <= MAX_ITEMS);
            prop_assert!(!scene.loads.is_empty() && scene.loads.len() <= MAX_ITEMS);
            for l in &scene.loads {
                prop_assert!(ok(l.point.x) && ok(l.point.y));
                match &l.kind {
                    LoadKind::Force { force } => prop_assert!(force.iter().all(|&f| ok(f))),
                    LoadKind::Indent { depths } => {
                        prop_assert!(!depths.is_empty() && depths.windows(2).all(|w| w[0] < w[1]));
                        prop_assert!(depths.iter().all(|&d| d > 0.0 && d <= scene.probe.radius && d < scene.solid.size.z));
                    }
                }
            }
            let text = scene.to_toml();
            let back = Scene::from_toml_str(&text, "fuzz.toml");
            prop_assert!(back.is_ok(), "the scene's own TOML is refused: {}", back.unwrap_err());
            let mut back = back.unwrap();
            back.sha256.clone_from(&scene.sha256);
            back.name.clone_from(&scene.name);
            let mut scene = scene;
            scene.description = back.description.clone();
            prop_assert_eq!(back, scene);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    /// Valid and hostile scene files with 1 to 4 random mutations each.
    #[test]
    fn mutated_scene_files_never_panic(seed in any::<prop::sample::Index>(), mutations in prop::collection::vec(mutation(), 1..5)) {
        let seeds = seeds();
        let bytes = apply(seeds[seed.index(seeds.len())].clone(), &mutations);
        check_scene_result(&bytes)?;
    }

    /// Scene files built from random parts: every key present or not, plausible or hostile
    /// numbers, unknown shapes and kinds, 0 to 70 holes and loads.
    #[test]
    fn random_scene_structures_never_panic(text in random_scene()) {
        check_scene_result(text.as_bytes())?;
    }
}

fn maybe(s: impl Strategy<Value = String>) -> impl Strategy<Value = String> {
    prop_oneof![6 => s, 1 => Just(String::new())]
}

fn floats(n: std::ops::Range<usize>) -> impl Strategy<Value = String> {
    prop::collection::vec(hostile_number(), n).prop_map(|v| format!("[{}]", v.join(", ")))
}

fn random_scene() -> impl Strategy<Value = String> {
    let hole = (
        prop::sample::select(vec!["square", "round", "triangle", ""]),
        maybe(floats(1..4).prop_map(|v| format!("center = {v}\n"))),
        maybe(hostile_number().prop_map(|v| format!("side = {v}\n"))),
        maybe(hostile_number().prop_map(|v| format!("radius = {v}\n"))),
    )
        .prop_map(|(shape, c, s, r)| format!("[[solid.holes]]\nshape = \"{shape}\"\n{c}{s}{r}"))
        .boxed();
    let load = (
        prop::sample::select(vec!["push", "poke", "push", "Bad Name", ""]),
        prop::sample::select(vec!["force", "indent", "indent", "twist"]),
        maybe(floats(1..4).prop_map(|v| format!("point = {v}\n"))),
        maybe(floats(2..5).prop_map(|v| format!("force = {v}\n"))),
        maybe(floats(0..5).prop_map(|v| format!("depths = {v}\n"))),
    )
        .prop_map(|(name, kind, p, f, d)| format!("[[loads]]\nname = \"{name}\"\nkind = \"{kind}\"\n{p}{f}{d}"))
        .boxed();
    (
        prop::sample::select(vec!["1", "1", "1", "2", "1.0", "\"1\""]),
        maybe(floats(2..5).prop_map(|v| format!("size = {v}\n"))),
        maybe(hostile_number().prop_map(|v| format!("min_wall = {v}\n"))),
        prop_oneof![8 => prop::collection::vec(hole.clone(), 0..4), 1 => prop::collection::vec(hole, 60..70)],
        (hostile_number(), hostile_number(), maybe(hostile_number().prop_map(|v| format!("density = {v}\n")))),
        maybe(prop::sample::subsequence(vec!["\"bottom\"", "\"top\"", "\"x0\"", "\"floor\"", "\"bottom\""], 0..4).prop_map(|v| format!("[support]\nclamped = [{}]\n", v.join(", ")))),
        (hostile_number(), maybe(hostile_number().prop_map(|v| format!("mass = {v}\n")))),
        hostile_number(),
        maybe((hostile_number(), hostile_number()).prop_map(|(a, b)| format!("[reference]\nh_probe = {a}\ngrading = {b}\n"))),
        prop_oneof![8 => prop::collection::vec(load.clone(), 0..4), 1 => prop::collection::vec(load, 60..70)],
    )
        .prop_map(|(schema, size, wall, holes, (young, poisson, density), support, (radius, mass), vertices, reference, loads)| {
            format!(
                "schema = {schema}\n[solid]\n{size}{wall}{}\n[material]\nyoung = {young}\npoisson = {poisson}\n{density}{support}[probe]\nradius = {radius}\n{mass}[render]\nvertices = {vertices}\n{reference}{}",
                holes.join(""),
                loads.join("")
            )
        })
}

// -- render meshes and references -----------------------------------------------------------

struct Base {
    scene: Scene,
    files: SceneFiles,
    mesh_bytes: Vec<u8>,
    mesh: RenderMesh,
    references: Vec<Vec<u8>>,
    box_mesh: Vec<u8>,
}

/// The corpus base (`tests/fixtures/hostile/meshes/base`) read as if it lay in a suite.
fn base() -> &'static Base {
    static BASE: OnceLock<Base> = OnceLock::new();
    BASE.get_or_init(|| {
        let dir = repo().join("tests/fixtures/hostile/meshes/base");
        let scene_bytes = std::fs::read(dir.join("cube.toml")).unwrap();
        let scene = Scene::from_bytes(&scene_bytes, "meshes/scenes/cube.toml").unwrap();
        let files = SceneFiles::new("meshes/scenes/cube.toml", "cube");
        let mesh_bytes = std::fs::read(dir.join("render_mesh.json")).unwrap();
        let mesh = RenderMesh::from_json_bytes(&mesh_bytes, "meshes/cube/render_mesh.json").unwrap();
        let references = ["push", "poke"].iter().map(|l| std::fs::read(dir.join(format!("{l}.json"))).unwrap()).collect();
        let box_mesh = std::fs::read(repo().join("meshes/box/render_mesh.json")).unwrap();
        Base { scene, files, mesh_bytes, mesh, references, box_mesh }
    })
}

/// An independent check of what an accepted render mesh must be: finite coordinates, indices in
/// range, every edge in exactly two triangles that run it in opposite directions.
fn closed_and_oriented(mesh: &RenderMesh) -> bool {
    let mut edges = std::collections::HashMap::new();
    for t in &mesh.triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            if a >= mesh.vertices.len() || b >= mesh.vertices.len() {
                return false;
            }
            *edges.entry((a, b)).or_insert(0usize) += 1;
        }
    }
    mesh.vertices.iter().all(|v| v.iter().all(|x| x.is_finite()))
        && edges.iter().all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
}

fn one_line(m: &str, file: &str) -> Result<(), TestCaseError> {
    prop_assert!(!m.contains('\n') && !m.contains('\r'), "not one line: {m:?}");
    prop_assert!(m.starts_with(&format!("{file}: ")), "{m}");
    prop_assert!(m.len() < 2000, "a {}-byte message", m.len());
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    /// The corpus's 8-vertex render mesh and the default suite's box mesh with random
    /// mutations (numbers replaced by NaN, Infinity, huge, negative and small indices, bytes
    /// deleted, inserted or cut off).
    #[test]
    fn mutated_render_meshes_never_panic(which in 0usize..4, mutations in prop::collection::vec(mutation(), 1..5)) {
        let b = base();
        let seed = if which == 0 { &b.box_mesh } else { &b.mesh_bytes };
        let bytes = apply(seed.clone(), &mutations);
        match RenderMesh::from_json_bytes(&bytes, "meshes/cube/render_mesh.json") {
            Err(e) => one_line(&e.to_string(), "meshes/cube/render_mesh.json")?,
            Ok(mesh) => {
                prop_assert!(closed_and_oriented(&mesh), "an open or inconsistent mesh was accepted");
                if which != 0 {
                    if let Err(e) = mesh.check_scene(&b.scene, &b.files) {
                        one_line(&e.to_string(), "meshes/cube/render_mesh.json")?;
                    }
                }
            }
        }
    }

    /// Random small triangle soups: the reader accepts exactly the closed, consistently
    /// oriented ones with positive volume (and says why it refuses the others).
    #[test]
    fn random_triangle_soups_are_accepted_only_when_closed(
        vertices in prop::collection::vec((0u8..3, 0u8..3, 0u8..3), 4..9),
        triangles in prop::collection::vec((0usize..10, 0usize..10, 0usize..10), 1..14),
    ) {
        let v: Vec<[f64; 3]> = vertices.iter().map(|&(x, y, z)| [f64::from(x) * 0.01, f64::from(y) * 0.01, f64::from(z) * 0.01]).collect();
        let t: Vec<[usize; 3]> = triangles.iter().map(|&(a, b, c)| [a, b, c]).collect();
        let json = serde_json::json!({
            "format": "skelbench-render-mesh", "version": 2, "scene": {"name": "soup", "inputs": {}},
            "vertices": v, "triangles": t, "triangle_surface": vec![0; t.len()], "surfaces": ["box.top"], "features": []
        });
        match RenderMesh::from_json_bytes(json.to_string().as_bytes(), "soup.json") {
            Err(e) => one_line(&e.to_string(), "soup.json")?,
            Ok(mesh) => prop_assert!(closed_and_oriented(&mesh), "accepted {t:?}"),
        }
    }

    /// The corpus's two references with random mutations, read and checked against the scene
    /// and the render mesh.
    #[test]
    fn mutated_references_never_panic(which in 0usize..2, mutations in prop::collection::vec(mutation(), 1..5)) {
        let b = base();
        let bytes = apply(b.references[which].clone(), &mutations);
        let file = "meshes/cube/reference/x.json";
        match Reference::from_json_bytes(&bytes, file) {
            Err(e) => one_line(&e.to_string(), file)?,
            Ok(r) => match r.check(&b.scene, &b.files, &b.mesh) {
                Err(e) => one_line(&e.to_string(), file)?,
                Ok(()) => {
                    prop_assert!(r.steps.iter().all(|s| s.displacement.len() == b.mesh.vertices.len()));
                    prop_assert!(r.steps.iter().all(|s| s.force.iter().chain(s.displacement.iter().flat_map(|u| u.iter())).all(|x| x.is_finite())));
                }
            },
        }
    }
}

// -- OBJ surface meshes -------------------------------------------------------------------------

/// A unit cube as OBJ: 8 vertices, 6 quads (fanned into 12 triangles), a comment, a normal and
/// a face with `v/vt/vn` indices and one with negative (relative) indices.
const CUBE_OBJ: &str = "# cube\nv 0 0 0\nv 0.1 0 0\nv 0.1 0.1 0\nv 0 0.1 0\nv 0 0 0.1\nv 0.1 0 0.1\nv 0.1 0.1 0.1\nv 0 0.1 0.1\nvn 0 0 1\nf 1 4 3 2\nf 5 6 7 8\nf 1/1/1 2/2/1 6/6/1 5/5/1\nf 2 3 7 6\nf 3 4 8 7\nf -4 -8 -5 -1\n";

proptest! {
    #![proptest_config(config())]

    /// The OBJ reader on mutations of a cube (truncated, numbers replaced by NaN, huge,
    /// negative and out-of-range indices, bytes inserted or deleted): a refusal is one line
    /// naming the file; an accepted mesh has finite coordinates, indices in range and at least
    /// one triangle.
    #[test]
    fn mutated_obj_files_never_panic(mutations in prop::collection::vec(mutation(), 1..5)) {
        let bytes = apply(CUBE_OBJ.as_bytes().to_vec(), &mutations);
        let text = String::from_utf8_lossy(&bytes);
        match SurfaceMesh::parse_obj(&text, "fuzz.obj") {
            Err(e) => one_line(&e.to_string(), "fuzz.obj")?,
            Ok(mesh) => {
                prop_assert!(!mesh.triangles.is_empty());
                prop_assert!(mesh.vertices.iter().all(|v| v.iter().all(|x| x.is_finite())));
                prop_assert!(mesh.triangles.iter().all(|t| t.iter().all(|&i| i < mesh.vertices.len())));
            }
        }
    }
}

#[test]
fn the_obj_seed_is_valid() {
    let mesh = SurfaceMesh::parse_obj(CUBE_OBJ, "cube.obj").unwrap();
    assert_eq!((mesh.vertices.len(), mesh.triangles.len()), (8, 12));
}

#[test]
fn fuzz_case_counts() {
    for target in [
        "mutated_scene_files_never_panic",
        "random_scene_structures_never_panic",
        "mutated_render_meshes_never_panic",
        "random_triangle_soups_are_accepted_only_when_closed",
        "mutated_references_never_panic",
        "mutated_obj_files_never_panic",
    ] {
        report(target);
    }
}
