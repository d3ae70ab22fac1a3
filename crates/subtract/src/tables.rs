//! The precomputed tables of the subtraction peer: over a grid of contact points on the top
//! face, the block's point-load response at every render vertex and the correction's
//! compliance at the contact point.
//!
//! For grid point `x_k` (a unit normal load pressed in there) the table holds
//!
//! - `H_k(v) = u_B*(v; x_k) + u_c(v; x_k)` (m/N, `f32`, three per render vertex): Boussinesq's
//!   displacement with its distance kept at least [`kernel_floor`] (so that a vertex at a grid
//!   point gets a finite number; the update subtracts the same kernel where it uses the exact
//!   near field, so the floor cancels) plus the finite body's correction
//!   ([`crate::correction`]) interpolated at the vertex;
//! - `c_k = -u_c,z(x_k; x_k)` (m/N, downward positive): the compliance the finite body adds at
//!   the contact point.

use std::time::Instant;

use nalgebra::{Point2, Point3, Vector3};
use serde::Serialize;
use skelbench_baselines::BaselineError;
use skelbench_scene::{RenderMesh, Scene, VolumeMesh};

use crate::correction::{boussinesq_global_displacement, CorrectionSystem, QuadraticInterpolation};

/// The grid of contact points: `nx x ny` points from `origin` with spacings `(dx, dy)` (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactGrid {
    /// First point (m).
    pub origin: [f64; 2],
    /// Spacings (m).
    pub step: [f64; 2],
    /// Points along x and y.
    pub count: [usize; 2],
}

impl ContactGrid {
    /// The grid of spacing at most `spacing` (m) over the top face inset by the probe radius
    /// (the footprint disc on the face): `[R, Lx - R] x [R, Ly - R]`.
    pub fn over_top_face(scene: &Scene, spacing: f64) -> ContactGrid {
        let r = scene.probe.radius.min(0.25 * scene.solid.size.x).min(0.25 * scene.solid.size.y);
        let span = [scene.solid.size.x - 2.0 * r, scene.solid.size.y - 2.0 * r];
        let count = span.map(|s| ((s / spacing - 1e-9).ceil() as usize).max(1) + 1);
        ContactGrid { origin: [r, r], step: [span[0] / (count[0] - 1) as f64, span[1] / (count[1] - 1) as f64], count }
    }

    /// Points of the grid.
    pub fn len(&self) -> usize {
        self.count[0] * self.count[1]
    }

    /// Whether the grid has no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The point of index `k = i + nx j`.
    pub fn point(&self, k: usize) -> Point2<f64> {
        let (i, j) = (k % self.count[0], k / self.count[0]);
        Point2::new(self.origin[0] + i as f64 * self.step[0], self.origin[1] + j as f64 * self.step[1])
    }

    /// The cell holding `p` and the bilinear weights of its four corners
    /// (`[(i,j), (i+1,j), (i,j+1), (i+1,j+1)]`), or `None` outside the grid (beyond rounding).
    #[inline]
    pub fn cell(&self, p: Point2<f64>) -> Option<(usize, [usize; 4], [f64; 4])> {
        let fx = (p.x - self.origin[0]) / self.step[0];
        let fy = (p.y - self.origin[1]) / self.step[1];
        let (nx, ny) = (self.count[0] - 1, self.count[1] - 1);
        if !(fx >= -1e-9 && fy >= -1e-9 && fx <= nx as f64 + 1e-9 && fy <= ny as f64 + 1e-9) {
            return None;
        }
        let i = (fx.floor().max(0.0) as usize).min(nx - 1);
        let j = (fy.floor().max(0.0) as usize).min(ny - 1);
        let (tx, ty) = ((fx - i as f64).clamp(0.0, 1.0), (fy - j as f64).clamp(0.0, 1.0));
        let k = i + self.count[0] * j;
        let n = self.count[0];
        Some((i + nx * j, [k, k + 1, k + n, k + n + 1], [(1.0 - tx) * (1.0 - ty), tx * (1.0 - ty), (1.0 - tx) * ty, tx * ty]))
    }

    /// The grid points of the cells holding each of `points` (sorted, without repeats).
    pub fn corners_of(&self, points: &[Point2<f64>]) -> Vec<usize> {
        let mut out: Vec<usize> = points.iter().filter_map(|p| self.cell(*p)).flat_map(|(_, k, _)| k).collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// The distance floor (m) of the tabulated Boussinesq kernel: a quarter of the smaller grid
/// spacing.
pub fn kernel_floor(grid: &ContactGrid) -> f64 {
    0.25 * grid.step[0].min(grid.step[1])
}

/// Boussinesq's displacement per newton (global axes) at `p` of a load at `xc`, its distance
/// kept at least `floor`: the kernel the tables hold and the update subtracts.
#[inline]
pub fn floored_kernel(young: f64, poisson: f64, top: f64, floor: f64, xc: Point2<f64>, p: &Point3<f64>) -> Vector3<f64> {
    floored_kernel_counted(young, poisson, top, floor, xc, p).0
}

/// [`floored_kernel`] and whether the distance was raised to the floor (for the counted work:
/// a second point is computed then).
#[inline]
pub fn floored_kernel_counted(young: f64, poisson: f64, top: f64, floor: f64, xc: Point2<f64>, p: &Point3<f64>) -> (Vector3<f64>, bool) {
    let h = Vector3::new(p.x - xc.x, p.y - xc.y, (top - p.z).max(0.0));
    let rho = h.norm();
    if rho >= floor {
        return (boussinesq_global_displacement(young, poisson, top, xc, p), false);
    }
    let q = if rho > 0.0 { h * (floor / rho) } else { Vector3::new(0.0, 0.0, floor) };
    (boussinesq_global_displacement(young, poisson, top, xc, &Point3::new(xc.x + q.x, xc.y + q.y, top - q.z)), true)
}

/// The tables.
#[derive(Debug, Clone)]
pub struct Tables {
    /// The grid.
    pub grid: ContactGrid,
    /// For each grid point, its row in `response` / `compliance`, or `u32::MAX` when it was
    /// not computed (a build for the load points only).
    pub row: Vec<u32>,
    /// `H_k`, `3 nv` per computed grid point (m/N).
    pub response: Vec<f32>,
    /// `c_k` per computed grid point (m/N).
    pub compliance: Vec<f64>,
    /// Render vertices.
    pub vertices: usize,
    /// What the precompute cost and measured.
    pub stats: TableStats,
}

/// What computing the tables cost, and what the correction measured.
#[derive(Debug, Clone, Copy, Default, Serialize, serde::Deserialize)]
pub struct TableStats {
    /// The correction system.
    pub system: crate::correction::SystemStats,
    /// Grid points solved.
    pub solved: usize,
    /// Seconds of the solves (boundary data, substitution, interpolation).
    pub solve_seconds: f64,
    /// Seconds in all (mesh, assembly, factorisation, solves).
    pub seconds: f64,
    /// Largest distance of a render vertex from its interpolation point (m).
    pub max_location_distance: f64,
    /// Smallest and largest `c_k` (m/N).
    pub compliance_range: [f64; 2],
    /// Whether they were read from the cache.
    pub cached: bool,
}

impl Tables {
    /// Solves the correction at `points` (grid indices; all when `None`) and tabulates it; with
    /// `curved`, on isoparametric elements along the round holes' walls
    /// ([`CorrectionSystem::new`]).
    pub fn compute(
        scene: &Scene,
        volume: &VolumeMesh,
        render: &RenderMesh,
        grid: ContactGrid,
        points: Option<&[usize]>,
        curved: bool,
    ) -> Result<Tables, BaselineError> {
        let t0 = Instant::now();
        let system = CorrectionSystem::new(scene, volume, curved)?;
        let interp = QuadraticInterpolation::new(volume, &system.mesh, &render.vertices)?;
        let all: Vec<usize> = (0..grid.len()).collect();
        let wanted = points.unwrap_or(&all);
        let xs: Vec<Point2<f64>> = wanted.iter().map(|&k| grid.point(k)).collect();
        let top = scene.solid.size.z;
        let tops: Vec<Point3<f64>> = xs.iter().map(|p| Point3::new(p.x, p.y, top)).collect();
        let at_contact = QuadraticInterpolation::new(volume, &system.mesh, &tops)?;
        let nv = render.vertices.len();
        let (young, poisson) = (scene.material.young, scene.material.poisson);
        let floor = kernel_floor(&grid);
        let mut row = vec![u32::MAX; grid.len()];
        for (r, &k) in wanted.iter().enumerate() {
            row[k] = r as u32;
        }
        let response = std::sync::Mutex::new(vec![0f32; wanted.len() * 3 * nv]);
        let compliance = std::sync::Mutex::new(vec![0f64; wanted.len()]);
        let t1 = Instant::now();
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(8);
        system.solve_points(&xs, 16, threads, |r, nodal| {
            let xc = xs[r];
            let mut h = vec![0f32; 3 * nv];
            for v in 0..nv {
                let u = floored_kernel(young, poisson, top, floor, xc, &render.vertices[v]) + interp.value(v, nodal);
                h[3 * v] = u.x as f32;
                h[3 * v + 1] = u.y as f32;
                h[3 * v + 2] = u.z as f32;
            }
            let c = -at_contact.value(r, nodal).z;
            response.lock().unwrap()[r * 3 * nv..(r + 1) * 3 * nv].copy_from_slice(&h);
            compliance.lock().unwrap()[r] = c;
        });
        let solve_seconds = t1.elapsed().as_secs_f64();
        let compliance = compliance.into_inner().unwrap();
        let range = compliance.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], &c| [lo.min(c), hi.max(c)]);
        let stats = TableStats {
            system: system.stats,
            solved: wanted.len(),
            solve_seconds,
            seconds: t0.elapsed().as_secs_f64(),
            max_location_distance: interp.max_distance,
            compliance_range: range,
            cached: false,
        };
        Ok(Tables { grid, row, response: response.into_inner().unwrap(), compliance, vertices: nv, stats })
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.response.len() * 4 + self.compliance.len() * 8 + self.row.len() * 4
    }

    /// The row of grid point `k`, if computed.
    #[inline]
    pub fn row_of(&self, k: usize) -> Option<usize> {
        let r = self.row[k];
        (r != u32::MAX).then_some(r as usize)
    }
}
