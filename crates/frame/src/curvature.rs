//! Per-vertex curvature: the height function of the watershed segmentation (paper section 2.3,
//! after Mangan and Whitaker 1999, who use the curvature as the height).

use nalgebra::Point3;

use crate::topology::Topology;

/// The discrete absolute mean curvature of every vertex (1/m):
///
/// `kappa(v) = (1 / A_v) sum_{edges e at v} |beta_e| |e| / 2`,
///
/// with `beta_e` the dihedral angle across `e` (rad), `|e|` its length (m) and `A_v` a third of
/// the area of the triangles at `v` (m^2). This is the magnitude form of the edge-based
/// discrete mean curvature (Meyer, Desbrun, Schroeder and Barr 2003, "Discrete
/// differential-geometry operators", section 5; Cohen-Steiner and Morvan 2003): 0 on flat
/// faces, about `1/R` on a cylinder of radius `R` (twice the mean curvature), and of order
/// `beta / h` on a sharp edge of mesh size `h`.
pub fn vertex_curvature(vertices: &[Point3<f64>], topo: &Topology) -> Vec<f64> {
    let n = vertices.len();
    let mut sum = vec![0.0; n];
    for e in &topo.edges {
        let [a, b] = e.vertices;
        let w = 0.5 * topo.dihedral(e).abs() * (vertices[b] - vertices[a]).norm();
        sum[a] += w;
        sum[b] += w;
    }
    (0..n)
        .map(|v| {
            let area: f64 = topo.incident(v).iter().map(|&t| topo.areas[t]).sum::<f64>() / 3.0;
            if area > 0.0 { sum[v] / area } else { 0.0 }
        })
        .collect()
}
