//! The registered plugin set is exactly what the project ships (a test per addition or removal).

mod common;

use common::*;

#[test]
fn epivm_plugins_lists_exactly_the_registered_set() {
    let out = run(&["plugins", "--json"]);
    assert!(out.status.success());
    let list: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut found: Vec<(String, String)> = list
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["kind"].as_str().unwrap().to_owned(),
                p["name"].as_str().unwrap().to_owned(),
            )
        })
        .collect();
    found.sort();
    let mut expected: Vec<(String, String)> = [
        ("analysis", "stability"),
        ("boundary_condition", "clamped_stretch"),
        ("boundary_condition", "edge_stress"),
        ("boundary_condition", "midplane_cylinder"),
        ("boundary_condition", "midplane_sphere"),
        ("boundary_condition", "orthogonal_boundary"),
        ("boundary_condition", "simply_supported"),
        ("boundary_condition", "straight_edges"),
        ("constraint", "lumen_volume"),
        ("constraint", "volume_constraint"),
        ("force", "dihedral_bending"),
        ("force", "harmonic_springs"),
        ("force", "lumen_pressure"),
        ("force", "surface_tension"),
        ("generator", "caspar_klug"),
        ("generator", "hex_plate"),
        ("generator", "triangulated_shell"),
        ("modifier", "cell_division"),
        ("modifier", "collapse_detector"),
        ("modifier", "defect_patterning"),
        ("modifier", "extrusion"),
        ("modifier", "gamma_schedule"),
        ("modifier", "growth"),
        ("modifier", "plate_buckling"),
        ("modifier", "plate_strain"),
        ("modifier", "self_contact"),
        ("modifier", "shell_observables"),
        ("modifier", "t1_transitions"),
        ("modifier", "tissue_observables"),
        ("modifier", "triangulated_shell_observables"),
        ("solver", "adaptive_euler"),
        ("solver", "fire"),
        ("solver", "lbfgs"),
        ("solver", "newton"),
        ("solver", "overdamped_euler"),
        ("solver", "sparse_newton"),
        ("writer", "tissue_csv"),
        ("writer", "vtk"),
    ]
    .iter()
    .map(|(k, n)| (k.to_string(), n.to_string()))
    .collect();
    expected.sort();
    assert_eq!(found, expected);
    for p in list.as_array().unwrap() {
        assert!(!p["description"].as_str().unwrap().is_empty());
        assert!(!p["description"].as_str().unwrap().contains('\n'));
    }
}

#[test]
fn the_table_lists_every_plugin_with_its_parameters() {
    let out = run(&["plugins"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("hex_plate") && text.contains("nx: i64 (required)"));
}
