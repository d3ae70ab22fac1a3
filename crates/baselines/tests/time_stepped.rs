//! The time-stepped mass-spring network: it comes to rest at the network's static equilibrium
//! (checked against the equilibrium equations, the static CG variant and an independent static
//! contact solve), it never lets the sphere penetrate once at rest, and the implicit step never
//! adds energy.

mod common;

use common::{max_diff, peak, scene, volume};
use nalgebra::{Point2, Vector3};
use nalgebra::DMatrix;
use skelbench_baselines::capacitance::{self, ContactSolution};
use skelbench_baselines::mass_spring::{MassSpring, MassSpringOptions};
use skelbench_baselines::sparse::Cholesky;
use skelbench_baselines::time_stepped::{TimeStepOptions, TimeSteppedSpring};
use skelbench_method::{ProbeLoad, ProbeState};

const POINT: Point2<f64> = Point2::new(0.05, 0.03);

/// Ticks with the probe held until one tick changes the field by at most `tol` of its peak.
fn hold(m: &mut TimeSteppedSpring, probe: &ProbeState, tol: f64, max: usize) -> (Vector3<f64>, Vec<Vector3<f64>>, usize) {
    let (_, mut u) = m.update(probe).map(|(f, _, u)| (f, u.to_vec())).unwrap();
    let mut f;
    for tick in 2..=max {
        let (g, v) = m.update(probe).map(|(g, _, v)| (g, v.to_vec())).unwrap();
        let change = max_diff(&u, &v) / peak(&v);
        (f, u) = (g, v);
        if change <= tol {
            return (f, u, tick);
        }
    }
    panic!("not at rest after {max} ticks");
}

#[test]
fn at_rest_under_a_force_it_is_the_static_equilibrium() {
    let (s, files, mesh) = scene("box");
    let vol = volume(&s, &files, "10");
    let mut m = TimeSteppedSpring::new(&s, &vol, &mesh, TimeStepOptions::HAPTIC).unwrap();
    let sm = m.summary();
    println!(
        "box h10mm: {} dofs, mass {:.4} kg, omega_1 {:.1} rad/s ({:.1} Hz), alpha {:.1} 1/s, {} contact columns",
        m.dofs().count,
        sm.mass,
        sm.omega_1,
        sm.omega_1 / std::f64::consts::TAU,
        sm.alpha,
        sm.contact_columns
    );
    // The block's mass: 0.1 x 0.06 x 0.06 m at the scene's density; the free nodes hold a little
    // less (the clamped face's nodes are not counted).
    let total = s.material.density * s.solid.size.x * s.solid.size.y * s.solid.size.z;
    assert!(sm.mass > 0.8 * total && sm.mass < total, "free mass {} kg of {total} kg", sm.mass);
    let probe = ProbeState { point: POINT, load: ProbeLoad::Force(Vector3::new(0.0, 0.0, -2.0)) };
    let (_, u, ticks) = hold(&mut m, &probe, 1e-9, 20_000);
    // Equilibrium, checked on the dofs: K u = f_ext, with f_ext from the static variant's load.
    let mut st = MassSpring::new(&s, &vol, &mesh, MassSpringOptions { budget: 20_000, tolerance: 1e-12 }).unwrap();
    let (_, _, us) = st.update(&probe).unwrap();
    let us = us.to_vec();
    let mut ku = vec![0.0; m.displacement().len()];
    m.stiffness().mul(m.displacement(), &mut ku);
    let f = st.load();
    let res = ku.iter().zip(f).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt() / f.iter().map(|b| b * b).sum::<f64>().sqrt();
    let diff = max_diff(&u, &us) / peak(&us);
    println!("at rest after {ticks} ticks: ||K u - f|| / ||f|| = {res:.2e} (bound 1e-6); field vs the static CG solve {diff:.2e} of the peak (bound 1e-6)");
    assert!(res <= 1e-6, "{res}");
    assert!(diff <= 1e-6, "{diff}");
    let v = m.velocity().iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(v * 1e-3 <= 1e-9 * peak(&u), "velocity {v} m/s at rest");
}

/// At rest under the sphere the network is in static equilibrium with its contact: checked
/// against an independent static solve of the same contact rows with the stiffness alone
/// (`C = c^T K^-1 c` by sparse Cholesky of `K`, no mass, no damping, no time step), on the
/// coarse mesh whose nodes miss the contact patch at the smallest depth and on a finer one.
#[test]
fn at_rest_under_the_sphere_it_is_the_static_contact_solution() {
    let (s, files, mesh) = scene("box");
    for mm in ["10", "7"] {
        let vol = volume(&s, &files, mm);
        let mut m = TimeSteppedSpring::new(&s, &vol, &mesh, TimeStepOptions::HAPTIC).unwrap();
        let k = Cholesky::new(m.stiffness()).unwrap();
        let n = m.dofs().count;
        for d in [2.5e-4, 1e-3] {
            let probe = ProbeState { point: POINT, load: ProbeLoad::Depth(d) };
            let (f, _, ticks) = hold(&mut m, &probe, 1e-10, 20_000);
            let rows = m.contact_rows(POINT, d);
            // K^-1 c_j for every row, then the static complementarity problem.
            let mut cols = vec![0.0; n * rows.len()];
            for (j, (w, _)) in rows.iter().enumerate() {
                for &(z, wz) in w {
                    cols[j * n + z] += wz;
                }
            }
            k.solve_in_place(&mut cols);
            let mut c = DMatrix::from_fn(rows.len(), rows.len(), |i, j| rows[i].0.iter().map(|&(z, w)| w * cols[j * n + z]).sum::<f64>());
            for i in 0..rows.len() {
                c[(i, i)] *= 1.0 + 1e-9;
            }
            let p: Vec<f64> = rows.iter().map(|r| r.1).collect();
            let mut sol = ContactSolution::default();
            capacitance::solve(&mut c, &p, &mut sol).unwrap();
            let mut us = vec![0.0; n];
            for (&j, &g) in sol.active.iter().zip(&sol.force) {
                for i in 0..n {
                    us[i] -= g * cols[j * n + i];
                }
            }
            let u = m.displacement();
            let diff = u.iter().zip(&us).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / us.iter().map(|x| x.abs()).fold(0.0, f64::max);
            let ferr = (f.z - sol.total()).abs() / sol.total();
            // No row penetrates at rest.
            let worst = rows.iter().map(|(w, p)| w.iter().map(|&(z, wz)| wz * u[z]).sum::<f64>() + p).fold(f64::NEG_INFINITY, f64::max);
            println!(
                "h{mm}mm, d = {} mm: at rest after {ticks} ticks; {} rows, {} active; force {:.5} N vs static {:.5} N ({ferr:.1e}, bound 1e-6); dofs {diff:.1e} of the peak (bound 1e-6); worst penetration {:.1e} m",
                d * 1e3,
                rows.len(),
                sol.active.len(),
                f.z,
                sol.total(),
                worst.max(0.0)
            );
            assert!(sol.total() > 0.0, "the sphere must push the face at d = {d} m");
            assert!(ferr <= 1e-6, "{ferr}");
            assert!(diff <= 1e-6, "{diff}");
            assert!(worst <= 1e-6 * d, "penetration {worst} m");
        }
    }
}

#[test]
fn the_implicit_step_never_adds_energy() {
    // Released from a loaded state, the discrete energy 1/2 v^T M v + 1/2 u^T K u of backward
    // Euler with damping is non-increasing tick by tick, whatever the step.
    let (s, files, mesh) = scene("box");
    let vol = volume(&s, &files, "10");
    for options in [TimeStepOptions::HAPTIC, TimeStepOptions { step: 1e-2, damping_ratio: 0.0 }, TimeStepOptions { step: 1e-4, damping_ratio: 0.05 }] {
        let mut m = TimeSteppedSpring::new(&s, &vol, &mesh, options).unwrap();
        let load = ProbeState { point: POINT, load: ProbeLoad::Force(Vector3::new(0.0, 0.0, -2.0)) };
        let free = ProbeState { point: POINT, load: ProbeLoad::Force(Vector3::zeros()) };
        for _ in 0..20 {
            m.update(&load).unwrap();
        }
        let energy = |m: &TimeSteppedSpring| {
            let mut ku = vec![0.0; m.displacement().len()];
            m.stiffness().mul(m.displacement(), &mut ku);
            let kinetic: f64 = m.velocity().iter().zip(m.mass()).map(|(v, mm)| 0.5 * mm * v * v).sum();
            let elastic: f64 = 0.5 * m.displacement().iter().zip(&ku).map(|(u, k)| u * k).sum::<f64>();
            kinetic + elastic
        };
        let mut e = energy(&m);
        let e0 = e;
        for tick in 0..200 {
            m.update(&free).unwrap();
            let next = energy(&m);
            assert!(next <= e * (1.0 + 1e-12), "{options:?}: tick {tick}: energy {next} J after {e} J");
            e = next;
        }
        println!("{options:?}: energy {e0:.3e} J -> {e:.3e} J after 200 free ticks, never increasing");
        assert!(e < e0);
    }
}
