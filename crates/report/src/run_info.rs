//! What a report records about its run (`run.json`): the command line, the machine, the git
//! revision, the time. The one type that writes the file ([`RunInfo::collect`], serialised by
//! the report writers) and reads it back (`skelbench compare`, `skelbench trend`); a field an
//! older file lacks reads as its default.

use std::path::Path;
use std::process::Command;

use serde::{Deserialize, Serialize};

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
}

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap_or_default()
}

impl Machine {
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
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn iso8601_known_dates() {
        assert_eq!(super::iso8601(0), "1970-01-01T00:00:00Z");
        // 2000-03-01 00:00:00 UTC = 951868800; 2024-02-29 12:34:56 = 1709210096.
        assert_eq!(super::iso8601(951_868_800), "2000-03-01T00:00:00Z");
        assert_eq!(super::iso8601(1_709_210_096), "2024-02-29T12:34:56Z");
    }
}
