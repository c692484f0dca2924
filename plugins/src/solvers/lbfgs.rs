//! `lbfgs`: limited-memory BFGS on the constraint manifold.
//!
//! The gradient is the projected one, g = P∇E (the gradient of the Lagrangian). The direction
//! d = −H g comes from the two-loop recursion over the last `memory` pairs s = x' − x,
//! y = g' − g (a pair with sᵀy ≤ 0 is not stored), with H₀ = γI, γ = sᵀy/yᵀy of the newest pair
//! (`initial_step` before there is one), and is projected onto the tangent space. A direction that
//! is not a descent direction clears the memory and falls back to d = −γg. A backtracking
//! Armijo search follows the retraction of x + a·d onto the manifold: every trial point is
//! restored and checked (finite, restored, no new inverted face) and needs
//! E ≤ E₀ + c₁·a·gᵀd + `energy_noise`·max(|E₀|, 1); a trial point's energy is evaluated with its
//! gradient, which an accepted trial (most are: the unit step near convergence) then reuses.
//! The first trial is a = 1, shortened so no vertex moves more than `max_step` (preconditioned:
//! only while no curvature pair is stored, see below). A failed search clears the memory and
//! retries along −γg; failing that too stops the run.
//!
//! With `preconditioner: "laplacian"`, H₀ = γP⁻¹ with P the shifted graph Laplacian of the mesh
//! ([`LaplacianPreconditioner`]), γ = sᵀy/yᵀP⁻¹y: the soft long-wavelength modes that make the
//! plain solver's iteration count grow with the tissue are rescaled (on the (12,0) shell 37
//! instead of 141 steps to max force 1e-7, on the (23,0) one 53 instead of 308). Once a pair is
//! stored, γP⁻¹ sets the steps' length and `max_step` no longer caps them (capped at the default
//! 0.1, the (32,0) shell took 93 steps instead of 77). It is meant for relaxations at a fixed
//! topology (static shapes, sweeps): its smooth first steps can carry a short edge past a T1
//! threshold's reach (in `plate_t1.ron` the four defects' edges collapse to a kink without a T1
//! and the run stalls where plain L-BFGS swaps them at step 2).

use std::collections::VecDeque;

use epivm_core::checkpoint::{exact, load_value, save_value};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use super::laplacian_preconditioner::LaplacianPreconditioner;
use super::measure::{axpy, difference, dot, require_below, Measured};
use super::step_check::restore_and_check;
use super::two_loop::{self, Pair};

type V3 = Vector3<f64>;

/// Relative accuracy of the search direction's projection (when iterative): the restoration
/// that follows the step removes what normal component is left.
const DIRECTION_TOLERANCE: f64 = 1e-6;

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct LbfgsParams {
    /// Number of stored (s, y) pairs.
    pub memory: usize,
    /// H0 = initial_step I until the first curvature pair.
    pub initial_step: f64,
    /// Largest vertex displacement of the first trial point (with the Laplacian preconditioner:
    /// only while no curvature pair is stored).
    pub max_step: f64,
    /// Sufficient-decrease constant c1 (in (0, 0.5))
    pub armijo: f64,
    /// Halvings of the step before the search fails.
    pub max_backtracks: usize,
    /// Energy rise, relative to max(|E|, 1), forgiven as round-off.
    pub energy_noise: f64,
    /// H₀ of the two-loop recursion: γI (`"none"`) or γP⁻¹ with the mesh's graph Laplacian
    /// P = L + `preconditioner_shift`·d̄·I (`"laplacian"`).
    #[serde(deserialize_with = "epivm_core::params::named")]
    pub preconditioner: LbfgsPreconditioner,
    /// The Laplacian preconditioner's shift, relative to the mean vertex degree d̄.
    pub preconditioner_shift: f64,
    /// The Laplacian's weight of a lateral edge (a vertex and its apical/basal twin), relative
    /// to an edge within a sheet.
    pub preconditioner_lateral_weight: f64,
}

/// The initial inverse Hessian's shape (its scale γ comes from the newest curvature pair).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
// Variants without doc comments: schemars then lists the names as a plain string enum.
pub enum LbfgsPreconditioner {
    // H₀ = γI.
    None,
    // H₀ = γ(L + shift·d̄·I)⁻¹, L the Laplacian of the edge graph, d̄ its mean degree.
    Laplacian,
}

impl Default for LbfgsParams {
    fn default() -> Self {
        Self {
            memory: 10,
            initial_step: 0.1,
            max_step: 0.1,
            armijo: 1e-4,
            max_backtracks: 30,
            energy_noise: 1e-13,
            preconditioner: LbfgsPreconditioner::None,
            preconditioner_shift: 0.01,
            preconditioner_lateral_weight: 0.25,
        }
    }
}

impl LbfgsParams {
    /// Checks ranges; errors name the field.
    pub fn validate(&self, params: &Params) -> Result<(), ConfigError> {
        if self.memory == 0 {
            return Err(params.error("memory", "must be at least 1"));
        }
        params.require_positive("initial_step", self.initial_step)?;
        params.require_positive("max_step", self.max_step)?;
        params.require_positive("armijo", self.armijo)?;
        require_below(params, "armijo", self.armijo, ("", 0.5), false)?;
        if self.max_backtracks == 0 {
            return Err(params.error("max_backtracks", "must be at least 1"));
        }
        params.require_non_negative("energy_noise", self.energy_noise)?;
        params.require_positive("preconditioner_shift", self.preconditioner_shift)?;
        params.require_non_negative(
            "preconditioner_lateral_weight",
            self.preconditioner_lateral_weight,
        )
    }
}

/// A trial point that passed the line search: the state, its measurement, the step length.
struct Accepted {
    x: Vec<V3>,
    next: Measured,
    a: f64,
}

/// L-BFGS with projection, retraction by restoration and an Armijo line search.
pub struct Lbfgs {
    params: LbfgsParams,
    pairs: VecDeque<Pair>,
    gamma: f64,
    current: Option<Measured>,
    preconditioner: Option<LaplacianPreconditioner>,
    /// P⁻¹g at the current state, g = −force (when preconditioned): the one solve per step.
    preconditioned_gradient: Option<Vec<V3>>,
}

impl Lbfgs {
    pub fn new(params: LbfgsParams) -> Self {
        Self {
            gamma: params.initial_step,
            params,
            pairs: VecDeque::new(),
            current: None,
            preconditioner: None,
            preconditioned_gradient: None,
        }
    }

    /// P⁻¹g for the gradient g = −force, where there is a preconditioner.
    fn preconditioned(&self, force: &[V3]) -> Option<Vec<V3>> {
        self.preconditioner.as_ref().map(|p| {
            let mut hg: Vec<V3> = force.iter().map(|f| -f).collect();
            p.apply(&mut hg);
            hg
        })
    }

    /// (Re)builds the preconditioner when asked for one and the topology has changed.
    fn prepare_preconditioner(&mut self, system: &System) -> Result<(), Diagnosis> {
        if self.params.preconditioner == LbfgsPreconditioner::Laplacian
            && self
                .preconditioner
                .as_ref()
                .is_none_or(|p| !p.fits(&system.index))
        {
            let (shift, lateral) = (
                self.params.preconditioner_shift,
                self.params.preconditioner_lateral_weight,
            );
            let p = LaplacianPreconditioner::new(&system.index, shift, lateral)?;
            self.preconditioner = Some(p);
        }
        Ok(())
    }

    /// Stores the pair (s, y) unless sᵀy ≤ 0, dropping the oldest beyond `memory`; `hy` is
    /// P⁻¹y when preconditioned (else empty).
    fn remember(&mut self, s: Vec<V3>, y: Vec<V3>, hy: Vec<V3>) {
        let sy = dot(&s, &y);
        if sy > 0.0 {
            // γ = sᵀy / yᵀP⁻¹y: exact for a quadratic whose Hessian is a multiple of P. (The
            // other Barzilai–Borwein scale, sᵀPs / sᵀy, took more steps and more time on the
            // (23,0) shell.)
            let yhy = if hy.is_empty() {
                dot(&y, &y)
            } else {
                dot(&y, &hy)
            };
            self.gamma = sy / yhy;
            if self.pairs.len() == self.params.memory {
                self.pairs.pop_front();
            }
            let rho = 1.0 / sy;
            self.pairs.push_back(Pair { s, y, rho, hy });
        }
    }

    /// Whether the first trial is shortened to `max_step`: always without the preconditioner;
    /// with it only while no curvature pair is stored, since γ·P⁻¹ then sets the step's
    /// length. (On large shells the cap cut the preconditioned steps short: capped at 0.1 on
    /// every step, the (32,0) shell took 93 steps to max force 1e-7 instead of 77.)
    fn step_is_capped(&self) -> bool {
        self.preconditioner.is_none() || self.pairs.is_empty()
    }

    /// Backtracks along `d` from `x`, counting the rejected trials in `backtracks`; a failed
    /// search is a step collapse naming the last vertex displacement tried.
    fn search(
        &self,
        system: &mut System,
        x: &[V3],
        d: &[V3],
        step: usize,
        backtracks: &mut usize,
    ) -> Result<Accepted, Diagnosis> {
        let p = &self.params;
        let current = self.current.as_ref().expect("initialize() runs first");
        let slope = -dot(&current.force, d);
        let allowed_noise = p.energy_noise * current.energy.abs().max(1.0);
        let mut a = if self.step_is_capped() {
            (p.max_step / max_norm(d)).min(1.0)
        } else {
            1.0
        };
        let mut last = Diagnosis::NonFinite {
            what: "search direction",
            step,
        };
        for _ in 0..p.max_backtracks {
            let mut trial = x.to_vec();
            axpy(&mut trial, a, d);
            // The trial's energy comes with its gradient: most trials are accepted (the unit
            // step near convergence), and an accepted one then costs no second evaluation.
            let outcome =
                restore_and_check(system, &mut trial, current.inverted, step).and_then(|()| {
                    let eval = system.evaluate(&trial);
                    let e = eval.energy;
                    if !e.is_finite() {
                        return Err(Diagnosis::NonFinite {
                            what: "energy",
                            step,
                        });
                    }
                    if e > current.energy + p.armijo * a * slope + allowed_noise {
                        return Err(Diagnosis::EnergyRose {
                            rise: e - current.energy,
                            step,
                        });
                    }
                    let known = (!current.inverted).then_some(false);
                    Measured::from_evaluation(system, &trial, eval, known, step)
                });
            match outcome {
                Ok(next) => return Ok(Accepted { x: trial, next, a }),
                Err(problem) => last = problem,
            }
            *backtracks += 1;
            a *= 0.5;
        }
        Err(Diagnosis::LineSearchFailed {
            length: 2.0 * a * max_norm(d),
            step,
            last: Box::new(last),
        })
    }
}

impl Solver for Lbfgs {
    fn save_state(&self) -> serde_json::Value {
        let pairs = self.pairs.iter();
        save_value(&SavedLbfgs {
            gamma: self.gamma,
            pairs: pairs
                .map(|p| SavedPair {
                    s: p.s.clone(),
                    y: p.y.clone(),
                    rho: p.rho,
                    hy: p.hy.clone(),
                })
                .collect(),
        })
    }

    fn restore_state(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        saved: serde_json::Value,
    ) -> Result<(), String> {
        let saved: SavedLbfgs = load_value(saved)?;
        self.initialize(system, state).map_err(|d| d.to_string())?;
        let n = state.positions.len();
        if saved.pairs.iter().any(|p| p.s.len() != n || p.y.len() != n) {
            return Err("saved curvature pairs do not match the vertices".into());
        }
        self.gamma = saved.gamma;
        let preconditioned = self.preconditioner.is_some();
        if saved
            .pairs
            .iter()
            .any(|p| p.hy.len() != if preconditioned { n } else { 0 })
        {
            return Err("saved curvature pairs do not match the preconditioner".into());
        }
        let pairs = saved.pairs.into_iter();
        self.pairs = pairs
            .map(|p| Pair {
                s: p.s,
                y: p.y,
                rho: p.rho,
                hy: p.hy,
            })
            .collect();
        Ok(())
    }

    fn initialize(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
    ) -> Result<StepReport, Diagnosis> {
        self.prepare_preconditioner(system)?;
        let current = Measured::at(system, &state.positions, state.step)?;
        let report = current.report(0.0, 0);
        self.preconditioned_gradient = self.preconditioned(&current.force);
        self.current = Some(current);
        Ok(report)
    }

    /// After a population change the curvature pairs belong to the old energy (and, after a
    /// topology change, to another index): they are dropped. The scale γ of H₀ is kept, a
    /// local change leaving the typical curvature as it was.
    fn reset(
        &mut self,
        system: &mut System,
        state: &mut SolverState,
        _changes: &Changes,
    ) -> Result<StepReport, Diagnosis> {
        self.pairs.clear();
        self.initialize(system, state)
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
            let g: Vec<V3> = current.force.iter().map(|f| -f).collect();
            let hg = self.preconditioned_gradient.as_deref();
            let mut d = two_loop::direction(&self.pairs, self.gamma, &g, hg);
            system.project_to(&state.positions, &mut d, DIRECTION_TOLERANCE)?;
            let descent = dot(&g, &d) < 0.0 && d.iter().all(|v| v.iter().all(|c| c.is_finite()));
            if !descent {
                self.pairs.clear();
                d = match hg {
                    Some(hg) => {
                        let mut d: Vec<V3> = hg.iter().map(|v| v * -self.gamma).collect();
                        system.project_to(&state.positions, &mut d, DIRECTION_TOLERANCE)?;
                        d
                    }
                    None => current.force.iter().map(|f| f * self.gamma).collect(),
                };
            }
            match self.search(system, &state.positions, &d, step, &mut rejected) {
                Ok(Accepted { x, next, a }) => {
                    let s = difference(&x, &state.positions);
                    let y = difference(&current.force, &next.force);
                    let next_hg = self.preconditioned(&next.force);
                    // P⁻¹y = P⁻¹g' − P⁻¹g: the new state's solve serves both.
                    let hy = match (&next_hg, &self.preconditioned_gradient) {
                        (Some(new), Some(old)) => difference(new, old),
                        _ => Vec::new(),
                    };
                    self.remember(s, y, hy);
                    self.preconditioned_gradient = next_hg;
                    let report = next.report(a, rejected);
                    state.positions = x;
                    state.time += 1.0;
                    self.current = Some(next);
                    return Ok(report);
                }
                Err(collapse) if self.pairs.is_empty() => return Err(collapse),
                Err(_) => self.pairs.clear(),
            }
        }
    }
}

impl FromParams for Lbfgs {
    type Params = LbfgsParams;
    fn from_params(p: LbfgsParams, at: &Params) -> Result<Self, ConfigError> {
        p.validate(at)?;
        Ok(Lbfgs::new(p))
    }
}

epivm_core::register!(Solver, Lbfgs, "lbfgs", "limited-memory BFGS on the constraint manifold: projected two-loop direction, Armijo backtracking with restoration");

/// What L-BFGS keeps between steps (checkpoints): its memory and the scale of H₀.
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedLbfgs {
    #[serde(with = "exact")]
    gamma: f64,
    pairs: Vec<SavedPair>,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct SavedPair {
    #[serde(with = "exact::vectors")]
    s: Vec<V3>,
    #[serde(with = "exact::vectors")]
    y: Vec<V3>,
    #[serde(with = "exact")]
    rho: f64,
    /// P⁻¹y (empty without a preconditioner, and in checkpoints written before it existed).
    #[serde(default, with = "exact::vectors")]
    hy: Vec<V3>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solvers::test_scenes::{assert_matches_euler, Scene};

    #[test]
    fn lbfgs_reaches_the_euler_energy_on_a_perturbed_plate_with_many_times_fewer_gradients() {
        assert_matches_euler(
            Scene::Plate,
            Box::new(Lbfgs::new(LbfgsParams::default())),
            20.0,
        );
    }

    #[test]
    fn lbfgs_relaxes_a_3_0_shell_to_the_euler_energy_with_many_times_fewer_gradients() {
        assert_matches_euler(
            Scene::Shell,
            Box::new(Lbfgs::new(LbfgsParams::default())),
            10.0,
        );
    }

    #[test]
    fn laplacian_preconditioned_lbfgs_relaxes_a_3_0_shell_and_a_plate_to_the_euler_energy() {
        let params = LbfgsParams {
            preconditioner: LbfgsPreconditioner::Laplacian,
            ..LbfgsParams::default()
        };
        for scene in [Scene::Shell, Scene::Plate] {
            assert_matches_euler(scene, Box::new(Lbfgs::new(params.clone())), 10.0);
        }
    }

    /// The largest vertex displacement of each of the first `steps` steps on the 3-0 shell.
    fn displacements(params: LbfgsParams, steps: usize) -> Vec<f64> {
        let (mut system, mut state) = crate::solvers::test_scenes::start(Scene::Shell);
        let mut solver = Lbfgs::new(params);
        solver.initialize(&mut system, &mut state).unwrap();
        (0..steps)
            .map(|_| {
                let before = state.positions.clone();
                solver.step(&mut system, &mut state).unwrap();
                state.step += 1;
                max_norm(&difference(&state.positions, &before))
            })
            .collect()
    }

    #[test]
    fn max_step_caps_every_plain_step_and_only_the_first_preconditioned_one() {
        let max_step = 1e-3;
        // The restoration adds a second-order normal correction to the capped tangent step.
        let allowed = max_step * 1.01;
        let plain = displacements(
            LbfgsParams {
                max_step,
                ..LbfgsParams::default()
            },
            6,
        );
        assert!(plain.iter().all(|d| *d <= allowed), "{plain:?}");
        let preconditioned = displacements(
            LbfgsParams {
                max_step,
                preconditioner: LbfgsPreconditioner::Laplacian,
                ..LbfgsParams::default()
            },
            6,
        );
        assert!(preconditioned[0] <= allowed, "{preconditioned:?}");
        // Once a curvature pair is stored, γ·P⁻¹ sets the step: far longer than the cap here.
        assert!(
            preconditioned[1..].iter().any(|d| *d > 10.0 * max_step),
            "{preconditioned:?}"
        );
    }

    #[test]
    fn registered_with_defaults_and_invalid_parameters_name_the_field() {
        let params = Params::empty("solver.params");
        let solver = epivm_core::registry::build::<dyn Solver>("lbfgs", &params, "solver.name");
        assert_eq!(solver.unwrap().name(), "lbfgs");
        let bad = |edit: fn(&mut LbfgsParams)| {
            let mut p = LbfgsParams::default();
            edit(&mut p);
            p.validate(&params).unwrap_err().field
        };
        assert!(LbfgsParams::default().validate(&params).is_ok());
        assert_eq!(bad(|p| p.memory = 0), "solver.params.memory");
        assert_eq!(bad(|p| p.max_step = 0.0), "solver.params.max_step");
        assert_eq!(bad(|p| p.initial_step = -1.0), "solver.params.initial_step");
        assert_eq!(bad(|p| p.armijo = 0.7), "solver.params.armijo");
        assert_eq!(
            bad(|p| p.max_backtracks = 0),
            "solver.params.max_backtracks"
        );
        assert_eq!(bad(|p| p.energy_noise = -1.0), "solver.params.energy_noise");
        assert_eq!(
            bad(|p| p.preconditioner_shift = 0.0),
            "solver.params.preconditioner_shift"
        );
        assert_eq!(
            bad(|p| p.preconditioner_lateral_weight = -1.0),
            "solver.params.preconditioner_lateral_weight"
        );
    }
}
