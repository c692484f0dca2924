//! Test scenes for the solvers: a perturbed hexagonal plate and a Caspar–Klug shell with
//! surface tension and volume conservation, and a relaxation loop that checks every cell
//! volume after every step. The Euler references are computed once and shared.

use std::sync::OnceLock;

use epivm_core::geometry::cell_volume;
use epivm_core::prelude::*;

use super::overdamped_euler::{EulerParams, OverdampedEuler};
use crate::generators::caspar_klug::generator::CasparKlug;
use crate::generators::hex_plate::HexPlate;
use crate::vertex_model::surface_tension::SurfaceTension;
use crate::vertex_model::volume_constraint::VolumeConstraint;

/// Which scene to relax.
#[derive(Clone, Copy, Debug)]
pub enum Scene {
    /// A free 4 × 4 plate at Γ = 0.5, every vertex displaced by up to 0.1 s. (At Γ = 1 free
    /// plates shrink an edge to zero length: there is no minimum without T1 transitions.)
    Plate,
    /// The (3, 0) shell (92 cells), Γ = 1.
    Shell,
}

/// The end of a relaxation.
#[derive(Clone, Debug)]
pub struct Relaxed {
    pub energy: f64,
    pub gradient_evaluations: usize,
    pub steps: usize,
}

/// The force tolerance the tests relax to.
pub const MAX_FORCE: f64 = 1e-8;

pub fn build(scene: Scene) -> (System, Vec<Vector3<f64>>) {
    let population = match scene {
        Scene::Plate => HexPlate {
            noise: 0.1,
            ..HexPlate::new(4, 4, 0.5)
        }
        .generate(3),
        Scene::Shell => CasparKlug {
            h: 3,
            k: 0,
            gamma_apical: 1.0,
            gamma_basal: 1.0,
            gamma_lateral: 1.0,
            start_radius: Default::default(),
        }
        .generate(0),
    }
    .unwrap();
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    let mut system = System::new(
        index,
        vec![Box::new(SurfaceTension::default())],
        vec![Box::new(VolumeConstraint::with_default_tolerance())],
    );
    system.setup(&population, &x).unwrap();
    (system, x)
}

fn assert_unit_volumes(system: &System, x: &[Vector3<f64>], step: usize) {
    for c in 0..system.index.cell_count() {
        let v = cell_volume(&system.index, x, c);
        assert!((v - 1.0).abs() < 1e-10, "step {step}: cell {c} has V = {v}");
    }
}

/// `scene`'s system and its restored start, as a solver's state at step 0.
pub fn start(scene: Scene) -> (System, SolverState) {
    let (mut system, positions) = build(scene);
    let mut state = SolverState {
        positions,
        time: 0.0,
        time_carry: 0.0,
        step: 0,
    };
    system.restore(&mut state.positions, 0).unwrap();
    (system, state)
}

/// Relaxes `scene` with `solver` to `MAX_FORCE`, checking the volumes at every step.
pub fn relax(scene: Scene, mut solver: Box<dyn Solver>, max_steps: usize) -> Relaxed {
    let (mut system, mut state) = start(scene);
    let mut report = solver.initialize(&mut system, &mut state).unwrap();
    assert_unit_volumes(&system, &state.positions, 0);
    while report.max_force >= MAX_FORCE {
        assert!(
            state.step < max_steps,
            "{} did not converge on {scene:?} in {max_steps} steps: max force {:.3e}",
            solver.name(),
            report.max_force
        );
        report = solver
            .step(&mut system, &mut state)
            .unwrap_or_else(|d| panic!("{} on {scene:?}: {d}", solver.name()));
        state.step += 1;
        assert_unit_volumes(&system, &state.positions, state.step);
    }
    Relaxed {
        energy: report.energy,
        gradient_evaluations: system.gradient_evaluations,
        steps: state.step,
    }
}

/// Overdamped Euler at dt = 0.1 on `scene`, computed once per test binary.
pub fn euler(scene: Scene) -> &'static Relaxed {
    static PLATE: OnceLock<Relaxed> = OnceLock::new();
    static SHELL: OnceLock<Relaxed> = OnceLock::new();
    let cell = match scene {
        Scene::Plate => &PLATE,
        Scene::Shell => &SHELL,
    };
    cell.get_or_init(|| {
        let params = EulerParams {
            dt: 0.1,
            ..EulerParams::default()
        };
        relax(scene, Box::new(OverdampedEuler::new(params)), 200_000)
    })
}

/// Relaxes `scene` with `solver` and asserts that it reaches the Euler energy to 1e-8 relative
/// with at least `min_speedup` times fewer gradient evaluations.
pub fn assert_matches_euler(scene: Scene, solver: Box<dyn Solver>, min_speedup: f64) {
    let name = solver.name().to_owned();
    let other = relax(scene, solver, 20_000);
    let reference = euler(scene);
    let relative = (other.energy - reference.energy).abs() / reference.energy.abs();
    let speedup = reference.gradient_evaluations as f64 / other.gradient_evaluations as f64;
    println!(
        "{scene:?}: euler E = {:.12} in {} gradient evaluations, {name} E = {:.12} in {} \
         ({} steps): {speedup:.1}× fewer",
        reference.energy,
        reference.gradient_evaluations,
        other.energy,
        other.gradient_evaluations,
        other.steps
    );
    assert!(
        relative < 1e-8,
        "{scene:?}: {name} E = {} vs euler {} (relative {relative:.2e})",
        other.energy,
        reference.energy
    );
    assert!(
        speedup >= min_speedup,
        "{scene:?}: {name} used only {speedup:.1}× fewer gradient evaluations than euler"
    );
}
