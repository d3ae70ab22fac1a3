//! `skelbench tables REPORT`: the LaTeX tables of an existing report written again from its
//! `results.json`, without measuring anything ([`skelbench_report::tex`]): the same files as
//! `run` writes, or the tables and columns chosen.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use skelbench_report::contents::Contents;
use skelbench_report::error::ReportError;
use skelbench_report::report::{method_table_groups, ReportFile, REPORT_FORMAT, REPORT_VERSION};
use skelbench_report::tex::{self, Choice, Variant};

use crate::outcome::Outcome;

/// The largest `results.json` read (bytes): the committed report of the default suite is a
/// few megabytes.
const MAX_RESULTS_BYTES: u64 = 1 << 30;

#[derive(Debug, Args)]
pub struct TablesArgs {
    /// A report folder of `skelbench run` (report format version 2): its results.json is read.
    #[arg(value_name = "REPORT")]
    report: PathBuf,
    /// Folder of the .tex files. Default: REPORT/tables (the files `run` writes).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write only this table (verdict, headline, no_model, calibration, latency, failures,
    /// steps, or a method table's id such as budget); repeatable. Default: every table.
    #[arg(long = "table", value_name = "NAME")]
    tables: Vec<String>,
    /// The columns of table NAME, in this order, by their names (a head without its unit, in
    /// lower case, `_` between words: rel_l2_mean, p99_9_update); repeatable, one per table.
    #[arg(long = "columns", value_name = "NAME=COL1,COL2,...")]
    columns: Vec<String>,
    /// Write the landscape variants (DIR/landscape/NAME.tex, for pdflscape's `landscape`
    /// environment, 550 pt wide) instead of the portrait ones (DIR/NAME.tex, 345 pt).
    #[arg(long)]
    landscape: bool,
}

/// `NAME=COL1,COL2,...` as the table's name and its columns.
fn parse_columns(spec: &str) -> Result<(String, Vec<String>)> {
    let Some((name, cols)) = spec.split_once('=') else {
        bail!("--columns {spec}: expected NAME=COL1,COL2,... (a table's name, then its columns)");
    };
    let cols: Vec<String> = cols.split(',').map(|c| c.trim().to_owned()).filter(|c| !c.is_empty()).collect();
    if name.trim().is_empty() || cols.is_empty() {
        bail!("--columns {spec}: expected NAME=COL1,COL2,... (a table's name, then one column or more)");
    }
    Ok((name.trim().to_owned(), cols))
}

pub fn tables(args: TablesArgs) -> Result<Outcome> {
    let path = args.report.join("results.json");
    let meta = std::fs::metadata(&path).with_context(|| format!("{}: not a report folder (no readable results.json)", args.report.display()))?;
    if meta.len() > MAX_RESULTS_BYTES {
        bail!("{}: {} bytes, more than the {MAX_RESULTS_BYTES} a results.json is read up to", path.display(), meta.len());
    }
    let bytes = std::fs::read(&path).with_context(|| format!("{}: unreadable", path.display()))?;
    let file: ReportFile<'static> = serde_json::from_slice(&bytes).map_err(|e| anyhow::anyhow!("{}: not a {REPORT_FORMAT} results.json ({e})", path.display()))?;
    if file.format != REPORT_FORMAT || file.version != REPORT_VERSION {
        bail!("{}: format {} version {}, this skelbench writes tables of {REPORT_FORMAT} version {REPORT_VERSION}", path.display(), file.format, file.version);
    }
    let choice = Choice { tables: args.tables.clone(), columns: args.columns.iter().map(|c| parse_columns(c)).collect::<Result<_>>()? };
    let result = file.result.into_owned();
    let groups = method_table_groups(&result);
    let contents = Contents::of(&result, &file.run, &file.problems, &groups, Vec::new());
    let variant = if args.landscape { Variant::Landscape } else { Variant::Portrait };
    let rendered = tex::render(&contents, &choice, variant)?;
    let out = args.out.clone().unwrap_or_else(|| args.report.join("tables"));
    // A file that cannot be written is an I/O error (exit 4), not bad input.
    let files = tex::write_rendered(&out, &rendered).map_err(|e| match e {
        ReportError::Write(w) => anyhow::Error::new(w),
        other => anyhow::Error::new(other),
    })?;
    for (f, r) in files.iter().zip(&rendered) {
        println!("wrote {} ({:.0} pt wide, estimated)", f.display(), r.width_pt);
        if r.width_pt > variant.width_pt() {
            eprintln!(
                "warning: {} is about {:.0} pt wide, wider than the {:.0} pt of the page: choose fewer columns with --columns, or write the landscape variant with --landscape",
                f.display(),
                r.width_pt,
                variant.width_pt()
            );
        }
    }
    Ok(Outcome::Ok)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_columns_option_names_a_table_and_its_columns() {
        assert_eq!(parse_columns("headline=scene,method, rel_l2_mean").unwrap(), ("headline".into(), vec!["scene".into(), "method".into(), "rel_l2_mean".into()]));
        for bad in ["headline", "headline=", "=scene", "headline=,"] {
            let e = parse_columns(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--columns {bad}:")) && !e.contains('\n'), "{e}");
        }
    }
}
