//! `Interpolation`: the sparse weights that carry key-point displacements to every render
//! vertex (paper section 2.3: "each vertex's displacement is a distance-function linear
//! interpolation of its region's key points"; METHOD.md reads it as normalised inverse-distance
//! weights, Shepard 1968), stored row by row (CSR) so that one field is one sparse weighted sum
//! `u_v = sum_k w_vk u_k` (m).
//!
//! Files: this one builds the weights (groups of rows sharing a key set, the contact key's
//! blend) and applies them; `weights.rs` holds the weight functions (inverse distance,
//! polyharmonic spline); `packed.rs` the update's `f32` layout of the weights and its sums
//! (portable, and the AVX2/FMA kernel).

mod packed;
mod weights;

use std::collections::HashMap;

use nalgebra::{Point3, Vector3};
use skelbench_method::work::{Work, TRANSCENDENTAL};

use crate::options::Weights;

use packed::*;
use weights::*;

/// Dimensionless: a vertex closer than `COINCIDENT * scale` to a key point takes that key
/// point's value exactly (`scale` the mesh's bounding-box diagonal, m).
pub const COINCIDENT: f64 = 1e-12;

/// One group of rows that share a key set.
#[derive(Debug, Clone, PartialEq)]
struct Group {
    /// The anchor keys (indices into the key positions), ascending.
    keys: Vec<usize>,
    /// Whether the contact key may join this group.
    dynamic: bool,
    /// The rows (vertices) of the group.
    rows: Vec<usize>,
}

/// A row that holds the contact key, with inverse-distance weights: its weights are its
/// static (contact-free) weights times `a` plus the contact's weight `b`, so that
/// `u_v = a sum_k w_vk^static u_k + b u_A` (`a = S / (S + d_A^-p)`, `b = d_A^-p / (S + d_A^-p)`,
/// `S = sum_k d_k^-p`; dimensionless). The packed weights never change with the contact.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Blend {
    row: u32,
    /// Its index in `contact_rows`.
    index: u32,
    a: f64,
    b: f64,
}

/// The interpolation weights of one render mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Interpolation {
    weights: Weights,
    /// CSR row offsets (one row per vertex).
    pub offsets: Vec<u32>,
    /// Key index of every entry (`contact_key` for the contact point).
    pub keys: Vec<u32>,
    /// Weight of every entry (dimensionless, `f64`; the sums read an `f32` copy).
    pub values: Vec<f64>,
    /// The key index of the contact point (= number of anchors).
    pub contact_key: usize,
    groups: Vec<Group>,
    rows: usize,
    scale: f64,
    /// For inverse-distance rows that may hold the contact: the unnormalised static weights
    /// `d_k^-p` of contact row `i` from `raw_start[i]` (one per static key), and whether a
    /// vertex is itself a key point.
    raw: Vec<f64>,
    /// Per contact row: first entry in `values`, number of static keys, first entry in `raw`.
    raw_start: Vec<[u32; 3]>,
    exact: Vec<bool>,
    /// The rows that may hold the contact (ascending), and for each `1 / S` (inverse-distance
    /// weights; 1/m^-p).
    contact_rows: Vec<u32>,
    inv_sum: Vec<f64>,
    /// The positions of the contact rows' vertices (m).
    contact_positions: Vec<[f64; 3]>,
    /// The rows that hold the contact for the current contact point (inverse-distance weights).
    blend: Vec<Blend>,
    spare_blend: Vec<Blend>,
    /// The sums' compact copy of `values` (see [`Interpolation::apply`]).
    packed: Packed,
    /// The counted work of the last [`Interpolation::set_contact`].
    last_contact_work: Work,
}

impl Interpolation {
    /// The weight structure of `vertices` (m) whose vertex `v` interpolates the anchor keys
    /// `vertex_keys[v]` (indices into `anchors`, m), and also the contact key where
    /// `may_touch[v]`. Every row is filled here without the contact (the contact key's weight
    /// 0); [`Interpolation::set_contact`] brings the contact into the rows that hold it. A
    /// vertex with no keys keeps an empty row (zero displacement: vertices on clamped faces).
    pub fn new(
        vertices: &[Point3<f64>],
        anchors: &[Point3<f64>],
        vertex_keys: &[Vec<usize>],
        may_touch: &[bool],
        weights: Weights,
        scale: f64,
    ) -> Interpolation {
        let mut index: HashMap<(Vec<usize>, bool), usize> = HashMap::new();
        let mut groups: Vec<Group> = Vec::new();
        let mut row_group = Vec::with_capacity(vertices.len());
        for (v, keys) in vertex_keys.iter().enumerate() {
            let dynamic = may_touch[v] && !keys.is_empty();
            let g = *index.entry((keys.clone(), dynamic)).or_insert_with(|| {
                groups.push(Group { keys: keys.clone(), dynamic, rows: Vec::new() });
                groups.len() - 1
            });
            groups[g].rows.push(v);
            row_group.push(g);
        }
        let mut offsets = Vec::with_capacity(vertices.len() + 1);
        offsets.push(0u32);
        let mut keys = Vec::new();
        for &g in &row_group {
            let grp = &groups[g];
            keys.extend(grp.keys.iter().map(|&k| k as u32));
            if grp.dynamic {
                keys.push(anchors.len() as u32);
            }
            offsets.push(keys.len() as u32);
        }
        let values = vec![0.0; keys.len()];
        let mut raw = vec![0.0; keys.len()];
        let exact = vec![false; vertices.len()];
        let contact_rows: Vec<u32> = (0..vertices.len()).filter(|&v| groups[row_group[v]].dynamic).map(|v| v as u32).collect();
        let mut me = Interpolation {
            weights,
            offsets,
            keys,
            values,
            contact_key: anchors.len(),
            groups,
            rows: vertices.len(),
            scale,
            raw: Vec::new(),
            raw_start: Vec::new(),
            exact,
            inv_sum: vec![0.0; contact_rows.len()],
            contact_positions: contact_rows.iter().map(|&v| vertices[v as usize].coords.into()).collect(),
            contact_rows,
            blend: Vec::new(),
            spare_blend: Vec::new(),
            packed: Packed::default(),
            last_contact_work: Work::ZERO,
        };
        for g in 0..me.groups.len() {
            if !me.groups[g].dynamic {
                me.fill_group(g, vertices, anchors, None);
            } else if let Weights::InverseDistance { power } = weights {
                // Static part of the rows that may hold the contact: d_k^-p, or exactness.
                let tol = COINCIDENT * scale;
                for &v in &me.groups[g].rows {
                    let start = me.offsets[v] as usize;
                    let keys = &me.groups[g].keys;
                    let x = vertices[v];
                    match keys.iter().position(|&k| {
                        skelbench_method::tally!(8 + TRANSCENDENTAL, 24, 0);
                        (anchors[k] - x).norm() <= tol
                    }) {
                        Some(i) => {
                            me.exact[v] = true;
                            raw[start + i] = 1.0;
                        }
                        None => {
                            for (i, &k) in keys.iter().enumerate() {
                                skelbench_method::tally!(8 + power_flops(power) + 1, 24, 8);
                                raw[start + i] = inverse_power((anchors[k] - x).norm_squared(), power);
                            }
                        }
                    }
                }
            } else {
                me.fill_group(g, vertices, anchors, None);
            }
        }
        if let Weights::InverseDistance { .. } = weights {
            for i in 0..me.contact_rows.len() {
                let v = me.contact_rows[i] as usize;
                let (start, n) = (me.offsets[v] as usize, me.offsets[v + 1] as usize - me.offsets[v] as usize - 1);
                me.raw_start.push([start as u32, n as u32, me.raw.len() as u32]);
                me.raw.extend_from_slice(&raw[start..start + n]);
                me.inv_sum[i] = 1.0 / raw[start..start + n].iter().sum::<f64>();
                skelbench_method::tally!(n + 1, 16 * n, 8 * n + 8);
                me.reset_row(i);
            }
        }
        me.layout();
        me
    }

    /// The counted work of building the weights (an estimate: every row counted as if its vertex
    /// were no key point, which stops the key scan early and skips the weights): per row of
    /// `k` keys the coincidence scan (`8 + TRANSCENDENTAL` flops and 24 bytes read per key);
    /// for inverse-distance weights per key its distance, `d^-p` and the sum (`9 + P` flops, `P`
    /// = [`TRANSCENDENTAL`] for a power other than 2), the normalisation (1 flop), 32 bytes
    /// read and 16 written; the copy into the CSR row (8 bytes read and written per static key,
    /// 8 more written for the contact's slot); for the rows that may hold the contact, their
    /// static `d^-p` instead (`9 + P` flops, 24 read, 8 written per key), `1/S` (`n + 1`
    /// flops, `16 n` read, `8 n + 8` written) and the static row (`n` flops, `8 n` read, `8 n + 8` written).
    /// Polyharmonic solves are not counted.
    pub fn build_work(&self) -> Work {
        let p = match self.weights {
            Weights::InverseDistance { power } => Some(power_flops(power) as u64),
            Weights::Polyharmonic => None,
        };
        let scan = Work::new(8 + TRANSCENDENTAL, 24, 0);
        let mut w = Work::ZERO;
        for g in &self.groups {
            let k = g.keys.len() as u64;
            let n = g.rows.len() as u64;
            let ks = g.keys.len() as u64;
            if g.dynamic && p.is_some() {
                let pf = p.unwrap();
                w += (scan.times(ks) + Work::new(9 + pf, 24, 8).times(ks) + Work::new(ks + 1, 16 * ks, 8 * ks + 8) + Work::new(ks, 8 * ks, 8 * (ks + 1))).times(n);
                continue;
            }
            let mut row = scan.times(k) + Work::new(0, 8 * ks, 8 * ks + if g.dynamic { 8 } else { 0 });
            if let Some(pf) = p {
                row += Work::new(k * (10 + pf + 1), 32 * k, 16 * k);
            }
            w += row.times(n);
        }
        w
    }

    /// The counted work of rewriting contact row `i` ([`Interpolation::scale_row`]; `blended`:
    /// with its scale `a / S` computed, one flop and `1/S` read).
    fn row_work(&self, i: usize, blended: bool) -> Work {
        let n = u64::from(self.raw_start[i][1]);
        Work::new(n, 8 * n, 8 * (n + 1)) + if blended { Work::new(1, 8, 0) } else { Work::ZERO }
    }

    /// The static (contact-free) inverse-distance weights of contact row `i` (index into
    /// `contact_rows`) into `values`: `d_k^-p / S`, the contact's weight 0.
    #[inline]
    fn reset_row(&mut self, i: usize) {
        self.scale_row(i, self.inv_sum[i], 0.0);
    }

    /// Contact row `i`'s weights into `values`: `d_k^-p * scale` for its static keys, `contact`
    /// for the contact key.
    #[inline]
    fn scale_row(&mut self, i: usize, scale: f64, contact: f64) {
        let [start, n, raw] = self.raw_start[i].map(|x| x as usize);
        skelbench_method::tally!(0, 0, 8);
        let values = &mut self.values[start..start + n + 1];
        for (w, r) in values.iter_mut().zip(&self.raw[raw..raw + n]) {
            skelbench_method::tally!(1, 8, 8);
            *w = r * scale;
        }
        values[n] = contact;
    }

    /// Lays out the packed copy (group order, block structure) and fills it.
    fn layout(&mut self) {
        let mut p = Packed::default();
        for grp in &self.groups {
            let k = grp.keys.len() + usize::from(grp.dynamic);
            let blocks = grp.rows.len().div_ceil(BLOCK);
            p.groups.push([p.keys.len() as u32, k as u32, p.rows.len() as u32, grp.rows.len() as u32, p.weights.len() as u32]);
            p.keys.extend(grp.keys.iter().map(|&x| x as u32));
            if grp.dynamic {
                p.keys.push(self.contact_key as u32);
            }
            p.rows.extend(grp.rows.iter().map(|&v| v as u32));
            let ws = p.weights.len();
            p.base.resize(self.rows, 0);
            for (i, &v) in grp.rows.iter().enumerate() {
                p.base[v] = (ws + (i / BLOCK) * BLOCK * k + i % BLOCK) as u32;
            }
            p.weights.resize(p.weights.len() + blocks * BLOCK * k, 0.0);
        }
        self.packed = p;
        for g in 0..self.groups.len() {
            self.pack_group(g);
        }
    }

    /// Copies group `g`'s weights from the CSR rows into the packed `f32` blocks. Each row's
    /// `f32` weights are corrected so that their sum is the nearest to the `f64` row's sum
    /// (one for every non-empty row): the residual of rounding goes to the row's largest weight.
    fn pack_group(&mut self, g: usize) {
        let [_, k, rs, n, _] = self.packed.groups[g];
        let (k, rs, n) = (k as usize, rs as usize, n as usize);
        for i in 0..n {
            let v = self.packed.rows[rs + i] as usize;
            let start = self.offsets[v] as usize;
            debug_assert_eq!(self.offsets[v + 1] as usize - start, k);
            store_row(&mut self.packed.weights, self.packed.base[v] as usize, &self.values[start..start + k]);
        }
    }

    /// Brings the contact point `contact` (m) into the rows that may hold it: with the contact
    /// key for rows whose vertex is in `touched` (by vertex; read only for
    /// [`Interpolation::contact_rows`]), without it (weight 0) elsewhere.
    ///
    /// Inverse-distance weights (Shepard 1968, `w_k = d_k^-p / sum_j d_j^-p`): only the
    /// contact's term is new, so a touched row becomes its static weights times
    /// `a = S / (S + d_A^-p)` plus the contact's weight `b = d_A^-p / (S + d_A^-p)`
    /// (`S = sum_k d_k^-p` over its static keys): one distance and one division per touched
    /// row; the packed weights do not change. Polyharmonic weights: the touched rows are solved
    /// again with the contact among their centres and repacked.
    pub fn set_contact(&mut self, vertices: &[Point3<f64>], anchors: &[Point3<f64>], contact: &Point3<f64>, touched: &[bool]) {
        if let Weights::InverseDistance { power } = self.weights {
            // Only the contact's term d_A^-p is new: the row is its static weights times
            // a = S / (S + d_A^-p) plus the contact's b = d_A^-p / (S + d_A^-p). The packed
            // weights keep the static rows; the sums apply the blend.
            let tol2 = (COINCIDENT * self.scale).powi(2);
            // Rows blended for the previous contact: back to static unless blended again.
            let old = std::mem::take(&mut self.blend);
            let mut blend = std::mem::take(&mut self.spare_blend);
            blend.clear();
            for (i, &row) in self.contact_rows.iter().enumerate() {
                let v = row as usize;
                skelbench_method::tally!(0, 6, 0);
                if touched[v] && !self.exact[v] {
                    blend.push(Blend { row, index: i as u32, a: 1.0, b: 0.0 });
                }
            }
            for bl in blend.iter_mut() {
                let (p, inv_sum) = (&self.contact_positions[bl.index as usize], self.inv_sum[bl.index as usize]);
                let d2 = (contact.x - p[0]).powi(2) + (contact.y - p[1]).powi(2) + (contact.z - p[2]).powi(2);
                // a = S / (S + d^-p) = d^p / (d^p + 1/S), b = (1/S) / (d^p + 1/S).
                let q = distance_power(d2, power);
                skelbench_method::tally!(8 + 4 + power_flops(power), 32, 24);
                let r = 1.0 / (q + inv_sum);
                (bl.a, bl.b) = if d2 <= tol2 { (0.0, 1.0) } else { (q * r, inv_sum * r) };
            }
            let scanned = self.contact_rows.len() as u64;
            let mut work = Work::new(0, 6 * scanned, 0) + Work::new(12 + power_flops(power) as u64, 32, 24).times(blend.len() as u64);
            let mut j = 0;
            for o in &old {
                while j < blend.len() && blend[j].index < o.index {
                    j += 1;
                }
                if j == blend.len() || blend[j].index != o.index {
                    work += self.row_work(o.index as usize, false);
                    self.reset_row(o.index as usize);
                }
            }
            self.spare_blend = old;
            for bl in &blend {
                let i = bl.index as usize;
                work += self.row_work(i, true);
                skelbench_method::tally!(1, 8, 0);
                self.scale_row(i, bl.a * self.inv_sum[i], bl.b);
            }
            self.blend = blend;
            self.last_contact_work = work;
            return;
        }
        self.last_contact_work = Work::ZERO;
        for g in 0..self.groups.len() {
            if !self.groups[g].dynamic {
                continue;
            }
            // A group's rows share their key set; whether the contact joins can differ by row
            // (the touched regions), so split the rows into the two cases.
            let rows = std::mem::take(&mut self.groups[g].rows);
            let (with, without): (Vec<usize>, Vec<usize>) = rows.iter().partition(|&&v| touched[v]);
            self.fill_rows(g, &with, vertices, anchors, Some(contact));
            self.fill_rows(g, &without, vertices, anchors, None);
            self.groups[g].rows = rows;
        }
        self.pack_dynamic();
    }

    fn pack_dynamic(&mut self) {
        for g in 0..self.groups.len() {
            if self.groups[g].dynamic {
                self.pack_group(g);
            }
        }
    }

    fn fill_group(&mut self, g: usize, vertices: &[Point3<f64>], anchors: &[Point3<f64>], contact: Option<&Point3<f64>>) {
        let rows = std::mem::take(&mut self.groups[g].rows);
        self.fill_rows(g, &rows, vertices, anchors, contact);
        self.groups[g].rows = rows;
    }

    fn fill_rows(&mut self, g: usize, rows: &[usize], vertices: &[Point3<f64>], anchors: &[Point3<f64>], contact: Option<&Point3<f64>>) {
        if rows.is_empty() {
            return;
        }
        let grp = &self.groups[g];
        let mut points: Vec<Point3<f64>> = grp.keys.iter().map(|&k| anchors[k]).collect();
        if let Some(c) = contact {
            points.push(*c);
        }
        let k = points.len();
        let tol = COINCIDENT * self.scale;
        let dynamic = grp.dynamic;
        let mut w = vec![0.0; k];
        let solver = match self.weights {
            Weights::Polyharmonic => Some(Polyharmonic::new(&points)),
            Weights::InverseDistance { .. } => None,
        };
        for &v in rows {
            let x = vertices[v];
            if let Some(i) = points.iter().position(|p| {
                skelbench_method::tally!(8 + TRANSCENDENTAL, 24, 0);
                (p - x).norm() <= tol
            }) {
                w.iter_mut().for_each(|e| *e = 0.0);
                w[i] = 1.0;
            } else {
                if let Weights::InverseDistance { power: _power } = self.weights {
                    // Per key: its distance, d^-p, the sum; then the normalisation.
                    skelbench_method::tally!(k * (8 + power_flops(_power) + 1 + 1 + 1), k * (24 + 8), 2 * 8 * k);
                }
                match (self.weights, &solver) {
                    (Weights::InverseDistance { power }, _) => inverse_distance(&points, &x, power, &mut w),
                    (Weights::Polyharmonic, Some(s)) => s.weights(&points, &x, &mut w),
                    _ => unreachable!(),
                }
            }
            let start = self.offsets[v] as usize;
            let n_static = grp.keys.len();
            skelbench_method::tally!(0, 8 * n_static, 8 * n_static + if dynamic { 8 } else { 0 });
            self.values[start..start + n_static].copy_from_slice(&w[..n_static]);
            if dynamic {
                self.values[start + n_static] = if contact.is_some() { w[n_static] } else { 0.0 };
            }
        }
    }

    /// The row of vertex `v`: (key indices, weights).
    pub fn row(&self, v: usize) -> (&[u32], &[f64]) {
        let (a, b) = (self.offsets[v] as usize, self.offsets[v + 1] as usize);
        (&self.keys[a..b], &self.values[a..b])
    }

    /// The rows that may hold the contact key (ascending vertex indices): the rows of the
    /// regions a probe on the top face can touch.
    pub fn contact_rows(&self) -> &[u32] {
        &self.contact_rows
    }

    /// `out[v] = sum_k w_vk key_values[k]` (m): the sparse weighted sum that makes a field.
    ///
    /// It runs over the packed copy of the weights: per row group its keys once, then its rows
    /// in blocks of 8 with `f32` weights stored key by key. Where the CPU has AVX2 and FMA
    /// (detected at run time) the sum is in `f32` (key displacements rounded to `f32`, 8 rows
    /// per vector, widened to `f64` on output); elsewhere it is in `f64` over the same `f32`
    /// weights. The rows that hold the contact (inverse-distance weights) then blend in the
    /// contact key in `f64`, `u_v = a u_v + b u_A` (see [`Interpolation::set_contact`]).
    ///
    /// Accuracy: zero and one are exact in `f32`, so a vertex at a key point takes its key's
    /// value exactly. Each other weight carries a relative rounding of at most 2^-24 = 6e-8
    /// (each row's `f32` weights are corrected to sum to one within one rounding of its largest
    /// weight), and the `f32` sum of up to 16 terms adds a few 1e-8 more: a constant field is
    /// reproduced to about 2e-7 relative, and the field is linear in `key_values` to the same
    /// order (tests bound both at 1e-6). The `f64` weights behind it (`values`) are exact to
    /// 1e-14.
    ///
    /// Panics if `out` has fewer entries than rows or `key_values` fewer than `contact_key + 1`.
    #[inline]
    pub fn apply(&self, key_values: &[Vector3<f64>], out: &mut [Vector3<f64>]) {
        let rows = self.offsets.len() - 1;
        assert!(out.len() >= rows);
        // Every key is at most `contact_key` by construction.
        assert!(key_values.len() > self.contact_key);
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                // SAFETY: the CPU has the features the function is compiled for (checked
                // above); `out` holds every row (asserted above).
                unsafe { apply_avx2_fma::<false>(&self.packed, key_values, out.as_mut_ptr() as *mut u8) };
                self.apply_blend(key_values, out);
                return;
            }
        }
        apply_packed::<false, _>(&self.packed, key_values, out);
        self.apply_blend(key_values, out);
    }

    /// [`Interpolation::apply`] into a flat `f32` buffer, `out[3 v + c]` the component `c` of
    /// vertex `v` (units of `key_values`: m, or m/N for a unit-load field): the same sum,
    /// rounded once more to `f32` (relative 6e-8) on output.
    ///
    /// Panics if `out` has fewer than `3 * rows` entries or `key_values` fewer than
    /// `contact_key + 1`.
    pub fn apply_f32(&self, key_values: &[Vector3<f64>], out: &mut [f32]) {
        let rows = self.offsets.len() - 1;
        assert!(out.len() >= 3 * rows);
        assert!(key_values.len() > self.contact_key);
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                // SAFETY: as in `apply`; `out` holds 3 floats per row (asserted above).
                unsafe { apply_avx2_fma::<true>(&self.packed, key_values, out.as_mut_ptr() as *mut u8) };
                self.apply_blend(key_values, out);
                return;
            }
        }
        apply_packed::<false, _>(&self.packed, key_values, out);
        self.apply_blend(key_values, out);
    }

    /// The contact's blend `u_v = a u_v + b u_A` of the touched rows (inverse-distance weights).
    #[inline]
    fn apply_blend<S: Sink + ?Sized>(&self, key_values: &[Vector3<f64>], out: &mut S) {
        let ua = key_values[self.contact_key];
        skelbench_method::tally!(0, 24, 0);
        for bl in &self.blend {
            let v = bl.row as usize;
            skelbench_method::tally!(9, std::mem::size_of::<Blend>() + S::BYTES, S::BYTES);
            let u = out.get(v);
            out.put(v, u * bl.a + ua * bl.b);
        }
    }

    /// The counted work of one sum ([`Interpolation::apply`], or [`Interpolation::apply_f32`]
    /// with `f32_out`), closed form in the packed layout's sizes, on the kernel path this CPU
    /// runs. Per group of `k` keys and `n` rows in `B = ceil(n / 8)` blocks of 8:
    /// - AVX2/FMA path: keys `k (4 + 24)` bytes read; weights `8 B k` `f32` read (4 bytes
    ///   each, block padding included), `6` flops per weight (three multiply-adds); a lone last
    ///   block (`B mod 4 = 1`) adds `3 x 8` for its even and odd chains;
    /// - portable path: per block and key `4 + 24` bytes of key read, 8 weights (32 bytes) and
    ///   48 flops;
    /// - both: per row its index read (4) and its sum stored (24, or 12 as `f32`); a group
    ///   without keys only stores zeros; a group of more than 64 keys sums row by row (`k (4 +
    ///   4 + 24)` bytes and `6 k` flops per row);
    ///
    /// and the contact's blend: `u_A` read (24), per blended row the blend record (24 bytes)
    /// and its sum read, 9 flops, its sum stored.
    pub fn apply_work(&self, f32_out: bool) -> Work {
        let out = if f32_out { 12 } else { 24 };
        let fast = fast_path();
        let mut w = Work::ZERO;
        for &[_, k, _, n, _] in &self.packed.groups {
            let (k, n) = (k as u64, n as u64);
            let blocks = n.div_ceil(BLOCK as u64);
            let b = BLOCK as u64;
            w += Work::new(0, 4 * n, out * n);
            if k == 0 {
                continue;
            }
            if fast && k > 64 {
                w += Work::new(6 * k * n, k * 32 * n, 0);
            } else if fast {
                w += Work::new(6 * b * k * blocks + if blocks % 4 == 1 { 3 * b } else { 0 }, 28 * k + 4 * b * k * blocks, 0);
            } else {
                w += Work::new(6 * b * k * blocks, (28 + 4 * b) * k * blocks, 0);
            }
        }
        let blend = self.blend.len() as u64;
        w + Work::new(9 * blend, 24 + blend * (std::mem::size_of::<Blend>() as u64 + out), blend * out)
    }

    /// Bytes one sum ([`Interpolation::apply`]) reads from the weight structure: the packed
    /// copy (group table, keys, row indices, `f32` weights with their block padding) and the
    /// blend of the touched rows.
    pub fn bytes(&self) -> usize {
        let p = &self.packed;
        p.groups.len() * 20 + p.keys.len() * 4 + p.rows.len() * 4 + p.weights.len() * 4 + self.blend.len() * std::mem::size_of::<Blend>()
    }

    /// Bytes held by the weights (memory): the `f64` CSR rows and their static parts, the
    /// packed copy, the contact rows and the blend.
    pub fn memory_bytes(&self) -> usize {
        let p = &self.packed;
        self.offsets.len() * 4
            + self.keys.len() * 4
            + self.values.len() * 8
            + self.raw.len() * 8
            + self.raw_start.len() * 12
            + self.exact.len()
            + self.groups.iter().map(|g| (g.keys.len() + g.rows.len()) * 8 + std::mem::size_of::<Group>()).sum::<usize>()
            + self.contact_rows.len() * (4 + 8 + 24)
            + (self.blend.capacity() + self.spare_blend.capacity()) * std::mem::size_of::<Blend>()
            + self.bytes()
            + p.base.len() * 4
    }

    /// The counted work of the last [`Interpolation::set_contact`] (inverse-distance weights;
    /// polyharmonic rows are solved again and not counted): per row that may hold the contact
    /// 6 bytes read (its index, touched and exact flags); per blended row its distance to the
    /// contact (position and `1/S` read, 32 bytes; 12 flops, plus [`TRANSCENDENTAL`] for a
    /// power other than 2) and its blend record stored (24 bytes); per rewritten row (`n`
    /// static keys; the rows reset to static and the blended ones) `n` raw weights read and
    /// scaled (`n` flops) and `n + 1` weights stored, plus `a/S` for a blended row (1 flop,
    /// 8 bytes read).
    pub fn contact_work(&self) -> Work {
        self.last_contact_work
    }

    /// The number of distinct key sets (row groups).
    pub fn groups(&self) -> usize {
        self.groups.len()
    }
}

/// Flops counted for `d^p` from `d^2` ([`distance_power`]): none for `p = 2`, a square root or
/// a power otherwise.
fn power_flops(power: f64) -> usize {
    if power == 2.0 {
        0
    } else {
        TRANSCENDENTAL as usize
    }
}

/// Whether the sums run the AVX2/FMA kernel on this CPU (their sums are then `f32`, widened
/// to `f64` on output: [`Interpolation::apply`] gives exactly the `f32` values of
/// [`Interpolation::apply_f32`], before the contact's blend).
pub(crate) fn fast_path() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bound: the packed sum, on the run-time-selected path and on the portable `f64` path,
    /// agrees with the `f64` CSR sum to 1e-6 relative (the `f32` weights, see
    /// [`Interpolation::apply`]); groups of 1 to 5 blocks, a partial block, an empty row.
    #[test]
    fn packed_paths_match_the_csr_sum() {
        let anchors: Vec<Point3<f64>> = (0..7).map(|i| Point3::new(i as f64 * 0.013, (i * i) as f64 * 0.002, 0.01 * (i % 3) as f64)).collect();
        let n = 83;
        let vertices: Vec<Point3<f64>> = (0..n).map(|v| Point3::new((v as f64 * 0.37).sin() * 0.05, (v as f64 * 0.11).cos() * 0.04, v as f64 * 1e-4)).collect();
        let vertex_keys: Vec<Vec<usize>> = (0..n).map(|v| if v == 5 { vec![] } else if v < 40 { vec![0, 1, 2, 3, 4, 5, 6] } else { vec![1, 3, 5] }).collect();
        let interp = Interpolation::new(&vertices, &anchors, &vertex_keys, &vec![false; n], Weights::InverseDistance { power: 2.0 }, 0.1);
        let values: Vec<Vector3<f64>> = (0..8).map(|k| Vector3::new(1.0 + k as f64, -0.5 * k as f64, 0.25 + (k * k) as f64)).collect();
        let mut fast = vec![Vector3::repeat(9.0); n];
        let mut portable = vec![Vector3::repeat(9.0); n];
        interp.apply(&values, &mut fast);
        apply_packed::<false, _>(&interp.packed, &values, &mut portable[..]);
        let scale = values.iter().map(|u| u.norm()).fold(0.0, f64::max);
        let mut worst: f64 = 0.0;
        for v in 0..n {
            let (keys, w) = interp.row(v);
            let exact = keys.iter().zip(w).fold(Vector3::zeros(), |s, (&k, &w)| s + values[k as usize] * w);
            worst = worst.max((fast[v] - exact).norm() / scale).max((portable[v] - exact).norm() / scale);
        }
        assert_eq!(fast[5], Vector3::zeros());
        println!("packed vs CSR: {worst:.1e} (bound 1e-6)");
        assert!(worst <= 1e-6, "{worst}");
    }
}
