//! A mass-spring network over the tetrahedral mesh, brought to static equilibrium each update.
//!
//! Springs on every mesh edge with constants from [`crate::spring`] (Lloyd, Székely and Harders
//! 2007); the clamped faces' nodes are fixed. For the small displacements of the suite the
//! network is linear: its tangent stiffness at rest is `K_s = sum_edges k n n^T (x) [[1, -1],
//! [-1, 1]]` (N/m), and the static equilibrium `K_s u = f` is solved by Jacobi-preconditioned
//! conjugate gradients ([`crate::cg`]), warm-started from the previous update (as a running
//! simulation would be), with the configuration's iteration budget and the stopping rule
//! `|| r || <= tolerance || f ||` (tolerance [`DEFAULT_TOLERANCE`]). A budget spent before the
//! tolerance is met returns the truncated iterate ([`MassSpringReport::converged`] is false):
//! that is what the budget trades. Divergence, a non-positive curvature or a cycling contact set
//! is an error (the suite records the failure with its cause).
//!
//! Loads are those of [`crate::green`]: `force` as the footprint's nodal loads, `indent` as
//! frictionless node-wise contact with the sphere, by an active set whose every step holds the
//! active nodes' `z` at the sphere (`u_z = -p_i`) and solves the rest by CG; the nodes' reactions
//! `lambda_i = -(K_s u)_(i, z)` must not pull and no free candidate may penetrate. The CG budget
//! is shared by all active-set steps of one update.

use std::time::Instant;

use nalgebra::{Point2, Vector3};
use skelbench_method::{ProbeLoad, ProbeState, Work};
use skelbench_scene::{Lame, RenderMesh, Scene};

use crate::capacitance::MAX_ACTIVE_SET_ITERATIONS;
use crate::cg::{Cg, CgReport};
use crate::error::BaselineError;
use crate::fem::clamped_nodes;
use crate::footprint::TopFace;
use crate::locate::VertexLocation;
use crate::sparse::{DofMap, SymmetricMatrix};
use crate::spring::{fit, spring_stiffness, EDGES};
use crate::tet;
use skelbench_scene::VolumeMesh;

/// Dimensionless tolerance of the contact checks: a node pulls when its reaction is below
/// `-CONTACT_TOLERANCE` times the total, a free node penetrates when it passes the sphere by
/// more than `CONTACT_TOLERANCE` times the deepest penetration. It sits above the CG's residual
/// tolerance so that the iterative solve's own error does not flip nodes in and out.
pub const CONTACT_TOLERANCE: f64 = 1e-4;

/// Default relative residual of the stopping rule.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// Solver options of a configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassSpringOptions {
    /// Conjugate-gradient iterations allowed per update.
    pub budget: usize,
    /// Relative residual at which an update stops.
    pub tolerance: f64,
}

impl MassSpringOptions {
    /// A budget of `iterations` per update at the default tolerance.
    pub const fn budget(iterations: usize) -> MassSpringOptions {
        MassSpringOptions { budget: iterations, tolerance: DEFAULT_TOLERANCE }
    }
}

/// What the last update did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MassSpringReport {
    /// CG iterations of the update (all active-set steps).
    pub iterations: usize,
    /// Final relative residual of the last CG solve.
    pub relative_residual: f64,
    /// Whether the stopping rule was met (and, for `indent`, the active set settled).
    pub converged: bool,
    /// Active contact nodes (`indent`).
    pub active_nodes: usize,
    /// Active-set steps (`indent`).
    pub active_set_iterations: usize,
}

/// The network's identification, for the report.
#[derive(Debug, Clone, Copy)]
pub struct SpringSummary {
    /// Springs (mesh edges).
    pub springs: usize,
    /// Springs whose constant came out zero (the non-negative fit dropped them everywhere).
    pub zero_springs: usize,
    /// `sum_e || K_FEM - K_MSM ||_F / sum_e || K_FEM ||_F` over the tetrahedra.
    pub relative_residual: f64,
    /// Precompute seconds (mesh read excluded: identification, assembly, location).
    pub seconds: f64,
}

/// The spring network of one scene on one volume mesh, linearised at rest: the stiffness
/// `K_s` (N/m) on the free dofs (the clamped faces' nodes removed) and the identification's
/// summary. Shared by the static ([`MassSpring`]) and the time-stepped
/// ([`crate::time_stepped::TimeSteppedSpring`]) configurations.
#[derive(Debug, Clone)]
pub struct SpringNetwork {
    /// `K_s` on the free dofs (N/m).
    pub stiffness: SymmetricMatrix,
    /// The free dofs.
    pub dofs: DofMap,
    /// The identification's summary (`seconds` is the identification and assembly time).
    pub summary: SpringSummary,
}

impl SpringNetwork {
    /// Identifies the springs of `volume` for `scene`'s material (one least-squares fit per
    /// tetrahedron, [`crate::spring::fit`]) and assembles `K_s`, ordered by edge so that every
    /// output bit is the same from run to run.
    pub fn new(scene: &Scene, volume: &VolumeMesh) -> Result<SpringNetwork, BaselineError> {
        let t0 = Instant::now();
        let lame = Lame::from(scene.material);
        let clamped = clamped_nodes(scene, volume)?;
        let dofs = DofMap::new(volume.nodes.len(), &clamped);
        let mut edge_k: std::collections::BTreeMap<(usize, usize), f64> = std::collections::BTreeMap::new();
        let (mut res, mut norm) = (0.0, 0.0);
        for (t, tet) in volume.tetrahedra.iter().enumerate() {
            // The element stiffness and the springs' fit: an estimate per tetrahedron.
            skelbench_method::tally!(BUILD_PER_TET, 96, 0);
            let x = tet.map(|n| volume.nodes[n]);
            let kf = tet::stiffness(&x, lame).ok_or_else(|| BaselineError::MeshInvalid {
                file: volume.path.clone(),
                field: format!("tetrahedra[{t}]"),
                message: "degenerate element".into(),
            })?;
            let f = fit(&x, &kf);
            res += f.residual;
            norm += f.norm;
            for (e, &(a, b)) in EDGES.iter().enumerate() {
                let key = (tet[a].min(tet[b]), tet[a].max(tet[b]));
                *edge_k.entry(key).or_insert(0.0) += f.k[e];
            }
        }
        let zero_springs = edge_k.values().filter(|&&k| k == 0.0).count();
        let mut blocks = Vec::with_capacity(edge_k.len());
        let mut pairs = Vec::with_capacity(edge_k.len());
        for (&(a, b), &k) in &edge_k {
            if k == 0.0 {
                continue;
            }
            // One spring as a 2-node element: [[nn, -nn], [-nn, nn]] k.
            let n = (volume.nodes[b] - volume.nodes[a]).normalize();
            let nn = n * n.transpose() * k;
            let mut m = vec![0.0; 36];
            for i in 0..3 {
                for j in 0..3 {
                    m[i * 6 + j] = nn[(i, j)];
                    m[(i + 3) * 6 + j + 3] = nn[(i, j)];
                    m[i * 6 + j + 3] = -nn[(i, j)];
                    m[(i + 3) * 6 + j] = -nn[(i, j)];
                }
            }
            skelbench_method::tally!(0, 0, 8 * 36);
            blocks.push(m);
            pairs.push([a, b]);
        }
        let _ = spring_stiffness; // the per-element form is used by tests and docs
        let stiffness = SymmetricMatrix::assemble(&dofs, pairs.iter().zip(&blocks).map(|(p, m)| (p.as_slice(), m.as_slice())));
        let summary = SpringSummary {
            springs: edge_k.len(),
            zero_springs,
            relative_residual: res / norm,
            seconds: t0.elapsed().as_secs_f64(),
        };
        Ok(SpringNetwork { stiffness, dofs, summary })
    }
}

/// Counted work of a spring network's identification and assembly (an estimate):
/// `BUILD_PER_TET` flops per tetrahedron (its four nodes' positions read, 96 bytes), 36 values
/// written per non-zero spring's block (the triplets' assembly by faer not counted).
pub fn network_build_work(tets: u64, springs: u64) -> Work {
    Work::new(BUILD_PER_TET * tets, 96 * tets, 8 * 36 * springs)
}

/// Adds `w` to the accounting `acc` and to the instrumented count (the bookkeeping over the
/// footprint's nodes and the contact candidates, accounted as it is visited).
#[inline]
pub(crate) fn both(acc: &mut Work, w: Work) {
    *acc += w;
    skelbench_method::tally!(w.flops, w.bytes_read, w.bytes_written);
}

/// Flops counted per tetrahedron for its element stiffness and the springs' fit in a build
/// (an estimate: the 12 x 12 stiffness, the six edge matrices, the 6 x 6 Gram system).
pub const BUILD_PER_TET: u64 = 12 * 12 * 9 + 6 * 144 * 2 + 36 * 144 * 2 + 6 * 6 * 6;

/// The mass-spring model of one scene on one volume mesh.
#[derive(Debug)]
pub struct MassSpring {
    k: SymmetricMatrix,
    dofs: DofMap,
    location: VertexLocation,
    top: TopFace,
    options: MassSpringOptions,
    cg: Cg,
    x: Vec<f64>,
    b: Vec<f64>,
    held: Vec<bool>,
    kx: Vec<f64>,
    radius: f64,
    size: Vector3<f64>,
    weights: Vec<(usize, f64)>,
    near: Vec<(usize, f64)>,
    active: Vec<bool>,
    out: Vec<Vector3<f64>>,
    report: MassSpringReport,
    summary: SpringSummary,
    /// Counted work of writing the output (a constant of the mesh).
    output_work: Work,
    last_work: Work,
    build_work: Work,
}

impl MassSpring {
    /// Identifies the springs of `volume` for `scene`'s material, assembles the network and
    /// locates the render vertices.
    pub fn new(scene: &Scene, volume: &VolumeMesh, render: &RenderMesh, options: MassSpringOptions) -> Result<MassSpring, BaselineError> {
        let t0 = Instant::now();
        let network = SpringNetwork::new(scene, volume)?;
        let network_springs = (network.summary.springs - network.summary.zero_springs) as u64;
        let (k, dofs) = (network.stiffness, network.dofs);
        let location = VertexLocation::new(volume, &render.vertices)?;
        let top = TopFace::new(volume)?;
        let n = dofs.count;
        let summary = SpringSummary { seconds: t0.elapsed().as_secs_f64(), ..network.summary };
        let output_work = location.output_work(&dofs);
        Ok(MassSpring {
            cg: Cg::new(&k),
            k,
            dofs,
            location,
            top,
            options,
            x: vec![0.0; n],
            b: vec![0.0; n],
            held: vec![false; n],
            kx: vec![0.0; n],
            radius: scene.probe.radius,
            size: scene.solid.size,
            weights: Vec::new(),
            near: Vec::new(),
            active: Vec::new(),
            out: vec![Vector3::zeros(); render.vertices.len()],
            report: MassSpringReport::default(),
            output_work,
            last_work: Work::ZERO,
            build_work: network_build_work(volume.tetrahedra.len() as u64, network_springs) + Cg::diagonal_work(n as u64),
            summary,
        })
    }

    /// The last update's solver report.
    pub fn report(&self) -> MassSpringReport {
        self.report
    }

    /// The identification summary.
    pub fn summary(&self) -> SpringSummary {
        self.summary
    }

    /// The network's stiffness (N/m) on the free dofs.
    pub fn stiffness(&self) -> &SymmetricMatrix {
        &self.k
    }

    /// The free dofs.
    pub fn dofs(&self) -> &DofMap {
        &self.dofs
    }

    /// The last solution on the free dofs (m), in [`MassSpring::dofs`] order.
    pub fn solution(&self) -> &[f64] {
        &self.x
    }

    /// The last load vector on the free dofs (N); zero for `indent` (its loads are the held
    /// nodes' reactions).
    pub fn load(&self) -> &[f64] {
        &self.b
    }

    /// Restarts the next solve from the undeformed state.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
    }

    fn check_probe(&self, probe: &ProbeState) -> Result<(), BaselineError> {
        crate::error::check_probe(probe, &self.size, self.radius)
    }

    fn top_dof(&self, t: usize, c: usize) -> Option<usize> {
        self.dofs.get(self.top.nodes[t], c)
    }

    fn write_output(&mut self) {
        for (v, out) in self.out.iter_mut().enumerate() {
            *out = Vector3::from_fn(|c, _| self.location.at_reduced(v, c, &self.dofs, &self.x));
        }
        self.last_work += self.output_work;
    }

    /// The counted work of the last update (`skelbench_method::work`), accumulated from the
    /// sizes it touched: the footprint or the candidates ([`crate::footprint::TopFaceCounts`]),
    /// every CG solve ([`Cg::work`] of its iterations), the contact forces' product
    /// ([`crate::counted::spmv`]), the output ([`VertexLocation::output_work`]) and the
    /// bookkeeping over the footprint's nodes and the candidates (as visited).
    pub fn work(&self) -> Work {
        self.last_work
    }

    /// The counted work of the build: the network ([`network_build_work`], an estimate per
    /// tetrahedron) and the preconditioner's diagonal ([`Cg::diagonal_work`]).
    pub fn build_work(&self) -> Work {
        self.build_work
    }

    /// One update: the force (N) and the displacement (m) of every render vertex.
    pub fn update(&mut self, probe: &ProbeState) -> Result<(Vector3<f64>, f64, &[Vector3<f64>]), BaselineError> {
        self.last_work = Work::ZERO;
        let _ = self.top.take_counts();
        let r = self.update_counted(probe);
        self.last_work += self.top.take_counts().work();
        let (f, d) = r?;
        Ok((f, d, &self.out))
    }

    fn update_counted(&mut self, probe: &ProbeState) -> Result<(Vector3<f64>, f64), BaselineError> {
        self.check_probe(probe)?;
        let tol = self.options.tolerance;
        match probe.load {
            ProbeLoad::Force(f) => {
                self.top.footprint_weights(probe.point, self.radius, &mut self.weights)?;
                self.b.fill(0.0);
                self.held.fill(false);
                let n = self.b.len() as u64;
                both(&mut self.last_work, Work::new(0, 0, 9 * n));
                for &(t, w) in &self.weights {
                    both(&mut self.last_work, Work::new(0, 16, 0));
                    for c in 0..3 {
                        both(&mut self.last_work, Work::new(0, 16, 0));
                        if let Some(i) = self.dofs.get(self.top.nodes[t], c) {
                            both(&mut self.last_work, Work::new(2, 8, 8));
                            self.b[i] += w * f[c];
                        }
                    }
                }
                let r = self.cg.solve(&self.k, &self.b, &self.held, &mut self.x, tol, self.options.budget)?;
                self.last_work += r.work;
                self.report = MassSpringReport {
                    iterations: r.iterations,
                    relative_residual: r.relative_residual,
                    converged: r.converged,
                    active_nodes: 0,
                    active_set_iterations: 0,
                };
                let mut counted = Work::ZERO;
                let depth = -self
                    .weights
                    .iter()
                    .map(|&(t, w)| {
                        both(&mut counted, Work::new(1, 32, 0));
                        self.top_dof(t, 2).map_or(0.0, |i| {
                            both(&mut counted, Work::new(1, 8, 0));
                            w * self.x[i]
                        })
                    })
                    .sum::<f64>();
                self.last_work += counted;
                self.write_output();
                Ok((f, depth))
            }
            ProbeLoad::Depth(d) => {
                let force = self.indent(probe.point, d)?;
                self.write_output();
                Ok((Vector3::new(0.0, 0.0, force), d))
            }
        }
    }

    fn indent(&mut self, point: Point2<f64>, d: f64) -> Result<f64, BaselineError> {
        self.top.within(point, self.radius, &mut self.near);
        let p: Vec<f64> = self.near.iter().map(|&(_, r)| d - skelbench_contact::sphere_gap(self.radius, r)).collect();
        let pmax = p.iter().copied().fold(0.0f64, f64::max);
        let dof: Vec<Option<usize>> = self.near.iter().map(|&(t, _)| self.top_dof(t, 2)).collect();
        self.active = p.iter().map(|&x| x > 0.0).collect();
        self.b.fill(0.0);
        // Per candidate: its penetration (the sphere's gap and a subtraction; 16 bytes read, 8
        // written), the largest (8 read), its z unknown (32 read, 8 written), its flag (8 read,
        // 1 written); the load zeroed.
        let (nc, n) = (p.len() as u64, self.b.len() as u64);
        both(&mut self.last_work, Work::new(crate::counted::SPHERE_GAP + 1, 16 + 8 + 32 + 8, 8 + 8 + 1).times(nc) + Work::new(0, 0, 8 * n));
        let mut used = 0usize;
        let mut report = CgReport::default();
        let mut seen: Vec<Vec<bool>> = Vec::new();
        let mut settled = false;
        let mut steps = 0;
        let mut force = 0.0;
        while steps < MAX_ACTIVE_SET_ITERATIONS {
            steps += 1;
            self.held.fill(false);
            let mut counted = Work::new(0, 0, n);
            for (c, a) in self.active.iter().enumerate() {
                counted += Work::new(0, 9, 0);
                if let (true, Some(i)) = (*a, dof[c]) {
                    counted += Work::new(0, 8, 9);
                    self.held[i] = true;
                    self.x[i] = -p[c];
                }
            }
            both(&mut self.last_work, counted);
            report = self.cg.solve(&self.k, &self.b, &self.held, &mut self.x, self.options.tolerance, self.options.budget - used)?;
            self.last_work += report.work + crate::counted::spmv(self.k.nnz() as u64, n);
            used += report.iterations;
            self.k.mul(&self.x, &mut self.kx);
            let mut counted = Work::ZERO;
            // Drop the pulling nodes first; only when none pulls, add the penetrating ones (the
            // order of [`crate::capacitance::solve`]).
            let mut changed = false;
            force = 0.0;
            let mut scale = 0.0f64;
            for c in 0..p.len() {
                counted += Work::new(0, 1, 0);
                if !self.active[c] {
                    continue;
                }
                counted += Work::new(0, 8, 0);
                if let Some(i) = dof[c] {
                    counted += Work::new(1, 8, 0);
                    scale += self.kx[i].abs();
                }
            }
            for c in 0..p.len() {
                counted += Work::new(0, 8, 0);
                let Some(i) = dof[c] else { continue };
                counted += Work::new(0, 1, 0);
                if self.active[c] {
                    counted += Work::new(1, 8, 0);
                    let lambda = -self.kx[i];
                    if lambda < -CONTACT_TOLERANCE * scale {
                        counted += Work::new(0, 0, 1);
                        self.active[c] = false;
                        changed = true;
                    } else {
                        counted += Work::new(1, 0, 0);
                        force += lambda.max(0.0);
                    }
                }
            }
            if !changed {
                for c in 0..p.len() {
                    counted += Work::new(0, 8, 0);
                    let Some(i) = dof[c] else { continue };
                    counted += Work::new(0, 1, 0);
                    if !self.active[c] {
                        counted += Work::new(2, 16, 0);
                        if self.x[i] > -p[c] + CONTACT_TOLERANCE * pmax {
                            counted += Work::new(0, 0, 1);
                            self.active[c] = true;
                            changed = true;
                        }
                    }
                }
            }
            both(&mut self.last_work, counted);
            if !changed {
                settled = true;
                break;
            }
            if used >= self.options.budget {
                break;
            }
            if seen.contains(&self.active) {
                return Err(BaselineError::ContactNotSettled { iterations: steps, cause: "the active set cycles".into() });
            }
            seen.push(self.active.clone());
        }
        if !settled && used < self.options.budget {
            return Err(BaselineError::ContactNotSettled { iterations: steps, cause: "the active set kept changing".into() });
        }
        if pmax <= 0.0 {
            settled = true;
        }
        self.report = MassSpringReport {
            iterations: used,
            relative_residual: report.relative_residual,
            converged: report.converged && settled,
            active_nodes: self.active.iter().filter(|&&a| a).count(),
            active_set_iterations: steps,
        };
        Ok(force)
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.k.memory_bytes()
            + self.dofs.unknown.len() * 8
            + self.location.memory_bytes()
            + self.top.memory_bytes()
            + self.cg.memory_bytes()
            + self.x.len() * (8 * 3 + 1)
            + self.out.len() * 24
    }
}
