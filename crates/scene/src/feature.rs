//! Feature points: the CAD corners and round-hole rim points that the render mesh must hold as
//! vertices, and that serve as anchor candidates for the anchor-error metric.
//!
//! Order (shared with `fem_reference/scene.py` and `render_mesh.json`'s `features`):
//! 1. the 8 box corners, corner `c = 0..8` at `(bit0(c) Lx, bit1(c) Ly, bit2(c) Lz)`;
//! 2. then each hole in scene order:
//!    - square (`w = side / 2`): 4 corners on `y = 0`, then the same 4 on `y = Ly`, each end
//!      in the order `(cx - w, cz - w)`, `(cx + w, cz - w)`, `(cx + w, cz + w)`, `(cx - w, cz + w)`;
//!    - round: 4 rim points on `y = 0`, then on `y = Ly`, each end at angles 0, 90, 180,
//!      270 degrees in the x-z plane: `center + r (1, 0), (0, 1), (-1, 0), (0, -1)`.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use crate::scene::{HoleShape, Scene};

/// What a feature point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureKind {
    /// A corner of the box.
    BoxCorner,
    /// A corner of a square hole's end.
    SquareHoleCorner,
    /// One of the four rim points of a round hole's end.
    RoundHoleRim,
}

impl FeatureKind {
    /// The name `render_mesh.json` uses (`box_corner`, `square_hole_corner`, `round_hole_rim`).
    pub fn name(self) -> &'static str {
        match self {
            FeatureKind::BoxCorner => "box_corner",
            FeatureKind::SquareHoleCorner => "square_hole_corner",
            FeatureKind::RoundHoleRim => "round_hole_rim",
        }
    }

    /// The kind of a name as `render_mesh.json` writes it.
    pub fn from_name(name: &str) -> Option<FeatureKind> {
        [FeatureKind::BoxCorner, FeatureKind::SquareHoleCorner, FeatureKind::RoundHoleRim]
            .into_iter()
            .find(|k| k.name() == name)
    }
}

/// A feature point of the scene's CAD solid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeaturePoint {
    /// What it is.
    pub kind: FeatureKind,
    /// The hole it belongs to (scene order), `None` for a box corner.
    pub hole: Option<usize>,
    /// Where it is (m).
    pub position: Point3<f64>,
}

impl Scene {
    /// The feature points in the documented order: 8 box corners, then 8 per hole.
    pub fn feature_points(&self) -> Vec<FeaturePoint> {
        let l = self.solid.size;
        let mut points = Vec::with_capacity(8 + 8 * self.solid.holes.len());
        for c in 0..8u32 {
            let bit = |k: u32| f64::from((c >> k) & 1);
            points.push(FeaturePoint {
                kind: FeatureKind::BoxCorner,
                hole: None,
                position: Point3::new(bit(0) * l.x, bit(1) * l.y, bit(2) * l.z),
            });
        }
        for (i, hole) in self.solid.holes.iter().enumerate() {
            let (cx, cz) = (hole.center.x, hole.center.y);
            let (kind, offsets) = match hole.shape {
                HoleShape::Square { side } => {
                    let w = 0.5 * side;
                    (FeatureKind::SquareHoleCorner, [(-w, -w), (w, -w), (w, w), (-w, w)])
                }
                HoleShape::Round { radius: r } => {
                    (FeatureKind::RoundHoleRim, [(r, 0.0), (0.0, r), (-r, 0.0), (0.0, -r)])
                }
            };
            for y in [0.0, l.y] {
                for (dx, dz) in offsets {
                    points.push(FeaturePoint {
                        kind,
                        hole: Some(i),
                        position: Point3::new(cx + dx, y, cz + dz),
                    });
                }
            }
        }
        points
    }
}
