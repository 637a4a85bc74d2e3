//! A sparse LU factorisation for repeated solves on one structure: faer's symbolic
//! analysis once (COLAMD column ordering), then numeric factorisations with partial
//! pivoting that reuse their storage, sequential.
//!
//! The factorisation is simplicial (left-looking, its fill found during the elimination)
//! for the bordered Jacobians of the corrector: their dense border row makes the
//! structure of `A^T A`, from which the supernodal variant predicts its fill, a full
//! matrix, and the supernodal factor of a 2-D grid's bordered Jacobian was dense
//! (2-D Bratu, 63 x 63 grid). The shifted Jacobians of the eigenvalue solver have no
//! dense row, and faer chooses between the variants by its flop estimate.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::factor::PartialPivLuParams;
use faer::sparse::linalg::lu::LuRef;
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Spec};

/// Which variant of faer's sparse LU to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Variant {
    /// Left-looking, fill found during the elimination: for matrices with a dense row.
    Simplicial,
    /// faer's choice by its flop estimate.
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
                Variant::Automatic => SupernodalThreshold::AUTO,
            },
            ..Default::default()
        };
        let symbolic = factorize_symbolic_lu(structure, params).ok()?;
        let scratch = symbolic
            .factorize_numeric_lu_scratch::<f64>(
                Par::Seq,
                Spec::<PartialPivLuParams, f64>::default(),
            )
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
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
}
