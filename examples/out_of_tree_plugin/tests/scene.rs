//! The crate's own binary runs its scene and lists its plugins, as `epivm` would.

use std::path::Path;
use std::process::Command;

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_out_of_tree_plugin"))
}

#[test]
fn the_plugins_are_listed_with_schemas_derived_from_their_parameter_types() {
    let out = binary().args(["plugins", "--json"]).output().unwrap();
    assert!(out.status.success());
    let list: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let find = |name: &str| {
        list.as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == name)
            .unwrap_or_else(|| panic!("{name} is not listed"))
            .clone()
    };
    let force = find("apical_line_tension");
    assert_eq!(force["kind"], "force");
    let lambda = &force["schema"]["properties"]["lambda"];
    assert_eq!(lambda["type"], "number");
    assert_eq!(lambda["default"], 0.1);
    assert_eq!(force["schema"]["additionalProperties"], false);
    assert_eq!(find("apical_perimeter_csv")["kind"], "writer");
    // epivm's own plugins come along with the library.
    assert_eq!(find("surface_tension")["kind"], "force");
}

#[test]
fn the_scene_runs_and_the_line_tension_shortens_the_apical_perimeters() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/line_tension_plate.ron");
    let out = binary()
        .args(["run", "--quiet", "--out"])
        .arg(dir.path())
        .arg(&scene)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(summary["converged"], true);
    let line = summary["energy_terms"]["apical_line_tension"]
        .as_f64()
        .unwrap();
    assert!(line > 0.0, "{summary}");
    assert!(summary["max_volume_error"].as_f64().unwrap() < 1e-10);

    // Rows per output step; the relaxed perimeters are shorter than the generated ones.
    let csv = std::fs::read_to_string(dir.path().join("apical_perimeter.csv")).unwrap();
    let mut steps: Vec<(u64, Vec<f64>)> = Vec::new();
    for row in csv.lines().skip(1) {
        let fields: Vec<&str> = row.split(',').collect();
        let (step, perimeter) = (fields[0].parse().unwrap(), fields[3].parse().unwrap());
        match steps.last_mut() {
            Some((s, values)) if *s == step => values.push(perimeter),
            _ => steps.push((step, vec![perimeter])),
        }
    }
    assert!(steps.len() >= 2, "{} output steps", steps.len());
    assert!(steps.iter().all(|(_, values)| values.len() == 36));
    let mean = |values: &[f64]| values.iter().sum::<f64>() / values.len() as f64;
    let (first, last) = (mean(&steps[0].1), mean(&steps[steps.len() - 1].1));
    assert!(
        last < 0.99 * first,
        "mean apical perimeter {first} -> {last}"
    );
}

#[test]
fn check_refuses_a_bad_line_tension_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.ron");
    let scene = r#"Scene(name: "bad", generator: (name: "hex_plate", params: (nx: 2, ny: 2)),
        forces: [(name: "apical_line_tension", params: (lambda: -1.0))],
        solver: (name: "lbfgs"))"#;
    std::fs::write(&path, scene).unwrap();
    let out = binary().arg("check").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("forces[0].params.lambda"), "{stderr}");
}
