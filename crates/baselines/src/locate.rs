//! Locating the render vertices in the tetrahedral mesh: each vertex gets a tetrahedron and its
//! barycentric coordinates, so that a nodal field `u` of the mesh gives the vertex displacement
//! `u(v) = sum_a b_a u(node_a)`.
//!
//! Render vertices lie on the CAD surfaces, and so on or inside the faceted volume mesh (its
//! round-hole walls are polygons inscribed in the circle); rounding can still put a vertex a
//! hair outside. A vertex outside every tetrahedron is projected onto the nearest candidate
//! (barycentric coordinates clamped at 0 and renormalised); the distance from the vertex to
//! the point it is interpolated at is recorded, and one farther than
//! [`LOCATION_TOLERANCE`]` * h` (`h` the mesh size) is refused.

use nalgebra::Point3;

use crate::error::BaselineError;
use crate::tet::barycentric;
use skelbench_scene::VolumeMesh;

/// Largest accepted distance of a render vertex from the mesh, as a fraction of the element size.
pub const LOCATION_TOLERANCE: f64 = 0.05;

/// The value of a field at a point of an element from its nodal values:
/// `u(x) = sum_a N_a(x) u(node_a)`, with `weights[a] = N_a(x)` the element's shape functions at
/// the point (the four barycentric coordinates of a linear tetrahedron, the ten quadratic shape
/// functions of a P2 one) and `value(node)` the field at a node, in the field's units (a
/// displacement component in m, or m/N per newton of load). Summed in node order.
#[inline]
pub fn interpolate<const N: usize>(nodes: &[usize; N], weights: &[f64; N], mut value: impl FnMut(usize) -> f64) -> f64 {
    nodes.iter().zip(weights).map(|(&n, &w)| w * value(n)).sum()
}

/// The interpolation of a nodal field at the render vertices.
#[derive(Debug, Clone)]
pub struct VertexLocation {
    /// For each render vertex, the four nodes of its tetrahedron.
    pub nodes: Vec<[usize; 4]>,
    /// And their weights (barycentric coordinates, `>= 0`, summing to 1).
    pub weights: Vec<[f64; 4]>,
    /// Largest distance from a render vertex to its interpolation point (m).
    pub max_distance: f64,
    /// Render vertices that lay outside the mesh by more than rounding (`1e-9 h`).
    pub projected: usize,
}

/// A uniform grid of tetrahedron bounding boxes.
struct Grid {
    origin: Point3<f64>,
    cell: f64,
    dims: [usize; 3],
    start: Vec<usize>,
    items: Vec<usize>,
}

impl Grid {
    fn new(mesh: &VolumeMesh) -> Grid {
        let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        for p in &mesh.nodes {
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        let cell = mesh.size;
        let dims = [0, 1, 2].map(|c| (((hi[c] - lo[c]) / cell).ceil() as usize).max(1));
        let index = |p: &Point3<f64>, c: usize| (((p[c] - lo[c]) / cell).floor().max(0.0) as usize).min(dims[c] - 1);
        let mut count = vec![0usize; dims[0] * dims[1] * dims[2] + 1];
        let mut ranges = Vec::with_capacity(mesh.tetrahedra.len());
        for tet in &mesh.tetrahedra {
            let mut a = [usize::MAX; 3];
            let mut b = [0usize; 3];
            for &n in tet {
                for c in 0..3 {
                    let i = index(&mesh.nodes[n], c);
                    a[c] = a[c].min(i);
                    b[c] = b[c].max(i);
                }
            }
            ranges.push((a, b));
            for i in a[0]..=b[0] {
                for j in a[1]..=b[1] {
                    for k in a[2]..=b[2] {
                        count[(i * dims[1] + j) * dims[2] + k + 1] += 1;
                    }
                }
            }
        }
        for i in 1..count.len() {
            count[i] += count[i - 1];
        }
        let mut fill = count.clone();
        let mut items = vec![0; *count.last().unwrap()];
        for (t, (a, b)) in ranges.iter().enumerate() {
            for i in a[0]..=b[0] {
                for j in a[1]..=b[1] {
                    for k in a[2]..=b[2] {
                        let c = (i * dims[1] + j) * dims[2] + k;
                        items[fill[c]] = t;
                        fill[c] += 1;
                    }
                }
            }
        }
        Grid { origin: lo, cell, dims, start: count, items }
    }

    /// Tetrahedra whose boxes meet the cells within `ring` cells of `p`.
    fn near(&self, p: &Point3<f64>, ring: usize, out: &mut Vec<usize>) {
        out.clear();
        let centre = [0, 1, 2].map(|c| ((p[c] - self.origin[c]) / self.cell).floor() as i64);
        let r = ring as i64;
        for di in -r..=r {
            for dj in -r..=r {
                for dk in -r..=r {
                    let (i, j, k) = (centre[0] + di, centre[1] + dj, centre[2] + dk);
                    if i < 0 || j < 0 || k < 0 {
                        continue;
                    }
                    let (i, j, k) = (i as usize, j as usize, k as usize);
                    if i >= self.dims[0] || j >= self.dims[1] || k >= self.dims[2] {
                        continue;
                    }
                    let c = (i * self.dims[1] + j) * self.dims[2] + k;
                    out.extend_from_slice(&self.items[self.start[c]..self.start[c + 1]]);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

impl VertexLocation {
    /// Locates every point of `points` (m) in `mesh`.
    pub fn new(mesh: &VolumeMesh, points: &[Point3<f64>]) -> Result<VertexLocation, BaselineError> {
        let grid = Grid::new(mesh);
        let tolerance = LOCATION_TOLERANCE * mesh.size;
        let mut nodes = Vec::with_capacity(points.len());
        let mut weights = Vec::with_capacity(points.len());
        let mut max_distance = 0.0f64;
        let mut projected = 0;
        let mut candidates = Vec::new();
        for (v, p) in points.iter().enumerate() {
            let mut best: Option<(f64, usize, [f64; 4])> = None;
            for ring in 0..3 {
                grid.near(p, ring, &mut candidates);
                for &t in &candidates {
                    let x = mesh.tetrahedra[t].map(|n| mesh.nodes[n]);
                    let Some(b) = barycentric(&x, p) else { continue };
                    let worst = b.iter().copied().fold(f64::INFINITY, f64::min);
                    if best.is_none_or(|(w, _, _)| worst > w) {
                        best = Some((worst, t, b));
                    }
                }
                if best.is_some_and(|(w, _, _)| w >= -1e-9) {
                    break;
                }
            }
            let Some((worst, t, mut b)) = best else {
                return Err(BaselineError::VertexOutside { vertex: v, distance: f64::INFINITY, tolerance });
            };
            let tet = mesh.tetrahedra[t];
            if worst < 0.0 {
                for w in b.iter_mut() {
                    *w = w.max(0.0);
                }
                let s: f64 = b.iter().sum();
                for w in b.iter_mut() {
                    *w /= s;
                }
                let q = (0..4).fold(Point3::origin(), |acc, a| acc + mesh.nodes[tet[a]].coords * b[a]);
                let d = (q - p).norm();
                if d > 1e-9 * mesh.size {
                    projected += 1;
                }
                if d > tolerance {
                    return Err(BaselineError::VertexOutside { vertex: v, distance: d, tolerance });
                }
                max_distance = max_distance.max(d);
            }
            nodes.push(tet);
            weights.push(b);
        }
        Ok(VertexLocation { nodes, weights, max_distance, projected })
    }

    /// The nodal field `value(node)` at render vertex `v` ([`interpolate`] over its tetrahedron).
    #[inline]
    pub fn at(&self, v: usize, value: impl FnMut(usize) -> f64) -> f64 {
        interpolate(&self.nodes[v], &self.weights[v], value)
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * (32 + 32)
    }

    /// Counted work of writing the render displacements from a reduced vector over `dofs` (the
    /// `write_output` of the spring models): per vertex and component the four-node
    /// interpolation (8 flops; its nodes and weights, 64 bytes read; the component written),
    /// per node its unknown read (8 bytes) and, when free, its value (8 more). Computed once
    /// from the location and the clamped nodes (a constant of the mesh).
    pub fn output_work(&self, dofs: &crate::sparse::DofMap) -> skelbench_method::Work {
        let nv = self.nodes.len() as u64;
        let free: u64 = self.nodes.iter().map(|tet| tet.iter().map(|&n| (0..3).filter(|&c| dofs.get(n, c).is_some()).count() as u64).sum::<u64>()).sum();
        skelbench_method::Work::new(24 * nv, 3 * nv * (64 + 32) + 8 * free, 24 * nv)
    }

    /// [`VertexLocation::at`] of the reduced vector `x` over `dofs` at vertex `v`, component
    /// `c`, instrumented ([`VertexLocation::output_work`]).
    #[inline]
    pub fn at_reduced(&self, v: usize, c: usize, dofs: &crate::sparse::DofMap, x: &[f64]) -> f64 {
        skelbench_method::tally!(8, 64, 8);
        self.at(v, |node| {
            skelbench_method::tally!(0, 8, 0);
            dofs.get(node, c).map_or(0.0, |i| {
                skelbench_method::tally!(0, 8, 0);
                x[i]
            })
        })
    }
}
