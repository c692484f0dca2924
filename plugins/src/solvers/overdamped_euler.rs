//! `overdamped_euler`: forward Euler on dx/dt = P(−∇E) with volume (and boundary) projection,
//! the paper's method (supplement IV), made safe: a trial step that produces a non-finite value,
//! an inverted face, constraints that cannot be restored, or an energy increase is rejected and
//! retried with half the step; the step grows back towards `dt` after accepted steps. A run
//! whose step shrinks below `dt_min` stops with the last diagnosis.

use epivm_core::geometry::quality::first_inverted_face;
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use super::step_check::restore_and_check;

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct EulerParams {
    /// Time step (the paper uses 0.1)
    pub dt: f64,
    /// Stop with a diagnosis when rejections shrink dt below this.
    pub dt_min: f64,
    /// Reject steps raising E by more than this fraction of |E|.
    pub energy_rise_tolerance: f64,
}

impl Default for EulerParams {
    fn default() -> Self {
        Self {
            dt: 0.1,
            dt_min: 1e-8,
            energy_rise_tolerance: 1e-10,
        }
    }
}

struct Current {
    energy: f64,
    terms: Vec<(String, f64)>,
    force: Vec<Vector3<f64>>,
    inverted: bool,
}

/// Forward Euler with projection and step rejection.
pub struct OverdampedEuler {
    params: EulerParams,
    dt: f64,
    current: Option<Current>,
}

impl OverdampedEuler {
    pub fn new(params: EulerParams) -> Self {
        let dt = params.dt;
        Self {
            params,
            dt,
            current: None,
        }
    }

    fn measure(system: &mut System, x: &[Vector3<f64>]) -> Result<Current, Diagnosis> {
        let eval = system.evaluate(x);
        let force = system.projected_force(x, &eval.gradient)?;
        Ok(Current {
            energy: eval.energy,
            terms: eval.terms,
            force,
            inverted: first_inverted_face(&system.index, x).is_some(),
        })
    }

    fn report(&self, rejected: usize) -> StepReport {
        let c = self.current.as_ref().expect("initialised");
        StepReport {
            energy: c.energy,
            energy_terms: c.terms.clone(),
            max_force: max_norm(&c.force),
            dt: self.dt,
            rejected,
        }
    }
}

impl Solver for OverdampedEuler {
    fn initialize(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis> {
        self.current = Some(Self::measure(system, &state.positions)?);
        Ok(self.report(0))
    }

    fn step(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis> {
        let step = state.step + 1;
        let mut rejected = 0;
        loop {
            let current = self.current.as_ref().expect("initialize() runs first");
            let mut trial: Vec<Vector3<f64>> = state
                .positions
                .iter()
                .zip(&current.force)
                .map(|(x, f)| x + f * self.dt)
                .collect();
            let outcome = restore_and_check(system, &mut trial, current.inverted, step)
                .and_then(|()| Self::measure(system, &trial))
                .and_then(|next| {
                    let allowed = current.energy
                        + self.params.energy_rise_tolerance * current.energy.abs().max(1.0);
                    if next.energy.is_finite() && next.energy <= allowed {
                        Ok(next)
                    } else if !next.energy.is_finite() {
                        Err(Diagnosis::NonFinite {
                            what: "energy",
                            step,
                        })
                    } else {
                        Err(Diagnosis::EnergyRose {
                            rise: next.energy - current.energy,
                            step,
                        })
                    }
                });
            match outcome {
                Ok(next) => {
                    state.positions = trial;
                    state.time += self.dt;
                    self.current = Some(next);
                    let report = self.report(rejected);
                    if rejected == 0 {
                        self.dt = (self.dt * 1.25).min(self.params.dt);
                    }
                    return Ok(report);
                }
                Err(problem) => {
                    rejected += 1;
                    self.dt *= 0.5;
                    if self.dt < self.params.dt_min {
                        return Err(Diagnosis::StepCollapse {
                            dt_min: self.params.dt_min,
                            step,
                            last: Box::new(problem),
                        });
                    }
                }
            }
        }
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
        Ok(OverdampedEuler::new(p))
    }
}

epivm_core::register!(Solver, OverdampedEuler, "overdamped_euler", "forward Euler on dx/dt = projected force (the paper's method) with step rejection and recovery");
