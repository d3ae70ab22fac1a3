//! The same run twice gives bit-identical method outputs (issue 6, item 6): two `skelbench run`
//! processes on the default suite's `box` scene, with one configuration of every method family
//! (the frame-skeleton, the calibrated frame-skeleton, the Green's functions, the mass-spring
//! network, the subtraction peer and the zero baseline), write byte-identical per-vertex displacement files
//! (`vertices/**.json`, shortest round-trip decimals, so equal bytes are equal bits) and
//! byte-identical accuracy tables (`metrics.csv`, `anchors.csv`, `calibration.csv`).
//!
//! Separate processes matter: the standard library's hash maps are seeded per process, so an
//! output that depends on a hash map's iteration order (as the mass-spring assembly did before it
//! used an ordered map) differs between processes, not necessarily within one.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::repo;

/// One configuration of every family of the suite's registry (`skelbench run --method`).
const METHODS: [&str; 6] = [
    "frame/corrected",
    "frame-cal/corrected",
    "green/p1-h10mm",
    "mass-spring/h10mm-cg50",
    "subtract/p2-h10mm-g5mm",
    "zero/field",
];

/// The report files whose every byte is a function of the scene, the reference and the code.
const TABLES: [&str; 3] = ["metrics.csv", "anchors.csv", "calibration.csv"];


fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    common::tree(dir, common::Unreadable::Panic)
}

fn run(out: &Path) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_skelbench"));
    cmd.arg("run").arg("--root").arg(repo()).args(["--scene", "box"]);
    for m in METHODS {
        cmd.args(["--method", m]);
    }
    // the latency trajectory is not compared: keep it at its minimum (1000 updates at one
    // contact point, so that no update rebuilds)
    cmd.args(["--updates", "1000", "--warmup", "0", "--hold", "1000", "--no-charts", "--vertices", "--quiet", "--out"]).arg(out);
    let o = cmd.output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The first line at which two texts differ, for the failure message.
fn first_difference(a: &[u8], b: &[u8]) -> String {
    let (a, b) = (String::from_utf8_lossy(a), String::from_utf8_lossy(b));
    match a.lines().zip(b.lines()).enumerate().find(|(_, (x, y))| x != y) {
        Some((i, (x, y))) => format!("line {}:\n  first:  {}\n  second: {}", i + 1, shorten(x), shorten(y)),
        None => format!("{} lines against {}", a.lines().count(), b.lines().count()),
    }
}

fn shorten(s: &str) -> String {
    if s.len() <= 300 { s.to_owned() } else { format!("{}...", &s[..s.floor_char_boundary(300)]) }
}

#[test]
fn two_runs_write_bit_identical_outputs_for_every_method_family() {
    let base = std::env::temp_dir().join(format!("skelbench-determinism-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (a, b) = (base.join("a"), base.join("b"));
    run(&a);
    run(&b);

    let (va, vb) = (tree(&a.join("vertices")), tree(&b.join("vertices")));
    let names = |t: &[(PathBuf, Vec<u8>)]| t.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&va), names(&vb), "the two runs wrote different vertex files");
    // every family wrote its displacements, one file per load case (`FAMILY-CONFIG.json`)
    let written: BTreeSet<String> = va.iter().map(|(p, _)| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    for m in METHODS {
        assert!(written.contains(&format!("{}.json", m.replace('/', "-"))), "no vertex file of {m}: {written:?}");
    }
    let mut differ = Vec::new();
    for ((name, x), (_, y)) in va.iter().zip(&vb) {
        if x != y {
            differ.push(format!("vertices/{}: {}", name.display(), first_difference(x, y)));
        }
    }
    for t in TABLES {
        let (x, y) = (std::fs::read(a.join(t)).unwrap(), std::fs::read(b.join(t)).unwrap());
        assert!(x.iter().filter(|&&c| c == b'\n').count() > 1, "{t} has no rows");
        if x != y {
            differ.push(format!("{t}: {}", first_difference(&x, &y)));
        }
    }
    assert!(differ.is_empty(), "{} outputs differ between two runs:\n{}", differ.len(), differ.join("\n"));
    let _ = std::fs::remove_dir_all(&base);
}
