//! What the thesis's Chapter 4 shows: the figures 4.3-4.5 (which problem, parameter and
//! range each panel plots) and every value it prints for them. The printed values are
//! reference data for the report and the tests; nothing is computed from them.

use crate::Case;

/// A slow-flow amplitude.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Amplitude {
    /// The front amplitude `a1`.
    A1,
    /// The rear amplitude `a2`.
    A2,
}

impl Amplitude {
    /// The name of the derived quantity (`a1` or `a2`).
    pub fn name(self) -> &'static str {
        match self {
            Amplitude::A1 => "a1",
            Amplitude::A2 => "a2",
        }
    }
}

/// What a printed point is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PrintedKind {
    /// A limit point (fold) of the frequency response.
    LimitPoint,
    /// A point the thesis calls the maximum of an amplitude.
    Maximum(Amplitude),
}

/// A point printed in the thesis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Printed {
    /// Where the thesis prints it.
    pub what: &'static str,
    /// What it is.
    pub kind: PrintedKind,
    /// Value of the continuation parameter.
    pub parameter: f64,
    /// Front amplitude, where printed.
    pub a1: Option<f64>,
    /// Rear amplitude, where printed.
    pub a2: Option<f64>,
}

impl Printed {
    /// The printed value of `amplitude`, if the thesis prints it.
    pub fn amplitude(&self, amplitude: Amplitude) -> Option<f64> {
        match amplitude {
            Amplitude::A1 => self.a1,
            Amplitude::A2 => self.a2,
        }
    }
}

/// Fig. 4.3 (section 4.4): the two limit points of the 1:1 curve, `(sigma, a1, a2)`.
pub const FIG4_3: [Printed; 2] = [
    Printed {
        what: "limit point",
        kind: PrintedKind::LimitPoint,
        parameter: -58.74,
        a1: Some(0.531),
        a2: Some(0.006226),
    },
    Printed {
        what: "limit point",
        kind: PrintedKind::LimitPoint,
        parameter: -58.39,
        a1: Some(0.5294),
        a2: Some(0.00623),
    },
];

/// Fig. 4.4(a, b): the "maxima" of the 1:3 primary resonance in `sigma1`.
pub const FIG4_4_SIGMA1: [Printed; 2] = [
    Printed {
        what: "maximum, fig. 4.4(a)",
        kind: PrintedKind::Maximum(Amplitude::A1),
        parameter: -15.15,
        a1: Some(0.2701),
        a2: None,
    },
    Printed {
        what: "maximum, fig. 4.4(b)",
        kind: PrintedKind::Maximum(Amplitude::A2),
        parameter: -0.2388,
        a1: None,
        a2: Some(0.0002289),
    },
];

/// Fig. 4.4(c): the "maximum" of the 1:3 primary resonance in `sigma2`.
pub const FIG4_4_SIGMA2: [Printed; 1] = [Printed {
    what: "maximum, fig. 4.4(c)",
    kind: PrintedKind::Maximum(Amplitude::A2),
    parameter: -0.3979,
    a1: None,
    a2: Some(0.00022),
}];

/// Fig. 4.5(a, b): the "maxima" of the 1:3 superharmonic resonance in `sigma1`.
pub const FIG4_5_SIGMA1: [Printed; 2] = [
    Printed {
        what: "maximum, fig. 4.5(a)",
        kind: PrintedKind::Maximum(Amplitude::A1),
        parameter: -21.42,
        a1: Some(0.1936),
        a2: None,
    },
    Printed {
        what: "maximum, fig. 4.5(b)",
        kind: PrintedKind::Maximum(Amplitude::A2),
        parameter: -21.24,
        a1: None,
        a2: Some(0.00003481),
    },
];

/// Fig. 4.5(c) (given in the text only): the "maximum" of the superharmonic resonance in
/// `sigma2`.
pub const FIG4_5_SIGMA2: [Printed; 1] = [Printed {
    what: "maximum, fig. 4.5(c) (text)",
    kind: PrintedKind::Maximum(Amplitude::A2),
    parameter: 0.2579,
    a1: None,
    a2: Some(0.000002807),
}];

/// One continuation run of a figure: a problem, a free parameter and its range.
#[derive(Clone, Debug)]
pub struct RunSpec {
    /// Short id, the stem of the run's file names.
    pub id: &'static str,
    /// The slow flow.
    pub case: Case,
    /// The continuation parameter.
    pub free: &'static str,
    /// Other parameters set before the run.
    pub fixed: &'static [(&'static str, f64)],
    /// Lower end of the range.
    pub min: f64,
    /// Upper end of the range.
    pub max: f64,
    /// Initial arclength step.
    pub ds: f64,
    /// Largest arclength step.
    pub ds_max: f64,
    /// The amplitudes plotted against the free parameter, with the panel captions.
    pub panels: &'static [(Amplitude, &'static str)],
    /// The values the thesis prints for this run.
    pub printed: &'static [Printed],
}

/// A figure of the thesis: the runs whose panels it shows.
#[derive(Clone, Debug)]
pub struct FigureSpec {
    /// Short id, the stem of the figure's file names.
    pub id: &'static str,
    /// Title of its report section.
    pub title: &'static str,
    /// The thesis's caption.
    pub caption: &'static str,
    /// The runs.
    pub runs: Vec<RunSpec>,
}

/// Figures 4.3, 4.4 and 4.5.
pub fn figures() -> Vec<FigureSpec> {
    vec![
        FigureSpec {
            id: "fig4_3",
            title: "Fig. 4.3: 1:1 internal resonance, primary resonance",
            caption: "Frequency response curves (a) a_1 vs sigma and (b) a_2 vs sigma",
            runs: vec![RunSpec {
                id: "halfcar-1to1-sigma",
                case: Case::OneToOne,
                free: "sigma",
                fixed: &[],
                min: -70.0,
                max: -45.0,
                ds: 0.002,
                ds_max: 0.01,
                panels: &[
                    (Amplitude::A1, "(a) a1 vs sigma"),
                    (Amplitude::A2, "(b) a2 vs sigma"),
                ],
                printed: &FIG4_3,
            }],
        },
        FigureSpec {
            id: "fig4_4",
            title: "Fig. 4.4: 1:3 internal resonance, primary resonance (F = 1)",
            caption: "Omega' = omega1 + eps sigma1, 3 omega1 = omega2 - eps sigma2, F = 1: \
                      (a) a_1 vs sigma_1 (b) a_2 vs sigma_1 (c) a_2 vs sigma_2",
            runs: vec![
                RunSpec {
                    id: "halfcar-1to3-primary-sigma1",
                    case: Case::OneToThreePrimary,
                    free: "sigma1",
                    fixed: &[("sigma2", 0.0)],
                    min: -40.0,
                    max: 10.0,
                    ds: 0.005,
                    ds_max: 0.05,
                    panels: &[
                        (Amplitude::A1, "(a) a1 vs sigma1"),
                        (Amplitude::A2, "(b) a2 vs sigma1"),
                    ],
                    printed: &FIG4_4_SIGMA1,
                },
                RunSpec {
                    id: "halfcar-1to3-primary-sigma2",
                    case: Case::OneToThreePrimary,
                    free: "sigma2",
                    fixed: &[("sigma1", 0.0)],
                    min: -20.0,
                    max: 20.0,
                    ds: 0.005,
                    ds_max: 0.05,
                    panels: &[(Amplitude::A2, "(c) a2 vs sigma2")],
                    printed: &FIG4_4_SIGMA2,
                },
            ],
        },
        FigureSpec {
            id: "fig4_5",
            title: "Fig. 4.5: 1:3 internal resonance, superharmonic resonance (F = 0.16)",
            caption: "3 Omega' = omega1 + eps sigma1, 3 omega1 = omega2 + eps sigma2, F = 0.16: \
                      (a) a_1 vs sigma_1 (b) a_2 vs sigma_1 (c, text only) a_2 vs sigma_2",
            runs: vec![
                RunSpec {
                    id: "halfcar-1to3-superharmonic-sigma1",
                    case: Case::OneToThreeSuperharmonic,
                    free: "sigma1",
                    fixed: &[("sigma2", 0.0)],
                    min: -40.0,
                    max: 10.0,
                    ds: 0.005,
                    ds_max: 0.05,
                    panels: &[
                        (Amplitude::A1, "(a) a1 vs sigma1"),
                        (Amplitude::A2, "(b) a2 vs sigma1"),
                    ],
                    printed: &FIG4_5_SIGMA1,
                },
                RunSpec {
                    id: "halfcar-1to3-superharmonic-sigma2",
                    case: Case::OneToThreeSuperharmonic,
                    free: "sigma2",
                    fixed: &[("sigma1", 0.0)],
                    min: -20.0,
                    max: 20.0,
                    ds: 0.005,
                    ds_max: 0.05,
                    panels: &[(Amplitude::A2, "(c) a2 vs sigma2")],
                    printed: &FIG4_5_SIGMA2,
                },
            ],
        },
    ]
}

/// Misprints of Chapter 4 found by an independent first-order multiple-scales derivation
/// (equation, what is wrong); the slow flows use the corrected forms (`DERIVATION.md`,
/// section 8).
pub const MISPRINTS: [(&str, &str); 20] = [
    (
        "(4.3)-(4.4)",
        "\"z1 dot\", \"z2 dot\" should be second derivatives",
    ),
    (
        "(4.3)-(4.4)",
        "B3 z1^3, B7 z2^3, B11 z1^3, B14 z2^3 should multiply the cubed velocities (z')^3",
    ),
    ("(4.6)", "eps D0 D1: factor 2 missing (2 eps D0 D1)"),
    ("(4.8)", "B7 D0 z20^3 should be B7 (D0 z20)^3"),
    (
        "(4.10) a1'",
        "global sign error in all seven terms: equilibria unchanged, stability inverted",
    ),
    (
        "(4.13) gamma2'",
        "the -theta1' part (six terms) is missing: printed is theta2' only",
    ),
    ("(4.12)-(4.13)", "the argument \"Omega phi\" is just phi"),
    (
        "(4.14)",
        "gamma1 = sigma - theta1 should be sigma T1 - theta1",
    ),
    (
        "(4.15) gamma1'",
        "F sin(gamma1)/a1 should be F sin(gamma1)/(2 a1)",
    ),
    (
        "(4.15) a2', gamma2'",
        "the B11 a1^3 terms have the wrong sign",
    ),
    (
        "(4.15) gamma2'",
        "-F sin(gamma1)/(2 a1) should be -3 F sin(gamma1)/(2 a1)",
    ),
    (
        "(4.19) a1', gamma1', gamma2'",
        "the six B5, B7 terms use B222^3 (rear forced amplitude), not B111^3",
    ),
    ("(4.19) gamma2'", "B9 term: wrong sign (\"-(-B9 ...)\")"),
    ("(4.19) gamma2'", "B11 term: its 1/a2 is missing"),
    ("(4.19) gamma2'", "B12 B222^2 a2: spurious factor a2"),
    (
        "(4.19)",
        "Omega in B111, B222 is Omega' (= 1/3 at superharmonic resonance)",
    ),
    (
        "4.2.1 vs 4.2.2",
        "sigma2 has opposite sign conventions (kept as printed)",
    ),
    (
        "Chapter 4 introduction",
        "\"subharmonic\" should be superharmonic",
    ),
    (
        "appendix",
        "M, I, a, b are not given: recovered by fitting the reported points (M = 1250 kg, \
         I = 2000 kg m^2, a = b = 1.25 m for 1:1, a = 1.2 m, b = 1.3 m for 1:3)",
    ),
    (
        "polar form",
        "(a_i, gamma_i) is singular at a_i = 0 and misstates stability there: the slow flows \
         are continued in Cartesian variables",
    ),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::HalfCar;
    use continuation::DynProblem;

    #[test]
    fn every_run_names_parameters_of_its_problem_and_a_range_inside_it() {
        for fig in figures() {
            for run in &fig.runs {
                let problem = HalfCar::new(run.case);
                let info = problem.info();
                assert!(info.parameter_index(run.free).is_some(), "{}", run.id);
                for (name, _) in run.fixed {
                    assert!(info.parameter_index(name).is_some(), "{}: {name}", run.id);
                }
                assert!(run.min < run.max && run.ds > 0.0 && run.ds <= run.ds_max);
                for p in run.printed {
                    assert!(p.parameter > run.min && p.parameter < run.max, "{p:?}");
                    if let PrintedKind::Maximum(a) = p.kind {
                        assert!(p.amplitude(a).is_some(), "{p:?}");
                    }
                }
            }
        }
    }
}
