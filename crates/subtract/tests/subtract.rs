//! The subtraction peer against independent answers. Each test states its bound and prints
//! what it measured (`cargo test -p skelbench-subtract -- --nocapture`).
//!
//! - the correction's compliance at the contact point against the committed references'
//!   `force` cases (a full P2 solve of the same block under the resolved disc load, by
//!   scikit-fem on a mesh refined at the probe): the block's mean deflection under the disc
//!   minus the half-space disc's;
//! - the correction vanishes on a block much larger than the probe;
//! - mirror symmetry of the box;
//! - the cache refuses a stale or damaged file.

use std::path::PathBuf;

use nalgebra::Point2;
use skelbench_method::{ProbeLoad, ProbeState};
use skelbench_scene::{Reference, RenderMesh, Scene, SceneFiles, VolumeMesh};
use skelbench_subtract::cache;
use skelbench_subtract::tables::{ContactGrid, Tables};

fn meshes() -> PathBuf {
    std::env::var_os("SKELBENCH_MESHES").map(PathBuf::from).unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes"))
}

fn scene(name: &str) -> (Scene, SceneFiles, RenderMesh) {
    let path = meshes().join("scenes").join(format!("{name}.toml"));
    let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    let files = SceneFiles::new(&path, &scene.name);
    let mesh = RenderMesh::read_for(&scene, &files).unwrap_or_else(|e| panic!("{e}"));
    (scene, files, mesh)
}

/// The grid point nearest `p` and its tables, for `points` around it only.
fn tables_at(scene: &Scene, files: &SceneFiles, mesh: &RenderMesh, mm: &str, spacing: f64, p: Point2<f64>, curved: bool) -> (Tables, usize) {
    let volume = VolumeMesh::read_for(scene, files, mm).unwrap_or_else(|e| panic!("{e}"));
    let grid = ContactGrid::over_top_face(scene, spacing);
    let points = grid.corners_of(&[p]);
    let nearest = *points.iter().min_by(|a, b| (grid.point(**a) - p).norm().total_cmp(&(grid.point(**b) - p).norm())).unwrap();
    let t = Tables::compute(scene, &volume, mesh, grid, Some(&[nearest]), curved).unwrap_or_else(|e| panic!("{e}"));
    (t, nearest)
}

/// The finite body's compliance under the footprint disc from the reference: the reference's
/// mean downward displacement over the render vertices of the top face inside the disc, minus
/// the half-space uniform disc's at the same vertices, per newton (m/N).
fn reference_correction(scene: &Scene, files: &SceneFiles, mesh: &RenderMesh, load: &str) -> (f64, Point2<f64>, f64) {
    let l = scene.loads.iter().find(|l| l.name == load).unwrap();
    let reference = Reference::read_for(scene, files, load, mesh).unwrap_or_else(|e| panic!("{e}"));
    let f = -reference.steps[0].force.z;
    let e_star = skelbench_contact::contact_modulus(scene.material.young, scene.material.poisson);
    let top = scene.solid.size.z;
    let r = scene.probe.radius;
    let (mut block, mut half, mut n) = (0.0, 0.0, 0.0);
    for (v, p) in mesh.vertices.iter().enumerate() {
        let rho = (Point2::new(p.x, p.y) - l.point).norm();
        if (p.z - top).abs() > 1e-9 || rho > 0.8 * r {
            continue;
        }
        block += -reference.steps[0].displacement[v].z;
        half += skelbench_contact::disc_deflection(e_star, r, f, rho);
        n += 1.0;
    }
    ((block - half) / n / f, l.point, half / n / f)
}

/// The same functional as [`reference_correction`] from the correction system itself, like for
/// like: the correction's downward displacement per newton under the footprint disc's uniform
/// load (the mean of the correction of unit point loads over the disc, by a polar product rule
/// of Gauss-Legendre points in `rho^2` and equally spaced angles), averaged over the same top
/// render vertices within `0.8 r` of the load point (m/N). The point compliance of the tables
/// differs from it by the correction's variation over the disc.
fn disc_correction(scene: &Scene, files: &SceneFiles, mesh: &RenderMesh, load: &str, mm: &str, curved: bool) -> (f64, usize) {
    use skelbench_subtract::correction::{CorrectionSystem, QuadraticInterpolation};
    let l = scene.loads.iter().find(|l| l.name == load).unwrap();
    let volume = VolumeMesh::read_for(scene, files, mm).unwrap_or_else(|e| panic!("{e}"));
    let system = CorrectionSystem::new(scene, &volume, curved).unwrap_or_else(|e| panic!("{e}"));
    let top = scene.solid.size.z;
    let r = scene.probe.radius;
    let vertices: Vec<nalgebra::Point3<f64>> = mesh
        .vertices
        .iter()
        .filter(|p| (p.z - top).abs() <= 1e-9 && (Point2::new(p.x, p.y) - l.point).norm() <= 0.8 * r)
        .copied()
        .collect();
    let interp = QuadraticInterpolation::new(&volume, &system.mesh, &vertices).unwrap_or_else(|e| panic!("{e}"));
    // Uniform over the disc: s = rho^2 uniform on [0, r^2], angle uniform.
    let (radial, angles) = (4, 12);
    let mut points = Vec::new();
    let mut weights = Vec::new();
    for (x, w) in skelbench_contact::quadrature::gauss_legendre(radial) {
        let rho = r * (0.5 * (x + 1.0)).sqrt();
        for k in 0..angles {
            let t = 2.0 * std::f64::consts::PI * (k as f64 + 0.5 * (radial % 2) as f64) / angles as f64;
            points.push(Point2::new(l.point.x + rho * t.cos(), l.point.y + rho * t.sin()));
            weights.push(0.5 * w / angles as f64);
        }
    }
    let sum = std::sync::Mutex::new(0.0);
    system.solve_points(&points, 16, 2, |i, nodal| {
        let mean: f64 = (0..vertices.len()).map(|v| -interp.value(v, nodal).z).sum::<f64>() / vertices.len() as f64;
        *sum.lock().unwrap() += weights[i] * mean;
    });
    (sum.into_inner().unwrap(), system.stats.curved_elements)
}

/// On `box` and `one_square_hole`, the correction's compliance at the `force` cases' contact
/// point against the reference's (a full P2 solve of the block under the resolved disc): bound
/// 10 % of the correction, and the right sign (the earlier split, `green/p1-h5mm-hertz`, got
/// it 12 times too large on `box` and of the wrong sign on `one_square_hole`).
#[test]
fn correction_compliance_matches_the_references_full_solve() {
    let mut worst: f64 = 0.0;
    for (name, load) in [("box", "force_center"), ("one_square_hole", "force_center"), ("box", "force_edge")] {
        let (scene, files, mesh) = scene(name);
        let (c_ref, p, c_half) = reference_correction(&scene, &files, &mesh, load);
        // The load point lies on the 2.5 mm grid of these scenes.
        let (t, k) = tables_at(&scene, &files, &mesh, "7", 0.0025, p, false);
        assert!((t.grid.point(k) - p).norm() < 1e-9, "{name}/{load}: the load point is not a grid point");
        let c = t.compliance[t.row_of(k).unwrap()];
        let rel = (c - c_ref).abs() / c_ref.abs();
        println!(
            "{name}/{load}: body compliance {c:.4e} m/N (P2 h7), reference {c_ref:.4e} m/N (half-space disc {c_half:.4e} m/N): {:.1} % of the correction, {:.2} % of the total",
            100.0 * rel,
            100.0 * (c - c_ref).abs() / (c_ref + c_half)
        );
        assert!(c.signum() == c_ref.signum(), "{name}/{load}: wrong sign");
        worst = worst.max(rel);
    }
    assert!(worst < 0.10, "worst {worst}");
}

/// On `one_round_hole` (`force_center`, above the hole), the 7 mm mesh, straight against
/// curved (isoparametric) elements along the hole's wall. Printed: the tables' point compliance
/// against the reference (the measure of `correction_compliance_matches_the_references_full_solve`,
/// bound 10 % of the correction for both) and the like-for-like disc-averaged correction
/// ([`disc_correction`]) against the same reference value; bound: the curved error at most the
/// straight error on the like-for-like measure.
#[test]
fn curved_correction_compliance_on_one_round_hole() {
    let (name, load) = ("one_round_hole", "force_center");
    let (scene, files, mesh) = scene(name);
    let (c_ref, p, c_half) = reference_correction(&scene, &files, &mesh, load);
    let mut point = [0.0; 2];
    let mut disc = [0.0; 2];
    for (i, curved) in [false, true].into_iter().enumerate() {
        let (t, k) = tables_at(&scene, &files, &mesh, "7", 0.0025, p, curved);
        assert!((t.grid.point(k) - p).norm() < 1e-9, "{name}/{load}: the load point is not a grid point");
        let c = t.compliance[t.row_of(k).unwrap()];
        let (d, n_curved) = disc_correction(&scene, &files, &mesh, load, "7", curved);
        point[i] = (c - c_ref) / c_ref.abs();
        disc[i] = (d - c_ref) / c_ref.abs();
        println!(
            "{name}/{load} P2 h7 {} ({} curved elements): point compliance {c:.5e} m/N ({:+.2} % of the correction, {:+.3} % of the total), disc-averaged {d:.5e} m/N ({:+.2} %, {:+.3} %); reference {c_ref:.5e} m/N (half-space disc {c_half:.4e} m/N)",
            if curved { "curved" } else { "straight" },
            t.stats.system.curved_elements,
            100.0 * point[i],
            100.0 * (c - c_ref) / (c_ref + c_half),
            100.0 * disc[i],
            100.0 * (d - c_ref) / (c_ref + c_half),
        );
        assert!(c.signum() == c_ref.signum(), "{name}/{load}: wrong sign");
        assert_eq!(t.stats.system.curved_elements > 0, curved);
        assert_eq!(n_curved, t.stats.system.curved_elements);
    }
    println!(
        "point compliance: straight {:+.2} %, curved {:+.2} % (bound 10 %); disc-averaged: straight {:+.2} %, curved {:+.2} % (bound: curved <= straight)",
        100.0 * point[0],
        100.0 * point[1],
        100.0 * disc[0],
        100.0 * disc[1]
    );
    assert!(point[0].abs() < 0.10 && point[1].abs() < 0.10);
    assert!(disc[1].abs() <= disc[0].abs());
}

/// The round-hole scenes' `force_center` on the 10 and 7 mm meshes (others with
/// `SKELBENCH_SUBTRACT_MESHES=10,7,5`), straight against curved elements along the hole walls:
/// the body compliance at the load point against the reference's (the measure of
/// `correction_compliance_matches_the_references_full_solve`), the like-for-like
/// disc-averaged correction ([`disc_correction`]) and the model's relative L2 field error
/// over the render surface (area-weighted, as the suite scores it), all printed. Bounds: the
/// curved point compliance within 10 % of the correction, curved at least as close as straight
/// on the disc-averaged correction, and a field error at most the straight one's plus 0.1 %
/// (on the 5 mm mesh both reach a floor near 1.4 % that the walls' faceting no longer sets).
#[test]
fn round_holes_straight_against_curved() {
    use skelbench_subtract::{ContactLaw, SubtractModel};
    let sizes = std::env::var("SKELBENCH_SUBTRACT_MESHES").unwrap_or_else(|_| "10,7".into());
    let mut worst_curved_point: f64 = 0.0;
    let mut ok = true;
    for name in ["one_round_hole", "two_round_holes"] {
        let load = "force_center";
        let (scene, files, mesh) = scene(name);
        let (c_ref, p, c_half) = reference_correction(&scene, &files, &mesh, load);
        let reference = Reference::read_for(&scene, &files, load, &mesh).unwrap_or_else(|e| panic!("{e}"));
        let u_ref = &reference.steps[0].displacement;
        let areas = skelbench_scene::vertex_areas(&mesh.vertices, &mesh.triangles);
        let norm: f64 = u_ref.iter().zip(&areas).map(|(u, a)| a * u.norm_squared()).sum();
        println!("{name}/{load}: reference body compliance {c_ref:.5e} m/N (half-space disc {c_half:.4e} m/N)");
        for mm in sizes.split(',') {
            let volume = VolumeMesh::read_for(&scene, &files, mm).unwrap_or_else(|e| panic!("{e}"));
            let grid = ContactGrid::over_top_face(&scene, 0.0025);
            let corners = grid.corners_of(&[p]);
            let k = *corners.iter().min_by(|a, b| (grid.point(**a) - p).norm().total_cmp(&(grid.point(**b) - p).norm())).unwrap();
            assert!((grid.point(k) - p).norm() < 1e-9);
            let mut errors = [[0.0; 3]; 2];
            println!("  h{mm}:");
            for (i, curved) in [false, true].into_iter().enumerate() {
                let t = Tables::compute(&scene, &volume, &mesh, grid, Some(&corners), curved).unwrap_or_else(|e| panic!("{e}"));
                let c = t.compliance[t.row_of(k).unwrap()];
                let (n_curved, seconds) = (t.stats.system.curved_elements, t.stats.seconds);
                let (d, _) = disc_correction(&scene, &files, &mesh, load, mm, curved);
                let mut model = SubtractModel::new(&scene, &mesh, t, skelbench_subtract::factory::near_radius(&scene, &grid), ContactLaw::Sneddon);
                model.update(&ProbeState { point: p, load: ProbeLoad::Force(reference.steps[0].force) }).unwrap();
                let e2: f64 = model.displacements().iter().zip(u_ref).zip(&areas).map(|((u, r), a)| a * (u - r).norm_squared()).sum();
                let field = (e2 / norm).sqrt();
                errors[i] = [(c - c_ref) / c_ref.abs(), (d - c_ref) / c_ref.abs(), field];
                println!(
                    "    {:8} point {c:.5e} m/N ({:+.2} % of the correction, {:+.3} % of the total), disc-averaged {d:.5e} m/N ({:+.2} %, {:+.3} %), field L2 {:.2} %; {n_curved} curved elements, {seconds:.1} s",
                    if curved { "curved" } else { "straight" },
                    100.0 * errors[i][0],
                    100.0 * (c - c_ref) / (c_ref + c_half),
                    100.0 * errors[i][1],
                    100.0 * (d - c_ref) / (c_ref + c_half),
                    100.0 * field
                );
            }
            worst_curved_point = worst_curved_point.max(errors[1][0].abs());
            ok &= errors[1][1].abs() <= errors[0][1].abs() && errors[1][2] <= errors[0][2] + 1e-3;
        }
    }
    println!("worst curved point compliance {:.2} % of the correction (bound 10 %); curved at least as close on the disc-averaged correction, and on the field to 0.1 %: {ok}", 100.0 * worst_curved_point);
    assert!(worst_curved_point < 0.10 && ok);
}

/// The correction of a block much larger than the probe tends to zero: the block's compliance
/// at the centre of the top face over the half-space's under the footprint disc, for the box
/// scaled by 1 and by 4 (the same meshes scaled, the probe kept). By dimensional analysis a
/// consistent solver gives exactly `1 / L` here, so the test also catches any absolute length
/// left in the code (the grid, the kernel floor, the quadrature's subdivision, the lift of the
/// clamped values): bound 1e-6 relative on the ratio 4, and below 1 % of the half-space's at the
/// larger block.
#[test]
fn correction_vanishes_on_a_large_block() {
    let (scene, files, mesh) = scene("box");
    let volume = VolumeMesh::read_for(&scene, &files, "10").unwrap();
    let e_star = skelbench_contact::contact_modulus(scene.material.young, scene.material.poisson);
    let c_disc = 16.0 / (3.0 * std::f64::consts::PI.powi(2) * scene.probe.radius * e_star);
    let mut ratios = Vec::new();
    for s in [1.0, 4.0] {
        let mut sc = scene.clone();
        sc.solid.size *= s;
        let mut vol = volume.clone();
        vol.nodes.iter_mut().for_each(|p| *p *= s);
        vol.size *= s;
        let mut m = mesh.clone();
        m.vertices.iter_mut().for_each(|p| *p *= s);
        let grid = ContactGrid::over_top_face(&sc, 0.005 * s);
        let centre = Point2::new(0.5 * sc.solid.size.x, 0.5 * sc.solid.size.y);
        let k = grid.corners_of(&[centre])[0];
        let t = Tables::compute(&sc, &vol, &m, grid, Some(&[k]), false).unwrap();
        let c = t.compliance[t.row_of(k).unwrap()];
        println!("box x{s}: body compliance {c:.4e} m/N at ({:.3}, {:.3}) m, {:.2} % of the half-space disc's {c_disc:.4e} m/N", t.grid.point(k).x, t.grid.point(k).y, 100.0 * c / c_disc);
        ratios.push(c / c_disc);
    }
    let fall = ratios[0] / ratios[1];
    println!("ratio falls by {fall:.9} from x1 to x4 (1/L: 4, bound 1e-6 relative)");
    assert!((fall / 4.0 - 1.0).abs() < 1e-6 && ratios[1].abs() < 0.01);
}

/// `box` is symmetric about `x = Lx/2` and `y = Ly/2`: the compliance at mirrored grid points
/// agrees to the volume mesh's own asymmetry (bound 2 % of the compliance).
#[test]
fn box_is_mirror_symmetric() {
    let (scene, files, mesh) = scene("box");
    let volume = VolumeMesh::read_for(&scene, &files, "10").unwrap();
    let grid = ContactGrid::over_top_face(&scene, 0.005);
    let (nx, ny) = (grid.count[0], grid.count[1]);
    let pick = [(3, 2), (nx - 4, 2), (3, ny - 3), (nx - 4, ny - 3)].map(|(i, j)| i + nx * j);
    let t = Tables::compute(&scene, &volume, &mesh, grid, Some(&pick), false).unwrap();
    let c: Vec<f64> = pick.iter().map(|k| t.compliance[t.row_of(*k).unwrap()]).collect();
    let spread = (c.iter().copied().fold(f64::NEG_INFINITY, f64::max) - c.iter().copied().fold(f64::INFINITY, f64::min)) / c[0].abs();
    println!("box: compliance at four mirrored points {c:?} m/N: spread {:.2} % (bound 2 %)", 100.0 * spread);
    assert!(spread < 0.02);
}

/// The cache refuses a file of other inputs (stale), a truncated one and one of another grid;
/// a fresh one reads back exactly.
#[test]
fn cache_refuses_stale_and_damaged_files() {
    let (scene, files, mesh) = scene("box");
    let volume = VolumeMesh::read_for(&scene, &files, "10").unwrap();
    let grid = ContactGrid::over_top_face(&scene, 0.005);
    let pick = grid.corners_of(&[Point2::new(0.05, 0.03)]);
    let t = Tables::compute(&scene, &volume, &mesh, grid, Some(&pick), false).unwrap();
    let key = cache::key(&scene, &volume, &mesh, "p2-h10mm-g5mm", &grid, Some(&pick)).unwrap();
    let dir = std::env::temp_dir().join(format!("skelbench-subtract-cache-{}", std::process::id()));
    let file = dir.join("t.bin");
    cache::write(&file, &key, &t).unwrap();
    let back = cache::read(&file, &key, &grid, mesh.vertices.len()).unwrap();
    assert_eq!(back.response, t.response);
    assert_eq!(back.compliance, t.compliance);
    assert!(back.stats.cached);
    // Another input: Poisson's ratio.
    let mut other = scene.clone();
    other.material.poisson = 0.45;
    let stale = cache::key(&other, &volume, &mesh, "p2-h10mm-g5mm", &grid, Some(&pick)).unwrap();
    assert_ne!(stale, key);
    assert_eq!(cache::read(&file, &stale, &grid, mesh.vertices.len()).unwrap_err(), cache::Refused::Stale);
    let mut g2 = grid;
    g2.count[0] += 1;
    assert!(matches!(cache::read(&file, &key, &g2, mesh.vertices.len()), Err(cache::Refused::Invalid(_))));
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() - 3]).unwrap();
    let e = cache::read(&file, &key, &grid, mesh.vertices.len()).unwrap_err();
    println!("truncated cache file: {e:?}");
    assert!(matches!(e, cache::Refused::Invalid(_)));
    std::fs::remove_dir_all(&dir).ok();
}

/// Between two round holes 2 mm apart (`sweeps/spacing`, `spacing_30mm`) the 7 mm mesh has
/// elements that curving onto both cylinders would invert: they keep their midpoints straight
/// (before, the build failed there), and every element left curved is valid at its nodes.
#[test]
fn curving_that_would_invert_an_element_is_left_out() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../sweeps/spacing/meshes/scenes/spacing_30mm.toml");
    let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    let files = SceneFiles::new(&path, &scene.name);
    let volume = VolumeMesh::read_for(&scene, &files, "7").unwrap_or_else(|e| panic!("{e}"));
    let q = skelbench_subtract::p2::QuadraticMesh::from_linear_curved(&volume, &scene).unwrap_or_else(|e| panic!("{e}"));
    let curved = q.curved.iter().filter(|c| **c).count();
    println!("spacing_30mm, 7 mm: {curved} curved elements, {} kept straight to stay valid", q.straightened);
    assert!(q.straightened > 0 && curved > 0);
    let system = skelbench_subtract::correction::CorrectionSystem::new(&scene, &volume, true);
    assert!(system.is_ok(), "{:?}", system.err());
}
