//! The frame-skeleton's error budget (the benchmark's own contribution): the model's field
//! error split into its parts by oracle substitution, each part run through the same metrics
//! ([`skelbench_metrics::field_error`]; the record: [`skelbench_metrics::budget`]). The suite
//! asks for it through [`skelbench_method::MethodFactory::error_budget`], which
//! [`crate::FrameFactory`] answers for the readings in [`BUDGET_READINGS`].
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
use skelbench_metrics::budget::{BudgetRow, Parts};
use skelbench_metrics as metrics;
use skelbench_scene::{Load, LoadKind, Reference, RenderMesh, Scene};

use crate::{factory::preset, FrameSkeleton, ProbeLoad, ProbeState};

/// The readings whose error budget a run computes when it runs them.
pub const BUDGET_READINGS: [&str; 2] = ["corrected", "paper"];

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
pub fn budget(scene: &Scene, mesh: &RenderMesh, config: &str, cases: &[(&Load, &Reference)]) -> Result<Vec<BudgetRow>, String> {
    let options = preset(config).ok_or_else(|| format!("frame/{config} is not a preset"))?;
    let mut model = FrameSkeleton::from_render_mesh(scene, mesh, options).map_err(|e| e.to_string())?;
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
            let m = model.update(&probe).map_err(|e| e.to_string())?;
            let field = metrics::field_error(m.displacements, u_r, &areas, contact);
            let skeleton = skeleton_error(&model, u_r);
            let contact_error = contact.and_then(|c| {
                let r = u_r[c].norm();
                (r > 0.0).then(|| (model.node_displacements()[0] - u_r[c]).norm() / r)
            });
            let (reference_force, skeleton_reference_force) = if depth_for_surface.is_some() {
                let u = model.update_with_force(&probe, rstep.force.norm()).map_err(|e| e.to_string())?.displacements.to_vec();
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
            let floor = model.field_from_nodes(load.point, a_ref, &anchors, surface_depth).map_err(|e| e.to_string())?.to_vec();
            rows.push(BudgetRow {
                method: format!("frame/{config}"),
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
