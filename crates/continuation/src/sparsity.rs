//! Sparsity of the Jacobian `f_x`: its structure ([`Pattern`]), a greedy distance-2 column
//! colouring ([`Colouring`]) and the compressed evaluation it allows: columns of one colour
//! share no row, so one dual pass seeded on all of them at once gives each of their
//! entries (`Evaluator::jacobian_compressed`): a handful of passes instead of `n`.

use std::fmt;

/// The structure of a square `n x n` matrix in compressed-column form: for each column,
/// the sorted rows of its structurally non-zero entries.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pattern {
    n: usize,
    col_start: Vec<usize>,
    rows: Vec<usize>,
}

/// An entry of a declared pattern outside the matrix.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("sparsity pattern entry (row {row}, column {column}) lies outside the {n} x {n} Jacobian")]
pub struct PatternError {
    /// Row of the entry.
    pub row: usize,
    /// Column of the entry.
    pub column: usize,
    /// Dimension of the matrix.
    pub n: usize,
}

impl Pattern {
    /// The pattern of the `(row, column)` entries given (repeats are merged).
    pub fn from_entries(
        n: usize,
        entries: impl IntoIterator<Item = (usize, usize)>,
    ) -> Result<Self, PatternError> {
        let mut columns = vec![Vec::new(); n];
        for (row, column) in entries {
            if row >= n || column >= n {
                return Err(PatternError { row, column, n });
            }
            columns[column].push(row);
        }
        let mut col_start = Vec::with_capacity(n + 1);
        let mut rows = Vec::new();
        col_start.push(0);
        for mut column in columns {
            column.sort_unstable();
            column.dedup();
            rows.extend(column);
            col_start.push(rows.len());
        }
        Ok(Pattern { n, col_start, rows })
    }

    /// The pattern where row `i` has the entries of the columns `reads[i]` (the variables
    /// equation `i` reads).
    pub fn from_rows(n: usize, reads: &[Vec<usize>]) -> Result<Self, PatternError> {
        Self::from_entries(
            n,
            reads
                .iter()
                .enumerate()
                .flat_map(|(i, columns)| columns.iter().map(move |&j| (i, j))),
        )
    }

    /// The pattern of a band matrix: entry `(i, j)` for `i - lower <= j <= i + upper`.
    pub fn banded(n: usize, lower: usize, upper: usize) -> Self {
        let entries = (0..n)
            .flat_map(|i| (i.saturating_sub(lower)..(i + upper + 1).min(n)).map(move |j| (i, j)));
        Self::from_entries(n, entries).expect("band entries lie inside the matrix")
    }

    /// The full pattern: every entry.
    pub fn dense(n: usize) -> Self {
        Self::banded(n, n, n)
    }

    /// Dimension `n`.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Number of structurally non-zero entries.
    pub fn nnz(&self) -> usize {
        self.rows.len()
    }

    /// Fraction of the `n^2` entries that are structurally non-zero (1 for `n = 0`).
    pub fn density(&self) -> f64 {
        if self.n == 0 {
            1.0
        } else {
            self.nnz() as f64 / (self.n as f64 * self.n as f64)
        }
    }

    /// The sorted rows of the entries of column `j`.
    pub fn column(&self, j: usize) -> &[usize] {
        &self.rows[self.col_start[j]..self.col_start[j + 1]]
    }

    /// Offsets of the columns in [`Pattern::row_indices`] (`n + 1` entries): column `j`'s
    /// entries are at `col_start[j]..col_start[j + 1]`, the order of a compressed
    /// Jacobian's values.
    pub fn col_start(&self) -> &[usize] {
        &self.col_start
    }

    /// Rows of all entries, column after column.
    pub fn row_indices(&self) -> &[usize] {
        &self.rows
    }

    /// For each row, the sorted columns of its entries.
    pub fn rows_of_matrix(&self) -> Vec<Vec<usize>> {
        let mut by_row = vec![Vec::new(); self.n];
        for j in 0..self.n {
            for &i in self.column(j) {
                by_row[i].push(j);
            }
        }
        by_row
    }
}

impl fmt::Display for Pattern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{n} x {n}, {} non-zeros", self.nnz(), n = self.n)
    }
}

/// A partition of the columns of a [`Pattern`] into structurally orthogonal groups: no two
/// columns of one colour have an entry in the same row.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Colouring {
    colour: Vec<usize>,
    groups: Vec<Vec<usize>>,
}

impl Colouring {
    /// Greedy distance-2 colouring of the column intersection graph, columns in natural
    /// order, each given the smallest colour none of the columns sharing a row with it has.
    /// A band matrix of bandwidth `w` gets `w` colours (3 for a tridiagonal matrix).
    pub fn greedy(pattern: &Pattern) -> Self {
        let n = pattern.dim();
        let by_row = pattern.rows_of_matrix();
        let mut colour = vec![usize::MAX; n];
        // forbidden[c] == j: colour c is taken by a neighbour of column j.
        let mut forbidden: Vec<usize> = Vec::new();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for j in 0..n {
            for &i in pattern.column(j) {
                for &k in &by_row[i] {
                    if colour[k] != usize::MAX {
                        forbidden[colour[k]] = j;
                    }
                }
            }
            let c = (0..forbidden.len())
                .find(|&c| forbidden[c] != j)
                .unwrap_or(forbidden.len());
            if c == forbidden.len() {
                forbidden.push(usize::MAX);
                groups.push(Vec::new());
            }
            colour[j] = c;
            groups[c].push(j);
        }
        Colouring { colour, groups }
    }

    /// Number of colours: the dual passes of a compressed Jacobian.
    pub fn count(&self) -> usize {
        self.groups.len()
    }

    /// The colour of column `j`.
    pub fn colour(&self, j: usize) -> usize {
        self.colour[j]
    }

    /// The columns of colour `c`, increasing.
    pub fn group(&self, c: usize) -> &[usize] {
        &self.groups[c]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_tridiagonal_pattern_needs_three_colours() {
        let pattern = Pattern::banded(10, 1, 1);
        assert_eq!(pattern.nnz(), 28);
        assert_eq!(pattern.column(0), [0, 1]);
        assert_eq!(pattern.column(5), [4, 5, 6]);
        let colouring = Colouring::greedy(&pattern);
        assert_eq!(colouring.count(), 3);
        assert_eq!(colouring.group(1), [1, 4, 7]);
        assert_eq!(Colouring::greedy(&Pattern::dense(4)).count(), 4);
    }

    #[test]
    fn entries_outside_the_matrix_are_an_error() {
        let err = Pattern::from_entries(3, [(0, 0), (1, 3)]).unwrap_err();
        assert_eq!(
            err,
            PatternError {
                row: 1,
                column: 3,
                n: 3
            }
        );
        assert!(err.to_string().contains("(row 1, column 3)"), "{err}");
    }

    fn random_pattern() -> impl Strategy<Value = Pattern> {
        (1usize..40).prop_flat_map(|n| {
            proptest::collection::vec((0..n, 0..n), 0..4 * n)
                .prop_map(move |entries| Pattern::from_entries(n, entries).unwrap())
        })
    }

    proptest! {
        #[test]
        fn columns_of_one_colour_share_no_row(pattern in random_pattern()) {
            let colouring = Colouring::greedy(&pattern);
            let n = pattern.dim();
            for c in 0..colouring.count() {
                let mut seen = vec![false; n];
                for &j in colouring.group(c) {
                    prop_assert_eq!(colouring.colour(j), c);
                    for &i in pattern.column(j) {
                        prop_assert!(!seen[i], "row {} twice in colour {}", i, c);
                        seen[i] = true;
                    }
                }
            }
            // Every column is coloured, and no colouring has fewer colours than the
            // longest row has entries.
            let covered: usize = (0..colouring.count()).map(|c| colouring.group(c).len()).sum();
            prop_assert_eq!(covered, n);
            let widest = pattern.rows_of_matrix().iter().map(Vec::len).max().unwrap_or(0);
            prop_assert!(colouring.count() >= widest);
        }
    }
}
