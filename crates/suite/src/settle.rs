//! The static answer of a method at one load step ([`settle`]): one update for a static
//! method; for a time-stepped one, updates with the probe held still until it is at rest.

use nalgebra::Vector3;
use skelbench_method::{Method, ProbeLoad, ProbeState};
use skelbench_metrics as metrics;
use skelbench_scene::{Load, LoadKind};

use crate::guard::guarded_result;

/// The probe state of step `step` of `load`.
pub fn probe_of(load: &Load, step: usize) -> ProbeState {
    match &load.kind {
        LoadKind::Force { force } => ProbeState { point: load.point, load: ProbeLoad::Force(*force) },
        LoadKind::Indent { depths } => ProbeState { point: load.point, load: ProbeLoad::Depth(depths[step]) },
    }
}

/// A time-stepped method is at rest when one tick changes no render vertex by more than this
/// fraction of the largest displacement, and the force by no more than this fraction of its
/// magnitude (see [`settle`]).
pub const SETTLE_TOLERANCE: f64 = 1e-6;

/// Ticks a time-stepped method may take to come to rest at one load step (20 s of simulated
/// time at 1 kHz) before the step is recorded as a failure.
pub const SETTLE_MAX_TICKS: usize = 20_000;

/// One update with panics caught; the displacements copied out.
fn update_once(method: &mut dyn Method, probe: &ProbeState) -> Result<(Vector3<f64>, Vec<Vector3<f64>>), String> {
    guarded_result(|| method.update(probe).map(|r| (r.force, r.displacements.to_vec())), |e| e.to_string())
}

/// The static answer of `method` at `probe`: for a static method one update; for a time-stepped
/// one ([`Method::time_step`] is `Some`), updates with the probe held still until it is at rest,
/// i.e. until one tick changes no render vertex by more than [`SETTLE_TOLERANCE`] times the
/// largest displacement and the force by no more than that fraction of its magnitude, at most
/// [`SETTLE_MAX_TICKS`] ticks. Returns the force (N), the displacements (m) and, for a
/// time-stepped method, the ticks taken (the last tick included).
pub fn settle(method: &mut dyn Method, probe: &ProbeState) -> Result<(Vector3<f64>, Vec<Vector3<f64>>, Option<usize>), String> {
    let (mut force, mut u) = update_once(method, probe)?;
    if method.time_step().is_none() {
        return Ok((force, u, None));
    }
    let mut last_change = f64::INFINITY;
    for tick in 2..=SETTLE_MAX_TICKS {
        let (f, v) = update_once(method, probe)?;
        if !metrics::all_finite(&v) || !f.iter().all(|x| x.is_finite()) {
            return Err(format!("non-finite output after {tick} ticks with the probe held"));
        }
        let du = u.iter().zip(&v).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
        let peak = metrics::peak(&v);
        let df = (f - force).norm();
        (force, u) = (f, v);
        last_change = if peak > 0.0 { du / peak } else if du == 0.0 { 0.0 } else { f64::INFINITY };
        if last_change <= SETTLE_TOLERANCE && df <= SETTLE_TOLERANCE * force.norm() {
            return Ok((force, u, Some(tick)));
        }
    }
    Err(format!(
        "not at rest after {SETTLE_MAX_TICKS} ticks with the probe held (last tick changed the field by {last_change:.2e} of its peak)"
    ))
}

/// The static answer of `method` at `probe` ([`settle`]) without the tick count.
pub fn evaluate(method: &mut dyn Method, probe: &ProbeState) -> Result<(Vector3<f64>, Vec<Vector3<f64>>), String> {
    settle(method, probe).map(|(f, u, _)| (f, u))
}

#[cfg(test)]
mod tests {
    use super::*;
    use skelbench_method::{MethodError, Response};

    /// A first-order system relaxing to `target` by the factor `rate` per tick (or a static
    /// method answering `target` at once when `step` is `None`); `oscillate` flips the sign of
    /// the remaining error every tick so that it never comes to rest.
    struct Relax {
        u: Vec<Vector3<f64>>,
        target: f64,
        rate: f64,
        step: Option<f64>,
        calls: usize,
    }

    impl Method for Relax {
        fn update(&mut self, _probe: &ProbeState) -> Result<Response<'_>, MethodError> {
            self.calls += 1;
            let (target, rate) = (self.target, self.rate);
            for u in &mut self.u {
                u.z = if self.step.is_some() { target + rate * (u.z - target) } else { target };
            }
            Ok(Response { force: Vector3::new(0.0, 0.0, -self.u[0].z), depth: 0.0, displacements: &self.u })
        }
        fn memory_bytes(&self) -> usize {
            0
        }
        fn time_step(&self) -> Option<f64> {
            self.step
        }
    }

    fn probe() -> ProbeState {
        ProbeState { point: nalgebra::Point2::new(0.0, 0.0), load: ProbeLoad::Depth(1e-3) }
    }

    #[test]
    fn a_static_method_is_updated_once() {
        let mut m = Relax { u: vec![Vector3::zeros(); 3], target: -1.0, rate: 0.5, step: None, calls: 0 };
        let (_, u, ticks) = settle(&mut m, &probe()).unwrap();
        assert_eq!((m.calls, ticks), (1, None));
        assert_eq!(u[0].z, -1.0);
    }

    #[test]
    fn a_time_stepped_method_is_held_until_a_tick_changes_it_by_the_tolerance() {
        // Error after k ticks: r^k; the change of tick k is (1 - r) r^(k-1) of the target.
        let rate: f64 = 0.5;
        let mut m = Relax { u: vec![Vector3::zeros(); 3], target: -1.0, rate, step: Some(1e-3), calls: 0 };
        let (_, u, ticks) = settle(&mut m, &probe()).unwrap();
        let ticks = ticks.unwrap();
        // The first k with (1 - r) r^(k-1) / |u_k| <= tol.
        let expected = (1..).find(|&k: &i32| (1.0 - rate) * rate.powi(k - 1) / (1.0 - rate.powi(k)) <= SETTLE_TOLERANCE).unwrap();
        println!("rate {rate}: at rest after {ticks} ticks (expected {expected}), remaining error {:.1e}", (u[0].z + 1.0).abs());
        assert_eq!(ticks as i32, expected);
        assert_eq!(m.calls, ticks);
        assert!((u[0].z + 1.0).abs() <= 2.0 * SETTLE_TOLERANCE);
    }

    #[test]
    fn a_method_that_never_comes_to_rest_is_a_failure() {
        let mut m = Relax { u: vec![Vector3::new(0.0, 0.0, 1.0); 3], target: 0.5, rate: -1.0, step: Some(1e-3), calls: 0 };
        let err = settle(&mut m, &probe()).unwrap_err();
        println!("{err}");
        assert!(err.contains("not at rest after 20000 ticks"), "{err}");
        assert_eq!(m.calls, SETTLE_MAX_TICKS);
    }
}
