//! Never a silent wrong answer, never lost data (issue 16), on the `skelbench` binary:
//!
//! - a result file filed under another case (a reference copied over another load's, a volume
//!   mesh of another size or scene, a sweep point naming another contact point) is refused by
//!   `check`, `run`, `deform` and `sweep` with one line naming both, exit 2, before anything is
//!   measured or written;
//! - report folders are written atomically under a lock and carry the completion marker that
//!   `compare` requires and `trend` checks; a run killed with SIGKILL at several moments never
//!   leaves an unfinished folder `compare` accepts, and never loses the previous complete
//!   report; killed at the publish itself, `--out` is the previous or the new complete report,
//!   and the next run recovers in one line what the killed run left;
//! - an `--out` holding files skelbench did not write is refused (listing them) unless
//!   `--force`, which keeps them aside; nothing is deleted in place;
//! - a file skelbench cannot write (here: over the file-size limit, `ulimit -f`) exits 4 with
//!   one line naming the file and the system's reason, not as a method's failure, and leaves no
//!   report and no truncated file;
//! - a FIFO, a device or an oversized file as any input is refused at once in one line; bad
//!   numeric flags are refused in one line; a run with no usable reference writes no report.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
/// The bounds written once, the output folders checked before a run, the smaller items
/// (`crates/scene/src/limits.rs`, `crates/cli/src/out.rs`).
#[path = "integrity/limits.rs"]
mod limits;
use common::repo;


fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_skelbench")
}

fn skelbench(args: &[&str], cwd: &Path) -> Output {
    Command::new(bin()).args(args).current_dir(cwd).stdin(Stdio::null()).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skelbench-integrity-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The one stderr line of a refused command, checked to be the only one.
fn one_line(out: &Output) -> String {
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 1, "expected one stderr line: {err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// A temporary repository holding the suite's `box` scene with its render mesh, references
/// and the volume meshes named in `volumes`.
fn box_root(tag: &str, volumes: &[&str]) -> PathBuf {
    let root = scratch(tag);
    let repo = repo();
    std::fs::create_dir_all(root.join("meshes/scenes")).unwrap();
    std::fs::create_dir_all(root.join("meshes/box/reference")).unwrap();
    std::fs::create_dir_all(root.join("meshes/box/volume")).unwrap();
    std::fs::copy(repo.join("meshes/scenes/box.toml"), root.join("meshes/scenes/box.toml")).unwrap();
    std::fs::copy(repo.join("meshes/box/render_mesh.json"), root.join("meshes/box/render_mesh.json")).unwrap();
    for load in ["force_center", "force_edge", "indent_center", "indent_edge"] {
        let f = format!("meshes/box/reference/{load}.json");
        std::fs::copy(repo.join(&f), root.join(&f)).unwrap();
    }
    for v in volumes {
        let f = format!("meshes/box/volume/h{v}mm.json");
        std::fs::copy(repo.join(&f), root.join(&f)).unwrap();
    }
    root
}

fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    common::tree(dir, common::Unreadable::Skip)
}

/// The names in `dir` that start with `prefix`.
fn entries_starting(dir: &Path, prefix: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
        .map(|e| e.path())
        .collect();
    v.sort();
    v
}

/// The fast run of these tests: the box scene, the zero baseline, the shortest trajectory.
fn fast_run(root: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero"];
    args.extend(["--updates", "1000", "--warmup", "0", "--no-charts", "--quiet", "--out", out.to_str().unwrap()]);
    args.extend(extra);
    skelbench(&args, root)
}

// Identity.

#[test]
fn a_reference_copied_over_another_load_is_refused_everywhere() {
    let root = box_root("identity", &[]);
    let refs = root.join("meshes/box/reference");
    std::fs::copy(refs.join("force_center.json"), refs.join("force_edge.json")).unwrap();

    let out = skelbench(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert!(
        err.starts_with("meshes/box/reference/force_edge.json: load.name: the file records load \"force_center\", but it is read for load \"force_edge\""),
        "{err}"
    );
    assert!(out.stdout.is_empty());

    // run: refused before anything is measured; no report folder.
    let report = root.join("reports/r");
    let out = fast_run(&root, &report, &[]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(err.contains("load.name: the file records load \"force_center\"") && err.contains("no report written"), "{err}");
    assert!(text(&out.stdout).lines().any(|l| l.contains("force_edge") && l.ends_with("misfiled")), "{}", text(&out.stdout));
    assert!(!report.exists() && !root.join("reports").exists() || entries_starting(&root.join("reports"), "").is_empty());

    // deform: nothing written.
    let vtu = root.join("deform");
    let out = skelbench(&["deform", "box", "--root", root.to_str().unwrap(), "--load", "force_edge", "--method", "zero", "--out", vtu.to_str().unwrap()], &root);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("the file records load \"force_center\""));
    assert!(!vtu.exists());

    // The same name, but the centre's point: the point is compared exactly.
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(refs.join("force_center.json")).unwrap()).unwrap();
    v["load"]["name"] = "force_edge".into();
    std::fs::write(refs.join("force_edge.json"), v.to_string()).unwrap();
    let out = skelbench(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(2));
    let err = one_line(&out);
    assert!(err.contains("force_edge.json: load.point: the file records [0.05, 0.03], but it is read for [0.04, 0.03]"), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_volume_mesh_of_another_size_or_scene_is_refused() {
    let root = box_root("volume", &["10", "5"]);
    let vol = root.join("meshes/box/volume");
    let out = skelbench(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    std::fs::copy(vol.join("h10mm.json"), vol.join("h5mm.json")).unwrap();
    let out = skelbench(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert!(err.contains("h5mm.json: size: the file records element size 0.01 m, but it is read for h5mm, 0.005 m"), "{err}");

    std::fs::copy(repo().join("meshes/one_round_hole/volume/h5mm.json"), vol.join("h5mm.json")).unwrap();
    let out = skelbench(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert!(err.contains("h5mm.json: scene.name: the file records scene \"one_round_hole\", but it is read for scene \"box\""), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn a_sweep_point_naming_another_contact_point_is_refused() {
    let root = scratch("sweep");
    std::fs::create_dir_all(root.join("meshes/scenes")).unwrap();
    copy_tree(&repo().join("sweeps/contact_grid"), &root.join("sweeps/contact_grid"));
    let manifest = root.join("sweeps/contact_grid/sweep.toml");
    let t = std::fs::read_to_string(&manifest).unwrap();
    // The first point keeps its load case (x = 6 mm) but claims x = 15 mm.
    let t = t.replacen("load = \"indent_x006_y006\"\nstep = 0\nx = 0.006", "load = \"indent_x006_y006\"\nstep = 0\nx = 0.015", 1);
    std::fs::write(&manifest, t).unwrap();
    let out_dir = root.join("out");
    let out = skelbench(&["sweep", "contact_grid", "--root", root.to_str().unwrap(), "--method", "zero", "--no-charts", "--quiet", "--out", out_dir.to_str().unwrap()], &root);
    assert_eq!(out.status.code(), Some(2), "{}{}", text(&out.stdout), text(&out.stderr));
    let err = text(&out.stderr);
    assert!(err.contains("sweep.toml: points[0].x: the manifest records Some(0.015), but the case it names has 0.006"), "{err}");
    assert!(!out_dir.exists());
    let _ = std::fs::remove_dir_all(&root);
}

// Atomic, locked report folders.

#[test]
fn a_run_writes_a_complete_marker_and_leaves_no_lock_nor_partial_folder() {
    let root = box_root("complete", &[]);
    let out_dir = root.join("reports/r");
    let out = fast_run(&root, &out_dir, &["--vertices"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(out_dir.join("COMPLETE").is_file());
    assert!(out_dir.join("vertices/box/force_center/zero-field.json").is_file());
    assert_eq!(entries_starting(&root.join("reports"), ".").len(), 0, "{:?}", entries_starting(&root.join("reports"), "."));
    // A rerun replaces it (only skelbench's files were there).
    let out = fast_run(&root, &out_dir, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(entries_starting(&root.join("reports"), "").len(), 1);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_second_run_on_the_same_out_is_refused_and_a_stale_lock_named() {
    let root = box_root("lock", &[]);
    let reports = root.join("reports");
    std::fs::create_dir_all(&reports).unwrap();
    let out_dir = reports.join("r");
    // A lock held by a running process (this test).
    std::fs::write(reports.join(".r.lock"), format!("{}\n", std::process::id())).unwrap();
    let out = fast_run(&root, &out_dir, &[]);
    assert_eq!(out.status.code(), Some(2));
    let err = one_line(&out);
    assert!(err.contains(&format!("in use by another skelbench run (pid {}", std::process::id())), "{err}");
    assert!(!out_dir.exists());
    // A lock of a process that has exited.
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    std::fs::write(reports.join(".r.lock"), format!("{dead}\n")).unwrap();
    let out = fast_run(&root, &out_dir, &[]);
    assert_eq!(out.status.code(), Some(2));
    let err = one_line(&out);
    assert!(err.contains(&format!("stale lock {} of pid {dead}, which is no longer running", reports.join(".r.lock").display())), "{err}");
    assert!(err.contains(&format!("remove it with: rm {}", reports.join(".r.lock").display())), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn an_out_with_foreign_files_is_refused_unless_forced_and_nothing_is_deleted() {
    let root = box_root("foreign", &[]);
    let out_dir = root.join("reports/r");
    std::fs::create_dir_all(out_dir.join("vertices/box")).unwrap();
    // What `run` used to delete: a file of the user's inside vertices/.
    std::fs::write(out_dir.join("vertices/box/mine.txt"), "keep me").unwrap();
    for i in 0..7 {
        std::fs::write(out_dir.join(format!("note{i}.txt")), "mine").unwrap();
    }
    let before = snapshot(&out_dir);
    let out = fast_run(&root, &out_dir, &[]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = one_line(&out);
    assert!(
        err.contains("holds files skelbench did not write: note0.txt, note1.txt, note2.txt, note3.txt, note4.txt and 3 more; move them away, choose another --out, or pass --force"),
        "{err}"
    );
    assert_eq!(snapshot(&out_dir), before);

    let out = fast_run(&root, &out_dir, &["--force"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(out_dir.join("COMPLETE").is_file());
    let kept = entries_starting(&root.join("reports"), "r.previous-");
    assert_eq!(kept.len(), 1, "{}", text(&out.stdout));
    assert_eq!(snapshot(&kept[0]), before, "the previous folder is kept whole");
    assert!(text(&out.stdout).contains("is kept in"));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn compare_refuses_and_trend_skips_a_report_without_its_marker() {
    let root = box_root("marker", &[]);
    let (a, b) = (root.join("reports/a"), root.join("reports/b"));
    for d in [&a, &b] {
        let out = fast_run(&root, d, &["--no-vertices"]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    }
    // Two runs' timings on a loaded machine may differ beyond the measured band (exit 3);
    // the marker is what this test is about, so timings are not judged here.
    let out = skelbench(
        &["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--timing-band", "1000", "--out", root.join("cmp").to_str().unwrap()],
        &root,
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    std::fs::remove_file(b.join("COMPLETE")).unwrap();
    let out = skelbench(&["compare", a.to_str().unwrap(), b.to_str().unwrap()], &root);
    assert_eq!(out.status.code(), Some(2));
    let err = one_line(&out);
    assert!(err.contains(&format!("{}: not a complete report (no COMPLETE marker", b.display())), "{err}");
    assert!(!b.join("compare.json").exists());
    let out = skelbench(&["trend", root.join("reports").to_str().unwrap(), "--out", root.join("trend").to_str().unwrap()], &root);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).starts_with("trend of 1 reports"), "{}", text(&out.stdout));
    assert!(text(&out.stderr).contains(&format!("skipped {}: not a complete report (no COMPLETE marker", b.display())), "{}", text(&out.stderr));
    let _ = std::fs::remove_dir_all(&root);
}

/// `skelbench run` killed with SIGKILL at several moments (as soon as its partial folder
/// appears, and after fixed delays) over a previous complete report: afterwards `--out` is
/// either that report unchanged or a new complete one, every partial folder left without the
/// completion marker is refused by `compare`, and the lock left is reported as stale. Then
/// killed at the publish itself, through the test hook `SKELBENCH_TEST_PAUSE_PUBLISH`
/// (crates/report/src/folder.rs): just before the exchange of the two reports and just after
/// it, `--out` is the previous or the new complete report that `compare` accepts; on the path
/// without the exchange, killed between its two renames (`--out` absent) and after them. After
/// each of these kills the next run recovers in one stderr line naming what it did, and leaves
/// nothing beside `--out`.
#[test]
fn a_run_killed_at_any_moment_never_leaves_a_folder_compare_accepts() {
    let root = box_root("kill", &[]);
    let reports = root.join("reports");
    let out_dir = reports.join("r");
    let out = fast_run(&root, &out_dir, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let mut previous = snapshot(&out_dir);
    let accepted = |dir: &Path| {
        let o = skelbench(&["compare", dir.to_str().unwrap(), dir.to_str().unwrap(), "--out", root.join("cmp").to_str().unwrap()], &root);
        o.status.code() == Some(0)
    };
    // None: killed as soon as the partial folder exists; Some(ms): after that delay.
    let moments: [Option<u64>; 7] = [None, Some(0), Some(100), Some(300), Some(700), Some(1500), Some(3000)];
    for moment in moments {
        let start = Instant::now();
        let mut child = Command::new(bin())
            .args(["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--updates", "20000", "--warmup", "0", "--quiet"])
            .args(["--out", out_dir.to_str().unwrap()])
            .current_dir(&root)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        match moment {
            None => {
                let partial = reports.join(format!(".r.partial-{}", child.id()));
                while !partial.exists() && child.try_wait().unwrap().is_none() && start.elapsed() < Duration::from_secs(60) {
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
            Some(ms) => std::thread::sleep(Duration::from_millis(ms)),
        }
        let finished = child.try_wait().unwrap().is_some();
        let _ = child.kill(); // SIGKILL
        child.wait().unwrap();
        let now = snapshot(&out_dir);
        if now != previous {
            // Only a run that completed may have replaced it, and then with a complete report.
            assert!(out_dir.join("COMPLETE").is_file(), "{moment:?}: the report folder changed and is not complete");
            assert!(accepted(&out_dir), "{moment:?}: compare refused {}", out_dir.display());
        }
        for partial in entries_starting(&reports, ".r.partial-") {
            // A complete report under that name is the previous one, exchanged out: compare
            // may read it. Every other one it refuses.
            if !partial.join("COMPLETE").is_file() {
                let o = skelbench(&["compare", out_dir.to_str().unwrap(), partial.to_str().unwrap()], &root);
                assert_eq!(o.status.code(), Some(2), "{moment:?}: compare accepted the partial folder {}", partial.display());
            }
        }
        let lock = reports.join(".r.lock");
        if lock.exists() {
            assert!(!finished || moment.is_none());
            let o = fast_run(&root, &out_dir, &[]);
            assert_eq!(o.status.code(), Some(2));
            assert!(one_line(&o).contains("stale lock"), "{moment:?}");
            std::fs::remove_file(&lock).unwrap();
        }
        // The reference for the next moment: whatever complete report is there now.
        assert!(out_dir.join("COMPLETE").is_file(), "{moment:?}: no complete report left");
        previous = snapshot(&out_dir);
    }
    // The next run removes the partial folders the killed runs left, and completes.
    let out = fast_run(&root, &out_dir, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(entries_starting(&reports, ".").is_empty(), "{:?}", entries_starting(&reports, "."));

    // The publish itself.
    let show = |p: &Path| p.display().to_string();
    let out_s = show(&out_dir);
    for moment in ["before", "after", "fallback", "fallback-after"] {
        let previous = snapshot(&out_dir);
        let pid = killed_at_publish(&root, &out_dir, moment);
        let (partial, old) = (reports.join(format!(".r.partial-{pid}")), reports.join(format!(".r.old-{pid}")));
        let expect = match moment {
            "before" => {
                // The new report complete beside the previous one, which is unchanged.
                assert_eq!(snapshot(&out_dir), previous, "{moment}");
                assert!(partial.join("COMPLETE").is_file(), "{moment}");
                format!("{out_s}: removed {}, a complete report that a killed run (pid {pid}) left beside {out_s}", show(&partial))
            }
            "after" => {
                // The new report in place, the previous one whole under the partial's name.
                assert!(snapshot(&out_dir) != previous && out_dir.join("COMPLETE").is_file(), "{moment}");
                assert_eq!(snapshot(&partial), previous, "{moment}");
                format!("{out_s}: removed {}, a complete report that a killed run (pid {pid}) left beside {out_s}", show(&partial))
            }
            "fallback" => {
                // Without the exchange: between the renames there is no report at --out.
                assert!(!out_dir.exists(), "{moment}");
                assert_eq!(snapshot(&old), previous, "{moment}");
                assert!(partial.join("COMPLETE").is_file(), "{moment}");
                let o = skelbench(&["compare", &out_s, &out_s], &root);
                assert_eq!(o.status.code(), Some(2), "{moment}: {}", text(&o.stderr));
                format!(
                    "{out_s}: finished the publish of a killed run (pid {pid}): its complete report {} renamed to {out_s}; removed the previous report {}",
                    show(&partial),
                    show(&old)
                )
            }
            _ => {
                assert!(snapshot(&out_dir) != previous && out_dir.join("COMPLETE").is_file(), "{moment}");
                assert_eq!(snapshot(&old), previous, "{moment}");
                format!("{out_s}: removed {}, a complete report that a killed run (pid {pid}) left beside {out_s}", show(&old))
            }
        };
        if moment != "fallback" {
            assert!(accepted(&out_dir), "{moment}: compare refused {out_s}");
        }
        // The lock of the killed run is named, then removed by hand as its message says.
        let lock = reports.join(".r.lock");
        let o = fast_run(&root, &out_dir, &[]);
        assert_eq!(o.status.code(), Some(2), "{moment}");
        assert!(one_line(&o).contains(&format!("stale lock {} of pid {pid}", show(&lock))), "{moment}");
        std::fs::remove_file(&lock).unwrap();
        // The next run says what it recovered, in one line, and leaves nothing beside --out.
        let o = fast_run(&root, &out_dir, &[]);
        assert_eq!(o.status.code(), Some(0), "{moment}: {}", text(&o.stderr));
        let err = text(&o.stderr);
        let recovered: Vec<&str> = err.lines().filter(|l| l.starts_with(&format!("{out_s}: "))).collect();
        assert_eq!(recovered, [expect.as_str()], "{moment}: {err}");
        assert!(accepted(&out_dir), "{moment}: compare refused {out_s} after the recovery");
        assert_eq!(entries_starting(&reports, ""), [out_dir.clone()], "{moment}");
    }
    let _ = std::fs::remove_dir_all(&root);
}

/// The fast run over `out` paused by the publish's test hook at `moment` and SIGKILLed there
/// (within 120 s, else the test fails): the run's pid.
fn killed_at_publish(root: &Path, out: &Path, moment: &str) -> u32 {
    use std::io::BufRead;
    let mut child = Command::new(bin())
        .args(["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--updates", "1000", "--warmup", "0", "--no-charts", "--quiet"])
        .args(["--out", out.to_str().unwrap()])
        .env("SKELBENCH_TEST_PAUSE_PUBLISH", moment)
        .current_dir(root)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr).lines().map_while(Result::ok) {
            if line.starts_with("SKELBENCH_TEST_PAUSE_PUBLISH=") {
                let _ = tx.send(line);
            }
        }
    });
    let line = rx.recv_timeout(Duration::from_secs(120));
    let _ = child.kill(); // SIGKILL
    child.wait().unwrap();
    assert_eq!(line.ok(), Some(format!("SKELBENCH_TEST_PAUSE_PUBLISH={moment}: paused (pid {pid})")), "the run did not pause at {moment}");
    pid
}

// I/O errors.

/// `skelbench ARGS` under a file-size limit of `blocks` 512-byte blocks, SIGXFSZ ignored so that
/// a write beyond it fails with EFBIG ("File too large").
fn skelbench_limited(blocks: u32, args: &[&str], cwd: &Path) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("trap '' XFSZ; ulimit -f {blocks} && exec \"$0\" \"$@\""))
        .arg(bin())
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

#[test]
fn a_file_skelbench_cannot_write_exits_4_naming_it_and_leaves_nothing() {
    let root = box_root("io", &[]);
    let reports = root.join("reports");
    let out_dir = reports.join("r");
    let common = ["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--updates", "1000", "--warmup", "0", "--no-charts", "--quiet"];
    // A vertices file (tens of kB) over a 4 kB limit.
    let mut args = common.to_vec();
    args.extend(["--vertices", "--out", out_dir.to_str().unwrap()]);
    let out = skelbench_limited(8, &args, &root);
    assert_eq!(out.status.code(), Some(4), "{}{}", text(&out.stdout), text(&out.stderr));
    let err = one_line(&out);
    assert!(err.contains("/vertices/box/") && err.contains(": cannot write: File too large"), "{err}");
    assert!(!out_dir.exists());
    assert!(entries_starting(&reports, ".").is_empty(), "{:?}", entries_starting(&reports, "."));

    // results.json over the limit, with the previous report kept.
    let out = fast_run(&root, &out_dir, &["--no-vertices"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let before = snapshot(&out_dir);
    let mut args = common.to_vec();
    args.extend(["--no-vertices", "--out", out_dir.to_str().unwrap()]);
    let out = skelbench_limited(8, &args, &root);
    assert_eq!(out.status.code(), Some(4), "{}{}", text(&out.stdout), text(&out.stderr));
    let err = one_line(&out);
    assert!(err.contains("/results.json: cannot write: File too large"), "{err}");
    assert_eq!(snapshot(&out_dir), before);
    assert!(entries_starting(&reports, ".").is_empty(), "{:?}", entries_starting(&reports, "."));
    let _ = std::fs::remove_dir_all(&root);
}

// Bounds.

fn mkfifo(path: &Path) {
    let ok = Command::new("mkfifo").arg(path).status().unwrap().success();
    assert!(ok, "mkfifo {}", path.display());
}

/// `skelbench ARGS`, failing the test if it does not end within 20 s (a hang on a FIFO).
fn skelbench_bounded(args: &[&str], cwd: &Path) -> Output {
    let mut child = common::spawn_piped(Command::new(bin()).args(args).current_dir(cwd));
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("skelbench {args:?} hung");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn a_fifo_or_device_as_any_input_is_refused_at_once() {
    let root = box_root("fifo", &["10"]);
    let m = root.join("meshes/box");
    // Scene file.
    let fifo_scene = root.join("fifo.toml");
    mkfifo(&fifo_scene);
    let out = skelbench_bounded(&["check", fifo_scene.to_str().unwrap()], &root);
    assert_eq!(out.status.code(), Some(2));
    assert!(one_line(&out).contains("fifo.toml: cannot read the scene file: not a regular file (a FIFO)"), "{}", text(&out.stderr));
    // Reference, volume mesh, render mesh: one at a time.
    for (file, what) in [("reference/force_edge.json", "reference"), ("volume/h10mm.json", "volume mesh"), ("render_mesh.json", "render mesh")] {
        let path = m.join(file);
        let saved = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        mkfifo(&path);
        let out = skelbench_bounded(&["check", "meshes/scenes/box.toml"], &root);
        assert_eq!(out.status.code(), Some(2), "{what}: {}", text(&out.stderr));
        let err = one_line(&out);
        assert!(err.starts_with(&format!("meshes/box/{file}: cannot read the {what}: not a regular file (a FIFO)")), "{what}: {err}");
        std::fs::remove_file(&path).unwrap();
        std::fs::write(&path, saved).unwrap();
    }
    // A device behind the render mesh's name.
    let mesh = m.join("render_mesh.json");
    std::fs::remove_file(&mesh).unwrap();
    std::os::unix::fs::symlink("/dev/zero", &mesh).unwrap();
    let out = skelbench_bounded(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(2));
    assert!(one_line(&out).contains("render_mesh.json: cannot read the render mesh: not a regular file (a character device)"), "{}", text(&out.stderr));
    // A sweep manifest.
    let sweep = root.join("sweeps/s");
    std::fs::create_dir_all(&sweep).unwrap();
    mkfifo(&sweep.join("sweep.toml"));
    let out = skelbench_bounded(&["sweep", "s", "--root", root.to_str().unwrap(), "--out", root.join("sw").to_str().unwrap()], &root);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(one_line(&out).contains("sweep.toml: file: not a regular file (a FIFO)"), "{}", text(&out.stderr));
    // A report file read by compare.
    let report = root.join("reports/a");
    std::fs::remove_file(&mesh).unwrap();
    std::fs::copy(repo().join("meshes/box/render_mesh.json"), &mesh).unwrap();
    let o = fast_run(&root, &report, &["--no-vertices"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    std::fs::remove_file(report.join("metrics.csv")).unwrap();
    mkfifo(&report.join("metrics.csv"));
    let out = skelbench_bounded(&["compare", report.to_str().unwrap(), report.to_str().unwrap()], &root);
    assert_eq!(out.status.code(), Some(2));
    assert!(one_line(&out).contains("metrics.csv: not a regular file (a FIFO)"), "{}", text(&out.stderr));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn files_beyond_their_size_cap_are_refused_without_reading_them() {
    let root = box_root("caps", &[]);
    let path = root.join("meshes/box/reference/force_edge.json");
    // A sparse file one byte over the reference cap (256 MiB): nothing is allocated.
    let f = std::fs::OpenOptions::new().write(true).truncate(true).open(&path).unwrap();
    f.set_len((256 << 20) + 1).unwrap();
    drop(f);
    let start = Instant::now();
    let out = skelbench_bounded(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(2));
    let err = one_line(&out);
    assert!(err.contains("force_edge.json: cannot read the reference: 268435457 bytes or more; at most 268435456 bytes are read from such a file"), "{err}");
    assert!(start.elapsed() < Duration::from_secs(20));
    let mesh = root.join("meshes/box/render_mesh.json");
    let f = std::fs::OpenOptions::new().write(true).truncate(true).open(&mesh).unwrap();
    let cap = skelbench_scene::files::MAX_RENDER_MESH_BYTES;
    f.set_len(cap + 1).unwrap();
    drop(f);
    let out = skelbench_bounded(&["check", "meshes/scenes/box.toml"], &root);
    assert_eq!(out.status.code(), Some(2));
    let expected = format!("render_mesh.json: cannot read the render mesh: {} bytes or more; at most {cap}", cap + 1);
    assert!(one_line(&out).contains(&expected), "{}", text(&out.stderr));
    let _ = std::fs::remove_dir_all(&root);
}

/// What stands at an input's name in [`every_command_that_reads_a_named_file_refuses_a_fifo_a_device_and_an_oversized_file`].
#[derive(Debug, Clone, Copy)]
enum Hostile {
    Fifo,
    /// A symbolic link to `/dev/zero`, which never ends.
    Device,
    /// A sparse file one byte over the cap (nothing allocated, nothing read).
    Oversized(u64),
}

/// Puts `what` at `path` (replacing what is there).
fn plant(path: &Path, what: Hostile) {
    let _ = std::fs::remove_file(path);
    match what {
        Hostile::Fifo => mkfifo(path),
        Hostile::Device => std::os::unix::fs::symlink("/dev/zero", path).unwrap(),
        Hostile::Oversized(cap) => std::fs::File::create(path).unwrap().set_len(cap + 1).unwrap(),
    }
}

/// Each command that reads a file the user names — `score` (its displacement file), `check`
/// and `deform` (the scene file), `compare` and `trend` (a report's `results.json`) — fed a
/// FIFO, `/dev/zero` behind a link and a file one byte over its cap: exit 2 within 20 s (a FIFO
/// is never waited on, the device never read to its end), one stderr line naming the file and
/// why. The caps: the scene file's 1 MiB, which a device reaches (the scene reader reads a
/// character device up to its cap), the displacement file's 512 MiB and the report file's
/// 512 MiB (`crates/scene/src/files.rs`).
#[test]
fn every_command_that_reads_a_named_file_refuses_a_fifo_a_device_and_an_oversized_file() {
    use skelbench_scene::files::{MAX_DISPLACEMENTS_BYTES, MAX_REPORT_FILE_BYTES, MAX_SCENE_BYTES};
    let root = box_root("named", &[]);
    let r = root.to_str().unwrap().to_owned();
    let scene_cap = MAX_SCENE_BYTES as u64;
    let too_large = |cap: u64| format!("{} bytes or more; at most {cap} bytes are read from such a file", cap + 1);
    let kinds = [Hostile::Fifo, Hostile::Device];
    // A report for compare and trend (before anything is planted).
    let reports = root.join("reports");
    let (a, b) = (reports.join("a"), reports.join("b"));
    for d in [&a, &b] {
        let o = fast_run(&root, d, &["--no-vertices"]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    }
    let mut cases: Vec<(String, Vec<String>, PathBuf, Hostile, String)> = Vec::new();
    // score: the displacement file.
    let file = root.join("answer.json");
    for what in kinds.into_iter().chain([Hostile::Oversized(MAX_DISPLACEMENTS_BYTES)]) {
        let why = match what {
            Hostile::Fifo => "not a regular file (a FIFO)".to_owned(),
            Hostile::Device => "not a regular file (a character device)".to_owned(),
            Hostile::Oversized(cap) => too_large(cap),
        };
        let args = vec!["score".into(), "box".into(), "--root".into(), r.clone(), "--load".into(), "indent_center".into(), file.display().to_string()];
        cases.push(("score".into(), args, file.clone(), what, format!("{}: cannot read: {why}", file.display())));
    }
    // check and deform: the scene file.
    let scene = root.join("hostile.toml");
    for what in kinds.into_iter().chain([Hostile::Oversized(scene_cap)]) {
        let why = match what {
            Hostile::Fifo => "cannot read the scene file: not a regular file (a FIFO)".to_owned(),
            Hostile::Device => format!("file: more than {scene_cap} bytes: a scene file holds at most 1 MiB"),
            Hostile::Oversized(cap) => format!("file: more than {cap} bytes ({} bytes): a scene file holds at most 1 MiB", cap + 1),
        };
        let s = scene.display().to_string();
        let deform = vec!["deform".into(), s.clone(), "--root".into(), r.clone(), "--load".into(), "indent_center".into(), "--out".into(), root.join("d").display().to_string()];
        cases.push(("check".into(), vec!["check".into(), s.clone()], scene.clone(), what, format!("{s}: {why}")));
        cases.push(("deform".into(), deform, scene.clone(), what, format!("{s}: {why}")));
    }
    // compare and trend: a report's results.json.
    let results = b.join("results.json");
    let saved = std::fs::read(&results).unwrap();
    for what in kinds.into_iter().chain([Hostile::Oversized(MAX_REPORT_FILE_BYTES)]) {
        let why = match what {
            Hostile::Fifo => "not a regular file (a FIFO)".to_owned(),
            Hostile::Device => "not a regular file (a character device)".to_owned(),
            Hostile::Oversized(cap) => too_large(cap),
        };
        let compare = vec!["compare".into(), a.display().to_string(), b.display().to_string()];
        let trend = vec!["trend".into(), reports.display().to_string(), "--out".into(), root.join("t").display().to_string()];
        cases.push(("compare".into(), compare, results.clone(), what, format!("{}: {why}", results.display())));
        cases.push(("trend".into(), trend, results.clone(), what, format!("{}: {why}", results.display())));
    }
    let mut failures = Vec::new();
    for (command, args, path, what, expect) in &cases {
        plant(path, *what);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let start = Instant::now();
        let out = skelbench_bounded(&args, &root);
        let err = text(&out.stderr);
        if out.status.code() != Some(2) || err.lines().count() != 1 || !err.contains(expect.as_str()) || err.contains("panicked") {
            failures.push(format!("{command} on {what:?}: exit {:?}, stderr {err:?}, expected one line with {expect:?}", out.status.code()));
        }
        assert!(start.elapsed() < Duration::from_secs(20), "{command} on {what:?} took {:?}", start.elapsed());
        let _ = std::fs::remove_file(path);
    }
    assert!(failures.is_empty(), "{} of {} refusals wrong:\n{}", failures.len(), cases.len(), failures.join("\n"));
    // The same commands read the real files (the test's inputs are sound).
    std::fs::write(&results, saved).unwrap();
    let o = skelbench(&["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--timing-band", "1000"], &root);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn every_numeric_flag_is_validated_in_one_line() {
    let root = box_root("flags", &[]);
    let r = root.to_str().unwrap();
    let out_dir = root.join("reports/r");
    let o = out_dir.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["run", "--root", r, "--out", o, "--fail-above", "nan"], "--fail-above NaN: must be a positive finite fraction"),
        (vec!["run", "--root", r, "--out", o, "--fail-above=-1"], "--fail-above -1: must be a positive finite fraction"),
        (vec!["run", "--root", r, "--out", o, "--fail-above", "inf"], "--fail-above inf: must be a positive finite fraction"),
        (vec!["run", "--root", r, "--out", o, "--target", "nan"], "--target nan: target field=NaN: must be a positive finite fraction"),
        (vec!["run", "--root", r, "--out", o, "--target", "force=-1"], "--target force=-1: target force=-1: must be a positive finite fraction"),
        (vec!["run", "--root", r, "--out", o, "--target", "force=abc"], "--target force=abc: \"abc\" is not a number"),
        (vec!["run", "--root", r, "--out", o, "--warmup", "100001"], "--warmup 100001: at most 100000 warm-up updates"),
        (vec!["run", "--root", r, "--out", o, "--updates", "1000000000"], "--updates 1000000000: the latency trajectory takes 1000 to 1000000 updates"),
        (vec!["run", "--root", r, "--out", o, "--hold", "0"], "--hold 0: the contact point moves every 1 to 6000 (--updates) updates"),
        (vec!["run", "--root", r, "--out", o, "--rounds", "0"], "--rounds 0: 1 to 100 timing rounds"),
        (vec!["run", "--root", r, "--out", o, "--jobs", "0"], "--jobs 0: at least one thread"),
        (vec!["run", "--root", r, "--out", o, "--abs-tol", "nan"], "tolerances must be finite and non-negative"),
        (vec!["sweep", "--root", r, "--out", o, "--fail-above", "nan"], "--fail-above NaN: must be a positive finite fraction"),
        (vec!["sweep", "--root", r, "--out", o, "--updates", "999"], "--updates 999: the latency trajectory takes 1000 to 1000000 updates"),
        (vec!["compare", o, o, "--rel-tol=-1"], "tolerances must be finite and non-negative"),
        (vec!["compare", o, o, "--timing-band", "0.5"], "--timing-band 0.5: the factor must be a number >= 1"),
        (vec!["compare", o, o, "--timing-band", "median_s=nan"], "--timing-band median_s=nan: the factor must be a number >= 1"),
    ];
    for (args, expect) in cases {
        let start = Instant::now();
        let out = skelbench(&args, &root);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out.stderr));
        let err = one_line(&out);
        assert!(err.contains(expect), "{args:?}: {err} lacks {expect}");
        assert!(start.elapsed() < Duration::from_secs(20), "{args:?} took {:?}", start.elapsed());
        assert!(!out_dir.exists(), "{args:?} wrote {}", out_dir.display());
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_run_without_any_usable_reference_writes_no_report() {
    let root = box_root("stale", &[]);
    let scene = root.join("meshes/scenes/box.toml");
    let t = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, t.replacen("poisson = 0.47", "poisson = 0.4", 1)).unwrap();
    let out_dir = root.join("reports/r");
    let out = fast_run(&root, &out_dir, &[]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("no load case has a usable reference: nothing to measure, no report written"), "{}", text(&out.stderr));
    assert!(!root.join("reports").exists() || entries_starting(&root.join("reports"), "").is_empty());
    for f in ["force_center", "force_edge", "indent_center", "indent_edge"] {
        std::fs::remove_file(root.join(format!("meshes/box/reference/{f}.json"))).unwrap();
    }
    std::fs::write(&scene, t).unwrap();
    let out = fast_run(&root, &out_dir, &[]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("no report written"));
    assert!(!out_dir.exists());
    let _ = std::fs::remove_dir_all(&root);
}
