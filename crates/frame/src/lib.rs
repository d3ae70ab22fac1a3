//! The frame-skeleton model of T. Cui, A. Song, A. Wang, X. Zhang and X. Lu, "A frame-skeleton
//! model for deformable objects with simple holes" (Southeast University, 2009; Chinese text
//! with an English abstract), as read in the repository's `METHOD.md`, with every ambiguity
//! switchable through [`Options`]. Equation and section numbers in this crate are the paper's.
//!
//! Build a [`FrameSkeleton`] once per scene and render mesh (precompute), then call
//! [`FrameSkeleton::update`] per haptic step with a [`ProbeState`]: it returns the contact force
//! and every render vertex's displacement, rebuilding the frames only when the contact moves.
//!
//! ```no_run
//! use skelbench_frame::{FrameSkeleton, Options, ProbeLoad, ProbeState};
//! use skelbench_scene::{RenderMesh, Scene, SceneFiles};
//! let scene = Scene::from_path("meshes/scenes/one_round_hole.toml").unwrap();
//! let files = SceneFiles::new(&scene.path, &scene.name);
//! let mesh = RenderMesh::read_for(&scene, &files).unwrap();
//! let mut model = FrameSkeleton::from_render_mesh(&scene, &mesh, Options::corrected()).unwrap();
//! let probe = ProbeState { point: nalgebra::Point2::new(0.05, 0.03), load: ProbeLoad::Depth(5e-4) };
//! let response = model.update(&probe).unwrap();
//! println!("{} N, {} vertices", response.force.z, response.displacements.len());
//! ```
//!
//! Units are SI (m, N, Pa, kg, s); z is up, the probe touches the top face `z = Lz`.

pub mod anchor;
pub mod bar;
pub mod budget;
pub mod calibrate;
/// The half-space contact closed forms of the local contact field (`skelbench-contact`).
pub use skelbench_contact as contact_field;
pub mod curvature;
pub mod duffing;
pub mod error;
pub mod factory;
pub mod fixed_end;
pub mod interpolation;
pub mod model;
pub mod options;
pub mod probe;
/// Gauss-Legendre quadrature (`skelbench-contact`).
pub use skelbench_contact::quadrature;
pub mod section;
pub mod skeleton;
pub mod stiffness;
pub mod topology;
pub mod watershed;

pub use anchor::{detect_anchors, scene_anchors, Anchor, CREASE_ANGLE};
pub use bar::{Bar, BarShape};
pub use calibrate::CalibratedFrameFactory;
pub use duffing::Duffing;
pub use error::FrameError;
pub use factory::{FrameFactory, FrameMethod, PRESETS};
pub use fixed_end::{fixed_end_displacement, golovin, strain_length};
pub use interpolation::Interpolation;
pub use model::{hertz_duffing, FrameSkeleton, ABSURD_FORCE};
pub use options::{ArcOffset, Blend, Combine, ContactMotion, DuffingCoefficients, Fibre, FixedEnd, Options, ProbeSurface, SectionChoice, Segmentation, Source, Supports, Weights};
pub use probe::{ProbeLoad, ProbeState, Response};
pub use section::Section;
pub use skeleton::{chain_compliance, AnchorGraph, Skeleton};
pub use stiffness::{element_stiffness, whole_frame_compliance};
pub use topology::Topology;
pub use watershed::{watershed, Regions};
