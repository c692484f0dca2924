//! Messages that misled (issue 17): each bad input now exits 2 naming the field that causes it,
//! and diagnoses say what happened.

mod common;

use common::{epivm, write_scene};
use epivm_core::prelude::*;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;

// Link the plugins (their registrations are dropped unless named).
use epivm_boundary_conditions as _;
use epivm_plugins as _;

fn scene(generator: &str, constraints: &str, conditions: &str, solver: &str) -> String {
    format!(
        r#"Scene(name: "m", output: "out",
    generator: {generator},
    forces: [(name: "surface_tension")],
    constraints: [{constraints}],
    boundary_conditions: [{conditions}],
    solver: {solver},
)"#
    )
}

const PLATE: &str = r#"(name: "hex_plate", params: (nx: 3, ny: 3))"#;
const EULER: &str = r#"(name: "overdamped_euler", stop: (max_steps: 3))"#;
const VOLUME: &str = r#"(name: "volume_constraint")"#;

/// `epivm check` on `text`: exit code and stderr.
fn check(text: &str) -> (Option<i32>, String) {
    let tmp = tempfile::tempdir().unwrap();
    let path = write_scene(tmp.path(), "s.ron", text);
    let out = epivm().arg("check").arg(&path).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn refused_naming(text: &str, field: &str) -> String {
    let (code, err) = check(text);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains(field), "expected {field} in: {err}");
    err
}

#[test]
fn energy_change_without_some_is_accepted_and_checked() {
    let solver = |de: &str| format!("(name: \"lbfgs\", stop: (energy_change: {de}))");
    for de in ["1e-9", "Some(1e-9)"] {
        let (code, err) = check(&scene(PLATE, VOLUME, "", &solver(de)));
        assert_eq!(code, Some(0), "energy_change: {de}: {err}");
    }
    let text = scene(PLATE, VOLUME, "", &solver("-1e-9"));
    refused_naming(&text, "solver.stop.energy_change");
}

#[test]
fn gamma_apical_1e308_names_the_tension_not_a_nan_volume() {
    let shell = r#"(name: "caspar_klug", params: (h: 2, k: 0, gamma_apical: 1e308))"#;
    let plate = r#"(name: "hex_plate", params: (nx: 3, ny: 3, gamma_apical: 1e308))"#;
    for generator in [shell, plate] {
        let err = refused_naming(&scene(generator, VOLUME, "", EULER), "gamma_apical");
        assert!(
            !err.contains("NaN") && !err.contains("oriented inwards"),
            "{err}"
        );
    }
}

#[test]
fn a_2_0_shell_at_gamma_3_names_the_tensions_and_the_largest_that_fit() {
    let shell =
        r#"(name: "caspar_klug", params: (h: 2, k: 0, gamma_apical: 1.5, gamma_basal: 1.5))"#;
    let err = refused_naming(
        &scene(shell, VOLUME, "", EULER),
        "generator.params.gamma_apical",
    );
    assert!(err.contains("too tall to close a (2, 0) shell"), "{err}");
    // Γa + Γb = 2 fits: h_min(2) = 2.0 < (3·42/(4π))^(1/3) = 2.156.
    let fits = r#"(name: "caspar_klug", params: (h: 2, k: 0))"#;
    assert_eq!(check(&scene(fits, VOLUME, "", EULER)).0, Some(0));
}

#[test]
fn caspar_klug_h_316_is_refused_by_the_documented_limit_not_a_convex_hull_failure() {
    let shell = r#"(name: "caspar_klug", params: (h: 316, k: 0))"#;
    let err = refused_naming(&scene(shell, VOLUME, "", EULER), "generator.params.h");
    assert!(!err.contains("convex hull"), "{err}");
}

#[test]
fn duplicate_volume_constraint_is_refused_at_check() {
    let text = scene(PLATE, &format!("{VOLUME}, {VOLUME}"), "", EULER);
    let err = refused_naming(&text, "constraints[1].name");
    assert!(err.contains("singular"), "{err}");
}

#[test]
fn cylinder_and_sphere_together_are_refused_at_check() {
    let plate = r#"(name: "hex_plate", params: (nx: 10, ny: 10, noise: 0.02))"#;
    let surfaces = r#"(name: "midplane_cylinder", params: (curvature: 0.05)),
        (name: "midplane_sphere", params: (curvature: 0.05)), (name: "orthogonal_boundary")"#;
    refused_naming(
        &scene(plate, VOLUME, surfaces, EULER),
        "boundary_conditions[1].name",
    );
    // Each alone is fine.
    let cylinder = r#"(name: "midplane_cylinder", params: (curvature: 0.05)),
        (name: "orthogonal_boundary")"#;
    assert_eq!(check(&scene(plate, VOLUME, cylinder, EULER)).0, Some(0));
}

#[test]
fn lbfgs_line_search_failure_does_not_speak_of_a_time_step() {
    let tmp = tempfile::tempdir().unwrap();
    let solver = r#"(name: "lbfgs", params: (max_backtracks: 1, max_step: 10.0),
        stop: (max_force: 1e-12, max_steps: 50))"#;
    let plate = r#"(name: "hex_plate", params: (nx: 3, ny: 3, noise: 0.1))"#;
    let text = scene(plate, VOLUME, r#"(name: "orthogonal_boundary")"#, solver).replace(
        "output: \"out\"",
        &format!("output: \"{}\"", tmp.path().display()),
    );
    let path = write_scene(tmp.path(), "s.ron", &text);
    let out = epivm()
        .args(["run", "--quiet"])
        .arg(&path)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(
        err.contains("line search") && !err.contains("time step"),
        "{err}"
    );
}

/// An energy that is not a number anywhere: the very first evaluation (step 0) diverges.
struct NanEnergy;

impl Force for NanEnergy {
    fn energy_and_gradient(&self, _config: &Configuration, _gradient: &mut [Vector3<f64>]) -> f64 {
        f64::NAN
    }
}

impl FromParams for NanEnergy {
    type Params = NoParams;
    fn from_params(_: NoParams, _: &Params) -> Result<Self, ConfigError> {
        Ok(NanEnergy)
    }
}

epivm_core::register!(
    Force,
    NanEnergy,
    "nan_energy",
    "test: energy NaN everywhere"
);

#[test]
fn a_run_diverging_at_step_0_reports_null_energy() {
    let tmp = tempfile::tempdir().unwrap();
    let text = scene(PLATE, VOLUME, "", EULER).replace("surface_tension", "nan_energy");
    let mut simulation = Simulation::build(Scene::from_ron(&text, "m.ron").unwrap()).unwrap();
    let outcome = simulation.run(tmp.path(), |_| {}).unwrap();
    assert!(outcome.diagnosis.is_some());
    assert_eq!(outcome.summary.steps, 0);
    let path = tmp.path().join("summary.json");
    epivm_writers::summary::write_summary(&path, &outcome.summary).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert!(summary["energy"].is_null(), "{}", summary["energy"]);
    assert!(summary["max_force"].is_null(), "{}", summary["max_force"]);
}
