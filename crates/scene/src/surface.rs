//! Checks shared by every triangle-mesh reader: finite vertices, indices in range, triangles
//! of non-zero area.

use nalgebra::Point3;

/// Dimensionless area tolerance: a triangle whose doubled area `|(b - a) x (c - a)|` is at most
/// `DEGENERATE_AREA * d^2`, with `d` the diagonal of the mesh's bounding box (m), is degenerate.
pub const DEGENERATE_AREA: f64 = 1e-14;

/// What is wrong with a mesh, by item index.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Defect {
    NotFinite { vertex: usize },
    IndexOutOfRange { triangle: usize, corner: usize, index: usize },
    Degenerate { triangle: usize },
}

impl Defect {
    /// The field path (`vertices[3]`, `triangles[5][1]`) and a one-line description.
    pub(crate) fn describe(&self, vertices: usize) -> (String, String) {
        match *self {
            Defect::NotFinite { vertex } => (format!("vertices[{vertex}]"), "coordinates must be finite".to_owned()),
            Defect::IndexOutOfRange { triangle, corner, index } => (
                format!("triangles[{triangle}][{corner}]"),
                format!("vertex index {index} is out of range (the mesh has {vertices} vertices)"),
            ),
            Defect::Degenerate { triangle } => (
                format!("triangles[{triangle}]"),
                "degenerate triangle (repeated vertex or zero area)".to_owned(),
            ),
        }
    }
}

/// The diagonal (m) of the bounding box of `vertices` (0 for none).
pub(crate) fn diagonal(vertices: &[Point3<f64>]) -> f64 {
    if vertices.is_empty() {
        return 0.0;
    }
    let (mut lo, mut hi) = (vertices[0], vertices[0]);
    for v in vertices {
        lo = lo.inf(v);
        hi = hi.sup(v);
    }
    (hi - lo).norm()
}

pub(crate) fn check(vertices: &[Point3<f64>], triangles: &[[usize; 3]]) -> Result<(), Defect> {
    if let Some(vertex) = vertices.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
        return Err(Defect::NotFinite { vertex });
    }
    let d = diagonal(vertices);
    let area_tol = DEGENERATE_AREA * d * d;
    for (t, tri) in triangles.iter().enumerate() {
        for (corner, &index) in tri.iter().enumerate() {
            if index >= vertices.len() {
                return Err(Defect::IndexOutOfRange { triangle: t, corner, index });
            }
        }
        let [a, b, c] = tri.map(|i| vertices[i]);
        let doubled_area = (b - a).cross(&(c - a)).norm();
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || doubled_area <= area_tol {
            return Err(Defect::Degenerate { triangle: t });
        }
    }
    Ok(())
}
