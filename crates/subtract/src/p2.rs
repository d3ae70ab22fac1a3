//! Quadratic (10-node) tetrahedra of isotropic linear elasticity on the reference pipeline's
//! linear volume meshes.
//!
//! Each tetrahedron of the `tet4` mesh gets a node at the midpoint of each of its six edges,
//! shared with its neighbours (straight-sided P2, "serendipity" of nothing: the full quadratic
//! space). In barycentric coordinates `l_0..l_3` the shape functions are
//! `N_a = l_a (2 l_a - 1)` at the vertices and `N_ab = 4 l_a l_b` at the edge midpoints, so
//! `grad N_a = (4 l_a - 1) grad l_a` and `grad N_ab = 4 (l_a grad l_b + l_b grad l_a)` with the
//! constant `grad l_a` of the straight tetrahedron (Zienkiewicz and Taylor, *The Finite Element
//! Method*, vol. 1, ch. 8; Hughes, *The Finite Element Method*, sec. 3.7).
//!
//! The element stiffness (N/m) is `K_ab = int_T (lambda g_a g_b^T + mu g_b g_a^T +
//! mu (g_a . g_b) I) dV` with `g_a = grad N_a` (1/m), the same block as the linear element's
//! (`skelbench_baselines::tet`); its integrand is a polynomial of degree 2, integrated exactly
//! by the 4-point rule with barycentric points `(alpha, beta, beta, beta)` and permutations,
//! `alpha = (5 + 3 sqrt 5) / 20`, `beta = (5 - sqrt 5) / 20`, weights `V / 4` (Keast 1986;
//! Zienkiewicz and Taylor table 6.4). Quadratic elements do not lock at `nu = 0.47`: the
//! project's locking study (`reports/locking/`) measures P2 converging at order 3.0-3.6 in the
//! energy up to `nu = 0.499`, where linear elements fall to 1.7.
//!
//! Local node order: vertices `0..4`, then the edges `(0,1), (1,2), (0,2), (0,3), (1,3), (2,3)`.

use std::collections::HashMap;

use nalgebra::{Matrix3, Point3, SMatrix, Vector3};
use skelbench_scene::{Lame, VolumeMesh};

/// The six edges of a tetrahedron, in local node order `4..10`.
pub const EDGES: [[usize; 2]; 6] = [[0, 1], [1, 2], [0, 2], [0, 3], [1, 3], [2, 3]];

/// The 30x30 element stiffness (N/m), dof order `(node 0: x, y, z), (node 1: ...)`.
pub type P2Stiffness = SMatrix<f64, 30, 30>;

/// A quadratic tetrahedral mesh made from a linear one.
#[derive(Debug, Clone)]
pub struct QuadraticMesh {
    /// Node positions (m): the linear mesh's nodes first, in their order, then the edge
    /// midpoints.
    pub nodes: Vec<Point3<f64>>,
    /// Nodes of the linear mesh.
    pub vertices: usize,
    /// The ten nodes of each tetrahedron, in the local order of the module.
    pub tetrahedra: Vec<[usize; 10]>,
    /// Boundary triangles by surface name: vertices `0..3` (outward normal by their order, as
    /// in the linear mesh), then the midpoints of the edges `(0,1), (1,2), (2,0)`.
    pub surfaces: Vec<(String, Vec<[usize; 6]>)>,
    edges: HashMap<(usize, usize), usize>,
}

fn key(a: usize, b: usize) -> (usize, usize) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

impl QuadraticMesh {
    /// The quadratic mesh of `mesh`: one midpoint node per edge.
    pub fn from_linear(mesh: &VolumeMesh) -> QuadraticMesh {
        let mut nodes = mesh.nodes.clone();
        let mut edges: HashMap<(usize, usize), usize> = HashMap::with_capacity(mesh.tetrahedra.len() * 2);
        let mut midpoint = |a: usize, b: usize, nodes: &mut Vec<Point3<f64>>| -> usize {
            *edges.entry(key(a, b)).or_insert_with(|| {
                nodes.push(nalgebra::center(&mesh.nodes[a], &mesh.nodes[b]));
                nodes.len() - 1
            })
        };
        let mut tetrahedra = Vec::with_capacity(mesh.tetrahedra.len());
        for t in &mesh.tetrahedra {
            let mut n = [0usize; 10];
            n[..4].copy_from_slice(t);
            for (k, [a, b]) in EDGES.iter().enumerate() {
                n[4 + k] = midpoint(t[*a], t[*b], &mut nodes);
            }
            tetrahedra.push(n);
        }
        let mut surfaces = Vec::new();
        for (name, tris) in &mesh.surfaces {
            let mut out = Vec::with_capacity(tris.len());
            for t in tris {
                let m = [midpoint(t[0], t[1], &mut nodes), midpoint(t[1], t[2], &mut nodes), midpoint(t[2], t[0], &mut nodes)];
                out.push([t[0], t[1], t[2], m[0], m[1], m[2]]);
            }
            surfaces.push((name.clone(), out));
        }
        QuadraticMesh { nodes, vertices: mesh.nodes.len(), tetrahedra, surfaces, edges }
    }

    /// The midpoint node of the edge `(a, b)` of the linear mesh, if it is an edge.
    pub fn midpoint(&self, a: usize, b: usize) -> Option<usize> {
        self.edges.get(&key(a, b)).copied()
    }

    /// The ten nodes of the tetrahedron with vertices `v` (an element of the linear mesh).
    pub fn element_of(&self, v: [usize; 4]) -> Option<[usize; 10]> {
        let mut n = [0usize; 10];
        n[..4].copy_from_slice(&v);
        for (k, [a, b]) in EDGES.iter().enumerate() {
            n[4 + k] = self.midpoint(v[*a], v[*b])?;
        }
        Some(n)
    }

    /// The triangles of surface `name`.
    pub fn surface(&self, name: &str) -> &[[usize; 6]] {
        self.surfaces.iter().find(|(n, _)| n == name).map_or(&[], |(_, t)| t.as_slice())
    }

    /// Every node of the surfaces `names` (vertices and midpoints), sorted, without repeats.
    pub fn surface_nodes<'a>(&self, names: impl IntoIterator<Item = &'a str>) -> Vec<usize> {
        let mut out: Vec<usize> = names.into_iter().flat_map(|n| self.surface(n).iter().flatten().copied()).collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * 24
            + self.tetrahedra.len() * 80
            + self.surfaces.iter().map(|(_, t)| t.len() * 48).sum::<usize>()
            + self.edges.len() * 32
    }
}

/// The ten shape functions at barycentric coordinates `l`.
#[inline]
pub fn shape(l: &[f64; 4]) -> [f64; 10] {
    let mut n = [0.0; 10];
    for a in 0..4 {
        n[a] = l[a] * (2.0 * l[a] - 1.0);
    }
    for (k, [a, b]) in EDGES.iter().enumerate() {
        n[4 + k] = 4.0 * l[*a] * l[*b];
    }
    n
}

/// The six shape functions of the quadratic triangle at barycentric coordinates `l`: vertices,
/// then the midpoints of `(0,1), (1,2), (2,0)`.
#[inline]
pub fn triangle_shape(l: &[f64; 3]) -> [f64; 6] {
    [
        l[0] * (2.0 * l[0] - 1.0),
        l[1] * (2.0 * l[1] - 1.0),
        l[2] * (2.0 * l[2] - 1.0),
        4.0 * l[0] * l[1],
        4.0 * l[1] * l[2],
        4.0 * l[2] * l[0],
    ]
}

/// Volume (m^3) and the constant barycentric gradients (1/m) of the straight tetrahedron with
/// vertices `x`; `None` if it is degenerate or negatively oriented.
pub fn barycentric_gradients(x: &[Point3<f64>; 4]) -> Option<(f64, [Vector3<f64>; 4])> {
    skelbench_baselines::tet::gradients(x)
}

/// The 4-point rule of degree 2 on the tetrahedron: barycentric points (weights `1/4` of the
/// volume each).
pub fn degree2_points() -> [[f64; 4]; 4] {
    let a = (5.0 + 3.0 * 5f64.sqrt()) / 20.0;
    let b = (5.0 - 5f64.sqrt()) / 20.0;
    [[a, b, b, b], [b, a, b, b], [b, b, a, b], [b, b, b, a]]
}

/// The shape-function gradients (1/m) at barycentric point `l` of a straight tetrahedron with
/// barycentric gradients `g`.
#[inline]
pub fn shape_gradients(l: &[f64; 4], g: &[Vector3<f64>; 4]) -> [Vector3<f64>; 10] {
    let mut out = [Vector3::zeros(); 10];
    for a in 0..4 {
        out[a] = g[a] * (4.0 * l[a] - 1.0);
    }
    for (k, [a, b]) in EDGES.iter().enumerate() {
        out[4 + k] = (g[*b] * l[*a] + g[*a] * l[*b]) * 4.0;
    }
    out
}

/// The element stiffness of the straight quadratic tetrahedron with vertices `x` (m); `None`
/// if degenerate or inverted.
pub fn stiffness(x: &[Point3<f64>; 4], lame: Lame) -> Option<P2Stiffness> {
    let (v, g) = barycentric_gradients(x)?;
    let mut k = P2Stiffness::zeros();
    for l in degree2_points() {
        let gr = shape_gradients(&l, &g);
        let w = v / 4.0;
        for a in 0..10 {
            for b in 0..10 {
                let block = w * (lame.lambda * gr[a] * gr[b].transpose()
                    + lame.mu * gr[b] * gr[a].transpose()
                    + Matrix3::identity() * (lame.mu * gr[a].dot(&gr[b])));
                let mut view = k.fixed_view_mut::<3, 3>(3 * a, 3 * b);
                view += block;
            }
        }
    }
    Some(k)
}

/// The 7-point rule of degree 5 on the triangle (Radon 1948; Zienkiewicz and Taylor table 6.3):
/// `(barycentric point, weight as a fraction of the area)`.
pub fn triangle_degree5() -> [([f64; 3], f64); 7] {
    let s = 15f64.sqrt();
    let a1 = (6.0 - s) / 21.0;
    let b1 = 1.0 - 2.0 * a1;
    let w1 = (155.0 - s) / 1200.0;
    let a2 = (6.0 + s) / 21.0;
    let b2 = 1.0 - 2.0 * a2;
    let w2 = (155.0 + s) / 1200.0;
    let c = 1.0 / 3.0;
    [
        ([c, c, c], 9.0 / 40.0),
        ([b1, a1, a1], w1),
        ([a1, b1, a1], w1),
        ([a1, a1, b1], w1),
        ([b2, a2, a2], w2),
        ([a2, b2, a2], w2),
        ([a2, a2, b2], w2),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use skelbench_scene::Material;

    fn lame() -> Lame {
        Lame::from(Material { young: 3.0e6, poisson: 0.47, density: 1000.0 })
    }

    fn tet() -> [Point3<f64>; 4] {
        [Point3::new(0.0, 0.0, 0.0), Point3::new(0.011, 0.001, 0.0), Point3::new(0.002, 0.009, 0.001), Point3::new(0.001, 0.002, 0.012)]
    }

    fn nodes10(x: &[Point3<f64>; 4]) -> [Point3<f64>; 10] {
        let mut p = [Point3::origin(); 10];
        p[..4].copy_from_slice(x);
        for (k, [a, b]) in EDGES.iter().enumerate() {
            p[4 + k] = nalgebra::center(&x[*a], &x[*b]);
        }
        p
    }

    /// Bound 1e-9 of the largest entry: the element stiffness is symmetric, annihilates the six
    /// rigid motions, and gives the exact strain energy of a quadratic displacement field
    /// (which P2 represents exactly), computed independently at the quadrature points.
    #[test]
    fn element_stiffness_is_exact_on_quadratic_fields() {
        let x = tet();
        let k = stiffness(&x, lame()).unwrap();
        let scale = k.amax();
        let asym = (k - k.transpose()).amax() / scale;
        let p = nodes10(&x);
        let mut worst_rigid: f64 = 0.0;
        for m in 0..6 {
            let mut u = SMatrix::<f64, 30, 1>::zeros();
            for (a, q) in p.iter().enumerate() {
                let v = match m {
                    0..=2 => Vector3::ith(m, 1.0),
                    _ => Vector3::ith(m - 3, 1.0).cross(&q.coords),
                };
                u.fixed_view_mut::<3, 1>(3 * a, 0).copy_from(&v);
            }
            worst_rigid = worst_rigid.max((k * u).amax() / scale / u.amax());
        }
        // u = (x y, z^2, x z) (m, scaled): strain energy by the 4-point rule of the analytic
        // gradient (the integrand is a polynomial of degree 2).
        let field = |q: &Point3<f64>| Vector3::new(q.x * q.y, q.z * q.z, q.x * q.z) * 10.0;
        let grad = |q: &Point3<f64>| Matrix3::new(q.y, q.x, 0.0, 0.0, 0.0, 2.0 * q.z, q.z, 0.0, q.x) * 10.0;
        let mut u = SMatrix::<f64, 30, 1>::zeros();
        for (a, q) in p.iter().enumerate() {
            u.fixed_view_mut::<3, 1>(3 * a, 0).copy_from(&field(q));
        }
        let energy_fe = 0.5 * (u.transpose() * k * u)[(0, 0)];
        let (v, _) = barycentric_gradients(&x).unwrap();
        let l = lame();
        let mut energy = 0.0;
        for b in degree2_points() {
            let q = Point3::from(x[0].coords * b[0] + x[1].coords * b[1] + x[2].coords * b[2] + x[3].coords * b[3]);
            let eps = 0.5 * (grad(&q) + grad(&q).transpose());
            energy += v / 4.0 * (l.mu * eps.norm_squared() + 0.5 * l.lambda * eps.trace().powi(2));
        }
        let rel = (energy_fe - energy).abs() / energy;
        println!("P2 element: asymmetry {asym:.2e}, rigid-motion residual {worst_rigid:.2e}, quadratic-field energy error {rel:.2e} (bound 1e-9)");
        assert!(asym < 1e-12 && worst_rigid < 1e-9 && rel < 1e-9);
    }

    /// The shape functions interpolate the nodes (Kronecker) and sum to 1; bound 1e-14.
    #[test]
    fn shape_functions_are_nodal() {
        let pts: [[f64; 4]; 10] = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [0.5, 0.5, 0.0, 0.0],
            [0.0, 0.5, 0.5, 0.0],
            [0.5, 0.0, 0.5, 0.0],
            [0.5, 0.0, 0.0, 0.5],
            [0.0, 0.5, 0.0, 0.5],
            [0.0, 0.0, 0.5, 0.5],
        ];
        let mut worst: f64 = 0.0;
        for (i, l) in pts.iter().enumerate() {
            let n = shape(l);
            for (j, v) in n.iter().enumerate() {
                worst = worst.max((v - if i == j { 1.0 } else { 0.0 }).abs());
            }
        }
        let s: f64 = shape(&[0.1, 0.2, 0.3, 0.4]).iter().sum();
        let t: f64 = triangle_shape(&[0.2, 0.3, 0.5]).iter().sum();
        println!("P2 shape functions: Kronecker error {worst:.1e}, partition of unity {:.1e}, {:.1e}", (s - 1.0).abs(), (t - 1.0).abs());
        assert!(worst < 1e-14 && (s - 1.0).abs() < 1e-14 && (t - 1.0).abs() < 1e-14);
        let w: f64 = triangle_degree5().iter().map(|(_, w)| w).sum();
        assert!((w - 1.0).abs() < 1e-14);
        // Degree 5 exactness: int l0^5 dA / A = 2 * 5! / 7! = 1/21.
        let q: f64 = triangle_degree5().iter().map(|(l, w)| w * l[0].powi(5)).sum();
        println!("triangle rule: int l0^5 = {q:.15} (exact 1/21, error {:.1e})", (q - 1.0 / 21.0).abs());
        assert!((q - 1.0 / 21.0).abs() < 1e-14);
    }
}
