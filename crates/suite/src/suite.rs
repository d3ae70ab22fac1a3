//! The run's names in one place, where other crates have always found them: the engine
//! ([`crate::engine`]), its inputs ([`crate::input`]), the result types ([`crate::result`]),
//! the static answer of a method ([`crate::settle`]), the summaries ([`crate::summary`]) and
//! the verdicts ([`crate::verdict`]), each re-exported from the module that defines it.

pub use crate::engine::{run, run_observed, select};
pub use crate::input::{SceneInput, Settings};
pub use crate::observer::{Observer, Silent};
pub use crate::result::*;
pub use crate::settle::{evaluate, probe_of, settle, SETTLE_MAX_TICKS, SETTLE_TOLERANCE};
pub use crate::summary::summarize;
pub use crate::verdict::{decide, decide_all, rank_by_cost, Budgets, CostKey, Targets, Use, Verdict, TIMING_TIE};
