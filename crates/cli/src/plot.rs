//! `skelbench plot REPORT`: the figures for a paper of a report folder, drawn again from the
//! CSV of each chart's plotted data at a print size, for a subset of methods, families and
//! scenes (`skelbench_report::plot`). Nothing is measured. An unknown method, family, scene
//! or preset, a folder that is not a report, or a style file that does not parse is bad input
//! (exit 2, one line naming it); a figure that cannot be written is exit 4.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use skelbench_report::plot::{plot_report, PlotError, PlotOptions};
use skelbench_report::plot_draw::Preset;

use crate::outcome::Outcome;

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A report folder written by `skelbench run` (results.json, charts/*.csv).
    #[arg(value_name = "REPORT")]
    report: PathBuf,
    /// Draw only this method configuration (FAMILY/CONFIG, as in the report; repeatable),
    /// each singled out in colour and labelled. Default: every configuration, the subject
    /// frame/corrected, each family's best and every outside entry in colour and labelled, the
    /// rest light grey.
    #[arg(long = "method", value_name = "LABEL")]
    methods: Vec<String>,
    /// Draw every configuration of this family (repeatable; with --method, both).
    #[arg(long = "family", value_name = "NAME")]
    families: Vec<String>,
    /// Draw only this scene's charts (repeatable); the pooled charts and the data profiles,
    /// which pool every scene, are then left out.
    #[arg(long = "scene", value_name = "NAME")]
    scenes: Vec<String>,
    /// Print size: column (3.5 in = 252 pt wide, 8 pt text), text (7 in = 504 pt, 8.5 pt
    /// text) or slide (10 in = 720 pt, 14 pt text); the smallest text is 7 pt at column and
    /// text, 13 pt at slide.
    #[arg(long, default_value = "text", value_name = "PRESET")]
    preset: String,
    /// A chart_style.toml (colour and marker per family and configuration, guide lines) in
    /// place of the one compiled in (crates/report/chart_style.toml).
    #[arg(long, value_name = "PATH")]
    style: Option<PathBuf>,
    /// Every configuration in colour, with a legend under each figure.
    #[arg(long)]
    all: bool,
    /// Folder of the figures (STEM.pdf, STEM.svg, STEM.csv of the drawn data). Default:
    /// REPORT/figures.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Also write STEM.png (4 pixels per point, 288 dpi).
    #[arg(long)]
    png: bool,
}

pub fn plot(args: PlotArgs) -> Result<Outcome> {
    let Some(preset) = Preset::named(&args.preset) else {
        bail!("--preset {}: unknown (one of {})", args.preset, Preset::names().join(", "));
    };
    let opts = PlotOptions { methods: args.methods, families: args.families, scenes: args.scenes, preset, style: args.style, all: args.all, png: args.png };
    let (out, written) = match plot_report(&args.report, args.out.as_deref(), &opts) {
        Ok(w) => w,
        Err(PlotError::Write(w)) => return Err(w.into()),
        Err(e) => bail!("{e}"),
    };
    for w in &written {
        if w.note.is_empty() {
            println!("{}", w.stem);
        } else {
            println!("{}: {}", w.stem, w.note);
        }
    }
    println!("{} figures at {} ({:.0} pt wide): {}", written.len(), preset.name, preset.width, out.display());
    Ok(Outcome::Ok)
}
