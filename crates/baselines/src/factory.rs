//! The baselines as methods of the suite: [`GreenFactory`] (`green`) and [`MassSpringFactory`]
//! (`mass-spring`), each offering named configurations (mesh resolution, iteration budget) so
//! that each draws a curve of error against cost.

use std::hash::{Hash, Hasher};
use std::sync::Mutex;

use skelbench_method::{Method, MethodError, MethodFactory, ProbeState, Response, Work};
use skelbench_scene::{RenderMesh, Scene, SceneFiles};

use crate::green::{GreenFunctions, Shareable};
use crate::mass_spring::{MassSpring, MassSpringOptions};
use crate::time_stepped::{TimeStepOptions, TimeSteppedSpring};
use skelbench_scene::VolumeMesh;

/// The configurations of [`GreenFactory`], default first: `p1-hXmm` is linear tetrahedra on the
/// reference pipeline's `hXmm.json` volume mesh.
pub const GREEN_CONFIGURATIONS: [&str; 7] = ["p1-h5mm", "p1-h10mm", "p1-h7mm", "p1-h3.5mm", "p1-h5mm-hertz", "p1-h7mm-hertz", "p1-h10mm-hertz"];

/// How a [`MassSpringFactory`] configuration brings the network to its answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MassSpringSolver {
    /// A static solve per update by conjugate gradients with an iteration budget
    /// ([`crate::mass_spring`]).
    Static(MassSpringOptions),
    /// One implicit-Euler time step per update ([`crate::time_stepped`]).
    TimeStepped(TimeStepOptions),
}

/// A configuration of [`MassSpringFactory`]: a mesh and a solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassSpringConfiguration {
    /// Its name.
    pub name: &'static str,
    /// The volume mesh size label (mm).
    pub mesh_mm: &'static str,
    /// The solver.
    pub solver: MassSpringSolver,
}

const fn cg(name: &'static str, mesh_mm: &'static str, iterations: usize) -> MassSpringConfiguration {
    MassSpringConfiguration { name, mesh_mm, solver: MassSpringSolver::Static(MassSpringOptions::budget(iterations)) }
}

const fn ie(name: &'static str, mesh_mm: &'static str) -> MassSpringConfiguration {
    MassSpringConfiguration { name, mesh_mm, solver: MassSpringSolver::TimeStepped(TimeStepOptions::HAPTIC) }
}

/// The configurations of [`MassSpringFactory`], default first: `hXmm-ie` steps the network in
/// time, one implicit-Euler step per 1 kHz tick (the way interactive simulations run it);
/// `hXmm-cgN` solves it to static equilibrium every update with at most `N` CG iterations.
pub const MASS_SPRING_CONFIGURATIONS: [MassSpringConfiguration; 8] = [
    ie("h7mm-ie", "7"),
    ie("h10mm-ie", "10"),
    ie("h5mm-ie", "5"),
    cg("h7mm-cg200", "7", 200),
    cg("h10mm-cg50", "10", 50),
    cg("h10mm-cg400", "10", 400),
    cg("h7mm-cg1000", "7", 1000),
    cg("h5mm-cg1000", "5", 1000),
];

fn files_of(scene: &Scene) -> SceneFiles {
    SceneFiles::new(&scene.path, &scene.name)
}

fn unknown(method: &str, config: &str, offered: Vec<&str>) -> MethodError {
    MethodError::UnknownConfiguration { method: method.into(), config: config.into(), offered: offered.join(", ") }
}

/// Precomputed linear-FEM Green's functions with a capacitance contact solve.
#[derive(Debug, Clone, Copy, Default)]
pub struct GreenFactory;

/// A built [`GreenFunctions`] with its configuration's name.
#[derive(Debug)]
pub struct GreenMethod {
    /// The model.
    pub model: GreenFunctions,
    name: String,
    /// The local/global split (`-hertz` configurations).
    split: bool,
}

impl Method for GreenMethod {
    fn update(&mut self, probe: &ProbeState) -> Result<Response<'_>, MethodError> {
        let name = &self.name;
        let result = if self.split { self.model.update_local_global(probe) } else { self.model.update(probe) };
        let (force, depth, displacements) = result.map_err(|e| e.into_method_error(name))?;
        Ok(Response { force, depth, displacements })
    }

    fn memory_bytes(&self) -> usize {
        self.model.memory_bytes()
    }

    fn work(&self) -> Option<Work> {
        Some(self.model.work())
    }

    fn build_work(&self) -> Option<Work> {
        Some(self.model.build_work())
    }

    fn shares_precompute(&self) -> bool {
        self.model.is_shared()
    }
}

/// The Green's functions of the models built and still held, by what they were computed from
/// ([`share_key`]) and the thread that built them: a configuration and its local/global split
/// (`p1-h5mm`, `p1-h5mm-hertz`) solve the same columns, so the second built on that thread
/// shares the first's while it is held. Only on the same thread: the suite builds a precompute
/// group there one after the other and charges the second with the first's measured cost
/// ([`MethodFactory::precompute_group`]), which a build on another thread could not know.
static SHARED: Mutex<Vec<(u64, std::thread::ThreadId, Shareable)>> = Mutex::new(Vec::new());

/// What a model's Green's functions depend on, hashed: the scene as validated (its file, its
/// material, clamps, probe and every parameter a sweep may change), the volume mesh's
/// resolution, file and size, and the render vertices' coordinates.
fn share_key(scene: &Scene, mesh: &RenderMesh, volume: &VolumeMesh, mm: &str) -> Option<u64> {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    serde_json::to_string(scene).ok()?.hash(&mut h);
    mm.hash(&mut h);
    volume.path.hash(&mut h);
    (volume.nodes.len(), volume.tetrahedra.len()).hash(&mut h);
    volume.nodes.iter().for_each(|p| p.iter().for_each(|x| x.to_bits().hash(&mut h)));
    mesh.vertices.len().hash(&mut h);
    mesh.vertices.iter().for_each(|p| p.iter().for_each(|x| x.to_bits().hash(&mut h)));
    Some(h.finish())
}

impl GreenFactory {
    /// Builds the concrete model (for callers that want its diagnostics), its Green's functions
    /// computed.
    pub fn build_green(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<GreenMethod, MethodError> {
        self.build_green_with(scene, mesh, config, false)
    }

    /// [`GreenFactory::build_green`] on the Green's functions of a model of the same scene and
    /// meshes still held (the other one of `p1-hXmm` and `p1-hXmm-hertz`), if there is one:
    /// what the suite builds ([`MethodFactory::build`]). `SKELBENCH_GREEN_SHARE=off` always
    /// computes them.
    pub fn build_green_shared(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<GreenMethod, MethodError> {
        let share = std::env::var("SKELBENCH_GREEN_SHARE").map_or(true, |v| v != "off");
        self.build_green_with(scene, mesh, config, share)
    }

    fn build_green_with(&self, scene: &Scene, mesh: &RenderMesh, config: &str, share: bool) -> Result<GreenMethod, MethodError> {
        let split = config.ends_with("-hertz");
        let Some(mm) = config.trim_end_matches("-hertz").strip_prefix("p1-h").and_then(|s| s.strip_suffix("mm")).filter(|_| GREEN_CONFIGURATIONS.contains(&config))
        else {
            return Err(unknown("green", config, GREEN_CONFIGURATIONS.to_vec()));
        };
        let name = format!("green/{config}");
        let volume = VolumeMesh::read_for(scene, &files_of(scene), mm).map_err(|e| crate::BaselineError::from(e).into_method_error(&name))?;
        let key = share.then(|| share_key(scene, mesh, &volume, mm)).flatten();
        if let Some(key) = key {
            let me = std::thread::current().id();
            let found = SHARED.lock().unwrap_or_else(|e| e.into_inner()).iter().find(|(k, t, _)| *k == key && *t == me).and_then(|(_, _, s)| s.model());
            if let Some(model) = found {
                return Ok(GreenMethod { model, name, split });
            }
        }
        let mut model = GreenFunctions::new(scene, &volume, mesh).map_err(|e| e.into_method_error(&name))?;
        // Every column a top-face probe can need, solved here: no update solves.
        model.precompute_top_face();
        if let (Some(key), Some(shareable)) = (key, model.shareable()) {
            let mut shared = SHARED.lock().unwrap_or_else(|e| e.into_inner());
            let me = std::thread::current().id();
            shared.retain(|(k, t, s)| s.alive() && !(*k == key && *t == me));
            shared.push((key, me, shareable));
        }
        Ok(GreenMethod { model, name, split })
    }
}

impl MethodFactory for GreenFactory {
    fn name(&self) -> &str {
        "green"
    }

    fn configurations(&self) -> Vec<String> {
        GREEN_CONFIGURATIONS.iter().map(|s| s.to_string()).collect()
    }

    /// All but `p1-h3.5mm`, whose precompute solves about 1,600 columns of a 3.5 mm mesh
    /// (`--method green` runs it).
    fn suite_configurations(&self) -> Vec<String> {
        GREEN_CONFIGURATIONS.iter().filter(|c| **c != "p1-h3.5mm").map(|s| s.to_string()).collect()
    }

    /// `p1-hXmm` and `p1-hXmm-hertz` solve the same Green's functions (the split only reads
    /// them otherwise): group `p1-hXmm`.
    fn precompute_group(&self, config: &str) -> Option<String> {
        GREEN_CONFIGURATIONS.contains(&config).then(|| config.trim_end_matches("-hertz").to_string())
    }

    fn build(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        Ok(Box::new(self.build_green_shared(scene, mesh, config)?))
    }
}

/// A mass-spring network with spring constants identified from linear FEM (Lloyd, Székely and
/// Harders 2007), time-stepped one implicit-Euler step per haptic tick (`hXmm-ie`) or brought to
/// static equilibrium each update by conjugate gradients (`hXmm-cgN`).
#[derive(Debug, Clone, Copy, Default)]
pub struct MassSpringFactory;

/// The model of a built [`MassSpringMethod`].
#[derive(Debug)]
pub enum MassSpringModel {
    /// Static solve per update.
    Static(MassSpring),
    /// One time step per update.
    TimeStepped(TimeSteppedSpring),
}

/// A built mass-spring model with its configuration's name.
#[derive(Debug)]
pub struct MassSpringMethod {
    /// The model.
    pub model: MassSpringModel,
    name: String,
}

impl Method for MassSpringMethod {
    fn update(&mut self, probe: &ProbeState) -> Result<Response<'_>, MethodError> {
        let name = &self.name;
        let result = match &mut self.model {
            MassSpringModel::Static(m) => m.update(probe),
            MassSpringModel::TimeStepped(m) => m.update(probe),
        };
        let (force, depth, displacements) = result.map_err(|e| e.into_method_error(name))?;
        Ok(Response { force, depth, displacements })
    }

    fn memory_bytes(&self) -> usize {
        match &self.model {
            MassSpringModel::Static(m) => m.memory_bytes(),
            MassSpringModel::TimeStepped(m) => m.memory_bytes(),
        }
    }

    fn work(&self) -> Option<Work> {
        Some(match &self.model {
            MassSpringModel::Static(m) => m.work(),
            MassSpringModel::TimeStepped(m) => m.work(),
        })
    }

    fn build_work(&self) -> Option<Work> {
        Some(match &self.model {
            MassSpringModel::Static(m) => m.build_work(),
            MassSpringModel::TimeStepped(m) => m.build_work(),
        })
    }

    fn time_step(&self) -> Option<f64> {
        match &self.model {
            MassSpringModel::Static(_) => None,
            MassSpringModel::TimeStepped(m) => Some(m.options().step),
        }
    }

    /// The time-stepped model back at rest, exactly as built; the static one keeps no state.
    fn reset(&mut self) {
        if let MassSpringModel::TimeStepped(m) = &mut self.model {
            m.reset();
        }
    }
}

impl MassSpringFactory {
    /// Builds the concrete model (for callers that want its diagnostics).
    pub fn build_mass_spring(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<MassSpringMethod, MethodError> {
        let Some(c) = MASS_SPRING_CONFIGURATIONS.iter().find(|c| c.name == config) else {
            return Err(unknown("mass-spring", config, MASS_SPRING_CONFIGURATIONS.iter().map(|c| c.name).collect()));
        };
        let name = format!("mass-spring/{config}");
        let volume = VolumeMesh::read_for(scene, &files_of(scene), c.mesh_mm).map_err(|e| crate::BaselineError::from(e).into_method_error(&name))?;
        let model = match c.solver {
            MassSpringSolver::Static(o) => MassSpring::new(scene, &volume, mesh, o).map(MassSpringModel::Static),
            MassSpringSolver::TimeStepped(o) => TimeSteppedSpring::new(scene, &volume, mesh, o).map(MassSpringModel::TimeStepped),
        }
        .map_err(|e| e.into_method_error(&name))?;
        Ok(MassSpringMethod { model, name })
    }
}

impl MethodFactory for MassSpringFactory {
    fn name(&self) -> &str {
        "mass-spring"
    }

    fn configurations(&self) -> Vec<String> {
        MASS_SPRING_CONFIGURATIONS.iter().map(|c| c.name.to_string()).collect()
    }

    /// The three time-stepped configurations and `h10mm-cg400`, the static solve that
    /// converges within its budget (the CG variants show what a static solve on the update
    /// path costs; `--method mass-spring` runs them all).
    fn suite_configurations(&self) -> Vec<String> {
        ["h7mm-ie", "h10mm-ie", "h5mm-ie", "h10mm-cg400"].map(String::from).to_vec()
    }

    /// The prefixes of the suite's timed trajectory (6 rounds over 6,000 updates) a
    /// configuration is timed over, chosen so that each costs a few seconds: `h10mm-cg400` the
    /// first 600 updates (a static CG solve costs milliseconds), `h5mm-ie` 180 (its tick is the
    /// slowest), `h7mm-ie` 1,200; `h10mm-ie`, whose tick costs well under a millisecond, the
    /// whole trajectory. The other static configurations (outside the default suite) keep the
    /// first 1,000. Measured costs: `reports/default-suite/cost.csv` and
    /// `reports/baselines/README.md`.
    fn timed_prefix(&self, config: &str) -> Option<usize> {
        let c = MASS_SPRING_CONFIGURATIONS.iter().find(|c| c.name == config)?;
        match (c.solver, c.mesh_mm) {
            // Multiples of the suite's 6 rounds, at least 20 updates a round: the slower the
            // tick, the shorter the prefix (a 5 mm tick costs 2-39 ms, a 10 mm one 0.1-0.8 ms).
            (MassSpringSolver::Static(_), _) if c.name == "h10mm-cg400" => Some(300),
            (MassSpringSolver::Static(_), _) => Some(1000),
            (MassSpringSolver::TimeStepped(_), "5") => Some(120),
            (MassSpringSolver::TimeStepped(_), "7") => Some(600),
            (MassSpringSolver::TimeStepped(_), _) => Some(3000),
        }
    }

    fn build(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        Ok(Box::new(self.build_mass_spring(scene, mesh, config)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The timed prefixes of the mass-spring configurations (the suite times 6 rounds over
    /// 6,000 updates).
    #[test]
    fn mass_spring_timed_prefixes() {
        let f = MassSpringFactory;
        assert_eq!(f.timed_prefix("h10mm-cg400"), Some(300));
        assert_eq!(f.timed_prefix("h5mm-ie"), Some(120));
        assert_eq!(f.timed_prefix("h7mm-ie"), Some(600));
        assert_eq!(f.timed_prefix("h10mm-ie"), Some(3000));
        assert_eq!(f.timed_prefix("h7mm-cg200"), Some(1000));
        assert_eq!(f.timed_prefix("no-such-config"), None);
    }
}

#[cfg(test)]
mod work_tests {
    use super::*;
    use nalgebra::{Point2, Vector3};
    use skelbench_method::work::tally;
    use skelbench_method::ProbeLoad;

    /// The closed-form counted work of every update of the mass-spring models equals the
    /// instrumented count over exactly that update (the 10 mm networks of `box`: a static CG
    /// solve with a force and a depth, repeated and moved; implicit-Euler ticks pressing,
    /// holding and moving the sphere, and a force). The builds' accountings are estimates (each
    /// tetrahedron's stiffness and fit counted as `BUILD_PER_TET`, the factorisations from
    /// their column counts, faer's assembly of the triplets and the lumped masses not
    /// counted), bumped at the same places in the instrumented count: the two are equal.
    #[test]
    fn counted_work_matches_the_instrumented_count() {
        let (scene, mesh) = crate::halfspace::tests::scene("box");
        let (x, y) = (0.5 * scene.solid.size.x, 0.5 * scene.solid.size.y);
        let at = |dx: f64, dy: f64, load| ProbeState { point: Point2::new(x + dx, y + dy), load };
        let down = ProbeLoad::Force(Vector3::new(0.0, 0.0, -0.5));
        for config in ["h10mm-cg50", "h10mm-ie"] {
            let _ = tally::take();
            let mut m = MassSpringFactory.build(&scene, &mesh, config).unwrap();
            let built = tally::take();
            let estimate = m.build_work().unwrap();
            println!("mass-spring/{config} build: accounting {estimate:?}, instrumented {built:?}");
            assert_eq!(estimate, built);
            let probes = [
                at(0.0, 0.0, down),
                at(0.0, 0.0, down),
                at(0.0, 0.0, ProbeLoad::Depth(2e-3)),
                at(0.0, 0.0, ProbeLoad::Depth(2e-3)),
                at(0.002, -0.001, ProbeLoad::Depth(2.5e-3)),
                at(0.002, -0.001, down),
            ];
            let mut active = 0;
            for probe in &probes {
                let _ = tally::take();
                let (force, ..) = { let r = m.update(probe).unwrap(); (r.force, r.depth) };
                let counted = tally::take();
                let work = m.work().unwrap();
                println!("mass-spring/{config} {:?} at {:?}: force {:.3e} N, work {work:?}, instrumented {counted:?}", probe.load, probe.point, force.z);
                assert_eq!(work, counted);
                if matches!(probe.load, ProbeLoad::Depth(_)) && force.z > 0.0 {
                    active += 1;
                }
            }
            assert!(active > 0, "some indentation touched the network");
        }
    }
}
