//! The default suite `meshes/scenes/*.toml`: every scene parses with the documented defaults,
//! and the geometry queries give hand-checked answers on it.

use std::path::PathBuf;

use approx::assert_relative_eq;
use nalgebra::Point3;
use skelbench_scene::{sha256_hex, Face, FeatureKind, HoleShape, Scene, WallSide};

fn scene(name: &str) -> Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../meshes/scenes/{name}.toml"));
    Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

const SUITE: [(&str, usize, usize); 7] = [
    ("box", 0, 8),
    ("thick_block", 0, 8),
    ("thin_roof", 1, 16),
    ("one_square_hole", 1, 16),
    ("one_round_hole", 1, 16),
    ("two_square_holes", 2, 24),
    ("two_round_holes", 2, 24),
];

#[test]
fn every_default_scene_parses_with_its_defaults() {
    for (name, holes, features) in SUITE {
        let s = scene(name);
        assert_eq!(s.name, name);
        assert_eq!(s.solid.holes.len(), holes, "{name}");
        assert_eq!(s.feature_points().len(), features, "{name}");
        let loads: Vec<&str> = s.loads.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(loads, ["force_center", "indent_center", "force_edge", "indent_edge"], "{name}");
        assert_eq!(s.material.density, 1100.0);
        assert_eq!(s.probe.mass, 1.0);
        assert_eq!(s.clamped_faces(), &[Face::Bottom]);
        assert_relative_eq!(s.reference.h_probe, s.probe.radius / 8.0);
        // The default, min_wall / 4, except where the scene refines it (thin_roof's roof: 0.8 mm).
        let h_wall = if name == "thin_roof" { 0.0008 } else { s.solid.min_wall / 4.0 };
        assert_relative_eq!(s.reference.h_wall, h_wall);
        assert_relative_eq!(s.reference.grading, 0.2);
        // The documented default, min(Lx, Ly, Lz) / 10: 6 mm, 10 mm on thick_block.
        assert_relative_eq!(s.reference.h_max, s.solid.size.min() / 10.0);
        assert_eq!(s.sha256, sha256_hex(&std::fs::read(&s.path).unwrap()));
    }
}

#[test]
fn render_vertex_targets_match_the_schema_table() {
    let targets: Vec<u32> = SUITE.iter().map(|(n, _, _)| scene(n).render.vertices).collect();
    assert_eq!(targets, [2000, 2500, 2000, 2800, 1608, 4200, 2502]);
}

#[test]
fn point_in_a_hole_is_not_material_and_wall_points_are() {
    let s = scene("one_square_hole"); // square of side 0.02 at (0.05, 0.03)
    assert!(!s.contains(&Point3::new(0.05, 0.01, 0.03)));
    assert_eq!(s.hole_containing(&Point3::new(0.055, 0.05, 0.035)), Some(0));
    assert!(s.contains(&Point3::new(0.05, 0.03, 0.045)), "above the hole");
    assert!(s.contains(&Point3::new(0.04, 0.01, 0.03)), "on the wall x = 0.04: closed set");
    assert!(s.contains(&Point3::new(0.06, 0.06, 0.04)), "on the hole's corner edge at y = Ly");
    assert!(s.contains(&Point3::new(0.0, 0.0, 0.0)), "box corner");
    assert!(!s.contains(&Point3::new(-1e-3, 0.03, 0.03)), "outside the box");
    assert!(!s.contains(&Point3::new(0.05, 0.03, 0.061)), "above the top face");
    let r = scene("one_round_hole"); // radius 0.018 at (0.05, 0.03)
    assert!(!r.contains(&Point3::new(0.05 + 0.0179, 0.0, 0.03)));
    assert!(r.contains(&Point3::new(0.05 + 0.018, 0.0, 0.03)));
    assert!(r.contains(&Point3::new(0.036, 0.0, 0.044)), "inside the square extent, outside the circle");
    assert!(!r.contains(&Point3::new(0.04, 0.0, 0.04)), "inside the circle");
}

#[test]
fn segments_over_a_hole_do_not_cross_it_and_segments_through_it_do() {
    let s = scene("one_square_hole");
    let over = (Point3::new(0.02, 0.03, 0.05), Point3::new(0.08, 0.03, 0.05));
    assert!(s.segment_in_material(&over.0, &over.1));
    assert!(s.holes_crossed(&over.0, &over.1).is_empty());
    let through = (Point3::new(0.02, 0.0, 0.03), Point3::new(0.08, 0.06, 0.03));
    assert!(!s.segment_in_material(&through.0, &through.1));
    assert_eq!(s.first_hole_crossed(&through.0, &through.1), Some(0));
    let along_wall = (Point3::new(0.04, 0.0, 0.01), Point3::new(0.04, 0.06, 0.05));
    assert!(s.segment_in_material(&along_wall.0, &along_wall.1), "grazing the wall x = 0.04");
    let diagonal_cut = (Point3::new(0.035, 0.03, 0.045), Point3::new(0.045, 0.03, 0.035));
    assert!(!s.segment_in_material(&diagonal_cut.0, &diagonal_cut.1), "cuts the corner (0.04, 0.04)");
    let diagonal_miss = (Point3::new(0.035, 0.03, 0.0455), Point3::new(0.0405, 0.03, 0.04));
    assert!(s.segment_in_material(&diagonal_miss.0, &diagonal_miss.1), "ends on the wall z = 0.04");

    let r = scene("one_round_hole"); // top of the circle at z = 0.048
    let tangent = (Point3::new(0.03, 0.0, 0.048), Point3::new(0.07, 0.0, 0.048));
    assert!(r.segment_in_material(&tangent.0, &tangent.1));
    let secant = (Point3::new(0.03, 0.0, 0.0475), Point3::new(0.07, 0.0, 0.0475));
    assert_eq!(r.holes_crossed(&secant.0, &secant.1), vec![0]);

    let two = scene("two_round_holes");
    let both = (Point3::new(0.01, 0.0, 0.03), Point3::new(0.09, 0.0, 0.03));
    assert_eq!(two.holes_crossed(&both.0, &both.1), vec![0, 1]);
    let between = (Point3::new(0.05, 0.0, 0.0), Point3::new(0.05, 0.06, 0.06));
    assert!(two.segment_in_material(&between.0, &between.1));
}

#[test]
fn distance_to_the_nearest_hole_wall() {
    let r = scene("one_round_hole");
    let d = r.nearest_hole_wall(&Point3::new(0.05, 0.0, 0.05)).unwrap();
    assert_eq!(d.hole, 0);
    assert_relative_eq!(d.distance, 0.002, max_relative = 1e-9);
    let two = scene("two_round_holes"); // radius 0.014 at x = 0.03 and 0.07
    let d = two.nearest_hole_wall(&Point3::new(0.046, 0.02, 0.03)).unwrap();
    assert_eq!(d.hole, 0);
    assert_relative_eq!(d.distance, 0.002, max_relative = 1e-9);
    let s = scene("one_square_hole");
    let inside = s.nearest_hole_wall(&Point3::new(0.052, 0.0, 0.03)).unwrap();
    assert_relative_eq!(inside.distance, 0.008, max_relative = 1e-12);
    assert!(scene("box").nearest_hole_wall(&Point3::new(0.05, 0.03, 0.03)).is_none());
}

#[test]
fn thinnest_walls_of_the_suite() {
    assert!(scene("box").thinnest_wall().is_none());
    let w = scene("one_square_hole").thinnest_wall().unwrap();
    assert_relative_eq!(w.thickness, 0.02, max_relative = 1e-12);
    assert_eq!(w.between, [WallSide::Hole(0), WallSide::Face(Face::Bottom)]);
    let w = scene("two_square_holes").thinnest_wall().unwrap();
    assert_relative_eq!(w.thickness, 0.022, max_relative = 1e-12);
    let w = scene("two_round_holes").thinnest_wall().unwrap();
    assert_relative_eq!(w.thickness, 0.012, max_relative = 1e-12);
    assert_eq!(w.between, [WallSide::Hole(0), WallSide::Hole(1)]);
    let w = scene("one_round_hole").thinnest_wall().unwrap();
    assert_relative_eq!(w.thickness, 0.012, max_relative = 1e-12);
    for (name, _, _) in SUITE {
        let s = scene(name);
        if let Some(w) = s.thinnest_wall() {
            assert!(w.thickness >= s.solid.min_wall, "{name}");
        }
    }
}

#[test]
fn feature_points_in_documented_order() {
    let r = scene("one_round_hole");
    let f = r.feature_points();
    assert!(f[..8].iter().all(|p| p.kind == FeatureKind::BoxCorner && p.hole.is_none()));
    assert_eq!(f[0].position, Point3::new(0.0, 0.0, 0.0));
    assert_eq!(f[1].position, Point3::new(0.1, 0.0, 0.0));
    assert_eq!(f[2].position, Point3::new(0.0, 0.06, 0.0));
    assert_eq!(f[7].position, Point3::new(0.1, 0.06, 0.06));
    let rim: Vec<_> = f[8..].iter().map(|p| (p.position.x, p.position.y, p.position.z)).collect();
    let expected = [
        (0.068, 0.0, 0.03), (0.05, 0.0, 0.048), (0.032, 0.0, 0.03), (0.05, 0.0, 0.012),
        (0.068, 0.06, 0.03), (0.05, 0.06, 0.048), (0.032, 0.06, 0.03), (0.05, 0.06, 0.012),
    ];
    for (got, want) in rim.iter().zip(expected) {
        assert_relative_eq!(got.0, want.0, max_relative = 1e-12);
        assert_eq!(got.1, want.1);
        assert_relative_eq!(got.2, want.2, max_relative = 1e-12);
    }
    assert!(f[8..].iter().all(|p| p.kind == FeatureKind::RoundHoleRim && p.hole == Some(0)));
    let s = scene("two_square_holes");
    let f = s.feature_points();
    assert!(f[8..16].iter().all(|p| p.hole == Some(0) && p.kind == FeatureKind::SquareHoleCorner));
    assert!(f[16..].iter().all(|p| p.hole == Some(1)));
    assert_relative_eq!(f[8].position.x, 0.022, max_relative = 1e-12);
    assert_relative_eq!(f[8].position.z, 0.022, max_relative = 1e-12);
    assert_relative_eq!(f[10].position.x, 0.038, max_relative = 1e-12);
    assert_relative_eq!(f[10].position.z, 0.038, max_relative = 1e-12);
    for p in &f {
        assert!(s.contains(&p.position), "a feature point lies on the material's boundary");
    }
    assert!(matches!(s.solid.holes[1].shape, HoleShape::Square { side } if side == 0.016));
}

#[test]
fn faces_and_clamping() {
    let s = scene("box");
    assert_eq!(s.faces_at(&Point3::new(0.0, 0.0, 0.0)), vec![Face::Bottom, Face::X0, Face::Y0]);
    assert_eq!(s.faces_at(&Point3::new(0.05, 0.03, 0.06)), vec![Face::Top]);
    assert!(s.on_clamped_face(&Point3::new(0.05, 0.03, 0.0)));
    assert!(!s.on_clamped_face(&Point3::new(0.05, 0.03, 0.06)));
    assert!(s.faces_at(&Point3::new(0.05, 0.03, 0.03)).is_empty());
}

#[test]
fn writing_a_default_scene_back_reads_the_same() {
    for (name, _, _) in SUITE {
        let s = scene(name);
        let again = Scene::from_toml_str(&s.to_toml(), &s.path).unwrap();
        assert_eq!(Scene { sha256: s.sha256.clone(), ..again }, s);
    }
}
