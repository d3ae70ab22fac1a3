//! Property-based fuzzing of the methods' inputs through the `skelbench-method` interface: the
//! cheapest configuration of every family, built once on the default suite's `box` scene, takes
//! random probe states (contact points on, at the edge of and off the top face, NaN and
//! infinite coordinates; depths from zero to through the block, negative, NaN, huge, subnormal;
//! forces of every size and direction) and must answer each with outputs for every render
//! vertex or a typed `MethodError` of one line; never a panic, and never a non-finite output:
//! an absurd probe state (a force of 1e300 N, a depth of 1e300 m) must be refused, not answered
//! with infinities. (The frame presets once answered such states with non-finite outputs, found
//! here; they now refuse forces from 1e30 N on, `skelbench_frame::ABSURD_FORCE`.)
//!
//! `SKELBENCH_FUZZ_CASES` sets the number of probe states (default 256, what `cargo test`
//! runs); each goes to every configuration. `scripts/fuzz.sh` runs the release build with many
//! more.

mod common;

use std::sync::{Mutex, OnceLock};

use nalgebra::{Point2, Vector3};
use proptest::prelude::*;
use proptest::test_runner::Config;
use skelbench_method::{Method, MethodError, ProbeLoad, ProbeState};

fn cases() -> u32 {
    std::env::var("SKELBENCH_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(256)
}

struct Built {
    methods: Vec<(String, Box<dyn Method>)>,
    vertices: usize,
}

fn built() -> &'static Mutex<Built> {
    static BUILT: OnceLock<Mutex<Built>> = OnceLock::new();
    BUILT.get_or_init(|| {
        let (scene, mesh) = common::scene("box");
        let methods = common::configurations()
            .into_iter()
            .map(|(label, factory, config)| (label, common::build(factory.as_ref(), config, &scene, &mesh)))
            .collect();
        Mutex::new(Built { methods, vertices: mesh.vertices.len() })
    })
}

/// Hostile values around a plausible range `[lo, hi]`.
fn value(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => lo..=hi,
        1 => Just(lo),
        1 => Just(hi),
        2 => prop::sample::select(vec![
            f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, -1e-9, 5e-324, -5e-324, 1e300, -1e300,
            f64::MAX, f64::MIN, f64::MIN_POSITIVE, 1e-12, 1e12, -1.0, 1.0, 0.06, 0.1,
        ]),
        1 => any::<f64>(),
    ]
}

fn probe() -> impl Strategy<Value = ProbeState> {
    let load = prop_oneof![
        value(0.0, 0.006).prop_map(ProbeLoad::Depth),
        (value(-3.0, 3.0), value(-3.0, 3.0), value(-5.0, 1.0)).prop_map(|(x, y, z)| ProbeLoad::Force(Vector3::new(x, y, z))),
    ];
    (value(0.0, 0.1), value(0.0, 0.06), load).prop_map(|(x, y, load)| ProbeState { point: Point2::new(x, y), load })
}

/// A probe state for which a method must give finite outputs.
fn plausible(p: &ProbeState) -> bool {
    p.point.x.is_finite()
        && p.point.y.is_finite()
        && match p.load {
            ProbeLoad::Depth(d) => (0.0..=0.06).contains(&d),
            ProbeLoad::Force(f) => f.iter().all(|x| x.abs() <= 1e6),
        }
}

proptest! {
    #![proptest_config(Config { cases: cases(), failure_persistence: None, ..Config::default() })]

    #[test]
    fn methods_answer_every_probe_state_or_refuse_it(probe in probe()) {
        let mut built = built().lock().unwrap_or_else(|e| e.into_inner());
        let n = built.vertices;
        for (label, method) in &mut built.methods {
            match method.update(&probe) {
                Ok(r) => {
                    prop_assert_eq!(r.displacements.len(), n, "{}", label);
                    let finite = r.force.iter().all(|x| x.is_finite())
                        && r.displacements.iter().all(|u| u.iter().all(|x| x.is_finite()));
                    prop_assert!(finite, "{label}: non-finite outputs for the {} {probe:?}", if plausible(&probe) { "plausible" } else { "absurd" });
                }
                Err(e) => {
                    let m = e.to_string();
                    prop_assert!(!m.contains('\n'), "{label}: {m:?}");
                    prop_assert!(matches!(e, MethodError::BadProbe { .. } | MethodError::Failed { .. }), "{label}: {m}");
                }
            }
        }
    }
}

#[test]
fn fuzz_case_count() {
    println!("fuzz methods_answer_every_probe_state_or_refuse_it: {} cases", cases());
}
