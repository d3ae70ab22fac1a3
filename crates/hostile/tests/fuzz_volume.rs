//! Property-based fuzzing of the volume-mesh reader (`skelbench_scene::volume_mesh`, the
//! baselines' input): the hostile corpus's valid cube mesh and a committed sweep's 10 mm mesh,
//! mutated (bytes replaced, spans deleted or repeated, numbers swapped for hostile ones, the
//! file cut short), must each be read or refused with a one-line error; never a panic. A mesh
//! that is accepted must hold what the reader promises: finite nodes, indices in range,
//! positively oriented tetrahedra.
//!
//! `SKELBENCH_FUZZ_CASES` sets the number of cases (default 256); `scripts/fuzz.sh` runs more.

use std::path::PathBuf;
use std::sync::OnceLock;

use proptest::prelude::*;
use proptest::test_runner::Config;
use skelbench_scene::VolumeMesh;

fn cases() -> u32 {
    std::env::var("SKELBENCH_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(256)
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn seeds() -> &'static [Vec<u8>] {
    static SEEDS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        ["tests/fixtures/hostile/meshes/base/volume_h10mm.json", "sweeps/poisson/meshes/nu_0p300/volume/h10mm.json"]
            .iter()
            .map(|p| std::fs::read(repo().join(p)).unwrap_or_else(|e| panic!("{p}: {e}")))
            .collect()
    })
}

#[derive(Debug, Clone)]
enum Edit {
    /// Replace the byte at a fraction of the length.
    Byte(f64, u8),
    /// Delete a span.
    Delete(f64, usize),
    /// Repeat a span.
    Repeat(f64, usize),
    /// Replace the number starting at or after a fraction of the length.
    Number(f64, &'static str),
    /// Cut the file at a fraction of its length.
    Truncate(f64),
}

const HOSTILE: [&str; 12] = ["-1", "1e400", "-0", "1e-400", "18446744073709551616", "9", "0.0", "NaN", "null", "\"7\"", "[]", "3.5"];

fn edit() -> impl Strategy<Value = Edit> {
    let at = 0.0f64..1.0;
    prop_oneof![
        (at.clone(), any::<u8>()).prop_map(|(a, b)| Edit::Byte(a, b)),
        (at.clone(), 1usize..64).prop_map(|(a, n)| Edit::Delete(a, n)),
        (at.clone(), 1usize..64).prop_map(|(a, n)| Edit::Repeat(a, n)),
        (at.clone(), 0usize..HOSTILE.len()).prop_map(|(a, k)| Edit::Number(a, HOSTILE[k])),
        at.prop_map(Edit::Truncate),
    ]
}

fn apply(mut b: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for e in edits {
        let n = b.len();
        if n == 0 {
            break;
        }
        let pos = |f: f64| ((f * n as f64) as usize).min(n - 1);
        match *e {
            Edit::Byte(f, v) => b[pos(f)] = v,
            Edit::Delete(f, k) => {
                let i = pos(f);
                b.drain(i..(i + k).min(n));
            }
            Edit::Repeat(f, k) => {
                let i = pos(f);
                let span: Vec<u8> = b[i..(i + k).min(n)].to_vec();
                b.splice(i..i, span);
            }
            Edit::Number(f, text) => {
                let i = pos(f);
                if let Some(s) = (i..n).find(|&j| b[j].is_ascii_digit() || b[j] == b'-') {
                    let e = (s + 1..n).find(|&j| !(b[j].is_ascii_digit() || b"+-.eE".contains(&b[j]))).unwrap_or(n);
                    b.splice(s..e, text.bytes());
                }
            }
            Edit::Truncate(f) => b.truncate(pos(f)),
        }
    }
    b
}

proptest! {
    #![proptest_config(Config { cases: cases(), failure_persistence: None, ..Config::default() })]

    #[test]
    fn mutated_volume_meshes_are_read_or_refused_in_one_line(which in 0usize..2, edits in prop::collection::vec(edit(), 1..5)) {
        let bytes = apply(seeds()[which].clone(), &edits);
        match VolumeMesh::from_json_bytes(&bytes, "h10mm.json") {
            Err(e) => {
                let m = e.to_string();
                prop_assert!(!m.contains('\n'), "{m:?}");
                prop_assert!(m.starts_with("h10mm.json: "), "{m:?}");
            }
            Ok(v) => {
                prop_assert!(v.nodes.iter().all(|p| p.iter().all(|x| x.is_finite())));
                prop_assert!(v.size.is_finite() && v.size > 0.0);
                for t in &v.tetrahedra {
                    prop_assert!(t.iter().all(|&i| i < v.nodes.len()));
                    let [a, b, c, d] = t.map(|i| v.nodes[i]);
                    prop_assert!((b - a).cross(&(c - a)).dot(&(d - a)) > 0.0);
                }
                prop_assert!(v.surfaces.values().flatten().flatten().all(|&i| i < v.nodes.len()));
            }
        }
    }
}

#[test]
fn the_seeds_are_valid() {
    for (i, s) in seeds().iter().enumerate() {
        VolumeMesh::from_json_bytes(s, "seed.json").unwrap_or_else(|e| panic!("seed {i}: {e}"));
    }
    println!("fuzz mutated_volume_meshes_are_read_or_refused_in_one_line: {} cases", cases());
}
