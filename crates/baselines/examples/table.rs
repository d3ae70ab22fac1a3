//! Accuracy and cost of every baseline configuration against the committed references: per
//! scene, configuration and load step, the area-weighted relative L2 error of the displacement
//! field over the render surface, the same over the dent, the ratio of the peak displacements
//! `max_v |u_M(v)| / max_v |u_R(v)|`, and the force error (the suite's
//! metrics, `reports/README.md` "Metrics", `crates/metrics/src/lib.rs`), the median update time, the first
//! update's time (lazy Green's functions), the precompute time and the memory; then the same
//! per scene and configuration as ranges over the steps (the table of the README).
//!
//! `e_L2 = sqrt(sum_v a_v |u_M(v) - u_R(v)|^2 / sum_v a_v |u_R(v)|^2)`, `a_v` a third of the
//! areas of the render triangles with corner `v`; the dent error is the same sum over the
//! vertices with `|u_R(v)| >= 10 %` of `max_v |u_R(v)|`. Predicting no motion scores exactly
//! 100 % on both (the same sums in the same order); a field that is exactly zero is marked.
//!
//! Run: `cargo run --release -p skelbench-baselines --example table [-- SCENE ...] [--method green|mass-spring] [--meshes DIR]`

use std::path::PathBuf;
use std::time::Instant;

use nalgebra::Vector3;
use skelbench_baselines::{GreenFactory, GreenMethod, MassSpringFactory, MassSpringMethod, MassSpringModel};
use skelbench_method::{Method, MethodError, MethodFactory, ProbeLoad, ProbeState};

/// A built baseline, kept concrete for its diagnostics.
enum Built {
    Green(GreenMethod),
    Spring(MassSpringMethod),
}

impl Built {
    fn build(family: &str, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Built, MethodError> {
        if family == "green" {
            GreenFactory.build_green(scene, mesh, config).map(Built::Green)
        } else {
            MassSpringFactory.build_mass_spring(scene, mesh, config).map(Built::Spring)
        }
    }

    fn method(&mut self) -> &mut dyn Method {
        match self {
            Built::Green(m) => m,
            Built::Spring(m) => m,
        }
    }

    /// What the solver did in the last update.
    fn note(&self) -> String {
        match self {
            Built::Green(m) => {
                let s = m.model.stats();
                format!("{} columns, {} active", s.columns_solved, s.active_nodes)
            }
            Built::Spring(m) => match &m.model {
                MassSpringModel::Static(model) => {
                    let r = model.report();
                    format!("{} CG it., {}, {} active", r.iterations, if r.converged { "converged" } else { "budget spent" }, r.active_nodes)
                }
                MassSpringModel::TimeStepped(model) => format!("one tick of {} s", model.options().step),
            },
        }
    }
}
use skelbench_scene::{LoadKind, Reference, RenderMesh, Scene, SceneFiles};

/// Fraction of the reference's peak displacement above which a vertex is in the dent.
const DENT_FRACTION: f64 = 0.1;

/// `(e_L2, e_dent)`, dimensionless. The dent and the rest are summed apart and the whole is
/// their sum, so that the zero field scores exactly 1 on both.
fn field_errors(method: &[Vector3<f64>], reference: &[Vector3<f64>], areas: &[f64]) -> (f64, f64) {
    assert!(method.len() == reference.len() && areas.len() == reference.len(), "one value per render vertex");
    let peak = reference.iter().map(|u| u.norm()).fold(0.0, f64::max);
    assert!(peak > 0.0, "the reference field is zero");
    let (mut e_dent, mut e_far, mut r_dent, mut r_far) = (0.0, 0.0, 0.0, 0.0);
    for ((m, r), a) in method.iter().zip(reference).zip(areas) {
        let (e2, r2) = ((m - r).norm_squared(), r.norm_squared());
        if r.norm() >= DENT_FRACTION * peak {
            e_dent += a * e2;
            r_dent += a * r2;
        } else {
            e_far += a * e2;
            r_far += a * r2;
        }
    }
    (((e_dent + e_far) / (r_dent + r_far)).sqrt(), (e_dent / r_dent).sqrt())
}

/// One measured step, kept for the per-configuration table.
struct Row {
    family: usize,
    scene: usize,
    config: usize,
    label: String,
    indent: bool,
    rel_l2: f64,
    dent: f64,
    force: Option<f64>,
    zero: bool,
    median_us: f64,
    first_ms: f64,
    pre: f64,
    memory_mb: f64,
}

/// `min–max` of the values, with `digits` decimals; empty for none.
fn range(values: impl Iterator<Item = f64>, digits: usize) -> String {
    let v: Vec<f64> = values.collect();
    if v.is_empty() {
        return String::new();
    }
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!("{lo:.digits$}–{hi:.digits$}")
}

/// A time in µs: one decimal below 100, none above.
fn micros(t: f64) -> String {
    if t < 100.0 { format!("{t:.1}") } else { format!("{t:.0}") }
}

fn main() {
    let started = Instant::now();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut scenes: Vec<String> = Vec::new();
    let mut only: Option<String> = None;
    let mut meshes: Option<PathBuf> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--method" {
            only = it.next().cloned();
        } else if a == "--meshes" {
            meshes = it.next().map(PathBuf::from);
        } else {
            scenes.push(a.clone());
        }
    }
    let root = meshes.unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes")).join("scenes");
    if scenes.is_empty() {
        scenes = ["box", "one_square_hole", "one_round_hole", "two_square_holes", "two_round_holes"].map(String::from).to_vec();
    }
    let factories: Vec<Box<dyn MethodFactory>> = vec![Box::new(GreenFactory), Box::new(MassSpringFactory)];
    let mut rows: Vec<Row> = Vec::new();
    let mut failures: Vec<String> = Vec::new();
    println!("| scene | method | load | step | relative L2 error (%) | dent relative L2 error (%) | peak ratio (%) | force error (%) | median update (µs) | first update (ms) | precompute (s) | memory (MB) | solver |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (si, name) in scenes.iter().enumerate() {
        let path = root.join(format!("{name}.toml"));
        let scene = Scene::from_path(&path).expect("scene");
        let files = SceneFiles::new(&path, &scene.name);
        let mesh = RenderMesh::read_for(&scene, &files).expect("render mesh");
        let areas = skelbench_scene::vertex_areas(&mesh.vertices, &mesh.triangles);
        for (fi, f) in factories.iter().enumerate() {
            if only.as_deref().is_some_and(|m| m != f.name()) {
                continue;
            }
            for (ci, config) in f.configurations().into_iter().enumerate() {
                let t0 = Instant::now();
                let mut built = match Built::build(f.name(), &scene, &mesh, &config) {
                    Ok(m) => m,
                    Err(e) => {
                        println!("| {name} | {}/{config} | | | failed: {e} | | | | | | | | |", f.name());
                        failures.push(format!("{name} {}/{config}: {e}", f.name()));
                        continue;
                    }
                };
                let pre = t0.elapsed().as_secs_f64();
                if built.method().time_step().is_some() {
                    // One update is one time step, not the static answer: the suite holds the
                    // probe until the network is at rest (`skelbench run --method mass-spring`).
                    println!("| {name} | {}/{config} | | | time-stepped: measured by `skelbench run` | | | | | | | | |", f.name());
                    continue;
                }
                let memory = built.method().memory_bytes();
                for load in &scene.loads {
                    let reference = Reference::read_for(&scene, &files, &load.name, &mesh).expect("reference");
                    let steps: Vec<ProbeLoad> = match &load.kind {
                        LoadKind::Force { force } => vec![ProbeLoad::Force(*force)],
                        LoadKind::Indent { depths } => depths.iter().map(|&d| ProbeLoad::Depth(d)).collect(),
                    };
                    for (s, l) in steps.iter().enumerate() {
                        let probe = ProbeState { point: load.point, load: *l };
                        let step_label = match l {
                            ProbeLoad::Depth(d) => format!("d = {} mm", d * 1e3),
                            ProbeLoad::Force(_) => "force".into(),
                        };
                        let t1 = Instant::now();
                        let first = built.method().update(&probe);
                        let first_ms = t1.elapsed().as_secs_f64() * 1e3;
                        let r = match first {
                            Ok(r) => (r.force, r.displacements.to_vec()),
                            Err(e) => {
                                println!("| {name} | {}/{config} | {} | {step_label} | failed: {e} | | | | | | | | |", f.name(), load.name);
                                failures.push(format!("{name} {}/{config} {} {step_label}: {e}", f.name(), load.name));
                                continue;
                            }
                        };
                        let step = &reference.steps[s];
                        let note = built.note();
                        let (rel_l2, dent) = field_errors(&r.1, &step.displacement, &areas);
                        let zero = r.1.iter().all(|u| *u == Vector3::zeros());
                        let peak_ratio = r.1.iter().map(|u| u.norm()).fold(0.0, f64::max) / step.displacement.iter().map(|u| u.norm()).fold(0.0, f64::max);
                        let ferr = match l {
                            ProbeLoad::Depth(_) => Some((r.0 - step.force).norm() / step.force.norm()),
                            ProbeLoad::Force(_) => None,
                        };
                        let reps = if f.name() == "green" { 201 } else { 5 };
                        let mut times = Vec::with_capacity(reps);
                        for _ in 0..reps {
                            let t = Instant::now();
                            let r = built.method().update(&probe).expect("repeat update");
                            std::hint::black_box(r.displacements[0]);
                            times.push(t.elapsed().as_secs_f64());
                        }
                        times.sort_by(f64::total_cmp);
                        let med = times[reps / 2] * 1e6;
                        println!(
                            "| {name} | {}/{config} | {} | {step_label} | {:.2} | {:.2} | {:.1} | {} | {med:.1} | {first_ms:.1} | {pre:.2} | {:.1} | {note}{} |",
                            f.name(),
                            load.name,
                            100.0 * rel_l2,
                            100.0 * dent,
                            100.0 * peak_ratio,
                            ferr.map_or(String::new(), |e| format!("{:.1}", 100.0 * e)),
                            memory as f64 / 1e6,
                            if zero { ", zero field" } else { "" }
                        );
                        rows.push(Row {
                            family: fi,
                            scene: si,
                            config: ci,
                            label: format!("{} {step_label}", load.name),
                            indent: matches!(l, ProbeLoad::Depth(_)),
                            rel_l2,
                            dent,
                            force: ferr,
                            zero,
                            median_us: med,
                            first_ms,
                            pre,
                            memory_mb: memory as f64 / 1e6,
                        });
                    }
                }
            }
        }
    }

    // Per scene and configuration, ranges over the steps; `green` first, then `mass-spring`.
    let mut keys: Vec<(usize, usize, usize)> = rows.iter().map(|r| (r.family, r.scene, r.config)).collect();
    keys.sort();
    keys.dedup();
    println!();
    println!("| scene | configuration | `force`: relative L2 error (%) | `force`: dent relative L2 error (%) | `indent`: relative L2 error (%) | `indent`: dent relative L2 error (%) | `indent`: force error (%) | median update, `force` (µs) | median update, `indent` (µs) | precompute (s) | memory (MB) | steps with the zero field |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for &(fi, si, ci) in &keys {
        let of: Vec<&Row> = rows.iter().filter(|r| (r.family, r.scene, r.config) == (fi, si, ci)).collect();
        let force: Vec<&&Row> = of.iter().filter(|r| !r.indent).collect();
        let indent: Vec<&&Row> = of.iter().filter(|r| r.indent).collect();
        let zero: Vec<&str> = of.iter().filter(|r| r.zero).map(|r| r.label.as_str()).collect();
        let times = |rs: &[&&Row]| match rs.iter().map(|r| r.median_us).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| (a.min(t), b.max(t))) {
            (lo, _) if lo.is_infinite() => String::new(),
            (lo, hi) if micros(lo) == micros(hi) => micros(lo),
            (lo, hi) => format!("{}–{}", micros(lo), micros(hi)),
        };
        println!(
            "| {} | {}/{} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.1} | {} |",
            scenes[si],
            factories[fi].name(),
            factories[fi].configurations()[ci],
            range(force.iter().map(|r| 100.0 * r.rel_l2), 1),
            range(force.iter().map(|r| 100.0 * r.dent), 1),
            range(indent.iter().map(|r| 100.0 * r.rel_l2), 1),
            range(indent.iter().map(|r| 100.0 * r.dent), 1),
            range(indent.iter().filter_map(|r| r.force).map(|e| 100.0 * e), 1),
            times(&force),
            times(&indent),
            of[0].pre,
            of[0].memory_mb,
            if zero.is_empty() { "none".to_string() } else { zero.join(", ") }
        );
    }

    // First-touch latency: the first `force` update per configuration, over the scenes.
    println!();
    for (fi, f) in factories.iter().enumerate() {
        for (ci, config) in f.configurations().iter().enumerate() {
            let first = range(rows.iter().filter(|r| (r.family, r.config) == (fi, ci) && !r.indent).map(|r| r.first_ms), 1);
            if !first.is_empty() {
                println!("first `force` update, {}/{config}: {first} ms", f.name());
            }
        }
    }
    for f in &failures {
        println!("failed: {f}");
    }
    println!("{} steps measured, {} failures, {:.1} s", rows.len(), failures.len(), started.elapsed().as_secs_f64());
}
