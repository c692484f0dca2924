//! `fire`: FIRE 2.0 (Guénolé et al., Comput. Mater. Sci. 175, 109584, 2020) on the constraint
//! manifold, with unit masses and the semi-implicit Euler integrator.
//!
//! Each step: P = F·v with F the projected force. P > 0 for more than `n_delay` steps in a row
//! grows Δt (× `f_inc`, up to `dt_max`) and shrinks α (× `f_alpha`). P ≤ 0 shrinks Δt (× `f_dec`,
//! never below `dt_min`) and resets α to `alpha_start`, except during the first `n_delay` steps
//! when `initial_delay` is set; it also steps back x ← x − ½Δt·v (with the new Δt) and stops
//! the system, v ← 0; `max_uphill` such steps in a row stop the run (a step-collapse diagnosis
//! naming the largest one-step energy rise among them). Then v ← v + Δt F, v ← (1 − α)v + α|v|F̂,
//! x ← x + Δt v; the constraints are restored (once, after the step back and the move) and v is
//! projected onto the tangent space at the new x. A move giving a non-finite value, failing
//! restoration or inverting a face is retried from the last accepted state with half the Δt,
//! v = 0 and α = `alpha_start`; below `dt_stop` the run stops. `time` counts iterations.

use epivm_core::checkpoint::{exact, load_value, save_value};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use super::measure::{axpy, dot, require_below, Measured};
use super::step_check::{restored_measurement, shrink_until_accepted};

type V3 = Vector3<f64>;

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FireParams {
    /// Initial time step (unit masses)
    pub dt: f64,
    /// Largest time step.
    pub dt_max: f64,
    /// P <= 0 does not shrink the step below this.
    pub dt_min: f64,
    /// Steps with P > 0 before dt may grow.
    pub n_delay: usize,
    /// Dt growth factor (at least 1)
    pub f_inc: f64,
    /// Dt shrink factor on P <= 0 (in (0, 1))
    pub f_dec: f64,
    /// Mixing parameter after a P <= 0 step (in (0, 1])
    pub alpha_start: f64,
    /// Mixing decay factor (in (0, 1])
    pub f_alpha: f64,
    /// Stop after this many P <= 0 steps in a row (N_P<0,max)
    pub max_uphill: usize,
    /// P <= 0 in the first n_delay steps keeps dt and alpha.
    pub initial_delay: bool,
    /// Stop with a diagnosis when rejections shrink dt below this.
    pub dt_stop: f64,
}

impl Default for FireParams {
    /// The paper's Table 1 with Δt_MD = 0.3: Δt_max = 10 Δt_MD, Δt_min = 0.02 Δt_MD.
    fn default() -> Self {
        Self {
            dt: 0.3,
            dt_max: 3.0,
            dt_min: 0.006,
            n_delay: 20,
            f_inc: 1.1,
            f_dec: 0.5,
            alpha_start: 0.25,
            f_alpha: 0.99,
            max_uphill: 2000,
            initial_delay: true,
            dt_stop: 1e-8,
        }
    }
}

impl FireParams {
    /// Checks ranges and ordering; errors name the field.
    pub fn validate(&self, params: &Params) -> Result<(), ConfigError> {
        let (dt, dt_max, dt_min, dt_stop) = (self.dt, self.dt_max, self.dt_min, self.dt_stop);
        for (name, value) in [("dt", dt), ("dt_max", dt_max), ("dt_min", dt_min)] {
            params.require_positive(name, value)?;
        }
        params.require_positive("dt_stop", dt_stop)?;
        params.require_positive("f_dec", self.f_dec)?;
        params.require_positive("alpha_start", self.alpha_start)?;
        params.require_positive("f_alpha", self.f_alpha)?;
        require_below(params, "f_dec", self.f_dec, ("", 1.0), false)?;
        require_below(params, "alpha_start", self.alpha_start, ("", 1.0), true)?;
        require_below(params, "f_alpha", self.f_alpha, ("", 1.0), true)?;
        require_below(params, "dt_stop", dt_stop, ("dt_min", dt_min), true)?;
        require_below(params, "dt_min", dt_min, ("dt", dt), true)?;
        require_below(params, "dt", dt, ("dt_max", dt_max), true)?;
        if !(self.f_inc.is_finite() && self.f_inc >= 1.0) {
            return Err(params.error("f_inc", format!("must be at least 1, got {}", self.f_inc)));
        }
        if self.max_uphill == 0 {
            return Err(params.error("max_uphill", "must be at least 1"));
        }
        Ok(())
    }
}

/// FIRE 2.0 with projected velocities and restored constraints.
pub struct Fire {
    params: FireParams,
    dt: f64,
    alpha: f64,
    velocity: Vec<V3>,
    /// Iterations so far (the paper's i, from 1).
    iteration: usize,
    downhill: usize,
    uphill: usize,
    /// Largest energy rise of one step during the current run of P ≤ 0 steps.
    uphill_rise: f64,
    current: Option<Measured>,
}

impl Fire {
    pub fn new(params: FireParams) -> Self {
        Self {
            dt: params.dt,
            alpha: params.alpha_start,
            params,
            velocity: Vec::new(),
            iteration: 0,
            downhill: 0,
            uphill: 0,
            uphill_rise: 0.0,
            current: None,
        }
    }

    /// The paper's P-test: adapts Δt and α, and on P ≤ 0 steps `start` back and stops v.
    fn adapt(&mut self, start: &mut [V3], step: usize) -> Result<(), Diagnosis> {
        let p = &self.params;
        let current = self.current.as_ref().expect("initialize() runs first");
        if dot(&current.force, &self.velocity) > 0.0 {
            self.downhill += 1;
            self.uphill = 0;
            if self.downhill > p.n_delay {
                self.dt = (self.dt * p.f_inc).min(p.dt_max);
                self.alpha *= p.f_alpha;
            }
            return Ok(());
        }
        self.downhill = 0;
        if self.uphill == 0 {
            self.uphill_rise = 0.0;
        }
        self.uphill += 1;
        if self.uphill > p.max_uphill {
            return Err(Diagnosis::StepCollapse {
                dt_min: self.dt,
                step,
                last: Box::new(Diagnosis::EnergyRose {
                    rise: self.uphill_rise,
                    step,
                }),
            });
        }
        if !(p.initial_delay && self.iteration < p.n_delay) {
            if self.dt * p.f_dec >= p.dt_min {
                self.dt *= p.f_dec;
            }
            self.alpha = p.alpha_start;
        }
        axpy(start, -0.5 * self.dt, &self.velocity);
        self.velocity.fill(V3::zeros());
        Ok(())
    }
}

impl Solver for Fire {
    fn save_state(&self) -> serde_json::Value {
        save_value(&SavedFire {
            dt: self.dt,
            alpha: self.alpha,
            velocity: self.velocity.clone(),
            iteration: self.iteration,
            downhill: self.downhill,
            uphill: self.uphill,
            uphill_rise: self.uphill_rise,
        })
    }

    fn restore_state(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        saved: serde_json::Value,
    ) -> Result<(), String> {
        let s: SavedFire = load_value(saved)?;
        self.initialize(system, state).map_err(|d| d.to_string())?;
        if s.velocity.len() != state.positions.len() {
            return Err("saved velocities do not match the vertices".into());
        }
        (self.dt, self.alpha, self.velocity) = (s.dt, s.alpha, s.velocity);
        (self.iteration, self.downhill, self.uphill) = (s.iteration, s.downhill, s.uphill);
        self.uphill_rise = s.uphill_rise;
        Ok(())
    }

    fn initialize(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis> {
        let current = Measured::at(system, &state.positions, state.step)?;
        self.velocity = vec![V3::zeros(); state.positions.len()];
        let report = current.report(self.dt, 0);
        self.current = Some(current);
        Ok(report)
    }

    /// After a population change the velocities belong to the old energy (and, after a topology
    /// change, to another index): FIRE restarts from rest with α = `alpha_start` and its
    /// downhill/uphill counts cleared, keeping the Δt it had reached (no f_dec penalty: the
    /// change was not an overshoot).
    fn reset(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        _changes: &Changes,
    ) -> Result<StepReport, Diagnosis> {
        self.alpha = self.params.alpha_start;
        (self.downhill, self.uphill, self.uphill_rise) = (0, 0, 0.0);
        self.initialize(system, state)
    }

    fn step(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis> {
        let step = state.step + 1;
        self.iteration += 1;
        let mut start = state.positions.clone();
        self.adapt(&mut start, step)?;
        let mut dt = self.dt;
        let accepted = shrink_until_accepted(&mut dt, self.params.dt_stop, step, |dt, rejected| {
            if rejected > 0 {
                // Retry from the last accepted state, at rest, with fresh mixing.
                self.alpha = self.params.alpha_start;
                self.downhill = 0;
                self.velocity.fill(V3::zeros());
                start.clone_from(&state.positions);
            }
            let current = self.current.as_ref().expect("initialize() runs first");
            // Semi-implicit Euler with the FIRE mixing of v towards F̂.
            let mut v = self.velocity.clone();
            axpy(&mut v, dt, &current.force);
            let force_norm = dot(&current.force, &current.force).sqrt();
            if force_norm > 0.0 {
                let v_norm = dot(&v, &v).sqrt();
                v.iter_mut().for_each(|x| *x *= 1.0 - self.alpha);
                axpy(&mut v, self.alpha * v_norm / force_norm, &current.force);
            }
            let mut trial = start.clone();
            axpy(&mut trial, dt, &v);
            let next = restored_measurement(system, &mut trial, current.inverted, step)?;
            system.project(&trial, &mut v)?;
            Ok((trial, next, v))
        });
        self.dt = dt;
        let ((trial, next, v), rejected) = accepted?;
        let current = self.current.as_ref().expect("initialize() runs first");
        self.uphill_rise = self.uphill_rise.max(next.energy - current.energy);
        let report = next.report(dt, rejected);
        state.positions = trial;
        state.time += 1.0;
        self.velocity = v;
        self.current = Some(next);
        Ok(report)
    }
}

impl FromParams for Fire {
    type Params = FireParams;
    fn from_params(p: FireParams, at: &Params) -> Result<Self, ConfigError> {
        p.validate(at)?;
        Ok(Fire::new(p))
    }
}

epivm_core::register!(Solver, Fire, "fire", "FIRE 2.0 minimiser (inertial, semi-implicit Euler) with projected velocities and step rejection");

/// What FIRE keeps between steps (checkpoints).
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedFire {
    #[serde(with = "exact")]
    dt: f64,
    #[serde(with = "exact")]
    alpha: f64,
    #[serde(with = "exact::vectors")]
    velocity: Vec<V3>,
    iteration: usize,
    downhill: usize,
    uphill: usize,
    #[serde(with = "exact")]
    uphill_rise: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solvers::test_scenes::{assert_matches_euler, Scene};

    fn fire() -> Box<dyn Solver> {
        Box::new(Fire::new(FireParams::default()))
    }

    #[test]
    fn fire_reaches_the_euler_energy_on_a_perturbed_plate_with_several_times_fewer_gradients() {
        assert_matches_euler(Scene::Plate, fire(), 10.0);
    }

    #[test]
    fn fire_relaxes_a_3_0_shell_to_the_euler_energy_with_several_times_fewer_gradients() {
        assert_matches_euler(Scene::Shell, fire(), 4.0);
    }

    #[test]
    fn uphill_steps_back_half_a_step_and_stops_keeping_dt_and_alpha_during_the_initial_delay() {
        let mut fire = Fire::new(FireParams {
            n_delay: 2,
            ..FireParams::default()
        });
        fire.current = Some(Measured {
            energy: 1.0,
            terms: Vec::new(),
            force: vec![V3::x()],
            inverted: false,
        });
        for (iteration, dt, alpha) in [(1, 0.3, 0.1), (2, 0.15, 0.25)] {
            (fire.iteration, fire.alpha) = (iteration, 0.1);
            fire.velocity = vec![V3::new(-1.0, 2.0, 0.0)];
            let mut start = vec![V3::zeros()];
            fire.adapt(&mut start, iteration).unwrap();
            assert_eq!((fire.dt, fire.alpha), (dt, alpha));
            assert_eq!(start[0], V3::new(0.5 * dt, -dt, 0.0));
            assert_eq!(fire.velocity[0], V3::zeros());
        }
        // Downhill: Δt grows and α decays only after more than n_delay such steps in a row.
        fire.velocity = vec![V3::x()];
        for k in 1..=3 {
            fire.adapt(&mut [V3::zeros()], 2 + k).unwrap();
            let (dt, alpha) = if k > 2 { (0.165, 0.2475) } else { (0.15, 0.25) };
            assert!((fire.dt - dt).abs() < 1e-15 && (fire.alpha - alpha).abs() < 1e-15);
        }
    }

    #[test]
    fn registered_with_defaults_and_invalid_parameters_name_the_field() {
        let params = Params::empty("solver.params");
        let solver = epivm_core::registry::build::<dyn Solver>("fire", &params, "solver.name");
        assert_eq!(solver.unwrap().name(), "fire");
        let bad = |edit: fn(&mut FireParams)| {
            let mut p = FireParams::default();
            edit(&mut p);
            p.validate(&params).unwrap_err().field
        };
        assert!(FireParams::default().validate(&params).is_ok());
        assert_eq!(bad(|p| p.dt = -0.1), "solver.params.dt");
        assert_eq!(bad(|p| p.dt_max = 0.1), "solver.params.dt");
        assert_eq!(bad(|p| p.f_dec = 1.5), "solver.params.f_dec");
        assert_eq!(bad(|p| p.f_inc = 0.9), "solver.params.f_inc");
        assert_eq!(bad(|p| p.alpha_start = 2.0), "solver.params.alpha_start");
        assert_eq!(bad(|p| p.f_alpha = f64::NAN), "solver.params.f_alpha");
        assert_eq!(bad(|p| p.max_uphill = 0), "solver.params.max_uphill");
        assert_eq!(bad(|p| p.dt_stop = 0.1), "solver.params.dt_stop");
    }
}
