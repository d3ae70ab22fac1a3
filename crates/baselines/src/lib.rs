//! Baselines of the skelbench suite: the real-time methods a researcher would pick instead of
//! the frame-skeleton, behind the suite's common interface (`skelbench-method`).
//!
//! - [`GreenFactory`] (`green`): precomputed linear-FEM Green's functions with a capacitance
//!   contact solve (James and Pai 1999), on the reference pipeline's volume meshes
//!   (`meshes/NAME/volume/hXmm.json`), factorised once with faer's sparse Cholesky.
//! - [`MassSpringFactory`] (`mass-spring`): a spring network on the same meshes with constants
//!   identified from linear FEM (Lloyd, Székely and Harders 2007), solved to static equilibrium
//!   by conjugate gradients with an iteration budget (`hXmm-cgN`), or time-stepped as an
//!   interactive simulation runs it: one implicit-Euler step per 1 kHz tick with the matrix
//!   factorised once and the probe as a constraint (`hXmm-ie`, [`time_stepped`]).
//! - [`HalfSpaceFactory`] (`halfspace`): the probe on a linear-elastic half-space in closed form
//!   (Hertz or Sneddon, Boussinesq, the uniform disc): no holes, no finite block.
//!
//! Units are SI (m, N, Pa, s); z is up; the probe touches the top face `z = Lz`. See the
//! crate's README for the equations, sources, configurations and measured numbers.

pub mod capacitance;
pub mod counted;
pub mod cg;
pub mod error;
pub mod factory;
pub mod fem;
pub mod footprint;
pub mod green;
pub mod halfspace;
pub mod locate;
pub mod mass_spring;
pub mod sparse;
pub mod spring;
pub mod tet;
pub mod time_stepped;

pub use error::BaselineError;
pub use factory::{GreenFactory, GreenMethod, MassSpringFactory, MassSpringMethod, MassSpringModel, MassSpringSolver, GREEN_CONFIGURATIONS, MASS_SPRING_CONFIGURATIONS};
pub use green::GreenFunctions;
pub use halfspace::{HalfSpace, HalfSpaceFactory, HALFSPACE_CONFIGURATIONS};
pub use mass_spring::{MassSpring, MassSpringOptions, SpringNetwork};
pub use time_stepped::{TimeStepOptions, TimeSteppedSpring};
