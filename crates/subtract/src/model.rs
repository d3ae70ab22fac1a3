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
use skelbench_baselines::counted;
use skelbench_method::work::TRANSCENDENTAL as T;
use skelbench_method::{tally, ProbeLoad, ProbeState, Work};
use skelbench_scene::{RenderMesh, Scene};

use crate::tables::{floored_kernel_counted, kernel_floor, Tables};

/// The contact law of the near field under `indent`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ContactLaw {
    /// Sneddon's rigid sphere (the reference's exact sphere profile).
    Sneddon,
    /// Hertz's paraboloid.
    Hertz,
}

/// `(1 + x^2) atanh(x) - x`, by its series `sum_{n >= 1} 4n x^{2n+1} / (4n^2 - 1)` below 0.1.
fn sneddon_shape(x: f64, acc: &mut Work) -> f64 {
    if x >= 0.1 {
        both(acc, Work::new(T + 4, 0, 0));
        return (1.0 + x * x) * x.atanh() - x;
    }
    // The powers' start and twelve terms of eight flops.
    both(acc, Work::new(2 + 12 * 8, 0, 0));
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

/// Adds `w` to the accounting `acc` and to the instrumented count: the scalar root's and the
/// near field's steps, accounted as they run (their iteration and vertex counts are the
/// update's own).
#[inline]
fn both(acc: &mut Work, w: Work) {
    *acc += w;
    tally!(w.flops, w.bytes_read, w.bytes_written);
}

/// The contact radius `a` (m) with `delta(a) + c F(a) = d` under `law`, and `F(a)` (N).
pub fn contact_root(law: ContactLaw, e_star: f64, r: f64, c: f64, d: f64) -> Result<(f64, f64), String> {
    let mut w = Work::ZERO;
    contact_root_counted(law, e_star, r, c, d, &mut w)
}

/// [`contact_root`] with its counted work added to `acc`: per evaluation of `g` (`T + 28`
/// flops and the force shape for Sneddon's law, 19 for Hertz's), per bracket step 2 flops,
/// per Newton step 2 (and 2 more for a bisection, 2 or 4 for the convergence tests), the
/// bracket's start `T + 3`, the force at the root (3 and the shape, or 6) and the radius (1).
pub fn contact_root_counted(law: ContactLaw, e_star: f64, r: f64, c: f64, d: f64, acc: &mut Work) -> Result<(f64, f64), String> {
    if !(d > 0.0) {
        return Ok((0.0, 0.0));
    }
    let acc = std::cell::RefCell::new(acc);
    // g(x) = delta(x R) + c F(x R) - d on x = a / R in (0, 1).
    let g = |x: f64| -> (f64, f64) {
        let mut acc = acc.borrow_mut();
        match law {
            ContactLaw::Sneddon => {
                both(&mut acc, Work::new(T + 28, 0, 0));
                let at = x.atanh();
                let delta = r * x * at;
                let f = e_star * r * r * sneddon_shape(x, &mut acc);
                let ddelta = r * (at + x / ((1.0 - x) * (1.0 + x)));
                let df = e_star * r * r * (2.0 * x * at + 2.0 * x * x / ((1.0 - x) * (1.0 + x)));
                (delta + c * f - d, ddelta + c * df)
            }
            ContactLaw::Hertz => {
                both(&mut acc, Work::new(19, 0, 0));
                let delta = r * x * x;
                let f = 4.0 / 3.0 * e_star * r * r * x * x * x;
                (delta + c * f - d, 2.0 * r * x + c * 4.0 * e_star * r * r * x * x)
            }
        }
    };
    let step = |flops: u64| both(&mut acc.borrow_mut(), Work::new(flops, 0, 0));
    let force = |x: f64| match law {
        ContactLaw::Sneddon => {
            step(3);
            e_star * r * r * sneddon_shape(x, &mut acc.borrow_mut())
        }
        ContactLaw::Hertz => {
            step(6);
            4.0 / 3.0 * e_star * r * r * x * x * x
        }
    };
    step(T + 1);
    // Bracket: g(0) = -d < 0; find hi with g(hi) > 0.
    let (mut lo, mut hi) = (0.0f64, (d / r).sqrt().min(0.5));
    let mut tries = 0;
    while g(hi).0 <= 0.0 {
        step(2);
        lo = hi;
        hi = 0.5 * (hi + 1.0);
        tries += 1;
        if tries > 60 || hi >= 1.0 - 1e-15 {
            return Err(format!("no contact radius below the probe radius carries the depth {d:e} m (body compliance {c:e} m/N)"));
        }
    }
    step(2);
    let mut x = 0.5 * (lo + hi);
    for _ in 0..100 {
        let (gx, dg) = g(x);
        if gx > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        step(2);
        let mut next = x - gx / dg;
        if !(next > lo && next < hi) || !dg.is_finite() || dg <= 0.0 {
            step(2);
            next = 0.5 * (lo + hi);
        }
        step(2);
        let close = (next - x).abs() <= 1e-15 * x;
        if !close {
            step(2);
        }
        if close || hi - lo <= 1e-15 * hi {
            x = next;
            break;
        }
        x = next;
    }
    if !(x > 0.0 && x < 1.0) {
        return Err(format!("contact root out of range (a/R = {x})"));
    }
    step(1);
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
    /// Counted work of the last update ([`SubtractModel::work`]).
    last_work: Work,
    /// The sizes the last update's near field touched.
    pub last_counts: NearCounts,
}

/// The sizes the near field of an update touched, for its counted work.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NearCounts {
    /// Candidate vertices of the contact point's cell.
    pub candidates: u64,
    /// Of which within the near radius (the exact field and the tabulated kernel replaced).
    pub near: u64,
    /// Of which on the top face (the surface profile).
    pub top: u64,
    /// Of which at a positive horizontal distance on the top face (a radial direction).
    pub radial: u64,
    /// Kernel evaluations inside the kernel's distance floor (a second point computed).
    pub floored: u64,
    /// The top face's profile is Hertz's (else an axisymmetric profile).
    pub hertz: bool,
}

impl NearCounts {
    /// The counted work of the near field: the cell's corners (16 flops, its range of 8 bytes
    /// read); per candidate its index and position read (28 bytes) and the distance test (8
    /// flops); per near vertex four floored kernels (`FLOORED` flops each, `FLOOR_EXTRA` more
    /// inside the floor) and their weighted sum (24 flops), its flag read (1 byte), its
    /// displacement updated (9 flops, 24 read and written); per top vertex the distance
    /// (`T + 3`) and the profile (`PROFILE_EVAL`, or Hertz's two closed forms) and 2
    /// products, 2 divisions for a radial direction; per vertex off the top face the point load
    /// (`BOUSSINESQ` and 3 products).
    pub fn work(&self) -> Work {
        let profile = if self.hertz { counted::HERTZ_DEFLECTION + counted::HERTZ_RADIAL } else { counted::PROFILE_EVAL };
        let interior = self.near - self.top;
        Work::new(16, 8, 0)
            + Work::new(8, 28, 0).times(self.candidates)
            + Work::new(4 * FLOORED + 24 + 9, 1 + 24, 24).times(self.near)
            + Work::new(FLOOR_EXTRA, 0, 0).times(self.floored)
            + Work::new(T + 3 + profile + 2, 0, 0).times(self.top)
            + Work::new(2, 0, 0).times(self.radial)
            + Work::new(counted::BOUSSINESQ + 3, 0, 0).times(interior)
    }
}

/// Flops of [`floored_kernel`] at a point beyond the floor: the offset (3), its norm
/// (`T + 5`) and the point load (`BOUSSINESQ`, its offset 3 flops more).
pub const FLOORED: u64 = 3 + T + 5 + counted::BOUSSINESQ + 3;
/// Flops more inside the floor: the offset scaled to the floor (4) and the moved point (3).
pub const FLOOR_EXTRA: u64 = 7;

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
            last_work: Work::ZERO,
            last_counts: NearCounts::default(),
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
    /// `patch_compliance` with its work added to `acc`: the seven patch points (their offsets
    /// and clamps, 2 flops each, and the weighted sum, 2 each) and their compliances
    /// ([`SubtractModel::compliance_at`]: `CELL_FLOPS + 8` flops, 48 bytes).
    fn patch_compliance_counted(&self, p: Point2<f64>, a: f64, uniform: bool, acc: &mut Work) -> Option<f64> {
        // The patch points themselves: a square root and seven points (two trigonometric
        // calls and two products each).
        *acc += Work::new(T + 3 + 6 * (2 * T + 3), 0, 0);
        let c = self.patch_compliance(p, a, uniform);
        *acc += Work::new(7 * (4 + CELL_FLOPS + 8), 7 * 48, 0);
        c
    }

    fn patch_compliance(&self, p: Point2<f64>, a: f64, uniform: bool) -> Option<f64> {
        let g = self.tables.grid;
        let (lo, hi) = (
            [g.origin[0], g.origin[1]],
            [g.origin[0] + g.step[0] * (g.count[0] - 1) as f64, g.origin[1] + g.step[1] * (g.count[1] - 1) as f64],
        );
        let mut c = 0.0;
        tally!(T + 3 + 6 * (2 * T + 3), 0, 0);
        for (s, w) in patch_points(a, uniform) {
            tally!(4, 0, 0);
            let q = Point2::new((p.x + s[0]).clamp(lo[0], hi[0]), (p.y + s[1]).clamp(lo[1], hi[1]));
            c += w * self.compliance_at(q)?;
        }
        Some(c)
    }

    /// The finite body's compliance (m/N) at `p`, interpolated; `None` outside the tables.
    pub fn compliance_at(&self, p: Point2<f64>) -> Option<f64> {
        let (_, ks, ws) = self.tables.grid.cell(p)?;
        tally!(CELL_FLOPS, 0, 0);
        let mut c = 0.0;
        for (k, w) in ks.iter().zip(ws) {
            tally!(2, 4 + 8, 0);
            c += w * self.tables.compliance[self.tables.row_of(*k)?];
        }
        Some(c)
    }

    /// The counted work of the build, an estimate from the tables' statistics (the tables may
    /// come from the cache, without the factor's structure): the P2 system's factorisation as
    /// `nnz_L^2 / n` flops (the lower bound of `sum_j c_j^2` given only the factor's entries
    /// `nnz_L` on `n` unknowns; reads and writes as [`counted::sparse_cholesky`]), one sparse
    /// solve per tabulated point ([`counted::sparse_solve`]), and per point and render vertex
    /// the tabulation (a floored kernel, `FLOORED` flops, and the P2 interpolation of three
    /// components, 60 flops; 10 nodes' indices, weights and values read, 12 bytes written);
    /// the assembly, the boundary data and the near lists are not counted.
    pub fn build_work(&self) -> Work {
        let st = &self.tables.stats;
        let (n, nnz) = (st.system.unknowns.max(1) as u64, st.system.factor_entries as u64);
        let factor = Work::new(nnz * nnz / n + n * T, 8 * nnz * nnz / n, 8 * nnz);
        let points = st.solved as u64;
        let nv = self.vertices.len() as u64;
        factor + counted::sparse_solve(nnz, n).times(points) + Work::new(FLOORED + 60, 10 * (8 + 8 + 3 * 8), 12).times(points * nv)
    }

    /// The counted work of the last update (`skelbench_method::work`): the cell and its four
    /// rows (`CELL_FLOPS`, 16 bytes), the compliance (8 flops, 32 bytes), the load (the scalar
    /// root of `d = delta + c F` as run, [`contact_root_counted`], with Sneddon's profile
    /// `PROFILE_SNEDDON`, or the disc's `PROFILE_DISC`), the tabulated response
    /// (`4 + 21 nv` flops, `48 nv` bytes read (twelve `f32`), `24 nv` written) and the near
    /// field ([`NearCounts::work`]).
    pub fn work(&self) -> Work {
        self.last_work
    }

    /// One update: `(force on the probe or the applied force (N), depth (m))`; the field in
    /// [`SubtractModel::displacements`].
    pub fn update(&mut self, probe: &ProbeState) -> Result<(Vector3<f64>, f64), String> {
        self.last_work = Work::ZERO;
        self.last_counts = NearCounts::default();
        let p = probe.point;
        let (cell, ks, ws, rows) = self.locate(p)?;
        both(&mut self.last_work, Work::new(CELL_FLOPS, 16, 0));
        let c: f64 = rows
            .iter()
            .zip(&ws)
            .map(|(r, w)| {
                tally!(2, 8, 0);
                w * self.tables.compliance[*r]
            })
            .sum();
        self.last_work += Work::new(8, 32, 0);
        let (force, depth, load, profile) = match probe.load {
            ProbeLoad::Depth(d) => {
                if !d.is_finite() || d < 0.0 {
                    return Err(format!("depth {d} m is not a finite non-negative number"));
                }
                if d == 0.0 {
                    self.out.iter_mut().for_each(|u| *u = Vector3::zeros());
                    both(&mut self.last_work, Work::new(0, 0, 24 * self.out.len() as u64));
                    return Ok((Vector3::zeros(), 0.0));
                }
                let mut acc = Work::ZERO;
                let r = self.indent(p, c, d, &mut acc);
                self.last_work += acc;
                let (f, near) = r?;
                (Vector3::new(0.0, 0.0, f), d, f, near)
            }
            ProbeLoad::Force(f) => {
                let mut acc = Work::ZERO;
                let r = self.press(p, c, f, &mut acc);
                self.last_work += acc;
                let (load, depth, near) = r?;
                (f, depth, load, near)
            }
        };
        // Outputs stay finite: the largest tabulated response times the load.
        both(&mut self.last_work, Work::new(1, 0, 0));
        if !(load.abs() * self.max_response <= 1e300) {
            return Err(format!("load {load:e} N gives displacements beyond the floating-point range"));
        }
        self.set_tabulated(&rows, &ws, load);
        let nv = self.vertices.len() as u64;
        self.last_work += Work::new(4 + 21 * nv, 48 * nv, 24 * nv);
        self.last_near = self.add_near_field(p, cell, &ks, &ws, load, &profile);
        self.last_work += self.last_counts.work();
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
    fn indent(&self, p: Point2<f64>, c: f64, d: f64, acc: &mut Work) -> Result<(f64, NearField), String> {
        let (a, mut f) = contact_root_counted(self.law, self.e_star, self.radius, c, d, acc)?;
        let mut c = c;
        if self.patch_mean {
            // One fixed-point pass: the compliance under the patch of the first root.
            if let Some(cp) = self.patch_compliance_counted(p, a, false, acc) {
                c = cp;
                f = contact_root_counted(self.law, self.e_star, self.radius, c, d, acc)?.1;
            }
        }
        both(acc, Work::new(2 + if self.law == ContactLaw::Sneddon { counted::PROFILE_SNEDDON } else { 0 }, 0, 0));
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
    fn press(&self, p: Point2<f64>, c: f64, f: Vector3<f64>, acc: &mut Work) -> Result<(f64, f64, NearField), String> {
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
        // The force's norm, the tangential test, the disc's profile and the depth.
        both(acc, Work::new(5 + T + 4 + counted::PROFILE_DISC + 2, 0, 0));
        let c = if self.patch_mean { self.patch_compliance_counted(p, self.radius, true, acc).unwrap_or(c) } else { c };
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
        tally!(4, 0, 0);
        for (v, u) in self.out.iter_mut().enumerate() {
            tally!(21, 48, 24);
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
        let mut counts = NearCounts { candidates: (e - s) as u64, hertz: matches!(profile, NearField::Hertz(_)), ..NearCounts::default() };
        // The corners (four points of 4 flops), the cell's range, the radius squared.
        tally!(16, 8, 0);
        for &v in &self.near_items[s..e] {
            tally!(8, 4 + 24, 0);
            let v = v as usize;
            let q = self.vertices[v];
            let (hx, hy, hz) = (q.x - p.x, q.y - p.y, (self.top - q.z).max(0.0));
            if hx * hx + hy * hy + hz * hz > r2 {
                continue;
            }
            near += 1;
            counts.near += 1;
            tally!(24 + 9, 1 + 24, 24);
            let mut tabulated = Vector3::zeros();
            for (x, wk) in corners.iter().zip(ws) {
                tally!(FLOORED, 0, 0);
                let (u, floored) = floored_kernel_counted(self.young, self.poisson, self.top, self.floor, *x, &q);
                if floored {
                    counts.floored += 1;
                    tally!(FLOOR_EXTRA, 0, 0);
                }
                tabulated += u * *wk;
            }
            let exact = if self.on_top[v] {
                counts.top += 1;
                let _profile_flops = if counts.hertz { counted::HERTZ_DEFLECTION + counted::HERTZ_RADIAL } else { counted::PROFILE_EVAL };
                tally!(T + 3 + _profile_flops + 2, 0, 0);
                let rho = hx.hypot(hy);
                if rho > 0.0 {
                    counts.radial += 1;
                    tally!(2, 0, 0);
                }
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
                tally!(counted::BOUSSINESQ + 3, 0, 0);
                crate::correction::boussinesq_global_displacement(self.young, self.poisson, self.top, p, &q) * load
            };
            self.out[v] += exact - tabulated * load;
        }
        self.last_counts = counts;
        near
    }
}

/// The near field of one update.
/// Flops of a grid cell's location and bilinear weights ([`crate::tables::ContactGrid::cell`]).
pub const CELL_FLOPS: u64 = 12;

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
    use crate::tables::{ContactGrid, TableStats};
    use skelbench_method::work::tally;

    /// The closed-form counted work of every update equals the instrumented count over exactly
    /// that update, on synthetic tables of `box` (a 10 mm grid, arbitrary responses: the count
    /// does not depend on their values): both contact laws and the patch mean, depth and force
    /// loads, a repeated point and contact moves, a vertex within the kernel's floor.
    #[test]
    fn counted_work_matches_the_instrumented_count() {
        let meshes = std::env::var_os("SKELBENCH_MESHES")
            .map(std::path::PathBuf::from)
            .unwrap_or_else(|| std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes"));
        let path = meshes.join("scenes/box.toml");
        let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
        let files = skelbench_scene::SceneFiles::new(&path, &scene.name);
        let mesh = RenderMesh::read_for(&scene, &files).unwrap_or_else(|e| panic!("{e}"));
        let grid = ContactGrid::over_top_face(&scene, 0.01);
        let nv = mesh.vertices.len();
        let tables = Tables {
            grid,
            row: (0..grid.len() as u32).collect(),
            response: (0..grid.len() * 3 * nv).map(|i| 1e-6 * ((i % 7) as f32 - 3.0)).collect(),
            compliance: (0..grid.len()).map(|k| 1e-5 * (1.0 + 0.01 * k as f64)).collect(),
            vertices: nv,
            stats: TableStats::default(),
        };
        let (x, y) = (0.5 * scene.solid.size.x, 0.5 * scene.solid.size.y);
        let at = |dx: f64, dy: f64, load| ProbeState { point: Point2::new(x + dx, y + dy), load };
        let probes = [
            at(0.0, 0.0, ProbeLoad::Depth(1e-3)),
            at(0.0, 0.0, ProbeLoad::Depth(1e-3)),
            at(0.0, 0.0, ProbeLoad::Depth(2.5e-4)),
            at(0.0033, -0.0021, ProbeLoad::Depth(1e-3)),
            at(0.0033, -0.0021, ProbeLoad::Force(Vector3::new(0.0, 0.0, -0.5))),
            at(0.0, 0.0, ProbeLoad::Depth(0.0)),
        ];
        let mut floored = 0;
        for (law, patch) in [(ContactLaw::Sneddon, false), (ContactLaw::Hertz, false), (ContactLaw::Sneddon, true)] {
            let mut m = SubtractModel::new(&scene, &mesh, tables.clone(), 0.012, law);
            m.patch_mean = patch;
            for probe in &probes {
                let _ = tally::take();
                m.update(probe).unwrap();
                let counted = tally::take();
                let work = m.work();
                println!("subtract {law:?} patch {patch} {:?} at {:?}: near {:?}, work {work:?}, instrumented {counted:?}", probe.load, probe.point, m.last_counts);
                assert_eq!(work, counted);
                assert!(work.bytes_written >= 24 * nv as u64);
                floored += m.last_counts.floored;
            }
        }
        assert!(floored > 0, "some vertex lies within the kernel's floor of a grid corner");
    }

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
