//! `adaptive_euler`: overdamped forward Euler on dx/dt = P(−∇E) with local error control.
//!
//! An embedded Euler/Heun pair on the projected force: from x with force F₀ the trial point is
//! x' = restore(x + Δt F₀), and its force F₁ (needed for the next step anyway) gives the local
//! error of the Euler step against Heun's, ½Δt·max_v |F₁ − F₀|, taken relative to the step's
//! largest displacement Δt·max_v |F₀|: err = max_v |F₁ − F₀| / (2 max_v |F₀|). (An absolute error
//! lets a stiff mode oscillate at a force ~ tolerance/Δt and stalls the relaxation; the relative
//! one bounds Δt by the stiffest active mode, Δt·λ ≲ 2·`tolerance`.) A step is accepted when
//! err ≤ `tolerance` and the energy did not rise by more than `energy_rise_tolerance`·max(|E|, 1);
//! x' is then the new state (constraints already restored), so an accepted step costs one
//! gradient evaluation, like plain Euler. The next step is Δt·clamp(`safety`·√(tol/err),
//! `shrink_limit`, `grow_limit`) within [`dt_min`, `dt_max`]: the relative error grows like Δt,
//! and the exponent ½ damps the controller (exponent 1 overshoots: 300 instead of 250 gradients
//! on the (3,0) shell). A rejected trial (error too large, energy rise, non-finite value, failed
//! restoration, new inverted face) is retried from x with a smaller step; below `dt_min` the run
//! stops with a diagnosis.

use super::overdamped_euler::SavedEuler;
use epivm_core::checkpoint::save_value;
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use super::measure::{require_below, Measured};
use super::step_check::{
    reject_energy_rise, restored_measurement, shrink_until_accepted, Rejection,
};

type V3 = Vector3<f64>;

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct AdaptiveEulerParams {
    /// Initial time step.
    pub dt: f64,
    /// Stop with a diagnosis when rejections shrink dt below this.
    pub dt_min: f64,
    /// Largest time step.
    pub dt_max: f64,
    /// Largest accepted local error (Euler vs Heun) relative to the largest vertex displacement of the step.
    pub tolerance: f64,
    /// Safety factor of the step-size controller (in (0, 1])
    pub safety: f64,
    /// Largest growth of dt per step (at least 1)
    pub grow_limit: f64,
    /// Smallest shrink factor of dt per step (in (0, 1))
    pub shrink_limit: f64,
    /// Reject steps raising E by more than this fraction of max(|E|, 1)
    pub energy_rise_tolerance: f64,
}

impl Default for AdaptiveEulerParams {
    fn default() -> Self {
        Self {
            dt: 0.1,
            dt_min: 1e-8,
            dt_max: 10.0,
            tolerance: 0.25,
            safety: 0.9,
            grow_limit: 2.0,
            shrink_limit: 0.2,
            energy_rise_tolerance: 1e-10,
        }
    }
}

impl AdaptiveEulerParams {
    /// Checks ranges and ordering; errors name the field.
    pub fn validate(&self, params: &Params) -> Result<(), ConfigError> {
        for (name, v) in [
            ("dt", self.dt),
            ("dt_min", self.dt_min),
            ("dt_max", self.dt_max),
            ("tolerance", self.tolerance),
            ("safety", self.safety),
            ("shrink_limit", self.shrink_limit),
        ] {
            params.require_positive(name, v)?;
        }
        params.require_non_negative("energy_rise_tolerance", self.energy_rise_tolerance)?;
        require_below(params, "dt_min", self.dt_min, ("dt", self.dt), true)?;
        require_below(params, "dt", self.dt, ("dt_max", self.dt_max), true)?;
        require_below(params, "safety", self.safety, ("", 1.0), true)?;
        require_below(params, "shrink_limit", self.shrink_limit, ("", 1.0), false)?;
        if !(self.grow_limit.is_finite() && self.grow_limit >= 1.0) {
            let message = format!("must be at least 1, got {}", self.grow_limit);
            return Err(params.error("grow_limit", message));
        }
        Ok(())
    }
}

/// Euler with an embedded Heun error estimate and step-size control.
pub struct AdaptiveEuler {
    params: AdaptiveEulerParams,
    dt: f64,
    current: Option<Measured>,
}

impl AdaptiveEuler {
    pub fn new(params: AdaptiveEulerParams) -> Self {
        Self {
            dt: params.dt,
            params,
            current: None,
        }
    }

    /// The step-size factor for a local error `err` (clamped to the shrink/grow limits).
    fn factor(&self, err: f64) -> f64 {
        let p = &self.params;
        let ideal = if err > 0.0 {
            p.safety * (p.tolerance / err).sqrt()
        } else {
            p.grow_limit
        };
        ideal.clamp(p.shrink_limit, p.grow_limit)
    }
}

/// ½Δt·max_v |F₁ − F₀|: Euler's local error against Heun's step (absolute, a length).
fn local_error(dt: f64, f0: &[V3], f1: &[V3]) -> f64 {
    let worst = f0.iter().zip(f1).map(|(a, b)| (a - b).norm());
    0.5 * dt * worst.fold(0.0, f64::max)
}

// `reset` after a population change is the default, `initialize` again: the solver keeps no
// memory but the current measurement, and the time step it reached is kept (one too long after
// the change is rejected and shortened as at any step).
impl Solver for AdaptiveEuler {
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
        let current = self.current.as_ref().expect("initialize() runs first");
        let p = &self.params;
        let mut dt = self.dt;
        let accepted = shrink_until_accepted(&mut dt, p.dt_min, step, |dt, _| {
            let mut trial: Vec<V3> = state
                .positions
                .iter()
                .zip(&current.force)
                .map(|(x, f)| x + f * dt)
                .collect();
            let next = restored_measurement(system, &mut trial, current.inverted, step)?;
            reject_energy_rise(current.energy, next.energy, p.energy_rise_tolerance, step)?;
            let scale = dt * max_norm(&current.force);
            let local = local_error(dt, &current.force, &next.force);
            let err = if scale > 0.0 { local / scale } else { 0.0 };
            if err > p.tolerance {
                return Err(Rejection {
                    shrink: self.factor(err).min(0.5),
                    problem: Diagnosis::Stopped {
                        by: "adaptive_euler".into(),
                        reason: format!(
                            "local error {err:.3e} above the tolerance {:.1e}",
                            p.tolerance
                        ),
                        step,
                    },
                });
            }
            Ok((trial, next, err))
        });
        self.dt = dt;
        let ((trial, next, err), rejected) = accepted?;
        let report = next.report(dt, rejected);
        state.positions = trial;
        state.advance_time(dt);
        self.current = Some(next);
        let grown = dt * self.factor(err);
        self.dt = grown.clamp(self.params.dt_min, self.params.dt_max);
        Ok(report)
    }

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
}

impl FromParams for AdaptiveEuler {
    type Params = AdaptiveEulerParams;
    fn from_params(p: AdaptiveEulerParams, at: &Params) -> Result<Self, ConfigError> {
        p.validate(at)?;
        Ok(AdaptiveEuler::new(p))
    }
}

epivm_core::register!(Solver, AdaptiveEuler, "adaptive_euler", "overdamped forward Euler with an embedded Heun error estimate and step-size control (one gradient per accepted step)");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solvers::test_scenes::{assert_matches_euler, Scene};

    #[test]
    fn adaptive_euler_reaches_the_euler_energy_on_a_3_0_shell_with_fewer_gradients() {
        // `relax` checks every cell volume to 1e-10 after every step.
        let solver = AdaptiveEuler::new(AdaptiveEulerParams::default());
        assert_matches_euler(Scene::Shell, Box::new(solver), 2.0);
    }

    #[test]
    fn the_controller_grows_small_errors_and_shrinks_large_ones_within_limits() {
        let solver = AdaptiveEuler::new(AdaptiveEulerParams::default());
        assert_eq!(solver.factor(0.0), 2.0);
        assert!((solver.factor(0.25) - 0.9).abs() < 1e-15);
        assert!((solver.factor(0.25 / 4.0) - 1.8).abs() < 1e-12);
        assert_eq!(solver.factor(100.0), 0.2);
        let f0 = [V3::zeros(), V3::x()];
        let f1 = [V3::y(), V3::new(1.0, 0.0, 3.0)];
        assert_eq!(local_error(0.5, &f0, &f1), 0.75);
    }

    #[test]
    fn registered_with_defaults_and_invalid_parameters_name_the_field() {
        let params = Params::empty("solver.params");
        let build = epivm_core::registry::build::<dyn Solver>;
        let solver = build("adaptive_euler", &params, "solver.name").unwrap();
        assert_eq!(solver.name(), "adaptive_euler");
        let bad = |edit: fn(&mut AdaptiveEulerParams)| {
            let mut p = AdaptiveEulerParams::default();
            edit(&mut p);
            p.validate(&params).unwrap_err().field
        };
        assert!(AdaptiveEulerParams::default().validate(&params).is_ok());
        assert_eq!(bad(|p| p.tolerance = 0.0), "solver.params.tolerance");
        assert_eq!(bad(|p| p.dt_max = 0.01), "solver.params.dt");
        assert_eq!(bad(|p| p.dt_min = 1.0), "solver.params.dt_min");
        assert_eq!(bad(|p| p.safety = 1.5), "solver.params.safety");
        assert_eq!(bad(|p| p.grow_limit = 0.5), "solver.params.grow_limit");
        assert_eq!(bad(|p| p.shrink_limit = 1.0), "solver.params.shrink_limit");
    }
}
