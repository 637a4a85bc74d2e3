//! rms measures versus speed for several currents, in parallel (rayon), and the JSON report
//! (schema `bifurcar.random-road/1`).
//!
//! The (current, speed) grid is cut into tasks, one or more contiguous runs of speeds per
//! current; tasks run in parallel and each continues in speed, starting every point from the
//! previous point's linearisation (natural-parameter continuation), the first from
//! [`crate::covariance::initial_guess`].

use crate::covariance::{solve, SolveError, SolveOptions};
use crate::model::{Delay, Half, LinearSystem, Linearisation, Quarter};
use crate::params::{Damper, Parameters};
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{json, Map, Value};

/// Schema name of the sweep JSON.
pub const SCHEMA: &str = "bifurcar.random-road/1";

/// Which vehicle model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// Quarter car, 7 states.
    Quarter,
    /// Half car, 14 states.
    Half,
}

impl ModelKind {
    /// `"quarter"` or `"half"`.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Quarter => "quarter",
            ModelKind::Half => "half",
        }
    }

    /// rms output names of this model, in report order.
    pub fn outputs(self) -> &'static [&'static str] {
        match self {
            ModelKind::Quarter => &Quarter::OUTPUTS,
            ModelKind::Half => &Half::OUTPUTS,
        }
    }

    /// SI unit of an output.
    pub fn unit(name: &str) -> &'static str {
        if name == "pitch_acceleration" {
            "rad/s^2"
        } else if name.ends_with("acceleration") {
            "m/s^2"
        } else if name.ends_with("force") {
            "N"
        } else {
            "m"
        }
    }
}

/// Sweep failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// A current with no damper row.
    #[error("no damper parameters for current {current} A (available: {available})")]
    UnknownCurrent {
        /// Requested current.
        current: f64,
        /// Currents of the parameter table.
        available: String,
    },
    /// A speed that is not finite and positive.
    #[error("speed {0} m/s is not a positive finite number")]
    BadSpeed(f64),
    /// Empty list.
    #[error("{0}")]
    Empty(&'static str),
    /// The quarter car has a single wheel.
    #[error("the front-rear delay option applies to the half car only")]
    DelayForQuarter,
    /// The coupled solve failed.
    #[error("current {current} A, speed {speed} m/s: {source}")]
    Solve {
        /// Current.
        current: f64,
        /// Speed.
        speed: f64,
        /// Cause.
        source: SolveError,
    },
}

/// What to compute.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// Vehicle model.
    pub model: ModelKind,
    /// Currents \[A\]; each must have a row in the damper table.
    pub currents: Vec<f64>,
    /// Speeds [m/s].
    pub speeds: Vec<f64>,
    /// Front-rear delay treatment (half car).
    pub delay: Delay,
    /// Coupled-solve options.
    pub options: SolveOptions,
}

impl SweepSpec {
    /// The defaults: all table currents, speeds 5, 6, ..., 40 m/s, exact delay.
    pub fn thesis(model: ModelKind, params: &Parameters) -> Self {
        SweepSpec {
            model,
            currents: params.dampers.iter().map(|d| d.current).collect(),
            speeds: (5..=40).map(f64::from).collect(),
            delay: Delay::Exact,
            options: SolveOptions::default(),
        }
    }
}

/// One (current, speed) result.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Current \[A\].
    pub current: f64,
    /// Speed [m/s].
    pub speed: f64,
    /// rms values, named as in [`ModelKind::outputs`], SI units.
    pub rms: Vec<(&'static str, f64)>,
    /// Outer iterations of the coupled solve.
    pub iterations: usize,
    /// Final scaled linearisation residual.
    pub residual: f64,
    /// Lyapunov solves used.
    pub lyapunov_solves: usize,
    /// Relative Lyapunov residual of the final covariance.
    pub lyapunov_residual: f64,
    /// Linearisation coefficients per damper.
    pub linearisation: Vec<Linearisation>,
    /// Spectral abscissa of F [1/s].
    pub spectral_abscissa: f64,
}

impl Point {
    /// rms value of output `name`, if it exists.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.rms.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
    }
}

/// A finished sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// What was computed.
    pub spec: SweepSpec,
    /// Parameters used.
    pub params: Parameters,
    /// Results, ordered by current then speed.
    pub points: Vec<Point>,
}

/// Parses `start:stop:step` (inclusive, e.g. `5:40:1`), `start:stop` (step 1) or one value.
pub fn parse_range(text: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text.split(':').collect();
    let num = |s: &str| -> Result<f64, String> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("`{s}` in `{text}` is not a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("`{s}` in `{text}` is not finite"))
        }
    };
    let (start, stop, step) = match parts.as_slice() {
        [v] => return Ok(vec![num(v)?]),
        [a, b] => (num(a)?, num(b)?, 1.0),
        [a, b, c] => (num(a)?, num(b)?, num(c)?),
        _ => return Err(format!("`{text}`: expected start:stop:step")),
    };
    if step.is_nan() || step <= 0.0 {
        return Err(format!("`{text}`: step must be positive"));
    }
    if stop < start {
        return Err(format!("`{text}`: stop is below start"));
    }
    let n = ((stop - start) / step + 1e-9).floor() as usize + 1;
    if n > 100_000 {
        return Err(format!("`{text}`: more than 100000 values"));
    }
    Ok((0..n).map(|i| start + i as f64 * step).collect())
}

fn damper_for(params: &Parameters, current: f64) -> Result<&Damper, SweepError> {
    params
        .damper(current)
        .ok_or_else(|| SweepError::UnknownCurrent {
            current,
            available: params
                .dampers
                .iter()
                .map(|d| d.current.to_string())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

fn point<S: LinearSystem>(
    sys: &S,
    current: f64,
    speed: f64,
    start: Option<&(Vec<Linearisation>, Option<DMatrix<f64>>)>,
    opts: &SolveOptions,
) -> Result<(Point, Option<DMatrix<f64>>), SweepError> {
    let s = solve(
        sys,
        start.map(|s| s.0.as_slice()),
        start.and_then(|s| s.1.as_ref()),
        opts,
    )
    .map_err(|source| SweepError::Solve {
        current,
        speed,
        source,
    })?;
    let p = Point {
        current,
        speed,
        rms: s.rms(sys),
        iterations: s.iterations,
        residual: s.residual,
        lyapunov_solves: s.lyapunov_solves,
        lyapunov_residual: s.lyapunov_residual,
        linearisation: s.lin,
        spectral_abscissa: s.spectral_abscissa,
    };
    Ok((p, s.jacobian))
}

/// Solves one point (no warm start).
pub fn solve_point(
    params: &Parameters,
    model: ModelKind,
    current: f64,
    speed: f64,
    delay: Delay,
    opts: &SolveOptions,
) -> Result<Point, SweepError> {
    run_chunk(params, model, current, &[speed], delay, opts).map(|mut v| v.remove(0))
}

fn run_chunk(
    params: &Parameters,
    model: ModelKind,
    current: f64,
    speeds: &[f64],
    delay: Delay,
    opts: &SolveOptions,
) -> Result<Vec<Point>, SweepError> {
    let d = damper_for(params, current)?;
    let mut out: Vec<Point> = Vec::with_capacity(speeds.len());
    let mut start: Option<(Vec<Linearisation>, Option<DMatrix<f64>>)> = None;
    for &v in speeds {
        if !(v.is_finite() && v > 0.0) {
            return Err(SweepError::BadSpeed(v));
        }
        let (p, jac) = match model {
            ModelKind::Quarter => {
                let sys = Quarter::new(params.quarter.clone(), params.road.clone(), d.clone(), v);
                point(&sys, current, v, start.as_ref(), opts)?
            }
            ModelKind::Half => {
                let sys = Half::new(
                    params.half.clone(),
                    params.road.clone(),
                    d.clone(),
                    v,
                    delay,
                );
                point(&sys, current, v, start.as_ref(), opts)?
            }
        };
        start = Some((p.linearisation.clone(), jac));
        out.push(p);
    }
    Ok(out)
}

/// Runs the sweep in parallel over (current, run of speeds).
pub fn sweep(params: &Parameters, spec: &SweepSpec) -> Result<Report, SweepError> {
    if spec.currents.is_empty() {
        return Err(SweepError::Empty("no current given"));
    }
    if spec.speeds.is_empty() {
        return Err(SweepError::Empty("no speed given"));
    }
    if spec.model == ModelKind::Quarter && spec.delay == Delay::Neglected {
        return Err(SweepError::DelayForQuarter);
    }
    for &c in &spec.currents {
        damper_for(params, c)?;
    }
    if let Some(&v) = spec.speeds.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(SweepError::BadSpeed(v));
    }
    let threads = rayon::current_num_threads().max(1);
    let per_current = (2 * threads).div_ceil(spec.currents.len()).max(1);
    let chunk = spec.speeds.len().div_ceil(per_current).max(1);
    let tasks: Vec<(f64, &[f64])> = spec
        .currents
        .iter()
        .flat_map(|&c| spec.speeds.chunks(chunk).map(move |s| (c, s)))
        .collect();
    let results: Vec<Result<Vec<Point>, SweepError>> = tasks
        .par_iter()
        .map(|(c, s)| run_chunk(params, spec.model, *c, s, spec.delay, &spec.options))
        .collect();
    let mut points = Vec::with_capacity(spec.currents.len() * spec.speeds.len());
    for r in results {
        points.extend(r?);
    }
    Ok(Report {
        spec: spec.clone(),
        params: params.clone(),
        points,
    })
}

impl Report {
    /// The JSON document (schema `bifurcar.random-road/1`).
    pub fn to_json(&self) -> Value {
        let vehicle = match self.spec.model {
            ModelKind::Quarter => serde_json::to_value(&self.params.quarter),
            ModelKind::Half => serde_json::to_value(&self.params.half),
        }
        .unwrap_or(Value::Null);
        let dampers: Vec<Value> = self
            .spec
            .currents
            .iter()
            .filter_map(|c| self.params.damper(*c))
            .filter_map(|d| serde_json::to_value(d).ok())
            .collect();
        let units: Map<String, Value> = self
            .spec
            .model
            .outputs()
            .iter()
            .map(|n| (n.to_string(), json!(ModelKind::unit(n))))
            .collect();
        let results: Vec<Value> = self
            .points
            .iter()
            .map(|p| {
                let rms: Map<String, Value> = p
                    .rms
                    .iter()
                    .map(|(n, v)| (n.to_string(), json!(v)))
                    .collect();
                json!({
                    "current": p.current,
                    "speed": p.speed,
                    "rms": rms,
                    "iterations": p.iterations,
                    "residual": p.residual,
                    "lyapunov_solves": p.lyapunov_solves,
                    "lyapunov_residual": p.lyapunov_residual,
                    "spectral_abscissa": p.spectral_abscissa,
                    "linearisation": p.linearisation,
                })
            })
            .collect();
        let delay = match self.spec.model {
            ModelKind::Quarter => Delay::Exact,
            ModelKind::Half => self.spec.delay,
        };
        json!({
            "schema": SCHEMA,
            "model": self.spec.model.name(),
            "delay": delay.name(),
            "parameters": {
                "road": self.params.road,
                "vehicle": vehicle,
                "dampers": dampers,
                "wen_n": 1,
                "solver": self.spec.options,
            },
            "units": units,
            "results": results,
        })
    }

    /// Points of one current, in speed order.
    pub fn series(&self, current: f64) -> Vec<&Point> {
        self.points
            .iter()
            .filter(|p| (p.current - current).abs() <= 1e-9)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse() {
        assert_eq!(parse_range("5:40:1").unwrap().len(), 36);
        assert_eq!(parse_range("5:6:0.5").unwrap(), vec![5.0, 5.5, 6.0]);
        assert_eq!(parse_range("20").unwrap(), vec![20.0]);
        assert_eq!(parse_range("1:3").unwrap(), vec![1.0, 2.0, 3.0]);
        for bad in [
            "a:2",
            "5:1",
            "1:2:0",
            "1:2:-1",
            "1:2:3:4",
            "inf",
            "0:1e9:1e-3",
        ] {
            assert!(parse_range(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn sweep_json_has_schema_and_all_points() {
        let p = Parameters::thesis();
        let mut spec = SweepSpec::thesis(ModelKind::Quarter, &p);
        spec.speeds = vec![10.0, 20.0, 30.0];
        let r = sweep(&p, &spec).unwrap();
        let j = r.to_json();
        assert_eq!(j["schema"], SCHEMA);
        assert_eq!(j["model"], "quarter");
        let res = j["results"].as_array().unwrap();
        assert_eq!(res.len(), 12);
        for item in res {
            for k in ModelKind::Quarter.outputs() {
                assert!(item["rms"][*k].as_f64().unwrap() > 0.0);
            }
            assert!(item["residual"].as_f64().unwrap() <= 1e-10);
        }
        // Continuation and cold starts agree.
        let cold = solve_point(
            &p,
            ModelKind::Quarter,
            1.0,
            30.0,
            Delay::Exact,
            &spec.options,
        )
        .unwrap();
        let warm = r.series(1.0)[2];
        for ((_, a), (_, b)) in cold.rms.iter().zip(&warm.rms) {
            assert!((a - b).abs() <= 1e-8 * a);
        }
    }

    /// The full thesis grids (4 currents x 36 speeds) converge for both models and both delay
    /// treatments, with small linearisation and Lyapunov residuals.
    #[test]
    fn full_thesis_grids_converge() {
        let p = Parameters::thesis();
        for (model, delay) in [
            (ModelKind::Quarter, Delay::Exact),
            (ModelKind::Half, Delay::Exact),
            (ModelKind::Half, Delay::Neglected),
        ] {
            let spec = SweepSpec {
                delay,
                ..SweepSpec::thesis(model, &p)
            };
            let r = sweep(&p, &spec).unwrap();
            assert_eq!(r.points.len(), 4 * 36);
            for pt in &r.points {
                assert!(pt.residual <= 1e-10, "{pt:?}");
                assert!(pt.lyapunov_residual < 1e-13, "{pt:?}");
                assert!(pt.iterations <= 20, "{pt:?}");
                assert!(pt.spectral_abscissa < 0.0);
            }
        }
    }

    #[test]
    fn bad_inputs_are_errors() {
        let p = Parameters::thesis();
        let mut spec = SweepSpec::thesis(ModelKind::Half, &p);
        spec.currents = vec![0.7];
        assert!(matches!(
            sweep(&p, &spec),
            Err(SweepError::UnknownCurrent { .. })
        ));
        spec.currents = vec![0.5];
        spec.speeds = vec![10.0, -1.0];
        assert_eq!(sweep(&p, &spec), Err(SweepError::BadSpeed(-1.0)));
        spec.speeds = vec![];
        assert!(sweep(&p, &spec).is_err());
        let mut q = SweepSpec::thesis(ModelKind::Quarter, &p);
        q.delay = Delay::Neglected;
        assert_eq!(sweep(&p, &q), Err(SweepError::DelayForQuarter));
    }
}
