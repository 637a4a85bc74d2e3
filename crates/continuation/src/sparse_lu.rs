//! A sparse LU factorisation for repeated solves on one structure: faer's symbolic
//! analysis once (COLAMD column ordering), then numeric factorisations with partial
//! pivoting that reuse their storage, sequential.
//!
//! The factorisation is simplicial (left-looking, its fill found during the elimination)
//! for the whole bordered Jacobians (the corrector's fallback where `f_x` is singular):
//! their dense border row makes the structure of `A^T A`, from which the supernodal
//! variant predicts its fill, a full matrix, and the supernodal factor of a 2-D grid's
//! bordered Jacobian was dense (2-D Bratu, 63 x 63 grid). The LU of `f_x - s I` (block
//! elimination and the eigenvalue solver) has no dense row, and faer chooses between the
//! variants by its flop estimate with the threshold [`SUPERNODAL_ABOVE`].

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::factor::PartialPivLuParams;
use faer::sparse::linalg::lu::LuRef;
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Spec};

/// faer's flop-estimate threshold of [`Variant::Automatic`]: the supernodal factorisation
/// where the estimated flops per factor entry exceed 4, a tenth of faer's default (40).
/// With the default the 2-D Bratu grid's `f_x` (50 x 50, COLAMD order) was factored by
/// the simplicial variant in 11.8 ms against 4.2 ms by the supernodal one (release, this
/// machine); a banded 1-D Jacobian (about 1.5 flops per entry) stays simplicial.
const SUPERNODAL_ABOVE: SupernodalThreshold = SupernodalThreshold(0.1);

/// Which variant of faer's sparse LU to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Variant {
    /// Left-looking, fill found during the elimination: for matrices with a dense row.
    Simplicial,
    /// Chosen by faer's flop estimate with the threshold [`SUPERNODAL_ABOVE`].
    Automatic,
}

/// The symbolic analysis of one structure and the storage of its numeric factors.
pub(crate) struct SparseLu {
    n: usize,
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    workspace: MemBuffer,
}

impl SparseLu {
    /// The analysis of the square structure `(col_ptr, row_idx)` of dimension `n`;
    /// `None` when it fails (out of memory or an invalid structure).
    pub fn new(n: usize, col_ptr: &[usize], row_idx: &[usize], variant: Variant) -> Option<Self> {
        let structure = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
        let params = LuSymbolicParams {
            supernodal_flop_ratio_threshold: match variant {
                Variant::Simplicial => SupernodalThreshold::FORCE_SIMPLICIAL,
                Variant::Automatic => SUPERNODAL_ABOVE,
            },
            ..Default::default()
        };
        let symbolic = factorize_symbolic_lu(structure, params).ok()?;
        let scratch = symbolic
            .factorize_numeric_lu_scratch::<f64>(
                Par::Seq,
                Spec::<PartialPivLuParams, f64>::default(),
            )
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq))
            .or(symbolic.solve_transpose_in_place_scratch::<f64>(1, Par::Seq));
        Some(SparseLu {
            n,
            symbolic,
            numeric: NumericLu::new(),
            workspace: MemBuffer::try_new(scratch).ok()?,
        })
    }

    /// Factors the matrix of the analysed structure with the entries `values`; `false`
    /// when the factorisation fails (a zero pivot).
    pub fn factor(&mut self, col_ptr: &[usize], row_idx: &[usize], values: &[f64]) -> bool {
        let n = self.n;
        let structure = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
        let matrix = SparseColMatRef::new(structure, values);
        self.symbolic
            .factorize_numeric_lu(
                &mut self.numeric,
                matrix,
                Par::Seq,
                MemStack::new(&mut self.workspace),
                Default::default(),
            )
            .is_ok()
    }

    /// Solves `A x = b` in place with the last factorisation; `false` when `x` is not
    /// finite.
    pub fn solve(&mut self, b: &mut [f64]) -> bool {
        let n = self.n;
        // The numeric factors are those of this analysis (`factor`).
        let lu = LuRef::new_unchecked(&self.symbolic, &self.numeric);
        lu.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(b, n, 1),
            Par::Seq,
            MemStack::new(&mut self.workspace),
        );
        b.iter().all(|v| v.is_finite())
    }

    /// Solves `A^T x = b` in place with the last factorisation (a left null vector of a
    /// bordered matrix); `false` when `x` is not finite.
    pub fn solve_transpose(&mut self, b: &mut [f64]) -> bool {
        let n = self.n;
        let lu = LuRef::new_unchecked(&self.symbolic, &self.numeric);
        lu.solve_transpose_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(b, n, 1),
            Par::Seq,
            MemStack::new(&mut self.workspace),
        );
        b.iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `A = [[4, 1, 0], [0, 3, 2], [1, 0, 5]]` in compressed columns.
    fn matrix() -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        (
            vec![0, 2, 4, 6],
            vec![0, 2, 0, 1, 1, 2],
            vec![4.0, 1.0, 1.0, 3.0, 2.0, 5.0],
        )
    }

    #[test]
    fn solves_with_the_matrix_and_its_transpose() {
        let (col_ptr, row_idx, values) = matrix();
        for variant in [Variant::Simplicial, Variant::Automatic] {
            let mut lu = SparseLu::new(3, &col_ptr, &row_idx, variant).unwrap();
            assert!(lu.factor(&col_ptr, &row_idx, &values));
            let x = [1.0, -2.0, 0.5];
            // A x and A^T x by hand.
            let mut b = [
                4.0 * x[0] + x[1],
                3.0 * x[1] + 2.0 * x[2],
                x[0] + 5.0 * x[2],
            ];
            assert!(lu.solve(&mut b));
            let mut bt = [
                4.0 * x[0] + x[2],
                x[0] + 3.0 * x[1],
                2.0 * x[1] + 5.0 * x[2],
            ];
            assert!(lu.solve_transpose(&mut bt));
            for i in 0..3 {
                assert!((b[i] - x[i]).abs() < 1e-14 && (bt[i] - x[i]).abs() < 1e-14);
            }
        }
    }
}
