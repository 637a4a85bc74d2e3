//! Fig. 4.2: the characteristics of the passive (oil) damper fitted in section 4.3, the
//! spring force `K1 x + K2 x^3` versus displacement and the damping force `C1 v + C2 v^3`
//! versus velocity, with the parameters the thesis prints (the defaults of every half-car
//! problem). The thesis gives neither the experimental curves nor their ranges; each
//! characteristic is drawn up to where its slope vanishes (the fit's stiffness or damping
//! turns negative beyond), and those points are marked.

use std::fmt::Write as _;

use plot::{Figure, Marker, Panel, Series};

use crate::{physical_defaults, Case};

/// The fitted damper: `K1` [N/m], `K2` [N/m^3], `C1` [N s/m], `C2` [N s^3/m^3].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassiveDamper {
    /// Linear stiffness.
    pub k1: f64,
    /// Cubic stiffness.
    pub k2: f64,
    /// Linear damping.
    pub c1: f64,
    /// Cubic damping.
    pub c2: f64,
}

/// The values printed in section 4.3 (reference data): K1 = 9000 N/m, K2 = -5000 kN/m^3,
/// C1 = 12000 N s/m, C2 = -4000 N s^3/m^3.
pub const PRINTED: PassiveDamper = PassiveDamper {
    k1: 9000.0,
    k2: -5.0e6,
    c1: 12000.0,
    c2: -4000.0,
};

impl PassiveDamper {
    /// The front damper of the half-car problems' defaults.
    pub fn of_problems() -> Self {
        let q = physical_defaults(Case::OneToOne);
        PassiveDamper {
            k1: q[4],
            k2: q[6],
            c1: q[8],
            c2: q[10],
        }
    }

    /// Spring force at displacement `x` \[m\].
    pub fn spring_force(&self, x: f64) -> f64 {
        self.k1 * x + self.k2 * x.powi(3)
    }

    /// Damping force at velocity `v` \[m/s\].
    pub fn damping_force(&self, v: f64) -> f64 {
        self.c1 * v + self.c2 * v.powi(3)
    }

    /// Where `a u + b u^3` has zero slope (`u = sqrt(-a / (3 b))`), when the cubic softens.
    fn zero_slope(a: f64, b: f64) -> Option<f64> {
        (a > 0.0 && b < 0.0).then(|| (-a / (3.0 * b)).sqrt())
    }

    /// Displacement where the spring force is largest (zero stiffness), if `K2 < 0`.
    pub fn peak_displacement(&self) -> Option<f64> {
        Self::zero_slope(self.k1, self.k2)
    }

    /// Velocity where the damping force is largest (zero damping), if `C2 < 0`.
    pub fn peak_velocity(&self) -> Option<f64> {
        Self::zero_slope(self.c1, self.c2)
    }
}

/// Points of `f` over `[-range, range]`, and of its linear part, as two series.
fn characteristic(range: f64, scale: f64, f: impl Fn(f64) -> f64, linear: f64) -> Vec<Series> {
    let n = 200;
    let us: Vec<f64> = (0..=n)
        .map(|i| -range + 2.0 * range * i as f64 / n as f64)
        .collect();
    vec![
        Series {
            label: "fitted (cubic)".into(),
            points: us.iter().map(|&u| (u * scale, f(u))).collect(),
            dashed: false,
            color: 1,
        },
        Series {
            label: "linear part".into(),
            points: us.iter().map(|&u| (u * scale, linear * u)).collect(),
            dashed: true,
            color: 0,
        },
    ]
}

/// Fig. 4.2 of `damper`: (a) spring force versus displacement, (b) damping force versus
/// velocity, each up to its zero-slope points (marked), or +-50 mm and +-1 m/s when the
/// cubic term stiffens.
pub fn figure(damper: &PassiveDamper) -> Figure {
    let x_max = damper.peak_displacement().unwrap_or(0.05);
    let v_max = damper.peak_velocity().unwrap_or(1.0);
    let mark = |u: Option<f64>, scale: f64, f: &dyn Fn(f64) -> f64, what: &str| {
        u.into_iter()
            .flat_map(|u| [-u, u])
            .map(|u| Marker {
                x: u * scale,
                y: f(u),
                label: format!("{what} 0"),
            })
            .collect::<Vec<_>>()
    };
    let spring = |x: f64| damper.spring_force(x);
    let damping = |v: f64| damper.damping_force(v);
    Figure {
        stem: "fig4_2".into(),
        panels: vec![
            Panel {
                title: "(a) force versus displacement".into(),
                x_label: "displacement x [mm]".into(),
                y_label: "spring force K1 x + K2 x^3 [N]".into(),
                series: characteristic(x_max, 1e3, spring, damper.k1),
                markers: mark(damper.peak_displacement(), 1e3, &spring, "stiffness"),
            },
            Panel {
                title: "(b) force versus velocity".into(),
                x_label: "velocity v [m/s]".into(),
                y_label: "damping force C1 v + C2 v^3 [N]".into(),
                series: characteristic(v_max, 1.0, damping, damper.c1),
                markers: mark(damper.peak_velocity(), 1.0, &damping, "damping"),
            },
        ],
        columns: 2,
    }
}

/// The report section of fig. 4.2: the printed parameters next to those used, and the
/// computed extreme points of the characteristics.
pub fn section(damper: &PassiveDamper, files: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "## Fig. 4.2: passive damper characteristics (section 4.3)\n\n\
         Thesis caption: *(a) Force versus displacement (b) Force versus velocity*. The \
         experimental curves and their ranges are not given; drawn are the fitted \
         characteristics up to where their slope vanishes.\n\n{files}\n\n\
         | parameter | printed | used |\n|---|---|---|"
    );
    for (name, printed, used) in [
        ("K1 [N/m]", PRINTED.k1, damper.k1),
        ("K2 [N/m^3]", PRINTED.k2, damper.k2),
        ("C1 [N s/m]", PRINTED.c1, damper.c1),
        ("C2 [N s^3/m^3]", PRINTED.c2, damper.c2),
    ] {
        let _ = writeln!(out, "| {name} | {printed:e} | {used:e} |");
    }
    let _ = writeln!(out);
    if let Some(x) = damper.peak_displacement() {
        let _ = writeln!(
            out,
            "Zero stiffness at |x| = {:.3} mm (spring force {:.2} N); ",
            x * 1e3,
            damper.spring_force(x)
        );
    }
    if let Some(v) = damper.peak_velocity() {
        let _ = writeln!(
            out,
            "zero damping at |v| = {:.4} m/s (damping force {:.2} N).",
            v,
            damper.damping_force(v)
        );
    }
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_problems_use_the_printed_damper_and_its_extremes_are_where_the_slope_vanishes() {
        let d = PassiveDamper::of_problems();
        assert_eq!(d, PRINTED);
        // sqrt(9000 / 1.5e7) m and sqrt(12000 / 12000) m/s.
        let x = d.peak_displacement().unwrap();
        assert!((x - (9000.0f64 / 1.5e7).sqrt()).abs() < 1e-15);
        assert!((d.peak_velocity().unwrap() - 1.0).abs() < 1e-15);
        let h = 1e-7;
        let slope = (d.spring_force(x + h) - d.spring_force(x - h)) / (2.0 * h);
        assert!(slope.abs() < 1e-3, "{slope}");
        // 2/3 K1 x at the extreme.
        assert!((d.spring_force(x) - 2.0 / 3.0 * d.k1 * x).abs() < 1e-9);
        let f = figure(&d);
        assert_eq!(f.panels.len(), 2);
        assert_eq!(f.panels[0].markers.len(), 2);
        assert!(section(&d, "").contains("| K2 [N/m^3] | -5e6 | -5e6 |"));
    }

    #[test]
    fn a_stiffening_cubic_has_no_extreme() {
        let d = PassiveDamper {
            k2: 1e6,
            c2: 10.0,
            ..PRINTED
        };
        assert_eq!(d.peak_displacement(), None);
        assert_eq!(d.peak_velocity(), None);
        assert!(figure(&d).panels[1].markers.is_empty());
    }
}
