//! The summary of one configuration on one scene ([`summarize`]): the means and maxima over
//! its load steps, and the metrics on which its mean is no better than predicting no motion.

use std::collections::BTreeMap;

use skelbench_metrics::FieldError;
use skelbench_scene::{Load, Reference};

use crate::result::{LoadResult, MethodResult, NoModel, Role, StepMetric, StepResult, Summary};

/// The mean of `xs`, `None` if empty.
pub fn mean(xs: impl Iterator<Item = f64>) -> Option<f64> {
    let (s, n) = xs.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    (n > 0).then(|| s / n as f64)
}

/// The means, maxima and "uninformative" flags of `mr` over its steps, against the no-model
/// values `no_model` of the same steps; `cases` gives the steps with a reference.
pub fn summarize(mr: &MethodResult, cases: &[(&Load, &Reference)], no_model: &[NoModel]) -> Summary {
    let steps: Vec<(&LoadResult, &StepResult)> = mr.loads.iter().flat_map(|l| l.steps.iter().map(move |s| (l, s))).collect();
    let fields: Vec<(&LoadResult, &StepResult, FieldError)> = steps.iter().filter_map(|(l, s)| s.field.map(|f| (*l, *s, f))).collect();
    let held: Vec<&StepResult> = mr.loads.iter().filter(|l| l.role == Role::HeldOut).flat_map(|l| l.steps.iter()).collect();
    let worst = |xs: Vec<f64>| xs.into_iter().reduce(f64::max);
    let zero_of = |l: &LoadResult, s: &StepResult| no_model.iter().find(|z| z.load == l.load && z.step == s.step);
    // Each summary metric: (name, the method's values, the no-model values over the same steps).
    type Getter = fn(&StepResult, &FieldError) -> Option<f64>;
    type ZeroGetter = fn(&NoModel) -> Option<f64>;
    let specs: [(StepMetric, Getter, ZeroGetter); 8] = [
        (StepMetric::RelL2, |_, f| Some(f.rel_l2), |z| Some(z.field.rel_l2)),
        (StepMetric::DentRelL2, |_, f| Some(f.dent_rel_l2), |z| Some(z.field.dent_rel_l2)),
        (StepMetric::FarRelL2, |_, f| Some(f.far_rel_l2), |z| Some(z.field.far_rel_l2)),
        (StepMetric::MaxError, |_, f| Some(f.max), |z| Some(z.field.max)),
        (StepMetric::ContactError, |_, f| f.contact, |z| z.field.contact),
        (StepMetric::AnchorError, |s, _| s.anchor_error, |z| Some(z.anchor_error)),
        (StepMetric::ForceError, |s, _| s.force_error, |z| z.force_error),
        (StepMetric::StiffnessError, |s, _| s.stiffness_error, |z| z.stiffness_error),
    ];
    let mut means = BTreeMap::new();
    let mut uninformative = Vec::new();
    for (metric, get, zget) in specs {
        let pairs: Vec<(f64, Option<f64>)> =
            fields.iter().filter_map(|(l, s, f)| get(s, f).map(|v| (v, zero_of(l, s).and_then(zget)))).collect();
        let m = mean(pairs.iter().map(|p| p.0));
        let zm = if pairs.iter().all(|p| p.1.is_some()) { mean(pairs.iter().filter_map(|p| p.1)) } else { None };
        if let (Some(m), Some(z)) = (m, zm) {
            if !(m < z * (1.0 - 1e-12)) {
                uninformative.push(metric.mean_flag());
            }
        }
        means.insert(metric, (m, worst(pairs.iter().map(|p| p.0).collect())));
    }
    let latency = mr.timing.as_ref().and_then(|t| t.latency);
    Summary {
        steps_evaluated: fields.len(),
        steps_total: cases.iter().map(|(_, r)| r.steps.len()).sum(),
        rel_l2_mean: means[&StepMetric::RelL2].0,
        rel_l2_worst: means[&StepMetric::RelL2].1,
        dent_rel_l2_mean: means[&StepMetric::DentRelL2].0,
        dent_rel_l2_worst: means[&StepMetric::DentRelL2].1,
        far_rel_l2_mean: means[&StepMetric::FarRelL2].0,
        max_error_mean: means[&StepMetric::MaxError].0,
        contact_error_mean: means[&StepMetric::ContactError].0,
        anchor_mean: means[&StepMetric::AnchorError].0,
        force_error_mean: means[&StepMetric::ForceError].0,
        force_error_worst: means[&StepMetric::ForceError].1,
        stiffness_error_mean: means[&StepMetric::StiffnessError].0,
        stiffness_error_worst: means[&StepMetric::StiffnessError].1,
        rms_over_peak_mean: mean(fields.iter().map(|(_, _, f)| f.rms_over_peak)),
        median_update: latency.map(|l| l.median),
        p999_update: latency.map(|l| l.p999),
        held_out_rel_l2: mean(held.iter().filter_map(|s| s.field.map(|v| v.rel_l2))),
        held_out_force_error: mean(held.iter().filter_map(|s| s.force_error)),
        uninformative,
    }
}
