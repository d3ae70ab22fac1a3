//! A comparison's queries and its Markdown and JSON output.

use std::fmt::Write as _;
use std::path::Path;


use super::*;

fn value(x: Option<f64>) -> String {
    match x {
        None => "(none)".into(),
        Some(v) => format!("{v:.4e}"),
    }
}

fn change_cell(c: &Change) -> String {
    match (c.old, c.new, c.ratio) {
        (Some(_), Some(_), Some(r)) if r.is_finite() => match c.kind {
            MetricKind::Timing => format!("x{r:.3}"),
            MetricKind::Accuracy => format!("{:+.3}%", 100.0 * (r - 1.0)),
        },
        (Some(_), None, _) => "lost".into(),
        (None, Some(_), _) => "gained".into(),
        _ => "changed".into(),
    }
}

impl Comparison {
    /// The regressions.
    pub fn regressions(&self) -> Vec<&Change> {
        self.changes.iter().filter(|c| c.verdict == Verdict::Regression).collect()
    }

    /// The improvements.
    pub fn improvements(&self) -> Vec<&Change> {
        self.changes.iter().filter(|c| c.verdict == Verdict::Improvement).collect()
    }

    /// The accuracy values that moved with their reference (not judged).
    pub fn with_reference(&self) -> Vec<&Change> {
        self.changes.iter().filter(|c| c.verdict == Verdict::Reference).collect()
    }

    /// Whether the new report regresses: a regression, or (unless allowed) a missing row.
    pub fn is_regression(&self) -> bool {
        !self.regressions().is_empty() || (self.missing_is_regression && !self.missing_rows.is_empty())
    }

    fn table_rows(changes: &[&Change]) -> Vec<Vec<String>> {
        changes
            .iter()
            .map(|c| {
                vec![
                    c.row.scene.clone(),
                    c.row.load.clone(),
                    c.row.step.clone(),
                    c.row.method.clone(),
                    c.metric.clone(),
                    value(c.old),
                    value(c.new),
                    change_cell(c),
                ]
            })
            .collect()
    }

    fn header_lines(&self) -> Vec<String> {
        let spread: Vec<String> = self.accuracy_rel_by_family.iter().map(|(f, r)| format!("{f} {r:e}")).collect();
        let mut v = vec![
            format!("old: {} (started {}, revision {})", self.old, self.old_run.started, short(&self.old_run.git_revision)),
            format!("new: {} (started {}, revision {})", self.new, self.new_run.started, short(&self.new_run.git_revision)),
            format!(
                "accuracy tolerance: |new - old| <= {:e} + {:e} max(|old|, |new|), float formatting only; relative, for the families whose reruns differ (measured): {}",
                self.tolerance.abs,
                self.tolerance.rel,
                if spread.is_empty() { "none".to_string() } else { spread.join(", ") }
            ),
            "timing band per family (a ratio new/old beyond xF or /F is a change; *: a family not measured):".to_string(),
        ];
        for (m, per) in &self.timing_band {
            v.push(format!("  {m}: {}", per.iter().map(|(f, x)| format!("{f} {x}")).collect::<Vec<_>>().join(", ")));
        }
        v.push(format!("band source: {}", self.timing_band_source));
        v
    }

    fn verdict_line(&self) -> String {
        let r = self.regressions().len();
        let missing = self.missing_rows.len();
        if self.is_regression() {
            format!(
                "REGRESSION: {r} regressions{}",
                if missing > 0 && self.missing_is_regression { format!(", {missing} missing rows") } else { String::new() }
            )
        } else {
            "no regression".into()
        }
    }

    /// A plain text summary: regressions, improvements, missing and new rows, unchanged counts.
    pub fn text(&self, render: impl Fn(&[&str], &[Vec<String>]) -> String) -> String {
        let mut s = String::new();
        for l in self.header_lines() {
            let _ = writeln!(s, "{l}");
        }
        for w in &self.warnings {
            let _ = writeln!(s, "warning: {w}");
        }
        let header = ["scene", "load", "step", "method", "metric", "old", "new", "change"];
        for (title, list) in [("regressions", self.regressions()), ("improvements", self.improvements())] {
            let _ = writeln!(s, "\n{} {title}", list.len());
            if !list.is_empty() {
                s += &render(&header, &Comparison::table_rows(&list));
            }
        }
        if !self.changed_references.is_empty() {
            let _ = writeln!(
                s,
                "\n{} accuracy values moved with their reference, not judged ({} references changed: {}; compare.md lists them)",
                self.with_reference().len(),
                self.changed_references.len(),
                self.changed_references.join(", ")
            );
        }
        for (title, rows) in [("rows missing from the new report", &self.missing_rows), ("new rows", &self.new_rows)] {
            let _ = writeln!(s, "\n{} {title}", rows.len());
            for r in rows.iter() {
                let _ = writeln!(s, "  {r}");
            }
        }
        let _ = writeln!(
            s,
            "\nunchanged: {} accuracy values, {} timing values",
            self.unchanged.get("accuracy").copied().unwrap_or(0),
            self.unchanged.get("timing").copied().unwrap_or(0)
        );
        let _ = writeln!(s, "{}", self.verdict_line());
        s
    }

    /// The same in Markdown.
    pub fn markdown(&self) -> String {
        let mut s = String::from("# skelbench compare\n\n");
        for l in self.header_lines() {
            let _ = writeln!(s, "- {l}");
        }
        for w in &self.warnings {
            let _ = writeln!(s, "- warning: {w}");
        }
        let _ = writeln!(s, "\n**{}**", self.verdict_line());
        let header: Vec<String> = ["scene", "load", "step", "method", "metric", "old", "new", "change"].iter().map(|h| h.to_string()).collect();
        if !self.changed_references.is_empty() {
            let _ = writeln!(
                s,
                "\nReferences changed between the reports (accuracy on these load cases, and on every load of a configuration trained in their scenes, is measured against a different truth and not judged): {}.",
                self.changed_references.join(", ")
            );
        }
        for (title, list) in [
            ("Regressions", self.regressions()),
            ("Improvements", self.improvements()),
            ("Moved with the reference (not judged)", self.with_reference()),
        ] {
            let _ = writeln!(s, "\n## {title} ({})\n", list.len());
            if !list.is_empty() {
                let t = skelbench_report::report::Table { header: header.clone(), rows: Comparison::table_rows(&list) };
                s += &t.markdown();
            }
        }
        for (title, rows) in [("Rows missing from the new report", &self.missing_rows), ("New rows", &self.new_rows)] {
            let _ = writeln!(s, "\n## {title} ({})\n", rows.len());
            for r in rows.iter() {
                let _ = writeln!(s, "- {r}");
            }
        }
        let _ = writeln!(
            s,
            "\nUnchanged: {} accuracy values, {} timing values.",
            self.unchanged.get("accuracy").copied().unwrap_or(0),
            self.unchanged.get("timing").copied().unwrap_or(0)
        );
        s
    }

    /// Writes `compare.json` and `compare.md` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), skelbench_scene::files::WriteError> {
        skelbench_scene::files::write_atomic(&dir.join("compare.json"), &serde_json::to_vec_pretty(self).expect("a comparison serializes"))?;
        skelbench_scene::files::write_atomic(&dir.join("compare.md"), self.markdown().as_bytes())?;
        Ok(())
    }
}

fn short(rev: &str) -> &str {
    &rev[..rev.len().min(10)]
}
