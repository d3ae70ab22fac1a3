//! Sparse symmetric matrices of the baselines: assembly from element blocks with the clamped
//! degrees of freedom eliminated, the product with a vector, and the sparse Cholesky factor
//! (faer's supernodal/simplicial `LL^T` with an approximate-minimum-degree ordering).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};

use skelbench_method::{tally, Work};

use crate::counted;
use crate::error::BaselineError;

/// The map from node degrees of freedom (`3 node + component`) to the unknowns of the reduced
/// system; clamped dofs have none.
#[derive(Debug, Clone)]
pub struct DofMap {
    /// For each node dof, its unknown, or `usize::MAX` when clamped.
    pub unknown: Vec<usize>,
    /// Number of unknowns.
    pub count: usize,
}

/// Marks clamped dofs.
pub const CLAMPED: usize = usize::MAX;

impl DofMap {
    /// Three dofs per node of `nodes`, those of `clamped` nodes removed.
    pub fn new(nodes: usize, clamped: &[usize]) -> DofMap {
        let mut fixed = vec![false; nodes];
        for &c in clamped {
            fixed[c] = true;
        }
        let mut unknown = vec![CLAMPED; 3 * nodes];
        let mut count = 0;
        for n in 0..nodes {
            if !fixed[n] {
                for c in 0..3 {
                    unknown[3 * n + c] = count;
                    count += 1;
                }
            }
        }
        DofMap { unknown, count }
    }

    /// The unknown of node `n`, component `c`, if free.
    #[inline]
    pub fn get(&self, n: usize, c: usize) -> Option<usize> {
        let u = self.unknown[3 * n + c];
        (u != CLAMPED).then_some(u)
    }
}

/// A symmetric sparse matrix, stored in full (both triangles) in compressed columns.
#[derive(Debug, Clone)]
pub struct SymmetricMatrix {
    /// The matrix.
    pub matrix: SparseColMat<usize, f64>,
}

impl SymmetricMatrix {
    /// Assembles `sum_e P_e^T K_e P_e` from element blocks: `elements` yields the element's node
    /// list and its dense stiffness (row-major `(3 nodes) x (3 nodes)`, dof order node-major).
    pub fn assemble<'a>(dofs: &DofMap, elements: impl Iterator<Item = (&'a [usize], &'a [f64])>) -> SymmetricMatrix {
        let mut triplets = Vec::new();
        for (nodes, k) in elements {
            let m = 3 * nodes.len();
            debug_assert_eq!(k.len(), m * m);
            for (a, &na) in nodes.iter().enumerate() {
                for ca in 0..3 {
                    let Some(i) = dofs.get(na, ca) else { continue };
                    for (b, &nb) in nodes.iter().enumerate() {
                        for cb in 0..3 {
                            let Some(j) = dofs.get(nb, cb) else { continue };
                            triplets.push(Triplet::new(i, j, k[(3 * a + ca) * m + 3 * b + cb]));
                        }
                    }
                }
            }
        }
        let matrix = SparseColMat::try_new_from_triplets(dofs.count, dofs.count, &triplets)
            .expect("assembly indices are in range");
        SymmetricMatrix { matrix }
    }

    /// Order of the matrix.
    pub fn n(&self) -> usize {
        self.matrix.nrows()
    }

    /// `y = A x`.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        let sym = self.matrix.symbolic();
        let (ptr, rows, val) = (sym.col_ptr(), sym.row_idx(), self.matrix.val());
        // Symmetric: row i of A is column i.
        for (i, yi) in y.iter_mut().enumerate() {
            tally!(0, 16, 8);
            let mut s = 0.0;
            for k in ptr[i]..ptr[i + 1] {
                tally!(2, 24, 0);
                s += val[k] * x[rows[k]];
            }
            *yi = s;
        }
    }

    /// The diagonal.
    pub fn diagonal(&self) -> Vec<f64> {
        let sym = self.matrix.symbolic();
        let (ptr, rows, val) = (sym.col_ptr(), sym.row_idx(), self.matrix.val());
        (0..self.n()).map(|j| (ptr[j]..ptr[j + 1]).find(|&k| rows[k] == j).map_or(0.0, |k| val[k])).collect()
    }

    /// Stored entries.
    pub fn nnz(&self) -> usize {
        self.matrix.val().len()
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.nnz() * (8 + 8) + (self.n() + 1) * 8
    }
}

/// The sparse Cholesky factor `A = L L^T` of a symmetric positive definite matrix.
pub struct Cholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    n: usize,
    /// Stored entries of the factorised matrix (both triangles).
    a_nnz: usize,
}

impl std::fmt::Debug for Cholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Cholesky {{ n: {}, factor entries: {} }}", self.n, self.values.len())
    }
}

impl Cholesky {
    /// Factorises `a` (its lower triangle is read).
    pub fn new(a: &SymmetricMatrix) -> Result<Cholesky, BaselineError> {
        let m = a.matrix.as_ref();
        let symbolic = factorize_symbolic_cholesky(m.symbolic(), Side::Lower, SymmetricOrdering::Amd, Default::default())
            .map_err(|e| BaselineError::Factorisation(format!("{e:?}")))?;
        let mut values = vec![0.0; symbolic.len_val()];
        let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let mut buf = MemBuffer::new(req);
        symbolic
            .factorize_numeric_llt::<f64>(
                &mut values,
                m,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .map_err(|e| BaselineError::Factorisation(format!("{e:?} (is every rigid motion clamped?)")))?;
        let chol = Cholesky { symbolic, values, n: a.n(), a_nnz: a.nnz() };
        // Library call (faer): counted from the factor's structure.
        let _w = chol.factor_work_of(a.nnz());
        tally!(_w.flops, _w.bytes_read, _w.bytes_written);
        Ok(chol)
    }

    /// The factor's column counts (diagonal included, supernodes' dense blocks as stored).
    pub fn column_counts(&self) -> Vec<u64> {
        use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => s.col_ptr().windows(2).map(|w| (w[1] - w[0]) as u64).collect(),
            SymbolicCholeskyRaw::Supernodal(s) => {
                let (begin, end, rows) = (s.supernode_begin(), s.supernode_end(), s.col_ptr_for_row_idx());
                let mut out = Vec::with_capacity(self.n);
                for k in 0..s.n_supernodes() {
                    let cols = end[k] - begin[k];
                    let below = (rows[k + 1] - rows[k]) as u64;
                    out.extend((0..cols).map(|j| (cols - j) as u64 + below));
                }
                out
            }
        }
    }

    fn factor_work_of(&self, nnz_a: usize) -> Work {
        counted::sparse_cholesky(self.column_counts().into_iter(), ((nnz_a + self.n) / 2) as u64)
    }

    /// Counted work of the factorisation ([`counted::sparse_cholesky`] of
    /// [`Cholesky::column_counts`]; an estimate, see there).
    pub fn factor_work(&self) -> Work {
        self.factor_work_of(self.a_nnz)
    }

    /// Counted work of one [`Cholesky::solve_in_place`] with `k` right-hand sides
    /// ([`counted::sparse_solve`] of the factor's stored entries, `k` times).
    pub fn solve_work(&self, k: usize) -> Work {
        counted::sparse_solve(self.values.len() as u64, self.n as u64).times(k as u64)
    }

    /// Solves `A X = B` in place for the columns of `b` (`n x k`, column-major, `k = b.len() / n`).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let k = b.len() / self.n;
        assert_eq!(b.len(), k * self.n);
        // Library call (faer): counted from the factor's stored entries and the `k` it receives.
        let _w = self.solve_work(k);
        tally!(_w.flops, _w.bytes_read, _w.bytes_written);
        let rhs = MatMut::from_column_major_slice_mut(b, self.n, k);
        let req = self.symbolic.solve_in_place_scratch::<f64>(k, Par::Seq);
        let mut buf = MemBuffer::new(req);
        LltRef::<usize, f64>::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut buf),
        );
    }

    /// Entries of the factor.
    pub fn factor_entries(&self) -> usize {
        self.values.len()
    }

    /// Bytes held (values; the symbolic structure is counted as one index per value).
    pub fn memory_bytes(&self) -> usize {
        self.values.len() * 16
    }
}
