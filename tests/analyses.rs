//! End-of-run analyses: the scene's `stability` field is shorthand for the `stability` analysis
//! plugin, nothing the scene does not name runs (newton's former built-in eigen-analysis), and
//! `iterations` in the summary counts the solvers' inner iterations, not the steps again.

use epivm_core::scene::Scene;
use epivm_core::simulation::{Outcome, Simulation};

use epivm_boundary_conditions as _;
use epivm_plugins as _;
use epivm_writers as _;

/// A small relaxed plate; `extra` is spliced in after the solver.
fn plate(solver: &str, extra: &str) -> String {
    format!(
        r#"Scene(
    name: "analysis_plate",
    seed: 2,
    generator: (name: "hex_plate", params: (nx: 4, ny: 4, noise: 0.05)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [(name: "orthogonal_boundary")],
    solver: {solver},
    writers: [(name: "vtk")],
    {extra}
)"#
    )
}

const LBFGS: &str = r#"(name: "lbfgs", stop: (max_force: 1e-8, max_steps: 5000))"#;

fn run(text: &str, out: &std::path::Path) -> Outcome {
    let scene = Scene::from_ron(text, "test").unwrap();
    let outcome = Simulation::build(scene).unwrap().run(out, |_| {}).unwrap();
    assert!(outcome.diagnosis.is_none() && outcome.summary.converged);
    outcome
}

/// The final VTU frame's text.
fn final_frame(out: &std::path::Path) -> String {
    let mut frames: Vec<_> = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vtu"))
        .collect();
    frames.sort();
    std::fs::read_to_string(frames.last().unwrap()).unwrap()
}

const STABILITY_KEYS: [&str; 7] = [
    "lowest_eigenvalues",
    "eigenvalue_residuals",
    "eigenvalues_converged",
    "stable",
    "rigid_modes_deflated",
    "lanczos_iterations",
    "stability_gradient_evaluations",
];

#[test]
fn the_stability_shorthand_is_the_stability_analysis_plugin() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("shorthand"), dir.path().join("named"));
    let shorthand = run(&plate(LBFGS, "stability: Some((modes: 2)),"), &a);
    let named = run(
        &plate(
            LBFGS,
            r#"analyses: [(name: "stability", params: (modes: 2))],"#,
        ),
        &b,
    );
    for key in STABILITY_KEYS {
        let (x, y) = (
            &shorthand.summary.observables[key],
            &named.summary.observables[key],
        );
        // Same plugin, same seed: the same numbers, bit for bit (JSON text is round-trip exact).
        assert_eq!(x.to_string(), y.to_string(), "{key}");
    }
    assert_eq!(
        shorthand.summary.observables["lowest_eigenvalues"]
            .as_array()
            .unwrap()
            .len(),
        2
    );
    for out in [&a, &b] {
        let frame = final_frame(out);
        assert!(frame.contains("Name=\"mode_1\"") && frame.contains("Name=\"mode_2\""));
    }
}

#[test]
fn without_a_stability_request_no_eigen_analysis_runs_even_with_newton() {
    let dir = tempfile::tempdir().unwrap();
    let newton = r#"(name: "newton", stop: (max_force: 1e-8, max_steps: 200))"#;
    let outcome = run(&plate(newton, ""), dir.path());
    for key in STABILITY_KEYS {
        assert!(!outcome.summary.observables.contains_key(key), "{key}");
    }
    assert!(!final_frame(dir.path()).contains("mode_1"));
}

#[test]
fn newton_modes_above_zero_point_to_the_scene_stability_field() {
    let newton = r#"(name: "newton", params: (modes: 3))"#;
    let scene = Scene::from_ron(&plate(newton, ""), "test").unwrap();
    let err = Simulation::build(scene).err().unwrap().to_string();
    assert!(err.contains("solver.params.modes"), "{err}");
    assert!(err.contains("stability: Some((modes: 3))"), "{err}");
}

/// Regression, "`Summary.iterations` equal to `steps`": it duplicated the step count.
#[test]
fn summary_iterations_count_the_solvers_inner_iterations() {
    let dir = tempfile::tempdir().unwrap();
    // Newton: CG iterations, at least one per step and several on a 16-cell plate.
    let newton = r#"(name: "newton", stop: (max_force: 1e-8, max_steps: 200))"#;
    let s = run(&plate(newton, ""), &dir.path().join("newton")).summary;
    assert!(
        s.iterations > 2 * s.steps,
        "{} vs {} steps",
        s.iterations,
        s.steps
    );
    // Euler with a step far too large: every rejected trial is an iteration of its own.
    let euler =
        r#"(name: "overdamped_euler", params: (dt: 50.0), stop: (max_force: 1e-3, max_steps: 30))"#;
    let scene = Scene::from_ron(&plate(euler, ""), "test").unwrap();
    let out = dir.path().join("euler");
    let s = Simulation::build(scene)
        .unwrap()
        .run(&out, |_| {})
        .unwrap()
        .summary;
    assert!(
        s.steps > 0 && s.iterations > s.steps,
        "{} vs {} steps",
        s.iterations,
        s.steps
    );
}

#[test]
fn the_volume_error_is_the_volume_constraints_observable() {
    let dir = tempfile::tempdir().unwrap();
    let s = run(&plate(LBFGS, ""), &dir.path().join("plate")).summary;
    assert!(s.observables["max_volume_error"].as_f64().unwrap() < 1e-10);
    // A triangulated elastic shell has no volume constraint: no volume error to report (it
    // reported the volume change, 34–308, before).
    let shell = r#"Scene(
    name: "elastic_shell",
    seed: 1,
    generator: (name: "triangulated_shell", params: (h: 3, k: 0, stiffness: 1.0, rigidity: 0.1, noise: 0.01)),
    forces: [(name: "harmonic_springs"), (name: "dihedral_bending")],
    solver: (name: "lbfgs", stop: (max_force: 1e-6, max_steps: 5000)),
)"#;
    let s = run(shell, &dir.path().join("shell")).summary;
    assert!(!s.observables.contains_key("max_volume_error"), "{s:?}");
}
