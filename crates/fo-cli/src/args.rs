//! Numeric flags: each takes its sign (`--angles -1` is a range error, not an unknown flag:
//! every numeric flag is declared with `allow_negative_numbers`) and is checked against the
//! range it allows by one of these parsers, so that clap names the flag and the value as the
//! user wrote them and says the range (a usage error, exit status 2).

/// The largest number of facing angles `fo check` simulates: one every 0.1°.
pub const MAX_CHECK_ANGLES: u64 = 3600;

/// A whole number in `MIN..=MAX`.
pub fn count<const MIN: u64, const MAX: u64>(value: &str) -> Result<u64, String> {
    let range = || {
        if MAX == u64::MAX {
            format!("must be a whole number, at least {MIN}")
        } else {
            format!("must be a whole number from {MIN} to {MAX}")
        }
    };
    // Negative, fractional, too large or not a number at all: the range says what is.
    match value.trim().parse::<u64>() {
        Ok(n) if (MIN..=MAX).contains(&n) => Ok(n),
        _ => Err(range()),
    }
}

/// A count in `MIN..=MAX` as a `usize`.
pub fn count_usize<const MIN: u64, const MAX: u64>(value: &str) -> Result<usize, String> {
    let n = count::<MIN, MAX>(value)?;
    usize::try_from(n).map_err(|_| "too large for this machine".to_owned())
}

/// A seed: any whole number from 0 to 2⁶⁴ − 1.
pub fn seed(value: &str) -> Result<u64, String> {
    count::<0, { u64::MAX }>(value)
}

/// A UDP port, 0 to 65535.
pub fn port(value: &str) -> Result<u16, String> {
    count::<0, 65535>(value).map(|n| u16::try_from(n).unwrap_or(u16::MAX))
}

fn number(value: &str) -> Result<f64, String> {
    let x: f64 = value
        .trim()
        .parse()
        .map_err(|_| "not a number".to_owned())?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err("must be a finite number".to_owned())
    }
}

/// Any finite number.
pub fn finite(value: &str) -> Result<f64, String> {
    number(value)
}

/// A finite number > 0.
pub fn positive(value: &str) -> Result<f64, String> {
    let x = number(value)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err("must be more than 0".to_owned())
    }
}

/// A finite number ≥ 0.
pub fn non_negative(value: &str) -> Result<f64, String> {
    let x = number(value)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err("must be at least 0".to_owned())
    }
}

/// A fraction in [0, 1].
pub fn fraction(value: &str) -> Result<f64, String> {
    let x = number(value)?;
    if (0.0..=1.0).contains(&x) {
        Ok(x)
    } else {
        Err("must be a fraction from 0 to 1".to_owned())
    }
}

/// A facing angle in degrees, within ±3600° (ten turns: any angle, written any sensible way).
pub fn facing_deg(value: &str) -> Result<f64, String> {
    let x = number(value)?;
    if x.abs() <= 3600.0 {
        Ok(x)
    } else {
        Err("must be an angle within ±3600°".to_owned())
    }
}

/// A number strictly between 0 and 1.
pub fn open_fraction(value: &str) -> Result<f64, String> {
    let x = finite(value)?;
    if x > 0.0 && x < 1.0 {
        Ok(x)
    } else {
        Err("must be more than 0 and less than 1".to_owned())
    }
}

/// A Net F/T calibration factor: counts per newton or newton-metre, in
/// [`fo_netft::MIN_COUNTS_PER_UNIT`, `fo_netft::MAX_COUNTS_PER_UNIT`].
pub fn counts_per_unit(value: &str) -> Result<f64, String> {
    use fo_netft::{MAX_COUNTS_PER_UNIT, MIN_COUNTS_PER_UNIT};
    let x = number(value)?;
    if (MIN_COUNTS_PER_UNIT..=MAX_COUNTS_PER_UNIT).contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "must be from {MIN_COUNTS_PER_UNIT} to {MAX_COUNTS_PER_UNIT:e} counts"
        ))
    }
}

/// A sample rate in [`fo_sense::sensor::MIN_RATE_HZ`, `fo_sense::sensor::MAX_RATE_HZ`] Hz.
pub fn rate_hz(value: &str) -> Result<f64, String> {
    use fo_sense::sensor::{MAX_RATE_HZ, MIN_RATE_HZ};
    let x = number(value)?;
    if (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&x) {
        Ok(x)
    } else {
        Err(format!("must be from {MIN_RATE_HZ} to {MAX_RATE_HZ} Hz"))
    }
}

/// A distance from the sensor axis (the fence's, or a contact's across it): within
/// [`fo_sense::sensor::MAX_FENCE_OFFSET_M`] of it (mm, signed).
pub fn fence_x_mm(value: &str) -> Result<f64, String> {
    let x = number(value)?;
    let max_mm = fo_sense::sensor::MAX_FENCE_OFFSET_M * 1e3;
    if x.abs() <= max_mm {
        Ok(x)
    } else {
        Err(format!("must be within {max_mm} mm of the sensor axis"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_take_the_sign_and_say_the_range() {
        assert_eq!(count::<1, 10>("7"), Ok(7));
        for bad in [
            "-1",
            "0",
            "11",
            "4294967296",
            "9223372036854775807",
            "1e3",
            "2.5",
        ] {
            let e = count::<1, 10>(bad).unwrap_err();
            assert_eq!(e, "must be a whole number from 1 to 10", "{bad}");
        }
        assert_eq!(
            count::<1, 10>("x"),
            Err("must be a whole number from 1 to 10".to_owned())
        );
        assert_eq!(seed("18446744073709551615"), Ok(u64::MAX));
        assert_eq!(
            seed("-1"),
            Err("must be a whole number, at least 0".to_owned())
        );
        assert_eq!(
            port("65536"),
            Err("must be a whole number from 0 to 65535".to_owned())
        );
        assert_eq!(
            port("-1"),
            Err("must be a whole number from 0 to 65535".to_owned())
        );
    }

    #[test]
    fn numbers_are_finite_and_in_range() {
        assert_eq!(positive("-1"), Err("must be more than 0".to_owned()));
        assert_eq!(positive("inf"), Err("must be a finite number".to_owned()));
        assert_eq!(non_negative("-0.5"), Err("must be at least 0".to_owned()));
        assert_eq!(
            fraction("1.5"),
            Err("must be a fraction from 0 to 1".to_owned())
        );
        assert_eq!(
            fraction("-1"),
            Err("must be a fraction from 0 to 1".to_owned())
        );
        assert!(rate_hz("1e20").unwrap_err().contains("from 1 to 100000 Hz"));
        assert_eq!(rate_hz("0.5").map_err(|e| e.contains("from 1")), Err(true));
        assert_eq!(finite("nan"), Err("must be a finite number".to_owned()));
        assert_eq!(finite("-3.5"), Ok(-3.5));
    }
}
