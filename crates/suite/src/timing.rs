//! The timing harness: a scripted probe trajectory over the top face, per-update latency, and
//! an optional counting allocator for the memory a method keeps after its precompute.

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use nalgebra::Point2;
use serde::{Deserialize, Serialize};
use skelbench_method::{Method, ProbeLoad, ProbeState, Work};
use skelbench_scene::{LoadKind, Scene};

use skelbench_metrics::{Intervals, Latency};

/// How the trajectory is scripted. Its length is fixed in updates, never cut by wall time, so
/// that two runs time (and count failures over) the same updates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySpec {
    /// Timed updates (at least 1,000), unless a configuration declares a shorter prefix
    /// ([`skelbench_method::MethodFactory::timed_prefix`]) or its counted work cuts it
    /// ([`TrajectorySpec::work_prefix`]).
    pub updates: usize,
    /// Untimed updates before each round (the updates of the path just before the round's
    /// segment; the first round's are its own first ones); a configuration timed over a prefix
    /// of `n` updates warms up over `min(warmup, n / rounds / 5)`.
    pub warmup: usize,
    /// The contact point moves every this many updates (so rebuilds are part of the timing).
    pub hold: usize,
    /// Timing rounds: the timed updates are cut into this many consecutive segments, and the
    /// run times round 1 of every configuration of a scene, then round 2 of every one, ..., so
    /// that a burst of load falls on all of them alike ([`Rounds`]). 1 in reports written
    /// before rounds existed.
    #[serde(default = "one")]
    pub rounds: usize,
}

fn one() -> usize {
    1
}

/// The counted work a configuration's timed updates may take in all (flops; about half a second
/// at the 5 GFLOP/s the time-stepped solvers reach on the 2-core VM): see
/// [`TrajectorySpec::work_prefix`].
pub const TIMED_FLOPS: f64 = 2.5e9;

/// The fewest updates a round of a work-cut prefix times ([`TrajectorySpec::work_prefix`]).
pub const MIN_PER_ROUND: usize = 20;

impl Default for TrajectorySpec {
    fn default() -> TrajectorySpec {
        TrajectorySpec { updates: 6_000, warmup: 100, hold: 10, rounds: 6 }
    }
}

impl TrajectorySpec {
    /// `(timed updates, warm-up updates per round)` of a configuration that declares `prefix`
    /// (see [`TrajectorySpec::warmup`]).
    pub fn plan(&self, prefix: Option<usize>) -> (usize, usize) {
        match prefix {
            Some(n) if n < self.updates => (n.max(1), self.warmup.min(n / self.rounds.max(1) / 5)),
            _ => (self.updates, self.warmup),
        }
    }

    /// The timed prefix of a configuration whose family declares `declared` and whose update
    /// counts `flops` floating-point operations ([`skelbench_method::Method::work`], the last
    /// update of its accuracy stage): the declared one, cut so that the timed updates count at
    /// most [`TIMED_FLOPS`] in all, in whole rounds of at least [`MIN_PER_ROUND`] updates each.
    /// Counted work, not wall time, decides: the same on every machine and in every run. Only
    /// updates of millions of flops are cut (the time-stepped mass-spring on the largest block).
    pub fn work_prefix(&self, declared: Option<usize>, flops: Option<u64>) -> Option<usize> {
        let rounds = self.rounds.max(1);
        let cap = match flops {
            Some(f) if f > 0 => ((TIMED_FLOPS / f as f64) as usize / rounds).max(MIN_PER_ROUND) * rounds,
            _ => return declared,
        };
        let limit = declared.unwrap_or(self.updates).min(self.updates);
        if cap < limit { Some(cap) } else { declared }
    }

    /// The segments of the first `timed` updates the rounds time, in order: `rounds`
    /// consecutive ranges of equal length (the first ones one longer where `timed` does not
    /// divide), fewer when there are fewer updates than rounds.
    pub fn segments(&self, timed: usize) -> Vec<std::ops::Range<usize>> {
        let r = self.rounds.clamp(1, timed.max(1));
        let (base, extra) = (timed / r, timed % r);
        let mut start = 0;
        (0..r)
            .map(|k| {
                let len = base + usize::from(k < extra);
                let range = start..start + len;
                start += len;
                range
            })
            .collect()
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
    /// into the percentiles), [`Latency::of_rounds`]: the median, p99 and p99.9 are medians
    /// over the rounds; `None` when none succeeded.
    pub latency: Option<Latency>,
    /// Updates timed (succeeded and failed).
    pub timed: usize,
    /// Updates of the whole trajectory; `timed < trajectory` when the configuration declares a
    /// prefix.
    pub trajectory: usize,
    /// Untimed warm-up updates run, over all rounds.
    pub warmup: usize,
    /// The declared prefix, if any.
    pub prefix: Option<usize>,
    /// Timed updates whose contact point differed from the previous one.
    pub moves: usize,
    /// Timed updates that returned an error or non-finite output.
    pub failed: usize,
    /// The first such failure.
    pub first_failure: Option<String>,
    /// Rounds the updates were timed in (0 in reports written before rounds existed: one).
    #[serde(default)]
    pub rounds: usize,
    /// The 95 % intervals of the quantiles over the rounds (`None` before they existed, or
    /// when a round had no successful update).
    #[serde(default)]
    pub intervals: Option<Intervals>,
    /// The counted work of the timed updates ([`skelbench_method::work`]); `None` when the
    /// method does not count.
    #[serde(default)]
    pub work: Option<UpdateWork>,
}

/// The counted work of the successful timed updates: machine-independent, the same on every
/// run of the same code.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UpdateWork {
    /// Mean per update: floating-point operations.
    pub flops_mean: f64,
    /// Mean per update: bytes read.
    pub bytes_read_mean: f64,
    /// Mean per update: bytes written.
    pub bytes_written_mean: f64,
    /// The largest update, per component.
    pub max: Work,
    /// Updates counted.
    pub updates: usize,
}

/// The rounds of one configuration's timing as they accumulate: [`Rounds::run`] times one
/// segment of the path, [`Rounds::finish`] makes the [`Timing`].
#[derive(Debug, Clone)]
pub struct Rounds {
    samples: Vec<Vec<f64>>,
    trajectory: usize,
    prefix: Option<usize>,
    timed: usize,
    warmup: usize,
    moves: usize,
    last: Option<Point2<f64>>,
    failed: usize,
    first_failure: Option<String>,
    work: Work,
    work_max: Work,
    counted: usize,
    uncounted: bool,
}

impl Rounds {
    /// No round yet, for a path of `trajectory` updates of which a declared `prefix` is timed.
    pub fn new(trajectory: usize, prefix: Option<usize>) -> Rounds {
        Rounds {
            samples: Vec::new(),
            trajectory,
            prefix: prefix.filter(|&p| p < trajectory),
            timed: 0,
            warmup: 0,
            moves: 0,
            last: None,
            failed: 0,
            first_failure: None,
            work: Work::ZERO,
            work_max: Work::ZERO,
            counted: 0,
            uncounted: false,
        }
    }

    /// One round: `warmup` untimed updates (the ones of `path` just before `segment`, the
    /// segment's own first ones for a segment at the start), then the updates of `segment`,
    /// each timed with [`Instant`] around the call alone and its counted work read after it.
    /// Failed updates (an error or a non-finite force or displacement) are timed but kept out
    /// of the latency statistics.
    pub fn run(&mut self, method: &mut dyn Method, path: &[ProbeState], segment: std::ops::Range<usize>, warmup: usize) {
        let segment = segment.start.min(path.len())..segment.end.min(path.len());
        let from = segment.start.saturating_sub(warmup);
        let warm = if segment.start >= warmup { &path[from..segment.start] } else { &path[segment.start..(segment.start + warmup).min(path.len())] };
        for p in warm {
            let _ = black_box(method.update(p).map(|r| r.force));
        }
        self.warmup += warm.len();
        let mut samples = Vec::with_capacity(segment.len());
        for p in &path[segment] {
            if self.last != Some(p.point) {
                self.moves += 1;
                self.last = Some(p.point);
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
            self.timed += 1;
            match outcome {
                Ok(()) => {
                    samples.push(dt);
                    match method.work() {
                        Some(w) => {
                            self.work += w;
                            self.work_max = self.work_max.max(w);
                            self.counted += 1;
                        }
                        None => self.uncounted = true,
                    }
                }
                Err(e) => {
                    self.failed += 1;
                    self.first_failure.get_or_insert(e);
                }
            }
        }
        self.samples.push(samples);
    }

    /// The timing of the rounds run.
    pub fn finish(self) -> Timing {
        let rounds: Vec<Vec<f64>> = self.samples.iter().filter(|r| !r.is_empty()).cloned().collect();
        let (latency, intervals) = if rounds.is_empty() {
            (None, None)
        } else {
            let (l, iv) = Latency::of_rounds(&rounds);
            (Some(l), (rounds.len() == self.samples.len()).then_some(iv))
        };
        let n = self.counted as f64;
        let work = (!self.uncounted && self.counted > 0).then(|| UpdateWork {
            flops_mean: self.work.flops as f64 / n,
            bytes_read_mean: self.work.bytes_read as f64 / n,
            bytes_written_mean: self.work.bytes_written as f64 / n,
            max: self.work_max,
            updates: self.counted,
        });
        Timing {
            latency,
            timed: self.timed,
            trajectory: self.trajectory,
            warmup: self.warmup,
            prefix: self.prefix,
            moves: self.moves,
            failed: self.failed,
            first_failure: self.first_failure,
            rounds: self.samples.len(),
            intervals,
            work,
        }
    }
}

/// Times `method` alone over the first `timed` updates of `path` in one round after `warmup`
/// untimed updates (see [`Rounds::run`]). The counts are fixed: nothing depends on wall time.
pub fn time_updates(method: &mut dyn Method, path: &[ProbeState], warmup: usize, timed: usize, prefix: Option<usize>) -> Timing {
    let mut rounds = Rounds::new(path.len(), prefix);
    rounds.run(method, path, 0..timed.min(path.len()), warmup);
    rounds.finish()
}

static INSTALLED: AtomicBool = AtomicBool::new(false);
static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // This thread's allocations less its frees (bytes; negative when it frees what another
    // thread allocated), and its peak since `reset_thread_peak`. Const-initialised `Cell`s of
    // plain integers: reading them never allocates, so the allocator may use them.
    static THREAD_CURRENT: std::cell::Cell<isize> = const { std::cell::Cell::new(0) };
    static THREAD_PEAK: std::cell::Cell<isize> = const { std::cell::Cell::new(0) };
}

fn thread_add(delta: isize) {
    let _ = THREAD_CURRENT.try_with(|c| {
        let now = c.get() + delta;
        c.set(now);
        let _ = THREAD_PEAK.try_with(|p| p.set(p.get().max(now)));
    });
}

/// A global allocator that counts the bytes in use (and their peak) on top of the system
/// allocator, for the whole process and per thread. A binary opts in with
/// `#[global_allocator] static A: skelbench_suite::CountingAllocator = skelbench_suite::CountingAllocator;`,
/// and the run then reports the bytes a method keeps after `build` and the peak during it,
/// counted on the thread that builds it ([`thread_allocated_bytes`]), so that builds running
/// beside each other on other threads do not mix; threads a build starts itself are not
/// counted.
pub struct CountingAllocator;

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = CURRENT.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
            thread_add(layout.size() as isize);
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
        thread_add(-(layout.size() as isize));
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
            thread_add(new_size as isize - layout.size() as isize);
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

/// This thread's allocations less its frees so far (bytes), if counting.
pub fn thread_allocated_bytes() -> Option<isize> {
    INSTALLED.load(Ordering::Relaxed).then(|| THREAD_CURRENT.with(|c| c.get()))
}

/// Resets this thread's peak to its bytes now; returns them (if counting).
pub fn reset_thread_peak() -> Option<isize> {
    let now = thread_allocated_bytes()?;
    THREAD_PEAK.with(|p| p.set(now));
    Some(now)
}

/// This thread's peak since the last [`reset_thread_peak`] (if counting).
pub fn thread_peak_bytes() -> Option<isize> {
    INSTALLED.load(Ordering::Relaxed).then(|| THREAD_PEAK.with(|p| p.get()))
}

#[cfg(test)]
mod tests {

    /// The work-cut prefix: none for light updates or uncounted ones, the declared one where it
    /// is shorter, else whole rounds within the flop budget, never below 20 a round.
    #[test]
    fn counted_work_cuts_only_heavy_prefixes() {
        let spec = TrajectorySpec::default();
        assert_eq!((spec.updates, spec.rounds), (6000, 6));
        // 3.2e5 flops an update (the half-space on the largest mesh): 7,812 fit, no cut.
        assert_eq!(spec.work_prefix(None, Some(320_000)), None);
        assert_eq!(spec.work_prefix(None, None), None);
        assert_eq!(spec.work_prefix(Some(300), None), Some(300));
        // 5.11e6 flops (a 10 mm implicit-Euler tick on the thick block): 489 fit, 81 a round.
        assert_eq!(spec.work_prefix(Some(3000), Some(5_110_000)), Some(486));
        // 3.0e6 flops under a declared 600: 833 would fit, the declared prefix stays.
        assert_eq!(spec.work_prefix(Some(600), Some(3_000_000)), Some(600));
        // 2.41e7 flops: 103 fit, raised to 20 a round.
        assert_eq!(spec.work_prefix(Some(600), Some(24_100_000)), Some(120));
        // Without a declared prefix the whole trajectory is the limit.
        assert_eq!(spec.work_prefix(None, Some(1_000_000)), Some(2496));
        let one = TrajectorySpec { rounds: 1, ..spec };
        assert_eq!(one.work_prefix(None, Some(1_000_000_000)), Some(20));
    }

    use super::*;

    #[test]
    fn trajectory_stays_on_the_top_face_holds_points_and_spans_the_depths() {
        let text = "schema = 1\n[solid]\nsize = [0.1, 0.06, 0.06]\n[material]\nyoung = 3e6\npoisson = 0.47\n[probe]\nradius = 0.005\n[render]\nvertices = 500\n[[loads]]\nname = \"p\"\nkind = \"indent\"\npoint = [0.05, 0.03]\ndepths = [0.00025, 0.001]\n";
        let scene = Scene::from_toml_str(text, "t.toml").unwrap();
        let spec = TrajectorySpec { updates: 1000, warmup: 0, hold: 10, rounds: 1 };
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
        let spec = TrajectorySpec { updates: 3000, warmup: 500, hold: 10, rounds: 1 };
        let (timed, warm) = spec.plan(Some(100));
        assert_eq!((timed, warm), (100, 20));
        let mut slow = Sleepy { sleep: 1e-3, calls: 0, out: vec![] };
        let t = time_updates(&mut slow, &path(3000), warm, timed, Some(100));
        assert_eq!((t.timed, t.latency.unwrap().updates, slow.calls, t.moves, t.prefix), (100, 100, 120, 10, Some(100)));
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

    /// Six rounds cut 6,001 updates into consecutive segments (the first one longer), and run
    /// one after another they time every update once, warm up before each from the updates
    /// just before its segment, and give the intervals of six rounds.
    #[test]
    fn rounds_cover_the_timed_updates_once_in_consecutive_segments() {
        let spec = TrajectorySpec { updates: 6001, warmup: 50, hold: 10, rounds: 6 };
        let seg = spec.segments(6001);
        assert_eq!(seg.len(), 6);
        assert_eq!((seg[0].clone(), seg[1].clone(), seg[5].end), (0..1001, 1001..2001, 6001));
        assert_eq!(spec.segments(4).len(), 4);
        let path = path(6001);
        let mut m = Sleepy { sleep: 0.0, calls: 0, out: vec![] };
        let mut rounds = Rounds::new(path.len(), None);
        for s in seg {
            rounds.run(&mut m, &path, s, 50);
        }
        let t = rounds.finish();
        assert_eq!((t.timed, t.warmup, m.calls, t.rounds), (6001, 300, 6301, 6));
        assert_eq!(t.moves, 601);
        let iv = t.intervals.unwrap();
        assert_eq!(iv.rounds, 6);
        let l = t.latency.unwrap();
        assert!(iv.median[0] <= l.median && l.median <= iv.median[1]);
        assert!(t.work.is_none(), "Sleepy does not count");
    }

    /// A method that counts one flop per update and 8 more bytes read at every update.
    struct Counting {
        k: u64,
        out: Vec<nalgebra::Vector3<f64>>,
    }

    impl Method for Counting {
        fn update(&mut self, _: &ProbeState) -> Result<skelbench_method::Response<'_>, skelbench_method::MethodError> {
            self.k += 1;
            Ok(skelbench_method::Response { force: nalgebra::Vector3::zeros(), depth: 0.0, displacements: &self.out })
        }
        fn memory_bytes(&self) -> usize {
            0
        }
        fn work(&self) -> Option<Work> {
            Some(Work::new(1, 8 * self.k, 0))
        }
    }

    /// The counted work is read after every timed update (never the warm-up's): its mean and
    /// largest are exact.
    #[test]
    fn counted_work_is_the_mean_and_largest_over_the_timed_updates() {
        let path = path(100);
        let mut m = Counting { k: 0, out: vec![] };
        let t = time_updates(&mut m, &path, 10, 100, None);
        let w = t.work.unwrap();
        // Updates 11..=110 are timed: bytes 88..=880, mean 8 * 60.5.
        assert_eq!((w.updates, w.flops_mean, w.max), (100, 1.0, Work::new(1, 880, 0)));
        assert_eq!(w.bytes_read_mean, 8.0 * 60.5);
    }
}
