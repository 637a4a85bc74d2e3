//! The kinds of special points (`LP`, `H`, `BP`, ...), their codes in labels and files,
//! the reading of a code back, and the special point a run is asked to stop at
//! (`--stop-at LP2`).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// Kind of a special point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SpecialKind {
    /// Limit point (fold) of equilibria.
    LP,
    /// Andronov-Hopf point.
    H,
    /// Branch point (a second branch crosses).
    BP,
    /// Neutral saddle equilibrium: real eigenvalues +-lambda, not a bifurcation.
    NSE,
    /// Cusp point on a fold curve.
    CP,
    /// Bogdanov-Takens point.
    BT,
    /// Zero-Hopf (fold-Hopf) point.
    ZH,
    /// Generalised Hopf (Bautin) point.
    GH,
    /// Double Hopf point.
    HH,
    /// Limit point (fold) of cycles.
    LPC,
    /// Period doubling.
    PD,
    /// Neimark-Sacker (torus) bifurcation.
    NS,
    /// Fold-flip point: a fold and a period doubling of cycles together (multipliers
    /// `+1` and `-1` besides the trivial one).
    LPPD,
    /// Fold-Neimark-Sacker point: a fold of cycles with a pair of multipliers
    /// `e^(+-i theta)`.
    LPNS,
    /// 1:1 resonance: a double multiplier `+1` besides the trivial one (a
    /// Neimark-Sacker curve at `kappa = 1`).
    R1,
    /// 1:2 resonance: a double multiplier `-1` (a Neimark-Sacker curve at `kappa = -1`,
    /// a period-doubling curve where a second multiplier is `-1`).
    R2,
    /// Flip-Neimark-Sacker point: a period doubling with a pair of multipliers
    /// `e^(+-i theta)`.
    PDNS,
    /// Neutral saddle on a homoclinic curve: the leading unstable and stable eigenvalues
    /// of the saddle, both real, add up to zero.
    NSS,
    /// Neutral saddle-focus on a homoclinic curve: the saddle quantity is zero and one of
    /// the leading eigenvalues (stable or unstable) is a complex pair.
    NSF,
    /// Neutral bi-focus on a homoclinic curve: the saddle quantity is zero and both
    /// leading eigenvalues are complex pairs.
    NFF,
    /// Saddle-node homoclinic point: a real eigenvalue of the saddle of a homoclinic curve
    /// passes through zero; the curve of homoclinic orbits to a saddle ends there.
    SNH,
    /// Point where a user function vanishes.
    UZ,
    /// End point of a branch.
    EP,
}

/// Every kind, in the order of [`SpecialKind`].
pub const ALL_KINDS: [SpecialKind; 23] = [
    SpecialKind::LP,
    SpecialKind::H,
    SpecialKind::BP,
    SpecialKind::NSE,
    SpecialKind::CP,
    SpecialKind::BT,
    SpecialKind::ZH,
    SpecialKind::GH,
    SpecialKind::HH,
    SpecialKind::LPC,
    SpecialKind::PD,
    SpecialKind::NS,
    SpecialKind::LPPD,
    SpecialKind::LPNS,
    SpecialKind::R1,
    SpecialKind::R2,
    SpecialKind::PDNS,
    SpecialKind::NSS,
    SpecialKind::NSF,
    SpecialKind::NFF,
    SpecialKind::SNH,
    SpecialKind::UZ,
    SpecialKind::EP,
];

impl SpecialKind {
    /// Whether this is a zero of a homoclinic curve's saddle quantity: `NSS`, `NSF` or
    /// `NFF`.
    pub fn is_neutral_saddle(self) -> bool {
        matches!(self, SpecialKind::NSS | SpecialKind::NSF | SpecialKind::NFF)
    }

    /// The code used in labels and files (`LP`, `H`, ...).
    pub fn code(self) -> &'static str {
        match self {
            SpecialKind::LP => "LP",
            SpecialKind::H => "H",
            SpecialKind::BP => "BP",
            SpecialKind::NSE => "NSE",
            SpecialKind::CP => "CP",
            SpecialKind::BT => "BT",
            SpecialKind::ZH => "ZH",
            SpecialKind::GH => "GH",
            SpecialKind::HH => "HH",
            SpecialKind::LPC => "LPC",
            SpecialKind::PD => "PD",
            SpecialKind::NS => "NS",
            SpecialKind::LPPD => "LPPD",
            SpecialKind::LPNS => "LPNS",
            SpecialKind::R1 => "R1",
            SpecialKind::R2 => "R2",
            SpecialKind::PDNS => "PDNS",
            SpecialKind::NSS => "NSS",
            SpecialKind::NSF => "NSF",
            SpecialKind::NFF => "NFF",
            SpecialKind::SNH => "SNH",
            SpecialKind::UZ => "UZ",
            SpecialKind::EP => "EP",
        }
    }
}

impl fmt::Display for SpecialKind {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.code())
    }
}

/// A code that names no kind of special point.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownKind(pub String);

impl fmt::Display for UnknownKind {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let codes: Vec<&str> = ALL_KINDS.iter().map(|k| k.code()).collect();
        write!(
            f,
            "'{}' is no kind of special point; the kinds are {}",
            self.0,
            codes.join(", ")
        )
    }
}

impl std::error::Error for UnknownKind {}

impl FromStr for SpecialKind {
    type Err = UnknownKind;

    /// The kind of a code (`LP`, `H`, ...), exactly as [`SpecialKind::code`] writes it.
    fn from_str(code: &str) -> Result<Self, Self::Err> {
        ALL_KINDS
            .into_iter()
            .find(|k| k.code() == code)
            .ok_or_else(|| UnknownKind(code.to_owned()))
    }
}

/// A special point that ends a run: the `count`-th of `kind` met in a direction, counted
/// from the start (`--stop-at LP2`; `LP` is `LP1`). The last point of that direction is
/// the located special point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StopAt {
    /// The kind of special point.
    pub kind: SpecialKind,
    /// Which one of that kind (from 1).
    pub count: usize,
}

impl fmt::Display for StopAt {
    /// As the label of that point (`LP2`, `R1_2`).
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let code = self.kind.code();
        if code.ends_with(|c: char| c.is_ascii_digit()) {
            write!(f, "{code}_{}", self.count)
        } else {
            write!(f, "{code}{}", self.count)
        }
    }
}

impl FromStr for StopAt {
    type Err = String;

    /// A kind's code with an optional count from 1, as labels write them: `LP2`, `H`,
    /// `UZ3`, and `R1_2` for a code that ends in a digit (`R1` alone is the first).
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        if let Ok(kind) = text.parse::<SpecialKind>() {
            return Ok(StopAt { kind, count: 1 });
        }
        let (code, count) = match text.rsplit_once('_') {
            Some(split) => split,
            None => {
                let digits = text.len() - text.trim_end_matches(|c: char| c.is_ascii_digit()).len();
                text.split_at(text.len() - digits)
            }
        };
        let kind: SpecialKind = code.parse().map_err(|e| format!("{e}"))?;
        let count = if count.is_empty() {
            1
        } else {
            match count.parse::<usize>() {
                Ok(n) if n >= 1 => n,
                _ => {
                    return Err(format!(
                        "'{text}': the count after {code} must be 1 or more"
                    ))
                }
            }
        };
        Ok(StopAt { kind, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_reads_back_as_its_kind() {
        for kind in ALL_KINDS {
            assert_eq!(kind.code().parse::<SpecialKind>(), Ok(kind));
        }
        let err = "lp".parse::<SpecialKind>().unwrap_err().to_string();
        assert!(err.contains("'lp'") && err.contains("LPC"), "{err}");
        let lp2 = StopAt {
            kind: SpecialKind::LP,
            count: 2,
        };
        assert_eq!("LP2".parse::<StopAt>(), Ok(lp2));
        assert_eq!(lp2.to_string(), "LP2");
        assert_eq!(
            "LPC".parse::<StopAt>().map(|s| (s.kind, s.count)),
            Ok((SpecialKind::LPC, 1))
        );
        assert!("LP0".parse::<StopAt>().unwrap_err().contains("1 or more"));
        let r1 = StopAt {
            kind: SpecialKind::R1,
            count: 2,
        };
        assert_eq!("R1_2".parse::<StopAt>(), Ok(r1));
        assert_eq!(r1.to_string(), "R1_2");
        assert_eq!(
            "R1".parse::<StopAt>().map(|s| (s.kind, s.count)),
            Ok((SpecialKind::R1, 1))
        );
        assert!("X3".parse::<StopAt>().unwrap_err().contains("'X'"));
    }
}
