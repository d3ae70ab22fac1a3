//! `skelbench trend DIR_OF_REPORTS`: the trend page of the headline metrics across a folder of
//! past reports.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::outcome::Outcome;

#[derive(Debug, Args)]
pub struct TrendArgs {
    /// A folder whose sub-folders are report folders (`skelbench run --out DIR/NAME`).
    #[arg(value_name = "DIR_OF_REPORTS")]
    reports: PathBuf,
    /// Folder of the page (index.html, trend_SCENE.svg and .png). Default: DIR_OF_REPORTS/trend.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

pub fn trend(args: TrendArgs) -> Result<Outcome> {
    let out = args.out.clone().unwrap_or_else(|| args.reports.join("trend"));
    let page = skelbench_bench::trend::write(&args.reports, &out)?;
    println!(
        "trend of {} reports ({} scenes): {}",
        page.reports.len(),
        page.scenes.len(),
        page.index.display()
    );
    for d in &page.skipped {
        eprintln!("skipped (not a report folder): {}", d.display());
    }
    Ok(Outcome::Ok)
}
