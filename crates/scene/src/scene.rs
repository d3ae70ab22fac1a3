//! The validated scene: every default resolved, every rule of `meshes/scenes/SCHEMA.md` checked.
//!
//! Units are SI throughout (m, N, Pa, kg). Read a scene with [`Scene::from_path`] or
//! [`Scene::from_toml_str`]; both return a [`SceneError`] whose one-line message names the
//! file and the field.

use std::path::{Path, PathBuf};

use nalgebra::{Point2, Vector3};
use serde::Serialize;

use crate::error::{SceneError, MAX_SCENE_BYTES};
use crate::face::Face;
use crate::spec::{
    HoleSpec, LoadSpec, MaterialSpec, ProbeSpec, ReferenceSpec, RenderSpec, SceneFile, SolidSpec,
    SupportSpec,
};

/// The only scene schema version this crate reads.
pub const SCHEMA_VERSION: i64 = 1;

/// A validated scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scene {
    /// Scene name, `[a-z0-9_]+` (the file stem unless the file says otherwise).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The holed box.
    pub solid: Solid,
    /// Linear isotropic elastic material.
    pub material: Material,
    /// Clamped faces.
    pub support: Support,
    /// The rigid spherical probe.
    pub probe: Probe,
    /// Render-mesh request.
    pub render: Render,
    /// Element sizes of the finite-element reference.
    pub reference: ReferenceMeshing,
    /// The load cases, in file order.
    pub loads: Vec<Load>,
    /// The file the scene was read from, as given.
    pub path: PathBuf,
    /// SHA-256 (lowercase hex) of the file's bytes.
    pub sha256: String,
}

/// The box `[0, Lx] x [0, Ly] x [0, Lz]` with through-holes along y.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Solid {
    /// `(Lx, Ly, Lz)` (m).
    pub size: Vector3<f64>,
    /// Declared smallest wall thickness (m); every wall is at least this thick.
    pub min_wall: f64,
    /// The holes, in file order.
    pub holes: Vec<Hole>,
}

/// A prismatic through-hole along y, from `y = 0` to `y = Ly`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hole {
    /// Cross-section in the x-z plane.
    pub shape: HoleShape,
    /// `(x, z)` of the hole axis (m).
    pub center: Point2<f64>,
}

/// The cross-section of a hole.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum HoleShape {
    /// Axis-aligned square of side `side` (m).
    Square {
        /// Side length (m).
        side: f64,
    },
    /// Circle of radius `radius` (m).
    Round {
        /// Radius (m).
        radius: f64,
    },
}

impl HoleShape {
    /// `(side, radius)` (m) as the scene file writes them: the one the shape has, the other
    /// `None`.
    pub fn side_radius(&self) -> (Option<f64>, Option<f64>) {
        match *self {
            HoleShape::Square { side } => (Some(side), None),
            HoleShape::Round { radius } => (None, Some(radius)),
        }
    }

    /// `"square"` or `"round"`, as the scene file writes it.
    pub fn name(&self) -> &'static str {
        match self {
            HoleShape::Square { .. } => "square",
            HoleShape::Round { .. } => "round",
        }
    }
}

/// Linear isotropic elasticity (Young's modulus and Poisson's ratio) and density.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Material {
    /// Young's modulus E (Pa), > 0.
    pub young: f64,
    /// Poisson's ratio nu, in (-1, 0.5).
    pub poisson: f64,
    /// Density (kg/m^3), used by dynamic baselines only.
    pub density: f64,
}

/// Lamé parameters (Pa).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Lame {
    /// First Lamé parameter `lambda = E nu / ((1 + nu)(1 - 2 nu))` (Pa).
    pub lambda: f64,
    /// Shear modulus `mu = E / (2 (1 + nu))` (Pa).
    pub mu: f64,
}

impl From<Material> for Lame {
    fn from(m: Material) -> Lame {
        let (e, nu) = (m.young, m.poisson);
        Lame { lambda: e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), mu: e / (2.0 * (1.0 + nu)) }
    }
}

/// Which faces are held fixed (zero displacement).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Support {
    /// Clamped faces, in file order, non-empty, without repeats, never [`Face::Top`].
    pub clamped: Vec<Face>,
}

/// The rigid spherical probe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Probe {
    /// Sphere radius, equal to the footprint disc radius (m).
    pub radius: f64,
    /// Probe mass `m` of the paper's eq. 1 (kg).
    pub mass: f64,
}

/// The render-mesh request.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Render {
    /// Target vertex count, 100 to 1,000,000.
    pub vertices: u32,
}

/// Element sizes of the finest finite-element reference mesh (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReferenceMeshing {
    /// At the probe footprint (m); default `probe.radius / 8`.
    pub h_probe: f64,
    /// Along hole walls (m); default `min_wall / 4`.
    pub h_wall: f64,
    /// Largest element (m); default `min(Lx, Ly, Lz) / 10`.
    pub h_max: f64,
    /// Growth of the element size with the distance from the footprint (dimensionless, m per
    /// m); default `0.2`, at most `1`.
    pub grading: f64,
}

/// One load case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Load {
    /// Unique name, `[a-z0-9_]+`.
    pub name: String,
    /// `(x, y)` of the contact point on the top face `z = Lz` (m).
    pub point: Point2<f64>,
    /// What is applied there.
    pub kind: LoadKind,
}

/// What a load case applies.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum LoadKind {
    /// Total force (N) spread as the uniform traction `force / (pi r^2)` (Pa) over the footprint
    /// disc of radius `r = probe.radius`.
    Force {
        /// Total force vector (N).
        force: Vector3<f64>,
    },
    /// Rigid frictionless sphere pushed down from touching to each depth (m).
    Indent {
        /// Strictly increasing depths (m), each in `(0, min(probe.radius, Lz))`.
        depths: Vec<f64>,
    },
}

impl LoadKind {
    /// `"force"` or `"indent"`.
    pub fn name(&self) -> &'static str {
        match self {
            LoadKind::Force { .. } => "force",
            LoadKind::Indent { .. } => "indent",
        }
    }

    /// The number of result steps a reference holds for this load: 1 for `force`, one per
    /// depth for `indent`.
    pub fn steps(&self) -> usize {
        match self {
            LoadKind::Force { .. } => 1,
            LoadKind::Indent { depths } => depths.len(),
        }
    }
}

impl Scene {
    /// Reads and validates the scene file at `path`.
    ///
    /// The name defaults to the file stem; [`Scene::sha256`] is the SHA-256 of the bytes read.
    ///
    /// At most [`MAX_SCENE_BYTES`] are read: a larger file (or an endless one such as
    /// `/dev/zero`) is [`SceneError::TooLarge`] without reading the rest; a path that is neither
    /// a regular file nor a character device (a FIFO, a socket, a folder) is [`SceneError::Io`]
    /// before it is opened.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        use std::io::Read;
        let path = path.as_ref();
        let io = |e: std::io::Error| SceneError::Io { file: path.to_owned(), message: e.to_string() };
        // A FIFO (or a socket, a folder) would block the open or fail obscurely: checked before
        // opening. A character device is read up to the cap like a file, so that an endless
        // one (`/dev/zero`) is refused as too large, as the shared hostile corpus expects.
        match crate::files::check_file(path, u64::MAX) {
            Ok(_) | Err(crate::files::ReadError::NotAFile { kind: "a character device", .. }) => {}
            Err(crate::files::ReadError::Io { source, .. }) => return Err(io(source)),
            Err(e) => return Err(SceneError::Io { file: path.to_owned(), message: e.reason() }),
        }
        let file = std::fs::File::open(path).map_err(io)?;
        let mut bytes = Vec::new();
        file.take(MAX_SCENE_BYTES as u64 + 1).read_to_end(&mut bytes).map_err(io)?;
        if bytes.len() > MAX_SCENE_BYTES {
            let size = std::fs::metadata(path).ok().filter(|m| m.is_file()).map(|m| m.len());
            return Err(SceneError::TooLarge { file: path.to_owned(), size });
        }
        Scene::from_bytes(&bytes, path)
    }

    /// Validates scene-file bytes as if read from `path` (used for messages and the default name).
    /// Bytes beyond [`MAX_SCENE_BYTES`] are [`SceneError::TooLarge`].
    pub fn from_bytes(bytes: &[u8], path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        if bytes.len() > MAX_SCENE_BYTES {
            return Err(SceneError::TooLarge { file: path.to_owned(), size: Some(bytes.len() as u64) });
        }
        let text = std::str::from_utf8(bytes).map_err(|e| SceneError::Io {
            file: path.to_owned(),
            message: format!("not UTF-8: {e}"),
        })?;
        Scene::from_toml_str(text, path)
    }

    /// Validates scene-file text as if read from `path`.
    ///
    /// # Example
    /// ```
    /// use skelbench_scene::Scene;
    /// let text = r#"
    /// schema = 1
    /// [solid]
    /// size = [0.1, 0.06, 0.06]
    /// [material]
    /// young = 3.0e6
    /// poisson = 0.5
    /// [probe]
    /// radius = 0.005
    /// [render]
    /// vertices = 2000
    /// [[loads]]
    /// name = "press"
    /// kind = "force"
    /// point = [0.05, 0.03]
    /// force = [0.0, 0.0, -2.0]
    /// "#;
    /// let err = Scene::from_toml_str(text, "demo.toml").unwrap_err();
    /// assert_eq!(err.field(), "material.poisson");
    /// assert_eq!(
    ///     err.to_string(),
    ///     "demo.toml: material.poisson = 0.5: must lie in the open interval (-1, 0.5)"
    /// );
    /// ```
    pub fn from_toml_str(text: &str, path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        crate::validate::parse_scene(text, path.as_ref())
    }

    /// The box size `(Lx, Ly, Lz)` (m).
    pub fn size(&self) -> Vector3<f64> {
        self.solid.size
    }

    /// The load case called `name`.
    pub fn load(&self, name: &str) -> Option<&Load> {
        self.loads.iter().find(|l| l.name == name)
    }

    /// The scene written back as an explicit [`SceneFile`], with every default filled in.
    pub fn to_spec(&self) -> SceneFile {
        SceneFile {
            schema: Some(SCHEMA_VERSION),
            name: Some(self.name.clone()),
            description: Some(self.description.clone()),
            solid: Some(SolidSpec {
                size: Some([self.solid.size.x, self.solid.size.y, self.solid.size.z]),
                min_wall: Some(self.solid.min_wall),
                holes: Some(
                    self.solid
                        .holes
                        .iter()
                        .map(|h| {
                            let (side, radius) = h.shape.side_radius();
                            HoleSpec {
                                shape: Some(h.shape.name().to_owned()),
                                center: Some([h.center.x, h.center.y]),
                                side,
                                radius,
                            }
                        })
                        .collect(),
                ),
            }),
            material: Some(MaterialSpec {
                young: Some(self.material.young),
                poisson: Some(self.material.poisson),
                density: Some(self.material.density),
            }),
            support: Some(SupportSpec {
                clamped: Some(self.support.clamped.iter().map(|f| f.name().to_owned()).collect()),
            }),
            probe: Some(ProbeSpec { radius: Some(self.probe.radius), mass: Some(self.probe.mass) }),
            render: Some(RenderSpec { vertices: Some(i64::from(self.render.vertices)) }),
            reference: Some(ReferenceSpec {
                h_probe: Some(self.reference.h_probe),
                h_wall: Some(self.reference.h_wall),
                h_max: Some(self.reference.h_max),
                grading: Some(self.reference.grading),
            }),
            loads: Some(
                self.loads
                    .iter()
                    .map(|l| {
                        let (force, depths) = match &l.kind {
                            LoadKind::Force { force } => (Some([force.x, force.y, force.z]), None),
                            LoadKind::Indent { depths } => (None, Some(depths.clone())),
                        };
                        LoadSpec {
                            name: Some(l.name.clone()),
                            kind: Some(l.kind.name().to_owned()),
                            point: Some([l.point.x, l.point.y]),
                            force,
                            depths,
                        }
                    })
                    .collect(),
            ),
        }
    }

    /// The scene as TOML text with every default written out; reading it back gives the same
    /// scene (up to [`Scene::path`] and [`Scene::sha256`]).
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.to_spec()).expect("a scene always serializes to TOML")
    }
}
