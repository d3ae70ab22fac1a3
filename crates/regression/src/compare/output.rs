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

/// A value, with its interval where it was judged by one: `1.2345e-5 [1.2000e-5, 1.3000e-5]`.
fn value_with(x: Option<f64>, interval: Option<[f64; 2]>) -> String {
    match interval {
        Some([lo, hi]) if x.is_some() => format!("{} [{lo:.4e}, {hi:.4e}]", value(x)),
        _ => value(x),
    }
}

fn change_cell(c: &Change) -> String {
    match (c.old, c.new, c.ratio) {
        (Some(_), Some(_), Some(r)) if r.is_finite() => match (c.kind, c.old_interval, c.new_interval) {
            // how far apart the intervals are: new lo / old hi (slower), old lo / new hi (faster)
            (MetricKind::Timing, Some([olo, ohi]), Some([nlo, nhi])) => {
                let apart = if c.verdict == Verdict::Regression { nlo / ohi } else { olo / nhi };
                format!("x{r:.3} (intervals apart x{apart:.3})")
            }
            (MetricKind::Timing, _, _) => format!("x{r:.3}"),
            (MetricKind::Accuracy | MetricKind::Work, _, _) => format!("{:+.3}%", 100.0 * (r - 1.0)),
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
                    value_with(c.old, c.old_interval),
                    value_with(c.new, c.new_interval),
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
            format!(
                "timing rule: where both reports have the rounds' 95 % intervals, a quantile changed only if they are apart by more than the band (new lo > old hi xF slower, new hi xF < old lo faster), else the ratio new/old beyond xF or /F; not judged where both values are below {} (update) or {} (precompute)",
                seconds(self.timing_floor.get("update").copied().unwrap_or(UPDATE_FLOOR_S)),
                seconds(self.timing_floor.get("precompute").copied().unwrap_or(PRECOMPUTE_FLOOR)),
            ),
            format!("counted work (operations, bytes; machine-independent): a change beyond {} % relative", 100.0 * self.work_rel),
            "timing band per family (F; *: a family not measured):".to_string(),
        ];
        for (m, per) in &self.timing_band {
            v.push(format!("  {m}: {}", per.iter().map(|(f, x)| format!("{f} {x}")).collect::<Vec<_>>().join(", ")));
        }
        v.push(format!("band source: {}", self.timing_band_source));
        v
    }

    fn not_judged_line(&self) -> Option<String> {
        let floor = self.not_judged.get("below_floor").copied().unwrap_or(0);
        let busy = self.not_judged.get("busy").copied().unwrap_or(0);
        let mut parts = Vec::new();
        if floor > 0 {
            parts.push(format!("{floor} timing values below the floor"));
        }
        if busy > 0 {
            parts.push(format!("{busy} timing values of a busy run"));
        }
        (!parts.is_empty()).then(|| format!("not judged: {}", parts.join(", ")))
    }

    fn unchanged_line(&self) -> String {
        format!(
            "{} accuracy values, {} timing values, {} counted-work values",
            self.unchanged.get("accuracy").copied().unwrap_or(0),
            self.unchanged.get("timing").copied().unwrap_or(0),
            self.unchanged.get("work").copied().unwrap_or(0)
        )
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
        if let Some(l) = &self.timing_not_compared {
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
        let _ = writeln!(s, "\nunchanged: {}", self.unchanged_line());
        if let Some(l) = self.not_judged_line() {
            let _ = writeln!(s, "{l}");
        }
        let _ = writeln!(s, "{}", self.verdict_line());
        s
    }

    /// The same in Markdown.
    pub fn markdown(&self) -> String {
        let mut s = String::from("# skelbench compare\n\n");
        for l in self.header_lines() {
            let _ = writeln!(s, "- {l}");
        }
        if let Some(l) = &self.timing_not_compared {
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
        let _ = writeln!(s, "\nUnchanged: {}.", self.unchanged_line());
        if let Some(l) = self.not_judged_line() {
            let _ = writeln!(s, "{}{}.", l[..1].to_uppercase(), &l[1..]);
        }
        s
    }

    /// Writes `compare.json` and `compare.md` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), skelbench_scene::files::WriteError> {
        skelbench_scene::files::write_atomic(&dir.join("compare.json"), &serde_json::to_vec_pretty(self).expect("a comparison serializes"))?;
        skelbench_scene::files::write_atomic(&dir.join("compare.md"), self.markdown().as_bytes())?;
        Ok(())
    }
}

/// Seconds as the header says them: `20 µs`, `10 ms`.
fn seconds(s: f64) -> String {
    if s >= 1e-3 {
        format!("{} ms", s * 1e3)
    } else {
        format!("{} µs", (s * 1e6 * 1e6).round() / 1e6)
    }
}

fn short(rev: &str) -> &str {
    &rev[..rev.len().min(10)]
}
