//! A square sparse matrix assembled entry by entry ([`Triplets`]) and its LU
//! ([`SparseSolver`], faer's simplicial LU through [`crate::sparse_lu`]), which keeps the
//! symbolic analysis and the map from pushed entries to compressed values while the
//! assembly repeats: the Newton and bordered matrices of the curves of cycle bifurcations
//! and of homoclinic orbits push the same entries in the same order at every step.

use crate::sparse_lu::{SparseLu, Variant};

/// A square sparse matrix collected entry by entry (repeated entries add up).
pub(crate) struct Triplets {
    dim: usize,
    /// `(column, row)` of every entry, in the order pushed.
    keys: Vec<(usize, usize)>,
    values: Vec<f64>,
}

impl Triplets {
    /// An empty matrix of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        Triplets {
            dim,
            keys: Vec::new(),
            values: Vec::new(),
        }
    }

    /// Adds `value` at `(row, col)`.
    pub fn push(&mut self, row: usize, col: usize, value: f64) {
        self.keys.push((col, row));
        self.values.push(value);
    }

    /// The dense matrix, repeated entries added (for tests of the assembly).
    #[cfg(test)]
    pub fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        let mut a = nalgebra::DMatrix::zeros(self.dim, self.dim);
        for (&(col, row), &v) in self.keys.iter().zip(&self.values) {
            a[(row, col)] += v;
        }
        a
    }
}

/// The compressed-column structure of a [`Triplets`] sequence and where each pushed entry
/// goes in its values.
struct Structure {
    keys: Vec<(usize, usize)>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Position in the compressed values of every pushed entry.
    slot: Vec<usize>,
}

impl Structure {
    fn of(matrix: &Triplets) -> Self {
        let mut order: Vec<usize> = (0..matrix.keys.len()).collect();
        order.sort_unstable_by_key(|&i| matrix.keys[i]);
        let mut col_ptr = vec![0; matrix.dim + 1];
        let mut row_idx = Vec::with_capacity(order.len());
        let mut slot = vec![0; order.len()];
        let mut last = None;
        for &i in &order {
            let (col, row) = matrix.keys[i];
            if last != Some((col, row)) {
                row_idx.push(row);
                col_ptr[col + 1] += 1;
                last = Some((col, row));
            }
            slot[i] = row_idx.len() - 1;
        }
        for c in 0..matrix.dim {
            col_ptr[c + 1] += col_ptr[c];
        }
        Structure {
            keys: matrix.keys.clone(),
            col_ptr,
            row_idx,
            slot,
        }
    }
}

/// A sparse LU that keeps its symbolic analysis, and the map from pushed entries to its
/// compressed values, while the sequence of pushed entries repeats (every assembly of a
/// curve's matrices pushes the same entries in the same order, zeros included).
#[derive(Default)]
pub(crate) struct SparseSolver {
    analysed: Option<(Structure, SparseLu)>,
    values: Vec<f64>,
}

impl SparseSolver {
    /// Factors `matrix`; `false` when the analysis or a pivot fails.
    pub fn factor(&mut self, matrix: Triplets) -> bool {
        let same = self
            .analysed
            .as_ref()
            .is_some_and(|(structure, _)| structure.keys == matrix.keys);
        if !same {
            let structure = Structure::of(&matrix);
            let Some(lu) = SparseLu::new(
                matrix.dim,
                &structure.col_ptr,
                &structure.row_idx,
                Variant::Simplicial,
            ) else {
                self.analysed = None;
                return false;
            };
            self.analysed = Some((structure, lu));
        }
        let (structure, lu) = self.analysed.as_mut().expect("analysed above");
        self.values.clear();
        self.values.resize(structure.row_idx.len(), 0.0);
        for (&k, v) in structure.slot.iter().zip(&matrix.values) {
            self.values[k] += v;
        }
        lu.factor(&structure.col_ptr, &structure.row_idx, &self.values)
    }

    /// Solves with the last factorisation in place; `false` when it fails.
    pub fn solve(&mut self, b: &mut [f64]) -> bool {
        self.analysed.as_mut().is_some_and(|(_, lu)| lu.solve(b))
    }

    /// Solves with the transpose of the last factorisation in place; `false` when it
    /// fails.
    pub fn solve_transpose(&mut self, b: &mut [f64]) -> bool {
        self.analysed
            .as_mut()
            .is_some_and(|(_, lu)| lu.solve_transpose(b))
    }
}
