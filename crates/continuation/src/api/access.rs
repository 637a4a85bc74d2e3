//! A branch's contents by name: the values of a quantity along it, its special points by
//! label or kind, a quantity at a special point.

use crate::branch::{Branch, SpecialKind, SpecialPoint};
use crate::error::ContinuationError;

impl Branch {
    /// The names [`values`](Self::values) accepts: the state variables, the derived
    /// quantities, `period` on a cycle branch, then every parameter, in that order.
    pub fn quantity_names(&self) -> Vec<String> {
        let period = self.points.iter().any(|p| p.period.is_some());
        let mut names: Vec<String> = Vec::new();
        let candidates = self
            .variables
            .iter()
            .chain(&self.derived)
            .cloned()
            .chain(period.then(|| "period".to_owned()))
            .chain(self.parameters.0.iter().map(|(name, _)| name.clone()));
        for name in candidates {
            if !names.contains(&name) {
                names.push(name);
            }
        }
        names
    }

    /// The value of the quantity `name` at every point, in branch order: a state
    /// variable, a derived quantity, `period`, or a parameter (the continuation
    /// parameter's value at each point, either one on a codim-2 branch, the fixed value of
    /// the others). A point that lacks the quantity gives NaN.
    ///
    /// ```
    /// # use continuation::{Equilibria, Problem, ProblemInfo, Scalar};
    /// # struct Cusp(ProblemInfo);
    /// # impl Problem for Cusp {
    /// #     fn info(&self) -> &ProblemInfo { &self.0 }
    /// #     fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
    /// #         f[0] = p[0] + p[1] * x[0] - x[0] * x[0] * x[0];
    /// #     }
    /// # }
    /// # let cusp = Cusp(ProblemInfo::builder("cusp").variable("x", -1.3)
    /// #     .parameter("mu", -1.0, "").parameter("lambda", 1.0, "").build()?);
    /// let branch = Equilibria::new(&cusp, "mu").bounds(-1.0, 1.0).run()?;
    /// // Every point is an equilibrium of x' = mu + lambda x - x^3 with lambda = 1.
    /// let (x, mu, lambda) = (branch.values("x")?, branch.values("mu")?, branch.values("lambda")?);
    /// for i in 0..x.len() {
    ///     assert!((mu[i] + lambda[i] * x[i] - x[i].powi(3)).abs() < 1e-9);
    /// }
    /// assert!(branch.values("y").is_err());
    /// # Ok::<(), continuation::ContinuationError>(())
    /// ```
    pub fn values(&self, name: &str) -> Result<Vec<f64>, ContinuationError> {
        self.known(name)?;
        Ok(self
            .points
            .iter()
            .map(|p| self.quantity(p, name).unwrap_or(f64::NAN))
            .collect())
    }

    /// The special point labelled `label` (`LP1`, `H2`, ...).
    pub fn special_point(&self, label: &str) -> Result<&SpecialPoint, ContinuationError> {
        self.special_points
            .iter()
            .find(|s| s.label == label)
            .ok_or_else(|| ContinuationError::UnknownLabel {
                label: label.to_owned(),
                known: self
                    .special_points
                    .iter()
                    .map(|s| s.label.clone())
                    .collect(),
            })
    }

    /// The special points of one kind, in branch order.
    pub fn special_points_of(&self, kind: SpecialKind) -> impl Iterator<Item = &SpecialPoint> {
        self.special_points.iter().filter(move |s| s.kind == kind)
    }

    /// The value of the quantity `name` (as in [`values`](Self::values)) at the special
    /// point `special` of this branch.
    pub fn special_value(
        &self,
        special: &SpecialPoint,
        name: &str,
    ) -> Result<f64, ContinuationError> {
        self.known(name)?;
        let state = self.variables.iter().position(|v| v == name);
        let value = match state {
            Some(i) => special.x.get(i).copied(),
            None => special
                .derived
                .get(name)
                .or_else(|| special.period.filter(|_| name == "period"))
                .or_else(|| special.parameters.as_ref().and_then(|p| p.get(name)))
                .or_else(|| (name == self.continuation_parameter).then_some(special.parameter))
                .or_else(|| self.parameters.get(name)),
        };
        Ok(value.unwrap_or(f64::NAN))
    }

    /// An error unless `name` is one of [`quantity_names`](Self::quantity_names).
    fn known(&self, name: &str) -> Result<(), ContinuationError> {
        let known = self.quantity_names();
        if known.iter().any(|k| k == name) {
            Ok(())
        } else {
            Err(ContinuationError::UnknownQuantity {
                name: name.to_owned(),
                known,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A branch file's text (built from JSON, so that the test does not depend on how
    /// the branch types are constructed).
    fn branch() -> Branch {
        let text = r#"{
            "schema": "bifurcar.branch/1",
            "problem": "test",
            "variables": ["x"],
            "derived": ["a"],
            "parameters": {"mu": 0.0, "k": 3.0},
            "continuation_parameter": "mu",
            "points": [
                {"index": 0, "parameter": 0.0, "x": [1.0], "derived": {"a": 2.0},
                 "stable": true, "period": 6.0},
                {"index": 1, "parameter": 0.5, "x": [2.0], "derived": {"a": 4.0},
                 "stable": true, "period": 7.0}
            ],
            "special_points": [
                {"kind": "LP", "label": "LP1", "index": 0, "parameter": 0.25, "x": [1.5],
                 "derived": {"a": 3.0}, "residual": 0.0, "period": 6.5}
            ],
            "termination": {"reason": "test", "steps": 1}
        }"#;
        Branch::from_json(text, "test").unwrap()
    }

    #[test]
    fn values_and_special_values_by_name() {
        let b = branch();
        assert_eq!(b.quantity_names(), ["x", "a", "period", "mu", "k"]);
        assert_eq!(b.values("x"), Ok(vec![1.0, 2.0]));
        assert_eq!(b.values("a"), Ok(vec![2.0, 4.0]));
        assert_eq!(b.values("period"), Ok(vec![6.0, 7.0]));
        assert_eq!(b.values("mu"), Ok(vec![0.0, 0.5]));
        assert_eq!(b.values("k"), Ok(vec![3.0, 3.0]));
        let lp = b.special_point("LP1").unwrap();
        let at = |name| b.special_value(lp, name).unwrap();
        assert_eq!(
            [at("x"), at("a"), at("period"), at("mu"), at("k")],
            [1.5, 3.0, 6.5, 0.25, 3.0]
        );
        assert_eq!(b.special_points_of(SpecialKind::LP).count(), 1);
        assert_eq!(b.special_points_of(SpecialKind::H).count(), 0);
    }

    #[test]
    fn unknown_names_and_labels_list_the_known_ones() {
        let b = branch();
        assert_eq!(
            b.values("y"),
            Err(ContinuationError::UnknownQuantity {
                name: "y".into(),
                known: vec![
                    "x".into(),
                    "a".into(),
                    "period".into(),
                    "mu".into(),
                    "k".into()
                ],
            })
        );
        let e = b.special_point("H1").unwrap_err();
        assert_eq!(e.to_string(), "no special point 'H1'; the branch has: LP1");
    }
}
