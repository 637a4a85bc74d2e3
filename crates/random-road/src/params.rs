//! Parameters: MR damper (thesis Table 2.1), vehicles and road, with defaults and TOML overrides.
//!
//! Every value is in SI units. The defaults are those of issue 6: Table 2.1 of the thesis for the
//! damper (n = 1), and, because the thesis's vehicle appendix is missing, documented vehicle
//! values (quarter car M = 240 kg, m = 36 kg, Ks = 16000 N/m, Kt = 160000 N/m; half car as in
//! [`HalfCar::default`]). A TOML file may override any of them:
//!
//! ```toml
//! [road]
//! roughness = 0.45      # alpha_r [1/m]
//! variance = 3e-4       # sigma^2 [m^2]
//!
//! [quarter]
//! sprung_mass = 240.0
//!
//! [half]
//! front_distance = 1.011
//!
//! [[damper]]            # overrides the fields given for the 1.0 A entry
//! current = 1.0
//! c1 = 2100.0
//!
//! [[damper]]            # a new current needs every field
//! current = 2.0
//! k1 = 100.0
//! c1 = 2500.0
//! k2 = 120.0
//! c2 = 80000.0
//! alpha = 900.0
//! beta = 10000.0
//! gamma = 3000.0
//! a = 150.0
//! ```
//!
//! Unknown keys, values that are not numbers, non-finite values and non-physical values (a
//! negative mass, say) are errors that name the file, the key and the value.

use serde::Serialize;
use std::path::Path;

/// Error in a parameter set or parameter file; the message names file, key and value.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// File name as given.
        file: String,
        /// Underlying I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{file}: TOML syntax error{location}: {message}")]
    Syntax {
        /// File name as given.
        file: String,
        /// " at line L, column C" when known.
        location: String,
        /// Parser message.
        message: String,
    },
    /// A key that no parameter has.
    #[error("{file}: unknown key `{key}`{hint}")]
    UnknownKey {
        /// File name as given.
        file: String,
        /// Full dotted key.
        key: String,
        /// List of valid keys.
        hint: String,
    },
    /// A value of the wrong type, non-finite or non-physical.
    #[error("{file}: key `{key}` = {value}: {reason}")]
    Invalid {
        /// File name as given (`<parameters>` when not from a file).
        file: String,
        /// Full dotted key.
        key: String,
        /// The offending value as written.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A new `[[damper]]` entry without a required field.
    #[error(
        "{file}: `[[damper]]` entry for current {current} A (a new current) lacks key `{key}`"
    )]
    Missing {
        /// File name as given.
        file: String,
        /// The entry's current.
        current: f64,
        /// The missing key.
        key: String,
    },
}

/// What a value must satisfy beyond being finite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// Strictly positive.
    Positive,
    /// Zero or positive.
    NonNegative,
}

impl Rule {
    fn check(self, v: f64) -> Result<(), &'static str> {
        if !v.is_finite() {
            return Err("must be a finite number");
        }
        match self {
            Rule::Positive if v <= 0.0 => Err("must be positive"),
            Rule::NonNegative if v < 0.0 => Err("must not be negative"),
            _ => Ok(()),
        }
    }
}

/// Modified Bouc-Wen MR damper (Spencer et al.) at one current, thesis Table 2.1, n = 1.
///
/// Force `U = K2 (y2 - y1) + C2 (y' - y1')`, internal node
/// `(C1 + C2) y' = K1 (y2 - y) + C1 y2' + C2 y1' - alpha z`, hysteresis
/// `z' = -gamma |v| z - beta v |z| + A v` with `v = y' - y2'`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Damper {
    /// Coil current \[A\].
    pub current: f64,
    /// K1 [N/m], spring in parallel with C1 and the Bouc-Wen element.
    pub k1: f64,
    /// C1 [N s/m].
    pub c1: f64,
    /// K2 [N/m], accumulator spring between the masses.
    pub k2: f64,
    /// C2 [N s/m].
    pub c2: f64,
    /// alpha [N/m], Bouc-Wen force gain.
    pub alpha: f64,
    /// beta [1/m for n = 1; the thesis prints m^-2].
    pub beta: f64,
    /// gamma [1/m for n = 1; the thesis prints m^-2].
    pub gamma: f64,
    /// A (A1 in the thesis) [-].
    pub a: f64,
}

impl Damper {
    const KEYS: [(&'static str, Rule); 9] = [
        ("current", Rule::NonNegative),
        ("k1", Rule::NonNegative),
        ("c1", Rule::Positive),
        ("k2", Rule::NonNegative),
        ("c2", Rule::Positive),
        ("alpha", Rule::NonNegative),
        ("beta", Rule::NonNegative),
        ("gamma", Rule::NonNegative),
        ("a", Rule::Positive),
    ];

    fn field_mut(&mut self, key: &str) -> Option<&mut f64> {
        Some(match key {
            "current" => &mut self.current,
            "k1" => &mut self.k1,
            "c1" => &mut self.c1,
            "k2" => &mut self.k2,
            "c2" => &mut self.c2,
            "alpha" => &mut self.alpha,
            "beta" => &mut self.beta,
            "gamma" => &mut self.gamma,
            "a" => &mut self.a,
            _ => return None,
        })
    }

    fn field(&self, key: &str) -> f64 {
        let mut c = self.clone();
        c.field_mut(key).map(|v| *v).unwrap_or(f64::NAN)
    }

    /// The four rows of Table 2.1 (0, 0.5, 1.0, 1.5 A).
    pub fn table_2_1() -> Vec<Damper> {
        let row = |current, c1, alpha| Damper {
            current,
            k1: 100.0,
            c1,
            k2: 120.0,
            c2: 80000.0,
            alpha,
            beta: 10000.0,
            gamma: 3000.0,
            a: 150.0,
        };
        vec![
            row(0.0, 800.0, 800.0),
            row(0.5, 1000.0, 1000.0),
            row(1.0, 2000.0, 2200.0),
            row(1.5, 2200.0, 700.0),
        ]
    }
}

/// Road: filtered white noise `h' + alpha_r V h = w`, intensity `Q = 2 sigma^2 alpha_r V`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Road {
    /// alpha_r [1/m], road roughness coefficient.
    pub roughness: f64,
    /// sigma^2 [m^2], variance of the road profile.
    pub variance: f64,
}

impl Default for Road {
    /// alpha_r = 0.45 1/m, sigma^2 = 3e-4 m^2 (issue 6).
    fn default() -> Self {
        Road {
            roughness: 0.45,
            variance: 3e-4,
        }
    }
}

/// Quarter car (thesis eqs 2.1-2.2).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuarterCar {
    /// M \[kg\].
    pub sprung_mass: f64,
    /// m \[kg\].
    pub unsprung_mass: f64,
    /// Ks [N/m].
    pub suspension_stiffness: f64,
    /// Kt [N/m].
    pub tyre_stiffness: f64,
}

impl Default for QuarterCar {
    /// M = 240 kg, m = 36 kg, Ks = 16000 N/m, Kt = 160000 N/m (issue 6; not in the thesis).
    fn default() -> Self {
        QuarterCar {
            sprung_mass: 240.0,
            unsprung_mass: 36.0,
            suspension_stiffness: 16000.0,
            tyre_stiffness: 160000.0,
        }
    }
}

/// Half car (thesis eqs 3.1-3.4); the same damper table front and rear (thesis section 3.2).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HalfCar {
    /// M \[kg\].
    pub sprung_mass: f64,
    /// I [kg m^2], pitch inertia.
    pub pitch_inertia: f64,
    /// m_f \[kg\].
    pub front_unsprung_mass: f64,
    /// m_r \[kg\].
    pub rear_unsprung_mass: f64,
    /// K_f [N/m].
    pub front_stiffness: f64,
    /// K_r [N/m].
    pub rear_stiffness: f64,
    /// K_tf [N/m].
    pub front_tyre_stiffness: f64,
    /// K_tr [N/m].
    pub rear_tyre_stiffness: f64,
    /// a \[m\], centre of gravity to front axle.
    pub front_distance: f64,
    /// b \[m\], centre of gravity to rear axle.
    pub rear_distance: f64,
}

impl Default for HalfCar {
    /// M = 1460 kg, I = 2460 kg m^2, m_f = 40 kg, m_r = 35.5 kg, K_f = 19960 N/m,
    /// K_r = 17500 N/m, K_tf = K_tr = 175500 N/m, a = 1.011 m, b = 1.803 m (issue 6).
    fn default() -> Self {
        HalfCar {
            sprung_mass: 1460.0,
            pitch_inertia: 2460.0,
            front_unsprung_mass: 40.0,
            rear_unsprung_mass: 35.5,
            front_stiffness: 19960.0,
            rear_stiffness: 17500.0,
            front_tyre_stiffness: 175500.0,
            rear_tyre_stiffness: 175500.0,
            front_distance: 1.011,
            rear_distance: 1.803,
        }
    }
}

/// A simple table of named positive values, for the vehicle and road sections.
trait Section {
    const NAME: &'static str;
    const KEYS: &'static [&'static str];
    fn field_mut(&mut self, key: &str) -> Option<&mut f64>;
    fn values(&self) -> Vec<(&'static str, f64)>;
}

impl Section for Road {
    const NAME: &'static str = "road";
    const KEYS: &'static [&'static str] = &["roughness", "variance"];
    fn field_mut(&mut self, key: &str) -> Option<&mut f64> {
        Some(match key {
            "roughness" => &mut self.roughness,
            "variance" => &mut self.variance,
            _ => return None,
        })
    }
    fn values(&self) -> Vec<(&'static str, f64)> {
        vec![("roughness", self.roughness), ("variance", self.variance)]
    }
}

impl Section for QuarterCar {
    const NAME: &'static str = "quarter";
    const KEYS: &'static [&'static str] = &[
        "sprung_mass",
        "unsprung_mass",
        "suspension_stiffness",
        "tyre_stiffness",
    ];
    fn field_mut(&mut self, key: &str) -> Option<&mut f64> {
        Some(match key {
            "sprung_mass" => &mut self.sprung_mass,
            "unsprung_mass" => &mut self.unsprung_mass,
            "suspension_stiffness" => &mut self.suspension_stiffness,
            "tyre_stiffness" => &mut self.tyre_stiffness,
            _ => return None,
        })
    }
    fn values(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("sprung_mass", self.sprung_mass),
            ("unsprung_mass", self.unsprung_mass),
            ("suspension_stiffness", self.suspension_stiffness),
            ("tyre_stiffness", self.tyre_stiffness),
        ]
    }
}

impl Section for HalfCar {
    const NAME: &'static str = "half";
    const KEYS: &'static [&'static str] = &[
        "sprung_mass",
        "pitch_inertia",
        "front_unsprung_mass",
        "rear_unsprung_mass",
        "front_stiffness",
        "rear_stiffness",
        "front_tyre_stiffness",
        "rear_tyre_stiffness",
        "front_distance",
        "rear_distance",
    ];
    fn field_mut(&mut self, key: &str) -> Option<&mut f64> {
        Some(match key {
            "sprung_mass" => &mut self.sprung_mass,
            "pitch_inertia" => &mut self.pitch_inertia,
            "front_unsprung_mass" => &mut self.front_unsprung_mass,
            "rear_unsprung_mass" => &mut self.rear_unsprung_mass,
            "front_stiffness" => &mut self.front_stiffness,
            "rear_stiffness" => &mut self.rear_stiffness,
            "front_tyre_stiffness" => &mut self.front_tyre_stiffness,
            "rear_tyre_stiffness" => &mut self.rear_tyre_stiffness,
            "front_distance" => &mut self.front_distance,
            "rear_distance" => &mut self.rear_distance,
            _ => return None,
        })
    }
    fn values(&self) -> Vec<(&'static str, f64)> {
        let mut c = self.clone();
        Self::KEYS
            .iter()
            .map(|k| (*k, c.field_mut(k).map(|v| *v).unwrap_or(f64::NAN)))
            .collect()
    }
}

/// The full parameter set: road, both vehicles and the damper table (one row per current).
#[derive(Clone, Debug, PartialEq, Serialize, Default)]
pub struct Parameters {
    /// Road model.
    pub road: Road,
    /// Quarter-car vehicle.
    pub quarter: QuarterCar,
    /// Half-car vehicle.
    pub half: HalfCar,
    /// Damper parameters per current (TOML: `[[damper]]`).
    #[serde(rename = "damper")]
    pub dampers: Vec<Damper>,
}

/// Converts a TOML value to f64, or explains why not.
fn number(file: &str, key: &str, v: &toml::Value) -> Result<f64, ParamError> {
    let x = match v {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(i) => *i as f64,
        other => {
            return Err(ParamError::Invalid {
                file: file.into(),
                key: key.into(),
                value: other.to_string(),
                reason: "must be a number".into(),
            })
        }
    };
    Ok(x)
}

fn invalid(file: &str, key: &str, value: f64, reason: &str) -> ParamError {
    ParamError::Invalid {
        file: file.into(),
        key: key.into(),
        value: format!("{value}"),
        reason: reason.into(),
    }
}

fn apply_section<S: Section>(file: &str, s: &mut S, v: &toml::Value) -> Result<(), ParamError> {
    let table = v.as_table().ok_or_else(|| ParamError::Invalid {
        file: file.into(),
        key: S::NAME.into(),
        value: v.to_string(),
        reason: "must be a table".into(),
    })?;
    for (k, val) in table {
        let key = format!("{}.{k}", S::NAME);
        let x = number(file, &key, val)?;
        let slot = s.field_mut(k).ok_or_else(|| ParamError::UnknownKey {
            file: file.into(),
            key: key.clone(),
            hint: format!(" (valid keys: {})", S::KEYS.join(", ")),
        })?;
        Rule::Positive
            .check(x)
            .map_err(|r| invalid(file, &key, x, r))?;
        *slot = x;
    }
    Ok(())
}

impl Parameters {
    /// Issue 6 defaults: Table 2.1 dampers and the documented vehicles and road.
    pub fn thesis() -> Self {
        Parameters {
            road: Road::default(),
            quarter: QuarterCar::default(),
            half: HalfCar::default(),
            dampers: Damper::table_2_1(),
        }
    }

    /// The damper row for `current` (matched to within 1e-9 A).
    pub fn damper(&self, current: f64) -> Option<&Damper> {
        self.dampers
            .iter()
            .find(|d| (d.current - current).abs() <= 1e-9)
    }

    /// Defaults overridden by the TOML file at `path`.
    pub fn from_file(path: &Path) -> Result<Self, ParamError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ParamError::Io {
            file: file.clone(),
            source,
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// Defaults overridden by TOML `text`; `file` names the source in error messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ParamError> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let location = e
                .span()
                .map(|s| {
                    let before = &text[..s.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let col = before.len() - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
                    format!(" at line {line}, column {col}")
                })
                .unwrap_or_default();
            ParamError::Syntax {
                file: file.into(),
                location,
                message: e.message().trim().to_string(),
            }
        })?;
        let mut p = Self::thesis();
        for (k, v) in &table {
            match k.as_str() {
                "road" => apply_section(file, &mut p.road, v)?,
                "quarter" => apply_section(file, &mut p.quarter, v)?,
                "half" => apply_section(file, &mut p.half, v)?,
                "damper" => p.apply_dampers(file, v)?,
                other => {
                    return Err(ParamError::UnknownKey {
                        file: file.into(),
                        key: other.into(),
                        hint: " (valid top-level keys: road, quarter, half, damper)".into(),
                    })
                }
            }
        }
        p.validate_named(file)?;
        Ok(p)
    }

    fn apply_dampers(&mut self, file: &str, v: &toml::Value) -> Result<(), ParamError> {
        let not_array = || ParamError::Invalid {
            file: file.into(),
            key: "damper".into(),
            value: v.to_string(),
            reason: "must be an array of tables ([[damper]])".into(),
        };
        let entries = v.as_array().ok_or_else(not_array)?;
        for (i, e) in entries.iter().enumerate() {
            let t = e.as_table().ok_or_else(not_array)?;
            let cur_key = format!("damper[{i}].current");
            let current = match t.get("current") {
                Some(c) => number(file, &cur_key, c)?,
                None => {
                    return Err(ParamError::Invalid {
                        file: file.into(),
                        key: cur_key,
                        value: "(missing)".into(),
                        reason: "every [[damper]] entry needs a current".into(),
                    })
                }
            };
            Rule::NonNegative
                .check(current)
                .map_err(|r| invalid(file, &cur_key, current, r))?;
            let existing = self
                .dampers
                .iter()
                .position(|d| (d.current - current).abs() <= 1e-9);
            let mut d = match existing {
                Some(j) => self.dampers[j].clone(),
                None => {
                    for (key, _) in Damper::KEYS {
                        if !t.contains_key(key) {
                            return Err(ParamError::Missing {
                                file: file.into(),
                                current,
                                key: key.into(),
                            });
                        }
                    }
                    Damper {
                        current,
                        ..Damper::table_2_1()[0].clone()
                    }
                }
            };
            for (k, val) in t {
                let key = format!("damper[{i}].{k}");
                let x = number(file, &key, val)?;
                let rule = Damper::KEYS
                    .iter()
                    .find(|(name, _)| name == k)
                    .map(|(_, r)| *r)
                    .ok_or_else(|| ParamError::UnknownKey {
                        file: file.into(),
                        key: key.clone(),
                        hint: format!(" (valid keys: {})", Damper::KEYS.map(|(n, _)| n).join(", ")),
                    })?;
                rule.check(x).map_err(|r| invalid(file, &key, x, r))?;
                if let Some(slot) = d.field_mut(k) {
                    *slot = x;
                }
            }
            match existing {
                Some(j) => self.dampers[j] = d,
                None => self.dampers.push(d),
            }
        }
        Ok(())
    }

    /// Checks every value (finite, physical); errors name the key.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_named("<parameters>")
    }

    fn validate_named(&self, file: &str) -> Result<(), ParamError> {
        fn section<S: Section>(file: &str, s: &S) -> Result<(), ParamError> {
            for (k, v) in s.values() {
                let key = format!("{}.{k}", S::NAME);
                Rule::Positive
                    .check(v)
                    .map_err(|r| invalid(file, &key, v, r))?;
            }
            Ok(())
        }
        section(file, &self.road)?;
        section(file, &self.quarter)?;
        section(file, &self.half)?;
        if self.dampers.is_empty() {
            return Err(ParamError::Invalid {
                file: file.into(),
                key: "damper".into(),
                value: "[]".into(),
                reason: "at least one damper is needed".into(),
            });
        }
        for (i, d) in self.dampers.iter().enumerate() {
            for (k, rule) in Damper::KEYS {
                let key = format!("damper[{i}].{k}");
                let v = d.field(k);
                rule.check(v).map_err(|r| invalid(file, &key, v, r))?;
            }
            if d.beta + d.gamma <= 0.0 {
                return Err(invalid(
                    file,
                    &format!("damper[{i}].gamma"),
                    d.gamma,
                    "beta + gamma must be positive for a bounded hysteretic variable",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_table_2_1() {
        let p = Parameters::thesis();
        p.validate().unwrap();
        let d = p.damper(1.0).unwrap();
        assert_eq!((d.c1, d.alpha, d.c2), (2000.0, 2200.0, 80000.0));
        assert_eq!(p.dampers.len(), 4);
        assert!(p.damper(0.7).is_none());
    }

    #[test]
    fn overrides_merge_and_new_currents_need_all_keys() {
        let p = Parameters::from_toml_str(
            "[road]\nvariance = 1e-4\n[quarter]\nsprung_mass = 300\n[[damper]]\ncurrent = 1.0\nc1 = 2100.0\n",
            "f.toml",
        )
        .unwrap();
        assert_eq!(p.road.variance, 1e-4);
        assert_eq!(p.quarter.sprung_mass, 300.0);
        assert_eq!(p.damper(1.0).unwrap().c1, 2100.0);
        assert_eq!(p.damper(1.0).unwrap().alpha, 2200.0);
        let e = Parameters::from_toml_str("[[damper]]\ncurrent = 2.0\nc1 = 1.0\n", "f.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("f.toml") && e.contains("`k1`"), "{e}");
    }

    #[test]
    fn errors_name_file_key_and_value() {
        let cases = [
            ("[road]\nroughnes = 0.4\n", "road.roughnes"),
            ("[quarter]\nsprung_mass = -240.0\n", "-240"),
            ("[half]\npitch_inertia = nan\n", "half.pitch_inertia"),
            ("[half]\nfront_distance = inf\n", "inf"),
            ("[road]\nvariance = \"big\"\n", "road.variance"),
            ("[[damper]]\ncurrent = 0.5\nc2 = 0\n", "damper[0].c2"),
            ("[[damper]]\ncurrent = 0.5\nzeta = 1\n", "damper[0].zeta"),
            ("speed = 3\n", "speed"),
        ];
        for (text, needle) in cases {
            let e = Parameters::from_toml_str(text, "bad.toml")
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("bad.toml: "), "{e}");
            assert!(e.contains(needle), "{e} lacks {needle}");
        }
        let e = Parameters::from_toml_str("[road\n", "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.toml") && e.contains("line 1"), "{e}");
    }

    #[test]
    fn missing_file_is_an_error_naming_it() {
        let e = Parameters::from_file(Path::new("/nonexistent/p.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("/nonexistent/p.toml"), "{e}");
    }
}
