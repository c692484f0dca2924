//! `sparse_newton`: Newton's method on the constraint manifold with an assembled Hessian.
//!
//! Each step assembles the Lagrangian Hessian H = ∇²E − Σ λ_r ∇²g_r from the forces' and
//! constraints' analytic `add_hessian` hooks (λ = G⁻¹J∇E, the multipliers of the projected
//! gradient g = P∇E) and solves the KKT system [H + σI, Jᵀ; J, −δI](p, μ) = (−g, 0) by sparse
//! LDLᵀ (`epivm_core::kkt`). The step is projected onto the tangent space, its largest vertex
//! move capped, and the trial x + p restored onto the manifold and checked like `newton`'s.
//! σ is a Levenberg shift: lowered 4× after a very good step (actual/predicted > ¾), raised 4×
//! after a poor one (< ¼), and raised 10× when the factorisation shows that H + σI is not
//! definite on the tangent space (a pivot of the wrong sign) or the model predicts no decrease.
//! Near a minimum σ falls to `min_shift` and convergence is quadratic; along the soft bending
//! modes of a free plate a first-order method crawls where this takes full Newton steps.
//!
//! A scene with a force or constraint that has no analytic Hessian is refused at the first
//! step, naming it (`newton` takes matrix-free products and works with any of them).
//! `iterations` in the summary counts the factorisations.

use epivm_core::checkpoint::{exact, load_value, save_value};
use epivm_core::geometry::quality::first_inverted_face;
use epivm_core::kkt::KktSolver;
use epivm_core::prelude::*;
use epivm_core::projection::{GramSolver, TangentProjector};
use schemars::JsonSchema;
use serde::Deserialize;

use super::measure::{dot, require_below};
use super::step_check::restored_energy;

type V3 = Vector3<f64>;

/// Parameters of `sparse_newton`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SparseNewtonParams {
    /// Initial Levenberg shift sigma (energy per squared length)
    pub initial_shift: f64,
    /// Smallest shift (near a minimum: a plain Newton step)
    pub min_shift: f64,
    /// Largest vertex displacement of one step.
    pub max_step: f64,
    /// Smallest actual/predicted decrease accepted (in (0, 0.25))
    pub accept_ratio: f64,
    /// Rejected trials in one step before the run stops.
    pub max_rejections: usize,
    /// Energy change, relative to max(|E|, 1), treated as round-off.
    pub energy_noise: f64,
}

impl Default for SparseNewtonParams {
    fn default() -> Self {
        Self {
            initial_shift: 1e-2,
            min_shift: 1e-9,
            max_step: 0.5,
            accept_ratio: 1e-3,
            max_rejections: 30,
            energy_noise: 1e-13,
        }
    }
}

impl SparseNewtonParams {
    /// Checks ranges; errors name the field.
    pub fn validate(&self, params: &Params) -> Result<(), ConfigError> {
        params.require_positive("min_shift", self.min_shift)?;
        params.require_positive("initial_shift", self.initial_shift)?;
        require_below(
            params,
            "min_shift",
            self.min_shift,
            ("initial_shift", self.initial_shift),
            true,
        )?;
        params.require_positive("max_step", self.max_step)?;
        params.require_positive("accept_ratio", self.accept_ratio)?;
        require_below(params, "accept_ratio", self.accept_ratio, ("", 0.25), false)?;
        if self.max_rejections == 0 {
            return Err(params.error("max_rejections", "must be at least 1"));
        }
        params.require_non_negative("energy_noise", self.energy_noise)
    }
}

/// Dual regularisation δ of the KKT system (relative to the unit constraint-row scale).
const DUAL_SHIFT: f64 = 1e-8;
/// Largest relative KKT residual of a factorisation that replaced no pivot.
const MAX_KKT_RESIDUAL: f64 = 1e-6;

/// An accepted state with everything the next step's model needs.
struct Current {
    energy: f64,
    terms: Vec<(String, f64)>,
    /// P∇E.
    gradient: Vec<V3>,
    projector: TangentProjector,
    hessian: SparseHessian,
    inverted: bool,
}

/// Levenberg–Newton with an assembled Hessian and a sparse KKT factorisation.
pub struct SparseNewton {
    params: SparseNewtonParams,
    shift: f64,
    gram: GramSolver,
    kkt: KktSolver,
    current: Option<Current>,
}

impl SparseNewton {
    /// A solver starting at the shift `params.initial_shift`.
    pub fn new(params: SparseNewtonParams) -> Self {
        Self {
            shift: params.initial_shift,
            params,
            gram: GramSolver::default(),
            kkt: KktSolver::default(),
            current: None,
        }
    }

    fn measure(
        &mut self,
        system: &mut System,
        x: &[V3],
        step: usize,
    ) -> Result<Current, Diagnosis> {
        let eval = system.evaluate(x);
        let (rows, ranges) = system.constraint_rows(x);
        let factor = self.gram.factorize(&rows)?;
        let projector = TangentProjector::new(rows, factor);
        let lambda = projector.multipliers(&eval.gradient);
        let mut gradient = eval.gradient;
        projector.project(&mut gradient);
        let finite = gradient.iter().all(|p| p.iter().all(|c| c.is_finite()));
        if !eval.energy.is_finite() || !finite {
            return Err(Diagnosis::NonFinite {
                what: "energy or projected force",
                step,
            });
        }
        let mut hessian = SparseHessian::new();
        system
            .lagrangian_hessian(x, &lambda, &ranges, &mut hessian)
            .map_err(|which| Diagnosis::Stopped {
                by: "sparse_newton".into(),
                reason: format!(
                    "{which} provides no analytic Hessian; use the solver `newton` (matrix-free \
                     Hessian products) for this scene"
                ),
                step,
            })?;
        Ok(Current {
            energy: eval.energy,
            terms: eval.terms,
            gradient,
            projector,
            hessian,
            inverted: first_inverted_face(&system.index, x).is_some(),
        })
    }

    fn report(current: &Current, dt: f64, rejected: usize, iterations: usize) -> StepReport {
        StepReport {
            energy: current.energy,
            energy_terms: current.terms.clone(),
            max_force: max_norm(&current.gradient),
            dt,
            rejected,
            iterations,
        }
    }

    fn raise(&mut self, factor: f64) {
        self.shift = (self.shift * factor).max(self.params.min_shift * 1e3);
    }
}

impl Solver for SparseNewton {
    fn save_state(&self) -> serde_json::Value {
        save_value(&SavedSparseNewton { shift: self.shift })
    }

    fn restore_state(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        saved: serde_json::Value,
    ) -> Result<(), String> {
        let saved: SavedSparseNewton = load_value(saved)?;
        self.initialize(system, state).map_err(|d| d.to_string())?;
        self.shift = saved.shift;
        Ok(())
    }

    fn initialize(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis> {
        let current = self.measure(system, &state.positions, state.step)?;
        let report = Self::report(&current, 0.0, 0, 0);
        self.current = Some(current);
        Ok(report)
    }

    /// After a topology change the shift starts again from `initial_shift` (a new problem);
    /// the KKT and Gram plans notice the new pattern themselves.
    fn reset(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        changes: &Changes,
    ) -> Result<StepReport, Diagnosis> {
        if changes.topology {
            self.shift = self.params.initial_shift;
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
        let current = self.current.take().expect("initialize() runs first");
        let g = &current.gradient;
        let rhs: Vec<V3> = g.iter().map(|v| -v).collect();
        let energy = current.energy;
        let noise = p.energy_noise * energy.abs().max(1.0);
        let mut last = Diagnosis::NonFinite {
            what: "Newton step",
            step,
        };
        let mut factorisations = 0;
        for rejected in 0..p.max_rejections {
            factorisations += 1;
            let rows = &current.projector.rows;
            let solution = self
                .kkt
                .solve(&current.hessian, rows, self.shift, DUAL_SHIFT, &rhs)?;
            let mut direction = solution.step;
            current.projector.project(&mut direction);
            let gp = dot(g, &direction);
            let php = dot(&direction, &current.hessian.apply(&direction));
            if solution.replaced_pivots > 0
                || solution.residual > MAX_KKT_RESIDUAL
                || gp + 0.5 * php >= 0.0
            {
                last = Diagnosis::Rejected {
                    reason: format!(
                        "the Hessian shifted by {:.1e} is not definite on the tangent space \
                         ({} pivots of the wrong sign, KKT residual {:.1e}, curvature {php:.1e})",
                        self.shift, solution.replaced_pivots, solution.residual
                    ),
                    step,
                };
                self.raise(10.0);
                continue;
            }
            let largest = max_norm(&direction);
            let s = if largest > p.max_step {
                p.max_step / largest
            } else {
                1.0
            };
            direction.iter_mut().for_each(|d| *d *= s);
            let predicted = -(s * gp + 0.5 * s * s * php);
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
                    self.raise(4.0);
                    continue;
                }
            };
            let actual = energy - trial_energy;
            let at_round_off = predicted <= 10.0 * noise;
            if !at_round_off {
                let ratio = actual / predicted;
                if ratio < 0.25 {
                    self.raise(4.0);
                } else if ratio > 0.75 {
                    self.shift = (self.shift / 4.0).max(p.min_shift);
                }
                if ratio < p.accept_ratio {
                    last = Diagnosis::Rejected {
                        reason: format!(
                            "energy change {actual:.3e} against a predicted decrease of \
                             {predicted:.3e}"
                        ),
                        step,
                    };
                    continue;
                }
            } else if actual < -noise {
                last = Diagnosis::EnergyRose {
                    rise: -actual,
                    step,
                };
                self.raise(4.0);
                continue;
            }
            let next = self.measure(system, &trial, step)?;
            if at_round_off && max_norm(&next.gradient) >= max_norm(g) {
                last = Diagnosis::Rejected {
                    reason: format!(
                        "at round-off level (energy change {actual:.3e}) the step did not \
                         lower the largest force"
                    ),
                    step,
                };
                self.raise(4.0);
                continue;
            }
            let report = Self::report(&next, length, rejected, factorisations);
            state.positions = trial;
            state.time += 1.0;
            self.current = Some(next);
            return Ok(report);
        }
        Err(Diagnosis::Stopped {
            by: "sparse_newton".into(),
            reason: format!(
                "{} trials rejected in one step (shift raised to {:.1e}); last: {last}",
                p.max_rejections, self.shift
            ),
            step,
        })
    }
}

impl FromParams for SparseNewton {
    type Params = SparseNewtonParams;
    fn from_params(p: SparseNewtonParams, at: &Params) -> Result<Self, ConfigError> {
        p.validate(at)?;
        Ok(SparseNewton::new(p))
    }
}

epivm_core::register!(Solver, SparseNewton, "sparse_newton", "Newton on the constraint manifold with an assembled analytic Hessian and a sparse LDLT factorisation of the KKT system (Levenberg shift)");

/// What the solver keeps between steps (checkpoints): the shift (the Hessian is assembled
/// again at the restored state).
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedSparseNewton {
    #[serde(with = "exact")]
    shift: f64,
}
