//! The assembled mechanical system: the forces and exact constraints a scene named, on one mesh.
//!
//! Solvers see only this: energy and gradient, projection onto the constraint tangent space and
//! restoration of the constraints. Nothing a scene did not name is evaluated.

use std::time::Instant;

use nalgebra::Vector3;

use crate::constraint::{Constraint, ConstraintRows};
use crate::error::{ConfigError, Diagnosis};
use crate::force::{Configuration, Force};
use crate::mesh::MeshIndex;
use crate::population::Population;
use crate::profile::{AtomicTimer, Profile};
use crate::projection::{GramSolver, TangentProjector};
use crate::rows_cache::RowsCache;

/// Restoration onto the constraint manifold (`System::restore`).
mod restore;

type V3 = Vector3<f64>;

mod lagrangian_hessian;

/// Solving Gram systems: factorised, or by conjugate gradients for large ones.
mod gram_solve;
pub use gram_solve::ITERATIVE_GRAM_ROWS;
use gram_solve::PROJECTION_TOLERANCE;

/// Energy, its split by force, and the total gradient at one configuration.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Total energy.
    pub energy: f64,
    /// Energy of each force, by name.
    pub terms: Vec<(String, f64)>,
    /// ∇E per vertex, index order.
    pub gradient: Vec<V3>,
}

/// The worst constraint residual at a configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Residual {
    /// The constraint's plugin name.
    pub constraint: String,
    /// The row within that constraint.
    pub row: usize,
    /// The residual g of that row.
    pub residual: f64,
    /// The constraint's tolerance.
    pub tolerance: f64,
}

/// Forces and constraints on a fixed topology.
pub struct System {
    /// The dense topology every force and constraint is evaluated on.
    pub index: MeshIndex,
    forces: Vec<Box<dyn Force>>,
    constraints: Vec<Box<dyn Constraint>>,
    gram: GramSolver,
    /// The constraint rows (and their Gram factor) at the last configuration they were needed.
    cache: RowsCache,
    /// Number of energy-gradient evaluations so far (the cost measure of solvers).
    pub gradient_evaluations: usize,
    /// Wall time and calls of each operation so far (instrumented timers; `energy` is kept in
    /// `energy_timer`, which `&self` can update).
    profile: Profile,
    energy_timer: AtomicTimer,
    /// Gram systems of this many rows or more are solved iteratively ([`ITERATIVE_GRAM_ROWS`]).
    iterative_gram_rows: usize,
}

impl System {
    /// The system of these forces and constraints on `index` (call `setup` next).
    pub fn new(
        index: MeshIndex,
        forces: Vec<Box<dyn Force>>,
        constraints: Vec<Box<dyn Constraint>>,
    ) -> Self {
        Self {
            index,
            forces,
            constraints,
            gram: GramSolver::default(),
            cache: RowsCache::default(),
            gradient_evaluations: 0,
            profile: Profile::default(),
            energy_timer: AtomicTimer::default(),
            iterative_gram_rows: ITERATIVE_GRAM_ROWS,
        }
    }

    /// Moves the system to a new topology: replaces the index and drops the Gram assembly plan
    /// and symbolic factorisation (the constraints' sparsity follows the topology; the plan is
    /// also checked against each new pattern, so this only spares the comparison). Forces and
    /// constraints must be set up again ([`Self::setup`]) before the next evaluation.
    pub fn set_index(&mut self, index: MeshIndex) {
        self.index = index;
        self.gram = GramSolver::default();
        self.cache.clear();
    }

    /// Lets every force and constraint read its parameters and targets.
    pub fn setup(&mut self, population: &Population, positions: &[V3]) -> Result<(), ConfigError> {
        // New targets change the residuals at any configuration.
        self.cache.clear();
        for force in &mut self.forces {
            force.setup(population, &self.index)?;
        }
        for constraint in &mut self.constraints {
            constraint.setup(population, &self.index, positions)?;
        }
        Ok(())
    }

    /// Lets every constraint move the initial positions towards its manifold (once, after
    /// `setup` and before the first `restore`).
    pub fn initial_positions(&self, positions: &mut [V3]) {
        for constraint in &self.constraints {
            constraint.initial_positions(&self.index, positions);
        }
    }

    /// The forces' names, in scene order.
    pub fn force_names(&self) -> Vec<String> {
        self.forces.iter().map(|f| f.name().to_owned()).collect()
    }
    /// The constraints' names, in scene order.
    pub fn constraint_names(&self) -> Vec<String> {
        self.constraints
            .iter()
            .map(|c| c.name().to_owned())
            .collect()
    }

    fn config<'a>(&'a self, x: &'a [V3]) -> Configuration<'a> {
        Configuration {
            index: &self.index,
            positions: x,
        }
    }

    /// Energy and gradient of all forces.
    pub fn evaluate(&mut self, x: &[V3]) -> Evaluation {
        let clock = Instant::now();
        self.gradient_evaluations += 1;
        let config = self.config(x);
        let mut gradient = vec![V3::zeros(); x.len()];
        let mut terms = Vec::with_capacity(self.forces.len());
        let mut energy = 0.0;
        for force in &self.forces {
            let e = force.energy_and_gradient(&config, &mut gradient);
            energy += e;
            terms.push((force.name().to_owned(), e));
        }
        self.profile.evaluate.add(clock);
        Evaluation {
            energy,
            terms,
            gradient,
        }
    }

    /// The forces' and constraints' own `summary.json` entries at `x`, in scene order.
    pub fn observables(&self, x: &[V3]) -> Vec<(String, serde_json::Value)> {
        let config = self.config(x);
        let forces = self.forces.iter().flat_map(|f| f.observables(&config));
        let constraints = self.constraints.iter().flat_map(|c| c.observables(&config));
        forces.chain(constraints).collect()
    }

    /// Energy alone (line searches).
    pub fn energy(&self, x: &[V3]) -> f64 {
        let clock = Instant::now();
        let config = self.config(x);
        let energy = self.forces.iter().map(|f| f.energy(&config)).sum();
        self.energy_timer.add(clock);
        energy
    }

    /// Solves Gram systems of `rows` constraint rows or more by conjugate gradients (default
    /// [`ITERATIVE_GRAM_ROWS`]; 0: always, `usize::MAX`: never), for tests and benchmarks that
    /// compare the two ways. Results agree to round-off either way, not bitwise.
    pub fn set_iterative_gram_rows(&mut self, rows: usize) {
        self.iterative_gram_rows = rows;
        self.cache.clear();
    }

    /// The wall time and calls of each operation so far.
    pub fn profile(&self) -> Profile {
        Profile {
            energy: self.energy_timer.get(),
            ..self.profile
        }
    }

    /// All constraint rows at `x`, and for each constraint its row range.
    pub fn constraint_rows(&self, x: &[V3]) -> (ConstraintRows, Vec<std::ops::Range<usize>>) {
        let config = self.config(x);
        let mut rows = ConstraintRows::new();
        let mut ranges = Vec::with_capacity(self.constraints.len());
        for constraint in &self.constraints {
            let start = rows.len();
            constraint.evaluate(&config, &mut rows);
            ranges.push(start..rows.len());
        }
        (rows, ranges)
    }

    /// The worst residual relative to its constraint's tolerance.
    pub fn worst_residual(&self, x: &[V3]) -> Option<Residual> {
        let (rows, ranges) = self.constraint_rows(x);
        self.worst_of(&rows, &ranges)
    }

    fn worst_of(
        &self,
        rows: &ConstraintRows,
        ranges: &[std::ops::Range<usize>],
    ) -> Option<Residual> {
        self.worst_of_residuals(&rows.residuals, ranges)
    }

    /// The worst of `residuals` (each constraint's in its range) relative to its tolerance.
    fn worst_of_residuals(
        &self,
        residuals: &[f64],
        ranges: &[std::ops::Range<usize>],
    ) -> Option<Residual> {
        let mut worst: Option<(f64, Residual)> = None;
        for (constraint, range) in self.constraints.iter().zip(ranges) {
            let tolerance = constraint.tolerance();
            for r in range.clone() {
                let residual = residuals[r];
                let ratio = if residual.is_finite() {
                    residual.abs() / tolerance
                } else {
                    f64::INFINITY
                };
                if worst.as_ref().is_none_or(|(w, _)| ratio > *w) {
                    worst = Some((
                        ratio,
                        Residual {
                            constraint: constraint.name().to_owned(),
                            row: r - range.start,
                            residual,
                            tolerance,
                        },
                    ));
                }
            }
        }
        worst.map(|(_, r)| r)
    }

    /// Makes the cache hold the rows at `x` (evaluating them unless it already does).
    fn cache_rows(&mut self, x: &[V3]) {
        if self.cache.holds(x) {
            return;
        }
        let clock = Instant::now();
        let config = Configuration {
            index: &self.index,
            positions: x,
        };
        let (rows, ranges) = self.cache.begin(x);
        for constraint in &self.constraints {
            let start = rows.len();
            constraint.evaluate(&config, rows);
            ranges.push(start..rows.len());
        }
        self.cache.validate();
        self.profile.rows.add(clock);
    }

    /// Projects `field` onto the tangent space of the constraints at `x`.
    pub fn project(&mut self, x: &[V3], field: &mut [V3]) -> Result<(), Diagnosis> {
        self.project_to(x, field, PROJECTION_TOLERANCE)
    }

    /// [`Self::project`] leaving a normal component of at most about `tolerance` relative to
    /// the one removed, where an iterative solve is used (a direct one removes it to round-off).
    /// For a search direction that a restoration follows anyway: its normal part only adds to
    /// the constraint residual the restoration removes, and the descent test g·d with a tangent
    /// g does not see it.
    pub fn project_to(
        &mut self,
        x: &[V3],
        field: &mut [V3],
        tolerance: f64,
    ) -> Result<(), Diagnosis> {
        let clock = Instant::now();
        self.cache_rows(x);
        let mut result = Ok(());
        if !self.cache.rows.is_empty() {
            let mut lambda = self.cache.rows.apply(field);
            result = self.solve_gram(x, &mut lambda, tolerance);
            if result.is_ok() {
                self.cache.rows.add_transpose(&lambda, -1.0, field);
            }
        }
        self.profile.project.add(clock);
        result
    }

    /// The tangent-space projector at `x`, for many projections at one configuration.
    pub fn projector(&mut self, x: &[V3]) -> Result<TangentProjector, Diagnosis> {
        let clock = Instant::now();
        let result = self.cache_factor(x).map(|()| {
            let factor = self.cache.factor.clone().expect("cached above");
            TangentProjector::new(ConstraintRows::clone(&self.cache.rows), factor)
        });
        self.profile.project.add(clock);
        result
    }

    /// The projected force −P∇E at `x` for a gradient already evaluated there.
    pub fn projected_force(&mut self, x: &[V3], gradient: &[V3]) -> Result<Vec<V3>, Diagnosis> {
        let mut force: Vec<V3> = gradient.iter().map(|g| -g).collect();
        self.project(x, &mut force)?;
        Ok(force)
    }

    /// Refuses constraints that depend on each other at `x` or on the way onto them (a restore
    /// from `x` is tried on a copy): the error names the first dependent one by its scene field
    /// (`fields[i]` for constraint i).
    pub fn check_independent(&mut self, x: &[V3], fields: &[String]) -> Result<(), ConfigError> {
        if self.constraints.len() < 2 {
            return Ok(()); // nothing to depend on (and no restore to try on a large mesh)
        }
        let mut trial = x.to_vec();
        let dependent = match self.first_dependent_constraint(x) {
            Some(i) => Some(i),
            None => match self.restore(&mut trial, 0) {
                Err(Diagnosis::SingularConstraints(_)) => self.first_dependent_constraint(&trial),
                _ => None,
            },
        };
        let Some(i) = dependent else { return Ok(()) };
        let message = "depends on the constraints before it (given twice, or a second condition \
                       on what another one fixes): the constraint system is singular; remove one";
        Err(ConfigError::new(
            fields.get(i).map_or("constraints", |f| f),
            message,
        ))
    }

    /// The first constraint (scene order) whose rows depend on those before it at `x`: the
    /// constraint system is singular from it on (e.g. a constraint given twice, or two surfaces
    /// for one mid-plane). `None` when the whole system is regular at `x`.
    pub fn first_dependent_constraint(&self, x: &[V3]) -> Option<usize> {
        let regular = |rows: &ConstraintRows| {
            rows.is_empty() || GramSolver::default().factorize(rows).is_ok()
        };
        if regular(&self.constraint_rows(x).0) {
            return None;
        }
        let config = self.config(x);
        let mut rows = ConstraintRows::new();
        for (i, constraint) in self.constraints.iter().enumerate() {
            constraint.evaluate(&config, &mut rows);
            if !regular(&rows) {
                return Some(i);
            }
        }
        None
    }
}

/// Largest vertex norm of a field (the "max force" of a projected force).
pub fn max_norm(field: &[V3]) -> f64 {
    field.iter().map(|f| f.norm()).fold(0.0, f64::max)
}
