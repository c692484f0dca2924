//! Exact constraint handling: the sparse Gram system G = J Jᵀ of the constraint gradients.
//!
//! Projection of a vector field f onto the tangent space of {g = 0} is f − Jᵀλ with Gλ = Jf;
//! restoring g = 0 is the minimum-norm Newton iteration x ← x − JᵀG⁻¹g. G is SPD and as sparse
//! as the cell adjacency; it is factorised by faer's sparse Cholesky, reusing the symbolic
//! factorisation while the sparsity pattern is unchanged, or only assembled
//! ([`GramSolver::assemble`]) for the conjugate-gradient solves of large systems
//! (`crate::gram_cg`).
//!
//! The numeric factorisation and the solves are sequential (`Par::Seq`, passed explicitly, so no
//! process-wide faer setting is needed): the kernels already use the threads, and a parallel
//! supernodal Cholesky could sum in a thread-dependent order, which would break bitwise
//! reproducibility across thread counts.

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholesky};
use faer::{Conj, Par, Side};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::constraint::ConstraintRows;
use crate::error::Diagnosis;
use crate::sparse_llt::factorize_numeric_llt;

/// Factorises Gram matrices. The assembly plan (which products land in which matrix entry)
/// and faer's symbolic Cholesky are computed once per sparsity pattern; each call then only
/// evaluates dot products and the numeric factorisation.
#[derive(Default)]
pub struct GramSolver {
    plan: Option<AssemblyPlan>,
}

/// The structure of G = J Jᵀ for one constraint sparsity pattern.
struct AssemblyPlan {
    /// Row offsets and vertex ids of the rows this plan was built for.
    signature: (Vec<usize>, Vec<u32>),
    /// Entries of `rows` grouped by (vertex, row): `group_entries[group_offsets[g]..]`.
    group_offsets: Vec<usize>,
    group_entries: Vec<usize>,
    /// Products of merged coefficients: (group a, group b, slot in `values`).
    products: Vec<(u32, u32, u32)>,
    symbolic_matrix: Arc<faer::sparse::SymbolicSparseColMat<usize>>,
    symbolic: Arc<SymbolicCholesky<usize>>,
    value_count: usize,
}

/// The numeric values of a Cholesky factor L, shared by clones of a [`GramFactor`].
type FactorValues = Arc<Vec<f64>>;

/// A factorised Gram matrix for one set of rows: the symbolic structure and the values of L.
#[derive(Clone)]
pub struct GramFactor {
    llt: Option<(Arc<SymbolicCholesky<usize>>, FactorValues)>,
    size: usize,
}

impl GramFactor {
    /// The order of the factorised matrix (its number of constraint rows).
    pub fn size(&self) -> usize {
        self.size
    }

    /// Solves Gλ = rhs in place.
    pub fn solve(&self, rhs: &mut [f64]) {
        if let Some((symbolic, values)) = &self.llt {
            let column = faer::MatMut::from_column_major_slice_mut(rhs, self.size, 1);
            let mut buffer = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
            LltRef::new(symbolic, values).solve_in_place_with_conj(
                Conj::No,
                column,
                Par::Seq,
                MemStack::new(&mut buffer),
            );
        }
    }
}

fn signature(rows: &ConstraintRows) -> (Vec<usize>, Vec<u32>) {
    let offsets = (0..=rows.len())
        .map(|r| if r == 0 { 0 } else { rows.row_end(r - 1) })
        .collect();
    let vertices = (0..rows.len())
        .flat_map(|r| rows.row(r).iter().map(|e| e.0))
        .collect();
    (offsets, vertices)
}

fn singular(e: impl std::fmt::Debug) -> Diagnosis {
    Diagnosis::SingularConstraints(format!("{e:?}"))
}

/// Above this many (vertex, row) groups the merged coefficients are summed in parallel (each
/// group by the same sequential code: bitwise the same for any thread count).
const PARALLEL_GROUPS: usize = 4096;

impl AssemblyPlan {
    /// Whether `rows` have the row lengths and vertices this plan was built for (no allocation).
    fn fits(&self, rows: &ConstraintRows) -> bool {
        let (offsets, vertices) = &self.signature;
        offsets.len() == rows.len() + 1
            && (0..rows.len()).all(|r| offsets[r + 1] == rows.row_end(r))
            && vertices.len() == rows.entries().len()
            && vertices.iter().zip(rows.entries()).all(|(v, e)| *v == e.0)
    }

    fn new(rows: &ConstraintRows, signature: (Vec<usize>, Vec<u32>)) -> Result<Self, Diagnosis> {
        // Every entry as (vertex, row, entry index), sorted: duplicates of a (vertex, row) merge.
        let mut entries: Vec<(u32, u32, usize)> = Vec::new();
        let mut k = 0;
        for r in 0..rows.len() {
            for &(v, _) in rows.row(r) {
                entries.push((v, r as u32, k));
                k += 1;
            }
        }
        entries.sort_unstable();
        let mut group_offsets = vec![0];
        let mut group_entries = Vec::with_capacity(entries.len());
        let mut group_key: Vec<(u32, u32)> = Vec::new();
        for (i, &(v, r, e)) in entries.iter().enumerate() {
            if i > 0 && (entries[i - 1].0, entries[i - 1].1) != (v, r) {
                group_offsets.push(group_entries.len());
            }
            if group_key.last() != Some(&(v, r)) {
                group_key.push((v, r));
            }
            group_entries.push(e);
        }
        group_offsets.push(group_entries.len());
        // Pairs of groups at the same vertex couple their rows (lower triangle: row ≥ column).
        let mut pairs: Vec<((u32, u32), u32, u32)> = Vec::new();
        let mut start = 0;
        while start < group_key.len() {
            let v = group_key[start].0;
            let mut end = start;
            while end < group_key.len() && group_key[end].0 == v {
                end += 1;
            }
            for a in start..end {
                for b in start..=a {
                    let (ra, rb) = (group_key[a].1, group_key[b].1);
                    pairs.push(((rb.min(ra), ra.max(rb)), a as u32, b as u32));
                }
            }
            start = end;
        }
        // Matrix entries in column-major order; each distinct (col, row) gets one slot.
        pairs.sort_unstable();
        let n = rows.len();
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::new();
        let mut products = Vec::with_capacity(pairs.len());
        let mut last: Option<(u32, u32)> = None;
        for &((col, row), a, b) in &pairs {
            if last != Some((col, row)) {
                row_idx.push(row as usize);
                col_ptr[col as usize + 1] += 1;
                last = Some((col, row));
            }
            products.push((a, b, (row_idx.len() - 1) as u32));
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let value_count = row_idx.len();
        let symbolic_matrix =
            faer::sparse::SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_cholesky(
            symbolic_matrix.as_ref(),
            Side::Lower,
            Default::default(),
            Default::default(),
        )
        .map_err(singular)?;
        let symbolic = Arc::new(symbolic);
        Ok(Self {
            signature,
            group_offsets,
            group_entries,
            products,
            symbolic_matrix: Arc::new(symbolic_matrix),
            symbolic,
            value_count,
        })
    }
}

/// An assembled Gram matrix G = J Jᵀ: its lower triangle in compressed columns (the pattern
/// shared with the assembly plan), for matrix–vector products.
#[derive(Clone)]
pub struct GramMatrix {
    pattern: Arc<faer::sparse::SymbolicSparseColMat<usize>>,
    values: Arc<Vec<f64>>,
}

impl GramMatrix {
    /// The order of the matrix (its number of constraint rows).
    pub fn size(&self) -> usize {
        self.pattern.ncols()
    }

    /// y = G x, from the lower triangle (each off-diagonal entry used for both of its places),
    /// column by column: a fixed order, the same bits for any thread count.
    pub fn times(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        let (col_ptr, row_idx) = (self.pattern.col_ptr(), self.pattern.row_idx());
        for (j, &xj) in x.iter().enumerate() {
            let mut column_sum = 0.0;
            let range = col_ptr[j]..col_ptr[j + 1];
            for (&i, &a) in row_idx[range.clone()].iter().zip(&self.values[range]) {
                y[i] += a * xj;
                if i != j {
                    column_sum += a * x[i];
                }
            }
            y[j] += column_sum;
        }
    }

    /// The diagonal of G.
    pub fn diagonal(&self) -> Vec<f64> {
        let (col_ptr, row_idx) = (self.pattern.col_ptr(), self.pattern.row_idx());
        (0..self.size())
            .map(|j| {
                (col_ptr[j]..col_ptr[j + 1])
                    .find(|&k| row_idx[k] == j)
                    .map_or(0.0, |k| self.values[k])
            })
            .collect()
    }
}

impl GramSolver {
    /// Assembles G = J Jᵀ for `rows` (no factorisation).
    pub fn assemble(&mut self, rows: &ConstraintRows) -> Result<GramMatrix, Diagnosis> {
        if self.plan.as_ref().is_none_or(|p| !p.fits(rows)) {
            self.plan = Some(AssemblyPlan::new(rows, signature(rows))?);
        }
        let plan = self.plan.as_ref().expect("set above");
        let entries = rows.entries();
        // Each group's merged coefficient (one vertex's summed entries in one row), then the
        // products of groups at a vertex summed into their slots, in the plan's fixed order.
        let merge = |w: &[usize]| -> Vector3<f64> {
            plan.group_entries[w[0]..w[1]]
                .iter()
                .map(|&e| entries[e].1)
                .sum()
        };
        let merged: Vec<Vector3<f64>> = if plan.group_offsets.len() > PARALLEL_GROUPS {
            let windows = plan.group_offsets.par_windows(2);
            windows
                .with_min_len(PARALLEL_GROUPS / 4)
                .map(merge)
                .collect()
        } else {
            plan.group_offsets.windows(2).map(merge).collect()
        };
        let mut values = vec![0.0; plan.value_count];
        for &(a, b, slot) in &plan.products {
            values[slot as usize] += merged[a as usize].dot(&merged[b as usize]);
        }
        Ok(GramMatrix {
            pattern: Arc::clone(&plan.symbolic_matrix),
            values: Arc::new(values),
        })
    }

    /// Assembles and factorises G = J Jᵀ for `rows`.
    pub fn factorize(&mut self, rows: &ConstraintRows) -> Result<GramFactor, Diagnosis> {
        let n = rows.len();
        if n == 0 {
            return Ok(GramFactor { llt: None, size: 0 });
        }
        let gram = self.assemble(rows)?;
        let symbolic = &self.plan.as_ref().expect("assembled above").symbolic;
        let matrix =
            faer::sparse::SparseColMatRef::new(gram.pattern.as_ref().as_ref(), &gram.values);
        let factor = factorize_numeric_llt(symbolic, matrix).map_err(singular)?;
        Ok(GramFactor {
            llt: Some((Arc::clone(symbolic), Arc::new(factor))),
            size: n,
        })
    }
}

/// Removes from `field` its components along the constraint gradients: field ← field − Jᵀ G⁻¹ J field.
pub fn project_onto_tangent(
    rows: &ConstraintRows,
    factor: &GramFactor,
    field: &mut [Vector3<f64>],
) {
    if rows.is_empty() {
        return;
    }
    let mut lambda = rows.apply(field);
    factor.solve(&mut lambda);
    rows.add_transpose(&lambda, -1.0, field);
}

/// The orthogonal projector onto the constraint tangent space at one configuration: its rows
/// and factorised Gram matrix, kept for repeated projections (Krylov methods, Lanczos).
pub struct TangentProjector {
    /// The constraint rows at the configuration.
    pub rows: ConstraintRows,
    factor: GramFactor,
}

impl TangentProjector {
    /// The projector for `rows` with their factorised Gram matrix.
    pub fn new(rows: ConstraintRows, factor: GramFactor) -> Self {
        Self { rows, factor }
    }

    /// field ← P field.
    pub fn project(&self, field: &mut [Vector3<f64>]) {
        project_onto_tangent(&self.rows, &self.factor, field);
    }

    /// The multipliers λ = G⁻¹ J field of the normal component Jᵀλ of `field`.
    pub fn multipliers(&self, field: &[Vector3<f64>]) -> Vec<f64> {
        let mut lambda = self.rows.apply(field);
        self.factor.solve(&mut lambda);
        lambda
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_removes_the_constrained_components() {
        // Two constraints on three vertices: x-coordinate sum of vertices 0,1 and z of vertex 1,2.
        let mut rows = ConstraintRows::new();
        rows.push(0.0, [(0, Vector3::x()), (1, Vector3::x())]);
        rows.push(0.0, [(1, Vector3::z()), (2, Vector3::new(0.0, 0.0, 2.0))]);
        let factor = GramSolver::default().factorize(&rows).unwrap();
        let mut field = vec![
            Vector3::new(1.0, 2.0, 3.0),
            Vector3::new(-4.0, 5.0, 6.0),
            Vector3::new(7.0, -8.0, 9.0),
        ];
        let before = field.clone();
        project_onto_tangent(&rows, &factor, &mut field);
        for value in rows.apply(&field) {
            assert!(value.abs() < 1e-13);
        }
        // Projection is idempotent and leaves unconstrained directions alone.
        assert_eq!(field[0].y, before[0].y);
        let again = {
            let mut f = field.clone();
            project_onto_tangent(&rows, &factor, &mut f);
            f
        };
        for (a, b) in again.iter().zip(&field) {
            assert!((a - b).norm() < 1e-13);
        }
    }

    #[test]
    fn gram_matrix_merges_repeated_vertices_within_a_row() {
        // Row 0 names vertex 0 twice: its gradient there is the sum (x + 2y).
        let mut rows = ConstraintRows::new();
        rows.push(
            0.0,
            [
                (0, Vector3::x()),
                (1, Vector3::z()),
                (0, Vector3::new(0.0, 2.0, 0.0)),
            ],
        );
        rows.push(0.0, [(0, Vector3::y()), (2, Vector3::x())]);
        let factor = GramSolver::default().factorize(&rows).unwrap();
        // Dense G: G00 = |x+2y|² + |z|² = 6, G01 = (x+2y)·y = 2, G11 = 2.
        let mut rhs = [6.0 * 1.0 + 2.0 * 2.0, 2.0 * 1.0 + 2.0 * 2.0]; // G·[1, 2]
        factor.solve(&mut rhs);
        assert!(
            (rhs[0] - 1.0).abs() < 1e-14 && (rhs[1] - 2.0).abs() < 1e-14,
            "{rhs:?}"
        );
    }

    #[test]
    fn dependent_constraints_are_reported_not_panicked() {
        let mut rows = ConstraintRows::new();
        rows.push(0.0, [(0, Vector3::x())]);
        rows.push(0.0, [(0, Vector3::x())]);
        assert!(GramSolver::default().factorize(&rows).is_err());
    }
}
