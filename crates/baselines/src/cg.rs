//! Jacobi-preconditioned conjugate gradients for `A x = b` with some unknowns held at given
//! values (Hestenes and Stiefel 1952; Saad, *Iterative Methods for Sparse Linear Systems*,
//! alg. 9.1), warm-started, with a residual stopping rule and an iteration budget.
//!
//! Stopping rule: stop when `|| r ||_2 <= tolerance * || b_free ||_2` (the residual of the free
//! unknowns against their load, `b` minus the held unknowns' contribution) or when the budget
//! is spent (the result is then the truncated iterate, reported as not converged). A residual
//! that becomes non-finite or grows past [`DIVERGENCE_FACTOR`] times its start is an error.

use skelbench_method::work::TRANSCENDENTAL as T;
use skelbench_method::{tally, Work};

use crate::counted;
use crate::error::BaselineError;
use crate::sparse::SymmetricMatrix;

/// Growth of the residual over its initial value that counts as divergence.
pub const DIVERGENCE_FACTOR: f64 = 1e6;

/// What one solve did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CgReport {
    /// Iterations made.
    pub iterations: usize,
    /// Final `|| r || / || b_free ||`.
    pub relative_residual: f64,
    /// Whether the tolerance was met.
    pub converged: bool,
    /// Counted work of the solve ([`Cg::work`] of its sizes).
    pub work: Work,
}

/// Work vectors of the solver.
#[derive(Debug, Clone, Default)]
pub struct Cg {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    inv_diag: Vec<f64>,
}

impl Cg {
    /// Work vectors for `a`.
    pub fn new(a: &SymmetricMatrix) -> Cg {
        let n = a.n();
        tally!(n, 8 * n, 8 * n);
        let inv_diag = a.diagonal().iter().map(|&d| if d > 0.0 { 1.0 / d } else { 1.0 }).collect();
        Cg { r: vec![0.0; n], z: vec![0.0; n], p: vec![0.0; n], q: vec![0.0; n], inv_diag }
    }

    /// Solves `A x = b` on the unknowns where `held[i]` is false, `x[i]` kept where it is true,
    /// starting from `x`, with at most `budget` iterations.
    pub fn solve(
        &mut self,
        a: &SymmetricMatrix,
        b: &[f64],
        held: &[bool],
        x: &mut [f64],
        tolerance: f64,
        budget: usize,
    ) -> Result<CgReport, BaselineError> {
        let n = a.n();
        let nnz = a.nnz() as u64;
        // Norm of the free load: b_free = b - A x_held on the free unknowns.
        let mut held_count = 0u64;
        for (i, (q, &hx)) in self.q.iter_mut().zip(held).enumerate() {
            tally!(0, 1, 8);
            *q = if hx {
                held_count += 1;
                tally!(0, 8, 0);
                x[i]
            } else {
                0.0
            };
        }
        a.mul(&self.q, &mut self.z);
        let bnorm = (0..n)
            .filter(|&i| {
                tally!(0, 1, 0);
                !held[i]
            })
            .map(|i| {
                tally!(2 + T, 16, 0);
                (b[i] - self.z[i]).powi(2)
            })
            .sum::<f64>()
            .sqrt();
        tally!(T, 0, 0);
        a.mul(x, &mut self.q);
        for i in 0..n {
            tally!(0, 1, 8);
            self.r[i] = if held[i] {
                0.0
            } else {
                tally!(1, 16, 0);
                b[i] - self.q[i]
            };
        }
        let mut rnorm = norm(&self.r);
        let sizes = CgSizes { n: n as u64, nnz, held: held_count, iterations: 0, zero_load: bnorm == 0.0 };
        if bnorm == 0.0 {
            // No load on the free unknowns: the solution is exactly zero there. (Iterating from a
            // warm start instead would shrink it by the tolerance each update until it
            // underflowed and the curvature p^T A p came out zero.)
            for i in 0..n {
                tally!(0, 1, 0);
                if !held[i] {
                    tally!(0, 0, 8);
                    x[i] = 0.0;
                }
            }
            return Ok(CgReport { iterations: 0, relative_residual: 0.0, converged: true, work: Cg::work(sizes) });
        }
        let scale = bnorm;
        let start = rnorm;
        for i in 0..n {
            tally!(1, 16, 8);
            self.z[i] = self.r[i] * self.inv_diag[i];
        }
        self.p.copy_from_slice(&self.z);
        tally!(0, 8 * n, 8 * n);
        let mut rz = dot(&self.r, &self.z);
        let mut it = 0;
        while it < budget && rnorm > tolerance * scale {
            a.mul(&self.p, &mut self.q);
            for i in 0..n {
                tally!(0, 1, 0);
                if held[i] {
                    tally!(0, 0, 8);
                    self.q[i] = 0.0;
                }
            }
            let pq = dot(&self.p, &self.q);
            if !(pq > 0.0) {
                return Err(BaselineError::Diverged(format!("p^T A p = {pq:e} at iteration {it}: the network is not positive definite")));
            }
            let alpha = rz / pq;
            tally!(1, 0, 0);
            for i in 0..n {
                tally!(4, 32, 16);
                x[i] += alpha * self.p[i];
                self.r[i] -= alpha * self.q[i];
            }
            rnorm = norm(&self.r);
            it += 1;
            if !rnorm.is_finite() || rnorm > DIVERGENCE_FACTOR * start {
                return Err(BaselineError::Diverged(format!("residual {rnorm:e} after {it} iterations (started at {start:e})")));
            }
            for i in 0..n {
                tally!(1, 16, 8);
                self.z[i] = self.r[i] * self.inv_diag[i];
            }
            let rz_new = dot(&self.r, &self.z);
            let beta = rz_new / rz;
            tally!(1, 0, 0);
            rz = rz_new;
            for i in 0..n {
                tally!(2, 16, 8);
                self.p[i] = self.z[i] + beta * self.p[i];
            }
        }
        Ok(CgReport {
            iterations: it,
            relative_residual: rnorm / scale,
            converged: rnorm <= tolerance * scale,
            work: Cg::work(CgSizes { iterations: it as u64, ..sizes }),
        })
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.r.len() * 8 * 5
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    tally!(2 * a.len(), 16 * a.len(), 0);
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    tally!(T, 0, 0);
    dot(a, a).sqrt()
}

/// The sizes a CG solve touched, for its counted work ([`Cg::work`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CgSizes {
    /// Unknowns.
    pub n: u64,
    /// Stored entries of the matrix.
    pub nnz: u64,
    /// Held (prescribed) unknowns.
    pub held: u64,
    /// Iterations made.
    pub iterations: u64,
    /// The load was zero (the solve returned before iterating).
    pub zero_load: bool,
}

impl Cg {
    /// Counted work of the preconditioner: `n` divisions of the diagonal, read and written (the
    /// search of the diagonal entries in their columns not counted).
    pub fn diagonal_work(n: u64) -> Work {
        Work::new(n, 8 * n, 8 * n)
    }

    /// The counted work of a solve of sizes `s` (`f = n - held` free unknowns, `M` one product
    /// [`counted::spmv`]), as the loops are written: the held values gathered (`n` flags read,
    /// `8 held` read, `8 n` written), a product, the load's norm over the free unknowns
    /// (`2 + T` flops and 16 bytes each, `n` flags, a root), a product, the residual (`n` flags
    /// and `8 n` written, 1 flop and 16 bytes per free unknown), its norm (`2 n + T` flops,
    /// `16 n` bytes); a zero load then writes the free unknowns (`n` flags, `8 f` written);
    /// else the preconditioned residual, the direction and their dot (`3 n` flops, `40 n`
    /// read, `16 n` written) and then per iteration a product, the held rows zeroed (`n`
    /// flags, `8 held` written) and `13 n + 2 + T` flops, `112 n` bytes read and `32 n`
    /// written (two dots, the updates of `x` and `r`, the norm, the preconditioner, the
    /// direction). The flags are `bool`s, one byte each.
    pub fn work(s: CgSizes) -> Work {
        let (n, f, h) = (s.n, s.n - s.held, s.held);
        let spmv = counted::spmv(s.nnz, n);
        let mut w = Work::new(0, n + 8 * h, 8 * n) + spmv.times(2) + Work::new((2 + T) * f + T, n + 16 * f, 0);
        w += Work::new(f, n + 16 * f, 8 * n) + Work::new(2 * n + T, 16 * n, 0);
        if s.zero_load {
            return w + Work::new(0, n, 8 * f);
        }
        w += Work::new(n, 16 * n, 8 * n) + Work::new(0, 8 * n, 8 * n) + Work::new(2 * n, 16 * n, 0);
        w + (spmv + Work::new(0, n, 8 * h) + Work::new(13 * n + 2 + T, 112 * n, 32 * n)).times(s.iterations)
    }
}
