//! The Newton step on a constraint manifold with an assembled Hessian: the KKT system
//!
//!   [ H + σI   Jᵀ ] [p]   [b]
//!   [ J      −δI  ] [μ] = [0]
//!
//! (H the Lagrangian Hessian, J the constraint rows, σ ≥ 0 a Levenberg shift, δ > 0 a small
//! dual regularisation). When H + σI is positive definite on the tangent space of J the matrix
//! has n positive and m negative eigenvalues, and an LDLᵀ factorisation without pivoting exists
//! for any symmetric ordering (quasi-definite for δ > 0 once H + σI is definite), so faer's
//! sparse LDLᵀ with its AMD ordering is used. Its dynamic regularisation is told the expected
//! signs (+ for positions, − for multipliers): a pivot of the wrong sign is replaced instead of
//! being divided by, and the step then fails the residual check ([`KktSolution::residual`]),
//! which tells the caller to raise σ.
//!
//! The assembly plan (which added block entry lands in which matrix slot) and the symbolic
//! factorisation are computed once per sparsity pattern. The numeric factorisation and solves
//! run on one thread (`Par::Seq`) and each entry is summed in the order its parts were added,
//! so the result is bitwise the same for any thread count.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, supernodal, CholeskySymbolicParams, LdltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Par, Side};
use nalgebra::Vector3;

use crate::constraint::ConstraintRows;
use crate::error::Diagnosis;
use crate::sparse_hessian::SparseHessian;

type V3 = Vector3<f64>;

/// Factorises and solves KKT systems, reusing the plan while the sparsity pattern holds.
pub struct KktSolver {
    plan: Option<Plan>,
    /// Relative residual at which iterative refinement stops.
    tolerance: f64,
}

impl Default for KktSolver {
    fn default() -> Self {
        Self::with_tolerance(REFINEMENT_TOLERANCE)
    }
}

/// Where every added value goes, for one pattern of Hessian blocks and constraint rows.
struct Plan {
    block_pattern: Vec<(u32, u32)>,
    row_pattern: Vec<u32>,
    row_ends: Vec<usize>,
    /// 9 slots per block (column-major within it; `u32::MAX` for a diagonal block's upper part).
    block_slots: Vec<u32>,
    /// 3 slots per constraint-row entry.
    row_slots: Vec<u32>,
    /// The slot of each diagonal entry.
    diagonal_slots: Vec<u32>,
    /// The pattern in the symbolic factorisation's (AMD) order, lower triangle.
    matrix: SymbolicSparseColMat<usize>,
    symbolic: SymbolicCholesky<usize>,
    /// Expected pivot signs, in the permuted order.
    signs: Vec<i8>,
    /// Buffers kept between factorisations of this pattern (the factor is 24 MB on the
    /// (27,31) plate: allocating it afresh cost a page fault per 4 kB every time).
    buffers: Buffers,
}

/// The matrix values, the factor and faer's scratch memory of one plan.
struct Buffers {
    values: Vec<f64>,
    factor: Vec<f64>,
    factorize_scratch: MemBuffer,
    solve_scratch: MemBuffer,
}

fn symbolic_error(e: impl std::fmt::Debug) -> Diagnosis {
    Diagnosis::SingularConstraints(format!("KKT symbolic factorisation: {e:?}"))
}

/// The supernodal symbolic factorisation (AMD ordering) of the pattern given by (column, row)
/// `coordinates` (lower triangle), and the new position of each unknown in its ordering.
fn amd_symbolic(
    coordinates: &[(u32, u32)],
    size: usize,
) -> Result<(SymbolicCholesky<usize>, Vec<u32>), Diagnosis> {
    let mut sorted = coordinates.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    let mut col_ptr = vec![0usize; size + 1];
    for &(col, _) in &sorted {
        col_ptr[col as usize + 1] += 1;
    }
    for c in 0..size {
        col_ptr[c + 1] += col_ptr[c];
    }
    let row_idx = sorted.iter().map(|&(_, row)| row as usize).collect();
    let pattern = SymbolicSparseColMat::new_checked(size, size, col_ptr, None, row_idx);
    // Supernodal always, so the numeric factorisation can be called directly and report how
    // many pivots had the wrong sign (the inertia test).
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    let symbolic = factorize_symbolic_cholesky(
        pattern.as_ref(),
        Side::Lower,
        SymmetricOrdering::Amd,
        params,
    )
    .map_err(symbolic_error)?;
    let inverse = match symbolic.perm() {
        Some(perm) => perm.arrays().1.iter().map(|&i| i as u32).collect(),
        None => (0..size as u32).collect(),
    };
    Ok((symbolic, inverse))
}

/// The step p and multipliers μ of one KKT solve.
pub struct KktSolution {
    /// The position part p.
    pub step: Vec<V3>,
    /// The multiplier part μ.
    pub multipliers: Vec<f64>,
    /// ‖K·(p, μ) − (b, 0)‖ / ‖b‖: round-off (≈ 1e-12 or less) when the factorisation needed no
    /// pivot replaced; large when H + σI was not definite on the tangent space.
    pub residual: f64,
    /// Pivots of the wrong sign that the factorisation replaced: 0 exactly when the matrix has
    /// the KKT inertia (n positive, m negative), i.e. H + σI is definite on the tangent space.
    pub replaced_pivots: usize,
    /// Refinement steps taken after the first solve.
    pub refinements: usize,
}

fn pattern(rows: &ConstraintRows) -> (Vec<u32>, Vec<usize>) {
    let vertices = (0..rows.len())
        .flat_map(|r| rows.row(r).iter().map(|e| e.0))
        .collect();
    let ends = (0..rows.len()).map(|r| rows.row_end(r)).collect();
    (vertices, ends)
}

impl Plan {
    fn new(
        hessian: &SparseHessian,
        rows: &ConstraintRows,
        vertices: usize,
    ) -> Result<Self, Diagnosis> {
        let n = 3 * vertices;
        let size = n + rows.len();
        // (column, row) of every value added, in the order values are added.
        let mut coordinates: Vec<(u32, u32)> = Vec::new();
        for &(i, j, _) in hessian.blocks() {
            for c in 0..3 {
                for r in 0..3 {
                    if i == j && r < c {
                        continue;
                    }
                    coordinates.push((3 * j + c as u32, 3 * i + r as u32));
                }
            }
        }
        let hessian_values = coordinates.len();
        for k in 0..rows.len() {
            for &(v, _) in rows.row(k) {
                for c in 0..3 {
                    coordinates.push((3 * v + c, (n + k) as u32));
                }
            }
        }
        let row_values = coordinates.len() - hessian_values;
        coordinates.extend((0..size as u32).map(|d| (d, d)));
        let (symbolic, inverse) = amd_symbolic(&coordinates, size)?;
        for c in &mut coordinates {
            let (a, b) = (inverse[c.0 as usize], inverse[c.1 as usize]);
            *c = (a.min(b), a.max(b));
        }
        let mut order: Vec<u32> = (0..coordinates.len() as u32).collect();
        order.sort_unstable_by_key(|&k| coordinates[k as usize]);
        let mut slot_of = vec![0u32; coordinates.len()];
        let mut col_ptr = vec![0usize; size + 1];
        let mut row_idx = Vec::new();
        let mut last = None;
        for &k in &order {
            let (col, row) = coordinates[k as usize];
            if last != Some((col, row)) {
                row_idx.push(row as usize);
                col_ptr[col as usize + 1] += 1;
                last = Some((col, row));
            }
            slot_of[k as usize] = (row_idx.len() - 1) as u32;
        }
        for c in 0..size {
            col_ptr[c + 1] += col_ptr[c];
        }
        // Re-expand the Hessian slots to 9 per block (skipped upper entries marked).
        let mut block_slots = Vec::with_capacity(9 * hessian.len());
        let mut next = 0;
        for &(i, j, _) in hessian.blocks() {
            for c in 0..3 {
                for r in 0..3 {
                    if i == j && r < c {
                        block_slots.push(u32::MAX);
                    } else {
                        block_slots.push(slot_of[next]);
                        next += 1;
                    }
                }
            }
        }
        let row_slots = slot_of[hessian_values..hessian_values + row_values].to_vec();
        let diagonal_slots = slot_of[hessian_values + row_values..].to_vec();
        let value_count = row_idx.len();
        let matrix = SymbolicSparseColMat::new_checked(size, size, col_ptr, None, row_idx);
        let mut signs = vec![0i8; size];
        for (old, &new) in inverse.iter().enumerate() {
            signs[new as usize] = if old < n { 1 } else { -1 };
        }
        let (row_pattern, row_ends) = pattern(rows);
        let SymbolicCholeskyRaw::Supernodal(supernodal_symbolic) = symbolic.raw() else {
            unreachable!("amd_symbolic forces a supernodal factorisation")
        };
        let buffers = Buffers {
            values: vec![0.0; value_count],
            factor: vec![0.0; symbolic.len_val()],
            factorize_scratch: MemBuffer::new(
                supernodal::factorize_supernodal_numeric_ldlt_scratch::<usize, f64>(
                    supernodal_symbolic,
                    Par::Seq,
                    Default::default(),
                ),
            ),
            solve_scratch: MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq)),
        };
        Ok(Self {
            block_pattern: hessian.blocks().iter().map(|b| (b.0, b.1)).collect(),
            row_pattern,
            row_ends,
            block_slots,
            row_slots,
            diagonal_slots,
            matrix,
            symbolic,
            signs,
            buffers,
        })
    }

    fn fits(&self, hessian: &SparseHessian, rows: &ConstraintRows) -> bool {
        let (vertices, ends) = pattern(rows);
        self.row_ends == ends
            && self.row_pattern == vertices
            && self.block_pattern.len() == hessian.len()
            && self
                .block_pattern
                .iter()
                .zip(hessian.blocks())
                .all(|(p, b)| *p == (b.0, b.1))
    }
}

impl KktSolver {
    /// A solver whose iterative refinement stops at the relative residual `tolerance` (or
    /// after three refinements).
    pub fn with_tolerance(tolerance: f64) -> Self {
        Self {
            plan: None,
            tolerance,
        }
    }

    /// Solves the KKT system for the position right-hand side `rhs` with shift `shift` (σ) and
    /// dual regularisation `dual_shift` (δ > 0).
    pub fn solve(
        &mut self,
        hessian: &SparseHessian,
        rows: &ConstraintRows,
        shift: f64,
        dual_shift: f64,
        rhs: &[V3],
    ) -> Result<KktSolution, Diagnosis> {
        let vertices = rhs.len();
        if self.plan.as_ref().is_none_or(|p| !p.fits(hessian, rows)) {
            self.plan = Some(Plan::new(hessian, rows, vertices)?);
        }
        let plan = self.plan.as_mut().expect("set above");
        let n = 3 * vertices;
        let Buffers {
            values,
            factor,
            factorize_scratch,
            solve_scratch,
        } = &mut plan.buffers;
        values.fill(0.0);
        for (b, &(_, _, m)) in hessian.blocks().iter().enumerate() {
            for c in 0..3 {
                for r in 0..3 {
                    let slot = plan.block_slots[9 * b + 3 * c + r];
                    if slot != u32::MAX {
                        values[slot as usize] += m[(r, c)];
                    }
                }
            }
        }
        let mut k = 0;
        for row in 0..rows.len() {
            for (_, g) in rows.row(row) {
                for c in 0..3 {
                    values[plan.row_slots[k] as usize] += g[c];
                    k += 1;
                }
            }
        }
        for (d, &slot) in plan.diagonal_slots.iter().enumerate() {
            values[slot as usize] += if d < n { shift } else { -dual_shift };
        }
        let matrix = SparseColMatRef::new(plan.matrix.as_ref(), values);
        let symbolic = &plan.symbolic;
        let regularization = LdltRegularization {
            dynamic_regularization_signs: Some(&plan.signs),
            dynamic_regularization_delta: 1.0,
            dynamic_regularization_epsilon: 0.0,
        };
        let SymbolicCholeskyRaw::Supernodal(supernodal_symbolic) = symbolic.raw() else {
            unreachable!("the plan forces a supernodal factorisation")
        };
        // (faer zeroes the factor itself before adding into it.)
        let info = supernodal::factorize_supernodal_numeric_ldlt(
            factor,
            matrix,
            regularization,
            supernodal_symbolic,
            Par::Seq,
            MemStack::new(factorize_scratch),
            Default::default(),
        )
        .map_err(|e| Diagnosis::SingularConstraints(format!("KKT factorisation: {e:?}")))?;
        let ldlt = LdltRef::new(symbolic, factor);
        let size = n + rows.len();
        let mut b = vec![0.0; size];
        for (v, r) in rhs.iter().enumerate() {
            b[3 * v..3 * v + 3].copy_from_slice(r.as_slice());
        }
        // The solve applies the symbolic's permutation itself.
        let mut solve = |x: &mut [f64]| {
            let column = faer::MatMut::from_column_major_slice_mut(x, size, 1);
            let stack = MemStack::new(solve_scratch);
            ldlt.solve_in_place_with_conj(Conj::No, column, Par::Seq, stack);
        };
        let mut x = b.clone();
        solve(&mut x);
        // Iterative refinement with the same factors: the dual regularisation δ makes the
        // factors ill-conditioned (round-off ≈ ε/δ in a plain solve; each refinement contracts
        // the residual by about 1e-4 on the plate), refinement removes that; it cannot repair a
        // factorisation whose pivots were replaced (the residual stays).
        let mut residual = residual_vector(hessian, rows, shift, dual_shift, &x, &b);
        let scale = norm(&b).max(f64::MIN_POSITIVE);
        let mut refinements = 0;
        while refinements < MAX_REFINEMENTS && norm(&residual) > self.tolerance * scale {
            solve(&mut residual);
            x.iter_mut().zip(&residual).for_each(|(x, d)| *x += d);
            residual = residual_vector(hessian, rows, shift, dual_shift, &x, &b);
            refinements += 1;
        }
        let step: Vec<V3> = (0..vertices)
            .map(|v| V3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]))
            .collect();
        let multipliers = x[n..].to_vec();
        let residual = norm(&residual) / scale;
        Ok(KktSolution {
            step,
            multipliers,
            residual,
            replaced_pivots: info.dynamic_regularization_count,
            refinements,
        })
    }
}

/// Refinement steps after the first solve, at most.
const MAX_REFINEMENTS: usize = 3;

/// The default relative KKT residual at which refinement stops: a Newton step needs no more
/// (inexact Newton keeps its quadratic rate while the residual is below the gradient's norm),
/// and it is 1e4 below `sparse_newton`'s test for a failed factorisation (1e-6).
pub const REFINEMENT_TOLERANCE: f64 = 1e-10;

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// b − K·x for the KKT matrix K, x = (p, μ) flattened.
fn residual_vector(
    hessian: &SparseHessian,
    rows: &ConstraintRows,
    shift: f64,
    dual_shift: f64,
    x: &[f64],
    b: &[f64],
) -> Vec<f64> {
    let vertices = (x.len() - rows.len()) / 3;
    let n = 3 * vertices;
    let step: Vec<V3> = (0..vertices)
        .map(|v| V3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]))
        .collect();
    let multipliers = &x[n..];
    let mut primal = hessian.apply(&step);
    for (r, p) in primal.iter_mut().zip(&step) {
        *r += p * shift;
    }
    rows.add_transpose(multipliers, 1.0, &mut primal);
    let dual = rows.apply(&step);
    let mut out = b.to_vec();
    for (v, r) in primal.iter().enumerate() {
        for c in 0..3 {
            out[3 * v + c] -= r[c];
        }
    }
    for (k, (j, m)) in dual.iter().zip(multipliers).enumerate() {
        out[n + k] -= j - dual_shift * m;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector, Matrix3};

    /// A small random SPD block Hessian with two constraint rows, against a dense solve.
    #[test]
    fn kkt_step_matches_the_dense_solution() {
        let mut rng = crate::testing::SplitMix64::new(5);
        let vertices = 4;
        let mut h = SparseHessian::new();
        let mut dense = DMatrix::<f64>::zeros(3 * vertices + 2, 3 * vertices + 2);
        for (i, j) in [(0u32, 0u32), (1, 0), (1, 1), (2, 2), (3, 1), (3, 3), (2, 0)] {
            let mut m = Matrix3::from_fn(|_, _| rng.symmetric(0.3));
            if i == j {
                m = m * m.transpose() + Matrix3::identity() * 2.0;
            }
            h.add(i, j, m);
            for r in 0..3 {
                for c in 0..3 {
                    let (a, b) = (3 * i as usize + r, 3 * j as usize + c);
                    dense[(a, b)] += m[(r, c)];
                    if i != j {
                        dense[(b, a)] += m[(r, c)];
                    }
                }
            }
        }
        let mut rows = ConstraintRows::new();
        rows.push(0.0, [(0, V3::new(1.0, 0.5, 0.0)), (2, V3::z())]);
        rows.push(0.0, [(1, V3::y()), (3, V3::new(0.0, -1.0, 2.0))]);
        let n = 3 * vertices;
        for k in 0..2 {
            for &(v, g) in rows.row(k) {
                for c in 0..3 {
                    dense[(n + k, 3 * v as usize + c)] = g[c];
                    dense[(3 * v as usize + c, n + k)] = g[c];
                }
            }
        }
        let (shift, dual) = (0.1, 1e-9);
        for d in 0..n + 2 {
            dense[(d, d)] += if d < n { shift } else { -dual };
        }
        let rhs: Vec<V3> = (0..vertices).map(|_| rng.vector(1.0)).collect();
        let mut b = DVector::zeros(n + 2);
        for (v, r) in rhs.iter().enumerate() {
            for c in 0..3 {
                b[3 * v + c] = r[c];
            }
        }
        let expected = dense.lu().solve(&b).unwrap();
        let mut solver = KktSolver::default();
        for _ in 0..2 {
            // The second solve reuses the plan.
            let solution = solver.solve(&h, &rows, shift, dual, &rhs).unwrap();
            for v in 0..vertices {
                for c in 0..3 {
                    assert!((solution.step[v][c] - expected[3 * v + c]).abs() < 1e-12);
                }
            }
            assert!((solution.multipliers[1] - expected[n + 1]).abs() < 1e-12);
            assert!(solution.residual < 1e-13, "{}", solution.residual);
        }
    }

    /// Nearly parallel rows with a small dual shift δ: the Schur complement J H⁻¹ Jᵀ has an
    /// eigenvalue ≈ 1e-12 < δ, the multiplier pivots are ≈ −δ and a plain solve leaves a
    /// relative residual ≈ 5e-6 (round-off ≈ ε·|K|/δ). Refinement must then run and stop as
    /// soon as the residual is within the tolerance asked for; a tighter tolerance must take
    /// more refinements and reach a smaller residual. (The residual is computed apart from the
    /// factors, from the blocks and rows themselves.)
    #[test]
    fn refinement_runs_until_the_requested_residual() {
        let mut h = SparseHessian::new();
        for v in 0..3u32 {
            let diagonal = V3::new(1.0, 1e3, 1e-3) * (1.0 + v as f64);
            h.add(v, v, Matrix3::from_diagonal(&diagonal));
        }
        h.add(
            1,
            0,
            Matrix3::from_fn(|r, c| 0.1 * (r as f64 - c as f64 + 0.5)),
        );
        let mut rows = ConstraintRows::new();
        rows.push(0.0, [(0, V3::new(1.0, 1.0, 0.3)), (1, V3::x())]);
        rows.push(0.0, [(0, V3::new(1.0, 1.0 + 1e-6, 0.3)), (1, V3::x())]);
        rows.push(0.0, [(2, V3::new(0.0, 2.0, 1.0))]);
        let rhs = vec![
            V3::new(1.0, -2.0, 0.5),
            V3::new(0.3, 0.0, 1.0),
            V3::new(0.1, 0.7, -0.2),
        ];
        let solve = |tolerance: f64| {
            let mut solver = KktSolver::with_tolerance(tolerance);
            solver.solve(&h, &rows, 0.0, 1e-10, &rhs).unwrap()
        };
        let plain = solve(1.0);
        assert_eq!(plain.refinements, 0);
        assert!(
            plain.residual > 1e-7,
            "plain solve already exact: {}",
            plain.residual
        );
        let loose = solve(1e-10);
        let tight = solve(1e-15);
        assert!(
            loose.refinements >= 1 && loose.residual <= 1e-10,
            "{}",
            loose.residual
        );
        assert!(tight.residual <= 1e-15, "{}", tight.residual);
        assert!(tight.refinements > loose.refinements);
    }
}
