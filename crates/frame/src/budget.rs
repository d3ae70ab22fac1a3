//! The frame-skeleton's error budget (the benchmark's own contribution): the model's field
//! error split into its parts by oracle substitution, each part run through the same metrics
//! ([`skelbench_metrics::field_error`]; the record: [`BudgetRow`]). The suite asks for it
//! through [`skelbench_method::MethodFactory::tables`], which [`crate::FrameFactory`] answers
//! for the readings in [`BUDGET_READINGS`] with one table ([`table`]) and, for [`CHART_READING`],
//! its bar chart.
//!
//! For one reading of the model, one load case and one step, with `u_R` the reference:
//! - **model**: the reading as it runs;
//! - **interpolation floor**: the reference's own displacements at the key points (every
//!   anchor's render vertex, and `A`'s, the load point's vertex) fed into the reading's
//!   interpolation and blend ([`crate::FrameSkeleton::field_from_nodes`]), with the
//!   probe surface at the reference's depth (the step's depth under `indent`, the reference's
//!   downward displacement of the contact point under `force`): the best field the
//!   segmentation and the weights can make;
//! - **with the reference force** (`indent` steps): the reference's `|F_R|` in place of eq. 1's
//!   force ([`crate::FrameSkeleton::update_with_force`]), everything else as the
//!   model: what the force law alone costs;
//! - **skeleton**: the frames' node displacements against the reference's at the anchors,
//!   `sqrt(sum_k |u_M(k) - u_R(k)|^2 / sum_k |u_R(k)|^2)` (unweighted over the anchors off the
//!   clamped faces; 100 % for no motion), under eq. 1's force and under the reference's;
//! - **contact point**: `|u_M(A) - u_R(A)| / |u_R(A)|`;
//! - **local dent**: each field's relative L2 error over the dent alone (`dent_rel_l2`).
//!
//! The parts are not additive (norms of differences), so the report shows them side by side.

use nalgebra::Vector3;
use serde::Serialize;
use skelbench_method::{ColumnKind, MethodError, MethodTable, TableChart, TableColumn, TableRow, TableValue};
use skelbench_metrics::{self as metrics, FieldError};
use skelbench_scene::{Load, LoadKind, Reference, RenderMesh, Scene};

use crate::{factory::preset, FrameSkeleton, ProbeLoad, ProbeState};

/// The readings whose error budget a run computes when it runs them.
pub const BUDGET_READINGS: [&str; 2] = ["corrected", "paper"];

/// The reading whose budget the report charts per scene (the default).
pub const CHART_READING: &str = "corrected";

/// The relative L2 errors of one field over the surface, the dent and the far field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Parts {
    /// Relative L2 over the surface.
    pub rel_l2: f64,
    /// Relative L2 over the dent.
    pub dent_rel_l2: f64,
    /// Far field over the whole field's norm.
    pub far_rel_l2: f64,
}

impl From<FieldError> for Parts {
    fn from(e: FieldError) -> Parts {
        Parts { rel_l2: e.rel_l2, dent_rel_l2: e.dent_rel_l2, far_rel_l2: e.far_rel_l2 }
    }
}

/// One step's budget.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BudgetRow {
    /// `frame/CONFIG`.
    pub method: String,
    /// Load name.
    pub load: String,
    /// `force` or `indent`.
    pub kind: String,
    /// Step.
    pub step: usize,
    /// Depth (m) of an indent step.
    pub depth: Option<f64>,
    /// The model as it runs.
    pub model: Parts,
    /// The reference's key-point displacements through the interpolation.
    pub floor: Parts,
    /// The reference's force in place of the model's (indent steps).
    pub reference_force: Option<Parts>,
    /// The model's anchors against the reference's, under the model's force.
    pub skeleton: f64,
    /// The same under the reference's force (indent steps).
    pub skeleton_reference_force: Option<f64>,
    /// The contact point's error, `|u_M(A) - u_R(A)| / |u_R(A)|`.
    pub contact: Option<f64>,
}

fn skeleton_error(model: &FrameSkeleton, reference: &[Vector3<f64>]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (k, a) in model.anchors().iter().enumerate() {
        if a.clamped {
            continue;
        }
        let r = reference[a.vertex];
        num += (model.node_displacements()[k + 1] - r).norm_squared();
        den += r.norm_squared();
    }
    if den > 0.0 { (num / den).sqrt() } else { f64::NAN }
}

/// The budget of the frame reading `config` over `cases`, or why it could not be made.
pub fn budget(scene: &Scene, mesh: &RenderMesh, config: &str, cases: &[(&Load, &Reference)]) -> Result<Vec<BudgetRow>, MethodError> {
    let method = format!("frame/{config}");
    let failed = |cause: String| MethodError::Failed { method: method.clone(), cause: format!("error budget: {cause}") };
    let options = preset(config).ok_or_else(|| MethodError::UnknownConfiguration {
        method: "frame".into(),
        config: config.into(),
        offered: crate::factory::PRESETS.join(", "),
    })?;
    let mut model = FrameSkeleton::from_render_mesh(scene, mesh, options).map_err(|e| failed(e.to_string()))?;
    let areas = metrics::vertex_areas(&mesh.vertices, &mesh.triangles);
    let mut rows = Vec::new();
    for (load, reference) in cases {
        let contact = mesh.load_point_vertex(&load.name);
        for (s, rstep) in reference.steps.iter().enumerate() {
            let u_r = &rstep.displacement;
            if u_r.len() != areas.len() || metrics::peak(u_r) <= 0.0 {
                continue;
            }
            let (probe, depth_for_surface) = match &load.kind {
                LoadKind::Force { force } => (ProbeState { point: load.point, load: ProbeLoad::Force(*force) }, None),
                LoadKind::Indent { depths } => (ProbeState { point: load.point, load: ProbeLoad::Depth(depths[s]) }, Some(depths[s])),
            };
            let m = model.update(&probe).map_err(|e| failed(e.to_string()))?;
            let field = metrics::field_error(m.displacements, u_r, &areas, contact);
            let skeleton = skeleton_error(&model, u_r);
            let contact_error = contact.and_then(|c| {
                let r = u_r[c].norm();
                (r > 0.0).then(|| (model.node_displacements()[0] - u_r[c]).norm() / r)
            });
            let (reference_force, skeleton_reference_force) = if depth_for_surface.is_some() {
                let u = model.update_with_force(&probe, rstep.force.norm()).map_err(|e| failed(e.to_string()))?.displacements.to_vec();
                (Some(Parts::from(metrics::field_error(&u, u_r, &areas, contact))), Some(skeleton_error(&model, u_r)))
            } else {
                (None, None)
            };
            // The interpolation floor: the reference at the key points.
            let a_ref = contact.map_or(Vector3::zeros(), |c| u_r[c]);
            let anchors: Vec<Vector3<f64>> = model.anchors().iter().map(|a| u_r[a.vertex]).collect();
            // The probe surface at the reference's own depth: the depth of an indent step, the
            // reference's downward displacement of the contact point under a force load (the
            // model's depth would carry its force law into the floor).
            let surface_depth = depth_for_surface.unwrap_or((-a_ref.z).max(0.0));
            let floor = model.field_from_nodes(load.point, a_ref, &anchors, surface_depth).map_err(|e| failed(e.to_string()))?.to_vec();
            rows.push(BudgetRow {
                method: method.clone(),
                load: load.name.clone(),
                kind: load.kind.name().to_owned(),
                step: s,
                depth: rstep.depth,
                model: field.into(),
                floor: metrics::field_error(&floor, u_r, &areas, contact).into(),
                reference_force,
                skeleton,
                skeleton_reference_force,
                contact: contact_error,
            });
        }
    }
    Ok(rows)
}

/// The note under the report's error-budget table.
pub const NOTE: &str = "The frame-skeleton's error split into its parts by oracle substitution, each through the same metrics (crates/frame/src/budget.rs): the model as it runs; the same with the reference's force in place of eq. 1's (indent steps: what the force law costs); the interpolation floor, the reference's own displacements at the key points (every anchor and A) through the reading's interpolation (the best the segmentation and weights can do); the skeleton, the frames' node displacements against the reference's at the anchors off the clamped faces, relative L2 over them (under eq. 1's force, and under the reference's); the contact point's error. Dent: over the vertices where |u_R| is at least 10 % of its peak. The parts are norms of differences and do not add up. A relative L2 or dent error below twice the reference's resolution at that step is shown as within ref. res. (≤ X %), X twice the resolution.";

/// The columns of the budget table: `budget.csv` (reports/README.md) and the page's.
fn columns() -> Vec<TableColumn> {
    use ColumnKind::*;
    vec![
        TableColumn::both("method", "reading", Text),
        TableColumn::both("load", "load", Text),
        TableColumn::csv("kind", Text),
        TableColumn::csv("step", Text),
        TableColumn::both("depth_m", "depth (mm)", Depth),
        TableColumn::both("model_rel_l2", "model: rel. L2 (%)", FieldError),
        TableColumn::both("model_dent_rel_l2", "model: dent (%)", DentError),
        TableColumn::csv("model_far_rel_l2", Fraction),
        TableColumn::both("reference_force_rel_l2", "with the reference force: rel. L2 (%)", FieldError),
        TableColumn::both("reference_force_dent_rel_l2", "with the reference force: dent (%)", DentError),
        TableColumn::csv("reference_force_far_rel_l2", Fraction),
        TableColumn::both("floor_rel_l2", "interpolation floor: rel. L2 (%)", FieldError),
        TableColumn::both("floor_dent_rel_l2", "interpolation floor: dent (%)", DentError),
        TableColumn::csv("floor_far_rel_l2", Fraction),
        TableColumn::both("skeleton", "skeleton, anchors (%)", Fraction),
        TableColumn::both("skeleton_reference_force", "skeleton, reference force (%)", Fraction),
        TableColumn::both("contact_error", "contact point (%)", Fraction),
    ]
}

/// Indices into [`columns`] of the chart's bars.
const CHART_SERIES: [(&str, usize); 5] =
    [("the model", 5), ("with the reference force", 8), ("interpolation floor", 11), ("skeleton (anchors)", 14), ("the model, dent only", 6)];

fn values(b: &BudgetRow) -> Vec<TableValue> {
    let n = TableValue::Number;
    vec![
        TableValue::Text(b.method.clone()),
        TableValue::Text(b.load.clone()),
        TableValue::Text(b.kind.clone()),
        TableValue::Text(b.step.to_string()),
        n(b.depth),
        n(Some(b.model.rel_l2)),
        n(Some(b.model.dent_rel_l2)),
        n(Some(b.model.far_rel_l2)),
        n(b.reference_force.map(|p| p.rel_l2)),
        n(b.reference_force.map(|p| p.dent_rel_l2)),
        n(b.reference_force.map(|p| p.far_rel_l2)),
        n(Some(b.floor.rel_l2)),
        n(Some(b.floor.dent_rel_l2)),
        n(Some(b.floor.far_rel_l2)),
        n(Some(b.skeleton)),
        n(b.skeleton_reference_force),
        n(b.contact),
    ]
}

/// The error budget of `config` as the report's table `budget`, with its chart for
/// [`CHART_READING`].
pub fn table(config: &str, rows: &[BudgetRow]) -> MethodTable {
    let method = format!("frame/{config}");
    let chart = (config == CHART_READING).then(|| TableChart {
        heading: "Error budget of the frame-skeleton".into(),
        intro: format!("Per scene, where {method}'s error comes from; the numbers are in the Error budget table below."),
        title: format!("error budget of {method}"),
        caption: format!("where {method}'s error comes from, per load step (F: the force load; numbers: the depth in mm; c: centre, e: edge). Bars: the model's relative L2 field error; the same with the reference's force in place of eq. 1's; the interpolation floor, the reference's own displacements at the key points (anchors and A) through the interpolation; the skeleton, the frames' anchor displacements against the reference's (relative L2 over the anchors); the model's error over the dent alone. The parts are norms of differences and do not add up; grey dashed: predicting no motion."),
        series: CHART_SERIES.iter().map(|(name, i)| (name.to_string(), *i)).collect(),
    });
    MethodTable {
        id: "budget".into(),
        title: "Error budget of the frame-skeleton".into(),
        note: NOTE.into(),
        columns: columns(),
        rows: rows.iter().map(|b| TableRow { method: b.method.clone(), load: b.load.clone(), step: b.step, depth: b.depth, values: values(b) }).collect(),
        chart,
    }
}
