//! The text of `REPORT.md` and the machine-readable `summary.json`: for every run the curves
//! found, the located limit and Hopf points and the local maxima next to the values the
//! thesis prints, and the cycle families with their checks. The report holds no timing, so
//! that the same search gives the same file.

use std::fmt::Write as _;

use continuation::cycles::MULTIPLIER_TRUST;
use continuation::{Branch, Point, SpecialKind, SpecialPoint};

use super::cycles::{trusted, CycleFamily, CHECK_RECORD, CHECK_RTOL, MAX_PERIOD, NTST};
use super::figures::{curve_name, derived, Figure};
use super::full_model_report;
use super::search::{Curve, SeedDensity, GUESS_BOX};
use super::thesis::{Amplitude, FigureSpec, Printed, PrintedKind, RunSpec};
use super::two_parameter_report;
use super::RunResult;

/// Schema name of `summary.json`.
pub const SUMMARY_SCHEMA: &str = "bifurcar.reproduce/1";

fn rel(computed: f64, printed: f64) -> String {
    if printed == 0.0 {
        return "-".into();
    }
    format!("{:+.2e}", (computed - printed) / printed.abs())
}

fn fmt_sig(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e-3 && v.abs() < 1e4 {
        format!("{v:.6}")
    } else {
        format!("{v:.6e}")
    }
}

/// A local maximum of an amplitude along a curve: `(parameter, value, a1, a2)`.
type Maximum = (f64, f64, f64, f64);

/// A maximum refined by the parabola through the computed point `k` and its neighbours
/// (in arclength).
fn refined_maximum(branch: &Branch, k: usize, name: &str, closed: bool) -> Maximum {
    let len = branch.points.len();
    let idx = [(k + len - 1) % len, k, (k + 1) % len];
    let y = |i: usize| -> Vec<f64> {
        let p = &branch.points[i];
        p.x.iter().copied().chain([p.parameter]).collect()
    };
    let dist = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(u, v)| (u - v) * (u - v))
            .sum::<f64>()
            .sqrt()
    };
    let fallback = (
        branch.points[k].parameter,
        derived(branch, k, name),
        derived(branch, k, "a1"),
        derived(branch, k, "a2"),
    );
    if !closed && (k == 0 || k + 1 >= len) {
        return fallback;
    }
    let s = [
        -dist(&y(idx[0]), &y(idx[1])),
        0.0,
        dist(&y(idx[1]), &y(idx[2])),
    ];
    // Lagrange parabola through (s_i, v_i), evaluated at `at`.
    let parabola = |v: [f64; 3], at: f64| -> f64 {
        (0..3)
            .map(|i| {
                let mut w = v[i];
                for j in 0..3 {
                    if j != i {
                        w *= (at - s[j]) / (s[i] - s[j]);
                    }
                }
                w
            })
            .sum()
    };
    let values = idx.map(|i| derived(branch, i, name));
    // Vertex of the parabola through the three values.
    let (d0, d2) = (s[0] - s[1], s[2] - s[1]);
    let (f0, f2) = (values[0] - values[1], values[2] - values[1]);
    let denominator = f0 * d2 - f2 * d0;
    if denominator == 0.0 || !(d0 < 0.0 && d2 > 0.0) {
        return fallback;
    }
    let at = 0.5 * (f0 * d2 * d2 - f2 * d0 * d0) / denominator;
    if !at.is_finite() || at < s[0] || at > s[2] {
        return fallback;
    }
    let field = |name: &str| parabola(idx.map(|i| derived(branch, i, name)), at);
    let parameter = parabola(idx.map(|i| branch.points[i].parameter), at);
    (parameter, parabola(values, at), field("a1"), field("a2"))
}

/// Interior local maxima of `name` along a curve (every point of a closed curve is
/// interior).
fn local_maxima(curve: &Curve, name: &str) -> Vec<Maximum> {
    let b = &curve.branch;
    let len = b.points.len();
    let mut out = Vec::new();
    if len < 3 {
        return out;
    }
    let v: Vec<f64> = (0..len).map(|k| derived(b, k, name)).collect();
    let closed = curve.is_closed();
    let range = if closed { 0..len } else { 1..len - 1 };
    for k in range {
        let prev = v[(k + len - 1) % len];
        let next = v[(k + 1) % len];
        if v[k] > prev && v[k] >= next {
            out.push(refined_maximum(b, k, name, closed));
        }
    }
    out
}

/// Values of `name` where a curve crosses `parameter` (linear interpolation between
/// computed points).
fn values_at(curve: &Curve, parameter: f64, name: &str) -> Vec<f64> {
    let b = &curve.branch;
    let mut out = Vec::new();
    for k in 1..b.points.len() {
        let (l0, l1) = (b.points[k - 1].parameter, b.points[k].parameter);
        if (l0 - parameter) * (l1 - parameter) <= 0.0 && l0 != l1 {
            let t = (parameter - l0) / (l1 - l0);
            let (v0, v1) = (derived(b, k - 1, name), derived(b, k, name));
            out.push(v0 + t * (v1 - v0));
        }
    }
    out
}

/// Relative mismatch of a located point with a printed one, over the printed fields.
fn mismatch(p: &Printed, parameter: f64, a1: f64, a2: f64) -> f64 {
    let mut d = ((parameter - p.parameter) / p.parameter.abs().max(1e-12)).abs();
    if let Some(v) = p.a1 {
        d += ((a1 - v) / v).abs();
    }
    if let Some(v) = p.a2 {
        d += ((a2 - v) / v).abs();
    }
    d
}

fn quantity(sp: &SpecialPoint, name: &str) -> f64 {
    sp.derived.get(name).unwrap_or(f64::NAN)
}

/// The report's tables and paragraphs, filled figure by figure.
struct Writer {
    /// The sections after the summary.
    sections: String,
    /// Rows of the summary table.
    summary: Vec<String>,
    /// Rows of the table of curve counts.
    counts: Vec<String>,
}

impl Writer {
    /// The table of located limit points and Hopf points of one run. Each printed limit
    /// point is set beside the located limit point that matches it best (in parameter, a1
    /// and a2). Returns the curves that carry a printed point.
    fn special_points(&mut self, spec: &RunSpec, run: &RunResult, fig: &str) -> Vec<usize> {
        let out = &mut self.sections;
        let _ = writeln!(
            out,
            "Located limit points (LP) and Hopf points (H). *Printed* values are the thesis's \
             (reference data), each set beside the located point that matches it best; the \
             relative difference is (computed - printed) / |printed|. `a` is the fold's \
             normal-form coefficient, `l1` the first Lyapunov coefficient.\n"
        );
        let _ = writeln!(
            out,
            "| curve | label | {0} | a1 | a2 | residual | a / l1 | frequency | printed ({0}, a1, a2) | rel. diff. ({0}, a1, a2) |",
            spec.free
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
        let mut located: Vec<(usize, &SpecialPoint)> = Vec::new();
        for (k, c) in run.curves.iter().enumerate() {
            for sp in &c.branch.special_points {
                if matches!(sp.kind, SpecialKind::LP | SpecialKind::H) {
                    located.push((k, sp));
                }
            }
        }
        let mut matched: Vec<Option<&Printed>> = vec![None; located.len()];
        for p in spec
            .printed
            .iter()
            .filter(|p| p.kind == PrintedKind::LimitPoint)
        {
            let score = |sp: &SpecialPoint| {
                mismatch(p, sp.parameter, quantity(sp, "a1"), quantity(sp, "a2"))
            };
            let best = located
                .iter()
                .enumerate()
                .filter(|(_, (_, sp))| sp.kind == SpecialKind::LP)
                .min_by(|(_, (_, a)), (_, (_, b))| score(a).total_cmp(&score(b)))
                .map(|(i, _)| i);
            if let Some(i) = best {
                matched[i] = Some(p);
            }
        }
        for ((k, sp), printed) in located.iter().zip(&matched) {
            let (a1, a2) = (quantity(sp, "a1"), quantity(sp, "a2"));
            let coefficient = sp
                .normal_form
                .0
                .iter()
                .map(|(n, v)| format!("{n} = {v:.4e}"))
                .collect::<Vec<_>>()
                .join(", ");
            let frequency = sp.frequency.map(|w| format!("{w:.6}")).unwrap_or_default();
            let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_else(|| "-".into());
            let (printed_text, diff) = match printed {
                Some(p) => (
                    format!("{}, {}, {}", p.parameter, opt(p.a1), opt(p.a2)),
                    format!(
                        "{}, {}, {}",
                        rel(sp.parameter, p.parameter),
                        p.a1.map(|v| rel(a1, v)).unwrap_or_else(|| "-".into()),
                        p.a2.map(|v| rel(a2, v)).unwrap_or_else(|| "-".into())
                    ),
                ),
                None => ("not printed".into(), "-".into()),
            };
            if let Some(p) = printed {
                self.summary.push(format!(
                    "| {fig} | {} ({}) | {printed_text} | curve {} {} | {:.6}, {}, {} | {diff} | |",
                    p.what,
                    spec.free,
                    k + 1,
                    sp.label,
                    sp.parameter,
                    fmt_sig(a1),
                    fmt_sig(a2)
                ));
            }
            let _ = writeln!(
                out,
                "| {} | {} | {:.10} | {} | {} | {:.1e} | {} | {} | {} | {} |",
                k + 1,
                sp.label,
                sp.parameter,
                fmt_sig(a1),
                fmt_sig(a2),
                sp.residual,
                coefficient,
                frequency,
                printed_text,
                diff
            );
        }
        if located.is_empty() {
            let _ = writeln!(out, "| - | none located | | | | | | | | |");
        }
        let neutral: usize = run
            .curves
            .iter()
            .map(|c| {
                c.branch
                    .special_points
                    .iter()
                    .filter(|sp| sp.kind == SpecialKind::NSE)
                    .count()
            })
            .sum();
        let _ = writeln!(out);
        if neutral > 0 {
            let _ = writeln!(
                out,
                "Also located: {neutral} neutral saddle(s) (NSE: real eigenvalues +-lambda, not a \
                 bifurcation), listed in the branch files and not marked in the figures.\n"
            );
        }
        located
            .iter()
            .zip(&matched)
            .filter(|(_, m)| m.is_some())
            .map(|((k, _), _)| *k)
            .collect()
    }

    /// The tables of local maxima of one run next to the printed "maximum" points. Returns
    /// the curves that carry the maximum nearest to a printed one.
    fn maxima(&mut self, spec: &RunSpec, run: &RunResult, fig: &str) -> Vec<usize> {
        let out = &mut self.sections;
        let mut matched = Vec::new();
        for p in spec.printed {
            let PrintedKind::Maximum(amplitude) = p.kind else {
                continue;
            };
            let q = amplitude.name();
            let printed_value = p.amplitude(amplitude).unwrap_or(f64::NAN);
            let _ = writeln!(
                out,
                "Local maxima of {q} along the curves (refined by a parabola through the computed \
                 point and its two neighbours), next to the thesis's printed {} ({} = {}, {q} = {}; \
                 reference data).\n",
                p.what, spec.free, p.parameter, printed_value
            );
            let _ = writeln!(
                out,
                "| curve | {0} | {q} | a1 | a2 | rel. diff. {0} | rel. diff. {q} | nearest to the print |",
                spec.free
            );
            let _ = writeln!(out, "|---|---|---|---|---|---|---|---|");
            let mut all: Vec<(usize, Maximum)> = Vec::new();
            for (k, c) in run.curves.iter().enumerate() {
                for m in local_maxima(c, q) {
                    all.push((k, m));
                }
            }
            let width = spec.max - spec.min;
            let score = |m: &Maximum| {
                ((m.0 - p.parameter) / width).abs() + ((m.1 - printed_value) / printed_value).abs()
            };
            let nearest = all
                .iter()
                .enumerate()
                .min_by(|a, b| score(&a.1 .1).total_cmp(&score(&b.1 .1)))
                .map(|(i, _)| i);
            let mut crossings = Vec::new();
            for (k, c) in run.curves.iter().enumerate() {
                for v in values_at(c, p.parameter, q) {
                    crossings.push(format!("{} (curve {})", fmt_sig(v), k + 1));
                }
            }
            if let Some(i) = nearest {
                let (k, (lambda, v, _, _)) = all[i];
                matched.push(k);
                self.summary.push(format!(
                    "| {fig} | {} ({q} vs {}) | {}, {q} = {} | curve {} local max of {q} | {:.6}, {q} = {} | {}, {} | {} |",
                    p.what,
                    spec.free,
                    p.parameter,
                    printed_value,
                    k + 1,
                    lambda,
                    fmt_sig(v),
                    rel(lambda, p.parameter),
                    rel(v, printed_value),
                    crossings.join(", ")
                ));
            }
            for (i, (k, (lambda, v, a1, a2))) in all.iter().enumerate() {
                let _ = writeln!(
                    out,
                    "| {} | {:.4} | {} | {} | {} | {} | {} | {} |",
                    k + 1,
                    lambda,
                    fmt_sig(*v),
                    fmt_sig(*a1),
                    fmt_sig(*a2),
                    rel(*lambda, p.parameter),
                    rel(*v, printed_value),
                    if Some(i) == nearest { "yes" } else { "" }
                );
            }
            if all.is_empty() {
                let _ = writeln!(out, "| - | no interior maximum | | | | | | |");
            }
            let _ = writeln!(
                out,
                "\nThe computed curves at the printed {} = {}: {q} = {}.\n",
                spec.free,
                p.parameter,
                if crossings.is_empty() {
                    "no curve passes there".to_owned()
                } else {
                    crossings.join(", ")
                }
            );
        }
        matched
    }

    /// The search paragraph and the table of curves of one run.
    fn curves(&mut self, spec: &RunSpec, run: &RunResult) {
        let out = &mut self.sections;
        let s = &run.stats;
        let o = &run.options;
        let fixed: Vec<String> = spec
            .fixed
            .iter()
            .map(|(n, v)| format!("{n} = {v}"))
            .collect();
        let _ = writeln!(
            out,
            "### `{}` in {} from {} to {}{}\n",
            spec.case.name(),
            spec.free,
            spec.min,
            spec.max,
            if fixed.is_empty() {
                String::new()
            } else {
                format!(" ({})", fixed.join(", "))
            }
        );
        let isolas = run.curves.iter().filter(|c| c.is_closed()).count();
        let _ = writeln!(
            out,
            "Curve search (`continuation::explore`): deflated Newton at {} values of {} (midpoints \
             of equal cells of the range) from {} guesses each (the box centre and pseudo-random \
             points of the box [-{GUESS_BOX}, {GUESS_BOX}]^4 of (p1, q1, p2, q2), seed {}), \
             {} attempts, {} roots; Newton with {} free from the same guesses, {} distinct roots \
             inside the range; {} roots beyond three times the box not continued, {} on a curve \
             already traced (within {} segment lengths), {} duplicate traces, {} failed starts. \
             **{} curve(s) found, {} of them closed (isolas).** Continuation: ds = {}, ds_max = \
             {}, at most {} steps each way.\n",
            s.samples,
            spec.free,
            o.guesses,
            o.seed,
            s.attempts,
            s.roots,
            spec.free,
            s.free_roots,
            s.outside_box,
            s.on_known_curve,
            o.merge_tolerance,
            s.duplicates,
            s.start_failures,
            run.curves.len(),
            isolas,
            o.settings.ds,
            o.settings.ds_max,
            o.settings.max_steps
        );
        let _ = writeln!(
            out,
            "Limits of the search: the guesses are pseudo-random, so a curve far from every \
             guess, or narrower than the sample spacing and missed by the free-parameter \
             Newton, can be missed. The curves are numbered open before closed, each group by \
             its largest a1.\n"
        );
        let _ = writeln!(
            out,
            "| curve | file | points | closed (isola) | seed at {} | {} range | a1 range | a2 range | stop reason |",
            spec.free, spec.free
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|");
        for (k, c) in run.curves.iter().enumerate() {
            let b = &c.branch;
            let range = |f: &dyn Fn(usize) -> f64| {
                (0..b.points.len()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
                    (lo.min(f(i)), hi.max(f(i)))
                })
            };
            let (lo, hi) = range(&|i| b.points[i].parameter);
            let (a1lo, a1hi) = range(&|i| derived(b, i, "a1"));
            let (a2lo, a2hi) = range(&|i| derived(b, i, "a2"));
            let stable = b.points.iter().filter(|p| p.stable).count();
            let _ = writeln!(
                out,
                "| {} | [`{}`]({}) | {} ({} stable) | {} | {:.4} | [{:.4}, {:.4}] | [{}, {}] | [{}, {}] | {} |",
                k + 1,
                c.file,
                c.file,
                b.points.len(),
                stable,
                if c.is_closed() { "yes" } else { "no" },
                c.seed[c.seed.len() - 1],
                lo,
                hi,
                fmt_sig(a1lo),
                fmt_sig(a1hi),
                fmt_sig(a2lo),
                fmt_sig(a2hi),
                b.termination.reason
            );
        }
        let _ = writeln!(out);
    }

    /// The section of one figure.
    fn figure(&mut self, fig: &FigureSpec, runs: &[RunResult], files: &[String]) {
        let _ = writeln!(self.sections, "## {}\n", fig.title);
        let _ = writeln!(self.sections, "Thesis caption: *{}*\n", fig.caption);
        if !files.is_empty() {
            let _ = writeln!(self.sections, "{}\n", figure_markdown(files));
        }
        for (spec, run) in fig.runs.iter().zip(runs) {
            self.counts.push(format!(
                "| {} | `{}` in {} | {} x {} | {} | {} |",
                fig.id,
                spec.case.name(),
                spec.free,
                run.stats.samples,
                run.options.guesses,
                run.curves.len(),
                run.curves.iter().filter(|c| c.is_closed()).count()
            ));
            self.curves(spec, run);
            let mut matched = self.special_points(spec, run, fig.id);
            matched.extend(self.maxima(spec, run, fig.id));
            let extra: Vec<String> = (0..run.curves.len())
                .filter(|k| !matched.contains(k))
                .map(|k| curve_name(k, &run.curves[k]))
                .collect();
            if !extra.is_empty() {
                let _ = writeln!(
                    self.sections,
                    "**More curves than the thesis describes:** {} {} none of the printed points \
                     of this run; the thesis's text does not mention them. They are plotted and \
                     their branch files are written like the others.\n",
                    extra.join(", "),
                    if extra.len() == 1 { "carries" } else { "carry" }
                );
            }
        }
    }
}

/// The report section of the cycle families of one run.
fn cycles_section(out: &mut String, spec: &RunSpec, families: &[CycleFamily], files: &[String]) {
    if families.is_empty() {
        return;
    }
    let free = spec.free;
    let _ = writeln!(
        out,
        "### Limit cycles of `{}` (from its Hopf points)\n\n\
         {}\n\nOrthogonal collocation with NTST = {NTST}, NCOL = 4, mesh adaptation; \
         the family is followed until its period reaches {MAX_PERIOD}.\n\n\
         | from | file | cycles | {free} range | period range | max a1 range | stop reason |\n\
         |---|---|---|---|---|---|---|",
        spec.id,
        figure_markdown(files)
    );
    for f in families {
        let b = &f.branch;
        let range = |get: &dyn Fn(&Point) -> Option<f64>| {
            let values: Vec<f64> = b.points.iter().filter_map(get).collect();
            let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (lo, hi)
        };
        let (plo, phi) = range(&|p| Some(p.parameter));
        let (tlo, thi) = range(&|p| p.period);
        let (alo, ahi) = range(&|p| p.derived.get("max_a1"));
        let _ = writeln!(
            out,
            "| curve {} {} | [`{}`]({}) | {} | [{plo:.6}, {phi:.6}] | [{tlo:.4}, {thi:.4}] | [{alo:.6}, {ahi:.6}] | {} |",
            f.curve,
            f.hopf,
            f.file,
            f.file,
            b.points.len(),
            b.termination.reason,
        );
    }
    for f in families {
        let b = &f.branch;
        let trusted_count = b.points.iter().filter(|p| trusted(p)).count();
        let stable_trusted = b.points.iter().filter(|p| trusted(p) && p.stable).count();
        let last_trusted = b
            .points
            .iter()
            .filter(|p| trusted(p))
            .filter_map(|p| p.period)
            .fold(f64::NAN, f64::max);
        let _ = writeln!(
            out,
            "\nCurve {} {}: the multipliers are accurate (trivial multiplier within \
             {MULTIPLIER_TRUST:e} of 1) on {trusted_count} of {} cycles, up to period \
             {last_trusted:.3}; {stable_trusted} of those are stable. Beyond, the cycles are \
             close to a homoclinic orbit: the non-trivial multiplier nearest 1 and the \
             trivial one are strongly non-normal there (the transfer along the orbit grows \
             with the saddle's unstable eigenvalue), which amplifies the discretisation \
             error of the transfer matrices, and the discrete multipliers (computed to \
             rounding by the periodic QR algorithm) no longer contain 1; stability is not \
             claimed there.",
            f.curve,
            f.hopf,
            b.points.len()
        );
        let specials: Vec<String> = b
            .special_points
            .iter()
            .map(|s| {
                format!(
                    "{} at {free} = {:.8} (T = {:.4})",
                    s.label,
                    s.parameter,
                    s.period.unwrap_or(f64::NAN)
                )
            })
            .collect();
        if !specials.is_empty() {
            let _ = writeln!(out, "Located on the family: {}.", specials.join(", "));
        }
        match &f.check {
            Some(c) => {
                let _ = writeln!(
                    out,
                    "\n**Check by time integration** (Dormand-Prince 5(4), rtol {CHECK_RTOL:e}, of \
                     the slow flow itself, started on the stored orbit of cycle {} at {free} = \
                     {:.8}, {:.0} periods): measured period {:.8} against the collocation period \
                     {:.8} (relative difference {:.1e}, crossing intervals within {:.1e}); the \
                     integrated ranges of p1, q1, p2, q2 over the last {CHECK_RECORD} periods \
                     differ from the cycle's by at most {:.1e}: the computed cycle is an \
                     attracting periodic orbit of the flow.",
                    c.index,
                    c.parameter,
                    c.periods,
                    c.measured_period,
                    c.period,
                    (c.measured_period - c.period) / c.period,
                    c.spread,
                    c.range_error
                );
            }
            None => {
                let _ = writeln!(
                    out,
                    "\nNo stable, accurately computed cycle with a stored orbit to check by \
                     integration."
                );
            }
        }
        if let Some(b) = &f.beyond {
            let _ = writeln!(
                out,
                "\n**Past the end of the family**, at {free} = {:.6} (half the family's range \
                 beyond its last cycle), the slow flow integrated for {} from the last orbit \
                 ends at a1 = {:.6}, a2 = {:.3e}, {}{}.",
                b.parameter,
                b.time,
                b.a1,
                b.a2,
                if b.oscillating {
                    "still oscillating"
                } else {
                    "at rest"
                },
                match b.nearest {
                    Some((k, d)) => format!(", {d:.1e} from the equilibrium of curve {k} there"),
                    None => String::new(),
                }
            );
        }
    }
    let _ = writeln!(
        out,
        "\n**What the cycles mean for the vehicle.** On a cycle of the slow flow the amplitudes \
         and phases of the front and rear responses oscillate with the cycle's period (in the \
         slow time T1 = eps tau, tau = omega1 t), so the body's response is amplitude-modulated \
         (quasi-periodic) instead of a steady harmonic. As the family approaches its end (a \
         homoclinic orbit, where the modulation period grows without bound) the modulation \
         becomes ever slower, and past it the modulated response no longer exists: the motion \
         settles where the integration above ends.\n"
    );
}

/// A figure in Markdown: the SVG as an image, then a link to each file.
pub fn figure_markdown(files: &[String]) -> String {
    let links: Vec<String> = files.iter().map(|f| format!("[{f}]({f})")).collect();
    match files.iter().find(|f| f.ends_with(".svg")) {
        Some(svg) => format!(
            "![{}]({svg})\n\nFigure: {}",
            svg.trim_end_matches(".svg"),
            links.join(", ")
        ),
        None => format!("Figure: {}", links.join(", ")),
    }
}

/// The figure files of the figure with stem `stem`, if it was drawn.
fn files_of(figures: &[Figure], stem: &str) -> Vec<String> {
    figures
        .iter()
        .find(|f| f.stem == stem)
        .map(Figure::file_names)
        .unwrap_or_default()
}

/// The text of `REPORT.md`.
pub fn report(
    density: SeedDensity,
    figs: &[FigureSpec],
    runs: &[Vec<RunResult>],
    figures: &[Figure],
) -> String {
    let mut w = Writer {
        sections: String::new(),
        summary: Vec::new(),
        counts: Vec::new(),
    };
    for (fig, fig_runs) in figs.iter().zip(runs) {
        w.figure(fig, fig_runs, &files_of(figures, fig.id));
        for (spec, run) in fig.runs.iter().zip(fig_runs) {
            let stem = super::cycle_figure_stem(spec);
            cycles_section(
                &mut w.sections,
                spec,
                &run.cycles,
                &files_of(figures, &stem),
            );
            two_parameter_report::section(
                &mut w.sections,
                spec,
                &run.planes,
                &files_of(figures, &super::plane_figure_stem(spec)),
            );
            full_model_report::section(&mut w.sections, spec, &run.full_model);
        }
    }
    let mut report = String::new();
    let _ = writeln!(
        report,
        "# Thesis Chapter 4 figures, regenerated by `bifurcar reproduce`\n\n\
         Slow flows of `problems/halfcar` (corrected equations, Cartesian variables, thesis \
         defaults with the recovered M, I, a, b; see `problems/halfcar/DERIVATION.md`). Every \
         curve below was found by the program from generated seeds (no start point typed in) \
         with `continuation::explore`: deflated Newton from pseudo-random guesses at sample \
         values of the parameter and Newton with the parameter free, every root not on an \
         already traced curve continued both ways. Values marked *printed* are the thesis's \
         numbers, quoted as reference data; every other number is computed here.\n\n\
         Seed density: `{density:?}`. Stability: solid = stable, dashed = unstable in the \
         figures.\n"
    );
    let _ = writeln!(
        report,
        "## Summary\n\nEvery value the thesis prints for figs. 4.3-4.5 (reference data) next to \
         the best-matching computed point; relative differences are (computed - printed) / \
         |printed|. Details and every located point are in the sections below.\n\n\
         | figure | printed quantity | printed | computed at | computed | rel. diff. | computed a1 or a2 \
         at the printed parameter (maxima) |\n\
         |---|---|---|---|---|---|---|"
    );
    for row in &w.summary {
        let _ = writeln!(report, "{row}");
    }
    let _ = writeln!(
        report,
        "\nCurves found (a closed curve is an isola):\n\n\
         | figure | run | samples x guesses | curves | isolas |\n|---|---|---|---|---|"
    );
    for row in &w.counts {
        let _ = writeln!(report, "{row}");
    }
    one_percent_table(&mut report, figs, runs);
    let _ = writeln!(report);
    report.push_str(&w.sections);
    report
}

/// The summary table of how large eps may be before each run's slow-flow points are off by
/// 1% from the equations of motion's (details in the runs' sections).
fn one_percent_table(report: &mut String, figs: &[FigureSpec], runs: &[Vec<RunResult>]) {
    let rows: Vec<String> = figs
        .iter()
        .zip(runs)
        .flat_map(|(fig, fig_runs)| fig.runs.iter().zip(fig_runs).map(move |r| (fig, r)))
        .filter_map(|(fig, (spec, run))| {
            let one = run.full_model.one_percent.as_ref()?;
            let measured = one.measured.map_or("not continued".to_owned(), |m| {
                format!("{:.3}% at {}", 100.0 * m, one.measured_at)
            });
            Some(format!(
                "| {} | `{}` in {} | {:.3e} | {} of {} | {measured} |",
                fig.id,
                spec.case.eom_name(),
                spec.free,
                one.eps,
                one.coordinate,
                one.point,
            ))
        })
        .collect();
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(
        report,
        "
The equations of motion themselves against the slow flows (sections \"Equations \
         of motion\" below): the eps from which the slow flow's limit and Hopf points are off \
         by 1% in the parameter or an amplitude, predicted from the measured first-order \
         errors and then measured by continuing the responses at that eps.\n\n\
         | figure | equations of motion | eps for 1% | first off | measured at that eps |\n\
         |---|---|---|---|---|"
    );
    for row in rows {
        let _ = writeln!(report, "{row}");
    }
}

/// The summary of the curves for scripts and tests (schema [`SUMMARY_SCHEMA`]).
pub fn summary_json(figs: &[FigureSpec], runs: &[Vec<RunResult>]) -> serde_json::Value {
    let mut figures = Vec::new();
    for (fig, fig_runs) in figs.iter().zip(runs) {
        let mut run_list = Vec::new();
        for (spec, run) in fig.runs.iter().zip(fig_runs) {
            let curves: Vec<serde_json::Value> = run
                .curves
                .iter()
                .map(|c| {
                    let specials: Vec<serde_json::Value> = c
                        .branch
                        .special_points
                        .iter()
                        .map(|sp| {
                            serde_json::json!({
                                "kind": sp.kind.code(),
                                "label": sp.label,
                                "parameter": sp.parameter,
                                "a1": sp.derived.get(Amplitude::A1.name()),
                                "a2": sp.derived.get(Amplitude::A2.name()),
                                "residual": sp.residual,
                            })
                        })
                        .collect();
                    serde_json::json!({
                        "file": c.file,
                        "kind": c.kind,
                        "closed": c.is_closed(),
                        "points": c.branch.points.len(),
                        "termination": c.branch.termination.reason,
                        "special_points": specials,
                    })
                })
                .collect();
            let cycles: Vec<serde_json::Value> = run
                .cycles
                .iter()
                .map(|f| {
                    serde_json::json!({
                        "file": f.file,
                        "curve": f.curve,
                        "hopf": f.hopf,
                        "cycles": f.branch.points.len(),
                        "termination": f.branch.termination.reason,
                    })
                })
                .collect();
            run_list.push(serde_json::json!({
                "problem": spec.case.name(),
                "parameter": spec.free,
                "min": spec.min,
                "max": spec.max,
                "samples": run.stats.samples,
                "guesses": run.options.guesses,
                "seeds": run.stats.samples * run.options.guesses,
                "curves": curves,
                "cycle_families": cycles,
                "equations_of_motion": full_model_report::summary(spec, &run.full_model),
                "planes": two_parameter_report::summary(&run.planes),
            }));
        }
        figures.push(serde_json::json!({ "figure": fig.id, "runs": run_list }));
    }
    serde_json::json!({ "schema": SUMMARY_SCHEMA, "figures": figures })
}

#[cfg(test)]
mod tests {
    use super::*;
    use continuation::explore::CurveKind;
    use serde_json::json;

    /// An open curve along `a1 = 1 - (sigma - 0.33)^2` at `sigma = -1, -0.9, ..., 1`.
    fn parabola_curve() -> Curve {
        let points: Vec<serde_json::Value> = (0..=20)
            .map(|k| {
                let sigma = -1.0 + 0.1 * k as f64;
                let a1 = 1.0 - (sigma - 0.33f64).powi(2);
                json!({
                    "index": k, "parameter": sigma, "x": [a1, 0.0, 0.0, 0.0],
                    "derived": {"a1": a1, "a2": 0.0}, "stable": true
                })
            })
            .collect();
        let branch: Branch = serde_json::from_value(json!({
            "schema": "bifurcar.branch/1", "problem": "parabola",
            "variables": ["p1", "q1", "p2", "q2"], "derived": ["a1", "a2"],
            "parameters": {"sigma": 0.0}, "continuation_parameter": "sigma",
            "points": points, "special_points": [],
            "termination": {"reason": "parameter bound reached", "steps": 20}
        }))
        .unwrap();
        Curve {
            branch,
            kind: CurveKind::Open,
            seed: vec![0.0; 5],
            file: String::new(),
        }
    }

    #[test]
    fn the_maximum_is_refined_between_the_computed_points() {
        let curve = parabola_curve();
        let maxima = local_maxima(&curve, "a1");
        assert_eq!(maxima.len(), 1, "{maxima:?}");
        let (parameter, value, a1, _) = maxima[0];
        // The nearest computed point is at 0.3, value 0.9991.
        assert!((parameter - 0.33).abs() < 5e-3, "{parameter}");
        assert!(
            (value - 1.0).abs() < 1e-4 && (a1 - value).abs() < 1e-12,
            "{value}"
        );
    }

    #[test]
    fn values_at_a_parameter_interpolate_the_crossing() {
        let curve = parabola_curve();
        let v = values_at(&curve, 0.33, "a1");
        assert_eq!(v.len(), 1, "{v:?}");
        assert!((v[0] - 1.0).abs() < 5e-3, "{v:?}");
        assert!(values_at(&curve, 2.0, "a1").is_empty());
    }

    #[test]
    fn relative_differences_and_significant_digits() {
        assert_eq!(rel(-58.7400920254, -58.74), "-1.57e-6");
        assert_eq!(rel(1.0, 0.0), "-");
        assert_eq!(fmt_sig(0.0062241), "0.006224");
        assert_eq!(fmt_sig(2.2895e-4), "2.289500e-4");
    }
}
