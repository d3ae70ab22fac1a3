//! `Interpolation`: the sparse weights that carry key-point displacements to every render
//! vertex (paper section 2.3: "each vertex's displacement is a distance-function linear
//! interpolation of its region's key points"), stored row by row (CSR) so that the update is
//! one sparse weighted sum `u_v = sum_k w_vk u_k` (m).

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector, Point3, Vector3};

use crate::options::Weights;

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

/// The interpolation weights of one render mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Interpolation {
    weights: Weights,
    /// CSR row offsets (one row per vertex).
    pub offsets: Vec<u32>,
    /// Key index of every entry (`contact_key` for the contact point).
    pub keys: Vec<u32>,
    /// Weight of every entry (dimensionless).
    pub values: Vec<f64>,
    /// The key index of the contact point (= number of anchors).
    pub contact_key: usize,
    groups: Vec<Group>,
    row_group: Vec<usize>,
    scale: f64,
    /// For inverse-distance rows that may hold the contact: the unnormalised static weights
    /// `d_k^-p` (same layout as `values`), and whether the vertex is itself a key point.
    raw: Vec<f64>,
    exact: Vec<bool>,
}

impl Interpolation {
    /// The weight structure of `vertices` (m) whose vertex `v` interpolates the anchor keys
    /// `vertex_keys[v]` (indices into `anchors`, m), and also the contact key where
    /// `may_touch[v]`. Static rows are computed here; rows that may hold the contact are
    /// computed by [`Interpolation::set_contact`]. A vertex with no keys keeps an empty row
    /// (zero displacement: vertices on clamped faces).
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
        let raw = vec![0.0; keys.len()];
        let exact = vec![false; vertices.len()];
        let mut me = Interpolation { weights, offsets, keys, values, contact_key: anchors.len(), groups, row_group, scale, raw, exact };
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
                    match keys.iter().position(|&k| (anchors[k] - x).norm() <= tol) {
                        Some(i) => {
                            me.exact[v] = true;
                            me.raw[start + i] = 1.0;
                        }
                        None => {
                            for (i, &k) in keys.iter().enumerate() {
                                me.raw[start + i] = inverse_power((anchors[k] - x).norm_squared(), power);
                            }
                        }
                    }
                }
            }
        }
        me
    }

    /// Recomputes the rows that may hold the contact: with the contact key at `contact` (m)
    /// for rows whose vertex is in `touched` (by vertex), without it (weight 0) elsewhere.
    pub fn set_contact(&mut self, vertices: &[Point3<f64>], anchors: &[Point3<f64>], contact: &Point3<f64>, touched: &[bool]) {
        if let Weights::InverseDistance { power } = self.weights {
            // Fast path: only the contact's term d_A^-p is new; normalise with the static terms.
            let tol2 = (COINCIDENT * self.scale).powi(2);
            for g in &self.groups {
                if !g.dynamic {
                    continue;
                }
                let n = g.keys.len();
                for &v in &g.rows {
                    let start = self.offsets[v] as usize;
                    let raw = &self.raw[start..start + n];
                    let values = &mut self.values[start..start + n + 1];
                    if !touched[v] || self.exact[v] {
                        let sum: f64 = raw.iter().sum();
                        for i in 0..n {
                            values[i] = raw[i] / sum;
                        }
                        values[n] = 0.0;
                        continue;
                    }
                    let d2 = (contact - vertices[v]).norm_squared();
                    if d2 <= tol2 {
                        values.iter_mut().for_each(|x| *x = 0.0);
                        values[n] = 1.0;
                        continue;
                    }
                    let sa = inverse_power(d2, power);
                    let sum = raw.iter().sum::<f64>() + sa;
                    for i in 0..n {
                        values[i] = raw[i] / sum;
                    }
                    values[n] = sa / sum;
                }
            }
            return;
        }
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
            if let Some(i) = points.iter().position(|p| (p - x).norm() <= tol) {
                w.iter_mut().for_each(|e| *e = 0.0);
                w[i] = 1.0;
            } else {
                match (self.weights, &solver) {
                    (Weights::InverseDistance { power }, _) => inverse_distance(&points, &x, power, &mut w),
                    (Weights::Polyharmonic, Some(s)) => s.weights(&points, &x, &mut w),
                    _ => unreachable!(),
                }
            }
            let start = self.offsets[v] as usize;
            let n_static = grp.keys.len();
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

    /// `out[v] = sum_k w_vk key_values[k]` (m): the one sparse weighted sum of the update.
    ///
    /// Panics if `out` has fewer entries than rows or a key is out of `key_values`.
    #[inline]
    pub fn apply(&self, key_values: &[Vector3<f64>], out: &mut [Vector3<f64>]) {
        let rows = self.offsets.len() - 1;
        assert!(out.len() >= rows);
        // Every key is at most `contact_key` by construction.
        assert!(key_values.len() > self.contact_key);
        let (keys, values) = (&self.keys[..], &self.values[..]);
        let mut a = 0usize;
        for v in 0..rows {
            let b = self.offsets[v + 1] as usize;
            let (mut x, mut y, mut z) = (0.0, 0.0, 0.0);
            for e in a..b {
                // SAFETY: e < keys.len() = values.len() by construction of the CSR rows, and
                // every key is at most contact_key < key_values.len() (checked above).
                let (k, w) = unsafe { (*keys.get_unchecked(e) as usize, *values.get_unchecked(e)) };
                let u = unsafe { key_values.get_unchecked(k) };
                x += w * u.x;
                y += w * u.y;
                z += w * u.z;
            }
            out[v] = Vector3::new(x, y, z);
            a = b;
        }
    }

    /// Bytes the update reads from the weight structure (offsets, keys, values).
    pub fn bytes(&self) -> usize {
        self.offsets.len() * 4 + self.keys.len() * 4 + self.values.len() * 8
    }

    /// The number of distinct key sets (row groups).
    pub fn groups(&self) -> usize {
        debug_assert_eq!(self.row_group.len(), self.offsets.len() - 1);
        self.groups.len()
    }
}

/// `d^-p` from the squared distance `d2` (m^2), without a square root for `p = 2`.
#[inline]
fn inverse_power(d2: f64, power: f64) -> f64 {
    if power == 2.0 {
        1.0 / d2
    } else if power == 1.0 {
        1.0 / d2.sqrt()
    } else {
        d2.powf(-0.5 * power)
    }
}

/// Normalised inverse-distance (Shepard 1968) weights `w_k = d_k^-p / sum_j d_j^-p`.
fn inverse_distance(points: &[Point3<f64>], x: &Point3<f64>, power: f64, w: &mut [f64]) {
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
struct Polyharmonic {
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    centre: Vector3<f64>,
    axes: Vec<Vector3<f64>>,
}

impl Polyharmonic {
    fn new(points: &[Point3<f64>]) -> Polyharmonic {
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

    fn weights(&self, points: &[Point3<f64>], x: &Point3<f64>, w: &mut [f64]) {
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
