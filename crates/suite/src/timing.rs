//! The timing harness: a scripted probe trajectory over the top face, per-update latency, and
//! an optional counting allocator for the memory a method keeps after its precompute.

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use nalgebra::Point2;
use serde::{Deserialize, Serialize};
use skelbench_method::{Method, ProbeLoad, ProbeState};
use skelbench_scene::{LoadKind, Scene};

use skelbench_metrics::Latency;

/// How the trajectory is scripted. Its length is fixed in updates, never cut by wall time, so
/// that two runs time (and count failures over) the same updates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySpec {
    /// Timed updates (at least 1,000), unless a configuration declares a shorter prefix
    /// ([`skelbench_method::MethodFactory::timed_prefix`]).
    pub updates: usize,
    /// Untimed updates before them (the same path from its start); a configuration timed over
    /// a prefix of `n` updates warms up over `min(warmup, n / 20)`.
    pub warmup: usize,
    /// The contact point moves every this many updates (so rebuilds are part of the timing).
    pub hold: usize,
}

impl Default for TrajectorySpec {
    fn default() -> TrajectorySpec {
        TrajectorySpec { updates: 10_000, warmup: 500, hold: 10 }
    }
}

impl TrajectorySpec {
    /// `(timed updates, warm-up updates)` of a configuration that declares `prefix` (see
    /// [`TrajectorySpec::warmup`]).
    pub fn plan(&self, prefix: Option<usize>) -> (usize, usize) {
        match prefix {
            Some(n) if n < self.updates => (n.max(1), self.warmup.min(n / 20)),
            _ => (self.updates, self.warmup),
        }
    }
}

/// The scripted path of `spec.updates` probe states on `scene`: a Lissajous figure (3:2) over
/// the top face, inset by twice the probe radius from its edges, whose point changes every
/// `hold` updates, with the depth going up and down (7 cycles) between the smallest and the
/// largest `indent` depth of the scene (without `indent` loads: 5% to 20% of the probe radius).
pub fn trajectory(scene: &Scene, spec: &TrajectorySpec) -> Vec<ProbeState> {
    let size = scene.solid.size;
    let r = scene.probe.radius;
    let inset_x = (2.0 * r).min(0.25 * size.x);
    let inset_y = (2.0 * r).min(0.25 * size.y);
    let depths: Vec<f64> = scene
        .loads
        .iter()
        .filter_map(|l| match &l.kind {
            LoadKind::Indent { depths } => Some(depths.clone()),
            LoadKind::Force { .. } => None,
        })
        .flatten()
        .collect();
    let (dmin, dmax) = if depths.is_empty() {
        (0.05 * r, 0.2 * r)
    } else {
        (depths.iter().copied().fold(f64::INFINITY, f64::min), depths.iter().copied().fold(0.0, f64::max))
    };
    let n = spec.updates.max(1);
    let hold = spec.hold.max(1);
    let tau = std::f64::consts::TAU;
    (0..n)
        .map(|k| {
            let held = (k / hold * hold) as f64 / n as f64;
            let t = k as f64 / n as f64;
            let x = 0.5 * size.x + (0.5 * size.x - inset_x) * (3.0 * tau * held).sin();
            let y = 0.5 * size.y + (0.5 * size.y - inset_y) * (2.0 * tau * held + 0.25 * tau).sin();
            let d = dmin + (dmax - dmin) * (0.5 - 0.5 * (7.0 * tau * t).cos());
            ProbeState { point: Point2::new(x, y), load: ProbeLoad::Depth(d) }
        })
        .collect()
}

/// What a timed trajectory gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Latency of the updates that succeeded (failed ones are counted in `failed`, never mixed
    /// into the percentiles); `None` when none succeeded.
    pub latency: Option<Latency>,
    /// Updates timed (succeeded and failed).
    pub timed: usize,
    /// Updates of the whole trajectory; `timed < trajectory` when the configuration declares a
    /// prefix.
    pub trajectory: usize,
    /// Untimed warm-up updates run before.
    pub warmup: usize,
    /// The declared prefix, if any.
    pub prefix: Option<usize>,
    /// Timed updates whose contact point differed from the previous one.
    pub moves: usize,
    /// Timed updates that returned an error or non-finite output.
    pub failed: usize,
    /// The first such failure.
    pub first_failure: Option<String>,
}

/// Runs `warmup` untimed updates from the start of `path`, then times the first `timed`
/// updates of `path` (all of them if `timed >= path.len()`) with [`Instant`] around the call
/// alone. The counts are fixed: nothing depends on wall time. Failed updates (an error or a
/// non-finite force or displacement) are timed but kept out of the latency statistics.
pub fn time_updates(method: &mut dyn Method, path: &[ProbeState], warmup: usize, timed: usize, prefix: Option<usize>) -> Timing {
    for p in path.iter().cycle().take(warmup) {
        let _ = black_box(method.update(p).map(|r| r.force));
    }
    let n = timed.min(path.len());
    let mut samples = Vec::with_capacity(n);
    let mut failed = 0;
    let mut first_failure = None;
    let mut moves = 0;
    let mut last = None;
    for p in &path[..n] {
        if last != Some(p.point) {
            moves += 1;
            last = Some(p.point);
        }
        let start = Instant::now();
        let result = method.update(black_box(p));
        let dt = start.elapsed().as_secs_f64();
        let outcome = match result {
            Ok(r) => {
                let ok = r.force.iter().all(|x| x.is_finite()) && r.displacements.iter().all(|u| u.iter().all(|x| x.is_finite()));
                black_box(r.displacements.len());
                if ok { Ok(()) } else { Err("non-finite output".to_string()) }
            }
            Err(e) => Err(e.to_string()),
        };
        match outcome {
            Ok(()) => samples.push(dt),
            Err(e) => {
                failed += 1;
                first_failure.get_or_insert(e);
            }
        }
    }
    Timing {
        latency: (!samples.is_empty()).then(|| Latency::of(&samples)),
        timed: n,
        trajectory: path.len(),
        warmup,
        prefix: prefix.filter(|&p| p < path.len()),
        moves,
        failed,
        first_failure,
    }
}

static INSTALLED: AtomicBool = AtomicBool::new(false);
static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

/// A global allocator that counts the bytes in use (and their peak) on top of the system
/// allocator. A binary opts in with
/// `#[global_allocator] static A: skelbench_suite::CountingAllocator = skelbench_suite::CountingAllocator;`,
/// and the run then reports the bytes a method keeps after `build` and the peak during it.
pub struct CountingAllocator;

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = CURRENT.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
            if !INSTALLED.load(Ordering::Relaxed) {
                INSTALLED.store(true, Ordering::Relaxed);
            }
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) };
        CURRENT.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                let now = CURRENT.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size - layout.size();
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                CURRENT.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

/// Bytes in use now, if the [`CountingAllocator`] is the global allocator.
pub fn allocated_bytes() -> Option<usize> {
    INSTALLED.load(Ordering::Relaxed).then(|| CURRENT.load(Ordering::Relaxed))
}

/// Resets the peak to the bytes in use now; returns them (if counting).
pub fn reset_peak() -> Option<usize> {
    let now = allocated_bytes()?;
    PEAK.store(now, Ordering::Relaxed);
    Some(now)
}

/// The peak bytes in use since the last [`reset_peak`] (if counting).
pub fn peak_bytes() -> Option<usize> {
    INSTALLED.load(Ordering::Relaxed).then(|| PEAK.load(Ordering::Relaxed))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trajectory_stays_on_the_top_face_holds_points_and_spans_the_depths() {
        let text = "schema = 1\n[solid]\nsize = [0.1, 0.06, 0.06]\n[material]\nyoung = 3e6\npoisson = 0.47\n[probe]\nradius = 0.005\n[render]\nvertices = 500\n[[loads]]\nname = \"p\"\nkind = \"indent\"\npoint = [0.05, 0.03]\ndepths = [0.00025, 0.001]\n";
        let scene = Scene::from_toml_str(text, "t.toml").unwrap();
        let spec = TrajectorySpec { updates: 1000, warmup: 0, hold: 10 };
        let path = trajectory(&scene, &spec);
        assert_eq!(path.len(), 1000);
        let mut moves = 0;
        for (k, p) in path.iter().enumerate() {
            assert!(p.point.x >= 0.01 - 1e-12 && p.point.x <= 0.09 + 1e-12, "{p:?}");
            assert!(p.point.y >= 0.01 - 1e-12 && p.point.y <= 0.05 + 1e-12, "{p:?}");
            let ProbeLoad::Depth(d) = p.load else { panic!("depth") };
            assert!((0.00025 - 1e-12..=0.001 + 1e-12).contains(&d));
            if k > 0 && path[k - 1].point != p.point {
                moves += 1;
                assert_eq!(k % 10, 0);
            }
        }
        assert!(moves > 90, "{moves}");
    }

    /// A method whose update sleeps `sleep` seconds and counts its calls.
    struct Sleepy {
        sleep: f64,
        calls: usize,
        out: Vec<nalgebra::Vector3<f64>>,
    }

    impl Method for Sleepy {
        fn update(&mut self, _: &ProbeState) -> Result<skelbench_method::Response<'_>, skelbench_method::MethodError> {
            self.calls += 1;
            if self.sleep > 0.0 {
                std::thread::sleep(std::time::Duration::from_secs_f64(self.sleep));
            }
            Ok(skelbench_method::Response { force: nalgebra::Vector3::zeros(), depth: 0.0, displacements: &self.out })
        }
        fn memory_bytes(&self) -> usize {
            0
        }
    }

    fn path(n: usize) -> Vec<ProbeState> {
        (0..n).map(|i| ProbeState { point: nalgebra::Point2::new(0.01 * (i / 10) as f64, 0.0), load: ProbeLoad::Depth(1e-4) }).collect()
    }

    /// A method that fails every third update.
    struct Flaky {
        calls: usize,
        out: Vec<nalgebra::Vector3<f64>>,
    }

    impl Method for Flaky {
        fn update(&mut self, _: &ProbeState) -> Result<skelbench_method::Response<'_>, skelbench_method::MethodError> {
            self.calls += 1;
            if self.calls % 3 == 0 {
                return Err(skelbench_method::MethodError::Failed { method: "flaky".into(), cause: "every third".into() });
            }
            Ok(skelbench_method::Response { force: nalgebra::Vector3::zeros(), depth: 0.0, displacements: &self.out })
        }
        fn memory_bytes(&self) -> usize {
            0
        }
    }

    /// The counts are fixed by the arguments, whatever the method costs: a slow method (1 ms
    /// per update) with a declared prefix is timed over exactly that prefix, a fast one over
    /// the whole path after the whole warm-up.
    #[test]
    fn timed_updates_are_fixed_in_number_not_in_wall_time() {
        let spec = TrajectorySpec { updates: 3000, warmup: 500, hold: 10 };
        let (timed, warm) = spec.plan(Some(100));
        assert_eq!((timed, warm), (100, 5));
        let mut slow = Sleepy { sleep: 1e-3, calls: 0, out: vec![] };
        let t = time_updates(&mut slow, &path(3000), warm, timed, Some(100));
        assert_eq!((t.timed, t.latency.unwrap().updates, slow.calls, t.moves, t.prefix), (100, 100, 105, 10, Some(100)));
        assert_eq!(spec.plan(None), (3000, 500));
        let mut fast = Sleepy { sleep: 0.0, calls: 0, out: vec![] };
        let t = time_updates(&mut fast, &path(3000), 500, 3000, None);
        assert_eq!((t.timed, t.latency.unwrap().updates, fast.calls, t.prefix), (3000, 3000, 3500, None));
    }

    /// Failed updates are counted apart and their durations never enter the percentiles.
    #[test]
    fn failed_updates_are_counted_not_timed() {
        let mut m = Flaky { calls: 0, out: vec![nalgebra::Vector3::zeros(); 4] };
        let t = time_updates(&mut m, &path(999), 0, 999, None);
        assert_eq!((t.timed, t.failed, t.latency.unwrap().updates), (999, 333, 666));
        assert!(t.first_failure.unwrap().contains("every third"));
    }
}
