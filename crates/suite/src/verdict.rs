//! The verdicts ("no more model than a scene needs"), one per use: the cheapest configuration
//! that meets the use's targets at every step within its update budget, judged with the
//! reference's own resolution (`skelbench_metrics::resolution`).
//!
//! Three uses (`reports/README.md`, "Verdicts per use"):
//! - **hand**, a haptic loop: the force (7 %) and the secant stiffness (20 %), the
//!   just-noticeable differences, with the update's p99.9 within 1 ms (1 kHz);
//! - **eye**, a visual display: the relative L2 field error (10 %) and the dent's (15 %), with
//!   the p99.9 within 16.7 ms (60 Hz);
//! - **both**: all four, within 1 ms (the force and the field from one update).
//!
//! A metric's target is met at a step when `error < target - resolution` (it is below the target
//! by more than the reference can resolve); at `|error - target| <= resolution` it is "at the
//! target within the reference's resolution", which does not count as met. A configuration is
//! judged when it was built, has a figure at every step, failed no step and no timed update;
//! it must beat predicting no motion on each of the use's metrics at every step where the
//! reference moves. Among the configurations that meet every target of a use, the cheapest is
//! chosen by [`rank_by_cost`]; the next is the runner-up. When none meets them, each metric
//! names its nearest configuration, where two whose worst errors differ by less than the
//! reference's resolution are tied and the cheaper is named.

use serde::{Deserialize, Serialize};
use skelbench_metrics::resolution::StepResolution;

use crate::result::{MethodResult, StepResult};

/// The named targets of the verdicts, each a fraction, each overridable (`--target NAME=VALUE`).
///
/// `force` and `stiffness` are perception thresholds, the just-noticeable differences of force
/// and stiffness of the haptics literature (sources in `reports/README.md`, "Targets and budgets"): a force
/// error below about 7 % (Jones 1989; Pang, Tan and Durlach 1991 report roughly 7 % for active
/// finger squeezing) and a stiffness error below about 20 % (Jones and Hunter 1990 report a
/// Weber fraction of 23 %) are not felt. `field` and `dent` are the project's declared targets
/// for the relative L2 error of the surface field (10 %) and of the dent (15 %): no
/// psychophysical threshold of seen deformation is established.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Targets {
    /// Relative L2 error of the surface field, every load step.
    pub field: f64,
    /// Relative L2 error over the dent, every load step.
    pub dent: f64,
    /// `|F_M - F_R| / |F_R|`, every indentation depth.
    pub force: f64,
    /// Secant stiffness error, every depth interval.
    pub stiffness: f64,
}

impl Default for Targets {
    fn default() -> Targets {
        Targets { field: 0.10, dent: 0.15, force: 0.07, stiffness: 0.20 }
    }
}

impl Targets {
    /// The target names, as `--target NAME=VALUE` takes them.
    pub const NAMES: [&'static str; 4] = ["field", "dent", "force", "stiffness"];

    /// Sets the target `name` (one of [`Targets::NAMES`]) to `value` (a finite fraction > 0).
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), String> {
        if !(value > 0.0 && value.is_finite()) {
            return Err(format!("target {name}={value}: must be a positive finite fraction (0.1 = 10%)"));
        }
        match name {
            "field" => self.field = value,
            "dent" => self.dent = value,
            "force" => self.force = value,
            "stiffness" => self.stiffness = value,
            _ => return Err(format!("unknown target {name:?} (known: {})", Targets::NAMES.join(", "))),
        }
        Ok(())
    }

    /// The target of `metric`.
    pub fn of(&self, metric: Metric) -> f64 {
        match metric {
            Metric::Field => self.field,
            Metric::Dent => self.dent,
            Metric::Force => self.force,
            Metric::Stiffness => self.stiffness,
        }
    }
}

/// The p99.9 update budget (s) of each use, each overridable (`--budget USE=SECONDS`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Budgets {
    /// A haptic loop at 1 kHz.
    pub hand: f64,
    /// A display at 60 Hz.
    pub eye: f64,
    /// Both from one update, at the haptic rate.
    pub both: f64,
}

impl Default for Budgets {
    fn default() -> Budgets {
        Budgets { hand: 1e-3, eye: 1.0 / 60.0, both: 1e-3 }
    }
}

impl Budgets {
    /// Sets the budget of `name` (one of [`Use::ALL`]'s names) to `seconds` (finite, > 0).
    pub fn set(&mut self, name: &str, seconds: f64) -> Result<(), String> {
        if !(seconds > 0.0 && seconds.is_finite()) {
            return Err(format!("budget {name}={seconds}: must be a positive finite time in seconds (0.001 = 1 ms)"));
        }
        match name {
            "hand" => self.hand = seconds,
            "eye" => self.eye = seconds,
            "both" => self.both = seconds,
            _ => return Err(format!("unknown use {name:?} (known: hand, eye, both)")),
        }
        Ok(())
    }

    /// The budget of `u` (s).
    pub fn of(&self, u: Use) -> f64 {
        match u {
            Use::Hand => self.hand,
            Use::Eye => self.eye,
            Use::Both => self.both,
        }
    }
}

/// A metric a verdict judges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// The relative L2 field error.
    Field,
    /// The dent's relative L2 error.
    Dent,
    /// The force error (indent steps).
    Force,
    /// The secant stiffness error (indent steps).
    Stiffness,
}

impl Metric {
    /// Every metric, in table order.
    pub const ALL: [Metric; 4] = [Metric::Field, Metric::Dent, Metric::Force, Metric::Stiffness];

    /// The target's name (`field`, `dent`, `force`, `stiffness`).
    pub fn name(self) -> &'static str {
        match self {
            Metric::Field => "field",
            Metric::Dent => "dent",
            Metric::Force => "force",
            Metric::Stiffness => "stiffness",
        }
    }

    /// The per-step metric's name in `metrics.csv` (and in the "uninformative" flags).
    pub fn column(self) -> &'static str {
        match self {
            Metric::Field => "rel_l2",
            Metric::Dent => "dent_rel_l2",
            Metric::Force => "force_error",
            Metric::Stiffness => "stiffness_error",
        }
    }

    /// Whether the metric applies to a step of this kind (the force and the stiffness only to
    /// indentations).
    pub fn applies(self, indent: bool) -> bool {
        matches!(self, Metric::Field | Metric::Dent) || indent
    }

    /// The method's value at `step`.
    pub fn value(self, step: &StepResult) -> Option<f64> {
        match self {
            Metric::Field => step.field.map(|f| f.rel_l2),
            Metric::Dent => step.field.map(|f| f.dent_rel_l2),
            Metric::Force => step.force_error,
            Metric::Stiffness => step.stiffness_error,
        }
    }

    /// The reference's resolution of this metric at a step (0 where it has none).
    pub fn resolution(self, r: Option<&StepResolution>) -> f64 {
        r.and_then(|r| match self {
            Metric::Field => Some(r.rel_l2),
            Metric::Dent => Some(r.dent_rel_l2),
            Metric::Force => r.force,
            Metric::Stiffness => r.stiffness,
        })
        .unwrap_or(0.0)
    }
}

/// A use of a model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Use {
    /// A haptic loop: force and stiffness.
    Hand,
    /// A visual display: field and dent.
    Eye,
    /// Both.
    Both,
}

impl Use {
    /// The three uses, in table order.
    pub const ALL: [Use; 3] = [Use::Hand, Use::Eye, Use::Both];

    /// `hand`, `eye` or `both`.
    pub fn name(self) -> &'static str {
        match self {
            Use::Hand => "hand",
            Use::Eye => "eye",
            Use::Both => "both",
        }
    }

    /// The metrics it judges.
    pub fn metrics(self) -> &'static [Metric] {
        match self {
            Use::Hand => &[Metric::Force, Metric::Stiffness],
            Use::Eye => &[Metric::Field, Metric::Dent],
            Use::Both => &Metric::ALL,
        }
    }
}

/// Where one metric stands against its target over a configuration's steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Standing {
    /// Below the target by more than the resolution at every step.
    Met,
    /// Not met at some step, but within the resolution of the target at each such step.
    AtTarget,
    /// Above the target by more than the resolution at some step, or no figure, or no better
    /// than predicting no motion.
    Missed,
}

impl Standing {
    /// `met`, `at_target` or `missed`.
    pub fn name(self) -> &'static str {
        match self {
            Standing::Met => "met",
            Standing::AtTarget => "at_target",
            Standing::Missed => "missed",
        }
    }
}

/// One metric of one configuration against its target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricMargin {
    /// The metric.
    pub metric: Metric,
    /// Its target.
    pub target: f64,
    /// The largest error over the steps it applies to (`None` without a figure at some step).
    pub worst: Option<f64>,
    /// The reference's resolution at that worst step.
    pub worst_resolution: f64,
    /// `min_s (target - error_s - resolution_s)`: the headroom left at the tightest step
    /// (positive: met; `None` without a figure).
    pub margin: Option<f64>,
    /// Met, at the target within the resolution, or missed.
    pub standing: Standing,
}

/// One configuration against one use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Assessment {
    /// `family/config`.
    pub label: String,
    /// Built, a figure at every step, no failed step or update, timed.
    pub judged: bool,
    /// p99.9 update (s).
    pub p999: Option<f64>,
    /// Within the use's budget at p99.9.
    pub within_budget: bool,
    /// Per metric of the use.
    pub metrics: Vec<MetricMargin>,
}

impl Assessment {
    /// Judged, within budget and every metric met.
    pub fn meets(&self) -> bool {
        self.judged && self.within_budget && self.metrics.iter().all(|m| m.standing == Standing::Met)
    }

    /// Judged, within budget, no metric missed and at least one at its target within the
    /// resolution: it would meet the targets if the reference were exact.
    pub fn at_target(&self) -> bool {
        self.judged
            && self.within_budget
            && self.metrics.iter().all(|m| m.standing != Standing::Missed)
            && self.metrics.iter().any(|m| m.standing == Standing::AtTarget)
    }

    /// The metric with the least headroom relative to its target, `(metric, margin)`.
    pub fn binding(&self) -> Option<(Metric, f64)> {
        self.metrics
            .iter()
            .filter_map(|m| m.margin.map(|g| (m.metric, g, g / m.target)))
            .min_by(|a, b| a.2.total_cmp(&b.2))
            .map(|(m, g, _)| (m, g))
    }
}

/// The resolution record of `load`'s step `step` among `resolution`, if any: the one lookup of
/// the verdict, the report and the data profiles.
pub fn resolution_of<'a>(resolution: &'a [StepResolution], load: &str, step: usize) -> Option<&'a StepResolution> {
    resolution.iter().find(|r| r.load == load && r.step == step)
}

/// Whether `m` was built, has an accuracy figure at every step and a latency: only such a
/// configuration can be named nearest to a target.
pub fn complete(m: &MethodResult) -> bool {
    m.build.is_some()
        && m.summary.steps_total > 0
        && m.summary.steps_evaluated == m.summary.steps_total
        && m.timing.as_ref().is_some_and(|t| t.latency.is_some())
}

/// Whether `m` is [`complete`] without a failed step (inverted triangles, an error above the
/// failure threshold) or a failed update: only such a configuration is judged against the
/// targets.
pub fn judged(m: &MethodResult) -> bool {
    complete(m) && m.loads.iter().all(|l| l.steps.iter().all(|s| s.failure.is_none())) && m.timing.as_ref().is_some_and(|t| t.failed == 0)
}

/// Whether `error` meets `target` at a step whose reference resolution is `resolution`.
pub fn step_meets(error: f64, target: f64, resolution: f64) -> bool {
    error < target - resolution
}

/// One metric of `m` against `target` over its steps, with the reference's `resolution`.
pub fn metric_margin(m: &MethodResult, metric: Metric, target: f64, resolution: &[StepResolution]) -> MetricMargin {
    let mut worst: Option<(f64, f64)> = None;
    let mut margin = f64::INFINITY;
    let mut missing = false;
    let mut standing = Standing::Met;
    for l in &m.loads {
        let indent = l.kind == "indent";
        if !metric.applies(indent) {
            continue;
        }
        for s in &l.steps {
            let res = metric.resolution(resolution_of(resolution, &l.load, s.step));
            let Some(e) = metric.value(s) else {
                // The stiffness has no figure where the reference's secant is zero: only a
                // step whose field was evaluated and still has no value of the metric counts
                // as missing.
                if !(metric == Metric::Stiffness && s.field.is_some()) {
                    missing = true;
                }
                continue;
            };
            if worst.is_none_or(|(w, _)| e > w) {
                worst = Some((e, res));
            }
            margin = margin.min(target - e - res);
            let informative = !s.uninformative.iter().any(|u| u == metric.column());
            if !informative || !e.is_finite() || e > target + res {
                standing = Standing::Missed;
            } else if !step_meets(e, target, res) && standing == Standing::Met {
                standing = Standing::AtTarget;
            }
        }
    }
    if missing || worst.is_none() {
        standing = Standing::Missed;
    }
    MetricMargin {
        metric,
        target,
        worst: worst.filter(|_| !missing).map(|w| w.0),
        worst_resolution: worst.map_or(0.0, |w| w.1),
        margin: (!missing && margin.is_finite()).then_some(margin),
        standing,
    }
}

/// `m` against `use_`.
pub fn assess(m: &MethodResult, use_: Use, targets: &Targets, budgets: &Budgets, resolution: &[StepResolution]) -> Assessment {
    let p999 = m.summary.p999_update;
    Assessment {
        label: m.label.clone(),
        judged: judged(m),
        p999,
        within_budget: p999.is_some_and(|t| t <= budgets.of(use_)),
        metrics: use_.metrics().iter().map(|&k| metric_margin(m, k, targets.of(k), resolution)).collect(),
    }
}

/// p99.9 update times within this factor of the smallest count as equal in the verdict: between
/// six reruns of the suite on one machine a configuration's median moved by up to 1.8 times and
/// its p99 by up to 2.9 times (`crates/regression/timing_band.json`), so a smaller difference
/// of p99.9 says nothing about which configuration is cheaper.
pub const TIMING_TIE: f64 = 3.0;

/// What the verdict ranks a configuration's cost by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostKey {
    /// p99.9 update (s).
    pub p999: f64,
    /// Memory of the precomputed state (bytes).
    pub memory: usize,
    /// Precompute (s).
    pub precompute: f64,
    /// Counted floating-point operations per update (mean; infinite when not counted): the
    /// tie's last criterion, the one no machine changes.
    pub flops: f64,
}

impl CostKey {
    /// The cost of `m` (missing figures rank last).
    pub fn of(m: &MethodResult) -> CostKey {
        CostKey {
            p999: m.summary.p999_update.unwrap_or(f64::INFINITY),
            memory: m.build.map_or(usize::MAX, |b| b.memory_bytes),
            precompute: m.build.map_or(f64::INFINITY, |b| b.seconds),
            flops: m.timing.as_ref().and_then(|t| t.work).map_or(f64::INFINITY, |w| w.flops_mean),
        }
    }
}

/// Precompute times below this (s) are not told apart by the verdict: a user does not wait for
/// them, and timing them is noise (the half-space's 12 to 53 us between two configurations of
/// identical work).
pub const PRECOMPUTE_FLOOR: f64 = 0.01;

/// The precompute as the verdict compares it: 0 below [`PRECOMPUTE_FLOOR`], else its
/// half-decade (10 ms to 31.6 ms is 1, 31.6 ms to 100 ms 2, ...), so that two runs of one
/// configuration on a loaded machine rarely rank it differently.
pub fn precompute_class(seconds: f64) -> i64 {
    if !seconds.is_finite() {
        i64::MAX
    } else if seconds < PRECOMPUTE_FLOOR {
        0
    } else {
        1 + (2.0 * (seconds / PRECOMPUTE_FLOOR).log10()).floor() as i64
    }
}

/// p99.9 update times within this share of a use's budget count as equal in the verdict: the
/// whole budget, so that time is the use's constraint and does not rank the configurations that
/// keep to it. Between three quiet runs of the suite on the 2-core machine (revisions differing
/// only in this rule), `halfspace/hertz`'s p99.9 on `two_square_holes` was 123, 209 and 129 us,
/// and `frame/contact`'s on `one_square_hole` 217 and 362 us in the last two: a tie at a quarter
/// of the budget (250 us) took it into the hand's verdict in one run and would have left it out
/// in the next, and a
/// threefold tie around the fastest has the same kind of edge. An order by time inside the
/// budget would not survive another job running. Where the p99.9 lies near the budget itself (the
/// mass-spring networks at 7 mm), whether it keeps to it is the machine's answer; no
/// such configuration meets an accuracy target of the suite.
pub const BUDGET_SHARE_TIE: f64 = 1.0;

/// The order of `keys` from the cheapest for a use whose budget is `budget` (s): the
/// configurations whose p99.9 is within [`TIMING_TIE`] of the smallest, or below
/// [`BUDGET_SHARE_TIE`] of the budget, are tied on time and come first, ordered by memory, then
/// by precompute class ([`precompute_class`]), then by counted flops per update (fewer first;
/// uncounted last), then in the given order (the registry's), since
/// inside the tie neither p99.9 nor a precompute of the same class says which is cheaper; the
/// others follow by p99.9, then precompute.
pub fn rank_by_cost(keys: &[CostKey], budget: f64) -> Vec<usize> {
    let fastest = keys.iter().map(|k| k.p999).fold(f64::INFINITY, f64::min);
    let bar = (TIMING_TIE * fastest).max(BUDGET_SHARE_TIE * budget);
    let tied = |k: &CostKey| k.p999.is_finite() && k.p999 <= bar;
    let mut order: Vec<usize> = (0..keys.len()).collect();
    // A stable sort: equal keys keep the given order.
    order.sort_by(|&a, &b| {
        let (ka, kb) = (&keys[a], &keys[b]);
        match (tied(ka), tied(kb)) {
            (true, false) => std::cmp::Ordering::Less,
            (false, true) => std::cmp::Ordering::Greater,
            (true, true) => ka
                .memory
                .cmp(&kb.memory)
                .then(precompute_class(ka.precompute).cmp(&precompute_class(kb.precompute)))
                .then(ka.flops.total_cmp(&kb.flops)),
            (false, false) => ka.p999.total_cmp(&kb.p999).then(ka.precompute.total_cmp(&kb.precompute)),
        }
    });
    order
}

/// The configuration nearest to one metric's target when none meets the use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nearest {
    /// The metric.
    pub metric: Metric,
    /// `family/config`.
    pub label: String,
    /// Its worst error over the steps.
    pub worst: f64,
    /// The reference's resolution at that step.
    pub resolution: f64,
    /// Other configurations whose worst error is within the resolution of it (tied; the
    /// cheaper was named).
    pub tied_with: Vec<String>,
}

/// The verdict of one use on one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// The use.
    #[serde(rename = "use")]
    pub use_: Use,
    /// Its p99.9 budget (s).
    pub budget: f64,
    /// The targets (the use's metrics only are judged).
    pub targets: Targets,
    /// The cheapest configuration meeting every target of the use, with its margins.
    pub chosen: Option<Assessment>,
    /// The next cheapest meeting them.
    pub runner_up: Option<Assessment>,
    /// Configurations meeting them, cheapest first.
    pub meeting: Vec<String>,
    /// Configurations that would meet them but for a metric at its target within the
    /// reference's resolution.
    pub at_target: Vec<String>,
    /// Configurations judged (built, a figure at every step, no failure, timed).
    pub judged: usize,
    /// Per metric of the use: the configuration with the smallest worst error among the
    /// complete ones that beat predicting no motion on its mean (failures allowed), ties within
    /// the resolution going to the cheaper; `None` where none beats it.
    pub nearest: Vec<(Metric, Option<Nearest>)>,
}

/// The verdict of `use_` over `methods` (one scene's configurations), against `targets` and
/// `budgets` with the reference's `resolution` (see the module documentation).
pub fn decide(methods: &[MethodResult], use_: Use, targets: &Targets, budgets: &Budgets, resolution: &[StepResolution]) -> Verdict {
    let assessed: Vec<Assessment> = methods.iter().map(|m| assess(m, use_, targets, budgets, resolution)).collect();
    let meeting: Vec<usize> = (0..methods.len()).filter(|&i| assessed[i].meets()).collect();
    let keys: Vec<CostKey> = meeting.iter().map(|&i| CostKey::of(&methods[i])).collect();
    let ranked: Vec<usize> = rank_by_cost(&keys, budgets.of(use_)).into_iter().map(|k| meeting[k]).collect();
    let nearest = use_.metrics().iter().map(|&metric| (metric, nearest(methods, &assessed, metric, budgets.of(use_)))).collect();
    Verdict {
        use_,
        budget: budgets.of(use_),
        targets: *targets,
        chosen: ranked.first().map(|&i| assessed[i].clone()),
        runner_up: ranked.get(1).map(|&i| assessed[i].clone()),
        meeting: ranked.iter().map(|&i| methods[i].label.clone()).collect(),
        at_target: (0..methods.len()).filter(|&i| assessed[i].at_target()).map(|i| methods[i].label.clone()).collect(),
        judged: assessed.iter().filter(|a| a.judged).count(),
        nearest,
    }
}

/// The three verdicts ([`Use::ALL`]) of one scene.
pub fn decide_all(methods: &[MethodResult], targets: &Targets, budgets: &Budgets, resolution: &[StepResolution]) -> Vec<Verdict> {
    Use::ALL.iter().map(|&u| decide(methods, u, targets, budgets, resolution)).collect()
}

/// The nearest configuration on `metric`: the smallest worst error among the [`complete`]
/// configurations whose mean beats predicting no motion; every configuration whose worst error
/// is within the leader's resolution of it is tied, and the cheapest of the tied is named.
fn nearest(methods: &[MethodResult], assessed: &[Assessment], metric: Metric, budget: f64) -> Option<Nearest> {
    let mean_flag = format!("{}_mean", metric.column());
    let pool: Vec<(usize, f64, f64)> = methods
        .iter()
        .enumerate()
        .filter(|(_, m)| complete(m) && !m.summary.uninformative.contains(&mean_flag))
        .filter_map(|(i, _)| {
            let mm = assessed[i].metrics.iter().find(|x| x.metric == metric)?;
            mm.worst.filter(|w| w.is_finite()).map(|w| (i, w, mm.worst_resolution))
        })
        .collect();
    let &(_, best, best_res) = pool.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let tied: Vec<usize> = pool.iter().filter(|(_, w, r)| *w - best <= best_res.max(*r)).map(|p| p.0).collect();
    let keys: Vec<CostKey> = tied.iter().map(|&i| CostKey::of(&methods[i])).collect();
    let order = rank_by_cost(&keys, budget);
    let named = tied[order[0]];
    let (_, worst, resolution) = *pool.iter().find(|p| p.0 == named).expect("named from the pool");
    Some(Nearest {
        metric,
        label: methods[named].label.clone(),
        worst,
        resolution,
        tied_with: order[1..].iter().map(|&k| methods[tied[k]].label.clone()).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// p99.9 times within the timing noise are a tie, decided by memory, then precompute; a
    /// configuration beyond the noise never wins on memory.
    #[test]
    fn verdict_ties_within_the_timing_noise_go_to_the_smaller_precompute() {
        let k = |p999: f64, mb: usize, s: f64| CostKey { p999: p999 * 1e-6, memory: mb << 20, precompute: s, flops: f64::INFINITY };
        // 60 and 100 us are tied (within 3x of 60): the 5 MB one wins; 400 us is out.
        let order = rank_by_cost(&[k(100.0, 40, 3.4), k(60.0, 5, 0.5), k(400.0, 1, 0.01)], 0.0);
        assert_eq!(order, vec![1, 0, 2]);
        // Equal memory: the smaller precompute class, whatever the p99.9 inside the tie.
        let order = rank_by_cost(&[k(50.0, 5, 1.5), k(90.0, 5, 0.1)], 0.0);
        assert_eq!(order, vec![1, 0]);
        // Precomputes below 10 ms, or of one half-decade, are equal: the given order decides,
        // not the noise of the p99.9 or of a 12 vs 53 us precompute.
        let order = rank_by_cost(&[k(108.0, 5, 53e-6), k(102.0, 5, 12e-6)], 0.0);
        assert_eq!(order, vec![0, 1]);
        let order = rank_by_cost(&[k(80.0, 5, 2.1), k(50.0, 5, 1.7)], 0.0);
        assert_eq!(order, vec![0, 1]);
        // With memory and precompute class equal, the counted flops per update decide (fewer
        // first, uncounted last), not the given order.
        let c = |flops: f64| CostKey { flops, ..k(80.0, 5, 2.1) };
        assert_eq!(rank_by_cost(&[c(5e4), c(2e3), c(f64::INFINITY)], 0.0), vec![1, 0, 2]);
        // ... but never before memory.
        assert_eq!(rank_by_cost(&[c(10.0), CostKey { flops: 1e9, ..k(80.0, 1, 2.1) }], 0.0), vec![1, 0]);
        assert_eq!((precompute_class(0.009), precompute_class(0.011), precompute_class(0.05), precompute_class(1.7), precompute_class(2.1)), (0, 1, 2, 5, 5));
        // Outside the tie the p99.9 decides, not the memory.
        let order = rank_by_cost(&[k(1000.0, 1, 0.1), k(100.0, 40, 9.0)], 0.0);
        assert_eq!(order, vec![1, 0]);
        // A configuration without a latency is last.
        let order = rank_by_cost(&[k(f64::INFINITY, 1, 0.1), k(100.0, 40, 9.0)], 0.0);
        assert_eq!(order, vec![1, 0]);
        // Within a 1 ms budget every p99.9 is tied: 37 and 900 us go by memory.
        let order = rank_by_cost(&[k(37.0, 5, 0.4), k(900.0, 1, 1e-5)], 1e-3);
        assert_eq!(order, vec![1, 0]);
        // ... and beyond it (here: more than three times the fastest) the p99.9 decides again.
        let order = rank_by_cost(&[k(37.0, 5, 0.4), k(1200.0, 1, 1e-5)], 1e-3);
        assert_eq!(order, vec![0, 1]);
    }


    use crate::result::{BuildCost, LoadResult, Summary};
    use crate::timing::Timing;
    use skelbench_metrics::resolution::Basis;
    use skelbench_metrics::{FieldError, Latency};

    /// An indentation of three steps with the errors `(field, dent, force, stiffness)` per step.
    fn method(label: &str, p999: f64, memory_mb: usize, errors: &[(f64, f64, f64, f64)]) -> MethodResult {
        let steps: Vec<StepResult> = errors
            .iter()
            .enumerate()
            .map(|(i, &(field, dent, force, stiffness))| StepResult {
                step: i,
                depth: Some(1e-3 * (i + 1) as f64),
                field: Some(FieldError {
                    rel_l2: field,
                    dent_rel_l2: dent,
                    far_rel_l2: field,
                    dent_vertices: 1,
                    max: field,
                    max_vertex: 0,
                    contact: None,
                    contact_vertex: None,
                    rms_over_peak: field,
                    peak: 1e-3,
                }),
                anchor_error: Some(0.0),
                anchors: Vec::new(),
                force: Some([0.0, 0.0, 1.0]),
                reference_force: [0.0, 0.0, 1.0],
                force_error: Some(force),
                stiffness_error: Some(stiffness),
                uninformative: Vec::new(),
                inverted_triangles: 0,
                settle_ticks: None,
                failure: None,
            })
            .collect();
        let latency = Latency { updates: 1000, median: p999 / 2.0, p99: p999, p999, max: p999, mean: p999 / 2.0, rate: 2.0 / p999, over_budget: 0 };
        let (family, config) = label.split_once('/').unwrap();
        MethodResult {
            label: label.into(),
            family: family.into(),
            config: config.into(),
            build: Some(BuildCost { seconds: 1.0, memory_bytes: memory_mb << 20, heap_retained_bytes: None, heap_peak_bytes: None, work: None }),
            loads: vec![LoadResult { load: "indent_center".into(), kind: "indent".into(), role: crate::result::Role::None, steps, vertices_file: None }],
            force_curves: Vec::new(),
            timing: Some(Timing { latency: Some(latency), timed: 1000, trajectory: 1000, warmup: 0, prefix: None, moves: 0, failed: 0, first_failure: None, rounds: 1, intervals: None, work: None }),
            failures: Vec::new(),
            summary: Summary { steps_evaluated: errors.len(), steps_total: errors.len(), p999_update: Some(p999), ..Summary::default() },
            outside: None,
        }
    }

    /// The same resolution of every metric at every step of `indent_center`.
    fn resolution(steps: usize, r: f64) -> Vec<StepResolution> {
        (0..steps)
            .map(|i| StepResolution {
                load: "indent_center".into(),
                step: i,
                depth: Some(1e-3 * (i + 1) as f64),
                rel_l2: r,
                dent_rel_l2: r,
                basis: Basis::PerVertex,
                force: Some(r),
                stiffness: Some(r),
            })
            .collect()
    }

    /// A target is met only below it by more than the resolution; within the resolution of it
    /// the configuration is "at the target", not chosen.
    #[test]
    fn a_target_is_met_only_beyond_the_resolution() {
        let res = resolution(3, 0.005);
        let ok = (0.05, 0.05, 0.01, 0.05);
        // Force 6.7 %: below the 7 % target, but by less than the 0.5 % resolution.
        let near = method("b/near", 1e-4, 1, &[ok, ok, (0.05, 0.05, 0.067, 0.05)]);
        let clear = method("c/clear", 1e-4, 2, &[ok, ok, (0.05, 0.05, 0.064, 0.05)]);
        let v = decide(&[near.clone(), clear.clone()], Use::Hand, &Targets::default(), &Budgets::default(), &res);
        println!("hand: chosen {:?}, at target {:?}", v.chosen.as_ref().map(|c| &c.label), v.at_target);
        assert_eq!(v.chosen.as_ref().map(|c| c.label.as_str()), Some("c/clear"));
        assert_eq!(v.at_target, vec!["b/near".to_string()]);
        let force = &v.chosen.unwrap().metrics[0];
        assert_eq!(force.metric, Metric::Force);
        // Margin: 7 % - 6.4 % - 0.5 % = 0.1 points.
        assert!((force.margin.unwrap() - 0.001).abs() < 1e-12, "{:?}", force.margin);
        // With an exact reference both meet and the cheaper (1 MB) is chosen.
        let v = decide(&[near, clear], Use::Hand, &Targets::default(), &Budgets::default(), &resolution(3, 0.0));
        assert_eq!(v.chosen.map(|c| c.label), Some("b/near".into()));
        assert_eq!(v.runner_up.map(|c| c.label), Some("c/clear".into()));
    }

    /// Two configurations whose errors differ by less than the reference's resolution are not
    /// ranked by accuracy: the nearest named is the cheaper of the two.
    #[test]
    fn configurations_within_the_resolution_tie_and_the_cheaper_is_named() {
        let res = resolution(3, 0.01);
        // Field worst 12 % and 12.5 % (0.5 points apart, resolution 1 %): neither meets 10 %.
        let accurate = method("a/accurate", 5e-4, 40, &[(0.12, 0.1, 0.01, 0.02); 3]);
        let cheap = method("z/cheap", 2e-4, 1, &[(0.125, 0.1, 0.01, 0.02); 3]);
        let v = decide(&[accurate.clone(), cheap.clone()], Use::Eye, &Targets::default(), &Budgets::default(), &res);
        assert!(v.chosen.is_none());
        let (metric, nearest) = &v.nearest[0];
        let nearest = nearest.as_ref().unwrap();
        println!("eye: none; nearest on {}: {} (worst {}), tied with {:?}", metric.name(), nearest.label, nearest.worst, nearest.tied_with);
        assert_eq!((*metric, nearest.label.as_str()), (Metric::Field, "z/cheap"));
        assert_eq!(nearest.tied_with, vec!["a/accurate".to_string()]);
        // Beyond the resolution the more accurate one is nearest.
        let v = decide(&[accurate, cheap], Use::Eye, &Targets::default(), &Budgets::default(), &resolution(3, 0.001));
        let nearest = v.nearest[0].1.as_ref().unwrap();
        assert_eq!(nearest.label, "a/accurate");
        assert!(nearest.tied_with.is_empty());
    }

    /// A use that no configuration meets gives "none" and names the nearest per metric; each
    /// use judges its own metrics and its own budget.
    #[test]
    fn each_use_judges_its_own_metrics_and_budget() {
        let res = resolution(3, 0.001);
        // Good force, poor field, fast: the hand's, not the eye's.
        let halfspace = method("halfspace/hertz", 1e-4, 1, &[(0.5, 0.04, 0.01, 0.02); 3]);
        // Good field, poor force, 5 ms: the eye's (within 16.7 ms), too slow for the hand.
        let slow = method("fem/fine", 5e-3, 100, &[(0.03, 0.03, 0.3, 0.4); 3]);
        let v = decide_all(&[halfspace, slow], &Targets::default(), &Budgets::default(), &res);
        let chosen: Vec<Option<&str>> = v.iter().map(|v| v.chosen.as_ref().map(|c| c.label.as_str())).collect();
        println!("hand / eye / both: {chosen:?}");
        assert_eq!(chosen, vec![Some("halfspace/hertz"), Some("fem/fine"), None]);
        let both = &v[2];
        let named: Vec<(&str, &str)> = both.nearest.iter().map(|(m, n)| (m.name(), n.as_ref().unwrap().label.as_str())).collect();
        assert_eq!(named, vec![("field", "fem/fine"), ("dent", "fem/fine"), ("force", "halfspace/hertz"), ("stiffness", "halfspace/hertz")]);
        // A budget flag moves the eye's verdict: at 1 ms the slow model is out.
        let mut budgets = Budgets::default();
        budgets.set("eye", 1e-3).unwrap();
        let v = decide(&[method("fem/fine", 5e-3, 100, &[(0.03, 0.03, 0.3, 0.4); 3])], Use::Eye, &Targets::default(), &budgets, &res);
        assert!(v.chosen.is_none());
        assert!(budgets.set("ear", 1.0).is_err() && budgets.set("eye", 0.0).is_err());
    }

    /// No better than predicting no motion on a metric of the use at some step: not chosen,
    /// whatever the target.
    #[test]
    fn an_uninformative_step_is_never_chosen() {
        let mut zero = method("zero/field", 1e-7, 0, &[(1.0, 1.0, 1.0, 1.0); 3]);
        for s in &mut zero.loads[0].steps {
            s.uninformative = vec!["rel_l2".into(), "dent_rel_l2".into(), "force_error".into(), "stiffness_error".into()];
        }
        let mut loose = Targets::default();
        for name in Targets::NAMES {
            loose.set(name, 10.0).unwrap();
        }
        for v in decide_all(&[zero], &loose, &Budgets::default(), &resolution(3, 0.0)) {
            assert!(v.chosen.is_none(), "{:?} chose {:?}", v.use_, v.chosen);
        }
    }
}
