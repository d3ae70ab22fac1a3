//! The mass-spring network run as an interactive simulation runs it: one implicit-Euler time
//! step per haptic tick, with a matrix factorised once in build and the probe as a constraint.
//!
//! **The model.** The network of [`crate::mass_spring::SpringNetwork`] (springs on every mesh
//! edge, constants identified from linear FEM after Lloyd, Székely and Harders 2007, the clamped
//! faces' nodes fixed), linearised at rest (stiffness `K` in N/m on the free dofs; the suite's
//! displacements are at most 2 % of the block's height, where the springs' rotation is a
//! second-order effect), with lumped masses `M = diag(m_i)`, `m_i = rho sum_(tets of i) V / 4`
//! (kg), and mass-proportional ("ether") damping `C = alpha M` (1/s):
//!
//! `M a + C v + K u = f_ext + f_contact`.
//!
//! **One tick** of length `h` (s) by implicit (backward) Euler (Baraff and Witkin 1998, "Large
//! steps in cloth simulation"; for a linear network it needs no Newton iteration):
//!
//! `A v' = M v + h (f_ext + f_contact - K u)`, `u' = u + h v'`, `A = (1 + h alpha) M + h^2 K`.
//!
//! `A` is symmetric positive definite (`M > 0`), constant, and factorised once in build
//! (faer's sparse Cholesky, [`crate::sparse::Cholesky`]); a tick is one sparse
//! forward/back substitution. It is unconditionally stable.
//!
//! **The probe** (`indent`) is a rigid frictionless sphere whose depth the tick prescribes; the
//! contact is a constraint on the top-face nodes' `z`, solved exactly within the tick: with the
//! unconstrained step `v0 = A^-1 (M v + h (f_ext - K u))` and contact forces `g_j >= 0` (N, pushing
//! the node down), `v' = v0 - h sum_j g_j A^-1 e_zj`, and the non-penetration condition
//! `u'_z,i <= -p_i` (`p_i` the sphere's penetration into the undeformed face at node `i`) is the
//! linear complementarity problem
//!
//! `w = h^2 C g - q >= 0`, `g >= 0`, `w_i g_i = 0`, `C_ij = (A^-1)_(zi, zj)`, `q_i = p_i + u_z,i + h v0_z,i`
//!
//! solved by the active-set iteration of [`crate::capacitance`] (James and Pai 1999). The
//! contact points are those of sphere-against-triangle-mesh collision: every top-face vertex
//! under the sphere, the point of every top-face edge nearest the sphere's axis (when inside the
//! edge and under the sphere), and the point of the triangle right under the axis (`p = d`); an
//! edge or face point's row `c_i` spreads its `z` over its nodes by their interpolation weights
//! (`u_z,i = c_i . u_z`, and its force `g_i c_i` onto them), so the sphere holds the face down
//! even where the contact patch (radius `sqrt(2 R d)`, 1.1-2.2 mm at 0.25-1 mm) holds no mesh
//! node. The gap is vertical and measured from the undeformed face, as in the linear reference.
//! The columns `A^-1 e_zj` of every top-face node are computed in build, so a tick never solves
//! for them. The force the probe feels is `sum_j g_j` (+z): at rest
//! it is the static contact force; while the probe moves it includes the inertia of the block.
//! `force` loads apply the footprint's consistent nodal loads ([`crate::footprint`]) as
//! `f_ext`; the depth reported is the footprint's mean `-u_z`.
//!
//! **Damping.** `alpha = 2 zeta omega_1` makes the lowest mode (angular frequency `omega_1`, from
//! inverse iteration on `K x = omega^2 M x` in build) damped with ratio `zeta` (default 1,
//! critical); higher modes are damped less by `C` and strongly by the implicit step itself. The
//! static answer does not depend on `alpha`, only the ticks it takes to settle do.
//!
//! **What the suite measures.** A tick is the update: the suite times one tick per haptic
//! update, and measures the static accuracy after holding the probe still until the response
//! stops changing, reporting the ticks that took ([`skelbench_method::Method::time_step`]).

use std::time::Instant;

use nalgebra::{Point2, Vector3};
use skelbench_method::work::TRANSCENDENTAL as T;
use skelbench_method::{ProbeLoad, ProbeState, Work};
use skelbench_scene::{RenderMesh, Scene};

use crate::capacitance::{self, Compliance, ContactSolution};
use crate::error::BaselineError;
use crate::footprint::TopFace;
use crate::locate::VertexLocation;
use crate::counted;
use crate::mass_spring::{both, SpringNetwork, SpringSummary};
use crate::sparse::{Cholesky, DofMap, SymmetricMatrix};
use crate::tet;
use skelbench_scene::VolumeMesh;

/// The haptic tick (s): one update of a 1 kHz loop.
pub const HAPTIC_TICK: f64 = 1e-3;

/// Inverse-iteration steps for the lowest mode.
const INVERSE_ITERATIONS: usize = 60;

/// Options of a time-stepped configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStepOptions {
    /// Time step (s).
    pub step: f64,
    /// Damping ratio of the lowest mode (dimensionless; 1 is critical).
    pub damping_ratio: f64,
}

impl TimeStepOptions {
    /// One step per 1 kHz haptic tick, the lowest mode critically damped.
    pub const HAPTIC: TimeStepOptions = TimeStepOptions { step: HAPTIC_TICK, damping_ratio: 1.0 };
}

/// What the build found, for the report.
#[derive(Debug, Clone, Copy)]
pub struct TimeStepSummary {
    /// The network's identification.
    pub network: SpringSummary,
    /// Total lumped mass of the free nodes (kg).
    pub mass: f64,
    /// Lowest angular frequency of the clamped network (rad/s).
    pub omega_1: f64,
    /// Mass-proportional damping coefficient `alpha` (1/s).
    pub alpha: f64,
    /// Entries of the Cholesky factor of `A`.
    pub factor_entries: usize,
    /// Top-face contact columns `A^-1 e_z` precomputed.
    pub contact_columns: usize,
    /// Precompute seconds (mesh read excluded).
    pub seconds: f64,
}

/// The time-stepped network of one scene on one volume mesh, with its state.
#[derive(Debug)]
pub struct TimeSteppedSpring {
    k: SymmetricMatrix,
    a: Cholesky,
    dofs: DofMap,
    mass: Vec<f64>,
    location: VertexLocation,
    top: TopFace,
    /// Per top-face node, its column in `columns` (`usize::MAX` if its z is clamped).
    column_of: Vec<usize>,
    /// Per top-face node, its z unknown (`usize::MAX` if clamped).
    z_of: Vec<usize>,
    /// `A^-1 e_zj`, column-major, one column of length `n` per top-face node with a free z.
    columns: Vec<f64>,
    options: TimeStepOptions,
    alpha: f64,
    radius: f64,
    size: Vector3<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    rhs: Vec<f64>,
    ku: Vec<f64>,
    weights: Vec<(usize, f64)>,
    /// The contact point `weights` were formed for.
    weights_point: Option<Point2<f64>>,
    near: Vec<(usize, f64)>,
    /// Top-face edges (pairs of top-face indices).
    edges: Vec<[usize; 2]>,
    rows: Vec<ContactRow>,
    face: Option<([usize; 3], [f64; 3])>,
    penetration: Vec<f64>,
    contact: ContactSolution,
    out: Vec<Vector3<f64>>,
    summary: TimeStepSummary,
    /// Counted work of writing the output (a constant of the mesh).
    output_work: Work,
    last_work: Work,
    build_work: Work,
}

/// A contact point of the sphere on a top-face vertex (`weights = [1, 0]`) or edge: its top-face
/// nodes, their interpolation weights, and its horizontal distance from the sphere's axis (m).
#[derive(Debug, Clone, Copy)]
struct ContactRow {
    nodes: [usize; 2],
    weights: [f64; 2],
    distance: f64,
}

/// Edge and face points closer to a vertex than this (in barycentric coordinates) are left to
/// the vertex's own contact.
const EDGE_INTERIOR: f64 = 1e-6;

/// Relative compliance added to the diagonal of the contact rows' capacitance: the rows of an
/// edge point and its two vertices (or a face point and its three) are linearly dependent, and
/// this keeps every active set's matrix positive definite (a contact stiffness 1e9 times the
/// local one; its effect on the answer is of that order).
const ROW_REGULARISATION: f64 = 1e-9;

/// The capacitance `h^2 c_i^T A^-1 c_j` of the contact rows (`c_i` the row's weights on the
/// top-face nodes' z), read from the precomputed columns.
struct TickCompliance<'a> {
    columns: &'a [f64],
    n: usize,
    column_of: &'a [usize],
    z_of: &'a [usize],
    rows: &'a [ContactRow],
    face: Option<([usize; 3], [f64; 3])>,
    scale: f64,
}

impl TickCompliance<'_> {
    fn row(&self, i: usize) -> ([usize; 3], [f64; 3]) {
        match self.rows.get(i) {
            Some(r) => ([r.nodes[0], r.nodes[1], r.nodes[0]], [r.weights[0], r.weights[1], 0.0]),
            None => self.face.expect("the face row exists"),
        }
    }
}

impl Compliance for TickCompliance<'_> {
    fn prepare(&mut self, _j: usize) -> Result<(), BaselineError> {
        Ok(())
    }
    /// The two rows' nodes and weights (48 bytes each, in their three-slot form), the three
    /// `z` unknowns of row `i` (24 bytes) and the scale's product.
    const BASE: Work = Work::new(1, 48 + 48 + 24, 0);
    /// Per node of row `i`'s support, the three column slots of row `j` (24 bytes).
    const ROW: Work = Work::new(0, 24, 0);
    /// Per pair of the supports, two products and an add, the column's value read.
    const PAIR: Work = Work::new(3, 8, 0);
    /// The regularisation of the diagonal.
    const DIAG: Work = Work::new(2, 0, 0);
    fn support(&self, i: usize) -> u64 {
        let (ni, wi) = self.row(i);
        (0..3).filter(|&a| wi[a] != 0.0 && self.z_of[ni[a]] != usize::MAX).count() as u64
    }
    fn entry(&self, i: usize, j: usize) -> f64 {
        let ((ni, wi), (nj, wj)) = (self.row(i), self.row(j));
        let mut c = 0.0;
        for a in 0..3 {
            let z = self.z_of[ni[a]];
            if wi[a] == 0.0 || z == usize::MAX {
                continue;
            }
            for b in 0..3 {
                let col = self.column_of[nj[b]];
                if wj[b] == 0.0 || col == usize::MAX {
                    continue;
                }
                c += wi[a] * wj[b] * self.columns[col * self.n + z];
            }
        }
        let c = self.scale * c;
        if i == j { c * (1.0 + ROW_REGULARISATION) } else { c }
    }
}

impl TimeSteppedSpring {
    /// Identifies and assembles the network, lumps the masses, finds the lowest mode, factorises
    /// `A` and precomputes every top-face contact column.
    pub fn new(scene: &Scene, volume: &VolumeMesh, render: &RenderMesh, options: TimeStepOptions) -> Result<TimeSteppedSpring, BaselineError> {
        let t0 = Instant::now();
        if !(options.step > 0.0 && options.step.is_finite() && options.damping_ratio >= 0.0 && options.damping_ratio.is_finite()) {
            return Err(BaselineError::BadProbe(format!("time step {} s and damping ratio {} must be finite, the step positive", options.step, options.damping_ratio)));
        }
        let network = SpringNetwork::new(scene, volume)?;
        let (k, dofs) = (network.stiffness, network.dofs);
        let n = dofs.count;
        // Lumped masses: a quarter of each tetrahedron's mass to each of its nodes.
        let mut node_mass = vec![0.0; volume.nodes.len()];
        for (t, tet) in volume.tetrahedra.iter().enumerate() {
            let x = tet.map(|i| volume.nodes[i]);
            let (vol, _) = tet::gradients(&x).ok_or_else(|| BaselineError::MeshInvalid {
                file: volume.path.clone(),
                field: format!("tetrahedra[{t}]"),
                message: "degenerate element".into(),
            })?;
            for &i in tet {
                node_mass[i] += scene.material.density * vol / 4.0;
            }
        }
        let mut mass = vec![0.0; n];
        for (i, &m) in node_mass.iter().enumerate() {
            for c in 0..3 {
                if let Some(d) = dofs.get(i, c) {
                    mass[d] = m;
                }
            }
        }
        // The lowest mode by inverse iteration, K x = omega^2 M x; a singular network fails here.
        let kf = Cholesky::new(&k).map_err(|e| match e {
            BaselineError::Factorisation(m) => BaselineError::Factorisation(format!("the spring network's stiffness is singular: {m}")),
            e => e,
        })?;
        let (omega_1, inverse_steps) = lowest_frequency(&k, &kf, &mass);
        let mut build_work = crate::mass_spring::network_build_work(volume.tetrahedra.len() as u64, (network.summary.springs - network.summary.zero_springs) as u64)
            + kf.factor_work()
            + inverse_iteration_work(n as u64, k.nnz() as u64, inverse_steps).times(1)
            + kf.solve_work(1).times(inverse_steps);
        drop(kf);
        let alpha = 2.0 * options.damping_ratio * omega_1;
        let h = options.step;
        // A = (1 + h alpha) M + h^2 K, assembled on K's pattern (K holds every diagonal entry).
        let mut a_mat = k.clone();
        {
            let sym = a_mat.matrix.symbolic();
            let (ptr, rows) = (sym.col_ptr().to_vec(), sym.row_idx().to_vec());
            let val = a_mat.matrix.val_mut();
            for j in 0..n {
                for q in ptr[j]..ptr[j + 1] {
                    skelbench_method::tally!(2, 16, 8);
                    val[q] *= h * h;
                    if rows[q] == j {
                        skelbench_method::tally!(4, 8, 0);
                        val[q] += (1.0 + h * alpha) * mass[j];
                    }
                }
            }
        }
        let a = Cholesky::new(&a_mat)?;
        // A on K's pattern: per entry 2 flops (its value and row index read, the value written),
        // per diagonal entry 4 more and the mass read.
        build_work += Work::new(2 * a_mat.nnz() as u64 + 4 * n as u64, 16 * a_mat.nnz() as u64 + 8 * n as u64, 8 * a_mat.nnz() as u64) + a.factor_work();
        drop(a_mat);
        let location = VertexLocation::new(volume, &render.vertices)?;
        let top = TopFace::new(volume)?;
        let mut edges: Vec<[usize; 2]> = top.triangles.iter().flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]]).map(|[a, b]| [a.min(b), a.max(b)]).collect();
        edges.sort_unstable();
        edges.dedup();
        let z_of: Vec<usize> = top.nodes.iter().map(|&node| dofs.get(node, 2).unwrap_or(usize::MAX)).collect();
        let mut column_of = vec![usize::MAX; top.nodes.len()];
        let mut with_column = Vec::new();
        for (t, &z) in z_of.iter().enumerate() {
            if z != usize::MAX {
                column_of[t] = with_column.len();
                with_column.push(z);
            }
        }
        let mut columns = vec![0.0; n * with_column.len()];
        skelbench_method::tally!(0, 0, 8 * columns.len());
        for (c, &z) in with_column.iter().enumerate() {
            columns[c * n + z] = 1.0;
        }
        // Solved in blocks of 64 right-hand sides, to bound the solver's scratch.
        for block in columns.chunks_mut(64 * n.max(1)) {
            a.solve_in_place(block);
        }
        build_work += Work::new(0, 0, 8 * columns.len() as u64) + a.solve_work(with_column.len());
        let output_work = location.output_work(&dofs);
        let summary = TimeStepSummary {
            network: network.summary,
            mass: mass.iter().sum::<f64>() / 3.0,
            omega_1,
            alpha,
            factor_entries: a.factor_entries(),
            contact_columns: with_column.len(),
            seconds: t0.elapsed().as_secs_f64(),
        };
        Ok(TimeSteppedSpring {
            k,
            a,
            dofs,
            mass,
            location,
            top,
            column_of,
            z_of,
            columns,
            options,
            alpha,
            radius: scene.probe.radius,
            size: scene.solid.size,
            u: vec![0.0; n],
            v: vec![0.0; n],
            rhs: vec![0.0; n],
            ku: vec![0.0; n],
            weights: Vec::new(),
            weights_point: None,
            near: Vec::new(),
            edges,
            rows: Vec::new(),
            face: None,
            penetration: Vec::new(),
            contact: ContactSolution::default(),
            out: vec![Vector3::zeros(); render.vertices.len()],
            summary,
            output_work,
            last_work: Work::ZERO,
            build_work,
        })
    }

    /// The build's summary.
    pub fn summary(&self) -> TimeStepSummary {
        self.summary
    }

    /// The options.
    pub fn options(&self) -> TimeStepOptions {
        self.options
    }

    /// The displacement (m) on the free dofs, in [`TimeSteppedSpring::dofs`] order.
    pub fn displacement(&self) -> &[f64] {
        &self.u
    }

    /// The velocity (m/s) on the free dofs.
    pub fn velocity(&self) -> &[f64] {
        &self.v
    }

    /// The free dofs.
    pub fn dofs(&self) -> &DofMap {
        &self.dofs
    }

    /// The network's stiffness (N/m).
    pub fn stiffness(&self) -> &SymmetricMatrix {
        &self.k
    }

    /// The lumped mass of each free dof (kg).
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// Back to the rest state it has after [`TimeSteppedSpring::new`]: zero displacement and
    /// velocity, and no contact point, contact rows or contact solution kept from the last
    /// tick (the scratch vectors are overwritten by every tick and need nothing).
    pub fn reset(&mut self) {
        self.u.fill(0.0);
        self.v.fill(0.0);
        self.weights.clear();
        self.weights_point = None;
        self.rows.clear();
        self.face = None;
        self.penetration.clear();
        self.contact = ContactSolution::default();
        self.out.fill(Vector3::zeros());
    }

    fn write_output(&mut self) {
        for (vtx, out) in self.out.iter_mut().enumerate() {
            *out = Vector3::from_fn(|c, _| self.location.at_reduced(vtx, c, &self.dofs, &self.u));
        }
        self.last_work += self.output_work;
    }

    /// The counted work of the last tick (`skelbench_method::work`), accumulated from the sizes
    /// it touched (`n` unknowns, `nnz` stored entries of `K`, the factor's stored entries):
    /// `K u` ([`counted::spmv`]), the right-hand side (`3 n` flops, `24 n` read, `8 n`
    /// written), one sparse solve ([`Cholesky::solve_work`]), the footprint's load or the
    /// contact (its rows, [`crate::footprint::TopFaceCounts`], the capacitance solve's
    /// iterations [`capacitance::iteration_work`], per active row's node one column
    /// subtracted, `4 n` flops, `16 n` read, `8 n` written), the state's update (`2 n` flops,
    /// `24 n` read, `8 n` written) and the output ([`VertexLocation::output_work`]); the
    /// bookkeeping over the contact rows and the footprint's nodes as visited.
    pub fn work(&self) -> Work {
        self.last_work
    }

    /// The counted work of the build: the network ([`crate::mass_spring::network_build_work`],
    /// an estimate), the two factorisations (of `K` for the lowest mode and of `A`,
    /// [`Cholesky::factor_work`], an estimate from the column counts), the inverse iteration
    /// (per step a solve and a product, as run) and one solve per top-face contact column.
    pub fn build_work(&self) -> Work {
        self.build_work
    }

    /// One tick: advances the state by one time step under `probe`; returns the force (N) the
    /// probe feels, the depth (m) and the displacement (m) of every render vertex.
    pub fn update(&mut self, probe: &ProbeState) -> Result<(Vector3<f64>, f64, &[Vector3<f64>]), BaselineError> {
        self.last_work = Work::ZERO;
        let _ = self.top.take_counts();
        let r = self.tick(probe);
        self.last_work += self.top.take_counts().work();
        let (f, d) = r?;
        Ok((f, d, &self.out))
    }

    fn tick(&mut self, probe: &ProbeState) -> Result<(Vector3<f64>, f64), BaselineError> {
        crate::error::check_probe(probe, &self.size, self.radius)?;
        let h = self.options.step;
        let n = self.u.len() as u64;
        // rhs = M v + h (f_ext - K u)
        self.k.mul(&self.u, &mut self.ku);
        for i in 0..self.rhs.len() {
            skelbench_method::tally!(3, 24, 8);
            self.rhs[i] = self.mass[i] * self.v[i] - h * self.ku[i];
        }
        self.last_work += counted::spmv(self.k.nnz() as u64, n) + Work::new(3, 24, 8).times(n) + self.a.solve_work(1);
        let force = match probe.load {
            ProbeLoad::Force(f) => {
                // The footprint's weights depend on the contact point alone: formed when it moves.
                if self.weights_point != Some(probe.point) {
                    self.top.footprint_weights(probe.point, self.radius, &mut self.weights)?;
                    self.weights_point = Some(probe.point);
                }
                for &(t, w) in &self.weights {
                    both(&mut self.last_work, Work::new(0, 16, 0));
                    for c in 0..3 {
                        both(&mut self.last_work, Work::new(0, 16, 0));
                        if let Some(i) = self.dofs.get(self.top.nodes[t], c) {
                            both(&mut self.last_work, Work::new(3, 8, 8));
                            self.rhs[i] += h * w * f[c];
                        }
                    }
                }
                self.a.solve_in_place(&mut self.rhs);
                std::mem::swap(&mut self.v, &mut self.rhs);
                f
            }
            ProbeLoad::Depth(d) => {
                self.a.solve_in_place(&mut self.rhs);
                std::mem::swap(&mut self.v, &mut self.rhs);
                Vector3::new(0.0, 0.0, self.constrain(probe.point, d)?)
            }
        };
        for i in 0..self.u.len() {
            skelbench_method::tally!(2, 16, 8);
            self.u[i] += h * self.v[i];
        }
        // The finiteness check reads the state once more.
        skelbench_method::tally!(0, 8 * n, 0);
        self.last_work += Work::new(2, 24, 8).times(n);
        if !self.u.iter().all(|x| x.is_finite()) {
            return Err(BaselineError::Diverged("non-finite state after a time step".into()));
        }
        let depth = match probe.load {
            ProbeLoad::Depth(d) => d,
            ProbeLoad::Force(_) => {
                let mut counted = Work::ZERO;
                let d = -self
                    .weights
                    .iter()
                    .map(|&(t, w)| {
                        both(&mut counted, Work::new(1, 24, 0));
                        self.z_of[t]
                            .ne(&usize::MAX)
                            .then(|| {
                                both(&mut counted, Work::new(1, 16, 0));
                                w * self.u[self.z_of[t]]
                            })
                            .unwrap_or(0.0)
                    })
                    .sum::<f64>();
                self.last_work += counted;
                d
            }
        };
        self.write_output();
        Ok((force, depth))
    }

    /// Corrects the unconstrained velocity `self.v` for the sphere at depth `d`; returns the
    /// total contact force (N). The contact points are those of the sphere against the top
    /// face's vertices, edges and triangles (see the module doc).
    fn constrain(&mut self, point: Point2<f64>, d: f64) -> Result<f64, BaselineError> {
        let h = self.options.step;
        self.build_rows(point, d);
        let mut counted = Work::ZERO;
        for i in 0..self.penetration.len() {
            let ahead: f64 = if let Some(row) = self.rows.get(i) {
                // The row (40 bytes) read; per node a product and an add.
                both(&mut counted, Work::new(4, 40, 0));
                (0..2).map(|k| row.weights[k] * self.predicted_z_counted(row.nodes[k], &mut counted)).sum()
            } else {
                both(&mut counted, Work::new(6, 48, 0));
                let (nodes, bc) = self.face.expect("the face row exists");
                (0..3).map(|k| bc[k] * self.predicted_z_counted(nodes[k], &mut counted)).sum()
            };
            both(&mut counted, Work::new(1, 8, 8));
            self.penetration[i] += ahead;
        }
        self.last_work += counted;
        let mut c = TickCompliance {
            columns: &self.columns,
            n: self.u.len(),
            column_of: &self.column_of,
            z_of: &self.z_of,
            rows: &self.rows,
            face: self.face,
            scale: h * h,
        };
        capacitance::solve(&mut c, &self.penetration, &mut self.contact)?;
        self.last_work += self.contact.work;
        let n = self.u.len();
        let mut total = 0.0;
        let mut columns = 0u64;
        for (&ci, &g) in self.contact.active.iter().zip(&self.contact.force) {
            let (nodes, weights): (&[usize], &[f64]) = if ci < self.rows.len() {
                (&self.rows[ci].nodes, &self.rows[ci].weights)
            } else {
                let (nodes, bc) = self.face.as_ref().expect("the face row exists");
                (nodes, bc)
            };
            for (&t, &w) in nodes.iter().zip(weights) {
                if w == 0.0 || self.column_of[t] == usize::MAX {
                    continue;
                }
                let col = &self.columns[self.column_of[t] * n..][..n];
                columns += 1;
                for (vi, ai) in self.v.iter_mut().zip(col) {
                    skelbench_method::tally!(4, 16, 8);
                    *vi -= h * g * w * ai;
                }
            }
            total += g;
        }
        // Per active row its force and total (1 flop, 16 bytes; its nodes and weights as in
        // the ahead loop are not read again: the loop reads them from the row, 48 bytes).
        let m = self.contact.active.len() as u64;
        skelbench_method::tally!(m, 64 * m, 0);
        self.last_work += Work::new(4, 16, 8).times(n as u64 * columns) + Work::new(m, 64 * m, 0);
        Ok(total)
    }

    /// The contact rows of the sphere at `point`, depth `d`, into `self.rows` and `self.face`,
    /// with each row's penetration into the undeformed face (m) in `self.penetration`.
    fn build_rows(&mut self, point: Point2<f64>, d: f64) {
        let r = self.radius;
        self.rows.clear();
        // Vertices under the sphere.
        self.top.within(point, r, &mut self.near);
        for &(t, dist) in &self.near {
            self.rows.push(ContactRow { nodes: [t, t], weights: [1.0, 0.0], distance: dist });
        }
        let mut counted = Work::new(0, 16, 40).times(self.near.len() as u64);
        skelbench_method::tally!(0, 16 * self.near.len(), 40 * self.near.len());
        // The point of each edge nearest the sphere's axis, when it is inside the edge.
        for &[a, b] in &self.edges {
            both(&mut counted, Work::new(11, 48, 0));
            let (pa, pb) = (self.top.xy[a], self.top.xy[b]);
            let e = pb - pa;
            let s = (point - pa).dot(&e) / e.norm_squared();
            if s > EDGE_INTERIOR && s < 1.0 - EDGE_INTERIOR {
                both(&mut counted, Work::new(9 + T, 0, 0));
                let dist = (pa + e * s - point).norm();
                if dist < r {
                    both(&mut counted, Work::new(1, 0, 40));
                    self.rows.push(ContactRow { nodes: [a, b], weights: [1.0 - s, s], distance: dist });
                }
            }
        }
        // The point of the triangle right under the axis.
        let face = self.top.locate(point).filter(|(_, bc)| bc.iter().all(|&w| w > EDGE_INTERIOR));
        self.face = face.map(|(t, bc)| (self.top.triangles[t], bc));
        self.penetration.clear();
        for row in &self.rows {
            both(&mut counted, Work::new(counted::SPHERE_GAP + 1, 8, 8));
            self.penetration.push(d - skelbench_contact::sphere_gap(r, row.distance));
        }
        if self.face.is_some() {
            both(&mut counted, Work::new(0, 0, 8));
            self.penetration.push(d);
        }
        self.last_work += counted;
    }

    /// The contact rows of the sphere at `point`, depth `d` (m): per row, its weights on the free
    /// `z` unknowns (in [`TimeSteppedSpring::dofs`] order) and its penetration into the undeformed
    /// face (m). The condition of row `i` is `sum_k w_ik u_k <= -p_i`.
    pub fn contact_rows(&mut self, point: Point2<f64>, d: f64) -> Vec<(Vec<(usize, f64)>, f64)> {
        self.build_rows(point, d);
        let mut out = Vec::new();
        for (i, &p) in self.penetration.iter().enumerate() {
            let pairs: Vec<(usize, f64)> = match self.rows.get(i) {
                Some(row) => (0..2).map(|k| (row.nodes[k], row.weights[k])).collect(),
                None => {
                    let (nodes, bc) = self.face.expect("the face row exists");
                    (0..3).map(|k| (nodes[k], bc[k])).collect()
                }
            };
            let w = pairs.into_iter().filter(|&(t, w)| w != 0.0 && self.z_of[t] != usize::MAX).map(|(t, w)| (self.z_of[t], w)).collect();
            out.push((w, p));
        }
        out
    }

    /// `u_z + h v_z` of top-face node `t` (m), where the unconstrained step takes it (0 for a
    /// clamped node), with its work added to `acc` and the instrumented
    /// count: the unknown read; when free, the state read and 2 flops.
    fn predicted_z_counted(&self, t: usize, acc: &mut Work) -> f64 {
        both(acc, Work::new(0, 8, 0));
        let z = self.z_of[t];
        if z == usize::MAX {
            0.0
        } else {
            both(acc, Work::new(2, 16, 0));
            self.u[z] + self.options.step * self.v[z]
        }
    }

    /// The mass-proportional damping coefficient (1/s).
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.k.memory_bytes()
            + self.a.memory_bytes()
            + self.columns.len() * 8
            + self.dofs.unknown.len() * 8
            + self.location.memory_bytes()
            + self.top.memory_bytes()
            + self.u.len() * 8 * 5
            + self.out.len() * 24
    }
}

/// The lowest angular frequency (rad/s) of `K x = omega^2 M x` (`M` diagonal, `mass`), by
/// inverse iteration with the factor `kf` of `K`, the Rayleigh quotient of the last iterate.
fn lowest_frequency(k: &SymmetricMatrix, kf: &Cholesky, mass: &[f64]) -> (f64, u64) {
    let n = mass.len();
    let mut x: Vec<f64> = (0..n).map(|i| 1.0 + (i % 3) as f64).collect();
    let mut y = vec![0.0; n];
    let mut rq = f64::NAN;
    let mut steps = 0u64;
    skelbench_method::tally!(0, 0, 16 * n);
    for _ in 0..INVERSE_ITERATIONS {
        steps += 1;
        // M x, the M-norm, the normalisation, x . K x, the convergence test (the solve and the
        // product are tallied where they run).
        skelbench_method::tally!(7 * n as u64 + 2 + 2 * T, 56 * n, 16 * n);
        for i in 0..n {
            y[i] = mass[i] * x[i];
        }
        kf.solve_in_place(&mut y);
        let norm = y.iter().zip(mass).map(|(a, m)| a * a * m).sum::<f64>().sqrt();
        for i in 0..n {
            x[i] = y[i] / norm;
        }
        k.mul(&x, &mut y);
        let next = x.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>();
        let settled = (next - rq).abs() <= 1e-12 * next;
        rq = next;
        if settled {
            break;
        }
    }
    (rq.sqrt(), steps)
}

/// Counted work of the inverse iteration's `steps` steps on `n` unknowns, `nnz` entries of
/// `K`, its solves apart: the start (`16 n` written); per step `M x` (`n` flops), the M-norm
/// (`3 n` flops and a root), the normalisation (`n`), the product `K x`
/// ([`counted::spmv`]), `x . K x` (`2 n`), the test (2 flops; with the final square root
/// counted per step, an over-count of one root a step), `56 n` bytes read and `16 n` written besides the product.
fn inverse_iteration_work(n: u64, nnz: u64, steps: u64) -> Work {
    Work::new(0, 0, 16 * n) + (Work::new(7 * n + 2 + 2 * T, 56 * n, 16 * n) + counted::spmv(nnz, n)).times(steps)
}
