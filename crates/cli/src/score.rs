//! `skelbench score`: the metrics of displacements (and forces) computed by any tool, read from
//! a `skelbench-displacements` file (version 2, `reports/README.md`, "Scoring your own
//! displacements"), through the same scoring code as the run ([`skelbench_suite::score`]).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use skelbench_report::csv_files::{self, MetricsRow};
use skelbench_report::report;
use skelbench_suite::result::Role;
use skelbench_suite::score::Scorer;
use skelbench_suite::suite::{self, MethodResult, Summary};
use skelbench_suite::vertices::Displacements;

use crate::check::severity_of_reference;
use crate::deform::open_case;
use crate::outcome::Outcome;

/// The failure threshold of the run's default settings: a step whose relative L2 field error
/// exceeds it is recorded as failed ([`suite::Settings::fail_above`]).
fn fail_above() -> f64 {
    suite::Settings::default().fail_above
}

#[derive(Debug, Args)]
pub struct ScoreArgs {
    /// The scene: a scene file, or the name of one in ROOT/meshes/scenes.
    #[arg(value_name = "SCENE")]
    scene: String,
    /// The load case the displacements answer.
    #[arg(long, value_name = "NAME")]
    load: String,
    /// The displacement file (format skelbench-displacements, version 2).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Also write the per-step and summary metrics as JSON.
    #[arg(long, value_name = "OUT", conflicts_with = "csv")]
    json: Option<PathBuf>,
    /// Also write the per-step metrics as CSV, in the columns of a report's metrics.csv.
    #[arg(long, value_name = "OUT")]
    csv: Option<PathBuf>,
    /// Repository root (default: found upwards from the current folder).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
}

pub fn score(args: ScoreArgs) -> Result<Outcome> {
    let (input, load, li) = match open_case(&args.scene, args.root.clone(), &args.load)? {
        Ok(case) => case,
        Err(outcome) => return Ok(outcome),
    };
    let scene = &input.scene;
    let mesh = input.mesh.as_ref().expect("open_case checks the render mesh");
    let reference = match &input.references[li] {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            return Ok(severity_of_reference(e));
        }
    };
    let d = Displacements::read(&args.file)?.answers(&args.file, scene, &load, &mesh.sha256, mesh.vertices.len())?;
    let cases = [(&load, reference)];
    let scorer = Scorer::new(scene, mesh, &cases, fail_above());
    let scored = scorer.score_load(&load, reference, &d.method, Role::None, d.answers);
    let (family, config) = d.method.split_once('/').map_or((d.method.clone(), String::new()), |(a, b)| (a.to_owned(), b.to_owned()));
    let mut mr = MethodResult {
        label: d.method.clone(),
        family,
        config,
        build: None,
        loads: vec![scored.result],
        force_curves: Vec::new(),
        timing: None,
        failures: scored.failures,
        summary: Summary::default(),
        outside: None,
    };
    mr.summary = suite::summarize(&mr, &cases, &scorer.no_model);
    print_table(&scene.name, &mr);
    if let Some(out) = &args.csv {
        // The rows of the run's metrics.csv, through the same typed row.
        let rows: Vec<MetricsRow> = mr.loads[0]
            .steps
            .iter()
            .map(|st| MetricsRow::of(&scene.name, &mr.label, &mr.loads[0], st, report::resolution_at(&scorer.resolution, &load.name, st.step)))
            .collect();
        let bytes = csv_files::to_csv(&rows).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
        skelbench_scene::files::write_atomic(out, &bytes)?;
        println!("wrote {}", out.display());
    }
    if let Some(out) = &args.json {
        let json = serde_json::json!({
            "format": "skelbench-score",
            "version": 1,
            "scene": scene.name,
            "render_mesh_sha256": mesh.sha256,
            "reference_sha256": reference.sha256,
            "file": args.file.display().to_string(),
            "method": mr.label,
            "load": mr.loads[0],
            "summary": mr.summary,
            "no_model": scorer.no_model,
            "failures": mr.failures,
        });
        skelbench_scene::files::write_atomic(out, &serde_json::to_vec_pretty(&json)?)?;
        println!("wrote {}", out.display());
    }
    Ok(Outcome::Ok)
}

/// `x` as `{:e}`, empty for none (as in the report's CSV files).
fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x:e}"))
}

/// Prints one line per step and the means over the steps.
fn print_table(scene: &str, mr: &MethodResult) {
    let lr = &mr.loads[0];
    println!("{scene} {} {}: {} of {} steps scored", lr.load, mr.label, mr.summary.steps_evaluated, mr.summary.steps_total);
    println!("step  depth_m     rel_l2      dent_rel_l2 far_rel_l2  max_error   contact     anchor      force_err   stiff_err   failure");
    let c = |x: Option<f64>| if x.is_some() { format!("{:<11}", format!("{:.4e}", x.unwrap_or(0.0))) } else { format!("{:<11}", "-") };
    for st in &lr.steps {
        let f = st.field;
        println!(
            "{:<5} {} {} {} {} {} {} {} {} {} {}",
            st.step,
            c(st.depth),
            c(f.map(|v| v.rel_l2)),
            c(f.map(|v| v.dent_rel_l2)),
            c(f.map(|v| v.far_rel_l2)),
            c(f.map(|v| v.max)),
            c(f.and_then(|v| v.contact)),
            c(st.anchor_error),
            c(st.force_error),
            c(st.stiffness_error),
            st.failure.as_deref().unwrap_or("-"),
        );
    }
    let s = &mr.summary;
    println!(
        "mean: rel_l2 {}, dent_rel_l2 {}, far_rel_l2 {}, force_error {}, stiffness_error {}; no better than no motion on: {}",
        num(s.rel_l2_mean),
        num(s.dent_rel_l2_mean),
        num(s.far_rel_l2_mean),
        num(s.force_error_mean),
        num(s.stiffness_error_mean),
        if s.uninformative.is_empty() { "-".to_string() } else { s.uninformative.join(", ") }
    );
}
