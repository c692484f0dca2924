//! Restoration onto the constraint manifold g(x) = 0 after a step.
//!
//! Two phases. A step from a restored state x₀ to x = x₀ + a·d along a tangent direction leaves
//! a residual of second order in a·d, and the rows (J) and Gram matrix (G = J Jᵀ) of the last
//! state where G was factorised or assembled (x₀, or the last rejected trial) describe the
//! manifold near x almost exactly.
//! Phase 1 therefore takes chord steps x ← x − J₀ᵀ G₀⁻¹ g(x) that need only the residuals g(x)
//! (the constraints' cheap [`Constraint::residuals`](crate::constraint::Constraint::residuals)),
//! while each contracts |g| by [`CHORD_CONTRACTION`] or more. Phase 2 confirms the result with
//! the full rows at the final state (cached for the projection that follows), or, where the
//! chord steps did not get there, takes a minimum-norm Newton step x ← x − Jᵀ G⁻¹ g with the
//! rows and G at x (a factorisation, or conjugate gradients for a large system:
//! `System::solve_gram`), whose G then serves the residual-only chord steps that follow: the
//! rows are evaluated once per Newton step and once to confirm, not at every iterate
//! (measured on the (12,0) shell with the preconditioned L-BFGS: 1.23 row evaluations per
//! iteration instead of 2.02).
//!
//! Either way the iteration stops only once every residual is within its tolerance, after one
//! extra step (or at [`SETTLED`] of the tolerance): the exactness of the constraints is not
//! traded.
//! Which matrix a step uses depends only on the states the run went through, so a run is
//! deterministic and independent of the thread count.

use std::time::Instant;

use super::{Residual, System, V3};
use crate::error::Diagnosis;
use crate::force::Configuration;

/// Most Newton iterations used to restore the constraints after a step.
const MAX_RESTORE_ITERATIONS: usize = 25;

/// Most residual-only chord steps (phase 1) before the Newton phase takes over.
const MAX_CHORD_ITERATIONS: usize = 8;

/// Phase 1 starts only below this largest |g|: farther from the manifold the step was large and
/// the last factor's rows describe it less well.
const CHORD_START: f64 = 1e-4;

/// The largest ratio |g| after / before a chord step for which the next step may be a chord step
/// too; a slower one hands over to Newton steps (whose contraction is quadratic).
const CHORD_CONTRACTION: f64 = 1.0 / 30.0;

/// A residual within this fraction of its tolerance needs no extra step: the step taken above
/// it brings a residual that is just within the tolerance down by 1e3 or more, while below it
/// the step mostly moves round-off. (Measured with the preconditioned L-BFGS: most
/// restorations of the (12,0) shell reached 3e-15 to 5e-15, against the volume constraint's
/// default tolerance of 1e-12, and the extra step that the old fraction 1e-3 then asked for
/// left them at 3e-15 to 4e-15; the (32,0) shell ends at volume errors of 2.9e-14 either way.
/// This fraction saves that step, 0.73 of 4.40 Gram solves per iteration on (12,0); the largest
/// volume errors at the end of the (12,0), (23,0) and (32,0) relaxations were then 1.7e-14,
/// 1.4e-14 and 2.9e-14.)
const SETTLED: f64 = 0.1;

/// Relative residual to which a Newton step's Gram system is solved: far below the 1e-3 or so
/// by which a Newton step near the manifold contracts |g|, so the iteration stays quadratic.
const NEWTON_SOLVE_TOLERANCE: f64 = 1e-10;

/// How a restoration's residual-only phase ended.
enum Chord {
    /// Not applicable or stopped early: the Newton phase starts afresh.
    Handover,
    /// Converged with its extra step: the Newton phase only confirms with the full rows.
    Converged,
}

impl System {
    /// Restores every constraint (see the module documentation: chord steps with the last
    /// factor, then minimum-norm Newton steps x ← x − Jᵀ G⁻¹ g).
    /// Returns the worst residual left (within tolerance) or a drift diagnosis.
    pub fn restore(&mut self, x: &mut [V3], step: usize) -> Result<Option<Residual>, Diagnosis> {
        let clock = Instant::now();
        let result = self
            .chord_phase(x, step)
            .and_then(|chord| self.newton_phase(x, step, matches!(chord, Chord::Converged)));
        self.profile.restore.add(clock);
        result
    }

    /// Every constraint's residuals at `x` (no gradients), and each constraint's range.
    fn residuals_at(&self, x: &[V3]) -> (Vec<f64>, Vec<std::ops::Range<usize>>) {
        let config = Configuration {
            index: &self.index,
            positions: x,
        };
        let mut residuals = Vec::with_capacity(self.cache.rows.len());
        let mut ranges = Vec::with_capacity(self.constraints.len());
        for constraint in &self.constraints {
            let start = residuals.len();
            constraint.residuals(&config, &mut residuals);
            ranges.push(start..residuals.len());
        }
        (residuals, ranges)
    }

    /// Phase 1: chord steps along the last factorised state's rows, from residuals alone.
    fn chord_phase(&mut self, x: &mut [V3], step: usize) -> Result<Chord, Diagnosis> {
        if self.cache.warm.is_none() || self.cache.holds(x) {
            return Ok(Chord::Handover);
        }
        let mut before: Option<f64> = None;
        for _ in 0..MAX_CHORD_ITERATIONS {
            let clock = Instant::now();
            let (mut g, ranges) = self.residuals_at(x);
            self.profile.residuals.add(clock);
            let warm = self.cache.warm.as_ref().expect("checked above");
            if g.is_empty() || g.len() != warm.rows.len() {
                return Ok(Chord::Handover);
            }
            let worst = self.worst_of_residuals(&g, &ranges).expect("not empty");
            if !worst.residual.is_finite() {
                return Err(Diagnosis::NonFinite {
                    what: "constraint residual",
                    step,
                });
            }
            // Within tolerance: one extra step, after which the Newton phase's rows at the
            // final state confirm the residuals (evaluating them here too would be redundant).
            let within = worst.residual.abs() <= worst.tolerance;
            if within && worst.residual.abs() <= SETTLED * worst.tolerance {
                return Ok(Chord::Converged);
            }
            let largest = g.iter().fold(0.0, |m: f64, r| m.max(r.abs()));
            let stalled = match before {
                None => largest > CHORD_START,
                Some(b) => largest > CHORD_CONTRACTION * b,
            };
            if stalled {
                return Ok(Chord::Handover);
            }
            if !self.solve_warm(&mut g) {
                return Ok(Chord::Handover);
            }
            let warm = self.cache.warm.as_ref().expect("solved with it");
            warm.rows.add_transpose(&g, -1.0, x);
            if within {
                return Ok(Chord::Converged);
            }
            before = Some(largest);
        }
        Ok(Chord::Handover)
    }

    /// Newton steps with the rows at each iterate, each followed by chord steps with its Gram
    /// matrix (see the module documentation).
    fn newton_phase(
        &mut self,
        x: &mut [V3],
        step: usize,
        mut converged_once: bool,
    ) -> Result<Option<Residual>, Diagnosis> {
        for _ in 0..MAX_RESTORE_ITERATIONS {
            // The rows at the final x stay cached for the projection that follows.
            self.cache_rows(x);
            let (rows, ranges) = (&self.cache.rows, &self.cache.ranges);
            if rows.is_empty() {
                return Ok(None);
            }
            let worst = self.worst_of(rows, ranges).expect("rows are not empty");
            if !worst.residual.is_finite() {
                return Err(Diagnosis::NonFinite {
                    what: "constraint residual",
                    step,
                });
            }
            // One extra iteration once within tolerance: Newton then sits at round-off level.
            if worst.residual.abs() <= worst.tolerance {
                if converged_once || worst.residual.abs() <= SETTLED * worst.tolerance {
                    return Ok(Some(worst));
                }
                converged_once = true;
            }
            // A Newton step: G at x solved to well below the step's own contraction. Its Gram
            // matrix becomes the warm state, so the chord steps that follow need residuals only
            // (the rows are evaluated again only to confirm, or for the next Newton step).
            let mut lambda = self.cache.rows.residuals.clone();
            self.solve_gram(x, &mut lambda, NEWTON_SOLVE_TOLERANCE)?;
            self.cache.rows.add_transpose(&lambda, -1.0, x);
            if matches!(self.chord_phase(x, step)?, Chord::Converged) {
                converged_once = true;
            }
        }
        let worst = self.worst_residual(x).expect("rows are not empty");
        if worst.residual.abs() <= worst.tolerance {
            return Ok(Some(worst));
        }
        Err(Diagnosis::ConstraintDrift {
            constraint: worst.constraint,
            row: worst.row,
            residual: worst.residual,
            tolerance: worst.tolerance,
            step,
        })
    }
}
