//! The half-space peer (`halfspace`): the probe on a linear-elastic half-space of the scene's
//! `E` and `nu`, in closed form (`skelbench-contact`). It knows nothing of the holes, the finite
//! block or the clamped bottom: the bar every structural model must beat.
//!
//! - `indent` (rigid sphere of the probe's radius `R` at depth `D`): the force is Hertz's
//!   `F = (4/3) E* sqrt(R) D^(3/2)` (`hertz`) or Sneddon's exact sphere's (`sneddon`), with
//!   `E* = E / (1 - nu^2)`; on the top face every vertex takes Hertz's normal and radial surface
//!   displacement at its distance `rho` from the contact point (inside the contact
//!   `w = D - rho^2 / (2R)`, the sphere's shape; outside Hertz's closed form, tending to
//!   Boussinesq's `F / (pi E* rho)`).
//! - `force` (the total force spread over the probe's footprint disc of radius `a`, as the
//!   reference spreads it): the top face takes the uniform disc's surface displacement
//!   (Boussinesq, Love; elliptic integrals), the depth is its centre deflection
//!   `2 F / (pi a E*)`.
//! - Every vertex off the top face (side faces, hole walls, the bottom) takes Boussinesq's
//!   point-load solution inside the half-space at its depth `z` below the top face and radial
//!   distance `r`, `rho = sqrt(r^2 + z^2)` (Johnson, *Contact Mechanics*, 1985, section 3.2;
//!   Timoshenko and Goodier, *Theory of Elasticity*, art. 138):
//!   `u_z = F / (4 pi G) [z^2 / rho^3 + 2 (1 - nu) / rho]` (into the body),
//!   `u_r = F / (4 pi G) [r z / rho^3 - (1 - 2 nu) r / (rho (rho + z))]`, with `rho` kept at
//!   least the contact radius.
//!
//! Precompute: nothing but the vertices' positions. An update evaluates the closed forms at
//! every render vertex (no allocation, no solve).

use nalgebra::{Point3, Vector3};
use skelbench_contact as contact;
use skelbench_method::work::TRANSCENDENTAL as T;
use skelbench_method::{Method, MethodError, MethodFactory, ProbeLoad, ProbeState, Response, Work};
use skelbench_scene::{RenderMesh, Scene};

/// Flops of the point-load field at a vertex off the top face: its depth (1), `rho` (`3 + T`),
/// `u_z` (`7 + T`, the cube counted as a power) and `u_r` (`10 + T`).
const INTERIOR_FLOPS: u64 = 21 + 3 * T;

/// Flops of the load law: the force and contact radius of a sphere, the disc's depth.
fn law_flops(sphere: bool, sneddon: bool) -> u64 {
    use crate::counted;
    match (sphere, sneddon) {
        (true, true) => counted::SNEDDON_FORCE + counted::HERTZ_CONTACT_RADIUS,
        (true, false) => counted::HERTZ_FORCE + counted::HERTZ_CONTACT_RADIUS,
        (false, _) => counted::DISC_CENTRE,
    }
}

/// The configurations: Hertz's force law (default) and Sneddon's exact sphere.
pub const HALFSPACE_CONFIGURATIONS: [&str; 2] = ["hertz", "sneddon"];

/// The factory of `halfspace`.
#[derive(Debug, Clone, Copy, Default)]
pub struct HalfSpaceFactory;

/// A built half-space model.
#[derive(Debug, Clone)]
pub struct HalfSpace {
    vertices: Vec<Point3<f64>>,
    on_top: Vec<bool>,
    top: f64,
    young: f64,
    poisson: f64,
    e_star: f64,
    radius: f64,
    sneddon: bool,
    size: Vector3<f64>,
    out: Vec<Vector3<f64>>,
    /// What the last update touched, for its counted work ([`HalfSpace::work`]).
    last: HalfSpaceCounts,
}

/// The sizes the last update touched.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct HalfSpaceCounts {
    /// The load was a depth (a sphere), else a force (the disc).
    pub sphere: bool,
    /// Top-face vertices (the surface field) and the others (the point-load field).
    pub top: u64,
    /// Vertices off the top face.
    pub interior: u64,
    /// Vertices at a positive horizontal distance from the contact point (a radial direction).
    pub radial: u64,
}

impl HalfSpace {
    /// The model of `scene` on the render mesh `mesh`; `sneddon` picks Sneddon's force law.
    pub fn new(scene: &Scene, mesh: &RenderMesh, sneddon: bool) -> HalfSpace {
        let (e, nu) = (scene.material.young, scene.material.poisson);
        let top = scene.solid.size.z;
        let tol = scene.length_tolerance();
        HalfSpace {
            on_top: mesh.vertices.iter().map(|p| (p.z - top).abs() <= tol).collect(),
            vertices: mesh.vertices.clone(),
            top,
            young: e,
            poisson: nu,
            e_star: contact::contact_modulus(e, nu),
            radius: scene.probe.radius,
            sneddon,
            size: scene.solid.size,
            out: vec![Vector3::zeros(); mesh.vertices.len()],
            last: HalfSpaceCounts::default(),
        }
    }

    /// One update: the force on the probe (N, `+z` pressed down, or the applied force), the
    /// depth (m) and every render vertex's displacement (m).
    pub fn update(&mut self, probe: &ProbeState) -> Result<(Vector3<f64>, f64), String> {
        let p = probe.point;
        if !(p.x.is_finite() && p.y.is_finite() && p.x >= 0.0 && p.y >= 0.0 && p.x <= self.size.x && p.y <= self.size.y) {
            return Err(format!("contact point ({}, {}) m off the top face", p.x, p.y));
        }
        let (push, depth, reported, sphere) = match probe.load {
            ProbeLoad::Depth(d) if d.is_finite() && d >= 0.0 => {
                let f = if self.sneddon {
                    contact::sneddon_sphere_force(self.e_star, self.radius, d.min(0.999 * self.radius))
                } else {
                    contact::hertz_force(self.e_star, self.radius, d)
                };
                (f, d, Vector3::new(0.0, 0.0, f), true)
            }
            ProbeLoad::Force(f) if f.iter().all(|x| x.is_finite()) => {
                let push = (-f.z).max(0.0);
                (push, contact::disc_centre_deflection(self.e_star, self.radius, push), f, false)
            }
            _ => return Err("non-finite or negative load".into()),
        };
        // The load law, the shear modulus, the contact radius and the point load's scale.
        skelbench_method::tally!(law_flops(sphere, self.sneddon) + 3 + 2, 0, 0);
        let mut last = HalfSpaceCounts { sphere, ..HalfSpaceCounts::default() };
        let g = self.young / (2.0 * (1.0 + self.poisson));
        let nu = self.poisson;
        let a = if sphere { contact::hertz_contact_radius(self.radius, depth) } else { self.radius };
        let c = push / (4.0 * std::f64::consts::PI * g);
        for ((u, q), &top) in self.out.iter_mut().zip(&self.vertices).zip(&self.on_top) {
            let (dx, dy) = (q.x - p.x, q.y - p.y);
            let r = (dx * dx + dy * dy).sqrt();
            // The vertex (24 bytes) and its top flag (1) read, the horizontal distance.
            skelbench_method::tally!(2 + 3 + T, 24 + 1, 0);
            let (w, ur) = if top {
                last.top += 1;
                skelbench_method::tally!(if sphere { crate::counted::HERTZ_DEFLECTION + crate::counted::HERTZ_RADIAL } else { crate::counted::DISC_DEFLECTION + crate::counted::DISC_RADIAL }, 0, 0);
                if sphere {
                    (contact::hertz_deflection(self.radius, depth, r), contact::hertz_radial_displacement(nu, self.radius, depth, r))
                } else {
                    (contact::disc_deflection(self.e_star, self.radius, push, r), contact::disc_radial_displacement(self.e_star, nu, self.radius, push, r))
                }
            } else {
                last.interior += 1;
                skelbench_method::tally!(INTERIOR_FLOPS, 0, 0);
                let z = (self.top - q.z).max(0.0);
                let rho = (r * r + z * z).sqrt().max(a.max(1e-12));
                (c * (z * z / rho.powi(3) + 2.0 * (1.0 - nu) / rho), c * (r * z / rho.powi(3) - (1.0 - 2.0 * nu) * r / (rho * (rho + z))))
            };
            let (ex, ey) = if r > 0.0 {
                last.radial += 1;
                skelbench_method::tally!(2, 0, 0);
                (dx / r, dy / r)
            } else {
                (0.0, 0.0)
            };
            *u = Vector3::new(ur * ex, ur * ey, -w);
            skelbench_method::tally!(2, 0, 24);
        }
        self.last = last;
        Ok((reported, depth))
    }

    /// What the last update touched.
    pub fn counts(&self) -> HalfSpaceCounts {
        self.last
    }

    /// The counted work of the last update (`skelbench_method::work`), from
    /// [`HalfSpace::counts`]: the load law and its scalars (`SNEDDON_FORCE` or `HERTZ_FORCE`
    /// plus `HERTZ_CONTACT_RADIUS` for a depth, `DISC_CENTRE` for a force; the shear modulus and
    /// the point load's scale, 5 flops); per
    /// vertex its position and top flag read (25 bytes), the horizontal distance (`5 + T`
    /// flops), its displacement written (24 bytes, 2 flops); per top vertex the surface field
    /// (`HERTZ_DEFLECTION + HERTZ_RADIAL` or `DISC_DEFLECTION + DISC_RADIAL`), per other
    /// vertex the point-load field (`21 + 3 T` flops), per vertex off the contact point's axis
    /// the radial direction (2 flops). A vertex costs about 140 flops on the top face under a
    /// sphere, 51 off it.
    pub fn work(&self) -> Work {
        use crate::counted;
        let c = self.last;
        let law = law_flops(c.sphere, self.sneddon) + 5;
        let surface = if c.sphere { counted::HERTZ_DEFLECTION + counted::HERTZ_RADIAL } else { counted::DISC_DEFLECTION + counted::DISC_RADIAL };
        let nv = c.top + c.interior;
        Work::new(law + nv * (5 + T + 2) + c.top * surface + c.interior * INTERIOR_FLOPS + 2 * c.radial, 25 * nv, 24 * nv)
    }

    /// The displacements of the last update (m).
    pub fn displacements(&self) -> &[Vector3<f64>] {
        &self.out
    }
}

struct HalfSpaceMethod {
    model: HalfSpace,
    name: String,
}

impl Method for HalfSpaceMethod {
    fn update(&mut self, probe: &ProbeState) -> Result<Response<'_>, MethodError> {
        let (force, depth) = self.model.update(probe).map_err(|cause| MethodError::BadProbe { method: self.name.clone(), cause })?;
        Ok(Response { force, depth, displacements: &self.model.out })
    }

    fn memory_bytes(&self) -> usize {
        self.model.vertices.len() * (24 + 24 + 1)
    }

    fn work(&self) -> Option<Work> {
        Some(self.model.work())
    }

    /// The build copies the vertices and flags the top face's: per vertex 24 bytes read, 25
    /// written, a subtraction (the distance from the top face), 1 flop.
    fn build_work(&self) -> Option<Work> {
        let nv = self.model.vertices.len() as u64;
        Some(Work::new(nv, 24 * nv, 25 * nv))
    }
}

impl MethodFactory for HalfSpaceFactory {
    fn name(&self) -> &str {
        "halfspace"
    }

    fn configurations(&self) -> Vec<String> {
        HALFSPACE_CONFIGURATIONS.iter().map(|s| s.to_string()).collect()
    }

    fn build(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        if !HALFSPACE_CONFIGURATIONS.contains(&config) {
            return Err(MethodError::UnknownConfiguration { method: "halfspace".into(), config: config.into(), offered: HALFSPACE_CONFIGURATIONS.join(", ") });
        }
        Ok(Box::new(HalfSpaceMethod { model: HalfSpace::new(scene, mesh, config == "sneddon"), name: format!("halfspace/{config}") }))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The default suite's `box` scene and its render mesh (`$SKELBENCH_MESHES` or `meshes/`).
    pub(crate) fn scene(name: &str) -> (Scene, RenderMesh) {
        let meshes = std::env::var_os("SKELBENCH_MESHES")
            .map(std::path::PathBuf::from)
            .unwrap_or_else(|| std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../meshes"));
        let path = meshes.join("scenes").join(format!("{name}.toml"));
        let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
        let files = skelbench_scene::SceneFiles::new(&path, &scene.name);
        let mesh = RenderMesh::read_for(&scene, &files).unwrap_or_else(|e| panic!("{e}"));
        (scene, mesh)
    }

    /// The closed-form counted work of an update equals the instrumented count over exactly
    /// that update, for both force laws, a depth and a force load, and a contact move.
    #[test]
    fn counted_work_matches_the_instrumented_count() {
        let (scene, mesh) = scene("box");
        let (x, y) = (0.5 * scene.solid.size.x, 0.5 * scene.solid.size.y);
        for config in HALFSPACE_CONFIGURATIONS {
            let mut m = HalfSpaceFactory.build(&scene, &mesh, config).unwrap();
            let probes = [
                ProbeState { point: nalgebra::Point2::new(x, y), load: ProbeLoad::Depth(5e-4) },
                ProbeState { point: nalgebra::Point2::new(x, y), load: ProbeLoad::Depth(1e-3) },
                ProbeState { point: nalgebra::Point2::new(x + 0.004, y - 0.003), load: ProbeLoad::Depth(1e-3) },
                ProbeState { point: nalgebra::Point2::new(x, y), load: ProbeLoad::Force(Vector3::new(0.0, 0.0, -0.5)) },
            ];
            for probe in &probes {
                let _ = skelbench_method::work::tally::take();
                m.update(probe).unwrap();
                let counted = skelbench_method::work::tally::take();
                let work = m.work().unwrap();
                println!("halfspace/{config} {:?}: work {work:?}, instrumented {counted:?} ({} vertices)", probe.load, mesh.vertices.len());
                assert_eq!(work, counted);
                assert!(work.flops > 50 * mesh.vertices.len() as u64);
            }
        }
    }

    /// Continuity of the interior point-load field with the top face's: a vertex just below the
    /// top face far from the contact gets nearly the surface's Boussinesq deflection. Bound: 1 %
    /// at 30 contact radii (the Hertz field's departure from a point load there is below 0.1 %).
    #[test]
    fn interior_field_meets_the_surface_field_far_from_the_contact() {
        let (e, nu, r, d) = (3e6f64, 0.47f64, 0.005f64, 1e-3f64);
        let e_star = contact::contact_modulus(e, nu);
        let f = contact::hertz_force(e_star, r, d);
        let g = e / (2.0 * (1.0 + nu));
        let rho = 30.0 * contact::hertz_contact_radius(r, d);
        let surface = contact::hertz_deflection(r, d, rho);
        let interior = f / (4.0 * std::f64::consts::PI * g) * (2.0 * (1.0 - nu) / rho);
        let rel = (interior - surface).abs() / surface;
        println!("at rho = 30 a: surface {surface:.6e} m, point load {interior:.6e} m, rel {rel:.1e} (bound 1e-2)");
        assert!(rel < 1e-2);
    }
}
