//! Solvers advance the positions towards equilibrium, one step (or iteration) at a time.

use nalgebra::Vector3;

use crate::error::Diagnosis;
use crate::modifier::Changes;
use crate::system::System;

/// The evolving state a solver works on.
#[derive(Clone, Debug)]
pub struct SolverState {
    /// Vertex positions in index order.
    pub positions: Vec<Vector3<f64>>,
    /// Simulated time (for overdamped dynamics); iteration count for pure minimisers.
    pub time: f64,
    /// Accepted steps so far.
    pub step: usize,
}

/// What one step achieved, measured at the state after the step.
#[derive(Clone, Debug, Default)]
pub struct StepReport {
    /// Total energy.
    pub energy: f64,
    /// Energy of each force, by name.
    pub energy_terms: Vec<(String, f64)>,
    /// Largest vertex norm of the projected force.
    pub max_force: f64,
    /// The time step actually taken.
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
pub trait Solver: Send {
    /// The registered plugin name (`summary.json`'s `solver`).
    fn name(&self) -> &str;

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
}
