//! A sparse Cholesky factor A = L Lᵀ applied to fields of 3-vectors: one scalar matrix A acting
//! on each Cartesian component alike, as the graph-Laplacian preconditioner needs.
//!
//! The factor is simplicial (faer's symbolic analysis with a fill-reducing AMD order, our
//! shared numeric factorisation [`factorize_numeric_llt`]), so its columns are plain compressed
//! columns, and the triangular solves below run through them with all three components at once
//! (faer's solves take one component per right-hand-side column). The solves are sequential:
//! the same bits for any thread count.

use epivm_core::prelude::*;
use epivm_core::sparse_llt::factorize_numeric_llt;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SymbolicSparseColMat;
use faer::Side;

type V3 = Vector3<f64>;

/// The Cholesky factor L of a symmetric positive definite A = L Lᵀ, in a fill-reducing order.
pub struct V3Cholesky {
    /// L by columns, each column's diagonal entry first.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    /// The order: row i of the permuted system is unknown `order[i]`.
    order: Vec<usize>,
}

fn failed(e: impl std::fmt::Debug) -> Diagnosis {
    Diagnosis::SingularConstraints(format!("Laplacian preconditioner: {e:?}"))
}

impl V3Cholesky {
    /// Factorises A given by its lower triangle: `columns[j]` lists column j's entries
    /// (row ≥ j, value), its diagonal among them, in any order.
    pub fn new(columns: Vec<Vec<(usize, f64)>>) -> Result<Self, Diagnosis> {
        let n = columns.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        let mut values = Vec::new();
        col_ptr.push(0);
        for mut column in columns {
            column.sort_unstable_by_key(|e| e.0);
            row_idx.extend(column.iter().map(|e| e.0));
            values.extend(column.iter().map(|e| e.1));
            col_ptr.push(row_idx.len());
        }
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..Default::default()
        };
        let symbolic =
            factorize_symbolic_cholesky(pattern.as_ref(), Side::Lower, Default::default(), params)
                .map_err(failed)?;
        let matrix = faer::sparse::SparseColMatRef::new(pattern.as_ref(), &values);
        let factor = factorize_numeric_llt(&symbolic, matrix).map_err(failed)?;
        let SymbolicCholeskyRaw::Simplicial(simplicial) = symbolic.raw() else {
            return Err(failed("not a simplicial factor"));
        };
        let l = simplicial.factor();
        let col_ptr: Vec<usize> = l.col_ptr().to_vec();
        let row_idx: Vec<usize> = l.row_idx().to_vec();
        if (0..n).any(|j| row_idx.get(col_ptr[j]) != Some(&j)) {
            return Err(failed(
                "a column of the factor does not start at its diagonal",
            ));
        }
        let order = match symbolic.perm() {
            Some(perm) => perm.arrays().0.to_vec(),
            None => (0..n).collect(),
        };
        Ok(Self {
            col_ptr,
            row_idx,
            values: factor,
            order,
        })
    }

    /// The number of unknowns (3-vectors).
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether A is empty.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// The number of values stored in L (its fill, the diagonal included).
    pub fn stored_values(&self) -> usize {
        self.values.len()
    }

    /// field ← A⁻¹ field: the forward solve L z = b and the backward solve Lᵀ x = z in the
    /// factor's order, all three components together, sequentially.
    pub fn solve(&self, field: &mut [V3]) {
        debug_assert_eq!(field.len(), self.len());
        let mut z: Vec<V3> = self.order.iter().map(|&v| field[v]).collect();
        for j in 0..z.len() {
            let range = self.col_ptr[j]..self.col_ptr[j + 1];
            let zj = z[j] / self.values[range.start];
            z[j] = zj;
            for k in range.start + 1..range.end {
                z[self.row_idx[k]] -= zj * self.values[k];
            }
        }
        for j in (0..z.len()).rev() {
            let range = self.col_ptr[j]..self.col_ptr[j + 1];
            let mut zj = z[j];
            for k in range.start + 1..range.end {
                zj -= z[self.row_idx[k]] * self.values[k];
            }
            z[j] = zj / self.values[range.start];
        }
        for (&v, value) in self.order.iter().zip(z) {
            field[v] = value;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tridiagonal SPD matrix (a path graph's Laplacian plus 0.5·I): A (A⁻¹ b) = b.
    #[test]
    fn solve_inverts_a_shifted_path_laplacian_for_each_component() {
        let n = 50;
        let columns: Vec<Vec<(usize, f64)>> = (0..n)
            .map(|j| {
                let degree = if j == 0 || j == n - 1 { 1.0 } else { 2.0 };
                let mut column = vec![(j, degree + 0.5)];
                if j + 1 < n {
                    column.push((j + 1, -1.0));
                }
                column
            })
            .collect();
        let factor = V3Cholesky::new(columns).unwrap();
        assert_eq!(factor.len(), n);
        let b: Vec<V3> = (0..n)
            .map(|i| V3::new((i as f64).sin(), 1.0, (i * i) as f64 * 0.01))
            .collect();
        let mut x = b.clone();
        factor.solve(&mut x);
        for i in 0..n {
            let degree = if i == 0 || i == n - 1 { 1.0 } else { 2.0 };
            let mut ax = x[i] * (degree + 0.5);
            if i > 0 {
                ax -= x[i - 1];
            }
            if i + 1 < n {
                ax -= x[i + 1];
            }
            assert!((ax - b[i]).norm() < 1e-13, "row {i}: {ax} vs {}", b[i]);
        }
    }

    /// An indefinite matrix is refused with a diagnosis, not a panic or NaNs.
    #[test]
    fn an_indefinite_matrix_is_refused() {
        let columns = vec![vec![(0, 1.0), (1, 2.0)], vec![(1, 1.0)]];
        assert!(V3Cholesky::new(columns).is_err());
    }
}
