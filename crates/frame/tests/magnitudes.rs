//! Hand check of the model's magnitudes on the simplest case: the `box` scene (100 x 60 x 60 mm,
//! E = 3 MPa, nu = 0.47, bar section the declared smallest wall h = 10 mm), `force_center`
//! (2 N down at the top-face centre A = (50, 30, 60) mm). Every anchor sees A through material,
//! so there are eight one-bar frames, each a cantilever from a box corner to A carrying
//! F/8 = 0.25 N. The expected values below are written from eqs. 2-4, 8 and METHOD.md's
//! readings, not from the crate.

mod common;

use nalgebra::{Point2, Vector3};
use skelbench_frame::{FrameSkeleton, Options, ProbeLoad, ProbeState};

const E: f64 = 3.0e6;
const NU: f64 = 0.47;
const H: f64 = 0.01;
const MU: f64 = 1.2;

fn derived() -> (f64, f64, f64) {
    let g = E / (2.0 * (1.0 + NU));
    (H * H, H.powi(4) / 12.0, g)
}

fn model(options: Options) -> FrameSkeleton {
    let (scene, mesh) = common::load("box");
    let mut m = FrameSkeleton::from_render_mesh(&scene, &mesh, options).expect("model");
    m.update(&ProbeState { point: Point2::new(0.05, 0.03), load: ProbeLoad::Force(Vector3::new(0.0, 0.0, -2.0)) })
        .expect("update");
    m
}

/// `corrected` (frames summed): the node displacement of A is, term by term,
///
/// - top-corner frame (L = sqrt(50^2 + 30^2) mm = 58.3 mm, horizontal, load across it):
///   bending P L^3 / (3 E I) = 6.609 mm, shear mu P L / (G A) = 0.171 mm, axial 0, torsion 0
///   (the load passes through the bar's axis), so 6.780 mm;
/// - bottom-corner frame (L = 83.7 mm, t_z = 60 / 83.7 = 0.717): (bending + shear) (1 - t_z^2)
///   + axial P L t_z^2 / (E A) = 9.49 + 0.12 + 0.04 = 9.637 mm;
/// - fixed ends (eqs. 4, 8): only the top corners move (bottom ones are on the clamped face);
///   sigma_x = P L (h/2) / I = 87.5 kPa, strain 0.0292 over 60 mm (down to the clamp) is
///   1.75 mm along the bar toward A and -nu times that along the load, i.e. 0.822 mm up;
/// - `SumOfFrames` adds the eight frames: 4 (6.780 + 9.637 - 0.822) = 62.38 mm down.
///
/// That is 1000 times the finite-element peak (0.062 mm): the model's own magnitude (a 10 mm
/// square rubber bar is a soft cantilever, 37 N/m at 58 mm), times the number of frames (the
/// sum of eight frames each under F/8 is F times the mean compliance, eight times one frame's
/// deflection). Bound: 1e-9 relative (the closed forms are exact).
#[test]
fn box_force_center_matches_the_hand_computed_frames() {
    let (a, i, g) = derived();
    let p = 0.25;
    let l_top = (0.05f64.powi(2) + 0.03f64.powi(2)).sqrt();
    let top = p * (l_top.powi(3) / (3.0 * E * i) + MU * l_top / (g * a));
    let l_bot = (0.05f64.powi(2) + 0.03f64.powi(2) + 0.06f64.powi(2)).sqrt();
    let tz2 = (0.06 / l_bot).powi(2);
    let bottom = p * ((l_bot.powi(3) / (3.0 * E * i) + MU * l_bot / (g * a)) * (1.0 - tz2) + l_bot / (E * a) * tz2);
    let strain = p * l_top * 0.5 * H / i / E;
    let lift = NU * strain * 0.06;
    let expected = 4.0 * (top + bottom - lift);
    let m = model(Options::corrected());
    let got = -m.node_displacements()[0].z;
    let rel = (got - expected).abs() / expected;
    println!("corrected, box force_center: A moves {got:.6e} m, hand {expected:.6e} m (top {top:.4e}, bottom {bottom:.4e}, fixed-end lift {lift:.4e}), rel {rel:.1e} (bound 1e-9)");
    assert!(rel < 1e-9);
    assert!((top - 6.780e-3).abs() < 1e-6 && (bottom - 9.637e-3).abs() < 1e-6 && (lift - 0.822e-3).abs() < 1e-6);
    // The top-corner fixed end moves 1.75 mm along the bar toward A.
    let corner = m.node_displacements()[5];
    let along = strain * 0.06;
    let d = Vector3::new(0.05, 0.03, 0.0) / l_top * along + Vector3::new(0.0, 0.0, lift);
    println!("top corner (0, 0, 60) mm moves {corner:?}, hand {d:?}");
    assert!((corner - d).norm() < 1e-9 * d.norm());
}

/// `stiffness` (one frame, bottom corners clamped): the top corners hang free, so only the four
/// bottom bars carry load, clamped at the corner and guided at A (no rotation, by symmetry):
/// stiffness along z per bar `E A / L t_z^2 + (1 - t_z^2) / (L^3 / (12 E I) + mu L / (G A))`
/// = 1844 + 24 N/m; A moves 2 N / (4 x 1868 N/m) = 0.268 mm, 4.3 times the finite-element
/// peak: the 10 mm bars have 1/15 of the block's 60 x 100 mm section. Bound: 1e-9 relative.
#[test]
fn box_force_center_stiffness_matches_four_guided_bars() {
    let (a, i, g) = derived();
    let l = (0.05f64.powi(2) + 0.03f64.powi(2) + 0.06f64.powi(2)).sqrt();
    let tz2 = (0.06 / l).powi(2);
    let k = E * a / l * tz2 + (1.0 - tz2) / (l.powi(3) / (12.0 * E * i) + MU * l / (g * a));
    let expected = 2.0 / (4.0 * k);
    let got = -model(Options::stiffness()).node_displacements()[0].z;
    let rel = (got - expected).abs() / expected;
    println!("stiffness, box force_center: A moves {got:.6e} m, hand {expected:.6e} m (k per bar {k:.1} N/m), rel {rel:.1e} (bound 1e-9)");
    assert!(rel < 1e-9);
}
