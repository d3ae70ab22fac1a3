//! The capacitance (contact) solve of James and Pai (1999, "ArtDefo", sec. 4): a rigid,
//! frictionless probe against candidate surface nodes whose normal compliance is known.
//!
//! For candidate nodes `i` with penetration `p_i` (m) of the probe into the undeformed surface,
//! the contact forces `lambda_j >= 0` (N, pressing the body) make the normal displacements into
//! the body `sum_j C_ij lambda_j` with the capacitance (compliance) matrix `C_ij` (m/N), the
//! normal displacement at `i` under a unit normal force at `j` (a Green's function entry). The
//! contact conditions are the linear complementarity problem
//!
//! `w = C lambda - p >= 0`, `lambda >= 0`, `w_i lambda_i = 0`
//!
//! (no node pulls, no free node penetrates). It is solved by an active-set iteration: start with
//! the penetrating nodes, solve `C_AA lambda_A = p_A` (dense Cholesky, nalgebra), drop the nodes
//! whose force pulls (`lambda < 0`), add the free nodes that penetrate (`w < -tol`), until
//! neither happens. `C` is symmetric positive definite (a principal submatrix of the inverse of
//! the reduced stiffness), so every solve is well posed; a set that has not settled after
//! [`MAX_ACTIVE_SET_ITERATIONS`] is an error, never a silent result.

use nalgebra::{DMatrix, DVector};
use skelbench_method::{tally, Work};

use crate::counted;
use crate::error::BaselineError;

/// Active-set iterations before giving up.
pub const MAX_ACTIVE_SET_ITERATIONS: usize = 64;
/// Dimensionless tolerance of the penetration check, times the largest penetration.
pub const PENETRATION_TOLERANCE: f64 = 1e-10;

/// Access to the compliance entries of the candidates.
pub trait Compliance {
    /// Makes column `j` available (for example by solving for its Green's function).
    fn prepare(&mut self, j: usize) -> Result<(), BaselineError>;
    /// `C_ij` (m/N); `j` has been prepared.
    fn entry(&self, i: usize, j: usize) -> f64;

    /// Counted work of [`Compliance::entry`] for `(i, j)`: `BASE` per entry, `ROW` per value
    /// of row `i`'s support ([`Compliance::support`]), `PAIR` per pair of the two rows'
    /// supports, `DIAG` more on the diagonal.
    const PAIR: Work = Work::ZERO;
    /// See [`Compliance::PAIR`].
    const ROW: Work = Work::ZERO;
    /// See [`Compliance::PAIR`]: by default an entry is one stored value read.
    const BASE: Work = Work::new(0, 8, 0);
    /// See [`Compliance::PAIR`].
    const DIAG: Work = Work::ZERO;
    /// How many stored values row `i` combines (1 for a stored matrix).
    fn support(&self, _i: usize) -> u64 {
        1
    }
}

/// A dense compliance matrix.
impl Compliance for DMatrix<f64> {
    fn prepare(&mut self, _j: usize) -> Result<(), BaselineError> {
        Ok(())
    }
    fn entry(&self, i: usize, j: usize) -> f64 {
        self[(i, j)]
    }
}

/// The solution of one contact solve.
#[derive(Debug, Clone, Default)]
pub struct ContactSolution {
    /// Active candidates, ascending.
    pub active: Vec<usize>,
    /// Their forces (N), `>= 0`, in the order of `active`.
    pub force: Vec<f64>,
    /// Active-set iterations made.
    pub iterations: usize,
    /// Counted work of the solve (`skelbench_method::work`), accumulated iteration by
    /// iteration by [`iteration_work`] from the sizes each touched.
    pub work: Work,
}

/// The sizes one active-set iteration touched, for its counted work.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct IterationSizes {
    /// Active candidates `m` (the order of the solved system).
    pub active: u64,
    /// The sum of their rows' supports.
    pub active_support: u64,
    /// Free candidates checked for penetration (0 when a force pulled and the check was skipped).
    pub checked: u64,
    /// The sum of their rows' supports.
    pub checked_support: u64,
    /// The iteration settled (its forces copied out).
    pub settled: bool,
}

/// The counted work of one active-set iteration from its sizes, for a compliance `C`:
/// - the `m x m` matrix: per entry two [`Compliance::entry`] calls, an add and a multiply, the
///   entry stored (`m^2 (2 BASE + 2 flops + 8 written) + 2 m S_A ROW + 2 S_A^2 PAIR + 2 m DIAG`,
///   `S_A` the sum of the active rows' supports);
/// - the right-hand side (`m` read and written), nalgebra's Cholesky and solve
///   ([`counted::dense_cholesky`], [`counted::dense_solve`]) and the sign check of the forces
///   (`m` read);
/// - per checked free candidate, `m` entries, multiplies and adds and its penetration read
///   (`q m (BASE + 2 flops + 8 read) + m S_I ROW + S_I S_A PAIR + q (1 flop + 8 read)`);
/// - when it settles, the forces copied out (`m` read and written).
pub fn iteration_work<C: Compliance>(s: IterationSizes) -> Work {
    let (m, q) = (s.active, s.checked);
    let mut w = (C::BASE.times(2) + Work::new(2, 0, 8)).times(m * m) + C::ROW.times(2 * m * s.active_support)
        + C::PAIR.times(2 * s.active_support * s.active_support)
        + C::DIAG.times(2 * m);
    if m > 0 {
        w += Work::new(0, 8 * m, 8 * m) + counted::dense_cholesky(m) + counted::dense_solve(m);
    }
    w += Work::new(0, 8 * m, 0);
    w += (C::BASE + Work::new(2, 8, 0)).times(q * m) + C::ROW.times(m * s.checked_support)
        + C::PAIR.times(s.checked_support * s.active_support)
        + Work::new(1, 8, 0).times(q);
    if s.settled {
        w += Work::new(0, 8 * m, 8 * m);
    }
    w
}

fn iteration_work_of<C: Compliance>(_c: &C, s: IterationSizes) -> Work {
    iteration_work::<C>(s)
}

/// Counted work of the solve's start on `n` candidates: the largest penetration and the first
/// active set (`2 n` values read).
pub fn start_work(n: u64) -> Work {
    Work::new(0, 16 * n, 0)
}

/// Tallies (instrumented count) the work of one [`Compliance::entry`] call.
#[inline]
fn tally_entry<C: Compliance>(_c: &C, _i: usize, _j: usize) {
    #[cfg(test)]
    {
        let w = C::BASE + C::ROW.times(_c.support(_i)) + C::PAIR.times(_c.support(_i) * _c.support(_j)) + if _i == _j { C::DIAG } else { Work::ZERO };
        tally!(w.flops, w.bytes_read, w.bytes_written);
    }
}

impl ContactSolution {
    /// Total normal force (N).
    pub fn total(&self) -> f64 {
        self.force.iter().sum()
    }
}

/// Solves the contact problem for the penetrations `p` (m) of the candidates into `out`.
pub fn solve(c: &mut impl Compliance, p: &[f64], out: &mut ContactSolution) -> Result<(), BaselineError> {
    let n = p.len();
    let pmax = p.iter().copied().fold(0.0f64, f64::max);
    out.active.clear();
    out.force.clear();
    out.iterations = 0;
    out.work = start_work(n as u64);
    tally!(0, 16 * n, 0);
    if pmax <= 0.0 {
        return Ok(());
    }
    let tol = PENETRATION_TOLERANCE * pmax;
    let mut active: Vec<bool> = p.iter().map(|&x| x > 0.0).collect();
    let mut seen: Vec<Vec<bool>> = Vec::new();
    for it in 1..=MAX_ACTIVE_SET_ITERATIONS {
        out.iterations = it;
        let a: Vec<usize> = (0..n).filter(|&i| active[i]).collect();
        for &j in &a {
            c.prepare(j)?;
        }
        let m = a.len();
        let mut sizes = IterationSizes { active: m as u64, active_support: a.iter().map(|&i| c.support(i)).sum(), ..IterationSizes::default() };
        let lambda = if m == 0 {
            DVector::zeros(0)
        } else {
            let cm = DMatrix::from_fn(m, m, |r, s| {
                tally_entry(c, a[r], a[s]);
                tally_entry(c, a[s], a[r]);
                tally!(2, 0, 8);
                0.5 * (c.entry(a[r], a[s]) + c.entry(a[s], a[r]))
            });
            let rhs = DVector::from_iterator(m, a.iter().map(|&i| {
                tally!(0, 8, 8);
                p[i]
            }));
            // Library calls (nalgebra): counted from their known operation counts at the sizes
            // they receive.
            let _w = counted::dense_cholesky(m as u64) + counted::dense_solve(m as u64);
            tally!(_w.flops, _w.bytes_read, _w.bytes_written);
            let chol = cm.cholesky().ok_or_else(|| BaselineError::ContactNotSettled {
                iterations: it,
                cause: format!("capacitance matrix of {m} nodes is not positive definite"),
            })?;
            chol.solve(&rhs)
        };
        let mut changed = false;
        for (r, &i) in a.iter().enumerate() {
            tally!(0, 8, 0);
            if lambda[r] < 0.0 {
                active[i] = false;
                changed = true;
            }
        }
        if !changed {
            for i in 0..n {
                if active[i] {
                    continue;
                }
                sizes.checked += 1;
                sizes.checked_support += c.support(i);
                let w: f64 = a
                    .iter()
                    .enumerate()
                    .map(|(r, &j)| {
                        tally_entry(c, i, j);
                        tally!(2, 8, 0);
                        c.entry(i, j) * lambda[r]
                    })
                    .sum::<f64>()
                    - p[i];
                tally!(1, 8, 0);
                if w < -tol {
                    active[i] = true;
                    changed = true;
                }
            }
        }
        if !changed {
            sizes.settled = true;
            out.work += iteration_work_of(c, sizes);
            tally!(0, 8 * m, 8 * m);
            out.active = a;
            out.force = lambda.iter().copied().collect();
            return Ok(());
        }
        out.work += iteration_work_of(c, sizes);
        if seen.contains(&active) {
            return Err(BaselineError::ContactNotSettled {
                iterations: it,
                cause: "the active set cycles".into(),
            });
        }
        seen.push(active.clone());
    }
    Err(BaselineError::ContactNotSettled {
        iterations: MAX_ACTIVE_SET_ITERATIONS,
        cause: "the active set kept changing".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of springs to ground with coupling: an SPD compliance, a known answer by brute
    /// force over all active sets.
    fn compliance(n: usize) -> DMatrix<f64> {
        let k = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                3.0
            } else if i.abs_diff(j) == 1 {
                -1.0
            } else {
                0.0
            }
        });
        k.try_inverse().unwrap()
    }

    #[test]
    fn matches_brute_force_enumeration() {
        let n = 6;
        let mut c = compliance(n);
        let p = [0.3, -0.1, 0.5, 0.2, -0.4, 0.05];
        let mut sol = ContactSolution::default();
        solve(&mut c, &p, &mut sol).unwrap();
        // Brute force: the unique set whose solution satisfies every condition.
        let mut found = 0;
        for mask in 0u32..(1 << n) {
            let a: Vec<usize> = (0..n).filter(|i| mask & (1 << i) != 0).collect();
            let m = a.len();
            let lam = if m == 0 {
                DVector::zeros(0)
            } else {
                let cm = DMatrix::from_fn(m, m, |r, s| c[(a[r], a[s])]);
                cm.cholesky().unwrap().solve(&DVector::from_iterator(m, a.iter().map(|&i| p[i])))
            };
            let ok_l = lam.iter().all(|&l| l >= 0.0);
            let ok_w = (0..n).filter(|i| !a.contains(i)).all(|i| {
                (0..m).map(|r| c[(i, a[r])] * lam[r]).sum::<f64>() - p[i] >= -1e-12
            });
            if ok_l && ok_w {
                found += 1;
                assert_eq!(a, sol.active);
                for r in 0..m {
                    assert!((lam[r] - sol.force[r]).abs() <= 1e-12 * lam.amax());
                }
            }
        }
        assert_eq!(found, 1, "an SPD LCP has exactly one solution");
    }

    /// The solve's counted work, accumulated from each iteration's sizes, equals the
    /// instrumented count over the solve (one or two active-set iterations: a pulling node
    /// dropped).
    #[test]
    fn counted_work_matches_the_instrumented_count() {
        let mut c = compliance(6);
        let mut most = 0;
        for p in [[0.3, -0.1, 0.5, 0.2, -0.4, 0.05], [0.5, 0.05, 0.5, 0.45, 0.02, 0.45], [0.3, 0.29, 0.3, 0.31, 0.3, 0.3], [-1.0, -1.0, 0.1, -1.0, -1.0, -1.0]] {
            let mut sol = ContactSolution::default();
            let _ = skelbench_method::work::tally::take();
            solve(&mut c, &p, &mut sol).unwrap();
            let counted = skelbench_method::work::tally::take();
            println!("penetrations {p:?}: {} iterations, {} active, work {:?}, instrumented {counted:?}", sol.iterations, sol.active.len(), sol.work);
            assert_eq!(sol.work, counted);
            assert!(sol.work.flops > 0);
            most = most.max(sol.iterations);
        }
        assert!(most >= 2, "a case drops a pulling node (several iterations)");
    }

    #[test]
    fn no_penetration_no_force() {
        let mut c = compliance(4);
        let mut sol = ContactSolution::default();
        solve(&mut c, &[-1.0, -2.0, 0.0, -0.5], &mut sol).unwrap();
        assert!(sol.active.is_empty() && sol.total() == 0.0);
    }
}
