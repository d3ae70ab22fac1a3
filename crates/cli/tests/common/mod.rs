//! Helpers shared by the binary's integration tests (each test file includes this module with
//! `mod common;`; not every file uses every helper).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// The repository root of this checkout.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// The checkout whose committed scenes a test runs: `SKELBENCH_TEST_ROOT` if set (another
/// checkout), else this one.
pub fn test_root() -> PathBuf {
    std::env::var_os("SKELBENCH_TEST_ROOT")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .canonicalize()
        .unwrap()
}

/// What [`tree`] does with a folder it cannot list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unreadable {
    /// Fail the test naming the folder.
    Panic,
    /// Leave it out (a test that makes folders unreadable on purpose).
    Skip,
}

/// Every file under `dir`, relative to it, with its bytes, sorted by path.
pub fn tree(dir: &Path, unreadable: Unreadable) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        let entries = match std::fs::read_dir(&d) {
            Ok(entries) => entries,
            Err(e) if unreadable == Unreadable::Panic => panic!("{}: {e}", d.display()),
            Err(_) => continue,
        };
        for e in entries {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                files.push((p.strip_prefix(dir).unwrap().to_owned(), std::fs::read(&p).unwrap()));
            }
        }
    }
    files.sort();
    files
}

/// `cmd` spawned with no standard input and both outputs piped (for a test that reads them
/// while it waits, or kills the process after a deadline).
pub fn spawn_piped(cmd: &mut Command) -> Child {
    cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap()
}

/// Runs `f` while as many threads as the machine has cores spin.
pub fn beside_a_hog<T>(f: impl FnOnce() -> T) -> T {
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let n = std::thread::available_parallelism().map_or(2, |n| n.get());
    let hogs: Vec<_> = (0..n)
        .map(|_| {
            let stop = std::sync::Arc::clone(&stop);
            std::thread::spawn(move || {
                let mut x = 1u64;
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    for _ in 0..10_000 {
                        x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                    }
                    std::hint::black_box(x);
                }
            })
        })
        .collect();
    let out = f();
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    for h in hogs {
        h.join().unwrap();
    }
    out
}
