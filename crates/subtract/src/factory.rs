//! The subtraction peer as a method family of the suite (`subtract`).

use nalgebra::Point2;
use skelbench_method::{Coverage, Method, MethodError, MethodFactory, ProbeState, Response, Work};
use skelbench_scene::{RenderMesh, Scene, SceneFiles, VolumeMesh};

use crate::cache;
use crate::model::{ContactLaw, SubtractModel};
use crate::tables::{ContactGrid, Tables};

/// One configuration: the volume mesh of the quadratic correction, the grid spacing and the
/// near field's contact law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubtractConfiguration {
    /// Its name.
    pub name: &'static str,
    /// The volume mesh's size label (mm): quadratic tetrahedra on `volume/hXmm.json`.
    pub mesh_mm: &'static str,
    /// The grid spacing of the contact points (m, at most).
    pub grid: f64,
    /// Sneddon's exact sphere or Hertz's paraboloid under `indent`.
    pub law: ContactLaw,
    /// Isoparametric (curved) quadratic elements along the round holes' walls.
    pub curved: bool,
    /// The body's compliance averaged over the contact patch (`model::patch_points`).
    pub patch: bool,
}

impl SubtractConfiguration {
    /// The name of its tables (configurations that differ only in the update share them):
    /// `p2[c]-hXmm-gYmm`.
    pub fn tables_name(&self) -> String {
        format!("p2{}-h{}mm-g{}mm", if self.curved { "c" } else { "" }, self.mesh_mm, 1e3 * self.grid)
    }
}

const fn config(name: &'static str, mesh_mm: &'static str, grid: f64, law: ContactLaw) -> SubtractConfiguration {
    SubtractConfiguration { name, mesh_mm, grid, law, curved: false, patch: false }
}

const fn curved(c: SubtractConfiguration) -> SubtractConfiguration {
    SubtractConfiguration { curved: true, ..c }
}

const fn patch(c: SubtractConfiguration) -> SubtractConfiguration {
    SubtractConfiguration { patch: true, ..c }
}

/// The configurations, default first. `p2-hXmm-gYmm`: the correction on quadratic tetrahedra
/// of the `hXmm` volume mesh, isoparametric (curved) along the round holes' walls, tabulated on a
/// grid of contact points `Y` mm apart, Sneddon's sphere near the probe. The variants:
/// `-straight` keeps every element straight (the round holes faceted as the linear mesh has
/// them), `-hertz` takes Hertz's paraboloid for the sphere, `-patch` averages the body's
/// compliance over the contact patch (a remedy tried for large contacts, measured worse:
/// `crates/subtract/README.md`).
pub const SUBTRACT_CONFIGURATIONS: [SubtractConfiguration; 9] = [
    curved(config("p2-h7mm-g2.5mm", "7", 0.0025, ContactLaw::Sneddon)),
    curved(config("p2-h10mm-g5mm", "10", 0.005, ContactLaw::Sneddon)),
    curved(config("p2-h7mm-g5mm", "7", 0.005, ContactLaw::Sneddon)),
    curved(config("p2-h5mm-g2.5mm", "5", 0.0025, ContactLaw::Sneddon)),
    curved(config("p2-h10mm-g2.5mm", "10", 0.0025, ContactLaw::Sneddon)),
    config("p2-h7mm-g2.5mm-straight", "7", 0.0025, ContactLaw::Sneddon),
    config("p2-h5mm-g2.5mm-straight", "5", 0.0025, ContactLaw::Sneddon),
    curved(config("p2-h7mm-g2.5mm-hertz", "7", 0.0025, ContactLaw::Hertz)),
    patch(curved(config("p2-h5mm-g2.5mm-patch", "5", 0.0025, ContactLaw::Sneddon))),
];

/// The near field's radius (m): three probe radii, and at least four grid spacings (beyond
/// it the bilinear interpolation of Boussinesq's kernel errs by at most about 1.6 % of the
/// local field, `s^2 / (4 r^2)`).
pub fn near_radius(scene: &Scene, grid: &ContactGrid) -> f64 {
    (3.0 * scene.probe.radius).max(4.0 * grid.step[0].max(grid.step[1]))
}

/// The factory of `subtract`.
#[derive(Debug, Clone, Copy, Default)]
pub struct SubtractFactory;

/// A built model with its configuration's name.
#[derive(Debug)]
pub struct SubtractMethod {
    /// The model.
    pub model: SubtractModel,
    name: String,
}

impl Method for SubtractMethod {
    fn update(&mut self, probe: &ProbeState) -> Result<Response<'_>, MethodError> {
        let (force, depth) = self.model.update(probe).map_err(|cause| {
            if cause.contains("off the top face") || cause.contains("not a finite") || cause.contains("is not finite") {
                MethodError::BadProbe { method: self.name.clone(), cause }
            } else {
                MethodError::Failed { method: self.name.clone(), cause }
            }
        })?;
        Ok(Response { force, depth, displacements: self.model.displacements() })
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
}

fn unknown(config: &str) -> MethodError {
    MethodError::UnknownConfiguration {
        method: "subtract".into(),
        config: config.into(),
        offered: SUBTRACT_CONFIGURATIONS.iter().map(|c| c.name).collect::<Vec<_>>().join(", "),
    }
}

/// The load points of `scene`'s load cases.
pub fn load_points(scene: &Scene) -> Vec<Point2<f64>> {
    scene
        .loads
        .iter()
        .map(|l| l.point)
        .collect()
}

/// The grid points a build for the contact points `points` needs: the corners of every cell
/// within the probe radius `r` (m) of a point (the contact patch's cells, which the
/// patch-averaged compliance reads), sorted, without repeats.
pub fn covering(grid: &ContactGrid, points: &[Point2<f64>], r: f64) -> Vec<usize> {
    let mut samples = Vec::new();
    for p in points {
        let n = (r / grid.step[0].min(grid.step[1])).ceil() as i64 + 1;
        for i in -n..=n {
            for j in -n..=n {
                let q = Point2::new(p.x + i as f64 * grid.step[0], p.y + j as f64 * grid.step[1]);
                if (q - p).norm() <= r + grid.step[0].hypot(grid.step[1]) {
                    samples.push(q);
                }
            }
        }
        samples.push(*p);
    }
    grid.corners_of(&samples)
}

impl SubtractFactory {
    /// Builds the concrete model: the tables over the whole grid (`points = None`) or the
    /// cells of `points`, read from the cache when its key matches, else computed (and
    /// cached).
    pub fn build_subtract(&self, scene: &Scene, mesh: &RenderMesh, config: &str, points: Option<&[Point2<f64>]>) -> Result<SubtractMethod, MethodError> {
        let c = SUBTRACT_CONFIGURATIONS.iter().find(|c| c.name == config).ok_or_else(|| unknown(config))?;
        let name = format!("subtract/{config}");
        let files = SceneFiles::new(&scene.path, &scene.name);
        let volume = VolumeMesh::read_for(scene, &files, c.mesh_mm)
            .map_err(|e| skelbench_baselines::BaselineError::from(e).into_method_error(&name))?;
        let grid = ContactGrid::over_top_face(scene, c.grid);
        let subset = points.map(|p| covering(&grid, p, scene.probe.radius));
        let tables_name = c.tables_name();
        let key = cache::key(scene, &volume, mesh, &tables_name, &grid, subset.as_deref())
            .map_err(|cause| MethodError::Failed { method: name.clone(), cause })?;
        let file = cache::path(&files, &tables_name, subset.as_deref());
        let cached = if cache::enabled() {
            match cache::read(&file, &key, &grid, mesh.vertices.len()) {
                Ok(t) => Some(t),
                Err(cache::Refused::Missing) => None,
                Err(cache::Refused::Stale) => {
                    eprintln!("{name}: {} was made from other inputs; recomputing it", file.display());
                    None
                }
                Err(cache::Refused::Invalid(why)) => {
                    eprintln!("{name}: {} refused ({why}); recomputing it", file.display());
                    None
                }
            }
        } else {
            None
        };
        let tables = match cached {
            Some(t) => t,
            None => {
                let t = Tables::compute(scene, &volume, mesh, grid, subset.as_deref(), c.curved).map_err(|e| e.into_method_error(&name))?;
                if cache::enabled() {
                    if let Err(e) = cache::write(&file, &key, &t) {
                        eprintln!("{name}: the tables were not cached ({e})");
                    }
                }
                t
            }
        };
        let mut model = SubtractModel::new(scene, mesh, tables, near_radius(scene, &grid), c.law);
        model.patch_mean = c.patch;
        Ok(SubtractMethod { model, name })
    }
}

impl MethodFactory for SubtractFactory {
    fn name(&self) -> &str {
        "subtract"
    }

    fn configurations(&self) -> Vec<String> {
        SUBTRACT_CONFIGURATIONS.iter().map(|c| c.name.to_string()).collect()
    }

    /// The ladder: curved quadratic elements of 10, 7 and 5 mm, grids of 5 and 2.5 mm,
    /// Sneddon's sphere; `--method subtract` adds the variants and `p2-h10mm-g2.5mm`.
    fn suite_configurations(&self) -> Vec<String> {
        ["p2-h7mm-g2.5mm", "p2-h10mm-g5mm", "p2-h7mm-g5mm", "p2-h5mm-g2.5mm"].map(String::from).to_vec()
    }

    fn build(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        Ok(Box::new(self.build_subtract(scene, mesh, config, None)?))
    }

    /// For the load points only, the grid cells around them.
    fn build_for(&self, scene: &Scene, mesh: &RenderMesh, config: &str, coverage: Coverage) -> Result<Box<dyn Method>, MethodError> {
        match coverage {
            Coverage::Everywhere => self.build(scene, mesh, config),
            Coverage::LoadPoints => Ok(Box::new(self.build_subtract(scene, mesh, config, Some(&load_points(scene)))?)),
        }
    }
}
