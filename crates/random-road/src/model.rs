//! Equivalent-linearised state-space models (quarter car, eqs 2.1-2.13; half car, eqs 3.1-3.19)
//! and the nonlinear right-hand sides used by the Monte Carlo check.
//!
//! Each MR damper sits between a body point `s` (position row `s`, velocity row `s'`) and a
//! wheel `w`, with an internal node `y` (the pre-yield displacement) and a hysteretic variable
//! `z`:
//!
//! * `(C1 + C2) y' = K1 (w - y) + C1 w' + C2 s' - alpha z` (eq 2.4 with the spring term
//!   `K1 (y2 - y)` of the notes, and eqs 3.7-3.8 with their missing dots restored);
//! * `U = K2 (w - s) + C2 (y' - s')` (eqs 2.3, 3.5, 3.6), the force on the body;
//! * `z' = -C_h v - K_h z`, `v = y' - w'` (eqs 2.6, 3.11-3.12, dots restored), the equivalent
//!   linearisation of `z' = -gamma |v| z - beta v |z| + A v` (eq 2.5, n = 1).
//!
//! Output rows are derived from these same expressions, not copied from the print (see
//! MODEL.md for the differences from c6, c8).

use crate::params::{Damper, HalfCar, QuarterCar, Road};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Equivalent-linearisation coefficients of one damper (`z' = -C_h v - K_h z`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Linearisation {
    /// C_h [-].
    pub c_h: f64,
    /// K_h [1/s].
    pub k_h: f64,
}

/// How the front-rear input delay `tau = (a + b) / V` of the half car is treated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Delay {
    /// Cross term of eq 3.20 with the true transition matrix `exp(F tau)`.
    Exact,
    /// Transition matrix = identity (the thesis's choice): both wheels see the same road at once.
    Neglected,
}

impl Delay {
    /// `"exact"` or `"neglected"`.
    pub fn name(self) -> &'static str {
        match self {
            Delay::Exact => "exact",
            Delay::Neglected => "neglected",
        }
    }
}

/// Rows of one damper in terms of the state vector.
#[derive(Clone, Debug)]
pub struct DamperRows {
    /// Internal-node velocity `y'`.
    pub y_dot: DVector<f64>,
    /// Damper force `U`.
    pub force: DVector<f64>,
    /// Bouc-Wen velocity `v = y' - w'`.
    pub v: DVector<f64>,
    /// Index of `y` in the state.
    pub y_index: usize,
    /// Index of `z` in the state.
    pub z_index: usize,
}

/// Builds the rows of a damper between body point rows (`s`, `s_dot`) and wheel (`w`, `w_dot`).
#[allow(clippy::too_many_arguments)]
fn damper_rows(
    n: usize,
    d: &Damper,
    s: &DVector<f64>,
    s_dot: &DVector<f64>,
    w: usize,
    w_dot: usize,
    y_index: usize,
    z_index: usize,
) -> DamperRows {
    let sum = d.c1 + d.c2;
    let mut y_dot = s_dot * (d.c2 / sum);
    y_dot[w] += d.k1 / sum;
    y_dot[y_index] -= d.k1 / sum;
    y_dot[w_dot] += d.c1 / sum;
    y_dot[z_index] -= d.alpha / sum;
    let mut force = &y_dot * d.c2 - s_dot * d.c2 - s * d.k2;
    force[w] += d.k2;
    let mut v = y_dot.clone();
    v[w_dot] -= 1.0;
    debug_assert_eq!(v.len(), n);
    DamperRows {
        y_dot,
        force,
        v,
        y_index,
        z_index,
    }
}

fn unit(n: usize, i: usize) -> DVector<f64> {
    let mut e = DVector::zeros(n);
    e[i] = 1.0;
    e
}

/// A linear(ised) random-road model: what the covariance solver needs.
pub trait LinearSystem: Sync {
    /// State dimension.
    fn dim(&self) -> usize;
    /// The dampers, in order (one for the quarter car, front and rear for the half car).
    fn dampers(&self) -> Vec<(&Damper, &DamperRows)>;
    /// State matrix F for the given linearisation coefficients (one per damper).
    fn state_matrix(&self, lin: &[Linearisation]) -> DMatrix<f64>;
    /// Excitation term W of `F P + P F^T + W = 0` (may depend on F through the delay).
    fn excitation(&self, f: &DMatrix<f64>) -> Result<DMatrix<f64>, crate::lyapunov::LinalgError>;
    /// Named output rows `c` (rms = sqrt(c P c^T)), given F (accelerations are rows of F).
    fn outputs(&self, f: &DMatrix<f64>) -> Vec<(&'static str, DVector<f64>)>;
}

/// Quarter car, states `[y1, y1', y2, y2', y, z, h]` (thesis order).
#[derive(Clone, Debug)]
pub struct Quarter {
    /// Vehicle.
    pub car: QuarterCar,
    /// Road.
    pub road: Road,
    /// Damper.
    pub damper: Damper,
    /// Speed V [m/s].
    pub speed: f64,
    rows: DamperRows,
}

impl Quarter {
    /// Index of y1.
    pub const Y1: usize = 0;
    /// Index of y1'.
    pub const V1: usize = 1;
    /// Index of y2.
    pub const Y2: usize = 2;
    /// Index of y2'.
    pub const V2: usize = 3;
    /// Index of y (pre-yield displacement).
    pub const Y: usize = 4;
    /// Index of z.
    pub const Z: usize = 5;
    /// Index of h.
    pub const H: usize = 6;
    /// State dimension.
    pub const N: usize = 7;
    /// Output names (JSON keys), in the order of `outputs`.
    pub const OUTPUTS: [&'static str; 4] = [
        "sprung_acceleration",
        "suspension_stroke",
        "road_holding",
        "control_force",
    ];

    /// Builds the model at speed `speed`.
    pub fn new(car: QuarterCar, road: Road, damper: Damper, speed: f64) -> Self {
        let n = Self::N;
        let rows = damper_rows(
            n,
            &damper,
            &unit(n, Self::Y1),
            &unit(n, Self::V1),
            Self::Y2,
            Self::V2,
            Self::Y,
            Self::Z,
        );
        Quarter {
            car,
            road,
            damper,
            speed,
            rows,
        }
    }

    /// Road white-noise intensity `Q = 2 sigma^2 alpha_r V`.
    pub fn intensity(&self) -> f64 {
        2.0 * self.road.variance * self.road.roughness * self.speed
    }
}

impl LinearSystem for Quarter {
    fn dim(&self) -> usize {
        Self::N
    }
    fn dampers(&self) -> Vec<(&Damper, &DamperRows)> {
        vec![(&self.damper, &self.rows)]
    }
    fn state_matrix(&self, lin: &[Linearisation]) -> DMatrix<f64> {
        let n = Self::N;
        let c = &self.car;
        let u = &self.rows.force;
        let mut f = DMatrix::zeros(n, n);
        f[(Self::Y1, Self::V1)] = 1.0;
        f[(Self::Y2, Self::V2)] = 1.0;
        let mut a1 = u.clone();
        a1[Self::Y1] -= c.suspension_stiffness;
        a1[Self::Y2] += c.suspension_stiffness;
        f.set_row(Self::V1, &(a1 / c.sprung_mass).transpose());
        let mut a2 = -u.clone();
        a2[Self::Y1] += c.suspension_stiffness;
        a2[Self::Y2] -= c.suspension_stiffness + c.tyre_stiffness;
        a2[Self::H] += c.tyre_stiffness;
        f.set_row(Self::V2, &(a2 / c.unsprung_mass).transpose());
        f.set_row(Self::Y, &self.rows.y_dot.transpose());
        let mut zr = &self.rows.v * (-lin[0].c_h);
        zr[Self::Z] -= lin[0].k_h;
        f.set_row(Self::Z, &zr.transpose());
        f[(Self::H, Self::H)] = -self.road.roughness * self.speed;
        f
    }
    fn excitation(&self, _f: &DMatrix<f64>) -> Result<DMatrix<f64>, crate::lyapunov::LinalgError> {
        let mut w = DMatrix::zeros(Self::N, Self::N);
        w[(Self::H, Self::H)] = self.intensity();
        Ok(w)
    }
    fn outputs(&self, f: &DMatrix<f64>) -> Vec<(&'static str, DVector<f64>)> {
        let n = Self::N;
        let acc = f.row(Self::V1).transpose();
        let stroke = unit(n, Self::Y1) - unit(n, Self::Y2);
        let tyre = unit(n, Self::Y2) - unit(n, Self::H);
        vec![
            (Self::OUTPUTS[0], acc),
            (Self::OUTPUTS[1], stroke),
            (Self::OUTPUTS[2], tyre),
            (Self::OUTPUTS[3], self.rows.force.clone()),
        ]
    }
}

/// Half car, states `[yc, yc', theta, theta', yf, yf', yr, yr', y1f, z1f, y1r, z1r, hf, hr]`.
#[derive(Clone, Debug)]
pub struct Half {
    /// Vehicle.
    pub car: HalfCar,
    /// Road.
    pub road: Road,
    /// Damper (the same at front and rear, thesis section 3.2).
    pub damper: Damper,
    /// Speed V [m/s].
    pub speed: f64,
    /// Treatment of the front-rear delay.
    pub delay: Delay,
    front: DamperRows,
    rear: DamperRows,
}

impl Half {
    /// Index of yc.
    pub const YC: usize = 0;
    /// Index of yc'.
    pub const VC: usize = 1;
    /// Index of theta.
    pub const TH: usize = 2;
    /// Index of theta'.
    pub const OM: usize = 3;
    /// Index of yf.
    pub const YF: usize = 4;
    /// Index of yf'.
    pub const VF: usize = 5;
    /// Index of yr.
    pub const YR: usize = 6;
    /// Index of yr'.
    pub const VR: usize = 7;
    /// Index of y1f.
    pub const Y1F: usize = 8;
    /// Index of z1f.
    pub const Z1F: usize = 9;
    /// Index of y1r.
    pub const Y1R: usize = 10;
    /// Index of z1r.
    pub const Z1R: usize = 11;
    /// Index of hf.
    pub const HF: usize = 12;
    /// Index of hr.
    pub const HR: usize = 13;
    /// State dimension.
    pub const N: usize = 14;
    /// Output names (JSON keys), in the order of `outputs`.
    pub const OUTPUTS: [&'static str; 8] = [
        "heave_acceleration",
        "pitch_acceleration",
        "front_stroke",
        "rear_stroke",
        "front_road_holding",
        "rear_road_holding",
        "front_control_force",
        "rear_control_force",
    ];

    /// Body-point rows (position, velocity) at the front (`yc + a theta`) and rear
    /// (`yc - b theta`).
    fn body_points(car: &HalfCar) -> [(DVector<f64>, DVector<f64>); 2] {
        let n = Self::N;
        let pos = |arm: f64| unit(n, Self::YC) + unit(n, Self::TH) * arm;
        let vel = |arm: f64| unit(n, Self::VC) + unit(n, Self::OM) * arm;
        [
            (pos(car.front_distance), vel(car.front_distance)),
            (pos(-car.rear_distance), vel(-car.rear_distance)),
        ]
    }

    /// Builds the model at speed `speed`.
    pub fn new(car: HalfCar, road: Road, damper: Damper, speed: f64, delay: Delay) -> Self {
        let n = Self::N;
        let [(sf, sf_dot), (sr, sr_dot)] = Self::body_points(&car);
        let front = damper_rows(
            n,
            &damper,
            &sf,
            &sf_dot,
            Self::YF,
            Self::VF,
            Self::Y1F,
            Self::Z1F,
        );
        let rear = damper_rows(
            n,
            &damper,
            &sr,
            &sr_dot,
            Self::YR,
            Self::VR,
            Self::Y1R,
            Self::Z1R,
        );
        Half {
            car,
            road,
            damper,
            speed,
            delay,
            front,
            rear,
        }
    }

    /// Front-rear delay `tau = (a + b) / V` \[s\].
    pub fn tau(&self) -> f64 {
        (self.car.front_distance + self.car.rear_distance) / self.speed
    }

    /// Road white-noise intensity `Q = 2 sigma^2 alpha_r V`.
    pub fn intensity(&self) -> f64 {
        2.0 * self.road.variance * self.road.roughness * self.speed
    }

    /// Front and rear suspension deflections `s - w` as rows.
    fn strokes(&self) -> [DVector<f64>; 2] {
        let n = Self::N;
        let [(sf, _), (sr, _)] = Self::body_points(&self.car);
        [sf - unit(n, Self::YF), sr - unit(n, Self::YR)]
    }
}

impl LinearSystem for Half {
    fn dim(&self) -> usize {
        Self::N
    }
    fn dampers(&self) -> Vec<(&Damper, &DamperRows)> {
        vec![(&self.damper, &self.front), (&self.damper, &self.rear)]
    }
    fn state_matrix(&self, lin: &[Linearisation]) -> DMatrix<f64> {
        let n = Self::N;
        let c = &self.car;
        let (a, b) = (c.front_distance, c.rear_distance);
        let [df, dr] = self.strokes();
        // Suspension forces on the body: -K (s - w) + U.
        let ff = &self.front.force - &df * c.front_stiffness;
        let fr = &self.rear.force - &dr * c.rear_stiffness;
        let mut f = DMatrix::zeros(n, n);
        f[(Self::YC, Self::VC)] = 1.0;
        f[(Self::TH, Self::OM)] = 1.0;
        f[(Self::YF, Self::VF)] = 1.0;
        f[(Self::YR, Self::VR)] = 1.0;
        f.set_row(Self::VC, &((&ff + &fr) / c.sprung_mass).transpose());
        f.set_row(
            Self::OM,
            &((&ff * a - &fr * b) / c.pitch_inertia).transpose(),
        );
        let mut af = -&ff;
        af[Self::YF] -= c.front_tyre_stiffness;
        af[Self::HF] += c.front_tyre_stiffness;
        f.set_row(Self::VF, &(af / c.front_unsprung_mass).transpose());
        let mut ar = -&fr;
        ar[Self::YR] -= c.rear_tyre_stiffness;
        ar[Self::HR] += c.rear_tyre_stiffness;
        f.set_row(Self::VR, &(ar / c.rear_unsprung_mass).transpose());
        for (rows, l) in [(&self.front, lin[0]), (&self.rear, lin[1])] {
            f.set_row(rows.y_index, &rows.y_dot.transpose());
            let mut zr = &rows.v * (-l.c_h);
            zr[rows.z_index] -= l.k_h;
            f.set_row(rows.z_index, &zr.transpose());
        }
        let lam = self.road.roughness * self.speed;
        f[(Self::HF, Self::HF)] = -lam;
        f[(Self::HR, Self::HR)] = -lam;
        f
    }
    fn excitation(&self, f: &DMatrix<f64>) -> Result<DMatrix<f64>, crate::lyapunov::LinalgError> {
        // W = Q [D1 D1^T + D2 D2^T + g D2^T + D2 g^T], g = Phi D1 (eq 3.20).
        let n = Self::N;
        let q = self.intensity();
        let g = match self.delay {
            Delay::Exact => crate::lyapunov::expm(&(f * self.tau()))?
                .column(Self::HF)
                .into_owned(),
            Delay::Neglected => unit(n, Self::HF),
        };
        let d2 = unit(n, Self::HR);
        let mut w = &g * d2.transpose() + &d2 * g.transpose();
        w[(Self::HF, Self::HF)] += 1.0;
        w[(Self::HR, Self::HR)] += 1.0;
        Ok(w * q)
    }
    fn outputs(&self, f: &DMatrix<f64>) -> Vec<(&'static str, DVector<f64>)> {
        let n = Self::N;
        let [df, dr] = self.strokes();
        vec![
            (Self::OUTPUTS[0], f.row(Self::VC).transpose()),
            (Self::OUTPUTS[1], f.row(Self::OM).transpose()),
            (Self::OUTPUTS[2], df),
            (Self::OUTPUTS[3], dr),
            (Self::OUTPUTS[4], unit(n, Self::YF) - unit(n, Self::HF)),
            (Self::OUTPUTS[5], unit(n, Self::YR) - unit(n, Self::HR)),
            (Self::OUTPUTS[6], self.front.force.clone()),
            (Self::OUTPUTS[7], self.rear.force.clone()),
        ]
    }
}

/// Nonlinear damper: returns `(y', U, z')` for body point (s, s'), wheel (w, w'), node y and z,
/// with the Bouc-Wen law of eq 2.5 at n = 1.
#[inline]
pub fn damper_nonlinear(
    d: &Damper,
    s: f64,
    s_dot: f64,
    w: f64,
    w_dot: f64,
    y: f64,
    z: f64,
) -> (f64, f64, f64) {
    let y_dot = (d.k1 * (w - y) + d.c1 * w_dot + d.c2 * s_dot - d.alpha * z) / (d.c1 + d.c2);
    let u = d.k2 * (w - s) + d.c2 * (y_dot - s_dot);
    let v = y_dot - w_dot;
    let z_dot = -d.gamma * v.abs() * z - d.beta * v * z.abs() + d.a * v;
    (y_dot, u, z_dot)
}

/// Nonlinear quarter car: `dx/dt` for `x = [y1, y1', y2, y2', y, z]` and road height `h`;
/// also returns the outputs `[y1'', y1 - y2, y2 - h, U]`.
#[inline]
pub fn quarter_rhs(car: &QuarterCar, d: &Damper, x: &[f64; 6], h: f64) -> ([f64; 6], [f64; 4]) {
    let [y1, v1, y2, v2, y, z] = *x;
    let (y_dot, u, z_dot) = damper_nonlinear(d, y1, v1, y2, v2, y, z);
    let spring = car.suspension_stiffness * (y1 - y2);
    let a1 = (-spring + u) / car.sprung_mass;
    let a2 = (spring - car.tyre_stiffness * (y2 - h) - u) / car.unsprung_mass;
    ([v1, a1, v2, a2, y_dot, z_dot], [a1, y1 - y2, y2 - h, u])
}

/// Nonlinear half car: `dx/dt` for
/// `x = [yc, yc', theta, theta', yf, yf', yr, yr', y1f, z1f, y1r, z1r]` and road heights
/// (hf, hr); also returns the eight outputs in the order of [`Half::OUTPUTS`].
#[inline]
pub fn half_rhs(
    car: &HalfCar,
    d: &Damper,
    x: &[f64; 12],
    hf: f64,
    hr: f64,
) -> ([f64; 12], [f64; 8]) {
    let [yc, vc, th, om, yf, vf, yr, vr, y1f, z1f, y1r, z1r] = *x;
    let (a, b) = (car.front_distance, car.rear_distance);
    let (sf, sf_dot) = (yc + a * th, vc + a * om);
    let (sr, sr_dot) = (yc - b * th, vc - b * om);
    let (y1f_dot, uf, z1f_dot) = damper_nonlinear(d, sf, sf_dot, yf, vf, y1f, z1f);
    let (y1r_dot, ur, z1r_dot) = damper_nonlinear(d, sr, sr_dot, yr, vr, y1r, z1r);
    let ff = -car.front_stiffness * (sf - yf) + uf;
    let fr = -car.rear_stiffness * (sr - yr) + ur;
    let acc_c = (ff + fr) / car.sprung_mass;
    let acc_th = (a * ff - b * fr) / car.pitch_inertia;
    let acc_f = (-ff - car.front_tyre_stiffness * (yf - hf)) / car.front_unsprung_mass;
    let acc_r = (-fr - car.rear_tyre_stiffness * (yr - hr)) / car.rear_unsprung_mass;
    (
        [
            vc, acc_c, om, acc_th, vf, acc_f, vr, acc_r, y1f_dot, z1f_dot, y1r_dot, z1r_dot,
        ],
        [acc_c, acc_th, sf - yf, sr - yr, yf - hf, yr - hr, uf, ur],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Parameters;

    /// At C_h = -A, K_h = 0 the linear z law is the small-amplitude limit of eq 2.5, so the
    /// linear F must equal the Jacobian of the nonlinear right-hand side at the origin.
    #[test]
    fn quarter_linear_matches_nonlinear_jacobian() {
        let p = Parameters::thesis();
        for d in &p.dampers {
            let m = Quarter::new(p.quarter.clone(), p.road.clone(), d.clone(), 20.0);
            let lin = [Linearisation {
                c_h: -d.a,
                k_h: 0.0,
            }];
            let f = m.state_matrix(&lin);
            let eps = 1e-10;
            for j in 0..7 {
                let mut xp = [0.0; 6];
                let mut xm = [0.0; 6];
                let (mut hp, mut hm) = (0.0, 0.0);
                if j < 6 {
                    xp[j] = eps;
                    xm[j] = -eps;
                } else {
                    hp = eps;
                    hm = -eps;
                }
                let (fp, op) = quarter_rhs(&p.quarter, d, &xp, hp);
                let (fm, om) = quarter_rhs(&p.quarter, d, &xm, hm);
                for i in 0..6 {
                    let fd = (fp[i] - fm[i]) / (2.0 * eps);
                    assert!(
                        (fd - f[(i, j)]).abs() < 1e-6 * (1.0 + f[(i, j)].abs()),
                        "F[{i},{j}]"
                    );
                }
                // Outputs: accel row = F row 1, control force row = force row.
                let outs = m.outputs(&f);
                for (k, (_, row)) in outs.iter().enumerate() {
                    let fd = (op[k] - om[k]) / (2.0 * eps);
                    assert!(
                        (fd - row[j]).abs() < 1e-6 * (1.0 + row[j].abs()),
                        "out {k} col {j}"
                    );
                }
            }
        }
    }

    #[test]
    fn half_linear_matches_nonlinear_jacobian() {
        let p = Parameters::thesis();
        let d = p.damper(0.5).unwrap().clone();
        let m = Half::new(
            p.half.clone(),
            p.road.clone(),
            d.clone(),
            15.0,
            Delay::Exact,
        );
        let lin = [
            Linearisation {
                c_h: -d.a,
                k_h: 0.0,
            },
            Linearisation {
                c_h: -d.a,
                k_h: 0.0,
            },
        ];
        let f = m.state_matrix(&lin);
        let outs = m.outputs(&f);
        let eps = 1e-10;
        for j in 0..14 {
            let mut xp = [0.0; 12];
            let mut xm = [0.0; 12];
            let mut hp = [0.0; 2];
            let mut hm = [0.0; 2];
            if j < 12 {
                xp[j] = eps;
                xm[j] = -eps;
            } else {
                hp[j - 12] = eps;
                hm[j - 12] = -eps;
            }
            let (fp, op) = half_rhs(&p.half, &d, &xp, hp[0], hp[1]);
            let (fm, om) = half_rhs(&p.half, &d, &xm, hm[0], hm[1]);
            for i in 0..12 {
                let fd = (fp[i] - fm[i]) / (2.0 * eps);
                assert!(
                    (fd - f[(i, j)]).abs() < 1e-6 * (1.0 + f[(i, j)].abs()),
                    "F[{i},{j}]"
                );
            }
            for (k, (_, row)) in outs.iter().enumerate() {
                let fd = (op[k] - om[k]) / (2.0 * eps);
                assert!(
                    (fd - row[j]).abs() < 1e-6 * (1.0 + row[j].abs()),
                    "out {k} col {j}"
                );
            }
        }
    }

    /// The derived front force row is the printed c7; the rear row follows from eq 3.6.
    #[test]
    fn force_rows_match_c7_and_corrected_c8() {
        let p = Parameters::thesis();
        let d = p.damper(1.0).unwrap().clone();
        let m = Half::new(
            p.half.clone(),
            p.road.clone(),
            d.clone(),
            20.0,
            Delay::Exact,
        );
        let s = d.c1 + d.c2;
        let (a, b) = (p.half.front_distance, p.half.rear_distance);
        let mut c7 = [0.0; 14];
        c7[0] = -d.k2;
        c7[1] = -d.c2 + d.c2 * d.c2 / s;
        c7[2] = -a * d.k2;
        c7[3] = -a * d.c2 + a * d.c2 * d.c2 / s;
        c7[4] = d.k2 + d.k1 * d.c2 / s;
        c7[5] = d.c1 * d.c2 / s;
        c7[8] = -d.k1 * d.c2 / s;
        c7[9] = -d.alpha * d.c2 / s;
        let mut c8 = [0.0; 14];
        c8[0] = -d.k2;
        c8[1] = -d.c2 + d.c2 * d.c2 / s;
        c8[2] = b * d.k2;
        c8[3] = b * d.c2 - b * d.c2 * d.c2 / s;
        c8[6] = d.k2 + d.k1 * d.c2 / s;
        c8[7] = d.c1 * d.c2 / s;
        c8[10] = -d.k1 * d.c2 / s;
        c8[11] = -d.alpha * d.c2 / s;
        for j in 0..14 {
            assert!(
                (m.front.force[j] - c7[j]).abs() < 1e-9 * (1.0 + c7[j].abs()),
                "c7[{j}]"
            );
            assert!(
                (m.rear.force[j] - c8[j]).abs() < 1e-9 * (1.0 + c8[j].abs()),
                "c8[{j}]"
            );
        }
    }
}
