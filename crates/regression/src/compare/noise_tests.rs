//! Noise told from change: report folders written with the report's own typed rows, one run
//! quiet and one busy, intervals that overlap and intervals that separate, values below the
//! floors, counted work.

use std::path::{Path, PathBuf};

use skelbench_report::csv_files::{write_rows, CostRow, MetricsRow};
use skelbench_report::run_info::{LoadRecord, RunInfo, BUSY_SHARE};

use super::*;

/// One configuration's timing as a folder records it: the median (s) and its interval, the
/// p99 and p99.9 at 2 and 3 times it (intervals likewise), the precompute (s) and the counted
/// flops of an update.
#[derive(Clone, Copy)]
struct Timed {
    median: f64,
    interval: Option<[f64; 2]>,
    precompute: f64,
    flops: Option<f64>,
}

const fn timed(median: f64, interval: Option<[f64; 2]>) -> Timed {
    Timed { median, interval, precompute: 0.5, flops: Some(1.0e4) }
}

fn load(share: f64) -> serde_json::Value {
    serde_json::json!({ "load_before": [0.5, 0.5, 0.5], "load_after": [1.9, 1.2, 0.8], "timed_seconds": 4.0,
        "other_share": share, "own_share": 0.45, "threshold": BUSY_SHARE, "busy": share > BUSY_SHARE })
}

/// A complete report folder of one scene, `box`, with `rows` (method, timing) and the load
/// record `results_load` in `results.json` (`None`: absent, as in a report before it) and
/// `run_load` in `run.json`.
fn folder(name: &str, results_load: Option<serde_json::Value>, run_load: Option<LoadRecord>, rows: &[(&str, Timed)]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skelbench-noise-unit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let mut results = serde_json::json!({ "format": REPORT_FORMAT, "version": REPORT_VERSION, "scenes": [] });
    if let Some(l) = results_load {
        results["load"] = l;
    }
    std::fs::write(d.join("results.json"), serde_json::to_vec(&results).unwrap()).unwrap();
    let run = RunInfo { command: "skelbench run".into(), load: run_load, ..RunInfo::default() };
    std::fs::write(d.join("run.json"), serde_json::to_vec(&run).unwrap()).unwrap();
    let metrics: Vec<MetricsRow> = rows
        .iter()
        .map(|(m, _)| MetricsRow { scene: "box".into(), load: "force_center".into(), method: m.to_string(), rel_l2: Some(0.25), ..MetricsRow::default() })
        .collect();
    write_rows(&d, &metrics).unwrap();
    let scaled = |iv: Option<[f64; 2]>, k: f64| iv.map(|[a, b]| [k * a, k * b]);
    let cost: Vec<CostRow> = rows
        .iter()
        .map(|(m, t)| {
            let (p99, p999) = (scaled(t.interval, 2.0), scaled(t.interval, 3.0));
            CostRow {
                scene: "box".into(),
                method: m.to_string(),
                precompute: Some(t.precompute),
                median: Some(t.median),
                p99: Some(2.0 * t.median),
                p999: Some(3.0 * t.median),
                rounds: t.interval.map(|_| 6),
                interval_coverage: t.interval.map(|_| 0.969),
                median_lo: t.interval.map(|x| x[0]),
                median_hi: t.interval.map(|x| x[1]),
                p99_lo: p99.map(|x| x[0]),
                p99_hi: p99.map(|x| x[1]),
                p999_lo: p999.map(|x| x[0]),
                p999_hi: p999.map(|x| x[1]),
                update_flops_mean: t.flops,
                update_flops_max: t.flops.map(|f| 2 * f as u64),
                precompute_flops: Some(1_000_000),
                ..CostRow::default()
            }
        })
        .collect();
    write_rows(&d, &cost).unwrap();
    std::fs::write(d.join(skelbench_report::folder::COMPLETE), skelbench_report::folder::COMPLETE_TEXT).unwrap();
    d
}

/// The committed band with every timing factor set to 2.
fn options() -> Options {
    let mut band = TimingBand::measured();
    band.set(None, 2.0);
    Options { tolerance: Tolerance::DEFAULT, band, allow_missing: false }
}

fn read(d: &Path) -> ReportData {
    ReportData::read(d).unwrap()
}

fn timing_regressions(c: &Comparison) -> Vec<String> {
    c.regressions().iter().filter(|x| x.kind == MetricKind::Timing).map(|x| format!("{} {}", x.row, x.metric)).collect()
}

fn plain(h: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = h.join(" | ") + "\n";
    for r in rows {
        s += &(r.join(" | ") + "\n");
    }
    s
}

const QUIET: f64 = 0.02;

/// The new run is marked busy (other processes took 48 % of the CPU time) and every time is
/// ten times the old one's, intervals and all: no time is judged, one line says why, and the
/// counted work, equal, is compared and unchanged.
#[test]
fn a_busy_run_ten_times_slower_is_no_timing_regression() {
    let old = folder("quiet", Some(load(QUIET)), None, &[("frame/corrected", timed(100e-6, Some([90e-6, 110e-6]))), ("halfspace/hertz", timed(40e-6, Some([38e-6, 45e-6])))]);
    let slow = |t: Timed| Timed { median: 10.0 * t.median, interval: t.interval.map(|[a, b]| [10.0 * a, 10.0 * b]), precompute: 10.0 * t.precompute, ..t };
    let new = folder(
        "busy",
        Some(load(0.48)),
        None,
        &[("frame/corrected", slow(timed(100e-6, Some([90e-6, 110e-6])))), ("halfspace/hertz", slow(timed(40e-6, Some([38e-6, 45e-6]))))],
    );
    let c = compare(&read(&old), &read(&new), &options());
    assert!(timing_regressions(&c).is_empty(), "{:?}", timing_regressions(&c));
    assert!(!c.is_regression(), "{:?}", c.regressions());
    let line = "timings not compared: NEW was timed on a busy machine (other processes 48 % of CPU time > 10 %); comparing counted operations and bytes only";
    assert_eq!(c.timing_not_compared.as_deref(), Some(line));
    let text = c.text(plain);
    assert!(text.lines().any(|l| l == line), "{text}");
    assert!(c.markdown().contains(line));
    // 2 rows x 4 timing metrics, none judged; the counted work (mean, max, precompute flops) was
    assert_eq!(c.not_judged.get("busy"), Some(&8));
    assert_eq!(c.unchanged["timing"], 0);
    assert_eq!(c.unchanged["work"], 6);
    // Quiet, the same pair is three regressions per row (median, p99, p99.9) and the precompute.
    let quiet_new = folder("quiet-slow", Some(load(QUIET)), None, &[("frame/corrected", slow(timed(100e-6, Some([90e-6, 110e-6])))), ("halfspace/hertz", slow(timed(40e-6, Some([38e-6, 45e-6]))))]);
    let c = compare(&read(&old), &read(&quiet_new), &options());
    assert_eq!(timing_regressions(&c).len(), 8, "{:?}", timing_regressions(&c));
    assert!(c.timing_not_compared.is_none());
    // Busy and with more counted work: the counted work is still judged.
    let more_work = folder("busy-work", Some(load(0.48)), None, &[("frame/corrected", Timed { flops: Some(1.5e4), ..slow(timed(100e-6, Some([90e-6, 110e-6]))) })]);
    let c = compare(&read(&old), &read(&more_work), &Options { allow_missing: true, ..options() });
    let r: Vec<(&str, MetricKind)> = c.regressions().iter().map(|x| (x.metric.as_str(), x.kind)).collect();
    assert_eq!(r, vec![("update_flops_max", MetricKind::Work), ("update_flops_mean", MetricKind::Work)], "{r:?}");
    // The old run busy (from run.json: results.json without a load record), both busy.
    let busy_old = folder("busy-old", None, Some(LoadRecord { load_before: None, load_after: None, timed_seconds: 1.0, other_share: Some(0.3), own_share: Some(0.5), threshold: BUSY_SHARE, busy: true, pinned_core: None, jobs: 1 }), &[("frame/corrected", timed(100e-6, Some([90e-6, 110e-6])))]);
    let c = compare(&read(&busy_old), &read(&quiet_new), &Options { allow_missing: true, ..options() });
    assert_eq!(c.timing_not_compared.as_deref(), Some("timings not compared: OLD was timed on a busy machine (other processes 30 % of CPU time > 10 %); comparing counted operations and bytes only"));
    let c = compare(&read(&busy_old), &read(&new), &Options { allow_missing: true, ..options() });
    assert!(c.timing_not_compared.as_deref().unwrap().starts_with("timings not compared: OLD and NEW were timed on busy machines (other processes 30 % and 48 % of CPU time > 10 %)"));
    // A busy run is no measurement of the machine's noise.
    let e = TimingBand::measure(&[read(&old), read(&new)], "test").unwrap_err().to_string();
    assert!(e.contains("timed on a busy machine (other processes took 48 % of the CPU time)") && e.contains(&new.display().to_string()), "{e}");
    assert!(TimingBand::measure(&[read(&old), read(&quiet_new)], "test").is_ok());
    for d in [old, new, quiet_new, more_work, busy_old] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Both quiet: three times slower at the point values, but the intervals overlap within the
/// band (new lo 200 µs <= old hi 110 µs x 2): no change; intervals apart by more than the band
/// (new lo 240 µs > 220 µs): a regression; faster the same way round: an improvement.
#[test]
fn intervals_that_overlap_within_the_band_are_noise_and_separated_ones_a_change() {
    let old = folder("iv-old", Some(load(QUIET)), None, &[("frame/corrected", timed(100e-6, Some([90e-6, 110e-6])))]);
    let overlap = folder("iv-overlap", Some(load(QUIET)), None, &[("frame/corrected", timed(300e-6, Some([200e-6, 400e-6])))]);
    let c = compare(&read(&old), &read(&overlap), &options());
    assert!(timing_regressions(&c).is_empty(), "{:?}", timing_regressions(&c));
    assert_eq!(c.unchanged["timing"], 4);
    // the point values alone (a report without intervals) would have flagged it
    assert_eq!(judge(MetricKind::Timing, Some(100e-6), Some(300e-6), &Tolerance::DEFAULT, 2.0), Some(Verdict::Regression));

    let apart = folder("iv-apart", Some(load(QUIET)), None, &[("frame/corrected", timed(300e-6, Some([240e-6, 360e-6])))]);
    let c = compare(&read(&old), &read(&apart), &options());
    // median (lo 240 > 220), p99 (480 > 440), p99.9 (720 > 660): regressions
    let r = timing_regressions(&c);
    assert_eq!(r, vec!["box frame/corrected median_s", "box frame/corrected p999_s", "box frame/corrected p99_s"], "{r:?}");
    assert!(c.is_regression());
    let m = c.regressions().into_iter().find(|x| x.metric == "median_s").unwrap();
    assert_eq!((m.old_interval, m.new_interval), (Some([90e-6, 110e-6]), Some([240e-6, 360e-6])));
    let text = c.text(plain);
    assert!(text.contains("(intervals apart x2.182)"), "{text}");
    // and the other way round: faster, an improvement
    let c = compare(&read(&apart), &read(&old), &options());
    assert!(!c.is_regression());
    assert_eq!(c.improvements().iter().filter(|x| x.kind == MetricKind::Timing).count(), 3);
    for d in [old, overlap, apart] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A report without intervals (before the rounds) is judged by its point values and the
/// band, as before; times below the floors are not judged.
#[test]
fn without_intervals_the_point_values_and_below_the_floor_nothing() {
    let old = folder("pt-old", None, None, &[("frame/corrected", timed(100e-6, None)), ("zero/field", timed(5e-6, None))]);
    let new = folder("pt-new", None, None, &[("frame/corrected", timed(250e-6, None)), ("zero/field", timed(15e-6, None))]);
    let c = compare(&read(&old), &read(&new), &options());
    // frame: x2.5 beyond x2 for median, p99 (200 -> 500 µs) and p99.9; zero: its median
    // 5 -> 15 µs not judged (both below 20 µs), its p99 10 -> 30 µs and p99.9 15 -> 45 µs
    // judged (the new value is above the floor): x3
    let r = timing_regressions(&c);
    assert_eq!(r, vec!["box frame/corrected median_s", "box frame/corrected p999_s", "box frame/corrected p99_s", "box zero/field p999_s", "box zero/field p99_s"], "{r:?}");
    assert_eq!(c.not_judged.get("below_floor"), Some(&1));
    assert!(c.text(plain).contains("not judged: 1 timing values below the floor"));
    // one report with intervals, one without: the point values
    let with = folder("pt-with", None, None, &[("frame/corrected", timed(250e-6, Some([100e-6, 400e-6]))), ("zero/field", timed(15e-6, None))]);
    assert_eq!(timing_regressions(&compare(&read(&old), &read(&with), &options())).len(), 5);
    // a row timed in one round writes its point value as both ends with coverage 0: no interval
    let one_round = folder("pt-one-round", None, None, &[("frame/corrected", timed(250e-6, Some([250e-6, 250e-6])))]);
    std::fs::write(one_round.join("cost.csv"), std::fs::read_to_string(one_round.join("cost.csv")).unwrap().replace(",6,9.69e-1,", ",1,0e0,")).unwrap();
    let r = read(&one_round);
    assert!(r.intervals.values().all(|m| m.is_empty()), "{:?}", r.intervals);
    let _ = std::fs::remove_dir_all(one_round);
    // precompute: 2 -> 8 ms not judged (below 10 ms), 2 -> 40 ms judged
    let pre = |name: &str, s: f64| folder(name, None, None, &[("frame/corrected", Timed { precompute: s, ..timed(100e-6, None) })]);
    let (a, b, c2) = (pre("pre-a", 2e-3), pre("pre-b", 8e-3), pre("pre-c", 40e-3));
    let opts = Options { allow_missing: true, ..options() };
    assert!(compare(&read(&a), &read(&b), &opts).changes.is_empty());
    let r = compare(&read(&a), &read(&c2), &opts);
    assert_eq!(timing_regressions(&r), vec!["box frame/corrected precompute_s"]);
    for d in [old, new, with, a, b, c2] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Counted work: within 1 % unchanged, beyond it a change; a count the old report lacks is not
/// judged, one the new report lost is a regression.
#[test]
fn counted_work_changes_beyond_one_percent() {
    let t = Tolerance::DEFAULT;
    assert_eq!(judge(MetricKind::Work, Some(1000.0), Some(1009.0), &t, 1.0), None);
    assert_eq!(judge(MetricKind::Work, Some(1000.0), Some(1020.0), &t, 1.0), Some(Verdict::Regression));
    assert_eq!(judge(MetricKind::Work, Some(1000.0), Some(980.0), &t, 1.0), Some(Verdict::Improvement));
    assert_eq!(judge(MetricKind::Work, None, Some(980.0), &t, 1.0), None);
    assert_eq!(judge(MetricKind::Work, Some(980.0), None, &t, 1.0), Some(Verdict::Regression));
    let old = folder("w-old", None, None, &[("frame/corrected", Timed { flops: None, ..timed(100e-6, None) })]);
    let new = folder("w-new", None, None, &[("frame/corrected", timed(100e-6, None))]);
    let c = compare(&read(&old), &read(&new), &options());
    assert!(c.changes.is_empty(), "{:?}", c.changes);
    let c = compare(&read(&new), &read(&old), &options());
    assert_eq!(c.regressions().iter().map(|x| x.metric.as_str()).collect::<Vec<_>>(), vec!["update_flops_max", "update_flops_mean"]);
    for d in [old, new] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Two identical machine lines are the same machine (the memory total or the kernel may differ
/// between two runs of one VM); another host is named with both identities.
#[test]
fn the_same_machine_is_not_called_different() {
    use skelbench_report::run_info::Machine;
    let a = folder("m-a", None, None, &[("frame/corrected", timed(100e-6, None))]);
    let (mut ra, mut rb) = (read(&a), read(&a));
    ra.run.machine = Machine { cpu: "Intel(R) Xeon(R) Processor".into(), cores: 2, memory_bytes: Some(8_000_000_000), os: "Debian, kernel 6.1".into(), hostname: "vm".into(), arch: "x86_64".into(), governor: None, cur_mhz: Some(2200.0) };
    rb.run.machine = Machine { memory_bytes: Some(8_000_100_000), os: "Debian, kernel 6.2".into(), cur_mhz: Some(2400.0), ..ra.run.machine.clone() };
    let c = compare(&ra, &rb, &options());
    assert!(c.warnings.iter().all(|w| !w.contains("different machines")), "{:?}", c.warnings);
    rb.run.machine.hostname = "other".into();
    let c = compare(&ra, &rb, &options());
    assert!(c.warnings.iter().any(|w| w == "the runs are on different machines (Intel(R) Xeon(R) Processor, 2 cores, x86_64, host vm / Intel(R) Xeon(R) Processor, 2 cores, x86_64, host other): timing changes may be the machine's"), "{:?}", c.warnings);
    let _ = std::fs::remove_dir_all(a);
}
