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
use skelbench_method::{ProbeLoad, ProbeState};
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
}

impl MassSpring {
    /// Identifies the springs of `volume` for `scene`'s material, assembles the network and
    /// locates the render vertices.
    pub fn new(scene: &Scene, volume: &VolumeMesh, render: &RenderMesh, options: MassSpringOptions) -> Result<MassSpring, BaselineError> {
        let t0 = Instant::now();
        let network = SpringNetwork::new(scene, volume)?;
        let (k, dofs) = (network.stiffness, network.dofs);
        let location = VertexLocation::new(volume, &render.vertices)?;
        let top = TopFace::new(volume)?;
        let n = dofs.count;
        let summary = SpringSummary { seconds: t0.elapsed().as_secs_f64(), ..network.summary };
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
            *out = Vector3::from_fn(|c, _| self.location.at(v, |node| self.dofs.get(node, c).map_or(0.0, |i| self.x[i])));
        }
    }

    /// One update: the force (N) and the displacement (m) of every render vertex.
    pub fn update(&mut self, probe: &ProbeState) -> Result<(Vector3<f64>, f64, &[Vector3<f64>]), BaselineError> {
        self.check_probe(probe)?;
        let tol = self.options.tolerance;
        match probe.load {
            ProbeLoad::Force(f) => {
                self.top.footprint_weights(probe.point, self.radius, &mut self.weights)?;
                self.b.fill(0.0);
                self.held.fill(false);
                for &(t, w) in &self.weights {
                    for c in 0..3 {
                        if let Some(i) = self.dofs.get(self.top.nodes[t], c) {
                            self.b[i] += w * f[c];
                        }
                    }
                }
                let r = self.cg.solve(&self.k, &self.b, &self.held, &mut self.x, tol, self.options.budget)?;
                self.report = MassSpringReport {
                    iterations: r.iterations,
                    relative_residual: r.relative_residual,
                    converged: r.converged,
                    active_nodes: 0,
                    active_set_iterations: 0,
                };
                let depth = -self.weights.iter().map(|&(t, w)| self.top_dof(t, 2).map_or(0.0, |i| w * self.x[i])).sum::<f64>();
                self.write_output();
                Ok((f, depth, &self.out))
            }
            ProbeLoad::Depth(d) => {
                let force = self.indent(probe.point, d)?;
                self.write_output();
                Ok((Vector3::new(0.0, 0.0, force), d, &self.out))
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
        let mut used = 0usize;
        let mut report = CgReport::default();
        let mut seen: Vec<Vec<bool>> = Vec::new();
        let mut settled = false;
        let mut steps = 0;
        let mut force = 0.0;
        while steps < MAX_ACTIVE_SET_ITERATIONS {
            steps += 1;
            self.held.fill(false);
            for (c, a) in self.active.iter().enumerate() {
                if let (true, Some(i)) = (*a, dof[c]) {
                    self.held[i] = true;
                    self.x[i] = -p[c];
                }
            }
            report = self.cg.solve(&self.k, &self.b, &self.held, &mut self.x, self.options.tolerance, self.options.budget - used)?;
            used += report.iterations;
            self.k.mul(&self.x, &mut self.kx);
            // Drop the pulling nodes first; only when none pulls, add the penetrating ones (the
            // order of [`crate::capacitance::solve`]).
            let mut changed = false;
            force = 0.0;
            let scale: f64 = (0..p.len()).filter(|&c| self.active[c]).filter_map(|c| dof[c]).map(|i| self.kx[i].abs()).sum();
            for c in 0..p.len() {
                let Some(i) = dof[c] else { continue };
                if self.active[c] {
                    let lambda = -self.kx[i];
                    if lambda < -CONTACT_TOLERANCE * scale {
                        self.active[c] = false;
                        changed = true;
                    } else {
                        force += lambda.max(0.0);
                    }
                }
            }
            if !changed {
                for c in 0..p.len() {
                    let Some(i) = dof[c] else { continue };
                    if !self.active[c] && self.x[i] > -p[c] + CONTACT_TOLERANCE * pmax {
                        self.active[c] = true;
                        changed = true;
                    }
                }
            }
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
