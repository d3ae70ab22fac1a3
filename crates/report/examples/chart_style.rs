//! Prints the chart style of each label given: one JSON object per line,
//! `{"label": "...", "color": "#RRGGBB", "marker": "..."}`, resolved from the embedded
//! `chart_style.toml` by the rules of `skelbench_report::chart_style`. With no label, prints
//! every label the table lists. The Python side (`fem_reference.chart_style`) is checked against
//! this output by `tests/test_chart_style.py`.
//!
//! Run: `cargo run -q -p skelbench-report --example chart_style -- LABEL...`

use skelbench_report::chart_style;

fn main() {
    let mut labels: Vec<String> = std::env::args().skip(1).collect();
    if labels.is_empty() {
        labels = chart_style::table().labels();
    }
    for label in labels {
        let s = chart_style::style(&label);
        let quoted = serde_json::to_string(&label).expect("a string serialises");
        println!("{{\"label\": {quoted}, \"color\": \"{}\", \"marker\": \"{}\"}}", chart_style::hex(s.color), s.marker.name());
    }
}
