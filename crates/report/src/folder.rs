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
//! 2. finishes or rolls back a publish that a killed run left half done, and removes (or,
//!    holding files skelbench did not write, keeps as `OUT.previous-UTC`) what killed runs left
//!    beside `OUT`, one stderr line per folder ([recovery](#recovery));
//! 3. refuses an existing `OUT` that holds files skelbench did not write
//!    ([`FolderError::Foreign`], naming a few and counting the rest) unless forced;
//! 4. creates the empty folder `PARENT/.OUT.partial-PID` that the report is written into.
//!
//! [`Staging::commit`] then copies a `README.md` of the previous report over and writes the
//! completion marker [`COMPLETE`] last. Without a previous report it renames the partial folder
//! to `OUT`. Over a previous report it exchanges the two folders in one step (Linux
//! `renameat2` with `RENAME_EXCHANGE`), so that at every instant `OUT` is either the previous
//! complete report or the new one; the previous report, now under the partial folder's name,
//! is then removed (its marker first, so that a removal cut short never reads as complete) or,
//! if it holds files skelbench did not write, kept as `OUT.previous-UTC`, and named. Where the
//! exchange is not supported (another kernel, some file systems: `EINVAL`, `ENOSYS`), the
//! previous report is renamed to `PARENT/.OUT.old-PID` and the partial folder to `OUT`: a kill
//! between the two renames leaves no `OUT`, which the next run's recovery repairs. A run that
//! fails or is killed before the commit leaves `OUT` as it was, and at most a
//! `.OUT.partial-PID` folder without the marker, which `compare` and `trend` refuse
//! ([`is_complete`]); one killed within the commit leaves `OUT` a complete report and at most
//! a complete report beside it, which the next run removes. Nothing is ever deleted in place.
//!
//! # Recovery
//!
//! Under the lock, before anything else, [`Staging::begin`] looks at the folders
//! `.OUT.partial-PID` and `.OUT.old-PID` of runs no longer running. Where `OUT` is absent (a
//! publish killed between its two renames), a complete partial folder is renamed to `OUT`
//! ("finished"), its run's `.OUT.old-PID` then removed or kept; failing one, a `.OUT.old-PID`
//! is renamed back to `OUT` ("rolled back"). Every other such folder is then removed: an
//! unfinished report, or a complete report that is not at `OUT` (the previous report a killed
//! run had already replaced, or a new one it had not yet published); one that holds files
//! skelbench did not write is kept as `OUT.previous-UTC` instead. Each action is one stderr
//! line naming the folders.

use std::path::{Path, PathBuf};
use std::time::Duration;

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
/// CSV of its data), the same under `figures/` (the figures for a paper), `tables/*.tex` and `vertices/**/*.json|vtu`.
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
            "figures" if is_dir => walk(&e.path(), "figures", &[".svg", ".png", ".pdf", ".csv"], &mut out),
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

/// `PARENT/.OUT.old-PID`: where the run of process `pid` moves the previous report of `out`
/// while it publishes its own, where the folders cannot be exchanged ([module docs](self)).
pub fn old_of(out: &Path, pid: u32) -> PathBuf {
    sibling(out, ".", &format!(".old-{pid}"))
}

/// `OUT.previous-UTC`: where a previous report of `out` that holds files skelbench did not
/// write is kept (`utc` as in `run.json`, without its colons).
fn aside_of(out: &Path, utc: &str) -> PathBuf {
    sibling(out, "", &format!(".previous-{}", utc.replace(':', "")))
}

/// The environment variable of the publish's test hook: `before` (the previous report and the
/// complete new one side by side, just before they are exchanged), `after` (just after, the
/// previous report under the partial folder's name), `fallback` (the publish without the
/// exchange, between its two renames, `OUT` absent) or `fallback-after` (after them). At that
/// instant the run prints `SKELBENCH_TEST_PAUSE_PUBLISH=MOMENT: paused (pid PID)` on stderr and
/// sleeps [`PAUSE`], so that a test can kill it there. Read by [`Staging::commit`] only.
pub const PAUSE_ENV: &str = "SKELBENCH_TEST_PAUSE_PUBLISH";

/// How long the [`PAUSE_ENV`] hook sleeps (s) before the publish goes on: far longer than a
/// test takes to kill the run, short enough that a run it forgets ends by itself.
const PAUSE: Duration = Duration::from_secs(120);

/// The moment [`PAUSE_ENV`] names, if any.
fn pause_moment() -> Option<String> {
    std::env::var(PAUSE_ENV).ok().filter(|m| ["before", "after", "fallback", "fallback-after"].contains(&m.as_str()))
}

/// Sleeps [`PAUSE`] if [`PAUSE_ENV`] names `moment`.
fn pause_at(hook: &Option<String>, moment: &str) {
    if hook.as_deref() == Some(moment) {
        eprintln!("{PAUSE_ENV}={moment}: paused (pid {})", std::process::id());
        std::thread::sleep(PAUSE);
    }
}

/// Exchanges the folders `a` and `b` in one step (Linux `renameat2` with `RENAME_EXCHANGE`):
/// `Ok(false)` where the kernel or the file system cannot (`EINVAL`, `ENOSYS`, `EOPNOTSUPP`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| std::ffi::CString::new(p.as_os_str().as_bytes()).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e));
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: two NUL-terminated paths that live until the call returns; renameat2 reads them
    // only.
    let r = unsafe { libc::syscall(libc::SYS_renameat2, libc::AT_FDCWD, a.as_ptr(), libc::AT_FDCWD, b.as_ptr(), libc::RENAME_EXCHANGE) };
    if r == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EINVAL | libc::ENOSYS | libc::EOPNOTSUPP) => Ok(false),
        _ => Err(e),
    }
}

/// Elsewhere no exchange: the publish renames twice ([module docs](self)).
#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<bool> {
    Ok(false)
}

/// Disposes of a previous report `old` that is no longer at `OUT`: removed (its marker first,
/// so that a removal cut short never reads as complete) if it holds only skelbench's files,
/// else (or if it cannot be removed) moved to `aside` and kept.
fn retire(old: &Path, aside: &Path) -> Previous {
    if foreign_files(old).is_empty() {
        let _ = std::fs::remove_file(old.join(COMPLETE));
        if std::fs::remove_dir_all(old).is_ok() {
            return Previous::Replaced;
        }
    }
    match std::fs::rename(old, aside) {
        Ok(()) => Previous::Kept(aside.to_owned()),
        Err(_) => Previous::Kept(old.to_owned()),
    }
}

/// A folder beside `OUT` left by a run no longer running ([recovery](self#recovery)).
struct Leftover {
    pid: u32,
    path: PathBuf,
    /// `.OUT.old-PID` (the previous report moved aside), else `.OUT.partial-PID`.
    old: bool,
}

impl Staging {
    /// Locks `out`, recovers what killed runs left beside it, and creates its partial folder;
    /// refuses a folder in use, a stale lock, and (unless `force`) an `out` that holds foreign
    /// files ([module docs](self)).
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
        staging.recover();
        if out.is_dir() && !force {
            let foreign = foreign_files(out);
            if !foreign.is_empty() {
                let more = foreign.len().saturating_sub(NAMES_SHOWN);
                return Err(FolderError::Foreign { out: out.to_owned(), names: foreign.into_iter().take(NAMES_SHOWN).collect(), more });
            }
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

    /// The folders `.OUT.partial-PID` and `.OUT.old-PID` of runs no longer running (killed),
    /// or of an earlier process with this run's pid, which is therefore not running either.
    fn leftovers(&self) -> Vec<Leftover> {
        let (Some(parent), Some(name)) = (self.out.parent(), self.out.file_name()) else {
            return Vec::new();
        };
        let parent = if parent.as_os_str().is_empty() { Path::new(".") } else { parent };
        let name = name.to_string_lossy();
        let (partial, old) = (format!(".{name}.partial-"), format!(".{name}.old-"));
        let Ok(entries) = std::fs::read_dir(parent) else {
            return Vec::new();
        };
        let mut found = Vec::new();
        for e in entries.filter_map(Result::ok) {
            let n = e.file_name().to_string_lossy().into_owned();
            let (is_old, rest) = match (n.strip_prefix(&partial), n.strip_prefix(&old)) {
                (Some(rest), _) => (false, rest),
                (None, Some(rest)) => (true, rest),
                (None, None) => continue,
            };
            let Ok(pid) = rest.parse::<u32>() else { continue };
            if (pid == std::process::id() || pid_is_dead(pid)) && e.file_type().is_ok_and(|t| t.is_dir()) {
                found.push(Leftover { pid, path: e.path(), old: is_old });
            }
        }
        found.sort_by_key(|l| (l.pid, l.old));
        found
    }

    /// Finishes or rolls back a publish left half done, then removes or keeps every other
    /// folder killed runs left beside `OUT`, one stderr line each ([recovery](self#recovery)).
    fn recover(&self) {
        let mut left = self.leftovers();
        if left.is_empty() {
            return;
        }
        let out = self.out.display();
        let now = crate::run_info::iso8601(std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()));
        let aside = aside_of(&self.out, &now);
        let fate = |p: Previous, what: &str| match p {
            Previous::Kept(k) => format!("kept {what} as {} (it holds files skelbench did not write)", k.display()),
            _ => format!("removed {what}"),
        };
        if std::fs::symlink_metadata(&self.out).is_err() {
            // A publish killed between its two renames: finish it with the complete report,
            // preferring the run that moved the previous report aside; else roll it back.
            let complete = |l: &Leftover| !l.old && is_complete(&l.path);
            let paired = left.iter().position(|l| complete(l) && left.iter().any(|o| o.old && o.pid == l.pid));
            let newest = || {
                let written = |l: &Leftover| std::fs::metadata(l.path.join(COMPLETE)).and_then(|m| m.modified()).ok();
                left.iter().enumerate().filter(|(_, l)| complete(l)).max_by_key(|(_, l)| written(l)).map(|(i, _)| i)
            };
            if let Some(i) = paired.or_else(newest) {
                let l = left.remove(i);
                if std::fs::rename(&l.path, &self.out).is_ok() {
                    let old = left.iter().position(|o| o.old && o.pid == l.pid).map(|j| left.remove(j));
                    let previous = match old {
                        Some(o) => format!("; {}", fate(retire(&o.path, &aside), &format!("the previous report {}", o.path.display()))),
                        None => String::new(),
                    };
                    eprintln!("{out}: finished the publish of a killed run (pid {}): its complete report {} renamed to {out}{previous}", l.pid, l.path.display());
                }
            } else if let Some(i) = left.iter().position(|l| l.old) {
                let l = left.remove(i);
                if std::fs::rename(&l.path, &self.out).is_ok() {
                    eprintln!("{out}: rolled back the publish of a killed run (pid {}): the previous report {} renamed back to {out}", l.pid, l.path.display());
                }
            }
        }
        for l in left {
            let path = l.path.display();
            if l.old || is_complete(&l.path) {
                let what = format!("{path}, a complete report that a killed run (pid {}) left beside {out}", l.pid);
                eprintln!("{out}: {}", fate(retire(&l.path, &aside), &what));
            } else if std::fs::remove_dir_all(&l.path).is_ok() {
                eprintln!("{out}: removed {path}, left unfinished by a killed run (pid {})", l.pid);
            }
        }
    }

    /// Marks the report complete and moves it into place, exchanging it with the previous
    /// report if there is one ([module docs](self)); `utc` names the previous report if it is
    /// kept (`OUT.previous-UTC`).
    pub fn commit(mut self, utc: &str) -> Result<Previous, WriteError> {
        for name in CARRIED {
            let (from, to) = (self.out.join(name), self.partial.join(name));
            if from.is_file() && !to.exists() {
                let bytes = skelbench_scene::files::read_bounded(&from, skelbench_scene::files::MAX_REPORT_FILE_BYTES).map_err(|e| WriteError::new(&to, e.reason()))?;
                write_atomic(&to, &bytes)?;
            }
        }
        write_atomic(&self.partial.join(COMPLETE), COMPLETE_TEXT.as_bytes())?;
        let hook = pause_moment();
        pause_at(&hook, "before");
        if !self.out.exists() {
            std::fs::rename(&self.partial, &self.out).map_err(|e| WriteError::new(&self.out, format!("cannot rename {} into place: {e}", self.partial.display())))?;
            self.done = true;
            let _ = std::fs::remove_file(&self.lock);
            return Ok(Previous::None);
        }
        let fallback = hook.as_deref().is_some_and(|m| m.starts_with("fallback"));
        let exchanged = !fallback
            && exchange(&self.partial, &self.out).map_err(|e| WriteError::new(&self.out, format!("cannot exchange {} with it: {e}", self.partial.display())))?;
        let old = if exchanged {
            pause_at(&hook, "after");
            self.partial.clone()
        } else {
            let old = old_of(&self.out, std::process::id());
            std::fs::rename(&self.out, &old).map_err(|e| WriteError::new(&self.out, format!("cannot move the previous report aside to {}: {e}", old.display())))?;
            pause_at(&hook, "fallback");
            if let Err(e) = std::fs::rename(&self.partial, &self.out) {
                let _ = std::fs::rename(&old, &self.out);
                return Err(WriteError::new(&self.out, format!("cannot rename {} into place: {e}", self.partial.display())));
            }
            pause_at(&hook, "fallback-after");
            old
        };
        self.done = true;
        let previous = retire(&old, &aside_of(&self.out, utc));
        let _ = std::fs::remove_file(&self.lock);
        Ok(previous)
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

    /// A report folder at `dir` holding `results.json` = `text`, complete or not.
    fn report_at(dir: &Path, text: &str, complete: bool) {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(dir.join("results.json"), text).unwrap();
        if complete {
            std::fs::write(dir.join(COMPLETE), COMPLETE_TEXT).unwrap();
        }
    }

    /// The names in `dir`, sorted.
    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    /// A pid beyond pid_max: never running.
    const DEAD: u32 = 4_194_304_999;

    #[test]
    fn a_publish_over_a_previous_report_exchanges_them_and_leaves_nothing_beside() {
        let d = tmp("exchange");
        let out = d.join("r");
        report_at(&out, "old", true);
        let s = Staging::begin(&out, false).unwrap();
        std::fs::write(s.dir().join("results.json"), "new").unwrap();
        assert_eq!(s.commit("2026-01-01T00:00:00Z").unwrap(), Previous::Replaced);
        assert_eq!(std::fs::read_to_string(out.join("results.json")).unwrap(), "new");
        assert!(is_complete(&out));
        assert_eq!(names(&d), ["r"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn two_folders_are_exchanged_in_one_step_or_left_as_they_were() {
        let d = tmp("swap");
        report_at(&d.join("a"), "a", true);
        report_at(&d.join("b"), "b", false);
        let swapped = exchange(&d.join("a"), &d.join("b")).unwrap();
        let (a, b) = (std::fs::read_to_string(d.join("a/results.json")).unwrap(), std::fs::read_to_string(d.join("b/results.json")).unwrap());
        assert_eq!((a.as_str(), b.as_str()), if swapped { ("b", "a") } else { ("a", "b") });
        assert_eq!(is_complete(&d.join("b")), swapped);
        // On Linux's own file systems (ext4, tmpfs, btrfs, xfs) the exchange is supported.
        #[cfg(target_os = "linux")]
        if std::env::var_os("SKELBENCH_NO_EXCHANGE_FS").is_none() {
            assert!(swapped, "renameat2(RENAME_EXCHANGE) unsupported under {}; set SKELBENCH_NO_EXCHANGE_FS to skip", d.display());
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_publish_killed_between_its_renames_is_finished_by_the_next_run() {
        let d = tmp("finish");
        let out = d.join("r");
        // The state of the fallback publish killed between its renames: no `r`.
        report_at(&old_of(&out, DEAD), "old", true);
        report_at(&partial_of(&out, DEAD), "new", true);
        let s = Staging::begin(&out, false).unwrap();
        assert_eq!(std::fs::read_to_string(out.join("results.json")).unwrap(), "new");
        assert!(is_complete(&out));
        assert_eq!(names(&d), [".r.lock".to_owned(), format!(".r.partial-{}", std::process::id()), "r".to_owned()]);
        drop(s);
        // Only the previous report moved aside: rolled back.
        std::fs::remove_dir_all(&out).unwrap();
        report_at(&old_of(&out, DEAD), "old", true);
        report_at(&partial_of(&out, DEAD), "unfinished", false);
        drop(Staging::begin(&out, false).unwrap());
        assert_eq!(std::fs::read_to_string(out.join("results.json")).unwrap(), "old");
        assert_eq!(names(&d), ["r"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn what_killed_runs_left_beside_a_complete_report_is_removed_or_kept() {
        let d = tmp("leftovers");
        let out = d.join("r");
        report_at(&out, "current", true);
        // A complete report not published (or replaced), an unfinished one, and the previous
        // report of a forced run holding a file of the user's.
        report_at(&partial_of(&out, DEAD), "complete", true);
        report_at(&partial_of(&out, DEAD - 1), "unfinished", false);
        report_at(&old_of(&out, DEAD - 2), "forced", true);
        std::fs::write(old_of(&out, DEAD - 2).join("mine.txt"), "keep").unwrap();
        drop(Staging::begin(&out, false).unwrap());
        assert_eq!(std::fs::read_to_string(out.join("results.json")).unwrap(), "current");
        let left = names(&d);
        assert_eq!(left.len(), 2, "{left:?}");
        assert!(left[0] == "r" && left[1].starts_with("r.previous-"), "{left:?}");
        assert_eq!(std::fs::read_to_string(d.join(&left[1]).join("mine.txt")).unwrap(), "keep");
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
