//! Numbers in messages and tables: ten significant digits at most, scientific notation when
//! very large or very small, so that a user's `1e300` or `0.9999999` reads back as written
//! (Rust's `{}` of an `f64` prints every digit of the shortest round trip: `1e300` as 301
//! digits, `0.9999999e-3 * 1e3` as `0.9999998999999999`).

use std::fmt;

/// `x` for a message: [`Short`]'s display.
#[must_use]
pub fn short(x: f64) -> Short {
    Short(x)
}

/// `x` rounded to `digits` significant digits (a measured figure for a message).
#[must_use]
pub fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    if scale.is_finite() && scale > 0.0 {
        (x * scale).round() / scale
    } else {
        x
    }
}

/// A number that displays with at most ten significant digits, trailing zeros dropped, in
/// scientific notation (`1.5e-7`, `1e300`) outside 1e-4 ≤ |x| < 1e7; NaN and infinities as Rust
/// writes them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if !x.is_finite() || x == 0.0 {
            return write!(f, "{}", if x == 0.0 { 0.0 } else { x });
        }
        let exponent = x.abs().log10().floor();
        if (-4.0..7.0).contains(&exponent) {
            let decimals = (9.0 - exponent).max(0.0) as usize;
            let text = format!("{x:.decimals$}");
            let text = if text.contains('.') {
                text.trim_end_matches('0').trim_end_matches('.')
            } else {
                &text
            };
            f.write_str(text)
        } else {
            let text = format!("{x:.9e}");
            let (mantissa, exp) = text.split_once('e').unwrap_or((&text, "0"));
            let mantissa = if mantissa.contains('.') {
                mantissa.trim_end_matches('0').trim_end_matches('.')
            } else {
                mantissa
            };
            write!(f, "{mantissa}e{exp}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn reads_back_as_written() {
        for (x, want) in [
            (1e300, "1e300"),
            (-2.5e-7, "-2.5e-7"),
            (0.9999999e-3 * 1e3, "0.9999999"),
            (0.1 + 0.2, "0.3"),
            (1e20, "1e20"),
            (0.5, "0.5"),
            (7000.0, "7000"),
            (1234567.0, "1234567"),
            (12345678.0, "1.2345678e7"),
            (0.0001, "0.0001"),
            (-0.0, "0"),
            (f64::INFINITY, "inf"),
            (f64::NAN, "NaN"),
            (1e-300, "1e-300"),
        ] {
            assert_eq!(short(x).to_string(), want, "{x:e}");
        }
    }

    #[test]
    fn rounds_to_significant_digits() {
        use super::round_significant;
        assert_eq!(round_significant(999.96, 4), 1000.0);
        assert_eq!(round_significant(0.012_345_6, 3), 0.0123);
        assert_eq!(round_significant(-49_987.0, 2), -50_000.0);
        assert_eq!(round_significant(0.0, 3), 0.0);
    }

    #[test]
    fn keeps_ten_significant_digits_and_no_more() {
        for x in [
            std::f64::consts::PI,
            1.0 / 3.0,
            2.0 / 3.0 * 1e-5,
            123.456_789_012_345,
        ] {
            let text = short(x).to_string();
            let back: f64 = text.parse().expect("a number");
            assert!((back - x).abs() <= 1e-9 * x.abs(), "{x} → {text}");
            let digits = text
                .split('e')
                .next()
                .unwrap_or("")
                .chars()
                .filter(char::is_ascii_digit)
                .collect::<String>();
            assert!(digits.trim_start_matches('0').len() <= 10, "{x} → {text}");
        }
    }
}
