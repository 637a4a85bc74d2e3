//! Roots of test functions along a branch: the tracer detects a special point when a test
//! function changes sign between two accepted points and locates it by Brent's method in
//! the arclength `s` from the earlier point, each trial `s` being a corrected point on the
//! curve (so every located point solves the curve's equations to Newton tolerance).

/// Brent's root finder on `[a, b]` with `f(a) = fa`, `f(b) = fb` of opposite signs.
/// `f` returns `None` where it cannot be evaluated; then the search stops with `None`.
/// Converges to an `s` within `tol` of a sign change.
pub fn brent<F: FnMut(f64) -> Option<f64>>(
    mut f: F,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    tol: f64,
    max_iterations: usize,
) -> Option<f64> {
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if fa.signum() == fb.signum() {
        return None;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..max_iterations {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Some(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // Inverse quadratic interpolation, or the secant step when a == c.
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * xm * q - (tol1 * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b)?;
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_roots_of_smooth_and_kinked_functions() {
        let root = brent(|s| Some(s * s * s - 2.0), 0.0, 2.0, -2.0, 6.0, 1e-14, 100).unwrap();
        assert!((root - 2f64.cbrt()).abs() < 1e-13);
        let mut calls = 0;
        let root = brent(
            |s| {
                calls += 1;
                Some((s - 0.3).abs().sqrt().copysign(s - 0.3))
            },
            0.0,
            1.0,
            -(0.3f64.sqrt()),
            0.7f64.sqrt(),
            1e-13,
            200,
        )
        .unwrap();
        assert!((root - 0.3).abs() < 1e-12 && calls < 200);
    }

    #[test]
    fn brent_refuses_brackets_without_sign_change_or_evaluation() {
        assert!(brent(Some, 1.0, 2.0, 1.0, 2.0, 1e-12, 50).is_none());
        assert!(brent(|_| None, -1.0, 2.0, -1.0, 2.0, 1e-12, 50).is_none());
    }
}
