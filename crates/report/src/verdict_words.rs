//! The verdict in words: one sentence per use, from the scenes' verdicts
//! ([`skelbench_suite::verdict::Verdict`]), the first thing the page, `summary.md` and the
//! terminal of `skelbench run` say.
//!
//! A sentence names the use with its targets and budget, then which configuration is the
//! cheapest that meets them on how many scenes (most scenes first), and, on each scene where
//! none does, per metric the configuration nearest to its target with its worst error and how
//! far that lies from the target, in percentage points, and which configurations meet the
//! targets there but not the budget (the three fastest, with their p99.9):
//!
//! `hand (force within 7 %, stiffness within 20 %, p99.9 within 1 ms): A on 6 of 7 scenes
//! (...); none on thin_roof (closest: force B, worst 9.10 %, 2.10 points above the target; ...).`
//!
//! The words are plain text (no markup): each page escapes them as it writes them.

use skelbench_suite::suite::{SceneResult, SuiteResult};
use skelbench_suite::verdict::{assess, Budgets, Metric, Nearest, Standing, Use, Verdict};

use crate::units::number;

/// `x` with at most three significant digits and no trailing zeros after the point (`7`,
/// `16.7`, `0.5`).
fn short(x: f64) -> String {
    let s = number(x);
    if s.contains('e') || !s.contains('.') {
        return s;
    }
    s.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// A fraction as a short percentage (`7 %`).
fn percent_short(x: f64) -> String {
    format!("{} %", short(100.0 * x))
}

/// A time in the unit it reads best in (`1 ms`, `16.7 ms`, `250 µs`).
fn time_short(seconds: f64) -> String {
    let (per, symbol) = if seconds >= 1.0 {
        (1.0, "s")
    } else if seconds >= 1e-3 {
        (1e-3, "ms")
    } else if seconds >= 1e-6 {
        (1e-6, "µs")
    } else {
        (1e-9, "ns")
    };
    format!("{} {symbol}", short(seconds / per))
}

/// The head of a use's sentence: `hand (force within 7 %, stiffness within 20 %, p99.9 within
/// 1 ms)`, with the targets and budget of `v`.
pub fn use_head(v: &Verdict) -> String {
    let targets: Vec<String> = v.use_.metrics().iter().map(|&m| format!("{} within {}", m.name(), percent_short(v.targets.of(m)))).collect();
    format!("{} ({}, p99.9 within {})", v.use_.name(), targets.join(", "), time_short(v.budget))
}

/// How far the nearest configuration's worst error lies from the metric's `target`: at it
/// within the reference's resolution, or so many points above or below it.
fn distance(n: &Nearest, target: f64) -> String {
    let d = n.worst - target;
    if d.abs() <= n.resolution {
        "at the target within the reference's resolution".into()
    } else {
        let p = short(100.0 * d.abs());
        let unit = if p == "1" { "point" } else { "points" };
        format!("{p} {unit} {} the target", if d > 0.0 { "above" } else { "below" })
    }
}

/// Per metric of a verdict that chose none, the nearest configuration and how far it is:
/// `force B, worst 9.10 %, 2.10 points above the target`.
fn closest(v: &Verdict) -> String {
    let parts: Vec<String> = v
        .nearest
        .iter()
        .map(|(m, n): &(Metric, Option<Nearest>)| match n {
            None => format!("{} none better than no model", m.name()),
            Some(n) => {
                let tied = if n.tied_with.is_empty() { String::new() } else { format!(", tied with {}", n.tied_with.join(", ")) };
                format!("{} {}, worst {} %, {}{tied}", m.name(), n.label, number(100.0 * n.worst), distance(n, v.targets.of(*m)))
            }
        })
        .collect();
    format!("closest: {}", parts.join("; "))
}

/// The configurations of `scene` that meet every target of `v`'s use but not its budget, the
/// three fastest by p99.9 with it (`; meeting the targets over the budget: B (p99.9 8.29 ms)`),
/// empty if none does.
fn over_budget(scene: &SceneResult, v: &Verdict, budgets: &Budgets) -> String {
    let mut over: Vec<(&str, f64)> = scene
        .methods
        .iter()
        .map(|m| (m, assess(m, v.use_, &v.targets, budgets, &scene.resolution)))
        .filter(|(_, a)| a.judged && !a.within_budget && a.metrics.iter().all(|x| x.standing == Standing::Met))
        .filter_map(|(m, a)| a.p999.map(|t| (m.label.as_str(), t)))
        .collect();
    if over.is_empty() {
        return String::new();
    }
    over.sort_by(|a, b| a.1.total_cmp(&b.1));
    let shown: Vec<String> = over.iter().take(3).map(|(l, t)| format!("{l} (p99.9 {})", time_short(*t))).collect();
    let more = if over.len() > 3 { format!(" and {} more", over.len() - 3) } else { String::new() };
    format!("; meeting the targets over the budget: {}{more}", shown.join(", "))
}

/// `k of n scenes`, `all n scenes`, `the one scene`.
fn of_scenes(k: usize, n: usize) -> String {
    match (k, n) {
        (1, 1) => "the one scene".into(),
        (k, n) if k == n => format!("all {n} scenes"),
        (k, n) => format!("{k} of {n} scenes"),
    }
}

/// The sentence of `use_` over the scenes of `result` that have its verdict, `None` if none has.
pub fn sentence(result: &SuiteResult, use_: Use) -> Option<String> {
    let verdicts: Vec<(&SceneResult, &Verdict)> = result.scenes.iter().filter_map(|s| s.verdicts.iter().find(|v| v.use_ == use_).map(|v| (s, v))).collect();
    let &(_, first) = verdicts.first()?;
    let n = verdicts.len();
    // The chosen configurations with their scenes, in order of first appearance; then by the
    // number of scenes (a stable sort).
    let mut chosen: Vec<(&str, Vec<&str>)> = Vec::new();
    for (scene, v) in &verdicts {
        if let Some(c) = &v.chosen {
            match chosen.iter_mut().find(|(l, _)| *l == c.label) {
                Some((_, scenes)) => scenes.push(&scene.scene),
                None => chosen.push((&c.label, vec![&scene.scene])),
            }
        }
    }
    chosen.sort_by_key(|(_, scenes)| std::cmp::Reverse(scenes.len()));
    let mut parts: Vec<String> = chosen
        .iter()
        .map(|(label, scenes)| {
            let which = if scenes.len() == n { String::new() } else { format!(" ({})", scenes.join(", ")) };
            format!("{label} on {}{which}", of_scenes(scenes.len(), n))
        })
        .collect();
    let none: Vec<&(&SceneResult, &Verdict)> = verdicts.iter().filter(|(_, v)| v.chosen.is_none()).collect();
    if none.len() == n && n > 1 {
        parts.push(format!("none on any of the {n} scenes"));
    }
    for (scene, v) in none {
        let at = if v.at_target.is_empty() { String::new() } else { format!("; at the target within the reference's resolution: {}", v.at_target.join(", ")) };
        let lead = if n == 1 || verdicts.iter().any(|(_, v)| v.chosen.is_some()) { format!("none on {}", scene.scene) } else { scene.scene.clone() };
        parts.push(format!("{lead} ({}{at}{})", closest(v), over_budget(scene, v, &result.settings.budgets)));
    }
    Some(format!("{}: {}.", use_head(first), parts.join("; ")))
}

/// The verdict in words: one sentence per use ([`Use::ALL`] order) that some scene of
/// `result` has a verdict of.
pub fn sentences(result: &SuiteResult) -> Vec<String> {
    Use::ALL.iter().filter_map(|&u| sentence(result, u)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{indent_load, method, resolution, scene, suite, StepSpec};

    /// An indentation of two steps with these errors at each.
    fn load(rel_l2: f64, dent: f64, force: f64, stiffness: f64) -> skelbench_suite::suite::LoadResult {
        let s = StepSpec { rel_l2, dent, force: Some(force), stiffness: Some(stiffness) };
        indent_load("indent_center", &[s, s])
    }

    fn res() -> Vec<skelbench_metrics::resolution::StepResolution> {
        resolution(&[("indent_center", 0, true), ("indent_center", 1, true)])
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!((percent_short(0.07), percent_short(0.2), percent_short(0.155)), ("7 %".into(), "20 %".into(), "15.5 %".into()));
        assert_eq!((time_short(1e-3), time_short(1.0 / 60.0), time_short(2.5e-4)), ("1 ms".into(), "16.7 ms".into(), "250 µs".into()));
    }

    /// Every use met on both scenes by one configuration: the sentence names it on all of
    /// them, with the use's targets and budget.
    #[test]
    fn a_met_verdict_names_the_configuration_and_its_scenes() {
        let good = || method("fam/good", 50e-6, vec![load(0.02, 0.03, 0.01, 0.02)]);
        let bad = || method("fam/bad", 50e-6, vec![load(0.5, 0.6, 0.5, 0.6)]);
        let r = suite(vec![scene("a", vec![bad(), good()], res()), scene("b", vec![good(), bad()], res())]);
        let s = sentences(&r);
        println!("{}", s.join("\n"));
        assert_eq!(s.len(), 3);
        assert_eq!(s[0], "hand (force within 7 %, stiffness within 20 %, p99.9 within 1 ms): fam/good on all 2 scenes.");
        assert_eq!(s[1], "eye (field within 10 %, dent within 15 %, p99.9 within 16.7 ms): fam/good on all 2 scenes.");
        assert!(s[2].starts_with("both (field within 10 %, dent within 15 %, force within 7 %, stiffness within 20 %, p99.9 within 1 ms): fam/good on all 2 scenes"), "{}", s[2]);
    }

    /// None meets the hand's targets: the sentence names, per metric, the nearest
    /// configuration, its worst error and how many points it lies above the target.
    #[test]
    fn a_verdict_not_met_names_the_closest_and_by_how_much() {
        // Force 9 % (target 7 %, resolution 0.5 %): 2 points above; stiffness 30 %: 10 above.
        let near = method("fam/near", 50e-6, vec![load(0.5, 0.6, 0.09, 0.30)]);
        let far = method("fam/far", 50e-6, vec![load(0.5, 0.6, 0.40, 0.50)]);
        let r = suite(vec![scene("roof", vec![far, near], res())]);
        let hand = sentence(&r, Use::Hand).unwrap();
        println!("{hand}");
        assert_eq!(
            hand,
            "hand (force within 7 %, stiffness within 20 %, p99.9 within 1 ms): none on roof (closest: force fam/near, worst 9.00 %, 2 points above the target; stiffness fam/near, worst 30.0 %, 10 points above the target)."
        );
        // A metric met alone, by a configuration that misses the other: below the target.
        let split = method("fam/split", 50e-6, vec![load(0.5, 0.6, 0.03, 0.30)]);
        let r = suite(vec![scene("roof", vec![split], res())]);
        let hand = sentence(&r, Use::Hand).unwrap();
        assert!(hand.contains("force fam/split, worst 3.00 %, 4 points below the target"), "{hand}");
    }

    /// Met on one scene, not on the other: the sentence says on how many scenes which is
    /// chosen, and where none is, which comes closest; a configuration that meets the targets
    /// but not the budget is never named as chosen.
    #[test]
    fn a_mixed_verdict_says_where_none_meets() {
        let good = method("fam/good", 50e-6, vec![load(0.02, 0.03, 0.01, 0.02)]);
        let slow = method("fam/slow", 5e-3, vec![load(0.02, 0.03, 0.01, 0.02)]);
        let poor = method("fam/poor", 50e-6, vec![load(0.5, 0.6, 0.08, 0.25)]);
        let r = suite(vec![scene("a", vec![good.clone()], res()), scene("b", vec![poor.clone(), slow.clone()], res()), scene("c", vec![good], res())]);
        let hand = sentence(&r, Use::Hand).unwrap();
        println!("{hand}");
        assert!(hand.starts_with("hand (force within 7 %, stiffness within 20 %, p99.9 within 1 ms): fam/good on 2 of 3 scenes (a, c); none on b (closest: "), "{hand}");
        // The slow one is the nearest on both metrics (its errors are smaller), but over budget.
        assert!(hand.contains("force fam/slow, worst 1.00 %, 6 points below the target"), "{hand}");
        // Why none is chosen on b: the one that meets the targets is over the 1 ms budget.
        assert!(hand.contains("; meeting the targets over the budget: fam/slow (p99.9 5 ms))."), "{hand}");
        assert!(!hand.contains("fam/poor (p99.9"), "{hand}");
        // The eye's budget (16.7 ms) admits the slow one on b.
        let eye = sentence(&r, Use::Eye).unwrap();
        assert!(eye.contains("fam/good on 2 of 3 scenes (a, c); fam/slow on 1 of 3 scenes (b)."), "{eye}");
        // No scene met: said once, then per scene the closest.
        let r = suite(vec![scene("x", vec![poor.clone()], res()), scene("y", vec![poor], res())]);
        let hand = sentence(&r, Use::Hand).unwrap();
        assert!(hand.contains(": none on any of the 2 scenes; x (closest: force fam/poor, worst 8.00 %, 1 point above the target"), "{hand}");
    }
}
