//! Geometry queries on a scene: point and segment classification, distances to hole walls,
//! wall thicknesses and clamped faces.
//!
//! The material is the closed set `[0, Lx] x [0, Ly] x [0, Lz]` minus the open interiors of the
//! holes. Holes are prisms along y spanning the whole box, so every hole test works in the x-z
//! projection and is exact for squares and circles. Classification is done up to the length
//! tolerance `GEOMETRY_TOLERANCE * max(Lx, Ly, Lz)` (m), see [`Scene::length_tolerance`]: a
//! point within that distance of the material counts as material.

use nalgebra::{Point2, Point3, Vector3};
use serde::Serialize;

use crate::face::Face;
use crate::scene::{Hole, HoleShape, Scene};

/// Dimensionless geometric tolerance; multiplied by the largest box side (m) it gives the
/// length tolerance of every classification query.
pub const GEOMETRY_TOLERANCE: f64 = 1e-9;

/// The axis-aligned extent of a hole in the x-z plane (m): `x = [cx - w, cx + w]`,
/// `z = [cz - w, cz + w]`, with `w = side / 2` (square) or `w = radius` (round).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HoleExtent {
    /// `[x_min, x_max]` (m).
    pub x: [f64; 2],
    /// `[z_min, z_max]` (m).
    pub z: [f64; 2],
}

/// The distance (m) from a point to the wall of the nearest hole, measured in the x-z plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HoleWallDistance {
    /// Index of the nearest hole in scene order.
    pub hole: usize,
    /// Unsigned distance to that hole's wall (m).
    pub distance: f64,
}

/// One side of a wall: a box face or a hole.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum WallSide {
    /// A box face.
    Face(Face),
    /// A hole, by index in scene order.
    Hole(usize),
}

/// A wall of material between a hole and a box face, or between two holes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Wall {
    /// Its thickness (m): the gap as SCHEMA.md's geometry rules define it.
    pub thickness: f64,
    /// The two things it separates (the first is always a hole).
    pub between: [WallSide; 2],
}

impl Hole {
    /// Half width `w` (m): `side / 2` for a square, `radius` for a round hole.
    pub fn half_width(&self) -> f64 {
        match self.shape {
            HoleShape::Square { side } => 0.5 * side,
            HoleShape::Round { radius } => radius,
        }
    }

    /// The hole's extent in the x-z plane (m).
    pub fn extent(&self) -> HoleExtent {
        let w = self.half_width();
        HoleExtent {
            x: [self.center.x - w, self.center.x + w],
            z: [self.center.y - w, self.center.y + w],
        }
    }

    /// The wall thicknesses (m) between the hole's extent and the faces `x0`, `x1`, `bottom`,
    /// `top` of a box of size `size`: `cx - w`, `Lx - (cx + w)`, `cz - w`, `Lz - (cz + w)`.
    /// A value <= 0 means the hole cuts that face.
    pub fn face_gaps(&self, size: &Vector3<f64>) -> [(Face, f64); 4] {
        let e = self.extent();
        [
            (Face::X0, e.x[0]),
            (Face::X1, size.x - e.x[1]),
            (Face::Bottom, e.z[0]),
            (Face::Top, size.z - e.z[1]),
        ]
    }

    /// Signed distance (m) in the x-z plane from `(x, z)` to the hole's wall: negative inside the
    /// hole, zero on the wall, positive in the surrounding material (exact Euclidean distance
    /// for both shapes).
    pub fn signed_distance(&self, q: Point2<f64>) -> f64 {
        let d = q - self.center;
        match self.shape {
            HoleShape::Round { radius } => d.norm() - radius,
            HoleShape::Square { side } => {
                let w = 0.5 * side;
                let (ox, oz) = (d.x.abs() - w, d.y.abs() - w);
                let outside = (ox.max(0.0).powi(2) + oz.max(0.0).powi(2)).sqrt();
                outside + ox.max(oz).min(0.0)
            }
        }
    }

    /// The gap (m) between two holes as SCHEMA.md defines it; <= 0 means they overlap.
    ///
    /// square-square: the larger of the x and z gaps of the extents, or the distance between
    /// the rectangles when both gaps are positive; round-round: centre distance minus both radii;
    /// square-round: distance from the circle's centre to the square minus the radius.
    pub fn gap_to(&self, other: &Hole) -> f64 {
        match (self.shape, other.shape) {
            (HoleShape::Square { .. }, HoleShape::Square { .. }) => {
                let (a, b) = (self.extent(), other.extent());
                let gx = (b.x[0] - a.x[1]).max(a.x[0] - b.x[1]);
                let gz = (b.z[0] - a.z[1]).max(a.z[0] - b.z[1]);
                if gx > 0.0 && gz > 0.0 { gx.hypot(gz) } else { gx.max(gz) }
            }
            (HoleShape::Round { radius: ra }, HoleShape::Round { radius: rb }) => {
                (self.center - other.center).norm() - ra - rb
            }
            (HoleShape::Square { .. }, HoleShape::Round { radius }) => {
                self.signed_distance(other.center).max(0.0) - radius
            }
            (HoleShape::Round { radius }, HoleShape::Square { .. }) => {
                other.signed_distance(self.center).max(0.0) - radius
            }
        }
    }

    /// Whether the x-z segment from `a` to `b` enters the hole's interior deeper than `tol` (m).
    /// Exact for both shapes: slab clipping for a square, closest point for a circle.
    pub fn segment_enters(&self, a: Point2<f64>, b: Point2<f64>, tol: f64) -> bool {
        match self.shape {
            HoleShape::Round { radius } => {
                let ab = b - a;
                let len2 = ab.norm_squared();
                let t = if len2 > 0.0 { ((self.center - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
                ((a + ab * t) - self.center).norm() < radius - tol
            }
            HoleShape::Square { side } => {
                // The set of t in [0, 1] where a + t (b - a) lies strictly inside the square
                // shrunk by tol: the intersection of one open interval per axis.
                let w = 0.5 * side - tol;
                if w <= 0.0 {
                    return false;
                }
                let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
                for (p, q, c) in [(a.x, b.x, self.center.x), (a.y, b.y, self.center.y)] {
                    let d = q - p;
                    if d == 0.0 {
                        if (p - c).abs() >= w {
                            return false;
                        }
                    } else {
                        let (t0, t1) = ((c - w - p) / d, (c + w - p) / d);
                        lo = lo.max(t0.min(t1));
                        hi = hi.min(t0.max(t1));
                    }
                }
                lo < hi && lo < 1.0 && hi > 0.0
            }
        }
    }
}

fn xz(p: &Point3<f64>) -> Point2<f64> {
    Point2::new(p.x, p.z)
}

impl Scene {
    /// The length tolerance of geometry queries (m): `GEOMETRY_TOLERANCE * max(Lx, Ly, Lz)`.
    pub fn length_tolerance(&self) -> f64 {
        GEOMETRY_TOLERANCE * self.solid.size.max()
    }

    /// The extent of hole `i` in the x-z plane (m). Panics if `i` is out of range.
    pub fn hole_extent(&self, i: usize) -> HoleExtent {
        self.solid.holes[i].extent()
    }

    /// Whether `p` (m) lies in the box, up to [`Scene::length_tolerance`].
    pub fn in_box(&self, p: &Point3<f64>) -> bool {
        let tol = self.length_tolerance();
        (0..3).all(|k| p[k] >= -tol && p[k] <= self.solid.size[k] + tol)
    }

    /// The first hole (scene order) whose open interior holds `p` deeper than the tolerance;
    /// `None` if `p` is in no hole. Only x and z matter.
    pub fn hole_containing(&self, p: &Point3<f64>) -> Option<usize> {
        let tol = self.length_tolerance();
        self.solid.holes.iter().position(|h| h.signed_distance(xz(p)) < -tol)
    }

    /// Whether `p` (m) is in the material: in the closed box and in no hole's open interior,
    /// both up to [`Scene::length_tolerance`] (points on a hole wall or a box face count).
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        self.in_box(p) && self.hole_containing(p).is_none()
    }

    /// The holes (scene order) whose interior the segment from `a` to `b` (m) enters deeper
    /// than the tolerance. A segment that only touches a hole wall crosses nothing.
    pub fn holes_crossed(&self, a: &Point3<f64>, b: &Point3<f64>) -> Vec<usize> {
        let tol = self.length_tolerance();
        self.solid
            .holes
            .iter()
            .enumerate()
            .filter(|(_, h)| h.segment_enters(xz(a), xz(b), tol))
            .map(|(i, _)| i)
            .collect()
    }

    /// The first hole (scene order) the segment from `a` to `b` crosses, if any.
    pub fn first_hole_crossed(&self, a: &Point3<f64>, b: &Point3<f64>) -> Option<usize> {
        let tol = self.length_tolerance();
        self.solid.holes.iter().position(|h| h.segment_enters(xz(a), xz(b), tol))
    }

    /// Whether the whole segment from `a` to `b` (m) lies in the material: both ends in the box
    /// (which is convex) and no hole crossed.
    pub fn segment_in_material(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        self.in_box(a) && self.in_box(b) && self.first_hole_crossed(a, b).is_none()
    }

    /// The nearest hole wall to `p` (m), measured in the x-z plane; `None` without holes.
    pub fn nearest_hole_wall(&self, p: &Point3<f64>) -> Option<HoleWallDistance> {
        self.solid
            .holes
            .iter()
            .enumerate()
            .map(|(hole, h)| HoleWallDistance { hole, distance: h.signed_distance(xz(p)).abs() })
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
    }

    /// Every wall of the scene: each hole to each of the four faces it runs between (`x0`, `x1`,
    /// `bottom`, `top`), then each pair of holes; thickness as in SCHEMA.md's geometry rules.
    pub fn walls(&self) -> Vec<Wall> {
        let holes = &self.solid.holes;
        let mut walls = Vec::new();
        for (i, h) in holes.iter().enumerate() {
            for (face, gap) in h.face_gaps(&self.solid.size) {
                walls.push(Wall { thickness: gap, between: [WallSide::Hole(i), WallSide::Face(face)] });
            }
        }
        for i in 0..holes.len() {
            for j in i + 1..holes.len() {
                walls.push(Wall {
                    thickness: holes[i].gap_to(&holes[j]),
                    between: [WallSide::Hole(i), WallSide::Hole(j)],
                });
            }
        }
        walls
    }

    /// The thinnest wall of the scene (at least `solid.min_wall` thick in a valid scene);
    /// `None` for a box without holes.
    pub fn thinnest_wall(&self) -> Option<Wall> {
        self.walls().into_iter().min_by(|a, b| a.thickness.total_cmp(&b.thickness))
    }

    /// The clamped faces, in file order.
    pub fn clamped_faces(&self) -> &[Face] {
        &self.support.clamped
    }

    /// Whether `face` is clamped.
    pub fn is_clamped(&self, face: Face) -> bool {
        self.support.clamped.contains(&face)
    }

    /// The box faces that `p` (m) lies on, up to the tolerance, in [`Face::ALL`] order.
    pub fn faces_at(&self, p: &Point3<f64>) -> Vec<Face> {
        let tol = self.length_tolerance();
        Face::ALL
            .into_iter()
            .filter(|f| {
                let (axis, upper) = f.axis();
                let plane = if upper { self.solid.size[axis] } else { 0.0 };
                (p[axis] - plane).abs() <= tol
            })
            .collect()
    }

    /// Whether `p` (m) lies on a clamped face (up to the tolerance).
    pub fn on_clamped_face(&self, p: &Point3<f64>) -> bool {
        self.faces_at(p).into_iter().any(|f| self.is_clamped(f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(cx: f64, cz: f64, side: f64) -> Hole {
        Hole { shape: HoleShape::Square { side }, center: Point2::new(cx, cz) }
    }

    fn round(cx: f64, cz: f64, radius: f64) -> Hole {
        Hole { shape: HoleShape::Round { radius }, center: Point2::new(cx, cz) }
    }

    #[test]
    fn square_square_gap_is_corner_distance_when_diagonal() {
        let (a, b) = (square(0.0, 0.0, 2.0), square(4.0, 5.0, 2.0));
        approx::assert_relative_eq!(a.gap_to(&b), (2.0f64 * 2.0 + 3.0 * 3.0).sqrt(), max_relative = 1e-12);
        let c = square(0.0, 3.5, 2.0);
        approx::assert_relative_eq!(a.gap_to(&c), 1.5, max_relative = 1e-12);
    }

    #[test]
    fn round_square_gap_uses_distance_to_square() {
        let s = square(0.0, 0.0, 2.0);
        let r = round(3.0, 0.0, 0.5);
        approx::assert_relative_eq!(s.gap_to(&r), 1.5, max_relative = 1e-12);
        approx::assert_relative_eq!(r.gap_to(&s), 1.5, max_relative = 1e-12);
        let inside = round(0.2, 0.0, 0.5);
        assert!(s.gap_to(&inside) <= 0.0);
    }

    #[test]
    fn square_signed_distance_inside_and_outside() {
        let s = square(0.0, 0.0, 2.0);
        approx::assert_relative_eq!(s.signed_distance(Point2::new(0.5, 0.0)), -0.5);
        approx::assert_relative_eq!(s.signed_distance(Point2::new(2.0, 2.0)), 2.0f64.sqrt());
        approx::assert_relative_eq!(s.signed_distance(Point2::new(1.0, 0.3)), 0.0);
    }

    #[test]
    fn square_segment_through_corner_region() {
        let s = square(0.0, 0.0, 2.0);
        // Passes just outside the corner (1, 1): no crossing.
        assert!(!s.segment_enters(Point2::new(0.0, 2.1), Point2::new(2.1, 0.0), 1e-12));
        // Cuts the corner.
        assert!(s.segment_enters(Point2::new(0.0, 1.9), Point2::new(1.9, 0.0), 1e-12));
        // Runs along the wall x = 1: touching only.
        assert!(!s.segment_enters(Point2::new(1.0, -3.0), Point2::new(1.0, 3.0), 1e-12));
        // Degenerate segment inside.
        assert!(s.segment_enters(Point2::new(0.1, 0.1), Point2::new(0.1, 0.1), 1e-12));
    }
}
