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
