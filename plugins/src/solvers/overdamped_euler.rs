//! `overdamped_euler`: forward Euler on dx/dt = P(−∇E) with volume (and boundary) projection,
//! the paper's method (supplement IV), made safe: a trial step that produces a non-finite value,
//! an inverted face, constraints that cannot be restored, or an energy increase is rejected and
//! retried with half the step; the step grows back towards `dt` after accepted steps. A run
//! whose step shrinks below `dt_min` stops with the last diagnosis.
//!
//! `stages` runs the paper's staged protocol (OrganoidChaste's `MinimizeIcosahedralSphere`:
//! dt 0.003 to t = 1.2, dt 0.2 to t = 200, then dt 0.1): each stage's `dt` holds while the time
//! is below its `until`, a step never crosses a stage's end (the last one is shortened to land
//! on it), and after the last stage `dt` holds.

use epivm_core::checkpoint::{exact, load_value, save_value};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use super::measure::Measured;
use super::step_check::{reject_energy_rise, restored_measurement, shrink_until_accepted};

/// Parameters of `overdamped_euler`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct EulerParams {
    /// Time step (the paper uses 0.1; the largest one after rejections).
    pub dt: f64,
    /// Stop with a diagnosis when rejections shrink dt below this.
    pub dt_min: f64,
    /// Reject steps raising E by more than this fraction of max(|E|, 1).
    pub energy_rise_tolerance: f64,
    /// Earlier stages with their own time step, in order (empty: `dt` throughout).
    pub stages: Vec<EulerStage>,
}

/// One stage of a staged protocol: time step `dt` while the time is below `until`.
#[derive(Debug, Clone, Copy, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EulerStage {
    /// The stage's time step.
    pub dt: f64,
    /// The stage ends when the simulated time reaches this.
    pub until: f64,
}

impl Default for EulerParams {
    fn default() -> Self {
        Self {
            dt: 0.1,
            dt_min: 1e-8,
            energy_rise_tolerance: 1e-10,
            stages: Vec::new(),
        }
    }
}

/// Forward Euler with projection and step rejection.
pub struct OverdampedEuler {
    params: EulerParams,
    dt: f64,
    /// The stage `dt` belongs to (`stages.len()`: after the last).
    stage: usize,
    current: Option<Measured>,
}

impl OverdampedEuler {
    /// A solver starting at the step `params.dt` (or its first stage's).
    pub fn new(params: EulerParams) -> Self {
        let mut solver = Self {
            dt: params.dt,
            params,
            stage: usize::MAX,
            current: None,
        };
        solver.enter_stage(0.0);
        solver
    }

    /// The stage at `time` and where it ends (None after the last); a stage whose end is
    /// within round-off of `time` is over.
    fn stage_at(&self, time: f64) -> (usize, Option<f64>) {
        let stages = &self.params.stages;
        let over = |until: f64| until - time <= self.params.dt_min.max(1e-9 * until.abs().max(1.0));
        match stages.iter().position(|s| !over(s.until)) {
            Some(i) => (i, Some(stages[i].until)),
            None => (stages.len(), None),
        }
    }

    fn nominal_dt(&self, stage: usize) -> f64 {
        self.params
            .stages
            .get(stage)
            .map_or(self.params.dt, |s| s.dt)
    }

    /// Moves to the stage of `time`, starting at its full `dt` when the stage changed; returns
    /// where it ends.
    fn enter_stage(&mut self, time: f64) -> Option<f64> {
        let (stage, end) = self.stage_at(time);
        if stage != self.stage {
            self.stage = stage;
            self.dt = self.nominal_dt(stage);
        }
        end
    }
}

// `reset` after a population change is the default, `initialize` again: the solver keeps no
// memory but the current measurement, and the time step it reached is kept (one too long after
// the change is rejected and shortened as at any step).
impl Solver for OverdampedEuler {
    fn save_state(&self) -> serde_json::Value {
        save_value(&SavedEuler { dt: self.dt })
    }

    fn restore_state(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        saved: serde_json::Value,
    ) -> Result<(), String> {
        self.dt = SavedEuler::restore(self, system, state, saved)?;
        Ok(())
    }

    fn initialize(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis> {
        let current = Measured::at(system, &state.positions, state.step)?;
        let report = current.report(self.dt, 0);
        self.current = Some(current);
        Ok(report)
    }

    fn step(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis> {
        let step = state.step + 1;
        let stage_end = self.enter_stage(state.time);
        let current = self.current.as_ref().expect("initialize() runs first");
        let tolerance = self.params.energy_rise_tolerance;
        let nominal = self.nominal_dt(self.stage);
        let mut dt = match stage_end {
            Some(end) => self.dt.min(end - state.time),
            None => self.dt,
        };
        let clipped = dt < self.dt;
        let accepted = shrink_until_accepted(&mut dt, self.params.dt_min, step, |dt, _| {
            let mut trial: Vec<Vector3<f64>> = state
                .positions
                .iter()
                .zip(&current.force)
                .map(|(x, f)| x + f * dt)
                .collect();
            let next = restored_measurement(system, &mut trial, current.inverted, step)?;
            reject_energy_rise(current.energy, next.energy, tolerance, step)?;
            Ok((trial, next))
        });
        if !clipped || accepted.as_ref().is_ok_and(|a| a.1 > 0) {
            self.dt = dt;
        }
        let ((trial, next), rejected) = accepted?;
        let report = next.report(dt, rejected);
        state.positions = trial;
        state.advance_time(dt);
        self.current = Some(next);
        if rejected == 0 {
            self.dt = (self.dt * 1.25).min(nominal);
        }
        Ok(report)
    }
}

impl FromParams for OverdampedEuler {
    type Params = EulerParams;
    fn from_params(p: EulerParams, at: &Params) -> Result<Self, ConfigError> {
        at.require_positive("dt", p.dt)?;
        at.require_positive("dt_min", p.dt_min)?;
        at.require_non_negative("energy_rise_tolerance", p.energy_rise_tolerance)?;
        if p.dt_min > p.dt {
            return Err(at.error("dt_min", format!("{} exceeds dt = {}", p.dt_min, p.dt)));
        }
        let mut previous = 0.0;
        for (i, stage) in p.stages.iter().enumerate() {
            at.require_positive(&format!("stages[{i}].dt"), stage.dt)?;
            if !(stage.until.is_finite() && stage.until > previous) {
                let message = format!(
                    "must exceed the previous stage's end {previous}, got {}",
                    stage.until
                );
                return Err(at.error(&format!("stages[{i}].until"), message));
            }
            previous = stage.until;
        }
        Ok(OverdampedEuler::new(p))
    }
}

epivm_core::register!(Solver, OverdampedEuler, "overdamped_euler", "forward Euler on dx/dt = projected force (the paper's method) with step rejection and recovery");
/// What the explicit Euler solvers keep between steps: the step they reached.
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct SavedEuler {
    #[serde(with = "exact")]
    pub(crate) dt: f64,
}

impl SavedEuler {
    /// Measures `solver`'s restored state (`initialize`) and returns the saved step.
    pub(crate) fn restore(
        solver: &mut dyn Solver,
        system: &mut System,
        state: &mut SolverState,
        saved: serde_json::Value,
    ) -> Result<f64, String> {
        let saved: SavedEuler = load_value(saved)?;
        solver
            .initialize(system, state)
            .map_err(|d| d.to_string())?;
        Ok(saved.dt)
    }
}
