//! A relaxing (10, 10) plate with `orthogonal_boundary` keeps every cell volume at 1 and every
//! boundary lateral edge on its apico-basal axis to 1e-10 at every step.

use epivm_core::geometry::cell_volume;
use epivm_core::prelude::*;
use epivm_core::registry;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;

use epivm_boundary_conditions as _;
use epivm_plugins as _;

const SCENE: &str = r#"Scene(
    name: "plate",
    seed: 1,
    generator: (name: "hex_plate", params: (nx: 10, ny: 10, noise: 0.05)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [(name: "orthogonal_boundary")],
    solver: (name: "overdamped_euler", params: (dt: 0.1)),
)"#;

#[test]
fn volumes_and_orthogonal_edges_hold_to_1e10_throughout() {
    let simulation = Simulation::build(Scene::from_ron(SCENE, "test").unwrap()).unwrap();
    let mut system = simulation.system;
    let mut state = simulation.state;
    let mut solver = registry::build::<dyn Solver>(
        "overdamped_euler",
        &Params::empty("solver.params"),
        "solver",
    )
    .unwrap();
    system.restore(&mut state.positions, 0).unwrap();
    let first = solver.initialize(&mut system, &mut state).unwrap();
    let mut last = first.clone();
    for step in 1..=400 {
        last = solver.step(&mut system, &mut state).unwrap();
        state.step = step;
        let (rows, _) = system.constraint_rows(&state.positions);
        let worst = rows.residuals.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        assert!(
            worst < 1e-10,
            "step {step}: constraint residual {worst:.2e}"
        );
        for c in 0..system.index.cell_count() {
            let v = cell_volume(&system.index, &state.positions, c);
            assert!((v - 1.0).abs() < 1e-10, "step {step}, cell {c}: V = {v}");
        }
    }
    // It relaxed: overdamped dynamics lowered the energy and the largest force.
    assert!(last.energy < first.energy);
    assert!(
        last.max_force < 0.1 * first.max_force,
        "{} vs {}",
        last.max_force,
        first.max_force
    );
}

/// E per cell of a lone regular prism, hence of the regular sheet: 3ζ(2/9)^(2/3) G^(1/3), G = 2.
fn regular_sheet_energy_per_cell() -> f64 {
    let zeta = 1.5 * 3f64.sqrt();
    3.0 * zeta * (2.0f64 / 9.0).powf(2.0 / 3.0) * 2f64.cbrt()
}

fn relaxed_energy_per_cell(n: usize) -> f64 {
    let scene = SCENE
        .replace(
            "nx: 10, ny: 10, noise: 0.05",
            &format!("nx: {n}, ny: {n}, noise: 0.02"),
        )
        .replace(
            "solver: (name: \"overdamped_euler\", params: (dt: 0.1)),",
            "solver: (name: \"lbfgs\", stop: (max_force: 1e-8, max_steps: 20000)),",
        );
    let mut simulation = Simulation::build(Scene::from_ron(&scene, "test").unwrap()).unwrap();
    let out = tempfile::tempdir().unwrap();
    let outcome = simulation.run(out.path(), |_| {}).unwrap();
    assert!(outcome.summary.converged, "({n},{n}) did not converge");
    assert!(
        outcome.summary.observables["max_volume_error"]
            .as_f64()
            .unwrap()
            < 1e-10
    );
    outcome.summary.energy / outcome.summary.cells as f64
}

#[test]
fn relaxed_plates_sit_below_the_regular_sheet_energy_and_approach_it_as_they_grow() {
    let reference = regular_sheet_energy_per_cell();
    assert!((reference - 3.602_810_87).abs() < 1e-8);
    let deficits: Vec<f64> = [6, 8, 10]
        .iter()
        .map(|&n| reference - relaxed_energy_per_cell(n))
        .collect();
    // The free edge relaxes below the regular state (a saddle), by less per cell as N grows.
    assert!(deficits.iter().all(|&d| d > 1e-5), "{deficits:?}");
    assert!(
        deficits[0] > deficits[1] && deficits[1] > deficits[2],
        "{deficits:?}"
    );
}
