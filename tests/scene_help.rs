//! `epivm scene-help` lists every scene field with its type, default and meaning, and the
//! README's "Scene fields" section is its output verbatim (so neither can drift from the parser).

mod common;

use common::*;

#[test]
fn scene_help_lists_every_scene_level_field_and_the_readme_shows_it() {
    let out = run(&["scene-help"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    for field in [
        "name: string (required)",
        "seed: u64 = 0",
        "output: string = \"output\"",
        "solver.stop.max_force: f64 = 1e-6",
        "solver.stop.max_steps: usize = 100000",
        "solver.stop.energy_change:",
        "writers[].every: usize = 0",
        "stability: Some((...)) | None = None",
        "stability.modes: usize = 3",
        "analyses[].name: string (required)",
    ] {
        assert!(text.contains(field), "{field} missing from:\n{text}");
    }
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    assert!(
        readme.contains(&text),
        "README.md's Scene fields section must be `epivm scene-help`'s output"
    );
}

/// Every field `scene-help` names is one the parser accepts: a scene giving each top-level
/// field at its default parses and checks.
#[test]
fn scene_help_fields_are_accepted_by_check() {
    let dir = tempfile::tempdir().unwrap();
    let scene = r#"Scene(
        name: "all_fields",
        seed: 0,
        output: "output",
        generator: (name: "hex_plate", params: (nx: 3, ny: 3)),
        forces: [(name: "surface_tension", params: ())],
        constraints: [(name: "volume_constraint")],
        boundary_conditions: [(name: "orthogonal_boundary")],
        modifiers: [],
        solver: (name: "lbfgs", params: (), stop: (max_force: 1e-6, energy_change: None, max_steps: 100000)),
        writers: [(name: "vtk", every: 0, params: ())],
        analyses: [],
        stability: Some((modes: 3, tolerance: 1e-8, max_iterations: 1500, write_modes: true)),
    )"#;
    let path = write_scene(dir.path(), "all.ron", scene);
    let out = run(&["check", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
}
