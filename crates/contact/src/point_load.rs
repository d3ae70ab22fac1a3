//! Boussinesq's normal point load on the elastic half-space: the full interior displacement and
//! stress fields (the surface values are [`crate::boussinesq_deflection`] and
//! [`crate::boussinesq_radial_displacement`]).
//!
//! # Conventions
//!
//! As in the crate root: SI units; the body is the half-space `z >= 0` with `z` pointing into
//! it; the load `P` (N) is compressive positive, a force `P e_z` pushing into the body at the
//! origin; `(x, y, z)` (m) is the field point relative to the load point, `z >= 0` its depth.
//! Displacements are Cartesian `(u_x, u_y, u_z)` (m) with `u_z` positive into the body (along
//! the load); stresses are the Cauchy stress (Pa) in the same frame, tension positive. These
//! functions take Young's modulus `E` and Poisson's ratio `nu` separately (the interior field is
//! not a function of `E* = E / (1 - nu^2)` alone).
//!
//! # Formulas and sources
//!
//! With `G = E / (2 (1 + nu))`, `r^2 = x^2 + y^2` (cylindrical radius),
//! `rho = sqrt(x^2 + y^2 + z^2)` (distance from the load), K. L. Johnson, *Contact Mechanics*
//! (1985), section 3.2, and S. P. Timoshenko and J. N. Goodier, *Theory of Elasticity*, art. 135
//! (neither book was available here; **no equation number is claimed**). The displacement field
//! is the one quoted from Johnson in the solids4foam benchmark `linearElasticity/BoussinesqProblem`
//! (README of `solids4foam/solid-benchmarks`):
//!
//! - `u_r = P / (4 pi G) [r z / rho^3 - (1 - 2 nu) r / (rho (rho + z))]`,
//! - `u_z = P / (4 pi G) [z^2 / rho^3 + 2 (1 - nu) / rho]`,
//!
//! and the cylindrical stress components
//!
//! - `sigma_r     =  P / (2 pi) [(1 - 2 nu) / (rho (rho + z)) - 3 z r^2 / rho^5]`,
//! - `sigma_theta = -P (1 - 2 nu) / (2 pi) [1 / (rho (rho + z)) - z / rho^3]`,
//! - `sigma_z     = -3 P z^3 / (2 pi rho^5)`,
//! - `tau_rz      = -3 P r z^2 / (2 pi rho^5)`,
//!
//! where the usual `(1 - z/rho) / r^2` is written `1 / (rho (rho + z))` (the same number, as
//! `(rho - z)(rho + z) = r^2`), which is finite on the axis `r = 0`. **All these signs were
//! verified here, not taken on trust**: the tests apply Hooke's law to a central-difference
//! gradient of the displacement and recover the stress (relative error <= 1.2e-7, the
//! difference's own truncation; a wrong sign would show as an error of order 1), check the
//! traction-free surface, the divergence-free stress, and the balance of `P` against the
//! traction on a plane, a hemisphere and a cylinder around the load.
//!
//! The Cartesian stress follows without dividing by `r`: with
//! `S = (sigma_r - sigma_theta) / r^2 = P / (2 pi) [(1 - 2 nu)(2 rho + z) / (rho^3 (rho + z)^2) - 3 z / rho^5]`
//! (from `2 / (rho (rho + z)) - z / rho^3 = r^2 (2 rho + z) / (rho^3 (rho + z)^2)`),
//! `sigma_xx = sigma_theta + S x^2`, `sigma_yy = sigma_theta + S y^2`, `sigma_xy = S x y`,
//! `sigma_xz = tau_rz x / r = -3 P x z^2 / (2 pi rho^5)`, `sigma_yz = -3 P y z^2 / (2 pi rho^5)`.
//! (The solids4foam README, as stored here, prints `sigma_xy` with `(1 - z/rho) x y / r^2` where
//! this gives twice that: a factor 2 is missing there. On the surface `z = 0` this form gives
//! `sigma_xy = 2 (1 - 2 nu) P x y / (2 pi r^4) = (sigma_r - sigma_theta) x y / r^2`, as it must,
//! and the Hooke's-law test confirms it in the interior.)

use std::f64::consts::PI;

/// Displacement `(u_x, u_y, u_z)` (m; `u_z` positive into the body) at the point `(x, y, z)`
/// (m, relative to the load point, depth `z >= 0`) of a half-space of Young's modulus `young`
/// (Pa) and Poisson's ratio `poisson`, under Boussinesq's normal point load `p` (N, compressive
/// positive, pushing into the body) at the origin (Johnson section 3.2):
///
/// - `u_x = P / (4 pi G) x [z / rho^3 - (1 - 2 nu) / (rho (rho + z))]` (and `u_y` with `y`),
///   that is `u_r x / r` with `u_r = P / (4 pi G) [r z / rho^3 - (1 - 2 nu) r / (rho (rho + z))]`;
/// - `u_z = P / (4 pi G) [z^2 / rho^3 + 2 (1 - nu) / rho]`,
///
/// `G = E / (2 (1 + nu))`, `rho = sqrt(x^2 + y^2 + z^2)`. On the surface `z = 0` this is
/// `u_z = (1 - nu^2) P / (pi E r)` ([`crate::boussinesq_deflection`]) and
/// `u_r = -(1 - 2 nu)(1 + nu) P / (2 pi E r)` ([`crate::boussinesq_radial_displacement`]).
///
/// Cost: one square root and one division (all powers of `rho` and `rho + z` are taken from
/// `1 / (rho^3 (rho + z))`), no trigonometry; finite on the axis `r = 0`. Infinite (or NaN) at
/// the load point itself. The single reciprocal of `rho^4`-sized products limits `rho` to
/// `1e-70 m < rho < 1e70 m`, which no body reaches.
#[inline]
#[must_use]
pub fn boussinesq_displacement(young: f64, poisson: f64, p: f64, x: f64, y: f64, z: f64) -> [f64; 3] {
    // P / (4 pi G) = P (1 + nu) / (2 pi E).
    let c = p * (1.0 + poisson) / (2.0 * PI * young);
    let rho2 = x * x + y * y + z * z;
    let rho = rho2.sqrt();
    let s = rho + z;
    // inv = 1 / (rho^3 (rho + z)): z / rho^3 = z s inv, 1 / (rho s) = rho^2 inv, 1 / rho = rho^2 s inv.
    let inv = 1.0 / (rho2 * rho * s);
    let radial = c * inv * (z * s - (1.0 - 2.0 * poisson) * rho2);
    let uz = c * inv * s * (z * z + 2.0 * (1.0 - poisson) * rho2);
    [radial * x, radial * y, uz]
}

/// Cauchy stress (Pa, tension positive, symmetric) at the point `(x, y, z)` (m, relative to the
/// load point, depth `z >= 0`, `z` into the body) of a half-space of Young's modulus `young`
/// (Pa) and Poisson's ratio `poisson`, under Boussinesq's normal point load `p` (N,
/// compressive positive) at the origin (Johnson section 3.2; Timoshenko and Goodier art. 135),
/// as `[[s_xx, s_xy, s_xz], [s_xy, s_yy, s_yz], [s_xz, s_yz, s_zz]]`.
///
/// From the cylindrical components (see the [module documentation](self)), with
/// `rho = sqrt(x^2 + y^2 + z^2)`:
///
/// - `sigma_theta = -P (1 - 2 nu) / (2 pi) [1 / (rho (rho + z)) - z / rho^3]`,
/// - `S = (sigma_r - sigma_theta) / r^2 = P / (2 pi) [(1 - 2 nu)(2 rho + z) / (rho^3 (rho + z)^2) - 3 z / rho^5]`,
/// - `sigma_xx = sigma_theta + S x^2`, `sigma_yy = sigma_theta + S y^2`, `sigma_xy = S x y`,
/// - `sigma_xz = -3 P x z^2 / (2 pi rho^5)`, `sigma_yz = -3 P y z^2 / (2 pi rho^5)`,
/// - `sigma_zz = -3 P z^3 / (2 pi rho^5)`,
///
/// which are `sigma_r = P / (2 pi) [(1 - 2 nu) / (rho (rho + z)) - 3 z r^2 / rho^5]` and
/// `tau_rz = -3 P r z^2 / (2 pi rho^5)` rotated to Cartesian axes. Exact on the axis `r = 0`
/// (no division by `r`: there `sigma_xx = sigma_yy = (1 - 2 nu) P / (4 pi z^2)`), and on the
/// surface `z = 0` away from the load `sigma_zz = sigma_xz = sigma_yz = 0` and
/// `sigma_r = -sigma_theta = (1 - 2 nu) P / (2 pi r^2)`. The stress does not depend on `E`
/// (it is statically determined by `P` and `nu`); `young` is taken for symmetry with
/// [`boussinesq_displacement`] and ignored.
///
/// Cost: one square root and one division (from `1 / (rho^5 (rho + z)^2)`), no trigonometry;
/// valid for `1e-40 m < rho < 1e40 m`. Infinite (or NaN) at the load point.
#[inline]
#[must_use]
pub fn boussinesq_stress(young: f64, poisson: f64, p: f64, x: f64, y: f64, z: f64) -> [[f64; 3]; 3] {
    let _ = young;
    let k = p / (2.0 * PI);
    let m = 1.0 - 2.0 * poisson;
    let r2 = x * x + y * y;
    let rho2 = r2 + z * z;
    let rho = rho2.sqrt();
    let s = rho + z;
    let s2 = s * s;
    // inv = 1 / (rho^5 (rho + z)^2): 1 / rho^5 = s^2 inv, 1 / (rho^3 s^2) = rho^2 inv,
    // 1 / (rho s) - z / rho^3 = rho^2 s (rho^2 - z s) inv, and rho^2 - z s = r^2 - z rho.
    let inv = 1.0 / (rho2 * rho2 * rho * s2);
    let sigma_theta = -k * m * inv * rho2 * s * (r2 - z * rho);
    let big_s = k * inv * (m * (2.0 * rho + z) * rho2 - 3.0 * z * s2);
    // -3 P z^2 / (2 pi rho^5), the factor of x and y in sigma_xz, sigma_yz; times z: sigma_zz.
    let shear = -3.0 * k * z * z * s2 * inv;
    let sxx = sigma_theta + big_s * x * x;
    let syy = sigma_theta + big_s * y * y;
    let sxy = big_s * x * y;
    let sxz = shear * x;
    let syz = shear * y;
    let szz = shear * z;
    [[sxx, sxy, sxz], [sxy, syy, syz], [sxz, syz, szz]]
}

#[cfg(test)]
mod tests {
    //! Every test states its bound and prints the measured error (`--nocapture` to see it).

    use super::*;
    use crate::tests::integrate;
    use crate::{boussinesq_deflection, boussinesq_radial_displacement, contact_modulus};
    use std::f64::consts::FRAC_PI_2;

    const YOUNG: f64 = 1.0e5;
    const POISSON: f64 = 0.45;
    const LOAD: f64 = 0.3;

    /// Field points (m) around a load at the origin: on the axis, near the surface, in the
    /// bulk, far away, off the coordinate planes.
    const POINTS: [[f64; 3]; 8] = [
        [0.0, 0.0, 0.01],
        [0.003, 0.0, 0.002],
        [0.002, -0.004, 0.001],
        [-0.01, 0.007, 0.02],
        [0.001, 0.001, 0.0002],
        [0.05, -0.02, 0.03],
        [1e-6, 2e-6, 0.004],
        [-0.02, -0.03, 0.0005],
    ];

    fn max_abs(s: &[[f64; 3]; 3]) -> f64 {
        s.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    /// The displacement gradient `grad[i][j] = d u_i / d x_j` by central differences of step
    /// `h` (m).
    fn gradient(nu: f64, point: [f64; 3], h: f64) -> [[f64; 3]; 3] {
        let mut grad = [[0.0; 3]; 3];
        for j in 0..3 {
            let (mut plus, mut minus) = (point, point);
            plus[j] += h;
            minus[j] -= h;
            let up = boussinesq_displacement(YOUNG, nu, LOAD, plus[0], plus[1], plus[2]);
            let um = boussinesq_displacement(YOUNG, nu, LOAD, minus[0], minus[1], minus[2]);
            for i in 0..3 {
                grad[i][j] = (up[i] - um[i]) / (2.0 * h);
            }
        }
        grad
    }

    #[test]
    fn point_load_stress_is_hookes_law_of_the_displacement() {
        // sigma = lambda tr(eps) I + 2 G eps with eps the symmetric part of a central-difference
        // gradient (step 1e-4 rho: truncation ~1e-8, rounding ~1e-12). Bound 1e-6 relative to the
        // largest stress component, for nu = 0, 0.25, 0.45 (lambda / G = 9 amplifies the trace).
        let mut worst: f64 = 0.0;
        for &nu in &[0.0, 0.25, POISSON] {
            let g = YOUNG / (2.0 * (1.0 + nu));
            let lambda = YOUNG * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
            for point in POINTS {
                let rho = (point[0] * point[0] + point[1] * point[1] + point[2] * point[2]).sqrt();
                let grad = gradient(nu, point, 1e-4 * rho);
                let trace = grad[0][0] + grad[1][1] + grad[2][2];
                let s = boussinesq_stress(YOUNG, nu, LOAD, point[0], point[1], point[2]);
                let scale = max_abs(&s);
                let mut err: f64 = 0.0;
                for i in 0..3 {
                    for j in 0..3 {
                        let eps = 0.5 * (grad[i][j] + grad[j][i]);
                        let hooke = if i == j { lambda * trace } else { 0.0 } + 2.0 * g * eps;
                        err = err.max((s[i][j] - hooke).abs() / scale);
                    }
                }
                println!("nu = {nu}, point {point:?}: Hooke vs closed form {err:.2e}");
                worst = worst.max(err);
            }
        }
        println!("worst {worst:.2e} (bound 1e-6)");
        assert!(worst <= 1e-6);
    }

    #[test]
    fn point_load_stress_is_symmetric_and_matches_the_cylindrical_form() {
        // The Cartesian tensor against the cylindrical components of the module documentation
        // rotated by the azimuth (printed form with (1 - z/rho)/r^2, atan2 and cos/sin), away
        // from the axis. Bound 1e-12 relative to the largest component.
        let mut worst: f64 = 0.0;
        for point in POINTS {
            let [x, y, z] = point;
            let r = x.hypot(y);
            if r < 1e-4 {
                continue;
            }
            let rho = (r * r + z * z).sqrt();
            let k = LOAD / (2.0 * PI);
            let m = 1.0 - 2.0 * POISSON;
            let sr = k * (m * (1.0 - z / rho) / (r * r) - 3.0 * z * r * r / rho.powi(5));
            let st = -k * m * ((1.0 - z / rho) / (r * r) - z / rho.powi(3));
            let sz = -3.0 * k * z.powi(3) / rho.powi(5);
            let trz = -3.0 * k * r * z * z / rho.powi(5);
            let phi = y.atan2(x);
            let (sn, cs) = phi.sin_cos();
            let want = [
                [sr * cs * cs + st * sn * sn, (sr - st) * sn * cs, trz * cs],
                [(sr - st) * sn * cs, sr * sn * sn + st * cs * cs, trz * sn],
                [trz * cs, trz * sn, sz],
            ];
            let s = boussinesq_stress(YOUNG, POISSON, LOAD, x, y, z);
            let scale = max_abs(&s);
            for i in 0..3 {
                for j in 0..3 {
                    worst = worst.max((s[i][j] - want[i][j]).abs() / scale);
                    assert_eq!(s[i][j], s[j][i]);
                }
            }
        }
        println!("Cartesian vs rotated cylindrical: worst {worst:.2e} (bound 1e-12)");
        assert!(worst <= 1e-12);
        // On the axis: sigma_xx = sigma_yy = (1 - 2 nu) P / (4 pi z^2), no shear (bound 1e-15).
        let z = 0.01;
        let s = boussinesq_stress(YOUNG, POISSON, LOAD, 0.0, 0.0, z);
        let want = (1.0 - 2.0 * POISSON) * LOAD / (4.0 * PI * z * z);
        let err = ((s[0][0] - want) / want).abs().max(((s[1][1] - want) / want).abs());
        let zz = ((s[2][2] + 3.0 * LOAD / (2.0 * PI * z * z)) / s[2][2]).abs();
        println!("axis: sigma_xx error {err:.2e}, sigma_zz error {zz:.2e} (bound 1e-15)");
        assert!(err <= 1e-15 && zz <= 1e-15);
        assert!(s[0][1] == 0.0 && s[0][2] == 0.0 && s[1][2] == 0.0);
    }

    #[test]
    fn point_load_surface_is_traction_free() {
        // At z -> 0+ away from the load the surface tractions sigma_zz, sigma_xz, sigma_yz vanish:
        // bound 1e-8 relative to sigma_rr at depth z = 1e-9 r (they scale as (z/r)^2 and (z/r)^3),
        // and exactly 0 at z = 0. There sigma_r = -sigma_theta = (1 - 2 nu) P / (2 pi r^2)
        // (bound 1e-14 relative).
        let mut worst: f64 = 0.0;
        for &(x, y) in &[(0.003f64, 0.0f64), (0.002, -0.004), (-0.01, 0.007)] {
            let r = x.hypot(y);
            let s = boussinesq_stress(YOUNG, POISSON, LOAD, x, y, 1e-9 * r);
            let srr = (s[0][0] * x * x + 2.0 * s[0][1] * x * y + s[1][1] * y * y) / (r * r);
            let t = s[2][2].abs().max(s[0][2].abs()).max(s[1][2].abs()) / srr.abs();
            worst = worst.max(t);
            let s0 = boussinesq_stress(YOUNG, POISSON, LOAD, x, y, 0.0);
            assert!(s0[2][2] == 0.0 && s0[0][2] == 0.0 && s0[1][2] == 0.0);
            let srr0 = (s0[0][0] * x * x + 2.0 * s0[0][1] * x * y + s0[1][1] * y * y) / (r * r);
            let stt0 = (s0[0][0] * y * y - 2.0 * s0[0][1] * x * y + s0[1][1] * x * x) / (r * r);
            let want = (1.0 - 2.0 * POISSON) * LOAD / (2.0 * PI * r * r);
            let e = ((srr0 - want) / want).abs().max(((stt0 + want) / want).abs());
            println!("surface at r = {r:.4e}: traction / sigma_rr at z = 1e-9 r {t:.2e}; sigma_r, sigma_theta at z = 0 error {e:.2e}");
            assert!(e <= 1e-14);
        }
        println!("worst traction ratio {worst:.2e} (bound 1e-8)");
        assert!(worst <= 1e-8);
    }

    #[test]
    fn point_load_equilibrium() {
        let mut report = Vec::new();
        // (1) int sigma_zz dA over the plane z = c is -P: r = c tan(t) maps [0, inf) to
        // [0, pi/2) with the smooth integrand -3 P cos^2 t sin t. Bound 1e-14 relative.
        for &c in &[1e-3, 0.02] {
            let total = integrate(
                |t| {
                    let (sn, cs) = t.sin_cos();
                    let r = c * sn / cs;
                    let s = boussinesq_stress(YOUNG, POISSON, LOAD, r, 0.0, c);
                    s[2][2] * 2.0 * PI * r * c / (cs * cs)
                },
                0.0,
                FRAC_PI_2,
                24,
                4,
            );
            let err = ((total + LOAD) / LOAD).abs();
            report.push(format!("plane z = {c}: int sigma_zz dA = {total:.15e} vs -P, error {err:.2e} (bound 1e-14)"));
            assert!(err <= 1e-14);
        }
        // (2) The hemisphere |x| = a around the load, with outward normal n = x / a: the traction
        // (sigma n)_z integrated over it balances the load, P + int t_z dA = 0 (the flat face is
        // traction-free). Polar angle phi from the z axis; bound 1e-14 relative.
        for &a in &[1e-3, 0.05] {
            let total = integrate(
                |phi| {
                    let (sn, cs) = phi.sin_cos();
                    let (x, z) = (a * sn, a * cs);
                    let s = boussinesq_stress(YOUNG, POISSON, LOAD, x, 0.0, z);
                    (s[2][0] * sn + s[2][2] * cs) * 2.0 * PI * a * a * sn
                },
                0.0,
                FRAC_PI_2,
                24,
                4,
            );
            let err = ((LOAD + total) / LOAD).abs();
            report.push(format!("hemisphere a = {a}: P + int t_z dA = {:.3e} N, relative {err:.2e} (bound 1e-14)", LOAD + total));
            assert!(err <= 1e-14);
        }
        // (3) A cylinder of radius b and depth h: bottom (n = e_z, t_z = sigma_zz) plus side
        // (n = e_r, t_z = tau_rz). Side and bottom each carry part of P (reported). Bound 1e-13.
        for &(b, h) in &[(0.01, 0.01), (0.02, 0.005), (0.005, 0.03)] {
            let bottom = integrate(
                |r| boussinesq_stress(YOUNG, POISSON, LOAD, r, 0.0, h)[2][2] * 2.0 * PI * r,
                0.0,
                b,
                24,
                8,
            );
            let side = integrate(
                |z| boussinesq_stress(YOUNG, POISSON, LOAD, b, 0.0, z)[0][2] * 2.0 * PI * b,
                0.0,
                h,
                24,
                8,
            );
            let err = ((LOAD + bottom + side) / LOAD).abs();
            report.push(format!(
                "cylinder b = {b}, h = {h}: bottom {:.4} P, side {:.4} P, residual {err:.2e} (bound 1e-13)",
                -bottom / LOAD,
                -side / LOAD
            ));
            assert!(err <= 1e-13);
        }
        for line in report {
            println!("{line}");
        }
    }

    #[test]
    fn point_load_surface_matches_the_crate_root() {
        // At z = 0: u_z = boussinesq_deflection(E*, P, r) and (u_x, u_y) = u_r (x, y) / r with
        // u_r = boussinesq_radial_displacement(E*, nu, P, r), E* = E / (1 - nu^2). Bound 1e-14.
        let mut worst: f64 = 0.0;
        for &nu in &[0.0, 0.3, POISSON, 0.5] {
            let e_star = contact_modulus(YOUNG, nu);
            for &(x, y) in &[(0.003f64, 0.0f64), (0.002, -0.004), (-0.01, 0.007), (1e-5, 0.0)] {
                let r = x.hypot(y);
                let u = boussinesq_displacement(YOUNG, nu, LOAD, x, y, 0.0);
                let w = boussinesq_deflection(e_star, LOAD, r);
                let ur = boussinesq_radial_displacement(e_star, nu, LOAD, r);
                let ew = ((u[2] - w) / w).abs();
                let er = ((u[0] - ur * x / r).abs() + (u[1] - ur * y / r).abs()) / w;
                worst = worst.max(ew).max(er);
            }
        }
        println!("surface vs boussinesq_deflection / _radial_displacement: worst {worst:.2e} (bound 1e-14)");
        assert!(worst <= 1e-14);
        // Incompressible: no radial surface displacement; and signs: u_z > 0 (into the body),
        // surface u_r < 0 (toward the load) for nu < 1/2.
        let u = boussinesq_displacement(YOUNG, 0.5, LOAD, 0.003, 0.0, 0.0);
        assert!(u[0].abs() <= 1e-15 * u[2]);
        let u = boussinesq_displacement(YOUNG, POISSON, LOAD, 0.003, 0.0, 0.0);
        assert!(u[2] > 0.0 && u[0] < 0.0);
        // On the axis: u = (0, 0, P (3 - 2 nu) / (4 pi G z)) (bound 1e-15).
        let z = 0.01;
        let u = boussinesq_displacement(YOUNG, POISSON, LOAD, 0.0, 0.0, z);
        let g = YOUNG / (2.0 * (1.0 + POISSON));
        let want = LOAD * (3.0 - 2.0 * POISSON) / (4.0 * PI * g * z);
        let err = ((u[2] - want) / want).abs();
        println!("axis u_z = P (3 - 2 nu) / (4 pi G z): error {err:.2e} (bound 1e-15)");
        assert!(err <= 1e-15 && u[0] == 0.0 && u[1] == 0.0);
    }

    #[test]
    fn point_load_stress_is_divergence_free() {
        // sum_j d sigma_ij / d x_j = 0 (no body force) by central differences of step 1e-4 rho:
        // bound 1e-6 relative to max|sigma| / rho.
        let mut worst: f64 = 0.0;
        for point in POINTS {
            let rho = (point[0] * point[0] + point[1] * point[1] + point[2] * point[2]).sqrt();
            let h = 1e-4 * rho;
            let mut div = [0.0; 3];
            for j in 0..3 {
                let (mut plus, mut minus) = (point, point);
                plus[j] += h;
                minus[j] -= h;
                let sp = boussinesq_stress(YOUNG, POISSON, LOAD, plus[0], plus[1], plus[2]);
                let sm = boussinesq_stress(YOUNG, POISSON, LOAD, minus[0], minus[1], minus[2]);
                for i in 0..3 {
                    div[i] += (sp[i][j] - sm[i][j]) / (2.0 * h);
                }
            }
            let scale = max_abs(&boussinesq_stress(YOUNG, POISSON, LOAD, point[0], point[1], point[2])) / rho;
            let err = div.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale;
            println!("point {point:?}: |div sigma| rho / max|sigma| = {err:.2e}");
            worst = worst.max(err);
        }
        println!("worst {worst:.2e} (bound 1e-6)");
        assert!(worst <= 1e-6);
    }
}
