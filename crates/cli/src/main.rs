//! `skelbench`: check scene files and their references, and run the benchmark.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod check;
mod outcome;
mod root;
mod run;
mod table;

use outcome::Outcome;

const EXIT_CODES: &str = "\
Exit codes:
  0  everything checked is valid (and, for `run`, every reference is present and fresh)
  1  a render mesh or reference is missing or stale; the message names the command that
     regenerates it: python -m fem_reference run meshes/scenes/NAME.toml
  2  bad input: an invalid scene file, render mesh or reference, or a bad command line";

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
    /// each error as one line on stderr.
    #[command(after_help = EXIT_CODES)]
    Check {
        /// Scene files (TOML, meshes/scenes/SCHEMA.md).
        #[arg(required = true, value_name = "SCENE.toml")]
        scenes: Vec<PathBuf>,
    },
    /// Check the committed references of the suite and print, per scene and load case: steps,
    /// render vertices, peak displacement (mm), force magnitude of the last step (N),
    /// estimated reference error (% of the peak displacement), status. Refuses missing and
    /// stale references, naming the command that regenerates them.
    #[command(after_help = EXIT_CODES)]
    Run {
        /// Repository root (default: the nearest folder upwards from the current one that holds
        /// meshes/scenes).
        #[arg(long, value_name = "DIR")]
        root: Option<PathBuf>,
        /// Folder of scene files (default: ROOT/meshes/scenes).
        #[arg(long, value_name = "DIR")]
        scenes: Option<PathBuf>,
        /// Only these scenes (by name; repeatable). Default: every scene in the folder.
        #[arg(long = "scene", value_name = "NAME")]
        scene: Vec<String>,
    },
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
        Command::Check { scenes } => Ok(check::check(&scenes)),
        Command::Run { root, scenes, scene } => run::run(root, scenes, &scene),
    };
    match result {
        Ok(outcome) => outcome.exit_code(),
        Err(e) => {
            eprintln!("skelbench: {}", format!("{e:#}").replace('\n', " "));
            Outcome::BadInput.exit_code()
        }
    }
}
