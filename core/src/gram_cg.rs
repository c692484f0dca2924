//! Conjugate gradients on an assembled Gram system G λ = b, G = J Jᵀ, with Jacobi (diagonal)
//! preconditioning.
//!
//! Why: the numeric Cholesky factorisation of G grows faster than the cell count (its fill on a
//! closed surface), and a solver iteration needs G at every new state. The volume rows of
//! neighbouring cells overlap only through shared vertices, so the diagonally scaled G is well
//! conditioned whatever the size: on the (12,0) and (23,0) shells Jacobi-CG reaches a relative
//! residual of 1e-14 in 36 and 38 iterations, each one product with the assembled matrix, O(cells).
//! Everything here is sequential and in a fixed order: the result does not depend on the
//! thread count.

use crate::projection::GramMatrix;

/// The outcome of one conjugate-gradient solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CgOutcome {
    /// Iterations taken (each one product with G).
    pub iterations: usize,
    /// Whether ‖b − Gλ‖₂ ≤ tolerance · ‖b‖₂ was reached.
    pub converged: bool,
}

/// Σ aᵢbᵢ in index order, from −0.0 as the standard library's float sum starts (the fused
/// pass of `solve_jacobi_cg` sums the same way).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(-0.0, |sum, (x, y)| sum + x * y)
}

/// Solves G λ = `rhs` in place, from λ₀ = D⁻¹b (D the diagonal of G), to
/// ‖b − Gλ‖₂ ≤ `tolerance`·‖b‖₂ within `max_iterations`. On failure `rhs` holds the last
/// iterate and the caller falls back to a direct factorisation. A non-positive diagonal or
/// curvature (dependent rows, non-finite values) ends the solve unconverged.
pub fn solve_jacobi_cg(
    gram: &GramMatrix,
    rhs: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
) -> CgOutcome {
    let mut outcome = CgOutcome {
        iterations: 0,
        converged: false,
    };
    let b = rhs.to_vec();
    let b_norm = dot(&b, &b).sqrt();
    if b_norm == 0.0 {
        outcome.converged = true;
        return outcome;
    }
    let inverse_diagonal: Vec<f64> = gram.diagonal().iter().map(|d| 1.0 / d).collect();
    if !inverse_diagonal.iter().all(|d| d.is_finite() && *d > 0.0) {
        return outcome;
    }
    let goal = tolerance * b_norm;
    let lambda = rhs;
    for (l, d) in lambda.iter_mut().zip(&inverse_diagonal) {
        *l *= d;
    }
    let mut q = vec![0.0; b.len()];
    gram.times(lambda, &mut q);
    let mut r: Vec<f64> = b.iter().zip(&q).map(|(b, q)| b - q).collect();
    let mut p: Vec<f64> = r
        .iter()
        .zip(&inverse_diagonal)
        .map(|(r, d)| r * d)
        .collect();
    let mut rz = dot(&r, &p);
    let mut rr = dot(&r, &r);
    loop {
        if rr.sqrt() <= goal {
            outcome.converged = true;
            return outcome;
        }
        if outcome.iterations == max_iterations {
            return outcome;
        }
        outcome.iterations += 1;
        gram.times(&p, &mut q);
        let pq = dot(&p, &q);
        if !(pq > 0.0 && rz.is_finite()) {
            return outcome;
        }
        let alpha = rz / pq;
        // One pass: the update of λ and r, the preconditioned residual z = D⁻¹r (kept in q,
        // whose product is used up) and both of its dot products, each summed in index order
        // as `dot` sums (the same bits as separate passes).
        let (mut rz_next, mut rr_next) = (-0.0, -0.0);
        let updates = lambda.iter_mut().zip(r.iter_mut());
        let directions = p.iter().zip(q.iter_mut()).zip(&inverse_diagonal);
        for ((l, r), ((p, q), d)) in updates.zip(directions) {
            *l += alpha * p;
            *r -= alpha * *q;
            let z = *r * d;
            *q = z;
            rz_next += *r * z;
            rr_next += *r * *r;
        }
        let beta = rz_next / rz;
        (rz, rr) = (rz_next, rr_next);
        for (p, z) in p.iter_mut().zip(&q) {
            *p = z + beta * *p;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraint::ConstraintRows;
    use crate::projection::GramSolver;
    use nalgebra::Vector3;

    /// Rows of a chain of overlapping constraints on `n + 1` vertices.
    fn chain(n: usize) -> ConstraintRows {
        let mut rows = ConstraintRows::new();
        for r in 0..n {
            let t = r as f64;
            let a = Vector3::new(1.0 + 0.3 * t.sin(), 0.3, -0.2);
            let b = Vector3::new(-0.5, 1.0 + 0.3 * t.cos(), 0.1);
            rows.push(0.0, [(r as u32, a), (r as u32 + 1, b)]);
        }
        rows
    }

    /// ‖b − Gλ‖/‖b‖ with G applied as J(Jᵀλ), independently of the assembled matrix.
    fn relative_residual(rows: &ConstraintRows, lambda: &[f64], b: &[f64], vertices: usize) -> f64 {
        let mut field = vec![Vector3::zeros(); vertices];
        rows.add_transpose(lambda, 1.0, &mut field);
        let g = rows.apply(&field);
        let r: Vec<f64> = b.iter().zip(&g).map(|(b, g)| b - g).collect();
        (dot(&r, &r) / dot(b, b)).sqrt()
    }

    #[test]
    fn the_assembled_product_is_j_times_j_transpose() {
        let rows = chain(30);
        let gram = GramSolver::default().assemble(&rows).unwrap();
        let x: Vec<f64> = (0..30).map(|i| (i as f64 * 0.7).cos()).collect();
        let mut y = vec![0.0; 30];
        gram.times(&x, &mut y);
        let mut field = vec![Vector3::zeros(); 31];
        rows.add_transpose(&x, 1.0, &mut field);
        for (a, b) in y.iter().zip(rows.apply(&field)) {
            assert!((a - b).abs() < 1e-14, "{a} vs {b}");
        }
        // The diagonal is |∇g_r|²: here |a|² + |b|² of each row.
        let d = gram.diagonal();
        let row0 = rows.row(0);
        assert!((d[0] - row0[0].1.norm_squared() - row0[1].1.norm_squared()).abs() < 1e-15);
    }

    #[test]
    fn jacobi_cg_reaches_round_off_and_agrees_with_the_direct_solve() {
        let (n, vertices) = (400, 401);
        let rows = chain(n);
        let gram = GramSolver::default().assemble(&rows).unwrap();
        let b: Vec<f64> = (0..n).map(|i| ((i * 7) % 13) as f64 - 6.0).collect();
        let mut lambda = b.clone();
        let outcome = solve_jacobi_cg(&gram, &mut lambda, 1e-14, 200);
        assert!(outcome.converged, "{outcome:?}");
        assert!(relative_residual(&rows, &lambda, &b, vertices) < 1e-13);
        let mut direct = b.clone();
        GramSolver::default()
            .factorize(&rows)
            .unwrap()
            .solve(&mut direct);
        let worst = lambda.iter().zip(&direct).map(|(a, d)| (a - d).abs());
        assert!(worst.fold(0.0, f64::max) < 1e-11);
    }

    #[test]
    fn too_few_iterations_and_dependent_rows_are_reported_unconverged() {
        let rows = chain(100);
        let gram = GramSolver::default().assemble(&rows).unwrap();
        let mut lambda = vec![1.0; 100];
        assert!(!solve_jacobi_cg(&gram, &mut lambda, 1e-14, 2).converged);
        let mut zero = vec![0.0; 100];
        let outcome = solve_jacobi_cg(&gram, &mut zero, 1e-14, 2);
        assert!(outcome.converged && zero.iter().all(|v| *v == 0.0));
        // A row with a zero gradient makes G singular: its diagonal is 0.
        let mut singular = chain(3);
        singular.push(0.0, [(9, Vector3::zeros())]);
        let gram = GramSolver::default().assemble(&singular).unwrap();
        let mut lambda = vec![1.0; 4];
        assert!(!solve_jacobi_cg(&gram, &mut lambda, 1e-14, 50).converged);
    }

    /// Textbook Jacobi-preconditioned CG, one vector operation per pass, from the same start:
    /// the reference for the fused pass's bits.
    fn textbook_cg(gram: &GramMatrix, b: &[f64], tolerance: f64) -> (Vec<f64>, usize) {
        let sum = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
        let d: Vec<f64> = gram.diagonal().iter().map(|d| 1.0 / d).collect();
        let mut lambda: Vec<f64> = b.iter().zip(&d).map(|(b, d)| b * d).collect();
        let mut q = vec![0.0; b.len()];
        gram.times(&lambda, &mut q);
        let mut r: Vec<f64> = b.iter().zip(&q).map(|(b, q)| b - q).collect();
        let mut z: Vec<f64> = r.iter().zip(&d).map(|(r, d)| r * d).collect();
        let mut p = z.clone();
        let mut rz = sum(&r, &z);
        let goal = tolerance * sum(b, b).sqrt();
        let mut iterations = 0;
        while sum(&r, &r).sqrt() > goal {
            iterations += 1;
            gram.times(&p, &mut q);
            let alpha = rz / sum(&p, &q);
            for i in 0..b.len() {
                lambda[i] += alpha * p[i];
            }
            for i in 0..b.len() {
                r[i] -= alpha * q[i];
            }
            for i in 0..b.len() {
                z[i] = r[i] * d[i];
            }
            let rz_next = sum(&r, &z);
            let beta = rz_next / rz;
            rz = rz_next;
            for i in 0..b.len() {
                p[i] = z[i] + beta * p[i];
            }
        }
        (lambda, iterations)
    }

    #[test]
    fn the_fused_pass_gives_the_textbook_iterates_bitwise() {
        let rows = chain(300);
        let gram = GramSolver::default().assemble(&rows).unwrap();
        let b: Vec<f64> = (0..300)
            .map(|i| ((i * 11) % 17) as f64 * 0.3 - 2.0)
            .collect();
        for tolerance in [1e-5, 1e-14] {
            let (expected, iterations) = textbook_cg(&gram, &b, tolerance);
            let mut lambda = b.clone();
            let outcome = solve_jacobi_cg(&gram, &mut lambda, tolerance, 200);
            assert!(outcome.converged && iterations > 3, "{outcome:?}");
            assert_eq!(outcome.iterations, iterations, "tolerance {tolerance}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&lambda), bits(&expected), "tolerance {tolerance}");
        }
    }
}
