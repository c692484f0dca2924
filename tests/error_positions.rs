//! A bad field in a scene file is reported with where it is written, `scene.ron:LINE:COLUMN`,
//! beside the field's path (issue 16: `Expected f64 but found the string "0.7"` named no field
//! and gave no line:column). Plugin parameters are read only when the simulation is built, from
//! values that keep no positions; each case here checks that the position printed is the one
//! of the offending value in the file, found in the test by searching the text.

mod common;

use common::*;

const SOLVER: &str = "(name: \"overdamped_euler\", stop: (max_force: 1e-6, max_steps: 5))";

/// The line and column (from 1, in characters) where `needle` first starts in `text`; the
/// needle is on one line.
fn position_of(text: &str, needle: &str) -> (usize, usize) {
    let (i, line) = (text.lines().enumerate())
        .find(|(_, line)| line.contains(needle))
        .unwrap_or_else(|| panic!("`{needle}` not in the scene"));
    (
        i + 1,
        line[..line.find(needle).unwrap()].chars().count() + 1,
    )
}

/// `check` and `run` on `scene` fail with exit code 2 and one line that starts with
/// `scene.ron:L:C: field:` (L:C where `at` is written) and contains `says`.
fn fails_at(scene: &str, field: &str, at: &str, says: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = write_scene(dir.path(), "scene.ron", scene);
    let path = path.to_str().unwrap();
    let (line, column) = position_of(scene, at);
    let out_dir = dir.path().join("out");
    for args in [
        vec!["check", path],
        vec!["run", path, "--out", out_dir.to_str().unwrap()],
    ] {
        let out = run(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
        let expected = format!("error: {path}:{line}:{column}: {field}: ");
        assert!(
            err.starts_with(&expected),
            "`{expected}` not at the start of: {err}"
        );
        assert!(err.contains(says), "`{says}` not in: {err}");
    }
}

#[test]
fn a_number_written_as_a_string_gives_its_line_and_column() {
    let scene = plate_scene("nx: 2, ny: 2, gamma_apical: \"0.7\"", SOLVER, "");
    fails_at(
        &scene,
        "generator.params.gamma_apical",
        "\"0.7\"",
        "found the string \"0.7\"",
    );
}

#[test]
fn a_mistyped_solver_parameter_gives_its_line_and_column() {
    let solver =
        "(name: \"lbfgs\",\n        params: (memory: 2.5),\n        stop: (max_force: 1e-6))";
    let scene = plate_scene("nx: 2, ny: 2", solver, "");
    fails_at(&scene, "solver.params.memory", "2.5", "2.5");
}

#[test]
fn a_bad_parameter_of_the_second_force_points_into_that_force() {
    let scene = plate_scene("nx: 2, ny: 2", SOLVER, "").replace(
        "forces: [(name: \"surface_tension\")]",
        "forces: [\n        (name: \"surface_tension\"),\n        (name: \"lumen_pressure\", params: {\"pressure\": \"1\"}),\n    ]",
    );
    fails_at(&scene, "forces[1].params.pressure", "\"1\"}", "\"1\"");
}

#[test]
fn an_unknown_option_of_a_writer_gives_its_line_and_column() {
    let writers = "(name: \"vtk\", every: 0, params: (faces: \"polygons\"))";
    let scene = plate_scene("nx: 2, ny: 2", SOLVER, writers);
    fails_at(
        &scene,
        "writers[0].params.faces",
        "\"polygons\"",
        "unknown option `polygons`",
    );
}

#[test]
fn a_value_refused_by_the_plugin_gives_its_line_and_column() {
    // Parsed fine, refused by the generator's own check (`require_positive`-style).
    let scene = plate_scene("nx: -3, ny: 2", SOLVER, "");
    fails_at(&scene, "generator.params.nx", "-3", "-3");
}

#[test]
fn a_missing_parameter_points_to_the_parameters_written() {
    // `ny` is not written, so the position is that of the `params` it is missing from.
    let scene = plate_scene("nx: 2", SOLVER, "");
    fails_at(
        &scene,
        "generator.params",
        "(nx: 2)",
        "missing field named `ny`",
    );
}

#[test]
fn a_bad_scene_level_value_gives_its_line_and_column() {
    let solver = "(name: \"overdamped_euler\", stop: (max_force: -1e-6))";
    let scene = plate_scene("nx: 2, ny: 2", solver, "");
    fails_at(&scene, "solver.stop.max_force", "-1e-6", "positive");
}

#[test]
fn a_syntax_error_keeps_rons_own_position_and_gets_no_second_one() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_scene(
        dir.path(),
        "scene.ron",
        "Scene(name: \"x\",\n  generator: (",
    );
    let out = run(&["check", path.to_str().unwrap()]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    // ron's span of the error, at the end of the text (line 2), after the file name.
    assert!(
        err.starts_with(&format!("error: {}: malformed scene: 2:", path.display())),
        "{err}"
    );
}

/// A plate under a boundary condition that follows the plate edges it found at the start by
/// vertex (`edge_stress`, `simply_supported`, `straight_edges`, `clamped_stretch`) with a
/// modifier that rearranges the free boundary would lose those edges mid-run: refused by
/// `check` and `run` at the modifier's `free_boundary`, naming both; with the default (refuse)
/// the same scene is accepted.
#[test]
fn a_modifier_rearranging_the_free_boundary_beside_tracked_plate_edges_is_refused() {
    let with = |condition: &str, modifier: &str| {
        plate_scene("nx: 4, ny: 4", SOLVER, "")
            .replace(
                "[(name: \"orthogonal_boundary\")]",
                &format!("[(name: \"{condition}\")]"),
            )
            .replace(
                "    solver:",
                &format!("    modifiers: [{modifier}],\n    solver:"),
            )
    };
    let rearrange = "(name: \"t1_transitions\", params: (free_boundary: \"rearrange\"))";
    for condition in [
        "edge_stress",
        "simply_supported",
        "straight_edges",
        "clamped_stretch",
    ] {
        fails_at(
            &with(condition, rearrange),
            "modifiers[0].params.free_boundary",
            "\"rearrange\"",
            &format!("`{condition}` (boundary_conditions[0])"),
        );
    }
    let remove = "(name: \"extrusion\", params: (free_boundary: \"remove\"))";
    fails_at(
        &with("edge_stress", remove),
        "modifiers[0].params.free_boundary",
        "\"remove\"",
        "`extrusion` rearranges the plate's free boundary",
    );
    let dir = tempfile::tempdir().unwrap();
    for modifier in [
        "(name: \"t1_transitions\", params: (free_boundary: \"refuse\"))",
        "(name: \"extrusion\")",
    ] {
        let path = write_scene(dir.path(), "refuse.ron", &with("edge_stress", modifier));
        let out = run(&["check", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    }
}
