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
