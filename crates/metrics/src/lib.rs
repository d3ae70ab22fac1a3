//! The metrics of `reports/README.md` ("Metrics"), as plain functions of displacement fields, forces
//! and latency samples, so that each can be checked by hand.
//!
//! **Field errors** are area-weighted norms over the render surface: each vertex `v` carries
//! the weight `a_v`, a third of the areas of its adjacent triangles (m^2, [`vertex_areas`]), so
//! that a norm does not depend on how finely the surface is triangulated. With
//! `e_v = u_M(v) - u_R(v)`:
//! - relative L2 error (the headline) `e_L2 = sqrt(sum_v a_v |e_v|^2 / sum_v a_v |u_R(v)|^2)`;
//! - the dent `D = { v : |u_R(v)| >= DENT_FRACTION max_w |u_R(w)| }` (the part of the surface a
//!   user sees move): `e_dent = sqrt(sum_D a_v |e_v|^2 / sum_D a_v |u_R(v)|^2)`;
//! - the far field (the rest), over the *whole* field's norm so that it stays finite where the
//!   far field hardly moves: `e_far = sqrt(sum_{not D} a_v |e_v|^2 / sum_v a_v |u_R(v)|^2)`, so
//!   that `e_L2^2 = e_dent_part^2 + e_far^2` with `e_dent_part^2 = sum_D a_v |e_v|^2 / sum_v a_v |u_R(v)|^2`;
//! - max error over the peak `max_v |e_v| / max_v |u_R(v)|`;
//! - contact error `|e_c| / |u_R(c)|` at the render vertex `c` of the load point;
//! - the first version's metric, kept as a secondary column and named for what it is: the
//!   unweighted RMS over the vertices over the peak, `sqrt(mean_v |e_v|^2) / max_v |u_R(v)|`.
//!
//! Predicting no motion (`u_M = 0`) scores exactly 1 on `e_L2`, `e_dent`, the max and the
//! contact error, and `sqrt(sum_{not D} a_v |u_R|^2 / sum_v a_v |u_R|^2)` on `e_far`: every
//! method is judged against those "no model" values ([`FieldError::no_model`]).
//!
//! **Forces**: `|F_M - F_R| / |F_R|` per depth, and the secant stiffness error per depth
//! interval ([`stiffness_errors`]).

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// The dent: the vertices whose reference displacement is at least this fraction of its peak.
pub const DENT_FRACTION: f64 = 0.10;

/// Vertex area weights `a_v` (m^2): a third of the area of every triangle that has `v` as a
/// corner ([`skelbench_scene::vertex_areas`]). Their sum is the surface's area.
pub fn vertex_areas(vertices: &[Point3<f64>], triangles: &[[usize; 3]]) -> Vec<f64> {
    skelbench_scene::vertex_areas(vertices, triangles)
}

/// Error of one displacement field against the reference, every figure dimensionless (see the
/// module documentation for the formulas).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FieldError {
    /// Relative L2 error over the surface, `e_L2`.
    pub rel_l2: f64,
    /// Relative L2 error over the dent, `e_dent`.
    pub dent_rel_l2: f64,
    /// Far-field error over the whole field's norm, `e_far`.
    pub far_rel_l2: f64,
    /// Vertices in the dent.
    pub dent_vertices: usize,
    /// `max_v |u_M(v) - u_R(v)| / max_v |u_R(v)|`.
    pub max: f64,
    /// The vertex where the max is reached.
    pub max_vertex: usize,
    /// `|u_M(c) - u_R(c)| / |u_R(c)|` at the load point's vertex `c` (`None` without one, or
    /// where the reference does not move there).
    pub contact: Option<f64>,
    /// The load point's vertex.
    pub contact_vertex: Option<usize>,
    /// The first version's metric: `sqrt(mean_v |e_v|^2) / max_v |u_R(v)|` (unweighted; the far
    /// field dominates it, and no motion scores a few percent on it).
    pub rms_over_peak: f64,
    /// `max_v |u_R(v)|` (m).
    pub peak: f64,
}

/// `max_v |u(v)|` (m); 0 for an empty field.
pub fn peak(u: &[Vector3<f64>]) -> f64 {
    u.iter().map(|x| x.norm()).fold(0.0, f64::max)
}

/// The field error of `method` against `reference` (same length, same vertex order), with
/// vertex weights `areas` ([`vertex_areas`]) and the load point's vertex `contact`, if any.
///
/// # Panics
/// If the lengths differ, or the reference is identically zero (over the weights).
pub fn field_error(method: &[Vector3<f64>], reference: &[Vector3<f64>], areas: &[f64], contact: Option<usize>) -> FieldError {
    assert_eq!(method.len(), reference.len(), "one displacement per render vertex");
    assert_eq!(areas.len(), reference.len(), "one area weight per render vertex");
    let peak = peak(reference);
    assert!(peak > 0.0, "the reference field is zero");
    let threshold = DENT_FRACTION * peak;
    // The sums over the dent and over the rest are kept apart, and the whole is their sum, so
    // that the zero field scores exactly 1 (the same sums in the same order).
    let (mut e_dent, mut e_far, mut r_dent, mut r_far, mut sum, mut max) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut max_vertex, mut dent_vertices) = (0, 0);
    for (v, ((m, r), a)) in method.iter().zip(reference).zip(areas).enumerate() {
        let e2 = (m - r).norm_squared();
        let r2 = r.norm_squared();
        if r.norm() >= threshold {
            dent_vertices += 1;
            e_dent += a * e2;
            r_dent += a * r2;
        } else {
            e_far += a * e2;
            r_far += a * r2;
        }
        sum += e2;
        let e = (m - r).norm();
        if e > max {
            max = e;
            max_vertex = v;
        }
    }
    let r_all = r_dent + r_far;
    assert!(r_all > 0.0, "the reference field is zero over the surface weights");
    let contact_error = contact.and_then(|c| {
        let r = reference[c].norm();
        (r > 0.0).then(|| (method[c] - reference[c]).norm() / r)
    });
    FieldError {
        rel_l2: ((e_dent + e_far) / r_all).sqrt(),
        dent_rel_l2: if r_dent > 0.0 { (e_dent / r_dent).sqrt() } else { f64::NAN },
        far_rel_l2: (e_far / r_all).sqrt(),
        dent_vertices,
        max: max / peak,
        max_vertex,
        contact: contact_error,
        contact_vertex: contact,
        rms_over_peak: (sum / method.len() as f64).sqrt() / peak,
        peak,
    }
}

impl FieldError {
    /// The "no model" values: the error of predicting no motion at all against `reference`.
    pub fn no_model(reference: &[Vector3<f64>], areas: &[f64], contact: Option<usize>) -> FieldError {
        field_error(&vec![Vector3::zeros(); reference.len()], reference, areas, contact)
    }
}

/// The secant stiffnesses of a force-depth curve and their errors against the reference's.
///
/// `depths` (m, positive, strictly increasing) with the method's force `method[i]` and the
/// reference's `reference[i]` (N) at each. The normal force is the component along the
/// reference force's direction at that depth, `f = F . F_R / |F_R|` (`|F_R|` for the
/// reference). Per depth interval `(d_{i-1}, d_i]`, from `d_0 = 0` with `f(0) = 0`, the secant
/// stiffness is `k_i = (f(d_i) - f(d_{i-1})) / (d_i - d_{i-1})` (N/m), and its error
/// `|k_M,i - k_R,i| / |k_R,i|`. An entry is `None` where the method has no force at `d_i` or at
/// `d_{i-1}`, or the reference's secant is zero.
pub fn stiffness_errors(depths: &[f64], method: &[Option<Vector3<f64>>], reference: &[Vector3<f64>]) -> Vec<Option<f64>> {
    assert!(depths.len() == method.len() && depths.len() == reference.len(), "one force per depth");
    let normal = |f: &Vector3<f64>, r: &Vector3<f64>| {
        let n = r.norm();
        if n > 0.0 { f.dot(r) / n } else { f.norm() }
    };
    let mut out = Vec::with_capacity(depths.len());
    let (mut d_prev, mut f_prev, mut r_prev) = (0.0, Some(0.0), 0.0);
    for i in 0..depths.len() {
        let d = depths[i];
        let f_r = reference[i].norm();
        let f_m = method[i].as_ref().map(|f| normal(f, &reference[i]));
        let e = match (f_m, f_prev) {
            (Some(fm), Some(fp)) if d > d_prev => {
                let k_r = (f_r - r_prev) / (d - d_prev);
                let k_m = (fm - fp) / (d - d_prev);
                (k_r != 0.0).then(|| (k_m - k_r).abs() / k_r.abs())
            }
            _ => None,
        };
        out.push(e);
        d_prev = d;
        f_prev = f_m;
        r_prev = f_r;
    }
    out
}

/// The error at one anchor (a feature vertex of the render mesh).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnchorError {
    /// Index into the render mesh's features.
    pub feature: usize,
    /// Its vertex.
    pub vertex: usize,
    /// `box_corner`, `square_hole_corner` or `round_hole_rim`.
    pub kind: String,
    /// Its hole, if any.
    pub hole: Option<usize>,
    /// `|u_M(k) - u_R(k)| / max_v |u_R(v)|`.
    pub error: f64,
    /// `|u_R(k)|` (m).
    pub reference: f64,
}

/// The anchor error of `reports/README.md` ("Metrics"): the largest entry of [`AnchorError::error`] (0 without
/// anchors).
pub fn anchor_error(table: &[AnchorError]) -> f64 {
    table.iter().map(|a| a.error).fold(0.0, f64::max)
}

/// Per-anchor errors at the given `(feature index, vertex, kind, hole)` anchors.
pub fn anchor_table(
    method: &[Vector3<f64>],
    reference: &[Vector3<f64>],
    anchors: &[(usize, usize, String, Option<usize>)],
) -> Vec<AnchorError> {
    let peak = peak(reference);
    anchors
        .iter()
        .map(|(feature, vertex, kind, hole)| AnchorError {
            feature: *feature,
            vertex: *vertex,
            kind: kind.clone(),
            hole: *hole,
            error: (method[*vertex] - reference[*vertex]).norm() / peak,
            reference: reference[*vertex].norm(),
        })
        .collect()
}

/// `|F_M - F_R| / |F_R|`; `NaN` when the reference force is zero.
pub fn force_error(method: &Vector3<f64>, reference: &Vector3<f64>) -> f64 {
    let r = reference.norm();
    if r > 0.0 {
        (method - reference).norm() / r
    } else {
        f64::NAN
    }
}

/// Whether every component of every vector is finite.
pub fn all_finite(u: &[Vector3<f64>]) -> bool {
    u.iter().all(|x| x.iter().all(|c| c.is_finite()))
}

/// The triangles whose normal turns over (negative dot product of the deformed and undeformed
/// normals, or a deformed normal of zero length) when every vertex moves by `u`.
pub fn inverted_triangles(vertices: &[Point3<f64>], triangles: &[[usize; 3]], u: &[Vector3<f64>]) -> Vec<usize> {
    let mut out = Vec::new();
    for (t, tri) in triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|i| vertices[i]);
        let n0 = (b - a).cross(&(c - a));
        let [a1, b1, c1] = [a + u[tri[0]], b + u[tri[1]], c + u[tri[2]]];
        let n1 = (b1 - a1).cross(&(c1 - a1));
        if n0.dot(&n1) <= 0.0 {
            out.push(t);
        }
    }
    out
}

/// Latency statistics of a set of per-update durations (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Latency {
    /// Number of timed updates.
    pub updates: usize,
    /// Median (s).
    pub median: f64,
    /// 99th percentile (s).
    pub p99: f64,
    /// 99.9th percentile (s).
    pub p999: f64,
    /// Largest (s).
    pub max: f64,
    /// Mean (s).
    pub mean: f64,
    /// Updates per second sustained over the timed updates: `updates / sum of durations` (1/s).
    pub rate: f64,
    /// Updates that took longer than the 1 kHz budget (1 ms).
    pub over_budget: usize,
}

/// The haptic budget: one update per millisecond (s).
pub const BUDGET: f64 = 1e-3;

/// The `q`-quantile (`0 <= q <= 1`) of sorted samples by the nearest-rank method: the smallest
/// sample with at least `q n` samples at or below it.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    assert!(!sorted.is_empty(), "no samples");
    let n = sorted.len();
    let rank = (q * n as f64).ceil() as usize;
    sorted[rank.clamp(1, n) - 1]
}

impl Latency {
    /// Statistics of `samples` (s), which need not be sorted.
    ///
    /// # Panics
    /// On an empty slice.
    pub fn of(samples: &[f64]) -> Latency {
        let mut s = samples.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        let median = if n % 2 == 1 { s[n / 2] } else { 0.5 * (s[n / 2 - 1] + s[n / 2]) };
        let total: f64 = s.iter().sum();
        Latency {
            updates: n,
            median,
            p99: quantile_sorted(&s, 0.99),
            p999: quantile_sorted(&s, 0.999),
            max: s[n - 1],
            mean: total / n as f64,
            rate: n as f64 / total,
            over_budget: s.iter().filter(|&&x| x > BUDGET).count(),
        }
    }

    /// Whether the update meets the 1 kHz budget at the 99.9th percentile.
    pub fn within_budget(&self) -> bool {
        self.p999 <= BUDGET
    }

    /// Statistics of timing rounds (each a set of per-update durations, s; none empty): the
    /// median, p99 and p99.9 are the medians over the rounds of each round's own quantile, so
    /// that a burst of load during one round moves none of them; the count, mean, rate,
    /// largest and over-budget count are over every update of every round. With one round
    /// this is [`Latency::of`]. The 95 % intervals of the three quantiles come with it
    /// ([`Intervals`]).
    ///
    /// # Panics
    /// Without rounds, or on an empty round.
    pub fn of_rounds(rounds: &[Vec<f64>]) -> (Latency, Intervals) {
        assert!(!rounds.is_empty(), "no rounds");
        let per: Vec<Latency> = rounds.iter().map(|r| Latency::of(r)).collect();
        let all: Vec<f64> = rounds.iter().flatten().copied().collect();
        let pooled = Latency::of(&all);
        let pick = |f: fn(&Latency) -> f64| -> Vec<f64> {
            let mut v: Vec<f64> = per.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v
        };
        let (median, p99, p999) = (pick(|l| l.median), pick(|l| l.p99), pick(|l| l.p999));
        let (lo, hi, coverage) = median_interval_ranks(rounds.len());
        let interval = |v: &[f64]| [v[lo - 1], v[hi - 1]];
        let latency = Latency { median: median_sorted(&median), p99: median_sorted(&p99), p999: median_sorted(&p999), ..pooled };
        let intervals = Intervals { rounds: rounds.len(), coverage, median: interval(&median), p99: interval(&p99), p999: interval(&p999) };
        (latency, intervals)
    }
}

/// Distribution-free intervals of the median over timing rounds of three latency quantiles:
/// the order statistics `[x(k), x(n+1-k)]` of the `n` rounds' values with the largest `k`
/// whose coverage `1 - 2 P(Binomial(n, 1/2) < k)` is at least 95 % (for `n < 6` none reaches
/// it; the widest, `k = 1`, is given with its coverage: 93.75 % for 5 rounds).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intervals {
    /// Timing rounds.
    pub rounds: usize,
    /// The intervals' coverage (a probability, at least 0.95 from 6 rounds on).
    pub coverage: f64,
    /// Of the median update (s).
    pub median: [f64; 2],
    /// Of the 99th percentile (s).
    pub p99: [f64; 2],
    /// Of the 99.9th percentile (s).
    pub p999: [f64; 2],
}

/// The median of sorted values (the mean of the middle two for an even count).
fn median_sorted(v: &[f64]) -> f64 {
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

/// The 1-based ranks `(k, n + 1 - k)` of [`Intervals`] for `n` values, and their coverage.
pub fn median_interval_ranks(n: usize) -> (usize, usize, f64) {
    assert!(n > 0, "no values");
    if n == 1 {
        return (1, 1, 0.0);
    }
    // P(B = k) for B ~ Binomial(n, 1/2), term by term: P(B = k) = P(B = k - 1) (n - k + 1) / k.
    let mut pmf = 0.5f64.powi(n as i32);
    let widest = (1, n, 1.0 - 2.0 * pmf);
    let mut below = 0.0; // P(B < k)
    let mut best = None;
    for k in 1..=n / 2 {
        if k > 1 {
            pmf *= (n - k + 2) as f64 / (k - 1) as f64;
        }
        below += pmf; // now P(B <= k - 1)
        let coverage = 1.0 - 2.0 * below;
        if coverage < 0.95 {
            break;
        }
        best = Some((k, n + 1 - k, coverage));
    }
    best.unwrap_or(widest)
}

pub mod resolution;

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// Two unit right triangles sharing an edge: vertex areas by hand.
    fn square() -> (Vec<Point3<f64>>, Vec<[usize; 3]>) {
        let p = vec![Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(1.0, 1.0, 0.0), Point3::new(0.0, 1.0, 0.0)];
        (p, vec![[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn vertex_areas_by_hand() {
        let (p, t) = square();
        let a = vertex_areas(&p, &t);
        // each triangle has area 1/2: vertices 0 and 2 touch both (1/3), 1 and 3 one (1/6)
        for (got, want) in a.iter().zip([1.0 / 3.0, 1.0 / 6.0, 1.0 / 3.0, 1.0 / 6.0]) {
            assert_relative_eq!(*got, want, epsilon = 1e-15);
        }
        assert_relative_eq!(a.iter().sum::<f64>(), 1.0, epsilon = 1e-15);
    }

    #[test]
    fn field_error_by_hand() {
        let (p, t) = square();
        let a = vertex_areas(&p, &t); // 1/3, 1/6, 1/3, 1/6
        // Reference peak 2 at vertex 0; vertex 1 moves 0.1 (below 10 % of 2 = 0.2: far field),
        // vertex 2 moves 1 (dent), vertex 3 not at all (far field).
        let reference = [v(0.0, 0.0, -2.0), v(0.1, 0.0, 0.0), v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.0)];
        let method = [v(0.0, 0.0, -1.0), v(0.1, 0.0, 0.0), v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.3)];
        let e = field_error(&method, &reference, &a, Some(0));
        // errors^2: 1, 0, 0, 0.09; reference^2: 4, 0.01, 1, 0
        let r_all: f64 = 4.0 / 3.0 + 0.01 / 6.0 + 1.0 / 3.0;
        assert_relative_eq!(e.rel_l2, ((1.0 / 3.0 + 0.09 / 6.0) / r_all).sqrt(), epsilon = 1e-15);
        assert_relative_eq!(e.dent_rel_l2, ((1.0f64 / 3.0) / (4.0 / 3.0 + 1.0 / 3.0)).sqrt(), epsilon = 1e-15);
        assert_relative_eq!(e.far_rel_l2, ((0.09 / 6.0) / r_all).sqrt(), epsilon = 1e-15);
        assert_eq!(e.dent_vertices, 2);
        assert_relative_eq!(e.max, 0.5);
        assert_eq!(e.max_vertex, 0);
        assert_relative_eq!(e.contact.unwrap(), 0.5);
        assert_relative_eq!(e.rms_over_peak, ((1.0f64 + 0.09) / 4.0).sqrt() / 2.0, epsilon = 1e-15);
        // the three parts add up in squares
        let dent_part2 = (1.0 / 3.0) / r_all;
        assert_relative_eq!(e.rel_l2 * e.rel_l2, dent_part2 + e.far_rel_l2 * e.far_rel_l2, epsilon = 1e-15);
    }

    /// Predicting no motion scores exactly 100 % on every relative displacement metric, and the
    /// far field's share of the norm on `e_far`, whatever the reference.
    #[test]
    fn no_model_scores_exactly_one() {
        let (p, t) = square();
        let a = vertex_areas(&p, &t);
        for reference in [
            [v(0.0, 0.0, -2.0), v(0.1, 0.0, 0.0), v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.0)],
            [v(3e-4, -1e-5, 7e-4), v(1e-9, 0.0, 0.0), v(-2e-4, 5e-5, 0.0), v(0.0, 0.0, -1e-3)],
        ] {
            let e = FieldError::no_model(&reference, &a, Some(2));
            println!("no model: rel L2 {}, dent {}, max {}, contact {:?}, far {}", e.rel_l2, e.dent_rel_l2, e.max, e.contact, e.far_rel_l2);
            assert_eq!((e.rel_l2, e.dent_rel_l2, e.max, e.contact), (1.0, 1.0, 1.0, Some(1.0)));
            let far: f64 = reference.iter().zip(&a).filter(|(r, _)| r.norm() < DENT_FRACTION * e.peak).map(|(r, w)| w * r.norm_squared()).sum();
            let all: f64 = reference.iter().zip(&a).map(|(r, w)| w * r.norm_squared()).sum();
            assert_relative_eq!(e.far_rel_l2, (far / all).sqrt(), epsilon = 1e-15);
        }
        let s = stiffness_errors(&[1e-3, 2e-3], &[Some(Vector3::zeros()), Some(Vector3::zeros())], &[v(0.0, 0.0, 1.0), v(0.0, 0.0, 3.0)]);
        assert_eq!(s, vec![Some(1.0), Some(1.0)]);
    }

    #[test]
    fn identical_fields_have_no_error() {
        let (p, t) = square();
        let a = vertex_areas(&p, &t);
        let reference = [v(0.1, -0.2, 0.3), v(0.0, 0.0, 1.0), v(0.0, 0.0, 0.0), v(0.5, 0.0, 0.0)];
        let e = field_error(&reference, &reference, &a, Some(1));
        assert_eq!((e.rel_l2, e.dent_rel_l2, e.far_rel_l2, e.max, e.contact, e.rms_over_peak), (0.0, 0.0, 0.0, 0.0, Some(0.0), 0.0));
    }

    #[test]
    fn stiffness_errors_by_hand() {
        // Reference 1 N at 1 mm, 3 N at 2 mm: secants 1000 and 2000 N/m. Method 1.5 N then 3 N
        // (along z), and a tilted force whose z component is what counts.
        let depths = [1e-3, 2e-3, 4e-3];
        let reference = [v(0.0, 0.0, 1.0), v(0.0, 0.0, 3.0), v(0.0, 0.0, 7.0)];
        let method = [Some(v(0.0, 0.0, 1.5)), Some(v(4.0, 0.0, 3.0)), None];
        let s = stiffness_errors(&depths, &method, &reference);
        assert_relative_eq!(s[0].unwrap(), 0.5, epsilon = 1e-12); // 1500 vs 1000
        assert_relative_eq!(s[1].unwrap(), 0.25, epsilon = 1e-12); // 1500 vs 2000
        assert_eq!(s[2], None);
    }

    #[test]
    fn anchor_and_force_errors_by_hand() {
        let reference = [v(0.0, 0.0, -4.0), v(0.0, 1.0, 0.0)];
        let method = [v(0.0, 0.0, -3.0), v(0.0, 1.0, 2.0)];
        let table = anchor_table(&method, &reference, &[(0, 0, "box_corner".into(), None), (1, 1, "round_hole_rim".into(), Some(0))]);
        assert_relative_eq!(table[0].error, 0.25);
        assert_relative_eq!(table[1].error, 0.5);
        assert_relative_eq!(table[1].reference, 1.0);
        assert_relative_eq!(anchor_error(&table), 0.5);
        assert_relative_eq!(force_error(&v(0.0, 0.0, 3.0), &v(0.0, 0.0, 4.0)), 0.25);
        assert_relative_eq!(force_error(&v(3.0, 0.0, 4.0), &v(0.0, 0.0, 4.0)), 0.75);
        assert!(force_error(&v(1.0, 0.0, 0.0), &v(0.0, 0.0, 0.0)).is_nan());
    }

    #[test]
    fn inverted_triangle_is_found() {
        let p = [Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0)];
        let tri = [[0, 1, 2]];
        assert!(inverted_triangles(&p, &tri, &[v(0.0, 0.0, 0.0); 3]).is_empty());
        // Moving vertex 2 to y = -1 flips the normal from +z to -z.
        assert_eq!(inverted_triangles(&p, &tri, &[v(0.0, 0.0, 0.0), v(0.0, 0.0, 0.0), v(0.0, -2.0, 0.0)]), vec![0]);
        assert!(!all_finite(&[v(0.0, f64::NAN, 0.0)]) && all_finite(&[v(0.0, 1.0, 0.0)]));
    }

    #[test]
    fn latency_percentiles_by_hand() {
        // 1..=1000 microseconds, shuffled order does not matter.
        let mut samples: Vec<f64> = (1..=1000).rev().map(|k| k as f64 * 1e-6).collect();
        samples.swap(3, 700);
        let l = Latency::of(&samples);
        assert_relative_eq!(l.median, 500.5e-6, epsilon = 1e-12);
        assert_relative_eq!(l.p99, 990e-6, epsilon = 1e-12);
        assert_relative_eq!(l.p999, 999e-6, epsilon = 1e-12);
        assert_relative_eq!(l.max, 1000e-6, epsilon = 1e-12);
        assert_relative_eq!(l.mean, 500.5e-6, epsilon = 1e-12);
        assert_relative_eq!(l.rate, 1.0 / 500.5e-6, epsilon = 1e-6);
        assert_eq!(l.over_budget, 0);
        assert!(l.within_budget());
        let slow = Latency::of(&[0.5e-3, 2e-3, 3e-3]);
        assert_eq!(slow.over_budget, 2);
        assert!(!slow.within_budget());
        assert_relative_eq!(slow.median, 2e-3);
    }

    /// The ranks and coverages of the median's order-statistic interval, by hand from the
    /// binomial: 5 rounds reach only 1 - 2/32 = 93.75 % with the extremes, 6 reach
    /// 1 - 2/64 = 96.9 %, 9 the second from each end with 1 - 2 (1 + 9)/512 = 96.1 %.
    #[test]
    fn median_intervals_take_the_tightest_ranks_of_at_least_95_percent() {
        let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
        let (lo, hi, c) = median_interval_ranks(5);
        assert!((lo, hi) == (1, 5) && near(c, 0.9375), "{c}");
        let (lo, hi, c) = median_interval_ranks(6);
        assert!((lo, hi) == (1, 6) && near(c, 1.0 - 2.0 / 64.0), "{c}");
        let (lo, hi, c) = median_interval_ranks(9);
        assert!((lo, hi) == (2, 8) && near(c, 1.0 - 20.0 / 512.0), "{c}");
        let (lo, hi, c) = median_interval_ranks(10);
        assert!((lo, hi) == (2, 9) && near(c, 1.0 - 22.0 / 1024.0), "{c}");
    }

    /// One round of six under a burst of load (every update 10x slower) moves none of the
    /// quantiles, which are medians over the rounds; it shows in the intervals' upper ends, the
    /// pooled mean and the largest.
    #[test]
    fn a_burst_in_one_round_moves_the_interval_not_the_median_over_rounds() {
        let quiet: Vec<f64> = (1..=1000).map(|k| k as f64 * 1e-7).collect();
        let burst: Vec<f64> = quiet.iter().map(|t| 10.0 * t).collect();
        let mut rounds = vec![quiet.clone(); 5];
        rounds.insert(2, burst);
        let (l, iv) = Latency::of_rounds(&rounds);
        let one = Latency::of(&quiet);
        assert_eq!((l.median, l.p99, l.p999), (one.median, one.p99, one.p999));
        assert_eq!((iv.rounds, iv.median[0], iv.p999[0]), (6, one.median, one.p999));
        assert_relative_eq!(iv.p999[1], 10.0 * one.p999, max_relative = 1e-12);
        assert_eq!(l.updates, 6000);
        assert_relative_eq!(l.max, 10.0 * one.max, max_relative = 1e-12);
        assert_relative_eq!(l.mean, one.mean * 15.0 / 6.0, max_relative = 1e-12);
        let (single, _) = Latency::of_rounds(&[quiet.clone()]);
        assert_eq!(single, one);
    }
}
