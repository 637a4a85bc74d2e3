//! The three slow flows against golden values from a derivation independent of this
//! project (`tests/data/halfcar-slow-flow-vectors.json`): for each case the coefficients
//! `B1..B14` of a physical parameter set, and at six points the right-hand side and its
//! Jacobian. Whatever moves or rewrites the slow-flow code must keep these.

use halfcar::{slow_flow, Case, Coefficients, PHYSICAL};
use num_dual::Dual64;
use serde_json::Value;

/// Largest relative difference accepted (the derivations agree to about 1e-15).
const TOLERANCE: f64 = 1e-12;

fn golden() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/halfcar-slow-flow-vectors.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).expect("the golden file reads"))
        .expect("the golden file is JSON")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// The 14 physical parameters of a golden parameter set, in [`PHYSICAL`] order (front and
/// rear suspensions equal).
fn physical(set: &Value) -> Vec<f64> {
    let g = |key: &str| set[key].as_f64().unwrap_or_else(|| panic!("no {key}"));
    assert_eq!(set["front_equals_rear_damper"], true);
    let (k1, k2, c1, c2) = (
        g("K1_N_per_m"),
        g("K2_N_per_m3"),
        g("C1_Ns_per_m"),
        g("C2_Ns3_per_m3"),
    );
    let q = vec![
        g("M_kg"),
        g("I_kgm2"),
        g("a_m"),
        g("b_m"),
        k1,
        k1,
        k2,
        k2,
        c1,
        c1,
        c2,
        c2,
        g("F"),
        g("phi_rad"),
    ];
    assert_eq!(q.len(), PHYSICAL.len());
    q
}

fn assert_close(what: &str, computed: f64, golden: f64) {
    let scale = golden.abs().max(1.0);
    assert!(
        (computed - golden).abs() <= TOLERANCE * scale,
        "{what}: computed {computed:e}, golden {golden:e}"
    );
}

/// Checks one case: its coefficients and, at every golden point, `f` and `df/dx` (by dual
/// numbers through the same `slow_flow`).
fn check(key: &str, case: Case) {
    let g = golden();
    let set = &g["parameter_sets"][key];
    let data = &g["cases"][key];
    let q = physical(set);
    let c = Coefficients::from_physical(&q);
    for (k, b) in numbers(&set["B"]).into_iter().enumerate() {
        assert_close(&format!("{key} B{}", k + 1), c.b[k + 1], b);
    }
    let eps = set["eps"].as_f64().unwrap();
    let vectors = data["vectors"].as_array().unwrap();
    assert_eq!(vectors.len(), 6, "{key}");
    for (i, v) in vectors.iter().enumerate() {
        let x = numbers(&v["x_cart"]);
        let mut p = numbers(&v["params"]);
        assert_eq!(p.len(), case.detunings());
        p.extend(&q);
        p.push(eps);
        assert_eq!(p.len(), case.n_parameters());
        let mut f = [0.0; 4];
        slow_flow(case, &x, &p, &mut f);
        for (row, golden) in numbers(&v["rhs_cart"]).into_iter().enumerate() {
            assert_close(&format!("{key} point {i} f{row}"), f[row], golden);
        }
        let pd: Vec<Dual64> = p.iter().map(|&v| Dual64::from(v)).collect();
        // Column `col` of the Jacobian: the dual parts of f with x[col] seeded.
        let columns: Vec<[Dual64; 4]> = (0..4)
            .map(|col| {
                let xd: Vec<Dual64> = (0..4)
                    .map(|j| Dual64::new(x[j], if j == col { 1.0 } else { 0.0 }))
                    .collect();
                let mut fd = [Dual64::from(0.0); 4];
                slow_flow(case, &xd, &pd, &mut fd);
                fd
            })
            .collect();
        for (row, golden_row) in v["jac_cart"].as_array().unwrap().iter().enumerate() {
            for (col, golden) in numbers(golden_row).into_iter().enumerate() {
                assert_close(
                    &format!("{key} point {i} df{row}/dx{col}"),
                    columns[col][row].eps,
                    golden,
                );
            }
        }
    }
}

#[test]
fn primary_resonance_with_one_to_one_internal_resonance() {
    check("11", Case::OneToOne);
}

#[test]
fn primary_resonance_with_one_to_three_internal_resonance() {
    check("13p", Case::OneToThreePrimary);
}

#[test]
fn superharmonic_resonance_with_one_to_three_internal_resonance() {
    check("13s", Case::OneToThreeSuperharmonic);
}
