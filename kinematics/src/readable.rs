//! Numbers in messages, readable: `1e308` rather than a 309-digit decimal.

use std::fmt;

/// A number shown with at most about a dozen characters: plain for moderate magnitudes,
/// in scientific notation (the shortest that reads back exactly) for very large or very small
/// ones; NaN and the infinities by name.
///
/// ```
/// use kinematics::Readable;
/// assert_eq!(Readable(1e308).to_string(), "1e308");
/// assert_eq!(Readable(0.455).to_string(), "0.455");
/// assert_eq!(Readable(f64::NAN).to_string(), "NaN");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readable(pub f64);

impl fmt::Display for Readable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if v.is_nan() {
            return f.write_str("NaN");
        }
        if v.is_infinite() {
            return f.write_str(if v > 0.0 { "inf" } else { "-inf" });
        }
        if v != 0.0 && !(v.abs() >= 1e-4 && v.abs() < 1e9) {
            return write!(f, "{v:e}");
        }
        let plain = format!("{v}");
        if plain.len() <= 14 {
            return f.write_str(&plain);
        }
        // A long fraction of a moderate number: 9 significant digits are enough.
        write!(f, "{}", format!("{v:.8e}").parse::<f64>().unwrap_or(v))
    }
}

#[cfg(test)]
mod tests {
    use super::Readable;

    #[test]
    fn numbers_are_short_whatever_their_size() {
        for (v, want) in [
            (1e308, "1e308"),
            (-1e308, "-1e308"),
            (1e-9, "1e-9"),
            (0.5, "0.5"),
            (100.0, "100"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (0.1 + 0.2, "0.3"),
            (5e-324, "5e-324"),
        ] {
            assert_eq!(Readable(v).to_string(), want, "{v}");
        }
        assert!(Readable(f64::MAX).to_string().len() < 30);
    }
}
