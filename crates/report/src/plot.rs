//! The figures for a paper of a report folder (`skelbench plot REPORT`, and `skelbench run`'s
//! `figures/`): every chart of the report drawn again from the CSV of its plotted data
//! (`REPORT/charts/STEM.csv`) at a print size ([`Preset`]), for a chosen subset of methods,
//! families and scenes, in the style table of the build or of a file. Nothing is measured: the
//! numbers are the report's.
//!
//! From `results.json` come the lists a choice is checked against (the methods, the families,
//! the scenes), which entries are outside entries ([`skelbench_suite::suite::MethodResult::outside`]),
//! each scene's field error per method (to choose an error map's panels), the uses' update
//! budgets and the load case of each error map; the error maps also need the scene's render
//! mesh (`meshes/NAME/render_mesh.json`, found from the scene path `results.json` records).
//!
//! Charts drawn: `pareto_*` ([`ParetoFigure`]), `force_SCENE` ([`ForceFigure`]),
//! `profile_USE` ([`ProfileFigure`]), `budget_SCENE` ([`BudgetFigure`]) and `map_SCENE`
//! ([`MapFigure`], one figure per load case mapped). Each is written as `STEM.pdf` (its page
//! the preset's width in pt), `STEM.svg` (its printed size declared in pt), `STEM.csv` (the
//! drawn data: what is singled out, what lies beyond an axis) and, asked for, `STEM.png`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::Point3;
use skelbench_scene::files::WriteError;
use skelbench_scene::layout::SceneFiles;
use skelbench_scene::render_mesh::RenderMesh;
use skelbench_suite::suite::{SceneResult, SuiteResult};

use crate::chart_data::ChartData;
use crate::chart_style::{self, Table};
use crate::plot_draw::Preset;
use crate::plot_figures::{render, BudgetFigure, FigureKind, ForceFigure, Look, MapFigure, PaperFigure, ParetoFigure, ProfileFigure};
use crate::report::{ReportFile, REPORT_FORMAT, REPORT_VERSION};

/// What `skelbench plot` draws, and how.
#[derive(Debug, Clone)]
pub struct PlotOptions {
    /// Methods (`FAMILY/CONFIG`) to draw; with `families`, the only ones drawn (all singled
    /// out). Empty with `families` empty: every method, the subject and each family's best
    /// singled out.
    pub methods: Vec<String>,
    /// Families whose every configuration is drawn.
    pub families: Vec<String>,
    /// Scenes whose charts are drawn; empty: every scene and the pooled charts and data
    /// profiles (which pool every scene, so a subset of scenes leaves them out).
    pub scenes: Vec<String>,
    /// The print size.
    pub preset: Preset,
    /// A `chart_style.toml` in place of the one compiled in.
    pub style: Option<PathBuf>,
    /// Every configuration in colour, with a legend.
    pub all: bool,
    /// Also write a PNG of each figure.
    pub png: bool,
}

impl PlotOptions {
    /// Every method at `preset`, the compiled-in style, no PNG.
    pub fn new(preset: Preset) -> PlotOptions {
        PlotOptions { methods: Vec::new(), families: Vec::new(), scenes: Vec::new(), preset, style: None, all: false, png: false }
    }
}

/// What can go wrong in `skelbench plot`.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Bad input: not a report, an unknown method, family or scene, a bad style file, a
    /// chart's CSV that is not what the report writes.
    #[error("{0}")]
    BadInput(String),
    /// A figure could not be written (`skelbench` exits 4).
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// One figure written: its stem and what it shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    /// `STEM` of `STEM.pdf`.
    pub stem: String,
    /// A note on it (the panels of an error map, what was left out).
    pub note: String,
}

/// Where a scene's render mesh comes from.
pub trait Meshes {
    /// The render mesh of `scene`, or why there is none.
    fn mesh(&self, scene: &SceneResult) -> Result<Arc<RenderMesh>, String>;
}

/// The meshes a run holds in memory ([`SceneResult::mesh`]).
pub struct InMemory;

impl Meshes for InMemory {
    fn mesh(&self, scene: &SceneResult) -> Result<Arc<RenderMesh>, String> {
        scene.mesh.clone().ok_or_else(|| "the run has no render mesh of it".into())
    }
}

/// The meshes read from their files: the scene path `results.json` records, taken from the
/// current folder, then from each folder above the report.
pub struct FromFiles {
    /// The report folder.
    pub report: PathBuf,
}

impl Meshes for FromFiles {
    fn mesh(&self, scene: &SceneResult) -> Result<Arc<RenderMesh>, String> {
        let rel = PathBuf::from(&scene.path);
        let mut candidates = vec![rel.clone()];
        if let Ok(abs) = std::path::absolute(&self.report) {
            candidates.extend(abs.ancestors().skip(1).map(|a| a.join(&rel)));
        }
        let Some(file) = candidates.iter().map(|c| SceneFiles::new(c, &scene.scene).render_mesh()).find(|p| p.is_file()) else {
            return Err(format!("no render mesh {} here or above the report", SceneFiles::new(&rel, &scene.scene).render_mesh().display()));
        };
        RenderMesh::read(&file).map(Arc::new).map_err(|e| e.to_string())
    }
}

/// The style table of `path` (a `chart_style.toml`), its errors naming the file.
pub fn read_style(path: &Path) -> Result<Table, PlotError> {
    let text = std::fs::read_to_string(path).map_err(|e| PlotError::BadInput(format!("--style {}: cannot read: {e}", path.display())))?;
    Table::parse(&text).map_err(|e| PlotError::BadInput(format!("--style {}: {}", path.display(), e.trim_start_matches("chart_style.toml: "))))
}

/// Reads `REPORT/results.json`.
pub fn read_report(report: &Path) -> Result<SuiteResult, PlotError> {
    let file = report.join("results.json");
    let bad = |what: String| PlotError::BadInput(format!("{}: {what}", file.display()));
    if !report.is_dir() {
        return Err(PlotError::BadInput(format!("{}: not a folder (expected a report folder written by skelbench run)", report.display())));
    }
    let bytes = std::fs::read(&file).map_err(|e| bad(format!("cannot read ({e}); expected a report folder written by skelbench run")))?;
    let head: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| bad(format!("not JSON: {e}")))?;
    if head.get("format").and_then(|f| f.as_str()) != Some(REPORT_FORMAT) {
        return Err(bad(format!("format is not {REPORT_FORMAT:?}")));
    }
    if head.get("version").and_then(|v| v.as_u64()) != Some(REPORT_VERSION as u64) {
        return Err(bad(format!("version {}: this build reads version {REPORT_VERSION}", head.get("version").map_or("missing".into(), |v| v.to_string()))));
    }
    let file: ReportFile<'static> = serde_json::from_value(head).map_err(|e| bad(e.to_string()))?;
    Ok(file.result.into_owned())
}

/// The family of a label `FAMILY/CONFIG`.
fn family(label: &str) -> &str {
    label.split('/').next().unwrap_or(label)
}

/// Every method of `result` (the run's, then the outside entries), in order.
pub fn known_methods(result: &SuiteResult) -> Vec<String> {
    let mut out = result.methods.clone();
    for m in result.scenes.iter().flat_map(|s| &s.methods) {
        if !out.contains(&m.label) {
            out.push(m.label.clone());
        }
    }
    out
}

fn check_known(flag: &str, asked: &[String], known: &[String], report: &Path) -> Result<(), PlotError> {
    for a in asked {
        if !known.contains(a) {
            return Err(PlotError::BadInput(format!("--{flag} {a}: not in the report {} (known: {})", report.display(), known.join(", "))));
        }
    }
    Ok(())
}

/// The scene a chart stem belongs to (`pareto_field_box` -> `box`), `None` for the pooled
/// charts and the data profiles.
fn scene_of<'a>(stem: &str, scenes: &'a [String]) -> Option<&'a String> {
    // The longest scene name the stem ends with (`two_round_holes`, not `round_holes`).
    scenes.iter().filter(|s| stem.ends_with(&format!("_{s}"))).max_by_key(|s| s.len())
}

fn pareto_titles(stem: &str, scene: Option<&String>) -> (String, &'static str) {
    let force = stem.starts_with("pareto_force");
    let flops = stem.contains("_flops_");
    let what = if force { "force error" } else { "field error" };
    let place = scene.map_or("all scenes".to_string(), |s| s.clone());
    (format!("{place}: {what}{}", if flops { " per counted flop" } else { "" }), if force { "force error (%)" } else { "relative L2 field error (%)" })
}

fn write_figure<F: PaperFigure>(fig: &F, look: &Look, out: &Path, stem: &str, png: bool) -> Result<(), PlotError> {
    render(fig, look, out, stem, png).map_err(|e| match e.downcast::<WriteError>() {
        Ok(w) => PlotError::Write(*w),
        Err(e) => PlotError::Write(WriteError::new(out.join(format!("{stem}.pdf")), e)),
    })
}

/// Draws the figures of the report `result` (whose charts' CSV files are in `charts`) into
/// `out`, with `opts`; `report` names the report in messages. Returns the figures written.
pub fn plot(result: &SuiteResult, report: &Path, charts: &Path, out: &Path, meshes: &dyn Meshes, opts: &PlotOptions) -> Result<Vec<Written>, PlotError> {
    let known = known_methods(result);
    let families: Vec<String> = known.iter().fold(Vec::new(), |mut v, m| {
        if !v.iter().any(|f: &String| f == family(m)) {
            v.push(family(m).to_string());
        }
        v
    });
    let scenes: Vec<String> = result.scenes.iter().map(|s| s.scene.clone()).collect();
    check_known("method", &opts.methods, &known, report)?;
    check_known("family", &opts.families, &families, report)?;
    check_known("scene", &opts.scenes, &scenes, report)?;
    let table_owned = opts.style.as_deref().map(read_style).transpose()?;
    let table = table_owned.as_ref().unwrap_or_else(|| chart_style::table());
    let chosen = (!opts.methods.is_empty() || !opts.families.is_empty()).then(|| {
        known.iter().filter(|m| opts.methods.contains(m) || opts.families.iter().any(|f| f == family(m))).cloned().collect::<BTreeSet<String>>()
    });
    // An outside entry by its label and by the label its charts' CSV files give it (with
    // `report::OUTSIDE_MARK`).
    let outside: BTreeSet<String> = result
        .scenes
        .iter()
        .flat_map(|s| &s.methods)
        .filter(|m| m.outside.is_some())
        .flat_map(|m| [m.label.clone(), format!("{}{}", m.label, crate::report::OUTSIDE_MARK)])
        .collect();
    let look = Look { table, outside, chosen, all: opts.all, preset: opts.preset };

    let mut stems: Vec<String> = std::fs::read_dir(charts)
        .map_err(|e| PlotError::BadInput(format!("{}: cannot read ({e}); expected the charts of a report written by skelbench run", charts.display())))?
        .filter_map(Result::ok)
        .filter_map(|e| e.file_name().to_str().and_then(|n| n.strip_suffix(".csv")).map(str::to_string))
        .filter(|s| FigureKind::of(s).is_some())
        .collect();
    stems.sort();
    std::fs::create_dir_all(out).map_err(|e| WriteError::new(out, e))?;
    let mut written = Vec::new();
    for stem in &stems {
        let kind = FigureKind::of(stem).expect("filtered");
        let scene = scene_of(stem, &scenes);
        if !opts.scenes.is_empty() && !scene.is_some_and(|s| opts.scenes.contains(s)) {
            continue;
        }
        let path = charts.join(format!("{stem}.csv"));
        let data = ChartData::read(&path).map_err(|e| PlotError::BadInput(format!("{}: {e}", path.display())))?;
        let bad = |e: String| PlotError::BadInput(format!("{}: {e}", path.display()));
        let mut note = String::new();
        match kind {
            FigureKind::Pareto => {
                let (title, y) = pareto_titles(stem, scene);
                let fig = ParetoFigure::from_data(&data, &title, y, &look).map_err(bad)?;
                write_figure(&fig, &look, out, stem, opts.png)?;
            }
            FigureKind::Force => {
                let fig = ForceFigure::from_data(&data, scene.map_or(stem.as_str(), |s| s.as_str()), &look).map_err(bad)?;
                write_figure(&fig, &look, out, stem, opts.png)?;
            }
            FigureKind::Profile => {
                let use_ = stem.trim_start_matches("profile_");
                let b = &result.settings.budgets;
                let budget = match use_ {
                    "hand" => Some(b.hand),
                    "eye" => Some(b.eye),
                    "both" => Some(b.both),
                    _ => None,
                };
                let fig = ProfileFigure::from_data(&data, &format!("data profile: {use_}"), budget, &look).map_err(bad)?;
                write_figure(&fig, &look, out, stem, opts.png)?;
            }
            FigureKind::Budget => {
                let fig = BudgetFigure::from_data(&data, &format!("{}: error budget of frame/corrected", scene.map_or(stem.as_str(), |s| s.as_str()))).map_err(bad)?;
                write_figure(&fig, &look, out, stem, opts.png)?;
            }
            FigureKind::Map => {
                let Some(s) = scene.and_then(|n| result.scenes.iter().find(|s| &s.scene == n)) else { continue };
                let mesh = match meshes.mesh(s) {
                    Ok(m) => m,
                    Err(e) => {
                        written.push(Written { stem: stem.clone(), note: format!("not drawn: {e}") });
                        continue;
                    }
                };
                let load = result.settings.map_load.clone().or_else(|| s.loads.last().cloned()).unwrap_or_default();
                let depth = s.no_model.iter().rfind(|n| n.load == load).and_then(|n| n.depth);
                let title = match depth {
                    Some(d) => format!("{}: {load}, d = {} mm", s.scene, crate::plot_draw::plain(d * 1e3)),
                    None => format!("{}: {load}, last step", s.scene),
                };
                let score: BTreeMap<String, f64> = s.methods.iter().filter_map(|m| m.summary.rel_l2_mean.map(|v| (m.label.clone(), v))).collect();
                let vertices: Vec<Point3<f64>> = mesh.vertices.clone();
                let fig = MapFigure::from_data(&data, &title, vertices, mesh.triangles.clone(), &score, &look).map_err(bad)?;
                note = format!("panels: {}", fig.panel_names().join(", "));
                write_figure(&fig, &look, out, stem, opts.png)?;
            }
        }
        written.push(Written { stem: stem.clone(), note });
    }
    Ok(written)
}

/// `skelbench plot REPORT`: reads the report and draws its figures into `out` (default
/// `REPORT/figures`).
pub fn plot_report(report: &Path, out: Option<&Path>, opts: &PlotOptions) -> Result<(PathBuf, Vec<Written>), PlotError> {
    let result = read_report(report)?;
    let out = out.map_or_else(|| report.join("figures"), Path::to_path_buf);
    let written = plot(&result, report, &report.join("charts"), &out, &FromFiles { report: report.to_path_buf() }, opts)?;
    Ok((out, written))
}

/// The figures a run writes into its report (`REPORT/figures/`, preset `text`, every method,
/// the compiled-in style) from the charts just written into `REPORT/charts/`.
pub fn write_run_figures(dir: &Path, result: &SuiteResult) -> crate::error::Result<()> {
    let opts = PlotOptions::new(Preset::named("text").expect("a preset"));
    plot(result, dir, &dir.join("charts"), &dir.join("figures"), &InMemory, &opts).map(|_| ()).map_err(|e| match e {
        PlotError::Write(w) => crate::error::ReportError::Write(w),
        PlotError::BadInput(m) => crate::error::ReportError::render("figures", m),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stem_names_its_longest_scene() {
        let scenes: Vec<String> = ["box", "round_holes", "two_round_holes"].map(String::from).to_vec();
        assert_eq!(scene_of("pareto_field_two_round_holes", &scenes).map(String::as_str), Some("two_round_holes"));
        assert_eq!(scene_of("force_box", &scenes).map(String::as_str), Some("box"));
        assert_eq!(scene_of("pareto_field_pooled", &scenes), None);
        assert_eq!(scene_of("profile_hand", &scenes), None);
    }

    #[test]
    fn a_bad_style_file_is_named() {
        let dir = std::env::temp_dir().join(format!("skelbench-plot-style-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bad.toml");
        std::fs::write(&p, "version = 1\nfallback_markers = [\"blob\"]\nfallback_hues = [\"#000000\"]\n").unwrap();
        let e = read_style(&p).err().expect("a bad style is refused").to_string();
        println!("{e}");
        assert!(e.contains("bad.toml") && e.contains("fallback_markers[0]") && e.contains("blob"), "{e}");
        let e = read_style(&dir.join("missing.toml")).err().expect("a missing style is refused").to_string();
        assert!(e.contains("missing.toml") && e.contains("cannot read"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
