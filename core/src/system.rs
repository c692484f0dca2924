//! The assembled mechanical system: the forces and exact constraints a scene named, on one mesh.
//!
//! Solvers see only this: energy and gradient, projection onto the constraint tangent space and
//! restoration of the constraints. Nothing a scene did not name is evaluated.

use nalgebra::Vector3;

use crate::constraint::{Constraint, ConstraintRows};
use crate::error::{ConfigError, Diagnosis};
use crate::force::{Configuration, Force};
use crate::mesh::MeshIndex;
use crate::population::Population;
use crate::projection::{project_onto_tangent, GramSolver, TangentProjector};

type V3 = Vector3<f64>;

mod lagrangian_hessian;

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
    /// Number of energy-gradient evaluations so far (the cost measure of solvers).
    pub gradient_evaluations: usize,
}

/// Most Newton iterations used to restore the constraints after a step.
const MAX_RESTORE_ITERATIONS: usize = 25;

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
            gradient_evaluations: 0,
        }
    }

    /// Moves the system to a new topology: replaces the index and drops the Gram assembly plan
    /// and symbolic factorisation (the constraints' sparsity follows the topology; the plan is
    /// also checked against each new pattern, so this only spares the comparison). Forces and
    /// constraints must be set up again ([`Self::setup`]) before the next evaluation.
    pub fn set_index(&mut self, index: MeshIndex) {
        self.index = index;
        self.gram = GramSolver::default();
    }

    /// Lets every force and constraint read its parameters and targets.
    pub fn setup(&mut self, population: &Population, positions: &[V3]) -> Result<(), ConfigError> {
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
        let config = self.config(x);
        self.forces.iter().map(|f| f.energy(&config)).sum()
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
        let mut worst: Option<(f64, Residual)> = None;
        for (constraint, range) in self.constraints.iter().zip(ranges) {
            let tolerance = constraint.tolerance();
            for r in range.clone() {
                let residual = rows.residuals[r];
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

    /// Projects `field` onto the tangent space of the constraints at `x`.
    pub fn project(&mut self, x: &[V3], field: &mut [V3]) -> Result<(), Diagnosis> {
        let (rows, _) = self.constraint_rows(x);
        if rows.is_empty() {
            return Ok(());
        }
        let factor = self.gram.factorize(&rows)?;
        project_onto_tangent(&rows, &factor, field);
        Ok(())
    }

    /// The tangent-space projector at `x`, for many projections at one configuration.
    pub fn projector(&mut self, x: &[V3]) -> Result<TangentProjector, Diagnosis> {
        let (rows, _) = self.constraint_rows(x);
        let factor = self.gram.factorize(&rows)?;
        Ok(TangentProjector::new(rows, factor))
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

    /// Restores every constraint by minimum-norm Newton steps x ← x − Jᵀ G⁻¹ g.
    /// Returns the worst residual left (within tolerance) or a drift diagnosis.
    pub fn restore(&mut self, x: &mut [V3], step: usize) -> Result<Option<Residual>, Diagnosis> {
        let mut converged_once = false;
        for _ in 0..MAX_RESTORE_ITERATIONS {
            let (rows, ranges) = self.constraint_rows(x);
            if rows.is_empty() {
                return Ok(None);
            }
            let worst = self.worst_of(&rows, &ranges).expect("rows are not empty");
            if !worst.residual.is_finite() {
                return Err(Diagnosis::NonFinite {
                    what: "constraint residual",
                    step,
                });
            }
            // One extra iteration once within tolerance: Newton then sits at round-off level.
            if worst.residual.abs() <= worst.tolerance {
                if converged_once || worst.residual.abs() <= 1e-3 * worst.tolerance {
                    return Ok(Some(worst));
                }
                converged_once = true;
            }
            let factor = self.gram.factorize(&rows)?;
            let mut lambda = rows.residuals.clone();
            factor.solve(&mut lambda);
            rows.add_transpose(&lambda, -1.0, x);
        }
        let worst = self.worst_residual(x).expect("rows are not empty");
        if worst.residual.abs() <= worst.tolerance {
            return Ok(Some(worst));
        }
        Err(Diagnosis::ConstraintDrift {
            constraint: worst.constraint,
            row: worst.row,
            residual: worst.residual,
            tolerance: worst.tolerance,
            step,
        })
    }
}

/// Largest vertex norm of a field (the "max force" of a projected force).
pub fn max_norm(field: &[V3]) -> f64 {
    field.iter().map(|f| f.norm()).fold(0.0, f64::max)
}
