//! `skelbench compare` on a run timed beside a CPU hog: the suite runs twice on a small case
//! (one scene, three cheap configurations, 1,000 updates in 6 rounds), the second time while
//! this test spins as many threads as the machine has cores; the second run records that it
//! was timed on a busy machine (`results.json` `load.busy`), and `compare` judges no wall time
//! of it: no timing regression, exit status 0, one line saying why.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

mod common;
use common::{beside_a_hog, repo};

fn skelbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skelbench")).args(args).current_dir(repo()).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skelbench-compare-busy-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn small_run(out: &Path) -> Output {
    let root = repo();
    let mut args = vec!["run", "--root", root.to_str().unwrap(), "--scene", "box"];
    args.extend(["--method", "zero", "--method", "frame/stiffness", "--method", "halfspace/hertz"]);
    args.extend(["--updates", "1000", "--rounds", "6", "--warmup", "10", "--no-charts", "--no-vertices", "--quiet"]);
    args.extend(["--out", out.to_str().unwrap()]);
    skelbench(&args)
}

fn read_json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

#[test]
fn a_run_timed_beside_a_cpu_hog_is_no_timing_regression() {
    let (a, b) = (scratch("quiet"), scratch("busy"));
    let o = small_run(&a);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let o = beside_a_hog(|| small_run(&b));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));

    // compare reads results.json's load record, else run.json's
    let (results, run) = (read_json(&b.join("results.json")), read_json(&b.join("run.json")));
    assert!(
        results["load"]["busy"].as_bool() == Some(true) || run["load"]["busy"].as_bool() == Some(true),
        "the run beside the hog does not record a busy machine (results.json load: {}, run.json load: {}): the suite engine must fill SuiteResult.load (crates/suite/src/load.rs)",
        results["load"],
        run["load"]
    );

    let o = skelbench(&["compare", a.to_str().unwrap(), b.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{stdout}{}", text(&o.stderr));
    let c = read_json(&b.join("compare.json"));
    let timing_regressions: Vec<&Value> = c["changes"].as_array().unwrap().iter().filter(|x| x["kind"] == "timing" && x["verdict"] == "regression").collect();
    assert!(timing_regressions.is_empty(), "{timing_regressions:?}\n{stdout}");
    assert!(stdout.contains("0 regressions") && stdout.contains("no regression"), "{stdout}");
    // (the first run names NEW alone unless the machine was busy with someone else's work then too)
    let line = stdout.lines().find(|l| l.starts_with("timings not compared: ")).unwrap_or_else(|| panic!("no busy line:\n{stdout}"));
    assert!(
        line.starts_with("timings not compared: NEW was timed on a busy machine (other processes ") || line.starts_with("timings not compared: OLD and NEW were timed on busy machines"),
        "{line}"
    );
    assert!(line.ends_with("of CPU time > 10 %); comparing counted operations and bytes only"), "{line}");
    // every wall time of the three configurations was left out, the counted work compared
    assert!(c["not_judged"]["busy"].as_u64().unwrap() >= 3 * 4, "{}", c["not_judged"]);
    assert_eq!(c["unchanged"]["timing"].as_u64(), Some(0), "{}", c["unchanged"]);
    assert!(c["unchanged"]["accuracy"].as_u64().unwrap() > 0, "{}", c["unchanged"]);
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}
