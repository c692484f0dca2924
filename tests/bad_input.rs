//! Bad input gives one clear line naming the field and a non-zero exit, never a panic.

mod common;

use common::*;

const SOLVER: &str = "(name: \"overdamped_euler\", stop: (max_force: 1e-6, max_steps: 5))";

fn check_fails(scene: &str, expected: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let path = write_scene(dir.path(), "scene.ron", scene);
    for command in ["check", "run"] {
        let out = run(&[
            command,
            path.to_str().unwrap(),
            "--out",
            dir.path().join("out").to_str().unwrap(),
        ][..if command == "check" { 2 } else { 4 }]);
        let err = stderr(&out);
        assert!(!out.status.success(), "{command} succeeded on a bad scene");
        assert_eq!(out.status.code(), Some(2), "{command}: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{command}: not one line: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        for e in expected {
            assert!(err.contains(e), "{command}: `{e}` not in: {err}");
        }
    }
}

#[test]
fn malformed_ron_is_reported_with_its_position() {
    check_fails(
        "Scene(name: \"x\", generator: (name: \"hex_plate\"",
        &["malformed scene", "scene.ron"],
    );
}

#[test]
fn unknown_plugin_suggests_the_nearest_name() {
    let scene = plate_scene("nx: 2, ny: 2", SOLVER, "")
        .replace("\"surface_tension\"", "\"surface_tensoin\"");
    check_fails(
        &scene,
        &[
            "forces[0].name",
            "unknown force `surface_tensoin`",
            "did you mean `surface_tension`",
        ],
    );
}

#[test]
fn negative_and_zero_sizes_name_the_field() {
    check_fails(
        &plate_scene("nx: -3, ny: 2", SOLVER, ""),
        &["generator.params.nx", "at least 1"],
    );
    check_fails(
        &plate_scene("nx: 2, ny: 0", SOLVER, ""),
        &["generator.params.ny", "at least 1"],
    );
}

#[test]
fn non_positive_tension_names_the_field() {
    check_fails(
        &plate_scene("nx: 2, ny: 2, gamma_apical: 0.0", SOLVER, ""),
        &["generator.params.gamma_apical", "positive"],
    );
    check_fails(
        &plate_scene("nx: 2, ny: 2, gamma_basal: -1.0", SOLVER, ""),
        &["generator.params.gamma_basal", "positive"],
    );
}

#[test]
fn impossible_solver_parameters_name_the_field() {
    let scene = plate_scene(
        "nx: 2, ny: 2",
        "(name: \"overdamped_euler\", params: (dt: -0.1))",
        "",
    );
    check_fails(&scene, &["solver.params.dt", "positive"]);
    let scene = plate_scene(
        "nx: 2, ny: 2",
        "(name: \"overdamped_euler\", params: (dtt: 0.1))",
        "",
    );
    check_fails(&scene, &["solver.params", "dtt"]);
}

#[test]
fn unknown_scene_field_is_rejected() {
    let scene = plate_scene("nx: 2, ny: 2", SOLVER, "").replace("seed: 3,", "sead: 3,");
    check_fails(&scene, &["sead"]);
}

#[test]
fn unwritable_output_folder_is_an_error_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(
        dir.path(),
        "scene.ron",
        &plate_scene("nx: 2, ny: 2", SOLVER, ""),
    );
    let blocker = dir.path().join("not_a_folder");
    std::fs::write(&blocker, "a file where a folder should be").unwrap();
    let out = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        blocker.join("out").to_str().unwrap(),
    ]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("not_a_folder"), "{err}");
}

#[test]
fn missing_scene_file_is_an_error() {
    let out = run(&["check", "/nonexistent/scene.ron"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("cannot read scene"));
}

#[test]
fn a_mistyped_parameter_is_named_by_its_field_not_its_block() {
    // `generator.params: Expected i64 but found the string "6"` named only the block.
    check_fails(
        &plate_scene("nx: \"6\", ny: 2", SOLVER, ""),
        &["generator.params.nx:", "\"6\""],
    );
}
