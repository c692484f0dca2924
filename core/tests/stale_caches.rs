//! Caches keyed on the sparsity pattern or the topology must notice a topology change that keeps
//! every count (a T1 keeps the numbers of cells, faces and vertices and rewires them).

use epivm_core::constraint::ConstraintRows;
use epivm_core::projection::GramSolver;
use nalgebra::Vector3;

/// Rows of `lengths` entries over `vertices` vertices, the vertex of entry k of row r from `pick`.
fn rows(lengths: &[usize], pick: impl Fn(usize, usize) -> u32) -> ConstraintRows {
    let mut rows = ConstraintRows::new();
    for (r, &n) in lengths.iter().enumerate() {
        let entries = (0..n).map(|k| {
            let v = pick(r, k);
            let g = Vector3::new(1.0 + v as f64, (r + k) as f64 * 0.3, -0.5 + 0.1 * k as f64);
            (v, g)
        });
        rows.push(0.1 * r as f64, entries);
    }
    rows
}

fn solve(solver: &mut GramSolver, rows: &ConstraintRows) -> Vec<f64> {
    let factor = solver.factorize(rows).unwrap();
    let mut rhs: Vec<f64> = (0..rows.len()).map(|r| 1.0 + r as f64).collect();
    factor.solve(&mut rhs);
    rhs
}

/// Regression guard: the Gram assembly plan and symbolic Cholesky are reused only for the same
/// pattern, so rows with the same counts and lengths but other vertices (cells that swapped
/// neighbours) get a new plan and the same solution as a fresh solver.
#[test]
fn gram_plan_is_not_reused_for_rows_with_equal_counts_and_other_vertices() {
    let lengths = [4, 4, 4, 4];
    // Before: cells 0-1 and 2-3 share vertices; after: 0-2 and 1-3 do (same row lengths).
    let before = rows(&lengths, |r, k| ((r / 2) * 4 + (r % 2) * 2 + k) as u32);
    let after = rows(&lengths, |r, k| ((r % 2) * 4 + (r / 2) * 2 + k) as u32);
    let mut cached = GramSolver::default();
    let first = solve(&mut cached, &before);
    assert_eq!(first, solve(&mut GramSolver::default(), &before));
    let reused = solve(&mut cached, &after);
    let fresh = solve(&mut GramSolver::default(), &after);
    assert_eq!(reused, fresh);
    assert_ne!(first, fresh, "the patterns differ, so do the solutions");
}
