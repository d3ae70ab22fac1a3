//! `FrameSkeleton`: the paper's model built once per (scene, render mesh, options), rebuilt when
//! the contact moves, and updated per haptic step without allocating.

use nalgebra::{Matrix3, Point2, Point3, Vector3};
use skelbench_scene::{Face, RenderMesh, Scene};

use crate::anchor::{scene_anchors, Anchor};
use crate::curvature::vertex_curvature;
use crate::duffing::{Duffing, TABLE1_B, TABLE1_W0_SQUARED};
use crate::error::FrameError;
use crate::fixed_end::{fixed_end_displacement, strain_length};
use crate::interpolation::Interpolation;
use crate::options::{Blend, Combine, ContactMotion, DuffingCoefficients, FixedEnd, Options, ProbeSurface, Supports};
use crate::probe::{ProbeLoad, ProbeState, Response};
use crate::section::Section;
use crate::skeleton::{AnchorGraph, Skeleton};
use crate::stiffness::whole_frame_compliance;
use crate::topology::Topology;
use crate::watershed::{watershed, Regions};
use skelbench_method::tally;
use skelbench_method::work::{Work, TRANSCENDENTAL};

/// Flops counted for one call of a scalar closed form or iteration whose terms are not counted
/// one by one: the inverse of eq. 1 (Newton), the fixed-end law (eqs. 4-9) and strain length
/// per frame, the half-space fields of `crates/contact` (Hertz, disc, their series in
/// [`crate::contact_field`]) and its in-series Hertz solve: an estimate, five transcendental
/// calls' worth.
pub const CLOSED_FORM_CALL: u64 = 5 * TRANSCENDENTAL;

/// One `(node, frame)` pair of the unit-load solution: node displacement `c * share`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    node: u32,
    frame: u32,
    c: Matrix3<f64>,
}

/// A frame's fixed end: its node and the bar to its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FixedEndInfo {
    node: usize,
}

/// The curvature scale (1/m) of the watershed's merge depth: the smallest turning angle of the
/// surface normal across a sharp edge at an anchor (rad; the anchors' "curvature change",
/// paper section 2.3) over the mean edge length of the mesh (m), the curvature a vertex on
/// such an edge has at that mesh size. Sharp edges are those above [`crate::CREASE_ANGLE`].
pub fn merge_scale(vertices: &[Point3<f64>], topo: &Topology, anchors: &[Anchor]) -> f64 {
    let mut is_anchor = vec![false; vertices.len()];
    for a in anchors {
        is_anchor[a.vertex] = true;
    }
    let mut beta = f64::INFINITY;
    let mut total = 0.0;
    for e in &topo.edges {
        total += (vertices[e.vertices[1]] - vertices[e.vertices[0]]).norm();
        let d = topo.dihedral(e);
        if d > crate::CREASE_ANGLE && (is_anchor[e.vertices[0]] || is_anchor[e.vertices[1]]) {
            beta = beta.min(d);
        }
    }
    if !beta.is_finite() {
        beta = std::f64::consts::FRAC_PI_2;
    }
    beta / (total / topo.edges.len().max(1) as f64)
}

/// The force (N) from which a probe state is refused: far beyond any soft solid (a kilonewton
/// crushes the default suite's blocks), and low enough that forces times unit displacements
/// (about 1e-3 m/N) stay finite in the `f32` interpolation rows (largest 3.4e38).
pub const ABSURD_FORCE: f64 = 1e30;

/// The node displacement (m) from which an update is refused, for the same reason.
const ABSURD_DISPLACEMENT: f64 = 1e30;

/// The frame-skeleton model of one scene and render mesh.
#[derive(Debug, Clone)]
pub struct FrameSkeleton {
    scene: Scene,
    options: Options,
    section: Section,
    anchors: Vec<Anchor>,
    graph: AnchorGraph,
    vertices: Vec<Point3<f64>>,
    curvature: Vec<f64>,
    regions: Regions,
    interpolation: Interpolation,
    key_positions: Vec<Point3<f64>>,
    top_vertices: Vec<usize>,
    // Per contact.
    contact: Option<Point2<f64>>,
    skeleton: Option<Skeleton>,
    entries: Vec<Entry>,
    fixed_ends: Vec<FixedEndInfo>,
    whole: Vec<Matrix3<f64>>,
    footprint: Vec<(usize, f64)>,
    duffing: Duffing,
    touched: Vec<bool>,
    /// Node displacements per newton of the probe pressing along `-z` (m/N; node 0 is `A`).
    unit_nodes: Vec<Vector3<f64>>,
    /// The render-vertex field per newton of the probe pressing along `-z` (m/N), `f32`,
    /// three per vertex: `unit_field[3 v + c]` (the frames' part: the anchors, and `A` where
    /// its motion is the frame compliance).
    unit_field: Vec<f32>,
    /// The render-vertex field per metre of the contact point's motion along `-z`
    /// (dimensionless), `f32`, three per vertex: `A`'s part where the probe moves it.
    depth_field: Vec<f32>,
    /// Per vertex, the weight `phi` of `A` in the continuous blend (`Blend::Continuous`).
    phi: Vec<f64>,
    /// Per vertex, the part of `phi`'s denominator that does not depend on the contact
    /// (`Blend::Continuous`; 1/m^2): `d_C^-2 + sum_k d_k^-2`, summed at build time in the order
    /// [`FrameSkeleton::set_phi`] used to sum it per rebuild; [`PHI_CLAMPED`] for a vertex on a
    /// clamped face (`phi = 0`), infinite for a vertex at an anchor (`phi = 0` off `A`).
    phi_static: Vec<f64>,
    /// The vertex positions as three arrays (x, y, z; m) for the vectorised `phi` pass
    /// (`Blend::Continuous`; empty otherwise).
    soa: [Vec<f64>; 3],
    /// Per vertex, its distance to the nearest clamped face (m; infinite without one).
    clamp_distance: Vec<f64>,
    /// The Duffing law fitted to Hertz's for the scene (`DuffingCoefficients::Hertz`).
    hertz: Duffing,
    /// The runs `[start, end)` of vertices the update writes: those with a non-empty
    /// interpolation row or on the top face (the probe's footprint); the others stay zero.
    active: Vec<(u32, u32)>,
    /// Per contact row of the interpolation, its regions as a bit set (with at most 64 regions).
    contact_row_regions: Option<Vec<u64>>,
    /// The counted work of the last update ([`FrameSkeleton::work`]) and of the build.
    last_work: Work,
    build_work: Work,
    /// Whether the last update rebuilt (its work then adds [`FrameSkeleton::rebuild_work`],
    /// computed when asked).
    last_moved: bool,
    /// Sizes the counted work reads: the vertices the update writes, those of them off the
    /// clamped faces, the clamped anchors, and (per contact) the nodes the frames reach and
    /// whether the nearest top vertex was searched.
    active_count: usize,
    active_free: usize,
    clamped_anchors: usize,
    frame_nodes: usize,
    searched_nearest: bool,
    // Buffers of the update.
    node_disp: Vec<Vector3<f64>>,
    node_count: Vec<f64>,
    key_values: Vec<Vector3<f64>>,
    displacements: Vec<Vector3<f64>>,
}

impl FrameSkeleton {
    /// Builds the model from a scene and its render mesh (see [`FrameSkeleton::new`]).
    pub fn from_render_mesh(scene: &Scene, mesh: &RenderMesh, options: Options) -> Result<FrameSkeleton, FrameError> {
        FrameSkeleton::new(scene, &mesh.vertices, &mesh.triangles, options)
    }

    /// Precomputes everything that does not depend on the probe: anchors (the scene's
    /// feature points, matched to render vertices), the candidate bars between anchors, the bar
    /// section (square of side = the thinnest wall, or the declared `min_wall` without holes),
    /// vertex curvature, watershed regions, key points and interpolation weights.
    pub fn new(scene: &Scene, vertices: &[Point3<f64>], triangles: &[[usize; 3]], options: Options) -> Result<FrameSkeleton, FrameError> {
        options.check()?;
        let side = scene.thinnest_wall().map_or(scene.solid.min_wall, |w| w.thickness);
        let section = Section::new(&scene.material, side, scene.solid.size.y, &options);
        let hertz = hertz_duffing(scene)?;
        let continuous = options.blend == Blend::Continuous;
        let anchors = scene_anchors(scene, vertices)?;
        let graph = AnchorGraph::with_blocks(scene, &anchors, &section, options.arc_offset, matches!(options.combine, Combine::WholeFrame(_)))?;
        let topo = Topology::new(vertices, triangles);
        let curvature = vertex_curvature(vertices, &topo);
        let depth = options.segmentation.depth_fraction * merge_scale(vertices, &topo, &anchors);
        let regions = watershed(&topo, &curvature, depth);
        // Key points of each region: the anchors whose vertex belongs to it (in or on its border).
        let mut region_keys: Vec<Vec<usize>> = vec![Vec::new(); regions.count];
        for (k, a) in anchors.iter().enumerate() {
            for &r in regions.of(a.vertex) {
                region_keys[r].push(k);
            }
        }
        let tol = scene.length_tolerance();
        let lz = scene.solid.size.z;
        let top_vertices: Vec<usize> = (0..vertices.len()).filter(|&v| (vertices[v].z - lz).abs() <= tol).collect();
        let mut top_region = vec![false; regions.count];
        for &v in &top_vertices {
            if !regions.ridge[v] {
                top_region[regions.label[v]] = true;
            }
        }
        let clamped: Vec<bool> = vertices.iter().map(|p| scene.on_clamped_face(p)).collect();
        let mut vertex_keys = Vec::with_capacity(vertices.len());
        let mut may_touch = Vec::with_capacity(vertices.len());
        for v in 0..vertices.len() {
            if clamped[v] {
                vertex_keys.push(Vec::new());
                may_touch.push(false);
                continue;
            }
            let mut keys: Vec<usize> = regions.of(v).iter().flat_map(|&r| region_keys[r].iter().copied()).collect();
            keys.sort_unstable();
            keys.dedup();
            let touch = options.contact_key_point && regions.of(v).iter().any(|&r| top_region[r]);
            if keys.is_empty() && !touch && !continuous {
                let r = regions.label[v];
                return Err(FrameError::EmptyRegion { region: r, vertices: regions.label.iter().filter(|&&l| l == r).count() });
            }
            vertex_keys.push(keys);
            // The continuous blend carries A outside the interpolation.
            may_touch.push(touch && !continuous);
        }
        let key_positions: Vec<Point3<f64>> = anchors.iter().map(|a| a.position).collect();
        let scale = scene.solid.size.norm();
        let interpolation = Interpolation::new(vertices, &key_positions, &vertex_keys, &may_touch, options.weights, scale);
        let n_nodes = anchors.len() + 1;
        let mut is_top = vec![false; vertices.len()];
        top_vertices.iter().for_each(|&v| is_top[v] = true);
        let mut active: Vec<(u32, u32)> = Vec::new();
        for v in 0..vertices.len() {
            if !interpolation.row(v).0.is_empty() || is_top[v] || (continuous && !clamped[v]) {
                match active.last_mut() {
                    Some(run) if run.1 as usize == v => run.1 += 1,
                    _ => active.push((v as u32, v as u32 + 1)),
                }
            }
        }
        let clamp_distance: Vec<f64> = vertices.iter().map(|p| clamped_face_distance(scene, p)).collect();
        let (phi_static, soa) = if continuous {
            tally!(0, 24 * vertices.len(), 24 * vertices.len());
            (phi_static(vertices, &key_positions, &clamp_distance, tol), [0, 1, 2].map(|c| vertices.iter().map(|p| p[c]).collect()))
        } else {
            (Vec::new(), [Vec::new(), Vec::new(), Vec::new()])
        };
        let active_count = active.iter().map(|&(a, b)| (b - a) as usize).sum();
        let active_free = active.iter().flat_map(|&(a, b)| a as usize..b as usize).filter(|&v| clamp_distance[v] > tol).count();
        let free = clamp_distance.iter().filter(|&&d| d > tol).count();
        let build_work = build_work(vertices.len(), key_positions.len(), &interpolation, free, continuous);
        let contact_row_regions = (regions.count <= 64)
            .then(|| interpolation.contact_rows().iter().map(|&v| regions.of(v as usize).iter().fold(0u64, |m, &r| m | 1 << r)).collect());
        Ok(FrameSkeleton {
            scene: scene.clone(),
            options,
            section,
            graph,
            vertices: vertices.to_vec(),
            curvature,
            regions,
            interpolation,
            top_vertices,
            contact: None,
            skeleton: None,
            entries: Vec::new(),
            fixed_ends: Vec::new(),
            whole: vec![Matrix3::zeros(); n_nodes],
            footprint: Vec::new(),
            duffing: Duffing { mass: scene.probe.mass, w0_squared: TABLE1_W0_SQUARED, b: TABLE1_B },
            touched: vec![false; vertices.len()],
            unit_nodes: vec![Vector3::zeros(); n_nodes],
            unit_field: vec![0.0; 3 * vertices.len()],
            depth_field: vec![0.0; 3 * vertices.len()],
            phi: vec![0.0; if continuous { vertices.len() } else { 0 }],
            phi_static,
            soa,
            last_work: Work::ZERO,
            build_work,
            last_moved: false,
            active_count,
            active_free,
            clamped_anchors: anchors.iter().filter(|a| a.clamped).count(),
            frame_nodes: 0,
            searched_nearest: false,
            clamp_distance,
            hertz,
            active,
            contact_row_regions,
            node_disp: vec![Vector3::zeros(); n_nodes],
            node_count: vec![0.0; n_nodes],
            key_values: vec![Vector3::zeros(); anchors.len() + 1],
            displacements: vec![Vector3::zeros(); vertices.len()],
            key_positions,
            anchors,
        })
    }

    /// Builds the frames for the contact point `point` `(x, y)` (m) on the top face: skeleton,
    /// unit-load compliances per frame (or the whole-frame solve), the Duffing law, the probe
    /// footprint, and the interpolation rows that hold the contact key. [`FrameSkeleton::update`]
    /// calls it when the contact moves.
    pub fn rebuild(&mut self, point: Point2<f64>) -> Result<(), FrameError> {
        let size = self.scene.solid.size;
        let tol = self.scene.length_tolerance();
        if !(point.x >= -tol && point.x <= size.x + tol && point.y >= -tol && point.y <= size.y + tol) {
            return Err(FrameError::ContactOffTopFace { x: point.x, y: point.y });
        }
        let a = Point3::new(point.x, point.y, size.z);
        self.build_frames(&a)?;
        self.contact = Some(point);
        self.set_footprint(&a);
        // The unit-load solution along the probe's pressing direction: node displacements
        // per newton (m/N). Every reading is positively homogeneous in the force (the frame
        // solve is linear; eqs. 4-9 take their axes and strain length from the force's
        // direction and are linear in its size), so an update whose force on the body points
        // along -z only scales it.
        self.solve_nodes(&Vector3::new(0.0, 0.0, -1.0));
        self.unit_nodes.copy_from_slice(&self.node_disp);
        tally!(0, 24 * self.unit_nodes.len(), 24 * self.unit_nodes.len());
        self.duffing = self.duffing_law()?;
        let continuous = self.options.blend == Blend::Continuous;
        if self.options.contact_key_point && !continuous {
            self.set_contact_rows(&a);
        }
        self.set_unit_fields(&a, continuous);
        Ok(())
    }

    /// The counted work of the last rebuild, closed form in the arrays' sizes (see the crate's
    /// README, "Counted work"): the footprint search, the unit-load solve and its copy, the
    /// Duffing law, the contact rows (inverse distance), and the fields (the continuous blend's
    /// `phi`, one sum and the blend; or two `f32` sums). The skeleton and the frames'
    /// compliances (mesh-independent, a few dozen nodes) are not counted.
    pub fn rebuild_work(&self) -> Work {
        let n = self.unit_nodes.len() as u64;
        let na = self.anchors.len() as u64;
        let nv = self.vertices.len() as u64;
        let top = self.top_vertices.len() as u64;
        let continuous = self.options.blend == Blend::Continuous;
        let frames_move_a = self.options.contact_motion == ContactMotion::FrameCompliance;
        let mut w = Work::new(15 * top, 32 * top, 16 * self.footprint.len() as u64);
        w += self.solve_work();
        w += Work::new(0, 24 * n, 24 * n);
        if self.options.duffing == DuffingCoefficients::FrameStiffness {
            w += Work::new(2, 8, 0);
        }
        if self.options.contact_key_point && !continuous {
            let fp = self.footprint.len() as u64;
            w += Work::new(0, 17 * fp, fp);
            if self.searched_nearest {
                w += Work::new(36, 64, 0).times(top.saturating_sub(1));
            }
            w += Work::new(0, 12, 1).times(self.interpolation.contact_rows().len() as u64);
            w += self.interpolation.contact_work();
        }
        w += Work::new(0, 24 * na + if frames_move_a { 24 } else { 0 }, 24 * na + 24);
        if continuous {
            w += Work::new(11 * nv, 32 * nv, 8 * nv);
            w += Work::new(0, 24, 24);
            if self.blend_in_place() {
                w += self.interpolation.apply_work(true) + Work::new(10 * nv, 20 * nv, 16 * nv);
            } else {
                w += self.interpolation.apply_work(false) + Work::new(10 * nv, 32 * nv, 16 * nv);
            }
        } else {
            w += self.interpolation.apply_work(true).times(2);
            w += Work::new(0, 0, 24 * na + 24);
        }
        w
    }

    /// Whether the continuous blend's rebuild sums the anchors' field into the `f32` field and
    /// blends it there: where the sums are `f32` (the AVX2/FMA kernel) and no row holds the
    /// contact key (this blend carries `A` outside the interpolation), so that the `f64` sum
    /// would be exactly the widened `f32` one.
    fn blend_in_place(&self) -> bool {
        crate::interpolation::fast_path() && self.interpolation.contact_rows().is_empty()
    }

    /// The counted work of one frame solve (`solve_nodes`): the whole frame's
    /// `3 x 3` blocks times the force (15 flops, 72 bytes read, 24 written per node); or the
    /// frames: nodes and counts zeroed (32 bytes per node), the share (3 divisions), per frame
    /// its fixed end ([`CLOSED_FORM_CALL`] twice, its position read) under the paper's fixed
    /// ends, per `(node, frame)` entry `c share + shift` accumulated (22 flops; the entry, the
    /// node and its count read, 112 bytes; 32 written), the mean (per node its count read, and
    /// where the frames reach it 3 divisions, 24 bytes read and written); and the clamped
    /// anchors zeroed (24 bytes each).
    pub fn solve_work(&self) -> Work {
        let n = self.unit_nodes.len() as u64;
        let mut w = match self.options.combine {
            Combine::WholeFrame(_) => Work::new(15 * n, 72 * n, 24 * n),
            Combine::SumOfFrames | Combine::MeanOfFrames => {
                let mut w = Work::new(3, 0, 32 * n);
                if let FixedEnd::Paper { .. } = self.options.fixed_end {
                    w += Work::new(2 * CLOSED_FORM_CALL, 24, 0).times(self.fixed_ends.len() as u64);
                }
                w += Work::new(22, 112, 32).times(self.entries.len() as u64);
                if self.options.combine == Combine::MeanOfFrames {
                    w += Work::new(0, 8 * n, 0) + Work::new(3, 24, 24).times(self.frame_nodes as u64);
                }
                w
            }
        };
        w += Work::new(0, 0, 24 * self.clamped_anchors as u64);
        w
    }

    /// The counted work of the field of given node displacements
    /// ([`FrameSkeleton::interpolate_nodes`]): the keys copied (24 bytes read and written
    /// each), one `f64` sum, and the continuous blend (10 flops, 32 bytes read, 24 written
    /// per vertex; `u_A` read).
    fn interpolate_work(&self) -> Work {
        let na = self.anchors.len() as u64;
        let mut w = Work::new(0, 24 * na, 24 * na) + self.interpolation.apply_work(false);
        if self.options.blend == Blend::Continuous {
            let nv = self.phi.len() as u64;
            w += Work::new(0, 24, 24) + Work::new(10 * nv, 32 * nv, 24 * nv);
        } else {
            w += Work::new(0, 24, 24);
        }
        w
    }

    /// The counted work of the probe's surface at depth `depth` (m): per footprint vertex its
    /// entry (16 bytes) and `z` read, the sphere (15 flops, one more to compare `rho^2` where
    /// it replaces), `z` stored; 3 flops for the contact radius.
    fn surface_work(&self, depth: f64) -> Work {
        if self.options.probe_surface == ProbeSurface::Off || !(depth > 0.0) {
            return Work::ZERO;
        }
        let replace = u64::from(self.options.probe_surface == ProbeSurface::Replace);
        Work::new(3, 0, 0) + Work::new(15 + replace, 24, 8).times(self.footprint.len() as u64)
    }

    /// The counted work of the local contact field: per written vertex its clamp distance read,
    /// per one off the clamped faces its position read, its distance to `A` (18 flops), the
    /// half-space's closed form ([`CLOSED_FORM_CALL`]), `z` read, lowered (1 flop) and stored.
    fn local_field_work(&self) -> Work {
        Work::new(0, 8 * self.active_count as u64, 0) + Work::new(19 + CLOSED_FORM_CALL, 32, 8).times(self.active_free as u64)
    }

    /// The counted work ([`skelbench_method::work`]) of the last update: its steady part and,
    /// where the contact moved, the rebuild ([`FrameSkeleton::rebuild_work`]).
    pub fn work(&self) -> Work {
        self.last_work + if self.last_moved { self.rebuild_work() } else { Work::ZERO }
    }

    /// The counted work of the build: the interpolation's weights and the continuous blend's static sums (an estimate; see the crate's README, "Counted work").
    pub fn build_work(&self) -> Work {
        self.build_work
    }

    /// The skeleton for the contact at `a` (m) and its frames' unit-load compliances (or the
    /// whole-frame solve), into `entries`, `fixed_ends`, `whole` and `skeleton`.
    fn build_frames(&mut self, a: &Point3<f64>) -> Result<(), FrameError> {
        let skeleton = Skeleton::build(&self.scene, &self.anchors, &self.graph, a, &self.section)?;
        self.entries.clear();
        self.fixed_ends.clear();
        let mut compliances = Vec::new();
        for (f, path) in skeleton.frames.iter().enumerate() {
            skeleton.frame_compliances(f, &mut compliances);
            for (&node, &c) in path.iter().zip(&compliances) {
                self.entries.push(Entry { node: node as u32, frame: f as u32, c });
            }
            self.fixed_ends.push(FixedEndInfo { node: *path.last().expect("a frame has nodes") });
        }
        if let Combine::WholeFrame(supports) = self.options.combine {
            let mut clamped: Vec<bool> = std::iter::once(false).chain(self.anchors.iter().map(|an| an.clamped)).collect();
            if supports == Supports::FixedEnds {
                clamped.iter_mut().for_each(|c| *c = false);
                for fe in &self.fixed_ends {
                    clamped[fe.node] = true;
                }
            }
            self.whole = whole_frame_compliance(&skeleton, &clamped)?;
        }
        // The nodes the frames reach (for the counted work), with the solve's counts as scratch
        // (the solve zeroes them before use).
        self.node_count.iter_mut().for_each(|c| *c = 0.0);
        self.entries.iter().for_each(|e| self.node_count[e.node as usize] = 1.0);
        self.frame_nodes = self.node_count.iter().filter(|&&c| c > 0.0).count();
        self.skeleton = Some(skeleton);
        Ok(())
    }

    /// Footprint: the top-face vertices within the probe radius of the contact `a`
    /// (horizontal distance, m).
    #[inline]
    fn set_footprint(&mut self, a: &Point3<f64>) {
        let r = self.scene.probe.radius;
        self.footprint.clear();
        for &v in &self.top_vertices {
            let p = self.vertices[v];
            let rho = ((p.x - a.x).powi(2) + (p.y - a.y).powi(2)).sqrt();
            tally!(5 + TRANSCENDENTAL, 8 + 24, 0);
            if rho < r {
                tally!(0, 0, 16);
                self.footprint.push((v, rho));
            }
        }
    }

    /// The Duffing law of the options, from the unit-load solution where it is the frames'.
    fn duffing_law(&self) -> Result<Duffing, FrameError> {
        Ok(match self.options.duffing {
            DuffingCoefficients::Literal => Duffing { mass: self.scene.probe.mass, w0_squared: TABLE1_W0_SQUARED, b: TABLE1_B },
            DuffingCoefficients::Given { w0_squared, b } => Duffing { mass: self.scene.probe.mass, w0_squared, b },
            DuffingCoefficients::FrameStiffness => {
                let compliance = -self.unit_nodes[0].z;
                tally!(2, 8, 0);
                if !(compliance > 0.0 && compliance.is_finite()) {
                    return Err(FrameError::NonPositiveStiffness { compliance });
                }
                Duffing { mass: self.scene.probe.mass, w0_squared: 1.0 / (compliance * self.scene.probe.mass), b: 0.0 }
            }
            DuffingCoefficients::Hertz => self.hertz,
        })
    }

    /// Interpolation rows holding the contact key: marks those of the regions in contact at
    /// `a` (the footprint's, else the nearest top vertex's) as touched.
    fn set_contact_rows(&mut self, a: &Point3<f64>) {
        let mut in_contact = vec![false; self.regions.count];
        let mut any = false;
        for &(v, _) in &self.footprint {
            tally!(0, 17, 1);
            if !self.regions.ridge[v] {
                in_contact[self.regions.label[v]] = true;
                any = true;
            }
        }
        self.searched_nearest = !any;
        if !any {
            let nearest = self.top_vertices.iter().copied().min_by(|&u, &w| {
                tally!(2 * (8 + TRANSCENDENTAL), 2 * (8 + 24), 0);
                (self.vertices[u] - a).norm().total_cmp(&(self.vertices[w] - a).norm())
            });
            if let Some(v) = nearest {
                in_contact[self.regions.label[v]] = true;
            }
        }
        if let Some(masks) = &self.contact_row_regions {
            let mask = in_contact.iter().enumerate().fold(0u64, |m, (r, &c)| m | (u64::from(c) << r));
            for (&v, &m) in self.interpolation.contact_rows().iter().zip(masks) {
                tally!(0, 12, 1);
                self.touched[v as usize] = m & mask != 0;
            }
        } else {
            for &v in self.interpolation.contact_rows() {
                let v = v as usize;
                tally!(0, 12, 1);
                self.touched[v] = self.regions.of(v).iter().any(|&r| in_contact[r]);
            }
        }
        self.interpolation.set_contact(&self.vertices, &self.key_positions, a, &self.touched);
    }

    /// The fields of every render vertex for the contact at `a`: `unit_field` per newton of
    /// force (the frames' part, m/N) and `depth_field` per metre of the contact point's own
    /// motion along -z (A's part, dimensionless).
    fn set_unit_fields(&mut self, a: &Point3<f64>, continuous: bool) {
        let na = self.anchors.len();
        let frames_move_a = self.options.contact_motion == ContactMotion::FrameCompliance;
        self.key_values[..na].copy_from_slice(&self.unit_nodes[1..]);
        self.key_values[na] = if frames_move_a { self.unit_nodes[0] } else { Vector3::zeros() };
        tally!(0, 24 * na + if frames_move_a { 24 } else { 0 }, 24 * na + 24);
        if continuous {
            self.set_phi(a);
            let unit_a = self.key_values[na];
            self.key_values[na] = Vector3::zeros();
            tally!(0, 24, 24);
            if self.blend_in_place() {
                // The AVX2 sums are `f32` (no contact rows in this blend): summed straight into
                // the `f32` field, then blended there, with the same values as through `f64`.
                self.interpolation.apply_f32(&self.key_values, &mut self.unit_field);
                blend_fields_in_place(&self.phi, &unit_a, frames_move_a, &mut self.unit_field, &mut self.depth_field);
            } else {
                self.interpolation.apply(&self.key_values, &mut self.displacements);
                blend_fields(&self.phi, &self.displacements, &unit_a, frames_move_a, &mut self.unit_field, &mut self.depth_field);
            }
        } else {
            self.interpolation.apply_f32(&self.key_values, &mut self.unit_field);
            self.key_values[..na].iter_mut().for_each(|k| *k = Vector3::zeros());
            self.key_values[na] = if frames_move_a { Vector3::zeros() } else { -Vector3::z() };
            tally!(0, 0, 24 * na + 24);
            self.interpolation.apply_f32(&self.key_values, &mut self.depth_field);
        }
    }

    /// The continuous blend's weight of `A` at every vertex: `phi = d_A^-2 / (d_A^-2 +
    /// sum_k d_k^-2 + d_C^-2)` (see [`Blend::Continuous`]); 1 at `A`, 0 at the anchors and on
    /// the clamped faces. Only `d_A` depends on the contact: the rest of the denominator is
    /// [`FrameSkeleton::phi_static`], summed at build time, so a rebuild makes one distance and
    /// two divisions per vertex (the same operations, in the same order, as summing it here:
    /// bit for bit the same `phi`), in a branch-free loop over the positions' three arrays.
    fn set_phi(&mut self, a: &Point3<f64>) {
        let tol = self.scene.length_tolerance();
        set_phi_kernel(a, tol * tol, &self.soa, &self.phi_static, &mut self.phi);
    }

    /// Node displacements (m) under the force `force` (N) on the body at `A`, into `node_disp`.
    fn solve_nodes(&mut self, force: &Vector3<f64>) {
        let skeleton = self.skeleton.as_ref().expect("rebuilt");
        match self.options.combine {
            Combine::WholeFrame(_) => {
                for (d, g) in self.node_disp.iter_mut().zip(&self.whole) {
                    tally!(15, 72, 24);
                    *d = g * force;
                }
            }
            Combine::SumOfFrames | Combine::MeanOfFrames => {
                self.node_disp.iter_mut().for_each(|d| *d = Vector3::zeros());
                self.node_count.iter_mut().for_each(|c| *c = 0.0);
                let share = force / self.fixed_ends.len() as f64;
                tally!(3, 0, 32 * self.node_disp.len());
                let mut current = u32::MAX;
                let mut shift = Vector3::zeros();
                for e in &self.entries {
                    if e.frame != current {
                        current = e.frame;
                        shift = match self.options.fixed_end {
                            FixedEnd::Clamped => Vector3::zeros(),
                            FixedEnd::Paper { fibre, out_of_plane } => {
                                let node = self.fixed_ends[current as usize].node;
                                let p = skeleton.positions[node];
                                let bar = skeleton.bars[node].as_ref().expect("fixed bar");
                                let length = strain_length(&self.scene, &p, &share);
                                tally!(2 * CLOSED_FORM_CALL, 24, 0);
                                fixed_end_displacement(bar, &p, &share, &self.section, fibre, out_of_plane, length)
                            }
                        };
                    }
                    let n = e.node as usize;
                    tally!(22, 112, 32);
                    self.node_disp[n] += e.c * share + shift;
                    self.node_count[n] += 1.0;
                }
                if self.options.combine == Combine::MeanOfFrames {
                    for (d, &c) in self.node_disp.iter_mut().zip(&self.node_count) {
                        tally!(0, 8, 0);
                        if c > 0.0 {
                            tally!(3, 24, 24);
                            *d /= c;
                        }
                    }
                }
            }
        }
        // An anchor on a clamped face does not move (METHOD.md).
        for (k, a) in self.anchors.iter().enumerate() {
            if a.clamped {
                tally!(0, 0, 24);
                self.node_disp[k + 1] = Vector3::zeros();
            }
        }
    }

    /// One haptic update: the contact force (N; eq. 1 for a depth load, or the given force) and
    /// every render vertex's displacement (m), with the depth used (m).
    ///
    /// Rebuilds the frames if the contact point moved; otherwise allocates nothing: the force
    /// (eq. 1 or its inverse), the frame solve, every render vertex's displacement, and the
    /// probe's surface under the footprint (local deformation, paper section 2.3).
    ///
    /// A force on the body along `-z` (every `Depth` load, a `Force` with zero `x` and `y`)
    /// scales the contact's unit-load solution (nodes and the `f32` vertex field made by
    /// [`FrameSkeleton::rebuild`]): one pass that reads 12 and writes 24 bytes per vertex. Any
    /// other force solves the frames for it (a 3x3 product per node and frame, plus eqs. 4-9
    /// per fixed end) and runs the sparse weighted sum over the vertices
    /// ([`Interpolation::apply`]).
    /// Refuses, as [`FrameError::BadProbe`], a probe state whose force (given, or from the
    /// Duffing law at the given depth) reaches [`ABSURD_FORCE`]: the linear scaling would
    /// overflow to non-finite displacements (found by the probe-state fuzzing of
    /// `crates/hostile`).
    pub fn update(&mut self, probe: &ProbeState) -> Result<Response<'_>, FrameError> {
        self.update_inner(probe, None)
    }

    /// One update of a depth load with the force on the probe given (N) instead of eq. 1's:
    /// the force-law oracle of the error budget (the reference's force fed to the frames).
    /// Under a `Force` load this is [`FrameSkeleton::update`].
    pub fn update_with_force(&mut self, probe: &ProbeState, force: f64) -> Result<Response<'_>, FrameError> {
        if !(force.is_finite() && force.abs() < ABSURD_FORCE) {
            return Err(FrameError::BadProbe { field: "force", value: force, rule: "must be finite and below 1e30 N" });
        }
        self.update_inner(probe, Some(force))
    }

    /// The field this reading makes of given node displacements (m): `contact` for `A`,
    /// `anchors` for the anchors in [`FrameSkeleton::anchors`] order, with the probe at depth
    /// `depth` (m) for the probe surface; the contact at `point`. The interpolation oracle of
    /// the error budget: fed with the reference's own displacements at the key points, it gives
    /// the best field the segmentation and the weights can make.
    pub fn field_from_nodes(&mut self, point: Point2<f64>, contact: Vector3<f64>, anchors: &[Vector3<f64>], depth: f64) -> Result<&[Vector3<f64>], FrameError> {
        if anchors.len() != self.anchors.len() {
            return Err(FrameError::InvalidOption { field: "anchors", message: format!("{} displacements for {} anchors", anchors.len(), self.anchors.len()) });
        }
        if self.contact != Some(point) {
            self.rebuild(point)?;
        }
        self.node_disp[0] = contact;
        self.node_disp[1..].copy_from_slice(anchors);
        self.interpolate_nodes();
        self.apply_probe_surface(depth);
        Ok(&self.displacements)
    }

    /// The field of the node displacements in `node_disp` (node 0 is `A`), by this reading's
    /// interpolation and blend, into `displacements`.
    fn interpolate_nodes(&mut self) {
        let na = self.anchors.len();
        self.key_values[..na].copy_from_slice(&self.node_disp[1..]);
        tally!(0, 24 * na, 24 * na);
        if self.options.blend == Blend::Continuous {
            self.key_values[na] = Vector3::zeros();
            self.interpolation.apply(&self.key_values, &mut self.displacements);
            let ua = self.node_disp[0];
            tally!(0, 24, 24);
            for (u, &phi) in self.displacements.iter_mut().zip(&self.phi) {
                tally!(10, 32, 24);
                *u = *u * (1.0 - phi) + ua * phi;
            }
        } else {
            self.key_values[na] = self.node_disp[0];
            tally!(0, 24, 24);
            self.interpolation.apply(&self.key_values, &mut self.displacements);
        }
    }

    /// The probe's surface under the footprint at depth `depth` (m), as the reading asks.
    fn apply_probe_surface(&mut self, depth: f64) {
        if self.options.probe_surface == ProbeSurface::Off || !(depth > 0.0) {
            return;
        }
        let r = self.scene.probe.radius;
        let dd = depth.min(r);
        let contact_radius2 = dd * (2.0 * r - dd);
        let replace = self.options.probe_surface == ProbeSurface::Replace;
        tally!(3, 0, 0);
        for &(v, rho) in &self.footprint {
            // Sphere surface below the vertex: z = Lz - D + r - sqrt(r^2 - rho^2).
            let sphere = crate::contact_field::sphere_surface(r, depth, rho);
            // Stored either way (its own value where the sphere does not reach it).
            let z = self.displacements[v].z;
            self.displacements[v].z = if replace {
                if rho * rho < contact_radius2 { sphere } else { z }
            } else if z > sphere {
                sphere
            } else {
                z
            };
            tally!(15 + u64::from(replace), 24, 8);
        }
    }

    /// The local contact field (`Options::local_field`): every vertex off the clamped faces
    /// gains the half-space's normal surface displacement at its distance from `A`, of the
    /// Hertz sphere at approach `delta` (m) or, for `disc_force` (N), of the uniform disc.
    fn add_local_field(&mut self, delta: f64, disc_force: Option<f64>) {
        let a = match self.contact {
            Some(p) => Point3::new(p.x, p.y, self.scene.solid.size.z),
            None => return,
        };
        let m = &self.scene.material;
        let e_star = crate::contact_field::contact_modulus(m.young, m.poisson);
        let r = self.scene.probe.radius;
        let tol = self.scene.length_tolerance();
        for &(start, end) in &self.active {
            for v in start as usize..end as usize {
                tally!(0, 8, 0);
                if self.clamp_distance[v] <= tol {
                    continue;
                }
                tally!(19 + CLOSED_FORM_CALL, 32, 8);
                let rho = (self.vertices[v] - a).norm();
                let w = match disc_force {
                    Some(f) => crate::contact_field::disc_deflection(e_star, r, f, rho),
                    None => crate::contact_field::hertz_deflection(r, delta, rho),
                };
                self.displacements[v].z -= w;
            }
        }
    }

    /// The local approach `delta` (m) and force (N) of the local contact field at depth `d` (m):
    /// `delta + c_A F_H(delta) = d` with `c_A` the frames' compliance at `A` along `-z` (m/N) and
    /// `F_H` Hertz's force ([`crate::contact_field::hertz_in_series`]).
    fn local_hertz(&self, d: f64) -> (f64, f64) {
        let m = &self.scene.material;
        let e_star = crate::contact_field::contact_modulus(m.young, m.poisson);
        let r = self.scene.probe.radius;
        let c = (-self.unit_nodes[0].z).max(0.0);
        let delta = crate::contact_field::hertz_in_series(e_star, r, c, d).expect("a compliance c >= 0 always has the root");
        (delta, crate::contact_field::hertz_force(e_star, r, delta))
    }

    fn update_inner(&mut self, probe: &ProbeState, force_override: Option<f64>) -> Result<Response<'_>, FrameError> {
        if !(probe.point.x.is_finite() && probe.point.y.is_finite()) {
            return Err(FrameError::BadProbe { field: "point", value: f64::NAN, rule: "must be finite" });
        }
        let mut work = Work::ZERO;
        let mut moved = false;
        if self.contact != Some(probe.point) {
            self.rebuild(probe.point)?;
            moved = true;
        }
        let normal = Vector3::z();
        // The local contact field's approach and Hertz force, solved once per update.
        let mut local = None;
        let (force_on_body, reported, depth) = match probe.load {
            ProbeLoad::Depth(d) => {
                if !(d.is_finite() && d >= 0.0) {
                    return Err(FrameError::BadProbe { field: "depth", value: d, rule: "must be finite and >= 0" });
                }
                if self.options.local_field && force_override.is_none() {
                    local = Some(self.local_hertz(d));
                    tally!(CLOSED_FORM_CALL, 0, 0);
                    work += Work::new(CLOSED_FORM_CALL, 0, 0);
                }
                let f = match (force_override, local) {
                    (Some(f), _) => f,
                    (None, Some((_, f))) => f,
                    (None, None) => {
                        // Eq. 1: 7 flops (the cube as two multiplies).
                        tally!(7, 0, 0);
                        work += Work::new(7, 0, 0);
                        self.duffing.force(d)
                    }
                };
                if !(f.abs() < ABSURD_FORCE) {
                    return Err(FrameError::BadProbe { field: "depth", value: d, rule: "gives a Duffing force beyond 1e30 N" });
                }
                (-normal * f, normal * f, d)
            }
            ProbeLoad::Force(f) => {
                if !f.iter().all(|x| x.is_finite()) {
                    return Err(FrameError::BadProbe { field: "force", value: f.norm(), rule: "must be finite" });
                }
                if !(f.norm() < ABSURD_FORCE) {
                    return Err(FrameError::BadProbe { field: "force", value: f.norm(), rule: "must be below 1e30 N" });
                }
                let pressing = (-f.dot(&normal)).max(0.0);
                tally!(CLOSED_FORM_CALL, 0, 0);
                work += Work::new(CLOSED_FORM_CALL, 0, 0);
                let depth = match self.options.contact_motion {
                    ContactMotion::ProbeDisc => {
                        // Boussinesq: centre deflection of a half-space under a uniform disc of
                        // radius a carrying F, 2 (1 - nu^2) F / (pi a E) (METHOD.md).
                        let m = &self.scene.material;
                        2.0 * (1.0 - m.poisson * m.poisson) * f.norm() / (std::f64::consts::PI * self.scene.probe.radius * m.young)
                    }
                    ContactMotion::Probe | ContactMotion::FrameCompliance => self.duffing.depth(pressing).unwrap_or(0.0),
                };
                (f, f, depth)
            }
        };
        let probe_moves_a = self.options.contact_motion != ContactMotion::FrameCompliance;
        if force_on_body.x == 0.0 && force_on_body.y == 0.0 && force_on_body.z <= 0.0 {
            // Pressing along -z: the unit-load solution scaled by the force (N), and A's part
            // by its own motion (m).
            let s = -force_on_body.z;
            for (d, u) in self.node_disp.iter_mut().zip(&self.unit_nodes) {
                tally!(3, 24, 24);
                *d = u * s;
            }
            let n = self.unit_nodes.len() as u64;
            work += Work::new(3 * n, 24 * n, 24 * n) + Work::new(9, 24, 24).times(self.active_count as u64);
            let sd = if probe_moves_a { depth } else { 0.0 };
            if probe_moves_a {
                tally!(3, 0, 24);
                work += Work::new(3, 0, 24);
                self.node_disp[0] = -normal * depth;
            }
            scale_fields(s, &self.unit_field, sd, &self.depth_field, &self.active, &mut self.displacements);
        } else {
            self.solve_nodes(&force_on_body);
            let n = self.node_disp.len() as u64;
            tally!(0, 24 * n, 0);
            work += self.solve_work() + Work::new(0, 24 * n, 0) + self.interpolate_work();
            if !self.node_disp.iter().all(|u| u.iter().all(|x| x.abs() < ABSURD_DISPLACEMENT)) {
                return Err(FrameError::BadProbe { field: "force", value: force_on_body.norm(), rule: "gives node displacements beyond 1e30 m" });
            }
            if probe_moves_a {
                // A moves by D along the force on the body.
                let n = force_on_body.norm();
                tally!(9 + TRANSCENDENTAL, 0, 24);
                work += Work::new(9 + TRANSCENDENTAL, 0, 24);
                self.node_disp[0] = if n > 0.0 { force_on_body * (depth / n) } else { Vector3::zeros() };
            }
            self.interpolate_nodes();
        }
        self.apply_probe_surface(depth);
        work += self.surface_work(depth);
        let mut depth = depth;
        if self.options.local_field {
            work += self.local_field_work();
            match probe.load {
                ProbeLoad::Depth(d) => {
                    let delta = local.map_or((d + self.node_disp[0].z).max(0.0), |(delta, _)| delta);
                    self.add_local_field(delta, None);
                }
                ProbeLoad::Force(f) => {
                    let pressing = (-f.dot(&normal)).max(0.0);
                    self.add_local_field(0.0, Some(pressing));
                    let m = &self.scene.material;
                    let e_star = crate::contact_field::contact_modulus(m.young, m.poisson);
                    depth = -self.node_disp[0].z + crate::contact_field::disc_centre_deflection(e_star, self.scene.probe.radius, pressing);
                    tally!(CLOSED_FORM_CALL, 0, 0);
                    work += Work::new(CLOSED_FORM_CALL, 0, 0);
                }
            }
        }
        self.last_work = work;
        self.last_moved = moved;
        Ok(Response { force: reported, depth, displacements: &self.displacements })
    }

    /// The anchors, in `Scene::feature_points` order.
    pub fn anchors(&self) -> &[Anchor] {
        &self.anchors
    }

    /// The bar section.
    pub fn section(&self) -> &Section {
        &self.section
    }

    /// The options.
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// The skeleton of the current contact, if any.
    pub fn skeleton(&self) -> Option<&Skeleton> {
        self.skeleton.as_ref()
    }

    /// The segmentation.
    pub fn regions(&self) -> &Regions {
        &self.regions
    }

    /// Per-vertex curvature (1/m).
    pub fn curvature(&self) -> &[f64] {
        &self.curvature
    }

    /// The interpolation weights.
    pub fn interpolation(&self) -> &Interpolation {
        &self.interpolation
    }

    /// The Duffing law in force for the current contact.
    pub fn duffing(&self) -> &Duffing {
        &self.duffing
    }

    /// The displacements of the skeleton's nodes from the last update (m): node 0 is the
    /// contact point, node `k + 1` anchor `k`.
    pub fn node_displacements(&self) -> &[Vector3<f64>] {
        &self.node_disp
    }

    /// The render-mesh vertices (m).
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Bytes one update along `-z` (every `Depth` load) reads and writes, `(read, written)`:
    /// the `f32` unit and depth fields of the written vertices (12 bytes each), the footprint
    /// and the unit node solution read; the written vertices' displacements and the node
    /// displacements written. The roofline of the update: it cannot be faster than a stream
    /// over these bytes. (The counted work, [`FrameSkeleton::work`], also counts the probe
    /// surface's reads and writes of `z`.)
    pub fn update_traffic(&self) -> (usize, usize) {
        let written = self.active_count;
        let nodes = self.unit_nodes.len() * 24;
        (written * 24 + self.footprint.len() * 16 + nodes, written * 24 + nodes)
    }

    /// Bytes read and written by one update along `-z` (the sum of
    /// [`FrameSkeleton::update_traffic`]).
    pub fn update_bytes(&self) -> usize {
        let (read, written) = self.update_traffic();
        read + written
    }

    /// Bytes the model holds (memory): per vertex its position, curvature, regions, weights
    /// (`f64` rows and their `f32` packed copy), unit field and displacement (linear in the
    /// vertex count), plus the anchor graph (quadratic in the anchor count, independent of the
    /// mesh) and the current skeleton.
    pub fn memory_bytes(&self) -> usize {
        let n = self.vertices.len();
        let r = &self.regions;
        let per_vertex = n * (24 + 8 + 1) // positions, curvature, touched
            + r.label.len() * 8 + r.ridge.len() + r.offsets.len() * 8 + r.sets.len() * 8
            + self.interpolation.memory_bytes()
            + self.top_vertices.len() * 8
            + self.unit_field.len() * 4
            + self.depth_field.len() * 4
            + (self.phi.len() + self.phi_static.len() + self.clamp_distance.len()) * 8
            + self.soa.iter().map(|c| c.len() * 8).sum::<usize>()
            + self.displacements.len() * 24
            + self.active.len() * 8
            + self.contact_row_regions.as_ref().map_or(0, |m| m.len() * 8)
            + self.footprint.capacity() * 16;
        let nodes = self.node_disp.len() * (24 + 8 + 24 + 24 + 72) // node_disp, node_count, key_values, unit_nodes, whole
            + self.entries.capacity() * std::mem::size_of::<Entry>()
            + self.fixed_ends.capacity() * std::mem::size_of::<FixedEndInfo>()
            + self.anchors.len() * std::mem::size_of::<Anchor>()
            + self.key_positions.len() * 24;
        let skeleton = self.skeleton.as_ref().map_or(0, |s| {
            s.positions.len() * (24 + 8 + std::mem::size_of::<Option<crate::Bar>>() + 288 + 8)
                + s.frames.iter().map(|f| f.len() * 8 + 24).sum::<usize>()
        });
        per_vertex + nodes + skeleton + self.graph.memory_bytes()
    }

    /// Whether vertex `v` lies on a clamped face.
    pub fn on_clamped_face(&self, v: usize) -> bool {
        self.scene.on_clamped_face(&self.vertices[v])
    }

    /// The box face names a vertex lies on, for diagnostics.
    pub fn faces_at(&self, v: usize) -> Vec<Face> {
        self.scene.faces_at(&self.vertices[v])
    }
}

/// The continuous blend's fields per vertex `v` (`phi[v]` its weight of `A`, `anchors[v]` the
/// anchors' interpolated field, `unit_a` the contact's): `unit[3 v + c] = anchors[v][c] (1 -
/// phi) + unit_a[c] phi` and `depth[3 v + 2] = -phi` (0 where the frames move `A`), as `f32`.
/// The depth field's `x` and `y` are never written: they stay the zeros of the build (no other
/// code writes this blend's depth field). With AVX where the CPU has it.
fn blend_fields(phi: &[f64], anchors: &[Vector3<f64>], unit_a: &Vector3<f64>, frames_move_a: bool, unit: &mut [f32], depth: &mut [f32]) {
    assert_eq!(std::mem::size_of::<Vector3<f64>>(), 24);
    let n = phi.len();
    let anchors = &anchors[..n];
    // SAFETY: `Vector3<f64>` is three contiguous `f64` (size asserted above).
    let flat = unsafe { std::slice::from_raw_parts(anchors.as_ptr() as *const f64, 3 * n) };
    let ua = [unit_a.x, unit_a.y, unit_a.z];
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked above).
            unsafe { blend_avx(phi, flat, ua, frames_move_a, &mut unit[..3 * n], &mut depth[..3 * n]) };
            return;
        }
    }
    blend_portable(phi, flat, ua, frames_move_a, &mut unit[..3 * n], &mut depth[..3 * n]);
}

#[inline(always)]
fn blend_portable(phi: &[f64], anchors: &[f64], ua: [f64; 3], frames_move_a: bool, unit: &mut [f32], depth: &mut [f32]) {
    for (((&phi, d), u), dd) in phi.iter().zip(anchors.chunks_exact(3)).zip(unit.chunks_exact_mut(3)).zip(depth.chunks_exact_mut(3)) {
        let w = 1.0 - phi;
        u[0] = (d[0] * w + ua[0] * phi) as f32;
        u[1] = (d[1] * w + ua[1] * phi) as f32;
        u[2] = (d[2] * w + ua[2] * phi) as f32;
        dd[2] = if frames_move_a { 0.0 } else { (-phi) as f32 };
        tally!(10, 32, 16);
    }
}

/// [`blend_fields`] with the anchors' field already in `unit` (`f32`, exactly the values the
/// `f64` sum would have), blended in place.
fn blend_fields_in_place(phi: &[f64], unit_a: &Vector3<f64>, frames_move_a: bool, unit: &mut [f32], depth: &mut [f32]) {
    let n = phi.len();
    let ua = [unit_a.x, unit_a.y, unit_a.z];
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked above).
            unsafe { blend_in_place_avx(phi, ua, frames_move_a, &mut unit[..3 * n], &mut depth[..3 * n]) };
            return;
        }
    }
    blend_in_place_portable(phi, ua, frames_move_a, &mut unit[..3 * n], &mut depth[..3 * n]);
}

#[inline(always)]
fn blend_in_place_portable(phi: &[f64], ua: [f64; 3], frames_move_a: bool, unit: &mut [f32], depth: &mut [f32]) {
    for ((&phi, u), dd) in phi.iter().zip(unit.chunks_exact_mut(3)).zip(depth.chunks_exact_mut(3)) {
        let w = 1.0 - phi;
        u[0] = (f64::from(u[0]) * w + ua[0] * phi) as f32;
        u[1] = (f64::from(u[1]) * w + ua[1] * phi) as f32;
        u[2] = (f64::from(u[2]) * w + ua[2] * phi) as f32;
        dd[2] = if frames_move_a { 0.0 } else { (-phi) as f32 };
        tally!(10, 20, 16);
    }
}

/// [`blend_in_place_portable`] compiled for AVX.
///
/// # Safety
/// The CPU must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn blend_in_place_avx(phi: &[f64], ua: [f64; 3], frames_move_a: bool, unit: &mut [f32], depth: &mut [f32]) {
    blend_in_place_portable(phi, ua, frames_move_a, unit, depth)
}

/// [`blend_portable`] compiled for AVX.
///
/// # Safety
/// The CPU must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn blend_avx(phi: &[f64], anchors: &[f64], ua: [f64; 3], frames_move_a: bool, unit: &mut [f32], depth: &mut [f32]) {
    blend_portable(phi, anchors, ua, frames_move_a, unit, depth)
}

/// The counted work of the build (an estimate, see the crate's README): the interpolation's
/// inverse-distance weights ([`Interpolation::build_work`]) and, for the continuous blend, the
/// contact-free sums of `phi` ([`phi_static`]: per vertex its clamp distance read and its sum
/// stored, 8 bytes each; off the clamped faces 2 flops, and per key 10 flops and 24 bytes read) and the
/// positions' three arrays (24 bytes read and written per vertex), counted as if no vertex
/// sat on an anchor. The topology, curvature, watershed, anchor graph and packing are not
/// counted.
fn build_work(vertices: usize, keys: usize, interpolation: &Interpolation, free: usize, continuous: bool) -> Work {
    let mut w = interpolation.build_work();
    if continuous {
        let (nv, nf, k) = (vertices as u64, free as u64, keys as u64);
        w += Work::new(0, 8 * nv, 8 * nv) + Work::new(2 + 10 * k, 24 * k, 0).times(nf) + Work::new(0, 24 * nv, 24 * nv);
    }
    w
}

/// [`FrameSkeleton::phi_static`]'s marker of a vertex on a clamped face (every real value is
/// positive).
const PHI_CLAMPED: f64 = -1.0;

/// The contact-free part of the continuous blend's denominator per vertex (1/m^2):
/// `d_C^-2 + sum_k d_k^-2` summed in key order ([`PHI_CLAMPED`] on a clamped face, infinite at
/// an anchor, `tol` the coincidence distance, m).
fn phi_static(vertices: &[Point3<f64>], keys: &[Point3<f64>], clamp_distance: &[f64], tol: f64) -> Vec<f64> {
    vertices
        .iter()
        .zip(clamp_distance)
        .map(|(p, &dc)| {
            tally!(0, 8, 8);
            if dc <= tol {
                return PHI_CLAMPED;
            }
            tally!(2, 0, 0);
            let mut sum = 1.0 / (dc * dc);
            for k in keys {
                let d2 = (p - k).norm_squared();
                tally!(8, 24, 0);
                if d2 <= tol * tol {
                    return f64::INFINITY;
                }
                tally!(2, 0, 0);
                sum += 1.0 / d2;
            }
            sum
        })
        .collect()
}

/// `phi[v]` for the contact at `a` from the positions `soa` (x, y, z arrays, m) and the static
/// sums `stat` ([`phi_static`]): 0 on a clamped face, 1 within `sqrt(tol2)` of `A`, else
/// `d_A^-2 / (d_A^-2 + stat[v])` (0 at an anchor, where `stat` is infinite). Branch-free, so
/// that it vectorises (AVX where the CPU has it).
fn set_phi_kernel(a: &Point3<f64>, tol2: f64, soa: &[Vec<f64>; 3], stat: &[f64], phi: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked above).
            unsafe { phi_avx(a, tol2, soa, stat, phi) };
            return;
        }
    }
    phi_portable(a, tol2, soa, stat, phi);
}

#[inline(always)]
fn phi_portable(a: &Point3<f64>, tol2: f64, soa: &[Vec<f64>; 3], stat: &[f64], phi: &mut [f64]) {
    let n = phi.len();
    let (xs, ys, zs, stat) = (&soa[0][..n], &soa[1][..n], &soa[2][..n], &stat[..n]);
    for v in 0..n {
        let (dx, dy, dz) = (xs[v] - a.x, ys[v] - a.y, zs[v] - a.z);
        // The order of nalgebra's `norm_squared`: (dx^2 + dy^2) + dz^2.
        let da2 = dx * dx + dy * dy + dz * dz;
        let inv = 1.0 / da2;
        let q = inv / (inv + stat[v]);
        let q = if da2 <= tol2 { 1.0 } else { q };
        phi[v] = if stat[v] < 0.0 { 0.0 } else { q };
        tally!(11, 32, 8);
    }
}

/// [`phi_portable`] compiled for AVX.
///
/// # Safety
/// The CPU must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn phi_avx(a: &Point3<f64>, tol2: f64, soa: &[Vec<f64>; 3], stat: &[f64], phi: &mut [f64]) {
    phi_portable(a, tol2, soa, stat, phi)
}

/// `out[v] = s * unit[v] + sd * depth[v]` (m) for the vertices `v` of the runs `active`
/// (`unit` in m/N and `depth` dimensionless, three `f32` per vertex; `s` in N, `sd` in m): one
/// streaming pass, with AVX where the CPU has it.
fn scale_fields(s: f64, unit: &[f32], sd: f64, depth: &[f32], active: &[(u32, u32)], out: &mut [Vector3<f64>]) {
    assert!(unit.len() >= 3 * out.len() && depth.len() >= 3 * out.len());
    assert_eq!(std::mem::size_of::<Vector3<f64>>(), 24);
    // SAFETY: `Vector3<f64>` is three contiguous `f64` (size asserted above; nalgebra's
    // static storage is a `repr(C)` array), so `out` is `3 * out.len()` `f64`.
    let flat = unsafe { std::slice::from_raw_parts_mut(out.as_mut_ptr() as *mut f64, 3 * out.len()) };
    for &(a, b) in active {
        let (a, b) = (3 * a as usize, 3 * b as usize);
        let (u, dd, o) = (&unit[a..b], &depth[a..b], &mut flat[a..b]);
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx") {
                // SAFETY: the CPU has AVX (checked above).
                unsafe { scale_avx(s, u, sd, dd, o) };
                continue;
            }
        }
        scale_portable(s, u, sd, dd, o);
    }
}

#[inline(always)]
fn scale_portable(s: f64, unit: &[f32], sd: f64, depth: &[f32], out: &mut [f64]) {
    for ((o, &u), &d) in out.iter_mut().zip(unit).zip(depth) {
        tally!(3, 8, 8);
        *o = s * f64::from(u) + sd * f64::from(d);
    }
}

/// [`scale_portable`] compiled for AVX (the compiler vectorises it with 256-bit registers).
///
/// # Safety
/// The CPU must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn scale_avx(s: f64, unit: &[f32], sd: f64, depth: &[f32], out: &mut [f64]) {
    scale_portable(s, unit, sd, depth, out)
}

/// The distance (m) from `p` to the nearest clamped face of `scene` (infinite without one).
fn clamped_face_distance(scene: &Scene, p: &Point3<f64>) -> f64 {
    scene
        .clamped_faces()
        .iter()
        .map(|f| {
            let (axis, upper) = f.axis();
            if upper { scene.solid.size[axis] - p[axis] } else { p[axis] }
        })
        .fold(f64::INFINITY, f64::min)
        .max(0.0)
}

/// The Duffing law fitted, without any reference, to Hertz's sphere law for the scene's own
/// material and probe, `F = (4/3) E/(1 - nu^2) sqrt(R) D^(3/2)` (Johnson, *Contact Mechanics*,
/// 1985, eq. 4.22; see [`DuffingCoefficients::Hertz`]): least squares at 16 depths evenly
/// spaced over `(0, d_max]`; where the cubic fit is not monotone (`w0^2 <= 0` or `b < 0`), the
/// linear law `b = 0` fitted the same way.
pub fn hertz_duffing(scene: &Scene) -> Result<Duffing, FrameError> {
    let m = &scene.material;
    let e_star = m.young / (1.0 - m.poisson * m.poisson);
    let r = scene.probe.radius;
    let d_max = scene
        .loads
        .iter()
        .filter_map(|l| match &l.kind {
            skelbench_scene::LoadKind::Indent { depths } => depths.iter().copied().reduce(f64::max),
            skelbench_scene::LoadKind::Force { .. } => None,
        })
        .reduce(f64::max)
        .unwrap_or(0.2 * r);
    let mass = scene.probe.mass;
    let samples: Vec<(f64, f64)> = (1..=16)
        .map(|k| {
            let d = d_max * k as f64 / 16.0;
            (d, 4.0 / 3.0 * e_star * r.sqrt() * d.powf(1.5))
        })
        .collect();
    if let Some(f) = Duffing::fit(mass, &samples) {
        if f.w0_squared > 0.0 && f.b >= 0.0 && f.w0_squared.is_finite() && f.b.is_finite() {
            return Ok(f);
        }
    }
    let (num, den) = samples.iter().fold((0.0, 0.0), |(n, d), &(x, f)| (n + x * f / mass, d + x * x));
    if !(den > 0.0 && num > 0.0 && num.is_finite()) {
        return Err(FrameError::NonPositiveStiffness { compliance: f64::NAN });
    }
    Ok(Duffing { mass, w0_squared: num / den, b: 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use skelbench_method::work::tally;
    use skelbench_scene::SceneFiles;

    fn load(name: &str) -> (Scene, RenderMesh) {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes/scenes").join(format!("{name}.toml"));
        let scene = Scene::from_path(&path).unwrap();
        let files = SceneFiles::new(&path, &scene.name);
        let mesh = RenderMesh::read_for(&scene, &files).unwrap();
        (scene, mesh)
    }

    /// Bound: the closed-form counted work of every update (a move, steady depth updates, a
    /// force along `-z`, an oblique force, the depth 0) equals the kernels' instrumented count
    /// exactly, on every preset; the build's closed form (an estimate: it counts every row as if
    /// no vertex sat on a key point) is within 1 % above the instrumented count and never below
    /// it. Prints the measured values.
    #[test]
    fn counted_work_matches_the_instrumented_kernels() {
        let (scene, mesh) = load("box");
        let s = scene.solid.size;
        let points = [Point2::new(0.5 * s.x, 0.5 * s.y), Point2::new(0.3 * s.x, 0.6 * s.y)];
        let loads = [
            ProbeLoad::Depth(2e-4),
            ProbeLoad::Depth(3e-4),
            ProbeLoad::Force(Vector3::new(0.0, 0.0, -0.7)),
            ProbeLoad::Force(Vector3::new(0.05, -0.02, -0.5)),
            ProbeLoad::Depth(0.0),
        ];
        for name in crate::factory::PRESETS {
            let _ = tally::take();
            let mut model = FrameSkeleton::from_render_mesh(&scene, &mesh, crate::factory::preset(name).unwrap()).unwrap();
            let measured = tally::take();
            let closed = model.build_work();
            println!("{name} build: closed {closed:?}, instrumented {measured:?}");
            for (c, m) in [(closed.flops, measured.flops), (closed.bytes_read, measured.bytes_read), (closed.bytes_written, measured.bytes_written)] {
                assert!(c >= m && (c - m) as f64 <= 0.01 * m as f64, "{name} build: closed {closed:?}, instrumented {measured:?}");
            }
            let mut steady = None;
            let mut moved = None;
            for &point in &points {
                for (i, &load) in loads.iter().enumerate() {
                    let _ = tally::take();
                    model.update(&ProbeState { point, load }).unwrap();
                    let measured = tally::take();
                    assert_eq!(model.work(), measured, "{name}, load {i} at {point:?}");
                    if i == 0 {
                        moved = Some(measured);
                    } else if i == 1 {
                        steady = Some(measured);
                    }
                }
            }
            let (moved, steady) = (moved.unwrap(), steady.unwrap());
            println!("{name}: move {moved:?}, steady depth update {steady:?}");
            assert!(moved.flops > steady.flops && steady.bytes() > 0, "{name}");
        }
    }

    /// Bound: the stored contact-free part of `phi` gives, bit for bit, the `phi` of the
    /// per-rebuild sum it replaced (kept here as the reference), on every vertex, at several
    /// contacts (on a vertex, on an anchor's vertex, off both).
    #[test]
    fn phi_from_the_stored_sums_is_bit_identical_to_the_full_sum() {
        let (scene, mesh) = load("two_square_holes");
        let mut model = FrameSkeleton::from_render_mesh(&scene, &mesh, Options::corrected()).unwrap();
        let tol = scene.length_tolerance();
        let top = model.top_vertices[7];
        let anchor_top = model.anchors.iter().map(|a| a.position).find(|p| (p.z - scene.solid.size.z).abs() <= tol);
        let mut contacts = vec![Point3::new(0.05, 0.03, scene.solid.size.z), model.vertices[top]];
        contacts.extend(anchor_top);
        for a in contacts {
            model.set_phi(&a);
            for (v, p) in model.vertices.iter().enumerate() {
                let dc = model.clamp_distance[v];
                let reference = if dc <= tol {
                    0.0
                } else if (p - a).norm_squared() <= tol * tol {
                    1.0
                } else {
                    let da2 = (p - a).norm_squared();
                    let mut sum = 1.0 / (dc * dc);
                    let mut at_anchor = false;
                    for k in &model.key_positions {
                        let d2 = (p - k).norm_squared();
                        if d2 <= tol * tol {
                            at_anchor = true;
                            break;
                        }
                        sum += 1.0 / d2;
                    }
                    if at_anchor { 0.0 } else { (1.0 / da2) / (1.0 / da2 + sum) }
                };
                assert_eq!(model.phi[v].to_bits(), f64::to_bits(reference), "vertex {v}, contact {a:?}");
            }
        }
    }
}
