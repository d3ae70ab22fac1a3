//! Closed-form surface fields of an elastic half-space under frictionless normal contact
//! (linear elasticity, small strain): a rigid sphere pressed into it (Hertz's paraboloid and
//! Sneddon's exact sphere), a uniform pressure on a disc (Boussinesq, Love) and Boussinesq's
//! point load: the frame-skeleton's local contact field and the `halfspace` peer of the suite.
//!
//! # Conventions
//!
//! - Units are SI: lengths in m, forces in N, moduli and pressures in Pa.
//! - The body is the half-space `z >= 0` with `z` pointing into it, loaded on its surface.
//! - Every function takes the body's contact (plane-strain) modulus
//!   `e_star = E / (1 - nu^2)` (Pa), never `E` and `nu` separately: every normal displacement
//!   depends on them only through `(1 - nu^2) / E = 1 / e_star`. Build it with
//!   [`contact_modulus`]. Functions whose formula needs Poisson's ratio beyond that (the radial
//!   displacements, through `(1 - 2 nu) / (1 - nu)`) take `poisson` as well. Functions fixed
//!   by geometry alone (the sphere's surface displacements at a given depth) take no modulus.
//!   The exception is the interior field of the point load ([`point_load`]), which is not a
//!   function of `e_star` alone and takes Young's modulus and Poisson's ratio.
//! - Normal displacement `w` (m): positive downward, into the body, in the direction of the
//!   load; all the `*_deflection` functions return `w >= 0` for a compressive load.
//! - Radial displacement `u_r` (m): signed, positive outward (away from the load axis). A
//!   compressive normal load pulls the surface inward, so the `*_radial_displacement` functions
//!   return `u_r <= 0` for `0 <= nu < 1/2` (and 0 for an incompressible body, `nu = 1/2`).
//! - `rho` (m) is the radial distance on the surface from the load axis; its sign is ignored.
//!
//! # Sources and what was checked
//!
//! K. L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985: chapter 3 (point
//! loading of an elastic half-space; Boussinesq's point load in section 3.2, axisymmetric
//! pressure on a circular region in section 3.4) and section 4.2 (Hertz, solids of
//! revolution). The book itself was not available here, so **no equation number of Johnson is
//! claimed**; the formulas are stated in full in each function's documentation and were
//! checked as follows.
//!
//! - Boussinesq's point load: the surface values of the Cartesian displacement field quoted
//!   (from Johnson ch. 3) in the solids4foam benchmark `linearElasticity/BoussinesqProblem`.
//! - Hertz sphere, normal surface displacement inside and outside the contact: identical to
//!   matscipy's `contact_mechanics/Hertz.py` (`surface_displacements`, which cites Johnson
//!   p. 61), and, in the tests, to a direct quadrature of Boussinesq's kernel over the Hertz
//!   pressure.
//! - Uniform disc (Johnson section 3.4; S. P. Timoshenko and J. N. Goodier, *Theory of
//!   Elasticity*, art. 138 "displacements of a surface loaded over a circular area"; neither
//!   text was available): derived here from Boussinesq's kernel by integrating along chords,
//!   which fixes the notation (`k` is the **modulus**, not the parameter `m = k^2`), and checked
//!   in the tests against a two-dimensional quadrature of that kernel.
//! - Radial displacements: from Boussinesq's radial point-load displacement and the ring
//!   property stated at [`boussinesq_radial_displacement`] (checked by quadrature in the
//!   tests); for the Hertz pressure this gives the expression printed in Johnson section 3.4.
//! - Sneddon's sphere: I. N. Sneddon, "The relation between load and penetration in the
//!   axisymmetric Boussinesq problem for a punch of arbitrary profile", *Int. J. Eng. Sci.* 3
//!   (1965); the force and depth formulas as quoted by several atomic-force-microscopy codes
//!   (e.g. nanite's `hertz_sneddon_spherical_approx` documentation, `Sneddon1965`).
//! - Boussinesq's interior field ([`point_load`]): the displacement as quoted in the same
//!   solids4foam benchmark; the stress signs verified by Hooke's law on a finite-difference
//!   gradient of that displacement, equilibrium and the traction-free surface (tests there).
//! - Sneddon's sphere beyond the force ([`sneddon_field`]): the surface deflection, the exact
//!   pressure and the radial displacement from Sneddon's `chi` representation, checked on the
//!   flat punch and the paraboloid, against 40-digit references and by a two-dimensional
//!   quadrature of Boussinesq's kernel over the pressure; [`AxisymmetricProfile`] evaluates
//!   such profiles (and the uniform disc) by a multipole series far from the load.
//! - Complete elliptic integrals by the arithmetic-geometric mean: M. Abramowitz and I. A.
//!   Stegun, *Handbook of Mathematical Functions*, section 17.6 (p. 598), tested against
//!   tabulated values, direct quadrature and Legendre's relation.

pub mod point_load;
pub mod quadrature;
pub mod sneddon_field;

pub use point_load::{boussinesq_displacement, boussinesq_stress};
pub use sneddon_field::{
    sneddon_sphere_deflection, sneddon_sphere_depth_for_force, sneddon_sphere_pressure,
    sneddon_sphere_radial_displacement, AxisymmetricProfile,
};

use std::f64::consts::{FRAC_PI_2, PI};

/// The contact (plane-strain) modulus `E* = E / (1 - nu^2)` (Pa) of a body of Young's modulus
/// `young` (Pa) and Poisson's ratio `poisson` (-) pressed by a rigid body. For two elastic
/// bodies `1 / E* = (1 - nu_1^2) / E_1 + (1 - nu_2^2) / E_2` (Johnson section 4.2).
#[must_use]
pub fn contact_modulus(young: f64, poisson: f64) -> f64 {
    young / (1.0 - poisson * poisson)
}

// --------------------------------------------------------------------------------------------
// Complete elliptic integrals.
// --------------------------------------------------------------------------------------------

/// The arithmetic-geometric mean scale of Abramowitz and Stegun section 17.6 for modulus
/// `0 <= k < 1`: `a_0 = 1`, `b_0 = k' = sqrt(1 - k^2)`, `c_0 = k`,
/// `a_{n+1} = (a_n + b_n) / 2`, `b_{n+1} = sqrt(a_n b_n)`, `c_{n+1} = (a_n - b_n) / 2`, the last
/// evaluated as `c_{n+1} = c_n^2 / (4 a_{n+1})` (the same number, as `a_n^2 - b_n^2 = c_n^2`,
/// without cancellation). Returns `(K, s1)` with `K = pi / (2 a_N)` and
/// `s1 = sum_{n >= 1} 2^{n-1} c_n^2`, so that `E = K (1 - k^2/2 - s1)`.
fn agm_scale(k: f64) -> (f64, f64) {
    let mut a = 1.0;
    let mut b = ((1.0 - k) * (1.0 + k)).sqrt();
    let mut c = k;
    let mut weight = 0.5;
    let mut s1 = 0.0;
    for _ in 0..64 {
        let a_next = 0.5 * (a + b);
        b = (a * b).sqrt();
        c = c * c / (4.0 * a_next);
        a = a_next;
        weight *= 2.0;
        s1 += weight * c * c;
        // Quadratic convergence: once c_n < 1e-18 every further term is below 1e-36.
        if c < 1e-18 * a {
            break;
        }
    }
    (FRAC_PI_2 / a, s1)
}

/// The complete elliptic integral of the first kind of **modulus** `k`,
/// `K(k) = int_0^{pi/2} dt / sqrt(1 - k^2 sin^2 t)` (Abramowitz and Stegun write `K(m)` with
/// the parameter `m = k^2`), by the arithmetic-geometric mean, `K = pi / (2 a_N)` (Abramowitz
/// and Stegun section 17.6). Accurate to a few units of the last place for `|k| < 1`;
/// `K(0) = pi/2`, `K(+-1) = +inf`, NaN for `|k| > 1`.
#[must_use]
pub fn elliptic_k(k: f64) -> f64 {
    let k = k.abs();
    if k > 1.0 || k.is_nan() {
        return f64::NAN;
    }
    if k == 1.0 {
        return f64::INFINITY;
    }
    agm_scale(k).0
}

/// The complete elliptic integral of the second kind of **modulus** `k`,
/// `E(k) = int_0^{pi/2} sqrt(1 - k^2 sin^2 t) dt`, by the arithmetic-geometric mean,
/// `E = K (1 - sum_{n >= 0} 2^{n-1} c_n^2)` (Abramowitz and Stegun section 17.6).
/// `E(0) = pi/2`, `E(+-1) = 1`, NaN for `|k| > 1`.
#[must_use]
pub fn elliptic_e(k: f64) -> f64 {
    let k = k.abs();
    if k > 1.0 || k.is_nan() {
        return f64::NAN;
    }
    if k == 1.0 {
        return 1.0;
    }
    let (kk, s1) = agm_scale(k);
    kk * (1.0 - 0.5 * k * k - s1)
}

/// `E(k) - (1 - k^2) K(k)` for modulus `0 <= k <= 1`, written `K (k^2/2 - s1)` from the scale of
/// [`agm_scale`] so that it keeps full relative precision as `k -> 0`, where it tends to
/// `(pi/4) k^2`. Equal to 1 at `k = 1`.
fn elliptic_e_minus_complement_k(k: f64) -> f64 {
    if k >= 1.0 {
        return 1.0;
    }
    let (kk, s1) = agm_scale(k);
    kk * (0.5 * k * k - s1)
}

// --------------------------------------------------------------------------------------------
// Boussinesq's point load.
// --------------------------------------------------------------------------------------------

/// Normal surface displacement (m, downward positive) at distance `rho` (m) from a normal point
/// force `f` (N, compressive positive) on the half-space (Boussinesq, 1885; Johnson section 3.2):
///
/// `w(rho) = (1 - nu^2) F / (pi E rho) = F / (pi E* rho)`.
///
/// Infinite at `rho = 0`.
#[must_use]
pub fn boussinesq_deflection(e_star: f64, f: f64, rho: f64) -> f64 {
    f / (PI * e_star * rho.abs())
}

/// Radial surface displacement (m, outward positive, so negative: toward the load) at distance
/// `rho` (m) from a normal point force `f` (N) (Boussinesq; Johnson section 3.2):
///
/// `u_r(rho) = -(1 - 2 nu)(1 + nu) F / (2 pi E rho) = -(1 - 2 nu) F / (2 pi (1 - nu) E* rho)`.
///
/// Superposed over a ring of radius `s` carrying a total force `F`, the radial displacement at
/// radius `rho` is 0 for `rho < s` and that of `F` at the centre for `rho > s` (the in-plane
/// field is that of a two-dimensional source), so an axisymmetric pressure `p(s)` gives
/// `u_r(rho) = -(1 - 2 nu) / ((1 - nu) E* rho) int_0^rho p(s) s ds`.
#[must_use]
pub fn boussinesq_radial_displacement(e_star: f64, poisson: f64, f: f64, rho: f64) -> f64 {
    -(1.0 - 2.0 * poisson) * f / (2.0 * PI * (1.0 - poisson) * e_star * rho.abs())
}

// --------------------------------------------------------------------------------------------
// Rigid sphere, Hertz (paraboloid).
// --------------------------------------------------------------------------------------------

/// Contact radius (m) of a rigid sphere of radius `r` (m) pressed to a depth (approach) `d` (m)
/// into the half-space, in Hertz's approximation (the sphere replaced by the paraboloid
/// `z = rho^2 / (2R)`, valid for `a << R`; Johnson section 4.2(b)): `a = sqrt(R D)`.
/// 0 for `d <= 0` (no contact).
#[must_use]
pub fn hertz_contact_radius(r: f64, d: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    (r * d).sqrt()
}

/// Force (N) on a rigid sphere of radius `r` (m) pressed to depth `d` (m) into a half-space of
/// contact modulus `e_star` (Pa), Hertz (Johnson section 4.2(b)):
///
/// `F = (4/3) E* sqrt(R) D^(3/2)`, equivalently `a^3 = 3 F R / (4 E*)`.
///
/// 0 for `d <= 0`. Inverse: [`hertz_depth`].
#[must_use]
pub fn hertz_force(e_star: f64, r: f64, d: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    4.0 / 3.0 * e_star * r.sqrt() * d * d.sqrt()
}

/// Depth (m) at which a rigid sphere of radius `r` (m) carries the force `f` (N) on a
/// half-space of contact modulus `e_star` (Pa), Hertz: `D = (3 F / (4 E* sqrt(R)))^(2/3)`,
/// equivalently `D = (9 F^2 / (16 E*^2 R))^(1/3)`. The inverse of [`hertz_force`]; 0 for
/// `f <= 0`.
#[must_use]
pub fn hertz_depth(e_star: f64, r: f64, f: f64) -> f64 {
    if f <= 0.0 {
        return 0.0;
    }
    (3.0 * f / (4.0 * e_star * r.sqrt())).powf(2.0 / 3.0)
}

/// Height (m) above the undeformed surface `z = 0` of a sphere of radius `r` (m) pressed to
/// depth `d` (m), at the distance `rho` (m) from its axis:
/// `z_s(rho) = R - D - sqrt(R^2 - rho^2)`, for `|rho| <= R` (NaN beyond); negative where the
/// sphere is below the undeformed surface, by the penetration `D - g(rho)` ([`sphere_gap`]).
/// Evaluated as `(-D + R) - sqrt(R^2 - rho^2)`, directly (not in the cancellation-free
/// `rho^2 / (R + sqrt(R^2 - rho^2))` form): its absolute rounding error is a few ulps of `R`.
#[inline]
#[must_use]
pub fn sphere_surface(r: f64, d: f64, rho: f64) -> f64 {
    -d + r - (r * r - rho * rho).sqrt()
}

/// Gap (m) between a sphere of radius `r` (m) touching the plane `z = 0` at the origin and that
/// plane, at the distance `rho` (m) from the axis: `g(rho) = R - sqrt(R^2 - rho^2)`, for
/// `|rho| <= R` (NaN beyond); [`sphere_surface`] at depth 0 (`-0 + R = R` exactly). A probe
/// pressed to depth `D` penetrates the undeformed surface by `D - g(rho)` there.
#[inline]
#[must_use]
pub fn sphere_gap(r: f64, rho: f64) -> f64 {
    sphere_surface(r, 0.0, rho)
}

/// The Hertz contact in series with a linear compliance: the approach `delta` (m) of a rigid
/// sphere of radius `r` (m) on a half-space of contact modulus `e_star` (Pa) when the probe
/// goes down by `d` (m) and the body behind the contact adds `c` (m/N) per newton,
///
/// `g(delta) = delta + c F_H(delta) - D = 0`,  `F_H(delta) = k delta^(3/2)`,
/// `k = (4/3) E* sqrt(R)` ([`hertz_force`]).
///
/// `Some(0)` for `d <= 0` (or NaN). `g` is increasing where `g'(delta) = 1 + (3/2) c k
/// sqrt(delta) > 0`, and the root sought is the one on that side:
///
/// - `c >= 0`: `g` is convex and increasing, `g(0) = -D < 0 <= g(D)`: exactly one root, in
///   `[0, D]`; always `Some`.
/// - `c < 0` (the body stiffer than the half-space it corrects): `g` is concave, increasing up
///   to `delta_max = (1 / ((3/2) |c| k))^2`; the root is in `[D, delta_max]` if
///   `g(delta_max) >= 0`, else there is none and the answer is `None`.
///
/// Newton's iteration from `delta = D`, safeguarded by the bracket `[lo, hi]`
/// (`g(lo) < 0 <= g(hi)`, narrowed by every iterate): a Newton step leaving the bracket is
/// replaced by bisection. From `D` Newton approaches the root monotonically (from above for
/// `c >= 0`, convex; from below for `c < 0`, concave), so in exact arithmetic the bisection
/// never acts and convergence is quadratic. It stops when the Newton step is at most
/// `1e-15 D` (the error of the returned iterate is then of the order of the step squared over
/// `D`, below rounding), after 60 iterations at most. `None` also when an iterate meets
/// `g' <= 0` (or NaN: a NaN compliance).
#[must_use]
pub fn hertz_in_series(e_star: f64, r: f64, c: f64, d: f64) -> Option<f64> {
    if !(d > 0.0) {
        return Some(0.0);
    }
    let k = 4.0 / 3.0 * e_star * r.sqrt();
    let g = |delta: f64| delta + c * k * delta.powf(1.5) - d;
    let (mut lo, mut hi) = if c >= 0.0 {
        (0.0, d)
    } else {
        let peak = (1.0 / (1.5 * c * k)).powi(2);
        if !(g(peak) >= 0.0) {
            return None;
        }
        (d, peak)
    };
    let mut delta = d;
    for _ in 0..60 {
        let value = g(delta);
        let slope = 1.0 + 1.5 * c * k * delta.sqrt();
        if !(slope > 0.0) {
            return None;
        }
        if value < 0.0 {
            lo = delta;
        } else {
            hi = delta;
        }
        let step = value / slope;
        let newton = (delta - step).max(0.0);
        if step.abs() <= 1e-15 * d.max(f64::MIN_POSITIVE) {
            return Some(newton);
        }
        delta = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
    }
    Some(delta)
}

/// Peak contact pressure (Pa) under a rigid sphere of radius `r` (m) at depth `d` (m), Hertz:
/// `p0 = 3 F / (2 pi a^2) = 2 E* a / (pi R)`, the pressure being
/// `p(rho) = p0 sqrt(1 - rho^2 / a^2)` for `rho <= a` (see [`hertz_pressure`]).
#[must_use]
pub fn hertz_peak_pressure(e_star: f64, r: f64, d: f64) -> f64 {
    2.0 * e_star * hertz_contact_radius(r, d) / (PI * r)
}

/// Contact pressure (Pa) at distance `rho` (m) under a rigid sphere of radius `r` (m) at depth
/// `d` (m), Hertz: `p(rho) = p0 sqrt(1 - rho^2 / a^2)` for `rho <= a`, 0 outside, with `p0`
/// from [`hertz_peak_pressure`] and `a` from [`hertz_contact_radius`].
#[must_use]
pub fn hertz_pressure(e_star: f64, r: f64, d: f64, rho: f64) -> f64 {
    let a = hertz_contact_radius(r, d);
    let rho = rho.abs();
    if rho >= a {
        return 0.0;
    }
    hertz_peak_pressure(e_star, r, d) * ((a - rho) * (a + rho)).sqrt() / a
}

/// `(sin u - u cos u) / 2`, by its Taylor series `sum_{n >= 1} (-1)^{n+1} n u^{2n+1} / (2n+1)!`
/// below `u = 1/2` (where the two terms cancel to `u^3 / 3`), directly above.
fn half_sin_minus_u_cos(u: f64) -> f64 {
    if u >= 0.5 {
        return 0.5 * (u.sin() - u * u.cos());
    }
    // term_n = (-1)^{n+1} n u^{2n+1} / (2n+1)!; term_1 = u^3 / 6.
    let u2 = u * u;
    let mut power = u * u2 / 6.0; // u^{2n+1} / (2n+1)! at n = 1
    let mut sum = 0.0;
    let mut sign = 1.0;
    for n in 1..=12 {
        let term = sign * n as f64 * power;
        sum += term;
        if term.abs() < 1e-18 * sum.abs() {
            break;
        }
        power *= u2 / ((2 * n + 2) as f64 * (2 * n + 3) as f64);
        sign = -sign;
    }
    sum
}

/// Normal surface displacement `w` (m, downward positive, `w >= 0`) at distance `rho` (m) from
/// the axis of a rigid sphere of radius `r` (m) pressed to depth `d` (m), Hertz. It does not
/// depend on the modulus at a given depth. With `a = sqrt(R D)`:
///
/// - inside, `rho <= a`: `w = D - rho^2 / (2R)` (the indenter's profile; `w(0) = D`);
/// - outside, `rho > a`: `w = (D / (pi a^2)) [(2 a^2 - rho^2) asin(a/rho) + rho a sqrt(1 - a^2/rho^2)]`.
///
/// These are Johnson's `u_z = ((1 - nu^2)/E) (pi p0 / (4a)) (2a^2 - rho^2)` and
/// `u_z = ((1 - nu^2)/E) (p0 / (2a)) [(2a^2 - rho^2) asin(a/rho) + rho a sqrt(1 - a^2/rho^2)]`
/// (section 3.4; matscipy's `Hertz.surface_displacements` cites p. 61) with `p0 = 2 E* a / (pi R)`.
/// Continuous at `rho = a` with `w = D/2`; far away `w -> (4/3) D a / (pi rho)`, Boussinesq's
/// `F / (pi E* rho)` for the Hertz force, with relative error `(a/rho)^2 / 10` to leading order.
///
/// The outside bracket is evaluated as `rho^2 (sin u - u cos u) / 2`, `u = 2 asin(a/rho)` (the
/// same expression), whose series avoids the cancellation of the printed form far from the
/// contact. 0 for `d <= 0`.
#[must_use]
pub fn hertz_deflection(r: f64, d: f64, rho: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let a = hertz_contact_radius(r, d);
    let rho = rho.abs();
    if rho <= a {
        return d - rho * rho / (2.0 * r);
    }
    if a == 0.0 {
        // `r d` underflows (a subnormal depth): the outside field `~ 8 d a / (3 pi rho)` is 0.
        return 0.0;
    }
    let u = 2.0 * (a / rho).asin();
    d / (PI * a * a) * rho * rho * half_sin_minus_u_cos(u)
}

/// Radial surface displacement `u_r` (m, outward positive; `u_r <= 0`, toward the axis) at
/// distance `rho` (m) under a rigid sphere of radius `r` (m) at depth `d` (m) on a body of
/// Poisson's ratio `poisson`, Hertz. With `a = sqrt(R D)` and `p0 = 2 E* a / (pi R)`:
///
/// - inside, `rho <= a`:
///   `u_r = -((1 - 2 nu)(1 + nu) / (3E)) (a^2 / rho) p0 [1 - (1 - rho^2/a^2)^(3/2)]`;
/// - outside, `rho > a`: `u_r = -((1 - 2 nu)(1 + nu) / (3E)) a^2 p0 / rho`, exactly Boussinesq's
///   radial displacement of the total force `F = (2/3) pi a^2 p0`.
///
/// Johnson section 3.4 prints these for the Hertz pressure; here they follow from
/// [`boussinesq_radial_displacement`]'s ring property with `int_0^rho p0 sqrt(1 - s^2/a^2) s ds =
/// (p0 a^2 / 3) [1 - (1 - rho^2/a^2)^(3/2)]`, and `(1 - 2 nu)(1 + nu) / E = (1 - 2 nu) /
/// ((1 - nu) E*)` makes `E*` cancel against `p0`:
/// `u_r = -(2 (1 - 2 nu) / (3 pi (1 - nu))) (a^3 / (R rho)) [1 - (1 - rho^2/a^2)^(3/2)]` inside.
/// 0 at `rho = 0` and for `d <= 0`.
#[must_use]
pub fn hertz_radial_displacement(poisson: f64, r: f64, d: f64, rho: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let a = hertz_contact_radius(r, d);
    let rho = rho.abs();
    let scale = -2.0 * (1.0 - 2.0 * poisson) / (3.0 * PI * (1.0 - poisson)) * a * a * a / r;
    if rho > a {
        return scale / rho;
    }
    if rho == 0.0 {
        return 0.0;
    }
    let t = (rho / a) * (rho / a);
    // 1 - (1 - t)^(3/2) without cancellation at small t.
    let bracket = -(1.5 * (-t).ln_1p()).exp_m1();
    scale * bracket / rho
}

// --------------------------------------------------------------------------------------------
// Rigid sphere, Sneddon (exact sphere).
// --------------------------------------------------------------------------------------------

/// `(1 + x^2) atanh(x) - x` for `0 <= x < 1`: series `sum_{n >= 1} 4n x^{2n+1} / (4n^2 - 1)`
/// below `x = 0.1` (the direct form cancels to `(4/3) x^3`), direct above.
fn sneddon_force_shape(x: f64) -> f64 {
    if x >= 0.1 {
        return (1.0 + x * x) * x.atanh() - x;
    }
    let x2 = x * x;
    let mut power = x * x2;
    let mut sum = 0.0;
    for n in 1..=20 {
        let nf = n as f64;
        let term = 4.0 * nf / (4.0 * nf * nf - 1.0) * power;
        sum += term;
        if term < 1e-18 * sum {
            break;
        }
        power *= x2;
    }
    sum
}

/// Contact radius `a` (m) of a rigid **sphere** (not a paraboloid) of radius `r` (m) pressed to
/// depth `d` (m) into the half-space, Sneddon (1965): the root `a < R` of
///
/// `D = (a/2) ln((R + a)/(R - a)) = a atanh(a/R)`,
///
/// by Newton's method on `x = a/R` from `x = min(sqrt(D/R), tanh((D/R) / tanh(D/R)))`, which
/// lies above the root; `x atanh x` is increasing and convex, so the iterates decrease
/// monotonically to it. `a -> sqrt(R D)` (Hertz) as `D/R -> 0`. 0 for `d <= 0`; `r` when `D/R`
/// is so large (beyond about 18) that the root is not representable below `R`.
#[must_use]
pub fn sneddon_sphere_contact_radius(r: f64, d: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let target = d / r;
    // The largest double below 1.
    let x_max = 1.0 - f64::EPSILON / 2.0;
    // Two upper bounds of the root: x atanh(x) >= x^2, and x >= tanh(t) gives
    // atanh(x) = t/x <= t/tanh(t). The second keeps the start off the pole at x = 1.
    let mut x = target.sqrt().min((target / target.tanh()).tanh()).min(x_max);
    // Only the largest double below 1 can lie below the root: the bounds hold in exact
    // arithmetic, and from D/R of about 9 on the second one's margin (relative 1e-8 and less)
    // is lost to rounding, so that a start a rounding below the root is still the root's best
    // double (Newton then stops at once, its step upward).
    if x >= x_max && x * x.atanh() < target {
        return r;
    }
    for _ in 0..200 {
        let at = x.atanh();
        let g = x * at - target;
        let dg = at + x / ((1.0 - x) * (1.0 + x));
        let next = x - g / dg;
        // Monotone from above; stop when the step no longer decreases x (rounding).
        if next >= x || next <= 0.0 || next.is_nan() {
            break;
        }
        let step = x - next;
        x = next;
        if step <= 1e-16 * x {
            break;
        }
    }
    x * r
}

/// Force (N) on a rigid **sphere** of radius `r` (m) pressed to depth `d` (m) into a half-space
/// of contact modulus `e_star` (Pa), Sneddon (1965):
///
/// `F = (E*/2) [(a^2 + R^2) ln((R + a)/(R - a)) - 2 a R] = E* R^2 [(1 + x^2) atanh(x) - x]`,
/// `x = a/R`, with `a` from [`sneddon_sphere_contact_radius`].
///
/// Expanding in `x`: `F = E* [(4/3) a^3/R + (8/15) a^5/R^3 + ...]` and
/// `D = a^2/R + a^4/(3 R^3) + ...`, while Hertz at the same depth gives
/// `E* [(4/3) a^3/R + (2/3) a^5/R^3 + ...]`: the sphere is **softer** than Hertz's paraboloid
/// at equal depth (it lies above the paraboloid, `R - sqrt(R^2 - rho^2) >= rho^2/(2R)`), by a
/// relative `D / (10 R)` to leading order; the two agree as `D/R -> 0`. 0 for `d <= 0`;
/// `+inf` when the contact radius reaches `R`.
#[must_use]
pub fn sneddon_sphere_force(e_star: f64, r: f64, d: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let x = sneddon_sphere_contact_radius(r, d) / r;
    if x >= 1.0 {
        return f64::INFINITY;
    }
    e_star * r * r * sneddon_force_shape(x)
}

// --------------------------------------------------------------------------------------------
// Uniform pressure on a disc (Boussinesq, Love).
// --------------------------------------------------------------------------------------------

/// Normal displacement (m, downward positive) at the centre of a disc of radius `a` (m) carrying
/// the total force `f` (N) as the uniform pressure `p = F / (pi a^2)` on a half-space of contact
/// modulus `e_star` (Pa) (Johnson section 3.4; Timoshenko and Goodier art. 138):
///
/// `w(0) = 2 (1 - nu^2) p a / E = 2 p a / E* = 2 F / (pi a E*)`.
#[must_use]
pub fn disc_centre_deflection(e_star: f64, a: f64, f: f64) -> f64 {
    2.0 * f / (PI * a * e_star)
}

/// Normal surface displacement (m, downward positive) at distance `rho` (m) from the centre of
/// a disc of radius `a > 0` (m) carrying the total force `f` (N) as the uniform pressure
/// `p = F / (pi a^2)` on a half-space of contact modulus `e_star` (Pa) (Johnson section 3.4;
/// Timoshenko and Goodier art. 138), with `K`, `E` the complete elliptic integrals of
/// **modulus** `k` ([`elliptic_k`], [`elliptic_e`]):
///
/// - inside, `rho <= a`: `w = (4 (1 - nu^2) p a / (pi E)) E(rho/a)`;
/// - outside, `rho > a`: `w = (4 (1 - nu^2) p rho / (pi E)) [E(a/rho) - (1 - a^2/rho^2) K(a/rho)]`.
///
/// Derivation (Boussinesq's kernel `w = (1/(pi E*)) int p dA / s` in polar coordinates about the
/// field point, so that `dA / s = ds dphi` and each direction contributes `p` times the length of
/// its chord through the disc): inside, `w = (p/(pi E*)) int_0^pi 2 sqrt(a^2 - rho^2 sin^2 phi) dphi
/// = 4 p a E(rho/a) / (pi E*)`; outside, the directions within `asin(a/rho)` of the centre
/// contribute `2 sqrt(a^2 - rho^2 sin^2 phi)` and the substitution `rho sin phi = a sin t` gives
/// `4 p rho [E(k) - (1 - k^2) K(k)] / (pi E*)`, `k = a/rho`.
///
/// Values: `w(0) = 2 p a / E*` ([`disc_centre_deflection`]), `w(a) = (4/pi) p a / E*` (both
/// branches, as `E(1) = 1` and `(1 - k^2) K(k) -> 0`), and far away
/// `w -> p a^2 / (E* rho) = F / (pi E* rho)` (Boussinesq), relative error `(a/rho)^2 / 8` to
/// leading order. The outside bracket is evaluated without cancellation (see the source).
#[must_use]
pub fn disc_deflection(e_star: f64, a: f64, f: f64, rho: f64) -> f64 {
    let p = f / (PI * a * a);
    let rho = rho.abs();
    if rho <= a {
        return 4.0 * p * a / (PI * e_star) * elliptic_e(rho / a);
    }
    4.0 * p * rho / (PI * e_star) * elliptic_e_minus_complement_k(a / rho)
}

/// Radial surface displacement (m, outward positive; `<= 0`) at distance `rho` (m) from the
/// centre of a disc of radius `a > 0` (m) carrying the total force `f` (N) as a uniform pressure
/// `p = F / (pi a^2)`, on a half-space of contact modulus `e_star` (Pa) and Poisson's ratio
/// `poisson` (Johnson section 3.4), from the ring property of
/// [`boussinesq_radial_displacement`]:
///
/// - inside, `rho <= a`: `u_r = -((1 - 2 nu)(1 + nu) / (2E)) p rho = -(1 - 2 nu) p rho / (2 (1 - nu) E*)`;
/// - outside, `rho > a`: `u_r = -(1 - 2 nu) p a^2 / (2 (1 - nu) E* rho)`, exactly Boussinesq's
///   radial displacement of `F` at the centre.
#[must_use]
pub fn disc_radial_displacement(e_star: f64, poisson: f64, a: f64, f: f64, rho: f64) -> f64 {
    let p = f / (PI * a * a);
    let rho = rho.abs();
    let scale = -(1.0 - 2.0 * poisson) * p / (2.0 * (1.0 - poisson) * e_star);
    if rho <= a {
        scale * rho
    } else {
        scale * a * a / rho
    }
}

#[cfg(test)]
mod tests {
    //! Every test states its bound and prints the measured error (`--nocapture` to see it).

    use super::*;
    use crate::quadrature::gauss_legendre;

    /// Young's modulus (Pa) and Poisson's ratio of a soft solid, as in the benchmark's scenes.
    const YOUNG: f64 = 1.0e5;
    pub(crate) const POISSON: f64 = 0.45;
    /// Sphere radius (m) and depth (m): a / R = 0.1.
    const R: f64 = 0.01;
    const D: f64 = 1.0e-4;

    pub(crate) fn rel(x: f64, reference: f64) -> f64 {
        ((x - reference) / reference).abs()
    }

    /// The radial surface displacement (m) at `rho` (m) of an axisymmetric pressure `p(s)` (Pa)
    /// on the disc of radius `a` (m), by the ring property of Boussinesq's radial displacement:
    /// `u_r = -(1 - 2 nu) / ((1 - nu) E* rho) int_0^min(rho, a) p(s) s ds` (`nu` = [`POISSON`]),
    /// integrated over `s = top sin(theta)` (which smooths a square-root edge of `p` at `a`) by
    /// a 24-point Gauss-Legendre rule on `panels` panels.
    pub(crate) fn ring_radial_displacement(p: impl Fn(f64) -> f64, e_star: f64, a: f64, rho: f64, panels: usize) -> f64 {
        let top = rho.min(a);
        let load = integrate(
            |theta| {
                let s = top * theta.sin();
                p(s) * s * top * theta.cos()
            },
            0.0,
            FRAC_PI_2,
            24,
            panels,
        );
        -(1.0 - 2.0 * POISSON) / ((1.0 - POISSON) * e_star * rho) * load
    }

    /// `int_lo^hi f` by an `n`-point Gauss-Legendre rule on each of `panels` equal panels.
    pub(crate) fn integrate(f: impl Fn(f64) -> f64, lo: f64, hi: f64, n: usize, panels: usize) -> f64 {
        let rule = gauss_legendre(n);
        let width = (hi - lo) / panels as f64;
        let mut sum = 0.0;
        for j in 0..panels {
            let mid = lo + (j as f64 + 0.5) * width;
            for &(x, w) in &rule {
                sum += w * f(mid + 0.5 * width * x);
            }
        }
        0.5 * width * sum
    }

    /// Boussinesq's kernel `w(x) = (1/(pi E*)) int p(y) dA / |x - y|` integrated numerically for
    /// an axisymmetric pressure `pressure(r)` vanishing outside `r = a`, at the surface point
    /// `x = (rho, 0)`: polar coordinates `(s, phi)` about `x` (`dA / s = ds dphi`), the inner
    /// integral along each chord through the disc with `s = m + h sin(theta)` (smooth for a
    /// pressure with a square-root edge), the outer over directions. Outside the disc the
    /// directions are `sin(phi') = (a/rho) sin(t)` from the direction of the centre, which
    /// removes the square-root behaviour of the chord length at the tangents.
    pub(crate) fn kernel_quadrature(pressure: &dyn Fn(f64) -> f64, a: f64, rho: f64, e_star: f64) -> f64 {
        let chord = |cos_phi: f64, sin_phi: f64| -> f64 {
            // |x + s e|^2 = rho^2 + 2 rho s cos(phi) + s^2 = a^2 at s = m +- h.
            let m = -rho * cos_phi;
            let h2 = a * a - rho * rho * sin_phi * sin_phi;
            if h2 <= 0.0 {
                return 0.0;
            }
            let h = h2.sqrt();
            integrate(
                |theta| {
                    let s = m + h * theta.sin();
                    let r2 = rho * rho + 2.0 * rho * s * cos_phi + s * s;
                    pressure(r2.max(0.0).sqrt()) * h * theta.cos()
                },
                -FRAC_PI_2,
                FRAC_PI_2,
                24,
                8,
            )
        };
        let outer = if rho < a {
            // Each chord through x counts the directions phi and phi + pi.
            integrate(|phi| chord(phi.cos(), phi.sin()), 0.0, PI, 24, 16)
        } else {
            let k = a / rho;
            integrate(
                |t| {
                    let sin_p = k * t.sin();
                    let cos_p = (1.0 - sin_p * sin_p).sqrt();
                    // phi = pi + phi': toward the centre.
                    chord(-cos_p, -sin_p) * k * t.cos() / cos_p
                },
                -FRAC_PI_2,
                FRAC_PI_2,
                24,
                16,
            )
        };
        outer / (PI * e_star)
    }

    #[test]
    fn contact_field_elliptic_known_values() {
        // Bound: 1e-14 absolute (values of order 1) for the tabulated values.
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let cases = [
            ("K(0)", elliptic_k(0.0), FRAC_PI_2),
            ("E(0)", elliptic_e(0.0), FRAC_PI_2),
            ("E(1)", elliptic_e(1.0), 1.0),
            ("K(1/sqrt 2)", elliptic_k(s), 1.854_074_677_301_371_9),
            ("E(1/sqrt 2)", elliptic_e(s), 1.350_643_881_047_675_5),
        ];
        for (name, got, want) in cases {
            let err = (got - want).abs();
            println!("{name}: {got:.17} vs {want:.17}, error {err:.2e} (bound 1e-14)");
            assert!(err <= 1e-14, "{name}");
        }
        assert_eq!(elliptic_k(1.0), f64::INFINITY);
        assert!(elliptic_k(1.5).is_nan() && elliptic_e(-1.5).is_nan());
        assert_eq!(elliptic_k(-0.3), elliptic_k(0.3));
    }

    #[test]
    fn contact_field_elliptic_against_quadrature_and_legendre() {
        // Bound: 1e-14 relative against the defining integrals, done by the trapezoidal rule on
        // a full period [0, pi] of the smooth periodic integrands (exponentially convergent);
        // 1e-14 absolute on Legendre's relation E K' + E' K - K K' = pi/2.
        // Compensated (Neumaier) summation keeps the rounding of the 4000-term sums near 1e-16.
        fn neumaier(terms: impl Iterator<Item = f64>) -> f64 {
            let (mut sum, mut comp) = (0.0f64, 0.0f64);
            for t in terms {
                let next = sum + t;
                comp += if sum.abs() >= t.abs() { (sum - next) + t } else { (t - next) + sum };
                sum = next;
            }
            sum + comp
        }
        let mut worst_quad: f64 = 0.0;
        let mut worst_legendre: f64 = 0.0;
        for &k in &[1e-8, 0.05, 0.2, 0.4, 0.6, 0.8, 0.9, 0.99, 0.999] {
            // Trapezoidal error ~ exp(-2 n acosh(1/k)): below 1e-70 at k = 0.999, n = 4000.
            let n = 4000;
            let h = PI / n as f64;
            let q = |i: usize| {
                let s = (i as f64 * h).sin();
                (1.0 - k * k * s * s).sqrt()
            };
            // int_0^{pi/2} = (1/2) int_0^pi.
            let kq = 0.5 * h * neumaier((0..n).map(|i| 1.0 / q(i)));
            let eq = 0.5 * h * neumaier((0..n).map(q));
            let ek = rel(elliptic_k(k), kq).max(rel(elliptic_e(k), eq));
            worst_quad = worst_quad.max(ek);
            // Legendre's relation needs k' < 1 in floating point: skip k = 1e-8 (k' rounds to 1).
            let kp = ((1.0 - k) * (1.0 + k)).sqrt();
            if kp < 1.0 {
                let legendre = elliptic_e(k) * elliptic_k(kp) + elliptic_e(kp) * elliptic_k(k)
                    - elliptic_k(k) * elliptic_k(kp);
                let el = (legendre - FRAC_PI_2).abs();
                println!("k = {k}: quadrature error {ek:.2e}, Legendre error {el:.2e}");
                worst_legendre = worst_legendre.max(el);
            } else {
                println!("k = {k}: quadrature error {ek:.2e}");
            }
        }
        println!("worst: quadrature {worst_quad:.2e} (bound 1e-14), Legendre {worst_legendre:.2e} (bound 1e-14)");
        assert!(worst_quad <= 1e-14);
        assert!(worst_legendre <= 1e-14);
        // E - (1 - k^2) K by its stable form against the direct difference where that is exact
        // enough (bound 1e-14 relative), and against its series (pi/4) k^2 (1 + k^2/8) at small k
        // (bound 1e-12 relative at k = 1e-3, next term O(k^4)).
        let k = 0.5;
        let direct = elliptic_e(k) - (1.0 - k * k) * elliptic_k(k);
        let err = rel(elliptic_e_minus_complement_k(k), direct);
        println!("E - k'^2 K at k = 0.5: error {err:.2e} (bound 1e-14)");
        assert!(err <= 1e-14);
        let k = 1e-3;
        let series = PI / 4.0 * k * k * (1.0 + k * k / 8.0);
        let err = rel(elliptic_e_minus_complement_k(k), series);
        println!("E - k'^2 K at k = 1e-3 vs series: error {err:.2e} (bound 1e-12)");
        assert!(err <= 1e-12);
    }

    #[test]
    fn contact_field_boussinesq_point_load_in_e_and_nu() {
        // The point load written with E and nu as in the sources: bound 1e-15 relative.
        let e_star = contact_modulus(YOUNG, POISSON);
        let (f, rho) = (0.3, 0.02);
        let w = boussinesq_deflection(e_star, f, rho);
        let w_src = f * (1.0 - POISSON * POISSON) / (PI * YOUNG * rho);
        let ur = boussinesq_radial_displacement(e_star, POISSON, f, rho);
        let ur_src = -(1.0 - 2.0 * POISSON) * (1.0 + POISSON) * f / (2.0 * PI * YOUNG * rho);
        let (ew, er) = (rel(w, w_src), rel(ur, ur_src));
        println!("point load: w error {ew:.2e}, u_r error {er:.2e} (bound 1e-15)");
        assert!(ew <= 1e-15 && er <= 1e-15);
        assert!(w > 0.0 && ur < 0.0);
    }

    #[test]
    fn contact_field_hertz_inverse_round_trip() {
        // Bound: 1e-14 relative on D -> F -> D and F -> D -> F over six decades of depth, and on
        // a^3 = 3 F R / (4 E*).
        let e_star = contact_modulus(YOUNG, POISSON);
        let mut worst: f64 = 0.0;
        for i in 0..=12 {
            let d = 1e-8 * 10f64.powf(0.5 * i as f64);
            let f = hertz_force(e_star, R, d);
            let back = hertz_depth(e_star, R, f);
            let a = hertz_contact_radius(R, d);
            let cube = 3.0 * f * R / (4.0 * e_star);
            let err = rel(back, d).max(rel(hertz_force(e_star, R, back), f)).max(rel(a * a * a, cube));
            worst = worst.max(err);
        }
        println!("Hertz round trip: worst relative error {worst:.2e} (bound 1e-14)");
        assert!(worst <= 1e-14);
        assert_eq!(hertz_force(e_star, R, -1e-3), 0.0);
        assert_eq!(hertz_depth(e_star, R, 0.0), 0.0);
        // p0 = 3F / (2 pi a^2): bound 1e-15 relative.
        let a = hertz_contact_radius(R, D);
        let err = rel(hertz_peak_pressure(e_star, R, D), 3.0 * hertz_force(e_star, R, D) / (2.0 * PI * a * a));
        println!("p0 = 3F/(2 pi a^2): error {err:.2e} (bound 1e-15)");
        assert!(err <= 1e-15);
    }

    #[test]
    fn contact_field_hertz_deflection_limits() {
        let e_star = contact_modulus(YOUNG, POISSON);
        let a = hertz_contact_radius(R, D);
        // Centre: w(0) = D (bound 1e-15 relative).
        let err = rel(hertz_deflection(R, D, 0.0), D);
        println!("w(0) = D: error {err:.2e} (bound 1e-15)");
        assert!(err <= 1e-15);
        // Edge: w(a) = D/2 from inside (bound 1e-15) and from outside at a (1 + 1e-12) (bound
        // 1e-10: the outside slope at a is finite, so the offset costs ~1e-12).
        let inside = hertz_deflection(R, D, a);
        let outside = hertz_deflection(R, D, a * (1.0 + 1e-12));
        let (ei, eo) = (rel(inside, D / 2.0), rel(outside, D / 2.0));
        println!("w(a) = D/2: inside error {ei:.2e} (bound 1e-15), outside error {eo:.2e} (bound 1e-10)");
        assert!(ei <= 1e-15 && eo <= 1e-10);
        // Slopes match at the edge (the pressure vanishes there): inside -a/R = -D/a; outside by
        // a one-sided difference (bound 1e-4 relative).
        // Outside, w = D/2 - D (rho/a - 1) + O((rho/a - 1)^(3/2)): a step of 1e-10 a keeps the
        // O(sqrt) truncation near 1e-5 and the rounding near 1e-6.
        let hstep = 1e-10 * a;
        let slope = (hertz_deflection(R, D, a + 2.0 * hstep) - hertz_deflection(R, D, a + hstep)) / hstep;
        let err = rel(slope, -D / a);
        println!("slope at a: outside {slope:.6e} vs inside {:.6e}, error {err:.2e} (bound 1e-4)", -D / a);
        assert!(err <= 1e-4);
        // Far field at rho = 20 a: w -> (4/3) D a / (pi rho) = F / (pi E* rho) (Boussinesq's
        // point load of the Hertz force). Bound 1 %; leading-order error (a/rho)^2 / 10 = 2.5e-4.
        let rho = 20.0 * a;
        let w = hertz_deflection(R, D, rho);
        let far = 4.0 / 3.0 * D * a / (PI * rho);
        let point = boussinesq_deflection(e_star, hertz_force(e_star, R, D), rho);
        let same = rel(far, point);
        let err = rel(w, point);
        println!(
            "far field rho = 20a: error {err:.3e} (bound 1e-2; predicted (a/rho)^2/10 = {:.3e}); \
             (4/3) D a/(pi rho) vs F/(pi E* rho): {same:.2e} (bound 1e-15)",
            (a / rho).powi(2) / 10.0
        );
        assert!(err <= 1e-2 && same <= 1e-15);
        assert!(rel(err, (a / rho).powi(2) / 10.0) < 0.05, "leading-order far-field error");
        // Far from the contact the stable form keeps the asymptote (bound 1e-9 relative at
        // rho = 1e4 a, predicted error 1e-9).
        let rho = 1e4 * a;
        let err = rel(hertz_deflection(R, D, rho), boussinesq_deflection(e_star, hertz_force(e_star, R, D), rho));
        println!("far field rho = 1e4 a: error {err:.3e} (bound 2e-9)");
        assert!(err <= 2e-9);
        // Series and direct forms of (sin u - u cos u)/2 meet at u = 1/2 (bound 1e-15 relative).
        let u = 0.5 - 1e-15;
        let err = rel(half_sin_minus_u_cos(u), 0.5 * (u.sin() - u * u.cos()));
        println!("(sin u - u cos u)/2 at the branch: error {err:.2e} (bound 1e-14)");
        assert!(err <= 1e-14);
        assert_eq!(hertz_deflection(R, 0.0, 0.5 * a), 0.0);
    }

    #[test]
    fn contact_field_hertz_deflection_against_kernel_quadrature() {
        // The closed form against Boussinesq's kernel integrated numerically over the Hertz
        // pressure (which also checks F(D) and p0). Bound 1e-9 relative.
        let e_star = contact_modulus(YOUNG, POISSON);
        let a = hertz_contact_radius(R, D);
        let pressure = |r: f64| hertz_pressure(e_star, R, D, r);
        let mut worst: f64 = 0.0;
        for &x in &[0.0, 0.3, 0.7, 0.95, 1.0, 1.05, 1.5, 3.0, 10.0] {
            let rho = x * a;
            let q = kernel_quadrature(&pressure, a, rho, e_star);
            let err = rel(hertz_deflection(R, D, rho), q);
            println!("rho/a = {x}: closed form {:.12e}, quadrature {q:.12e}, error {err:.2e}", hertz_deflection(R, D, rho));
            worst = worst.max(err);
        }
        println!("worst {worst:.2e} (bound 1e-9)");
        assert!(worst <= 1e-9);
    }

    #[test]
    fn contact_field_hertz_radial_displacement() {
        let e_star = contact_modulus(YOUNG, POISSON);
        let a = hertz_contact_radius(R, D);
        let p0 = hertz_peak_pressure(e_star, R, D);
        // Zero on the axis, continuous at a (bound 1e-12 relative across a (1 +- 1e-13)).
        assert_eq!(hertz_radial_displacement(POISSON, R, D, 0.0), 0.0);
        let lo = hertz_radial_displacement(POISSON, R, D, a * (1.0 - 1e-13));
        let hi = hertz_radial_displacement(POISSON, R, D, a * (1.0 + 1e-13));
        let err = rel(lo, hi);
        println!("u_r continuity at a: {err:.2e} (bound 1e-12)");
        assert!(err <= 1e-12 && lo < 0.0);
        // Johnson's E, nu form with p0, inside (rho = 0.4 a) and outside (2 a): bound 1e-14.
        let c = (1.0 - 2.0 * POISSON) * (1.0 + POISSON) / (3.0 * YOUNG);
        let rho = 0.4 * a;
        let inside = -c * a * a / rho * p0 * (1.0 - (1.0 - (rho / a).powi(2)).powf(1.5));
        let rho_o = 2.0 * a;
        let outside = -c * a * a * p0 / rho_o;
        let (ei, eo) = (
            rel(hertz_radial_displacement(POISSON, R, D, rho), inside),
            rel(hertz_radial_displacement(POISSON, R, D, rho_o), outside),
        );
        println!("u_r vs E, nu form: inside {ei:.2e}, outside {eo:.2e} (bound 1e-14)");
        assert!(ei <= 1e-14 && eo <= 1e-14);
        // Outside, exactly Boussinesq's radial displacement of F (bound 1e-14 relative at 1.5 a,
        // 20 a).
        let f = hertz_force(e_star, R, D);
        for &x in &[1.5, 20.0] {
            let err = rel(hertz_radial_displacement(POISSON, R, D, x * a), boussinesq_radial_displacement(e_star, POISSON, f, x * a));
            println!("u_r at {x} a vs point load: {err:.2e} (bound 1e-14)");
            assert!(err <= 1e-14);
        }
        // Against the ring integral -(1 - 2 nu) / ((1 - nu) E* rho) int_0^rho p s ds by
        // quadrature (bound 1e-10 relative), inside and outside.
        for &x in &[0.01, 0.5, 0.9, 1.0, 1.7] {
            let rho = x * a;
            let q = ring_radial_displacement(|s| hertz_pressure(e_star, R, D, s), e_star, a, rho, 8);
            let err = rel(hertz_radial_displacement(POISSON, R, D, rho), q);
            println!("u_r at {x} a vs ring quadrature: {err:.2e} (bound 1e-10)");
            assert!(err <= 1e-10);
        }
        // Incompressible: no radial displacement.
        assert_eq!(hertz_radial_displacement(0.5, R, D, 0.5 * a), 0.0);
    }

    #[test]
    fn contact_field_ring_property() {
        // The radial field of a ring of radius s at radius rho, per unit ring force and in units
        // of Boussinesq's coefficient: (1/2pi) int_0^{2pi} (rho - s cos t) / |x - y|^2 dt is 1/rho
        // outside the ring and 0 inside. Trapezoidal rule on the periodic integrand; bound 1e-12
        // absolute (times rho).
        let mut worst: f64 = 0.0;
        for &(rho, s) in &[(1.0, 0.3), (1.0, 0.8), (0.5, 1.0), (0.2, 1.0), (3.0, 1.0)] {
            let n = 4000;
            let mut sum = 0.0;
            for i in 0..n {
                let t = 2.0 * PI * i as f64 / n as f64;
                sum += (rho - s * t.cos()) / (rho * rho + s * s - 2.0 * rho * s * t.cos());
            }
            let mean = sum / n as f64;
            let want = if s < rho { 1.0 / rho } else { 0.0 };
            let err = (mean - want).abs() * rho;
            println!("ring s = {s}, rho = {rho}: {mean:.15} vs {want:.15}, error {err:.2e}");
            worst = worst.max(err);
        }
        println!("worst {worst:.2e} (bound 1e-12)");
        assert!(worst <= 1e-12);
    }

    #[test]
    fn hertz_at_a_subnormal_depth_is_finite() {
        // The hostile corpus presses the sphere to 5e-324 m: the approach in series is that
        // depth, whose contact radius sqrt(R D) underflows to 0; the field must stay finite
        // (the depth at the contact point, 0 off it) and the force 0.
        let e_star = contact_modulus(YOUNG, POISSON);
        for d in [5e-324, 1e-320, f64::MIN_POSITIVE] {
            let delta = hertz_in_series(e_star, R, 1e-4, d).expect("c >= 0 has the root");
            assert!(delta.is_finite() && (0.0..=d).contains(&delta), "d = {d:e}: delta = {delta:e}");
            for rho in [0.0, 1e-6, 1e-3, 0.05] {
                let w = hertz_deflection(R, delta, rho);
                println!("d = {d:e}, rho = {rho:e}: delta = {delta:e}, w = {w:e}");
                assert!(w.is_finite() && (0.0..=d).contains(&w), "d = {d:e}, rho = {rho}: w = {w:e}");
            }
            assert!(hertz_force(e_star, R, delta).is_finite());
        }
    }

    #[test]
    fn contact_field_sneddon_sphere() {
        let e_star = contact_modulus(YOUNG, POISSON);
        // The contact radius solves a atanh(a/R) = D: bound 1e-14 relative residual for
        // D/R <= 1; at D/R = 5 (a/R = 1 - 9e-5) one ulp of x moves x atanh(x) by 1.2e-13
        // relative, so the bound there is 1e-12.
        for &(dr, bound) in &[(1e-8, 1e-14), (1e-4, 1e-14), (0.01, 1e-14), (0.2, 1e-14), (1.0, 1e-14), (5.0, 1e-12)] {
            let a = sneddon_sphere_contact_radius(R, dr * R);
            let x = a / R;
            let err = rel(R * x * x.atanh(), dr * R);
            println!("Sneddon D/R = {dr}: a/R = {x:.15}, residual {err:.2e} (bound {bound:.0e})");
            assert!(err <= bound && x < 1.0);
        }
        // Deep: D/R from 1 to 18 by quarters (from about 9 on the start's margin above the root
        // is below rounding, which once returned R itself, an infinite force and a NaN field).
        // x < 1 and a finite force at every depth; the residual within what one ulp of x
        // moves x atanh(x) there, `ulp / ((1 - x) D/R)`, at most 1e-6 at D/R = 18.
        for q in 4..=72 {
            let dr = q as f64 / 4.0;
            let x = sneddon_sphere_contact_radius(R, dr * R) / R;
            let err = rel(x * x.atanh(), dr);
            let bound = (8.0 * f64::EPSILON / ((1.0 - x) * dr)).max(1e-14);
            assert!(x < 1.0 && err <= bound && sneddon_sphere_force(e_star, R, dr * R).is_finite(), "D/R = {dr}: a/R = {x}, residual {err:.2e} (bound {bound:.1e})");
        }
        println!("Sneddon D/R = 1 to 18: a/R < 1, finite forces, residuals within one ulp of x");
        // Hand value: x = 1/2 gives D/R = atanh(1/2)/2 and F/(E* R^2) = (5/4) atanh(1/2) - 1/2
        // (bound 1e-14 relative).
        let at = 0.5f64.atanh();
        let a = sneddon_sphere_contact_radius(R, 0.5 * at * R);
        let f = sneddon_sphere_force(e_star, R, 0.5 * at * R);
        let (ea, ef) = (rel(a, 0.5 * R), rel(f, e_star * R * R * (1.25 * at - 0.5)));
        println!("Sneddon at a = R/2: radius error {ea:.2e}, force error {ef:.2e} (bound 1e-14)");
        assert!(ea <= 1e-14 && ef <= 1e-14);
        // The printed form (E*/2)[(a^2 + R^2) ln((R+a)/(R-a)) - 2aR] at a = 0.3 R (bound 1e-14).
        let a = 0.3 * R;
        let d = 0.5 * a * ((R + a) / (R - a)).ln();
        let printed = 0.5 * e_star * ((a * a + R * R) * ((R + a) / (R - a)).ln() - 2.0 * a * R);
        let err = rel(sneddon_sphere_force(e_star, R, d), printed);
        println!("Sneddon vs printed form at a = 0.3R: {err:.2e} (bound 1e-14)");
        assert!(err <= 1e-14);
        // Series and direct forms of the force shape meet at x = 0.1 (bound 1e-13 relative; the
        // direct form loses ~x^-2 = 100 ulps there).
        let x = 0.1 - 1e-16;
        let err = rel(sneddon_force_shape(x), (1.0 + x * x) * x.atanh() - x);
        println!("force shape at the branch: {err:.2e} (bound 1e-13)");
        assert!(err <= 1e-13);
        // Agreement with Hertz as D/R -> 0: relative difference -D/(10R) to leading order;
        // bound |ratio - 1| <= D/R and within 1 % of the predicted D/(10R) for D/R <= 1e-3.
        for &dr in &[1e-6, 1e-4, 1e-3] {
            let d = dr * R;
            let ratio = sneddon_sphere_force(e_star, R, d) / hertz_force(e_star, R, d);
            let diff = ratio - 1.0;
            println!("D/R = {dr}: Sneddon/Hertz - 1 = {diff:.4e} (predicted {:.4e}, bound |.| <= {dr:.0e})", -dr / 10.0);
            assert!(diff.abs() <= dr);
            assert!(rel(diff, -dr / 10.0) <= 1e-2);
        }
        // At D = 0.2 R the sphere is softer than the paraboloid (derived sign: F_Sneddon < F_Hertz);
        // the leading-order estimate says by about 2 %.
        let d = 0.2 * R;
        let (fs, fh) = (sneddon_sphere_force(e_star, R, d), hertz_force(e_star, R, d));
        println!("D = 0.2R: Sneddon {fs:.6e} N, Hertz {fh:.6e} N, ratio {:.6} (softer: < 1)", fs / fh);
        assert!(fs < fh);
        assert!(fs / fh > 0.95);
        assert_eq!(sneddon_sphere_force(e_star, R, 0.0), 0.0);
        assert_eq!(sneddon_sphere_force(e_star, R, 100.0 * R), f64::INFINITY);
    }

    #[test]
    fn contact_field_disc_limits() {
        let e_star = contact_modulus(YOUNG, POISSON);
        let (a, f) = (0.004, 0.25);
        let p = f / (PI * a * a);
        // Centre: 2 (1 - nu^2) p a / E = 2 (1 - nu^2) F / (pi a E) (bound 1e-15 relative).
        let centre = disc_deflection(e_star, a, f, 0.0);
        let src = 2.0 * (1.0 - POISSON * POISSON) * p * a / YOUNG;
        let src_f = 2.0 * (1.0 - POISSON * POISSON) * f / (PI * a * YOUNG);
        let err = rel(centre, src).max(rel(disc_centre_deflection(e_star, a, f), src_f));
        println!("disc centre: error {err:.2e} (bound 1e-15)");
        assert!(err <= 1e-15);
        // Edge: (4/pi) (1 - nu^2) p a / E (bound 1e-15), and from outside at a (1 + 1e-12)
        // (bound 1e-9: the slope is logarithmically infinite at the edge, offset 1e-12 costs
        // ~ 1e-12 ln(1e12)).
        let edge = 4.0 / PI * (1.0 - POISSON * POISSON) * p * a / YOUNG;
        let ei = rel(disc_deflection(e_star, a, f, a), edge);
        let eo = rel(disc_deflection(e_star, a, f, a * (1.0 + 1e-12)), edge);
        println!("disc edge: inside {ei:.2e} (bound 1e-15), outside {eo:.2e} (bound 1e-9)");
        assert!(ei <= 1e-15 && eo <= 1e-9);
        // Far field at rho = 20 a: F (1 - nu^2) / (pi E rho), bound 1 %; leading-order error
        // (a/rho)^2 / 8 = 3.1e-4.
        for &x in &[20.0, 1e4] {
            let rho = x * a;
            let point = f * (1.0 - POISSON * POISSON) / (PI * YOUNG * rho);
            let err = rel(disc_deflection(e_star, a, f, rho), point);
            let predicted = 1.0 / (8.0 * x * x);
            println!("disc far field rho = {x} a: error {err:.3e} (predicted {predicted:.3e}; bound 1e-2, and within 5 % of predicted)");
            assert!(err <= 1e-2);
            assert!(rel(err, predicted) <= 0.05);
        }
    }

    #[test]
    fn contact_field_disc_deflection_against_kernel_quadrature() {
        // The elliptic-integral closed form (and so its modulus notation) against Boussinesq's
        // kernel integrated numerically over the uniform pressure. Bound 1e-11 relative.
        let e_star = contact_modulus(YOUNG, POISSON);
        let (a, f) = (0.004, 0.25);
        let p = f / (PI * a * a);
        let pressure = |r: f64| if r <= a { p } else { 0.0 };
        let mut worst: f64 = 0.0;
        for &x in &[0.0, 0.2, 0.5, 0.8, 0.95, 1.0, 1.02, 1.3, 2.0, 5.0, 20.0] {
            let rho = x * a;
            let q = kernel_quadrature(&pressure, a, rho, e_star);
            let w = disc_deflection(e_star, a, f, rho);
            let err = rel(w, q);
            println!("rho/a = {x}: closed form {w:.12e}, quadrature {q:.12e}, error {err:.2e}");
            worst = worst.max(err);
        }
        println!("worst {worst:.2e} (bound 1e-11)");
        assert!(worst <= 1e-11);
        // The parameter reading (E(m) with m = rho/a) would be wrong by percents: show it.
        let rho = 0.5 * a;
        let wrong = 4.0 * p * a / (PI * e_star) * elliptic_e((rho / a).sqrt());
        let q = kernel_quadrature(&pressure, a, rho, e_star);
        println!("modulus-as-parameter misreading at rho = a/2: error {:.2e}", rel(wrong, q));
        assert!(rel(wrong, q) > 1e-2);
    }

    #[test]
    fn contact_field_disc_radial_displacement() {
        // Ring integral by quadrature (bound 1e-12 relative), continuity at a (bound 1e-12),
        // outside equal to the point load (bound 1e-14).
        let e_star = contact_modulus(YOUNG, POISSON);
        let (a, f) = (0.004, 0.25);
        let p = f / (PI * a * a);
        for &x in &[0.3, 1.0, 2.5] {
            let rho = x * a;
            let top = rho.min(a);
            let load = integrate(|s| p * s, 0.0, top, 8, 1);
            let q = -(1.0 - 2.0 * POISSON) / ((1.0 - POISSON) * e_star * rho) * load;
            let err = rel(disc_radial_displacement(e_star, POISSON, a, f, rho), q);
            println!("disc u_r at {x} a vs ring quadrature: {err:.2e} (bound 1e-12)");
            assert!(err <= 1e-12);
        }
        let lo = disc_radial_displacement(e_star, POISSON, a, f, a * (1.0 - 1e-13));
        let hi = disc_radial_displacement(e_star, POISSON, a, f, a * (1.0 + 1e-13));
        let err = rel(lo, hi);
        println!("disc u_r continuity at a: {err:.2e} (bound 1e-12)");
        assert!(err <= 1e-12);
        let rho = 20.0 * a;
        let err = rel(disc_radial_displacement(e_star, POISSON, a, f, rho), boussinesq_radial_displacement(e_star, POISSON, f, rho));
        println!("disc u_r at 20 a vs point load: {err:.2e} (bound 1e-14)");
        assert!(err <= 1e-14);
        // E, nu form inside: -(1 - 2nu)(1 + nu) p rho / (2E) (bound 1e-14).
        let rho = 0.6 * a;
        let src = -(1.0 - 2.0 * POISSON) * (1.0 + POISSON) * p * rho / (2.0 * YOUNG);
        let err = rel(disc_radial_displacement(e_star, POISSON, a, f, rho), src);
        println!("disc u_r vs E, nu form: {err:.2e} (bound 1e-14)");
        assert!(err <= 1e-14);
    }

    /// `delta + c F_H(delta) - D` by bisection to adjacent floats (`lo` with `g < 0`, `hi` with
    /// `g >= 0`), `F_H` as [`hertz_force`] computes it: the reference of the series root.
    fn series_by_bisection(e_star: f64, r: f64, c: f64, d: f64, mut lo: f64, mut hi: f64) -> f64 {
        loop {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                return mid;
            }
            if mid + c * hertz_force(e_star, r, mid) < d {
                lo = mid;
            } else {
                hi = mid;
            }
        }
    }

    #[test]
    fn hertz_in_series_against_manufactured_roots_and_bisection() {
        // Manufactured roots: for a chosen delta, D = delta + c F_H(delta); the solver must give
        // delta back to 1e-14 relative (the root's condition number D / (delta g') is at most 1
        // for c >= 0 and of order 1 here for c < 0), and agree with a bisection to adjacent
        // floats to 1e-14. The compliance spans c k sqrt(delta) from 1e-3 to 1e3 and, negative,
        // up to -0.6 (g' = 1 - 0.9 > 0 at the root).
        let e_star = contact_modulus(YOUNG, POISSON);
        let k = 4.0 / 3.0 * e_star * R.sqrt();
        let mut worst = (0.0f64, 0.0f64);
        for &delta in &[1e-7f64, 1e-5, 1e-4, 1e-3, 5e-3] {
            for &s in &[0.0, 1e-3, 0.1, 1.0, 10.0, 1e3, -0.1, -0.3, -0.6] {
                let c = s / (k * delta.sqrt());
                let d = delta + c * hertz_force(e_star, R, delta);
                let got = hertz_in_series(e_star, R, c, d).unwrap_or_else(|| panic!("no root for delta {delta}, s {s}"));
                let (lo, hi) = if c >= 0.0 { (0.0, d) } else { (d, (1.0 / (1.5 * c * k)).powi(2)) };
                let reference = series_by_bisection(e_star, R, c, d, lo, hi);
                let (em, eb) = (rel(got, delta), rel(got, reference));
                worst = (worst.0.max(em), worst.1.max(eb));
                assert!(em <= 1e-14 && eb <= 1e-14, "delta {delta}, s {s}: {em:.2e} vs manufactured, {eb:.2e} vs bisection");
            }
        }
        println!("Hertz in series: worst {:.2e} vs the manufactured root, {:.2e} vs bisection (bound 1e-14)", worst.0, worst.1);
        // The former bisection on [0, D] to 1e-15 D (the frame's local field) against Newton: they
        // differ by at most that tolerance (relative to delta, by up to 1e-15 D / delta).
        let (mut former, mut former_relative) = (0.0f64, 0.0f64);
        for &d in &[1e-6f64, 1e-4, 3e-3, 1e-2] {
            for &c in &[0.0, 1e-4, 1e-2, 1.0, 1e2] {
                let (mut lo, mut hi) = (0.0f64, d);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid + c * hertz_force(e_star, R, mid) < d {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo <= 1e-15 * d {
                        break;
                    }
                }
                let (newton, bisected) = (hertz_in_series(e_star, R, c, d).unwrap(), 0.5 * (lo + hi));
                former_relative = former_relative.max(rel(newton, bisected));
                former = former.max((newton - bisected).abs() / d);
            }
        }
        println!(
            "Hertz in series: Newton vs the bisection to 1e-15 D, worst {former:.2e} D (bound 1e-15 D, the bisection's own tolerance), {former_relative:.2e} of delta"
        );
        assert!(former <= 1e-15);
        // No contact, and no root on the increasing side (c k sqrt(D) = -1: g' < 0 from
        // delta = (4/9) D on, g's peak below 0).
        assert_eq!(hertz_in_series(e_star, R, 1.0, 0.0), Some(0.0));
        assert_eq!(hertz_in_series(e_star, R, 1.0, -1e-3), Some(0.0));
        assert_eq!(hertz_in_series(e_star, R, -1.0 / (k * 1e-3f64.sqrt()), 1e-3), None);
        assert_eq!(hertz_in_series(e_star, R, f64::NAN, 1e-3), None);
    }

    #[test]
    fn sphere_gap_matches_the_cancellation_free_form() {
        // R - sqrt(R^2 - rho^2) against rho^2 / (R + sqrt(R^2 - rho^2)): absolute 1e-15 R
        // (the direct form's rounding), exact at the axis and at the rim.
        let mut worst = 0.0f64;
        for i in 0..=100 {
            let rho = R * i as f64 / 100.0;
            let stable = rho * rho / (R + (R * R - rho * rho).sqrt());
            worst = worst.max((sphere_gap(R, rho) - stable).abs() / R);
        }
        println!("sphere gap: worst {worst:.2e} R vs the cancellation-free form (bound 1e-15 R)");
        assert!(worst <= 1e-15);
        assert_eq!(sphere_gap(R, 0.0), 0.0);
        assert_eq!(sphere_gap(R, R), R);
        assert_eq!(sphere_gap(R, -0.5 * R), sphere_gap(R, 0.5 * R));
        // The surface at depth D is the gap minus D, to rounding (bound 1e-15 R), and exactly
        // the direct (R - D) - sqrt(R^2 - rho^2).
        for i in 0..=10 {
            let rho = R * i as f64 / 10.0;
            let z = sphere_surface(R, D, rho);
            assert!((z - (sphere_gap(R, rho) - D)).abs() <= 1e-15 * R);
            assert_eq!(z, (R - D) - (R * R - rho * rho).sqrt());
        }
    }
}
