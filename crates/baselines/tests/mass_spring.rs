//! The mass-spring baseline: its statics solve, its stopping rule, and what the spring rule
//! gives at nu = 1/4 against nu = 0.47.

mod common;

use common::{peak, rms, scene, volume};
use nalgebra::{Point2, Vector3};
use skelbench_baselines::green::GreenFunctions;
use skelbench_baselines::mass_spring::{MassSpring, MassSpringOptions};
use skelbench_method::{ProbeLoad, ProbeState};

fn press() -> ProbeState {
    ProbeState { point: Point2::new(0.05, 0.03), load: ProbeLoad::Force(Vector3::new(0.0, 0.0, -2.0)) }
}

#[test]
fn converged_solution_satisfies_the_network_equilibrium() {
    let (s, files, mesh) = scene("box");
    let vol = volume(&s, &files, "10");
    let tolerance = 1e-10;
    let mut m = MassSpring::new(&s, &vol, &mesh, MassSpringOptions { budget: 20_000, tolerance }).unwrap();
    m.update(&press()).unwrap();
    let r = m.report();
    assert!(r.converged, "{r:?}");
    // Independent residual check.
    let mut kx = vec![0.0; m.solution().len()];
    m.stiffness().mul(m.solution(), &mut kx);
    let res = kx.iter().zip(m.load()).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    let f = m.load().iter().map(|b| b * b).sum::<f64>().sqrt();
    println!("CG: {} iterations, reported residual {:.2e}, recomputed {:.2e} (bound {tolerance:e})", r.iterations, r.relative_residual, res / f);
    assert!(res / f <= tolerance * 1.0001);
    // Force balance: the applied load is 2 N down.
    let total: f64 = m.load().iter().skip(2).step_by(3).sum();
    assert!((total + 2.0).abs() <= 1e-9, "z load sums to {total}");
}

#[test]
fn the_iteration_budget_is_kept_and_a_spent_budget_is_reported() {
    let (s, files, mesh) = scene("box");
    let vol = volume(&s, &files, "10");
    let mut m = MassSpring::new(&s, &vol, &mesh, MassSpringOptions::budget(5)).unwrap();
    m.update(&press()).unwrap();
    let r = m.report();
    println!("{r:?}");
    assert!(r.iterations <= 5 && !r.converged);
    // Warm start: the next update continues from the truncated iterate and gets closer.
    m.update(&press()).unwrap();
    let r2 = m.report();
    println!("{r2:?}");
    assert!(r2.relative_residual < r.relative_residual);
}

/// The spring rule reproduces linear FEM only approximately, and worse the farther nu is from
/// the spring network's own 1/4: on the same mesh, the network's displacement field is closer to
/// the linear FEM's at nu = 1/4 than at nu = 0.47, and so is its element fit.
#[test]
fn the_spring_rule_is_closer_to_linear_fem_at_nu_one_quarter() {
    let (s, files, mesh) = scene("one_square_hole");
    let vol = volume(&s, &files, "7");
    let mut results = Vec::new();
    for nu in [0.25, 0.47] {
        let mut sc = s.clone();
        sc.material.poisson = nu;
        let mut fem = GreenFunctions::new(&sc, &vol, &mesh).unwrap();
        let u_fem = fem.update(&press()).unwrap().2.to_vec();
        let mut m = MassSpring::new(&sc, &vol, &mesh, MassSpringOptions { budget: 20_000, tolerance: 1e-10 }).unwrap();
        let u_ms = m.update(&press()).unwrap().2.to_vec();
        assert!(m.report().converged);
        let d = rms(&u_ms, &u_fem) / peak(&u_fem);
        let fit = m.summary().relative_residual;
        println!("nu = {nu}: mass-spring vs linear FEM, RMS {:.2}% of peak; element fit residual {fit:.3}", 100.0 * d);
        results.push((d, fit));
    }
    assert!(results[0].0 < results[1].0, "{results:?}");
    assert!(results[0].1 < results[1].1, "{results:?}");
}

/// Once the probe lets go, the static solve has no load: it must return the rest state at once,
/// update after update. (It used to iterate from the warm start, shrinking the old solution by
/// the tolerance every update until it underflowed and CG reported a zero curvature: 83-87 % of
/// the suite's trajectory updates failed so.)
#[test]
fn an_unloaded_update_is_the_rest_state_every_time() {
    let (s, files, mesh) = scene("box");
    let vol = volume(&s, &files, "10");
    let mut m = MassSpring::new(&s, &vol, &mesh, MassSpringOptions::budget(400)).unwrap();
    m.update(&press()).unwrap();
    let free = ProbeState { point: Point2::new(0.05, 0.03), load: ProbeLoad::Force(Vector3::zeros()) };
    for k in 0..200 {
        let (_, _, u) = m.update(&free).unwrap_or_else(|e| panic!("unloaded update {k}: {e}"));
        assert!(u.iter().all(|v| *v == Vector3::zeros()), "update {k}: not at rest");
    }
    println!("200 unloaded updates after a load: each the rest state, {} CG iterations the last", m.report().iterations);
}
