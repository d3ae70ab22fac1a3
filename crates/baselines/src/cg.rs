//! Jacobi-preconditioned conjugate gradients for `A x = b` with some unknowns held at given
//! values (Hestenes and Stiefel 1952; Saad, *Iterative Methods for Sparse Linear Systems*,
//! alg. 9.1), warm-started, with a residual stopping rule and an iteration budget.
//!
//! Stopping rule: stop when `|| r ||_2 <= tolerance * || b_free ||_2` (the residual of the free
//! unknowns against their load, `b` minus the held unknowns' contribution) or when the budget
//! is spent (the result is then the truncated iterate, reported as not converged). A residual
//! that becomes non-finite or grows past [`DIVERGENCE_FACTOR`] times its start is an error.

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
        // Norm of the free load: b_free = b - A x_held on the free unknowns.
        for (i, (q, &hx)) in self.q.iter_mut().zip(held).enumerate() {
            *q = if hx { x[i] } else { 0.0 };
        }
        a.mul(&self.q, &mut self.z);
        let bnorm = (0..n).filter(|&i| !held[i]).map(|i| (b[i] - self.z[i]).powi(2)).sum::<f64>().sqrt();
        a.mul(x, &mut self.q);
        for i in 0..n {
            self.r[i] = if held[i] { 0.0 } else { b[i] - self.q[i] };
        }
        let mut rnorm = norm(&self.r);
        if bnorm == 0.0 {
            // No load on the free unknowns: the solution is exactly zero there. (Iterating from a
            // warm start instead would shrink it by the tolerance each update until it
            // underflowed and the curvature p^T A p came out zero.)
            for i in 0..n {
                if !held[i] {
                    x[i] = 0.0;
                }
            }
            return Ok(CgReport { iterations: 0, relative_residual: 0.0, converged: true });
        }
        let scale = bnorm;
        let start = rnorm;
        for i in 0..n {
            self.z[i] = self.r[i] * self.inv_diag[i];
        }
        self.p.copy_from_slice(&self.z);
        let mut rz = dot(&self.r, &self.z);
        let mut it = 0;
        while it < budget && rnorm > tolerance * scale {
            a.mul(&self.p, &mut self.q);
            for i in 0..n {
                if held[i] {
                    self.q[i] = 0.0;
                }
            }
            let pq = dot(&self.p, &self.q);
            if !(pq > 0.0) {
                return Err(BaselineError::Diverged(format!("p^T A p = {pq:e} at iteration {it}: the network is not positive definite")));
            }
            let alpha = rz / pq;
            for i in 0..n {
                x[i] += alpha * self.p[i];
                self.r[i] -= alpha * self.q[i];
            }
            rnorm = norm(&self.r);
            it += 1;
            if !rnorm.is_finite() || rnorm > DIVERGENCE_FACTOR * start {
                return Err(BaselineError::Diverged(format!("residual {rnorm:e} after {it} iterations (started at {start:e})")));
            }
            for i in 0..n {
                self.z[i] = self.r[i] * self.inv_diag[i];
            }
            let rz_new = dot(&self.r, &self.z);
            let beta = rz_new / rz;
            rz = rz_new;
            for i in 0..n {
                self.p[i] = self.z[i] + beta * self.p[i];
            }
        }
        Ok(CgReport { iterations: it, relative_residual: rnorm / scale, converged: rnorm <= tolerance * scale })
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.r.len() * 8 * 5
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}
