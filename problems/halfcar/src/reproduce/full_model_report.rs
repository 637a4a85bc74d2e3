//! The report section and the `summary.json` entry of the equations of motion's responses
//! of one run ([`super::full_model`]): the responses traced, each slow-flow limit and Hopf
//! point beside its counterparts at each eps with the measured orders, what the Hopf point
//! becomes, and the eps at which the thesis's points are off by 1%.

use std::fmt::Write as _;

use continuation::SpecialKind;

use super::full_model::{
    coordinate_name, Convergence, FullModel, Matched, NCOL, NTST, ONE_PERCENT,
};
use super::thesis::RunSpec;

/// `value` with 10 significant digits in the parameter, 6 in amplitudes.
fn coordinate(c: usize, value: f64) -> String {
    if c == 0 {
        format!("{value:.10}")
    } else if value.abs() >= 1e-3 {
        format!("{value:.6}")
    } else {
        format!("{value:.6e}")
    }
}

/// An optional order as text.
fn order(o: Option<f64>) -> String {
    o.map_or("-".into(), |o| format!("{o:.3}"))
}

/// The counts of the special points of kind `kind` on a branch.
fn count(branch: &continuation::Branch, kind: SpecialKind) -> usize {
    branch
        .special_points
        .iter()
        .filter(|sp| sp.kind == kind)
        .count()
}

/// The rows of one slow-flow point: the slow flow's, then each eps's counterpart with
/// its differences and the orders of the differences between it and the eps before.
fn convergence_rows(out: &mut String, eps: &[f64], p: &Convergence) {
    let freq = |f: Option<f64>| f.map_or(String::new(), |f| format!("{f:.6}"));
    let _ = writeln!(
        out,
        "| curve {} {} | slow flow | | {} | {} | {} | {} | | | | |",
        p.curve,
        p.label,
        coordinate(0, p.slow[0]),
        coordinate(1, p.slow[1]),
        coordinate(2, p.slow[2]),
        freq(p.slow_frequency),
    );
    let orders: Vec<Vec<Option<f64>>> = (0..3).map(|c| p.orders(c)).collect();
    let frequency_orders = p.frequency_orders();
    for (k, (e, m)) in eps.iter().zip(&p.full).enumerate() {
        let Some(Matched {
            label,
            at,
            slow_frequency,
        }) = m
        else {
            let _ = writeln!(out, "| | eps = {e:e} | none found | | | | | | | | |");
            continue;
        };
        let at_order = |c: usize| {
            if k == 0 {
                String::new()
            } else {
                order(orders[c][k - 1])
            }
        };
        let frequency_order = if k == 0 {
            String::new()
        } else {
            order(frequency_orders.get(k - 1).copied().flatten())
        };
        let _ = writeln!(
            out,
            "| | eps = {e:e} | {label} | {} | {} | {} | {} | {} | {} | {} | {} |",
            coordinate(0, at[0]),
            coordinate(1, at[1]),
            coordinate(2, at[2]),
            freq(*slow_frequency),
            at_order(0),
            at_order(1),
            at_order(2),
            frequency_order,
        );
    }
}

/// What the slow flow's Hopf points become in the equations of motion.
fn torus_paragraph(out: &mut String, spec: &RunSpec, full: &FullModel) {
    let free = spec.free;
    for p in full.points.iter().filter(|p| p.kind == SpecialKind::H) {
        let found: Vec<(f64, &Matched)> = full
            .eps
            .iter()
            .zip(&p.full)
            .filter_map(|(e, m)| Some((*e, m.as_ref()?)))
            .collect();
        let Some(&(eps, last)) = found.last() else {
            let _ = writeln!(
                out,
                "**Hopf point curve {} {}** ({free} = {:.4}): no torus point of the responses \
                 was found near it at any eps of the ladder.\n",
                p.curve, p.label, p.slow[0]
            );
            continue;
        };
        let _ =
            writeln!(
            out,
            "**What the Hopf point curve {curve} {label} ({free} = {slow:.4}, frequency {freq} \
             in the slow time) is in the equations of motion.** The response through it \
             loses stability at a torus (Neimark-Sacker) point: at eps = {eps:e} it is \
             {ns} at {free} = {at:.6}, where a pair of Floquet multipliers crosses the unit \
             circle at angle theta; theta / (eps T), T the forcing period, is {omega} in the \
             slow time, and both it and the torus point's {free} converge to the slow flow's \
             Hopf point with the orders in the table. The limit cycles of the slow flow born \
             at {label} are, in the equations of motion, quasi-periodic responses on the \
             invariant torus born there: the front and rear responses at the forcing \
             frequency with amplitudes and phases modulated at eps times the cycle's \
             frequency. The slow flow's family ends at a homoclinic orbit to a saddle; the \
             saddle is a periodic response of saddle type of the equations of motion, so the \
             torus is expected to end at a homoclinic connection of that response (not \
             computed here).\n",
            curve = p.curve,
            label = p.label,
            slow = p.slow[0],
            freq = p.slow_frequency.map_or("-".into(), |f| format!("{f:.6}")),
            ns = last.label,
            at = last.at[0],
            omega = last.slow_frequency.map_or("-".into(), |f| format!("{f:.6}")),
        );
    }
}

/// The report section of the equations of motion's responses of run `spec`.
pub fn section(out: &mut String, spec: &RunSpec, full: &FullModel) {
    if full.responses.is_empty() && full.failures.is_empty() {
        return;
    }
    let free = spec.free;
    let eps = &full.eps;
    let _ = writeln!(
        out,
        "### Equations of motion of `{}` in {free}\n\n\
         The periodic response of the eps-ordered equations of motion (`{}`) themselves, for \
         each open curve and each isola carrying a printed point: started from the \
         leading-order response of a point of the slow-flow curve (the one farthest in {free} \
         from its limit and Hopf points), corrected by Newton and continued both ways over \
         the run's range by orthogonal collocation (NTST = {NTST}, NCOL = {NCOL}, a fixed \
         mesh), with Floquet multipliers, folds (LPC), period doublings (PD) and torus points \
         (NS), at eps = {:e}, {:e}, {:e}. The figure draws the responses at eps = {:e} in \
         black (stable solid, unstable dashed).\n\n\
         | curve | eps | start (point, {free}) | file | points | LPC | PD | NS | stop reason |\n\
         |---|---|---|---|---|---|---|---|---|",
        spec.id,
        spec.case.eom_name(),
        eps[0],
        eps[1],
        eps[2],
        eps[2],
    );
    for r in &full.responses {
        let file = r
            .file
            .as_ref()
            .map_or(String::new(), |f| format!("[`{f}`]({f})"));
        let b = &r.branch;
        let _ = writeln!(
            out,
            "| {} | {:e} | {}, {:.4} | {file} | {} | {} | {} | {} | {} |",
            r.curve,
            r.eps,
            r.start,
            r.start_parameter,
            b.points.len(),
            count(b, SpecialKind::LPC),
            count(b, SpecialKind::PD),
            count(b, SpecialKind::NS),
            b.termination.reason,
        );
    }
    for f in &full.failures {
        let _ = writeln!(
            out,
            "| {} | {:e} | not started: {} | | | | | | |",
            f.curve, f.eps, f.error
        );
    }
    let _ = writeln!(out);
    if full.points.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "Each limit point (LP) of the slow flow against the nearest fold (LPC) of the \
         responses, each Hopf point (H) against the nearest torus point (NS); orders are \
         log2(e(2 eps) / e(eps)) of the distances e from the slow flow's value, between each \
         eps and the one before (1 for a first-order approximation). For torus points the \
         frequency is theta / (eps T).\n\n\
         | point | at | label | {free} | a1 | a2 | frequency | order {free} | order a1 | order a2 | order frequency |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    for p in &full.points {
        convergence_rows(out, eps, p);
    }
    let _ = writeln!(out);
    torus_paragraph(out, spec, full);
    if let Some(one) = &full.one_percent {
        let measured = one.measured.map_or(
            "the responses could not be continued at that eps".to_owned(),
            |m| format!("measured there: {:.3}% at {}", 100.0 * m, one.measured_at),
        );
        let _ = writeln!(
            out,
            "**How large eps may be.** The thesis's curves (the slow flow) are off by \
             {pct}% in one of {free}, a1, a2 at one of the points above from about eps = \
             {eps:.3e}: predicted from the relative difference at eps = {small:e} and the order \
             between the two smallest eps, first reached by {coordinate} at {point}; {measured}.\n",
            pct = 100.0 * ONE_PERCENT,
            eps = one.eps,
            small = full.eps[0],
            coordinate = one.coordinate,
            point = one.point,
        );
    }
}

/// The `summary.json` entry of the responses of run `spec`.
pub fn summary(spec: &RunSpec, full: &FullModel) -> serde_json::Value {
    let responses: Vec<serde_json::Value> = full
        .responses
        .iter()
        .map(|r| {
            serde_json::json!({
                "curve": r.curve,
                "eps": r.eps,
                "start": r.start,
                "start_parameter": r.start_parameter,
                "file": r.file,
                "points": r.branch.points.len(),
                "termination": r.branch.termination.reason,
            })
        })
        .collect();
    let points: Vec<serde_json::Value> = full
        .points
        .iter()
        .map(|p| {
            let full_points: Vec<serde_json::Value> = p
                .full
                .iter()
                .map(|m| match m {
                    Some(m) => serde_json::json!({
                        "label": m.label,
                        "parameter": m.at[0],
                        "a1": m.at[1],
                        "a2": m.at[2],
                        "slow_frequency": m.slow_frequency,
                    }),
                    None => serde_json::Value::Null,
                })
                .collect();
            let orders: serde_json::Map<String, serde_json::Value> = (0..3)
                .map(|c| {
                    (
                        coordinate_name(spec, c).to_owned(),
                        serde_json::json!(p.orders(c)),
                    )
                })
                .collect();
            serde_json::json!({
                "curve": p.curve,
                "label": p.label,
                "kind": p.kind.code(),
                "parameter": p.slow[0],
                "a1": p.slow[1],
                "a2": p.slow[2],
                "frequency": p.slow_frequency,
                "full_model": full_points,
                "orders": orders,
                "frequency_orders": p.frequency_orders(),
            })
        })
        .collect();
    let one_percent = full.one_percent.as_ref().map(|o| {
        serde_json::json!({
            "eps": o.eps,
            "point": o.point,
            "coordinate": o.coordinate,
            "measured": o.measured,
            "measured_at": o.measured_at,
        })
    });
    let failures: Vec<serde_json::Value> = full
        .failures
        .iter()
        .map(|f| serde_json::json!({"curve": f.curve, "eps": f.eps, "error": f.error}))
        .collect();
    serde_json::json!({
        "problem": spec.case.eom_name(),
        "eps": full.eps,
        "responses": responses,
        "not_started": failures,
        "points": points,
        "one_percent": one_percent,
    })
}
