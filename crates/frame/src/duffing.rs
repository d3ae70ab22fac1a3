//! `Duffing`: the contact force law of the paper's eq. 1.

/// Table 1 read literally: `w0 = 0.2`, so `w0^2 = 0.04` (1/s^2).
pub const TABLE1_W0_SQUARED: f64 = 0.04;
/// Table 1 read literally: `b = beta0^2 eps = 0.4` (1/(m^2 s^2)).
pub const TABLE1_B: f64 = 0.4;

/// The Duffing contact law, paper eq. 1:
///
/// `|F| = m |w0^2 D + 0.75 b D^3|`  (N),
///
/// with probe mass `m` (kg), penetration depth `D` (m), `w0^2` (1/s^2) and `b = beta0^2 eps`
/// (1/(m^2 s^2)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Duffing {
    /// Probe mass `m` (kg).
    pub mass: f64,
    /// `w0^2` (1/s^2).
    pub w0_squared: f64,
    /// `b` (1/(m^2 s^2)).
    pub b: f64,
}

impl Duffing {
    /// `|F|` (N) at depth `depth` (m), eq. 1.
    ///
    /// # Example
    /// ```
    /// use skelbench_frame::Duffing;
    /// let law = Duffing { mass: 1.0, w0_squared: 0.04, b: 0.4 };
    /// approx::assert_relative_eq!(law.force(0.5), 0.04 * 0.5 + 0.75 * 0.4 * 0.125);
    /// ```
    pub fn force(&self, depth: f64) -> f64 {
        self.mass * (self.w0_squared * depth + 0.75 * self.b * depth.powi(3)).abs()
    }

    /// The depth `D >= 0` (m) at which eq. 1 gives `force` (N), by safeguarded Newton
    /// iteration on the monotone cubic (`w0^2 > 0`, `b >= 0`); `None` where the law is not
    /// monotone or gives no such depth.
    pub fn depth(&self, force: f64) -> Option<f64> {
        let (a, c) = (self.mass * self.w0_squared, 0.75 * self.mass * self.b);
        if !(a > 0.0 && c >= 0.0 && force >= 0.0 && force.is_finite()) {
            return None;
        }
        let mut d = force / a;
        if c > 0.0 {
            d = d.min((force / c).cbrt());
        }
        for _ in 0..60 {
            let g = a * d + c * d * d * d - force;
            let step = g / (a + 3.0 * c * d * d);
            d = (d - step).max(0.0);
            if step.abs() <= 1e-15 * d.max(f64::MIN_POSITIVE) {
                break;
            }
        }
        Some(d)
    }

    /// The least-squares fit of `w0^2` and `b` to measured `(depth m, |force| N)` pairs: eq. 1
    /// is linear in both, `|F| / m = w0^2 D + 0.75 b D^3`, so the normal equations of the
    /// two-column design matrix `[D, 0.75 D^3]` give them exactly (METHOD.md, Table 1 note).
    /// `None` with fewer than two distinct non-zero depths.
    pub fn fit(mass: f64, samples: &[(f64, f64)]) -> Option<Duffing> {
        let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(d, f) in samples {
            let (x1, x2, y) = (d, 0.75 * d.powi(3), f / mass);
            s11 += x1 * x1;
            s12 += x1 * x2;
            s22 += x2 * x2;
            r1 += x1 * y;
            r2 += x2 * y;
        }
        let det = s11 * s22 - s12 * s12;
        if !(det.abs() > 1e-300) || samples.len() < 2 {
            return None;
        }
        Some(Duffing { mass, w0_squared: (r1 * s22 - r2 * s12) / det, b: (s11 * r2 - s12 * r1) / det })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_inverts_force_and_fit_recovers_coefficients() {
        let law = Duffing { mass: 1.0, w0_squared: 2000.0, b: 3.0e9 };
        for d in [1e-5, 2.5e-4, 1e-3, 4e-3] {
            let back = law.depth(law.force(d)).unwrap();
            assert!((back - d).abs() <= 1e-12 * d, "{d} -> {back}");
        }
        let samples: Vec<(f64, f64)> = [2.5e-4, 5e-4, 1e-3].iter().map(|&d| (d, law.force(d))).collect();
        let fit = Duffing::fit(1.0, &samples).unwrap();
        assert!((fit.w0_squared - 2000.0).abs() < 1e-6 * 2000.0, "{fit:?}");
        assert!((fit.b - 3.0e9).abs() < 1e-6 * 3.0e9, "{fit:?}");
    }
}
