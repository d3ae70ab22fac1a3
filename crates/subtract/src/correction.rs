//! The finite body's correction to Boussinesq's point load, solved on quadratic tetrahedra.
//!
//! A unit normal point force `P = 1` N pressed into the top face `z = Lz` at `x_c` has, on the
//! half-space `z < Lz`, Boussinesq's displacement `u_B` and stress `sigma_B` (Johnson, *Contact
//! Mechanics*, 1985, sec. 3.2; `skelbench_contact::point_load`). On the actual block they fail
//! the boundary conditions everywhere but on the top face (which the half-space's surface is,
//! traction-free away from the load). The correction `u_c` is the elastic field on the block
//! that cancels those residuals:
//!
//! - on every free face other than the top (the side faces, the hole walls): the traction
//!   `sigma(u_c) n = -sigma_B n` (Pa per newton);
//! - on the clamped faces: `u_c = -u_B` (m per newton);
//! - on the top face: zero traction.
//!
//! so that `u_B + u_c` is the block's exact point-load response: the singular part is taken
//! analytically, the mesh solves only the smooth remainder (the "subtraction approach" of
//! point-source problems, Wolters, Köstler, Wolters and Drechsler, SIAM J. Sci. Comput. 2007;
//! for contact, half-space fields superposed with a correction that cancels their residual
//! tractions, as in Hetényi's quarter-space method and Keer, Lee and Mura 1983). Away from the
//! top face's edges the data are smooth on the scale of the distance from `x_c` to the faces,
//! and a coarse quadratic mesh resolves them.
//!
//! Discretisation: straight-sided 10-node tetrahedra ([`crate::p2`]) on a committed linear
//! volume mesh; the clamped degrees of freedom carry the nodal values of `-u_B` and are lifted
//! to the right-hand side (`f_free -= K_free,clamped u_clamped`); the traction is integrated over
//! each quadratic boundary triangle by the 7-point degree-5 rule, on triangles subdivided (into
//! four, recursively, at most [`MAX_SUBDIVISION`] times) while a triangle's diameter exceeds
//! half its distance from `x_c`, where `sigma_B` varies as `1 / r^2`. The reduced stiffness is
//! factorised once (faer's sparse Cholesky, AMD ordering) and each contact point costs one
//! assembly of its boundary data and one forward/back substitution.
//!
//! With `curved` ([`CorrectionSystem::new`]) the elements along round-hole walls are
//! isoparametric ([`QuadraticMesh::from_linear_curved`], [`p2::stiffness_curved`]); the traction
//! on a curved boundary triangle is integrated on its 6-node isoparametric map `x(l)`, with the
//! vector area element `n dA = (dx/ds x dx/dt) ds dt` of its tangents
//! ([`p2::triangle_tangent_cross`], oriented as the linear triangle's vertex order), by the same
//! rule and subdivision (the sub-triangles' corners mapped by `x(l)`); a point of a curved
//! element is interpolated at the reference coordinates that Newton's iteration on `x(l)` finds
//! from the straight element's barycentrics ([`QuadraticInterpolation`]).

use std::time::Instant;

use nalgebra::{Matrix3, Point2, Point3, Vector3};
use skelbench_baselines::locate::VertexLocation;
use skelbench_baselines::sparse::{Cholesky, DofMap, SymmetricMatrix};
use skelbench_baselines::BaselineError;
use skelbench_contact::point_load::{boussinesq_displacement, boussinesq_stress};
use skelbench_scene::{Face, Lame, Scene, VolumeMesh};

use crate::p2::{self, P2Stiffness, QuadraticMesh};

/// Largest number of four-way subdivisions of a boundary triangle for the traction quadrature.
pub const MAX_SUBDIVISION: usize = 6;

/// Boussinesq's field of a unit load at `(xc, yc)` on the top face `z = top`, at the global
/// point `p`, in global axes (z up): `(u (m/N), sigma (Pa/N))`.
pub fn boussinesq_global(young: f64, poisson: f64, top: f64, xc: Point2<f64>, p: &Point3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    let (hx, hy, depth) = (p.x - xc.x, p.y - xc.y, (top - p.z).max(0.0));
    let u = boussinesq_displacement(young, poisson, 1.0, hx, hy, depth);
    let s = boussinesq_stress(young, poisson, 1.0, hx, hy, depth);
    // The half-space frame has z pointing down (into the body): flip z.
    let q = [1.0, 1.0, -1.0];
    let sigma = Matrix3::from_fn(|i, j| s[i][j] * q[i] * q[j]);
    (Vector3::new(u[0], u[1], -u[2]), sigma)
}

/// Boussinesq's displacement (m/N, global axes) of a unit load at `xc` on the top face, at `p`.
#[inline]
pub fn boussinesq_global_displacement(young: f64, poisson: f64, top: f64, xc: Point2<f64>, p: &Point3<f64>) -> Vector3<f64> {
    let u = boussinesq_displacement(young, poisson, 1.0, p.x - xc.x, p.y - xc.y, (top - p.z).max(0.0));
    Vector3::new(u[0], u[1], -u[2])
}

/// A boundary triangle that carries the correction's traction data.
#[derive(Debug, Clone)]
struct TractionTriangle {
    nodes: [usize; 6],
    corners: [Point3<f64>; 3],
    /// Outward unit normal.
    normal: Vector3<f64>,
    area: f64,
    /// The six node positions of a curved triangle (its isoparametric map), `None` if straight.
    curved: Option<[Point3<f64>; 6]>,
}

impl TractionTriangle {
    /// The point of barycentric coordinates `l`.
    #[inline]
    fn at(&self, l: &[f64; 3]) -> Point3<f64> {
        match &self.curved {
            None => Point3::from(self.corners[0].coords * l[0] + self.corners[1].coords * l[1] + self.corners[2].coords * l[2]),
            Some(x) => p2::triangle_map(x, l),
        }
    }
}

/// The assembled and factorised correction problem of one scene on one quadratic mesh.
pub struct CorrectionSystem {
    /// The quadratic mesh.
    pub mesh: QuadraticMesh,
    dofs: DofMap,
    cholesky: Cholesky,
    clamped: Vec<usize>,
    /// Elements with a clamped node: `(nodes, stiffness)`, for the lift of the Dirichlet data.
    lifted: Vec<([usize; 10], Box<P2Stiffness>)>,
    traction: Vec<TractionTriangle>,
    young: f64,
    poisson: f64,
    top: f64,
    /// What building it cost.
    pub stats: SystemStats,
}

/// What building a [`CorrectionSystem`] cost.
#[derive(Debug, Clone, Copy, Default, serde::Serialize, serde::Deserialize)]
pub struct SystemStats {
    /// Nodes of the quadratic mesh.
    pub nodes: usize,
    /// Quadratic tetrahedra.
    pub elements: usize,
    /// Unknowns of the reduced system.
    pub unknowns: usize,
    /// Entries of the Cholesky factor.
    pub factor_entries: usize,
    /// Bytes of the factor (values and one index per value).
    pub factor_bytes: usize,
    /// Seconds to assemble.
    pub assembly_seconds: f64,
    /// Seconds to factorise.
    pub factor_seconds: f64,
    /// Curved (isoparametric) tetrahedra.
    #[serde(default)]
    pub curved_elements: usize,
    /// Curved boundary triangles carrying traction data.
    #[serde(default)]
    pub curved_triangles: usize,
}

impl std::fmt::Debug for CorrectionSystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CorrectionSystem {:?}", self.stats)
    }
}

impl CorrectionSystem {
    /// Assembles and factorises the correction problem of `scene` on the quadratic mesh made
    /// from `volume`: straight-sided, or with `curved` isoparametric elements along the round
    /// holes' walls ([`QuadraticMesh::from_linear_curved`]).
    pub fn new(scene: &Scene, volume: &VolumeMesh, curved: bool) -> Result<CorrectionSystem, BaselineError> {
        let t0 = Instant::now();
        let lame = Lame::from(scene.material);
        let mesh = if curved { QuadraticMesh::from_linear_curved(volume, scene)? } else { QuadraticMesh::from_linear(volume) };
        let clamped_names: Vec<String> = scene.support.clamped.iter().map(|f| f.surface()).collect();
        for n in &clamped_names {
            if mesh.surface(n).is_empty() {
                return Err(BaselineError::MeshInvalid {
                    file: volume.path.clone(),
                    field: format!("surfaces.{n}"),
                    message: "missing; the scene clamps this face".into(),
                });
            }
        }
        let clamped = mesh.surface_nodes(clamped_names.iter().map(String::as_str));
        let mut is_clamped = vec![false; mesh.nodes.len()];
        for &c in &clamped {
            is_clamped[c] = true;
        }
        let dofs = DofMap::new(mesh.nodes.len(), &clamped);
        let mut blocks = Vec::with_capacity(mesh.tetrahedra.len());
        let mut lifted = Vec::new();
        for (t, tet) in mesh.tetrahedra.iter().enumerate() {
            let k = if mesh.curved[t] {
                p2::stiffness_curved(&tet.map(|n| mesh.nodes[n]), lame).map_err(|message| BaselineError::MeshInvalid {
                    file: volume.path.clone(),
                    field: format!("tetrahedra[{t}]"),
                    message,
                })?
            } else {
                let x = [tet[0], tet[1], tet[2], tet[3]].map(|n| mesh.nodes[n]);
                p2::stiffness(&x, lame).ok_or_else(|| BaselineError::MeshInvalid {
                    file: volume.path.clone(),
                    field: format!("tetrahedra[{t}]"),
                    message: "degenerate or inverted element".into(),
                })?
            };
            if tet.iter().any(|&n| is_clamped[n]) {
                lifted.push((*tet, Box::new(k)));
            }
            blocks.push(k.as_slice().to_vec());
        }
        let stiffness = SymmetricMatrix::assemble(&dofs, mesh.tetrahedra.iter().zip(&blocks).map(|(t, k)| (t.as_slice(), k.as_slice())));
        drop(blocks);
        let assembly_seconds = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let cholesky = Cholesky::new(&stiffness)?;
        let factor_seconds = t1.elapsed().as_secs_f64();
        drop(stiffness);

        let top_name = Face::Top.surface();
        let mut traction = Vec::new();
        for (name, tris) in &mesh.surfaces {
            if *name == top_name || clamped_names.contains(name) {
                continue;
            }
            for t in tris {
                let corners = [mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]]];
                let cross = (corners[1] - corners[0]).cross(&(corners[2] - corners[0]));
                let area = 0.5 * cross.norm();
                if !(area > 0.0) {
                    continue;
                }
                let curved = mesh.triangle_is_curved(t).then(|| t.map(|n| mesh.nodes[n]));
                traction.push(TractionTriangle { nodes: *t, corners, normal: cross / (2.0 * area), area, curved });
            }
        }
        let stats = SystemStats {
            nodes: mesh.nodes.len(),
            elements: mesh.tetrahedra.len(),
            unknowns: dofs.count,
            factor_entries: cholesky.factor_entries(),
            factor_bytes: cholesky.memory_bytes(),
            assembly_seconds,
            factor_seconds,
            curved_elements: mesh.curved_count(),
            curved_triangles: traction.iter().filter(|t| t.curved.is_some()).count(),
        };
        Ok(CorrectionSystem {
            mesh,
            dofs,
            cholesky,
            clamped,
            lifted,
            traction,
            young: scene.material.young,
            poisson: scene.material.poisson,
            top: scene.solid.size.z,
            stats,
        })
    }

    /// Unknowns of the reduced system.
    pub fn unknowns(&self) -> usize {
        self.dofs.count
    }

    /// The consistent nodal loads `f_a = int N_a (-sigma n) dA` (N per newton of the load) of
    /// the traction `-sigma(x) n` on every triangle carrying traction data (the free faces but
    /// the top), by the degree-5 rule on triangles subdivided while a triangle's diameter exceeds
    /// half its distance from `load`; curved triangles on their isoparametric map with
    /// `n dA = (dx/ds x dx/dt) ds dt`. Each triangle's six loads go to `add(node, f)`.
    fn traction_loads<S, A>(&self, load: Point3<f64>, stress: S, mut add: A)
    where
        S: Fn(&Point3<f64>) -> Matrix3<f64>,
        A: FnMut(usize, Vector3<f64>),
    {
        let rule = p2::triangle_degree5();
        let mut stack: Vec<([[f64; 3]; 3], usize)> = Vec::new();
        for tri in &self.traction {
            stack.clear();
            stack.push(([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], 0));
            let mut f = [Vector3::zeros(); 6];
            while let Some((sub, level)) = stack.pop() {
                // Sub-triangle corners in global space (on the curved map if curved).
                let c = [tri.at(&sub[0]), tri.at(&sub[1]), tri.at(&sub[2])];
                let diam = (c[0] - c[1]).norm().max((c[1] - c[2]).norm()).max((c[2] - c[0]).norm());
                let centroid = Point3::from((c[0].coords + c[1].coords + c[2].coords) / 3.0);
                let dist = ((centroid - load).norm() - diam).max(0.0);
                if diam > 0.5 * dist && level < MAX_SUBDIVISION {
                    let m = |a: usize, b: usize| [0.5 * (sub[a][0] + sub[b][0]), 0.5 * (sub[a][1] + sub[b][1]), 0.5 * (sub[a][2] + sub[b][2])];
                    let (m01, m12, m20) = (m(0, 1), m(1, 2), m(2, 0));
                    stack.push(([sub[0], m01, m20], level + 1));
                    stack.push(([m01, sub[1], m12], level + 1));
                    stack.push(([m20, m12, sub[2]], level + 1));
                    stack.push(([m01, m12, m20], level + 1));
                    continue;
                }
                let shrink = 4f64.powi(level as i32);
                let sub_area = tri.area / shrink;
                for (l, w) in &rule {
                    // Parent barycentric coordinates of the rule's point.
                    let lp = [0, 1, 2].map(|k| sub[0][k] * l[0] + sub[1][k] * l[1] + sub[2][k] * l[2]);
                    let sigma = stress(&tri.at(&lp));
                    let t = match &tri.curved {
                        None => -(sigma * tri.normal) * (w * sub_area),
                        // n dA = (dx/ds x dx/dt) ds dt; the sub-triangle's parameter area is
                        // 1/2 / 4^level.
                        Some(x6) => -(sigma * p2::triangle_tangent_cross(x6, &lp)) * (w * 0.5 / shrink),
                    };
                    let n = p2::triangle_shape(&lp);
                    for a in 0..6 {
                        f[a] += t * n[a];
                    }
                }
            }
            for a in 0..6 {
                add(tri.nodes[a], f[a]);
            }
        }
    }

    /// The reduced right-hand side of the correction of a unit load at `xc` into `rhs`
    /// (`unknowns()` long, overwritten) and the clamped nodes' prescribed values into
    /// `clamped_values` (`3` per clamped node, in the order of the clamped node list).
    fn right_hand_side(&self, xc: Point2<f64>, rhs: &mut [f64], clamped_values: &mut [f64]) {
        rhs.iter_mut().for_each(|r| *r = 0.0);
        let load = Point3::new(xc.x, xc.y, self.top);
        // Traction -sigma_B n on the free faces.
        self.traction_loads(
            load,
            |x| boussinesq_global(self.young, self.poisson, self.top, xc, x).1,
            |node, f| {
                for c in 0..3 {
                    if let Some(i) = self.dofs.get(node, c) {
                        rhs[i] += f[c];
                    }
                }
            },
        );
        // Dirichlet data -u_B on the clamped nodes, lifted to the right-hand side.
        for (k, &n) in self.clamped.iter().enumerate() {
            let u = -boussinesq_global_displacement(self.young, self.poisson, self.top, xc, &self.mesh.nodes[n]);
            clamped_values[3 * k..3 * k + 3].copy_from_slice(u.as_slice());
        }
        for (nodes, k) in &self.lifted {
            for (b, &nb) in nodes.iter().enumerate() {
                let Ok(kb) = self.clamped.binary_search(&nb) else { continue };
                for cb in 0..3 {
                    let ub = clamped_values[3 * kb + cb];
                    if ub == 0.0 {
                        continue;
                    }
                    for (a, &na) in nodes.iter().enumerate() {
                        for ca in 0..3 {
                            if let Some(i) = self.dofs.get(na, ca) {
                                rhs[i] -= k[(3 * a + ca, 3 * b + cb)] * ub;
                            }
                        }
                    }
                }
            }
        }
    }

    /// The correction's nodal displacement (m/N, `3` per node) of a unit load at each point of
    /// `points`, handed to `sink(index, nodal)` as soon as it is solved; `batch` right-hand
    /// sides are solved together. Runs on `threads` threads (each point's `sink` call comes
    /// from one of them).
    pub fn solve_points<F>(&self, points: &[Point2<f64>], batch: usize, threads: usize, sink: F)
    where
        F: Fn(usize, &[f64]) + Sync,
    {
        let n = self.dofs.count;
        let nn = self.mesh.nodes.len();
        let batch = batch.max(1);
        let chunks: Vec<(usize, usize)> = (0..points.len()).step_by(batch).map(|s| (s, (s + batch).min(points.len()))).collect();
        let next = std::sync::atomic::AtomicUsize::new(0);
        std::thread::scope(|scope| {
            for _ in 0..threads.max(1) {
                scope.spawn(|| {
                    let mut clamped_values = vec![0.0; 3 * self.clamped.len()];
                    let mut nodal = vec![0.0; 3 * nn];
                    loop {
                        let c = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&(s, e)) = chunks.get(c) else { break };
                        let k = e - s;
                        let mut rhs = vec![0.0; n * k];
                        let mut values = vec![0.0; 3 * self.clamped.len() * k];
                        for j in 0..k {
                            self.right_hand_side(points[s + j], &mut rhs[j * n..(j + 1) * n], &mut clamped_values);
                            values[j * clamped_values.len()..(j + 1) * clamped_values.len()].copy_from_slice(&clamped_values);
                        }
                        self.cholesky.solve_in_place(&mut rhs);
                        for j in 0..k {
                            let x = &rhs[j * n..(j + 1) * n];
                            let cv = &values[j * clamped_values.len()..(j + 1) * clamped_values.len()];
                            for node in 0..nn {
                                for c in 0..3 {
                                    nodal[3 * node + c] = self.dofs.get(node, c).map_or(0.0, |i| x[i]);
                                }
                            }
                            for (kk, &node) in self.clamped.iter().enumerate() {
                                nodal[3 * node..3 * node + 3].copy_from_slice(&cv[3 * kk..3 * kk + 3]);
                            }
                            sink(s + j, &nodal);
                        }
                    }
                });
            }
        });
    }

    /// Bytes held (the factor, the mesh and the lifted element blocks).
    pub fn memory_bytes(&self) -> usize {
        self.cholesky.memory_bytes() + self.mesh.memory_bytes() + self.lifted.len() * (900 * 8 + 80) + self.traction.len() * std::mem::size_of::<TractionTriangle>()
    }
}

/// The interpolation of a quadratic nodal field at a set of points: per point its ten nodes
/// and shape-function values.
#[derive(Debug, Clone)]
pub struct QuadraticInterpolation {
    /// Nodes per point.
    pub nodes: Vec<[usize; 10]>,
    /// Shape-function values per point.
    pub weights: Vec<[f64; 10]>,
    /// Largest distance from a point to the point it is interpolated at (m).
    pub max_distance: f64,
}

impl QuadraticInterpolation {
    /// Locates `points` in the linear mesh `volume` and takes the quadratic shape functions of
    /// their tetrahedra in `mesh` (made from `volume`). A point located in a curved element of
    /// `mesh` takes the reference coordinates of Newton's iteration on the isoparametric map
    /// ([`p2::reference_coordinates`], from the straight barycentrics), in that element or, if
    /// it lies outside it (the curved elements' shapes differ from the straight ones' by the
    /// moved midpoints), in the curved element sharing one of its vertices that holds it best
    /// (largest smallest coordinate); a point outside by more than rounding is projected as
    /// the straight location does (coordinates clamped at 0 and renormalised), its distance
    /// recorded. Straight elements keep the straight barycentrics.
    pub fn new(volume: &VolumeMesh, mesh: &QuadraticMesh, points: &[Point3<f64>]) -> Result<QuadraticInterpolation, BaselineError> {
        let loc = VertexLocation::new(volume, points)?;
        let any_curved = mesh.curved.iter().any(|&c| c);
        // The curved tetrahedra around each vertex.
        let mut around: Vec<Vec<usize>> = if any_curved { vec![Vec::new(); mesh.vertices] } else { Vec::new() };
        for (t, tet) in mesh.tetrahedra.iter().enumerate() {
            if mesh.curved[t] {
                for &v in &tet[..4] {
                    around[v].push(t);
                }
            }
        }
        let mut nodes = Vec::with_capacity(points.len());
        let mut weights = Vec::with_capacity(points.len());
        let mut max_distance = if any_curved { 0.0f64 } else { loc.max_distance };
        let mut candidates = Vec::new();
        let smallest = |l: &[f64; 4]| l.iter().copied().fold(f64::INFINITY, f64::min);
        for (v, (n4, w4)) in loc.nodes.iter().zip(&loc.weights).enumerate() {
            let n10 = mesh.element_of(*n4).ok_or_else(|| BaselineError::MeshInvalid {
                file: volume.path.clone(),
                field: format!("tetrahedra (point {v})"),
                message: "the located element's edges are not in the quadratic mesh".into(),
            })?;
            if !any_curved {
                nodes.push(n10);
                weights.push(p2::shape(w4));
                continue;
            }
            let p = points[v];
            if !mesh.element_is_curved(&n10) {
                let q = (0..4).fold(Point3::origin(), |acc, a| acc + mesh.nodes[n4[a]].coords * w4[a]);
                max_distance = max_distance.max((q - p).norm());
                nodes.push(n10);
                weights.push(p2::shape(w4));
                continue;
            }
            // The located element first, then the curved ones around its vertices.
            let newton = |n: &[usize; 10], start: &[f64; 4]| p2::reference_coordinates(&n.map(|k| mesh.nodes[k]), &p, start);
            let mut best: Option<(f64, [usize; 10], [f64; 4])> = newton(&n10, w4).map(|l| (smallest(&l), n10, l));
            if best.is_none_or(|(m, _, _)| m < -1e-12) {
                candidates.clear();
                candidates.extend(n4.iter().flat_map(|&a| around[a].iter().copied()));
                candidates.sort_unstable();
                candidates.dedup();
                for &t in &candidates {
                    let n = mesh.tetrahedra[t];
                    if n == n10 {
                        continue;
                    }
                    let Some(start) = skelbench_baselines::tet::barycentric(&[n[0], n[1], n[2], n[3]].map(|k| mesh.nodes[k]), &p) else { continue };
                    if let Some(l) = newton(&n, &start) {
                        let m = smallest(&l);
                        if best.is_none_or(|(b, _, _)| m > b) {
                            best = Some((m, n, l));
                        }
                    }
                }
            }
            // Newton failed everywhere (not expected): the straight barycentrics.
            let (n, mut l) = best.map_or((n10, *w4), |(_, n, l)| (n, l));
            if smallest(&l) < -1e-12 {
                l.iter_mut().for_each(|w| *w = w.max(0.0));
                let s: f64 = l.iter().sum();
                l.iter_mut().for_each(|w| *w /= s);
            }
            max_distance = max_distance.max((p2::map(&n.map(|k| mesh.nodes[k]), &l) - p).norm());
            nodes.push(n);
            weights.push(p2::shape(&l));
        }
        Ok(QuadraticInterpolation { nodes, weights, max_distance })
    }

    /// The field `nodal` (`3` per node) at point `i`.
    #[inline]
    pub fn value(&self, i: usize, nodal: &[f64]) -> Vector3<f64> {
        let (nodes, weights) = (&self.nodes[i], &self.weights[i]);
        Vector3::from_fn(|c, _| skelbench_baselines::locate::interpolate(nodes, weights, |n| nodal[3 * n + c]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skelbench_scene::{RenderMesh, SceneFiles};

    fn one_round_hole() -> (Scene, SceneFiles, VolumeMesh) {
        let meshes = std::env::var_os("SKELBENCH_MESHES")
            .map(std::path::PathBuf::from)
            .unwrap_or_else(|| std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes"));
        let path = meshes.join("scenes/one_round_hole.toml");
        let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
        let files = SceneFiles::new(&path, &scene.name);
        let volume = VolumeMesh::read_for(&scene, &files, "7").unwrap_or_else(|e| panic!("{e}"));
        (scene, files, volume)
    }

    /// The traction quadrature on the free faces, straight and curved, with the stress
    /// `sigma = -I` (so the traction is `n`): `sum_a f_a . x_a = int x . n dA` over the free
    /// faces (all but the top and the clamped bottom), which the divergence theorem on the
    /// mesh's own closed surface makes `3 V_h - Lz Lx Ly` (`V_h` the mesh's volume, `int det J`
    /// on curved elements; the top contributes `Lz Lx Ly`, the bottom nothing). Bound 1e-12
    /// relative, with the subdivision near a load on the top face's centre.
    #[test]
    fn traction_quadrature_integrates_the_free_faces_exactly() {
        let (scene, _, volume) = one_round_hole();
        assert_eq!(scene.support.clamped, vec![Face::Bottom]);
        let size = scene.solid.size;
        let load = Point3::new(0.5 * size.x, 0.5 * size.y, size.z);
        let mut worst: f64 = 0.0;
        for curved in [false, true] {
            let system = CorrectionSystem::new(&scene, &volume, curved).unwrap();
            let mut flux = 0.0;
            system.traction_loads(load, |_| -Matrix3::identity(), |n, f| flux += f.dot(&system.mesh.nodes[n].coords));
            let expected = 3.0 * system.mesh.volume() - size.z * size.x * size.y;
            let rel = (flux - expected).abs() / (3.0 * system.mesh.volume());
            println!(
                "{} ({} curved triangles): int x . n dA over the free faces {flux:.12e} m^3 against 3 V_h - Lz Lx Ly {expected:.12e}: {rel:.1e} (bound 1e-12)",
                if curved { "curved" } else { "straight" },
                system.stats.curved_triangles
            );
            assert_eq!(system.stats.curved_triangles > 0, curved);
            worst = worst.max(rel);
        }
        assert!(worst < 1e-12);
    }

    /// Interpolation on the curved mesh reproduces a linear field `u = A x + b` (which the
    /// isoparametric space holds exactly) at every render vertex: bound 1e-12 of the field's
    /// size, by Newton's reference coordinates; the straight barycentrics on the same curved
    /// element (what the straight path would take) are printed for comparison.
    #[test]
    fn curved_interpolation_reproduces_linear_fields() {
        let (scene, files, volume) = one_round_hole();
        let render = RenderMesh::read_for(&scene, &files).unwrap_or_else(|e| panic!("{e}"));
        let mesh = QuadraticMesh::from_linear_curved(&volume, &scene).unwrap();
        let a = Matrix3::new(0.3, -0.1, 0.05, 0.2, 0.15, -0.25, 0.0, 0.4, -0.1);
        let b = Vector3::new(1e-3, -2e-3, 5e-4);
        let field = |p: &Point3<f64>| a * p.coords + b;
        let nodal: Vec<f64> = mesh.nodes.iter().flat_map(|p| field(p).iter().copied().collect::<Vec<_>>()).collect();
        let scale = render.vertices.iter().map(|p| field(p).norm()).fold(0.0, f64::max);
        let interp = QuadraticInterpolation::new(&volume, &mesh, &render.vertices).unwrap();
        let loc = VertexLocation::new(&volume, &render.vertices).unwrap();
        let (mut worst, mut worst_straight, mut in_curved): (f64, f64, usize) = (0.0, 0.0, 0);
        for (v, p) in render.vertices.iter().enumerate() {
            worst = worst.max((interp.value(v, &nodal) - field(p)).norm() / scale);
            let n10 = mesh.element_of(loc.nodes[v]).unwrap();
            if mesh.element_is_curved(&n10) {
                in_curved += 1;
                let w = p2::shape(&loc.weights[v]);
                let u = Vector3::from_fn(|c, _| skelbench_baselines::locate::interpolate(&n10, &w, |n| nodal[3 * n + c]));
                worst_straight = worst_straight.max((u - field(p)).norm() / scale);
            }
        }
        println!(
            "linear field at {} render vertices ({in_curved} in curved elements): error {worst:.1e} of its size by Newton's coordinates (bound 1e-12), {worst_straight:.1e} with the straight barycentrics; largest location distance {:.1e} m",
            render.vertices.len(),
            interp.max_distance
        );
        assert!(in_curved > 0 && worst < 1e-12 && interp.max_distance < 1e-9);
    }
}
