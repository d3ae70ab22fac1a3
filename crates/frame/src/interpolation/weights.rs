//! The interpolation's weight functions: normalised inverse-distance weights (Shepard 1968)
//! and the polyharmonic spline.

use nalgebra::{DMatrix, DVector, Point3, Vector3};

/// `d^p` from the squared distance `d2` (m^2), without a square root for `p = 2`.
#[inline]
pub(super) fn distance_power(d2: f64, power: f64) -> f64 {
    if power == 2.0 {
        d2
    } else if power == 1.0 {
        d2.sqrt()
    } else {
        d2.powf(0.5 * power)
    }
}

/// `d^-p` from the squared distance `d2` (m^2), without a square root for `p = 2`.
#[inline]
pub(super) fn inverse_power(d2: f64, power: f64) -> f64 {
    if power == 2.0 {
        1.0 / d2
    } else if power == 1.0 {
        1.0 / d2.sqrt()
    } else {
        d2.powf(-0.5 * power)
    }
}

/// Normalised inverse-distance (Shepard 1968) weights `w_k = d_k^-p / sum_j d_j^-p`.
pub(super) fn inverse_distance(points: &[Point3<f64>], x: &Point3<f64>, power: f64, w: &mut [f64]) {
    let mut sum = 0.0;
    for (wk, p) in w.iter_mut().zip(points) {
        *wk = inverse_power((p - x).norm_squared(), power);
        sum += *wk;
    }
    w.iter_mut().for_each(|e| *e /= sum);
}

/// Polyharmonic-spline cardinal functions (Duchon 1977; Wendland, *Scattered Data
/// Approximation*, ch. 8): kernel `phi(r) = r^3` with an affine polynomial in the key points'
/// own principal axes (those of spread above `1e-9` of the largest), so that coplanar key
/// points (a flat face) give a solvable system. The weights at `x` solve
/// `[[Phi, P], [P^T, 0]] [w; l] = [phi(|x - x_j|); p(x)]`; they interpolate (`w_j(x_i) =
/// delta_ij`) and reproduce every affine field on the key points' span.
pub(super) struct Polyharmonic {
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    centre: Vector3<f64>,
    axes: Vec<Vector3<f64>>,
}

impl Polyharmonic {
    pub(super) fn new(points: &[Point3<f64>]) -> Polyharmonic {
        let k = points.len();
        let centre = points.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / k as f64;
        let mut cov = nalgebra::Matrix3::zeros();
        for p in points {
            let d = p.coords - centre;
            cov += d * d.transpose();
        }
        let eig = cov.symmetric_eigen();
        let top = eig.eigenvalues.max();
        let mut axes: Vec<Vector3<f64>> = (0..3)
            .filter(|&i| eig.eigenvalues[i] > 1e-18 * top.max(f64::MIN_POSITIVE) && eig.eigenvalues[i] > 1e-9 * top)
            .map(|i| eig.eigenvectors.column(i).into_owned())
            .collect();
        axes.truncate(k.saturating_sub(1));
        let m = k + 1 + axes.len();
        let mut a = DMatrix::zeros(m, m);
        for i in 0..k {
            for j in 0..k {
                a[(i, j)] = (points[i] - points[j]).norm().powi(3);
            }
            a[(i, k)] = 1.0;
            a[(k, i)] = 1.0;
            for (d, ax) in axes.iter().enumerate() {
                let c = (points[i].coords - centre).dot(ax);
                a[(i, k + 1 + d)] = c;
                a[(k + 1 + d, i)] = c;
            }
        }
        Polyharmonic { lu: a.lu(), centre, axes }
    }

    pub(super) fn weights(&self, points: &[Point3<f64>], x: &Point3<f64>, w: &mut [f64]) {
        let k = points.len();
        let m = k + 1 + self.axes.len();
        let mut rhs = DVector::zeros(m);
        for i in 0..k {
            rhs[i] = (points[i] - x).norm().powi(3);
        }
        rhs[k] = 1.0;
        for (d, ax) in self.axes.iter().enumerate() {
            rhs[k + 1 + d] = (x.coords - self.centre).dot(ax);
        }
        let sol = self.lu.solve(&rhs).unwrap_or_else(|| DVector::from_element(m, f64::NAN));
        w.copy_from_slice(&sol.as_slice()[..k]);
    }
}
