//! The lowest eigenpairs of a symmetric operator on vertex fields, by Lanczos iteration with
//! full reorthogonalisation, explicit restarts and locking.
//!
//! One Krylov sequence sees each eigenspace through the start vector's component in it, i.e.
//! once: a d-fold eigenvalue shows up as one Ritz value (round-off may bring a second copy in
//! late, or not). So the lowest N are found by runs: each run locks the Ritz pairs it
//! converged, the next run starts in the complement of everything locked and finds the copies
//! (and the levels) missed so far. The lowest N are complete once a run's lowest converged
//! Ritz value, which bounds the rest of the spectrum from above and is an eigenvalue of it, is
//! not below the N-th lowest locked value: nothing below it is left outside the locked set.
//!
//! Within a run:
//! The Krylov basis is kept and every new vector is orthogonalised twice against it (classical
//! Gram–Schmidt, twice is enough) and against the `deflate` fields, so no spurious copies of
//! converged eigenvalues appear. The Ritz values of the tridiagonal matrix T_m are checked at
//! growing intervals; a Ritz pair (θ, y) has residual ‖Ay − θy‖ = β_m |s_m| exactly in exact
//! arithmetic, and the run stops when the `count` lowest are below `tolerance` × the largest
//! |θ| (the operator's scale). The start vector is seeded, so results are reproducible.

use nalgebra::{DMatrix, SymmetricEigen, Vector3};

use crate::rng::SplitMix64;

type V3 = Vector3<f64>;

/// What to compute.
#[derive(Clone, Debug)]
pub struct LanczosOptions {
    /// Number of lowest eigenpairs wanted.
    pub count: usize,
    /// Most Lanczos vectors (also limited by the dimension of the space).
    pub max_iterations: usize,
    /// Residual bound relative to the largest Ritz value's magnitude.
    pub tolerance: f64,
    /// Seed of the random start vector.
    pub seed: u64,
}

impl Default for LanczosOptions {
    fn default() -> Self {
        Self {
            count: 3,
            max_iterations: 1500,
            tolerance: 1e-8,
            seed: 1,
        }
    }
}

/// The lowest eigenpairs found, ascending.
#[derive(Clone, Debug, Default)]
pub struct Eigenpairs {
    /// Eigenvalues, ascending.
    pub values: Vec<f64>,
    /// Unit eigenvectors (vertex fields).
    pub vectors: Vec<Vec<V3>>,
    /// ‖Ay − θy‖ estimates of each pair.
    pub residuals: Vec<f64>,
    /// Largest |Ritz value| seen (the operator's scale).
    pub scale: f64,
    /// Lanczos vectors built (one operator application each).
    pub iterations: usize,
    /// Whether all `count` pairs met the tolerance.
    pub converged: bool,
}

fn dot(a: &[V3], b: &[V3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.dot(y)).sum()
}

fn axpy(a: &mut [V3], s: f64, b: &[V3]) {
    a.iter_mut().zip(b).for_each(|(x, y)| *x += y * s);
}

fn normalize(v: &mut [V3]) -> f64 {
    let norm = dot(v, v).sqrt();
    if norm > 0.0 {
        v.iter_mut().for_each(|x| *x /= norm);
    }
    norm
}

/// Removes from `w` its components along `basis` (orthonormal), twice.
fn orthogonalise(w: &mut [V3], basis: &[Vec<V3>]) {
    for _ in 0..2 {
        let coefficients: Vec<f64> = basis.iter().map(|q| dot(q, w)).collect();
        for (q, c) in basis.iter().zip(coefficients) {
            axpy(w, -c, q);
        }
    }
}

/// The lowest eigenpairs of `apply` restricted to the range of `restrict` minus `deflate`,
/// degenerate eigenvalues with their multiplicity (see the module doc).
///
/// `restrict` maps a field into the space the operator acts on (e.g. the tangent projector;
/// identity if the whole space); `deflate` are orthonormal fields of that space to exclude
/// (e.g. rigid-body modes); `apply` must be symmetric on the space. `options.max_iterations`
/// bounds each run; `iterations` counts the Lanczos vectors of all runs.
pub fn lowest_eigenpairs(
    vertices: usize,
    mut apply: impl FnMut(&[V3]) -> Vec<V3>,
    restrict: impl Fn(&mut [V3]),
    deflate: &[Vec<V3>],
    options: &LanczosOptions,
) -> Eigenpairs {
    let count = options.count.max(1);
    let mut excluded: Vec<Vec<V3>> = deflate.to_vec();
    // Locked pairs: (value, vector, residual).
    let mut locked: Vec<(f64, Vec<V3>, f64)> = Vec::new();
    let (mut iterations, mut scale, mut complete) = (0, 0.0f64, false);
    // Each run locks at least one pair or ends the search; the dimension bounds the runs.
    for run in 0..(3 * vertices + 1) {
        let wanted = count.saturating_sub(locked.len()).max(1);
        let run_options = LanczosOptions {
            count: wanted,
            seed: options.seed.wrapping_add(run as u64),
            ..options.clone()
        };
        let found = krylov_run(vertices, &mut apply, &restrict, &excluded, &run_options);
        iterations += found.iterations;
        scale = scale.max(found.scale);
        let bound = options.tolerance * scale.max(f64::MIN_POSITIVE);
        let Some(&lowest) = found.values.first() else {
            // The complement is empty: everything there is, is locked.
            complete = true;
            break;
        };
        if found.residuals[0] > bound {
            break; // not even the lowest converged within max_iterations
        }
        if locked.len() >= count {
            let mut values: Vec<f64> = locked.iter().map(|p| p.0).collect();
            values.sort_by(f64::total_cmp);
            if lowest >= values[count - 1] - bound {
                complete = true;
                break;
            }
        }
        for ((value, vector), residual) in found
            .values
            .into_iter()
            .zip(found.vectors)
            .zip(found.residuals)
            .filter(|(_, r)| *r <= bound)
        {
            let mut unit = vector;
            restrict(&mut unit);
            orthogonalise(&mut unit, &excluded);
            normalize(&mut unit);
            excluded.push(unit.clone());
            locked.push((value, unit, residual));
        }
    }
    locked.sort_by(|a, b| a.0.total_cmp(&b.0));
    locked.truncate(count);
    let mut pairs = Eigenpairs {
        scale,
        iterations,
        converged: complete && locked.len() == count,
        ..Default::default()
    };
    for (value, vector, residual) in locked {
        pairs.values.push(value);
        pairs.vectors.push(vector);
        pairs.residuals.push(residual);
    }
    pairs
}

/// One Lanczos run from a seeded start vector in the complement of `deflate`.
fn krylov_run(
    vertices: usize,
    apply: &mut impl FnMut(&[V3]) -> Vec<V3>,
    restrict: &impl Fn(&mut [V3]),
    deflate: &[Vec<V3>],
    options: &LanczosOptions,
) -> Eigenpairs {
    let mut rng = SplitMix64::new(options.seed);
    let mut q: Vec<V3> = (0..vertices).map(|_| rng.vector(1.0)).collect();
    restrict(&mut q);
    orthogonalise(&mut q, deflate);
    if normalize(&mut q) == 0.0 {
        return Eigenpairs::default();
    }
    let limit = options.max_iterations.min(3 * vertices).max(1);
    let mut basis: Vec<Vec<V3>> = Vec::new();
    let (mut alpha, mut beta) = (Vec::new(), Vec::new());
    let mut next_check = options.count.max(10);
    loop {
        let mut w = apply(&q);
        restrict(&mut w);
        let a = dot(&q, &w);
        basis.push(q);
        alpha.push(a);
        let before = dot(&w, &w).sqrt();
        // Against the basis first, then back into the space and out of the deflated fields:
        // the excluded directions are exact zero modes, so any part of them left in a basis
        // vector grows from step to step (the Lanczos recurrence converges towards them) and
        // comes back as spurious zero Ritz values. The other order (deflate, then basis) let
        // the basis carry them back in.
        orthogonalise(&mut w, &basis);
        restrict(&mut w);
        orthogonalise(&mut w, deflate);
        let b = normalize(&mut w);
        let m = basis.len();
        // An invariant subspace (w vanished up to round-off) makes the Ritz values exact; going
        // on would normalise round-off into a vector outside the space.
        let exhausted = b <= 1e-10 * before;
        if m >= next_check || m >= limit || exhausted {
            let mut result = ritz(&basis, &alpha, &beta, b, options.count);
            result.iterations = m;
            let bound = options.tolerance * result.scale.max(f64::MIN_POSITIVE);
            result.converged = result.values.len() == options.count.min(m)
                && result.residuals.iter().all(|&r| r <= bound);
            if result.converged || m >= limit || exhausted {
                result.converged |= exhausted;
                return result;
            }
            next_check = (m + m / 5).max(m + 10);
        }
        beta.push(b);
        q = w;
    }
}

/// Ritz pairs of the tridiagonal (alpha, beta) for the current basis; `b` is the next β.
fn ritz(basis: &[Vec<V3>], alpha: &[f64], beta: &[f64], b: f64, count: usize) -> Eigenpairs {
    let m = alpha.len();
    let mut t = DMatrix::zeros(m, m);
    for i in 0..m {
        t[(i, i)] = alpha[i];
        if i + 1 < m {
            t[(i, i + 1)] = beta[i];
            t[(i + 1, i)] = beta[i];
        }
    }
    let eigen = SymmetricEigen::new(t);
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
    let scale = eigen.eigenvalues.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    let mut pairs = Eigenpairs {
        scale,
        ..Default::default()
    };
    for &i in order.iter().take(count) {
        let s = eigen.eigenvectors.column(i);
        let mut y = vec![V3::zeros(); basis[0].len()];
        for (qk, &sk) in basis.iter().zip(s.iter()) {
            axpy(&mut y, sk, qk);
        }
        pairs.values.push(eigen.eigenvalues[i]);
        pairs.vectors.push(y);
        pairs.residuals.push((b * s[m - 1]).abs());
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric "stiffness" operator: a chain of springs between consecutive vertices
    /// plus a diagonal shift, with known eigenvalues per coordinate.
    fn chain(v: &[V3], shift: f64) -> Vec<V3> {
        let n = v.len();
        (0..n)
            .map(|i| {
                let left = if i > 0 { v[i - 1] } else { V3::zeros() };
                let right = if i + 1 < n { v[i + 1] } else { V3::zeros() };
                v[i] * (2.0 + shift) - left - right
            })
            .collect()
    }

    #[test]
    fn finds_the_lowest_eigenvalues_of_a_dirichlet_chain_with_their_multiplicity() {
        // Eigenvalues of the Dirichlet Laplacian: 2 − 2cos(kπ/(n+1)), each three-fold (x, y, z).
        // One Krylov sequence sees each eigenspace once; the lowest 7 are k = 1, 1, 1, 2, 2, 2, 3
        // (the old single-run Lanczos listed k = 1, 2, 3, …).
        let n = 60;
        let shift = -0.01;
        let pairs = lowest_eigenpairs(
            n,
            |v| chain(v, shift),
            |_| {},
            &[],
            &LanczosOptions {
                count: 7,
                tolerance: 1e-10,
                ..Default::default()
            },
        );
        assert!(pairs.converged, "{pairs:?}");
        let exact =
            |k: f64| 2.0 - 2.0 * (k * std::f64::consts::PI / (n as f64 + 1.0)).cos() + shift;
        let levels = [1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 3.0];
        assert_eq!(pairs.values.len(), levels.len());
        for (k, (value, level)) in pairs.values.iter().zip(levels).enumerate() {
            assert!((value - exact(level)).abs() < 1e-9, "{k}: {value}");
        }
        assert!(
            pairs.values[0] < 0.0,
            "the shift makes the lowest mode negative"
        );
        // Eigenvectors: unit, mutually orthogonal, and A y = θ y.
        for (i, (value, y)) in pairs.values.iter().zip(&pairs.vectors).enumerate() {
            assert!((dot(y, y) - 1.0).abs() < 1e-10);
            for z in &pairs.vectors[..i] {
                assert!(dot(y, z).abs() < 1e-8);
            }
            let ay = chain(y, shift);
            let r: f64 = ay
                .iter()
                .zip(y)
                .map(|(a, b)| (a - b * *value).norm_squared())
                .sum();
            assert!(r.sqrt() < 1e-8, "residual {}", r.sqrt());
        }
    }

    #[test]
    fn restriction_and_deflation_remove_directions() {
        // Restricted to x components and with the lowest x mode deflated, the lowest value
        // found is the second Dirichlet eigenvalue.
        let n = 30;
        let only_x = |v: &mut [V3]| v.iter_mut().for_each(|p| (p.y, p.z) = (0.0, 0.0));
        let k1 = std::f64::consts::PI / (n as f64 + 1.0);
        let mut mode: Vec<V3> = (0..n)
            .map(|i| V3::new((k1 * (i as f64 + 1.0)).sin(), 0.0, 0.0))
            .collect();
        normalize(&mut mode);
        let pairs = lowest_eigenpairs(
            n,
            |v| chain(v, 0.0),
            only_x,
            &[mode],
            &LanczosOptions::default(),
        );
        let second = 2.0 - 2.0 * (2.0 * k1).cos();
        assert!(
            (pairs.values[0] - second).abs() < 1e-8,
            "{:?}",
            pairs.values
        );
        // The space has n − 1 dimensions: each run reaches an invariant subspace at the latest
        // there; one run finds the three (simple) values, a second confirms nothing is below.
        assert!(
            pairs.converged && pairs.iterations < 2 * n,
            "{}",
            pairs.iterations
        );
    }
}
