//! The shells' stability across sizes: the lowest eigenvalue λ1 of the constrained Hessian of
//! each relaxed `stability` shell (rigid motions deflated). λ1 < 0 would mark the size at which
//! the relaxed state stops being a minimum; λ1 ∝ cells^p with p < 0 tells how fast the softest
//! deformation softens as the shells grow.

use super::fig5::{Row, Set};
use crate::commands::bench::log_slope;

/// λ1 of a `stability` row (NaN for the others or without a converged analysis).
pub(super) fn lowest_eigenvalue(row: &Row) -> f64 {
    if row.shell.set != Set::Stability || row.get("eigenvalues_converged") != 1.0 {
        return f64::NAN;
    }
    let summary = row.result.summary.as_ref();
    let first = summary.and_then(|s| s.get("lowest_eigenvalues")?.get(0)?.as_f64());
    first.unwrap_or(f64::NAN)
}

/// Prints λ1 per Γ and size, its growth exponent and whether every shell is a minimum.
pub(super) fn print(rows: &[Row]) {
    let mine: Vec<&Row> = rows
        .iter()
        .filter(|r| r.shell.set == Set::Stability)
        .collect();
    if mine.is_empty() {
        return;
    }
    println!("\nstability of the relaxed shells: lowest constrained-Hessian eigenvalue λ1 (rigid motions deflated)");
    let mut gammas: Vec<f64> = mine.iter().map(|r| r.shell.gamma).collect();
    gammas.dedup();
    for gamma in gammas {
        let of_gamma: Vec<&&Row> = mine.iter().filter(|r| r.shell.gamma == gamma).collect();
        let cells: Vec<(f64, f64)> = of_gamma
            .iter()
            .map(|r| (r.get("cells"), lowest_eigenvalue(r)))
            .collect();
        let line: Vec<String> = of_gamma
            .iter()
            .zip(&cells)
            .map(|(r, (_, l))| format!("({},{}) {l:.4e}", r.shell.h, r.shell.k))
            .collect();
        let positive: Vec<(f64, f64)> = cells.iter().copied().filter(|p| p.1 > 0.0).collect();
        let exponent = if positive.len() >= 2 {
            log_slope(&positive)
        } else {
            f64::NAN
        };
        let stable = cells.iter().all(|p| p.1 > 0.0);
        let growth = if exponent.is_finite() {
            format!("λ1 ∝ cells^{exponent:.2}")
        } else {
            "one size: no exponent".to_owned()
        };
        println!(
            "  Γ = {gamma:.1}: {}; {growth}; every shell a minimum: {stable}",
            line.join(", ")
        );
    }
}
