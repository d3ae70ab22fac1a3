//! `FrameError`: every failure a user can cause, naming the offending item.

/// Why the frame-skeleton model refused a scene, a mesh, an option set or a probe state.
///
/// Each variant names the item at fault (hole, anchor, vertex, option field) and says how to fix it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// The paper's simple-hole condition (section 1, after Fig. 2): the largest radius of
    /// curvature along a bar must exceed half the smallest section thickness. Fix: a larger
    /// hole, thinner walls, or `ArcOffset::IntoMaterial` (`R_L = R + t`, for which it holds).
    #[error("solid.holes[{hole}]: curved-bar radius {radius} m does not exceed half the bar section {half_thickness} m; the paper's simple-hole condition fails")]
    NotSimpleHole {
        /// Hole index in scene order.
        hole: usize,
        /// The curved bar's centreline radius `R_L` (m).
        radius: f64,
        /// Half the bar section side `t` (m).
        half_thickness: f64,
    },
    /// An anchor that neither sees the contact point through material nor can be joined to an
    /// already joined anchor. Fix: move the contact, or check the scene's holes.
    #[error("anchor {anchor} at {position:?} cannot be joined to the skeleton for the contact at {contact:?}")]
    UnreachableAnchor {
        /// Anchor index.
        anchor: usize,
        /// Its position (m).
        position: [f64; 3],
        /// The contact point (m).
        contact: [f64; 3],
    },
    /// A scene feature point that is no vertex of the render mesh. Fix: regenerate the mesh.
    #[error("feature point {feature} at {position:?} is {distance} m from the nearest render vertex (tolerance {tolerance} m); regenerate the render mesh")]
    AnchorNotOnMesh {
        /// Feature index in `Scene::feature_points` order.
        feature: usize,
        /// Its position (m).
        position: [f64; 3],
        /// Distance to the nearest vertex (m).
        distance: f64,
        /// Allowed distance (m).
        tolerance: f64,
    },
    /// The probe's contact point `(x, y)` does not lie on the top face.
    #[error("contact point ({x}, {y}) m is off the top face")]
    ContactOffTopFace {
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
    },
    /// A probe state that is not finite, or a negative depth.
    #[error("probe state {field} = {value}: {rule}")]
    BadProbe {
        /// Which part (`depth`, `force`, `point`).
        field: &'static str,
        /// The value.
        value: f64,
        /// What it must be.
        rule: &'static str,
    },
    /// The whole-frame (stiffness) variant found no supported node: no anchor on a clamped face
    /// (or no fixed end, as the options ask). Fix: clamp a face or choose `Supports::FixedEnds`.
    #[error("the skeleton has no supported node; the direct stiffness solve is singular")]
    NoSupport,
    /// A set of options that contradict each other, by field.
    #[error("options.{field}: {message}")]
    InvalidOption {
        /// The option field.
        field: &'static str,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// The model's own stiffness at the contact point is not positive, so the
    /// `Duffing::FrameStiffness` law is undefined. Fix: give the Duffing coefficients.
    #[error("the skeleton's compliance along the contact normal is {compliance} m/N, not positive; give the Duffing coefficients explicitly")]
    NonPositiveStiffness {
        /// Normal compliance (m/N).
        compliance: f64,
    },
    /// A 6x6 block of the stiffness elimination that is not invertible, at a skeleton node.
    #[error("singular stiffness block at skeleton node {node}")]
    Singular {
        /// Skeleton node index.
        node: usize,
    },
    /// A segmentation region without key points, so its vertices cannot be interpolated.
    #[error("surface region {region} ({vertices} vertices) has no key point")]
    EmptyRegion {
        /// Region index.
        region: usize,
        /// Its vertex count.
        vertices: usize,
    },
}
