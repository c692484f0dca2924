//! Test helpers: perturbed plates, boundary conditions from the registry, relaxation with the
//! paper's Euler solver, finite-difference checks of every constraint row, Gram conditioning.

use epivm_core::geometry::cell_volume;
use epivm_core::prelude::*;
use epivm_core::registry;
use epivm_core::testing::check_gradient;
use epivm_plugins::prelude::{HexPlate, SurfaceTension};
use epivm_plugins::solvers::overdamped_euler::{EulerParams, OverdampedEuler};
use epivm_plugins::vertex_model::volume_constraint::VolumeConstraint;
use nalgebra::{DMatrix, SymmetricEigen};

type V3 = Vector3<f64>;

/// A Γ = 1 plate with every vertex displaced by up to `noise`·s (seeded), and its index.
pub fn plate(nx: i64, ny: i64, noise: f64, seed: u64) -> (Population, MeshIndex, Vec<V3>) {
    let population = HexPlate {
        noise,
        ..HexPlate::new(nx, ny, 1.0)
    }
    .generate(seed)
    .unwrap();
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    (population, index, x)
}

pub fn surface_tension() -> Box<dyn Force> {
    Box::new(SurfaceTension::default())
}

/// A registered boundary condition built from RON parameters, e.g. `"(curvature: 0.1)"`.
pub fn boundary(name: &str, params: &str) -> BoundaryCondition {
    let params = match ron::from_str(params).unwrap() {
        ron::Value::Unit => Params::empty("test"),
        value => Params::new(value, "test"),
    };
    *registry::build::<BoundaryCondition>(name, &params, "test").unwrap()
}

/// A registered boundary condition that must be a constraint.
pub fn constraint(name: &str, params: &str) -> Box<dyn Constraint> {
    match boundary(name, params) {
        BoundaryCondition::Constraint(c) => c,
        BoundaryCondition::Force(_) => panic!("{name} is a force"),
    }
}

/// The end of a relaxation.
pub struct Relaxed {
    pub system: System,
    pub x: Vec<V3>,
    pub max_force: f64,
    /// The largest projected force after the first restoration.
    pub initial_force: f64,
    pub steps: usize,
}

impl Relaxed {
    /// Asserts that relaxation reached 1e-6 or cut the largest projected force 1000-fold.
    pub fn assert_relaxed(&self) {
        assert!(
            self.max_force < 1e-6 || self.max_force < 1e-3 * self.initial_force,
            "max force {:.3e} (from {:.3e}) after {} steps",
            self.max_force,
            self.initial_force,
            self.steps
        );
    }
}

/// The system of `forces`, volume conservation and `constraints`, set up at the initial geometry.
pub fn assemble(
    population: &Population,
    forces: Vec<Box<dyn Force>>,
    constraints: Vec<Box<dyn Constraint>>,
) -> (System, Vec<V3>) {
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    let mut all: Vec<Box<dyn Constraint>> =
        vec![Box::new(VolumeConstraint::with_default_tolerance())];
    all.extend(constraints);
    let mut system = System::new(index, forces, all);
    system.setup(population, &x).unwrap();
    (system, x)
}

/// Relaxes `population` with volume conservation plus `constraints` (moved to their initial
/// positions and restored first, as the core does) by forward Euler until the projected force is below 1e-6 or `max_steps`.
pub fn relax(
    population: &Population,
    forces: Vec<Box<dyn Force>>,
    constraints: Vec<Box<dyn Constraint>>,
    max_steps: usize,
) -> Relaxed {
    let (mut system, mut x) = assemble(population, forces, constraints);
    system.initial_positions(&mut x);
    let mut state = SolverState {
        positions: x,
        time: 0.0,
        time_carry: 0.0,
        step: 0,
    };
    system.restore(&mut state.positions, 0).unwrap();
    let mut solver = OverdampedEuler::new(EulerParams::default());
    let mut report = solver.initialize(&mut system, &mut state).unwrap();
    let initial_force = report.max_force;
    while report.max_force >= 1e-6 && state.step < max_steps {
        report = solver.step(&mut system, &mut state).unwrap();
        state.step += 1;
    }
    Relaxed {
        system,
        x: state.positions,
        max_force: report.max_force,
        initial_force,
        steps: state.step,
    }
}

/// Asserts that every cell has unit volume to 1e-10.
pub fn volumes(system: &System, x: &[V3]) {
    for c in 0..system.index.cell_count() {
        let v = cell_volume(&system.index, x, c);
        assert!((v - 1.0).abs() < 1e-10, "cell {c} has V = {v}");
    }
}

fn rows_at(constraint: &dyn Constraint, index: &MeshIndex, x: &[V3]) -> ConstraintRows {
    let mut rows = ConstraintRows::new();
    constraint.evaluate(
        &Configuration {
            index,
            positions: x,
        },
        &mut rows,
    );
    rows
}

/// Finite-difference check of every row's gradient; returns the number of rows.
pub fn check_rows(constraint: &dyn Constraint, index: &MeshIndex, x: &[V3]) -> usize {
    let count = rows_at(constraint, index, x).len();
    for r in 0..count {
        check_gradient(
            x,
            |p| rows_at(constraint, index, p).residuals[r],
            |p, g| {
                g.fill(V3::zeros());
                for (v, d) in rows_at(constraint, index, p).row(r) {
                    g[*v as usize] += d;
                }
            },
        );
    }
    count
}

/// Smallest and largest eigenvalue of the dense Gram matrix J Jᵀ of all rows of `system` at `x`.
pub fn gram_spectrum(system: &System, x: &[V3]) -> (f64, f64) {
    let (rows, _) = system.constraint_rows(x);
    let mut j = DMatrix::<f64>::zeros(rows.len(), 3 * x.len());
    for r in 0..rows.len() {
        for (v, g) in rows.row(r) {
            for k in 0..3 {
                j[(r, 3 * *v as usize + k)] += g[k];
            }
        }
    }
    let eigen = SymmetricEigen::new(&j * j.transpose()).eigenvalues;
    (eigen.min(), eigen.max())
}
