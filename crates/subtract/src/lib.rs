//! The subtraction peer of skelbench (`subtract`): the strongest real-time linear model of a
//! probe on a holed block. Near the probe the half-space's exact contact (Sneddon's rigid sphere,
//! or the uniform disc under a force), everywhere the block's point-load response, Boussinesq's
//! singular solution plus a smooth correction for the finite, holed, clamped block solved on
//! quadratic tetrahedra ([`correction`]), tabulated over a grid of contact points on the top
//! face ([`tables`]), cached on disk ([`cache`]); an update interpolates the tables and solves
//! one scalar equation ([`model`]). See the crate's README for the equations and the measured
//! figures.
//!
//! Units are SI (m, N, Pa, s); z is up; the probe touches the top face `z = Lz`.

pub mod cache;
pub mod correction;
pub mod factory;
pub mod model;
pub mod p2;
pub mod tables;

pub use factory::{SubtractConfiguration, SubtractFactory, SubtractMethod, SUBTRACT_CONFIGURATIONS};
pub use model::{ContactLaw, SubtractModel};
