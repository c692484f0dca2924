//! `newton`: trust-region Newton–Krylov on the constraint manifold.
//!
//! Each step minimises the quadratic model gᵀp + ½pᵀHp of the constrained energy (g = P∇E,
//! H = P∇²L P from `epivm_core::hessian`, products by differences of exact gradients) inside
//! ‖p‖ ≤ Δ by Steihaug–Toint CG, which follows negative curvature to the boundary, so saddles
//! (a flat plate above its buckling load, a lone prism) are left, not converged to. The trial
//! x + p is restored onto the manifold and checked; with ρ = actual/predicted decrease the step
//! is accepted when ρ ≥ `accept_ratio` and Δ shrinks (ρ < ¼) or grows (ρ > ¾ at the boundary).
//! Once the predicted decrease is at round-off level, a step is accepted when it lowers the
//! projected force. CG stops at ‖Hp + g‖ ≤ min(`forcing`, √‖g‖)‖g‖ (superlinear near the end).
//! The lowest eigenvalues of H at the end are the scene's `stability` analysis, not the solver's
//! (`modes` is kept only to say so). `iterations` in the summary counts the CG iterations.

use epivm_core::checkpoint::{exact, load_value, save_value};
use epivm_core::geometry::quality::first_inverted_face;
use epivm_core::hessian::TangentHessian;
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use super::measure::{dot, require_below};
use super::steihaug::{truncated_cg, Exit};
use super::step_check::restored_energy;

type V3 = Vector3<f64>;

/// Parameters of `newton`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct NewtonParams {
    /// Initial trust-region radius (2-norm of the step over all vertices)
    pub initial_radius: f64,
    /// Largest trust-region radius.
    pub max_radius: f64,
    /// Largest vertex displacement of one step.
    pub max_step: f64,
    /// CG iterations per step (2 gradient evaluations each)
    pub max_cg_iterations: usize,
    /// CG stops at |Hp + g| <= min(forcing, sqrt|g|) |g| (in (0, 1))
    pub forcing: f64,
    /// Smallest actual/predicted decrease accepted (in (0, 0.25))
    pub accept_ratio: f64,
    /// Rejected trials in one step before the run stops.
    pub max_rejections: usize,
    /// Energy change, relative to max(|E|, 1), treated as round-off.
    pub energy_noise: f64,
    /// Only 0: the lowest Hessian eigenvalues are the scene's `stability` analysis (stability: Some((modes: 3)))
    pub modes: usize,
}

impl Default for NewtonParams {
    fn default() -> Self {
        Self {
            initial_radius: 1.0,
            max_radius: 100.0,
            max_step: 0.2,
            max_cg_iterations: 300,
            forcing: 0.5,
            accept_ratio: 1e-3,
            max_rejections: 30,
            energy_noise: 1e-13,
            modes: 0,
        }
    }
}

impl NewtonParams {
    /// Checks ranges; errors name the field.
    pub fn validate(&self, params: &Params) -> Result<(), ConfigError> {
        params.require_positive("initial_radius", self.initial_radius)?;
        params.require_positive("max_radius", self.max_radius)?;
        require_below(
            params,
            "initial_radius",
            self.initial_radius,
            ("max_radius", self.max_radius),
            true,
        )?;
        params.require_positive("max_step", self.max_step)?;
        if self.max_cg_iterations == 0 {
            return Err(params.error("max_cg_iterations", "must be at least 1"));
        }
        params.require_positive("forcing", self.forcing)?;
        require_below(params, "forcing", self.forcing, ("", 1.0), false)?;
        params.require_positive("accept_ratio", self.accept_ratio)?;
        require_below(params, "accept_ratio", self.accept_ratio, ("", 0.25), false)?;
        if self.max_rejections == 0 {
            return Err(params.error("max_rejections", "must be at least 1"));
        }
        params.require_non_negative("energy_noise", self.energy_noise)?;
        if self.modes > 0 {
            let message = format!(
                "newton no longer computes eigenvalues; ask the scene for them: stability: Some((modes: {}))",
                self.modes
            );
            return Err(params.error("modes", message));
        }
        Ok(())
    }
}

/// The accepted state: its Hessian operator and whether it already had an inverted face.
struct Current {
    hessian: TangentHessian,
    inverted: bool,
}

/// Trust-region Newton–Krylov with restoration onto the constraints.
pub struct Newton {
    params: NewtonParams,
    radius: f64,
    current: Option<Current>,
}

impl Newton {
    /// A solver starting at the radius `params.initial_radius`.
    pub fn new(params: NewtonParams) -> Self {
        Self {
            radius: params.initial_radius,
            params,
            current: None,
        }
    }

    /// The report of a state; `iterations` counts the CG iterations of the step.
    fn report(hessian: &TangentHessian, dt: f64, rejected: usize, iterations: usize) -> StepReport {
        StepReport {
            energy: hessian.energy(),
            energy_terms: hessian.energy_terms().to_vec(),
            max_force: max_norm(hessian.gradient()),
            dt,
            rejected,
            iterations,
        }
    }

    fn measure(system: &mut System, x: &[V3], step: usize) -> Result<Current, Diagnosis> {
        let hessian = TangentHessian::at(system, x)?;
        let finite = |v: &[V3]| v.iter().all(|p| p.iter().all(|c| c.is_finite()));
        if !hessian.energy().is_finite() || !finite(hessian.gradient()) {
            return Err(Diagnosis::NonFinite {
                what: "energy or projected force",
                step,
            });
        }
        let inverted = first_inverted_face(&system.index, x).is_some();
        Ok(Current { hessian, inverted })
    }
}

impl Solver for Newton {
    fn save_state(&self) -> serde_json::Value {
        save_value(&SavedNewton {
            radius: self.radius,
        })
    }

    fn restore_state(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        saved: serde_json::Value,
    ) -> Result<(), String> {
        let saved: SavedNewton = load_value(saved)?;
        self.initialize(system, state).map_err(|d| d.to_string())?;
        self.radius = saved.radius;
        Ok(())
    }

    fn initialize(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis> {
        let current = Self::measure(system, &state.positions, state.step)?;
        let report = Self::report(&current.hessian, 0.0, 0, 0);
        self.current = Some(current);
        Ok(report)
    }

    /// After a population change the Hessian is measured anew at the new state. The trust radius
    /// is kept after a change of properties or positions (the energy moved smoothly) and set
    /// back to `initial_radius` after a topology change (a new local problem).
    fn reset(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        changes: &Changes,
    ) -> Result<StepReport, Diagnosis> {
        if changes.topology {
            self.radius = self.params.initial_radius;
        }
        self.initialize(system, state)
    }

    fn step(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis> {
        let p = self.params.clone();
        let step = state.step + 1;
        let mut current = self.current.take().expect("initialize() runs first");
        let g = current.hessian.gradient().to_vec();
        let g_norm = dot(&g, &g).sqrt();
        let tolerance = p.forcing.min(g_norm.sqrt()) * g_norm;
        let energy = current.hessian.energy();
        let noise = p.energy_noise * energy.abs().max(1.0);
        let mut last = Diagnosis::NonFinite {
            what: "Newton step",
            step,
        };
        let mut cg_iterations = 0;
        for rejected in 0..p.max_rejections {
            let hessian = &mut current.hessian;
            let model = truncated_cg(
                &g,
                |v| hessian.apply(system, v),
                self.radius,
                tolerance,
                p.max_cg_iterations,
            );
            cg_iterations += model.iterations;
            let mut direction = model.step;
            let mut predicted = -model.model_change;
            // Cap the largest vertex move: m(sp) = s gᵀp + ½ s² pᵀHp.
            let largest = max_norm(&direction);
            if largest > p.max_step {
                let s = p.max_step / largest;
                let gp = dot(&g, &direction);
                let php = 2.0 * (model.model_change - gp);
                predicted = -(s * gp + 0.5 * s * s * php);
                direction.iter_mut().for_each(|d| *d *= s);
            }
            let length = dot(&direction, &direction).sqrt();
            let mut trial: Vec<V3> = state
                .positions
                .iter()
                .zip(&direction)
                .map(|(x, d)| x + d)
                .collect();
            let trial_energy = match restored_energy(system, &mut trial, current.inverted, step) {
                Ok(e) => e,
                Err(problem) => {
                    last = problem;
                    self.radius = 0.25 * length.max(f64::MIN_POSITIVE);
                    continue;
                }
            };
            let actual = energy - trial_energy;
            let at_round_off = predicted <= 10.0 * noise;
            let ratio = actual / predicted;
            if !at_round_off {
                if ratio < 0.25 {
                    self.radius = 0.25 * length;
                } else if ratio > 0.75 && model.exit != Exit::Converged {
                    self.radius = (2.0 * self.radius).min(p.max_radius);
                }
                if ratio < p.accept_ratio {
                    last = poor_decrease(actual, predicted, step);
                    continue;
                }
            } else if actual < -noise {
                last = Diagnosis::EnergyRose {
                    rise: -actual,
                    step,
                };
                self.radius = 0.25 * length.max(f64::MIN_POSITIVE);
                continue;
            }
            let next = Self::measure(system, &trial, step)?;
            if at_round_off && max_norm(next.hessian.gradient()) >= max_norm(&g) {
                last = Diagnosis::Rejected {
                    reason: format!(
                        "at round-off level (energy change {actual:.3e}) the step did not \
                         lower the largest force"
                    ),
                    step,
                };
                self.radius = 0.25 * length.max(f64::MIN_POSITIVE);
                continue;
            }
            let report = Self::report(&next.hessian, length, rejected, cg_iterations);
            state.positions = trial;
            state.time += 1.0;
            self.current = Some(next);
            return Ok(report);
        }
        Err(Diagnosis::TrustRegionCollapse {
            radius: self.radius,
            step,
            last: Box::new(last),
        })
    }
}

/// Why a trial whose energy change was `actual` (a decrease when positive) against the model's
/// predicted decrease `predicted` is rejected: a rise, or too small a decrease.
fn poor_decrease(actual: f64, predicted: f64, step: usize) -> Diagnosis {
    if actual < 0.0 {
        return Diagnosis::EnergyRose {
            rise: -actual,
            step,
        };
    }
    Diagnosis::Rejected {
        reason: format!(
            "the energy fell by {actual:.3e}, only {:.2} of the {predicted:.3e} the quadratic \
             model predicted",
            actual / predicted
        ),
        step,
    }
}

#[cfg(test)]
mod poor_decrease_tests {
    use super::*;

    #[test]
    fn newton_energy_rose_by_minus_zero_is_reported_as_a_poor_decrease() {
        // A zero or positive decrease is no energy rise: no "energy rose by -0.000e0".
        for actual in [0.0, 1e-12] {
            let text = poor_decrease(actual, 1e-6, 3).to_string();
            assert!(!text.contains("rose") && text.contains("fell by"), "{text}");
        }
        let text = poor_decrease(-2e-3, 1e-6, 3).to_string();
        assert!(text.contains("energy rose by 2.000e-3"), "{text}");
    }
}

impl FromParams for Newton {
    type Params = NewtonParams;
    fn from_params(p: NewtonParams, at: &Params) -> Result<Self, ConfigError> {
        p.validate(at)?;
        Ok(Newton::new(p))
    }
}

epivm_core::register!(Solver, Newton, "newton", "trust-region Newton-Krylov on the constraint manifold (Steihaug CG on finite-difference Hessian products, escapes saddles)");

/// What Newton keeps between steps (checkpoints): the trust radius (the Hessian is measured
/// again at the restored state).
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedNewton {
    #[serde(with = "exact")]
    radius: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solvers::test_scenes::{assert_matches_euler, Scene};

    #[test]
    fn newton_reaches_the_euler_energy_on_a_perturbed_plate() {
        assert_matches_euler(
            Scene::Plate,
            Box::new(Newton::new(NewtonParams::default())),
            5.0,
        );
    }

    #[test]
    fn newton_relaxes_a_3_0_shell_to_the_euler_energy() {
        assert_matches_euler(
            Scene::Shell,
            Box::new(Newton::new(NewtonParams::default())),
            5.0,
        );
    }

    #[test]
    fn registered_with_defaults_and_invalid_parameters_name_the_field() {
        let params = Params::empty("solver.params");
        let solver = epivm_core::registry::build::<dyn Solver>("newton", &params, "solver.name");
        assert_eq!(solver.unwrap().name(), "newton");
        let bad = |edit: fn(&mut NewtonParams)| {
            let mut p = NewtonParams::default();
            edit(&mut p);
            p.validate(&params).unwrap_err().field
        };
        assert!(NewtonParams::default().validate(&params).is_ok());
        assert_eq!(
            bad(|p| p.initial_radius = 0.0),
            "solver.params.initial_radius"
        );
        assert_eq!(
            bad(|p| p.initial_radius = 1e3),
            "solver.params.initial_radius"
        );
        assert_eq!(bad(|p| p.max_step = -1.0), "solver.params.max_step");
        assert_eq!(
            bad(|p| p.max_cg_iterations = 0),
            "solver.params.max_cg_iterations"
        );
        assert_eq!(bad(|p| p.forcing = 1.0), "solver.params.forcing");
        assert_eq!(bad(|p| p.accept_ratio = 0.5), "solver.params.accept_ratio");
        assert_eq!(
            bad(|p| p.max_rejections = 0),
            "solver.params.max_rejections"
        );
        assert_eq!(bad(|p| p.modes = 3), "solver.params.modes");
    }
}
