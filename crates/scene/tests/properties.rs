//! Property tests: random valid scenes round-trip through TOML, and random points and segments
//! are classified consistently with the analytic definition of the material.

use nalgebra::Point3;
use proptest::prelude::*;
use skelbench_scene::{HoleShape, Scene};

/// A valid scene as TOML: holes placed one per column of the box, each at least 2 mm from its
/// column's edges and from the top and bottom faces, so that every wall exceeds min_wall = 1 mm.
fn scene_text() -> impl Strategy<Value = String> {
    (
        (0.05f64..0.2, 0.02f64..0.1, 0.02f64..0.1),
        prop::collection::vec((any::<bool>(), 0.1f64..0.9, -1.0f64..1.0, -1.0f64..1.0), 0..4),
        (1.0e3f64..1.0e8, -0.99f64..0.49),
        (0.05f64..0.95, prop::collection::vec((any::<bool>(), 0.0f64..1.0, 0.0f64..1.0), 1..4)),
        100i64..100_000,
    )
        .prop_map(|((lx, ly, lz), holes, (young, poisson), (rfrac, loads), vertices)| {
            let mut t = format!(
                "schema = 1\nname = \"random\"\n[solid]\nsize = [{lx:?}, {ly:?}, {lz:?}]\nmin_wall = 0.001\n"
            );
            let n = holes.len().max(1) as f64;
            let column = lx / n;
            for (i, (square, frac, jx, jz)) in holes.iter().enumerate() {
                let room = 0.5 * column.min(lz) - 0.002;
                let w = frac * room;
                let cx = (i as f64 + 0.5) * column + jx * (0.5 * column - 0.002 - w);
                let cz = 0.5 * lz + jz * (0.5 * lz - 0.002 - w);
                let size = if *square { format!("side = {:?}", 2.0 * w) } else { format!("radius = {w:?}") };
                let shape = if *square { "square" } else { "round" };
                t += &format!("[[solid.holes]]\nshape = \"{shape}\"\ncenter = [{cx:?}, {cz:?}]\n{size}\n");
            }
            let r = rfrac * 0.5 * lx.min(ly);
            t += &format!("[material]\nyoung = {young:?}\npoisson = {poisson:?}\n[probe]\nradius = {r:?}\n");
            t += &format!("[render]\nvertices = {vertices}\n");
            for (i, (force, fx, fy)) in loads.iter().enumerate() {
                let x = r + fx * (lx - 2.0 * r);
                let y = r + fy * (ly - 2.0 * r);
                t += &format!("[[loads]]\nname = \"load_{i}\"\npoint = [{x:?}, {y:?}]\n");
                if *force {
                    t += &format!("kind = \"force\"\nforce = [{:?}, 0.0, {:?}]\n", fx - 0.5, -fy);
                } else {
                    let top = r.min(0.99 * lz);
                    t += &format!("kind = \"indent\"\ndepths = [{:?}, {:?}, {top:?}]\n", 0.25 * top, 0.5 * top);
                }
            }
            t
        })
}

/// Whether `(x, z)` lies strictly inside hole `h` by more than `margin` (m), from the analytic
/// definitions alone.
fn strictly_in_hole(s: &Scene, x: f64, z: f64, margin: f64) -> bool {
    s.solid.holes.iter().any(|h| {
        let (dx, dz) = (x - h.center.x, z - h.center.y);
        match h.shape {
            HoleShape::Square { side } => dx.abs() < 0.5 * side - margin && dz.abs() < 0.5 * side - margin,
            HoleShape::Round { radius } => (dx * dx + dz * dz).sqrt() < radius - margin,
        }
    })
}

fn strictly_in_material(s: &Scene, x: f64, z: f64, margin: f64) -> bool {
    s.solid.holes.iter().all(|h| {
        let (dx, dz) = (x - h.center.x, z - h.center.y);
        match h.shape {
            HoleShape::Square { side } => dx.abs() > 0.5 * side + margin || dz.abs() > 0.5 * side + margin,
            HoleShape::Round { radius } => (dx * dx + dz * dz).sqrt() > radius + margin,
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn random_valid_scenes_round_trip(text in scene_text()) {
        let scene = Scene::from_toml_str(&text, "random.toml").map_err(|e| TestCaseError::fail(e.to_string()))?;
        let again = Scene::from_toml_str(&scene.to_toml(), "random.toml").map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(Scene { sha256: scene.sha256.clone(), ..again }, scene.clone());
        prop_assert_eq!(scene.feature_points().len(), 8 + 8 * scene.solid.holes.len());
        if let Some(w) = scene.thinnest_wall() {
            prop_assert!(w.thickness >= scene.solid.min_wall);
        }
    }

    #[test]
    fn in_box_points_are_classified_by_the_analytic_rule(
        text in scene_text(),
        u in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), 32),
    ) {
        let scene = Scene::from_toml_str(&text, "random.toml").unwrap();
        let l = scene.solid.size;
        let margin = 1e-6 * l.max();
        for (a, b, c) in u {
            let p = Point3::new(a * l.x, b * l.y, c * l.z);
            if strictly_in_hole(&scene, p.x, p.z, margin) {
                prop_assert!(!scene.contains(&p), "{:?} is in a hole", p);
                prop_assert!(scene.hole_containing(&p).is_some());
            } else if strictly_in_material(&scene, p.x, p.z, margin) {
                prop_assert!(scene.contains(&p), "{:?} is in material", p);
            }
            prop_assert_eq!(scene.segment_in_material(&p, &p), scene.contains(&p));
        }
    }

    #[test]
    fn segments_are_classified_consistently_with_points_along_them(
        text in scene_text(),
        ends in prop::collection::vec(((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0)), 16),
    ) {
        let scene = Scene::from_toml_str(&text, "random.toml").unwrap();
        let l = scene.solid.size;
        let margin = 1e-6 * l.max();
        for ((a0, a1, a2), (b0, b1, b2)) in ends {
            let a = Point3::new(a0 * l.x, a1 * l.y, a2 * l.z);
            let b = Point3::new(b0 * l.x, b1 * l.y, b2 * l.z);
            let inside = scene.segment_in_material(&a, &b);
            let samples = (0..=200).map(|k| a + (b - a) * (k as f64 / 200.0));
            let mut any_deep_in_hole = false;
            for q in samples {
                if inside {
                    prop_assert!(scene.contains(&q), "{:?} on a segment said to be in material", q);
                }
                any_deep_in_hole |= strictly_in_hole(&scene, q.x, q.z, margin);
            }
            if any_deep_in_hole {
                prop_assert!(!inside);
            }
        }
    }
}
