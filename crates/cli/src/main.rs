//! `skelbench`: check scene files and their references, run the benchmark and write its
//! report, inspect one run, and compute references.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod check;
mod compare;
mod deform;
mod merge;
mod export;
mod out;
mod outcome;
mod plot;
mod progress;
mod reference;
mod root;
mod run;
mod score;
mod sweep;
mod table;
mod tables;
mod trend;


/// Counts heap bytes so that the report can give the memory a method keeps after its build.
#[global_allocator]
static ALLOCATOR: skelbench_suite::CountingAllocator = skelbench_suite::CountingAllocator;

const EXIT_CODES: &str = "\
Exit codes:
  0  everything checked is valid (and, for `run`, every reference is present and fresh; a
     method that fails on a scene is a result in the report, not an error)
  1  a render mesh or reference is missing or stale; the message names the command that
     regenerates it: python -m fem_reference run meshes/scenes/NAME.toml
     (`reference`: the Python pipeline or the set-up of its environment failed)
  2  bad input: an invalid scene file, render mesh or reference (or one that records another
     case than the one it is read for), or a bad command line (`compare`, `trend`: a folder
     that is not a complete report; `run`, `sweep`: an --out in use by another run, or
     holding files skelbench did not write, without --force; `run`, `compare`: an --out
     that is a symbolic link or is or lies under a file; `run`: an --out holding files
     tracked by git, or whose name leaves no room for .NAME.partial-PID)
  3  `compare`, `run --baseline`: a regression (an accuracy metric worse beyond the
     tolerance, a timing metric slower beyond the measured noise band, a value or row lost)
  4  I/O error: skelbench could not write one of its own files (disk full, permissions); the
     message names the file and the system's reason; no report folder is left half-written";

/// Accuracy and cost of real-time deformation models of holed soft solids, measured against a
/// finite-element reference.
#[derive(Debug, Parser)]
#[command(name = "skelbench", version, about, after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Validate scene files; also verify each scene's render mesh and references where they
    /// exist (for meshes/scenes/NAME.toml: meshes/NAME/render_mesh.json and
    /// meshes/NAME/reference/LOAD.json). Prints `ok NAME (N holes, M loads)` per valid file and
    /// each error as one line on stderr. With --resolved: write one validated scene, defaults
    /// filled in, as JSON on stdout.
    #[command(after_help = EXIT_CODES)]
    Check(check::CheckArgs),
    /// Run the benchmark: check the references of the suite (printing, per scene and load case:
    /// steps, render vertices, peak displacement (mm), force of the last step (N), estimated
    /// reference error (% of the peak), status), then, for every scene, load case and method
    /// configuration, measure the errors against the reference, the precompute cost and the
    /// per-update latency over a scripted probe trajectory, and write the report folder
    /// (results.json, CSV tables, summary.md, charts/, index.html, run.json). It ends by printing
    /// the verdict in words (a sentence per use), a short table of each family's best
    /// configuration, the method accuracy failures (expected) apart from any tool errors, and
    /// the report's path.
    #[command(after_help = EXIT_CODES)]
    Run(run::RunArgs),
    /// Write the per-vertex displacements of one method on one load case as JSON (format
    /// skelbench-displacements, version 2, which `score` reads) and as binary VTU, one file per
    /// step with a .pvd collection of the steps (timestep = step index), for ParaView; with
    /// the reference and the error where the reference exists.
    #[command(after_help = EXIT_CODES)]
    Deform(deform::DeformArgs),
    /// Score displacements (and forces) computed by any tool: read a skelbench-displacements
    /// file (version 2), a VTU or PVD, an NPY or a CSV file (m; forces from --forces, CSV
    /// step,fx,fy,fz in N), or with --all DIR every load case of the scene at once
    /// (reports/README.md, "Scoring your own displacements"), check it against the scene, its
    /// render mesh and the load case, and print every metric the run computes for a field,
    /// through the same code as the run (per step: field, anchor, force and stiffness errors,
    /// failures; the means over the steps).
    #[command(after_help = EXIT_CODES)]
    Score(score::ScoreArgs),
    /// Add outside entries (methods run by another tool: a folder with entry.toml, its answers
    /// in any format `score` reads, its cost as its authors declare it) to a report: each is
    /// scored against the references of the report's scenes as `run` and `score` score, marked
    /// (outside) in every table, and every verdict is recomputed with the entries among the
    /// candidates (an entry without a declared cost is not judged); a whole new report is written
    /// into --out, REPORT is not changed (reports/README.md, "Outside methods in a report").
    #[command(after_help = EXIT_CODES)]
    Merge(merge::MergeArgs),
    /// Write a scene's render mesh or one of its volume meshes as a binary VTU file (VTK XML
    /// unstructured grid, readable by ParaView, VTK and meshio), with each triangle's
    /// surface_id and the table of surface names.
    #[command(after_help = EXIT_CODES)]
    Export(export::ExportArgs),
    /// Compute the finite-element references of scenes with the Python pipeline
    /// (`python -m fem_reference run meshes/scenes/NAME.toml` inside .venv), creating .venv and
    /// installing fem_reference/requirements.txt and fem_reference first if .venv is missing.
    #[command(after_help = EXIT_CODES)]
    Reference(reference::ReferenceArgs),
    /// Compare two report folders (format version 2; another version is refused in one line):
    /// every accuracy metric (per scene, load case, step and method configuration: field,
    /// anchor, force and stiffness errors, failed updates) that moved beyond the tolerance,
    /// every timing metric (median and p99 update, precompute) beyond the noise band measured
    /// on reruns, rows missing or new.
    /// Prints the summary and writes compare.json and compare.md into the new report.
    #[command(after_help = EXIT_CODES)]
    Compare(compare::CompareArgs),
    /// Run the methods over parameter sweeps (sweeps/NAME/: contact point, depth, wall
    /// thickness, Poisson's ratio, hole spacing, render resolution) and write the sweep report:
    /// every method's error and failures at each point, as curves or as maps over the top
    /// face (sweeps.json, points.csv, failures.csv, summary.md, index.html, charts/).
    #[command(after_help = EXIT_CODES)]
    Sweep(sweep::SweepArgs),
    /// Write the trend page of a folder of reports (format version 2): per scene, the relative
    /// L2 field error, force error, stiffness error and p99.9 update of every method
    /// configuration across the reports, ordered by their start time (index.html and SVG/PNG
    /// charts); a report of another format version is skipped, naming it.
    #[command(after_help = EXIT_CODES)]
    Trend(trend::TrendArgs),
    /// Write the LaTeX tables of an existing report folder again from its results.json,
    /// without measuring: booktabs fragments that fit a 10 pt article's text width (345 pt),
    /// or landscape variants (550 pt) with --landscape; --table and --columns choose which
    /// tables and columns (an unknown name is bad input, listing the known ones).
    #[command(after_help = EXIT_CODES)]
    Tables(tables::TablesArgs),
    /// Draw a report's figures for a paper again from its charts' CSV files, without measuring
    /// anything: at a print size (--preset column | text | slide), for chosen methods, families
    /// and scenes, in the compiled-in style or a chart_style.toml (REPORT/figures/STEM.pdf,
    /// .svg, .csv of the drawn data; .png with --png).
    #[command(after_help = EXIT_CODES)]
    Plot(plot::PlotArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match cli.command {
        Command::Check(args) => Ok(check::run(args)),
        Command::Run(args) => run::run(args),
        Command::Deform(args) => deform::deform(args),
        Command::Score(args) => score::score(args),
        Command::Merge(args) => merge::merge(args),
        Command::Export(args) => export::export(args),
        Command::Reference(args) => reference::reference(args),
        Command::Compare(args) => compare::compare(args),
        Command::Trend(args) => trend::trend(args),
        Command::Sweep(args) => sweep::sweep(args),
        Command::Tables(args) => tables::tables(args),
        Command::Plot(args) => plot::plot(args),
    };
    match result {
        Ok(outcome) => outcome.exit_code(),
        Err(e) => {
            eprintln!("skelbench: {}", format!("{e:#}").replace('\n', " "));
            outcome::of_error(&e).exit_code()
        }
    }
}
