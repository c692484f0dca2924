//! Solvers advance the positions towards equilibrium, one step (or iteration) at a time.

use nalgebra::Vector3;

use serde::{Deserialize, Serialize};

use crate::checkpoint::exact;
use crate::error::Diagnosis;
use crate::modifier::Changes;
use crate::register::Named;
use crate::system::System;

/// The evolving state a solver works on.
#[derive(Clone, Debug)]
pub struct SolverState {
    /// Vertex positions in index order.
    pub positions: Vec<Vector3<f64>>,
    /// Simulated time (for overdamped dynamics); iteration count for pure minimisers.
    pub time: f64,
    /// The rounding error `time` has not absorbed yet ([`Self::advance_time`]); 0 for a new
    /// state.
    pub time_carry: f64,
    /// Accepted steps so far.
    pub step: usize,
}

impl SolverState {
    /// Advances `time` by `dt` with Neumaier's compensated summation: after many steps of 0.05
    /// the time is the correctly rounded sum (608.4, not 608.4000000000698), so stage ends,
    /// schedules and `summary.json`'s `time` do not drift.
    pub fn advance_time(&mut self, dt: f64) {
        let sum = self.time + dt;
        self.time_carry += if self.time.abs() >= dt.abs() {
            (self.time - sum) + dt
        } else {
            (dt - sum) + self.time
        };
        // `time` is always the compensated value; the carry keeps what it could not hold.
        let compensated = sum + self.time_carry;
        self.time_carry -= compensated - sum;
        self.time = compensated;
    }
}

/// What one step achieved, measured at the state after the step.
/// Serialized with exact numbers (checkpoints).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct StepReport {
    /// Total energy.
    #[serde(with = "exact")]
    pub energy: f64,
    /// Energy of each force, by name.
    #[serde(with = "exact::named")]
    pub energy_terms: Vec<(String, f64)>,
    /// Largest vertex norm of the projected force.
    #[serde(with = "exact")]
    pub max_force: f64,
    /// The time step actually taken.
    #[serde(with = "exact")]
    pub dt: f64,
    /// Attempts rejected and retried with a smaller step during this step.
    pub rejected: usize,
    /// The solver's inner iterations in this step, by its own measure: trial steps (accepted
    /// and rejected) for Euler-type and FIRE steps, energy trials of the line search for
    /// L-BFGS, CG iterations (Hessian products) for Newton. Summed into `summary.json`'s
    /// `iterations`.
    pub iterations: usize,
}

/// A relaxation or dynamics method.
pub trait Solver: Named + Send {
    /// Evaluates the initial state (after the constraints were restored).
    fn initialize(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis>;

    /// Advances one step; on success `state` is the new, constraint-satisfying state.
    fn step(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis>;

    /// The population changed between steps (`changes` says how; the system was re-set-up, the
    /// index rebuilt after a topology change, and `state` restored onto the constraints): drop
    /// or adapt what depends on the old problem and evaluate the new state, as `initialize` does.
    /// Vertex-sized state (memories, velocities) must be dropped after a topology change, whose
    /// index has other vertices. Default: `initialize` again, which must then clear such state.
    fn reset(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        _changes: &Changes,
    ) -> Result<StepReport, Diagnosis> {
        self.initialize(system, state)
    }

    /// What this solver keeps between steps (memories, velocities, step sizes, trust radius),
    /// for a checkpoint; numbers as bits ([`crate::checkpoint::exact`]). Default: nothing.
    /// Anything cached at the current state that a step reads (energy, force) need not be
    /// saved: [`Self::restore_state`] may measure it again at the same positions.
    fn save_state(&self) -> serde_json::Value {
        serde_json::Value::Null
    }

    /// Continues from a checkpoint: `saved` is what [`Self::save_state`] returned, `system` is
    /// set up and `state` holds the checkpoint's positions, step and time. Default (a solver
    /// that keeps nothing between steps): `initialize`, which measures the state again.
    fn restore_state(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        _saved: serde_json::Value,
    ) -> Result<(), String> {
        self.initialize(system, state)
            .map(drop)
            .map_err(|d| d.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::SolverState;

    /// Regression (issue 16): `summary.json` had `"time": 608.4000000000698` after steps of 0.05;
    /// a plain running sum drifts, the compensated one is the correctly rounded sum.
    #[test]
    fn time_after_many_steps_does_not_drift() {
        let mut state = SolverState {
            positions: Vec::new(),
            time: 0.0,
            time_carry: 0.0,
            step: 0,
        };
        let mut naive = 0.0;
        for _ in 0..12_168 {
            state.advance_time(0.05);
            naive += 0.05;
        }
        assert_ne!(
            naive, 608.4,
            "the plain sum drifts (else this test shows nothing)"
        );
        assert_eq!(state.time, 608.4);
        for _ in 0..10 {
            state.advance_time(0.1);
        }
        assert_eq!(state.time, 609.4);
    }
}
