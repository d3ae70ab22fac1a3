//! A run timed beside a CPU hog of the test's own says so: the terminal prints the busy-machine
//! warning, `results.json` records the other processes' share of the CPU time above the 10 %
//! threshold with `busy: true`, and the page shows the warning and marks the 1 kHz judgements.

use std::process::Command;

use serde_json::Value;

mod common;
use common::{beside_a_hog, repo};

#[test]
fn a_run_beside_a_cpu_hog_warns_of_a_busy_machine_on_the_terminal_the_page_and_in_the_results() {
    if !std::path::Path::new("/proc/stat").exists() {
        eprintln!("SKIPPED: no /proc/stat here, so the machine's load cannot be read");
        return;
    }
    let out = std::env::temp_dir().join(format!("skelbench-busy-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let root = repo();
    let o = beside_a_hog(|| {
        Command::new(env!("CARGO_BIN_EXE_skelbench"))
            .args(["run", "--root", root.to_str().unwrap(), "--scene", "box", "--method", "zero", "--method", "halfspace/hertz"])
            .args(["--updates", "3000", "--rounds", "6", "--warmup", "10", "--no-charts", "--quiet", "--out", out.to_str().unwrap()])
            .current_dir(&root)
            .output()
            .unwrap()
    });
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let results: Value = serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let load = &results["load"];
    let share = load["other_share"].as_f64().expect("the other processes' share is recorded");
    println!("other processes' share of the CPU time beside the hog: {share:.3} (threshold 0.10)");
    assert!(share > 0.10, "{load}");
    assert_eq!(load["busy"], Value::Bool(true), "{load}");
    assert!(stderr.contains("warning: timings taken on a busy machine"), "{stderr}");
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(page.contains("timings taken on a busy machine"), "the page has no busy-machine warning");
    assert!(page.contains("(busy machine)"), "the page's 1 kHz judgements are not marked");
    let _ = std::fs::remove_dir_all(&out);
}
