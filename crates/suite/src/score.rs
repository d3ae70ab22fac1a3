//! The scoring of one method's answers on one load case against the reference: the per-step
//! field, anchor, force and stiffness errors, the failures (non-finite output, wrong vertex
//! count, inverted triangles, an error above the failure threshold) and the "uninformative"
//! flags against predicting no motion. [`crate::engine::run`] scores every method through it,
//! and `skelbench score` scores a displacement file written by any tool through it, so that a
//! metric is computed in one place only.

use nalgebra::Vector3;
use skelbench_scene::{Load, LoadKind, Reference, RenderMesh, Scene};

use skelbench_metrics::resolution::{self, StepResolution};
use skelbench_metrics::{self as metrics, FieldError};
use crate::result::{Failure, LoadResult, NoModel, Role, Stage, StepMetric, StepResult};

/// A method's static answer at one load step: its force (N), its displacement of every render
/// vertex (m) and, for a time-stepped method, the ticks it took to come to rest; or why it gave
/// none.
pub type Answer = Result<(Vector3<f64>, Vec<Vector3<f64>>, Option<usize>), String>;

/// `(step, depth m, force N, displacements m)` of one step with a field error.
pub type ScoredField = (usize, Option<f64>, Vector3<f64>, Vec<Vector3<f64>>);

/// The scored answers of one load case.
#[derive(Debug, Clone)]
pub struct ScoredLoad {
    /// The per-step results, stiffness errors and "uninformative" flags included.
    pub result: LoadResult,
    /// Every failure, in step order.
    pub failures: Vec<Failure>,
    /// `(step, depth m, force N, displacements m)` of each step with a field error, in step
    /// order: what the run writes as the per-vertex output.
    pub fields: Vec<ScoredField>,
}

/// What scoring needs of one scene: its render mesh's vertex areas and feature vertices, the
/// failure threshold, and what predicting no motion scores at every reference step.
pub struct Scorer<'a> {
    scene: &'a Scene,
    mesh: &'a RenderMesh,
    /// `a_v`, a third of the area of each render triangle that has `v` as a corner (m^2).
    areas: Vec<f64>,
    /// `(feature index, vertex, kind, hole)` of every feature point of the render mesh.
    anchors: Vec<(usize, usize, String, Option<usize>)>,
    /// Relative L2 field error above which a step is a failure.
    fail_above: f64,
    /// What predicting no motion (and no force) scores at every step of `cases` whose
    /// reference moves, in case and step order.
    pub no_model: Vec<NoModel>,
    /// The reference's resolution of every metric at the same steps
    /// ([`skelbench_metrics::resolution`]).
    pub resolution: Vec<StepResolution>,
}

impl<'a> Scorer<'a> {
    /// The scorer of `scene` on its render mesh `mesh`, for the load cases `cases` (each with
    /// its reference), with the failure threshold `fail_above` on the relative L2 field error.
    pub fn new(scene: &'a Scene, mesh: &'a RenderMesh, cases: &[(&Load, &Reference)], fail_above: f64) -> Scorer<'a> {
        let anchors = mesh.features.iter().enumerate().map(|(i, f)| (i, f.vertex, f.kind.name().to_owned(), f.hole)).collect();
        let areas = metrics::vertex_areas(&mesh.vertices, &mesh.triangles);
        let mut scorer = Scorer { scene, mesh, areas, anchors, fail_above, no_model: Vec::new(), resolution: Vec::new() };
        for (load, reference) in cases {
            scorer.resolution.extend(resolution_of(load, reference, &scorer.areas));
            let contact = mesh.load_point_vertex(&load.name);
            let indent = matches!(load.kind, LoadKind::Indent { .. });
            for (s, rstep) in reference.steps.iter().enumerate() {
                let zero = vec![Vector3::zeros(); rstep.displacement.len()];
                if rstep.displacement.len() != scorer.areas.len() || metrics::peak(&rstep.displacement) <= 0.0 {
                    continue;
                }
                let table = metrics::anchor_table(&zero, &rstep.displacement, &scorer.anchors);
                scorer.no_model.push(NoModel {
                    load: load.name.clone(),
                    step: s,
                    depth: rstep.depth,
                    field: FieldError::no_model(&rstep.displacement, &scorer.areas, contact),
                    anchor_error: metrics::anchor_error(&table),
                    force_error: indent.then(|| metrics::force_error(&Vector3::zeros(), &rstep.force)),
                    stiffness_error: indent.then_some(1.0),
                });
            }
        }
        scorer
    }

    /// Scores `answers` (one per step of `reference`, in step order) of the method `label` on
    /// `load`, with the role `role` (`train`, `held-out` or `-`): per step the field error,
    /// the anchor table, the force error (indent steps), then the secant stiffness errors over
    /// the depth intervals and the metrics on which a step is no better than no motion.
    pub fn score_load(&self, load: &Load, reference: &Reference, label: &str, role: Role, answers: Vec<Answer>) -> ScoredLoad {
        let mut lr = LoadResult { load: load.name.clone(), kind: load.kind.name().into(), role, steps: Vec::new(), vertices_file: None };
        let mut failures = Vec::new();
        let mut fields = Vec::new();
        let mut fail = |stage: Stage, step: usize, cause: &str| failures.push(Failure::new(&self.scene.name, label, stage, Some(&load.name), Some(step), cause));
        let contact = self.mesh.load_point_vertex(&load.name);
        for ((s, rstep), answer) in reference.steps.iter().enumerate().zip(answers) {
            let mut sr = StepResult {
                step: s,
                depth: rstep.depth,
                field: None,
                anchor_error: None,
                anchors: Vec::new(),
                force: None,
                reference_force: [rstep.force.x, rstep.force.y, rstep.force.z],
                force_error: None,
                stiffness_error: None,
                uninformative: Vec::new(),
                inverted_triangles: 0,
                settle_ticks: None,
                failure: None,
            };
            match answer {
                Err(cause) => {
                    fail(Stage::Update, s, &cause);
                    sr.failure = Some(cause);
                }
                Ok((force, u, ticks)) => {
                    sr.settle_ticks = ticks;
                    let refused = if !metrics::all_finite(&u) || !force.iter().all(|x| x.is_finite()) {
                        Some("non-finite output".to_string())
                    } else if u.len() != rstep.displacement.len() {
                        Some(format!("{} displacements for {} render vertices", u.len(), rstep.displacement.len()))
                    } else if metrics::peak(&rstep.displacement) <= 0.0 {
                        Some("the reference does not move at this step: no relative field error".to_string())
                    } else {
                        None
                    };
                    if let Some(cause) = refused {
                        fail(Stage::Accuracy, s, &cause);
                        sr.failure = Some(cause);
                    } else {
                        let ve = metrics::field_error(&u, &rstep.displacement, &self.areas, contact);
                        let table = metrics::anchor_table(&u, &rstep.displacement, &self.anchors);
                        sr.anchor_error = Some(metrics::anchor_error(&table));
                        sr.anchors = table;
                        sr.force = Some([force.x, force.y, force.z]);
                        if matches!(load.kind, LoadKind::Indent { .. }) {
                            sr.force_error = Some(metrics::force_error(&force, &rstep.force));
                        }
                        sr.inverted_triangles = metrics::inverted_triangles(&self.mesh.vertices, &self.mesh.triangles, &u).len();
                        if sr.inverted_triangles > 0 {
                            let cause = format!("{} inverted surface triangles", sr.inverted_triangles);
                            fail(Stage::Accuracy, s, &cause);
                            sr.failure = Some(cause);
                        }
                        if ve.rel_l2 > self.fail_above {
                            let cause = format!("relative L2 field error {} above the declared threshold {}", ve.rel_l2, self.fail_above);
                            fail(Stage::Accuracy, s, &cause);
                            sr.failure.get_or_insert(cause);
                        }
                        sr.field = Some(ve);
                        fields.push((s, rstep.depth, force, u));
                    }
                }
            }
            lr.steps.push(sr);
        }
        if matches!(load.kind, LoadKind::Indent { .. }) {
            set_stiffness(&mut lr, reference);
        }
        for sr in &mut lr.steps {
            if let Some(z) = self.no_model.iter().find(|z| z.load == load.name && z.step == sr.step) {
                sr.uninformative = step_uninformative(sr, z);
            }
        }
        ScoredLoad { result: lr, failures, fields }
    }
}

/// The reference's resolution of every metric at each step of `load` whose reference moves
/// ([`skelbench_metrics::resolution`]): the field's from the per-vertex estimate (or the
/// max-norm bound where the file has none), the force's the file's `force_rel`, the
/// stiffness's from the levels' forces (the refinement ratio and safety factor of the file,
/// else the pipeline's `sqrt 2` and 1.25).
pub fn resolution_of(load: &Load, reference: &Reference, areas: &[f64]) -> Vec<StepResolution> {
    let est = &reference.error_estimate;
    let ratio = est.ratio.unwrap_or(std::f64::consts::SQRT_2);
    let safety = est.safety_factor.unwrap_or(1.25);
    let indent = matches!(load.kind, LoadKind::Indent { .. });
    // The stiffness intervals run by increasing depth from 0, as the metric's do.
    let mut order: Vec<usize> = (0..reference.steps.len()).collect();
    order.sort_by(|&a, &b| reference.steps[a].depth.unwrap_or(0.0).total_cmp(&reference.steps[b].depth.unwrap_or(0.0)));
    let stiffness = if indent {
        let depths: Vec<f64> = order.iter().map(|&i| reference.steps[i].depth.unwrap_or(0.0)).collect();
        let forces: Vec<Option<&[f64]>> = order.iter().map(|&i| est.steps.get(i).and_then(|e| e.level_forces.as_deref())).collect();
        let by_order = resolution::stiffness_resolution(&depths, &forces, ratio, safety);
        let mut out = vec![None; reference.steps.len()];
        for (k, &i) in order.iter().enumerate() {
            out[i] = by_order[k];
        }
        out
    } else {
        vec![None; reference.steps.len()]
    };
    reference
        .steps
        .iter()
        .enumerate()
        .filter(|(_, r)| r.displacement.len() == areas.len() && metrics::peak(&r.displacement) > 0.0)
        .map(|(s, r)| {
            let e = &est.steps[s];
            let (rel_l2, dent_rel_l2, basis) = resolution::field_resolution(e.displacement_error.as_deref(), e.displacement_max, &r.displacement, areas);
            StepResolution {
                load: load.name.clone(),
                step: s,
                depth: r.depth,
                rel_l2,
                dent_rel_l2,
                basis,
                force: if indent { e.force_rel } else { None },
                stiffness: stiffness[s],
            }
        })
        .collect()
}

/// The secant stiffness errors of an indent load's steps, by increasing depth from 0.
fn set_stiffness(lr: &mut LoadResult, reference: &Reference) {
    let mut order: Vec<usize> = (0..lr.steps.len()).filter(|&i| lr.steps[i].depth.is_some()).collect();
    order.sort_by(|&a, &b| lr.steps[a].depth.unwrap_or(0.0).total_cmp(&lr.steps[b].depth.unwrap_or(0.0)));
    let depths: Vec<f64> = order.iter().map(|&i| lr.steps[i].depth.unwrap_or(0.0)).collect();
    let method: Vec<Option<Vector3<f64>>> =
        order.iter().map(|&i| lr.steps[i].force.filter(|_| lr.steps[i].field.is_some()).map(|f| Vector3::new(f[0], f[1], f[2]))).collect();
    let refs: Vec<Vector3<f64>> = order.iter().map(|&i| reference.steps[lr.steps[i].step].force).collect();
    for (k, e) in metrics::stiffness_errors(&depths, &method, &refs).into_iter().enumerate() {
        lr.steps[order[k]].stiffness_error = e;
    }
}

/// The metrics of one step on which the method is no better than `zero` (value >= the no-model
/// value, with a relative slack of 1e-12 for rounding).
fn step_uninformative(sr: &StepResult, zero: &NoModel) -> Vec<String> {
    let Some(f) = sr.field else { return Vec::new() };
    let not_below = |m: Option<f64>, z: Option<f64>| matches!((m, z), (Some(m), Some(z)) if !(m < z * (1.0 - 1e-12)));
    let mut out = Vec::new();
    for (metric, m, z) in [
        (StepMetric::RelL2, Some(f.rel_l2), Some(zero.field.rel_l2)),
        (StepMetric::DentRelL2, Some(f.dent_rel_l2), Some(zero.field.dent_rel_l2)),
        (StepMetric::FarRelL2, Some(f.far_rel_l2), Some(zero.field.far_rel_l2)),
        (StepMetric::MaxError, Some(f.max), Some(zero.field.max)),
        (StepMetric::ContactError, f.contact, zero.field.contact),
        (StepMetric::AnchorError, sr.anchor_error, Some(zero.anchor_error)),
        (StepMetric::ForceError, sr.force_error, zero.force_error),
        (StepMetric::StiffnessError, sr.stiffness_error, zero.stiffness_error),
    ] {
        if not_below(m, z) {
            out.push(metric.column().to_owned());
        }
    }
    out
}
