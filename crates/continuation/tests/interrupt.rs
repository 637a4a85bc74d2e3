//! An interrupt ends a run at its next accepted point and keeps what was computed. Its own
//! test binary (its own process), since the interrupt request is process-wide.

use std::sync::atomic::{AtomicUsize, Ordering};

use continuation::termination::Stop;
use continuation::{interrupt, Direction, Equilibria, Problem, ProblemInfo, Scalar};

/// `x' = p - x^3 + x`, whose evaluations are counted; the `after`-th asks for an interrupt.
struct Counted {
    info: ProblemInfo,
    calls: AtomicUsize,
    after: usize,
}

impl Problem for Counted {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        if self.calls.fetch_add(1, Ordering::Relaxed) + 1 == self.after {
            interrupt::request();
        }
        f[0] = p[0] - x[0] * x[0] * x[0] + x[0];
    }
}

fn counted(after: usize) -> Counted {
    Counted {
        info: ProblemInfo::builder("counted")
            .variable("x", -1.5)
            .parameter("p", -1.0, "unfolding")
            .build()
            .unwrap(),
        calls: AtomicUsize::new(0),
        after,
    }
}

#[test]
fn an_interrupt_ends_both_sides_and_keeps_the_points_computed() {
    let run = |problem: &Counted| {
        Equilibria::new(problem, "p")
            .bounds(-2.0, 2.0)
            .direction(Direction::Both)
            .run()
            .unwrap()
    };
    let whole = run(&counted(usize::MAX));
    assert!(!whole.termination.is_interrupted());
    assert!(whole
        .termination
        .ends
        .iter()
        .all(|e| matches!(e.stop, Stop::ParameterBound { .. })));

    let cut = run(&counted(30));
    assert!(interrupt::requested());
    let ends: Vec<&Stop> = cut.termination.ends.iter().map(|e| &e.stop).collect();
    assert_eq!(
        ends,
        [&Stop::Interrupted, &Stop::Interrupted],
        "{}",
        cut.termination.reason
    );
    assert!(cut.termination.is_interrupted());
    assert!(cut.points.len() > 2 && cut.points.len() < whole.points.len());
    // What was kept is the start of the whole run, point for point.
    let start = whole
        .points
        .iter()
        .position(|q| q.x == cut.points[0].x)
        .unwrap();
    for (a, b) in cut.points.iter().zip(&whole.points[start..]) {
        assert_eq!((a.parameter, &a.x), (b.parameter, &b.x));
    }

    interrupt::clear();
    let again = run(&counted(usize::MAX));
    assert_eq!(again.points.len(), whole.points.len());
}
