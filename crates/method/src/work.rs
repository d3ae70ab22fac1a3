//! Counted work: the floating-point operations and the bytes of memory an update or a build
//! reads and writes, counted by the method from the sizes of the arrays it touches, never
//! measured, so that a slower or a busier machine changes none of these numbers (the
//! hardware-independent proxy that belongs beside every wall time).
//!
//! Conventions (every family follows them):
//! - a flop is one add, subtract, multiply or divide of `f64`; a square root, an exponential, a
//!   power or a trigonometric function counts as [`TRANSCENDENTAL`] flops; comparisons,
//!   integer index arithmetic and branches count nothing;
//! - a byte read or written is one of an array element the kernel loads or stores (8 per
//!   `f64`, 4 per `u32`, 8 per `usize`), counted once per access in the kernel's loops as
//!   written (no cache model: a value read twice is counted twice); scalars kept in registers
//!   and the probe state count nothing.
//!
//! A method states its own accounting in [`crate::Method::work`] (the last update) and
//! [`crate::Method::build_work`] (the precompute), usually closed forms in its array sizes.
//! Its kernels also bump the instrumented count [`tally`] element by element through
//! [`tally!`], which compiles to nothing outside the method crate's own unit tests; a test of
//! each family runs a small case and checks the closed form against that instrumented count.

use std::ops::{Add, AddAssign};

use serde::{Deserialize, Serialize};

/// Flops counted for one square root, exponential, power, logarithm or trigonometric call.
pub const TRANSCENDENTAL: u64 = 10;

/// Work counted for an update or a build.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Work {
    /// Floating-point operations.
    pub flops: u64,
    /// Bytes loaded from the method's arrays.
    pub bytes_read: u64,
    /// Bytes stored into them (the output displacements included).
    pub bytes_written: u64,
}

impl Work {
    /// No work.
    pub const ZERO: Work = Work { flops: 0, bytes_read: 0, bytes_written: 0 };

    /// `flops` operations, `read` bytes loaded, `written` bytes stored.
    pub const fn new(flops: u64, read: u64, written: u64) -> Work {
        Work { flops, bytes_read: read, bytes_written: written }
    }

    /// Bytes moved: read and written.
    pub const fn bytes(&self) -> u64 {
        self.bytes_read + self.bytes_written
    }

    /// This work done `n` times.
    pub const fn times(self, n: u64) -> Work {
        Work { flops: self.flops * n, bytes_read: self.bytes_read * n, bytes_written: self.bytes_written * n }
    }

    /// The larger of the two in every component.
    pub fn max(self, other: Work) -> Work {
        Work {
            flops: self.flops.max(other.flops),
            bytes_read: self.bytes_read.max(other.bytes_read),
            bytes_written: self.bytes_written.max(other.bytes_written),
        }
    }
}

impl Add for Work {
    type Output = Work;
    fn add(self, o: Work) -> Work {
        Work { flops: self.flops + o.flops, bytes_read: self.bytes_read + o.bytes_read, bytes_written: self.bytes_written + o.bytes_written }
    }
}

impl AddAssign for Work {
    fn add_assign(&mut self, o: Work) {
        *self = *self + o;
    }
}

impl std::iter::Sum for Work {
    fn sum<I: Iterator<Item = Work>>(iter: I) -> Work {
        iter.fold(Work::ZERO, Add::add)
    }
}

/// The instrumented count: a per-thread tally that kernels bump as they go ([`tally!`]), read
/// and reset by [`tally::take`]. Live only where the [`tally!`] calls are compiled in (the
/// method crate's own unit tests).
pub mod tally {
    use std::cell::Cell;

    use super::Work;

    thread_local! {
        static TALLY: Cell<Work> = const { Cell::new(Work::ZERO) };
    }

    /// Adds to this thread's tally.
    pub fn add(flops: u64, read: u64, written: u64) {
        TALLY.with(|t| t.set(t.get() + Work::new(flops, read, written)));
    }

    /// This thread's tally since the last `take`, and resets it.
    pub fn take() -> Work {
        TALLY.with(|t| t.replace(Work::ZERO))
    }
}

/// Bumps the instrumented count [`tally`] by `(flops, bytes read, bytes written)`: compiled in
/// only under `cfg(test)` of the crate that calls it (a `cfg` in a macro's expansion is
/// evaluated where it expands), so it costs nothing in a build that times the method.
#[macro_export]
macro_rules! tally {
    ($flops:expr, $read:expr, $written:expr) => {{
        #[cfg(test)]
        $crate::work::tally::add(($flops) as u64, ($read) as u64, ($written) as u64);
    }};
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_adds_scales_and_takes_the_larger_component() {
        let a = Work::new(3, 16, 8);
        let b = Work::new(1, 40, 0);
        assert_eq!(a + b, Work::new(4, 56, 8));
        assert_eq!(a.times(3), Work::new(9, 48, 24));
        assert_eq!(a.max(b), Work::new(3, 40, 8));
        assert_eq!(a.bytes(), 24);
        assert_eq!([a, b].into_iter().sum::<Work>(), a + b);
    }

    /// Inside this crate's tests the macro is live: the tally sees every bump, and `take`
    /// empties it.
    #[test]
    fn the_tally_counts_what_the_macro_adds_and_take_resets_it() {
        let _ = tally::take();
        for i in 0..5u64 {
            tally!(2 * i, 8, 0);
        }
        assert_eq!(tally::take(), Work::new(20, 40, 0));
        assert_eq!(tally::take(), Work::ZERO);
    }
}
