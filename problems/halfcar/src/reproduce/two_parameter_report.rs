//! The report section of a run's planes ([`super::two_parameter`]): the homoclinic, Hopf
//! and fold curves in the plane of the run's parameter and `F`, their codimension-two
//! points, and the checks of the homoclinic curve against cycle families and the fold curve.

use std::fmt::Write as _;

use continuation::{Branch, SpecialKind};

use super::report::figure_markdown;
use super::thesis::RunSpec;
use super::two_parameter::{
    EndCheck, PlaneCurve, TwoParameter, CHECK_SECOND, HOMOCLINIC_CHECK_NTST, HOMOCLINIC_NTST,
    HOMOCLINIC_STEPS, SECOND,
};

/// The range of the first and second parameters on a plane curve.
fn ranges(branch: &Branch) -> ((f64, f64), (f64, f64)) {
    let mut first = (f64::INFINITY, f64::NEG_INFINITY);
    let mut second = first;
    for p in &branch.points {
        first = (first.0.min(p.parameter), first.1.max(p.parameter));
        if let Some(v) = p.parameters.as_ref().and_then(|v| v.get(SECOND)) {
            second = (second.0.min(v), second.1.max(v));
        }
    }
    (first, second)
}

/// A located point's second parameter (NaN when missing).
fn second_of(sp: &continuation::SpecialPoint) -> f64 {
    sp.parameters
        .as_ref()
        .and_then(|v| v.get(SECOND))
        .unwrap_or(f64::NAN)
}

/// One row of the table of curves.
fn curve_row(out: &mut String, c: &PlaneCurve) {
    let ((a, b), (lo, hi)) = ranges(&c.branch);
    let labels: Vec<&str> = c
        .branch
        .special_points
        .iter()
        .filter(|s| s.kind != SpecialKind::UZ)
        .map(|s| s.label.as_str())
        .collect();
    let _ = writeln!(
        out,
        "| {} | {} | [`{}`]({}) | {} | [{a:.6}, {b:.6}] | [{lo:.6}, {hi:.6}] | {} | {} |",
        c.kind,
        c.from,
        c.file,
        c.file,
        c.branch.points.len(),
        if labels.is_empty() {
            "-".to_owned()
        } else {
            labels.join(", ")
        },
        c.branch.termination.reason
    );
}

/// The sentence of a check of the homoclinic parameter against a family's end.
fn end_sentence(free: &str, c: &EndCheck, how: &str) -> String {
    format!(
        "at {SECOND} = {}, {how}the family of {} cycles from the Hopf point at {free} = \
         {:.10} ends with period {:.4} at {free} = {:.10}; the homoclinic curve passes \
         {free} = {:.10} there (difference {:.1e}).",
        c.second,
        c.cycles,
        c.hopf,
        c.period,
        c.family_end,
        c.homoclinic,
        c.family_end - c.homoclinic
    )
}

/// Appends the section of the planes of `spec` (nothing without planes).
pub fn section(out: &mut String, spec: &RunSpec, planes: &[TwoParameter], files: &[String]) {
    if planes.is_empty() {
        return;
    }
    let free = spec.free;
    let _ = writeln!(
        out,
        "### The homoclinic orbit of `{}` in ({free}, {SECOND}), with the Hopf and fold curves\n\n\
         {}\n\nThe homoclinic orbit that ends a cycle family, continued from the family's last \
         cycle in {free} and {SECOND} (truncated interval with projection boundary conditions, \
         `continuation::continue_homoclinic`, NTST = {HOMOCLINIC_NTST}, NCOL = 4, at most \
         {HOMOCLINIC_STEPS} steps each way), the \
         Hopf curve through the family's Hopf point and the fold curves through the limit \
         points of its equilibrium curve (minimally augmented systems), all for {SECOND} in \
         [0, 10]. The amplitude-modulated response (the cycles) exists between the Hopf \
         curve and the homoclinic curve; crossing the homoclinic curve, it disappears with a \
         jump.\n\n\
         | curve | from | file | points | {free} range | {SECOND} range | located | stop reason |\n\
         |---|---|---|---|---|---|---|---|",
        spec.id,
        figure_markdown(files)
    );
    for plane in planes {
        curve_row(out, &plane.homoclinic);
        if let Some(h) = &plane.from_bogdanov_takens {
            curve_row(out, h);
        }
        if let Some(h) = &plane.hopf {
            curve_row(out, h);
        }
        for f in &plane.folds {
            curve_row(out, f);
        }
    }
    let _ = writeln!(
        out,
        "\n| curve | point | {free} | {SECOND} | what |\n|---|---|---|---|---|"
    );
    for plane in planes {
        for c in plane.curves() {
            for sp in c
                .branch
                .special_points
                .iter()
                .filter(|s| s.kind != SpecialKind::UZ)
            {
                let what = match sp.kind {
                    kind if kind.is_neutral_saddle() => format!(
                        "saddle quantity {:.1e}; saddle eigenvalues {}",
                        sp.derived.get("saddle_quantity").unwrap_or(f64::NAN),
                        eigenvalue_list(&sp.eigenvalues)
                    ),
                    _ => sp
                        .normal_form
                        .0
                        .iter()
                        .map(|(k, v)| format!("{k} = {v:.6e}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                };
                let _ = writeln!(
                    out,
                    "| {} from {} | {} | {:.10} | {:.10} | {what} |",
                    c.kind,
                    c.from,
                    sp.label,
                    sp.parameter,
                    second_of(sp)
                );
            }
        }
    }
    for plane in planes {
        let _ = writeln!(
            out,
            "\n**Checks of the homoclinic curve by other computations:**\n"
        );
        match &plane.family_end {
            Some(c) => {
                let _ = writeln!(out, "- {}", end_sentence(free, c, ""));
            }
            None => {
                let _ = writeln!(
                    out,
                    "- the homoclinic curve has no point at the run's {SECOND} = {}.",
                    plane.second_value
                );
            }
        }
        match &plane.second_family {
            Some(c) => {
                let _ = writeln!(
                    out,
                    "- {}",
                    end_sentence(free, c, "traced afresh from the Hopf curve's point there, ")
                );
            }
            None => {
                let _ = writeln!(
                    out,
                    "- no family could be traced at {SECOND} = {CHECK_SECOND} from the Hopf \
                     curve (the Hopf or the homoclinic curve does not reach it)."
                );
            }
        }
        if let Some(s) = &plane.saddle_node {
            let _ = writeln!(
                out,
                "- the homoclinic curve ends where its saddle loses hyperbolicity, at {free} = \
                 {:.10}, {SECOND} = {:.10} (smallest |eigenvalue| {:.2e}): a saddle-node of \
                 the equilibria. The fold curve at that {SECOND} lies at {free} = {:.10} \
                 (difference {:.1e}).",
                s.homoclinic,
                s.second,
                s.smallest_eigenvalue,
                s.fold,
                s.homoclinic - s.fold
            );
        }
        if let (Some(bt), Some((a, b))) = (&plane.from_bogdanov_takens, plane.two_starts) {
            let _ = writeln!(
                out,
                "- from {} (through the cycles of a Hopf point at {SECOND} = {:.6}, a \
                 truncation interval 2T = {:.4} instead of {:.4}), the homoclinic curve passes \
                 {free} = {b:.10} at {SECOND} = {CHECK_SECOND}, the curve from the family \
                 {a:.10} (difference {:.1e}).",
                bt.from,
                start_second(&bt.branch),
                truncation(&bt.branch),
                truncation(&plane.homoclinic.branch),
                b - a
            );
        }
        for (label, fine, coarse) in mesh_pairs(plane) {
            let _ = writeln!(
                out,
                "- discretisation: on {HOMOCLINIC_CHECK_NTST} mesh intervals instead of \
                 {HOMOCLINIC_NTST}, {label} lies at {free} = {:.10}, {SECOND} = {:.10} \
                 (differences {:.1e}, {:.1e}).",
                coarse.0,
                coarse.1,
                coarse.0 - fine.0,
                coarse.1 - fine.1
            );
        }
        let bt: Vec<String> = plane
            .curves()
            .flat_map(|c| {
                c.branch
                    .special_points
                    .iter()
                    .filter(|s| s.kind == SpecialKind::BT)
                    .map(move |s| {
                        format!(
                            "{} curve: ({:.10}, {:.10})",
                            c.kind,
                            s.parameter,
                            second_of(s)
                        )
                    })
            })
            .collect();
        if !bt.is_empty() {
            let _ = writeln!(
                out,
                "- Bogdanov-Takens points, located on each curve by its own test function: {}.",
                bt.join("; ")
            );
        }
        let h = &plane.homoclinic.branch;
        for end in &h.termination.ends {
            let point = match end.side {
                continuation::termination::Side::Backward => h.points.first(),
                continuation::termination::Side::Forward => h.points.last(),
            };
            let Some(p) = point else { continue };
            let _ = writeln!(
                out,
                "- the homoclinic curve's {} end: {free} = {:.10}, {SECOND} = {:.10}, saddle \
                 quantity {:.4}, ends {:.2e} from the saddle; {}.",
                match end.side {
                    continuation::termination::Side::Backward => "backward",
                    continuation::termination::Side::Forward => "forward",
                },
                p.parameter,
                p.parameters
                    .as_ref()
                    .and_then(|v| v.get(SECOND))
                    .unwrap_or(f64::NAN),
                p.derived.get("saddle_quantity").unwrap_or(f64::NAN),
                p.derived.get("end_distance").unwrap_or(f64::NAN),
                end.stop
            );
        }
    }
    let _ = writeln!(
        out,
        "\nThe saddle quantity is the leading unstable and the leading stable eigenvalues' real \
         parts added; its zeros are labelled as HomCont names them: NSS (both leading \
         eigenvalues real), NSF (a neutral saddle-focus: one of them a complex pair), NFF (both \
         complex). The cycle born from the \
         homoclinic orbit (the long-period end of the family) is stable only where the saddle \
         quantity is negative; where it is positive at a saddle-focus (Shil'nikov's case) \
         infinitely many saddle cycles lie near the orbit.\n"
    );
}

/// The truncation interval `2T` a homoclinic branch records.
fn truncation(branch: &Branch) -> f64 {
    branch.settings["truncation_time"]
        .as_f64()
        .unwrap_or(f64::NAN)
}

/// The second parameter at the start of a homoclinic curve traced both ways: the point
/// where the backward run ends and the forward run begins.
fn start_second(branch: &Branch) -> f64 {
    let backward = branch
        .termination
        .ends
        .iter()
        .find(|e| e.side == continuation::termination::Side::Backward)
        .map_or(0, |e| e.steps);
    branch
        .points
        .get(backward)
        .and_then(|p| p.parameters.as_ref()?.get(SECOND))
        .unwrap_or(f64::NAN)
}

/// A located point's label with its `(first, second)` parameters on the fine and on the
/// coarse mesh.
type MeshPair = (String, (f64, f64), (f64, f64));

/// Each neutral saddle of the homoclinic curve with the nearest one of the coarser curve.
fn mesh_pairs(plane: &TwoParameter) -> Vec<MeshPair> {
    let Some(coarse) = &plane.coarse else {
        return Vec::new();
    };
    let at = |s: &continuation::SpecialPoint| (s.parameter, second_of(s));
    let nss = |b: &Branch| -> Vec<(String, (f64, f64))> {
        b.special_points
            .iter()
            .filter(|s| s.kind.is_neutral_saddle())
            .map(|s| (s.label.clone(), at(s)))
            .collect()
    };
    let others = nss(coarse);
    nss(&plane.homoclinic.branch)
        .into_iter()
        .filter_map(|(label, fine)| {
            let distance = |p: &(f64, f64)| (p.0 - fine.0).hypot(p.1 - fine.1);
            let nearest = others
                .iter()
                .map(|(_, p)| *p)
                .min_by(|a, b| distance(a).total_cmp(&distance(b)))?;
            Some((label, fine, nearest))
        })
        .collect()
}

/// Eigenvalues as `a +- bi` (one entry per complex pair) and `a`.
fn eigenvalue_list(eigenvalues: &[[f64; 2]]) -> String {
    eigenvalues
        .iter()
        .filter(|l| l[1] >= 0.0)
        .map(|l| {
            if l[1] > 0.0 {
                format!("{:.4} +- {:.4}i", l[0], l[1])
            } else {
                format!("{:.4}", l[0])
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// A check of the homoclinic parameter against a family's end, for `summary.json`.
fn end_json(c: &EndCheck) -> serde_json::Value {
    serde_json::json!({
        "second": c.second,
        "homoclinic": c.homoclinic,
        "family_end": c.family_end,
        "period": c.period,
        "difference": c.family_end - c.homoclinic,
    })
}

/// The `summary.json` entry of a run's planes: each curve's file, located points and stop
/// reason, and the checks.
pub fn summary(planes: &[TwoParameter]) -> serde_json::Value {
    let planes: Vec<serde_json::Value> = planes
        .iter()
        .map(|plane| {
            let curves: Vec<serde_json::Value> = plane
                .curves()
                .map(|c| {
                    let located: Vec<serde_json::Value> = c
                        .branch
                        .special_points
                        .iter()
                        .filter(|s| s.kind != SpecialKind::UZ)
                        .map(|s| {
                            serde_json::json!({
                                "label": s.label,
                                "first": s.parameter,
                                "second": second_of(s),
                            })
                        })
                        .collect();
                    serde_json::json!({
                        "kind": c.kind.to_string(),
                        "file": c.file,
                        "points": c.branch.points.len(),
                        "located": located,
                        "termination": c.branch.termination.reason,
                    })
                })
                .collect();
            let mesh: Vec<serde_json::Value> = mesh_pairs(plane)
                .into_iter()
                .map(|(label, fine, coarse)| {
                    serde_json::json!({
                        "label": label,
                        "first": fine.0,
                        "second": fine.1,
                        "coarse_first": coarse.0,
                        "coarse_second": coarse.1,
                    })
                })
                .collect();
            serde_json::json!({
                "second": SECOND,
                "curves": curves,
                "family_end": plane.family_end.as_ref().map(end_json),
                "second_family": plane.second_family.as_ref().map(end_json),
                "saddle_node": plane.saddle_node.as_ref().map(|s| serde_json::json!({
                    "second": s.second,
                    "homoclinic": s.homoclinic,
                    "fold": s.fold,
                    "difference": s.homoclinic - s.fold,
                })),
                "mesh_check": mesh,
                "two_starts": plane.two_starts.map(|(a, b)| serde_json::json!({
                    "from_family": a,
                    "from_bogdanov_takens": b,
                    "difference": b - a,
                })),
                "coarse_ntst": HOMOCLINIC_CHECK_NTST,
            })
        })
        .collect();
    serde_json::Value::Array(planes)
}
