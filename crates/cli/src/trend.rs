//! `skelbench trend DIR_OF_REPORTS`: the trend page of the headline metrics across a folder of
//! past reports (report format version 2). A sub-folder that is not a report, or is a report
//! of another format version, is skipped with its reason on standard error (one line each);
//! a folder with no report of this version in it is bad input (exit 2, one line).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::outcome::Outcome;

#[derive(Debug, Args)]
pub struct TrendArgs {
    /// A folder whose sub-folders are report folders (`skelbench run --out DIR/NAME`; report
    /// format version 2, others are skipped).
    #[arg(value_name = "DIR_OF_REPORTS")]
    reports: PathBuf,
    /// Folder of the page (index.html, trend_SCENE.svg and .png). Default: DIR_OF_REPORTS/trend.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

pub fn trend(args: TrendArgs) -> Result<Outcome> {
    let out = args.out.clone().unwrap_or_else(|| args.reports.join("trend"));
    let page = skelbench_regression::trend::write(&args.reports, &out).map_err(crate::compare::from_regression)?;
    println!(
        "trend of {} reports ({} scenes): {}",
        page.reports.len(),
        page.scenes.len(),
        page.index.display()
    );
    for s in &page.skipped {
        eprintln!("skipped {}: {}", s.dir.display(), s.reason);
    }
    Ok(Outcome::Ok)
}
