//! The update of the subtraction peer: the half-space's exact contact near the probe, the
//! tabulated finite-body response everywhere, no solve.
//!
//! With the contact point `x_c` in grid cell `k_0..k_3` (bilinear weights `w_k`), the finite
//! body's compliance at the contact point is `c = sum_k w_k c_k` (m/N) and the block's response
//! per newton at render vertex `v` is `H(v) = sum_k w_k H_k(v)` ([`crate::tables`]).
//!
//! - `indent` (rigid sphere of radius `R` to the depth `D`): the approach splits into the
//!   half-space's and the body's, `D = delta(a) + c F(a)`, with Sneddon's exact sphere
//!   (`delta = a atanh(a/R)`, `F = E* R^2 [(1 + x^2) atanh x - x]`, `x = a/R`; Sneddon 1965) or,
//!   as an option, Hertz's paraboloid (`delta = a^2 / R`, `F = 4 E* a^3 / (3R)`); the scalar
//!   root `a` is found by safeguarded Newton. The force on the probe is `F(a)`.
//! - `force` (the total `F` as a uniform traction on the footprint disc of radius `R`): the
//!   uniform disc's field, and the reported depth is its centre deflection `2F/(pi R E*)` plus
//!   `c F`.
//!
//! The field is `u(v) = F H(v)` at every vertex, and within [`SubtractModel::near_radius`] of the
//! contact point the tabulated Boussinesq kernel is swapped for the exact near field:
//! `u(v) = u_exact(v) + F (H(v) - sum_k w_k u_B*(v; x_k))`, where `u_exact` is Sneddon's (or
//! Hertz's, or the uniform disc's) surface field on the top face and `F u_B(v; x_c)` off it.
//! Outside that radius the bilinear interpolation of `u_B` between grid points errs by about
//! `s^2 / (4 r^2)` of the field (`s` the grid spacing, `r` the distance), and Sneddon's field
//! differs from the point load's by a relative `(a / r)^2 / 10` (the disc's by `(R / r)^2 / 8`).
//!
//! The update allocates nothing and touches `3 nv` numbers of each of four table rows, plus
//! the vertices near the probe.

use nalgebra::{Point2, Point3, Vector3};
use skelbench_contact as contact;
use skelbench_contact::sneddon_field::AxisymmetricProfile;
use skelbench_method::{ProbeLoad, ProbeState};
use skelbench_scene::{RenderMesh, Scene};

use crate::tables::{floored_kernel, kernel_floor, Tables};

/// The contact law of the near field under `indent`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ContactLaw {
    /// Sneddon's rigid sphere (the reference's exact sphere profile).
    Sneddon,
    /// Hertz's paraboloid.
    Hertz,
}

/// `(1 + x^2) atanh(x) - x`, by its series `sum_{n >= 1} 4n x^{2n+1} / (4n^2 - 1)` below 0.1.
fn sneddon_shape(x: f64) -> f64 {
    if x >= 0.1 {
        return (1.0 + x * x) * x.atanh() - x;
    }
    let x2 = x * x;
    let mut power = x * x2;
    let mut sum = 0.0;
    for n in 1..=12 {
        let nf = n as f64;
        sum += 4.0 * nf / (4.0 * nf * nf - 1.0) * power;
        power *= x2;
    }
    sum
}

/// The contact radius `a` (m) with `delta(a) + c F(a) = d` under `law`, and `F(a)` (N).
pub fn contact_root(law: ContactLaw, e_star: f64, r: f64, c: f64, d: f64) -> Result<(f64, f64), String> {
    if !(d > 0.0) {
        return Ok((0.0, 0.0));
    }
    // g(x) = delta(x R) + c F(x R) - d on x = a / R in (0, 1).
    let g = |x: f64| -> (f64, f64) {
        match law {
            ContactLaw::Sneddon => {
                let at = x.atanh();
                let delta = r * x * at;
                let f = e_star * r * r * sneddon_shape(x);
                let ddelta = r * (at + x / ((1.0 - x) * (1.0 + x)));
                let df = e_star * r * r * (2.0 * x * at + 2.0 * x * x / ((1.0 - x) * (1.0 + x)));
                (delta + c * f - d, ddelta + c * df)
            }
            ContactLaw::Hertz => {
                let delta = r * x * x;
                let f = 4.0 / 3.0 * e_star * r * r * x * x * x;
                (delta + c * f - d, 2.0 * r * x + c * 4.0 * e_star * r * r * x * x)
            }
        }
    };
    let force = |x: f64| match law {
        ContactLaw::Sneddon => e_star * r * r * sneddon_shape(x),
        ContactLaw::Hertz => 4.0 / 3.0 * e_star * r * r * x * x * x,
    };
    // Bracket: g(0) = -d < 0; find hi with g(hi) > 0.
    let (mut lo, mut hi) = (0.0f64, (d / r).sqrt().min(0.5));
    let mut tries = 0;
    while g(hi).0 <= 0.0 {
        lo = hi;
        hi = 0.5 * (hi + 1.0);
        tries += 1;
        if tries > 60 || hi >= 1.0 - 1e-15 {
            return Err(format!("no contact radius below the probe radius carries the depth {d:e} m (body compliance {c:e} m/N)"));
        }
    }
    let mut x = 0.5 * (lo + hi);
    for _ in 0..100 {
        let (gx, dg) = g(x);
        if gx > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let mut next = x - gx / dg;
        if !(next > lo && next < hi) || !dg.is_finite() || dg <= 0.0 {
            next = 0.5 * (lo + hi);
        }
        if (next - x).abs() <= 1e-15 * x || hi - lo <= 1e-15 * hi {
            x = next;
            break;
        }
        x = next;
    }
    if !(x > 0.0 && x < 1.0) {
        return Err(format!("contact root out of range (a/R = {x})"));
    }
    Ok((x * r, force(x)))
}

/// The built model.
#[derive(Debug)]
pub struct SubtractModel {
    /// The tables.
    pub tables: Tables,
    vertices: Vec<Point3<f64>>,
    on_top: Vec<bool>,
    /// Near-field candidates per grid cell (CSR).
    near_start: Vec<u32>,
    near_items: Vec<u32>,
    /// Radius (m) within which the exact near field replaces the tabulated kernel.
    pub near_radius: f64,
    law: ContactLaw,
    young: f64,
    poisson: f64,
    e_star: f64,
    radius: f64,
    top: f64,
    size: Vector3<f64>,
    floor: f64,
    out: Vec<Vector3<f64>>,
    /// Vertices that took the exact near field in the last update.
    pub last_near: usize,
    /// The largest tabulated response component (m/N), for the range check of the load.
    max_response: f64,
    /// Whether the body's compliance is averaged over the contact patch ([`patch_points`]).
    pub patch_mean: bool,
}

/// Seven points of the contact disc of radius `a` (m) and their weights for the mean of a
/// smooth function under the contact pressure: the centre (weight 1/7) and six points on the
/// ring of radius `r1 a`, `r1^2 = (7/6) <rho^2>`, which keeps the pressure's second moment
/// `<rho^2>` (`2 a^2 / 5` for Hertz's `sqrt(1 - rho^2 / a^2)`, which Sneddon's sphere's
/// pressure is close to; `a^2 / 2` for the uniform disc). Exact for quadratic functions.
pub fn patch_points(a: f64, uniform: bool) -> [([f64; 2], f64); 7] {
    let second = if uniform { 0.5 } else { 0.4 };
    let r1 = a * (second * 7.0 / 6.0f64).sqrt();
    let mut out = [([0.0, 0.0], 1.0 / 7.0); 7];
    for (k, o) in out.iter_mut().enumerate().skip(1) {
        let t = std::f64::consts::TAU * (k - 1) as f64 / 6.0;
        o.0 = [r1 * t.cos(), r1 * t.sin()];
    }
    out
}

impl SubtractModel {
    /// The model of `scene` on `mesh` from its `tables`; the near field within `near_radius`
    /// (m) of the contact point.
    pub fn new(scene: &Scene, mesh: &RenderMesh, tables: Tables, near_radius: f64, law: ContactLaw) -> SubtractModel {
        let top = scene.solid.size.z;
        let tol = scene.length_tolerance();
        let grid = tables.grid;
        let cells = (grid.count[0] - 1) * (grid.count[1] - 1);
        let mut near_start = Vec::with_capacity(cells + 1);
        let mut near_items = Vec::new();
        near_start.push(0u32);
        for j in 0..grid.count[1] - 1 {
            for i in 0..grid.count[0] - 1 {
                let lo = grid.point(i + grid.count[0] * j);
                let hi = Point2::new(lo.x + grid.step[0], lo.y + grid.step[1]);
                for (v, p) in mesh.vertices.iter().enumerate() {
                    let dx = (lo.x - p.x).max(p.x - hi.x).max(0.0);
                    let dy = (lo.y - p.y).max(p.y - hi.y).max(0.0);
                    let dz = (top - p.z).max(0.0);
                    if dx * dx + dy * dy + dz * dz <= near_radius * near_radius {
                        near_items.push(v as u32);
                    }
                }
                near_start.push(near_items.len() as u32);
            }
        }
        let (e, nu) = (scene.material.young, scene.material.poisson);
        let max_response = tables.response.iter().fold(0.0f64, |m, h| m.max(f64::from(h.abs())));
        SubtractModel {
            floor: kernel_floor(&grid),
            tables,
            on_top: mesh.vertices.iter().map(|p| (p.z - top).abs() <= tol).collect(),
            vertices: mesh.vertices.clone(),
            near_start,
            near_items,
            near_radius,
            law,
            young: e,
            poisson: nu,
            e_star: contact::contact_modulus(e, nu),
            radius: scene.probe.radius,
            top,
            size: scene.solid.size,
            out: vec![Vector3::zeros(); mesh.vertices.len()],
            last_near: 0,
            max_response,
            patch_mean: false,
        }
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.tables.memory_bytes() + self.vertices.len() * (24 + 24 + 1) + (self.near_start.len() + self.near_items.len()) * 4
    }

    /// The displacements of the last update (m).
    pub fn displacements(&self) -> &[Vector3<f64>] {
        &self.out
    }

    /// The body's compliance (m/N) averaged over the contact disc of radius `a` at `p` under the
    /// pressure's weights ([`patch_points`]); points of the disc beyond the grid take the
    /// grid's nearest point. `None` where a cell corner was not computed.
    fn patch_compliance(&self, p: Point2<f64>, a: f64, uniform: bool) -> Option<f64> {
        let g = self.tables.grid;
        let (lo, hi) = (
            [g.origin[0], g.origin[1]],
            [g.origin[0] + g.step[0] * (g.count[0] - 1) as f64, g.origin[1] + g.step[1] * (g.count[1] - 1) as f64],
        );
        let mut c = 0.0;
        for (s, w) in patch_points(a, uniform) {
            let q = Point2::new((p.x + s[0]).clamp(lo[0], hi[0]), (p.y + s[1]).clamp(lo[1], hi[1]));
            c += w * self.compliance_at(q)?;
        }
        Some(c)
    }

    /// The finite body's compliance (m/N) at `p`, interpolated; `None` outside the tables.
    pub fn compliance_at(&self, p: Point2<f64>) -> Option<f64> {
        let (_, ks, ws) = self.tables.grid.cell(p)?;
        let mut c = 0.0;
        for (k, w) in ks.iter().zip(ws) {
            c += w * self.tables.compliance[self.tables.row_of(*k)?];
        }
        Some(c)
    }

    /// One update: `(force on the probe or the applied force (N), depth (m))`; the field in
    /// [`SubtractModel::displacements`].
    pub fn update(&mut self, probe: &ProbeState) -> Result<(Vector3<f64>, f64), String> {
        let p = probe.point;
        let (cell, ks, ws, rows) = self.locate(p)?;
        let c: f64 = rows.iter().zip(&ws).map(|(r, w)| w * self.tables.compliance[*r]).sum();
        let (force, depth, load, profile) = match probe.load {
            ProbeLoad::Depth(d) => {
                if !d.is_finite() || d < 0.0 {
                    return Err(format!("depth {d} m is not a finite non-negative number"));
                }
                if d == 0.0 {
                    self.out.iter_mut().for_each(|u| *u = Vector3::zeros());
                    return Ok((Vector3::zeros(), 0.0));
                }
                let (f, near) = self.indent(p, c, d)?;
                (Vector3::new(0.0, 0.0, f), d, f, near)
            }
            ProbeLoad::Force(f) => {
                let (load, depth, near) = self.press(p, c, f)?;
                (f, depth, load, near)
            }
        };
        // Outputs stay finite: the largest tabulated response times the load.
        if !(load.abs() * self.max_response <= 1e300) {
            return Err(format!("load {load:e} N gives displacements beyond the floating-point range"));
        }
        self.set_tabulated(&rows, &ws, load);
        self.last_near = self.add_near_field(p, cell, &ks, &ws, load, &profile);
        Ok((force, depth))
    }

    /// The grid cell of the contact point `p` (m), its four corners, their bilinear weights and
    /// their table rows; an error off the top face, outside the grid, or at a corner not
    /// computed.
    #[inline]
    fn locate(&self, p: Point2<f64>) -> Result<(usize, [usize; 4], [f64; 4], [usize; 4]), String> {
        if !(p.x.is_finite() && p.y.is_finite() && p.x >= 0.0 && p.y >= 0.0 && p.x <= self.size.x && p.y <= self.size.y) {
            return Err(format!("contact point ({}, {}) m off the top face", p.x, p.y));
        }
        let grid = self.tables.grid;
        let Some((cell, ks, ws)) = grid.cell(p) else {
            return Err(format!(
                "contact point ({:.4}, {:.4}) m outside the precomputed grid [{:.4}, {:.4}] x [{:.4}, {:.4}] m (the probe's footprint must lie on the top face)",
                p.x,
                p.y,
                grid.origin[0],
                grid.origin[0] + grid.step[0] * (grid.count[0] - 1) as f64,
                grid.origin[1],
                grid.origin[1] + grid.step[1] * (grid.count[1] - 1) as f64
            ));
        };
        let mut rows = [0usize; 4];
        for (r, k) in rows.iter_mut().zip(ks) {
            *r = self.tables.row_of(k).ok_or_else(|| {
                format!("grid point {k} near ({:.4}, {:.4}) m was not precomputed (built for the load points only)", p.x, p.y)
            })?;
        }
        Ok((cell, ks, ws, rows))
    }

    /// An indentation to depth `d > 0` (m) at `p` with the body's compliance `c` (m/N) there:
    /// the probe force `F` (N) of the contact in series with the body (`delta + c F = d`, the
    /// compliance averaged over the patch where asked) and the near field at the local
    /// approach `delta = d - c F`.
    #[inline]
    fn indent(&self, p: Point2<f64>, c: f64, d: f64) -> Result<(f64, NearField), String> {
        let (a, mut f) = contact_root(self.law, self.e_star, self.radius, c, d)?;
        let mut c = c;
        if self.patch_mean {
            // One fixed-point pass: the compliance under the patch of the first root.
            if let Some(cp) = self.patch_compliance(p, a, false) {
                c = cp;
                f = contact_root(self.law, self.e_star, self.radius, c, d)?.1;
            }
        }
        let local = d - c * f;
        let profile = match self.law {
            ContactLaw::Sneddon => Some(AxisymmetricProfile::sneddon_sphere(self.e_star, self.poisson, self.radius, local)),
            ContactLaw::Hertz => None,
        };
        Ok((f, profile.map(NearField::Profile).unwrap_or(NearField::Hertz(local))))
    }

    /// A normal force `f` (N) at `p` with the body's compliance `c` (m/N) there: the load
    /// `-f_z` (N), the depth (m) of the uniform disc in series with the body, and the disc as
    /// the near field.
    #[inline]
    fn press(&self, p: Point2<f64>, c: f64, f: Vector3<f64>) -> Result<(f64, f64, NearField), String> {
        if !(f.x.is_finite() && f.y.is_finite() && f.z.is_finite()) {
            return Err(format!("force ({}, {}, {}) N is not finite", f.x, f.y, f.z));
        }
        let scale = f.norm();
        if f.x.abs() > 1e-9 * scale || f.y.abs() > 1e-9 * scale {
            return Err(format!(
                "tangential force ({:e}, {:e}) N: the correction is tabulated for the normal load only",
                f.x, f.y
            ));
        }
        let load = -f.z;
        let c = if self.patch_mean { self.patch_compliance(p, self.radius, true).unwrap_or(c) } else { c };
        let profile = AxisymmetricProfile::uniform_disc(self.e_star, self.poisson, self.radius, load);
        Ok((load, profile.depth() + c * load, NearField::Profile(profile)))
    }

    /// The tabulated response times `load` (N), bilinear between the four grid points of
    /// table `rows` with weights `ws`, into the output field (m).
    #[inline]
    fn set_tabulated(&mut self, rows: &[usize; 4], ws: &[f64; 4], load: f64) {
        let nv = self.vertices.len();
        let r = &self.tables.response;
        let w = ws.map(|w| w * load);
        let (h0, h1, h2, h3) = (
            &r[rows[0] * 3 * nv..(rows[0] + 1) * 3 * nv],
            &r[rows[1] * 3 * nv..(rows[1] + 1) * 3 * nv],
            &r[rows[2] * 3 * nv..(rows[2] + 1) * 3 * nv],
            &r[rows[3] * 3 * nv..(rows[3] + 1) * 3 * nv],
        );
        for (v, u) in self.out.iter_mut().enumerate() {
            let i = 3 * v;
            *u = Vector3::new(
                w[0] * h0[i] as f64 + w[1] * h1[i] as f64 + w[2] * h2[i] as f64 + w[3] * h3[i] as f64,
                w[0] * h0[i + 1] as f64 + w[1] * h1[i + 1] as f64 + w[2] * h2[i + 1] as f64 + w[3] * h3[i + 1] as f64,
                w[0] * h0[i + 2] as f64 + w[1] * h1[i + 2] as f64 + w[2] * h2[i + 2] as f64 + w[3] * h3[i + 2] as f64,
            );
        }
    }

    /// The exact near field: at every vertex of `cell`'s candidates within the near radius of
    /// `p`, the tabulated (bilinear, grid corners `ks`, weights `ws`) Boussinesq kernel times
    /// `load` (N) replaced by the exact field, `profile`'s on the top face and Boussinesq's
    /// point load inside. Returns how many vertices it replaced.
    #[inline]
    fn add_near_field(&mut self, p: Point2<f64>, cell: usize, ks: &[usize; 4], ws: &[f64; 4], load: f64, profile: &NearField) -> usize {
        let grid = self.tables.grid;
        let corners = ks.map(|k| grid.point(k));
        let (s, e) = (self.near_start[cell] as usize, self.near_start[cell + 1] as usize);
        let r2 = self.near_radius * self.near_radius;
        let mut near = 0;
        for &v in &self.near_items[s..e] {
            let v = v as usize;
            let q = self.vertices[v];
            let (hx, hy, hz) = (q.x - p.x, q.y - p.y, (self.top - q.z).max(0.0));
            if hx * hx + hy * hy + hz * hz > r2 {
                continue;
            }
            near += 1;
            let mut tabulated = Vector3::zeros();
            for (x, wk) in corners.iter().zip(ws) {
                tabulated += floored_kernel(self.young, self.poisson, self.top, self.floor, *x, &q) * *wk;
            }
            let exact = if self.on_top[v] {
                let rho = hx.hypot(hy);
                let (wz, ur) = match *profile {
                    NearField::Profile(ref pr) => pr.eval(rho),
                    NearField::Hertz(delta) => (
                        contact::hertz_deflection(self.radius, delta, rho),
                        contact::hertz_radial_displacement(self.poisson, self.radius, delta, rho),
                    ),
                };
                let (cx, cy) = if rho > 0.0 { (hx / rho, hy / rho) } else { (0.0, 0.0) };
                Vector3::new(ur * cx, ur * cy, -wz)
            } else {
                crate::correction::boussinesq_global_displacement(self.young, self.poisson, self.top, p, &q) * load
            };
            self.out[v] += exact - tabulated * load;
        }
        near
    }
}

/// The near field of one update.
#[derive(Debug, Clone, Copy)]
enum NearField {
    /// Sneddon's sphere or the uniform disc.
    Profile(AxisymmetricProfile),
    /// Hertz's sphere at this local approach (m).
    Hertz(f64),
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without a body compliance the root is Sneddon's (Hertz's) own contact radius and force;
    /// bound 1e-12 relative.
    #[test]
    fn contact_root_reduces_to_the_half_space() {
        let (e_star, r) = (3.0e6 / (1.0 - 0.47f64.powi(2)), 0.005);
        let mut worst: f64 = 0.0;
        for d in [1e-6, 2.5e-4, 1e-3, 3e-3] {
            let (a, f) = contact_root(ContactLaw::Sneddon, e_star, r, 0.0, d).unwrap();
            let a0 = contact::sneddon_sphere_contact_radius(r, d);
            let f0 = contact::sneddon_sphere_force(e_star, r, d);
            worst = worst.max(((a - a0) / a0).abs()).max(((f - f0) / f0).abs());
            let (ah, fh) = contact_root(ContactLaw::Hertz, e_star, r, 0.0, d).unwrap();
            worst = worst.max(((ah - contact::hertz_contact_radius(r, d)) / ah).abs()).max(((fh - contact::hertz_force(e_star, r, d)) / fh).abs());
        }
        println!("contact root with c = 0 against the closed forms: worst relative error {worst:.1e} (bound 1e-12)");
        assert!(worst < 1e-12);
        // With a compliance the split holds: delta(a) + c F = d.
        let c = 2.0e-5;
        let (a, f) = contact_root(ContactLaw::Sneddon, e_star, r, c, 1e-3).unwrap();
        let delta = a * (a / r).atanh();
        let res = (delta + c * f - 1e-3).abs() / 1e-3;
        println!("contact root with c = {c:e} m/N: residual {res:.1e} (bound 1e-12)");
        assert!(res < 1e-12);
    }
}
