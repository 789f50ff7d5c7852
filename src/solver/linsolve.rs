//! Sparse LU (faer) with the symbolic factorisation computed once per mesh pattern.
//!
//! The assembly always emits its values in the same order (one value per `(row, col)` pair of a
//! fixed list, duplicates summed), so the column structure, the value permutation
//! (`Argsort`), the fill-reducing ordering and the symbolic LU are built once and reused for
//! every Newton iteration of every step; a refactorisation only refills the values and runs the
//! numeric factorisation, and the solver may reuse a factorisation for several solves. Sequential (`Par::Seq`): the problems are small and the machine is
//! shared.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::lu::{LuRef, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par};

/// A reusable sparse LU for one pattern.
pub(crate) struct SparseLu {
    n: usize,
    sym: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    lu_sym: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    buf: MemBuffer,
    factored: bool,
}

impl SparseLu {
    /// Analyses the pattern `pairs` (row, col) of an `n x n` matrix.
    pub fn new(n: usize, pairs: &[(usize, usize)]) -> Result<SparseLu, String> {
        let idx: Vec<Pair<usize, usize>> = pairs.iter().map(|&(r, c)| Pair::new(r, c)).collect();
        let (sym, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &idx)
            .map_err(|e| format!("sparse pattern: {e:?}"))?;
        let lu_sym = factorize_symbolic_lu(sym.as_ref(), Default::default())
            .map_err(|e| format!("symbolic LU: {e:?}"))?;
        let req = StackReq::any_of(&[
            lu_sym.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
            lu_sym.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let buf = MemBuffer::try_new(req).map_err(|e| format!("LU workspace: {e:?}"))?;
        Ok(SparseLu {
            n,
            sym,
            argsort,
            lu_sym,
            numeric: NumericLu::new(),
            buf,
            factored: false,
        })
    }

    /// Factorises the matrix with values `vals` (in the order of the pattern).
    pub fn factor(&mut self, vals: &[f64]) -> Result<(), String> {
        let mat = SparseColMat::new_from_argsort(self.sym.clone(), &self.argsort, vals)
            .map_err(|e| format!("matrix values: {e:?}"))?;
        let stack = MemStack::new(&mut self.buf);
        self.lu_sym
            .factorize_numeric_lu(
                &mut self.numeric,
                mat.as_ref(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .map_err(|e| format!("LU factorisation: {e:?}"))?;
        self.factored = true;
        Ok(())
    }

    /// Solves `A x = rhs` in place with the last factorisation.
    pub fn solve(&mut self, rhs: &mut [f64]) -> Result<(), String> {
        if !self.factored {
            return Err("no factorisation".into());
        }
        let lu = LuRef::new_unchecked(&self.lu_sym, &self.numeric);
        let stack = MemStack::new(&mut self.buf);
        lu.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, self.n, 1),
            Par::Seq,
            stack,
        );
        Ok(())
    }
}
