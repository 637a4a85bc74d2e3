//! How numbers appear in messages and summaries: never as hundreds of digits. Rust's `{}`
//! writes `1e300` out in full; these switch to scientific notation for very large or very
//! small magnitudes and keep the plain form everywhere else.

/// `v` in its shortest round-trip form, in scientific notation (`1e300`, `2.5e-7`) when
/// its magnitude is at least 1e16 or below 1e-4.
pub fn shown(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e16).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `v` with `decimals` digits after the point, in scientific notation when its magnitude
/// is at least 1e16 (where fixed notation would write every digit).
pub fn fixed(v: f64, decimals: usize) -> String {
    if v.is_finite() && v.abs() >= 1e16 {
        format!("{v:.decimals$e}")
    } else {
        format!("{v:.decimals$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_and_small_numbers_are_short() {
        assert_eq!(shown(-1.0), "-1");
        assert_eq!(shown(0.01), "0.01");
        assert_eq!(shown(1e300), "1e300");
        assert_eq!(shown(-2.5e-7), "-2.5e-7");
        assert_eq!(shown(f64::INFINITY), "inf");
        assert_eq!(fixed(0.5, 3), "0.500");
        assert_eq!(fixed(1e300, 3), "1.000e300");
    }
}
