//! Report folders written atomically, one run at a time.
//!
//! A run (`skelbench run`, `skelbench sweep`) never writes into its `--out` folder `OUT` in
//! place. [`Staging::begin`]:
//!
//! 1. takes the lock `PARENT/.OUT.lock`, created with `create_new` and holding the pid of the
//!    run: a second run on the same `OUT` is refused in one line ([`FolderError::Locked`]); a
//!    lock left by a run that was killed (its pid no longer running) is reported with the
//!    command that removes it ([`FolderError::StaleLock`]), never taken over silently, since a
//!    pid can be reused;
//! 2. refuses an existing `OUT` that holds files skelbench did not write
//!    ([`FolderError::Foreign`], naming a few and counting the rest) unless forced;
//! 3. creates the empty folder `PARENT/.OUT.partial-PID` that the report is written into.
//!
//! [`Staging::commit`] then copies a `README.md` of the previous report over, writes the
//! completion marker [`COMPLETE`] last, moves the previous
//! report (if any) aside to `OUT.previous-UTC`, renames the partial folder to `OUT`, and
//! removes the previous report unless it holds files skelbench did not write (then it is kept,
//! and named). A run that fails or is killed before the commit leaves `OUT` as it was, and at
//! most a `.OUT.partial-PID` folder without the marker, which `compare` and `trend` refuse
//! ([`is_complete`]); the next run on `OUT` removes such folders of runs no longer running.
//! Nothing is ever deleted in place.

use std::path::{Path, PathBuf};

use skelbench_scene::files::{write_atomic, WriteError};

/// The completion marker: a file written last into every report folder, whose presence says
/// that every other file of the report was written by the same run. `compare` refuses and
/// `trend` skips a folder without it.
pub const COMPLETE: &str = "COMPLETE";

/// The content of [`COMPLETE`] (one line; the run's start time is in `run.json`).
pub const COMPLETE_TEXT: &str = "skelbench report complete: every file of this folder was written by one run\n";

/// How many foreign names [`FolderError::Foreign`] lists before "and N more".
const NAMES_SHOWN: usize = 5;

/// The files skelbench writes into a report folder (`skelbench run`, `sweep`, `compare`):
/// top-level names; beside them the subfolders whose content it writes and the method tables'
/// `{id}.csv` that the folder's `results.json` names ([`method_table_files`]).
const OWN_FILES: [&str; 17] = [
    COMPLETE,
    "results.json",
    "run.json",
    "summary.md",
    "index.html",
    "compare.json",
    "compare.md",
    "summary.csv",
    "metrics.csv",
    "anchors.csv",
    "cost.csv",
    "no_model.csv",
    "verdict.csv",
    "calibration.csv",
    "failures.csv",
    "sweeps.json",
    "points.csv",
];

/// Files a report folder may hold beside skelbench's own: the documentation committed with an
/// example report (`reports/sweeps/README.md`). Not foreign: [`Staging::commit`] copies them
/// into the new report, so that a rerun keeps them.
const CARRIED: [&str; 1] = ["README.md"];

/// Why a report folder cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    /// Another run holds the lock.
    #[error("{}: in use by another skelbench run (pid {pid}, lock {}); wait for it to finish or choose another --out", out.display(), lock.display())]
    Locked {
        /// The report folder.
        out: PathBuf,
        /// The lock file.
        lock: PathBuf,
        /// The pid it holds.
        pid: String,
    },
    /// A lock whose run is no longer running (killed).
    #[error("{}: stale lock {} of pid {pid}, which is no longer running (a killed run); remove it with: rm {}", out.display(), lock.display(), lock.display())]
    StaleLock {
        /// The report folder.
        out: PathBuf,
        /// The lock file.
        lock: PathBuf,
        /// The pid it holds.
        pid: String,
    },
    /// The folder holds files skelbench did not write.
    #[error("{}: holds files skelbench did not write: {}{}; move them away, choose another --out, or pass --force (the folder is then kept as {}.previous-UTC)", out.display(), names.join(", "), if *more > 0 { format!(" and {more} more") } else { String::new() }, out.display())]
    Foreign {
        /// The report folder.
        out: PathBuf,
        /// The first few of them, relative to the folder.
        names: Vec<String>,
        /// How many more.
        more: usize,
    },
    /// `OUT` exists and is not a folder.
    #[error("{}: exists and is not a folder", out.display())]
    NotAFolder {
        /// The path.
        out: PathBuf,
    },
    /// The lock, the partial folder or a rename could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// Whether `pid` is provably not running: on a system with `/proc`, no `/proc/PID` or a zombie.
/// Elsewhere nothing is provable and a pid counts as running.
pub fn pid_is_dead(pid: u32) -> bool {
    if !Path::new("/proc/self").exists() {
        return false;
    }
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => !Path::new(&format!("/proc/{pid}")).exists(),
        // `PID (COMM) STATE ...`: the state follows the last ')'.
        Ok(stat) => stat.rsplit_once(')').is_some_and(|(_, rest)| rest.trim_start().starts_with(['Z', 'X'])),
    }
}

/// Whether the report folder `dir` carries the completion marker [`COMPLETE`].
pub fn is_complete(dir: &Path) -> bool {
    std::fs::symlink_metadata(dir.join(COMPLETE)).is_ok_and(|m| m.is_file())
}

/// The method tables' files (`{id}.csv`, [`crate::csv_files::method_csv_file`]) of the report in
/// `dir`: those of the tables its `results.json` holds (none where it has none or cannot be
/// read). A report written before the method tables holds the frame-skeleton's error budget
/// as each scene's `budget`: its file is `budget.csv`.
pub fn method_table_files(dir: &Path) -> Vec<String> {
    #[derive(serde::Deserialize)]
    struct Results {
        #[serde(default)]
        scenes: Vec<Scene>,
    }
    #[derive(serde::Deserialize)]
    struct Scene {
        #[serde(default)]
        tables: Vec<Id>,
        #[serde(default)]
        budget: Option<serde::de::IgnoredAny>,
    }
    #[derive(serde::Deserialize)]
    struct Id {
        id: String,
    }
    let Ok(bytes) = skelbench_scene::files::read_bounded(&dir.join("results.json"), skelbench_scene::files::MAX_REPORT_FILE_BYTES) else {
        return Vec::new();
    };
    let Ok(results) = serde_json::from_slice::<Results>(&bytes) else {
        return Vec::new();
    };
    let mut files: Vec<String> = results.scenes.iter().flat_map(|s| &s.tables).map(|t| format!("{}.csv", t.id)).collect();
    if results.scenes.iter().any(|s| s.budget.is_some()) {
        files.push("budget.csv".into());
    }
    files.sort();
    files.dedup();
    files
}

/// The files under `dir` (relative paths, sorted) that skelbench does not write into a report
/// folder: anything but [`OWN_FILES`], the method tables' files its `results.json` names
/// ([`method_table_files`]), `charts/*.svg|png|pdf|csv` (each figure, its vector PDF and the
/// CSV of its data), `tables/*.tex` and `vertices/**/*.json|vtu`.
pub fn foreign_files(dir: &Path) -> Vec<String> {
    fn walk(dir: &Path, rel: &str, ext: &[&str], out: &mut Vec<String>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            out.push(format!("{rel}/ (unreadable)"));
            return;
        };
        for e in entries.filter_map(Result::ok) {
            let name = e.file_name().to_string_lossy().into_owned();
            let path = format!("{rel}/{name}");
            match e.file_type() {
                Ok(t) if t.is_dir() => walk(&e.path(), &path, ext, out),
                Ok(t) if t.is_file() && ext.iter().any(|x| name.ends_with(x)) => {}
                _ => out.push(path),
            }
        }
    }
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    let tables = method_table_files(dir);
    for e in entries.filter_map(Result::ok) {
        let name = e.file_name().to_string_lossy().into_owned();
        let t = e.file_type().ok();
        let is_dir = t.is_some_and(|t| t.is_dir());
        let is_file = t.is_some_and(|t| t.is_file());
        match name.as_str() {
            "charts" if is_dir => walk(&e.path(), "charts", &[".svg", ".png", ".pdf", ".csv"], &mut out),
            "vertices" if is_dir => walk(&e.path(), "vertices", &[".json", ".vtu"], &mut out),
            "tables" if is_dir => walk(&e.path(), "tables", &[".tex"], &mut out),
            n if is_file && (OWN_FILES.contains(&n) || CARRIED.contains(&n) || tables.iter().any(|t| t == n)) => {}
            _ => out.push(if is_dir { format!("{name}/") } else { name }),
        }
    }
    out.sort();
    out
}

/// A report being written: the lock held and the partial folder ([module docs](self)).
#[derive(Debug)]
pub struct Staging {
    out: PathBuf,
    partial: PathBuf,
    lock: PathBuf,
    done: bool,
}

/// What [`Staging::commit`] did with the previous report.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Previous {
    /// There was none.
    None,
    /// It held only skelbench's files and was replaced.
    Replaced,
    /// It held other files too and was kept under this name.
    Kept(PathBuf),
}

fn sibling(out: &Path, prefix: &str, suffix: &str) -> PathBuf {
    let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "report".into());
    out.with_file_name(format!("{prefix}{name}{suffix}"))
}

/// `PARENT/.OUT.lock`: the lock file of the report folder `out`.
pub fn lock_of(out: &Path) -> PathBuf {
    sibling(out, ".", ".lock")
}

/// `PARENT/.OUT.partial-PID`: where the run of process `pid` writes the report folder `out`.
pub fn partial_of(out: &Path, pid: u32) -> PathBuf {
    sibling(out, ".", &format!(".partial-{pid}"))
}

impl Staging {
    /// Locks `out` and creates its partial folder; refuses a folder in use, a stale lock, and
    /// (unless `force`) an `out` that holds foreign files ([module docs](self)).
    pub fn begin(out: &Path, force: bool) -> Result<Staging, FolderError> {
        // A relative `--out` named `.` or `..` has no name to make siblings from.
        let out = if out.file_name().is_none() { std::path::absolute(out).unwrap_or_else(|_| out.to_owned()) } else { out.to_owned() };
        let out = out.as_path();
        if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| WriteError::new(parent, e))?;
        }
        if out.exists() && !out.is_dir() {
            return Err(FolderError::NotAFolder { out: out.to_owned() });
        }
        let lock = lock_of(out);
        let pid = std::process::id();
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&lock) {
            Ok(mut f) => {
                use std::io::Write;
                f.write_all(format!("{pid}\n").as_bytes()).map_err(|e| WriteError::new(&lock, e))?;
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                let held = std::fs::read_to_string(&lock).unwrap_or_default().trim().to_owned();
                let dead = held.parse::<u32>().is_ok_and(pid_is_dead);
                let (out, pid) = (out.to_owned(), if held.is_empty() { "unknown".to_owned() } else { held });
                return Err(if dead { FolderError::StaleLock { out, lock, pid } } else { FolderError::Locked { out, lock, pid } });
            }
            Err(e) => return Err(WriteError::new(&lock, e).into()),
        }
        // From here on the lock is ours: Drop removes it.
        let staging = Staging { out: out.to_owned(), partial: partial_of(out, pid), lock, done: false };
        if out.is_dir() && !force {
            let foreign = foreign_files(out);
            if !foreign.is_empty() {
                let more = foreign.len().saturating_sub(NAMES_SHOWN);
                return Err(FolderError::Foreign { out: out.to_owned(), names: foreign.into_iter().take(NAMES_SHOWN).collect(), more });
            }
        }
        staging.remove_dead_partials();
        if staging.partial.exists() {
            // Left by an earlier process with this pid, which is therefore not running.
            std::fs::remove_dir_all(&staging.partial).map_err(|e| WriteError::new(&staging.partial, e))?;
        }
        std::fs::create_dir(&staging.partial).map_err(|e| WriteError::new(&staging.partial, e))?;
        Ok(staging)
    }

    /// The partial folder the report is written into.
    pub fn dir(&self) -> &Path {
        &self.partial
    }

    /// The report folder it becomes.
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// Removes the partial folders of `out` left by runs no longer running (killed).
    fn remove_dead_partials(&self) {
        let (Some(parent), Some(name)) = (self.out.parent(), self.out.file_name()) else {
            return;
        };
        let parent = if parent.as_os_str().is_empty() { Path::new(".") } else { parent };
        let prefix = format!(".{}.partial-", name.to_string_lossy());
        let Ok(entries) = std::fs::read_dir(parent) else {
            return;
        };
        for e in entries.filter_map(Result::ok) {
            let n = e.file_name().to_string_lossy().into_owned();
            if let Some(pid) = n.strip_prefix(&prefix).and_then(|p| p.parse::<u32>().ok()) {
                if pid != std::process::id() && pid_is_dead(pid) && e.file_type().is_ok_and(|t| t.is_dir()) {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
    }

    /// Marks the report complete and moves it into place ([module docs](self)); `utc` names
    /// the previous report if it is kept (`OUT.previous-UTC`).
    pub fn commit(mut self, utc: &str) -> Result<Previous, WriteError> {
        for name in CARRIED {
            let (from, to) = (self.out.join(name), self.partial.join(name));
            if from.is_file() && !to.exists() {
                let bytes = skelbench_scene::files::read_bounded(&from, 64 << 20).map_err(|e| WriteError::new(&to, e.reason()))?;
                write_atomic(&to, &bytes)?;
            }
        }
        write_atomic(&self.partial.join(COMPLETE), COMPLETE_TEXT.as_bytes())?;
        let mut previous = None;
        if self.out.exists() {
            let aside = sibling(&self.out, "", &format!(".previous-{}", utc.replace(':', "")));
            std::fs::rename(&self.out, &aside).map_err(|e| WriteError::new(&self.out, format!("cannot move the previous report aside to {}: {e}", aside.display())))?;
            previous = Some(aside);
        }
        if let Err(e) = std::fs::rename(&self.partial, &self.out) {
            if let Some(aside) = &previous {
                let _ = std::fs::rename(aside, &self.out);
            }
            return Err(WriteError::new(&self.out, format!("cannot rename {} into place: {e}", self.partial.display())));
        }
        self.done = true;
        let _ = std::fs::remove_file(&self.lock);
        Ok(match previous {
            None => Previous::None,
            Some(aside) if foreign_files(&aside).is_empty() => match std::fs::remove_dir_all(&aside) {
                Ok(()) => Previous::Replaced,
                Err(_) => Previous::Kept(aside),
            },
            Some(aside) => Previous::Kept(aside),
        })
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.partial);
        }
        let _ = std::fs::remove_file(&self.lock);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("skelbench-folder-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn the_method_tables_of_a_report_are_its_own_files() {
        // The committed example, written before the method tables: its scenes' `budget`.
        let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reports/default-suite");
        assert_eq!(method_table_files(&example), ["budget.csv"]);
        assert!(foreign_files(&example).is_empty(), "{:?}", foreign_files(&example));
        // A report of now names its tables; another CSV file stays foreign.
        let d = std::env::temp_dir().join(format!("skelbench-folder-tables-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("results.json"), r#"{"scenes": [{"tables": [{"id": "errors"}]}, {"tables": [{"id": "errors"}, {"id": "b"}]}]}"#).unwrap();
        for f in ["errors.csv", "b.csv", "budget.csv", "mine.csv"] {
            std::fs::write(d.join(f), "scene\n").unwrap();
        }
        assert_eq!(method_table_files(&d), ["b.csv", "errors.csv"]);
        assert_eq!(foreign_files(&d), ["budget.csv", "mine.csv"]);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_report_replaces_the_previous_only_when_complete() {
        let d = tmp("commit");
        let out = d.join("r");
        let s = Staging::begin(&out, false).unwrap();
        std::fs::write(s.dir().join("results.json"), "1").unwrap();
        assert!(!out.exists());
        assert!(matches!(Staging::begin(&out, false), Err(FolderError::Locked { .. })));
        assert_eq!(s.commit("2026-01-01T00:00:00Z").unwrap(), Previous::None);
        assert!(is_complete(&out) && !lock_of(&out).exists());
        // A failed second run leaves the first as it was.
        let s = Staging::begin(&out, false).unwrap();
        std::fs::write(s.dir().join("results.json"), "2").unwrap();
        drop(s);
        assert_eq!(std::fs::read_to_string(out.join("results.json")).unwrap(), "1");
        assert!(!partial_of(&out, std::process::id()).exists());
        // A README beside the report is carried over.
        std::fs::write(out.join("README.md"), "notes").unwrap();
        let s = Staging::begin(&out, false).unwrap();
        assert_eq!(s.commit("2026-01-01T00:00:00Z").unwrap(), Previous::Replaced);
        assert_eq!(std::fs::read_to_string(out.join("README.md")).unwrap(), "notes");
        // Foreign files refuse the folder, and with force are kept aside.
        std::fs::write(out.join("notes.txt"), "mine").unwrap();
        let e = Staging::begin(&out, false).unwrap_err().to_string();
        assert!(e.contains("holds files skelbench did not write: notes.txt;"), "{e}");
        let s = Staging::begin(&out, true).unwrap();
        let kept = s.commit("2026-01-01T00:00:00Z").unwrap();
        assert_eq!(kept, Previous::Kept(d.join("r.previous-2026-01-01T000000Z")));
        assert_eq!(std::fs::read_to_string(d.join("r.previous-2026-01-01T000000Z/notes.txt")).unwrap(), "mine");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_stale_lock_is_reported_with_its_removal() {
        let d = tmp("stale");
        let out = d.join("r");
        // Pid 0 is never a user process; a pid beyond pid_max is never running.
        std::fs::write(lock_of(&out), "4194304999\n").unwrap();
        let e = Staging::begin(&out, false).unwrap_err().to_string();
        assert!(e.contains("stale lock") && e.contains(&format!("rm {}", lock_of(&out).display())), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
