//! A scene pairing a component with a generator whose mesh it cannot work on is refused before
//! anything runs, by `epivm check` and `epivm run` alike, with exit code 2 and one line naming
//! the pair. Every registered generator is tried with every registered force, constraint,
//! boundary condition and modifier: the refused pairs are exactly the list below.

mod common;

use common::*;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;

use epivm_boundary_conditions as _;
use epivm_plugins as _;
use epivm_writers as _;

/// Generators with small parameters and forces that work on their meshes.
const GENERATORS: [(&str, &str, &str); 3] = [
    (
        "hex_plate",
        "(nx: 3, ny: 3, noise: 0.02)",
        r#"(name: "surface_tension")"#,
    ),
    (
        "caspar_klug",
        "(h: 2, k: 0)",
        r#"(name: "surface_tension")"#,
    ),
    (
        "triangulated_shell",
        "(h: 2, k: 0, stiffness: 1.0, rigidity: 0.1, noise: 0.01)",
        r#"(name: "harmonic_springs"), (name: "dihedral_bending")"#,
    ),
];

/// Every registered force, constraint, boundary condition and modifier: (scene list, name,
/// required parameters).
const COMPONENTS: [(&str, &str, &str); 16] = [
    ("forces", "surface_tension", ""),
    ("forces", "harmonic_springs", ""),
    ("forces", "dihedral_bending", ""),
    ("constraints", "volume_constraint", ""),
    ("boundary_conditions", "orthogonal_boundary", ""),
    ("boundary_conditions", "edge_stress", ""),
    ("boundary_conditions", "simply_supported", ""),
    ("boundary_conditions", "straight_edges", ""),
    (
        "boundary_conditions",
        "midplane_cylinder",
        "(curvature: 0.05)",
    ),
    (
        "boundary_conditions",
        "midplane_sphere",
        "(curvature: 0.05)",
    ),
    ("modifiers", "collapse_detector", ""),
    ("modifiers", "defect_patterning", "(delta_gamma: 0.1)"),
    ("modifiers", "plate_buckling", ""),
    ("modifiers", "plate_strain", ""),
    ("modifiers", "shell_observables", ""),
    ("modifiers", "triangulated_shell_observables", ""),
];

/// The incompatible pairs, (generator, component).
const REFUSED: [(&str, &str); 24] = [
    // Plate-only components on closed meshes.
    ("caspar_klug", "orthogonal_boundary"),
    ("caspar_klug", "edge_stress"),
    ("caspar_klug", "simply_supported"),
    ("caspar_klug", "straight_edges"),
    ("caspar_klug", "plate_buckling"),
    ("caspar_klug", "plate_strain"),
    ("triangulated_shell", "orthogonal_boundary"),
    ("triangulated_shell", "edge_stress"),
    ("triangulated_shell", "simply_supported"),
    ("triangulated_shell", "straight_edges"),
    ("triangulated_shell", "plate_buckling"),
    ("triangulated_shell", "plate_strain"),
    // Monolayer components on the triangulated surface.
    ("triangulated_shell", "midplane_cylinder"),
    ("triangulated_shell", "midplane_sphere"),
    ("triangulated_shell", "collapse_detector"),
    ("triangulated_shell", "defect_patterning"),
    // The closed-shell observables on a plate or a one-cell surface.
    ("hex_plate", "shell_observables"),
    ("triangulated_shell", "shell_observables"),
    // The elastic shell's springs, hinges and observables on monolayers.
    ("hex_plate", "harmonic_springs"),
    ("hex_plate", "dihedral_bending"),
    ("hex_plate", "triangulated_shell_observables"),
    ("caspar_klug", "harmonic_springs"),
    ("caspar_klug", "dihedral_bending"),
    ("caspar_klug", "triangulated_shell_observables"),
];

fn scene(generator: usize, component: usize) -> String {
    let (g, params, forces) = GENERATORS[generator];
    let (list, name, component_params) = COMPONENTS[component];
    let spec = if component_params.is_empty() {
        format!(r#"(name: "{name}")"#)
    } else {
        format!(r#"(name: "{name}", params: {component_params})"#)
    };
    let (mut forces, mut others) = (forces.to_string(), String::new());
    if list == "forces" {
        forces = format!("{forces}, {spec}");
    } else {
        others = format!("{list}: [{spec}],");
    }
    format!(
        r#"Scene(name: "pair", generator: (name: "{g}", params: {params}), forces: [{forces}], {others}
    solver: (name: "lbfgs", stop: (max_force: 1e-6, max_steps: 3)))"#
    )
}

#[test]
fn every_incompatible_pair_is_refused_naming_both_and_every_other_pair_builds() {
    let mut refused = Vec::new();
    for (g, &(generator, _, _)) in GENERATORS.iter().enumerate() {
        for (c, &(list, component, _)) in COMPONENTS.iter().enumerate() {
            let text = scene(g, c);
            let built = Simulation::build(Scene::from_ron(&text, "pair").unwrap());
            let expected_refusal = REFUSED.contains(&(generator, component));
            match built {
                Ok(_) => assert!(!expected_refusal, "{generator} + {component} was built"),
                Err(e) => {
                    let e = e.to_string();
                    if e.contains("incompatible pair") {
                        assert!(e.contains(&format!("{generator} + {component}")), "{e}");
                        assert!(e.contains(&format!("{list}[")), "{e}");
                        refused.push((generator, component));
                    } else {
                        // The one compatible pair that fails: the elastic shell sets no tensions.
                        let known =
                            (generator, component) == ("triangulated_shell", "surface_tension");
                        assert!(
                            known && e.contains("gamma_apical"),
                            "{generator} + {component}: {e}"
                        );
                    }
                }
            }
        }
    }
    let mut expected = REFUSED.to_vec();
    expected.sort();
    refused.sort();
    assert_eq!(refused, expected);
}

/// Regression, "`triangulated_shell` + `shell_observables` passes `epivm check` and then panics
/// at shell_observables.rs:70" (no apical/basal face pair in the shell's one cell).
#[test]
fn triangulated_shell_with_shell_observables_is_refused_by_check_and_run_instead_of_panicking() {
    let dir = tempfile::tempdir().unwrap();
    let g = GENERATORS
        .iter()
        .position(|g| g.0 == "triangulated_shell")
        .unwrap();
    let c = COMPONENTS
        .iter()
        .position(|c| c.1 == "shell_observables")
        .unwrap();
    let path = write_scene(dir.path(), "scene.ron", &scene(g, c));
    let out = dir.path().join("out");
    for args in [
        vec!["check", path.to_str().unwrap()],
        vec![
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    ] {
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains("modifiers[0].name"), "{err}");
        assert!(
            err.contains("incompatible pair triangulated_shell + shell_observables"),
            "{err}"
        );
    }
    assert!(!out.exists(), "run wrote output before refusing");
}
