//! Stability at the extremes of the parameter space: flat (Γ = 0.05) to tall (Γ = 5) cells, an
//! Euler step far too large, a plate strained by ±30%, and a tall shell whose inner (apical)
//! faces collapse at the defects (paper, Fig. 5(c)). Each run converges, reaches its step limit
//! or stops with a diagnosis; none writes a NaN, and every cell volume stays 1 to 1e-10.
//!
//! (At the extremes free plates and small shells have no minimum without T1 transitions, which
//! the model does not perform: their edges shrink, `collapse_detector` reports `short_edge`, and
//! the run ends at its step limit or with a step-collapse diagnosis. That is the honest outcome.)

mod common;

use common::*;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use epivm_core::summary::Summary;

use epivm_boundary_conditions as _;
use epivm_plugins as _;

/// Runs `scene` with the binary; exit 0 (converged or step limit) or 3 (diagnosis). Checks that
/// summary.json has no NaN (serde writes it as null), finite energy and force, and unit volumes.
fn run_scene(scene: &str) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let path = write_scene(dir.path(), "scene.ron", scene);
    let out = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        dir.path().join("out").to_str().unwrap(),
        "--quiet",
    ]);
    let code = out.status.code();
    assert!(
        matches!(code, Some(0 | 3)),
        "exit {code:?}: {}",
        stderr(&out)
    );
    let text = std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap();
    assert!(!text.contains("null") && !text.contains("NaN"), "{text}");
    let s: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in ["energy", "max_force", "max_volume_error"] {
        assert!(s[key].as_f64().unwrap().is_finite(), "{key}: {text}");
    }
    assert!(s["max_volume_error"].as_f64().unwrap() < 1e-10, "{text}");
    if code == Some(3) {
        assert!(!s["diagnosis"].as_str().unwrap().is_empty());
    }
    s
}

fn plate(n: usize, gamma: f64, noise: f64, solver: &str, extra: &str) -> String {
    format!(
        r#"Scene(name: "extreme_plate", seed: 3,
    generator: (name: "hex_plate", params: (nx: {n}, ny: {n}, gamma_apical: {gamma}, gamma_basal: {gamma}, noise: {noise})),
    forces: [(name: "surface_tension")], constraints: [(name: "volume_constraint")],
    boundary_conditions: [(name: "orthogonal_boundary"){extra}],
    modifiers: [(name: "collapse_detector")], solver: {solver})"#
    )
}

fn shell(h: usize, gamma: f64, modifiers: &str, max_steps: usize) -> String {
    format!(
        r#"Scene(name: "extreme_shell", seed: 1,
    generator: (name: "caspar_klug", params: (h: {h}, k: 0, gamma_apical: {gamma}, gamma_basal: {gamma})),
    forces: [(name: "surface_tension")], constraints: [(name: "volume_constraint")],
    modifiers: [{modifiers}],
    solver: (name: "lbfgs", stop: (max_force: 1e-8, max_steps: {max_steps})))"#
    )
}

#[test]
fn flat_to_tall_cells_relax_without_nan_and_keep_unit_volumes() {
    let lbfgs = "(name: \"lbfgs\", stop: (max_force: 1e-8, max_steps: 400))";
    for gamma in [0.05, 0.2, 1.0, 5.0] {
        let s = run_scene(&plate(4, gamma, 0.02, lbfgs, ""));
        println!("plate Γ = {gamma}: {s}");
    }
    for (h, gamma) in [(2, 0.05), (3, 0.05), (3, 1.5)] {
        let modifiers = "(name: \"collapse_detector\"), (name: \"shell_observables\")";
        let s = run_scene(&shell(h, gamma, modifiers, 400));
        assert!(s["asphericity"].as_f64().unwrap().is_finite());
        println!("({h},0) Γ = {gamma}: {s}");
    }
}

#[test]
fn tall_cells_that_cannot_fit_a_small_shell_are_rejected_as_bad_input() {
    // (3,0) at Γ = 5: the reference height (≈ 4.9) exceeds what 92 unit cells can close around.
    let dir = tempfile::tempdir().unwrap();
    let path = write_scene(dir.path(), "scene.ron", &shell(3, 5.0, "", 10));
    let out_dir = dir.path().join("out");
    let out = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(!out_dir.join("summary.json").exists());
}

#[test]
fn euler_with_a_far_too_large_step_shrinks_it_and_converges_or_stops_with_a_diagnosis() {
    for solver in [
        "(name: \"overdamped_euler\", params: (dt: 50.0)",
        "(name: \"adaptive_euler\", params: (dt: 50.0, dt_max: 50.0)",
    ] {
        let scene = format!(
            r#"Scene(name: "large_dt", generator: (name: "caspar_klug", params: (h: 3, k: 0)),
            forces: [(name: "surface_tension")], constraints: [(name: "volume_constraint")],
            solver: {solver}, stop: (max_force: 1e-6, max_steps: 20000)))"#
        );
        let s = run_scene(&scene);
        let (time, steps) = (s["time"].as_f64().unwrap(), s["steps"].as_f64().unwrap());
        // Rejected steps were retried smaller: the mean accepted step is far below dt = 50.
        assert!(time / steps < 5.0, "mean dt {} in {s}", time / steps);
        assert!(
            s["converged"].as_bool().unwrap() || s.get("diagnosis").is_some(),
            "{s}"
        );
        println!("{solver}: mean dt {:.3}, {s}", time / steps);
    }
}

fn relaxed_strained_plate(scale_x: f64, extra: &str) -> (Summary, f64) {
    let lbfgs = "(name: \"lbfgs\", stop: (max_force: 1e-8, max_steps: 300))";
    let scene = Scene::from_ron(&plate(6, 1.0, 0.02, lbfgs, extra), "test").unwrap();
    let mut simulation = Simulation::build(scene).unwrap();
    let width = |x: &[nalgebra::Vector3<f64>]| {
        let (lo, hi) = x
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), p| (l.min(p.x), h.max(p.x)));
        hi - lo
    };
    let before = width(&simulation.state.positions);
    for p in &mut simulation.state.positions {
        p.x *= scale_x;
    }
    let out = tempfile::tempdir().unwrap();
    let outcome = simulation.run(out.path(), |_| {}).unwrap();
    let s = outcome.summary;
    assert!(s.energy.is_finite() && s.max_force.is_finite(), "{s:?}");
    assert!(
        s.observables["max_volume_error"].as_f64().unwrap() < 1e-10,
        "{s:?}"
    );
    assert!(s.converged || outcome.diagnosis.is_some() || s.steps == 300);
    (s, width(simulation.positions()) / before - 1.0)
}

#[test]
fn a_plate_strained_by_thirty_percent_either_way_stays_finite() {
    for scale in [1.3, 0.7] {
        let (s, strain) = relaxed_strained_plate(scale, "");
        println!(
            "x × {scale}: {} steps, E = {}, strain after {strain:.3}",
            s.steps, s.energy
        );
    }
    // Large edge stresses on the x-edges, pulling and pushing.
    for sigma in [0.5, -0.5] {
        let extra = format!(", (name: \"edge_stress\", params: (sigma_xx: {sigma}))");
        let (s, strain) = relaxed_strained_plate(1.0, &extra);
        println!(
            "σxx = {sigma}: {} steps, E = {}, strain {strain:.3}",
            s.steps, s.energy
        );
    }
}

#[test]
fn inner_faces_of_a_tall_shell_collapse_at_the_defects_and_are_reported_without_nan() {
    // (4,0) at Γ = 2: the inner sheet is small and the 12 pentagonal cells' apical faces collapse.
    let modifiers = "(name: \"collapse_detector\"), (name: \"shell_observables\")";
    let s = run_scene(&shell(4, 2.0, modifiers, 300));
    let collapse = s["events"]
        .get("membrane_collapse")
        .unwrap_or_else(|| panic!("no membrane_collapse event: {s}"));
    assert!(collapse["cells"].as_array().unwrap().len() >= 12, "{s}");
}
