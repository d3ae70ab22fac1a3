//! The trend page's chart: one headline metric per panel against the reports, one line per
//! method configuration, log scale labelled `10^k` (the page itself is [`crate::trend`]). A zero
//! is drawn at the axis floor as ▼; a report that lacks the value leaves a gap.

use std::collections::BTreeSet;

use plotters::coord::Shift;
use plotters::prelude::*;

use skelbench_report::chart_axes::{decade_labels, decade_range, draw_marker, log_label, minor_ticks, on_log, Legend, Swatch};
use skelbench_report::chart_data::{flag, num, ChartData};
use skelbench_report::chart_style::{self, Marker};
use skelbench_report::charts::{font, Figure};

type Res = Result<(), Box<dyn std::error::Error>>;

/// One panel of a [`TrendChart`]: one metric, one line per method.
pub struct TrendPanel {
    /// Axis title.
    pub y_desc: String,
    /// `(method, value per report)`.
    pub series: Vec<(String, Vec<Option<f64>>)>,
}

/// A metric against the reports, oldest left; log scale.
pub struct TrendChart {
    /// Caption.
    pub title: String,
    /// Tick label of each report (`#1`, `#2`, ...: the page's table gives their times).
    pub runs: Vec<String>,
    /// Panels.
    pub panels: Vec<TrendPanel>,
    /// Every method label (colours and markers as in the report's charts).
    pub labels: Vec<String>,
}

/// A drawn point of a [`TrendChart`] panel.
struct TrendRow<'a> {
    panel: usize,
    label: &'a str,
    report: usize,
    value: f64,
    at: (f64, f64),
    at_floor: bool,
}

const TREND_H: u32 = 440;
const TREND_PANEL_W: u32 = 380;

impl TrendChart {
    /// The factor a panel's values are drawn at: a panel whose axis title names seconds
    /// (`(s)`) is drawn as is, any other holds fractions (errors) and is drawn in percent.
    fn factor(panel: &TrendPanel) -> f64 {
        if panel.y_desc.contains("(s)") {
            1.0
        } else {
            100.0
        }
    }

    /// The axis title as drawn (with ` (%)` for a panel drawn in percent).
    fn y_title(panel: &TrendPanel) -> String {
        if Self::factor(panel) == 100.0 {
            format!("{} (%)", panel.y_desc)
        } else {
            panel.y_desc.clone()
        }
    }

    fn y_range(panel: &TrendPanel) -> (f64, f64) {
        let f = Self::factor(panel);
        decade_range(panel.series.iter().flat_map(|(_, v)| v.iter().filter_map(|x| x.map(|x| f * x))))
    }

    fn rows(&self) -> Vec<TrendRow<'_>> {
        let mut out = Vec::new();
        for (k, panel) in self.panels.iter().enumerate() {
            let (y0, _) = Self::y_range(panel);
            let f = Self::factor(panel);
            for (label, values) in &panel.series {
                for (r, v) in values.iter().enumerate() {
                    let v = v.map(|v| f * v);
                    if let Some((y, at_floor)) = on_log(v, y0) {
                        out.push(TrendRow { panel: k, label, report: r, value: v.expect("placed"), at: (r as f64, y), at_floor });
                    }
                }
            }
        }
        out
    }

    fn legend(&self) -> Legend {
        let shown: BTreeSet<&str> = self.panels.iter().flat_map(|p| p.series.iter().map(|(l, _)| l.as_str())).collect();
        let mut entries = Vec::new();
        if self.rows().iter().any(|r| r.at_floor) {
            entries.push((Swatch::Floor, "zero (drawn at the axis floor)".to_string()));
        }
        for label in self.labels.iter().filter(|l| shown.contains(l.as_str())) {
            entries.push((Swatch::Method(chart_style::style(label), true), label.clone()));
        }
        Legend { entries }
    }
}

impl Figure for TrendChart {
    fn size(&self) -> (u32, u32) {
        (TREND_PANEL_W * self.panels.len().max(1) as u32 + self.legend().width(TREND_H as f64 - 30.0), TREND_H)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: f64) -> Res
    where
        DB::ErrorType: 'static,
    {
        let (areas, legend_area) = skelbench_report::charts::panels_and_legend(root, &self.title, TREND_PANEL_W, self.panels.len(), s)?;
        let n = self.runs.len().max(1);
        let runs = self.runs.clone();
        let tick = move |x: &f64| -> String {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < runs.len() {
                runs[k as usize].clone()
            } else {
                String::new()
            }
        };
        let rows = self.rows();
        for (k, (panel, area)) in self.panels.iter().zip(&areas).enumerate() {
            let (y0, y1) = Self::y_range(panel);
            let y_title = Self::y_title(panel);
            let mut chart = ChartBuilder::on(area)
                .margin((10.0 * s) as i32)
                .x_label_area_size((40.0 * s) as i32)
                .y_label_area_size((58.0 * s) as i32)
                .build_cartesian_2d(-0.5f64..n as f64 - 0.5, y0..y1)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .y_desc(y_title.as_str())
                .x_desc("report # (oldest first, table above)")
                .x_labels(n.min(6) + 1)
                .y_labels(decade_labels(y0, y1))
                .label_style(font(12.0, s))
                .axis_desc_style(font(13.0, s))
                .x_label_formatter(&tick)
                .y_label_formatter(&|y| log_label(*y))
                .draw()?;
            minor_ticks(&mut chart, false, true, s)?;
            let r = (4.0 * s) as i32;
            for (label, _) in &panel.series {
                let st = chart_style::style(label);
                let mine: Vec<&TrendRow> = rows.iter().filter(|p| p.panel == k && p.label == label).collect();
                // A line through consecutive reports that have a positive value; a gap where one
                // lacks it.
                let mut segment: Vec<(f64, f64)> = Vec::new();
                let mut segments = Vec::new();
                let mut last: Option<usize> = None;
                for p in &mine {
                    if p.at_floor || last.is_some_and(|l| l + 1 != p.report) {
                        segments.push(std::mem::take(&mut segment));
                    }
                    if !p.at_floor {
                        segment.push(p.at);
                    }
                    last = Some(p.report);
                }
                segments.push(segment);
                for seg in segments.into_iter().filter(|s| s.len() > 1) {
                    chart.draw_series(LineSeries::new(seg, st.color.stroke_width((1.5 * s) as u32)))?;
                }
                for p in &mine {
                    draw_marker(chart.plotting_area(), p.at, if p.at_floor { Marker::TriangleDown } else { st.marker }, r, st.color)?;
                }
            }
        }
        self.legend().draw(&legend_area, s)
    }

    fn data(&self) -> ChartData {
        let mut d = ChartData::new(&skelbench_report::columns::TREND_CHART_COLUMNS);
        for r in self.rows() {
            d.push(vec![Self::y_title(&self.panels[r.panel]), r.label.into(), self.runs.get(r.report).cloned().unwrap_or_default(), num(Some(r.value)), flag(r.at_floor)]);
        }
        d
    }
}
