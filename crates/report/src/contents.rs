//! What the page, the Markdown summary and the LaTeX tables of a run's report show, in the
//! page's order ([`Contents::of`]): the run's lines, the charts (data profiles, pooled, the
//! method tables' charts, per scene), the verdict in words and its table (without the columns
//! that are `-` in every row) and the other tables with their notes.

use skelbench_suite::suite::SuiteResult;

use crate::csv_files::MethodTableGroup;
use crate::report::{self, CHOICE_NOTE, HEADLINE_NOTE, LATENCY_NOTE, NO_MODEL_NOTE, STEPS_NOTE};
use crate::report_charts::Chart;
use crate::run_info::RunInfo;
use crate::table::Table;

/// A table with its file name (`tables/NAME.tex`), title and note.
#[derive(Debug, Clone)]
pub struct Section {
    /// The name of its LaTeX file.
    pub name: String,
    /// Its heading.
    pub title: String,
    /// The note under the heading.
    pub note: String,
    /// The table.
    pub table: Table,
}

/// A group of charts under one heading (a method table's charts over the scenes).
#[derive(Debug, Clone)]
pub struct ChartGroup {
    /// The heading.
    pub heading: String,
    /// The paragraph under it.
    pub intro: String,
    /// The chart stems.
    pub stems: Vec<String>,
}

/// The contents of a run's report pages.
#[derive(Debug, Clone)]
pub struct Contents {
    /// The verdict in words, one sentence per use ([`crate::verdict_words::sentences`]): plain
    /// text, escaped by each page.
    pub words: Vec<String>,
    /// The run's lines (command, time, revision, machine, trajectory, targets, scenes).
    pub intro: Vec<String>,
    /// Every chart written, with its caption.
    pub charts: Vec<Chart>,
    /// The verdict table, without the columns that are `-` in every row
    /// ([`Table::without_empty_columns`]).
    pub verdict: Section,
    /// The other tables, in order.
    pub tables: Vec<Section>,
    /// The method tables' charts.
    pub method_charts: Vec<ChartGroup>,
    /// Per scene, its chart stems.
    pub per_scene: Vec<(String, Vec<String>)>,
}

fn section(name: &str, title: &str, note: &str, table: Table) -> Section {
    Section { name: name.into(), title: title.into(), note: note.into(), table }
}

impl Contents {
    /// The contents of the report of `result`, with the charts written.
    pub fn of(result: &SuiteResult, info: &RunInfo, problems: &[String], groups: &[MethodTableGroup], charts: Vec<Chart>) -> Contents {
        let verdict = section("verdict", "Verdict per scene and use: no more model than a use needs", CHOICE_NOTE, report::verdict_table(result).without_empty_columns());
        let mut tables = vec![section("headline", "Headline", HEADLINE_NOTE, report::headline(result))];
        tables.extend(groups.iter().map(|g| section(&g.0.id, &g.0.title, &g.0.note, report::method_page_table(g))));
        tables.extend([
            section("no_model", "No model", NO_MODEL_NOTE, report::no_model_table(result)),
            section("calibration", "Calibration", &report::calibration_note(result), report::calibration_page_table(result)),
            section("latency", "Update latency", LATENCY_NOTE, report::latency_table(result)),
            section("failures", "Failures", "Every failure of the run with its cause.", report::failure_table(result)),
            section("steps", "Every load step", STEPS_NOTE, report::detail_table(result)),
        ]);
        let has = |stem: &str| charts.iter().any(|(s, _)| s == stem);
        // Per method-table chart: its heading, intro and the stems of its scenes.
        let method_charts = groups
            .iter()
            .filter_map(|(t, _)| {
                let c = result.scenes.iter().flat_map(|s| &s.tables).filter(|u| u.id == t.id).find_map(|u| u.chart.as_ref())?;
                let stems: Vec<String> = result.scenes.iter().map(|s| format!("{}_{}", t.id, s.scene)).filter(|s| has(s)).collect();
                (!stems.is_empty()).then(|| ChartGroup { heading: c.heading.clone(), intro: c.intro.clone(), stems })
            })
            .collect();
        let per_scene = result
            .scenes
            .iter()
            .map(|s| (s.scene.clone(), ["pareto_field", "pareto_force", "force", "map"].iter().map(|p| format!("{p}_{}", s.scene)).filter(|c| has(c)).collect()))
            .collect();
        Contents { words: crate::verdict_words::sentences(result), intro: report::intro_lines(result, info, problems), charts, verdict, tables, method_charts, per_scene }
    }

    /// The caption of the chart `stem`, if it was written.
    pub fn caption(&self, stem: &str) -> Option<&str> {
        self.charts.iter().find(|(s, _)| s == stem).map(|(_, c)| c.as_str())
    }

    /// The data profiles.
    pub fn profiles(&self) -> Vec<&Chart> {
        self.charts.iter().filter(|(s, _)| s.starts_with(crate::profile::STEM_PREFIX)).collect()
    }

    /// The pooled charts.
    pub fn pooled(&self) -> Vec<&Chart> {
        self.charts.iter().filter(|(s, _)| s.ends_with("_pooled")).collect()
    }

    /// Writes every table, the verdict first, as `dir/NAME.tex` and `dir/landscape/NAME.tex`
    /// ([`crate::tex::write_contents`]).
    pub fn write_latex(&self, dir: &std::path::Path) -> crate::error::Result<()> {
        crate::tex::write_contents(self, dir)
    }
}
