//! `self_contact`: a compressed free plate used to "converge" folded through itself
//! (σxx = −0.2, εxx = −99 %); with the detector it stops with a self-contact diagnosis, while
//! the same plate under tension relaxes with no contact reported.

mod common;

use common::*;

fn plate_under(sigma_xx: f64, action: &str) -> String {
    format!(
        r#"Scene(
    name: "self_contact",
    seed: 1,
    generator: (name: "hex_plate", params: (nx: 10, ny: 10, noise: 0.02)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [(name: "orthogonal_boundary"),
                          (name: "edge_stress", params: (sigma_xx: {sigma_xx:?}, sigma_yy: 0.0))],
    modifiers: [(name: "plate_strain"), (name: "self_contact", params: (every: 10, action: "{action}"))],
    solver: (name: "lbfgs", stop: (max_force: 1e-7, max_steps: 3000)),
)"#
    )
}

fn run_scene(text: &str) -> (std::process::Output, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let path = write_scene(dir.path(), "scene.ron", text);
    let out = dir.path().join("out");
    let o = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    (o, summary(&out))
}

#[test]
fn a_compressed_free_plate_that_folds_onto_itself_stops_with_a_self_contact_diagnosis() {
    let (o, s) = run_scene(&plate_under(-0.2, "stop"));
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let diagnosis = s["diagnosis"].as_str().expect("a diagnosis");
    assert!(
        diagnosis.contains("self_contact") && diagnosis.contains("interpenetrate"),
        "{diagnosis}"
    );
    assert!(s["first_self_contact_step"].as_u64().is_some(), "{s}");
    assert!(s["self_contact_pairs"].as_u64().unwrap() > 0, "{s}");
    // It stopped while the plate was still far from the fully folded state (εxx = −0.99).
    assert!(s["strain_xx"].as_f64().unwrap() > -0.99, "{s}");
}

#[test]
fn a_stretched_plate_relaxes_without_contact() {
    let (o, s) = run_scene(&plate_under(0.05, "stop"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(s["converged"], true);
    assert_eq!(s["self_contact_pairs"], 0);
    assert!(s.get("first_self_contact_step").is_none(), "{s}");
    assert!(s["self_contact_checks"].as_u64().unwrap() > 1, "{s}");
}
