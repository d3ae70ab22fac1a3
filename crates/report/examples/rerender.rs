//! Writes the report of a `results.json` (or the sweep report of a `sweeps.json`) again:
//! `cargo run -p skelbench-report --example rerender -- RESULTS_JSON OUT_DIR`. The result, run
//! and input problems are read from the file and written by `report::write` (or
//! `sweep_page::write`, without the map sweeps' top faces) into `OUT_DIR`, charts and all, so
//! that two revisions of the writer can be compared byte for byte on the same result.

use serde::Deserialize;
use skelbench_report::run_info::RunInfo;
use skelbench_suite::suite::SuiteResult;

#[derive(Deserialize)]
struct File {
    run: RunInfo,
    problems: Vec<String>,
    #[serde(flatten)]
    result: SuiteResult,
}

#[derive(Deserialize)]
struct SweepFile {
    run: RunInfo,
    problems: Vec<String>,
    sweeps: Vec<skelbench_suite::sweep::SweepResult>,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, input, out] = args.as_slice() else {
        eprintln!("usage: rerender RESULTS_JSON OUT_DIR");
        std::process::exit(2);
    };
    let bytes = std::fs::read(input).expect("readable file");
    if input.ends_with("sweeps.json") {
        let file: SweepFile = serde_json::from_slice(&bytes).expect("a skelbench sweeps.json");
        let stems = skelbench_report::sweep_page::write(std::path::Path::new(out), &file.sweeps, &[], &file.run, &file.problems, true).expect("sweep report written");
        println!("{} charts", stems.len());
        return;
    }
    let file: File = serde_json::from_slice(&bytes).expect("a skelbench results.json");
    let stems = skelbench_report::report::write(std::path::Path::new(out), &file.result, &file.run, &file.problems, true).expect("report written");
    println!("{} charts", stems.len());
}
