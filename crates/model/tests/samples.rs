//! Each model file under `problems/models/` agrees with its native twin in
//! `problems/samples`: names, defaults, start, right-hand side, Jacobian (dual numbers) and
//! second derivatives (hyper-dual numbers) at random points.

use std::path::Path;

use continuation::DynProblem;
use model::ModelProblem;
use num_dual::{Dual64, HyperDual64};
use proptest::prelude::*;

fn load(file: &str) -> ModelProblem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems/models")
        .join(file);
    ModelProblem::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn twins() -> Vec<(ModelProblem, Box<dyn DynProblem>)> {
    vec![
        (load("duffing.toml"), Box::new(samples::Duffing::default())),
        (load("cusp.toml"), Box::new(samples::Cusp::default())),
        (
            load("pitchfork.toml"),
            Box::new(samples::Pitchfork::new(false)),
        ),
        (
            load("transcritical.toml"),
            Box::new(samples::Transcritical::default()),
        ),
        (
            load("brusselator.toml"),
            Box::new(samples::Brusselator::default()),
        ),
    ]
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn names_defaults_and_start_agree() {
    for (model, native) in twins() {
        let (m, n) = (model.info(), native.info());
        assert_eq!(m.variables, n.variables, "{}", n.name);
        assert_eq!(m.derived, n.derived, "{}", n.name);
        assert_eq!(m.start, n.start, "{}", n.name);
        let mp: Vec<_> = m.parameters.iter().map(|p| (&p.name, p.default)).collect();
        let np: Vec<_> = n.parameters.iter().map(|p| (&p.name, p.default)).collect();
        assert_eq!(mp, np, "{}", n.name);
    }
}

/// Compares values, every column of the Jacobian f_x and f_p, and one second
/// directional derivative, at state `x` and parameters `p` (scaled from `u` in [-2, 2]).
fn compare(model: &ModelProblem, native: &dyn DynProblem, u: &[f64]) {
    let info = native.info();
    let (n, m) = (info.dim(), info.parameters.len());
    let x: Vec<f64> = u[..n].to_vec();
    // Keep Brusselator's A away from 0 is not needed for the rhs; any value works.
    let p: Vec<f64> = u[n..n + m].to_vec();
    let (mut fm, mut fn_) = (vec![0.0; n], vec![0.0; n]);
    model.rhs_f64(&x, &p, &mut fm);
    native.rhs_f64(&x, &p, &mut fn_);
    for i in 0..n {
        assert!(
            close(fm[i], fn_[i]),
            "{}: f[{i}] {} vs {}",
            info.name,
            fm[i],
            fn_[i]
        );
    }
    // First derivatives in every state and parameter direction.
    for dir in 0..n + m {
        let xd: Vec<Dual64> = (0..n)
            .map(|i| Dual64::new(x[i], if i == dir { 1.0 } else { 0.0 }))
            .collect();
        let pd: Vec<Dual64> = (0..m)
            .map(|i| Dual64::new(p[i], if n + i == dir { 1.0 } else { 0.0 }))
            .collect();
        let (mut dm, mut dn) = (vec![Dual64::from(0.0); n], vec![Dual64::from(0.0); n]);
        model.rhs_dual(&xd, &pd, &mut dm);
        native.rhs_dual(&xd, &pd, &mut dn);
        for i in 0..n {
            assert!(
                close(dm[i].eps, dn[i].eps),
                "{}: df[{i}]/d{dir} {} vs {}",
                info.name,
                dm[i].eps,
                dn[i].eps
            );
        }
    }
    // A mixed second derivative along (1, 0, ...) and (0, ..., 1) of the state.
    let xh: Vec<HyperDual64> = (0..n)
        .map(|i| HyperDual64::new(x[i], f64::from(i == 0), f64::from(i == n - 1), 0.0))
        .collect();
    let ph: Vec<HyperDual64> = p.iter().map(|&v| HyperDual64::from(v)).collect();
    let (mut hm, mut hn) = (
        vec![HyperDual64::from(0.0); n],
        vec![HyperDual64::from(0.0); n],
    );
    model.rhs_hyperdual(&xh, &ph, &mut hm);
    native.rhs_hyperdual(&xh, &ph, &mut hn);
    for i in 0..n {
        assert!(
            close(hm[i].eps1eps2, hn[i].eps1eps2),
            "{}: d2f[{i}]",
            info.name
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn rhs_and_derivatives_agree_at_random_points(u in proptest::collection::vec(-2.0f64..2.0, 6)) {
        for (model, native) in twins() {
            compare(&model, native.as_ref(), &u);
        }
    }
}

#[test]
fn derived_quantities_agree() {
    let model = load("duffing.toml");
    let native = samples::Duffing::default();
    let p = native.info().default_parameters();
    for x in [[0.3, -0.4], [0.0, 0.0], [-1.5, 2.0]] {
        let (mut a, mut b) = ([0.0], [0.0]);
        model.derived(&x, &p, &mut a);
        native.derived(&x, &p, &mut b);
        assert!(close(a[0], b[0]), "{} vs {}", a[0], b[0]);
    }
}

/// Runs the engine on a problem with its defaults, `free` in `[min, max]`.
fn branch(problem: &dyn DynProblem, free: &str, min: f64, max: f64) -> continuation::Branch {
    let info = problem.info();
    let settings = continuation::Settings {
        param_min: min,
        param_max: max,
        ..continuation::Settings::default()
    };
    let free = info.parameter_index(free).unwrap();
    continuation::continue_branch(
        problem,
        &info.default_parameters(),
        free,
        &info.start,
        &settings,
    )
    .unwrap_or_else(|e| panic!("{}: {e}", info.name))
}

#[test]
fn the_engine_finds_the_same_special_points() {
    let runs = [
        ("sigma", -1.0, 3.0),
        ("mu", -1.0, 1.0),
        ("mu", -1.0, 1.0),
        ("mu", -1.0, 1.0),
        ("B", 1.0, 3.0),
    ];
    let mut total = 0;
    for ((model, native), (free, min, max)) in twins().into_iter().zip(runs) {
        let name = native.info().name.clone();
        let (bm, bn) = (
            branch(&model, free, min, max),
            branch(native.as_ref(), free, min, max),
        );
        let labels = |b: &continuation::Branch| -> Vec<String> {
            b.special_points.iter().map(|s| s.label.clone()).collect()
        };
        assert_eq!(labels(&bm), labels(&bn), "{name}");
        for (sm, sn) in bm.special_points.iter().zip(&bn.special_points) {
            let near = |a: f64, b: f64| (a - b).abs() <= 1e-7 * (1.0 + b.abs());
            assert!(
                near(sm.parameter, sn.parameter),
                "{name} {}: {} vs {}",
                sn.label,
                sm.parameter,
                sn.parameter
            );
            for (a, b) in sm.x.iter().zip(&sn.x) {
                assert!(near(*a, *b), "{name} {}: x {a} vs {b}", sn.label);
            }
            for ((ka, a), (kb, b)) in sm.normal_form.0.iter().zip(&sn.normal_form.0) {
                assert_eq!(ka, kb);
                assert!(
                    (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
                    "{name} {}: {ka} {a} vs {b}",
                    sn.label
                );
            }
        }
        total += bn.special_points.len();
    }
    // Duffing's two folds, the cusp's two, the branch points and the Hopf point at least.
    assert!(total >= 6, "{total} special points");
}
