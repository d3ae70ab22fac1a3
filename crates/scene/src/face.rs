//! The six faces of the box `[0, Lx] x [0, Ly] x [0, Lz]`.

use serde::{Deserialize, Serialize};

/// A face of the box. Scene files and render meshes name them as [`Face::name`] and
/// [`Face::surface`] give.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Face {
    /// `z = 0`, clamped by default.
    Bottom,
    /// `z = Lz`, the probe's face; it cannot be clamped.
    Top,
    /// `x = 0`.
    X0,
    /// `x = Lx`.
    X1,
    /// `y = 0`.
    Y0,
    /// `y = Ly`.
    Y1,
}

impl Face {
    /// All faces, in the order of the render mesh's surface list.
    pub const ALL: [Face; 6] = [Face::Bottom, Face::Top, Face::X0, Face::X1, Face::Y0, Face::Y1];

    /// The name used by `support.clamped` (`bottom`, `top`, `x0`, `x1`, `y0`, `y1`).
    pub fn name(self) -> &'static str {
        match self {
            Face::Bottom => "bottom",
            Face::Top => "top",
            Face::X0 => "x0",
            Face::X1 => "x1",
            Face::Y0 => "y0",
            Face::Y1 => "y1",
        }
    }

    /// The render mesh's surface group of this face (`box.bottom`, ...).
    pub fn surface(self) -> String {
        format!("box.{}", self.name())
    }

    /// The face of a name as `support.clamped` writes it.
    pub fn from_name(name: &str) -> Option<Face> {
        Face::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The coordinate axis normal to the face (0 = x, 1 = y, 2 = z) and whether the face is the
    /// upper one (`x = Lx`, `y = Ly`, `z = Lz`).
    pub fn axis(self) -> (usize, bool) {
        match self {
            Face::X0 => (0, false),
            Face::X1 => (0, true),
            Face::Y0 => (1, false),
            Face::Y1 => (1, true),
            Face::Bottom => (2, false),
            Face::Top => (2, true),
        }
    }
}

impl std::fmt::Display for Face {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
