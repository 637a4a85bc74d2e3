//! Indexed state variables (`u[1..n]`, `(u, v)[1..n]`, `u[1..n, 1..m]`), the keys that
//! select their rows (`u[i]`, `u[1]`, `u[0, j]`) and the names an expression may use
//! beyond its inputs ([`Scope`]).

use crate::lexer::Token;

/// Most unknowns a model file may declare (the largest built-in grid has as many).
pub const MAX_UNKNOWNS: usize = 10_000_000;

/// Largest integer an index or size may be: every integer up to it is exact in an `f64`.
pub(crate) const MAX_INTEGER: f64 = 9_007_199_254_740_992.0;

/// One family of indexed state variables, such as `u` of `u[1..n]`: its inclusive ranges
/// (one per index) and where its elements lie among the state's registers.
#[derive(Clone, Debug)]
pub(crate) struct Family {
    pub name: String,
    pub ranges: Vec<(i64, i64)>,
    /// Register of the first element.
    pub base: usize,
    /// Distance between the registers of consecutive elements (the number of families
    /// interleaved with it).
    pub stride: usize,
}

impl Family {
    /// Position of the element `index` in row-major order (the last index runs fastest),
    /// or `None` when it lies outside the ranges.
    pub fn position(&self, index: &[i64]) -> Option<usize> {
        let mut flat = 0;
        for (&i, &(lo, hi)) in index.iter().zip(&self.ranges) {
            if i < lo || i > hi {
                return None;
            }
            flat = flat * (hi - lo + 1) as usize + (i - lo) as usize;
        }
        Some(flat)
    }

    /// The index of the element at `position` (row-major).
    pub fn index(&self, mut position: usize) -> Vec<i64> {
        let mut index = vec![0; self.ranges.len()];
        for (slot, &(lo, hi)) in index.iter_mut().zip(&self.ranges).rev() {
            let width = (hi - lo + 1) as usize;
            *slot = lo + (position % width) as i64;
            position /= width;
        }
        index
    }

    /// The register of element `index`, or `None` outside the ranges.
    pub fn register(&self, index: &[i64]) -> Option<usize> {
        self.position(index).map(|p| self.base + p * self.stride)
    }

    /// How its declaration reads: `u[1..100]`, `u[1..10, 1..20]`.
    pub fn describe(&self) -> String {
        let ranges: Vec<String> = self
            .ranges
            .iter()
            .map(|(lo, hi)| format!("{lo}..{hi}"))
            .collect();
        format!("{}[{}]", self.name, ranges.join(", "))
    }
}

/// The name of an element of a family: `u[3]`, `u[2,5]`.
pub(crate) fn element_name(family: &str, index: &[i64]) -> String {
    let parts: Vec<String> = index.iter().map(i64::to_string).collect();
    format!("{family}[{}]", parts.join(","))
}

/// One index of a key: a fixed value, or a name that matches any value and stands for it
/// in the key's expression.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Slot {
    Fixed(i64),
    Any(String),
}

/// A key over a family's elements, such as `u[i]`, `u[1]` or `u[0, j]`.
#[derive(Clone, Debug)]
pub(crate) struct KeyPattern {
    pub family: usize,
    pub slots: Vec<Slot>,
}

impl KeyPattern {
    /// Whether the element `index` matches.
    pub fn matches(&self, index: &[i64]) -> bool {
        self.slots.iter().zip(index).all(|(slot, &i)| match slot {
            Slot::Fixed(v) => *v == i,
            Slot::Any(_) => true,
        })
    }

    /// Number of fixed indices (the more, the more specific the key).
    pub fn fixed(&self) -> usize {
        self.slots
            .iter()
            .filter(|s| matches!(s, Slot::Fixed(_)))
            .count()
    }

    /// The key's names with the values they take at `index`.
    pub fn bindings(&self, index: &[i64]) -> Vec<(String, i64)> {
        self.slots
            .iter()
            .zip(index)
            .filter_map(|(slot, &i)| match slot {
                Slot::Any(name) => Some((name.clone(), i)),
                Slot::Fixed(_) => None,
            })
            .collect()
    }
}

/// The rule that picks one key for an element: among the keys of its family that match
/// it, the one with the most fixed indices. `Ok(None)` when none matches; `Err((a, b))`
/// when keys `a` and `b` match with as many fixed indices.
pub(crate) fn select<'p>(
    keys: impl Iterator<Item = &'p KeyPattern>,
    family: usize,
    index: &[i64],
) -> Result<Option<usize>, (usize, usize)> {
    let mut best: Option<(usize, usize)> = None;
    let mut tie = None;
    for (k, key) in keys.enumerate() {
        if key.family != family || !key.matches(index) {
            continue;
        }
        let fixed = key.fixed();
        match best {
            Some((b, f)) if f == fixed => tie = Some((b, k)),
            Some((_, f)) if f > fixed => {}
            _ => {
                best = Some((k, fixed));
                tie = None;
            }
        }
    }
    match tie {
        Some(pair) => Err(pair),
        None => Ok(best.map(|(k, _)| k)),
    }
}

/// A `[boundary]` entry: the value of the out-of-range elements its key matches.
#[derive(Clone, Debug)]
pub(crate) struct BoundaryRule {
    pub key: KeyPattern,
    /// How the key reads in the file, for messages.
    pub text: String,
    pub tokens: Vec<Token>,
}

/// What an expression may name besides its inputs and the language's constants: the
/// sizes and constants of the file (with their values), the families of indexed
/// variables and the boundary rules for their out-of-range elements.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scope {
    pub constants: Vec<(String, f64)>,
    pub families: Vec<Family>,
    pub boundary: Vec<BoundaryRule>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_are_row_major_and_registers_interleave() {
        let f = Family {
            name: "u".into(),
            ranges: vec![(1, 2), (0, 2)],
            base: 1,
            stride: 2,
        };
        assert_eq!(f.position(&[1, 0]), Some(0));
        assert_eq!(f.position(&[1, 2]), Some(2));
        assert_eq!(f.position(&[2, 0]), Some(3));
        assert_eq!(f.position(&[3, 0]), None);
        assert_eq!(f.position(&[1, -1]), None);
        assert_eq!(f.index(4), vec![2, 1]);
        assert_eq!(f.register(&[2, 1]), Some(9));
        assert_eq!(f.describe(), "u[1..2, 0..2]");
        assert_eq!(element_name("u", &[2, 1]), "u[2,1]");
    }

    #[test]
    fn the_key_with_most_fixed_indices_wins_and_equal_ones_tie() {
        let key = |slots: Vec<Slot>| KeyPattern { family: 0, slots };
        let any = |s: &str| Slot::Any(s.into());
        let keys = [
            key(vec![any("i"), any("j")]),
            key(vec![Slot::Fixed(1), any("j")]),
            key(vec![any("i"), Slot::Fixed(1)]),
        ];
        assert_eq!(select(keys.iter(), 0, &[2, 2]), Ok(Some(0)));
        assert_eq!(select(keys.iter(), 0, &[1, 2]), Ok(Some(1)));
        assert_eq!(select(keys.iter(), 0, &[2, 1]), Ok(Some(2)));
        assert_eq!(select(keys.iter(), 0, &[1, 1]), Err((1, 2)));
        assert_eq!(select(keys.iter(), 1, &[1, 1]), Ok(None));
        assert_eq!(keys[1].bindings(&[1, 7]), vec![("j".to_string(), 7)]);
    }
}
