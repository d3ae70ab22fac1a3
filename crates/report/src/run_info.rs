//! What a report records about its run (`run.json`): the command line, the machine, the git
//! revision, the time, how busy the machine was while the run timed. The one type that writes the file ([`RunInfo::collect`], serialised by
//! the report writers) and reads it back (`skelbench compare`, `skelbench trend`); a field an
//! older file lacks reads as its default.

use std::path::Path;
use std::process::Command;

use serde::{Deserialize, Serialize};
pub use skelbench_suite::load::{LoadRecord, BUSY_SHARE};
/// The precompute time below which the verdict does not tell two configurations apart, and
/// `skelbench compare` does not judge a change ([`skelbench_suite::verdict::PRECOMPUTE_FLOOR`],
/// re-exported here for the comparison, which reads `run.json` through this module).
pub use skelbench_suite::verdict::PRECOMPUTE_FLOOR;

/// The run's provenance.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct RunInfo {
    /// The command line, as typed (arguments joined by spaces).
    pub command: String,
    /// When the run started (UTC, ISO 8601).
    pub started: String,
    /// `git rev-parse HEAD` of the repository, or `unknown`.
    pub git_revision: String,
    /// Whether `git status --porcelain` listed changes (`None` without git).
    pub git_dirty: Option<bool>,
    /// The machine.
    pub machine: Machine,
    /// The crate version of skelbench.
    pub version: String,
    /// `release` or `debug` (debug assertions on).
    pub profile: String,
    /// How busy the machine was while the run timed (the suite result's
    /// [`skelbench_suite::load::LoadRecord`]; `None` in a file written before it was recorded,
    /// or where the kernel's counters cannot be read).
    #[serde(default)]
    pub load: Option<LoadRecord>,
}

/// The machine the run timed on.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Machine {
    /// CPU model (`/proc/cpuinfo`).
    pub cpu: String,
    /// Logical cores available to the process.
    pub cores: usize,
    /// Total memory (bytes, `/proc/meminfo`).
    pub memory_bytes: Option<u64>,
    /// Operating system (`/etc/os-release`), kernel release.
    pub os: String,
    /// Host name.
    pub hostname: String,
    /// Target architecture.
    pub arch: String,
    /// The CPU frequency governor of cpu0
    /// (`/sys/devices/system/cpu/cpu0/cpufreq/scaling_governor`: `performance`, `powersave`,
    /// ...); `None` where it cannot be read (no cpufreq driver, as on many VMs).
    #[serde(default)]
    pub governor: Option<String>,
    /// cpu0's frequency when the run started, MHz (`scaling_cur_freq`, else `cpu MHz` of
    /// `/proc/cpuinfo`); `None` where neither is readable. Volatile: not part of the machine's
    /// identity ([`Machine::same_machine`]).
    #[serde(default)]
    pub cur_mhz: Option<f64>,
}

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap_or_default()
}

/// The frequency (MHz) of a `scaling_cur_freq` text (kHz), else of the first `cpu MHz` line
/// of a `/proc/cpuinfo` text.
pub fn cur_mhz_of(scaling_cur_freq_khz: &str, cpuinfo: &str) -> Option<f64> {
    let positive = |x: f64| (x.is_finite() && x > 0.0).then_some(x);
    scaling_cur_freq_khz.trim().parse::<f64>().ok().and_then(positive).map(|k| k / 1000.0).or_else(|| {
        cpuinfo
            .lines()
            .find(|l| l.starts_with("cpu MHz"))
            .and_then(|l| l.split_once(':'))
            .and_then(|(_, v)| v.trim().parse::<f64>().ok())
            .and_then(positive)
    })
}

impl Machine {
    /// Whether `self` and `other` are the same machine: the same CPU model, core count,
    /// architecture and host name (an architecture an older `run.json` lacks matches any).
    /// The memory, the operating system's release and the governor and frequency are not
    /// compared: a kernel update or a frequency step does not make another machine.
    pub fn same_machine(&self, other: &Machine) -> bool {
        self.cpu == other.cpu
            && self.cores == other.cores
            && self.hostname == other.hostname
            && (self.arch == other.arch || self.arch.is_empty() || other.arch.is_empty())
    }

    /// The machine's identity in one phrase: `CPU, N cores, ARCH, host HOST`.
    pub fn identity(&self) -> String {
        let mut s = format!("{}, {} cores", self.cpu, self.cores);
        if !self.arch.is_empty() {
            s += &format!(", {}", self.arch);
        }
        s + &format!(", host {}", self.hostname)
    }

    /// This machine.
    pub fn detect() -> Machine {
        let cpuinfo = read("/proc/cpuinfo");
        let cpu = cpuinfo
            .lines()
            .find(|l| l.starts_with("model name"))
            .and_then(|l| l.split_once(':'))
            .map_or_else(|| "unknown".to_string(), |(_, v)| v.trim().to_string());
        let memory_bytes = read("/proc/meminfo")
            .lines()
            .find(|l| l.starts_with("MemTotal:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|k| k.parse::<u64>().ok())
            .map(|k| k * 1024);
        let os_release = read("/etc/os-release");
        let pretty = os_release
            .lines()
            .find(|l| l.starts_with("PRETTY_NAME="))
            .map_or_else(|| std::env::consts::OS.to_string(), |l| l["PRETTY_NAME=".len()..].trim_matches('"').to_string());
        let kernel = read("/proc/sys/kernel/osrelease").trim().to_string();
        Machine {
            cpu,
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            memory_bytes,
            os: if kernel.is_empty() { pretty } else { format!("{pretty}, kernel {kernel}") },
            hostname: read("/proc/sys/kernel/hostname").trim().to_string(),
            arch: std::env::consts::ARCH.to_string(),
            governor: Some(read("/sys/devices/system/cpu/cpu0/cpufreq/scaling_governor").trim().to_string()).filter(|g| !g.is_empty()),
            cur_mhz: cur_mhz_of(&read("/sys/devices/system/cpu/cpu0/cpufreq/scaling_cur_freq"), &cpuinfo),
        }
    }
}

/// `git rev-parse HEAD` and whether the tree has changes, run in `dir`.
pub fn git_revision(dir: &Path) -> (String, Option<bool>) {
    let rev = Command::new("git").arg("-C").arg(dir).args(["rev-parse", "HEAD"]).output();
    let rev = match rev {
        Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout).trim().to_string(),
        _ => return ("unknown".into(), None),
    };
    let dirty = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(["status", "--porcelain", "--untracked-files=no"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| !o.stdout.is_empty());
    (rev, dirty)
}

/// `YYYY-MM-DDTHH:MM:SSZ` of a Unix time (s).
pub fn iso8601(unix: u64) -> String {
    let days = (unix / 86_400) as i64;
    let secs = unix % 86_400;
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + if m <= 2 { 1 } else { 0 };
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", secs / 3600, secs / 60 % 60, secs % 60)
}

impl RunInfo {
    /// The provenance of a run started now with `args`, in the repository at `root`.
    pub fn collect(args: &[String], root: &Path) -> RunInfo {
        let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
        let (git_revision, git_dirty) = git_revision(root);
        // The program by its file name: a path of the machine that ran it never enters a report.
        let command = args
            .iter()
            .enumerate()
            .map(|(i, a)| if i == 0 { Path::new(a).file_name().map_or_else(|| a.clone(), |f| f.to_string_lossy().into_owned()) } else { a.clone() })
            .collect::<Vec<_>>()
            .join(" ");
        RunInfo {
            command,
            started: iso8601(now),
            git_revision,
            git_dirty,
            machine: Machine::detect(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            profile: if cfg!(debug_assertions) { "debug" } else { "release" }.to_string(),
            load: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_info_an_older_run_json_reads_with_no_load_governor_or_frequency() {
        let old = r#"{"command":"skelbench run","started":"2026-12-14T02:14:03Z","git_revision":"abc","git_dirty":false,
            "machine":{"cpu":"Intel(R) Xeon(R) Processor","cores":2,"memory_bytes":8000000000,"os":"Ubuntu","hostname":"vm","arch":"x86_64"},
            "version":"0.1.0","profile":"release"}"#;
        let r: RunInfo = serde_json::from_str(old).unwrap();
        assert!(r.load.is_none() && r.machine.governor.is_none() && r.machine.cur_mhz.is_none());
        assert_eq!(r.machine.cores, 2);
        // and what is written now reads back, the load included
        let mut now = RunInfo::collect(&["skelbench".into(), "run".into()], Path::new("."));
        now.load = Some(LoadRecord { load_before: Some([0.5, 0.4, 0.3]), load_after: None, timed_seconds: 3.0, other_share: Some(0.48), own_share: Some(0.5), threshold: BUSY_SHARE, busy: true, pinned_core: None, jobs: 1 });
        let back: RunInfo = serde_json::from_str(&serde_json::to_string(&now).unwrap()).unwrap();
        assert_eq!(back.load, now.load);
        assert_eq!(back.machine, now.machine);
    }

    #[test]
    fn run_info_frequency_from_cpufreq_in_khz_else_cpuinfo() {
        assert_eq!(cur_mhz_of("2400000\n", ""), Some(2400.0));
        assert_eq!(cur_mhz_of("", "processor\t: 0\ncpu MHz\t\t: 2194.843\n"), Some(2194.843));
        assert_eq!(cur_mhz_of("", "processor\t: 0\n"), None);
    }

    /// Two runs of one machine whose memory total, kernel or frequency differ are the same
    /// machine; another CPU, core count, architecture or host is not.
    #[test]
    fn run_info_the_same_machine_is_its_stable_identity() {
        let a = Machine { cpu: "Xeon".into(), cores: 2, memory_bytes: Some(8), os: "Ubuntu, kernel 6.1".into(), hostname: "vm".into(), arch: "x86_64".into(), governor: None, cur_mhz: Some(2200.0) };
        let b = Machine { memory_bytes: Some(9), os: "Ubuntu, kernel 6.2".into(), governor: Some("performance".into()), cur_mhz: Some(2400.0), ..a.clone() };
        assert!(a.same_machine(&b));
        assert!(a.same_machine(&Machine { arch: String::new(), ..a.clone() }));
        for other in [
            Machine { cpu: "EPYC".into(), ..a.clone() },
            Machine { cores: 4, ..a.clone() },
            Machine { hostname: "other".into(), ..a.clone() },
            Machine { arch: "aarch64".into(), ..a.clone() },
        ] {
            assert!(!a.same_machine(&other), "{other:?}");
        }
        assert_eq!(a.identity(), "Xeon, 2 cores, x86_64, host vm");
    }

    #[test]
    fn iso8601_known_dates() {
        assert_eq!(super::iso8601(0), "1970-01-01T00:00:00Z");
        // 2000-03-01 00:00:00 UTC = 951868800; 2024-02-29 12:34:56 = 1709210096.
        assert_eq!(super::iso8601(951_868_800), "2000-03-01T00:00:00Z");
        assert_eq!(super::iso8601(1_709_210_096), "2024-02-29T12:34:56Z");
    }
}
