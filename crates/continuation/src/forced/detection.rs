//! The test functions of the bifurcations of a forced response, shared by both methods:
//! folds (`LPC`, the tangent's parameter component), period doublings (`PD`,
//! `Re prod (mu + 1)`) and torus points (`NS`, `Re prod (mu_i mu_j - 1)`), and the checks
//! that a located zero is one.

use crate::branch::SpecialKind;
use crate::cycles::floquet::Multipliers;
use crate::cycles::trace::{EVENT_MULTIPLIER_TOLERANCE, FOLD_TEST_NOISE};

/// The test functions, in the order of their index, with the kind of their zeros.
pub(super) const TESTS: [SpecialKind; 3] = [SpecialKind::LPC, SpecialKind::PD, SpecialKind::NS];

/// Test function `test` at a response whose unit tangent has the parameter component
/// `slope` and whose multipliers are `multipliers`.
pub(super) fn value(test: usize, slope: f64, multipliers: Option<&Multipliers>) -> Option<f64> {
    match TESTS[test] {
        SpecialKind::LPC => Some(slope),
        SpecialKind::PD => multipliers.map(|m| m.period_doubling_test()),
        _ => multipliers.and_then(|m| m.neimark_sacker_test()),
    }
}

/// Whether a sign change of test `test` may be read at an accepted response.
pub(super) fn trusted(test: usize, slope: f64, multipliers: Option<&Multipliers>) -> bool {
    match TESTS[test] {
        SpecialKind::LPC => slope.abs() > FOLD_TEST_NOISE,
        _ => multipliers.is_some(),
    }
}

/// Whether a located zero of test `test` with the multipliers `multipliers` there is a
/// bifurcation: a torus point has a complex pair on the unit circle (not a neutral
/// saddle, real `mu_i mu_j = 1`), a period doubling a multiplier at -1 (not a sign change
/// through a pole).
pub(super) fn genuine(test: usize, multipliers: Option<&Multipliers>) -> bool {
    multipliers.is_some_and(|m| match TESTS[test] {
        SpecialKind::NS => m.has_unit_complex_pair(EVENT_MULTIPLIER_TOLERANCE),
        SpecialKind::PD => m.has_multiplier_near(-1.0, EVENT_MULTIPLIER_TOLERANCE),
        _ => true,
    })
}

/// Whether a step between two responses, each given by its tangent's parameter component
/// and its multipliers, changes the number of unstable multipliers while no test function
/// changes sign: near a fold sharper than the step, the corrector can land on the fold's
/// other arm without passing its tip (the arms run almost parallel in the parameter), and
/// the curve would then run back unnoticed. Such a step is retried smaller
/// ([`crate::tracer::CurveSystem::consistent_step`]).
pub(super) fn unexplained_stability_change(
    a: (f64, Option<&Multipliers>),
    b: (f64, Option<&Multipliers>),
) -> bool {
    let (Some(ma), Some(mb)) = (a.1, b.1) else {
        return false;
    };
    if ma.unstable() == mb.unstable() {
        return false;
    }
    !(0..TESTS.len()).any(|t| match (value(t, a.0, a.1), value(t, b.0, b.1)) {
        (Some(x), Some(y)) => x * y <= 0.0,
        _ => true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    fn real(values: &[f64]) -> Multipliers {
        Multipliers::of_response(values.iter().map(|&v| Complex::new(v, 0.0)).collect())
            .expect("multipliers")
    }

    #[test]
    fn a_stability_change_without_a_sign_change_is_unexplained() {
        let (before, after) = (real(&[1.01, 0.5]), real(&[0.99, 0.5]));
        // Same slope sign: a jump between the arms of a fold.
        assert!(unexplained_stability_change(
            (-0.5, Some(&before)),
            (-0.4, Some(&after))
        ));
        // The slope changes sign: the fold was passed.
        assert!(!unexplained_stability_change(
            (-0.5, Some(&before)),
            (0.4, Some(&after))
        ));
        // No change of stability.
        assert!(!unexplained_stability_change(
            (-0.5, Some(&after)),
            (-0.4, Some(&real(&[0.98, 0.6])))
        ));
        // A multiplier through -1 changes the period-doubling test's sign.
        assert!(!unexplained_stability_change(
            (-0.5, Some(&real(&[-0.99, 0.5]))),
            (-0.4, Some(&real(&[-1.01, 0.5])))
        ));
        // Without multipliers nothing is judged.
        assert!(!unexplained_stability_change(
            (-0.5, None),
            (-0.4, Some(&after))
        ));
    }
}
