//! Surface tests on every default scene: watershed regions, key points, the mesh-alone anchor
//! detector, and the interpolation's exactness.

mod common;

use std::collections::{BTreeSet, HashMap};

use nalgebra::{Point2, Vector3};
use skelbench_frame::*;

/// Bound: exactly one region per box face and per hole wall (a square hole has four flat walls,
/// a round hole one cylinder): the inner vertices of each CAD surface carry one region, and no
/// two surfaces share one. Each box face's key points are the anchors lying on that face.
#[test]
fn watershed_gives_one_region_per_face_and_hole_wall() {
    for name in common::SUITE {
        let (scene, mesh) = common::load(name);
        let model = FrameSkeleton::from_render_mesh(&scene, &mesh, Options::corrected()).unwrap();
        let regions = model.regions();
        let topo = Topology::new(&mesh.vertices, &mesh.triangles);
        let mut by_surface: HashMap<usize, BTreeSet<usize>> = HashMap::new();
        for v in 0..mesh.vertices.len() {
            let surfaces: BTreeSet<usize> = topo.incident(v).iter().map(|&t| mesh.triangle_surface[t]).collect();
            if surfaces.len() == 1 && !regions.ridge[v] {
                by_surface.entry(*surfaces.iter().next().unwrap()).or_default().insert(regions.label[v]);
            }
        }
        let mut seen = BTreeSet::new();
        for (s, labels) in &by_surface {
            assert_eq!(labels.len(), 1, "{name}: surface {} split into regions {labels:?}", mesh.surfaces[*s]);
            assert!(seen.insert(*labels.iter().next().unwrap()), "{name}: two surfaces share a region");
        }
        println!("{name}: {} regions for {} CAD surfaces ({} with inner vertices)", regions.count, mesh.surfaces.len(), by_surface.len());
        assert_eq!(regions.count, mesh.surfaces.len(), "{name}");
        assert_eq!(by_surface.len(), mesh.surfaces.len(), "{name}");
        // Key points of box-face regions: the anchors on that face.
        for face in skelbench_scene::Face::ALL {
            let s = mesh.surfaces.iter().position(|n| *n == face.surface()).unwrap();
            let region = *by_surface[&s].iter().next().unwrap();
            let keys: BTreeSet<usize> =
                model.anchors().iter().enumerate().filter(|(_, a)| regions.of(a.vertex).contains(&region)).map(|(k, _)| k).collect();
            let on_face: BTreeSet<usize> =
                model.anchors().iter().enumerate().filter(|(_, a)| scene.faces_at(&a.position).contains(&face)).map(|(k, _)| k).collect();
            assert_eq!(keys, on_face, "{name}: key points of face {face}");
        }
    }
}

/// Bound: the detector on the render mesh alone (sharp corners, four extrema per rim loop)
/// finds exactly the scene's anchor vertices on every default scene.
#[test]
fn detector_agrees_with_scene_anchors() {
    for name in common::SUITE {
        let (scene, mesh) = common::load(name);
        let topo = Topology::new(&mesh.vertices, &mesh.triangles);
        let detected: BTreeSet<usize> = detect_anchors(&mesh.vertices, &topo, CREASE_ANGLE).into_iter().collect();
        let expected: BTreeSet<usize> = scene_anchors(&scene, &mesh.vertices).unwrap().iter().map(|a| a.vertex).collect();
        println!("{name}: detected {} anchors, scene has {}", detected.len(), expected.len());
        assert_eq!(detected, expected, "{name}");
    }
}

/// Bound: the interpolation reproduces key-point values at key points to 1e-14 relative (the
/// one-hot rows of key points are exact in `f32`), and constant fields at every vertex to 1e-6
/// relative; the polyharmonic weights also reproduce affine fields to 1e-6 relative. The
/// update's weights are `f32` (see `Interpolation::apply`): each carries a relative rounding
/// of at most 6e-8 and each row's sum is corrected to one within one rounding of its largest
/// weight, so about 1e-7 is expected; the `f64` weights behind them are exact to 1e-14.
/// Vertices on clamped faces have empty rows.
#[test]
fn interpolation_reproduces_key_values_and_constant_fields() {
    for weights in [Weights::InverseDistance { power: 2.0 }, Weights::InverseDistance { power: 1.0 }, Weights::Polyharmonic] {
        for name in common::SUITE {
            let (scene, mesh) = common::load(name);
            let options = Options { weights, ..Options::corrected() };
            let mut model = FrameSkeleton::from_render_mesh(&scene, &mesh, options).unwrap();
            let contact = Point2::new(0.043, 0.027);
            model.rebuild(contact).unwrap();
            let interp = model.interpolation();
            let nk = model.anchors().len() + 1;
            let a = nalgebra::Point3::new(contact.x, contact.y, scene.solid.size.z);
            let key_pos: Vec<_> = model.anchors().iter().map(|k| k.position).chain(std::iter::once(a)).collect();
            let mut out = vec![Vector3::zeros(); mesh.vertices.len()];
            // Distinct values at key points.
            let values: Vec<Vector3<f64>> = (0..nk).map(|k| Vector3::new(k as f64 + 1.0, -(k as f64), 0.5 * k as f64)).collect();
            interp.apply(&values, &mut out);
            let mut worst_key: f64 = 0.0;
            for (k, an) in model.anchors().iter().enumerate() {
                if !model.on_clamped_face(an.vertex) {
                    worst_key = worst_key.max((out[an.vertex] - values[k]).norm() / values[k].norm());
                }
            }
            // Constant field.
            let c = Vector3::new(1.0, -2.0, 3.0);
            interp.apply(&vec![c; nk], &mut out);
            let mut worst_const: f64 = 0.0;
            for v in 0..mesh.vertices.len() {
                if model.on_clamped_face(v) {
                    assert_eq!(out[v], Vector3::zeros(), "{name}: clamped vertex {v}");
                } else {
                    worst_const = worst_const.max((out[v] - c).norm() / c.norm());
                }
            }
            println!("{name} {weights:?}: key-point error {worst_key:.1e}, constant-field error {worst_const:.1e} (bounds 1e-14, 1e-6)");
            assert!(worst_key <= 1e-14 && worst_const <= 1e-6, "{name} {weights:?}");
            if weights == Weights::Polyharmonic {
                let g = nalgebra::Matrix3::new(0.3, -0.1, 0.2, 0.05, 0.4, -0.2, 0.1, 0.0, 0.25);
                let field = |p: &nalgebra::Point3<f64>| g * p.coords + c;
                let affine: Vec<Vector3<f64>> = key_pos.iter().map(field).collect();
                interp.apply(&affine, &mut out);
                let scale = affine.iter().map(|u| u.norm()).fold(0.0, f64::max);
                let worst = (0..mesh.vertices.len())
                    .filter(|&v| !model.on_clamped_face(v))
                    .map(|v| (out[v] - field(&mesh.vertices[v])).norm() / scale)
                    .fold(0.0, f64::max);
                println!("{name} polyharmonic: affine-field error {worst:.1e} (bound 1e-6)");
                assert!(worst <= 1e-6, "{name}: {worst}");
            }
        }
    }
}
