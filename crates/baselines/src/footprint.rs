//! The top face of the volume mesh: its nodes (the contact candidates of `indent`) and the
//! nodal loads of a uniform traction over the probe's footprint disc (`force`).
//!
//! A `force` load `F` (N) is the traction `t = F / (pi R^2)` (Pa) on the disc of radius `R`
//! around `(x, y)` on `z = Lz`. Its consistent nodal load is `f_i = integral_(disc ∩ top) N_i t dA
//! = w_i F` with the weights `w_i = (1 / (pi R^2)) integral N_i dA`. The integral is taken by
//! sub-sampling: [`FOOTPRINT_SAMPLES`] points of a Vogel (sunflower) spiral, equal-area
//! (`r_k = R sqrt((k + 1/2) / n)`, `theta_k = k * 137.5...°`), each weighing `1 / n`, each located
//! in its top-face triangle and split over the triangle's nodes by its barycentric coordinates.
//! The weights sum to the covered fraction of the disc (1 when the disc lies on the top face);
//! their first moment is exact to the sampling error (about `R / sqrt(n)` in the centroid, well
//! below the element size).

use std::cell::Cell;

use nalgebra::Point2;
use skelbench_method::work::TRANSCENDENTAL as T;
use skelbench_method::{tally, Work};

use crate::error::BaselineError;
use skelbench_scene::VolumeMesh;

/// Sample points of the footprint quadrature.
pub const FOOTPRINT_SAMPLES: usize = 4096;

/// The unit Vogel spiral of [`FOOTPRINT_SAMPLES`] points, `[sqrt((k + 1/2) / n), cos theta_k,
/// sin theta_k]`, computed once (the trigonometry was most of a footprint's cost when the
/// contact moves; the points are the same to the last bit).
fn spiral() -> &'static [[f64; 3]] {
    static SPIRAL: std::sync::OnceLock<Vec<[f64; 3]>> = std::sync::OnceLock::new();
    SPIRAL.get_or_init(|| {
        let n = FOOTPRINT_SAMPLES;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..n)
            .map(|k| {
                let th = golden * k as f64;
                [((k as f64 + 0.5) / n as f64).sqrt(), th.cos(), th.sin()]
            })
            .collect()
    })
}

/// The top face `box.top` of a volume mesh, with a 2D grid of its triangles.
#[derive(Debug, Clone)]
pub struct TopFace {
    /// Top-face nodes (mesh node indices), sorted.
    pub nodes: Vec<usize>,
    /// `(x, y)` of each top-face node (m).
    pub xy: Vec<Point2<f64>>,
    /// For each mesh node, its index in [`TopFace::nodes`], or `usize::MAX`.
    pub index: Vec<usize>,
    /// Triangles as indices into [`TopFace::nodes`].
    pub triangles: Vec<[usize; 3]>,
    origin: Point2<f64>,
    cell: f64,
    dims: [usize; 2],
    start: Vec<usize>,
    items: Vec<usize>,
    /// The sizes the queries touched since the last [`TopFace::take_counts`].
    counts: Cell<TopFaceCounts>,
}

/// The sizes the top face's queries touched, for their counted work ([`TopFaceCounts::work`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TopFaceCounts {
    /// Points located ([`TopFace::locate`], the footprint's samples included).
    pub located: u64,
    /// Of which inside the grid (a cell's list read).
    pub in_grid: u64,
    /// Triangles tested.
    pub tested: u64,
    /// Footprint samples.
    pub samples: u64,
    /// Of which on the face (their weights spread).
    pub hits: u64,
    /// Top-face nodes the footprint's weights were zeroed and scanned over.
    pub weight_nodes: u64,
    /// Weights written out.
    pub weights_out: u64,
    /// Nodes [`TopFace::within`] measured.
    pub within_nodes: u64,
    /// Of which written out.
    pub within_out: u64,
}

impl TopFaceCounts {
    /// The counted work: per located point 4 flops (its cell), per one in the grid its cell's
    /// range read (16 bytes), per tested triangle 19 flops and 80 bytes (its nodes, their
    /// `(x, y)` and the cell's item); per footprint sample its spiral point read (24 bytes) and
    /// 5 flops, per sample on the face 6 flops, 48 bytes read and 24 written (three weights);
    /// the weights zeroed and scanned (8 bytes written and 8 read per top-face node) and written
    /// out (16 bytes each); per node [`TopFace::within`] measures `5 + T` flops and 16 bytes,
    /// 16 bytes per node it writes out.
    pub fn work(&self) -> Work {
        Work::new(
            4 * self.located + 19 * self.tested + 5 * self.samples + 6 * self.hits + (5 + T) * self.within_nodes,
            16 * self.in_grid + 80 * self.tested + 24 * self.samples + 48 * self.hits + 8 * self.weight_nodes + 16 * self.within_nodes,
            24 * self.hits + 8 * self.weight_nodes + 16 * self.weights_out + 16 * self.within_out,
        )
    }
}

impl std::ops::AddAssign for TopFaceCounts {
    fn add_assign(&mut self, o: TopFaceCounts) {
        self.located += o.located;
        self.in_grid += o.in_grid;
        self.tested += o.tested;
        self.samples += o.samples;
        self.hits += o.hits;
        self.weight_nodes += o.weight_nodes;
        self.weights_out += o.weights_out;
        self.within_nodes += o.within_nodes;
        self.within_out += o.within_out;
    }
}

impl TopFace {
    /// The sizes the queries touched since the last call, and resets them.
    pub fn take_counts(&self) -> TopFaceCounts {
        self.counts.take()
    }

    fn count(&self, f: impl FnOnce(&mut TopFaceCounts)) {
        let mut c = self.counts.get();
        f(&mut c);
        self.counts.set(c);
    }

    /// The `box.top` surface of `mesh`.
    pub fn new(mesh: &VolumeMesh) -> Result<TopFace, BaselineError> {
        let tris = mesh.surface("box.top");
        if tris.is_empty() {
            return Err(BaselineError::MeshInvalid {
                file: mesh.path.clone(),
                field: "surfaces.box.top".into(),
                message: "missing or empty; the probe needs the top face".into(),
            });
        }
        let nodes = mesh.surface_nodes(["box.top"]);
        let mut index = vec![usize::MAX; mesh.nodes.len()];
        for (i, &n) in nodes.iter().enumerate() {
            index[n] = i;
        }
        let xy: Vec<Point2<f64>> = nodes.iter().map(|&n| Point2::new(mesh.nodes[n].x, mesh.nodes[n].y)).collect();
        let triangles: Vec<[usize; 3]> = tris.iter().map(|t| t.map(|n| index[n])).collect();
        let mut lo = Point2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        for p in &xy {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        // A quarter of the element size: few triangles to test per located point (the
        // footprint of a moving contact locates 4,096 of them).
        let cell = 0.25 * mesh.size;
        let dims = [0, 1].map(|c| (((hi[c] - lo[c]) / cell).ceil() as usize).max(1));
        let cell_of = |p: &Point2<f64>, c: usize| (((p[c] - lo[c]) / cell).floor().max(0.0) as usize).min(dims[c] - 1);
        let mut buckets = vec![Vec::new(); dims[0] * dims[1]];
        for (t, tri) in triangles.iter().enumerate() {
            let a = [0, 1].map(|c| tri.iter().map(|&i| cell_of(&xy[i], c)).min().unwrap());
            let b = [0, 1].map(|c| tri.iter().map(|&i| cell_of(&xy[i], c)).max().unwrap());
            for i in a[0]..=b[0] {
                for j in a[1]..=b[1] {
                    buckets[i * dims[1] + j].push(t);
                }
            }
        }
        let mut start = vec![0];
        let mut items = Vec::new();
        for b in buckets {
            items.extend(b);
            start.push(items.len());
        }
        Ok(TopFace { nodes, xy, index, triangles, origin: lo, cell, dims, start, items, counts: Cell::new(TopFaceCounts::default()) })
    }

    /// The triangle containing `p` and the barycentric coordinates of `p` in it.
    pub fn locate(&self, p: Point2<f64>) -> Option<(usize, [f64; 3])> {
        let ci = ((p.x - self.origin.x) / self.cell).floor();
        let cj = ((p.y - self.origin.y) / self.cell).floor();
        tally!(4, 0, 0);
        let mut counts = self.counts.get();
        counts.located += 1;
        if ci < 0.0 || cj < 0.0 || ci >= self.dims[0] as f64 || cj >= self.dims[1] as f64 {
            self.counts.set(counts);
            return None;
        }
        let c = ci as usize * self.dims[1] + cj as usize;
        let mut best: Option<(f64, usize, [f64; 3])> = None;
        tally!(0, 16, 0);
        counts.in_grid += 1;
        let items = &self.items[self.start[c]..self.start[c + 1]];
        counts.tested += items.len() as u64;
        self.counts.set(counts);
        for &t in items {
            // The item, the triangle's nodes and their (x, y) read; 19 flops.
            tally!(19, 8 + 24 + 48, 0);
            let [a, b, q] = self.triangles[t].map(|i| self.xy[i]);
            let (e1, e2, d) = (b - a, q - a, p - a);
            let det = e1.x * e2.y - e1.y * e2.x;
            if det == 0.0 {
                continue;
            }
            let l1 = (d.x * e2.y - d.y * e2.x) / det;
            let l2 = (e1.x * d.y - e1.y * d.x) / det;
            let bc = [1.0 - l1 - l2, l1, l2];
            let worst = bc[0].min(bc[1]).min(bc[2]);
            if best.is_none_or(|(w, _, _)| worst > w) {
                best = Some((worst, t, bc));
            }
        }
        best.filter(|(w, _, _)| *w >= -1e-9).map(|(_, t, b)| (t, b))
    }

    /// The footprint weights `w_i` (dimensionless, see the module doc) of the disc of radius
    /// `radius` (m) at `centre`, as `(top-face index, weight)` pairs sorted by index, into `out`.
    pub fn footprint_weights(&self, centre: Point2<f64>, radius: f64, out: &mut Vec<(usize, f64)>) -> Result<(), BaselineError> {
        let mut w = vec![0.0; self.nodes.len()];
        let n = FOOTPRINT_SAMPLES;
        let mut hit = 0usize;
        tally!(0, 0, 8 * w.len());
        for &[s, cos, sin] in spiral() {
            tally!(5, 24, 0);
            let r = radius * s;
            let p = centre + nalgebra::Vector2::new(r * cos, r * sin);
            if let Some((t, b)) = self.locate(p) {
                hit += 1;
                tally!(0, 24, 0);
                for (a, &i) in self.triangles[t].iter().enumerate() {
                    tally!(2, 8, 8);
                    w[i] += b[a] / n as f64;
                }
            }
        }
        let (nodes, samples) = (self.nodes.len() as u64, spiral().len() as u64);
        self.count(|c| {
            c.samples += samples;
            c.hits += hit as u64;
            c.weight_nodes += nodes;
        });
        if hit == 0 {
            return Err(BaselineError::FootprintOffMesh { x: centre.x, y: centre.y });
        }
        out.clear();
        out.extend(w.iter().enumerate().filter(|(_, &x)| x != 0.0).map(|(i, &x)| (i, x)));
        tally!(0, 8 * w.len(), 16 * out.len());
        let written = out.len() as u64;
        self.count(|c| c.weights_out += written);
        Ok(())
    }

    /// Top-face nodes (indices into [`TopFace::nodes`]) within horizontal distance `radius` of
    /// `centre`, with that distance, into `out`.
    pub fn within(&self, centre: Point2<f64>, radius: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        out.extend(
            self.xy
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    tally!(5 + T, 16, 0);
                    (i, (p - centre).norm())
                })
                .filter(|&(_, r)| r < radius),
        );
        tally!(0, 0, 16 * out.len());
        let (nodes, written) = (self.xy.len() as u64, out.len() as u64);
        self.count(|c| {
            c.within_nodes += nodes;
            c.within_out += written;
        });
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * 8 * 3 + self.index.len() * 8 + self.triangles.len() * 24 + (self.start.len() + self.items.len()) * 8
    }
}
