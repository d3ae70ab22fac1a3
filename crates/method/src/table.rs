//! Tables a method family adds to the report ([`crate::MethodFactory::tables`]): its own
//! analysis of a configuration, such as the frame-skeleton's error budget, in a form the report
//! writes without knowing the family. A [`MethodTable`] is one row per load step with typed
//! columns; the report writes every table of one `id` as `{id}.csv` (a `scene` column first),
//! a page and LaTeX table with the title and note, and, where the table asks for it, a grouped
//! bar chart per scene (`charts/{id}_{scene}.*`).
//!
//! The cells' kinds tell the report how to show them: a field or dent error as the report
//! shows the suite's own (within the reference's resolution at that step where it is below
//! twice the resolution), a fraction in percent, a depth in mm, text as it is. The CSV cells
//! are the numbers in SI units and fractions (`{:e}`), empty for no value.

use serde::{Deserialize, Serialize};

/// How the report shows a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ColumnKind {
    /// Text, as it is.
    Text,
    /// A load step's depth (m): the page shows mm with three decimals, `force` for none.
    Depth,
    /// A relative L2 field error over the surface (fraction), judged against the reference's
    /// field resolution at the row's step.
    FieldError,
    /// A relative L2 error over the dent (fraction), against the dent resolution.
    DentError,
    /// Any other fraction, shown in percent.
    Fraction,
}

/// One column of a [`MethodTable`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableColumn {
    /// The header in `{id}.csv` (snake case, units in the name); `None`: not a CSV column.
    pub csv: Option<String>,
    /// The header of the page and LaTeX table (with its unit); `None`: not a page column.
    pub page: Option<String>,
    /// How the page shows the cells.
    pub kind: ColumnKind,
}

impl TableColumn {
    /// A column in both the CSV file and the page table.
    pub fn both(csv: &str, page: &str, kind: ColumnKind) -> TableColumn {
        TableColumn { csv: Some(csv.into()), page: Some(page.into()), kind }
    }

    /// A column of the CSV file only.
    pub fn csv(csv: &str, kind: ColumnKind) -> TableColumn {
        TableColumn { csv: Some(csv.into()), page: None, kind }
    }
}

/// A cell of a [`MethodTable`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TableValue {
    /// Text (a name, a count).
    Text(String),
    /// A number in SI units or a fraction; `None` where the row has no value.
    Number(Option<f64>),
}

/// One row: one load step of one configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableRow {
    /// `family/config` of the configuration the row is about.
    pub method: String,
    /// The load case.
    pub load: String,
    /// The step of the load case (the reference's resolution at it judges the error cells).
    pub step: usize,
    /// The step's depth (m) for an `indent` step, `None` for a force load (the chart's group
    /// label).
    pub depth: Option<f64>,
    /// The cells, in the order of [`MethodTable::columns`].
    pub values: Vec<TableValue>,
}

/// A grouped bar chart of a table's rows: one group per row (labelled by its load and depth),
/// one bar per series.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableChart {
    /// The page's section heading over the charts (`Error budget of the frame-skeleton`).
    pub heading: String,
    /// The sentence under the heading.
    pub intro: String,
    /// The chart's title after the scene's name (`error budget of frame/corrected`).
    pub title: String,
    /// The caption after the scene's name.
    pub caption: String,
    /// The bars: a legend name (its colour: the chart style's `{id}/{name}`) and the index of
    /// the column it draws (a fraction).
    pub series: Vec<(String, usize)>,
}

/// A titled table of one configuration on one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodTable {
    /// The file stem and anchor (`budget`: `budget.csv`, `tables/budget.tex`,
    /// `charts/budget_{scene}.*`); tables of one id from several configurations and scenes are
    /// written together, so they must have the same columns.
    pub id: String,
    /// The page's and LaTeX table's title.
    pub title: String,
    /// The note under the table: what every column is, with its source.
    pub note: String,
    /// The columns.
    pub columns: Vec<TableColumn>,
    /// The rows.
    pub rows: Vec<TableRow>,
    /// The chart of this configuration's rows, if the family draws one (at most one
    /// configuration of a family should).
    pub chart: Option<TableChart>,
}
