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

use nalgebra::Point2;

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
}

impl TopFace {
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
        Ok(TopFace { nodes, xy, index, triangles, origin: lo, cell, dims, start, items })
    }

    /// The triangle containing `p` and the barycentric coordinates of `p` in it.
    pub fn locate(&self, p: Point2<f64>) -> Option<(usize, [f64; 3])> {
        let ci = ((p.x - self.origin.x) / self.cell).floor();
        let cj = ((p.y - self.origin.y) / self.cell).floor();
        if ci < 0.0 || cj < 0.0 || ci >= self.dims[0] as f64 || cj >= self.dims[1] as f64 {
            return None;
        }
        let c = ci as usize * self.dims[1] + cj as usize;
        let mut best: Option<(f64, usize, [f64; 3])> = None;
        for &t in &self.items[self.start[c]..self.start[c + 1]] {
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
        for &[s, cos, sin] in spiral() {
            let r = radius * s;
            let p = centre + nalgebra::Vector2::new(r * cos, r * sin);
            if let Some((t, b)) = self.locate(p) {
                hit += 1;
                for (a, &i) in self.triangles[t].iter().enumerate() {
                    w[i] += b[a] / n as f64;
                }
            }
        }
        if hit == 0 {
            return Err(BaselineError::FootprintOffMesh { x: centre.x, y: centre.y });
        }
        out.clear();
        out.extend(w.iter().enumerate().filter(|(_, &x)| x != 0.0).map(|(i, &x)| (i, x)));
        Ok(())
    }

    /// Top-face nodes (indices into [`TopFace::nodes`]) within horizontal distance `radius` of
    /// `centre`, with that distance, into `out`.
    pub fn within(&self, centre: Point2<f64>, radius: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        out.extend(
            self.xy.iter().enumerate().map(|(i, p)| (i, (p - centre).norm())).filter(|&(_, r)| r < radius),
        );
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * 8 * 3 + self.index.len() * 8 + self.triangles.len() * 24 + (self.start.len() + self.items.len()) * 8
    }
}
