//! Precomputed linear-FEM Green's functions with a capacitance contact solve (James and Pai,
//! "ArtDefo: accurate real time deformable objects", SIGGRAPH 1999).
//!
//! The Green's function of a surface node `j` and direction `c` is the displacement field
//! `G(., j, c) = K^-1 e_(j,c)` (m/N) of a unit force there. By linearity every load is a sum of
//! them:
//!
//! - `force` (total force `F` (N) as a uniform traction over the footprint disc): with the
//!   footprint weights `w_j` of [`crate::footprint`], `u(v) = sum_j sum_c w_j F_c G(v, j, c)`. The
//!   three combined fields `H_c(v) = sum_j w_j G(v, j, c)` are formed once per contact point,
//!   so an update is `u(v) = sum_c F_c H_c(v)`, one field per non-zero component of `F` (a
//!   force along `-z`, the haptic case, reads one field: 24 bytes read and 24 written per
//!   vertex).
//! - `indent` (rigid sphere, radius `R`, depth `d`, frictionless): the top-face nodes within
//!   `R` of the contact point are the candidates; node `i` at horizontal distance `r_i` has the
//!   penetration `p_i = d - (R - sqrt(R^2 - r_i^2))` (m) into the undeformed face; the
//!   capacitance matrix `C_ij = G_z(i, j, z)` (m/N) and [`crate::capacitance::solve`] give the
//!   contact forces `lambda_j >= 0` (N), and `u(v) = -sum_j lambda_j G(v, j, z)`; the force on
//!   the probe is `(0, 0, sum_j lambda_j)` (N, `+z` for a probe pressed down).
//!
//! **Local/global split** ([`GreenFunctions::update_local_global`], the `p1-hXmm-hertz`
//! configurations): the contact patch of a 5 mm sphere at 0.25-1 mm (radius 1.1-2.2 mm) holds a
//! node or two of a 5-10 mm mesh, so the capacitance solve cannot resolve it. The split takes
//! the contact from contact mechanics and the structure from the FEM: with `H_z` the FEM field
//! per newton of the footprint traction (the `force` load's combined field) and `c_FEM` its
//! footprint-mean depth per newton, and the half-space's mean depth of the same uniform disc
//! `c_HS = 16 / (3 pi^2 a E*)` (`a` the probe radius, `E* = E / (1 - nu^2)`; the mean of the
//! disc's deflection), the finite body adds the compliance `c = c_FEM - c_HS` at the contact
//! point. Under a depth `D` the local approach `delta` solves
//! `delta + c F_H(delta) = D`, the force is Hertz's `F_H(delta) = (4/3) E* sqrt(R)
//! delta^(3/2)`; every vertex off the top face takes the FEM's `u = -F H_z(v)`, and a top-face
//! vertex Hertz's surface field at `delta` (normal and radial) plus the finite body's
//! correction, the FEM's field minus the half-space disc's under the same traction (the disc's
//! profile per newton is tabulated once over the top face's diagonal, 4,096 samples, linear
//! between them). `force` loads are the FEM's own (the reference's load is that footprint
//! traction). The P1 meshes' footprint compliance is itself off (5-10 mm elements under a 5 mm
//! footprint, volumetric locking at nu = 0.47), and `c` carries that into the force; two
//! alternatives measured on `box` and `one_square_hole` were worse: `c` taken where the mesh
//! resolves the field (2a-3a from the contact; force error 21-36 % against 15-17 %), and the
//! correction inside 2a replaced by its value at the contact (field error 25-30 % against
//! 16-18 %): the finite body's correction is not constant over that distance.
//!
//! Green's functions (one sparse forward-backward substitution each) are stored restricted to
//! the render vertices (`3 x 1` per vertex per column) and to the top-face nodes (`z` only, for
//! the capacitance matrix). The suite's configurations solve every column a probe on the top
//! face can need (all three directions of every top-face node) in the precompute
//! ([`GreenFunctions::precompute_top_face`]), as ArtDefo precomputes its Green's functions: an
//! update then never solves, and a first touch costs what any other touch costs. Without that
//! step columns are computed lazily, the first time the probe touches a node, and cached, so a
//! first touch costs milliseconds; [`GreenFunctions::warm_up`] solves a list of points ahead.

use std::collections::HashMap;
use std::sync::{Arc, Weak};
use std::time::Instant;

use nalgebra::{Point2, Vector3};
use skelbench_method::work::TRANSCENDENTAL as T;
use skelbench_method::{tally, ProbeLoad, ProbeState, Work};
use skelbench_scene::{RenderMesh, Scene};

use crate::capacitance::{self, Compliance, ContactSolution};
use crate::error::BaselineError;
use crate::fem::LinearFem;
use crate::footprint::TopFace;
use crate::locate::VertexLocation;
use skelbench_scene::VolumeMesh;

/// Samples of the tabulated uniform-disc profile of the local/global split (over the top
/// face's diagonal; linear interpolation between them).
const DISC_TABLE: usize = 4096;

fn disc_step(scene: &Scene) -> f64 {
    (scene.solid.size.x.hypot(scene.solid.size.y) * 1.01) / (DISC_TABLE - 1) as f64
}

/// The uniform disc's surface `(w, u_r)` per newton (m/N) of the probe's footprint, at
/// `rho = k * disc_step` (see [`DISC_TABLE`]).
fn disc_table(scene: &Scene) -> Vec<(f64, f64)> {
    let (e, nu, a) = (scene.material.young, scene.material.poisson, scene.probe.radius);
    let e_star = skelbench_contact::contact_modulus(e, nu);
    let h = disc_step(scene);
    (0..DISC_TABLE)
        .map(|k| {
            let rho = k as f64 * h;
            (skelbench_contact::disc_deflection(e_star, a, 1.0, rho), skelbench_contact::disc_radial_displacement(e_star, nu, a, 1.0, rho))
        })
        .collect()
}

/// Flops per top-face vertex of the split's update: the disc's field (5), the correction (3),
/// Hertz's field (two calls) and its sum (5); it reads the vertex's index, `rho`, direction,
/// disc sample and FEM displacement (72 bytes) and writes its displacement (24).
const SPLIT_TOP_FLOPS: u64 = 13 + crate::counted::HERTZ_DEFLECTION + crate::counted::HERTZ_RADIAL;

/// One cached Green's function.
#[derive(Debug, Clone)]
struct Column {
    /// Displacement (m/N) of every render vertex, `3 nv` interleaved `(x, y, z)`.
    render: Vec<f64>,
    /// `z` displacement (m/N) of every top-face node.
    top_z: Vec<f64>,
}

/// The lazily filled Green's-function cache: the factorised FEM, the render vertices'
/// location and the solved columns. Models of one scene and mesh may share it once it holds
/// every top-face column ([`GreenFunctions::share`]): nothing is then solved again, so a
/// shared cache is never written.
#[derive(Debug)]
pub struct Columns {
    fem: LinearFem,
    location: VertexLocation,
    /// Mesh node of each top-face index.
    top_nodes: Vec<usize>,
    columns: Vec<Column>,
    index: HashMap<(usize, usize), usize>,
    solved: usize,
    solve_seconds: f64,
    /// Counted work of the columns solved so far (the right-hand sides, the solves, the
    /// restriction).
    work: Work,
}

/// Counted work of restricting one solved column to `nv` render vertices and `nt` top-face
/// nodes: per vertex and component 8 flops (the four-node interpolation), its nodes and
/// weights (64 bytes), the four nodes' unknowns and values (64) read, the entry written; per
/// top node its index, unknown and value read (24 bytes), its entry written. An upper bound on
/// the bytes read: a clamped node's value is not read (8 bytes fewer).
fn restriction_work(nv: u64, nt: u64) -> Work {
    Work::new(24 * nv, 3 * nv * (64 + 64), 24 * nv) + Work::new(0, 24 * nt, 8 * nt)
}

impl Columns {
    /// Makes the columns of `(top index, component)` pairs available, solving the missing ones
    /// in one batch.
    fn ensure(&mut self, keys: &[(usize, usize)]) {
        let missing: Vec<(usize, usize)> = {
            let mut m: Vec<_> = keys.iter().copied().filter(|k| !self.index.contains_key(k)).collect();
            m.sort_unstable();
            m.dedup();
            m
        };
        if missing.is_empty() {
            return;
        }
        let t0 = Instant::now();
        let n = self.fem.dofs.count;
        let mut rhs = vec![0.0; n * missing.len()];
        for (k, &(t, c)) in missing.iter().enumerate() {
            if let Some(i) = self.fem.dofs.get(self.top_nodes[t], c) {
                rhs[k * n + i] = 1.0;
            }
        }
        self.fem.cholesky.solve_in_place(&mut rhs);
        let nv = self.location.nodes.len();
        self.work += Work::new(0, 0, 8 * n as u64).times(missing.len() as u64) + self.fem.cholesky.solve_work(missing.len());
        self.work += restriction_work(nv as u64, self.top_nodes.len() as u64).times(missing.len() as u64);
        tally!(0, 0, 8 * n * missing.len());
        for (k, key) in missing.iter().enumerate() {
            let x = &rhs[k * n..(k + 1) * n];
            let value = |node: usize, c: usize| {
                let u = self.fem.dofs.get(node, c);
                tally!(0, if u.is_some() { 16 } else { 8 }, 0);
                u.map_or(0.0, |i| x[i])
            };
            let mut render = vec![0.0; 3 * nv];
            for v in 0..nv {
                for c in 0..3 {
                    // The vertex's four nodes and weights read, four multiplies and adds.
                    tally!(8, 64, 8);
                    render[3 * v + c] = self.location.at(v, |node| value(node, c));
                }
            }
            let top_z = self
                .top_nodes
                .iter()
                .map(|&node| {
                    tally!(0, 8, 8);
                    value(node, 2)
                })
                .collect();
            self.index.insert(*key, self.columns.len());
            self.columns.push(Column { render, top_z });
        }
        self.solved += missing.len();
        self.solve_seconds += t0.elapsed().as_secs_f64();
    }

    fn get(&self, t: usize, c: usize) -> &Column {
        &self.columns[self.index[&(t, c)]]
    }
}

/// [`Columns::ensure`] on a cache that may be shared: a no-op when every key is there (always
/// so for a shared cache, which holds every top-face column), else the solve on the cache,
/// which is then this model's own.
fn ensure(columns: &mut Arc<Columns>, keys: &[(usize, usize)]) {
    if keys.iter().all(|k| columns.index.contains_key(k)) {
        return;
    }
    Arc::get_mut(columns).expect("a shared Green's-function cache holds every top-face column").ensure(keys);
}

/// The capacitance matrix of the indentation candidates, filled from the cache.
struct CandidateCompliance<'a> {
    columns: &'a mut Arc<Columns>,
    /// Top indices of the candidates.
    candidates: &'a [usize],
}

impl Compliance for CandidateCompliance<'_> {
    fn prepare(&mut self, j: usize) -> Result<(), BaselineError> {
        ensure(self.columns, &[(self.candidates[j], 2)]);
        Ok(())
    }
    fn entry(&self, i: usize, j: usize) -> f64 {
        self.columns.get(self.candidates[j], 2).top_z[self.candidates[i]]
    }
    /// The two candidates' indices, the column's slot and the value read.
    const BASE: Work = Work::new(0, 32, 0);
}

/// What the last update did, for diagnostics and reports.
#[derive(Debug, Clone, Default)]
pub struct GreenStats {
    /// Green's functions solved so far (lazily, during updates or warm-up).
    pub columns_solved: usize,
    /// Seconds spent solving them.
    pub column_seconds: f64,
    /// Active contact nodes of the last `indent` update.
    pub active_nodes: usize,
    /// Active-set iterations of the last `indent` update.
    pub active_set_iterations: usize,
}

/// Precompute cost of a built model.
#[derive(Debug, Clone, Copy)]
pub struct GreenPrecompute {
    /// Seconds to read the mesh, assemble, factorise and locate the render vertices.
    pub seconds: f64,
    /// Of which factorising.
    pub factor_seconds: f64,
    /// Unknowns of the reduced system.
    pub unknowns: usize,
    /// Entries of the Cholesky factor.
    pub factor_entries: usize,
    /// Largest distance of a render vertex from its interpolation point (m).
    pub max_location_distance: f64,
    /// Of `seconds`, solving the top face's Green's functions ahead
    /// ([`GreenFunctions::precompute_top_face`]; 0 when they are solved lazily).
    pub column_seconds: f64,
    /// Render vertices projected onto the mesh.
    pub projected_vertices: usize,
}

/// The Green's-function model of one scene on one volume mesh.
#[derive(Debug)]
pub struct GreenFunctions {
    columns: Arc<Columns>,
    /// Whether `columns` came from another model ([`GreenFunctions::share`]).
    shared: bool,
    top: TopFace,
    radius: f64,
    size: nalgebra::Vector3<f64>,
    // force: combined fields at the current point
    force_point: Option<Point2<f64>>,
    weights: Vec<(usize, f64)>,
    /// `H_c(v)`, one field per force component `c`: `combined[c][v]` (m/N).
    combined: [Vec<Vector3<f64>>; 3],
    /// `-sum_j w_j G_z(j, ., c)`: the footprint's mean depth per unit force component (m/N).
    combined_depth: [f64; 3],
    // indent: candidates at the current point
    indent_point: Option<Point2<f64>>,
    candidates: Vec<usize>,
    lift: Vec<f64>,
    penetration: Vec<f64>,
    contact: ContactSolution,
    out: Vec<Vector3<f64>>,
    stats: GreenStats,
    precompute: GreenPrecompute,
    // local/global split
    young: f64,
    poisson: f64,
    /// Render vertices on the top face.
    top_vertices: Vec<usize>,
    /// Per top vertex, its horizontal distance from the contact point (m).
    top_rho: Vec<f64>,
    /// Per top vertex, the unit radial direction from the contact point.
    top_dir: Vec<(f64, f64)>,
    /// Per top vertex, the uniform disc's `(w, u_r)` per newton (m/N).
    top_disc: Vec<(f64, f64)>,
    split_point: Option<Point2<f64>>,
    /// Per top vertex, its `(x, y)` (m).
    top_xy: Vec<(f64, f64)>,
    /// The uniform disc's `(w, u_r)` per newton (m/N) at `rho = k * disc_step`.
    disc_table: Vec<(f64, f64)>,
    /// Spacing of `disc_table` (m).
    disc_step: f64,
    /// Counted work of the last update ([`GreenFunctions::work`]).
    last_work: Work,
    /// Counted work of the build ([`GreenFunctions::build_work`]).
    build_work: Work,
}

/// A built model's Green's functions, weakly held, and the small rest another model of the same
/// scene and meshes is made of ([`GreenFunctions::shareable`]).
#[derive(Debug, Clone)]
pub struct Shareable {
    columns: Weak<Columns>,
    top: TopFace,
    radius: f64,
    size: nalgebra::Vector3<f64>,
    precompute: GreenPrecompute,
    young: f64,
    poisson: f64,
    top_vertices: Vec<usize>,
    top_xy: Vec<(f64, f64)>,
    disc_table: Vec<(f64, f64)>,
    disc_step: f64,
    build_work: Work,
    vertices: usize,
}

impl Shareable {
    /// Whether the model it came from (or one sharing with it) still holds the Green's functions.
    pub fn alive(&self) -> bool {
        self.columns.strong_count() > 0
    }

    /// A new model on the shared Green's functions, as built (no contact yet), if they are still
    /// held. Its precompute record and counted build work are the computation's, which it did
    /// not repeat ([`GreenFunctions::is_shared`]); its memory counts them, as a model alone holds
    /// them.
    pub fn model(&self) -> Option<GreenFunctions> {
        let columns = self.columns.upgrade()?;
        let (nv, nt) = (self.vertices, self.top_vertices.len());
        Some(GreenFunctions {
            columns,
            shared: true,
            top: self.top.clone(),
            radius: self.radius,
            size: self.size,
            force_point: None,
            weights: Vec::new(),
            combined: [vec![Vector3::zeros(); nv], vec![Vector3::zeros(); nv], vec![Vector3::zeros(); nv]],
            combined_depth: [0.0; 3],
            indent_point: None,
            candidates: Vec::new(),
            lift: Vec::new(),
            penetration: Vec::new(),
            contact: ContactSolution::default(),
            out: vec![Vector3::zeros(); nv],
            stats: GreenStats::default(),
            precompute: self.precompute,
            young: self.young,
            poisson: self.poisson,
            top_vertices: self.top_vertices.clone(),
            top_rho: vec![0.0; nt],
            top_dir: vec![(0.0, 0.0); nt],
            top_disc: vec![(0.0, 0.0); nt],
            split_point: None,
            top_xy: self.top_xy.clone(),
            disc_table: self.disc_table.clone(),
            disc_step: self.disc_step,
            last_work: Work::ZERO,
            build_work: self.build_work,
        })
    }
}

/// Counted work of forming the combined fields of `weights` footprint nodes for `components`
/// force components on `nv` render vertices ([`GreenFunctions::work`]).
fn formation_work(weights: u64, components: u64, nv: u64) -> Work {
    Work::new(0, 0, 24 * nv * components)
        + Work::new(0, 16 * weights, 0)
        + (Work::new(6, 48, 24).times(nv) + Work::new(3, 24, 0).times(weights)).times(weights * components)
}

impl GreenFunctions {
    /// Precompute: assemble and factorise the FEM of `mesh`, locate the render vertices.
    pub fn new(scene: &Scene, volume: &VolumeMesh, render: &RenderMesh) -> Result<GreenFunctions, BaselineError> {
        let t0 = Instant::now();
        let fem = LinearFem::new(scene, volume)?;
        let factor_work = fem.cholesky.factor_work();
        let location = VertexLocation::new(volume, &render.vertices)?;
        let top = TopFace::new(volume)?;
        let precompute = GreenPrecompute {
            seconds: t0.elapsed().as_secs_f64(),
            factor_seconds: fem.factor_seconds,
            unknowns: fem.dofs.count,
            factor_entries: fem.cholesky.factor_entries(),
            max_location_distance: location.max_distance,
            column_seconds: 0.0,
            projected_vertices: location.projected,
        };
        let nv = render.vertices.len();
        let tol = scene.length_tolerance();
        let top_vertices: Vec<usize> = (0..nv).filter(|&v| (render.vertices[v].z - scene.solid.size.z).abs() <= tol).collect();
        let render_xy: Vec<(f64, f64)> = render.vertices.iter().map(|p| (p.x, p.y)).collect();
        Ok(GreenFunctions {
            young: scene.material.young,
            poisson: scene.material.poisson,
            top_rho: vec![0.0; top_vertices.len()],
            top_dir: vec![(0.0, 0.0); top_vertices.len()],
            top_disc: vec![(0.0, 0.0); top_vertices.len()],
            top_xy: top_vertices.iter().map(|&v| render_xy[v]).collect(),
            disc_step: disc_step(scene),
            disc_table: disc_table(scene),
            top_vertices,
            split_point: None,
            shared: false,
            columns: Arc::new(Columns {
                fem,
                location,
                top_nodes: top.nodes.clone(),
                columns: Vec::new(),
                index: HashMap::new(),
                solved: 0,
                solve_seconds: 0.0,
                work: Work::ZERO,
            }),
            top,
            radius: scene.probe.radius,
            size: scene.solid.size,
            force_point: None,
            weights: Vec::new(),
            combined: [vec![Vector3::zeros(); nv], vec![Vector3::zeros(); nv], vec![Vector3::zeros(); nv]],
            combined_depth: [0.0; 3],
            indent_point: None,
            candidates: Vec::new(),
            lift: Vec::new(),
            penetration: Vec::new(),
            contact: ContactSolution::default(),
            out: vec![Vector3::zeros(); nv],
            stats: GreenStats::default(),
            precompute,
            last_work: Work::ZERO,
            build_work: factor_work,
        })
    }

    /// What a model of the same scene and meshes needs to share this model's Green's
    /// functions ([`Shareable::model`]); a weak handle, which keeps nothing alive. `None`
    /// unless every top-face column is solved ([`GreenFunctions::precompute_top_face`]), so that
    /// no model sharing them ever solves again.
    pub fn shareable(&self) -> Option<Shareable> {
        let c = &self.columns;
        let complete = (0..c.top_nodes.len()).all(|t| (0..3).all(|k| c.index.contains_key(&(t, k))));
        complete.then(|| Shareable {
            columns: Arc::downgrade(&self.columns),
            top: self.top.clone(),
            radius: self.radius,
            size: self.size,
            precompute: self.precompute,
            young: self.young,
            poisson: self.poisson,
            top_vertices: self.top_vertices.clone(),
            top_xy: self.top_xy.clone(),
            disc_table: self.disc_table.clone(),
            disc_step: self.disc_step,
            build_work: self.build_work,
            vertices: self.out.len(),
        })
    }

    /// Whether this model's Green's functions were computed by another model
    /// ([`GreenFunctions::share`]).
    pub fn is_shared(&self) -> bool {
        self.shared
    }

    /// The finite-element model underneath.
    pub fn fem(&self) -> &LinearFem {
        &self.columns.fem
    }

    /// The render-vertex interpolation.
    pub fn location(&self) -> &VertexLocation {
        &self.columns.location
    }

    /// The top face.
    pub fn top(&self) -> &TopFace {
        &self.top
    }

    /// Precompute cost.
    pub fn precompute(&self) -> GreenPrecompute {
        self.precompute
    }

    /// Counters of the lazy solves and the last contact solve.
    pub fn stats(&self) -> GreenStats {
        GreenStats { columns_solved: self.columns.solved, column_seconds: self.columns.solve_seconds, ..self.stats.clone() }
    }

    /// The last contact solution (`indent`): active candidates (top-face indices) and forces.
    pub fn contact(&self) -> (Vec<usize>, &[f64]) {
        (self.contact.active.iter().map(|&a| self.candidates[a]).collect(), &self.contact.force)
    }

    /// Solves every Green's function a probe on the top face can need, all three directions of
    /// every top-face node, in batches of 64 right-hand sides: afterwards no update solves.
    /// Returns the seconds it took.
    pub fn precompute_top_face(&mut self) -> f64 {
        let t0 = Instant::now();
        let keys: Vec<(usize, usize)> = (0..self.columns.top_nodes.len()).flat_map(|t| (0..3).map(move |c| (t, c))).collect();
        for batch in keys.chunks(64) {
            ensure(&mut self.columns, batch);
        }
        let seconds = t0.elapsed().as_secs_f64();
        self.precompute.seconds += seconds;
        self.precompute.column_seconds = seconds;
        seconds
    }

    /// Solves ahead the Green's functions that loads at `points` (m) need: the footprint's nodes
    /// (three directions) and the indentation candidates (`z`).
    pub fn warm_up(&mut self, points: &[Point2<f64>]) -> Result<(), BaselineError> {
        for &p in points {
            self.top.footprint_weights(p, self.radius, &mut self.weights)?;
            let mut keys: Vec<(usize, usize)> = self.weights.iter().flat_map(|&(t, _)| (0..3).map(move |c| (t, c))).collect();
            let mut near = Vec::new();
            self.top.within(p, self.radius, &mut near);
            keys.extend(near.iter().map(|&(t, _)| (t, 2)));
            ensure(&mut self.columns, &keys);
        }
        self.force_point = None;
        Ok(())
    }

    fn check_probe(&self, probe: &ProbeState) -> Result<(), BaselineError> {
        crate::error::check_probe(probe, &self.size, self.radius)
    }

    /// Forms the combined fields `H` of the footprint at `p` (solving missing columns).
    fn set_force_point(&mut self, p: Point2<f64>) -> Result<(), BaselineError> {
        self.set_force_point_components(p, 0..3)
    }

    /// [`GreenFunctions::set_force_point`] for the components `components` only (the others
    /// left stale: the caller then reads only these).
    fn set_force_point_components(&mut self, p: Point2<f64>, components: std::ops::Range<usize>) -> Result<(), BaselineError> {
        self.top.footprint_weights(p, self.radius, &mut self.weights)?;
        let keys: Vec<(usize, usize)> = self.weights.iter().flat_map(|&(t, _)| (0..3).map(move |c| (t, c))).collect();
        ensure(&mut self.columns, &keys);
        for c in components.clone() {
            self.combined[c].fill(Vector3::zeros());
            tally!(0, 0, 24 * self.combined[c].len());
            self.combined_depth[c] = 0.0;
        }
        let nv = self.out.len();
        for &(t, w) in &self.weights {
            tally!(0, 16, 0);
            for c in components.clone() {
                let col = self.columns.get(t, c);
                for (h, g) in self.combined[c].iter_mut().zip(col.render.chunks_exact(3)).take(nv) {
                    tally!(6, 48, 24);
                    h.x += w * g[0];
                    h.y += w * g[1];
                    h.z += w * g[2];
                }
                for &(s, ws) in &self.weights {
                    tally!(3, 24, 0);
                    self.combined_depth[c] -= ws * w * col.top_z[s];
                }
            }
        }
        self.last_work += formation_work(self.weights.len() as u64, components.len() as u64, nv as u64);
        self.force_point = Some(p);
        Ok(())
    }

    fn set_indent_point(&mut self, p: Point2<f64>) {
        let mut near = Vec::new();
        self.top.within(p, self.radius, &mut near);
        self.candidates = near.iter().map(|&(t, _)| t).collect();
        self.lift = near
            .iter()
            .map(|&(_, r)| {
                // The candidate read twice (16 bytes each), its index and lift and penetration
                // written; the sphere's gap.
                tally!(crate::counted::SPHERE_GAP, 32, 24);
                skelbench_contact::sphere_gap(self.radius, r)
            })
            .collect();
        self.penetration = vec![0.0; near.len()];
        self.last_work += Work::new(crate::counted::SPHERE_GAP, 32, 24).times(near.len() as u64);
        self.indent_point = Some(p);
    }

    /// The counted work of the last update (`skelbench_method::work`), accumulated from the
    /// sizes it touched (see the crate's README for the formulas): `nv` render vertices, the
    /// footprint's `W` nodes and the components formed when the contact point moves
    /// ([`formation_work`] plus the footprint's [`crate::footprint::TopFaceCounts::work`]), the
    /// capacitance solve's iterations ([`crate::capacitance::iteration_work`]), the active
    /// nodes' fields, the split's top-face vertices.
    pub fn work(&self) -> Work {
        self.last_work
    }

    /// The counted work of the build: the factorisation ([`crate::sparse::Cholesky::factor_work`])
    /// and the top face's Green's functions (one sparse solve per column,
    /// [`crate::counted::sparse_solve`], and their restriction to the render vertices and the
    /// top face, `Columns::ensure`), the assembly and the location not counted.
    pub fn build_work(&self) -> Work {
        self.build_work + self.columns.work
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
        match probe.load {
            ProbeLoad::Force(f) => {
                if self.force_point != Some(probe.point) {
                    self.set_force_point(probe.point)?;
                    // The split's z field (made for its own point) is now this point's.
                    self.split_point = None;
                }
                let mut first = true;
                let nv = self.out.len() as u64;
                for c in 0..3 {
                    let fc = f[c];
                    if fc == 0.0 {
                        continue;
                    }
                    let h = &self.combined[c];
                    if first {
                        for (o, h) in self.out.iter_mut().zip(h) {
                            tally!(3, 24, 24);
                            *o = h * fc;
                        }
                        self.last_work += Work::new(3, 24, 24).times(nv);
                        first = false;
                    } else {
                        for (o, h) in self.out.iter_mut().zip(h) {
                            tally!(6, 48, 24);
                            *o += h * fc;
                        }
                        self.last_work += Work::new(6, 48, 24).times(nv);
                    }
                }
                if first {
                    self.out.fill(Vector3::zeros());
                    tally!(0, 0, 24 * nv);
                    self.last_work += Work::new(0, 0, 24 * nv);
                }
                tally!(5, 0, 0);
                self.last_work += Work::new(5, 0, 0);
                let d = self.combined_depth;
                Ok((f, d[0] * f.x + d[1] * f.y + d[2] * f.z))
            }
            ProbeLoad::Depth(depth) => {
                if self.indent_point != Some(probe.point) {
                    self.set_indent_point(probe.point);
                }
                for (p, &l) in self.penetration.iter_mut().zip(&self.lift) {
                    tally!(1, 8, 8);
                    *p = depth - l;
                }
                let nc = self.penetration.len() as u64;
                self.last_work += Work::new(1, 8, 8).times(nc);
                let mut compliance = CandidateCompliance { columns: &mut self.columns, candidates: &self.candidates };
                capacitance::solve(&mut compliance, &self.penetration, &mut self.contact)?;
                self.last_work += self.contact.work;
                self.stats.active_nodes = self.contact.active.len();
                self.stats.active_set_iterations = self.contact.iterations;
                let nv = self.out.len() as u64;
                for o in self.out.iter_mut() {
                    *o = Vector3::zeros();
                }
                tally!(0, 0, 24 * nv);
                for (&a, &lambda) in self.contact.active.iter().zip(&self.contact.force) {
                    // The active candidate, its force and its index read.
                    tally!(0, 24, 0);
                    let col = &self.columns.get(self.candidates[a], 2).render;
                    for (o, g) in self.out.iter_mut().zip(col.chunks_exact(3)) {
                        tally!(6, 48, 24);
                        o.x -= lambda * g[0];
                        o.y -= lambda * g[1];
                        o.z -= lambda * g[2];
                    }
                }
                let m = self.contact.active.len() as u64;
                // The total force: m adds, m values read.
                tally!(m, 8 * m, 0);
                self.last_work += Work::new(0, 0, 24 * nv) + (Work::new(0, 24, 0) + Work::new(6, 48, 24).times(nv)).times(m) + Work::new(m, 8 * m, 0);
                Ok((Vector3::new(0.0, 0.0, self.contact.total()), depth))
            }
        }
    }

    /// One update of the local/global split (see the module documentation): a `Depth` load by
    /// Hertz's contact with the finite body's compliance from the FEM, a `Force` load as
    /// [`GreenFunctions::update`].
    pub fn update_local_global(&mut self, probe: &ProbeState) -> Result<(Vector3<f64>, f64, &[Vector3<f64>]), BaselineError> {
        let ProbeLoad::Depth(depth) = probe.load else {
            return self.update(probe);
        };
        self.last_work = Work::ZERO;
        let _ = self.top.take_counts();
        let r = self.update_split(probe, depth);
        self.last_work += self.top.take_counts().work();
        let (f, d) = r?;
        Ok((f, d, &self.out))
    }

    fn update_split(&mut self, probe: &ProbeState, depth: f64) -> Result<(Vector3<f64>, f64), BaselineError> {
        self.check_probe(probe)?;
        let p = probe.point;
        if self.split_point != Some(p) {
            // Only the z field is read here; a later force load at p forms all three.
            self.set_force_point_components(p, 2..3)?;
            self.force_point = None;
        }
        let e_star = skelbench_contact::contact_modulus(self.young, self.poisson);
        let (r, a) = (self.radius, self.radius);
        if self.split_point != Some(p) {
            let mut off_axis = 0u64;
            for (i, &(x, y)) in self.top_xy.iter().enumerate() {
                // (x, y) and two table samples read, rho, direction and disc written; 13 + T flops.
                tally!(13 + T, 16 + 32, 8 + 16 + 16);
                let (dx, dy) = (x - p.x, y - p.y);
                let rho = (dx * dx + dy * dy).sqrt();
                self.top_rho[i] = rho;
                self.top_dir[i] = if rho > 0.0 {
                    off_axis += 1;
                    tally!(2, 0, 0);
                    (dx / rho, dy / rho)
                } else {
                    (0.0, 0.0)
                };
                let x = rho / self.disc_step;
                let k = (x.floor() as usize).min(self.disc_table.len() - 2);
                let t = x - k as f64;
                let (lo, hi) = (self.disc_table[k], self.disc_table[k + 1]);
                self.top_disc[i] = (lo.0 + t * (hi.0 - lo.0), lo.1 + t * (hi.1 - lo.1));
            }
            self.split_point = Some(p);
            self.last_work += Work::new(13 + T, 48, 40).times(self.top_xy.len() as u64) + Work::new(2 * off_axis, 0, 0);
        }
        // The finite body's compliance at the contact: the FEM's footprint-mean depth per newton
        // of the footprint traction minus the half-space's mean deflection of the same disc.
        let c = -self.combined_depth[2] - 16.0 / (3.0 * std::f64::consts::PI * std::f64::consts::PI * a * e_star);
        // delta + c F_H(delta) = D on the increasing side of the left-hand side.
        let Some(delta) = skelbench_contact::hertz_in_series(e_star, r, c, depth) else {
            return Err(BaselineError::Diverged(format!("local/global split: the FEM is stiffer than the half-space by {:.3e} m/N, too much for D = {depth:.3e} m", -c)));
        };
        let f = skelbench_contact::hertz_force(e_star, r, delta);
        use crate::counted;
        let scalars = counted::CONTACT_MODULUS + 6 + counted::HERTZ_IN_SERIES + counted::HERTZ_FORCE;
        tally!(scalars, 0, 0);
        let h = &self.combined[2];
        for (o, h) in self.out.iter_mut().zip(h) {
            tally!(3, 24, 24);
            *o = -h * f;
        }
        // On the top face: Hertz's field plus the finite body's correction, the FEM's field
        // minus the half-space disc's under the same footprint traction.
        for (i, &v) in self.top_vertices.iter().enumerate() {
            let rho = self.top_rho[i];
            let (ex, ey) = self.top_dir[i];
            let fem = self.out[v];
            let disc = Vector3::new(f * self.top_disc[i].1 * ex, f * self.top_disc[i].1 * ey, -f * self.top_disc[i].0);
            let correction = fem - disc;
            let w = skelbench_contact::hertz_deflection(r, delta, rho);
            let ur = skelbench_contact::hertz_radial_displacement(self.poisson, r, delta, rho);
            self.out[v] = Vector3::new(ur * ex, ur * ey, -w) + correction;
            tally!(SPLIT_TOP_FLOPS, 72, 24);
        }
        let (nv, nt) = (self.out.len() as u64, self.top_vertices.len() as u64);
        self.last_work += Work::new(scalars, 0, 0) + Work::new(3, 24, 24).times(nv) + Work::new(SPLIT_TOP_FLOPS, 72, 24).times(nt);
        Ok((Vector3::new(0.0, 0.0, f), depth))
    }

    /// Bytes held: the factor, the stiffness, the mesh-derived tables, the cached Green's
    /// functions and the combined fields.
    pub fn memory_bytes(&self) -> usize {
        let c = &self.columns;
        c.fem.cholesky.memory_bytes()
            + c.fem.stiffness.memory_bytes()
            + c.fem.nodes.len() * 24
            + c.fem.dofs.unknown.len() * 8
            + c.location.memory_bytes()
            + self.top.memory_bytes()
            + c.columns.iter().map(|k| (k.render.len() + k.top_z.len()) * 8).sum::<usize>()
            + c.index.len() * 32
            + self.combined.iter().map(|h| h.len() * 24).sum::<usize>()
            + self.out.len() * 24
            + self.top_vertices.len() * (8 + 8 + 16 + 16 + 16)
            + self.disc_table.len() * 16
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GreenFactory;
    use skelbench_method::work::tally;
    use skelbench_method::Method;

    /// The closed-form counted work of every update equals the instrumented count over exactly
    /// that update (`p1-h10mm` and its local/global split on `box`: force and depth loads, a
    /// repeated point and contact moves); the build's accounting is exact in its flops and
    /// bytes written and an upper bound on its bytes read (a clamped node's value is not read
    /// when a column is restricted), within 10 %.
    #[test]
    fn counted_work_matches_the_instrumented_count() {
        let (scene, mesh) = crate::halfspace::tests::scene("box");
        let (x, y) = (0.5 * scene.solid.size.x, 0.5 * scene.solid.size.y);
        let at = |dx: f64, dy: f64, load| ProbeState { point: Point2::new(x + dx, y + dy), load };
        let down = ProbeLoad::Force(Vector3::new(0.0, 0.0, -0.5));
        let slant = ProbeLoad::Force(Vector3::new(0.1, 0.0, -0.5));
        for config in ["p1-h10mm", "p1-h10mm-hertz"] {
            let _ = tally::take();
            let m = GreenFactory.build_green(&scene, &mesh, config).unwrap();
            let built = tally::take();
            let estimate = m.build_work().unwrap();
            println!("green/{config} build: accounting {estimate:?}, instrumented {built:?}");
            assert_eq!(estimate.flops, built.flops);
            assert_eq!(estimate.bytes_written, built.bytes_written);
            assert!(built.bytes_read <= estimate.bytes_read && built.bytes_read as f64 >= 0.9 * estimate.bytes_read as f64);
            let mut m = m;
            // A top-face node near the centre: an indentation there presses it (the 10 mm
            // mesh's nodes are farther apart than the contact patch).
            let node = m.model.top().xy.iter().copied().min_by(|a, b| (a - Point2::new(x, y)).norm().total_cmp(&(b - Point2::new(x, y)).norm())).unwrap();
            let on_node = |load| ProbeState { point: node, load };
            let probes = [
                on_node(ProbeLoad::Depth(1e-3)),
                on_node(ProbeLoad::Depth(2e-3)),
                at(0.0, 0.0, down),
                at(0.0, 0.0, down),
                at(0.0, 0.0, slant),
                at(0.0, 0.0, ProbeLoad::Depth(1e-3)),
                at(0.0, 0.0, ProbeLoad::Depth(1e-3)),
                at(0.003, -0.002, ProbeLoad::Depth(5e-4)),
                at(0.003, -0.002, ProbeLoad::Depth(1e-3)),
                at(0.003, -0.002, down),
            ];
            let mut pressed = 0;
            for probe in &probes {
                let _ = tally::take();
                Method::update(&mut m, probe).unwrap();
                let counted = tally::take();
                let work = Method::work(&m).unwrap();
                let stats = m.model.stats();
                println!(
                    "green/{config} {:?} at {:?}: {} active nodes, {} active-set iterations, work {work:?}, instrumented {counted:?}",
                    probe.load, probe.point, stats.active_nodes, stats.active_set_iterations
                );
                assert_eq!(work, counted);
                assert!(work.bytes_written >= 24 * mesh.vertices.len() as u64);
                if !config.ends_with("-hertz") && matches!(probe.load, ProbeLoad::Depth(_)) && stats.active_nodes > 0 {
                    pressed += 1;
                }
            }
            assert!(config.ends_with("-hertz") || pressed > 0, "an indentation solved the capacitance system");
        }
    }
}
