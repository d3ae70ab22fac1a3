//! Regression checks between skelbench reports.
//!
//! - [`compare`]: two reports compared metric by metric: accuracy within a tolerance (the
//!   methods are deterministic, so the default covers float formatting only), timings within a
//!   noise band measured on reruns of the suite (`timing_band.json`); exit code 3 on a
//!   regression in `skelbench compare`.
//! - [`trend`]: the headline metrics across a folder of reports, as a page and charts
//!   ([`trend_chart`]).
//! - [`error`]: [`error::RegressionError`], why a report could not be read or the output written.

pub mod compare;
pub mod error;
pub mod trend;
pub mod trend_chart;
