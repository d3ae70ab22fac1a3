//! Benchmarks of the frame-skeleton model on the paper's largest scene (two_square_holes,
//! 4,212 render vertices): one update (depth load, and a force with a tangential part), a
//! rebuild when the contact moves, precompute, and a plain stream over the bytes the depth
//! update reads and writes, with the update's ratio to it; then, outside criterion, the
//! rebuild's median, p99 and p99.9 over 4,000 contact moves per preset.
//!
//! Run: `cargo bench -p skelbench-frame` (see the crate's README).

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion};
use nalgebra::{Point2, Vector3};
use skelbench_frame::{FrameSkeleton, Options, ProbeLoad, ProbeState};
use skelbench_scene::{RenderMesh, Scene, SceneFiles};

const SCENE: &str = "two_square_holes";

fn load() -> (Scene, RenderMesh) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes/scenes").join(format!("{SCENE}.toml"));
    let scene = Scene::from_path(&path).expect("scene");
    let files = SceneFiles::new(&path, &scene.name);
    let mesh = RenderMesh::read_for(&scene, &files).expect("render mesh");
    (scene, mesh)
}

fn presets() -> [(&'static str, Options); 3] {
    [("paper", Options::paper()), ("corrected", Options::corrected()), ("stiffness", Options::stiffness())]
}

const CONTACT: Point2<f64> = Point2::new(0.05, 0.03);

/// Group `group`: every preset's warm update at the contact point [`CONTACT`], the `i`-th
/// update under `load(i)` (varied so that nothing is constant-folded).
fn bench_updates(c: &mut Criterion, scene: &Scene, mesh: &RenderMesh, group: &str, load: impl Fn(u32) -> ProbeLoad) {
    let mut group = c.benchmark_group(group);
    for (name, options) in presets() {
        let mut model = FrameSkeleton::from_render_mesh(scene, mesh, options).unwrap();
        model.rebuild(CONTACT).unwrap();
        let mut i = 0u32;
        group.bench_function(BenchmarkId::new(name, mesh.vertices.len()), |b| {
            b.iter(|| {
                i = i.wrapping_add(1);
                let r = model.update(black_box(&ProbeState { point: CONTACT, load: load(i) })).unwrap();
                black_box(r.displacements[0].z + r.force.z)
            })
        });
    }
    group.finish();
}

fn bench_update(c: &mut Criterion, scene: &Scene, mesh: &RenderMesh) {
    bench_updates(c, scene, mesh, "update", |i| ProbeLoad::Depth(1e-4 + 1e-7 * f64::from(i % 64)));
    // A force with a tangential part: the frames are solved for it and the field summed.
    bench_updates(c, scene, mesh, "update_oblique_force", |i| ProbeLoad::Force(Vector3::new(0.05, -0.02, -0.5 - 1e-3 * f64::from(i % 64))));
}

fn bench_rebuild(c: &mut Criterion, scene: &Scene, mesh: &RenderMesh) {
    let mut group = c.benchmark_group("rebuild");
    let points = [Point2::new(0.05, 0.03), Point2::new(0.038, 0.03), Point2::new(0.061, 0.022), Point2::new(0.045, 0.037)];
    for (name, options) in presets() {
        let mut model = FrameSkeleton::from_render_mesh(scene, mesh, options).unwrap();
        let mut i = 0usize;
        group.bench_function(BenchmarkId::new(name, mesh.vertices.len()), |b| {
            b.iter(|| {
                i += 1;
                model.rebuild(black_box(points[i % points.len()])).unwrap();
            })
        });
    }
    group.finish();
}

fn bench_precompute(c: &mut Criterion, scene: &Scene, mesh: &RenderMesh) {
    let mut group = c.benchmark_group("precompute");
    group.sample_size(10);
    for (name, options) in presets() {
        group.bench_function(BenchmarkId::new(name, mesh.vertices.len()), |b| {
            b.iter(|| black_box(FrameSkeleton::from_render_mesh(scene, mesh, options).unwrap()))
        });
    }
    group.finish();
}

/// A plain stream over as many bytes as the depth update reads (`input`, f64 values) and
/// writes (`output`, Vector3 values): one summing pass over the input, one writing pass over
/// the output.
fn stream(input: &[f64], output: &mut [Vector3<f64>]) -> f64 {
    // Eight independent sums, so that the read is bandwidth-bound, not latency-bound.
    let mut acc = [0.0f64; 8];
    let chunks = input.chunks_exact(8);
    let tail: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for i in 0..8 {
            acc[i] += c[i];
        }
    }
    let s = acc.iter().sum::<f64>() + tail;
    let v = Vector3::new(s, s, s);
    output.iter_mut().for_each(|o| *o = v);
    s
}

fn bench_stream(c: &mut Criterion, model: &FrameSkeleton) -> (Vec<f64>, Vec<Vector3<f64>>) {
    let (read_bytes, written_bytes) = model.update_traffic();
    let (read, written) = (read_bytes.div_ceil(8), written_bytes.div_ceil(24));
    let input: Vec<f64> = (0..read).map(|i| i as f64 * 1e-9).collect();
    let mut output = vec![Vector3::zeros(); written];
    let mut group = c.benchmark_group("stream");
    group.bench_function(BenchmarkId::new("same_bytes", model.update_bytes()), |b| b.iter(|| black_box(stream(black_box(&input), &mut output))));
    group.finish();
    (input, output)
}

/// This thread's CPU time (ns), `CLOCK_THREAD_CPUTIME_ID`: it does not advance while the
/// thread is descheduled (Linux; elsewhere the wall clock's quantiles stand alone).
#[cfg(target_os = "linux")]
fn thread_cpu_ns() -> Option<u64> {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut t = Timespec { sec: 0, nsec: 0 };
    // SAFETY: `t` is a valid `timespec` for the call to fill.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) };
    (rc == 0).then(|| t.sec as u64 * 1_000_000_000 + t.nsec as u64)
}

#[cfg(not(target_os = "linux"))]
fn thread_cpu_ns() -> Option<u64> {
    None
}

/// Median, p99 and p99.9 of sorted samples (ns), in us.
fn quantiles(t: &mut [f64]) -> (f64, f64, f64, f64) {
    t.sort_by(f64::total_cmp);
    let n = t.len();
    let q = |f: f64| t[((n as f64 * f) as usize).min(n - 1)] / 1e3;
    (q(0.5), q(0.99), q(0.999), t[n - 1] / 1e3)
}

/// The rebuild's latency quantiles outside criterion: `n` rebuilds of every preset, the contact
/// cycling over four points (each rebuild a move), each timed alone by the wall clock and by
/// the thread's CPU time (which leaves out the time the thread was descheduled: on a shared
/// machine the wall clock's p99.9 is the scheduler's time slice, milliseconds); prints median,
/// p99, p99.9 and max (us) per preset and clock.
fn rebuild_quantiles(scene: &Scene, mesh: &RenderMesh, n: usize) {
    let points = [Point2::new(0.05, 0.03), Point2::new(0.038, 0.03), Point2::new(0.061, 0.022), Point2::new(0.045, 0.037)];
    for (name, options) in presets() {
        let mut model = FrameSkeleton::from_render_mesh(scene, mesh, options).unwrap();
        for i in 0..200 {
            model.rebuild(points[i % points.len()]).unwrap();
        }
        let (mut wall, mut cpu) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..n {
            let p = black_box(points[i % points.len()]);
            let c0 = thread_cpu_ns();
            let start = Instant::now();
            model.rebuild(p).unwrap();
            let elapsed = start.elapsed().as_nanos() as f64;
            if let (Some(a), Some(b)) = (c0, thread_cpu_ns()) {
                cpu.push(b.saturating_sub(a) as f64);
            }
            wall.push(elapsed);
        }
        let v = mesh.vertices.len();
        let (m, p99, p999, max) = quantiles(&mut wall);
        println!("rebuild quantiles ({name}, {v} vertices, {n} contact moves, wall clock): median {m:.2} us, p99 {p99:.2} us, p99.9 {p999:.2} us, max {max:.2} us");
        if !cpu.is_empty() {
            let (m, p99, p999, max) = quantiles(&mut cpu);
            println!("rebuild quantiles ({name}, {v} vertices, {n} contact moves, thread CPU time): median {m:.2} us, p99 {p99:.2} us, p99.9 {p999:.2} us, max {max:.2} us");
        }
    }
}

/// What the machine does to the tail of a fixed amount of work: `n` contact-move rebuilds of
/// `corrected` interleaved one for one with `n` runs of a kernel whose work never varies (the
/// plain stream repeated until its median matches the rebuild's), each timed alone by the wall
/// clock; prints both kernels' median and p99.9. Where the fixed kernel's p99.9 is as far above
/// its median as the rebuild's, the rebuild's tail is the machine's (interrupts, the
/// hypervisor), not variable work in the rebuild.
fn machine_tail(model: &mut FrameSkeleton, input: &[f64], output: &mut [Vector3<f64>], n: usize) {
    let points = [Point2::new(0.05, 0.03), Point2::new(0.038, 0.03), Point2::new(0.061, 0.022), Point2::new(0.045, 0.037)];
    let rebuild = median_ns(|| { model.rebuild(black_box(points[1])).unwrap(); model.rebuild(black_box(points[0])).unwrap(); }, 200) / 2.0;
    let once = median_ns(|| { black_box(stream(black_box(input), output)); }, 200);
    let k = ((rebuild / once).round() as usize).max(1);
    let (mut tr, mut tf) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let p = black_box(points[i % points.len()]);
        let start = Instant::now();
        model.rebuild(p).unwrap();
        tr.push(start.elapsed().as_nanos() as f64);
        let start = Instant::now();
        for _ in 0..k {
            black_box(stream(black_box(input), output));
        }
        tf.push(start.elapsed().as_nanos() as f64);
    }
    let (rm, _, r999, _) = quantiles(&mut tr);
    let (fm, _, f999, _) = quantiles(&mut tf);
    println!(
        "machine tail ({n} of each, interleaved, wall clock): rebuild (corrected) median {rm:.2} us, p99.9 {r999:.2} us (x{:.2}); fixed work ({k} streams) median {fm:.2} us, p99.9 {f999:.2} us (x{:.2})",
        r999 / rm,
        f999 / fm
    );
}

/// The machine's floor under a p99.9 target: a kernel of fixed work (the plain stream repeated
/// 1, 2, 4, ... 32 times) timed `n` times at each size, the sizes interleaved, by the wall
/// clock; prints per size the median, the p99.9 and the share of runs more than 10 us above
/// the median (the machine's interruptions: a rate per microsecond of work times their
/// length), and the largest median whose p99.9 is within `target_us`. No kernel of a longer
/// median meets that p99.9 on this machine, whatever it computes.
fn machine_floor(input: &[f64], output: &mut [Vector3<f64>], n: usize, target_us: f64) {
    let reps = [1usize, 2, 4, 8, 16, 32];
    let mut t: Vec<Vec<f64>> = reps.iter().map(|_| Vec::with_capacity(n)).collect();
    for _ in 0..n {
        for (k, &r) in reps.iter().enumerate() {
            let start = Instant::now();
            for _ in 0..r {
                black_box(stream(black_box(input), output));
            }
            t[k].push(start.elapsed().as_nanos() as f64);
        }
    }
    let mut best: Option<f64> = None;
    let mut parts = Vec::new();
    for (k, &r) in reps.iter().enumerate() {
        let (m, _, p999, _) = quantiles(&mut t[k]);
        let hit = t[k].iter().filter(|&&x| x > (m + 10.0) * 1e3).count() as f64 / n as f64;
        parts.push(format!("{r} streams median {m:.2} us p99.9 {p999:.2} us ({:.3} % > median + 10 us)", 100.0 * hit));
        if p999 <= target_us {
            best = Some(best.map_or(m, |b: f64| b.max(m)));
        }
    }
    println!(
        "machine floor ({n} of each size, interleaved, wall clock): {}; largest median with p99.9 <= {target_us} us: {}",
        parts.join("; "),
        best.map_or("none".to_string(), |b| format!("{b:.2} us"))
    );
}

fn median_ns(mut f: impl FnMut(), reps: usize) -> f64 {
    let mut t = Vec::with_capacity(reps);
    for _ in 0..reps {
        let start = Instant::now();
        f();
        t.push(start.elapsed().as_nanos() as f64);
    }
    t.sort_by(f64::total_cmp);
    t[reps / 2]
}

fn main() {
    let (scene, mesh) = load();
    let mut c = Criterion::default().configure_from_args();
    bench_update(&mut c, &scene, &mesh);
    bench_rebuild(&mut c, &scene, &mesh);
    bench_precompute(&mut c, &scene, &mesh);
    let mut model = FrameSkeleton::from_render_mesh(&scene, &mesh, Options::corrected()).unwrap();
    model.rebuild(CONTACT).unwrap();
    let (input, mut output) = bench_stream(&mut c, &model);
    c.final_summary();
    rebuild_quantiles(&scene, &mesh, 4000);
    machine_tail(&mut model, &input, &mut output, 4000);
    machine_floor(&input, &mut output, 10_000, 33.0);
    // The roofline ratio, interleaved in one loop so that both see the same machine load.
    let state = ProbeState { point: CONTACT, load: ProbeLoad::Depth(2e-4) };
    let (mut tu, mut ts) = (Vec::new(), Vec::new());
    for _ in 0..50 {
        tu.push(median_ns(|| { black_box(model.update(black_box(&state)).unwrap().displacements[0]); }, 100));
        ts.push(median_ns(|| { black_box(stream(black_box(&input), &mut output)); }, 100));
    }
    tu.sort_by(f64::total_cmp);
    ts.sort_by(f64::total_cmp);
    let (u, s) = (tu[25], ts[25]);
    println!(
        "roofline: update (corrected) median {:.2} us, stream over the same {} bytes ({} read, {} written) median {:.2} us, ratio {:.2}; model memory {} bytes for {} vertices ({:.0} bytes per vertex)",
        u / 1e3,
        model.update_bytes(),
        model.update_traffic().0,
        model.update_traffic().1,
        s / 1e3,
        u / s,
        model.memory_bytes(),
        mesh.vertices.len(),
        model.memory_bytes() as f64 / mesh.vertices.len() as f64
    );
}
