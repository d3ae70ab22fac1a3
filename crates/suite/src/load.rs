//! How busy the machine was while the run timed: the load average before and after the run,
//! and the share of the machine's CPU time that other processes took during the timed stages,
//! from the kernel's counters (`/proc/stat` for the whole machine, `/proc/self/stat` for this
//! process; Linux only, `None` elsewhere). Above [`BUSY_SHARE`] the run's timings were taken on
//! a busy machine, and the terminal, the page and `run.json` say so.

use serde::{Deserialize, Serialize};

/// The share of the machine's CPU time (all cores) other processes may take during the timed
/// stages before the run's timings count as taken on a busy machine: 10 %.
pub const BUSY_SHARE: f64 = 0.10;

/// The machine's and this process's CPU time so far, in the kernel's clock ticks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CpuTimes {
    /// Every core's time in every state (`/proc/stat`, the `cpu` line summed).
    pub total: u64,
    /// Every core's idle time (idle and iowait).
    pub idle: u64,
    /// This process's user and system time (`/proc/self/stat`, utime + stime).
    pub own: u64,
}

impl CpuTimes {
    /// The counters now (`None` where they cannot be read).
    pub fn now() -> Option<CpuTimes> {
        let stat = std::fs::read_to_string("/proc/stat").ok()?;
        let own = std::fs::read_to_string("/proc/self/stat").ok()?;
        CpuTimes::parse(&stat, &own)
    }

    /// The counters of a `/proc/stat` text and a `/proc/PID/stat` line.
    pub fn parse(stat: &str, own: &str) -> Option<CpuTimes> {
        let line = stat.lines().find(|l| l.starts_with("cpu "))?;
        let fields: Vec<u64> = line.split_whitespace().skip(1).map(|f| f.parse().ok()).collect::<Option<_>>()?;
        if fields.len() < 4 {
            return None;
        }
        // user nice system idle iowait irq softirq steal guest guest_nice: guest time is
        // already counted in user and nice.
        let total: u64 = fields.iter().take(8).sum();
        let idle = fields[3] + fields.get(4).copied().unwrap_or(0);
        // The command name (field 2) is in parentheses and may hold spaces: count from the
        // last ')'. utime and stime are fields 14 and 15, the 12th and 13th after it.
        let rest = &own[own.rfind(')')? + 1..];
        let after: Vec<&str> = rest.split_whitespace().collect();
        let utime: u64 = after.get(11)?.parse().ok()?;
        let stime: u64 = after.get(12)?.parse().ok()?;
        Some(CpuTimes { total, idle, own: utime + stime })
    }
}

/// The load average over 1, 5 and 15 minutes (`/proc/loadavg`).
pub fn load_average() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let v: Vec<f64> = text.split_whitespace().take(3).map(|f| f.parse().ok()).collect::<Option<_>>()?;
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}

/// Sums the CPU time of the timed stages: [`LoadMeter::start`] before each, [`LoadMeter::stop`]
/// after it.
#[derive(Debug, Clone, Default)]
pub struct LoadMeter {
    started: Option<CpuTimes>,
    total: u64,
    busy: u64,
    own: u64,
    readable: bool,
    seconds: f64,
    wall: Option<std::time::Instant>,
}

impl LoadMeter {
    /// A meter with nothing measured.
    pub fn new() -> LoadMeter {
        LoadMeter { readable: true, ..LoadMeter::default() }
    }

    /// A timed stage begins.
    pub fn start(&mut self) {
        self.started = CpuTimes::now();
        self.readable &= self.started.is_some();
        self.wall = Some(std::time::Instant::now());
    }

    /// The timed stage begun by the last [`LoadMeter::start`] ends.
    pub fn stop(&mut self) {
        if let Some(w) = self.wall.take() {
            self.seconds += w.elapsed().as_secs_f64();
        }
        match (self.started.take(), CpuTimes::now()) {
            (Some(a), Some(b)) => self.add(a, b),
            _ => self.readable = false,
        }
    }

    /// Adds the interval from `a` to `b`.
    pub fn add(&mut self, a: CpuTimes, b: CpuTimes) {
        let total = b.total.saturating_sub(a.total);
        let idle = b.idle.saturating_sub(a.idle);
        self.total += total;
        self.busy += total.saturating_sub(idle);
        self.own += b.own.saturating_sub(a.own);
    }

    /// The share of the machine's CPU time other processes took over the measured stages
    /// (`None` without readable counters or with no tick measured).
    pub fn other_share(&self) -> Option<f64> {
        (self.readable && self.total > 0).then(|| self.busy.saturating_sub(self.own) as f64 / self.total as f64)
    }

    /// This process's share of the machine's CPU time over the measured stages.
    pub fn own_share(&self) -> Option<f64> {
        (self.readable && self.total > 0).then(|| self.own as f64 / self.total as f64)
    }

    /// Wall time of the measured stages (s).
    pub fn seconds(&self) -> f64 {
        self.seconds
    }
}

/// How busy the machine was while the run timed (`results.json`, `run.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadRecord {
    /// Load average (1, 5, 15 min) when the run started.
    pub load_before: Option<[f64; 3]>,
    /// Load average when it ended.
    pub load_after: Option<[f64; 3]>,
    /// Wall time of the timed stages (s).
    pub timed_seconds: f64,
    /// Share of the machine's CPU time (all cores) other processes took during the timed
    /// stages (`None`: not readable here).
    pub other_share: Option<f64>,
    /// Share this run took in that time.
    pub own_share: Option<f64>,
    /// The share above which the timings count as taken on a busy machine ([`BUSY_SHARE`]).
    pub threshold: f64,
    /// Whether they do: `other_share > threshold`.
    pub busy: bool,
    /// The core the timed stages ran on, pinned (`None`: not pinned).
    #[serde(default)]
    pub pinned_core: Option<usize>,
    /// Threads of the parallel (accuracy) stages, which precompute timings ran beside.
    #[serde(default)]
    pub jobs: usize,
}

impl LoadRecord {
    /// The record of `meter` between the load averages `before` and `after`.
    pub fn of(meter: &LoadMeter, before: Option<[f64; 3]>, after: Option<[f64; 3]>) -> LoadRecord {
        let other_share = meter.other_share();
        LoadRecord {
            load_before: before,
            load_after: after,
            timed_seconds: meter.seconds(),
            other_share,
            own_share: meter.own_share(),
            threshold: BUSY_SHARE,
            busy: other_share.is_some_and(|s| s > BUSY_SHARE),
            pinned_core: None,
            jobs: 1,
        }
    }

    /// The one-line warning of a busy machine, if the timings were taken on one.
    pub fn warning(&self) -> Option<String> {
        self.busy.then(|| {
            format!(
                "timings taken on a busy machine: other processes took {:.0} % of the CPU time while the run timed (more than {:.0} %); the 1 kHz judgements and wall times are not comparable with a quiet run's (the counted operations and bytes are)",
                100.0 * self.other_share.unwrap_or(0.0),
                100.0 * self.threshold
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STAT_A: &str = "cpu  100 0 50 800 50 0 0 0 0 0\ncpu0 50 0 25 400 25 0 0 0 0 0\n";
    const STAT_B: &str = "cpu  300 0 100 1000 100 0 0 0 0 0\ncpu0 150 0 50 500 50 0 0 0 0 0\n";
    const OWN_A: &str = "4242 (skel bench) R 1 2 3 4 5 6 7 8 9 10 40 10 0 0 20 0 1 0 100 0 0";
    const OWN_B: &str = "4242 (skel bench) R 1 2 3 4 5 6 7 8 9 10 140 20 0 0 20 0 1 0 100 0 0";

    #[test]
    fn counters_parse_a_command_name_with_spaces_and_sum_every_state() {
        let a = CpuTimes::parse(STAT_A, OWN_A).unwrap();
        assert_eq!(a, CpuTimes { total: 1000, idle: 850, own: 50 });
        assert!(CpuTimes::parse("intr 1 2\n", OWN_A).is_none());
    }

    /// 500 ticks passed on the machine, 250 of them idle (idle and iowait): 250 busy, of which
    /// this process took 110; the others took 140 / 500 = 28 %, a busy machine.
    #[test]
    fn the_other_processes_share_is_busy_time_less_our_own_over_all_time() {
        let mut m = LoadMeter::new();
        m.add(CpuTimes::parse(STAT_A, OWN_A).unwrap(), CpuTimes::parse(STAT_B, OWN_B).unwrap());
        assert!((m.other_share().unwrap() - 0.28).abs() < 1e-12);
        assert!((m.own_share().unwrap() - 0.22).abs() < 1e-12);
        let r = LoadRecord::of(&m, Some([1.0, 1.0, 1.0]), None);
        assert!(r.busy);
        assert!(r.warning().unwrap().contains("28 %"), "{:?}", r.warning());
        let quiet = LoadRecord { other_share: Some(0.02), busy: false, ..r };
        assert!(quiet.warning().is_none());
    }

    #[test]
    fn this_machine_s_counters_read_where_proc_exists() {
        if std::path::Path::new("/proc/stat").exists() {
            let t = CpuTimes::now().expect("counters readable");
            assert!(t.total >= t.idle);
            assert!(load_average().is_some());
        }
    }
}
