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
//!
//! Curved (isoparametric) elements along round-hole walls ([`QuadraticMesh::from_linear_curved`]):
//! the linear mesh facets a round hole (its wall vertices lie on the cylinder, its edges are
//! chords). The midpoint node of every edge of a `holeK.wall` triangle is moved radially onto
//! the hole's cylinder `(x - x_c)^2 + (z - z_c)^2 = r^2` (y kept), and an element with a moved
//! node is mapped isoparametrically, `x(xi) = sum_a N_a(xi) x_a` on the reference coordinates
//! `xi = (l_1, l_2, l_3)` (Zienkiewicz and Taylor vol. 1, ch. 6 and 8; Ciarlet and Raviart 1972
//! for the interpolation of a curved boundary). Its Jacobian `J = sum_a x_a (grad_xi N_a)^T`
//! varies (`det J` is a cubic of `xi`), the gradients are `grad N_a = J^-T grad_xi N_a`, and
//! the stiffness integrand is rational: it is integrated by the collapsed (conical-product)
//! Gauss rule of [`CURVED_POINTS`]^3 points ([`collapsed_rule`]; Stroud, *Approximate
//! Calculation of Multiple Integrals*, 1971, sec. 2.7), exact for polynomials of degree
//! `2 CURVED_POINTS - 3` of `xi` (so for `det J` and for the whole integrand of a straight
//! element). Elements with all ten nodes at their straight positions keep the 4-point rule.
//! An element whose `det J <= 0` at a quadrature point is refused.

use std::collections::HashMap;
use std::sync::OnceLock;

use nalgebra::{Matrix3, Point3, SMatrix, Vector2, Vector3};
use skelbench_baselines::BaselineError;
use skelbench_scene::{HoleShape, Lame, Scene, VolumeMesh};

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
    /// Per tetrahedron, whether it is curved (a midpoint node moved off the straight edge onto
    /// a round hole's wall): its stiffness and interpolation take the isoparametric map.
    pub curved: Vec<bool>,
    /// Elements whose midpoints were kept straight because curving them would invert them
    /// (along a wall thinner than the elements, or a hole smaller than them).
    pub straightened: usize,
    edges: HashMap<(usize, usize), usize>,
    /// Per node, whether it was moved off its straight position.
    moved: Vec<bool>,
}

/// Relative tolerance (of the radius) within which a vertex of a hole-wall triangle lies on a
/// round hole's cylinder.
pub const CYLINDER_TOLERANCE: f64 = 1e-6;

/// Points per direction of the collapsed Gauss rule of curved elements.
pub const CURVED_POINTS: usize = 4;

/// Largest number of Newton iterations of the inverse isoparametric map.
pub const NEWTON_ITERATIONS: usize = 30;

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
        let curved = vec![false; tetrahedra.len()];
        let moved = vec![false; nodes.len()];
        QuadraticMesh { nodes, vertices: mesh.nodes.len(), tetrahedra, surfaces, curved, straightened: 0, edges, moved }
    }

    /// The quadratic mesh of `mesh` with curved elements along the round holes of `scene`: the
    /// midpoint node of every edge of a hole-wall triangle (surfaces `holeK.wall`) whose three
    /// vertices lie on a round hole's cylinder (within [`CYLINDER_TOLERANCE`] of its radius) is
    /// moved radially onto that cylinder, keeping y; every tetrahedron with a moved node is
    /// marked curved. Each triangle is matched to the hole whose cylinder its vertices lie on
    /// (hole `K` first); a triangle of a round hole's wall on no cylinder is refused
    /// (`MeshInvalid`, naming it), as is a curved element whose map is inverted at a corner or
    /// midpoint (checked again at every quadrature point by [`stiffness_curved`]).
    pub fn from_linear_curved(mesh: &VolumeMesh, scene: &Scene) -> Result<QuadraticMesh, BaselineError> {
        let mut q = QuadraticMesh::from_linear(mesh);
        let round: Vec<(usize, Vector2<f64>, f64)> = scene
            .solid
            .holes
            .iter()
            .enumerate()
            .filter_map(|(k, h)| match h.shape {
                HoleShape::Round { radius } => Some((k, h.center.coords, radius)),
                HoleShape::Square { .. } => None,
            })
            .collect();
        if round.is_empty() {
            return Ok(q);
        }
        let off = |p: &Point3<f64>, c: &Vector2<f64>, r: f64| ((p.x - c.x).hypot(p.z - c.y) - r).abs();
        let mut moves: Vec<(usize, Point3<f64>)> = Vec::new();
        for (name, tris) in &q.surfaces {
            let Some(k) = name.strip_prefix("hole").and_then(|n| n.strip_suffix(".wall")).and_then(|n| n.parse::<usize>().ok()) else {
                continue;
            };
            let named_round = round.iter().position(|h| h.0 == k);
            for (i, t) in tris.iter().enumerate() {
                let v = [t[0], t[1], t[2]].map(|n| q.nodes[n]);
                let on = |h: &(usize, Vector2<f64>, f64)| v.iter().all(|p| off(p, &h.1, h.2) <= CYLINDER_TOLERANCE * h.2);
                let hole = named_round.filter(|&j| on(&round[j])).or_else(|| round.iter().position(on));
                let Some(j) = hole else {
                    if let Some(j) = named_round {
                        let (_, c, r) = round[j];
                        let worst = v.iter().map(|p| off(p, &c, r)).fold(0.0, f64::max);
                        return Err(BaselineError::MeshInvalid {
                            file: mesh.path.clone(),
                            field: format!("surfaces.{name}[{i}]"),
                            message: format!(
                                "a vertex lies {worst:.3e} m off the cylinder of round hole {k} (radius {r} m, axis x = {}, z = {} m; tolerance {:.1e} m), so the wall cannot be curved",
                                c.x,
                                c.y,
                                CYLINDER_TOLERANCE * r
                            ),
                        });
                    }
                    continue;
                };
                let (_, c, r) = round[j];
                for m in &t[3..6] {
                    let p = q.nodes[*m];
                    let d = Vector2::new(p.x - c.x, p.z - c.y);
                    let rho = d.norm();
                    if !(rho > 0.0) {
                        continue;
                    }
                    let on_cylinder = Point3::new(c.x + r * d.x / rho, p.y, c.y + r * d.y / rho);
                    if (on_cylinder - p).norm() > 1e-12 * r {
                        moves.push((*m, on_cylinder));
                    }
                }
            }
        }
        for (m, p) in moves {
            if !q.moved[m] {
                q.nodes[m] = p;
                q.moved[m] = true;
            }
        }
        // An element that curving would invert (a sliver along a thin wall, or an element as
        // large as the hole) keeps its midpoints straight; its neighbours sharing them lose that
        // part of their curvature. Repeated until no element inverts.
        let inverted_at = |q: &QuadraticMesh, tet: &[usize; 10]| {
            let x = tet.map(|n| q.nodes[n]);
            NODE_BARYCENTRIC.iter().enumerate().map(|(a, l)| (a, jacobian(&x, l).determinant())).find(|(_, d)| !(*d > 0.0))
        };
        for _pass in 0..20 {
            let mut restored = 0;
            for t in 0..q.tetrahedra.len() {
                let tet = q.tetrahedra[t];
                if !tet[4..].iter().any(|&n| q.moved[n]) || inverted_at(&q, &tet).is_none() {
                    continue;
                }
                for (k, [a, b]) in EDGES.iter().enumerate() {
                    let m = tet[4 + k];
                    if q.moved[m] {
                        q.nodes[m] = nalgebra::center(&q.nodes[tet[*a]], &q.nodes[tet[*b]]);
                        q.moved[m] = false;
                        restored += 1;
                    }
                }
                q.straightened += 1;
            }
            if restored == 0 {
                break;
            }
        }
        for (t, tet) in q.tetrahedra.iter().enumerate() {
            q.curved[t] = tet[4..].iter().any(|&n| q.moved[n]);
            if q.curved[t] {
                if let Some((a, det)) = inverted_at(&q, tet) {
                    return Err(BaselineError::MeshInvalid {
                        file: mesh.path.clone(),
                        field: format!("tetrahedra[{t}]"),
                        message: format!("the curved element is inverted at its local node {a}: det J = {det:.3e} m^3 <= 0"),
                    });
                }
            }
        }
        Ok(q)
    }

    /// Whether node `n` was moved off its straight position.
    #[inline]
    pub fn node_is_moved(&self, n: usize) -> bool {
        self.moved[n]
    }

    /// Whether the element of nodes `n` (as [`QuadraticMesh::element_of`] gives) is curved.
    #[inline]
    pub fn element_is_curved(&self, n: &[usize; 10]) -> bool {
        n[4..].iter().any(|&m| self.moved[m])
    }

    /// Whether the boundary triangle `t` is curved.
    #[inline]
    pub fn triangle_is_curved(&self, t: &[usize; 6]) -> bool {
        t[3..].iter().any(|&m| self.moved[m])
    }

    /// Curved tetrahedra.
    pub fn curved_count(&self) -> usize {
        self.curved.iter().filter(|&&c| c).count()
    }

    /// The volume of the mesh (m^3): the straight tetrahedra's, plus `int det J` by the
    /// collapsed rule on the curved ones (exact: `det J` is a cubic).
    pub fn volume(&self) -> f64 {
        self.tetrahedra
            .iter()
            .zip(&self.curved)
            .map(|(t, &c)| {
                if c {
                    curved_volume(&t.map(|n| self.nodes[n]))
                } else {
                    barycentric_gradients(&[t[0], t[1], t[2], t[3]].map(|n| self.nodes[n])).map_or(0.0, |(v, _)| v)
                }
            })
            .sum()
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
            + self.curved.len()
            + self.moved.len()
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

/// Barycentric coordinates of the ten nodes of the reference tetrahedron, in local order.
pub const NODE_BARYCENTRIC: [[f64; 4]; 10] = [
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

/// The gradients of the barycentric coordinates with respect to the reference coordinates
/// `xi = (l_1, l_2, l_3)`.
const REFERENCE_BARYCENTRIC_GRADIENTS: [Vector3<f64>; 4] = [
    Vector3::new(-1.0, -1.0, -1.0),
    Vector3::new(1.0, 0.0, 0.0),
    Vector3::new(0.0, 1.0, 0.0),
    Vector3::new(0.0, 0.0, 1.0),
];

/// The gradients of the ten shape functions with respect to the reference coordinates
/// `xi = (l_1, l_2, l_3)` (`l_0 = 1 - xi_1 - xi_2 - xi_3`), at barycentric point `l`.
#[inline]
pub fn reference_gradients(l: &[f64; 4]) -> [Vector3<f64>; 10] {
    shape_gradients(l, &REFERENCE_BARYCENTRIC_GRADIENTS)
}

/// The isoparametric map of the element of nodes `x` at barycentric point `l`.
#[inline]
pub fn map(x: &[Point3<f64>; 10], l: &[f64; 4]) -> Point3<f64> {
    let n = shape(l);
    Point3::from(x.iter().zip(&n).fold(Vector3::zeros(), |acc, (p, w)| acc + p.coords * *w))
}

/// The Jacobian `J_ij = d x_i / d xi_j` of the isoparametric map of `x` at barycentric point
/// `l` (m per unit of reference coordinate).
#[inline]
pub fn jacobian(x: &[Point3<f64>; 10], l: &[f64; 4]) -> Matrix3<f64> {
    let g = reference_gradients(l);
    let mut j = Matrix3::zeros();
    for a in 0..10 {
        j += x[a].coords * g[a].transpose();
    }
    j
}

/// The collapsed (conical-product) Gauss rule of `n^3` points on the reference tetrahedron
/// `xi_1, xi_2, xi_3 >= 0, xi_1 + xi_2 + xi_3 <= 1`: `(barycentric point, weight)`, the weights
/// summing to its volume `1/6`. The cube `[0, 1]^3` of Gauss-Legendre points `(u, v, w)` maps
/// to `xi = (u, (1 - u) v, (1 - u)(1 - v) w)` (Duffy's map), of Jacobian `(1 - u)^2 (1 - v)`;
/// exact for polynomials of degree `2n - 3` of `xi` (Stroud 1971, sec. 2.7).
pub fn collapsed_rule(n: usize) -> Vec<([f64; 4], f64)> {
    let g: Vec<(f64, f64)> = skelbench_contact::quadrature::gauss_legendre(n).into_iter().map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w)).collect();
    let mut out = Vec::with_capacity(n * n * n);
    for &(u, wu) in &g {
        for &(v, wv) in &g {
            for &(w, ww) in &g {
                let xi = [u, (1.0 - u) * v, (1.0 - u) * (1.0 - v) * w];
                let weight = wu * wv * ww * (1.0 - u) * (1.0 - u) * (1.0 - v);
                out.push(([1.0 - xi[0] - xi[1] - xi[2], xi[0], xi[1], xi[2]], weight));
            }
        }
    }
    out
}

/// The collapsed rule of [`CURVED_POINTS`] points per direction, computed once.
pub fn curved_rule() -> &'static [([f64; 4], f64)] {
    static RULE: OnceLock<Vec<([f64; 4], f64)>> = OnceLock::new();
    RULE.get_or_init(|| collapsed_rule(CURVED_POINTS))
}

/// The volume `int det J` (m^3) of the isoparametric element of nodes `x`, by the collapsed
/// rule (exact: `det J` is a cubic of `xi`).
pub fn curved_volume(x: &[Point3<f64>; 10]) -> f64 {
    curved_rule().iter().map(|(l, w)| w * jacobian(x, l).determinant()).sum()
}

/// The element stiffness (N/m) of the isoparametric quadratic tetrahedron of nodes `x` (m, in
/// local order), by the collapsed rule of [`CURVED_POINTS`]^3 points: `K_ab = sum_q w_q det J
/// (lambda g_a g_b^T + mu g_b g_a^T + mu (g_a . g_b) I)` with `g_a = J^-T grad_xi N_a` at each
/// point. `Err` (the reason) if `det J <= 0` at a quadrature point.
pub fn stiffness_curved(x: &[Point3<f64>; 10], lame: Lame) -> Result<P2Stiffness, String> {
    let mut k = P2Stiffness::zeros();
    for (q, (l, w)) in curved_rule().iter().enumerate() {
        let gref = reference_gradients(l);
        let mut j = Matrix3::zeros();
        for a in 0..10 {
            j += x[a].coords * gref[a].transpose();
        }
        let det = j.determinant();
        let inv = if det > 0.0 { j.try_inverse() } else { None };
        let Some(inv) = inv else {
            return Err(format!(
                "det J = {det:.3e} m^3 <= 0 at quadrature point {q} (barycentric {:.3}, {:.3}, {:.3}, {:.3}): the curved element is inverted",
                l[0], l[1], l[2], l[3]
            ));
        };
        let it = inv.transpose();
        let gr = gref.map(|g| it * g);
        let wd = w * det;
        for a in 0..10 {
            for b in a..10 {
                let block = wd * (lame.lambda * gr[a] * gr[b].transpose()
                    + lame.mu * gr[b] * gr[a].transpose()
                    + Matrix3::identity() * (lame.mu * gr[a].dot(&gr[b])));
                let mut view = k.fixed_view_mut::<3, 3>(3 * a, 3 * b);
                view += block;
            }
        }
    }
    // The lower blocks by symmetry (K_ba = K_ab^T).
    for a in 0..10 {
        for b in 0..a {
            let block = k.fixed_view::<3, 3>(3 * b, 3 * a).transpose();
            k.fixed_view_mut::<3, 3>(3 * a, 3 * b).copy_from(&block);
        }
    }
    Ok(k)
}

/// The barycentric coordinates of `p` in the isoparametric element of nodes `x`, by Newton's
/// iteration on `x(xi) = p` from `start` (the straight element's barycentric coordinates);
/// `None` if it does not converge (to `1e-13` in `xi`) in [`NEWTON_ITERATIONS`] steps. The
/// point may lie outside the element (a coordinate below 0): the map is a polynomial.
pub fn reference_coordinates(x: &[Point3<f64>; 10], p: &Point3<f64>, start: &[f64; 4]) -> Option<[f64; 4]> {
    let mut xi = Vector3::new(start[1], start[2], start[3]);
    for _ in 0..NEWTON_ITERATIONS {
        let l = [1.0 - xi.x - xi.y - xi.z, xi.x, xi.y, xi.z];
        let r = map(x, &l) - p;
        let delta = jacobian(x, &l).lu().solve(&r)?;
        xi -= delta;
        if !(xi.iter().all(|v| v.is_finite()) && xi.amax() < 1e3) {
            return None;
        }
        if delta.amax() <= 1e-13 {
            return Some([1.0 - xi.x - xi.y - xi.z, xi.x, xi.y, xi.z]);
        }
    }
    None
}

/// The isoparametric map of the quadratic triangle of nodes `x` (vertices, then the midpoints
/// of `(0,1), (1,2), (2,0)`) at barycentric point `l`.
#[inline]
pub fn triangle_map(x: &[Point3<f64>; 6], l: &[f64; 3]) -> Point3<f64> {
    let n = triangle_shape(l);
    Point3::from(x.iter().zip(&n).fold(Vector3::zeros(), |acc, (p, w)| acc + p.coords * *w))
}

/// The cross product `dx/ds x dx/dt` of the tangents of the quadratic triangle `x` at
/// barycentric point `l`, on the parameters `s = l_1`, `t = l_2`: its direction is the normal
/// the vertex order gives (outward on the mesh's boundary), its length the area element per
/// unit parameter area (the reference triangle's area is `1/2`; for a straight triangle it is
/// `(x_1 - x_0) x (x_2 - x_0)`, twice the area times the unit normal).
#[inline]
pub fn triangle_tangent_cross(x: &[Point3<f64>; 6], l: &[f64; 3]) -> Vector3<f64> {
    // d l / d(s, t): l_0 -> (-1, -1), l_1 -> (1, 0), l_2 -> (0, 1).
    let d = [Vector2::new(-1.0, -1.0), Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0)];
    let g = [
        d[0] * (4.0 * l[0] - 1.0),
        d[1] * (4.0 * l[1] - 1.0),
        d[2] * (4.0 * l[2] - 1.0),
        (d[1] * l[0] + d[0] * l[1]) * 4.0,
        (d[2] * l[1] + d[1] * l[2]) * 4.0,
        (d[0] * l[2] + d[2] * l[0]) * 4.0,
    ];
    let (mut ts, mut tt) = (Vector3::zeros(), Vector3::zeros());
    for a in 0..6 {
        ts += x[a].coords * g[a].x;
        tt += x[a].coords * g[a].y;
    }
    ts.cross(&tt)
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

    /// The largest force of the stiffness `k` (30 x 30) of the P2 element of nodes `p` under the
    /// six rigid motions (unit translations and rotations), relative to `k`'s largest entry and
    /// the motion's largest nodal displacement: 0 for an exact element.
    fn rigid_motion_residual(k: &P2Stiffness, p: &[Point3<f64>; 10]) -> f64 {
        let scale = k.amax();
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
        worst_rigid
    }

    /// The relative error of the strain energy `u^T k u / 2` (J) of the quadratic field
    /// u = (x y, z^2, x z) (m, scaled by 10) at the nodes `p` of the element of vertices `x`,
    /// against its strain energy by the 4-point rule of the analytic gradient (the integrand
    /// is a polynomial of degree 2): 0 for an exact element.
    fn quadratic_field_energy_error(k: &P2Stiffness, x: &[Point3<f64>; 4], p: &[Point3<f64>; 10]) -> f64 {
        let field = |q: &Point3<f64>| Vector3::new(q.x * q.y, q.z * q.z, q.x * q.z) * 10.0;
        let grad = |q: &Point3<f64>| Matrix3::new(q.y, q.x, 0.0, 0.0, 0.0, 2.0 * q.z, q.z, 0.0, q.x) * 10.0;
        let mut u = SMatrix::<f64, 30, 1>::zeros();
        for (a, q) in p.iter().enumerate() {
            u.fixed_view_mut::<3, 1>(3 * a, 0).copy_from(&field(q));
        }
        let energy_fe = 0.5 * (u.transpose() * k * u)[(0, 0)];
        let (v, _) = barycentric_gradients(x).unwrap();
        let l = lame();
        let mut energy = 0.0;
        for b in degree2_points() {
            let q = Point3::from(x[0].coords * b[0] + x[1].coords * b[1] + x[2].coords * b[2] + x[3].coords * b[3]);
            let eps = 0.5 * (grad(&q) + grad(&q).transpose());
            energy += v / 4.0 * (l.mu * eps.norm_squared() + 0.5 * l.lambda * eps.trace().powi(2));
        }
        let rel = (energy_fe - energy).abs() / energy;
        rel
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
        let worst_rigid = rigid_motion_residual(&k, &p);
        let rel = quadratic_field_energy_error(&k, &x, &p);
        println!("P2 element: asymmetry {asym:.2e}, rigid-motion residual {worst_rigid:.2e}, quadratic-field energy error {rel:.2e} (bound 1e-9)");
        assert!(asym < 1e-12 && worst_rigid < 1e-9 && rel < 1e-9);
    }

    /// The shape functions interpolate the nodes (Kronecker) and sum to 1; bound 1e-14.
    #[test]
    fn shape_functions_are_nodal() {
        let pts = NODE_BARYCENTRIC;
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
    /// The collapsed rule of `CURVED_POINTS` points per direction integrates every monomial
    /// `xi_1^a xi_2^b xi_3^c` of degree up to `2 CURVED_POINTS - 3` exactly:
    /// `a! b! c! / (a + b + c + 3)!`; bound 1e-14 relative.
    #[test]
    fn collapsed_rule_integrates_monomials_exactly() {
        let rule = collapsed_rule(CURVED_POINTS);
        let fact = |n: u32| (1..=n).map(f64::from).product::<f64>();
        let top = 2 * CURVED_POINTS as u32 - 3;
        let mut worst: f64 = 0.0;
        for a in 0..=top {
            for b in 0..=top - a {
                for c in 0..=top - a - b {
                    let q: f64 = rule.iter().map(|(l, w)| w * l[1].powi(a as i32) * l[2].powi(b as i32) * l[3].powi(c as i32)).sum();
                    let exact = fact(a) * fact(b) * fact(c) / fact(a + b + c + 3);
                    worst = worst.max((q - exact).abs() / exact);
                }
            }
        }
        // One degree higher is not exact (the rule's degree is sharp).
        let d = top + 1;
        let q: f64 = rule.iter().map(|(l, w)| w * l[1].powi(d as i32)).sum();
        let miss = (q - fact(d) / fact(d + 3)).abs() / (fact(d) / fact(d + 3));
        println!("collapsed rule of {} points: worst monomial error {worst:.1e} up to degree {top} (bound 1e-14); degree {d}: {miss:.1e}", rule.len());
        assert!(worst < 1e-14);
    }

    /// The curved path (isoparametric map, collapsed rule), forced on a straight element: the
    /// same stiffness as the straight 4-point path (bound 1e-12 of the largest entry), symmetric,
    /// annihilating the rigid motions, and exact on the energy of a quadratic field (bound 1e-9).
    #[test]
    fn curved_path_is_exact_on_a_straight_element() {
        let x = tet();
        let p = nodes10(&x);
        let k = stiffness_curved(&p, lame()).unwrap();
        let k4 = stiffness(&x, lame()).unwrap();
        let scale = k.amax();
        let diff = (k - k4).amax() / scale;
        let asym = (k - k.transpose()).amax() / scale;
        let worst_rigid = rigid_motion_residual(&k, &p);
        let rel = quadratic_field_energy_error(&k, &x, &p);
        let (v, _) = barycentric_gradients(&x).unwrap();
        let vol = (curved_volume(&p) - v).abs() / v;
        println!(
            "curved path on a straight P2 element: against the 4-point path {diff:.2e}, asymmetry {asym:.2e}, rigid-motion residual {worst_rigid:.2e}, quadratic-field energy error {rel:.2e}, volume error {vol:.1e} (bounds 1e-12, 1e-12, 1e-9, 1e-9, 1e-12)"
        );
        assert!(diff < 1e-12 && asym < 1e-12 && worst_rigid < 1e-9 && rel < 1e-9 && vol < 1e-12);
    }

    /// A genuinely curved element (one edge bowed by a fifth of its length, another by a
    /// tenth): it annihilates the rigid motions (bound 1e-9 of the largest entry), reproduces
    /// the energy of every linear field exactly (the isoparametric patch test: `V W(eps)` with
    /// `V = int det J`; bound 1e-9), its volume by the rule is `int det J` exactly (bound 1e-12
    /// against a 12-point rule), Newton's inverse map recovers interior points' coordinates
    /// from the straight barycentrics (bound 1e-12), and an inverted element is refused.
    #[test]
    fn curved_element_passes_the_patch_test() {
        let x = tet();
        let mut p = nodes10(&x);
        // The midpoint of (0,1) bowed outward (-y, away from the other vertices), that of
        // (1,2) inward (towards vertex 0).
        p[4] += Vector3::new(0.0, -0.2 * (x[1] - x[0]).norm(), 0.0);
        p[5] += (x[0] - p[5]) * 0.1;
        let l = lame();
        let k = stiffness_curved(&p, l).unwrap();
        let scale = k.amax();
        let asym = (k - k.transpose()).amax() / scale;
        let worst_rigid = rigid_motion_residual(&k, &p);
        let vol = curved_volume(&p);
        let vol12: f64 = collapsed_rule(12).iter().map(|(b, w)| w * jacobian(&p, b).determinant()).sum();
        let (v4, _) = barycentric_gradients(&x).unwrap();
        let a = Matrix3::new(0.3, -0.1, 0.05, 0.2, 0.15, -0.25, 0.0, 0.4, -0.1) * 0.01;
        let mut u = SMatrix::<f64, 30, 1>::zeros();
        for (n, q) in p.iter().enumerate() {
            u.fixed_view_mut::<3, 1>(3 * n, 0).copy_from(&(a * q.coords + Vector3::new(1e-3, -2e-3, 5e-4)));
        }
        let energy_fe = 0.5 * (u.transpose() * k * u)[(0, 0)];
        let eps = 0.5 * (a + a.transpose());
        let energy = vol * (l.mu * eps.norm_squared() + 0.5 * l.lambda * eps.trace().powi(2));
        let rel = (energy_fe - energy).abs() / energy;
        let mut worst_newton: f64 = 0.0;
        for b in [[0.25, 0.25, 0.25, 0.25], [0.1, 0.6, 0.2, 0.1], [0.45, 0.45, 0.05, 0.05], [0.05, 0.1, 0.15, 0.7]] {
            let q = map(&p, &b);
            let start = skelbench_baselines::tet::barycentric(&x, &q).unwrap();
            let got = reference_coordinates(&p, &q, &start).unwrap();
            worst_newton = worst_newton.max((0..4).map(|i| (got[i] - b[i]).abs()).fold(0.0, f64::max));
        }
        println!(
            "curved P2 element (volume {:.3} of the straight one's): asymmetry {asym:.1e}, rigid-motion residual {worst_rigid:.1e}, linear-field energy error {rel:.1e} (bound 1e-9), volume against 1728 points {:.1e} (bound 1e-12), Newton inverse {worst_newton:.1e} (bound 1e-12)",
            vol / v4,
            (vol - vol12).abs() / vol
        );
        assert!(asym < 1e-12 && worst_rigid < 1e-9 && rel < 1e-9 && (vol - vol12).abs() < 1e-12 * vol && worst_newton < 1e-12);
        // Inverted: the midpoint of (0,1) pushed past the opposite face.
        let mut bad = nodes10(&x);
        bad[4] = Point3::from(x[2].coords * 1.5 + x[3].coords * 1.5 - x[0].coords * 2.0);
        let e = stiffness_curved(&bad, l).unwrap_err();
        println!("inverted element: {e}");
        assert!(e.contains("det J"));
    }

    fn round_hole_scene() -> (Scene, VolumeMesh) {
        let meshes = std::env::var_os("SKELBENCH_MESHES")
            .map(std::path::PathBuf::from)
            .unwrap_or_else(|| std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes"));
        let path = meshes.join("scenes/one_round_hole.toml");
        let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
        let files = skelbench_scene::SceneFiles::new(&path, &scene.name);
        let volume = VolumeMesh::read_for(&scene, &files, "7").unwrap_or_else(|e| panic!("{e}"));
        (scene, volume)
    }

    /// On `one_round_hole`'s 7 mm mesh: every midpoint of a hole-wall edge lies on the cylinder
    /// (bound 1e-12 of the radius) and every other midpoint at its straight position (exactly);
    /// the curved mesh's volume is closer to the box's minus the cylinder's than the straight
    /// mesh's (bound: ten times closer), and equals its boundary's `int x . n dA / 3` (the
    /// divergence theorem on the isoparametric triangles, the traction integral's normal and
    /// area element; bound 1e-12 relative), and the closed boundary's `int n dA` vanishes.
    #[test]
    fn curved_mesh_of_one_round_hole() {
        let (scene, volume) = round_hole_scene();
        let straight = QuadraticMesh::from_linear(&volume);
        let curved = QuadraticMesh::from_linear_curved(&volume, &scene).unwrap();
        let HoleShape::Round { radius } = scene.solid.holes[0].shape else { panic!("round hole expected") };
        let c = scene.solid.holes[0].center;
        let wall = curved.surface("hole0.wall");
        let mut on_wall = vec![false; curved.nodes.len()];
        let mut worst_wall: f64 = 0.0;
        for t in wall {
            for &m in &t[3..] {
                on_wall[m] = true;
                let p = curved.nodes[m];
                worst_wall = worst_wall.max(((p.x - c.x).hypot(p.z - c.y) - radius).abs() / radius);
            }
        }
        let mut worst_other: f64 = 0.0;
        let mut moved = 0;
        for (&(a, b), &m) in &curved.edges {
            if on_wall[m] {
                moved += usize::from(curved.node_is_moved(m));
                // y is kept.
                assert!((curved.nodes[m].y - straight.nodes[m].y).abs() <= 1e-15);
            } else {
                assert!(!curved.node_is_moved(m));
                worst_other = worst_other.max((curved.nodes[m] - nalgebra::center(&curved.nodes[a], &curved.nodes[b])).norm());
            }
        }
        let size = scene.solid.size;
        let exact = size.x * size.y * size.z - std::f64::consts::PI * radius * radius * size.y;
        let (vs, vc) = (straight.volume(), curved.volume());
        let (es, ec) = ((vs - exact) / exact, (vc - exact) / exact);
        // The divergence theorem on the boundary: int x . n dA = 3 V, int n dA = 0.
        let mut flux = 0.0;
        let mut normal = Vector3::zeros();
        let (mut wall_area, mut wall_area_straight) = (0.0, 0.0);
        for (name, tris) in &curved.surfaces {
            for t in tris {
                let x6 = t.map(|n| curved.nodes[n]);
                for (l, w) in triangle_degree5() {
                    let cr = triangle_tangent_cross(&x6, &l) * (0.5 * w);
                    flux += triangle_map(&x6, &l).coords.dot(&cr);
                    normal += cr;
                    if name == "hole0.wall" {
                        wall_area += cr.norm();
                    }
                }
                if name == "hole0.wall" {
                    wall_area_straight += 0.5 * (x6[1] - x6[0]).cross(&(x6[2] - x6[0])).norm();
                }
            }
        }
        let div = (flux / 3.0 - vc).abs() / vc;
        let lateral = 2.0 * std::f64::consts::PI * radius * size.y;
        println!(
            "one_round_hole h7: {moved} wall midpoints moved, {} of {} elements curved; wall midpoints off the cylinder {worst_wall:.1e} of the radius (bound 1e-12), other midpoints off straight {worst_other:.1e} m (bound 0)",
            curved.curved_count(),
            curved.tetrahedra.len()
        );
        println!(
            "volume: exact {exact:.9e} m^3, straight {vs:.9e} ({:+.3e} relative), curved {vc:.9e} ({:+.3e} relative; bound 10x closer); boundary flux / 3 against the curved volume {div:.1e} (bound 1e-12), int n dA {:.1e} m^2",
            es,
            ec,
            normal.norm()
        );
        println!(
            "hole wall area: exact {lateral:.6e} m^2, straight {:+.3e}, curved {:+.3e} relative",
            (wall_area_straight - lateral) / lateral,
            (wall_area - lateral) / lateral
        );
        assert!(moved > 0 && worst_wall < 1e-12 && worst_other == 0.0);
        assert!(ec.abs() * 10.0 < es.abs(), "curved {ec:e} straight {es:e}");
        assert!(div < 1e-12 && normal.norm() < 1e-12 * exact.powf(2.0 / 3.0));
        // The elements' curvedness follows the moved nodes.
        for (t, tet) in curved.tetrahedra.iter().enumerate() {
            assert_eq!(curved.curved[t], curved.element_is_curved(tet));
        }
    }
    /// A round hole's wall that does not lie on the scene's cylinder (here a scene whose hole
    /// is 1 mm wider than the mesh's) is refused, naming the triangle; a square hole's wall is
    /// left straight.
    #[test]
    fn a_wall_off_its_cylinder_is_refused() {
        let (scene, volume) = round_hole_scene();
        let mut wider = scene.clone();
        wider.solid.holes[0].shape = HoleShape::Round { radius: 0.019 };
        let e = QuadraticMesh::from_linear_curved(&volume, &wider).unwrap_err();
        println!("{e}");
        assert!(matches!(&e, BaselineError::MeshInvalid { field, .. } if field.starts_with("surfaces.hole0.wall[")));
        let mut square = scene.clone();
        square.solid.holes[0].shape = HoleShape::Square { side: 0.036 };
        let q = QuadraticMesh::from_linear_curved(&volume, &square).unwrap();
        assert_eq!(q.curved_count(), 0);
    }
}
