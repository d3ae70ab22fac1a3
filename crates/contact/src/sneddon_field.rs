//! The surface field of Sneddon's rigid **sphere** (the exact profile
//! `f(rho) = R - sqrt(R^2 - rho^2)`, not Hertz's paraboloid) pressed to a depth `D`, and
//! [`AxisymmetricProfile`], an allocation-free evaluator of axisymmetric surface profiles (that
//! sphere, or a uniform pressure disc) for a real-time loop.
//!
//! Conventions as in the crate root: SI units, half-space `z >= 0` with `z` into the body,
//! normal displacement `w` positive into the body, radial displacement `u_r` positive outward
//! (so `u_r <= 0` under a compressive load), `rho` the surface distance from the axis.
//!
//! # Sneddon's representation
//!
//! I. N. Sneddon, "The relation between load and penetration in the axisymmetric Boussinesq
//! problem for a punch of arbitrary profile", *Int. J. Eng. Sci.* 3 (1965). The paper was not
//! available here, so **no equation number is claimed**: the representation below is stated in
//! full and was checked in the tests (flat punch, Hertz's paraboloid, the existing
//! [`crate::sneddon_sphere_force`], and a two-dimensional quadrature of Boussinesq's kernel over
//! the pressure derived from it). For a rigid frictionless punch of profile `f` (`f(0) = 0`)
//! at depth `D` on a half-space of contact modulus `E*`, with contact radius `a`:
//!
//! - `chi(t) = D - t int_0^t f'(x) / sqrt(t^2 - x^2) dx` for `0 <= t <= a`;
//! - a smooth punch (pressure vanishing at the edge) has `chi(a) = 0`, which fixes `a`;
//! - the force is `F = 2 E* int_0^a chi(t) dt`;
//! - the normal surface displacement is `w(rho) = (2/pi) int_0^min(rho, a) chi(t) / sqrt(rho^2 - t^2) dt`,
//!   which inside (`rho <= a`) is `D - f(rho)` (Abel's inversion of the definition of `chi`);
//!   with `t = rho sin(theta)` it is `w = (2/pi) int_0^theta_a chi(rho sin theta) dtheta`,
//!   `theta_a = asin(min(a/rho, 1))`, a smooth integrand;
//! - the contact pressure (Abel's inversion of the same representation, derived here) is
//!   `p(rho) = -(E*/pi) int_rho^a chi'(t) / sqrt(t^2 - rho^2) dt`;
//! - the force carried within radius `rho` (exchanging the order of integration in
//!   `2 pi int_0^rho p(s) s ds`, derived here) is
//!   `F(rho) = F + 2 E* int_rho^a sqrt(t^2 - rho^2) chi'(t) dt`.
//!
//! For the flat punch (`f = 0`, `chi = D`) these give `w = (2/pi) D asin(a/rho)` and
//! `F = 2 a E* D`; for Hertz's paraboloid (`f = x^2/(2R)`, `chi = (a^2 - t^2)/R`) they give
//! [`crate::hertz_deflection`] and [`crate::hertz_force`] exactly (tested).
//!
//! # The sphere
//!
//! With `f'(x) = x / sqrt(R^2 - x^2)`, `int_0^t x dx / (sqrt(R^2 - x^2) sqrt(t^2 - x^2)) = atanh(t/R)`
//! (put `u = x^2`), so
//!
//! `chi(t) = D - t atanh(t/R)`,
//!
//! `chi(a) = 0` is `D = a atanh(a/R)` ([`crate::sneddon_sphere_contact_radius`]) and
//! `2 int_0^a chi = (a^2 + R^2) atanh(a/R) - a R` gives [`crate::sneddon_sphere_force`]
//! (`F / E* = R^2 [(1 + x^2) atanh x - x]`, `x = a/R`). Write `g(t) = t atanh(t/R)`, so that
//! `-chi'(t) = g'(t) = atanh(t/R) + R t / (R^2 - t^2) >= 0`. Then, with `t = sqrt(rho^2 + s^2)`:
//!
//! - pressure: `p(rho) = (E*/pi) int_0^sqrt(a^2 - rho^2) [atanh(t/R)/t + R/(R^2 - t^2)] ds`
//!   ([`sneddon_sphere_pressure`]). It has no elementary closed form: at the centre it is
//!   `p(0) = (E*/pi) [D/a + chi_2(a/R)]` with Legendre's chi function
//!   `chi_2(x) = (Li_2(x) - Li_2(-x))/2 = sum_k x^(2k+1)/(2k+1)^2` (derived here by writing
//!   `g'(t)/t = int_0^1 2 R^3 / (R^2 - l^2 t^2)^2 dl`; checked in the tests), which tends to
//!   Hertz's `2 E* a / (pi R)` as `a/R -> 0`. The integrand is analytic in `s`, so Gauss-Legendre
//!   quadrature converges geometrically.
//! - force within `rho`: with `F = 2 E* int_0^a chi = -2 E* int_0^a t chi'(t) dt` (by parts,
//!   as `chi(a) = 0`), the `F(rho)` above becomes
//!   `F(rho) / (2 E*) = int_0^rho t g'(t) dt + rho^2 int_rho^a g'(t) / (t + sqrt(t^2 - rho^2)) dt`,
//!   where `int_0^rho t g'(t) dt = (R^2/2) [(1 + rho^2/R^2) atanh(rho/R) - rho/R]`. Both terms
//!   are positive, so this keeps full precision as `rho -> 0` (the difference form
//!   `F - 2 E* int ...` would lose `(a/rho)^2` ulps). With `t = rho cosh(u)` the last integral is
//!   `int_0^acosh(a/rho) g'(rho cosh u) (1 - exp(-2u))/2 du`, smooth.
//! - radial surface displacement: by the ring property documented at
//!   [`crate::boussinesq_radial_displacement`],
//!   `u_r(rho) = -(1 - 2 nu) F(rho) / (2 pi (1 - nu) E* rho)`, which outside the contact is
//!   exactly Boussinesq's radial displacement of the total force; `F(rho) / E*` depends on the
//!   geometry only ([`sneddon_sphere_radial_displacement`]). This uses the **exact** Sneddon
//!   pressure (through `F(rho)`), not Hertz's shape.
//!
//! # Quadrature
//!
//! Every integral above is done by a 16-point Gauss-Legendre rule on panels graded toward the
//! end of the interval nearest the integrand's singularity (at `t = R`: `atanh` and the pole of
//! `g'`), the first panel twice as wide as its distance to that singularity and each next one
//! twice as wide again, so that on each panel the singularity lies at least one half-width
//! beyond its end (Bernstein ellipse parameter >= 2 + sqrt 3, error <= ~3.7^-32 per panel). For
//! `a/R <= 0.5` that is a single panel of 16 points. Accuracy, checked against 40-digit
//! references: the deflection to 5e-16 relative for `D/R` from 0.01 to 5 (the last with `a`
//! within `1e-4 R` of `R`), the pressure to 5e-16 for `D/R <= 1`, the force within `rho` (so
//! `u_r`) to 4e-15 for `D/R <= 3` and 2e-13 at `D/R = 5`.

use crate::{
    disc_centre_deflection, disc_deflection, disc_radial_displacement, sneddon_force_shape,
    sneddon_sphere_contact_radius, sneddon_sphere_force,
};
use std::f64::consts::{FRAC_2_PI, FRAC_PI_2, PI};

/// The positive nodes and their weights of the 16-point Gauss-Legendre rule on `[-1, 1]` (the
/// rule is symmetric), to the last place (computed with 50-digit arithmetic; the tests check them
/// against [`crate::quadrature::gauss_legendre`]). A constant so that the evaluators allocate
/// nothing.
const GAUSS_16: [(f64, f64); 8] = [
    (0.9894009349916499, 0.027152459411754096),
    (0.9445750230732326, 0.062253523938647894),
    (0.8656312023878318, 0.09515851168249279),
    (0.755404408355003, 0.12462897125553388),
    (0.6178762444026438, 0.14959598881657674),
    (0.45801677765722737, 0.16915651939500254),
    (0.2816035507792589, 0.18260341504492358),
    (0.09501250983763744, 0.1894506104550685),
];

/// The most panels [`graded_nodes`] lays: the widths double from at least `1e-15` of the
/// interval, so 60 panels always reach its start.
const MAX_PANELS: usize = 60;

/// Visits the nodes `x` and weights `w` of a composite 16-point Gauss-Legendre rule on
/// `[lo, hi]`, so that `sum w f(x)` approximates `int_lo^hi f`, for an integrand analytic on
/// the interval whose nearest singularity lies a distance `gap` beyond `hi`. The panels are
/// laid from `hi` down: the first of width `2 gap`, each next twice as wide, none wider than
/// `max_width`, the last reaching `lo`.
#[inline]
fn graded_nodes(lo: f64, hi: f64, gap: f64, max_width: f64, mut visit: impl FnMut(f64, f64)) {
    if hi <= lo || hi.is_nan() || lo.is_nan() {
        return;
    }
    let mut top = hi;
    let mut width = (2.0 * gap).max((hi - lo) * 1e-15).min(max_width);
    for _ in 0..MAX_PANELS {
        let bottom = top - width;
        if bottom <= lo || bottom.is_nan() {
            break;
        }
        panel(bottom, top, &mut visit);
        top = bottom;
        width = (2.0 * width).min(max_width);
    }
    panel(lo, top, &mut visit);
}

/// The 16 nodes and weights of one panel `[lo, hi]`.
#[inline]
fn panel(lo: f64, hi: f64, visit: &mut impl FnMut(f64, f64)) {
    let mid = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    for &(x, w) in &GAUSS_16 {
        visit(mid - half * x, half * w);
        visit(mid + half * x, half * w);
    }
}

/// `int_lo^hi f` by [`graded_nodes`].
#[inline]
fn graded_integral(f: impl Fn(f64) -> f64, lo: f64, hi: f64, gap: f64, max_width: f64) -> f64 {
    let mut sum = 0.0;
    graded_nodes(lo, hi, gap, max_width, |x, w| sum += w * f(x));
    sum
}

/// Sneddon's `chi(t) = D - t atanh(t/R)` for the sphere of radius `r` at depth `d`.
#[inline]
fn sphere_chi(r: f64, d: f64, t: f64) -> f64 {
    d - t * (t / r).atanh()
}

/// `g'(t) = -chi'(t) = atanh(t/R) + R t / (R^2 - t^2)` for the sphere of radius `r`.
#[inline]
fn sphere_chi_slope(r: f64, t: f64) -> f64 {
    (t / r).atanh() + r * t / ((r - t) * (r + t))
}

/// The sphere's indenter profile `f(rho) = R - sqrt(R^2 - rho^2)`, written
/// `rho^2 / (R + sqrt(R^2 - rho^2))` (no cancellation at small `rho`).
#[inline]
fn sphere_profile(r: f64, rho: f64) -> f64 {
    rho * rho / (r + ((r - rho) * (r + rho)).sqrt())
}

/// Sneddon's outside deflection `(2/pi) int_0^theta_a chi(rho sin theta) dtheta`,
/// `theta_a = asin(a/rho)`, for any `chi` analytic on `[0, a]` whose singularity nearest the
/// interval lies at `t = +-t_sing` (`t_sing = R` for the sphere, `+inf` for a polynomial).
fn representation_outside(chi: impl Fn(f64) -> f64, a: f64, t_sing: f64, rho: f64) -> f64 {
    let theta_a = (a / rho).min(1.0).asin();
    // Distance from theta_a to the nearest singularity of chi(rho sin theta): sin theta =
    // t_sing / rho, real beyond theta_a if t_sing < rho, else at pi/2 + i acosh(t_sing / rho).
    let q = t_sing / rho;
    let gap = if q < 1.0 { q.asin() - theta_a } else { (FRAC_PI_2 - theta_a).hypot(q.acosh()) };
    FRAC_2_PI * graded_integral(|theta| chi(rho * theta.sin()), 0.0, theta_a, gap, f64::INFINITY)
}

/// The sphere's outside deflection (m), `rho > a`: [`representation_outside`] with
/// `chi(t) = D - t atanh(t/R)`.
#[inline]
fn sphere_outside_deflection(r: f64, d: f64, a: f64, rho: f64) -> f64 {
    representation_outside(|t| sphere_chi(r, d, t), a, r, rho)
}

/// Sneddon's sphere pressure over the modulus, `p(rho) / E*` (-), for `rho < a`:
/// `(1/pi) int_0^sqrt(a^2 - rho^2) [atanh(t/R)/t + R/(R^2 - t^2)] ds`, `t = sqrt(rho^2 + s^2)`.
fn sphere_pressure_over_modulus(r: f64, a: f64, rho: f64) -> f64 {
    let top = ((a - rho) * (a + rho)).sqrt();
    // The integrand is singular at t = R, s = sqrt(R^2 - rho^2).
    let gap = ((r - rho) * (r + rho)).sqrt() - top;
    let integral = graded_integral(
        |s| {
            let t = (rho * rho + s * s).sqrt();
            (t / r).atanh() / t + r / ((r - t) * (r + t))
        },
        0.0,
        top,
        gap,
        f64::INFINITY,
    );
    integral / PI
}

/// The force carried within radius `rho` over the modulus, `F(rho) / E*` (m^2), for
/// `0 < rho < a`: `R^2 [(1 + y^2) atanh y - y] + 2 rho^2 int_0^acosh(a/rho) g'(rho cosh u) (1 - e^(-2u))/2 du`,
/// `y = rho/R` (see the module documentation). Below `rho = 1e-7 a` the leading term
/// `pi rho^2 p(0) / E*` (relative error `O(rho^2/a^2) < 1e-13`).
fn sphere_load_within(r: f64, a: f64, rho: f64) -> f64 {
    if rho < 1e-7 * a {
        return PI * rho * rho * sphere_pressure_over_modulus(r, a, 0.0);
    }
    let u_top = (a / rho).acosh();
    // g'(rho cosh u) is singular at cosh u = R / rho.
    let gap = (r / rho).acosh() - u_top;
    // Panels at most 2 wide in u: the integrand grows like e^u.
    let integral = graded_integral(
        |u| {
            let e = u.exp();
            let t = 0.5 * rho * (e + 1.0 / e);
            sphere_chi_slope(r, t) * (-0.5 * (-2.0 * u).exp_m1())
        },
        0.0,
        u_top,
        gap,
        2.0,
    );
    r * r * sneddon_force_shape(rho / r) + 2.0 * rho * rho * integral
}

/// `-(1 - 2 nu) / (2 pi (1 - nu))`: the radial surface displacement is this times
/// `F(rho) / (E* rho)` (ring property of [`crate::boussinesq_radial_displacement`]).
#[inline]
fn radial_factor(poisson: f64) -> f64 {
    -(1.0 - 2.0 * poisson) / (2.0 * PI * (1.0 - poisson))
}

/// Normal surface displacement `w` (m, downward positive, `w >= 0`) at distance `rho` (m) from
/// the axis of a rigid **sphere** of radius `r` (m) pressed to depth `d` (m), Sneddon (1965).
/// It does not depend on the modulus at a given depth. With `a` from
/// [`crate::sneddon_sphere_contact_radius`] (`D = a atanh(a/R)`):
///
/// - inside, `rho <= a`: `w = D - (R - sqrt(R^2 - rho^2))` (the indenter's profile; `w(0) = D`,
///   `w(a) = D - R + sqrt(R^2 - a^2)`);
/// - outside, `rho > a`: `w = (2/pi) int_0^a chi(t) / sqrt(rho^2 - t^2) dt
///   = (2/pi) int_0^asin(a/rho) chi(rho sin theta) dtheta`, `chi(t) = D - t atanh(t/R)`, by
///   graded Gauss-Legendre quadrature (see the module documentation).
///
/// Continuous at `rho = a`, with the slope of the profile there (the pressure vanishes at the
/// edge); far away `w -> F / (pi E* rho)` with `F` from [`crate::sneddon_sphere_force`]; as
/// `D/R -> 0` it tends to [`crate::hertz_deflection`] (relative difference `O(D/R)`).
/// Accurate to 1e-15 relative (tested against 40-digit references for `D/R` from 0.01 to 5);
/// costs a contact-radius solve plus 16 sines and 16 `atanh` outside the contact for
/// `a/R <= 0.5` ([`AxisymmetricProfile`] keeps the radius). 0 for `d <= 0`.
#[must_use]
pub fn sneddon_sphere_deflection(r: f64, d: f64, rho: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let a = sneddon_sphere_contact_radius(r, d);
    let rho = rho.abs();
    if rho <= a {
        return d - sphere_profile(r, rho);
    }
    sphere_outside_deflection(r, d, a, rho)
}

/// Contact pressure (Pa, compressive positive) at distance `rho` (m) under a rigid **sphere** of
/// radius `r` (m) pressed to depth `d` (m) into a half-space of contact modulus `e_star` (Pa),
/// Sneddon (1965): for `rho < a`
///
/// `p(rho) = -(E*/pi) int_rho^a chi'(t) / sqrt(t^2 - rho^2) dt
///         = (E*/pi) int_0^sqrt(a^2 - rho^2) [atanh(t/R)/t + R/(R^2 - t^2)] ds`, `t = sqrt(rho^2 + s^2)`,
///
/// and 0 outside. No elementary closed form (at the centre
/// `p(0) = (E*/pi) [D/a + chi_2(a/R)]`, Legendre's chi function); it vanishes like
/// `sqrt(a - rho)` at the edge, integrates to [`crate::sneddon_sphere_force`], and tends to
/// [`crate::hertz_pressure`] as `D/R -> 0`. Derived here from Sneddon's representation (see the
/// module documentation) and checked by a two-dimensional quadrature of Boussinesq's kernel,
/// which reproduces the indenter's profile inside and [`sneddon_sphere_deflection`] outside.
/// 0 for `d <= 0`.
#[must_use]
pub fn sneddon_sphere_pressure(e_star: f64, r: f64, d: f64, rho: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let a = sneddon_sphere_contact_radius(r, d);
    let rho = rho.abs();
    if rho >= a {
        return 0.0;
    }
    e_star * sphere_pressure_over_modulus(r, a, rho)
}

/// Radial surface displacement `u_r` (m, outward positive; `u_r <= 0`, toward the axis) at
/// distance `rho` (m) under a rigid **sphere** of radius `r` (m) at depth `d` (m) on a body of
/// Poisson's ratio `poisson`, Sneddon (1965), from the ring property of
/// [`crate::boussinesq_radial_displacement`]: `u_r = -(1 - 2 nu) F(rho) / (2 pi (1 - nu) E* rho)`
/// with `F(rho)` the force carried within `rho` by the **exact** Sneddon pressure
/// ([`sneddon_sphere_pressure`]):
///
/// - outside, `rho >= a`: `F(rho) = F`, so
///   `u_r = -(1 - 2 nu) R^2 [(1 + x^2) atanh x - x] / (2 pi (1 - nu) rho)`, `x = a/R`: exactly
///   Boussinesq's radial displacement of the total force ([`crate::sneddon_sphere_force`]);
/// - inside, `rho < a`: `F(rho) / E* = R^2 [(1 + y^2) atanh y - y]
///   + 2 rho^2 int_rho^a g'(t) / (t + sqrt(t^2 - rho^2)) dt`, `y = rho/R`,
///   `g'(t) = atanh(t/R) + R t / (R^2 - t^2)` (derived in the module documentation; for the
///   paraboloid the same steps give Johnson's `[1 - (1 - rho^2/a^2)^(3/2)]` shape of
///   [`crate::hertz_radial_displacement`]).
///
/// `F(rho) / E*` is fixed by the geometry, so no modulus is needed. Continuous at `a`; 0 at
/// `rho = 0`, for `d <= 0` and for an incompressible body (`nu = 1/2`).
#[must_use]
pub fn sneddon_sphere_radial_displacement(poisson: f64, r: f64, d: f64, rho: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let rho = rho.abs();
    if rho == 0.0 {
        return 0.0;
    }
    let a = sneddon_sphere_contact_radius(r, d);
    let load = if rho >= a { r * r * sneddon_force_shape(a / r) } else { sphere_load_within(r, a, rho) };
    radial_factor(poisson) * load / rho
}

/// Depth `D` (m) at which a rigid **sphere** of radius `r` (m) carries the force `f` (N) on a
/// half-space of contact modulus `e_star` (Pa), Sneddon (1965): the inverse of
/// [`crate::sneddon_sphere_force`]. Solves `(1 + x^2) atanh(x) - x = F / (E* R^2)` for
/// `x = a/R` by Newton's method from `x = min((3 F / (4 E* R^2))^(1/3), tanh(F / (E* R^2) + 1))`,
/// which lies above the root (the left side is at least `(4/3) x^3`, and at least
/// `atanh(x) - 1`); the left side is increasing and convex, so the iterates decrease
/// monotonically to it. Then `D = a atanh(a/R)`. Tends to [`crate::hertz_depth`] as
/// `F / (E* R^2) -> 0`. 0 for `f <= 0`; the largest representable depth (about `18.7 R`) when
/// `F / (E* R^2)` exceeds about 17.
#[must_use]
pub fn sneddon_sphere_depth_for_force(e_star: f64, r: f64, f: f64) -> f64 {
    if f <= 0.0 {
        return 0.0;
    }
    let target = f / (e_star * r * r);
    let x_max = 1.0 - f64::EPSILON / 2.0;
    let mut x = (0.75 * target).cbrt().min((target + 1.0).tanh()).min(x_max);
    if sneddon_force_shape(x) > target {
        for _ in 0..200 {
            let g = sneddon_force_shape(x) - target;
            let dg = 2.0 * x * x.atanh() + 2.0 * x * x / ((1.0 - x) * (1.0 + x));
            let next = x - g / dg;
            if next >= x || next <= 0.0 || next.is_nan() {
                break;
            }
            let step = x - next;
            x = next;
            if step <= 1e-16 * x {
                break;
            }
        }
    }
    r * x * x.atanh()
}

// --------------------------------------------------------------------------------------------
// A fast evaluator of axisymmetric surface profiles.
// --------------------------------------------------------------------------------------------

/// Number of terms of the multipole series of [`AxisymmetricProfile`]: at `rho = 2a` the
/// truncation is below `1.1e-8` relative (see [`AxisymmetricProfile`]).
pub const PROFILE_SERIES_TERMS: usize = 10;

/// Which surface load an [`AxisymmetricProfile`] describes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum ProfileShape {
    /// Sneddon's rigid sphere of this radius (m).
    SneddonSphere { radius: f64 },
    /// A uniform pressure on a disc.
    UniformDisc,
}

/// The normal and radial surface displacement of an axisymmetric surface load on the
/// half-space, precomputed for fast repeated evaluation: Sneddon's rigid sphere
/// ([`AxisymmetricProfile::sneddon_sphere`]) or a uniform pressure disc
/// ([`AxisymmetricProfile::uniform_disc`]). Fixed size, no heap, `Copy`; [`eval`](Self::eval)
/// allocates nothing.
///
/// # Evaluation
///
/// With `a` the loaded radius ([`contact_radius`](Self::contact_radius)):
///
/// - `rho >= 2a`: the multipole series (below), one division and ten multiply-adds; `u_r` is
///   exactly Boussinesq's `-(1 - 2 nu) F / (2 pi (1 - nu) E* rho)` (ring property of
///   [`crate::boussinesq_radial_displacement`]);
/// - `a < rho < 2a`: the sphere by Sneddon's quadrature (as [`sneddon_sphere_deflection`]), the
///   disc by its closed form ([`crate::disc_deflection`]);
/// - `rho <= a`: the exact inside forms (the sphere's profile and the radial displacement of
///   [`sneddon_sphere_radial_displacement`]; the disc's [`crate::disc_deflection`] and
///   [`crate::disc_radial_displacement`]).
///
/// # The multipole series
///
/// Outside the loaded radius, `1 / sqrt(rho^2 - t^2) = (1/rho) sum_n b_n (t/rho)^(2n)` with
/// `b_n = (2n - 1)!! / (2n)!!` (`b_0 = 1`, `b_n = b_(n-1) (2n - 1) / (2n)`: the series of
/// `1 / sqrt(1 - x^2)`) turns Sneddon's outside deflection into
///
/// `w(rho) = (2 / (pi rho)) sum_n b_n m_n / rho^(2n)`, `m_n = int_0^a chi(t) t^(2n) dt`,
///
/// (`m_0 = F / (2 E*)`, so the leading term is Boussinesq's `F / (pi E* rho)`). For a general
/// axisymmetric pressure `p(s)` the same expansion of Boussinesq's kernel averaged over the
/// azimuth (Legendre's addition theorem, `P_2n(0)^2 = b_n^2`) gives
/// `w = (1 / (pi E* rho)) sum_n b_n^2 Q_n / rho^(2n)`, `Q_n = int_0^a p(s) s^(2n) 2 pi s ds`,
/// and for the uniform disc `Q_n = F a^(2n) / (n + 1)`. Both are stored as
/// `w = (1/rho) sum_n c_n (a/rho)^(2n)`, `n < PROFILE_SERIES_TERMS` (10), the sphere's moments by
/// the quadrature of the module documentation, once, in the constructor.
///
/// Truncation: `chi` is non-negative and non-increasing, so (Chebyshev's integral inequality)
/// `m_n <= m_0 a^(2n) / (2n + 1)`, and the terms from `n = N` on sum to at most
/// `b_N y^N / ((2N + 1)(1 - y))` times the leading one, `y = (a/rho)^2`: at `rho = 2a`,
/// `N = 10`, below `1.1e-8` (the disc: `b_N^2 y^N / ((N + 1)(1 - y)) < 3.6e-9`). Measured
/// against the direct quadrature over `[2a, 50a]`: see the tests.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisymmetricProfile {
    shape: ProfileShape,
    e_star: f64,
    poisson: f64,
    /// Loaded radius `a` (m).
    contact_radius: f64,
    /// Total force `F` (N).
    force: f64,
    /// The sphere's depth `D`, or the disc's centre deflection (m).
    depth: f64,
    /// `u_r = radial / rho` outside the loaded radius: `-(1 - 2 nu) F / (2 pi (1 - nu) E*)` (m^2).
    radial: f64,
    /// `w = (1/rho) sum_n series[n] (a/rho)^(2n)` for `rho >= 2a` (m^2).
    series: [f64; PROFILE_SERIES_TERMS],
}

impl AxisymmetricProfile {
    /// Sneddon's rigid **sphere** of radius `r` (m) pressed to depth `d` (m) into a half-space
    /// of contact modulus `e_star` (Pa) and Poisson's ratio `poisson`: contact radius from
    /// [`crate::sneddon_sphere_contact_radius`], force from [`crate::sneddon_sphere_force`], and
    /// the series moments `m_n = int_0^a chi(t) t^(2n) dt` by one graded 16-point quadrature
    /// (16 `atanh` for `a/R <= 0.5`). `d <= 0`: no contact, every displacement 0.
    #[must_use]
    pub fn sneddon_sphere(e_star: f64, poisson: f64, r: f64, d: f64) -> Self {
        let mut profile = Self {
            shape: ProfileShape::SneddonSphere { radius: r },
            e_star,
            poisson,
            contact_radius: 0.0,
            force: 0.0,
            depth: d.max(0.0),
            radial: 0.0,
            series: [0.0; PROFILE_SERIES_TERMS],
        };
        if d <= 0.0 {
            return profile;
        }
        let a = sneddon_sphere_contact_radius(r, d);
        profile.contact_radius = a;
        profile.force = sneddon_sphere_force(e_star, r, d);
        profile.radial = radial_factor(poisson) * r * r * sneddon_force_shape(a / r);
        // m_n / a^(2n) = int_0^a chi(t) (t/a)^(2n) dt, all at once.
        let mut moments = [0.0; PROFILE_SERIES_TERMS];
        graded_nodes(0.0, a, r - a, f64::INFINITY, |t, w| {
            let y = (t / a) * (t / a);
            let mut term = w * sphere_chi(r, d, t);
            for m in &mut moments {
                *m += term;
                term *= y;
            }
        });
        let mut b = 1.0;
        for (n, (c, m)) in profile.series.iter_mut().zip(moments).enumerate() {
            if n > 0 {
                b *= (2 * n - 1) as f64 / (2 * n) as f64;
            }
            *c = FRAC_2_PI * b * m;
        }
        profile
    }

    /// A uniform pressure `F / (pi a^2)` on a disc of radius `a` (m) carrying the total force `f`
    /// (N) on a half-space of contact modulus `e_star` (Pa) and Poisson's ratio `poisson`; the
    /// exact functions are [`crate::disc_deflection`] and [`crate::disc_radial_displacement`],
    /// the series coefficients `c_n = b_n^2 F / ((n + 1) pi E*)`. `depth()` is the centre
    /// deflection [`crate::disc_centre_deflection`]. `a = 0` is Boussinesq's point load (the
    /// series reduces to its first term, exact). `f = 0`: every displacement 0.
    #[must_use]
    pub fn uniform_disc(e_star: f64, poisson: f64, a: f64, f: f64) -> Self {
        let a = a.abs();
        let mut series = [0.0; PROFILE_SERIES_TERMS];
        let mut b = 1.0;
        for (n, c) in series.iter_mut().enumerate() {
            if n > 0 {
                b *= (2 * n - 1) as f64 / (2 * n) as f64;
            }
            *c = b * b * f / ((n + 1) as f64 * PI * e_star);
        }
        Self {
            shape: ProfileShape::UniformDisc,
            e_star,
            poisson,
            contact_radius: a,
            force: f,
            depth: if f == 0.0 { 0.0 } else { disc_centre_deflection(e_star, a, f) },
            radial: radial_factor(poisson) * f / e_star,
            series,
        }
    }

    /// Total force `F` (N).
    #[must_use]
    pub fn force(&self) -> f64 {
        self.force
    }

    /// Loaded (contact) radius `a` (m): the sphere's contact radius, or the disc's radius.
    #[must_use]
    pub fn contact_radius(&self) -> f64 {
        self.contact_radius
    }

    /// Depth (m): the sphere's indentation depth `D` (`w(0)`), or the disc's centre deflection
    /// `2 F / (pi a E*)`.
    #[must_use]
    pub fn depth(&self) -> f64 {
        self.depth
    }

    /// The surface displacement `(w, u_r)` (m) at distance `rho` (m) from the axis: `w`
    /// downward positive, `u_r` outward positive (`<= 0`). The multipole series for
    /// `rho >= 2a` (one division), the direct forms nearer (see the type's documentation).
    /// The sign of `rho` is ignored.
    #[inline]
    #[must_use]
    pub fn eval(&self, rho: f64) -> (f64, f64) {
        let rho = rho.abs();
        let a = self.contact_radius;
        if rho >= 2.0 * a {
            if self.force == 0.0 {
                return (0.0, 0.0);
            }
            let inv = 1.0 / rho;
            let y = (a * inv) * (a * inv);
            let mut sum = 0.0;
            for &c in self.series.iter().rev() {
                sum = sum * y + c;
            }
            return (sum * inv, self.radial * inv);
        }
        self.eval_near(rho)
    }

    /// [`eval`](Self::eval) for `rho < 2a`, out of line.
    #[inline(never)]
    fn eval_near(&self, rho: f64) -> (f64, f64) {
        let a = self.contact_radius;
        match self.shape {
            ProfileShape::SneddonSphere { radius } => {
                if rho > a {
                    (sphere_outside_deflection(radius, self.depth, a, rho), self.radial / rho)
                } else if rho == 0.0 {
                    (self.depth, 0.0)
                } else {
                    let w = self.depth - sphere_profile(radius, rho);
                    let load = sphere_load_within(radius, a, rho);
                    (w, radial_factor(self.poisson) * load / rho)
                }
            }
            ProfileShape::UniformDisc => (
                disc_deflection(self.e_star, a, self.force, rho),
                disc_radial_displacement(self.e_star, self.poisson, a, self.force, rho),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    //! Every test states its bound and prints the measured error (`--nocapture` to see it).

    use super::*;
    use crate::quadrature::gauss_legendre;
    use crate::tests::{integrate, kernel_quadrature, rel, ring_radial_displacement};
    use crate::{
        boussinesq_deflection, boussinesq_radial_displacement, contact_modulus, hertz_contact_radius,
        hertz_deflection, hertz_force, hertz_pressure, hertz_radial_displacement,
    };

    const YOUNG: f64 = 1.0e5;
    const POISSON: f64 = 0.45;
    /// Sphere radius (m); depths (m) D/R = 0.01 (a/R = 0.0998), 0.2 (0.432), 1 (0.834).
    const R: f64 = 0.01;
    const DEPTHS: [f64; 3] = [1e-4, 2e-3, 1e-2];

    /// 40-digit references (mpmath: the root of a atanh(a/R) = D, then
    /// (2/pi) int_0^asin(a/rho) chi(rho sin theta) dtheta by tanh-sinh quadrature) of the
    /// outside deflection w (m) at rho / a, for each of `DEPTHS`.
    const W_REFERENCE: [[(f64, f64); 7]; 3] = [
        [
            (1.0, 5.004176402352345e-05),
            (1.001, 4.9945354746307074e-05),
            (1.3, 3.5126575136561405e-05),
            (1.99, 2.1930638912624804e-05),
            (2.0, 2.1814581792465422e-05),
            (5.0, 8.528380584903103e-06),
            (50.0, 8.494273320505771e-07),
        ],
        [
            (1.0, 0.0010174655279000168),
            (1.001, 0.0010154737103310395),
            (1.3, 0.0007126627516340239),
            (1.99, 0.00044458166524638114),
            (2.0, 0.00044222679550136236),
            (5.0, 0.00017282481267770052),
            (50.0, 1.7212303239493676e-05),
        ],
        [
            (1.0, 0.005524341245308833),
            (1.001, 0.005512366014921959),
            (1.3, 0.0038195174338712316),
            (1.99, 0.0023722129223728654),
            (2.0, 0.0023595856372124815),
            (5.0, 0.0009203217700695363),
            (50.0, 9.162817858835855e-05),
        ],
    ];

    /// 40-digit references (mpmath: nested quadrature of the pressure integral, then of
    /// 2 pi int_0^rho p s ds) of the force within rho over the modulus, F(rho) / E* (m^2), and of
    /// p(rho) / E*, at rho / a = 0.001, 0.3, 0.9, and p(0) / E* = (D/a + chi_2(a/R)) / pi, for
    /// each of `DEPTHS`.
    const LOAD_REFERENCE: [[(f64, f64, f64); 3]; 3] = [
        [
            (0.001, 1.994445923179821e-13, 0.06369735237092015),
            (0.3, 1.754334515269415e-08, 0.060787705093612934),
            (0.9, 1.2214454735323618e-07, 0.02786538864193015),
        ],
        [
            (0.001, 1.6902495041673557e-11, 0.2879389524435681),
            (0.3, 1.4921808311651211e-06, 0.2768140729000785),
            (0.9, 1.0672935455124795e-05, 0.13528570609759347),
        ],
        [
            (0.001, 1.4758691467368577e-10, 0.6761262595586155),
            (0.3, 1.319409348846078e-05, 0.6668600856475118),
            (0.9, 0.00010654824580133206, 0.4524423950147792),
        ],
    ];
    const P0_REFERENCE: [f64; 3] = [0.06369738393707436, 0.2879390718189984, 0.6761263550260856];

    #[test]
    fn sneddon_field_gauss_16_table() {
        // The constant table against the crate's Newton-built rule (bound 1e-15), and exactness
        // for x^30 on [-1, 1] (2/31, bound 1e-15) through `panel`.
        let rule = gauss_legendre(16);
        let mut worst: f64 = 0.0;
        for &(x, w) in &GAUSS_16 {
            let (xr, wr) = rule.iter().copied().min_by(|p, q| (p.0 - x).abs().total_cmp(&(q.0 - x).abs())).unwrap();
            worst = worst.max((x - xr).abs()).max((w - wr).abs());
        }
        let mut sum = 0.0;
        panel(-1.0, 1.0, &mut |x, w| sum += w * x.powi(30));
        let err = (sum - 2.0 / 31.0).abs();
        println!("16-point table vs gauss_legendre(16): {worst:.2e}; x^30: {err:.2e} (bound 1e-15)");
        assert!(worst <= 1e-15 && err <= 1e-15);
        // Graded panels: int_0^1 1/(1 + 1e-3 - x) dx = ln(1001) with the pole 1e-3 beyond the
        // end. Bound 1e-13 relative: the rounding of the nodes near the pole alone costs
        // ~eps / 1e-3 ~ 1e-13 (the integrand's own conditioning), the rule's error is ~1e-19. A
        // single 16-point panel would be off by percents (printed).
        let f = |x: f64| 1.0 / (1.0 + 1e-3 - x);
        let q = graded_integral(f, 0.0, 1.0, 1e-3, f64::INFINITY);
        let err = rel(q, 1001f64.ln());
        let mut single = 0.0;
        panel(0.0, 1.0, &mut |x, w| single += w * f(x));
        println!("graded rule on a near pole: error {err:.2e} (bound 1e-13); one panel: {:.2e}", rel(single, 1001f64.ln()));
        assert!(err <= 1e-13);
    }

    #[test]
    fn sneddon_field_representation_flat_punch_and_paraboloid() {
        let e_star = contact_modulus(YOUNG, POISSON);
        // Flat punch, chi = D: w = (2/pi) D asin(a/rho) and F = 2 a E* D (bound 1e-15 relative).
        let (a, d) = (0.003, 1e-4);
        let mut worst: f64 = 0.0;
        for &x in &[1.0, 1.01, 1.5, 3.0, 40.0] {
            let rho = x * a;
            let w = representation_outside(|_| d, a, f64::INFINITY, rho);
            worst = worst.max(rel(w, FRAC_2_PI * d * (a / rho).asin()));
        }
        let force = 2.0 * e_star * graded_integral(|_| d, 0.0, a, f64::INFINITY, f64::INFINITY);
        let ef = rel(force, 2.0 * a * e_star * d);
        println!("flat punch: w vs (2/pi) D asin(a/rho) worst {worst:.2e}, F vs 2 a E* D {ef:.2e} (bound 1e-15)");
        assert!(worst <= 1e-15 && ef <= 1e-15);
        // Hertz's paraboloid, chi = (a^2 - t^2)/R with a = sqrt(R D): w = hertz_deflection and
        // F = hertz_force (bound 1e-14 relative), the Abel inversion inside: w = D - rho^2/(2R).
        let d = 1e-4;
        let a = hertz_contact_radius(R, d);
        let chi = |t: f64| (a * a - t * t) / R;
        let mut worst: f64 = 0.0;
        for &x in &[1.0, 1.01, 1.5, 3.0, 40.0] {
            let rho = x * a;
            worst = worst.max(rel(representation_outside(chi, a, f64::INFINITY, rho), hertz_deflection(R, d, rho)));
        }
        for &x in &[0.2, 0.7, 0.99] {
            let rho = x * a;
            let inside = FRAC_2_PI * graded_integral(|th| chi(rho * th.sin()), 0.0, FRAC_PI_2, f64::INFINITY, f64::INFINITY);
            worst = worst.max(rel(inside, hertz_deflection(R, d, rho)));
        }
        let force = 2.0 * e_star * graded_integral(chi, 0.0, a, f64::INFINITY, f64::INFINITY);
        let ef = rel(force, hertz_force(e_star, R, d));
        println!("paraboloid: w vs hertz_deflection worst {worst:.2e}, F vs hertz_force {ef:.2e} (bound 1e-14)");
        assert!(worst <= 1e-14 && ef <= 1e-14);
    }

    #[test]
    fn sneddon_field_deflection_against_references() {
        // Outside: against the 40-digit references (bound 1e-14 relative; measured ~5e-16).
        let mut worst: f64 = 0.0;
        for (&d, refs) in DEPTHS.iter().zip(&W_REFERENCE) {
            let a = sneddon_sphere_contact_radius(R, d);
            for &(x, want) in refs {
                // rho / a = 1 exactly is the inside branch (the profile): also within the bound.
                let got = sneddon_sphere_deflection(R, d, x * a);
                let err = rel(got, want);
                println!("D/R = {}: rho/a = {x}: {got:.16e} vs {want:.16e}, error {err:.2e}", d / R);
                worst = worst.max(err);
            }
        }
        println!("worst {worst:.2e} (bound 1e-14)");
        assert!(worst <= 1e-14);
    }

    #[test]
    fn sneddon_field_deflection_inside_continuity_and_far_field() {
        let e_star = contact_modulus(YOUNG, POISSON);
        for &d in &DEPTHS {
            let a = sneddon_sphere_contact_radius(R, d);
            let chi = |t: f64| sphere_chi(R, d, t);
            // Inside the representation is the indenter's profile, D - f(rho) (Abel's inversion):
            // bound 1e-14 relative.
            let mut inside: f64 = 0.0;
            for &x in &[0.0, 0.3, 0.8, 0.999] {
                let rho = x * a;
                let rep = FRAC_2_PI * graded_integral(|th| chi(rho * th.sin()), 0.0, FRAC_PI_2, R - rho, f64::INFINITY);
                inside = inside.max(rel(rep, sneddon_sphere_deflection(R, d, rho)));
            }
            // w(0) = D, w(a) = D - R + sqrt(R^2 - a^2) (written D - a^2 / (R + sqrt(R^2 - a^2)),
            // which does not lose R/D digits), from both sides (bound 1e-14 inside; 1e-11
            // outside at a (1 + 1e-12): the outside slope is finite).
            let wa = d - a * a / (R + ((R - a) * (R + a)).sqrt());
            let e0 = rel(sneddon_sphere_deflection(R, d, 0.0), d);
            let ein = rel(sneddon_sphere_deflection(R, d, a), wa);
            let eout = rel(sneddon_sphere_deflection(R, d, a * (1.0 + 1e-12)), wa);
            // Slope continuity: inside f'(a) = -a / sqrt(R^2 - a^2); outside by a one-sided
            // difference (bound 1e-4 relative, as for Hertz in the crate root).
            let h = 1e-10 * a;
            let slope = (sneddon_sphere_deflection(R, d, a + 2.0 * h) - sneddon_sphere_deflection(R, d, a + h)) / h;
            let es = rel(slope, -a / ((R - a) * (R + a)).sqrt());
            // Far field: w -> F / (pi E* rho) with the relative error <= (a/rho)^2 / 2 (from the
            // series: b_1 m_1 / m_0 <= a^2 / (2 * 3)), at rho = 1e4 a bound 1e-8.
            let f = sneddon_sphere_force(e_star, R, d);
            let far = rel(sneddon_sphere_deflection(R, d, 1e4 * a), boussinesq_deflection(e_star, f, 1e4 * a));
            println!(
                "D/R = {}: inside vs representation {inside:.2e} (bound 1e-14); w(0) {e0:.2e}, w(a) inside {ein:.2e} \
                 (bound 1e-14), outside {eout:.2e} (bound 1e-11); slope at a {es:.2e} (bound 1e-4); far field at 1e4 a {far:.2e} (bound 1e-8)",
                d / R
            );
            assert!(inside <= 1e-14 && e0 <= 1e-14 && ein <= 1e-14 && eout <= 1e-11 && es <= 1e-4 && far <= 1e-8);
        }
    }

    #[test]
    fn sneddon_field_tends_to_hertz() {
        // As D/R -> 0 Sneddon's sphere becomes Hertz's paraboloid: relative difference of w
        // (centre, inside 0.5 a, edge, outside 1.5 a, 10 a), of u_r and of the pressure below
        // D/R (measured: about D/(4R) and 0.08 D/R, linear in D/R).
        for &dr in &[1e-6, 1e-4, 1e-2] {
            let d = dr * R;
            let ah = hertz_contact_radius(R, d);
            let mut worst: f64 = 0.0;
            for &x in &[0.0, 0.5, 1.0, 1.5, 10.0] {
                let rho = x * ah;
                worst = worst.max(rel(sneddon_sphere_deflection(R, d, rho), hertz_deflection(R, d, rho)));
                if x > 0.0 {
                    worst = worst.max(rel(
                        sneddon_sphere_radial_displacement(POISSON, R, d, rho),
                        hertz_radial_displacement(POISSON, R, d, rho),
                    ));
                }
            }
            let e_star = contact_modulus(YOUNG, POISSON);
            let ep = rel(sneddon_sphere_pressure(e_star, R, d, 0.3 * ah), hertz_pressure(e_star, R, d, 0.3 * ah));
            println!("D/R = {dr:.0e}: worst |Sneddon/Hertz - 1| of w, u_r {worst:.3e}; pressure at 0.3 a {ep:.3e} (bound D/R)");
            assert!(worst <= dr && ep <= dr);
        }
    }

    #[test]
    fn sneddon_field_force_and_pressure() {
        let e_star = contact_modulus(YOUNG, POISSON);
        for (i, &d) in DEPTHS.iter().enumerate() {
            let a = sneddon_sphere_contact_radius(R, d);
            let f = sneddon_sphere_force(e_star, R, d);
            // The representation's force 2 E* int_0^a chi and the profile's series coefficient
            // c_0 = F / (pi E*) against sneddon_sphere_force (bound 1e-14 relative).
            let rep = 2.0 * e_star * graded_integral(|t| sphere_chi(R, d, t), 0.0, a, R - a, f64::INFINITY);
            let profile = AxisymmetricProfile::sneddon_sphere(e_star, POISSON, R, d);
            let (er, es) = (rel(rep, f), rel(profile.series[0] * PI * e_star, f));
            // The pressure integrates to F: 2 pi int_0^a p r dr with r = a sin(t) (bound 1e-12).
            let load = integrate(
                |t| {
                    let r = a * t.sin();
                    sneddon_sphere_pressure(e_star, R, d, r) * 2.0 * PI * r * a * t.cos()
                },
                0.0,
                FRAC_PI_2,
                24,
                4,
            );
            let ep = rel(load, f);
            // p(0) = (E*/pi)(D/a + chi_2(a/R)), chi_2 by its series, and the 40-digit values of
            // p(rho)/E* (bound 1e-13 relative).
            let x = a / R;
            let mut chi2 = 0.0;
            let mut power = x;
            for k in 0..2000 {
                let term = power / ((2 * k + 1) as f64).powi(2);
                chi2 += term;
                if term < 1e-18 * chi2 {
                    break;
                }
                power *= x * x;
            }
            let p0 = sneddon_sphere_pressure(e_star, R, d, 0.0);
            let e0 = rel(p0, e_star * (d / a + chi2) / PI).max(rel(p0 / e_star, P0_REFERENCE[i]));
            let mut epr: f64 = 0.0;
            for &(xr, _, pr) in &LOAD_REFERENCE[i] {
                epr = epr.max(rel(sneddon_sphere_pressure(e_star, R, d, xr * a) / e_star, pr));
            }
            println!(
                "D/R = {}: 2E* int chi vs F {er:.2e}, profile c_0 pi E* vs F {es:.2e} (bound 1e-14); int p dA vs F {ep:.2e} \
                 (bound 1e-12); p(0) vs (E*/pi)(D/a + chi_2) and reference {e0:.2e}; p(rho) vs references {epr:.2e} (bound 1e-13)",
                d / R
            );
            assert!(er <= 1e-14 && es <= 1e-14 && ep <= 1e-12 && e0 <= 1e-13 && epr <= 1e-13);
            assert_eq!(sneddon_sphere_pressure(e_star, R, d, a), 0.0);
        }
    }

    #[test]
    fn sneddon_field_pressure_reproduces_the_displacement() {
        // Independent check of the pressure and of the outside deflection: Boussinesq's kernel
        // integrated numerically (the crate root's two-dimensional quadrature) over Sneddon's
        // pressure gives the indenter's profile D - f(rho) inside and
        // sneddon_sphere_deflection outside. Bound 1e-9 relative (the quadrature's own accuracy
        // on the Hertz pressure in the crate root).
        let e_star = contact_modulus(YOUNG, POISSON);
        let mut worst: f64 = 0.0;
        for &d in &[DEPTHS[0], DEPTHS[1]] {
            let a = sneddon_sphere_contact_radius(R, d);
            let pressure = |r: f64| sneddon_sphere_pressure(e_star, R, d, r);
            for &x in &[0.0, 0.6, 1.0, 1.4, 4.0] {
                let rho = x * a;
                let q = kernel_quadrature(&pressure, a, rho, e_star);
                let w = sneddon_sphere_deflection(R, d, rho);
                let err = rel(w, q);
                println!("D/R = {}: rho/a = {x}: closed form {w:.12e}, kernel quadrature {q:.12e}, error {err:.2e}", d / R);
                worst = worst.max(err);
            }
        }
        println!("worst {worst:.2e} (bound 1e-9)");
        assert!(worst <= 1e-9);
    }

    #[test]
    fn sneddon_field_radial_displacement() {
        let e_star = contact_modulus(YOUNG, POISSON);
        let factor = -(1.0 - 2.0 * POISSON) / (2.0 * PI * (1.0 - POISSON));
        for (i, &d) in DEPTHS.iter().enumerate() {
            let a = sneddon_sphere_contact_radius(R, d);
            let f = sneddon_sphere_force(e_star, R, d);
            // Against the 40-digit loads within rho (bound 1e-13 relative).
            let mut eref: f64 = 0.0;
            for &(x, load, _) in &LOAD_REFERENCE[i] {
                let rho = x * a;
                eref = eref.max(rel(sneddon_sphere_radial_displacement(POISSON, R, d, rho), factor * load / rho));
            }
            // Against the ring integral of the pressure by quadrature, -(1 - 2 nu)/((1 - nu) E* rho)
            // int_0^rho p s ds, s = top sin(theta) (bound 1e-11 relative).
            let mut ering: f64 = 0.0;
            for &x in &[1e-9, 1e-7 * 0.999, 1e-7 * 1.001, 0.05, 0.5, 0.95, 1.0, 1.5] {
                let rho = x * a;
                let q = ring_radial_displacement(|s| sneddon_sphere_pressure(e_star, R, d, s), e_star, a, rho, 4);
                ering = ering.max(rel(sneddon_sphere_radial_displacement(POISSON, R, d, rho), q));
            }
            // Outside: exactly Boussinesq's radial displacement of F (bound 1e-14); continuity at
            // a (bound 1e-12 across a (1 -+ 1e-13)).
            let eo = rel(sneddon_sphere_radial_displacement(POISSON, R, d, 3.0 * a), boussinesq_radial_displacement(e_star, POISSON, f, 3.0 * a));
            let lo = sneddon_sphere_radial_displacement(POISSON, R, d, a * (1.0 - 1e-13));
            let hi = sneddon_sphere_radial_displacement(POISSON, R, d, a * (1.0 + 1e-13));
            let ec = rel(lo, hi);
            println!(
                "D/R = {}: u_r vs references {eref:.2e} (bound 1e-13), vs ring quadrature {ering:.2e} (bound 1e-11), \
                 outside vs point load {eo:.2e} (bound 1e-14), continuity at a {ec:.2e} (bound 1e-12)",
                d / R
            );
            assert!(eref <= 1e-13 && ering <= 1e-11 && eo <= 1e-14 && ec <= 1e-12 && lo < 0.0);
        }
        assert_eq!(sneddon_sphere_radial_displacement(POISSON, R, 1e-4, 0.0), 0.0);
        assert_eq!(sneddon_sphere_radial_displacement(0.5, R, 1e-4, 1e-4), 0.0);
    }

    #[test]
    fn sneddon_field_depth_for_force_round_trip() {
        // D -> F -> D and F -> D -> F from D = 1e-8 m = 1e-6 R to D = 5R (bound 1e-13
        // relative), and the Hertz limit (bound 1e-5 relative at F giving D/R ~ 1e-5).
        let e_star = contact_modulus(YOUNG, POISSON);
        let mut worst: f64 = 0.0;
        for i in 0..=16 {
            // 1e-8 m to 5 R = 0.05 m, geometrically.
            let d = 1e-8 * (5.0 * R / 1e-8f64).powf(i as f64 / 16.0);
            let f = sneddon_sphere_force(e_star, R, d);
            let back = sneddon_sphere_depth_for_force(e_star, R, f);
            let err = rel(back, d).max(rel(sneddon_sphere_force(e_star, R, back), f));
            worst = worst.max(err);
        }
        for &d in &[5.0 * R, 1.0 * R, 0.2 * R] {
            let f = sneddon_sphere_force(e_star, R, d);
            let back = sneddon_sphere_depth_for_force(e_star, R, f);
            worst = worst.max(rel(back, d));
        }
        println!("Sneddon round trip: worst {worst:.2e} (bound 1e-13)");
        assert!(worst <= 1e-13);
        // Hertz limit: F_Sneddon = F_Hertz (1 - D/(10R)) to leading order and F ~ D^(3/2), so at
        // the Hertz force of depth D Sneddon's depth is D (1 + D/(15R)): bound 1 % of that.
        let f = hertz_force(e_star, R, 1e-5 * R);
        let diff = sneddon_sphere_depth_for_force(e_star, R, f) / (1e-5 * R) - 1.0;
        println!("Hertz limit at D/R = 1e-5: D_Sneddon / D_Hertz - 1 = {diff:.4e} (predicted {:.4e}, bound 1 %)", 1e-5 / 15.0);
        assert!(rel(diff, 1e-5 / 15.0) <= 1e-2);
        assert_eq!(sneddon_sphere_depth_for_force(e_star, R, 0.0), 0.0);
    }

    #[test]
    fn sneddon_field_profile_series_against_direct() {
        // The multipole series (rho >= 2a) against the direct quadrature of the sphere and the
        // closed form of the disc over [2a, 50a]: bound 1e-6 relative (predicted truncation
        // <= 1.1e-8 at 2a, falling as (a/rho)^20).
        let e_star = contact_modulus(YOUNG, POISSON);
        let mut worst: f64 = 0.0;
        for &d in &DEPTHS {
            let profile = AxisymmetricProfile::sneddon_sphere(e_star, POISSON, R, d);
            let a = profile.contact_radius();
            let mut local: f64 = 0.0;
            for i in 0..=200 {
                let rho = a * (2.0 + 48.0 * (i as f64 / 200.0).powi(2));
                let (w, ur) = profile.eval(rho);
                local = local.max(rel(w, sneddon_sphere_deflection(R, d, rho)));
                local = local.max(rel(ur, sneddon_sphere_radial_displacement(POISSON, R, d, rho)));
            }
            println!("sphere D/R = {}: series vs direct over [2a, 50a] worst {local:.2e}", d / R);
            worst = worst.max(local);
        }
        for &(a, f) in &[(0.004, 0.25), (1e-3, 3.0)] {
            let profile = AxisymmetricProfile::uniform_disc(e_star, POISSON, a, f);
            let mut local: f64 = 0.0;
            for i in 0..=200 {
                let rho = a * (2.0 + 48.0 * (i as f64 / 200.0).powi(2));
                let (w, ur) = profile.eval(rho);
                local = local.max(rel(w, disc_deflection(e_star, a, f, rho)));
                local = local.max(rel(ur, disc_radial_displacement(e_star, POISSON, a, f, rho)));
            }
            println!("disc a = {a}: series vs closed form over [2a, 50a] worst {local:.2e}");
            worst = worst.max(local);
        }
        println!("worst {worst:.2e} (bound 1e-6)");
        assert!(worst <= 1e-6);
    }

    #[test]
    fn sneddon_field_profile_near_field_and_accessors() {
        let e_star = contact_modulus(YOUNG, POISSON);
        for &d in &DEPTHS {
            let profile = AxisymmetricProfile::sneddon_sphere(e_star, POISSON, R, d);
            let a = sneddon_sphere_contact_radius(R, d);
            assert_eq!(profile.contact_radius(), a);
            assert_eq!(profile.force(), sneddon_sphere_force(e_star, R, d));
            assert_eq!(profile.depth(), d);
            // Inside and in (a, 2a): the free functions exactly (bound 0: the same code), and
            // w(0) = D, u_r(0) = 0.
            for &x in &[0.0, 1e-8, 0.4, 1.0, 1.0 + 1e-9, 1.5, 2.0 - 1e-12] {
                let rho = x * a;
                let (w, ur) = profile.eval(rho);
                assert!(rel(w, sneddon_sphere_deflection(R, d, rho)) <= 1e-15, "w at {x}");
                let want = sneddon_sphere_radial_displacement(POISSON, R, d, rho);
                assert!(ur == want || rel(ur, want) <= 1e-15, "u_r at {x}");
            }
            // The branch at 2a: series just above, quadrature just below (bound 1e-7).
            let below = profile.eval(2.0 * a * (1.0 - 1e-15));
            let above = profile.eval(2.0 * a);
            let eb = rel(below.0, above.0).max(rel(below.1, above.1));
            // Far field: w -> F / (pi E* rho), within (a/rho)^2 / 2 (bound) at 100 a.
            let (w, _) = profile.eval(100.0 * a);
            let ef = rel(w, boussinesq_deflection(e_star, profile.force(), 100.0 * a));
            println!("profile D/R = {}: branch at 2a {eb:.2e} (bound 1e-7); far field at 100 a {ef:.2e} (bound 5e-5)", d / R);
            assert!(eb <= 1e-7 && ef <= 5e-5);
        }
        // The disc: exactly disc_deflection / disc_radial_displacement near (bound 0), depth =
        // centre deflection.
        let (a, f) = (0.004, 0.25);
        let disc = AxisymmetricProfile::uniform_disc(e_star, POISSON, a, f);
        for &x in &[0.0, 0.5, 1.0, 1.5, 1.999] {
            let rho = x * a;
            assert_eq!(disc.eval(rho), (disc_deflection(e_star, a, f, rho), disc_radial_displacement(e_star, POISSON, a, f, rho)));
        }
        assert_eq!(disc.depth(), disc_centre_deflection(e_star, a, f));
        assert_eq!((disc.force(), disc.contact_radius()), (f, a));
        // No load: zeros everywhere; a point-load "disc" of radius 0 is Boussinesq's.
        let none = AxisymmetricProfile::sneddon_sphere(e_star, POISSON, R, 0.0);
        assert_eq!((none.eval(0.0), none.eval(1e-3), none.force(), none.contact_radius()), ((0.0, 0.0), (0.0, 0.0), 0.0, 0.0));
        let point = AxisymmetricProfile::uniform_disc(e_star, POISSON, 0.0, f);
        let (w, ur) = point.eval(0.01);
        let ep = rel(w, boussinesq_deflection(e_star, f, 0.01)).max(rel(ur, boussinesq_radial_displacement(e_star, POISSON, f, 0.01)));
        println!("radius-0 disc vs point load: {ep:.2e} (bound 1e-15); size of the profile {} bytes", std::mem::size_of::<AxisymmetricProfile>());
        assert!(ep <= 1e-15);
        // Copy.
        let copy = disc;
        assert_eq!(copy, disc);
    }

    #[test]
    fn sneddon_field_deep_indentation() {
        // Deeper than the sphere's radius, D/R = 3 and 5 (a/R = 1 - 4.8e-3 and 1 - 9.1e-5: the
        // singularity of chi at t = R is that close to the contact edge, and the graded panels
        // take over). Against 40-digit references (mpmath; R = 1 m): the outside deflection
        // (bound 1e-14 relative) and the force within rho (bound 1e-12: its integrand's pole is
        // within 1e-4 R of the edge), and the profile's series at 2a (bound 1e-7).
        type Reference = (f64, [(f64, f64); 3], [(f64, f64); 2]);
        let refs: [Reference; 2] = [
            (
                3.0,
                [(1.01, 2.0332017267052995), (1.3, 1.3645025670166744), (3.0, 0.5419716861053652)],
                [(0.3, 0.38025097568909355), (0.9, 3.806702744748205)],
            ),
            (
                5.0,
                [(1.01, 3.820007308317313), (1.3, 2.472067276825588), (3.0, 0.9715310623414734)],
                [(0.3, 0.5683329228554388), (0.9, 6.1125839712694185)],
            ),
        ];
        let r = 1.0;
        for (d, w_refs, load_refs) in refs {
            let a = sneddon_sphere_contact_radius(r, d);
            let mut ew: f64 = 0.0;
            for (x, want) in w_refs {
                ew = ew.max(rel(sneddon_sphere_deflection(r, d, x * a), want));
            }
            let mut el: f64 = 0.0;
            for (x, want) in load_refs {
                let rho = x * a;
                let ur = sneddon_sphere_radial_displacement(POISSON, r, d, rho);
                el = el.max(rel(ur, radial_factor(POISSON) * want / rho));
            }
            let profile = AxisymmetricProfile::sneddon_sphere(1.0, POISSON, r, d);
            let es = rel(profile.eval(2.0 * a).0, sneddon_sphere_deflection(r, d, 2.0 * a));
            println!(
                "D/R = {d}: a/R = 1 - {:.2e}; w {ew:.2e} (bound 1e-14), u_r {el:.2e} (bound 1e-12), series at 2a {es:.2e} (bound 1e-7)",
                1.0 - a / r
            );
            assert!(ew <= 1e-14 && el <= 1e-12 && es <= 1e-7);
        }
    }

    #[test]
    #[ignore = "timing, meaningful with --release"]
    fn sneddon_field_profile_timing() {
        // cargo test --release -p skelbench-contact profile_timing -- --ignored --nocapture
        let e_star = contact_modulus(YOUNG, POISSON);
        let profile = AxisymmetricProfile::sneddon_sphere(e_star, POISSON, R, DEPTHS[0]);
        let a = profile.contact_radius();
        for &(lo, hi, name) in &[(2.0, 50.0, "series [2a, 50a]"), (1.0, 2.0, "direct (a, 2a)"), (0.0, 1.0, "inside [0, a]")] {
            let n = 200_000;
            let start = std::time::Instant::now();
            let mut acc = 0.0;
            for i in 0..n {
                let rho = a * (lo + (hi - lo) * (i as f64 + 0.5) / n as f64);
                let (w, ur) = profile.eval(std::hint::black_box(rho));
                acc += w + ur;
            }
            let ns = start.elapsed().as_nanos() as f64 / n as f64;
            println!("eval {name}: {ns:.1} ns per call (checksum {acc:.3e})");
        }
        let n = 20_000;
        let start = std::time::Instant::now();
        let mut acc = 0.0;
        for i in 0..n {
            let d = DEPTHS[0] * (1.0 + i as f64 / n as f64);
            acc += AxisymmetricProfile::sneddon_sphere(e_star, POISSON, R, std::hint::black_box(d)).series[1];
        }
        println!("sneddon_sphere constructor: {:.1} ns (checksum {acc:.3e})", start.elapsed().as_nanos() as f64 / n as f64);
    }
}
