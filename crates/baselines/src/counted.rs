//! Counted work of the baselines' shared pieces (`skelbench_method::work` for the conventions):
//! the per-call costs of the closed forms of `skelbench-contact` the kernels call, and the
//! operation counts of the library kernels (faer's sparse Cholesky, nalgebra's dense one).
//!
//! A closed form of `skelbench-contact` is a call into another crate, whose loops this crate
//! cannot instrument: it is counted as a fixed number of flops per call (its longest branch as
//! written, its series and iterations at their usual length), the same constant in a method's
//! accounting and at the call site in the instrumented count, so that the test of a family
//! checks how many calls an update makes and everything around them; it reads and writes
//! nothing of the method's arrays (its arguments are registers).

use skelbench_method::work::TRANSCENDENTAL as T;
use skelbench_method::Work;

/// `hertz_force`: two square roots and four operations.
pub const HERTZ_FORCE: u64 = 2 * T + 4;
/// `hertz_contact_radius`: a square root and a product.
pub const HERTZ_CONTACT_RADIUS: u64 = T + 1;
/// `hertz_deflection`: the contact radius, `asin`, `sin`, `cos` and a dozen operations.
pub const HERTZ_DEFLECTION: u64 = HERTZ_CONTACT_RADIUS + 3 * T + 12;
/// `hertz_radial_displacement`: the contact radius, a power and about fourteen operations.
pub const HERTZ_RADIAL: u64 = HERTZ_CONTACT_RADIUS + T + 14;
/// `sneddon_sphere_force`: the contact radius's Newton root (about six steps of an `atanh` and
/// six operations) and the force shape (an `atanh`, four operations).
pub const SNEDDON_FORCE: u64 = 6 * (T + 6) + T + 4;
/// `disc_deflection`: the arithmetic-geometric mean (about six steps of a square root and five
/// operations) and ten operations.
pub const DISC_DEFLECTION: u64 = 6 * (T + 5) + 10;
/// `disc_radial_displacement`: ten operations.
pub const DISC_RADIAL: u64 = 10;
/// `disc_centre_deflection`: four operations.
pub const DISC_CENTRE: u64 = 4;
/// `sphere_gap`: a square root and four operations.
pub const SPHERE_GAP: u64 = T + 4;
/// `contact_modulus`: three operations.
pub const CONTACT_MODULUS: u64 = 3;
/// `hertz_in_series`: the bracketed Newton root, about twenty steps of a power and eight
/// operations.
pub const HERTZ_IN_SERIES: u64 = 20 * (T + 8);

/// `boussinesq_displacement` (the point load at a point of the half-space): a square root and
/// 29 operations.
pub const BOUSSINESQ: u64 = T + 29;
/// `AxisymmetricProfile::eval`: the multipole series of ten terms (two flops each), a
/// division and four operations (the near forms, within two contact radii, counted the same).
pub const PROFILE_EVAL: u64 = 2 * 10 + 5;
/// `AxisymmetricProfile::sneddon_sphere` (the profile's construction): the contact radius's
/// root (as [`SNEDDON_FORCE`]) and the series' ten coefficients (six flops each).
pub const PROFILE_SNEDDON: u64 = SNEDDON_FORCE + 60;
/// `AxisymmetricProfile::uniform_disc`: ten coefficients of six flops each.
pub const PROFILE_DISC: u64 = 60;

/// nalgebra's dense Cholesky factorisation of an `m x m` matrix, its known operation count:
/// `(m^3 - m) / 3` multiply-adds' flops, `m (m - 1) / 2` divisions and `m` square roots; it
/// reads and writes the matrix (`8 m^2` bytes each).
pub fn dense_cholesky(m: u64) -> Work {
    Work::new((m * m * m - m) / 3 + m * T + m * m.saturating_sub(1) / 2, 8 * m * m, 8 * m * m)
}

/// nalgebra's dense forward and back substitution with an `m x m` factor: `2 m^2` flops
/// (`m^2 - m` multiply-adds and `m` divisions each way); reads the triangle twice and the
/// right-hand side, writes the solution.
pub fn dense_solve(m: u64) -> Work {
    Work::new(2 * m * m, 8 * (m * (m + 1) + m), 8 * m)
}

/// Forward and back substitution with a sparse factor of `nnz` stored entries (diagonal
/// included) on `n` unknowns, for one right-hand side: per off-diagonal entry a multiply and a
/// subtract each way, per diagonal entry a division each way (`4 nnz - 2 n` flops); each way
/// reads every value and its row index (16 bytes), and the right-hand side is permuted in and
/// out (`n` reads and writes each) and updated in place (`n` reads and writes each way).
pub fn sparse_solve(nnz: u64, n: u64) -> Work {
    Work::new(4 * nnz - 2 * n, 2 * 16 * nnz + 4 * 8 * n, 4 * 8 * n)
}

/// The sparse Cholesky factorisation from its column counts `c_j` (diagonal included): the
/// classical count `sum_j c_j^2` flops plus a square root per column, reading `8 sum_j c_j^2`
/// bytes (each update reads an entry of the factor) plus the matrix's lower triangle (`nnz_a`
/// values and row indices) and writing every factor entry (`8 sum_j c_j`). An estimate: faer's
/// supernodal kernels do the same updates in dense blocks.
pub fn sparse_cholesky(column_counts: impl Iterator<Item = u64>, nnz_a_lower: u64) -> Work {
    let (mut sq, mut sum, mut n) = (0u64, 0u64, 0u64);
    for c in column_counts {
        sq += c * c;
        sum += c;
        n += 1;
    }
    Work::new(sq + n * T, 8 * sq + 16 * nnz_a_lower, 8 * sum)
}

/// `y = A x` with [`crate::sparse::SymmetricMatrix::mul`] of `nnz` stored entries, `n` rows: a
/// multiply and an add per entry, reading its value, row index and `x` (24 bytes), per row its
/// two column pointers (16 bytes) read and `y` written.
pub fn spmv(nnz: u64, n: u64) -> Work {
    Work::new(2 * nnz, 24 * nnz + 16 * n, 8 * n)
}
