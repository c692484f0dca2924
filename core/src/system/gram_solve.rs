//! Gram systems G λ = b, G = J Jᵀ of the cached constraint rows: by the Cholesky factor at the
//! state, or, for large systems, by Jacobi-preconditioned conjugate gradients on the assembled
//! matrix ([`crate::gram_cg`]); and the warm state that a restoration's chord steps reuse.

use std::time::Instant;

use super::{System, V3};
use crate::error::Diagnosis;
use crate::gram_cg::solve_jacobi_cg;
use crate::profile::Profile;
use crate::projection::GramMatrix;
use crate::rows_cache::WarmGram;

/// Relative residual |Jf − Gλ| / |Jf| to which a projection's multipliers are solved. That
/// residual is J applied to the projected field, i.e. the normal component a projection leaves:
/// at 1e-14 of |J f| it sits at the round-off of a direct solve.
pub(super) const PROJECTION_TOLERANCE: f64 = 1e-14;

/// Relative residual of the iterative solves of a restoration's chord steps: each chord step
/// must contract |g| by a factor 30 or more (this allows up to 1e5), and the Newton phase
/// confirms the result with the rows at the final state.
const WARM_SOLVE_TOLERANCE: f64 = 1e-5;

/// Most conjugate-gradient iterations of one iterative Gram solve before G is factorised
/// instead (Jacobi-CG takes 36–38 to 1e-14 on shells of 1442 and 5292 cells).
const MAX_CG_ITERATIONS: usize = 200;

/// From this many constraint rows on, Gram systems are solved by conjugate gradients on the
/// assembled matrix instead of a fresh Cholesky factorisation at every new state. Measured with
/// `epivm bench relax` (L-BFGS, side by side with a build that always factorises): an iteration
/// 7 % cheaper at the (12,0) shell (1442 rows), 13 % at (23,0), 16 % at (32,0) (10 242 rows);
/// slower at the (8,0) shell's 642 rows, where a factorisation is cheap.
pub const ITERATIVE_GRAM_ROWS: usize = 1000;

/// One Jacobi-CG solve, counted in `profile`; whether it converged.
fn cg_solve(profile: &mut Profile, gram: &GramMatrix, rhs: &mut [f64], tolerance: f64) -> bool {
    let clock = Instant::now();
    let outcome = solve_jacobi_cg(gram, rhs, tolerance, MAX_CG_ITERATIONS);
    profile.cg_solves.add(clock);
    profile.cg_iterations += outcome.iterations;
    outcome.converged
}

impl System {
    /// Makes the cache hold the rows at `x` and their factorised Gram matrix.
    pub(super) fn cache_factor(&mut self, x: &[V3]) -> Result<(), Diagnosis> {
        self.cache_rows(x);
        if self.cache.factor.is_none() {
            let clock = Instant::now();
            let factor = self.gram.factorize(&self.cache.rows)?;
            self.cache.keep_warm(WarmGram::Factor(factor.clone()));
            self.cache.factor = Some(factor);
            self.profile.factorize.add(clock);
        }
        Ok(())
    }

    /// Solves G λ = `rhs` in place for the Gram matrix of the rows at `x` (which the cache must
    /// hold), to `tolerance` relative to |rhs|: with the exact factor if there is one; for a
    /// large system by conjugate gradients on the assembled G; else, or when those fail, by
    /// factorising G at `x`. Which way is taken depends only on the states the run went
    /// through (deterministic, independent of the thread count).
    pub(super) fn solve_gram(
        &mut self,
        x: &[V3],
        rhs: &mut [f64],
        tolerance: f64,
    ) -> Result<(), Diagnosis> {
        debug_assert!(self.cache.holds(x));
        if let Some(factor) = &self.cache.factor {
            factor.solve(rhs);
            return Ok(());
        }
        if rhs.len() >= self.iterative_gram_rows {
            if self.cache.gram.is_none() {
                let clock = Instant::now();
                let gram = self.gram.assemble(&self.cache.rows)?;
                self.cache.keep_warm(WarmGram::Matrix(gram.clone()));
                self.cache.gram = Some(gram);
                self.profile.assemble.add(clock);
            }
            let gram = self.cache.gram.as_ref().expect("assembled above");
            let mut lambda = rhs.to_vec();
            if cg_solve(&mut self.profile, gram, &mut lambda, tolerance) {
                rhs.copy_from_slice(&lambda);
                return Ok(());
            }
        }
        self.cache_factor(x)?;
        self.cache.factor.as_ref().expect("cached above").solve(rhs);
        Ok(())
    }

    /// Solves with the last warm state's Gram matrix (chord steps of a restoration): directly
    /// with its factor, or by conjugate gradients to [`WARM_SOLVE_TOLERANCE`]. `false` when
    /// there is no warm state of this order or its solve did not converge.
    pub(super) fn solve_warm(&mut self, rhs: &mut [f64]) -> bool {
        let Some(warm) = self
            .cache
            .warm
            .as_ref()
            .filter(|w| w.gram.size() == rhs.len())
        else {
            return false;
        };
        match &warm.gram {
            WarmGram::Factor(factor) => {
                factor.solve(rhs);
                true
            }
            WarmGram::Matrix(gram) => {
                let mut lambda = rhs.to_vec();
                let solved = cg_solve(&mut self.profile, gram, &mut lambda, WARM_SOLVE_TOLERANCE);
                if solved {
                    rhs.copy_from_slice(&lambda);
                }
                solved
            }
        }
    }
}
