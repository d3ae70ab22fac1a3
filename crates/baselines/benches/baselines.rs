//! Benchmarks of the baselines on the paper's largest scene (two_square_holes, 4,224 render
//! vertices): the Green's-function update for a `force` load and for an `indent` load, the
//! capacitance solve alone with 8 to 64 active nodes, the mass-spring update, the peers of the
//! contact (`peers`: the local/global split `green/p1-h5mm-hertz`, the half-space, one tick of the
//! time-stepped mass-spring `h7mm-ie` and, for the
//! ratio, the frame-skeleton's default update, all under the same `indent` at a fixed point),
//! and (printed, one build each) precompute time and memory of every configuration.
//!
//! Run: `cargo bench -p skelbench-baselines` (see the crate's README). `SKELBENCH_MESHES`
//! points at another copy of `meshes/` if set.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion};
use nalgebra::{DMatrix, Point2, Vector3};
use skelbench_baselines::capacitance::{self, ContactSolution};
use skelbench_baselines::{GreenFactory, HalfSpace, MassSpringFactory, MassSpringModel, GREEN_CONFIGURATIONS, MASS_SPRING_CONFIGURATIONS};
use skelbench_method::Method;
use skelbench_method::{ProbeLoad, ProbeState};
use skelbench_scene::{RenderMesh, Scene, SceneFiles};

const SCENE: &str = "two_square_holes";
const CONTACT: Point2<f64> = Point2::new(0.05, 0.03);

fn load() -> (Scene, RenderMesh) {
    let meshes = std::env::var_os("SKELBENCH_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes"));
    let path = meshes.join("scenes").join(format!("{SCENE}.toml"));
    let scene = Scene::from_path(&path).expect("scene");
    let files = SceneFiles::new(&path, &scene.name);
    let mesh = RenderMesh::read_for(&scene, &files).expect("render mesh");
    (scene, mesh)
}

fn precompute_table(scene: &Scene, mesh: &RenderMesh) {
    println!("precompute (one build each; lazy Green's functions not included):");
    for config in GREEN_CONFIGURATIONS {
        let t = Instant::now();
        let m = GreenFactory.build_green(scene, mesh, config).expect("build");
        let p = m.model.precompute();
        println!(
            "  green/{config}: {:.3} s (factorisation {:.3} s), {} unknowns, {} factor entries, {:.1} MB",
            t.elapsed().as_secs_f64(),
            p.factor_seconds,
            p.unknowns,
            p.factor_entries,
            m.model.memory_bytes() as f64 / 1e6
        );
    }
    for c in MASS_SPRING_CONFIGURATIONS {
        let t = Instant::now();
        let m = MassSpringFactory.build_mass_spring(scene, mesh, c.name).expect("build");
        let seconds = t.elapsed().as_secs_f64();
        match &m.model {
            MassSpringModel::Static(model) => {
                let s = model.summary();
                println!(
                    "  mass-spring/{}: {seconds:.3} s, {} springs ({} zero), fit residual {:.3}, {:.1} MB",
                    c.name,
                    s.springs,
                    s.zero_springs,
                    s.relative_residual,
                    model.memory_bytes() as f64 / 1e6
                );
            }
            MassSpringModel::TimeStepped(model) => {
                let s = model.summary();
                println!(
                    "  mass-spring/{}: {seconds:.3} s, {} springs, omega_1 {:.0} rad/s, alpha {:.0} 1/s, {} factor entries, {} contact columns, {:.1} MB",
                    c.name,
                    s.network.springs,
                    s.omega_1,
                    s.alpha,
                    s.factor_entries,
                    s.contact_columns,
                    model.memory_bytes() as f64 / 1e6
                );
            }
        }
    }
}

fn bench_green(c: &mut Criterion, scene: &Scene, mesh: &RenderMesh) {
    let nv = mesh.vertices.len();
    for (group, load) in [("green_force", ProbeLoad::Force(Vector3::new(0.0, 0.0, -2.0))), ("green_indent", ProbeLoad::Depth(1e-3))] {
        let mut g = c.benchmark_group(group);
        for config in GREEN_CONFIGURATIONS {
            let mut m = GreenFactory.build_green(scene, mesh, config).expect("build");
            m.model.warm_up(&[CONTACT]).expect("warm-up");
            let mut i = 0u32;
            g.bench_function(BenchmarkId::new(config, nv), |b| {
                b.iter(|| {
                    i = i.wrapping_add(1);
                    let s = 1.0 + 1e-3 * f64::from(i % 64);
                    let l = match load {
                        ProbeLoad::Force(f) => ProbeLoad::Force(f * s),
                        ProbeLoad::Depth(d) => ProbeLoad::Depth(d * s),
                    };
                    let r = m.model.update(black_box(&ProbeState { point: CONTACT, load: l })).expect("update");
                    black_box(r.2[0].z + r.0.z)
                })
            });
            if group == "green_indent" {
                println!("  {config}: {} active nodes at d = 1 mm", m.model.stats().active_nodes);
            }
        }
        g.finish();
    }
}

fn bench_capacitance(c: &mut Criterion, scene: &Scene, mesh: &RenderMesh) {
    // The capacitance matrix of the n top-face nodes nearest the contact point, from the finest
    // mesh's Green's functions; a uniform penetration (a flat punch) keeps every node active.
    let m = GreenFactory.build_green(scene, mesh, "p1-h3.5mm").expect("build");
    let top = m.model.top();
    let mut order: Vec<usize> = (0..top.nodes.len()).collect();
    order.sort_by(|&a, &b| (top.xy[a] - CONTACT).norm().total_cmp(&(top.xy[b] - CONTACT).norm()));
    let nmax = 64;
    let nodes: Vec<usize> = order[..nmax].iter().map(|&t| top.nodes[t]).collect();
    let cols: Vec<Vec<Vector3<f64>>> = nodes.iter().map(|&n| m.model.fem().solve(&[(n, Vector3::new(0.0, 0.0, 1.0))])).collect();
    let mut g = c.benchmark_group("capacitance_solve");
    for n in [8usize, 16, 32, 64] {
        let mut cm = DMatrix::from_fn(n, n, |i, j| cols[j][nodes[i]].z);
        let p = vec![1e-4; n];
        let mut sol = ContactSolution::default();
        capacitance::solve(&mut cm, &p, &mut sol).expect("solve");
        println!("  n = {n}: {} active after {} iterations", sol.active.len(), sol.iterations);
        g.bench_function(BenchmarkId::new("active", n), |b| {
            b.iter(|| {
                capacitance::solve(&mut cm, black_box(&p), &mut sol).expect("solve");
                black_box(sol.total())
            })
        });
    }
    g.finish();
}

fn bench_mass_spring(c: &mut Criterion, scene: &Scene, mesh: &RenderMesh) {
    let mut g = c.benchmark_group("mass_spring_force");
    g.sample_size(10);
    for cfg in MASS_SPRING_CONFIGURATIONS {
        let mut m = MassSpringFactory.build_mass_spring(scene, mesh, cfg.name).expect("build");
        let MassSpringModel::Static(model) = &mut m.model else { continue };
        let mut i = 0u32;
        g.bench_function(BenchmarkId::new(cfg.name, mesh.vertices.len()), |b| {
            b.iter(|| {
                i = i.wrapping_add(1);
                // Restart from rest so that each update does the work of a fresh load.
                model.reset();
                let f = Vector3::new(0.0, 0.0, -2.0 - 1e-3 * f64::from(i % 64));
                let r = model.update(black_box(&ProbeState { point: CONTACT, load: ProbeLoad::Force(f) })).expect("update");
                black_box(r.2[0].z)
            })
        });
        let r = model.report();
        println!("  {}: {} CG iterations, converged {}", cfg.name, r.iterations, r.converged);
    }
    g.finish();
    // One implicit-Euler tick with the probe pressed 1 mm (a held contact: the steady cost).
    let mut g = c.benchmark_group("mass_spring_tick");
    for cfg in MASS_SPRING_CONFIGURATIONS {
        let mut m = MassSpringFactory.build_mass_spring(scene, mesh, cfg.name).expect("build");
        let MassSpringModel::TimeStepped(model) = &mut m.model else { continue };
        let mut i = 0u32;
        g.bench_function(BenchmarkId::new(cfg.name, mesh.vertices.len()), |b| {
            b.iter(|| {
                i = i.wrapping_add(1);
                let d = ProbeLoad::Depth(1e-3 * (1.0 + 1e-3 * f64::from(i % 64)));
                black_box(model.update(black_box(&ProbeState { point: CONTACT, load: d })).expect("update").0)
            })
        });
    }
    g.finish();
}

/// The update of the local/global split, of the half-space and of the frame-skeleton's default
/// reading, at the same contact point and depths (the contact does not move: no rebuild), in
/// one group so that their ratio is measured in one run.
fn bench_peers(c: &mut Criterion, scene: &Scene, mesh: &RenderMesh) {
    let nv = mesh.vertices.len();
    let mut g = c.benchmark_group("peers");
    let depth = |i: u32| ProbeLoad::Depth(1e-3 * (1.0 + 1e-3 * f64::from(i % 64)));
    let mut split = GreenFactory.build_green(scene, mesh, "p1-h5mm-hertz").expect("build");
    let mut i = 0u32;
    g.bench_function(BenchmarkId::new("green/p1-h5mm-hertz", nv), |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            black_box(split.model.update_local_global(&ProbeState { point: CONTACT, load: depth(i) }).expect("update").0)
        })
    });
    let mut half = HalfSpace::new(scene, mesh, false);
    g.bench_function(BenchmarkId::new("halfspace/hertz", nv), |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            black_box(half.update(&ProbeState { point: CONTACT, load: depth(i) }).expect("update").0)
        })
    });
    let mut spring = MassSpringFactory.build_mass_spring(scene, mesh, "h7mm-ie").expect("build");
    g.bench_function(BenchmarkId::new("mass-spring/h7mm-ie", nv), |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            black_box(spring.update(&ProbeState { point: CONTACT, load: depth(i) }).expect("update").force)
        })
    });
    let mut frame = skelbench_frame::FrameSkeleton::from_render_mesh(scene, mesh, skelbench_frame::Options::corrected()).expect("build");
    g.bench_function(BenchmarkId::new("frame/corrected", nv), |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            black_box(frame.update(&ProbeState { point: CONTACT, load: depth(i) }).expect("update").force)
        })
    });
    g.finish();
}

fn main() {
    let (scene, mesh) = load();
    if std::env::args().any(|a| a == "peers") {
        // `cargo bench -p skelbench-baselines -- peers`: the peers' group alone.
        let mut c = Criterion::default().configure_from_args();
        bench_peers(&mut c, &scene, &mesh);
        c.final_summary();
        return;
    }
    precompute_table(&scene, &mesh);
    let mut c = Criterion::default().configure_from_args();
    bench_green(&mut c, &scene, &mesh);
    bench_capacitance(&mut c, &scene, &mesh);
    bench_mass_spring(&mut c, &scene, &mesh);
    bench_peers(&mut c, &scene, &mesh);
    c.final_summary();
}
