//! The reference's resolution of each metric: how small an error the ground truth can tell
//! from zero at one load step, derived from the reference's own error estimate
//! (`fem_reference/RESULTS.md`, `error_estimate`).
//!
//! The reference carries, per step, the grid convergence index of Roache (1994) over three
//! mesh levels (refinement ratio `r`, safety factor `F_s`, observed order `p` clipped to
//! `[0.5, 2]`): at every render vertex `v` the estimated error `eps_v = F_s |u_fine(v) -
//! u_mid(v)| / (r^q - 1)` (m), and for an indentation the levels' forces. From them:
//! - field: `res_L2 = sqrt(sum_v a_v eps_v^2 / sum_v a_v |u_R(v)|^2)`, the estimated error
//!   field's area-weighted norm over the reference's, with the weights `a_v` of the field
//!   metrics ([`crate::vertex_areas`]); the dent's `res_dent` is the same over the dent `D`
//!   ([`crate::DENT_FRACTION`]). A file without the per-vertex field (written before it was
//!   recorded) gives the bound `eps_max sqrt(sum a_v) / sqrt(sum a_v |u_R|^2)` instead
//!   ([`Basis::MaxBound`]), which is never smaller;
//! - force: the file's `force_rel`, the index of the force magnitude over its value;
//! - stiffness: the index of the secant stiffness `k_i = (F_i - F_{i-1}) / (d_i - d_{i-1})`
//!   (from `F_0 = 0` at `d = 0`) computed level by level from the levels' forces, with its own
//!   observed order, over the finest level's `|k_i|`.
//!
//! A difference between a method and the reference smaller than these cannot be told from the
//! reference's own discretisation error.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::DENT_FRACTION;

/// The observed order is clipped to `[ORDER_MIN, ORDER_MAX]`, as the reference pipeline does
/// (`fem_reference/reference/pipeline.py`): never more than P2's second order, never less than half an
/// order where the levels are not in the asymptotic range (no observable order: `ORDER_MIN`).
pub const ORDER_MIN: f64 = 0.5;
/// See [`ORDER_MIN`].
pub const ORDER_MAX: f64 = 2.0;

/// What a field resolution was derived from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// The per-vertex estimated error field.
    PerVertex,
    /// The max-norm estimate spread over the whole area (an upper bound: files without the
    /// per-vertex field).
    MaxBound,
}

impl Basis {
    /// `per_vertex` or `max_bound`.
    pub fn name(self) -> &'static str {
        match self {
            Basis::PerVertex => "per_vertex",
            Basis::MaxBound => "max_bound",
        }
    }
}

/// The field resolutions `(res_L2, res_dent, basis)` of one step: the estimated error field
/// `error` (m, one per vertex) if recorded, else the max-norm estimate `error_max` (m), against
/// the reference field `reference` (m) with the vertex weights `areas` (m^2).
///
/// # Panics
/// If the lengths differ or the reference is zero over the weights.
pub fn field_resolution(error: Option<&[f64]>, error_max: f64, reference: &[Vector3<f64>], areas: &[f64]) -> (f64, f64, Basis) {
    assert_eq!(reference.len(), areas.len(), "one area weight per render vertex");
    let peak = crate::peak(reference);
    let threshold = DENT_FRACTION * peak;
    let (mut r_all, mut r_dent, mut a_all, mut a_dent) = (0.0, 0.0, 0.0, 0.0);
    for (u, a) in reference.iter().zip(areas) {
        let r2 = u.norm_squared();
        r_all += a * r2;
        a_all += a;
        if u.norm() >= threshold {
            r_dent += a * r2;
            a_dent += a;
        }
    }
    assert!(r_all > 0.0, "the reference field is zero over the surface weights");
    match error {
        Some(eps) => {
            assert_eq!(eps.len(), reference.len(), "one error estimate per render vertex");
            let (mut e_all, mut e_dent) = (0.0, 0.0);
            for ((e, u), a) in eps.iter().zip(reference).zip(areas) {
                e_all += a * e * e;
                if u.norm() >= threshold {
                    e_dent += a * e * e;
                }
            }
            ((e_all / r_all).sqrt(), (e_dent / r_dent).sqrt(), Basis::PerVertex)
        }
        None => (error_max * (a_all / r_all).sqrt(), error_max * (a_dent / r_dent).sqrt(), Basis::MaxBound),
    }
}

/// The grid convergence index of the finest of three values `(coarse, mid, fine)` of one
/// quantity on levels refined by `ratio`: `F_s |fine - mid| / (ratio^q - 1)` with `q = ln(|mid -
/// coarse| / |fine - mid|) / ln(ratio)` clipped to `[ORDER_MIN, ORDER_MAX]` (`ORDER_MIN` when
/// two levels agree exactly), as `fem_reference/reference/pipeline.py` computes it.
pub fn grid_convergence_index(coarse: f64, mid: f64, fine: f64, ratio: f64, safety: f64) -> f64 {
    let (e1, e0) = ((mid - coarse).abs(), (fine - mid).abs());
    let p = if e0 == 0.0 || e1 == 0.0 { None } else { Some((e1 / e0).ln() / ratio.ln()) };
    let q = p.map_or(ORDER_MIN, |p| p.clamp(ORDER_MIN, ORDER_MAX));
    safety * e0 / (ratio.powf(q) - 1.0)
}

/// The resolution of the secant stiffness error at each depth: `depths` (m, increasing) and,
/// per depth, the force (N) at each level, coarsest first. `None` where fewer than three
/// levels were recorded, or the finest level's secant is zero.
pub fn stiffness_resolution(depths: &[f64], level_forces: &[Option<&[f64]>], ratio: f64, safety: f64) -> Vec<Option<f64>> {
    assert_eq!(depths.len(), level_forces.len(), "one set of level forces per depth");
    let mut out = Vec::with_capacity(depths.len());
    let mut previous: Option<(f64, Vec<f64>)> = Some((0.0, vec![0.0; 3]));
    for (d, f) in depths.iter().zip(level_forces) {
        let here = f.filter(|f| f.len() == 3).map(|f| f.to_vec());
        let res = match (&previous, &here) {
            (Some((d0, f0)), Some(f1)) if *d > *d0 => {
                let k: Vec<f64> = f1.iter().zip(f0).map(|(a, b)| (a - b) / (d - d0)).collect();
                (k[2] != 0.0).then(|| grid_convergence_index(k[0], k[1], k[2], ratio, safety) / k[2].abs())
            }
            _ => None,
        };
        out.push(res);
        previous = here.map(|f| (*d, f));
    }
    out
}

/// The reference's resolution of every metric at one load step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepResolution {
    /// Load name.
    pub load: String,
    /// Step.
    pub step: usize,
    /// Depth (m) of an indent step.
    pub depth: Option<f64>,
    /// Of the relative L2 field error.
    pub rel_l2: f64,
    /// Of the dent's relative L2 error.
    pub dent_rel_l2: f64,
    /// What the two field figures were derived from.
    pub basis: Basis,
    /// Of the force error (indent steps).
    pub force: Option<f64>,
    /// Of the secant stiffness error over the depth interval ending at this step (indent
    /// steps with three levels).
    pub stiffness: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_index_of_a_second_order_sequence_is_its_richardson_error() {
        // f(h) = 1 + h^2 at h = 2, sqrt 2, 1: the observed order is 2 and the index of the
        // finest value, F_s |f1 - f_mid| / (r^2 - 1) = 1.25 * 1 / 1 = 1.25 times its true error 1.
        let r = 2f64.sqrt();
        let g = grid_convergence_index(5.0, 3.0, 2.0, r, 1.25);
        assert_relative_eq!(g, 1.25, epsilon = 1e-12);
        // Levels that agree: order 0.5, the error of the finest is then |f - f_mid| / (r^0.5 - 1).
        assert_relative_eq!(grid_convergence_index(3.0, 3.0, 2.0, r, 1.0), 1.0 / (r.sqrt() - 1.0), epsilon = 1e-12);
        // A divergent sequence (first-order growth clipped up to 0.5) is not credited with convergence.
        assert!(grid_convergence_index(2.0, 3.0, 5.0, r, 1.25) > 2.0);
    }

    #[test]
    fn field_resolution_by_hand() {
        let reference = [Vector3::new(0.0, 0.0, -2.0), Vector3::new(0.0, 0.1, 0.0), Vector3::new(0.0, 0.0, 1.0)];
        let areas = [0.5, 1.0, 2.0];
        let eps = [0.2, 0.01, 0.1];
        let (l2, dent, basis) = field_resolution(Some(&eps), 0.2, &reference, &areas);
        let r_all: f64 = 0.5 * 4.0 + 1.0 * 0.01 + 2.0 * 1.0;
        assert_relative_eq!(l2, ((0.5 * 0.04 + 1.0 * 1e-4 + 2.0 * 0.01) / r_all).sqrt(), epsilon = 1e-15);
        // The dent: |u| >= 0.2 (vertices 0 and 2).
        assert_relative_eq!(dent, ((0.5 * 0.04 + 2.0 * 0.01) / (2.0 + 2.0f64)).sqrt(), epsilon = 1e-15);
        assert_eq!(basis, Basis::PerVertex);
        // Without the field: the max spread over the area, never below the per-vertex figure.
        let (l2b, dentb, basis) = field_resolution(None, 0.2, &reference, &areas);
        assert_relative_eq!(l2b, 0.2 * (3.5 / r_all).sqrt(), epsilon = 1e-15);
        assert_relative_eq!(dentb, 0.2 * (2.5 / 4.0f64).sqrt(), epsilon = 1e-15);
        assert!(l2b >= l2 && dentb >= dent);
        assert_eq!(basis, Basis::MaxBound);
    }

    #[test]
    fn stiffness_resolution_by_hand() {
        let r = 2f64.sqrt();
        // Forces linear in depth on every level: secants 10, 9, 8.5 N/mm on the three levels.
        let depths = [1e-3, 2e-3];
        let f0 = [10.0, 9.0, 8.5];
        let f1 = [20.0, 18.0, 17.0];
        let res = stiffness_resolution(&depths, &[Some(&f0), Some(&f1)], r, 1.25);
        let k = |a: f64, b: f64| (b - a) / 1e-3;
        let first = grid_convergence_index(10.0 / 1e-3, 9.0 / 1e-3, 8.5 / 1e-3, r, 1.25) / (8.5 / 1e-3);
        let second = grid_convergence_index(k(10.0, 20.0), k(9.0, 18.0), k(8.5, 17.0), r, 1.25) / k(8.5, 17.0);
        assert_relative_eq!(res[0].unwrap(), first, epsilon = 1e-12);
        assert_relative_eq!(res[1].unwrap(), second, epsilon = 1e-12);
        // Without three levels there is no figure; the next interval has no start either.
        assert_eq!(stiffness_resolution(&depths, &[None, Some(&f1)], r, 1.25), vec![None, None]);
    }
}
