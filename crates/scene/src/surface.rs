//! Checks shared by every triangle-mesh reader: finite vertices, indices in range, triangles
//! of non-zero area; and, for the render mesh, a closed, consistently and outward oriented
//! surface ([`check_closed`]).

use std::collections::HashMap;

use nalgebra::Point3;

/// Largest coordinate magnitude (m) a mesh vertex may have: the scene files' bound on any value
/// (`crate::validate::MAX_MAGNITUDE`), so that squared lengths and areas stay finite.
pub const MAX_COORDINATE: f64 = crate::validate::MAX_MAGNITUDE;

/// Dimensionless area tolerance: a triangle whose doubled area `|(b - a) x (c - a)|` is at most
/// `DEGENERATE_AREA * d^2`, with `d` the diagonal of the mesh's bounding box (m), is degenerate.
pub const DEGENERATE_AREA: f64 = 1e-14;

/// What is wrong with a mesh, by item index.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Defect {
    NotFinite { vertex: usize },
    IndexOutOfRange { triangle: usize, corner: usize, index: usize },
    Degenerate { triangle: usize },
    /// An edge of only one triangle: the surface has a hole.
    OpenEdge { triangle: usize, a: usize, b: usize },
    /// An edge of three or more triangles.
    NonManifoldEdge { triangle: usize, a: usize, b: usize, count: usize },
    /// A triangle whose orientation disagrees with `conflicts` of its neighbours (an inverted,
    /// inward-facing triangle).
    Inverted { triangle: usize, conflicts: usize },
    /// Consistently oriented, but the enclosed volume is not positive: every triangle faces in.
    InsideOut { volume: f64 },
}

impl Defect {
    /// The field path (`vertices[3]`, `triangles[5][1]`) and a one-line description.
    pub(crate) fn describe(&self, vertices: usize) -> (String, String) {
        match *self {
            Defect::NotFinite { vertex } => (
                format!("vertices[{vertex}]"),
                "coordinates must be finite and at most 1e12 m in magnitude".to_owned(),
            ),
            Defect::IndexOutOfRange { triangle, corner, index } => (
                format!("triangles[{triangle}][{corner}]"),
                format!("vertex index {index} is out of range (the mesh has {vertices} vertices)"),
            ),
            Defect::Degenerate { triangle } => (
                format!("triangles[{triangle}]"),
                "degenerate triangle (repeated vertex or zero area)".to_owned(),
            ),
            Defect::OpenEdge { triangle, a, b } => (
                format!("triangles[{triangle}]"),
                format!("open surface: its edge ({a}, {b}) belongs to no other triangle; a render mesh is a closed surface"),
            ),
            Defect::NonManifoldEdge { triangle, a, b, count } => (
                format!("triangles[{triangle}]"),
                format!("non-manifold edge ({a}, {b}): shared by {count} triangles; each edge of a closed surface has exactly 2"),
            ),
            Defect::Inverted { triangle, conflicts } => (
                format!("triangles[{triangle}]"),
                format!(
                    "inverted triangle: its orientation disagrees with {conflicts} of its 3 neighbours; triangles are counter-clockwise seen from outside"
                ),
            ),
            Defect::InsideOut { volume } => (
                "triangles".to_owned(),
                format!(
                    "inside out: the surface encloses a volume of {volume:e} m^3 <= 0, so its normals point into the solid; triangles are counter-clockwise seen from outside"
                ),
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
    if let Some(vertex) = vertices.iter().position(|v| !v.iter().all(|x| x.abs() <= MAX_COORDINATE)) {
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

/// A closed, orientable, outward-facing surface: every edge in exactly two triangles that
/// traverse it in opposite directions, and a positive enclosed volume. Runs after [`check`]
/// (indices in range). Reports the first open or non-manifold edge in triangle order, then the
/// triangle that disagrees with most of its neighbours, then an inside-out surface.
pub(crate) fn check_closed(vertices: &[Point3<f64>], triangles: &[[usize; 3]]) -> Result<(), Defect> {
    let edges = |t: &[usize; 3]| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])];
    let mut directed: HashMap<(usize, usize), usize> = HashMap::with_capacity(3 * triangles.len());
    for t in triangles {
        for e in edges(t) {
            *directed.entry(e).or_insert(0) += 1;
        }
    }
    let count = |a: usize, b: usize| directed.get(&(a, b)).copied().unwrap_or(0);
    for (i, t) in triangles.iter().enumerate() {
        for (a, b) in edges(t) {
            let shared = count(a, b) + count(b, a);
            if shared == 1 {
                return Err(Defect::OpenEdge { triangle: i, a, b });
            }
            if shared > 2 {
                return Err(Defect::NonManifoldEdge { triangle: i, a, b, count: shared });
            }
        }
    }
    // each edge is now in exactly two triangles; a consistent pair runs it both ways
    let mut worst: Option<(usize, usize)> = None;
    for (i, t) in triangles.iter().enumerate() {
        let conflicts = edges(t).iter().filter(|&&(a, b)| count(a, b) > 1).count();
        if conflicts > 0 && worst.is_none_or(|(_, c)| conflicts > c) {
            worst = Some((i, conflicts));
        }
    }
    if let Some((triangle, conflicts)) = worst {
        return Err(Defect::Inverted { triangle, conflicts });
    }
    let volume: f64 = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i].coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    if !(volume > 0.0) {
        return Err(Defect::InsideOut { volume });
    }
    Ok(())
}
