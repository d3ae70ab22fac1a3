//! The report writer of skelbench, sole owner of the plotting and image dependencies: what a
//! run ([`skelbench_suite::suite::run`]) or a sweep measured, written as a report folder.
//!
//! - [`report::write`]: the report folder of `skelbench run` (JSON, CSV, Markdown, LaTeX,
//!   charts, the page, run information); its files and columns: `reports/README.md`. By
//!   concern: [`csv_files`] (one typed row per CSV file, written and read through it),
//!   [`contents`] (what the pages show, in order), [`page`] (`index.html`), [`markdown`]
//!   (`summary.md`), [`report_charts`] (the charts of a run), [`table`] (a table of the pages).
//! - [`sweep_page::write`]: the sweep report of `skelbench sweep`.
//! - [`charts`], [`chart_axes`], [`chart_data`], [`chart_style`], [`sweep_charts`]: every chart in
//!   one style (`chart_style.toml`), as PNG, vector PDF and the CSV of the plotted data.
//! - [`plot`], [`plot_figures`], [`plot_draw`]: the figures for a paper (`skelbench plot REPORT`
//!   and a run's `figures/`): a report's charts drawn again from their CSV files at a print size.
//! - [`profile`]: the data profiles per use (after Moré and Wild 2009), their definition and
//!   chart.
//! - [`html`], [`tex`], [`units`]: the pages, tables as LaTeX, one unit per column.
//! - [`vtu`]: meshes and per-vertex fields as VTK XML (`.vtu`, `.pvd`) for ParaView and meshio.
//! - [`run_info`]: `run.json`, the machine and tree a run was made on (written and read here).
//! - [`folder`]: report folders written atomically under a lock, with a completion marker.

pub mod chart_axes;
pub mod error;
pub mod chart_data;
pub mod chart_style;
pub mod charts;
pub mod columns;
pub mod contents;
pub mod csv_files;
pub mod folder;
pub mod html;
pub mod markdown;
pub mod page;
pub mod plot;
pub mod plot_draw;
pub mod plot_figures;
pub mod profile;
pub mod report;
pub mod report_charts;
pub mod run_info;
pub mod sweep_charts;
pub mod sweep_page;
pub mod table;
pub mod tex;
#[cfg(test)]
mod testing;
pub mod units;
pub mod verdict_words;
pub mod vtu;
