//! The units of the report's tables: one unit per column, named in the column's head, chosen so
//! that the column's median reads between 1 and 999; the cells hold bare numbers.
//!
//! - times in s, ms, µs or ns;
//! - sizes in B, kB, MB or GB (SI: 1 kB = 1000 B);
//! - rates in kHz or MHz;
//! - fractions in percent, always.

/// What a column holds, in SI units (a fraction for [`Quantity::Fraction`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A time (s).
    Seconds,
    /// A size (bytes).
    Bytes,
    /// A rate (Hz).
    Hertz,
    /// A dimensionless fraction, shown in percent.
    Fraction,
}

/// A display unit: a value `x` in SI units reads `x / per` of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Its symbol (`ms`).
    pub symbol: &'static str,
    /// Its size in SI units (1e-3 for ms).
    pub per: f64,
}

const TIME: [Unit; 4] = [Unit { symbol: "ns", per: 1e-9 }, Unit { symbol: "µs", per: 1e-6 }, Unit { symbol: "ms", per: 1e-3 }, Unit { symbol: "s", per: 1.0 }];
const BYTES: [Unit; 4] = [Unit { symbol: "B", per: 1.0 }, Unit { symbol: "kB", per: 1e3 }, Unit { symbol: "MB", per: 1e6 }, Unit { symbol: "GB", per: 1e9 }];
const RATE: [Unit; 2] = [Unit { symbol: "kHz", per: 1e3 }, Unit { symbol: "MHz", per: 1e6 }];
/// Percent.
pub const PERCENT: Unit = Unit { symbol: "%", per: 0.01 };

/// The median of the finite, non-zero magnitudes among `values` (`None` if there are none).
fn median_magnitude(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let mut v: Vec<f64> = values.into_iter().map(f64::abs).filter(|x| x.is_finite() && *x > 0.0).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

impl Unit {
    /// The unit of a column of `quantity` holding `values` (SI): the largest of the quantity's
    /// units in which the median magnitude reads at least 1 (the smallest unit if the median
    /// is below 1 of it; for an empty column ms, kB or kHz). Percent for a fraction.
    pub fn of(quantity: Quantity, values: impl IntoIterator<Item = f64>) -> Unit {
        let units: &[Unit] = match quantity {
            Quantity::Fraction => return PERCENT,
            Quantity::Seconds => &TIME,
            Quantity::Bytes => &BYTES,
            Quantity::Hertz => &RATE,
        };
        match median_magnitude(values) {
            None => match quantity {
                Quantity::Seconds => TIME[2],
                Quantity::Bytes => BYTES[1],
                _ => RATE[0],
            },
            Some(m) => *units.iter().rev().find(|u| m / u.per >= 1.0 - 1e-12).unwrap_or(&units[0]),
        }
    }

    /// `name (unit)`: a column head.
    pub fn head(&self, name: &str) -> String {
        format!("{name} ({})", self.symbol)
    }

    /// A cell: `x` in this unit with three significant digits ([`number`]); `-` for no value,
    /// `n/a` for a non-finite one.
    pub fn cell(&self, x: Option<f64>) -> String {
        match x {
            None => "-".into(),
            Some(x) if !x.is_finite() => "n/a".into(),
            Some(x) => number(x / self.per),
        }
    }
}

/// `x` with three significant digits, without an exponent from 0.001 to 99,999 (`0.0943`,
/// `12.3`, `34200`), in scientific notation outside it (`1.23e5`, `4.50e-5`); `0` for zero.
/// The digits past the third of a large number are zeros (34171 reads `34200`).
pub fn number(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return "n/a".into();
    }
    // Rounded to three significant digits first, so that 99,960 reads 1.00e5, not 100000.
    let exponent = x.abs().log10().floor() as i32;
    let scale = 10f64.powi(exponent - 2);
    let mut rounded = (x / scale).round() * scale;
    let mut exponent = exponent;
    if rounded.abs() >= 10f64.powi(exponent + 1) {
        exponent += 1;
        rounded = (x / 10f64.powi(exponent - 2)).round() * 10f64.powi(exponent - 2);
    }
    let a = rounded.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - exponent).max(0) as usize;
    format!("{rounded:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_reads_between_1_and_999() {
        let u = Unit::of(Quantity::Seconds, [2e-6, 3e-6, 1.06e-2]);
        assert_eq!(u.symbol, "µs");
        assert_eq!(u.cell(Some(1.06e-2)), "10600");
        assert_eq!(Unit::of(Quantity::Seconds, [1.06e-2]).cell(Some(1.06e-2)), "10.6");
        assert_eq!(Unit::of(Quantity::Seconds, [3.0]).symbol, "s");
        assert_eq!(Unit::of(Quantity::Seconds, [5e-10]).symbol, "ns");
        assert_eq!(Unit::of(Quantity::Bytes, [512.0, 2e6, 3e6]).symbol, "MB");
        assert_eq!(Unit::of(Quantity::Bytes, [999.0]).symbol, "B");
        assert_eq!(Unit::of(Quantity::Bytes, [1000.0]).symbol, "kB");
        // A 10.6 ms median update is a 94.3 Hz rate: 0.0943 kHz, not "0 kHz".
        let r = Unit::of(Quantity::Hertz, [1.0 / 1.06e-2]);
        assert_eq!((r.symbol, r.cell(Some(1.0 / 1.06e-2)).as_str()), ("kHz", "0.0943"));
        let r = Unit::of(Quantity::Hertz, [3.4171e7]);
        assert_eq!((r.symbol, r.cell(Some(3.4171e7)).as_str()), ("MHz", "34.2"));
        assert_eq!(Unit::of(Quantity::Fraction, [1e-5]).cell(Some(0.1234)), "12.3");
        assert_eq!(Unit::of(Quantity::Seconds, []).cell(None), "-");
    }

    #[test]
    fn numbers_have_three_significant_digits() {
        for (x, s) in [(0.0, "0"), (1.0, "1.00"), (12.345, "12.3"), (999.4, "999"), (9.996, "10.0"), (0.0943, "0.0943"), (-0.5, "-0.500"), (34171.0, "34200"), (70380.0, "70400"), (99960.0, "1.00e5"), (1234.5, "1230"), (-2.0, "-2.00"), (0.0009996, "0.00100"), (1.5e5, "1.50e5"), (4.5e-5, "4.50e-5"), (0.99996, "1.00")] {
            assert_eq!(number(x), s, "{x}");
        }
    }
}
