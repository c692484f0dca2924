//! The paper's stopping rule (`solver.stop.area_change`: the largest face-area change over a
//! window below a cutoff) and the staged Euler protocol of `overdamped_euler`.

use epivm_core::geometry::face;
use epivm_core::prelude::*;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use epivm_core::summary::Summary;
// Links the plugins' registrations (the generator, forces, solver of the scenes).
extern crate epivm_plugins;

fn scene(start: &str, solver_params: &str, stop: &str) -> String {
    format!(
        r#"Scene(name: "area_rule", seed: 1,
        generator: (name: "caspar_klug", params: (h: 2, k: 0, start_radius: "{start}")),
        forces: [(name: "surface_tension")], constraints: [(name: "volume_constraint")],
        solver: (name: "overdamped_euler", params: ({solver_params}), stop: ({stop})))"#
    )
}

fn run(text: &str) -> (Summary, Vec<Vector3<f64>>, MeshIndex) {
    let mut simulation = Simulation::build(Scene::from_ron(text, "t").unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let outcome = simulation.run(dir.path(), |_| {}).unwrap();
    assert!(outcome.diagnosis.is_none(), "{:?}", outcome.diagnosis);
    let index = simulation.system.index.clone();
    (outcome.summary, simulation.state.positions.clone(), index)
}

fn areas(index: &MeshIndex, x: &[Vector3<f64>]) -> Vec<f64> {
    let mut points = Vec::new();
    (0..index.face_count())
        .map(|f| {
            index.face_points(f, x, &mut points);
            face::area(&points)
        })
        .collect()
}

fn observable(summary: &Summary, key: &str) -> f64 {
    summary.observables[key].as_f64().unwrap()
}

#[test]
fn area_rule_fires_on_a_relaxing_shell_at_a_window_end_below_the_cutoff() {
    // The force threshold cannot fire (1e-300); only the area rule can end the run.
    let window = 20.0;
    let stop = |max_time: f64| {
        format!(
            "max_force: 1e-300, max_steps: 1000000, max_time: Some({max_time:?}), \
             area_change: Some((cutoff: 1e-5, window_time: Some({window:?})))"
        )
    };
    let (summary, x, index) = run(&scene("unit_volume", "dt: 0.1", &stop(1e5)));
    assert!(summary.converged, "{summary:?}");
    let t = summary.time;
    assert!(t < 1e5);
    // It fires only at the end of a window: t is a whole number of windows.
    let windows = t / window;
    assert!((windows - windows.round()).abs() < 1e-6, "t = {t}");
    assert_eq!(observable(&summary, "area_windows"), windows.round());
    let change = observable(&summary, "max_area_change");
    assert!(change < 1e-5, "{change}");

    // Recompute the last window's largest |ΔA| from the state one window earlier (the run is
    // deterministic: stopping it there by max_time reaches the same state).
    let (before, y, _) = run(&scene("unit_volume", "dt: 0.1", &stop(t - window)));
    assert!(
        !before.converged,
        "the previous window was above the cutoff"
    );
    let (a, b) = (areas(&index, &x), areas(&index, &y));
    let recomputed = a
        .iter()
        .zip(&b)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    assert!(
        (recomputed - change).abs() <= 1e-12,
        "{recomputed} vs {change}"
    );
    // A shell whose faces all change by < 1e-5 over 20 time units moves at < ~1e-6 per unit
    // time: the overdamped force is small, far below the start's.
    assert!(summary.max_force < 1e-4, "{}", summary.max_force);
}

#[test]
fn area_rule_does_not_fire_while_faces_still_change() {
    // From OrganoidChaste's start (volume ≈ 2.5 per cell, projected to 1) the faces change by
    // far more than 1e-8 per unit of time for the first time units: no window passes.
    let stop = "max_force: 1e-300, max_steps: 1000000, max_time: Some(10.0), \
                area_change: Some((cutoff: 1e-8, window_time: Some(1.0)))";
    let (summary, _, _) = run(&scene("organoid_chaste", "dt: 0.01", stop));
    assert!(!summary.converged, "{summary:?}");
    assert!(
        (summary.time - 10.0).abs() < 1e-9,
        "stopped by max_time: {}",
        summary.time
    );
    assert!(observable(&summary, "area_windows") >= 9.0);
    assert!(observable(&summary, "max_area_change") > 1e-8);
}

#[test]
fn area_rule_counts_windows_in_steps_when_asked() {
    let stop = "max_force: 1e-300, max_steps: 1000000, \
                area_change: Some((cutoff: 1e-5, window_steps: Some(250), start_time: 5.0))";
    let (summary, _, _) = run(&scene("unit_volume", "dt: 0.1", stop));
    assert!(summary.converged);
    // The first window opens at t = 5 (step 50), so windows end at steps 50 + 250 k.
    assert_eq!((summary.steps - 50) % 250, 0, "{}", summary.steps);
}

#[test]
fn staged_euler_lands_on_each_stage_end() {
    // 0.03 / 0.003 = 10 steps, (0.1 − 0.03) / 0.02 = 3.5 → 4 steps (the last shortened to land
    // on 0.1), then (0.2 − 0.1) / 0.05 = 2 steps.
    let params = "dt: 0.05, stages: [(dt: 0.003, until: 0.03), (dt: 0.02, until: 0.1)]";
    let stop = "max_force: 1e-300, max_steps: 1000, max_time: Some(0.2)";
    let (summary, _, _) = run(&scene("unit_volume", params, stop));
    assert_eq!(summary.steps, 16, "{summary:?}");
    assert!((summary.time - 0.2).abs() < 1e-12, "{}", summary.time);
}

#[test]
fn bad_area_rules_are_named() {
    let bad = |stop: &str| {
        Scene::from_ron(&scene("unit_volume", "", stop), "t")
            .unwrap_err()
            .to_string()
    };
    let both =
        bad("area_change: Some((cutoff: 1e-5, window_time: Some(1.0), window_steps: Some(3)))");
    assert!(
        both.contains("solver.stop.area_change.window_time"),
        "{both}"
    );
    let cutoff = bad("area_change: Some((cutoff: -1.0, window_steps: Some(3)))");
    assert!(
        cutoff.contains("solver.stop.area_change.cutoff"),
        "{cutoff}"
    );
    let time = bad("max_time: Some(0.0)");
    assert!(time.contains("solver.stop.max_time"), "{time}");
}
