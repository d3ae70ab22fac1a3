//! The timed stage of a scene ([`time_rounds`]): every configuration built and measured for
//! accuracy is timed over the scripted trajectory in rounds interleaved across the
//! configurations (round 1 of each, then round 2 of each, ...), so that a burst of load on the
//! machine falls on all of them alike, on one thread pinned to one core ([`crate::pin`]) while
//! nothing else of the run works; the machine's CPU time is metered meanwhile
//! ([`crate::load`]).

use crate::guard::guarded;
use crate::load::LoadMeter;
use crate::pin::Pinned;
use crate::result::{Failure, Stage};
use crate::stages::{Context, Measured};
use crate::timing::Rounds;

/// Times every configuration of `measured` that built, in `cx.settings.trajectory.rounds`
/// rounds over its timed updates (the whole trajectory, or its declared prefix), each round
/// preceded by its warm-up; each method starts from its rest state ([`skelbench_method::Method::reset`]).
/// A panic ends that configuration's timing (recorded as a failure of the `trajectory`
/// stage, its rounds so far kept out); failed updates are counted and recorded. `meter`, if
/// given, meters the stage. Returns the core the stage ran on, if it was pinned.
pub fn time_rounds(cx: &Context, measured: &mut [Measured], meter: Option<&mut LoadMeter>) -> Option<usize> {
    let spec = &cx.settings.trajectory;
    struct Plan {
        segments: Vec<std::ops::Range<usize>>,
        warmup: usize,
        rounds: Option<Rounds>,
    }
    let mut plans: Vec<Option<Plan>> = measured
        .iter()
        .map(|m| {
            m.method.as_ref()?;
            let (n, warmup) = spec.plan(m.prefix);
            let n = n.min(cx.path.len());
            Some(Plan { segments: spec.segments(n), warmup, rounds: Some(Rounds::new(cx.path.len(), m.prefix)) })
        })
        .collect();
    for m in measured.iter_mut() {
        if let Some(method) = m.method.as_mut() {
            method.reset();
        }
    }
    let pinned = Pinned::one_core();
    let mut meter = meter;
    if let Some(meter) = meter.as_deref_mut() {
        meter.start();
    }
    let most = plans.iter().flatten().map(|p| p.segments.len()).max().unwrap_or(0);
    for round in 0..most {
        for (m, plan) in measured.iter_mut().zip(plans.iter_mut()) {
            let (Some(method), Some(plan)) = (m.method.as_mut(), plan.as_mut()) else { continue };
            let (Some(segment), Some(rounds)) = (plan.segments.get(round).cloned(), plan.rounds.as_mut()) else { continue };
            let warmup = plan.warmup;
            if let Err(cause) = guarded(|| rounds.run(method.as_mut(), cx.path, segment, warmup)) {
                plan.rounds = None;
                m.result.failures.push(Failure::new(&cx.scene.name, &m.result.label, Stage::Trajectory, None, None, cause));
            }
        }
    }
    if let Some(meter) = meter {
        meter.stop();
    }
    let core = pinned.core();
    drop(pinned);
    for (m, plan) in measured.iter_mut().zip(plans) {
        let Some(rounds) = plan.and_then(|p| p.rounds) else { continue };
        let t = rounds.finish();
        if t.failed > 0 {
            let cause = format!("{} of {} timed updates failed; first: {}", t.failed, t.timed, t.first_failure.clone().unwrap_or_default());
            m.result.failures.push(Failure::new(&cx.scene.name, &m.result.label, Stage::Trajectory, None, None, cause));
        }
        m.result.timing = Some(t);
    }
    core
}
